#!/bin/sh
# e2e: skelcald --skeleton, a live take through an earlier skeleton. One
# take, one answer: the daemon's report (past its provenance), BVH and
# residual log equal skelcal-solve --skeleton on the daemon's capture; its
# last joint_fit status lines carry the rms the residual log gives,
# recomputed here. A sensor re-taped 15 mm before the take is named in a
# sensor_moved line with its shift against the simulator's truth; a take
# whose sensors are not the skeleton's is refused with exit 2.
set -eu
. tests/e2e/lib.sh

"$BIN/skelcal-sim" --motion exercise --preset fob --out "$tmp/cal" >/dev/null
"$BIN/skelcal-solve" --quiet --report "$tmp/cal.json" "$tmp/cal.csv" || fail "calibration"
joints=$(grep -c '"c_child_m": \[' "$tmp/cal.json")

# take NAME SIM-ARGS...: simulated, played by the rig as a Flock into the
# daemon through the skeleton, with its capture, report, BVH and residuals
take() {
    n=$1
    shift
    "$BIN/skelcal-sim" --frames 2400 --transmitter 0.75,-0.385,0.31 "$@" --out "$tmp/$n" >/dev/null
    S=$(sed -n '/^time,/,$p' "$tmp/$n.csv" | sed -n '2,16p' | cut -d, -f2 | paste -sd, -)
    start_rig "$tmp/$n.tty" --tracker fob --scale 72 --fast "$tmp/$n.csv"
    timeout 120 "$BIN/skelcald" --port "$tmp/$n.tty" --tracker fob --sensors "$S" \
        --skeleton "$tmp/cal.json" --capture "$tmp/$n.fob" --report "$tmp/$n.json" \
        --bvh "$tmp/$n.bvh" --residuals "$tmp/$n.res.csv" --status "$tmp/$n.log" \
        --exit-on-hangup --retries 2 2>"$tmp/$n.err" || fail "$n: skelcald exit $?"
    wait "$rig_pid" || fail "$n: the rig"
    "$BIN/skelcal-solve" --quiet --skeleton "$tmp/cal.json" --report "$tmp/$n.off.json" \
        --bvh "$tmp/$n.off.bvh" --residuals "$tmp/$n.off.res.csv" "$tmp/$n.fob" 2>/dev/null ||
        fail "$n: skelcal-solve --skeleton on the capture"
    sed -n '/^  "frames"/,$p' "$tmp/$n.json" >"$tmp/$n.live.part"
    sed -n '/^  "frames"/,$p' "$tmp/$n.off.json" >"$tmp/$n.off.part"
    [ "$(grep -c '"worst_time_s"' "$tmp/$n.live.part")" = "$joints" ] || fail "$n: the report's fit"
    diff "$tmp/$n.live.part" "$tmp/$n.off.part" >"$tmp/$n.diff.log" ||
        fail "$n: the daemon's report differs from skelcal-solve --skeleton on its capture"
    cmp -s "$tmp/$n.bvh" "$tmp/$n.off.bvh" || fail "$n: the BVHs differ"
    cmp -s "$tmp/$n.res.csv" "$tmp/$n.off.res.csv" || fail "$n: the residual logs differ"
    grep -q '"hierarchy": "skeleton"' "$tmp/$n.json" || fail "$n: settings"
}

# ---- 1. a walk: live = offline, every joint fits -----------------------
take walk --motion walk
s="$tmp/walk.log"
grep -q 'event=stopped frames=2400 .*exit=0' "$s" || fail "walk: no clean stop"
! grep -q 'event=sensor_moved ' "$s" || fail "walk: a sensor named moved"
! grep -q 'event=joint_status ' "$s" || fail "walk: calibration lines in a take through a skeleton"
[ "$(grep -c '"fits": true' "$tmp/walk.json")" = "$joints" ] || fail "walk: not every joint fits"
# the last joint_fit line of each joint against the residual log, recomputed
awk -F, 'NR > 1 { s[$2] += $4 * $4; n[$2]++; if ($4 > m[$2]) m[$2] = $4 }
    END { for (j in s) printf "%s %d %.2f %.2f\n", j, n[j], 1e3 * sqrt(s[j] / n[j]), 1e3 * m[j] }' \
    "$tmp/walk.res.csv" | sort >"$tmp/fit.log"
grep 'event=joint_fit ' "$s" | tail -n "$joints" | tr ' ' '\n' |
    awk -F= '$1 == "joint" { j = $2 } $1 == "frames" { n = $2 } $1 == "rms_mm" { r = $2 }
        $1 == "max_mm" { m = $2 } $1 == "fits" { if ($2 != "yes") bad = 1; printf "%s %d %s %s\n", j, n, r, m }
        END { exit bad }' | sort >"$tmp/fit.lines" || fail "walk: a joint_fit line says fits=no"
[ "$(wc -l <"$tmp/fit.lines")" = "$joints" ] || fail "walk: $(wc -l <"$tmp/fit.lines") joint_fit lines"
cmp -s "$tmp/fit.log" "$tmp/fit.lines" ||
    fail "walk: joint_fit lines differ from the residual log: $(diff "$tmp/fit.log" "$tmp/fit.lines" | head -4)"
ok "walk through the skeleton live: report, BVH and residual log = skelcal-solve --skeleton on the capture; $joints joint_fit lines = the residual log's rms and worst"

# ---- 2. l_hand re-taped 15 mm before the take ---------------------------
take moved --motion walk --slip l_hand:0:15
s="$tmp/moved.log"
[ "$(grep -c 'event=sensor_moved ' "$s")" = 1 ] || fail "moved: $(grep -c 'event=sensor_moved ' "$s") sensor_moved lines"
line=$(grep 'event=sensor_moved ' "$s")
echo "$line" | grep -q ' sensor=l_hand .* seen=persistently ' || fail "moved: $line"
shift_mm=$(echo "$line" | tr ' ' '\n' | sed -n 's/^shift_mm=//p')
within "$shift_mm" 15 3 || fail "moved: shift $shift_mm mm, not 15 +- 3"
# its direction: the truth's wrist centre in l_hand's frame, after minus before
truth() { grep "$1" -A200 "$tmp/moved.truth.json" | grep -o '"l_hand": {"parent": "l_forearm", "c_child_m": \[[^]]*\]' |
    head -n 1 | sed 's/.*\[//; s/\]//; s/,//g'; }
vec=$(echo "$line" | tr ' ' '\n' | sed -n 's/^shift_sensor_mm=//p' | tr ',' ' ')
d=$(echo "$(truth '"joints": {') $(truth '"joints_after": {') $vec" |
    awk 'NF == 9 { print sqrt((1e3 * ($4 - $1) - $7) ^ 2 + (1e3 * ($5 - $2) - $8) ^ 2 + (1e3 * ($6 - $3) - $9) ^ 2) }')
[ -n "$d" ] && within "$d" 0 3 || fail "moved: shift ($vec) mm is $d mm from the truth's"
grep -q '"moved": \[$' "$tmp/moved.json" &&
    [ "$(grep -c '{"sensor": "l_hand", "shift_m": .*"reestimated": false' "$tmp/moved.json")" = 1 ] ||
    fail "moved: the report's moved"
ok "l_hand re-taped: one sensor_moved line, $shift_mm mm, $d mm from the truth's shift; live = offline"

# ---- 3. sensors that are not the skeleton's -----------------------------
S=$(echo "$S" | sed 's/,head,/,skull,/')
start_rig "$tmp/x.tty" --tracker fob --scale 72 --fast "$tmp/walk.csv"
set +e
"$BIN/skelcald" --port "$tmp/x.tty" --tracker fob --sensors "$S" --skeleton "$tmp/cal.json" \
    --report "$tmp/x.json" --status "$tmp/x.log" 2>"$tmp/x.err"
rc=$?
set -e
[ "$rc" = 2 ] || fail "renamed sensor: exit $rc, not 2"
[ "$(wc -l <"$tmp/x.err")" = 1 ] && grep -q -- "--sensors: sensor skull is not in the skeleton" "$tmp/x.err" ||
    fail "renamed sensor: $(cat "$tmp/x.err")"
[ ! -e "$tmp/x.json" ] || fail "renamed sensor: a report written"
set +e
"$BIN/skelcald" --port "$tmp/x.tty" --tracker fob --skeleton "$tmp/cal.json" \
    --checkpoint "$tmp/x.ckpt" 2>"$tmp/y.err" >/dev/null
rc=$?
set -e
[ "$rc" = 2 ] && grep -q -- "--skeleton and --checkpoint exclude each other" "$tmp/y.err" ||
    fail "--skeleton with --checkpoint: $rc $(head -n 1 "$tmp/y.err")"
ok "sensors not the skeleton's refused with exit 2"
