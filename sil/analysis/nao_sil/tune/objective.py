"""A trial's measure (docs/tune.md): the bench its runs go to (Bench: the sweep's Runner on a
shared pool or Dask client), a push's quantities from its runs with and without the CPG, the
paper's claims, and the Evaluator that runs a trial."""

import concurrent.futures as cf
import json
import os
import subprocess
import threading

from nao_sil import layout
from nao_sil.sweep.resolve import Resolver, outcome
from nao_sil.sweep.runners import Runner, run_grid
from nao_sil.sweep.threshold import run_threshold
from nao_sil.tune.study import NOT_PUSH, PROG, SWING_FLOOR_RAD, TuneError, fmt_gain


def controller_defaults():
    """{NAME: default} of every controller parameter (sil-ctl --params)."""
    exe = os.path.join(layout.bin_dir(), "sil-ctl")
    p = subprocess.run([exe, "--params"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       universal_newlines=True)
    if p.returncode != 0:
        raise TuneError("%s: %s --params failed: %s" % (PROG, exe, p.stderr.strip()))
    out = {}
    for line in p.stdout.splitlines():
        k, v = line.split()
        out[k] = float(v)
    return out


def push_key(resolved):
    r = {k: v for k, v in resolved.items() if k not in NOT_PUSH}
    return json.dumps(r, sort_keys=True)


class Bench:
    """The runs of a study: one executor (local threads or a Dask client) and the run cache
    DIR/runs/ that every trial's runners share."""

    def __init__(self, out, jobs, scheduler, build, retries):
        self.out, self.build, self.retries = out, build, retries
        self.jobs = jobs
        self.client = None
        if scheduler:
            import distributed
            try:
                self.client = distributed.Client(scheduler, timeout="20s")
            except Exception as e:   # OSError, TimeoutError, a bad address: said in one line
                raise TuneError("%s: cannot reach the Dask scheduler at %s: %s" % (PROG, scheduler, e))
            if not self.client.ncores():
                raise TuneError("%s: the Dask cluster at %s has no workers" % (PROG, scheduler))
            self.pool = None
        else:
            self.pool = cf.ThreadPoolExecutor(max_workers=jobs)
        self.lock = threading.Lock()
        self.ran = self.cached = 0
        self.bar = None

    def runner(self):
        return Runner(self.out, self.jobs, None, False, self.build, 0, False,
                                self.retries, shared=(self.pool, self.client))

    def run(self, sweep, points):
        """Every point of sweep (grid or bisection) with its controllers: (rows, failed, thr)."""
        runner = self.runner()
        if self.bar is not None:
            runner.bar = self.bar
        try:
            res = Resolver(sweep, self.build)
            if sweep.threshold:
                rows, failed, thr = run_threshold(sweep, res, runner, points)
            else:
                (rows, failed), thr = run_grid(sweep, res, runner, points, check=False), None
        finally:
            runner.bar = None
            runner.close()
            with self.lock:
                self.ran += runner.ran
                self.cached += runner.cached
        return rows, failed, thr, runner.ran + runner.cached

    def close(self):
        if self.client is not None:
            self.client.close()
        else:
            self.pool.shutdown()


def run_metrics(job, ans):
    """A run's metrics as report.py's verdicts take them."""
    from nao_sil.report import metrics
    m = dict(ans["metrics"])
    r = job["resolved"]
    m["settle_tol_rad"] = metrics.SETTLE_TOL_RAD
    m["swing_foot"] = {"left": "right", "right": "left"}.get(r.get("support"))
    p = r.get("push") or {}
    m["time_left_s"] = max(0.0, r.get("duration_s", 0) - p.get("start_s", 0) - p.get("duration_s", 0))
    m["support"] = r.get("support")
    return m


def grid_values(c, b):
    """The quantities of one push from its CPG run c and its baseline b (metrics dicts)."""
    from nao_sil.report import claims
    swing = lambda m: m["backward_swing_mag_rad"] or 0.0
    settle = lambda m: m["settle_time_s"] if m["settle_time_s"] is not None else m["time_left_s"]
    td = lambda m: bool(m["support"] != "double" and m["swing_foot_touchdown"])
    return {"swing_rad": swing(c),
            "swing_ratio": swing(c) / max(swing(b), SWING_FLOOR_RAD),
            "swing_excess_rad": max(0.0, swing(c) - swing(b)),
            "settle_s": settle(c),
            "settle_excess_s": max(0.0, settle(c) - settle(b)),
            "lean_rad": c["forward_lean_rad"] or 0.0,
            "worse": float(claims.worse(b, c)),
            "better": float(claims.worse(c, b)),
            "motion_worse": float(bool(claims.worse_motion(b, c))),
            "fell": float(bool(c["fell"])),
            "touchdown": float(td(c)),
            "outcome": outcome({"support": c["support"]}, c),
            "baseline_outcome": outcome({"support": b["support"]}, b)}


def claims_of(names, support, runs):
    """The paper's claims (claims.claims_ds, claims_ss) from the claim runs: {text: holds}."""
    from nao_sil.report import claims
    out = {}
    for n in names:
        c, b = runs[n]
        f = claims.claims_ds if support[n] == "double" else claims.claims_ss
        for text, ok, _ in f(b, c):
            out[text] = bool(ok)
    return out


class Failed(Exception):
    """A run of a trial failed: (error text, whether it is the trial's own input)."""

    def __init__(self, msg, invalid):
        Exception.__init__(self, msg)
        self.invalid = invalid


def by_point(rows, failed):
    if failed:
        errs = [ans.get("error") or "?" for _, _, _, ans in failed]
        invalid = all(e.startswith("sil-sim --check:") for e in errs)
        raise Failed("%d run(s) failed: %s" % (len(errs), errs[0]), invalid)
    return {(i, c): (job, ans) for i, c, job, ans in rows}


class Evaluator:
    """Runs a trial: every training push with the CPG (and its gains), against the baseline."""

    def __init__(self, study, bench):
        self.study, self.bench = study, bench
        self.base = {}          # part role -> {i: metrics} (baseline = shared)
        self.base_thr = {}
        self.default_claims = None

    def _part_runs(self, part, sets, ctl):
        sw = part.variant(sets, (ctl,))
        rows, failed, thr, n = self.bench.run(sw, part.points)
        got = by_point(rows, failed)
        if thr is not None and any(e["status"] == "failed run" for e in thr.values()):
            raise Failed("a bisection chain failed", False)
        return got, thr, n

    def _metrics_of(self, part, got, ctl):
        out = {}
        for (i, c), (job, ans) in got.items():
            if c == ctl and not part.threshold:
                out[i] = run_metrics(job, ans)
        return out

    def prepare(self):
        """The shared baseline runs and the defaults' claim runs, once for the study."""
        n = 0
        for part in self.study.parts:
            if self.study.baseline == "shared":
                got, thr, k = self._part_runs(part, [], "nocpg")
                self.base[part.role] = self._metrics_of(part, got, "nocpg")
                self.base_thr[part.role] = thr
                n += k
        if self.study.claims is not None:
            part = self.study.claims
            got, _, k = self._part_runs(part, [], "cpg")
            n += k
            cm = self._metrics_of(part, got, "cpg")
            base = self.base.get("claims")
            if base is None:
                g2, _, k = self._part_runs(part, [], "nocpg")
                base = self._metrics_of(part, g2, "nocpg")
                n += k
            runs = {part.names[i]: (cm[i], base[i]) for i in cm}
            sup = {part.names[i]: cm[i]["support"] for i in cm}
            self.default_claims = claims_of(part.names, sup, runs)
        return n

    def sets_of(self, gains):
        return ["%s=%s" % (k, fmt_gain(v)) for k, v in gains]

    def evaluate(self, gains):
        """gains: [(controller key, value)]. Returns the result: {"points": {name: quantities},
        "claims": {text: holds}, "claims_lost": n, "runs": n}."""
        sets = self.sets_of(gains)
        points, runs, claim_runs, support = {}, 0, {}, {}
        for part in self.study.parts:
            got, thr, n = self._part_runs(part, sets, "cpg")
            runs += n
            if self.study.baseline == "trial":
                gb, tb, n = self._part_runs(part, sets, "nocpg")
                runs += n
                base, bthr = self._metrics_of(part, gb, "nocpg"), tb
            else:
                base, bthr = self.base[part.role], self.base_thr[part.role]
            if part.threshold:
                for i, name in enumerate(part.names):
                    tc = thr[i, "cpg"]["survived_n"] or 0.0
                    tb_ = bthr[i, "nocpg"]["survived_n"] or 0.0
                    points[name] = {"threshold_n": tc, "threshold_gain_n": tc - tb_,
                                    "threshold_loss_n": max(0.0, tb_ - tc),
                                    "baseline_threshold_n": tb_}
                continue
            cm = self._metrics_of(part, got, "cpg")
            for i, name in enumerate(part.names):
                points[name] = grid_values(cm[i], base[i])
                if part.role == "claims":
                    claim_runs[name] = (cm[i], base[i])
                    support[name] = cm[i]["support"]
        result = {"points": points, "runs": runs}
        if self.study.claims is not None:
            cl = claims_of(self.study.claims.names, support, claim_runs)
            result["claims"] = cl
            result["claims_lost"] = sum(1 for t, ok in self.default_claims.items() if ok and not cl.get(t))
        return result
