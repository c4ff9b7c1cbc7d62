"""Reading one SIL run folder (build/sil/<run>/): ticks.csv, run.json, qpos.csv.

Every reader raises InputError with a message naming the file (and line, column or key)
so that the command-line tools can print it and exit with status 2. Nothing here writes.

ticks.csv: one header row, then one row per 10 ms control tick; the columns this
package needs are listed in TICKS_REQUIRED (others are ignored). Frames: world frame of
MuJoCo for the simulator's quantities (com_*, cop_*, *foot_*), the controller's ground
frame for its telemetry (zmp_*, pog_*, dz_*, fc_*, feed_*, cpg_*). Angles in rad, forces
in N, lengths in m, time in s.
"""

import csv
import json
import math
import os

from nao_sil import layout, pyneeds
pyneeds.require("numpy")
import numpy as np  # noqa: E402

TICKS_REQUIRED = (
    "t_s", "seq", "status",
    "push_fx_n", "push_fy_n", "push_fz_n",
    "torso_roll_rad", "torso_pitch_rad",
    "com_x_m", "com_y_m", "com_z_m",
    "lfoot_fz_n", "rfoot_fz_n",
    "zmp_x_m", "zmp_y_m", "pog_x_m", "pog_y_m", "dz_x_m", "dz_y_m",
    "fc_raw_x_n", "fc_raw_y_n", "fc_x_n", "fc_y_n", "cpg_x", "cpg_y",
)
# Columns read when present (plots use them; metrics do not need them).
TICKS_OPTIONAL = (
    "cop_x_m", "cop_y_m", "lfoot_z_m", "rfoot_z_m", "feed_x", "feed_y",
    "pelvis_dx_m", "pelvis_dy_m", "hip_dpitch_rad", "hip_droll_rad",
    "pulse_phase_x", "pulse_phase_y", "posture_phase", "support",
)
# Columns that may hold "nan" (the simulator logs nan when there is no floor contact).
TICKS_NAN_OK = ("cop_x_m", "cop_y_m")
# ctl_mode_t values (firmware/ctl_io.h) and their names.
SUPPORT_NAMES = {0: "double", 1: "left", 2: "right"}


class InputError(Exception):
    """A missing, unreadable or corrupt input; the message names file and place."""


def _num(text, path, line_no, col):
    try:
        v = float(text)
    except ValueError:
        raise InputError("%s:%d: column '%s': '%s' is not a number" % (path, line_no, col, text))
    if math.isnan(v) and col in TICKS_NAN_OK:
        return v
    if not math.isfinite(v):
        raise InputError("%s:%d: column '%s': value %s is not finite" % (path, line_no, col, text))
    return v


def _support_value(text, path, line_no):
    t = text.strip().lower()
    for k, name in SUPPORT_NAMES.items():
        if t == name:
            return float(k)
    return _num(text, path, line_no, "support")


def read_ticks(path):
    """Return {column: numpy array} for the required and the present optional columns."""
    if not os.path.isfile(path):
        raise InputError("%s: missing (no such file)" % path)
    try:
        f = open(path, newline="")
    except OSError as e:
        raise InputError("%s: cannot open: %s" % (path, e.strerror))
    with f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise InputError("%s: empty file (no header row)" % path)
        except csv.Error as e:
            raise InputError("%s:1: %s" % (path, e))
        header = [h.strip() for h in header]
        missing = [c for c in TICKS_REQUIRED if c not in header]
        if missing:
            raise InputError("%s: missing column%s %s" % (path, "s" if len(missing) > 1 else "",
                                                          ", ".join(missing)))
        wanted = [c for c in TICKS_REQUIRED + TICKS_OPTIONAL if c in header]
        idx = {c: header.index(c) for c in wanted}
        cols = {c: [] for c in wanted}
        n_fields = len(header)
        line_no = 1
        try:
            for row in reader:
                line_no += 1
                if not row:
                    continue
                if len(row) != n_fields:
                    raise InputError("%s:%d: %d fields, the header has %d"
                                     % (path, line_no, len(row), n_fields))
                for c in wanted:
                    text = row[idx[c]]
                    if c == "support":
                        cols[c].append(_support_value(text, path, line_no))
                    else:
                        cols[c].append(_num(text, path, line_no, c))
        except csv.Error as e:
            raise InputError("%s:%d: %s" % (path, line_no, e))
    out = {c: np.asarray(v, dtype=float) for c, v in cols.items()}
    t = out["t_s"]
    if t.size < 2:
        raise InputError("%s: fewer than 2 data rows" % path)
    bad = np.nonzero(np.diff(t) <= 0.0)[0]
    if bad.size:
        raise InputError("%s:%d: t_s does not increase (%.6f after %.6f)"
                         % (path, int(bad[0]) + 3, t[bad[0] + 1], t[bad[0]]))
    return out


def read_run_json(path):
    if not os.path.isfile(path):
        raise InputError("%s: missing (no such file)" % path)
    try:
        with open(path) as f:
            data = json.load(f)
    except OSError as e:
        raise InputError("%s: cannot open: %s" % (path, e.strerror))
    except ValueError as e:
        raise InputError("%s: not valid JSON: %s" % (path, e))
    if not isinstance(data, dict):
        raise InputError("%s: top level is not a JSON object" % path)
    return data


_MISSING = object()


def lookup(data, *paths, default=_MISSING, where=None):
    """First present value among dotted key paths ('scenario.push.start_s').

    Raises InputError naming `where` and the first path when none is present and no
    default is given."""
    for p in paths:
        node = data
        ok = True
        for part in p.split("."):
            if isinstance(node, dict) and part in node:
                node = node[part]
            else:
                ok = False
                break
        if ok:
            return node
    if default is _MISSING:
        raise InputError("%s: missing key '%s'" % (where or layout.RUN_JSON, paths[0]))
    return default


def as_bool(v, where, key):
    if isinstance(v, bool):
        return v
    if isinstance(v, (int, float)) and v in (0, 1):
        return bool(v)
    if isinstance(v, str) and v.strip().lower() in ("on", "off", "true", "false", "yes", "no",
                                                     "1", "0"):
        return v.strip().lower() in ("on", "true", "yes", "1")
    raise InputError("%s: key '%s': %r is not a boolean" % (where, key, v))


def as_float_or_none(v, where, key):
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError("%s: key '%s': %r is not a finite number" % (where, key, v))
    return float(v)


def atomic_write_text(path, text):
    """Write text to path via a temporary file in the same folder and a rename."""
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
