#!/bin/sh
# e2e: the joints' check of corrupted records runs the same live and
# offline. A 12 s walk (fob preset) through the rig's wire faults (bit flips
# and dropped bytes at 1e-3) into the daemon, as a Flock (15 birds, 72 in)
# and as a Liberty; then the daemon's capture through skelcal-solve. The
# solve cadence is take time inside the stream, so both routes judge every
# sample against the same fits: the refused samples by reason (outliers
# refused at once and those taken back from the first seconds alike) are
# equal, and so is the rest of the report. The faults must make the check
# refuse something, or the test says nothing.
set -eu
. tests/e2e/lib.sh
"$BIN/skelcal-sim" --model human --motion walk --frames 1440 --preset fob --seed 5 \
    --transmitter 0.9,0,0 --out "$tmp/take" >/dev/null || fail "simulator"
all=$(human_sensors)
human_hier "$tmp/all.hier"

for tracker in fob liberty; do
    extra=""
    [ $tracker = fob ] && extra="--scale 72"
    rm -f "$tmp/tty"
    # shellcheck disable=SC2086
    start_rig "$tmp/tty" --tracker $tracker $extra --rate 240 \
        --faults drop=0.001,flip=0.001,seed=3 "$tmp/take.csv"
    timeout 120 "$BIN/skelcald" --port "$tmp/tty" --tracker $tracker --sensors "$all" \
        --hierarchy "$tmp/all.hier" --report "$tmp/$tracker.json" --capture "$tmp/$tracker.cap" \
        --status "$tmp/$tracker.log" --exit-on-hangup --retries 2 ||
        fail "$tracker: skelcald exit $?"
    wait "$rig_pid" || fail "$tracker: rig"
    "$BIN/skelcal-solve" --quiet --hierarchy "$tmp/all.hier" --report "$tmp/$tracker.off.json" \
        "$tmp/$tracker.cap" || fail "$tracker: skelcal-solve on the capture"
    live=$(grep '^  "rejected"' "$tmp/$tracker.json") || fail "$tracker: no rejected counts live"
    off=$(grep '^  "rejected"' "$tmp/$tracker.off.json") || fail "$tracker: no rejected counts offline"
    [ "$live" = "$off" ] || fail "$tracker: refused live $live, offline $off"
    n=$(echo "$live" | sed -n 's/.*"outlier": \([0-9]*\).*/\1/p')
    [ "${n:-0}" -gt 0 ] || fail "$tracker: the faults made no outlier ($live)"
    sed -n '/^  "frames"/,$p' "$tmp/$tracker.json" >"$tmp/a.part"
    sed -n '/^  "frames"/,$p' "$tmp/$tracker.off.json" >"$tmp/b.part"
    cmp -s "$tmp/a.part" "$tmp/b.part" ||
        { diff "$tmp/a.part" "$tmp/b.part" | head -20; fail "$tracker: the capture offline reports otherwise"; }
    ok "$tracker: $(tail -n 1 "$tmp/rig.err" | sed 's/.*faults: //'); refused live = offline: $live"
done
