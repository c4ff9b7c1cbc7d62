#!/usr/bin/python3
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
"""

import argparse
import concurrent.futures as cf
import copy
import csv
import hashlib
import io
import json
import math
import os
import re
import subprocess
import sys
import threading
import warnings

from nao_sil.layout import ROOT
from nao_sil.sweep import worker
from nao_sil.sweep import sweep as sil_sweep
from nao_sil.sweep.sweep import SweepError  # noqa: E402

PROG = "sil-tune"
VERSION = "1.0"
STUDY_SECTIONS = ("study", "params", "objectives", "constraints", "validate")
DEFAULT_CLAIMS = "sil/tune/paper.sweep"
DEFAULT_HEADER = "firmware/ctl_gains.h"
SAMPLERS = ("tpe", "nsga2", "random")
AGGS = ("mean", "max", "min", "sum")
# Per training push, from its run with the CPG (c) and without (b); docs/tune.md.
GRID_QUANTITIES = ("swing_rad", "swing_ratio", "swing_excess_rad", "settle_s", "settle_excess_s",
                   "lean_rad", "worse", "better", "motion_worse", "fell", "touchdown")
THRESHOLD_QUANTITIES = ("threshold_n", "threshold_gain_n", "threshold_loss_n")
STUDY_QUANTITIES = ("claims_lost",)
SWING_FLOOR_RAD = 0.005   # swing_ratio: a baseline swing below this counts as this
# What a run's push is, for "pair_scan less the training cases": its resolved scenario
# without the keys that are not the push (where the file is, the plant, the gains, ...).
NOT_PUSH = ("file", "name", "description", "duration_s", "cpg_enabled", "controller", "model", "bench")


class TuneError(Exception):
    pass


def _optuna():
    warnings.filterwarnings("ignore", module="optuna")
    import optuna
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    return optuna


def _fmt(v):
    """A gain as --set gives it: six significant digits, the shortest form."""
    if isinstance(v, int):
        return "%d" % v
    return sil_sweep._fmt(float("%.6g" % v))


def _num(s, where):
    try:
        return sil_sweep._num(s, where)
    except SweepError as e:
        raise TuneError(str(e))


def sha256_file(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


# ------------------------------------------------------------------------ the study file

class Param:
    """One gain: `controller.NAME = LO : HI [log|int]` or `= choice A, B, ...`."""

    def __init__(self, key, text, where, line):
        self.line = line
        if key.startswith("cpg.") and key != "cpg.enabled":
            key = "controller." + key
        if not re.fullmatch(r"controller\.[a-z]+\.[a-z0-9_]+", key):
            raise TuneError("%s: '%s' is not controller.NAME or cpg.NAME (a gain of the "
                            "controller, as sil-run --set takes it)" % (where, key))
        if key == "controller.cpg.enabled":
            raise TuneError("%s: cpg.enabled is not a gain: every push runs with and without "
                            "the CPG" % where)
        self.key, self.name = key, key[len("controller."):]
        self.log = False
        self.kind = "float"
        self.choices = None
        m = re.fullmatch(r"choice\s+(.+)", text)
        if m:
            self.kind = "choice"
            self.choices = []
            for x in m.group(1).split(","):
                v = _num(x.strip(), where)
                if v in self.choices:
                    raise TuneError("%s: choice %s is given twice" % (where, x.strip()))
                self.choices.append(int(v) if v == int(v) else v)
            if len(self.choices) < 2:
                raise TuneError("%s: a choice needs at least two values" % where)
            self.lo, self.hi = min(self.choices), max(self.choices)
            return
        m = re.fullmatch(r"([^:\s]+)\s*:\s*([^:\s]+)(?:\s+(log|linear|int))?", text)
        if not m:
            raise TuneError("%s: expected LO : HI [log|linear|int] or choice A, B, ... (got '%s')"
                            % (where, text))
        self.lo, self.hi = _num(m.group(1), where), _num(m.group(2), where)
        scale = m.group(3) or "linear"
        if not self.lo < self.hi:
            raise TuneError("%s: need LO < HI (got %g : %g)" % (where, self.lo, self.hi))
        if scale == "log":
            if self.lo <= 0:
                raise TuneError("%s: a log scale needs LO > 0 (got %g)" % (where, self.lo))
            self.log = True
        elif scale == "int":
            if self.lo != int(self.lo) or self.hi != int(self.hi):
                raise TuneError("%s: an int range needs whole bounds" % where)
            self.kind = "int"
            self.lo, self.hi = int(self.lo), int(self.hi)

    def distribution(self):
        d = _optuna().distributions
        if self.kind == "choice":
            return d.CategoricalDistribution(self.choices)
        if self.kind == "int":
            return d.IntDistribution(self.lo, self.hi)
        return d.FloatDistribution(float(self.lo), float(self.hi), log=self.log)

    def value(self, v):
        """Optuna's value as the runs get it (six significant digits, ints as ints)."""
        if self.kind == "int" or (self.kind == "choice" and isinstance(v, int)):
            return int(v)
        return float("%.6g" % v)

    def contains(self, v):
        if self.kind == "choice":
            return any(abs(v - c) <= 1e-6 * max(1.0, abs(c)) for c in self.choices)
        return self.lo - 1e-6 * abs(self.lo) <= v <= self.hi + 1e-6 * abs(self.hi)

    def nearest(self, v):
        """The default as the study's trial 0 gives it (a float default such as 0.0199999996
        as 0.02; a choice as the nearest one)."""
        if self.kind == "choice":
            return min(self.choices, key=lambda c: abs(c - v))
        if self.kind == "int":
            return int(round(v))
        return min(max(float("%.6g" % v), float(self.lo)), float(self.hi))

    def describe(self):
        if self.kind == "choice":
            return "choice " + ", ".join(_fmt(c) for c in self.choices)
        return "%s : %s%s" % (_fmt(self.lo), _fmt(self.hi),
                              " log" if self.log else (" int" if self.kind == "int" else ""))


class Measure:
    """An objective (`minimize|maximize [AGG] QUANTITY [over NAME, ...]`) or a constraint
    (`[AGG] QUANTITY [over NAME, ...] <= BOUND` or `>= BOUND`)."""

    def __init__(self, name, text, where, line, objective):
        self.name, self.line, self.where = name, line, where
        if not re.fullmatch(r"[A-Za-z0-9_]+", name):
            raise TuneError("%s: a name may hold letters, digits and '_'" % where)
        self.direction = self.op = self.bound = None
        rest = text
        if objective:
            m = re.fullmatch(r"(minimize|maximize)\s+(.+)", text)
            if not m:
                raise TuneError("%s: expected minimize|maximize [AGG] QUANTITY [over NAME, ...]"
                                % where)
            self.direction, rest = m.group(1), m.group(2)
        else:
            m = re.fullmatch(r"(.+?)\s*(<=|>=)\s*(\S+)", text)
            if not m:
                raise TuneError("%s: expected [AGG] QUANTITY [over NAME, ...] <= BOUND (or >=)"
                                % where)
            rest, self.op = m.group(1), m.group(2)
            self.bound = _num(m.group(3), where)
        m = re.fullmatch(r"(?:(%s)\s+)?([a-z_]+)(?:\s+over\s+(.+))?" % "|".join(AGGS), rest.strip())
        if not m:
            raise TuneError("%s: expected [AGG] QUANTITY [over NAME, ...] (AGG: %s), got '%s'"
                            % (where, ", ".join(AGGS), rest))
        self.agg, self.quantity = m.group(1), m.group(2)
        self.over = [x.strip() for x in m.group(3).split(",")] if m.group(3) else None
        known = GRID_QUANTITIES + THRESHOLD_QUANTITIES + STUDY_QUANTITIES
        if self.quantity not in known:
            raise TuneError("%s: unknown quantity '%s' (known: %s)" % (where, self.quantity,
                                                                      ", ".join(known)))
        if self.quantity in STUDY_QUANTITIES:
            if self.agg or self.over:
                raise TuneError("%s: %s is one number for the study: no AGG, no over" % (
                    where, self.quantity))
        elif not self.agg:
            self.agg = "mean"
        if self.over is not None and (not self.over or any(not x for x in self.over)):
            raise TuneError("%s: empty name after over" % where)

    def text(self):
        s = self.quantity if not self.agg else "%s %s" % (self.agg, self.quantity)
        if self.over:
            s += " over " + ", ".join(self.over)
        if self.direction:
            return "%s %s" % (self.direction, s)
        return "%s %s %s" % (s, self.op, _fmt(self.bound))

    def value(self, result):
        """The measure of a trial's result (see Trial evaluation below)."""
        if self.quantity == "claims_lost":
            return float(result["claims_lost"])
        names = self.over or [n for n, p in result["points"].items() if self.quantity in p]
        vals = [result["points"][n][self.quantity] for n in names]
        vals = [v for v in vals if v is not None]
        if not vals:
            return 0.0
        return float({"mean": lambda a: sum(a) / len(a), "max": max, "min": min,
                      "sum": sum}[self.agg](vals))

    def violation(self, v):
        """Optuna's constraint value: <= 0 when it holds."""
        return v - self.bound if self.op == "<=" else self.bound - v


def read_ini(path):
    """The sections of an INI file as the sweep files are read (`;`/`#` comments):
    {section: [(key, value, line)]} and {section: line}; errors name FILE:LINE."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise TuneError("%s: cannot read: %s" % (path, e))
    out, lines, section, seen = {}, {}, None, {}
    for ln, raw in enumerate(text.splitlines(), 1):
        line = re.sub(r"(^|\s)[;#].*$", "", raw).strip()
        if not line:
            continue
        w = "%s:%d" % (path, ln)
        m = re.fullmatch(r"\[([a-z_]+)\]", line)
        if m:
            section = m.group(1)
            if section in lines:
                raise TuneError("%s: duplicate section [%s] (first at line %d)" % (w, section, lines[section]))
            lines[section] = ln
            out[section] = []
            continue
        if section is None:
            raise TuneError("%s: key outside a section" % w)
        key, eq, val = (x.strip() for x in line.partition("="))
        if not eq:
            raise TuneError("%s: expected key = value" % w)
        if section != "cases":
            if (section, key) in seen:
                raise TuneError("%s: duplicate key %s (first at line %d)" % (w, key, seen[section, key]))
            seen[section, key] = ln
            if not val:
                raise TuneError("%s: %s has no value" % (w, key))
        out[section].append((key, val, ln))
    return out, lines, len(text.splitlines())


def _path(study_path, val, where):
    for base in (os.path.dirname(os.path.abspath(study_path)), ROOT):
        p = os.path.normpath(os.path.join(base, val))
        if os.path.isfile(p):
            return p
    raise TuneError("%s: no file %s" % (where, val))


def _on_off(val, where):
    if val in ("on", "true", "yes", "1"):
        return True
    if val in ("off", "false", "no", "0"):
        return False
    raise TuneError("%s: expected on or off, got '%s'" % (where, val))


class Part:
    """A set of training (or validation) pushes: a sweep and its points, each with a name."""

    def __init__(self, role, sweep, points=None):
        self.role, self.sweep = role, sweep
        self.points = sweep.points() if points is None else points
        self.threshold = sweep.threshold is not None
        self.names = [pt.get("case") or sil_sweep._label(pt) for pt in self.points]

    def variant(self, sets, controllers):
        """The sweep with more --set keys (a plant, the gains) for these controllers."""
        s = copy.copy(self.sweep)
        s.sets, s.lines = list(s.sets), dict(s.lines)
        s.controllers = controllers
        for st in sets:
            s.add_set(st)
        return s


class Study:
    def __init__(self, path, cli_sets=(), seed=None, trials=None, plants=None):
        self.path = path
        sec, slines, nlines = read_ini(path)
        self.sections = sec
        w = lambda ln: "%s:%d" % (path, ln)
        known = STUDY_SECTIONS + ("set", "cases", "axes", "threshold")
        for s, ln in slines.items():
            if s not in known:
                raise TuneError("%s: unknown section [%s] (known: %s)" % (
                    w(ln), s, ", ".join("[%s]" % x for x in known)))
        for s in ("study", "params", "objectives"):
            if s not in sec:
                raise TuneError("%s: no [%s] section" % (w(nlines or 1) if not slines else w(max(slines.values())), s))
        st = {k: (v, ln) for k, v, ln in sec["study"]}
        keys = ("name", "sampler", "trials", "batch", "seed", "train", "claims", "baseline",
                "defaults_first", "startup_trials", "population")
        for k, (v, ln) in st.items():
            if k not in keys:
                raise TuneError("%s: unknown key %s in [study] (known: %s)" % (w(ln), k, ", ".join(keys)))
        self.name = os.path.splitext(os.path.basename(path))[0]
        if "name" in st:
            if not re.fullmatch(r"[A-Za-z0-9_.-]+", st["name"][0]):
                raise TuneError("%s: name may hold letters, digits, '_', '-', '.'" % w(st["name"][1]))
            self.name = st["name"][0]

        def integer(k, default, lo=1):
            if k not in st:
                return default
            v, ln = st[k]
            if not re.fullmatch(r"[0-9]+", v) or int(v) < lo:
                raise TuneError("%s: %s must be an integer >= %d, got '%s'" % (w(ln), k, lo, v))
            return int(v)
        self.sampler = st.get("sampler", ("tpe", 0))[0]
        if self.sampler not in SAMPLERS:
            raise TuneError("%s: sampler must be %s" % (w(st["sampler"][1]), ", ".join(SAMPLERS)))
        self.batch = integer("batch", 4)
        self.trials = trials if trials is not None else integer("trials", 32)
        self.trials = int(math.ceil(self.trials / self.batch)) * self.batch   # whole batches
        self.seed = seed if seed is not None else integer("seed", 1, 0)
        self.startup = integer("startup_trials", 10)
        self.population = integer("population", self.batch, 2)
        self.baseline = st.get("baseline", ("shared", 0))[0]
        if self.baseline not in ("shared", "trial"):
            raise TuneError("%s: baseline must be shared or trial" % w(st["baseline"][1]))
        self.defaults_first = _on_off(*((st["defaults_first"][0], w(st["defaults_first"][1]))
                                        if "defaults_first" in st else ("on", "")))
        # the files the study names (for its hash)
        self.files = [path]
        # training pushes
        own = [s for s in ("cases", "axes", "threshold") if s in sec]
        self.cli_sets = list(cli_sets)
        sets = [(k, v, ln) for k, v, ln in sec.get("set", [])]
        if "train" in st:
            if own:
                raise TuneError("%s: train = FILE and [%s] in the study exclude each other" % (
                    w(st["train"][1]), own[0]))
            tp = _path(path, st["train"][0], w(st["train"][1]))
            self.files.append(tp)
            train = self._sweep(tp)
            self._merge(train, sets)
        elif own:
            train = self._sweep(path, extra=STUDY_SECTIONS)
        else:
            train = None
        if train is not None:
            self._merge(train, [(s, None) for s in cli_sets])
        claims = st.get("claims", (DEFAULT_CLAIMS, 0))
        if claims[0] == "off":
            self.claims = None
        else:
            cp = _path(path, claims[0], w(claims[1]) if claims[1] else "%s: [study] claims" % path)
            self.files.append(cp)
            cs = self._sweep(cp)
            if cs.axes or cs.threshold or len(cs.cases) != len(cs.points()):
                raise TuneError("%s: a claims sweep holds [cases] only (%s)" % (
                    w(claims[1]) if claims[1] else path, cp))
            self._merge(cs, sets)
            self._merge(cs, [(s, None) for s in cli_sets])
            self.claims = Part("claims", cs)
        self.train = Part("train", train) if train is not None else None
        self.parts = [p for p in (self.train, self.claims) if p is not None]
        if not self.parts:
            raise TuneError("%s: no training pushes: give [cases], [axes], train = FILE or "
                            "claims" % w(slines["study"]))
        names = {}
        for p in self.parts:
            for n in p.names:
                if n in names:
                    raise TuneError("%s: two training pushes are named %s (%s and %s)" % (
                        w(slines["study"]), n, names[n], p.sweep.path))
                names[n] = p.sweep.path
        self.point_names = list(names)
        # gains
        self.params = []
        for k, v, ln in sec["params"]:
            p = Param(k, v, w(ln), ln)
            if any(q.key == p.key for q in self.params):
                raise TuneError("%s: %s is given twice" % (w(ln), p.key))
            for part in self.parts:
                sw = part.sweep
                at = sw.lines.get(p.key)
                if at is None:
                    at = next((cl for _, ov, cl in sw.cases if p.key in ov), None)
                if at is not None:
                    raise TuneError("%s: %s is tuned, but %s sets it" % (w(ln), p.key, sw.where(at)))
            self.params.append(p)
        if not self.params:
            raise TuneError("%s: [params] names no gain" % w(slines["params"]))
        # objectives, constraints
        self.objectives = [Measure(k, v, w(ln), ln, True) for k, v, ln in sec["objectives"]]
        if not self.objectives:
            raise TuneError("%s: [objectives] names no objective" % w(slines["objectives"]))
        self.constraints = [Measure(k, v, w(ln), ln, False) for k, v, ln in sec.get("constraints", [])]
        seen = {}
        for m in self.objectives + self.constraints:
            if m.name in seen:
                raise TuneError("%s: %s is named twice (first at line %d)" % (m.where, m.name, seen[m.name]))
            seen[m.name] = m.line
            self._check_measure(m)
        if self.sampler == "nsga2" and len(self.objectives) < 2:
            raise TuneError("%s: nsga2 is for several objectives (tpe for one)" % w(st["sampler"][1]))
        # validation
        va = {k: (v, ln) for k, v, ln in sec.get("validate", [])}
        vkeys = ("heldout", "heldout_plants", "map", "map_plants", "candidates")
        for k, (v, ln) in va.items():
            if k not in vkeys:
                raise TuneError("%s: unknown key %s in [validate] (known: %s)" % (w(ln), k, ", ".join(vkeys)))
        self.heldout = self.map = None
        self.validate_files = []
        for k in ("heldout", "map"):
            v, ln = va.get(k, ({"heldout": "sil/sweeps/pair_scan.sweep",
                                "map": "sil/sweeps/push_recovery_map_coarse.sweep"}[k], 0))
            if v == "none":
                continue
            p = _path(path, v, w(ln) if ln else "%s: [validate] %s" % (path, k))
            sw = self._sweep(p)
            if k == "heldout" and sw.threshold:
                raise TuneError("%s: heldout is a grid sweep (the map is the threshold one)" % w(ln))
            if k == "map" and not sw.threshold:
                raise TuneError("%s: map is a threshold sweep ([threshold])" % w(ln))
            self.validate_files.append(p)
            setattr(self, k, sw)
        self.plants = {}
        for k in ("heldout_plants", "map_plants"):
            v, ln = va.get(k, ("webots, motor" if k == "heldout_plants" else "scenario", 0))
            if plants is not None:
                v = plants
            items = [x.strip() for x in v.split(",")]
            for x in items:
                if not re.fullmatch(r"[a-z][a-z0-9_]*", x):
                    raise TuneError("%s: a plant is a model.profile value or 'scenario' (got '%s')"
                                    % (w(ln) if ln else "--plants", x))
            self.plants[k] = items
        self.candidates = 1
        if "candidates" in va:
            v, ln = va["candidates"]
            if not re.fullmatch(r"[1-9][0-9]*", v):
                raise TuneError("%s: candidates must be an integer >= 1" % w(ln))
            self.candidates = int(v)
        self.slines = slines

    def _sweep(self, p, extra=()):
        try:
            return sil_sweep.Sweep(p, extra=extra)
        except SweepError as e:
            raise TuneError(str(e))

    def _merge(self, sweep, sets):
        """The study's [set] keys (key, value, line) or --set texts (text, None) into a sweep."""
        for item in sets:
            if item[1] is None:
                text, where = item[0], "%s: --set %s" % (PROG, item[0])
            else:
                text, where = "%s=%s" % (item[0], item[1]), "%s:%d" % (self.path, item[2])
            try:
                sweep.add_set(text)
            except SweepError as e:
                raise TuneError("%s: %s" % (where, str(e).split(": ", 1)[-1]))

    def _check_measure(self, m):
        thr = self.train is not None and self.train.threshold
        if m.quantity in STUDY_QUANTITIES:
            if self.claims is None:
                raise TuneError("%s: %s needs the paper's runs ([study] claims is off)" % (m.where, m.quantity))
            return
        if m.over:
            for n in m.over:
                if n not in self.point_names:
                    raise TuneError("%s: no training push named %s (known: %s)" % (
                        m.where, n, ", ".join(self.point_names)))
        grid_names = [n for p in self.parts if not p.threshold for n in p.names]
        thr_names = [n for p in self.parts if p.threshold for n in p.names]
        if m.quantity in THRESHOLD_QUANTITIES:
            if not thr:
                raise TuneError("%s: %s needs a threshold sweep as the training pushes" % (m.where, m.quantity))
            bad = [n for n in (m.over or []) if n not in thr_names]
        else:
            if not grid_names:
                raise TuneError("%s: %s needs runs of a grid (the training sweep is a threshold sweep)"
                                % (m.where, m.quantity))
            bad = [n for n in (m.over or []) if n not in grid_names]
        if bad:
            raise TuneError("%s: %s is not measured on %s" % (m.where, m.quantity, ", ".join(bad)))

    def digest(self):
        """sha256 of the study file and every file it names (training, claims, validation)."""
        h = hashlib.sha256()
        for f in self.files + self.validate_files:
            h.update(os.path.relpath(f, ROOT).encode() + b"\0" + sha256_file(f).encode() + b"\n")
        h.update(json.dumps({"seed": self.seed, "set": self.cli_sets}).encode())
        return h.hexdigest()

    def identity(self, build):
        """What decides the trials (not their count, not the validation): the storage's name."""
        d = {"params": [(p.key, p.kind, p.lo, p.hi, p.log, p.choices) for p in self.params],
             "objectives": [(m.name, m.text()) for m in self.objectives],
             "constraints": [(m.name, m.text()) for m in self.constraints],
             "sampler": self.sampler, "batch": self.batch, "seed": self.seed,
             "startup": self.startup, "population": self.population, "baseline": self.baseline,
             "defaults_first": self.defaults_first, "build": build,
             "parts": [(p.role, os.path.relpath(p.sweep.path, ROOT), p.points, p.sweep.sets,
                        p.sweep.threshold) for p in self.parts]}
        return hashlib.sha256(json.dumps(d, sort_keys=True, default=str).encode()).hexdigest()


# ------------------------------------------------------------------------ the bench

def controller_defaults():
    """{NAME: default} of every controller parameter (sil-ctl --params)."""
    exe = os.path.join(worker.bin_dir(), "sil-ctl")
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
        return sil_sweep.Runner(self.out, self.jobs, None, False, self.build, 0, False,
                                self.retries, shared=(self.pool, self.client))

    def run(self, sweep, points):
        """Every point of sweep (grid or bisection) with its controllers: (rows, failed, thr)."""
        runner = self.runner()
        if self.bar is not None:
            runner.bar = self.bar
        try:
            res = sil_sweep.Resolver(sweep, self.build)
            if sweep.threshold:
                rows, failed, thr = sil_sweep.run_threshold(sweep, res, runner, points)
            else:
                (rows, failed), thr = sil_sweep.run_grid(sweep, res, runner, points, check=False), None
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


def _metrics(job, ans):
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
    from nao_sil.report import report
    swing = lambda m: m["backward_swing_mag_rad"] or 0.0
    settle = lambda m: m["settle_time_s"] if m["settle_time_s"] is not None else m["time_left_s"]
    td = lambda m: bool(m["support"] != "double" and m["swing_foot_touchdown"])
    return {"swing_rad": swing(c),
            "swing_ratio": swing(c) / max(swing(b), SWING_FLOOR_RAD),
            "swing_excess_rad": max(0.0, swing(c) - swing(b)),
            "settle_s": settle(c),
            "settle_excess_s": max(0.0, settle(c) - settle(b)),
            "lean_rad": c["forward_lean_rad"] or 0.0,
            "worse": float(report.worse(b, c)),
            "better": float(report.worse(c, b)),
            "motion_worse": float(bool(report.worse_motion(b, c))),
            "fell": float(bool(c["fell"])),
            "touchdown": float(td(c)),
            "outcome": sil_sweep.outcome({"support": c["support"]}, c),
            "baseline_outcome": sil_sweep.outcome({"support": b["support"]}, b)}


def claims_of(names, support, runs):
    """The paper's claims (report.claims_ds, claims_ss) from the claim runs: {text: holds}."""
    from nao_sil.report import report
    out = {}
    for n in names:
        c, b = runs[n]
        f = report.claims_ds if support[n] == "double" else report.claims_ss
        for text, ok, _ in f(b, c):
            out[text] = bool(ok)
    return out


class Failed(Exception):
    """A run of a trial failed: (error text, whether it is the trial's own input)."""

    def __init__(self, msg, invalid):
        Exception.__init__(self, msg)
        self.invalid = invalid


def _by_point(rows, failed):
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
        got = _by_point(rows, failed)
        if thr is not None and any(e["status"] == "failed run" for e in thr.values()):
            raise Failed("a bisection chain failed", False)
        return got, thr, n

    def _metrics_of(self, part, got, ctl):
        out = {}
        for (i, c), (job, ans) in got.items():
            if c == ctl and not part.threshold:
                out[i] = _metrics(job, ans)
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
        return ["%s=%s" % (k, _fmt(v)) for k, v in gains]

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


# ------------------------------------------------------------------------ the optimiser

def trial_seed(seed, number):
    """The sampler's seed for one trial: the study's seed and the trial's number, so that a
    trial's suggestion depends only on the trials finished before its batch."""
    return int(hashlib.sha256(b"%d:%d" % (seed, number)).hexdigest()[:8], 16)


class Optimiser:
    def __init__(self, study, storage_path, defaults):
        self.optuna = optuna = _optuna()
        self.study = study
        self.dists = {p.key: p.distribution() for p in study.params}
        url = "sqlite:///" + os.path.abspath(storage_path)
        self.storage = optuna.storages.RDBStorage(url)
        names = [s.study_name for s in optuna.get_all_study_summaries(self.storage, include_best_trial=False)]
        self.new = study.name not in names
        self.ost = optuna.create_study(storage=self.storage, study_name=study.name,
                                       directions=[m.direction for m in study.objectives],
                                       load_if_exists=True, sampler=self.sampler(0))
        if self.new and study.defaults_first:
            self.ost.enqueue_trial({p.key: p.nearest(defaults[p.name]) for p in study.params},
                                   user_attrs={"defaults": True})

    def sampler(self, number):
        optuna, st = self.optuna, self.study
        seed = trial_seed(st.seed, number)
        cons = (lambda ft: ft.user_attrs["constraints"]) if st.constraints else None
        if st.sampler == "tpe":
            return optuna.samplers.TPESampler(seed=seed, n_startup_trials=st.startup,
                                              multivariate=True, constraints_func=cons,
                                              warn_independent_sampling=False)
        if st.sampler == "nsga2":
            return optuna.samplers.NSGAIISampler(population_size=st.population, seed=seed,
                                                 constraints_func=cons)
        return optuna.samplers.RandomSampler(seed=seed)

    def trials(self):
        return self.ost.get_trials(deepcopy=False)

    def finished(self, t):
        S = self.optuna.trial.TrialState
        return t.state in (S.COMPLETE, S.FAIL)

    def next_batch(self):
        """The trials of the first batch with an unfinished trial, asked (or completed) as an
        uninterrupted study would: [Trial]; [] when the study is done."""
        st, S = self.study, self.optuna.trial.TrialState
        trials = self.trials()
        for k in range(st.trials // st.batch):
            nums = range(k * st.batch, (k + 1) * st.batch)
            have = {t.number: t for t in trials if t.number in nums}
            if len(have) == st.batch and all(self.finished(t) for t in have.values()):
                continue
            batch = []
            for n in nums:
                t = have.get(n)
                if t is not None and self.finished(t):
                    continue
                self.ost.sampler = self.sampler(n)
                if t is None or t.state == S.WAITING:
                    tr = self.ost.ask(fixed_distributions=self.dists)
                    assert tr.number == n, (tr.number, n)
                else:   # in flight when the study stopped: run it again
                    tr = self.optuna.trial.Trial(self.ost, t._trial_id)
                    for key, d in self.dists.items():
                        tr._suggest(key, d)
                batch.append(tr)
            return batch
        return []

    def tell(self, tr, result, values, cons):
        tr.set_user_attr("result", result)
        tr.set_user_attr("constraints", cons)
        self.ost.tell(tr, values)

    def fail(self, tr, msg):
        tr.set_user_attr("error", msg)
        self.ost.tell(tr, state=self.optuna.trial.TrialState.FAIL)


def feasible(t):
    return all(c <= 0 for c in t.user_attrs.get("constraints", []))


def dominates(a, b, dirs):
    sa = [v if d == "minimize" else -v for v, d in zip(a, dirs)]
    sb = [v if d == "minimize" else -v for v, d in zip(b, dirs)]
    return all(x <= y for x, y in zip(sa, sb)) and any(x < y for x, y in zip(sa, sb))


def ranking(complete, study):
    """Feasible trials in the order they are offered for validation: one objective, best
    first; several, the Pareto front by distance to its utopia point (objectives scaled to
    the front's range), the knee first. Returns (front, ranked)."""
    dirs = [m.direction for m in study.objectives]
    feas = [t for t in complete if feasible(t)]
    if len(dirs) == 1:
        sign = 1.0 if dirs[0] == "minimize" else -1.0
        ranked = sorted(feas, key=lambda t: (sign * t.values[0], t.number))
        return ranked[:1], ranked
    front = [t for t in feas if not any(dominates(u.values, t.values, dirs) for u in feas)]
    lo = [min(t.values[j] for t in front) for j in range(len(dirs))] if front else []
    hi = [max(t.values[j] for t in front) for j in range(len(dirs))] if front else []

    def dist(t):
        s = 0.0
        for j, d in enumerate(dirs):
            span = hi[j] - lo[j]
            x = 0.0 if span <= 0 else (t.values[j] - lo[j]) / span
            s += (x if d == "minimize" else 1.0 - x) ** 2
        return math.sqrt(s)
    ranked = sorted(front, key=lambda t: (dist(t), t.number))
    return front, ranked


# ------------------------------------------------------------------------ validation

class Validation:
    """The chosen point and the defaults on the held-out pushes and the map, per plant."""

    def __init__(self, study, bench, evaluator):
        self.study, self.bench, self.ev = study, bench, evaluator
        self.heldout_points = None

    def heldout(self):
        """pair_scan (the [validate] heldout sweep) less the training pushes, by push."""
        if self.heldout_points is not None:
            return self.heldout_points
        st = self.study
        keys = set()
        for part in st.parts:
            res = sil_sweep.Resolver(part.variant([], ("nocpg",)), self.bench.build)
            for job in res.resolve_all([(pt, "nocpg") for pt in part.points], self.bench.jobs):
                keys.add(push_key(job["resolved"]))
        hs = Part("heldout", st.heldout)
        res = sil_sweep.Resolver(hs.variant([], ("nocpg",)), self.bench.build)
        jobs = res.resolve_all([(pt, "nocpg") for pt in hs.points], self.bench.jobs)
        keep = [i for i, j in enumerate(jobs) if push_key(j["resolved"]) not in keys]
        self.excluded = [hs.names[i] for i in range(len(hs.points)) if i not in keep]
        self.heldout_points = Part("heldout", st.heldout, [hs.points[i] for i in keep])
        return self.heldout_points

    def tasks(self, sets):
        """[(label, plant, part, sets of a run, controller)] of one point (sets: its gains)."""
        st, out = self.study, []
        if st.heldout is not None:
            part = self.heldout()
            for plant in st.plants["heldout_plants"]:
                out.append(("heldout", plant, part, sets))
        if st.map is not None:
            part = Part("map", st.map)
            for plant in st.plants["map_plants"]:
                out.append(("map", plant, part, sets))
        return out

    @staticmethod
    def plant_sets(plant):
        return [] if plant == "scenario" else ["model.profile=" + plant]

    def run(self, gains):
        """Runs the point (gains), the defaults (and on the held-out pushes the baseline) on
        every set; returns the comparison (a dict, see summary)."""
        psets = self.ev.sets_of(gains)
        jobs = {}
        with cf.ThreadPoolExecutor(max_workers=16) as ex:
            for label, plant, part, _ in self.tasks(psets):
                ps = self.plant_sets(plant)
                bsets = ps + (psets if self.study.baseline == "trial" else [])
                for who, sets, ctl in (("point", ps + psets, "cpg"), ("defaults", ps, "cpg"),
                                       ("baseline", bsets, "nocpg"), ("baseline_defaults", ps, "nocpg")):
                    if who == "baseline_defaults" and self.study.baseline != "trial":
                        continue
                    if part.threshold and who.startswith("baseline"):
                        continue   # the map's verdict is the point against the defaults
                    jobs[label, plant, who] = (part, ex.submit(self.bench.run, part.variant(sets, (ctl,)),
                                                               part.points))
            if self.study.baseline == "shared":
                # the gains must not change the runs without the CPG: the training pushes once
                # without the CPG with the point's gains, against the shared baseline
                chk = {p.role: (p, ex.submit(self.bench.run, p.variant(psets, ("nocpg",)), p.points))
                       for p in self.study.parts}
            got = {k: (part, f.result()) for k, (part, f) in jobs.items()}
            chk = {k: (p, f.result()) for k, (p, f) in chk.items()} if self.study.baseline == "shared" else {}
        failed = [k for k, (_, r) in got.items() if r[1]] + [k for k, (_, r) in chk.items() if r[1]]
        if failed:
            raise Failed("validation: %d run(s) failed (%s)" % (len(failed), failed[0]), False)
        out = {"sets": [], "baseline_changed": []}
        for role, (part, (rows, _, thr, _)) in chk.items():
            base = self.ev.base.get(role) or {}
            for i, c, job, ans in rows:
                if part.threshold:
                    continue
                m = _metrics(job, ans)
                b = base.get(i)
                if b is not None and any(m[k] != b[k] for k in worker.METRICS):
                    out["baseline_changed"].append(part.names[i])
        for label, plant, part, _ in self.tasks(psets):
            r = {"set": label, "plant": plant, "sweep": os.path.relpath(part.sweep.path, ROOT),
                 "points": len(part.points), "worse_than_defaults": [], "better_than_defaults": []}
            by = {who: got[label, plant, who][1] for who in ("point", "defaults", "baseline", "baseline_defaults")
                  if (label, plant, who) in got}
            bd = "baseline_defaults" if "baseline_defaults" in by else "baseline"
            if part.threshold:
                rows = []
                for i, name in enumerate(part.names):
                    t = {who: by[who][2][i, "nocpg" if who.startswith("baseline") else "cpg"]["survived_n"] or 0.0
                         for who in by}
                    rows.append((name, t["defaults"], t["point"]))
                    if t["point"] < t["defaults"]:
                        r["worse_than_defaults"].append("%s: %g < %g N" % (name, t["point"], t["defaults"]))
                    elif t["point"] > t["defaults"]:
                        r["better_than_defaults"].append("%s: %g > %g N" % (name, t["point"], t["defaults"]))
                r["thresholds"] = rows
                r["mean_n"] = {who: sum(x[j] for x in rows) / max(1, len(rows))
                               for j, who in ((1, "defaults"), (2, "point"))}
            else:
                m = {who: {i: _metrics(job, ans) for (i, c), (job, ans) in _by_point(by[who][0], []).items()}
                     for who in by}
                counts = {}
                for who, base in (("defaults", bd), ("point", "baseline")):
                    vals = [grid_values(m[who][i], m[base][i]) for i in range(len(part.points))]
                    counts[who] = {q: int(sum(v[q] for v in vals)) for q in ("worse", "better", "motion_worse")}
                    counts[who]["swing_rad"] = sum(v["swing_rad"] for v in vals) / max(1, len(vals))
                    counts[who]["settle_s"] = sum(v["settle_s"] for v in vals) / max(1, len(vals))
                from nao_sil.report import report
                for i, name in enumerate(part.names):
                    if report.worse(m["defaults"][i], m["point"][i]):
                        r["worse_than_defaults"].append("%s: %s, defaults %s" % (
                            name, sil_sweep.outcome(m["point"][i], m["point"][i]),
                            sil_sweep.outcome(m["defaults"][i], m["defaults"][i])))
                    elif report.worse(m["point"][i], m["defaults"][i]):
                        r["better_than_defaults"].append("%s: %s, defaults %s" % (
                            name, sil_sweep.outcome(m["point"][i], m["point"][i]),
                            sil_sweep.outcome(m["defaults"][i], m["defaults"][i])))
                r["counts"] = counts
            out["sets"].append(r)
        out["worse"] = sum(len(r["worse_than_defaults"]) for r in out["sets"])
        return out


# ------------------------------------------------------------------------ outputs

def atomic_write(path, data, mode="w"):
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    with open(path + ".tmp", mode) as f:
        f.write(data)
    os.replace(path + ".tmp", path)


def write_if_changed(path, text):
    """Writes text unless the file holds it already; True when written."""
    try:
        with open(path, encoding="utf-8") as f:
            if f.read() == text:
                return False
    except OSError:
        pass
    atomic_write(path, text)
    return True


def gains_of(study, t):
    return [(p.key, p.value(t.params[p.key])) for p in study.params]


def trials_csv(study, trials):
    cols = ["trial", "batch", "state", "defaults"] + [p.key for p in study.params] + \
           [m.name for m in study.objectives] + [m.name for m in study.constraints] + ["feasible", "runs"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for t in sorted(trials, key=lambda t: t.number):
        res = t.user_attrs.get("result") or {}
        row = [t.number, t.number // study.batch, t.state.name.lower(),
               "1" if t.user_attrs.get("defaults") else "0"]
        row += [_fmt(p.value(t.params[p.key])) if p.key in t.params else "" for p in study.params]
        vals = t.values or []
        row += ["%.6g" % v for v in vals] + [""] * (len(study.objectives) - len(vals))
        cons = t.user_attrs.get("constraints")
        row += ["%.6g" % (c + m.bound if m.op == "<=" else m.bound - c) for c, m in zip(cons, study.constraints)] \
            if cons else [""] * len(study.constraints)
        row += ["1" if t.state.name == "COMPLETE" and feasible(t) else "0", res.get("runs", "")]
        w.writerow(row)
    return buf.getvalue()


def pareto_figure(out, study, complete, front, chosen, defaults_t):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    objs = study.objectives
    pairs = [(i, j) for i in range(len(objs)) for j in range(i + 1, len(objs))]
    fig, axs = plt.subplots(1, len(pairs), figsize=(4.6 * len(pairs), 4.2), squeeze=False)
    fnum = {t.number for t in front}
    for ax, (i, j) in zip(axs[0], pairs):
        for t in complete:
            f = feasible(t)
            ax.plot(t.values[i], t.values[j], "o" if f else "x", ms=4,
                    color="tab:blue" if f else "0.6", alpha=0.8)
        fr = sorted((t for t in complete if t.number in fnum), key=lambda t: t.values[i])
        ax.plot([t.values[i] for t in fr], [t.values[j] for t in fr], "-o", color="tab:orange",
                ms=6, lw=1.2, label="Pareto front (feasible)")
        if defaults_t is not None:
            ax.plot(defaults_t.values[i], defaults_t.values[j], "s", color="tab:red", ms=8,
                    mfc="none", mew=2, label="defaults (trial %d)" % defaults_t.number)
        if chosen is not None:
            ax.plot(chosen.values[i], chosen.values[j], "*", color="tab:green", ms=14,
                    label="chosen (trial %d)" % chosen.number)
        ax.set_xlabel("%s (%s)" % (objs[i].name, objs[i].direction), fontsize=8)
        ax.set_ylabel("%s (%s)" % (objs[j].name, objs[j].direction), fontsize=8)
        ax.tick_params(labelsize=7)
    axs[0][0].legend(fontsize=7)
    fig.suptitle("sil-tune %s: %d trials (x: infeasible)" % (study.name, len(complete)), fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    return sil_sweep._save(plt, fig, out, "pareto.png")


def header_text(study, digest, build, chosen, gains, defaults, verdict, evidence):
    rel = os.path.relpath(os.path.abspath(study.path), ROOT)
    L = ["/* GENERATED FILE - do not edit. Made by sil-tune %s (sil/analysis/sil-tune --emit, "
         "docs/tune.md)." % VERSION, " *",
         " * The controller gains a tuning study chose, applied by ctl_params_default() over the",
         " * hand-set defaults (ctl_params_set names).", " *",
         " * study: %s (%s), sha256 %s" % (rel, study.name, digest),
         " *   (the study file and the files it names, the seed and the --set keys)",
         " * seed: %d; sampler: %s; %d trials in batches of %d; build %s" % (
             study.seed, study.sampler, study.trials, study.batch, build)]
    for e in evidence:
        L.append(" * " + e)
    L.append(" * point: %s" % verdict)
    L += [" */", "#ifndef FIRMWARE_CTL_GAINS_H", "#define FIRMWARE_CTL_GAINS_H", "",
          '#define CTL_GAINS_STUDY_SHA256 "%s"' % digest,
          "#define CTL_GAINS_COUNT %d" % len(gains), "",
          "/* { parameter name (ctl_params_set), value }, ended by a NULL name */",
          "#define CTL_GAINS { \\"]
    for k, v in gains:
        name = k[len("controller."):]
        L.append('    { "%s", %sf }, /* default %s */ \\' % (name, repr(float(v)) if float(v) != int(v) else
                                                         "%d.0" % int(v), "%.9g" % defaults[name]))
    L += ["    { (const char *)0, 0.0f } \\", "}", "", "#endif /* FIRMWARE_CTL_GAINS_H */", ""]
    return "\n".join(L)


def set_file_text(study, digest, label, gains):
    L = ["# sil-tune %s: the gains of %s (%s), sha256 %s" % (
        study.name, label, os.path.relpath(os.path.abspath(study.path), ROOT), digest),
        "# one --set a line: sil/analysis/sil-sweep FILE --set-file THIS, sil/analysis/sil-run ... --set-file THIS"]
    L += ["%s=%s" % (k, _fmt(v)) for k, v in gains]
    return "\n".join(L) + "\n"


def _g(v):
    return "-" if v is None else ("%.4g" % v)


def summary_md(study, digest, build, trials, complete, front, ranked, chosen, val, verdict,
               defaults_t, runs_info):
    L = ["# Study %s" % study.name, "",
         "Study file `%s` (sha256 `%s`); seed %d; sampler %s; build `%s`." % (
             os.path.relpath(os.path.abspath(study.path), ROOT), digest[:16], study.seed,
             study.sampler, build), ""]
    L.append("| gain | range |")
    L.append("|---|---|")
    for p in study.params:
        L.append("| `%s` | %s |" % (p.key, p.describe()))
    L += ["", "Objectives: " + "; ".join("%s = %s" % (m.name, m.text()) for m in study.objectives) + ".",
          "Constraints: " + ("; ".join("%s = %s" % (m.name, m.text()) for m in study.constraints)
                             or "none") + ".",
          "Training pushes (each with and without the CPG; baseline %s): %s." % (
              study.baseline, ", ".join(study.point_names)), ""]
    n_fail = sum(1 for t in trials if t.state.name == "FAIL")
    L.append("%d trials (%d complete, %d feasible, %d failed); %s." % (
        len(trials), len(complete), sum(1 for t in complete if feasible(t)), n_fail, runs_info))
    L.append("")
    if not complete:
        return "\n".join(L) + "\n"
    show = []
    if defaults_t is not None:
        show.append(("defaults (trial %d)" % defaults_t.number, defaults_t))
    for t in (ranked[:1] if len(study.objectives) == 1 else front):
        if defaults_t is None or t.number != defaults_t.number:
            show.append(("trial %d%s" % (t.number, " (chosen)" if chosen is not None and t.number == chosen.number else ""), t))
    head = ["point"] + [p.name for p in study.params] + [m.name for m in study.objectives] + \
           [m.name for m in study.constraints]
    L += ["## %s" % ("Best feasible point" if len(study.objectives) == 1 else "Pareto front (feasible)"), "",
          "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for lab, t in show:
        cons = t.user_attrs.get("constraints") or []
        cv = [(c + m.bound if m.op == "<=" else m.bound - c) for c, m in zip(cons, study.constraints)]
        L.append("| " + " | ".join([lab] + [_fmt(p.value(t.params[p.key])) for p in study.params] +
                                   ["%.4g" % v for v in t.values] + ["%.4g" % v for v in cv]) + " |")
    if len(study.objectives) > 1:
        L += ["", "![Pareto front](pareto.png)"]
    if chosen is not None:
        res = chosen.user_attrs["result"]
        dres = defaults_t.user_attrs["result"] if defaults_t is not None else None
        L += ["", "## Training pushes: trial %d against the defaults" % chosen.number, ""]
        L += ["| push | without CPG | with CPG: defaults | with CPG: trial %d | swing defaults / trial (rad) | settle defaults / trial (s) |" % chosen.number,
              "|---|---|---|---|---|---|"]
        for name, v in res["points"].items():
            d = dres["points"].get(name) if dres else None
            if "outcome" in v:
                L.append("| %s | %s | %s | %s | %s / %.4f | %s / %.2f |" % (
                    name, v["baseline_outcome"], d["outcome"] if d else "-", v["outcome"],
                    _g(d and d["swing_rad"]), v["swing_rad"], _g(d and d["settle_s"]), v["settle_s"]))
            else:
                L.append("| %s | %.4g N | %s N | %.4g N | | |" % (name, v["baseline_threshold_n"],
                                                               _g(d and d["threshold_n"]), v["threshold_n"]))
        if "claims" in res:
            L += ["", "Paper claims (with the point's gains): " + "; ".join(
                "%s: %s" % (t, "holds" if ok else "fails") for t, ok in res["claims"].items()) + "."]
    L += ["", "## Held-out validation", ""]
    if val is None:
        L.append("Not run (%s)." % verdict)
    else:
        if val.get("excluded") is not None:
            L.append("Held-out pushes: `%s` less the pushes it shares with the training set "
                     "(%d: %s)." % (os.path.relpath(study.heldout.path, ROOT), len(val["excluded"]),
                                    ", ".join(val["excluded"]) or "none"))
        if val["baseline_changed"]:
            L.append("**The gains change the runs without the CPG** on %s: `baseline = trial` "
                     "is the right setting for these gains." % ", ".join(val["baseline_changed"]))
        L += ["", "Per set: against the runs without the CPG, the pushes worse (a fall or touchdown the "
              "baseline does not have), better, and worse in motion only; on the map, the mean "
              "survived force over its directions.",
              "", "| set | plant | points | defaults | point | point worse than defaults | point better than defaults |",
              "|---|---|---|---|---|---|---|"]
        for r in val["sets"]:
            if "counts" in r:
                c = r["counts"]
                cd, cp = ("worse %d, better %d, motion-worse %d" % (c[w]["worse"], c[w]["better"], c[w]["motion_worse"])
                          for w in ("defaults", "point"))
            else:
                mn = r["mean_n"]
                cd, cp = ("mean %.3g N" % mn[w] for w in ("defaults", "point"))
            L.append("| %s (`%s`) | %s | %d | %s | %s | %s | %s |" % (
                r["set"], os.path.basename(r["sweep"]), r["plant"], r["points"], cd, cp,
                "; ".join(r["worse_than_defaults"]) or "none",
                "; ".join(r["better_than_defaults"]) or "none"))
    L += ["", "**Verdict:** %s" % verdict]
    return "\n".join(L) + "\n"


# ------------------------------------------------------------------------ main

def main(argv=None):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("study")
    sil_sweep.add_pool_args(ap)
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
            if not os.access(os.path.join(worker.bin_dir(), f), os.X_OK):
                raise TuneError("%s: %s not built (make)" % (PROG, os.path.join(worker.bin_dir(), f)))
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
                sil_sweep.Resolver(sw, "").resolve_all([(pt, ctl) for pt in part.points], jobs)
            except SweepError as e:
                raise TuneError(str(e))
    part = study.parts[0]
    items = []
    for p in study.params:
        for v in (p.choices if p.kind == "choice" else (p.lo, p.hi)):
            items.append((p, v))

    def one(item):
        p, v = item
        sw = part.variant(["%s=%s" % (p.key, _fmt(v))], ("cpg",))
        try:
            sil_sweep.Resolver(sw, "").resolve(part.points[0], "cpg")
        except SweepError as e:
            msg = str(e).split(" (sil-sim --check")[0]
            msg = msg[msg.find("sil-sim: "):] if "sil-sim: " in msg else msg
            return "%s:%d: %s = %s: %s" % (study.path, p.line, p.key, _fmt(v), msg)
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
    ran_now = 0
    try:
        while run_trials:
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
    finally:
        if bar is not None:
            bar.close()
    trials = [t for t in opt.trials() if t.number < study.trials or not run_trials]
    atomic_write(os.path.join(out, "trials.csv"), trials_csv(study, trials))
    complete = [t for t in trials if t.state == S.COMPLETE]
    defaults_t = next((t for t in complete if t.user_attrs.get("defaults")), None)
    front, ranked = ranking(complete, study)
    chosen, val, verdict, recommended = None, None, "", False
    if a.point not in (None, "defaults"):
        chosen = next((t for t in complete if t.number == int(a.point)), None)
        if chosen is None:
            sys.stderr.write("%s: --point %s: no complete trial %s\n" % (PROG, a.point, a.point))
            return 2
        ranked = [chosen]
    validator = Validation(study, bench, ev)
    if rc == 0:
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
        return _emit(a, study, digest, build, defaults, chosen, recommended, verdict, defaults_t, val)
    return rc


def _run_bar(a, desc):
    if a.no_progress or not sys.stderr.isatty():
        return None
    from tqdm import tqdm
    return tqdm(unit="run", desc="%s %s" % (PROG, desc), dynamic_ncols=True)


def _emit(a, study, digest, build, defaults, chosen, recommended, verdict, defaults_t, val):
    if a.point == "defaults":
        gains, label = [], "the hand-set defaults"
        verdict = "the hand-set defaults, kept (--point defaults); the study: %s" % verdict
    elif recommended or a.point is not None:
        gains, label = gains_of(study, chosen), "trial %d" % chosen.number
    else:
        sys.stderr.write("%s: --emit: %s; %s left as it is (--point defaults writes the defaults, "
                         "--point N a trial)\n" % (PROG, verdict, os.path.relpath(a.header, os.getcwd())))
        return 1
    evidence = []
    for t, lab in ((defaults_t, "defaults"), (chosen, "point")):
        if t is not None and t.values:
            evidence.append("%s (trial %d): %s" % (lab, t.number, ", ".join(
                "%s %.4g" % (m.name, v) for m, v in zip(study.objectives, t.values))))
    if val is not None:
        for r in val["sets"]:
            evidence.append("held out: %s on %s, %d points: %d worse, %d better than the defaults" % (
                os.path.basename(r["sweep"]), r["plant"], r["points"], len(r["worse_than_defaults"]),
                len(r["better_than_defaults"])))
    ht = header_text(study, digest, build, chosen, gains, defaults, verdict, evidence)
    setp = a.set_out or os.path.join(os.path.dirname(os.path.abspath(study.path)), study.name + ".set")
    for path, text in ((a.header, ht), (setp, set_file_text(study, digest, label, gains))):
        print("%s: %s %s" % (PROG, "wrote" if write_if_changed(path, text) else "unchanged",
                             os.path.relpath(path, os.getcwd())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
