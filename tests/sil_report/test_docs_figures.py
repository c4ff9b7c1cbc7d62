#!/usr/bin/python3
"""sil/analysis/nao_sil/report/docs_figures.py (make sil-docs-figures): a committed figure that the new one
matches within the rendering tolerance is kept byte for byte; a real change is written.

The "rendering noise" case is the measured one: a fresh build's snapshot strip differs from
the committed one of another machine at silhouette and shadow edges, in under 1 % of the
pixels and by at most a third of full scale (docs_figures.py's docstring).
"""

import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
TOOL = os.path.join(ROOT, "sil", "analysis", "docs-figures")

import numpy as np  # noqa: E402
import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402


def strip(seed=0):
    """A strip-like picture: a dark background, a white body and a caption band."""
    rng = np.random.default_rng(seed)
    img = np.zeros((120, 200, 3))
    img[:, :, 1] = 0.3
    img[30:110, 80:120, :] = 0.95
    img[0:14, :, :] = 0.15
    img[3:11, 10:150, :] = rng.random((8, 140, 1)) > 0.5   # "text"
    return img


def run(*args):
    return subprocess.run([sys.executable, TOOL] + list(args), stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, universal_newlines=True)


class DocsFigures(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.d = self.tmp.name
        self.old = os.path.join(self.d, "docs_strip.png")
        mpimg.imsave(self.old, strip())
        with open(self.old, "rb") as f:
            self.old_bytes = f.read()

    def tearDown(self):
        self.tmp.cleanup()

    def new(self, img):
        p = os.path.join(self.d, "build_strip.png")
        mpimg.imsave(p, np.clip(img, 0, 1))
        return p

    def kept(self):
        with open(self.old, "rb") as f:
            return f.read() == self.old_bytes

    def test_edge_noise_is_kept(self):
        img = strip()
        # 0.5 % of the pixels, along the body's edges, off by up to a third of full scale
        ys = np.arange(30, 110)
        img[ys, 79, :] += 0.33 * (ys % 2)[:, None]
        img[ys[::3], 120, :] -= 0.2
        r = run(self.new(img) + "=" + self.old)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("kept", r.stdout)
        self.assertTrue(self.kept(), "a figure within the tolerance was rewritten")

    def test_changed_caption_is_written(self):
        img = strip()
        img[3:11, 10:150, :] = strip(seed=1)[3:11, 10:150, :]   # other text, same size
        r = run(self.new(img) + "=" + self.old)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("wrote", r.stdout)
        self.assertFalse(self.kept())

    def test_moved_body_is_written(self):
        img = strip()
        img[30:110, 80:84, :] = 0.0      # the body two... four pixels to the right
        img[30:110, 120:124, :] = 0.95
        r = run(self.new(img) + "=" + self.old)
        self.assertIn("wrote", r.stdout)
        self.assertFalse(self.kept())

    def test_widespread_small_change_is_written(self):
        img = strip() + 0.02          # every pixel a little brighter: not edge noise
        r = run(self.new(img) + "=" + self.old)
        self.assertIn("wrote", r.stdout)
        self.assertFalse(self.kept())

    def test_other_size_is_written(self):
        r = run(self.new(strip()[:, :190, :]) + "=" + self.old)
        self.assertIn("wrote", r.stdout)
        self.assertFalse(self.kept())

    def test_same_bytes_unchanged_and_missing(self):
        p = os.path.join(self.d, "copy.png")
        with open(p, "wb") as f:
            f.write(self.old_bytes)
        r = run(p + "=" + self.old)
        self.assertIn("unchanged", r.stdout)
        fresh = os.path.join(self.d, "fresh.png")
        r = run(p + "=" + fresh, "--optional", os.path.join(self.d, "none.png") + "=" + fresh + "2")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.isfile(fresh) and not os.path.exists(fresh + "2"))
        r = run(os.path.join(self.d, "none.png") + "=" + fresh)
        self.assertEqual(r.returncode, 2)
        self.assertIn("no ", r.stderr)


if __name__ == "__main__":
    unittest.main(verbosity=1)
