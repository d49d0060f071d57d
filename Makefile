# skelcal: one Makefile, no other build system.
#
#   make            programs into bin/
#   make test       layering check, unit tests (cmocka), the small-capacity and
#                   robust-hierarchy builds, end-to-end tests, the no-heap check
#   make sanitize   the unit and end-to-end tests again under ASan + UBSan
#   make bench      benchmarks, each beside the peer it is compared with
#   make bench-accuracy   skelcal beside the paper's figures (tools/accuracy/ACCURACY.md)
#   make soak       an hour of take through a pty into the daemon (minutes)
#   make install    PREFIX=/usr/local DESTDIR=  binaries, man pages, systemd unit
#   make deps       install the Debian packages this needs (as root)
#   make fuzz       every parser under libFuzzer (FUZZ_SECONDS each): tests/fuzz/fuzz.mk
#   make mcu        the core for a Cortex-M4F (arm-none-eabi-gcc): tools/mcu/mcu.mk
#
# User CFLAGS/LDFLAGS add to the project's own. WERROR=1 makes warnings errors (CI).
# V=1 shows the commands.

PREFIX  ?= /usr/local
BINDIR  ?= $(PREFIX)/bin
MANDIR  ?= $(PREFIX)/share/man
UNITDIR ?= $(PREFIX)/lib/systemd/system
DOCDIR  ?= $(PREFIX)/share/doc/skelcal
DESTDIR ?=
BUILD   ?= build
BIN     ?= bin

CC      ?= cc
OPT     ?= -O2 -g
WARN     = -std=c11 -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion \
           -Wstrict-prototypes -Wmissing-prototypes -Wundef -Wwrite-strings
ifeq ($(WERROR),1)
WARN    += -Werror
endif
DEFS    ?=
PKGS     = cmocka lapacke libserialport
PKGCFG  := $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
SKC_CFLAGS  = $(WARN) $(OPT) $(SAN) $(DEFS) -D_POSIX_C_SOURCE=200809L $(INC) -MMD -MP \
              $(PKGCFG) $(CFLAGS)
SKC_LDFLAGS = $(SAN) $(LDFLAGS)
LIBM       = -lm
LIBSP     := $(shell pkg-config --libs libserialport 2>/dev/null || echo -lserialport)
LIBCMOCKA := $(shell pkg-config --libs cmocka 2>/dev/null || echo -lcmocka)
LIBCURSES := $(shell pkg-config --libs ncursesw 2>/dev/null || echo -lncursesw)
LIBLAPACKE := $(shell pkg-config --libs lapacke 2>/dev/null || echo -llapacke) -llapack -lblas

# ---- the sources, by layer --------------------------------------------------
# Each layer sees only the headers below it: its include path is all it gets,
# and tests/layers.sh checks the quoted includes (make check-layers).
#
#   src/       the fixed-memory core: poses, accumulators, solver, joints,
#              tree, slip, calibrator, its writers          -Iinclude
#   drivers/   the wire: serial transports, tracker protocols, the stream that
#              feeds a driver's samples to the calibrator   -Iinclude
#   tools/     the programs and what only they share        -Iinclude -Itools
#   tests/     unit tests may open a driver's private header
CORE = rot pose frame pair pair_block jacobi joint outlier tree slip guide hinge calib \
       hierarchy checkpoint capture report skeleton console logfmt bvh residual error
WIRE = serial serial_common serial_fd driver wire fob fastrak liberty csv stream
LIB_SRC  := $(CORE:%=src/%.c) $(WIRE:%=drivers/%.c)
LIB_OBJ  := $(LIB_SRC:%.c=$(BUILD)/%.o)
LIB      := $(BUILD)/libskelcal.a

# What the programs share: the command line, the end-of-take replay.
TOOLS    = tools/cli tools/options tools/replay tools/apply
# The simulator (tools/sim/), the accuracy harness (tools/accuracy/), the
# benchmarks' clocks and peers (tools/bench/).
SIM      = $(addprefix tools/sim/,gen model motion noise out rng skel asf bvh cli) tools/options
ACCURACY = $(addprefix tools/accuracy/,cmp hier json run)
BENCHLIB = tools/bench/measure tools/bench/peer
# The operator console's model and layout (tools/console/), unit-tested
# without a terminal; its ncurses view is the program's own.
CONSOLE  = tools/console/model

$(BUILD)/src/%.o:     INC = -Iinclude
$(BUILD)/drivers/%.o: INC = -Iinclude
$(BUILD)/tools/%.o:   INC = -Iinclude -Itools
$(BUILD)/tests/%.o:   INC = -Iinclude -Idrivers -Itools -Itests/unit

# keep objects make would think intermediate
.SECONDARY:

$(BUILD)/%.o: %.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC  $<")
	$(Q)$(CC) $(SKC_CFLAGS) -c $< -o $@

$(LIB): $(LIB_OBJ)
	@rm -f $@
	$(Q)$(AR) rcs $@ $^

Q = $(if $(filter 1,$(V)),,@)

# ---- the programs: each one's objects, in one place ----------------------------
# $(call program,OUTPUT,OBJECTS,LIBRARIES): OUTPUT linked from OBJECTS (paths
# without .o) and the core library.
define program
$(1): $(patsubst %,$(BUILD)/%.o,$(2)) $(LIB)
	@mkdir -p $$(dir $$@)
	@$$(if $$(Q),echo "  LD  $$@")
	$$(Q)$$(CC) $$(SKC_LDFLAGS) $$^ $(3) $$(LIBM) -o $$@
endef

PROGS = $(BIN)/skelcald $(BIN)/skelcal-solve $(BIN)/skelcal-rig $(BIN)/skelcal-sim \
        $(BIN)/skelcal-plot $(BIN)/skelcal-console
$(eval $(call program,$(BIN)/skelcald,tools/skelcald $(TOOLS) drivers/serial_sp,$(LIBSP)))
$(eval $(call program,$(BIN)/skelcal-solve,tools/skelcal-solve $(TOOLS)))
$(eval $(call program,$(BIN)/skelcal-rig,tools/skelcal-rig $(TOOLS) tools/sim/rng))
$(eval $(call program,$(BIN)/skelcal-sim,tools/skelcal-sim tools/cli $(SIM)))
$(eval $(call program,$(BIN)/skelcal-plot,tools/skelcal-plot $(TOOLS)))
$(eval $(call program,$(BIN)/skelcal-console,tools/skelcal-console $(TOOLS) $(CONSOLE) \
  tools/console/view,$(LIBCURSES)))

BENCHES = $(BUILD)/bench/core $(BUILD)/bench/peers $(BUILD)/bench/load \
          $(BUILD)/bench/latency $(BUILD)/bench/slip $(BUILD)/bench/accuracy $(BUILD)/bench/pose
$(eval $(call program,$(BUILD)/bench/core,tools/bench/core $(BENCHLIB) tools/sim/rng,$(LIBLAPACKE)))
$(eval $(call program,$(BUILD)/bench/peers,tools/bench/peers $(BENCHLIB) $(SIM),$(LIBLAPACKE)))
$(eval $(call program,$(BUILD)/bench/load,tools/bench/load $(BENCHLIB) tools/sim/rng,$(LIBLAPACKE)))
$(eval $(call program,$(BUILD)/bench/latency,tools/bench/latency tools/bench/measure tools/bench/tracker $(TOOLS) $(SIM)))
$(eval $(call program,$(BUILD)/bench/slip,tools/bench/slip tools/bench/measure $(SIM)))
$(eval $(call program,$(BUILD)/bench/accuracy,tools/accuracy/accuracy $(ACCURACY) $(SIM)))
$(eval $(call program,$(BUILD)/bench/pose,tools/bench/pose tools/bench/measure tools/sim/rng))
$(eval $(call program,$(BUILD)/bench/soak,tools/bench/soak tools/bench/measure tools/bench/tracker $(TOOLS) $(SIM)))

.PHONY: all test unit e2e sanitize test-float bench bench-accuracy soak install uninstall clean deps \
        check-nomalloc check-layers test-small test-robust test-faults interop
all: $(PROGS)

# ---- tests -----------------------------------------------------------------
# One cmocka program per module, linked with the test helpers and every
# tools/ module a test may need (an archive: only what is used is linked).
TEST_SRC   := $(wildcard tests/unit/test_*.c)
TESTS      := $(TEST_SRC:tests/unit/%.c=$(BUILD)/tests/unit/%)
TEST_HELP   = $(BUILD)/tests/unit/synth.o
TESTLIB     = $(BUILD)/libskelcal_tools.a
$(TESTLIB): $(patsubst %,$(BUILD)/%.o,$(TOOLS) $(SIM) $(ACCURACY) $(BENCHLIB) $(CONSOLE))
	@rm -f $@
	$(Q)$(AR) rcs $@ $^

$(BUILD)/tests/unit/test_%: $(BUILD)/tests/unit/test_%.o $(TEST_HELP) $(TESTLIB) $(LIB)
	@$(if $(Q),echo "  LD  $@")
	$(Q)$(CC) $(SKC_LDFLAGS) $^ $(LIBCMOCKA) $(LIBLAPACKE) $(LIBM) -o $@

# tests/unit/test_serial_sp.c links the libserialport back end against
# link-time mocks (-Wl,--wrap) instead of the library.
SP_WRAPS = sp_get_port_by_name sp_open sp_close sp_free_port sp_set_baudrate sp_set_bits \
           sp_set_parity sp_set_stopbits sp_set_flowcontrol sp_set_rts sp_set_dtr \
           sp_nonblocking_read sp_nonblocking_write sp_input_waiting \
           sp_get_port_handle sp_flush sp_last_error_code sp_last_error_message \
           sp_free_error_message
$(BUILD)/tests/unit/test_serial_sp: $(BUILD)/tests/unit/test_serial_sp.o \
  $(BUILD)/drivers/serial_sp.o $(TEST_HELP) $(TESTLIB) $(LIB)
	@$(if $(Q),echo "  LD  $@")
	$(Q)$(CC) $(SKC_LDFLAGS) $^ $(foreach f,$(SP_WRAPS),-Wl,--wrap=$(f)) \
	  $(LIBCMOCKA) $(LIBM) -o $@

test: check-layers unit test-small test-robust test-float test-faults e2e check-nomalloc

# $(call run_held,NAME,COMMAND): COMMAND with its output held until it ends,
# then shown whole under "== NAME", so that tests run side by side (make -jN)
# do not interleave; a failure is shown the same way and stops make.
define run_held
	@log=$$(mktemp); if $(2) >$$log 2>&1; then echo "== $(1)"; cat $$log; rm -f $$log; \
	else rc=$$?; echo "== $(1): FAILED (exit $$rc)"; cat $$log; rm -f $$log; exit 1; fi
endef

# Each unit test and each e2e script a target of its own: `make -jN unit e2e`
# runs N at a time (each works in a temporary directory of its own).
UNIT_RUNS := $(TESTS:%=%.run)
.PHONY: $(UNIT_RUNS)
unit: $(UNIT_RUNS)
$(UNIT_RUNS): %.run: % $(PROGS)
	$(call run_held,$*,SKC_DATA=tests/data $*)

# The core again with capacities shrunk, so that the full-capacity and
# wrap-around paths run. Only the tests that know how to shrink are built.
SMALL_TESTS = test_calib test_pair test_frame test_checkpoint test_csv test_hierarchy
# The core again with the robust hierarchy rule (SKC_TREE_EVIDENCE, config.h).
ROBUST_TESTS = test_calib test_tree test_real test_slip test_checkpoint test_bvh test_outlier
# $(call variant,BUILD DIR,DEFS,TESTS)
define variant
	@$(MAKE) --no-print-directory BUILD=$(1) BIN=$(1)/bin DEFS="$(2)" \
	  $(patsubst %,$(1)/tests/unit/%,$(3))
	@set -e; for t in $(3); do echo "== $(1)/tests/unit/$$t"; \
	  SKC_DATA=tests/data $(1)/tests/unit/$$t; done
endef
test-small:
	$(call variant,build-small,-DSKC_MAX_SENSORS=3 -DSKC_SMALL_BUILD,$(SMALL_TESTS))
test-robust:
	$(call variant,build-robust,-DSKC_TREE_EVIDENCE=1,$(ROBUST_TESTS))
# The core again with the pair terms summed in float blocks (SKC_PAIR_FLOAT_BLOCK,
# the Cortex-M4F path: include/skelcal/pair_block.h), against the double path.
# Not test_calib: it holds centres to 1e-9 m of the truth and reads the pair
# sums between solves, where the float path is within 1e-7 m and a block behind.
# tests/slip_paths.sh then holds the float build's slips to the double build's.
FLOAT_TESTS = test_pair_block test_slip test_outlier_exact
# The sample validation's single-precision tier (SKC_POSE_FLOAT, pose.h: the
# Cortex-M4F's), here on the host: the same decisions as the exact check.
POSEF_TESTS = test_pose_exact test_pose test_cmu test_wire_faults test_real
test-float: $(BUILD)/tests/unit/test_slip
	$(call variant,build-float,-DSKC_PAIR_FLOAT_BLOCK=1,$(FLOAT_TESTS))
	@sh tests/slip_paths.sh $(BUILD)/tests/unit/test_slip build-float/tests/unit/test_slip
	$(call variant,build-float-ev,-DSKC_PAIR_FLOAT_BLOCK=1 -DSKC_TREE_EVIDENCE=1,test_pair_block)
	$(call variant,build-posef,-DSKC_POSE_FLOAT=1,$(POSEF_TESTS))

# The wire-fault test over more seeds than its 3 in the unit, float and
# sanitizer runs: 20 seeds of each tracker cost ~12 s here (3: ~2 s), so make
# test runs them once on the host build, and once on the core built with the
# Cortex-M4F images' capacities (tools/mcu/mcu.mk MCU_CAPS, 32 sensors, float
# pair blocks: what the chips guarantee, test_wire_faults.c).
FAULT_SEEDS ?= 20
test-faults: export SKC_FAULT_SEEDS = $(FAULT_SEEDS)
test-faults: $(BUILD)/tests/unit/test_wire_faults
	$(call run_held,test-faults,$(BUILD)/tests/unit/test_wire_faults)
	$(call variant,build-mcucaps,$(MCU_CAPS) -DSKC_MAX_SENSORS=32 -DSKC_PAIR_FLOAT_BLOCK=1,test_wire_faults)

E2E = $(wildcard tests/e2e/[a-z]*.sh)
E2E_NAMES := $(patsubst tests/e2e/%.sh,%,$(filter-out tests/e2e/lib.sh,$(E2E)))
# the longest first, so that the others fill in beside them under -jN
E2E_LONG = lookback session daemon_faults console sim_hinge_centre sim_stream user_files
E2E_RUNS := $(addprefix e2e-,$(foreach n,$(E2E_LONG),$(filter $(n),$(E2E_NAMES))) \
                             $(filter-out $(E2E_LONG),$(E2E_NAMES)))
.PHONY: $(E2E_RUNS)
e2e: $(E2E_RUNS)
$(E2E_RUNS): e2e-%: $(PROGS)
	$(call run_held,tests/e2e/$*.sh,BIN=$(BIN) sh tests/e2e/$*.sh)

# The rig against VRPN's tracker drivers, where VRPN has been built
# (VRPN_BUILD, VRPN_SRC; tools/interop/vrpn.sh). Needs no network but a VRPN
# build, so it is not part of `make test`; it skips without one.
interop: $(PROGS)
	BIN=$(BIN) sh tools/interop/vrpn.sh

# Each layer includes only what it may (tests/layers.sh, which also shows
# that it catches a violation).
check-layers:
	@sh tests/layers.sh

# No heap in the core: nm -u on every library object names no allocator.
check-nomalloc: $(LIB_OBJ) $(BUILD)/drivers/serial_sp.o
	@bad=$$(for o in $^; do nm -u $$o | grep -qwE 'malloc|calloc|realloc|free|aligned_alloc|posix_memalign' && echo $$o; done; true); \
	if [ -n "$$bad" ]; then echo "heap allocator used in: $$bad"; exit 1; fi; \
	echo "check-nomalloc: $(words $^) core objects, none calls malloc/calloc/realloc/free"

sanitize:
	@$(MAKE) --no-print-directory BUILD=build-san BIN=build-san/bin OPT="-O1 -g" \
	  SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" unit e2e

# ---- benchmarks --------------------------------------------------------------
# Every benchmark prints its peer measured in the same run (tools/bench/PERF.md).
bench: $(BENCHES) $(PROGS)
	@set -e; for b in $(BENCHES); do echo "== $$b"; SKC_DATA=tests/data BIN=$(BIN) $$b; done
	@echo "== tools/bench/slip_routes.sh"; BIN=$(BIN) SLIP=$(BUILD)/bench/slip sh tools/bench/slip_routes.sh

# BENCH_ACCURACY_FLAGS passes options, for example
#   make bench-accuracy BENCH_ACCURACY_FLAGS="--seeds 10 --strict"
BENCH_ACCURACY_FLAGS ?=
bench-accuracy: $(BUILD)/bench/accuracy $(PROGS)
	@SKC_DATA=tests/data BIN=$(BIN) $(BUILD)/bench/accuracy $(BENCH_ACCURACY_FLAGS)

# An hour of a 16-sensor 120 Hz take (432,000 frames) through a pty into the
# daemon, as fast as it reads; fails unless the daemon exits 0, accumulates
# >= 99 % of the frames and its RSS stays within 1 MiB.
#   make soak SOAK_ARGS='--frames 43200'    a shorter run (6 min of take)
SOAK_ARGS ?=
soak: $(BUILD)/bench/soak $(BIN)/skelcald
	SKC_DATA=tests/data $(BUILD)/bench/soak $(BIN)/skelcald $(SOAK_ARGS)

# ---- install ---------------------------------------------------------------
install: all
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(MANDIR)/man1 $(DESTDIR)$(MANDIR)/man8 \
	  $(DESTDIR)$(UNITDIR) $(DESTDIR)$(DOCDIR)
	install -m 755 $(PROGS) $(DESTDIR)$(BINDIR)
	install -m 644 man/*.1 $(DESTDIR)$(MANDIR)/man1
	install -m 644 man/*.8 $(DESTDIR)$(MANDIR)/man8
	sed 's|@BINDIR@|$(BINDIR)|g' tools/dist/skelcald.service > $(DESTDIR)$(UNITDIR)/skelcald.service
	chmod 644 $(DESTDIR)$(UNITDIR)/skelcald.service
	install -m 644 tools/dist/skelcald.default README.md $(DESTDIR)$(DOCDIR)

uninstall:
	rm -f $(PROGS:$(BIN)/%=$(DESTDIR)$(BINDIR)/%) $(DESTDIR)$(UNITDIR)/skelcald.service
	rm -f $(patsubst man/%,$(DESTDIR)$(MANDIR)/man1/%,$(wildcard man/*.1))
	rm -f $(patsubst man/%,$(DESTDIR)$(MANDIR)/man8/%,$(wildcard man/*.8))
	rm -rf $(DESTDIR)$(DOCDIR)

clean:
	rm -rf $(BUILD) build-small build-robust build-san build-fuzz build-mcu build-mcucaps $(BIN)

# Debian packages, installed only when missing (needs root): tools/deps.sh.
deps:
	@sh tools/deps.sh all

-include $(shell find $(BUILD) build-small build-robust build-san -name '*.d' 2>/dev/null)

# ---- two jobs with their own fragment ------------------------------------------
include tests/fuzz/fuzz.mk
include tools/mcu/mcu.mk
