"""The snapshot strips: which instants of a run its strip shows and what each is named
(strip_times, strip_events), the offscreen renderer's options for one strip, the renderer run
in batches (render --batch), and the pair's snapshots figure (like the paper's Figures 5 and 8).
"""

import os
import subprocess

from nao_sil import layout, runfolder

_plots = None


def plots():
    """sil/analysis/nao_sil/report/plots.py, imported on first use (matplotlib takes ~0.5 s)."""
    global _plots
    if _plots is None:
        from nao_sil.report import plots as mod
        _plots = mod
    return _plots


STRIP_W, STRIP_H = 240, 320
STRIP_FRAMES = 5
# The strips' shadow map (the model's is 4096): a quarter of the shadow pass's area, the
# same picture to the eye at 240 x 320 (under 0.1 % of the pixels differ by more than 5 %)
STRIP_SHADOW_PX = 1024


def strip_times(m, n=STRIP_FRAMES):
    """n instants in time order, from the push start to the end of the story: for a run
    that stays up, the most lean with the push, the most against it, the touchdown if
    any and the end of the log (or 1 s after the body settled); for a fall, the
    fall and 0.5 s after it, with the instants before it evenly spaced."""
    t_end = m["t_end_s"]
    t0 = m["push_start_s"]
    if m["fell"] and m["fell_time_s"] is not None:
        t_last = min(t_end, m["fell_time_s"] + 0.5)
        keys = [t0, m["fell_time_s"], t_last]
    else:
        t_last = t_end
        if m["settle_time_s"] is not None:
            t_last = min(t_end, m["push_end_s"] + m["settle_time_s"] + 1.0)
        keys = [t0, m["forward_lean_time_s"], m["backward_swing_time_s"], t_last]
        if m["swing_foot_touchdown"] and m["swing_foot_touchdown_time_s"] is not None:
            keys.append(m["swing_foot_touchdown_time_s"])
    times = sorted({round(min(max(t, t0), t_last), 2) for t in keys})
    # drop instants closer than 0.1 s to a neighbour, then fill the widest gaps
    kept = [times[0]]
    for t in times[1:]:
        if t - kept[-1] >= 0.1:
            kept.append(t)
    while len(kept) > n:
        gaps = [kept[i + 1] - kept[i - 1] for i in range(1, len(kept) - 1)]
        del kept[1 + gaps.index(min(gaps))]
    while len(kept) < n:
        gaps = [kept[i + 1] - kept[i] for i in range(len(kept) - 1)]
        if not gaps or max(gaps) < 0.02:
            break
        i = gaps.index(max(gaps))
        kept.insert(i + 1, round(0.5 * (kept[i] + kept[i + 1]), 2))
    return kept


# The events a snapshot tile can be named by (strip_events); every caption
# "(5) 10.00 s NAME" fits a STRIP_W frame (the renderer refuses one that would be cut;
# test_report checks each): "peak lean" is the largest lean with the push, "swing back" the
# largest against it.
STRIP_EVENT_NAMES = ("push start", "push on", "fall", "fall + 0.5 s", "falling", "on the floor",
                     "touchdown", "peak lean", "swing back", "settled + 1 s", "end of log",
                     "not settled")


def strip_events(m, n=STRIP_FRAMES):
    """strip_times() with the event each instant shows: [(t, name)]. An instant that only
    fills a gap says whether the push is on or the robot is falling or down, else ""."""
    t0, t_end = m["push_start_s"], m["t_end_s"]
    named = [(t0, "push start")]
    if m["fell"] and m["fell_time_s"] is not None:
        t_last = min(t_end, m["fell_time_s"] + 0.5)
        named += [(m["fell_time_s"], "fall"), (t_last, "fall + 0.5 s")]
    else:
        if m["swing_foot_touchdown"] and m["swing_foot_touchdown_time_s"] is not None:
            named.append((m["swing_foot_touchdown_time_s"], "touchdown"))
        named += [(m["forward_lean_time_s"], "peak lean"),
                  (m["backward_swing_time_s"], "swing back")]
        if m["settle_time_s"] is not None:
            t_last = min(t_end, m["push_end_s"] + m["settle_time_s"] + 1.0)
            named.append((t_last, "settled + 1 s" if t_last < t_end else "end of log"))
        else:
            named.append((t_end, "not settled"))
    out = []
    for t in strip_times(m, n):
        name = next((nm for tk, nm in named if abs(round(tk, 2) - t) < 1e-6), "")
        if not name and m["push_start_s"] <= t < m["push_end_s"]:
            name = "push on"
        elif not name and m["fell"] and m["fell_time_s"] is not None:
            name = "falling" if t < m["fell_time_s"] else "on the floor"
        out.append((t, name))
    return out


def strip_options(model, run_dir, m, out_png, ticks=None):
    """The renderer's options (without the program) for the snapshot strip of one run."""
    qpos = layout.in_run(run_dir, layout.QPOS_CSV)
    events = strip_events(m)
    times = [t for t, _ in events]
    az = 90.0 if m["push_axis"] == "x" else 180.0
    labels = ";".join("(%d) %.2f s %s" % (i + 1, t, name) for i, (t, name) in enumerate(events))
    cmd = ["--model", model, "--qpos", qpos,
           "--times", ",".join("%.3f" % t for t in times), "--labels", labels,
           "--width", str(STRIP_W), "--height", str(STRIP_H), "--azimuth", str(az),
           "--elevation", "-6", "--distance", "1.6" if m["fell"] else "1.25",
           "--shadow-px", str(STRIP_SHADOW_PX), "--out", out_png]
    if ticks is not None:
        # look at the pre-push CoM; for a fall, 0.2 m further along the push, where the
        # robot lands, so that it stays in the frame
        import numpy as np
        i = min(int(np.searchsorted(ticks["t_s"], m["push_start_s"])), ticks["t_s"].size - 1)
        c = [float(ticks["com_%s_m" % a][i]) for a in "xyz"]
        if m["fell"]:
            c[0] += 0.2 * m["push_direction"][0]
            c[1] += 0.2 * m["push_direction"][1]
            c[2] *= 0.7
        cmd += ["--lookat", "%.4f,%.4f,%.4f" % tuple(c)]
    if m.get("push_site"):
        cmd += ["--push-site", m["push_site"], "--push", "%.4f,%.4f,%.4f,%.4f,%.4f" % (
            m["push_start_s"], m["push_end_s"], m["push_force_peak_n"][0],
            m["push_force_peak_n"][1], m["push_force_peak_n"][2])]
    if not os.path.isfile(qpos):
        raise runfolder.InputError("%s: missing (no such file)" % qpos)
    return cmd


def render_strip(render_bin, model, run_dir, m, out_png, ticks=None, compress=True):
    """The snapshot strip as a PNG; compress=False leaves the renderer's uncompressed PNG
    (for a strip that is only read back into the snapshots figure)."""
    raw = out_png + ".raw.png"
    cmd = [render_bin] + strip_options(model, run_dir, m, raw if compress else out_png, ticks)
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    if r.returncode != 0:
        raise runfolder.InputError("snapshot strip for %s failed: %s" % (run_dir, r.stderr.strip()))
    if compress:
        compress_png(raw, out_png)
        os.remove(raw)


def render_strips(render_bin, jobs, batch_dir, n_batches):
    """Render many strips [(options, run_dir)] with n_batches renderer processes at once
    (render --batch: one GL context, so Mesa compiles its shaders once per process rather
    than once per strip, which was most of a strip's cost)."""
    n = max(1, min(n_batches, len(jobs)))
    procs = []
    for k in range(n):
        part = jobs[k::n]
        path = os.path.join(batch_dir, ".strips.%d.tsv" % k)
        for opts, run_dir in part:
            if any("\t" in o or "\n" in o for o in opts):
                raise runfolder.InputError("%s: a strip option holds a tab or a newline" % run_dir)
        runfolder.atomic_write_text(path, "".join("\t".join(opts) + "\n" for opts, _ in part))
        try:
            procs.append((path, subprocess.Popen([render_bin, "--batch", path], stdout=subprocess.PIPE,
                                                 stderr=subprocess.PIPE, universal_newlines=True)))
        except OSError as e:
            raise runfolder.InputError("cannot start %s: %s" % (render_bin, e.strerror))
    errors = []
    for path, p in procs:
        _, err = p.communicate()
        if p.returncode != 0:
            errors.append(err.strip() or "%s --batch %s: exit status %d" % (render_bin, path, p.returncode))
        os.remove(path)
    if errors:
        raise runfolder.InputError("snapshot strips failed: %s" % "; ".join(errors))


def compress_png(src, dst):
    """Re-save an (uncompressed) PNG compressed, through matplotlib's image IO."""
    import matplotlib.image as mpimg
    img = mpimg.imread(src)
    tmp = dst + ".tmp.png"
    mpimg.imsave(tmp, img)
    os.replace(tmp, dst)


def pair_snapshots(strip_no, strip_yes, title, out_png):
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt
    a, b = mpimg.imread(strip_no), mpimg.imread(strip_yes)
    h, w = a.shape[0], a.shape[1]
    fig, axes = plt.subplots(2, 1, figsize=(w / 100.0, 2 * h / 100.0 + 0.9))
    for ax, img, lab in ((axes[0], a, "without CPG"), (axes[1], b, "with CPG")):
        ax.imshow(img)
        ax.set_title(lab, fontsize=11, loc="left")
        ax.axis("off")
    fig.suptitle(title)
    fig.tight_layout()
    plots()._savefig(fig, out_png)

