"""sil-tune: tune the controller's gains against the SIL bench with Optuna (docs/tune.md).

usage: sil/analysis/sil-tune STUDY.study [--out DIR] [--jobs N | --scheduler tcp://HOST:PORT]
                             [--seed N] [--trials N] [--set SECTION.KEY=VALUE ...]
                             [--plants P,P] [--no-validate] [--point N|defaults]
                             [--emit] [--header FILE] [--set-out FILE] [--retries N]
                             [--no-progress]

A study file (INI like the sweep files of sil/analysis/sil-sweep) names the gains to tune
(`[params]`: any `controller.NAME` that `sil-run --set` takes, `cpg.NAME` for
`controller.cpg.NAME`, with bounds and a linear or log scale), the training pushes (`[cases]`
or `[axes]` in the study file, or `[study] train = FILE.sweep`, plus the paper's two runs),
the objectives and constraints (`[objectives]`, `[constraints]`: the bench's own metrics over
the training pushes, each run with and without the CPG) and the held-out validation
(`[validate]`). Optuna (TPE, NSGA-II or random search, seeded) proposes the gains, batch by
batch; every run goes through the sweep tool's workers (worker.run_job) on a local pool of
--jobs threads (default: every core) or on a Dask cluster (--scheduler). The study is stored
in DIR/study-HASH.db (SQLite), HASH naming the study's definition, seed and build, so that a
killed study resumes where it stopped (finished trials are kept, a trial in flight is run
again, its finished runs taken from DIR/runs/) and the same study file and seed give the same
trials on any pool or cluster.

Then the chosen point (the best feasible trial, or the knee of the Pareto front with several
objectives) is validated on the pushes the study did not see and compared with the defaults;
a point worse anywhere there is not recommended. Outputs in DIR (default build/tune/NAME):
trials.csv, summary.md, result.json, pareto.png (several objectives), NAME.set (the chosen
point as --set lines). --emit writes the recommended point as firmware/ctl_gains.h (the
header ctl_params_default() applies; unchanged bytes are not rewritten) and the --set file
beside the study file. Exit status: 0 done; 1 a run failed (rerun to resume), or --emit
without a recommended point; 2 bad input (FILE:LINE), nothing run; 130 interrupted (rerun
to resume).

The package (sil/analysis/nao_sil/tune/): study.py the study file, objective.py the bench
and a trial's measure, optimiser.py Optuna, validate.py the held-out validation, emit.py
the outputs and the header, cli.py this.
"""

import argparse
import concurrent.futures as cf
import json
import os
import re
import sys

from nao_sil import layout
from nao_sil.layout import ROOT
from nao_sil.sweep import worker
from nao_sil.sweep.resolve import Resolver
from nao_sil.sweep.runners import add_pool_args
from nao_sil.sweep.spec import SweepError
from nao_sil.tune.emit import emit, atomic_write, gains_of, pareto_figure, set_file_text, summary_md, trials_csv
from nao_sil.tune.objective import Bench, Evaluator, Failed, controller_defaults
from nao_sil.tune.optimiser import Optimiser, ranking
from nao_sil.tune.study import DEFAULT_HEADER, PROG, Study, TuneError, fmt_gain
from nao_sil.tune.validate import Validation


def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("study")
    add_pool_args(ap)
    ap.add_argument("--seed", type=int, help="the sampler's seed (default: [study] seed)")
    ap.add_argument("--trials", type=int, help="trials in all (default: [study] trials)")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="one more [set] key for every training run (e.g. model.profile=motor)")
    ap.add_argument("--plants", help="the validation's plants (model.profile values or 'scenario')")
    ap.add_argument("--no-validate", action="store_true", help="no held-out validation")
    ap.add_argument("--point", help="validate (and with --emit, emit) this trial, or 'defaults'")
    ap.add_argument("--emit", action="store_true",
                    help="write the recommended point as the firmware's header and a --set file")
    ap.add_argument("--header", default=os.path.join(ROOT, DEFAULT_HEADER))
    ap.add_argument("--set-out", help="the --set file of --emit (default: beside the study file)")
    a = ap.parse_args(argv)
    if a.jobs < 1:
        ap.error("--jobs must be >= 1")
    if a.trials is not None and a.trials < 1:
        ap.error("--trials must be >= 1")
    if a.seed is not None and a.seed < 0:
        ap.error("--seed must be >= 0")
    if a.point is not None and a.point != "defaults" and not re.fullmatch(r"[0-9]+", a.point):
        ap.error("--point takes a trial number or 'defaults'")
    try:
        study = Study(a.study, a.set, a.seed, a.trials, a.plants)
        for f in ("sil-sim", "sil-ctl"):
            if not os.access(os.path.join(layout.bin_dir(), f), os.X_OK):
                raise TuneError("%s: %s not built (make)" % (PROG, os.path.join(layout.bin_dir(), f)))
        build = worker.build_id()
        defaults = controller_defaults()
        for p in study.params:
            if p.name not in defaults:
                raise TuneError("%s:%d: %s: the controller has no parameter %s (sil-ctl --params "
                                "lists them)" % (study.path, p.line, p.key, p.name))
            if study.defaults_first and not p.contains(defaults[p.name]):
                raise TuneError("%s:%d: %s: the default %.9g is outside %s (widen the range, or "
                                "[study] defaults_first = off)" % (study.path, p.line, p.key,
                                                                   defaults[p.name], p.describe()))
        _check_bounds(study, a.jobs)
        out = a.out or os.path.join(ROOT, "build", "tune", study.name)
        os.makedirs(out, exist_ok=True)
        ident = study.identity(build)
        digest = study.digest()
        bench = Bench(out, a.jobs, a.scheduler, build, max(0, a.retries))
    except (TuneError, SweepError) as e:
        sys.stderr.write("%s\n" % e)
        return 2
    try:
        return _run(a, study, build, defaults, out, ident, digest, bench)
    except KeyboardInterrupt:
        sys.stderr.write("%s: interrupted; finished trials and runs are kept (rerun to resume)\n" % PROG)
        return 130
    finally:
        bench.close()


def _check_bounds(study, jobs):
    """Every training push resolves (a bad case names its sweep file's line); then each gain
    at both ends (and every choice) on the first training push: sil-sim --check accepts it,
    or the study's line of the gain is named."""
    for part in study.parts:
        for ctl in ("cpg", "nocpg"):
            sw = part.variant([], (ctl,))
            try:
                Resolver(sw, "").resolve_all([(pt, ctl) for pt in part.points], jobs)
            except SweepError as e:
                raise TuneError(str(e))
    part = study.parts[0]
    items = []
    for p in study.params:
        for v in (p.choices if p.kind == "choice" else (p.lo, p.hi)):
            items.append((p, v))

    def one(item):
        p, v = item
        sw = part.variant(["%s=%s" % (p.key, fmt_gain(v))], ("cpg",))
        try:
            Resolver(sw, "").resolve(part.points[0], "cpg")
        except SweepError as e:
            msg = str(e).split(" (sil-sim --check")[0]
            msg = msg[msg.find("sil-sim: "):] if "sil-sim: " in msg else msg
            return "%s:%d: %s = %s: %s" % (study.path, p.line, p.key, fmt_gain(v), msg)
        return None
    with cf.ThreadPoolExecutor(max_workers=max(1, jobs)) as ex:
        for err in ex.map(one, items):
            if err:
                raise TuneError(err)


def _progress(a, total, initial):
    if a.no_progress or not sys.stderr.isatty():
        return None
    from tqdm import tqdm
    return tqdm(total=total, initial=initial, unit="trial", desc=PROG, dynamic_ncols=True)


def _best_text(study, complete):
    front, ranked = ranking(complete, study)
    if not ranked:
        return "no feasible trial yet"
    if len(study.objectives) == 1:
        return "best %s %.4g (trial %d)" % (study.objectives[0].name, ranked[0].values[0], ranked[0].number)
    return "front %d, knee trial %d" % (len(front), ranked[0].number)


def _run(a, study, build, defaults, out, ident, digest, bench):
    st_path = os.path.join(out, "study-%s.db" % ident[:12])
    opt = Optimiser(study, st_path, defaults)
    ev = Evaluator(study, bench)
    S = opt.optuna.trial.TrialState
    before = sum(1 for t in opt.trials() if opt.finished(t))
    rc = 0
    n_prep = ev.prepare()
    run_trials = a.point in (None, "defaults")
    bar = _progress(a, study.trials, before) if run_trials else None
    try:
        ran_now, rc = _trials(a, study, opt, ev, bar, out) if run_trials else (0, 0)
    finally:
        if bar is not None:
            bar.close()
    trials = [t for t in opt.trials() if t.number < study.trials or not run_trials]
    atomic_write(os.path.join(out, "trials.csv"), trials_csv(study, trials))
    complete = [t for t in trials if t.state == S.COMPLETE]
    defaults_t = next((t for t in complete if t.user_attrs.get("defaults")), None)
    front, ranked = ranking(complete, study)
    chosen = None
    if a.point not in (None, "defaults"):
        chosen = next((t for t in complete if t.number == int(a.point)), None)
        if chosen is None:
            sys.stderr.write("%s: --point %s: no complete trial %s\n" % (PROG, a.point, a.point))
            return 2
        ranked = [chosen]
    val, verdict, recommended = None, "", False
    if rc == 0:
        chosen, val, verdict, recommended, rc = _choose(a, study, bench, ev, ranked, defaults_t,
                                                        run_trials, chosen)
    if len(study.objectives) > 1 and complete:
        pareto_figure(out, study, complete, front, chosen, defaults_t)
    per = sorted(set((t.user_attrs.get("result") or {}).get("runs", 0) for t in complete))
    runs_info = "%s runs per trial, %d runs once for the study (%s)" % (
        "/".join(str(x) for x in per) or "0", n_prep,
        "the baseline and the defaults' claim runs" if study.baseline == "shared" else "the defaults' claim runs")
    atomic_write(os.path.join(out, "summary.md"), summary_md(
        study, digest, build, trials, complete, front, ranked, chosen, val, verdict, defaults_t, runs_info))
    result = {"study": study.name, "file": os.path.relpath(os.path.abspath(study.path), ROOT),
              "sha256": digest, "build": build, "seed": study.seed, "storage": os.path.basename(st_path),
              "trials": len(trials), "complete": len(complete),
              "front": [t.number for t in front], "chosen": chosen.number if chosen else None,
              "gains": dict(gains_of(study, chosen)) if chosen else None,
              "recommended": recommended, "verdict": verdict, "validation": val}
    atomic_write(os.path.join(out, "result.json"), json.dumps(result, indent=1, sort_keys=True) + "\n")
    if chosen is not None:
        atomic_write(os.path.join(out, study.name + ".set"),
                     set_file_text(study, digest, "trial %d" % chosen.number, gains_of(study, chosen)))
    print("%s: %d trials (%d finished earlier, %d run now), %d runs (%d run now, %d from earlier); %s; %s" % (
        PROG, len(trials), before, ran_now, bench.ran + bench.cached, bench.ran, bench.cached, verdict,
        os.path.join(os.path.relpath(out, os.getcwd()), "summary.md")))
    if a.emit and rc == 0:
        return emit(a, study, digest, build, defaults, chosen, recommended, verdict, defaults_t, val)
    return rc


def _trials(a, study, opt, ev, bar, out):
    """The study's batches, each run and told, until it is done or a run fails: (trials run
    now, exit status)."""
    S = opt.optuna.trial.TrialState
    ran_now, rc = 0, 0
    while True:
        batch = opt.next_batch()
        if not batch:
            break
        gains = {tr.number: gains_of(study, tr) for tr in batch}
        with cf.ThreadPoolExecutor(max_workers=len(batch)) as ex:
            futs = {ex.submit(ev.evaluate, gains[tr.number]): tr for tr in batch}
            stop = None
            for f in cf.as_completed(futs):
                tr = futs[f]
                try:
                    res = f.result()
                except Failed as e:
                    if e.invalid:
                        opt.fail(tr, str(e))
                    else:
                        stop = "trial %d: %s" % (tr.number, e)
                    continue
                values = [m.value(res) for m in study.objectives]
                cons = [m.violation(m.value(res)) for m in study.constraints]
                opt.tell(tr, res, values, cons)
                ran_now += 1
                if bar is not None:
                    bar.update(1)
        complete = [t for t in opt.trials() if t.state == S.COMPLETE]
        txt = _best_text(study, complete)
        if bar is not None:
            bar.set_postfix_str(txt)
        elif not a.no_progress:
            sys.stderr.write("%s: %d/%d trials, %s\n" % (PROG, sum(1 for t in opt.trials() if opt.finished(t)),
                                                        study.trials, txt))
        atomic_write(os.path.join(out, "trials.csv"), trials_csv(study, opt.trials()))
        if stop:
            sys.stderr.write("%s: %s; the study stops here (rerun to resume)\n" % (PROG, stop))
            rc = 1
            break
    return ran_now, rc


def _choose(a, study, bench, ev, ranked, defaults_t, run_trials, chosen):
    """The first of the ranked trials that validates (or the reason there is none):
    (chosen, validation, verdict, recommended, exit status)."""
    validator = Validation(study, bench, ev)
    val, verdict, recommended, rc = None, "", False, 0
    if not ranked:
        verdict = "no trial meets the constraints: nothing to recommend; the defaults stay"
    else:
        for t in ranked[:study.candidates if run_trials else 1]:
            chosen = t
            if defaults_t is not None and gains_of(study, t) == gains_of(study, defaults_t):
                verdict = "the defaults are the best point (trial %d): nothing to change" % t.number
                break
            if a.no_validate:
                verdict = "trial %d, not validated (--no-validate): not recommended" % t.number
                break
            try:
                bar = _run_bar(a, "validate")
                bench.bar = bar
                val = validator.run(gains_of(study, t))
                val["excluded"] = getattr(validator, "excluded", None)
            except Failed as e:
                sys.stderr.write("%s: %s (rerun to resume)\n" % (PROG, e))
                rc, val = 1, None
                verdict = "trial %d: validation incomplete (a run failed)" % t.number
                break
            finally:
                bench.bar = None
                if bar is not None:
                    bar.close()
            if val["worse"] == 0:
                recommended = True
                verdict = ("trial %d is recommended: feasible on the training pushes and not worse "
                           "than the defaults on any held-out push or map direction" % t.number)
                break
            verdict = ("trial %d is not recommended: worse than the defaults on %d held-out "
                       "pushes or map directions" % (t.number, val["worse"]))
    return chosen, val, verdict, recommended, rc


def _run_bar(a, desc):
    if a.no_progress or not sys.stderr.isatty():
        return None
    from tqdm import tqdm
    return tqdm(unit="run", desc="%s %s" % (PROG, desc), dynamic_ncols=True)


if __name__ == "__main__":
    sys.exit(main())
