#!/bin/sh
# sil-tune (sil/analysis/sil-tune, docs/tune.md) on the tiny study (tests/tune/tiny.study: 2
# gains, 6 trials in batches of 2, 2 pushes of 4.5 s):
#  - on the local pool: every trial complete, trial 0 the defaults, and the chosen trial's
#    objective equal to the one computed here from sil-run runs of its --set file
#    (metrics.py: backward swing with / without the CPG);
#  - from scratch on a Dask cluster (scheduler and one 2-thread worker on 127.0.0.1): the
#    same trials.csv bytes (same study file and seed -> same trials);
#  - killed (SIGKILL) with a trial in flight after the sampler's random start-up trials, then rerun: the same trials.csv, and the
#    rerun runs only the trials that had not finished; a rerun of a finished study runs
#    nothing;
#  - --emit: a header that compiles against the firmware and whose gains ctl_params_set
#    takes, not rewritten when unchanged; --emit without a
#    recommended point exits 1 and writes nothing;
#  - bad study files: FILE:LINE and exit 2, nothing run.
# Environment: PYTHON, SIL_BIN_DIR, SIL_SCENE, TUNE_TEST_OUT (default build/tests/tune),
# FW_HOST_LIB (the firmware's host library, for the header check).
set -u
PY=${PYTHON:-/usr/bin/python3}
OUT=${TUNE_TEST_OUT:-build/tests/tune}
TUNE="$PY sil/analysis/sil-tune --no-progress"
LIB=${FW_HOST_LIB:-build/host/libfirmware.a}
fail() { echo "tune.sh: FAIL: $*"; exit 1; }
rm -rf "$OUT" && mkdir -p "$OUT"

. tests/sweep/dask.sh   # dask_start, dask_wait, dask_stop
TP=
trap 'dask_stop $TP' EXIT

# ---- bad study files first (they run nothing) -----------------------------------------
bad() {   # bad NAME 'sed expression' 'expected message (grep -E)'
  sed "$2" tests/tune/tiny.study > "$OUT/bad_$1.study"
  $TUNE "$OUT/bad_$1.study" --out "$OUT/bad" > "$OUT/bad_$1.log" 2>&1
  rc=$?
  [ $rc -eq 2 ] || { cat "$OUT/bad_$1.log"; fail "bad $1: exit $rc, not 2"; }
  grep -Eq "$3" "$OUT/bad_$1.log" || { cat "$OUT/bad_$1.log"; fail "bad $1: message"; }
  [ ! -e "$OUT/bad/trials.csv" ] || fail "bad $1: a trial ran"
}
L() { grep -n "^$1" tests/tune/tiny.study | head -1 | cut -d: -f1; }   # the line of a key
bad bounds 's/^cpg.kx_m = .*/cpg.kx_m = 0.04 : 0.01/' "^$OUT/bad_bounds.study:$(L cpg.kx_m): need LO < HI"
bad name 's/^cpg.kx_m = .*/cpg.nosuch_m = 0.01 : 0.04/' "^$OUT/bad_name.study:$(L cpg.kx_m): .*no parameter cpg.nosuch_m"
bad range 's/^cpg.kx_m = .*/cpg.kx_m = 0.01 : 0.5/' "^$OUT/bad_range.study:$(L cpg.kx_m): controller.cpg.kx_m = 0.5: sil-sim: .*rejected by ctl_init"
bad default 's/^cpg.kx_m = .*/cpg.kx_m = 0.03 : 0.04/' "^$OUT/bad_default.study:$(L cpg.kx_m): .*the default 0.0199999996 is outside"
bad quantity 's/^swing = .*/swing = minimize mean swung/' "^$OUT/bad_quantity.study:$(L swing): unknown quantity"
bad over 's/^swing = .*/swing = minimize mean swing_ratio over nosuch/' "^$OUT/bad_over.study:$(L swing): no training push named nosuch"
bad op 's/^no_worse = .*/no_worse = sum worse < 0/' "^$OUT/bad_op.study:$(L no_worse): expected"
bad case 's/push.force_n = 0 10 0/push.force_n = 0 10/' "^$OUT/bad_case.study:$(L dsy_10): .*force_n must be three numbers"
bad tuned 's/^scenario.duration_s = 4.5/controller.cpg.kx_m = 0.02/' "^$OUT/bad_tuned.study:$(L cpg.kx_m): .*is tuned, but .*:$(L scenario.duration_s) sets it"
bad section 's/^\[params\]/[parms]/' "^$OUT/bad_section.study:$(L '\[params\]'): unknown section \[parms\]"

# ---- Dask: a scheduler and one worker with two threads, started while the local study runs
dask_start 1 2

# ---- the local pool --------------------------------------------------------------------
$TUNE tests/tune/tiny.study --out "$OUT/local" --jobs 2 > "$OUT/local.log" 2>&1 || { cat "$OUT/local.log"; fail "local study"; }
grep -q "6 trials (0 finished earlier, 6 run now)" "$OUT/local.log" || { cat "$OUT/local.log"; fail "local trial count"; }
[ "$(grep -c ',complete,' "$OUT/local/trials.csv")" = 6 ] || { cat "$OUT/local/trials.csv"; fail "6 complete trials"; }
grep -q '^0,0,complete,1,0.02,1,' "$OUT/local/trials.csv" || { cat "$OUT/local/trials.csv"; fail "trial 0 is not the defaults"; }
# the chosen trial's objective from sil-run runs of its --set file, computed here
chosen=$($PY -c 'import json,sys; print(json.load(open(sys.argv[1]))["chosen"])' "$OUT/local/result.json")
[ -n "$chosen" ] && [ "$chosen" != None ] || fail "no chosen trial"
for c in dsy_10:"0 10 0" paper_ds:"15 0 0"; do
  name=${c%%:*}; f=${c#*:}
  for cpg in on off; do
    sil/analysis/sil-run sil/scenarios/ds_push_x_cpg.ini --inproc --set-file "$OUT/local/tiny.set" \
      --set scenario.duration_s=4.5 --set push.start_s=2.5 --set bench.stop_on_fall=on \
      --set "push.force_n=$f" --set cpg.enabled=$cpg --out "$OUT/ref/${name}_$cpg" \
      2> "$OUT/ref_${name}_$cpg.err" || { cat "$OUT/ref_${name}_$cpg.err"; fail "reference run $name $cpg"; }
  done
done
$PY - "$OUT" "$chosen" <<'PYEOF' || fail "the chosen trial's objective is not the runs' swing ratio"
import csv, json, os, sys
from nao_sil.report import metrics
out, chosen = sys.argv[1], int(sys.argv[2])
ratios = []
for name in ("dsy_10", "paper_ds"):
    c = metrics.compute_dir(os.path.join(out, "ref", name + "_on"))
    b = metrics.compute_dir(os.path.join(out, "ref", name + "_off"))
    ratios.append(c["backward_swing_mag_rad"] / max(b["backward_swing_mag_rad"], 0.005))
    gains = json.load(open(os.path.join(out, "ref", name + "_on", "run.json")))["scenario"]["controller"]
    # the set file's two gains, over the scenario's own [controller] keys (the reference stance)
    assert set(gains) == {"cpg.kx_m", "est.feed_limit_n", "seq.sole_x_m", "seq.linear_ramps"}, gains
want = sum(ratios) / len(ratios)
row = [r for r in csv.DictReader(open(os.path.join(out, "local", "trials.csv"))) if int(r["trial"]) == chosen][0]
got = float(row["swing"])
assert abs(got - want) <= 1e-5 * max(1.0, abs(want)), (got, want, ratios)
# the chosen trial is the best feasible one (one objective: minimize)
rows = [r for r in csv.DictReader(open(os.path.join(out, "local", "trials.csv"))) if r["feasible"] == "1"]
assert min(float(r["swing"]) for r in rows) == got, rows
print("tune.sh: trial %d: swing ratio %.6f from the trials table, %.6f from the runs" % (chosen, got, want))
PYEOF

grep -q '^| heldout (`tiny_heldout.sweep`) | scenario | 2 | worse 0, ' "$OUT/local/summary.md" &&
  grep -q '^| map (`tiny.sweep`) | scenario | 1 | mean 10 N | mean 10 N |' "$OUT/local/summary.md" ||
  { cat "$OUT/local/summary.md"; fail "the validation table (2 held-out pushes, the map's direction)"; }

# a finished study runs nothing again
$TUNE tests/tune/tiny.study --out "$OUT/local" > "$OUT/rerun.log" 2>&1 || { cat "$OUT/rerun.log"; fail "rerun"; }
grep -q "6 trials (6 finished earlier, 0 run now), [0-9]* runs (0 run now," "$OUT/rerun.log" || { cat "$OUT/rerun.log"; fail "the rerun ran something"; }

# ---- the same study on the Dask cluster, from scratch ------------------------------------
dask_wait 1 || fail "Dask cluster did not come up"
$TUNE tests/tune/tiny.study --out "$OUT/dask" --scheduler "$DASK_URL" --no-validate > "$OUT/dask.log" 2>&1 || { cat "$OUT/dask.log"; fail "Dask study"; }
grep -q "6 trials (0 finished earlier, 6 run now)" "$OUT/dask.log" || { cat "$OUT/dask.log"; fail "Dask trial count"; }
cmp -s "$OUT/local/trials.csv" "$OUT/dask/trials.csv" || { diff "$OUT/local/trials.csv" "$OUT/dask/trials.csv"; fail "Dask trials differ"; }
dask_stop

# ---- killed with a trial in flight, then resumed ------------------------------------------
state() {   # complete running: the trials' states in the study's storage
  $PY -c '
import glob, sqlite3, sys
f = glob.glob(sys.argv[1] + "/study-*.db")
try:
    c = sqlite3.connect(f[0])
    n = lambda s: c.execute("select count(*) from trials where state = ?", (s,)).fetchone()[0]
    print(n("COMPLETE"), n("RUNNING"))
except Exception:
    print(0, 0)' "$OUT/killed"
}
# The states are read again once the study is dead: a trial can end between the reading that
# decides the kill and the kill itself. An attempt whose in-flight trial ended so is made again.
caught=
for attempt in 1 2 3; do
  rm -rf "$OUT/killed"
  $TUNE tests/tune/tiny.study --out "$OUT/killed" --jobs 2 --no-validate > "$OUT/killed1.log" 2>&1 &
  TP=$!
  for i in $(seq 1 600); do
    set -- $(state)
    if [ "$1" -ge 3 ] && [ "$2" -ge 1 ]; then kill -9 $TP; break; fi
    kill -0 $TP 2>/dev/null || break
    sleep 0.05
  done
  wait $TP 2>/dev/null; TP=
  set -- $(state)
  if [ "$1" -ge 3 ] && [ "$2" -ge 1 ]; then caught="$1 complete, $2 running"; break; fi
done
[ -n "$caught" ] || fail "the study ended before it could be killed with a trial in flight"
$TUNE tests/tune/tiny.study --out "$OUT/killed" --jobs 2 --no-validate > "$OUT/killed2.log" 2>&1 || { cat "$OUT/killed2.log"; fail "resume"; }
done_before=${caught%% *}
grep -q "6 trials ($done_before finished earlier, $((6 - done_before)) run now)" "$OUT/killed2.log" || {
  cat "$OUT/killed2.log"; fail "the resumed study did not run exactly the unfinished trials (killed at $caught)"; }
cmp -s "$OUT/local/trials.csv" "$OUT/killed/trials.csv" || { diff "$OUT/local/trials.csv" "$OUT/killed/trials.csv"; fail "resumed trials differ"; }
echo "tune.sh: killed at $caught; resumed: $(grep -o '6 trials ([^)]*)' "$OUT/killed2.log")"

# ---- --emit ----------------------------------------------------------------------------
$TUNE tests/tune/tiny.study --out "$OUT/killed" --no-validate --emit --header "$OUT/h0.h" --set-out "$OUT/h0.set" \
  > "$OUT/emit0.log" 2>&1
[ $? -eq 1 ] || { cat "$OUT/emit0.log"; fail "--emit without a recommended point must exit 1"; }
[ ! -e "$OUT/h0.h" ] || fail "--emit without a recommended point wrote a header"
$TUNE tests/tune/tiny.study --out "$OUT/local" --emit --header "$OUT/local.h" --set-out "$OUT/local.set" > "$OUT/emit.log" 2>&1 ||
  { cat "$OUT/emit.log"; fail "--emit"; }
grep -q "wrote .*local.h" "$OUT/emit.log" || { cat "$OUT/emit.log"; fail "--emit wrote no header"; }
cmp -s "$OUT/local.set" "$OUT/local/tiny.set" || fail "the --set file is not the study's"
touch -d '2000-01-01' "$OUT/local.h"
$TUNE tests/tune/tiny.study --out "$OUT/local" --emit --header "$OUT/local.h" --set-out "$OUT/local.set" > "$OUT/emit_again.log" 2>&1 || fail "--emit again"
grep -q "unchanged .*local.h" "$OUT/emit_again.log" || { cat "$OUT/emit_again.log"; fail "unchanged header not reported"; }
[ "$(date -r "$OUT/local.h" +%Y)" = 2000 ] || fail "an unchanged header was rewritten"
mkdir -p "$OUT/hdr" && cp "$OUT/local.h" "$OUT/hdr/ctl_gains.h"
cat > "$OUT/hdr/check.c" <<'EOF'
#include <stdio.h>
#include "ctl_gains.h"
#include "ctl.h"
int main(void)
{
    static const struct { const char *name; float value; } g[] = CTL_GAINS;
    static ctl_params_t p;
    static ctl_state_t st;
    int i;
    ctl_params_default(&p);
    if (CTL_GAINS_COUNT != 2 || g[CTL_GAINS_COUNT].name) return 1;
    for (i = 0; i < CTL_GAINS_COUNT; i++) {
        float v;
        if (ctl_params_set(&p, g[i].name, g[i].value) != 0 || ctl_params_get(&p, g[i].name, &v) != 0 ||
            v != g[i].value) return 1;
        printf("%s=%.9g\n", g[i].name, (double)v);
    }
    return ctl_init(&p, &st) == CTL_OK ? 0 : 1;
}
EOF
${CC:-cc} -std=c99 -Wall -Wextra -Werror -I"$OUT/hdr" -Ifirmware "$OUT/hdr/check.c" "$LIB" -lm -o "$OUT/hdr/check" ||
  fail "the emitted header does not compile against the firmware"
"$OUT/hdr/check" > "$OUT/hdr/check.out" || fail "the emitted gains are not parameters ctl_init accepts"
sed 's/^controller\.//' "$OUT/local.set" | grep -v '^#' | while IFS='=' read -r k v; do
  grep -q "^$k=" "$OUT/hdr/check.out" || fail "gain $k of the --set file is not in the header"
done
grep -q '^#define CTL_GAINS_STUDY_SHA256 "'"$($PY -c 'import json,sys; print(json.load(open(sys.argv[1]))["sha256"])' "$OUT/local/result.json")"'"$' "$OUT/local.h" ||
  fail "the header does not name the study's hash"
echo "tune.sh: ok (local pool, Dask, resume, emit, bad files)"
