"""make lola-sil's summary: one row per run from each lola-check summary.json.

usage: lola_summary.py OUT_DIR RUN...   (writes OUT_DIR/summary.md; exit 1 if a run is missing
or not byte-identical)"""
import json
import os
import sys


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    out, runs = argv[0], argv[1:]
    rows, bad = [], 0
    for r in runs:
        p = os.path.join(out, r, "summary.json")
        if not os.path.isfile(p):
            rows.append("| %s | missing | | | | |" % r)
            bad += 1
            continue
        s = json.load(open(p))
        e = s["endpoint"]
        lat = e["latency_us"]
        bad += not s["ok"]
        rows.append("| %s | %d | %s | %.1f / %.1f / %.1f | %d / %d | %.1fx (sil-ctl %.1fx) |" % (
            r, s["ticks"], "byte-identical" if s["identical"] else "DIFFER: " + " ".join(s["differ"]),
            lat["p50"], lat["p99"], lat["max"], e["stiffness"]["full_after_answers"],
            e["stiffness"]["ramp_down_answers"], s["rtf_lola"], s["rtf_sil"]))
    text = ("| run | ticks | ticks.csv, qpos.csv, run.log.lcm vs sil-ctl | program: packet received -> answer sent, "
            "us (p50 / p99 / max) | stiffness ramp up / down, answers | real-time factor |\n"
            "|---|---|---|---|---|---|\n" + "\n".join(rows) + "\n\nload average %.2f over 1 min on %d cores\n"
            % (os.getloadavg()[0], os.cpu_count()))
    tmp = os.path.join(out, "summary.md.tmp")
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, os.path.join(out, "summary.md"))
    print(text, end="")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
