"""A study's outputs (docs/tune.md): trials.csv, pareto.png, summary.md, the --set file and,
with --emit, the firmware's header firmware/ctl_gains.h (unchanged bytes are not rewritten)."""

import csv
import io
import os
import sys

from nao_sil.layout import ROOT
from nao_sil.tools.figures import save
from nao_sil.tune.optimiser import feasible
from nao_sil.tune.study import PROG, VERSION, fmt_gain


def atomic_write(path, data, mode="w"):
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    with open(path + ".tmp", mode) as f:
        f.write(data)
    os.replace(path + ".tmp", path)


def write_if_changed(path, text):
    """Writes text unless the file holds it already; True when written."""
    try:
        with open(path, encoding="utf-8") as f:
            if f.read() == text:
                return False
    except OSError:
        pass
    atomic_write(path, text)
    return True


def gains_of(study, t):
    return [(p.key, p.value(t.params[p.key])) for p in study.params]


def trials_csv(study, trials):
    cols = ["trial", "batch", "state", "defaults"] + [p.key for p in study.params] + \
           [m.name for m in study.objectives] + [m.name for m in study.constraints] + ["feasible", "runs"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for t in sorted(trials, key=lambda t: t.number):
        res = t.user_attrs.get("result") or {}
        row = [t.number, t.number // study.batch, t.state.name.lower(),
               "1" if t.user_attrs.get("defaults") else "0"]
        row += [fmt_gain(p.value(t.params[p.key])) if p.key in t.params else "" for p in study.params]
        vals = t.values or []
        row += ["%.6g" % v for v in vals] + [""] * (len(study.objectives) - len(vals))
        cons = t.user_attrs.get("constraints")
        row += ["%.6g" % (c + m.bound if m.op == "<=" else m.bound - c) for c, m in zip(cons, study.constraints)] \
            if cons else [""] * len(study.constraints)
        row += ["1" if t.state.name == "COMPLETE" and feasible(t) else "0", res.get("runs", "")]
        w.writerow(row)
    return buf.getvalue()


def pareto_figure(out, study, complete, front, chosen, defaults_t):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    objs = study.objectives
    pairs = [(i, j) for i in range(len(objs)) for j in range(i + 1, len(objs))]
    fig, axs = plt.subplots(1, len(pairs), figsize=(4.6 * len(pairs), 4.2), squeeze=False)
    fnum = {t.number for t in front}
    for ax, (i, j) in zip(axs[0], pairs):
        for t in complete:
            f = feasible(t)
            ax.plot(t.values[i], t.values[j], "o" if f else "x", ms=4,
                    color="tab:blue" if f else "0.6", alpha=0.8)
        fr = sorted((t for t in complete if t.number in fnum), key=lambda t: t.values[i])
        ax.plot([t.values[i] for t in fr], [t.values[j] for t in fr], "-o", color="tab:orange",
                ms=6, lw=1.2, label="Pareto front (feasible)")
        if defaults_t is not None:
            ax.plot(defaults_t.values[i], defaults_t.values[j], "s", color="tab:red", ms=8,
                    mfc="none", mew=2, label="defaults (trial %d)" % defaults_t.number)
        if chosen is not None:
            ax.plot(chosen.values[i], chosen.values[j], "*", color="tab:green", ms=14,
                    label="chosen (trial %d)" % chosen.number)
        ax.set_xlabel("%s (%s)" % (objs[i].name, objs[i].direction), fontsize=8)
        ax.set_ylabel("%s (%s)" % (objs[j].name, objs[j].direction), fontsize=8)
        ax.tick_params(labelsize=7)
    axs[0][0].legend(fontsize=7)
    fig.suptitle("sil-tune %s: %d trials (x: infeasible)" % (study.name, len(complete)), fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    return save(fig, os.path.join(out, "pareto.png"), 110)


def header_text(study, digest, build, chosen, gains, defaults, verdict, evidence):
    rel = os.path.relpath(os.path.abspath(study.path), ROOT)
    L = ["/* GENERATED FILE - do not edit. Made by sil-tune %s (sil/analysis/sil-tune --emit, "
         "docs/tune.md)." % VERSION, " *",
         " * The controller gains a tuning study chose, applied by ctl_params_default() over the",
         " * hand-set defaults (ctl_params_set names).", " *",
         " * study: %s (%s), sha256 %s" % (rel, study.name, digest),
         " *   (the study file and the files it names, the seed and the --set keys)",
         " * seed: %d; sampler: %s; %d trials in batches of %d; build %s" % (
             study.seed, study.sampler, study.trials, study.batch, build)]
    for e in evidence:
        L.append(" * " + e)
    L.append(" * point: %s" % verdict)
    L += [" */", "#ifndef FIRMWARE_CTL_GAINS_H", "#define FIRMWARE_CTL_GAINS_H", "",
          '#define CTL_GAINS_STUDY_SHA256 "%s"' % digest,
          "#define CTL_GAINS_COUNT %d" % len(gains), "",
          "/* { parameter name (ctl_params_set), value }, ended by a NULL name */",
          "#define CTL_GAINS { \\"]
    for k, v in gains:
        name = k[len("controller."):]
        L.append('    { "%s", %sf }, /* default %s */ \\' % (name, repr(float(v)) if float(v) != int(v) else
                                                         "%d.0" % int(v), "%.9g" % defaults[name]))
    L += ["    { (const char *)0, 0.0f } \\", "}", "", "#endif /* FIRMWARE_CTL_GAINS_H */", ""]
    return "\n".join(L)


def set_file_text(study, digest, label, gains):
    L = ["# sil-tune %s: the gains of %s (%s), sha256 %s" % (
        study.name, label, os.path.relpath(os.path.abspath(study.path), ROOT), digest),
        "# one --set a line: sil/analysis/sil-sweep FILE --set-file THIS, sil/analysis/sil-run ... --set-file THIS"]
    L += ["%s=%s" % (k, fmt_gain(v)) for k, v in gains]
    return "\n".join(L) + "\n"


def _g(v):
    return "-" if v is None else ("%.4g" % v)


def summary_md(study, digest, build, trials, complete, front, ranked, chosen, val, verdict,
               defaults_t, runs_info):
    L = ["# Study %s" % study.name, "",
         "Study file `%s` (sha256 `%s`); seed %d; sampler %s; build `%s`." % (
             os.path.relpath(os.path.abspath(study.path), ROOT), digest[:16], study.seed,
             study.sampler, build), ""]
    L.append("| gain | range |")
    L.append("|---|---|")
    for p in study.params:
        L.append("| `%s` | %s |" % (p.key, p.describe()))
    L += ["", "Objectives: " + "; ".join("%s = %s" % (m.name, m.text()) for m in study.objectives) + ".",
          "Constraints: " + ("; ".join("%s = %s" % (m.name, m.text()) for m in study.constraints)
                             or "none") + ".",
          "Training pushes (each with and without the CPG; baseline %s): %s." % (
              study.baseline, ", ".join(study.point_names)), ""]
    n_fail = sum(1 for t in trials if t.state.name == "FAIL")
    L.append("%d trials (%d complete, %d feasible, %d failed); %s." % (
        len(trials), len(complete), sum(1 for t in complete if feasible(t)), n_fail, runs_info))
    L.append("")
    if not complete:
        return "\n".join(L) + "\n"
    L += _points_table(study, front, ranked, chosen, defaults_t)
    if chosen is not None:
        L += _training_table(chosen, defaults_t)
    L += _validation_section(study, val, verdict)
    L += ["", "**Verdict:** %s" % verdict]
    return "\n".join(L) + "\n"


def _points_table(study, front, ranked, chosen, defaults_t):
    """The defaults and the best point (or the Pareto front) with their gains and measures."""
    L = []
    show = []
    if defaults_t is not None:
        show.append(("defaults (trial %d)" % defaults_t.number, defaults_t))
    for t in (ranked[:1] if len(study.objectives) == 1 else front):
        if defaults_t is None or t.number != defaults_t.number:
            show.append(("trial %d%s" % (t.number, " (chosen)" if chosen is not None and t.number == chosen.number else ""), t))
    head = ["point"] + [p.name for p in study.params] + [m.name for m in study.objectives] + \
           [m.name for m in study.constraints]
    L += ["## %s" % ("Best feasible point" if len(study.objectives) == 1 else "Pareto front (feasible)"), "",
          "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for lab, t in show:
        cons = t.user_attrs.get("constraints") or []
        cv = [(c + m.bound if m.op == "<=" else m.bound - c) for c, m in zip(cons, study.constraints)]
        L.append("| " + " | ".join([lab] + [fmt_gain(p.value(t.params[p.key])) for p in study.params] +
                                   ["%.4g" % v for v in t.values] + ["%.4g" % v for v in cv]) + " |")
    if len(study.objectives) > 1:
        L += ["", "![Pareto front](pareto.png)"]
    return L


def _training_table(chosen, defaults_t):
    """The chosen trial against the defaults on every training push, and the paper's claims."""
    L = []
    res = chosen.user_attrs["result"]
    dres = defaults_t.user_attrs["result"] if defaults_t is not None else None
    L += ["", "## Training pushes: trial %d against the defaults" % chosen.number, ""]
    L += ["| push | without CPG | with CPG: defaults | with CPG: trial %d | swing defaults / trial (rad) | settle defaults / trial (s) |" % chosen.number,
          "|---|---|---|---|---|---|"]
    for name, v in res["points"].items():
        d = dres["points"].get(name) if dres else None
        if "outcome" in v:
            L.append("| %s | %s | %s | %s | %s / %.4f | %s / %.2f |" % (
                name, v["baseline_outcome"], d["outcome"] if d else "-", v["outcome"],
                _g(d and d["swing_rad"]), v["swing_rad"], _g(d and d["settle_s"]), v["settle_s"]))
        else:
            L.append("| %s | %.4g N | %s N | %.4g N | | |" % (name, v["baseline_threshold_n"],
                                                           _g(d and d["threshold_n"]), v["threshold_n"]))
    if "claims" in res:
        L += ["", "Paper claims (with the point's gains): " + "; ".join(
            "%s: %s" % (t, "holds" if ok else "fails") for t, ok in res["claims"].items()) + "."]
    return L


def _validation_section(study, val, verdict):
    """The held-out validation per set and plant (or why it did not run)."""
    L = ["", "## Held-out validation", ""]
    if val is None:
        L.append("Not run (%s)." % verdict)
    else:
        if val.get("excluded") is not None:
            L.append("Held-out pushes: `%s` less the pushes it shares with the training set "
                     "(%d: %s)." % (os.path.relpath(study.heldout.path, ROOT), len(val["excluded"]),
                                    ", ".join(val["excluded"]) or "none"))
        if val["baseline_changed"]:
            L.append("**The gains change the runs without the CPG** on %s: `baseline = trial` "
                     "is the right setting for these gains." % ", ".join(val["baseline_changed"]))
        L += ["", "Per set: against the runs without the CPG, the pushes worse (a fall or touchdown the "
              "baseline does not have), better, and worse in motion only; on the map, the mean "
              "survived force over its directions.",
              "", "| set | plant | points | defaults | point | point worse than defaults | point better than defaults |",
              "|---|---|---|---|---|---|---|"]
        for r in val["sets"]:
            if "counts" in r:
                c = r["counts"]
                cd, cp = ("worse %d, better %d, motion-worse %d" % (c[w]["worse"], c[w]["better"], c[w]["motion_worse"])
                          for w in ("defaults", "point"))
            else:
                mn = r["mean_n"]
                cd, cp = ("mean %.3g N" % mn[w] for w in ("defaults", "point"))
            L.append("| %s (`%s`) | %s | %d | %s | %s | %s | %s |" % (
                r["set"], os.path.basename(r["sweep"]), r["plant"], r["points"], cd, cp,
                "; ".join(r["worse_than_defaults"]) or "none",
                "; ".join(r["better_than_defaults"]) or "none"))
    return L


def emit(a, study, digest, build, defaults, chosen, recommended, verdict, defaults_t, val):
    if a.point == "defaults":
        gains, label = [], "the hand-set defaults"
        verdict = "the hand-set defaults, kept (--point defaults); the study: %s" % verdict
    elif recommended or a.point is not None:
        gains, label = gains_of(study, chosen), "trial %d" % chosen.number
    else:
        sys.stderr.write("%s: --emit: %s; %s left as it is (--point defaults writes the defaults, "
                         "--point N a trial)\n" % (PROG, verdict, os.path.relpath(a.header, os.getcwd())))
        return 1
    evidence = []
    for t, lab in ((defaults_t, "defaults"), (chosen, "point")):
        if t is not None and t.values:
            evidence.append("%s (trial %d): %s" % (lab, t.number, ", ".join(
                "%s %.4g" % (m.name, v) for m, v in zip(study.objectives, t.values))))
    if val is not None:
        for r in val["sets"]:
            evidence.append("held out: %s on %s, %d points: %d worse, %d better than the defaults" % (
                os.path.basename(r["sweep"]), r["plant"], r["points"], len(r["worse_than_defaults"]),
                len(r["better_than_defaults"])))
    ht = header_text(study, digest, build, chosen, gains, defaults, verdict, evidence)
    setp = a.set_out or os.path.join(os.path.dirname(os.path.abspath(study.path)), study.name + ".set")
    for path, text in ((a.header, ht), (setp, set_file_text(study, digest, label, gains))):
        print("%s: %s %s" % (PROG, "wrote" if write_if_changed(path, text) else "unchanged",
                             os.path.relpath(path, os.getcwd())))
    return 0
