"""Where a sweep's runs go (docs/sil.md "Sweeps"): a local thread pool over every core or a Dask
distributed cluster (worker.run_job either way), answered from the cache (DIR/runs/) first;
run_grid runs every point with every controller."""

import concurrent.futures as cf
import json
import os
import re
import sys
import threading

from nao_sil import layout
from nao_sil.sweep import worker
from nao_sil.sweep.spec import PROG, SweepError


class Runner:
    """Submits jobs to a local thread pool or a Dask cluster; answers from the cache first."""

    def __init__(self, out, jobs, client, keep_runs, build, progress_total, progress, retries=1,
                 inproc=True, shared=None):
        """client: a Dask client (connect()) or None for a local pool of jobs threads; shared:
        (executor, Dask client or None) that several runners submit to (sil-tune's trials run
        side by side); close() leaves them open."""
        self.inproc = inproc
        self.shared = shared
        self.out, self.keep, self.build, self.retries = out, keep_runs, build, retries
        self.tries = {}
        self.cache_dir = os.path.join(out, "runs")
        self.index_dir = os.path.join(self.cache_dir, "by_args")
        os.makedirs(self.index_dir, exist_ok=True)
        self.dask = None
        self.stopping = False
        self.interrupted = 0     # runs stopped by an interrupt (not results, not cached)
        if shared is not None:
            self.pool, self.client = shared
            if self.client is not None:
                import distributed
                self.dask = distributed
        elif client is not None:
            import distributed
            self.dask = distributed
            self.client = client
        else:
            self.pool = cf.ThreadPoolExecutor(max_workers=jobs)
        self.pending = {}
        self.ran = self.cached = 0
        self.bar = None
        if progress:
            from tqdm import tqdm
            self.bar = tqdm(total=progress_total, unit="run", desc=PROG, dynamic_ncols=True)

    def cached_result(self, key):
        p = os.path.join(self.cache_dir, key + ".json")
        if os.path.exists(p):
            with open(p) as f:
                return json.load(f)
        return None

    def submit(self, job, tag):
        """Returns the cached answer at once, or None after submitting (collect() gives it).
        A job without a key (not resolved yet) is looked up by its arguments (runs/by_args/:
        prekey -> key, written when such a run ends); if unknown, the worker resolves it."""
        # a run kept as a folder of the caller's naming (keep_dir) is answered from the cache
        # only while that folder holds it
        fresh = job.get("keep_dir") and not os.path.exists(layout.in_run(job["keep_dir"], layout.RUN_JSON))
        if job["key"] is None and not fresh:
            p = os.path.join(self.index_dir, job["prekey"])
            if os.path.exists(p):
                with open(p) as f:
                    key = f.read().strip()
                c = self.cached_result(key)
                if c is not None:
                    job["key"], job["resolved"] = key, c["scenario"]
        c = self.cached_result(job["key"]) if job["key"] and not fresh else None
        if c is not None:
            self.cached += 1
            if self.bar is not None:
                self.bar.update(1)
            return c
        keep = os.path.join(self.out, "run_dirs") if self.keep else None
        spec = {"key": job["key"], "scenario": job["scenario"], "sets": job["sets"],
                "check": job["key"] is None, "keep_root": keep, "inproc": self.inproc}
        if job.get("keep_dir"):
            spec["keep_dir"] = job["keep_dir"]   # a run folder of the caller's naming (plant-map)
        self._submit(spec, job, tag)
        return None

    def _submit(self, spec, job, tag):
        self.tries[job["prekey"]] = self.tries.get(job["prekey"], 0) + 1
        if self.dask:
            fut = self.client.submit(worker.run_job, spec, pure=False)
        else:
            fut = self.pool.submit(worker.run_job, spec)
        self.pending[fut] = (job, tag, spec)

    def collect(self, done=None):
        """Waits for at least one run (or takes the finished futures `done`); returns
        [(job, tag, answer)]."""
        if not self.pending:
            return []
        if done is not None:
            pass
        elif self.dask:
            done, _ = self.dask.wait(list(self.pending), return_when="FIRST_COMPLETED")
        else:
            done, _ = cf.wait(list(self.pending), return_when=cf.FIRST_COMPLETED)
        out = []
        for fut in done:
            job, tag, spec = self.pending.pop(fut)
            try:
                ans = fut.result()
            except Exception as e:
                ans = {"key": job["key"], "ok": False, "error": "%s: %s" % (type(e).__name__, e),
                       "build": None, "metrics": None}
            if ans.get("interrupted") or (self.stopping and not ans["ok"]):
                self.interrupted += 1   # stopped, not failed: no retry, no result
                continue
            if job["key"] is None and ans.get("resolved") is not None:
                if ans.get("build") == self.build:
                    job["key"], job["resolved"] = ans["key"], ans["resolved"]
                    p = os.path.join(self.index_dir, job["prekey"])
                    with open(_tmp(p), "w") as f:
                        f.write(ans["key"] + "\n")
                    os.replace(_tmp(p), p)
                elif ans["ok"]:
                    ans = dict(ans, ok=False, error="the worker's build %s is not this one %s"
                               % (ans["build"], self.build))
            if not ans["ok"] and self.tries[job["prekey"]] <= self.retries:
                # a bench failure (sil-run exit 1: a lockstep timeout on an overloaded
                # machine, a lost worker) is not a result: run it again
                sys.stderr.write("%s: run %s failed (%s); running it again\n" % (
                    PROG, job["key"] or job["prekey"], ans["error"]))
                self._submit(spec, job, tag)
                continue
            if job["key"] is None:   # its check failed in the worker: a failed run
                job["key"], job["resolved"] = "unresolved-" + job["prekey"], {}
            if ans["ok"]:
                if ans["build"] != self.build:
                    ans = dict(ans, ok=False, error="the worker's build %s is not this one %s"
                               % (ans["build"], self.build))
                else:
                    rec = {"key": job["key"], "build": self.build, "scenario": job["resolved"],
                           "metrics": ans["metrics"]}
                    p = os.path.join(self.cache_dir, job["key"] + ".json")
                    with open(_tmp(p), "w") as f:
                        json.dump(rec, f, sort_keys=True)
                    os.replace(_tmp(p), p)
                    ans = rec
                    ans["ok"] = True
            self.ran += 1
            if self.bar is not None:
                self.bar.update(1)
            out.append((job, tag, ans))
        return out

    def stop(self):
        """An interrupt: no run starts any more, the running ones are stopped (local pool:
        SIGINT to their sil-run; Dask: the queued tasks are cancelled, a running one ends
        on its worker), and every run that had finished is kept in the cache."""
        self.stopping = True
        if self.dask:
            live = list(self.pending)
            self.client.cancel(live)
            self.collect(done=[f for f in live if f.status in ("finished", "error")])
            self.interrupted += len(self.pending)
            self.pending.clear()
            return
        worker.interrupt()
        for fut in list(self.pending):
            fut.cancel()
        self.pool.shutdown(wait=True, cancel_futures=True)   # the running ones end in seconds
        self.collect(done=[f for f in self.pending if f.done() and not f.cancelled()])
        self.interrupted += len(self.pending)
        self.pending.clear()

    def close(self):
        if self.bar is not None:
            self.bar.close()
        if self.shared is not None:
            return
        if self.dask:
            self.client.close()
        else:
            self.pool.shutdown()


def _tmp(path):
    """A temporary name of path's own to this process and thread (runners of sil-tune's
    trials may write the same run's record at once; the bytes are the same)."""
    return "%s.%d-%d.tmp" % (path, os.getpid(), threading.get_ident())


def result_ok(ans):
    return ans.get("ok", True) and ans.get("metrics") is not None


def run_grid(sweep, res, runner, points, check=True):
    """Every point with every controller. Returns rows [(point index, ctl, job, answer)].
    check=False: a run not resolved before is resolved by its worker (as a bisection run)."""
    rows, failed = [], []
    for i, pt in enumerate(points):
        for c in sweep.controllers:
            job = res.resolve(pt, c, check=check)
            ans = runner.submit(job, (i, c))
            if ans is not None:
                rows.append((i, c, job, ans))
    while runner.pending:
        for job, (i, c), ans in runner.collect():
            (rows if result_ok(ans) else failed).append((i, c, job, ans))
    return rows, failed



def connect(scheduler, timeout_s):
    """A Dask client of the scheduler, within timeout_s, or SweepError (exit 2)."""
    if not re.fullmatch(r"(tcp|tls)://[^\s/]+:\d+/?", scheduler):
        raise SweepError("%s: --scheduler %s: expected tcp://HOST:PORT (or tls://HOST:PORT)"
                         % (PROG, scheduler))
    try:
        import distributed
    except ImportError:
        raise SweepError("%s: --scheduler needs Dask distributed (Debian python3-distributed; "
                         "make deps)" % PROG)
    try:
        client = distributed.Client(scheduler, timeout="%gs" % timeout_s)
    except Exception as e:   # OSError (nothing listening), TimeoutError, ValueError
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise SweepError("%s: cannot reach the Dask scheduler %s within %g s (--connect-timeout): %s"
                         % (PROG, scheduler, timeout_s, msg))
    try:
        if not client.ncores():
            raise SweepError("%s: the Dask cluster at %s has no workers" % (PROG, scheduler))
    except SweepError:
        client.close()
        raise
    return client



def add_pool_args(ap):
    """The options sil-sweep and sil-tune share: the output folder, where the runs go, retries."""
    ap.add_argument("--out")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="local runs at a time (default: every core)")
    ap.add_argument("--scheduler", help="tcp://HOST:PORT of a Dask distributed scheduler")
    ap.add_argument("--connect-timeout", type=float, default=5.0, metavar="S",
                    help="give up on the --scheduler after S seconds (default 5): exit 2")
    ap.add_argument("--retries", type=int, default=1,
                    help="run a failed run (bench failure, not a fall) again up to N times (default 1)")
    ap.add_argument("--no-progress", action="store_true")

