#!/bin/sh
# The result, not only the code: the paper's four runs (sil/scenarios/, on the default
# reference plant: docs/calibration.md) through sil-run, then the report's own checks: the
# plant's calibration criteria on the baselines (claims.py calibration) and the paper's
# claims (claims_ds, claims_ss). Every claim listed in
# tests/sil/paper_claims.expected as holding must still hold; a claim that starts to hold
# is reported so that the list can be updated.
set -u
out=${SIL_TEST_OUT:-build/tests/sil}/paper
py=${PYTHON:-/usr/bin/python3}
rm -rf "$out"; mkdir -p "$out"
for r in ds_push_x_cpg ds_push_x_nocpg ss_left_push_y_cpg ss_left_push_y_nocpg; do
  # in-process (byte-identical to the two-process udpm run: tests/sil/smoke.sh), and a
  # generous wall-clock lockstep timeout: the webots plant is heavy on a loaded host
  sil/analysis/sil-run "sil/scenarios/$r.ini" --inproc --set bench.timeout_s=20 --out "$out/$r" 2>"$out/$r.err" || {
    echo "paper_claims: run $r failed:"; cat "$out/$r.err"; exit 1; }
done
$py - "$out" tests/sil/paper_claims.expected <<'PY'
import os, sys
from nao_sil.report import claims as report_claims, metrics
out, expected_path = sys.argv[1], sys.argv[2]
m = {r: metrics.compute_dir(os.path.join(out, r)) for r in
     ("ds_push_x_cpg", "ds_push_x_nocpg", "ss_left_push_y_cpg", "ss_left_push_y_nocpg")}
claims = (report_claims.calibration(m["ds_push_x_nocpg"], m["ss_left_push_y_nocpg"]) +
          report_claims.claims_ds(m["ds_push_x_nocpg"], m["ds_push_x_cpg"]) +
          report_claims.claims_ss(m["ss_left_push_y_nocpg"], m["ss_left_push_y_cpg"]))
want = {}
for ln, line in enumerate(open(expected_path), 1):
    line = line.split("#")[0].strip()
    if not line:
        continue
    verdict, _, text = line.partition(" ")
    if verdict not in ("holds", "fails"):
        sys.exit("%s:%d: expected 'holds CLAIM' or 'fails CLAIM'" % (expected_path, ln))
    want[text.strip()] = verdict == "holds"
bad = 0
for text, ok, nums in claims:
    print("paper_claims: %-4s %s (%s)" % ("ok" if ok else "NO", text, nums))
    if text not in want:
        print("paper_claims: %s: claim not listed: %s" % (expected_path, text)); bad += 1
    elif want[text] and not ok:
        print("paper_claims: REGRESSION: the claim no longer holds: %s" % text); bad += 1
    elif ok and not want[text]:
        print("paper_claims: note: now holds (update %s): %s" % (expected_path, text))
for text in want:
    if text not in [c[0] for c in claims]:
        print("paper_claims: %s lists an unknown claim: %s" % (expected_path, text)); bad += 1
sys.exit(1 if bad else 0)
PY
