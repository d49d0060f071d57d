# tools/mcu/mcu.mk: the skelcal core on a Cortex-M4F, included by
# the top Makefile.
#
#   make mcu        the core with arm-none-eabi-gcc, freestanding, -Werror, for
#                   SKC_MAX_SENSORS=32 and 16; the no-heap gate; firmware images
#                   linked with every allocator name trapped and no syscall layer;
#                   sizes (text, data, bss) per object and per image; RAM per part
#   make mcu-run    the firmware under QEMU (mps2-an386, a Cortex-M4F): both
#                   configurations on picolibc, and the newlib-nano control
#   make mcu-clean
#
# Everything lands in build-mcu/. What is built and why: tools/mcu/README.md.
# Missing Debian packages are installed first (tools/mcu/toolchain.sh).

MCU_BUILD ?= build-mcu
MCU_PFX   ?= arm-none-eabi-
MCU_CC     = $(MCU_PFX)gcc
MCU_QEMU  ?= qemu-system-arm
# Stack reserved above .bss in every image; the linker fails when data + bss +
# this do not fit the part's RAM. mcu-run prints what the firmware touched
# (11.5 KiB for 32 sensors: infer_tree's frame alone is 8.5 KiB).
MCU_STACK ?= 16384

MCU_ARCH   = -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
MCU_CFLAGS = $(MCU_ARCH) -Os -ffunction-sections -fdata-sections -ffreestanding -fstack-usage \
             $(WARN) -Werror -Iinclude -Itools/mcu -MMD -MP

# The core and the tracker parsers: the library (LIB_SRC, top Makefile) less
# the serial transports (termios, poll, libserialport: they open ports). A new
# file is in until listed here with its reason (tools/mcu/README.md). Modules that write through a FILE *
# their caller gives (report, capture, bvh, residual) are in: they open nothing.
MCU_EXCLUDE = drivers/serial%.c
MCU_CORE    = $(filter-out $(MCU_EXCLUDE),$(LIB_SRC))

# Builds of the same sources: two configurations on picolibc (its printf
# and strtod need no heap), and the control on newlib-nano. s32 sums the pair
# terms in float blocks (SKC_PAIR_FLOAT_BLOCK, include/skelcal/pair_block.h:
# the FPv4-SP has no double), s16 too, with its stack in the STM32F407's CCM
# (MCU_STACK_CCM: with it in SRAM the float blocks leave the 128 KiB 11 KiB
# short). d32 is s32 on the double path, built only for the cycle
# benchmark's comparison.
# MCU_CAPS: what the chips' RAM cannot hold of the host's capacities (config.h):
# the early-seconds store of held frames at 12 instead of 24 (a corrupted record
# of the first seconds is then more likely to stay in: tools/mcu/README.md),
# 4 slips a take kept instead of 16 (later ones are still reported live).
MCU_SETS        = s32 s16 d32 newlib
MCU_CAPS        = -DSKC_TREE_EVIDENCE=0 -DSKC_OUTLIER_HOLD=12 -DSKC_MAX_SLIPS=4
MCU_DEFS_s32    = --specs=picolibc.specs -DSKC_MAX_SENSORS=32 $(MCU_CAPS) -DSKC_PAIR_FLOAT_BLOCK=1
MCU_DEFS_s16    = --specs=picolibc.specs -DSKC_MAX_SENSORS=16 $(MCU_CAPS) -DSKC_PAIR_FLOAT_BLOCK=1
MCU_DEFS_d32    = --specs=picolibc.specs -DSKC_MAX_SENSORS=32 $(MCU_CAPS) -DSKC_PAIR_FLOAT_BLOCK=0
MCU_DEFS_newlib = --specs=nano.specs -DSKC_MAX_SENSORS=32 $(MCU_CAPS) -DSKC_PAIR_FLOAT_BLOCK=1

# Every allocator entry of picolibc and newlib, wrapped onto __wrap_<name>,
# which nothing defines: one reference anywhere in an image fails its link.
MCU_TRAP  = malloc calloc realloc free reallocf aligned_alloc memalign posix_memalign valloc \
            pvalloc _malloc_r _calloc_r _realloc_r _free_r _memalign_r sbrk _sbrk _sbrk_r
MCU_TRAPS = $(foreach f,$(MCU_TRAP),-Wl,--wrap=$(f))

# picolibc images: its crt0 (FPU on, .data, .bss, TLS, main) and picolibc.ld,
# no --oslib: no read/write/exit/time underneath, so no I/O can link either.
# -T comes last on purpose: picolibc.ld tests DEFINED(__stack_size), true only
# for a --defsym given before the script.
MCU_PICO_LD  = $(MCU_ARCH) --specs=picolibc.specs --crt0=minimal $(MCU_TRAPS) -Wl,--fatal-warnings
# the stack: MCU_STACK bytes reserved above .bss in the image's RAM ...
MCU_STACK_RAM = -Wl,--defsym=__stack_size=$(MCU_STACK)
# ... or the STM32F405/407's 64 KiB core-coupled RAM at 0x10000000 (CPU only,
# no DMA: nothing else of the firmware needs it), so that the 128 KiB of SRAM
# holds the calibrator with the float blocks (tools/mcu/README.md, "Which parts")
MCU_STACK_CCM = -Wl,--defsym=__stack=0x10010000 -Wl,--defsym=__stack_size=0
MCU_MEM      = -Wl,--defsym=__flash=$(1) -Wl,--defsym=__flash_size=$(2) \
               -Wl,--defsym=__ram=$(3) -Wl,--defsym=__ram_size=$(4)
# The part each configuration is linked for, so that the linker checks the fit
# (tools/mcu/README.md, "Which parts"): s32 the STM32F469/479 (2 MiB flash,
# 320 KiB contiguous SRAM), s16 the STM32F405/407 (1 MiB flash, 128 KiB
# contiguous SRAM; the stack in its 64 KiB CCM). report.sh tabulates other parts.
MCU_MEM_s32  = $(call MCU_MEM,0x08000000,2048K,0x20000000,320K) $(MCU_STACK_RAM)
MCU_MEM_s16  = $(call MCU_MEM,0x08000000,1024K,0x20000000,128K) $(MCU_STACK_CCM)
MCU_MEM_qemu = $(call MCU_MEM,0x00000000,4096K,0x20000000,4096K) $(MCU_STACK_RAM)

MCU_QEMU_RUN = timeout 120 $(MCU_QEMU) -M mps2-an386 -nographic -monitor none -serial none \
               -semihosting-config enable=on,target=native -kernel
# The cycle benchmark (tools/mcu/bench.c): -icount shift=3 makes QEMU's clock
# advance 8 ns per executed instruction, so the board's 25 MHz timer ticks
# once every 5 instructions, whatever the host's speed.
MCU_QEMU_BENCH = timeout 600 $(MCU_QEMU) -M mps2-an386 -nographic -monitor none -serial none \
               -icount shift=3,align=off,sleep=off -semihosting-config enable=on,target=native -kernel
MCU_BENCH_SETS = s32 d32

# The source list as a file that changes only when the list does: images
# depend on it, so a file joining or leaving the core relinks them (the top
# Makefile's .SECONDARY would otherwise let an image outlive a missing object).
$(MCU_BUILD)/core.list: mcu-force
	@mkdir -p $(@D)
	@echo '$(MCU_CORE)' | cmp -s - $@ || echo '$(MCU_CORE)' > $@

define MCU_SET
MCU_OBJ_$(1) := $$(MCU_CORE:%.c=$(MCU_BUILD)/$(1)/%.o)
MCU_FW_$(1)  := $(MCU_BUILD)/$(1)/tools/mcu/main.o
# the set's flags as a file that changes only when they do: a new -D
# (SKC_PAIR_FLOAT_BLOCK changes struct skc_calib) rebuilds every object
$(MCU_BUILD)/$(1)/flags: mcu-force
	@mkdir -p $$(@D)
	@echo '$$(MCU_CFLAGS) $$(MCU_DEFS_$(1))' | cmp -s - $$@ || echo '$$(MCU_CFLAGS) $$(MCU_DEFS_$(1))' > $$@
$(MCU_BUILD)/$(1)/%.o: %.c $(MCU_BUILD)/$(1)/flags | mcu-toolchain
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  CC  $$< [mcu $(1)]")
	$$(Q)$$(MCU_CC) $$(MCU_CFLAGS) $$(MCU_DEFS_$(1)) -c $$< -o $$@
$(MCU_BUILD)/$(1)/tools/mcu/out-semihost.o: tools/mcu/out.c $(MCU_BUILD)/$(1)/flags | mcu-toolchain
	@mkdir -p $$(@D)
	$$(Q)$$(MCU_CC) $$(MCU_CFLAGS) $$(MCU_DEFS_$(1)) -DSKC_MCU_SEMIHOST -c $$< -o $$@
endef
$(foreach s,$(MCU_SETS),$(eval $(call MCU_SET,$(s))))

# picolibc images of one configuration: the whole core (--no-gc-sections,
# picolibc.specs turning it on: every function of every core object is
# linked, so every reference must resolve without a heap or an OS), the same
# with --gc-sections (what this firmware keeps), and the semihosting one for QEMU.
define MCU_IMAGES
$(MCU_BUILD)/$(1)/skelcal-mcu.elf: $$(MCU_OBJ_$(1)) $$(MCU_FW_$(1)) $(MCU_BUILD)/$(1)/tools/mcu/out.o \
  $(MCU_BUILD)/core.list
	@$$(if $$(Q),echo "  LD  $$@")
	$$(Q)$$(MCU_CC) $$(MCU_PICO_LD) $$(MCU_MEM_$(1)) -Wl,--no-gc-sections -Wl,-Map=$$@.map \
	  -Tpicolibc.ld $$(filter %.o,$$^) -lm -o $$@
$(MCU_BUILD)/$(1)/skelcal-mcu-gc.elf: $$(MCU_OBJ_$(1)) $$(MCU_FW_$(1)) $(MCU_BUILD)/$(1)/tools/mcu/out.o \
  $(MCU_BUILD)/core.list
	@$$(if $$(Q),echo "  LD  $$@")
	$$(Q)$$(MCU_CC) $$(MCU_PICO_LD) $$(MCU_MEM_$(1)) -Wl,--gc-sections -Tpicolibc.ld \
	  $$(filter %.o,$$^) -lm -o $$@
$(MCU_BUILD)/$(1)/skelcal-mcu-qemu.elf: $$(MCU_OBJ_$(1)) $$(MCU_FW_$(1)) \
  $(MCU_BUILD)/$(1)/tools/mcu/out-semihost.o $(MCU_BUILD)/core.list
	@$$(if $$(Q),echo "  LD  $$@")
	$$(Q)$$(MCU_CC) $$(MCU_PICO_LD) $$(MCU_MEM_qemu) -Wl,--no-gc-sections -Tpicolibc.ld \
	  $$(filter %.o,$$^) -lm -o $$@
endef
$(eval $(call MCU_IMAGES,s32))
$(eval $(call MCU_IMAGES,s16))

# The cycle benchmark of one configuration, for QEMU's memory map. Linked
# with picolibc's speed build (the size build's memcpy and memset go a byte
# at a time, 4 instructions a byte: a firmware that must keep up links the
# other), and with the calibrator's frames wrapped, so that bench.c times
# them inside the stream too.
MCU_BENCH_LD = $(MCU_PICO_LD) --picolibc-buildtype=release -Wl,--wrap=skc_calib_add_frame \
               $(MCU_MEM_qemu) -Wl,--gc-sections -Tpicolibc.ld
define MCU_BENCH
$(MCU_BUILD)/$(1)/skelcal-bench.elf: $$(MCU_OBJ_$(1)) $(MCU_BUILD)/$(1)/tools/mcu/bench.o \
  $(MCU_BUILD)/$(1)/tools/mcu/out-semihost.o $(MCU_BUILD)/core.list tools/mcu/mcu.mk
	@$$(if $$(Q),echo "  LD  $$@")
	$$(Q)$$(MCU_CC) $$(MCU_BENCH_LD) $$(filter %.o,$$^) -lm -o $$@
endef
$(foreach s,$(MCU_BENCH_SETS),$(eval $(call MCU_BENCH,$(s))))
# The same built to run only the traced kernels (tools/mcu/cycles.sh).
define MCU_TRACE
$(MCU_BUILD)/$(1)/tools/mcu/bench-trace.o: tools/mcu/bench.c $(MCU_BUILD)/$(1)/flags | mcu-toolchain
	@mkdir -p $$(@D)
	$$(Q)$$(MCU_CC) $$(MCU_CFLAGS) $$(MCU_DEFS_$(1)) -DSKC_BENCH_TRACE -c $$< -o $$@
$(MCU_BUILD)/$(1)/skelcal-trace.elf: $$(MCU_OBJ_$(1)) $(MCU_BUILD)/$(1)/tools/mcu/bench-trace.o \
  $(MCU_BUILD)/$(1)/tools/mcu/out-semihost.o $(MCU_BUILD)/core.list tools/mcu/mcu.mk
	@$$(if $$(Q),echo "  LD  $$@")
	$$(Q)$$(MCU_CC) $$(MCU_BENCH_LD) $$(filter %.o,$$^) -lm -o $$@
endef
MCU_TRACE_SETS = s32 d32
$(foreach s,$(MCU_TRACE_SETS),$(eval $(call MCU_TRACE,$(s))))
MCU_BENCH_ELF = $(foreach s,$(MCU_BENCH_SETS),$(MCU_BUILD)/$(s)/skelcal-bench.elf)

# The control: the same sources on newlib-nano, traps off (it would not link),
# with a start-up of our own and an _sbrk that counts (tools/mcu/newlib-crt.c).
# -u _printf_float: without it newlib-nano prints nothing for %f.
$(MCU_BUILD)/newlib/skelcal-mcu-newlib.elf: $(MCU_OBJ_newlib) $(MCU_FW_newlib) \
  $(MCU_BUILD)/newlib/tools/mcu/out-semihost.o $(MCU_BUILD)/newlib/tools/mcu/newlib-crt.o \
  tools/mcu/newlib-qemu.ld $(MCU_BUILD)/core.list
	@$(if $(Q),echo "  LD  $@")
	$(Q)$(MCU_CC) $(MCU_ARCH) --specs=nano.specs --specs=nosys.specs -nostartfiles -u _printf_float \
	  -T tools/mcu/newlib-qemu.ld -Wl,-Map=$@.map $(filter %.o,$^) -lm -o $@

MCU_ELF = $(foreach s,s32 s16,$(MCU_BUILD)/$(s)/skelcal-mcu.elf $(MCU_BUILD)/$(s)/skelcal-mcu-gc.elf) \
          $(MCU_BUILD)/newlib/skelcal-mcu-newlib.elf

.PHONY: mcu-toolchain mcu-run mcu-bench mcu-clean mcu-force
mcu-toolchain:
	@sh tools/mcu/toolchain.sh

mcu: $(MCU_ELF)
	@MCU_PFX="$(MCU_PFX)" MCU_STACK="$(MCU_STACK)" MCU_CFLAGS="$(MCU_CFLAGS)" \
	  MCU_PICO_LD="$(MCU_PICO_LD)" sh tools/mcu/report.sh $(MCU_BUILD) $(MCU_CORE)

mcu-run: $(MCU_BUILD)/s32/skelcal-mcu-qemu.elf $(MCU_BUILD)/s16/skelcal-mcu-qemu.elf \
         $(MCU_BUILD)/newlib/skelcal-mcu-newlib.elf
	@sh tools/mcu/toolchain.sh qemu
	@set -e; for s in s32 s16; do echo "== $(MCU_BUILD)/$$s/skelcal-mcu-qemu.elf (picolibc)"; \
	  $(MCU_QEMU_RUN) $(MCU_BUILD)/$$s/skelcal-mcu-qemu.elf; done
	@echo "== $(MCU_BUILD)/newlib/skelcal-mcu-newlib.elf (newlib-nano control: integers print as 'ld')"
	@$(MCU_QEMU_RUN) $(MCU_BUILD)/newlib/skelcal-mcu-newlib.elf
	@echo "mcu-run: the firmware found both joints on the Cortex-M4F (QEMU), every image"
	@$(MAKE) --no-print-directory mcu-bench

# Instructions counted under QEMU, turned into cycles and the 240 Hz budget
# (tools/mcu/budget.sh; tools/mcu/README.md, "Cycles"), which it also writes
# into tools/mcu/README.md ("Budget at 240 Hz").
# Cycles per instruction of the traced kernels: QEMU logs every instruction
# (-singlestep -d exec), cycles.sh weighs each by the M4's timings; minutes,
# so kept until the core changes.
$(MCU_BUILD)/%/cycles.txt: $(MCU_BUILD)/%/skelcal-trace.elf tools/mcu/cycles.sh
	@sh tools/mcu/toolchain.sh qemu
	@echo "  TRACE $< (a few minutes)"
	$(Q)MCU_PFX="$(MCU_PFX)" sh tools/mcu/cycles.sh $< $(MCU_QEMU) > $@.tmp && mv $@.tmp $@

mcu-bench: $(MCU_BENCH_ELF) $(foreach s,$(MCU_TRACE_SETS),$(MCU_BUILD)/$(s)/cycles.txt)
	@sh tools/mcu/toolchain.sh qemu
	@set -e; for s in $(MCU_BENCH_SETS); do $(MCU_QEMU_BENCH) $(MCU_BUILD)/$$s/skelcal-bench.elf \
	  > $(MCU_BUILD)/$$s/bench.txt 2>&1 || { cat $(MCU_BUILD)/$$s/bench.txt; \
	  echo "mcu-bench: $(MCU_BUILD)/$$s/skelcal-bench.elf failed"; exit 1; }; done
	@sh tools/mcu/budget.sh $(MCU_BUILD) tools/mcu/README.md

mcu-clean:
	rm -rf $(MCU_BUILD)

-include $(shell find $(MCU_BUILD) -name '*.d' 2>/dev/null)
