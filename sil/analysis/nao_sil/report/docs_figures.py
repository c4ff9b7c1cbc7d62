#!/usr/bin/python3
"""Copy the report's figures into docs/figures/ (make sil-docs-figures), keeping a committed
figure that a fresh build reproduces within the rendering tolerance.

usage: docs_figures.py SRC=DST ... [--optional SRC=DST ...]

The plots (matplotlib) come out byte-identical from build to build; the snapshot strips do
not: Mesa's software rasteriser (llvmpipe) differs between machines (CPU vector width, Mesa
version) by a fraction of a pixel at silhouette and shadow edges. A build on another machine
would therefore rewrite every strip, and `make sil-docs-figures` would dirty the tree with
changes no eye can see. So a committed figure is kept when the new one has the same size and
  - at most MAX_DIFF_FRACTION (1 %) of its pixels differ by more than NOISE_LEVEL (2/255) in
    any channel, and
  - no pixel differs by more than MAX_PIXEL_DIFF (0.5 of full scale) in any channel.
Measured (2026-12-21): a fresh build here against the committed strips of another machine
(sil_ds_push_x_snapshots.png, sil_ss_left_push_y_snapshots.png): 0.31 % and 0.68 % of the
pixels differ at all, 0.18 % and 0.35 % by more than 2/255, the largest difference 0.27 and
0.33 (rendering twice here, or with LP_NATIVE_VECTOR_WIDTH=128, gives the same bytes: the
difference is between machines, and forcing llvmpipe's vector width does not remove it). A changed caption or pose moves white robot or text pixels over the
dark background (differences near 1) and is written. An optional pair (--optional) whose
SRC is missing is skipped; a required one is an error. Each DST is written to a temporary
file and renamed. Prints one line per figure: wrote, kept (with the difference) or unchanged.
Exit status: 0 done; 2 a required figure is missing or a file cannot be read or written.
"""

import os
import sys

NOISE_LEVEL = 2.0 / 255.0
MAX_DIFF_FRACTION = 0.01
MAX_PIXEL_DIFF = 0.5


def read_rgb(path):
    import matplotlib.image as mpimg
    img = mpimg.imread(path)
    if img.dtype.kind in "ui":   # 8-bit reads of some PNGs
        img = img / 255.0
    if img.ndim == 2:
        img = img[:, :, None].repeat(3, axis=2)
    return img[:, :, :3]


def difference(a_path, b_path):
    """(same size, fraction of pixels differing by more than NOISE_LEVEL, largest channel
    difference) of two PNGs."""
    import numpy as np
    a, b = read_rgb(a_path), read_rgb(b_path)
    if a.shape != b.shape:
        return False, 1.0, 1.0
    d = np.abs(a.astype(float) - b.astype(float)).max(axis=2)
    return True, float((d > NOISE_LEVEL).mean()), float(d.max())


def within_tolerance(new, old):
    same, frac, peak = difference(new, old)
    return same and frac <= MAX_DIFF_FRACTION and peak <= MAX_PIXEL_DIFF, frac, peak


def place(src, dst):
    """Copy src to dst unless dst holds the same figure (bytes, or within the tolerance).
    Returns the line to print."""
    with open(src, "rb") as f:
        data = f.read()
    if os.path.isfile(dst):
        with open(dst, "rb") as f:
            if f.read() == data:
                return "  unchanged %s" % dst
        ok, frac, peak = within_tolerance(src, dst)
        if ok:
            return ("  kept %s (the new one is the same within the rendering tolerance: %.2f %% "
                    "of pixels differ, at most %.2f)" % (dst, 100.0 * frac, peak))
    tmp = dst + ".tmp"
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, dst)
    return "  wrote %s" % dst


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    pairs, optional = [], False
    for a in argv:
        if a == "--optional":
            optional = True
            continue
        src, eq, dst = a.partition("=")
        if not eq or not src or not dst:
            sys.stderr.write("docs_figures: expected SRC=DST, got '%s'\n" % a)
            return 2
        pairs.append((src, dst, optional))
    for src, dst, opt in pairs:
        if not os.path.isfile(src):
            if opt:
                continue
            sys.stderr.write("docs_figures: no %s (run make sil)\n" % src)
            return 2
    try:
        for src, dst, opt in pairs:
            if os.path.isfile(src):
                print(place(src, dst))
    except (OSError, ValueError) as e:
        sys.stderr.write("docs_figures: %s\n" % e)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
