#!/bin/sh
# cycles.sh: Cortex-M4 cycles of the traced kernels of tools/mcu/bench.c
# (built with -DSKC_BENCH_TRACE), from QEMU's trace of every executed
# instruction and the instruction timings of the Cortex-M4 Technical
# Reference Manual (ARM DDI 0439, "Instruction set summary": cycle counts).
# Usage: sh tools/mcu/cycles.sh ELF [QEMU]. Prints, per kernel, the
# instructions and a lower and an upper bound of its cycles:
#   kernel=N insn=I cyc_lo=L cyc_hi=H
#
# Timings (lower / upper): data processing, multiply, long multiply 1; MLA,
# MLS 2; IT 0 / 1 (folded or not); LDR/STR single 1 when it follows another
# load or store (pipelined) else 2 / always 2; LDRD/STRD 3; LDM/STM/PUSH/POP
# 1 + registers; UDIV/SDIV 2 / 12; FPU single 1, VMLA/VFMA family 3, VDIV/VSQRT
# 14, VLDR/VSTR as LDR, VLDM/VSTM/VPUSH/VPOP 1 + words, VMOV of a core register
# pair 2; every taken branch or other write of the PC adds the pipeline
# refill P, 1 / 3. Memory is taken as zero-wait: SRAM is; flash through the
# STM32F4's ART accelerator is for code in its cache, and a miss costs wait
# states the upper bound's P = 3 only partly covers (tools/mcu/README.md).
set -e
ELF=$1
QEMU=${2:-qemu-system-arm}
OBJDUMP=${MCU_PFX:-arm-none-eabi-}objdump
GDB=${MCU_GDB:-gdb-multiarch}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
$OBJDUMP -d --no-show-raw-insn "$ELF" > "$tmp/dis.txt"
$OBJDUMP -d "$ELF" | awk -F'\t' '/^ +[0-9a-f]+:\t/ { a = $1; sub(/^ +/, "", a); sub(/:$/, "", a);
    b = $2; gsub(/ +$/, "", b); print a, (length(b) > 4 ? 4 : 2) }' > "$tmp/size.txt"
on=$(awk '/<bench_mark_on>:/ { a = $1; sub(/^0+/, "", a); print a }' "$tmp/dis.txt")
off=$(awk '/<bench_mark_off>:/ { a = $1; sub(/^0+/, "", a); print a }' "$tmp/dis.txt")
[ -n "$on" ] && [ -n "$off" ] || { echo "cycles: $ELF has no bench_mark_on/off" >&2; exit 1; }
# The kernels come after warm-ups of millions of instructions (bench.c's
# settle): QEMU logs only between the marks. It starts halted under its gdb
# stub; gdb stops at each mark and turns the instruction log on (at
# bench_mark_on) or, one instruction later, off (at bench_mark_off).
# guest_errors (nothing here) keeps the log file open between kernels.
mkfifo "$tmp/trace"
cat > "$tmp/ctl.gdb" <<EOF
set pagination off
set confirm off
target remote $tmp/gdb.sock
break *0x$on
break *0x$off
while 1
  continue
  if \$pc == 0x$on
    monitor log exec,nochain,guest_errors
  else
    stepi
    monitor log guest_errors
  end
end
EOF
timeout 900 "$QEMU" -M mps2-an386 -nographic -monitor none -serial none -singlestep \
    -d guest_errors -D "$tmp/trace" -chardev socket,path="$tmp/gdb.sock",server=on,wait=off,id=g \
    -gdb chardev:g -S -semihosting-config enable=on,target=native \
    -kernel "$ELF" > "$tmp/out.txt" &
qpid=$!
# gdb once the stub listens (in the background: QEMU may wait for the reader
# of its log, the awk below, before it listens)
(
    i=0
    while [ ! -S "$tmp/gdb.sock" ] && [ $i -lt 300 ]; do sleep 0.1; i=$((i + 1)); done
    timeout 900 "$GDB" -batch -nx -x "$tmp/ctl.gdb" "$ELF" > "$tmp/gdb.txt" 2>&1
) &
awk -v on="$on" -v off="$off" '
function hex(h,   i, v) {
    v = 0
    for (i = 1; i <= length(h); i++) v = v * 16 + index("0123456789abcdef", substr(h, i, 1)) - 1
    return v
}
function regs(ops,   s, n, i, parts, r, lo, hi, w) {
    s = ops; sub(/^[^{]*\{/, "", s); sub(/\}.*$/, "", s)
    n = split(s, parts, ",")
    w = 0
    for (i = 1; i <= n; i++) {
        r = parts[i]; gsub(/ /, "", r)
        if (r ~ /-/) {
            lo = r; sub(/-.*/, "", lo); hi = r; sub(/.*-/, "", hi)
            w += (substr(hi, 2) - substr(lo, 2) + 1) * (lo ~ /^d/ ? 2 : 1)
        } else {
            w += (r ~ /^d/ ? 2 : 1)
        }
    }
    return w
}
FILENAME == ARGV[1] { sz[$1] = $2; next }
FILENAME == ARGV[2] {
    if ($0 ~ /^ +[0-9a-f]+:\t/) {
        split($0, f, "\t"); a = f[1]; sub(/^ +/, "", a); sub(/:$/, "", a)
        m = f[2]; gsub(/ /, "", m); sub(/\.[wn]$/, "", m); mn[a] = m; op[a] = f[3]
    }
    next
}
{
    if (!match($0, /\[[0-9a-f]+\/[0-9a-f]+\//)) next
    s = substr($0, RSTART + 1, RLENGTH - 2); sub(/^[0-9a-f]+\//, "", s)
    pc = s; sub(/^0+/, "", pc); if (pc == "") pc = "0"
    if (counting && prev != "") {
        # cost of the previous instruction, now that we know where it went
        m = mn[prev]; o = op[prev]; lo = 1; hi = 1
        ls = 0
        if (m ~ /^it/) { lo = 0; hi = 1 }
        else if (m ~ /^(ldrd|strd)/) { lo = 3; hi = 3; ls = 1 }
        else if (m ~ /^(ldm|stm|push|pop)/) { lo = hi = 1 + regs(o); ls = 1 }
        else if (m ~ /^(vldm|vstm|vpush|vpop)/) { lo = hi = 1 + regs(o); ls = 1 }
        else if (m ~ /^(ldr|str|vldr|vstr)/) { lo = (prevls ? 1 : 2); hi = 2; ls = 1 }
        else if (m ~ /^(mla|mls)/) { lo = hi = 2 }
        else if (m ~ /^(udiv|sdiv)/) { lo = 2; hi = 12 }
        else if (m ~ /^(vmla|vmls|vnmla|vnmls|vfma|vfms|vfnma|vfnms)/) { lo = hi = 3 }
        else if (m ~ /^(vdiv|vsqrt)/) { lo = hi = 14 }
        else if (m ~ /^vmov/ && o ~ /r[0-9]+, *r[0-9]+|, *r[0-9]+, *r[0-9]+/) { lo = hi = 2 }
        else if (m ~ /^(tbb|tbh)/) { lo = hi = 2 }
        # taken: the next instruction is not the one after it
        want = sprintf("%x", hex(prev) + sz[prev])
        if (pc != want) { lo += 1; hi += 3 }
        ni[k]++; clo[k] += lo; chi[k] += hi
        prevls = ls
    }
    if (pc == on) { k++; counting = 1; prev = ""; prevls = 0; next }
    if (pc == off) { counting = 0; prev = ""; next }
    if (counting) prev = pc
}
END { for (i = 1; i <= k; i++) printf "kernel=%d insn=%d cyc_lo=%d cyc_hi=%d\n", i, ni[i], clo[i], chi[i] }
' "$tmp/size.txt" "$tmp/dis.txt" "$tmp/trace"
wait $qpid || { echo "cycles: the traced run of $ELF failed" >&2; cat "$tmp/out.txt" "$tmp/gdb.txt" >&2; exit 1; }
