"""sil-run's private network namespace, from outside: the unshare command that makes one
(user + network namespace as a user; exit 3 where none can be made), the ip command that
sets it up, and the supervisor (run_supervise.inner) started in it and waited for, its
report read from a pipe. The bench never runs LCM multicast outside a private namespace.
"""

import json
import os
import subprocess
import sys
import time

from nao_sil import layout
from nao_sil.run_record import EXIT_NONS, say
from nao_sil.run_supervise import GRACE_S, signame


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


def _wait(p, stop):
    """Wait for the supervisor; after a signal (stop), kill it if it takes longer than its
    own escalation (at most about 2 GRACE_S). Its exit status."""
    deadline = None
    while True:
        try:
            return p.wait(timeout=0.1)
        except subprocess.TimeoutExpired:
            pass
        if stop and deadline is None:
            deadline = time.monotonic() + 3 * GRACE_S
        if deadline is not None and time.monotonic() > deadline:
            p.kill()


def supervise(ns, spec, rfd, wfd, stop, child):
    """Run the supervisor in the namespace (ns: namespace_cmd()'s, [] for none) with spec, the
    pipe's write end wfd passed to it; its report (the nodes' ends) read from rfd. child
    receives the process, for the signal handler to forward to; stop: the signals received."""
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
        rc = _wait(child[0], stop)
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
    return rep
