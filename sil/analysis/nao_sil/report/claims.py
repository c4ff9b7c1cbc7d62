"""The paper's claims and the verdicts on a pair of runs (without / with the CPG), from their
metrics (sil/analysis/nao_sil/report/metrics.py): the plant's calibration criteria on the
baselines, the double- and single-support claims, and whether the CPG made an extra push's
outcome or motion worse. Each claim is (text, holds, numbers). sil-sweep and sil-tune judge
their runs with the same functions (through nao_sil.report.report, which re-exports them).
"""

def fmt(v, unit="", digits=3):
    if v is None:
        return "never"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return ("%." + str(digits) + "f%s") % (v, unit)
    return "%s%s" % (v, unit)




def swing_settle_cells(a, b):
    """Table cells 'backward swing a / b (rad)' and 'settle a / b (s)'; a or b may be None.
    The backward swing is its size (backward_swing_mag_rad, >= 0), as in the sweep's summary."""
    return ("%.4f / %.4f" % (a["backward_swing_mag_rad"] if a is not None else float("nan"),
                             b["backward_swing_mag_rad"] if b is not None else float("nan")),
            "%s / %s" % (fmt(a["settle_time_s"], "", 2) if a is not None else "-",
                         fmt(b["settle_time_s"], "", 2) if b is not None else "-"))


def outcome(m):
    """'stayed up', or the fall and the swing-foot touchdown in time order."""
    events = []
    if m["fell"]:
        t = m["fell_time_s"]
        events.append((t if t is not None else float("inf"),
                       "fell" + ("" if t is None else " at %.2f s" % t)))
    if m["swing_foot_touchdown"]:
        t = m["swing_foot_touchdown_time_s"]
        events.append((t if t is not None else float("inf"),
                       "%s foot down" % (m["swing_foot"] or "swing") +
                       ("" if t is None else " at %.2f s" % t)))
    return ", ".join(e[1] for e in sorted(events)) if events else "stayed up"


# The calibration criteria of the default plant (docs/calibration.md §0, written before any
# controller run on it was judged): the paper's baseline angles and the 30 % band around them.
CAL_DS_LEAN_RAD = 0.10
CAL_DS_SWING_RAD = 0.13
CAL_TOL = 0.30


def calibration(no_ds, no_ss):
    """The baselines (runs without the CPG) against the written criteria."""
    lean, swing = no_ds["forward_lean_rad"] or 0.0, no_ds["backward_swing_mag_rad"] or 0.0
    ok = (not no_ds["fell"] and abs(lean - CAL_DS_LEAN_RAD) <= CAL_TOL * CAL_DS_LEAN_RAD and
          abs(swing - CAL_DS_SWING_RAD) <= CAL_TOL * CAL_DS_SWING_RAD and
          no_ds["settle_time_s"] is not None)
    foot = no_ss["swing_foot"] or "swing"
    return [("calibration: the double-support baseline leans and swings back within 30 % of "
             "+0.10 / -0.13 rad, then settles", ok,
             "lean %+.3f rad, swing %+.3f rad, %s, settles %s" % (
                 lean, -swing, outcome(no_ds), fmt(no_ds["settle_time_s"], " s", 2))),
            ("calibration: the single-support baseline puts the %s foot down and does not fall" % foot,
             bool(no_ss["swing_foot_touchdown"]) and not no_ss["fell"], outcome(no_ss))]


def claims_ds(no, yes):
    """Double-support claims; no/yes are the metrics without/with the CPG."""
    out = []
    out.append(("double support: the robot stays up in both runs",
                not no["fell"] and not yes["fell"],
                "without CPG: %s; with CPG: %s" % (outcome(no), outcome(yes))))
    b0, b1 = no["backward_swing_mag_rad"], yes["backward_swing_mag_rad"]
    # Vacuous cases do not count: a baseline without a swing back has nothing to halve,
    # and the angles of a CPG run that fell say nothing about its swing.
    ok = b0 > 0.0 and b1 <= 0.5 * b0 and not yes["fell"]
    why = ""
    if b0 <= 0.0:
        why = "; the baseline never swung back against the push"
    elif yes["fell"]:
        why = "; the CPG run fell"
    out.append(("double support: with the CPG the backward swing is at most half of that "
                "without", ok,
                "backward swing %.4f rad with CPG vs %.4f rad without (ratio %s, limit 0.5)%s"
                % (b1, b0, "n/a" if b0 == 0 else "%.2f" % (b1 / b0), why)))
    s0, s1 = no["settle_time_s"], yes["settle_time_s"]
    sooner = s1 is not None and (s0 is None or s1 < s0)
    out.append(("double support: with the CPG the body angle settles sooner", sooner,
                "settle time (within %.2f rad of pre-push) %s with CPG vs %s without"
                % (no["settle_tol_rad"], fmt(s1, " s", 2), fmt(s0, " s", 2))))
    return out


def claims_ss(no, yes):
    foot = no["swing_foot"] or "swing"
    out = []
    out.append(("single support: without the CPG the %s foot touches down" % foot,
                bool(no["swing_foot_touchdown"]), "without CPG: %s" % outcome(no)))
    out.append(("single support: with the CPG the %s foot never touches down" % foot,
                not yes["swing_foot_touchdown"], "with CPG: %s" % outcome(yes)))
    out.append(("single support: with the CPG the robot stays up", not yes["fell"],
                "with CPG: %s" % outcome(yes)))
    return out


def worse(no, yes):
    """The CPG made the outcome worse: a fall or touchdown where the baseline had none."""
    return bool((yes["fell"] and not no["fell"]) or
                (yes["swing_foot_touchdown"] and not no["swing_foot_touchdown"]))


# A swing or settle difference below these is not counted (a few ticks, a few mrad).
WORSE_SWING_TOL_RAD = 0.005
WORSE_SETTLE_TOL_S = 0.10


def worse_motion(no, yes):
    """With the same outcome (both up, the same touchdown state), the CPG swung back
    further or settled later (beyond the
    tolerances above); a run that never settles counts as settling at infinity. Returns a
    short reason, or "" when not worse."""
    if (yes["fell"] or no["fell"] or
            bool(yes["swing_foot_touchdown"]) != bool(no["swing_foot_touchdown"])):
        return ""  # a different outcome (worse() or better) or a fall: nothing to compare
    why = []
    b0, b1 = no["backward_swing_mag_rad"] or 0.0, yes["backward_swing_mag_rad"] or 0.0
    if b1 > b0 + WORSE_SWING_TOL_RAD:
        why.append("swing %.3f > %.3f rad" % (b1, b0))
    s0, s1 = no["settle_time_s"], yes["settle_time_s"]
    s0 = float("inf") if s0 is None else s0
    s1 = float("inf") if s1 is None else s1
    if s1 > s0 + WORSE_SETTLE_TOL_S:
        why.append("settle %s > %s s" % (fmt(None if s1 == float("inf") else s1, "", 2),
                                         fmt(None if s0 == float("inf") else s0, "", 2)))
    return ", ".join(why)



def paper_claims(paper):
    """The calibration, double- and single-support claims on the four paper runs
    (paper: {experiment: {cpg: (name, dir, ticks, metrics)}})."""
    return (calibration(paper["ds_push_x"][False][3], paper["ss_left_push_y"][False][3]) +
            claims_ds(paper["ds_push_x"][False][3], paper["ds_push_x"][True][3]) +
            claims_ss(paper["ss_left_push_y"][False][3], paper["ss_left_push_y"][True][3]))


def extra_claims(n_worse, n_worse_motion, n_pairs):
    """The claims on the extra pushes, from how many of n_pairs pairs were worse with the CPG
    in outcome (worse) or in motion (worse_motion); none without a pair."""
    if not n_pairs:
        return []
    return [("other pushes: the CPG never makes the outcome worse (a fall or touchdown "
             "where the baseline had none)", n_worse == 0,
             "%d of %d extra pairs worse with the CPG" % (n_worse, n_pairs)),
            ("other pushes: with the same outcome, the CPG never swings back further "
             "(+%.3f rad) or settles later (+%.2f s)" % (WORSE_SWING_TOL_RAD, WORSE_SETTLE_TOL_S),
             n_worse_motion == 0,
             "%d of %d extra pairs worse in backward swing or settle time" % (n_worse_motion, n_pairs))]
