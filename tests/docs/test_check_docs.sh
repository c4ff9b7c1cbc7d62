#!/bin/sh
# check_docs.py must fail on each kind of bad citation (a checker that cannot fail is no test).
set -u
here=$(cd "$(dirname "$0")" && pwd)
PY=${PYTHON:-/usr/bin/python3}
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/docs" "$tmp/firmware"
printf '# Sources\n\n## 1. Kinematics\n\n### 1.1 Lengths\n' > "$tmp/docs/sources.md"
: > "$tmp/firmware/ctl.h"
printf '# Good\n\nSee [lengths](docs/sources.md#11-lengths), `firmware/ctl.h`, sources §1.1.\n' > "$tmp/README.md"
"$PY" "$here/check_docs.py" "$tmp" > "$tmp/out" || { cat "$tmp/out"; echo "test_check_docs: a clean tree failed"; exit 1; }
fail=0
expect() {  # expect TEXT-IN-DOC MESSAGE-FRAGMENT
  printf '# Bad\n\n%s\n' "$1" > "$tmp/docs/bad.md"
  if "$PY" "$here/check_docs.py" "$tmp" > "$tmp/out"; then
    echo "test_check_docs: not caught: $1"; fail=1
  elif ! grep -q "$2" "$tmp/out"; then
    echo "test_check_docs: wrong message for $1:"; cat "$tmp/out"; fail=1
  fi
}
expect '[x](nothere.md)' 'no such file'
expect '[x](sources.md#99-nothing)' 'no heading #99-nothing'
expect '[x](../../outside.md)' 'leaves the repository'
expect 'the notes in `../../shared/x.md`' 'outside the repository'
expect 'the notes in `../shared/x.md`' 'shared/x.md does not exist'
expect 'see `firmware/gone.c`' 'firmware/gone.c does not exist'
expect 'see `firmware/{ctl,gone}.h`' 'firmware/gone.h does not exist'
expect 'read /work/x/y.md' 'path outside the repository'
sec='§'   # spelled apart, so that this file is no bad citation itself
expect "as sources ${sec}7.7 says" 'does not have'
expect '| a | b |
|---|---|
| 1 | 2 |

| 3 | 4 |' 'blank line inside a table'
rm -f "$tmp/docs/bad.md"
mkdir -p "$tmp/sil/scenarios/extra"; : > "$tmp/sil/scenarios/extra/ds_new_cpg.ini"
printf '# SIL\n\n`ds_old`\n' > "$tmp/docs/sil.md"
expect 'nothing' 'does not name the extra scenario pair `ds_new`'
rm -f "$tmp/docs/bad.md"
printf '# SIL\n\n`ds_new`\n' > "$tmp/docs/sil.md"
# a script the docs tell the user to run, without its run bit (a code-block line and a
# backticked command); with the bit, both pass
printf '#!/bin/sh\necho hi\n' > "$tmp/firmware/run.sh"; chmod 644 "$tmp/firmware/run.sh"
expect 'Run it:

    firmware/run.sh --fast' 'firmware/run.sh is not executable'
expect 'Run `VAR=1 firmware/run.sh FILE`.' 'firmware/run.sh is not executable'
chmod 755 "$tmp/firmware/run.sh"
printf '# Good\n\nRun `firmware/run.sh FILE`:\n\n    $ nice -n 10 ./firmware/run.sh --fast\n' > "$tmp/docs/bad.md"
"$PY" "$here/check_docs.py" "$tmp" > "$tmp/out" || { cat "$tmp/out"; echo "test_check_docs: an executable script failed"; fail=1; }
rm -f "$tmp/docs/bad.md"
# in a git checkout, the index's mode is what a fresh clone gets: a script committed
# without its run bit fails even where the work tree has it
if command -v git >/dev/null; then
  git -C "$tmp" init -q && git -C "$tmp" add -A && git -C "$tmp" update-index --chmod=-x firmware/run.sh
  expect 'Run `firmware/run.sh FILE`.' "git's index has firmware/run.sh without its run bit"
  grep -q "firmware/run.sh:1: starts with #! but git's index" "$tmp/out" || {
    cat "$tmp/out"; echo "test_check_docs: a #! file committed without its run bit not caught"; fail=1; }
fi
rm -f "$tmp/docs/bad.md"
[ $fail -eq 0 ] && echo "test_check_docs: 14 kinds of bad citation caught"
exit $fail
