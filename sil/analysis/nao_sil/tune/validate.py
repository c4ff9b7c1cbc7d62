"""The held-out validation (docs/tune.md): the chosen point and the defaults on the pushes the
study did not see and on the map, per plant."""

import concurrent.futures as cf
import os

from nao_sil.layout import ROOT
from nao_sil.sweep import worker
from nao_sil.sweep.resolve import Resolver, outcome
from nao_sil.tune.objective import Failed, by_point, run_metrics, grid_values, push_key
from nao_sil.tune.study import Part


class Validation:
    """The chosen point and the defaults on the held-out pushes and the map, per plant."""

    def __init__(self, study, bench, evaluator):
        self.study, self.bench, self.ev = study, bench, evaluator
        self.heldout_points = None

    def heldout(self):
        """pair_scan (the [validate] heldout sweep) less the training pushes, by push."""
        if self.heldout_points is not None:
            return self.heldout_points
        st = self.study
        keys = set()
        for part in st.parts:
            res = Resolver(part.variant([], ("nocpg",)), self.bench.build)
            for job in res.resolve_all([(pt, "nocpg") for pt in part.points], self.bench.jobs):
                keys.add(push_key(job["resolved"]))
        hs = Part("heldout", st.heldout)
        res = Resolver(hs.variant([], ("nocpg",)), self.bench.build)
        jobs = res.resolve_all([(pt, "nocpg") for pt in hs.points], self.bench.jobs)
        keep = [i for i, j in enumerate(jobs) if push_key(j["resolved"]) not in keys]
        self.excluded = [hs.names[i] for i in range(len(hs.points)) if i not in keep]
        self.heldout_points = Part("heldout", st.heldout, [hs.points[i] for i in keep])
        return self.heldout_points

    def tasks(self, sets):
        """[(label, plant, part, sets of a run, controller)] of one point (sets: its gains)."""
        st, out = self.study, []
        if st.heldout is not None:
            part = self.heldout()
            for plant in st.plants["heldout_plants"]:
                out.append(("heldout", plant, part, sets))
        if st.map is not None:
            part = Part("map", st.map)
            for plant in st.plants["map_plants"]:
                out.append(("map", plant, part, sets))
        return out

    @staticmethod
    def plant_sets(plant):
        return [] if plant == "scenario" else ["model.profile=" + plant]

    def run(self, gains):
        """Runs the point (gains), the defaults (and on the held-out pushes the baseline) on
        every set; returns the comparison (a dict, see summary)."""
        psets = self.ev.sets_of(gains)
        jobs = {}
        with cf.ThreadPoolExecutor(max_workers=16) as ex:
            for label, plant, part, _ in self.tasks(psets):
                ps = self.plant_sets(plant)
                bsets = ps + (psets if self.study.baseline == "trial" else [])
                for who, sets, ctl in (("point", ps + psets, "cpg"), ("defaults", ps, "cpg"),
                                       ("baseline", bsets, "nocpg"), ("baseline_defaults", ps, "nocpg")):
                    if who == "baseline_defaults" and self.study.baseline != "trial":
                        continue
                    if part.threshold and who.startswith("baseline"):
                        continue   # the map's verdict is the point against the defaults
                    jobs[label, plant, who] = (part, ex.submit(self.bench.run, part.variant(sets, (ctl,)),
                                                               part.points))
            if self.study.baseline == "shared":
                # the gains must not change the runs without the CPG: the training pushes once
                # without the CPG with the point's gains, against the shared baseline
                chk = {p.role: (p, ex.submit(self.bench.run, p.variant(psets, ("nocpg",)), p.points))
                       for p in self.study.parts}
            got = {k: (part, f.result()) for k, (part, f) in jobs.items()}
            chk = {k: (p, f.result()) for k, (p, f) in chk.items()} if self.study.baseline == "shared" else {}
        failed = [k for k, (_, r) in got.items() if r[1]] + [k for k, (_, r) in chk.items() if r[1]]
        if failed:
            raise Failed("validation: %d run(s) failed (%s)" % (len(failed), failed[0]), False)
        out = {"sets": [], "baseline_changed": []}
        for role, (part, (rows, _, thr, _)) in chk.items():
            base = self.ev.base.get(role) or {}
            for i, c, job, ans in rows:
                if part.threshold:
                    continue
                m = run_metrics(job, ans)
                b = base.get(i)
                if b is not None and any(m[k] != b[k] for k in worker.METRICS):
                    out["baseline_changed"].append(part.names[i])
        for label, plant, part, _ in self.tasks(psets):
            r = {"set": label, "plant": plant, "sweep": os.path.relpath(part.sweep.path, ROOT),
                 "points": len(part.points), "worse_than_defaults": [], "better_than_defaults": []}
            by = {who: got[label, plant, who][1] for who in ("point", "defaults", "baseline", "baseline_defaults")
                  if (label, plant, who) in got}
            bd = "baseline_defaults" if "baseline_defaults" in by else "baseline"
            if part.threshold:
                rows = []
                for i, name in enumerate(part.names):
                    t = {who: by[who][2][i, "nocpg" if who.startswith("baseline") else "cpg"]["survived_n"] or 0.0
                         for who in by}
                    rows.append((name, t["defaults"], t["point"]))
                    if t["point"] < t["defaults"]:
                        r["worse_than_defaults"].append("%s: %g < %g N" % (name, t["point"], t["defaults"]))
                    elif t["point"] > t["defaults"]:
                        r["better_than_defaults"].append("%s: %g > %g N" % (name, t["point"], t["defaults"]))
                r["thresholds"] = rows
                r["mean_n"] = {who: sum(x[j] for x in rows) / max(1, len(rows))
                               for j, who in ((1, "defaults"), (2, "point"))}
            else:
                m = {who: {i: run_metrics(job, ans) for (i, c), (job, ans) in by_point(by[who][0], []).items()}
                     for who in by}
                counts = {}
                for who, base in (("defaults", bd), ("point", "baseline")):
                    vals = [grid_values(m[who][i], m[base][i]) for i in range(len(part.points))]
                    counts[who] = {q: int(sum(v[q] for v in vals)) for q in ("worse", "better", "motion_worse")}
                    counts[who]["swing_rad"] = sum(v["swing_rad"] for v in vals) / max(1, len(vals))
                    counts[who]["settle_s"] = sum(v["settle_s"] for v in vals) / max(1, len(vals))
                from nao_sil.report import claims
                for i, name in enumerate(part.names):
                    if claims.worse(m["defaults"][i], m["point"][i]):
                        r["worse_than_defaults"].append("%s: %s, defaults %s" % (
                            name, outcome(m["point"][i], m["point"][i]),
                            outcome(m["defaults"][i], m["defaults"][i])))
                    elif claims.worse(m["point"][i], m["defaults"][i]):
                        r["better_than_defaults"].append("%s: %s, defaults %s" % (
                            name, outcome(m["point"][i], m["point"][i]),
                            outcome(m["defaults"][i], m["defaults"][i])))
                r["counts"] = counts
            out["sets"].append(r)
        out["worse"] = sum(len(r["worse_than_defaults"]) for r in out["sets"])
        return out
