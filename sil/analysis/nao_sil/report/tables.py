"""The report's tables and fixed sections as markdown: the four paper runs side by side
(ROWS), the extra pushes, the bench, which CPG parameters the firmware ships, the plants, a
run's one-sentence narrative and the video links.
"""

import json
import os
import re

from nao_sil import layout, runfolder
from nao_sil.report.claims import fmt, outcome, swing_settle_cells, worse, worse_motion
from nao_sil.report.runs import PAPER_EXPERIMENTS, experiment_key

VIDEO_DIR = "videos"  # sil/analysis/analysis.mk writes SIL_DIR/videos/


def video_links(sil_dir, key, pair, made=()):
    """Markdown lines linking the experiment's videos: the side-by-side one and one per run,
    each only if present and not older than its run's ticks.csv, or named in `made` (the
    videos that the make running this report is making now, from these runs)."""
    want = [("without | with the CPG", "%s_side_by_side.mp4" % key,
             [pair[c][1] for c in (False, True) if c in pair])]
    want += [("%s CPG" % ("with" if c else "without"), "%s.mp4" % pair[c][0], [pair[c][1]])
             for c in (False, True) if c in pair]
    links, stale = [], []
    for label, name, run_dirs in want:
        path = os.path.join(sil_dir, VIDEO_DIR, name)
        if name in made:
            links.append("[%s](%s/%s)" % (label, VIDEO_DIR, name))
            continue
        if not os.path.isfile(path):
            continue
        newest = max(os.path.getmtime(layout.in_run(d, layout.TICKS_CSV)) for d in run_dirs)
        if os.path.getmtime(path) < newest:
            stale.append("`%s/%s`" % (VIDEO_DIR, name))
        else:
            links.append("[%s](%s/%s)" % (label, VIDEO_DIR, name))
    if not links and not stale:
        return []
    line = "Videos (MP4: captions with the time and events, the push as a red arrow): %s." % (
        ", ".join(links) if links else "none up to date")
    if stale:
        line += " Older than their run, not linked: %s (`make sil-videos`)." % ", ".join(stale)
    return [line, ""]


def rtf(m):
    v = m["real_time_factor"]
    return fmt(v, "x", 1) if isinstance(v, float) else fmt(v)


ROWS = (
    ("plant (docs/model.md)", lambda m: m.get("plant") or "?"),
    ("outcome", lambda m: outcome(m)),
    ("fell (time)", lambda m: fmt(m["fell"]) + ("" if m["fell_time_s"] is None else " (%.2f s)" % m["fell_time_s"])),
    ("swing-foot touchdown (time)", lambda m: "n/a (double support)" if m["swing_foot"] is None else
     fmt(m["swing_foot_touchdown"]) + ("" if m["swing_foot_touchdown_time_s"] is None
                                        else " (%.2f s)" % m["swing_foot_touchdown_time_s"])),
    ("push", lambda m: "%s N, %.2f-%.2f s" % (
        "(" + ", ".join("%.1f" % f for f in m["push_force_peak_n"]) + ")", m["push_start_s"], m["push_end_s"])),
    ("pitch rel. min / max (rad)", lambda m: "%.4f / %.4f" % (m["pitch_rel_min_rad"], m["pitch_rel_max_rad"])),
    ("roll rel. min / max (rad)", lambda m: "%.4f / %.4f" % (m["roll_rel_min_rad"], m["roll_rel_max_rad"])),
    ("lean with the push (rad)", lambda m: "%.4f at %.2f s" % (m["forward_lean_rad"], m["forward_lean_time_s"])),
    ("backward swing (rad)", lambda m: "%.4f at %.2f s" % (m["backward_swing_mag_rad"], m["backward_swing_time_s"])),
    ("settle time after push (s)", lambda m: fmt(m["settle_time_s"], "", 2)),
    ("ZMP x min / max (mm)", lambda m: "%.1f / %.1f" % (m["zmp_x_min_m"] * 1e3, m["zmp_x_max_m"] * 1e3)),
    ("ZMP y min / max (mm)", lambda m: "%.1f / %.1f" % (m["zmp_y_min_m"] * 1e3, m["zmp_y_max_m"] * 1e3)),
    ("CPG output peak x / y", lambda m: "%.3f / %.3f" % (m["cpg_peak_x"], m["cpg_peak_y"])),
    ("eq. 13 contact force peak x / y (N)", lambda m: "%.2f / %.2f" % (m["contact_force_peak_x_n"], m["contact_force_peak_y_n"])),
    ("fed to the CPG: peak x / y (N, dead zone + saturation)", lambda m: "%.2f / %.2f" % (
        m["feed_force_peak_x_n"], m["feed_force_peak_y_n"])),
    ("controller error ticks", lambda m: str(m["status_error_ticks"])),
    ("ticks missed in lockstep", lambda m: fmt(m["ticks_missed"])),
    ("real-time factor", rtf),
)


def narrative(m):
    """One sentence on what the run did, from its metrics."""
    parts = []
    if m["fell"]:
        parts.append("fell" + (" " + m["fall_direction"] if m.get("fall_direction") else "") +
                     ("" if m["fell_time_s"] is None else " at %.2f s" % m["fell_time_s"]))
    else:
        parts.append("leaned %.3f rad with the push (at %.2f s)" % (m["forward_lean_rad"],
                                                                    m["forward_lean_time_s"]))
        if m["backward_swing_mag_rad"] > 0.0:
            parts.append("swung back %.3f rad against it (at %.2f s)" % (
                m["backward_swing_mag_rad"], m["backward_swing_time_s"]))
        else:
            parts.append("never swung back against it")
        if m["swing_foot_touchdown"]:
            parts.append("put the %s foot down%s" % (
                m["swing_foot"], "" if m["swing_foot_touchdown_time_s"] is None
                else " at %.2f s" % m["swing_foot_touchdown_time_s"]))
        parts.append("settled %s" % ("%.2f s after the push" % m["settle_time_s"]
                                     if m["settle_time_s"] is not None
                                     else "never (not within %.2f rad by the end of the log)"
                                     % m["settle_tol_rad"]))
    peak = m["cpg_peak_%s" % m["push_axis"]]
    cpg = (", CPG output peak %.2f" % peak) if m["cpg"] else ""
    return "%s CPG: %s%s." % ("With the" if m["cpg"] else "Without the", ", ".join(parts), cpg)


def push_text(m):
    f = m["push_force_peak_n"]
    return "(%s) N%s from %.2f s for %.2f s, %s support" % (
        ", ".join("%g" % round(v, 3) for v in f),
        " at site `%s`" % m["push_site"] if m.get("push_site") else "",
        m["push_start_s"], m["push_end_s"] - m["push_start_s"], m["support"] or "?")


def fmt_timing(t):
    """The bench's wall-time split, e.g. 'loop 0.698 s: physics 0.306, lcm 0.291, ...'."""
    if not isinstance(t, dict):
        return "-" if t is None else json.dumps(t, sort_keys=True)
    parts = ["%s %.3f" % (k, v) for k, v in sorted(t.items())
             if k != "loop" and isinstance(v, (int, float)) and not isinstance(v, bool)]
    loop = t.get("loop")
    head = "loop %.3f s: " % loop if isinstance(loop, (int, float)) else ""
    return head + ", ".join(parts)


def md_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        lines.append("| " + " | ".join(str(c).replace("|", "/") for c in r) + " |")
    return "\n".join(lines)


CPG_PARAMS_H = os.path.join(layout.ROOT, "firmware", "cpg_params.h")


def shipped_cpg_section(paper, extra):
    """Markdown lines: which CPG parameters the firmware ships, and the bench's evidence
    (each paper/extra experiment run with the published vector and with the PSO optimum,
    `extra/*_pso_*` runs, side by side)."""
    try:
        with open(CPG_PARAMS_H) as f:
            hdr = f.read()
    except OSError as e:
        raise runfolder.InputError("%s: cannot read (%s)" % (CPG_PARAMS_H, e.strerror))
    m = re.search(r"#define\s+CPG_PARAMS_DESIGNED_IS_PSO\s+(\d)", hdr)
    if not m:
        raise runfolder.InputError("%s: no CPG_PARAMS_DESIGNED_IS_PSO line" % CPG_PARAMS_H)
    is_pso = m.group(1) == "1"
    L = ["## CPG parameters: which the firmware ships", ""]
    rows = []
    for key in sorted(extra):
        if not key.endswith("_pso"):
            continue
        base = key[:-len("_pso")]
        ref_pair = paper.get(base) or extra.get(base)
        pso_yes = extra[key].get(True)
        if not ref_pair or True not in ref_pair or pso_yes is None:
            continue
        pub = ref_pair[True][3]
        pso = pso_yes[3]
        rows.append((base, outcome(pub), outcome(pso)) + swing_settle_cells(pub, pso))
    same = all(r[1] == r[2] for r in rows)
    L.append("The firmware ships the %s (`firmware/cpg_params.h`, `CPG_PARAMS_DESIGNED_IS_PSO = %s`; "
             "`make params PARAMS_DESIGNED=pso` switches). Why: the PSO optimum's pulse is the same "
             "curve once normalised, ending earlier on the slope limit with less gain per newton "
             "(`docs/pso.md`), and in this bench %s, so the vector the paper's gains and dead zone "
             "were tuned with is kept." % (
                 "PSO optimum" if is_pso else "paper's published parameters (Table 1)", m.group(1),
                 ("the outcomes are the same with either in all %d experiments below" % len(rows))
                 if rows and same else
                 ("**the outcomes differ** (table below): revisit the choice" if rows else
                  "no run compares them yet")))
    L.append("")
    if rows:
        L.append(md_table(("experiment (with CPG)", "published parameters", "PSO optimum",
                           "backward swing published / PSO (rad)", "settle published / PSO (s)"), rows))
    else:
        L.append("No `extra/*_pso_*` runs present: run `make sil` to compare the two vectors.")
    L.append("")
    return L


PLANT_MAP_FIGURE = "docs/figures/plant_map.png"


def plant_section(sil_dir):
    """Which plant judges which claim, with the baseline map (sil/analysis/nao_sil/tools/plant_map.py)."""
    root = layout.ROOT
    L = ["## The plants", "",
         "No plant built from public facts shows both of the paper's baselines (no CPG): the "
         "reference simulator's servo law (Webots position control with the Nao.proto numbers) "
         "holds the 15 N double-support push and swings back as the paper's robot does, but "
         "never puts the lifted foot down in single support; the servo from NAO motor data "
         "puts the foot down but falls at 15 N. Each claim is therefore judged on the plant "
         "that shows its own baseline: double support on the `webots` plant (the bench's "
         "default), single support on the `motor` plant; the extra runs `ds_push_x_motor` and "
         "`ss_left_push_y_webots` show each paper experiment on the other plant. How the map "
         "was made and the criteria: `docs/calibration.md`.", ""]
    if os.path.isfile(os.path.join(root, PLANT_MAP_FIGURE)):
        L += ["![baseline map](%s)" % os.path.relpath(os.path.join(root, PLANT_MAP_FIGURE),
                                                      os.path.abspath(sil_dir)), ""]
    return L




def paper_table(paper):
    """The four paper runs side by side: one column a run, one row a metric (ROWS)."""
    cols = []
    for key in PAPER_EXPERIMENTS:
        for cpg in (False, True):
            cols.append(paper[key][cpg])
    return md_table(["metric"] + ["%s<br>%s CPG<br>`%s`" % (experiment_key(c[0], c[3]["scenario"]),
                                                            "with" if c[3]["cpg"] else "without", c[0])
                                  for c in cols],
                    [[label] + [fn(c[3]) for c in cols] for label, fn in ROWS])


def extra_table(extra):
    """The extra pushes' rows, and how many pairs the CPG made worse: (rows, worse in
    outcome, worse in motion, pairs)."""
    rows = []
    n_worse = 0
    n_worse_motion = 0
    n_pairs = 0
    for key in sorted(extra):
        pair = extra[key]
        no = pair.get(False, (None, None, None, None))[3]
        yes = pair.get(True, (None, None, None, None))[3]
        ref = no or yes
        push = "(%s) N at %.2f s for %.2f s" % (", ".join("%.1f" % f for f in ref["push_force_peak_n"]),
                                                 ref["push_start_s"], ref["push_end_s"] - ref["push_start_s"])
        if no is not None and yes is not None:
            n_pairs += 1
            w = worse(no, yes)
            n_worse += int(w)
            wm = worse_motion(no, yes)
            n_worse_motion += int(bool(wm))
            wtxt = "**yes**" if w else ("motion: " + wm if wm else "no")
        else:
            wtxt = "unpaired"
        rows.append((key, ref["support"] or "?", ref.get("plant") or "?", push,
                     outcome(no) if no else "-", outcome(yes) if yes else "-")
                    + swing_settle_cells(no, yes) + (wtxt,))
    return rows, n_worse, n_worse_motion, n_pairs


def bench_table(paper, extra):
    """The bench's side of every run: lockstep, sequence gaps, speed and the wall-time split."""
    rows = []
    for key, pair in [(k, paper[k]) for k in PAPER_EXPERIMENTS] + [("extra/" + k, extra[k]) for k in sorted(extra)]:
        for cpg in sorted(pair):
            name, d, ticks, m = pair[cpg]
            rows.append((name, "yes" if cpg else "no", "%.2f s" % (m["t_end_s"] + m["dt_s"]),
                         fmt(m["ticks_missed"]), fmt(m["lockstep_errors"]), str(m["seq_gaps"]),
                         rtf(m),
                         fmt_timing(m["timing"])))
    return md_table(("run", "CPG", "simulated", "ticks missed", "lockstep errors", "seq gaps",
                     "real-time factor", "wall time (s)"), rows)
