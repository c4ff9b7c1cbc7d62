#!/bin/sh
# The integration example (examples/replay_frames.c, linked against the installed library
# through pkg-config) runs the tick on a recorded SIL run and reproduces every recorded
# command bit for bit; a changed command, a short line and an unknown parameter are caught.
# usage: test_replay_frames.sh REPLAY_FRAMES SIL_REPLAY OUT_DIR [RUN.log.lcm]
# Without RUN.log.lcm it uses the smoke test's run (build/tests/sil/smoke/a), or makes one.
set -u
ex=$1; replay=$2; out=$3; log=${4:-build/tests/sil/smoke/a/run.log.lcm}
rm -rf "$out"; mkdir -p "$out"
if [ ! -s "$log" ]; then
  sil/analysis/sil-run tests/sil/smoke.ini --out "$out/run" > "$out/run.err" 2>&1 || {
    echo "test_replay_frames: sil-run failed:"; cat "$out/run.err"; exit 1; }
  log=$out/run/run.log.lcm
fi
"$replay" "$log" --quiet --frames-out "$out/run.frames" || { echo "test_replay_frames: sil-replay failed"; exit 1; }
"$ex" "$out/run.frames" --out "$out/commands.txt" 2> "$out/ok.err"; rc=$?
n=$(grep -vc '^#' "$out/run.frames")
if [ $rc -ne 0 ] || ! grep -q "$n of $n recorded commands reproduced" "$out/ok.err"; then
  echo "test_replay_frames: expected all $n recorded commands reproduced (exit $rc):"; cat "$out/ok.err"; exit 1
fi
[ "$(wc -l < "$out/commands.txt")" -eq "$n" ] || { echo "test_replay_frames: --out has not $n lines"; exit 1; }
fail=0
expect() {  # expect RC MESSAGE-FRAGMENT FILE
  "$ex" "$3" > /dev/null 2> "$out/e.err"; got=$?
  if [ $got -ne "$1" ] || ! grep -q "$2" "$out/e.err"; then
    echo "test_replay_frames: $3: expected exit $1 with '$2', got $got:"; cat "$out/e.err"; fail=1
  fi
}
# the last joint target of frame 100 nudged: a command that differs (exit 1, file:line)
awk '!/^#/ { k++ } !/^#/ && k == 101 { $NF = $NF + 0.001 } { print }' "$out/run.frames" > "$out/changed.frames"
expect 1 "changed.frames:.*tick 100: the command differs" "$out/changed.frames"
# a sensor value missing on one line
awk '!/^#/ { k++ } !/^#/ && k == 5 { sub(/ [^ ]* \|/, " |") } { print }' "$out/run.frames" > "$out/short.frames"
expect 2 "short.frames:.*expected seq, mode_request and 40 sensor values" "$out/short.frames"
# an unknown parameter
{ echo "# set est.no_such_gain 1"; cat "$out/run.frames"; } > "$out/param.frames"
expect 2 "param.frames:1: unknown controller parameter" "$out/param.frames"
[ $fail -eq 0 ] && echo "test_replay_frames: $n ticks through the installed library (pkg-config nao-cpg): every recorded command reproduced; 3 bad inputs caught"
exit $fail
