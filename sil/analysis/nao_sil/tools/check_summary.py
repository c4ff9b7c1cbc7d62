"""The summaries of make pil and make lola-sil: one table row per run from the run's
summary.json (written by sil/nodes/pil-check or lola-check), the table written to
OUT/summary.md (a temporary file, then a rename) and printed; exit 1 if a run is missing or
not byte-identical to its SIL run.

usage: pil-summary PIL_OUT RUN...      (the PIL runs: the Cortex-M4F image under QEMU)
       lola-summary OUT_DIR RUN...     (sil-lola's runs: the firmware behind the LoLA socket)
"""
import json
import os
import sys

SUMMARY_JSON = "summary.json"


def pil_row(r, s):
    """A PIL run's row; True when it is byte-identical to its SIL run."""
    t = s["per_tick_us"]
    return ("| %s | %s | %.2fx | %.1fx | %.0f | %.0f | %.0f | %.0f | %.0f |" % (
        r, "byte-identical" if s["identical"] else "DIFFER: " + " ".join(s["differ"]),
        s["rtf_pil"], s["rtf_sil"], s["loop_us"], t["simulator"], t["lcm_bridge"],
        t["serial"], t["target"])), s["identical"]


def pil_text(rows):
    return ("# PIL: the paper's runs with the Cortex-M4F image under QEMU\n\n"
            "ticks.csv, qpos.csv and run.log.lcm of each PIL run against its SIL run; wall-clock\n"
            "time per tick in us (machine load average %.1f on %d cores).\n\n"
            "| run | PIL vs SIL | RTF PIL | RTF SIL | tick | simulator | LCM + bridge | serial | target |\n"
            "|---|---|---|---|---|---|---|---|---|\n" % (os.getloadavg()[0], os.cpu_count())
            + "\n".join(rows) + "\n")


def lola_row(r, s):
    """A sil-lola run's row; True when it is ok (byte-identical to its sil-ctl run)."""
    e = s["endpoint"]
    lat = e["latency_us"]
    return ("| %s | %d | %s | %.1f / %.1f / %.1f | %d / %d | %.1fx (sil-ctl %.1fx) |" % (
        r, s["ticks"], "byte-identical" if s["identical"] else "DIFFER: " + " ".join(s["differ"]),
        lat["p50"], lat["p99"], lat["max"], e["stiffness"]["full_after_answers"],
        e["stiffness"]["ramp_down_answers"], s["rtf_lola"], s["rtf_sil"])), s["ok"]


def lola_text(rows):
    return ("| run | ticks | ticks.csv, qpos.csv, run.log.lcm vs sil-ctl | program: packet received -> answer sent, "
            "us (p50 / p99 / max) | stiffness ramp up / down, answers | real-time factor |\n"
            "|---|---|---|---|---|---|\n" + "\n".join(rows) + "\n\nload average %.2f over 1 min on %d cores\n"
            % (os.getloadavg()[0], os.cpu_count()))


# (row of a run, row of a missing run, the text around the rows, what print() ends with)
PIL = (pil_row, lambda out, r: "| %s | run failed (see %s) | | | | | | |" % (r, os.path.join(out, r)),
       pil_text, "\n")
LOLA = (lola_row, lambda out, r: "| %s | missing | | | | |" % r, lola_text, "")


def summarise(kind, argv=None):
    """Write and print OUT/summary.md for the runs (argv: OUT RUN...); 0, or 1 if a run is
    missing or differs."""
    row, missing_row, text_of, end = kind
    argv = sys.argv[1:] if argv is None else argv
    out, runs = argv[0], argv[1:]
    rows, ok = [], True
    for r in runs:
        path = os.path.join(out, r, SUMMARY_JSON)
        if not os.path.isfile(path):
            rows.append(missing_row(out, r))
            ok = False
            continue
        with open(path) as f:
            line, run_ok = row(r, json.load(f))
        rows.append(line)
        ok = ok and bool(run_ok)
    text = text_of(rows)
    tmp = os.path.join(out, "summary.md.tmp")
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, os.path.join(out, "summary.md"))
    print(text, end=end)
    return 0 if ok else 1


def pil_main(argv=None):
    return summarise(PIL, argv)


def lola_main(argv=None):
    return summarise(LOLA, argv)
