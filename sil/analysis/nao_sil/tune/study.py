"""A tuning study's file (docs/tune.md): its gains ([params]), objectives and constraints,
training pushes (parts: sweeps and their points) and validation; errors name FILE:LINE."""

import copy
import hashlib
import json
import math
import os
import re
import warnings

from nao_sil.layout import ROOT
from nao_sil.sweep.spec import Sweep, SweepError, fmt, label, number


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


def optuna_module():
    warnings.filterwarnings("ignore", module="optuna")
    import optuna
    optuna.logging.set_verbosity(optuna.logging.ERROR)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    return optuna


def fmt_gain(v):
    """A gain as --set gives it: six significant digits, the shortest form."""
    if isinstance(v, int):
        return "%d" % v
    return fmt(float("%.6g" % v))


def _num(s, where):
    try:
        return number(s, where)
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
        d = optuna_module().distributions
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
            return "choice " + ", ".join(fmt_gain(c) for c in self.choices)
        return "%s : %s%s" % (fmt_gain(self.lo), fmt_gain(self.hi),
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
        return "%s %s %s" % (s, self.op, fmt_gain(self.bound))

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
        self.names = [pt.get("case") or label(pt) for pt in self.points]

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
        self.slines = slines
        st = self._read_study(sec, slines, nlines, seed, trials)
        # the files the study names (for its hash)
        self.files = [path]
        self._read_pushes(sec, slines, st, cli_sets)
        self._read_params(sec, slines)
        self._read_measures(sec, slines, st)
        self._read_validate(sec, plants)

    def _where(self, ln):
        return "%s:%d" % (self.path, ln)

    def _read_study(self, sec, slines, nlines, seed, trials):
        """The sections known, [study]'s keys: the sampler, the batches, the baseline; its keys."""
        path, w = self.path, self._where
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
        return st

    def _read_pushes(self, sec, slines, st, cli_sets):
        """The training pushes ([cases]/[axes] or train = FILE) and the paper's claim runs, as parts."""
        path, w = self.path, self._where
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

    def _read_params(self, sec, slines):
        """[params]: the gains, none set by a training sweep."""
        w = self._where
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

    def _read_measures(self, sec, slines, st):
        """[objectives] and [constraints], each measurable on the training pushes."""
        w = self._where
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

    def _read_validate(self, sec, plants):
        """[validate]: the held-out sweep and the map, their plants, the candidates."""
        path, w = self.path, self._where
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

    def _sweep(self, p, extra=()):
        try:
            return Sweep(p, extra=extra)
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
