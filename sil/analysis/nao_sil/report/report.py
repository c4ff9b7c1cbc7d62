#!/usr/bin/python3
"""The SIL report: build/sil/report.md and build/sil/figures/.

usage: report.py --sil-dir build/sil [--model models/scene.xml --render PATH/render]
                 [--no-render] [--no-plots] [--claims] [--jobs N] [--videos-made NAME.mp4 ...]

Reads every run folder under SIL_DIR (the paper runs) and SIL_DIR/extra (any further
pushes): each holds ticks.csv, run.json and, for the snapshot strips, qpos.csv. For
each run it (re)computes metrics.json (sil/analysis/nao_sil/report/metrics.py), draws the paper-style
panels, renders a snapshot strip with the offscreen renderer, and writes one report.

Runs are paired by experiment: the scenario name from run.json (or the folder name),
with a trailing CPG marker (_cpg, _nocpg, _no_cpg, _with_cpg, _without_cpg, _cpg_on,
_cpg_off, _baseline) removed; the CPG flag itself always comes from run.json. The paper's
experiments are ds_push_x and ss_left_push_y; both must be present with and without the
CPG.

Also writes SIL_DIR/claims.json (each claim, whether it holds, its numbers).

Figures are drawn per experiment pair in parallel (--jobs, default: every core; a fork-based
multiprocessing pool) and only for pairs whose inputs changed: SIL_DIR/figures.inputs.json
records a digest of each pair's ticks.csv, qpos.csv, run.json (without its wall-clock
figures), the report's code, the renderer and the model; a pair with the same digest keeps
its figures.

Exit status: 0 report written; 2 an input is missing or corrupt, or the bench reported a
lockstep fault (nothing is written); 1 with --claims when a claim does not hold (the
report is written first, so the reason can be read).
"""

import argparse
import hashlib
import json
import multiprocessing
import os
import re
import shutil
import subprocess
import sys

from nao_sil import layout, runfolder
from nao_sil.report import metrics as metrics_mod

plots = None  # sil/analysis/nao_sil/report/plots.py, imported on first use (matplotlib takes ~0.5 s)


def _plots():
    global plots
    if plots is None:
        from nao_sil.report import plots as mod
        plots = mod
    return plots

PAPER_EXPERIMENTS = ("ds_push_x", "ss_left_push_y")
CPG_SUFFIX = re.compile(r"[_-](no_?cpg|without_?cpg|with_?cpg|cpg_?off|cpg_?on|cpg|baseline)$",
                        re.IGNORECASE)
SKIP_DIRS = ("figures", "extra", "report", "gen", "obj")
STRIP_W, STRIP_H = 240, 320
STRIP_FRAMES = 5
# The strips' shadow map (the model's is 4096): a quarter of the shadow pass's area, the
# same picture to the eye at 240 x 320 (under 0.1 % of the pixels differ by more than 5 %)
STRIP_SHADOW_PX = 1024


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
    metrics_mod.write_metrics(m, os.path.join(run_dir, "metrics.json"))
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
        if os.path.exists(os.path.join(p, "run.json")) or os.path.exists(os.path.join(p, "ticks.csv")):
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


# ---------------------------------------------------------------- claims

def _fmt(v, unit="", digits=3):
    if v is None:
        return "never"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return ("%." + str(digits) + "f%s") % (v, unit)
    return "%s%s" % (v, unit)


def _rtf(m):
    v = m["real_time_factor"]
    return _fmt(v, "x", 1) if isinstance(v, float) else _fmt(v)


def swing_settle_cells(a, b):
    """Table cells 'backward swing a / b (rad)' and 'settle a / b (s)'; a or b may be None.
    The backward swing is its size (backward_swing_mag_rad, >= 0), as in the sweep's summary."""
    return ("%.4f / %.4f" % (a["backward_swing_mag_rad"] if a is not None else float("nan"),
                             b["backward_swing_mag_rad"] if b is not None else float("nan")),
            "%s / %s" % (_fmt(a["settle_time_s"], "", 2) if a is not None else "-",
                         _fmt(b["settle_time_s"], "", 2) if b is not None else "-"))


def outcome(m):
    """'stayed up', or the fall and the swing-foot touchdown in time order."""
    events = []
    if m["fell"]:
        t = m["fell_time_s"]
        events.append((t if t is not None else float("inf"),
                       "fell" + ("" if t is None else " at %.2f s" % t)))
    if m["swing_foot_touchdown"]:
        t = m["swing_foot_touchdown_time_s"]
        events.append((t if t is not None else float("inf"),
                       "%s foot down" % (m["swing_foot"] or "swing") +
                       ("" if t is None else " at %.2f s" % t)))
    return ", ".join(e[1] for e in sorted(events)) if events else "stayed up"


# The calibration criteria of the default plant (docs/calibration.md §0, written before any
# controller run on it was judged): the paper's baseline angles and the 30 % band around them.
CAL_DS_LEAN_RAD = 0.10
CAL_DS_SWING_RAD = 0.13
CAL_TOL = 0.30


def calibration(no_ds, no_ss):
    """The baselines (runs without the CPG) against the written criteria."""
    lean, swing = no_ds["forward_lean_rad"] or 0.0, no_ds["backward_swing_mag_rad"] or 0.0
    ok = (not no_ds["fell"] and abs(lean - CAL_DS_LEAN_RAD) <= CAL_TOL * CAL_DS_LEAN_RAD and
          abs(swing - CAL_DS_SWING_RAD) <= CAL_TOL * CAL_DS_SWING_RAD and
          no_ds["settle_time_s"] is not None)
    foot = no_ss["swing_foot"] or "swing"
    return [("calibration: the double-support baseline leans and swings back within 30 % of "
             "+0.10 / -0.13 rad, then settles", ok,
             "lean %+.3f rad, swing %+.3f rad, %s, settles %s" % (
                 lean, -swing, outcome(no_ds), _fmt(no_ds["settle_time_s"], " s", 2))),
            ("calibration: the single-support baseline puts the %s foot down and does not fall" % foot,
             bool(no_ss["swing_foot_touchdown"]) and not no_ss["fell"], outcome(no_ss))]


def claims_ds(no, yes):
    """Double-support claims; no/yes are the metrics without/with the CPG."""
    out = []
    out.append(("double support: the robot stays up in both runs",
                not no["fell"] and not yes["fell"],
                "without CPG: %s; with CPG: %s" % (outcome(no), outcome(yes))))
    b0, b1 = no["backward_swing_mag_rad"], yes["backward_swing_mag_rad"]
    # Vacuous cases do not count: a baseline without a swing back has nothing to halve,
    # and the angles of a CPG run that fell say nothing about its swing.
    ok = b0 > 0.0 and b1 <= 0.5 * b0 and not yes["fell"]
    why = ""
    if b0 <= 0.0:
        why = "; the baseline never swung back against the push"
    elif yes["fell"]:
        why = "; the CPG run fell"
    out.append(("double support: with the CPG the backward swing is at most half of that "
                "without", ok,
                "backward swing %.4f rad with CPG vs %.4f rad without (ratio %s, limit 0.5)%s"
                % (b1, b0, "n/a" if b0 == 0 else "%.2f" % (b1 / b0), why)))
    s0, s1 = no["settle_time_s"], yes["settle_time_s"]
    sooner = s1 is not None and (s0 is None or s1 < s0)
    out.append(("double support: with the CPG the body angle settles sooner", sooner,
                "settle time (within %.2f rad of pre-push) %s with CPG vs %s without"
                % (no["settle_tol_rad"], _fmt(s1, " s", 2), _fmt(s0, " s", 2))))
    return out


def claims_ss(no, yes):
    foot = no["swing_foot"] or "swing"
    out = []
    out.append(("single support: without the CPG the %s foot touches down" % foot,
                bool(no["swing_foot_touchdown"]), "without CPG: %s" % outcome(no)))
    out.append(("single support: with the CPG the %s foot never touches down" % foot,
                not yes["swing_foot_touchdown"], "with CPG: %s" % outcome(yes)))
    out.append(("single support: with the CPG the robot stays up", not yes["fell"],
                "with CPG: %s" % outcome(yes)))
    return out


def worse(no, yes):
    """The CPG made the outcome worse: a fall or touchdown where the baseline had none."""
    return bool((yes["fell"] and not no["fell"]) or
                (yes["swing_foot_touchdown"] and not no["swing_foot_touchdown"]))


# A swing or settle difference below these is not counted (a few ticks, a few mrad).
WORSE_SWING_TOL_RAD = 0.005
WORSE_SETTLE_TOL_S = 0.10


def worse_motion(no, yes):
    """With the same outcome (both up, the same touchdown state), the CPG swung back
    further or settled later (beyond the
    tolerances above); a run that never settles counts as settling at infinity. Returns a
    short reason, or "" when not worse."""
    if (yes["fell"] or no["fell"] or
            bool(yes["swing_foot_touchdown"]) != bool(no["swing_foot_touchdown"])):
        return ""  # a different outcome (worse() or better) or a fall: nothing to compare
    why = []
    b0, b1 = no["backward_swing_mag_rad"] or 0.0, yes["backward_swing_mag_rad"] or 0.0
    if b1 > b0 + WORSE_SWING_TOL_RAD:
        why.append("swing %.3f > %.3f rad" % (b1, b0))
    s0, s1 = no["settle_time_s"], yes["settle_time_s"]
    s0 = float("inf") if s0 is None else s0
    s1 = float("inf") if s1 is None else s1
    if s1 > s0 + WORSE_SETTLE_TOL_S:
        why.append("settle %s > %s s" % (_fmt(None if s1 == float("inf") else s1, "", 2),
                                         _fmt(None if s0 == float("inf") else s0, "", 2)))
    return ", ".join(why)


# ---------------------------------------------------------------- rendering

def strip_times(m, n=STRIP_FRAMES):
    """n instants in time order, from the push start to the end of the story: for a run
    that stays up, the most lean with the push, the most against it, the touchdown if
    any and the end of the log (or 1 s after the body settled); for a fall, the
    fall and 0.5 s after it, with the instants before it evenly spaced."""
    t_end = m["t_end_s"]
    t0 = m["push_start_s"]
    if m["fell"] and m["fell_time_s"] is not None:
        t_last = min(t_end, m["fell_time_s"] + 0.5)
        keys = [t0, m["fell_time_s"], t_last]
    else:
        t_last = t_end
        if m["settle_time_s"] is not None:
            t_last = min(t_end, m["push_end_s"] + m["settle_time_s"] + 1.0)
        keys = [t0, m["forward_lean_time_s"], m["backward_swing_time_s"], t_last]
        if m["swing_foot_touchdown"] and m["swing_foot_touchdown_time_s"] is not None:
            keys.append(m["swing_foot_touchdown_time_s"])
    times = sorted({round(min(max(t, t0), t_last), 2) for t in keys})
    # drop instants closer than 0.1 s to a neighbour, then fill the widest gaps
    kept = [times[0]]
    for t in times[1:]:
        if t - kept[-1] >= 0.1:
            kept.append(t)
    while len(kept) > n:
        gaps = [kept[i + 1] - kept[i - 1] for i in range(1, len(kept) - 1)]
        del kept[1 + gaps.index(min(gaps))]
    while len(kept) < n:
        gaps = [kept[i + 1] - kept[i] for i in range(len(kept) - 1)]
        if not gaps or max(gaps) < 0.02:
            break
        i = gaps.index(max(gaps))
        kept.insert(i + 1, round(0.5 * (kept[i] + kept[i + 1]), 2))
    return kept


# The events a snapshot tile can be named by (strip_events); every caption
# "(5) 10.00 s NAME" fits a STRIP_W frame (the renderer refuses one that would be cut;
# test_report checks each): "peak lean" is the largest lean with the push, "swing back" the
# largest against it.
STRIP_EVENT_NAMES = ("push start", "push on", "fall", "fall + 0.5 s", "falling", "on the floor",
                     "touchdown", "peak lean", "swing back", "settled + 1 s", "end of log",
                     "not settled")


def strip_events(m, n=STRIP_FRAMES):
    """strip_times() with the event each instant shows: [(t, name)]. An instant that only
    fills a gap says whether the push is on or the robot is falling or down, else ""."""
    t0, t_end = m["push_start_s"], m["t_end_s"]
    named = [(t0, "push start")]
    if m["fell"] and m["fell_time_s"] is not None:
        t_last = min(t_end, m["fell_time_s"] + 0.5)
        named += [(m["fell_time_s"], "fall"), (t_last, "fall + 0.5 s")]
    else:
        if m["swing_foot_touchdown"] and m["swing_foot_touchdown_time_s"] is not None:
            named.append((m["swing_foot_touchdown_time_s"], "touchdown"))
        named += [(m["forward_lean_time_s"], "peak lean"),
                  (m["backward_swing_time_s"], "swing back")]
        if m["settle_time_s"] is not None:
            t_last = min(t_end, m["push_end_s"] + m["settle_time_s"] + 1.0)
            named.append((t_last, "settled + 1 s" if t_last < t_end else "end of log"))
        else:
            named.append((t_end, "not settled"))
    out = []
    for t in strip_times(m, n):
        name = next((nm for tk, nm in named if abs(round(tk, 2) - t) < 1e-6), "")
        if not name and m["push_start_s"] <= t < m["push_end_s"]:
            name = "push on"
        elif not name and m["fell"] and m["fell_time_s"] is not None:
            name = "falling" if t < m["fell_time_s"] else "on the floor"
        out.append((t, name))
    return out


def strip_options(model, run_dir, m, out_png, ticks=None):
    """The renderer's options (without the program) for the snapshot strip of one run."""
    events = strip_events(m)
    times = [t for t, _ in events]
    az = 90.0 if m["push_axis"] == "x" else 180.0
    labels = ";".join("(%d) %.2f s %s" % (i + 1, t, name) for i, (t, name) in enumerate(events))
    cmd = ["--model", model, "--qpos", os.path.join(run_dir, "qpos.csv"),
           "--times", ",".join("%.3f" % t for t in times), "--labels", labels,
           "--width", str(STRIP_W), "--height", str(STRIP_H), "--azimuth", str(az),
           "--elevation", "-6", "--distance", "1.6" if m["fell"] else "1.25",
           "--shadow-px", str(STRIP_SHADOW_PX), "--out", out_png]
    if ticks is not None:
        # look at the pre-push CoM; for a fall, 0.2 m further along the push, where the
        # robot lands, so that it stays in the frame
        import numpy as np
        i = min(int(np.searchsorted(ticks["t_s"], m["push_start_s"])), ticks["t_s"].size - 1)
        c = [float(ticks["com_%s_m" % a][i]) for a in "xyz"]
        if m["fell"]:
            c[0] += 0.2 * m["push_direction"][0]
            c[1] += 0.2 * m["push_direction"][1]
            c[2] *= 0.7
        cmd += ["--lookat", "%.4f,%.4f,%.4f" % tuple(c)]
    if m.get("push_site"):
        cmd += ["--push-site", m["push_site"], "--push", "%.4f,%.4f,%.4f,%.4f,%.4f" % (
            m["push_start_s"], m["push_end_s"], m["push_force_peak_n"][0],
            m["push_force_peak_n"][1], m["push_force_peak_n"][2])]
    if not os.path.isfile(os.path.join(run_dir, "qpos.csv")):
        raise runfolder.InputError("%s: missing (no such file)" % os.path.join(run_dir, "qpos.csv"))
    return cmd


def render_strip(render_bin, model, run_dir, m, out_png, ticks=None, compress=True):
    """The snapshot strip as a PNG; compress=False leaves the renderer's uncompressed PNG
    (for a strip that is only read back into the snapshots figure)."""
    raw = out_png + ".raw.png"
    cmd = [render_bin] + strip_options(model, run_dir, m, raw if compress else out_png, ticks)
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    if r.returncode != 0:
        raise runfolder.InputError("snapshot strip for %s failed: %s" % (run_dir, r.stderr.strip()))
    if compress:
        compress_png(raw, out_png)
        os.remove(raw)


def render_strips(render_bin, jobs, batch_dir, n_batches):
    """Render many strips [(options, run_dir)] with n_batches renderer processes at once
    (render --batch: one GL context, so Mesa compiles its shaders once per process rather
    than once per strip, which was most of a strip's cost)."""
    n = max(1, min(n_batches, len(jobs)))
    procs = []
    for k in range(n):
        part = jobs[k::n]
        path = os.path.join(batch_dir, ".strips.%d.tsv" % k)
        for opts, run_dir in part:
            if any("\t" in o or "\n" in o for o in opts):
                raise runfolder.InputError("%s: a strip option holds a tab or a newline" % run_dir)
        runfolder.atomic_write_text(path, "".join("\t".join(opts) + "\n" for opts, _ in part))
        try:
            procs.append((path, subprocess.Popen([render_bin, "--batch", path], stdout=subprocess.PIPE,
                                                 stderr=subprocess.PIPE, universal_newlines=True)))
        except OSError as e:
            raise runfolder.InputError("cannot start %s: %s" % (render_bin, e.strerror))
    errors = []
    for path, p in procs:
        _, err = p.communicate()
        if p.returncode != 0:
            errors.append(err.strip() or "%s --batch %s: exit status %d" % (render_bin, path, p.returncode))
        os.remove(path)
    if errors:
        raise runfolder.InputError("snapshot strips failed: %s" % "; ".join(errors))


def compress_png(src, dst):
    """Re-save an (uncompressed) PNG compressed, through matplotlib's image IO."""
    import matplotlib.image as mpimg
    img = mpimg.imread(src)
    tmp = dst + ".tmp.png"
    mpimg.imsave(tmp, img)
    os.replace(tmp, dst)


def pair_snapshots(strip_no, strip_yes, title, out_png):
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt
    a, b = mpimg.imread(strip_no), mpimg.imread(strip_yes)
    h, w = a.shape[0], a.shape[1]
    fig, axes = plt.subplots(2, 1, figsize=(w / 100.0, 2 * h / 100.0 + 0.9))
    for ax, img, lab in ((axes[0], a, "without CPG"), (axes[1], b, "with CPG")):
        ax.imshow(img)
        ax.set_title(lab, fontsize=11, loc="left")
        ax.axis("off")
    fig.suptitle(title)
    fig.tight_layout()
    _plots()._savefig(fig, out_png)


# ---------------------------------------------------------------- videos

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
        newest = max(os.path.getmtime(os.path.join(d, "ticks.csv")) for d in run_dirs)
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


# ---------------------------------------------------------------- markdown

ROWS = (
    ("plant (docs/model.md)", lambda m: m.get("plant") or "?"),
    ("outcome", lambda m: outcome(m)),
    ("fell (time)", lambda m: _fmt(m["fell"]) + ("" if m["fell_time_s"] is None else " (%.2f s)" % m["fell_time_s"])),
    ("swing-foot touchdown (time)", lambda m: "n/a (double support)" if m["swing_foot"] is None else
     _fmt(m["swing_foot_touchdown"]) + ("" if m["swing_foot_touchdown_time_s"] is None
                                        else " (%.2f s)" % m["swing_foot_touchdown_time_s"])),
    ("push", lambda m: "%s N, %.2f-%.2f s" % (
        "(" + ", ".join("%.1f" % f for f in m["push_force_peak_n"]) + ")", m["push_start_s"], m["push_end_s"])),
    ("pitch rel. min / max (rad)", lambda m: "%.4f / %.4f" % (m["pitch_rel_min_rad"], m["pitch_rel_max_rad"])),
    ("roll rel. min / max (rad)", lambda m: "%.4f / %.4f" % (m["roll_rel_min_rad"], m["roll_rel_max_rad"])),
    ("lean with the push (rad)", lambda m: "%.4f at %.2f s" % (m["forward_lean_rad"], m["forward_lean_time_s"])),
    ("backward swing (rad)", lambda m: "%.4f at %.2f s" % (m["backward_swing_mag_rad"], m["backward_swing_time_s"])),
    ("settle time after push (s)", lambda m: _fmt(m["settle_time_s"], "", 2)),
    ("ZMP x min / max (mm)", lambda m: "%.1f / %.1f" % (m["zmp_x_min_m"] * 1e3, m["zmp_x_max_m"] * 1e3)),
    ("ZMP y min / max (mm)", lambda m: "%.1f / %.1f" % (m["zmp_y_min_m"] * 1e3, m["zmp_y_max_m"] * 1e3)),
    ("CPG output peak x / y", lambda m: "%.3f / %.3f" % (m["cpg_peak_x"], m["cpg_peak_y"])),
    ("eq. 13 contact force peak x / y (N)", lambda m: "%.2f / %.2f" % (m["contact_force_peak_x_n"], m["contact_force_peak_y_n"])),
    ("fed to the CPG: peak x / y (N, dead zone + saturation)", lambda m: "%.2f / %.2f" % (
        m["feed_force_peak_x_n"], m["feed_force_peak_y_n"])),
    ("controller error ticks", lambda m: str(m["status_error_ticks"])),
    ("ticks missed in lockstep", lambda m: _fmt(m["ticks_missed"])),
    ("real-time factor", _rtf),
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


# run.json fields that are wall-clock measurements or transport details: not figure inputs
_NOT_FIGURE_INPUTS = ("real_time_factor", "cpu_real_time_factor", "wall_time_s", "cpu_time_s",
                      "physics_us_per_tick", "transport_hops_us", "transport", "lcm_url",
                      "lcm_url_up", "nodes")
_FIG_JOBS = []  # callables run by the pool's forked workers (inherited, never pickled)


def _fig_job(i):
    return _FIG_JOBS[i]()


def _file_digest(h, path):
    try:
        with open(path, "rb") as f:
            for chunk in iter(lambda: f.read(1 << 20), b""):
                h.update(chunk)
    except OSError:
        h.update(b"<missing>")


def figure_inputs_digest(key, pair, model, render_bin, do_render, do_plots):
    """What a pair's figures depend on (see the module's docstring)."""
    h = hashlib.sha256()
    h.update(json.dumps([key, bool(do_render), bool(do_plots)]).encode())
    here = os.path.dirname(os.path.abspath(__file__))
    for f in ("report.py", "plots.py", "metrics.py", "runfolder.py"):
        _file_digest(h, os.path.join(here, f))
    if do_render:
        _file_digest(h, render_bin)
        mdir = os.path.dirname(os.path.abspath(model))
        for f in sorted(os.listdir(mdir)):
            if f.endswith(".xml") or f.endswith(".stl"):
                _file_digest(h, os.path.join(mdir, f))
    for cpg in sorted(pair):
        name, d = pair[cpg][0], pair[cpg][1]
        h.update(json.dumps([cpg, name]).encode())
        for f in ("ticks.csv", "qpos.csv"):
            _file_digest(h, os.path.join(d, f))
        try:
            with open(os.path.join(d, "run.json")) as f:
                run = json.load(f)
            for k in _NOT_FIGURE_INPUTS:
                run.pop(k, None)
            h.update(json.dumps(run, sort_keys=True).encode())
        except (OSError, ValueError):
            h.update(b"<no run.json>")
    return h.hexdigest()


def _fkey(k):
    return k if isinstance(k, str) else "%s:%d" % (k[0], int(k[1]))


def _unfkey(k):
    if ":" not in k:
        return k
    a, b = k.split(":")
    return (a, bool(int(b)))


def build(sil_dir, model, render_bin, do_render, do_plots=True, jobs=None, videos_made=()):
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
    if do_render and not os.path.isfile(model):
        raise runfolder.InputError("%s: missing (the model the snapshot strips render)" % model)

    fig_dir = os.path.join(sil_dir, "figures")
    inputs_path = os.path.join(sil_dir, "figures.inputs.json")  # the figure cache's digests
    tmp_dir = fig_dir + ".tmp"
    if os.path.isdir(tmp_dir):
        shutil.rmtree(tmp_dir)
    os.makedirs(tmp_dir)
    figs = {}

    def figures_for(key, pair):
        f = {}
        if not do_plots:
            return f
        for cpg, (name, d, ticks, m) in pair.items():
            png = "%s_panels.png" % name
            _plots().run_panels(ticks, m, "%s %s CPG (%s)" % (key, "with" if cpg else "without", name),
                             os.path.join(tmp_dir, png))
            f[("panels", cpg)] = png
            if do_render:
                # rendered before the pool (render_strips); a pair's strips go into its
                # snapshots figure and are then removed, an unpaired run's is kept
                spng = "%s_strip.png" % name
                if len(pair) != 2:
                    raw = os.path.join(tmp_dir, spng + ".raw.png")
                    compress_png(raw, os.path.join(tmp_dir, spng))
                    os.remove(raw)
                f[("strip", cpg)] = spng
        if len(pair) == 2:
            png = "%s_overlay.png" % key
            _plots().pair_overlay({c: (v[2], v[3]) for c, v in pair.items()},
                               "%s: without vs with CPG" % key, os.path.join(tmp_dir, png))
            f["overlay"] = png
            if do_render:
                png = "%s_snapshots.png" % key
                pair_snapshots(os.path.join(tmp_dir, f[("strip", False)]),
                               os.path.join(tmp_dir, f[("strip", True)]),
                               "%s: snapshots" % key, os.path.join(tmp_dir, png))
                f["snapshots"] = png
                # the two strips are in the snapshots figure: not written on their own
                for cpg in (False, True):
                    os.remove(os.path.join(tmp_dir, f.pop(("strip", cpg))))
        return f

    # Figures: a pair whose inputs did not change keeps its figures (copied from the previous
    # figures folder); the others are drawn over a pool of forked workers.
    try:
        with open(inputs_path) as fh:
            old_inputs = json.load(fh)
    except (OSError, ValueError):
        old_inputs = {}
    inputs, todo = {}, []
    pairs = [(key, key, paper[key]) for key in PAPER_EXPERIMENTS] + \
            [("extra/" + key, key, extra[key]) for key in sorted(extra)]
    for fk, key, pair in pairs:
        dg = figure_inputs_digest(fk, pair, model, render_bin, do_render, do_plots)
        old = old_inputs.get(fk)
        if old and old.get("digest") == dg and all(
                os.path.isfile(os.path.join(fig_dir, v)) for v in old["figures"].values()):
            for v in old["figures"].values():
                shutil.copy2(os.path.join(fig_dir, v), os.path.join(tmp_dir, v))
            figs[fk] = {_unfkey(k): v for k, v in old["figures"].items()}
        else:
            todo.append((fk, key, pair))
        inputs[fk] = {"digest": dg}
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(todo)))
    if do_render and do_plots and todo:
        strips = []
        for _, _, pair in todo:
            for cpg, (name, d, ticks, m) in sorted(pair.items()):
                png = os.path.join(tmp_dir, "%s_strip.png" % name)
                strips.append((strip_options(model, d, m, png + (".raw.png" if len(pair) != 2 else ""),
                                             ticks), d))
        render_strips(render_bin, strips, tmp_dir, jobs)
    del _FIG_JOBS[:]
    _FIG_JOBS.extend((lambda key=key, pair=pair: figures_for(key, pair)) for _, key, pair in todo)
    if jobs > 1:
        with multiprocessing.get_context("fork").Pool(jobs) as pool:
            results = pool.map(_fig_job, range(len(todo)), chunksize=1)
    else:
        results = [_fig_job(i) for i in range(len(todo))]
    for (fk, _, _), f in zip(todo, results):
        figs[fk] = f
    for fk in inputs:
        inputs[fk]["figures"] = {_fkey(k): v for k, v in figs[fk].items()}
    print("sil-report: figures of %d of %d run pairs redrawn (%d unchanged), %d worker(s)" % (
        len(todo), len(pairs), len(pairs) - len(todo), jobs if todo else 0))

    claims = (calibration(paper["ds_push_x"][False][3], paper["ss_left_push_y"][False][3]) +
              claims_ds(paper["ds_push_x"][False][3], paper["ds_push_x"][True][3]) +
              claims_ss(paper["ss_left_push_y"][False][3], paper["ss_left_push_y"][True][3]))
    extra_rows = []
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
        extra_rows.append((key, ref["support"] or "?", ref.get("plant") or "?", push,
                           outcome(no) if no else "-", outcome(yes) if yes else "-")
                          + swing_settle_cells(no, yes) + (wtxt,))
    if n_pairs:
        claims.append(("other pushes: the CPG never makes the outcome worse (a fall or touchdown "
                       "where the baseline had none)", n_worse == 0,
                       "%d of %d extra pairs worse with the CPG" % (n_worse, n_pairs)))
        claims.append(("other pushes: with the same outcome, the CPG never swings back further "
                       "(+%.3f rad) or settles later (+%.2f s)" % (WORSE_SWING_TOL_RAD, WORSE_SETTLE_TOL_S),
                       n_worse_motion == 0,
                       "%d of %d extra pairs worse in backward swing or settle time" % (n_worse_motion, n_pairs)))

    # ------------------------------------------------------------ markdown
    L = []
    L.append("# SIL report: the paper's push experiments")
    L.append("")
    L.append("Generated by `sil/analysis/nao_sil/report/report.py` (`make sil-report`) from the run folders in "
             "`%s/` (ticks.csv, run.json, qpos.csv); metrics definitions and how to read the "
             "figures: `docs/results.md`. Angles are relative to the pre-push posture (mean over "
             "the 0.5 s before the push) unless stated." % sil_dir)
    L.append("")
    L.append("## Claims")
    L.append("")
    L.append(md_table(("claim", "holds", "numbers"),
                      [(c, "**yes**" if ok else "**NO**", nums) for c, ok, nums in claims]))
    L.append("")
    L.extend(plant_section(sil_dir))
    L.extend(shipped_cpg_section(paper, extra))
    L.append("## The four paper runs side by side")
    L.append("")
    cols = []
    for key in PAPER_EXPERIMENTS:
        for cpg in (False, True):
            cols.append(paper[key][cpg])
    L.append(md_table(["metric"] + ["%s<br>%s CPG<br>`%s`" % (experiment_key(c[0], c[3]["scenario"]),
                                                              "with" if c[3]["cpg"] else "without", c[0])
                                    for c in cols],
                      [[label] + [fn(c[3]) for c in cols] for label, fn in ROWS]))
    L.append("")

    def fig_section(key, f, pair, level):
        L.append("%s %s" % (level, key))
        L.append("")
        for cpg in (False, True):
            if cpg in pair:
                L.append("- " + narrative(pair[cpg][3]))
        L.append("")
        if "overlay" in f:
            L.append("Without (grey) and with (blue) the CPG; push interval shaded; dotted: "
                     "swing-foot touchdown, dashed: fall.")
            L.append("")
            L.append("![%s overlay](figures/%s)" % (key, f["overlay"]))
            L.append("")
        L.extend(video_links(sil_dir, key, pair, videos_made))
        if "snapshots" in f:
            L.append("Snapshots (like the paper's Figures 5 and 8), in time order: the push "
                     "start, the most lean with the push, the most lean against it, a touchdown, "
                     "the end (1 s after settling, or the end of the log); for a fall: evenly "
                     "from the push to 0.5 s after the fall. Side view (+x to the right) for an "
                     "x push, front view (+y to the right) for a y push.")
            L.append("")
            L.append("![%s snapshots](figures/%s)" % (key, f["snapshots"]))
            L.append("")
        for cpg in (False, True):
            if ("panels", cpg) in f:
                L.append("%s CPG (`%s`), panels as in the paper's Figure %s:" % (
                    "With" if cpg else "Without", pair[cpg][0],
                    ("7" if cpg else "6") if pair[cpg][3]["push_axis"] == "x" else ("10" if cpg else "9")))
                L.append("")
                L.append("![%s %s CPG](figures/%s)" % (key, "with" if cpg else "without", f[("panels", cpg)]))
                L.append("")
            if ("strip", cpg) in f and "snapshots" not in f:
                L.append("![%s strip](figures/%s)" % (key, f[("strip", cpg)]))
                L.append("")

    L.append("## Double support: `ds_push_x`, %s" % push_text(paper["ds_push_x"][False][3]))
    L.append("")
    fig_section("ds_push_x", figs["ds_push_x"], paper["ds_push_x"], "###")
    L.append("## Single support: `ss_left_push_y`, %s" % push_text(paper["ss_left_push_y"][False][3]))
    L.append("")
    fig_section("ss_left_push_y", figs["ss_left_push_y"], paper["ss_left_push_y"], "###")

    L.append("## Extra runs (`%s/extra/`)" % sil_dir)
    L.append("")
    if extra_rows:
        L.append(md_table(("experiment", "support", "plant", "push", "without CPG", "with CPG",
                           "backward swing without / with (rad)", "settle without / with (s)",
                           "CPG worse?"), extra_rows))
        L.append("")
        for key in sorted(extra):
            fig_section(key, figs["extra/" + key], extra[key], "###")
    else:
        L.append("None present.")
        L.append("")

    L.append("## Bench")
    L.append("")
    bench_rows = []
    for key, pair in [(k, paper[k]) for k in PAPER_EXPERIMENTS] + [("extra/" + k, extra[k]) for k in sorted(extra)]:
        for cpg in sorted(pair):
            name, d, ticks, m = pair[cpg]
            bench_rows.append((name, "yes" if cpg else "no", "%.2f s" % (m["t_end_s"] + m["dt_s"]),
                               _fmt(m["ticks_missed"]), _fmt(m["lockstep_errors"]), str(m["seq_gaps"]),
                               _rtf(m),
                               fmt_timing(m["timing"])))
    L.append(md_table(("run", "CPG", "simulated", "ticks missed", "lockstep errors", "seq gaps",
                       "real-time factor", "wall time (s)"), bench_rows))
    L.append("")
    warns = []
    for pair in list(paper.values()) + list(extra.values()):
        for cpg in sorted(pair):
            for w in pair[cpg][3]["warnings"]:
                warns.append("- `%s`: %s" % (pair[cpg][0], w))
    if warns:
        L.append("## Warnings")
        L.append("")
        L.extend(warns)
        L.append("")
    if ignored:
        L.append("Folders in `%s/` that are not paper runs, not included: %s." % (
            sil_dir, ", ".join("`%s`" % n for n in ignored)))
        L.append("")
    if not do_plots:
        L.append("(Figures not drawn: `--no-plots`.)")
        L.append("")
    elif not do_render:
        L.append("(Snapshot strips not rendered: `--no-render`.)")
        L.append("")

    # ------------------------------------------------------------ commit outputs
    if os.path.isdir(fig_dir):
        shutil.rmtree(fig_dir)
    os.replace(tmp_dir, fig_dir)
    with open(inputs_path + ".tmp", "w") as fh:
        json.dump(inputs, fh, indent=1, sort_keys=True)
        fh.write("\n")
    os.replace(inputs_path + ".tmp", inputs_path)
    runfolder.atomic_write_text(os.path.join(sil_dir, "report.md"), "\n".join(L))
    runfolder.atomic_write_text(os.path.join(sil_dir, "claims.json"), json.dumps(
        {"generated_by": "sil/analysis/nao_sil/report/report.py",
         "claims": [{"claim": c, "holds": ok, "numbers": nums} for c, ok, nums in claims]},
        indent=2) + "\n")
    return claims


def main(argv=None):
    ap = argparse.ArgumentParser(description="SIL report (build/sil/report.md)")
    ap.add_argument("--sil-dir", default="build/sil")
    ap.add_argument("--model", default="models/scene.xml")
    ap.add_argument("--render", default="build/sil/report/render", help="the render program")
    ap.add_argument("--no-render", action="store_true", help="skip the snapshot strips")
    ap.add_argument("--no-plots", action="store_true",
                    help="no figures at all (implies --no-render; for tests of the tables)")
    ap.add_argument("--claims", action="store_true", help="exit 1 when a claim does not hold")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="figure workers (default: every core)")
    ap.add_argument("--videos-made", nargs="*", default=[], metavar="NAME.mp4",
                    help="videos (in SIL_DIR/videos/) that the caller is making from these runs "
                    "right now: linked without checking them (make sil)")
    ap.add_argument("--compress-png", nargs=2, metavar=("SRC", "DST"),
                    help="only recompress one rendered picture (make nao-picture)")
    a = ap.parse_args(argv)
    if a.compress_png:
        compress_png(*a.compress_png)
        return 0
    for v in a.videos_made:
        if os.path.basename(v) != v or not v.endswith(".mp4"):
            ap.error("--videos-made takes file names NAME.mp4, got '%s'" % v)
    try:
        claims = build(a.sil_dir, a.model, a.render, not (a.no_render or a.no_plots),
                       not a.no_plots, a.jobs, frozenset(a.videos_made))
    except runfolder.InputError as e:
        print("sil-report: %s" % e, file=sys.stderr)
        return 2
    failed = [c for c, ok, _ in claims if not ok]
    print("sil-report: wrote %s (%d of %d claims hold)" % (
        os.path.join(a.sil_dir, "report.md"), len(claims) - len(failed), len(claims)))
    for c, ok, nums in claims:
        print("  [%s] %s: %s" % ("ok" if ok else "FAIL", c, nums))
    if a.claims and failed:
        print("sil-report: CLAIMS=1: %d claim(s) do not hold" % len(failed), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
