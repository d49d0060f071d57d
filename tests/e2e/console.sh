#!/bin/sh
# e2e: skelcal-console under tmux on the daemon's socket. The rig plays a
# simulated 15-sensor walk with a 20 mm slip of l_shank into skelcald (done
# at 0.5 mm, so the first solves are short of it and progress shows); two
# consoles read its status socket (one is killed half-way: the daemon does not
# notice). capture-pane shows every joint row in tree order, progress reaching
# done, the slip alert naming the sensor until acknowledged, and the view at
# 80x24. Then the plain-text fallback (not a tty) on the daemon's own log.
set -eu
. tests/e2e/lib.sh
command -v tmux >/dev/null 2>&1 || { echo "skip: no tmux"; exit 0; }
"$BIN/skelcal-sim" --model human --motion walk --frames 4200 --preset fob --seed 5 \
    --slip l_shank:25:20 --out "$tmp/take" >/dev/null || fail "simulator"
sensors=$(grep -v '^#' "$tmp/take.csv" | sed -n '2,16p' | cut -d, -f2 | paste -sd, -)
human_hier "$tmp/take.hier"

export TMUX_TMPDIR="$tmp" # a tmux server of our own, gone with $tmp
sock="$tmp/status.sock"
tm() { tmux -f /dev/null "$@"; }
console="env TERM=xterm-256color $BIN/skelcal-console unix:$sock"
cap() { tm capture-pane -p -t "$1" >"$tmp/$1.txt"; }
trap 'tm kill-server 2>/dev/null || true; cleanup' EXIT INT TERM

# take: the consoles (they start first and wait for the socket), the rig,
# the daemon and a plain client (nc) keeping the lines for the checks below
take() {
    tm kill-server 2>/dev/null && sleep 0.5 || true
    rm -f "$tmp/tty" "$tmp/main.rc"
    tm new-session -d -s main -x 120 -y 40 "$console; echo console-exit=\$? >$tmp/main.rc; sleep 60"
    tm new-session -d -s other -x 80 -y 24 "$console"
    start_rig "$tmp/tty" --tracker fob --scale 144 --rate 300 "$tmp/take.csv"
    "$BIN/skelcald" --port "$tmp/tty" --tracker fob --sensors "$sensors" --hierarchy "$tmp/take.hier" \
        --status "unix:$sock" --solve-interval 0.2 --done-mm 0.5 --report "$tmp/report.json" \
        --exit-on-hangup --retries 3 >"$tmp/daemon.out" 2>"$tmp/daemon.err" &
    d_pid=$!
    pids="$pids $d_pid"
    wait_socket "$sock"
    : >"$tmp/status.log"
    if command -v nc >/dev/null 2>&1; then
        nc -U "$sock" >"$tmp/status.log" &
        pids="$pids $!"
    fi
    # mid-take: the second console sees joint rows, then goes away
    i=0
    until cap other && grep -q ' l_shank  *hinge' "$tmp/other.txt"; do
        i=$((i + 1))
        [ $i -gt 200 ] && { cat "$tmp/other.txt"; fail "the 80x24 console showed no joint rows"; }
        sleep 0.1
    done
    tm kill-session -t other
    # while the take runs: a bar on its way (part full, not done) on the first console
    partial=0
    while kill -0 "$d_pid" 2>/dev/null; do
        cap main
        grep -q '\[#\{1,19\}\.\{1,19\}\] [a-z]' "$tmp/main.txt" && partial=1
        sleep 0.1
    done
    wait "$d_pid" || fail "skelcald exit $? with consoles coming and going"
    wait "$rig_pid" || true
    sleep 1
}
take
# The daemon watches for slips between its solves (a second of take apart):
# a machine so loaded that the take reached it in one burst leaves too few
# solves to watch, and the slip goes unseen by the daemon itself. That is no
# console's doing: the take once more.
if ! grep -q 'event=slip ' "$tmp/status.log"; then
    echo "note: the daemon saw no slip (frames $(field summary frames "$tmp/status.log"), a take in bursts under load?); once more"
    take
fi
ok "a second console at 80x24 showed the rows, then was closed mid-take"
[ "$partial" = 1 ] || fail "no joint was ever seen on its way to done"
cap main
m="$tmp/main.txt"
grep -q 'STOPPED' "$m" || { cat "$m"; fail "the console did not show the stop"; }
# every body in tree order: below its parent (the hierarchy file's), inside
# the parent's subtree (no shallower row between them), one level deeper
while read -r j par; do
    case $j in '#'* | '') continue ;; esac
    n=$(grep -n "^ *$j " "$m" | head -n 1 | cut -d: -f1)
    [ -n "$n" ] || { cat "$m"; fail "no row for $j"; }
    [ "$par" = - ] && continue
    pn=$(grep -n "^ *$par " "$m" | head -n 1 | cut -d: -f1)
    [ -n "$pn" ] && [ "$pn" -lt "$n" ] || { cat "$m"; fail "$j out of tree order (not below $par)"; }
    ind() { sed -n "$1p" "$m" | sed 's/[^ ].*//' | wc -c; }
    pi=$(ind "$pn") ji=$(ind "$n")
    [ "$ji" -eq $((pi + 2)) ] || { cat "$m"; fail "$j not indented one level below $par"; }
    k=$((pn + 1))
    while [ "$k" -lt "$n" ]; do
        [ "$(ind "$k")" -gt "$pi" ] || { cat "$m"; fail "$j outside $par's subtree"; }
        k=$((k + 1))
    done
done <"$tmp/take.hier"
grep -q '^      l_forearm  *hinge ' "$m" || { cat "$m"; fail "l_forearm not indented 3 deep as a hinge"; }
# progress reached done: every joint's bar full, the take done as the daemon says
full=$(grep -c '\[####################\] done' "$m" || true)
[ "$full" = 14 ] || { cat "$m"; fail "$full of 14 joints at done"; }
grep -q "done $(field summary done "$tmp/status.log" 2>/dev/null || echo 14/14)" "$m" ||
    { cat "$m"; fail "the header's done count"; }
grep -q 'all 14 joints done' "$m" || { cat "$m"; fail "no 'all done'"; }
# the hinge's axis as the daemon wrote it
if [ -s "$tmp/status.log" ]; then
    ax=$(grep 'event=joint_status joint=l_shank ' "$tmp/status.log" | tail -n 1 |
        tr ' ' '\n' | sed -n 's/^axis_child=//p' |
        awk -F, '{ printf "axis %+.2f %+.2f %+.2f", $1, $2, $3 }')
    grep -q "l_shank .*$ax" "$m" || { cat "$m"; fail "l_shank's axis: expected $ax"; }
fi
# the slip: the alert names the sensor, the shift and what was restarted
shift_mm=$(grep 'event=slip ' "$tmp/status.log" | head -n 1 | tr ' ' '\n' | sed -n 's/^shift_mm=//p')
[ -n "$shift_mm" ] || fail "the daemon reported no slip"
grep -q "^! SLIP l_shank $shift_mm mm at .* restarted l_shank-l_thigh,l_foot-l_shank" "$m" ||
    { cat "$m"; fail "no slip alert naming l_shank"; }
ok "console at 120x40: 15 rows in tree order, progress to 14 joints done, hinge axis, slip alert (l_shank $shift_mm mm)"
# 80x24: still every row, the alert, nothing wider than the terminal
tm resize-window -t main -x 80 -y 24
# the console redraws on SIGWINCH: wait for a screen that fits (10 s at most)
i=0
while cap main && { [ "$(awk 'length > 80' "$m" | wc -l)" != 0 ] || [ "$(wc -l <"$m")" -gt 24 ]; }; do
    i=$((i + 1)); [ $i -gt 100 ] && break
    sleep 0.1
done
for j in pelvis r_foot l_hand; do
    grep -q "^ *$j " "$m" || { cat "$m"; fail "80x24: no row for $j"; }
done
grep -q '^! SLIP l_shank' "$m" || { cat "$m"; fail "80x24: the alert is gone"; }
[ "$(awk 'length > 80' "$m" | wc -l)" = 0 ] || fail "80x24: rows wider than 80"
[ "$(wc -l <"$m")" -le 24 ] || fail "80x24: more than 24 rows"
ok "resized to 80x24: rows, alert and footer fit"
# acknowledged alerts go, one key each (the slip, then the hang-up)
tm send-keys -t main a
i=0
while cap main && grep -q '^! SLIP' "$m"; do
    i=$((i + 1)); [ $i -gt 100 ] && break
    sleep 0.1
done
! grep -q '^! SLIP' "$m" || { cat "$m"; fail "the slip alert stayed after 'a'"; }
tm send-keys -t main q
wait_line "$tmp/main.rc" 'console-exit=' "the console did not quit on q"
grep -q 'console-exit=0' "$tmp/main.rc" || fail "q did not quit with 0"
ok "'a' acknowledged the alert, 'q' quit (exit 0)"

# plain text when not a terminal: the same view, printed, ending with the input
if [ -s "$tmp/status.log" ]; then
    "$BIN/skelcal-console" <"$tmp/status.log" >"$tmp/plain.out" || fail "plain exit $?"
    tail -n 40 "$tmp/plain.out" | grep -q '^  l_thigh  *ball .* done' || fail "plain: no l_thigh row"
    grep -q '^! SLIP l_shank' "$tmp/plain.out" || fail "plain: no slip alert"
    ! grep -q "$(printf '\033')" "$tmp/plain.out" || fail "plain: escape sequences"
    TERM=dumb "$BIN/skelcal-console" --plain "$tmp/status.log" >/dev/null &
    c_pid=$!
    sleep 1.5
    kill "$c_pid"
    wait "$c_pid" || true
    ok "plain text from stdin and a followed file"
fi
# colour by state on a colour terminal (done green, alerts on red), none with
# NO_COLOR; TERM=dumb on a terminal: plain text, ending with the input
if [ -s "$tmp/status.log" ]; then
    esc=$(printf '\033')
    tm new-session -d -s col -x 100 -y 30 "env TERM=xterm-256color $BIN/skelcal-console $tmp/status.log"
    tm new-session -d -s nocol -x 100 -y 30 \
        "env TERM=xterm-256color NO_COLOR=1 $BIN/skelcal-console $tmp/status.log"
    tm new-session -d -s dumb -x 100 -y 30 \
        "env TERM=dumb $BIN/skelcal-console <$tmp/status.log; echo dumb-exit=\$?; sleep 60"
    i=0
    until tm capture-pane -e -p -t col >"$tmp/col.txt" && grep -q 'r_foot' "$tmp/col.txt" &&
        tm capture-pane -e -p -t nocol >"$tmp/nocol.txt" && grep -q 'r_foot' "$tmp/nocol.txt" &&
        tm capture-pane -p -t dumb >"$tmp/dumb.txt" && grep -q 'dumb-exit=' "$tmp/dumb.txt"; do
        i=$((i + 1))
        [ $i -gt 100 ] && fail "the colour, no-colour and dumb consoles did not draw"
        sleep 0.1
    done
    # the first done row turns green (tmux writes a colour only where it changes)
    grep -Eq "${esc}\[32m +[a-z_]+ +(ball|hinge) .* done" "$tmp/col.txt" ||
        { cat -v "$tmp/col.txt"; fail "done is not green"; }
    grep -q "${esc}\[41m! SLIP l_shank" "$tmp/col.txt" || { cat -v "$tmp/col.txt"; fail "the alert is not on red"; }
    ! grep -q "${esc}\[\(3[0-7]\|4[0-7]\)m" "$tmp/nocol.txt" || { cat -v "$tmp/nocol.txt"; fail "colour with NO_COLOR"; }
    grep -Eq '^ +[a-z_]+ +(ball|hinge) .* done' "$tmp/nocol.txt" || fail "NO_COLOR: no rows"
    grep -q 'dumb-exit=0' "$tmp/dumb.txt" && grep -q '^! SLIP l_shank' "$tmp/dumb.txt" ||
        { cat "$tmp/dumb.txt"; fail "TERM=dumb: no plain text"; }
    ok "colour by state, none with NO_COLOR; TERM=dumb on a terminal prints plain text"
fi
# bad input: one line, exit status documented
"$BIN/skelcal-console" "$tmp/no-such-file" >/dev/null 2>"$tmp/bad.err" && fail "a missing file accepted"
[ "$(wc -l <"$tmp/bad.err")" = 1 ] && grep -q 'no-such-file' "$tmp/bad.err" || fail "missing file message"
set +e
"$BIN/skelcal-console" --interval 0 >/dev/null 2>&1
[ $? = 2 ] || fail "--interval 0 is a usage error (2)"
set -e
printf 'garbage\n\001\002\nts=x event=new_thing a=1\nevent=summary frames=7\n' |
    "$BIN/skelcal-console" >"$tmp/junk.out" || fail "junk input exit $?"
grep -q 'frames 7 ' "$tmp/junk.out" && grep -q '2 ignored' "$tmp/junk.out" || fail "junk input view"
ok "bad input: a missing file (exit 1), usage (exit 2), garbage lines counted and skipped"
