#!/usr/bin/python3
"""The baseline map: which simulated plants show the paper's two baselines (no CPG).

usage: sil/analysis/nao_sil/tools/plant_map.py [--jobs N] [--out DIR] [--quick] [--set key=value ...]

For every plant of the grid (actuator profile x stiffness scale x sole; docs/model.md
"Plants") it runs the paper's two experiments (as the reference simulator sets them up)
WITHOUT the CPG and judges each against the
criteria of docs/calibration.md, written before any controller run was judged:

  double support (ds_push_x_nocpg.ini, 15 N +x at the torso CoM for 0.25 s):
      the robot stays up, leans forward with the push (forward lean >= 0.05 rad), swings
      back (backward swing >= 0.05 rad) and settles within the run;
  single support (ss_left_push_y_nocpg.ini, 7 N +y at the world point (0, 0.15, 0.4) m, 0.5 s):
      the lifted (right) foot lands and the robot does not fall.

Outputs in DIR (default build/plant_map): one run folder per point, results.csv and
results.json (one row per run: plant, experiment, outcome, metrics, criterion met), and
plant_map.png (outcome against stiffness, both experiments). Runs go through the sweep's
machinery (sil/analysis/nao_sil/sweep/: its Runner over every local core, worker.run_job);
a point whose run folder still holds its run of the same resolved scenario and build is not
run again (the cache DIR/runs/). Exit status 0, or 1 if a run failed.
"""

import argparse
import csv
import json
import os
import sys

from nao_sil.layout import ROOT
from nao_sil.sweep import worker
from nao_sil.sweep.resolve import Resolver
from nao_sil.sweep.runners import Runner, result_ok
from nao_sil.tools.figures import save

EXPERIMENTS = {
    "ds": "sil/scenarios/ds_push_x_nocpg.ini",
    "ss": "sil/scenarios/ss_left_push_y_nocpg.ini",
}
# The criteria (docs/calibration.md), as numbers.
DS_MIN_FORWARD_LEAN_RAD = 0.05
DS_MIN_BACKWARD_SWING_RAD = 0.05

GRID = {
    "reference": (0.1, 0.2, 0.5, 1, 2, 5),
    "motor": (0.5, 1, 2, 5, 10, 20),
    "webots": (0.05, 0.1, 0.2, 0.5, 1, 2),
}
QUICK_GRID = {"motor": (1, 10), "webots": (0.1, 1)}
# Static stiffness of the leg pitch joints at scale 1 (N m/rad): the motor-data kp of the
# 1B motors (models/nao.xml), and kv P of the webots law (models/nao_sim.h: kv 100 N m s/rad,
# P 10 1/s), and P / CFM of the reference's motor row (P 150 1/s, CFM 1e-5: its proportional
# part; the integral term makes it stiffer still). Plotting against it puts the profiles on one
# physical axis.
PITCH_STIFFNESS_NM_RAD = {"motor": 50.21, "webots": 1000.0, "reference": 1.5e7}
# The soles each profile is mapped on (the reference stands on Nao.proto's foot box only).
SOLES = {"reference": ("webots",), "motor": ("nao", "webots"), "webots": ("nao", "webots")}


def point_name(profile, stiffness, sole, exp):
    return "%s_k%g_%s_%s" % (profile, stiffness, sole, exp)


def judge(exp, m):
    """(outcome label, criterion met) of one baseline run's metrics."""
    if exp == "ds":
        if m["fell"]:
            return "falls", False
        swing = m["backward_swing_mag_rad"] or 0.0
        lean = m["forward_lean_rad"] or 0.0
        settled = m["settle_time_s"] is not None
        ok = lean >= DS_MIN_FORWARD_LEAN_RAD and swing >= DS_MIN_BACKWARD_SWING_RAD and settled
        return ("up, swings back" if swing >= DS_MIN_BACKWARD_SWING_RAD else "up, no swing"), ok
    if m["fell"]:
        return ("foot lands, falls" if m["swing_foot_touchdown"] else "falls"), False
    if m["swing_foot_touchdown"]:
        return "foot lands", True
    return "stays on one foot", False


def row_of(profile, stiffness, sole, exp, m):
    """One baseline run's row of results.csv from its metrics."""
    outcome, ok = judge(exp, m)
    return {"name": point_name(profile, stiffness, sole, exp), "profile": profile,
            "stiffness_scale": stiffness, "sole": sole,
            "experiment": exp, "outcome": outcome, "criterion_met": ok, "fell": m["fell"],
            "touchdown": m["swing_foot_touchdown"], "forward_lean_rad": m["forward_lean_rad"],
            "backward_swing_rad": m["backward_swing_mag_rad"], "settle_time_s": m["settle_time_s"]}


def run_points(points, out_dir, extra, jobs):
    """Every point (profile, stiffness, sole, experiment) run through the sweep's machinery
    (its Runner and worker.run_job: a local pool of `jobs` threads, each run in-process, kept
    as out_dir/NAME/, answered from out_dir/runs/ when that folder still holds it); the rows
    in the points' order, and the failures [(name, error)]."""
    build = worker.build_id()
    res = Resolver(None, build)
    runner = Runner(out_dir, jobs, None, False, build, len(points), False, retries=0)
    answers = {}
    try:
        for n, (profile, stiffness, sole, exp) in enumerate(points):
            sets = ["model.profile=" + profile, "model.stiffness_scale=%g" % stiffness,
                    "model.sole=" + sole] + list(extra)
            scen = EXPERIMENTS[exp]
            job = {"key": None, "resolved": None, "scenario": scen, "sets": sets, "row": {},
                   "prekey": res.prekey(scen, sets),
                   "keep_dir": os.path.join(out_dir, point_name(profile, stiffness, sole, exp))}
            ans = runner.submit(job, n)
            if ans is not None:
                answers[n] = ans
        while runner.pending:
            for job, n, ans in runner.collect():
                answers[n] = ans
    finally:
        runner.close()
    rows, bad = [], []
    for n, pt in enumerate(points):
        if result_ok(answers[n]):
            rows.append(row_of(*pt, answers[n]["metrics"]))
        else:
            bad.append((point_name(*pt), answers[n].get("error")))
    return rows, bad


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    colours = {"falls": "tab:red", "foot lands, falls": "tab:red", "up, no swing": "tab:orange",
               "up, swings back": "tab:green", "foot lands": "tab:green",
               "stays on one foot": "tab:orange"}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    lines = [(p, s) for p in GRID for s in SOLES[p]]
    for ax, exp, title in ((axes[0], "ds", "double support, 15 N +x at the torso CoM, 0.25 s"),
                           (axes[1], "ss", "single support, 7 N +y at (0, 0.15, 0.4) m, 0.5 s")):
        for i, (p, s) in enumerate(lines):
            pts = sorted((r for r in rows if r.get("experiment") == exp and r["profile"] == p
                          and r["sole"] == s), key=lambda r: r["stiffness_scale"])
            for r in pts:
                ax.scatter(r["stiffness_scale"] * PITCH_STIFFNESS_NM_RAD[p], i, s=90, c=colours[r["outcome"]],
                           marker="o" if r["criterion_met"] else "x", zorder=3)
        ax.set_xscale("log")
        ax.set_yticks(range(len(lines)))
        ax.set_yticklabels(["%s servo, %s sole" % l for l in lines])
        ax.set_xlabel("static stiffness of the leg pitch joints (N m/rad)")
        ax.set_title(title, fontsize=9)
        ax.grid(True, alpha=0.3)
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], marker="o", ls="", c="tab:green", label="baseline as in the paper"),
               Line2D([], [], marker="x", ls="", c="tab:orange", label="stays up, not the paper's baseline"),
               Line2D([], [], marker="x", ls="", c="tab:red", label="falls")]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8)
    fig.suptitle("Baseline map (no CPG): which plants show the paper's baselines", fontsize=10)
    fig.tight_layout(rect=(0, 0.08, 1, 0.95))
    save(fig, path, 110)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "plant_map"))
    ap.add_argument("--quick", action="store_true", help="a 2 x 2 grid (for tests)")
    ap.add_argument("--set", action="append", default=[], help="extra sil-run --set")
    a = ap.parse_args(argv)
    grid = QUICK_GRID if a.quick else GRID
    os.makedirs(a.out, exist_ok=True)
    points = [(p, k, s, e) for p in grid for k in grid[p] for s in SOLES[p] for e in EXPERIMENTS]
    rows, bad = run_points(points, a.out, a.set, max(1, a.jobs))
    for name, err in bad:
        print("plant_map: %s failed: %s" % (name, err), file=sys.stderr)
    keys = ["name", "profile", "stiffness_scale", "sole", "experiment", "outcome", "criterion_met",
            "fell", "touchdown", "forward_lean_rad", "backward_swing_rad", "settle_time_s"]
    tmp = os.path.join(a.out, "results.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, os.path.join(a.out, "results.csv"))
    tmp = os.path.join(a.out, "results.json.tmp")
    with open(tmp, "w") as f:
        json.dump({"criteria": {"ds_min_forward_lean_rad": DS_MIN_FORWARD_LEAN_RAD,
                                "ds_min_backward_swing_rad": DS_MIN_BACKWARD_SWING_RAD},
                   "runs": rows}, f, indent=1)
    os.replace(tmp, os.path.join(a.out, "results.json"))
    if rows:
        plot(rows, os.path.join(a.out, "plant_map.png"))
    both = {}
    for r in rows:
        key = (r["profile"], r["stiffness_scale"], r["sole"])
        both.setdefault(key, {})[r["experiment"]] = r
    print("%-8s %6s %-7s | %-18s | %-18s | both" % ("profile", "k", "sole", "double support", "single support"))
    for key in sorted(both):
        e = both[key]
        ds, ss = e.get("ds"), e.get("ss")
        print("%-8s %6g %-7s | %-18s | %-18s | %s" % (key + (
            ds["outcome"] if ds else "-", ss["outcome"] if ss else "-",
            "YES" if ds and ss and ds["criterion_met"] and ss["criterion_met"] else "no")))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
