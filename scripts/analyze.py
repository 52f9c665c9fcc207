#!/usr/bin/python3
"""Post-process one msnav results file (docs/results-format.md, format_version 1).

    scripts/analyze.py RESULTS.h5 [--out DIR]

Writes into DIR (default: `<stem>_report/` next to the results file, so
results/smoke.h5 -> results/smoke_report/):
  report.md   the report: header from the root attributes, tables, figure links
  stats.json  every computed number at full precision, plus the raw step counts
  *.png       the figures the report links to

A file that is not HDF5, not an msnav result (file_type != "msnav-results"),
of an unsupported format_version, or missing what the analysis needs is refused
with one line on stderr and exit code 2.

Statistics (both kinds, per world, across strategies): one-way ANOVA, Welch's
ANOVA, Levene's test (center='median'), Tukey HSD (statsmodels, the paper's
labels and sign) and Cohen's d with the pooled SD. Failed rows are counted and
left out; timed-out rows keep their recorded step count, as in the paper.
"""

import argparse
import json
import math
import re
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Patch, Polygon, Rectangle  # noqa: E402
from matplotlib.ticker import LogFormatter, MaxNLocator  # noqa: E402
from scipy import stats  # noqa: E402
from statsmodels.stats.multicomp import pairwise_tukeyhsd  # noqa: E402
from statsmodels.stats.oneway import anova_oneway  # noqa: E402

FILE_TYPE = "msnav-results"
FORMAT_VERSION = 1
KINDS = ("path_efficiency", "policy_learning")
TRIAL_FIELDS = ("experiment", "world", "strategy", "run", "index", "steps",
                "reached_goal", "timed_out", "failed")
WORLD_ITEMS = {"arena_size": (2,), "walls": (None, 5), "start": (3,), "goal": (3,)}
ALPHA = 0.05
DPI = 120
N_PLACE_FIELDS = 6

# The paper's numbers (MODEL.md section 10).
PAPER_PATH_EFFICIENCY = {  # mean steps over 20 trials; None: not given
    "env1_open": {"small": 1605.35, "medium": 480.0, "large": 547.45, "multiscale": 532.0},
    "env2_one_obstacle": {"small": 2326.95, "medium": None, "large": 2273.0, "multiscale": 686.0},
    "env3_two_obstacles": {"small": 838.90, "medium": 1522.90, "large": 1815.55,
                           "multiscale": 847.90},
    "env4_occluded_goal": {"small": 995.0, "medium": 2616.0, "large": 3752.35,
                           "multiscale": 780.0},
}
PAPER_POLICY_WORLD = "env1_open"
PAPER_POLICY_MEANS = {"small": 4301.0, "medium": 1788.0, "large": 1438.0, "multiscale": 738.0}
PAPER_POLICY_SEMS = {"small": 412.0, "multiscale": 37.0}
PAPER_POLICY_ANOVA = {"F": 127.36, "p": 1.22e-68, "df_between": 3, "df_within": 896}
PAPER_TUKEY = {  # (group1, group2): (meandiff, p as printed)
    ("Large Scale", "Medium Scale"): (330.4, "0.322"),
    ("Large Scale", "Multiscale"): (-699.4, "0.0018"),
    ("Large Scale", "Small Scale"): (2879.9, "< 0.001"),
    ("Medium Scale", "Multiscale"): (-1029.8, "< 0.001"),
    ("Medium Scale", "Small Scale"): (2549.5, "< 0.001"),
    ("Multiscale", "Small Scale"): (3579.4, "< 0.001"),
}
PAPER_COHEN_D = {("Multiscale", "Small Scale"): 0.94}
PAPER_LABELS = {"small": "Small Scale", "medium": "Medium Scale", "large": "Large Scale",
                "multiscale": "Multiscale"}

COHEN_D_FORMULA = ("d = (mean_A - mean_B) / s_pooled, s_pooled = sqrt(((n_A-1)s_A^2 + "
                   "(n_B-1)s_B^2)/(n_A+n_B-2)) with sample SDs (ddof=1), where A is the row's "
                   "group2 and B its group1, so d has the sign of meandiff (as the paper's "
                   "positive d for Multiscale vs Small Scale)")


def _paper_d_recomputed():
    """The paper's Multiscale vs Small Scale d from its own meandiff and SEMs (n = 225 each)."""
    n = 225
    s_small, s_multi = (PAPER_POLICY_SEMS[k] * math.sqrt(n) for k in ("small", "multiscale"))
    s_pooled = math.sqrt(((n - 1) * s_small ** 2 + (n - 1) * s_multi ** 2) / (2 * n - 2))
    return PAPER_TUKEY[("Multiscale", "Small Scale")][0] / s_pooled


# One colour per strategy and per scale in every figure; a strategy and a scale
# of the same name share it (the single-scale strategy "small" uses scale "small").
FIXED_COLOURS = {"small": "#1f77b4", "medium": "#ff7f0e", "large": "#2ca02c",
                 "multiscale": "#d62728"}
PALETTE = ["#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#393b79", "#637939",
           "#843c39", "#7b4173", "#3182bd"]
EXPLORING_COLOUR = "#9e9e9e"
EXPLORING_LABEL = "exploring (-1)"
MAP_KEY = "triangle: start, circle: goal, outlines: walls, grey: inside an obstacle"


class ResultsError(Exception):
    """The file cannot be analysed; the message says what is wrong or missing."""


# ----------------------------------------------------------------------------
# Reading
# ----------------------------------------------------------------------------

@dataclass
class World:
    name: str
    arena_size: np.ndarray  # (2,) m
    walls: np.ndarray       # (K, 5): cx, cy, length, thickness, yaw (rad)
    start: np.ndarray       # (3,) x, y, heading
    goal: np.ndarray        # (3,) x, y, radius


@dataclass
class MapSet:
    where: str
    x: np.ndarray
    y: np.ndarray
    scales: dict  # scale -> (group path, sigma_r or None, n_cells or None)


@dataclass
class Results:
    path: Path
    h5: h5py.File
    attrs: dict
    kind: str
    experiment: str
    scale_names: list
    strategies: list     # config order, then any others found in /trials
    worlds: list
    trials: pd.DataFrame
    world_data: dict     # name -> World
    maps: dict           # world -> {key: MapSet}, see _read_maps

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.h5.close()


def _text(value):
    if isinstance(value, (bytes, np.bytes_)):
        return bytes(value).split(b"\0", 1)[0].decode("utf-8", "replace")
    return str(value)


def _attr_value(value):
    """A root attribute as a plain Python value (str, int, float or list)."""
    if isinstance(value, (bytes, np.bytes_, str)):
        return _text(value)
    if isinstance(value, np.ndarray):
        if value.ndim == 0:
            return _attr_value(value[()])
        return [_attr_value(v) for v in value.tolist()]
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def _ordered(preferred, found):
    return [n for n in preferred if n in found] + [n for n in found if n not in preferred]


def open_results(path):
    """Open and validate a results file; raises ResultsError naming what is wrong."""
    path = Path(path)
    if not path.is_file():
        raise ResultsError("no such file")
    try:
        is_hdf5 = h5py.is_hdf5(str(path))
    except OSError as err:
        raise ResultsError(f"cannot be read: {err}") from None
    if not is_hdf5:
        raise ResultsError("not an HDF5 file")
    try:
        h5 = h5py.File(str(path), "r")
    except OSError as err:
        raise ResultsError(f"truncated or corrupt HDF5 file ({err})") from None
    try:
        return _load(path, h5)
    except ResultsError:
        h5.close()
        raise
    except (OSError, KeyError, ValueError, RuntimeError, TypeError) as err:
        h5.close()
        raise ResultsError(f"cannot be read (truncated or corrupt?): {err}") from None


def _load(path, h5):
    attrs = {k: _attr_value(v) for k, v in h5.attrs.items()}
    file_type = attrs.get("file_type")
    if file_type is None:
        raise ResultsError("not an msnav results file: root attribute file_type is missing")
    if file_type != FILE_TYPE:
        raise ResultsError(f"not an msnav results file: file_type is {file_type!r}, "
                           f"expected {FILE_TYPE!r}")
    version = attrs.get("format_version")
    if version is None:
        raise ResultsError("root attribute format_version is missing")
    if version != FORMAT_VERSION:
        raise ResultsError(f"unsupported format_version {version!r} "
                           f"(this script reads {FORMAT_VERSION})")
    kind = attrs.get("kind")
    if kind not in KINDS:
        raise ResultsError(f"root attribute kind is {kind!r}, expected one of {', '.join(KINDS)}")
    for name in ("experiment", "scale_names", "strategy_names", "world_names"):
        if name not in attrs:
            raise ResultsError(f"root attribute {name} is missing")
    as_list = lambda v: v if isinstance(v, list) else [v]  # noqa: E731
    scale_names = as_list(attrs["scale_names"])

    if "trials" not in h5:
        raise ResultsError("/trials is missing")
    table = h5["trials"]
    if not isinstance(table, h5py.Dataset) or table.dtype.names is None:
        raise ResultsError("/trials is not a compound dataset")
    missing = [f for f in TRIAL_FIELDS if f not in table.dtype.names]
    if missing:
        raise ResultsError(f"/trials lacks field(s) {', '.join(missing)}")
    if table.shape[0] == 0:
        raise ResultsError("/trials is empty")
    raw = table[()]
    columns = {}
    for name in table.dtype.names:
        column = raw[name]
        if column.dtype.kind in "SO":
            columns[name] = [_text(v) for v in column]
        else:
            columns[name] = column
    trials = pd.DataFrame(columns)
    for flag in ("reached_goal", "timed_out", "failed"):
        trials[flag] = trials[flag].astype(bool)

    strategies = _ordered(as_list(attrs["strategy_names"]), list(dict.fromkeys(trials["strategy"])))
    strategies = [s for s in strategies if s in set(trials["strategy"])]
    worlds = _ordered(as_list(attrs["world_names"]), list(dict.fromkeys(trials["world"])))
    worlds = [w for w in worlds if w in set(trials["world"])]
    world_data = {w: _read_world(h5, w) for w in worlds}
    maps = {w: _read_maps(h5, kind, w, strategies, scale_names) for w in worlds}
    return Results(path=path, h5=h5, attrs=attrs, kind=kind, experiment=attrs["experiment"],
                   scale_names=scale_names, strategies=strategies, worlds=worlds,
                   trials=trials, world_data=world_data, maps=maps)


def _read_world(h5, name):
    where = f"/worlds/{name}"
    if where not in h5:
        raise ResultsError(f"{where} is missing (world of rows in /trials)")
    values = {}
    for item, shape in WORLD_ITEMS.items():
        if item not in h5[where]:
            raise ResultsError(f"{where}/{item} is missing")
        data = np.asarray(h5[where][item][()], dtype=float)
        if data.size == 0 and item == "walls":
            data = data.reshape(0, 5)
        if data.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, data.shape)):
            want = " x ".join("K" if s is None else str(s) for s in shape)
            raise ResultsError(f"{where}/{item} has shape {data.shape}, expected {want}")
        values[item] = data
    return World(name=name, **values)


def trial_group_path(res, row):
    leaf = "trial" if res.kind == "path_efficiency" else "episode"
    experiment = row.experiment or res.experiment
    return f"/{experiment}/{row.world}/{row.strategy}/run_{row.run}/{leaf}_{row.index}"


def read_data(res, where, rows=None):
    """A dataset's values (or its rows[rows]) as float; read errors become ResultsError."""
    try:
        data = res.h5[where]
        return np.asarray(data[()] if rows is None else data[rows], dtype=float)
    except (OSError, KeyError, ValueError) as err:
        raise ResultsError(f"cannot read {where} (truncated or corrupt?): {err}") from None


def read_trajectory(res, row):
    """(trajectory N x 3, dominant_scale N) of a trial, or (None, reason)."""
    where = trial_group_path(res, row)
    if where not in res.h5:
        return None, f"{where} is missing"
    group = res.h5[where]
    if "trajectory" not in group or "dominant_scale" not in group:
        return None, f"{where} lacks trajectory or dominant_scale"
    traj = read_data(res, f"{where}/trajectory")
    dominant = read_data(res, f"{where}/dominant_scale").astype(int)
    if traj.ndim != 2 or traj.shape[1] != 3 or dominant.shape != (traj.shape[0],):
        return None, f"{where}: trajectory {traj.shape} and dominant_scale {dominant.shape} disagree"
    return (traj, dominant), None


def _read_map_set(h5, where, scale_names):
    group = h5[where]
    for item in ("x", "y"):
        if item not in group:
            raise ResultsError(f"{where}/{item} is missing")
    x = np.asarray(group["x"][()], float)
    y = np.asarray(group["y"][()], float)
    if x.ndim != 1 or y.ndim != 1 or not x.size or not y.size:
        raise ResultsError(f"{where}: x and y must be non-empty 1-D (have {x.shape}, {y.shape})")
    scales = {}
    for scale in _ordered(scale_names, [k for k in group if isinstance(group[k], h5py.Group)]):
        sub = group[scale]
        for item, want in (("place_rates", (None, y.size, x.size)), ("reward", (y.size, x.size))):
            if item not in sub:
                raise ResultsError(f"{where}/{scale}/{item} is missing")
            shape = sub[item].shape
            if len(shape) != len(want) or any(w is not None and w != d for w, d in zip(want, shape)):
                text = " x ".join("n_cells" if w is None else str(w) for w in want)
                raise ResultsError(f"{where}/{scale}/{item} has shape {shape}, expected {text} "
                                   "(ny x nx from y and x)")
        sigma, ncells = sub.attrs.get("sigma_r"), sub.attrs.get("n_cells")
        scales[scale] = (f"{where}/{scale}",
                         None if sigma is None else float(np.asarray(sigma)),
                         None if ncells is None else int(np.asarray(ncells)))
    return MapSet(where=where, x=x, y=y, scales=scales)


def _numbered(group, prefix):
    """{number: name} of the members named <prefix><number>, in numeric order."""
    found = {int(m.group(1)): k for k in group
             if (m := re.fullmatch(rf"{prefix}(\d+)", k)) and isinstance(group[k], h5py.Group)}
    return dict(sorted(found.items()))


def _read_maps(h5, kind, world, strategies, scale_names):
    """Map sets of a world: {key: MapSet}; key "mapping" (path efficiency) or
    (strategy, run, episode) (policy learning)."""
    base = f"/maps/{world}"
    if base not in h5:
        return {}
    if kind == "path_efficiency":
        where = f"{base}/mapping"
        return {"mapping": _read_map_set(h5, where, scale_names)} if where in h5 else {}
    found = {}
    for strategy in _ordered(strategies, list(h5[base])):
        if not isinstance(h5[base].get(strategy), h5py.Group):
            continue
        for run, run_name in _numbered(h5[f"{base}/{strategy}"], "run_").items():
            where = f"{base}/{strategy}/{run_name}"
            for episode, ep_name in _numbered(h5[where], "episode_").items():
                found[(strategy, run, episode)] = _read_map_set(h5, f"{where}/{ep_name}",
                                                                scale_names)
    return found


# ----------------------------------------------------------------------------
# Statistics
# ----------------------------------------------------------------------------

def _f(x):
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
    labels = {s: PAPER_LABELS.get(s, s) for s in strategies}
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
    return {"F": float(F), "p": float(stats.f.sf(F, df_between, df_within)),
            "df_between": int(df_between), "df_within": int(df_within),
            "ss_between": float(ss_between), "ss_within": float(ss_within),
            "eta_squared": float(ss_between / (ss_between + ss_within))}


def cohen_d(a1, a2):
    """d for a Tukey row (group1 = a1, group2 = a2): same sign as meandiff."""
    n1, n2 = len(a1), len(a2)
    s1, s2 = np.std(a1, ddof=1), np.std(a2, ddof=1)
    s_pooled = math.sqrt(((n1 - 1) * s1 ** 2 + (n2 - 1) * s2 ** 2) / (n1 + n2 - 2))
    d = (np.mean(a2) - np.mean(a1)) / s_pooled if s_pooled > 0 else None
    return _f(d), float(s_pooled)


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
        out["welch"] = {"F": _f(welch.statistic), "p": _f(welch.pvalue),
                        "df_num": _f(welch.df[0]), "df_denom": _f(welch.df[1])}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lev = stats.levene(*arrays, center="median")
    out["levene"] = ({"W": _f(lev.statistic), "p": _f(lev.pvalue), "center": "median"}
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


def group_summary(rows):
    """(statistics, step counts) of a group's rows: failed rows counted, then left out."""
    ok = rows[~rows.failed]
    steps = ok.steps.to_numpy()
    stat = describe(steps)
    stat.update(n_rows=int(len(rows)), n_failed=int(rows.failed.sum()),
                n_timed_out=int(ok.timed_out.sum()), n_reached_goal=int(ok.reached_goal.sum()),
                steps=[int(v) for v in steps])
    return stat, steps


def path_efficiency_stats(res):
    out = {}
    for world in res.worlds:
        rows = res.trials[res.trials.world == world]
        groups, samples = {}, {}
        paper = PAPER_PATH_EFFICIENCY.get(world)
        for strategy in res.strategies:
            g = rows[rows.strategy == strategy].sort_values(["run", "index"])
            if g.empty:
                continue
            stat, samples[strategy] = group_summary(g)
            stat.update(paper_mean=(paper or {}).get(strategy), paper_has_world=paper is not None)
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


def policy_learning_stats(res):
    out = {}
    for world in res.worlds:
        rows = res.trials[res.trials.world == world]
        first, last, note = episode_window(rows["index"].unique())
        paper_here = world == PAPER_POLICY_WORLD
        groups, samples, per_episode, run_level, run_samples = {}, {}, {}, {}, {}
        for strategy in res.strategies:
            g = rows[rows.strategy == strategy].sort_values(["run", "index"])
            if g.empty:
                continue
            ok = g[~g.failed]
            window = ok[(ok["index"] >= first) & (ok["index"] <= last)]
            stat, samples[strategy] = group_summary(g[(g["index"] >= first) & (g["index"] <= last)])
            stat.update(n_runs=int(window.run.nunique()),
                        paper_mean=PAPER_POLICY_MEANS.get(strategy) if paper_here else None,
                        paper_sem=PAPER_POLICY_SEMS.get(strategy) if paper_here else None)
            groups[strategy] = stat

            by_ep = ok.groupby("index").steps
            means = by_ep.mean()
            sems = by_ep.sem(ddof=1)
            per_episode[strategy] = {
                "episode": [int(e) for e in means.index],
                "n_runs": [int(c) for c in by_ep.count()],
                "mean": [float(m) for m in means],
                "sem": [_f(s) for s in sems],
                "delta": [None] + [float(d) for d in np.diff(means.to_numpy())],
                "n_failed": int(g.failed.sum()), "n_timed_out": int(ok.timed_out.sum())}

            run_means = window.groupby("run").steps.mean()
            run_level[strategy] = dict(describe(run_means.to_numpy()),
                                       runs=[int(r) for r in run_means.index],
                                       run_means=[float(m) for m in run_means])
            run_samples[strategy] = run_means.to_numpy()
        comparison = compare_groups(samples, "episode")
        if paper_here:
            comparison["paper_anova"] = PAPER_POLICY_ANOVA
            comparison["paper_cohen_d_recomputed"] = _paper_d_recomputed()
        for row in comparison.get("tukey", {}).get("rows", []):
            key = (row["group1"], row["group2"])
            row["paper_meandiff"] = PAPER_TUKEY[key][0] if paper_here and key in PAPER_TUKEY else None
            row["paper_p_text"] = PAPER_TUKEY[key][1] if paper_here and key in PAPER_TUKEY else None
            row["paper_cohen_d"] = PAPER_COHEN_D.get(key) if paper_here else None
        out[world] = {
            "window": {"first": first, "last": last, "note": note},
            "groups": groups, "per_episode": per_episode, "comparison": comparison,
            "run_level": {"groups": run_level, "comparison": compare_groups(run_samples, "run"),
                          "note": "per-run mean over the window; n = runs per strategy"}}
    return out


# ----------------------------------------------------------------------------
# Figures
# ----------------------------------------------------------------------------

class Colours:
    """Fixed colours for the paper's names, palette colours for the rest, in a
    deterministic order: strategies (config order) first, then scales."""

    def __init__(self, strategies, scales):
        self.map = dict(FIXED_COLOURS)
        spare = [c for c in PALETTE if c not in self.map.values()]
        for name in list(strategies) + list(scales):
            if name not in self.map:
                self.map[name] = spare.pop(0) if spare else plt.cm.tab20(len(self.map) % 20)

    def __getitem__(self, name):
        return self.map[name]


def _safe(name):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", str(name))


def _save(fig, out_dir, name, figures, tight=True):
    """Writes the figure; `tight` crops to its content (a second draw: slow for big figures,
    so figures laid out by hand or by constrained layout pass False)."""
    fig.savefig(out_dir / name, dpi=DPI, bbox_inches="tight" if tight else None)
    plt.close(fig)
    figures.append(name)
    return name


def _wall_corners(wall):
    cx, cy, length, thickness, yaw = wall
    u = np.array([math.cos(yaw), math.sin(yaw)]) * length / 2
    v = np.array([-math.sin(yaw), math.cos(yaw)]) * thickness / 2
    c = np.array([cx, cy])
    return np.array([c + u + v, c - u + v, c - u - v, c + u - v])


def draw_arena(ax, world, overlay=False):
    """Boundary, obstacle walls, start and goal; `overlay` draws outlines only (on maps)."""
    sx, sy = world.arena_size
    ax.add_patch(Rectangle((-sx / 2, -sy / 2), sx, sy, fill=False, ec="black", lw=2, zorder=3))
    for wall in world.walls:
        ax.add_patch(Polygon(_wall_corners(wall), closed=True, zorder=3,
                             fc="none" if overlay else "0.3", ec="white" if overlay else "black",
                             lw=1.0))
    gx, gy, gr = world.goal
    ax.add_patch(Circle((gx, gy), gr, fc="none" if overlay else "#ffd700", ec="black" if not overlay
                        else "white", lw=1.5, zorder=4))
    x, y, heading = world.start
    ax.plot([x], [y], marker=(3, 0, math.degrees(heading) - 90), ms=11, color="black",
            mec="white" if overlay else "black", ls="none", zorder=5)
    margin = 0.05 * max(sx, sy)
    ax.set_xlim(-sx / 2 - margin, sx / 2 + margin)
    ax.set_ylim(-sy / 2 - margin, sy / 2 + margin)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def arena_legend_handles(world):
    walls = [Patch(fc="0.3", ec="black", label="obstacle wall")] if len(world.walls) else []
    return ([Line2D([], [], marker="^", color="black", ls="none", ms=9, label="start (heading)"),
             Patch(fc="#ffd700", ec="black", label=f"goal (r = {world.goal[2]:g} m)")] + walls +
            [Line2D([], [], marker="x", color="black", ls="none", ms=8, label="end of path")])


def draw_path(ax, world, traj, dominant, colours, scale_names):
    """A path from the start, each step coloured by its dominant scale (grey: exploring).
    Returns the scale indices used."""
    points = np.vstack([world.start[:2], traj[:, :2]])
    segments = np.stack([points[:-1], points[1:]], axis=1)
    seg_colours = [EXPLORING_COLOUR if d < 0 or d >= len(scale_names) else colours[scale_names[d]]
                   for d in dominant]
    ax.add_collection(LineCollection(segments, colors=seg_colours, linewidths=1.3, zorder=2))
    ax.plot(points[-1, 0], points[-1, 1], marker="x", color="black", ms=8, mew=2, zorder=6)
    return set(int(d) for d in np.unique(dominant))


def scale_legend_handles(used, colours, scale_names):
    handles = [Line2D([], [], color=colours[scale_names[d]], lw=2.5, label=f"dominant: {scale_names[d]}")
               for d in sorted(used) if 0 <= d < len(scale_names)]
    if any(d < 0 or d >= len(scale_names) for d in used):
        handles.append(Line2D([], [], color=EXPLORING_COLOUR, lw=2.5, label=EXPLORING_LABEL))
    return handles


def bar_chart(out_dir, name, title, categories, strategies, groups, colours, figures, xlabel,
              category_labels=True):
    """Grouped bars (category x strategy) of mean steps with SEM error bars and the
    paper's means as markers. groups[category][strategy] holds mean, sem, paper_mean."""
    width = 0.8 / max(1, len(strategies))
    fig, ax = plt.subplots(figsize=(max(6.0, 1.8 * len(categories) + 2.5), 4.8))
    paper_drawn = False
    for k, strategy in enumerate(strategies):
        xs, means, sems, paper_x, paper_y = [], [], [], [], []
        for c, category in enumerate(categories):
            g = groups[category].get(strategy)
            if not g or g["mean"] is None:
                continue
            x = c - 0.4 + width * (k + 0.5)
            xs.append(x)
            means.append(g["mean"])
            sems.append(g["sem"] or 0.0)
            if g.get("paper_mean") is not None:
                paper_x.append(x)
                paper_y.append(g["paper_mean"])
        ax.bar(xs, means, width * 0.92, yerr=sems, capsize=3, color=colours[strategy],
               label=strategy if xs else f"{strategy} (no completed trials)", ecolor="black",
               error_kw={"lw": 1})
        if paper_x:
            ax.plot(paper_x, paper_y, ls="none", marker="D", ms=6, mfc="white", mec="black",
                    label=None if paper_drawn else "paper's mean", zorder=5)
            paper_drawn = True
    ax.set_xticks(range(len(categories)))
    ax.set_xticklabels(categories if category_labels else [""] * len(categories))
    ax.set_xlabel(xlabel)
    ax.set_ylabel("steps to goal (mean ± SEM)")
    ax.set_title(title)
    ax.set_ylim(bottom=0)
    ax.grid(axis="y", alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: labels[i] == "paper's mean")
    ax.legend([handles[i] for i in order], [labels[i] for i in order], loc="upper left",
              bbox_to_anchor=(1.01, 1.0), frameon=False)
    return _save(fig, out_dir, name, figures)


def _grid(n, per_row):
    cols = max(1, min(n, per_row))
    return (n + cols - 1) // cols, cols


def trajectory_figure(res, out_dir, name, title, world, panels, colours, figures, per_row=4):
    """panels: list of (panel title, trials row or None)."""
    rows, cols = _grid(len(panels), per_row)
    height = 4.4 * rows + 1.0
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, height), squeeze=False)
    used = set()
    notes = []
    for ax, (panel_title, row) in zip(axes.flat, panels):
        draw_arena(ax, world)
        if row is None:
            ax.set_title(f"{panel_title}\n(no completed trial)", fontsize=10)
            continue
        data, why = read_trajectory(res, row)
        if data is None:
            notes.append(f"no trajectory stored: {why}")
            ax.set_title(f"{panel_title}\n(no trajectory stored)", fontsize=10)
            continue
        used |= draw_path(ax, world, *data, colours, res.scale_names)
        outcome = "reached goal" if row.reached_goal else ("timed out" if row.timed_out else "did not reach goal")
        ax.set_title(f"{panel_title}\n{row.steps} steps, {outcome}", fontsize=10)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    handles = scale_legend_handles(used, colours, res.scale_names) + arena_legend_handles(world)
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 5), frameon=False,
               bbox_to_anchor=(0.5, 0.0))
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.7 / height, 1, 1 - 0.35 / height))
    return _save(fig, out_dir, name, figures), notes


def _masked(a):
    return np.ma.masked_invalid(np.asarray(a, dtype=float))


def _extent(x, y):
    dx = (x[-1] - x[0]) / (len(x) - 1) if len(x) > 1 else 1.0
    dy = (y[-1] - y[0]) / (len(y) - 1) if len(y) > 1 else 1.0
    return [x[0] - dx / 2, x[-1] + dx / 2, y[0] - dy / 2, y[-1] + dy / 2]


def _cmap():
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("0.75")
    return cmap


def _limits(arrays):
    finite = [np.nanmax(a) for a in arrays if np.isfinite(a).any()]
    lows = [np.nanmin(a) for a in arrays if np.isfinite(a).any()]
    vmin = min(0.0, min(lows)) if lows else 0.0
    vmax = max(finite) if finite else 1.0
    return vmin, (vmax if vmax > vmin else vmin + 1.0)


def _imshow(ax, world, ms, data, vmin, vmax):
    im = ax.imshow(_masked(data), origin="lower", extent=_extent(ms.x, ms.y), cmap=_cmap(),
                   vmin=vmin, vmax=vmax, interpolation="nearest")
    draw_arena(ax, world, overlay=True)
    return im


def top_cells(res, where, count):
    """Indices of the `count` cells of place_rates `where` with the highest peak rate
    (ties: lower index), reading the cells in blocks."""
    shape = res.h5[where].shape
    n = shape[0]
    peaks = np.empty(n)
    block = max(1, 2_000_000 // max(1, int(np.prod(shape[1:]))))
    for start in range(0, n, block):
        chunk = read_data(res, where, slice(start, start + block))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            flat = chunk.reshape(chunk.shape[0], -1)
            peak = np.nanmax(np.where(np.isfinite(flat), flat, -np.inf), axis=1)
        peaks[start:start + block] = peak
    order = np.argsort(-peaks, kind="stable")[:count]
    return [int(i) for i in order], [float(peaks[i]) for i in order]


def place_field_figure(res, out_dir, name, title, world, ms, scale, figures):
    where, sigma, _ = ms.scales[scale]
    rates = f"{where}/place_rates"
    reward = read_data(res, f"{where}/reward")
    cells, peaks = top_cells(res, rates, N_PLACE_FIELDS)
    fields = [read_data(res, rates, i) for i in cells]
    n_cells = res.h5[rates].shape[0]
    fig = plt.figure(figsize=(16, 6.8))
    # columns: reward map, its colorbar, gap, three place fields, their colorbar
    gs = fig.add_gridspec(2, 7, width_ratios=[2.1, 0.08, 0.32, 1, 1, 1, 0.06],
                          wspace=0.12, hspace=0.38, left=0.045, right=0.955, top=0.86,
                          bottom=0.08)
    ax_r = fig.add_subplot(gs[:, 0])
    vmin, vmax = _limits([reward])
    im = _imshow(ax_r, world, ms, reward, vmin, vmax)
    fig.colorbar(im, cax=fig.add_subplot(gs[:, 1]), label="reward-cell rate (a.u.)")
    ax_r.set_title(f"reward map, scale {scale}")
    vmin, vmax = _limits(fields)
    im = None
    for k, (cell, peak, field) in enumerate(zip(cells, peaks, fields)):
        ax = fig.add_subplot(gs[k // 3, 3 + k % 3])
        im = _imshow(ax, world, ms, field, vmin, vmax)
        ax.set_title(f"place cell {cell} (peak {peak:.3g})", fontsize=9)
        ax.tick_params(labelsize=8)
        ax.xaxis.label.set_size(8)
        if k % 3:
            ax.set_ylabel("")
            ax.tick_params(labelleft=False)
        else:
            ax.yaxis.label.set_size(8)
    if im is not None:
        fig.colorbar(im, cax=fig.add_subplot(gs[:, 6]), label="place-cell rate (a.u.)")
    sigma_txt = f", sigma_r = {sigma:g} m" if sigma is not None else ""
    fig.suptitle(f"{title}: scale {scale}{sigma_txt}, {n_cells} place cells\n"
                 f"reward map and the {len(cells)} cells with the highest peak rate ({MAP_KEY})")
    _save(fig, out_dir, name, figures, tight=False)
    return {"figure": name, "map_set": ms.where, "scale": scale, "cells": cells, "peaks": peaks}


def reward_progress_figure(res, out_dir, name, title, world, sets, figures):
    """sets: {episode: MapSet} of one (strategy, run): rows = scales, columns = episodes."""
    episodes = sorted(sets)
    scales = _ordered(res.scale_names, list(dict.fromkeys(s for e in episodes for s in sets[e].scales)))
    fig, axes = plt.subplots(len(scales), len(episodes), squeeze=False, layout="constrained",
                             figsize=(4.0 * len(episodes) + 1.4, 3.9 * len(scales) + 0.6))
    for r, scale in enumerate(scales):
        maps = {e: read_data(res, f"{sets[e].scales[scale][0]}/reward")
                for e in episodes if scale in sets[e].scales}
        vmin, vmax = _limits(list(maps.values()))
        im = None
        for c, e in enumerate(episodes):
            ax = axes[r, c]
            if e not in maps:
                ax.axis("off")
                continue
            im = _imshow(ax, world, sets[e], maps[e], vmin, vmax)
            ax.set_title(f"scale {scale}, after episode {e}", fontsize=10)
        if im is not None:
            fig.colorbar(im, ax=list(axes[r]), fraction=0.03, pad=0.02,
                         label=f"{scale} reward-cell rate (a.u.)")
    fig.suptitle(f"{title}\n({MAP_KEY})")
    return _save(fig, out_dir, name, figures)


def convergence_figure(out_dir, name, world, pl, strategies, colours, figures):
    first, last = pl["window"]["first"], pl["window"]["last"]
    fig, ax = plt.subplots(figsize=(10, 5.2))
    max_ep = max(max(pl["per_episode"][s]["episode"]) for s in strategies)
    phases = [(-0.5, 0.5, "naive: episode 0", "#e6e6e6"),
              (0.5, 5.5, f"learning: episodes 1..{min(5, max_ep)}", "#dde7f2"),
              (5.5, max_ep + 0.5, f"trained: episodes 6..{max_ep}", "#eaf3e1")]
    phase_handles = []
    for lo, hi, label, colour in phases:
        hi = min(hi, max_ep + 0.5)
        if hi > lo:
            ax.axvspan(lo, hi, color=colour, zorder=0)
            phase_handles.append(Patch(fc=colour, label=label))
    for s in strategies:
        ep = pl["per_episode"][s]
        x = np.array(ep["episode"])
        m = np.array(ep["mean"])
        sem = np.array([v if v is not None else np.nan for v in ep["sem"]])
        ax.plot(x, m, color=colours[s], lw=1.6, marker="o", ms=3, label=s)
        ok = np.isfinite(sem)
        low = np.maximum(m - sem, 0.5 * m)  # the log axis cannot show <= 0
        ax.fill_between(x[ok], low[ok], (m + sem)[ok], color=colours[s], alpha=0.2, lw=0)
        wmean = pl["groups"][s]["mean"]
        if wmean is not None:
            ax.hlines(wmean, first - 0.5, last + 0.5, colors=colours[s], linestyles=":", lw=2)
    ax.plot([], [], color="0.3", ls=":", lw=2, label=f"mean over episodes {first}..{last}")
    handles = ax.get_legend_handles_labels()[0] + phase_handles
    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(LogFormatter(labelOnlyBase=False))
    ax.yaxis.set_minor_formatter(LogFormatter(labelOnlyBase=False, minor_thresholds=(1.2, 0.6)))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True, steps=[1, 2, 5, 10]))
    ax.set_xlabel("episode")
    ax.set_ylabel("steps to goal (mean over runs ± SEM, log scale)")
    ax.set_title(f"{world}: step-count convergence (mean across runs, SEM shading)")
    ax.set_xlim(-0.5, max_ep + 0.5)
    ax.grid(alpha=0.3, which="major", axis="y")
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    return _save(fig, out_dir, name, figures)


def delta_figure(out_dir, name, world, pl, strategies, colours, figures):
    first, last = pl["window"]["first"], pl["window"]["last"]
    fig, axes = plt.subplots(len(strategies), 1, sharex=True, sharey=True, squeeze=False,
                             figsize=(10, 1.9 * len(strategies) + 1.2))
    for ax, s in zip(axes[:, 0], strategies):
        ep = pl["per_episode"][s]
        x = np.array(ep["episode"][1:])
        d = np.array(ep["delta"][1:], dtype=float)
        ax.axhline(0, color="black", ls=":", lw=1)
        ax.bar(x, d, color=colours[s], width=0.8)
        ax.set_ylabel("Δ steps")
        inside = d[(x > first) & (x <= last)]
        spread = (f" (SD of Δ over episodes {first + 1}..{last}: {np.std(inside, ddof=1):.0f} steps)"
                  if inside.size >= 2 else "")
        ax.set_title(f"{s}{spread}", fontsize=10, loc="left", color=colours[s])
        ax.grid(alpha=0.3, axis="y")
    axes[-1, 0].xaxis.set_major_locator(MaxNLocator(integer=True, steps=[1, 2, 5, 10]))
    axes[-1, 0].set_xlabel("episode (Δ = mean steps of this episode − previous episode)")
    fig.suptitle(f"{world}: change in mean step count between successive episodes "
                 "(below 0: improvement; shared y axis)")
    fig.tight_layout()
    return _save(fig, out_dir, name, figures)


# ----------------------------------------------------------------------------
# Report
# ----------------------------------------------------------------------------

def fmt(x, digits=2):
    if x is None:
        return ""
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    return f"{x:.{digits}f}"


def fmt_g(x, digits=4):
    return "undefined" if x is None else f"{x:.{digits}g}"


def fmt_p(p):
    if p is None:
        return "undefined"
    return "< 0.001" if p < 0.001 else f"{p:.4f}"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def comparison_lines(cmp, paper=False):
    out = []
    if cmp.get("left_out"):
        out.append("Left out (fewer than 2 values): " +
                   ", ".join(f"{s} ({why})" for s, why in cmp["left_out"].items()) + ".")
        out.append("")
    a = cmp["anova"]
    if "skipped" in a:
        out.append(f"One-way ANOVA and Tukey HSD skipped: {a['skipped']}.")
        return out
    line = (f"**One-way ANOVA** across {', '.join(cmp['groups_used'])}: F({a['df_between']}, "
            f"{a['df_within']}) = {a['F']:.4g}, p = {fmt_g(a['p'], 3)}, "
            f"eta squared = {a['eta_squared']:.3f}.")
    if paper and "paper_anova" in cmp:
        pa = cmp["paper_anova"]
        line += (f" Paper: F({pa['df_between']}, {pa['df_within']}) = {pa['F']}, "
                 f"p = {pa['p']:.3g}.")
    out.append(line)
    out.append("")
    w, lev = cmp["welch"], cmp["levene"]
    out.append("Assumption checks: **Welch's ANOVA** (unequal variances, statsmodels "
               "anova_oneway(use_var=\"unequal\")): " +
               (f"skipped ({w['skipped']})" if "skipped" in w else
                f"F({w['df_num']:.0f}, {w['df_denom']:.1f}) = {w['F']:.4g}, p = {fmt_g(w['p'], 3)}") +
               "; **Levene's test** (center='median', i.e. Brown-Forsythe): " +
               (f"skipped ({lev['skipped']})" if "skipped" in lev else
                f"W = {lev['W']:.4g}, p = {fmt_g(lev['p'], 3)}") + ".")
    out.append("")
    t = cmp["tukey"]
    header = ["group1", "group2", "meandiff", "p", "lower", "upper", "reject", "Cohen's d"]
    if paper:
        header += ["paper meandiff", "paper p", "paper d"]
    rows = []
    for r in t["rows"]:
        row = [r["group1"], r["group2"], fmt(r["meandiff"]), fmt_p(r["p"]), fmt(r["lower"]),
               fmt(r["upper"]), "yes" if r["reject"] else "no", fmt(r["cohen_d"], 3)]
        if paper:
            row += [fmt(r.get("paper_meandiff"), 1), r.get("paper_p_text") or "",
                    fmt(r.get("paper_cohen_d"), 2)]
        rows.append(row)
    out.append(f"**Tukey HSD** (statsmodels pairwise_tukeyhsd, alpha = {t['alpha']}; "
               "meandiff = mean(group2) − mean(group1)):")
    out.append("")
    out += table(header, rows)
    out.append("")
    out.append(f"Cohen's d: {t['cohen_d_formula']}.")
    if paper and "paper_cohen_d_recomputed" in cmp and any(
            (r["group1"], r["group2"]) in PAPER_COHEN_D for r in t["rows"]):
        out += ["", "The paper quotes d = 0.94 for Multiscale vs Small Scale; this formula on the "
                    f"paper's own meandiff and SEMs (n = 225 each) gives "
                    f"{cmp['paper_cohen_d_recomputed']:.2f}."]
    return out


def image(name, alt):
    return f"![{alt}]({name})"


def report_header(res):
    a = res.attrs
    get = lambda k: a.get(k, "not recorded")  # noqa: E731
    t = res.trials
    lines = [f"# msnav results: {res.experiment}", ""]
    lines += table(["", ""], [
        ["file", f"`{res.path}`"], ["experiment", res.experiment], ["kind", res.kind],
        ["msnav_version", get("msnav_version")], ["git_commit", f"`{get('git_commit')}`"],
        ["created_utc", get("created_utc")], ["host", get("host")],
        ["config_hash", f"`{get('config_hash')}`"],
        ["shard", f"{get('shard_index')} of {get('shard_count')}"],
        ["worlds", ", ".join(res.worlds)], ["strategies", ", ".join(res.strategies)],
        ["scales", ", ".join(res.scale_names)],
        ["rows in /trials", f"{len(t)} ({int(t.failed.sum())} failed, "
                            f"{int(t.timed_out.sum())} timed out)"]])
    if a.get("shard_count", 1) != 1:
        lines += ["", f"**This file holds only shard {get('shard_index')} of "
                      f"{get('shard_count')}**: merge the shards for the whole experiment."]
    lines += ["", "Failed rows are counted and left out of every statistic; timed-out rows "
                  "keep the step count recorded at the time limit. Standard deviations use "
                  "ddof = 1; SEM = SD / sqrt(n).", ""]
    return lines


def path_efficiency_report(res, pe, figs):
    lines = ["## Path efficiency", "", "### Steps per world and strategy", ""]
    rows = []
    for world in res.worlds:
        for s, g in pe[world]["groups"].items():
            paper = ("" if not g["paper_has_world"] else
                     ("not given" if g["paper_mean"] is None else fmt(g["paper_mean"])))
            rows.append([world, s, g["n"], fmt(g["mean"]), fmt(g["sd"]), fmt(g["sem"]),
                         fmt(g["median"], 1), g["n_timed_out"], g["n_failed"], paper])
    lines += table(["world", "strategy", "n", "mean", "SD", "SEM", "median", "timed out",
                    "failed", "paper mean"], rows)
    lines += ["", "n counts completed (not failed) trials. Paper: MODEL.md section 10 "
                  "(blank: a world the paper does not have).", "",
              image(figs["bar"], "mean steps per world and strategy"), ""]
    for world in res.worlds:
        lines += [f"### {world}", ""]
        lines += comparison_lines(pe[world]["comparison"])
        lines += ["", image(figs["trajectories"][world], f"trajectories in {world}"), ""]
        lines += ["Trajectories: one panel per strategy (trial 0, or the first trial that did not "
                  "fail); each step "
                  "is coloured by the scale that dominated its decision, grey while exploring.", ""]
    return lines


def policy_learning_report(res, pl_all, figs):
    lines = []
    for world in res.worlds:
        pl = pl_all[world]
        w = pl["window"]
        first, last = w["first"], w["last"]
        paper = world == PAPER_POLICY_WORLD
        lines += [f"## Policy learning: {world}", "",
                  f"Window: {w['note']}. Paper: mean over episodes 6..50 "
                  "(45 episodes x 5 runs = 225 per strategy).", "",
                  "### Convergence", "", image(figs["convergence"][world], "convergence"), "",
                  image(figs["delta"][world], "delta steps"), "",
                  f"### Mean steps over episodes {first}..{last}", ""]
        rows = [[s, g["n_runs"], g["n"], fmt(g["mean"]), fmt(g["sd"]), fmt(g["sem"]),
                 fmt(g["median"], 1), g["n_timed_out"], g["n_failed"],
                 fmt(g["paper_mean"], 0), fmt(g["paper_sem"], 0)]
                for s, g in pl["groups"].items()]
        lines += table(["strategy", "runs", "n episodes", "mean", "SD", "SEM", "median",
                        "timed out", "failed", "paper mean", "paper SEM"], rows)
        lines += ["", image(figs["window_bar"][world], "window means"), "",
                  "### Episodes pooled: ANOVA, assumption checks, Tukey HSD", "",
                  "Episodes are pooled as independent samples, as in the paper; episodes of one "
                  "run are not independent (the same network learns through them), so the "
                  "p-values below overstate the evidence. The run-level analysis after it "
                  "does not pool them.", ""]
        lines += comparison_lines(pl["comparison"], paper=paper)
        rl = pl["run_level"]
        lines += ["", "### Run-level robustness check", "",
                  f"Each run's mean over episodes {first}..{last}; n = runs per strategy.", ""]
        lines += table(["strategy", "runs", "run means", "mean", "SD", "SEM"],
                       [[s, g["n"], ", ".join(fmt(m, 1) for m in g["run_means"]), fmt(g["mean"]),
                         fmt(g["sd"]), fmt(g["sem"])] for s, g in rl["groups"].items()])
        lines += [""]
        a = rl["comparison"]["anova"]
        lines.append(f"Run-level one-way ANOVA skipped: {a['skipped']}." if "skipped" in a else
                     f"**Run-level one-way ANOVA**: F({a['df_between']}, {a['df_within']}) = "
                     f"{a['F']:.4g}, p = {fmt_g(a['p'], 3)}, eta squared = {a['eta_squared']:.3f} "
                     "(Tukey and the rest in stats.json).")
        lines += ["", "### Trajectories", "", image(figs["trajectories"][world], "trajectories"), "",
                  "Run 0 of each strategy (rows) after the episodes named in each panel; each step "
                  "coloured by its dominant scale, grey while exploring.", ""]
    return lines


def maps_report(res, figs):
    lines = ["## Maps", ""]
    if not figs["maps"] and not figs["reward_progress"]:
        return lines + ["No map sets under /maps.", ""]
    lines += [f"Place fields: per map set and scale, the {N_PLACE_FIELDS} cells with the highest "
              "peak rate (ties: lower index), on a shared colour scale; beside them the scale's "
              "reward map. Grey cells lie inside an obstacle (NaN).", ""]
    for m in figs["maps"]:
        lines += [f"- `{m['map_set']}`, scale {m['scale']}: cells {', '.join(map(str, m['cells']))}",
                  "", image(m["figure"], f"place fields {m['scale']}"), ""]
    for name, where in figs["reward_progress"]:
        lines += [f"Reward maps of `{where}` after each stored episode (colour scale shared "
                  "along a row):", "", image(name, "reward maps over episodes"), ""]
    return lines


# ----------------------------------------------------------------------------
# Orchestration
# ----------------------------------------------------------------------------

def first_completed(res, world, strategy, run=None, index=None):
    t = res.trials
    sel = t[(t.world == world) & (t.strategy == strategy) & ~t.failed]
    if run is not None:
        sel = sel[sel.run == run]
    if index is not None:
        sel = sel[sel["index"] == index]
    sel = sel.sort_values(["run", "index"])
    return next(sel.itertuples(index=False), None)


def make_figures(res, computed, out_dir, colours):
    figures, notes = [], []
    figs = {"trajectories": {}, "maps": [], "reward_progress": [], "convergence": {},
            "delta": {}, "window_bar": {}}
    if res.kind == "path_efficiency":
        pe = computed
        figs["bar"] = bar_chart(out_dir, "steps_bar.png", "Path efficiency: mean steps to goal",
                                res.worlds, res.strategies, {w: pe[w]["groups"] for w in res.worlds},
                                colours, figures, "world")
        for world in res.worlds:
            rows = {s: first_completed(res, world, s) for s in res.strategies
                    if s in pe[world]["groups"]}
            panels = [(s if row is None else f"{s}, trial {row.index}", row)
                      for s, row in rows.items()]
            name, n = trajectory_figure(res, out_dir, f"trajectories_{_safe(world)}.png",
                                        f"{world}: one trajectory per strategy",
                                        res.world_data[world], panels, colours, figures)
            figs["trajectories"][world] = name
            notes += n
    else:
        for world in res.worlds:
            pl = computed[world]
            strategies = [s for s in res.strategies if s in pl["groups"]]
            figs["convergence"][world] = convergence_figure(
                out_dir, f"convergence_{_safe(world)}.png", world, pl, strategies, colours, figures)
            figs["delta"][world] = delta_figure(
                out_dir, f"delta_steps_{_safe(world)}.png", world, pl, strategies, colours, figures)
            w = pl["window"]
            figs["window_bar"][world] = bar_chart(
                out_dir, f"window_means_{_safe(world)}.png",
                f"{world}: mean steps over episodes {w['first']}..{w['last']} (all runs pooled)",
                ["policy learning"], strategies, {"policy learning": pl["groups"]}, colours,
                figures, "", category_labels=False)
            episodes = sorted(res.trials[res.trials.world == world]["index"].unique())
            shown = list(dict.fromkeys(e for e in (0, 5, episodes[-1]) if e in episodes))
            panels = [(f"{s}, run 0, episode {e}", first_completed(res, world, s, run=0, index=e))
                      for s in strategies for e in shown]
            name, n = trajectory_figure(res, out_dir, f"trajectories_{_safe(world)}.png",
                                        f"{world}: policy refinement over episodes (run 0; "
                                        "rows: strategies)", res.world_data[world], panels,
                                        colours, figures, per_row=len(shown))
            figs["trajectories"][world] = name
            notes += n

    for world in res.worlds:
        sets = res.maps[world]
        wd = res.world_data[world]
        if res.kind == "path_efficiency":
            chosen = {"mapping": sets["mapping"]} if "mapping" in sets else {}
        else:  # the last stored episode of run 0 of each strategy
            chosen = {}
            for (s, r, e), ms in sets.items():
                if r == 0:
                    chosen[s] = ms
        for label, ms in chosen.items():
            for scale in ms.scales:
                name = f"place_fields_{_safe(world)}_{_safe(label)}_{_safe(scale)}.png"
                figs["maps"].append(place_field_figure(res, out_dir, name, f"{world} ({ms.where})",
                                                       wd, ms, scale, figures))
        if res.kind == "policy_learning":
            for s in res.strategies:
                per_ep = {e: ms for (ss, r, e), ms in sets.items() if ss == s and r == 0 and ms.scales}
                if per_ep:
                    name = f"reward_maps_{_safe(world)}_{_safe(s)}_run0.png"
                    reward_progress_figure(res, out_dir, name,
                                           f"{world}, {s}, run 0: reward maps after episode"
                                           f"{'s' if len(per_ep) > 1 else ''} "
                                           f"{', '.join(map(str, sorted(per_ep)))}", wd, per_ep,
                                           figures)
                    figs["reward_progress"].append((name, f"/maps/{world}/{s}/run_0"))
    return figs, figures, notes


def summary_lines(res, computed):
    t = res.trials
    lines = [f"{res.experiment} ({res.kind}): {len(res.worlds)} world(s), {len(res.strategies)} "
             f"strategies, {len(t)} rows ({int(t.failed.sum())} failed, "
             f"{int(t.timed_out.sum())} timed out)"]
    for world in res.worlds:
        c = computed[world]
        label = ("mean steps" if res.kind == "path_efficiency" else
                 f"mean steps, episodes {c['window']['first']}..{c['window']['last']}")
        means = ", ".join(f"{s} {fmt(g['mean'], 1) or '-'}" for s, g in c["groups"].items())
        a = c["comparison"]["anova"]
        anova = ("ANOVA skipped" if "skipped" in a else
                 f"ANOVA F = {a['F']:.4g}, p = {fmt_g(a['p'], 3)}")
        lines.append(f"{world}: {label}: {means}; {anova}")
    return lines


def analyze(path, out_dir):
    with open_results(path) as res:
        out_dir.mkdir(parents=True, exist_ok=True)
        colours = Colours(res.strategies, res.scale_names)
        if res.kind == "path_efficiency":
            computed = path_efficiency_stats(res)
        else:
            computed = policy_learning_stats(res)
        figs, figures, notes = make_figures(res, computed, out_dir, colours)

        doc = {"source": {"file": str(Path(path).resolve()),
                          "size_bytes": Path(path).stat().st_size},
               "attributes": {k: v for k, v in res.attrs.items() if k != "config_yaml"},
               "kind": res.kind, "experiment": res.experiment,
               "strategies": res.strategies, "worlds": res.worlds, "scales": res.scale_names,
               "n_rows": int(len(res.trials)), "n_failed": int(res.trials.failed.sum()),
               "worlds_stats": computed, "figures": figures,
               "place_field_figures": figs["maps"], "notes": notes,
               "colours": {k: v for k, v in colours.map.items()
                           if k in res.strategies or k in res.scale_names}}
        (out_dir / "stats.json").write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n")

        lines = report_header(res)
        if res.kind == "path_efficiency":
            lines += path_efficiency_report(res, computed, figs)
        else:
            lines += policy_learning_report(res, computed, figs)
        lines += maps_report(res, figs)
        if notes:
            lines += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
        lines += ["All numbers at full precision: [stats.json](stats.json).", ""]
        report = out_dir / "report.md"
        report.write_text("\n".join(lines))
        return summary_lines(res, computed), report


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Analyse one msnav results file: report.md, stats.json and PNG figures.")
    parser.add_argument("results", type=Path, help="msnav results file (HDF5)")
    parser.add_argument("--out", type=Path, default=None,
                        help="output directory (default: <stem>_report/ next to the results file)")
    args = parser.parse_args(argv)
    out_dir = args.out or args.results.parent / f"{args.results.stem}_report"
    try:
        lines, report = analyze(args.results, out_dir)
    except ResultsError as err:
        print(f"analyze.py: error: {args.results}: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # the results were fine; writing the outputs was not
        print(f"analyze.py: error: cannot write to {out_dir}: {err}", file=sys.stderr)
        return 1
    print("\n".join(lines + [f"report: {report}"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
