#!/bin/sh
# e2e: a CMU performance take through a calibration of the same virtual
# performer. The body is CMU subject 01's ASF (tests/data/cmu/01.asf), 21
# sensor bones. The data have no range-of-motion take of that subject, and
# the simulator's built-in exercise drives only its own bodies, so the
# calibration take is an exercise AMC written for that ASF
# (tests/e2e/amcexercise.awk: every dof of every sensor bone in turn), with
# the Flock's noise; the performance take is CMU 01_01 (jumps and turns,
# 2751 frames) on the same bones and placements, exact. Its BVH through the
# calibrated skeleton against the truth's joints (bvhcheck.awk, independent
# forward kinematics) within the calibration's error, every joint fitting.
set -eu
. tests/e2e/lib.sh
cmu=tests/data/cmu
check=tests/e2e/bvhcheck.awk
B=root,lowerback,upperback,thorax,lowerneck,upperneck,head,lfemur,ltibia,lfoot,rfemur,rtibia,rfoot
B=$B,lhumerus,lradius,lwrist,lhand,rhumerus,rradius,rwrist,rhand

awk -v bones="$B" -f tests/e2e/amcexercise.awk "$cmu/01.asf" >"$tmp/rom.amc"
"$BIN/skelcal-sim" --motion "$cmu/01.asf,$tmp/rom.amc" --bones "$B" --seed 3 --preset fob \
    --out "$tmp/cal" >/dev/null || fail "skelcal-sim: the calibration take"
"$BIN/skelcal-sim" --motion "$cmu/01.asf,$cmu/01_01.amc" --bones "$B" --seed 3 \
    --out "$tmp/perf" >/dev/null || fail "skelcal-sim: the CMU take"

# the same performer: both truths' joint centres alike (1e-9 m)
joints_of() { sed -n '/^  "joints": {/,/^  }/p' "$1" | grep -o '"c_\(child\|parent\)_m": \[[^]]*\]' |
    sed 's/.*\[//; s/\]//' | tr -d ' ' | tr ',' '\n'; }
joints_of "$tmp/cal.truth.json" >"$tmp/cal.tj"
joints_of "$tmp/perf.truth.json" >"$tmp/perf.tj"
[ "$(wc -l <"$tmp/cal.tj")" = 120 ] && [ "$(wc -l <"$tmp/perf.tj")" = 120 ] ||
    fail "truth: $(wc -l <"$tmp/cal.tj") and $(wc -l <"$tmp/perf.tj") numbers, 20 joints' centres are 120"
paste "$tmp/cal.tj" "$tmp/perf.tj" | awk '{ d = $1 - $2; if (d < 0) d = -d; if (d > 1e-9) bad = 1 } END { exit bad }' ||
    fail "the two takes' bodies differ"

# the calibration, on the truth's hierarchy (inferring it is not the question here)
sed -n '/^  "parents": {/,/}/p' "$tmp/cal.truth.json" |
    sed -n 's/^ *"\([^"]*\)": \(null\|"\([^"]*\)"\),\{0,1\}$/\1 \3/p' | awk '{ print $1, (NF > 1 ? $2 : "-") }' >"$tmp/cmu.hier"
[ "$(wc -l <"$tmp/cmu.hier")" = 21 ] || fail "hierarchy: $(cat "$tmp/cmu.hier")"
"$BIN/skelcal-solve" --quiet --hierarchy "$tmp/cmu.hier" --report "$tmp/cal.json" "$tmp/cal.csv" ||
    fail "calibration"
joints=$(grep -c '"c_child_m": \[' "$tmp/cal.json")
[ "$joints" = 20 ] || fail "calibration: $joints joints"
# the calibration's error at each joint: 3 sigma of every joint on its chain
# to the root, summed; the worst
tol_mm=$(awk '/^    \{"child": "/ { split($0, q, "\""); c = q[4]; p = q[8] }
    c != "" && match($0, /"sigma_m": [0-9.e-]+/) { s[c] = substr($0, RSTART + 11, RLENGTH - 11); par[c] = p; c = "" }
    END { for (j in s) { t = 0; for (k = j; k in s; k = par[k]) t += 3 * s[k]; if (t > w) w = t }
          printf "%.3f", 1e3 * w }' "$tmp/cal.json")
awk -v t="$tol_mm" 'BEGIN { exit !(t > 1 && t < 100) }' || fail "calibration: error bound $tol_mm mm"

"$BIN/skelcal-solve" --skeleton "$tmp/cal.json" --report "$tmp/perf.json" --bvh "$tmp/perf.bvh" \
    "$tmp/perf.csv" >"$tmp/perf.out" 2>"$tmp/perf.err" || fail "skelcal-solve --skeleton"
[ ! -s "$tmp/perf.err" ] || fail "perf: $(cat "$tmp/perf.err")"
set -- $(awk -f "$check" "$tmp/perf.truth.json" "$tmp/perf.csv" "$tmp/perf.bvh") || fail "bvhcheck"
[ "$2" -gt 50000 ] || fail "only $2 joint positions compared"
awk -v w="$1" -v t="$tol_mm" 'BEGIN { exit !(w <= t) }' ||
    fail "BVH joints $1 mm from the truth, more than the calibration's $tol_mm mm"
fits=$(grep -c '"fits": true' "$tmp/perf.json" || true)
[ "$fits" = "$joints" ] || fail "$fits of $joints joints fit"
grep -q '"moved": \[\]' "$tmp/perf.json" || fail "a sensor reported moved"
grep -q '"frames": 2751,' "$tmp/perf.json" || fail "the take's frames"
ok "CMU 01_01 through a calibration of subject 01's body: BVH joints within $1 mm of the truth ($2 compared; the calibration's error $tol_mm mm), $fits of $joints joints fit"
