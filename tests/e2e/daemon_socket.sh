#!/bin/sh
# e2e: status lines on a local socket (--status unix:PATH), read by a client
# that connects while the daemon runs (as a console or a lab script would),
# and the outputs the daemon writes at the end (BVH, residual log, plots).
set -eu
. tests/e2e/lib.sh
command -v nc >/dev/null 2>&1 || { echo "skip: no nc (netcat-openbsd)"; exit 0; }
start_rig "$tmp/tty" --tracker liberty --rate 100 tests/data/real/ktk_walk.csv
"$BIN/skelcald" --port "$tmp/tty" --tracker liberty \
    --sensors pelvis,l_femur,l_tibia,l_foot,r_femur,r_tibia,r_foot --root pelvis --hemisphere +z \
    --status "unix:$tmp/status.sock" --report "$tmp/report.json" --capture "$tmp/take.lib" \
    --bvh "$tmp/take.bvh" --residuals "$tmp/res.csv" --exit-on-hangup --retries 3 &
d_pid=$!
pids="$pids $d_pid"
wait_socket "$tmp/status.sock"
nc -U "$tmp/status.sock" >"$tmp/client.log" &
nc_pid=$!
pids="$pids $nc_pid"
wait "$d_pid" || fail "skelcald exit $?"
wait "$rig_pid" || true
sleep 0.2
kill "$nc_pid" 2>/dev/null || true
c="$tmp/client.log"
grep -q 'event=summary ' "$c" || fail "the client got no summary line"
grep -q 'event=hierarchy root=pelvis' "$c" || fail "the client got no hierarchy line"
grep -q 'event=stopped frames=221 ' "$c" || fail "the client did not see the stop"
[ ! -e "$tmp/status.sock" ] || fail "the socket was left behind"
ok "socket client: $(grep -c . "$c") status lines"
grep -q '^MOTION$' "$tmp/take.bvh" || fail "no BVH"
grep -q '^Frames: 221 ' "$tmp/take.bvh" || fail "BVH frame count"
[ "$(grep -c ',l_tibia,l_femur,' "$tmp/res.csv")" = 221 ] || fail "residual log: 221 knee lines"
ok "outputs at the end: BVH with 221 frames, residual log"

# the plots from that residual log: one PNG per joint and the overview
if command -v gnuplot >/dev/null 2>&1; then
    "$BIN/skelcal-plot" "$tmp/res.csv" "$tmp/plots" >/dev/null || fail "skelcal-plot"
    for j in l_femur l_tibia l_foot r_femur r_tibia r_foot overview; do
        [ -s "$tmp/plots/$j.png" ] || fail "no plot $j.png"
        head -c 8 "$tmp/plots/$j.png" | od -An -c | grep -q 'P   N   G' || fail "$j.png is not a PNG"
    done
    ok "plots: 6 joints and the overview, PNG"
else
    echo "skip: no gnuplot (gnuplot-nox)"
fi

# names from a pose file are data, never gnuplot or shell: a joint named with
# backquotes, quotes and a dollar, an output directory with a quote in it
if command -v gnuplot >/dev/null 2>&1; then
    odd="$tmp/it's plots"
    {
        echo 'time_s,joint,parent,residual_m'
        for k in 1 2 3 4 5; do
            echo "0.0$k,\`touch $tmp/PWNED\`,pelvis,0.00$k"
            echo "0.0$k,l'knee\"\$(touch $tmp/PWNED2)\",pelvis,0.00$k"
            echo "0.0$k,l_knee,pelvis,0.00$k"
        done
    } >"$tmp/odd.csv"
    "$BIN/skelcal-plot" --title "a \`touch $tmp/PWNED3\` title" "$tmp/odd.csv" "$odd" \
        >/dev/null 2>"$tmp/plot.err" || { cat "$tmp/plot.err"; fail "skelcal-plot on odd names"; }
    [ ! -e "$tmp/PWNED" ] && [ ! -e "$tmp/PWNED2" ] && [ ! -e "$tmp/PWNED3" ] ||
        fail "a name ran a command"
    n=$(ls "$odd" | grep -c '\.png$')
    [ "$n" = 4 ] || fail "odd names: $n PNGs, expected 3 joints and the overview"
    ok "plots: names with backquotes and quotes plotted as text, nothing run"
fi
