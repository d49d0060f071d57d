#!/bin/sh
# e2e: one take, one answer. A simulated take with a 15 mm slip goes to the
# calibrator by every route: the CSV offline; the rig (--fast) into the
# daemon as a Flock at 36, 72 and 144 in, an extended-range flock (ERC at
# FBB address 1), a Liberty and a Fastrak; each daemon's capture offline.
# Compared by value:
#   daemon vs its own capture offline   report (past provenance), BVH and
#                                       residual log identical
#   every route vs the CSV              the same slipped sensor at the same
#                                       take time within one frame, every
#                                       joint centre within the wire's
#                                       quantisation, the same residual rows
#   status lines vs report              frames and slips
set -eu
. tests/e2e/lib.sh

# 60 s at 100 Hz (the slip watch arms once the joints are known), exact data
"$BIN/skelcal-sim" --model human --motion exercise --frames 6000 --rate 100 \
    --slip l_upperarm:40:15 --transmitter 0.75,-0.385,0.31 --out "$tmp/take" >/dev/null || fail "skelcal-sim"
sensors=$(sed -n '/^time,/,$p' "$tmp/take.csv" | sed -n '2,16p' | cut -d, -f2 | paste -sd, -)
[ "$(echo "$sensors" | tr ',' '\n' | wc -l)" = 15 ] || fail "the take's sensors: $sensors"
# the Fastrak's four stations: a chain through the slipped sensor
grep -E '^(#|time,)|,(chest|l_upperarm|l_forearm|l_hand),' "$tmp/take.csv" >"$tmp/take4.csv"
sensors4=chest,l_upperarm,l_forearm,l_hand
joints="l_upperarm l_forearm l_hand r_upperarm l_shank r_foot"
joints4="l_forearm l_hand"
drate="" bvh=""

# The whole take at the tracker's own pace (60 s of wall time) runs in the
# background beside the --fast routes; at the end it must equal the fob72
# route by value: the same bytes captured, the same report, BVH and residual
# log (the first release raised false slips on this take at real rate).
"$BIN/skelcal-rig" --link "$tmp/real.tty" --tracker fob --scale 72 "$tmp/take.csv" \
    >"$tmp/real.rig.out" 2>"$tmp/real.rig.err" &
real_rig=$!
(
    i=0
    while [ ! -e "$tmp/real.tty" ] && [ $i -lt 200 ]; do i=$((i + 1)); sleep 0.05; done
    exec timeout 300 "$BIN/skelcald" --port "$tmp/real.tty" --tracker fob --sensors "$sensors" \
        --root pelvis --report "$tmp/real.json" --capture "$tmp/real.cap" --bvh "$tmp/real.bvh" \
        --residuals "$tmp/real.res" --status "$tmp/real.log" --exit-on-hangup --retries 2
) &
real_pid=$!
pids="$pids $real_rig $real_pid"

# slip_of REPORT: "sensor time_s" of each slip, one a line
slip_of() {
    sed -n 's/.*{"sensor": "\([^"]*\)", "time_s": \([-0-9.e]*\),.*/\1 \2/p' "$1"
}

# residual_check REPORT CSV RESLOG: every row of the residual log recomputed
# from the CSV's poses and the report's centres; prints rows and worst diff
residual_check() {
    awk -F'[][,: "]+' '
        FNR == 1 { file++ }
        file == 1 && /"child": / { for (i = 1; i < NF; i++) if ($i == "child") { ch = $(i + 1); par = $(i + 3) } next }
        file == 1 && /"c_child_m": \[/ && ch != "" && !(ch in C1) {
            for (i = 1; i < NF; i++) {
                if ($i == "c_child_m") { C1[ch] = $(i+1); C2[ch] = $(i+2); C3[ch] = $(i+3) }
                if ($i == "c_parent_m") { L1[ch] = $(i+1); L2[ch] = $(i+2); L3[ch] = $(i+3) }
            }
            P[ch] = par; ch = ""; next
        }
        file == 1 && /"slips"/ { done = 1 }
        file == 2 && /^[0-9]/ {
            split($0, v, ",")
            key = sprintf("%.6f", v[1]) SUBSEP v[2]
            for (k = 3; k <= 9; k++) Q[key, k] = v[k]
            next
        }
        file == 3 && FNR > 1 {
            split($0, r, ",")
            c = r[2]; p = r[3]; t = r[1]
            if (!(c in C1) || P[c] != p) { bad++; next }
            if (r[8] != 0) { skipped++; next }   # a slip segment: fitted before it
            e1 = pt(t, c, C1[c], C2[c], C3[c], 1) - pt(t, p, L1[c], L2[c], L3[c], 1)
            e2 = pt(t, c, C1[c], C2[c], C3[c], 2) - pt(t, p, L1[c], L2[c], L3[c], 2)
            e3 = pt(t, c, C1[c], C2[c], C3[c], 3) - pt(t, p, L1[c], L2[c], L3[c], 3)
            n = sqrt(e1 * e1 + e2 * e2 + e3 * e3)
            d = abs(e1 - r[5]); if (abs(e2 - r[6]) > d) d = abs(e2 - r[6]); if (abs(e3 - r[7]) > d) d = abs(e3 - r[7])
            if (abs(n - r[4]) > d) d = abs(n - r[4])
            if (d > worst) worst = d
            rows++
        }
        function abs(x) { return x < 0 ? -x : x }
        # world point of local (x,y,z) on sensor s at time t, axis a
        function pt(t, s, x, y, z, a,    key, w, qx, qy, qz, nq) {
            key = t SUBSEP s
            if (!((key, 3) in Q)) { missing++; return 0 }
            w = Q[key, 6]; qx = Q[key, 7]; qy = Q[key, 8]; qz = Q[key, 9]
            nq = sqrt(w*w + qx*qx + qy*qy + qz*qz); w /= nq; qx /= nq; qy /= nq; qz /= nq
            if (a == 1) return Q[key, 3] + (1 - 2*(qy*qy + qz*qz)) * x + 2*(qx*qy - w*qz) * y + 2*(qx*qz + w*qy) * z
            if (a == 2) return Q[key, 4] + 2*(qx*qy + w*qz) * x + (1 - 2*(qx*qx + qz*qz)) * y + 2*(qy*qz - w*qx) * z
            return Q[key, 5] + 2*(qx*qz - w*qy) * x + 2*(qy*qz + w*qx) * y + (1 - 2*(qx*qx + qy*qy)) * z
        }
        END { printf "%d %g %d %d %d\n", rows, worst, bad + 0, missing + 0, skipped + 0 }
    ' "$1" "$2" "$3"
}

# the residual log by value: a noisy take (Flock noise), every row
# recomputed from the CSV's poses and the report's centres
"$BIN/skelcal-sim" --model human --motion exercise --frames 1000 --rate 100 --preset fob \
    --out "$tmp/noisy" >/dev/null || fail "skelcal-sim (noisy)"
"$BIN/skelcal-solve" --quiet --root pelvis --report "$tmp/noisy.json" --residuals "$tmp/noisy.res" \
    "$tmp/noisy.csv" || fail "skelcal-solve on the noisy take"
set -- $(residual_check "$tmp/noisy.json" "$tmp/noisy.csv" "$tmp/noisy.res")
[ "$1" = 14000 ] && [ "$3" = 0 ] && [ "$4" = 0 ] ||
    fail "residual log: $1 rows checked of 14000, $3 of unknown joints, $4 without poses"
within "$2" 0 2e-9 || fail "residual log: a row $2 m off its recomputation"
ok "residual log: 14000 rows = recomputed from the poses and the centres (to $2 m)"
# ... and each joint's rms over its rows is the report's rms_m
awk -F, 'NR > 1 { n[$2]++; s[$2] += $4 * $4 }
    END { for (j in n) printf "%s %.9f\n", j, sqrt(s[j] / n[j]) }' "$tmp/noisy.res" | sort >"$tmp/rms.log"
awk '/"slips": /{ exit } /"child": /{ match($0, /"child": "[^"]*"/); ch = substr($0, RSTART + 10, RLENGTH - 11) }
    /"rms_m": /{ match($0, /"rms_m": [-0-9.e]+/); printf "%s %.9f\n", ch, substr($0, RSTART + 9, RLENGTH - 9) }' \
    "$tmp/noisy.json" | sort >"$tmp/rms.report"
[ "$(wc -l <"$tmp/rms.report")" = 14 ] || fail "the noisy take: $(wc -l <"$tmp/rms.report") joints with an rms"
cmp -s "$tmp/rms.log" "$tmp/rms.report" || fail "a joint's rms over the residual log is not the report's rms_m"
ok "residual log: each joint's rms over its rows = the report's rms_m (to 1e-9 m)"


# bvh_diff A B: frames in each, the largest difference of a root position
# channel (cm) and the largest angle between the two files' rotations of one
# joint (deg; R = Rz Rx Ry from each joint's three channels: Euler angles
# themselves jump near gimbal lock where the rotation does not)
bvh_diff() {
    awk 'function rot(z, x, y, M,    cz, sz, cx, sx, cy, sy) {
            cz = cos(z); sz = sin(z); cx = cos(x); sx = sin(x); cy = cos(y); sy = sin(y)
            M[1] = cz * cy - sz * sx * sy; M[2] = -sz * cx; M[3] = cz * sy + sz * sx * cy
            M[4] = sz * cy + cz * sx * sy; M[5] = cz * cx; M[6] = sz * sy - cz * sx * cy
            M[7] = -cx * sy;               M[8] = sx;      M[9] = cx * cy
        }
        BEGIN { k = 3.14159265358979 / 180 }
        FNR == 1 { file++; m = 0 }
        /^MOTION/ { m = 1; next }
        m && /^Frame/ { next }
        m && file == 1 { a[++na] = $0; next }
        m && file == 2 {
            nb++; n = split(a[nb], x, " "); split($0, y, " ")
            for (i = 1; i <= 3; i++) { d = x[i] - y[i]; if (d < 0) d = -d; if (d > dp) dp = d }
            for (i = 4; i + 2 <= n; i += 3) {
                rot(k * x[i], k * x[i + 1], k * x[i + 2], P)
                rot(k * y[i], k * y[i + 1], k * y[i + 2], Q)
                tr = 0; for (e = 1; e <= 9; e++) tr += P[e] * Q[e]
                c = (tr - 1) / 2; if (c > 1) c = 1; if (c < -1) c = -1
                d = atan2(sqrt(1 - c * c), c) / k
                if (d > da) da = d
            }
        }
        END { printf "%d %d %g %g\n", na, nb, dp, da }' "$1" "$2"
}

# res_diff A B: rows, rows whose joint or parent differ, the largest time
# and residual differences row by row, and the rows in another slip segment
# (a slip found a frame apart puts that frame on the other side of it)
res_diff() {
    awk -F, 'FNR == 1 { file++; next }
        file == 1 { t[++na] = $1; j[na] = $2 "-" $3; r[na] = $4; g[na] = $8; next }
        file == 2 { nb++
            if (j[nb] != $2 "-" $3) bad++
            d = t[nb] - $1; if (d < 0) d = -d; if (d > dt) dt = d
            if (g[nb] != $8) { seg++; next }
            d = r[nb] - $4; if (d < 0) d = -d; if (d > dr) dr = d }
        END { printf "%d %d %d %g %g %d\n", na, nb, bad + 0, dt, dr, seg + 0 }' "$1" "$2"
}

# the reference: the CSV offline
"$BIN/skelcal-solve" --quiet --root pelvis --report "$tmp/csv.json" --bvh "$tmp/csv.bvh" \
    --residuals "$tmp/csv.res" "$tmp/take.csv" || fail "skelcal-solve on the CSV"
"$BIN/skelcal-solve" --quiet --root chest --report "$tmp/csv4.json" --residuals "$tmp/csv4.res" \
    "$tmp/take4.csv" || fail "skelcal-solve on the 4-sensor CSV"
ref=$(slip_of "$tmp/csv.json")
ref4=$(slip_of "$tmp/csv4.json")
[ "$(echo "$ref" | wc -l)" = 1 ] && [ "${ref%% *}" = l_upperarm ] ||
    fail "CSV offline: slips '$ref', not one of l_upperarm"
[ "${ref4%% *}" = l_upperarm ] || fail "CSV offline, 4 sensors: slips '$ref4'"
# the watch arms after the slip at 40 s: the end of the take dates it back
for r in "$ref" "$ref4"; do
    within "${r#* }" 40 0.1 || fail "CSV offline: slip at ${r#* } s, the truth 40 s"
done
ok "CSV offline: slip $ref (4 sensors: $ref4)"

# route NAME TRACKER REF_JSON ROOT SENSORS TOL_MM JOINTS RIG_ARGS...
route() {
    name=$1 tracker=$2 rjson=$3 root=$4 sens=$5 tol=$6 js=$7
    shift 7
    rm -f "$tmp/tty"
    start_rig "$tmp/tty" --tracker "$tracker" "$@"
    timeout 300 "$BIN/skelcald" --port "$tmp/tty" --tracker "$tracker" --sensors "$sens" \
        --root "$root" --report "$tmp/$name.json" --capture "$tmp/$name.cap" \
        --bvh "$tmp/$name.bvh" --residuals "$tmp/$name.res" --status "$tmp/$name.log" \
        --exit-on-hangup --retries 2 ${drate:+--rate $drate} || fail "$name: skelcald exit $?"
    wait "$rig_pid" || fail "$name: the rig says the daemon did not read everything"
    # the daemon's own capture offline: identical numbers
    "$BIN/skelcal-solve" --quiet --root "$root" --report "$tmp/$name.off.json" \
        --bvh "$tmp/$name.off.bvh" --residuals "$tmp/$name.off.res" "$tmp/$name.cap" ||
        fail "$name: skelcal-solve on the capture"
    sed -n '/^  "frames"/,$p' "$tmp/$name.json" >"$tmp/a.part"
    sed -n '/^  "frames"/,$p' "$tmp/$name.off.json" >"$tmp/b.part"
    cmp -s "$tmp/a.part" "$tmp/b.part" || fail "$name: the capture offline reports otherwise"
    cmp -s "$tmp/$name.bvh" "$tmp/$name.off.bvh" || fail "$name: the capture offline: another BVH"
    cmp -s "$tmp/$name.res" "$tmp/$name.off.res" || fail "$name: the capture offline: other residuals"
    # against the CSV: the same slip within one frame (the tracker's rate
    # stamps the frames: a Flock runs at 100.0016 Hz, not 100)
    got=$(slip_of "$tmp/$name.json")
    want=$(slip_of "$rjson")
    [ "$(echo "$got" | wc -l)" = "$(echo "$want" | wc -l)" ] || fail "$name: slips '$got', CSV '$want'"
    [ "${got%% *}" = "${want%% *}" ] || fail "$name: slip of ${got%% *}, CSV ${want%% *}"
    within "${got#* }" "${want#* }" 0.0101 || fail "$name: slip at ${got#* } s, CSV ${want#* } s"
    for j in $js; do
        a=$(centre_mm "$tmp/$name.json" "$j")
        b=$(centre_mm "$rjson" "$j")
        echo "$a $b" | awk -F'[ ,]' -v t="$tol" '{
            d = sqrt(($1-$4)^2 + ($2-$5)^2 + ($3-$6)^2); exit !(d <= t) }' ||
            fail "$name: $j centre $a, CSV $b (more than $tol mm)"
    done
    # the BVH, every channel of every frame, against the CSV's: the root
    # within the wire's steps (cm), each joint's rotation within 0.05 deg
    if [ "$rjson" = "$tmp/csv.json" ]; then
        set -- $(bvh_diff "$tmp/csv.bvh" "$tmp/$name.bvh")
        [ "$1" = "$2" ] || fail "$name: BVH of $2 frames, CSV $1"
        within "$3" 0 "$(awk -v t="$tol" 'BEGIN { print t / 10 }')" ||
            fail "$name: a BVH root channel $3 cm off the CSV's"
        within "$4" 0 0.05 || fail "$name: a BVH angle $4 deg off the CSV's"
        bvh="BVH root within $3 cm, angles $4 deg"
    fi
    # the residual log, row by row: the same joints in the same order, the
    # time within one frame, the residual within the wire's steps
    set -- $(res_diff "${rjson%.json}.res" "$tmp/$name.res")
    [ "$1" = "$2" ] && [ "$3" = 0 ] || fail "$name: residual rows $2 ($3 other joints), CSV $1"
    [ "$6" -le 2 ] || fail "$name: $6 residual rows in another slip segment than the CSV's"
    within "$4" 0 0.0101 || fail "$name: a residual row's time $4 s off the CSV's"
    within "$5" 0 "$(awk -v t="$tol" 'BEGIN { print 2 * t / 1000 }')" ||
        fail "$name: a residual $5 m off the CSV's"
    # the residual log: one row per frame and joint, as the CSV's
    [ "$(wc -l <"$tmp/$name.res")" = "$(wc -l <"${rjson%.json}.res")" ] ||
        fail "$name: $(wc -l <"$tmp/$name.res") residual rows, CSV $(wc -l <"${rjson%.json}.res")"
    # the status lines' final values are the report's
    frames=$(sed -n 's/^  "frames": \([0-9]*\),.*/\1/p' "$tmp/$name.json")
    [ "$(field summary frames "$tmp/$name.log")" = "$frames" ] ||
        fail "$name: status frames $(field summary frames "$tmp/$name.log"), report $frames"
    grep -q "event=stopped frames=$frames " "$tmp/$name.log" || fail "$name: stopped line"
    worst=$(awk '/"slips": /{exit} /"child": /{match($0, /"child": "[^"]*"/)
        ch = substr($0, RSTART + 10, RLENGTH - 11) }
        /"rms_m": /{match($0, /"rms_m": [-0-9.e]+/); v = substr($0, RSTART + 9, RLENGTH - 9) + 0
        if (v > w) { w = v; wj = ch } }
        END { printf "%s %.2f\n", wj, 1000 * w }' "$tmp/$name.json")
    [ "$(field summary worst_joint "$tmp/$name.log") $(field summary worst_rms_mm "$tmp/$name.log")" \
        = "$worst" ] || fail "$name: status worst joint not the report's ($worst)"
    nslips=$(sed -n 's/.*"slips_detected": \([0-9]*\),.*/\1/p' "$tmp/$name.json")
    [ "$(field summary slips "$tmp/$name.log")" = "$nslips" ] || fail "$name: status slips, report $nslips"
    solved=$(grep -c '"type": "\(ball\|hinge\)",$' "$tmp/$name.json" || true)
    [ "$(field summary joints_solved "$tmp/$name.log" | cut -d/ -f1)" = "$solved" ] ||
        fail "$name: status joints_solved, report $solved"
    ok "$name: capture offline = live; slip $got (CSV ${want#* }); centres within $tol mm; residuals within $5 m${bvh:+; $bvh}"
    bvh=""
}

route fob72 fob "$tmp/csv.json" pelvis "$sensors" 0.5 "$joints" --scale 72 --fast "$tmp/take.csv"
route fob144 fob "$tmp/csv.json" pelvis "$sensors" 1.0 "$joints" --scale 144 --fast "$tmp/take.csv"
route erc fob "$tmp/csv.json" pelvis "$sensors" 1.0 "$joints" --scale 144 --fast \
    --fob-addresses 2,3,4,5,6,7,8,9,10,11,12,13,14,15,16 "$tmp/take.csv"
grep -q '^fob_addresses=2,3,4,5,6,7,8,9,10,11,12,13,14,15,16$' "$tmp/erc.cap.meta" ||
    fail "ERC flock: the .meta's addresses"
route liberty liberty "$tmp/csv.json" pelvis "$sensors" 0.5 "$joints" --fast "$tmp/take.csv"
# 36 in (0.91 m) holds the arm, not the whole body
route fob36 fob "$tmp/csv4.json" chest "$sensors4" 0.5 "$joints4" --scale 36 --fast "$tmp/take4.csv"
# a Fastrak has no rate to ask: the operator says it (the take's 100 Hz)
drate=100 route fastrak fastrak "$tmp/csv4.json" chest "$sensors4" 0.5 "$joints4" --rate 100 \
    --fast "$tmp/take4.csv"

# same_offline NAME ROOT: the daemon's outputs = its capture offline
same_offline() {
    "$BIN/skelcal-solve" --quiet --root "$2" --report "$tmp/$1.off.json" \
        --bvh "$tmp/$1.off.bvh" --residuals "$tmp/$1.off.res" "$tmp/$1.cap" ||
        fail "$1: skelcal-solve on the capture"
    sed -n '/^  "frames"/,$p' "$tmp/$1.json" >"$tmp/$1.a.part"
    sed -n '/^  "frames"/,$p' "$tmp/$1.off.json" >"$tmp/$1.b.part"
    cmp -s "$tmp/$1.a.part" "$tmp/$1.b.part" ||
        { diff "$tmp/$1.a.part" "$tmp/$1.b.part" | head -20; fail "$1: the capture offline reports otherwise"; }
    cmp -s "$tmp/$1.bvh" "$tmp/$1.off.bvh" || fail "$1: the capture offline: another BVH"
    cmp -s "$tmp/$1.res" "$tmp/$1.off.res" || fail "$1: the capture offline: other residuals"
}
rate72=$(sed -n 's/^rate_hz=//p' "$tmp/fob72.cap.meta")
ft=$(awk -v r="$rate72" 'BEGIN { printf "%.8f", 1 / r }')
grep -q "^Frame Time: $ft$" "$tmp/fob72.bvh" || fail "fob72: BVH Frame Time is not 1 / $rate72"

# hangup_route NAME TRACKER ROOT SENSORS DAEMON_ARGS RIG_ARGS...: a take
# through the rig with a hang-up in it, the daemon reconnecting, stopped once
# the rig is done (outputs $tmp/NAME.json, .cap, .bvh, .res, .log); it
# reconnected, and its outputs = its capture offline
hangup_route() {
    name=$1 tracker=$2 root=$3 sens=$4 dargs=$5
    shift 5
    rm -f "$tmp/$name.tty"
    start_rig "$tmp/$name.tty" --tracker "$tracker" "$@"
    # shellcheck disable=SC2086
    "$BIN/skelcald" --port "$tmp/$name.tty" --tracker "$tracker" --sensors "$sens" \
        --root "$root" --retries 5 $dargs --report "$tmp/$name.json" --capture "$tmp/$name.cap" \
        --bvh "$tmp/$name.bvh" --residuals "$tmp/$name.res" --status "$tmp/$name.log" &
    d_pid=$!
    pids="$pids $d_pid"
    wait "$rig_pid" || fail "$name: the rig"
    sleep 0.5
    kill -TERM "$d_pid"
    wait "$d_pid" || fail "$name: skelcald exit $?"
    grep -q 'event=device_back .*take_s=.*gap_s=' "$tmp/$name.log" ||
        fail "$name: no device_back with the gap"
    grep -q '^restarts=[0-9]' "$tmp/$name.cap.meta" || fail "$name: no restart marked in the .meta"
    same_offline "$name" "$root"
}

# unplugged at the tracker's pace: a Flock and a Fastrak (the arm's chain)
# unplugged 2 s at 30 s of the real-time take, the tracker sampling on until
# the daemon has the stream again (~4-5 s). Neither has a counter: the daemon
# counts the gap's frames from the wall clock once, and the capture keeps the
# count, so the take's clock after the gap is the CSV's. In the background
# beside the rest (60 s each); checked at the end.
"$BIN/skelcal-solve" --quiet --root chest --bvh "$tmp/csv4.bvh" "$tmp/take4.csv" >/dev/null ||
    fail "skelcal-solve on the 4-sensor CSV: BVH"
unplug_bg() {
    (
        pids=""
        # its rig and daemon end with it (the test's cleanup ends it)
        trap 'for p in $pids; do { kill "$p" 2>/dev/null && wait "$p" 2>/dev/null; } || true; done' EXIT
        trap 'exit 1' INT TERM
        hangup_route "$@" >"$tmp/$1.out" 2>&1
    ) &
}
unplug_bg ufob fob chest "$sensors4" "" --scale 72 --faults unplug=2@30 "$tmp/take4.csv"
ufob_pid=$!
unplug_bg ufastrak fastrak chest "$sensors4" "--rate 100" --rate 100 --faults unplug=2@30 \
    "$tmp/take4.csv"
ufastrak_pid=$!
# a Flock (the arm's chain) unplugged 3 s at 45 s, after the slip, the
# tracker sampling on: the sensors' tracks start afresh after the gap, the
# hand's hemisphere told by the fitted joints (the wrong side misses its
# joint by ~2|t|, half a metre here; the suit alone took its mirror image, a
# 68 cm "slip" at the gap). At the tracker's pace, because the gap's frames
# are counted from the wall clock: through the rig at --fast that count
# means nothing, and the slip's dating after it changed from run to run.
unplug_bg unp45 fob chest "$sensors4" "" --scale 72 --faults unplug=3@45 "$tmp/take4.csv"
unp45_pid=$!
pids="$pids $ufob_pid $ufastrak_pid $unp45_pid"

# a hang-up at 30 s of take, 2 s away, reconnected, as fast as the daemon
# reads (--fast): the clock runs on, by the gap's frames the wall clock
# measured; the capture marks the restart and keeps the count; the outputs =
# the capture offline; the slip is the CSV's, later by the frames the clock
# counted and earlier by those the hang-up lost (the rig's queue)
daemon_opts="--sensors $sensors --root pelvis --retries 5"
hangup_route hangup fob pelvis "$sensors" "" --scale 72 --fast --faults hangup=2@30 "$tmp/take.csv"
grep -q "^Frame Time: $ft$" "$tmp/hangup.bvh" || fail "hang-up: BVH Frame Time is not 1 / $rate72"
# (the first restart: the second is the rig's end)
counted=$(sed -n 's/^gap_frames=//p' "$tmp/hangup.cap.meta" | cut -d, -f1)
[ "$counted" = "$(field clock_gap frames "$tmp/hangup.log")" ] && [ "$counted" -gt 0 ] ||
    fail "hang-up: the .meta's gap_frames $counted, the clock_gap line's $(field clock_gap frames "$tmp/hangup.log")"
frames=$(sed -n 's/^  "frames": \([0-9]*\),.*/\1/p' "$tmp/hangup.json")
got=$(slip_of "$tmp/hangup.json")
want=$(slip_of "$tmp/fob72.json")
[ "${got%% *}" = "${want%% *}" ] || fail "hang-up: slip of '$got', without it '$want'"
# the frames the hang-up lost (all at 30 s, before the slip) and those the
# clock counted: to 0.1 s (the onset is estimated from a fit that lacks the
# lost frames)
lost=$((6000 - frames))
awk -v a="${want#* }" -v b="${got#* }" -v n=$lost -v c="$counted" -v r="$rate72" \
    'BEGIN { d = a + (c - n) / r - b; exit !(d < 0.1 && d > -0.1) }' ||
    fail "hang-up: slip at ${got#* } s, ${want#* } s without it, $lost frames lost, $counted counted"
ok "hang-up: daemon = capture offline; slip ${got#* } s ($lost frames lost at 30 s, $counted counted)"


# a Liberty hung up for 2 s at 30 s of a 240 Hz take (the arm's chain): the
# tracker samples on while nobody reads, and its timestamp is the take's
# clock, not zeroed at the reconnect: the frames after the gap are at their
# CSV times (the 480 lost are on the clock), the slip and the BVH Frame Time
# are the CSV's
"$BIN/skelcal-sim" --model human --motion exercise --frames 14400 --rate 240 \
    --slip l_upperarm:40:15 --transmitter 0.75,-0.385,0.31 --out "$tmp/lib" >/dev/null ||
    fail "skelcal-sim (240 Hz)"
grep -E '^(#|time,)|,(chest|l_upperarm|l_forearm|l_hand),' "$tmp/lib.csv" >"$tmp/lib4.csv"
"$BIN/skelcal-solve" --quiet --root chest --report "$tmp/lib4.json" --bvh "$tmp/lib4.bvh" \
    --residuals "$tmp/lib4.res" "$tmp/lib4.csv" || fail "skelcal-solve on the 240 Hz CSV"
hangup_route libhup liberty chest "$sensors4" "" --fast --faults unplug=2@30 "$tmp/lib4.csv"
grep -q '^gap_frames=' "$tmp/libhup.cap.meta" && fail "Liberty hang-up: a gap counted (its time stamps carry it)"
# the clock at the gap: the last frame read before it (the rig's queue of
# up to 2 s was lost with the line)
back=$(field device_back take_s "$tmp/libhup.log")
awk -v b="$back" 'BEGIN { exit !(b >= 28 && b <= 30) }' ||
    fail "Liberty hang-up: the clock at the gap says $back s, not 28-30"
lgot=$(slip_of "$tmp/libhup.json")
lwant=$(slip_of "$tmp/lib4.json")
[ "$(echo "$lgot" | wc -l)" = "$(echo "$lwant" | wc -l)" ] && [ "${lgot%% *}" = "${lwant%% *}" ] ||
    fail "Liberty hang-up: slips '$lgot', CSV '$lwant'"
within "${lgot#* }" "${lwant#* }" 0.00417 || fail "Liberty hang-up: slip at ${lgot#* } s, CSV ${lwant#* } s"
lft=$(sed -n "s/^Frame Time: //p" "$tmp/lib4.bvh")
grep -q "^Frame Time: $lft$" "$tmp/libhup.bvh" || fail "Liberty hang-up: BVH Frame Time is not the CSV's $lft"
# every residual row's frame (its time x 240 Hz, the Liberty's in ms) and
# joint is a row of the CSV's log; the CSV's rows missing are those of the
# gap, from the clock's last frame (read in part) to 32 s, and every row of
# the 2 s unplugged is missing: the frames after the gap are at their take
# times
set -- $(awk -F, -v b="$back" 'FNR == 1 { file++; next }
    { k = int($1 * 240 + 0.5) "," $2 }
    file == 1 { seen[k] = 1; all[k] = $1; next }
    { n++; if (!(k in seen)) bad++; else { delete all[k]; if ($1 >= 30 && $1 < 31.999) in_gap++ } }
    END { bf = int(b * 240 + 0.5)
          for (k in all) { f = int(all[k] * 240 + 0.5); miss++; if (f < bf || f >= 7680) out++ }
          printf "%d %d %d %d %d\n", n, bad + 0, miss + 0, out + 0, in_gap + 0 }' \
    "$tmp/lib4.res" "$tmp/libhup.res")
[ "$2" = 0 ] || fail "Liberty hang-up: $2 of $1 residual rows at a time the CSV has no row for"
[ "$4" = 0 ] && [ "$5" = 0 ] && [ "$3" -ge 960 ] ||
    fail "Liberty hang-up: $3 CSV rows missing, $4 of them outside the gap after $back s; $5 rows in the 2 s unplugged"
ok "Liberty hang-up: daemon = capture offline; clock $back s at the gap; slip ${lgot#* } s (CSV ${lwant#* }); Frame Time $lft; $1 residual rows at the CSV's times, $3 lost in the gap"

# sensors missing from frames (2 % of the samples dropped): the CSV and a
# Liberty give the same residual rows (its time stamps say where a frame
# ends; a Flock or a Fastrak, without them, takes a few for corrupted
# addresses and drops them)
human_hier "$tmp/take.hier"
"$BIN/skelcal-sim" --model human --motion exercise --frames 1500 --rate 100 --dropout 0.02 \
    --transmitter 0.75,-0.385,0.31 --out "$tmp/drop" >/dev/null || fail "skelcal-sim (dropouts)"
"$BIN/skelcal-solve" --quiet --hierarchy "$tmp/take.hier" --report "$tmp/drop.json" \
    --residuals "$tmp/drop.res" "$tmp/drop.csv" || fail "skelcal-solve on the take with dropouts"
rm -f "$tmp/tty"
start_rig "$tmp/tty" --tracker liberty --fast "$tmp/drop.csv"
timeout 120 "$BIN/skelcald" --port "$tmp/tty" --tracker liberty --sensors "$sensors" \
    --hierarchy "$tmp/take.hier" --report "$tmp/libdrop.json" --capture "$tmp/libdrop.cap" \
    --residuals "$tmp/libdrop.res" --status "$tmp/libdrop.log" --exit-on-hangup --retries 2 ||
    fail "dropouts: skelcald exit $?"
wait "$rig_pid" || fail "dropouts: the rig"
set -- $(res_diff "$tmp/drop.res" "$tmp/libdrop.res")
[ "$1" = "$2" ] && [ "$3" = 0 ] && [ "$6" = 0 ] ||
    fail "dropouts: Liberty residual rows $2 ($3 other joints, $6 in another segment), CSV $1"
within "$4" 0 0.0005 || fail "dropouts: a residual row's time $4 s off the CSV's"
grep -q '"bad_records": 0' "$tmp/libdrop.json" || fail "dropouts: Liberty records dropped"
ok "sensors missing from frames: a Liberty's residual log = the CSV's, $1 rows (times within $4 s)"

# kill -9 at 30 s of take (the rig stalls there), and at 54.5 s (the slip
# suspected, not yet confirmed), resumed from the checkpoint: the resumed
# daemon re-reads its capture, so it = its capture offline; and the
# checkpoint holds the last solve and the slip watch, so wherever the kill
# fell it = the uninterrupted fob72 daemon: the same report (past its
# provenance), BVH and residual log
for at in 30 54.5; do
    frames_at=$(awk -v t="$at" 'BEGIN { printf "%d", t * 100 }')
    rm -f "$tmp/tty" "$tmp/resume".*
    start_rig "$tmp/tty" --tracker fob --scale 72 --fast --faults "stall=6@$at" "$tmp/take.csv"
    # shellcheck disable=SC2086
    "$BIN/skelcald" --port "$tmp/tty" --tracker fob $daemon_opts --report "$tmp/resume.json" \
        --capture "$tmp/resume.cap" --bvh "$tmp/resume.bvh" --residuals "$tmp/resume.res" \
        --checkpoint "$tmp/resume.ck" --checkpoint-interval 0.2 --status "$tmp/first.log" &
    d_pid=$!
    pids="$pids $d_pid"
    i=0
    until [ "$(field summary frames "$tmp/first.log" 2>/dev/null)" = "$frames_at" ]; do
        i=$((i + 1))
        [ $i -gt 200 ] && fail "resume: the first daemon did not reach $at s"
        sleep 0.05
    done
    sleep 0.5 # a checkpoint after the last frame
    kill -9 "$d_pid"
    wait "$d_pid" 2>/dev/null || true
    # shellcheck disable=SC2086
    timeout 120 "$BIN/skelcald" --port "$tmp/tty" --tracker fob $daemon_opts \
        --report "$tmp/resume.json" --capture "$tmp/resume.cap" --bvh "$tmp/resume.bvh" \
        --residuals "$tmp/resume.res" --checkpoint "$tmp/resume.ck" --status "$tmp/resume.log" \
        --exit-on-hangup || fail "resume at $at s: skelcald exit $?"
    wait "$rig_pid" || true
    grep -q 'event=checkpoint_loaded ' "$tmp/resume.log" || fail "resume at $at s: the checkpoint was not loaded"
    same_offline resume pelvis
    grep -q "^Frame Time: $ft$" "$tmp/resume.bvh" || fail "resume at $at s: BVH Frame Time is not 1 / $rate72"
    got=$(slip_of "$tmp/resume.json")
    [ "$got" = "$want" ] || fail "resume at $at s: slips '$got', without the kill '$want'"
    sed -n '/^  "frames"/,$p' "$tmp/fob72.json" >"$tmp/fob72.a.part"
    cmp -s "$tmp/resume.a.part" "$tmp/fob72.a.part" ||
        { diff "$tmp/resume.a.part" "$tmp/fob72.a.part" | head -20; fail "resume at $at s: the report is not the uninterrupted daemon's"; }
    cmp -s "$tmp/resume.bvh" "$tmp/fob72.bvh" || fail "resume at $at s: the BVH is not the uninterrupted daemon's"
    cmp -s "$tmp/resume.res" "$tmp/fob72.res" || fail "resume at $at s: the residual log is not the uninterrupted daemon's"
    ok "kill -9 at $at s and resume: daemon = capture offline = the uninterrupted daemon; slip ${got#* } s"
done

# bvh_match A J B K: the frame of BVH B (from 0) nearest, over every channel,
# to frame J of BVH A, searched within 100 frames of K
bvh_match() {
    awk -v j="$2" -v k="$4" 'FNR == 1 { file++; m = 0; n = 0 }
        /^MOTION/ { m = 1; next }
        m && /^Frame/ { next }
        m && file == 1 { if (n++ == j) a = $0; next }
        m && file == 2 { i = n++; if (i < k - 100 || i > k + 100) next
            split(a, x, " "); c = split($0, y, " "); d = 0
            for (e = 1; e <= c; e++) d += (x[e] - y[e]) ^ 2
            if (best == "" || d < best) { best = d; at = i } }
        END { print at }' "$1" "$3"
}

# the unplugged routes (started above): daemon = capture offline; the count
# in the .meta is the clock_gap line's; the BVH Frame Time the rate's; the
# slip the CSV's within one frame; the first frame after the gap at the take
# time of the CSV frame its BVH channels are, within one frame: the count
# comes from the arrival of the last frame before the gap and of the first
# after, each late by the daemon's read latency (milliseconds), so it is
# exact unless the two latencies differ by half a frame (5 ms), as they can
# on a loaded machine; the residual log's rows go on at that time
for u in ufob ufastrak; do
    eval "wait \$${u}_pid" || { cat "$tmp/$u.out" >&2; fail "$u: the unplugged route"; }
    counted=$(sed -n 's/^gap_frames=//p' "$tmp/$u.cap.meta" | cut -d, -f1)
    [ "$counted" = "$(field clock_gap frames "$tmp/$u.log")" ] && [ "$counted" -gt 100 ] ||
        fail "$u: the .meta's gap_frames '$counted', the clock_gap line's $(field clock_gap frames "$tmp/$u.log")"
    r=$(sed -n 's/^rate_hz=//p' "$tmp/$u.cap.meta")
    uft=$(awk -v r="$r" 'BEGIN { printf "%.8f", 1 / r }')
    grep -q "^Frame Time: $uft$" "$tmp/$u.bvh" || fail "$u: BVH Frame Time is not 1 / $r"
    got=$(slip_of "$tmp/$u.json")
    [ "$(echo "$got" | wc -l)" = "$(echo "$ref4" | wc -l)" ] && [ "${got%% *}" = "${ref4%% *}" ] ||
        fail "$u: slips '$got', CSV '$ref4'"
    # one frame of the count (above) and the Flock's 0.6 ms of the slip's own
    within "${got#* }" "${ref4#* }" 0.0111 || fail "$u: slip at ${got#* } s, CSV ${ref4#* } s"
    n=$(field clock_gap frames_read "$tmp/$u.log")
    at=$(field clock_gap take_s "$tmp/$u.log")
    k=$(awk -v t="$at" -v r="$r" 'BEGIN { printf "%d", t * r + 0.5 }')
    truth=$(bvh_match "$tmp/$u.bvh" "$n" "$tmp/csv4.bvh" "$k")
    [ -n "$truth" ] && [ $((truth - k)) -le 1 ] && [ $((k - truth)) -le 1 ] ||
        fail "$u: the first frame after the gap at frame $k of the take, its channels the CSV's frame $truth"
    first=$(awk -F, -v t="$at" 'NR > 1 && $1 >= t - 1e-7 && (f == "" || $1 < f) { f = $1 } END { print f }' \
        "$tmp/$u.res")
    within "$first" "$at" 1e-6 || fail "$u: the residual log's first row after the gap at $first s, the clock $at s"
    ok "$u: unplugged at the tracker's pace: daemon = capture offline; $counted frames counted; the first after the gap at frame $k, the CSV's $truth; slip ${got#* } s (CSV ${ref4#* }); Frame Time $uft"
done

# the unplug at 45 s (started above): the slips are the CSV's, none at the gap
wait "$unp45_pid" || { cat "$tmp/unp45.out" >&2; fail "unp45: the unplugged route"; }
got=$(slip_of "$tmp/unp45.json")
for s in $(echo "$got" | cut -d' ' -f1); do
    echo "$ref4" | grep -q "^$s " || fail "unplugged at 45 s: a slip of $s ($got), none in the CSV ($ref4)"
done
first=$(echo "$got" | head -n 1)
[ "${first%% *}" = l_upperarm ] && within "${first#* }" "$(echo "$ref4" | sed -n 's/^l_upperarm //p')" 0.0101 ||
    fail "unplugged at 45 s: slips '$got', the CSV's '$ref4'"
ok "unplugged at 45 s at the tracker's pace: daemon = capture offline; slips $(echo "$got" | tr '\n' ' ')(CSV $(echo "$ref4" | tr '\n' ' '))"

# real rate: the whole take at the tracker's pace (started at the top) gave
# the fob72 route's bytes and so its numbers; no slip but the CSV's
wait "$real_pid" || fail "real rate: skelcald exit $?"
wait "$real_rig" || fail "real rate: the rig ($(tail -n 1 "$tmp/real.rig.err"))"
cmp -s "$tmp/real.cap" "$tmp/fob72.cap" || fail "real rate and --fast: other bytes"
sed -n '/^  "frames"/,$p' "$tmp/real.json" >"$tmp/a.part"
sed -n '/^  "frames"/,$p' "$tmp/fob72.json" >"$tmp/b.part"
cmp -s "$tmp/a.part" "$tmp/b.part" || fail "real rate and --fast: other reports"
cmp -s "$tmp/real.bvh" "$tmp/fob72.bvh" || fail "real rate and --fast: other BVH"
cmp -s "$tmp/real.res" "$tmp/fob72.res" || fail "real rate and --fast: other residuals"
got=$(slip_of "$tmp/real.json")
[ "$got" = "$(slip_of "$tmp/fob72.json")" ] || fail "real rate: slips '$got'"
[ "$(field summary frames "$tmp/real.log")" = 6000 ] || fail "real rate: status frames"
[ "$(field summary slips "$tmp/real.log")" = 1 ] || fail "real rate: status slips"
ok "real rate (60 s) = --fast: capture, report, BVH, residual log identical; slips: $got"
