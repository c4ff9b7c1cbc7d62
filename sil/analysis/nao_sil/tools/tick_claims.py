"""The paper's claims at two controller ticks: the four paper runs of each build (make
sil-runs at 10 ms into build/sil/, make CTL_TICK_US=12000 sil-runs into build/t12/sil/)
judged by the report's own claim checks (sil/analysis/nao_sil/report/claims.py claims_ds, claims_ss), side by
side with the numbers, into one markdown table (docs/integration.md "The 12 ms build").

usage: tick_claims.py DIR_10MS DIR_12MS OUT.md
Exit 0 (the table is the result), 2 on usage or a missing run.
"""
import os
import sys

from nao_sil import layout
from nao_sil.report import claims as report_claims
from nao_sil.report import metrics

RUNS = ("ds_push_x_cpg", "ds_push_x_nocpg", "ss_left_push_y_cpg", "ss_left_push_y_nocpg")


def claims(d):
    m = {}
    for r in RUNS:
        if not os.path.isfile(layout.in_run(os.path.join(d, r), layout.TICKS_CSV)):
            sys.exit("tick_claims: %s: no run %s (make sil-runs at that tick)" % (d, r))
        m[r] = metrics.compute_dir(os.path.join(d, r))
    return m, (report_claims.claims_ds(m["ds_push_x_nocpg"], m["ds_push_x_cpg"]) +
               report_claims.claims_ss(m["ss_left_push_y_nocpg"], m["ss_left_push_y_cpg"]))


def main():
    if len(sys.argv) != 4:
        sys.exit(print(__doc__.strip(), file=sys.stderr) or 2)
    d10, d12, out = sys.argv[1:]
    m10, c10 = claims(d10)
    m12, c12 = claims(d12)
    lines = ["| claim | 10 ms | 12 ms | numbers at 10 ms | numbers at 12 ms |", "|---|---|---|---|---|"]
    for (t, ok10, n10), (t12, ok12, n12) in zip(c10, c12):
        assert t == t12, (t, t12)
        lines.append("| %s | %s | %s | %s | %s |" % (t, "holds" if ok10 else "fails",
                     "holds" if ok12 else "fails" + (" (**differs**)" if ok10 else ""),
                     n10.replace("|", "/"), n12.replace("|", "/")))
    lines += ["", "| run | fell 10 / 12 ms | peak torso pitch or roll, rad, 10 / 12 ms | backward swing, rad, 10 / 12 ms |",
              "|---|---|---|---|"]
    for r in RUNS:
        a, b = m10[r], m12[r]
        lines.append("| %s | %s / %s | %s / %s | %.4f / %.4f |" % (
            r, a["fell"], b["fell"], fmt(a.get("peak_tilt_rad")), fmt(b.get("peak_tilt_rad")),
            a["backward_swing_mag_rad"], b["backward_swing_mag_rad"]))
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, out)
    print("\n".join(lines))
    print("tick_claims: wrote %s" % out)


def fmt(v):
    return "-" if v is None else "%.4f" % v


if __name__ == "__main__":
    main()
