#!/bin/sh
# sil-sweep at its edges (issue 25): a scheduler that is not there, an --out it cannot use,
# a byte-order mark, a repeated axis value, --fail-on-worse, SIGINT to a running sweep and
# SIGKILL of one. About 12 s: the signal tests use tests/sweep/slow.sweep (4 runs of about
# 2 s, two at a time; 10 s for the SIGKILL), --fail-on-worse a 2-run sweep where the CPG, with its pelvis gain
# reversed, falls at a push the baseline holds.
# Environment: PYTHON, SIL_BIN_DIR, SIL_SCENE, SWEEP_TEST_OUT (default build/tests/sweep).
set -u
PY=${PYTHON:-/usr/bin/python3}
OUT=${SWEEP_TEST_OUT:-build/tests/sweep}/edges
SW="$PY sil/analysis/sil-sweep --no-progress"
fail() { echo "edges.sh: FAIL: $*"; exit 1; }
rm -rf "$OUT" && mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
now() { $PY -c 'import time; print("%.2f" % time.monotonic())'; }
# one line on stderr, no traceback: $1 the log, $2 what
one_line() {
  n=$(wc -l < "$1")
  [ "$n" -eq 1 ] && ! grep -q Traceback "$1" || { cat "$1"; fail "$2: $n lines, not one line"; }
}

# --- a scheduler that is not there: exit 2 within a few seconds, one line, no folder --------
PORT=$($PY -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
t0=$(now)
$SW tests/sweep/tiny.sweep --out "$OUT/nosched" --scheduler "tcp://127.0.0.1:$PORT" \
  --connect-timeout 2 > "$OUT/nosched.log" 2>&1; rc=$?
t1=$(now)
[ $rc = 2 ] || { cat "$OUT/nosched.log"; fail "nothing listening: exit $rc, not 2"; }
one_line "$OUT/nosched.log" "nothing listening"
grep -q "cannot reach the Dask scheduler" "$OUT/nosched.log" || fail "nothing listening: the message"
$PY -c "import sys; sys.exit(0 if $t1 - $t0 < 8 else 1)" || fail "nothing listening: $t0 -> $t1 s, not within a few"
[ ! -e "$OUT/nosched" ] || fail "nothing listening: left $OUT/nosched"
$SW tests/sweep/tiny.sweep --out "$OUT/bogus" --scheduler bogus://x > "$OUT/bogus.log" 2>&1; rc=$?
[ $rc = 2 ] || { cat "$OUT/bogus.log"; fail "bogus://x: exit $rc, not 2"; }
one_line "$OUT/bogus.log" "bogus://x"
[ ! -e "$OUT/bogus" ] || fail "bogus://x: left $OUT/bogus"

# --- an --out that is a file, or in a read-only place: exit 2, one line ----------------------
: > "$OUT/afile"
$SW tests/sweep/tiny.sweep --out "$OUT/afile" > "$OUT/afile.log" 2>&1; rc=$?
[ $rc = 2 ] || { cat "$OUT/afile.log"; fail "--out a file: exit $rc, not 2"; }
one_line "$OUT/afile.log" "--out a file"
grep -q "is not a folder" "$OUT/afile.log" || fail "--out a file: the message"
mkdir -p "$OUT/ro"
if unshare --user --map-root-user --mount true 2>/dev/null; then
  unshare --user --map-root-user --mount sh -c \
    'mount -t tmpfs -o ro tmpfs "$1" && exec '"$SW"' tests/sweep/tiny.sweep --out "$1/sub"' \
    sh "$OUT/ro" > "$OUT/ro.log" 2>&1; rc=$?
  [ $rc = 2 ] || { cat "$OUT/ro.log"; fail "--out on a read-only mount: exit $rc, not 2"; }
  one_line "$OUT/ro.log" "--out on a read-only mount"
else
  echo "edges.sh: no mount namespace here: the read-only --out case is not run"
fi

# --- a UTF-8 byte-order mark is read as scenario files read it; a repeated value is an error -
printf '\357\273\277[sweep]\nscenario = sil/scenarios/ds_push_x_cpg.ini\n[axes]\npush.duration_s = 0.1, 0.2, 0.1\n' > "$OUT/bom.sweep"
$SW "$OUT/bom.sweep" --out "$OUT/bom" > "$OUT/bom.log" 2>&1; rc=$?
[ $rc = 2 ] && grep -q "bom.sweep:4: push.duration_s lists the same value twice (0.1, 0.1)" "$OUT/bom.log" \
  || { cat "$OUT/bom.log"; fail "BOM file: exit $rc, or not the repeated value at line 4"; }
printf '[sweep]\nscenario = sil/scenarios/ds_push_x_cpg.ini\n[axes]\npush.force_n = 5 0 0, 5.0 0 0\n' > "$OUT/rep.sweep"
$SW "$OUT/rep.sweep" --out "$OUT/rep" > "$OUT/rep.log" 2>&1; rc=$?
[ $rc = 2 ] && grep -q "rep.sweep:4: push.force_n lists the same value twice" "$OUT/rep.log" \
  || { cat "$OUT/rep.log"; fail "5 0 0, 5.0 0 0: exit $rc, or no error"; }
# one number grammar, the scenarios' decimal one (Python's float() would take 1_0 as 10)
printf '[sweep]\nscenario = sil/scenarios/ds_push_x_cpg.ini\n[axes]\npush.direction_deg = 0, 1_0\n' > "$OUT/num.sweep"
$SW "$OUT/num.sweep" --out "$OUT/num" > "$OUT/num.log" 2>&1; rc=$?
[ $rc = 2 ] && grep -q "num.sweep:4: '1_0' is not a (decimal) number" "$OUT/num.log" \
  || { cat "$OUT/num.log"; fail "1_0: exit $rc, or not refused"; }
[ ! -e "$OUT/rep" ] && [ ! -e "$OUT/bom" ] && [ ! -e "$OUT/num" ] || fail "a bad file made a sweep folder"

# --- --fail-on-worse: exit 4 naming the point; without it 0 ---------------------------------
printf '[sweep]\nscenario = %s/sil/scenarios/ds_push_x_cpg.ini\n[set]\nmodel.profile = motor\nscenario.duration_s = 5\npush.start_s = 3.0\npush.force_n = 10 0 0\ncontroller.cpg.kx_m = -0.1\ncontroller.cpg.kp_rad = -0.3\n' \
  "$(pwd)" > "$OUT/worse.sweep"
$SW "$OUT/worse.sweep" --out "$OUT/worse" --fail-on-worse > "$OUT/worse.log" 2>&1; rc=$?
[ $rc = 4 ] && grep -q "the CPG does worse than the baseline at 1 of 1 points (base)" "$OUT/worse.log" \
  || { cat "$OUT/worse.log"; fail "--fail-on-worse: exit $rc, not 4"; }
$SW "$OUT/worse.sweep" --out "$OUT/worse" > "$OUT/worse2.log" 2>&1; rc=$?
[ $rc = 0 ] && grep -q "(0 run now, 2 from earlier)" "$OUT/worse2.log" || { cat "$OUT/worse2.log"; fail "without --fail-on-worse: exit $rc"; }

# --- SIGKILL: the sweep's sil-runs end with it; the next sweep removes their folders ---------
children() { ps -o pid= --ppid "$1" 2>/dev/null; }
wait_runs() { # until the sweep $1 has sil-runs going (at most 10 s)
  i=0; while [ $i -lt 100 ]; do
    for c in $(children "$1"); do grep -q "sil/analysis/sil-run" "/proc/$c/cmdline" 2>/dev/null && return 0; done
    sleep 0.1; i=$((i + 1)); done
  return 1
}
# (200 s runs, about 10 s each: a run that outlived its sweep would still be going)
$SW tests/sweep/slow.sweep --set scenario.duration_s=200 --out "$OUT/k9" --jobs 2 > "$OUT/k9.log" 2>&1 &
P=$!
wait_runs $P || { cat "$OUT/k9.log"; fail "SIGKILL: no sil-run started"; }
sleep 0.5
kids=$(for c in $(children $P); do grep -q "sil/analysis/sil-run" "/proc/$c/cmdline" 2>/dev/null && echo $c; done)
left=$(pwd)/build/sweep-tmp
mine=$(for k in $kids; do tr '\0' '\n' < /proc/$k/cmdline | sed -n "s|^\($left/[^/]*\)/run\$|\1|p"; done)
[ -n "$mine" ] || fail "SIGKILL: the runs' folders not found under $left"
kill -9 $P; wait $P 2>/dev/null
i=0; while [ $i -lt 30 ]; do
  alive=; for k in $kids; do [ -d /proc/$k ] && [ "$(cut -d' ' -f3 /proc/$k/stat)" != Z ] && alive=$k; done
  [ -z "$alive" ] && break; sleep 0.1; i=$((i + 1)); done
[ -z "$alive" ] || fail "SIGKILL: sil-run $alive still runs 3 s after its sweep was killed"

# --- SIGINT: no further run starts, the running ones stop, the finished ones are kept -------
# (this sweep also removes the folders the killed one left)
# (a background job of a script starts with SIGINT ignored; a terminal's foreground job, which
# ^C reaches, does not: give the sweep the terminal's disposition)
$PY -c 'import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execv(sys.argv[1], sys.argv[1:])' \
  $SW tests/sweep/slow.sweep --set scenario.duration_s=40 --out "$OUT/int" --jobs 2 > "$OUT/int.log" 2>&1 &
P=$!
i=0; while [ $i -lt 100 ] && [ "$(ls "$OUT/int/runs" 2>/dev/null | grep -c json)" -lt 1 ]; do
  sleep 0.1; i=$((i + 1)); done
for d in $mine; do [ ! -e "$d" ] || fail "the folder $d of the killed sweep's run is still there"; done
wait_runs $P || fail "SIGINT: no run going"
kids=$(children $P)
t0=$(now); kill -INT $P; wait $P; rc=$?; t1=$(now)
[ $rc = 130 ] || { cat "$OUT/int.log"; fail "SIGINT: exit $rc, not 130"; }
one_line "$OUT/int.log" "SIGINT"
grep -q "interrupted (SIGINT): [0-9]* runs done are kept" "$OUT/int.log" || fail "SIGINT: the message"
$PY -c "import sys; sys.exit(0 if $t1 - $t0 < 5 else 1)" || fail "SIGINT: took $t0 -> $t1 s to stop"
for k in $kids; do [ -d /proc/$k ] && [ "$(cut -d' ' -f3 /proc/$k/stat)" != Z ] && fail "SIGINT: child $k still runs"; done
kept=$(ls "$OUT/int/runs" | grep -c json)
[ "$kept" -ge 1 ] && [ "$kept" -lt 4 ] || fail "SIGINT: $kept runs kept, not 1 to 3 of 4"
$SW tests/sweep/slow.sweep --set scenario.duration_s=40 --out "$OUT/int" --jobs 2 > "$OUT/resume.log" 2>&1 || { cat "$OUT/resume.log"; fail "resume"; }
grep -q "4 runs ($((4 - kept)) run now, $kept from earlier), 0 failed" "$OUT/resume.log" \
  || { cat "$OUT/resume.log"; fail "resume: not the $kept kept runs from earlier"; }
echo "edges.sh: ok (no scheduler, bad --out, BOM, repeated value: exit 2 in one line; --fail-on-worse 4; SIGKILL and SIGINT leave no run going, SIGINT exits 130 and keeps $kept runs)"
