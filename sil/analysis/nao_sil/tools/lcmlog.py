#!/usr/bin/python3
"""Read a SIL run's LCM log (run.log.lcm) into typed messages and NumPy arrays.

As a module (docs/sil.md "Inspecting a run" has a plotting example):

    from nao_sil.tools import lcmlog                  # PYTHONPATH=sil/analysis
    log = lcmlog.load("build/sil/ds_push_x_cpg")      # a run folder or its run.log.lcm
    tm = log["SIL_TELEMETRY"]                         # {field: array}, one row per message
    tm["t_s"], tm["zmp_m"][:, 0]                      # time (s) and the filtered ZMP x (m)
    for ev in lcmlog.events(path):                    # raw events, in log order
        msg = lcmlog.decode(ev)                       # a sil.telemetry_t, sil.sensor_t, ...

As a script:

    sil/analysis/nao_sil/tools/lcmlog.py RUN                       each channel: type, message count, fields
    sil/analysis/nao_sil/tools/lcmlog.py RUN --csv SIL_TELEMETRY   that channel as CSV on stdout (arrays
                                                  flattened: zmp_m_0, zmp_m_1, cpg_state_1_3 ...)

The log format is LCM's documented event log: each event is a big-endian header (sync word
0xEDA1DA01, u32; event number, i64; timestamp, i64 us; channel length, i32; data length,
i32), the channel name and the data. The bench stamps each event with the SIMULATION time
of its tick (sensor frame k at k * 10 ms), so t_s is simulation time, not wall time.
Messages are decoded with the Python types that `lcm-gen --python` writes from
sil/transport/lcmtypes/*.lcm at build time (build/sil/python/sil/, or the folder in $SIL_LCM_PY): they
need only the standard library, so no LCM Python module is needed (Debian ships none).
The type of each message comes from its 8-byte fingerprint, as lcm-spy finds it, not from
the channel name. Errors (not an LCM log, a truncated event, an unknown type) raise
LogError naming the file, the byte offset and the event.
"""

import argparse
import collections
import csv
import importlib.util
import os
import struct
import sys

import numpy as np

from nao_sil import layout
from nao_sil.layout import ROOT
SYNC = 0xEDA1DA01
_HEADER = struct.Struct(">IqqII")  # sync, event number, timestamp (us), channel len, data len
MAX_CHANNEL_LEN = 256              # LCM's limit on channel names
MAX_DATA_LEN = 64 * 1024 * 1024    # far above any bench message; guards against garbage

Event = collections.namedtuple("Event", "eventnum timestamp_us channel data offset")


class LogError(Exception):
    pass


def types_dir():
    return os.environ.get("SIL_LCM_PY") or os.path.join(ROOT, "build", "sil", "python")


_TYPES = None


def _load_generated(pkg_dir):
    """The generated package `sil` from its folder, without putting the folder on sys.path."""
    if "sil" in sys.modules:
        return sys.modules["sil"]
    spec = importlib.util.spec_from_file_location("sil", os.path.join(pkg_dir, "__init__.py"),
                                                  submodule_search_locations=[pkg_dir])
    pkg = importlib.util.module_from_spec(spec)
    sys.modules["sil"] = pkg
    spec.loader.exec_module(pkg)
    return pkg


def message_types():
    """{fingerprint (8 bytes): class} of the generated types (package `sil`)."""
    global _TYPES
    if _TYPES is None:
        d = types_dir()
        if not os.path.isfile(os.path.join(d, "sil", "__init__.py")):
            raise LogError("%s: no generated Python message types (run make; lcm-gen --python "
                           "writes them from sil/transport/lcmtypes/)" % os.path.join(d, "sil"))
        pkg = _load_generated(os.path.join(d, "sil"))
        _TYPES = {}
        for name in dir(pkg):
            cls = getattr(pkg, name)
            if isinstance(cls, type) and hasattr(cls, "_get_packed_fingerprint"):
                _TYPES[cls._get_packed_fingerprint()] = cls
    return _TYPES


def log_path(path):
    """A run folder's run.log.lcm, or the path itself if it is a file."""
    p = layout.in_run(path, layout.RUN_LOG) if os.path.isdir(path) else path
    if not os.path.isfile(p):
        raise LogError("%s: no such file" % p)
    return p


def events(path):
    """Yield the log's events (Event tuples) in order."""
    p = log_path(path)
    with open(p, "rb") as f:
        buf = f.read()
    off, n = 0, 0
    while off < len(buf):
        if len(buf) - off < _HEADER.size:
            raise LogError("%s: byte %d: truncated event header (%d bytes left, need %d)"
                           % (p, off, len(buf) - off, _HEADER.size))
        sync, num, ts, clen, dlen = _HEADER.unpack_from(buf, off)
        if sync != SYNC:
            raise LogError("%s: byte %d (event %d): sync word 0x%08X, not 0x%08X: not an LCM "
                           "log, or a damaged one" % (p, off, n, sync, SYNC))
        if clen == 0 or clen > MAX_CHANNEL_LEN or dlen > MAX_DATA_LEN:
            raise LogError("%s: byte %d (event %d): implausible lengths (channel %d, data %d)"
                           % (p, off, num, clen, dlen))
        start = off + _HEADER.size
        end = start + clen + dlen
        if end > len(buf):
            raise LogError("%s: byte %d (event %d): truncated event (needs %d bytes, the file "
                           "has %d)" % (p, off, num, end - off, len(buf) - off))
        try:
            channel = buf[start:start + clen].decode("ascii")
        except UnicodeDecodeError:
            raise LogError("%s: byte %d (event %d): channel name is not ASCII" % (p, off, num))
        yield Event(num, ts, channel, buf[start + clen:end], off)
        off = end
        n += 1


def decode(ev):
    """The event's message as an instance of its generated type."""
    fp = bytes(ev.data[:8])
    cls = message_types().get(fp)
    if cls is None:
        raise LogError("byte %d (event %d, channel %s): fingerprint %s is not one of the bench's "
                       "types (sil/transport/lcmtypes/); the log is from another program or an older "
                       "message definition" % (ev.offset, ev.eventnum, ev.channel, fp.hex()))
    try:
        return cls.decode(ev.data)
    except (struct.error, ValueError) as e:
        raise LogError("byte %d (event %d, channel %s): cannot decode as %s: %s"
                       % (ev.offset, ev.eventnum, ev.channel, cls.__name__, e))


def _as_array(values):
    a = np.asarray(values)
    if a.dtype == object:
        raise LogError("ragged field (variable-length arrays are not supported)")
    return a


def load(path, channels=None):
    """{channel: {field: array}} for every channel (or those listed). Each channel also has
    "t_s" (the event timestamp, s: simulation time), "eventnum" and "type" (the type name).
    Scalar fields give 1-D arrays; an array field float x[2][4] gives shape (n, 2, 4).
    Floats are the float32 values exactly (as float64)."""
    p = log_path(path)
    msgs = collections.OrderedDict()
    stamps = {}
    for ev in events(p):
        if channels is not None and ev.channel not in channels:
            continue
        try:
            m = decode(ev)
        except LogError as e:
            raise LogError("%s: %s" % (p, e))
        msgs.setdefault(ev.channel, []).append(m)
        stamps.setdefault(ev.channel, []).append((ev.timestamp_us, ev.eventnum))
    out = collections.OrderedDict()
    for ch, ms in msgs.items():
        cls = type(ms[0])
        if any(type(m) is not cls for m in ms):
            raise LogError("%s: channel %s carries more than one message type" % (p, ch))
        d = collections.OrderedDict()
        st = np.asarray(stamps[ch], dtype=np.int64)
        d["t_s"] = st[:, 0] * 1e-6
        d["eventnum"] = st[:, 1]
        d["type"] = cls.__name__
        for field in cls.__slots__:
            try:
                d[field] = _as_array([getattr(m, field) for m in ms])
            except LogError as e:
                raise LogError("%s: channel %s, field %s: %s" % (p, ch, field, e))
        out[ch] = d
    if channels is not None:
        missing = [c for c in channels if c not in out]
        if missing:
            raise LogError("%s: no messages on %s (channels present: %s)" % (
                p, ", ".join(missing), ", ".join(msgs) or "none"))
    return out


def _columns(d):
    """(header, columns) with array fields flattened: zmp_m -> zmp_m_0, zmp_m_1."""
    head, cols = [], []
    for k, v in d.items():
        if k == "type":
            continue
        v = np.asarray(v)
        if v.ndim == 1:
            head.append(k)
            cols.append(v)
            continue
        for idx in np.ndindex(*v.shape[1:]):
            head.append(k + "".join("_%d" % i for i in idx))
            cols.append(v[(slice(None),) + idx])
    return head, cols


def _fmt(x):
    if isinstance(x, (float, np.floating)):
        return "0" if x == 0 else "%.9g" % x
    return str(x)


def main(argv=None):
    ap = argparse.ArgumentParser(description="Read a SIL run's LCM log (run.log.lcm).")
    ap.add_argument("run", help="a run folder (build/sil/<run>) or an LCM log file")
    ap.add_argument("--csv", metavar="CHANNEL", help="write CHANNEL as CSV to stdout")
    a = ap.parse_args(argv)
    try:
        log = load(a.run, [a.csv] if a.csv else None)
    except LogError as e:
        print("lcmlog: %s" % e, file=sys.stderr)
        return 2
    if a.csv:
        head, cols = _columns(log[a.csv])
        w = csv.writer(sys.stdout, lineterminator="\n")
        w.writerow(head)
        for i in range(len(cols[0])):
            w.writerow([_fmt(c[i]) for c in cols])
        return 0
    print("%s:" % log_path(a.run))
    for ch, d in log.items():
        n = len(d["t_s"])
        fields = ", ".join("%s%s" % (k, "" if np.asarray(v).ndim == 1 else
                                     "[%s]" % "][".join(str(s) for s in np.asarray(v).shape[1:]))
                           for k, v in d.items() if k not in ("t_s", "eventnum", "type"))
        print("  %-14s %-12s %6d messages, t = %.2f .. %.2f s: %s" % (
            ch, d["type"], n, d["t_s"][0], d["t_s"][-1], fields))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except BrokenPipeError:
        sys.exit(0)
