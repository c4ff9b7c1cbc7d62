"""The largest survivable push per point and controller (a sweep's [threshold]): bisection on a
grid of resolution_n steps, every run through the Runner (sweep/runners.py)."""

from nao_sil.sweep.resolve import survives
from nao_sil.sweep.runners import result_ok


def run_threshold(sweep, res, runner, points):
    """Bisection per point and controller on a grid of resolution_n steps: index 0 (low_n)
    and index N (high_n) first, then the middle of the bracket until it is one step wide.
    Assumes that a controller that survives a force survives every smaller one."""
    t = sweep.threshold
    force = lambda i: min(t["high_n"], t["low_n"] + i * t["resolution_n"])
    chains = {}
    for i, _ in enumerate(points):
        for c in sweep.controllers:
            chains[i, c] = {"lo": None, "hi": None, "outcome": {}, "done": False, "error": None}
    rows, failed, ready = [], [], []

    def launch(i, c, idx):
        job = res.resolve(points[i], c, force(idx), check=False)   # the worker checks it
        ans = runner.submit(job, (i, c, idx))
        if ans is not None:
            ready.append((job, (i, c, idx), ans))

    def advance(i, c):
        ch = chains[i, c]
        o = ch["outcome"]
        if ch["error"] or ch["done"]:
            return
        if 0 not in o or t["steps"] not in o:
            return   # waiting for an end
        if not o[0]:
            ch["done"] = True   # fails at low_n
            return
        if o[t["steps"]]:
            ch["done"] = True   # survives high_n
            return
        lo = max(k for k, v in o.items() if v)
        hi = min(k for k, v in o.items() if not v)
        if hi - lo <= 1:
            ch["done"] = True
            return
        mid = (lo + hi) // 2
        if mid not in o:
            launch(i, c, mid)

    for (i, c) in sorted(chains):
        if t["low_n"] == 0:
            chains[i, c]["outcome"][0] = True   # no push: nothing to survive, nothing run
        else:
            launch(i, c, 0)
        launch(i, c, t["steps"])
    while ready or runner.pending:
        batch, ready[:] = list(ready), []
        if not batch:
            batch = runner.collect()
        for job, (i, c, idx), ans in batch:
            ch = chains[i, c]
            if not result_ok(ans):
                failed.append((i, c, job, ans))
                ch["error"] = ans.get("error")
                continue
            rows.append((i, c, job, ans))
            ch["outcome"][idx] = survives(job["resolved"], ans["metrics"])
        for (i, c) in sorted(set((b[1][0], b[1][1]) for b in batch)):
            advance(i, c)
    return rows, failed, _verdicts(chains, rows, t, force)


def _verdicts(chains, rows, t, force):
    """Per (point, controller): status, the largest force survived, the smallest failed, runs."""
    thr = {}
    for (i, c), ch in chains.items():
        o = ch["outcome"]
        ok = [k for k, v in o.items() if v]
        bad = [k for k, v in o.items() if not v]
        if ch["error"] or not ch["done"]:
            status = "failed run"
        elif not o[0]:
            status = "falls at low_n"
        elif o[t["steps"]]:
            status = "survives high_n"
        else:
            status = "bracketed"
        thr[i, c] = {"status": status,
                     "survived_n": force(max(ok)) if ok else None,
                     "failed_n": force(min(bad)) if bad else None,
                     "runs": sum(1 for r in rows if r[0] == i and r[1] == c)}
    return thr
