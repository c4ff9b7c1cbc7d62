#!/usr/bin/python3
"""Physics metrics of one SIL run: ticks.csv + run.json -> metrics.json.

usage: metrics.py RUN_DIR [--out FILE] [--allow-failed]     (default RUN_DIR/metrics.json)
       metrics.py --ticks ticks.csv --run-json run.json --out metrics.json [--allow-failed]

A failed run (run.json "ok": false: interrupted, a node failed, ...) is refused with exit
status 2 naming the run: its ticks stop wherever the failure stopped it, so its metrics are
no result; --allow-failed scores it anyway (metrics.json keeps "bench_ok": false).

Definitions (docs/results.md repeats them):
- Push interval [push_start_s, push_end_s): from run.json's scenario echo when present,
  else from the ticks where the logged push force is non-zero (end = last such tick + dt).
  With several pushes it is the first one's; the ticks' push force (the sum of them all) is
  checked against the first start and the last end.
- Torso angles are unwrapped (no 2 pi jumps when a falling robot rolls over).
- Pre-push posture: mean torso roll and pitch over the PRE_PUSH_S = 0.5 s before the push.
  All angles below are relative to it.
- Push direction u = unit vector of the mean horizontal push force; the push axis is the
  larger of its components (x or y). The lean along the push is
      lean(t) = u_x * dpitch(t) - u_y * droll(t)
  because, with the torso angles as ZYX Euler angles (roll about x, then pitch about y),
  positive pitch tilts the torso's z axis toward +x and positive roll toward -y.
- backward_swing_rad: min of lean(t) for t >= push start (negative: a swing against the
  push; for a +x push it is the most negative relative pitch). backward_swing_mag_rad =
  max(0, -backward_swing_rad). forward_lean_rad: max of lean(t) for t >= push start.
- Extremes of relative pitch and roll, of the lean and of the ZMP: over t >= push start,
  and for a run that fell only up to the fall time (after it the angles say nothing about
  balance, and near pitch = pi/2 the Euler roll flips).
- settle_time_s: time after the push end until the body angle (both relative roll and
  relative pitch) stays within SETTLE_TOL_RAD = 0.01 rad to the end of the log: 0 if it
  never leaves the band after the push end, null if it is outside at the end of the log or
  the robot fell.
- cpg_peak_*: signed CPG output with the largest magnitude per axis (normalised output).
- fall_direction: for a fall, whether the lean at the fall time is mostly along the push
  ("with the push"), against it, or across it.
- Lockstep and speed figures are copied from run.json (the simulator measures them).
Exit status 2 with a message naming the file and the problem on bad input; the output is
written to a temporary file and renamed, so it is never half-written.
"""

import argparse
import json
import math
import sys

from nao_sil import pyneeds
pyneeds.require("numpy")
import numpy as np  # noqa: E402

from nao_sil import layout, runfolder
from nao_sil.runfolder import InputError, lookup, as_bool, as_float_or_none  # noqa: E402

PRE_PUSH_S = 0.5
SETTLE_TOL_RAD = 0.01
TOUCHDOWN_FORCE_N = 2.0     # swing-foot normal force taken as ground contact, unless
                            # run.json gives the bench's own (scenario.bench.touchdown_n)
PUSH_FORCE_EPS_N = 1e-6
PUSH_TIME_TOL_TICKS = 2.5   # run.json and ticks.csv push timing must agree this closely


def _scenario(run, where):
    """Scenario echo from run.json: name, support, cpg flag, push timing and force."""
    sc = lookup(run, "scenario", default={})
    if not isinstance(sc, dict):
        raise InputError("%s: key 'scenario' is not an object" % where)
    cpg_raw = lookup(run, "scenario.cpg", "scenario.cpg_enabled", "scenario.cpg_on",
                     "cpg", "cpg_enabled", where=where)
    out = {
        "name": lookup(run, "scenario.name", "name", "scenario_name", default=None),
        "support": lookup(run, "scenario.support", "support", default=None),
        "cpg": as_bool(cpg_raw, where, "scenario.cpg"),
    }
    start = lookup(run, "scenario.push.start_s", "scenario.push_start_s", "push.start_s",
                   "push_start_s", default=None)
    dur = lookup(run, "scenario.push.duration_s", "scenario.push_duration_s",
                 "push.duration_s", "push_duration_s", default=None)
    out["push_start_s"] = as_float_or_none(start, where, "scenario.push.start_s")
    out["push_duration_s"] = as_float_or_none(dur, where, "scenario.push.duration_s")
    force = lookup(run, "scenario.push.force_n", "scenario.push_force_n", "push.force_n",
                   "push_force_n", default=None)
    if isinstance(force, (int, float)) and not isinstance(force, bool):
        force = [float(force)]
    if force is not None and (not isinstance(force, list) or
                              not all(isinstance(v, (int, float)) for v in force)):
        raise InputError("%s: key 'scenario.push.force_n' is not a number or list" % where)
    out["push_force_n"] = force
    pushes = lookup(run, "scenario.pushes", default=None)
    out["pushes"] = []   # (start_s, duration_s) of every push (sil-sim's run.json lists them)
    if isinstance(pushes, list):
        for i, p in enumerate(pushes):
            st = as_float_or_none(p.get("start_s") if isinstance(p, dict) else None, where,
                                  "scenario.pushes[%d].start_s" % i)
            du = as_float_or_none(p.get("duration_s") if isinstance(p, dict) else None, where,
                                  "scenario.pushes[%d].duration_s" % i)
            if st is not None and du is not None:
                out["pushes"].append((st, du))
    site = lookup(run, "scenario.push.site", default=None)
    out["push_site"] = site if isinstance(site, str) else None
    model = lookup(run, "scenario.model", default=None)
    out["plant"] = None
    if isinstance(model, dict) and isinstance(model.get("profile"), str):
        k = model.get("stiffness_scale", 1)
        out["plant"] = "%s servo%s, %s sole" % (
            model["profile"], "" if k == 1 else " x%g stiffness" % k, model.get("sole", "?"))
    if isinstance(out["support"], (int, float)) and not isinstance(out["support"], bool):
        out["support"] = runfolder.SUPPORT_NAMES.get(int(out["support"]), str(out["support"]))
    return out


def _rel_index(t, t0):
    return int(np.searchsorted(t, t0 - 1e-9))


def settle_time(t, dev, t_end, tol=SETTLE_TOL_RAD):
    """Seconds after t_end until |dev| stays <= tol to the end; None if it never does."""
    i0 = _rel_index(t, t_end)
    if i0 >= t.size:
        return None
    outside = np.nonzero(np.abs(dev[i0:]) > tol)[0]
    if outside.size == 0:
        return 0.0
    last = i0 + int(outside[-1])
    if last + 1 >= t.size:
        return None
    return float(t[last + 1] - t_end)


def _push_interval(t, dt, ticks, sc, ticks_path, warnings):
    """(push start, push end, the ticks with a push force, its magnitude): from run.json's
    scenario echo when it has one (checked against the logged force), else from the force."""
    fx, fy, fz = ticks["push_fx_n"], ticks["push_fy_n"], ticks["push_fz_n"]
    mag = np.sqrt(fx * fx + fy * fy + fz * fz)
    on = np.nonzero(mag > PUSH_FORCE_EPS_N)[0]
    if on.size:
        tick_start, tick_end = float(t[on[0]]), float(t[on[-1]] + dt)
    else:
        tick_start = tick_end = None
    if sc["push_start_s"] is not None and sc["push_duration_s"] is not None:
        push_start = sc["push_start_s"]
        push_end = push_start + sc["push_duration_s"]
        if tick_start is None:
            raise InputError("%s: run.json schedules a push at %.3f s but no tick logs a "
                             "push force" % (ticks_path, push_start))
        tol = PUSH_TIME_TOL_TICKS * dt
        # ticks.csv logs the sum of every push: it is on from the first start to the last end
        on_start, on_end = push_start, push_end
        for p in sc["pushes"]:
            on_start, on_end = min(on_start, p[0]), max(on_end, p[0] + p[1])
        if abs(tick_start - on_start) > tol or abs(tick_end - on_end) > tol:
            warnings.append("push in ticks.csv (%.3f..%.3f s) differs from run.json "
                            "(%.3f..%.3f s)" % (tick_start, tick_end, on_start, on_end))
    elif tick_start is not None:
        push_start, push_end = tick_start, tick_end
    else:
        raise InputError("%s: no push: no tick has a non-zero push force and run.json has "
                         "no scenario.push.start_s/duration_s" % ticks_path)
    return push_start, push_end, on, mag


def _pre_push(t, push_start, ticks_path):
    """The ticks of the PRE_PUSH_S before the push (the reference posture)."""
    if push_start - PRE_PUSH_S < t[0] - 1e-9:
        raise InputError("%s: the log starts at %.3f s, less than %.1f s before the push at "
                         "%.3f s" % (ticks_path, t[0], PRE_PUSH_S, push_start))
    pre = (t >= push_start - PRE_PUSH_S - 1e-9) & (t < push_start - 1e-9)
    if not np.any(pre):
        raise InputError("%s: no tick in the %.1f s before the push" % (ticks_path, PRE_PUSH_S))
    return pre


def _push_direction(ticks, on, mag, ticks_path):
    """(peak force [x, y, z], unit horizontal direction ux, uy, axis "x" or "y")."""
    fx, fy, fz = ticks["push_fx_n"], ticks["push_fy_n"], ticks["push_fz_n"]
    if on.size:
        mfx, mfy = float(np.mean(fx[on])), float(np.mean(fy[on]))
        peak = int(on[np.argmax(mag[on])])
        force_peak = [float(fx[peak]), float(fy[peak]), float(fz[peak])]
    else:
        mfx = mfy = 0.0
        force_peak = [0.0, 0.0, 0.0]
    h = math.hypot(mfx, mfy)
    if h < PUSH_FORCE_EPS_N:
        raise InputError("%s: the push has no horizontal component" % ticks_path)
    ux, uy = mfx / h, mfy / h
    return force_peak, ux, uy, "x" if abs(ux) >= abs(uy) else "y"


def _outcome(run, run_path):
    """(fell, fell time, touchdown, touchdown time) as run.json states them."""
    fell = as_bool(lookup(run, "fell", where=run_path), run_path, "fell")
    fell_time = as_float_or_none(lookup(run, "fell_time_s", "fell_time", "fall_time_s",
                                        default=None), run_path, "fell_time_s")
    td = as_bool(lookup(run, "swing_foot_touchdown", where=run_path), run_path,
                 "swing_foot_touchdown")
    td_time = as_float_or_none(lookup(run, "swing_foot_touchdown_time_s",
                                      "swing_foot_touchdown_time", "touchdown_time_s",
                                      default=None), run_path, "swing_foot_touchdown_time_s")
    return fell, fell_time, td, td_time


def _support(t, ticks, run, sc, push_start):
    """The support ("double", "left", "right" or None): the scenario's, else the swing foot's
    other side, else the controller's support at the push."""
    support = sc["support"]
    if support is None:
        sw = lookup(run, "swing_foot", default=None)
        support = {"right": "left", "left": "right"}.get(sw)
    if support is None and "support" in ticks:
        i = min(_rel_index(t, push_start), t.size - 1)
        support = runfolder.SUPPORT_NAMES.get(int(ticks["support"][i]), None)
    return support


def _touchdown_from_forces(t, ticks, run, run_path, after, swing_foot, td, warnings):
    """(touchdown, its time) from the swing foot's force after the push start (None, None in
    double support); a warning when it disagrees with run.json."""
    td_n = as_float_or_none(lookup(run, "scenario.bench.touchdown_n", default=None), run_path,
                            "scenario.bench.touchdown_n")
    td_n = TOUCHDOWN_FORCE_N if td_n is None else td_n
    if swing_foot is None:
        return None, None
    fzs = ticks["rfoot_fz_n" if swing_foot == "right" else "lfoot_fz_n"]
    hit = np.nonzero(after & (fzs > td_n))[0]
    td_forces = bool(hit.size)
    td_forces_time = float(t[hit[0]]) if hit.size else None
    if td_forces != td:
        warnings.append("run.json swing_foot_touchdown=%s but the %s foot force %s "
                        "%.1f N after the push start" % (
                            td, swing_foot, "exceeds" if td_forces else "never exceeds",
                            td_n))
    return td_forces, td_forces_time


def _fall_direction(t, fell, fell_time, ux, uy, dpitch, droll, lean):
    """With, against or across the push: the lean at the fall; None without a fall time."""
    if not (fell and fell_time is not None):
        return None
    k = min(_rel_index(t, fell_time), t.size - 1)
    side = uy * dpitch[k] + ux * droll[k]   # lean across the push (sign irrelevant)
    if abs(lean[k]) >= abs(side):
        return "with the push" if lean[k] > 0 else "against the push"
    return "across the push"


def _signed_peak(t, a, w=None):
    """(the value of largest magnitude, its time), over the ticks w (all by default)."""
    tt = t if w is None else t[w]
    a = a if w is None else a[w]
    i = int(np.argmax(np.abs(a)))
    return float(a[i]), float(tt[i])


def compute(ticks, run, ticks_path=layout.TICKS_CSV, run_path=layout.RUN_JSON):
    t = ticks["t_s"]
    dt = float(np.median(np.diff(t)))
    sc = _scenario(run, run_path)
    warnings = []
    push_start, push_end, on, mag = _push_interval(t, dt, ticks, sc, ticks_path, warnings)
    pre = _pre_push(t, push_start, ticks_path)
    force_peak, ux, uy, axis = _push_direction(ticks, on, mag, ticks_path)

    # Unwrapped: a robot that falls and rolls over crosses roll = +-pi; without this the
    # angle would jump by 2 pi instead of growing.
    pitch = np.unwrap(ticks["torso_pitch_rad"])
    roll = np.unwrap(ticks["torso_roll_rad"])
    pitch0 = float(np.mean(pitch[pre]))
    roll0 = float(np.mean(roll[pre]))
    dpitch = pitch - pitch0
    droll = roll - roll0
    lean = ux * dpitch - uy * droll
    after = t >= push_start - 1e-9

    fell, fell_time, td, td_time = _outcome(run, run_path)
    # After a fall the torso angles say nothing about balance (and near pitch = pi/2 the
    # Euler roll flips): the extremes stop at the fall.
    window = after & (t <= fell_time + 1e-9) if (fell and fell_time is not None) else after
    if not np.any(window):
        window = after

    support = _support(t, ticks, run, sc, push_start)
    swing_foot = {"left": "right", "right": "left"}.get(support)
    td_forces, td_forces_time = _touchdown_from_forces(t, ticks, run, run_path, after,
                                                       swing_foot, td, warnings)
    fall_dir = _fall_direction(t, fell, fell_time, ux, uy, dpitch, droll, lean)

    m = {
        "generated_by": "sil/analysis/nao_sil/report/metrics.py",
        "inputs": {"ticks": ticks_path, "run_json": run_path},
        "scenario": sc["name"],
        "cpg": sc["cpg"],
        "support": support,
        "plant": sc["plant"],
        "swing_foot": swing_foot,
        "push_start_s": push_start,
        "push_end_s": push_end,
        "push_force_peak_n": force_peak,
        "push_site": sc["push_site"],
        "push_direction": [ux, uy],
        "push_axis": axis,
        "dt_s": dt,
        "t_end_s": float(t[-1]),
        "fell": fell,
        "fell_time_s": fell_time,
        "fall_direction": fall_dir,
        "swing_foot_touchdown": td,
        "swing_foot_touchdown_time_s": td_time,
        "swing_foot_touchdown_from_forces": td_forces,
        "swing_foot_touchdown_from_forces_time_s": td_forces_time,
        "pre_push_pitch_rad": pitch0,
        "pre_push_roll_rad": roll0,
    }
    m.update(_motion(t, ticks, window, pre, dpitch, droll, lean, fell, push_end))
    m.update(_bench(ticks, run))
    m["warnings"] = warnings
    return m


def _motion(t, ticks, window, pre, dpitch, droll, lean, fell, push_end):
    """The body's motion after the push (up to a fall: window): the angles' extremes, the
    settle time, the ZMP's range, the CPG output's and the contact force's peaks."""
    def ext(a, fn):
        return float(fn(a[window]))

    cpgx, cpgx_t = _signed_peak(t, ticks["cpg_x"])
    cpgy, cpgy_t = _signed_peak(t, ticks["cpg_y"])
    # eq. 13 before the dead zone and the saturation (N), and the saturated feed, from the
    # push on and up to a fall (after it the contact force means nothing)
    fcx, _ = _signed_peak(t, ticks["fc_raw_x_n"], window)
    fcy, _ = _signed_peak(t, ticks["fc_raw_y_n"], window)
    feedx, _ = _signed_peak(t, ticks["fc_x_n"], window)
    feedy, _ = _signed_peak(t, ticks["fc_y_n"], window)
    return {
        "pitch_rel_min_rad": ext(dpitch, np.min),
        "pitch_rel_max_rad": ext(dpitch, np.max),
        "roll_rel_min_rad": ext(droll, np.min),
        "roll_rel_max_rad": ext(droll, np.max),
        "forward_lean_rad": ext(lean, np.max),
        "forward_lean_time_s": float(t[window][int(np.argmax(lean[window]))]),
        "backward_swing_rad": ext(lean, np.min),
        "backward_swing_time_s": float(t[window][int(np.argmin(lean[window]))]),
        "backward_swing_mag_rad": max(0.0, -ext(lean, np.min)),
        "settle_tol_rad": SETTLE_TOL_RAD,
        "settle_time_s": None if fell else settle_time(
            t, np.maximum(np.abs(dpitch), np.abs(droll)), push_end),
        "pre_push_zmp_x_m": float(np.mean(ticks["zmp_x_m"][pre])),
        "pre_push_zmp_y_m": float(np.mean(ticks["zmp_y_m"][pre])),
        "zmp_x_min_m": ext(ticks["zmp_x_m"], np.min),
        "zmp_x_max_m": ext(ticks["zmp_x_m"], np.max),
        "zmp_y_min_m": ext(ticks["zmp_y_m"], np.min),
        "zmp_y_max_m": ext(ticks["zmp_y_m"], np.max),
        "cpg_peak_x": cpgx,
        "cpg_peak_x_time_s": cpgx_t,
        "cpg_peak_y": cpgy,
        "cpg_peak_y_time_s": cpgy_t,
        "cpg_peak_abs": max(abs(cpgx), abs(cpgy)),
        "contact_force_peak_x_n": fcx,
        "contact_force_peak_y_n": fcy,
        "feed_force_peak_x_n": feedx,
        "feed_force_peak_y_n": feedy,
    }


def _bench(ticks, run):
    """The bench's side: controller errors, sequence gaps, lockstep and speed (run.json's)."""
    seq = ticks["seq"]
    seq_gaps = int(np.count_nonzero(np.diff(seq) != 1.0))
    missed = lookup(run, "ticks_missed", "missed_ticks", "lockstep.ticks_missed",
                    "lockstep.missed_ticks", "lockstep_missed_ticks", default=None)
    lock_err = lookup(run, "lockstep_errors", "lockstep.errors", "lockstep_error_count",
                      default=None)
    rtf = lookup(run, "real_time_factor", "rtf", "timing.real_time_factor", default=None)
    return {
        "status_error_ticks": int(np.count_nonzero(ticks["status"] != 0.0)),
        "seq_gaps": seq_gaps,
        "ticks_missed": missed,
        "lockstep_errors": lock_err,
        "real_time_factor": rtf,
        "timing": lookup(run, "wall_time_s", "timing", default=None),
        "bench_ok": lookup(run, "ok", default=None),
        "bench_error": lookup(run, "error", default=None),
    }


def refuse_failed(run, run_dir):
    """InputError for a run that run.json says failed (ok: false): its ticks end wherever the
    failure stopped it, so its metrics are no result."""
    if lookup(run, "ok", default=None) is False:
        err = lookup(run, "error", default=None)
        raise InputError("%s: run.json says the run failed (ok: false%s): its metrics are no "
                         "result (metrics.py --allow-failed scores it anyway)" % (
                             run_dir, ": %s" % err if isinstance(err, str) and err else ""))


def load_dir(run_dir, allow_failed=False):
    """(ticks, metrics) of one run folder (RUN_DIR/run.json and RUN_DIR/ticks.csv). A failed
    run (run.json ok: false) is an InputError unless allow_failed."""
    tp = layout.in_run(run_dir, layout.TICKS_CSV)
    rp = layout.in_run(run_dir, layout.RUN_JSON)
    run = runfolder.read_run_json(rp)
    if not allow_failed:
        refuse_failed(run, run_dir)
    ticks = runfolder.read_ticks(tp)
    return ticks, compute(ticks, run, tp, rp)


def compute_dir(run_dir, allow_failed=False):
    return load_dir(run_dir, allow_failed)[1]


def write_metrics(m, path):
    runfolder.atomic_write_text(path, json.dumps(m, indent=2, sort_keys=False) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser(description="SIL run metrics (metrics.json)")
    ap.add_argument("run_dir", nargs="?")
    ap.add_argument("--ticks")
    ap.add_argument("--run-json")
    ap.add_argument("--out")
    ap.add_argument("--allow-failed", action="store_true",
                    help="score a run that run.json says failed (ok: false)")
    a = ap.parse_args(argv)
    try:
        if a.run_dir:
            m = compute_dir(a.run_dir, a.allow_failed)
            out = a.out or layout.in_run(a.run_dir, layout.METRICS_JSON)
        elif a.ticks and a.run_json and a.out:
            run = runfolder.read_run_json(a.run_json)
            if not a.allow_failed:
                refuse_failed(run, a.run_json)
            m = compute(runfolder.read_ticks(a.ticks), run, a.ticks, a.run_json)
            out = a.out
        else:
            ap.error("give RUN_DIR, or --ticks, --run-json and --out")
        write_metrics(m, out)
    except InputError as e:
        print("metrics: %s" % e, file=sys.stderr)
        return 2
    for w in m["warnings"]:
        print("metrics: warning: %s" % w, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
