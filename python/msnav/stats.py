"""Statistics of a results table (or any slice of it): plain dicts, ready for JSON.

    from msnav import stats
    pe = stats.path_efficiency_stats(res.trials)      # {world: {"groups", "comparison"}}
    pl = stats.policy_learning_stats(res.trials)      # {world: {"window", "groups", ...}}
    leads = stats.scale_leads(res, res.trials)        # {world: {strategy: shares}}: read the paths

Per world, across strategies: one-way ANOVA, Welch's ANOVA, Levene's test
(center='median'), Tukey HSD (statsmodels, the paper's labels and sign) and Cohen's d
with the pooled SD. Failed rows are counted and left out; timed-out rows keep their
recorded step count, as in the paper. Under the `replace` protocol (a timed-out trial
replaced by a fresh attempt) `views` gives both readings of a table.
"""

import math
import warnings

import numpy as np
from scipy import stats as sps
from statsmodels.stats.multicomp import pairwise_tukeyhsd
from statsmodels.stats.oneway import anova_oneway

from . import paper
from .results import ResultsError

ALPHA = 0.05
COHEN_D_FORMULA = ("d = (mean_A - mean_B) / s_pooled, s_pooled = sqrt(((n_A-1)s_A^2 + "
                   "(n_B-1)s_B^2)/(n_A+n_B-2)) with sample SDs (ddof=1), where A is the row's "
                   "group2 and B its group1, so d has the sign of meandiff (as the paper's "
                   "positive d for Multiscale vs Small Scale)")
VIEW_AT_LIMIT = "time-outs counted at the limit"
VIEW_SUCCESSES = "successes only"


def finite(x):
    """A float for JSON: None when undefined."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def describe(steps):
    a = np.asarray(steps, dtype=float)
    n = int(a.size)
    sd = float(np.std(a, ddof=1)) if n >= 2 else None
    return {"n": n,
            "mean": float(a.mean()) if n else None,
            "sd": sd,
            "sem": sd / math.sqrt(n) if sd is not None else None,
            "median": float(np.median(a)) if n else None,
            "min": float(a.min()) if n else None,
            "max": float(a.max()) if n else None}


def display_labels(strategies):
    """The paper's labels (large -> "Large Scale", ...); other names keep their own."""
    labels = {s: paper.LABELS.get(s, s) for s in strategies}
    if len(set(labels.values())) < len(labels):
        return {s: s for s in strategies}
    return labels


def one_way_anova(samples):
    arrays = [np.asarray(a, float) for a in samples]
    grand = np.concatenate(arrays).mean()
    ss_between = sum(a.size * (a.mean() - grand) ** 2 for a in arrays)
    ss_within = sum(((a - a.mean()) ** 2).sum() for a in arrays)
    df_between = len(arrays) - 1
    df_within = sum(a.size for a in arrays) - len(arrays)
    F = (ss_between / df_between) / (ss_within / df_within)
    return {"F": float(F), "p": float(sps.f.sf(F, df_between, df_within)),
            "df_between": int(df_between), "df_within": int(df_within),
            "ss_between": float(ss_between), "ss_within": float(ss_within),
            "eta_squared": float(ss_between / (ss_between + ss_within))}


def cohen_d(a1, a2):
    """d for a Tukey row (group1 = a1, group2 = a2): same sign as meandiff."""
    n1, n2 = len(a1), len(a2)
    s1, s2 = np.std(a1, ddof=1), np.std(a2, ddof=1)
    s_pooled = math.sqrt(((n1 - 1) * s1 ** 2 + (n2 - 1) * s2 ** 2) / (n1 + n2 - 2))
    d = (np.mean(a2) - np.mean(a1)) / s_pooled if s_pooled > 0 else None
    return finite(d), float(s_pooled)


def compare_groups(samples, unit):
    """ANOVA, Welch, Levene, Tukey HSD and Cohen's d across the groups of `samples`
    ({strategy: steps}); groups with fewer than 2 values are left out."""
    used = {s: np.asarray(a, float) for s, a in samples.items() if len(a) >= 2}
    out = {"unit": unit, "groups_used": list(used),
           "left_out": {s: f"only {len(a)} completed {unit}(s)" for s, a in samples.items()
                        if len(a) < 2}}
    reason = None
    if len(used) < 2:
        reason = (f"needs at least 2 strategies with at least 2 {unit}s each "
                  f"(have {len(used)})")
    elif all(np.ptp(a) == 0 for a in used.values()):
        reason = (f"every strategy's {unit}s have identical step counts "
                  "(zero within-group variance): F is undefined")
    if reason:
        for test in ("anova", "welch", "levene", "tukey"):
            out[test] = {"skipped": reason}
        return out
    arrays = list(used.values())
    out["anova"] = one_way_anova(arrays)

    if any(np.ptp(a) == 0 for a in arrays):
        out["welch"] = {"skipped": "a group has zero variance (Welch's weights n/s^2 undefined)"}
    else:
        welch = anova_oneway(arrays, use_var="unequal")
        out["welch"] = {"F": finite(welch.statistic), "p": finite(welch.pvalue),
                        "df_num": finite(welch.df[0]), "df_denom": finite(welch.df[1])}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lev = sps.levene(*arrays, center="median")
    out["levene"] = ({"W": finite(lev.statistic), "p": finite(lev.pvalue), "center": "median"}
                     if math.isfinite(lev.statistic) else
                     {"skipped": "undefined: the absolute deviations from the group medians do not "
                                 "vary within any group", "center": "median"})

    labels = display_labels(list(used))
    by_label = {labels[s]: (s, a) for s, a in used.items()}
    endog = np.concatenate(arrays)
    groups = np.concatenate([[labels[s]] * len(a) for s, a in used.items()])
    tk = pairwise_tukeyhsd(endog, groups, alpha=ALPHA)
    names = [str(g) for g in tk.groupsunique]
    rows = []
    for k, (i, j) in enumerate(zip(*np.triu_indices(len(names), 1))):
        (s1, a1), (s2, a2) = by_label[names[i]], by_label[names[j]]
        d, s_pooled = cohen_d(a1, a2)
        rows.append({"group1": names[i], "group2": names[j], "strategy1": s1, "strategy2": s2,
                     "meandiff": float(tk.meandiffs[k]), "p": float(tk.pvalues[k]),
                     "lower": float(tk.confint[k, 0]), "upper": float(tk.confint[k, 1]),
                     "reject": bool(tk.reject[k]), "cohen_d": d, "s_pooled": s_pooled})
    out["tukey"] = {"alpha": ALPHA, "rows": rows, "cohen_d_formula": COHEN_D_FORMULA}
    return out


def exploring_share(rows):
    """The share of the rows' steps taken exploring (no scale leading), or None where a row
    lacks the count (files written before it) or there are no steps."""
    if "exploring_steps" not in rows or not len(rows) or rows.exploring_steps.isna().any():
        return None
    total = rows.steps.sum()
    return float(rows.exploring_steps.sum() / total) if total > 0 else None


def group_summary(rows):
    """(statistics, step counts) of a group's rows: failed rows counted, then left out."""
    ok = rows[~rows.failed]
    steps = ok.steps.to_numpy()
    stat = describe(steps)
    stat.update(n_rows=int(len(rows)), n_failed=int(rows.failed.sum()),
                n_timed_out=int(ok.timed_out.sum()), n_reached_goal=int(ok.reached_goal.sum()),
                exploring_share=exploring_share(ok), steps=[int(v) for v in steps])
    return stat, steps


def _order(trials, column, given):
    found = list(dict.fromkeys(trials[column]))
    return [n for n in given if n in found] if given is not None else found


def path_efficiency_stats(trials, strategies=None, worlds=None):
    """{world: {"groups": {strategy: stats}, "comparison": tests}} of a path-efficiency
    table (or slice). strategies / worlds: the order (default: as the rows come)."""
    out = {}
    for world in _order(trials, "world", worlds):
        rows = trials[trials.world == world]
        groups, samples = {}, {}
        known = paper.PATH_EFFICIENCY.get(world)
        for strategy in _order(trials, "strategy", strategies):
            g = rows[rows.strategy == strategy].sort_values(["run", "index"])
            if g.empty:
                continue
            stat, samples[strategy] = group_summary(g)
            stat.update(paper_mean=(known or {}).get(strategy), paper_has_world=known is not None)
            groups[strategy] = stat
        out[world] = {"groups": groups, "comparison": compare_groups(samples, "trial")}
    return out


def episode_window(episodes):
    """(first, last, note) of the episodes averaged; the paper uses 6..50."""
    last = int(max(episodes))
    n = last + 1
    if n >= 51:
        note = "episodes 6..50, as in the paper"
        if n > 51:
            note += f" (episodes 51..{last} are not in the window)"
        return 6, 50, note
    if n > 6:
        return 6, last, (f"the experiment has {n} episodes (fewer than the paper's 51): "
                         f"episodes 6..{last}")
    if n > 1:
        return 1, last, (f"the experiment has only {n} episodes (<= 6): all episodes >= 1, "
                         f"1..{last}")
    return 0, 0, "the experiment has only episode 0: it alone is used"


def _per_episode(g, ok):
    by_ep = ok.groupby("index").steps
    means = by_ep.mean()
    quart = by_ep.quantile([0.25, 0.5, 0.75]).unstack()
    return {"episode": [int(e) for e in means.index],
            "n_runs": [int(c) for c in by_ep.count()],
            "mean": [float(m) for m in means],
            "sem": [finite(s) for s in by_ep.sem(ddof=1)],
            "median": [float(m) for m in quart[0.5]],
            "q1": [float(m) for m in quart[0.25]],
            "q3": [float(m) for m in quart[0.75]],
            "delta": [None] + [float(d) for d in np.diff(means.to_numpy())],
            "n_failed": int(g.failed.sum()), "n_timed_out": int(ok.timed_out.sum())}


def policy_learning_stats(trials, strategies=None, worlds=None):
    """{world: {"window", "groups", "per_episode", "comparison", "run_level"}} of a
    policy-learning table (or slice): the paper's window of episodes, pooled and per run."""
    out = {}
    for world in _order(trials, "world", worlds):
        rows = trials[trials.world == world]
        first, last, note = episode_window(rows["index"].unique())
        paper_here = world == paper.POLICY_WORLD
        groups, samples, per_episode, run_level, run_samples = {}, {}, {}, {}, {}
        for strategy in _order(trials, "strategy", strategies):
            g = rows[rows.strategy == strategy].sort_values(["run", "index"])
            if g.empty:
                continue
            ok = g[~g.failed]
            window = ok[(ok["index"] >= first) & (ok["index"] <= last)]
            stat, samples[strategy] = group_summary(g[(g["index"] >= first) & (g["index"] <= last)])
            stat.update(n_runs=int(window.run.nunique()),
                        paper_mean=paper.POLICY_MEANS.get(strategy) if paper_here else None,
                        paper_sem=paper.POLICY_SEMS.get(strategy) if paper_here else None)
            groups[strategy] = stat
            per_episode[strategy] = _per_episode(g, ok)
            run_means = window.groupby("run").steps.mean()
            run_level[strategy] = dict(describe(run_means.to_numpy()),
                                       runs=[int(r) for r in run_means.index],
                                       run_means=[float(m) for m in run_means])
            run_samples[strategy] = run_means.to_numpy()
        comparison = compare_groups(samples, "episode")
        if paper_here:
            comparison["paper_anova"] = paper.POLICY_ANOVA
            comparison["paper_cohen_d_recomputed"] = paper.d_recomputed()
        for row in comparison.get("tukey", {}).get("rows", []):
            key = (row["group1"], row["group2"])
            known = paper_here and key in paper.TUKEY
            row["paper_meandiff"] = paper.TUKEY[key][0] if known else None
            row["paper_p_text"] = paper.TUKEY[key][1] if known else None
            row["paper_cohen_d"] = paper.COHEN_D.get(key) if paper_here else None
        out[world] = {
            "window": {"first": first, "last": last, "note": note},
            "groups": groups, "per_episode": per_episode, "comparison": comparison,
            "run_level": {"groups": run_level, "comparison": compare_groups(run_samples, "run"),
                          "note": "per-run mean over the window; n = runs per strategy"}}
    return out


def kind_stats(trials, kind, strategies=None, worlds=None):
    fn = path_efficiency_stats if kind == "path_efficiency" else policy_learning_stats
    return fn(trials, strategies=strategies, worlds=worlds)


def scale_leads(res, trials):
    """Which scale led the steps of each strategy that fuses more than one: per world and
    strategy, the share of its counted steps whose `dominant_scale` is each of its scales and
    the share exploring (-1), pooled over the rows that did not fail (policy learning: over
    the episode window of policy_learning_stats). trials: one variant's rows of `res` (e.g. a
    view's); res: the Results they are from, for their paths and the strategies' scales.
    {world: {strategy: {...}}} ({"skipped": why} for a strategy the config does not name),
    or None for a file run with `trajectories: false`."""
    if not res.has_trajectories:
        return None
    out = {}
    for world in _order(trials, "world", res.worlds):
        rows = trials[trials.world == world]
        window = episode_window(rows["index"].unique())[:2] if res.kind == "policy_learning" else None
        out[world] = {}
        for strategy in _order(rows, "strategy", res.strategies):
            g = rows[rows.strategy == strategy]
            try:
                scales = res.strategy_scales(g.variant.iloc[0], strategy)
            except ResultsError as err:
                out[world][strategy] = {"skipped": str(err)}
                continue
            if len(scales) < 2:
                continue
            g = g if window is None else g[g["index"].between(*window)]
            led, exploring, n_steps, n, n_without_path = dict.fromkeys(scales, 0), 0, 0, 0, 0
            for _, row in g[~g.failed].iterrows():
                data, _ = res.trajectory_arrays(row)
                if data is None:
                    n_without_path += 1
                    continue
                dominant = data[1]
                n += 1
                n_steps += dominant.size
                exploring += int((dominant < 0).sum())
                for s in scales:
                    led[s] += int((dominant == res.scale_names.index(s)).sum())
            share = lambda k: k / n_steps if n_steps else None  # noqa: E731
            out[world][strategy] = {
                "scales": scales, "episodes": None if window is None else dict(zip(("first", "last"), window)),
                "n": n, "n_failed": int(g.failed.sum()), "n_without_path": n_without_path, "n_steps": n_steps,
                "shares": {s: share(k) for s, k in led.items()}, "exploring": share(exploring)}
    return out


def uses_replace(trials):
    """True if any timed-out attempt was replaced by a later one (the `replace` protocol)."""
    return bool((trials.attempt > 0).any() or trials.replaced.any())


def views(trials):
    """{name: rows} of the readings of a table: without replaced attempts just
    {VIEW_AT_LIMIT: all rows}; under `replace` also the successes only."""
    at_limit = trials[trials.attempt == 0]
    if not uses_replace(trials):
        return {VIEW_AT_LIMIT: at_limit}
    return {VIEW_AT_LIMIT: at_limit,
            VIEW_SUCCESSES: trials[~trials.replaced & trials.reached_goal]}
