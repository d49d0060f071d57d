#!/bin/sh
# check.sh: the whole test suite from a fresh checkout, as CI runs it:
# installs what is missing, builds with -Werror, runs the unit, small-capacity
# and end-to-end tests, the no-heap check, the Cortex-M4F build (tools/mcu),
# then all of it again under ASan+UBSan,
# then every parser's fuzzer for a few seconds (tests/fuzz/README.md).
# The tests run CHECK_JOBS at a time (default: the processors, at least 2:
# most e2e scripts wait on a pty's pace, not on a processor); each step says
# how long it took.
set -e
cd "$(dirname "$0")/.."
jobs=${CHECK_JOBS:-$(nproc 2>/dev/null || echo 2)}
[ "$jobs" -ge 2 ] || jobs=2
step() {
    t0=$(date +%s)
    "$@"
    echo "check: '$*' took $(($(date +%s) - t0)) s"
}
step sh tools/deps.sh test
step make -j"$jobs" WERROR=1 all
step make -j"$jobs" WERROR=1 test
step make -j"$jobs" WERROR=1 mcu
step make -j"$jobs" WERROR=1 sanitize
step make WERROR=1 fuzz FUZZ_SECONDS="${FUZZ_SECONDS:-5}"
echo "check: all tests passed"
