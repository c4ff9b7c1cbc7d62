#!/bin/sh
# make bench: hand-built fitness throughput and PSO speed and quality (docs/pso.md, "Measured").
# usage: bench.sh BUILD_DIR_OF_HOST_TOOLS [SEEDS] [quick|full]
# evals/s is wall-clock; evals per CPU-second shows what one core does when the machine
# is shared (the load average is printed for that reason). The default search and one
# global-best swarm run with --threads 1 and 2 side by side. SEEDS is the number of seeds of
# the default search whose time to the goal is measured (--goal: each stops there). quick
# (make bench; the default: 10 seeds, bench-step on 20,000 vectors a set) takes a few
# seconds; full (make bench BENCH_FULL=1: 100 seeds, each run to its end with --keep-going
# for the final-best distribution, the make params search, bench-step on 100,000) minutes.
set -e
B=${1:-build/host_tools}
NSEEDS=${2:-10}
MODE=${3:-quick}
case "$MODE" in quick|full) ;; *) echo "bench.sh: mode '$MODE' is not quick or full" >&2; exit 2 ;; esac
# The best pulse fitness known inside the default bounds (docs/pso.md, "Every seed"),
# and the goal: within 1e-4 of it.
BEST_KNOWN=0.367290
GOAL=0.367190
field() { sed -n "s/.*\"$1\": \([-0-9.e]*\).*/\1/p"; }
pso() { $B/cpg-pso --quiet --json "$@"; }

echo "== host_tools: hand-built pulse fitness, $MODE (load average: $(cut -d' ' -f1-3 /proc/loadavg))"
# 1 and 2 threads side by side: the default search (6 restarts: each thread runs whole
# swarms) and one global-best swarm of 64 x 500 (one swarm: the threads split its rounds)
echo "  threads                                         1 thread                  2 threads          2 / 1 (wall)"
for search in "default search (128 ring, 200 x 6 restarts)|" \
              "one global-best swarm 64 x 500|--particles 64 --iterations 500 --neighbours 0 --restarts 1"; do
  name=${search%%|*}; opts=${search#*|}
  # shellcheck disable=SC2086
  o1=$(pso --seed 1 $opts --threads 1); o2=$(pso --seed 1 $opts --threads 2)
  s1=$(echo "$o1" | field seconds); s2=$(echo "$o2" | field seconds)
  printf "  %-44s %7.3f s %7s evals/s %7.3f s %7s evals/s   %.2f\n" "$name" \
    "$s1" "$(echo "$o1" | field evals_per_s)" "$s2" "$(echo "$o2" | field evals_per_s)" \
    "$(echo "$s2 $s1" | awk '{ print ($2 > 0) ? $1 / $2 : 0 }')"
done
if [ "$MODE" = full ]; then
  out=$(pso --seed 1 --particles 256 --iterations 1000 --neighbours 0 --restarts 1 --threads 2)
  echo "  throughput, PSO 256 x 1000 (global best), --threads 2: $(echo "$out" | field evals_per_s)" \
       "evals/s ($(echo "$out" | field evals_per_cpu_s) per CPU-second, $(echo "$out" | field seconds) s)"
  out=$(pso --seed 1 --particles 256 --iterations 2000 --neighbours 0 --restarts 1 --threads 2)
  echo "  quality, make params (seed 1, 256 x 2000, global best): best $(echo "$out" | field best) in" \
       "$(echo "$out" | field seconds) s, $(echo "$out" | field evals_per_s) evals/s"
fi
out=$(pso --fitness corr --seed 1 --particles 64 --iterations 300 --neighbours 0 --restarts 1 --threads 2)
echo "  correlation fitness, seed 1, 64 x 300 global best: best $(echo "$out" | field best)," \
     "$(echo "$out" | field evals_per_s) evals/s"

echo "  step head-room, one thread (goal 10^6 evals/s on 2 cores):"
if [ "$MODE" = full ]; then $B/bench-step; else $B/bench-step 20000; fi

# The default search, seeds 1..NSEEDS, 2 threads, with --goal: when it first came within
# 1e-4 of the best known (the run stops there); full: --keep-going, the search's final best.
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
keep=; [ "$MODE" = full ] && keep=--keep-going
s=1
while [ "$s" -le "$NSEEDS" ]; do
  out=$(pso --seed "$s" --threads 2 --goal $GOAL $keep)
  echo "$s $(echo "$out" | field best) $(echo "$out" | field goal_seconds)" \
       "$(echo "$out" | field goal_cpu_seconds) $(echo "$out" | field goal_evals)" \
       "$(echo "$out" | field seconds) $(echo "$out" | field cpu_seconds)" >> "$tmp"
  s=$((s + 1))
done
echo "  default search (128 particles, ring, 200 rounds x 6 restarts), seeds 1..$NSEEDS, 2 threads," \
     "--goal $GOAL${keep:+ $keep} (load average now: $(cut -d' ' -f1-3 /proc/loadavg)):"
sort -k2 -g "$tmp" | awk -v goal=$GOAL -v known=$BEST_KNOWN -v full="$keep" '
  { b[NR] = $2; if ($3 >= 0) reached++ }
  END {
    if (full != "")
      printf "    best fitness: worst %s, median %s, best %s (best known %s)\n",
             b[1], b[int((NR + 1) / 2)], b[NR], known
    printf "    %d of %d seeds reach the goal %s (best known - 1e-4)\n", reached, NR, goal
  }'
for col in 3:wall 4:CPU; do
  c=${col%%:*}; what=${col#*:}
  awk -v c="$c" '$c >= 0 { print $c }' "$tmp" | sort -g | awk -v what="$what" '
    { t[NR] = $1 }
    END { if (NR > 0) printf "    time to goal (%s s): median %s, 90th pct %s, worst %s\n", what,
                             t[int((NR + 1) / 2)], t[int(NR * 0.9 + 0.5)], t[NR] }'
done
awk '$5 >= 0 { print $5 }' "$tmp" | sort -g | awk '
  { e[NR] = $1 } END { if (NR > 0) printf "    evaluations to goal: median %s, worst %s\n",
                                          e[int((NR + 1) / 2)], e[NR] }'
awk -v full="$keep" '{ w += $6; c += $7 } END { printf "    %s: %.3f s wall, %.3f CPU-s per seed (mean)\n",
                                       (full != "") ? "whole search" : "run (stops at the goal)", w / NR, c / NR }' "$tmp"
echo "    goal: every seed within 1e-4 of the best known in under 1 s on 2 threads"
