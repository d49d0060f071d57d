# lib.sh: shared by the end-to-end tests (sourced, not run).
# BIN: where the programs are (make e2e passes it); every test runs from the
# project root in a temporary directory of its own, removed on exit.
BIN=${BIN:-bin}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/skelcal-e2e.XXXXXX")
pids=""
# cleanup: the test's background processes ended (and waited for, so that
# none still writes into $tmp), then $tmp removed
cleanup() {
    for p in $pids; do { kill "$p" 2>/dev/null && wait "$p" 2>/dev/null; } || true; done
    rm -rf "$tmp"
}
trap cleanup EXIT INT TERM

fail() {
    echo "FAIL: $*" >&2
    for f in "$tmp"/*.log "$tmp"/*.err; do
        [ -f "$f" ] && { echo "--- $f" >&2; tail -n 20 "$f" >&2; }
    done
    exit 1
}
ok() { echo "ok: $*"; }

# start_rig LINK ARGS...: the rig in the background; waits for its link.
start_rig() {
    link=$1
    shift
    "$BIN/skelcal-rig" --link "$link" "$@" >"$tmp/rig.out" 2>"$tmp/rig.err" &
    pids="$pids $!"
    rig_pid=$!
    i=0
    while [ ! -e "$link" ]; do
        i=$((i + 1))
        [ $i -gt 200 ] && fail "the rig did not make $link"
        kill -0 "$rig_pid" 2>/dev/null || fail "the rig died"
        sleep 0.05
    done
}

# wait_for PID SECONDS: wait for PID (a child), killing it after SECONDS so
# that a test can fail but never hang (a rig left waiting for a reader that
# gave up); its exit status. The watchdog takes its sleep with it when the
# process ends first: none is left behind.
wait_for() {
    (
        trap 'kill $! 2>/dev/null; exit 0' TERM
        sleep "$2" &
        wait $! && kill "$1" 2>/dev/null
    ) &
    w=$!
    rc=0
    wait "$1" || rc=$?
    kill "$w" 2>/dev/null || true
    wait "$w" 2>/dev/null || true
    return $rc
}

# wait_line FILE PATTERN WHAT: wait until FILE has a line matching PATTERN
# (grep's basic regular expression); fails saying WHAT did not happen after
# 30 s
wait_line() {
    i=0
    until grep -q "$2" "$1" 2>/dev/null; do
        i=$((i + 1))
        [ $i -gt 600 ] && fail "$3"
        sleep 0.05
    done
}

# wait_socket PATH: wait until PATH is a socket (a daemon's --status
# unix:PATH); fails after 5 s
wait_socket() {
    i=0
    while [ ! -S "$1" ]; do
        i=$((i + 1))
        [ $i -gt 100 ] && fail "no status socket"
        sleep 0.05
    done
}

# field EVENT KEY FILE: the value of KEY on the last line of EVENT
field() {
    grep "event=$1 " "$3" | tail -n 1 | tr ' ' '\n' | sed -n "s/^$2=//p" | tr -d '"'
}

# within A B TOL: |A - B| <= TOL
within() {
    awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'
}

# centre_mm REPORT JOINT [c_child_m|c_parent_m]: a joint's centre from the
# report (JSON v1 as skelcal writes it: the centres on the line after the
# joint's "child"), in mm as x,y,z
centre_mm() {
    awk -v j="\"child\": \"$2\"," -v k="\"${3:-c_child_m}\": \\[" '
        index($0, j) { grab = 1; next }
        grab && match($0, k "[^]]*") {
            s = substr($0, RSTART + length(k) - 1, RLENGTH - length(k) + 1)
            split(s, v, ", ")
            printf "%.1f,%.1f,%.1f\n", 1e3 * v[1], 1e3 * v[2], 1e3 * v[3]
            exit
        }' "$1"
}

# human_hier FILE: the hierarchy of the simulator's human model (skelcal-sim
# --model human, its 15 sensors), one "child parent" a line for --hierarchy.
human_hier() {
    printf '%s\n' "pelvis -" "chest pelvis" "head chest" "l_upperarm chest" "l_forearm l_upperarm" \
        "l_hand l_forearm" "r_upperarm chest" "r_forearm r_upperarm" "r_hand r_forearm" \
        "l_thigh pelvis" "l_shank l_thigh" "l_foot l_shank" "r_thigh pelvis" "r_shank r_thigh" \
        "r_foot r_shank" >"$1"
}

# human_sensors: the same 15 sensors, comma-separated, in that order.
human_sensors() {
    human_hier /dev/stdout | cut -d' ' -f1 | paste -sd, -
}
