"""sil-run: run one SIL scenario; both nodes supervised inside a private network namespace.

usage: sil/analysis/sil-run SCENARIO.ini [--set section.key=value ...] [--set-file FILE] [--out DIR] [--inproc]

--set-file FILE: one --set a line (`section.key=value`; `#` comments, blank lines), as
sil-tune writes the gains it chose (docs/tune.md); the --set keys given after it follow it.

--inproc: one process, no network: sil-sim runs the controller node's handlers on its own
memq:// LCM instance (the same encoded messages, the same ticks.csv, qpos.csv and LCM log as
the two-process udpm run; run.json "transport": "inproc"). SIL_CTL does not apply.

Writes DIR (default build/sil/<scenario file name>): ticks.csv, qpos.csv, run.log.lcm,
run.json. The run is made in a temporary folder beside DIR (.<name>.run-<pid>-*) and put in
place as a whole when it ends, so DIR always holds one run: a complete one (run.json ok: true)
or a failed one (run.json ok: false, the reason, the node that failed, each node's exit
status or signal), never files of an older run. Exit status (docs/sil.md, "Exit status"):
  0  the run completed (a fall is a result, not a failure)
  1  the run failed (a node failed, crashed, hung or was killed; lockstep error; I/O)
  2  bad input (scenario, --set, arguments, output folder: a file, a mount point, not
     writable): nothing started, nothing written (a link --out is followed)
  3  no private network namespace can be made here (user namespaces disabled)
  128+N  interrupted by signal N (130 SIGINT, 143 SIGTERM); the nodes are stopped and reaped
Environment: SIL_BIN_DIR (sil-sim, sil-ctl; default build/sil), SIL_SCENE (MuJoCo scene;
default models/scene.xml), SIL_CTL (controller command, split as by a shell; default
"$SIL_BIN_DIR/sil-ctl --quiet --idle-timeout-s T", T = max(3, the lockstep timeout + 1) s, so
that the controller never gives up before the simulator would), SIL_RUN_PARENT_PID (a
sweep's worker sets it: sil-run ends as on SIGTERM when that process dies).

Supervision: SIGINT, SIGTERM and SIGHUP are forwarded; when one node ends the other gets a
bounded time to end by itself (the simulator: its lockstep timeout plus 1 s, to write its
verdict; the controller: 2 s), then SIGTERM (with SIGCONT, so that a stopped node sees it)
and SIGKILL GRACE_S later. A stopped (SIGSTOP) node is not waited for. The nodes die with
their supervisor (PR_SET_PDEATHSIG). Debian's python3, standard library only.
"""

import ctypes
import glob
import json
import os
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from nao_sil import layout

EXIT_OK, EXIT_FAIL, EXIT_INPUT, EXIT_NONS = 0, 1, 2, 3
URL = "udpm://239.255.76.67:7667?ttl=0"
URL_UP = "udpm://239.255.76.67:7668?ttl=0"  # the controller's answers (sil-sim/sil-ctl --lcm-up)
RUN_FILES, RUN_FOLDER_OK = layout.RUN_FILES, layout.RUN_FOLDER_OK
HOPS_FILE = "ctl_hops.tmp"  # sil-ctl --hops, read and removed by sil-sim (sil/transport/sil_hops.h)
GRACE_S = 2.0           # SIGTERM -> SIGKILL
CTL_AFTER_SIM_S = 2.0   # the controller ends this soon after a complete run (shutdown message)
POLL_S = 0.01
SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
NODES = ("sil-sim", "sil-ctl")

ROOT = layout.ROOT
PROG = "sil-run"


def say(msg):
    sys.stderr.write("%s: %s\n" % (PROG, msg))
    sys.stderr.flush()


USAGE = "usage: sil-run SCENARIO.ini [--set section.key=value ...] [--set-file FILE] [--out DIR] [--inproc]"
HELP = USAGE + """

Runs one SIL scenario (docs/sil.md "Running"): the simulator and the controller node, in a
private network namespace over LCM udpm, or in one process over memq:// with --inproc.

options:
  --set section.key=value  override a scenario key (repeatable, each key once), e.g.
                           --set cpg.enabled=off, --set push.force_n="20 0 0",
                           --set controller.cpg.kx_m=0.01
  --set-file FILE          one --set a line (# comments, blank lines), e.g. the gains
                           sil-tune chose (docs/tune.md)
  --out DIR                the run folder (default build/sil/<scenario file name>); it is
                           replaced as a whole when the run ends
  --inproc                 one process, no network (the same outputs as the udpm run)
  -h, --help               this text

exit status:
  0      the run completed (a fall is a result, not a failure)
  1      the run failed (a node failed, crashed, hung or was killed; lockstep error; I/O)
  2      bad input (scenario, --set, arguments, output folder): nothing started or written
  3      no private network namespace can be made here (user namespaces disabled)
  128+N  interrupted by signal N (130 SIGINT, 143 SIGTERM)

environment: SIL_BIN_DIR (sil-sim, sil-ctl; default build/sil), SIL_SCENE (the MuJoCo
scene; default models/scene.xml), SIL_CTL (the controller command, udpm runs only)."""


def usage():
    sys.stderr.write(USAGE + " (sil-run --help: the options and exit statuses)\n")
    sys.exit(EXIT_INPUT)


def signame(n):
    try:
        return signal.Signals(n).name
    except ValueError:
        return "signal %d" % n


# ---- inside the namespace: start, watch and reap the two nodes ----------------------------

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


def inner(spec):
    """Runs as mapped root in the new user + network namespace."""
    global _libc
    stop = []
    for s in SIGNALS:
        signal.signal(s, lambda n, f: stop.append(n))
    try:
        _libc = ctypes.CDLL(None, use_errno=True)
        _libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG: die with sil-run
    except (OSError, AttributeError):
        _libc = None
    if os.getppid() == 1:  # sil-run died before the line above
        return 1
    out = {"setup_error": None, "signal": None, "nodes": {}}
    inproc = spec.get("inproc", False)
    # one port per direction (the answers on URL_UP), so that no node's LCM receive thread
    # wakes up for the datagrams it sent itself; a SIL_CTL controller gets the one URL
    up = ["--lcm-up", URL_UP] if spec["split"] else []
    sim = Node("sil-sim", spec["sim"] + (["--inproc"] if inproc else ["--lcm", URL] + up))
    ctl = Node("sil-ctl", spec["ctl"] + ["--lcm", URL] + up)
    nodes = (sim,) if inproc else (sim, ctl)
    for args, what in () if inproc else (
            (["link", "set", "lo", "up"], "bring up lo"),
            (["route", "add", "224.0.0.0/4", "dev", "lo"], "route multicast to lo")):
        r = subprocess.run([spec["ip"]] + args, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            out["setup_error"] = "cannot %s in the namespace: %s" % (what, r.stderr.strip())
            break
    if out["setup_error"] is None:
        try:
            if not inproc:
                ctl.start()
            sim.start()
        except OSError as e:
            out["setup_error"] = "cannot start %s: %s" % (" ".join(ctl.argv if sim.proc is None and ctl.proc is None else sim.argv), e)
            # fall through: the started one is stopped and reaped below
            for n in nodes:
                n.plan_term(time.monotonic())
    order = 0
    acted_on_stop = False
    while sim.alive() or ctl.alive():
        now = time.monotonic()
        for n in nodes:
            if n.poll(order + 1):
                order += 1
        if stop and not acted_on_stop:
            acted_on_stop = True
            out["signal"] = signame(stop[0])
            for n in nodes:
                n.plan_term(now)
        if sim.rc is not None and ctl.alive():
            ctl.plan_term(now + (CTL_AFTER_SIM_S if sim.rc == 0 else 0.0))
        if ctl.rc is not None and sim.alive():
            if _stopped(sim.proc.pid):
                sim.plan_term(now)
            else:
                sim.plan_term(now + (spec["timeout_s"] + 1.0 if ctl.rc != 0 else spec["timeout_s"] + 5.0))
        for n in nodes:
            n.escalate(now)
        time.sleep(POLL_S)
    out["nodes"] = {"sil-sim": sim.report()}
    if not inproc:
        out["nodes"]["sil-ctl"] = ctl.report()
    os.write(spec["report_fd"], json.dumps(out).encode())
    os.close(spec["report_fd"])
    return 0


# ---- outside: arguments, checks, the namespace, the run folder -----------------------------

def read_set_file(path):
    """The --set items of a set file (one `section.key=value` a line, `#` comments); raises
    ValueError('FILE:LINE: ...') on a line that is not one."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise ValueError("%s: cannot read: %s" % (path, e))
    out = []
    for ln, raw in enumerate(lines, 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        key, eq, val = (x.strip() for x in line.partition("="))
        if not eq or not val or not key or " " in key:
            raise ValueError("%s:%d: expected section.key=value, got '%s'" % (path, ln, line))
        out.append("%s=%s" % (key, val))
    return out


def parse_args(argv):
    scenario, sets, out, inproc = None, [], None, False
    i = 0
    while i < len(argv):
        a = argv[i]
        if a in ("-h", "--help"):
            sys.stdout.write(HELP + "\n")
            sys.exit(EXIT_OK)
        if a == "--inproc":
            inproc = True
            i += 1
            continue
        if a in ("--set", "--out", "--set-file"):
            if i + 1 >= len(argv):
                usage()
            if a == "--set":
                sets.append(argv[i + 1])
            elif a == "--set-file":
                try:
                    sets += read_set_file(argv[i + 1])
                except ValueError as e:
                    say(str(e))
                    sys.exit(EXIT_INPUT)
            else:
                if out is not None:
                    say("--out given twice ('%s' and '%s'): give one output folder" % (out, argv[i + 1]))
                    sys.exit(EXIT_INPUT)
                out = argv[i + 1]
            i += 2
            continue
        if a.startswith("-") or scenario is not None:
            usage()
        scenario = a
        i += 1
    if scenario is None:
        usage()
    return scenario, sets, out, inproc


def find_ip():
    for p in [os.path.join(d, "ip") for d in os.environ.get("PATH", "").split(":") if d] + \
             ["/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"]:
        if os.access(p, os.X_OK):
            return p
    return None


def namespace_cmd():
    """The unshare command that gives a private network namespace, or exit 3."""
    try:
        r = subprocess.run(["unshare", "--user", "--map-root-user", "--net", "true"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if r.returncode == 0:
            return ["unshare", "--user", "--map-root-user", "--net"]
        why = r.stderr.strip()
        if os.geteuid() == 0 and subprocess.run(["unshare", "--net", "true"], stdout=subprocess.DEVNULL,
                                                stderr=subprocess.DEVNULL).returncode == 0:
            return ["unshare", "--net"]
    except OSError as e:
        why = str(e)
    say("cannot create a private network namespace: unprivileged user namespaces are disabled "
        "on this machine (%s); enable them (sysctl user.max_user_namespaces, or "
        "kernel.unprivileged_userns_clone=1 on older Debian kernels) or run as root. The bench "
        "never runs LCM multicast outside a private namespace (docs/sil.md)" % why)
    sys.exit(EXIT_NONS)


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


def die_with_parent():
    """SIL_RUN_PARENT_PID=PID (set by a sweep's worker, sil/analysis/nao_sil/sweep/worker.py): end as on
    SIGTERM when that parent dies (PR_SET_PDEATHSIG), so a SIGKILLed sweep leaves no run
    going; if it has died already, stop at once."""
    ppid = os.environ.pop("SIL_RUN_PARENT_PID", None)
    if not ppid:
        return
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if str(os.getppid()) != ppid:
        say("the sweep that started this run (pid %s) has ended; not running" % ppid)
        sys.exit(128 + int(signal.SIGTERM))


def outer(argv):
    die_with_parent()
    scenario, sets, out, inproc = parse_args(argv)
    bindir = layout.bin_dir()
    scene = layout.scene()
    sim_bin, ctl_bin = os.path.join(bindir, "sil-sim"), os.path.join(bindir, "sil-ctl")
    for b in (sim_bin, ctl_bin):
        if not os.access(b, os.X_OK):
            say("%s not built (run make)" % b)
            sys.exit(EXIT_FAIL)
    if out is None:
        out = os.path.join(ROOT, "build", "sil", os.path.splitext(os.path.basename(scenario))[0])
    out = os.path.abspath(out.rstrip("/") or "/")
    if os.path.islink(out):   # the run goes where the link points; the link stays
        out = os.path.realpath(out)
    set_args = [x for s in sets for x in ("--set", s)]

    # 1. the scenario, the overrides and the model's sites (nothing is started or written)
    r = subprocess.run([sim_bin, scenario] + set_args + ["--scene", scene, "--check"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    # its messages are sil-run's to the user, who typed sil-run
    for line in r.stderr.decode(errors="replace").splitlines():
        say(line[len("sil-sim: "):] if line.startswith("sil-sim: ") else line)
    if r.returncode != 0:
        sys.exit(r.returncode if r.returncode in (1, 2) else EXIT_FAIL)
    try:
        echo = json.loads(r.stdout)
        timeout_s = float(echo["bench"]["timeout_s"])
    except (ValueError, KeyError, TypeError):
        say("sil-sim --check printed no scenario echo")
        sys.exit(EXIT_FAIL)
    ctl_cmd = os.environ.get("SIL_CTL") or "%s --quiet --idle-timeout-s %g" % (
        shlex.quote(ctl_bin), max(3.0, timeout_s + 1.0))
    ctl_argv = shlex.split(ctl_cmd)
    # 2. the network namespace, the ip command and the output folder, still before starting
    if inproc and os.environ.get("SIL_CTL"):
        say("--inproc runs the built-in controller node; SIL_CTL (%s) cannot apply: unset it or "
            "drop --inproc" % os.environ["SIL_CTL"])
        sys.exit(EXIT_INPUT)
    ip = find_ip() if not inproc else "ip"
    if ip is None:
        say("the ip command (Debian package iproute2) is missing")
        sys.exit(EXIT_FAIL)
    ns = namespace_cmd() if not inproc else []  # memq:// sends nothing on any network
    check_out(out)
    parent, base = os.path.dirname(out), os.path.basename(out)
    clean_stale(parent, base)

    stop = []
    child = []

    def on_signal(n, frame):
        stop.append(n)
        for c in child:
            try:
                os.kill(c.pid, n)
            except ProcessLookupError:
                pass
    for s in SIGNALS:
        signal.signal(s, on_signal)

    try:
        tmp = tempfile.mkdtemp(prefix=".%s.run-%d-" % (base, os.getpid()), dir=parent)
        os.chmod(tmp, 0o755)
    except OSError as e:
        say("%s: cannot create the run's temporary folder: %s" % (parent, e.strerror))
        sys.exit(EXIT_INPUT)

    rfd, wfd = os.pipe()
    # the built-in controller's per-frame timestamps, for the simulator's run.json
    # "transport_hops_us" (sil/transport/sil_hops.h); a SIL_CTL controller gives none
    hops = os.path.join(tmp, HOPS_FILE)
    hops_args = ["--hops", hops] if not inproc and not os.environ.get("SIL_CTL") else []
    spec = {"ip": ip, "ctl": ctl_argv + hops_args, "timeout_s": timeout_s, "report_fd": wfd,
            "inproc": inproc, "split": not os.environ.get("SIL_CTL"), "sim": [sim_bin, scenario] + set_args + ["--out", tmp, "--out-label",
                                                                      out, "--scene", scene] + hops_args}
    rep = None
    if not stop:
        try:
            p = subprocess.Popen(ns + layout.command("sil-run") + ["--in-namespace",
                                       json.dumps(spec)], pass_fds=(wfd,))
            child.append(p)
        except OSError as e:
            rep = {"setup_error": "cannot start %s: %s" % (ns[0], e), "nodes": None}
    os.close(wfd)
    data = b""
    if child:
        deadline = None
        while True:
            try:
                rc = child[0].wait(timeout=0.1)
                break
            except subprocess.TimeoutExpired:
                pass
            if stop and deadline is None:  # the supervisor needs at most about 2 GRACE_S
                deadline = time.monotonic() + 3 * GRACE_S
            if deadline is not None and time.monotonic() > deadline:
                child[0].kill()
        while True:
            chunk = os.read(rfd, 65536)
            if not chunk:
                break
            data += chunk
        if data:
            rep = json.loads(data)
        elif rep is None:
            rep = {"setup_error": "the supervisor in the namespace ended without a report (%s)"
                   % ("exit status %d" % rc if rc >= 0 else signame(-rc)), "nodes": None}
    os.close(rfd)
    if rep is None:
        rep = {"setup_error": None, "signal": None, "nodes": None}

    for p in (hops, hops + ".tmp"):  # sil-sim removes it once read; not if it failed first
        if os.path.exists(p):
            os.remove(p)
    run_json = os.path.join(tmp, "run.json")
    sim_json = None
    if os.path.exists(run_json):
        try:
            with open(run_json) as f:
                sim_json = json.load(f)
        except ValueError:
            sim_json = None
    if rep.get("nodes") is None:
        code, node, reason = (128 + stop[0], PROG, "interrupted by %s" % signame(stop[0])) if stop \
            else (EXIT_FAIL, PROG, rep.get("setup_error"))
    else:
        code, node, reason = verdict(rep, sim_json, stop)
    if code != EXIT_OK:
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
        doc["outputs"] = sorted(n for n in os.listdir(tmp) if n != "run.json.tmp")
        if "run.json" not in doc["outputs"]:
            doc["outputs"].append("run.json")
        try:
            write_json(run_json, doc)
        except OSError as e:
            say("%s: cannot write: %s" % (run_json, e.strerror))
    try:
        install(tmp, out)
    except OSError as e:
        say("%s: cannot put the run in place: %s (the run is in %s)" % (out, e.strerror, tmp))
        sys.exit(EXIT_FAIL)
    if code != EXIT_OK:
        say("FAILED (%s): %s; run folder %s (run.json ok: false)" % (node, reason, out))
    return code


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--in-namespace":
        sys.exit(inner(json.loads(sys.argv[2])))
    sys.exit(outer(sys.argv[1:]))


if __name__ == "__main__":
    main()
