#!/bin/sh
# e2e: the end of a take looks back over all of it (skelcal-solve). Simulated
# takes with one slip early, before the live watch arms, hierarchy inferred
# and given, 5, 10 and 20 mm, every body in turn: found at the end, the right
# sensor, the time within 0.1 s, the shift (in the sensor's frame, from the
# simulator's truth) within 2 mm, and after the refit every joint within 1 mm
# of the same take without the slip (the slipped body's centres moved by the
# true shift; a hinge's centre anywhere on its axis). A sensor that slipped
# twice; two sensors of one joint; a transient of 3 s (start, end, shift,
# the joints fitted without it); a live slip seen 13 s late (dated back to
# its onset, its shift, its joints fitted from there). Clean takes (the
# exercise, the walk, two CMU takes, the real recordings) give none.
set -eu
. tests/e2e/lib.sh
command -v jq >/dev/null 2>&1 || fail "jq missing (tools/deps.sh test)"
cmu=../shared/data/real/cmu
[ -d "$cmu" ] || cmu=/work/shared/data/real/cmu

sim() { # PREFIX MOTION ARGS...
    out=$1 motion=$2
    shift 2
    "$BIN/skelcal-sim" --model human --motion "$motion" --preset fob --seed 7 "$@" \
        --out "$tmp/$out" >/dev/null || fail "skelcal-sim $out"
}
solve() { # PREFIX [--hierarchy FILE]
    p=$1
    shift
    "$BIN/skelcal-solve" "$tmp/$p.csv" --report "$tmp/$p.json" "$@" >"$tmp/$p.out" \
        2>"$tmp/$p.err" || fail "skelcal-solve $p"
}
hier() { # TRUTH -> the true tree, as --hierarchy reads it
    jq -r '.parents | to_entries[] | "\(.key) \(.value // "-")"' "$1"
}

# check NAME CLEAN SENSOR:TIME ...: the report of NAME has exactly these slips
# found at the end (sensor, time, shift against the truth's), and each joint
# matches CLEAN's with every slipped body's centres moved by its true shifts.
# With live=1, the slips found live instead.
check() {
    name=$1 clean=$2
    shift 2
    sel=.found_at_end
    [ "${live:-0}" = 1 ] && sel='(.found_at_end | not)'
    n=$(jq "[.slips[] | select($sel)] | length" "$tmp/$name.json")
    [ "$n" -eq $# ] || fail "$name: $n slips found at the end, want $#: $(grep slip: "$tmp/$name.out")"
    for want in "$@"; do
        s=${want%%:*} t=${want#*:}
        jq -e --arg s "$s" --argjson t "$t" '[.slips[] | select('"$sel"' and
            .sensor == $s and ((.time_s - $t) | fabs) <= 0.1)] | length == 1' \
            "$tmp/$name.json" >/dev/null ||
            fail "$name: no slip of $s at $t s within 0.1 s: $(grep slip: "$tmp/$name.out")"
        err=$(jq -r --arg s "$s" --argjson t "$t" --slurpfile truth "$tmp/$name.truth.json" '
            ($truth[0].slips[] | select(.sensor == $s and .time_s == $t)) as $tr
            | .slips[] | select('"$sel"' and .sensor == $s and ((.time_s - $t) | fabs) <= 0.1)
            | [range(3) as $a | .shift_sensor_m[$a] + $tr.shift_m * $tr.direction_sensor[$a]]
            | map(. * .) | add | sqrt * 1000' "$tmp/$name.json")
        within "$err" 0 2 || fail "$name: shift of $s off by $err mm"
    done
    # each joint against the clean take's, slipped centres moved by the truth
    worst=$(jq -r --slurpfile c "$tmp/$clean.json" --slurpfile truth "$tmp/$name.truth.json" '
        def move($body):
            [$truth[0].slips[] | select(.sensor == $body)
             | . as $sl | $sl.direction_sensor | map(. * -$sl.shift_m)]
            | reduce .[] as $v ([0, 0, 0]; [range(3) as $a | .[$a] + $v[$a]]);
        def sub($x; $y): [range(3) as $a | $x[$a] - $y[$a]];
        def norm: map(. * .) | add | sqrt;
        # a hinge has no centre along its axis ($u): the distance to its line
        def d($x; $y; $u):
            sub($x; $y) as $v
            | if $u == null then $v | norm
              else ([range(3) as $a | $v[$a] * $u[$a]] | add) as $p
                   | [range(3) as $a | $v[$a] - $p * $u[$a]] | norm end;
        [.joints[] | select(.type != "undetermined") | . as $j
         | ($c[0].joints[] | select(.child == $j.child and .parent == $j.parent)) as $k
         | (move($j.child)) as $mc | (move($j.parent)) as $mp
         | d($j.c_child_m; [range(3) as $a | $k.c_child_m[$a] + $mc[$a]]; $k.axis_child),
           d($j.c_parent_m; [range(3) as $a | $k.c_parent_m[$a] + $mp[$a]]; $k.axis_parent)]
        | max * 1000' "$tmp/$name.json")
    within "$worst" 0 1 || fail "$name: a joint $worst mm from the clean take's"
}

# the clean takes: nothing found
sim ex exercise
sim walk walk
for p in ex walk; do
    solve $p
    check $p $p
done
hier "$tmp/ex.truth.json" >"$tmp/ex.hier"
cp "$tmp/ex.csv" "$tmp/exg.csv"
cp "$tmp/ex.truth.json" "$tmp/exg.truth.json"
solve exg --hierarchy "$tmp/ex.hier"
check exg exg
for t in 01 11; do
    "$BIN/skelcal-sim" --motion "$cmu/$t.asf,$cmu/${t}_01.amc" --preset fob --seed 7 \
        --out "$tmp/cmu$t" >/dev/null || fail "skelcal-sim cmu $t"
    solve cmu$t
    check cmu$t cmu$t
done
for f in tests/data/real/*.csv; do
    n=$(basename "$f" .csv)
    "$BIN/skelcal-solve" "$f" --report "$tmp/$n.json" >"$tmp/$n.out" 2>"$tmp/$n.err" ||
        fail "skelcal-solve $f"
    [ "$(jq '[.slips[] | select(.found_at_end)] | length' "$tmp/$n.json")" -eq 0 ] ||
        fail "$f: a slip found at the end: $(grep slip: "$tmp/$n.out")"
done
ok "clean takes: no slip found at the end"

# one slip before the watch arms, every body in turn, 5, 10 and 20 mm
i=0
for s in $(jq -r '.sensors[]' "$tmp/ex.truth.json"); do
    i=$((i + 1))
    mm=$(echo "5 10 20" | cut -d' ' -f$((i % 3 + 1)))
    t=$(echo "3.5 6 8.25" | cut -d' ' -f$((i % 3 + 1)))
    sim s$i exercise --slip "$s:$t:$mm"
    solve s$i
    check s$i ex "$s:$t"
    cp "$tmp/s$i.csv" "$tmp/g$i.csv"
    cp "$tmp/s$i.truth.json" "$tmp/g$i.truth.json"
    solve g$i --hierarchy "$tmp/ex.hier"
    check g$i exg "$s:$t"
done
ok "one early slip of each body, inferred and given: found, located, refitted"

# a sensor that slipped twice; both sensors of one joint
sim twice exercise --slip r_shank:4:10 --slip r_shank:20:10
solve twice
check twice ex r_shank:4 r_shank:20
sim pair exercise --slip l_thigh:5:10 --slip l_shank:15:10
solve pair
check pair ex l_thigh:5 l_shank:15
ok "two slips of one sensor, slips of both sensors of a joint"

# a transient: 10 mm for 3 s and back (the truth: two slips, there and
# back): one step of kind transient, its start, end and shift, and the
# joints (fitted without its frames) as the clean take's
sim tr exercise --slip r_shank:10:10:1,0,0 --slip r_shank:13:10:-1,0,0
solve tr
check tr ex r_shank:10
jq -e '[.slips[] | select(.kind == "transient" and ((.end_s - 13) | fabs) <= 0.1)] | length == 1' \
    "$tmp/tr.json" >/dev/null || fail "tr: no transient ending at 13 s: $(grep transient: "$tmp/tr.out")"
grep -q '^transient: r_shank moved 10\.[0-9] mm from 10\.[0-9]* to 13\.[0-9]* s' "$tmp/tr.out" ||
    fail "tr: the table's transient line: $(grep transient: "$tmp/tr.out")"
ok "a transient of 3 s: found, start and end within 0.1 s, fitted without it"

# a live slip found late (exact data: the watch arms once the joints are
# known, long after the slip at 40 s): located at the end to its onset, its
# shift, its joints refitted from there
for p in late late0; do
    [ $p = late ] && sl="--slip l_upperarm:40:15" || sl=""
    # shellcheck disable=SC2086
    "$BIN/skelcal-sim" --model human --motion exercise --frames 6000 --rate 100 $sl \
        --transmitter 0.75,-0.385,0.31 --out "$tmp/$p" >/dev/null || fail "skelcal-sim $p"
    solve $p
done
detected=$(jq '.slips[0].detected_s' "$tmp/late.json")
awk -v d="$detected" 'BEGIN { exit !(d > 41) }' || fail "late: detected at $detected s, not late"
live=1 check late late0 l_upperarm:40
# the slipped sensor's joints fitted from the located onset on: the frames
# of the take from 40 s (exact data: every sensor in every frame)
from=$(awk -F, '$2 == "l_upperarm" && $1 + 0 >= 40' "$tmp/late.csv" | wc -l)
jq -e --argjson n "$from" '[.joints[] | select(.child == "l_upperarm" or .parent == "l_upperarm")
    | .frames == $n] | length >= 2 and all' "$tmp/late.json" >/dev/null ||
    fail "late: the slipped sensor's joints not fitted from 40 s ($from frames)"
ok "a live slip detected at $detected s: located at $(jq '.slips[0].time_s' "$tmp/late.json") s, refitted"
# ... and the daemon (the take through the rig as a Liberty, --fast): its
# live line says when it saw it, slip_located and the report the onset
sensors=$(jq -r '.sensors | join(",")' "$tmp/late.truth.json")
start_rig "$tmp/ltty" --tracker liberty --fast "$tmp/late.csv"
"$BIN/skelcald" --port "$tmp/ltty" --tracker liberty --sensors "$sensors" --capture "$tmp/lated.cap" \
    --report "$tmp/lated.json" --status "$tmp/lated.log" --exit-on-hangup --retries 2 \
    >/dev/null 2>"$tmp/lated.err" || fail "skelcald (late)"
wait "$rig_pid" || fail "late: the rig says the daemon did not read everything"
seen=$(field slip time_s "$tmp/lated.log")
[ "$(field slip_located was_s "$tmp/lated.log")" = "$seen" ] || fail "late: slip_located was_s, live $seen"
within "$(field slip_located time_s "$tmp/lated.log")" 40 0.1 || fail "late: slip_located $(grep slip_located "$tmp/lated.log")"
within "$(jq '.slips[0].time_s' "$tmp/lated.json")" 40 0.1 || fail "late: the daemon's report dates the slip $(jq '.slips[0].time_s' "$tmp/lated.json")"
ok "skelcald: the live slip seen at $seen s, slip_located at $(field slip_located time_s "$tmp/lated.log") s"

# the daemon: the rig plays an early slip into skelcald (the hierarchy given),
# which says when its slip watch armed, and looks back over its capture at
# the end: the slip on its status line and in its report
sim live exercise --slip r_shank:4:10
sensors=$(jq -r '.sensors | join(",")' "$tmp/live.truth.json")
start_rig "$tmp/tty" --tracker fob --scale 144 --rate 900 "$tmp/live.csv"
"$BIN/skelcald" --port "$tmp/tty" --tracker fob --rate 120 --sensors "$sensors" \
    --hierarchy "$tmp/ex.hier" --capture "$tmp/live.cap" --report "$tmp/live.json" \
    --exit-on-hangup --retries 3 >"$tmp/daemon.log" 2>"$tmp/daemon.err" || fail "skelcald"
grep 'event=slip ' "$tmp/daemon.log" | grep -q 'found_at_end=1' || fail "daemon: no slip line found at the end"
grep 'event=slip ' "$tmp/daemon.log" >"$tmp/live.out"
check live exg r_shank:4
# the watch armed after the slip (so not seen live); the summaries before it
# covered fewer joints than all, those after all of them
armed=$(field slip_watch from_s "$tmp/daemon.log")
[ "$(field slip_watch state "$tmp/daemon.log")" = armed ] || fail "daemon: no slip_watch armed line"
awk -v a="$armed" 'BEGIN { exit !(a > 4.0 && a < 60.0) }' || fail "daemon: slip watch from $armed s"
awk '/event=slip_watch /{ seen = 1; next }
     /event=summary / { match($0, /slip_watch=[0-9]+\/[0-9]+/)
        split(substr($0, RSTART + 11, RLENGTH - 11), v, "/")
        if (v[2] + 0 == 0) next
        if (!seen && v[1] == v[2]) bad = 1
        if (seen && v[1] != v[2]) bad = 1
        n++ }
     END { exit bad || n == 0 }' "$tmp/daemon.log" || fail "daemon: summaries disagree with slip_watch"
ok "skelcald: an early slip found looking back over its capture; slip watch from $armed s"
