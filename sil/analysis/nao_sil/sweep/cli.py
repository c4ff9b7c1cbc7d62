"""sil-sweep: push-recovery maps and robustness sweeps over many SIL runs (docs/sil.md "Sweeps").

usage: sil/analysis/sil-sweep SWEEP.sweep [--out DIR] [--jobs N | --scheduler tcp://HOST:PORT
                              [--connect-timeout S]] [--set SECTION.KEY=VALUE ...] [--set-file FILE]
                              [--keep-runs] [--retries N] [--fail-on-worse] [--no-progress]

A sweep file (INI, `;` or `#` comments) names a base scenario and axes over any `section.key`
that `sil-run --set` accepts; every point runs with and without the CPG unless
`[sweep] controllers` says otherwise; a `[cases]` section lists points one per line
(`NAME = key = value, key = value`) instead of, or combined with, the axes. With a `[threshold]` section the sweep finds, per point,
the largest push force each controller survives by bisection to the stated resolution.

Outputs in DIR (default build/sweep/<name>): results.csv and results.json (one row per run),
thresholds.csv (threshold sweeps), summary.md, figures (polar push-recovery map; outcome and
backward-swing-difference heat maps), runs/<key>.json (one finished run each: the cache that
makes a rerun skip what is done). Each run is keyed by the hash of its full resolved scenario
(`sil-sim --check`, run --jobs at a time for the starting runs and by the worker for
the bisection's further runs) and the build (both nodes and the model files). Runs go to a local thread
pool (one sil-run each, in-process over memq:// by default, or with --transport udpm as two
processes in its own network namespace; both give the same results) over every core, or to
a Dask distributed cluster with --scheduler. Exit status: 0 done; 1 a run failed (the others
are kept); 2 bad input (the message names FILE:LINE; a bad --out, an unreachable --scheduler),
nothing run, no folder made; 4 with --fail-on-worse, the CPG does worse than the baseline at
some point; 130 (143) interrupted by SIGINT (SIGTERM): no further run starts, the running ones
are stopped, the finished ones are kept for the resume.

The package (sil/analysis/nao_sil/sweep/): spec.py the sweep file and its grid, resolve.py a
run's arguments and key, runners.py the local pool and Dask, threshold.py the bisection,
output.py the tables and summary.md, maps.py the figures, worker.py one run, cli.py this.
"""

import argparse
import math
import os
import signal
import sys

from nao_sil import layout
from nao_sil.layout import ROOT
from nao_sil.sweep import worker
from nao_sil.sweep.maps import figures
from nao_sil.sweep.output import summary, table_rows, worse_points, write_tables
from nao_sil.sweep.resolve import Resolver
from nao_sil.sweep.runners import Runner, add_pool_args, connect, run_grid
from nao_sil.sweep.spec import PROG, Sweep, SweepError
from nao_sil.sweep.threshold import run_threshold


class Interrupted(BaseException):
    """SIGINT or SIGTERM (args[0]: the signal); not an Exception, so that no broad handler
    takes it for a run's error."""


def _on_signal(n, frame):
    raise Interrupted(n)


def check_out(out):
    """Refuse an --out that cannot become the sweep's folder (exit 2); nothing is made here."""
    if os.path.lexists(out) and not os.path.isdir(out):
        raise SweepError("%s: --out %s exists and is not a folder" % (PROG, out))
    probe = out
    while not os.path.exists(probe):
        parent = os.path.dirname(probe)
        if parent == probe:
            break
        probe = parent
    if not os.path.isdir(probe):
        raise SweepError("%s: --out %s: %s is not a folder" % (PROG, out, probe))
    if not os.access(probe, os.W_OK | os.X_OK):
        raise SweepError("%s: --out %s: cannot write %s (read-only or not yours)" % (PROG, out, probe))


EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_WORSE, EXIT_INTERRUPTED = 0, 1, 2, 4, 130


def _parser():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("sweep")
    add_pool_args(ap)
    ap.add_argument("--keep-runs", action="store_true", help="keep every run folder in DIR/run_dirs/")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="one more [set] key for every run (e.g. model.profile=motor)")
    ap.add_argument("--set-file", action="append", default=[], metavar="FILE",
                    help="one --set a line (a file sil-tune writes: the gains it chose)")
    ap.add_argument("--transport", choices=("inproc", "udpm"), default="inproc",
                    help="each run in one process over memq:// (default; the same results, "
                         "docs/sil.md) or as two processes over udpm in its own network namespace")
    ap.add_argument("--fail-on-worse", action="store_true",
                    help="exit 4 when the CPG does worse than the baseline at some point")
    return ap


def read_sweep(a):
    """The sweep file with the command line's --set-file and --set keys; SweepError if bad."""
    sweep = Sweep(a.sweep)
    for sf in a.set_file:
        from nao_sil import run as sil_run
        try:
            items = sil_run.read_set_file(sf)
        except ValueError as e:
            raise SweepError(str(e))
        for st in items:
            sweep.add_set(st)
    for st in a.set:
        sweep.add_set(st)
    return sweep


def first_runs(sweep, points):
    """The runs every sweep starts with (a threshold sweep: the ends of its bracket)."""
    first = []
    for pt in points:
        for c in sweep.controllers:
            if sweep.threshold:
                if sweep.threshold["low_n"] > 0:
                    first.append((pt, c, sweep.threshold["low_n"]))
                first.append((pt, c, sweep.threshold["high_n"]))
            else:
                first.append((pt, c))
    return first


def total_runs(sweep, points):
    """The runs the progress bar expects (a threshold sweep: a full bisection each)."""
    if sweep.threshold:
        per = (1 if sweep.threshold["low_n"] == 0 else 2) + math.ceil(math.log2(max(1, sweep.threshold["steps"])))
        return len(points) * len(sweep.controllers) * per
    return len(points) * len(sweep.controllers)


def prepare(a, st):
    """Everything before the first run: the sweep read, the output folder checked, the
    binaries found, the cluster reached, every starting run resolved (sil-sim --check,
    --jobs at a time: a bad value stops the sweep before anything runs; bisection runs
    are resolved by their worker), the folder made. st (a dict) gets the client and
    the runner as soon as they exist, for main to close them."""
    sweep = read_sweep(a)
    out = a.out or os.path.join(ROOT, "build", "sweep", sweep.name)
    check_out(out)
    for f in ("sil-sim", "sil-ctl"):
        if not os.access(os.path.join(layout.bin_dir(), f), os.X_OK):
            raise SweepError("%s: %s not built (make)" % (PROG, os.path.join(layout.bin_dir(), f)))
    if a.scheduler:
        st["client"] = connect(a.scheduler, a.connect_timeout)
    build = worker.build_id()
    res = Resolver(sweep, build)
    points = sweep.points()
    res.resolve_all(first_runs(sweep, points), a.jobs if not a.scheduler else (os.cpu_count() or 1))
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        raise SweepError("%s: --out %s: cannot create it: %s" % (PROG, out, e.strerror))
    worker.remove_stale()   # the folders of runs whose sweep was killed
    st["runner"] = Runner(out, a.jobs, st["client"], a.keep_runs, build, total_runs(sweep, points),
                          not a.no_progress and sys.stderr.isatty(), max(0, a.retries),
                          inproc=a.transport == "inproc")
    return sweep, out, build, res, points


def run_all(sweep, res, runner, points):
    """(rows, failed, thresholds or None)."""
    if sweep.threshold:
        return run_threshold(sweep, res, runner, points)
    return run_grid(sweep, res, runner, points) + (None,)


def report_interrupt(e, runner, out):
    sys.stderr.write("%s: interrupted (%s): %d runs done are kept in %s (a rerun resumes "
                     "from them), %d stopped\n" % (
                         PROG, signal.Signals(e.args[0]).name, runner.ran + runner.cached,
                         os.path.join(os.path.relpath(out, os.getcwd()), "runs"),
                         runner.interrupted))
    return 128 + e.args[0]


def verdict(a, sweep, points, trows, thr, rows, failed, runner, out):
    """The closing line, the failed runs, the exit status."""
    print("%s: %d runs (%d run now, %d from earlier), %d failed; %s" % (
        PROG, len(rows) + len(failed), runner.ran, runner.cached, len(failed),
        os.path.join(os.path.relpath(out, os.getcwd()), "summary.md")))
    for i, c, job, ans in failed:
        sys.stderr.write("%s: point %d %s failed: %s\n" % (PROG, i, c, ans.get("error")))
    if failed:
        return EXIT_FAILED
    worse = worse_points(sweep, points, trows, thr)
    if a.fail_on_worse and worse:
        sys.stderr.write("%s: the CPG does worse than the baseline at %d of %d points (%s)%s\n" % (
            PROG, len(worse), len(points), "; ".join(worse[:5]), ", ..." if len(worse) > 5 else ""))
        return EXIT_WORSE
    return EXIT_OK


def main(argv=None):
    ap = _parser()
    a = ap.parse_args(argv)
    if a.jobs < 1:
        ap.error("--jobs must be >= 1")
    if not a.connect_timeout > 0:
        ap.error("--connect-timeout must be > 0")
    # SIGINT and SIGTERM stop the sweep (an inherited "ignore SIGINT", as a script's
    # background job has, is kept)
    old = {sg: signal.signal(sg, _on_signal) for sg in (signal.SIGINT, signal.SIGTERM)
           if signal.getsignal(sg) is not signal.SIG_IGN}
    st = {"client": None, "runner": None}
    try:
        try:
            sweep, out, build, res, points = prepare(a, st)
        except SweepError as e:
            sys.stderr.write("%s\n" % e)
            return EXIT_INPUT
        runner = st["runner"]
        try:
            rows, failed, thr = run_all(sweep, res, runner, points)
        except Interrupted as e:
            for sg in old:
                signal.signal(sg, signal.SIG_IGN)   # a second ^C does not cut the stop short
            runner.stop()
            return report_interrupt(e, runner, out)
        trows = table_rows(sweep, points, rows)
        write_tables(out, sweep, points, trows, thr, build)
        figures(out, sweep, points, trows, thr)
        summary(out, sweep, points, trows, thr, failed, build)
    except Interrupted as e:   # before the runs started (resolving, connecting), or writing
        sys.stderr.write("%s: interrupted (%s)%s\n" % (
            PROG, signal.Signals(e.args[0]).name,
            " before any run started" if st["runner"] is None else " while writing the outputs"))
        return 128 + e.args[0]
    finally:
        for sg in old:
            signal.signal(sg, signal.SIG_IGN)   # a second ^C does not cut the stop short
        if st["runner"] is not None:
            st["runner"].close()
        elif st["client"] is not None:
            st["client"].close()
        for sg, h in old.items():
            signal.signal(sg, h)
    return verdict(a, sweep, points, trows, thr, rows, failed, runner, out)


if __name__ == "__main__":
    sys.exit(main())
