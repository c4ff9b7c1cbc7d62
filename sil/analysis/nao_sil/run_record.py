"""sil-run's run record: the output folder's checks, the run's verdict (exit status, the node
that failed, the reason) from how the nodes ended, the failed run's run.json, and the finished
run folder put in place as a whole. Standard library only.
"""

import ctypes
import glob
import json
import os
import shutil
import signal
import sys

from nao_sil import layout
from nao_sil.run_supervise import signame

# Exit statuses (docs/sil.md "Exit status"); 128+N: interrupted by signal N.
EXIT_OK, EXIT_FAIL, EXIT_INPUT, EXIT_NONS = 0, 1, 2, 3
RUN_FILES, RUN_FOLDER_OK = layout.RUN_FILES, layout.RUN_FOLDER_OK
PROG = "sil-run"


def say(msg):
    sys.stderr.write("%s: %s\n" % (PROG, msg))
    sys.stderr.flush()


def check_out(out):
    """Refuse an --out that is not (or cannot become) a run folder; exit 2."""
    if os.path.lexists(out) and not os.path.isdir(out):
        say("%s: exists and is not a folder" % out)
        sys.exit(EXIT_INPUT)
    if os.path.isdir(out) and os.path.ismount(out):
        say("%s: is a mount point: a run folder is replaced as a whole (a rename), which a "
            "mount point cannot be; give a folder inside it" % out)
        sys.exit(EXIT_INPUT)
    if os.path.isdir(out) and not os.access(out, os.W_OK | os.X_OK):
        say("%s: cannot write the output folder (read-only or not yours)" % out)
        sys.exit(EXIT_INPUT)
    if os.path.isdir(out):
        alien = sorted(n for n in os.listdir(out)
                       if n not in RUN_FOLDER_OK and not n.endswith(".tmp"))
        if alien:
            say("%s: holds files that are not a run's (%s); refusing to replace it: give "
                "another --out" % (out, ", ".join(alien[:5])))
            sys.exit(EXIT_INPUT)
    parent = os.path.dirname(out)
    try:
        os.makedirs(parent, exist_ok=True)
    except OSError as e:
        say("%s: cannot create the output folder's parent: %s" % (parent, e.strerror))
        sys.exit(EXIT_INPUT)
    if not os.access(parent, os.W_OK | os.X_OK):
        say("%s: cannot write the output folder's parent (%s)" % (out, parent))
        sys.exit(EXIT_INPUT)


def clean_stale(parent, base):
    """Temporary folders of runs whose sil-run no longer exists (killed with SIGKILL)."""
    for p in glob.glob(os.path.join(parent, ".%s.run-*" % glob.escape(base))):
        try:
            pid = int(os.path.basename(p)[len(base) + 6:].split("-")[0])
            os.kill(pid, 0)
        except ProcessLookupError:
            shutil.rmtree(p, ignore_errors=True)
        except (ValueError, PermissionError):
            pass


def write_json(path, obj):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=2)
        f.write("\n")
    os.replace(tmp, path)


def install(tmp, out):
    """Put the finished run folder in place of out, as a whole."""
    if os.path.isdir(out):
        libc = ctypes.CDLL(None, use_errno=True)
        AT_FDCWD, RENAME_EXCHANGE = -100, 2
        if libc.renameat2(AT_FDCWD, tmp.encode(), AT_FDCWD, out.encode(), RENAME_EXCHANGE) == 0:
            if os.path.islink(tmp) or not os.path.isdir(tmp):
                os.remove(tmp)   # (outer() resolves a link --out; never leave one behind)
            else:
                shutil.rmtree(tmp, ignore_errors=True)  # now the older run
            return
        old = tmp + ".old"
        os.rename(out, old)
        os.rename(tmp, out)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.rename(tmp, out)


def verdict(rep, sim_json, stop):
    """(exit status, failed node or None, reason or None) from the nodes' ends."""
    if stop or rep.get("signal"):
        sig = stop[0] if stop else signal.Signals[rep["signal"]]
        return 128 + int(sig), PROG, "interrupted by %s" % signame(int(sig))
    if rep.get("setup_error"):
        return EXIT_FAIL, PROG, rep["setup_error"]
    nodes = rep["nodes"]
    sim = nodes["sil-sim"]
    ctl = nodes.get("sil-ctl") or {"exit_status": 0, "signal": None, "supervisor_sent": None,
                                   "ended": None}  # --inproc: no controller process
    if sim["exit_status"] == 0 and ctl["exit_status"] == 0:
        return EXIT_OK, None, None

    def how(n):
        if n["signal"]:
            sent = n["supervisor_sent"]
            return ("killed by %s" % n["signal"]) if sent else ("ended by %s (crash or killed)" % n["signal"])
        return "exit status %d" % n["exit_status"]

    # a node that ended by a signal nobody here sent, or that failed first on its own
    own = [(n["ended"], name) for name, n in nodes.items()
           if n["ended"] and not n["supervisor_sent"] and n["exit_status"] != 0]
    own.sort()
    sim_err = (sim_json or {}).get("error")
    if own and own[0][1] == "sil-ctl":
        return EXIT_FAIL, "sil-ctl", "sil-ctl ended first (%s)" % how(ctl)
    if sim["exit_status"] not in (0, None):
        node = (sim_json or {}).get("failed_node") or "sil-sim"
        return (sim["exit_status"] if sim["exit_status"] in (1, 2) else EXIT_FAIL), node, \
            sim_err or "sil-sim %s" % how(sim)
    if sim["exit_status"] is None:
        return EXIT_FAIL, "sil-sim", "sil-sim %s" % how(sim)
    if ctl["supervisor_sent"]:
        return EXIT_FAIL, "sil-ctl", "sil-ctl did not end after the run; %s" % how(ctl)
    return EXIT_FAIL, "sil-ctl", "sil-ctl failed after the run (%s)" % how(ctl)




def read_sim_json(run_json):
    """sil-sim's run.json of the run, or None (not written, or cut short)."""
    if not os.path.exists(run_json):
        return None
    try:
        with open(run_json) as f:
            return json.load(f)
    except ValueError:
        return None


def judge(rep, sim_json, stop):
    """(exit status, failed node or None, reason or None) of the run: verdict(), or the
    supervisor's own failure when it reported no nodes."""
    if rep.get("nodes") is None:
        return (128 + stop[0], PROG, "interrupted by %s" % signame(stop[0])) if stop \
            else (EXIT_FAIL, PROG, rep.get("setup_error"))
    return verdict(rep, sim_json, stop)


def write_failed(tmp, sim_json, echo, rep, code, node, reason):
    """The failed run's run.json: sil-sim's with the verdict, or sil-run's own when sil-sim
    wrote none (then with the scenario echo)."""
    run_json = layout.in_run(tmp, layout.RUN_JSON)
    doc = sim_json if isinstance(sim_json, dict) else {
        "scenario": echo, "ticks": None,
        "note": "sil-sim wrote no run.json: this one is sil-run's; files ending in .tmp are "
                "the failed run's partial outputs"}
    err = doc.get("error")
    doc["ok"] = False
    doc["error"] = reason if not err or err == reason else (
        err if node == "sil-sim" or reason in err else "%s; sil-sim: %s" % (reason, err))
    doc["exit_status"] = code
    doc["failed_node"] = node
    doc["nodes"] = rep.get("nodes")
    doc["outputs"] = sorted(n for n in os.listdir(tmp) if n != layout.RUN_JSON + ".tmp")
    if layout.RUN_JSON not in doc["outputs"]:
        doc["outputs"].append(layout.RUN_JSON)
    try:
        write_json(run_json, doc)
    except OSError as e:
        say("%s: cannot write: %s" % (run_json, e.strerror))
