#!/bin/sh
# Bad input on the command line: exit status 2 and a message naming the file and line (or
# the argument), before any process or namespace is started.
set -u
out=${SIL_TEST_OUT:-build/tests/sil}/cli
rm -rf "$out"; mkdir -p "$out"
fails=0
bad() { echo "cli: $*"; fails=$((fails + 1)); }
expect() { # WANT_SUBSTRING CMD...
  want=$1; shift
  msg=$("$@" 2>&1); rc=$?
  [ $rc -eq 2 ] || bad "'$*': exit status $rc, want 2 ($msg)"
  echo "$msg" | grep -qF -- "$want" || bad "'$*': message '$msg' lacks '$want'"
}
printf '[scenario]\nduration_s = 3\n[support]\nmode = double\n[cpg]\nenabled = on\n[push]\nforce_n = 1 0 0\nsite = no_such_site\nstart_s = 1\nduration_s = 0.1\n' >"$out/bad_site.ini"
printf '[scenario]\nduration_s = 3\n[support]\nmode = double\n[cpg]\nenabled = on\n[push]\nforce_n = 1 0 0\nbody = no_such_body\nstart_s = 1\nduration_s = 0.1\n' >"$out/bad_body.ini"
printf '[scenario]\nduration_s = 3\n[support]\nmode = sideways\n' >"$out/bad_mode.ini"
expect "$out/bad_site.ini:9: [push] site 'no_such_site' is not in the model" sil/analysis/sil-run "$out/bad_site.ini" --out "$out/x"
expect "$out/bad_body.ini:9: [push] body 'no_such_body'" sil/analysis/sil-run "$out/bad_body.ini" --out "$out/x"
expect "$out/bad_mode.ini:4: [support] mode must be double, left or right, got 'sideways'" sil/analysis/sil-run "$out/bad_mode.ini"
expect "--set cpg.enabled=sometimes: [cpg] enabled must be on or off" sil/analysis/sil-run tests/sil/smoke.ini --set cpg.enabled=sometimes
expect "--set controller.est.nope=1: [controller] unknown controller parameter 'est.nope'" sil/analysis/sil-run tests/sil/smoke.ini --set controller.est.nope=1
expect "no/such.ini: cannot open" sil/analysis/sil-run no/such.ini
expect "usage: sil-run" sil/analysis/sil-run
expect "usage: sil-run" sil/analysis/sil-run tests/sil/smoke.ini --set
# issue 10: one truth per setting, and inputs that used to run
expect "--set controller.cpg.enabled=0: [controller] cpg.enabled is set by [cpg] enabled" \
  sil/analysis/sil-run sil/scenarios/ss_left_push_y_cpg.ini --set controller.cpg.enabled=0 --out "$out/x"
expect "/dev/zero: not a regular file" timeout 20 sil/analysis/sil-run /dev/zero --out "$out/x"
expect "[push] the push (from 2.996 s for 0.2 s) covers no tick" \
  sil/analysis/sil-run tests/sil/smoke.ini --set push.start_s=2.996 --out "$out/x"
expect "[controller] cpg.tu_s = -0.3 is rejected by ctl_init" \
  sil/analysis/sil-run tests/sil/smoke.ini --set controller.cpg.tu_s=-0.3 --out "$out/x"
expect "[noise] seed is given but the noise is off" \
  sil/analysis/sil-run tests/sil/smoke.ini --set noise.seed=3 --out "$out/x"
expect "seed must be a decimal unsigned integer" \
  sil/analysis/sil-run tests/sil/smoke.ini --set noise.enabled=on --set noise.seed=0x10 --out "$out/x"
expect "--out given twice" sil/analysis/sil-run tests/sil/smoke.ini --out "$out/x" --out "$out/x2"
# --set-file (the gains sil-tune writes, docs/tune.md): a bad line names FILE:LINE; its items
# are --set items (a bad value is the --set's message)
printf '# gains\ncontroller.cpg.kx_m=0.03\nthis is not a set\n' > "$out/bad.set"
expect "$out/bad.set:3: expected section.key=value, got 'this is not a set'" \
  sil/analysis/sil-run tests/sil/smoke.ini --set-file "$out/bad.set" --out "$out/x"
printf 'controller.est.nope=1\n' > "$out/bad2.set"
expect "--set controller.est.nope=1: [controller] unknown controller parameter 'est.nope'" \
  sil/analysis/sil-run tests/sil/smoke.ini --set-file "$out/bad2.set" --out "$out/x"
expect "no/such.set: cannot read" sil/analysis/sil-run tests/sil/smoke.ini --set-file no/such.set --out "$out/x"
expect "usage: sil-ctl" "${SIL_BIN_DIR:-build/sil}/sil-ctl" --params --quiet
# outside a private namespace (when this machine has a real interface) both nodes refuse
# to open LCM multicast at all
if tail -n +3 /proc/net/dev | grep -qv '^ *lo:'; then
  bin=${SIL_BIN_DIR:-build/sil}
  for node in sil-ctl sil-sim; do
    if [ $node = sil-sim ]; then msg=$("$bin/$node" tests/sil/smoke.ini --scene "${SIL_SCENE:-models/scene.xml}" --out "$out/y" 2>&1); rc=$?
    else msg=$("$bin/$node" 2>&1); rc=$?; fi
    [ $rc -eq 1 ] || bad "$node outside a namespace: exit status $rc, want 1"
    echo "$msg" | grep -q "refusing LCM multicast" || bad "$node outside a namespace: '$msg'"
  done
fi
# issue 25: a FIFO is refused at once (not opened and waited on); one number grammar,
# decimal (hex is no value); a key given twice by --set is an error, as in a file; a real
# --help; the messages are sil-run's, not sil-sim's
mkfifo "$out/fifo.ini"
expect "$out/fifo.ini: not a regular file" timeout 5 sil/analysis/sil-run "$out/fifo.ini" --out "$out/x"
expect "[push] force_n must be three numbers" sil/analysis/sil-run tests/sil/smoke.ini --set "push.force_n=0x10 0 0" --out "$out/x"
expect "[scenario] duration_s must be a number" sil/analysis/sil-run tests/sil/smoke.ini --set scenario.duration_s=0x3 --out "$out/x"
expect "--set push.start_s=2.2: push.start_s is already set by --set push.start_s=2.1" \
  sil/analysis/sil-run tests/sil/smoke.ini --set push.start_s=2.1 --set push.start_s=2.2 --out "$out/x"
msg=$(sil/analysis/sil-run tests/sil/smoke.ini --set scenario.duration_s=x 2>&1)
case "$msg" in "sil-run: --set scenario.duration_s=x: "*) ;; *) bad "a --set error is not prefixed sil-run: '$msg'" ;; esac
help=$(sil/analysis/sil-run --help 2>&1); rc=$?
[ $rc -eq 0 ] || bad "sil-run --help: exit status $rc, want 0"
for w in "--set section.key=value" "--out DIR" "--inproc" "exit status:" "128+N" "SIL_BIN_DIR"; do
  echo "$help" | grep -qF -- "$w" || bad "sil-run --help does not list '$w'"
done
# --out a symbolic link: the run goes where it points and the link stays; nothing is left
# beside either. --out a read-only mount point: refused before anything runs (exit 2)
mkdir -p "$out/target" && ln -s target "$out/link"
sil/analysis/sil-run tests/sil/smoke.ini --inproc --out "$out/link" > "$out/link.log" 2>&1 \
  || { cat "$out/link.log"; bad "a run into a symbolic link failed"; }
[ -L "$out/link" ] || bad "--out a symbolic link: the link was replaced"
[ -f "$out/target/run.json" ] || bad "--out a symbolic link: no run where it points"
left=$(ls -a "$out" | grep '\.run-' | tr '\n' ' ')
[ -z "$left" ] || bad "--out a symbolic link: left $left"
if unshare --user --map-root-user --mount true 2>/dev/null; then
  mkdir -p "$out/rodir/ro"
  msg=$(unshare --user --map-root-user --mount sh -c \
    'mount -t tmpfs -o ro tmpfs "$1/ro" && exec timeout 20 sil/analysis/sil-run tests/sil/smoke.ini --inproc --out "$1/ro"' \
    sh "$out/rodir" 2>&1); rc=$?
  [ $rc -eq 2 ] || bad "--out a read-only mount: exit status $rc, want 2 ($msg)"
  echo "$msg" | grep -q "mount point\|cannot write" || bad "--out a read-only mount: '$msg'"
  left=$(ls -a "$out/rodir" | grep '\.run-' | tr '\n' ' ')
  [ -z "$left" ] || bad "--out a read-only mount: left $left"
else
  echo "cli: no mount namespace here: the read-only --out case is not run"
fi
[ ! -e "$out/x" ] || bad "a rejected scenario created its output folder"
[ ! -e "$out/y" ] || bad "a refused run created its output folder"
[ $fails -eq 0 ] || exit 1
echo "cli: ok"
