"""Summary of make pil: one row per run from build/pil/<run>/summary.json (sil/nodes/pil-check).

usage: pil_summary.py PIL_OUT RUN... ; writes PIL_OUT/summary.md, prints it, exits 1 unless
every run is byte-identical to its SIL run."""
import json
import os
import sys


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    out, runs = argv[0], argv[1:]
    rows, ok = [], True
    for r in runs:
        path = os.path.join(out, r, "summary.json")
        if not os.path.exists(path):
            rows.append("| %s | run failed (see %s) | | | | | | |" % (r, os.path.join(out, r)))
            ok = False
            continue
        s = json.load(open(path))
        t = s["per_tick_us"]
        ok = ok and s["identical"]
        rows.append("| %s | %s | %.2fx | %.1fx | %.0f | %.0f | %.0f | %.0f | %.0f |" % (
            r, "byte-identical" if s["identical"] else "DIFFER: " + " ".join(s["differ"]),
            s["rtf_pil"], s["rtf_sil"], s["loop_us"], t["simulator"], t["lcm_bridge"],
            t["serial"], t["target"]))
    text = ("# PIL: the paper's runs with the Cortex-M4F image under QEMU\n\n"
            "ticks.csv, qpos.csv and run.log.lcm of each PIL run against its SIL run; wall-clock\n"
            "time per tick in us (machine load average %.1f on %d cores).\n\n"
            "| run | PIL vs SIL | RTF PIL | RTF SIL | tick | simulator | LCM + bridge | serial | target |\n"
            "|---|---|---|---|---|---|---|---|---|\n" % (os.getloadavg()[0], os.cpu_count())
            + "\n".join(rows) + "\n")
    tmp = os.path.join(out, "summary.md.tmp")
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, os.path.join(out, "summary.md"))
    print(text)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
