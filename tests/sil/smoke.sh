#!/bin/sh
# SIL smoke test: a 3 s scenario through sil-run twice, once as two processes over LCM udpm
# in a private network namespace (run a) and once in-process over memq:// (run b, --inproc):
# the run completes, writes every output with the documented columns, applies the push on
# exactly the scheduled ticks with the ramp's values, the LCM log replays with lcm-logplayer,
# and the two runs' ticks.csv, qpos.csv and run.log.lcm are byte-identical (lockstep
# determinism, and the two transports carry the same messages); seeded noise reproduces and
# has its sigma.
set -u
out=${SIL_TEST_OUT:-build/tests/sil}/smoke
py=${PYTHON:-/usr/bin/python3}
rm -rf "$out"; mkdir -p "$out"
for r in a b; do
  mode=; [ $r = b ] && mode=--inproc
  sil/analysis/sil-run tests/sil/smoke.ini $mode --out "$out/$r" 2>"$out/$r.err" || {
    echo "smoke: run $r failed:"; cat "$out/$r.err"; exit 1; }
done
for f in ticks.csv qpos.csv run.log.lcm; do
  cmp -s "$out/a/$f" "$out/b/$f" || { echo "smoke: $f differs between the udpm run and the in-process run"; exit 1; }
done
grep -q '"transport": "udpm"' "$out/a/run.json" && grep -q '"transport": "inproc"' "$out/b/run.json" || {
  echo "smoke: run.json does not record the transport (udpm, inproc)"; exit 1; }
$py - "$out/a" <<'PY' || exit 1
import csv, json, math, sys
d = sys.argv[1]
run = json.load(open(d + "/run.json"))
def check(cond, what):
    if not cond:
        print("smoke: " + what); sys.exit(1)
check(run["ok"] is True and run["exit_status"] == 0, "run.json not ok: %s" % run["error"])
check(run["ticks"] == 300 and run["lockstep_errors"] == 0 and run["ticks_missed"] == 0, "lockstep")
check(run["controller"]["frames_handled"] == 300, "controller handled %s frames" % run["controller"]["frames_handled"])
check(run["real_time_factor"] > 0.0, "no real-time factor recorded")  # speed is make bench's, not a test's
rows = list(csv.DictReader(open(d + "/ticks.csv")))
check(len(rows) == 300, "ticks.csv has %d rows" % len(rows))
need = ("t_s seq status push_fx_n push_fy_n push_fz_n torso_roll_rad torso_pitch_rad com_x_m "
        "com_y_m com_z_m cop_x_m cop_y_m lfoot_fz_n rfoot_fz_n lfoot_z_m rfoot_z_m zmp_x_m zmp_y_m "
        "pog_x_m pog_y_m dz_x_m dz_y_m fc_x_n fc_y_n feed_x feed_y cpg_x cpg_y pelvis_dx_m "
        "pelvis_dy_m hip_dpitch_rad hip_droll_rad pulse_phase_x pulse_phase_y posture_phase support").split()
missing = [c for c in need if c not in rows[0]]
check(not missing, "ticks.csv lacks columns %s" % missing)
for i, r in enumerate(rows):
    check(int(r["seq"]) == i and abs(float(r["t_s"]) - 0.01 * i) < 1e-9, "seq/t_s at row %d" % i)
    # push: 5 N from 2.50 s for 0.20 s, 50 ms linear ramps, value at the middle of each tick
    t_mid = 0.01 * i + 0.005 - 2.50
    want = 0.0 if not (0 <= t_mid <= 0.20) else 5.0 * min(1.0, t_mid / 0.05, (0.20 - t_mid) / 0.05)
    check(abs(float(r["push_fx_n"]) - want) < 1e-9 and float(r["push_fy_n"]) == 0.0,
          "push at tick %d: %s, want %g" % (i, r["push_fx_n"], want))
    check(int(r["status"]) == 0, "controller status %s at tick %d" % (r["status"], i))
# the simulator's own contact forces carry the robot's weight once it stands (m g = 52.0 N)
last = rows[-1]
w = float(last["lfoot_fz_n"]) + float(last["rfoot_fz_n"])
check(abs(w - 5.30539 * 9.81) < 5.0, "feet carry %.1f N, not the weight" % w)
check(run["fell"] is False, "the robot fell in the smoke test")
q = list(csv.reader(open(d + "/qpos.csv")))
check(len(q) == 301 and all(math.isfinite(float(v)) for v in q[-1]), "qpos.csv")
PY
# the round trip's hops (run.json transport_hops_us): every tick measured in both nodes (the
# controller's records reach the simulator: sil-ctl --hops in the udpm run, the in-process
# node in the other), and per tick the hops add up to the round trip (one clock, the records
# matched to the right ticks): sensor sim->ctl + ctl node + command ctl->sim + sim wakes
$py - "$out/a" "$out/b" <<'PY' || exit 1
import json, sys
for d, kernel in ((sys.argv[1], True), (sys.argv[2], False)):
    run = json.load(open(d + "/run.json"))
    h = run["transport_hops_us"]
    parts = ("sensor_to_ctl", "ctl_handler_to_publish", "command_to_sim", "command_to_return")
    for k in ("round_trip",) + parts + ("ctl_step", "telemetry_wait"):
        if not h.get(k) or h[k]["n"] != 300 or not (0 <= h[k]["min"] <= h[k]["p50"] <= h[k]["p99"] <= h[k]["max"]):
            print("smoke: %s: transport_hops_us.%s is %s" % (d, k, h.get(k))); sys.exit(1)
    total = sum(h[k]["mean"] for k in parts)
    if abs(total - h["round_trip"]["mean"]) > 1e-3 * h["round_trip"]["mean"]:
        print("smoke: %s: the hops add up to %.3f us, the round trip is %.3f us" % (d, total, h["round_trip"]["mean"]))
        sys.exit(1)
    # ctl_step: the controller's per-frame figure and its stats message's sum agree
    if abs(h["ctl_step"]["mean"] * 300 - run["wall_time_s"]["controller"] * 1e6) > 1.0:
        print("smoke: %s: ctl_step per frame and in total disagree" % d); sys.exit(1)
    if (h.get("sensor_to_kernel") is not None) != kernel:
        print("smoke: %s: kernel receive stamps %s" % (d, "missing" if kernel else "in a memq run")); sys.exit(1)
PY
# sensor noise: a seed gives the same run, another seed another one; the noise on the IMU
# angle has the configured sigma (the noise-free IMU angle equals the true torso angle)
for r in c d e; do
  seed=3; [ $r = e ] && seed=4
  sil/analysis/sil-run tests/sil/smoke.ini --set noise.enabled=on --set noise.seed=$seed \
    --set noise.torso_angle_rad=0.002 --out "$out/$r" 2>"$out/$r.err" || {
    echo "smoke: noisy run $r failed:"; cat "$out/$r.err"; exit 1; }
done
cmp -s "$out/c/ticks.csv" "$out/d/ticks.csv" || { echo "smoke: same noise seed, different runs"; exit 1; }
cmp -s "$out/c/ticks.csv" "$out/e/ticks.csv" && { echo "smoke: different noise seeds, same run"; exit 1; }
$py - "$out/a" "$out/c" <<'PY' || exit 1
import csv, math, sys
clean, noisy = (list(csv.DictReader(open(d + "/ticks.csv"))) for d in sys.argv[1:3])
e0 = max(abs(float(r["imu_pitch_rad"]) - float(r["torso_pitch_rad"])) for r in clean)
if e0 > 1e-6:
    print("smoke: the noise-free IMU pitch differs from the true pitch by %g rad" % e0); sys.exit(1)
e = [float(r["imu_pitch_rad"]) - float(r["torso_pitch_rad"]) for r in noisy]
m = sum(e) / len(e)
sd = math.sqrt(sum((x - m) ** 2 for x in e) / (len(e) - 1))
# 300 samples of N(0, 0.002^2): sd within 20 % (about 5 standard errors), mean within 0.0006
if not (0.0016 < sd < 0.0024 and abs(m) < 0.0006):
    print("smoke: IMU pitch noise mean %.5f sd %.5f, want 0 and 0.002" % (m, sd)); sys.exit(1)
PY
# the log replays: lcm-logplayer publishes every event (memq: nothing leaves the process)
n=$(lcm-logplayer -v -s 1000 -l memq:// "$out/a/run.log.lcm" 2>&1 | grep -c SIL_SENSOR)
[ "$n" -eq 300 ] || { echo "smoke: lcm-logplayer replayed $n sensor frames, not 300"; exit 1; }
# the controller re-run on the log answers every frame as logged, bit for bit
"${SIL_BIN_DIR:-build/sil}/sil-replay" --quiet "$out/a/run.log.lcm" || { echo "smoke: sil-replay failed"; exit 1; }
echo "smoke: ok (3 s, deterministic, seeded noise, log replays, controller replay reproduces)"
