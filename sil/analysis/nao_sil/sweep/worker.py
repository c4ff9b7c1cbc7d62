"""One run of a sweep (sil/analysis/sil-sweep), as a local pool thread or a Dask worker runs it.

Imported by name on both sides: the coordinator submits worker.run_job and a Dask
worker imports this module itself (start the worker with PYTHONPATH=<repo>/sil/analysis, in a
checkout where `make` has built the SIL binaries; docs/sil.md "Sweeps"). Everything a run
needs is found from this file's own location (or SIL_BIN_DIR / SIL_SCENE), so a worker runs
its own build, never the coordinator's paths. A job is plain data:

    {"key": hash or None, "scenario": path relative to the repository,
     "sets": [section.key=value], "check": resolve it first (sil-sim --check),
     "keep_root": folder to keep the run folder in (as KEY/), or None,
     "keep_dir": (optional) the folder to keep the run folder as, whatever its key}

and so is its answer: {"key", "ok", "error", "build", "metrics", "resolved"} (metrics: the
numbers the sweep tabulates, from sil/analysis/nao_sil/report/metrics.py; with "check", the key and the
resolved scenario found here, so that the check does not wait in the coordinator). The run folder itself is made in a temporary
folder under the worker's build/ and removed unless keep_root or keep_dir is given.

A temporary folder (build/sweep-tmp/KEY-*) holds a lock (.lock, flock) for as long as its
run's worker and sil-run live; each sil-run is told to end (SIGTERM) when its worker dies
(SIL_RUN_PARENT_PID: sil-run sets PR_SET_PDEATHSIG), so a SIGKILLed sweep leaves no run going,
and the next sweep (or worker) removes every folder whose lock nobody holds (remove_stale).
interrupt() stops a sweep: no new run starts, the running sil-runs get SIGINT.
"""

import fcntl
import hashlib
import json
import os
import shutil
import signal
import subprocess
import tempfile
import threading
import time

from nao_sil import layout
from nao_sil.layout import ROOT

# The metrics a sweep row carries (sil/analysis/nao_sil/report/metrics.py names and defines them).
METRICS = ("fell", "fell_time_s", "swing_foot_touchdown", "swing_foot_touchdown_time_s",
           "forward_lean_rad", "backward_swing_mag_rad", "settle_time_s")




def build_id():
    """sha256 of what decides a run besides its scenario: both nodes and the model files."""
    h = hashlib.sha256()
    sc = layout.scene()
    files = [os.path.join(layout.bin_dir(), "sil-sim"), os.path.join(layout.bin_dir(), "sil-ctl"), sc]
    mdir = os.path.dirname(sc)
    files += sorted(os.path.join(mdir, f) for f in os.listdir(mdir) if f.endswith(".xml")
                    and os.path.join(mdir, f) != sc)
    for f in files:
        h.update(os.path.basename(f).encode() + b"\0")
        with open(f, "rb") as fh:
            h.update(hashlib.sha256(fh.read()).digest())
    return h.hexdigest()[:16]


_BUILD = None
_STOP = threading.Event()     # interrupt(): no new run starts
_RUNNING = set()              # the sil-run processes of this process's jobs
_LOCK = threading.Lock()
_CLEANED = False
LEGACY_STALE_S = 3600.0       # a folder without .lock (left by an older version of this worker) this old is stale


def tmp_root():
    return os.path.join(ROOT, "build", "sweep-tmp")


def remove_stale(root=None):
    """Remove the temporary run folders whose lock nobody holds (their sweep or worker died,
    and with it their sil-run); returns how many."""
    root = root or tmp_root()
    n = 0
    try:
        names = os.listdir(root)
    except OSError:
        return 0
    for name in names:
        d = os.path.join(root, name)
        if not os.path.isdir(d) or os.path.islink(d):
            continue
        try:
            fd = os.open(os.path.join(d, ".lock"), os.O_RDONLY)
        except FileNotFoundError:
            try:
                if time.time() - os.stat(d).st_mtime < LEGACY_STALE_S:
                    continue   # being made right now, or by an older version of this worker still running
            except OSError:
                continue
            shutil.rmtree(d, ignore_errors=True)
            n += 1
            continue
        except OSError:
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            continue       # held: its run is going on
        shutil.rmtree(d, ignore_errors=True)
        os.close(fd)
        n += 1
    return n


def interrupt(sig=signal.SIGINT):
    """Stop this process's jobs: none starts from now on, each running sil-run gets sig (it
    stops its nodes and ends within a few seconds); the jobs answer "interrupted"."""
    _STOP.set()
    with _LOCK:
        procs = list(_RUNNING)
    for p in procs:
        try:
            p.send_signal(sig)
        except (ProcessLookupError, OSError):
            pass



def check(scenario, sets):
    """sil-sim --check: (True, the resolved scenario without its file path) or (False, the
    last line of its message)."""
    cmd = [os.path.join(layout.bin_dir(), "sil-sim"), os.path.join(ROOT, scenario), "--check",
           "--scene", layout.scene()]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       universal_newlines=True)
    if p.returncode != 0:
        return False, (p.stderr.strip().splitlines()[-1:] or ["exit %d" % p.returncode])[0]
    return True, json.loads(p.stdout)


def run_key(resolved, build):
    """A run's key: its resolved scenario (no file path) and the build."""
    r = dict(resolved)
    r.pop("file", None)   # where the file lies is not what ran
    blob = json.dumps(r, sort_keys=True, separators=(",", ":")) + "\n" + build
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def run_job(job):
    global _BUILD, _CLEANED
    from nao_sil.report import metrics
    if _BUILD is None:
        _BUILD = build_id()
    ans = {"key": job["key"], "ok": False, "error": None, "build": _BUILD, "metrics": None,
           "resolved": None}
    if _STOP.is_set():
        ans["error"], ans["interrupted"] = "interrupted before it started", True
        return ans
    if not _CLEANED:   # a worker's first job: what a killed sweep or worker left here
        _CLEANED = True
        remove_stale()
    if job.get("check"):
        ok, res = check(job["scenario"], job["sets"])
        if not ok:
            ans["error"] = "sil-sim --check: %s" % res
            return ans
        res.pop("file", None)
        ans["resolved"], ans["key"] = res, run_key(res, _BUILD)
    os.makedirs(tmp_root(), exist_ok=True)
    work = tempfile.mkdtemp(prefix=ans["key"] + "-", dir=tmp_root())
    # held by this worker and (inherited) its sil-run; locked before it gets its name, so
    # that remove_stale never finds an unlocked .lock of a folder in use
    lock = os.open(os.path.join(work, ".lock.new"), os.O_WRONLY | os.O_CREAT, 0o644)
    fcntl.flock(lock, fcntl.LOCK_EX)
    os.rename(os.path.join(work, ".lock.new"), os.path.join(work, ".lock"))
    out = os.path.join(work, "run")
    cmd = layout.command("sil-run") + [os.path.join(ROOT, job["scenario"]), "--out", out]
    for s in job["sets"]:
        cmd += ["--set", s]
    if job.get("inproc", True):
        cmd.append("--inproc")
    env = dict(os.environ, SIL_RUN_PARENT_PID=str(os.getpid()))
    try:
        with _LOCK:
            if _STOP.is_set():
                ans["error"], ans["interrupted"] = "interrupted before it started", True
                return ans
            p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                 universal_newlines=True, env=env, pass_fds=(lock,))
            _RUNNING.add(p)
        try:
            _, err = p.communicate()
        finally:
            with _LOCK:
                _RUNNING.discard(p)
        if p.returncode != 0:
            last = err.strip().splitlines()[-1:] or [""]
            ans["error"] = "sil-run exit %d: %s" % (p.returncode, last[0])
            if p.returncode >= 128 or p.returncode < 0 or _STOP.is_set():
                ans["interrupted"] = True   # a signal ended it: no result, and not to retry
            return ans
        m = metrics.compute_dir(out)
        ans["metrics"] = {k: m.get(k) for k in METRICS}
        ans["ok"] = True
        dst = job.get("keep_dir") or (job.get("keep_root") and os.path.join(job["keep_root"], ans["key"]))
        if dst:
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            if os.path.isdir(dst):
                shutil.rmtree(dst)
            os.replace(out, dst)
        return ans
    except Exception as e:  # a worker answers; the coordinator reports and goes on
        ans["error"] = "%s: %s" % (type(e).__name__, e)
        return ans
    finally:
        shutil.rmtree(work, ignore_errors=True)
        os.close(lock)
