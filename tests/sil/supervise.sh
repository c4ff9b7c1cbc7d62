#!/bin/sh
# sil-run supervises its nodes and writes a run folder as a whole:
#   - the simulator killed (SIGKILL) mid-run: exit 1 within a few seconds, the controller
#     reaped, the folder holds this failed run only (run.json ok: false, failed_node sil-sim,
#     its signal) and none of the older complete run that was there;
#   - a stopped (SIGSTOP) controller: the simulator fails after its lockstep timeout, sil-run
#     names sil-ctl, kills and reaps it, and ends within the timeout plus the grace period;
#   - SIGTERM to sil-run: forwarded, both nodes end, exit 143, run.json says so;
#   - SIGKILL to sil-run: both nodes die with it (PR_SET_PDEATHSIG); the next run cleans up;
#   - exit status 2 and nothing written for a second --out, an --out that is a file or a
#     folder holding other files.
# The nodes are the real ones behind wrappers that record their process ids.
set -u
out=${SIL_TEST_OUT:-build/tests/sil}/supervise
bin=${SIL_BIN_DIR:-build/sil}
case $bin in /*) ;; *) bin=$PWD/$bin ;; esac
py=${PYTHON:-/usr/bin/python3}
rm -rf "$out"; mkdir -p "$out/bin"
out=$(cd "$out" && pwd)
fails=0
bad() { echo "supervise: $*"; fails=$((fails + 1)); }
# wrappers: the simulator records its pid (not for --check), the controller too
cat >"$out/bin/sil-sim" <<W
#!/bin/sh
case " \$* " in *" --check "*) ;; *) echo \$\$ >"$out/sim.pid" ;; esac
exec "$bin/sil-sim" "\$@"
W
cat >"$out/bin/sil-ctl" <<W
#!/bin/sh
echo \$\$ >"$out/ctl.pid"
exec "$bin/sil-ctl" "\$@"
W
chmod +x "$out/bin/sil-sim" "$out/bin/sil-ctl"
export SIL_BIN_DIR="$out/bin"
unset SIL_CTL
long="--set scenario.duration_s=120 --set bench.timeout_s=0.5"
# wait_pid FILE: the pid once the file exists (at most 10 s), then 0.3 s more of running
wait_pid() {
  i=0; while [ ! -s "$1" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
  sleep 0.3; cat "$1" 2>/dev/null
}
gone() { ! kill -0 "$1" 2>/dev/null; }
now_ms() { echo $(( $(date +%s%N) / 1000000 )); }
json() { $py -c 'import json,sys; r=json.load(open(sys.argv[1])); sys.exit(0 if eval(sys.argv[2]) else 1)' "$@"; }

# an older, complete run in the folder
sil/analysis/sil-run tests/sil/smoke.ini --set scenario.duration_s=1 --set push.start_s=0.5 \
  --out "$out/run" 2>"$out/first.err" || { echo "supervise: first run failed"; cat "$out/first.err"; exit 1; }
json "$out/run/run.json" 'r["ok"] is True' || bad "first run not ok"

# 1. SIGKILL the simulator mid-run
rm -f "$out/sim.pid" "$out/ctl.pid"
t0=$(now_ms)
sil/analysis/sil-run tests/sil/smoke.ini $long --out "$out/run" 2>"$out/kill_sim.err" &
runpid=$!
spid=$(wait_pid "$out/sim.pid"); cpid=$(cat "$out/ctl.pid")
kill -KILL "$spid"
wait $runpid; rc=$?
ms=$(( $(now_ms) - t0 ))
[ $rc -eq 1 ] || bad "killed simulator: exit status $rc, want 1"
[ $ms -lt 8000 ] || bad "killed simulator: sil-run took $ms ms"
gone "$cpid" || bad "killed simulator: the controller ($cpid) still runs"
json "$out/run/run.json" 'r["ok"] is False and r["failed_node"] == "sil-sim" and r["exit_status"] == 1 and r["nodes"]["sil-sim"]["signal"] == "SIGKILL" and "SIGKILL" in r["error"]' \
  || bad "killed simulator: run.json: $(cat "$out/run/run.json")"
for f in ticks.csv qpos.csv run.log.lcm; do
  [ ! -e "$out/run/$f" ] || bad "killed simulator: $f of the older run is still there"
done
grep -q "FAILED (sil-sim)" "$out/kill_sim.err" || bad "killed simulator: message: $(cat "$out/kill_sim.err")"
ls -a "$out" | grep -q '^\.run\.run-' && bad "killed simulator: a temporary run folder was left"

# 2. SIGSTOP the controller mid-run
rm -f "$out/sim.pid" "$out/ctl.pid"
t0=$(now_ms)
sil/analysis/sil-run tests/sil/smoke.ini $long --out "$out/stop" 2>"$out/stop_ctl.err" &
runpid=$!
cpid=$(wait_pid "$out/ctl.pid"); spid=$(cat "$out/sim.pid")
t1=$(now_ms)
kill -STOP "$cpid"
wait $runpid; rc=$?
ms=$(( $(now_ms) - t1 ))
[ $rc -eq 1 ] || bad "stopped controller: exit status $rc, want 1"
# lockstep timeout 0.5 s, then SIGTERM + SIGCONT at once (no grace for a stopped node);
# the bound leaves room for a loaded machine
[ $ms -lt 5000 ] || bad "stopped controller: sil-run took $ms ms after the SIGSTOP (timeout 0.5 s)"
gone "$cpid" || { bad "stopped controller: still there"; kill -KILL "$cpid" 2>/dev/null; }
gone "$spid" || bad "stopped controller: the simulator still runs"
json "$out/stop/run.json" 'r["ok"] is False and r["failed_node"] == "sil-ctl" and "lockstep timeout" in r["error"] and r["nodes"]["sil-ctl"]["supervisor_sent"] == "SIGTERM"' \
  || bad "stopped controller: run.json: $(cat "$out/stop/run.json")"
grep -q "FAILED (sil-ctl)" "$out/stop_ctl.err" || bad "stopped controller: message: $(cat "$out/stop_ctl.err")"

# 3. SIGTERM to sil-run
rm -f "$out/sim.pid" "$out/ctl.pid"
sil/analysis/sil-run tests/sil/smoke.ini $long --out "$out/term" 2>"$out/term.err" &
runpid=$!
spid=$(wait_pid "$out/sim.pid"); cpid=$(cat "$out/ctl.pid")
t1=$(now_ms)
kill -TERM $runpid
wait $runpid; rc=$?
ms=$(( $(now_ms) - t1 ))
[ $rc -eq 143 ] || bad "SIGTERM: exit status $rc, want 143"
[ $ms -lt 5000 ] || bad "SIGTERM: sil-run took $ms ms to end"
gone "$spid" || bad "SIGTERM: the simulator ($spid) still runs"
gone "$cpid" || bad "SIGTERM: the controller ($cpid) still runs"
json "$out/term/run.json" 'r["ok"] is False and r["failed_node"] == "sil-run" and r["error"].startswith("interrupted by SIGTERM") and r["exit_status"] == 143 and r["ticks"] > 0' \
  || bad "SIGTERM: run.json: $(cat "$out/term/run.json")"
# the simulator's partial outputs are consistent: as many rows as ticks
json "$out/term/run.json" 'sum(1 for _ in open(sys.argv[1].replace("run.json", "ticks.csv"))) == r["ticks"] + 1' \
  || bad "SIGTERM: ticks.csv does not hold the run's ticks"

# 4. SIGKILL to sil-run: no node outlives it; the next run into the folder removes the
#    temporary folder it left
rm -f "$out/sim.pid" "$out/ctl.pid"
sil/analysis/sil-run tests/sil/smoke.ini $long --out "$out/kill" 2>"$out/kill.err" &
runpid=$!
spid=$(wait_pid "$out/sim.pid"); cpid=$(cat "$out/ctl.pid")
kill -KILL $runpid
wait $runpid 2>/dev/null
i=0; while { ! gone "$spid" || ! gone "$cpid"; } && [ $i -lt 30 ]; do sleep 0.1; i=$((i + 1)); done
gone "$spid" || { bad "SIGKILL: the simulator ($spid) outlived sil-run"; kill -KILL "$spid" 2>/dev/null; }
gone "$cpid" || { bad "SIGKILL: the controller ($cpid) outlived sil-run"; kill -KILL "$cpid" 2>/dev/null; }
ls -a "$out" | grep -q '^\.kill\.run-' || bad "SIGKILL: no temporary folder left (test assumption)"
sil/analysis/sil-run tests/sil/smoke.ini --set scenario.duration_s=0.5 --set push.start_s=0.1 \
  --out "$out/kill" 2>"$out/kill2.err" || bad "run after SIGKILL failed: $(cat "$out/kill2.err")"
ls -a "$out" | grep -q '^\.kill\.run-' && bad "the SIGKILLed run's temporary folder was not removed"

# 5. the output folder is checked before anything starts
expect2() { want=$1; shift
  msg=$(sil/analysis/sil-run tests/sil/smoke.ini "$@" 2>&1); rc=$?
  [ $rc -eq 2 ] || bad "'$*': exit status $rc, want 2"
  echo "$msg" | grep -qF -- "$want" || bad "'$*': message '$msg' lacks '$want'"; }
rm -f "$out/sim.pid"
expect2 "--out given twice" --out "$out/o1" --out "$out/o2"
: >"$out/afile"
expect2 "exists and is not a folder" --out "$out/afile"
mkdir -p "$out/home"; : >"$out/home/thesis.tex"
expect2 "holds files that are not a run's (thesis.tex)" --out "$out/home"
[ -e "$out/home/thesis.tex" ] || bad "a foreign folder's file was removed"
[ ! -e "$out/o1" ] && [ ! -e "$out/o2" ] || bad "a rejected run created an output folder"
[ ! -e "$out/sim.pid" ] || bad "a node was started for a rejected output folder"
# a run folder the report has read (metrics.json beside the outputs) is still a run's: make sil
# reruns into it when a scenario changes
: >"$out/kill/metrics.json"
sil/analysis/sil-run tests/sil/smoke.ini --set scenario.duration_s=0.5 --set push.start_s=0.1 \
  --out "$out/kill" 2>"$out/rerun.err" || bad "rerun into a reported run folder refused: $(cat "$out/rerun.err")"
[ ! -e "$out/kill/metrics.json" ] || bad "the older run's metrics.json survived the rerun"
[ $fails -eq 0 ] || exit 1
echo "supervise: ok (killed simulator, stopped controller, SIGTERM, SIGKILL, output folder checks)"
