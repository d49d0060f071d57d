#!/bin/sh
# slip_paths.sh: the slip watch decides the same on the float path
# (SKC_PAIR_FLOAT_BLOCK=1) as on the double path. Runs test_slip of both
# builds with SKC_SLIP_DUMP (every run's counts, every event, the segment
# each restart ended and every joint at the end of the take), then holds
# the float build's lines to the double build's: the same words and
# integers (sensor named, joints restarted, frames), the same times (onset,
# detection and confirmation fall on block boundaries), and every length
# (the shift, the centres) within TOL metres (1e-6: the float path's bound
# on exact takes, include/skelcal/pair_block.h).
#
# Usage: sh tests/slip_paths.sh DOUBLE_TEST FLOAT_TEST [TOL]
set -eu
D=$1 F=$2 TOL=${3:-1e-6}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
SKC_SLIP_DUMP=$tmp/double SKC_DATA=tests/data "$D" > "$tmp/double.log" 2>&1 ||
    { cat "$tmp/double.log"; echo "slip_paths: $D failed"; exit 1; }
SKC_SLIP_DUMP=$tmp/float SKC_DATA=tests/data "$F" > "$tmp/float.log" 2>&1 ||
    { cat "$tmp/float.log"; echo "slip_paths: $F failed"; exit 1; }
awk -v tol="$TOL" -v dfile="$tmp/double" '
function num(s) { return s ~ /^-?[0-9.]+e[-+][0-9]+$/ }
{
    if ((getline d < dfile) <= 0) { print "slip_paths: the float build wrote more: " $0; bad = 1; exit }
    n = split(d, w, " ")
    if (n != NF) { print "slip_paths: differ:\n  double " d "\n  float  " $0; bad = 1; exit }
    for (i = 1; i <= NF; i++) {
        if (num($i) && num(w[i])) {
            x = $i - w[i]; if (x < 0) x = -x
            if (x > worst) worst = x
            if (x > tol) { printf "slip_paths: %s: %s vs %s (%.3g m apart, more than %s)\n", $1 " " $2, $i, w[i], x, tol; bad = 1 }
        } else if ($i != w[i]) {
            print "slip_paths: differ:\n  double " d "\n  float  " $0; bad = 1; exit
        }
    }
    lines++; if ($1 == "event") events++
}
END {
    if (!bad && (getline d < dfile) > 0) { print "slip_paths: the double build wrote more: " d; bad = 1 }
    if (!bad && events < 3) { print "slip_paths: only " events + 0 " slips to compare"; bad = 1 }
    if (bad) exit 1
    printf "slip_paths: %d lines, %d slips: the same decisions, lengths within %.2g m (at most %s)\n", lines, events, worst, tol
}' "$tmp/float"
