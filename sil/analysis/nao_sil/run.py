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

This module is the outer half (arguments, checks, the run folder); run_supervise.py the inner
half (the nodes, in the namespace), run_netns.py the namespace set-up, run_record.py the
verdict and the run folder's record.
"""

import ctypes
import json
import os
import shlex
import signal
import subprocess
import sys
import tempfile

from nao_sil import layout
from nao_sil.run_netns import find_ip, namespace_cmd, supervise
from nao_sil.run_record import (EXIT_FAIL, EXIT_INPUT, EXIT_OK,
                                check_out, clean_stale, install, judge, read_sim_json, say,
                                write_failed)
from nao_sil.run_supervise import SIGNALS, inner

HOPS_FILE = "ctl_hops.tmp"  # sil-ctl --hops, read and removed by sil-sim (sil/transport/sil_hops.h)
ROOT = layout.ROOT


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



def check_binaries(bindir):
    """sil-sim and sil-ctl in bindir, or exit 1."""
    sim_bin, ctl_bin = os.path.join(bindir, "sil-sim"), os.path.join(bindir, "sil-ctl")
    for b in (sim_bin, ctl_bin):
        if not os.access(b, os.X_OK):
            say("%s not built (run make)" % b)
            sys.exit(EXIT_FAIL)
    return sim_bin, ctl_bin


def out_folder(out, scenario):
    """The run folder: --out (a link followed), else build/sil/<scenario file name>."""
    if out is None:
        out = os.path.join(ROOT, "build", "sil", os.path.splitext(os.path.basename(scenario))[0])
    out = os.path.abspath(out.rstrip("/") or "/")
    if os.path.islink(out):   # the run goes where the link points; the link stays
        out = os.path.realpath(out)
    return out


def check_scenario(sim_bin, scenario, set_args, scene):
    """The scenario, the overrides and the model's sites, checked by sil-sim --check (nothing
    is started or written); (its scenario echo, the lockstep timeout in s), or exit."""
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
    return echo, timeout_s


def ctl_command(ctl_bin, timeout_s):
    """The controller node's command: SIL_CTL, else sil-ctl idling out after the simulator."""
    ctl_cmd = os.environ.get("SIL_CTL") or "%s --quiet --idle-timeout-s %g" % (
        shlex.quote(ctl_bin), max(3.0, timeout_s + 1.0))
    return shlex.split(ctl_cmd)


def network(inproc):
    """(ip command, namespace command) for the run, checked before anything starts; exit on
    SIL_CTL with --inproc, a missing ip, or no namespace."""
    if inproc and os.environ.get("SIL_CTL"):
        say("--inproc runs the built-in controller node; SIL_CTL (%s) cannot apply: unset it or "
            "drop --inproc" % os.environ["SIL_CTL"])
        sys.exit(EXIT_INPUT)
    ip = find_ip() if not inproc else "ip"
    if ip is None:
        say("the ip command (Debian package iproute2) is missing")
        sys.exit(EXIT_FAIL)
    ns = namespace_cmd() if not inproc else []  # memq:// sends nothing on any network
    return ip, ns


def forward_signals(stop, child):
    """SIGINT, SIGTERM, SIGHUP: recorded in stop and forwarded to the supervisor (child)."""
    def on_signal(n, frame):
        stop.append(n)
        for c in child:
            try:
                os.kill(c.pid, n)
            except ProcessLookupError:
                pass
    for s in SIGNALS:
        signal.signal(s, on_signal)


def temp_folder(parent, base):
    """The run's temporary folder beside the run folder (.<name>.run-<pid>-*), or exit 2."""
    try:
        tmp = tempfile.mkdtemp(prefix=".%s.run-%d-" % (base, os.getpid()), dir=parent)
        os.chmod(tmp, 0o755)
    except OSError as e:
        say("%s: cannot create the run's temporary folder: %s" % (parent, e.strerror))
        sys.exit(EXIT_INPUT)
    return tmp


def outer(argv):
    die_with_parent()
    scenario, sets, out, inproc = parse_args(argv)
    scene = layout.scene()
    sim_bin, ctl_bin = check_binaries(layout.bin_dir())
    out = out_folder(out, scenario)
    set_args = [x for s in sets for x in ("--set", s)]
    # 1. the scenario, the overrides and the model's sites (nothing is started or written)
    echo, timeout_s = check_scenario(sim_bin, scenario, set_args, scene)
    ctl_argv = ctl_command(ctl_bin, timeout_s)
    # 2. the network namespace, the ip command and the output folder, still before starting
    ip, ns = network(inproc)
    check_out(out)
    parent, base = os.path.dirname(out), os.path.basename(out)
    clean_stale(parent, base)

    stop = []
    child = []
    forward_signals(stop, child)
    tmp = temp_folder(parent, base)

    rfd, wfd = os.pipe()
    # the built-in controller's per-frame timestamps, for the simulator's run.json
    # "transport_hops_us" (sil/transport/sil_hops.h); a SIL_CTL controller gives none
    hops = os.path.join(tmp, HOPS_FILE)
    hops_args = ["--hops", hops] if not inproc and not os.environ.get("SIL_CTL") else []
    spec = {"ip": ip, "ctl": ctl_argv + hops_args, "timeout_s": timeout_s, "report_fd": wfd,
            "inproc": inproc, "split": not os.environ.get("SIL_CTL"), "sim": [sim_bin, scenario] + set_args + ["--out", tmp, "--out-label",
                                                                      out, "--scene", scene] + hops_args}
    rep = supervise(ns, spec, rfd, wfd, stop, child)

    for p in (hops, hops + ".tmp"):  # sil-sim removes it once read; not if it failed first
        if os.path.exists(p):
            os.remove(p)
    sim_json = read_sim_json(layout.in_run(tmp, layout.RUN_JSON))
    code, node, reason = judge(rep, sim_json, stop)
    if code != EXIT_OK:
        write_failed(tmp, sim_json, echo, rep, code, node, reason)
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
