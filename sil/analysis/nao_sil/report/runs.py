"""The runs a report reads: the run folders under SIL_DIR (the paper runs) and SIL_DIR/extra
(further pushes), each scored (metrics.json written beside it) and refused on a lockstep
fault, paired by experiment (the folder name without its CPG marker; the CPG flag from
run.json).
"""

import os
import re

from nao_sil import layout, runfolder
from nao_sil.report import metrics as metrics_mod

PAPER_EXPERIMENTS = ("ds_push_x", "ss_left_push_y")
CPG_SUFFIX = re.compile(r"[_-](no_?cpg|without_?cpg|with_?cpg|cpg_?off|cpg_?on|cpg|baseline)$",
                        re.IGNORECASE)
SKIP_DIRS = ("figures", "extra", "report", "gen", "obj")


class BenchFault(runfolder.InputError):
    pass


def experiment_key(folder_name, scenario_name=None):
    base = scenario_name if isinstance(scenario_name, str) and scenario_name else folder_name
    return CPG_SUFFIX.sub("", base)


def load_run(run_dir):
    """(ticks, metrics) of one folder; writes run_dir/metrics.json."""
    ticks, m = metrics_mod.load_dir(run_dir, allow_failed=True)   # a failed run: BenchFault below
    faults = []
    if m["bench_ok"] is False:
        faults.append("run.json says the run failed: %s" % (m["bench_error"] or "no reason given"))
    if m["seq_gaps"]:
        faults.append("%d sequence gaps in ticks.csv" % m["seq_gaps"])
    for k in ("ticks_missed", "lockstep_errors"):
        v = m[k]
        if isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0:
            faults.append("%s = %s in run.json" % (k, v))
    if faults:
        raise BenchFault("%s: lockstep fault: %s" % (run_dir, "; ".join(faults)))
    metrics_mod.write_metrics(m, layout.in_run(run_dir, layout.METRICS_JSON))
    return ticks, m


def discover(root):
    """Run folders directly under root (those holding run.json or ticks.csv)."""
    if not os.path.isdir(root):
        return []
    out = []
    for name in sorted(os.listdir(root)):
        p = os.path.join(root, name)
        # hidden: a run in progress (sil-run's temporary folder, renamed into place at the end)
        if name in SKIP_DIRS or name.startswith(".") or not os.path.isdir(p):
            continue
        if os.path.exists(layout.in_run(p, layout.RUN_JSON)) or os.path.exists(layout.in_run(p, layout.TICKS_CSV)):
            out.append(p)
    return out


def group(run_dirs, only=None):
    """{experiment: {cpg_bool: (name, dir, ticks, metrics)}}; duplicate -> InputError.

    The experiment is the folder name without its CPG marker (sil.mk names each run folder
    after its scenario file). With `only`, folders of other experiments are skipped and
    returned in the second value (e.g. build/sil/bench, the speed benchmark's run)."""
    groups = {}
    skipped = []
    for d in run_dirs:
        name = os.path.basename(os.path.normpath(d))
        key = experiment_key(name, None)
        if only is not None and key not in only:
            skipped.append(name)
            continue
        ticks, m = load_run(d)
        if m["scenario"] and experiment_key(m["scenario"], None) != key:
            m["warnings"].append("folder %s holds scenario '%s'" % (name, m["scenario"]))
        slot = groups.setdefault(key, {})
        if m["cpg"] in slot:
            raise runfolder.InputError("%s and %s: both are experiment '%s' %s the CPG" % (
                slot[m["cpg"]][1], d, key, "with" if m["cpg"] else "without"))
        slot[m["cpg"]] = (name, d, ticks, m)
    return groups, skipped


def load_set(sil_dir):
    """(paper, extra, ignored) of a report: the paper experiments' pairs, both required, the
    extra ones, and the folders in SIL_DIR that are not paper runs."""
    paper_dirs = discover(sil_dir)
    extra_dirs = discover(os.path.join(sil_dir, "extra"))
    paper, ignored = group(paper_dirs, only=PAPER_EXPERIMENTS)
    extra, _ = group(extra_dirs)
    for key in PAPER_EXPERIMENTS:
        for cpg in (False, True):
            if cpg not in paper.get(key, {}):
                raise runfolder.InputError("%s: the paper run %s %s the CPG is missing (found: %s)" % (
                    sil_dir, key, "with" if cpg else "without",
                    ", ".join(os.path.basename(d) for d in paper_dirs) or "no run folders"))
    return paper, extra, ignored
