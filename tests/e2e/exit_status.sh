#!/bin/sh
# e2e: every program exits as its man page says: 0 on --help, 2 on a usage
# error, 1 on an input it cannot read, and on SIGTERM / SIGINT: the daemon
# stops cleanly (0 with a report after data, 1 without any), the rig and the
# batch programs die of the signal (128 + N), never claiming success.
set -eu
. tests/e2e/lib.sh
csv=tests/data/real/polhemus_90degX_clean.csv

# status CMD...: the exit status of CMD, output kept in $tmp/cmd.err
status() {
    rc=0
    "$@" >"$tmp/cmd.out" 2>"$tmp/cmd.err" || rc=$?
    echo $rc
}

# started PID NAME: wait until the background PID runs NAME (a signal sent
# before the exec would hit the forked shell and its traps, not NAME)
started() {
    i=0
    until [ "$(cat "/proc/$1/comm" 2>/dev/null)" = "$(echo "$2" | cut -c1-15)" ]; do
        i=$((i + 1))
        [ $i -gt 400 ] && fail "$2 did not start"
        sleep 0.01
    done
}

for p in skelcal-solve skelcal-sim skelcal-plot skelcal-rig skelcald; do
    [ "$(status "$BIN/$p" --help)" = 0 ] || fail "$p --help: not 0"
    [ "$(status "$BIN/$p" --no-such-option)" = 2 ] || fail "$p --no-such-option: not 2"
done
[ "$(status "$BIN/skelcald" --port "$tmp/p" --tracker fob --hemisphere up)" = 2 ] ||
    fail "skelcald --hemisphere up: not 2"
grep -q 'hemisphere up: +x, -x, +y, -y, +z or -z' "$tmp/cmd.err" || fail "skelcald --hemisphere message"
ok "--help 0, unknown option 2 in every program; a bad --hemisphere 2"

[ "$(status "$BIN/skelcal-solve" "$tmp/missing.csv")" = 1 ] || fail "solve: missing input"
[ "$(status "$BIN/skelcal-plot" "$tmp/missing.csv" "$tmp/plots")" = 1 ] || fail "plot: missing input"
[ "$(status "$BIN/skelcal-sim" --motion "$tmp/missing.bvh" --out "$tmp/x")" = 1 ] ||
    fail "sim: missing input"
[ "$(status "$BIN/skelcal-rig" --tracker fob "$tmp/missing.csv")" = 1 ] || fail "rig: missing input"
ok "unreadable input: 1 (solve, plot, sim, rig)"

# The batch programs block opening a FIFO nobody writes: SIGTERM there ends
# them before they have done anything, and they must not exit 0.
for p in solve plot sim; do
    rm -f "$tmp/in.csv" "$tmp/in.bvh"
    case $p in
    solve) mkfifo "$tmp/in.csv"; set -- "$BIN/skelcal-solve" "$tmp/in.csv" ;;
    plot) mkfifo "$tmp/in.csv"; set -- "$BIN/skelcal-plot" "$tmp/in.csv" "$tmp/plots" ;;
    sim) mkfifo "$tmp/in.bvh"; set -- "$BIN/skelcal-sim" --motion "$tmp/in.bvh" --out "$tmp/x" ;;
    esac
    "$@" >/dev/null 2>&1 &
    bp=$!
    started $bp skelcal-$p
    kill -TERM $bp
    rc=0
    wait $bp || rc=$?
    [ $rc = 143 ] || fail "skelcal-$p stopped by SIGTERM: exit $rc, not 143"
done
ok "solve, plot, sim stopped by SIGTERM: 143"

# The rig, stopped before its input has played: dies of the signal, and
# removes its link first.
for sig in TERM INT; do
    rm -f "$tmp/tty"
    start_rig "$tmp/tty" --tracker fastrak "$csv"
    kill -$sig "$rig_pid"
    rc=0
    wait "$rig_pid" || rc=$?
    want=143
    [ $sig = INT ] && want=130
    [ $rc = $want ] || fail "rig stopped by SIG$sig before the take: exit $rc, not $want"
    [ ! -e "$tmp/tty" ] || fail "rig stopped by SIG$sig left its link"
    grep -q ' 0 frames' "$tmp/rig.err" || fail "rig summary: $(cat "$tmp/rig.err")"
done
ok "rig stopped by SIGTERM / SIGINT before the take: 143 / 130, link removed"

# The daemon stopped before any data (the port never appears): 1.
"$BIN/skelcald" --port "$tmp/nothing" --tracker fastrak --sensors a,b --report "$tmp/none.json" \
    --retries 1000 >"$tmp/d0.log" 2>&1 &
dp=$!
# its first status line comes after its signal handlers are in place
wait_line "$tmp/d0.log" 'event=started' "skelcald did not start"
kill -TERM $dp
rc=0
wait $dp || rc=$?
[ $rc = 1 ] || fail "skelcald stopped before data: exit $rc, not 1"
grep -q 'event=stopped frames=0 report_not_written=[^ ]*none.json exit=1' "$tmp/d0.log" || fail "skelcald: no stop line with report_not_written and exit=1"
ok "skelcald stopped by SIGTERM before any data: 1"

# The daemon stopped in the middle of a take: a clean stop, 0, report written.
rm -f "$tmp/tty"
start_rig "$tmp/tty" --tracker fastrak --rate 50 "$csv"
"$BIN/skelcald" --port "$tmp/tty" --tracker fastrak --sensors a,b --report "$tmp/r.json" \
    --status "$tmp/status.log" >"$tmp/d1.log" 2>&1 &
dp=$!
pids="$pids $dp"
wait_line "$tmp/status.log" 'event=frame\|event=progress\|frames=[1-9]' "skelcald got no frames"
kill -TERM $dp
rc=0
wait $dp || rc=$?
[ $rc = 0 ] || fail "skelcald stopped mid-take: exit $rc, not 0"
grep -q '"joints"' "$tmp/r.json" || fail "skelcald stopped mid-take: no report"
kill -TERM "$rig_pid" 2>/dev/null || true
rc=0
wait "$rig_pid" || rc=$?
[ $rc = 143 ] || fail "rig stopped mid-take: exit $rc, not 143"
ok "skelcald stopped by SIGTERM mid-take: 0, report written; the rig: 143"
