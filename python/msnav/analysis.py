"""The analysis of one results file: statistics, figures, report.md and stats.json.

    scripts/analyze.py RESULTS.h5 [--out DIR] [--variant NAME] [--root-seed SEED]

Writes into DIR (default: `<stem>_report/` next to the results file):
  report.md   the report: header from the root attributes, tables, figure links
  stats.json  every computed number at full precision, plus the raw step counts
  *.png       the figures the report links to
A file with one variant and one root seed gets the full report ("worlds_stats" in
stats.json); a file with several gets a compact summary per (variant, root seed)
("slices"), unless --variant / --root-seed pick one. Under the `replace` protocol
both readings are reported ("worlds_stats" at the limit, "worlds_stats_successes_only").
"scale_leads" (per slice too): which scale led each multi-scale strategy's steps, from
the paths (null for a file without them).
A file that cannot be analysed is refused with one line on stderr and exit code 2.
"""

import argparse
import json
import sys
from pathlib import Path

from . import stats
from .figures import Colours, bar_chart, median_row, needs_log, safe, trajectory_figure
from .learning_figures import convergence_figure, convergence_panels_figure, delta_figure
from .map_figures import place_field_figure, reward_progress_figure
from .report import (maps_report, path_efficiency_report, policy_learning_report, report_header,
                     scale_leads_report, slices_report, summary_head, summary_lines)
from .results import ResultsError, load


def _bars(out_dir, stem, title, categories, strategies, groups, colours, figures, xlabel,
          category_labels=True):
    """The linear bar chart, and a log-axis one when the means differ by 10x or more."""
    linear = bar_chart(out_dir, f"{stem}.png", title, categories, strategies, groups, colours,
                       figures, xlabel, category_labels)
    log = (bar_chart(out_dir, f"{stem}_log.png", title + " (log axis)", categories, strategies,
                     groups, colours, figures, xlabel, category_labels, log=True)
           if needs_log(groups) else None)
    return linear, log


def _shown(figs, world, strategy, row, n):
    """Records which trial a trajectory panel shows (stats.json "trajectory_panels")."""
    figs["trajectory_panels"].setdefault(world, []).append(
        {"strategy": strategy, "run": None if row is None else int(row.run),
         "index": None if row is None else int(row.index),
         "steps": None if row is None else int(row.steps), "median_of": int(n)})


def _path_efficiency_figures(res, trials, pe, out_dir, colours, figures, figs):
    figs["bar"], figs["bar_log"] = _bars(
        out_dir, "steps_bar", "Path efficiency: mean steps to goal", res.worlds, res.strategies,
        {w: pe[w]["groups"] for w in res.worlds}, colours, figures, "world")
    notes = []
    for world in res.worlds:
        panels = []
        for s in (s for s in res.strategies if s in pe[world]["groups"]):
            row, n = median_row(trials[(trials.world == world) & (trials.strategy == s)])
            panels.append((s if row is None else f"{s}: trial {row.index}, the median of {n}", row))
            _shown(figs, world, s, row, n)
        name, n = trajectory_figure(res, out_dir, f"trajectories_{safe(world)}.png",
                                    f"{world}: the median trial of each strategy",
                                    res.world_data[world], panels, colours, figures)
        figs["trajectories"][world] = name
        notes += n
    return notes


def _policy_learning_figures(res, trials, computed, out_dir, colours, figures, figs):
    notes = []
    for world in res.worlds:
        pl = computed[world]
        strategies = [s for s in res.strategies if s in pl["groups"]]
        rows = trials[(trials.world == world) & ~trials.failed]
        runs = {s: {r: (g["index"].to_numpy(), g.steps.to_numpy(), g.timed_out.to_numpy())
                    for r, g in rows[rows.strategy == s].sort_values("index").groupby("run")}
                for s in strategies}
        figs["convergence"][world] = convergence_figure(
            out_dir, f"convergence_{safe(world)}.png", world, pl, strategies, colours, figures)
        figs["convergence_panels"][world] = convergence_panels_figure(
            out_dir, f"convergence_panels_{safe(world)}.png", world, pl, runs, strategies,
            colours, figures)
        figs["delta"][world] = delta_figure(
            out_dir, f"delta_steps_{safe(world)}.png", world, pl, strategies, colours, figures)
        w = pl["window"]
        figs["window_bar"][world], figs["window_bar_log"][world] = _bars(
            out_dir, f"window_means_{safe(world)}",
            f"{world}: mean steps over episodes {w['first']}..{w['last']} (all runs pooled)",
            ["policy learning"], strategies, {"policy learning": pl["groups"]}, colours,
            figures, "", category_labels=False)
        episodes = sorted(trials[trials.world == world]["index"].unique())
        shown = list(dict.fromkeys(e for e in (0, 5, episodes[-1]) if e in episodes))
        panels = []
        for s in strategies:
            for e in shown:
                row, n = median_row(trials[(trials.world == world) & (trials.strategy == s)
                                           & (trials["index"] == e)])
                title = f"{s}, episode {e}" + ("" if row is None else
                                                f": run {row.run}, the median of {n}")
                panels.append((title, row))
                _shown(figs, world, s, row, n)
        name, n = trajectory_figure(res, out_dir, f"trajectories_{safe(world)}.png",
                                    f"{world}: policy refinement over episodes (rows: strategies; "
                                    "each panel the median run)", res.world_data[world], panels,
                                    colours, figures, per_row=len(shown))
        figs["trajectories"][world] = name
        notes += n
    return notes


def _map_figures(res, out_dir, figures, figs):
    for world in res.worlds:
        sets = res.maps_of(world)
        wd = res.world_data[world]
        if res.kind == "path_efficiency":
            chosen = {"mapping": sets["mapping"]} if "mapping" in sets else {}
        else:  # the last stored episode of run 0 of each strategy
            chosen = {s: ms for (s, r, e), ms in sets.items() if r == 0}
        for label, ms in chosen.items():
            for scale in ms.scales:
                name = f"place_fields_{safe(world)}_{safe(label)}_{safe(scale)}.png"
                figs["maps"].append(place_field_figure(out_dir, name, f"{world} ({ms.where})",
                                                       wd, ms, scale, figures))
        if res.kind != "policy_learning":
            continue
        for s in res.strategies:
            per_ep = {e: ms for (ss, r, e), ms in sets.items() if ss == s and r == 0 and ms.scales}
            if per_ep:
                name = f"reward_maps_{safe(world)}_{safe(s)}_run0.png"
                ranges = reward_progress_figure(out_dir, name,
                                       f"{world}, {s}, run 0: reward maps after episode"
                                       f"{'s' if len(per_ep) > 1 else ''} "
                                       f"{', '.join(map(str, sorted(per_ep)))}", wd, per_ep,
                                       res.scale_names, figures)
                where = next(iter(per_ep.values())).where.rsplit("/", 1)[0]
                figs["reward_progress"].append((name, where))
                figs["reward_map_ranges"] += [
                    {"figure": name, "map_set": per_ep[e].where, "scale": sc, "vmin": lo,
                     "vmax": hi} for (sc, e), (lo, hi) in ranges.items()]


def make_figures(res, trials, computed, out_dir, colours):
    """Every figure of a one-slice selection `res` (trials: the rows to draw)."""
    figures = []
    figs = {"trajectories": {}, "maps": [], "reward_progress": [], "convergence": {},
            "convergence_panels": {}, "delta": {}, "window_bar": {}, "window_bar_log": {},
            "trajectory_panels": {}, "reward_map_ranges": []}
    draw = (_path_efficiency_figures if res.kind == "path_efficiency"
            else _policy_learning_figures)
    notes = draw(res, trials, computed, out_dir, colours, figures, figs)
    _map_figures(res, out_dir, figures, figs)
    return figs, figures, notes


def _document(res, path, colours, figures):
    return {"source": {"file": str(Path(path).resolve()), "size_bytes": Path(path).stat().st_size},
            "attributes": {k: v for k, v in res.attrs.items() if k != "config_yaml"},
            "format_version": res.format_version, "kind": res.kind,
            "experiment": res.experiment, "strategies": res.strategies, "worlds": res.worlds,
            "scales": res.scale_names, "variants": res.variants, "root_seeds": res.root_seeds,
            "n_rows": int(len(res.trials)), "n_failed": int(res.trials.failed.sum()),
            "figures": figures,
            "colours": {k: v for k, v in colours.map.items()
                        if k in res.strategies or k in res.scale_names}}


def _slice_stats(res):
    return {view: stats.kind_stats(rows, res.kind, res.strategies, res.worlds)
            for view, rows in stats.views(res.trials).items()}


def analyze_slice(res, path, out_dir):
    """The full report of a one-variant, one-root-seed selection."""
    colours = Colours(res.strategies, res.scale_names)
    views = _slice_stats(res)
    computed = views[stats.VIEW_AT_LIMIT]
    successes = views.get(stats.VIEW_SUCCESSES)
    trials = stats.views(res.trials)[stats.VIEW_AT_LIMIT]
    figs, figures, notes = make_figures(res, trials, computed, out_dir, colours)
    leads = stats.scale_leads(res, trials)
    doc = _document(res, path, colours, figures)
    doc.update(variant=res.variants[0], root_seed=res.root_seeds[0], worlds_stats=computed, scale_leads=leads,
               place_field_figures=figs["maps"], trajectory_panels=figs["trajectory_panels"],
               reward_map_ranges=figs["reward_map_ranges"], notes=notes)
    if successes:
        doc["worlds_stats_successes_only"] = successes
    lines = report_header(res)
    report = path_efficiency_report if res.kind == "path_efficiency" else policy_learning_report
    lines += report(res, computed, figs, successes)
    lines += scale_leads_report(res, leads)
    lines += maps_report(figs)
    if notes:
        lines += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    return doc, lines, summary_lines(res, computed)


def analyze_slices(res, path, out_dir):
    """A compact summary of each (variant, root seed) slice of a file that has several."""
    colours = Colours(res.strategies, res.scale_names)
    figures, per_slice, leads, bars, summary = [], {}, {}, {}, [summary_head(res)]
    for variant, seed in res.slices():
        sub = res.select(variant, seed)
        views = per_slice[(variant, seed)] = _slice_stats(sub)
        leads[(variant, seed)] = stats.scale_leads(sub, stats.views(sub.trials)[stats.VIEW_AT_LIMIT])
        at_limit = views[stats.VIEW_AT_LIMIT]
        groups = {w: at_limit[w]["groups"] for w in sub.worlds}
        bars[(variant, seed)] = bar_chart(
            out_dir, f"steps_bar_{safe(variant)}_seed{seed}.png",
            f"{variant}, root seed {seed}: mean steps" + (
                "" if res.kind == "path_efficiency" else " over the episode window"),
            sub.worlds, sub.strategies, groups, colours, figures, "world",
            log=needs_log(groups))
        summary += summary_lines(sub, at_limit, prefix=f"{variant} seed {seed}: ")
    doc = _document(res, path, colours, figures)
    doc["slices"] = [{"variant": v, "root_seed": s,
                      "worlds_stats": views[stats.VIEW_AT_LIMIT], "scale_leads": leads[(v, s)],
                      **({"worlds_stats_successes_only": views[stats.VIEW_SUCCESSES]}
                         if stats.VIEW_SUCCESSES in views else {})}
                     for (v, s), views in per_slice.items()]
    lines = report_header(res) + slices_report(res, per_slice, bars)
    return doc, lines, summary


def analyze(path, out_dir, variant=None, root_seed=None):
    """Writes report.md, stats.json and the figures; returns (summary lines, report path)."""
    with load(path, verify=True) as res:
        if variant is not None or root_seed is not None:
            res = res.select(variant, root_seed)
        out_dir.mkdir(parents=True, exist_ok=True)
        if len(res.slices()) == 1:
            doc, lines, summary = analyze_slice(res.select(), path, out_dir)
        else:
            doc, lines, summary = analyze_slices(res, path, out_dir)
        (out_dir / "stats.json").write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n")
        lines += ["All numbers at full precision: [stats.json](stats.json).", ""]
        report = out_dir / "report.md"
        report.write_text("\n".join(lines))
        return summary, report


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="analyze.py",
        description="Analyse one msnav results file: report.md, stats.json and PNG figures.")
    parser.add_argument("results", type=Path, help="msnav results file (HDF5)")
    parser.add_argument("--out", type=Path, default=None,
                        help="output directory (default: <stem>_report/ next to the results file)")
    parser.add_argument("--variant", default=None,
                        help="analyse only this variant (format_version 2 files)")
    parser.add_argument("--root-seed", type=int, default=None,
                        help="analyse only this root seed (format_version 2 files)")
    args = parser.parse_args(argv)
    out_dir = args.out or args.results.parent / f"{args.results.stem}_report"
    try:
        lines, report = analyze(args.results, out_dir, args.variant, args.root_seed)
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
