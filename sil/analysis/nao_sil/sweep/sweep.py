#!/usr/bin/python3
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
"""

import argparse
import concurrent.futures as cf
import csv
import hashlib
import json
import math
import os
import re
import signal
import subprocess
import sys
import threading

from nao_sil.layout import ROOT
from nao_sil.sweep import worker

PROG = "sil-sweep"
CONTROLLERS = {"both": ("nocpg", "cpg"), "cpg": ("cpg",), "nocpg": ("nocpg",)}
PSEUDO = ("scenario", "push.direction_deg", "push.magnitude_n", "case")


class SweepError(Exception):
    pass


_CASE_KEYS = {}   # [cases] name -> its keys (a point's label names the case, not its values)


# ------------------------------------------------------------------------ the sweep file

_DECIMAL = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def _num(s, where):
    """A decimal number, the scenario files' one grammar (no hex, inf, nan or 1_000)."""
    if not _DECIMAL.fullmatch(s.strip()):
        raise SweepError("%s: '%s' is not a (decimal) number" % (where, s))
    try:
        v = float(s)
    except ValueError:
        raise SweepError("%s: '%s' is not a number" % (where, s))
    if not math.isfinite(v):
        raise SweepError("%s: '%s' is not finite" % (where, s))
    return v


def _fmt(v):
    """A number as sil-run reads it and as results.csv prints it (shortest exact repr)."""
    if isinstance(v, float) and v == int(v) and abs(v) < 1e15:
        return "%d" % int(v)
    return repr(v) if isinstance(v, float) else str(v)


def parse_values(text, where):
    """`a, b, c` (items separated by commas; a vector item is three numbers with spaces) or
    `START:STOP:STEP` (numbers from START to STOP inclusive, STEP > 0)."""
    text = text.strip()
    m = re.fullmatch(r"([-+0-9.eE]+)\s*:\s*([-+0-9.eE]+)\s*:\s*([-+0-9.eE]+)", text)
    if m:
        a, b, st = (_num(x, where) for x in m.groups())
        if st <= 0:
            raise SweepError("%s: range step must be > 0" % where)
        if b < a:
            raise SweepError("%s: range stop %g is below its start %g" % (where, b, a))
        n = int(math.floor((b - a) / st + 1e-9)) + 1
        if n > 100000:
            raise SweepError("%s: range has %d values (at most 100000)" % (where, n))
        return [_fmt(round(a + i * st, 12)) for i in range(n)]
    items = [x.strip() for x in text.split(",")]
    if not text or any(not x for x in items):
        raise SweepError("%s: empty value in the list" % where)
    return items


def _same_value(v):
    """What makes two axis values the same point: the numbers of a number or vector value
    (`5`, `5.0` and `5e0` are one value), else the text."""
    try:
        return tuple(float(x) for x in v.replace(",", " ").split())
    except ValueError:
        return v


def _no_repeats(vals, key, where):
    seen = {}
    for v in vals:
        k = _same_value(v)
        if k in seen:
            raise SweepError("%s: %s lists the same value twice (%s, %s): its points would run "
                             "twice" % (where, key, seen[k], v))
        seen[k] = v


class Sweep:
    def __init__(self, path, extra=()):
        """extra: names of further sections the file may hold, left to the caller (a study
        file of sil-tune is a sweep file with its own sections: sil/analysis/sil-tune)."""
        self.path = path
        self.extra = tuple(extra)
        self.name = os.path.splitext(os.path.basename(path))[0]
        self.scenario = None
        self.controllers = CONTROLLERS["both"]
        self.sets = []          # (key, value, line)
        self.axes = []          # (key, [values], line)
        self.threshold = None   # {"low_n", "high_n", "resolution_n", "line"}
        self.cases = []         # (name, {key: value}, line): [cases], one point each
        self.lines = {}         # key -> line, for sil-sim's messages
        self._read()

    def where(self, line):
        return "%s:%d" % (self.path, line) if line else "%s: --set" % self.path

    def add_set(self, text):
        """--set section.key=value from the command line: one more [set] key."""
        key, eq, val = (x.strip() for x in text.partition("="))
        if not eq or not val or not re.fullmatch(r"[a-z_]+(\.[A-Za-z0-9_.-]+)+", key):
            raise SweepError("%s: --set %s: expected section.key=value" % (PROG, text))
        if key == "cpg.enabled":
            raise SweepError("%s: --set %s: cpg.enabled is set by [sweep] controllers" % (PROG, text))
        if self.lines.get(key) == 0:
            raise SweepError("%s: --set %s: %s is given twice" % (PROG, text, key))
        clash = self.lines.get(key) or next((ln for _, ov, ln in self.cases if key in ov), None)
        if clash:
            raise SweepError("%s: --set %s: line %d sets %s already" % (self.path, text, clash, key))
        self.lines[key] = 0
        self.sets.append((key, val, 0))

    def _read(self):
        try:
            with open(self.path, encoding="utf-8") as f:
                text = f.read()
        except (OSError, UnicodeDecodeError) as e:
            raise SweepError("%s: cannot read: %s" % (self.path, e))
        if text.startswith("\ufeff"):   # a UTF-8 byte-order mark, as scenario files allow
            text = text[1:]
        section, seen, sections = None, {}, {}
        thr = {}
        for ln, raw in enumerate(text.splitlines(), 1):
            line = re.sub(r"(^|\s)[;#].*$", "", raw).strip()
            if not line:
                continue
            w = self.where(ln)
            m = re.fullmatch(r"\[([a-z_]+)\]", line)
            if m:
                section = m.group(1)
                if section not in ("sweep", "set", "axes", "threshold", "cases") + self.extra:
                    raise SweepError("%s: unknown section [%s] (known: %s)" % (w, section, ", ".join(
                        "[%s]" % x for x in ("sweep", "set", "axes", "cases", "threshold") + self.extra)))
                if section in sections:
                    raise SweepError("%s: duplicate section [%s] (first at line %d)" % (
                        w, section, sections[section]))
                sections[section] = ln
                if section == "threshold":
                    thr["line"] = ln
                continue
            if section in self.extra:
                continue
            if section is None:
                raise SweepError("%s: key outside a section" % w)
            if "=" not in line:
                raise SweepError("%s: expected key = value" % w)
            key, _, val = (x.strip() for x in line.partition("="))
            if (section, key) in seen:
                raise SweepError("%s: duplicate key %s (first at line %d)" % (w, key, seen[section, key]))
            seen[section, key] = ln
            if not val:
                raise SweepError("%s: %s has no value" % (w, key))
            if section == "cases":
                self._case(key, val, ln)
            elif section == "sweep":
                if key == "name":
                    if not re.fullmatch(r"[A-Za-z0-9_.-]+", val):
                        raise SweepError("%s: name may hold letters, digits, '_', '-', '.'" % w)
                    self.name = val
                elif key == "scenario":
                    self.scenario = (self._scenario_path(val, w), ln)
                elif key == "controllers":
                    if val not in CONTROLLERS:
                        raise SweepError("%s: controllers must be both, cpg or nocpg" % w)
                    self.controllers = CONTROLLERS[val]
                else:
                    raise SweepError("%s: unknown key %s in [sweep] (known: name, scenario, "
                                     "controllers)" % (w, key))
            elif section in ("set", "axes"):
                if not re.fullmatch(r"[a-z_]+(\.[A-Za-z0-9_.-]+)+|scenario", key):
                    raise SweepError("%s: '%s' is not section.key" % (w, key))
                if key in ("cpg.enabled",):
                    raise SweepError("%s: cpg.enabled is set by [sweep] controllers" % w)
                if key in self.lines:
                    raise SweepError("%s: %s is already given at line %d" % (w, key, self.lines[key]))
                self.lines[key] = ln
                if section == "set":
                    if key == "scenario":
                        raise SweepError("%s: the base scenario is [sweep] scenario or an axis" % w)
                    self.sets.append((key, val, ln))
                else:
                    vals = parse_values(val, w)
                    if key == "scenario":
                        vals = [self._scenario_path(v, w) for v in vals]
                    elif key in ("push.direction_deg", "push.magnitude_n"):
                        for v in vals:
                            _num(v, w)
                    _no_repeats(vals, key, w)
                    self.axes.append((key, vals, ln))
            else:
                if key not in ("low_n", "high_n", "resolution_n"):
                    raise SweepError("%s: unknown key %s in [threshold] (known: low_n, high_n, "
                                     "resolution_n)" % (w, key))
                thr[key] = (_num(val, w), ln)
        keys = [k for k, _, _ in self.axes] + [k for k, _, _ in self.sets]
        has_scen_axis = "scenario" in keys
        for name, ov, ln in self.cases:
            for k in ov:
                if k in self.lines:
                    raise SweepError("%s: case %s sets %s, which line %d sets for every run"
                                     % (self.where(ln), name, k, self.lines[k]))
            if self.scenario is None and not has_scen_axis and "scenario" not in ov:
                raise SweepError("%s: case %s has no scenario (and there is no [sweep] scenario)"
                                 % (self.where(ln), name))
        ckeys = [k for _, ov, _ in self.cases for k in ov]
        keys += ckeys
        if self.cases and "scenario" in ckeys:
            has_scen_axis = True
        if "cases" in sections and not self.cases:
            raise SweepError("%s: [cases] has no case" % self.where(sections["cases"]))
        if self.scenario is None and not has_scen_axis:
            raise SweepError("%s: no base scenario: give [sweep] scenario or a scenario axis" % (
                self.where(sections.get("sweep", max(1, len(text.splitlines()))))))
        if self.scenario is not None and "scenario" in self.lines:
            raise SweepError("%s: scenario is both [sweep] scenario and an axis (line %d)" % (
                self.where(self.lines["scenario"]), self.scenario[1]))
        if "push.force_n" in keys and ("push.direction_deg" in keys or "push.magnitude_n" in keys):
            raise SweepError("%s: push.force_n and push.direction_deg/magnitude_n exclude each other"
                             % self.where(self._line_of("push.force_n")))
        if "push.magnitude_n" in keys and "push.direction_deg" not in keys:
            raise SweepError("%s: push.magnitude_n needs push.direction_deg"
                             % self.where(self._line_of("push.magnitude_n")))
        if "threshold" in sections:
            w = self.where(thr["line"])
            for k in ("low_n", "high_n", "resolution_n"):
                if k not in thr:
                    raise SweepError("%s: [threshold] needs %s" % (w, k))
            lo, hi, res = thr["low_n"][0], thr["high_n"][0], thr["resolution_n"][0]
            if not 0 <= lo < hi:
                raise SweepError("%s: need 0 <= low_n < high_n" % self.where(thr["high_n"][1]))
            if not 0 < res <= hi - lo:
                raise SweepError("%s: need 0 < resolution_n <= high_n - low_n" % self.where(thr["resolution_n"][1]))
            if "push.direction_deg" not in keys:
                raise SweepError("%s: a threshold sweep needs a push.direction_deg axis (or [set] key)" % w)
            if "push.magnitude_n" in keys or "push.force_n" in keys:
                raise SweepError("%s: a threshold sweep searches the force: no push.magnitude_n or "
                                 "push.force_n" % w)
            n = int(math.ceil((hi - lo) / res - 1e-9))
            self.threshold = {"low_n": lo, "high_n": hi, "resolution_n": res, "steps": n}

    def _line_of(self, key):
        if key in self.lines:
            return self.lines[key]
        return next(ln for _, ov, ln in self.cases if key in ov)

    def _case(self, name, text, ln):
        """`NAME = key = value, key = value, ...`: one point with these values (a vector value
        is three numbers with spaces, as in [axes]); the cases are combined with the axes."""
        w = self.where(ln)
        if not re.fullmatch(r"[A-Za-z0-9_.+-]+", name):
            raise SweepError("%s: case name may hold letters, digits, '_', '.', '+', '-'" % w)
        ov = {}
        for item in (x.strip() for x in text.split(",")):
            if "=" not in item:
                raise SweepError("%s: case %s: expected key = value, got '%s'" % (w, name, item))
            k, _, v = (x.strip() for x in item.partition("="))
            if not re.fullmatch(r"[a-z_]+(\.[A-Za-z0-9_.-]+)+|scenario", k):
                raise SweepError("%s: case %s: '%s' is not section.key" % (w, name, k))
            if k == "cpg.enabled":
                raise SweepError("%s: cpg.enabled is set by [sweep] controllers" % w)
            if not v:
                raise SweepError("%s: case %s: %s has no value" % (w, name, k))
            if k in ov:
                raise SweepError("%s: case %s gives %s twice" % (w, name, k))
            if k == "scenario":
                v = self._scenario_path(v, w)
            elif k in ("push.direction_deg", "push.magnitude_n"):
                _num(v, w)
            ov[k] = v
        self.cases.append((name, ov, ln))
        _CASE_KEYS[name] = tuple(ov)

    def case_line(self, name):
        return next(ln for n, _, ln in self.cases if n == name)

    def _scenario_path(self, val, where):
        for base in (os.path.dirname(os.path.abspath(self.path)), ROOT):
            p = os.path.normpath(os.path.join(base, val))
            if os.path.isfile(p):
                rel = os.path.relpath(p, ROOT)
                if rel.startswith(".."):
                    raise SweepError("%s: scenario %s is outside the repository" % (where, val))
                return rel
        raise SweepError("%s: no scenario %s" % (where, val))

    def points(self):
        """Every combination of the cases and the axes (the cases vary slowest, then the first
        axis): [{key: value}] ("case": the case's name)."""
        pts = [dict(ov, case=name) for name, ov, _ in self.cases] or [{}]
        for key, vals, _ in self.axes:
            pts = [dict(p, **{key: v}) for p in pts for v in vals]
        return pts


# ------------------------------------------------------------------------ resolving a run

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
            sets.append("push.force_n=%s %s %s" % (_fmt(fx), _fmt(fy), _fmt(float(base[2]))))
            row["push.magnitude_n"] = _fmt(float(magnitude))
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


# ------------------------------------------------------------------------ running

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
        if job["key"] is None:
            p = os.path.join(self.index_dir, job["prekey"])
            if os.path.exists(p):
                with open(p) as f:
                    key = f.read().strip()
                c = self.cached_result(key)
                if c is not None:
                    job["key"], job["resolved"] = key, c["scenario"]
        c = self.cached_result(job["key"]) if job["key"] else None
        if c is not None:
            self.cached += 1
            if self.bar is not None:
                self.bar.update(1)
            return c
        keep = os.path.join(self.out, "run_dirs") if self.keep else None
        spec = {"key": job["key"], "scenario": job["scenario"], "sets": job["sets"],
                "check": job["key"] is None, "keep_root": keep, "inproc": self.inproc}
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
    return rows, failed, thr


# ------------------------------------------------------------------------ outputs

def outcome(resolved, m):
    if m["fell"]:
        return "fell"
    if resolved.get("support") != "double" and m["swing_foot_touchdown"]:
        return "touchdown"
    return "up"


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, float):
        return "%.6g" % v
    return str(v)


def atomic_write(path, text):
    with open(path + ".tmp", "w", newline="") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


def table_rows(sweep, points, rows):
    ckeys = []
    for name, ov, _ in sweep.cases:
        ckeys += [k for k in ov if k not in ckeys]
    axes = (["case"] if sweep.cases else []) + ckeys + [k for k, _, _ in sweep.axes]
    extra = ["push.magnitude_n"] if "push.direction_deg" in axes + [k for k, _, _ in sweep.sets] \
        and "push.magnitude_n" not in axes else []
    out = []
    order = {c: n for n, c in enumerate(("nocpg", "cpg"))}
    for i, c, job, ans in sorted(rows, key=lambda r: (r[0], order[r[1]],
                                                       float(r[2]["row"].get("push.magnitude_n", 0)))):
        r = {"point": i, "controller": c}
        for k in axes:
            r[k] = points[i].get(k, "")
        for k in extra:
            r[k] = job["row"].get(k, "")
        rs = job["resolved"]
        p = rs.get("push") or {}
        r["force_n"] = " ".join(_cell(float(x)) for x in (p.get("force_n") or []))
        r["support"] = rs.get("support")
        r["profile"] = (rs.get("model") or {}).get("profile")
        r["outcome"] = outcome(rs, ans["metrics"])
        r["survived"] = survives(rs, ans["metrics"])
        for k in worker.METRICS:
            r[k] = ans["metrics"][k]
        r["scenario_key"] = job["key"]
        out.append(r)
    return out


def write_tables(out, sweep, points, trows, thr, build):
    cols = list(trows[0].keys()) if trows else ["point", "controller"]
    lines = [",".join(cols)]
    for r in trows:
        lines.append(",".join('"%s"' % _cell(r[k]) if "," in _cell(r[k]) else _cell(r[k]) for k in cols))
    atomic_write(os.path.join(out, "results.csv"), "\n".join(lines) + "\n")
    doc = {"sweep": sweep.name, "file": os.path.relpath(os.path.abspath(sweep.path), ROOT),
           "build": build, "controllers": list(sweep.controllers),
           "axes": {k: v for k, v, _ in sweep.axes}, "set": {k: v for k, v, _ in sweep.sets},
           "cases": {n: ov for n, ov, _ in sweep.cases},
           "threshold": sweep.threshold, "runs": trows}
    if thr is not None:
        doc["thresholds"] = threshold_rows(sweep, points, thr)
        tr = doc["thresholds"]
        tc = list(tr[0].keys()) if tr else []
        atomic_write(os.path.join(out, "thresholds.csv"), "\n".join(
            [",".join(tc)] + [",".join(_cell(r[k]) for k in tc) for r in tr]) + "\n")
    atomic_write(os.path.join(out, "results.json"), json.dumps(doc, indent=1) + "\n")
    return doc


def threshold_rows(sweep, points, thr):
    out = []
    for (i, c) in sorted(thr, key=lambda k: (k[0], ("nocpg", "cpg").index(k[1]))):
        r = {"point": i, "controller": c}
        r.update(points[i])
        r.update(thr[i, c])
        out.append(r)
    return out


def _label(pt, skip=()):
    if "case" in pt:
        rest = dict((k, v) for k, v in pt.items() if k != "case" and k not in _CASE_KEYS.get(pt["case"], ()))
        return pt["case"] + (" (%s)" % _label(rest, skip) if rest else "")
    return ", ".join("%s=%s" % (k if k != "scenario" else "scenario",
                                os.path.basename(v)[:-4] if k == "scenario" else v)
                     for k, v in pt.items() if k not in skip) or "base"


def summary(out, sweep, points, trows, thr, failed, build):
    L = ["# Sweep %s" % sweep.name, ""]
    L.append("Sweep file `%s`; build `%s`; controllers: %s." % (
        os.path.relpath(os.path.abspath(sweep.path), ROOT), build,
        ", ".join({"cpg": "with the CPG", "nocpg": "without the CPG"}[c] for c in sweep.controllers)))
    if sweep.scenario:
        L.append("Base scenario `%s`." % sweep.scenario[0])
    for k, v, _ in sweep.sets:
        L.append("- set `%s = %s`" % (k, v))
    if sweep.cases:
        L.append("- %d cases (`[cases]`), each a point" % len(sweep.cases))
    for k, v, _ in sweep.axes:
        L.append("- axis `%s`: %s" % (k, ", ".join(v) if len(v) <= 12 else "%s .. %s (%d values)" % (v[0], v[-1], len(v))))
    L += ["", "%d runs in results.csv, %d failed runs." % (len(trows), len(failed)), ""]
    for i, c, job, ans in failed:
        L.append("- failed: point %d (%s), %s: %s" % (i, _label(points[i]), c, ans.get("error")))
    if thr is not None:
        t = sweep.threshold
        L += ["## Largest survivable force (N)", "",
              "Bisection between %g and %g N to a resolution of %g N; survives = no fall, and in single support no "
              "swing-foot touchdown either. `>= high` survives the largest force tried; `< low` falls "
              "at the smallest." % (t["low_n"], t["high_n"], t["resolution_n"]), "",
              "| point | without CPG | with CPG | runs |", "|---|---|---|---|"]

        def show(e):
            if e is None:
                return "-"
            if e["status"] == "survives high_n":
                return ">= %g" % e["survived_n"]
            if e["status"] == "falls at low_n":
                return "< %g" % t["low_n"]
            if e["status"] == "failed run":
                return "failed"
            return "%g" % e["survived_n"]
        for i, pt in enumerate(points):
            a, b = thr.get((i, "nocpg")), thr.get((i, "cpg"))
            L.append("| %s | %s | %s | %d |" % (_label(pt), show(a), show(b),
                                                 sum(e["runs"] for e in (a, b) if e)))
    elif set(sweep.controllers) == {"cpg", "nocpg"}:
        from nao_sil.report import report
        by = {(r["point"], r["controller"]): r for r in trows}
        L += ["## With and without the CPG", "",
              "| point | without CPG | with CPG | backward swing without / with (rad) | settle without / with (s) | verdict |",
              "|---|---|---|---|---|---|"]
        worse = better = motion = 0
        for i, pt in enumerate(points):
            n, y = by.get((i, "nocpg")), by.get((i, "cpg"))
            if not n or not y:
                L.append("| %s | failed | | | | |" % _label(pt))
                continue
            w, b, wm = report.worse(n, y), report.worse(y, n), report.worse_motion(n, y)
            worse, better, motion = worse + w, better + b, motion + bool(wm)
            st = lambda r: "never" if r["settle_time_s"] is None else "%.2f" % r["settle_time_s"]
            L.append("| %s | %s | %s | %.3f / %.3f | %s / %s | %s |" % (
                _label(pt), n["outcome"], y["outcome"], n["backward_swing_mag_rad"] or 0,
                y["backward_swing_mag_rad"] or 0, st(n), st(y),
                "**worse**" if w else ("better" if b else ("motion: " + wm if wm else ""))))
        L += ["", "%d points: %d worse with the CPG (a fall or touchdown the baseline did not have), "
              "%d better, %d worse in backward swing or settle time." % (len(points), worse, better, motion)]
    figs = sorted(f for f in os.listdir(out) if f.endswith(".png"))
    if figs:
        L += ["", "## Figures", ""] + ["![%s](%s)" % (f[:-4], f) for f in figs]
    atomic_write(os.path.join(out, "summary.md"), "\n".join(L) + "\n")


def _save(plt, fig, out, name):
    """Write fig to out/name through a temporary file, close it; the path written."""
    p = os.path.join(out, name)
    fig.savefig(p + ".tmp.png", dpi=110)
    os.replace(p + ".tmp.png", p)
    plt.close(fig)
    return p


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


def figures(out, sweep, points, trows, thr):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    written = []
    axes = [k for k, v, _ in sweep.axes if len(v) > 1]
    style = {"nocpg": ("tab:red", "without CPG"), "cpg": ("tab:blue", "with CPG")}
    if thr is not None and "push.direction_deg" in axes:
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
                col, lab = style[c]
                wide = c == "nocpg"   # drawn first and wider, so that equal lines both show
                ax.plot(a + a[:1], f + f[:1], "-o", color=col, label=lab, ms=6 if wide else 3,
                        lw=3.5 if wide else 1.3, alpha=0.75 if wide else 1.0)
            ax.set_theta_zero_location("N")   # +x (forward) up
            ax.set_theta_direction(1)         # +y (left) to the left
            title = "%s support" % sup
            if others:
                title += "\n" + _label(dict(zip(others, g)))
            ax.set_title(title, fontsize=9)
        axs[0][0].legend(loc="upper left", bbox_to_anchor=(-0.25, 1.12), fontsize=8)
        t = sweep.threshold
        fig.suptitle("Largest survivable push (N) against its direction (0 deg = +x forward, "
                     "90 deg = +y left); bisection to %g N" % t["resolution_n"], fontsize=9)
        fig.tight_layout(rect=(0, 0, 1, 0.93))
        written.append(_save(plt, fig, out, "push_recovery_map.png"))
    if thr is None and len(axes) >= 1:
        ax_x = axes[0]
        ax_y = axes[1] if len(axes) > 1 else None
        xs = [v for k, v, _ in sweep.axes if k == ax_x][0]
        ys = [v for k, v, _ in sweep.axes if k == ax_y][0] if ax_y else [""]
        rest = [k for k in axes[2:]]
        sel = [r for r in trows if all(points[r["point"]][k] == [v for kk, v, _ in sweep.axes if kk == k][0][0]
                                       for k in rest)]
        code = {"up": 0, "touchdown": 1, "fell": 2}
        grid = {}
        for r in sel:
            pt = points[r["point"]]
            grid[r["controller"], pt[ax_x], pt.get(ax_y, "")] = r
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
            _heat_axes(ax, xs, ys, ax_x, ax_y, style[c][1])
        from matplotlib.patches import Patch
        fig.legend(handles=[Patch(color=cmap(i), label=l) for l, i in code.items()],
                   loc="lower center", ncol=3, fontsize=8)
        fig.suptitle("Outcome" + (" (%s at its first value)" % ", ".join(rest) if rest else ""), fontsize=9)
        fig.tight_layout(rect=(0, 0.08, 1, 0.92))
        written.append(_save(plt, fig, out, "outcome_map.png"))
        if set(ctls) == {"cpg", "nocpg"}:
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
            written.append(_save(plt, fig, out, "backward_swing_diff.png"))
    return written


# ------------------------------------------------------------------------ main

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


def worse_points(sweep, points, trows, thr):
    """Labels of the points where the CPG does worse than the baseline: a grid point whose
    run with the CPG falls or touches down where the run without does not
    (report.worse), or a threshold point where the CPG survives a smaller force."""
    if set(sweep.controllers) != {"cpg", "nocpg"}:
        return []
    out = []
    if thr is not None:
        for i, pt in enumerate(points):
            a, b = thr.get((i, "nocpg")), thr.get((i, "cpg"))
            if not a or not b or "failed run" in (a["status"], b["status"]):
                continue
            if (b["survived_n"] or -1.0) < (a["survived_n"] or -1.0):
                out.append(_label(pt))
        return out
    from nao_sil.report import report
    by = {(r["point"], r["controller"]): r for r in trows}
    for i, pt in enumerate(points):
        n, y = by.get((i, "nocpg")), by.get((i, "cpg"))
        if n and y and report.worse(n, y):
            out.append(_label(pt))
    return out


EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_WORSE, EXIT_INTERRUPTED = 0, 1, 2, 4, 130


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


def main(argv=None):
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
    a = ap.parse_args(argv)
    if a.jobs < 1:
        ap.error("--jobs must be >= 1")
    if not a.connect_timeout > 0:
        ap.error("--connect-timeout must be > 0")
    # SIGINT and SIGTERM stop the sweep (an inherited "ignore SIGINT", as a script's
    # background job has, is kept)
    old = {sg: signal.signal(sg, _on_signal) for sg in (signal.SIGINT, signal.SIGTERM)
           if signal.getsignal(sg) is not signal.SIG_IGN}
    runner = client = None
    try:
        try:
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
            out = a.out or os.path.join(ROOT, "build", "sweep", sweep.name)
            check_out(out)
            for f in ("sil-sim", "sil-ctl"):
                if not os.access(os.path.join(worker.bin_dir(), f), os.X_OK):
                    raise SweepError("%s: %s not built (make)" % (PROG, os.path.join(worker.bin_dir(), f)))
            if a.scheduler:
                client = connect(a.scheduler, a.connect_timeout)
            build = worker.build_id()
            res = Resolver(sweep, build)
            points = sweep.points()
            # Resolve every starting run first (sil-sim --check, --jobs at a time): a bad value
            # stops the sweep before anything runs. Bisection runs are resolved by their worker.
            first = []
            for pt in points:
                for c in sweep.controllers:
                    if sweep.threshold:
                        if sweep.threshold["low_n"] > 0:
                            first.append((pt, c, sweep.threshold["low_n"]))
                        first.append((pt, c, sweep.threshold["high_n"]))
                    else:
                        first.append((pt, c))
            res.resolve_all(first, a.jobs if not a.scheduler else (os.cpu_count() or 1))
            try:
                os.makedirs(out, exist_ok=True)
            except OSError as e:
                raise SweepError("%s: --out %s: cannot create it: %s" % (PROG, out, e.strerror))
            worker.remove_stale()   # the folders of runs whose sweep was killed
            if sweep.threshold:
                per = (1 if sweep.threshold["low_n"] == 0 else 2) + math.ceil(math.log2(max(1, sweep.threshold["steps"])))
                total = len(points) * len(sweep.controllers) * per
            else:
                total = len(points) * len(sweep.controllers)
            runner = Runner(out, a.jobs, client, a.keep_runs, build, total,
                            not a.no_progress and sys.stderr.isatty(), max(0, a.retries),
                            inproc=a.transport == "inproc")
        except SweepError as e:
            sys.stderr.write("%s\n" % e)
            return EXIT_INPUT
        try:
            if sweep.threshold:
                rows, failed, thr = run_threshold(sweep, res, runner, points)
            else:
                (rows, failed), thr = run_grid(sweep, res, runner, points), None
        except Interrupted as e:
            for sg in old:
                signal.signal(sg, signal.SIG_IGN)   # a second ^C does not cut the stop short
            runner.stop()
            sys.stderr.write("%s: interrupted (%s): %d runs done are kept in %s (a rerun resumes "
                             "from them), %d stopped\n" % (
                                 PROG, signal.Signals(e.args[0]).name, runner.ran + runner.cached,
                                 os.path.join(os.path.relpath(out, os.getcwd()), "runs"),
                                 runner.interrupted))
            return 128 + e.args[0]
        trows = table_rows(sweep, points, rows)
        write_tables(out, sweep, points, trows, thr, build)
        figures(out, sweep, points, trows, thr)
        summary(out, sweep, points, trows, thr, failed, build)
    except Interrupted as e:   # before the runs started (resolving, connecting), or writing
        sys.stderr.write("%s: interrupted (%s)%s\n" % (
            PROG, signal.Signals(e.args[0]).name,
            " before any run started" if runner is None else " while writing the outputs"))
        return 128 + e.args[0]
    finally:
        for sg in old:
            signal.signal(sg, signal.SIG_IGN)   # a second ^C does not cut the stop short
        if runner is not None:
            runner.close()
        elif client is not None:
            client.close()
        for sg, h in old.items():
            signal.signal(sg, h)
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


if __name__ == "__main__":
    sys.exit(main())
