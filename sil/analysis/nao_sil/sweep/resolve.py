"""A sweep's runs resolved (docs/sil.md "Sweeps"): point + controller (+ force) -> the sil-run
arguments, the resolved scenario (sil-sim --check) and the run's key; what a run's metrics mean
for a push (survives, outcome)."""

import concurrent.futures as cf
import hashlib
import json
import math
import os

from nao_sil.layout import ROOT
from nao_sil.sweep import worker
from nao_sil.sweep.spec import PSEUDO, SweepError, fmt


class Resolver:
    """Point + controller (+ force magnitude) -> sil-run arguments, resolved scenario, key."""

    def __init__(self, sweep, build):
        self.sweep, self.build = sweep, build
        self.cache = {}
        self.texts = {}

    def _check(self, scen, sets, point=None):
        ok, out = worker.check(scen, sets)
        if not ok:
            line = self._blame(out, point)
            raise SweepError("%s: %s (sil-sim --check %s %s)" % (
                self.sweep.where(line), out, scen, " ".join("--set " + s for s in sets)))
        return out

    def _blame(self, msg, point=None):
        """The sweep file's line that the sil-sim message is about."""
        case = (point or {}).get("case")
        if case is not None:
            ov = dict(next(o for n, o, _ in self.sweep.cases if n == case))
            for key in sorted(ov, key=lambda k: -len(k)):
                if key in msg:
                    return self.sweep.case_line(case)
        for key, line in sorted(self.sweep.lines.items(), key=lambda kv: -len(kv[0])):
            if key in msg:
                return line
        if "push.force_n" in msg and "push.direction_deg" in self.sweep.lines:
            return self.sweep.lines["push.direction_deg"]
        if case is not None:
            return self.sweep.case_line(case)
        return (self.sweep.scenario or (None, 1))[1]

    def prekey(self, scen, sets):
        """The run's arguments (the scenario file's bytes and the --set list) and the build:
        what decides its resolved scenario, known without running sil-sim --check."""
        if scen not in self.texts:
            with open(os.path.join(ROOT, scen), "rb") as f:
                self.texts[scen] = hashlib.sha256(f.read()).hexdigest()
        blob = json.dumps([scen, self.texts[scen], sets, self.build])
        return hashlib.sha256(blob.encode()).hexdigest()[:20]

    def resolve_all(self, items, jobs):
        """resolve(*item) for every item, the sil-sim --check runs `jobs` at a time; the first
        bad item (in the given order) raises its SweepError."""
        ex = cf.ThreadPoolExecutor(max_workers=max(1, jobs))
        try:
            futs = [ex.submit(self.resolve, *it) for it in items]
            return [f.result() for f in futs]
        finally:   # an error or an interrupt: the checks not started yet are dropped
            ex.shutdown(wait=True, cancel_futures=True)

    def base_push(self, scen, sets, point=None):
        """The base scenario's first push force (for a direction without a magnitude)."""
        k = ("base", scen, tuple(sets))
        if k not in self.cache:
            self.cache[k] = self._check(scen, sets, point)
        p = self.cache[k].get("push") or {}
        f = p.get("force_n")
        if not f:
            raise SweepError("%s: the base scenario %s has no [push]" % (
                self.sweep.where(self.sweep.lines.get("push.direction_deg", 1)), scen))
        return f

    def resolve(self, point, ctl, magnitude=None, check=True):
        """The job of a run. check=False: if this run was not resolved before, the job has no
        key yet (key None, prekey set) and the worker runs sil-sim --check itself."""
        sw = self.sweep
        scen = point.get("scenario") or sw.scenario[0]
        vals = dict((k, v) for k, v, _ in sw.sets)
        vals.update(point)
        sets = ["cpg.enabled=" + ("on" if ctl == "cpg" else "off")]
        for k, v in vals.items():
            if k not in PSEUDO:
                sets.append("%s=%s" % (k, v))
        row = {}
        if "push.direction_deg" in vals:
            fixed = [s for s in sets if not s.startswith("push.force_n=")]
            base = self.base_push(scen, fixed, point)
            a = math.radians(float(vals["push.direction_deg"]))
            if magnitude is None:
                magnitude = float(vals["push.magnitude_n"]) if "push.magnitude_n" in vals else \
                    math.hypot(base[0], base[1])
            # rounded to 1 uN so that the argument is short and the same on every machine
            fx, fy = (round(magnitude * math.cos(a), 6) + 0.0, round(magnitude * math.sin(a), 6) + 0.0)
            sets.append("push.force_n=%s %s %s" % (fmt(fx), fmt(fy), fmt(float(base[2]))))
            row["push.magnitude_n"] = fmt(float(magnitude))
        k = (scen, tuple(sets))
        job = {"scenario": scen, "sets": sets, "row": row, "prekey": self.prekey(scen, sets)}
        if k not in self.cache:
            if not check:
                return dict(job, key=None, resolved=None)
            self.cache[k] = self._check(scen, sets, point)
        resolved = dict(self.cache[k])
        resolved.pop("file", None)   # where the file lies is not what ran
        return dict(job, key=worker.run_key(resolved, self.build), resolved=resolved)


def survives(resolved, m):
    """No fall; in single support no swing-foot touchdown either."""
    if m["fell"]:
        return False
    return resolved.get("support") == "double" or not m["swing_foot_touchdown"]




def outcome(resolved, m):
    if m["fell"]:
        return "fell"
    if resolved.get("support") != "double" and m["swing_foot_touchdown"]:
        return "touchdown"
    return "up"

