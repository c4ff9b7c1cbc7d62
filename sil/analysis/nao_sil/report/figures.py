"""The report's figures: per experiment pair the paper-style panels of each run, the pair's
overlay and snapshots figure (strips.py), drawn over a pool of forked workers and only for the
pairs whose inputs changed: SIL_DIR/figures.inputs.json records a digest of each pair's
ticks.csv, qpos.csv, run.json (without its wall-clock figures), the figures' code, the
renderer and the model; a pair with the same digest keeps its figures. Everything is drawn
into SIL_DIR/figures.tmp/, put in place by commit().
"""

import hashlib
import json
import multiprocessing
import os
import shutil

from nao_sil import layout
from nao_sil.report.runs import PAPER_EXPERIMENTS
from nao_sil.report.strips import compress_png, pair_snapshots, plots, render_strips, strip_options

FIG_DIR = "figures"
INPUTS_JSON = "figures.inputs.json"  # the figure cache's digests
# The code the figures depend on: in report/, and in the package.
FIGURE_CODE = ("figures.py", "strips.py", "plots.py", "metrics.py")
PACKAGE_CODE = ("runfolder.py", "layout.py")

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
    for f in FIGURE_CODE:
        _file_digest(h, os.path.join(here, f))
    for f in PACKAGE_CODE:
        _file_digest(h, os.path.join(layout.PACKAGE_DIR, f))
    if do_render:
        _file_digest(h, render_bin)
        mdir = os.path.dirname(os.path.abspath(model))
        for f in sorted(os.listdir(mdir)):
            if f.endswith(".xml") or f.endswith(".stl"):
                _file_digest(h, os.path.join(mdir, f))
    for cpg in sorted(pair):
        name, d = pair[cpg][0], pair[cpg][1]
        h.update(json.dumps([cpg, name]).encode())
        for f in (layout.TICKS_CSV, layout.QPOS_CSV):
            _file_digest(h, layout.in_run(d, f))
        try:
            with open(layout.in_run(d, layout.RUN_JSON)) as f:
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


def pair_figures(key, pair, tmp_dir, do_render, do_plots):
    """Draw one pair's figures into tmp_dir: {figure: png name} (figure: "overlay",
    "snapshots", ("panels", cpg), ("strip", cpg) of an unpaired run)."""
    f = {}
    if not do_plots:
        return f
    for cpg, (name, d, ticks, m) in pair.items():
        png = "%s_panels.png" % name
        plots().run_panels(ticks, m, "%s %s CPG (%s)" % (key, "with" if cpg else "without", name),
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
        plots().pair_overlay({c: (v[2], v[3]) for c, v in pair.items()},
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


def _reuse(sil_dir, pairs, model, render_bin, do_render, do_plots):
    """(inputs, figs, todo): each pair's digest, the figures of the pairs whose inputs did not
    change (copied from the previous figures folder into figures.tmp/), the pairs to draw."""
    fig_dir = os.path.join(sil_dir, FIG_DIR)
    tmp_dir = fig_dir + ".tmp"
    try:
        with open(os.path.join(sil_dir, INPUTS_JSON)) as fh:
            old_inputs = json.load(fh)
    except (OSError, ValueError):
        old_inputs = {}
    inputs, figs, todo = {}, {}, []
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
    return inputs, figs, todo


def _render_todo_strips(todo, tmp_dir, model, render_bin, jobs):
    """The snapshot strips of the pairs to draw, rendered before the pool (render --batch)."""
    strips = []
    for _, _, pair in todo:
        for cpg, (name, d, ticks, m) in sorted(pair.items()):
            png = os.path.join(tmp_dir, "%s_strip.png" % name)
            strips.append((strip_options(model, d, m, png + (".raw.png" if len(pair) != 2 else ""),
                                         ticks), d))
    render_strips(render_bin, strips, tmp_dir, jobs)


def draw(sil_dir, paper, extra, model, render_bin, do_render, do_plots, jobs):
    """Every pair's figures into SIL_DIR/figures.tmp/: (figs, inputs), figs {pair key:
    {figure: png name}} (pair key: the experiment, "extra/" + it for an extra one), inputs
    the cache record commit() writes."""
    tmp_dir = os.path.join(sil_dir, FIG_DIR) + ".tmp"
    if os.path.isdir(tmp_dir):
        shutil.rmtree(tmp_dir)
    os.makedirs(tmp_dir)
    pairs = [(key, key, paper[key]) for key in PAPER_EXPERIMENTS] + \
            [("extra/" + key, key, extra[key]) for key in sorted(extra)]
    inputs, figs, todo = _reuse(sil_dir, pairs, model, render_bin, do_render, do_plots)
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(todo)))
    if do_render and do_plots and todo:
        _render_todo_strips(todo, tmp_dir, model, render_bin, jobs)
    del _FIG_JOBS[:]
    _FIG_JOBS.extend((lambda key=key, pair=pair: pair_figures(key, pair, tmp_dir, do_render, do_plots))
                     for _, key, pair in todo)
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
    return figs, inputs


def commit(sil_dir, inputs):
    """Put SIL_DIR/figures.tmp/ in place of SIL_DIR/figures/ and write the cache record."""
    fig_dir = os.path.join(sil_dir, FIG_DIR)
    inputs_path = os.path.join(sil_dir, INPUTS_JSON)
    if os.path.isdir(fig_dir):
        shutil.rmtree(fig_dir)
    os.replace(fig_dir + ".tmp", fig_dir)
    with open(inputs_path + ".tmp", "w") as fh:
        json.dump(inputs, fh, indent=1, sort_keys=True)
        fh.write("\n")
    os.replace(inputs_path + ".tmp", inputs_path)
