#!/usr/bin/python3
"""The effects of the [faults] runs of tests/sil/faults.sh, each against an expectation that
does not come from the fault code: the simulator's own state (ticks.csv, qpos.csv: MuJoCo's
pose, contact forces and sole positions), the sensor frames the controller received (the
run's LCM log, decoded by sil/analysis/nao_sil/tools/lcmlog.py), the no-fault run from the same initial state,
closed forms (the FSR-weighted ZMP, m g, Coulomb's mu N) and a binomial bound.

usage: faults_check.py OUT   (the folder faults.sh ran into)"""

import csv
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from nao_sil.tools import lcmlog  # noqa: E402

OUT = sys.argv[1]
G = 9.81
bad = []


def check(cond, what):
    print("faults: %s: %s" % ("ok" if cond else "FAIL", what))
    if not cond:
        bad.append(what)


def ticks(n):
    with open(os.path.join(OUT, n, "ticks.csv")) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def qpos(n):
    with open(os.path.join(OUT, n, "qpos.csv")) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])


def sensors(n):
    return lcmlog.load(os.path.join(OUT, n), ["SIL_SENSOR"])["SIL_SENSOR"]


def telemetry(n):
    return lcmlog.load(os.path.join(OUT, n), ["SIL_TELEMETRY"])["SIL_TELEMETRY"]


def run_json(n):
    with open(os.path.join(OUT, n, "run.json")) as f:
        return json.load(f)


# ---- sensor latency 3: frame k carries the pose MuJoCo had at tick k - 3 -----------------
JOINTS = ["HeadYaw", "HeadPitch", "LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll",
          "LWristYaw", "LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch",
          "LAnkleRoll", "RHipYawPitch", "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch",
          "RAnkleRoll", "RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw"]
s = sensors("latency")
hdr, q = qpos("latency")
qj = q[:, [hdr.index(j) for j in JOINTS]]
t = ticks("latency")
n = len(s["seq"])
check(list(s["seq"]) == list(range(n)), "latency: frames keep seq = k (the lockstep is unchanged)")
err = {}
for lag in range(0, 7):
    ks = np.arange(6, n)
    err[lag] = np.max(np.abs(s["joint_rad"][ks] - qj[ks - lag]))
best = min(err, key=err.get)
check(best == 3 and err[3] < 1e-6 and min(v for k, v in err.items() if k != 3) > 1e-5,
      "latency 3: frame k's joint angles = MuJoCo's qpos at k - 3 (max error %.1e rad; next best "
      "lag %.1e rad)" % (err[3], min(v for k, v in err.items() if k != 3)))
check(np.array_equal(s["torso_angle_rad"][3:, 0].astype(np.float32), t["imu_roll_rad"][:-3].astype(np.float32)) and
      np.array_equal(s["joint_rad"][:4], np.repeat(s["joint_rad"][:1], 4, axis=0)),
      "latency 3: frame k's torso angle = what was sensed at k - 3 (ticks.csv imu_roll_rad); "
      "frames 0-3 carry tick 0's")
tb, tl = telemetry("base"), telemetry("latency")
k0 = 250  # the push starts at tick 250; the controller's ZMP leaves its pre-push value
dev = lambda z: np.nonzero(np.abs(z[k0 - 5:, 0] - z[k0 - 5, 0]) > 0.002)[0][0] + k0 - 5
check(dev(tl["zmp_m"]) - dev(tb["zmp_m"]) == 3,
      "latency 3: the controller's ZMP answers the push 3 ticks later (tick %d, no fault %d)"
      % (dev(tl["zmp_m"]), dev(tb["zmp_m"])))

# ---- command loss -----------------------------------------------------------------------
r = run_json("loss")
nt, rate = r["ticks"], 0.3
nd = r["faults"]["commands_dropped"]
bound = 4 * math.sqrt(nt * rate * (1 - rate))
check(abs(nd - rate * nt) <= bound, "command loss 0.3: %d of %d commands dropped (expected %.0f "
      "+- %.0f, 4 sigma)" % (nd, nt, rate * nt, bound))
ra, rn = run_json("loss_all"), run_json("loss_all_nocpg")
check(ra["faults"]["commands_dropped"] == ra["ticks"], "command loss 1: every command dropped")
qa, qn = qpos("loss_all")[1], qpos("loss_all_nocpg")[1]
qb, qbn = qpos("base")[1], qpos("base_nocpg")[1]
check(np.array_equal(qa, qn) and not np.array_equal(qb, qbn) and
      np.max(np.abs(qa[:, 8:] - qa[0, 8:])) < 0.2,
      "command loss 1: the servos hold the initial targets: the CPG and no-CPG runs move the "
      "same (qpos.csv equal; without the loss they differ)")
qd = qpos("loss")[1]
check(not np.array_equal(qd, qb), "command loss 0.3: the motion differs from the run without loss")

# ---- dead and stuck FSR -----------------------------------------------------------------
sb, sd = sensors("base"), sensors("fsr_dead")
check(np.all(sd["fsr_n"][:, 0] == 0) and np.mean(sb["fsr_n"][:, 0]) > 1,
      "dead FSR (left fl): reads 0 N in every frame (%.1f N on average without the fault)"
      % np.mean(sb["fsr_n"][:, 0]))
check(np.array_equal(sd["fsr_n"][0, 1:], sb["fsr_n"][0, 1:]), "dead FSR: the other cells read as without the fault")
ss = sensors("fsr_stuck")
check(np.all(ss["fsr_n"][:, 7] == 5.0), "stuck FSR (right rr): reads 5 N in every frame")
# The estimator's ZMP at tick 0 (same state in both runs; unfiltered at the first frame):
# Z' = (Z F - f_c d_c) / (F - f_c), d_c = the cell's position from the soles' midpoint
# (the NAO's published FSR position under the left sole: +70.25 mm, +29.90 mm)
tb, td = telemetry("base"), telemetry("fsr_dead")
tk = ticks("base")
F, fc = float(np.sum(sb["fsr_n"][0])), float(sb["fsr_n"][0, 0])
mid = np.array([(tk["lfoot_x_m"][0] + tk["rfoot_x_m"][0]) / 2, (tk["lfoot_y_m"][0] + tk["rfoot_y_m"][0]) / 2])
dc = np.array([tk["lfoot_x_m"][0], tk["lfoot_y_m"][0]]) + np.array([0.07025, 0.02990]) - mid
Z = tb["zmp_m"][0]
pred = (Z * F - fc * dc) / (F - fc)
shift = np.linalg.norm(td["zmp_m"][0] - Z)
check(np.max(np.abs(td["zmp_m"][0] - pred)) < 0.5e-3 and shift > 5e-3,
      "dead FSR: the ZMP moves by %.1f mm, as the closed form says to %.2f mm" % (
          shift * 1e3, np.max(np.abs(td["zmp_m"][0] - pred)) * 1e3))

# ---- IMU bias ---------------------------------------------------------------------------
si = sensors("imu_bias")
ti = ticks("imu_bias")
d_acc = si["acc_m_s2"][0] - sb["acc_m_s2"][0]
d_gyr = si["gyro_rad_s"][0] - sb["gyro_rad_s"][0]
check(np.max(np.abs(d_acc - [0.5, -0.3, 0.2])) < 1e-5 and np.max(np.abs(d_gyr - [0.01, 0.02, -0.03])) < 1e-6,
      "IMU bias: accelerometer and gyro read the no-fault values + the bias (frame 0, same state)")
e = max(np.max(np.abs(si["torso_angle_rad"][:, 0] - ti["torso_roll_rad"] - 0.02)),
        np.max(np.abs(si["torso_angle_rad"][:, 1] - ti["torso_pitch_rad"] + 0.01)))
check(e < 1e-6, "IMU bias: the torso angle = MuJoCo's roll, pitch + bias in every frame (to %.1e rad)" % e)

# ---- mass scale: the standing robot's contact force is its weight ----------------------
w = lambda tk: (tk["t_s"] >= 2.6) & (tk["t_s"] <= 3.35)
t1, t12, tt = ticks("mass_1"), ticks("mass_12"), ticks("mass_torso")
m1, m12, mt = (run_json(x)["faults"]["total_mass_kg"] for x in ("mass_1", "mass_12", "mass_torso"))
f1, f12, ft = (float(np.mean(x["contact_fz_n"][w(x)])) for x in (t1, t12, tt))
torso = float(next(b for b in ET.parse(os.path.join(ROOT, "models", "nao.xml")).iter("body")
                   if b.get("name") == "torso").find("inertial").get("mass"))
check(abs(m12 / m1 - 1.2) < 1e-9 and abs(mt - (m1 + torso)) < 1e-9,
      "mass scale: total mass %.4f -> %.4f kg (x1.2); torso x2: + %.4f kg (models/nao.xml)" % (m1, m12, torso))
check(all(abs(f / (m * G) - 1) < 0.005 for f, m in ((f1, m1), (f12, m12), (ft, mt))) and abs(f12 / f1 - 1.2) < 0.005,
      "mass scale: MuJoCo's standing contact force = m g: %.2f, %.2f, %.2f N (x%.4f)" % (f1, f12, ft, f12 / f1))

# ---- floor friction: a push of 12 N (0.23 m g) slides the feet iff mu m g < 12 N ----------
def slide(n):
    tk = ticks(n)
    i0 = int(np.argmax(tk["t_s"] >= 2.5))
    return max(abs(tk["lfoot_x_m"][-1] - tk["lfoot_x_m"][i0]), abs(tk["rfoot_x_m"][-1] - tk["rfoot_x_m"][i0]))


s01, s03, sdef = slide("mu_01"), slide("mu_03"), slide("base")
check(s01 > 0.02 and s03 < 1e-3 and sdef < 1e-3,
      "floor friction: the feet slide %.1f mm at mu = 0.1 (mu m g = %.1f N < 12 N), %.2f mm at 0.3 "
      "(%.1f N), %.2f mm at the model's 1.0" % (s01 * 1e3, 0.1 * m1 * G, s03 * 1e3, 0.3 * m1 * G, sdef * 1e3))

# ---- every fault at once: recorded in run.json -----------------------------------------
ra = run_json("all_udpm")
fa = ra["scenario"]["faults"]
check(fa["sensor_latency_ticks"] == 2 and fa["fsr_cell"] == "fl" and fa["floor_friction"] == 0.5
      and ra["transport"] == "udpm" and ra["ok"], "every fault at once: run.json records them (udpm run ok)")
check("faults" not in run_json("base")["scenario"], "no fault: run.json's scenario has no faults entry")
sys.exit(1 if bad else 0)
