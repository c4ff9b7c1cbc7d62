#!/usr/bin/python3
"""sil-bench (make bench): the SIL real-time factor of a 10 s paper scenario in both transport
modes (two processes over LCM udpm in a private namespace; one process over memq://, --inproc)
on every plant (reference, the default; webots; motor), with the per-tick split: physics (MuJoCo
steps and the sensor emulation), transport (round trip minus ctl_step), ctl_step, and MuJoCo's
own stage timers. Writes OUT/<plant>_<mode>/ (each a run folder) and OUT/bench.json; prints
one row per case, the udpm round trip hop by hop (run.json transport_hops_us, median and 99th
percentile over the run's ticks; docs/sil.md "Round trip"), and the load average while
measuring.

usage: sil_bench.py [--out build/sil-bench] [--duration-s 10] [--repeat N]
Environment: SIL_BIN_DIR, SIL_SCENE (as sil-run). Debian's python3, standard library only.
"""
import argparse
import json
import os
import subprocess
import sys

from nao_sil import layout
from nao_sil.layout import ROOT
SCENARIO = os.path.join(layout.SCENARIO_DIR, "ds_push_x_cpg.ini")
CASES = [(plant, mode) for plant in ("reference", "webots", "motor") for mode in ("udpm", "inproc")]


def run_case(out, plant, mode, duration_s):
    d = os.path.join(out, "%s_%s" % (plant, mode))
    cmd = layout.command("sil-run") + [SCENARIO, "--set", "scenario.duration_s=%g" % duration_s,
           "--set", "model.profile=%s" % plant, "--out", d] + (["--inproc"] if mode == "inproc" else [])
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, universal_newlines=True)
    if r.returncode != 0:
        sys.exit("sil-bench: %s %s failed: %s" % (plant, mode, r.stderr.strip()))
    with open(layout.in_run(d, layout.RUN_JSON)) as f:
        j = json.load(f)
    n = max(1, j["ticks"])
    w = j["wall_time_s"]
    us = lambda s: (s or 0.0) * 1e6 / n  # noqa: E731
    return {"plant": plant, "mode": mode, "real_time_factor": j["real_time_factor"],
            "loop_s": w["loop"], "physics_us_per_tick": us(w["physics"]),
            "transport_us_per_tick": us(w["lcm"]), "ctl_step_us_per_tick": us(w["controller"]),
            "bench_us_per_tick": us(w["bench"]), "mujoco_us_per_tick": j["physics_us_per_tick"],
            "transport_hops_us": j.get("transport_hops_us")}


# The udpm round trip in the order a tick runs: (label, hop, its split, the sender's sendmsg).
HOPS = [("sensor sim->ctl", "sensor_to_ctl", ("sensor_to_kernel", "sensor_kernel_to_handler"), "sensor_publish"),
        ("ctl node (incl. ctl_step)", "ctl_handler_to_publish", None, "ctl_step"),
        ("command ctl->sim", "command_to_sim", ("command_to_kernel", "command_kernel_to_handler"), "command_publish"),
        ("sim wakes", "command_to_return", None, None),
        ("telemetry wait after the step", "telemetry_wait", None, None)]


def hop_lines(h):
    """The round trip's hops, p50 (p99) in us, one line per hop."""
    def f(name):
        v = h.get(name)
        return "%.0f (%.0f)" % (v["p50"], v["p99"]) if v else "-"
    out = ["round trip %s us, p50 (p99) over the run's ticks:" % f("round_trip")]
    for label, name, split, extra in HOPS:
        more = ""
        if split:
            more = "= to the receiver's socket %s + LCM receive thread to our handler %s; sender " \
                   "in sendmsg %s" % (f(split[0]), f(split[1]), f(extra))
        elif extra:
            more = "ctl_step %s" % f(extra)
        out.append("%-30s %-12s %s" % (label, f(name), more))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "sil-bench"))
    ap.add_argument("--duration-s", type=float, default=10.0)
    ap.add_argument("--repeat", type=int, default=1, help="runs per case (the best is reported)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    load0 = os.getloadavg()[0]
    rows = []
    for plant, mode in CASES:
        best = None
        for _ in range(max(1, a.repeat)):
            r = run_case(a.out, plant, mode, a.duration_s)
            if best is None or r["real_time_factor"] > best["real_time_factor"]:
                best = r
        rows.append(best)
    load1 = os.getloadavg()[0]
    print("sil-bench: %g s of ds_push_x_cpg per case, best of %d; per tick (10 ms of simulated time):"
          % (a.duration_s, a.repeat))
    print("  %-7s %-7s %8s %10s %10s %9s %8s   MuJoCo: %s" % (
        "plant", "mode", "RTF", "physics", "transport", "ctl_step", "bench",
        "step = collision + constraint_solve + ... (us/tick)"))
    for r in rows:
        m = r["mujoco_us_per_tick"]
        print("  %-7s %-7s %7.1fx %8.0f us %8.0f us %6.1f us %5.0f us   step %.0f: collision %.0f, "
              "make_constraints %.0f, constraint_solve %.0f, kinematics+inertia %.0f, velocity %.0f "
              "(%g steps/tick)" % (
                  r["plant"], r["mode"], r["real_time_factor"], r["physics_us_per_tick"],
                  r["transport_us_per_tick"], r["ctl_step_us_per_tick"], r["bench_us_per_tick"],
                  m["step"], m["collision"], m["make_constraints"], m["constraint_solve"],
                  m["kinematics"] + m["inertia"], m["velocity"], m["steps_per_tick"]))
        if r["mode"] == "udpm" and r.get("transport_hops_us"):
            for line in hop_lines(r["transport_hops_us"]):
                print("      " + line)
    print("sil-bench: machine load average (1 min) %.2f before, %.2f after, on %d cores"
          % (load0, load1, os.cpu_count() or 1))
    tmp = os.path.join(a.out, "bench.json.tmp")
    with open(tmp, "w") as f:
        json.dump({"duration_s": a.duration_s, "repeat": a.repeat, "loadavg_1min": [load0, load1],
                   "cases": rows}, f, indent=1)
        f.write("\n")
    os.replace(tmp, os.path.join(a.out, "bench.json"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
