"""The sweep file (docs/sil.md "Sweeps"): its grammar, its checks (FILE:LINE) and its grid of points.

A sweep file (INI, `;` or `#` comments) names a base scenario and axes over any `section.key`
that `sil-run --set` accepts; a `[cases]` section lists points one per line; a `[threshold]`
section asks for the largest survivable push force (sweep/bisect.py). Sweep(path).points() is
the grid: the cases vary slowest, then the first axis."""

import math
import os
import re

from nao_sil.layout import ROOT

PROG = "sil-sweep"
CONTROLLERS = {"both": ("nocpg", "cpg"), "cpg": ("cpg",), "nocpg": ("nocpg",)}
PSEUDO = ("scenario", "push.direction_deg", "push.magnitude_n", "case")


class SweepError(Exception):
    """Bad input (the message names FILE:LINE): exit 2, nothing run."""


_CASE_KEYS = {}   # [cases] name -> its keys (a point's label names the case, not its values)


# ------------------------------------------------------------------------ the sweep file

_DECIMAL = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def number(s, where):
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


def fmt(v):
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
        a, b, st = (number(x, where) for x in m.groups())
        if st <= 0:
            raise SweepError("%s: range step must be > 0" % where)
        if b < a:
            raise SweepError("%s: range stop %g is below its start %g" % (where, b, a))
        n = int(math.floor((b - a) / st + 1e-9)) + 1
        if n > 100000:
            raise SweepError("%s: range has %d values (at most 100000)" % (where, n))
        return [fmt(round(a + i * st, 12)) for i in range(n)]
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

    def _text(self):
        try:
            with open(self.path, encoding="utf-8") as f:
                text = f.read()
        except (OSError, UnicodeDecodeError) as e:
            raise SweepError("%s: cannot read: %s" % (self.path, e))
        if text.startswith("\ufeff"):   # a UTF-8 byte-order mark, as scenario files allow
            text = text[1:]
        return text

    def _read(self):
        text = self._text()
        section, seen, sections = None, {}, {}
        thr = {}
        for ln, raw in enumerate(text.splitlines(), 1):
            line = re.sub(r"(^|\s)[;#].*$", "", raw).strip()
            if not line:
                continue
            w = self.where(ln)
            m = re.fullmatch(r"\[([a-z_]+)\]", line)
            if m:
                section = self._section(m.group(1), w, ln, sections, thr)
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
                self._sweep_key(key, val, w, ln)
            elif section in ("set", "axes"):
                self._set_or_axis(section, key, val, w, ln)
            else:
                if key not in ("low_n", "high_n", "resolution_n"):
                    raise SweepError("%s: unknown key %s in [threshold] (known: low_n, high_n, "
                                     "resolution_n)" % (w, key))
                thr[key] = (number(val, w), ln)
        self._check(text, sections, thr)

    def _section(self, section, w, ln, sections, thr):
        """A [section] header at line ln: its name, once each, known."""
        if section not in ("sweep", "set", "axes", "threshold", "cases") + self.extra:
            raise SweepError("%s: unknown section [%s] (known: %s)" % (w, section, ", ".join(
                "[%s]" % x for x in ("sweep", "set", "axes", "cases", "threshold") + self.extra)))
        if section in sections:
            raise SweepError("%s: duplicate section [%s] (first at line %d)" % (
                w, section, sections[section]))
        sections[section] = ln
        if section == "threshold":
            thr["line"] = ln
        return section

    def _sweep_key(self, key, val, w, ln):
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

    def _set_or_axis(self, section, key, val, w, ln):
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
            return
        vals = parse_values(val, w)
        if key == "scenario":
            vals = [self._scenario_path(v, w) for v in vals]
        elif key in ("push.direction_deg", "push.magnitude_n"):
            for v in vals:
                number(v, w)
        _no_repeats(vals, key, w)
        self.axes.append((key, vals, ln))

    def _check(self, text, sections, thr):
        """The checks of the whole file, once read (in this order: the first failing one speaks)."""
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
            self.threshold = self._threshold(thr, keys)

    def _threshold(self, thr, keys):
        """[threshold] (thr: key -> (value, line); "line": its header's) as the bisection's grid."""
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
        return {"low_n": lo, "high_n": hi, "resolution_n": res, "steps": n}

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
                number(v, w)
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


def label(pt, skip=()):
    """A point as the tables and figures name it: its case (and what else varies), else key=value."""
    if "case" in pt:
        rest = dict((k, v) for k, v in pt.items() if k != "case" and k not in _CASE_KEYS.get(pt["case"], ()))
        return pt["case"] + (" (%s)" % label(rest, skip) if rest else "")
    return ", ".join("%s=%s" % (k if k != "scenario" else "scenario",
                                os.path.basename(v)[:-4] if k == "scenario" else v)
                     for k, v in pt.items() if k not in skip) or "base"
