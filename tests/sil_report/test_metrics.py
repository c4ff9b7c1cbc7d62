#!/usr/bin/python3
"""sil/analysis/nao_sil/report/metrics.py on synthetic runs with known answers, and its input errors."""

import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

import synth  # noqa: E402
from nao_sil.report import metrics  # noqa: E402
from nao_sil import runfolder  # noqa: E402

METRICS = os.path.join(ROOT, "sil", "analysis", "sil-metrics")
TOL = 1e-9


def run_cli(*args):
    return subprocess.run([sys.executable, METRICS] + list(args), stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, universal_newlines=True)


class KnownAnswers(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.d = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def metrics_of(self, name, **kw):
        folder = synth.make_run(os.path.join(self.d, name), **kw)
        r = run_cli(folder)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(folder, "metrics.json")) as f:
            return json.load(f)

    def test_double_support_baseline(self):
        m = self.metrics_of("ds", profile=synth.DS_NOCPG)
        self.assertAlmostEqual(m["push_start_s"], 3.0, delta=TOL)
        self.assertAlmostEqual(m["push_end_s"], 3.25, delta=TOL)
        self.assertEqual(m["push_axis"], "x")
        # angles are relative to the pre-push posture (synth.PITCH0 removed)
        self.assertAlmostEqual(m["pre_push_pitch_rad"], synth.PITCH0, delta=TOL)
        self.assertAlmostEqual(m["backward_swing_rad"], -0.08, delta=TOL)
        self.assertAlmostEqual(m["backward_swing_mag_rad"], 0.08, delta=TOL)
        self.assertAlmostEqual(m["backward_swing_time_s"], 3.5, delta=TOL)
        self.assertAlmostEqual(m["forward_lean_rad"], 0.05, delta=TOL)
        self.assertAlmostEqual(m["pitch_rel_min_rad"], -0.08, delta=TOL)
        self.assertAlmostEqual(m["pitch_rel_max_rad"], 0.05, delta=TOL)
        self.assertAlmostEqual(m["roll_rel_max_rad"], 0.0, delta=TOL)
        # back inside 0.01 rad for good at 5.00 s: 1.75 s after the push ends at 3.25 s
        self.assertAlmostEqual(m["settle_time_s"], 1.75, delta=1e-6)
        self.assertFalse(m["fell"])
        self.assertIsNone(m["swing_foot"])
        self.assertEqual(m["ticks_missed"], 0)
        self.assertEqual(m["real_time_factor"], 55.0)
        self.assertEqual(m["seq_gaps"], 0)
        self.assertEqual(m["warnings"], [])

    def test_double_support_cpg(self):
        m = self.metrics_of("dsc", profile=synth.DS_CPG, cpg=True, cpg_peak=0.9)
        self.assertTrue(m["cpg"])
        self.assertAlmostEqual(m["backward_swing_rad"], -0.03, delta=TOL)
        self.assertAlmostEqual(m["settle_time_s"], 4.1 - 3.25, delta=1e-6)
        self.assertGreater(m["cpg_peak_x"], 0.5)
        self.assertEqual(m["cpg_peak_y"], 0.0)

    def test_zmp_extremes(self):
        m = self.metrics_of("z", profile=synth.DS_NOCPG)
        # synth: zmp = 0.02 + 0.26 * 1.5 * lean
        self.assertAlmostEqual(m["zmp_x_max_m"], 0.02 + 0.39 * 0.05, delta=1e-9)
        self.assertAlmostEqual(m["zmp_x_min_m"], 0.02 - 0.39 * 0.08, delta=1e-9)
        self.assertAlmostEqual(m["pre_push_zmp_x_m"], 0.02, delta=1e-9)

    def test_fall_has_no_settle_time(self):
        m = self.metrics_of("f", profile=[(3.0, 0.05), (3.6, -0.5), (7.0, 0.0)], fell=True,
                            fell_time=3.9)
        self.assertTrue(m["fell"])
        self.assertAlmostEqual(m["fell_time_s"], 3.9, delta=TOL)
        self.assertIsNone(m["settle_time_s"])
        self.assertAlmostEqual(m["backward_swing_rad"], -0.5, delta=TOL)
        self.assertEqual(m["fall_direction"], "against the push")

    def test_extremes_stop_at_the_fall(self):
        m = self.metrics_of("fe", profile=[(3.0, 0.05), (3.5, -0.3), (4.0, 1.5)], fell=True,
                            fell_time=3.9)
        self.assertAlmostEqual(m["forward_lean_rad"], 0.05, delta=TOL)
        self.assertAlmostEqual(m["pitch_rel_max_rad"], 0.05, delta=TOL)
        self.assertAlmostEqual(m["backward_swing_rad"], -0.3, delta=TOL)
        self.assertEqual(m["fall_direction"], "against the push")

    def test_never_settles(self):
        m = self.metrics_of("n", profile=[(3.0, 0.05), (3.6, 0.02)])
        self.assertIsNone(m["settle_time_s"])

    def test_settles_without_leaving_band(self):
        m = self.metrics_of("s", profile=[(3.0, 0.05), (3.25, 0.01)])
        self.assertEqual(m["settle_time_s"], 0.0)   # 0.01 is inside the band

    def test_opposite_push_direction(self):
        # A push along -x: the swing against the push is a positive relative pitch.
        m = self.metrics_of("neg", profile=[(3.0, -0.04), (3.5, 0.07), (4.5, 0.0)], force=-15.0)
        self.assertEqual(m["push_direction"], [-1.0, 0.0])
        self.assertAlmostEqual(m["backward_swing_rad"], -0.07, delta=TOL)
        self.assertAlmostEqual(m["forward_lean_rad"], 0.04, delta=TOL)
        self.assertAlmostEqual(m["pitch_rel_max_rad"], 0.07, delta=TOL)

    def test_lateral_push_uses_roll_sign(self):
        # +y push: leaning with it is a NEGATIVE roll (ZYX Euler), against it positive.
        m = self.metrics_of("y", axis="y", support="left", push_start=5.0, push_dur=0.5,
                            force=7.0, t_end=9.0, profile=synth.SS_NOCPG, touchdown=True,
                            touchdown_time=6.1)
        self.assertEqual(m["push_axis"], "y")
        self.assertAlmostEqual(m["push_end_s"], 5.5, delta=TOL)
        self.assertAlmostEqual(m["backward_swing_rad"], -0.09, delta=TOL)
        self.assertAlmostEqual(m["roll_rel_max_rad"], 0.09, delta=TOL)
        self.assertAlmostEqual(m["roll_rel_min_rad"], -0.04, delta=TOL)
        self.assertEqual(m["swing_foot"], "right")
        self.assertTrue(m["swing_foot_touchdown"])
        self.assertTrue(m["swing_foot_touchdown_from_forces"])
        self.assertAlmostEqual(m["swing_foot_touchdown_from_forces_time_s"], 6.1, delta=1e-6)
        self.assertEqual(m["warnings"], [])

    def test_roll_over_is_unwrapped(self):
        # against a +y push the roll grows past +pi; the log wraps it to -pi..pi
        m = self.metrics_of("wrap", axis="y", profile=[(3.0, 0.05), (3.5, -1.0), (3.6, -2.0),
                                                        (3.7, -3.0), (3.8, -3.3)],
                            fell=True, fell_time=3.9)
        self.assertAlmostEqual(m["backward_swing_rad"], -3.3, delta=1e-9)
        self.assertAlmostEqual(m["roll_rel_max_rad"], 3.3, delta=1e-9)

    def test_touchdown_disagreement_is_a_warning(self):
        folder = synth.make_run(os.path.join(self.d, "w"), axis="y", support="left",
                                push_start=5.0, push_dur=0.5, force=7.0, t_end=9.0,
                                profile=synth.SS_NOCPG, touchdown=True, touchdown_time=6.1,
                                run_overrides={"swing_foot_touchdown": False})
        r = run_cli(folder)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("warning", r.stderr)
        with open(os.path.join(folder, "metrics.json")) as f:
            self.assertEqual(len(json.load(f)["warnings"]), 1)

    def test_failed_run_is_refused(self):
        """run.json ok: false (an interrupted run, ticks cut short): exit 2 naming the run,
        no metrics.json; --allow-failed scores it (issue 25)."""
        folder = synth.make_run(os.path.join(self.d, "failed"), profile=synth.DS_NOCPG,
                                run_overrides={"ok": False, "error": "interrupted by SIGINT"})
        r = run_cli(folder)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(folder + ": run.json says the run failed (ok: false: interrupted by SIGINT)",
                      r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertFalse(os.path.exists(os.path.join(folder, "metrics.json")))
        with self.assertRaises(runfolder.InputError):
            metrics.compute_dir(folder)
        r = run_cli(folder, "--allow-failed")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(folder, "metrics.json")) as f:
            self.assertIs(json.load(f)["bench_ok"], False)
        r = run_cli("--ticks", os.path.join(folder, "ticks.csv"), "--run-json",
                    os.path.join(folder, "run.json"), "--out", os.path.join(self.d, "m.json"))
        self.assertEqual(r.returncode, 2, r.stderr)

    def test_two_pushes_agree_with_the_ticks(self):
        """A second push (run.json "pushes"): the ticks' push force, on from the first start
        to the last end, is no disagreement (issue 25); a real one still warns."""
        folder = synth.make_run(os.path.join(self.d, "two"), profile=synth.DS_NOCPG)
        tp = os.path.join(folder, "ticks.csv")
        with open(tp) as f:
            lines = f.read().splitlines()
        cols = lines[0].split(",")
        it, ifx = cols.index("t_s"), cols.index("push_fx_n")
        for i in range(1, len(lines)):
            row = lines[i].split(",")
            if 5.0 - 1e-9 <= float(row[it]) < 5.1 - 1e-9:
                row[ifx] = "6.0"
                lines[i] = ",".join(row)
        with open(tp, "w") as f:
            f.write("\n".join(lines) + "\n")
        rp = os.path.join(folder, "run.json")
        with open(rp) as f:
            run = json.load(f)
        run["scenario"]["pushes"] = [dict(run["scenario"]["push"], section="push"),
                                     {"section": "push.b", "start_s": 5.0, "duration_s": 0.1,
                                      "force_n": [6.0, 0.0, 0.0]}]
        with open(rp, "w") as f:
            json.dump(run, f)
        r = run_cli(folder)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertNotIn("warning", r.stderr)
        with open(os.path.join(folder, "metrics.json")) as f:
            m = json.load(f)
        self.assertEqual(m["warnings"], [])
        self.assertAlmostEqual(m["push_start_s"], 3.0, delta=TOL)   # the first push
        self.assertAlmostEqual(m["push_end_s"], 3.25, delta=TOL)
        run["scenario"]["pushes"][1]["start_s"] = 6.0   # the ticks say 5.0: a disagreement
        with open(rp, "w") as f:
            json.dump(run, f)
        r = run_cli(folder)
        self.assertIn("differs from run.json", r.stderr)

    def test_push_timing_from_ticks_without_scenario_push(self):
        folder = synth.make_run(os.path.join(self.d, "p"), profile=synth.DS_NOCPG,
                                push_start=2.5, push_dur=0.4,
                                run_overrides={"scenario": {"name": "x", "cpg": False}})
        m = metrics.compute_dir(folder)
        self.assertAlmostEqual(m["push_start_s"], 2.5, delta=1e-9)
        self.assertAlmostEqual(m["push_end_s"], 2.9, delta=1e-9)

    def test_settle_time_function(self):
        import numpy as np
        t = np.arange(0, 300) * 0.01
        dev = np.where(t < 1.234, 0.5, 0.0)
        self.assertAlmostEqual(metrics.settle_time(t, dev, 1.0), 0.24, delta=1e-9)
        self.assertIsNone(metrics.settle_time(t, np.ones_like(t), 1.0))


class BadInput(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.folder = synth.make_run(os.path.join(self.tmp.name, "r"), profile=synth.DS_NOCPG)
        self.ticks = os.path.join(self.folder, "ticks.csv")

    def tearDown(self):
        self.tmp.cleanup()

    def expect_error(self, *needles):
        r = run_cli(self.folder)
        self.assertEqual(r.returncode, 2, r.stderr)
        for n in needles:
            self.assertIn(n, r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.folder, "metrics.json")))
        self.assertFalse(os.path.exists(os.path.join(self.folder, "metrics.json.tmp")))
        return r.stderr

    def rewrite(self, fn):
        with open(self.ticks) as f:
            lines = f.read().splitlines()
        lines = fn(lines)
        with open(self.ticks, "w") as f:
            f.write("\n".join(lines) + "\n")

    def set_field(self, line, field, text):
        """ticks.csv line `line` (0: the header), field number `field` := text."""
        def fn(lines):
            f = lines[line].split(",")
            f[field] = text
            lines[line] = ",".join(f)
            return lines
        self.rewrite(fn)

    def test_missing_column(self):
        synth.make_run(self.folder, profile=synth.DS_NOCPG, drop_columns=("zmp_x_m", "cpg_y"))
        self.expect_error("ticks.csv", "missing columns zmp_x_m, cpg_y")

    def test_missing_ticks_file(self):
        os.remove(self.ticks)
        self.expect_error("ticks.csv: missing")

    def test_not_a_number_names_line_and_column(self):
        self.set_field(10, 7, "abc")   # torso_pitch_rad
        self.expect_error("ticks.csv:11", "torso_pitch_rad", "'abc'")

    def test_nan_is_rejected(self):
        self.set_field(20, 17, "nan")  # zmp_x_m
        self.expect_error("ticks.csv:21", "zmp_x_m", "not finite")

    def test_truncated_row(self):
        self.rewrite(lambda lines: lines[:-1] + [lines[-1][:20]])
        self.expect_error("ticks.csv:%d" % 802, "fields")

    def test_time_not_increasing(self):
        self.rewrite(lambda lines: lines[:50] + [lines[49]] + lines[50:])
        self.expect_error("t_s does not increase")

    def test_empty_ticks(self):
        open(self.ticks, "w").close()
        self.expect_error("empty file")

    def test_bad_json(self):
        with open(os.path.join(self.folder, "run.json"), "w") as f:
            f.write("{ not json")
        self.expect_error("run.json", "not valid JSON")

    def test_missing_key(self):
        synth.make_run(self.folder, profile=synth.DS_NOCPG, run_overrides={"fell": None})
        self.expect_error("run.json", "missing key 'fell'")

    def test_bad_bool(self):
        synth.make_run(self.folder, profile=synth.DS_NOCPG, run_overrides={"fell": "maybe"})
        self.expect_error("run.json", "'fell'", "not a boolean")

    def test_push_too_early(self):
        synth.make_run(self.folder, profile=synth.DS_NOCPG, push_start=0.2)
        self.expect_error("before the push")

    def test_old_output_not_clobbered_on_error(self):
        out = os.path.join(self.folder, "metrics.json")
        self.assertEqual(run_cli(self.folder).returncode, 0)
        with open(out) as f:
            before = f.read()
        open(self.ticks, "w").close()
        self.assertEqual(run_cli(self.folder).returncode, 2)
        with open(out) as f:
            self.assertEqual(f.read(), before)


if __name__ == "__main__":
    unittest.main(verbosity=1)
