#!/bin/sh
# e2e: skelcal-console on a take through a given skeleton (skelcald
# --skeleton) with l_hand re-taped 15 mm before it. The console, following
# the daemon's status file under tmux while the take runs, and its plain
# text on the same lines afterwards, show the MOVED alert naming the sensor
# and the shift of its sensor_moved line, and one fit row per joint whose
# numbers and verdict are its last joint_fit line's, recomputed here.
set -eu
. tests/e2e/lib.sh

"$BIN/skelcal-sim" --motion exercise --preset fob --out "$tmp/cal" >/dev/null
"$BIN/skelcal-solve" --quiet --report "$tmp/cal.json" "$tmp/cal.csv" || fail "calibration"
"$BIN/skelcal-sim" --frames 2400 --transmitter 0.75,-0.385,0.31 --motion walk \
    --slip l_hand:0:15 --out "$tmp/take" >/dev/null
S=$(sed -n '/^time,/,$p' "$tmp/take.csv" | sed -n '2,16p' | cut -d, -f2 | paste -sd, -)
s="$tmp/status.log"
: >"$s"

live=0
if command -v tmux >/dev/null 2>&1; then
    live=1
    export TMUX_TMPDIR="$tmp" # a tmux server of our own, gone with $tmp
    tm() { tmux -f /dev/null "$@"; }
    trap 'tm kill-server 2>/dev/null || true; cleanup' EXIT INT TERM
    tm new-session -d -s main -x 120 -y 40 "env TERM=xterm-256color $BIN/skelcal-console $s; sleep 60"
fi
start_rig "$tmp/tty" --tracker fob --scale 72 --fast "$tmp/take.csv"
timeout 120 "$BIN/skelcald" --port "$tmp/tty" --tracker fob --sensors "$S" \
    --skeleton "$tmp/cal.json" --status "$s" --exit-on-hangup --retries 2 \
    >"$tmp/daemon.out" 2>"$tmp/daemon.err" || fail "skelcald exit $?"
wait "$rig_pid" || fail "the rig"
grep -q 'event=stopped .*exit=0' "$s" || fail "no clean stop"
[ "$(grep -c 'event=sensor_moved ' "$s")" = 1 ] || fail "$(grep -c 'event=sensor_moved ' "$s") sensor_moved lines"
moved=$(grep 'event=sensor_moved ' "$s")
sensor=$(echo "$moved" | tr ' ' '\n' | sed -n 's/^sensor=//p')
shift_mm=$(echo "$moved" | tr ' ' '\n' | sed -n 's/^shift_mm=//p')
[ "$sensor" = l_hand ] || fail "the daemon named $sensor, not l_hand"
! grep -q 'event=joint_fit .* frames=0 ' "$s" || fail "a joint_fit line for a joint with no data"

# the rows the last joint_fit line of each joint gives, as the console lays
# them out (at 120 columns: the name in 24)
joints=$(grep -c '"c_child_m": \[' "$tmp/cal.json")
grep 'event=joint_fit ' "$s" | tail -n "$joints" | tr ' ' '\n' |
    awk -F= '$1 == "joint" { j = $2 } $1 == "frames" { n = $2 } $1 == "rms_mm" { r = $2 }
        $1 == "max_mm" { m = $2 } $1 == "worst_s" { w = $2 } $1 == "shift_mm" { d = $2 }
        $1 == "tol_mm" { t = $2 }
        $1 == "fits" { printf "%s %s %6.2f %6.2f %6.2f %6.2f %8.3f %7d\n", j, $2 == "yes" ? "fits  " : "NO FIT", r, d, t, m, w, n }' \
        >"$tmp/want.rows"
[ "$(wc -l <"$tmp/want.rows")" = "$joints" ] || fail "$(wc -l <"$tmp/want.rows") joint_fit lines, not $joints"
grep -q '^l_hand NO FIT ' "$tmp/want.rows" || fail "the daemon says l_hand's joint still fits"
misfits=$(grep -c ' NO FIT ' "$tmp/want.rows")

# check_view FILE WHAT: the alert, the verdict and every joint's row
check_view() {
    v=$1
    grep -q "^! MOVED $sensor moved $shift_mm mm at [0-9:]\{8\} (in 3 solves in a row; " "$v" ||
        { cat "$v"; fail "$2: no MOVED alert naming $sensor and $shift_mm mm"; }
    grep -q "skeleton: $misfits of $joints joints do not fit: .*l_hand" "$v" ||
        { cat "$v"; fail "$2: not $misfits of $joints joints flagged"; }
    while read -r j rest; do
        grep -q "^ *$j  *$rest\$" "$v" || { cat "$v"; fail "$2: $j's row is not '$rest'"; }
    done <"$tmp/want.rows"
}
if [ "$live" = 1 ]; then
    i=0
    until tm capture-pane -p -t main >"$tmp/live.txt" && grep -q 'STOPPED' "$tmp/live.txt"; do
        i=$((i + 1))
        [ $i -gt 100 ] && { cat "$tmp/live.txt"; fail "the console did not show the stop"; }
        sleep 0.1
    done
    check_view "$tmp/live.txt" "live"
    # acknowledged, it goes
    tm send-keys -t main a
    i=0
    while tm capture-pane -p -t main >"$tmp/live.txt" && grep -q '^! MOVED' "$tmp/live.txt"; do
        i=$((i + 1))
        [ $i -gt 100 ] && fail "the MOVED alert stayed after 'a'"
        sleep 0.1
    done
    ok "live console: MOVED $sensor $shift_mm mm until acknowledged, $joints fit rows ($misfits not fitting) = the last joint_fit lines"
fi
COLUMNS=120 "$BIN/skelcal-console" <"$s" >"$tmp/plain.out" || fail "plain exit $?"
# the last screen printed
awk '/^skelcal-console / { n = 0 } { row[n++] = $0 } END { for (i = 0; i < n; i++) print row[i] }' \
    "$tmp/plain.out" >"$tmp/last.txt"
check_view "$tmp/last.txt" "plain"
ok "plain text: MOVED $sensor $shift_mm mm, $joints fit rows = the last joint_fit lines"
