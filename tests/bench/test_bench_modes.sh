#!/bin/sh
# make bench is quick by default and long only with BENCH_FULL=1 (issue 25): what each mode
# runs, read from make's own plan (make -n: nothing is built or timed here). The quick plan:
# 10 PSO seeds stopping at the goal, the callgrind mean (no per-tick dumps), 300 PIL ticks,
# bench-step on 20,000 vectors; BENCH_FULL=1: 100 seeds run to the end, every tick's dump,
# 1000 PIL ticks. The times themselves are measured by make bench (docs/firmware_build.md).
set -u
MAKE=${MAKE:-make}
fail() { echo "test_bench_modes: FAIL: $*"; exit 1; }
quick=$($MAKE --no-print-directory -n -s bench-host-tools bench-ctl pil-bench 2>&1) || { echo "$quick"; fail "make -n bench"; }
full=$($MAKE --no-print-directory -n -s bench-host-tools bench-ctl pil-bench BENCH_FULL=1 2>&1) || { echo "$full"; fail "make -n bench BENCH_FULL=1"; }
has() { printf '%s\n' "$1" | grep -q -- "$2" || { printf '%s\n' "$1" | grep -E 'bench|pil' | head -5; fail "$3: no '$2'"; }; }
has "$quick" "host_tools/bench.sh build/host_tools 10 quick" "quick: the PSO bench"
has "$quick" "bench_ctl.sh .* quick" "quick: bench-ctl"
has "$quick" "--bench 300 " "quick: pil-bench"
has "$full" "host_tools/bench.sh build/host_tools 100 full" "BENCH_FULL=1: the PSO bench"
has "$full" "bench_ctl.sh .* full" "BENCH_FULL=1: bench-ctl"
has "$full" "--bench 1000 " "BENCH_FULL=1: pil-bench"
seeds=$($MAKE --no-print-directory -n -s bench-host-tools BENCH_SEEDS=3 2>&1)
has "$seeds" "bench.sh build/host_tools 3 quick" "BENCH_SEEDS=3"
# the scripts take the modes (a mode they do not know is an error, not a silent full run)
sh host_tools/bench.sh build/host_tools 1 nosuch > /dev/null 2>&1 && fail "bench.sh took the mode 'nosuch'"
sh tests/bench/bench_ctl.sh x x x /tmp/none nosuch > /dev/null 2>&1 && fail "bench_ctl.sh took the mode 'nosuch'"
grep -q "bench-step 20000" host_tools/bench.sh || fail "bench.sh: quick bench-step is not 20000 vectors"
grep -q -- "--keep-going" host_tools/bench.sh || fail "bench.sh: the full seeds do not run to the end"
echo "test_bench_modes: ok (quick by default, the long figures with BENCH_FULL=1)"
