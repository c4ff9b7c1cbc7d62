#!/bin/sh
# A sensor frame with a NaN reaches the real controller in SIL (tests/sil/nan.ini injects it
# at 2.50 s, tick 250): the controller answers with an error status and a finite posture
# that continues the previous one; the run completes and the robot stays up.
# The commands are read back from the run's own LCM log (decoded here independently of the
# bench's C code: LCM log framing and the big-endian command_t layout).
set -u
out=${SIL_TEST_OUT:-build/tests/sil}/nan
py=${PYTHON:-/usr/bin/python3}
rm -rf "$out"; mkdir -p "$out"
for field in gyro joint fsr torso_angle; do
  sil/analysis/sil-run tests/sil/nan.ini --set inject.nan_field=$field --out "$out/$field" \
    2>"$out/$field.err" || { echo "nan: run with a NaN in $field failed:"; cat "$out/$field.err"; exit 1; }
  $py - "$out/$field" "$field" <<'PY' || exit 1
import csv, json, math, struct, sys
d, field = sys.argv[1], sys.argv[2]
def check(cond, what):
    if not cond:
        print("nan (%s): %s" % (field, what)); sys.exit(1)
run = json.load(open(d + "/run.json"))
check(run["ok"] is True and run["lockstep"]["nonfinite_command"] == 0, "run not ok: %s" % run["error"])
check(run["controller"]["first_error_tick"] == 250, "first error at %s" % run["controller"]["first_error_tick"])
check(run["controller"]["first_error_status"] == "CTL_ERR_SENSOR_NONFINITE", run["controller"]["first_error_status"])
check(run["fell"] is False, "the robot fell")
rows = list(csv.DictReader(open(d + "/ticks.csv")))
check(int(rows[250]["status"]) == 2, "ticks.csv status at tick 250: %s" % rows[250]["status"])
check(all(int(r["status"]) == 0 for r in rows[:250]), "error status before the NaN")
# commands from the LCM log
cmds = {}
with open(d + "/run.log.lcm", "rb") as f:
    data = f.read()
pos = 0
while pos < len(data):
    sync, num, ts, clen, dlen = struct.unpack_from(">IqqII", data, pos)
    check(sync == 0xEDA1DA01, "bad log framing at byte %d" % pos)
    pos += 28
    ch = data[pos:pos + clen].decode(); pos += clen
    body = data[pos:pos + dlen]; pos += dlen
    if ch == "SIL_COMMAND":
        seq = struct.unpack_from(">q", body, 8)[0]
        q = struct.unpack_from(">24f", body, 16)
        st = struct.unpack_from(">i", body, 16 + 96)[0]
        cmds[seq] = (q, st)
        check(ts == seq * 10000, "command %d logged at %d us" % (seq, ts))
check(len(cmds) == 300, "%d commands in the log" % len(cmds))
q249, _ = cmds[249]
q250, st250 = cmds[250]
check(st250 == 2, "logged status %d" % st250)
check(all(math.isfinite(v) for v in q250), "non-finite target %s" % (q250,))
jump = max(abs(a - b) for a, b in zip(q249, q250))
check(jump < 0.02, "the posture jumps by %.4f rad at the NaN frame" % jump)
PY
done
echo "nan: ok (NaN in gyro, joint, fsr, torso_angle: error status, finite held posture)"
