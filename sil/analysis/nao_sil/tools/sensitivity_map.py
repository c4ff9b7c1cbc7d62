#!/usr/bin/python3
"""The single-support result with its sensitivity (docs/calibration.md "Sensitivity").

usage: sil/analysis/nao_sil/tools/sensitivity_map.py RESULTS.csv [--figure PNG] [--table MD]

Reads the results.csv of sil/sweeps/ss_sensitivity.sweep (sil/analysis/sil-sweep: push force x the
contact's spring and damper scales x the PID's I and D terms, each point with and without the
CPG) and writes, per plant variant, the outcome of both runs at every force and the window of
forces where the paper's claim holds: the baseline puts the lifted foot down without falling
and the CPG run stays up on one foot. Markdown table to --table (default: stdout), figure to
--figure. Exit 0, or 2 (one line) when the file is not such a results.csv.
"""

import argparse
import collections
import csv
import os
import sys

from nao_sil.tools.figures import save

AXES = ("model.contact_stiffness_scale", "model.contact_damping_scale", "model.pid_i_scale",
        "model.pid_d_scale")
LETTER = {"up": "u", "touchdown": "T", "fell": "F"}


def load(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise SystemExit("sensitivity_map: %s: %s" % (path, e.strerror))
    need = set(AXES) | {"push.magnitude_n", "controller", "outcome"}
    if not rows or not need <= set(rows[0]):
        print("sensitivity_map: %s: not a results.csv of ss_sensitivity.sweep (needs %s)"
              % (path, ", ".join(sorted(need))), file=sys.stderr)
        sys.exit(2)
    grid = collections.defaultdict(dict)
    for r in rows:
        grid[tuple(float(r[a]) for a in AXES)][(float(r["push.magnitude_n"]), r["controller"])] = r["outcome"]
    return grid


def window(cells, forces):
    """The forces at which the claim holds: baseline touchdown (no fall), CPG up."""
    return [f for f in forces if cells.get((f, "nocpg")) == "touchdown" and cells.get((f, "cpg")) == "up"]


def fmt_window(w):
    return "%g-%g N (%d)" % (w[0], w[-1], len(w)) if w else "none"


def label(key):
    k, c, i, d = key
    pid = "P I D" if i and d else ("P I" if i else ("P D" if d else "P only"))
    return "k x%g, c x%g, %s" % (k, c, pid)


def table(grid):
    forces = sorted({f for cells in grid.values() for f, _ in cells})
    out = ["| contact k, c; PID | without CPG (%s N) | with CPG | claim holds at | at 7 N |"
           % " ".join("%g" % f for f in forces), "|---|---|---|---|---|"]
    for key in sorted(grid, key=lambda k: (k[0], k[1], -k[2], -k[3])):
        cells = grid[key]
        w = window(cells, forces)
        out.append("| %s | `%s` | `%s` | %s | %s |" % (
            label(key), "".join(LETTER[cells[(f, "nocpg")]] for f in forces),
            "".join(LETTER[cells[(f, "cpg")]] for f in forces), fmt_window(w),
            "**holds**" if 7.0 in w else "no"))
    out.append("")
    out.append("u: up on one foot; T: the lifted foot lands, no fall; F: falls.")
    return "\n".join(out) + "\n"


def figure(grid, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    forces = sorted({f for cells in grid.values() for f, _ in cells})
    keys = sorted(grid, key=lambda k: (k[0], k[1], -k[2], -k[3]))
    colour = {"up": "tab:green", "touchdown": "tab:orange", "fell": "tab:red"}
    fig, axes = plt.subplots(1, 2, figsize=(11, 0.22 * len(keys) + 1.6), sharey=True)
    for ax, ctl, title in ((axes[0], "nocpg", "without the CPG"), (axes[1], "cpg", "with the CPG")):
        for y, key in enumerate(keys):
            w = window(grid[key], forces)
            for f in forces:
                o = grid[key][(f, ctl)]
                ax.scatter(f, y, s=40, c=colour[o], marker="s", edgecolors="k" if f in w else "none",
                           linewidths=1.2)
        ax.axvline(7.0, c="k", lw=0.8, ls="--")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("push force along +y (N), 0.5 s at (0, 0.15, 0.4) m")
        ax.set_yticks(range(len(keys)))
        ax.set_yticklabels([label(k) for k in keys], fontsize=7)
        ax.grid(True, alpha=0.3)
    from matplotlib.lines import Line2D
    handles = [Line2D([], [], marker="s", ls="", c=colour[o], label=t) for o, t in
               (("up", "stays on one foot"), ("touchdown", "lifted foot lands"), ("fell", "falls"))]
    handles.append(Line2D([], [], marker="s", ls="", mfc="w", mec="k", label="the claim holds (framed)"))
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8)
    fig.suptitle("Single support on the reference plant: outcome against push force, contact and PID",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 0.96))
    save(fig, path, 100)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results")
    ap.add_argument("--figure")
    ap.add_argument("--table")
    a = ap.parse_args(argv)
    grid = load(a.results)
    text = table(grid)
    if a.table:
        tmp = a.table + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, a.table)
    else:
        sys.stdout.write(text)
    if a.figure:
        figure(grid, a.figure)
    return 0


if __name__ == "__main__":
    sys.exit(main())
