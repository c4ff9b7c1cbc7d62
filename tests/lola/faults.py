"""Packet faults against the robot program (nao-cpg-lola) behind the bench's LoLA endpoint
(sil-lola --bench: a standing robot, no simulator), each checked against what
docs/integration.md says the program does:

  garbled / missing key  the packet is answered with the last command (held, no telemetry),
                         the next good packet reports the gap (CTL_ERR_SEQ_SKIP = 4)
  short                  no answer; dropped when the next packet comes; that one reports the gap
  late (< packet timeout) answered late, nothing else
  late (> packet timeout) limp: stiffness 0 from the timeout on, latched; exit 3
  bad ticks > fault_hold_s limp at the first one beyond (3 held at 12 ms, 4 at 10 ms)
  stop (SIGTERM)         the stiffness ramps from 1 to 0 over 1 s, positions held; exit 0
  --dry-run              nothing is written to LoLA; the controller still runs (telemetry)

usage: faults.py SIL_LOLA PROGRAM WORKDIR
"""
import csv
import json
import os
import subprocess
import sys

SIL_LOLA, PROG, WORK = sys.argv[1:4]
os.makedirs(WORK, exist_ok=True)
failures = []
SKIP = 4


def check(cond, what):
    print("faults: %-4s %s" % ("ok" if cond else "FAIL", what))
    if not cond:
        failures.append(what)


def run(name, ticks, *args):
    csvp, rep = os.path.join(WORK, name + ".csv"), os.path.join(WORK, name + ".json")
    cmd = [SIL_LOLA, "--program", PROG, "--bench", str(ticks), "--quiet", "--ticks-csv", csvp,
           "--report", rep, "--set", "lola.packet_timeout_s=0.5"] + list(args)
    p = subprocess.run(cmd, capture_output=True, text=True)
    with open(os.path.join(WORK, name + ".err"), "w") as f:
        f.write(p.stderr)
    rows = [dict((k, float(v)) for k, v in r.items()) for r in csv.DictReader(open(csvp))]
    return rows, json.load(open(rep)), p.stderr


def held(r):   # answered with the last command: no telemetry came with it
    return r["answered"] == 1 and r["status"] == -2


def normal(r):
    return r["answered"] == 1 and r["status"] >= 0


rows, rep, _ = run("clean", 300)
tick_s = rep["tick_us"] * 1e-6
hold = int(0.036 / tick_s + 0.5)          # lola.fault_hold_s in ticks
ramp = int(1.0 / tick_s + 0.5)            # lola.ramp_up_s, ramp_down_s in ticks
check(all(normal(r) and r["status"] == 0 for r in rows), "no fault: every packet answered, status 0")
check(all(abs(rows[k]["leg_stiffness"] - min(1.0, (k + 1) / ramp)) < 1e-5 for k in range(len(rows))),
      "stiffness ramp: (k+1)/%d on answer k, then 1" % ramp)
check(rep["program_exit"] == 0 and rep["stiffness"]["ramp_down_monotonic_to_zero"]
      and rep["stiffness"]["ramp_down_answers"] in (ramp, ramp + 1),
      "SIGTERM at the end: ramped down to 0 in %d answers, exit 0" % rep["stiffness"]["ramp_down_answers"])

for kind in ("garbled@150", "missing@150", "missing@150:Position", "missing@150:Angles"):
    rows, rep, _ = run(kind.replace("@", "_").replace(":", "_"), 300, "--fault", kind)
    check(held(rows[150]) and normal(rows[151]) and rows[151]["status"] == SKIP and rows[152]["status"] == 0
          and all(normal(r) for r in rows[152:]) and rep["program_exit"] == 0,
          "%s: held, the next one reports the gap, then as before" % kind)

rows, rep, _ = run("short", 300, "--fault", "short@150")
check(rows[150]["answered"] == 0 and normal(rows[151]) and rows[151]["status"] == SKIP
      and all(normal(r) for r in rows[152:]), "short@150: no answer, dropped at the next packet, which reports the gap")

rows, rep, _ = run("garbled_hold", 300, "--fault", "garbled@150x%d" % hold)
check(all(held(rows[k]) and rows[k]["leg_stiffness"] == 1.0 for k in range(150, 150 + hold))
      and normal(rows[150 + hold]) and rows[150 + hold]["leg_stiffness"] == 1.0,
      "%d garbled packets in a row (lola.fault_hold_s): held at full stiffness, then on" % hold)
rows, rep, _ = run("garbled_limp", 300, "--fault", "garbled@150x%d" % (hold + 1))
limp_from = 150 + hold
check(all(held(rows[k]) and rows[k]["leg_stiffness"] == 1.0 for k in range(150, limp_from))
      and all(r["answered"] == 1 and r["leg_stiffness"] == 0.0 for r in rows[limp_from:])
      and rep["program_exit"] == 3,
      "%d garbled in a row: limp at the %d-th, latched to the end, exit 3" % (hold + 1, hold + 1))

rows, rep, _ = run("late_ok", 300, "--fault", "late@150:0.2")
check(all(normal(r) for r in rows) and min(r["leg_stiffness"] for r in rows[150:]) == 1.0,
      "late@150 by 0.2 s (< lola.packet_timeout_s 0.5): answered, nothing else")
rows, rep, err = run("late_limp", 300, "--fault", "late@150:1.0")
check(all(r["leg_stiffness"] == 0.0 for r in rows[150:] if r["answered"]) and rep["program_exit"] == 3
      and "no packet from LoLA" in err, "late@150 by 1 s (> 0.5): limp, latched, exit 3")

rows, rep, _ = run("stop", 300, "--fault", "stop@150")
# SIGTERM is sent with packet 150; whether the program sees it before answering that packet
# or the next one is up to the scheduler (an idle host: the next), so the ramp starts at 150
# or 151, and runs exactly ramp answers from there
k0 = next((k for k in range(150, len(rows)) if held(rows[k])), len(rows))
down = [r["leg_stiffness"] for r in rows[k0:k0 + ramp]]
check(k0 <= 151 and len(down) == ramp and all(held(rows[k]) for k in range(k0, k0 + ramp)) and
      all(abs(down[i] - (1 - (i + 1) / ramp)) < 1e-5 for i in range(ramp)) and rep["program_exit"] == 0,
      "stop@150 (SIGTERM): positions held, stiffness 1 -> 0 over %d answers from packet %d, exit 0"
      % (ramp, k0))

rows, rep, _ = run("dry", 60, "--program-arg", "--dry-run", "--answer-timeout-s", "0.01")
check(all(r["answered"] == 0 and r["status"] >= 0 for r in rows) and rep["program_exit"] == 0,
      "--dry-run: nothing written to LoLA, the controller runs (telemetry of every tick)")

print("faults: %d failed" % len(failures))
sys.exit(1 if failures else 0)
