#!/bin/sh
# make bench: time ctl_step on the host, count its instructions under callgrind, print the
# cross build's size. usage: bench_ctl.sh BENCH_BINARY ELF SIZE_TOOL OUT_TXT [quick|full]
# quick (make bench): one callgrind profile of the whole stream, the mean per tick (a few
# seconds); full (BENCH_FULL=1): one profile per ctl_step call, the exact per-tick
# distribution and its maximum against the target (a minute or more: 6000 dumps).
set -eu
bin=$1; elf=$2; size=$3; out=$4; mode=${5:-full}
case "$mode" in quick|full) ;; *) echo "bench_ctl.sh: mode '$mode' is not quick or full" >&2; exit 2 ;; esac
dir=$(dirname "$out")
mkdir -p "$dir"
tmp="$out.tmp"
ticks=6000
{
    echo "== host timing ($bin, -O2, no sanitizers)"
    "$bin" --ticks $ticks --runs 10
    if [ "$mode" = quick ]; then
    echo "== callgrind: instructions (Ir) inside ctl_step, the mean over the stream (BENCH_FULL=1: every tick)"
    valgrind --tool=callgrind --toggle-collect=ctl_step --callgrind-out-file="$dir/callgrind.out.all" \
        "$bin" --ticks $ticks --runs 1 --no-timing > "$dir/callgrind.log" 2>&1 \
        || { echo "bench: valgrind failed, see $dir/callgrind.log" >&2; exit 1; }
    awk -v n=$ticks '/^(summary|totals):/ { printf "bench_ctl: Ir per ctl_step, all ticks (%d ticks): mean %.0f (the maximum: make bench BENCH_FULL=1)\n", n, $2 / n; exit }' \
        "$dir/callgrind.out.all"
    else
    echo "== callgrind: instructions (Ir) inside ctl_step, one dump per call"
    # --toggle-collect counts only inside ctl_step (and its callees); --dump-after writes
    # one profile per call, so the per-tick distribution is exact, not just the mean.
    cgdir="$dir/callgrind"
    rm -rf "$cgdir" && mkdir -p "$cgdir"
    valgrind --tool=callgrind --toggle-collect=ctl_step --dump-after=ctl_step \
        --callgrind-out-file="$cgdir/cg.out" \
        "$bin" --ticks $ticks --runs 1 --no-timing > "$dir/callgrind.log" 2>&1 \
        || { echo "bench: valgrind failed, see $dir/callgrind.log" >&2; exit 1; }
    # Dump i is the i-th ctl_step call, i.e. tick i - 1: "tick Ir" in tick order (one awk
    # over every dump, in call order).
    i=1
    while [ $i -le $ticks ]; do
        [ -f "$cgdir/cg.out.$i" ] || { echo "bench: no callgrind dump $i" >&2; exit 1; }
        echo "$cgdir/cg.out.$i"
        i=$((i + 1))
    done | awk '{ f = $0; while ((getline line < f) > 0) if (line ~ /^summary:/) {
                     split(line, a, " "); print NR - 1, a[2]; break }
                 close(f) }' > "$dir/ir_per_tick.txt"
    [ "$(wc -l < "$dir/ir_per_tick.txt")" -eq $ticks ] || { echo "bench: not one summary per dump" >&2; exit 1; }
    cp "$cgdir/cg.out.$((ticks / 2))" "$dir/callgrind.out.one_tick"
    rm -rf "$cgdir"
    # Statistics over all ticks and per part of the stream (double support: 2-30 s, left
    # foot: 32 s on; bench_ctl.c).
    stats() {
        awk -v lo="$1" -v hi="$2" '$1 >= lo && $1 < hi { print $2 }' "$dir/ir_per_tick.txt" | sort -n |
        awk -v what="$3" '{ a[NR] = $1; s += $1 } END {
            printf "bench_ctl: Ir per ctl_step, %s (%d ticks): mean %.0f, median %d, p99 %d, max %d\n",
                   what, NR, s / NR, a[int((NR + 1) / 2)], a[int(NR * 0.99)], a[NR] }'
    }
    stats 0 $ticks "all ticks"
    stats 200 3000 "double support"
    stats 3200 $ticks "single support"
    awk '$2 > m { m = $2 } END {
        printf "bench_ctl: target < 20000 instructions per tick (max): %s\n", (m < 20000) ? "met" : "MISSED" }' \
        "$dir/ir_per_tick.txt"
    echo "   (one tick by function: callgrind_annotate --inclusive=yes $dir/callgrind.out.one_tick)"
    fi
    echo "== cross build size ($elf)"
    "$size" "$elf"
} > "$tmp"
mv "$tmp" "$out"
cat "$out"
