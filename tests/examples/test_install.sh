#!/bin/sh
# make install with the PREFIX a user types (issue 25): a relative PREFIX and `~/...` (which
# /bin/sh passes to make unexpanded) are made absolute in nao-cpg.pc, so a program built from
# any folder through pkg-config finds ctl.h and the library; `~user/...` and an empty PREFIX
# are refused in one line. About 2 s.
# usage: test_install.sh OUT_DIR    (run from the repository root; MAKE, CC from the environment)
set -u
MAKE=${MAKE:-make}
CC=${CC:-cc}
out=${1:-build/tests/install}
fail() { echo "test_install: FAIL: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out"
abs=$(cd "$out" && pwd)
printf '#include "ctl.h"\nint main(void) { static ctl_params_t p; ctl_params_default(&p); return 0; }\n' > "$abs/use.c"
build_use() { # PREFIX_DIR: compile and link use.c from another folder through its nao-cpg.pc
  (cd "$abs" && $CC -std=c99 use.c $(PKG_CONFIG_PATH=$1/lib/pkgconfig pkg-config --cflags --libs nao-cpg) \
     -o use) > "$abs/cc.log" 2>&1 || { cat "$abs/cc.log"; return 1; }
}
$MAKE --no-print-directory -s install PREFIX="$out/rel" > "$abs/rel.log" 2>&1 || { cat "$abs/rel.log"; fail "relative PREFIX"; }
grep -qx "prefix=$abs/rel" "$abs/rel/lib/pkgconfig/nao-cpg.pc" || {
  head -1 "$abs/rel/lib/pkgconfig/nao-cpg.pc"; fail "relative PREFIX: nao-cpg.pc does not record $abs/rel"; }
build_use "$abs/rel" || fail "relative PREFIX: a program does not build against it"
HOME="$abs/home" $MAKE --no-print-directory -s install PREFIX='~/inst' > "$abs/home.log" 2>&1 || { cat "$abs/home.log"; fail "PREFIX=~/inst"; }
grep -qx "prefix=$abs/home/inst" "$abs/home/inst/lib/pkgconfig/nao-cpg.pc" || fail "PREFIX=~/inst: not \$HOME/inst in nao-cpg.pc"
[ ! -e '~' ] || fail "PREFIX=~/inst made a folder named ~"
build_use "$abs/home/inst" || fail "PREFIX=~/inst: a program does not build against it"
for p in '~nosuchuser/x' ''; do
  $MAKE --no-print-directory -s install PREFIX="$p" > "$abs/bad.log" 2>&1 && fail "PREFIX='$p' was accepted"
  grep -q "^make install: PREFIX" "$abs/bad.log" || { cat "$abs/bad.log"; fail "PREFIX='$p': no message"; }
done
[ ! -e '~nosuchuser' ] || fail "PREFIX=~nosuchuser/x made a folder"
echo "test_install: ok (relative and ~/ PREFIX absolute in nao-cpg.pc, a program builds against both; ~user and empty refused)"
