#!/bin/sh
# mcu_budget.sh: tools/mcu/budget.sh on measurements made up so that every
# number it prints can be worked out by hand (below): the steady load, the
# parse per record, the start's rows and the queue its frames build.
set -e
. tests/e2e/lib.sh
for s in s32 d32; do
    mkdir -p "$tmp/$s"
    # frames in: 1.5 cycles an instruction (upper bound), a solve 1.2
    printf 'kernel=%d insn=200000 cyc_lo=200000 cyc_hi=300000\n' 1 2 3 4 > "$tmp/$s/cycles.txt"
    echo 'kernel=5 insn=1000000 cyc_lo=1000000 cyc_hi=1200000' >> "$tmp/$s/cycles.txt"
    # the start: 10 frames of 1,000,000 instructions, then 20 of none
    list=1000000
    for i in 2 3 4 5 6 7 8 9 10; do list="$list,1000000"; done
    for i in $(seq 20); do list="$list,0"; done
    cat > "$tmp/$s/bench.txt" <<EOT
bench mode=validate sensors=8 frame_insn=80000
bench mode=given sensors=8 pairs=7 frames=240 frame_insn=200000 solve_insn=2000000 joint_insn=300000 joints_right=7 start_frames=30 start_mean_insn=333333 start_worst_insn=1000000 held_frames=30
start mode=given sensors=8 insn=$list
bench mode=stream sensors=8 frames=240 bytes_per_frame=120 parse_insn=16000
bench mode=stream sensors=16 frames=240 bytes_per_frame=240 parse_insn=24000
EOT
done
sh tools/mcu/budget.sh "$tmp" > "$tmp/out.log" 2>&1 || fail "budget.sh failed"
out=$tmp/out.log
# parse: the worst of 16000 / 8 and 24000 / 16 instructions a record
grep -q '^== Flock of Birds parser and framer: 2000 instructions per sensor record$' "$out" ||
    fail "parse per record"
# validation 80000 x 1.5 = 120 kcyc, rest (200000 - 80000) x 1.5 = 180, parse
# 2000 x 8 x 1.5 = 24, solve 2,000,000 x 1.2 = 2400 kcyc/s; load at 180 MHz
# (240 x 324,000 + 2,400,000) / 180e6 = 44.5%, less validation 28.5%; at 168
# MHz 47.7% and 30.6%; validation that fits: (0.8 x 180e6 - 51,360,000) /
# (240 x 8) = 48,250 a sample, now 15,000
row='| float | 8 | given | 7 | 120 | 180 | 24 | 2400 | 0 | - | 45% fits | 29% fits | 48% fits | 31% fits | 48250 (now 15000) |'
grep -qF "$row" "$out" || fail "the steady row: want $row"
# the start: 30 frames, 0.125 s; mean 333,333 x 1.5 = 500 kcyc, worst 1500.
# A frame arrives every 750,000 cycles at 180 MHz; frame k (1-10) takes
# 1,524,000 (1.5 M + the parse) and is done at k x 1,524,000; the empty ones
# take 24,000 each and wait while 15,240,000 + (k - 10) 24,000 > (k - 1)
# 750,000, i.e. up to frame 21, done at 15,504,000 cycles = 0.086 s; the most
# waiting at once: at frame 21's arrival (15.0 M) frames 10-21, 12 of them.
# Frames in at 180 MHz: 240 x (500,000 + 24,000) / 180e6 = 70%; the 12
# frames are 12 x 15 x 8 bytes = 1.4 KiB.
grep -F '| float | 8 | given | 0.1 | 30 | 500 | 1500 | 70% | 12 frames, 1.4 KiB | 0.1 s |' "$out" >/dev/null ||
    fail "the start's row"
# the solve table: 2,000,000 x 1.2 and 300,000 x 1.2
grep -qF '| float | 8 | given | 2400 | 360 | - | - |' "$out" || fail "the solve row"
# a trace and a timer that disagree are refused
sed -i 's/^kernel=1 insn=200000/kernel=1 insn=250000/' "$tmp/s32/cycles.txt"
! sh tools/mcu/budget.sh "$tmp" > "$tmp/bad.log" 2>&1 || fail "a trace 25% off the timer was taken"
grep -q 'they should agree' "$tmp/bad.log" || fail "no reason given"
ok "mcu budget: loads, parse, the start's queue"
