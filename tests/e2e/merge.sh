#!/bin/sh
# e2e: skelcal-solve --merge. A take cut in two halves and merged fits as
# the whole take does (every centre, limb and placement to 1e-9 m); takes of
# different sensors are refused with exit 2.
set -eu
. tests/e2e/lib.sh
"$BIN/skelcal-sim" --motion exercise --preset fob --frames 4000 --out "$tmp/t" >/dev/null
f=$tmp/t.csv
grep '^#\|^time,' "$f" >"$tmp/head"
grep -v '^#\|^time,' "$f" >"$tmp/body"
rows=$(wc -l <"$tmp/body")
half=$((rows / 2 / 15 * 15)) # whole frames: 15 sensors a frame
{ cat "$tmp/head"; head -n "$half" "$tmp/body"; } >"$tmp/a.csv"
{ cat "$tmp/head"; tail -n +"$((half + 1))" "$tmp/body"; } >"$tmp/b.csv"
"$BIN/skelcal-solve" --quiet --report "$tmp/whole.json" "$f" || fail "whole"
"$BIN/skelcal-solve" --quiet --merge --report "$tmp/merged.json" "$tmp/a.csv" "$tmp/b.csv" ||
    fail "merge"
"$BIN/skelcal-solve" --quiet --report "$tmp/a.json" "$tmp/a.csv" || fail "half"
# every metre value of the report: centres, placements, limb lengths
nums() { grep -o '"\(c_child_m\|c_parent_m\|placement_m\)": \[[^]]*\]\|"length_m": [0-9.e-]*' "$1" |
    sed 's/^[^:]*: //; s/[][]//g' | tr ',' '\n' | tr -d ' '; }
nums "$tmp/whole.json" >"$tmp/w.n"
nums "$tmp/merged.json" >"$tmp/m.n"
nums "$tmp/a.json" >"$tmp/a.n"
n=$(wc -l <"$tmp/w.n")
[ "$n" -ge 100 ] && [ "$n" = "$(wc -l <"$tmp/m.n")" ] || fail "merge: $n values vs $(wc -l <"$tmp/m.n")"
paste "$tmp/w.n" "$tmp/m.n" | awk '{ d = $1 - $2; if (d < 0) d = -d; if (d > w) w = d }
    END { printf "%.3g\n", w; exit !(w <= 1e-9) }' >"$tmp/d" || fail "merge: differs by $(cat "$tmp/d") m"
# the half alone does differ (the check can fail)
paste "$tmp/w.n" "$tmp/a.n" | awk '{ d = $1 - $2; if (d < 0) d = -d; if (d > w) w = d }
    END { exit !(w > 1e-6) }' || fail "merge: one half already fits as the whole"
grep -q "\"frames\": $(grep -o '"frames": [0-9]*' "$tmp/whole.json" | head -n 1 | cut -d' ' -f2)," "$tmp/merged.json" ||
    fail "merge: frame count"
ok "two halves merged = the whole take within $(cat "$tmp/d") m over $n values"

sed 's/,head,/,skull,/' "$tmp/b.csv" >"$tmp/c.csv"
set +e
"$BIN/skelcal-solve" --quiet --merge --report "$tmp/x.json" "$tmp/a.csv" "$tmp/c.csv" 2>"$tmp/x.err"
rc=$?
set -e
[ "$rc" = 2 ] || fail "different sensors: exit $rc, not 2"
grep -q "sensor skull is not in the first take" "$tmp/x.err" || fail "different sensors: $(cat "$tmp/x.err")"
[ ! -e "$tmp/x.json" ] || fail "different sensors: a report written"
set +e
"$BIN/skelcal-solve" --quiet "$tmp/a.csv" "$tmp/b.csv" 2>"$tmp/y.err"
rc=$?
set -e
[ "$rc" = 2 ] && grep -q -- "--merge" "$tmp/y.err" || fail "two inputs without --merge: $rc"
ok "different sensor sets refused (exit 2)"

# ---- checkpoints beside takes -------------------------------------------
# A take through the rig into the daemon (its capture is the whole take);
# the daemon's checkpoint of the capture's first half (replayed raw) merged
# with the capture's second half equals the whole capture to 1e-9 m. The
# second half is the capture's bytes, not a CSV: a CSV of the take is not on
# the wire's 14-bit grid, so it would differ by the quantisation (1e-5 m).
"$BIN/skelcal-sim" --motion exercise --frames 3000 --rate 100 --transmitter 0.75,-0.385,0.31 \
    --out "$tmp/k" >/dev/null
S=$(sed -n '/^time,/,$p' "$tmp/k.csv" | sed -n '2,16p' | cut -d, -f2 | paste -sd, -)
daemon() { # LINK RAW-OR-CSV CHECKPOINT [DAEMON-ARGS...]
    l=$1 in=$2 ck=$3
    shift 3
    if [ "${in%.csv}" = "$in" ]; then raw=--raw; else raw=; fi
    start_rig "$tmp/$l" --tracker fob --scale 72 --fast $raw "$in"
    timeout 120 "$BIN/skelcald" --port "$tmp/$l" --tracker fob --sensors "$S" --checkpoint "$ck" \
        --status "$tmp/$l.log" --exit-on-hangup --retries 2 "$@" >/dev/null || fail "skelcald ($l)"
    wait "$rig_pid" || fail "the rig ($l)"
}
daemon tty "$tmp/k.csv" "$tmp/whole.ckpt" --capture "$tmp/k.fob"
bytes=$(wc -c <"$tmp/k.fob")
frame=$((bytes / 3000))
[ $((frame * 3000)) = "$bytes" ] || fail "capture: $bytes bytes, not 3000 whole frames"
head -c $((frame * 1200)) "$tmp/k.fob" >"$tmp/k1.fob"
tail -c +$((frame * 1200 + 1)) "$tmp/k.fob" >"$tmp/k2.fob"
grep -v '^restarts=' "$tmp/k.fob.meta" >"$tmp/k1.fob.meta"
cp "$tmp/k1.fob.meta" "$tmp/k2.fob.meta"
daemon tty1 "$tmp/k1.fob" "$tmp/k1.ckpt"
"$BIN/skelcal-solve" --quiet --report "$tmp/kw.json" "$tmp/k.fob" || fail "the whole capture"
"$BIN/skelcal-solve" --quiet --merge --report "$tmp/km.json" "$tmp/k1.ckpt" "$tmp/k2.fob" ||
    fail "merge: checkpoint + capture"
"$BIN/skelcal-solve" --quiet --merge --report "$tmp/kc.json" "$tmp/whole.ckpt" ||
    fail "merge: the whole take's checkpoint alone"
nums "$tmp/kw.json" >"$tmp/kw.n"
for m in km kc; do
    nums "$tmp/$m.json" >"$tmp/$m.n"
    [ "$(wc -l <"$tmp/kw.n")" -ge 100 ] && [ "$(wc -l <"$tmp/kw.n")" = "$(wc -l <"$tmp/$m.n")" ] ||
        fail "$m: $(wc -l <"$tmp/$m.n") values"
    paste "$tmp/kw.n" "$tmp/$m.n" | awk '{ d = $1 - $2; if (d < 0) d = -d; if (d > w) w = d }
        END { printf "%.3g\n", w; exit !(w <= 1e-9) }' >"$tmp/$m.d" ||
        fail "$m: differs from the whole capture by $(cat "$tmp/$m.d") m"
    grep -q '^  "frames": 3000,' "$tmp/$m.json" || fail "$m: frame count"
done
# the checkpoint alone is only its 1200 frames (the check can fail)
"$BIN/skelcal-solve" --quiet --merge --report "$tmp/k1.json" "$tmp/k1.ckpt" || fail "k1 alone"
grep -q '^  "frames": 1200,' "$tmp/k1.json" || fail "k1: frame count"
nums "$tmp/k1.json" | paste "$tmp/kw.n" - | awk '{ d = $1 - $2; if (d < 0) d = -d; if (d > w) w = d }
    END { exit !(w > 1e-6) }' || fail "the first half alone already fits as the whole"
ok "the daemon's checkpoint of the first half + the capture's second half = the whole capture within $(cat "$tmp/km.d") m; the whole take's checkpoint = its capture within $(cat "$tmp/kc.d") m"

refused() { # WHAT GREP ARGS...: exit 2, the line, no report
    what=$1 want=$2
    shift 2
    set +e
    "$BIN/skelcal-solve" --quiet --merge --report "$tmp/r.json" "$@" 2>"$tmp/r.err"
    rc=$?
    set -e
    [ "$rc" = 2 ] || fail "$what: exit $rc, not 2: $(cat "$tmp/r.err")"
    [ "$(wc -l <"$tmp/r.err")" = 1 ] && grep -q -- "$want" "$tmp/r.err" || fail "$what: $(cat "$tmp/r.err")"
    [ ! -e "$tmp/r.json" ] || fail "$what: a report written"
}
# another sensor set: the second half's birds named otherwise
sed 's/^sensors=\(.*\),head,/sensors=\1,skull,/' "$tmp/k2.fob.meta" >"$tmp/k3.fob.meta"
cp "$tmp/k2.fob" "$tmp/k3.fob"
refused "another sensor set" "k3.fob: sensor skull is not in the first take" "$tmp/k1.ckpt" "$tmp/k3.fob"
# another hierarchy: the checkpoint's was inferred
human_hier "$tmp/k.hier"
refused "a given hierarchy" "k1.ckpt: its hierarchy was inferred, this merge's is given" \
    --hierarchy "$tmp/k.hier" "$tmp/k1.ckpt" "$tmp/k2.fob"
# other tracker settings: the same bytes, a rate asked for
daemon tty2 "$tmp/k1.fob" "$tmp/k1r.ckpt" --rate 50
refused "other tracker settings" 'k1r.ckpt: tracker settings "tracker=fob scale_in=0 rate_hz=50", .*k1.ckpt has "tracker=fob scale_in=0 rate_hz=0"' \
    "$tmp/k1.ckpt" "$tmp/k1r.ckpt"
# a checkpoint of another tracker than the capture beside it
sed 's/^tracker=fob$/tracker=liberty/' "$tmp/k2.fob.meta" >"$tmp/k4.fob.meta"
cp "$tmp/k2.fob" "$tmp/k4.fob"
refused "another tracker" "k4.fob is of a liberty, .*k1.ckpt of a fob" "$tmp/k1.ckpt" "$tmp/k4.fob"
# a raw capture without its .meta beside a checkpoint: its format must be said
cp "$tmp/k2.fob" "$tmp/k5.bin"
refused "a capture without .meta" "say --format for .*k5.bin" "$tmp/k1.ckpt" "$tmp/k5.bin"
set +e
"$BIN/skelcal-solve" --quiet "$tmp/k1.ckpt" 2>"$tmp/r.err"
rc=$?
set -e
[ "$rc" = 2 ] && grep -q "is a checkpoint: give it with --merge" "$tmp/r.err" || fail "a checkpoint without --merge: $rc"
ok "checkpoints of another sensor set, hierarchy, tracker settings or tracker refused (exit 2, one line)"
