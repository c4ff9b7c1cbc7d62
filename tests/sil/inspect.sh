#!/bin/sh
# Inspecting a run (docs/sil.md "Inspecting a run"), on one smoke run (tests/sil/smoke.ini):
#  - sil/analysis/nao_sil/tools/lcmlog.py reads run.log.lcm into arrays that equal ticks.csv bit for bit
#    (float32) wherever ticks.csv logs a message field, and names the byte of a damaged log;
#  - Java's LCM log reader with the bench's jar decodes the first message of every channel,
#    each type found by lcm-spy's own type database, and agrees with the Python reader; all
#    six types are in that database (ctl_stats_t, never logged, by an encode/decode round trip);
#  - sil-spy --check: lcm-logplayer plays the log in a private network namespace (user + net)
#    and a Java LCM subscriber decodes every message with lcm-spy's type database;
#  - a 2 s video of the smoke run has 50 frames of 240 x 200 (ffprobe), the push arrow in the
#    frames of the push only;
#  - without a display, sil-spy and the viewer say so and exit 1; the viewer draws frames
#    under Xvfb when xvfb-run is there.
set -u
out=${SIL_TEST_OUT:-build/tests/sil}/inspect
py=${PYTHON:-/usr/bin/python3}
bin=${SIL_BIN_DIR:-build/sil}
jar=${SIL_JAR:-build/sil/lcmtypes.jar}
lcmjar=${LCM_JAVA_JAR:-/usr/share/java/lcm.jar}
checkdir=${SIL_JAVA_CHECK_DIR:-build/tests/sil/java}
video_bin=${SIL_VIDEO_BIN:-build/sil/report/sil-video}
scene=${SIL_SCENE:-models/scene.xml}
export SIL_LCM_PY=${SIL_LCM_PY:-build/sil/python}
fail() { echo "inspect: $*"; exit 1; }
rm -rf "$out"; mkdir -p "$out"
sil/analysis/sil-run tests/sil/smoke.ini --out "$out/run" 2>"$out/run.err" || {
  cat "$out/run.err"; fail "the smoke run failed"; }

# --- Python reader vs ticks.csv, and damaged logs
java -cp "$lcmjar:$jar:$checkdir" LcmLogCheck "$out/run/run.log.lcm" >"$out/java.txt" 2>"$out/java.err" || {
  cat "$out/java.err"; fail "LcmLogCheck failed on the smoke log"; }
grep -q "^types	6 known to lcm-spy; ctl_stats_t round trip ok" "$out/java.txt" || fail "LcmLogCheck: not all six types known"
$py - "$out/run" "$out/java.txt" <<'PY' || exit 1
import csv, json, os, struct, subprocess, sys
import numpy as np
from nao_sil.tools import lcmlog
d, java_txt = sys.argv[1], sys.argv[2]
def check(cond, what):
    if not cond:
        print("inspect: " + what); sys.exit(1)
log = lcmlog.load(d)
counts = {ch: len(v["t_s"]) for ch, v in log.items()}
check(counts == {"SIL_CONFIG": 1, "SIL_READY": 1, "SIL_SENSOR": 300, "SIL_COMMAND": 300,
                 "SIL_TELEMETRY": 300}, "channels and counts %s" % counts)
rows = list(csv.DictReader(open(os.path.join(d, "ticks.csv"))))
col = lambda name: np.array([float(r[name]) for r in rows])
f32 = lambda a: np.asarray(a, dtype=np.float64).astype(np.float32)
se, cm, tm = log["SIL_SENSOR"], log["SIL_COMMAND"], log["SIL_TELEMETRY"]
# time stamps: simulation time of the tick; every answer carries its frame's seq
check(np.array_equal(se["seq"], np.arange(300)) and np.array_equal(se["sim_time_us"], se["seq"] * 10000),
      "sensor seq / sim_time_us")
check(np.allclose(se["t_s"], col("t_s"), atol=1e-12, rtol=0) and np.array_equal(tm["seq"], col("seq"))
      and np.array_equal(cm["seq"], col("seq")), "t_s / seq differ from ticks.csv")
pairs = [("zmp_x_m", tm["zmp_m"][:, 0]), ("zmp_y_m", tm["zmp_m"][:, 1]),
         ("pog_x_m", tm["pog_m"][:, 0]), ("pog_y_m", tm["pog_m"][:, 1]),
         ("dz_x_m", tm["dead_zone_m"][:, 0]), ("dz_y_m", tm["dead_zone_m"][:, 1]),
         ("fc_x_n", tm["contact_force_n"][:, 0]), ("fc_y_n", tm["contact_force_n"][:, 1]),
         ("feed_x", tm["feed"][:, 0]), ("feed_y", tm["feed"][:, 1]),
         ("cpg_x", tm["cpg_out"][:, 0]), ("cpg_y", tm["cpg_out"][:, 1]),
         ("pelvis_dx_m", tm["pelvis_shift_m"][:, 0]), ("pelvis_dy_m", tm["pelvis_shift_m"][:, 1]),
         ("hip_dpitch_rad", tm["hip_offset_rad"][:, 0]), ("hip_droll_rad", tm["hip_offset_rad"][:, 1]),
         ("ctl_com_x_m", tm["com_m"][:, 0]), ("ctl_com_y_m", tm["com_m"][:, 1]),
         ("ctl_com_z_m", tm["com_m"][:, 2]),
         ("imu_roll_rad", se["torso_angle_rad"][:, 0]), ("imu_pitch_rad", se["torso_angle_rad"][:, 1])]
for name, v in pairs:
    bad = np.nonzero(f32(col(name)) != f32(v))[0]
    check(bad.size == 0, "%s: the log's value differs from ticks.csv at tick %s (%r vs %r)" % (
        name, bad[:1], v[bad[:1]], col(name)[bad[:1]]))
for name, v in [("status", cm["status"]), ("status", tm["status"]), ("pulse_phase_x", tm["pulse_phase"][:, 0]),
                ("pulse_phase_y", tm["pulse_phase"][:, 1]), ("posture_phase", tm["posture_phase"]),
                ("support", tm["support"]), ("mode_request", se["mode_request"])]:
    check(np.array_equal(col(name), v), "%s differs from ticks.csv" % name)
# the comparison must be able to fail: the stand-up moves the ZMP and lowers the model CoM
check(np.ptp(tm["zmp_m"][:, 0]) > 1e-3 and np.ptp(tm["com_m"][:, 2]) > 1e-3,
      "the smoke run's telemetry does not move (ZMP x range %g m, CoM z range %g m)" % (
          np.ptp(tm["zmp_m"][:, 0]), np.ptp(tm["com_m"][:, 2])))
# Java (lcm.logging.Log + lcm-spy's type database) agrees with the Python reader
types = {"SIL_CONFIG": "sil.config_t", "SIL_READY": "sil.ready_t", "SIL_SENSOR": "sil.sensor_t",
         "SIL_COMMAND": "sil.command_t", "SIL_TELEMETRY": "sil.telemetry_t"}
seen = {}
for line in open(java_txt):
    if line.count("\t") != 3:
        continue  # lcm-spy's class scan prints its own notes
    ch, n, typ, fields = line.rstrip("\n").split("\t")
    check(types.get(ch) == typ and int(n) == counts[ch], "Java: %s is %s x %s" % (ch, n, typ))
    ref = log[ch]
    for kv in fields.split(";"):
        k, v = kv.split("=", 1)
        jv = np.array(json.loads(v))
        pv = np.asarray(ref[k][0])
        same = np.array_equal(f32(jv), f32(pv)) if pv.dtype.kind == "f" else np.array_equal(jv, pv)
        check(same, "Java and Python disagree on %s.%s: %s vs %s" % (ch, k, v, pv.tolist()))
    seen[ch] = True
check(sorted(seen) == sorted(types), "Java decoded only %s" % sorted(seen))
# damaged logs: the error names the byte
raw = open(os.path.join(d, "run.log.lcm"), "rb").read()
first_len = 28 + struct.unpack_from(">I", raw, 20)[0] + struct.unpack_from(">I", raw, 24)[0]
for name, data, want in (("trunc.lcm", raw[:-7], "truncated event"),
                         ("sync.lcm", raw[:first_len] + b"\0" + raw[first_len + 1:], "byte %d" % first_len)):
    p = os.path.join(d, name)
    open(p, "wb").write(data)
    r = subprocess.run([sys.executable, "sil/analysis/lcmlog", p], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, universal_newlines=True)
    check(r.returncode == 2 and want in r.stderr, "damaged log %s: exit %d, %r" % (name, r.returncode, r.stderr))
PY

# --- the spy path without a display: player and Java subscriber in a user + net namespace
SIL_JAR=$jar LCM_JAVA_JAR=$lcmjar SIL_JAVA_CHECK_DIR=$checkdir \
  sh sil/analysis/sil-spy "$out/run" --speed 2 --check 902 >"$out/spy.txt" 2>"$out/spy.err" || {
  cat "$out/spy.err"; fail "sil-spy --check: the log did not reach the subscriber"; }
n=$(grep -c "	sil\.[a-z_]*_t	" "$out/spy.txt")
[ "$n" -eq 5 ] || { cat "$out/spy.txt"; fail "sil-spy --check decoded $n channels, not 5"; }
env -u DISPLAY SIL_JAR=$jar sh sil/analysis/sil-spy "$out/run" >/dev/null 2>"$out/spy-nodisplay.err"
rc=$?
[ $rc -eq 1 ] && grep -q "DISPLAY is not set" "$out/spy-nodisplay.err" || fail "sil-spy without a display: exit $rc"
# a display that cannot be reached (no X server on :97): one line, as make replay says it,
# not Java's stack trace
[ ! -e /tmp/.X11-unix/X97 ] || fail "an X server is on :97 here: the unreachable-display case needs a free number"
DISPLAY=:97 SIL_JAR=$jar sh sil/analysis/sil-spy "$out/run" >/dev/null 2>"$out/spy-unreachable.err"
rc=$?
[ $rc -eq 1 ] && [ "$(wc -l < "$out/spy-unreachable.err")" -eq 1 ] && grep -q "cannot reach the X display" "$out/spy-unreachable.err" \
  || { cat "$out/spy-unreachable.err"; fail "sil-spy with an unreachable display: exit $rc, not one line"; }

# --- a 2 s video: frame count, size, the arrow only while pushed (2.50 - 2.70 s)
$py sil/analysis/sil-video "$out/run" --out "$out/smoke.mp4" --t0 1 --t1 3 --width 240 --height 200 \
  --model "$scene" --video-bin "$video_bin" 2>"$out/video.err" || { cat "$out/video.err"; fail "video.py failed"; }
probe=$(ffprobe -v error -count_frames -select_streams v:0 \
  -show_entries stream=codec_name,width,height,nb_read_frames,r_frame_rate -of csv=p=0 "$out/smoke.mp4")
[ "$probe" = "h264,240,200,15/1,30" ] || fail "smoke video: ffprobe says '$probe', want h264,240,200,15/1,30 (video.py VIDEO_FPS)"
ffmpeg -nostdin -v error -i "$out/smoke.mp4" -f rawvideo -pix_fmt rgb24 - 2>/dev/null | $py -c '
import sys
import numpy as np
v = np.frombuffer(sys.stdin.buffer.read(), np.uint8).reshape(-1, 200, 240, 3).astype(int)
red = ((v[..., 0] > 150) & (v[..., 1] < 70) & (v[..., 2] < 70)).sum(axis=(1, 2))
pushed = [k for k in range(len(red)) if 2.5 <= 1 + k / 15.0 < 2.7]
calm = [k for k in range(len(red)) if not 2.45 <= 1 + k / 15.0 < 2.75]
if min(red[pushed]) < 40 or max(red[calm]) > 10:
    print("inspect: push arrow: red pixels %s while pushed, up to %d otherwise" % (red[pushed].tolist(), max(red[calm])))
    sys.exit(1)
' || exit 1

# --- the viewer: no display -> exit 1 with a message; under Xvfb it draws frames
env -u DISPLAY -u WAYLAND_DISPLAY "$bin/sil-replay-view" --model "$scene" --qpos "$out/run/qpos.csv" \
  2>"$out/view.err"
rc=$?
[ $rc -eq 1 ] && grep -q "DISPLAY is not set" "$out/view.err" || fail "viewer without a display: exit $rc"
"$bin/sil-replay-view" --model "$scene" --qpos "$out/run/ticks.csv" --frames 1 2>"$out/view-bad.err"
rc=$?
[ $rc -eq 2 ] && grep -q "ticks.csv: line 1: header has" "$out/view-bad.err" || fail "viewer on a bad qpos.csv: exit $rc"
if command -v xvfb-run >/dev/null; then
  xvfb-run -a -s "-screen 0 1024x768x24" "$bin/sil-replay-view" --model "$scene" --qpos "$out/run/qpos.csv" \
    --ticks "$out/run/ticks.csv" --push-site torso_com --start 2.6 --frames 3 2>"$out/view-xvfb.err" || {
    cat "$out/view-xvfb.err"; fail "the viewer failed under Xvfb"; }
fi
echo "inspect: ok (log reader = ticks.csv, Java/lcm-spy types decode every channel, spy path in a namespace, 2 s video 30 x 240x200, viewer)"
