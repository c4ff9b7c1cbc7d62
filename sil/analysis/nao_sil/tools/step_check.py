#!/usr/bin/python3
"""step-check (make step-check): is each plant's physics step fine enough?

usage: sil/analysis/nao_sil/tools/step_check.py [--jobs N] [--out DIR] [--ref-divisor K] [--step-s S] [SCENARIO ...]

Runs every scenario (default: the paper's four and every generalisation run of `make sil`,
sil/scenarios/*.ini and sil/scenarios/extra/*.ini) twice, in-process: at its plant's own
physics step (or at --step-s S), and at a reference step K times finer (default K = 8:
0.25 ms for both plants' 2 ms). It compares the metrics the
paper's claims rest on against tolerances fixed in this file (TOL, below; docs/model.md
"Physics step") and writes DIR/step_check.md (one row per scenario) and DIR/step_check.json.
Exit status 0 if every paper scenario (sil/scenarios/*.ini, the ones the claims are judged
on) is within tolerance, 1 if one is not or a run failed; --strict counts every scenario.
Rows out of tolerance are marked in the table either way.

Runs are spread over every local core (concurrent.futures), each one through the sweep
tool's worker (sil/analysis/nao_sil/sweep/worker.py), and kept in DIR/runs/<run key>.
"""

import argparse
import concurrent.futures as cf
import glob
import json
import os
import re
import sys

from nao_sil import layout
from nao_sil.layout import ROOT
from nao_sil.sweep import worker

# Each plant's own step, read from the one place that sets it (models/nao_plant.h: the macro
# of its profile, as models/nao_sim.c picks it when [model] timestep_s is 0).
PLANT_HEADER = os.path.join("models", "nao_plant.h")
STEP_MACRO = {"motor": "NAO_MOTOR_STEP_S", "webots": "NAO_WEBOTS_STEP_S", "reference": "NAO_REF_STEP_S"}
# The reference plant's 10 ms is the modelled simulator's own step (Webots' basicTimeStep), not
# an accuracy choice: its rows are reported against the finer step, not judged (docs/model.md
# "The 2 ms cross-check"), unless --strict.
REPORTED_ONLY = {"reference"}
# The tolerances, fixed before the step was chosen (docs/model.md "Physics step"):
#   outcomes (fall, swing-foot touchdown) identical;
#   event times (fall, touchdown) within 0.02 s (two ticks);
#   angles (forward lean, backward swing) within 5 % of the reference or 0.001 rad;
#   settle time within 5 % of the reference or 0.05 s.
TOL = {"time_s": 0.02, "angle_rel": 0.05, "angle_abs_rad": 0.001, "settle_rel": 0.05, "settle_abs_s": 0.05}


def own_steps_s():
    """{profile: its own physics step (s)} from models/nao_plant.h."""
    with open(os.path.join(ROOT, PLANT_HEADER)) as f:
        text = f.read()
    out = {}
    for profile, macro in STEP_MACRO.items():
        m = re.search(r"^#define\s+%s\s+([0-9.eE+-]+)\b" % macro, text, re.M)
        if not m:
            sys.exit("step-check: %s: no #define %s" % (PLANT_HEADER, macro))
        out[profile] = float(m.group(1))
    return out


def plant_of(path):
    """The scenario's plant, as sil-sim resolves it (sil-sim --check; its message if bad)."""
    ok, res = worker.check(path, [])
    if not ok:
        sys.exit("step-check: %s: %s" % (path, res))
    return res["model"]["profile"]


def run(scenario, step_s, keep_root):
    """One in-process run at step_s through the sweep tool's worker: its metrics, or an error.
    The run folder is kept as keep_root/<run key>."""
    ans = worker.run_job({"key": None, "scenario": scenario, "check": True, "inproc": True,
                             "sets": ["model.timestep_s=%.9g" % step_s], "keep_root": keep_root})
    if not ans["ok"]:
        return {"error": "%s (step %g s): %s" % (scenario, step_s, ans["error"])}
    return ans["metrics"]


def close(a, b, rel, abs_):
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= max(rel * abs(b), abs_)


def judge(x, ref):
    """The list of metrics of x that are out of tolerance against ref."""
    bad = []
    for k in ("fell", "swing_foot_touchdown"):
        if x[k] != ref[k]:
            bad.append(k)
    for k in ("fell_time_s", "swing_foot_touchdown_time_s"):
        if not close(x[k], ref[k], 0.0, TOL["time_s"] + 1e-9):
            bad.append(k)
    for k in ("forward_lean_rad", "backward_swing_mag_rad"):
        if not close(x[k], ref[k], TOL["angle_rel"], TOL["angle_abs_rad"]):
            bad.append(k)
    if not close(x["settle_time_s"], ref["settle_time_s"], TOL["settle_rel"], TOL["settle_abs_s"] + 1e-9):
        bad.append("settle_time_s")
    return bad


def fmt(v, p=4):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    return "%.*f" % (p, v)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scenarios", nargs="*")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "step_check"))
    ap.add_argument("--ref-divisor", type=int, default=8)
    ap.add_argument("--step-s", type=float, default=0.0, help="the step to check (default: each plant's own)")
    ap.add_argument("--strict", action="store_true", help="every scenario counts for the exit status")
    a = ap.parse_args()
    scen = a.scenarios or sorted(glob.glob(os.path.join(layout.SCENARIO_DIR, "*.ini"))) + \
        sorted(glob.glob(os.path.join(layout.SCENARIO_DIR, "extra", "*.ini")))
    if a.ref_divisor < 2:
        sys.exit("step-check: --ref-divisor must be at least 2")
    jobs = []
    own_step_s = own_steps_s()
    for sc in scen:
        if not os.path.isfile(sc):
            sys.exit("step-check: %s: no such scenario" % sc)
        plant = plant_of(sc)
        if plant not in own_step_s:
            sys.exit("step-check: %s: unknown [model] profile %r" % (sc, plant))
        step = a.step_s or own_step_s[plant]
        name = os.path.splitext(os.path.basename(sc))[0]
        for tag, dt in (("step", step), ("ref", step / a.ref_divisor)):
            jobs.append((name, plant, tag, sc, dt, os.path.join(a.out, "runs")))
    os.makedirs(a.out, exist_ok=True)
    res = {}
    with cf.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
        futs = {ex.submit(run, j[3], j[4], j[5]): j for j in jobs}
        for i, fut in enumerate(cf.as_completed(futs), 1):
            j = futs[fut]
            res[(j[0], j[2])] = (j, fut.result())
            if sys.stderr.isatty():
                sys.stderr.write("\rstep-check: %d/%d runs" % (i, len(jobs)))
    if sys.stderr.isatty():
        sys.stderr.write("\n")
    rows, failed = [], 0
    for sc in scen:
        name = os.path.splitext(os.path.basename(sc))[0]
        (js, x), (jr, ref) = res[(name, "step")], res[(name, "ref")]
        if "error" in x or "error" in ref:
            print("step-check: " + (x.get("error") or ref.get("error")), file=sys.stderr)
            failed += 1
            continue
        bad = judge(x, ref)
        paper = os.path.dirname(os.path.abspath(sc)) == layout.SCENARIO_DIR
        judged = js[1] not in REPORTED_ONLY or a.strict
        failed += 1 if bad and judged and (paper or a.strict) else 0
        rows.append({"scenario": name, "paper": paper, "plant": js[1], "judged": judged, "step_s": js[4],
                     "ref_step_s": jr[4],
                     "step": x, "ref": ref, "out_of_tolerance": bad})
    lines = write_tables(a, scen, rows)
    print("\n".join(lines[-1:]))
    print("step-check: table in %s" % os.path.join(a.out, "step_check.md"))
    return 1 if failed else 0


def write_tables(a, scen, rows):
    """DIR/step_check.md and DIR/step_check.json; the table's lines."""
    lines = ["# step-check: each plant's physics step against a reference %d times finer" % a.ref_divisor, "",
             "Generated by `sil/analysis/nao_sil/tools/step_check.py` (`make step-check`). Tolerances: outcomes identical; "
             "fall/touchdown times within %g s; lean and swing within %g %% or %g rad; settle time within "
             "%g %% or %g s." % (TOL["time_s"], 100 * TOL["angle_rel"], TOL["angle_abs_rad"],
                                 100 * TOL["settle_rel"], TOL["settle_abs_s"]), "",
             "| scenario | plant | step (ms) | fell | lean (rad) step / ref | swing (rad) step / ref "
             "| settle (s) step / ref | touchdown (s) step / ref | verdict |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        x, ref = r["step"], r["ref"]
        lines.append("| %s | %s | %g | %s | %s / %s | %s / %s | %s / %s | %s / %s | %s |" % (
            r["scenario"], r["plant"], 1e3 * r["step_s"], fmt(x["fell"]),
            fmt(x["forward_lean_rad"]), fmt(ref["forward_lean_rad"]),
            fmt(x["backward_swing_mag_rad"]), fmt(ref["backward_swing_mag_rad"]),
            fmt(x["settle_time_s"], 2), fmt(ref["settle_time_s"], 2),
            fmt(x["swing_foot_touchdown_time_s"], 2), fmt(ref["swing_foot_touchdown_time_s"], 2),
            "ok" if not r["out_of_tolerance"] else "%s: %s" % (
                "**out**" if r["judged"] else "reported (its own step)", ", ".join(r["out_of_tolerance"]))))
    lines.append("")
    lines.append("%d of %d scenarios within tolerance." % (len(rows) - sum(1 for r in rows if r["out_of_tolerance"]),
                                                         len(scen)))
    for path, text in (("step_check.md", "\n".join(lines) + "\n"),
                       ("step_check.json", json.dumps({"generated_by": "sil/analysis/nao_sil/tools/step_check.py", "tolerances": TOL,
                                                       "ref_divisor": a.ref_divisor, "rows": rows}, indent=1) + "\n")):
        tmp = os.path.join(a.out, path + ".tmp")
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, os.path.join(a.out, path))
    return lines


if __name__ == "__main__":
    sys.exit(main())
