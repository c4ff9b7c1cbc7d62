#!/bin/sh
# Lockstep failure paths, each with the real simulator node and a misbehaving controller
# (tests/sil/fault-ctl) in a private network namespace:
#   - a controller that stops answering: the simulator fails with a clear message and a
#     non-zero exit within the timeout, and says so in run.json;
#   - a duplicated, a stale (late repeat of an earlier answer) and an out-of-order answer:
#     counted, the run fails;
#   - a controller that rejects its configuration or runs another tick: the run fails first.
set -u
out=${SIL_TEST_OUT:-build/tests/sil}/lockstep
fault=${SIL_FAULT_CTL:-build/tests/sil/fault-ctl}
py=${PYTHON:-/usr/bin/python3}
rm -rf "$out"; mkdir -p "$out"
fails=0

# run NAME "FAULT N" [SIL-RUN ARGS] -> sets rc, err (stderr text) and wall_ms
run() {
  name=$1; what=$2; shift 2
  t0=$(date +%s%N)
  SIL_CTL="$fault $what" sil/analysis/sil-run tests/sil/smoke.ini --set bench.timeout_s=0.5 \
    --set scenario.duration_s=1.0 --set push.start_s=0.5 --out "$out/$name" "$@" 2>"$out/$name.err"
  rc=$?
  wall_ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  err=$(cat "$out/$name.err")
}
bad() { echo "lockstep: $*"; fails=$((fails + 1)); }

run silent "--silent-after 40"
[ "$rc" -eq 1 ] || bad "silent controller: exit status $rc, want 1"
echo "$err" | grep -q "lockstep timeout: no command or telemetry answering sensor frame 40 (t = 0.40 s) within 0.5 s" \
  || bad "silent controller: message was: $err"
[ "$wall_ms" -lt 5000 ] || bad "silent controller: took $wall_ms ms (timeout 0.5 s)"
$py -c 'import json,sys; r=json.load(open(sys.argv[1]))
assert r["ok"] is False and r["exit_status"] == 1, r
assert r["ticks"] == 40 and r["ticks_missed"] == 1 and r["lockstep"]["missed"] == 1, r["lockstep"]
assert "lockstep timeout" in r["error"]' "$out/silent/run.json" || bad "silent controller: run.json"
[ "$(wc -l < "$out/silent/ticks.csv")" -eq 41 ] || bad "silent controller: ticks.csv should hold the 40 answered ticks"

run dup "--duplicate-at 20"
[ "$rc" -eq 1 ] || bad "duplicate: exit status $rc, want 1"
echo "$err" | grep -q "lockstep errors: 2 duplicate, 0 out-of-order answers" || bad "duplicate: message was: $err"
echo "$err" | grep -q "duplicate (repeated or late) command answering seq 20 received while waiting for seq 21" || bad "duplicate: first anomaly: $err"

# a log answered by another controller does not replay on the firmware
msg=$("${SIL_BIN_DIR:-build/sil}/sil-replay" "$out/dup/run.log.lcm" 2>&1); rc=$?
[ $rc -eq 1 ] || bad "sil-replay of a foreign controller's log: exit status $rc, want 1"
echo "$msg" | grep -q "tick 0 (t = 0.00 s): command differs" || bad "sil-replay: $msg"

run stale "--stale-at 20"
[ "$rc" -eq 1 ] || bad "stale: exit status $rc, want 1"
echo "$err" | grep -q "lockstep errors: 2 duplicate, 0 out-of-order answers" || bad "stale: message was: $err"
echo "$err" | grep -q "duplicate (repeated or late) command answering seq 19 received while waiting for seq 2[01]" \
  || bad "stale: first anomaly: $err"

run future "--future-at 20"
[ "$rc" -eq 1 ] || bad "out-of-order: exit status $rc, want 1"
echo "$err" | grep -q "lockstep errors: 0 duplicate, 2 out-of-order answers" || bad "out-of-order: message was: $err"
echo "$err" | grep -q "out-of-order command answering seq 25 received while waiting for seq 21" \
  || bad "out-of-order: first anomaly: $err"

run reject "--reject 1"
[ "$rc" -eq 1 ] || bad "rejected configuration: exit status $rc, want 1"
echo "$err" | grep -q "the controller rejected its configuration (ctl_init status 1)" || bad "reject: $err"
$py -c 'import json,sys; r=json.load(open(sys.argv[1])); assert r["ok"] is False and r["ticks"] == 0' \
  "$out/reject/run.json" || bad "reject: run.json"

run reject_param "--reject 100" --set controller.cpg.kx_m=0.01
[ "$rc" -eq 1 ] || bad "unknown parameter: exit status $rc, want 1"
echo "$err" | grep -q "set controller.cpg.kx_m: the controller does not know parameter 'cpg.kx_m'" \
  || bad "reject_param: $err"

run tick "--tick-us 20000"
[ "$rc" -eq 1 ] || bad "wrong tick: exit status $rc, want 1"
echo "$err" | grep -q "the controller's tick is 20000 us, the bench's 10000 us" || bad "tick: $err"

[ $fails -eq 0 ] || exit 1
echo "lockstep: ok (silent controller timeout, duplicate, stale, out-of-order, rejected configuration, wrong tick)"
