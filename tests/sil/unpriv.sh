#!/bin/sh
# The bench needs no privilege: the smoke scenario runs through sil-run as an ordinary user
# (its private network namespace inside an unprivileged user namespace). When the tests run
# as root (CI), the run is made as user nobody (setpriv, no groups) into a folder it owns;
# as another user, the run is made as that user. A machine whose kernel disables user
# namespaces gets a clear message (shown with an unshare that fails as such a kernel does).
set -u
out=${SIL_TEST_OUT:-build/tests/sil}/unpriv
py=${PYTHON:-/usr/bin/python3}
rm -rf "$out"; mkdir -p "$out"
fails=0
bad() { echo "unpriv: $*"; fails=$((fails + 1)); }
tmp=$(mktemp -d /tmp/sil-unpriv.XXXXXX) || exit 1
trap 'rm -rf "$tmp"' EXIT
if [ "$(id -u)" -eq 0 ]; then
  chown nobody:nogroup "$tmp"
  as="setpriv --reuid=nobody --regid=nogroup --clear-groups --"
else
  as=""
fi
$as sil/analysis/sil-run tests/sil/smoke.ini --set scenario.duration_s=1.0 --set push.start_s=0.5 \
  --out "$tmp/run" 2>"$out/run.err"
rc=$?
[ $rc -eq 0 ] || bad "unprivileged run: exit status $rc: $(cat "$out/run.err")"
if [ $rc -eq 0 ]; then
  $py -c 'import json,os,sys; d=sys.argv[1]; r=json.load(open(d + "/run.json"))
assert r["ok"] is True and r["ticks"] == 100 and r["lockstep_errors"] == 0, r
assert os.stat(d + "/ticks.csv").st_uid == int(sys.argv[2]), "ticks.csv not owned by the user"' \
    "$tmp/run" "$($as id -u)" || bad "unprivileged run: run.json or ownership"
fi
# user namespaces disabled: an unshare that fails as such a kernel makes it fail
mkdir -p "$out/fakebin"
printf '#!/bin/sh\necho "unshare: unshare failed: Operation not permitted" >&2\nexit 1\n' >"$out/fakebin/unshare"
chmod +x "$out/fakebin/unshare"
msg=$(PATH="$out/fakebin:$PATH" sil/analysis/sil-run tests/sil/smoke.ini --out "$out/nons" 2>&1); rc=$?
[ $rc -eq 3 ] || bad "without user namespaces: exit status $rc, want 3"
echo "$msg" | grep -q "unprivileged user namespaces are disabled" || bad "without user namespaces: '$msg'"
[ ! -e "$out/nons/run.json" ] || bad "without user namespaces: a run.json was written"
[ $fails -eq 0 ] || exit 1
echo "unpriv: ok (smoke scenario as $($as id -un) in an unprivileged user + network namespace)"
