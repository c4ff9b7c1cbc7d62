#!/usr/bin/python3
"""sil/analysis/view/render.c: headless (OSMesa) rendering smoke test and its input errors.

usage: test_render.py RENDER_BIN

Renders tests/sil_report/box.xml (a free body, nq = 7): the keyframe, and a strip from a
synthetic qpos.csv in which the body tilts forward; checks the PNG (signature, size,
CRCs, zlib stream) decodes to the expected image, that the robot is visible, and that the
tilt moves the top of the body toward +x, to the image's right, in the side view.
"""

import os
import struct
import subprocess
import sys
import tempfile
import unittest
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import synth  # noqa: E402

BOX = os.path.join(HERE, "box.xml")
RENDER = None


def read_png(path):
    """Decode an 8-bit RGB, non-interlaced PNG with filter 0 rows (what render writes),
    checking every chunk CRC; returns (width, height, rows of bytes)."""
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "bad signature"
    pos, idat, w = 8, b"", None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        typ = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]
        (crc,) = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])
        assert zlib.crc32(typ + body) & 0xFFFFFFFF == crc, "bad CRC in %r" % typ
        if typ == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert (depth, ctype, interlace) == (8, 2, 0)
        elif typ == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)  # also checks the Adler-32
    stride = 3 * w + 1
    assert len(raw) == stride * h
    rows = [raw[r * stride + 1:(r + 1) * stride] for r in range(h)]
    assert all(raw[r * stride] == 0 for r in range(h))
    return w, h, rows


def run(*args):
    return subprocess.run([RENDER] + list(args), stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, universal_newlines=True)


def body_columns(rows, x0, x1, y0, y1):
    """Mean column of near-white pixels (the box body) in a window."""
    xs = []
    for y in range(y0, y1):
        row = rows[y]
        for x in range(x0, x1):
            r, g, b = row[3 * x], row[3 * x + 1], row[3 * x + 2]
            if r > 200 and g > 200 and b > 200:
                xs.append(x)
    return sum(xs) / len(xs) if xs else None


class Render(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.d = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_keyframe(self):
        out = os.path.join(self.d, "k.png")
        r = run("--model", BOX, "--key", "stance", "--width", "200", "--height", "260",
                "--out", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        w, h, rows = read_png(out)
        self.assertEqual((w, h), (200, 260))
        # the white body is in the middle of the frame, not blank, not off-centre
        x = body_columns(rows, 0, w, 40, 200)
        self.assertIsNotNone(x)
        self.assertAlmostEqual(x, w / 2, delta=10)
        self.assertFalse(os.path.exists(out + ".tmp"))

    def test_views_and_bounding_box(self):
        out = os.path.join(self.d, "v.png")
        r = run("--model", BOX, "--key", "stance", "--views", "90,180", "--info", "1",
                "--width", "100", "--height", "120", "--out", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        w, h, _ = read_png(out)
        self.assertEqual((w, h), (2 * 100 + 4, 120))
        # box.xml by hand: box +-0.04/+-0.06, head sphere r 0.05 at z 0.48, leg capsules
        # r 0.02 at y +-0.03 from z 0.27 down to 0.01
        line = r.stdout.splitlines()[0]
        self.assertIn("x -0.0500 .. 0.0500 (0.1000)", line)
        self.assertIn("y -0.0600 .. 0.0600 (0.1200)", line)
        self.assertIn("z -0.0100 .. 0.5300 (0.5400)", line)

    def test_strip_shows_the_tilt(self):
        folder = synth.make_run(os.path.join(self.d, "run"), profile=[(3.0, 0.4)])
        out = os.path.join(self.d, "s.png")
        r = run("--model", BOX, "--qpos", os.path.join(folder, "qpos.csv"),
                "--times", "2.0,4.0", "--width", "200", "--height", "260",
                "--azimuth", "90", "--elevation", "0", "--distance", "1.0", "--out", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        w, h, rows = read_png(out)
        self.assertEqual((w, h), (2 * 200 + 4, 260))
        upright = body_columns(rows, 0, 200, 40, 130)
        tilted = body_columns(rows, 204, 404, 40, 130)
        self.assertIsNotNone(upright)
        self.assertIsNotNone(tilted)
        # the upper body of a +0.4 rad pitch (torso z toward +x) sits right of upright
        self.assertGreater(tilted - 204, upright + 10)

    def test_push_arrow_only_while_pushing(self):
        folder = synth.make_run(os.path.join(self.d, "run"), profile=[])
        out = os.path.join(self.d, "a.png")
        r = run("--model", BOX, "--qpos", os.path.join(folder, "qpos.csv"),
                "--times", "2.0,3.1", "--push-site", "torso_com", "--push", "3.0,3.25,15,0,0",
                "--width", "200", "--height", "260", "--out", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        w, h, rows = read_png(out)

        def red(x0, x1):
            n = 0
            for row in rows:
                for x in range(x0, x1):
                    if row[3 * x] > 150 and row[3 * x + 1] < 60 and row[3 * x + 2] < 60:
                        n += 1
            return n
        self.assertEqual(red(0, 200), 0)          # t = 2.0 s: no push
        self.assertGreater(red(204, 404), 100)    # t = 3.1 s: the arrow
        self.expect_error("no site named 'hand'", "--model", BOX, "--qpos",
                          os.path.join(folder, "qpos.csv"), "--times", "3.1",
                          "--push-site", "hand", "--push", "3,3.25,15,0,0")

    def expect_error(self, needle, *args):
        out = os.path.join(self.d, "e.png")
        r = run(*(list(args) + ["--out", out]))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(needle, r.stderr)
        self.assertFalse(os.path.exists(out))

    def test_errors(self):
        folder = synth.make_run(os.path.join(self.d, "run"), profile=[(3.0, 0.1)])
        q = os.path.join(folder, "qpos.csv")
        self.expect_error("cannot load model", "--model", os.path.join(self.d, "no.xml"),
                          "--key", "stance")
        self.expect_error("no keyframe named 'sit'", "--model", BOX, "--key", "sit")
        self.expect_error("outside the log", "--model", BOX, "--qpos", q, "--times", "99")
        self.expect_error("give exactly one of", "--model", BOX)
        bad = os.path.join(self.d, "bad.csv")
        with open(bad, "w") as f:
            f.write("t_s,a,b\n0,1,2\n")
        self.expect_error("the model needs 1 + nq = 8", "--model", BOX, "--qpos", bad,
                          "--times", "0")
        with open(bad, "w") as f:
            f.write("t_s,q0,q1,q2,q3,q4,q5,q6\n0,0,0,0.25,1,0,0,0\n0.01,0,0,x,1,0,0,0\n")
        self.expect_error("line 3, column 4", "--model", BOX, "--qpos", bad, "--times", "0")
        # a caption wider than its frame would be cut: refused, naming it
        self.expect_error("label '(4) 7.21 s peak lean against push' is", "--model", BOX,
                          "--qpos", q, "--times", "1", "--labels",
                          "(4) 7.21 s peak lean against push", "--width", "240",
                          "--height", "120")

    def test_batch_same_bytes_as_single(self):
        """--batch (one GL context for every line) writes, per line, exactly the PNG that
        the same options give alone; a line with another frame size is an error naming
        FILE:LINE, after the lines before it were written."""
        folder = synth.make_run(os.path.join(self.d, "run"), profile=[(3.0, 0.4)])
        q = os.path.join(folder, "qpos.csv")
        lines = [["--model", BOX, "--qpos", q, "--times", "2.0,4.0", "--labels", "a;b",
                  "--width", "120", "--height", "160", "--push-site", "torso_com",
                  "--push", "3.9,4.1,15,0,0"],
                 ["--model", BOX, "--key", "stance", "--views", "90,180",
                  "--width", "120", "--height", "160", "--azimuth", "180"],
                 ["--model", BOX, "--qpos", q, "--times", "3.5", "--width", "120",
                  "--height", "160", "--distance", "0.8", "--lookat", "0.1,0,0.3"]]
        batch = os.path.join(self.d, "batch.tsv")
        with open(batch, "w") as f:
            for k, opts in enumerate(lines):
                f.write("\t".join(opts + ["--out", os.path.join(self.d, "b%d.png" % k)]) + "\n")
        r = run("--batch", batch)
        self.assertEqual(r.returncode, 0, r.stderr)
        for k, opts in enumerate(lines):
            single = os.path.join(self.d, "s%d.png" % k)
            r = run(*(opts + ["--out", single]))
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(single, "rb") as a, open(os.path.join(self.d, "b%d.png" % k), "rb") as b:
                self.assertEqual(a.read(), b.read(), "line %d" % (k + 1))
        with open(batch, "w") as f:
            f.write("\t".join(lines[0] + ["--out", os.path.join(self.d, "c0.png")]) + "\n\n")
            f.write("\t".join(["--model", BOX, "--key", "stance", "--width", "100", "--height",
                               "160", "--out", os.path.join(self.d, "c1.png")]) + "\n")
        r = run("--batch", batch)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("%s:3: every line must give the first line's --model, --width" % batch, r.stderr)
        self.assertTrue(os.path.exists(os.path.join(self.d, "c0.png")))
        self.assertFalse(os.path.exists(os.path.join(self.d, "c1.png")))
        r = run("--batch", os.path.join(self.d, "none.tsv"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("cannot open", r.stderr)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print("usage: test_render.py RENDER_BIN", file=sys.stderr)
        sys.exit(2)
    RENDER = sys.argv[1]
    unittest.main(argv=sys.argv[:1], verbosity=1)
