#!/bin/sh
# e2e: the daemon under faults, through the rig and a pty, on a simulated
# 15-sensor walk (12 s at 120 Hz, every joint moving, Flock of Birds noise):
#   1. byte faults (drops and bit flips at 1e-3 per byte, a garbage burst, a
#      stall): it keeps running, counts the damage, and its joints stay within
#      1 mm of the clean run on the same take;
#   2. a hang-up and a new pty 1 s later: device_lost, device_back, nothing
#      accumulated lost; SIGTERM then stops it cleanly with the report;
#   3. kill -9 with checkpoints every second, restart: it resumes from the
#      checkpoint (at most an interval lost); a corrupt checkpoint is refused.
set -eu
. tests/e2e/lib.sh
"$BIN/skelcal-sim" --model human --motion walk --frames 1440 --preset fob --seed 5 \
    --out "$tmp/take" >/dev/null || fail "simulator"
sensors=$(grep -v '^#' "$tmp/take.csv" | sed -n '2,16p' | cut -d, -f2 | paste -sd, -)
hier="$tmp/take.hier"
human_hier "$hier"
daemon() { # name, extra args...: in the foreground, with a time limit
    n=$1
    shift
    timeout 120 "$BIN/skelcald" --port "$tmp/tty" --tracker fob --sensors "$sensors" \
        --hierarchy "$hier" --status "$tmp/$n.log" --report "$tmp/$n.json" --retries 5 "$@"
}
daemon_bg() { # the same in the background; $d_pid is the daemon itself
    n=$1
    shift
    "$BIN/skelcald" --port "$tmp/tty" --tracker fob --sensors "$sensors" \
        --hierarchy "$hier" --status "$tmp/$n.log" --report "$tmp/$n.json" --retries 5 "$@" &
    d_pid=$!
    pids="$pids $d_pid"
}

# ---- 1. clean and with byte faults -------------------------------------
start_rig "$tmp/tty" --tracker fob --scale 144 --fast "$tmp/take.csv"
daemon clean --exit-on-hangup || fail "clean run exit $?"
wait "$rig_pid" || fail "rig (clean)"
rm -f "$tmp/tty"
# at twice real time: the outlier test needs a first solve, which the daemon
# makes after a second
start_rig "$tmp/tty" --tracker fob --scale 144 --rate 240 \
    --faults drop=0.001,flip=0.001,garbage=300@4,stall=0.5@6,seed=3 "$tmp/take.csv"
daemon faulty --exit-on-hangup || fail "faulty run exit $?"
wait "$rig_pid" || fail "rig (faults)"
bad=$(field summary bad_records "$tmp/faulty.log")
skipped=$(field summary bad_bytes "$tmp/faulty.log")
[ "$bad" -gt 0 ] || fail "faults but no bad records counted"
frames=$(field summary frames "$tmp/faulty.log")
[ "$frames" -gt 1300 ] || fail "only $frames of 1440 frames survived the faults"
worst=0
[ "$(grep -c '"type": "undetermined"' "$tmp/clean.json")" = 0 ] || fail "the clean walk left joints undetermined"
for j in chest head l_upperarm l_forearm l_hand r_upperarm r_forearm r_hand l_thigh l_shank \
    l_foot r_thigh r_shank r_foot; do
    for side in c_child_m c_parent_m; do
        a=$(centre_mm "$tmp/clean.json" $j $side)
        b=$(centre_mm "$tmp/faulty.json" $j $side)
        worst=$(echo "$a $b $worst" | awk -F'[ ,]' '{ d = sqrt(($1-$4)^2 + ($2-$5)^2 + ($3-$6)^2);
            print (d > $7 ? d : $7) }')
    done
done
within "$worst" 0 0.5 || fail "a joint moved $worst mm under faults (more than 0.5 mm)"
ok "byte faults: $bad bad records, $skipped bytes skipped, $frames frames; joints within $worst mm of the clean run"

# ---- 1b. a sensor that stops reporting ----------------------------------
rm -f "$tmp/tty"
start_rig "$tmp/tty" --tracker fob --scale 144 --fast --faults mute=r_hand@4 "$tmp/take.csv"
daemon mute --exit-on-hangup || fail "muted run exit $?"
wait "$rig_pid" || fail "rig (mute)"
hand=$(grep -o '{"name": "r_hand", "samples": [0-9]*' "$tmp/mute.json" | grep -o '[0-9]*$')
fore=$(grep -o '{"name": "r_forearm", "samples": [0-9]*' "$tmp/mute.json" | grep -o '[0-9]*$')
[ "$fore" = 1440 ] || fail "mute: r_forearm has $fore samples"
[ "$hand" -ge 470 ] && [ "$hand" -le 490 ] || fail "mute at 4 s: r_hand has $hand samples, not ~480"
[ "$(field summary frames "$tmp/mute.log")" = 1440 ] || fail "mute: frames lost with the hand"
ok "a sensor stops at 4 s: $hand of its samples, the others' 1440 frames all kept"

# ---- 2. hang-up, reconnect, SIGTERM ------------------------------------
rm -f "$tmp/tty"
start_rig "$tmp/tty" --tracker fob --scale 144 --rate 240 --faults hangup=1.0@6 "$tmp/take.csv"
daemon_bg hangup
wait_for "$rig_pid" 180 || fail "rig (hang-up): exit $? (the daemon did not come back?)"
sleep 0.3
kill -TERM "$d_pid"
wait_for "$d_pid" 60 || fail "SIGTERM: exit $?"
s="$tmp/hangup.log"
grep -q 'event=device_lost .*reason=hang-up' "$s" || fail "no device_lost"
grep -q 'event=device_back ' "$s" || fail "no device_back"
grep -q 'event=stopped .*exit=0' "$s" || fail "no clean stop"
frames=$(field summary frames "$s")
[ "$frames" -ge 1400 ] || fail "after the reconnect only $frames frames"
grep -q '"frames": '"$frames"',' "$tmp/hangup.json" || fail "report not written at SIGTERM"
ok "hang-up: lost, back, $frames of 1440 frames; SIGTERM wrote the report"

# ---- 2b. a start-up that fails, then a tracker that answers -------------
# the first tracker never answers (stopped), so the daemon's start-up fails
# for certain; the next one at the same link answers: a retry talks to it
# from the first step, not from where the failed dialogue left its parser
rm -f "$tmp/tty"
start_rig "$tmp/tty" --tracker fob --scale 144 --fast "$tmp/take.csv"
kill -STOP "$rig_pid"
deaf=$rig_pid
daemon_bg retry
wait_line "$tmp/retry.log" 'event=device_unavailable ' "no failed start-up against a silent tracker"
kill -TERM "$deaf"
kill -CONT "$deaf"
wait "$deaf" 2>/dev/null || true
rm -f "$tmp/tty"
start_rig "$tmp/tty" --tracker fob --scale 144 --fast "$tmp/take.csv"
wait_for "$rig_pid" 180 || fail "rig (retry): exit $? (the daemon did not start it after a failed start-up?)"
sleep 0.3
kill -TERM "$d_pid"
wait_for "$d_pid" 60 || fail "retry: SIGTERM: exit $?"
grep -q 'event=device_up ' "$tmp/retry.log" || fail "retry: no device_up after the failed start-up"
[ "$(field summary frames "$tmp/retry.log")" = 1440 ] || fail "retry: not all 1440 frames"
ok "a start-up that failed, then a tracker that answers: up at the retry, 1440 frames"

# ---- 3. kill -9 and resume from the checkpoint -------------------------
rm -f "$tmp/tty"
ck="$tmp/ck.skc"
start_rig "$tmp/tty" --tracker fob --scale 144 --rate 120 "$tmp/take.csv"
daemon_bg first --checkpoint "$ck" --checkpoint-interval 1
sleep 8
before=$(field summary frames "$tmp/first.log")
kill -9 "$d_pid"
wait "$d_pid" 2>/dev/null || true
[ -s "$ck" ] || fail "no checkpoint written"
daemon second --checkpoint "$ck" --checkpoint-interval 1 --exit-on-hangup || fail "resume exit $?"
wait "$rig_pid" || true
loaded=$(field checkpoint_loaded frames "$tmp/second.log")
[ -n "$loaded" ] || fail "the checkpoint was not loaded"
# lost at most one interval (120 frames) and what one summary line lags (120)
[ "$loaded" -ge $((before - 240)) ] || fail "resumed at $loaded frames, $before were counted"
final=$(field summary frames "$tmp/second.log")
[ "$final" -gt "$loaded" ] || fail "no frames after the resume"
ok "kill -9 at $before frames, resumed at $loaded, ended with $final"

# a corrupt checkpoint: refused, set aside, a new take
printf 'X' | dd of="$ck" bs=1 seek=100 conv=notrunc 2>/dev/null
rm -f "$tmp/tty"
start_rig "$tmp/tty" --tracker fob --scale 144 --fast "$tmp/take.csv"
daemon third --checkpoint "$ck" --exit-on-hangup || fail "after a corrupt checkpoint: exit $?"
wait "$rig_pid" || true
grep -q 'event=checkpoint_refused .*checksum mismatch' "$tmp/third.log" \
    || fail "the corrupt checkpoint was not refused"
grep -q 'event=checkpoint_loaded' "$tmp/third.log" && fail "the corrupt checkpoint was loaded"
[ -f "$ck.refused" ] || fail "the corrupt checkpoint was not kept aside"
[ "$(field summary frames "$tmp/third.log")" -le 1440 ] || fail "old frames counted"
ok "corrupt checkpoint refused (checksum), kept as .refused, a new take"
