#!/usr/bin/python3
"""Every citation in the docs resolves inside the repository (make test).

usage: check_docs.py [REPO_ROOT]

Checks, over README.md, LICENSE-free text files docs/*.md and examples/*.md:
  1. every relative Markdown link [text](target) names a file or folder inside the
     repository, and its #anchor (if any) is a heading of the target Markdown file;
  2. every file cited in backticks under a top-level folder of the repository
     (`firmware/ctl.h`, `sil/analysis/nao_sil/report/plots.py`, `tests/firmware/test_{cpg,kin}.c`, ...)
     exists; paths under build/ (made by make) and templates (<...>, $(...), *) are
     skipped, {a,b} alternatives are expanded;
  3. no doc names a path outside the repository (a link or backticked path that climbs
     out of it with ../, or an absolute path under /work, /home, /root, /tmp; LoLA's
     socket on the robot, /tmp/robocup, is the one exception);
  4. every "sources §N" / "docs/sources.md §N" citation, in the docs and in any tracked
     source file (code comments, Makefiles, scenarios), names a section of docs/sources.md;
  5. no tracked file names the project's former out-of-repository notes;
  6. no Markdown table is split by a blank line (the rows after it would render as text);
  7. docs/sil.md names every scenario pair of sil/scenarios/extra/;
  8. every script a doc tells the user to run has its run bit: the first word of a command
     (a line of a code block, or a backticked span with arguments, after `$ `, VAR=value
     and `nice -n N`) that names a file of the repository must be executable, in the work
     tree and, in a git checkout, in git's index (what a fresh clone gets);
  9. every tracked file that starts with `#!` is executable in git's index.
Prints one line per problem (file:line: what) and exits 1 if there is any.
"""
import os
import re
import subprocess
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                       os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
TOP_DIRS = ("firmware", "host_tools", "sil", "models", "tests", "docs", "mk", "examples", ".ci")
TOP_FILES = ("Makefile", "README.md", "LICENSE", "COPYING")
# Names of the notes the docs once cited outside the repository (spelled in pieces so
# that this file does not match itself).
OLD_NOTES = ["PAPER" + "_NOTES", "NAO" + "_FACTS", "SIM" + "_OBSERVATIONS", "shared/" + "reference"]

problems = []


def report(path, line, what):
    problems.append("%s:%d: %s" % (os.path.relpath(path, ROOT), line, what))


def slug(heading):
    """GitHub's anchor for a Markdown heading."""
    h = heading.strip().lower()
    h = re.sub(r"[^\w\- ]", "", h)
    return h.replace(" ", "-")


_anchor_cache = {}


def anchors(md_path):
    if md_path not in _anchor_cache:
        found, fence = set(), False
        with open(md_path, encoding="utf-8") as f:
            for line in f:
                if line.startswith("```"):
                    fence = not fence
                m = re.match(r"^(#{1,6}) (.*)", line)
                if m and not fence:
                    found.add(slug(m.group(2)))
        _anchor_cache[md_path] = found
    return _anchor_cache[md_path]


def inside(path):
    real = os.path.realpath(path)
    return real == ROOT or real.startswith(ROOT + os.sep)


def expand_braces(s):
    m = re.search(r"\{([^{}]*)\}", s)
    if not m:
        return [s]
    out = []
    for alt in m.group(1).split(","):
        out.extend(expand_braces(s[:m.start()] + alt + s[m.end():]))
    return out


def sections():
    found = set()
    with open(os.path.join(ROOT, "docs", "sources.md"), encoding="utf-8") as f:
        for line in f:
            m = re.match(r"^#{2,3} (\d+(?:\.\d+)?)\.? ", line)
            if m:
                found.add(m.group(1))
    return found


LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
TICKS = re.compile(r"`([^`\n]+)`")
ABS_OUTSIDE = re.compile(r"(?<![\w.])/(?:work|home|root|tmp)/\S*")
# Paths on the robot, not on the machine the docs are read on: LoLA's socket on a NAO V6.
ON_THE_ROBOT = {"/tmp/robocup"}
SRC_CITE = re.compile(r"(?:docs/sources\.md|sources) §(\d+(?:\.\d+)?)")


CMD_PREFIX = re.compile(r"^(?:\$\s+)?(?:[A-Za-z_][A-Za-z0-9_]*=\S*\s+)*(?:nice\s+-n\s*-?\d+\s+)?")
FENCE_CODE = ("", "sh", "shell", "bash", "console")   # fenced blocks whose lines are commands
_modes = None


def git_modes():
    """{path: mode} of git's index ("100755", "100644"), or None outside a git checkout."""
    global _modes
    if _modes is None:
        r = subprocess.run(["git", "-C", ROOT, "ls-files", "-s"], capture_output=True, text=True)
        _modes = {}
        if r.returncode == 0:
            for row in r.stdout.splitlines():
                meta, _, rel = row.partition("\t")
                _modes[rel] = meta.split()[0]
    return _modes or None


def check_command(path, n, text):
    """A command line of a doc: its first word, if it names a repository file, must run."""
    m = CMD_PREFIX.match(text.strip())
    words = text.strip()[m.end():].split()
    if not words:
        return
    word = words[0]
    rel = os.path.normpath(word[2:] if word.startswith("./") else word)
    if "/" not in word or re.search(r"[<>$%*{]", word) or rel.startswith(("..", "build/")):
        return
    full = os.path.join(ROOT, rel)
    if not os.path.isfile(full):
        return
    with open(full, "rb") as f:
        script = f.read(2) == b"#!"
    if not script and os.path.splitext(rel)[1] not in ("", ".sh", ".py"):
        return   # a data file or a doc named first in a span, not a command
    modes = git_modes()
    if not os.access(full, os.X_OK):
        report(path, n, "`%s` is given as a command, but %s is not executable (chmod +x; "
               "git update-index --chmod=+x)" % (word, rel))
    elif modes is not None and modes.get(rel, "100755") != "100755":
        report(path, n, "`%s` is given as a command, but git's index has %s without its run "
               "bit (a fresh clone cannot run it: git update-index --chmod=+x %s)" % (word, rel, rel))


def commands(lines):
    """(line number, text) of every command line: code-block lines (indented by 4 or
    fenced as shell) and backticked spans of more than one word."""
    fence, para_blank = None, True
    for n, line in enumerate(lines, 1):
        if line.startswith("```"):
            fence = None if fence is not None else line[3:].strip()
            continue
        if fence is not None:
            if fence in FENCE_CODE:
                yield n, line
            continue
        if line.startswith("    ") and para_blank and not line.lstrip().startswith(("-", "*", "|")):
            yield n, line
            continue
        para_blank = not line.strip() or (para_blank and line.startswith("    "))
        for span in TICKS.findall(line):
            if len(span.split()) > 1:
                yield n, span


def is_row(line):
    return line.startswith("|") and line.rstrip().endswith("|")


def check_doc(path):
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    for i in range(len(lines) - 2):
        if (is_row(lines[i]) and not lines[i + 1].strip() and is_row(lines[i + 2]) and
                not (i + 3 < len(lines) and re.match(r"^\|[\s:|-]+\|\s*$", lines[i + 3]))):
            report(path, i + 2, "blank line inside a table (the rows after it are not in the table)")
    for n, line in enumerate(lines, 1):
        for target in LINK.findall(line):
            if re.match(r"^[a-z]+:", target):          # http:, https:, mailto:
                continue
            file_part, _, anchor = target.partition("#")
            dest = path if not file_part else os.path.normpath(
                os.path.join(os.path.dirname(path), file_part))
            if not inside(dest):
                report(path, n, "link %s leaves the repository" % target)
            elif not os.path.exists(dest):
                report(path, n, "link %s: no such file" % target)
            elif anchor and dest.endswith(".md") and anchor not in anchors(dest):
                report(path, n, "link %s: no heading #%s in %s" %
                       (target, anchor, os.path.relpath(dest, ROOT)))
        for span in TICKS.findall(line):
            for word in span.split():
                word = word.strip("(),;:")
                if word.startswith("../") or "/../" in word:
                    dest = os.path.normpath(os.path.join(os.path.dirname(path), word))
                    if not inside(dest):
                        report(path, n, "`%s` names a path outside the repository" % word)
                    elif not os.path.exists(dest):
                        report(path, n, "`%s` cited, but %s does not exist" %
                               (word, os.path.relpath(dest, ROOT)))
                    continue
                first = word.split("/", 1)[0]
                if not (first in TOP_DIRS and "/" in word) and word not in TOP_FILES:
                    continue
                if re.search(r"[<>$%*]|\.\.\.|…", word):
                    continue
                for cand in expand_braces(word):
                    if not os.path.exists(os.path.join(ROOT, cand)):
                        report(path, n, "`%s` cited, but %s does not exist" % (word, cand))
        for m in ABS_OUTSIDE.finditer(line):
            if m.group(0).rstrip("`.,;:)") in ON_THE_ROBOT:
                continue
            report(path, n, "%s is a path outside the repository" % m.group(0))
    for n, text in commands(lines):
        check_command(path, n, text)


def main():
    docs = [os.path.join(ROOT, "README.md")]
    for d in ("docs", "examples"):
        full = os.path.join(ROOT, d)
        if os.path.isdir(full):
            docs += sorted(os.path.join(full, f) for f in os.listdir(full) if f.endswith(".md"))
    for p in docs:
        check_doc(p)
    extra = os.path.join(ROOT, "sil", "scenarios", "extra")
    sil_md = os.path.join(ROOT, "docs", "sil.md")
    if os.path.isdir(extra) and os.path.isfile(sil_md):
        text = open(sil_md, encoding="utf-8").read()
        pairs = sorted({re.sub(r"_(no)?cpg\.ini$", "", f) for f in os.listdir(extra) if f.endswith(".ini")})
        for pair in pairs:
            if "`%s`" % pair not in text:
                report(sil_md, 1, "does not name the extra scenario pair `%s`" % pair)
    secs = sections()
    tracked = subprocess.run(["git", "-C", ROOT, "ls-files"], capture_output=True, text=True)
    files = tracked.stdout.split() if tracked.returncode == 0 else []
    if not files:   # not a git checkout (e.g. an exported tarball): every text file
        for dp, dn, fn in os.walk(ROOT):
            dn[:] = [d for d in dn if d not in ("build", ".git")]
            files += [os.path.relpath(os.path.join(dp, f), ROOT) for f in fn]
    for rel in files:
        p = os.path.join(ROOT, rel)
        if rel.endswith((".png", ".a", ".o")) or not os.path.isfile(p):
            continue
        try:
            text = open(p, encoding="utf-8").read()
        except UnicodeDecodeError:
            continue
        modes = git_modes() or {}
        if text.startswith("#!") and modes.get(rel, "100755") != "100755":
            report(p, 1, "starts with #! but git's index has it without its run bit "
                   "(git update-index --chmod=+x %s)" % rel)
        for n, line in enumerate(text.split("\n"), 1):
            for m in SRC_CITE.finditer(line):
                if m.group(1) not in secs:
                    report(p, n, "cites sources §%s, which docs/sources.md does not have" % m.group(1))
            if p != os.path.abspath(__file__):
                for old in OLD_NOTES:
                    if old in line:
                        report(p, n, "names %s, which is not in the repository" % old)
    for line in problems:
        print("check_docs: " + line)
    print("check_docs: %d docs, %d tracked files, %d problems" % (len(docs), len(files), len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
