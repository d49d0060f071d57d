#!/bin/sh
# budget.sh: the real-time budget of the core on a Cortex-M4F, from what
# `make mcu-bench` measured (tools/mcu/README.md, "Cycles").
# Usage: sh tools/mcu/budget.sh BUILD_DIR [README]
# With README, the lines between its "<!-- budget.sh -->" and
# "<!-- /budget.sh -->" are replaced by what this prints (make mcu-bench
# does so for tools/mcu/README.md).
#
# Reads BUILD_DIR/{s32,d32}/bench.txt (instructions per frame in, per solve,
# per joint, and per frame through the Flock of Birds parser; tools/mcu/bench.c)
# and BUILD_DIR/{s32,d32}/cycles.txt (cycles per instruction of traced
# kernels, lower and upper bound; tools/mcu/cycles.sh). Cycles = instructions
# x the upper bound of its kind of kernel (frames in, or a solve). A second at
# 240 Hz costs 240 frames in (validation, and the rest: pairs, slip watch),
# 240 frames of parsing (per record as measured at 8 and 16 sensors) and the
# solve: given, the joints once a second; inferred, the same
# (skc_calib_solve_weighed) plus WEIGH_HZ pair weighings a second
# (skc_calib_weigh, round robin: the tree is renewed every pairs / WEIGH_HZ
# seconds). It fits when that is at most 80% of the clock, the rest left for
# the UART's interrupts, the output and slack. "without validation" is the
# same load less the validation, so that a cheaper validation slots in.
# Fails when the trace's instruction count of a frame and the timer's
# disagree by more than 10% (two frames of one take: they differ by ~2%),
# or when a benchmark's solve did not find every joint of its tree.
set -e
B=$1
if [ $# -ge 2 ]; then
    out=$(sh "$0" "$B")
    printf '%s\n' "$out"
    grep -q '^<!-- budget.sh -->$' "$2" && grep -q '^<!-- /budget.sh -->$' "$2" ||
        { echo "budget: $2 has no <!-- budget.sh --> ... <!-- /budget.sh --> block" >&2; exit 1; }
    printf '%s\n' "$out" | awk -v f="$2" '
        { new = new $0 "\n" }
        END {
            while ((getline l < f) > 0) {
                if (l == "<!-- /budget.sh -->") { skip = 0; printf "\n%s\n", new }
                if (!skip) print l
                if (l == "<!-- budget.sh -->") skip = 1
            }
        }' > "$2.tmp" && mv "$2.tmp" "$2"
    echo "budget: the table written into $2"
    exit 0
fi
WEIGH_HZ=${WEIGH_HZ:-60}
for f in s32/bench.txt d32/bench.txt s32/cycles.txt d32/cycles.txt; do
    [ -s "$B/$f" ] || { echo "budget: $B/$f is missing (make mcu-bench)" >&2; exit 1; }
done
awk -v B="$B" -v WH="$WEIGH_HZ" '
function val(line, key,   s) {
    if (!match(line, " " key "=[0-9]+")) return -1
    s = substr(line, RSTART + length(key) + 2, RLENGTH - length(key) - 2)
    return s + 0
}
function ratios(path, set,   line, k, i, c, lo, hi) {
    k = 0
    while ((getline line < path) > 0) {
        k++; i = val(line, "insn"); lo = val(line, "cyc_lo"); hi = val(line, "cyc_hi")
        I[set, k] = i
        c = k <= 4 ? "frame" : "solve"
        if (!((set, c, "lo") in R) || lo / i < R[set, c, "lo"]) R[set, c, "lo"] = lo / i
        if (!((set, c, "hi") in R) || hi / i > R[set, c, "hi"]) R[set, c, "hi"] = hi / i
    }
    close(path)
}
function bench(path, set,   line, mode, n, l) {
    while ((getline line < path) > 0) {
        if (line ~ /^start /) {
            mode = line; sub(/^start mode=/, "", mode); sub(/ .*/, "", mode)
            l = line; sub(/.* insn=/, "", l)
            ST[set, mode, val(line, "sensors")] = l
            continue
        }
        if (line !~ /^bench /) continue
        mode = line; sub(/^bench mode=/, "", mode); sub(/ .*/, "", mode)
        n = val(line, "sensors")
        if (mode == "given" || mode == "inferred") {
            F[set, mode, n] = val(line, "frame_insn"); S[set, mode, n] = val(line, "solve_insn")
            J[set, mode, n] = val(line, "joint_insn")
            if (val(line, "joints_right") != n - 1) {
                printf "budget: %s: the benchmark solved %d of the %d joints right (%s)\n", path,
                    val(line, "joints_right"), n - 1, line > "/dev/stderr"
                exit 1
            }
            W[set, mode, n] = val(line, "weigh_insn"); WM[set, mode, n] = val(line, "weigh_max_insn")
            SW[set, mode, n] = val(line, "weighed_solve_insn")
            SF[set, mode, n] = val(line, "start_frames"); SM[set, mode, n] = val(line, "start_mean_insn")
            SX[set, mode, n] = val(line, "start_worst_insn"); H[set, mode, n] = val(line, "held_frames")
            NC++; C[NC] = set SUBSEP mode SUBSEP n
        } else if (mode == "validate") {
            V[set, n] = val(line, "frame_insn")
        } else if (mode == "stream") {
            P[set, n] = val(line, "parse_insn"); BY[set, n] = val(line, "bytes_per_frame")
        }
    }
    close(path)
}
# The frames of the start as a queue at clk Hz: one arrives every 1/240 s and
# is served (calibrator + parse, cycles) as soon as the ones before it are;
# the solve runs below the frames (README: "What fits") and waits. Sets QF,
# the most frames waiting or in service at once, and QT, when the last
# frame that waited was done (s into the take).
function queue(list, parse, rf, clk,   x, m, k, a, done, first, q, T) {
    m = split(list, x, ",")
    T = clk / 240; done = 0; first = 1; QF = 0; QT = 0
    for (k = 1; k <= m; k++) {
        a = (k - 1) * T
        if (done > a) QT = (done + (x[k] * rf + parse)) / clk
        D[k] = (done > a ? done : a) + x[k] * rf + parse
        done = D[k]
        while (first < k && D[first] <= a) first++
        q = k - first + 1
        if (q > QF) QF = q
    }
}
BEGIN {
    ratios(B "/s32/cycles.txt", "s"); ratios(B "/d32/cycles.txt", "d")
    bench(B "/s32/bench.txt", "s"); bench(B "/d32/bench.txt", "d")
    # the two counts agree: the traced frames (given, 8 sensors, the steady
    # take) against the timer-counted mean of 240 such frames, on each path
    for (p = 0; p < 2; p++) {
        set = p == 0 ? "s" : "d"
        x = I[set, 1] / F[set, "given", 8]
        if (x < 0.9 || x > 1.1) {
            printf "budget: the trace counted %d instructions for a frame, the timer %d: they should agree\n",
                I[set, 1], F[set, "given", 8] > "/dev/stderr"
            exit 1
        }
    }
    for (p = 0; p < 2; p++) {
        set = p == 0 ? "s" : "d"
        printf "== cycles per instruction (%s), traced kernels: frames in %.2f-%.2f, a solve %.2f-%.2f\n",
            set == "s" ? "float blocks" : "double path", R[set, "frame", "lo"], R[set, "frame", "hi"],
            R[set, "solve", "lo"], R[set, "solve", "hi"]
    }
    # parser: instructions per record beyond the calibrator, worst of 8 and 16 sensors
    per = 0
    for (n = 8; n <= 16; n += 8) {
        x = P["s", n] / n
        if (x > per) per = x
    }
    printf "== Flock of Birds parser and framer: %d instructions per sensor record\n", per
    print ""
    printf "Real time at 240 Hz, the steady take; kcyc = thousands of cycles (upper bound). Given: the\n"
    printf "joints solved once a second. Inferred: the same, plus %d pair weighings a second\n", WH
    printf "(skc_calib_weigh, one every %.0f frames), so the tree is renewed every pairs / %d s.\n", 240 / WH, WH
    print "load = (240 x (validation + rest + parse) + solve) / clock; fits when load <= 80%."
    print ""
    print "| path | sensors | hierarchy | pairs | validation kcyc/frame | rest kcyc/frame | parse kcyc/frame | solve kcyc/s | of it weighing | tree every | load 180 MHz (F469) | without validation | load 168 MHz (F407) | without validation | validation that fits 180 MHz, cyc/sample |"
    print "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    for (k = 1; k <= NC; k++) {
        split(C[k], c, SUBSEP); set = c[1]; mode = c[2]; n = c[3]
        rf = R[set, "frame", "hi"]; rs = R[set, "solve", "hi"]
        va = V[set, n] * rf
        rest = F[set, mode, n] * rf - va
        if (rest < 0) rest = 0
        pa = per * n * rf
        np = mode == "given" ? n - 1 : n * (n - 1) / 2
        if (mode == "given") { so = S[set, mode, n] * rs; we = 0; every = "-" }
        else {
            we = WH * W[set, mode, n] * rs
            so = SW[set, mode, n] * rs + we
            every = sprintf("%.1f s", np / WH)
        }
        sec = 240 * (va + rest + pa) + so
        nov = sec - 240 * va
        l180 = 100 * sec / 180e6; l168 = 100 * sec / 168e6
        n180 = 100 * nov / 180e6; n168 = 100 * nov / 168e6
        # the validation per sample that would leave the 180 MHz load at 80%
        room = (0.8 * 180e6 - nov) / (240 * n)
        printf "| %s | %d | %s | %d | %.0f | %.0f | %.0f | %.0f | %.0f | %s | %.0f%% %s | %.0f%% %s | %s | %s | %s |\n",
            set == "s" ? "float" : "double", n, mode, np, va / 1e3, rest / 1e3, pa / 1e3,
            so / 1e3, we / 1e3, every, l180, (l180 <= 80 ? "fits" : "no"), n180, (n180 <= 80 ? "fits" : "no"),
            (n > 16 ? "(RAM: 16 at most)" : sprintf("%.0f%% %s", l168, l168 <= 80 ? "fits" : "no")),
            (n > 16 ? "" : sprintf("%.0f%% %s", n168, n168 <= 80 ? "fits" : "no")),
            (room > 0 ? sprintf("%.0f (now %.0f)", room, va / n) : "none")
    }
    print ""
    print "The start of a take: from the first frame until every joint judges and the store of held"
    print "frames (src/outlier.c) is empty and idle, the joints solved once a second. Frames in"
    print "(calibrator + parse) as a queue: one arrives every 1/240 s, each is served when the ones"
    print "before it are, the solve waits below them. backlog = the most frames waiting at once"
    print "(bytes: as Flock of Birds records, 15 a sensor), drained = when the last that waited was done."
    print ""
    print "| path | sensors | hierarchy | start s | frames held | mean kcyc/frame | worst kcyc/frame | frames in, 180 MHz | backlog 180 MHz | drained | frames in, 168 MHz | backlog 168 MHz | drained |"
    print "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    for (k = 1; k <= NC; k++) {
        split(C[k], c, SUBSEP); set = c[1]; mode = c[2]; n = c[3]
        rf = R[set, "frame", "hi"]; pa = per * n * rf
        line = sprintf("| %s | %d | %s | %.1f | %d | %.0f | %.0f |", set == "s" ? "float" : "double", n, mode,
            SF[set, mode, n] / 240, H[set, mode, n], SM[set, mode, n] * rf / 1e3, SX[set, mode, n] * rf / 1e3)
        for (h = 0; h < 2; h++) {
            clk = h == 0 ? 180e6 : 168e6
            if (h == 1 && n > 16) { line = line " (RAM: 16 at most) | | |"; continue }
            queue(ST[set, mode, n], pa, rf, clk)
            line = line sprintf(" %.0f%% | %d frames, %.1f KiB | %s |", 100 * 240 * (SM[set, mode, n] * rf + pa) / clk,
                QF, QF * 15 * n / 1024, QT > 0 ? sprintf("%.1f s", QT) : "-")
        }
        print line
    }
    print ""
    print "The solve in cycles (upper bound), thousands: all at once (skc_calib_solve), and in parts"
    print ""
    print "| path | sensors | hierarchy | full solve + tree | one joint | one pair weighed (mean / most) | solve_weighed (tree from the weights, joints) |"
    print "|---|---|---|---|---|---|---|"
    for (k = 1; k <= NC; k++) {
        split(C[k], c, SUBSEP); set = c[1]; mode = c[2]; n = c[3]
        rs = R[set, "solve", "hi"]
        printf "| %s | %d | %s | %.0f | %.0f | %s | %s |\n", set == "s" ? "float" : "double", n, mode,
            S[set, mode, n] * rs / 1e3, J[set, mode, n] * rs / 1e3,
            mode == "given" ? "-" : sprintf("%.0f / %.0f", W[set, mode, n] * rs / 1e3, WM[set, mode, n] * rs / 1e3),
            mode == "given" ? "-" : sprintf("%.0f", SW[set, mode, n] * rs / 1e3)
    }
    # the frames of both hierarchies validate and judge alike: what the
    # inferred frame adds is its 465 more pair updates
    printf "\nper pair update at 32 sensors ((inferred - given) / (496 - 31) pairs):\n"
    for (p = 0; p < 2; p++) {
        set = p == 0 ? "s" : "d"
        x = (F[set, "inferred", 32] - F[set, "given", 32]) / 465
        printf "   %-13s %5d instructions, %5.0f cycles\n", set == "s" ? "float blocks" : "double path", x, x * R[set, "frame", "hi"]
    }
}'
