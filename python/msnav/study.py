"""The fidelity study: which of the paper's claims hold under which variant, over root seeds.

A study is two experiment files (path efficiency, policy learning) whose variants are
msnav's default, the `authors_code` profile, and each of that profile's choices
toggled alone from each of the two (`default_with_<choice>`, `authors_without_<choice>`),
plus the extra variants listed in EXTRA_VARIANTS. `scripts/fidelity` writes the files,
runs them and calls `claims` on the results.

The claims (the paper's; docs/fidelity.md states them):
- path efficiency, per world: multiscale's mean steps at most 1.1 x the best single
  scale's, and its across-trial SD at most that scale's;
- policy learning, over episodes 6.. : multiscale has the lowest mean; one-way ANOVA
  p < 1e-10; Tukey HSD separates multiscale from each single scale at p < 0.01; and
  the ordering multiscale < large <= medium < small.
"""

import os
import re
import subprocess
from pathlib import Path

import numpy as np
import yaml
from scipy import stats as sps

SINGLE = ("small", "medium", "large")
MULTI = "multiscale"
RATIO_LIMIT = 1.1
ANOVA_P = 1e-10
TUKEY_P = 0.01
FIRST_SCORED_EPISODE = 6

# Choices that act only where something learns while exploiting (Experiment 2).
POLICY_ONLY = {"td_schedule", "td_prediction", "timeout_learning"}

# Variants with a source other than the profile (docs/fidelity.md gives each one's reason).
EXTRA_VARIANTS = {
    "policy_learning": [
        {"name": "default_exploit_frozen",
         "set": {"params.exploit_oja": False, "params.exploit_adjacency": False},
         "source": "the issue: the code's exploitation flags were unknown (they are on in the code)"},
        {"name": "default_td_off", "set": {"params.td_rate": 0},
         "source": "the code's td_learning flag is off unless passed (driver.py:48)"},
        {"name": "authors_td_normalized", "profile": "authors_code",
         "set": {"params.td_prediction": "normalized"},
         "source": "the paper's intent for the TD error (docs/model-notes.md)"},
    ],
    "path_efficiency": [],
}


# --- variants ----------------------------------------------------------------

class _CoreLoader(yaml.SafeLoader):
    """YAML 1.2's booleans (true, false) only, as msnav reads its files: PyYAML's YAML
    1.1 loader makes `off`, `on`, `yes` and `no` booleans, and an enum value such as
    `scale_cooldown: off` would come back as `false`, which msnav refuses."""


_CoreLoader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_CoreLoader.add_implicit_resolver("tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
                                  list("tTfF"))


def load_msnav_yaml(text):
    """msnav's YAML output (`msnav config`, `msnav profile`) as msnav means it."""
    return yaml.load(text, Loader=_CoreLoader)


def profile_choices(msnav, profile="authors_code"):
    """{choice: {dotted key: value}} of a profile, from `msnav profile`."""
    out = subprocess.run([msnav, "profile", profile], check=True, capture_output=True, text=True).stdout
    return load_msnav_yaml(out)[profile]["choices"]


def resolved_default(msnav, experiment, sets=()):
    """The first variant's resolved config of an experiment file (`msnav config`)."""
    cmd = [msnav, "config", str(experiment)]
    for s in sets:
        cmd += ["--set", s]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    doc = load_msnav_yaml(out)
    return doc["variants"][0]["config"]


def default_value(config, key):
    """The value of a dotted override key in a resolved config (params.*, scales.<name>.*, top level)."""
    parts = key.split(".")
    if parts[0] == "params":
        return config["params"][parts[1]]
    if parts[0] == "scales":
        for s in config["scales"]:
            if s["name"] == parts[1]:
                return s["params"][parts[2]]
        raise KeyError(key)
    return config[key]


def _yaml_value(text):
    """A resolved config's textual value as the YAML scalar a variant sets."""
    return load_msnav_yaml(str(text))


def study_variants(kind, choices, config):
    """The variant list of a study of `kind` (path_efficiency or policy_learning)."""
    variants = [{"name": "default"}, {"name": "authors_code", "profile": "authors_code"}]
    chosen = [(n, o) for n, o in choices.items() if not (kind == "path_efficiency" and n in POLICY_ONLY)]
    # Each choice taken back from the profile first, then each added to the default.
    for name, overrides in chosen:
        back = {k: _yaml_value(default_value(config, k)) for k in overrides}
        variants.append({"name": f"authors_without_{name}", "profile": "authors_code", "set": back})
    for name, overrides in chosen:
        variants.append({"name": f"default_with_{name}", "set": dict(overrides)})
    for extra in EXTRA_VARIANTS[kind]:
        variants.append({k: v for k, v in extra.items() if k != "source"})
    return variants


def write_experiment(base_file, out_file, name, sizes, root_seeds, variants, output, extra=None, maps=None,
                     trajectories=True, decisions=False):
    """A study experiment: the paper's file with its sizes, seeds and variants replaced
    (`sizes` may also replace worlds and strategies); no maps unless `maps` gives them,
    without the trials' paths when not `trajectories`, and with their decisions when
    `decisions`."""
    with open(base_file) as f:
        doc = yaml.safe_load(f)
    doc.pop("seed", None)
    doc.pop("output", None)
    doc["name"] = name
    doc.update(sizes)
    doc["root_seeds"] = list(root_seeds)
    doc["maps"] = maps or {"enabled": False}
    if not trajectories:
        doc["trajectories"] = False
    if decisions:
        doc["decisions"] = True
    for k, v in (extra or {}).items():
        doc.setdefault("params", {})[k] = v
    doc["variants"] = variants
    # Paths relative to the new file's folder, as the paper's are to theirs.
    here = out_file.parent.resolve()
    rel = lambda p: os.path.relpath(Path(p).resolve(), here)  # noqa: E731
    doc["worlds"] = [rel(base_file.parent / w) for w in doc["worlds"]]
    doc["output"] = rel(output)
    header = ("# Generated by scripts/fidelity from " + base_file.name + ": edit the script, not this file.\n")
    out_file.parent.mkdir(parents=True, exist_ok=True)
    out_file.write_text(header + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None))


# --- claims --------------------------------------------------------------------

def views(trials):
    """{view: rows}: 'at the limit' (first attempts, time-outs counted at the limit)
    and 'successes' (final attempts that reached the goal: the authors' analysis)."""
    final = trials[~trials.replaced]
    return {"at_limit": trials[trials.attempt == 0], "successes": final[final.reached_goal]}


def path_efficiency_claims(rows):
    """Per world: the multiscale / best-single ratio of means and SDs, and both claims."""
    out = {}
    for world, g in rows.groupby("world", sort=False):
        steps = {s: g[g.strategy == s].steps.to_numpy(float) for s in g.strategy.unique()}
        singles = {s: v for s, v in steps.items() if s in SINGLE and len(v)}
        if MULTI not in steps or not len(steps[MULTI]) or not singles:
            out[world] = {"ratio": np.nan, "passes_ratio": False, "passes_sd": False}
            continue
        best = min(singles, key=lambda s: singles[s].mean())
        multi = steps[MULTI]
        sd_m = multi.std(ddof=1) if len(multi) > 1 else 0.0
        sd_b = singles[best].std(ddof=1) if len(singles[best]) > 1 else 0.0
        ratio = multi.mean() / singles[best].mean()
        timed_out = {s: int(g[g.strategy == s].timed_out.sum()) for s in steps}
        out[world] = {"ratio": ratio, "best": best, "means": {s: v.mean() for s, v in steps.items()},
                      "n": {s: len(v) for s, v in steps.items()}, "exploring": exploring_shares(g),
                      "sd_multi": sd_m, "sd_best": sd_b, "timed_out": timed_out,
                      "passes_ratio": bool(ratio <= RATIO_LIMIT), "passes_sd": bool(sd_m <= sd_b)}
    return out


def tukey_multi_p(samples):
    """Tukey HSD p-values of multiscale against each single scale (statsmodels)."""
    from statsmodels.stats.multicomp import pairwise_tukeyhsd
    names = [s for s in samples if len(samples[s])]
    values = np.concatenate([samples[s] for s in names])
    labels = np.concatenate([[s] * len(samples[s]) for s in names])
    res = pairwise_tukeyhsd(values, labels)
    out = {}
    groups = list(res.groupsunique)
    k = 0
    for i in range(len(groups)):
        for j in range(i + 1, len(groups)):
            a, b = groups[i], groups[j]
            if MULTI in (a, b):
                other = b if a == MULTI else a
                out[other] = float(res.pvalues[k])
            k += 1
    return out


def exploring_shares(rows):
    """{"single": share, "multiscale": share}: the counted steps taken exploring (no scale
    leading), pooled over the single-scale strategies and for multiscale; NaN where the
    rows lack exploring_steps (files of older builds)."""
    def share(g):
        if not len(g) or g.exploring_steps.isna().any():
            return np.nan
        return float(g.exploring_steps.sum() / max(g.steps.sum(), 1))
    return {"single": share(rows[rows.strategy.isin(SINGLE)]), MULTI: share(rows[rows.strategy == MULTI])}


def policy_learning_claims(rows):
    """The four Experiment 2 claims on episodes >= 6 of one variant and seed."""
    scored = rows[rows["index"] >= FIRST_SCORED_EPISODE]
    samples = {s: scored[scored.strategy == s].steps.to_numpy(float) for s in (*SINGLE, MULTI)}
    means = {s: (v.mean() if len(v) else np.nan) for s, v in samples.items()}
    present = [s for s in samples if len(samples[s])]
    if len(present) < 2 or any(len(samples[s]) < 2 for s in present):
        return {"means": means, "exploring": exploring_shares(scored), "passes_lowest": False,
                "passes_anova": False, "passes_tukey": False, "passes_order": False}
    f, p = sps.f_oneway(*[samples[s] for s in present])
    tukey = tukey_multi_p(samples) if MULTI in present else {}
    lowest = min(present, key=lambda s: means[s])
    order = all(s in present for s in (*SINGLE, MULTI)) and (
        means[MULTI] < means["large"] <= means["medium"] < means["small"])
    timed_out = {s: int(scored[scored.strategy == s].timed_out.sum()) for s in present}
    return {"means": means, "F": float(f), "p": float(p), "tukey_p": tukey, "timed_out": timed_out,
            "exploring": exploring_shares(scored),
            "n": {s: len(samples[s]) for s in present},
            "passes_lowest": lowest == MULTI, "passes_anova": bool(p < ANOVA_P),
            "passes_tukey": bool(tukey) and all(tukey.get(s, 1.0) < TUKEY_P for s in SINGLE if s in present),
            "passes_order": bool(order)}


def claims(trials, kind):
    """{view: {variant: {root_seed: claims}}} for a study's trials table."""
    fn = path_efficiency_claims if kind == "path_efficiency" else policy_learning_claims
    ok = trials[~trials.failed]
    out = {}
    for view, rows in views(ok).items():
        out[view] = {}
        for (variant, seed), g in rows.groupby(["variant", "root_seed"], sort=False):
            out[view].setdefault(variant, {})[int(seed)] = fn(g)
    return out


def pass_counts(per_seed, kind):
    """{claim: (passes, seeds)} over the seeds of one variant."""
    seeds = list(per_seed.values())
    if kind == "path_efficiency":
        worlds = sorted({w for c in seeds for w in c})
        out = {}
        for w in worlds:
            out[f"ratio:{w}"] = (sum(c[w]["passes_ratio"] for c in seeds if w in c), len(seeds))
            out[f"sd:{w}"] = (sum(c[w]["passes_sd"] for c in seeds if w in c), len(seeds))
        out["all_worlds"] = (sum(all(c[w]["passes_ratio"] and c[w]["passes_sd"] for w in c) for c in seeds),
                             len(seeds))
        return out
    names = ("lowest", "anova", "tukey", "order")
    out = {n: (sum(c[f"passes_{n}"] for c in seeds), len(seeds)) for n in names}
    out["all"] = (sum(all(c[f"passes_{n}"] for n in names) for c in seeds), len(seeds))
    return out


def score(per_seed, kind):
    """One number to rank variants by: the claims passed, summed over seeds."""
    counts = pass_counts(per_seed, kind)
    keys = [k for k in counts if k not in ("all", "all_worlds")]
    return sum(counts[k][0] for k in keys)
