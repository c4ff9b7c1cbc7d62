#!/bin/sh
# sil-sweep (sil/analysis/sil-sweep): a tiny threshold sweep (tests/sweep/tiny.sweep, motor
# plant, 3.5 s runs) on the local pool with 2 workers in-process, 1 worker over udpm (each run
# in its own namespace), and through a Dask cluster of one
# scheduler and two workers on 127.0.0.1 (started and stopped here); results.csv must be the
# same bytes each time, a rerun must run nothing, a [cases] sweep (tests/sweep/cases.sweep) must
# tabulate its cases, the thresholds must bracket, and bad sweep
# files must fail with FILE:LINE and exit 2.
# Environment: PYTHON, SIL_BIN_DIR, SIL_SCENE, SWEEP_TEST_OUT (default build/tests/sweep).
set -u
PY=${PYTHON:-/usr/bin/python3}
OUT=${SWEEP_TEST_OUT:-build/tests/sweep}
SW="$PY sil/analysis/sil-sweep --no-progress"
fail() { echo "sweep.sh: FAIL: $*"; exit 1; }
rm -rf "$OUT" && mkdir -p "$OUT"

# Dask: scheduler and two single-thread workers, loopback only (tests/sweep/dask.sh); they
# start while the local pool runs, and are used after it
. tests/sweep/dask.sh
trap dask_stop EXIT
dask_start 2 1

$SW tests/sweep/tiny.sweep --out "$OUT/pool2" --jobs 2 > "$OUT/pool2.log" 2>&1 || { cat "$OUT/pool2.log"; fail "local pool sweep"; }
grep -q "4 runs (4 run now, 0 from earlier), 0 failed" "$OUT/pool2.log" || { cat "$OUT/pool2.log"; fail "pool2 run count"; }
# bracketed thresholds: each run at survived_n survived, each at failed_n fell (checked from results.csv)
$PY - "$OUT/pool2" <<'PYEOF' || fail "thresholds do not match the runs"
import csv, sys
d = sys.argv[1]
runs = list(csv.DictReader(open(d + "/results.csv")))
thr = list(csv.DictReader(open(d + "/thresholds.csv")))
assert len(thr) == 2, thr
for t in thr:
    assert t["status"] == "bracketed", t
    assert float(t["failed_n"]) - float(t["survived_n"]) == 10, t
    mine = [r for r in runs if r["point"] == t["point"] and r["controller"] == t["controller"]]
    for r in mine:
        f = float(r["push.magnitude_n"])
        assert (r["survived"] == "1") == (f <= float(t["survived_n"])), (t, r)
    assert any(float(r["push.magnitude_n"]) == float(t["failed_n"]) and r["fell"] == "1" for r in mine)
PYEOF

# rerun: everything from the cache
$SW tests/sweep/tiny.sweep --out "$OUT/pool2" --jobs 2 > "$OUT/rerun.log" 2>&1 || fail "rerun"
grep -q "(0 run now, 4 from earlier)" "$OUT/rerun.log" || { cat "$OUT/rerun.log"; fail "rerun ran something"; }

dask_wait 2 || fail "Dask cluster did not come up"
$SW tests/sweep/tiny.sweep --out "$OUT/dask" --scheduler "$DASK_URL" > "$OUT/dask.log" 2>&1 \
  || { cat "$OUT/dask.log"; fail "Dask sweep"; }
grep -q "4 runs (4 run now" "$OUT/dask.log" || { cat "$OUT/dask.log"; fail "Dask run count"; }
cmp "$OUT/pool2/results.csv" "$OUT/dask/results.csv" || fail "results.csv differs between the local pool and Dask"
cmp "$OUT/pool2/thresholds.csv" "$OUT/dask/thresholds.csv" || fail "thresholds.csv differs"
n=$(ls "$OUT/dask/runs"/*.json | wc -l); [ "$n" = 4 ] || fail "Dask cache holds $n runs, not 4"

# one worker, each run as two processes over udpm in its own namespace: the same results
$SW tests/sweep/tiny.sweep --out "$OUT/udpm1" --jobs 1 --transport udpm > "$OUT/udpm1.log" 2>&1 \
  || { cat "$OUT/udpm1.log"; fail "udpm sweep"; }
grep -q "4 runs (4 run now" "$OUT/udpm1.log" || { cat "$OUT/udpm1.log"; fail "udpm run count"; }
cmp "$OUT/pool2/results.csv" "$OUT/udpm1/results.csv" || fail "results.csv differs between in-process and udpm runs"

# [cases]: one point per case, each with and without the CPG, the verdict table per case
# (--fail-on-worse: the check below relies on no point being worse with the CPG)
$SW tests/sweep/cases.sweep --out "$OUT/cases" --jobs 2 --fail-on-worse > "$OUT/cases.log" 2>&1 || { cat "$OUT/cases.log"; fail "cases sweep"; }
grep -q "4 runs (4 run now" "$OUT/cases.log" || { cat "$OUT/cases.log"; fail "cases run count"; }
$PY - "$OUT/cases" <<'PYEOF' || fail "cases: results.csv or summary.md"
import csv, sys
d = sys.argv[1]
runs = list(csv.DictReader(open(d + "/results.csv")))
assert [(r["case"], r["controller"], r["force_n"]) for r in runs] == [
    ("small", "nocpg", "4 0 0"), ("small", "cpg", "4 0 0"), ("short", "nocpg", "0 6 0"),
    ("short", "cpg", "0 6 0")], runs
assert runs[2]["push.duration_s"] == "0.1" and runs[0]["push.duration_s"] == "", runs
s = open(d + "/summary.md").read()
assert "| small | up | up |" in s and "| short | up | up |" in s and "2 points: 0 worse" in s, s
PYEOF

# bad sweep files: FILE:LINE, exit 2, nothing run
bad() { # name, text, expected message part
  printf '%b' "$2" > "$OUT/$1.sweep"
  $SW "$OUT/$1.sweep" --out "$OUT/bad_$1" > "$OUT/$1.log" 2>&1; rc=$?
  [ $rc = 2 ] || { cat "$OUT/$1.log"; fail "$1: exit $rc, not 2"; }
  grep -q "$OUT/$1.sweep:$3" "$OUT/$1.log" || { cat "$OUT/$1.log"; fail "$1: no '$3'"; }
  [ ! -d "$OUT/bad_$1/runs" ] || fail "$1: made a sweep folder"
}
bad unknown_key '[sweep]\nscenario = sil/scenarios/ds_push_x_cpg.ini\n[set]\npush.nosuch = 3\n' '4: '
bad bad_value '[sweep]\nscenario = sil/scenarios/ds_push_x_cpg.ini\n[axes]\n\npush.duration_s = 0.1, -2\n' '5: '
bad bad_range '[sweep]\nscenario = sil/scenarios/ds_push_x_cpg.ini\n[axes]\npush.start_s = 5:3:1\n' '4: range stop'
bad no_scen '[sweep]\nscenario = nosuch.ini\n' '2: no scenario'
bad bad_section '[sweep]\nscenario = sil/scenarios/ds_push_x_cpg.ini\n[axis]\n' '3: unknown section'
bad thr_dir '[sweep]\nscenario = sil/scenarios/ds_push_x_cpg.ini\n[threshold]\nlow_n = 0\nhigh_n = 5\nresolution_n = 1\n' '3: a threshold sweep needs'
C='[sweep]\nscenario = sil/scenarios/ds_push_x_cpg.ini\n[cases]\n'
bad case_dup "${C}a = push.force_n = 1 0 0\nb = push.ramp_s = 0\na = push.force_n = 2 0 0\n" '6: duplicate key a (first at line 4)'
bad case_syntax "${C}a = push.force_n = 1 0 0, push.ramp_s\n" "4: case a: expected key = value"
bad case_value "${C}a = push.force_n = 1 0 0\nb = push.duration_s = -1\n" '5: '
bad case_clash '[sweep]\nscenario = sil/scenarios/ds_push_x_cpg.ini\n[set]\npush.ramp_s = 0\n[cases]\na = push.ramp_s = 0.1\n' '6: case a sets push.ramp_s, which line 4'
echo "sweep.sh: ok (pool, udpm and Dask give the same results.csv; rerun runs nothing; bad files name FILE:LINE)"
