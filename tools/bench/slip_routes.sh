#!/bin/sh
# slip_routes.sh: the slip benchmark's takes by every route a lab uses, one
# table each, every row from the same code (build/bench/slip --row):
#   inproc   the take straight into the calibrator, solving each second of
#            take time as the stream does (tools/bench/slip.c)
#   csv      its pose CSV through skelcal-solve
#   daemon   the CSV played by the rig (--fast, a Flock of Birds at 72 in)
#            into skelcald
#   capture  the daemon's capture through skelcal-solve
# The calibrator solves on the take's clock in every route and the take is
# quantised as the Flock's 14-bit words at 72 in, so the tables must agree;
# the last line says whether they do.
#
# Takes: the simulator's human walking, 60 s at 100 Hz, Flock noise and
# 3 mm skin motion, the hierarchy given; a 10 mm slip of one sensor at 45 s.
# Columns: the slip's size, the sensor found (! when another than the
# slipped one), the onset and its error, the detection delay after the
# slip, the shift and its error, false alarms (slips confirmed other than
# the one found), the worst of the slipped body's joints against the truth
# before the slip (the segment it ended) and at the end of the take.
#
# Usage: sh tools/bench/slip_routes.sh [SENSOR...]
#   (BIN: the programs, bin/; SLIP: the benchmark, build/bench/slip)
set -eu
BIN=${BIN:-bin}
SLIP=${SLIP:-build/bench/slip}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/skelcal-slip.XXXXXX")
rig=""
trap '[ -n "$rig" ] && kill $rig 2>/dev/null; rm -rf "$tmp"' EXIT INT TERM
[ $# -gt 0 ] || set -- l_upperarm r_forearm chest l_shank r_foot

routes="inproc csv daemon capture"
for r in $routes; do : >"$tmp/$r.rows"; done
for s in "$@"; do
    "$SLIP" --take "$s" "$tmp/$s"
    sensors=$(sed -n '/^time,/,$p' "$tmp/$s.csv" | sed -n '2,16p' | cut -d, -f2 | paste -sd, -)
    "$SLIP" --row inproc "$s" >>"$tmp/inproc.rows"
    "$BIN/skelcal-solve" --quiet --hierarchy "$tmp/$s.hier" --report "$tmp/$s.csv.json" "$tmp/$s.csv"
    "$SLIP" --row csv "$s" "$tmp/$s.csv.json" >>"$tmp/csv.rows"
    rm -f "$tmp/tty"
    "$BIN/skelcal-rig" --link "$tmp/tty" --tracker fob --scale 72 --fast --quiet "$tmp/$s.csv" \
        >/dev/null &
    rig=$!
    while [ ! -e "$tmp/tty" ]; do sleep 0.05; done
    "$BIN/skelcald" --port "$tmp/tty" --tracker fob --sensors "$sensors" --hierarchy "$tmp/$s.hier" \
        --report "$tmp/$s.d.json" --capture "$tmp/$s.cap" --status "$tmp/$s.log" \
        --exit-on-hangup --retries 2
    wait $rig || true
    rig=""
    "$SLIP" --row daemon "$s" "$tmp/$s.d.json" >>"$tmp/daemon.rows"
    "$BIN/skelcal-solve" --quiet --hierarchy "$tmp/$s.hier" --report "$tmp/$s.cap.json" "$tmp/$s.cap"
    "$SLIP" --row capture "$s" "$tmp/$s.cap.json" >>"$tmp/capture.rows"
done
echo "skelcal slip by route: ${*}; 10 mm at 45 s of a 60 s walk, Flock noise + 3 mm skin"
for r in $routes; do
    echo
    "$SLIP" --header
    cat "$tmp/$r.rows"
    cut -c10- "$tmp/$r.rows" >"$tmp/$r.cut"
done
cp "$tmp/inproc.cut" "$tmp/ref.cut"
# the route column aside, every route's rows against the in-process ones:
# identical, or the same within one frame (times, s) and 0.1 mm (a Flock
# stamps frames at its 100.0016 Hz, not 100)
# same ROWS REF_CUT REF_ROWS: ROWS against the reference (its rows without
# the route column, and with it): "identical", "close" or "different"
same() {
    if cut -c10- "$1" | cmp -s - "$2"; then echo identical; return; fi
    awk 'FNR == 1 { file++ }
        file == 1 { a[FNR] = $0; n = FNR; next }
        {   na = split(a[FNR], x, " "); m = split($0, y, " ")
            if (m != na) bad++
            for (i = 2; i <= m; i++) {
                tol = (i >= 5 && i <= 7) ? 0.0101 : (i == 8 || i == 9 || i >= 11) ? 0.1 : 0
                if (tol == 0 || x[i] !~ /^-?[0-9.]+$/) { if (x[i] != y[i]) bad++; continue }
                d = x[i] - y[i]; if (d < 0) d = -d; if (d > tol) bad++
            }
            rows++ }
        END { print (bad || rows != n) ? "different" : "close" }' "$3" "$1"
}
echo
summary="" differ=0
for r in csv daemon capture; do
    v=$(same "$tmp/$r.rows" "$tmp/ref.cut" "$tmp/inproc.rows")
    summary="$summary $r $v;"
    [ "$v" = different ] && differ=1
done
v=$(same "$tmp/daemon.rows" "$tmp/capture.cut" "$tmp/capture.rows")
summary="$summary daemon vs capture $v"
if [ $differ = 0 ] && [ "$v" = identical ]; then
    echo "routes agree with inproc:$summary"
else
    echo "routes DISAGREE with inproc:$summary"
    exit 1
fi
