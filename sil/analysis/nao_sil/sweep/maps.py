"""A sweep's figures (docs/sil.md "Sweeps"): the polar push-recovery map of a threshold sweep;
the outcome and backward-swing-difference heat maps of a grid."""

import math
import os

from nao_sil.sweep.spec import label
from nao_sil.tools.figures import save


def _heat_axes(ax, xs, ys, ax_x, ax_y, title):
    """A heat map's ticks (scenario files by their names), axis labels and title."""
    ax.set_xticks(range(len(xs)))
    ax.set_xticklabels([os.path.basename(x)[:-4] if ax_x == "scenario" else x for x in xs],
                       rotation=45, fontsize=7)
    ax.set_yticks(range(len(ys)))
    ax.set_yticklabels(ys, fontsize=7)
    ax.set_xlabel(ax_x)
    ax.set_ylabel(ax_y or "")
    ax.set_title(title, fontsize=9)


STYLE = {"nocpg": ("tab:red", "without CPG"), "cpg": ("tab:blue", "with CPG")}
OUTCOME_CODE = {"up": 0, "touchdown": 1, "fell": 2}


def figures(out, sweep, points, trows, thr):
    """Every figure the sweep has data for, written into out; the paths written."""
    import matplotlib
    matplotlib.use("Agg")
    written = []
    axes = [k for k, v, _ in sweep.axes if len(v) > 1]
    if thr is not None and "push.direction_deg" in axes:
        written.append(push_map(out, sweep, points, trows, thr, axes))
    if thr is None and len(axes) >= 1:
        written += heat_maps(out, sweep, points, trows, axes)
    return written


def push_map(out, sweep, points, trows, thr, axes):
    """push_recovery_map.png: per group of the other axes, a polar plot of the largest
    survivable force against the push's direction, one line per controller."""
    import matplotlib.pyplot as plt
    import numpy as np
    others = [k for k in axes if k != "push.direction_deg"]
    groups = []
    for i, pt in enumerate(points):
        g = tuple(pt[k] for k in others)
        if g not in groups:
            groups.append(g)
    n = len(groups)
    fig, axs = plt.subplots(1, n, subplot_kw={"projection": "polar"}, figsize=(4.6 * n, 4.8),
                            squeeze=False)
    for ax, g in zip(axs[0], groups):
        idx = [i for i, pt in enumerate(points) if tuple(pt[k] for k in others) == g]
        idx.sort(key=lambda i: float(points[i]["push.direction_deg"]))
        sup = next((r["support"] for r in trows if r["point"] in idx), "?")
        for c in sweep.controllers:
            a = [math.radians(float(points[i]["push.direction_deg"])) for i in idx]
            f = [(thr[i, c]["survived_n"] or 0.0) if thr[i, c]["status"] != "failed run" else np.nan
                 for i in idx]
            col, lab = STYLE[c]
            wide = c == "nocpg"   # drawn first and wider, so that equal lines both show
            ax.plot(a + a[:1], f + f[:1], "-o", color=col, label=lab, ms=6 if wide else 3,
                    lw=3.5 if wide else 1.3, alpha=0.75 if wide else 1.0)
        ax.set_theta_zero_location("N")   # +x (forward) up
        ax.set_theta_direction(1)         # +y (left) to the left
        title = "%s support" % sup
        if others:
            title += "\n" + label(dict(zip(others, g)))
        ax.set_title(title, fontsize=9)
    axs[0][0].legend(loc="upper left", bbox_to_anchor=(-0.25, 1.12), fontsize=8)
    t = sweep.threshold
    fig.suptitle("Largest survivable push (N) against its direction (0 deg = +x forward, "
                 "90 deg = +y left); bisection to %g N" % t["resolution_n"], fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return save(fig, os.path.join(out, "push_recovery_map.png"), 110)


def heat_maps(out, sweep, points, trows, axes):
    """outcome_map.png (first axis against the second, the further axes at their first value)
    and, with both controllers, backward_swing_diff.png; the paths written."""
    ax_x = axes[0]
    ax_y = axes[1] if len(axes) > 1 else None
    xs = [v for k, v, _ in sweep.axes if k == ax_x][0]
    ys = [v for k, v, _ in sweep.axes if k == ax_y][0] if ax_y else [""]
    rest = [k for k in axes[2:]]
    sel = [r for r in trows if all(points[r["point"]][k] == [v for kk, v, _ in sweep.axes if kk == k][0][0]
                                   for k in rest)]
    grid = {}
    for r in sel:
        pt = points[r["point"]]
        grid[r["controller"], pt[ax_x], pt.get(ax_y, "")] = r
    frame = (xs, ys, ax_x, ax_y)
    written = [outcome_map(out, sweep, grid, frame, rest)]
    if set(sweep.controllers) == {"cpg", "nocpg"}:
        written.append(swing_diff_map(out, grid, frame))
    return written


def outcome_map(out, sweep, grid, frame, rest):
    """outcome_map.png: up, touchdown or fell per cell, one panel per controller."""
    import matplotlib
    import matplotlib.pyplot as plt
    import numpy as np
    xs, ys, ax_x, ax_y = frame
    code = OUTCOME_CODE
    ctls = list(sweep.controllers)
    fig, axs = plt.subplots(1, len(ctls), figsize=(4.2 * len(ctls) + 1, 3.6), squeeze=False)
    cmap = matplotlib.colors.ListedColormap(["tab:green", "tab:orange", "tab:red"])
    for ax, c in zip(axs[0], ctls):
        z = np.full((len(ys), len(xs)), np.nan)
        for yi, yv in enumerate(ys):
            for xi, xv in enumerate(xs):
                r = grid.get((c, xv, yv))
                if r:
                    z[yi, xi] = code[r["outcome"]]
        ax.imshow(z, cmap=cmap, vmin=0, vmax=2, origin="lower", aspect="auto")
        _heat_axes(ax, xs, ys, ax_x, ax_y, STYLE[c][1])
    from matplotlib.patches import Patch
    fig.legend(handles=[Patch(color=cmap(i), label=l) for l, i in code.items()],
               loc="lower center", ncol=3, fontsize=8)
    fig.suptitle("Outcome" + (" (%s at its first value)" % ", ".join(rest) if rest else ""), fontsize=9)
    fig.tight_layout(rect=(0, 0.08, 1, 0.92))
    return save(fig, os.path.join(out, "outcome_map.png"), 110)


def swing_diff_map(out, grid, frame):
    """backward_swing_diff.png: backward swing with minus without the CPG (blank: a fall)."""
    import matplotlib.pyplot as plt
    import numpy as np
    xs, ys, ax_x, ax_y = frame
    z = np.full((len(ys), len(xs)), np.nan)
    for yi, yv in enumerate(ys):
        for xi, xv in enumerate(xs):
            a, b = grid.get(("cpg", xv, yv)), grid.get(("nocpg", xv, yv))
            if a and b and not a["fell"] and not b["fell"]:
                z[yi, xi] = (a["backward_swing_mag_rad"] or 0) - (b["backward_swing_mag_rad"] or 0)
    fig, ax = plt.subplots(figsize=(5.6, 3.8))
    lim = np.nanmax(np.abs(z)) if np.isfinite(z).any() else 1.0
    im = ax.imshow(z, cmap="coolwarm", vmin=-lim, vmax=lim, origin="lower", aspect="auto")
    fig.colorbar(im, ax=ax, label="rad (blank: a fall)")
    _heat_axes(ax, xs, ys, ax_x, ax_y, "Backward swing with minus without the CPG")
    fig.tight_layout()
    return save(fig, os.path.join(out, "backward_swing_diff.png"), 110)
