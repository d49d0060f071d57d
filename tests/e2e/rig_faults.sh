#!/bin/sh
# e2e: the rig's wire faults on every tracker, through a pty into the daemon:
# bit flips of any bit and dropped bytes at 1e-3, duplicated bytes, a stuck
# byte, neighbouring records swapped, records cut short at the end of a write.
# On a 12 s walk (fob preset; the transmitter at the centre of the walk, so
# every sensor stays within 72 in): the daemon keeps running, counts no more
# frames than were sent (no phantom frame), and every joint stays within
# 0.5 mm of the clean run of the same take. The Liberty's records are 63
# bytes, so many more of them are hit, and with all the faults together
# grossly corrupted records get through in the first seconds, before the
# joints can judge: the frames held then and judged once the joints settle
# (skelcal/outlier.h) take them back out.
set -eu
. tests/e2e/lib.sh
"$BIN/skelcal-sim" --model human --motion walk --frames 1440 --preset fob --seed 5 \
    --transmitter 0.9,0,0 --out "$tmp/take" >/dev/null || fail "simulator"
all=$(human_sensors)
human_hier "$tmp/all.hier"
# the Fastrak's four stations: pelvis, chest, head, l_upperarm
awk -F, '/^#/ || /^time/ || $2 == "pelvis" || $2 == "chest" || $2 == "head" || $2 == "l_upperarm"' \
    "$tmp/take.csv" >"$tmp/four.csv"
printf 'pelvis -\nchest pelvis\nhead chest\nl_upperarm chest\n' >"$tmp/four.hier"
faults=drop=0.001,flip=0.001,dup=0.0005,swap=0.002,cut=0.002,stuck=20@5,seed=7

for tracker in fob fastrak liberty; do
    csv=$tmp/take.csv sensors=$all hier=$tmp/all.hier joints="chest head l_upperarm l_forearm l_hand r_upperarm r_forearm r_hand l_thigh l_shank l_foot r_thigh r_shank r_foot"
    [ $tracker = fastrak ] && csv=$tmp/four.csv sensors=pelvis,chest,head,l_upperarm \
        hier=$tmp/four.hier joints="chest head l_upperarm"
    extra=""
    [ $tracker = fob ] && extra="--scale 72"
    for run in clean faulty; do
        rm -f "$tmp/tty"
        if [ $run = clean ]; then
            # shellcheck disable=SC2086
            start_rig "$tmp/tty" --tracker $tracker $extra --fast "$csv"
        else
            # twice real time: the joints must be solved during the take to judge
            # shellcheck disable=SC2086
            start_rig "$tmp/tty" --tracker $tracker $extra --rate 240 --faults $faults "$csv"
        fi
        timeout 120 "$BIN/skelcald" --port "$tmp/tty" --tracker $tracker --sensors "$sensors" \
            --hierarchy "$hier" --status "$tmp/$tracker-$run.log" --report "$tmp/$tracker-$run.json" \
            --exit-on-hangup --retries 2 || fail "$tracker $run: skelcald exit $?"
        wait "$rig_pid" || fail "$tracker $run: rig"
    done
    grep -q 'duplicated' "$tmp/rig.err" || fail "$tracker: the rig's summary"
    for what in dropped flipped duplicated stuck "records swapped" cut; do
        n=$(sed -n "s/.* \([0-9]*\) $what.*/\1/p" "$tmp/rig.err")
        [ "${n:-0}" -gt 0 ] || fail "$tracker: no bytes $what"
    done
    frames=$(field summary frames "$tmp/$tracker-faulty.log")
    [ "$frames" -le 1440 ] || fail "$tracker: $frames frames from 1440 sent"
    [ "$frames" -gt 1300 ] || fail "$tracker: only $frames of 1440 frames"
    worst=0
    for j in $joints; do
        for side in c_child_m c_parent_m; do
            a=$(centre_mm "$tmp/$tracker-clean.json" $j $side)
            b=$(centre_mm "$tmp/$tracker-faulty.json" $j $side)
            [ -n "$a" ] && [ -n "$b" ] || fail "$tracker: $j has no centre"
            worst=$(echo "$a $b $worst" | awk -F'[ ,]' '{ d = sqrt(($1-$4)^2 + ($2-$5)^2 + ($3-$6)^2);
                print (d > $7 ? d : $7) }')
        done
    done
    within "$worst" 0 0.5 || fail "$tracker: a joint moved $worst mm under faults"
    ok "$tracker: $(tail -n 1 "$tmp/rig.err" | sed 's/.*faults: //'); $frames of 1440 frames; joints within $worst mm"
done
