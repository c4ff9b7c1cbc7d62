#!/usr/bin/python3
"""Plots of SIL runs, in the layout of the paper's Figures 6, 7, 9 and 10.

usage: plots.py RUN_DIR OUT_DIR          per-run panels -> OUT_DIR/<run>_panels.png
       (metrics.json is computed on the fly; report.py calls the functions directly)

run_panels(): three panels for the push axis (x for a push along x, y for one along y):
  (a) contact force of eq. 13, m g (ZMP - PoG) / h, before the dead zone and the
      saturation (N, black), the force fed to the CPG after them (N, orange), and the
      normalised CPG output (magenta, right axis);
  (b) the controller's ZMP (black), its PoG (red) and the band PoG +- dead-zone
      half-width of eq. 14 (green) -- while the ZMP stays inside the band no external
      force is detected;
  (c) torso angle about the axis that the push tips the robot around (pitch for an x
      push, roll for a y push), absolute, with the +-0.01 rad settle band around the
      pre-push posture.
  The push interval is shaded grey; a fall or swing-foot touchdown is marked. Every signal
  stops at a fall (after it the estimates mean nothing). Angle axes fit the runs that
  stayed up.
pair_overlay(): the same run with and without the CPG on shared axes, from 1.5 s before
  the push to 4.5 s after it: lean along the
  push (relative to pre-push), ZMP, CPG output, contact force, in single support the
  swing foot's normal force, and the modulator's command on the push axis (pelvis shift
  of eq. 11 in double support, support-hip offset of eq. 12 in single support). When the
  two runs are identical on every plotted signal (the CPG never acted), the figure says so
  and draws the with-CPG line dashed over the other.
"""

import os
import sys

from nao_sil import pyneeds
pyneeds.require("numpy", "matplotlib")
import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from nao_sil import layout, runfolder
from nao_sil.report import metrics as metrics_mod

DPI = 100
COL_NOCPG = "0.25"
COL_CPG = "tab:blue"
OVERLAY_BEFORE_S = 1.5   # the overlays show the push and what follows, not the stand-up
OVERLAY_AFTER_S = 4.5


def _shade(ax, m):
    ax.axvspan(m["push_start_s"], m["push_end_s"], color="0.85", zorder=0, lw=0)


def _events(ax, m):
    if m["fell"] and m.get("fell_time_s") is not None:
        ax.axvline(m["fell_time_s"], color="tab:red", ls="--", lw=1)
    t = m.get("swing_foot_touchdown_time_s")
    if m["swing_foot_touchdown"] and t is not None:
        ax.axvline(t, color="tab:orange", ls=":", lw=1.2)


def _angle_limits(ax, series, include=()):
    """Fit the y axis of an angle (or ZMP) plot to what matters. The angle of a fallen robot grows
    to ~1.5 rad and would flatten a standing run's swing to a line, so when some run in
    the plot stayed up, the axis fits the runs that stayed up (a fallen run's trace leaves
    the axis; its fall is marked by a dashed line); when all fell, it fits each up to its
    fall time. series: [(t, y, metrics)]."""
    standing = [sr for sr in series if not sr[2]["fell"]]
    lo = min(include) if include else np.inf
    hi = max(include) if include else -np.inf
    for t, y, m in (standing or series):
        cut = t.size
        if m["fell"] and m.get("fell_time_s") is not None:
            cut = int(np.searchsorted(t, m["fell_time_s"]))
        if cut > 0:
            lo, hi = min(lo, float(np.min(y[:cut]))), max(hi, float(np.max(y[:cut])))
    if np.isfinite(lo) and np.isfinite(hi):
        pad = max(0.15 * (hi - lo), 0.005)
        ax.set_ylim(lo - pad, hi + pad)


def until_fall(t, m):
    """Number of samples to plot: all, or up to and including the fall's tick."""
    if m["fell"] and m.get("fell_time_s") is not None:
        return int(np.searchsorted(t, m["fell_time_s"] + 1e-9))
    return t.size


def runs_identical(runs, cols):
    """The two runs {False: (ticks, m), True: (ticks, m)} agree exactly on every column in
    cols and on the fall: the CPG never changed anything the figure shows."""
    (t_no, m_no), (t_yes, m_yes) = runs[False], runs[True]
    return (m_no["fell"] == m_yes["fell"] and m_no.get("fell_time_s") == m_yes.get("fell_time_s")
            and all(c in t_no and c in t_yes and np.array_equal(t_no[c], t_yes[c]) for c in cols))


def lean_along_push(ticks, m):
    ux, uy = m["push_direction"]
    return (ux * (ticks["torso_pitch_rad"] - m["pre_push_pitch_rad"])
            - uy * (ticks["torso_roll_rad"] - m["pre_push_roll_rad"]))


def _savefig(fig, out_png):
    tmp = out_png + ".tmp.png"
    fig.savefig(tmp, dpi=DPI)
    plt.close(fig)
    os.replace(tmp, out_png)


def run_panels(ticks, m, title, out_png):
    ax_name = m["push_axis"]
    n = until_fall(ticks["t_s"], m)
    ticks = {k: v[:n] for k, v in ticks.items()}
    t = ticks["t_s"]
    fig, axes = plt.subplots(3, 1, figsize=(8, 8.5), sharex=True)
    fig.suptitle(title)

    a = axes[0]
    _shade(a, m)
    a.plot(t, ticks["fc_raw_%s_n" % ax_name], color="k", lw=1.2,
           label="eq. 13: m g (ZMP - PoG) / h")
    a.plot(t, ticks["fc_%s_n" % ax_name], color="tab:orange", lw=1.2, drawstyle="steps-post",
           label="fed to the CPG (dead zone, saturation)")
    a.set_ylabel("contact force %s (N)" % ax_name)
    a2 = a.twinx()
    a2.plot(t, ticks["cpg_%s" % ax_name], color="m", lw=1.4, label="CPG output")
    a2.set_ylabel("CPG output %s (y / free-pulse peak)" % ax_name, color="m")
    cpg = ticks["cpg_%s" % ax_name]
    lo = min(-1.1, float(np.min(cpg)) * 1.1) if cpg.size else -1.1
    hi = max(1.1, float(np.max(cpg)) * 1.1) if cpg.size else 1.1
    a2.set_ylim(lo, hi)
    h1, l1 = a.get_legend_handles_labels()
    h2, l2 = a2.get_legend_handles_labels()
    a.legend(h1 + h2, l1 + l2, loc="upper right", fontsize=8)
    a.set_title("(a) contact force and CPG output", fontsize=10, loc="left")
    if m["fell"] and m.get("fell_time_s") is not None:
        a.text(0.01, 0.04, "signals stop at the fall", transform=a.transAxes, fontsize=8,
               color="tab:red")
    _events(a, m)

    b = axes[1]
    _shade(b, m)
    zmp = ticks["zmp_%s_m" % ax_name] * 1e3
    pog = ticks["pog_%s_m" % ax_name] * 1e3
    dz = ticks["dz_%s_m" % ax_name] * 1e3
    b.fill_between(t, pog - dz, pog + dz, color="tab:green", alpha=0.3, lw=0,
                   label="PoG +- dead zone")
    b.plot(t, zmp, color="k", lw=1.2, label="ZMP")
    b.plot(t, pog, color="tab:red", lw=1.2, label="PoG")
    _angle_limits(b, [(t, zmp, m), (t, pog - dz, m), (t, pog + dz, m)])
    b.set_ylabel("%s (mm, ground frame)" % ax_name)
    b.legend(loc="upper right", fontsize=8)
    b.set_title("(b) ZMP, PoG and the limit of PoG", fontsize=10, loc="left")
    _events(b, m)

    c = axes[2]
    _shade(c, m)
    if ax_name == "x":
        ang, base, lab = ticks["torso_pitch_rad"], m["pre_push_pitch_rad"], "torso pitch (rad)"
    else:
        ang, base, lab = ticks["torso_roll_rad"], m["pre_push_roll_rad"], "torso roll (rad)"
    tol = m["settle_tol_rad"]
    c.axhspan(base - tol, base + tol, color="tab:blue", alpha=0.12, lw=0,
              label="pre-push +- %.2f rad" % tol)
    c.plot(t, ang, color="tab:blue", lw=1.4, label=lab)
    _angle_limits(c, [(t, ang, m)], include=(base - tol, base + tol))
    c.set_ylabel(lab)
    c.set_xlabel("time (s)")
    c.legend(loc="upper right", fontsize=8)
    c.set_title("(c) body angle", fontsize=10, loc="left")
    _events(c, m)

    fig.tight_layout()
    _savefig(fig, out_png)


def pair_overlay(runs, title, out_png):
    """runs: {False: (ticks, metrics), True: (ticks, metrics)} -- without / with CPG."""
    m0 = runs[False][1]
    ax_name = m0["push_axis"]
    single = m0.get("swing_foot") is not None
    # the modulator's command on the push axis: pelvis shift (double support, eq. 11) or
    # support-hip offset (single support, eq. 12)
    if single:
        cmd_col = "hip_dpitch_rad" if ax_name == "x" else "hip_droll_rad"
        cmd_label, cmd_scale = "support hip %s\noffset (rad)" % (
            "pitch" if ax_name == "x" else "roll"), 1.0
    else:
        cmd_col = "pelvis_d%s_m" % ax_name
        cmd_label, cmd_scale = "pelvis shift\n%s (mm)" % ax_name, 1e3
    have_cmd = all(cmd_col in v[0] for v in runs.values())
    cols = ["t_s", "torso_pitch_rad", "torso_roll_rad", "zmp_%s_m" % ax_name, "cpg_%s" % ax_name,
            "fc_raw_%s_n" % ax_name, "fc_%s_n" % ax_name] + ([cmd_col] if have_cmd else []) + \
        (["rfoot_fz_n" if m0["swing_foot"] == "right" else "lfoot_fz_n"] if single else [])
    identical = runs_identical(runs, cols)
    n = 4 + int(single) + int(have_cmd)
    fig, axes = plt.subplots(n, 1, figsize=(8, 2.1 * n + 0.6), sharex=True)
    fig.suptitle(title)
    for cpg, (ticks, m) in sorted(runs.items()):
        col = COL_CPG if cpg else COL_NOCPG
        lab = "with CPG" if cpg else "without CPG"
        ls = "--" if (identical and cpg) else "-"
        k = until_fall(ticks["t_s"], m)
        tk = {c: v[:k] for c, v in ticks.items()}
        t = tk["t_s"]
        axes[0].plot(t, lean_along_push(tk, m), color=col, lw=1.3, ls=ls, label=lab)
        axes[1].plot(t, tk["zmp_%s_m" % ax_name] * 1e3, color=col, lw=1.2, ls=ls, label=lab)
        axes[2].plot(t, tk["cpg_%s" % ax_name], color=col, lw=1.2, ls=ls, label=lab)
        axes[3].plot(t, tk["fc_raw_%s_n" % ax_name], color=col, lw=1.2, ls=ls, label=lab + ", eq. 13")
        axes[3].plot(t, tk["fc_%s_n" % ax_name], color=col, lw=0.9, ls=":",
                     drawstyle="steps-post", label=lab + ", fed to the CPG")
        if single:
            foot = m["swing_foot"]
            axes[4].plot(t, tk["rfoot_fz_n" if foot == "right" else "lfoot_fz_n"],
                         color=col, lw=1.2, ls=ls, label=lab)
        if have_cmd:
            axes[-1].plot(t, tk[cmd_col] * cmd_scale, color=col, lw=1.2, ls=ls, label=lab)
        for a in axes:
            if m["fell"] and m.get("fell_time_s") is not None:
                a.axvline(m["fell_time_s"], color=col, ls="--", lw=1)
            if m["swing_foot_touchdown"] and m.get("swing_foot_touchdown_time_s") is not None:
                a.axvline(m["swing_foot_touchdown_time_s"], color=col, ls=":", lw=1.2)
    if identical:
        axes[0].text(0.01, 0.06, "the two runs are identical on every signal shown (the CPG "
                     "never acted): the dashed line lies on the solid one",
                     transform=axes[0].transAxes, fontsize=8, color="tab:red")
    _angle_limits(axes[0], [(v[0]["t_s"], lean_along_push(v[0], v[1]), v[1])
                            for v in runs.values()], include=(-m0["settle_tol_rad"], m0["settle_tol_rad"]))
    _angle_limits(axes[1], [(v[0]["t_s"], v[0]["zmp_%s_m" % ax_name] * 1e3, v[1])
                            for v in runs.values()])
    for a in axes:
        _shade(a, m0)
        a.legend(loc="upper right", fontsize=7 if a is axes[3] else 8)
    tol = m0["settle_tol_rad"]
    axes[0].axhspan(-tol, tol, color="tab:green", alpha=0.15, lw=0)
    axes[0].set_ylabel("lean along push\n(rad, rel.)")
    axes[1].set_ylabel("ZMP %s (mm)" % ax_name)
    axes[2].set_ylabel("CPG output %s\n(y / free-pulse peak)" % ax_name)
    axes[3].set_ylabel("contact force\n%s (N)" % ax_name)
    if single:
        axes[4].set_ylabel("%s foot\nforce (N)" % m0["swing_foot"])
    if have_cmd:
        axes[-1].set_ylabel(cmd_label)
    axes[-1].set_xlabel("time (s)")
    t_end = max(v[1]["t_end_s"] for v in runs.values())
    falls = [v[1].get("fell_time_s") for v in runs.values() if v[1]["fell"]]
    if len(falls) == len(runs) and None not in falls:   # both fell: nothing to see after
        t_end = min(t_end, max(falls) + 0.5)
    axes[-1].set_xlim(max(0.0, m0["push_start_s"] - OVERLAY_BEFORE_S),
                      min(t_end, m0["push_end_s"] + OVERLAY_AFTER_S))
    fig.tight_layout()
    _savefig(fig, out_png)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print("usage: plots.py RUN_DIR OUT_DIR", file=sys.stderr)
        return 2
    run_dir, out_dir = argv
    try:
        tp, rp = layout.in_run(run_dir, layout.TICKS_CSV), layout.in_run(run_dir, layout.RUN_JSON)
        ticks = runfolder.read_ticks(tp)
        m = metrics_mod.compute(ticks, runfolder.read_run_json(rp), tp, rp)
    except runfolder.InputError as e:
        print("plots: %s" % e, file=sys.stderr)
        return 2
    os.makedirs(out_dir, exist_ok=True)
    name = os.path.basename(os.path.normpath(run_dir))
    run_panels(ticks, m, name, os.path.join(out_dir, "%s_panels.png" % name))
    return 0


if __name__ == "__main__":
    sys.exit(main())
