"""Check, before anything else, that this interpreter has the Debian packages the scripts
need, and say which are missing and how to run them instead (another python3 first on
PATH, e.g. pyenv's, has no python3-numpy / python3-matplotlib)."""
import importlib
import os
import sys

DEBIAN_PYTHON = "/usr/bin/python3"
DEBIAN_PACKAGE = {"numpy": "python3-numpy", "matplotlib": "python3-matplotlib"}


def require(*modules):
    missing = []
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError:
            missing.append(name)
    if missing:
        script = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "python"
        pkgs = " and ".join(DEBIAN_PACKAGE.get(m, m) for m in missing)
        if os.path.realpath(sys.executable) == os.path.realpath(DEBIAN_PYTHON):
            hint = "install %s (`make deps` names it)" % pkgs
        else:
            hint = "run it with Debian's %s, which has %s once `make deps` ran: %s %s" % (
                DEBIAN_PYTHON, pkgs, DEBIAN_PYTHON, " ".join(sys.argv))
        sys.stderr.write("%s: this interpreter (%s) cannot import %s; %s\n"
                         % (script, sys.executable, ", ".join(missing), hint))
        sys.exit(2)
