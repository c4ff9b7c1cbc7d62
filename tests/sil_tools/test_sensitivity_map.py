#!/usr/bin/python3
"""sil/analysis/nao_sil/tools/sensitivity_map.py: the window where the single-support claim holds (baseline
foot down without a fall, CPG run up), read from a results.csv written here with known
outcomes; a file that is not such a results.csv is refused with exit 2.

usage: test_sensitivity_map.py
"""
import csv
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from nao_sil.tools import sensitivity_map  # noqa: E402

TOOL = os.path.join(ROOT, "sil", "analysis", "sensitivity-map")
AXES = list(sensitivity_map.AXES)


def write(path, outcomes):
    """outcomes: {(k, c, i, d): (baseline letters, cpg letters)} over 6, 6.5, 7, 7.5 N."""
    forces = (6.0, 6.5, 7.0, 7.5)
    names = {"u": "up", "T": "touchdown", "F": "fell"}
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=AXES + ["push.magnitude_n", "controller", "outcome"])
        w.writeheader()
        for key, (no, yes) in outcomes.items():
            for ctl, letters in (("nocpg", no), ("cpg", yes)):
                for force, letter in zip(forces, letters):
                    row = dict(zip(AXES, key))
                    row.update({"push.magnitude_n": force, "controller": ctl, "outcome": names[letter]})
                    w.writerow(row)


class Window(unittest.TestCase):
    def test_window_and_table(self):
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "results.csv")
            write(p, {(1, 1, 1, 1): ("uTTF", "uuuT"),   # holds at 6.5 and 7 N
                      (2, 1, 1, 1): ("uuuT", "uuuu"),   # holds at 7.5 N only
                      (1, 2, 0, 0): ("uTFF", "uTFF")})  # never
            grid = sensitivity_map.load(p)
            forces = [6.0, 6.5, 7.0, 7.5]
            self.assertEqual(sensitivity_map.window(grid[(1.0, 1.0, 1.0, 1.0)], forces), [6.5, 7.0])
            self.assertEqual(sensitivity_map.window(grid[(2.0, 1.0, 1.0, 1.0)], forces), [7.5])
            self.assertEqual(sensitivity_map.window(grid[(1.0, 2.0, 0.0, 0.0)], forces), [])
            table = sensitivity_map.table(grid)
            self.assertIn("| k x1, c x1, P I D | `uTTF` | `uuuT` | 6.5-7 N (2) | **holds** |", table)
            self.assertIn("| k x2, c x1, P I D | `uuuT` | `uuuu` | 7.5-7.5 N (1) | no |", table)
            self.assertIn("| k x1, c x2, P only | `uTFF` | `uTFF` | none | no |", table)

    def test_bad_file(self):
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "other.csv")
            with open(p, "w") as f:
                f.write("a,b\n1,2\n")
            r = subprocess.run([sys.executable, TOOL, p], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               universal_newlines=True)
            self.assertEqual(r.returncode, 2)
            self.assertEqual(len(r.stderr.strip().splitlines()), 1)
            self.assertIn("not a results.csv of ss_sensitivity.sweep", r.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=1)
