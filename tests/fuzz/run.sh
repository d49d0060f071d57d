#!/bin/sh
# tests/fuzz/run.sh: run the libFuzzer harnesses built by tests/fuzz/fuzz.mk.
#
#   sh tests/fuzz/run.sh short HARNESS...   each FUZZ_SECONDS on its corpus (CI)
#   sh tests/fuzz/run.sh long HARNESS...    each to FUZZ_RUNS executions (at
#                                           most FUZZ_LONG_SECONDS), FUZZ_JOBS
#                                           processes; a summary line each
#   sh tests/fuzz/run.sh merge HARNESS...   minimise into tests/fuzz/corpus/
#   sh tests/fuzz/run.sh cov HARNESS...     source coverage of the kept inputs
#
# Inputs found go to $FUZZ_BUILD/corpus/<h> (seeded from tests/fuzz/corpus/<h>,
# which only `merge` rewrites); a crash leaves
# $FUZZ_BUILD/artifacts/<h>-crash-<sha1> and makes the run fail.
# Run from the project root (make does).
set -eu

B=${FUZZ_BUILD:-build-fuzz}
SECONDS_EACH=${FUZZ_SECONDS:-10}
RUNS=${FUZZ_RUNS:-10000000}
JOBS=${FUZZ_JOBS:-1}
LONG=${FUZZ_LONG_SECONDS:-1500}
KEEP_FILES=${FUZZ_KEEP_FILES:-200}
KEEP_BYTES=${FUZZ_KEEP_BYTES:-1000000}
EXTRA=${FUZZ_FLAGS:-}
TOP=$(pwd)

# Sanitizers stop at the first report; leaks count (LeakSanitizer).
ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:allocator_may_return_null=1
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export ASAN_OPTIONS UBSAN_OPTIONS

mode=$1
shift

# Longest input a harness is given: a start-up dialogue and some records, a
# few hundred CSV rows, a short BVH or ASF + AMC take.
max_len() {
    case $1 in
    stream) echo 6144 ;;
    checkpoint) echo 40960 ;;
    bvh | csv) echo 8192 ;;
    asf) echo 12288 ;;
    *) echo 4096 ;;
    esac
}

# Common flags for harness $1.
flags() {
    echo "-max_len=$(max_len "$1") -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048"
    if [ -f "$TOP/tests/fuzz/dict/$1.dict" ]; then
        echo "-dict=$TOP/tests/fuzz/dict/$1.dict"
    fi
    echo "-artifact_prefix=$TOP/$B/artifacts/$1- -print_final_stats=1 $EXTRA"
}

mkdir -p "$B/artifacts" "$B/logs"
status=0
for h in "$@"; do
    bin=$TOP/$B/fuzz_$h
    work=$TOP/$B/corpus/$h
    seeds=$TOP/tests/fuzz/corpus/$h
    mkdir -p "$work" "$seeds"
    case $mode in
    short)
        log=$B/logs/$h-short.log
        echo "== fuzz_$h: $SECONDS_EACH s"
        # shellcheck disable=SC2046
        if ! "$bin" -max_total_time="$SECONDS_EACH" $(flags "$h") "$work" "$seeds" >"$log" 2>&1; then
            tail -n 60 "$log"
            echo "fuzz_$h: FAILED (log: $log; input: $B/artifacts/$h-*)"
            status=1
            continue
        fi
        echo "fuzz_$h: ok, $(grep '^stat::number_of_executed_units' "$log" | awk '{print $2}') executions," \
            "$(grep -E '^#[0-9]+' "$log" | tail -n 1 | grep -oE 'cov: [0-9]+ ft: [0-9]+' || true)"
        ;;
    long)
        dir=$B/logs/$h
        rm -rf "$dir"
        mkdir -p "$dir"
        echo "== fuzz_$h: $RUNS executions, $JOBS job(s), at most $LONG s"
        start=$(date +%s)
        ok=1
        if [ "$JOBS" -gt 1 ]; then
            # -jobs writes fuzz-<n>.log into the current directory
            # shellcheck disable=SC2046
            (cd "$dir" && "$bin" -runs=$((RUNS / JOBS)) -max_total_time="$LONG" -jobs="$JOBS" \
                -workers="$JOBS" $(flags "$h") "$work" "$seeds" >driver.log 2>&1) || ok=0
        else
            # shellcheck disable=SC2046
            "$bin" -runs="$RUNS" -max_total_time="$LONG" $(flags "$h") "$work" "$seeds" \
                >"$dir/fuzz-0.log" 2>&1 || ok=0
        fi
        end=$(date +%s)
        runs=$(cat "$dir"/fuzz-*.log | grep '^stat::number_of_executed_units' | awk '{s += $2} END {print s + 0}')
        rss=$(cat "$dir"/fuzz-*.log | grep '^stat::peak_rss_mb' | awk '{if ($2 > m) m = $2} END {print m + 0}')
        cov=$(cat "$dir"/fuzz-*.log | grep -E '^#[0-9]+' | grep -oE 'cov: [0-9]+ ft: [0-9]+' | sort -t' ' -k2 -n | tail -n 1)
        crashes=$(ls "$B/artifacts" | grep -c "^$h-" || true)
        echo "fuzz_$h: executions $runs, $((end - start)) s, $cov, peak RSS $rss MB, artifacts $crashes" |
            tee -a "$B/logs/summary.txt"
        if [ $ok -eq 0 ]; then
            tail -n 60 "$dir"/fuzz-*.log
            echo "fuzz_$h: FAILED"
            status=1
        fi
        ;;
    merge)
        new=$B/merge/$h
        rm -rf "$new"
        mkdir -p "$new"
        if ! "$bin" -merge=1 -max_len="$(max_len "$h")" $EXTRA "$new" "$seeds" "$work" \
            >"$B/logs/$h-merge.log" 2>&1; then
            tail -n 30 "$B/logs/$h-merge.log"
            status=1
            continue
        fi
        files=$(find "$new" -type f | wc -l)
        bytes=$(find "$new" -type f -exec cat {} + | wc -c)
        if [ "$files" -le "$KEEP_FILES" ] && [ "$bytes" -le "$KEEP_BYTES" ]; then
            rm -rf "$seeds"
            cp -r "$new" "$seeds"
            echo "$h: tests/fuzz/corpus/$h now $files files, $bytes bytes"
        else
            echo "$h: the merged corpus has $files files, $bytes bytes: over the limit, kept the old one"
        fi
        ;;
    cov)
        # every kept input once, profile per harness
        mkdir -p "$B/cov"
        # shellcheck disable=SC2046
        LLVM_PROFILE_FILE="$TOP/$B/cov/$h.profraw" "$TOP/$B/cov/fuzz_$h" -runs=0 \
            -max_len="$(max_len "$h")" "$work" "$seeds" >"$B/logs/$h-cov.log" 2>&1 || status=1
        ;;
    *)
        echo "usage: run.sh short|long|merge|cov HARNESS..." >&2
        exit 2
        ;;
    esac
done
if [ "$mode" = cov ] && [ $status -eq 0 ]; then
    llvm-profdata merge -sparse "$B"/cov/*.profraw -o "$B/cov/all.profdata"
    objs=""
    for h in "$@"; do
        objs="$objs -object $B/cov/fuzz_$h"
    done
    # shellcheck disable=SC2086
    llvm-cov report $objs -instr-profile="$B/cov/all.profdata" \
        drivers/fob.c drivers/fastrak.c drivers/liberty.c drivers/csv.c drivers/driver.c \
        src/hierarchy.c src/capture.c src/checkpoint.c drivers/stream.c src/frame.c src/pose.c src/calib.c \
        src/pair.c src/jacobi.c src/joint.c src/tree.c src/report.c tools/sim/bvh.c \
        tools/sim/asf.c tools/sim/skel.c | tee "$B/cov/report.txt"
fi
exit $status
