"""The Markdown report: a header from the root attributes, the statistics of msnav.stats
as tables beside the paper's numbers, and links to the figures."""

import numpy as np

from . import paper
from .map_figures import N_PLACE_FIELDS
from .stats import VIEW_AT_LIMIT, VIEW_SUCCESSES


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


EXPLORING_NOTE = ("Exploring: the share of the group's steps taken exploring rather than on a decision's "
                  "drive (no valid scale, a loop escape, or a scale cooldown's lock-out). A group that "
                  "explores for most of its steps found the goal by exploring, not by its reward map "
                  "(docs/fidelity-why.md).")


def fmt_share(x):
    """A share as a whole percentage, '-' where unknown."""
    return "-" if x is None else f"{100 * x:.0f}%"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def image(name, alt):
    """A figure link, or a line saying why there is none (name None: a file without
    trajectories)."""
    return f"![{alt}]({name})" if name else f"(no figure of {alt}: the file holds no trajectories)"


def anova_text(a):
    return ("ANOVA skipped" if "skipped" in a else
            f"ANOVA F = {a['F']:.4g}, p = {fmt_g(a['p'], 3)}")


def comparison_lines(cmp, paper_columns=False):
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
    if paper_columns and "paper_anova" in cmp:
        pa = cmp["paper_anova"]
        line += (f" Paper: F({pa['df_between']}, {pa['df_within']}) = {pa['F']}, "
                 f"p = {pa['p']:.3g}.")
    out += [line, ""]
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
    if paper_columns:
        header += ["paper meandiff", "paper p", "paper d"]
    rows = []
    for r in t["rows"]:
        row = [r["group1"], r["group2"], fmt(r["meandiff"]), fmt_p(r["p"]), fmt(r["lower"]),
               fmt(r["upper"]), "yes" if r["reject"] else "no", fmt(r["cohen_d"], 3)]
        if paper_columns:
            row += [fmt(r.get("paper_meandiff"), 1), r.get("paper_p_text") or "",
                    fmt(r.get("paper_cohen_d"), 2)]
        rows.append(row)
    out.append(f"**Tukey HSD** (statsmodels pairwise_tukeyhsd, alpha = {t['alpha']}; "
               "meandiff = mean(group2) − mean(group1)):")
    out.append("")
    out += table(header, rows)
    out.append("")
    out.append(f"Cohen's d: {t['cohen_d_formula']}.")
    if paper_columns and "paper_cohen_d_recomputed" in cmp and any(
            (r["group1"], r["group2"]) in paper.COHEN_D for r in t["rows"]):
        out += ["", "The paper quotes d = 0.94 for Multiscale vs Small Scale; this formula on the "
                    f"paper's own meandiff and SEMs (n = 225 each) gives "
                    f"{cmp['paper_cohen_d_recomputed']:.2f}."]
    return out


def report_header(res):
    a = res.attrs
    get = lambda k: a.get(k, "not recorded")  # noqa: E731
    t = res.trials
    rows = [["file", f"`{res.path}`"], ["experiment", res.experiment], ["kind", res.kind],
            ["msnav_version", get("msnav_version")], ["git_commit", f"`{get('git_commit')}`"],
            ["created_utc", get("created_utc")], ["host", get("host")],
            ["numerics", get("numerics")], ["command_line", f"`{get('command_line')}`"],
            ["config_hash", f"`{get('config_hash')}`"],
            ["shard", f"{get('shard_index')} of {get('shard_count')}"],
            ["worlds", ", ".join(res.worlds)], ["strategies", ", ".join(res.strategies)],
            ["scales", ", ".join(res.scale_names)]]
    if res.format_version >= 2:
        rows += [["variants", ", ".join(res.variants)],
                 ["root seeds", ", ".join(map(str, res.root_seeds))]]
    rows.append(["rows in /trials", f"{len(t)} ({int(t.failed.sum())} failed, "
                                    f"{int(t.timed_out.sum())} timed out"
                                    + (f", {int(t.replaced.sum())} replaced" if t.replaced.any()
                                       else "") + ")"])
    lines = [f"# msnav results: {res.experiment}", ""] + table(["", ""], rows)
    if a.get("shard_count", 1) != 1:
        lines += ["", f"**This file holds only shard {get('shard_index')} of "
                      f"{get('shard_count')}**: merge the shards for the whole experiment."]
    lines += ["", "Failed rows are counted and left out of every statistic; timed-out rows "
                  "keep the step count recorded at the time limit. Standard deviations use "
                  "ddof = 1; SEM = SD / sqrt(n).", ""]
    return lines


def groups_table(worlds, computed, paper_column=True):
    rows = []
    for world in worlds:
        for s, g in computed[world]["groups"].items():
            known = ("" if not g.get("paper_has_world") else
                     ("not given" if g["paper_mean"] is None else fmt(g["paper_mean"])))
            rows.append([world, s, g["n"], fmt(g["mean"]), fmt(g["sd"]), fmt(g["sem"]),
                         fmt(g["median"], 1), g["n_timed_out"], g["n_failed"],
                         fmt_share(g.get("exploring_share"))] + ([known] if paper_column else []))
    return table(["world", "strategy", "n", "mean", "SD", "SEM", "median", "timed out",
                  "failed", "exploring"] + (["paper mean"] if paper_column else []), rows)


def successes_lines(worlds, other, unit):
    """The `replace` protocol's second reading: its groups and ANOVA per world."""
    lines = [f"### The same, {VIEW_SUCCESSES}", "",
             f"Under the `replace` protocol a timed-out {unit} is replaced by a fresh attempt. "
             f"Above: {VIEW_AT_LIMIT} (first attempts only, attempt = 0). Here: the {unit}s "
             "that reached the goal and were not replaced (every successful attempt).", ""]
    lines += groups_table(worlds, other, paper_column=False)
    lines += [""] + [f"- {w}: {anova_text(other[w]['comparison']['anova'])}" for w in worlds]
    return lines + [""]


def path_efficiency_report(res, pe, figs, successes=None):
    lines = ["## Path efficiency", "", "### Steps per world and strategy", ""]
    lines += groups_table(res.worlds, pe)
    lines += ["", EXPLORING_NOTE, "",
              "n counts completed (not failed) trials. Paper: docs/model.md, \"The paper's results\" "
              "(blank: a world the paper does not have). A hatched bar has timed-out "
              "trials: their steps stop at the limit, so the mean and SEM understate the "
              "group (a group that always timed out has an SEM near 0).", "",
              image(figs["bar"], "mean steps per world and strategy"), ""]
    if figs.get("bar_log"):
        lines += ["Means that differ by 10x or more, on a log axis:", "",
                  image(figs["bar_log"], "mean steps per world and strategy, log axis"), ""]
    if successes:
        lines += successes_lines(res.worlds, successes, "trial")
    for world in res.worlds:
        lines += [f"### {world}", ""]
        lines += comparison_lines(pe[world]["comparison"])
        lines += ["", image(figs["trajectories"][world], f"trajectories in {world}"), ""]
        lines += ["Trajectories: one panel per strategy, the trial with the median step count "
                  "(named in its panel); each step is coloured by the scale that dominated its "
                  "decision, grey while exploring. The arrow marks the start and its heading.", ""]
    return lines


def policy_learning_report(res, pl_all, figs, successes=None):
    lines = []
    for world in res.worlds:
        pl = pl_all[world]
        w = pl["window"]
        first, last = w["first"], w["last"]
        known = world == paper.POLICY_WORLD
        lines += [f"## Policy learning: {world}", "",
                  f"Window: {w['note']}. Paper: mean over episodes 6..50 "
                  "(45 episodes x 5 runs = 225 per strategy).", "",
                  "### Convergence", "",
                  "Per strategy: the median over runs and its interquartile band, each run "
                  "as a thin line:", "", image(figs["convergence_panels"][world], "convergence per strategy"),
                  "", "As in the paper: the mean over runs with SEM shading:", "",
                  image(figs["convergence"][world], "convergence"), "",
                  image(figs["delta"][world], "delta steps"), "",
                  f"### Mean steps over episodes {first}..{last}", ""]
        rows = [[s, g["n_runs"], g["n"], fmt(g["mean"]), fmt(g["sd"]), fmt(g["sem"]),
                 fmt(g["median"], 1), g["n_timed_out"], g["n_failed"], fmt_share(g.get("exploring_share")),
                 fmt(g["paper_mean"], 0), fmt(g["paper_sem"], 0)]
                for s, g in pl["groups"].items()]
        lines += table(["strategy", "runs", "n episodes", "mean", "SD", "SEM", "median",
                        "timed out", "failed", "exploring", "paper mean", "paper SEM"], rows)
        lines += ["", EXPLORING_NOTE]
        lines += ["", image(figs["window_bar"][world], "window means"), ""]
        if figs["window_bar_log"].get(world):
            lines += [image(figs["window_bar_log"][world], "window means, log axis"), ""]
        if successes:
            lines += successes_lines([world], successes, "episode")
        lines += ["### Episodes pooled: ANOVA, assumption checks, Tukey HSD", "",
                  "Episodes are pooled as independent samples, as in the paper; episodes of one "
                  "run are not independent (the same network learns through them), so the "
                  "p-values below overstate the evidence. The run-level analysis after it "
                  "does not pool them.", ""]
        lines += comparison_lines(pl["comparison"], paper_columns=known)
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
                  "Rows: strategies; columns: episodes. Each panel shows the run whose step "
                  "count in that episode is the median over runs (named in the panel); each step "
                  "coloured by its dominant scale, grey while exploring.", ""]
    return lines


def scale_leads_report(res, leads):
    """The "Which scale led" section: per multi-scale strategy the shares of its steps each
    scale led and the share exploring (stats.scale_leads), or one line for a file without paths."""
    lines = ["## Which scale led", ""]
    if leads is None:
        return lines + ["The file was run with `trajectories: false`: it holds no paths, so which scale led "
                        "each step is not known.", ""]
    episodes = res.kind == "policy_learning"
    unit = "episodes" if episodes else "trials"
    entries = [(w, s, e) for w, per in leads.items() for s, e in per.items()]
    shown = [(w, s, e) for w, s, e in entries if e.get("n")]
    left_out = []
    for w, s, e in entries:
        if "skipped" in e:
            left_out.append(f"{s} in {w} ({e['skipped']})")
        elif e["n_without_path"]:
            left_out.append(f"{e['n_without_path']} of the {unit} of {s} in {w}, which have no stored path")
        elif not e["n"]:
            left_out.append(f"{s} in {w} (no {unit} that did not fail)")
    if not entries:
        lines.append("No strategy here fuses more than one scale.")
    if shown:
        scales = [c for c in res.scale_names if any(c in e["scales"] for _, _, e in shown)]
        rows = []
        for w, s, e in shown:
            window = [f"{e['episodes']['first']}..{e['episodes']['last']}"] if episodes else []
            shares = [fmt_share(e["shares"][c]) if c in e["scales"] else "" for c in scales]
            rows.append([w, s] + window + [e["n"], e["n_steps"]] + shares + [fmt_share(e["exploring"])])
        lines += table(["world", "strategy"] + (["episodes", "n episodes"] if episodes else ["trials"])
                       + ["steps"] + scales + ["exploring"], rows)
        pooled = "episodes in the window (all runs)" if episodes else "trials"
        lines += ["", "Per strategy that fuses several scales: the share of its counted steps whose decision "
                      "each scale dominated (`dominant_scale`), and the share exploring (no scale leading), "
                      f"pooled over the {pooled} that did not fail; {VIEW_AT_LIMIT}. Blank: a scale the "
                      "strategy does not have."]
    if left_out:
        lines += ["", "Left out: " + "; ".join(left_out) + "."]
    return lines + [""]


def maps_report(figs):
    lines = ["## Maps", ""]
    if not figs["maps"] and not figs["reward_progress"]:
        return lines + ["No map sets under /maps.", ""]
    lines += [f"Place fields: per map set and scale, the {N_PLACE_FIELDS} cells with the highest "
              "peak rate (ties: lower index), on a shared colour scale; beside them the scale's "
              "reward map. Grey cells lie inside an obstacle (NaN). Thin lines along a wall's "
              "extended axis are the model, not the grid: the boundary vector cells that look "
              "along the wall see its end face only from a strip as wide as the wall "
              "(docs/model-notes.md).", ""]
    for m in figs["maps"]:
        lines += [f"- `{m['map_set']}`, scale {m['scale']}: cells {', '.join(map(str, m['cells']))}",
                  "", image(m["figure"], f"place fields {m['scale']}"), ""]
    for name, where in figs["reward_progress"]:
        lines += [f"Reward maps of `{where}` after each stored episode (a colour scale per "
                  "panel, from 0 to the maximum printed in its title):", "",
                  image(name, "reward maps over episodes"), ""]
    return lines


def summary_head(res):
    t = res.trials
    return (f"{res.experiment} ({res.kind}): {len(res.worlds)} world(s), {len(res.strategies)} "
            f"strategies, {len(t)} rows ({int(t.failed.sum())} failed, "
            f"{int(t.timed_out.sum())} timed out)")


def summary_lines(res, computed, prefix=""):
    """The lines printed on stdout: a head line, then one per world."""
    lines = [] if prefix else [summary_head(res)]
    for world in res.worlds:
        c = computed[world]
        label = ("mean steps" if res.kind == "path_efficiency" else
                 f"mean steps, episodes {c['window']['first']}..{c['window']['last']}")
        means = ", ".join(f"{s} {fmt(g['mean'], 1) or '-'}" for s, g in c["groups"].items())
        lines.append(f"{prefix}{world}: {label}: {means}; {anova_text(c['comparison']['anova'])}")
    return lines


def _paper_mean(kind, world, strategy):
    if kind == "path_efficiency":
        return paper.PATH_EFFICIENCY.get(world, {}).get(strategy)
    return paper.POLICY_MEANS.get(strategy) if world == paper.POLICY_WORLD else None


def variants_side_by_side(res, per_slice):
    """One table: per world and strategy, each variant's mean steps (the median over its
    root seeds, with their range) beside the paper's, under the first view (time-outs at
    the limit)."""
    variants = list(dict.fromkeys(v for v, _ in per_slice))
    header = ["world", "strategy"] + variants + ["paper"]
    rows = []
    for world in res.worlds:
        for strategy in res.strategies:
            cells = []
            for v in variants:
                means = [next(iter(views.values()))[world]["groups"].get(strategy, {}).get("mean")
                         for (vv, _), views in per_slice.items() if vv == v and world in next(iter(views.values()))]
                means = [m for m in means if m is not None and m == m]
                if not means:
                    cells.append("-")
                elif len(means) == 1:
                    cells.append(fmt(means[0], 0))
                else:
                    cells.append(f"{fmt(sorted(means)[len(means) // 2], 0)} [{fmt(min(means), 0)}, "
                                 f"{fmt(max(means), 0)}]")
            ref = _paper_mean(res.kind, world, strategy)
            rows.append([world, strategy] + cells + [fmt(ref, 0) if ref is not None else "-"])
    seeds = sorted({s for _, s in per_slice})
    note = (f"Mean steps per variant{', the median [min, max] over root seeds ' + ', '.join(map(str, seeds)) if len(seeds) > 1 else ''}"
            f" (time-outs counted at the limit), beside the paper's.")
    return ["## Variants side by side", "", note, ""] + table(header, rows) + [""]


def slices_report(res, per_slice, bars):
    """Several variants or root seeds: a side-by-side table, then each slice's groups
    and ANOVA, compactly."""
    lines = [f"The file holds {len(per_slice)} slices (variant x root seed). Each is summarised "
             "below; for one slice's full report (trajectories, maps, Tukey tables) run "
             "`scripts/analyze.py FILE --variant NAME --root-seed SEED`.", ""]
    lines += variants_side_by_side(res, per_slice)
    for (variant, seed), views in per_slice.items():
        sub = res.select(variant, seed)
        lines += [f"## Variant {variant}, root seed {seed}", ""]
        for view, computed in views.items():
            if len(views) > 1:
                lines += [f"### {view}", ""]
            lines += groups_table(sub.worlds, computed, paper_column=False)
            lines += [""] + [f"- {w}: {anova_text(computed[w]['comparison']['anova'])}"
                             + (f" (episodes {computed[w]['window']['first']}.."
                                f"{computed[w]['window']['last']})" if "window" in computed[w]
                                else "") for w in sub.worlds] + [""]
        lines += [image(bars[(variant, seed)], f"mean steps, {variant} seed {seed}"), ""]
    return lines
