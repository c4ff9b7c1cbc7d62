"""Synthetic SIL run folders with known answers, for the report tests.

A run is built from a relative body-angle profile given as breakpoints: a piecewise
constant lean (rad) along the push, so the backward swing, the extremes and the settle
time are known exactly. `smooth=True` draws a damped oscillation instead (for looking at
the plots; the tests that need exact numbers use the piecewise profiles).
"""

import json
import math
import os
import tempfile
import unittest

DT = 0.01
COLUMNS = ("t_s", "seq", "status", "push_fx_n", "push_fy_n", "push_fz_n",
           "torso_roll_rad", "torso_pitch_rad", "com_x_m", "com_y_m", "com_z_m",
           "cop_x_m", "cop_y_m", "lfoot_fz_n", "rfoot_fz_n", "lfoot_z_m", "rfoot_z_m",
           "zmp_x_m", "zmp_y_m", "pog_x_m", "pog_y_m", "dz_x_m", "dz_y_m",
           "fc_raw_x_n", "fc_raw_y_n", "fc_x_n", "fc_y_n", "feed_x", "feed_y", "cpg_x", "cpg_y",
           "pelvis_dx_m", "pelvis_dy_m", "hip_dpitch_rad", "hip_droll_rad",
           "pulse_phase_x", "pulse_phase_y", "posture_phase", "support")

PITCH0 = 0.02   # pre-push torso pitch, rad (the relative angles are what matter)
ROLL0 = -0.01


def piecewise(profile, t):
    """profile: list of (t_from_s, value); the value holds until the next breakpoint."""
    v = 0.0
    for t0, val in profile:
        if t >= t0 - 1e-9:
            v = val
    return v


def make_run(folder, axis="x", support="double", cpg=False, profile=(), smooth=None,
             push_start=3.0, push_dur=0.25, force=15.0, t_end=8.0, fell=False,
             fell_time=None, touchdown=False, touchdown_time=None, cpg_peak=0.0,
             name=None, ticks_missed=0, rtf=55.0, qpos=True, run_overrides=None,
             drop_columns=()):
    """Write folder/ticks.csv, run.json and qpos.csv (a free box: nq = 7)."""
    os.makedirs(folder, exist_ok=True)
    n = int(round(t_end / DT)) + 1
    rows = []
    qrows = []
    sup_code = {"double": 0, "left": 1, "right": 2}[support]
    for k in range(n):
        t = k * DT
        if smooth is not None:
            amp, tau, omega = smooth
            s = t - push_start
            lean = amp * math.exp(-s / tau) * math.sin(omega * s) if s > 0 else 0.0
        else:
            lean = piecewise(profile, t)
        pushing = push_start - 1e-9 <= t < push_start + push_dur - 1e-9
        f = force if pushing else 0.0
        if axis == "x":
            dpitch, droll, fx, fy = lean, 0.0, f, 0.0
        else:  # a +y lean is a negative roll (ZYX Euler)
            dpitch, droll, fx, fy = 0.0, -lean, 0.0, f
        pitch, roll = PITCH0 + dpitch, ROLL0 + droll
        roll_logged = math.atan2(math.sin(roll), math.cos(roll))  # a logger's (-pi, pi]
        h = 0.26
        zmp = 0.02 + h * lean * 1.5
        s = t - push_start
        out = cpg_peak * math.exp(-s / 0.6) * math.sin(2.5 * s) / 0.55 if (cpg and s > 0) else 0.0
        fc_raw = 5.30539 * 9.81 * (zmp - 0.02) / 0.23   # eq. 13 before dead zone / saturation
        fc = max(-1.0, min(1.0, fc_raw)) if abs(zmp - 0.02) > 0.008 else 0.0
        swing_fz = 25.0 if (touchdown and touchdown_time is not None and t >= touchdown_time) else 0.0
        lf = 52.0 if support != "right" else swing_fz
        rf = 52.0 if support != "left" else swing_fz
        if support == "double":
            lf = rf = 26.0
        row = {
            "t_s": "%.2f" % t, "seq": k, "status": 0,
            "push_fx_n": fx, "push_fy_n": fy, "push_fz_n": 0.0,
            "torso_roll_rad": roll_logged, "torso_pitch_rad": pitch,
            "com_x_m": 0.0 + h * math.sin(dpitch), "com_y_m": -h * math.sin(droll), "com_z_m": h,
            "cop_x_m": zmp if axis == "x" else 0.0, "cop_y_m": zmp if axis == "y" else 0.0,
            "lfoot_fz_n": lf, "rfoot_fz_n": rf, "lfoot_z_m": 0.0,
            "rfoot_z_m": 0.02 if (support == "left" and swing_fz == 0.0) else 0.0,
            "zmp_x_m": zmp if axis == "x" else 0.0, "zmp_y_m": zmp if axis == "y" else 0.0,
            "pog_x_m": 0.02 if axis == "x" else 0.0, "pog_y_m": 0.02 if axis == "y" else 0.0,
            "dz_x_m": 0.008, "dz_y_m": 0.008,
            "fc_raw_x_n": fc_raw if axis == "x" else 0.0, "fc_raw_y_n": fc_raw if axis == "y" else 0.0,
            "fc_x_n": fc if axis == "x" else 0.0, "fc_y_n": fc if axis == "y" else 0.0,
            "feed_x": 0.0, "feed_y": 0.0,
            "cpg_x": out if axis == "x" else 0.0, "cpg_y": out if axis == "y" else 0.0,
            "pelvis_dx_m": 0.02 * out if axis == "x" else 0.0,
            "pelvis_dy_m": 0.02 * out if axis == "y" else 0.0,
            "hip_dpitch_rad": 0.0, "hip_droll_rad": 0.0,
            "pulse_phase_x": 0, "pulse_phase_y": 0, "posture_phase": 3, "support": sup_code,
        }
        rows.append([str(row[c]) for c in COLUMNS if c not in drop_columns])
        half_p, half_r = pitch / 2.0, roll / 2.0
        # quaternion of Ry(pitch) * Rx(roll)
        qw = math.cos(half_p) * math.cos(half_r)
        qx = math.cos(half_p) * math.sin(half_r)
        qy = math.sin(half_p) * math.cos(half_r)
        qz = -math.sin(half_p) * math.sin(half_r)
        qrows.append("%.2f,0,0,0.25,%.9f,%.9f,%.9f,%.9f" % (t, qw, qx, qy, qz))
    with open(os.path.join(folder, "ticks.csv"), "w") as f:
        f.write(",".join(c for c in COLUMNS if c not in drop_columns) + "\n")
        for r in rows:
            f.write(",".join(r) + "\n")
    if qpos:
        with open(os.path.join(folder, "qpos.csv"), "w") as f:
            f.write("t_s," + ",".join("qpos%d" % i for i in range(7)) + "\n")
            f.write("\n".join(qrows) + "\n")
    run = {
        "scenario": {
            "name": name or ("ds_push_x" if support == "double" else "ss_left_push_y"),
            "support": support, "cpg": cpg,
            "push": {"start_s": push_start, "duration_s": push_dur,
                     "force_n": [force if axis == "x" else 0.0, force if axis == "y" else 0.0, 0.0]},
        },
        "fell": fell, "fell_time_s": fell_time,
        "swing_foot_touchdown": touchdown, "swing_foot_touchdown_time_s": touchdown_time,
        "ticks_missed": ticks_missed, "lockstep_errors": 0, "real_time_factor": rtf,
        "timing": {"physics_s": 0.1, "lcm_s": 0.02, "controller_s": 0.01},
    }
    if run_overrides:
        for k, v in run_overrides.items():
            if v is None:
                run.pop(k, None)
            else:
                run[k] = v
    with open(os.path.join(folder, "run.json"), "w") as f:
        json.dump(run, f, indent=1)
    return folder


# Known-answer profiles (lean along the push, rad, relative to pre-push).
# Baseline double support: forward 0.05, back -0.08, forward 0.02, settles at 5.00 s.
DS_NOCPG = [(3.0, 0.05), (3.5, -0.08), (4.2, 0.02), (5.0, 0.004)]
# CPG double support: forward 0.06, back -0.03, settles at 4.10 s.
DS_CPG = [(3.0, 0.06), (3.6, -0.03), (3.8, 0.015), (4.1, -0.002)]
# CPG double support that fails the claim: back -0.08 (more than half of the paper set's 0.13).
DS_CPG_BAD = [(3.0, 0.06), (3.6, -0.08), (4.1, 0.0)]
# The paper set's baseline double support meets the plant's calibration criteria (claims.py
# calibration(): within 30 % of +0.10 / -0.13 rad): forward 0.10, back -0.13, settles at 5.00 s.
DS_NOCPG_PAPER = [(3.0, 0.10), (3.5, -0.13), (4.2, 0.02), (5.0, 0.004)]
SS_NOCPG = [(5.0, 0.04), (5.6, -0.09), (6.5, -0.06)]
SS_CPG = [(5.0, 0.05), (5.7, -0.02), (6.4, 0.0)]


def paper_set(sil_dir, ds_cpg_profile=DS_CPG, ss_cpg_touchdown=False, smooth=False):
    """The four paper runs under sil_dir, named <experiment>_cpg / <experiment>_nocpg."""
    if smooth:
        make_run(os.path.join(sil_dir, "ds_push_x_nocpg"), smooth=(0.145, 1.8, 6.0))
        make_run(os.path.join(sil_dir, "ds_push_x_cpg"), cpg=True, cpg_peak=0.9,
                 smooth=(0.05, 0.3, 4.0))
    else:
        make_run(os.path.join(sil_dir, "ds_push_x_nocpg"), profile=DS_NOCPG_PAPER)
        make_run(os.path.join(sil_dir, "ds_push_x_cpg"), cpg=True, cpg_peak=0.9,
                 profile=ds_cpg_profile)
    ss = dict(axis="y", support="left", push_start=5.0, push_dur=0.5, force=7.0, t_end=9.0)
    make_run(os.path.join(sil_dir, "ss_left_push_y_nocpg"), profile=SS_NOCPG,
             touchdown=True, touchdown_time=6.1, **ss)
    make_run(os.path.join(sil_dir, "ss_left_push_y_cpg"), cpg=True, cpg_peak=0.8,
             profile=SS_CPG, touchdown=ss_cpg_touchdown,
             touchdown_time=6.2 if ss_cpg_touchdown else None, **ss)


class PaperSetCase(unittest.TestCase):
    """A test case with a temporary SIL_DIR, self.sil, holding the paper set (paper_set())
    unless the class sets PAPER_SET = False; removed after each test."""
    PAPER_SET = True

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.sil = os.path.join(self.tmp.name, "sil")
        if self.PAPER_SET:
            paper_set(self.sil)

    def tearDown(self):
        self.tmp.cleanup()
