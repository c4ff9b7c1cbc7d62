"""The optimiser (docs/tune.md): Optuna's study in SQLite, asked batch by batch with a seed per
trial (the same trials on any pool); the feasible trials ranked (best, or the Pareto front's knee first)."""

import hashlib
import math
import os

from nao_sil.tune.study import optuna_module


def trial_seed(seed, number):
    """The sampler's seed for one trial: the study's seed and the trial's number, so that a
    trial's suggestion depends only on the trials finished before its batch."""
    return int(hashlib.sha256(b"%d:%d" % (seed, number)).hexdigest()[:8], 16)


class Optimiser:
    def __init__(self, study, storage_path, defaults):
        self.optuna = optuna = optuna_module()
        self.study = study
        self.dists = {p.key: p.distribution() for p in study.params}
        url = "sqlite:///" + os.path.abspath(storage_path)
        self.storage = optuna.storages.RDBStorage(url)
        names = [s.study_name for s in optuna.get_all_study_summaries(self.storage, include_best_trial=False)]
        self.new = study.name not in names
        self.ost = optuna.create_study(storage=self.storage, study_name=study.name,
                                       directions=[m.direction for m in study.objectives],
                                       load_if_exists=True, sampler=self.sampler(0))
        if self.new and study.defaults_first:
            self.ost.enqueue_trial({p.key: p.nearest(defaults[p.name]) for p in study.params},
                                   user_attrs={"defaults": True})

    def sampler(self, number):
        optuna, st = self.optuna, self.study
        seed = trial_seed(st.seed, number)
        cons = (lambda ft: ft.user_attrs["constraints"]) if st.constraints else None
        if st.sampler == "tpe":
            return optuna.samplers.TPESampler(seed=seed, n_startup_trials=st.startup,
                                              multivariate=True, constraints_func=cons,
                                              warn_independent_sampling=False)
        if st.sampler == "nsga2":
            return optuna.samplers.NSGAIISampler(population_size=st.population, seed=seed,
                                                 constraints_func=cons)
        return optuna.samplers.RandomSampler(seed=seed)

    def trials(self):
        return self.ost.get_trials(deepcopy=False)

    def finished(self, t):
        S = self.optuna.trial.TrialState
        return t.state in (S.COMPLETE, S.FAIL)

    def next_batch(self):
        """The trials of the first batch with an unfinished trial, asked (or completed) as an
        uninterrupted study would: [Trial]; [] when the study is done."""
        st, S = self.study, self.optuna.trial.TrialState
        trials = self.trials()
        for k in range(st.trials // st.batch):
            nums = range(k * st.batch, (k + 1) * st.batch)
            have = {t.number: t for t in trials if t.number in nums}
            if len(have) == st.batch and all(self.finished(t) for t in have.values()):
                continue
            batch = []
            for n in nums:
                t = have.get(n)
                if t is not None and self.finished(t):
                    continue
                self.ost.sampler = self.sampler(n)
                if t is None or t.state == S.WAITING:
                    tr = self.ost.ask(fixed_distributions=self.dists)
                    assert tr.number == n, (tr.number, n)
                else:   # in flight when the study stopped: run it again
                    tr = self.optuna.trial.Trial(self.ost, t._trial_id)
                    for key, d in self.dists.items():
                        tr._suggest(key, d)
                batch.append(tr)
            return batch
        return []

    def tell(self, tr, result, values, cons):
        tr.set_user_attr("result", result)
        tr.set_user_attr("constraints", cons)
        self.ost.tell(tr, values)

    def fail(self, tr, msg):
        tr.set_user_attr("error", msg)
        self.ost.tell(tr, state=self.optuna.trial.TrialState.FAIL)


def feasible(t):
    return all(c <= 0 for c in t.user_attrs.get("constraints", []))


def dominates(a, b, dirs):
    sa = [v if d == "minimize" else -v for v, d in zip(a, dirs)]
    sb = [v if d == "minimize" else -v for v, d in zip(b, dirs)]
    return all(x <= y for x, y in zip(sa, sb)) and any(x < y for x, y in zip(sa, sb))


def ranking(complete, study):
    """Feasible trials in the order they are offered for validation: one objective, best
    first; several, the Pareto front by distance to its utopia point (objectives scaled to
    the front's range), the knee first. Returns (front, ranked)."""
    dirs = [m.direction for m in study.objectives]
    feas = [t for t in complete if feasible(t)]
    if len(dirs) == 1:
        sign = 1.0 if dirs[0] == "minimize" else -1.0
        ranked = sorted(feas, key=lambda t: (sign * t.values[0], t.number))
        return ranked[:1], ranked
    front = [t for t in feas if not any(dominates(u.values, t.values, dirs) for u in feas)]
    lo = [min(t.values[j] for t in front) for j in range(len(dirs))] if front else []
    hi = [max(t.values[j] for t in front) for j in range(len(dirs))] if front else []

    def dist(t):
        s = 0.0
        for j, d in enumerate(dirs):
            span = hi[j] - lo[j]
            x = 0.0 if span <= 0 else (t.values[j] - lo[j]) / span
            s += (x if d == "minimize" else 1.0 - x) ** 2
        return math.sqrt(s)
    ranked = sorted(front, key=lambda t: (dist(t), t.number))
    return front, ranked
