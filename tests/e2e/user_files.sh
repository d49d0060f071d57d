#!/bin/sh
# e2e: the user's files are never lost or corrupted, and bad input and bad
# settings are refused at once with one line saying what is wrong. One block
# per kind of mistake a new user makes; where data were at risk, the old
# files are compared byte for byte afterwards.
set -eu
. tests/e2e/lib.sh
walk=tests/data/real/ktk_walk.csv
sensors=pelvis,l_femur,l_tibia,l_foot,r_femur,r_tibia,r_foot
# expect CODE FILE PATTERN CMD...: CMD exits CODE and its stderr (FILE)
# holds PATTERN (a fixed string) on one line
expect() {
    code=$1 err=$2 pat=$3
    shift 3
    set +e
    "$@" >"$err.out" 2>"$err"
    rc=$?
    set -e
    [ "$rc" = "$code" ] || fail "$*: exit $rc, not $code ($(head -c 300 "$err"))"
    grep -qF -- "$pat" "$err" || fail "$*: no '$pat' in: $(head -c 300 "$err")"
}
keep() { # FILE...: a copy of each to compare with later
    for f in "$@"; do cp "$f" "$f.orig"; done
}
intact() { # FILE...: byte for byte as kept
    for f in "$@"; do cmp -s "$f" "$f.orig" || fail "$f was changed"; done
}

# ---- 1. a daemon that never gets its device -----------------------------
# the previous take's files
cp tests/data/fob/ktk_walk.fob "$tmp/take.fob"
cp tests/data/fob/ktk_walk.fob.meta "$tmp/take.fob.meta"
"$BIN/skelcal-solve" --quiet --report "$tmp/take.json" --bvh "$tmp/take.bvh" \
    --residuals "$tmp/take.res.csv" "$tmp/take.fob" || fail "solve the previous take"
keep "$tmp/take.fob" "$tmp/take.fob.meta" "$tmp/take.json" "$tmp/take.bvh" "$tmp/take.res.csv"
set -- --port "$tmp/no-such-tty" --tracker fob --sensors "$sensors" --capture "$tmp/take.fob" \
    --report "$tmp/take.json" --bvh "$tmp/take.bvh" --residuals "$tmp/take.res.csv" --retries 0
expect 2 "$tmp/1a.err" "skelcald: --capture $tmp/take.fob: $tmp/take.fob exists (a previous take?)" \
    "$BIN/skelcald" "$@"
# told to overwrite, but the device never comes: nothing is replaced
set +e
"$BIN/skelcald" "$@" --overwrite >"$tmp/1b.log" 2>"$tmp/1b.err"
rc=$?
set -e
[ "$rc" = 3 ] || fail "no device: exit $rc, not 3"
intact "$tmp/take.fob" "$tmp/take.fob.meta" "$tmp/take.json" "$tmp/take.bvh" "$tmp/take.res.csv"
grep -q 'event=stopped frames=0 report_not_written=' "$tmp/1b.log" || fail "stopped line: report_not_written"
grep -q 'event=stopped .* report=' "$tmp/1b.log" && fail "stopped line names a report"
grep -q 'event=outputs' "$tmp/1b.log" && fail "an outputs line without outputs"
grep -qF "report not written (no frames): $tmp/take.json left as it was" "$tmp/1b.err" \
    || fail "not said that the report was left alone"
grep -qF "BVH, residual log and plots not written (no frames): the old files left as they were" \
    "$tmp/1b.err" || fail "not said that the BVH and residual log were left alone"
ls "$tmp"/*.tmp 2>/dev/null && fail "a temporary file left behind"
ok "1: no device: exit 3, capture, .meta, report, BVH, residuals byte for byte as they were"

# ---- 2. an output that is the input, or another output -------------------
cp "$walk" "$tmp/in.csv"
ln "$tmp/in.csv" "$tmp/hardlink.csv"
keep "$tmp/in.csv"
for opt in --report --bvh --residuals; do
    expect 2 "$tmp/2.err" "skelcal-solve: $opt $tmp/in.csv is the input INPUT ($tmp/in.csv)" \
        "$BIN/skelcal-solve" --quiet $opt "$tmp/in.csv" "$tmp/in.csv"
    intact "$tmp/in.csv"
done
expect 2 "$tmp/2.err" "skelcal-solve: --bvh $tmp/hardlink.csv is the input INPUT" \
    "$BIN/skelcal-solve" --quiet --bvh "$tmp/hardlink.csv" "$tmp/in.csv"
expect 2 "$tmp/2.err" "skelcal-solve: --report $tmp/in.csv is the input" \
    "$BIN/skelcal-solve" --quiet --report "$tmp/in.csv" --bvh "$tmp/x.bvh" "$tmp/in.csv"
[ -e "$tmp/x.bvh" ] && fail "a BVH written although the run was refused"
expect 2 "$tmp/2.err" "skelcal-solve: --report $tmp/out.json and --bvh $tmp/./out.json are the same file" \
    "$BIN/skelcal-solve" --quiet --report "$tmp/out.json" --bvh "$tmp/./out.json" "$tmp/in.csv"
intact "$tmp/in.csv" "$tmp/take.fob"
expect 2 "$tmp/2.err" "skelcald: --capture $tmp/take.fob and --bvh $tmp/take.fob are the same file" \
    "$BIN/skelcald" --port "$tmp/no-such-tty" --tracker fob --capture "$tmp/take.fob" \
    --bvh "$tmp/take.fob" --overwrite --retries 0
intact "$tmp/take.fob"
expect 2 "$tmp/2.err" "skelcal-solve: --report $tmp/nodir/r.json: no directory $tmp/nodir" \
    "$BIN/skelcal-solve" --quiet --report "$tmp/nodir/r.json" "$tmp/in.csv"
# a device is written in place and may take more than one output
"$BIN/skelcal-solve" --quiet --report /dev/null --bvh /dev/null "$walk" \
    || fail "--report and --bvh to /dev/null refused"
mkdir "$tmp/plots"
cp "$walk" "$tmp/plots/residuals.csv"
keep "$tmp/plots/residuals.csv"
expect 2 "$tmp/2.err" "--plots' residuals.csv $tmp/plots/residuals.csv is the input INPUT" \
    "$BIN/skelcal-solve" --quiet --plots "$tmp/plots" "$tmp/plots/residuals.csv"
intact "$tmp/plots/residuals.csv"
ok "2: an output that is the input (also by another name) or another output: exit 2, input intact"

# ---- 3. a port that is a regular file ------------------------------------
printf 'my notes\n' >"$tmp/notes.txt"
keep "$tmp/notes.txt"
expect 2 "$tmp/3.err" "skelcald: --port $tmp/notes.txt: a regular file, not a serial port" \
    "$BIN/skelcald" --port "$tmp/notes.txt" --tracker fob --retries 0
intact "$tmp/notes.txt"
# the rig's link is replaced and removed at the end: only ever a symlink
expect 2 "$tmp/3.err" "skelcal-rig: --link $tmp/notes.txt: exists and is not a symlink" \
    "$BIN/skelcal-rig" --link "$tmp/notes.txt" --tracker fob --fast "$walk"
intact "$tmp/notes.txt"
cp "$walk" "$tmp/w.csv"
keep "$tmp/w.csv"
expect 2 "$tmp/3.err" "skelcal-rig: --record $tmp/w.csv is the input INPUT" \
    "$BIN/skelcal-rig" --link "$tmp/l3" --tracker fob --fast --record "$tmp/w.csv" "$tmp/w.csv"
intact "$tmp/w.csv"
ok "3: --port a regular file, the rig's --link a regular file or --record its input: exit 2, nothing written"

# ---- 4. a sensor named twice ---------------------------------------------
expect 2 "$tmp/4.err" "skelcald: --sensors: pelvis is named twice (sensors 1 and 3)" \
    "$BIN/skelcald" --port "$tmp/no-such-tty" --tracker fob --sensors pelvis,l_femur,pelvis --retries 0
expect 2 "$tmp/4.err" "skelcal-solve: --sensors: l_shank is named twice (sensors 2 and 4)" \
    "$BIN/skelcal-solve" --quiet --sensors pelvis,l_shank,a,l_shank,b,c,d "$tmp/take.fob"
expect 2 "$tmp/4.err" "skelcal-solve: --sensors: name 2 is empty" \
    "$BIN/skelcal-solve" --quiet --sensors pelvis,,a "$tmp/take.fob"
ok "4: a sensor named twice or empty: exit 2 in skelcald and skelcal-solve, naming it"

# ---- 5. a checkpoint from another sensor set -----------------------------
start_rig "$tmp/tty" --tracker fob --scale 72 --fast --raw tests/data/fob/ktk_walk.fob
timeout 120 "$BIN/skelcald" --port "$tmp/tty" --tracker fob --sensors "$sensors" \
    --checkpoint "$tmp/ck" --status "$tmp/5.log" --exit-on-hangup --retries 2 \
    || fail "the take that makes the checkpoint: exit $?"
wait "$rig_pid" || true
[ -s "$tmp/ck" ] || fail "no checkpoint"
cp "$tmp/ck" "$tmp/ck.kept"
aside=ck.refused
for names in pelvis,l_femur,l_tibia ""; do
    cp "$tmp/ck.kept" "$tmp/ck"
    rm -f "$tmp/5b.log"
    set -- --port "$tmp/no-such-tty" --tracker fob --checkpoint "$tmp/ck" --status "$tmp/5b.log" \
        --retries 0
    [ -n "$names" ] && set -- "$@" --sensors "$names"
    "$BIN/skelcald" "$@" 2>/dev/null || true
    grep -q 'event=checkpoint_loaded' "$tmp/5b.log" && fail "checkpoint of 7 loaded for '$names'"
    if [ -n "$names" ]; then
        grep -q 'event=checkpoint_refused .*reason="checkpoint has 7 sensors, this session names 3"' \
            "$tmp/5b.log" || fail "prefix: not refused as another sensor set"
    else
        grep -q "event=checkpoint_refused .*reason=\"checkpoint's sensor 1 is pelvis, this session names none (s1)\"" \
            "$tmp/5b.log" || fail "no names: not refused"
    fi
    # kept aside, the second time beside the first; no empty one in its place
    grep -q "kept_as=$tmp/$aside\$" "$tmp/5b.log" || fail "not kept as $aside"
    cmp -s "$tmp/$aside" "$tmp/ck.kept" || fail "the refused checkpoint not kept aside intact"
    [ -e "$tmp/ck" ] && fail "a checkpoint without frames written over the refused one"
    aside=ck.refused.2
done
cmp -s "$tmp/ck.refused" "$tmp/ck.kept" || fail "the first refused checkpoint was replaced"
mv "$tmp/ck.kept" "$tmp/ck"
# the same sensors on another tracker setting: refused; the same session: loaded
cp "$tmp/ck" "$tmp/ck.kept"
"$BIN/skelcald" --port "$tmp/no-such-tty" --tracker fob --sensors "$sensors" --scale 144 \
    --checkpoint "$tmp/ck" --status "$tmp/5c.log" --retries 0 2>/dev/null || true
grep -q "event=checkpoint_refused .*reason=\"checkpoint's tracker settings (tracker=fob scale_in=0 rate_hz=0) are not this session's (tracker=fob scale_in=144 rate_hz=0)\"" \
    "$tmp/5c.log" || fail "another scale: not refused"
mv "$tmp/ck.kept" "$tmp/ck"
"$BIN/skelcald" --port "$tmp/no-such-tty" --tracker fob --sensors "$sensors" \
    --checkpoint "$tmp/ck" --status "$tmp/5d.log" --retries 0 2>/dev/null || true
[ "$(field checkpoint_loaded frames "$tmp/5d.log")" = 221 ] || fail "the same session: not loaded"
ok "5: a checkpoint of 7 sensors refused for a prefix of them, for none, for another scale; loaded by its own session"

# ---- 6. rows not used are counted by reason ------------------------------
rows=$(grep -v '^#' "$walk" | tail -n +2 | wc -l)
times=$(grep -v '^#' "$walk" | tail -n +2 | cut -d, -f1 | sort -u | wc -l)
last=$(grep -v '^#' "$walk" | tail -n 1 | cut -d, -f1)
at_last=$(grep -v '^#' "$walk" | tail -n +2 | grep -c "^$last,")
{ cat "$walk"; grep -v '^#' "$walk" | tail -n +2; } >"$tmp/two_takes.csv"
"$BIN/skelcal-solve" --quiet --report "$tmp/6.json" "$tmp/two_takes.csv" 2>"$tmp/6.err" \
    || fail "two takes: exit $?"
# the second take's rows: those at the first take's last time repeat its
# sensors (duplicates), all others go back in time
grep -qF "\"unused\": {\"time_backwards\": $((rows - at_last)), \"duplicate_sensor\": $at_last," "$tmp/6.json" \
    || fail "report: $(grep unused "$tmp/6.json"), expected $((rows - at_last)) back, $at_last duplicates"
grep -qF "\"frames\": $times," "$tmp/6.json" || fail "report frames, not $times"
grep -qF "not used: $((rows - at_last)) samples whose time went back" "$tmp/6.err" || fail "not said on stderr"
"$BIN/skelcal-solve" --quiet --report "$tmp/6b.json" "$walk" || fail "one take"
grep -qF '"unused": {"time_backwards": 0, "duplicate_sensor": 0, "sensor_out_of_range": 0, "bad_records": 0}' \
    "$tmp/6b.json" || fail "one take: unused not all 0"
ok "6: two takes concatenated: $((rows - at_last)) rows back in time, $at_last duplicates, in the report and on stderr"

# ---- 7. hierarchy files ---------------------------------------------------
printf 'pelvis -\nl_femur pelvis\nl_tibia l_femur\nl_foot l_tibia\nr_femur -\nr_tibia r_femur\nr_foot r_tibia\n' \
    >"$tmp/two_roots.hier"
expect 1 "$tmp/7.err" "hierarchy line 5: a second root r_femur (line 1: pelvis)" \
    "$BIN/skelcal-solve" --quiet --hierarchy "$tmp/two_roots.hier" --bvh "$tmp/7.bvh" "$walk"
sed 's/r_tibia/r_tibai/g' "$tmp/two_roots.hier" | sed 's/^r_femur -/r_femur pelvis/' >"$tmp/typo.hier"
expect 1 "$tmp/7.err" "the data's sensor r_tibia is not in the hierarchy, which names r_tibai: no data for it (a typo?)" \
    "$BIN/skelcal-solve" --quiet --hierarchy "$tmp/typo.hier" --bvh "$tmp/7.bvh" "$walk"
[ -e "$tmp/7.bvh" ] && fail "a BVH written from a wrong hierarchy"
printf 'pelvis -\nl_femur pelvis\n' >"$tmp/short.hier"
expect 2 "$tmp/7.err" "the session's sensor l_tibia is not in the hierarchy" \
    "$BIN/skelcald" --port "$tmp/no-such-tty" --tracker fob --sensors pelvis,l_femur,l_tibia \
    --hierarchy "$tmp/short.hier" --retries 0
ok "7: two roots and a misspelt name refused, naming the line and the name; no BVH"

# ---- 8. --scale that no Flock of Birds has --------------------------------
expect 2 "$tmp/8.err" "skelcal-solve: --scale 50: 36, 72 or 144" \
    "$BIN/skelcal-solve" --quiet --scale 50 "$tmp/take.fob"
expect 2 "$tmp/8.err" "skelcald: --scale 50: 36, 72 or 144" \
    "$BIN/skelcald" --port "$tmp/no-such-tty" --tracker fob --scale 50 --retries 0
expect 2 "$tmp/8.err" "skelcal-rig: --scale 50: 36, 72 or 144" \
    "$BIN/skelcal-rig" --link "$tmp/l" --tracker fob --scale 50 "$walk"
ok "8: --scale 50: exit 2 with the same words in skelcal-solve, skelcald and skelcal-rig"

# ---- 9. settings that can never work: at once ----------------------------
many=$(seq -s, 1 19 | sed 's/\([0-9]*\)/b\1/g')
expect 2 "$tmp/9.err" "skelcald: --sensors: 19 sensors; a Polhemus LIBERTY / PATRIOT has at most 16 stations" \
    "$BIN/skelcald" --port "$tmp/no-such-tty" --tracker liberty --sensors "$many" --retries 0
"$BIN/skelcal-sim" --model human --motion walk --frames 10 --seed 1 --out "$tmp/human" >/dev/null \
    || fail "simulator"
expect 2 "$tmp/9.err" "skelcal-rig: $tmp/human.csv: 15 sensors; a Polhemus FASTRAK has at most 4 stations" \
    "$BIN/skelcal-rig" --link "$tmp/l" --tracker fastrak --fast "$tmp/human.csv"
[ -e "$tmp/l" ] && fail "the rig made its link anyway"
mkdir "$tmp/ro"
chmod a-w "$tmp/ro"
if [ ! -w "$tmp/ro" ]; then # root writes anywhere
    expect 2 "$tmp/9.err" "skelcald: --report $tmp/ro/r.json: directory $tmp/ro is not writable" \
        "$BIN/skelcald" --port "$tmp/no-such-tty" --tracker fob --report "$tmp/ro/r.json" --retries 0
fi
expect 2 "$tmp/9.err" "skelcald: --bvh $tmp: a directory, not a file" \
    "$BIN/skelcald" --port "$tmp/no-such-tty" --tracker fob --capture "$tmp/c9" --bvh "$tmp" --retries 0
ok "9: 19 Liberty sensors, 15 Fastrak stations, an output that cannot be written: exit 2 at start"
# a daemon that refuses to start never opens the rig's pty: the rig gives up
# after --idle-timeout (exit 3, one line), not waiting for a reader forever
start_rig "$tmp/tty9" --tracker fob --idle-timeout 2 "$walk"
expect 2 "$tmp/9.err" "skelcald: --scale 50: 36, 72 or 144" \
    "$BIN/skelcald" --port "$tmp/tty9" --tracker fob --scale 50 --retries 0
rc=0
wait_for "$rig_pid" 60 || rc=$?
[ "$rc" = 3 ] || fail "the rig nobody talked to: exit $rc, not 3"
grep -qF "no host has talked to the tracker for 2 s; giving up (--idle-timeout)" "$tmp/rig.err" ||
    fail "the rig's line: $(cat "$tmp/rig.err")"
[ -e "$tmp/tty9" ] && fail "the idle rig left its link"
# a host that stops reading mid-take: the rig gives up too
start_rig "$tmp/tty9" --tracker fob --idle-timeout 2 "$walk"
"$BIN/skelcald" --port "$tmp/tty9" --tracker fob --retries 0 >"$tmp/9d.out" 2>"$tmp/9d.err" &
d9=$!
wait_line "$tmp/9d.out" "event=device_up" "the daemon did not come up"
kill -9 "$d9"
wait "$d9" 2>/dev/null || true
rc=0
wait_for "$rig_pid" 60 || rc=$?
[ "$rc" = 3 ] || fail "the rig nobody reads: exit $rc, not 3"
grep -qF "no host has read from the tracker for 2 s; giving up (--idle-timeout)" "$tmp/rig.err" ||
    fail "the rig's line: $(cat "$tmp/rig.err")"
ok "9: a daemon refusing to start, or killed mid-take: the rig gives up after --idle-timeout, exit 3"

# ---- 10. a status line longer than the limit stays logfmt -----------------
long=$(awk 'BEGIN { for (i = 0; i < 9; i++) { printf "/a b c d e f g h"; for (k = 0; k < 180; k++) printf "x" } }')
set +e
"$BIN/skelcald" --port "$tmp$long" --tracker fob --retries 0 >"$tmp/10.log" 2>/dev/null
set -e
line=$(grep 'event=device_unavailable' "$tmp/10.log")
[ -n "$line" ] || fail "no device_unavailable line"
[ "${#line}" -lt 1536 ] || fail "a line of ${#line} bytes"
echo "$line" | grep -q '" truncated=1$' || fail "cut line not closed and marked: ...$(echo "$line" | tail -c 60)"
# every quote is closed: unescaped quotes come in pairs
q=$(echo "$line" | sed 's/\\\\//g; s/\\"//g' | tr -cd '"' | wc -c)
[ $((q % 2)) = 0 ] || fail "odd number of quotes"
ok "10: a ${#line}-byte status line cut inside its quotes, closed and marked truncated=1"

# ---- 11. messages that say what is wrong ----------------------------------
expect 2 "$tmp/11.err" "skelcal-sim: --stream: 15 sensors; a Polhemus FASTRAK has at most 4 stations" \
    "$BIN/skelcal-sim" --model human --motion walk --frames 10 --seed 1 --out "$tmp/h11" \
    --stream fastrak
printf '\357\273\277' >"$tmp/bom.csv"
cat "$walk" >>"$tmp/bom.csv"
expect 1 "$tmp/11.err" "it begins with a UTF-8 byte-order mark (EF BB BF)" \
    "$BIN/skelcal-solve" --quiet "$tmp/bom.csv"
ok "11: 15 sensors on a Fastrak stream, a CSV with a byte-order mark: said in words"
