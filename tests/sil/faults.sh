#!/bin/sh
# [faults] (docs/sil.md "Faults"): each fault's effect in the bench against an independent
# expectation (tests/sil/faults_check.py says which), on the motor-data plant with short
# in-process runs (3.5 s; push 12 N along +x at 2.5 s), and one run with every fault at once in
# both transports (udpm two-process and --inproc): the same ticks.csv and qpos.csv bytes.
# Bad [faults] values are refused naming file:line. Environment: PYTHON, SIL_TEST_OUT.
set -u
PY=${PYTHON:-/usr/bin/python3}
OUT=${SIL_TEST_OUT:-build/tests/sil}/faults
fail() { echo "faults.sh: FAIL: $*"; exit 1; }
rm -rf "$OUT" && mkdir -p "$OUT"
START=
run() { # name, sil-run arguments after the scenario (with START set, the push at START s,
  # not 2.5 s: a --set key may be given once)
  n=$1; shift
  sil/analysis/sil-run sil/scenarios/ds_push_x_cpg.ini --out "$OUT/$n" --set model.profile=motor \
    --set scenario.duration_s=3.5 --set push.start_s=${START:-2.5} --set "push.force_n=12 0 0" "$@" \
    > "$OUT/$n.log" 2>&1 || { cat "$OUT/$n.log"; fail "run $n"; }
}
run base --inproc
run base_nocpg --inproc --set cpg.enabled=off
run latency --inproc --set faults.sensor_latency_ticks=3
run loss --inproc --set faults.command_loss_rate=0.3 --set faults.command_loss_seed=7
run loss_all --inproc --set faults.command_loss_rate=1
run loss_all_nocpg --inproc --set faults.command_loss_rate=1 --set cpg.enabled=off
run fsr_dead --inproc --set faults.fsr_fault=dead --set faults.fsr_foot=left --set faults.fsr_cell=fl
run fsr_stuck --inproc --set faults.fsr_fault=stuck --set faults.fsr_foot=right \
  --set faults.fsr_cell=rr --set faults.fsr_stuck_n=5
run imu_bias --inproc --set "faults.imu_acc_bias_m_s2=0.5 -0.3 0.2" \
  --set "faults.imu_gyro_bias_rad_s=0.01 0.02 -0.03" --set "faults.torso_angle_bias_rad=0.02 -0.01"
# mass: the push after the standing window (2.6-3.35 s)
START=3.4
run mass_1 --inproc --set faults.sensor_latency_ticks=0 --set faults.mass_scale=1.0 \
  --set faults.floor_friction=1.0
run mass_12 --inproc --set faults.mass_scale=1.2
run mass_torso --inproc --set faults.mass_scale=2 --set faults.mass_body=torso
START=
run mu_01 --inproc --set faults.floor_friction=0.1
run mu_03 --inproc --set faults.floor_friction=0.3
ALL="--set faults.sensor_latency_ticks=2 --set faults.command_loss_rate=0.2 --set faults.fsr_fault=dead
  --set faults.fsr_foot=right --set faults.fsr_cell=fl --set faults.torso_angle_bias_rad=0.01,0
  --set faults.imu_acc_bias_m_s2=0.1,0,-0.1 --set faults.imu_gyro_bias_rad_s=0,0.01,0
  --set faults.mass_scale=1.1 --set faults.floor_friction=0.5"
# shellcheck disable=SC2086
run all_inproc --inproc $ALL
# shellcheck disable=SC2086
run all_udpm $ALL
for f in ticks.csv qpos.csv; do
  cmp "$OUT/all_inproc/$f" "$OUT/all_udpm/$f" || fail "every fault: $f differs between --inproc and udpm"
done
$PY tests/sil/faults_check.py "$OUT" || fail "an effect is not the expected one"

# bad values: file:line, exit 2 (sil-sim --check: the same parse and model checks as a run)
SIM=${SIL_BIN_DIR:-build/sil}/sil-sim
bad() { # expected message part, scenario text
  printf '%b' "$2" > "$OUT/bad.ini"
  "$SIM" "$OUT/bad.ini" --check --scene "${SIL_SCENE:-models/scene.xml}" > "$OUT/bad.log" 2>&1; rc=$?
  [ $rc = 2 ] || { cat "$OUT/bad.log"; fail "bad [faults] ($1): exit $rc, not 2"; }
  grep -qF "$1" "$OUT/bad.log" || { cat "$OUT/bad.log"; fail "bad [faults]: no '$1'"; }
}
S='[scenario]\nduration_s = 1\n[cpg]\nenabled = on\n[support]\nmode = double\n[faults]\n'
bad "bad.ini:8: [faults] sensor_latency_ticks must be an integer in [0, 10], got '11'" "${S}sensor_latency_ticks = 11\n"
bad "bad.ini:8: [faults] sensor_latency_ticks must be an integer in [0, 10], got '1.5'" "${S}sensor_latency_ticks = 1.5\n"
bad "bad.ini:9: [faults] command_loss_rate must be a number in [0, 1], got '1.2'" "${S}\ncommand_loss_rate = 1.2\n"
bad "bad.ini:8: [faults] fsr_cell must be fl, fr, rl or rr" "${S}fsr_cell = front\n"
bad "bad.ini:7: [faults] fsr_fault = dead needs fsr_foot" "${S}fsr_fault = dead\nfsr_cell = rl\n"
bad "bad.ini:7: [faults] fsr_fault = stuck needs fsr_stuck_n" "${S}fsr_fault = stuck\nfsr_foot = left\nfsr_cell = rl\n"
bad "bad.ini:7: [faults] fsr_stuck_n is given but fsr_fault is not stuck" "${S}fsr_stuck_n = 3\n"
bad "bad.ini:8: [faults] mass_scale must be a number in (0, 10], got '0'" "${S}mass_scale = 0\n"
bad "bad.ini:9: [faults] mass_body 'nosuch' is not a body of" "${S}mass_scale = 2\nmass_body = nosuch\n"
bad "bad.ini:8: [faults] torso_angle_bias_rad must be two numbers" "${S}torso_angle_bias_rad = 0.1\n"
bad "bad.ini:8: [faults] floor_friction must be a number in (0, 10], got '-1'" "${S}floor_friction = -1\n"
bad "bad.ini:8: unknown key 'latency' in [faults]" "${S}latency = 1\n"
echo "faults.sh: ok (latency, command loss, dead and stuck FSR, IMU bias, mass scale, floor friction; udpm = inproc)"
