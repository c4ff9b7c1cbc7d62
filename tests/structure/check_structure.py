#!/usr/bin/python3
"""The structure the code keeps (docs/architecture.md "The tree"), checked on the files git tracks:

  - no C function over 80 lines in firmware/, models/ and sil/ (from its first signature line
    to its closing brace; the project's style puts a function's braces in column 0);
  - no file over 600 lines in sil/;
  - no sys.path edit in sil/ (the Python side is one package, sil/analysis/nao_sil/, imported
    as it is by the commands beside it).

usage: check_structure.py [ROOT]   exit 0 when all hold; 1 with one line per breach (FILE:LINE)
"""
import os
import re
import subprocess
import sys

MAX_FUNCTION_LINES = 80
MAX_SIL_FILE_LINES = 600
C_FOLDERS = ("firmware/", "models/", "sil/")
SIGNATURE_END = re.compile(r"[;}]\s*$|^\s*$|^#|\*/\s*$")


def tracked(root):
    """The files git tracks; without git (an unpacked archive), every file but build/."""
    try:
        out = subprocess.run(["git", "-C", root, "ls-files"], stdout=subprocess.PIPE,
                             stderr=subprocess.DEVNULL, check=True, universal_newlines=True).stdout
        files = out.splitlines()
    except (OSError, subprocess.CalledProcessError):
        files = [os.path.relpath(os.path.join(d, n), root) for d, dirs, names in os.walk(root)
                 for n in names if not os.path.relpath(d, root).startswith(("build", ".git"))]
    return [f for f in files if os.path.isfile(os.path.join(root, f))]


def functions(lines):
    """(name, first line, last line) of each function definition: '{' and '}' in column 0."""
    found, start = [], None
    for i, line in enumerate(lines):
        if line.startswith("{"):
            s = i - 1
            while s > 0 and not SIGNATURE_END.search(lines[s - 1]):
                s -= 1
            start = s
        elif line.startswith("}") and start is not None:
            m = re.search(r"(\w+)\s*\(", " ".join(lines[start:start + 3]))
            if m and not lines[start].lstrip().startswith(("struct", "typedef", "enum", "union")) \
                    and "=" not in lines[start]:
                found.append((m.group(1), start + 1, i + 1))
            start = None
    return found


def main(argv):
    root = argv[1] if len(argv) > 1 else "."
    breaches = []
    for f in tracked(root):
        path = os.path.join(root, f)
        try:
            with open(path, encoding="utf-8") as fh:
                lines = fh.read().splitlines()
        except UnicodeDecodeError:
            continue
        if f.endswith(".c") and f.startswith(C_FOLDERS):
            for name, a, b in functions(lines):
                if b - a + 1 > MAX_FUNCTION_LINES:
                    breaches.append("%s:%d: %s is %d lines (at most %d)" % (f, a, name, b - a + 1, MAX_FUNCTION_LINES))
        if f.startswith("sil/"):
            if len(lines) > MAX_SIL_FILE_LINES:
                breaches.append("%s:1: %d lines (a file in sil/ has at most %d)" % (f, len(lines), MAX_SIL_FILE_LINES))
            if f.endswith(".py") or lines[:1] and "python" in lines[0]:
                for n, line in enumerate(lines, 1):
                    if re.match(r"\s*sys\.path\.(insert|append)\(", line):
                        breaches.append("%s:%d: a sys.path edit (import the nao_sil package as it is)" % (f, n))
    for b in breaches:
        print("structure: " + b)
    print("structure: %s (%d breaches)" % ("ok" if not breaches else "FAIL", len(breaches)))
    return 1 if breaches else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
