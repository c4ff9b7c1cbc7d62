#!/usr/bin/python3
"""sil/analysis/nao_sil/report/ (report.py, claims.py, strips.py): claim logic on synthetic paper
runs, extra-run table, bad input,
and the `make sil-report CLAIMS=1` wiring.

usage: test_report.py [RENDER_BIN]   (with RENDER_BIN one full run renders the strips)
"""

import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

import synth  # noqa: E402
from nao_sil.report import claims, runs, strips  # noqa: E402

REPORT = os.path.join(ROOT, "sil", "analysis", "sil-report")
BOX = os.path.join(HERE, "box.xml")
RENDER = None


def run_report(sil_dir, *extra):
    """The report without figures unless "--plots" is among extra (figures cost ~2 s)."""
    extra = list(extra)
    if "--plots" in extra:
        extra.remove("--plots")
    elif "--no-render" in extra:
        extra[extra.index("--no-render")] = "--no-plots"
    return subprocess.run([sys.executable, REPORT, "--sil-dir", sil_dir] + list(extra),
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          universal_newlines=True)


def claims_table(md):
    """{claim text: 'yes'|'NO'} from the report's claims table."""
    out = {}
    sec = md.split("## Claims", 1)[1].split("\n## ", 1)[0]
    for line in sec.splitlines():
        if line.startswith("| ") and "**" in line:
            cells = [c.strip() for c in line.strip("|").split("|")]
            out[cells[0]] = cells[1].strip("*")
    return out


class Claims(synth.PaperSetCase):
    PAPER_SET = False  # each test writes its own

    def read_md(self):
        with open(os.path.join(self.sil, "report.md")) as f:
            return f.read()

    def test_claims_hold(self):
        synth.paper_set(self.sil)
        r = run_report(self.sil, "--no-render", "--plots", "--claims")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        c = claims_table(self.read_md())
        self.assertEqual(len(c), 8)   # calibration 2 + ds 3 + ss 3
        self.assertEqual(set(c.values()), {"yes"})
        md = self.read_md()
        # the numbers behind the claims: synth.DS_* backward swings and settle times
        # the size of the swing, as the sweep's summary gives it (issue 25)
        self.assertIn("backward swing 0.0300 rad with CPG vs 0.1300 rad without", md)
        self.assertIn("0.85 s with CPG vs 1.75 s without", md)
        self.assertIn("right foot down at 6.10 s", md)
        self.assertIn("- Without the CPG: leaned 0.100 rad with the push (at 3.00 s), swung back "
                      "0.130 rad against it (at 3.50 s), settled 1.75 s after the push.", md)
        for f in ("ds_push_x_overlay.png", "ss_left_push_y_overlay.png",
                  "ds_push_x_cpg_panels.png", "ss_left_push_y_nocpg_panels.png"):
            self.assertTrue(os.path.isfile(os.path.join(self.sil, "figures", f)), f)
            self.assertIn("figures/" + f, md)
        self.assertIn("None present.", md)   # no extra runs
        import json
        with open(os.path.join(self.sil, "claims.json")) as f:
            cj = json.load(f)["claims"]
        self.assertEqual([c["holds"] for c in cj], [True] * 8)

    def test_backward_swing_claim_fails(self):
        synth.paper_set(self.sil, ds_cpg_profile=synth.DS_CPG_BAD)
        r = run_report(self.sil, "--no-render", "--claims")
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("CLAIMS=1", r.stderr)
        c = claims_table(self.read_md())
        self.assertEqual(c["double support: with the CPG the backward swing is at most half of "
                           "that without"], "NO")
        self.assertEqual(c["double support: the robot stays up in both runs"], "yes")
        self.assertIn("0.0800 rad with CPG vs 0.1300 rad without (ratio 0.62", self.read_md())
        self.assertIn("| backward swing (rad) | 0.1300 at 3.50 s | 0.0800 at 3.60 s |", self.read_md())
        # without --claims the same inputs are a successful report
        self.assertEqual(run_report(self.sil, "--no-render").returncode, 0)

    def test_backward_swing_claim_is_not_vacuous(self):
        # both fall forward: no swing back in either run, so nothing was halved
        synth.paper_set(self.sil)
        fwd = [(3.0, 0.1), (3.5, 0.8)]
        synth.make_run(os.path.join(self.sil, "ds_push_x_nocpg"), profile=fwd, fell=True,
                       fell_time=3.6)
        synth.make_run(os.path.join(self.sil, "ds_push_x_cpg"), profile=fwd, cpg=True,
                       fell=True, fell_time=3.6)
        self.assertEqual(run_report(self.sil, "--no-render", "--claims").returncode, 1)
        md = self.read_md()
        c = claims_table(md)
        self.assertEqual(c["double support: with the CPG the backward swing is at most half of "
                           "that without"], "NO")
        self.assertIn("backward swing 0.0000 rad with CPG vs 0.0000 rad without (ratio n/a, "
                      "limit 0.5); the baseline never swung back", md)

    def test_single_support_touchdown_claim_fails(self):
        synth.paper_set(self.sil, ss_cpg_touchdown=True)
        r = run_report(self.sil, "--no-render", "--claims")
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        c = claims_table(self.read_md())
        self.assertEqual(c["single support: with the CPG the right foot never touches down"], "NO")
        self.assertEqual(c["single support: with the CPG the robot stays up"], "yes")

    def test_fall_fails_stay_up_and_settle(self):
        synth.paper_set(self.sil)
        synth.make_run(os.path.join(self.sil, "ds_push_x_nocpg"), profile=synth.DS_NOCPG,
                       fell=True, fell_time=4.4)
        r = run_report(self.sil, "--no-render", "--claims")
        self.assertEqual(r.returncode, 1)
        c = claims_table(self.read_md())
        self.assertEqual(c["double support: the robot stays up in both runs"], "NO")
        # a baseline that never settles (it fell) loses to any CPG run that settles
        self.assertEqual(c["double support: with the CPG the body angle settles sooner"], "yes")

    def test_extra_runs_table_and_worse_claim(self):
        synth.paper_set(self.sil)
        ex = os.path.join(self.sil, "extra")
        synth.make_run(os.path.join(ex, "ds_push_x_10n_nocpg"), profile=synth.DS_NOCPG,
                       force=10.0, name="ds_push_x_10n")
        synth.make_run(os.path.join(ex, "ds_push_x_10n_cpg"), profile=synth.DS_CPG,
                       force=10.0, cpg=True, name="ds_push_x_10n")
        synth.make_run(os.path.join(ex, "ds_push_y_nocpg"), axis="y", profile=synth.DS_NOCPG,
                       name="ds_push_y")
        synth.make_run(os.path.join(ex, "ds_push_y_cpg"), axis="y", profile=synth.DS_CPG,
                       cpg=True, fell=True, fell_time=4.0, name="ds_push_y")
        r = run_report(self.sil, "--no-render", "--claims")
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        md = self.read_md()
        extra = md.split("## Extra runs", 1)[1].split("\n## ", 1)[0]
        rows = [l for l in extra.splitlines() if l.startswith("| ds_push")]
        self.assertEqual(len(rows), 2)
        self.assertTrue(rows[0].startswith("| ds_push_x_10n ") and rows[0].endswith("| no |"))
        self.assertTrue(rows[1].startswith("| ds_push_y ") and rows[1].endswith("| **yes** |"))
        self.assertIn("fell at 4.00 s", rows[1])
        c = claims_table(md)
        self.assertEqual(len(c), 10)  # calibration 2 + ds 3 + ss 3 + the two "other pushes" claims
        self.assertTrue(any(k.startswith("other pushes") and v == "NO" for k, v in c.items()))
        self.assertIn("1 of 2 extra pairs worse", md)

    def test_worse_motion(self):
        """Same outcome: a swing or settle beyond the tolerances is worse; a different
        outcome, a fall, or a difference within the tolerances is not."""
        def m(swing, settle, fell=False, td=False):
            return {"backward_swing_mag_rad": swing, "settle_time_s": settle, "fell": fell,
                    "swing_foot_touchdown": td}
        w = claims.worse_motion
        self.assertEqual(w(m(0.010, 0.26), m(0.032, 1.58)), "swing 0.032 > 0.010 rad, settle 1.58 > 0.26 s")
        self.assertEqual(w(m(0.072, 0.80), m(0.076, 0.89)), "")          # within 0.005 rad, 0.10 s
        self.assertIn("settle", w(m(0.05, 0.80), m(0.05, None)))          # never settles
        self.assertEqual(w(m(0.05, None), m(0.05, 3.0)), "")              # baseline never settles
        self.assertEqual(w(m(0.10, 1.01, td=True), m(0.02, 1.53)), "")    # the CPG prevented a touchdown
        self.assertEqual(w(m(0.0, None, fell=True), m(0.3, 2.0)), "")     # different outcome
        self.assertIn("swing", w(m(0.02, 0.9, td=True), m(0.04, 0.9, td=True)))  # both touched down

    def test_experiment_key(self):
        k = runs.experiment_key
        self.assertEqual(k("ds_push_x_cpg", None), "ds_push_x")
        self.assertEqual(k("ds_push_x_nocpg", None), "ds_push_x")
        self.assertEqual(k("ds_push_x_no_cpg", None), "ds_push_x")
        self.assertEqual(k("whatever", "ss_left_push_y"), "ss_left_push_y")
        self.assertEqual(k("ds_push_x_10n_nocpg"), "ds_push_x_10n")
        self.assertEqual(k("x", "ss_left_push_y_without_cpg"), "ss_left_push_y")

    def test_strip_times(self):
        base = {"t_end_s": 12.0, "push_start_s": 5.0, "push_end_s": 5.25, "fell": False,
                "fell_time_s": None, "settle_time_s": 1.75, "forward_lean_time_s": 5.3,
                "backward_swing_time_s": 5.9, "swing_foot_touchdown": False,
                "swing_foot_touchdown_time_s": None}
        t = strips.strip_times(base)
        self.assertEqual(t[0], 5.0)
        self.assertIn(5.3, t)
        self.assertIn(5.9, t)
        self.assertEqual(t[-1], 5.25 + 1.75 + 1.0)
        self.assertEqual(len(t), 5)
        self.assertEqual(t, sorted(t))
        fall = dict(base, fell=True, fell_time_s=5.6, settle_time_s=None)
        t = strips.strip_times(fall)
        self.assertEqual(t, [5.0, 5.3, 5.6, 5.85, 6.1])
        # each tile names its event; gap fillers say only whether the push is on
        ev = strips.strip_events(base)
        self.assertEqual([t for t, _ in ev], strips.strip_times(base))
        names = dict(ev)
        self.assertEqual(names[5.0], "push start")
        self.assertEqual(names[5.3], "peak lean")
        self.assertEqual(names[5.9], "swing back")
        self.assertEqual(names[8.0], "settled + 1 s")
        for e in (ev, strips.strip_events(dict(base, settle_time_s=None))):
            for _, name in e:
                self.assertIn(name, strips.STRIP_EVENT_NAMES + ("",))
        self.assertEqual(dict(strips.strip_events(fall)),
                         {5.0: "push start", 5.3: "falling", 5.6: "fall", 5.85: "on the floor",
                          6.1: "fall + 0.5 s"})
        td = dict(base, swing_foot_touchdown=True, swing_foot_touchdown_time_s=6.5)
        self.assertEqual(dict(strips.strip_events(td))[6.5], "touchdown")

    def test_worse(self):
        up = {"fell": False, "swing_foot_touchdown": False}
        down = {"fell": False, "swing_foot_touchdown": True}
        fell = {"fell": True, "swing_foot_touchdown": False}
        self.assertFalse(claims.worse(up, up))
        self.assertTrue(claims.worse(up, fell))
        self.assertTrue(claims.worse(up, down))
        self.assertFalse(claims.worse(fell, fell))
        self.assertFalse(claims.worse(down, up))


class Plots(unittest.TestCase):
    def test_until_fall_and_identical(self):
        import numpy as np
        plots = strips.plots()
        t = np.arange(0.0, 1.0, 0.01)
        up = {"fell": False, "fell_time_s": None}
        down = {"fell": True, "fell_time_s": 0.5}
        self.assertEqual(plots.until_fall(t, up), t.size)
        self.assertEqual(plots.until_fall(t, down), 51)          # up to and including 0.50 s
        a = {"t_s": t, "cpg_x": np.zeros_like(t)}
        b = {"t_s": t.copy(), "cpg_x": np.zeros_like(t)}
        self.assertTrue(plots.runs_identical({False: (a, up), True: (b, up)}, ["t_s", "cpg_x"]))
        b["cpg_x"][40] = 1e-7
        self.assertFalse(plots.runs_identical({False: (a, up), True: (b, up)}, ["t_s", "cpg_x"]))
        self.assertFalse(plots.runs_identical({False: (a, up), True: (a, down)}, ["t_s"]))


class BadInput(synth.PaperSetCase):

    def expect_fail(self, *needles):
        r = run_report(self.sil, "--no-render")
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        for n in needles:
            self.assertIn(n, r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.sil, "report.md")))
        self.assertFalse(os.path.exists(os.path.join(self.sil, "figures")))

    def test_missing_paper_run(self):
        import shutil
        shutil.rmtree(os.path.join(self.sil, "ss_left_push_y_cpg"))
        self.expect_fail("ss_left_push_y with the CPG is missing")

    def test_no_runs_at_all(self):
        self.sil = os.path.join(self.tmp.name, "empty")
        os.makedirs(self.sil)
        self.expect_fail("missing", "no run folders")

    def test_corrupt_ticks(self):
        p = os.path.join(self.sil, "ds_push_x_cpg", "ticks.csv")
        with open(p) as f:
            text = f.read()
        with open(p, "w") as f:
            f.write(text[: len(text) // 2])  # cut mid-row
        self.expect_fail("ds_push_x_cpg/ticks.csv:")

    def test_missing_run_json(self):
        os.remove(os.path.join(self.sil, "ds_push_x_nocpg", "run.json"))
        self.expect_fail("ds_push_x_nocpg/run.json: missing")

    def test_lockstep_fault(self):
        synth.make_run(os.path.join(self.sil, "ds_push_x_cpg"), profile=synth.DS_CPG, cpg=True,
                       ticks_missed=3)
        self.expect_fail("lockstep fault", "ticks_missed = 3")

    def test_duplicate_run(self):
        synth.make_run(os.path.join(self.sil, "ds_push_x_with_cpg"), profile=synth.DS_CPG,
                       cpg=True, name="ds_push_x")
        self.expect_fail("both are experiment 'ds_push_x' with the CPG")

    def test_failed_run(self):
        synth.make_run(os.path.join(self.sil, "ss_left_push_y_cpg"), axis="y", support="left",
                       cpg=True, push_start=5.0, push_dur=0.5, force=7.0, t_end=9.0,
                       profile=synth.SS_CPG, run_overrides={"ok": False, "error": "timeout"})
        self.expect_fail("ss_left_push_y_cpg", "the run failed: timeout")

    def test_other_top_level_folders_ignored(self):
        synth.make_run(os.path.join(self.sil, "bench"), profile=synth.DS_CPG, cpg=True,
                       name="ds_push_x_cpg")
        os.makedirs(os.path.join(self.sil, "obj"))
        r = run_report(self.sil, "--no-render")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(self.sil, "report.md")) as f:
            self.assertIn("not paper runs, not included: `bench`", f.read())

    def test_missing_model_when_rendering(self):
        r = run_report(self.sil, "--model", os.path.join(self.tmp.name, "nope.xml"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("nope.xml: missing", r.stderr)


@unittest.skipIf(len(sys.argv) < 2, "no render program given")
class WithRendering(unittest.TestCase):
    def test_every_caption_fits(self):
        """Every event a tile can be named by fits its STRIP_W frame at the widest time
        ("(5) 10.00 s NAME"): the renderer refuses a caption it would cut (issue 25: "(4) 7.21
        s peak lean agai")."""
        with tempfile.TemporaryDirectory() as tmp:
            run = synth.make_run(os.path.join(tmp, "run"), profile=[(3.0, 0.1)])
            for name in strips.STRIP_EVENT_NAMES:
                r = subprocess.run([RENDER, "--model", BOX, "--qpos", os.path.join(run, "qpos.csv"),
                                    "--times", "1", "--labels", "(5) 10.00 s " + name,
                                    "--width", str(strips.STRIP_W), "--height", "120",
                                    "--out", os.path.join(tmp, "s.png")],
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                   universal_newlines=True)
                self.assertEqual(r.returncode, 0, "%r: %s" % (name, r.stderr))

    def test_make_sil_report_claims(self):
        """`make sil-report` renders strips; CLAIMS=1 turns a failed claim into failure."""
        with tempfile.TemporaryDirectory() as tmp:
            sil = os.path.join(tmp, "sil")
            synth.paper_set(sil, smooth=True)
            cmd = ["make", "-s", "--no-print-directory", "-C", ROOT, "sil-report",
                   "SIL_REPORT_DIR=" + sil, "SIL_REPORT_MODEL=" + BOX]
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               universal_newlines=True)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            figs = os.listdir(os.path.join(sil, "figures"))
            for f in ("ds_push_x_snapshots.png", "ss_left_push_y_snapshots.png"):
                self.assertIn(f, figs)
            # the strips live on in the snapshots figures only; every figure written is linked
            self.assertFalse([f for f in figs if f.endswith("_strip.png")])
            self.assertFalse([f for f in figs if ".raw" in f or ".tmp" in f])
            with open(os.path.join(sil, "report.md")) as f:
                md = f.read()
            self.assertEqual([f for f in figs if "(figures/%s)" % f not in md], [])
            self.assertIn("8 of 8 claims hold", r.stdout)
            cmd.append("SIL_REPORT_FLAGS=--no-plots")
            r = subprocess.run(cmd + ["CLAIMS=1"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, universal_newlines=True)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            synth.make_run(os.path.join(sil, "ss_left_push_y_cpg"), axis="y", support="left",
                           cpg=True, push_start=5.0, push_dur=0.5, force=7.0, t_end=9.0,
                           profile=synth.SS_CPG, fell=True, fell_time=6.0)
            r = subprocess.run(cmd + ["CLAIMS=1"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, universal_newlines=True)
            self.assertNotEqual(r.returncode, 0, r.stdout + r.stderr)
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               universal_newlines=True)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)


if __name__ == "__main__":
    if len(sys.argv) > 1:
        RENDER = sys.argv[1]
    unittest.main(argv=sys.argv[:1], verbosity=1)
