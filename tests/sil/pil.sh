#!/bin/sh
# PIL smoke test (docs/pil.md): the 3 s smoke scenario with the Cortex-M4F image under QEMU
# behind sil-pil, with faults injected on the link (a bit flipped in every 100th sensor frame
# and in the answer to every 140th), against the SIL run: ticks.csv, qpos.csv and the LCM log
# byte-identical, every corrupted frame rejected by its receiver (counted, never acted on)
# and recovered by one retransmission. Malformed LCM messages to the bridge too ([inject]
# garbage_s, as tests/sil/reject.sh for sil-ctl): the bridge rejects and counts the 8 (the
# run stays byte-identical). Skipped when qemu-system-arm is not installed.
set -u
qemu=${QEMU:-qemu-system-arm}
out=${SIL_TEST_OUT:-build/tests/sil}/pil
py=${PYTHON:-/usr/bin/python3}
if ! command -v "$qemu" > /dev/null 2>&1; then
  echo "pil: $qemu not installed: PIL smoke test skipped"
  exit 0
fi
PIL_SET=inject.garbage_s=0.5 sh sil/nodes/pil-check tests/sil/smoke.ini "$out" --corrupt-tx-every 100 --corrupt-rx-every 140 \
  --try-timeout-s 0.3 --retries 5 || exit 1
$py - "$out/pil.json" "$out/pil/run.json" <<'PY' || exit 1
import json, sys
l, r = (json.load(open(p)) for p in sys.argv[1:3])
def check(c, what):
    if not c:
        print("pil: " + what); sys.exit(1)
inj, fe = l["injected"], l["frame_errors"]
# seq 100, 200 corrupted on the way out; the answers to 140, 280 on the way back
check(inj["tx"] == 2 and inj["rx"] == 2, "injected %s, want 2 tx and 2 rx" % inj)
check(fe["target_rejected"] == 2, "the target rejected %d frames, want 2" % fe["target_rejected"])
check(fe["bridge_rejected"] == 2, "the bridge rejected %d frames, want 2" % fe["bridge_rejected"])
check(l["retries"] >= 4 and l["unanswered"] == 0 and l["target_resets"] == 0, "retries %d" % l["retries"])
check(l["ticks"] == 300 and r["lockstep_errors"] == 0, "lockstep")
check(r["controller"]["frames_handled"] == 300, "frames handled %s" % r["controller"]["frames_handled"])
check(r["controller"]["rejected_messages"] == 8, "the bridge rejected %s LCM messages, want 8"
      % r["controller"]["rejected_messages"])
PY
echo "pil: ok (smoke scenario, 4 injected link faults rejected and recovered, 8 malformed LCM messages rejected, PIL byte-identical to SIL)"
