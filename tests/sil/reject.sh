#!/bin/sh
# Malformed LCM messages (truncated, oversized, another type, garbage) on every channel a
# node reads: the node rejects and counts them and never acts on them.
#   - the controller: the simulator injects them on SIL_SENSOR and SIL_CONFIG at 0.5 s
#     ([inject] garbage_s); the run is ok, the controller reports 8 rejected messages, and
#     ticks.csv and qpos.csv are byte-identical to the clean run;
#   - the simulator: tests/sil/fault-ctl sends them on SIL_COMMAND, SIL_TELEMETRY, SIL_READY
#     and SIL_CTL_STATS after frame 20: 16 rejected, a lockstep error naming the first.
set -u
out=${SIL_TEST_OUT:-build/tests/sil}/reject
fault=${SIL_FAULT_CTL:-build/tests/sil/fault-ctl}
py=${PYTHON:-/usr/bin/python3}
rm -rf "$out"; mkdir -p "$out"
fails=0
bad() { echo "reject: $*"; fails=$((fails + 1)); }
short="--set scenario.duration_s=1.0 --set push.start_s=0.3"
sil/analysis/sil-run tests/sil/smoke.ini $short --out "$out/clean" 2>"$out/clean.err" || bad "clean run failed: $(cat "$out/clean.err")"
sil/analysis/sil-run tests/sil/smoke.ini $short --set inject.garbage_s=0.5 --out "$out/ctl" 2>"$out/ctl.err" \
  || bad "run with malformed messages to the controller failed: $(cat "$out/ctl.err")"
for f in ticks.csv qpos.csv; do
  cmp -s "$out/clean/$f" "$out/ctl/$f" || bad "the controller acted on a malformed message: $f differs"
done
$py -c 'import json,sys; r=json.load(open(sys.argv[1]))
assert r["ok"] is True and r["controller"]["rejected_messages"] == 8 and r["controller"]["frames_handled"] == 100, r["controller"]' \
  "$out/ctl/run.json" || bad "controller: run.json"
SIL_CTL="$fault --garbage-at 20" sil/analysis/sil-run tests/sil/smoke.ini $short --out "$out/sim" 2>"$out/sim.err"
rc=$?
[ $rc -eq 1 ] || bad "malformed messages to the simulator: exit status $rc, want 1"
grep -q "16 rejected messages; first: rejected message on SIL_COMMAND: undecodable" "$out/sim.err" \
  || bad "simulator: message: $(cat "$out/sim.err")"
$py -c 'import json,sys; r=json.load(open(sys.argv[1]))
assert r["ok"] is False and r["lockstep"]["rejected"] == 16 and r["failed_node"] == "sil-ctl", r["lockstep"]' \
  "$out/sim/run.json" || bad "simulator: run.json"
[ $fails -eq 0 ] || exit 1
echo "reject: ok (malformed messages rejected and counted by both nodes, never acted on)"
