#!/usr/bin/python3
"""sil/analysis/nao_sil/tools/step_check.py: its tolerances judge as docs/model.md "Physics step" states
(synthetic metrics on both sides of each bound), and one real pair of runs (the smoke
scenario, motor plant, 2 s, at 2 ms and at 1 ms) gives a table row within tolerance and
exit status 0; a missing scenario is an error naming it; each plant's own step as the tool
reads it from models/nao_plant.h is the step sil-sim runs at (keep_dir of the sweep's worker).
usage: test_step_check.py   (environment: SIL_BIN_DIR, SIL_SCENE as for sil-run)
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from nao_sil.tools import step_check  # noqa: E402


def m(**kw):
    base = {"fell": False, "fell_time_s": None, "swing_foot_touchdown": False,
            "swing_foot_touchdown_time_s": None, "forward_lean_rad": 0.15,
            "backward_swing_mag_rad": 0.10, "settle_time_s": 1.5}
    base.update(kw)
    return base


class Judge(unittest.TestCase):
    def test_identical_is_within(self):
        self.assertEqual(step_check.judge(m(), m()), [])

    def test_angles_relative_and_absolute(self):
        ref = m()
        self.assertEqual(step_check.judge(m(backward_swing_mag_rad=0.1049), ref), [])
        self.assertEqual(step_check.judge(m(backward_swing_mag_rad=0.1051), ref), ["backward_swing_mag_rad"])
        self.assertEqual(step_check.judge(m(forward_lean_rad=0.142), ref), ["forward_lean_rad"])
        small = m(backward_swing_mag_rad=0.008)  # below 0.02 rad the 0.001 rad floor rules
        self.assertEqual(step_check.judge(m(backward_swing_mag_rad=0.0089), small), [])
        self.assertEqual(step_check.judge(m(backward_swing_mag_rad=0.0091), small), ["backward_swing_mag_rad"])

    def test_settle_and_events(self):
        ref = m(swing_foot_touchdown=True, swing_foot_touchdown_time_s=7.10)
        self.assertEqual(step_check.judge(m(swing_foot_touchdown=True, swing_foot_touchdown_time_s=7.12,
                                            settle_time_s=1.57), ref), [])
        self.assertEqual(step_check.judge(m(swing_foot_touchdown=True, swing_foot_touchdown_time_s=7.13), ref),
                         ["swing_foot_touchdown_time_s"])
        self.assertEqual(step_check.judge(m(swing_foot_touchdown=True, swing_foot_touchdown_time_s=7.10,
                                            settle_time_s=1.60), ref), ["settle_time_s"])
        self.assertIn("swing_foot_touchdown", step_check.judge(m(), ref))
        self.assertIn("fell", step_check.judge(m(fell=True, fell_time_s=5.4, settle_time_s=None), m()))
        self.assertIn("settle_time_s", step_check.judge(m(settle_time_s=None), m()))


class OwnStep(unittest.TestCase):
    def test_header_step_is_the_plants(self):
        """The step read from models/nao_plant.h is the one sil-sim takes when [model]
        timestep_s is 0: a run of each plant at its own step makes tick_s / step physics
        steps a tick (run.json; the stand-up adds a few, hence the rounding)."""
        from nao_sil.sweep import worker
        own = step_check.own_steps_s()
        self.assertEqual(sorted(own), ["motor", "reference", "webots"])
        with tempfile.TemporaryDirectory() as d:
            for profile, step_s in sorted(own.items()):
                ans = worker.run_job({"key": None, "check": True, "inproc": True,
                                      "scenario": os.path.join("tests", "sil", "smoke.ini"),
                                      "sets": ["model.profile=" + profile],
                                      "keep_dir": os.path.join(d, profile)})
                self.assertTrue(ans["ok"], ans["error"])
                with open(os.path.join(d, profile, "run.json")) as f:
                    r = json.load(f)
                self.assertEqual(r["scenario"]["model"]["timestep_s"], 0)
                self.assertEqual(round(r["physics_us_per_tick"]["steps_per_tick"]),
                                 round(r["tick_s"] / step_s), profile)


class RealPair(unittest.TestCase):
    def test_smoke_pair(self):
        with tempfile.TemporaryDirectory() as d:
            cmd = [sys.executable, os.path.join(ROOT, "sil", "analysis", "step-check"), "--ref-divisor", "2",
                   "--out", os.path.join(d, "out"), os.path.join(ROOT, "tests", "sil", "smoke.ini")]
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
            self.assertEqual(r.returncode, 0, r.stderr + r.stdout)
            with open(os.path.join(d, "out", "step_check.md")) as f:
                table = f.read()
            self.assertIn("| smoke | motor | 2 |", table)
            self.assertIn("| ok |", table)
            self.assertIn("1 of 1 scenarios within tolerance", table)
            bad = subprocess.run(cmd[:-1] + [os.path.join(d, "nope.ini")], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, universal_newlines=True)
            self.assertNotEqual(bad.returncode, 0)
            self.assertIn("nope.ini: no such scenario", bad.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=1)
