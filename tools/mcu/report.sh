#!/bin/sh
# report.sh: what `make mcu` prints after building (tools/mcu/mcu.mk), and the
# checks that fail it. Usage: sh tools/mcu/report.sh BUILD_DIR CORE_SOURCES...
# Environment from mcu.mk: MCU_PFX, MCU_CFLAGS, MCU_STACK, MCU_TRAP, MCU_PICO_LD.
#
# Fails (exit 1) when a core object references an allocator, when the trap
# does not fire on a probe that calls malloc, or when an image has an
# allocator or a syscall in it.
set -e
B=$1
shift
CORE="$*"
NM=${MCU_PFX}nm
SIZE=${MCU_PFX}size
CC=${MCU_PFX}gcc
ALLOC='malloc|calloc|realloc|reallocf|free|aligned_alloc|memalign|posix_memalign|valloc|pvalloc|_malloc_r|_calloc_r|_realloc_r|_free_r|_memalign_r|sbrk|_sbrk|_sbrk_r'
SYSCALL='_?(read|write|open|close|lseek|fstat|stat|isatty|kill|getpid|exit|_exit|gettimeofday|times|unlink|link|fork|execve|wait)'
MATH='^(a?(sin|cos|tan)h?|atan2|sqrt|cbrt|hypot|pow|exp2?|expm1|log(10|2|1p)?|fabs|floor|ceil|trunc|l?l?round|l?l?rint|nearbyint|fmod|remainder|fmin|fmax|fma|copysign|nan|frexp|ldexp|modf|scalbn)f?$'
fail=0
objs() { for s in $CORE; do printf '%s ' "$B/$1/${s%.c}.o"; done; }
ver() { dpkg-query -W -f='${Version}' "$1" 2>/dev/null || echo "?"; }
kib() { awk -v b="$1" 'BEGIN { printf "%.1f KiB", b / 1024 }'; }

for s in s32 s16 newlib; do
    for o in $(objs $s); do
        [ -f "$o" ] || { echo "mcu: $o is missing (make mcu builds it)" >&2; exit 1; }
    done
done

echo "== skelcal core on a Cortex-M4F"
echo "   compiler  $($CC --version | head -n 1)"
echo "   libc      picolibc $(ver picolibc-arm-none-eabi) for the images; newlib $(ver libnewlib-arm-none-eabi) (nano) for the control"
echo "   flags     $MCU_CFLAGS"
echo "   core      $(echo "$CORE" | wc -w) files: $CORE"

echo
echo "== core objects, SKC_MAX_SENSORS=32 ($B/s32): arm-none-eabi-size"
# shellcheck disable=SC2046
$SIZE -t $(objs s32) | sed "s|$B/s32/||"
for s in s16 newlib; do
    # shellcheck disable=SC2046
    printf '   %-6s ' "$s"; $SIZE -t $(objs $s) | tail -n 1 | sed "s|(TOTALS)|(totals, $B/$s)|"
done

echo
echo "== arm-none-eabi-nm -u: what each core object takes from outside the core"
echo "   (skc_* are other core objects; __aeabi_* are libgcc's software double"
echo "   arithmetic: the M4F's FPv4-SP unit has no double precision)"
all=""
for o in $(objs s32); do
    u=$($NM -u "$o" | awk '{ print $NF }' | grep -v '^skc_' || true)
    ext=$(echo "$u" | grep -v '^__aeabi_' | tr '\n' ' ' || true)
    n=$(echo "$u" | grep -c '^__aeabi_' || true)
    printf '   %-20s %s%s\n' "${o#"$B"/s32/}" "$ext" "$([ "$n" -gt 0 ] && echo "+ $n __aeabi_*")"
    all="$all $u"
done
u=$(echo "$all" | tr ' ' '\n' | grep . | sort -u)
echo "   ---"
echo "   libc    $(echo "$u" | grep -v '^__' | grep -vE "$MATH" | tr '\n' ' ')"
echo "   libm    $(echo "$u" | grep -E "$MATH" | tr '\n' ' ')"
echo "   libgcc  $(echo "$u" | grep '^__' | tr '\n' ' ')"
stdio=""
for o in $(objs s32); do
    $NM -u "$o" | awk '{ print $NF }' | grep -qxE 'fprintf|fputs|fputc|fwrite|ferror|putc|fflush' &&
        stdio="$stdio ${o#"$B"/s32/}"
done
echo "   FILE *  ${stdio# }: they write to a stream their caller opened (nothing here opens one)"

echo
echo "== no-heap gate: no core object of any build references an allocator"
for s in s32 s16 newlib; do
    for o in $(objs $s); do
        bad=$($NM -u "$o" | awk '{ print $NF }' | grep -xE "$ALLOC" | tr '\n' ' ' || true)
        if [ -n "$bad" ]; then
            echo "   FAIL $o references $bad"
            fail=1
        fi
    done
done
[ $fail -eq 0 ] && echo "   ok: $(echo "$CORE" | wc -w) objects x 3 builds, none names $(echo "$ALLOC" | tr '|' ' ')"

echo
echo "== the trap: every allocator name wrapped (-Wl,--wrap=NAME) onto an undefined __wrap_NAME"
mkdir -p "$B/trap"
printf '%s\n' '#include <stdlib.h>' 'int main(void);' \
    'int main(void) { void *p = malloc(8); p = realloc(p, 16); free(p); return calloc(1, 1) != NULL; }' \
    > "$B/trap/probe.c"
# shellcheck disable=SC2086
if $CC $MCU_PICO_LD -Tpicolibc.ld "$B/trap/probe.c" -o "$B/trap/probe.elf" > "$B/trap/probe.log" 2>&1; then
    echo "   FAIL: a probe calling malloc / realloc / free / calloc linked: the trap is not armed"
    fail=1
else
    echo "   armed: a probe calling them fails to link: $(grep -o "undefined reference to .__wrap_[a-z_]*" "$B/trap/probe.log" | sed 's/.*__wrap_//' | sort -u | tr '\n' ' ')"
fi

echo
echo "== firmware images (picolibc, trap on, no syscall layer): they linked, so no"
echo "   function of the core needs a heap or an OS. arm-none-eabi-size (s32's bss"
echo "   column includes the ${MCU_STACK}-byte stack reserve; s16 has its stack in the"
echo "   STM32F407's 64 KiB CCM, mcu.mk's MCU_STACK_CCM):"
for s in s32 s16; do
    n=$([ $s = s32 ] && echo 32 || echo 16)
    e=$B/$s/skelcal-mcu.elf
    $SIZE "$e" "$B/$s/skelcal-mcu-gc.elf" | sed -n '1!p' | sed "s|$B/||; s|skelcal-mcu.elf|& (whole core)|; s|skelcal-mcu-gc.elf|& (--gc-sections: what main.c uses)|" | sed 's/^/   /'
    bad=$($NM "$e" | awk '$2 ~ /^[TtWw]$/ { print $3 }' | grep -xE "$ALLOC|$SYSCALL" | tr '\n' ' ' || true)
    if [ -n "$bad" ]; then
        echo "   FAIL $e defines $bad"
        fail=1
    fi
    sz() { echo $((0x$($NM -S "$B/$s/tools/mcu/main.o" | awk -v n="$1" '$4 == n { print $2 }'))); }
    secs=$($SIZE -A "$e")
    sec() { echo "$secs" | awk -v n="$1" '$1 == n { v = $2 } END { print v + 0 }'; }
    calib=$(sz cal)
    stream=$(sz stream)
    ram=$(($(sec .data) + $(sec .tdata) + $(sec .tbss) + $(sec .bss)))
    echo "   SKC_MAX_SENSORS=$n: sizeof(struct skc_calib) = $calib ($(kib "$calib")), sizeof(struct skc_stream) = $stream ($(kib "$stream"))"
    echo "     RAM: data + bss = $ram ($(kib $ram)), of which main.c's demo buffers $((ram - calib - stream)) (device emulator, frame, line)"
    echo "     with the $MCU_STACK-byte stack reserve: $((ram + MCU_STACK)) bytes ($(kib $((ram + MCU_STACK))));" \
        "a firmware with only calibrator + stream + stack: $(kib $((calib + stream + MCU_STACK)))"
    eval "need_$s=$((calib + stream + MCU_STACK))"
    eval "ram_$s=$ram"
done
# shellcheck disable=SC2154
echo "   s16 on the STM32F407, stack in the CCM: the 128 KiB SRAM holds data + bss, $(kib "$ram_s16"):" \
    "$(kib $((131072 - ram_s16))) spare"
# shellcheck disable=SC2154
echo "   linked for: s32 the STM32F469's 320 KiB of contiguous SRAM, s16 the STM32F407's 128 KiB: both fit (the linker checks)"

echo
echo "== largest stack frames (-fstack-usage; the stack is not in the sizes above):"
for s in s32 s16; do
    printf '   %s: ' "$s"
    # shellcheck disable=SC2046
    cat $(objs $s | sed 's/\.o /.su /g') | sort -t "$(printf '\t')" -k2 -n -r | head -n 5 |
        awk -F '\t' '{ n = split($1, a, ":"); sub(/\..*/, "", a[n]); printf "%s%s %s", (NR > 1 ? ", " : ""), a[n], $2 }'
    echo
done

echo
echo "== which Cortex-M4F parts: calibrator + stream + ${MCU_STACK}-byte stack in the largest contiguous RAM block"
fit() { awk -v need="$1" -v blk="$2" 'BEGIN { d = (blk * 1024 - need) / 1024
    printf "%s (%+.1f KiB)", (d >= 0 ? "fits" : "no"), d }'; }
printf '   %-24s %7s  %-16s %-16s\n' part "block" "32 sensors" "16 sensors"
while read -r part blk note; do
    f32=$(fit "$need_s32" "$blk")
    f16=$(fit "$need_s16" "$blk")
    printf '   %-24s %3s KiB  %-16s %-16s %s\n' "$part" "$blk" "$f32" "$f16" "$note"
done <<'EOF'
nRF52832 64
STM32F401xE 96
STM32F405/407/415/417 128 (+64 KiB CCM: 192 KiB in all; with the stack in the CCM, 16 sensors fit: above)
STM32F411xE/F446 128
STM32F427/429/437/439 192 (+64 KiB CCM: 256 KiB in all)
nRF52840 256
SAMD51J20/SAME54P20 256
TM4C1294NCPDT 256
STM32F469/479 320 (+64 KiB CCM)
STM32L4R5/L4S5 640
EOF

echo
c=$B/newlib/skelcal-mcu-newlib.elf
echo "== the newlib-nano control ($c): the same sources on newlib, trap off"
$SIZE "$c" | sed -n '1!p' | sed "s|$B/||; s/^/   /"
echo "   how the allocator got into it (linker map: member <- who pulled it in):"
awk '
function short(f) { sub(/.*\//, "", f); sub(/^lib[a-z_]*\.a\(lib_a-/, "", f); sub(/\)$/, "", f); return f }
/^Archive member included/ { on = 1; next }
on && /^(Discarded input sections|Allocating common symbols|Memory Configuration)/ { on = 0 }
!on { next }
/^[^ \t]/ { m = short($1); if (NF >= 3) { ref[m] = short($2); sym[m] = $3 } next }
/^[ \t]/ && m != "" { if (NF == 1) { ref[m] = "-u"; sym[m] = $1 } else { ref[m] = short($1); sym[m] = $2 } }
END {
    for (m in sym) {
        s = sym[m]; gsub(/[()]/, "", s)
        if (s !~ /^(malloc|_malloc_r|_calloc_r|_realloc_r|_free_r|_sbrk_r)$/) continue
        line = s; r = m; k = 0
        while ((r in ref) && k++ < 12) { t = sym[r]; gsub(/[()]/, "", t); line = line " <- " r "[" t "]"; r = ref[r] }
        print "     " line " <- " r
    }
}' "$c.map" | sort
echo "   (each line is the first reference only: dtoa.o (printf %f %g %E) and mprec.o (the"
echo "   bignums of dtoa and strtod) allocate, newlib's FILE buffers too; make mcu-run shows"
echo "   the heap it took, and the integers newlib-nano prints as 'ld')"

echo
if [ $fail -ne 0 ]; then
    echo "mcu: FAILED (see FAIL above)"
    exit 1
fi
echo "mcu: ok: the core builds freestanding for the Cortex-M4F and links with no heap and no OS"
