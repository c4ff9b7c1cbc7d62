"""sil-run inside its private network namespace: start, watch and reap the two nodes
(sil-sim, sil-ctl; sil-sim alone with --inproc) and report how each ended to the outer
sil-run (nao_sil/run.py) as JSON on a pipe. Supervision (docs/sil.md "Exit status"): SIGINT,
SIGTERM and SIGHUP are forwarded; when one node ends the other gets a bounded time to end by
itself, then SIGTERM (with SIGCONT) and SIGKILL GRACE_S later; a stopped (SIGSTOP) node is
not waited for; the nodes die with their supervisor (PR_SET_PDEATHSIG). Standard library only.
"""

import ctypes
import json
import os
import signal
import subprocess
import time

URL = "udpm://239.255.76.67:7667?ttl=0"
URL_UP = "udpm://239.255.76.67:7668?ttl=0"  # the controller's answers (sil-sim/sil-ctl --lcm-up)
GRACE_S = 2.0           # SIGTERM -> SIGKILL
CTL_AFTER_SIM_S = 2.0   # the controller ends this soon after a complete run (shutdown message)
POLL_S = 0.01
SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
NODES = ("sil-sim", "sil-ctl")


def signame(n):
    try:
        return signal.Signals(n).name
    except ValueError:
        return "signal %d" % n


_libc = None


def _child_setup():
    """In each node before exec: its own process group (a terminal's ^C reaches only the
    supervisor, which decides), and SIGKILL when the supervisor dies."""
    os.setpgid(0, 0)
    if _libc is not None:
        _libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
    for s in SIGNALS:
        signal.signal(s, signal.SIG_DFL)


def _stopped(pid):
    try:
        with open("/proc/%d/stat" % pid) as f:
            return f.read().rsplit(")", 1)[1].split()[0] in ("T", "t")
    except (OSError, IndexError):
        return False


class Node:
    def __init__(self, name, argv):
        self.name, self.argv = name, argv
        self.proc = None
        self.rc = None
        self.end_order = None
        self.term_at = None      # when to send SIGTERM (monotonic s), None: not planned
        self.kill_at = None
        self.sent = None         # last signal the supervisor sent

    def start(self):
        self.proc = subprocess.Popen(self.argv, preexec_fn=_child_setup, close_fds=True)

    def alive(self):
        return self.proc is not None and self.rc is None

    def poll(self, order):
        if self.alive():
            rc = self.proc.poll()
            if rc is not None:
                self.rc, self.end_order = rc, order
                return True
        return False

    def signal(self, sig):
        if self.alive():
            try:
                os.kill(self.proc.pid, sig)
            except ProcessLookupError:
                pass

    def plan_term(self, at):
        if self.term_at is None or at < self.term_at:
            self.term_at = at

    def escalate(self, now):
        if not self.alive():
            return
        if self.kill_at is not None and now >= self.kill_at:
            self.signal(signal.SIGKILL)
            self.sent = "SIGKILL"
            self.kill_at = now + 3600.0   # once
        elif self.term_at is not None and now >= self.term_at and self.kill_at is None:
            self.signal(signal.SIGTERM)
            self.signal(signal.SIGCONT)
            self.sent = "SIGTERM"
            self.kill_at = now + GRACE_S

    def report(self):
        r = {"argv": self.argv, "pid": self.proc.pid if self.proc else None,
             "started": self.proc is not None, "exit_status": None, "signal": None,
             "ended": self.end_order, "supervisor_sent": self.sent}
        if self.rc is not None:
            if self.rc >= 0:
                r["exit_status"] = self.rc
            else:
                r["signal"] = signame(-self.rc)
        return r




def _die_with_sil_run():
    """PR_SET_PDEATHSIG for this supervisor and, through _child_setup, its nodes; False when
    sil-run has died already."""
    global _libc
    try:
        _libc = ctypes.CDLL(None, use_errno=True)
        _libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG: die with sil-run
    except (OSError, AttributeError):
        _libc = None
    return os.getppid() != 1  # sil-run died before the line above


def _net_up(ip):
    """lo up and multicast routed to it; the reason when a step fails, else None."""
    for args, what in ((["link", "set", "lo", "up"], "bring up lo"),
                       (["route", "add", "224.0.0.0/4", "dev", "lo"], "route multicast to lo")):
        r = subprocess.run([ip] + args, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            return "cannot %s in the namespace: %s" % (what, r.stderr.strip())
    return None


def _start(sim, ctl, nodes, inproc):
    """Start the nodes (the controller first); the reason when one cannot be, the started
    one then planned to be stopped (and reaped by _watch)."""
    try:
        if not inproc:
            ctl.start()
        sim.start()
    except OSError as e:
        for n in nodes:
            n.plan_term(time.monotonic())
        return "cannot start %s: %s" % (" ".join(ctl.argv if sim.proc is None and ctl.proc is None else sim.argv), e)
    return None


def _watch(sim, ctl, nodes, stop, timeout_s):
    """Poll the nodes until both have ended, stopping the other when one ends and both on a
    signal (stop: the signals received); returns the name of the first such signal or None."""
    order = 0
    got = None
    while sim.alive() or ctl.alive():
        now = time.monotonic()
        for n in nodes:
            if n.poll(order + 1):
                order += 1
        if stop and got is None:
            got = signame(stop[0])
            for n in nodes:
                n.plan_term(now)
        if sim.rc is not None and ctl.alive():
            ctl.plan_term(now + (CTL_AFTER_SIM_S if sim.rc == 0 else 0.0))
        if ctl.rc is not None and sim.alive():
            if _stopped(sim.proc.pid):
                sim.plan_term(now)
            else:
                sim.plan_term(now + (timeout_s + 1.0 if ctl.rc != 0 else timeout_s + 5.0))
        for n in nodes:
            n.escalate(now)
        time.sleep(POLL_S)
    return got


def inner(spec):
    """Runs as mapped root in the new user + network namespace."""
    stop = []
    for s in SIGNALS:
        signal.signal(s, lambda n, f: stop.append(n))
    if not _die_with_sil_run():
        return 1
    out = {"setup_error": None, "signal": None, "nodes": {}}
    inproc = spec.get("inproc", False)
    # one port per direction (the answers on URL_UP), so that no node's LCM receive thread
    # wakes up for the datagrams it sent itself; a SIL_CTL controller gets the one URL
    up = ["--lcm-up", URL_UP] if spec["split"] else []
    sim = Node("sil-sim", spec["sim"] + (["--inproc"] if inproc else ["--lcm", URL] + up))
    ctl = Node("sil-ctl", spec["ctl"] + ["--lcm", URL] + up)
    nodes = (sim,) if inproc else (sim, ctl)
    if not inproc:
        out["setup_error"] = _net_up(spec["ip"])
    if out["setup_error"] is None:
        out["setup_error"] = _start(sim, ctl, nodes, inproc)
    out["signal"] = _watch(sim, ctl, nodes, stop, spec["timeout_s"])
    out["nodes"] = {"sil-sim": sim.report()}
    if not inproc:
        out["nodes"]["sil-ctl"] = ctl.report()
    os.write(spec["report_fd"], json.dumps(out).encode())
    os.close(spec["report_fd"])
    return 0
