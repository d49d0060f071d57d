#!/bin/sh
# e2e: the helpers of lib.sh leave no process behind them: wait_for's
# watchdog (its sleep) once the waited process has ended, either way, and
# start_rig's rig once the test exits.
set -eu
. tests/e2e/lib.sh

# watchdog_left SECONDS: whether a watchdog sleeping SECONDS is still there
# (a duration no other process uses: this test's pid in it)
watchdog_left() {
    ps -eo args= | grep -qx "sleep $1"
}

# the waited process ends first: its status, and the watchdog gone with it
long="3599.$$"
sh -c 'sleep 0.2; exit 7' &
rc=0
wait_for $! "$long" || rc=$?
[ "$rc" = 7 ] || fail "wait_for: exit status $rc, not the waited process's 7"
sleep 0.2
watchdog_left "$long" && fail "wait_for: its watchdog (sleep $long) is left behind"
ok "wait_for: the waited process's status; no watchdog left behind"

# the watchdog ends it: killed, and nothing left
sleep "3598.$$" &
rc=0
wait_for $! 0.3 || rc=$?
[ "$rc" -gt 128 ] || fail "wait_for: a process past its time ended with $rc, not a signal"
watchdog_left "3598.$$" && fail "wait_for: the process past its time is still there"
ok "wait_for: a process past its time killed (status $rc)"

# start_rig's rig is gone once the test using it has exited (the cleanup trap)
pidf="$tmp/rig.pid"
(
    . tests/e2e/lib.sh
    "$BIN/skelcal-sim" --model human --motion exercise --frames 50 --rate 100 --out "$tmp/t" >/dev/null ||
        fail "skelcal-sim"
    start_rig "$tmp/tty" --tracker liberty --idle-timeout 3597 "$tmp/t.csv"
    echo "$rig_pid" >"$pidf"
) || fail "a test with a rig"
rig=$(cat "$pidf")
sleep 0.2
# gone, or dead and not yet reaped by whoever inherited it
case $(ps -o stat= -p "$rig" 2>/dev/null || true) in
"" | Z*) ;;
*) fail "start_rig: the rig ($rig) outlived its test" ;;
esac
ok "start_rig: the rig ended with its test"
