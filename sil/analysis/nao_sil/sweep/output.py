"""A sweep's outputs (docs/sil.md "Sweeps"): results.csv and results.json (one row per run),
thresholds.csv, summary.md, and the points where the CPG does worse (--fail-on-worse)."""

import json
import os

from nao_sil.layout import ROOT
from nao_sil.sweep import worker
from nao_sil.sweep.resolve import outcome, survives
from nao_sil.sweep.spec import label


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return "%.6g" % v
    return str(v)


def atomic_write(path, text):
    with open(path + ".tmp", "w", newline="") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


def table_rows(sweep, points, rows):
    ckeys = []
    for name, ov, _ in sweep.cases:
        ckeys += [k for k in ov if k not in ckeys]
    axes = (["case"] if sweep.cases else []) + ckeys + [k for k, _, _ in sweep.axes]
    extra = ["push.magnitude_n"] if "push.direction_deg" in axes + [k for k, _, _ in sweep.sets] \
        and "push.magnitude_n" not in axes else []
    out = []
    order = {c: n for n, c in enumerate(("nocpg", "cpg"))}
    for i, c, job, ans in sorted(rows, key=lambda r: (r[0], order[r[1]],
                                                       float(r[2]["row"].get("push.magnitude_n", 0)))):
        r = {"point": i, "controller": c}
        for k in axes:
            r[k] = points[i].get(k, "")
        for k in extra:
            r[k] = job["row"].get(k, "")
        rs = job["resolved"]
        p = rs.get("push") or {}
        r["force_n"] = " ".join(_cell(float(x)) for x in (p.get("force_n") or []))
        r["support"] = rs.get("support")
        r["profile"] = (rs.get("model") or {}).get("profile")
        r["outcome"] = outcome(rs, ans["metrics"])
        r["survived"] = survives(rs, ans["metrics"])
        for k in worker.METRICS:
            r[k] = ans["metrics"][k]
        r["scenario_key"] = job["key"]
        out.append(r)
    return out


def write_tables(out, sweep, points, trows, thr, build):
    cols = list(trows[0].keys()) if trows else ["point", "controller"]
    lines = [",".join(cols)]
    for r in trows:
        lines.append(",".join('"%s"' % _cell(r[k]) if "," in _cell(r[k]) else _cell(r[k]) for k in cols))
    atomic_write(os.path.join(out, "results.csv"), "\n".join(lines) + "\n")
    doc = {"sweep": sweep.name, "file": os.path.relpath(os.path.abspath(sweep.path), ROOT),
           "build": build, "controllers": list(sweep.controllers),
           "axes": {k: v for k, v, _ in sweep.axes}, "set": {k: v for k, v, _ in sweep.sets},
           "cases": {n: ov for n, ov, _ in sweep.cases},
           "threshold": sweep.threshold, "runs": trows}
    if thr is not None:
        doc["thresholds"] = threshold_rows(sweep, points, thr)
        tr = doc["thresholds"]
        tc = list(tr[0].keys()) if tr else []
        atomic_write(os.path.join(out, "thresholds.csv"), "\n".join(
            [",".join(tc)] + [",".join(_cell(r[k]) for k in tc) for r in tr]) + "\n")
    atomic_write(os.path.join(out, "results.json"), json.dumps(doc, indent=1) + "\n")
    return doc


def threshold_rows(sweep, points, thr):
    out = []
    for (i, c) in sorted(thr, key=lambda k: (k[0], ("nocpg", "cpg").index(k[1]))):
        r = {"point": i, "controller": c}
        r.update(points[i])
        r.update(thr[i, c])
        out.append(r)
    return out


def summary(out, sweep, points, trows, thr, failed, build):
    """summary.md: what was swept, the failed runs, the table of thresholds or of the
    controllers side by side, the figures."""
    L = _summary_head(sweep, points, trows, failed, build)
    if thr is not None:
        L += _threshold_table(sweep, points, thr)
    elif set(sweep.controllers) == {"cpg", "nocpg"}:
        L += _cpg_table(points, trows)
    figs = sorted(f for f in os.listdir(out) if f.endswith(".png"))
    if figs:
        L += ["", "## Figures", ""] + ["![%s](%s)" % (f[:-4], f) for f in figs]
    atomic_write(os.path.join(out, "summary.md"), "\n".join(L) + "\n")


def _summary_head(sweep, points, trows, failed, build):
    L = ["# Sweep %s" % sweep.name, ""]
    L.append("Sweep file `%s`; build `%s`; controllers: %s." % (
        os.path.relpath(os.path.abspath(sweep.path), ROOT), build,
        ", ".join({"cpg": "with the CPG", "nocpg": "without the CPG"}[c] for c in sweep.controllers)))
    if sweep.scenario:
        L.append("Base scenario `%s`." % sweep.scenario[0])
    for k, v, _ in sweep.sets:
        L.append("- set `%s = %s`" % (k, v))
    if sweep.cases:
        L.append("- %d cases (`[cases]`), each a point" % len(sweep.cases))
    for k, v, _ in sweep.axes:
        L.append("- axis `%s`: %s" % (k, ", ".join(v) if len(v) <= 12 else "%s .. %s (%d values)" % (v[0], v[-1], len(v))))
    L += ["", "%d runs in results.csv, %d failed runs." % (len(trows), len(failed)), ""]
    for i, c, job, ans in failed:
        L.append("- failed: point %d (%s), %s: %s" % (i, label(points[i]), c, ans.get("error")))
    return L


def _threshold_table(sweep, points, thr):
    t = sweep.threshold
    L = ["## Largest survivable force (N)", "",
         "Bisection between %g and %g N to a resolution of %g N; survives = no fall, and in single support no "
         "swing-foot touchdown either. `>= high` survives the largest force tried; `< low` falls "
         "at the smallest." % (t["low_n"], t["high_n"], t["resolution_n"]), "",
         "| point | without CPG | with CPG | runs |", "|---|---|---|---|"]

    def show(e):
        if e is None:
            return "-"
        if e["status"] == "survives high_n":
            return ">= %g" % e["survived_n"]
        if e["status"] == "falls at low_n":
            return "< %g" % t["low_n"]
        if e["status"] == "failed run":
            return "failed"
        return "%g" % e["survived_n"]
    for i, pt in enumerate(points):
        a, b = thr.get((i, "nocpg")), thr.get((i, "cpg"))
        L.append("| %s | %s | %s | %d |" % (label(pt), show(a), show(b),
                                             sum(e["runs"] for e in (a, b) if e)))
    return L


def _cpg_table(points, trows):
    from nao_sil.report import claims
    by = {(r["point"], r["controller"]): r for r in trows}
    L = ["## With and without the CPG", "",
         "| point | without CPG | with CPG | backward swing without / with (rad) | settle without / with (s) | verdict |",
         "|---|---|---|---|---|---|"]
    worse = better = motion = 0
    for i, pt in enumerate(points):
        n, y = by.get((i, "nocpg")), by.get((i, "cpg"))
        if not n or not y:
            L.append("| %s | failed | | | | |" % label(pt))
            continue
        w, b, wm = claims.worse(n, y), claims.worse(y, n), claims.worse_motion(n, y)
        worse, better, motion = worse + w, better + b, motion + bool(wm)
        st = lambda r: "never" if r["settle_time_s"] is None else "%.2f" % r["settle_time_s"]
        L.append("| %s | %s | %s | %.3f / %.3f | %s / %s | %s |" % (
            label(pt), n["outcome"], y["outcome"], n["backward_swing_mag_rad"] or 0,
            y["backward_swing_mag_rad"] or 0, st(n), st(y),
            "**worse**" if w else ("better" if b else ("motion: " + wm if wm else ""))))
    L += ["", "%d points: %d worse with the CPG (a fall or touchdown the baseline did not have), "
          "%d better, %d worse in backward swing or settle time." % (len(points), worse, better, motion)]
    return L


def worse_points(sweep, points, trows, thr):
    """Labels of the points where the CPG does worse than the baseline: a grid point whose
    run with the CPG falls or touches down where the run without does not
    (claims.worse), or a threshold point where the CPG survives a smaller force."""
    if set(sweep.controllers) != {"cpg", "nocpg"}:
        return []
    out = []
    if thr is not None:
        for i, pt in enumerate(points):
            a, b = thr.get((i, "nocpg")), thr.get((i, "cpg"))
            if not a or not b or "failed run" in (a["status"], b["status"]):
                continue
            if (b["survived_n"] or -1.0) < (a["survived_n"] or -1.0):
                out.append(label(pt))
        return out
    from nao_sil.report import claims
    by = {(r["point"], r["controller"]): r for r in trows}
    for i, pt in enumerate(points):
        n, y = by.get((i, "nocpg")), by.get((i, "cpg"))
        if n and y and claims.worse(n, y):
            out.append(label(pt))
    return out


EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_WORSE, EXIT_INTERRUPTED = 0, 1, 2, 4, 130
