#!/usr/bin/python3
"""A SIL run as an MP4: the offscreen renderer (sil-video) piped into ffmpeg.

usage: video.py RUN_DIR --out OUT.mp4 [--model models/scene.xml] [--video-bin PATH]
                [--t0 S] [--t1 S] [--fps 15] [--width 480] [--height 400] [--title TEXT]
       video.py --pair WITHOUT.mp4 WITH.mp4 --out OUT.mp4

One run: every 1/fps s from t0 (default 0) to t1 (default the end of the run), the robot at
that time (qpos.csv), the push as a red arrow from the push site along the force (the force
of that tick in ticks.csv), and captions: top left the run (experiment, with or without the
CPG, push), top right the simulation time, bottom left the latest events (posture phases,
push start and end, the CPG pulse's phases, swing-foot lift-off and touchdown, a fall),
each with its time. Fixed camera: side view (+x to the right) for an x push, front view
(+y to the right) for a y push, aimed at the CoM when the push starts, so that two runs of
one experiment share the camera. --pair puts two such videos side by side (without the CPG
on the left). Frames: round((t1 - t0) * fps), exactly.

Output is written to a temporary file and renamed, so a failure leaves no partial MP4.
Exit status 0, or 2 with a message naming the problem.
"""

import argparse
import os
import subprocess
import sys

from nao_sil.report import metrics as metrics_mod
from nao_sil import layout, runfolder
from nao_sil.report.runs import experiment_key

CRF = 23  # x264 quality (lower is better); the robot on a plain floor compresses well
# Frames per second: 15 shows a 0.25 s push in 4 frames and a fall in 7 or more, for 60 % of
# the rendering of 25 fps (the renderer is most of a video's cost)
VIDEO_FPS = 15
POSTURE = ("standing up", "double support", "shifting over the {s} foot", "lifting the {o} foot",
           "single support on the {s} foot", "lowering the {o} foot", "shifting back")
PULSE = {0: "rest", 1: "pulse", 2: "return"}
EVENT_LINES = 5      # events shown at once
EVENT_FRESH_S = 1.0  # an event this recent is marked with ">"


def _transitions(t, v):
    """[(t, value)] at the start and wherever v changes."""
    out = [(float(t[0]), int(v[0]))]
    for i in range(1, len(v)):
        if v[i] != v[i - 1]:
            out.append((float(t[i]), int(v[i])))
    return out


def events(ticks, m, run):
    """[(t_s, text)] in time order: what a viewer should know happened, from the run's outputs."""
    t = ticks["t_s"]
    ev = []
    support = m.get("support") or "double"
    side = {"left": "left", "right": "right"}.get(support, "support")
    other = m.get("swing_foot") or "swing"
    for ts, ph in _transitions(t, ticks["posture_phase"]):
        name = POSTURE[ph] if 0 <= ph < len(POSTURE) else "posture phase %d" % ph
        ev.append((ts, name.format(s=side, o=other)))
    # the pushes: intervals of non-zero force, with their peak
    f = [ticks["push_f%s_n" % a] for a in "xyz"]
    on = [(f[0][i] != 0 or f[1][i] != 0 or f[2][i] != 0) for i in range(len(t))]
    i = 0
    while i < len(on):
        if not on[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(on) and on[j + 1]:
            j += 1
        k = max(range(i, j + 1), key=lambda n: f[0][n] ** 2 + f[1][n] ** 2 + f[2][n] ** 2)
        site = m.get("push_site")
        ev.append((float(t[i]), "PUSH (%s) N%s" % (", ".join("%g" % round(float(c[k]), 1) for c in f),
                                                   " at " + site if site else "")))
        ev.append((float(t[j]) + m["dt_s"], "push ends"))
        i = j + 1
    for axis in "xy" if m["cpg"] else "":  # without the CPG its pulse is not applied
        for ts, ph in _transitions(t, ticks["pulse_phase_%s" % axis])[1:]:
            ev.append((ts, "CPG %s: %s" % (axis, PULSE.get(ph, "phase %d" % ph))))
    lift = runfolder.lookup(run, "swing_foot_liftoff_time_s", default=None)
    if isinstance(lift, (int, float)) and not isinstance(lift, bool):
        ev.append((float(lift), "%s foot lifted" % other))
    if m["swing_foot_touchdown"] and m["swing_foot_touchdown_time_s"] is not None:
        ev.append((m["swing_foot_touchdown_time_s"], "%s FOOT TOUCHES DOWN" % other.upper()))
    if m["fell"] and m["fell_time_s"] is not None:
        ev.append((m["fell_time_s"], "FELL" + (" " + m["fall_direction"] if m.get("fall_direction") else "")))
    return sorted(ev, key=lambda e: e[0])


def _caption(text):
    return text.replace("\t", " ").replace("\n", "\\n")


def frame_list(ticks, m, run, title, t0, t1, fps):
    """Lines of sil-video's frame list."""
    t = ticks["t_s"]
    ev = events(ticks, m, run)
    n = int(round((t1 - t0) * fps))
    lines = []
    for k in range(n):
        tk = t0 + k / float(fps)
        i = min(max(int(round((tk - t[0]) / m["dt_s"])), 0), len(t) - 1)
        shown = [e for e in ev if e[0] <= tk + 1e-9][-EVENT_LINES:]
        log = "\n".join("%s%5.2f s  %s" % ("> " if tk - e[0] < EVENT_FRESH_S else "  ", e[0], e[1])
                        for e in shown)
        lines.append("%.4f\t%.6g\t%.6g\t%.6g\t%s\t%s\t%s" % (
            tk, ticks["push_fx_n"][i], ticks["push_fy_n"][i], ticks["push_fz_n"][i],
            _caption(title), _caption("t = %.2f s" % tk), _caption(log)))
    return lines


def camera(ticks, m):
    """sil-video's camera options: shared by the runs of one experiment."""
    t = ticks["t_s"]
    i = min(max(int(round((m["push_start_s"] - t[0]) / m["dt_s"])), 0), len(t) - 1)
    c = [float(ticks["com_%s_m" % a][i]) for a in "xyz"]
    az = 90.0 if m["push_axis"] == "x" else 180.0
    return ["--azimuth", "%g" % az, "--elevation", "-8", "--distance", "1.5",
            "--lookat", "%.4f,%.4f,%.4f" % (c[0], c[1], 0.8 * c[2])]


def _ffmpeg_out(out):
    return ["-c:v", "libx264", "-preset", "veryfast", "-crf", str(CRF), "-pix_fmt", "yuv420p",
            "-movflags", "+faststart", "-f", "mp4", out]


def render_run(run_dir, out, model, video_bin, t0=None, t1=None, fps=VIDEO_FPS, width=480, height=400,
               title=None):
    ticks, m = metrics_mod.load_dir(run_dir)
    run = runfolder.read_run_json(layout.in_run(run_dir, layout.RUN_JSON))
    qpos = layout.in_run(run_dir, layout.QPOS_CSV)
    if not os.path.isfile(qpos):
        raise runfolder.InputError("%s: missing (no such file)" % qpos)
    t_end = m["t_end_s"] + m["dt_s"]
    t0 = 0.0 if t0 is None else t0
    t1 = t_end if t1 is None else t1
    if not (0.0 <= t0 < t1 <= t_end + 1e-9):
        raise runfolder.InputError("%s: the video's interval %.2f .. %.2f s is not inside the run "
                                "(0 .. %.2f s)" % (run_dir, t0, t1, t_end))
    if fps <= 0 or int(round((t1 - t0) * fps)) < 1:
        raise runfolder.InputError("no frames at %g fps in %.2f .. %.2f s" % (fps, t0, t1))
    if title is None:
        name = os.path.basename(os.path.normpath(run_dir))
        title = "%s: %s CPG\n%s" % (experiment_key(name, m["scenario"]),
                                     "with" if m["cpg"] else "without",
                                     "single support on the %s foot" % m["support"]
                                     if m["support"] in ("left", "right") else "double support")
    frames = out + ".frames.tsv"
    tmp = out + ".tmp.mp4"
    runfolder.atomic_write_text(frames, "\n".join(frame_list(ticks, m, run, title, t0, t1, fps)) + "\n")
    cmd = [video_bin, "--model", model, "--qpos", qpos, "--frames", frames,
           "--width", str(width), "--height", str(height)] + camera(ticks, m)
    if m.get("push_site"):
        cmd += ["--push-site", m["push_site"]]
    enc = ["ffmpeg", "-nostdin", "-v", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24",
           "-s", "%dx%d" % (width, height), "-r", str(fps), "-i", "-",
           "-metadata", "comment=sil/analysis/nao_sil/report/video.py from %s (qpos.csv, ticks.csv)" % run_dir]
    try:
        rend = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        ff = subprocess.Popen(enc + _ffmpeg_out(tmp), stdin=rend.stdout, stderr=subprocess.PIPE)
        rend.stdout.close()
        ff_err = ff.communicate()[1]
        rend_err = rend.stderr.read()
        rend.wait()
    except OSError as e:
        raise runfolder.InputError("cannot start %s: %s" % (e.filename or cmd[0], e.strerror))
    finally:
        if os.path.exists(frames):
            os.remove(frames)
    if rend.returncode != 0 or ff.returncode != 0:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise runfolder.InputError("video of %s failed: %s" % (
            run_dir, (rend_err or ff_err).decode(errors="replace").strip()))
    os.replace(tmp, out)


def side_by_side(left, right, out):
    """Two videos of equal height side by side (a 4 px white gap); the shorter holds its
    last frame."""
    tmp = out + ".tmp.mp4"
    for p in (left, right):
        if not os.path.isfile(p):
            raise runfolder.InputError("%s: missing (no such file)" % p)
    cmd = ["ffmpeg", "-nostdin", "-v", "error", "-y", "-i", left, "-i", right, "-filter_complex",
           "[0:v]pad=iw+4:ih:0:0:white[a];[a][1:v]hstack=inputs=2[v]", "-map", "[v]",
           "-metadata", "comment=sil/analysis/nao_sil/report/video.py --pair %s %s" % (left, right)] + _ffmpeg_out(tmp)
    try:
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    except OSError as e:
        raise runfolder.InputError("cannot start ffmpeg: %s" % e.strerror)
    if r.returncode != 0:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise runfolder.InputError("side-by-side video %s failed: %s" % (
            out, r.stderr.decode(errors="replace").strip()))
    os.replace(tmp, out)


def main(argv=None):
    ap = argparse.ArgumentParser(description="A SIL run as an MP4 (offscreen renderer + ffmpeg).")
    ap.add_argument("run", nargs="?", help="the run folder (build/sil/<run>)")
    ap.add_argument("--pair", nargs=2, metavar=("WITHOUT", "WITH"), help="two videos side by side")
    ap.add_argument("--out", required=True)
    ap.add_argument("--model", default="models/scene.xml")
    ap.add_argument("--video-bin", default="build/sil/report/sil-video")
    ap.add_argument("--t0", type=float)
    ap.add_argument("--t1", type=float)
    ap.add_argument("--fps", type=float, default=VIDEO_FPS)
    ap.add_argument("--width", type=int, default=480)
    ap.add_argument("--height", type=int, default=400)
    ap.add_argument("--title")
    a = ap.parse_args(argv)
    if (a.run is None) == (a.pair is None):
        ap.error("give a run folder or --pair")
    try:
        d = os.path.dirname(os.path.abspath(a.out))
        os.makedirs(d, exist_ok=True)
        if a.pair:
            side_by_side(a.pair[0], a.pair[1], a.out)
        else:
            render_run(a.run, a.out, a.model, a.video_bin, a.t0, a.t1, a.fps, a.width, a.height,
                       a.title)
    except runfolder.InputError as e:
        print("sil-video: %s" % e, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
