#!/usr/bin/python3
"""sil/analysis/nao_sil/report/video.py's captions and frame list, and the report's video links, on
synthetic runs with known answers (tests/sil_report/synth.py). The rendering itself is
tested on a real run by tests/sil/inspect.sh."""

import os
import sys
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

import synth  # noqa: E402
from nao_sil.report import metrics, tables, video  # noqa: E402
from nao_sil import layout, runfolder  # noqa: E402


def load(d):
    ticks, m = metrics.load_dir(d)
    return ticks, m, runfolder.read_run_json(layout.in_run(d, layout.RUN_JSON))


class Events(synth.PaperSetCase):

    def test_single_support_without_cpg(self):
        ticks, m, run = load(os.path.join(self.sil, "ss_left_push_y_nocpg"))
        ev = video.events(ticks, m, run)
        # synth: posture phase 3 throughout, a 7 N +y push 5.00-5.50 s, right foot down 6.10 s
        self.assertEqual(ev, [(0.0, "lifting the right foot"),
                              (5.0, "PUSH (0, 7, 0) N"),
                              (5.5, "push ends"),
                              (6.1, "RIGHT FOOT TOUCHES DOWN")])

    def test_cpg_pulse_phases_only_with_the_cpg(self):
        d = os.path.join(self.sil, "ds_push_x_cpg")
        path = os.path.join(d, "ticks.csv")
        with open(path) as f:
            lines = f.read().splitlines()
        head = lines[0].split(",")
        ix = head.index("pulse_phase_x")
        for k in range(1, len(lines)):  # pulse 3.10-3.50 s, return to 3.90 s
            cells = lines[k].split(",")
            t = float(cells[0])
            cells[ix] = "1" if 3.1 <= t + 1e-9 < 3.5 else "2" if 3.5 <= t + 1e-9 < 3.9 else "0"
            lines[k] = ",".join(cells)
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        ticks, m, run = load(d)
        ev = [e for e in video.events(ticks, m, run) if e[1].startswith("CPG")]
        self.assertEqual([(round(t, 2), s) for t, s in ev],
                         [(3.1, "CPG x: pulse"), (3.5, "CPG x: return"), (3.9, "CPG x: rest")])
        m["cpg"] = False
        self.assertFalse([e for e in video.events(ticks, m, run) if e[1].startswith("CPG")])

    def test_frame_list(self):
        ticks, m, run = load(os.path.join(self.sil, "ds_push_x_nocpg"))
        lines = video.frame_list(ticks, m, run, "title\nline 2", 2.9, 3.5, 25)
        self.assertEqual(len(lines), 15)  # round(0.6 s * 25)
        rows = [ln.split("\t") for ln in lines]
        self.assertTrue(all(len(r) == 7 for r in rows))
        self.assertEqual([float(r[0]) for r in rows[:3]], [2.9, 2.94, 2.98])
        # the push (15 N along x, 3.00 - 3.25 s) is the force of the frame's tick
        for r in rows:
            t, fx = float(r[0]), float(r[1])
            self.assertEqual(fx, 15.0 if 3.0 <= t < 3.25 else 0.0, r[0])
        self.assertEqual(rows[0][4], "title\\nline 2")
        self.assertEqual(rows[0][5], "t = 2.90 s")
        self.assertNotIn("PUSH", rows[0][6])
        self.assertIn(">  3.00 s  PUSH (15, 0, 0) N", rows[5][6].replace("\\n", "\n"))


class Links(unittest.TestCase):
    def test_links_fresh_stale_missing(self):
        with tempfile.TemporaryDirectory() as tmp:
            sil = os.path.join(tmp, "sil")
            synth.paper_set(sil)
            pair = {c: ("ds_push_x_%s" % ("cpg" if c else "nocpg"),
                        os.path.join(sil, "ds_push_x_%s" % ("cpg" if c else "nocpg"))) + (None, None)
                    for c in (False, True)}
            self.assertEqual(tables.video_links(sil, "ds_push_x", pair), [])
            vd = os.path.join(sil, "videos")
            os.makedirs(vd)
            for n in ("ds_push_x_side_by_side", "ds_push_x_nocpg", "ds_push_x_cpg"):
                open(os.path.join(vd, n + ".mp4"), "w").close()
            # the CPG run is newer than its video (and than the side-by-side one)
            later = time.time() + 10
            os.utime(os.path.join(sil, "ds_push_x_cpg", "ticks.csv"), (later, later))
            line = tables.video_links(sil, "ds_push_x", pair)[0]
            self.assertIn("[without CPG](videos/ds_push_x_nocpg.mp4)", line)
            self.assertNotIn("](videos/ds_push_x_cpg.mp4)", line)
            self.assertNotIn("](videos/ds_push_x_side_by_side.mp4)", line)
            self.assertIn("not linked: `videos/ds_push_x_side_by_side.mp4`, `videos/ds_push_x_cpg.mp4`", line)
            # make sil links the videos it is making (--videos-made), whatever is on disk now,
            # and the line is then the one a finished set of fresh videos gives
            os.remove(os.path.join(vd, "ds_push_x_cpg.mp4"))
            made = frozenset(("ds_push_x_side_by_side.mp4", "ds_push_x_cpg.mp4"))
            line = tables.video_links(sil, "ds_push_x", pair, made)[0]
            self.assertNotIn("not linked", line)
            fresh = time.time() + 20
            for n in ("ds_push_x_side_by_side", "ds_push_x_nocpg", "ds_push_x_cpg"):
                open(os.path.join(vd, n + ".mp4"), "w").close()
                os.utime(os.path.join(vd, n + ".mp4"), (fresh, fresh))
            self.assertEqual(tables.video_links(sil, "ds_push_x", pair), [line, ""])


if __name__ == "__main__":
    unittest.main()
