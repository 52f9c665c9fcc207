"""docs/fidelity.md from the fidelity study's result files (scripts/fidelity report).

Every number in the page is read from results/fidelity/*.h5 (and the study's run
times from results/fidelity/times.json); nothing is typed by hand.
"""

import functools
import json
import os
import re
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import NamedTuple

import numpy as np

from . import paper, study
from .report import table
from .results import load
from .stages import (ADJACENCY_STRENGTH, HISTORY, HISTORY_FROZEN, HISTORY_MAPPED_4H, HISTORY_MAPPED_6H, HISTORY_MASK,
                     LAST_COMMIT_12H, LAST_COMMIT_CURVE, LAST_COMMIT_MAPPINGS, LOOP_DETECTOR, LOOP_EXPLORING_ABOVE,
                     MEDIUM_CELLS, NORM_MAP_EPISODES, NORM_TD_NORMALIZED, NORM_TD_OFF, NORM_TD_RATES, NORM_TRIALS,
                     LOOP_HELD_CLAIMS, OVERLAP_CUT, OVERLAP_CUT_SHARES, OVERLAP_CUT_SIZED, OVERLAP_SIZE_FACTORS,
                     PHASE_LENGTHS, SHORT, STAGES,
                     last_commit_mapped, untracked_files)

TITLE = {"path_efficiency": "Experiment 1: path efficiency", "policy_learning": "Experiment 2: policy learning"}
VIEW_TITLE = {"at_limit": "time-outs counted at the limit (msnav's protocol)",
              "successes": "successes only (the authors' analysis: timed-out trials replaced or dropped)"}
def _table(header, rows):
    return "\n".join(table(header, rows)) + "\n"


def _frac(pair):
    return f"{pair[0]}/{pair[1]}"


def _spread(values, digits=0):
    """median [min, max] of finite values."""
    v = np.array([x for x in values if x is not None and np.isfinite(x)], float)
    if not len(v):
        return "-"
    fmt = f"{{:.{digits}f}}"
    return f"{fmt.format(np.median(v))} [{fmt.format(v.min())}, {fmt.format(v.max())}]"


def _short_world(w):
    return w.split("_")[0]


def exp1_section(per_variant, order):
    worlds = sorted({w for v in per_variant.values() for c in v.values() for w in c})
    header = ["variant", "all worlds pass"] + [f"{_short_world(w)} ratio" for w in worlds] + \
             [f"{_short_world(w)} SD ok" for w in worlds] + ["exploring: single / multi"]
    rows = []
    for v in order:
        if v not in per_variant:
            continue
        seeds = per_variant[v]
        counts = study.pass_counts(seeds, "path_efficiency")
        ratios = [_spread([c[w]["ratio"] for c in seeds.values() if w in c], 2) +
                  f" ({_frac(counts['ratio:' + w])})" for w in worlds]
        sds = [_frac(counts["sd:" + w]) for w in worlds]
        rows.append([v, _frac(counts["all_worlds"])] + ratios + sds +
                    [_exploring([c[w] for c in seeds.values() for w in c])])
    text = ("Ratio: multiscale's mean steps over the best single scale's, median [min, max] over the "
            "root seeds, and in brackets the seeds where it is at most 1.1. SD ok: the seeds where "
            "multiscale's across-trial SD is at most the best single scale's. Exploring: the share of "
            "steps taken exploring (no scale leading), pooled over the single-scale agents, and the "
            "multiscale agent's, each the median over the worlds and seeds.\n\n")
    return text + _table(header, rows)


def exp1_means(per_variant, variants):
    worlds = sorted({w for v in per_variant.values() for c in v.values() for w in c})
    rows = []
    for v in variants:
        if v not in per_variant:
            continue
        for w in worlds:
            seeds = [c[w] for c in per_variant[v].values() if w in c]
            cells = []
            for s in ("small", "medium", "large", "multiscale"):
                means = [c["means"].get(s, np.nan) for c in seeds]
                tos = sum(c["timed_out"].get(s, 0) for c in seeds)
                ref = paper.PATH_EFFICIENCY.get(w, {}).get(s)
                cells.append(_spread(means) + (f", {tos} t/o" if tos else "") +
                             (f" ({ref:g})" if ref else ""))
            rows.append([v, _short_world(w)] + cells)
    return ("Mean steps per strategy, median [min, max] over the root seeds, with the time-outs "
            "summed over seeds, and the paper's mean in brackets.\n\n" +
            _table(["variant", "world", "small", "medium", "large", "multiscale"], rows))


def _exploring(per_seed):
    """"single / multi" exploring shares, each the median over the claims given (one per seed,
    or per world and seed; "-" without them)."""
    cells = []
    for who in ("single", study.MULTI):
        v = [c.get("exploring", {}).get(who, np.nan) for c in per_seed]
        v = [x for x in v if np.isfinite(x)]
        cells.append(f"{np.median(v):.0%}" if v else "-")
    return " / ".join(cells)


def exp2_section(per_variant, order):
    header = ["variant", "all four", "lowest", "ANOVA p<1e-10", "Tukey p<0.01", "ordering", "F",
              "small", "medium", "large", "multiscale", "exploring: single / multi"]
    rows = []
    for v in order:
        if v not in per_variant:
            continue
        seeds = per_variant[v]
        counts = study.pass_counts(seeds, "policy_learning")
        means = [_spread([c["means"][s] for c in seeds.values()]) for s in ("small", "medium", "large", "multiscale")]
        rows.append([v, _frac(counts["all"]), _frac(counts["lowest"]), _frac(counts["anova"]),
                     _frac(counts["tukey"]), _frac(counts["order"]),
                     _spread([c.get("F", np.nan) for c in seeds.values()], 1)] + means +
                    [_exploring(seeds.values())])
    ref = ", ".join(f"{s} {paper.POLICY_MEANS[s]:g}" for s in ("small", "medium", "large", "multiscale"))
    text = ("Claims passed over the root seeds; F and the mean steps over the scored episodes per strategy "
            f"as median [min, max] over the seeds (paper: {ref}, F = {paper.POLICY_ANOVA['F']:g}). Exploring: "
            "the median over the seeds of the share of scored steps taken exploring (no scale leading), pooled "
            "over the single-scale agents, and the multiscale agent's.\n\n")
    return text + _table(header, rows)


FULL_STAGES = ("final", "key", "screened", "replay_final")  # the study's full-size files (sourced variants)


def exp1_trials(results, stages):
    """The /trials rows of Experiment 1's files of `stages`, in one table (None: no file)."""
    import pandas as pd
    tables = []
    for stage in stages:
        for path in stage_files(results, "path_efficiency", stage):
            with load(path) as res:
                tables.append(res.trials)
    return pd.concat(tables, ignore_index=True) if tables else None


def stage_files(results, kind, stage):
    """The merged file of a stage, or, while its run is unfinished, the shards that are
    complete (one root seed each; an unfinished shard is still a journal)."""
    merged = results / f"{SHORT[kind]}_{stage}.h5"
    if merged.exists():
        return [merged]
    return sorted(results.glob(f"{SHORT[kind]}_{stage}.shard-*-of-*.h5"))


def merged_file(results, kind, stage):
    """A stage's merged file, or None before its run has finished: the sections that read
    one stage's file wait for the merge rather than show one seed's shard (the run table
    names the unfinished seeds)."""
    merged = results / f"{SHORT[kind]}_{stage}.h5"
    return merged if merged.exists() else None


@functools.lru_cache(maxsize=None)
def _file_claims(path, stamp, kind):
    """study.claims of one result file, computed once per report for each (modification
    time, size) `stamp` of the file: several sections read the same full-size files."""
    with load(Path(path)) as res:
        return study.claims(res.trials, kind)


def _claims_of(results, kind, stages):
    """The claims of every variant and seed in the result files of `stages` (new dicts
    down to the variants; a seed's claims are shared with the cache, and read only)."""
    merged = {}
    for stage in stages:
        for path in stage_files(results, kind, stage):
            st = Path(path).stat()
            for view, per_variant in _file_claims(str(path), (st.st_mtime_ns, st.st_size), kind).items():
                for variant, seeds in per_variant.items():
                    merged.setdefault(view, {}).setdefault(variant, {}).update(seeds)
    return merged


def _ranked(per_variant, kind):
    return sorted(per_variant, key=lambda v: (-study.score(per_variant[v], kind), v))


def _cap(params):
    """A variant's replacement cap as it binds: its protocol's, 0 when it counts time-outs."""
    return int(params["replacement_cap"]) if params.get("trial_protocol") == "replace_timeouts" else 0


def _replacements(caps):
    """How a stage treats a timed-out trial, from its variants' binding caps (_cap)."""
    if not caps:
        return ""
    replaced = caps - {0}
    if not replaced:
        return "; first attempts only"
    return f"; a timed-out trial replaced up to {' or '.join(map(str, sorted(replaced)))} times"


def _sizes(paths):
    import yaml
    seeds, planned, variants, rows, caps = set(), set(), [], 0, set()
    for path in paths:
        with load(path) as res:
            t = res.trials
            kind = res.kind
            config = yaml.safe_load(res.attrs["config_yaml"])
            caps |= {_cap(v["config"]["params"]) for v in config.get("variants", [])
                     if "replacement_cap" in v["config"].get("params", {})}
            seeds |= {int(s) for s in t.root_seed.unique()}
            planned |= {int(s) for s in np.atleast_1d(res.attrs.get("root_seeds", []))}
            variants += [v for v in dict.fromkeys(t.variant) if v not in variants]
            rows += len(t)
            if kind == "path_efficiency":
                n = int(t[t.attempt == 0].groupby(["variant", "root_seed", "world", "strategy"]).size().max())
                size = f"{n} trial{'s' if n != 1 else ''} per world and strategy"
            else:
                runs = int(t.run.max()) + 1
                eps = int(t["index"].max()) + 1
                size = (f"{runs} run{'s' if runs != 1 else ''} x {eps} episodes per strategy "
                        f"(episodes {study.FIRST_SCORED_EPISODE}..{eps - 1} scored)")
    missing = sorted(planned - seeds)
    return {"kind": kind, "seeds": sorted(seeds), "missing": missing, "variants": variants,
            "size": size + _replacements(caps), "rows": rows}


def _screen_caveat(claims_by_kind):
    """What the screen's size does to its claims, from its own sample sizes
    ({kind: claims} as _claims_of gave them)."""
    text = ("The screen ranks every variant at reduced size, to choose the finalists; its numbers are "
            "noisier than the finals'.")
    if "path_efficiency" in claims_by_kind:
        per_variant = claims_by_kind["path_efficiency"].get("at_limit", {})
        n = [w["n"][study.MULTI] for v in per_variant.values() for c in v.values() for w in c.values()
             if study.MULTI in w.get("n", {})]
        if n:
            text += (f" In Experiment 1 each root seed runs {int(np.median(n))} trials per world and strategy, "
                     f"against the paper's {paper.PATH_EFFICIENCY_TRIALS}: a ratio of two means of so few "
                     "trials, or an SD of so few, turns on a single trial that finds a short path or times "
                     "out, so a world's claims at one seed say little; the rows' totals over worlds and seeds "
                     "rank the variants for the finals, no more.")
    if "policy_learning" in claims_by_kind:
        per_variant = claims_by_kind["policy_learning"].get("at_limit", {})
        n = [c["n"][study.MULTI] for v in per_variant.values() for c in v.values() if study.MULTI in c.get("n", {})]
        full = (paper.POLICY_ANOVA["df_between"] + 1 + paper.POLICY_ANOVA["df_within"]) // 4
        if n:
            text += (f" In Experiment 2 each root seed scores {int(np.median(n))} episodes per strategy, "
                     f"against the paper's {full}: the ANOVA (p < {study.ANOVA_P:g}) and Tukey "
                     f"(p < {study.TUKEY_P}) thresholds are far harder to reach with so few, so the screen's "
                     "passes of those two claims understate a variant, while its means, ordering and "
                     "exploring shares measure what they measure at full size, with more noise.")
    return text + "\n\n"


def _wall_time(times, key):
    """A stage's wall time: its completed invocations' minutes, and how many invocations
    were cut short (by a session's end) or stopped on an error, neither timed."""
    secs = times.get(key)
    runs = times.get("invocations", {}).get(key, [])
    cut, failed = (sum("end" not in r and ("failed" in r) == f for r in runs) for f in (False, True))
    text = f"{secs / 60:.0f} min" if secs else "-"
    if cut:
        text += f" (+ {cut} run{'s' if cut > 1 else ''} cut short or still going, not timed)"
    if failed:
        text += f" (+ {failed} run{'s' if failed > 1 else ''} stopped on an error, not timed)"
    return text


def _duration(secs):
    """Seconds as hours to a tenth, or as whole minutes below a tenth of an hour (which
    would print as 0.0 h)."""
    return f"{secs / 60:.0f} min" if secs < 360 else f"{secs / 3600:.1f} h"


def _how_it_ran(root, results, kinds, times, kept=None):
    """The report's "How the study ran" section: the source commit, the run table of every stage with result files
    (its size, variants, root seeds and wall time), the wall times' total and what was made again. kept: {file:
    row} of an earlier report's run table, whose rows stand for the stages this checkout lacks the files of (git
    does not track them), with their wall times read again."""
    parts = []
    parts.append("## How the study ran\n\n")
    source = results / "source.json"
    if source.exists():
        parts.append(f"Every result file here was computed by the code of commit "
                     f"{json.loads(source.read_text())['commit']} (`results/fidelity/source.json`; the files are "
                     "tracked by git, so a stage resumes across sessions).\n\n")
    archives = sorted((root / "docs").glob("fidelity-archive-*.md"))
    if archives:
        links = ", ".join(f"[{a.stem}]({a.name})" for a in archives)
        parts.append(f"Earlier runs of the study whose files were lost, kept as records of what they found: "
                     f"{links}.\n\n")
    studies = list(dict.fromkeys(["main"] + [st.study for st in STAGES.values() if st.study]))
    run_rows, total, remade = [], dict.fromkeys(studies, 0.0), []
    for study_name in studies:
        where = results if study_name == "main" else results / study_name
        study_times = _times(where)
        remade += [key if study_name == "main" else f"{study_name}/{key}"
                   for key, runs in study_times.get("remade", {}).items() if any("end" in r for r in runs)]
        for stage in (name for name, st in STAGES.items() if (st.study or "main") == study_name):
            for kind in kinds:
                paths = stage_files(where, kind, stage)
                key = f"{SHORT[kind]}_{stage}"
                name = key if study_name == "main" else f"{study_name}/{key}"
                if not paths:
                    if name in (kept or {}):
                        total[study_name] += study_times.get(key, 0.0)
                        run_rows.append([name, STAGES[stage].label] + kept[name][2:5] + [_wall_time(study_times, key)])
                    continue
                s = _sizes(paths)
                seeds = ", ".join(map(str, s["seeds"]))
                if s["missing"]:
                    word = "seed" if len(s["missing"]) == 1 else "seeds"
                    seeds += f" ({word} {', '.join(map(str, s['missing']))} unfinished)"
                total[study_name] += study_times.get(key, 0.0)
                run_rows.append([name, STAGES[stage].label, s["size"], len(s["variants"]), seeds,
                                 _wall_time(study_times, key)])
    if run_rows:
        parts.append(_table(["file", "size", "protocol", "variants", "root seeds", "wall time"], run_rows))
        each = [f"{_duration(total['main'])} for the main study"] + [
            f"{_duration(total[s])} for the {s} study's, in `results/fidelity/{s}/`" for s in studies[1:]
            if any(row[0].startswith(f"{s}/") for row in run_rows)]
        parts.append(f"\nThe stages' timed wall times add up to {_duration(sum(total.values()))} ({'; '.join(each)}); "
                     "many ran beside one another, so the study took less time than that from end to end, and the "
                     "runs cut short are not in it.\n")
        if remade:
            parts.append(f"\nMade again after their files were lost (git does not track them, so a new checkout "
                         f"lacks them): {', '.join(remade)}; a trial depends on its configuration and seed alone, so "
                         "these are the same trials, and the wall times above are the first runs'.\n")
    else:
        parts.append("No stage has a finished root seed yet.\n")
    running = sorted({j.name.split(".")[0] for j in results.glob("*.journal")})
    if running:
        parts.append(f"\nStill running (their journals in `results/fidelity/` hold the tasks done so far; "
                     f"`scripts/fidelity --stage STAGE` resumes them): {', '.join(running)}.\n")
    if times.get("note"):
        parts.append(f"\nWall times: {times['note']}\n")
    screened = any(stage_files(results, kind, "screen") for kind in kinds) or any(results.glob("*_screen.*journal"))
    parts.append("\nMapping is always the full 3 h + 3 h. " +
                 ("The screen runs every variant at reduced size; the finals run msnav's default, "
                  "`authors_code` and the best screened variants at the paper's full size, and the paper's replay "
                  "runs there too (`replay_final`).\n\n" if screened else
                  "No screen has run yet (`scripts/fidelity --stage screen`: every choice toggled alone from "
                  "each of the two, at reduced size); the finals run msnav's default and `authors_code` at the "
                  "paper's full size.\n\n"))
    return parts


def write(root, results, kinds):
    """Writes docs/fidelity.md from whatever stages have result files."""
    root, results = Path(root), Path(results)
    times = _times(results)
    commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    parts = ["# Fidelity: which of the paper's claims hold, under which choices\n\n",
             f"Generated by `scripts/fidelity report` from the result files in `results/fidelity/` "
             f"(commit {commit}); every number below is read from them. Do not edit by hand.\n\n",
             "## The claims\n\n",
             "- **E1 ratio** (Experiment 1, each world): multiscale's mean steps are at most "
             f"{study.RATIO_LIMIT} x the best single scale's.\n",
             "- **E1 SD** (each world): multiscale's across-trial SD is at most the best single scale's.\n",
             "- **E2 lowest** (Experiment 2, episodes 6 on): multiscale has the lowest mean.\n",
             f"- **E2 ANOVA**: one-way ANOVA over the four strategies, p < {study.ANOVA_P:g}.\n",
             f"- **E2 Tukey**: Tukey HSD separates multiscale from each single scale at p < {study.TUKEY_P}.\n",
             "- **E2 ordering**: multiscale < large <= medium < small.\n\n",
             "A claim holds for a variant only if it holds at every root seed; the tables give the "
             "seeds where it holds.\n\n"]
    summary_at = len(parts)  # "In short" goes here, once the full-size claims are read
    parts.extend(_how_it_ran(root, results, kinds, times))
    # The full-size stages' claims, read once: the finalists' tables, the ranking and the
    # top two all count them.
    full = {}
    for stages, heading in ((FULL_STAGES, "Finalists at full size"), (("screen",), "Screen at reduced size")):
        section, claims_by_kind = [], {}
        for kind in kinds:
            all_claims = _claims_of(results, kind, stages)
            claims_by_kind[kind] = all_claims
            if stages == FULL_STAGES:
                full[kind] = all_claims.get("at_limit", {})
            if not all_claims:
                continue
            for view, per_variant in all_claims.items():
                if view == "successes" and not any(
                        c for v in per_variant.values() for c in v.values()):
                    continue
                order = _ranked(per_variant, kind)
                section.append(f"### {TITLE[kind]}: {VIEW_TITLE[view]}\n\n")
                section.append(exp1_section(per_variant, order) if kind == "path_efficiency"
                               else exp2_section(per_variant, order))
                section.append("\n")
                if kind == "path_efficiency" and view == "at_limit":
                    section.append(exp1_means(per_variant, [v for v in ("default", "authors_code") if v in per_variant]))
                    section.append("\n")
        if section:
            parts.append(f"## {heading}\n\n")
            if stages == ("screen",):
                parts.append(_screen_caveat(claims_by_kind))
            parts.extend(section)
            notes = root / "docs" / "fidelity-screen.md"
            if stages == ("screen",) and notes.exists():
                parts.append(notes.read_text() + "\n")
    parts.extend(replay_section(root, results, kinds))
    parts.extend(loop_detector_section(root, results, kinds))
    parts.extend(own_section(root, results, kinds))
    parts.extend(own_final_section(results, kinds))
    parts.extend(history_section(results, kinds))
    parts.extend(default_section(full))
    top_two = _top_two_claims(results, kinds, full)  # read once: its section and the summary count it
    parts.extend(top_two_section(kinds, top_two))
    own_full = {k: _claims_of(results / "own", k, ("own_final",)).get("at_limit", {}) for k in kinds}
    parts[summary_at:summary_at] = summary_section(root, kinds, full, top_two, own_full, four_way_choice(results))
    parts.extend(why_section(root, results))
    _write_whole(root / "docs" / "fidelity.md", "".join(parts))


def _write_whole(path, text):
    """Writes `text` to `path` through a file beside it, so that an interrupted write leaves the
    old file whole."""
    path = Path(path)
    part = path.with_name(f".{path.name}.part")
    part.write_text(text)
    os.replace(part, path)


SECTIONS_NOTE = "Computed again since, alone and in place (`scripts/fidelity --stage report --sections`): "


def _heading_span(doc, text, path):
    """The (start, end) offsets in `doc` of the section that a section's new `text` replaces: from
    the line of its first heading to the next heading of that level or above after as many such
    headings as `text` has; None where the first is not in `doc`; an error naming `path` where it
    is there twice, or where the headings there are not the text's."""
    heading = text.split("\n", 1)[0]
    level = len(heading) - len(heading.lstrip("#"))
    rule = re.compile(f"(?m)^#{{1,{level}}} .*$")
    wanted = rule.findall(text)
    found = [m.start() + 1 for m in re.finditer("\n" + re.escape(heading) + "\n", doc)]
    if len(found) > 1:
        sys.exit(f"fidelity report --sections: {path} has the heading \"{heading}\" {len(found)} times: "
                 "write the whole report (--stage report)")
    if not found:
        return None
    after = [m for m in rule.finditer(doc, found[0])]
    end = after[len(wanted)].start() if len(after) > len(wanted) else len(doc)
    if [m.group(0) for m in after[:len(wanted)]] != wanted:
        sys.exit(f"fidelity report --sections: the section of \"{heading}\" in {path} has other headings than "
                 "it has now: write the whole report (--stage report)")
    return found[0], end


def write_sections(root, results, names):
    """Computes the named mechanism sections (why_sections' function names) again and writes them
    into docs/fidelity.md in place, with the current docs/fidelity-summary.md and
    docs/fidelity-why.md, the header naming them and the commit: for a checkout that lacks some
    stages' untracked files, where a whole report would leave out their sections. A named section
    not yet in the file goes after the one before it in the report's order, which must be there
    or named too. Its "How the study ran" section is computed again too (_with_run_table), so that
    its run table names the stages of the sections written, and so is "In short" (in_short) where the
    full-size files are here. Any failure leaves the file as it was."""
    root, results = Path(root), Path(results)
    path = root / "docs" / "fidelity.md"
    if not path.exists():
        sys.exit(f"fidelity report --sections: no {path}: write the whole report first (--stage report)")
    sections, drawing = why_sections()
    index = {f.__name__: i for i, f in enumerate(sections)}
    unknown = [n for n in names if n not in index]
    if unknown or not names:
        sys.exit(f"fidelity report --sections: no section {', '.join(unknown) or '(none named)'}; the sections are "
                 f"{', '.join(index)}")
    out_dir, figures, texts = root / "docs" / "fidelity", [], {}
    out_dir.mkdir(parents=True, exist_ok=True)
    for name in sorted(set(names), key=index.get):
        f = sections[index[name]]
        texts[name] = "".join(f(results, out_dir, figures) if f in drawing else f(results))
        if not texts[name].startswith("#"):
            sys.exit(f"fidelity report --sections: {name} has no result files here, so nothing was written "
                     f"({path} is unchanged): `scripts/fidelity --stage all` makes the missing stages")
    runs = []  # the named sections in runs of neighbours in the report's order
    for name in texts:
        if runs and index[name] == index[runs[-1][-1]] + 1:
            runs[-1].append(name)
        else:
            runs.append([name])
    doc, edits = path.read_text(), []
    for run in runs:
        spans = [x for n in run if (x := _heading_span(doc, texts[n], path))]
        if not spans:
            before = sections[index[run[0]] - 1].__name__ if index[run[0]] else None
            sys.exit(f"fidelity report --sections: none of {', '.join(run)} is in {path}" +
                     (f": name {before} too, the section before it, so that it goes after that one" if before else ""))
        start, end = min(a for a, _ in spans), max(b for _, b in spans)
        if sum(b - a for a, b in spans) != end - start:
            sys.exit(f"fidelity report --sections: {', '.join(run)} are not together in {path}: write the whole "
                     "report (--stage report)")
        edits.append((start, end, "".join(texts[n] for n in run).rstrip("\n") + "\n\n"))
    for start, end, text in sorted(edits, reverse=True):
        doc = doc[:start] + text + doc[end:]
    notes = root / "docs" / "fidelity-why.md"
    if notes.exists():
        text = notes.read_text()
        at = doc.rfind("\n" + text.split("\n", 1)[0] + "\n")
        if at < 0:
            sys.exit(f"fidelity report --sections: {path} lacks {notes.name}'s text: write the whole report")
        doc = doc[:at + 1] + text
    summary = root / "docs" / "fidelity-summary.md"
    short, how = doc.find("## In short\n\n"), doc.find("\n## How the study ran\n")
    fresh = "".join(in_short(root, results)) if 0 <= short < how else ""
    if fresh:  # computed again from the tracked full-size files, docs/fidelity-summary.md with it
        doc = doc[:short] + fresh + doc[how + 1:]
    elif summary.exists() and 0 <= short < how:  # no full-size files here: the summary's text alone
        begin = doc.index("\n\n", short + len("## In short\n\n")) + 2  # past its computed paragraph
        doc = doc[:begin] + summary.read_text() + doc[how:]
    doc = _with_run_table(doc, root, results, path)
    commit = subprocess.run(["git", "-C", str(root), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    head = doc.index("Do not edit by hand.\n\n") + len("Do not edit by hand.\n\n")
    entries = []
    if doc.startswith(SECTIONS_NOTE, head):
        end = doc.index(".\n\n", head) + len(".\n\n")
        entries = _sections_entries(doc[head + len(SECTIONS_NOTE):end - len(".\n\n")], texts)
        doc = doc[:head] + doc[end:]
    entries.append((list(texts), commit))
    note = "; ".join(f"{', '.join(f'`{n}`' for n in names)} (commit {c})" for names, c in entries)
    _write_whole(path, doc[:head] + f"{SECTIONS_NOTE}{note}.\n\n" + doc[head:])


def _sections_entries(note, written):
    """The entries [(section names, commit)] of the header's note on the sections computed in place, `note` its
    text after SECTIONS_NOTE, without the sections `written` now and each section only in its last entry (an
    entry left with none goes): each section named once, at the commit of its last writing."""
    entries, later = [], set(written)
    for m in reversed(list(re.finditer(r"((?:`[^`]+`(?:, )?)+) \(commit ([0-9a-f]*)\)", note))):
        names = [n for n in re.findall(r"`([^`]+)`", m.group(1)) if n not in later]
        later.update(names)
        if names:
            entries.append((names, m.group(2)))
    return entries[::-1]


def _run_table_rows(block):
    """{file: cells} of the run table in a report's "How the study ran" section."""
    rows = [line.strip().strip("|").split(" | ") for line in block.splitlines() if line.startswith("| ")]
    return {r[0].strip(): [c.strip() for c in r] for r in rows[1:] if len(r) == 6}


def _with_run_table(doc, root, results, path):
    """`doc` with its "How the study ran" section computed again, so that its run table names every stage whose
    sections the file holds; a stage whose files this checkout lacks keeps its row from `doc` (_how_it_ran)."""
    start = doc.find("\n## How the study ran\n")
    if start < 0:
        sys.exit(f"fidelity report --sections: {path} has no \"How the study ran\" section: write the whole report")
    end = doc.find("\n## ", start + 1)
    end = len(doc) if end < 0 else end
    kept = _run_table_rows(doc[start:end])
    return doc[:start + 1] + "".join(_how_it_ran(root, results, tuple(SHORT), _times(results), kept)).rstrip("\n") + \
        "\n" + doc[end:]


SAME_TRIAL = ["variant", "root_seed", "world", "strategy", "run", "index", "attempt", "seed", "steps",
              "reached_goal", "timed_out", "exploring_steps"]


def same_trials(a, b, variants):
    """(rows compared, rows that differ) between two trials tables, over the rows of
    `variants` that both hold: what a newer build does to trials an older one ran."""
    pick = lambda t: t[t.variant.isin(variants)][SAME_TRIAL].sort_values(SAME_TRIAL[:8])  # noqa: E731
    x, y = pick(a), pick(b)
    keys = SAME_TRIAL[:8]
    joined = x.merge(y, on=keys, how="inner", suffixes=("_a", "_b"))
    differ = sum(~np.isclose(joined[f"{c}_a"].astype(float), joined[f"{c}_b"].astype(float), equal_nan=True)
                 for c in SAME_TRIAL[8:])
    return len(joined), int(np.count_nonzero(differ))


def repeat_check(mine, where, kind, stage, what):
    """A sentence that says how many of the trials table `mine` the merged file of `stage`
    in `where` holds the same, step for step ("" before that stage ran): a stage that
    runs an earlier stage's trials again checks them. `what` opens it."""
    earlier = merged_file(where, kind, stage)
    if earlier is None:
        return ""
    with load(earlier) as res:
        n, differ = same_trials(mine, res.trials, list(dict.fromkeys(mine.variant)))
    return f" {what}: {n - differ} of {n} the same, step for step."


def _claims_tables(claims, kind):
    """A study's claims tables (time-outs at the limit), its variants ranked by claims held."""
    order = _ranked(claims, kind)
    head = f"### {TITLE[kind]}: {VIEW_TITLE['at_limit']}\n\n"
    if kind == "path_efficiency":
        return [head, exp1_section(claims, order), "\n", exp1_means(claims, order), "\n"]
    return [head, exp2_section(claims, order), "\n"]


def _times(study_dir):
    """A study's times.json ({} before any stage ran)."""
    log = study_dir / "times.json"
    return json.loads(log.read_text()) if log.exists() else {}


def _stage_files_and_walls(where, stage, kinds):
    """({kind: the stage's files in `where`}, its wall times as text, one per kind run)."""
    files = {k: stage_files(where, k, stage) for k in kinds}
    times = _times(where)
    walls = ", ".join(f"{SHORT[k]}_{stage} {_wall_time(times, f'{SHORT[k]}_{stage}')}" for k in kinds if files[k])
    return files, walls


def _claims_beside(where, stage, base_where, base_stage, kind):
    """The claims (time-outs at the limit) of a stage's variants, with the `default` and
    `authors_code` rows of the stage whose trials it shares beside them."""
    claims = _claims_of(where, kind, (stage,)).get("at_limit", {})
    base = _claims_of(base_where, kind, (base_stage,)).get("at_limit", {})
    claims.update({v: base[v] for v in ("default", "authors_code") if v in base})
    return claims


def replay_section(root, results, kinds):
    """The paper's trajectory replay (the replay stage) beside the screen's default and
    authors_code rows: the same size, trials and seeds; then docs/fidelity-replay.md."""
    files, walls = _stage_files_and_walls(results, "replay", kinds)
    if not any(files.values()):
        return []
    parts = ["## The paper's replay (reduced size)\n\n",
             "The paper describes the replay as the path that led to the goal played back; msnav's default and "
             "the authors' code spread it from the goal through the adjacency graph (MODEL.md sections 5 and 11), "
             "so no other stage runs the paper's wording. `scripts/fidelity --stage replay` runs it from msnav's "
             "default and from `authors_code` at the screen's size, under the screen's name (so on its trial "
             "seeds; the replay is part of goal discovery, so each world is mapped again), beside the screen's "
             f"`default` and `authors_code` rows. Wall times: {walls}.\n\n"]
    parts += _tables_beside(results, "replay", "screen", files, kinds)
    notes = root / "docs" / "fidelity-replay.md"
    if notes.exists():
        parts.append(notes.read_text() + "\n")
    return parts + replay_final_part(results, kinds)


# Each trajectory-replay variant and the base it is toggled from (REPLAY).
REPLAY_BASE = {"default_with_trajectory_replay": "default", "authors_with_trajectory_replay": "authors_code"}


def _median_multi_exploring(worlds):
    """The multiscale agent's share of steps exploring, the median over one seed's worlds
    (Experiment 1 claims of one variant and seed)."""
    shares = [c["exploring"][study.MULTI] for c in worlds.values() if "exploring" in c]
    return float(np.nanmedian(shares)) if shares else np.nan


def replay_full_verdict(kind, claims):
    """The full-size replay test's prediction (docs/fidelity-why.md, "the paper's replay at
    full size"), for one experiment: under each trajectory-replay variant, the experiment's
    claims hold together at no seed; in Experiment 1, also, at every seed the multiscale
    agent explores a larger share of its steps (the median over the worlds) than under its
    base at that seed. claims: {variant: {seed: claims}}, the finals' base rows included.
    None before both variants and their bases are there."""
    if not all(v in claims and b in claims for v, b in REPLAY_BASE.items()):
        return None
    for variant, base in REPLAY_BASE.items():
        for seed, c in claims[variant].items():
            if kind == "policy_learning":
                if all(c[f"passes_{n}"] for n in ("lowest", "anova", "tukey", "order")):
                    return False
                continue
            if all(w["passes_ratio"] and w["passes_sd"] for w in c.values()):
                return False
            if seed not in claims[base] or not (
                    _median_multi_exploring(c) > _median_multi_exploring(claims[base][seed])):
                return False
    return True


def replay_final_part(results, kinds):
    """The paper's replay at full size (the replay_final stage) beside the finals' default
    and authors_code rows: the same trial seeds, each world mapped again."""
    files, walls = _stage_files_and_walls(results, "replay_final", kinds)
    if not any(files.values()):
        return []
    parts = ["### The paper's replay at full size\n\n",
             "`scripts/fidelity --stage replay_final`: both trajectory-replay variants at the paper's full size "
             "under the finals' name, so on their trial seeds (the replay is part of goal discovery, so each world "
             f"is mapped again), beside the finals' `default` and `authors_code` rows. Wall times: {walls}.\n\n"]
    return parts + _tables_beside(results, "replay_final", "final", files, kinds, then=_replay_full_said)


def _replay_full_said(kind, claims):
    """The full-size replay test's verdict for one experiment, as text ([] before it can be told)."""
    held = replay_full_verdict(kind, claims)
    if held is None:
        return []
    also = ("; and at every seed the multiscale agent explores a larger share of its steps (the median over the "
            "worlds) than under its base: "
            + "; ".join(f"`{v}` " + ", ".join(
                f"seed {s} {_pct(_median_multi_exploring(c))} ({_pct(_median_multi_exploring(claims[b][s]))})"
                for s, c in sorted(claims[v].items()) if s in claims[b]) for v, b in REPLAY_BASE.items())
            + " (the base's share in brackets)" if kind == "path_efficiency" else "")
    return [f"The prediction of docs/fidelity-why.md (\"the paper's replay at full size\"), written before the run, "
            f"for {TITLE[kind].split(':')[0]}: under each trajectory-replay variant the claims hold together at no "
            f"seed{also}; {'it held' if held else 'it did not hold'}.\n\n"]


def _tables_beside(results, stage, base_stage, files, kinds, then=None):
    """Each kind's claims tables of a main-study stage beside `base_stage`'s default and
    authors_code rows (whose trials it shares), and what `then(kind, claims)` adds after
    them; a kind the stage has not run, or whose run has not finished a seed yet, says so."""
    parts = []
    for kind in kinds:
        if not files[kind]:
            if any(results.glob(f"{SHORT[kind]}_{stage}.*journal")):
                parts.append(f"{TITLE[kind]}: running, no root seed finished yet (its journals in `results/fidelity/` "
                             "hold the tasks done so far; `--stage report` again once one has).\n\n")
            else:
                parts.append(f"{TITLE[kind]}: not run yet (`scripts/fidelity --stage {stage} --only {kind}`).\n\n")
            continue
        claims = _claims_beside(results, stage, results, base_stage, kind)
        parts += _claims_tables(claims, kind) + (then(kind, claims) if then else [])
    return parts


def _newer_study(results, name, stage, kinds):
    """(its directory, {kind: the stage's files}, their wall times, the commit it is pinned
    to) of a study newer than the main one (results/fidelity/<name>/), or None before its
    stage ran."""
    here = results / name
    files, walls = _stage_files_and_walls(here, stage, kinds)
    if not any(files.values()):
        return None
    source = here / "source.json"
    return here, files, walls, json.loads(source.read_text())["commit"] if source.exists() else "unknown"


def own_section(root, results, kinds):
    """msnav's own variants (the own stage, its own study in results/fidelity/own/)."""
    found = _newer_study(results, "own", "own", kinds)
    if found is None:
        return []
    own, files, walls, commit = found
    parts = ["## msnav's own variants (reduced size)\n\n",
             "Variants with no source in the paper or the authors' code, offered as msnav's own with their "
             "evidence, and never a default that claims to be the paper (docs/experiments.md describes each). "
             "They run at the screen's size on the screen's mappings and trials (`scripts/fidelity --stage "
             f"own`), beside `default` and `authors_code`, by the code of commit {commit} "
             "(`results/fidelity/own/source.json`), newer than the main study's.\n\n"]
    parts.append(f"Wall times: {walls}.\n\n")
    for kind in kinds:
        if not files[kind]:
            continue
        claims = _claims_of(own, kind, ("own",)).get("at_limit", {})
        parts += _bridge(results, kind, files[kind], [v for v in ("default", "authors_code") if v in claims], "own")
        parts += _claims_tables(claims, kind)
    notes = root / "docs" / "fidelity-own.md"
    if notes.exists():
        parts.append(notes.read_text() + "\n")
    return parts


def _bridge(results, kind, files, bridge, stage):
    """Whether the rows of the variants `bridge` in a newer study's `files` repeat the
    screen's, trial for trial: the newer code left them as they were, or not."""
    screen = stage_files(results, kind, "screen")
    if not screen or not bridge:
        return []
    n = differ = 0
    for path in files:
        with load(path) as a, load(screen[0]) as b:
            k, d = same_trials(a.trials, b.trials, bridge)
        n, differ = n + k, differ + d
    verdict = ("the same trials: the newer code left them as they were" if n and not differ else
               f"{differ} of them differ: the newer code changed these variants, and the {stage} "
               "stage's rows compare with the screen's only within this file")
    return [f"{TITLE[kind]}: the rows of {' and '.join(f'`{v}`' for v in bridge)} here and in the "
            f"screen match on {n} trials; {verdict}.\n\n"]


def loop_detector_verdict(per_seed, above=LOOP_EXPLORING_ABOVE):
    """The loop-detector test's prediction: at every seed, the single scales' pooled share of
    scored steps exploring stays above `above`. per_seed: {seed: Experiment 2 claims} of the
    variant with the code's loop counting. None before it ran."""
    shares = [c["exploring"]["single"] for c in per_seed.values()]
    return all(x > above for x in shares) if shares else None


def loop_detector_full_verdict(per_seed, base, above=LOOP_EXPLORING_ABOVE):
    """The full-size test's prediction: the screen's (loop_detector_verdict), and each claim
    of LOOP_HELD_CLAIMS that `base` (the finals' authors_code, {seed: claims}) holds at
    every seed holds at every seed under the code's loop counting too. None before it ran."""
    if not per_seed or not base:
        return None
    kept = [n for n in LOOP_HELD_CLAIMS if all(c[f"passes_{n}"] for c in base.values())]
    return bool(loop_detector_verdict(per_seed, above)) and all(
        c[f"passes_{n}"] for n in kept for c in per_seed.values())


def _shares(per_seed):
    """The single scales' pooled share of scored steps exploring, seed by seed, as text."""
    return ", ".join(f"seed {seed} {_pct(c['exploring']['single'])}" for seed, c in sorted(per_seed.items()))


def loop_detector_section(root, results, kinds):
    """The loop-detector test (its own study in results/fidelity/loops/): the profile with
    the code's loop counting beside the profile, at the screen's size on its trials."""
    found = _newer_study(results, "loops", "loop_detector", kinds)
    if found is None:
        return []
    here, files, walls, commit = found
    variant = LOOP_DETECTOR[0]["name"]
    parts = ["## The authors' loop detector (reduced size)\n\n",
             f"`{variant}`: `authors_code` with `loop_detector: as_coded`, the code's loop counting "
             "(docs/experiments.md), beside the profile, at the screen's size on the screen's trials "
             f"(`scripts/fidelity --stage loop_detector`), by the code of commit {commit} "
             f"(`results/fidelity/loops/source.json`), newer than the main study's. Wall times: {walls}.\n\n"]
    for kind in kinds:
        if not files[kind]:
            continue
        claims = _claims_of(here, kind, ("loop_detector",)).get("at_limit", {})
        parts += _bridge(results, kind, files[kind], [v for v in ("authors_code",) if v in claims], "loop-detector")
        parts += _claims_tables(claims, kind)
        if kind == "policy_learning" and variant in claims:
            held = loop_detector_verdict(claims[variant])
            parts.append("The prediction of docs/fidelity-why.md (\"the loop-detector test\"), written before the "
                         f"run: at every seed the single scales under the code's loop counting explore for more than "
                         f"{_pct(LOOP_EXPLORING_ABOVE)} of their scored steps (pooled over the three): "
                         f"{_shares(claims[variant])}; {'it held' if held else 'it did not hold'}.\n\n")
    files, walls = _stage_files_and_walls(here, "loop_detector_final", kinds)
    if not any(files.values()):
        return parts
    parts.append("### At full size\n\n"
                 f"`scripts/fidelity --stage loop_detector_final`: `{variant}` alone at the paper's full size under "
                 "the finals' name, so on their mappings and trial seeds, beside the finals' `default` and "
                 "`authors_code` rows (by the main study's code; the loops study's code leaves the profile's trials "
                 f"as they were, by the screen's rows above). Wall times: {walls}.\n\n")
    for kind in kinds:
        if not files[kind]:
            continue
        claims = _claims_beside(here, "loop_detector_final", results, "final", kind)
        parts += _claims_tables(claims, kind)
        if kind == "policy_learning" and variant in claims and "authors_code" in claims:
            held = loop_detector_full_verdict(claims[variant], claims["authors_code"])
            verdict = "it held" if held else "it did not hold"
            parts.append("The prediction of docs/fidelity-why.md (\"the loop-detector test at full size\"), written "
                         "before the run: the screen's, with the single scales exploring for more than "
                         f"{_pct(LOOP_EXPLORING_ABOVE)} of their scored steps at every seed "
                         f"({_shares(claims[variant])}), and each of {', '.join(LOOP_HELD_CLAIMS)} that the finals' "
                         f"`authors_code` holds at every seed held at every seed under the code's counting too; "
                         f"{verdict}.\n\n")
    return parts


def own_final_section(results, kinds):
    """msnav's own variants at full size (the own_final stage) beside the finals'
    msnav default and authors_code: the same mappings and trial seeds."""
    own = results / "own"
    files, walls = _stage_files_and_walls(own, "own_final", kinds)
    if not any(files.values()):
        return []
    parts = ["## msnav's own variants at full size\n\n",
             "`scripts/fidelity --stage own_final`: the own variants at the paper's full size under the finals' "
             "name, so on the finals' mappings and trial seeds, beside the finals' `default` and `authors_code` "
             "rows (by the main study's code; the own study's code leaves those two variants' trials as they "
             f"were, \"msnav's own variants (reduced size)\"). Wall times: {walls}.\n\n"]
    for kind in kinds:
        if not files[kind]:
            continue
        parts += _claims_tables(_claims_beside(own, "own_final", results, "final", kind), kind)
    return parts


def history_verdict(per_seed):
    """The history test's question: whether Experiment 1's ratio and SD claims hold in
    every world at every seed. per_seed: {seed: Experiment 1 claims}; None before it ran."""
    if not per_seed:
        return None
    counts = study.pass_counts(per_seed, "path_efficiency")
    return all(k == n for claim, (k, n) in counts.items() if claim != "all_worlds")


def history_section(results, kinds):
    """Experiment 1 as the commit that sets up its saved trials ran it (the history stage,
    its own study in results/fidelity/history/), beside the finals' default and
    authors_code rows: the same trial seeds."""
    found = _newer_study(results, "history", "history", ["path_efficiency"]) if "path_efficiency" in kinds else None
    if found is None:
        return []
    here, _, walls, commit = found
    variant = HISTORY[0]["name"]
    claims = _claims_beside(here, "history", results, "final", "path_efficiency")
    parts = ["## Experiment 1 as the code of e97aea1 ran it (full size)\n\n",
             f"`{variant}`: `authors_code` with the differences of the commit that sets up Experiment 1's 20 saved "
             "trials (docs/experiments.md, \"The code's history\"), at the paper's full size under the finals' name "
             "(their trial seeds), beside the finals' `default` and `authors_code` rows (`scripts/fidelity --stage "
             f"history`), by the code of commit {commit} (`results/fidelity/history/source.json`). Wall times: "
             f"{walls}. Its mappings are MODEL.md's 3 h + 3 h; that commit's controller mapped for 4 h + 4 h "
             "(docs/experiments.md), which \"The mapping-hours test\" runs.\n\n"]
    parts += _claims_tables(claims, "path_efficiency")
    held = history_verdict(claims.get(variant, {}))
    if held is not None:
        parts.append("The question of docs/fidelity-why.md (\"the history test\"), written before the run: whether "
                     f"`{variant}` holds both Experiment 1 claims in every world at every seed: "
                     f"{'it does' if held else 'it does not'}.\n\n")
    return parts


def _held(per_kind):
    """{variant: (claims held at every root seed, seed-passes summed, claims counted)} from
    {kind: {variant: {root_seed: claims}}}, for the variants run in every kind."""
    common = set.intersection(*(set(v) for v in per_kind.values())) if per_kind else set()
    out = {}
    for variant in common:
        held = passes = total = 0
        for kind, per_variant in per_kind.items():
            for claim, (k, n) in _counted(study.pass_counts(per_variant[variant], kind)):
                held += int(k == n and n > 0)
                passes += k
                total += 1
        out[variant] = (held, passes, total)
    return out


def _counted(counts):
    """The claims a ranking counts, without pass_counts' summaries."""
    return [(c, kn) for c, kn in counts.items() if c not in ("all", "all_worlds")]


def _first_by_rule(held):
    """The configuration the rule of docs/model-notes.md picks: the most claims held at
    every seed, then the most seed-passes (then the name, for a tie)."""
    return max(sorted(held), key=lambda v: held[v][:2])


def default_section(full):
    """The ranking: _held over both experiments' full-size files (`full`: {kind: claims,
    time-outs counted at the limit, one protocol for every variant})."""
    ranked = _held(full)
    if not ranked:
        return []
    rows = [[v, f"{h} of {t}", p] for v, (h, p, t) in sorted(ranked.items(), key=lambda kv: (-kv[1][0], -kv[1][1], kv[0]))]
    # The configuration scripts/reproduce should run: the most claims held at every
    # seed, then the most seed-passes.
    best = _first_by_rule(ranked)
    return ["## Which configuration holds the most claims\n\n",
            "Over both experiments at full size (time-outs counted at the limit), for the variants run in "
            "both: the claims (each world's two Experiment 1 claims and the four of Experiment 2) that hold at "
            "every root seed, and the passes summed over the seeds. `scripts/reproduce` runs the first, "
            "unless the next section, which runs the first two at more seeds, puts the other first; "
            "docs/model-notes.md gives the reasons.\n\n",
            _table(["variant", "claims held at every seed", "seed-passes"], rows),
            f"\nMost claims held at these seeds: **{best}**.\n\n"]


TOP_TWO_DEFAULT = "authors_without_trace_floor"  # scripts/reproduce's default when the top two tie


def top_two_verdict(held, variants, missing):
    """What the rule of docs/model-notes.md, written before the top_two stage ran, makes
    of _held's counts: the configuration with more claims held at every seed, then more
    seed-passes; a tie on both keeps TOP_TWO_DEFAULT; undecided while `missing` (the
    experiments without the stage's file) is not empty or a variant lacks counts."""
    if missing or any(v not in held for v in variants):
        return (f"Not decided yet: {' and '.join(missing) or 'a variant'} has no file of this stage, so "
                "the default stays as the ranking above puts it.")
    best, tie = _top_two_choice(held, variants)
    if tie:
        return (f"By the rule written before the run (docs/model-notes.md): **{best}**, since "
                "they tie on both counts.")
    return f"By the rule written before the run (docs/model-notes.md): **{best}**."


def _top_two_choice(held, variants):
    """(the configuration the rule picks of `variants`, whether they tied on both counts:
    then TOP_TWO_DEFAULT)."""
    best = _first_by_rule({v: held[v] for v in variants})
    tie = all(held[v][:2] == held[best][:2] for v in variants)
    return (TOP_TWO_DEFAULT if tie else best), tie


def _top_two_claims(results, kinds, full):
    """(the top_two stage's files per kind, its variants, {kind: {variant: {root_seed:
    claims}}} over its seeds and the full-size files' (`full`)), or None before it ran.
    The stage's own claims name its variants; the full-size stages' add their earlier seeds."""
    files = {k: stage_files(results, k, "top_two") for k in kinds}
    if not any(files.values()):
        return None
    top = {k: _claims_of(results, k, ("top_two",)).get("at_limit", {}) for k in kinds}
    variants = list(dict.fromkeys(v for k in kinds for v in top[k]))
    per_kind = {}
    for kind in kinds:
        earlier = full.get(kind, {})
        per_kind[kind] = {v: {**earlier.get(v, {}), **top[kind].get(v, {})} for v in variants
                          if v in top[kind] or v in earlier}
    return files, variants, per_kind


def reproduce_profile(root):
    """The configuration scripts/reproduce runs by default (its `profile=` line)."""
    found = re.search(r'^profile="([^"]*)"', (Path(root) / "scripts" / "reproduce").read_text(), re.M)
    return found.group(1) if found else None


def in_short(root, results, kinds=tuple(SHORT)):
    """summary_section from the result files, as the whole report computes it: the full-size stages' claims
    (time-outs at the limit), the top two's, the own study's and the four variants of the norm and TD's
    prediction."""
    full = {k: _claims_of(results, k, FULL_STAGES).get("at_limit", {}) for k in kinds}
    own_full = {k: _claims_of(results / "own", k, ("own_final",)).get("at_limit", {}) for k in kinds}
    return summary_section(root, kinds, full, _top_two_claims(results, kinds, full), own_full,
                           four_way_choice(results))


def summary_section(root, kinds, full, counted, own_full, later=None):
    """In short: the configuration the rule of docs/model-notes.md picks (the top two's
    verdict, or the ranking's first before the top_two stage ran) and whether
    scripts/reproduce runs it, the claims it holds at every root seed and how often the
    others hold; then docs/fidelity-summary.md. own_full: the own study's full-size claims,
    counted with `full` for whether any configuration holds every claim. later: the
    comparison of the profile as it now stands with TD's prediction normalised
    (four_way_choice: its first, that one's profile or None, its seeds; None before it ran):
    where its first is not the profile as it stands, scripts/reproduce should run that one."""
    ranked = _held(full)
    if not ranked:
        return []
    per_kind, source = full, "\"Which configuration holds the most claims\""
    chosen = _first_by_rule(ranked)
    if counted is not None and all(counted[0].get(k) for k in kinds):
        _, variants, per_kind = counted
        held = _held(per_kind)
        if all(v in held for v in variants):
            chosen, source = _top_two_choice(held, variants)[0], "\"The top two at more seeds\""
    claims = [(f"{SHORT[k]} {c}", kn) for k in kinds if chosen in per_kind.get(k, {})
              for c, kn in _counted(study.pass_counts(per_kind[k][chosen], k))]
    kept = [c for c, (k, n) in claims if k == n and n]
    others = [f"{c} at {k} of {n}" for c, (k, n) in claims if not (k == n and n)]
    seeds = {k: sorted(per_kind[k][chosen]) for k in kinds if chosen in per_kind.get(k, {})}
    at = "; ".join(f"{TITLE[k].split(':')[0]} at root seeds {', '.join(map(str, s))}" for k, s in seeds.items())
    every = _held({k: {**full.get(k, {}), **own_full.get(k, {})} for k in kinds})
    whole = [v for v, (h, _, t) in every.items() if h == t]
    runs = reproduce_profile(root)
    moved = later is not None and later[0] != FOUR_WAY_BASE
    runs_it = ("" if moved else ", and `scripts/reproduce` runs it by default" if runs == chosen else
               f", and `scripts/reproduce` runs `{runs}` by default, not it: one of the two is out of date")
    after = ""
    if moved:
        first, profile, seeds = later
        target = profile or first
        after = (f" Beside the profile as it now stands, with the code's loop counting (`{FOUR_WAY_BASE}`), the "
                 f"same rule over root seeds {_seeds_text(seeds)} of both experiments puts `{first}` first (\"The four "
                 "at a ninth seed\")" + (f": the profile `{profile}`" if profile else "") +
                 (", which `scripts/reproduce` runs by default." if runs == target else
                  f"; `scripts/reproduce` runs `{runs}` by default, not it: one of the two is out of date."))
    parts = ["## In short\n\n",
             (f"None of the {len(every)} configurations run at full size in both experiments holds every claim at "
              "every root seed. " if not whole else
              f"At full size, {_and([f'`{v}`' for v in sorted(whole)])} hold every claim at every root seed. "),
             f"The most claims are held by **{chosen}** ({source} below){runs_it}. Over its full-size runs "
             f"({at}) it holds {len(kept)} of {len(claims)} claims at every seed ({', '.join(kept) or 'none'}); "
             f"the others hold at fewer: {', '.join(others) or 'none'}.{after}\n\n"]
    notes = root / "docs" / "fidelity-summary.md"
    if notes.exists():
        parts.append(notes.read_text() + "\n")
    return parts


def top_two_section(kinds, counted):
    """The top two at more seeds: the top_two stage's variants over the full-size files'
    seeds and its own (`counted`, _top_two_claims; None before it ran), claim by claim,
    and the configuration the rule written before its run (docs/model-notes.md) picks."""
    if counted is None:
        return []
    files, variants, per_kind = counted
    rows = []
    for kind in kinds:
        counts = {v: dict(_counted(study.pass_counts(per_kind[kind][v], kind))) for v in per_kind[kind]}
        claims = list(dict.fromkeys(c for v in counts.values() for c in v))
        for claim in claims:
            rows.append([f"{SHORT[kind]} {claim}"] + [
                f"{counts[v][claim][0]} of {counts[v][claim][1]}" if claim in counts.get(v, {}) else "-"
                for v in variants])
    seeds = {k: sorted({s for v in per_kind[k].values() for s in v}) for k in kinds}
    held = _held(per_kind)
    rows.append(["claims held at every seed"] + [f"{held[v][0]} of {held[v][2]}" if v in held else "-"
                                                  for v in variants])
    rows.append(["seed-passes"] + [str(held[v][1]) if v in held else "-" for v in variants])
    said = ", ".join(f"{TITLE[k].split(':')[0]} at root seeds {', '.join(map(str, seeds[k]))}" for k in kinds)
    missing = [TITLE[k].split(":")[0] for k in kinds if not files[k]]
    verdict = top_two_verdict(held, variants, missing)
    return ["## The top two at more seeds\n\n",
            "The ranking above puts its first two apart by the smallest margin it can show. `scripts/fidelity "
            "--stage top_two` runs both at full size at more root seeds, on the same trials (the finals' name), "
            f"and this table counts each claim over all their full-size seeds: {said}. Each cell: the seeds "
            "where the claim holds, of the seeds run (time-outs counted at the limit).\n\n",
            _table(["claim"] + variants, rows), "\n", verdict, "\n\n"]


def _pct(x):
    return "-" if x is None or not np.isfinite(x) else f"{100 * x:.0f}%"


def _saddle(share):
    return "walled off" if not np.isfinite(share) else f"{share:.2f}"


def _rivals(res, by_seed=False):
    """Every stored reward map's rival maximum (fidelity_why.rival_maximum), one dict per
    variant x root seed (with by_seed) x world x scale, heights as shares of the goal peak."""
    from . import fidelity_why as why
    out = []
    for variant, seed in (res.slices() if by_seed else [(v, None) for v in res.variants]):
        sel = res.select(variant, seed)
        for world in sel.worlds:
            ms = sel.map_set(world)
            goal = sel.world_data[world].goal[:2]
            for scale in sel.scale_names:
                r = why.rival_maximum(ms.reward(scale), ms.x, ms.y, goal)
                if r is None:
                    continue
                g = r["goal_peak"]
                r.update(variant=variant, seed=seed, world=world, scale=scale,
                         rival_share=np.nan if r["rival"] is None or g <= 0 else r["rival"] / g,
                         saddle_share=np.nan if r["saddle"] is None or g <= 0 else r["saddle"] / g)
                out.append(r)
    return out


def _first_multiscale(trials):
    """{(variant, root seed, world): steps} of each world's first multiscale trial."""
    t = trials[(trials.strategy == study.MULTI) & (trials["index"] == 0) & (trials.attempt == 0)]
    return {(r.variant, int(r.root_seed), r.world): int(r.steps) for r in t.itertuples()}


def _ratios(trials):
    """{(variant, root seed, world): multiscale / best single-scale mean steps}, time-outs
    counted at the limit (first attempts), as the Experiment 1 ratio claim."""
    means = _strategy_means(trials)
    out = {}
    for variant, seed, world in dict.fromkeys(k[:3] for k in means):
        singles = [means[(variant, seed, world, s)] for s in study.SINGLE if (variant, seed, world, s) in means]
        multi = means.get((variant, seed, world, study.MULTI))
        if multi is not None and singles:
            out[(variant, seed, world)] = multi / min(singles)
    return out


def maps_by_seed(paths):
    """(rival records by root seed, {(variant, seed, world): first multiscale trial's
    steps}, {world: start}) of the map files `paths`."""
    found, first, starts = [], {}, {}
    for path in paths:
        with load(path) as res:
            found += _rivals(res, by_seed=True)
            first.update(_first_multiscale(res.trials))
            starts.update({w: res.world_data[w].start[:2] for w in res.worlds})
    return found, first, starts


def rivals_over_seeds(seen, finals):
    """The rival maxima of every world's maps at every root seed (scripts/fidelity --stage
    maps, the finals' own mappings: `seen` is their maps_by_seed) beside that seed's
    Experiment 1 ratio in the finals."""
    found, first, starts = seen
    ratios, final_first, means = {}, {}, {}
    for path in finals:
        with load(path) as res:
            ratios.update(_ratios(res.trials))
            final_first.update(_first_multiscale(res.trials))
            means.update(_strategy_means(res.trials))
    seeds = sorted({r["seed"] for r in found})
    same = [k for k in first if k in final_first and first[k] == final_first[k]]
    both = [k for k in first if k in final_first]
    parts = ["### Rival maxima in every world, seed by seed\n\n",
             f"From `scripts/fidelity --stage maps`: every world of Experiment 1 mapped at root seeds "
             f"{', '.join(str(s) for s in seeds)} under the finals' name, so with the finals' own mapping seeds "
             "and configuration: these are the maps the finals' trials ran on. The run's one multiscale "
             f"trial per world repeats the finals' first: the same steps in {len(same)} of {len(both)} cases. "
             "The measure is the one above (rival height and saddle as shares of the goal's peak; \"walled "
             "off\": no route), for each scale, beside the multiscale / best single-scale ratio of that "
             "world and seed in the finals (the ratio claim: at most 1.1).\n\n"]
    by = {(r["variant"], r["seed"], r["world"], r["scale"]): r for r in found}
    scales = list(dict.fromkeys(r["scale"] for r in found))
    widest = scales[-1]  # the scale whose reward leads in Env 4 (the issue's observation)
    rows = []
    for variant, seed, world in dict.fromkeys((r["variant"], r["seed"], r["world"]) for r in found):
        ratio = ratios.get((variant, seed, world))
        cells = [variant, _short_world(world), str(seed), "-" if ratio is None else f"{ratio:.2f}"]
        for scale in scales:
            r = by.get((variant, seed, world, scale))
            if r is None or r["rival"] is None:
                cells.append("none")
            else:
                cells.append(f"{r['rival_share']:.2f} / {_saddle(r['saddle_share'])}")
        r = by.get((variant, seed, world, widest))
        if r is None or r["rival"] is None:
            cells.append("-")
        else:
            start = starts[world]
            cells.append(f"{np.hypot(r['at'][0] - start[0], r['at'][1] - start[1]):.1f} / {r['distance_m']:.1f}")
        rows.append(cells)
    parts.append(_table(["variant", "world", "seed", "ratio in the finals"] +
                        [f"{s}: rival / saddle" for s in scales] +
                        [f"{widest} rival: m from the start / from the goal"], rows))
    parts.append("\n")
    parts.extend(_empty_maps(found, means))
    return parts


EMPTY_PEAK = 0.01  # after a replay the goal's peak is of the order of 1; below this, none added
RIVAL_WORLD = "env4_occluded_goal"
RIVAL_P = 0.05  # the prediction's threshold (docs/fidelity-why.md, written before the run)
PAIR_FACTOR = 0.5  # the prediction: a pair's mean at most this share of multiscale's at every slow seed


def pair_rows(trials, pairs, variant="default", world=RIVAL_WORLD):
    """Per root seed of the pairs file: {seed: {strategy: (mean steps, timed out, trials,
    median share of steps exploring)}}
    over the first attempts of the trials the pairs file has (its first indices), for its
    fusions (`pairs`) and, from `trials` (the finals' and rivals stage's), multiscale and
    each single scale."""
    import pandas as pd
    n = int(pairs["index"].max()) + 1
    t = pd.concat([trials, pairs], ignore_index=True)
    t = t[(t.variant == variant) & (t.world == world) & (t.attempt == 0) & (t["index"] < n)]
    seeds = sorted(int(s) for s in pairs.root_seed.unique())
    out = {}
    for seed in seeds:
        here = t[t.root_seed == seed]
        out[seed] = {st: (float(g.steps.mean()), int(g.timed_out.sum()), len(g),
                          float((g.exploring_steps / g.steps).median()) if "exploring_steps" in g else np.nan)
                     for st, g in here.groupby("strategy", sort=False)}
    return out


def _cell(m):
    """A pair_rows cell as the Env 4 tests print it: mean steps (the trials that timed out
    of those run; the median trial's share of steps exploring)."""
    return "-" if m is None else f"{m[0]:.0f} ({m[1]} of {m[2]}; {_pct(m[3])})"


def pair_verdicts(rows, fusions):
    """{fusion: held} for the prediction: at every slow seed (multiscale timed out in most
    of its trials there) the fusion's mean is at most PAIR_FACTOR x multiscale's; None
    where no seed is slow or a slow seed lacks the fusion or multiscale."""
    slow = [s for s, r in rows.items() if study.MULTI in r and r[study.MULTI][1] * 2 > r[study.MULTI][2]]
    out = {}
    for f in fusions:
        if not slow or any(f not in rows[s] for s in slow):
            out[f] = None
        else:
            out[f] = all(rows[s][f][0] <= PAIR_FACTOR * rows[s][study.MULTI][0] for s in slow)
    return out, slow


class Env4Trials(NamedTuple):
    """The trials the Env 4 tests compare, read once: the pairs stage's, and the finals'
    and rivals stage's (every world; None where a stage has no file)."""
    pairs: object
    others: object


def env4_trials(results):
    return Env4Trials(exp1_trials(results, ("pairs",)), exp1_trials(results, ("final", "rivals")))


def _fusion_columns(pairs):
    """(trials per seed, its fusions, the table's strategy columns) of a two-scale fusions
    file's trials: multiscale, the fusions, then each single scale."""
    fusions = list(dict.fromkeys(pairs.strategy))
    return int(pairs["index"].max()) + 1, fusions, [study.MULTI] + fusions + list(study.SINGLE)


def pairs_test(trials):
    """The pairs stage's test (docs/fidelity-why.md): which scale, taken out of the fusion,
    makes the multiscale agent fast where it is slow in Env 4, variant by variant."""
    pairs, others = trials
    if pairs is None or others is None:
        return []
    n, fusions, columns = _fusion_columns(pairs)
    table, said = [], []
    for variant in dict.fromkeys(pairs.variant):
        rows = pair_rows(others, pairs, variant=variant)
        verdicts, slow = pair_verdicts(rows, fusions)
        for seed, r in rows.items():
            cells = [variant, str(seed), "yes" if seed in slow else "no"]
            for st in columns:
                m = r.get(st)
                cells.append(_cell(m))
            table.append(cells)
        said.append(f"under `{variant}`, " + ", ".join(
            f"`{f}` " + ("had no slow seed to test" if verdicts[f] is None else "held" if verdicts[f]
                         else "did not hold") for f in fusions))
    return ["#### The pairs test\n\n",
            "The prediction of docs/fidelity-why.md (\"which scale draws the multiscale agent away "
            f"in Env 4\"), written before the run: at every slow seed (multiscale timed out in most of its "
            f"first {n} trials), a fusion without the scale that draws the agent away has at most "
            f"{PAIR_FACTOR:g} x multiscale's mean steps over the same trials. From `scripts/fidelity --stage "
            "pairs` (the finals' mappings), beside the finals' and the rivals stage's multiscale and "
            f"single-scale trials 0..{n - 1} (first attempts). Each cell: mean steps (time-outs counted at "
            "the limit); the trials that timed out; the median trial's share of steps taken exploring (no "
            "valid scale, a loop escape, or the as-coded cooldown's lock-out), which tells an agent that "
            "navigates to the goal from one that finds it by exploring.\n\n",
            _table(["variant", "seed", "slow"] + columns, table), "\n",
            "The prediction, fusion by fusion: " + "; ".join(said) + ".\n\n"]


def leads_section(results, trials):
    """Who leads where authors_code's three scales fail together in Env 4: each trial of
    the leads stage, its steps and each scale's share of its steps (the dominant scale;
    exploring: none); `trials` (env4_trials), to check that they repeat the earlier ones."""
    from . import fidelity_why as why
    path = merged_file(results, "path_efficiency", "leads")
    if path is None:
        return []
    rows, cooldowns = [], {}
    with load(path) as res:
        scales, mine = None, res.trials
        for variant, seed in res.slices():
            sel = res.select(variant, seed)
            scales = sel.scale_names
            cooldowns[variant] = cooldown_steps(res, variant)
            for strategy in dict.fromkeys(sel.trials.strategy):
                t = sel.trials[sel.trials.strategy == strategy]
                shares = why.dominant_shares(res, variant, strategy, seed)
                longest = why.longest_leads(res, variant, strategy, LEAD_STRETCH, seed)
                rows.append([variant, str(seed), strategy, f"{t.steps.median():.0f}",
                             f"{int(t.timed_out.sum())} of {len(t)}"] +
                            [_pct(shares[n]) for n in scales + ["exploring"]] + [", ".join(map(str, longest))])
    if not rows:
        return []
    earlier = [t for t in trials if t is not None]
    check = ""
    if earlier:
        import pandas as pd
        earlier = pd.concat(earlier, ignore_index=True)
        n, differ = same_trials(mine, earlier, list(dict.fromkeys(mine.variant)))
        check = (f" These trials repeat those of the same seeds and strategies in the finals, rivals and "
                 f"pairs stages: {n - differ} of {n} the same, step for step.")
    return ["#### Who leads at the slow seeds\n\n",
            "From `scripts/fidelity --stage leads`: `authors_code`'s Env 4 at the pairs test's slow seeds, "
            "the first trials of multiscale and of medium + large with their paths (the finals' mappings, "
            "first attempts). Each scale's share of all the trials' steps it led (the dominant scale of the "
            f"step), and the share exploring. The last column: in each trial, the longest run of steps the "
            f"{LEAD_STRETCH} scale led without a break; the as-coded cooldown, once a loop is detected, takes "
            "a scale out for " + ", ".join(f"{n} steps under `{v}`" for v, n in cooldowns.items()) +
            f" (`scale_cooldown_decisions` decisions of `decision_steps` steps).{check}\n\n",
            _table(["variant", "seed", "strategy", "median steps", "timed out"] + list(scales) + ["exploring"] +
                   [f"longest {LEAD_STRETCH} lead (steps, per trial)"], rows), "\n"]


LEAD_STRETCH = "medium"  # the scale whose unbroken leads the leads table measures


def cooldown_steps(res, variant):
    """A variant's scale cooldown in steps: its decisions times the steps of a decision,
    from the file's resolved config."""
    import yaml
    config = yaml.safe_load(res.attrs["config_yaml"])
    params = next(v for v in config["variants"] if v["name"] == variant)["config"]["params"]
    return int(params["scale_cooldown_decisions"]) * int(params["decision_steps"])


def _slow(r):
    """A pair_rows cell's trials timed out in most of them."""
    return r[1] * 2 > r[2]


COOLDOWN_BASE = "authors_code"  # the variant whose Env 4 failure the cooldown test reads
COOLDOWN_FUSION = "medium_large"


def cooldown_verdict(base, test, fusion=COOLDOWN_FUSION):
    """The cooldown test's prediction (docs/fidelity-why.md): at each seed where the base's
    multiscale agent was slow (timed out in most of the first trials) and its `fusion` was
    not, the test variant's multiscale agent is not slow. (seeds, held): held is None
    when no seed qualifies or one lacks the test's multiscale rows."""
    seeds = [s for s, r in base.items() if study.MULTI in r and fusion in r and _slow(r[study.MULTI])
             and not _slow(r[fusion])]
    if not seeds or any(study.MULTI not in test.get(s, {}) for s in seeds):
        return seeds, None
    return seeds, all(not _slow(test[s][study.MULTI]) for s in seeds)


def _own_test(results, stage):
    """(trials, its one variant, their pair_rows) of an own-study test stage's file, or
    None without it."""
    path = merged_file(results / "own", "path_efficiency", stage)
    if path is None:
        return None
    with load(path) as res:
        test = res.trials
    variant = str(test.variant.iloc[0])
    return test, variant, pair_rows(test.iloc[:0], test, variant=variant)


def cooldown_test(results, trials):
    """The cooldown stage's test: authors_code's Env 4 multiscale and medium + large, as
    coded (the finals' and pairs stage's first trials, `trials`: env4_trials) and with the
    own cooldown of the dominant scale (the own study's cooldown file), seed by seed."""
    pair_trials, others = trials
    own = _own_test(results, "cooldown")
    if own is None or pair_trials is None or others is None:
        return []
    test, variant, mine = own
    base = pair_rows(others, pair_trials, variant=COOLDOWN_BASE)
    seeds, held = cooldown_verdict(base, mine)
    times = _times(results / "own")
    n = int(test["index"].max()) + 1
    columns = [study.MULTI, COOLDOWN_FUSION]
    rows = []
    for seed in sorted(set(base) | set(mine)):
        cells = [str(seed), "yes" if seed in seeds else "no"]
        for rows_of in (base, mine):
            for st in columns:
                m = rows_of.get(seed, {}).get(st)
                cells.append(_cell(m))
        rows.append(cells)
    said = ("no seed qualified, so it was not tested" if held is None else
            f"it held: multiscale is not slow at any of seeds {', '.join(map(str, seeds))}" if held else
            "it did not hold: multiscale stays slow at " + ", ".join(
                str(s) for s in seeds if mine[s][study.MULTI][1] * 2 > mine[s][study.MULTI][2]) +
            f" of the predicted seeds ({', '.join(map(str, seeds))})")
    header = ["seed", "predicted"] + [f"{COOLDOWN_BASE}: {c}" for c in columns] + [f"{variant}: {c}" for c in columns]
    return ["#### The cooldown test\n\n",
            "The prediction of docs/fidelity-why.md (\"The cooldown's index\"), written before the run: at "
            f"each seed where `{COOLDOWN_BASE}`'s multiscale agent timed out in most of its first {n} Env 4 "
            f"trials and its `{COOLDOWN_FUSION}` fusion did not (the predicted seeds), multiscale under "
            f"`{variant}` (a cooldown of the dominant scale itself) times out in at most half of them. From "
            "`scripts/fidelity --stage cooldown` (the own study's code; the finals' mappings, first attempts), "
            f"beside `{COOLDOWN_BASE}`'s trials of the finals and the pairs stage. Each cell as in the pairs "
            "test: mean steps (time-outs counted at the limit); the trials that timed out; the median trial's "
            f"share of steps taken exploring. Wall time: {_wall_time(times, 'exp1_cooldown')}.\n\n",
            _table(header, rows), "\n", f"The prediction: {said}.\n\n"]


ESCAPE_BASE, ESCAPE_STRATEGY = "default", "large"  # the escape test's base variant and agent


def escape_verdict(base, test, strategy=ESCAPE_STRATEGY):
    """The escape test's prediction (docs/fidelity-why.md, "a loop it cannot leave"): at
    each seed where the base's `strategy` agent was slow, the test variant's is not.
    (seeds, held): held is None when no seed qualifies or one lacks the test's rows."""
    seeds = [s for s, r in base.items() if strategy in r and _slow(r[strategy])]
    if not seeds or any(strategy not in test.get(s, {}) for s in seeds):
        return seeds, None
    return seeds, all(not _slow(test[s][strategy]) for s in seeds)


def escape_test(results, trials):
    """The escape stage's test: the default's Env 4 large-scale agent as it is (the finals'
    and rivals stage's first trials, `trials`: env4_trials) and with the own cooldown of
    the looping scale (the own study's escape file), seed by seed; beside them, the
    finals' seeds, where the own study's full-size run showed the reading's source."""
    others = trials.others
    own = _own_test(results, "escape")
    if own is None or others is None:
        return []
    test, variant, mine = own
    base = pair_rows(others, test, variant=ESCAPE_BASE)
    seeds, held = escape_verdict(base, mine)
    n = int(test["index"].max()) + 1
    source, source_base = {}, {}
    for path in stage_files(results / "own", "path_efficiency", "own_final"):
        with load(path) as own:
            first = own.trials[own.trials.strategy == ESCAPE_STRATEGY]
            first = first[first["index"] < n]
            source.update(pair_rows(others.iloc[:0], first, variant=variant))
            source_base.update(pair_rows(others, first, variant=ESCAPE_BASE))
    rows = []
    for seed in sorted(source):
        rows.append([str(seed), "source (seen before the test)", _cell(source_base.get(seed, {}).get(ESCAPE_STRATEGY)),
                     _cell(source[seed].get(ESCAPE_STRATEGY))])
    for seed in sorted(set(base) | set(mine)):
        rows.append([str(seed), "predicted" if seed in seeds else "test, nothing predicted",
                     _cell(base.get(seed, {}).get(ESCAPE_STRATEGY)), _cell(mine.get(seed, {}).get(ESCAPE_STRATEGY))])
    said = ("no seed qualified, so it was not tested" if held is None else
            f"it held: the {ESCAPE_STRATEGY} agent is not slow at any of seeds {', '.join(map(str, seeds))}" if held else
            f"it did not hold: the {ESCAPE_STRATEGY} agent stays slow at " + ", ".join(
                str(s) for s in seeds if _slow(mine[s][ESCAPE_STRATEGY])) +
            f" of the predicted seeds ({', '.join(map(str, seeds))})")
    return ["#### The escape test\n\n",
            "The prediction of docs/fidelity-why.md (\"a loop it cannot leave\"), written before the run: at "
            f"each seed where `{ESCAPE_BASE}`'s {ESCAPE_STRATEGY}-scale agent timed out in most of its first {n} "
            f"Env 4 trials (the predicted seeds), it times out in at most half of them under `{variant}` (a "
            "cooldown of the looping scale, msnav's own). From `scripts/fidelity --stage escape` (the own "
            "study's code; the finals' name, so the rivals stage's mappings and trials; first attempts), beside "
            f"`{ESCAPE_BASE}`'s trials of the rivals stage; the first rows, the finals' seeds, are the own "
            "study's full-size run beside the finals, which the reading came from. Each cell: mean steps "
            "(time-outs counted at the limit); the trials that timed out; the median trial's share of steps "
            f"taken exploring. Wall time: {_wall_time(_times(results / 'own'), 'exp1_escape')}.\n\n",
            _table(["seed", "role", f"{ESCAPE_BASE}: {ESCAPE_STRATEGY}", f"{variant}: {ESCAPE_STRATEGY}"], rows),
            "\n", f"The prediction: {said}.\n\n"]


OWN_PAIR_FUSION = "small_medium"  # the fusion the own-cooldown pairs test predicts for
OWN_PAIR_FACTOR = 1.1  # the claim's: at most this x the best single scale's mean


def _best_single(r):
    """The lowest single-scale mean of a pair_rows seed, or None when one is missing."""
    means = [r[s][0] for s in study.SINGLE if s in r]
    return min(means) if len(means) == len(study.SINGLE) else None


def own_pairs_verdict(rows, fusion=OWN_PAIR_FUSION, factor=OWN_PAIR_FACTOR):
    """The own-cooldown pairs test's prediction (docs/fidelity-why.md, "Once loops are
    escaped"): at each seed where multiscale's mean exceeds `factor` x the best single
    scale's, `fusion`'s is at most that. rows: one variant's pair_rows. (seeds, held): held
    is None when no seed qualifies or one lacks the fusion's rows."""
    seeds = [s for s, r in rows.items() if study.MULTI in r and _best_single(r) is not None
             and r[study.MULTI][0] > factor * _best_single(r)]
    if not seeds or any(fusion not in rows[s] for s in seeds):
        return seeds, None
    return seeds, all(rows[s][fusion][0] <= factor * _best_single(rows[s]) for s in seeds)


def own_pairs_test(results):
    """The own_pairs stage's test: each own variant's Env 4 fusions (the own study's
    own_pairs file) beside its multiscale and single-scale trials of the own_final stage,
    the same first trials, seed by seed; and a check that the fusions the cooldown stage
    also ran repeat its trials."""
    import pandas as pd
    own = results / "own"
    path = merged_file(own, "path_efficiency", "own_pairs")
    finals = merged_file(own, "path_efficiency", "own_final")
    if path is None or finals is None:
        return []
    with load(path) as res:
        pairs = res.trials
    with load(finals) as res:
        full = res.trials
    n, fusions, columns = _fusion_columns(pairs)
    table, said = [], []
    for variant in dict.fromkeys(pairs.variant):
        rows = pair_rows(full, pairs, variant=variant)
        seeds, held = own_pairs_verdict(rows)
        for seed, r in rows.items():
            best = _best_single(r)
            ratio = "-" if best is None or OWN_PAIR_FUSION not in r else f"{r[OWN_PAIR_FUSION][0] / best:.2f}"
            table.append([variant, str(seed), "yes" if seed in seeds else "no"] +
                         [_cell(r.get(st)) for st in columns] + [ratio])
        said.append(f"under `{variant}`, " + (
            "no seed qualified, so it was not tested" if held is None else
            f"it held at every predicted seed ({', '.join(map(str, seeds))})" if held else
            f"it did not hold: `{OWN_PAIR_FUSION}` is above {OWN_PAIR_FACTOR:g} x the best single scale at seeds " +
            ", ".join(str(s) for s in seeds if rows[s][OWN_PAIR_FUSION][0] > OWN_PAIR_FACTOR * _best_single(rows[s])) +
            f" (predicted: {', '.join(map(str, seeds))})"))
    check = ""
    earlier = []
    for path in stage_files(own, "path_efficiency", "cooldown"):
        with load(path) as res:
            earlier.append(res.trials)
    if earlier:
        earlier = pd.concat(earlier, ignore_index=True)
        both = [v for v in dict.fromkeys(pairs.variant) if v in set(earlier.variant)]
        compared, differ = same_trials(pairs, earlier, both)
        if compared:
            check = (f" The fusions the cooldown stage also ran repeat its trials: {compared - differ} of "
                     f"{compared} the same, step for step.")
    return ["#### The own-cooldown pairs test\n\n",
            "The prediction of docs/fidelity-why.md (\"Once loops are escaped\"), written before the run: under "
            f"each own cooldown variant, at every seed where multiscale's mean over its first {n} Env 4 trials "
            f"exceeds {OWN_PAIR_FACTOR:g} x its best single scale's (the predicted seeds), `{OWN_PAIR_FUSION}`'s "
            "mean over the same trials is at most that. From `scripts/fidelity --stage own_pairs` (the own "
            "study's code; the finals' name, so the own_final stage's mappings and trials; first attempts), "
            "beside the own_final stage's multiscale and single-scale trials. Each cell as in the pairs test: "
            "mean steps (time-outs counted at the limit); the trials that timed out; the median trial's share "
            f"of steps taken exploring. The last column: `{OWN_PAIR_FUSION}`'s mean over the best single "
            f"scale's. Wall time: {_wall_time(_times(own), 'exp1_own_pairs')}.{check}\n\n",
            _table(["variant", "seed", "predicted"] + columns + [f"{OWN_PAIR_FUSION} / best single"], table),
            "\n", "The prediction: " + "; ".join(said) + ".\n\n"]


def rival_rows(found, starts, ratios, means, world=RIVAL_WORLD):
    """One row per variant x root seed of `world`: the largest scale's rival (its distance
    from the start, its prominence: height less saddle, as shares of the goal's peak; a
    walled-off rival's saddle counts as 0), the Experiment 1 ratio, multiscale's mean, and
    the scales whose map goal discovery left empty (goal peak under EMPTY_PEAK)."""
    scales = list(dict.fromkeys(r["scale"] for r in found))
    if not scales:
        return []
    widest, start = scales[-1], starts.get(world)
    empty = {}
    for r in found:
        if r["world"] == world and r["goal_peak"] < EMPTY_PEAK:
            empty.setdefault((r["variant"], r["seed"]), []).append(r["scale"])
    rows = []
    for r in found:
        key = (r["variant"], r["seed"], r["world"])
        if r["world"] != world or r["scale"] != widest or key not in ratios:
            continue
        if r["rival"] is None:
            far = prominence = np.nan
        else:
            far = float(np.hypot(r["at"][0] - start[0], r["at"][1] - start[1]))
            saddle = r["saddle_share"] if np.isfinite(r["saddle_share"]) else 0.0
            prominence = r["rival_share"] - saddle
        rows.append({"variant": r["variant"], "seed": r["seed"], "scale": widest, "from_start": far,
                     "prominence": prominence, "ratio": ratios[key],
                     "multiscale": means.get(key + (study.MULTI,), np.nan),
                     "empty": empty.get(key[:2], [])})
    return sorted(rows, key=lambda row: (row["variant"], row["seed"]))


EXACT_UP_TO = 10  # pairs; beyond, the t approximation (10! orderings is the last cheap count)


def rank_correlation(x, y):
    """(Spearman's rho, two-sided p, n) over the pairs where both are finite. Up to
    EXACT_UP_TO pairs p is exact: the share of all orderings of y's ranks whose |rho| is at
    least the observed one (the t approximation is poor for a handful of seeds)."""
    import itertools
    from scipy import stats as sps
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    n = int(ok.sum())
    if n < 3:
        return np.nan, np.nan, n
    rho, p = sps.spearmanr(x[ok], y[ok])
    if n <= EXACT_UP_TO:
        rx, ry = sps.rankdata(x[ok]), sps.rankdata(y[ok])
        orders = np.array(list(itertools.permutations(ry)))
        rx, orders = rx - rx.mean(), orders - orders.mean(axis=1, keepdims=True)
        denom = np.sqrt((rx ** 2).sum() * (orders[0] ** 2).sum())
        every = orders @ rx / denom if denom > 0 else np.zeros(len(orders))
        p = float(np.mean(np.abs(every) >= abs(rho) - 1e-9))
    return float(rho), float(p), n


def rival_verdict(variants, held):
    """The sentence the rival test ends with: the prediction holds only under every variant."""
    if all(held):
        return "The prediction held under every variant."
    which = [f"`{v}`" for v, h in zip(variants, held) if h]
    return ("The prediction did not hold: the correlation was negative at that threshold under "
            + (" and ".join(which) + " only." if which else "no variant."))


def rival_test(seen, tested, finals, rivals):
    """The rival reading's prediction (docs/fidelity-why.md): across root seeds, Env 4's
    ratio falls as the large scale's rival lies farther from the start (Spearman's rho < 0,
    p < RIVAL_P, under every variant). Seeds of the maps stage (`seen`, beside the finals)
    and of the rivals stage (`tested`, whose file holds its trials too)."""
    found, _, starts = seen
    found = found + tested[0]
    starts = {**starts, **tested[2]}
    ratios, means = {}, {}
    for path in list(finals) + list(rivals):
        with load(path) as res:
            ratios.update(_ratios(res.trials))
            means.update(_strategy_means(res.trials))
    rows = rival_rows(found, starts, ratios, means)
    if not rows:
        return []
    variants = list(dict.fromkeys(r["variant"] for r in rows))
    new_seeds = sorted({r["seed"] for r in tested[0]})
    table, tests, held = [], [], []
    for row in rows:
        table.append([row["variant"], str(row["seed"]), "-" if not np.isfinite(row["from_start"])
                      else f"{row['from_start']:.1f}", "-" if not np.isfinite(row["prominence"])
                      else f"{row['prominence']:.2f}", f"{row['ratio']:.2f}", f"{row['multiscale']:.0f}",
                      ", ".join(row["empty"]) or "-"])
    for variant in variants:
        mine = [r for r in rows if r["variant"] == variant]
        col = lambda k: [r[k] for r in mine]  # noqa: E731
        within = sum(r["ratio"] <= study.RATIO_LIMIT for r in mine)
        cells = [variant, f"{within} of {len(mine)}"]
        for x, y in (("from_start", "ratio"), ("prominence", "ratio"), ("from_start", "multiscale")):
            rho, p, n = rank_correlation(col(x), col(y))
            cells.append("-" if not np.isfinite(rho) else f"{rho:+.2f} (p {p:.2g}, n {n})")
            if (x, y) == ("from_start", "ratio"):
                held.append(bool(np.isfinite(rho) and rho < 0 and p < RIVAL_P))
        tests.append(cells)
    verdict = rival_verdict(variants, held)
    return ["#### The rival test\n\n",
            f"The prediction of docs/fidelity-why.md (\"the rival reading put to a test\"), written before the "
            f"run: across root seeds, the {_short_world(RIVAL_WORLD)} ratio is the higher the nearer the "
            f"{rows[0]['scale']} scale's rival lies to the start (Spearman's rho < 0, two-sided p < {RIVAL_P:g}, "
            "under every variant). Seeds "
            f"{', '.join(str(s) for s in new_seeds)} come from `scripts/fidelity --stage rivals` (the finals' "
            f"{_short_world(RIVAL_WORLD)} at those seeds, with its maps), the others from the maps stage beside "
            "the finals. Prominence: the rival's height less its saddle, as shares of the goal's peak (a "
            "walled-off rival's saddle counted as 0); time-outs counted at the limit. Maps left empty: the "
            f"scales whose goal peak stayed under {EMPTY_PEAK:g} (\"Reward maps left empty by goal discovery\").\n\n",
            _table(["variant", "seed", f"{rows[0]['scale']} rival: m from the start", "prominence",
                    "ratio", "multiscale mean steps", "maps left empty"], table), "\n",
            _table(["variant", f"ratio at most {study.RATIO_LIMIT:g}", "rho: distance from the start, ratio",
                    "rho: prominence, ratio", "rho: distance from the start, multiscale steps"], tests), "\n",
            f"{verdict}\n\n"]


def _strategy_means(trials):
    """{(variant, root seed, world, strategy): mean steps}, first attempts, time-outs at the limit."""
    t = trials[trials.attempt == 0]
    return {(v, int(seed), w, st): float(steps)
            for (v, seed, w, st), steps in t.groupby(["variant", "root_seed", "world", "strategy"]).steps.mean().items()}


def _empty_maps(found, means):
    """The maps whose peak at the goal stays below EMPTY_PEAK after goal discovery, beside
    the mean steps of that scale's own agent at that seed and at the world's other seeds."""
    empty = [r for r in found if r["goal_peak"] < EMPTY_PEAK]
    if not empty:
        return []
    rows = []
    for r in empty:
        here = means.get((r["variant"], r["seed"], r["world"], r["scale"]))
        others = [m for (v, seed, w, st), m in means.items()
                  if (v, w, st) == (r["variant"], r["world"], r["scale"]) and seed != r["seed"]]
        rows.append([r["variant"], _short_world(r["world"]), str(r["seed"]), r["scale"], f"{r['goal_peak']:.2g}",
                     "-" if here is None else f"{here:.0f}",
                     ", ".join(f"{m:.0f}" for m in others) or "-"])
    return ["#### Reward maps left empty by goal discovery\n\n",
            f"The maps above whose peak at the goal is under {EMPTY_PEAK:g}, where a replay leaves a peak of "
            "the order of 1 (the goal peaks above): these kept the order of their initial weights "
            "(`params.reward_init_sigma`). The replay spreads from the layer's rates at the arrival step "
            "(src/model/agent.cpp, `Agent::arrive_at_goal`), so a layer silent at that step gains nothing. "
            "Beside each, the mean steps of that scale's own agent in the finals at that seed and at the "
            "world's other seeds (time-outs counted at the limit):\n\n",
            _table(["variant", "world", "seed", "scale", "goal peak", "its agent's mean steps, this seed",
                    "other seeds"], rows), "\n"]


def _and(items):
    """a, b and c."""
    return items[0] if len(items) == 1 else f"{', '.join(items[:-1])} and {items[-1]}"


def missing_mechanism_files(results):
    """The untracked stages' merged files (stages.untracked_files) that results/ lacks."""
    return [name for name, _ in untracked_files() if not (Path(results) / name).exists()]


def why_section(root, results):
    """The mechanisms, from the why runs (figures into docs/fidelity/)."""
    from . import fidelity_why as why
    exp1, exp2 = results / "exp1_why.h5", results / "exp2_why.h5"
    out_dir = root / "docs" / "fidelity"
    out_dir.mkdir(parents=True, exist_ok=True)
    figures = []
    parts = ["## Why: the mechanisms\n\n"]
    missing = missing_mechanism_files(results)
    if missing:
        print(f"fidelity report: no {', '.join(missing)} here: the mechanisms' tables and figures are left out",
              file=sys.stderr)
        makers = list(dict.fromkeys(stage for _, stage in untracked_files()))
        commands = [f"`--stage {m}`" for m in makers]
        commands[0] = f"`scripts/fidelity {commands[0][1:]}"
        parts.append(f"Not here: {', '.join(f'`{m}`' for m in missing)}. Git does not track the {_and(makers)} "
                     "stages' files (they hold maps, every trial's path or the mappings' networks), so a new "
                     "checkout lacks them; "
                     f"{_and(commands)} make them again, the same trials (a trial depends on its configuration "
                     "and seed alone), and then `--stage report` writes this section whole; `scripts/fidelity "
                     "--stage all` does it all in one command, building and running only the stages whose files "
                     "are missing.\n\n")
    if exp1.exists() or exp2.exists():
        parts.append("From the small runs with maps of `scripts/fidelity --stage why` (msnav's default and "
                     "`authors_code`, one root seed; figures in `docs/fidelity/`).\n\n")
    if exp2.exists():
        with load(exp2) as res:
            parts.append("### The reward map under TD, over episodes\n\n")
            rows = []
            stored = res.map_sets()
            episodes = sorted(int(e) for e in stored.episode.dropna().unique())
            for variant in res.variants:
                for strategy, scale in (("multiscale", "small"), ("large", "large")):
                    if strategy not in res.strategies:
                        continue
                    c = why.trough(res, variant, "env1_open", strategy, scale, episodes, out_dir, figures)
                    rows.append([variant, strategy, scale] + [f"{c.get(e, np.nan):.2f}" for e in episodes])
                    parts.append(f"![{variant} {strategy}](fidelity/{figures[-1]})\n\n")
            parts.append("The median reward rate on the map cells an episode's path crossed, over the median "
                         "elsewhere (above 1: the path is a ridge of reward; below 1: a trough):\n\n")
            parts.append(_table(["variant", "strategy", "scale"] + [f"episode {e}" for e in episodes], rows))
            parts.append("\n")
    if exp1.exists():
        with load(exp1) as res:
            parts.append("### Experiment 1: the Env 3 wall and the Env 4 goal\n\n")
            rows = []
            for variant in res.variants:
                for world, strategy, scale in (("env3_two_obstacles", "medium", "medium"),
                                               ("env4_occluded_goal", "large", "large"),
                                               ("env4_occluded_goal", "multiscale", "large")):
                    m = why.trial_over_map(res, variant, world, strategy, scale, out_dir, figures)
                    if m is None:
                        continue
                    rows.append([variant, world, strategy, m["steps"], "yes" if m["timed_out"] else "no",
                                 _pct(m["near_goal"]), _pct(m["near_walls"]), _pct(m["exploring"])])
                    parts.append(f"![{variant} {world} {strategy}](fidelity/{figures[-1]})\n\n")
            parts.append(f"The median trial of each: the share of its steps within {why.NEAR_GOAL_M:g} m of the "
                         f"goal, within {why.NEAR_WALL_M:g} m of an obstacle wall, and exploring (no valid "
                         "scale, or a loop escape):\n\n")
            parts.append(_table(["variant", "world", "strategy", "steps", "timed out", "near the goal",
                                 "near a wall", "exploring"], rows))
            parts.append("\n")
            parts.append("#### Rival maxima of the reward maps\n\n"
                         f"Each scale's reward map after goal discovery: its peak within {why.GOAL_PEAK_M:g} m of "
                         f"the goal, and its most prominent other peak farther than {why.RIVAL_AWAY_M:g} m from "
                         "it, with the saddle: the lowest level that every obstacle-free route from that peak "
                         "to a higher one descends to (\"walled off\": no route). Heights are shares of the "
                         "goal's peak. An agent led by a scale whose map has a high rival with a deep saddle "
                         "is drawn to the rival and has to go down to leave it.\n\n")
            rows = []
            for r in _rivals(res):
                if r["rival"] is None:
                    rows.append([r["variant"], r["world"], r["scale"], f"{r['goal_peak']:.3g}", "none", "", "", ""])
                    continue
                rows.append([r["variant"], r["world"], r["scale"], f"{r['goal_peak']:.3g}", f"{r['rival_share']:.2f}",
                             _saddle(r["saddle_share"]), f"{r['distance_m']:.1f} m",
                             f"({r['at'][0]:.1f}, {r['at'][1]:.1f})"])
            parts.append(_table(["variant", "world", "scale", "goal peak", "rival", "saddle", "from the goal",
                                 "rival at (m)"], rows))
            parts.append("\n")
    maps = stage_files(results, "path_efficiency", "maps")
    if maps:
        seen = maps_by_seed(maps)
        finals = stage_files(results, "path_efficiency", "final")
        parts.extend(rivals_over_seeds(seen, finals))
        rivals = stage_files(results, "path_efficiency", "rivals")
        if rivals:
            parts.extend(rival_test(seen, maps_by_seed(rivals), finals, rivals))
    env4 = env4_trials(results)
    parts.extend(pairs_test(env4))
    parts.extend(leads_section(results, env4))
    parts.extend(cooldown_test(results, env4))
    parts.extend(escape_test(results, env4))
    parts.extend(own_pairs_test(results))
    rows = []
    for kind in ("policy_learning", "path_efficiency"):
        for stage in FULL_STAGES:
            counts = {}
            for path in stage_files(results, kind, stage):
                with load(path) as res:
                    first = study.FIRST_SCORED_EPISODE if kind == "policy_learning" else 0
                    for key, (e, n) in why.exploring_counts(res, first).items():
                        a, b = counts.get(key, (0, 0))
                        counts[key] = (a + e, b + n)
            for (variant, strategy), (e, n) in counts.items():
                rows.append([SHORT[kind], variant, strategy, _pct(e / n if n else np.nan)])
    if rows:
        parts.append("### Who explores\n\n"
                     "The share of the counted steps (over every root seed; Experiment 2 from episode "
                     f"{study.FIRST_SCORED_EPISODE} on) taken exploring rather than on a decision's drive: "
                     "the fallback when no scale is valid, and loop escapes.\n\n")
        parts.append(_table(["experiment", "variant", "strategy", "exploring"], rows))
        parts.append("\n")
    sections, drawing = why_sections()
    for section in sections:
        parts.extend(section(results, out_dir, figures) if section in drawing else section(results))
    notes = root / "docs" / "fidelity-why.md"
    if notes.exists() and (exp1.exists() or exp2.exists()):
        parts.append(notes.read_text())
    return parts if len(parts) > 1 else []  # the heading alone: no why, maps or full-size file yet


def why_sections():
    """(the mechanism sections in the order docs/fidelity.md gives them, those of them that draw
    figures and so take out_dir and figures too)."""
    drawing = (history_paths_test, stored_preplay_test, field_order_test)
    sections = (episode_kinds_section, random_walk_section, code_history_section, history_paths_test,
                history_decisions_test, heading_test, map_reading_test, stored_preplay_test, trap_test,
                through_wall_test, horizon_section, last_commit_test, static_flow_test, last_commit_flow_test,
                safe_distance_test, goal_basin_test, trial_learning_test, no_escapes_test, last_commit_escape_test,
                escape_end_test, wall_end_test, crossing_test, perturbed_flow_test, escape_basin_test,
                wall_end_replication, drift_test, escape_rate_test, escape_start_test, escape_walk_test, landing_test,
                exploring_flow_test, whole_mean_test, mask_test, mapping_hours_test, mapping_hours_replication,
                mapping_length_probe, last_commit_mapping_probe, last_commit_worlds_probe, mapping_curve,
                adjacency_strength_test, phase_test, curve_flow_test, curve_fields_test, two_sided_test, reach_test,
                replay_cut_test, multi_field_test, front_test, edge_test, spill_test, overlap_test, reading_test,
                overlap_cut_test, size_matched_test, readout_test, start_test, size_test, far_link_test, near_flow_test,
                way_round_link_test, ideal_flow_test, direction_test, screened_flow_test, order_values_test,
                field_order_test, goal_crossing_check, near_goal_decisions_test, one_scale_order_test, two_sides_test,
                seed_replication_test, escape_crossing_test, start_side_level_test, validity_test,
                one_scale_values_test, medium_scale_test, lead_test, large_map_test, large_reading_test,
                lead_trials_test, variation_test, preplay_reach_test, profile_shape_test, weight_slope_test,
                common_ramp_test, neighbour_test, shuffle_test, q_shuffle_test, value_swap_test, turnover_test,
                breadth_test, activity_test, cell_count_test, footprint_test, replay_fill_test,
                replay_norm_test, link_strength_test, norm_lead_test, norm_trials_test, norm_worlds_test,
                norm_worlds_more_test, norm_screen_test, norm_policy_test, norm_policy_more_test,
                map_led_section, norm_policy_again_test, norm_decisions_test, norm_decisions_again_test,
                norm_maps_test, norm_weakest_test, norm_maps_again_test, norm_td_off_test,
                norm_td_normalized_test, norm_td_normalized_again_test, norm_td_rates_test,
                norm_td_rates_again_test, norm_td_normalized_large_test, norm_policy_td_normalized_test,
                norm_policy_td_normalized_again_test, norm_worlds_td_normalized_test,
                norm_policy_td_normalized_first_test, norm_policy_ninth_test, away_test, side_test, ahead_test,
                map_back_test, firing_cells_section,
                world_leads_test, last_commit_12h_worlds,
                first_turn_section, near_goal_section, reversals_section, reversal_decisions_section)
    return sections, drawing


AWAY_NEAR_GOAL_BELOW = 0.1  # the history-paths test: a trial this little within NEAR_GOAL_M failed away
HISTORY_PATHS_STRATEGY = "large"  # the agent its prediction is about


def history_paths_verdict(rows, strategy=HISTORY_PATHS_STRATEGY, below=AWAY_NEAR_GOAL_BELOW):
    """The history-paths test's prediction (docs/fidelity-why.md, "where e97aea1's code
    fails in Env 4"): at every seed where `strategy` timed out in some of its trials,
    most of those time-outs spend less than `below` of their steps within NEAR_GOAL_M of
    the goal. rows: fidelity_why.where_trials. (seeds, held): held None when no seed has
    a time-out."""
    outs = {}
    for variant, seed, st, _, _, timed_out, near, *_ in rows:
        if st == strategy and timed_out:
            outs.setdefault(seed, []).append(near)
    seeds = sorted(outs)
    if not seeds:
        return seeds, None
    return seeds, all(2 * sum(x < below for x in outs[s]) > len(outs[s]) for s in seeds)


def history_paths_test(results, out_dir, figures):
    """Where the code of e97aea1 fails in Env 4 (the history_paths stage, in the history
    study): each first trial's steps near the goal and on the start's side of the wall,
    its closest approach, beside the history stage's same trials; a figure of the large
    scale's slowest trial at each seed over its reward map."""
    from . import fidelity_why as why
    here = results / "history"
    path = merged_file(here, "path_efficiency", "history_paths")
    if path is None:
        return []
    world = "env4_occluded_goal"
    with load(path) as res:
        rows = why.where_trials(res, world)
        mine = res.trials
        apart = why.goal_to_wall_m(res.world_data[world])
        drawn = []
        for variant, seed in res.slices():
            m = why.trial_over_map(res, variant, world, HISTORY_PATHS_STRATEGY, HISTORY_PATHS_STRATEGY, out_dir,
                                   figures, seed=seed, pick="slowest", name=f"history_{world}_seed{seed}.png")
            if m is not None:
                drawn.append(f"![{variant} seed {seed}](fidelity/{figures[-1]})\n\n")
    seeds, held = history_paths_verdict(rows)
    check = repeat_check(mine, here, "path_efficiency", "history",
                         "These trials repeat the history stage's first trials of the same seeds and strategies")
    table = [[v, str(seed), st, str(i), str(steps), "yes" if out else "no", _pct(near), _pct(side),
              f"{closest:.1f} m", _pct(exploring)]
             for v, seed, st, i, steps, out, near, side, closest, exploring in rows]
    said = ("no seed has a time-out of the large scale, so it was not tested" if held is None else
            f"it held at every seed with one ({', '.join(map(str, seeds))})" if held else
            f"it did not hold (the seeds with a time-out: {', '.join(map(str, seeds))})")
    return ["#### Where e97aea1's code fails in Env 4\n\n",
            "From `scripts/fidelity --stage history_paths` (the history study's code; the finals' name, so the "
            f"history stage's mappings and trials; first attempts): `{HISTORY[0]['name']}`'s first Env 4 trials of "
            "the large and multiscale agents again, with their paths and the maps after goal discovery. Each "
            f"trial: its steps, the share of them within {why.NEAR_GOAL_M:g} m of the goal (the goal lies {apart:.1f} m "
            "from the wall's centre line, so these are on its side), the share on the start's side of the line "
            "through the "
            "wall, the closest it came to the goal, and the share exploring. Wall time: "
            f"{_wall_time(_times(here), 'exp1_history_paths')}.{check}\n\n",
            _table(["variant", "seed", "strategy", "trial", "steps", "timed out", f"within {why.NEAR_GOAL_M:g} m",
                    "start's side", "closest", "exploring"], table), "\n",
            "The prediction of docs/fidelity-why.md (\"where e97aea1's code fails in Env 4\"), written before the "
            f"run: at every seed where the {HISTORY_PATHS_STRATEGY} scale timed out, most of its timed-out trials "
            f"spend less than {_pct(AWAY_NEAR_GOAL_BELOW)} of their steps within {why.NEAR_GOAL_M:g} m of the goal; "
            f"{said}. The figures: at each seed, the {HISTORY_PATHS_STRATEGY} scale's slowest of these trials over "
            "its reward map after goal discovery.\n\n"] + drawn


FLAT_BELOW = 0.5  # the history-decisions test: start's-side contrast under this x the goal's side's
GOAL_SIDE_AT_LEAST = 10  # ... at the seeds with at least this many decisions on the goal's side


def history_decisions_verdict(cells, below=FLAT_BELOW, least=GOAL_SIDE_AT_LEAST):
    """The history-decisions test's prediction (docs/fidelity-why.md, "why e97aea1's large
    scale stays on the start's side"): at every seed with at least `least` decisions on the
    goal's side, the median Q contrast of the decisions on the start's side is under
    `below` x that on the goal's side. cells: fidelity_why.decisions_by_side. (seeds,
    held): held None when no seed qualifies."""
    med = lambda xs: float(np.nanmedian(xs)) if np.isfinite(xs).any() else np.nan  # noqa: E731
    seeds = sorted(seed for (_, seed), c in cells.items() if c["goal"][0] >= least)
    if not seeds:
        return seeds, None
    by_seed = {seed: c for (_, seed), c in cells.items()}
    return seeds, all(med(np.array(by_seed[s]["start"][2])) < below * med(np.array(by_seed[s]["goal"][2]))
                      for s in seeds)


def history_decisions_test(results):
    """Why e97aea1's large scale stays on the start's side of the Env 4 wall (the
    history_decisions stage): its decisions on each side of the wall's line, how many
    tripped the loop limit, and how much the best heading's Q stands out."""
    from . import fidelity_why as why
    here = results / "history"
    path = merged_file(here, "path_efficiency", "history_decisions")
    if path is None:
        return []
    with load(path) as res:
        cells = why.decisions_by_side(res, "env4_occluded_goal", HISTORY_PATHS_STRATEGY)
        mine = res.trials
    check = repeat_check(mine, here, "path_efficiency", "history_paths",
                         "These trials repeat the history-paths stage's large-scale trials")
    rows = []
    for (variant, seed), c in sorted(cells.items(), key=lambda kv: kv[0][1]):
        cols = []
        for side in ("start", "goal"):
            n, loops, contrasts, offs = c[side]
            x = np.array(contrasts, dtype=float)
            cols += [str(n), _pct(loops / n) if n else "-",
                     f"{np.nanmedian(x):.2f}" if np.isfinite(x).any() else "-",
                     f"{np.median(offs):.0f} deg" if offs else "-"]
        rows.append([variant, str(seed)] + cols)
    seeds, held = history_decisions_verdict(cells)
    said = ("no seed has enough decisions on the goal's side, so it was not tested" if held is None else
            f"it {'held' if held else 'did not hold'} (the seeds asked: {', '.join(map(str, seeds))})")
    return ["#### Why e97aea1's large scale stays on the start's side\n\n",
            "From `scripts/fidelity --stage history_decisions` (the history study's code; the finals' name, so "
            "the same mappings and trials; first attempts): the large scale's first three Env 4 trials again, "
            "each decision's Q values kept. Its decisions on each side of the line through the wall: how many, "
            "the share that tripped the loop limit (a loop escape follows), and the median Q contrast, how much "
            "the best open heading's Q stands out: (max - median) / max over the headings the obstacle mask "
            "leaves open (0: a flat profile, the heading set by small differences; 1: one heading alone), and "
            "the median angle between a drive's heading and the bearing to the goal (90 deg for headings at "
            "random; added after the run, so not part of the prediction). Wall "
            f"time: {_wall_time(_times(here), 'exp1_history_decisions')}.{check}\n\n",
            _table(["variant", "seed", "start's side: decisions", "loop trips", "Q contrast", "off the goal",
                    "goal's side: decisions", "loop trips", "Q contrast", "off the goal"], rows), "\n",
            "The prediction of docs/fidelity-why.md (\"why e97aea1's large scale stays on the start's side\"), "
            f"written before the run: at every seed with at least {GOAL_SIDE_AT_LEAST} decisions on the goal's "
            f"side, the median Q contrast on the start's side is under {FLAT_BELOW:g} x that on the goal's side; "
            f"{said}.\n\n"]


OFF_GOAL_DEG = 75.0  # the heading test: the start's-side median heading off the goal's bearing that splits


def heading_verdict(rows, split=OFF_GOAL_DEG):
    """The heading test's prediction (docs/fidelity-why.md, "the heading test"): at each
    seed where the large scale timed out in most of its trials, its start's-side drives
    head at the median more than `split` deg off the goal's bearing; at each seed where it
    timed out in none, less. rows: {seed: (trials, time-outs, that median)}. (predicted
    seeds, held): held None when no seed is predicted."""
    slow = [s for s, (n, out, _) in rows.items() if 2 * out > n]
    fast = [s for s, (n, out, _) in rows.items() if out == 0]
    seeds = sorted(slow + fast)
    if not seeds:
        return seeds, None
    return seeds, all(rows[s][2] > split for s in slow) and all(rows[s][2] < split for s in fast)


def heading_test(results):
    """The heading test (the history_decisions_more stage): at more seeds, whether the
    large scale's start's-side headings off the goal's bearing separate the mappings where
    it fails from those where it does not."""
    from . import fidelity_why as why
    here = results / "history"
    path = merged_file(here, "path_efficiency", "history_decisions_more")
    if path is None:
        return []
    with load(path) as res:
        cells = why.decisions_by_side(res, "env4_occluded_goal", HISTORY_PATHS_STRATEGY)
        t = res.trials[res.trials.attempt == 0]
    rows = {}
    for (variant, seed), c in cells.items():
        mine = t[(t.variant == variant) & (t.root_seed == seed)]
        offs = c["start"][3]
        rows[seed] = (len(mine), int(mine.timed_out.sum()), float(np.median(offs)) if offs else np.nan)
    seeds, held = heading_verdict(rows)
    table = [[str(s), f"{out} of {n}", "slow" if 2 * out > n else "fast" if out == 0 else "not predicted",
              f"{off:.0f} deg"] for s, (n, out, off) in sorted(rows.items())]
    said = ("no seed was predicted" if held is None else
            f"it {'held' if held else 'did not hold'} (the predicted seeds: {', '.join(map(str, seeds))})")
    return ["#### The heading test\n\n",
            "From `scripts/fidelity --stage history_decisions_more` (the history study's code; the finals' name): "
            f"the history-decisions test's trials at root seeds {', '.join(map(str, sorted(rows)))}, new to the "
            "study. Each seed: the large scale's time-outs in its first three Env 4 trials, and the median angle "
            "between its drives' headings on the start's side of the wall and the bearing to the goal. Wall "
            f"time: {_wall_time(_times(here), 'exp1_history_decisions_more')}.\n\n",
            _table(["seed", "timed out", "predicted", "start's side: off the goal"], table), "\n",
            "The prediction of docs/fidelity-why.md (\"the heading test\"), written before the run: at each seed "
            f"where the large scale times out in most of its three trials, the median is above {OFF_GOAL_DEG:g} deg; "
            f"at each seed where it times out in none, below; {said}.\n\n"]


READS_ABOVE = 0.5  # the map-reading test: a median rank correlation above this reads the map
ROUND_OFF_DEG = 60.0  # the map-reading test: a map whose best heading is this far off the way round
READING_SEEDS = (4, 5, 6, 7, 8, 9)  # the seeds it predicts (seeds 1-3's maps had been looked at)
READING_DISTANCES_M = (0.25, 0.5, 2.0, 3.0)  # the distances beside 1 m looked at after the run


def map_reading_verdict(rows, seeds=READING_SEEDS, above=READS_ABOVE, off=ROUND_OFF_DEG):
    """The map-reading test's prediction (docs/fidelity-why.md, "the map-reading test"): at
    each of `seeds` where trial 0 timed out, the start's-side drives' median rank
    correlation between Q and the map ahead is above `above`, and the median angle between
    the map's best heading and the way round is above `off`. rows: {seed: (trial 0 timed
    out, that median correlation, that median angle)}. (predicted seeds, (reads held,
    points-away held)): each None when no seed is predicted."""
    asked = sorted(s for s in seeds if s in rows and rows[s][0])
    if not asked:
        return asked, (None, None)
    return asked, (all(rows[s][1] > above for s in asked), all(rows[s][2] > off for s in asked))


def map_reading_test(results):
    """The map-reading test (the history_map_reading stage): whether e97aea1's large scale
    fails on the start's side of the Env 4 wall by its map or by its decisions' reading of
    it."""
    from . import fidelity_why as why
    here = results / "history"
    path = merged_file(here, "path_efficiency", "history_map_reading")
    if path is None:
        return []
    with load(path) as res:
        cells = why.map_reading(res, "env4_occluded_goal", HISTORY_PATHS_STRATEGY)
        farther = {r: why.map_reading(res, "env4_occluded_goal", HISTORY_PATHS_STRATEGY, ahead=r)
                   for r in READING_DISTANCES_M}
        t = res.trials[(res.trials.attempt == 0) & (res.trials["index"] == 0)]
        mine = res.trials
    check = "".join(repeat_check(mine, here, "path_efficiency", stage, f"These trials repeat the {what}'s")
                    for stage, what in (("history_decisions", "history-decisions stage"),
                                        ("history_decisions_more", "heading test")))
    med = _nanmedian
    fmt = lambda x, unit="": "-" if not np.isfinite(x) else (f"{x:.0f}{unit}" if unit else f"{x:.2f}")  # noqa: E731
    rows, table = {}, []
    for (variant, seed), c in sorted(cells.items(), key=lambda kv: kv[0][1]):
        mine_t = t[(t.variant == variant) & (t.root_seed == seed)]
        timed_out = bool(mine_t.timed_out.any())
        (rho, early, angles), (goal_rho, _, goal_angles) = c["start"], c["goal"]
        rows[seed] = (timed_out, med(rho), med(angles))
        said = ("yes" if timed_out else "no (trial 0 reached the goal)") if seed in READING_SEEDS else \
            "no (its maps were looked at)"
        table.append([str(seed), "yes" if timed_out else "no", said, str(len(rho)), fmt(med(rho)), fmt(med(early)),
                      fmt(med(angles), " deg"), str(len(goal_rho)), fmt(med(goal_rho)), fmt(med(goal_angles), " deg")])
    seeds, (reads, away) = map_reading_verdict(rows)
    by_distance = [[str(seed)] + [fmt(med(farther[r][key]["start"][0])) for r in READING_DISTANCES_M] +
                   [fmt(med(farther[r][key]["goal"][0])) for r in READING_DISTANCES_M]
                   for key in sorted(cells, key=lambda k: k[1]) for seed in [key[1]]]
    word = lambda h: "held" if h else "did not hold"  # noqa: E731
    said = ("no seed was predicted" if reads is None else
            f"that the decisions read the map {word(reads)}, and that the map points away from the way round "
            f"{word(away)} (the predicted seeds: {', '.join(map(str, seeds))})")
    return ["#### The map-reading test\n\n",
            "From `scripts/fidelity --stage history_map_reading` (the history study's code; the finals' name, so "
            "the history stages' mappings and trials): the large scale's first three Env 4 trials of "
            "`authors_at_e97aea1` again, with their decisions and the maps after goal discovery. For each drive "
            "of trial 0 (the trial that starts from that map), on each side of the wall's line: the median rank "
            "correlation (Spearman) between the decision's Q values and the map's values "
            f"{why.MAP_AHEAD_M:g} m ahead along the same basis headings, over the headings open to both (at "
            f"least {why.LEAST_SHARED}; 1: the Q values rank the headings as the map does, 0: unrelated); the "
            f"same over the side's first {why.FIRST_DRIVES} drives (before the trial's TD has moved the weights "
            "far from the stored map's); and the median angle between the map's best heading ahead and the way "
            "round: the goal's bearing where the straight line to it clears the wall extended by "
            f"{why.WALL_END_MARGIN_M:g} m at each end, else the bearing to the extended end with the shorter path "
            "(90 deg for headings at random). Wall "
            f"time: {_wall_time(_times(here), 'exp1_history_map_reading')}.{check}\n\n",
            _table(["seed", "trial 0 timed out", "predicted", "start's side: drives", "rank correlation",
                    f"first {why.FIRST_DRIVES}", "map's best off the way round", "goal's side: drives",
                    "rank correlation", "map's best off the way round"], table), "\n",
            "The prediction of docs/fidelity-why.md (\"the map-reading test\"), written before the run: at each "
            "predicted seed, the start's side's median rank correlation is above "
            f"{READS_ABOVE:g} and the median angle off the way round above {ROUND_OFF_DEG:g} deg; {said}.\n\n",
            "Looked at after the run, so not part of the prediction: the same median rank correlation with the "
            "map read at other distances ahead, on each side of the wall's line (trial 0's drives).\n\n",
            _table(["seed"] + [f"start's side, {r:g} m" for r in READING_DISTANCES_M] +
                   [f"goal's side, {r:g} m" for r in READING_DISTANCES_M], by_distance), "\n"]


def _nanmedian(xs):
    """The median of the finite values, NaN without any."""
    xs = np.asarray(xs, float)
    return float(np.nanmedian(xs)) if np.isfinite(xs).any() else np.nan


def _map_reading_files(results, stage):
    """(result file, network file) of a history map-reading stage, as strings (the caches'
    keys), or None before both exist."""
    here = results / "history"
    path, nets = merged_file(here, "path_efficiency", stage), here / f"exp1_{stage}_networks.h5"
    return None if path is None or not nets.exists() else (str(path), str(nets))


@functools.lru_cache(maxsize=None)
def _stored_preplay(path, nets_path, ahead=None, led=False):
    """(fidelity_why.stored_preplay, Env 4, the trials table) of the large scale for a
    map-reading stage's file and its networks (paths as strings), with the map read `ahead`
    m ahead (None: the tests' MAP_AHEAD_M), over the drives it led only if `led`, computed
    once per report: several sections read them. The cells' map sets are closed with the
    file."""
    from . import fidelity_why as why
    from .networks import load_networks
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        cells = why.stored_preplay(res, nets, "env4_occluded_goal", HISTORY_PATHS_STRATEGY,
                                   ahead=why.MAP_AHEAD_M if ahead is None else ahead, led=led)
        return cells, res.world_data["env4_occluded_goal"], res.trials


@functools.lru_cache(maxsize=None)
def _predicted_places(path, nets_path):
    """{seed: fidelity_why.predicted_places} of the large scale for a map-reading stage's
    file and its networks."""
    from . import fidelity_why as why
    from .networks import load_networks
    cells, world, _ = _stored_preplay(path, nets_path)
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        return {seed: why.predicted_places(res.map_set("env4_occluded_goal", variant=variant, root_seed=seed),
                                           nets.network("env4_occluded_goal", root_seed=seed,
                                                        variant=variant).scales[HISTORY_PATHS_STRATEGY],
                                           world, HISTORY_PATHS_STRATEGY, c["grid"])
                for (variant, seed), c in cells.items()}


THROUGH_AT_LEAST = 5  # the through-wall test: the seeds of 10-15 where the misreading cells' share is higher


def through_wall_test(results):
    """The through-wall test: where the stored preplay's predictions lie, from the
    start's-side cells that misread the map and from those that read it, at seeds 1-9
    (looked at) and 10-15 (predicted)."""
    from . import fidelity_why as why
    parts, verdict = [], None
    for stage, what in (("history_map_reading", "looked at after the trap test, not part of a prediction"),
                        ("history_map_reading_more", "the predicted seeds")):
        files = _map_reading_files(results, stage)
        if files is None:
            continue
        places = _predicted_places(*files)
        fmt = lambda x, f: "-" if not np.isfinite(x) else format(x, f)  # noqa: E731
        rows = [[str(seed)] + [x for side in ("misreads", "reads") for x in
                               (str(p[side][0]), fmt(100 * p[side][1], ".0f") + "%", fmt(p[side][2], ".1f") + " m")]
                for seed, p in sorted(places.items())]
        parts += [f"From `{stage}`'s maps and networks ({what}):\n\n",
                  _table(["seed", "misreading cells: predictions", "through the wall", "median distance",
                          "reading cells: predictions", "through the wall", "median distance"], rows), "\n"]
        if stage == "history_map_reading_more":
            higher = [s for s, p in places.items() if p["misreads"][1] > p["reads"][1]]
            verdict = (sorted(places), sorted(higher))
    if not parts:
        return []
    said = ""
    if verdict is not None:
        seeds, higher = verdict
        held = len(higher) >= THROUGH_AT_LEAST
        said = (f"The prediction of docs/fidelity-why.md (\"the through-wall test\"), written before its computation: "
                f"at {THROUGH_AT_LEAST} or more of seeds {', '.join(map(str, seeds))}, the share through the wall is "
                f"higher from the misreading cells; it is higher at {len(higher)} "
                f"({', '.join(map(str, higher)) or 'none'}), so it {'held' if held else 'did not hold'}.\n\n")
    return ["#### The through-wall test\n\n",
            "Where the stored preplay sends the large scale's prediction (the stored-preplay test's networks and "
            f"maps): from one in every {why.EVERY_NTH_CELL} open cells of the start's side (in grid order), for "
            "each basis heading whose prediction is not empty, the place predicted, the grid cell whose "
            "place-cell rates "
            "match the prediction best (cosine similarity); from the cells that misread the map (the stored-preplay "
            f"rank correlation below {why.MISREADS_BELOW:g}) and from those that read it (above "
            f"{why.READS_MAP_ABOVE:g}), the predictions, the share lying through the wall (the straight line to "
            "them crosses it) and their median distance.\n\n"] + parts + [said]


HORIZONS_M = (2.5, 4.5)  # the horizon look: the map read this far ahead too (4.5 m: the predicted places')


def horizon_section(results):
    """The stored preplay's reading of its map at the distance its predicted places lie,
    beside the tests' 1 m (looked at after the through-wall test; not a test)."""
    from . import fidelity_why as why
    rows = []
    for stage in ("history_map_reading", "history_map_reading_more"):
        files = _map_reading_files(results, stage)
        if files is None:
            continue
        near, world, _ = _stored_preplay(*files)
        far = {r: _stored_preplay(*files, r)[0] for r in HORIZONS_M}
        for key in sorted(near, key=lambda k: k[1]):
            grid = near[key]["grid"].ravel()
            ms = near[key]["map"]
            gx, gy = np.meshgrid(ms.x, ms.y)
            start = why.on_start_side(np.stack([gx.ravel(), gy.ravel()], axis=1), world)
            misreads = start & (grid < why.MISREADS_BELOW)
            fmt = lambda x: "-" if not np.isfinite(x) else f"{x:.2f}"  # noqa: E731
            rows.append([str(key[1])] +
                        [fmt(_nanmedian(c[key]["start"])) for c in [near] + [far[r] for r in HORIZONS_M]] +
                        [fmt(_nanmedian(far[r][key]["grid"].ravel()[misreads])) for r in HORIZONS_M] +
                        [fmt(_nanmedian(c[key]["drives"])) for c in [near] + [far[r] for r in HORIZONS_M]])
    if not rows:
        return []
    at = [f"{why.MAP_AHEAD_M:g} m"] + [f"{r:g} m" for r in HORIZONS_M]
    return ["#### How far ahead the preplay reads\n\n",
            "Looked at after the through-wall test, and not a test: the stored-preplay rank correlation with the "
            f"map read {', '.join(at[1:])} ahead as well as the tests' {at[0]} (the through-wall test's predicted "
            f"places lie about {HORIZONS_M[-1]:g} m ahead), over the start's side's cells, over the cells that "
            f"misread the map at {at[0]} (below {why.MISREADS_BELOW:g} there), and over the cells trial 0 drove "
            "from on the start's side (once per drive), seeds 1-15.\n\n",
            _table(["seed"] + [f"start's side, {a}" for a in at] +
                   [f"misreading at {at[0]}, read at {a}" for a in at[1:]] + [f"trial 0's drives, {a}" for a in at],
                   rows), "\n"]


STORED_BELOW = 0.5  # the stored-preplay test: a start's-side median below this does not read the map


def stored_preplay_verdict(rows, below=STORED_BELOW):
    """The stored-preplay test's prediction (docs/fidelity-why.md, "the stored-preplay
    test"): at every seed, the median rank correlation over the start's side's cells is
    below `below` and below the goal's side's. rows: {seed: (start's median, goal's
    median)}. (seeds, held): held None without seeds."""
    seeds = sorted(rows)
    if not seeds:
        return seeds, None
    return seeds, all(rows[s][0] < below and rows[s][0] < rows[s][1] for s in seeds)


def stored_preplay_test(results, out_dir=None, figures=None):
    """The stored-preplay test (the history_map_reading stage's networks): whether the
    networks after goal discovery read their own map on the start's side of the Env 4
    wall."""
    from . import fidelity_why as why
    files = _map_reading_files(results, "history_map_reading")
    if files is None:
        return []
    cells, world, _ = _stored_preplay(*files)
    here = results / "history"
    figure = ""
    if out_dir is not None:
        name = "history_env4_stored_preplay.png"
        why.stored_preplay_figure(cells, world, out_dir, figures, name)
        figure = (f"The figure: at each seed, each cell's rank correlation (blue: the stored preplay ranks the "
                  f"headings as the map does; red: against it), with trial 0's path.\n\n"
                  f"![the stored preplay's reading, seeds {min(k[1] for k in cells)}-{max(k[1] for k in cells)}]"
                  f"(fidelity/{name})\n\n")
    med = _nanmedian
    fmt = lambda x: "-" if not np.isfinite(x) else f"{x:.2f}"  # noqa: E731
    rows, table = {}, []
    for (variant, seed), c in sorted(cells.items(), key=lambda kv: kv[0][1]):
        rows[seed] = (med(c["start"]), med(c["goal"]))
        table.append([str(seed), str(int(np.isfinite(c["start"]).sum())), fmt(rows[seed][0]),
                      str(int(np.isfinite(c["goal"]).sum())), fmt(rows[seed][1]), str(len(c["drives"])),
                      fmt(med(c["drives"])), fmt(med(c["matched"])), fmt(med(c["live"])), f"{c['map_error']:.1g}"])
    seeds, held = stored_preplay_verdict(rows)
    said = "no seed was asked" if held is None else \
        f"it {'held' if held else 'did not hold'} (the seeds: {', '.join(map(str, seeds))})"
    return ["#### The stored-preplay test\n\n",
            "From the networks `scripts/fidelity --stage history_map_reading` writes (`msnav map` of the "
            "map-reading test's experiment file: the same mappings, each network as it stands after goal "
            "discovery, the goal visit and the replay) and that stage's maps: at every open cell of the map grid, "
            "the large scale's Q values as a decision computes them from the stored network and the map's "
            "place-cell rates there, against the map's values "
            f"{why.MAP_AHEAD_M:g} m ahead along the same headings (those whose metre ahead crosses no wall and "
            f"stays on the grid, at least {why.LEAST_SHARED}), by Spearman's rank correlation; the median over "
            "the cells on each side of the wall's line; the same median over the start's-side cells trial 0 "
            "drove from (once per drive), and, added after the run, over the start's-side cells as far from a "
            f"wall as those (within {why.BAND_M:g} m bands of distance from the arena's boundary or the wall's "
            "face, once per drive: what the side reads at the drives' distances from the walls); there, the "
            "median rank correlation between the stored preplay's Q "
            "values and the drive's own (over the headings open to the drive: 1, the trial decides as its "
            "stored networks would); and, as a check that the networks are the maps', the largest difference "
            "between the stored map and the stored reward weights read over its place fields. Wall "
            f"time of `msnav map`: {_wall_time(_times(here), 'exp1_history_map_reading_networks')}.\n\n",
            _table(["seed", "start's side: cells", "rank correlation", "goal's side: cells", "rank correlation",
                    "trial 0's start's-side drives", "rank correlation there", "the side at their wall distances",
                    "stored Q against the trial's", "map check"], table), "\n",
            "The prediction of docs/fidelity-why.md (\"the stored-preplay test\"), written before the run: at "
            f"every seed, the start's side's median is below {STORED_BELOW:g} and below the goal's side's; "
            f"{said}.\n\n", figure]


TRAP_MARGIN = 0.1  # the trap test: the drives' cells read the map worse than the side's by more than this
TRAP_EXCEPTIONS = 1  # the trap test: predicted seeds that may go the other way


def trap_verdict(rows, margin=TRAP_MARGIN, exceptions=TRAP_EXCEPTIONS):
    """The trap test's prediction (docs/fidelity-why.md, "the trap test"): at every seed
    where trial 0 timed out but at most `exceptions`, the median over its start's-side
    drives' cells is below the start's side's median by more than `margin`. rows: {seed:
    (trial 0 timed out, the side's median, the drives' median)}. (predicted seeds, held):
    held None when no seed is predicted."""
    seeds = sorted(s for s, (out, _, _) in rows.items() if out)
    if not seeds:
        return seeds, None
    return seeds, sum(not rows[s][1] - rows[s][2] > margin for s in seeds) <= exceptions


def trap_test(results):
    """The trap test (the history_map_reading_more stage): whether e97aea1's failing
    large scale spends its trial where its stored preplay disagrees with its map, at new
    seeds."""
    files = _map_reading_files(results, "history_map_reading_more")
    if files is None:
        return []
    cells, _, trials = _stored_preplay(*files)
    here = results / "history"
    t = trials[(trials.attempt == 0) & (trials["index"] == 0)]
    med = _nanmedian
    rows, table = {}, []
    for (variant, seed), c in sorted(cells.items(), key=lambda kv: kv[0][1]):
        out = bool(t[(t.variant == variant) & (t.root_seed == seed)].timed_out.any())
        rows[seed] = (out, med(c["start"]), med(c["drives"]))
        table.append([str(seed), "yes" if out else "no", "yes" if out else "no (trial 0 reached the goal)",
                      f"{rows[seed][1]:.2f}", str(len(c["drives"])), f"{rows[seed][2]:.2f}",
                      f"{rows[seed][1] - rows[seed][2]:.2f}", f"{med(c['matched']):.2f}", f"{c['map_error']:.1g}"])
    seeds, held = trap_verdict(rows)
    said = "no seed was predicted" if held is None else \
        f"it {'held' if held else 'did not hold'} (the predicted seeds: {', '.join(map(str, seeds))})"
    return ["#### The trap test\n\n",
            "From `scripts/fidelity --stage history_map_reading_more` (the map-reading stage, its trials, maps and "
            f"networks, at root seeds {', '.join(map(str, sorted(rows)))}, new to the study): the stored-preplay "
            "test's rank correlation, its median over the start's side's cells and over the cells trial 0 drove "
            "from there (once per drive), how far the second lies below the first, and (added after the run, not "
            "part of the prediction) the side's median at the drives' distances from the walls, as in the "
            "stored-preplay test. Wall time: "
            f"{_wall_time(_times(here), 'exp1_history_map_reading_more')}, and "
            f"{_wall_time(_times(here), 'exp1_history_map_reading_more_networks')} for `msnav map`.\n\n",
            _table(["seed", "trial 0 timed out", "predicted", "start's side", "trial 0's start's-side drives",
                    "their cells", "below the side by", "the side at their wall distances", "map check"], table), "\n",
            "The prediction of docs/fidelity-why.md (\"the trap test\"), written before the run: at every "
            f"predicted seed but at most {TRAP_EXCEPTIONS}, the drives' median lies below the side's by more than "
            f"{TRAP_MARGIN:g}; {said}.\n\n"]


PERTURBED_FLOWS = 16  # the perturbed-flow test: flows from each escape end, each with its own perturbations
BASIN_FLOWS = 4  # the escape-basin test: perturbed flows from each of trial 0's escape ends
DRIFT_DRIVES = 200  # the drift test: the first and the last this many drives on the start's side
FLOW_CACHE = ".cache"  # the static flows' cache, a folder beside each stage's files (untracked)


def content_key(paths, *texts):
    """A hex digest of the files at `paths` (their bytes) and of `texts`: the same only
    while every input is the same."""
    import hashlib
    h = hashlib.sha256()
    for p in paths:
        with open(p, "rb") as f:
            for block in iter(lambda: f.read(1 << 22), b""):
                h.update(block)
        h.update(b"\0")
    for text in texts:
        h.update(text.encode() + b"\0")
    return h.hexdigest()


def _plain(value):
    """Whether `value` is plain data (numbers, strings, None, and tuples, lists, dicts and
    arrays of them), whose repr says all of it."""
    if value is None or isinstance(value, (bool, int, float, str, np.generic)):
        return True
    if isinstance(value, np.ndarray):
        return value.dtype != object
    if isinstance(value, (tuple, list)):
        return all(_plain(v) for v in value)
    if isinstance(value, dict):
        return all(_plain(k) and _plain(v) for k, v in value.items())
    return False


def code_closure(fn, modules):
    """What `fn` computes with, within `modules`, as text: its source and that of every
    function and class of those modules it reaches by name, transitively (a cached function
    through the function it wraps), with the value of each other plain name it
    reaches there (constants; anything else by its type alone) and of each function's
    defaults. A cached result of fn is stale only when this changes, or what it reads does."""
    import inspect
    import types

    def names(obj):
        funcs = [obj] if inspect.isfunction(obj) else \
            [m for m in vars(obj).values() if inspect.isfunction(m)]
        codes, out = [f.__code__ for f in funcs], set()
        while codes:
            code = codes.pop()
            out.update(code.co_names)
            codes += [c for c in code.co_consts if isinstance(c, types.CodeType)]
        return out, [f.__defaults__ for f in funcs]

    parts, seen, todo = [], set(), [fn]
    while todo:
        obj = todo.pop(0)
        reached, defaults = names(obj)
        parts += [inspect.getsource(obj), repr(defaults) if _plain(defaults) else ""]
        for name in sorted(reached):
            for m in modules:
                if name not in vars(m) or (m.__name__, name) in seen:
                    continue
                seen.add((m.__name__, name))
                v = vars(m)[name]
                v = getattr(v, "cached", None) or getattr(v, "__wrapped__", None) or v  # a cached function's own
                if (inspect.isfunction(v) or inspect.isclass(v)) and v.__module__ == m.__name__:
                    todo.append(v)
                elif not (inspect.ismodule(v) or inspect.isfunction(v) or inspect.isclass(v)):
                    parts.append(f"{m.__name__}.{name} = {v!r}" if _plain(v) else f"{m.__name__}.{name}: {type(v)}")
    return "\n".join(parts)


def disk_cached(fn=None, *, files=2):
    """`fn(path, nets_path, *rest)` remembered on disk, in FLOW_CACHE beside `path`, keyed by
    the contents of its first `files` arguments (files: the result file and its networks,
    and any more), the other arguments, and the code it computes with in this module,
    fidelity_why and the modules that read the files (results, networks, maps:
    code_closure), so that a report rerun over unchanged files and code does not recompute
    it, while a change elsewhere in those modules leaves it kept; and in memory for the
    run. Used bare or as disk_cached(files=...)."""
    if fn is None:
        return functools.partial(disk_cached, files=files)
    import pickle
    from . import fidelity_why, maps, networks, results
    held = {}

    def seal():
        """The code fn rests on (code_closure), read once: for this module's functions as
        it is imported (_seal_cache_keys), while the source on disk is the code that runs."""
        if "code" not in held:
            held["code"] = code_closure(fn, (sys.modules[__name__], fidelity_why, results, networks, maps))
        return held["code"]

    @functools.lru_cache(maxsize=None)
    def wrapper(*args):
        key = content_key(args[:files], repr(args[files:]), seal())
        where = Path(args[0]).parent / FLOW_CACHE / f"{fn.__name__}-{key}.pkl"
        if where.exists():
            with open(where, "rb") as f:
                return pickle.load(f)
        out = fn(*args)
        where.parent.mkdir(exist_ok=True)
        part = where.with_suffix(".part")
        with open(part, "wb") as f:
            pickle.dump(out, f)
        part.replace(where)
        return out
    wrapper.cached, wrapper.seal = fn, seal
    if fn.__module__ == __name__:
        _CACHED.append(seal)
    return wrapper


_CACHED = []  # the seal of each disk_cached function of this module, for _seal_cache_keys


class _FlowTrial:
    """One trial 0 of a map-reading stage's file, with what the static flows from it need:
    its seed, row, path and dominant scales, res (the open results), its world and
    variant's params, whether it timed out or reached the goal, its strategy's scales'
    PreplayGrids over the map's settled rates (q), its median drive length (m) and the
    decisions a flow may make (the median timed-out trial's of the file: its steps over
    the variant's decision steps)."""

    def __init__(self, res, nets, world, params, key, idx, traj, dominant):
        from . import fidelity_why as why
        variant, self.seed, strategy = key
        t = res.trials
        self.res, self.world, self.idx, self.traj, self.dominant = res, world, idx, traj, dominant
        self.params = p = params[variant]
        self.timed_out, self.reached = bool(t.loc[idx, "timed_out"]), bool(t.loc[idx, "reached_goal"])
        out_of_time = t[(t.variant == variant) & t.timed_out & (t.world == FLOW_WORLD)]
        self.decisions = int(np.median(out_of_time.steps) // int(p["decision_steps"]))
        self.ms = res.map_set(FLOW_WORLD, variant=variant, root_seed=self.seed)
        networks = nets.network(FLOW_WORLD, root_seed=self.seed, variant=variant).scales
        self.q = [why.PreplayGrid(self.ms.place_rates(scale), networks[scale], float(p["reward_epsilon"]),
                                  float(p["reward_clamp"])) for scale in res.strategy_scales(variant, strategy)]
        self.lengths = why.drive_lengths(res, idx, traj)
        self.drive = why.finite_median(self.lengths)

    def decide(self):
        """The settled-rate policy here: a fidelity_why.SettledDecision."""
        from . import fidelity_why as why
        return why.SettledDecision(self.ms, self.q, self.world, self.params)

    def flows(self, points, perturb=None, explore=None):
        """fidelity_why.static_flow from `points`."""
        from . import fidelity_why as why
        return why.static_flow(self.ms, self.q, self.world, self.params, points, self.drive, self.decisions,
                               perturb=perturb, explore=explore)

    def perturbed(self, ends, keys, n, median_deg, segments=None, lengths=None):
        """n perturbed flows from each of `ends` (N x 2), in order, end i's perturbations
        those of fidelity_why.perturbations with median turn `median_deg` and drive lengths
        drawn from this trial's (or from `lengths`, m, if given), from generators seeded by
        (seed, keys[i]); given `segments`
        (exploration segment lengths, m), flows that explore where no heading is named
        (fidelity_why.explorations, with the variant's turn at a segment's end, from the
        same seeds)."""
        from . import fidelity_why as why
        lengths = self.lengths if lengths is None else lengths
        draws = [why.perturbations(n, self.decisions, median_deg, lengths, (self.seed, k)) for k in keys]
        explore = None if segments is None else tuple(np.concatenate(part) for part in zip(*(
            why.explorations(n, self.decisions, float(self.params["explore_turn_sigma_deg"]), segments,
                             (self.seed, k)) for k in keys)))
        return self.flows(np.repeat(ends, n, axis=0), perturb=tuple(np.vstack(d) for d in zip(*draws)),
                          explore=explore)


FLOW_WORLD = "env4_occluded_goal"  # the world of the static-flow tests


def _flow_trials(path, nets_path):
    """Each trial 0 of a map-reading stage's file and its networks as a _FlowTrial, in the
    file's order, the files open while the caller iterates."""
    from . import fidelity_why as why
    from .networks import load_networks
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world, params, t = res.world_data[FLOW_WORLD], why._params(res), res.trials
        for key, idx, traj, dominant, _ in why._episode_paths(res, world=FLOW_WORLD):
            if int(t.loc[idx, "index"]) == 0:
                yield _FlowTrial(res, nets, world, params, key, idx, traj, dominant)


@disk_cached
def _point_flows(path, nets_path, starts):
    """{seed: (trial 0 timed out, its drive length in m, the decisions the flows may make,
    fidelity_why.static_flow from flow_starts, or with starts "basin" from basin_points)}."""
    from . import fidelity_why as why
    out = {}
    for tr in _flow_trials(path, nets_path):
        points = why.basin_points(tr.ms, tr.world) if starts == "basin" else why.flow_starts(tr.world)
        out[tr.seed] = (tr.timed_out, tr.drive, tr.decisions, tr.flows(points))
    return out


@disk_cached
def _escape_flows(path, nets_path):
    """As _point_flows, the flows from trial 0's escape ends, each flow's tuple then ending
    with whether that escape let the agent out, where it started and where it ended
    (fidelity_why.escape_ends)."""
    from . import fidelity_why as why
    out = {}
    for tr in _flow_trials(path, nets_path):
        begun, points, lets_out = why.escape_ends(tr.res, tr.idx, tr.traj, tr.world.start)
        out[tr.seed] = (tr.timed_out, tr.drive, tr.decisions,
                        [f + (bool(o), b, e) for f, o, b, e in zip(tr.flows(points), lets_out, begun, points)])
    return out


def _crossing(tr):
    """fidelity_why.crossing_decision of a _FlowTrial (None unless it reached the goal)."""
    from . import fidelity_why as why
    return why.crossing_decision(tr.res, tr.idx, tr.traj, tr.dominant, tr.world, tr.world.start, tr.decide()) \
        if tr.reached else None


@disk_cached
def _crossing_flows(path, nets_path):
    """As _point_flows, for each trial 0 that reached the goal only, with (its
    fidelity_why.crossing_decision, None if it never left the start's side; the flows from
    its pose if the crossing was in a drive) in place of the flows; its timed-out entry
    False."""
    out = {}
    for tr in _flow_trials(path, nets_path):
        if not tr.reached:
            continue
        cross = _crossing(tr)
        points = [cross["pose"]] if cross and cross["driving"] else np.zeros((0, 2))
        out[tr.seed] = (False, tr.drive, tr.decisions, (cross, tr.flows(points)))
    return out


@disk_cached
def _perturbed_flows(path, nets_path):
    """As _crossing_flows, for each trial 0 that reached the goal and crossed on a drive,
    with (its crossing_decision, [(the escape's index, whether it is the last before the
    crossing, PERTURBED_FLOWS perturbed flows from its end)] over its escapes that ended on
    the start's side)."""
    from . import fidelity_why as why
    out = {}
    for tr in _flow_trials(path, nets_path):
        cross = _crossing(tr)
        if cross is None or not cross["driving"]:
            continue
        d = tr.res.decisions(tr.idx)
        loop_steps = d.step[d.outcome == "loop"].to_numpy()
        _, ends, _ = why.escape_ends(tr.res, tr.idx, tr.traj, tr.world.start)
        before = int(np.flatnonzero(loop_steps < cross["step"])[-1])
        kept = np.flatnonzero(why.on_start_side(ends, tr.world))
        flows = tr.perturbed(ends[kept], kept, PERTURBED_FLOWS, cross["start_deg"])
        out[tr.seed] = (False, tr.drive, tr.decisions,
                        (cross, [(int(k), int(k) == before, flows[i * PERTURBED_FLOWS:(i + 1) * PERTURBED_FLOWS])
                                 for i, k in enumerate(kept)]))
    return out


@disk_cached
def _escape_basin_flows(path, nets_path):
    """As _point_flows, with (trial 0's start_side_median, BASIN_FLOWS perturbed flows from
    each of its escape ends on the start's side, in order) in place of the flows."""
    from . import fidelity_why as why
    out = {}
    for tr in _flow_trials(path, nets_path):
        _, _, _, off, on_start = why.heading_differences(tr.res, tr.idx, tr.traj, tr.world, tr.world.start,
                                                         tr.decide())
        median = why.start_side_median(off, on_start)
        _, ends, _ = why.escape_ends(tr.res, tr.idx, tr.traj, tr.world.start)
        kept = ends[why.on_start_side(ends, tr.world)]
        flows = tr.perturbed(kept, range(len(kept)), BASIN_FLOWS, median) \
            if len(kept) and np.isfinite(median) else []
        out[tr.seed] = (tr.timed_out, tr.drive, tr.decisions, (median, flows))
    return out


@disk_cached
def _drift(path, nets_path):
    """As _point_flows, with no flows but (trial 0's drives on the start's side, the median
    heading difference over the first DRIFT_DRIVES of them, over the last: NaN with fewer
    than twice that many)."""
    from . import fidelity_why as why
    out = {}
    for tr in _flow_trials(path, nets_path):
        _, _, _, off, on_start = why.heading_differences(tr.res, tr.idx, tr.traj, tr.world, tr.world.start,
                                                         tr.decide())
        side, n = off[on_start], DRIFT_DRIVES
        halves = (why.finite_median(side[:n]), why.finite_median(side[-n:])) if len(side) >= 2 * n \
            else (np.nan, np.nan)
        out[tr.seed] = (tr.timed_out, tr.drive, tr.decisions, (len(side),) + halves)
    return out


FLOW_MODES = {"escapes": _escape_flows, "crossing": _crossing_flows, "perturbed": _perturbed_flows,
              "escape_basin": _escape_basin_flows, "drift": _drift}


def _static_flows(path, nets_path, starts="start"):
    """{root seed: (trial 0 timed out, its drive length in m, the decisions the flows may
    make, what `starts` asks)} of a map-reading stage's file and its networks, each trial
    0's strategy's scales fused: the flows from the start's ring ("start") or the basin's
    points ("basin", _point_flows), or from trial 0's escape ends ("escapes",
    _escape_flows), its crossing ("crossing", _crossing_flows), perturbed from its escape
    ends ("perturbed", "escape_basin") or its drift ("drift"): FLOW_MODES. Each mode is
    cached on its own (disk_cached)."""
    return _point_flows(path, nets_path, starts) if starts in ("start", "basin") \
        else FLOW_MODES[starts](path, nets_path)


FLOW_HELD_AT_LEAST = 10  # the static-flow test: timed-out seeds where fewer than half the flows reach the goal
FLOW_EXCEPTIONS = 1  # the last commit's static-flow test: seeds of each kind that may go the other way


def static_flow_verdict(rows, least=FLOW_HELD_AT_LEAST, exceptions=None):
    """A static-flow test's prediction (docs/fidelity-why.md): (a) at `least` or more of
    the seeds whose trial 0 timed out (or, given `exceptions`, at all of them but that
    many), fewer than half the flows reach the goal; (b) at every seed whose trial 0
    reached it (but `exceptions`), at least half do. rows: {seed: (trial 0 timed out,
    flows that reached the goal, flows)}. ((timed-out seeds, those held), (the other
    seeds, those reached), (a), (b)): (a) or (b) None without seeds to ask."""
    out = sorted(s for s, r in rows.items() if r[0])
    reached = sorted(s for s, r in rows.items() if not r[0])
    held = [s for s in out if 2 * rows[s][1] < rows[s][2]]
    led = [s for s in reached if 2 * rows[s][1] >= rows[s][2]]
    spare = exceptions or 0
    a = (len(held) >= (len(out) - exceptions if exceptions is not None else least)) if out else None
    return ((out, held), (reached, led), a, len(led) >= len(reached) - spare if reached else None)


def _part(ok, none):
    """A prediction part's verdict: "held", "did not hold", or `none` when ok is None."""
    return none if ok is None else ("held" if ok else "did not hold")


def _flow_section(title, opening, flows, exceptions=None):
    """A static-flow test's section: its table of `flows` (_static_flows) and verdict."""
    from . import fidelity_why as why
    rows, table = {}, []
    for seed, (timed_out, drive, decisions, fl) in sorted(flows.items()):
        outcomes = [f[0] for f in fl]
        goal = [f[1] for f in fl if f[0] == "goal"]
        held_flows = [f for f in fl if f[0] == "held"]
        rows[seed] = (timed_out, len(goal), len(fl))
        table.append([str(seed), "yes" if timed_out else "no", f"{drive:.3f} m", str(decisions),
                      f"{len(goal)} of {len(fl)}", str(int(np.median(goal))) if goal else "-",
                      str(outcomes.count("no valid heading")), str(len(held_flows))] +
                     ([_pct(np.median([f[2] for f in held_flows])), f"{np.median([f[4] for f in held_flows]):.1f} m",
                       f"{np.median([f[5] for f in held_flows]):.1f} m"] if held_flows else ["-"] * 3))
    (out, held), (reached, led), a, b = static_flow_verdict(rows, exceptions=exceptions)
    part = functools.partial(_part, none="no seed to ask")
    ask_a = f"{FLOW_HELD_AT_LEAST} or more of" if exceptions is None else f"all but at most {exceptions} of"
    ask_b = "each seed" if exceptions is None else f"all but at most {exceptions} of the seeds"
    return [f"#### {title}\n\n", opening,
            "Each seed: whether trial 0 timed out, the drive length, the decisions allowed, the flows that "
            "reached the goal and their median decisions, the flows that met no valid heading, those held to the "
            "limit, and of the held flows (medians; the last two columns added after the static-flow test's "
            "computation, not part of its prediction): the share of decisions on the start's side of the wall's "
            f"line, and over their last {why.FLOW_TAIL} decisions, the extent of the points reached (the larger "
            "of their x and y ranges) and the length of the path between them.\n\n",
            _table(["seed", "trial 0 timed out", "drive", "decisions allowed", "flows reaching the goal",
                    "their decisions", "no valid heading", "held", "held: start's side",
                    f"last {why.FLOW_TAIL} decisions: extent", "path"], table), "\n",
            f"The prediction of docs/fidelity-why.md (\"{title[0].lower() + title[1:]}\"), written before its "
            "computation: "
            f"(a) at {ask_a} the seeds whose trial 0 timed out, fewer than half the flows reach the goal: it is so "
            f"at {len(held)} of {len(out)} ({', '.join(map(str, held)) or 'none'}), so (a) {part(a)}; (b) at "
            f"{ask_b} whose trial 0 reached the goal, at least half do: at {len(led)} of {len(reached)} "
            f"({', '.join(map(str, led)) or 'none'}), so (b) {part(b)}.\n\n"]


def _flow_rule(limit="the median timed-out trial makes"):
    """How a static flow decides, as the sections say it, its flows allowed as many decisions
    as `limit` says."""
    from . import fidelity_why as why
    return ("followed with nothing a trial adds: no learning, no noise, no loop escapes (so no scale cooldown). "
            "At each point a decision takes each scale's stored-preplay Q values at the nearest open map cell, "
            "zeroes the headings whose obstacle sector holds a wall within the safe distance (the variant's rule, "
            "from the ranges a rangefinder would read at the point), and fuses them as the agent does (the scales "
            "below the validity threshold left out, the others normalised and weighted by their directional "
            "variation in the variant's pair order; one scale alone is the same); if that names a heading, the "
            "point moves along it by one drive's length (the median distance trial 0's drives covered); a drive "
            "that would end within the robot's radius of a wall stays put. The flows start at the start and at "
            f"{why.FLOW_RING_POINTS} points {why.FLOW_RING_M:g} m around it, and run for as many decisions as "
            f"{limit}, until they reach the goal (the variant's goal test) or meet a "
            "point where no heading is named (where the agent would explore). ")


def static_flow_test(results):
    """The static-flow test (the history map-reading stages' networks and maps): whether
    the networks e97aea1's large scale starts trial 0 from, followed alone, reach the Env 4
    goal where the trial did and are held where it timed out."""
    flows = {}
    for stage in ("history_map_reading", "history_map_reading_more"):
        files = _map_reading_files(results, stage)
        if files is not None:
            flows.update(_static_flows(*files))
    if not flows:
        return []
    opening = (f"The networks `{HISTORY[0]['name']}`'s large scale starts trial 0 from (the map-reading stages' "
               f"networks and maps, root seeds {', '.join(map(str, sorted(flows)))}), " + _flow_rule())
    return _flow_section("The static-flow test", opening, flows)


def last_commit_flow_test(results):
    """The last commit's static-flow test (the history_last_commit stage's networks and
    maps): the same for the profile's three-scale fusion."""
    files = _map_reading_files(results, "history_last_commit")
    if files is None:
        return []
    flows = _static_flows(*files)
    opening = ("The networks the last commit's multiscale agent (`authors_with_loop_detector_as_coded`) starts "
               "trial 0 from (the last commit's trap test's networks and maps, root seeds "
               f"{', '.join(map(str, sorted(flows)))}), its three scales fused, " + _flow_rule())
    return _flow_section("The last commit's static-flow test", opening, flows, exceptions=FLOW_EXCEPTIONS)


BASIN_RHO_ABOVE = 0.5  # the goal-basin test: the rank correlation of basin share and successes


def goal_basin_test(results):
    """The goal-basin test (the history map-reading stages' networks and maps): whether
    the share of the start's side from which e97aea1's stored policy reaches the goal
    ranks its mappings by how many of their trials reached it."""
    from . import fidelity_why as why
    flows = {}
    for stage in LEARNING_STAGES:
        files = _map_reading_files(results, stage)
        if files is None:
            return []
        flows.update(_static_flows(*files, "basin"))
    got = _reached_beside(results, {"learning": (LEARNING_STAGES, HISTORY_PATHS_STRATEGY),
                                    "frozen": (("history_frozen",), HISTORY_PATHS_STRATEGY)})
    if got is None:
        return []
    counts = reached_by_seed(*got[3].values())
    rows, share, reached = [], [], []
    for seed, (_, drive, decisions, fl) in sorted(flows.items()):
        goal = [f for f in fl if f[0] == "goal"]
        share.append(len(goal) / len(fl))
        reached.append(sum(c[0] for c in counts[seed]))
        rows.append([str(seed), str(len(fl)), str(len(goal)), _pct(share[-1]),
                     str(int(np.median([f[1] for f in goal]))) if goal else "-",
                     f"{reached[-1]} of {sum(c[1] for c in counts[seed])}"])
    rho = _rho(share, reached)
    held = bool(np.isfinite(rho) and rho > BASIN_RHO_ABOVE)
    return ["#### The goal-basin test\n\n",
            f"The static-flow test's flows of `{HISTORY[0]['name']}`'s large scale (the same rule and networks), "
            f"started from every {why.BASIN_EVERY}th map cell each way on the start's side of the wall's line (a "
            f"{why.BASIN_EVERY * 0.25:g} m lattice, off the walls by the robot's radius) instead of from the start. "
            "Each seed: the flows, those that reached the goal, the basin's share (the second over the first), "
            "their median decisions, and the mapping's trials that reached the goal (three learning, three "
            "frozen: the trial-learning test's).\n\n",
            _table(["seed", "flows", "reached the goal", "basin's share", "their decisions",
                    "trials that reached the goal"], rows), "\n",
            "The prediction of docs/fidelity-why.md (\"the goal-basin test\"), written before its computation: "
            f"over the mappings, the rank correlation between the basin's share and the trials that reached the "
            f"goal is above {BASIN_RHO_ABOVE:g}; it is "
            f"{'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so it {'held' if held else 'did not hold'}.\n\n"]


SAFE_BAND_M = 0.5  # the safe-distance test: a trap within this of the safe distance from a wall face
SAFE_BAND_AT_LEAST = {"e97aea1": 12, "the last commit": 7}  # ... at this many seeds of each code's flows


def _world_and_safe_distance(path):
    """(Env 4's world, the variant's d_safe) of a map-reading stage's file."""
    from . import fidelity_why as why
    with load(Path(path)) as res:
        return res.world_data["env4_occluded_goal"], {float(p["d_safe"]) for p in why._params(res).values()}.pop()


def safe_band(world, d_safe, flows):
    """{seed: (held flows, the median distance of their end points from the nearest wall
    face, the share of them within SAFE_BAND_M of the safe distance d_safe)} of
    _static_flows' {seed: (..., flows)}."""
    from . import fidelity_why as why
    out = {}
    for seed, (_, _, _, fl) in flows.items():
        ends = np.array([f[3] for f in fl if f[0] == "held"]).reshape(-1, 2)
        d = why.wall_distance(ends, world) if len(ends) else np.array([])
        out[seed] = (len(ends), float(np.median(d)) if len(d) else np.nan,
                     float(np.mean(np.abs(d - d_safe) <= SAFE_BAND_M)) if len(d) else np.nan)
    return out


def safe_distance_test(results):
    """The safe-distance test (the static-flow tests' flows): whether the traps lie where
    the obstacle mask switches, about the safe distance from a wall."""
    parts, verdicts, rows = [], [], []
    for code, stages in (("e97aea1", ("history_map_reading", "history_map_reading_more")),
                         ("the last commit", ("history_last_commit",))):
        band, timed_out = {}, {}
        for stage in stages:
            files = _map_reading_files(results, stage)
            if files is None:
                break
            flows = _static_flows(*files)
            band.update(safe_band(*_world_and_safe_distance(files[0]), flows))
            timed_out.update({seed: f[0] for seed, f in flows.items()})
        else:
            inside = [s for s, b in band.items() if b[2] > 0.5]
            verdicts.append((code, len(band), sorted(inside), len(inside) >= SAFE_BAND_AT_LEAST[code]))
            rows += [[code, str(seed), "yes" if timed_out[seed] else "no", str(n), f"{med:.2f} m", _pct(share)]
                     for seed, (n, med, share) in sorted(band.items())]
    if not rows:
        return []
    said = "; ".join(f"under {code}, at {len(inside)} of {n} seeds ({', '.join(map(str, inside)) or 'none'}; "
                     f"predicted: {SAFE_BAND_AT_LEAST[code]} or more), so it {'held' if ok else 'did not hold'}"
                     for code, n, inside, ok in verdicts)
    parts += ["#### The safe-distance test\n\n",
              "Where the static-flow tests' held flows end: at each seed, the held flows, the median distance of "
              "their end points from the nearest wall face (the arena's boundary or the obstacle wall's), and the "
              f"share of them within {SAFE_BAND_M:g} m of the safe distance (the band where the obstacle mask "
              "opens and closes a heading).\n\n",
              _table(["code", "seed", "trial 0 timed out", "held flows", "median distance from a wall",
                      "in the band"], rows), "\n",
              "The prediction of docs/fidelity-why.md (\"the safe-distance test\"), written before its computation: "
              "more than half of the held flows end in the band at 12 or more of e97aea1's seeds and 7 or more of "
              f"the last commit's: {said}.\n\n"]
    return parts


FROZEN_AT_LEAST = 5  # the trial-learning test: the frozen trials that reach the goal, of the 45


def reached_by_seed(*tables):
    """{root seed: one (trials that reached the goal, trials, their mean steps) per trials
    table}, over the seeds of any of them."""
    seeds = sorted(set().union(*(set(t.root_seed) for t in tables)))
    out = {}
    for seed in seeds:
        groups = [t[t.root_seed == seed] for t in tables]
        out[int(seed)] = tuple((int((~g.timed_out).sum()), len(g), float(g.steps.mean()) if len(g) else np.nan)
                               for g in groups)
    return out


def _history_firsts(results, stages, strategy=HISTORY_PATHS_STRATEGY):
    """The first attempts of `strategy` (e97aea1's: the large scale) in Env 4 in the history
    study's files of `stages`, one trials table; None if one of them is missing."""
    import pandas as pd
    here = results / "history"
    paths = [merged_file(here, "path_efficiency", st) for st in stages]
    if None in paths:
        return None
    tables = []
    for path in paths:
        with load(path) as res:
            t = res.trials
            tables.append(t[(t.attempt == 0) & (t.world == "env4_occluded_goal") &
                            (t.strategy == strategy)])
    return pd.concat(tables)


LEARNING_STAGES = ("history_map_reading", "history_map_reading_more")  # e97aea1's trials, learning on


def _reached_table(columns):
    """The table of trials that reached the goal, per seed and in all, one pair of columns
    (reached, mean steps) per trials table of `columns` ({title: table}); and the totals
    reached, per title."""
    counts = reached_by_seed(*columns.values())
    cell = lambda c: [f"{c[0]} of {c[1]}", "-" if not np.isfinite(c[2]) else f"{c[2]:.0f}"]  # noqa: E731
    rows = [[str(seed)] + [x for c in cs for x in cell(c)] for seed, cs in counts.items()]
    reached = {title: sum(cs[k][0] for cs in counts.values()) for k, title in enumerate(columns)}
    rows.append(["all"] + [x for title, t in columns.items() for x in cell((reached[title], len(t), t.steps.mean()))])
    head = ["seed"] + [x for title in columns for x in (f"{title}: reached the goal", "mean steps")]
    return _table(head, rows), reached


def _reached_beside(results, columns):
    """(_reached_table of `columns`, its totals, the variant of the last column, {title:
    its trials table}) for {title: (the history study's stages, strategy)}, the first
    attempts in Env 4 of each (_history_firsts); None while a stage's file is missing."""
    tables = {title: _history_firsts(results, stages, strategy) for title, (stages, strategy) in columns.items()}
    if any(t is None for t in tables.values()):
        return None
    table, reached = _reached_table(tables)
    return table, reached, next(iter(dict.fromkeys(list(tables.values())[-1].variant))), tables


def trial_learning_test(results):
    """The trial-learning test (the history_frozen stage): e97aea1's large scale in Env 4
    with its trials' learning off, beside the same trials with it on (the map-reading
    stages')."""
    got = _reached_beside(results, {"learning": (LEARNING_STAGES, HISTORY_PATHS_STRATEGY),
                                    "frozen": (("history_frozen",), HISTORY_PATHS_STRATEGY)})
    if got is None:
        return []
    table, reached, variant, tables = got
    off = tables["frozen"]
    held = reached["frozen"] >= FROZEN_AT_LEAST
    return ["#### The trial-learning test\n\n",
            f"From `scripts/fidelity --stage history_frozen` (the history study's code; the finals' name, so the "
            f"map-reading stages' mappings and trial seeds): `{variant}`, `{HISTORY[0]['name']}` with "
            "`trial_learning: frozen` (no Oja or adjacency learning within a trial), its large scale's first three "
            "Env 4 trials (first attempts), beside the same trials with the trials' learning on (the map-reading "
            "and trap tests'). Each seed: the trials that reached the goal, and the mean steps (time-outs at the "
            f"limit). Wall time: {_wall_time(_times(results / 'history'), 'exp1_history_frozen')}.\n\n",
            table, "\n",
            "The prediction of docs/fidelity-why.md (\"the trial-learning test\"), written before the run: frozen, "
            f"at least {FROZEN_AT_LEAST} of the {len(off)} trials reach the goal; {reached['frozen']} do, so it "
            f"{'held' if held else 'did not hold'}.\n\n"]


NO_ESCAPES_AT_MOST = 2  # the escape test under e97aea1: the trials that reach the goal without loop escapes, of the 45


def _reached_without(results, columns):
    """(_reached_beside's table of `columns`, the variant of its last column, that column's
    trials and those that reached the goal), the last column being the trials without loop
    escapes; None while a stage's file is missing."""
    got = _reached_beside(results, columns)
    if got is None:
        return None
    table, reached, variant, tables = got
    last = list(columns)[-1]
    return table, variant, len(tables[last]), reached[last]


def _no_escapes_said(name, trials, reached):
    """An escape test's verdict: at most NO_ESCAPES_AT_MOST of `trials` reach the goal."""
    return (f"The prediction of docs/fidelity-why.md (\"{name}\"), written before the run: at most "
            f"{NO_ESCAPES_AT_MOST} of the {trials} trials reach the goal without loop escapes; {reached} do, so it "
            f"{'held' if reached <= NO_ESCAPES_AT_MOST else 'did not hold'}.\n\n")


def no_escapes_test(results):
    """The escape test under e97aea1 (the history_no_escapes stage): the frozen variant
    without loop escapes, beside it and the learning trials."""
    got = _reached_without(results, {"learning": (LEARNING_STAGES, HISTORY_PATHS_STRATEGY),
                                     "frozen": (("history_frozen",), HISTORY_PATHS_STRATEGY),
                                     "frozen, no loop escapes": (("history_no_escapes",), HISTORY_PATHS_STRATEGY)})
    if got is None:
        return []
    table, variant, trials, n = got
    return ["#### The escape test under e97aea1\n\n",
            f"From `scripts/fidelity --stage history_no_escapes` (the same mappings and trial seeds): `{variant}`, "
            "the trial-learning test's frozen variant with `loop_limit: 100000`, so that no loop is ever counted "
            "to its limit and no loop escape runs, beside the frozen and the learning trials. Each seed as in the "
            f"trial-learning test. Wall time: {_wall_time(_times(results / 'history'), 'exp1_history_no_escapes')}."
            "\n\n", table, "\n", _no_escapes_said("the escape test under e97aea1", trials, n)]


def last_commit_escape_test(results):
    """The last commit's escape test (the history_last_commit_no_escapes stage): the last
    commit's multiscale agent in Env 4 without loop escapes or cooldowns, beside its trials
    with them (the last commit's trap test's)."""
    got = _reached_without(results, {"with loop escapes": (("history_last_commit",), "multiscale"),
                                     "without": (("history_last_commit_no_escapes",), "multiscale")})
    if got is None:
        return []
    table, variant, trials, n = got
    return ["#### The last commit's escape test\n\n",
            f"From `scripts/fidelity --stage history_last_commit_no_escapes` (the history study's code; the same "
            f"mappings and trial seeds as the last commit's trap test): `{variant}`, the last commit's profile with "
            "`loop_limit: 100000`, so that no loop is ever counted to its limit and neither a loop escape nor a "
            "scale cooldown runs, its multiscale agent's first three Env 4 trials (first attempts), beside the same "
            "trials with them. Each seed as in the trial-learning test. Wall time: "
            f"{_wall_time(_times(results / 'history'), 'exp1_history_last_commit_no_escapes')}.\n\n", table, "\n",
            _no_escapes_said("the last commit's escape test", trials, n)]


def _code_flows(results, starts, last_commit=True):
    """[(code, (result file, network file), Env 4's world, root seed, _static_flows(...,
    starts)'s entry for that seed)] over the static-flow tests' files, e97aea1's and (if
    `last_commit`) the last commit's, each file's seeds in order; None while a file is
    missing."""
    out = []
    codes = (("e97aea1", LEARNING_STAGES), ("the last commit", ("history_last_commit",)))
    for code, stages in codes[:1 + last_commit]:
        for stage in stages:
            files = _map_reading_files(results, stage)
            if files is None:
                return None
            world, _ = _world_and_safe_distance(files[0])
            out += [(code, files, world, seed, entry) for seed, entry in sorted(_static_flows(*files, starts).items())]
    return out


def _ended_off(flows, world):
    """How many of `flows` (static_flow's tuples) ended off the start's side of the wall's line."""
    from . import fidelity_why as why
    return int(np.sum(~why.on_start_side(np.array([f[3] for f in flows]).reshape(-1, 2), world)))


ESCAPES_OUT_AT_MOST = 0.5  # the escape-end test: (a) the escapes letting the agent out whose flows reach the goal
ESCAPES_CAUGHT_AT_MOST = 0.2  # ... (b) the escapes catching it again whose flows do


def escape_end_verdict(out, caught, a=ESCAPES_OUT_AT_MOST, b=ESCAPES_CAUGHT_AT_MOST):
    """The escape-end test's prediction (docs/fidelity-why.md): (a) of the escapes that
    let the agent out, at most a share `a` start a static flow reaching the goal; (b) of
    those that catch it again, at most `b`. out, caught: (flows reaching the goal,
    escapes). ((a), (b)), each None without escapes of its kind."""
    ask = lambda k, most: None if not k[1] else k[0] <= most * k[1]  # noqa: E731
    return ask(out, a), ask(caught, b)


def escape_end_test(results):
    """The escape-end test (the static-flow tests' files): whether the settled-rate policy
    leads the agent out from where its loop escapes leave it, where the agent got out."""
    from . import fidelity_why as why
    rows, totals = [], {True: [0, 0], False: [0, 0]}
    got = _code_flows(results, "escapes")
    if got is None:
        return []
    for code, files, world, seed, (timed_out, _, decisions, fl) in got:
        cells = []
        for lets_out in (True, False):
            kind = [f for f in fl if f[-3] == lets_out]
            goal = sum(f[0] == "goal" for f in kind)
            totals[lets_out][0] += goal
            totals[lets_out][1] += len(kind)
            side = why.on_start_side(np.array([f[-1] for f in kind]).reshape(-1, 2), world) if kind else []
            cells += [str(len(kind)), str(int(np.sum(~np.asarray(side, bool)))), str(goal)]
        walked = [f for f in fl if f[-3] and f[0] == "goal" and f[1] == 0]
        rows.append([code, str(seed), "no" if timed_out else "yes", str(decisions)] + cells +
                    ["yes" if walked else "-"])
    (out_goal, out_n), (caught_goal, caught_n) = totals[True], totals[False]
    a, b = escape_end_verdict((out_goal, out_n), (caught_goal, caught_n))
    part = functools.partial(_part, none="no escape to ask")
    return ["#### The escape-end test\n\n",
            "Where trial 0's loop escapes leave the agent, in the static-flow tests' files (e97aea1's large scale "
            "and the last commit's multiscale agent, the same trials, networks and maps), and where the "
            "settled-rate policy goes from there: an escape ends at the agent's next decision (its pose before "
            "that decision's first step; the trial's last pose if none followed), and a static flow starts there "
            "with the static-flow tests' rule, networks and decision budget. An escape *lets the agent out* if its "
            "trial reached the goal with no loop escape after it (so a trial has at most one), and *catches it "
            "again* otherwise. Each seed: whether trial 0 reached the goal, the flows' decision budget, and for "
            "the escapes of each kind, how many, how many ended off the start's side of the wall's line, and how "
            "many start a flow that reaches the goal; and whether the escape that let the agent out reached the "
            "goal on its own walk (its flow needed no decision).\n\n",
            _table(["code", "seed", "trial 0 reached the goal", "decisions allowed", "escapes letting it out",
                    "off the start's side", "their flows reaching the goal", "escapes catching it again",
                    "off the start's side", "their flows reaching the goal", "the walk itself reached the goal"],
                   rows), "\n",
            "The prediction of docs/fidelity-why.md (\"the escape-end test\"), written before its computation, "
            f"pooled over both codes: (a) of the escapes that let the agent out, at most "
            f"{ESCAPES_OUT_AT_MOST:.0%} start a flow that reaches the goal: {out_goal} of {out_n}, so (a) "
            f"{part(a)}; (b) of those that catch it again, at most {ESCAPES_CAUGHT_AT_MOST:.0%}: {caught_goal} of "
            f"{caught_n}, so (b) {part(b)}.\n\n"]


WALL_END_WITHIN_M = 3.0  # the wall-end test: (a) an escape ending off the start's side started this near a wall's end
WALL_END_RHO_BELOW = -0.5  # ... (b) the rank correlation of the escapes' start distance and the other trials' successes


def wall_end_verdict(off_side, distance_and_reached, within=WALL_END_WITHIN_M, below=WALL_END_RHO_BELOW):
    """The wall-end test's prediction (docs/fidelity-why.md): (a) every escape that ended
    off the start's side started within `within` m of a wall's end (off_side: their start
    distances; None without one); (b) the Spearman rank correlation over the mappings of
    (the median start distance of trial 0's escapes, the other trials that reached the
    goal), distance_and_reached's pairs, is below `below` (NaN, and not held, when either
    is constant). ((a), rho, (b))."""
    a = None if not len(off_side) else bool(np.max(off_side) <= within)
    rho = _rho(*np.array(distance_and_reached, float).reshape(-1, 2).T)
    return a, rho, bool(np.isfinite(rho) and rho < below)


def _other_five(results):
    """{root seed: ((reached, trials, mean steps) of e97aea1's learning trials 1 and 2,
    the same of its three frozen trials)}, the wall-end test's other trials of each
    mapping; None while a stage's file is missing."""
    learning = _history_firsts(results, LEARNING_STAGES)
    frozen = _history_firsts(results, ("history_frozen",))
    if learning is None or frozen is None:
        return None
    return reached_by_seed(learning[learning["index"] > 0], frozen)


def wall_end_test(results):
    """The wall-end test (the escape-end test's escapes): whether the escapes that get the
    agent off the start's side start near a wall's end, and whether mappings whose traps
    lie nearer one let their trials out more often."""
    from . import fidelity_why as why
    others = _other_five(results)
    if others is None:
        return []
    rows, off_side, pairs = [], [], []
    got = _code_flows(results, "escapes")
    if got is None:
        return []
    for code, files, world, seed, (timed_out, _, _, fl) in got:
        if not fl:
            rows.append([code, str(seed), "no" if timed_out else "yes", "0"] + ["-"] * 7)
            continue
        begun = why.wall_end_distance(np.array([f[-2] for f in fl]), world)
        gap = why.gap_distance(np.array([f[-2] for f in fl]), world)
        off = ~why.on_start_side(np.array([f[-1] for f in fl]), world)
        already = off & ~why.on_start_side(np.array([f[-2] for f in fl]), world)
        off_side += list(begun[off])
        med = float(np.median(begun))
        cell = "-"
        if code == "e97aea1":
            c = others.get(seed, ((0, 0, np.nan), (0, 0, np.nan)))
            pairs.append((med, c[0][0] + c[1][0]))
            cell = f"{c[0][0] + c[1][0]} of {c[0][1] + c[1][1]}"
        farthest = lambda d: f"{d[off].max():.1f} m" if off.any() else "-"  # noqa: E731
        rows.append([code, str(seed), "no" if timed_out else "yes", str(len(fl)), f"{med:.1f} m",
                     str(int(off.sum())), str(int(already.sum())), farthest(begun), cell,
                     f"{np.median(gap):.1f} m", farthest(gap)])
    a, rho, b = wall_end_verdict(off_side, pairs)
    far = sum(d > WALL_END_WITHIN_M for d in off_side)
    said_a = "no escape ended off the start's side" if a is None else \
        (f"{len(off_side) - far} of {len(off_side)} did, so (a) {'held' if a else 'did not hold'}")
    return ["#### The wall-end test\n\n",
            "The escape-end test's escapes, by where they started: each escape starts at its loop decision (the "
            "pose before that decision's first step), and its distance from the nearer end of the wall's centre "
            "line is measured. Each seed: whether trial 0 reached the goal, its escapes, their median start "
            "distance, those that ended off the start's side of the wall's line, how many of those had started "
            "off it already (the agent was round the wall when it looped; added after this computation, not part "
            "of its prediction), the farthest start among them, and (e97aea1) the mapping's other trials that "
            "reached the goal (learning trials 1 and 2 and the three frozen trials, the trial-learning test's); "
            "then, also added after, the two distances measured from the gaps instead (the wall's line beyond "
            "its ends, inside the arena: where the way to the other side does not cross the wall).\n\n",
            _table(["code", "seed", "trial 0 reached the goal", "escapes", "median start from a wall's end",
                    "ended off the start's side", "started off it", "farthest start of those",
                    "other trials that reached the goal",
                    "median start from the gaps", "farthest start of those off the side"], rows), "\n",
            "The prediction of docs/fidelity-why.md (\"the wall-end test\"), written after the escape-end test's "
            f"table and before this computation: (a) every escape that ended off the start's side started within "
            f"{WALL_END_WITHIN_M:g} m of a wall's end: {said_a}; (b) over e97aea1's mappings, the rank "
            f"correlation of the median start distance and the other trials that reached the goal is below "
            f"{WALL_END_RHO_BELOW:g}: it is {'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so (b) "
            f"{'held' if b else 'did not hold'}.\n\n"]


CROSSING_FLOWS_AT_MOST = 0.5  # the crossing test: (a) the crossings in a drive whose flows reach the goal


def crossing_verdict(rows, most=CROSSING_FLOWS_AT_MOST):
    """The crossing test's prediction (docs/fidelity-why.md) over the crossings in a drive,
    rows: [(its static flow reached the goal, the settled heading's difference from the
    agent's, deg (NaN if none named), the trial's start's-side median of it)]: (a) at most
    a share `most` of the flows reach the goal; (b) at more than half, the difference
    exceeds the median (an unnamed settled heading counts as exceeding it). ((a), (b),
    the flows that reached the goal, the crossings farther off): (a), (b) None without
    crossings in a drive."""
    goal = sum(r[0] for r in rows)
    farther = sum(not np.isfinite(r[1]) or r[1] > r[2] for r in rows)
    if not rows:
        return None, None, goal, farther
    return goal <= most * len(rows), 2 * farther > len(rows), goal, farther


def crossing_test(results):
    """The crossing test (the static-flow tests' files): whether the settled-rate policy
    would have made the drives on which the trials that reached the goal got round the
    wall."""
    rows, asked = [], []
    got = _code_flows(results, "crossing")
    if got is None:
        return []
    for code, files, world, seed, (_, _, _, (cross, fl)) in got:
        if cross is None:
            rows.append([code, str(seed), "-", "never left the start's side"] + ["-"] * 5)
            continue
        kind = {"loop": "a loop escape", "no valid scale": "the fallback (no valid scale)"}
        how = "a drive" if cross["driving"] else f"exploring: {kind.get(cross['after'], 'before a decision')}"
        head = [code, str(seed), str(cross["step"]), how]
        median = f"{cross['start_deg']:.0f}"
        if not cross["driving"]:
            rows.append(head + ["-", "-", "-", median, "-"])
            continue
        off = cross["off_deg"]
        asked.append((fl[0][0] == "goal", off, cross["start_deg"]))
        rows.append(head + [f"{np.degrees(cross['live']):.0f}",
                            "none named" if not np.isfinite(cross["settled"]) else
                            f"{np.degrees(cross['settled']):.0f}",
                            "-" if not np.isfinite(off) else f"{off:.0f}", median,
                            fl[0][0] + ("" if fl[0][0] != "goal" else f" ({fl[0][1]} decisions)")])
    a, b, goal, farther = crossing_verdict(asked)
    part = functools.partial(_part, none="no crossing to ask")
    return ["#### The crossing test\n\n",
            "How each trial 0 of the static-flow tests' files that reached the goal got round the wall: the "
            "crossing is the step at which its path last passed from the start's side of the wall's line to the "
            "other, on a decision's drive or while exploring (a loop escape or the fallback when no scale is "
            "valid, told apart by the last decision before it: added after the computation). At a crossing in a "
            "drive: that decision's heading (deg, counterclockwise from +x), the settled-rate heading at its pose "
            "(the static flows' rule, one decision), their difference, the median of that difference over the "
            "trial's drives on the start's side, and the outcome of a static flow started at the decision's pose "
            "with the static-flow tests' networks and budget. The settled-rate decision leaves out what a trial "
            "adds: the running rates, the trial's own learning, and under the last commit the scale its cooldown "
            "leaves out.\n\n",
            _table(["code", "seed", "crossing step", "in", "the agent's heading", "settled-rate heading",
                    "difference (deg)", "median on the start's side (deg)", "static flow from there"], rows), "\n",
            "The prediction of docs/fidelity-why.md (\"the crossing test\"), written before its computation, over "
            f"the {len(asked)} crossings in a drive: (a) at most {CROSSING_FLOWS_AT_MOST:.0%} start a static flow "
            f"that reaches the goal: {goal} do, so (a) {part(a)}; (b) at more than half, the settled-rate heading "
            f"lies farther from the agent's than the trial's median on the start's side: at {farther}, so (b) "
            f"{part(b)}.\n\n"]


PERTURBED_RATIO_AT_LEAST = 2.0  # the perturbed-flow test: (b) the escapes before a crossing against the others


def perturbed_verdict(rows, ratio=PERTURBED_RATIO_AT_LEAST):
    """The perturbed-flow test's prediction (docs/fidelity-why.md), rows: one per trial,
    ((flows from the escape before the crossing that reached the goal, its flows), (the
    same over the trial's other escapes)): (a) in every trial at least one flow from the
    escape before the crossing reaches the goal; (b) pooled, the share of those flows
    reaching the goal is at least `ratio` times the other escapes' (and above 0). ((a),
    (b), the pooled shares before and other): (a), (b) None without trials."""
    if not rows:
        return None, None, np.nan, np.nan
    before = [r[0] for r in rows]
    other = [r[1] for r in rows]
    share = lambda pairs: sum(p[0] for p in pairs) / max(sum(p[1] for p in pairs), 1)  # noqa: E731
    a = all(b[0] >= 1 for b in before)
    sb, so = share(before), share(other)
    return a, bool(sb > 0 and sb >= ratio * so), sb, so


def perturbed_flow_test(results):
    """The perturbed-flow test (the static-flow tests' files): whether a trial's own small
    differences take the static flows round the wall from where the escape before its
    crossing left it."""
    rows, asked = [], []
    got = _code_flows(results, "perturbed")
    if got is None:
        return []
    for code, files, world, seed, (_, drive, decisions, (cross, escapes)) in got:
        goal = lambda fl: sum(f[0] == "goal" for f in fl)  # noqa: E731
        before = [fl for _, b, fl in escapes if b]
        other = [f for _, b, fl in escapes if not b for f in fl]
        b_pair = (goal(before[0]), len(before[0])) if before else (0, 0)
        asked.append((b_pair, (goal(other), len(other))))
        rows.append([code, str(seed), f"{cross['start_deg']:.0f}", str(len(escapes)),
                     "yes" if before else "no (it ended off the start's side)",
                     f"{b_pair[0]} of {b_pair[1]}", f"{goal(other)} of {len(other)}",
                     _pct(goal(other) / len(other)) if other else "-",
                     str(_ended_off(before[0], world)) if before else "-", str(_ended_off(other, world))])
    if not rows:
        return []
    a, b, sb, so = perturbed_verdict(asked)
    part = functools.partial(_part, none="no trial to ask")
    return ["#### The perturbed-flow test\n\n",
            "The trial 0s of the crossing test that got round the wall on a drive. From each of their escape ends on "
            f"the start's side, {PERTURBED_FLOWS} static flows (the static-flow tests' rule, networks and budget), "
            "each perturbed by what the trial itself shows: each decision's heading turned by a normal deviate "
            "whose median size is the trial's median heading difference on the start's side (the crossing test's), "
            "and each drive's length drawn from the trial's own drives, each flow from its own seeded generator. "
            "Each trial: that median, its escape ends on the start's side, whether the escape before the crossing "
            "(the last loop decision before the crossing step) is among them, its flows that reached the goal, and "
            "the other escape ends' flows that did; then (added after the computation, not part of its "
            "prediction) the flows of each that ended off the start's side of the wall's line, in the goal or "
            "where no heading is named (where the agent would explore).\n\n",
            _table(["code", "seed", "median heading difference (deg)", "escape ends on the start's side",
                    "the escape before the crossing among them", "its flows reaching the goal",
                    "the others' flows reaching the goal", "their share", "its flows ending off the start's side",
                    "the others'"], rows), "\n",
            "The prediction of docs/fidelity-why.md (\"the perturbed-flow test\"), written before its computation: "
            "(a) in each trial, at least one flow from the escape before the crossing reaches the goal: "
            f"{part(a)}; (b) pooled, the share of those flows reaching the goal ({_pct(sb)}) is at least "
            f"{PERTURBED_RATIO_AT_LEAST:g} times the other escape ends' ({_pct(so)}): {part(b)}.\n\n"]


ESCAPE_BASIN_RHO_ABOVE = 0.5  # the escape-basin test: the rank correlation over e97aea1's mappings


def escape_basin_test(results):
    """The escape-basin test (the static-flow tests' files): whether the share of perturbed
    flows from trial 0's escape ends that get round the wall ranks e97aea1's mappings by
    their other trials' successes."""
    from . import fidelity_why as why
    others = _other_five(results)
    later = _history_firsts(results, ("history_last_commit",), "multiscale")
    got = _code_flows(results, "escape_basin")
    if others is None or later is None or got is None:
        return []
    later = later[later["index"] > 0]
    rows, pairs = [], []
    for code, files, world, seed, (timed_out, _, _, (median, fl)) in got:
        ends = np.array([f[3] for f in fl]).reshape(-1, 2)
        round_ = int(np.sum(~why.on_start_side(ends, world))) if len(fl) else 0
        share = round_ / len(fl) if fl else np.nan
        if code == "e97aea1":
            c = others.get(seed, ((0, 0, np.nan), (0, 0, np.nan)))
            n_reached, n = c[0][0] + c[1][0], c[0][1] + c[1][1]
            pairs.append((share, n_reached))
        else:
            g = later[later.root_seed == seed]
            n_reached, n = int(g.reached_goal.sum()), len(g)
        rows.append([code, str(seed), "no" if timed_out else "yes", f"{median:.0f}",
                     str(len(fl) // BASIN_FLOWS), str(len(fl)), str(round_), _pct(share),
                     str(sum(f[0] == "goal" for f in fl)), f"{n_reached} of {n}"])
    s, r = np.array(pairs, float).reshape(-1, 2).T
    ok = np.isfinite(s)
    rho = _rho(s[ok], r[ok])
    held = bool(np.isfinite(rho) and rho > ESCAPE_BASIN_RHO_ABOVE)
    return ["#### The escape-basin test\n\n",
            f"From each of trial 0's escape ends on the start's side, at every mapping of the static-flow tests' "
            f"files, {BASIN_FLOWS} static flows perturbed as in the perturbed-flow test, by the trial's own median "
            "heading difference on the start's side and its own drive lengths. A flow gets round if it ends off the "
            "start's side of the wall's line: in the goal, or where no heading is named (where the agent would "
            "explore). Each mapping: whether trial 0 reached the goal, that median (deg), its escape ends on the "
            "start's side, the flows, those that got round, their share, those that reached the goal, and the "
            "mapping's other trials that reached the goal (e97aea1: learning trials 1 and 2 and the three frozen "
            "trials, the trial-learning test's; the last commit: its trials 1 and 2).\n\n",
            _table(["code", "seed", "trial 0 reached the goal", "median heading difference (deg)",
                    "escape ends on the start's side", "flows", "got round", "their share", "reached the goal",
                    "other trials that reached the goal"], rows), "\n",
            "The prediction of docs/fidelity-why.md (\"the escape-basin test\"), written before its computation: "
            "over e97aea1's mappings, the rank correlation between the share of flows that got round and the "
            f"other trials that reached the goal is above {ESCAPE_BASIN_RHO_ABOVE:g}; it is "
            f"{'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so it {'held' if held else 'did not hold'}.\n\n"]


REPLICATION_RHO = (-0.5, 0.5)  # the wall-end replication: (a) below the first, (b) above the second
REPLICATION_NEW_FROM = 3  # its new trials: from this index on


def _rho(a, b):
    """Spearman's rank correlation of a and b, NaN when either is constant or too short."""
    from scipy.stats import spearmanr
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(spearmanr(a, b)[0]) if len(a) > 2 and np.ptp(a) > 0 and np.ptp(b) > 0 else np.nan


def wall_end_replication(results):
    """The wall-end replication (the history_frozen_more stage): whether the wall-end test's
    rank correlation holds over new trials at the same mappings, and whether the mappings'
    successes are a property of the mapping."""
    from . import fidelity_why as why
    more = _history_firsts(results, ("history_frozen_more",))
    frozen = _history_firsts(results, ("history_frozen",))
    others = _other_five(results)
    if more is None or frozen is None or others is None:
        return []
    fields = ["root_seed", "index", "steps", "timed_out"]
    old = more[more["index"] < REPLICATION_NEW_FROM].sort_values(fields[:2])[fields]
    same = old.to_numpy().tolist() == frozen.sort_values(fields[:2])[fields].to_numpy().tolist()
    new = more[more["index"] >= REPLICATION_NEW_FROM]
    rows, dist, five, fresh = [], [], [], []
    got = _code_flows(results, "escapes", last_commit=False)
    if got is None:
        return []
    for code, files, world, seed, (timed_out, _, _, fl) in got:
        med = float(np.median(why.wall_end_distance(np.array([f[-2] for f in fl]), world))) if fl else np.nan
        g = new[new.root_seed == seed]
        c = others.get(seed, ((0, 0, np.nan), (0, 0, np.nan)))
        dist.append(med)
        five.append(c[0][0] + c[1][0])
        fresh.append(int(g.reached_goal.sum()))
        rows.append([str(seed), "-" if not np.isfinite(med) else f"{med:.1f} m",
                     f"{five[-1]} of {c[0][1] + c[1][1]}", f"{fresh[-1]} of {len(g)}",
                     "-" if not (~g.timed_out).any() else f"{g[~g.timed_out].steps.mean():.0f}"])
    ok = np.isfinite(dist)
    rho_a, rho_b = _rho(np.array(dist)[ok], np.array(fresh)[ok]), _rho(five, fresh)
    a = bool(np.isfinite(rho_a) and rho_a < REPLICATION_RHO[0])
    b = bool(np.isfinite(rho_b) and rho_b > REPLICATION_RHO[1])
    said = lambda rho: "-" if not np.isfinite(rho) else f"{rho:.2f}"  # noqa: E731
    return ["#### The wall-end replication\n\n",
            "From `scripts/fidelity --stage history_frozen_more` (the history study's code; the finals' name, so "
            f"the map-reading stages' mappings and trial seeds): `{HISTORY_FROZEN[0]['name']}`'s large scale, 20 "
            f"first Env 4 trials at each mapping. Its trials 0-2 repeat the trial-learning test's frozen trials "
            f"({'step for step, with the same outcomes' if same else 'NOT step for step: the stages differ'}); "
            f"trials {REPLICATION_NEW_FROM}-19 are new. Wall time: "
            f"{_wall_time(_times(results / 'history'), 'exp1_history_frozen_more')}. Each mapping: the wall-end "
            "test's median start distance of trial 0's escapes from a wall's end, its other five trials that "
            "reached the goal, the new trials that did, and their mean steps.\n\n",
            _table(["seed", "median escape start from a wall's end", "the wall-end test's other trials reached",
                    "new trials reached", "their mean steps"], rows), "\n",
            "The prediction of docs/fidelity-why.md (\"the wall-end replication\"), written before its run: (a) "
            "the rank correlation between the median start distance and the new trials that reached the goal is "
            f"below {REPLICATION_RHO[0]:g}: it is {said(rho_a)}, so (a) {'held' if a else 'did not hold'}; (b) the "
            "rank correlation between the other five trials' counts and the new trials' is above "
            f"{REPLICATION_RHO[1]:g}: it is {said(rho_b)}, so (b) {'held' if b else 'did not hold'}.\n\n"]


DRIFT_RATIO, DRIFT_AT_LEAST = 2.0, 10  # the drift test: the last drives' median this many times the first's, at


def drift_test(results):
    """The drift test (the static-flow tests' files): whether the agent's heading drifts from
    the settled-rate one over a trial, as its own learning would make it."""
    got = _code_flows(results, "drift")
    if got is None:
        return []
    rows, grown, asked = [], [], 0
    for code, _, _, seed, (timed_out, _, _, (n, first, last)) in got:
        ratio = last / first if np.isfinite(first) and first > 0 else np.nan
        if code == "e97aea1" and timed_out:
            asked += 1
            grown += [seed] if np.isfinite(ratio) and ratio >= DRIFT_RATIO else []
        rows.append([code, str(seed), "no" if timed_out else "yes", str(n)] +
                    (["-"] * 3 if not np.isfinite(first) else [f"{first:.1f}", f"{last:.1f}", f"{ratio:.1f}"]))
    held = len(grown) >= DRIFT_AT_LEAST
    return ["#### The drift test\n\n",
            "In each trial 0 of the static-flow tests' files, the agent's drives on the start's side beside the "
            "settled-rate decision at each drive's pose (as in the crossing test): their number, and the median "
            f"heading difference (deg) over the first {DRIFT_DRIVES} and over the last {DRIFT_DRIVES} of them "
            f"(for trials with at least {2 * DRIFT_DRIVES}), and the second over the first.\n\n",
            _table(["code", "seed", "trial 0 reached the goal", "drives on the start's side",
                    f"first {DRIFT_DRIVES}: median difference", f"last {DRIFT_DRIVES}", "ratio"], rows), "\n",
            "The prediction of docs/fidelity-why.md (\"the drift test\"), written before its computation: at "
            f"{DRIFT_AT_LEAST} or more of e97aea1's timed-out trials the ratio is at least {DRIFT_RATIO:g}: it is at "
            f"{len(grown)} of {asked} ({', '.join(map(str, grown)) or 'none'}), so it "
            f"{'held' if held else 'did not hold'}.\n\n"]


def _most(flags, of):
    """Whether more than half of the `of` cases asked are flagged: the verdicts' "at most of them"."""
    return sum(flags) > of / 2


def _verdict(ok):
    """A prediction's part as the sections say it: held, did not hold, or could not be
    asked (None)."""
    return "could not be asked" if ok is None else ("held" if ok else "did not hold")


ESCAPE_RATE_RHO = 0.5  # the escape-rate test: (a) the escape rate's rank correlation with the trials out, in size below
ESCAPE_WALL_RHO = -0.5  # (b) the pooled escape starts' distance from a wall's end: its rank correlation, below


@functools.lru_cache(maxsize=None)
def _escape_rates(path):
    """({root seed: [(trials row index, trial index, steps, timed out, reached the goal,
    fidelity_why.start_side_escapes, fidelity_why.escape_before_crossing, whether the path's
    last crossing off the start's side came while exploring: None without one)] over its
    first attempts in Env 4, in trial order}, Env 4's world) of a stage's file with paths
    and decisions."""
    from . import fidelity_why as why
    out = {}
    with load(Path(path)) as res:
        world, t = res.world_data[FLOW_WORLD], res.trials
        for (_, seed, _), idx, traj, dominant, _ in why._episode_paths(res, world=FLOW_WORLD):
            k, d = why.last_crossing(traj, world, world.start), res.decisions(idx)
            out.setdefault(seed, []).append((idx, int(t.loc[idx, "index"]), int(t.loc[idx, "steps"]),
                                             bool(t.loc[idx, "timed_out"]), bool(t.loc[idx, "reached_goal"]),
                                             why.start_side_escapes(res, idx, traj, world, decisions=d),
                                             why.escape_before_crossing(res, idx, traj, world, decisions=d),
                                             None if k is None else bool(dominant[k - 1] < 0)))
    return {s: sorted(v, key=lambda e: e[1]) for s, v in out.items()}, world


def _frozen_escapes(results):
    """(the history_frozen_paths stage's merged file, as a string; _escape_rates of it: by
    root seed, and Env 4's world), or None before its run has finished."""
    path = merged_file(results / "history", "path_efficiency", "history_frozen_paths")
    return None if path is None else (str(path),) + _escape_rates(str(path))


def escape_rate_verdict(rows, rate_rho=ESCAPE_RATE_RHO, wall_rho=ESCAPE_WALL_RHO):
    """The escape-rate test's prediction (docs/fidelity-why.md): over the mappings, (a) the
    rank correlation of the escape rate (escapes begun on the start's side per decision
    made there) with the trials that reached the goal is below `rate_rho` in size; (b) that
    of the pooled escape starts' median distance from a wall's end is below `wall_rho`.
    rows: [(trials reached, escape rate, median distance)]. (rho of (a), rho of (b), (a),
    (b)); a part None when its correlation cannot be computed (a constant column)."""
    reached, rate, dist = (np.array(c, float) for c in zip(*rows)) if rows else (np.zeros(0),) * 3
    ok = np.isfinite(dist)
    rho_a, rho_b = _rho(rate, reached), _rho(dist[ok], reached[ok])
    return (rho_a, rho_b, bool(abs(rho_a) < rate_rho) if np.isfinite(rho_a) else None,
            bool(rho_b < wall_rho) if np.isfinite(rho_b) else None)


def escape_rate_test(results):
    """The escape-rate test (the history_frozen_paths stage): whether a mapping's rate of
    letting its trials round the Env 4 wall comes from how often its agent escapes a loop
    on the start's side, or from where its escapes begin."""
    from . import fidelity_why as why
    got, more = _frozen_escapes(results), _history_firsts(results, ("history_frozen_more",))
    if got is None or more is None:
        return []
    _, by_seed, world = got
    fields = ["root_seed", "index", "steps", "timed_out"]
    mine = sorted([s, e[1], e[2], e[3]] for s, es in by_seed.items() for e in es)
    same = mine == more.sort_values(fields[:2])[fields].to_numpy().tolist()
    rows, table = [], []
    for seed, es in sorted(by_seed.items()):
        made, escapes = sum(e[5][0] for e in es), sum(e[5][1] for e in es)
        starts = np.vstack([e[5][2] for e in es])
        dist = float(np.median(why.wall_end_distance(starts, world))) if len(starts) else np.nan
        reached = sum(e[4] for e in es)
        rate = escapes / made if made else np.nan
        before = [e[5][1] for e in es if e[4]]
        rows.append((reached, rate, dist))
        table.append([str(seed), f"{reached} of {len(es)}", str(made), str(escapes),
                      "-" if not np.isfinite(rate) else f"{100 * rate:.1f}",
                      "-" if not np.isfinite(dist) else f"{dist:.1f} m",
                      "-" if not escapes else f"{100 * reached / escapes:.1f}",
                      "-" if not before else f"{np.median(before):.0f}"])
    rho_a, rho_b, a, b = escape_rate_verdict(rows)
    said = lambda rho: "-" if not np.isfinite(rho) else f"{rho:.2f}"  # noqa: E731
    return ["#### The escape-rate test\n\n",
            "From `scripts/fidelity --stage history_frozen_paths` (the history study's code; the finals' name): the "
            f"wall-end replication's trials again, `{HISTORY_FROZEN[0]['name']}`'s large scale, 20 first Env 4 "
            "trials at each of 15 mappings, with their paths and decisions. They repeat `history_frozen_more`'s "
            f"trials {'step for step, with the same outcomes' if same else 'NOT step for step: the stages differ'}. "
            f"Wall time: {_wall_time(_times(results / 'history'), 'exp1_history_frozen_paths')}. Each mapping, "
            "pooled over its 20 trials: the trials that reached the goal; the decisions made on the start's side of "
            "the wall's line and the loop escapes begun there (a decision's pose: the pose before its command's "
            "first step); the escapes per 100 of those decisions; the median distance of those escapes' starts "
            "from the nearer end of the wall's centre line; and, not predicted, the trials that reached the goal "
            "per 100 of those escapes and the median number of escapes on the start's side in the trials that "
            "reached the goal.\n\n",
            _table(["seed", "reached the goal", "decisions on the start's side", "escapes begun there",
                    "escapes per 100 decisions", "median escape start from a wall's end",
                    "trials reached per 100 escapes",
                    "escapes there in a trial that reached the goal (median)"], table), "\n",
            "The prediction of docs/fidelity-why.md (\"the escape-rate test\"), written before its run: (a) the "
            "rank correlation between the escape rate and the trials that reached the goal is below "
            f"{ESCAPE_RATE_RHO:g} in size: it is {said(rho_a)}, so (a) {_verdict(a)}; (b) the rank correlation "
            "between the escapes' median start distance from a wall's end and the trials that reached the goal is "
            f"below {ESCAPE_WALL_RHO:g}: it is {said(rho_b)}, so (b) {_verdict(b)}.\n\n"]


ESCAPE_START_LEAST = 4  # the escape-start test: the mappings asked, those with at least this many trials out
ESCAPE_START_SHARE = 0.75  # its prediction: at least this share of the escapes before a crossing lie nearer


def escape_start_verdict(rows, share=ESCAPE_START_SHARE):
    """The escape-start test's prediction (docs/fidelity-why.md) for one kind of point (the
    escapes' starts, or their ends): pooled over the mappings asked, at least `share` of the
    escapes before a crossing lie nearer a wall's end than the median of their mapping's
    other escapes on the start's side. rows: [(the distances of a mapping's escapes before
    its crossings, the median distance of its other escapes)]. (those nearer, those asked,
    held: None without one asked)."""
    near = sum(int(np.sum(np.asarray(d, float) < m)) for d, m in rows)
    asked = sum(len(d) for d, _ in rows)
    return near, asked, (near >= share * asked) if asked else None


def escape_start_test(results):
    """The escape-start test (the history_frozen_paths stage): within each mapping that lets
    several trials round the Env 4 wall, whether the escape before a trial's crossing began
    (and ended) nearer a wall's end than the mapping's other escapes on the start's side."""
    from . import fidelity_why as why
    got = _frozen_escapes(results)
    if got is None:
        return []
    _, by_seed, world = got
    rows, kinds = [], ([], [])
    for seed, es in sorted(by_seed.items()):
        reached = sum(e[4] for e in es)
        if reached < ESCAPE_START_LEAST:
            continue
        before, other = [], []
        for e in es:
            starts, ends, k = e[6]
            picked = k if e[4] else None
            before += [(starts[k], ends[k])] if picked is not None else []
            other += [(s, n) for j, (s, n) in enumerate(zip(starts, ends)) if j != picked]
        crossed = int(np.sum(~why.on_start_side(np.array([b[1] for b in before]).reshape(-1, 2), world)))
        cells = [str(seed), f"{reached} of {len(es)}", str(len(before)), str(crossed), str(len(other))]
        for kind, rows_of in enumerate(kinds):
            mine = why.wall_end_distance(np.array([b[kind] for b in before]).reshape(-1, 2), world)
            theirs = float(np.median(why.wall_end_distance(np.array([o[kind] for o in other]), world))) \
                if other else np.nan
            rows_of.append((mine, theirs))
            cells += ["-" if not np.isfinite(theirs) else f"{theirs:.1f} m",
                      "-" if not len(mine) else f"{np.median(mine):.1f} m", f"{int(np.sum(mine < theirs))}"]
        rows.append(cells)
    (sn, sa, s_ok), (en, ea, e_ok) = (escape_start_verdict(k) for k in kinds)
    return ["#### The escape-start test\n\n",
            "The escape-rate test's trials (`scripts/fidelity --stage history_frozen_paths`), at each mapping where "
            f"at least {ESCAPE_START_LEAST} of its trials reached the goal. In each trial that reached it, the escape "
            "before the crossing is the last loop escape begun on the start's side at or before the step at which "
            "the path last left that side (as in the crossing test); the mapping's other escapes are all its other "
            "escapes begun on the start's side, in all its trials. Each mapping: the trials that reached the goal, "
            "those with an escape before the crossing and, not predicted, how many of those escapes ended off the "
            "start's side (their own walk crossed), the other escapes; then for the escapes' starts and for "
            "their ends (where the next decision found the agent), the other escapes' median distance from the "
            "nearer end of the wall's centre line, the escapes before the crossings' median distance, and how many "
            "of them lie nearer than the other escapes' median.\n\n",
            _table(["seed", "reached the goal", "with an escape before the crossing", "it ended off the side",
                    "other escapes",
                    "starts: the others' median", "starts: before the crossings (median)", "starts nearer",
                    "ends: the others' median", "ends: before the crossings (median)", "ends nearer"], rows), "\n",
            "The prediction of docs/fidelity-why.md (\"the escape-start test\"), written before its computation: "
            f"pooled over those mappings, at least {ESCAPE_START_SHARE:.0%} of the escapes before a crossing lie "
            f"nearer a wall's end than their mapping's other escapes' median: (a) by their starts, {sn} of {sa}, so "
            f"(a) {_verdict(s_ok)}; (b) by their ends, {en} of {ea}, so (b) {_verdict(e_ok)}.\n\n"]


LANDING_ENDS = 200  # the landing test: escape ends sampled a mapping, from all its trials' ends on the start's side
LANDING_FLOWS = 2  # perturbed flows from each
LANDING_SEED = 20261222  # the sample's generator, with the root seed
LANDING_RHO = 0.5  # (a): the rank correlation with the trials out per escape, above
LANDING_FACTOR = 2.0  # (b): the ends before the crossings get round at least this many times as often


@disk_cached(files=3)
def _landing_flows(path, nets_path, frozen_path, explore=False):
    """{root seed: (the median heading difference (deg) of the frozen trials' drives on the
    start's side from the settled-rate ones, their escape ends on the start's side, the
    LANDING_FLOWS perturbed flows from each of LANDING_ENDS of them sampled, those from each
    end of an escape before a crossing that lay on the start's side)} of a map-reading
    stage's file and its networks (each mapping's stored networks and settled rates) and the
    history_frozen_paths file (its trials at the same mappings). The flows are perturbed as
    in the perturbed-flow test, by that median and by drive lengths drawn from the frozen
    trials' drives, pooled; and if `explore`, they explore where no heading is named, by
    segments drawn from the frozen trials' own (fidelity_why.segment_lengths), pooled."""
    from . import fidelity_why as why
    out = {}
    with load(Path(frozen_path)) as fz:
        for tr in _flow_trials(path, nets_path):
            decide, offs, lengths, ends, before, segments = tr.decide(), [], [], [], [], []
            for _, idx, traj, dominant, _ in why._episode_paths(fz, world=FLOW_WORLD, seed=tr.seed):
                d = fz.decisions(idx)
                segments.append(why.segment_lengths(traj, dominant, int(tr.params["segment_steps"])))
                _, _, _, off, on_start = why.heading_differences(fz, idx, traj, tr.world, tr.world.start, decide,
                                                                 decisions=d)
                offs.append(off[on_start])
                lengths.append(why.drive_lengths(fz, idx, traj, decisions=d))
                _, e, k = why.escape_before_crossing(fz, idx, traj, tr.world, decisions=d)
                side = why.on_start_side(e, tr.world) if len(e) else np.zeros(0, bool)
                picked = k if bool(fz.trials.loc[idx, "reached_goal"]) and k is not None else None
                ends += [p for j, p in enumerate(e) if side[j] and j != picked]
                before += [e[picked]] if picked is not None and side[picked] else []
            median = why.finite_median(np.concatenate(offs)) if offs else np.nan
            ends, before = np.array(ends).reshape(-1, 2), np.array(before).reshape(-1, 2)
            g = np.random.default_rng([LANDING_SEED, tr.seed])
            sample = ends[np.sort(g.choice(len(ends), min(LANDING_ENDS, len(ends)), replace=False))]
            segments = np.concatenate(segments) if explore else None

            def flow(points, key):  # each end's generator keyed by its place: the sample's from 0, the others' after
                return tr.perturbed(points, range(key, key + len(points)), LANDING_FLOWS, median, segments,
                                    lengths=np.concatenate(lengths)) if len(points) else []
            out[tr.seed] = (median, len(ends), flow(sample, 0), flow(before, LANDING_ENDS))
    return out


@functools.lru_cache(maxsize=None)
def _first_predictions(path, other):
    """{root seed: (the largest difference between the predictions (the predicted_ columns:
    each heading's predicted place-cell rates) of trial 0's first decision in the file at
    `path` and in the file at `other`, over the largest of the latter; the same against the
    next root seed's trial 0 in `other`, cyclically: another mapping's)} over the root
    seeds both hold, Env 4's first attempts of the one strategy each has there."""
    firsts = []
    for p in (path, other):
        with load(Path(p)) as res:
            t = res.trials
            t = t[(t.world == FLOW_WORLD) & (t["index"] == 0) & (t.attempt == 0)]
            firsts.append({int(row.root_seed): res.decisions(idx).filter(like="predicted_").iloc[0].to_numpy()
                           for idx, row in t.iterrows()})
    theirs = sorted(firsts[1])
    differ = lambda v, s: float(np.max(np.abs(v - firsts[1][s])) / np.max(np.abs(firsts[1][s])))  # noqa: E731
    return {s: (differ(v, s), differ(v, theirs[(theirs.index(s) + 1) % len(theirs)]))
            for s, v in firsts[0].items() if s in firsts[1]}


def _pct1(part, whole):
    """part / whole as a percentage to a tenth ("-" for none)."""
    return "-" if not whole or not np.isfinite(part / whole) else f"{100 * part / whole:.1f}%"


def landing_verdict(rows, rho_above=LANDING_RHO, factor=LANDING_FACTOR):
    """The landing test's prediction (docs/fidelity-why.md): (a) over the mappings, the rank
    correlation between the share of flows from the sampled escape ends that get round and
    the trials out per escape is above `rho_above`; (b) pooled over the mappings with ends
    of escapes before crossings, the flows from those get round at least `factor` times as
    often as those from the same mappings' sampled ends. rows: [(round, flows from the
    sampled ends, round, flows from the ends before crossings, trials out per escape)].
    (rho, (a), the two pooled shares, (b)); (b) None without flows from such ends."""
    share = [r[0] / r[1] if r[1] else np.nan for r in rows]
    ok = np.isfinite(share)
    rho = _rho(np.array(share)[ok], np.array([r[4] for r in rows], float)[ok])
    asked = [r for r in rows if r[3]]
    got = (sum(r[2] for r in asked) / sum(r[3] for r in asked), sum(r[0] for r in asked) / sum(r[1] for r in asked)) \
        if asked else (np.nan, np.nan)
    b = bool(got[0] >= factor * got[1]) if asked else None
    return rho, bool(np.isfinite(rho) and rho > rho_above), got, b


def _landing_prediction(name, rows):
    """The landing test's prediction, as asked of its flows or of the exploring-flow test's
    (docs/fidelity-why.md, `name`), over landing_verdict's `rows`: the sentence that says
    whether each part held."""
    rho, a, (s_before, s_sampled), b = landing_verdict(rows)
    return (f"The prediction of docs/fidelity-why.md (\"{name}\"), written before its computation: (a) the rank "
            "correlation between the share of the sampled ends' flows that got round and the trials out per escape "
            f"is above {LANDING_RHO:g}: it is {'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so (a) {_verdict(a)}; "
            "(b) pooled over the mappings with ends before crossings, the flows from those get round at least "
            f"{LANDING_FACTOR:g} times as often as those from the same mappings' sample: {_pct1(s_before, 1)} against "
            f"{_pct1(s_sampled, 1)}, so (b) {_verdict(b)}.\n\n")


def _landing_rows(results, explore=False):
    """Each mapping's landing flows (_landing_flows, exploring or not) beside its trials, in
    root-seed order: [(seed, its escape-rate entries, median, escape ends on the start's
    side, sampled flows, flows from the ends before crossings, _first_predictions' entry or
    None, landing_verdict's row)], and Env 4's world; None while a file is missing."""
    got, files = _frozen_escapes(results), [_map_reading_files(results, stage) for stage in LEARNING_STAGES]
    if got is None or None in files:
        return None
    frozen, by_seed, world = got
    out = []
    for f in files:
        first = _first_predictions(frozen, f[0])
        for seed, (median, n_ends, fl, fb) in sorted(_landing_flows(*f, frozen, explore).items()):
            es = by_seed[seed]
            reached, escapes = sum(e[4] for e in es), sum(e[5][1] for e in es)
            row = (_ended_off(fl, world) if fl else 0, len(fl), _ended_off(fb, world) if fb else 0, len(fb),
                   reached / escapes if escapes else np.nan)
            out.append((seed, es, median, n_ends, fl, fb, first.get(seed), row))
    return out, world


def landing_test(results):
    """The landing test (the history_frozen_paths stage with the map-reading stages'
    networks): whether the stored policy, perturbed as the trials are, gets round from a
    mapping's escape ends as often as its trials get out."""
    from . import fidelity_why as why
    got = _landing_rows(results)
    if got is None:
        return []
    rows, table = [], []
    for seed, es, median, n_ends, fl, fb, first, r in got[0]:
        world, per = got[1], r[4]
        rows.append(r)
        exploring = sum(bool(e[7]) for e in es if e[4])
        stopped = lambda flows: sum(  # noqa: E731
            f[0] == "no valid heading" and why.on_start_side(f[3][None], world)[0] for f in flows)
        table.append([str(seed), f"{sum(e[4] for e in es)} of {len(es)}",
                      "-" if not np.isfinite(per) else f"{100 * per:.1f}",
                      f"{median:.1f}", str(n_ends), str(len(fl)), str(r[0]), _pct1(r[0], r[1]), str(stopped(fl)),
                      str(len(fb) // LANDING_FLOWS), str(len(fb)), str(r[2]), _pct1(r[2], r[3]), str(stopped(fb)),
                      str(exploring), *([_pct1(x, 1) for x in first] if first else ["-", "-"])])
    return ["#### The landing test\n\n",
            "The escape-rate test's frozen trials with each mapping's stored networks and settled rates (the "
            "map-reading stages' files, the same mappings). Each mapping: its trials that reached the goal and the "
            "trials out per 100 escapes on the start's side (the escape-rate table's); the median heading difference "
            "(deg) of its trials' drives on the start's side from the settled-rate decision there; its trials' escape "
            f"ends on the start's side (those of escapes begun there, but for those before a crossing); "
            f"{LANDING_FLOWS} static flows from each of {LANDING_ENDS} of them sampled at random, perturbed as in the "
            "perturbed-flow test by that median and by drive lengths drawn from its trials' drives, those that got "
            "round (ended off the start's side: in the goal, or where no heading is named) and their share; the same "
            "from each end of an escape before a crossing (as in the escape-start test) that lay on the start's "
            "side, and, not predicted, how many of the flows of each kind stopped on the start's side where no "
            "heading is named (where the agent explores) and how many of the trials that reached the goal last "
            "crossed the wall's line while exploring (a loop escape or the fallback when no scale is valid); and a "
            "check that these trials ran from those stored networks: the largest difference between the place-cell "
            "rates each heading's preplay predicts at trial 0's first decision here and in the map-reading file, "
            "over the largest of them there (the same mapping by construction: the variants differ only in the "
            "trials' learning, which the map-reading trials run during their first sensing steps, so the two are "
            "close, not equal), beside the same against the next seed's trial 0 there, another mapping's.\n\n",
            _table(["seed", "reached the goal", "trials out per 100 escapes", "median heading difference (deg)",
                    "escape ends on the start's side", "flows from a sample", "got round", "their share",
                    "stopped on the start's side, no heading named", "ends before crossings", "their flows",
                    "got round", "their share", "stopped so", "trials that crossed while exploring",
                    "first decision's predictions differ by", "from the next seed's mapping's"],
                   table), "\n",
            _landing_prediction("the landing test", rows)]


def exploring_flow_test(results):
    """The exploring-flow test (the landing test's flows, exploring where no heading is
    named as the agent's fallback does): whether the stored policy with its fallback gets
    round from a mapping's escape ends as often as its trials get out."""
    got, plain = _landing_rows(results, explore=True), _landing_rows(results)
    if got is None or plain is None:
        return []
    rows, table = [], []
    goal = lambda flows: sum(f[0] == "goal" for f in flows)  # noqa: E731
    for (seed, es, _, _, fl, fb, _, r), (_, _, _, _, _, _, _, p) in zip(got[0], plain[0]):
        rows.append(r)
        table.append([str(seed), f"{sum(e[4] for e in es)} of {len(es)}",
                      "-" if not np.isfinite(r[4]) else f"{100 * r[4]:.1f}", str(len(fl)), str(r[0]),
                      _pct1(r[0], r[1]), _pct1(goal(fl), len(fl)), _pct1(p[0], p[1]), str(len(fb)), str(r[2]),
                      _pct1(r[2], r[3]), _pct1(goal(fb), len(fb)), _pct1(p[2], p[3])])
    return ["#### The exploring-flow test\n\n",
            "The landing test's flows again, from the same escape ends with the same perturbations, but where no "
            "heading is named a flow explores one segment, as the agent's fallback does, instead of stopping: it "
            "moves along its heading, turned at a segment's end by the variant's exploration turn "
            "(`explore_turn_sigma_deg`), a segment length drawn from its mapping's trials' own exploration segments; "
            "a segment that would end against a wall or pass through one does not move and turns the heading at "
            "random, as the bumper does. The flows still have no loop escapes. Each mapping: its trials that "
            "reached the goal and the trials out per 100 escapes (the escape-rate table's); for the sampled ends "
            "and for the ends before crossings, the flows, those that got round (ended off the start's side) and "
            "their share, the share that reached the goal, and beside it the landing test's share that got round "
            "(not exploring).\n\n",
            _table(["seed", "reached the goal", "trials out per 100 escapes", "flows from a sample", "got round",
                    "their share", "reached the goal", "not exploring: got round", "flows from the ends before "
                    "crossings", "got round", "their share", "reached the goal", "not exploring: got round"],
                   table), "\n",
            _landing_prediction("the exploring-flow test", rows)]


ESCAPE_WALK_BINS_M = (0.0, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0, np.inf)  # the escape-walk test's bins of start distance
ESCAPE_WALK_NEAR_M, ESCAPE_WALK_FAR_M = 2.0, 4.0  # its prediction: escapes begun nearer than this against beyond that
ESCAPE_WALK_FACTOR = 10.0  # the near escapes' share ending off the start's side at least this many times the far's


def escape_walk_verdict(dist, off, near=ESCAPE_WALK_NEAR_M, far=ESCAPE_WALK_FAR_M, factor=ESCAPE_WALK_FACTOR):
    """The escape-walk test's prediction (docs/fidelity-why.md): of the escapes begun on the
    start's side, those begun within `near` m of a wall's end end off that side at least
    `factor` times as often as those begun beyond `far` m. dist: each escape's start
    distance; off: whether it ended off the side. (the near share, the far share, held:
    None without escapes on either side)."""
    dist, off = np.asarray(dist, float), np.asarray(off, bool)
    n, f = dist < near, dist > far
    if not n.any() or not f.any():
        return np.nan, np.nan, None
    a, b = off[n].mean(), off[f].mean()
    return float(a), float(b), bool(a >= factor * b)


def escape_walk_test(results):
    """The escape-walk test (the history_frozen_paths stage): how the chance that a loop
    escape's own walk takes the agent off the start's side falls with the distance of the
    trap it began in from a wall's end."""
    from . import fidelity_why as why
    got = _frozen_escapes(results)
    if got is None:
        return []
    _, by_seed, world = got
    trials = [(s, e[6]) for s, es in by_seed.items() for e in es]
    starts, ends = (np.vstack([e[part] for _, e in trials]).reshape(-1, 2) for part in (0, 1))
    seeds = np.concatenate([np.full(len(e[0]), s) for s, e in trials])
    dist = why.wall_end_distance(starts, world)
    off = ~why.on_start_side(ends, world) if len(ends) else np.zeros(0, bool)
    rows = []
    for lo, hi in zip(ESCAPE_WALK_BINS_M[:-1], ESCAPE_WALK_BINS_M[1:]):
        k = (dist >= lo) & (dist < hi)
        rows.append([f"{lo:g}-{hi:g} m" if np.isfinite(hi) else f"{lo:g} m and more", str(int(k.sum())),
                     str(int(off[k].sum())), _pct1(int(off[k].sum()), int(k.sum())), str(len(set(seeds[k])))])
    near, far, held = escape_walk_verdict(dist, off)
    return ["#### The escape-walk test\n\n",
            "The escape-rate test's trials (`scripts/fidelity --stage history_frozen_paths`), every loop escape "
            "begun on the start's side at all 15 mappings, pooled: by the distance of its start from the nearer "
            "end of the wall's centre line, the escapes, those whose own walk ended off the start's side (where "
            "the next decision found the agent), their share, and the mappings they came from.\n\n",
            _table(["start from a wall's end", "escapes", "ended off the start's side", "their share",
                    "mappings"], rows), "\n",
            "The prediction of docs/fidelity-why.md (\"the escape-walk test\"), written before its computation: the "
            f"escapes begun within {ESCAPE_WALK_NEAR_M:g} m of a wall's end end off the start's side at least "
            f"{ESCAPE_WALK_FACTOR:g} times as often as those begun beyond {ESCAPE_WALK_FAR_M:g} m: "
            f"{_pct1(near, 1)} against {_pct1(far, 1)}, so it {_verdict(held)}.\n\n"]


WHOLE_STAGES = FULL_STAGES + ("top_two",)  # the whole-mean test's main-study files (with the history and loops ones)
WHOLE_CHANCE = 1 / 20  # a varying cell's chance of a whole-number mean of 20 trials
WHOLE_SHARE = (0.02, 0.10)  # its prediction (a): the varying cells' share of whole means lies in this range
WHOLE_DRAW_FREE_AT_MOST = 0.05  # (c): the code's Env 4 small, medium and multiscale trials' draw-free share at most
WHOLE_CODE = (HISTORY[0]["name"], LOOP_DETECTOR[0]["name"])  # (c)'s variants: e97aea1's and the last commit's code
WHOLE_SHOWN = ("default", "authors_code") + WHOLE_CODE  # the variants the table shows one by one
WHOLE_KEYS = ["variant", "root_seed", "world", "strategy"]


def _whole_trials(results):
    """Experiment 1's /trials rows of every full-size file of the study (WHOLE_STAGES, the
    history stage's and the loops study's full-size one) that did not fail, each with
    `draw_free`: its exploring steps are its variant's sensing-only steps alone; None
    before any."""
    import pandas as pd
    paths = [p for s in WHOLE_STAGES for p in stage_files(results, "path_efficiency", s)]
    paths += [p for p in (merged_file(results / "history", "path_efficiency", "history"),
                          merged_file(results / "loops", "path_efficiency", "loop_detector_final")) if p]
    tables = [_draw_free_trials(path) for path in paths]
    if not tables:
        return None
    t = pd.concat(tables, ignore_index=True)
    return t.drop_duplicates(WHOLE_KEYS + ["index", "attempt"])


def _draw_free_trials(path):
    """A result file's /trials rows that did not fail, each with `draw_free`: its exploring
    steps are its variant's sensing-only steps alone. Read once per report for each
    (modification time, size) of the file, as several sections read the same files; each
    call has its own copy."""
    st = Path(path).stat()
    return _draw_free_read(str(path), (st.st_mtime_ns, st.st_size)).copy()


@functools.lru_cache(maxsize=None)
def _draw_free_read(path, stamp):
    from . import fidelity_why as why
    with load(Path(path)) as res:
        t, params = res.trials.copy(), why._params(res)
    t["draw_free"] = t.exploring_steps == t.variant.map({v: int(p["sensing_steps"]) for v, p in params.items()})
    return t[~t.failed]


def whole_cells(trials, n=paper.PATH_EFFICIENCY_TRIALS):
    """Each cell (variant, root seed, world, strategy) of `trials` (rows with draw_free),
    counted as the paper counts its means: each trial index's last attempt. {cell:
    {"complete": n indices, each last attempt reaching the goal; "identical": complete and
    all took the same steps; "whole": complete with a whole-number mean; "explored":
    complete, identical and exploring beyond the sensing-only steps; "draw_free": the
    draw-free attempts, "attempts": all of them; "free_steps": the distinct steps of its
    draw-free attempts}}."""
    out = {}
    for key, g in trials.groupby(WHOLE_KEYS):
        last = g.sort_values("attempt").groupby("index").tail(1)
        complete = len(last) == n and bool(last.reached_goal.all())
        identical = complete and last.steps.nunique() == 1
        out[key] = {"complete": complete, "identical": identical,
                    "whole": complete and int(last.steps.sum()) % n == 0,
                    "explored": identical and not bool(last.draw_free.all()),
                    "draw_free": int(g.draw_free.sum()), "attempts": len(g),
                    "free_steps": g.steps[g.draw_free].nunique()}
    return out


def whole_agreement(cells, means=paper.PATH_EFFICIENCY):
    """How each variant's cells match the paper's whole and other means, seed by seed:
    {variant: [(root seed, the paper's cells where msnav's is identical exactly where the
    paper's mean is whole, the whole ones of them, the others of them)]}, over the cells
    with a paper mean."""
    given = {(w, s): float(m).is_integer() for w, by in means.items() for s, m in by.items() if m is not None}
    out = {}
    for (v, seed, w, s), c in sorted(cells.items()):
        if (w, s) not in given:
            continue
        rows = out.setdefault(v, {})
        agree, whole, other = rows.get(seed, (0, 0, 0))
        match = c["identical"] == given[(w, s)]
        rows[seed] = (agree + match, whole + (match and given[(w, s)]), other + (match and not given[(w, s)]))
    return {v: [(seed,) + r for seed, r in sorted(rows.items())] for v, rows in out.items()}


def whole_mean_verdict(cells, share=WHOLE_SHARE, at_most=WHOLE_DRAW_FREE_AT_MOST, code=WHOLE_CODE,
                       world="env4_occluded_goal", strategies=("small", "medium", "multiscale")):
    """The whole-mean test's predictions (docs/fidelity-why.md): (a) of the complete cells
    whose trials are not identical, the share with a whole mean lies within `share`; (b)
    every complete cell whose attempts are all draw-free is identical, and every cell's
    draw-free attempts take one number of steps; (c) under each `code` variant, at every
    root seed, at most `at_most` of the attempts of `strategies` in `world` are draw-free.
    cells: whole_cells. (a's share, a's cells, a, b, c's largest share, c): a part None
    when it cannot be asked."""
    varying = [c for c in cells.values() if c["complete"] and not c["identical"]]
    a_share = np.mean([c["whole"] for c in varying]) if varying else np.nan
    a = bool(share[0] <= a_share <= share[1]) if varying else None
    b = all(c["identical"] for c in cells.values() if c["complete"] and c["draw_free"] == c["attempts"]) and \
        all(c["free_steps"] <= 1 for c in cells.values())
    by_seed = {}
    for (v, seed, w, s), c in cells.items():
        if v in code and w == world and s in strategies:
            d, n = by_seed.get((v, seed), (0, 0))
            by_seed[(v, seed)] = (d + c["draw_free"], n + c["attempts"])
    shares = [d / n for d, n in by_seed.values() if n]
    worst = max(shares) if shares else np.nan
    return a_share, len(varying), a, b, worst, bool(worst <= at_most) if shares else None


def whole_mean_test(results):
    """The whole-mean test (the study's full-size Experiment 1 files): whether the paper's
    agents explored where msnav's meet the traps, read from its whole-number means."""
    from scipy.stats import binom
    trials = _whole_trials(results)
    if trials is None:
        return []
    cells = whole_cells(trials)
    a_share, varying, a, b, worst, c = whole_mean_verdict(cells)
    paper_cells = [(w, s, m) for w, by in paper.PATH_EFFICIENCY.items() for s, m in by.items()]
    given = [m for _, _, m in paper_cells if m is not None]
    whole = sum(float(m).is_integer() for m in given)
    variants = list(dict.fromkeys(v for v, _, _, _ in cells))
    others = [v for v in variants if v not in WHOLE_SHOWN]
    shown = [v for v in WHOLE_SHOWN if v in variants]
    rows = []
    for w, s, m in paper_cells:
        row = [_short_world(w), s, "not given" if m is None else f"{m:.{0 if float(m).is_integer() else 2}f}",
               "-" if m is None else ("yes" if float(m).is_integer() else "no")]
        for group in [[v] for v in shown] + [others]:
            here = [c for (v, _, cw, cs), c in cells.items() if v in group and (cw, cs) == (w, s)]
            row.append(f"{sum(c['identical'] for c in here)} of {len(here)}")
        rows.append(row)
    tails = [(p, binom.sf(whole - 1, len(given), p)) for p in (WHOLE_CHANCE, a_share) if np.isfinite(p)]
    parts = [m for m in given if not float(m).is_integer()]
    n = paper.PATH_EFFICIENCY_TRIALS
    exact = sum(abs(m * n - round(m * n)) < 1e-6 for m in parts)  # a mean of n whole counts: a multiple of 1/n
    # the share of the paper's cells identical that its share of whole means implies, and so the
    # chance that a whole mean is an identical cell's (a varying cell's mean whole at WHOLE_CHANCE)
    prior = max(0.0, (whole / len(given) - WHOLE_CHANCE) / (1 - WHOLE_CHANCE))
    posterior = prior / (prior + (1 - prior) * WHOLE_CHANCE) if prior > 0 else 0.0
    explored = sum(c["explored"] for c in cells.values())
    identical = sum(c["identical"] for c in cells.values())
    worst_said = "-" if not np.isfinite(worst) else f"{100 * worst:.0f}%"
    agreement = [[f"`{v}`", ", ".join(str(seed) for seed, *_ in r), ", ".join(str(a) for _, a, _, _ in r),
                  ", ".join(str(w) for _, _, w, _ in r), ", ".join(str(o) for _, _, _, o in r)]
                 for v, r in whole_agreement(cells).items()]
    return ["#### The whole-mean test\n\n",
            f"Every full-size Experiment 1 file of the study (the {_and(list(WHOLE_STAGES))} stages, the history "
            "stage's and the loops study's full-size trials): a cell is a variant, root seed, world and strategy; its "
            f"counted trials are each trial's last attempt, as the paper counts successes, and it is complete when "
            f"all {paper.PATH_EFFICIENCY_TRIALS} reached the goal, identical when they all took the same steps. "
            "Beside each of the paper's means and whether it is a whole number, the identical cells of each variant "
            f"over its cells (one per root seed), and over the other {len(others)} variants' cells together "
            f"({_and([f'`{v}`' for v in others]) if others else 'none'}).\n\n",
            _table(["world", "strategy", "paper", "whole"] + [f"`{v}`" for v in shown] + ["the others"], rows),
            "\n",
            f"{whole} of the paper's {len(given)} means are whole numbers; with every cell's trials varying, "
            f"{whole} or more would have a chance of "
            + " and ".join(f"{t:.1g} at {100 * p:.1f}% each" for p, t in tails)
            + f". The other {len(parts)} are all printed to hundredths, and {exact} of them are multiples of "
            f"1/{n}, as exact means of {n} whole step counts are (were their hundredths arbitrary, all "
            f"{len(parts)} would be with a chance of {(n / 100) ** len(parts):.1g}), which fits a text that prints "
            f"its means exactly. If a varying cell's mean is whole one time in {1 / WHOLE_CHANCE:g}, {whole} whole "
            f"means in {len(given)} say that {100 * prior:.0f}% of the paper's cells were identical, and each whole "
            f"mean an identical cell's with a chance of {posterior:.2f}. In msnav's files {identical} of "
            f"{len(cells)} cells are identical, {explored} of "
            "them with trials that explored beyond the sensing-only steps.\n\n",
            f"Each variant seed by seed: of the paper's {len(given)} cells, those where msnav's cell is identical "
            f"exactly where the paper's mean is whole, and of them the {whole} whole ones (identical in msnav) and "
            f"the {len(given) - whole} others (varying in msnav). A rule that called every cell varying would "
            f"match {len(given) - whole}.\n\n",
            _table(["variant", "root seeds", "cells matched", "whole ones", "others"], agreement), "\n",
            "The predictions of docs/fidelity-why.md (\"the whole-mean test\"), written before their computation: "
            f"(a) of the {varying} complete cells whose trials are not identical, between "
            f"{100 * WHOLE_SHARE[0]:g}% and {100 * WHOLE_SHARE[1]:g}% have a whole-number mean: "
            f"{'-' if not np.isfinite(a_share) else f'{100 * a_share:.1f}%'}, so (a) {_verdict(a)}; (b) every "
            "complete cell whose trials are all draw-free (no exploring step but the sensing-only ones) is "
            f"identical, and every cell's draw-free trials take one number of steps: (b) {_verdict(b)}; (c) under "
            f"{_and([f'`{v}`' for v in WHOLE_CODE])}, at every root seed at most "
            f"{100 * WHOLE_DRAW_FREE_AT_MOST:g}% of the Env 4 small, medium and multiscale trials are draw-free: "
            f"at most {worst_said}, so (c) {_verdict(c)}.\n\n"]


MASK_IDENTICAL_AT_MOST = 1  # the mask test: (a) a variant's identical Env 4 small, medium and multiscale cells
MASK_LARGE_TIMEOUTS = (25, 55)  # (b): the large scale's Env 4 time-outs under each variant, of its trials
MASK_RATIO_ABOVE, MASK_RATIO_SEEDS = 1.1, 2  # (c): multiscale / best single above this at this many seeds or more
MASK_WHOLE = ("small", "medium", "multiscale")  # the strategies whose paper means in Env 4 are whole


def mask_rows(trials):
    """The mask test's cells from Env 4 trials (rows with draw_free, one attempt each under
    count_timeouts): {(variant, root seed, strategy): {"mean": mean steps, time-outs at the
    limit; "timeouts"; "trials"; "identical": whole_cells' verdict}} and {(variant, root
    seed): the multiscale mean over the best single scale's}."""
    cells = whole_cells(trials)
    out = {}
    for (v, seed, _w, s), g in trials.groupby(WHOLE_KEYS):
        last = g.sort_values("attempt").groupby("index").tail(1)
        out[(v, seed, s)] = {"mean": float(last.steps.mean()), "timeouts": int(last.timed_out.sum()),
                             "trials": len(last), "identical": cells[(v, seed, _w, s)]["identical"]}
    ratios = {}
    for (v, seed, s), c in out.items():
        singles = [out[(v, seed, k)]["mean"] for k in ("small", "medium", "large") if (v, seed, k) in out]
        if s == "multiscale" and singles:
            ratios[(v, seed)] = c["mean"] / min(singles)
    return out, ratios


def mask_verdict(cells, ratios, variants, identical=MASK_IDENTICAL_AT_MOST, timeouts=MASK_LARGE_TIMEOUTS,
                 above=MASK_RATIO_ABOVE, seeds=MASK_RATIO_SEEDS, whole=MASK_WHOLE):
    """The mask test's predictions (docs/fidelity-why.md) for each of `variants`: (a) at most
    `identical` of its cells of `whole` are identical; (b) its large scale's time-outs lie in
    `timeouts`; (c) its multiscale ratio is above `above` at `seeds` root seeds or more.
    {variant: ((a's count, a), (b's count, b), (c's count, c))}."""
    out = {}
    for v in variants:
        n_id = sum(c["identical"] for (cv, _, s), c in cells.items() if cv == v and s in whole)
        n_to = sum(c["timeouts"] for (cv, _, s), c in cells.items() if cv == v and s == "large")
        n_r = sum(r > above for (rv, _), r in ratios.items() if rv == v)
        out[v] = ((n_id, n_id <= identical), (n_to, timeouts[0] <= n_to <= timeouts[1]), (n_r, n_r >= seeds))
    return out


def mask_test(results):
    """The mask test (the history_mask stage): e97aea1's variant in Env 4 with 0db6241's
    1.5 m mask, and with no validity threshold too, beside the history stage's Env 4 trials
    (the same mappings and trial seeds)."""
    import pandas as pd
    history = results / "history"
    paths = [merged_file(history, "path_efficiency", s) for s in ("history", "history_mask")]
    if None in paths:
        return []
    world = "env4_occluded_goal"
    trials = pd.concat([t[t.world == world] for t in map(_draw_free_trials, paths)], ignore_index=True)
    seeds = sorted(set(trials[trials.variant.isin([v["name"] for v in HISTORY_MASK])].root_seed))
    trials = trials[trials.root_seed.isin(seeds)]
    cells, ratios = mask_rows(trials)
    variants = [HISTORY[0]["name"]] + [v["name"] for v in HISTORY_MASK]
    strategies = ["small", "medium", "large", "multiscale"]
    paper_env4 = paper.PATH_EFFICIENCY[world]
    rows = []
    for s in strategies:
        for seed in seeds:
            row = [s, str(seed)]
            for v in variants:
                c = cells.get((v, seed, s))
                row.append("-" if c is None else f"{c['mean']:.0f} ({c['timeouts']}; "
                           f"{'identical' if c['identical'] else 'varying'})")
            rows.append(row)
    ratio_rows = [[str(seed)] + [f"{ratios[(v, seed)]:.2f}" if (v, seed) in ratios else "-" for v in variants]
                  for seed in seeds]
    verdicts = mask_verdict(cells, ratios, variants[1:])
    said = "; ".join(
        f"`{v}`: (a) {a[0]} identical, so (a) {_verdict(a[1])}; (b) {b[0]} time-outs, so (b) {_verdict(b[1])}; "
        f"(c) above {MASK_RATIO_ABOVE:g} at {c[0]} of {len(seeds)} seeds, so (c) {_verdict(c[1])}"
        for v, (a, b, c) in verdicts.items())
    trials_each = int(trials.groupby(WHOLE_KEYS).index.nunique().max())
    return ["#### The mask test\n\n",
            "From `scripts/fidelity --stage history_mask` (the history study's code; the history stage's name, so "
            f"its mappings and trial seeds): e97aea1's variant `{variants[0]}` (the history stage's Env 4 trials), "
            f"`{variants[1]}` (the same with `d_safe: 1.5`, the mask of 0db6241's driver) and `{variants[2]}` (that "
            "with `validity_threshold: 0` too, 0db6241's rule: every scale fused), Env 4, every strategy, "
            f"{trials_each} trials, time-outs counted at the limit as e97aea1's code counts them. Each cell: the "
            "mean steps (time-outs at the limit), in brackets the time-outs and whether the 20 trials took the same "
            f"steps. The paper's Env 4 means: {', '.join(f'{k} {m:g}' for k, m in paper_env4.items())}. Wall time: "
            f"{_wall_time(_times(history), 'exp1_history_mask')}.\n\n",
            _table(["strategy", "root seed"] + [f"`{v}`" for v in variants], rows), "\n",
            "The multiscale agent's mean over the best single scale's, seed by seed:\n\n",
            _table(["root seed"] + [f"`{v}`" for v in variants], ratio_rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the mask test\"), written before the run, under each "
            f"variant: (a) at most {MASK_IDENTICAL_AT_MOST} of the {len(MASK_WHOLE) * len(seeds)} Env 4 "
            f"{_and(list(MASK_WHOLE))} cells identical; (b) the large scale's time-outs between "
            f"{MASK_LARGE_TIMEOUTS[0]} and {MASK_LARGE_TIMEOUTS[1]} of {trials_each * len(seeds)}; (c) the "
            f"multiscale ratio above {MASK_RATIO_ABOVE:g} at {MASK_RATIO_SEEDS} seeds or more. {said}.\n\n"]


MAPPED_MATCH_AT_MOST = 10  # the mapping-hours test: (d) the paper's cells a variant matches at most, at every seed


def mapping_hours_verdict(cells, ratios, agreement, variant, at_most=MAPPED_MATCH_AT_MOST):
    """The mapping-hours test's predictions (docs/fidelity-why.md) for `variant`: the mask
    test's three parts in Env 4 (mask_verdict over mask_rows' `cells` and `ratios`), and (d)
    at every root seed it matches at most `at_most` of the paper's cells (whole_agreement's
    rows). ((a), (b), (c), (d's largest match, d)): d None when it cannot be asked."""
    a, b, c = mask_verdict(cells, ratios, [variant])[variant]
    matched = [m for _, m, _, _ in agreement.get(variant, [])]
    return a, b, c, (max(matched) if matched else None, all(m <= at_most for m in matched) if matched else None)


def mapping_hours_test(results):
    """The mapping-hours test (the history_mapped_4h stage): e97aea1's variant mapped for
    4 h + 4 h beside the history stage's 3 h + 3 h, on the same trial seeds."""
    import pandas as pd
    history = results / "history"
    paths = [merged_file(history, "path_efficiency", s) for s in ("history", "history_mapped_4h")]
    if None in paths:
        return []
    base, longer = HISTORY[0]["name"], HISTORY_MAPPED_4H[0]["name"]
    trials = pd.concat(map(_draw_free_trials, paths), ignore_index=True)
    seeds = sorted(set(trials[trials.variant == longer].root_seed))
    trials = trials[trials.root_seed.isin(seeds) & trials.variant.isin([base, longer])]
    claims = _claims_of(history, "path_efficiency", ("history", "history_mapped_4h")).get("at_limit", {})
    claims = {v: {s: c for s, c in claims[v].items() if s in seeds} for v in (base, longer) if v in claims}
    order = [v for v in (base, longer) if v in claims]
    cells, ratios = mask_rows(trials[trials.world == "env4_occluded_goal"])
    agreement = whole_agreement(whole_cells(trials))
    a, b, c, d = mapping_hours_verdict(cells, ratios, agreement, longer)
    rows = [[f"`{v}`", ", ".join(str(seed) for seed, *_ in r), ", ".join(str(m) for _, m, _, _ in r),
             ", ".join(str(w) for _, _, w, _ in r)] for v, r in agreement.items()]
    n = len(seeds)
    return ["#### The mapping-hours test\n\n",
            "From `scripts/fidelity --stage history_mapped_4h` (the history study's code; the history stage's name, "
            f"so its trial seeds and mapping seeds): `{longer}`, e97aea1's variant with each world mapped for 4 h + "
            f"4 h (`mapping.oja_hours` and `mapping.adjacency_hours` 4), beside `{base}`, the history stage's 3 h + "
            f"3 h, at root seeds {', '.join(map(str, seeds))}, every world and strategy, 20 trials, time-outs "
            f"counted at the limit. Wall time: {_wall_time(_times(history), 'exp1_history_mapped_4h')}.\n\n",
            exp1_section(claims, order), "\n", exp1_means(claims, order), "\n",
            "Each variant seed by seed, as in the whole-mean test: of the paper's cells, those where msnav's cell is "
            "identical exactly where the paper's mean is whole, and of them the whole ones.\n\n",
            _table(["variant", "root seeds", "cells matched", "whole ones"], rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the mapping-hours test\"), written before the run: (a) at "
            f"most {MASK_IDENTICAL_AT_MOST} of the {len(MASK_WHOLE) * n} Env 4 {_and(list(MASK_WHOLE))} cells "
            f"identical: {a[0]}, so (a) {_verdict(a[1])}; (b) the large scale's Env 4 time-outs between "
            f"{MASK_LARGE_TIMEOUTS[0]} and {MASK_LARGE_TIMEOUTS[1]}: {b[0]}, so (b) {_verdict(b[1])}; (c) the "
            f"multiscale ratio in Env 4 above {MASK_RATIO_ABOVE:g} at {MASK_RATIO_SEEDS} seeds or more: at {c[0]} of "
            f"{n}, so (c) {_verdict(c[1])}; (d) at most {MAPPED_MATCH_AT_MOST} of the paper's cells matched at "
            f"every seed: at most {'-' if d[0] is None else d[0]}, so (d) {_verdict(d[1])}.\n\n"]


REPLICATION_FEWER_AT_LEAST = 4  # the mapping-hours replication: (R1) seeds with fewer large Env 4 time-outs at 4 h
REPLICATION_RATIO_AT_LEAST = 4  # (R2) seeds with the 4 h multiscale Env 4 ratio above MASK_RATIO_ABOVE
REPLICATION_IDENTICAL_AT_MOST = 3  # (R3) identical Env 4 MASK_WHOLE cells under the 4 h mapping
REPLICATION_MATCH_WITHIN = 1.0  # (R4) the two mappings' mean cells matched differ by at most this


def mapping_replication_rows(trials, short, longer):
    """{root seed: {"timeouts", "ratio", "identical", "matched": {variant: value}}} for the
    variants `short` and `longer` of `trials` (rows with draw_free, every world): the large
    scale's Env 4 time-outs, the multiscale Env 4 ratio (mask_rows), the identical Env 4
    MASK_WHOLE cells and the paper's cells matched (whole_agreement)."""
    cells, ratios = mask_rows(trials[trials.world == "env4_occluded_goal"])
    agreement = whole_agreement(whole_cells(trials))
    out = {}
    for v in (short, longer):
        for seed, matched, _, _ in agreement.get(v, []):
            out.setdefault(seed, {}).setdefault("matched", {})[v] = matched
    for (v, seed, s), c in cells.items():
        row = out.setdefault(seed, {})
        if s == "large":
            row.setdefault("timeouts", {})[v] = c["timeouts"]
        row.setdefault("identical", {}).setdefault(v, 0)
        row["identical"][v] += int(s in MASK_WHOLE and c["identical"])
    for (v, seed), r in ratios.items():
        out.setdefault(seed, {}).setdefault("ratio", {})[v] = r
    return out


def mapping_replication_verdict(rows, short, longer, fewer=REPLICATION_FEWER_AT_LEAST,
                                ratio=REPLICATION_RATIO_AT_LEAST, identical=REPLICATION_IDENTICAL_AT_MOST,
                                within=REPLICATION_MATCH_WITHIN):
    """The replication's predictions (docs/fidelity-why.md) over mapping_replication_rows:
    (R1) at `fewer` seeds or more the large scale's Env 4 time-outs are fewer under `longer`
    than under `short`; (R2) at `ratio` seeds or more `longer`'s multiscale ratio is above
    MASK_RATIO_ABOVE; (R3) at most `identical` identical cells under `longer`; (R4) the two
    mean counts of cells matched differ by at most `within`. [(its count, held)] for each."""
    get = lambda key, v, seed: rows[seed].get(key, {}).get(v)  # noqa: E731
    both = [s for s in rows if get("timeouts", short, s) is not None and get("timeouts", longer, s) is not None]
    n1 = sum(get("timeouts", longer, s) < get("timeouts", short, s) for s in both)
    n2 = sum((get("ratio", longer, s) or 0) > MASK_RATIO_ABOVE for s in rows)
    n3 = sum(get("identical", longer, s) or 0 for s in rows)
    means = [np.mean([m for s in rows if (m := get("matched", v, s)) is not None] or [np.nan]) for v in (short, longer)]
    gap = float(means[1] - means[0])
    return [(n1, n1 >= fewer), (n2, n2 >= ratio), (n3, n3 <= identical),
            (gap, bool(abs(gap) <= within) if np.isfinite(gap) else None)]


def mapping_hours_replication(results):
    """The mapping-hours replication (the history_mapped_4h_more stage): both mappings of
    e97aea1's variant at root seeds new to both."""
    history = results / "history"
    path = merged_file(history, "path_efficiency", "history_mapped_4h_more")
    if path is None:
        return []
    short, longer = HISTORY[0]["name"], HISTORY_MAPPED_4H[0]["name"]
    rows = mapping_replication_rows(_draw_free_trials(path), short, longer)
    claims = _claims_of(history, "path_efficiency", ("history_mapped_4h_more",)).get("at_limit", {})
    order = [v for v in (short, longer) if v in claims]
    fmt = lambda x: "-" if x is None else (f"{x:.2f}" if isinstance(x, float) else str(x))  # noqa: E731
    table = [[str(seed)] + [fmt(r.get(key, {}).get(v)) for key in ("timeouts", "ratio", "identical", "matched")
                            for v in (short, longer)] for seed, r in sorted(rows.items())]
    header = ["root seed"] + [f"{what}, {h}" for what in ("large t/o", "ratio", "identical", "matched")
                              for h in ("3 h", "4 h")]
    (n1, r1), (n2, r2), (n3, r3), (gap, r4) = mapping_replication_verdict(rows, short, longer)
    every = dict(rows)  # with the mapping-hours test's seeds too, for the pooled counts
    first = [merged_file(history, "path_efficiency", s) for s in ("history", "history_mapped_4h")]
    if None not in first:
        import pandas as pd
        both = pd.concat(map(_draw_free_trials, first), ignore_index=True)
        seeds = set(both[both.variant == longer].root_seed)
        every = {**mapping_replication_rows(both[both.root_seed.isin(seeds)], short, longer), **rows}
    pooled = mapping_pooled(every, short, longer)
    return ["#### The mapping-hours replication\n\n",
            "From `scripts/fidelity --stage history_mapped_4h_more` (the history study's code; the history stage's "
            f"name): `{short}` (3 h + 3 h) and `{longer}` (4 h + 4 h) at root seeds "
            f"{', '.join(map(str, sorted(rows)))}, new to both, every world and strategy, 20 trials, time-outs counted "
            f"at the limit. Wall time: {_wall_time(_times(history), 'exp1_history_mapped_4h_more')}.\n\n",
            exp1_section(claims, order), "\n", exp1_means(claims, order), "\n",
            "Seed by seed, under each mapping: the large scale's Env 4 time-outs (of 20), the multiscale agent's Env 4 "
            f"mean over the best single scale's, the identical Env 4 {_and(list(MASK_WHOLE))} cells, and the paper's "
            "cells matched as in the whole-mean test.\n\n",
            _table(header, table), "\n",
            "The predictions of docs/fidelity-why.md (\"the mapping-hours replication\"), written before the run: "
            f"(R1) fewer large-scale Env 4 time-outs under 4 h at {REPLICATION_FEWER_AT_LEAST} seeds or more: at "
            f"{n1}, so (R1) {_verdict(r1)}; (R2) the 4 h multiscale ratio above {MASK_RATIO_ABOVE:g} at "
            f"{REPLICATION_RATIO_AT_LEAST} seeds or more: at {n2}, so (R2) {_verdict(r2)}; (R3) at most "
            f"{REPLICATION_IDENTICAL_AT_MOST} identical cells under 4 h: {n3}, so (R3) {_verdict(r3)}; (R4) the mean "
            f"cells matched within {REPLICATION_MATCH_WITHIN:g} of each other: 4 h minus 3 h is {gap:+.2f}, so (R4) "
            f"{_verdict(r4)}.\n\n",
            f"Over both tests' seeds ({', '.join(map(str, sorted(every)))}): the large scale's Env 4 time-outs are "
            f"{pooled['timeouts'][0]} of {pooled['trials']} under 3 h and {pooled['timeouts'][1]} under 4 h, fewer "
            f"under 4 h at {pooled['fewer']} seeds and more at {pooled['more']}; the multiscale agent's Env 4 mean is "
            f"at most {MASK_RATIO_ABOVE:g} times the best single scale's at {pooled['passed'][0]} seeds under 3 h and "
            f"{pooled['passed'][1]} under 4 h.\n\n"]


def mapping_pooled(rows, short, longer, trials=paper.PATH_EFFICIENCY_TRIALS):
    """mapping_replication_rows pooled over their seeds: {"timeouts": (short's, longer's)
    large-scale Env 4 time-outs, "trials": the large scale's trials under each, "fewer" and
    "more": the seeds with fewer or more under `longer`, "passed": (short's, longer's) seeds
    whose multiscale Env 4 ratio is at most MASK_RATIO_ABOVE}."""
    to = [[r.get("timeouts", {}).get(v) for r in rows.values()] for v in (short, longer)]
    pairs = [(a, b) for a, b in zip(*to) if a is not None and b is not None]
    passed = tuple(sum(r.get("ratio", {}).get(v, np.inf) <= MASK_RATIO_ABOVE for r in rows.values())
                   for v in (short, longer))
    return {"timeouts": (sum(a for a, _ in pairs), sum(b for _, b in pairs)), "trials": trials * len(pairs),
            "fewer": sum(b < a for a, b in pairs), "more": sum(b > a for a, b in pairs), "passed": passed}


PROBE_FEWER_SEEDS = 6  # the mapping-length probe: (P2) seeds where 6 h's large-scale time-outs are at most 4 h's


def probe_timeouts(cells):
    """{(variant, root seed, strategy): time-outs} of mask_rows' `cells`."""
    return {k: c["timeouts"] for k, c in cells.items()}


def probe_verdict(timeouts, four, six, seeds, at_least=PROBE_FEWER_SEEDS):
    """The probe's predictions (docs/fidelity-why.md) over probe_timeouts at `seeds`, the 4 h
    variant `four` against the 6 h `six`: (P1) the large scale's pooled time-outs fewer under
    `six`; (P2) at most `four`'s at `at_least` seeds or more; (P3) the multiscale agent's
    pooled time-outs fewer under `six`. [(counts, held)]."""
    get = lambda v, s, k: timeouts.get((v, s, k), 0)  # noqa: E731
    large = [(get(four, s, "large"), get(six, s, "large")) for s in seeds]
    multi = [(get(four, s, "multiscale"), get(six, s, "multiscale")) for s in seeds]
    pooled = lambda pairs: (sum(a for a, _ in pairs), sum(b for _, b in pairs))  # noqa: E731
    n2 = sum(b <= a for a, b in large)
    return [(pooled(large), pooled(large)[1] < pooled(large)[0]), (n2, n2 >= at_least),
            (pooled(multi), pooled(multi)[1] < pooled(multi)[0])]


def mapping_length_probe(results):
    """The mapping-length probe (the history_mapped_6h stage): e97aea1's large and
    multiscale agents in Env 4 mapped 6 h + 6 h, beside the same mapped 3 h and 4 h (the
    history and mapping-hours stages) at the same seeds."""
    import pandas as pd
    history = results / "history"
    stages = ("history", "history_mapped_4h", "history_mapped_4h_more", "history_mapped_6h")
    paths = [merged_file(history, "path_efficiency", s) for s in stages]
    if None in paths:
        return []
    names = [HISTORY[0]["name"], HISTORY_MAPPED_4H[0]["name"], HISTORY_MAPPED_6H[0]["name"]]
    trials = pd.concat([_draw_free_trials(p) for p in paths], ignore_index=True)
    trials = trials.drop_duplicates(WHOLE_KEYS + ["index", "attempt"])
    cells, _ = mask_rows(trials[trials.world == "env4_occluded_goal"])
    timeouts = probe_timeouts(cells)
    seeds = sorted({s for v, s, _ in timeouts if v == names[2]})
    multi = {seed: cells[(names[2], seed, "multiscale")] for seed in seeds if (names[2], seed, "multiscale") in cells}
    rows = [[str(seed)] + [str(timeouts.get((v, seed, k), "-")) for k in ("large", "multiscale") for v in names]
            + ([f"{multi[seed]['mean']:.0f}", "yes" if multi[seed]["identical"] else "no"] if seed in multi
               else ["-", "-"])
            for seed in seeds]
    (p1c, p1), (p2c, p2), (p3c, p3) = probe_verdict(timeouts, names[1], names[2], seeds)
    return ["#### The mapping-length probe\n\n",
            "From `scripts/fidelity --stage history_mapped_6h` (the history study's code; the history stage's name): "
            f"`{names[2]}`, e97aea1's variant mapped for 6 h + 6 h, a diagnostic with no source, its large and "
            "multiscale agents in Env 4, 20 trials, beside the same trials mapped for 3 h + 3 h and 4 h + 4 h (the "
            "history and mapping-hours stages). Each seed: the trials that timed out, of 20, and the multiscale "
            "agent's mean steps under 6 h (time-outs at the limit) and whether its 20 trials took the same steps. "
            f"The paper's Env 4 multiscale mean: {paper.PATH_EFFICIENCY['env4_occluded_goal']['multiscale']:g}. Wall "
            f"time: {_wall_time(_times(history), 'exp1_history_mapped_6h')}.\n\n",
            _table(["root seed"] + [f"{k}, {h}" for k in ("large", "multiscale") for h in ("3 h", "4 h", "6 h")]
                   + ["multiscale mean, 6 h", "identical, 6 h"], rows),
            "\n",
            "The predictions of docs/fidelity-why.md (\"the mapping-length probe\"), written before the run: (P1) the "
            f"large scale's time-outs pooled over the seeds fewer under 6 h than under 4 h: {p1c[1]} against "
            f"{p1c[0]}, so (P1) {_verdict(p1)}; (P2) at most 4 h's at {PROBE_FEWER_SEEDS} seeds or more: at {p2c}, "
            f"so (P2) {_verdict(p2)}; (P3) the multiscale agent's pooled time-outs fewer under 6 h: {p3c[1]} against "
            f"{p3c[0]}, so (P3) {_verdict(p3)}.\n\n"]


LAST_PROBE_CLEAN_AT_LEAST = 3  # the last commit's probe: (Q3) seeds with no multiscale time-out under 6 h


def last_commit_probe_verdict(cells, ratios, short, longer, seeds, clean=LAST_PROBE_CLEAN_AT_LEAST):
    """The last commit's mapping-length probe's predictions (docs/fidelity-why.md) over
    mask_rows' `cells` and `ratios` at `seeds`: (Q1) the multiscale agent's pooled time-outs
    fewer under `longer` than under `short`; (Q2) the Env 4 ratio at most MASK_RATIO_ABOVE at
    more seeds under `longer`; (Q3) no multiscale time-out under `longer` at `clean` seeds or
    more. [(counts, held)]."""
    to = [sum(cells[(v, s, "multiscale")]["timeouts"] for s in seeds if (v, s, "multiscale") in cells)
          for v in (short, longer)]
    passed = [sum(ratios.get((v, s), np.inf) <= MASK_RATIO_ABOVE for s in seeds) for v in (short, longer)]
    n3 = sum((longer, s, "multiscale") in cells and cells[(longer, s, "multiscale")]["timeouts"] == 0 for s in seeds)
    return [(tuple(to), to[1] < to[0]), (tuple(passed), passed[1] > passed[0]), (n3, n3 >= clean)]


def last_commit_mapping_probe(results):
    """The last commit's mapping-length probe (the history_last_commit_6h stage): the last
    commit's profile in Env 4 mapped 3 h + 3 h and 6 h + 6 h, first attempts."""
    history = results / "history"
    path = merged_file(history, "path_efficiency", "history_last_commit_6h")
    if path is None:
        return []
    short, longer = (v["name"] for v in LAST_COMMIT_MAPPINGS)
    trials = _draw_free_trials(path)
    trials = trials[trials.attempt == 0]
    cells, ratios = mask_rows(trials)
    seeds = sorted({s for _, s, _ in cells})
    fmt = lambda c, key: "-" if c is None else f"{c[key]:.0f}"  # noqa: E731
    rows = []
    for seed in seeds:
        got = [cells.get((v, seed, "multiscale")) for v in (short, longer)]
        rows.append([str(seed)] + [fmt(c, "timeouts") for c in got] + [fmt(c, "mean") for c in got]
                    + [f"{ratios[(v, seed)]:.2f}" if (v, seed) in ratios else "-" for v in (short, longer)]
                    + ["-" if got[1] is None else ("yes" if got[1]["identical"] else "no")])
    (to, q1), (passed, q2), (n3, q3) = last_commit_probe_verdict(cells, ratios, short, longer, seeds)
    header = ["root seed", "multiscale t/o, 3 h", "6 h", "multiscale mean, 3 h", "6 h", "ratio, 3 h", "6 h",
              "identical, 6 h"]
    return ["#### The last commit's mapping-length probe\n\n",
            "From `scripts/fidelity --stage history_last_commit_6h` (the history study's code; the history stage's "
            f"name): `{short}`, the last commit's profile, mapped for MODEL.md's 3 h + 3 h and for 6 h + 6 h "
            f"(`{longer}`, a diagnostic with no source), in Env 4, every strategy, 20 first attempts each. Each "
            "seed: the multiscale agent's time-outs (of 20) and mean steps (time-outs at the limit), its mean over "
            "the best single scale's, and whether its 20 trials under 6 h took the same steps. The paper's Env 4 "
            f"multiscale mean: {paper.PATH_EFFICIENCY['env4_occluded_goal']['multiscale']:g}. Wall time: "
            f"{_wall_time(_times(history), 'exp1_history_last_commit_6h')}.\n\n",
            _table(header, rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the last commit's mapping-length probe\"), written before "
            f"the run: (Q1) the multiscale agent's time-outs pooled fewer under 6 h: {to[1]} against {to[0]}, so (Q1) "
            f"{_verdict(q1)}; (Q2) the ratio at most {MASK_RATIO_ABOVE:g} at more seeds under 6 h: at {passed[1]} "
            f"against {passed[0]}, so (Q2) {_verdict(q2)}; (Q3) no multiscale time-out under 6 h at "
            f"{LAST_PROBE_CLEAN_AT_LEAST} seeds or more: at {n3}, so (Q3) {_verdict(q3)}.\n\n"]


WORLDS_ENV4_AT_LEAST, WORLDS_ALL_AT_LEAST = 2, 1  # the probe in every world: (W1) and (W2)'s seeds at least


def worlds_probe_verdict(per_seed, env4=WORLDS_ENV4_AT_LEAST, every=WORLDS_ALL_AT_LEAST):
    """The probe in every world's predictions (docs/fidelity-why.md) over one variant's
    Experiment 1 claims {seed: claims}: (W1) Env 4's ratio claim holds at `env4` seeds or
    more; (W2) the ratio claim holds in every world at once at `every` seeds or more.
    [(seeds, held)]."""
    n1 = sum(bool(c["env4_occluded_goal"]["passes_ratio"]) for c in per_seed.values() if "env4_occluded_goal" in c)
    n2 = sum(all(c[w]["passes_ratio"] for w in c) for c in per_seed.values())
    return [(n1, n1 >= env4), (n2, n2 >= every)]


def _with_loops_rows(results, stage, variant, base_variant, kind="path_efficiency"):
    """The claims of `kind` (time-outs at the limit) of a history stage, with the loops study's full-size rows of
    `base_variant` beside them at the root seeds `variant` has there (the same trial seeds); None before the
    stage has `variant`'s rows."""
    claims = _claims_of(results / "history", kind, (stage,)).get("at_limit", {})
    if variant not in claims:
        return None
    base = _claims_of(results / "loops", kind, ("loop_detector_final",)).get("at_limit", {})
    if base_variant in base:
        claims[base_variant] = {s: c for s, c in base[base_variant].items() if s in claims[variant]}
    return claims


def last_commit_worlds_probe(results):
    """The last commit's mapping-length probe in every world (the history_last_commit_6h_worlds
    stage), beside the loops study's full-size rows of the same profile with MODEL.md's mapping."""
    history = results / "history"
    if merged_file(history, "path_efficiency", "history_last_commit_6h_worlds") is None:
        return []
    short, longer = (v["name"] for v in LAST_COMMIT_MAPPINGS)
    claims = _with_loops_rows(results, "history_last_commit_6h_worlds", longer, short)
    if claims is None:
        return []
    order = [v for v in (short, longer) if v in claims]
    (n1, w1), (n2, w2) = worlds_probe_verdict(claims[longer])
    return ["#### The last commit's mapping-length probe in every world\n\n",
            "From `scripts/fidelity --stage history_last_commit_6h_worlds` (the history study's code; the finals' "
            f"name): `{longer}`, the last commit's profile mapped for 6 h + 6 h (a diagnostic with no source), every "
            f"world and strategy, 20 first attempts, beside `{short}` with MODEL.md's mapping from the loops study's "
            "full-size stage (its own pinned code; the same trial seeds, time-outs at the limit). Wall time: "
            f"{_wall_time(_times(history), 'exp1_history_last_commit_6h_worlds')}.\n\n",
            exp1_section(claims, order), "\n", exp1_means(claims, order), "\n",
            "The predictions of docs/fidelity-why.md (\"the last commit's mapping-length probe in every world\"), "
            f"written before the run, under 6 h: (W1) Env 4's ratio claim at {WORLDS_ENV4_AT_LEAST} seeds or more: "
            f"at {n1}, so (W1) {_verdict(w1)}; (W2) the ratio claim in every world at once at {WORLDS_ALL_AT_LEAST} "
            f"seed or more: at {n2}, so (W2) {_verdict(w2)}.\n\n"]


NORM_WORLD = "env4_occluded_goal"  # the norm in every world: the world its predictions ask


def norm_worlds_verdict(paper, code, world=NORM_WORLD):
    """(Z60) and (Z61) of the norm in every world from the Experiment 1 claims {seed: claims} of the last commit's
    profile with the paper's replay norm and with the code's, over the seeds both have: ((the seeds where the
    multiscale agent's mean steps in `world` are lower with the paper's norm, the seeds), (the seeds where the
    world's ratio claim holds with the paper's, with the code's), (Z60), (Z61)); (Z60) and (Z61) None without a
    seed."""
    seeds = [s for s in paper if s in code and world in paper[s] and world in code[s]]
    multi = lambda c: c[world].get("means", {}).get("multiscale", np.nan)  # noqa: E731
    lower = [bool(multi(paper[s]) < multi(code[s])) for s in seeds]
    held = tuple(sum(bool(c[s][world]["passes_ratio"]) for s in seeds) for c in (paper, code))
    return ((sum(lower), len(seeds)), held, _most(lower, len(seeds)) if seeds else None,
            held[0] > held[1] if seeds else None)


def norm_worlds_test(results):
    """The norm in every world (the history_norm_worlds stage): the last commit's profile with the paper's replay
    norm and MODEL.md's mapping, beside the loops study's full-size rows of the same profile with the code's."""
    history = results / "history"
    if merged_file(history, "path_efficiency", "history_norm_worlds") is None:
        return []
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    claims = _with_loops_rows(results, "history_norm_worlds", paper_norm, code_norm)
    if claims is None:
        return []
    order = [v for v in (code_norm, paper_norm) if v in claims]
    (lower, n), (held, held_code), z60, z61 = norm_worlds_verdict(claims[paper_norm], claims.get(code_norm, {}))
    return ["#### The norm in every world\n\n",
            "From `scripts/fidelity --stage history_norm_worlds` (the history study's code; the finals' name): "
            f"`{paper_norm}`, the last commit's profile with the paper's replay norm (`params.replay_norm: linf`) "
            f"and MODEL.md's 3 h mapping, every world and strategy, 20 first attempts, beside `{code_norm}`, the "
            "same profile with the code's L2 norm, from the loops study's full-size stage (its own pinned code; the "
            "same trial seeds, time-outs at the limit). Wall time: "
            f"{_wall_time(_times(history), 'exp1_history_norm_worlds')}.\n\n",
            exp1_section(claims, order), "\n", exp1_means(claims, order), "\n",
            "The predictions of docs/fidelity-why.md (\"the norm in every world\"), written before the run: (Z60) in "
            "Env 4 the multiscale agent's mean steps lower with the paper's norm than with the code's at most of the "
            f"root seeds: lower at {lower} of {n}, so (Z60) {_verdict(z60)}; (Z61) Env 4's ratio claim holding at more "
            f"of them with the paper's norm than with the code's: at {held} against {held_code}, so (Z61) "
            f"{_verdict(z61)}.\n\n"]


def _seeds_text(seeds):
    """"1, 2, 3" of a set of root seeds."""
    return ", ".join(str(x) for x in sorted(seeds))


def _whole_claims(claims):
    """The seeds of {seed: Experiment 1 claims} where every world's ratio and SD claims hold at once."""
    return sum(all(c[w]["passes_ratio"] and c[w]["passes_sd"] for w in c) for c in claims.values())


def norm_worlds_more_verdict(paper, code, world=NORM_WORLD):
    """(Z62) and (Z63) of the norm in every world at more seeds from the Experiment 1 claims {seed: claims} with
    the paper's replay norm and with the code's, over the seeds both have: ((the seeds where `world`'s ratio
    claim holds with the paper's norm, with the code's), (the seeds where every world's claims hold with each),
    the seeds, (Z62), (Z63)); (Z62) and (Z63) None without a seed."""
    seeds = [s for s in paper if s in code]
    paper, code = ({s: c[s] for s in seeds} for c in (paper, code))
    held = tuple(sum(bool(c[s][world]["passes_ratio"]) for s in seeds if world in c[s]) for c in (paper, code))
    whole = (_whole_claims(paper), _whole_claims(code))
    n = len(seeds)
    return (held, whole, n, held[0] > held[1] if n else None,
            whole[0] > whole[1] and whole[0] >= n / 2 if n else None)


def norm_worlds_more_test(results):
    """The norm in every world at more seeds (the history_norm_worlds_more stage): the last commit's profile with
    the code's and with the paper's replay norm, MODEL.md's mapping, by the same code; and the count over every
    seed of both stages."""
    history = results / "history"
    if merged_file(history, "path_efficiency", "history_norm_worlds_more") is None:
        return []
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    claims = _claims_of(history, "path_efficiency", ("history_norm_worlds_more",)).get("at_limit", {})
    if paper_norm not in claims or code_norm not in claims:
        return []
    order = [code_norm, paper_norm]
    (held, held_code), (whole, whole_code), n, z62, z63 = norm_worlds_more_verdict(claims[paper_norm],
                                                                                  claims[code_norm])
    parts = ["#### The norm in every world at more seeds\n\n",
             "From `scripts/fidelity --stage history_norm_worlds_more` (the history study's code; the finals' name): "
             f"`{code_norm}`, the last commit's profile with the code's L2 replay norm, and `{paper_norm}`, the same "
             "with the paper's norm, MODEL.md's 3 h mapping, every world and strategy, 20 first attempts, at root "
             f"seeds {_seeds_text(claims[paper_norm])} (time-outs at the limit). Wall time: "
             f"{_wall_time(_times(history), 'exp1_history_norm_worlds_more')}.\n\n",
             exp1_section(claims, order), "\n", exp1_means(claims, order), "\n",
             "The predictions of docs/fidelity-why.md (\"the norm in every world at more seeds\"), written before the "
             f"run, over these {n} seeds: (Z62) Env 4's ratio claim holding at more of them with the paper's norm "
             f"than with the code's: at {held} against {held_code}, so (Z62) {_verdict(z62)}; (Z63) every world's "
             "claims (the ratio and the SD at once) holding at more of them with the paper's norm than with the "
             f"code's, and at half of them or more: at {whole} against {whole_code}, so (Z63) {_verdict(z63)}.\n\n"]
    first = _with_loops_rows(results, "history_norm_worlds", paper_norm, code_norm)
    if first and first.get(code_norm):
        every = {v: {**first[v], **claims[v]} for v in (paper_norm, code_norm)}
        (h1, h2), (w1, w2), m, _, _ = norm_worlds_more_verdict(every[paper_norm], every[code_norm])
        parts.append(f"Over root seeds {_seeds_text(every[paper_norm])} together (the first three from \"The "
                     f"norm in every world\", the code's norm there the loops study's rows), {m} seeds: Env 4's ratio "
                     f"claim holds at {h1} with the paper's norm and at {h2} with the code's; every world's claims at "
                     f"once at {w1} and at {w2}.\n\n")
    return parts


def _norm_exp2_parts(results, stage, heading, intro, claims, test, predictions, after="", order=None):
    """A norm section of Experiment 2's frame: its heading, `intro`, the stage's wall time (its history-study file
    exp2_<stage>) and `after`, the claims table of the code's norm and the paper's (`order`'s variants, the
    profile's by default), and `predictions`, the sentence on what docs/fidelity-why.md's paragraph of `test` (its
    words in quotes) predicted before the run."""
    order = order or [LOOP_DETECTOR[0]["name"], NORM_TRIALS[0]["name"]]
    wall = _wall_time(_times(results / "history"), f"exp2_{stage}")
    return [f"#### {heading}\n\n", f"{intro} Wall time: {wall}.{after}\n\n", exp2_section(claims, order), "\n",
            f"The predictions of docs/fidelity-why.md (\"{test}\"), written before the run, {predictions}\n\n"]


def norm_screen_verdict(paper, code):
    """(Z64) and (Z65) of the norm in Experiment 2 at the screen's size from the Experiment 2 claims {seed: claims}
    with the paper's replay norm and with the code's, over the seeds both have: (the seeds where multiscale is
    the lowest with the paper's norm, those where its mean is higher with the paper's norm than with the code's,
    the seeds, (Z64), (Z65)); (Z64) and (Z65) None without a seed."""
    n, lowest, slower = _seeds_where(paper, code, lambda p, c: p["passes_lowest"],
                                     lambda p, c: p["means"]["multiscale"] > c["means"]["multiscale"])
    return lowest, slower, n, lowest > n / 2 if n else None, slower > n / 2 if n else None


def _seeds_where(paper, code, *tests):
    """(how many seeds both {seed: Experiment 2 claims} have, and for each test(the paper's norm's claims, the
    code's) the seeds of those where it holds)."""
    seeds = [s for s in paper if s in code]
    return (len(seeds), *(sum(bool(test(paper[s], code[s])) for s in seeds) for test in tests))


def norm_screen_test(results):
    """The norm in Experiment 2 at the screen's size (the history_norm_screen stage): the last commit's profile
    with the code's and with the paper's replay norm, by the same code, its rows with the code's norm checked
    against the loops study's screen."""
    history = results / "history"
    path = merged_file(history, "policy_learning", "history_norm_screen")
    if path is None:
        return []
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    claims = _claims_of(history, "policy_learning", ("history_norm_screen",)).get("at_limit", {})
    if paper_norm not in claims or code_norm not in claims:
        return []
    with load(path) as res:
        check = repeat_check(res.trials, results / "loops", "policy_learning", "loop_detector",
                             f"Its `{code_norm}` rows repeat the loops study's screen trials of the same seeds (its "
                             "own pinned code)")
    lowest, slower, n, z64, z65 = norm_screen_verdict(claims[paper_norm], claims[code_norm])
    return _norm_exp2_parts(
        results, "history_norm_screen", "The norm in Experiment 2 at the screen's size",
        "From `scripts/fidelity --stage history_norm_screen` (the history study's code; the screen's name, so its "
        f"trial seeds): `{code_norm}`, the last commit's profile with the code's L2 replay norm, and `{paper_norm}`, "
        "the same with the paper's norm, Experiment 2 at the screen's size (2 runs of 16 episodes per strategy, up to "
        f"3 replacements), at root seeds {_seeds_text(claims[paper_norm])}, time-outs at the limit.",
        claims, "the norm in Experiment 2 at the screen's size",
        f"over the {n} seeds: (Z64) with the paper's norm multiscale the lowest at most of them: at {lowest}, so (Z64) "
        f"{_verdict(z64)}; (Z65) multiscale's mean higher with the paper's norm than with the code's at most of them: "
        f"at {slower}, so (Z65) {_verdict(z65)}.", check)


def norm_policy_verdict(paper, code):
    """(Z66) and (Z67) of the norm in Experiment 2 at full size from the Experiment 2 claims {seed: claims} with
    the paper's replay norm and with the code's, over the seeds both have: (the seeds where multiscale is the
    lowest with the paper's norm, those where all four claims hold with the paper's norm and with the code's, the
    seeds, (Z66), (Z67)); (Z66) and (Z67) None without a seed."""
    every = lambda c: all(c[f"passes_{k}"] for k in ("lowest", "anova", "tukey", "order"))  # noqa: E731
    n, lowest, *all_four = _seeds_where(paper, code, lambda p, c: p["passes_lowest"], lambda p, c: every(p),
                                        lambda p, c: every(c))
    return lowest, tuple(all_four), n, lowest == n if n else None, all_four[0] <= all_four[1] if n else None


def norm_policy_test(results):
    """The norm in Experiment 2 at full size (the history_norm_policy stage): the last commit's profile with the
    paper's replay norm on the finals' trials, beside the loops study's full-size rows of the profile with the
    code's norm at the same seeds."""
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    claims = _with_loops_rows(results, "history_norm_policy", paper_norm, code_norm, "policy_learning")
    if claims is None or code_norm not in claims:
        return []
    lowest, (paper_all, code_all), n, z66, z67 = norm_policy_verdict(claims[paper_norm], claims[code_norm])
    return _norm_exp2_parts(
        results, "history_norm_policy", "The norm in Experiment 2 at full size",
        "From `scripts/fidelity --stage history_norm_policy` (the history study's code; the finals' name, so their "
        f"mappings and trial seeds): `{paper_norm}`, the last commit's profile with the paper's replay norm, "
        "Experiment 2 at full size (5 runs of 51 episodes per strategy, up to 10 replacements), at root seeds "
        f"{_seeds_text(claims[paper_norm])}, time-outs at the limit, beside `{code_norm}`, the same profile with the "
        "code's L2 norm, from the loops study's full-size file at the same seeds (the history study's code repeats "
        "that study's screen trials of the profile step for step: \"The norm in Experiment 2 at the screen's size\").",
        claims, "the norm in Experiment 2 at full size",
        f"over the {n} seeds: (Z66) with the paper's norm multiscale the lowest at every seed: at {lowest}, so (Z66) "
        f"{_verdict(z66)}; (Z67) all four claims at no more seeds with the paper's norm than with the code's: at "
        f"{paper_all} against {code_all}, so (Z67) {_verdict(z67)}.")


def norm_policy_more_verdict(paper, code):
    """(Z68) and (Z69) of the norm in Experiment 2 at more seeds from the Experiment 2 claims {seed: claims} with
    the paper's replay norm and with the code's, over the seeds both have: ((the seeds where multiscale is the
    lowest and Tukey HSD separates it with the paper's norm, with the code's), the seeds where the medium scale's
    mean is lower with the paper's norm, the seeds, (Z68), (Z69)); (Z68) and (Z69) None without a seed."""
    separated = lambda c: c["passes_lowest"] and c["passes_tukey"]  # noqa: E731
    n, *both, medium = _seeds_where(paper, code, lambda p, c: separated(p), lambda p, c: separated(c),
                                    lambda p, c: p["means"]["medium"] < c["means"]["medium"])
    both = tuple(both)
    return both, medium, n, both == (n, n) if n else None, medium == n if n else None


def norm_ranking(per_kind, seeds):
    """_held over {kind: {variant: {seed: claims}}} at `seeds` alone (each kind's claims at those seeds): the
    study's ranking of configurations (default_section) over a set of root seeds both experiments have."""
    return _held({kind: {v: {s: c[s] for s in seeds if s in c} for v, c in per_variant.items()}
                  for kind, per_variant in per_kind.items()})


def norm_policy_more_test(results):
    """The norm in Experiment 2 at more seeds (the history_norm_policy_more stage): the last commit's profile with
    the code's and with the paper's replay norm, by the same code, at full size; the counts over every seed of it
    and of the norm in Experiment 2 at full size; and the study's ranking of the two over the root seeds both
    experiments have at full size."""
    history = results / "history"
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    claims = _claims_of(history, "policy_learning", ("history_norm_policy_more",)).get("at_limit", {})
    if paper_norm not in claims or code_norm not in claims:
        return []
    (both, both_code), medium, n, z68, z69 = norm_policy_more_verdict(claims[paper_norm], claims[code_norm])
    parts = _norm_exp2_parts(
        results, "history_norm_policy_more", "The norm in Experiment 2 at more seeds",
        "From `scripts/fidelity --stage history_norm_policy_more` (the history study's code; the finals' name): "
        f"`{code_norm}`, the last commit's profile with the code's L2 replay norm, and `{paper_norm}`, the same with "
        "the paper's norm, Experiment 2 at full size (5 runs of 51 episodes per strategy, up to 10 replacements), at "
        f"root seeds {_seeds_text(claims[paper_norm])}, time-outs at the limit.",
        claims, "the norm in Experiment 2 at more seeds",
        f"over these {n} seeds: (Z68) multiscale the lowest and separated by Tukey HSD at every one of them with "
        f"either norm: at {both} with the paper's norm and {both_code} with the code's, so (Z68) {_verdict(z68)}; "
        f"(Z69) the medium scale's mean lower with the paper's norm at every one of them: at {medium}, so (Z69) "
        f"{_verdict(z69)}.")
    return parts + _norm_policy_over(results, ("history_norm_policy_more",))


def norm_policy_td_normalized_verdict(normed, raw, code_normed):
    """(Z98) and (Z99) of the claims with TD's prediction normalised from the Experiment 2 claims {seed: claims} of
    the paper's norm with it normalised (`normed`), the same with the raw one (`raw`) and the code's norm with it
    normalised (`code_normed`), over the seeds all three have: (the seeds, those where multiscale is the lowest and
    separated by Tukey HSD with either norm, those where the paper's norm's small mean is higher normalised than raw,
    (Z98), (Z99)); the verdicts None without a seed."""
    seeds = [s for s in normed if s in raw and s in code_normed]
    separated = lambda c: c["passes_lowest"] and c["passes_tukey"]  # noqa: E731
    both = sum(separated(normed[s]) and separated(code_normed[s]) for s in seeds)
    slower = sum(normed[s]["means"]["small"] > raw[s]["means"]["small"] for s in seeds)
    n = len(seeds)
    return n, int(both), int(slower), *((k == n if n else None) for k in (both, slower))


def _norm_policy_td_parts(results, stage, heading, raw_stage, raw_heading, checks, predictions):
    """A section of the claims with TD's prediction normalised (`stage`, both norms with NORM_TD_NORMALIZED at full
    size, every strategy): its lone scales' trials checked against earlier runs' (`checks`: (scale, stage, the words
    that open the sentence)), its claims beside the same seeds' with the raw prediction (`raw_stage`, the section
    `raw_heading`), then predictions(the paper's norm's claims normalised, raw, the code's norm's normalised), the
    verdicts' sentence. Nothing without both files."""
    history = results / "history"
    code_normed, paper_normed = (v["name"] for v in NORM_TD_NORMALIZED)
    claims = _claims_of(history, "policy_learning", (stage,)).get("at_limit", {})
    raw = _claims_of(history, "policy_learning", (raw_stage,)).get("at_limit", {})
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    if not all(v in claims for v in (code_normed, paper_normed)) or not all(v in raw for v in (code_norm, paper_norm)):
        return []
    with load(merged_file(history, "policy_learning", stage)) as res:
        mine = res.trials
        after = "".join(repeat_check(mine[mine.strategy == scale], history, "policy_learning", earlier, what)
                        for scale, earlier, what in checks)
    table = {**{v: {s: raw[v][s] for s in claims[paper_normed] if s in raw[v]} for v in (code_norm, paper_norm)},
             **{v: claims[v] for v in (code_normed, paper_normed)}}
    return _norm_exp2_parts(
        results, stage, heading,
        f"From `scripts/fidelity --stage {stage}` (the history study's code; the finals' name): `{code_normed}` and "
        f"`{paper_normed}`, the last commit's profile with the code's and with the paper's replay norm and TD's "
        "prediction normalised (`params.td_prediction` normalized), Experiment 2 at full size (5 runs of 51 episodes "
        f"per strategy, up to 10 replacements), at root seeds {_seeds_text(claims[paper_normed])}, time-outs at the "
        f"limit, beside the same seeds' rows of the two norms with the profile's raw prediction (\"{raw_heading}\").",
        table, heading, predictions(claims[paper_normed], raw[paper_norm], claims[code_normed]), after=after,
        order=[code_norm, paper_norm, code_normed, paper_normed])


def norm_policy_td_normalized_test(results):
    """The claims with TD's prediction normalised (the history_norm_policy_td_normalized stage): both norms with
    params.td_prediction normalized (NORM_TD_NORMALIZED) at full size, every strategy, at root seeds 4-6, its medium
    and large trials checked against the lone runs' (the norm's decisions with TD's prediction normalised, the large
    scale with it), beside the same seeds' claims with the raw prediction (the norm in Experiment 2 at more seeds),
    with (Z98) and (Z99)."""
    def predictions(normed, raw, code_normed):
        n, both, slower, z98, z99 = norm_policy_td_normalized_verdict(normed, raw, code_normed)
        return (f"over these {n} seeds: (Z98) with either norm and the prediction normalised multiscale the lowest "
                f"and separated by Tukey HSD at every one: at {both}, so (Z98) {_verdict(z98)}; (Z99) with the "
                "paper's norm the small scale's mean higher with the prediction normalised than with the raw one at "
                f"every one: at {slower}, so (Z99) {_verdict(z99)}.")
    checks = ((MEDIUM_SCALE, "history_norm_decisions_td_normalized",
               "Its medium trials repeat those of \"The norm's decisions with TD's prediction normalised\""),
              (LARGE_SCALE, "history_norm_decisions_td_normalized_large",
               "Its large trials repeat those of \"The large scale with TD's prediction normalised\""))
    return _norm_policy_td_parts(results, "history_norm_policy_td_normalized",
                                 "The claims with TD's prediction normalised", "history_norm_policy_more",
                                 "The norm in Experiment 2 at more seeds", checks, predictions)


def norm_policy_td_normalized_again_verdict(normed, code_normed):
    """(Z100) and (Z101) of the claims with TD's prediction normalised at two more seeds from the Experiment 2 claims
    {seed: claims} of the paper's norm and of the code's norm with it normalised, over the seeds both have: (the
    seeds, those where the paper's norm's large mean is below its medium one, those where multiscale is the lowest
    and separated by Tukey HSD with either norm, (Z100), (Z101)); the verdicts None without a seed."""
    seeds = [s for s in normed if s in code_normed]
    separated = lambda c: c["passes_lowest"] and c["passes_tukey"]  # noqa: E731
    below = sum(normed[s]["means"]["large"] < normed[s]["means"]["medium"] for s in seeds)
    both = sum(separated(normed[s]) and separated(code_normed[s]) for s in seeds)
    n = len(seeds)
    return n, int(below), int(both), *((k == n if n else None) for k in (below, both))


def norm_policy_td_normalized_again_test(results):
    """The claims with TD's prediction normalised at two more seeds (the history_norm_policy_td_normalized_again
    stage): the same at root seeds 7 and 8, its medium trials checked against those of the norm's decisions with
    TD's prediction normalised at two more seeds, beside the same seeds' claims with the raw prediction (the norm in
    Experiment 2 at two more seeds), with (Z100) and (Z101)."""
    def predictions(normed, raw, code_normed):
        n, below, both, z100, z101 = norm_policy_td_normalized_again_verdict(normed, code_normed)
        return (f"over these {n} seeds: (Z100) with the paper's norm and the prediction normalised the large scale's "
                f"mean below the medium scale's at both: at {below}, so (Z100) {_verdict(z100)}; (Z101) with either "
                f"norm and the prediction normalised multiscale the lowest and separated by Tukey HSD at both: at "
                f"{both}, so (Z101) {_verdict(z101)}.")
    checks = ((MEDIUM_SCALE, "history_norm_decisions_td_normalized_again",
               "Its medium trials repeat those of \"The norm's decisions with TD's prediction normalised at two more "
               "seeds\""),)
    return _norm_policy_td_parts(results, "history_norm_policy_td_normalized_again",
                                 "The claims with TD's prediction normalised at two more seeds",
                                 "history_norm_policy_again", "The norm in Experiment 2 at two more seeds", checks,
                                 predictions)


def _norm_policy_over(results, stages):
    """The claims over every root seed of the norm in Experiment 2 at full size and of `stages` (stages of both norms
    by the history study's code), the code's norm at the first seeds the loops study's rows, with the study's ranking
    of the two over the seeds both experiments have at full size ([] before the first seeds' files)."""
    history = results / "history"
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    first = _with_loops_rows(results, "history_norm_policy", paper_norm, code_norm, "policy_learning")
    claims = _claims_of(history, "policy_learning", stages).get("at_limit", {})
    if not first or code_norm not in first or not all(v in claims for v in (paper_norm, code_norm)):
        return []
    every = {v: {**first[v], **claims[v]} for v in (paper_norm, code_norm)}
    parts = [f"Over root seeds {_seeds_text(every[paper_norm])} together (the first three from \"The norm in "
             "Experiment 2 at full size\", the code's norm there the loops study's rows), the seeds where each claim "
             "holds:\n\n", _exp2_counts_table(every, [code_norm, paper_norm]), "\n"]
    exp1 = _raw_norm_worlds(results)
    seeds = sorted(set.intersection(*(set(c[v]) for c in (exp1, every) for v in (paper_norm, code_norm))))
    if not seeds:
        return parts
    return parts + _ranking_parts({"path_efficiency": exp1, "policy_learning": every}, seeds, [code_norm, paper_norm],
                                  "the two", "from the norm stages' files and the loops study's")[0]


EXP2_CLAIM_NAMES = {"all": "all four at once", "lowest": "lowest", "anova": "ANOVA p<1e-10", "tukey": "Tukey p<0.01",
                    "order": "ordering"}


def _exp2_counts_table(every, variants):
    """The table of the seeds where each Experiment 2 claim holds, per variant of {variant: {seed: claims}}."""
    counts = {v: study.pass_counts(every[v], "policy_learning") for v in variants}
    return _table(["claim", *variants], [[name, *(_frac(counts[v][c]) for v in variants)]
                                         for c, name in EXP2_CLAIM_NAMES.items()])


def _raw_norm_worlds(results):
    """{variant: {seed: Experiment 1 claims}} of the code's and the paper's replay norm with the profile's raw TD
    prediction over every root seed the norm in every world ran (the code's norm at the first seeds the loops
    study's rows), time-outs at the limit."""
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    exp1 = _with_loops_rows(results, "history_norm_worlds", paper_norm, code_norm) or {}
    more = _claims_of(results / "history", "path_efficiency", ("history_norm_worlds_more",)).get("at_limit", {})
    return {v: {**exp1.get(v, {}), **more.get(v, {})} for v in (paper_norm, code_norm)}


def _ranking_parts(per_kind, seeds, variants, which, source):
    """(the sentence and table of the study's ranking of `variants` (`which`: their words) over `seeds` from
    {kind: {variant: {seed: claims}}} (`source`: where the claims come from) and the rule's first, _held's counts)."""
    held = norm_ranking(per_kind, seeds)
    rows = [[v, f"{held[v][0]} of {held[v][2]}", held[v][1]] for v in variants]
    return [
        "The study's ranking (\"Which configuration holds the most claims\": the claims held at every root seed, then "
        "the passes summed over the seeds, the rule that sets `scripts/reproduce`'s configuration) of "
        f"{which} over the root seeds both experiments have at full size, {_seeds_text(seeds)}, {source}:\n\n",
        _table(["variant", "claims held at every seed", "seed-passes"], rows),
        f"\nFirst by the rule: **{_first_by_rule(held)}**.\n\n"], held


NORMED_WORLD_CHECK = "history_norm_worlds_td_normalized"
NORMED_POLICY_STAGES = ("history_norm_policy_td_normalized_first", "history_norm_policy_td_normalized",
                        "history_norm_policy_td_normalized_again")
NINTH_POLICY_STAGE = "history_norm_policy_td_normalized_ninth"


def _td_exp1_check(results):
    """(trials compared, trials that differ) between the Experiment 1 check of TD's prediction (NORMED_WORLD_CHECK:
    both norms with it normalised) and the raw rows of the norm in every world at more seeds, each normalised variant
    set beside its own norm's raw one; None before both files."""
    history = results / "history"
    check, raw = (merged_file(history, "path_efficiency", stage)
                  for stage in (NORMED_WORLD_CHECK, "history_norm_worlds_more"))
    if check is None or raw is None:
        return None
    return _td_exp1_compared(str(check), str(raw), os.stat(check).st_mtime_ns, os.stat(raw).st_mtime_ns)


@functools.lru_cache(maxsize=None)
def _td_exp1_compared(check, raw, *stamps):
    """_td_exp1_check's comparison of the files at `check` and `raw`, kept for the report's run (its section and the
    four variants' claims both ask it); stamps: the files' mtimes, so a file made again is read again."""
    _, pairs = _td_norm_order()
    with load(Path(check)) as res:
        mine = res.trials.copy()
    mine["variant"] = mine.variant.map({normed: plain for plain, normed in pairs})
    with load(Path(raw)) as res:
        return same_trials(mine, res.trials, [plain for plain, _ in pairs])


def _td_norm_claims(results):
    """{kind: {variant: {seed: claims}}} at full size, time-outs at the limit, of the four variants of the norm and
    TD's prediction: the code's and the paper's replay norm with the profile's raw prediction (the norm stages, the
    code's norm at the first seeds the loops study's rows, and root seed 9's) and with it normalised
    (NORM_TD_NORMALIZED's stages), each variant over every root seed its stages ran. TD runs in Experiment 2 alone, so
    where the Experiment 1 check repeats every raw trial (_td_exp1_check), each normalised variant's Experiment 1 rows
    are its own norm's raw ones at every seed; otherwise the check's own. A variant absent before its files."""
    history = results / "history"
    order, pairs = _td_norm_order()
    raw_policy = _with_loops_rows(results, "history_norm_policy", order[1], order[0], "policy_learning") or {}
    more = _claims_of(history, "policy_learning", ("history_norm_policy_more", "history_norm_policy_again",
                                                   NINTH_POLICY_STAGE)).get("at_limit", {})
    normed = _claims_of(history, "policy_learning", NORMED_POLICY_STAGES).get("at_limit", {})
    policy = {v: {**raw_policy.get(v, {}), **more.get(v, {}), **normed.get(v, {})} for v in order}
    worlds = {v: c for v, c in _raw_norm_worlds(results).items() if c}
    check = _td_exp1_check(results)
    if check and check[0] and not check[1]:
        worlds.update({normed_v: worlds[raw_v] for raw_v, normed_v in pairs if raw_v in worlds})
    else:
        worlds.update(_claims_of(history, "path_efficiency", (NORMED_WORLD_CHECK,)).get("at_limit", {}))
    return {"path_efficiency": worlds, "policy_learning": {v: c for v, c in policy.items() if c}}


def _td_norm_order():
    """The four variants of the norm and TD's prediction: the code's norm and the paper's with the raw prediction,
    then each with it normalised; and the (raw, normalised) pair of each norm."""
    raw = [LOOP_DETECTOR[0]["name"], NORM_TRIALS[0]["name"]]
    normed = [v["name"] for v in NORM_TD_NORMALIZED]
    return raw + normed, list(zip(raw, normed))


def _at_seeds(per_variant, seeds):
    """{variant: {seed: claims}} cut to `seeds`."""
    return {v: {s: c[s] for s in seeds if s in c} for v, c in per_variant.items()}


TD_WORLD_SEEDS = list(range(1, 9))  # (Z102) and (Z103): the root seeds they were written for


def norm_worlds_td_normalized_verdict(claims, pairs, seeds, world=NORM_WORLD):
    """(Z102) and (Z103) of the claims with TD's prediction normalised in every world from {variant: {seed:
    Experiment 1 claims}} and the (raw, normalised) variant pair of each norm, over those of `seeds` every variant
    has: (the seeds, the multiscale agent's time-outs in `world` summed over them as (raw, normalised) per pair, the
    seeds where the world's ratio claim holds normalised per pair, (Z102), (Z103)); the verdicts None without a
    seed."""
    seeds = sorted(set(seeds).intersection(*(set(claims[v]) for pair in pairs for v in pair)))
    timed_out = lambda v: int(sum(claims[v][s][world]["timed_out"].get(study.MULTI, 0) for s in seeds))  # noqa: E731
    outs = [(timed_out(raw), timed_out(normed)) for raw, normed in pairs]
    ratio = [int(sum(bool(claims[normed][s][world]["passes_ratio"]) for s in seeds)) for _, normed in pairs]
    n = len(seeds)
    return (seeds, outs, ratio, all(b < a for a, b in outs) if n else None,
            all(k <= n / 2 for k in ratio) if n else None)


def norm_worlds_td_normalized_test(results):
    """The Experiment 1 check of TD's prediction (the history_norm_worlds_td_normalized stage): both norms with
    params.td_prediction normalized (NORM_TD_NORMALIZED) in every world at full size, first attempts, at root seed 4,
    against the raw rows of the norm in every world at more seeds, step for step; with (Z102) and (Z103) judged on
    the rows the study's ranking takes for the normalised variants (_td_norm_claims)."""
    history = results / "history"
    check = _td_exp1_check(results)
    if check is None:
        return []
    order, pairs = _td_norm_order()
    claims = _td_norm_claims(results)["path_efficiency"]
    if not all(v in claims for v in order):
        return []
    seeds, outs, ratio, z102, z103 = norm_worlds_td_normalized_verdict(claims, pairs, TD_WORLD_SEEDS)
    n, differ = check
    with load(merged_file(history, "path_efficiency", NORMED_WORLD_CHECK)) as res:
        checked = _seeds_text(set(res.trials.root_seed))
    taken = ("So the study's ranking takes each norm's raw Experiment 1 rows for its normalised variant at every "
             "root seed." if n and not differ else
             "So the study's ranking takes the check's own rows alone for the normalised variants.")
    said = "; ".join(f"{name} norm {raw} raw against {normed} normalised"
                     for name, (raw, normed) in zip(("the code's", "the paper's"), outs))
    return ["#### The Experiment 1 check of TD's prediction\n\n",
            f"From `scripts/fidelity --stage {NORMED_WORLD_CHECK}` (the history study's code; the finals' name): "
            f"`{order[2]}` and `{order[3]}`, the last commit's profile with the code's and with the paper's replay "
            "norm and TD's prediction normalised (`params.td_prediction` normalized), MODEL.md's 3 h mapping, every "
            f"world and strategy, 20 first attempts, at root seed {checked}, beside each norm's rows with the "
            "profile's raw prediction in \"The norm in every world at more seeds\" (TD runs in Experiment 2 alone: "
            "docs/fidelity-why.md). Wall time: "
            f"{_wall_time(_times(history), 'exp1_' + NORMED_WORLD_CHECK)}. Its trials against the raw ones: "
            f"{n - differ} of {n} the same, step for step. {taken}\n\n",
            "The predictions of docs/fidelity-why.md (\"The claims with TD's prediction normalised in every world\"), "
            "written before the run on a wrong premise (its correction says so), over root seeds "
            f"{_seeds_text(seeds)}: "
            "(Z102) with each norm the multiscale agent's Env 4 time-outs, summed over the seeds, fewer with the "
            f"prediction normalised than with the raw one: {said}, so (Z102) {_verdict(z102)}; (Z103) with each norm "
            f"and the prediction normalised Env 4's ratio claim holding at no more than half of them: at {ratio[0]} "
            f"with the code's norm and {ratio[1]} with the paper's, so (Z103) {_verdict(z103)}.\n\n"]


def norm_policy_td_normalized_first_test(results):
    """The claims with TD's prediction normalised at the first three seeds (the history_norm_policy_td_normalized_first
    stage): both norms with it normalised in Experiment 2 at full size at root seeds 1-3, beside the same seeds' rows
    with the raw prediction, with (Z104)."""
    history = results / "history"
    order, _ = _td_norm_order()
    every = _td_norm_claims(results)["policy_learning"]
    first = _claims_of(history, "policy_learning", NORMED_POLICY_STAGES[:1]).get("at_limit", {})
    if not all(v in every for v in order) or not all(v in first for v in order[2:]):
        return []
    code_normed, paper_normed = order[2:]
    seeds = sorted(first[paper_normed])
    n, _, both, _, z104 = norm_policy_td_normalized_again_verdict(first[paper_normed], first[code_normed])
    return _norm_exp2_parts(
        results, NORMED_POLICY_STAGES[0], "The claims with TD's prediction normalised at the first three seeds",
        f"From `scripts/fidelity --stage {NORMED_POLICY_STAGES[0]}` (the history study's code; the finals' name): "
        f"`{code_normed}` and `{paper_normed}`, the last commit's profile with the code's and with the paper's replay "
        "norm and TD's prediction normalised (`params.td_prediction` normalized), Experiment 2 at full size (5 runs "
        f"of 51 episodes per strategy, up to 10 replacements), at root seeds {_seeds_text(seeds)}, time-outs at the "
        "limit, beside the same seeds' rows of the two norms with the profile's raw prediction (\"The norm in "
        "Experiment 2 at full size\", the code's norm there the loops study's rows).",
        _at_seeds(every, seeds), "The claims with TD's prediction normalised in every world",
        f"over these {n} seeds: (Z104) with either norm and the prediction normalised multiscale the lowest and "
        f"separated by Tukey HSD at every one: at {both}, so (Z104) {_verdict(z104)}.", order=order)


FOUR_WAY_BASE = LOOP_DETECTOR[0]["name"]  # the profile as it now stands, with the code's loop counting
FOUR_WAY_PROFILES = {FOUR_WAY_BASE: "authors_code", NORM_TD_NORMALIZED[0]["name"]: "authors_td_normalized"}


def _four_way_seeds(every):
    """The root seeds both experiments have for each of the four variants of the norm and TD's prediction, in
    {kind: {variant: {seed: claims}}} (_td_norm_claims); [] without one of them."""
    order, _ = _td_norm_order()
    if not all(v in every.get(k, {}) for k in SHORT for v in order):
        return []
    return sorted(set.intersection(*(set(every[k][v]) for k in SHORT for v in order)))


def four_way_choice(results):
    """The study's rule over the four variants of the norm and TD's prediction at the root seeds both experiments have
    (the ranking of "The four at a ninth seed"): (its first, the profile that is, or None, the seeds); None before the
    ninth seed's file."""
    if merged_file(results / "history", "policy_learning", NINTH_POLICY_STAGE) is None:
        return None
    every = _td_norm_claims(results)
    seeds = _four_way_seeds(every)
    if not seeds:
        return None
    first = _first_by_rule(norm_ranking(every, seeds))
    return first, FOUR_WAY_PROFILES.get(first), seeds


def norm_policy_ninth_test(results):
    """The four at a ninth seed (the history_norm_policy_td_normalized_ninth stage): both norms with the raw and with
    the normalised TD prediction in Experiment 2 at full size at root seed 9, with (Z106); then the four variants'
    Experiment 2 claims over every seed and the study's ranking of the four over the seeds both experiments have,
    with (Z105)."""
    history = results / "history"
    order, _ = _td_norm_order()
    every = _td_norm_claims(results)
    ninth = _claims_of(history, "policy_learning", (NINTH_POLICY_STAGE,)).get("at_limit", {})
    if not all(v in ninth for v in order) or not all(v in every["policy_learning"] for v in order):
        return []
    code_normed, paper_normed = order[2:]
    n, _, both, _, z106 = norm_policy_td_normalized_again_verdict(ninth[paper_normed], ninth[code_normed])
    policy = every["policy_learning"]
    parts = _norm_exp2_parts(
        results, NINTH_POLICY_STAGE, "The four at a ninth seed",
        f"From `scripts/fidelity --stage {NINTH_POLICY_STAGE}` (the history study's code; the finals' name): the last "
        "commit's profile with the code's and with the paper's replay norm, each with the profile's raw TD prediction "
        "and with it normalised (`params.td_prediction` normalized), Experiment 2 at full size (5 runs of 51 episodes "
        f"per strategy, up to 10 replacements), at root seed {_seeds_text(ninth[paper_normed])}, time-outs at the "
        "limit.", ninth, "The claims with TD's prediction normalised in every world",
        f"at this seed: (Z106) with either norm and the prediction normalised multiscale the lowest and separated by "
        f"Tukey HSD: at {both} of {n}, so (Z106) {_verdict(z106)}.", order=order)
    parts += [f"Over root seeds {_seeds_text(policy[paper_normed])} together (the raw prediction from the norm stages, "
              "the code's norm at root seeds 1-3 the loops study's rows, the normalised one from its stages, and root "
              "seed 9 from this one), the seeds where each claim holds:\n\n", _exp2_counts_table(policy, order), "\n"]
    common = _four_way_seeds(every)
    if not common:
        return parts
    ranking, held = _ranking_parts(every, common, order, "the four",
                                   "Experiment 1's from the norm stages' files and the loops study's (each normalised "
                                   "variant's its own norm's raw rows: \"The Experiment 1 check of TD's prediction\"), "
                                   "Experiment 2's as above")
    best = _first_by_rule(held)
    return parts + ranking + [
        "The prediction of docs/fidelity-why.md (\"The claims with TD's prediction normalised in every world\" and its "
        f"correction), written before the run: (Z105) the profile as it is, `{order[0]}`, still first by the rule over "
        f"these seeds: **{best}** is, so (Z105) {_verdict(best == order[0])}.\n\n"]


def norm_policy_again_verdict(paper, code, led):
    """(Z70) and (Z71) of the norm in Experiment 2 at two more seeds from the Experiment 2 claims {seed: claims} with
    the paper's replay norm and with the code's and the medium scale's map-led shares {seed: (the paper's norm's,
    the code's)}, over the seeds all three have: ((the seeds where multiscale is the lowest and Tukey HSD separates
    it with the paper's norm, with the code's), the seeds where the medium scale's share is higher with the paper's
    norm, the seeds, (Z70), (Z71)); (Z70) and (Z71) None without a seed."""
    seeds = [s for s in paper if s in code and s in led]
    (both, both_code), _, n, z70, _ = norm_policy_more_verdict({s: paper[s] for s in seeds},
                                                               {s: code[s] for s in seeds})
    higher = sum(bool(led[s][0] > led[s][1]) for s in seeds)
    return (both, both_code), higher, n, z70, higher == n if n else None


def norm_policy_again_test(results):
    """The norm in Experiment 2 at two more seeds (the history_norm_policy_again stage): both norms by the same code
    at full size, the medium scale's map-led episodes (fidelity_why.map_led), and the counts and ranking over every
    seed of the norm stages (_norm_policy_over)."""
    from . import fidelity_why as why
    history = results / "history"
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    path = merged_file(history, "policy_learning", "history_norm_policy_again")
    claims = _claims_of(history, "policy_learning", ("history_norm_policy_again",)).get("at_limit", {})
    if path is None or paper_norm not in claims or code_norm not in claims:
        return []
    with load(path) as res:
        found = why.map_led(res.trials, study.FIRST_SCORED_EPISODE, MAP_LED_BELOW)
    keys = lambda s: [(v, s, MEDIUM_SCALE) for v in (paper_norm, code_norm)]  # noqa: E731
    led = {s: tuple(found[k][0] for k in keys(s)) for s in claims[paper_norm] if all(k in found for k in keys(s))}
    (both, both_code), higher, n, z70, z71 = norm_policy_again_verdict(claims[paper_norm], claims[code_norm], led)
    parts = _norm_exp2_parts(
        results, "history_norm_policy_again", "The norm in Experiment 2 at two more seeds",
        "From `scripts/fidelity --stage history_norm_policy_again` (the history study's code; the finals' name): "
        f"`{code_norm}` and `{paper_norm}`, the last commit's profile with the code's and with the paper's replay "
        "norm, Experiment 2 at full size (5 runs of 51 episodes per strategy, up to 10 replacements), at root seeds "
        f"{_seeds_text(claims[paper_norm])}, time-outs at the limit.",
        claims, "the norm in Experiment 2 at two more seeds",
        f"over these {n} seeds: (Z70) multiscale the lowest and separated by Tukey HSD at both with either norm: at "
        f"{both} with the paper's norm and {both_code} with the code's, so (Z70) {_verdict(z70)}; (Z71) the medium "
        f"scale's share of map-led episodes higher with the paper's norm at both: at {higher}, so (Z71) "
        f"{_verdict(z71)}.")
    return parts + _norm_policy_over(results, ("history_norm_policy_more", "history_norm_policy_again"))


LARGE_SCALE = "large"  # the norm's decisions test: the scale its (Z74) is about


def norm_decisions_verdict(found, paper_norm, code_norm):
    """(Z72)-(Z74) of the norm's decisions test from fidelity_why.decision_kinds' readings, over the seeds where both
    norms have both lone scales: (the seeds, those where the lone medium scale opens below the threshold in a larger
    share of its scored episodes with the code's norm, those where a larger share of its decisions not locked out are
    below it with the code's norm, those where the lone large scale opens with a drive in most of its scored episodes
    with either norm, (Z72), (Z73), (Z74)); the verdicts None without a seed."""
    keys = lambda s: [(v, s, k) for v in (code_norm, paper_norm) for k in (MEDIUM_SCALE, LARGE_SCALE)]  # noqa: E731
    seeds = sorted({k[1] for k in found if all(x in found for x in keys(k[1]))})
    opens_below = lambda g: g["opening"]["below"] / g["episodes"]  # noqa: E731
    free_below = lambda g: g["kinds"]["below"] / max(sum(g["kinds"].values()) - g["kinds"]["locked"], 1)  # noqa: E731
    medium = lambda s, v: found[(v, s, MEDIUM_SCALE)]  # noqa: E731
    z72 = sum(opens_below(medium(s, code_norm)) > opens_below(medium(s, paper_norm)) for s in seeds)
    z73 = sum(free_below(medium(s, code_norm)) > free_below(medium(s, paper_norm)) for s in seeds)
    z74 = sum(all(found[(v, s, LARGE_SCALE)]["opening"]["drive"] > found[(v, s, LARGE_SCALE)]["episodes"] / 2
                  for v in (code_norm, paper_norm)) for s in seeds)
    n = len(seeds)
    return (seeds, z72, z73, z74, *((k == n if n else None) for k in (z72, z73, z74)))


AWAY_DEG = 90  # the norm's decisions: a drive this far or farther from the bearing to the goal points away


def _decision_kind_rows(found, code_norm, paper_norm, seeds):
    """The rows of the norm's decisions' kinds table (fidelity_why.decision_kinds), per lone scale and norm."""
    from . import fidelity_why as why
    rows = []
    for strategy in (MEDIUM_SCALE, LARGE_SCALE):
        for name, variant in (("code's", code_norm), ("paper's", paper_norm)):
            got = [found[(variant, s, strategy)] for s in seeds]
            share = lambda part, kind: _spread([100 * g[part][kind] / (g["episodes"] if part == "opening"  # noqa: E731
                                                                       else sum(g["kinds"].values())) for g in got])
            free = [100 * g["kinds"]["below"] / max(sum(g["kinds"].values()) - g["kinds"]["locked"], 1) for g in got]
            rows.append([strategy, name, str(sum(g["episodes"] for g in got)), share("opening", "below") + "%",
                         share("opening", "drive") + "%", _spread([np.median(g["opening_q"]) for g in got], 3),
                         *(share("kinds", k) + "%" for k in why.DECISION_KINDS), _spread(free) + "%"])
    return rows


def _approach_rows(approach, code_norm, paper_norm, seeds, strategies=None, label=""):
    """The rows of the norm's decisions' approach table (fidelity_why.loop_approach), per lone scale of `strategies`
    (the medium and the large by default) and norm (`label` after the norm's name, or a pair: the code's norm's
    label, the paper's)."""
    rows = []
    code_label, paper_label = (label, label) if isinstance(label, str) else label
    for strategy in strategies or (MEDIUM_SCALE, LARGE_SCALE):
        for name, variant in ((f"code's{code_label}", code_norm), (f"paper's{paper_label}", paper_norm)):
            got = [approach[(variant, s, strategy)] for s in seeds]
            rows.append([strategy, name, str(sum(g["episodes"] for g in got)),
                         _spread([100 * g["looped"] / g["episodes"] for g in got]) + "%",
                         _spread([100 * np.mean(np.array(g["first_off"]) >= AWAY_DEG) for g in got]) + "%",
                         _spread([np.median(g["after_off"]) for g in got]),
                         _spread([np.median(g["turns"]) for g in got])])
    return rows


@functools.lru_cache(maxsize=None)
def _decisions_reading(path, stamp, reader):
    """fidelity_why.`reader`(its results, FIRST_SCORED_EPISODE) of the decisions file at `path` (a str), kept for the
    report's run, since the norm's decisions sections read the same files with the same readers; stamp: the file's
    mtime, so a file made again is read again. Read only: the sections share what it returns."""
    from . import fidelity_why as why
    with load(Path(path)) as res:
        return getattr(why, reader)(res, study.FIRST_SCORED_EPISODE)


def _decisions_of(path, reader):
    """_decisions_reading of the file at `path`."""
    return _decisions_reading(str(path), os.stat(path).st_mtime_ns, reader)


def _norm_decision_parts(results, stage, heading, seeds_note, check_stage, check_heading, verdicts):
    """A norm's decisions section: its heading, where it comes from (the history-study stage `stage`, its trials
    checked against `check_stage`'s, whose section is `check_heading`) and its two tables, then `verdicts(found,
    approach, seeds, paper_norm, code_norm)`, the sentence on its predictions ([] before the stage's file)."""
    from . import fidelity_why as why
    history = results / "history"
    path = merged_file(history, "policy_learning", stage)
    if path is None:
        return []
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    found, approach = _decisions_of(path, "decision_kinds"), _decisions_of(path, "loop_approach")
    with load(path) as res:
        threshold = float(why._params(res)[code_norm]["validity_threshold"])
        check = repeat_check(res.trials, history, "policy_learning", check_stage,
                             f"Its {len(res.trials)} trials repeat those of \"{check_heading}\"")
    keys = lambda s: [(v, s, k) for v in (code_norm, paper_norm) for k in (MEDIUM_SCALE, LARGE_SCALE)]  # noqa: E731
    seeds = sorted({k[1] for k in found if all(x in found and x in approach for x in keys(k[1]))})
    if not seeds:
        return []
    return [f"#### {heading}\n\n",
            f"From `scripts/fidelity --stage {stage}` (the history study's code; the finals' name): `{code_norm}` and "
            f"`{paper_norm}`, the last commit's profile with the code's and with the paper's replay norm, Experiment 2 "
            "at full size (5 runs of 51 episodes, up to 10 replacements), the medium and large strategies alone with "
            f"their paths and every decision, at root seeds {_seeds_text(seeds)}{seeds_note}. Wall time: "
            f"{_wall_time(_times(history), f'exp2_{stage}')}.{check}\n\n"
            "Each lone scale's scored episodes (first attempts), as median [min, max] over the seeds: the share whose "
            "first decision finds no valid scale with none left out by the cooldown (no Q value at the validity "
            f"threshold, {threshold:g}: \"opens below\") and the share whose first decision drives; the median largest "
            "Q value at that first decision; and the shares of all their decisions that drive, find no valid scale "
            "with none left out (below), find none with the lone scale left out by the cooldown (locked out) and trip "
            "the loop limit (loop), with the share of the decisions not locked out that are below the threshold.\n\n",
            _table(["scale", "norm", "episodes", "opens below", "opens driving", "first largest Q", "drive", "below",
                    "locked out", "loop", "below, of those not locked out"],
                   _decision_kind_rows(found, code_norm, paper_norm, seeds)), "\n",
            "Where the same episodes' drives point before the episode's first loop trip (which, under the as-coded "
            "cooldown, locks the lone scale out for the rest of it), as median [min, max] over the seeds: the share "
            "of the episodes that trip the loop limit at all; the share whose first drive points "
            f"{AWAY_DEG} deg or more from the bearing to the goal's centre; the median angle from that bearing of "
            "the later drives before the first loop trip (deg); and the median turn between consecutive drives "
            "before it (deg).\n\n",
            _table(["scale", "norm", "episodes", "trip the loop limit", "first drive away", "later drives off the goal",
                    "turn between drives"], _approach_rows(approach, code_norm, paper_norm, seeds)), "\n",
            verdicts(found, approach, seeds, paper_norm, code_norm), "\n\n"]


def norm_decisions_test(results):
    """The norm's decisions (the history_norm_decisions stage): both norms by the same code at full size, the medium
    and large strategies alone with every decision, its trials checked against the norm in Experiment 2 at more
    seeds; how each lone scale's scored episodes open and what its decisions come to (fidelity_why.decision_kinds),
    and where its drives point before its first loop trip (fidelity_why.loop_approach, a reading)."""
    def verdicts(found, approach, seeds, paper_norm, code_norm):
        _, z72, z73, z74, *held = norm_decisions_verdict({k: found[k] for k in found if k[1] in seeds},
                                                         paper_norm, code_norm)
        return ("The predictions of docs/fidelity-why.md (\"The norm's decisions in Experiment 2\"), written before "
                f"the run, over these {len(seeds)} seeds: (Z72) the lone medium scale opens below the threshold in a "
                "larger share of its scored episodes with the code's norm than with the paper's at every one of them: "
                f"at {z72}, so (Z72) {_verdict(held[0])}; (Z73) a larger share of its decisions not locked out below "
                f"the threshold with the code's norm at every one: at {z73}, so (Z73) {_verdict(held[1])}; (Z74) the "
                f"lone large scale's first decision a drive in most of its scored episodes with either norm at every "
                f"one: at {z74}, so (Z74) {_verdict(held[2])}. The second table is a reading, with no prediction.")
    return _norm_decision_parts(results, "history_norm_decisions", "The norm's decisions", "",
                                "history_norm_policy_more", "The norm in Experiment 2 at more seeds", verdicts)


def norm_approach_verdict(approach, paper_norm, code_norm, seeds):
    """(Z75)-(Z77) of the norm's decisions at two more seeds from fidelity_why.loop_approach's readings at `seeds`:
    (the seeds where the lone medium scale's later drives before its first loop trip point nearer the goal with the
    paper's norm, those where they turn less with it, those where its first drive points away in most episodes with
    either norm, (Z75), (Z76), (Z77)); the verdicts None without a seed."""
    medium = lambda s, v: approach[(v, s, MEDIUM_SCALE)]  # noqa: E731
    nearer = sum(np.median(medium(s, paper_norm)["after_off"]) < np.median(medium(s, code_norm)["after_off"])
                 for s in seeds)
    calmer = sum(np.median(medium(s, paper_norm)["turns"]) < np.median(medium(s, code_norm)["turns"]) for s in seeds)
    away = sum(all(np.mean(np.array(medium(s, v)["first_off"]) >= AWAY_DEG) > 0.5 for v in (paper_norm, code_norm))
               for s in seeds)
    n = len(seeds)
    return (int(nearer), int(calmer), int(away), *((k == n if n else None) for k in (nearer, calmer, away)))


def norm_decisions_again_test(results):
    """The norm's decisions at two more seeds (the history_norm_decisions_again stage): the norm's decisions' run at
    root seeds 7 and 8, its trials checked against the norm in Experiment 2 at two more seeds, with (Z75)-(Z77)."""
    def verdicts(found, approach, seeds, paper_norm, code_norm):
        nearer, calmer, away, *held = norm_approach_verdict(approach, paper_norm, code_norm, seeds)
        return ("The predictions of docs/fidelity-why.md (\"The norm's decisions at two more seeds\"), written "
                f"before the run from the reading at root seeds 4-6, over these {len(seeds)} seeds: (Z75) the lone "
                "medium scale's later drives before its first loop trip nearer the goal (median) with the paper's norm "
                f"than with the code's at both: at {nearer}, so (Z75) {_verdict(held[0])}; (Z76) its turns between "
                f"them smaller (median) with the paper's norm at both: at {calmer}, so (Z76) {_verdict(held[1])}; "
                f"(Z77) its first drive {AWAY_DEG} deg or more from the goal in most scored episodes with either norm "
                f"at both: at {away}, so (Z77) {_verdict(held[2])}.")
    return _norm_decision_parts(results, "history_norm_decisions_again", "The norm's decisions at two more seeds",
                                "", "history_norm_policy_again", "The norm in Experiment 2 at two more seeds",
                                verdicts)


def _norm_td_parts(results, stage, heading, variants, change, label, others, predictions, scale=None):
    """A section of the norm's decisions with TD changed (`stage`, run with `variants`: the code's norm's, then the
    paper's, both with `change`, the text that says how): where the lone `scale`'s (the medium by default) drives
    point before its first loop trip (fidelity_why.loop_approach), rows labelled `label`, beside the same seeds' rows
    of `others` (stage, (code's norm's variant, paper's), label, the text that names them), then
    predictions(approach, paper's variant, code's variant, seeds), the verdicts' paragraph. Nothing without its
    file."""
    scale = scale or MEDIUM_SCALE
    history = results / "history"
    path = merged_file(history, "policy_learning", stage)
    if path is None:
        return []
    code_norm, paper_norm = variants[0]["name"], variants[1]["name"]
    approach = _decisions_of(path, "loop_approach")
    seeds = sorted({k[1] for k in approach
                    if all((v, k[1], scale) in approach for v in (code_norm, paper_norm))})
    if not seeds:
        return []
    def with_means(rows, of_stage, variants):
        """`rows` (the code's norm's, the paper's) with the lone scale's mean steps over the scored episodes."""
        claims = _claims_of(history, "policy_learning", (of_stage,)).get("at_limit", {})
        return [row + [_spread([claims.get(v, {}).get(s, {}).get("means", {}).get(scale) for s in seeds])]
                for row, v in zip(rows, variants)]
    rows = with_means(_approach_rows(approach, code_norm, paper_norm, seeds, (scale,), label), stage,
                      (code_norm, paper_norm))
    named = []
    for other, (code_other, paper_other), other_label, name in others:
        other_path = merged_file(history, "policy_learning", other)
        if other_path is None:
            continue
        got = _decisions_of(other_path, "loop_approach")
        if all((v, s, scale) in got for v in (code_other, paper_other) for s in seeds):
            rows += with_means(_approach_rows(got, code_other, paper_other, seeds, (scale,), other_label), other,
                               (code_other, paper_other))
            named.append(name)
    return [f"#### {heading}\n\n",
            f"From `scripts/fidelity --stage {stage}` (the history study's code; the finals' name, so their mappings): "
            f"`{code_norm}` and `{paper_norm}`, the last commit's profile with the code's and with the paper's replay "
            f"norm and {change}, Experiment 2 at full size (5 runs of 51 episodes, up to 10 replacements), the {scale} "
            f"strategy alone with its paths and every decision, at root seeds {_seeds_text(seeds)}. Wall time: "
            f"{_wall_time(_times(history), 'exp2_' + stage)}.\n\n"
            f"Where the lone {scale} scale's drives point before each scored episode's first loop trip, as in \"The "
            f"norm's decisions\" (whose rows at the same seeds, {' and '.join(named)}, follow), as median [min, max] "
            "over the seeds: the share of the episodes that trip the loop limit at all; the share whose first drive "
            f"points {AWAY_DEG} deg or more from the bearing to the goal's centre; the median angle from that bearing "
            "of the later drives before the first loop trip (deg); the median turn between consecutive drives "
            f"before it (deg); and, a reading with no prediction, the lone scale's mean steps over episodes "
            f"{study.FIRST_SCORED_EPISODE}-50 (time-outs at the limit; paper: {scale} "
            f"{paper.POLICY_MEANS[scale]:.0f}).\n\n",
            _table(["scale", "norm", "episodes", "trip the loop limit", "first drive away", "later drives off the goal",
                    "turn between drives", "mean steps"], rows), "\n",
            predictions(approach, paper_norm, code_norm, seeds), "\n\n"]


WITH_TD = ("history_norm_decisions", (LOOP_DETECTOR[0]["name"], NORM_TRIALS[0]["name"]),
           ", TD (\"The norm's decisions\")", "with TD")


def norm_td_off_test(results):
    """The norm's decisions without TD (the history_norm_decisions_td_off stage): both norms with the code's
    td_learning flag off (NORM_TD_OFF), the medium strategy alone, where its drives point before its first loop trip
    beside the same with TD at the same seeds (the norm's decisions' file), with (Z84) and (Z85)
    (norm_approach_verdict)."""
    def predictions(approach, paper_norm, code_norm, seeds):
        nearer, calmer, _, z84, z85, _ = norm_approach_verdict(approach, paper_norm, code_norm, seeds)
        return ("The predictions of docs/fidelity-why.md (\"The norm's decisions without TD\"), written before the "
                f"run, over these {len(seeds)} seeds: (Z84) with TD off the lone medium scale's later drives before "
                "its first loop trip nearer the goal (median) with the paper's norm than with the code's at every one: "
                f"at {nearer}, so (Z84) {_verdict(z84)}; (Z85) its turns between them smaller (median) with the "
                f"paper's norm at every one: at {calmer}, so (Z85) {_verdict(z85)}.")
    return _norm_td_parts(results, "history_norm_decisions_td_off", "The norm's decisions without TD", NORM_TD_OFF,
                          "the code's `td_learning` flag off (`params.td_rate` 0)", ", TD off", [WITH_TD],
                          predictions)


TD_NORMED_LOOPED = 0.95  # (Z86): the paper's norm's lone medium scale trips the loop limit in at least this share
TD_NORMED_OFF_DEG = 50   # (Z87): ... and its later drives point at least this far from the goal (the median)


def norm_td_normalized_verdict(approach, paper_norm, seeds):
    """(Z86) and (Z87) from fidelity_why.loop_approach's readings at `seeds`: (the seeds where the paper's norm's lone
    medium scale trips the loop limit in at least TD_NORMED_LOOPED of its episodes, those where its later drives
    point at least TD_NORMED_OFF_DEG from the goal (the median), (Z86), (Z87)); the verdicts None without a seed."""
    got = [approach[(paper_norm, s, MEDIUM_SCALE)] for s in seeds]
    looped = sum(g["looped"] >= TD_NORMED_LOOPED * g["episodes"] for g in got)
    off = sum(np.median(g["after_off"]) >= TD_NORMED_OFF_DEG for g in got)
    n = len(seeds)
    return int(looped), int(off), *((k == n if n else None) for k in (looped, off))


def norm_td_normalized_test(results):
    """The norm's decisions with TD's prediction normalised (the history_norm_decisions_td_normalized stage): both
    norms with params.td_prediction normalized (NORM_TD_NORMALIZED), the medium strategy alone, where its drives point
    before its first loop trip beside the same seeds' rows with TD off and with the profile's TD, with (Z86) and
    (Z87) (norm_td_normalized_verdict)."""
    def predictions(approach, paper_norm, code_norm, seeds):
        looped, off, z86, z87 = norm_td_normalized_verdict(approach, paper_norm, seeds)
        return ("The predictions of docs/fidelity-why.md (\"The norm's decisions with TD's prediction normalised\"), "
                f"written before the run, over these {len(seeds)} seeds: (Z86) with the prediction normalised and the "
                f"paper's norm the lone medium scale trips the loop limit in at least {TD_NORMED_LOOPED:.0%} of its "
                f"scored episodes at every one: at {looped}, so (Z86) {_verdict(z86)}; (Z87) its later drives before "
                f"its first loop trip at least {TD_NORMED_OFF_DEG} deg from the goal (median) at every one: at {off}, "
                f"so (Z87) {_verdict(z87)}.")
    td_off = ("history_norm_decisions_td_off", tuple(v["name"] for v in NORM_TD_OFF), ", TD off",
              "with TD off (\"The norm's decisions without TD\")")
    return _norm_td_parts(results, "history_norm_decisions_td_normalized",
                          "The norm's decisions with TD's prediction normalised", NORM_TD_NORMALIZED,
                          "TD's prediction normalised (`params.td_prediction` normalized, the screen's "
                          "`authors_td_normalized`)", ", TD normalised", [td_off, WITH_TD], predictions)


TD_NORMED_TURN_DEG = 130  # (Z88): the paper's norm's lone medium scale turns at least this between drives (median)
TD_NORMED_LOOPED_AGAIN = 0.90  # (Z89): ... and trips the loop limit in at least this share of its episodes


def norm_td_normalized_again_verdict(approach, paper_norm, seeds):
    """(Z88) and (Z89) from fidelity_why.loop_approach's readings at `seeds`: (the seeds where the paper's norm's lone
    medium scale turns at least TD_NORMED_TURN_DEG between drives before its first loop trip (the median), those where
    it trips the loop limit in at least TD_NORMED_LOOPED_AGAIN of its episodes, (Z88), (Z89)); the verdicts None
    without a seed."""
    got = [approach[(paper_norm, s, MEDIUM_SCALE)] for s in seeds]
    turned = sum(np.median(g["turns"]) >= TD_NORMED_TURN_DEG for g in got)
    looped = sum(g["looped"] >= TD_NORMED_LOOPED_AGAIN * g["episodes"] for g in got)
    n = len(seeds)
    return int(turned), int(looped), *((k == n if n else None) for k in (turned, looped))


def norm_td_normalized_again_test(results):
    """The norm's decisions with TD's prediction normalised at two more seeds (the
    history_norm_decisions_td_normalized_again stage): the same at root seeds 7 and 8, beside the same seeds' rows
    with the profile's TD (the norm's decisions at two more seeds' file), with (Z88) and (Z89)."""
    def predictions(approach, paper_norm, code_norm, seeds):
        turned, looped, z88, z89 = norm_td_normalized_again_verdict(approach, paper_norm, seeds)
        return ("The predictions of docs/fidelity-why.md (\"The norm's decisions with TD's prediction normalised at "
                f"two more seeds\"), written before the run, over these {len(seeds)} seeds: (Z88) with the prediction "
                "normalised and the paper's norm the lone medium scale's turns between drives before its first loop "
                f"trip at least {TD_NORMED_TURN_DEG} deg (median) at both: at {turned}, so (Z88) {_verdict(z88)}; "
                f"(Z89) it trips the loop limit in at least {TD_NORMED_LOOPED_AGAIN:.0%} of its scored episodes at "
                f"both: at {looped}, so (Z89) {_verdict(z89)}.")
    with_td = ("history_norm_decisions_again", WITH_TD[1], ", TD (\"The norm's decisions at two more seeds\")",
               "with TD")
    return _norm_td_parts(results, "history_norm_decisions_td_normalized_again",
                          "The norm's decisions with TD's prediction normalised at two more seeds", NORM_TD_NORMALIZED,
                          "TD's prediction normalised (`params.td_prediction` normalized, the screen's "
                          "`authors_td_normalized`)", ", TD normalised", [with_td], predictions)


TD_RATES_TURN_DEG = 130  # (Z90)/(Z92): the turn between drives (median) the TD-rate probe's predictions bar at


def _trip_share(got):
    """The share of a fidelity_why.loop_approach reading's episodes that trip the loop limit."""
    return got["looped"] / got["episodes"]


def norm_td_rates_verdict(approach, with_td, paper_rate, code_rate, paper_norm, code_norm, seeds):
    """(Z90)-(Z92) from fidelity_why.loop_approach's readings at `seeds` of the TD-rate probe (`approach`, the code's
    norm's variant code_rate, the paper's paper_rate) and of the profile's rate (`with_td`, code_norm and paper_norm):
    (the seeds where the code's norm's lone medium scale turns less than TD_RATES_TURN_DEG between drives (the median)
    at four times the rate, those where it trips the loop limit in a smaller share of its episodes than at the
    profile's rate, those where the paper's turns at least TD_RATES_TURN_DEG at a quarter of it, (Z90), (Z91), (Z92));
    the verdicts None without a seed."""
    trips = _trip_share
    calmer = sum(np.median(approach[(code_rate, s, MEDIUM_SCALE)]["turns"]) < TD_RATES_TURN_DEG for s in seeds)
    fewer = sum(trips(approach[(code_rate, s, MEDIUM_SCALE)]) < trips(with_td[(code_norm, s, MEDIUM_SCALE)])
                for s in seeds)
    back = sum(np.median(approach[(paper_rate, s, MEDIUM_SCALE)]["turns"]) >= TD_RATES_TURN_DEG for s in seeds)
    n = len(seeds)
    return (int(calmer), int(fewer), int(back), *((k == n if n else None) for k in (calmer, fewer, back)))


def _norm_td_rates_parts(results, stage, heading, with_td, labels):
    """A section of the TD-rate probe (`stage`, run with NORM_TD_RATES) beside the same seeds' rows at the profile's
    rate (`with_td`: WITH_TD's shape), with `labels` ((Z) labels of norm_td_rates_verdict's three predictions)."""
    with_td_path = merged_file(results / "history", "policy_learning", with_td[0])

    def predictions(approach, paper_rate, code_rate, seeds):
        if with_td_path is None:
            return "The predictions need the profile's rate's decisions file, which is not here."
        profile = _decisions_of(with_td_path, "loop_approach")
        calmer, fewer, back, z90, z91, z92 = norm_td_rates_verdict(approach, profile, paper_rate, code_rate,
                                                                   with_td[1][1], with_td[1][0], seeds)
        first, second, third = labels
        return (f"The predictions of docs/fidelity-why.md (\"{heading}\"), written before the run, over these "
                f"{len(seeds)} seeds: ({first}) with the code's norm at four times TD's rate the lone medium scale's "
                f"turns between drives before its first loop trip under {TD_RATES_TURN_DEG} deg (median) at every one: "
                f"at {calmer}, so ({first}) {_verdict(z90)}; ({second}) it trips the loop limit in a smaller share of "
                f"its scored episodes than at the profile's rate at every one: at {fewer}, so ({second}) "
                f"{_verdict(z91)}; ({third}) with the paper's norm at a quarter of the rate its turns at least "
                f"{TD_RATES_TURN_DEG} deg (median) at every one: at {back}, so ({third}) {_verdict(z92)}.")
    return _norm_td_parts(results, stage, heading, NORM_TD_RATES, "TD's rate changed, the code's norm's to four "
                          "times the profile's 0.1 (`params.td_rate` 0.4) and the paper's to a quarter of it (0.025), "
                          "a probe with no source", (", TD at 4x", ", TD at 1/4"), [with_td], predictions)


def norm_td_rates_test(results):
    """The TD-rate probe (the history_norm_decisions_td_rates stage, no source): the code's norm at four times TD's
    rate and the paper's at a quarter (NORM_TD_RATES), the medium strategy alone, where its drives point before its
    first loop trip beside the same seeds' rows at the profile's rate, with (Z90)-(Z92) (norm_td_rates_verdict)."""
    return _norm_td_rates_parts(results, "history_norm_decisions_td_rates", "The norm's decisions at other TD rates",
                                WITH_TD, ("Z90", "Z91", "Z92"))


def norm_td_rates_again_test(results):
    """The TD-rate probe at two more seeds (the history_norm_decisions_td_rates_again stage): the same at root seeds 7
    and 8, beside the same seeds' rows at the profile's rate (the norm's decisions at two more seeds' file), with
    (Z95)-(Z97)."""
    with_td = ("history_norm_decisions_again", WITH_TD[1], ", TD (\"The norm's decisions at two more seeds\")",
               "with TD")
    return _norm_td_rates_parts(results, "history_norm_decisions_td_rates_again",
                                "The norm's decisions at other TD rates at two more seeds", with_td,
                                ("Z95", "Z96", "Z97"))


def _away_conditions():
    """The away test's conditions: (its words, the variant, whether it frees the lone medium scale or None where no
    prediction is made, the decision stages that ran it at root seeds 4-6 and 7-8)."""
    code_norm, paper_norm = LOOP_DETECTOR[0]["name"], NORM_TRIALS[0]["name"]
    (code_x4, paper_quarter), (code_normed, paper_normed) = ((v["name"] for v in vs)
                                                             for vs in (NORM_TD_RATES, NORM_TD_NORMALIZED))
    profile = ("history_norm_decisions", "history_norm_decisions_again")
    rates = ("history_norm_decisions_td_rates", "history_norm_decisions_td_rates_again")
    normed = ("history_norm_decisions_td_normalized", "history_norm_decisions_td_normalized_again")
    return [("the code's norm, raw prediction, TD at 0.1", code_norm, False, profile),
            ("the code's norm, raw prediction, TD at 0.4", code_x4, True, rates),
            ("the paper's norm, raw prediction, TD at 0.1", paper_norm, True, profile),
            ("the paper's norm, raw prediction, TD at 0.025", paper_quarter, False, rates),
            ("the code's norm, prediction normalised, TD at 0.1", code_normed, None, normed),
            ("the paper's norm, prediction normalised, TD at 0.1", paper_normed, None, normed)]


def _away_readings(results, test):
    """({(variant, seed): the lone medium scale's counts of the `test`-th of fidelity_why.away_readings} over the away
    test's files (_away_conditions), the seeds every condition has); ({}, []) before any of those files. Each file is
    read once for the three tests (_decisions_of keeps the reading)."""
    conditions = _away_conditions()
    split = {}
    for stage in dict.fromkeys(st for c in conditions for st in c[3]):
        path = merged_file(results / "history", "policy_learning", stage)
        if path is None:
            return {}, []
        for (variant, seed, strategy), got in _decisions_of(path, "away_readings").items():
            if strategy == MEDIUM_SCALE:
                split[(variant, seed)] = got[test]
    return split, sorted({s for (v, s) in split if all((c[1], s) in split for c in conditions)})


def side_verdict(split, seeds):
    """(Z109) and (Z110) of the side test from {(variant, seed): the side test's counts (drives, nearest away, back, the
    goal)} at `seeds`: (the seeds where each condition that does not free the lone medium scale has more drives
    nearest back than nearest the goal, as [the code's norm at 0.1, the paper's at 0.025], the seeds where each
    freeing condition has more than a quarter nearest the goal, as [the code's norm at 0.4, the paper's at 0.1],
    (Z109), (Z110)); the verdicts None without a seed."""
    conditions = _away_conditions()
    got = lambda v, s: split.get((v, s), (0, 0, 0, 0))  # noqa: E731
    back = [int(sum(got(v, s)[2] > got(v, s)[3] for s in seeds)) for v in (conditions[0][1], conditions[3][1])]
    goal = [int(sum(4 * got(v, s)[3] > got(v, s)[0] for s in seeds)) for v in (conditions[1][1], conditions[2][1])]
    n = len(seeds)
    return back, goal, *((all(k == n for k in ks) if n else None) for ks in (back, goal))


def away_verdict(split, seeds):
    """(Z107) and (Z108) of the away test from {(variant, seed): (drives counted, those nearer the bearing away from
    the earlier decision places)} at `seeds`: (the seeds where each freeing condition's share is above a half, as
    [the code's norm at 0.4, the paper's at 0.1], the seeds where each norm's freeing condition's share is above its
    other one's, as [the code's norm, the paper's], (Z107), (Z108)); the verdicts None without a seed."""
    conditions = _away_conditions()
    share = lambda v, s: split[(v, s)][1] / split[(v, s)][0] if split.get((v, s), (0, 0))[0] else np.nan  # noqa
    free, other = [c[1] for c in conditions[1:3]], [conditions[0][1], conditions[3][1]]
    above = [int(sum(share(v, s) > 0.5 for s in seeds)) for v in free]
    higher = [int(sum(share(f, s) > share(o, s) for s in seeds)) for f, o in zip(free, other)]
    n = len(seeds)
    return above, higher, *((all(k == n for k in ks) if n else None) for ks in (above, higher))


AWAY_FILES = ("From the lone medium scale's decisions in the files of \"The norm's decisions\", \"The norm's "
              "decisions at other TD rates\" and \"The norm's decisions with TD's prediction normalised\", each with "
              "its run at two more seeds (a reading, no new run). It takes the drives before each scored first "
              "attempt's first loop trip, after its first drive. For each it finds the bearing from the centroid of "
              "the places of the episode's earlier decisions to the agent, and the bearing to the goal's centre. ")


def _away_section(results, test, heading, intro, cell, predictions):
    """A section of the away test's family: `heading`, `intro`, the table of `cell`(the counts of the `test`-th of
    fidelity_why.away_readings) per condition (_away_conditions) and seed, and predictions(the counts, the seeds),
    the sentence on its predictions; [] before its files."""
    split, seeds = _away_readings(results, test)
    if not seeds:
        return []
    rows = [[words, {True: "yes", False: "no", None: "-"}[frees], *(cell(*split[(v, s)]) for s in seeds)]
            for words, v, frees, _ in _away_conditions()]
    return [f"#### {heading}\n\n", intro, _table(["condition", "frees it", *(f"seed {s}" for s in seeds)], rows),
            "\n", f"The predictions of docs/fidelity-why.md (\"{heading}\"), written before the reading, over these "
            f"{len(seeds)} seeds: {predictions(split, seeds)}\n\n"]


def _share_cell(n, k):
    """"k/n as a percentage of n", or "-" without n."""
    return f"{k / n:.0%} of {n}" if n else "-"


def away_test(results):
    """The away test (a reading of the norm's decisions files, no new run): where the bearing away from the places
    of an episode's earlier decisions and the bearing to the goal differ, which one the lone medium scale's drives
    before its first loop trip follow, under each condition of _away_conditions (the first of
    fidelity_why.away_readings), with (Z107) and (Z108)."""
    from . import fidelity_why as why

    def predictions(split, seeds):
        above, higher, z107, z108 = away_verdict(split, seeds)
        return ("(Z107) under each freeing condition more than half of those drives nearer the bearing away from the "
                f"earlier places: at {above[0]} with the code's norm at 0.4 and {above[1]} with the paper's at 0.1, so "
                f"(Z107) {_verdict(z107)}; (Z108) under each norm the share higher under its freeing condition than "
                f"under its other one: at {higher[0]} with the code's norm and {higher[1]} with the paper's, so (Z108) "
                f"{_verdict(z108)}.")
    return _away_section(
        results, 0, "The away test",
        AWAY_FILES + f"Below are the drives where the two lie at least {why.AWAY_APART_DEG:g} deg apart, with the "
        f"agent at least {why.AWAY_FROM_M:g} m from that centroid: the share whose heading lies nearer the bearing "
        "away from the earlier places, of those drives, per root seed. Headings at random would put half nearer each. "
        "\"Frees it\": whether the condition frees the lone medium scale from the loop limit in a share of its "
        "episodes (\"The norm's decisions at other TD rates\").\n\n", _share_cell, predictions)


def side_test(results):
    """The side test (a reading of the away test's files): of the lone medium scale's drives before its first loop
    trip with the goal to the side of the bearing away from the earlier decision places, the shares whose heading
    lies nearest that bearing, its reverse and the goal's (the second of fidelity_why.away_readings), with (Z109)
    and (Z110)."""
    from . import fidelity_why as why

    def cell(n, *nearest):
        return " / ".join(f"{k / n:.0%}" for k in nearest[::-1]) + f" of {n}" if n else "-"

    def predictions(split, seeds):
        back, goal, z109, z110 = side_verdict(split, seeds)
        return ("(Z109) under each condition that does not free the lone medium scale more of those drives nearest "
                f"the bearing back than the goal's: at {back[0]} with the code's norm at 0.1 and {back[1]} with the "
                f"paper's at 0.025, so (Z109) {_verdict(z109)}; (Z110) under each freeing condition more than a "
                f"quarter nearest the goal's: at {goal[0]} with the code's norm at 0.4 and {goal[1]} with the paper's "
                f"at 0.1, so (Z110) {_verdict(z110)}.")
    return _away_section(
        results, 1, "The side test",
        "From the away test's drives (\"The away test\"): those where the bearing to the goal's centre lies at least "
        f"{why.AWAY_APART_DEG:g} deg from both the bearing away from the centroid of the episode's earlier decision "
        f"places and its reverse, the bearing back to them, with the agent at least {why.AWAY_FROM_M:g} m from that "
        "centroid. Each cell: the shares whose heading lies nearest the goal's bearing / the bearing back / the "
        "bearing away, of those drives, per root seed. Headings at random would lie nearest the goal's a quarter of "
        "the time.\n\n", cell, predictions)


def ahead_verdict(split, seeds):
    """(Z111) and (Z112) of the ahead test from {(variant, seed): the ahead test's counts (drives, those turning
    back)} at `seeds`: (the seeds where each norm's freeing condition turns back in a smaller share than its other
    one, as [the code's norm, the paper's], the seeds where each condition that does not free the lone medium scale
    turns back in more than half, as [the code's norm at 0.1, the paper's at 0.025], (Z111), (Z112)); the verdicts
    None without a seed."""
    conditions = _away_conditions()
    share = lambda v, s: split[(v, s)][1] / split[(v, s)][0] if split.get((v, s), (0, 0))[0] else np.nan  # noqa
    free, other = [c[1] for c in conditions[1:3]], [conditions[0][1], conditions[3][1]]
    lower = [int(sum(share(f, s) < share(o, s) for s in seeds)) for f, o in zip(free, other)]
    most = [int(sum(share(o, s) > 0.5 for s in seeds)) for o in other]
    n = len(seeds)
    return lower, most, *((all(k == n for k in ks) if n else None) for ks in (lower, most))


def ahead_test(results):
    """The ahead test (a reading of the away test's files): of the lone medium scale's drives before its first loop
    trip with the goal ahead, near the bearing away from the earlier decision places, the share that turns back
    towards them (the third of fidelity_why.away_readings), with (Z111) and (Z112)."""
    from . import fidelity_why as why

    def predictions(split, seeds):
        lower, most, z111, z112 = ahead_verdict(split, seeds)
        return ("(Z111) under each norm the share lower under its freeing condition than under its other one: at "
                f"{lower[0]} with the code's norm and {lower[1]} with the paper's, so (Z111) {_verdict(z111)}; (Z112) "
                "under each condition that does not free the lone medium scale more than half of those drives turning "
                f"back: at {most[0]} with the code's norm at 0.1 and {most[1]} with the paper's at 0.025, so (Z112) "
                f"{_verdict(z112)}.")
    return _away_section(
        results, 2, "The ahead test",
        "From the away test's drives (\"The away test\"): those where the bearing to the goal's centre lies within "
        f"{why.AWAY_APART_DEG:g} deg of the bearing away from the centroid of the episode's earlier decision places, "
        f"with the agent at least {why.AWAY_FROM_M:g} m from that centroid: the goal ahead. Each cell: the share "
        "whose heading lies nearer the bearing back to those places than the bearing away, the drives that turn back "
        "with the goal ahead, of those drives, per root seed. Headings at random would give a half.\n\n",
        _share_cell, predictions)


MAP_BACK_STAGES = (("history_norm_decisions", "history_norm_maps"),
                   ("history_norm_decisions_again", "history_norm_maps_again"))  # (decisions, maps) on the same trials


def map_back_readings(results):
    """The map-back test's readings: {(variant, seed): ((the goal-ahead drives turning back read, those with the map
    higher behind), (the same for those going on))} of the lone medium scale under both norms with the raw prediction,
    summed over the episodes after NORM_MAP_EPISODES (fidelity_why.map_back_of beside the map the episode starts
    from); {} before any of MAP_BACK_STAGES' files."""
    from . import fidelity_why as why
    history = results / "history"
    out = {}
    for decided_stage, maps_stage in MAP_BACK_STAGES:
        decided, maps = (merged_file(history, "policy_learning", st) for st in (decided_stage, maps_stage))
        if decided is None or maps is None:
            return {}
        kept = {}
        with load(maps) as res:
            for _, m in res.map_sets().iterrows():
                if m.strategy != MEDIUM_SCALE:
                    continue
                ms = res.map_set(m.world, strategy=m.strategy, run=m.run, episode=m.episode, variant=m.variant,
                                 root_seed=m.root_seed)
                kept[(m.variant, int(m.root_seed), int(m.run), int(m.episode))] = (
                    SimpleNamespace(x=np.asarray(ms.x), y=np.asarray(ms.y)), ms.reward(MEDIUM_SCALE))
        with load(decided) as res:
            t = res.trials
            after = t[(t.attempt == 0) & ~t.failed & (t.strategy == MEDIUM_SCALE)
                      & t["index"].isin([e + 1 for e in NORM_MAP_EPISODES])]
            for idx, row in after.iterrows():
                map_at = kept.get((row.variant, int(row.root_seed), int(row.run), int(row["index"]) - 1))
                found = None if map_at is None else why.map_back_of(res, idx, row, *map_at)
                if found is None:
                    continue
                key = (row.variant, int(row.root_seed))
                was = out.get(key, ((0, 0), (0, 0)))
                out[key] = tuple((a[0] + b[0], a[1] + b[1]) for a, b in zip(was, found))
    return out


def map_back_verdict(readings, code_norm, seeds):
    """(Z113) and (Z114) of the map-back test from map_back_readings at `seeds`: (the seeds where with the code's norm
    the map is higher behind at more than half of the goal-ahead drives turning back, those where that share is above
    the one among those going on, (Z113), (Z114)); the verdicts None without a seed."""
    share = lambda nk: nk[1] / nk[0] if nk[0] else np.nan  # noqa: E731
    got = [readings.get((code_norm, s), ((0, 0), (0, 0))) for s in seeds]
    most = int(sum(share(back) > 0.5 for back, _ in got))
    above = int(sum(share(back) > share(on) for back, on in got))
    n = len(seeds)
    return most, above, *((k == n if n else None) for k in (most, above))


def map_back_test(results):
    """The map-back test (a reading of the norm's decisions and maps files, no new run): at the lone medium scale's
    goal-ahead drives of the episodes after the norm's maps, whether the lasting map those episodes start from is
    higher behind than ahead, beside whether the drive turned back, with (Z113) and (Z114)."""
    from . import fidelity_why as why
    readings = map_back_readings(results)
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    seeds = sorted({s for (v, s) in readings if all((x, s) in readings for x in (paper_norm, code_norm))})
    if not seeds:
        return []
    rows = [[words, which, *(_share_cell(*readings[(v, s)][k]) for s in seeds)]
            for words, v in (("the code's norm", code_norm), ("the paper's norm", paper_norm))
            for k, which in enumerate(("turning back", "going on"))]
    most, above, z113, z114 = map_back_verdict(readings, code_norm, seeds)
    episodes = ", ".join(str(e + 1) for e in NORM_MAP_EPISODES)
    return ["#### The map-back test\n\n",
            "From the lone medium scale's decisions in the files of \"The norm's decisions\" and \"The norm's "
            "decisions at two more seeds\", beside the reward maps of \"The norm's maps\" and \"The norm's maps at two "
            "more seeds\" on the same trials (both norms with the profile's raw prediction; a reading, no new run). "
            f"In episodes {episodes}, each goal-ahead drive of the ahead test (\"The ahead test\") is read beside the "
            f"lasting map its episode starts from, {why.MAP_BACK_M:g} m along the bearing back to the episode's "
            "earlier decision places and as far along the bearing away from them (the grid cell nearest each point). "
            "Each "
            "cell: the share of those drives where the map is higher behind, of those read at both points, per root "
            "seed, for the drives that turn back and for those that go on.\n\n",
            _table(["norm", "drives", *(f"seed {s}" for s in seeds)], rows), "\n",
            "The predictions of docs/fidelity-why.md (\"The map-back test\"), written before the reading, over these "
            f"{len(seeds)} seeds: (Z113) with the code's norm the map higher behind at more than half of the "
            f"goal-ahead drives turning back: at {most}, so (Z113) {_verdict(z113)}; (Z114) with the code's norm that "
            f"share higher than among those going on: at {above}, so (Z114) {_verdict(z114)}.\n\n"]


def norm_td_normalized_large_verdict(approach, with_td, seeds):
    """(Z93) and (Z94) from fidelity_why.loop_approach's readings at `seeds` of the large test (`approach`, both
    norms with TD's prediction normalised, NORM_TD_NORMALIZED) and of the profile's TD (`with_td`, the norm's
    decisions', WITH_TD): (the seeds where the lone large scale trips the loop limit in a smaller share of its
    episodes with the normalised prediction than with the raw one under both norms, those where it turns less between
    drives (the median) under both, (Z93), (Z94)); the verdicts None without a seed."""
    pairs = list(zip((v["name"] for v in NORM_TD_NORMALIZED), WITH_TD[1]))
    trips = _trip_share
    fewer = sum(all(trips(approach[(normed, s, LARGE_SCALE)]) < trips(with_td[(raw, s, LARGE_SCALE)])
                    for normed, raw in pairs) for s in seeds)
    calmer = sum(all(np.median(approach[(normed, s, LARGE_SCALE)]["turns"])
                     < np.median(with_td[(raw, s, LARGE_SCALE)]["turns"]) for normed, raw in pairs) for s in seeds)
    n = len(seeds)
    return int(fewer), int(calmer), *((k == n if n else None) for k in (fewer, calmer))


def norm_td_normalized_large_test(results):
    """The large scale with TD's prediction normalised (the history_norm_decisions_td_normalized_large stage): both
    norms with params.td_prediction normalized, the large strategy alone, where its drives point before its first
    loop trip beside the same seeds' large rows with the profile's TD, with (Z93) and (Z94)
    (norm_td_normalized_large_verdict)."""
    with_td_path = merged_file(results / "history", "policy_learning", WITH_TD[0])

    def predictions(approach, paper_norm, code_norm, seeds):
        if with_td_path is None:
            return "The predictions need the norm's decisions' file, which is not here."
        fewer, calmer, z93, z94 = norm_td_normalized_large_verdict(
            approach, _decisions_of(with_td_path, "loop_approach"), seeds)
        return ("The predictions of docs/fidelity-why.md (\"The large scale with TD's prediction normalised\"), "
                f"written before the run, over these {len(seeds)} seeds: (Z93) with the prediction normalised the lone "
                "large scale trips the loop limit in a smaller share of its scored episodes than with the profile's "
                f"raw one, with either norm, at every one: at {fewer}, so (Z93) {_verdict(z93)}; (Z94) its turns "
                "between drives before its first loop trip smaller (median) than with the raw prediction, with either "
                f"norm, at every one: at {calmer}, so (Z94) {_verdict(z94)}.")
    return _norm_td_parts(results, "history_norm_decisions_td_normalized_large",
                          "The large scale with TD's prediction normalised", NORM_TD_NORMALIZED,
                          "TD's prediction normalised (`params.td_prediction` normalized, the screen's "
                          "`authors_td_normalized`)", ", TD normalised", [WITH_TD], predictions, scale=LARGE_SCALE)


def norm_maps_verdict(readings, paper_norm, code_norm):
    """(Z78) and (Z79) of the norm's maps from {(variant, seed): [(share of the start side pointing to the goal,
    largest value over the start's) per map]}, over the seeds both norms have: (the seeds, those where the median
    share is above a half with either norm, those where the median ratio is higher with the code's norm, (Z78),
    (Z79)); the verdicts None without a seed."""
    seeds = sorted({s for v, s in readings if v == paper_norm} & {s for v, s in readings if v == code_norm})
    median = lambda v, s, i: np.nanmedian([r[i] for r in readings[(v, s)]])  # noqa: E731
    z78 = sum(all(median(v, s, 0) > 0.5 for v in (paper_norm, code_norm)) for s in seeds)
    z79 = sum(median(code_norm, s, 1) > median(paper_norm, s, 1) for s in seeds)
    n = len(seeds)
    return seeds, int(z78), int(z79), *((k == n if n else None) for k in (z78, z79))


def _norm_maps_parts(results, stage, decided_stage, check_stage, check_heading, heading, verdicts):
    """A norm's maps section: the medium strategy's reward maps after NORM_MAP_EPISODES in the history-study stage
    `stage` under both norms, read at the start's side (fidelity_why.map_pointing), beside where the next episode's
    drives point before its first loop trip in `decided_stage`'s decisions of the same trials
    (fidelity_why.approach_of), its trials checked against `check_stage`'s (whose section is `check_heading`); then
    `verdicts(readings, paper_norm, code_norm)`, the sentence on its predictions ([] before either file)."""
    from . import fidelity_why as why
    history = results / "history"
    path = merged_file(history, "policy_learning", stage)
    decided = merged_file(history, "policy_learning", decided_stage)
    if path is None or decided is None:
        return []
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    readings, drives = {}, {}
    with load(path) as res:
        check = repeat_check(res.trials, history, "policy_learning", check_stage,
                             f"Its {len(res.trials)} trials repeat those of \"{check_heading}\"")
        for _, m in res.map_sets().iterrows():
            if m.variant not in (paper_norm, code_norm) or m.strategy != MEDIUM_SCALE:
                continue
            ms = res.map_set(m.world, strategy=m.strategy, run=m.run, episode=m.episode, variant=m.variant,
                             root_seed=m.root_seed)
            readings.setdefault((m.variant, int(m.root_seed)), []).append(
                why.map_pointing(ms, ms.reward(MEDIUM_SCALE), res.world_data[m.world]))
    with load(decided) as res:
        t = res.trials
        after = t[(t.attempt == 0) & ~t.failed & (t.strategy == MEDIUM_SCALE)
                  & t["index"].isin([e + 1 for e in NORM_MAP_EPISODES])]
        for idx, row in after.iterrows():
            found = why.approach_of(res, idx, row)
            if found is not None:
                drives.setdefault((row.variant, int(row.root_seed)), []).extend(found[1][1:].tolist())
    seeds = norm_maps_verdict(readings, paper_norm, code_norm)[0]
    if not seeds:
        return []
    rows = []
    for name, variant in (("code's", code_norm), ("paper's", paper_norm)):
        per = [readings[(variant, s)] for s in seeds]
        toward = [100 * np.mean(np.array(drives.get((variant, s), [np.nan])) < why.TOWARD_GOAL_DEG) for s in seeds]
        rows.append([name, str(sum(map(len, per))), _spread([100 * np.nanmedian([r[0] for r in p]) for p in per]) + "%",
                     _spread([np.nanmedian([r[1] for r in p]) for p in per], 1), _spread(toward) + "%"])
    episodes = ", ".join(map(str, NORM_MAP_EPISODES))
    return [f"#### {heading}\n\n",
            f"From `scripts/fidelity --stage {stage}` (the history study's code; the finals' name): the medium "
            f"strategy alone under `{code_norm}` and `{paper_norm}` on the trials of \"{check_heading}\", with its "
            f"reward maps (0.5 m grid) after episodes {episodes} of each run, at root seeds {_seeds_text(seeds)}. "
            f"Wall time: {_wall_time(_times(history), f'exp2_{stage}')}.{check}\n\n"
            f"Each map's start side, its open points within {why.NEAR_START_M:g} m of the start, read as median [min, "
            "max] over the seeds of the median over the maps: the share of those points whose best heading (the basis "
            f"heading along which the map {why.MAP_AHEAD_M:g} m on is largest) lies within {why.TOWARD_GOAL_DEG} deg "
            "of the bearing to the goal's centre, and the map's largest value over its value at the start; beside "
            f"them, from `{decided_stage}`'s file (the same trials with their decisions), the share of the next "
            f"episode's drives before its first loop trip, after the first, within {why.TOWARD_GOAL_DEG} deg of that "
            "bearing.\n\n",
            _table(["norm", "maps", "start side pointing to the goal", "largest over the start's",
                    "next episode's drives toward the goal"], rows), "\n",
            verdicts(readings, paper_norm, code_norm), "\n\n"]


def norm_maps_test(results):
    """The norm's maps (the history_norm_maps stage) at root seeds 4-6, with (Z78) and (Z79) (_norm_maps_parts)."""
    def verdicts(readings, paper_norm, code_norm):
        seeds, z78, z79, *held = norm_maps_verdict(readings, paper_norm, code_norm)
        return ("The predictions of docs/fidelity-why.md (\"The norm's maps\"), written before the run, over these "
                f"{len(seeds)} seeds: (Z78) with either norm the map's best heading toward the goal at most of the "
                f"start side's points at every one: at {z78}, so (Z78) {_verdict(held[0])}; (Z79) the largest value "
                f"over the start's higher with the code's norm at every one: at {z79}, so (Z79) {_verdict(held[1])}.")
    return _norm_maps_parts(results, "history_norm_maps", "history_norm_decisions", "history_norm_policy_more",
                            "The norm in Experiment 2 at more seeds", "The norm's maps", verdicts)


def norm_maps_again_test(results):
    """The norm's maps at two more seeds (the history_norm_maps_again stage), with (Z82) and (Z83): at both seeds the
    largest value over the start's higher with the code's norm, and with either norm the start side pointing to the
    goal at no more than half its points (_norm_maps_parts)."""
    def verdicts(readings, paper_norm, code_norm):
        seeds, _, higher, _, z82 = norm_maps_verdict(readings, paper_norm, code_norm)
        at_most_half = sum(all(np.nanmedian([r[0] for r in readings[(v, s)]]) <= 0.5 for v in (paper_norm, code_norm))
                           for s in seeds)
        z83 = at_most_half == len(seeds) if seeds else None
        return ("The predictions of docs/fidelity-why.md (\"The norm's maps at two more seeds\"), written before the "
                f"run, over these {len(seeds)} seeds: (Z82) the largest value over the start's higher with the code's "
                f"norm at both: at {higher}, so (Z82) {_verdict(z82)}; (Z83) with either norm the map's best heading "
                f"toward the goal at no more than half of the start side's points at both: at {at_most_half}, so "
                f"(Z83) {_verdict(z83)}.")
    return _norm_maps_parts(results, "history_norm_maps_again", "history_norm_decisions_again",
                            "history_norm_policy_again", "The norm in Experiment 2 at two more seeds",
                            "The norm's maps at two more seeds", verdicts)


def norm_weakest_verdict(found, paper_norm, code_norm):
    """(Z80) and (Z81) of the weakest preplay at the norm's decisions from fidelity_why.weakest_leads' readings, over
    the seeds where both norms have the lone medium scale: (the seeds, those where its share at the weakest preplay
    is higher with the code's norm, those where with the code's norm it is above chance, (Z80), (Z81)); the verdicts
    None without a seed."""
    seeds = sorted({k[1] for k in found if all((v, k[1], MEDIUM_SCALE) in found for v in (paper_norm, code_norm))})
    share = lambda v, s, i=1: found[(v, s, MEDIUM_SCALE)][i] / max(found[(v, s, MEDIUM_SCALE)][0], 1)  # noqa: E731
    z80 = sum(share(code_norm, s) > share(paper_norm, s) for s in seeds)
    z81 = sum(share(code_norm, s) > share(code_norm, s, 2) for s in seeds)
    n = len(seeds)
    return seeds, int(z80), int(z81), *((k == n if n else None) for k in (z80, z81))


def norm_weakest_test(results):
    """The weakest preplay at the norm's decisions: how often each lone scale's largest Q value lies at its weakest
    open preplay before its first loop trip (fidelity_why.weakest_leads), in the norm's decisions' files, with (Z80)
    and (Z81)."""
    history = results / "history"
    paths = [merged_file(history, "policy_learning", stage)
             for stage in ("history_norm_decisions", "history_norm_decisions_again")]
    if None in paths:
        return []
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    found = {}
    for path in paths:
        found.update(_decisions_of(path, "weakest_leads"))
    seeds, z80, z81, *held = norm_weakest_verdict(found, paper_norm, code_norm)
    if not seeds:
        return []
    rows = []
    for strategy in (MEDIUM_SCALE, LARGE_SCALE):
        for name, variant in (("code's", code_norm), ("paper's", paper_norm)):
            got = [found[(variant, s, strategy)] for s in seeds if (variant, s, strategy) in found]
            rows.append([strategy, name, str(sum(g[0] for g in got)),
                         _spread([100 * g[1] / max(g[0], 1) for g in got]) + "%",
                         _spread([100 * g[2] / max(g[0], 1) for g in got]) + "%"])
    n = len(seeds)
    return ["#### The weakest preplay at the norm's decisions\n\n",
            "From the files of \"The norm's decisions\" and \"... at two more seeds\" (no new run), at root seeds "
            f"{_seeds_text(seeds)}: over each lone scale's drives before the first loop trip of each scored episode "
            "(first attempts), after the first, the share whose largest Q value lies at the open heading (Q above 0) "
            "whose preplay predicts the least (the smallest \\|vhat_k\\|_1), and the chance of that (one over the "
            "number of open headings, averaged over the drives), as median [min, max] over the seeds.\n\n",
            _table(["scale", "norm", "drives", "largest Q at the weakest preplay", "chance"], rows), "\n",
            "The predictions of docs/fidelity-why.md (\"The weakest preplay at the norm's decisions\"), written before "
            f"reading it, over these {n} seeds: (Z80) the lone medium scale's share higher with the code's norm than "
            f"with the paper's at every one: at {z80}, so (Z80) {_verdict(held[0])}; (Z81) with the code's norm above "
            f"chance at every one: at {z81}, so (Z81) {_verdict(held[1])}.\n\n"]


MAP_LED_BELOW = 0.5  # the map-led episodes: an episode explored for less than this share of its steps


def map_led_section(results):
    """The map-led episodes (a reading): how often each strategy's scored episode in Experiment 2 at full size, under
    the last commit's profile with the code's and with the paper's replay norm, explored for less than
    MAP_LED_BELOW of its steps, at the root seeds of the norm in Experiment 2 at full size, at more seeds and (once
    run) at two more seeds."""
    from . import fidelity_why as why
    paper_norm, code_norm = NORM_TRIALS[0]["name"], LOOP_DETECTOR[0]["name"]
    files = [merged_file(results / "history", "policy_learning", stage)
             for stage in ("history_norm_policy", "history_norm_policy_more")]
    files.append(merged_file(results / "loops", "policy_learning", "loop_detector_final"))
    if None in files:
        return []
    again = merged_file(results / "history", "policy_learning", "history_norm_policy_again")
    files += [again] if again else []
    led = {}
    for path in files:
        with load(path) as res:
            found = why.map_led(res.trials, study.FIRST_SCORED_EPISODE, MAP_LED_BELOW)
        led.update({k: x for k, x in found.items() if k[0] in (paper_norm, code_norm)})
    seeds = sorted({s for v, s, _ in led if v == paper_norm} & {s for v, s, _ in led if v == code_norm})
    rows = []
    for strategy in ("small", "medium", "large", "multiscale"):
        pairs = [(led[(code_norm, s, strategy)], led[(paper_norm, s, strategy)]) for s in seeds
                 if (code_norm, s, strategy) in led and (paper_norm, s, strategy) in led]
        if not pairs:
            continue
        share = lambda i: _spread([100 * p[i][0] for p in pairs]) + "%"  # noqa: E731
        steps = lambda i: f"{np.nanmedian([p[i][1] for p in pairs]):.0f}"  # noqa: E731
        rows.append([strategy, share(0), share(1), f"{sum(p[1][0] > p[0][0] for p in pairs)} of {len(pairs)}",
                     steps(0), steps(1)])
    return ["#### The map-led episodes\n\n",
            "From the files of the norm's Experiment 2 stages (\"The norm in Experiment 2 at full size\" and after) "
            "and the loops study's full-size file (a reading, with no prediction), at root seeds "
            f"{_seeds_text(seeds)}: the share of each strategy's scored episodes (first attempts) that explored for "
            f"less than {MAP_LED_BELOW:.0%} of their steps, its map leading the rest, as median [min, max] over the "
            "seeds, under the last commit's profile with the code's norm and with the paper's; the seeds where it is "
            "higher with the paper's norm; and the median over the seeds of those episodes' median steps.\n\n",
            _table(["strategy", "map-led: code's norm", "map-led: paper's norm", "higher with the paper's",
                    "their steps: code's norm", "their steps: paper's norm"], rows), "\n"]


def worlds_12h_verdict(longest, six):
    """The 12 h mapping in every world's predictions (docs/fidelity-why.md), over its variant's
    Experiment 1 claims and the 6 h one's ({seed: claims}, at the same seeds): (X1) in each
    world but Env 4 the ratio claim holds at 12 h at as many seeds as at 6 h or more; (X2)
    the whole claim (the ratio and the SD in every world at once) at fewer. ({world: (12 h's
    seeds, 6 h's)}, (12 h's whole-claim seeds, 6 h's), (X1), (X2))."""
    worlds = sorted({w for c in longest.values() for w in c if w != "env4_occluded_goal"})
    ratio = lambda claims, w: sum(bool(c[w]["passes_ratio"]) for c in claims.values() if w in c)  # noqa: E731
    per_world = {w: (ratio(longest, w), ratio(six, w)) for w in worlds}
    both = (_whole_claims(longest), _whole_claims(six))
    return per_world, both, all(a >= b for a, b in per_world.values()), both[0] < both[1]


def last_commit_12h_worlds(results):
    """The last commit's 12 h mapping in every world (the history_last_commit_12h_worlds stage),
    beside the probe in every world's 6 h rows and the loops study's MODEL.md mapping rows, at
    the same seeds and trial seeds; its Env 4 rows checked against the curve's 12 h ones."""
    history = results / "history"
    path = merged_file(history, "path_efficiency", "history_last_commit_12h_worlds")
    if path is None:
        return []
    longest = LAST_COMMIT_12H[0]["name"]
    short, six = (v["name"] for v in LAST_COMMIT_MAPPINGS)
    claims = _claims_of(history, "path_efficiency", ("history_last_commit_12h_worlds",)).get("at_limit", {})
    if longest not in claims:
        return []
    seeds = set(claims[longest])
    beside = _claims_of(history, "path_efficiency", ("history_last_commit_6h_worlds",)).get("at_limit", {})
    base = _claims_of(results / "loops", "path_efficiency", ("loop_detector_final",)).get("at_limit", {})
    for name, got in ((six, beside), (short, base)):
        if name in got:
            claims[name] = {s: c for s, c in got[name].items() if s in seeds}
    order = [v for v in (short, six, longest) if v in claims]
    parts = ["#### The last commit's 12 h mapping in every world\n\n",
             "From `scripts/fidelity --stage history_last_commit_12h_worlds` (the history study's code; the finals' "
             f"name): `{longest}`, the last commit's profile mapped for 12 h + 12 h (the mapping-length curve's "
             "longest, a diagnostic with no source), every world and strategy, 20 first attempts, beside the probe "
             f"in every world's `{six}` and `{short}` with MODEL.md's mapping from the loops study's full-size stage "
             "(the same trial seeds, time-outs at the limit). Wall time: "
             f"{_wall_time(_times(history), 'exp1_history_last_commit_12h_worlds')}.\n\n",
             exp1_section(claims, order), "\n", exp1_means(claims, order), "\n"]
    curve = merged_file(history, "path_efficiency", "history_mapping_curve")
    if curve is not None:
        keys = ["root_seed", "strategy", "index"]
        mine, theirs = (t[(t.variant == longest) & (t.world == "env4_occluded_goal") & (t.attempt == 0)
                          & t.root_seed.isin(list(seeds))].sort_values(keys)[keys + ["steps", "timed_out"]]
                        .reset_index(drop=True) for t in (_draw_free_trials(path), _draw_free_trials(curve)))
        parts.append(f"Its Env 4 first attempts against the curve's 12 h ones at the same seeds: {len(mine)} here, "
                     f"{len(theirs)} there, "
                     f"{'every one with the same steps' if mine.equals(theirs) else 'not the same steps'}.\n\n")
    if six in claims and len(claims[six]) == len(seeds):
        per_world, (n12, n6), x1, x2 = worlds_12h_verdict(claims[longest], claims[six])
        at = ", ".join(f"{_short_world(w)} {a} against {b}" for w, (a, b) in per_world.items())
        parts.append("The predictions of docs/fidelity-why.md (\"the last commit's 12 h mapping in every world\"), "
                     "written before the run: (X1) in each of the worlds but Env 4, the ratio claim at 12 h at as "
                     f"many seeds as at 6 h or more: {at}, so (X1) {_verdict(x1)}; (X2) the whole claim at fewer "
                     f"seeds at 12 h than at 6 h: {n12} against {n6}, so (X2) {_verdict(x2)}.\n\n")
    return parts


CURVE_LONG_AT_LEAST, CURVE_SHORT_AT_MOST = 3, 1  # the mapping-length curve: (M2)'s seeds at 8 and 12 h, 1 and 2 h
CODE_STEP_S, CODE_TURN_TICKS_S = 0.192, 0.192  # the pace bound: the code's update and its two ticks around a turn
CODE_TURN_RATE = 2 * 0.031 * 8 / 0.271756  # rad/s: its odometry's rate at 8 rad/s (DRV:87-88, 952-953)
TURN_SEEN_DEG, TURN_TOLERANCE_DEG = 0.5, 0.25  # a turn between two steps; msnav's turn tolerance


def _by_length(views, hours):
    """[(hours per phase, the values of `views` {(variant, seed): value} at the mappings of that
    length, hours: {variant: its hours})], the shortest length first."""
    return [(h, [x for (v, _), x in views.items() if hours[v] == h]) for h in sorted({hours[v] for v, _ in views})]


def curve_hours():
    """{variant: its hours per phase} of the mapping-length curve (LAST_COMMIT_CURVE) and of the cell-count
    test's mappings (MEDIUM_CELLS)."""
    return {v["name"]: v["set"]["mapping.oja_hours"] for v in LAST_COMMIT_CURVE + MEDIUM_CELLS}


def exploring_pace(headings, sim_time_s):
    """msnav's pace on an exploration (its counted steps' headings, rad, and the simulated
    seconds they took), and the most the code's exploration could make on a walk of the same
    draws (docs/fidelity-why.md, the pace bound), both in updates per simulated hour: (pace,
    bound, turns). The code takes at least CODE_STEP_S an update, each turn's angle (less
    msnav's tolerance) at CODE_TURN_RATE, and CODE_TURN_TICKS_S more a turn."""
    h = np.asarray(headings, dtype=float)
    d = np.abs(np.angle(np.exp(1j * np.diff(h))))
    turns = d[d > np.deg2rad(TURN_SEEN_DEG)]
    least = (len(h) * CODE_STEP_S + np.sum(turns - np.deg2rad(TURN_TOLERANCE_DEG)) / CODE_TURN_RATE
             + len(turns) * CODE_TURN_TICKS_S)
    return 3600.0 * len(h) / sim_time_s, 3600.0 * len(h) / least, len(turns)


def weight_change(before, after, hours):
    """The Frobenius norm of after - before over after's, per hour of the `hours` between them."""
    after = np.asarray(after, dtype=float)
    return float(np.linalg.norm(after - np.asarray(before, dtype=float)) / np.linalg.norm(after) / hours)


def curve_networks(path):
    """The curve's networks, read once per report for each stamp of the file: {(hours, seed):
    {"pace", "bound", "turns": exploring_pace of its goal discovery, "scales": {scale: {"adjacency": the
    Frobenius norm of A and B together, "change": weight_change from the next shorter length
    (None at the shortest)}}}}."""
    st = Path(path).stat()
    return _curve_networks_read(str(path), (st.st_mtime_ns, st.st_size))


@functools.lru_cache(maxsize=None)
def _curve_networks_read(path, stamp):
    from .networks import load_networks
    hours = curve_hours()
    out = {}
    with load_networks(path) as nets:
        keys = sorted((hours[v], seed, v, w) for v, seed, w in nets.keys if v in hours)
        previous = {}
        for h, seed, v, world in keys:
            net = nets.network(world, seed, v)
            d = net.discovery
            pace, bound, turns = exploring_pace(np.asarray(d["trajectory"])[:, 2], float(d["sim_time_s"]))
            row = {"pace": pace, "bound": bound, "turns": turns, "scales": {}}
            for name, s in net.scales.items():
                before = previous.get((seed, name))
                row["scales"][name] = {
                    "adjacency": float(np.sqrt(np.sum(s.adjacency_a.astype(float) ** 2)
                                               + np.sum(s.adjacency_b.astype(float) ** 2))),
                    "change": None if before is None else weight_change(before[1], s.w_pb, h - before[0])}
                previous[(seed, name)] = (h, s.w_pb)
            out[(h, seed)] = row
    return out


def curve_verdict(timeouts, passed, nets, long=CURVE_LONG_AT_LEAST, short=CURVE_SHORT_AT_MOST):
    """The mapping-length curve's predictions (docs/fidelity-why.md). timeouts, passed: {hours:
    the multiscale agent's pooled time-outs; the seeds where Env 4's ratio claim holds}; nets:
    curve_networks' rows. (M1) time-outs fewer at 8 and 12 h than at 3 h and more at 1 and 2 h
    than at 6 h; (M2) the claim at `long` seeds or more at 8 and 12 h and at `short` or fewer
    at 1 and 2 h; (M3) at every seed and scale, the weights change less per hour from 8 to 12 h
    than from 1 to 2 h; (M4) at every seed and scale, the adjacency's norm grows from each
    length to the next. [held] (None: not all the lengths the part reads are there)."""
    have = lambda *hs: all(h in timeouts for h in hs)  # noqa: E731
    m1 = (timeouts[8] < timeouts[3] > timeouts[12] and timeouts[1] > timeouts[6] < timeouts[2]) \
        if have(1, 2, 3, 6, 8, 12) else None
    m2 = (min(passed[8], passed[12]) >= long and max(passed[1], passed[2]) <= short) \
        if have(1, 2, 8, 12) else None
    seeds = sorted({seed for _, seed in nets})
    lengths = sorted({h for h, _ in nets})
    m3 = m4 = None
    complete = len(lengths) > 1 and all((h, s) in nets for h in lengths for s in seeds)
    if complete and {1, 2, 8, 12} <= set(lengths):
        m3 = all(nets[(12, s)]["scales"][k]["change"] < nets[(2, s)]["scales"][k]["change"]
                 for s in seeds for k in nets[(12, s)]["scales"])
    if complete:
        m4 = all(nets[(b, s)]["scales"][k]["adjacency"] > nets[(a, s)]["scales"][k]["adjacency"]
                 for s in seeds for a, b in zip(lengths, lengths[1:]) for k in nets[(b, s)]["scales"])
    return [m1, m2, m3, m4]


def _median_range(values, digits=0):
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    f = f"{{:.{digits}f}}"
    return f"{f.format(np.median(values))} ({f.format(min(values))}-{f.format(max(values))})"


def mapping_curve(results):
    """The mapping-length curve (the history_mapping_curve stage): the last commit's profile in
    Env 4 mapped for 1 to 12 h per phase, first attempts, and its networks: how far they settle
    and msnav's exploring pace against the bound the code's loop sets."""
    history = results / "history"
    path = merged_file(history, "path_efficiency", "history_mapping_curve")
    if path is None:
        return []
    hours = curve_hours()
    trials = _draw_free_trials(path)
    trials = trials[(trials.attempt == 0) & trials.variant.isin(list(hours))]
    cells, ratios = mask_rows(trials)
    seeds = sorted({s for _, s, _ in cells})
    lengths = sorted({hours[v] for v, _, _ in cells})
    by_h = {h: [v for v in hours if hours[v] == h][0] for h in lengths}
    pooled = lambda h, k: sum(cells[(by_h[h], s, k)]["timeouts"] for s in seeds if (by_h[h], s, k) in cells)  # noqa
    timeouts = {h: pooled(h, "multiscale") for h in lengths}
    passed = {h: sum(ratios.get((by_h[h], s), np.inf) <= MASK_RATIO_ABOVE for s in seeds) for h in lengths}
    n = {h: sum(cells[(by_h[h], s, "multiscale")]["trials"] for s in seeds if (by_h[h], s, "multiscale") in cells)
         for h in lengths}
    rows = [[f"{h:g}", f"{timeouts[h]} of {n[h]}",
             str(sum(cells.get((by_h[h], s, "multiscale"), {}).get("timeouts", 1) == 0 for s in seeds)),
             str(passed[h]), _median_range([ratios.get((by_h[h], s)) for s in seeds], 2),
             _median_range([cells[(by_h[h], s, "multiscale")]["mean"] for s in seeds
                            if (by_h[h], s, "multiscale") in cells])]
            + [str(pooled(h, k)) for k in ("small", "medium", "large")] for h in lengths]
    parts = ["#### The mapping-length curve\n\n",
             "From `scripts/fidelity --stage history_mapping_curve` (the history study's code; the history stage's "
             f"name, root seeds {', '.join(map(str, seeds))}): the last commit's profile "
             f"(`{LOOP_DETECTOR[0]['name']}`) mapped for each length per phase (both phases alike; every length but "
             "MODEL.md's 3 h a diagnostic with no source), in Env 4, every strategy, 20 first attempts. Each length: "
             "the multiscale agent's time-outs pooled over the seeds, the seeds where it never timed out and where "
             f"Env 4's ratio claim holds (its mean over the best single scale's at most {MASK_RATIO_ABOVE:g}, "
             "time-outs at the limit), the ratio's and its mean's median over the seeds (range), and the single "
             "scales' pooled time-outs. The paper's Env 4 multiscale mean: "
             f"{paper.PATH_EFFICIENCY['env4_occluded_goal']['multiscale']:g}. Wall time: "
             f"{_wall_time(_times(history), 'exp1_history_mapping_curve')}, and "
             f"{_wall_time(_times(history), 'exp1_history_mapping_curve_networks')} for `msnav map`.\n\n",
             _table(["hours per phase", "multiscale t/o", "seeds with none", "ratio claim at seeds",
                     "ratio", "multiscale mean", "small t/o", "medium t/o", "large t/o"], rows), "\n"]
    probe = merged_file(history, "path_efficiency", "history_last_commit_6h")
    if probe is not None:
        keys = ["variant", "root_seed", "strategy", "index", "attempt"]
        mine = trials[trials.variant.isin([v["name"] for v in LAST_COMMIT_MAPPINGS])]
        theirs = _draw_free_trials(probe)
        theirs = theirs[theirs.attempt == 0]
        a, b = (t.sort_values(keys)[keys + ["steps", "timed_out"]].reset_index(drop=True) for t in (mine, theirs))
        same = len(a) == len(b) and a.equals(b)
        parts.append(f"The 3 h and 6 h rows against the last commit's mapping-length probe's, the same variants, "
                     f"seeds and trial seeds run by the same code: {len(a)} first attempts here, {len(b)} there, "
                     f"{'every one with the same steps' if same else 'not the same steps'}.\n\n")
    nets_path = history / "exp1_history_mapping_curve_networks.h5"
    nets = curve_networks(nets_path) if nets_path.exists() else {}
    if nets:
        scales = list(next(iter(nets.values()))["scales"])
        net_rows = []
        for h in sorted({h for h, _ in nets}):
            here = [nets[(h, s)] for s in seeds if (h, s) in nets]
            pace = [r["pace"] for r in here]
            net_rows.append([f"{h:g}", _median_range(pace), _median_range([r["bound"] for r in here]),
                             str(sum(r["bound"] < r["pace"] for r in here))]
                            + [_median_range([r["scales"][k]["change"] for r in here], 4) for k in scales]
                            + [_median_range([r["scales"][k]["adjacency"] for r in here]) for k in scales])
        parts += ["The networks (`msnav map` of the same mappings; the state after phases A and B, goal discovery "
                  "and the replay), each length's median over the seeds (range): msnav's pace, its goal-discovery "
                  "exploration's counted steps, each one learning update, per simulated hour; the most the code's "
                  "exploration could make on a walk of the same draws and turns (docs/fidelity-why.md, the pace "
                  f"bound: {CODE_STEP_S:g} s an update, each turn at {CODE_TURN_RATE:.3f} rad/s and "
                  f"{CODE_TURN_TICKS_S:g} s more) and at how many seeds that lies below msnav's; each scale's "
                  "BVC-to-place-cell weights' change from the next shorter length (the Frobenius norm of the "
                  "difference over this length's, per hour between them); and each scale's adjacency norm (A and B "
                  "together, Frobenius).\n\n",
                  _table(["hours per phase", "pace (steps/h)", "code's at most", "below at seeds"]
                         + [f"{k} change/h" for k in scales] + [f"{k} adjacency" for k in scales], net_rows), "\n"]
    m1, m2, m3, m4 = curve_verdict(timeouts, passed, nets)
    t_, p_ = (lambda d, h: d.get(h, "-")), (lambda h: passed.get(h, "-"))  # noqa: E731
    parts.append("The predictions of docs/fidelity-why.md (\"the mapping-length curve\"), written before the run: (M1) "
                 f"the multiscale agent's pooled time-outs fewer at 8 h ({t_(timeouts, 8)}) and 12 h "
                 f"({t_(timeouts, 12)}) than at 3 h ({t_(timeouts, 3)}), and more at 1 h ({t_(timeouts, 1)}) and 2 h "
                 f"({t_(timeouts, 2)}) than at 6 h ({t_(timeouts, 6)}), so (M1) {_verdict(m1)}; (M2) the ratio claim "
                 f"at {CURVE_LONG_AT_LEAST} seeds or more at 8 h ({p_(8)}) and 12 h ({p_(12)}), and at "
                 f"{CURVE_SHORT_AT_MOST} or fewer at 1 h ({p_(1)}) and 2 h ({p_(2)}), so (M2) {_verdict(m2)}; (M3) "
                 "every seed's and scale's weights changing less per hour from 8 h to 12 h than from 1 h to 2 h: "
                 f"(M3) {_verdict(m3)}; (M4) every seed's and scale's adjacency norm growing from each length to "
                 f"the next: (M4) {_verdict(m4)}.\n\n")
    return parts


def strength_pairs():
    """The adjacency-strength test's variants, each with the curve's variant whose mapping it
    scales and the factor: [(variant, base variant, factor)] (ADJACENCY_STRENGTH)."""
    base = {v["set"]["mapping.oja_hours"]: v["name"] for v in LAST_COMMIT_CURVE}
    return [(v["name"], base[v["set"].get("mapping.oja_hours", 3.0)], v["set"]["params.r_pp"])
            for v in ADJACENCY_STRENGTH]


def scaled_exactly(mine, base, factor):
    """Whether one scale's network `mine` has `base`'s place fields and `factor` times its
    adjacency, bit for bit, and how far it is from that: (fields equal, adjacency exactly
    scaled, the largest difference from factor times base's over the largest of those)."""
    fields = np.array_equal(mine.w_pb, base.w_pb)
    pairs = [(getattr(mine, k), np.float32(factor) * getattr(base, k)) for k in ("adjacency_a", "adjacency_b")]
    adjacency = all(np.array_equal(m, b) for m, b in pairs)
    top = max(float(np.max(np.abs(b), initial=0.0)) for _, b in pairs)
    off = max(float(np.max(np.abs(m.astype(float) - b), initial=0.0)) for m, b in pairs)
    return fields, adjacency, off / top if top else off


def strength_networks(path, curve_path):
    """(S1)'s check of the adjacency-strength test's networks against the curve's: {(variant,
    seed): (every scale's fields equal, every scale's adjacency exactly scaled, the largest
    relative difference from the scaled adjacency over its scales)}."""
    from .networks import load_networks
    out = {}
    with load_networks(path) as nets, load_networks(curve_path) as curve:
        held = set(curve.keys)
        for variant, base, factor in strength_pairs():
            for v, seed, world in nets.keys:
                if v != variant or (base, seed, world) not in held:
                    continue
                mine, theirs = nets.network(world, seed, v), curve.network(world, seed, base)
                checks = [scaled_exactly(mine.scales[k], theirs.scales[k], factor) for k in mine.scales]
                out[(variant, seed)] = (all(c[0] for c in checks), all(c[1] for c in checks), max(c[2] for c in checks))
    return out


def beside_probe(history, stage, variants, here=None):
    """A stage's Env 4 variants between the last commit's probe's 3 h and 6 h rows (the same
    trial seeds), first attempts: (per-seed and pooled rows of the multiscale agent's time-outs,
    then its ratio to the best single scale, in the order 3 h, `variants`, 6 h; {variant: the
    pooled time-outs}), or None before the files are there. `stage`: a stage, or a list of
    stages of one study, whose files are in `here` (its study's directory; the history study's
    unless given); only their `variants` are read."""
    import pandas as pd
    paths = [merged_file(here or history, "path_efficiency", s) for s in ([stage] if isinstance(stage, str) else stage)]
    probe = merged_file(history, "path_efficiency", "history_last_commit_6h")
    if None in paths or probe is None:
        return None
    short, longer = (v["name"] for v in LAST_COMMIT_MAPPINGS)
    order = [short, *variants, longer]
    mine = [t[t.variant.isin(variants)] for t in map(_draw_free_trials, paths)]
    trials = pd.concat([*mine, _draw_free_trials(probe)], ignore_index=True)
    trials = trials[(trials.attempt == 0) & trials.variant.isin(order)]
    cells, ratios = mask_rows(trials)
    seeds = sorted({s for v, s, _ in cells if v == variants[0]})
    multi = lambda v, s: cells.get((v, s, "multiscale"))  # noqa: E731
    rows = [[str(s)] + [str(multi(v, s)["timeouts"]) if multi(v, s) else "-" for v in order]
            + [f"{ratios[(v, s)]:.2f}" if (v, s) in ratios else "-" for v in order] for s in seeds]
    timeouts = {v: sum(multi(v, s)["timeouts"] for s in seeds if multi(v, s)) for v in order}
    rows.append(["pooled"] + [str(timeouts[v]) for v in order]
                + [f"{sum(ratios.get((v, s), np.inf) <= MASK_RATIO_ABOVE for s in seeds)} seeds at most "
                   f"{MASK_RATIO_ABOVE:g}" for v in order])
    return rows, timeouts


def halfway_verdict(timeouts, below, above):
    """(1) `below`'s pooled multiscale time-outs below halfway between the probe's 3 h and 6 h
    mappings'; (2) `above`'s above it. timeouts: {variant: pooled}. (the sections' words for
    that halfway, [(count, held)])."""
    short, longer = (timeouts[v["name"]] for v in LAST_COMMIT_MAPPINGS)
    half = (short + longer) / 2
    text = f"halfway ({half:g}) between the 3 h and 6 h mappings' pooled multiscale time-outs ({short} and {longer})"
    return text, [(timeouts[below], timeouts[below] < half), (timeouts[above], timeouts[above] > half)]


def _beside_header(labels):
    columns = ["3 h", *labels, "6 h"]
    return ["root seed"] + [f"t/o, {x}" for x in columns] + [f"ratio, {x}" for x in columns]


def adjacency_strength_test(results):
    """The adjacency-strength test (the history_adjacency_strength stage): the last commit's
    profile in Env 4 mapped 3 h with twice the adjacency and 6 h with half, beside the 3 h and
    6 h mappings (the probe's rows), first attempts; and its networks against the curve's."""
    history = results / "history"
    (doubled, _, _), (halved, _, _) = strength_pairs()
    got = beside_probe(history, "history_adjacency_strength", [doubled, halved])
    if got is None:
        return []
    rows, timeouts = got
    parts = ["#### The adjacency-strength test\n\n",
             "From `scripts/fidelity --stage history_adjacency_strength` (the history study's code; the history "
             f"stage's name): `{doubled}`, the last commit's profile mapped for MODEL.md's 3 h with the adjacency "
             f"learned at twice the rate (r_pp 2), and `{halved}`, mapped for 6 h at half the rate (r_pp 0.5), a "
             "diagnostic with no source, in Env 4, every strategy, 20 first attempts, beside the 3 h and 6 h rows of "
             "the last commit's mapping-length probe (the same trial seeds). Each seed: the multiscale agent's "
             "time-outs (of 20), then its mean over the best single scale's (time-outs at the limit). Wall time: "
             f"{_wall_time(_times(history), 'exp1_history_adjacency_strength')}, and "
             f"{_wall_time(_times(history), 'exp1_history_adjacency_strength_networks')} for `msnav map`.\n\n",
             _table(_beside_header(["3 h, adjacency x2", "6 h, adjacency x0.5"]), rows), "\n"]
    nets = history / "exp1_history_adjacency_strength_networks.h5"
    curve = history / "exp1_history_mapping_curve_networks.h5"
    s1 = None
    if nets.exists() and curve.exists():
        checked = strength_networks(nets, curve)
        s1 = bool(checked) and all(f and a for f, a, _ in checked.values())
        worst = max((r for _, _, r in checked.values()), default=0.0)
        parts.append(f"The networks against the curve's of the same seed and mapping ({len(checked)} pairs): place "
                     f"fields equal in {sum(f for f, _, _ in checked.values())}, the adjacency exactly the factor "
                     f"times in {sum(a for _, a, _ in checked.values())}, and at most {worst:.1e} of its largest "
                     "weight from it.\n\n")
    halfway, [(c2, s2), (c3, s3)] = halfway_verdict(timeouts, doubled, halved)
    parts.append("The predictions of docs/fidelity-why.md (\"the adjacency-strength test\"), written before the run: "
                 f"(S1) each network the curve's fields and the factor times its adjacency, bit for bit: (S1) "
                 f"{_verdict(s1)}; (S2) twice the adjacency on the 3 h fields below {halfway}: {c2}, "
                 f"so (S2) {_verdict(s2)}; (S3) half the adjacency on the 6 h fields above it: {c3}, so (S3) "
                 f"{_verdict(s3)}.\n\n")
    return parts


CURVE_FLOW_STAGE = "history_curve_flows"
CURVE_FLOWS_LONG_AT_LEAST = 4  # (C1): seeds at 12 h where at least half the flows reach the goal
CURVE_FLOWS_SHORT_AT_MOST = 1  # ... and at most this many at each of 1, 2 and 3 h
CURVE_FLOWS_RHO_ABOVE = 0.5  # (C2): the rank correlation of flows reaching the goal and the curve's successes


def pooled_flow_decisions(trials, steps):
    """The decisions a curve flow may make: the median timed-out trial 0's steps over the
    decision steps `steps`, pooled over every variant of `trials` (at 12 h none times out)."""
    out = trials[trials.timed_out & (trials["index"] == 0) & (trials.attempt == 0)]
    return int(np.median(out.steps) // steps)


@disk_cached
def _curve_flows(path, nets_path):
    """{(variant, seed): (trial 0 timed out, its steps, its drive length in m, the decisions
    the flows may make, fidelity_why.static_flow from flow_starts)} of the curve's static-flow
    stage's file and its networks, the multiscale agent's three scales fused as _FlowTrial's."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world, params, t = res.world_data[FLOW_WORLD], why._params(res), res.trials
        steps = {int(p["decision_steps"]) for p in params.values()}
        decisions = pooled_flow_decisions(t[t.world == FLOW_WORLD], steps.pop()) if len(steps) == 1 else None
        for (variant, seed, strategy), idx, traj, _, _ in why._episode_paths(res, world=FLOW_WORLD):
            p = params[variant]
            ms = res.map_set(FLOW_WORLD, variant=variant, root_seed=seed)
            scales = nets.network(FLOW_WORLD, root_seed=seed, variant=variant).scales
            q = [why.PreplayGrid(ms.place_rates(k), scales[k], float(p["reward_epsilon"]), float(p["reward_clamp"]))
                 for k in res.strategy_scales(variant, strategy)]
            drive = why.finite_median(why.drive_lengths(res, idx, traj))
            flows = why.static_flow(ms, q, world, p, why.flow_starts(world), drive, decisions)
            out[(variant, seed)] = (bool(t.loc[idx, "timed_out"]), int(t.loc[idx, "steps"]), drive, decisions, flows)
    return out


def curve_flow_verdict(led, rho):
    """(C1) and (C2) of the curve's static-flow test (docs/fidelity-why.md): led {hours: the
    seeds where at least half the flows reach the goal}, rho the rank correlation over the
    mappings. [(C1), (C2)], each None without the lengths or the correlation to ask."""
    short = (1, 2, 3)
    c1 = (led[12] >= CURVE_FLOWS_LONG_AT_LEAST and all(led[h] <= CURVE_FLOWS_SHORT_AT_MOST for h in short)) \
        if all(h in led for h in (12,) + short) else None
    return [c1, bool(rho > CURVE_FLOWS_RHO_ABOVE) if np.isfinite(rho) else None]


def curve_flow_test(results):
    """The curve's static-flow test (the history_curve_flows stage beside the curve): whether
    the networks the multiscale agent starts trial 0 from at each mapping length, followed
    alone, reach the Env 4 goal, and whether they follow the curve's first attempts."""
    history = results / "history"
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    curve = merged_file(history, "path_efficiency", "history_mapping_curve")
    if files is None or curve is None:
        return []
    flows, hours = _curve_flows(*files), curve_hours()
    t = _draw_free_trials(curve)
    t = t[(t.attempt == 0) & (t.strategy == "multiscale") & (t.world == FLOW_WORLD)]
    seeds = sorted({s for _, s in flows})
    lengths = sorted({hours[v] for v, _ in flows})
    by_h = {hours[v]: v for v, _ in flows}
    goal = {k: sum(f[0] == "goal" for f in fl[4]) for k, fl in flows.items()}
    ring = {k: len(fl[4]) for k, fl in flows.items()}
    firsts = {k: t[(t.variant == k[0]) & (t.root_seed == k[1])] for k in flows}
    same = sum(len(g) and int(g[g["index"] == 0].steps.iloc[0]) == flows[k][1] for k, g in firsts.items())
    led = {h: sum(2 * goal[(by_h[h], s)] >= ring[(by_h[h], s)] for s in seeds if (by_h[h], s) in flows)
           for h in lengths}
    keys = sorted(flows)
    rho = _rho([goal[k] for k in keys], [int(firsts[k].reached_goal.sum()) for k in keys])
    grid = [[str(s)] + [f"{goal[(by_h[h], s)]} of {ring[(by_h[h], s)]} ({int(firsts[(by_h[h], s)].reached_goal.sum())})"
                        if (by_h[h], s) in flows else "-" for h in lengths] for s in seeds]
    rows = []
    for h in lengths:
        mine = [flows[(by_h[h], s)] for s in seeds if (by_h[h], s) in flows]
        fl = [f for m in mine for f in m[4]]
        reached = [f[1] for f in fl if f[0] == "goal"]
        rows.append([f"{h:g}", str(sum(m[0] for m in mine)), str(led[h]), f"{len(reached)} of {len(fl)}",
                     str(int(np.median(reached))) if reached else "-",
                     str(sum(f[0] == "no valid heading" for f in fl)), str(sum(f[0] == "held" for f in fl))])
    c1, c2 = curve_flow_verdict(led, rho)
    decisions = sorted({m[3] for m in flows.values()})
    return ["#### The curve's static-flow test\n\n",
            f"From `scripts/fidelity --stage {CURVE_FLOW_STAGE}` (the history study's code): the mapping-length "
            f"curve's mappings again, root seeds {', '.join(map(str, seeds))}, their networks written anew, and the "
            "multiscale agent's trial 0 at each, with its path, decisions and the maps after goal discovery; its "
            f"steps are those of the curve's first attempt at {same} of {len(flows)} mappings. From the networks "
            "each trial 0 starts from, the last commit's static-flow test's flows, its three scales fused: "
            + _flow_rule("the median timed-out trial 0 of the stage makes, pooled over the lengths "
                         f"({', '.join(map(str, decisions))})")
            + "Each seed and length: the flows that reached the goal, and in brackets the curve's multiscale first "
            "attempts that reached it (of 20).\n\n",
            _table(["seed"] + [f"{h:g} h" for h in lengths], grid), "\n",
            "Each length, over the seeds: the trial 0s that timed out, the seeds where at least half the flows "
            "reached the goal, the flows that did and their median decisions, and those that met no valid heading "
            "or were held to the limit.\n\n",
            _table(["hours per phase", "trial 0 timed out", "seeds led", "flows reaching the goal",
                    "their decisions", "no valid heading", "held"], rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the curve's static-flow test\"), written before the run: "
            f"(C1) at least half the flows reach the goal at {CURVE_FLOWS_LONG_AT_LEAST} or more of the seeds at "
            f"12 h ({led.get(12, '-')}) and at {CURVE_FLOWS_SHORT_AT_MOST} or fewer at each of 1 h "
            f"({led.get(1, '-')}), 2 h ({led.get(2, '-')}) and 3 h ({led.get(3, '-')}), so (C1) {_verdict(c1)}; "
            "(C2) over the mappings, the rank correlation between the flows reaching the goal and the curve's "
            f"multiscale first attempts reaching it above {CURVE_FLOWS_RHO_ABOVE:g}: it is "
            f"{'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so (C2) {_verdict(c2)}.\n\n"]


def _mappings(trials):
    """The (variant, root seed) of each mapping in a trials table, in order."""
    return sorted({(v, int(s)) for v, s in zip(trials.variant, trials.root_seed)})


@disk_cached(files=1)
def _map_fields(path):
    """{(variant, seed): {scale: (its silent share over Env 4's open map cells, its reward
    map's way-round reading, its two-sided share, its replay's reach)}} of the Env 4 maps after
    goal discovery in a stage's file (the curve's static-flow stage's, the map-reading
    stages'): fidelity_why.silent_share, way_round_reading, two_sided_share, replay_reach."""
    from . import fidelity_why as why
    out = {}
    with load(Path(path)) as res:
        world, t = res.world_data[FLOW_WORLD], res.trials
        for variant, seed in _mappings(t):
            ms = res.map_set(FLOW_WORLD, variant=variant, root_seed=seed)
            strips, here = why.wall_strips(ms, world), {}
            for scale in ms.scales:
                reward, rates = ms.reward(scale), ms.place_rates(scale)
                here[scale] = (why.silent_share(rates, np.isfinite(reward)), why.way_round_reading(ms, reward, world),
                               why.two_sided_share(rates, np.isfinite(reward), strips),
                               why.replay_reach(ms, reward, world))
            out[(variant, seed)] = here
    return out


CURVE_FIELDS_RHO_ABOVE = 0.5  # (G3): the large scale's reading against the flows reaching the goal


def curve_fields_verdict(fields, goal, hours):
    """(G1)-(G3) of the curve's fields test (docs/fidelity-why.md): fields {(variant, seed):
    {scale: (silent share, reading)}}, goal {(variant, seed): flows that reached the goal},
    hours {variant: its hours}. ([(G1), (G2), (G3)], G3's rank correlation); a part None
    without the lengths or mappings to ask it."""
    at = {h: {s: f for (v, s), f in fields.items() if hours[v] == h} for h in (3, 12)}
    both = sorted(set(at[3]) & set(at[12]))
    g1 = all(at[12][s]["small"][0] < at[3][s]["small"][0] for s in both) if both else None
    med = lambda h, k: np.nanmedian([f[k][1] for f in at[h].values()])  # noqa: E731
    scales = sorted(set().union(*(f.keys() for f in fields.values()))) if fields else []
    g2 = all(med(12, k) > med(3, k) for k in scales) if at[3] and at[12] else None
    keys = sorted(k for k in fields if k in goal and "large" in fields[k])
    rho = _rho([fields[k]["large"][1] for k in keys], [goal[k] for k in keys])
    return [g1, g2, bool(rho > CURVE_FIELDS_RHO_ABOVE) if np.isfinite(rho) else None], rho


def curve_fields_test(results):
    """The curve's fields test (the history_curve_flows stage's maps): how the place fields'
    cover and the reward maps' reading of the way round the wall change with the mapping's
    length, and whether that reading follows the curve's static flows."""
    from . import fidelity_why as why
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    fields, flows, hours = _map_fields(files[0]), _curve_flows(*files), curve_hours()
    goal = {k: sum(f[0] == "goal" for f in fl[4]) for k, fl in flows.items()}
    scales = list(next(iter(fields.values())))
    rows = []
    for h, here in _by_length(fields, hours):
        rows.append([f"{h:g}"] + [_median_range([100 * f[k][0] for f in here]) + "%" for k in scales]
                    + [_median_range([f[k][1] for f in here], 2) for k in scales])
    (g1, g2, g3), rho = curve_fields_verdict(fields, goal, hours)
    return ["#### The curve's fields test\n\n",
            f"From the maps after goal discovery of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` (the curve's "
            f"mappings, root seeds {', '.join(map(str, sorted({s for _, s in fields})))}, 0.25 m cells). Each "
            "length, the median over the seeds (range) of each scale's silent share, the share of Env 4's open map "
            "cells where every place cell's settled rate is 0, and of its way-round reading, the rank correlation "
            "over the open cells on the start's side of the wall's line between its reward map and the closeness "
            "to the goal along the shortest way round the wall (straight where that clears the wall's centre line "
            f"extended by {why.WALL_END_MARGIN_M:g} m at each end, otherwise by the nearer end).\n\n",
            _table(["hours per phase"] + [f"{k} silent" for k in scales] + [f"{k} reading" for k in scales], rows),
            "\n",
            "The predictions of docs/fidelity-why.md (\"the curve's fields test\"), written before the computation: "
            f"(G1) the small scale's silent share lower at 12 h than at 3 h at every seed: (G1) {_verdict(g1)}; "
            f"(G2) each scale's median reading higher at 12 h than at 3 h: (G2) {_verdict(g2)}; (G3) over the "
            "mappings, the large scale's reading against the flows reaching the goal (\"The curve's static-flow "
            f"test\"), a rank correlation above {CURVE_FIELDS_RHO_ABOVE:g}: it is "
            f"{'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so (G3) {_verdict(g3)}.\n\n"]


TWO_SIDED_RHO_BELOW = -0.5  # the two-sided-field test: (T2)'s rank correlation


def two_sided_verdict(fields, hours):
    """(T1) and (T2) of the two-sided-field test (docs/fidelity-why.md): fields {(variant,
    seed): {scale: (silent share, reading, two-sided share)}}, hours {variant: its hours}.
    ([(T1), (T2)], T2's rank correlation); (T1) None without both lengths."""
    at = lambda h, k: [f[k][2] for (v, _), f in fields.items() if hours[v] == h]  # noqa: E731
    t1 = all(np.nanmedian(at(12, k)) < np.nanmedian(at(3, k)) for k in ("small", "medium")) \
        if at(3, "small") and at(12, "small") else None
    keys = sorted(fields)
    rho = _rho([fields[k]["small"][2] for k in keys], [fields[k]["small"][1] for k in keys])
    return [t1, bool(rho < TWO_SIDED_RHO_BELOW) if np.isfinite(rho) else None], rho


def _share_rows(fields, hours, index):
    """(scales, rows) of a table of the curve's map measures: each length, the median over the
    seeds (range) of each scale's element `index` of _map_fields, as a percentage."""
    scales, rows = list(next(iter(fields.values()))), []
    for h, here in _by_length(fields, hours):
        rows.append([f"{h:g}"] + [_median_range([100 * f[k][index] for f in here]) + "%" for k in scales])
    return scales, rows


def two_sided_test(results):
    """The two-sided-field test (the history_curve_flows stage's maps): whether the shorter
    mappings' place fields lie on both sides of the Env 4 wall more often, and whether that
    ranks the mappings against their reward maps' way-round reading."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    fields, hours = _map_fields(files[0]), curve_hours()
    scales, rows = _share_rows(fields, hours, 2)
    (t1, t2), rho = two_sided_verdict(fields, hours)
    return ["#### The two-sided-field test\n\n",
            f"From the same maps as the curve's fields test (`scripts/fidelity --stage {CURVE_FLOW_STAGE}`). A "
            "place cell's field is the open map cells where its settled rate is at least half its largest; the "
            "wall's two strips are the open cells whose position along the wall's axis lies within its length, on "
            "either side of its line. Each length, the median over the seeds (range) of each scale's two-sided "
            "share: of the cells whose field touches either strip, those whose field touches both.\n\n",
            _table(["hours per phase"] + [f"{k} two-sided" for k in scales], rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the two-sided-field test\"), written before the "
            "computation: (T1) the small and medium scales' median two-sided share lower at 12 h than at 3 h: (T1) "
            f"{_verdict(t1)}; (T2) over the mappings, the small scale's two-sided share against its way-round "
            f"reading, a rank correlation below {TWO_SIDED_RHO_BELOW:g}: it is "
            f"{'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so (T2) {_verdict(t2)}.\n\n"]


REACH_RHO_ABOVE = 0.5  # the replay-reach test: (Q2)'s rank correlation


def reach_verdict(fields, hours):
    """(Q1) and (Q2) of the replay-reach test (docs/fidelity-why.md) over fields {(variant,
    seed): {scale: (silent share, reading, two-sided share, reach)}}: ([(Q1), (Q2)], Q2's rank
    correlation); (Q1) None without both lengths."""
    at = lambda h: [f["small"][3] for (v, _), f in fields.items() if hours[v] == h]  # noqa: E731
    q1 = (np.median(at(3)) < np.median(at(12)) and np.median(at(3)) < 0.5) if at(3) and at(12) else None
    keys = sorted(fields)
    rho = _rho([fields[k]["small"][3] for k in keys], [fields[k]["small"][1] for k in keys])
    return [q1, bool(rho > REACH_RHO_ABOVE) if np.isfinite(rho) else None], rho


def reach_test(results):
    """The replay-reach test (the curve's static-flow stage's maps): how much of the start's
    side each scale's replay reaches at each mapping length."""
    from . import fidelity_why as why
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    fields, hours = _map_fields(files[0]), curve_hours()
    scales, rows = _share_rows(fields, hours, 3)
    (q1, q2), rho = reach_verdict(fields, hours)
    return ["#### The replay-reach test\n\n",
            f"From the same maps as the curve's fields test (`scripts/fidelity --stage {CURVE_FLOW_STAGE}`). Each "
            "length, the median over the seeds (range) of each scale's reach: the share of the open map cells on "
            f"the start's side of the wall's line where its reward map is above {why.REACHED_ABOVE:g}, ten times "
            "the initial reward weights' spread.\n\n",
            _table(["hours per phase"] + [f"{k} reach" for k in scales], rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the replay-reach test\"), written before the computation: "
            f"(Q1) the small scale's median reach lower at 3 h than at 12 h, and under one half at 3 h: (Q1) "
            f"{_verdict(q1)}; (Q2) over the mappings, its reach against its way-round reading, a rank correlation "
            f"above {REACH_RHO_ABOVE:g}: it is {'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so (Q2) "
            f"{_verdict(q2)}.\n\n"]


REPLAY_CUT_RESIDUAL = 1e-3  # the replay-cut test: (V), the largest initial weight the replica may leave
REPLAY_CUT_SHORT = (1, 2, 3)  # (P1)'s lengths


@disk_cached
def _replay_cuts(path, nets_path, kind="two_sided"):
    """{(variant, seed): {scale: fidelity_why.two_sided_cut, or with kind "multi_field"
    multi_field_cut}} of the curve's static-flow stage's maps and networks, each mapping's
    control cells drawn from a generator seeded by (root seed, its hours per phase, the
    scale's index)."""
    from . import fidelity_why as why
    from .networks import load_networks
    cut = why.multi_field_cut if kind == "multi_field" else why.two_sided_cut
    hours, out = curve_hours(), {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world, params, t = res.world_data[FLOW_WORLD], why._params(res), res.trials
        for variant, seed in _mappings(t):
            ms = res.map_set(FLOW_WORLD, variant=variant, root_seed=seed)
            scales = nets.network(FLOW_WORLD, root_seed=seed, variant=variant).scales
            out[(variant, seed)] = {
                k: cut(ms, ms.place_rates(k), scales[k], world, params[variant],
                       np.random.default_rng([seed, int(hours[variant]), i]))
                for i, k in enumerate(ms.scales)}
    return out


def replay_cut_verdict(cuts, hours):
    """(V), (P1) and (P2) of the replay-cut test (docs/fidelity-why.md) over cuts {(variant,
    seed): {scale: replay_cut}} and hours {variant: its hours}: [(V), (P1), (P2)], each None
    without what it asks about."""
    small = lambda h, key: [c["small"][key] for (v, _), c in cuts.items() if hours[v] == h]  # noqa: E731
    med = lambda h, key: float(np.nanmedian(small(h, key)))  # noqa: E731
    v = all(s["residual"] < REPLAY_CUT_RESIDUAL for c in cuts.values() for s in c.values()) if cuts else None
    here = [h for h in REPLAY_CUT_SHORT if small(h, "stored")]
    p1 = all(med(h, "cut") > med(h, "stored") and med(h, "cut") > med(h, "control")
             for h in here) if len(here) == len(REPLAY_CUT_SHORT) else None
    p2 = med(3, "cut") >= (med(3, "stored") + med(12, "stored")) / 2 if small(3, "stored") and small(12, "stored") \
        else None
    return [v, p1, p2]


def _cut_rows(cuts, hours, share=False):
    """A replay-cut table's rows: each length and scale, the medians over the seeds (range) of
    the cut cells (and their share, given `share`) and of the four readings."""
    scales, rows = list(next(iter(cuts.values()))), []
    for h, here in _by_length(cuts, hours):
        for k in scales:
            rows.append([f"{h:g}", k] + ([_median_range([100 * c[k]["share"] for c in here]) + "%"] if share else [])
                        + [_median_range([c[k]["cells"] for c in here])]
                        + [_median_range([c[k][key] for c in here if np.isfinite(c[k][key])], 2)
                           for key in ("stored", "cut", "control", "dropped")])
    return rows


FRONT_SHORT_BELOW, FRONT_LONG_ABOVE = 0.4, 0.6  # the replay-front test: (A1)'s medians at 3 h and 12 h
FRONT_RHO_ABOVE = 0.8  # (A2)'s rank correlation


@disk_cached
def _curve_graphs(path, nets_path):
    """{(variant, seed): {scale: {"front": its replay front's way-round reading
    (fidelity_why.front_reading), "area": the median field area of its cells with a field (m2,
    field_areas), "edge": its replay graph's edge length (m, edge_length), "spill": the median
    spill of its cells with a field (field_spill), "overlap": its fields' overlap length (m,
    overlap_length)}}} of the curve's static-flow stage's maps and networks, in one pass over
    them."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world, params, t = res.world_data[FLOW_WORLD], why._params(res), res.trials
        for variant, seed in _mappings(t):
            ms = res.map_set(FLOW_WORLD, variant=variant, root_seed=seed)
            scales, here = nets.network(FLOW_WORLD, root_seed=seed, variant=variant).scales, {}
            for k in ms.scales:
                rates, net = ms.place_rates(k), scales[k]
                open_cells = np.isfinite(rates).all(axis=0)
                arrival = why.replay_arrival(net.adjacency_a, net.adjacency_b, net.activity["v"],
                                             int(params[variant]["replay_steps"]))
                areas, spill = why.field_areas(rates, open_cells), why.field_spill(rates, open_cells)
                here[k] = {"front": why.front_reading(ms, rates, arrival, world),
                           "area": float(np.median(areas[areas > 0])) if (areas > 0).any() else np.nan,
                           "edge": why.edge_length(ms, rates, net.adjacency_a, net.adjacency_b),
                           "spill": float(np.nanmedian(spill)) if np.isfinite(spill).any() else np.nan,
                           "overlap": why.overlap_length(ms, rates)}
            out[(variant, seed)] = here
    return out


def _graph_views(files):
    """The curve's graph measures as the replay-front, edge-length, spill and overlap tests'
    verdicts take them, from _curve_graphs and _map_fields of a stage's (result file, network
    file): (fronts {(variant, seed): {scale: (its reward map's way-round reading, its front's)}},
    edges {...: {scale: (field area, edge length, spill)}}, overlaps {...: {scale: overlap
    length}})."""
    graphs, fields = _curve_graphs(*files), _map_fields(files[0])
    fronts = {k: {s: (fields[k][s][1], g["front"]) for s, g in gs.items()} for k, gs in graphs.items()}
    edges = {k: {s: (g["area"], g["edge"], g["spill"]) for s, g in gs.items()} for k, gs in graphs.items()}
    overlaps = {k: {s: g["overlap"] for s, g in gs.items()} for k, gs in graphs.items()}
    return fronts, edges, overlaps


def front_verdict(fronts, hours):
    """(A1) and (A2) of the replay-front test (docs/fidelity-why.md) over fronts {(variant,
    seed): {scale: (reward reading, front reading)}}: ([(A1), (A2)], A2's rank correlation);
    (A1) None without both lengths."""
    at = lambda h: [f["small"][1] for (v, _), f in fronts.items() if hours[v] == h]  # noqa: E731
    a1 = (np.nanmedian(at(3)) < FRONT_SHORT_BELOW and np.nanmedian(at(12)) > FRONT_LONG_ABOVE) \
        if at(3) and at(12) else None
    keys = [k for k in sorted(fronts) if np.isfinite(fronts[k]["small"][1]) and np.isfinite(fronts[k]["small"][0])]
    rho = _rho([fronts[k]["small"][1] for k in keys], [fronts[k]["small"][0] for k in keys])
    return [a1, bool(rho > FRONT_RHO_ABOVE) if np.isfinite(rho) else None], rho


def front_test(results):
    """The replay-front test (the curve's static-flow stage's networks and maps): whether the
    replay's graph order, with no weighting, reads the way round the wall where the reward
    maps do not."""
    from . import fidelity_why as why
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    fronts, hours = _graph_views(files)[0], curve_hours()
    scales, rows = list(next(iter(fronts.values()))), []
    for h, here in _by_length(fronts, hours):
        rows.append([f"{h:g}"] + [_median_range([f[k][i] for f in here if np.isfinite(f[k][i])], 2)
                                  for k in scales for i in (0, 1)])
    (a1, a2), rho = front_verdict(fronts, hours)
    return ["#### The replay-front test\n\n",
            f"From the networks and maps of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`: each scale's replay run "
            "again from its stored rates at the goal, each place cell's arrival the first replay step at which its "
            f"replayed rate reaches {why.FRONT_RATE:g} (the replay's length if never), each open map cell taking the "
            "arrival of the place cell most active there. Each length, the median over the seeds (range) of each "
            "scale's reward map's way-round reading (the curve's fields test's) and its front's: the same rank "
            "correlation with the arrival, negated, in place of the map.\n\n",
            _table(["hours per phase"] + [f"{k} {what}" for k in scales for what in ("map", "front")], rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the replay-front test\"), written before the computation: "
            f"(A1) the small scale's median front reading below {FRONT_SHORT_BELOW:g} at 3 h and above "
            f"{FRONT_LONG_ABOVE:g} at 12 h: (A1) {_verdict(a1)}; (A2) over the mappings, its front reading against "
            f"its map's, a rank correlation above {FRONT_RHO_ABOVE:g}: it is "
            f"{'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so (A2) {_verdict(a2)}.\n\n"]


EDGE_RHO_BELOW = -0.5  # the edge-length test: (E3)'s rank correlation


def edge_verdict(edges, fronts, hours):
    """(E1)-(E3) of the edge-length test (docs/fidelity-why.md) over edges {(variant, seed):
    {scale: (field area, edge length, spill)}} and fronts (_graph_views'): ([(E1), (E2), (E3)],
    E3's rank correlation over the mappings where both are finite); (E1) and (E2) None without
    both lengths."""
    at = lambda h, i: np.nanmedian([e["small"][i] for (v, _), e in edges.items() if hours[v] == h])  # noqa: E731
    both = any(hours[v] == 3 for v, _ in edges) and any(hours[v] == 12 for v, _ in edges)
    e1, e2 = (bool(at(3, 0) > at(12, 0)), bool(at(3, 1) > at(12, 1))) if both else (None, None)
    keys = [k for k in sorted(edges) if k in fronts and np.isfinite(edges[k]["small"][1])
            and np.isfinite(fronts[k]["small"][1])]
    rho = _rho([edges[k]["small"][1] for k in keys], [fronts[k]["small"][1] for k in keys])
    return [e1, e2, bool(rho < EDGE_RHO_BELOW) if np.isfinite(rho) else None], rho


def edge_test(results):
    """The edge-length test (the curve's static-flow stage's networks and maps): whether the
    shorter mappings' fields are broader and their replay graph's links span farther."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    (fronts, edges, _), hours = _graph_views(files), curve_hours()
    scales, rows = list(next(iter(edges.values()))), []
    for h, here in _by_length(edges, hours):
        rows.append([f"{h:g}"] + [_median_range([e[k][i] for e in here if np.isfinite(e[k][i])], 1)
                                  for k in scales for i in (0, 1)])
    (e1, e2, e3), rho = edge_verdict(edges, fronts, hours)
    return ["#### The edge-length test\n\n",
            f"From the networks and maps of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`. Each length, the median "
            "over the seeds (range) of each scale's field area (the median over its cells with a field of the area "
            "where the cell's settled rate is at least half its largest, m2) and of its replay graph's edge length "
            "(the mean distance between the places, each cell's map cell of largest rate, of the cells each "
            "positive entry of the replay's matrix links, weighted by the entry, m).\n\n",
            _table(["hours per phase"] + [f"{k} {what}" for k in scales for what in ("field area", "edge length")],
                   rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the edge-length test\"), written before the computation: "
            f"(E1) the small scale's median field area larger at 3 h than at 12 h: (E1) {_verdict(e1)}; (E2) its "
            f"median edge length longer at 3 h than at 12 h: (E2) {_verdict(e2)}; (E3) over the mappings (those "
            "where the front's reading is defined), its edge length against its replay front's reading, a rank "
            f"correlation below {EDGE_RHO_BELOW:g}: it is "
            f"{'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so (E3) {_verdict(e3)}.\n\n"]


SPILL_RHO_ABOVE = 0.5  # the spill test: (L2)'s rank correlation


def spill_verdict(edges, hours):
    """(L1) and (L2) of the spill test (docs/fidelity-why.md) over edges {(variant, seed):
    {scale: (field area, edge length, spill)}}: ([(L1), (L2)], L2's rank correlation); (L1)
    None without the lengths it compares."""
    at = lambda h: [e["small"][2] for (v, _), e in edges.items() if hours[v] == h]  # noqa: E731
    l1 = all(np.nanmedian(at(h)) > np.nanmedian(at(12)) for h in REPLAY_CUT_SHORT) \
        if all(at(h) for h in REPLAY_CUT_SHORT + (12,)) else None
    keys = sorted(edges)
    rho = _rho([edges[k]["small"][2] for k in keys], [edges[k]["small"][1] for k in keys])
    return [l1, bool(rho > SPILL_RHO_ABOVE) if np.isfinite(rho) else None], rho


def spill_test(results):
    """The spill test (the curve's static-flow stage's maps): whether the shorter mappings'
    cells are active farther outside their fields, as their replay graph's long links ask."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    edges, hours = _graph_views(files)[1], curve_hours()
    scales, rows = list(next(iter(edges.values()))), []
    for h, here in _by_length(edges, hours):
        rows.append([f"{h:g}"] + [_median_range([100 * e[k][2] for e in here if np.isfinite(e[k][2])]) + "%"
                                  for k in scales])
    (l1, l2), rho = spill_verdict(edges, hours)
    return ["#### The spill test\n\n",
            f"From the maps of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`. Each length, the median over the seeds "
            "(range) of each scale's spill: the median over its cells with a field of the share of the cell's "
            "settled rate, summed over the open map cells, outside its half-maximum field.\n\n",
            _table(["hours per phase"] + [f"{k} spill" for k in scales], rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the spill test\"), written before the computation: (L1) "
            f"the small scale's median spill higher at each of {', '.join(f'{h} h' for h in REPLAY_CUT_SHORT)} than "
            f"at 12 h: (L1) {_verdict(l1)}; (L2) over the mappings, its spill against its replay graph's edge length "
            f"(\"The edge-length test\"), a rank correlation above {SPILL_RHO_ABOVE:g}: it is "
            f"{'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so (L2) {_verdict(l2)}.\n\n"]


OVERLAP_RHO_ABOVE = 0.8  # the overlap test: (O2)'s rank correlation


def overlap_verdict(overlaps, edges, hours):
    """(O1) and (O2) of the overlap test (docs/fidelity-why.md) over overlaps {(variant, seed):
    {scale: overlap length}} and edges (_graph_views'): ([(O1), (O2)], O2's rank correlation);
    (O1) None without both lengths."""
    at = lambda h: [o["small"] for (v, _), o in overlaps.items() if hours[v] == h]  # noqa: E731
    o1 = bool(np.nanmedian(at(3)) > np.nanmedian(at(12))) if at(3) and at(12) else None
    keys = [k for k in sorted(overlaps) if k in edges]
    rho = _rho([overlaps[k]["small"] for k in keys], [edges[k]["small"][1] for k in keys])
    return [o1, bool(rho > OVERLAP_RHO_ABOVE) if np.isfinite(rho) else None], rho


def overlap_test(results):
    """The overlap test (the curve's static-flow stage's maps): whether the fields' overlap
    alone gives the replay graph's links their length."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    (_, edges, overlaps), hours = _graph_views(files), curve_hours()
    scales, rows = list(next(iter(overlaps.values()))), []
    for h, here in _by_length({k: (overlaps[k], edges[k]) for k in overlaps}, hours):
        rows.append([f"{h:g}"] + [_median_range([pair[i][k] if i == 0 else pair[1][k][1] for pair in here], 1)
                                  for k in scales for i in (0, 1)])
    (o1, o2), rho = overlap_verdict(overlaps, edges, hours)
    return ["#### The overlap test\n\n",
            f"From the maps of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`. Each length, the median over the seeds "
            "(range) of each scale's overlap length (the mean distance between the places of every two of its "
            "cells, weighted by the overlap of their settled rates over the open map cells, m) beside its replay "
            "graph's edge length (\"The edge-length test\").\n\n",
            _table(["hours per phase"] + [f"{k} {what}" for k in scales for what in ("overlap", "edge length")],
                   rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the overlap test\"), written before the computation: (O1) "
            f"the small scale's median overlap length longer at 3 h than at 12 h: (O1) {_verdict(o1)}; (O2) over the "
            f"mappings, its overlap length against its edge length, a rank correlation above {OVERLAP_RHO_ABOVE:g}: "
            f"it is {'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so (O2) {_verdict(o2)}.\n\n"]


def multi_field_test(results):
    """The multi-field cut test (the curve's static-flow stage's networks and maps): whether
    replaying without the cells of several fields makes the shorter mappings' reward maps read
    the way round the wall."""
    from . import fidelity_why as why
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    cuts, hours = _replay_cuts(*files, "multi_field"), curve_hours()
    share = lambda h: [c["small"]["share"] for (v, _), c in cuts.items() if hours[v] == h]  # noqa: E731
    mf1 = bool(np.median(share(3)) > np.median(share(12))) if share(3) and share(12) else None
    _, mf2, mf3 = replay_cut_verdict(cuts, hours)
    return ["#### The multi-field cut test\n\n",
            "The replay-cut test's replays (the same networks and maps) with the multi-field cells cut: a cell's "
            f"fields are the connected pieces (8-neighbour) of at least {why.FIELD_LEAST_CELLS} map cells of its "
            "half-maximum field, and a multi-field cell has two or more; the control cuts as many single-field "
            "cells, drawn at random. Each length and scale, the median over the seeds (range) of the multi-field "
            "share of the cells with a field, of the multi-field cells, and of the four readings.\n\n",
            _table(["hours per phase", "scale", "multi-field share", "multi-field cells", "stored", "cut", "control",
                    "dropped"], _cut_rows(cuts, hours, share=True)), "\n",
            "The predictions of docs/fidelity-why.md (\"the multi-field cut test\"), written before the "
            f"computation: (MF1) the small scale's median multi-field share higher at 3 h than at 12 h: (MF1) "
            f"{_verdict(mf1)}; (MF2) at each of {', '.join(f'{h} h' for h in REPLAY_CUT_SHORT)} the cut raises the "
            f"small scale's median reading, and by more than the control: (MF2) {_verdict(mf2)}; (MF3) at 3 h it "
            f"raises it at least halfway towards the 12 h median reading: (MF3) {_verdict(mf3)}.\n\n"]


def replay_cut_test(results):
    """The replay-cut test (the curve's static-flow stage's networks and maps): whether
    replaying without the two-sided cells' adjacency makes the shorter mappings' reward maps
    read the way round the wall."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    cuts, hours = _replay_cuts(*files), curve_hours()
    rows = _cut_rows(cuts, hours)
    v, p1, p2 = replay_cut_verdict(cuts, hours)
    residual = max(s["residual"] for c in cuts.values() for s in c.values())
    return ["#### The replay-cut test\n\n",
            f"From the networks and maps of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`: each scale's replay "
            "recomputed from its stored rates at the goal (the profile's graph replay, in float64), and again with "
            "the two-sided cells' rows and columns of the replay's matrix set to 0 (cut), with as many one-sided "
            "cells' instead (control, drawn at random), and cut with the two-sided cells' reward weights set to 0 "
            "(dropped); each reward map read as the curve's fields test reads it. Each length and scale, the "
            "median over the seeds (range) of the two-sided cells and of the four readings. The largest weight the "
            f"recomputed replay leaves of the stored lasting weights, over every network and scale: {residual:.1e} "
            "(the initial weights are drawn N(0, 1e-4)).\n\n",
            _table(["hours per phase", "scale", "two-sided cells", "stored", "cut", "control", "dropped"], rows),
            "\n",
            "The predictions of docs/fidelity-why.md (\"the replay-cut test\"), written before the computation: (V) "
            f"the replica leaves under {REPLAY_CUT_RESIDUAL:g} at every network: (V) {_verdict(v)}; (P1) at each of "
            f"{', '.join(f'{h} h' for h in REPLAY_CUT_SHORT)} the cut raises the small scale's median reading, and "
            f"by more than the control: (P1) {_verdict(p1)}; (P2) at 3 h it raises it at least halfway towards the "
            f"12 h median reading: (P2) {_verdict(p2)}.\n\n"]


READING_RHO_ABOVE = 0.5  # the reading test at one length: (R1)'s rank correlation


def reading_test(results):
    """The reading test at one length (the map-reading stages' maps beside the wall-end
    replication's trials): whether the large scale's way-round reading ranks e97aea1's 3 h
    mappings as their frozen trials' successes do."""
    more = _history_firsts(results, ("history_frozen_more",))
    files = [_map_reading_files(results, stage) for stage in LEARNING_STAGES]
    if more is None or None in files:
        return []
    fields = {}
    for f in files:
        fields.update({seed: scales for (_, seed), scales in _map_fields(f[0]).items()})
    seeds = sorted(s for s in fields if s in set(more.root_seed))
    reached = [int(more[more.root_seed == s].reached_goal.sum()) for s in seeds]
    reading = [fields[s]["large"][1] for s in seeds]
    rows = [[str(s)] + [f"{fields[s][k][1]:.2f}" for k in fields[s]] + [f"{r} of {int((more.root_seed == s).sum())}"]
            for s, r in zip(seeds, reached)]
    rho = _rho(reading, reached)
    held = bool(np.isfinite(rho) and rho > READING_RHO_ABOVE)
    return ["#### The reading test at one length\n\n",
            f"The maps after goal discovery of `{HISTORY[0]['name']}`'s 3 h mappings (the map-reading and trap "
            f"tests' stages, root seeds {', '.join(map(str, seeds))}): each scale's way-round reading, as the "
            "curve's fields test computes it, and the wall-end replication's frozen trials of the large scale at "
            "that mapping that reached the goal.\n\n",
            _table(["seed"] + [f"{k} reading" for k in next(iter(fields.values()))] + ["trials reached"], rows),
            "\n",
            "The prediction of docs/fidelity-why.md (\"the reading test at one length\"), written before its "
            f"computation: (R1) the large scale's reading ranks the mappings as their trials that reached the goal "
            f"do, a rank correlation above {READING_RHO_ABOVE:g}: it is "
            f"{'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so (R1) {'held' if held else 'did not hold'}.\n\n"]


OVERLAP_STUDY = "overlap"  # the overlap-cut test's study (results/fidelity/overlap/)
OVERLAP_CUT_READING_ABOVE = 0.4  # (K3): the small scale's median way-round reading at the strongest share


def _overlap_cut_files(results):
    """(first-attempt file, its networks, the maps stage's file) of the overlap-cut test, as
    strings, or None before all three exist."""
    here = results / OVERLAP_STUDY
    path, maps = (merged_file(here, "path_efficiency", s) for s in ("overlap_cut", "overlap_cut_maps"))
    nets = here / "exp1_overlap_cut_networks.h5"
    return None if path is None or maps is None or not nets.exists() else (str(path), str(nets), str(maps))


@disk_cached
def _overlap_cut_networks(nets_path, curve_nets_path):
    """{(variant, seed): (every scale's BVC-to-place-cell weights equal to the curve's 3 h
    mapping's of that seed, every array of every scale equal to it, {scale: its adjacency norm,
    A and B together (Frobenius)})} of the overlap-cut test's networks."""
    from . import fidelity_why as why
    from .networks import load_networks
    base, out = LAST_COMMIT_MAPPINGS[0]["name"], {}
    with load_networks(nets_path) as nets, load_networks(curve_nets_path) as curve:
        for variant, seed, world in nets.keys:
            mine, theirs = nets.network(world, seed, variant).scales, curve.network(world, seed, base).scales
            fields = all(np.array_equal(mine[k].w_pb, theirs[k].w_pb) for k in mine)
            whole = fields and all(np.array_equal(getattr(mine[k], a), getattr(theirs[k], a)) for k in mine
                                   for a in ("adjacency_a", "adjacency_b", "reward", "reward_lasting"))
            norms = {k: why.adjacency_norm(n) for k, n in mine.items()}
            out[(variant, seed)] = (fields, whole, norms)
    return out


@disk_cached
def _overlap_cut_maps(maps_path, curve_maps_path):
    """The overlap-cut test's uncut maps against the curve flows' 3 h ones, and the fields'
    overlap as each share's rule sees it: ({seed: (trial 0's steps equal, every scale's place
    rates and reward map equal)}, {seed: {share: the small scale's cut_overlap_length}})."""
    from . import fidelity_why as why
    base, same, cut = LAST_COMMIT_MAPPINGS[0]["name"], {}, {}
    with load(Path(maps_path)) as res, load(Path(curve_maps_path)) as curve:
        for variant, seed in _mappings(res.trials):
            if variant != base:
                continue
            firsts = [t[(t.variant == base) & (t.root_seed == seed) & (t["index"] == 0)].steps.tolist()
                      for t in (res.trials, curve.trials)]
            ms, theirs = (r.map_set(FLOW_WORLD, variant=base, root_seed=seed) for r in (res, curve))
            maps = all(np.array_equal(ms.place_rates(k), theirs.place_rates(k), equal_nan=True)
                       and np.array_equal(ms.reward(k), theirs.reward(k), equal_nan=True) for k in ms.scales)
            same[seed] = (firsts[0] == firsts[1] and len(firsts[0]) == 1, maps)
            rates = ms.place_rates("small")
            cut[seed] = {share: why.cut_overlap_length(ms, rates, share) for share in OVERLAP_CUT_SHARES}
    return same, cut


def _cut_graph_row(label, keys, views, seen, norms):
    """A row of the overlap-cut tests' graph table over the mappings `keys` ((variant, seed)):
    the small scale's overlap as its rule sees it (`seen`, one per key), its edge length and
    front reading, each scale's way-round reading (views: _graph_views' fronts, edges), and
    each scale's adjacency norm ({key: {scale: norm}}, or None: dashes)."""
    fronts, edges = views
    med = lambda xs, digits: _median_range([x for x in xs if np.isfinite(x)], digits)  # noqa: E731
    scales = list(fronts[keys[0]])
    return ([label, med(seen, 2), med([edges[k]["small"][1] for k in keys], 1),
             med([fronts[k]["small"][1] for k in keys], 2)] + [med([fronts[k][s][0] for k in keys], 2) for s in scales]
            + [med([norms[k][s] for k in keys], 0) if norms else "-" for s in scales])


def overlap_cut_verdict(timeouts, graphs, nets, control):
    """(K0)-(K4) of the overlap-cut test (docs/fidelity-why.md). timeouts: {variant: the pooled
    multiscale time-outs} (beside_probe's); graphs: {(variant, seed): {scale: (way-round
    reading, front reading, edge length)}}; nets: _overlap_cut_networks; control: (the uncut
    first attempts equal the probe's, _overlap_cut_maps' first part). [(K0), ..., (K4)], each
    None without its input."""
    base, cuts = OVERLAP_CUT[0]["name"], [v["name"] for v in OVERLAP_CUT[1:]]
    uncut_nets = [whole for (v, _), (_, whole, _) in nets.items() if v == base]
    k0 = (control[0] and bool(uncut_nets) and all(uncut_nets) and bool(control[1])
          and all(a and b for a, b in control[1].values()))
    k1 = all(fields for (v, _), (fields, _, _) in nets.items() if v in cuts) if nets else None
    edge = {v: np.nanmedian([g["small"][2] for (w, _), g in graphs.items() if w == v]) for v in [base, *cuts]}
    k2 = all(edge[a] > edge[b] for a, b in zip([base, *cuts], cuts))
    reading = np.nanmedian([g["small"][0] for (w, _), g in graphs.items() if w == cuts[-1]])
    short, longer = (timeouts[v["name"]] for v in LAST_COMMIT_MAPPINGS)
    k4 = timeouts[cuts[-1]] < (short + longer) / 2
    return [bool(k0), k1, bool(k2), bool(reading > OVERLAP_CUT_READING_ABOVE), bool(k4)]


def _long_cut_row(fronts, edges, overlaps):
    """The overlap-cut tests' graph-table row of the curve's uncut 12 h mapping (_graph_views)."""
    keys = sorted(k for k in fronts if k[0] == last_commit_mapped(12)["name"])
    return _cut_graph_row("12 h, uncut (the curve's)", keys, (fronts, edges), [overlaps[k]["small"] for k in keys],
                          None)


def overlap_cut_test(results):
    """The overlap-cut test (the overlap study's overlap_cut and overlap_cut_maps stages):
    whether the 3 h mapping's adjacency, learned on only each step's strongest rates, gives the
    longer mappings' replay graph, reward maps and first attempts."""
    files = _overlap_cut_files(results)
    history = results / "history"
    curve = _map_reading_files(results, CURVE_FLOW_STAGE)
    curve_nets = history / "exp1_history_mapping_curve_networks.h5"
    if files is None or curve is None or not curve_nets.exists():
        return []
    path, nets_path, maps_path = files
    base, cuts = OVERLAP_CUT[0]["name"], [v["name"] for v in OVERLAP_CUT[1:]]
    got = beside_probe(history, "overlap_cut", cuts, here=results / OVERLAP_STUDY)
    if got is None:
        return []
    rows, timeouts = got
    # The uncut rows against the probe's 3 h ones, the same trial seeds.
    keys = ["root_seed", "strategy", "index"]
    probe = merged_file(history, "path_efficiency", "history_last_commit_6h")
    mine, theirs = (t[(t.variant == base) & (t.attempt == 0)].sort_values(keys)[keys + ["steps", "timed_out"]]
                    .reset_index(drop=True) for t in (_draw_free_trials(path), _draw_free_trials(probe)))
    theirs = theirs[theirs.root_seed.isin(set(mine.root_seed))].reset_index(drop=True)
    firsts_same = len(mine) > 0 and mine.equals(theirs)
    nets = _overlap_cut_networks(nets_path, str(curve_nets))
    same, cut_overlap = _overlap_cut_maps(maps_path, curve[0])
    fronts, edges, overlaps = _graph_views((maps_path, nets_path))
    graphs = {k: {s: (fronts[k][s][0], fronts[k][s][1], edges[k][s][1]) for s in fronts[k]} for k in fronts}
    verdicts = overlap_cut_verdict(timeouts, graphs, nets, (firsts_same, same))
    long_fronts, long_edges, long_overlaps = _graph_views(curve)
    scales = list(next(iter(fronts.values())))
    norms = {k: n for k, (_, _, n) in nets.items()}
    table = []
    for label, v, share in [("3 h, uncut", base, None)] + [(f"3 h, share {s:g}", n, s) for s, n in
                                                            zip(OVERLAP_CUT_SHARES, cuts)]:
        keys_v = sorted(k for k in fronts if k[0] == v)
        seen = [overlaps[k]["small"] if share is None else cut_overlap[k[1]][share] for k in keys_v]
        table.append(_cut_graph_row(label, keys_v, (fronts, edges), seen, norms))
    table.append(_long_cut_row(long_fronts, long_edges, long_overlaps))
    maps_same = sum(a and b for a, b in same.values())
    uncut_whole = sum(whole for (v, _), (_, whole, _) in nets.items() if v == base)
    fields_kept = sum(fields for (v, _), (fields, _, _) in nets.items() if v in cuts)
    short, longer = (timeouts[v["name"]] for v in LAST_COMMIT_MAPPINGS)
    k = [_verdict(x) for x in verdicts]
    here = results / OVERLAP_STUDY
    return ["#### The overlap-cut test\n\n",
            "From `scripts/fidelity --stage overlap_cut` and `--stage overlap_cut_maps` (a study of its own, "
            "results/fidelity/overlap/, whose code adds `params.stdp_rate_share`; the finals' name, so the "
            f"probe's mapping and trial seeds): `{base}`, the last commit's profile with MODEL.md's 3 h mapping, "
            "and the same with the adjacency rule seeing, on each step, only the place-cell rates of at least a "
            f"share ({', '.join(f'{x:g}' for x in OVERLAP_CUT_SHARES)}) of the scale's largest (a diagnostic "
            "of msnav's own with no source), in Env 4, every strategy, 20 first attempts, beside the probe's 6 h "
            "rows. Each seed: the multiscale agent's time-outs (of 20), then its mean over the best single "
            f"scale's (time-outs at the limit). Wall time: {_wall_time(_times(here), 'exp1_overlap_cut')}, and "
            f"{_wall_time(_times(here), 'exp1_overlap_cut_networks')} for `msnav map`; the maps stage "
            f"{_wall_time(_times(here), 'exp1_overlap_cut_maps')}.\n\n",
            _table(_beside_header([f"share {x:g}" for x in OVERLAP_CUT_SHARES]), rows), "\n",
            f"The control: the uncut rows against the probe's 3 h ones, {len(mine)} first attempts here, "
            f"{len(theirs)} there, {'every one with the same steps' if firsts_same else 'not the same steps'}; "
            f"its networks equal to the curve's 3 h ones, every array of every scale, at {uncut_whole} of "
            f"{sum(v == base for v, _ in nets)} seeds; its trial 0 and maps after goal discovery equal to the "
            f"curve flows' at {maps_same} of {len(same)} seeds. The cuts' BVC-to-place-cell weights equal to the "
            f"curve's 3 h ones at {fields_kept} of {sum(v in cuts for v, _ in nets)} mappings.\n\n",
            "Each mapping, the median over the seeds (range): the small scale's fields' overlap as its rule sees "
            "it (the overlap test's length over the settled rates cut at the share at each map cell, the places "
            "kept; uncut at 3 h and 12 h), its replay graph's edge length (m) and replay front's reading, each "
            "scale's reward-map way-round reading, and each scale's adjacency norm (A and B together; the "
            "mapping-length curve's table gives 12 h's).\n\n",
            _table(["mapping", "small overlap seen (m)", "small edge length (m)", "small front reading"]
                   + [f"{s} reading" for s in scales] + [f"{s} adjacency" for s in scales], table), "\n",
            "The predictions of docs/fidelity-why.md (\"the overlap-cut test\"), written before the run: (K0) the "
            f"uncut control the probe's first attempts, the curve's networks and the curve flows' trial 0 and maps "
            f"again, bit for bit: (K0) {k[0]}; (K1) every cut mapping's fields the curve's 3 h ones: (K1) {k[1]}; "
            "(K2) the small scale's median edge length falling from uncut through each share: (K2) "
            f"{k[2]}; (K3) its median way-round reading at share {OVERLAP_CUT_SHARES[-1]:g} above "
            f"{OVERLAP_CUT_READING_ABOVE:g}: (K3) {k[3]}; (K4) the multiscale agent's pooled time-outs at share "
            f"{OVERLAP_CUT_SHARES[-1]:g} ({timeouts[cuts[-1]]}) below halfway ({(short + longer) / 2:g}) between "
            f"the probe's 3 h and 6 h mappings' ({short} and {longer}): (K4) {k[4]}.\n\n"]


OVERLAP_SIZE_WITHIN = 0.1  # (N1): each scale's size-matched adjacency norm within this share of its uncut one


def size_matched_verdict(timeouts, readings, nets, uncut):
    """(N1)-(N3) of the size-matched cut (docs/fidelity-why.md). timeouts: beside_probe's;
    readings: the small scale's way-round reading at each seed; nets: _overlap_cut_networks of
    the size-matched networks; uncut: {seed: {scale: the uncut adjacency norm}}. [(N1), (N2),
    (N3)]."""
    sized = OVERLAP_CUT_SIZED[0]["name"]
    n1 = bool(nets) and all(fields and all(abs(norm[k] / uncut[seed][k] - 1) <= OVERLAP_SIZE_WITHIN for k in norm)
                            for (_, seed), (fields, _, norm) in nets.items())
    short, longer = (timeouts[v["name"]] for v in LAST_COMMIT_MAPPINGS)
    return [n1, bool(np.nanmedian(readings) > OVERLAP_CUT_READING_ABOVE) if readings else None,
            bool(timeouts[sized] < (short + longer) / 2)]


def size_matched_test(results):
    """The size-matched cut (the overlap study's overlap_cut_sized stages): the strongest cut
    with each scale's adjacency at its uncut size, beside the cut and uncut 3 h mappings."""
    files, here = _overlap_cut_files(results), results / OVERLAP_STUDY
    curve = _map_reading_files(results, CURVE_FLOW_STAGE)
    curve_nets = results / "history" / "exp1_history_mapping_curve_networks.h5"
    sized_maps = merged_file(here, "path_efficiency", "overlap_cut_sized_maps")
    sized_nets = here / "exp1_overlap_cut_sized_networks.h5"
    if files is None or curve is None or sized_maps is None or not sized_nets.exists():
        return []
    sized, strongest, base = OVERLAP_CUT_SIZED[0]["name"], OVERLAP_CUT[-1]["name"], OVERLAP_CUT[0]["name"]
    got = beside_probe(results / "history", ["overlap_cut", "overlap_cut_sized"], [strongest, sized], here=here)
    if got is None:
        return []
    rows, timeouts = got
    nets = _overlap_cut_networks(files[1], str(curve_nets))
    mine = _overlap_cut_networks(str(sized_nets), str(curve_nets))
    _, cut_overlap = _overlap_cut_maps(files[2], curve[0])
    views, sized_views = _graph_views(files[2:0:-1]), _graph_views((str(sized_maps), str(sized_nets)))
    share = OVERLAP_CUT_SHARES[-1]
    table = []
    for label, v, (fronts, edges, overlaps), norms in [
            ("3 h, uncut", base, views, nets), (f"3 h, share {share:g}", strongest, views, nets),
            (f"3 h, share {share:g}, size-matched", sized, sized_views, mine)]:
        keys = sorted(k for k in fronts if k[0] == v)
        seen = [overlaps[k]["small"] if v == base else cut_overlap[k[1]][share] for k in keys]
        table.append(_cut_graph_row(label, keys, (fronts, edges), seen, {k: n for k, (_, _, n) in norms.items()}))
    table.append(_long_cut_row(*_graph_views(curve)))
    uncut = {seed: n for (v, seed), (_, _, n) in nets.items() if v == base}
    readings = [f["small"][0] for (v, _), f in sized_views[0].items() if v == sized]
    k = [_verdict(x) for x in size_matched_verdict(timeouts, readings, mine, uncut)]
    worst = max(abs(n[s] / uncut[seed][s] - 1) for (_, seed), (_, _, n) in mine.items() for s in n)
    short, longer = (timeouts[v["name"]] for v in LAST_COMMIT_MAPPINGS)
    factors = ", ".join(f"{s} {f:g}" for s, f in OVERLAP_SIZE_FACTORS.items())
    return ["#### The size-matched cut\n\n",
            "From `scripts/fidelity --stage overlap_cut_sized` and `--stage overlap_cut_sized_maps` (the overlap "
            f"study's code, the same seeds and sizes): `{sized}`, the overlap-cut test's strongest cut (share "
            f"{share:g}) with each scale's adjacency rate raised by the median over the seeds of its uncut "
            f"adjacency norm over its cut one's ({factors}; a diagnostic with no source), beside the cut and the "
            "probe's 3 h and 6 h rows. Each seed: the multiscale agent's time-outs (of 20), then its mean over the "
            "best single scale's (time-outs at the limit). Wall time: "
            f"{_wall_time(_times(here), 'exp1_overlap_cut_sized')}, "
            f"and {_wall_time(_times(here), 'exp1_overlap_cut_sized_networks')} for `msnav map`; the maps stage "
            f"{_wall_time(_times(here), 'exp1_overlap_cut_sized_maps')}.\n\n",
            _table(_beside_header([f"share {share:g}", "size-matched"]), rows), "\n",
            "The graph measures as in the overlap-cut test, the median over the seeds (range).\n\n",
            _table(["mapping", "small overlap seen (m)", "small edge length (m)", "small front reading"]
                   + [f"{s} reading" for s in OVERLAP_SIZE_FACTORS] + [f"{s} adjacency" for s in OVERLAP_SIZE_FACTORS],
                   table), "\n",
            "The predictions of docs/fidelity-why.md (\"the size-matched cut\"), written before the run: (N1) the "
            "fields the curve's 3 h ones and each scale's adjacency norm within "
            f"{100 * OVERLAP_SIZE_WITHIN:g}% of its uncut one's at every seed (at most {100 * worst:.1f}% from it): "
            f"(N1) {k[0]}; (N2) the small scale's median way-round reading above {OVERLAP_CUT_READING_ABOVE:g}: (N2) "
            f"{k[1]}; (N3) the multiscale agent's pooled time-outs ({timeouts[sized]}) below halfway "
            f"({(short + longer) / 2:g}) between the probe's 3 h and 6 h mappings': (N3) {k[2]}.\n\n"]


READOUT_LONG_ABOVE, READOUT_SHORT_BELOW = 0.8, 0.6  # (W1): the ideal readout's median at 12 h and at 3 h
READOUT_GAP_AT_LEAST = 0.2  # (W2): the weights' own reading over the map's at the strongest cut
ARRIVAL_RHO_ABOVE, ARRIVAL_LONG_ABOVE = 0.8, 0.6  # (W3): against the weights' over the curve; (W4): at 12 h


def _mapping_scales(res, nets):
    """(variant, seed, its Env 4 map set, its network's scales, its variant's params) of each
    mapping in an open result file with maps after goal discovery and its open network file."""
    from . import fidelity_why as why
    params = why._params(res)
    for variant, seed in _mappings(res.trials):
        yield (variant, seed, res.map_set(FLOW_WORLD, variant=variant, root_seed=seed),
               nets.network(FLOW_WORLD, root_seed=seed, variant=variant).scales, params[variant])


@disk_cached
def _readouts(path, nets_path):
    """{(variant, seed): {scale: (its ideal readout, its weights' own reading, its replay's
    arrival's own reading)}} of a stage's Env 4 maps after goal discovery and networks
    (fidelity_why.ideal_readout; weight_reading of the network's weights after goal discovery,
    and of its replay's arrival, negated: fidelity_why.replay_arrival from its rates at the goal)."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, params in _mapping_scales(res, nets):
            eps, clamp = float(params["reward_epsilon"]), float(params["reward_clamp"])
            here = out[(variant, seed)] = {}
            for k in ms.scales:
                rates, net = ms.place_rates(k), scales[k]
                arrival = why.replay_arrival(net.adjacency_a, net.adjacency_b, net.activity["v"],
                                             int(params["replay_steps"]))
                here[k] = (why.ideal_readout(ms, rates, world, eps, clamp),
                           why.weight_reading(ms, rates, net.reward, world),
                           why.weight_reading(ms, rates, -arrival.astype(float), world))
    return out


def readout_verdict(rows):
    """(W1)-(W4) of the readout and arrival tests (docs/fidelity-why.md) over rows {mapping
    label: {scale: ([ideal readouts], [weights' readings], [map readings], [arrivals'
    readings]) over the seeds}}, labels "<hours> h" (the curve's) and "share 0.9" (the
    strongest cut): ([(W1), (W2), (W3), (W4)], (W3)'s rank correlation); each None without its
    rows."""
    med = lambda label, i: float(np.nanmedian(rows[label]["small"][i]))  # noqa: E731
    cut = f"share {OVERLAP_CUT_SHARES[-1]:g}"
    w1 = (med("12 h", 0) > READOUT_LONG_ABOVE and med("3 h", 0) < READOUT_SHORT_BELOW) \
        if "3 h" in rows and "12 h" in rows else None
    w2 = med(cut, 1) - med(cut, 2) >= READOUT_GAP_AT_LEAST if cut in rows else None
    curve = [x for x in rows if x.endswith(" h")]
    pairs = [(w, a) for x in curve for w, a in zip(rows[x]["small"][1], rows[x]["small"][3])
             if np.isfinite(w) and np.isfinite(a)]
    rho = _rho(*zip(*pairs)) if len(pairs) > 2 else np.nan
    w3 = bool(rho > ARRIVAL_RHO_ABOVE) if np.isfinite(rho) else None
    w4 = med("12 h", 3) > ARRIVAL_LONG_ABOVE if "12 h" in rows else None
    return [w1, w2, w3, w4], rho


def readout_test(results):
    """The readout test (the curve flows' and the overlap study's maps and networks): whether
    the 3 h fields blur any reward map read through them, and whether the cut's weights are
    ordered better than their maps read."""
    sources = _readout_sources(results)
    if not sources:
        return []
    rows = {}
    for (maps, nets), labels in sources:
        fields = _map_fields(maps)
        for (v, seed), scales in _readouts(maps, nets).items():
            if v not in labels:
                continue
            for k, (ideal, weights, arrival) in scales.items():
                cell = rows.setdefault(labels[v], {}).setdefault(k, ([], [], [], []))
                for i, x in enumerate((ideal, weights, fields[(v, seed)][k][1], arrival)):
                    cell[i].append(x)
    scales = list(next(iter(rows.values())))
    med = lambda xs: "-" if not np.isfinite(xs).any() else f"{np.nanmedian(xs):.2f}"  # noqa: E731
    table = [[x] + [med(rows[x][k][i]) for k in scales for i in (0, 1, 3, 2)] for x in _row_order(rows)]
    verdicts, rho = readout_verdict(rows)
    w1, w2, w3, w4 = (_verdict(x) for x in verdicts)
    cut = f"share {OVERLAP_CUT_SHARES[-1]:g}"
    return ["#### The readout test\n\n",
            f"From the maps after goal discovery and the networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` "
            "(each mapping length) and of the overlap study's maps stages (the strongest cut, alone and "
            "size-matched). Each mapping and scale, the median over the seeds of: the ideal readout (the reward "
            "weights set to each cell's closeness to the goal along the way round at its place, read through the "
            "mapping's rates as the model reads a reward map, then by the way-round reading), the weights' own "
            "reading (over the cells with a field placed on the start's side, the rank correlation between the "
            "stored weights after goal discovery and that closeness), the replay's arrival's own reading (the "
            "same, of each cell's arrival in the replay from the stored rates at the goal, negated: \"The "
            "replay-front test\"), and the map's way-round reading (\"The curve's fields test\").\n\n",
            _table(["mapping"] + [f"{k} {what}" for k in scales for what in ("ideal", "weights", "arrival", "map")],
                   table),
            "\n",
            "The predictions of docs/fidelity-why.md (\"the readout test\"), written before the computation: (W1) "
            f"the small scale's ideal readout above {READOUT_LONG_ABOVE:g} at 12 h and below "
            f"{READOUT_SHORT_BELOW:g} at 3 h: (W1) {w1}; (W2) at the strongest cut ({cut}) its weights' own reading "
            f"above its map's by at least {READOUT_GAP_AT_LEAST:g}: (W2) {w2}. And of the arrival test: (W3) over the "
            "curve's mappings, the small scale's arrival's own reading against its weights', a rank correlation "
            f"above {ARRIVAL_RHO_ABOVE:g}: it is {'-' if not np.isfinite(rho) else f'{rho:.2f}'}, so (W3) {w3}; (W4) "
            f"its median at 12 h above {ARRIVAL_LONG_ABOVE:g}: (W4) {w4}.\n\n"]


START_GAIN_AT_LEAST = 0.2  # (V1): the cut start's gain in the 3 h weights' own reading
START_SHARE = 0.9  # the start test's cut of the rates at the goal (the overlap-cut test's strongest share)


@disk_cached
def _start_cuts(path, nets_path):
    """{(variant, seed): {scale: fidelity_why.start_cut at START_SHARE}} of a stage's Env 4 maps
    after goal discovery and networks."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, params in _mapping_scales(res, nets):
            out[(variant, seed)] = {k: why.start_cut(ms, ms.place_rates(k), scales[k], world, params, START_SHARE)
                                    for k in ms.scales}
    return out


def _readout_sources(results):
    """[((maps file, networks file), {variant: its row's label})] of the readout and start tests:
    the curve flows' mappings by their length, and the overlap study's strongest cut, alone and
    size-matched, where their files are there."""
    curve = _map_reading_files(results, CURVE_FLOW_STAGE)
    if curve is None:
        return []
    here, cut = results / OVERLAP_STUDY, f"share {OVERLAP_CUT_SHARES[-1]:g}"
    sources = [(curve, {v: f"{h:g} h" for v, h in curve_hours().items()})]
    files = _overlap_cut_files(results)
    if files is not None:
        sources.append(((files[2], files[1]), {OVERLAP_CUT[-1]["name"]: cut}))
    sized_maps, sized_nets = merged_file(here, "path_efficiency", "overlap_cut_sized_maps"), \
        here / "exp1_overlap_cut_sized_networks.h5"
    if sized_maps is not None and sized_nets.exists():
        sources.append(((str(sized_maps), str(sized_nets)), {OVERLAP_CUT_SIZED[0]["name"]: f"{cut}, size-matched"}))
    return sources


def _row_order(labels):
    """The readout and start tests' rows: the curve's lengths in order, then the cuts."""
    return sorted((x for x in labels if x.endswith(" h")), key=lambda x: float(x[:-2])) + \
        [x for x in labels if not x.endswith(" h")]


def start_verdict(rows):
    """(V1) and (V2) of the start test (docs/fidelity-why.md) over rows {label: {scale: ([stored
    weights' readings], [the cut start's], [stored maps' readings], [the cut start's])}}; each
    None without its row."""
    med = lambda label, i: float(np.nanmedian(rows[label]["small"][i]))  # noqa: E731
    cut = f"share {OVERLAP_CUT_SHARES[-1]:g}"
    v1 = med("3 h", 1) - med("3 h", 0) >= START_GAIN_AT_LEAST if "3 h" in rows else None
    v2 = med(cut, 3) > OVERLAP_CUT_READING_ABOVE if cut in rows else None
    return [v1, v2]


def start_test(results):
    """The start test (the readout test's maps and networks): whether replaying from only the
    strongest rates at the goal orders the shorter mappings' reward weights."""
    sources = _readout_sources(results)
    if not sources:
        return []
    rows = {}
    for (maps, nets), labels in sources:
        stored, fields = _readouts(maps, nets), _map_fields(maps)
        for key, scales in _start_cuts(maps, nets).items():
            if key[0] not in labels:
                continue
            for k, (weights, reading) in scales.items():
                cell = rows.setdefault(labels[key[0]], {}).setdefault(k, ([], [], [], []))
                for i, x in enumerate((stored[key][k][1], weights, fields[key][k][1], reading)):
                    cell[i].append(x)
    scales = list(next(iter(rows.values())))
    med = lambda xs: "-" if not np.isfinite(xs).any() else f"{np.nanmedian(xs):.2f}"  # noqa: E731
    table = [[x] + [med(rows[x][k][i]) for k in scales for i in range(4)] for x in _row_order(rows)]
    v1, v2 = (_verdict(x) for x in start_verdict(rows))
    return ["#### The start test\n\n",
            "The readout test's maps and networks, each scale's stored network replayed again (float64) from its "
            f"rates at the goal cut at {START_SHARE:g} of their largest (the cells below set to 0), the update added "
            "to the weights before the stored replay. Each mapping and scale, the median over the seeds of the "
            "weights' own reading and the map's way-round reading, stored and from the cut start.\n\n",
            _table(["mapping"] + [f"{k} {what}" for k in scales for what in
                                  ("weights", "weights, cut start", "map", "map, cut start")], table), "\n",
            "The predictions of docs/fidelity-why.md (\"the start test\"), written before the computation: (V1) at "
            "3 h the cut start raising the small scale's median weights' own reading by at least "
            f"{START_GAIN_AT_LEAST:g}: (V1) {v1}; (V2) at the strongest cut its median map reading from the cut start "
            f"above {OVERLAP_CUT_READING_ABOVE:g}: (V2) {v2}.\n\n"]


SIZE_GAIN_AT_LEAST = 0.2  # (Z1): the 12 h size's gain in the 3 h weights' own reading


@disk_cached
def _sized_replays(path, nets_path):
    """{(variant, seed): {scale: (fidelity_why.replay_again with the adjacency times the ratio of
    its seed's 12 h adjacency norm to its own, that ratio)}} of the curve flows' mappings."""
    from . import fidelity_why as why
    from .networks import load_networks
    longest, out = last_commit_mapped(12)["name"], {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, params in _mapping_scales(res, nets):
            long_scales = nets.network(FLOW_WORLD, root_seed=seed, variant=longest).scales
            here = out[(variant, seed)] = {}
            for k in ms.scales:
                factor = why.adjacency_norm(long_scales[k]) / why.adjacency_norm(scales[k])
                here[k] = (why.replay_again(ms, ms.place_rates(k), scales[k], world, params, factor=factor), factor)
    return out


def size_test(results):
    """The size test (the curve flows' maps and networks): whether 12 h's adjacency size alone
    orders the shorter mappings' reward weights."""
    curve = _map_reading_files(results, CURVE_FLOW_STAGE)
    if curve is None:
        return []
    hours, stored, fields, sized = curve_hours(), _readouts(*curve), _map_fields(curve[0]), _sized_replays(*curve)
    scales = list(next(iter(sized.values())))
    rows, gain = [], None
    med = lambda xs, digits=2: "-" if not np.isfinite(xs).any() else f"{np.nanmedian(xs):.{digits}f}"  # noqa: E731
    for h in sorted({hours[v] for v, _ in sized}):
        keys = sorted(k for k in sized if hours[k[0]] == h)
        cells = []
        for s in scales:
            columns = ([stored[k][s][1] for k in keys], [sized[k][s][0][0] for k in keys],
                       [fields[k][s][1] for k in keys], [sized[k][s][0][1] for k in keys])
            cells += [med([sized[k][s][1] for k in keys], 1)] + [med(c) for c in columns]
            if h == 3 and s == "small":
                gain = float(np.nanmedian(columns[1]) - np.nanmedian(columns[0]))
        rows.append([f"{h:g} h"] + cells)
    z1 = None if gain is None else gain >= SIZE_GAIN_AT_LEAST
    return ["#### The size test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`: each mapping's stored "
            "networks replayed again (float64, from the stored rates at the goal) with each scale's adjacency "
            "multiplied by the ratio of its seed's 12 h adjacency norm to its own, the update added to the weights "
            "before the stored replay. Each length and scale, the median over the seeds of that ratio, and of the "
            "weights' own reading and the map's way-round reading, stored and at the 12 h size.\n\n",
            _table(["mapping"] + [f"{k} {what}" for k in scales for what in
                                  ("size ratio", "weights", "weights, 12 h size", "map", "map, 12 h size")], rows),
            "\n",
            "The prediction of docs/fidelity-why.md (\"the size test\"), written before the computation: (Z1) at "
            "3 h the 12 h size raising the small scale's median weights' own reading by at least "
            f"{SIZE_GAIN_AT_LEAST:g}: it gains {'-' if gain is None else f'{gain:.2f}'}, so (Z1) {_verdict(z1)}.\n\n"]


@disk_cached
def _far_links(path, nets_path, way_round=False):
    """{(variant, seed): {scale: fidelity_why.far_link_replay (its links near by the way round
    the wall if `way_round`)}} of a maps stage's mappings."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, params in _mapping_scales(res, nets):
            out[(variant, seed)] = {k: why.far_link_replay(ms, ms.place_rates(k), scales[k], world, params,
                                                           way_round=way_round) for k in ms.scales}
    return out


NEAR_FLOW_HOURS = (3, 12)  # the near-link flow test's mapping lengths


def _near_flow_inputs(res, nets):
    """Each NEAR_FLOW_HOURS trial 0 of the curve flows' open result file and networks as the
    near-link, ideal-map and screened-preplay flow tests follow it: (variant, seed, its Env 4 map
    set, its network's scales, its variant's params, its strategy's scales, the flows' starts,
    drive length and decisions: fidelity_why.flow_starts, its median drive in m,
    pooled_flow_decisions)."""
    from . import fidelity_why as why
    hours, params, t = curve_hours(), why._params(res), res.trials
    steps = {int(p["decision_steps"]) for p in params.values()}
    decisions = pooled_flow_decisions(t[t.world == FLOW_WORLD], steps.pop()) if len(steps) == 1 else None
    starts = why.flow_starts(res.world_data[FLOW_WORLD])
    for (variant, seed, strategy), idx, traj, _, _ in why._episode_paths(res, world=FLOW_WORLD):
        if hours[variant] in NEAR_FLOW_HOURS:
            yield (variant, seed, res.map_set(FLOW_WORLD, variant=variant, root_seed=seed),
                   nets.network(FLOW_WORLD, root_seed=seed, variant=variant).scales, params[variant],
                   res.strategy_scales(variant, strategy),
                   (starts, why.finite_median(why.drive_lengths(res, idx, traj)), decisions))


def _flow_counts(files, altered, kinds):
    """_flow_tally of a map-reading stage's (file, networks) `files`, against their stored curve
    flows (_curve_flows) in their world: (goal, the stored flows' counts alone {hours: (flows
    reaching the goal, flows)}, the table's rows)."""
    with load(Path(files[0])) as res:
        world = res.world_data[FLOW_WORLD]
    goal, rows = _flow_tally(_curve_flows(*files), altered, kinds, world)
    return goal, {h: goal[(h, kinds[0])] for h in NEAR_FLOW_HOURS if (h, kinds[0]) in goal}, rows


def _past_the_wall(flow, world):
    """Whether a static flow (fidelity_why.static_flow's) reached the goal or ended past the wall's
    line, off the start's side (fidelity_why.on_start_side)."""
    from . import fidelity_why as why
    return flow[0] == "goal" or not bool(why.on_start_side(np.asarray(flow[3], float)[None, :2], world)[0])


def _flow_tally(stored, altered, kinds, world):
    """The flow tests' counts: (goal {(hours, name): (flows reaching the goal, flows)} of the
    `altered` flows {(variant, seed): {name: flows}}, and under kinds[0] of the `stored` curve
    flows (_curve_flows) at the same mappings; the table's rows: each seed's flows reaching the
    goal, and in brackets those that reached it or ended past `world`'s wall's line
    (_past_the_wall), then all seeds', at each NEAR_FLOW_HOURS length and each of `kinds`)."""
    hours, goal, past, grid = curve_hours(), {}, {}, {}
    for (v, seed), flows in sorted(altered.items()):
        if kinds[0] in flows:
            raise ValueError(f"_flow_tally: the altered flows' name {kinds[0]!r} is the stored flows' column")
        for name, fl in {kinds[0]: stored[(v, seed)][4], **flows}.items():
            key, n, out = (hours[v], name), sum(f[0] == "goal" for f in fl), sum(_past_the_wall(f, world) for f in fl)
            goal[key] = (goal.get(key, (0, 0))[0] + n, goal.get(key, (0, 0))[1] + len(fl))
            past[key] = past.get(key, 0) + out
            grid.setdefault(seed, {})[key] = f"{n} of {len(fl)} ({out})"
    cells = [(h, k) for h in NEAR_FLOW_HOURS for k in kinds]
    rows = [[str(s)] + [grid[s].get(c, "-") for c in cells] for s in sorted(grid)]
    return goal, rows + [["all"] + [f"{_frac(goal[c])} ({past[c]})" if c in goal else "-" for c in cells]]


@disk_cached
def _near_flows(path, nets_path, alone=None, way_round=False):
    """{(variant, seed): {"weights", "whole": fidelity_why.static_flow from flow_starts}} of the
    curve flows' NEAR_FLOW_HOURS mappings (_near_flow_inputs), the multiscale agent's three
    scales fused as _curve_flows fuses them (or the scale `alone`, with "stored": its stored
    network too), each scale's network fidelity_why.near_link_network (its links near by the way
    round the wall if `way_round`): "weights" with its preplay through the stored adjacency,
    "whole" through the near links."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p, fused, flow in _near_flow_inputs(res, nets):
            here = out[(variant, seed)] = {}
            for name, preplay in (("weights", False), ("whole", True)) + ((("stored", None),) if alone else ()):
                q = [why.PreplayGrid(ms.place_rates(k), scales[k] if preplay is None else
                                     why.near_link_network(ms, ms.place_rates(k), scales[k], p, preplay,
                                                           world=world if way_round else None),
                                     float(p["reward_epsilon"]), float(p["reward_clamp"]))
                     for k in (fused if alone is None else [alone])]
                here[name] = why.static_flow(ms, q, world, p, *flow)
    return out


FAR_SPREAD_AT_LEAST = 0.9  # (F1): the stored update's rank correlation with the two-step spread
FAR_BETTER_SEEDS = 5       # (F3): seeds of 6 at each length from 3 h on where the near links read better


def _seed_list(by_mapping):
    """"root seeds 1, 2, 3" of the mappings {(variant, seed): ...} of a section."""
    return "root seeds " + ", ".join(str(x) for x in sorted({seed for _, seed in by_mapping}))


def far_link_verdict(rows):
    """(F1)-(F5) of the far-link test (docs/fidelity-why.md) over rows {hours: {scale: {"spread",
    "weights", "map", "stored", "stored map": [values over the seeds]}}} ("stored": the stored
    weights' own reading, "stored map": the stored map's way-round reading; "weights", "map":
    the near-link replay's), each None without its rows."""
    med = lambda h, k, what: float(np.nanmedian(rows[h][k][what]))  # noqa: E731
    spread = [med(h, k, "spread") for h in rows for k in rows[h]]
    f1 = all(x >= FAR_SPREAD_AT_LEAST for x in spread) if spread else None
    both = 3 in rows and 12 in rows
    f2 = med(3, "small", "weights") >= med(12, "small", "stored") if both else None
    longer = [h for h in rows if h >= 3]
    f3 = all(sum(n > o for n, o in zip(rows[h]["small"]["weights"], rows[h]["small"]["stored"])) >= FAR_BETTER_SEEDS
             for h in longer) if longer else None
    f4 = med(3, "medium", "weights") >= med(12, "medium", "stored") if both else None
    f5 = med(3, "small", "map") >= med(12, "small", "stored map") if both else None
    return [f1, f2, f3, f4, f5]


def far_link_test(results):
    """The far-link test (the curve flows' maps and networks): whether the replay's weights are
    its two-step spread, and whether the 3 h weights read the way round with the far links
    left out of the replay."""
    curve = _map_reading_files(results, CURVE_FLOW_STAGE)
    if curve is None:
        return []
    from . import fidelity_why as why
    hours, stored, fields, far = curve_hours(), _readouts(*curve), _map_fields(curve[0]), _far_links(*curve)
    rows = {}
    for (v, seed), scales in sorted(far.items(), key=lambda x: x[0][1]):
        for k, x in scales.items():
            cell = rows.setdefault(hours[v], {}).setdefault(k, {})
            for what, value in (("spread", x["spread"]), ("kept", x["kept"]), ("diameter", x["diameter"]),
                                ("stored", stored[(v, seed)][k][1]), ("weights", x["weights"]),
                                ("stored map", fields[(v, seed)][k][1]), ("map", x["map"])):
                cell.setdefault(what, []).append(value)
    scales = list(next(iter(rows.values())))
    med = lambda xs: "-" if not np.isfinite(xs).any() else f"{np.nanmedian(xs):.2f}"  # noqa: E731
    columns = ("diameter", "kept", "spread", "stored", "weights", "stored map", "map")
    table = [[f"{h:g} h"] + [med(rows[h][k][c]) for k in scales for c in columns] for h in sorted(rows)]
    f1, f2, f3, f4, f5 = (_verdict(x) for x in far_link_verdict(rows))
    cuts = _far_link_cuts(results, scales)
    better = {h: sum(n > o for n, o in zip(rows[h]["small"]["weights"], rows[h]["small"]["stored"]))
              for h in sorted(rows) if h >= 3}
    return ["#### The far-link test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`: each mapping's stored "
            "networks replayed again (float64, from the stored rates at the goal, the update added to the weights "
            "before the stored replay) with the replay's matrix kept only between cells whose places (each cell's "
            f"map cell of largest rate) lie within {why.NEAR_LINK_DIAMETERS:g} of the scale's median field diameters "
            "(the circle as large as a half-maximum field, that mapping and scale) of each other. Each length and "
            f"scale, the median over the seeds ({_seed_list(far)}) of: that diameter (m); the share of the replay matrix's positive mass "
            "the near links keep; the rank correlation, over the cells with a field placed on the start's side, "
            "between the stored replay's update and its two-step spread M tanh(max(0, M v_goal + v_goal)); the "
            "weights' own reading, stored and with the near links only; and the map's way-round reading, stored and "
            "with the near links only.\n\n",
            _table(["mapping"] + [f"{k} {what}" for k in scales for what in
                                  ("diameter", "kept", "two-step", "weights", "weights, near links", "map",
                                   "map, near links")], table),
            "\n",
            "The predictions of docs/fidelity-why.md (\"the far-link test\"), written before the computation: (F1) at "
            f"every length and scale the two-step spread's rank correlation at least {FAR_SPREAD_AT_LEAST:g}: (F1) "
            f"{f1}; (F2) at 3 h the near links' small weights reading at least as well as 12 h's stored ones: (F2) "
            f"{f2}; (F3) from 3 h on, the near links reading better than the stored small weights at "
            f"{FAR_BETTER_SEEDS} seeds or more at each length (" +
            ", ".join(f"{h:g} h: {n} of {len(rows[h]['small']['weights'])}" for h, n in better.items()) +
            f"): (F3) {f3}; (F4) the same as (F2) at the medium scale: (F4) {f4}; (F5) at 3 h the near links' small "
            f"map reading at least as well as 12 h's stored small map: (F5) {f5}.\n\n"] + cuts


def _far_link_cuts(results, scales):
    """The far-link test's second table, not predicted: the overlap study's maps stages (the 3 h
    mapping uncut, each share and the size-matched cut), each mapping's medians over the seeds
    of the near links' kept mass, the stored weights' own reading and the near-link replay's."""
    here = results / OVERLAP_STUDY
    stages = [("overlap_cut_maps", "exp1_overlap_cut_networks.h5"),
              ("overlap_cut_sized_maps", "exp1_overlap_cut_sized_networks.h5")]
    labels = {OVERLAP_CUT[0]["name"]: "3 h, uncut",
              **{v["name"]: f"share {x:g}" for v, x in zip(OVERLAP_CUT[1:], OVERLAP_CUT_SHARES)},
              OVERLAP_CUT_SIZED[0]["name"]: f"share {OVERLAP_CUT_SHARES[-1]:g}, size-matched"}
    rows = {}
    for stage, nets in stages:
        maps = merged_file(here, "path_efficiency", stage)
        if maps is None or not (here / nets).exists():
            return []
        stored, far = _readouts(str(maps), str(here / nets)), _far_links(str(maps), str(here / nets))
        for (v, seed), cells in far.items():
            for k, x in cells.items():
                for i, value in enumerate((x["kept"], stored[(v, seed)][k][1], x["weights"])):
                    rows.setdefault(labels[v], {}).setdefault(k, ([], [], []))[i].append(value)
    med = lambda xs: "-" if not np.isfinite(xs).any() else f"{np.nanmedian(xs):.2f}"  # noqa: E731
    order = [x for x in labels.values() if x in rows]
    return ["The overlap study's maps stages (\"The overlap-cut test\"), not predicted: each mapping and scale, the "
            "median over the seeds of the share of the replay matrix's positive mass the near links keep, and of the "
            "weights' own reading, stored and with the near links only.\n\n",
            _table(["mapping"] + [f"{k} {what}" for k in scales for what in ("kept", "weights", "weights, near links")],
                   [[x] + [med(rows[x][k][i]) for k in scales for i in range(3)] for x in order]), "\n"]


NEAR_FLOWS_SHORT_AT_LEAST = 1 / 3  # (L1): the share of the 3 h flows reaching the goal under (b)


def near_flow_verdict(goal, stored):
    """(L1)-(L3) of the near-link flow test (docs/fidelity-why.md) from goal {(hours, "weights"
    or "whole"): (flows reaching the goal, flows)} over the seeds and stored {hours: (the same,
    of the stored networks: the curve's static-flow test)}, each None without its counts."""
    at = lambda h, what: goal.get((h, what))  # noqa: E731
    l1 = at(3, "whole")[0] >= NEAR_FLOWS_SHORT_AT_LEAST * at(3, "whole")[1] if at(3, "whole") else None
    l2 = at(3, "weights")[0] < at(3, "whole")[0] if at(3, "weights") and at(3, "whole") else None
    l3 = at(12, "whole")[0] >= stored[12][0] if at(12, "whole") and 12 in stored else None
    return [l1, l2, l3]


def near_flow_test(results):
    """The near-link flow test (the curve flows' maps and networks): whether networks without
    their far links lead the multiscale agent round the Env 4 wall, followed alone."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    hours = curve_hours()
    goal, kept, rows = _flow_counts(files, _near_flows(*files), ("stored", "weights", "whole"))
    l1, l2, l3 = (_verdict(x) for x in near_flow_verdict(goal, kept))
    return ["#### The near-link flow test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`, at the "
            f"{' and '.join(f'{h:g} h' for h in NEAR_FLOW_HOURS)} mappings: the curve's static-flow test's flows "
            "(the multiscale agent's three scales fused, no learning, noise or loop escapes, from the same starts "
            "and for as many decisions) through each scale's stored network, and through two altered ones: "
            "(a) the weights of the far-link test's near-link replay (the stored weights plus that replay's update "
            "less the stored replay's), the preplay through the stored adjacency; (b) the same weights, the "
            "preplay through the near links only as well. Each seed: the flows that reached the goal, and in "
            "brackets those that reached it or ended past the wall's line (off the start's side).\n\n",
            _table(["seed"] + [f"{h:g} h {what}" for h in NEAR_FLOW_HOURS
                               for what in ("stored", "(a) near-link weights", "(b) near links")], rows),
            "\n",
            "The predictions of docs/fidelity-why.md (\"the near-link flow test\"), written before the computation: "
            f"(L1) under (b) at least {NEAR_FLOWS_SHORT_AT_LEAST:.0%} of the 3 h flows reaching the goal: (L1) {l1}; "
            f"(L2) under (a) fewer 3 h flows reaching it than under (b): (L2) {l2}; (L3) under (b) at least as many "
            f"12 h flows reaching it as through the stored networks: (L3) {l3}.\n\n"] + _small_flows(files, hours)


SMALL_FLOWS_STORED_AT_MOST = 0.1  # (S2): the share of the 3 h flows the stored small network leads to the goal


def small_flow_verdict(goal):
    """(S1) and (S2) of the small-scale flow test from goal {(hours, "stored", "weights" or
    "whole"): (flows reaching the goal, flows)}, each None without its counts."""
    whole, stored = goal.get((3, "whole")), goal.get((3, "stored"))
    return [whole[0] >= NEAR_FLOWS_SHORT_AT_LEAST * whole[1] if whole else None,
            stored[0] <= SMALL_FLOWS_STORED_AT_MOST * stored[1] if stored else None]


def _small_goal(files, hours):
    """The small-scale flow test's counts {(hours, "stored", "weights" or "whole"): (flows
    reaching the goal, flows meeting no valid heading, flows)} over the seeds (the near-link
    flow test's flows through the small scale alone)."""
    goal = {}
    for (v, seed), by in sorted(_near_flows(*files, "small").items()):
        for what in ("stored", "weights", "whole"):
            fl = by[what]
            n, none, total = goal.get((hours[v], what), (0, 0, 0))
            goal[(hours[v], what)] = (n + sum(f[0] == "goal" for f in fl),
                                      none + sum(f[0] == "no valid heading" for f in fl), total + len(fl))
    return goal


def _small_flows(files, hours):
    """The small-scale flow test's table and verdicts (the near-link flow test's flows through
    the small scale alone)."""
    goal, grid = _small_goal(files, hours), {}
    s1, s2 = (_verdict(x) for x in small_flow_verdict({k: (x[0], x[2]) for k, x in goal.items()}))
    for (h, what), (n, none, total) in goal.items():
        grid.setdefault(h, []).append(f"{n} of {total} ({none})")
    return ["The small-scale flow test: the same flows through the small scale alone (the small strategy's "
            "decisions), through its stored network and the two altered ones. Each length, over the seeds: the flows "
            "that reached the goal, and in brackets those that met no valid heading.\n\n",
            _table(["mapping", "stored", "(a) near-link weights", "(b) near links"],
                   [[f"{h:g} h"] + grid[h] for h in sorted(grid)]), "\n",
            "The predictions of docs/fidelity-why.md (\"the small-scale flow test\"), written before the computation: "
            f"(S1) through (b) at least {NEAR_FLOWS_SHORT_AT_LEAST:.0%} of the 3 h flows reaching the goal: (S1) {s1}; "
            f"(S2) through the stored 3 h network at most {SMALL_FLOWS_STORED_AT_MOST:.0%} of them: (S2) {s2}.\n\n"]


def _flow_intro(what):
    """The opening paragraph of a flow test that follows the near-link flow test's fused flows at
    the NEAR_FLOW_HOURS mappings: `what` they are followed through, then how the table counts."""
    return (f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`, at the "
            f"{' and '.join(f'{h:g} h' for h in NEAR_FLOW_HOURS)} mappings: the near-link flow test's fused flows "
            f"{what} Each seed: the flows that reached the goal, and in brackets those that reached it or ended "
            "past the wall's line.\n\n")


def _flow_table(columns, rows):
    """_flow_tally's rows as a table: a seed's column under each NEAR_FLOW_HOURS length and each of
    `columns`."""
    return _table(["seed"] + [f"{h:g} h {k}" for h in NEAR_FLOW_HOURS for k in columns], rows)


IDEAL_FLOWS = {"large": ("large",), "every": ("small", "medium", "large")}  # the ideal-map flow test's (i), (ii)


def _altered_flows(path, nets_path, networks):
    """{(variant, seed): {name: fidelity_why.static_flow from flow_starts}} of the curve flows'
    NEAR_FLOW_HOURS mappings (_near_flow_inputs), the multiscale agent's three scales fused as
    _curve_flows fuses them, for each name of `networks` {name: make(ms, rates, net, world,
    scale), each scale's network}: _preplay_grids of those networks."""
    from .networks import load_networks
    from . import fidelity_why as why
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p, fused, flow in _near_flow_inputs(res, nets):
            out[(variant, seed)] = {name: why.static_flow(ms, _preplay_grids(ms, scales, p, world, fused, make), world,
                                                          p, *flow) for name, make in networks.items()}
    return out


def _stored_network(ms, rates, net, world, k):
    """A `make` for _preplay_grids that keeps each scale's stored network as it is."""
    return net


def _preplay_grids(ms, scales, p, world, fused, make):
    """The `fused` scales' fidelity_why.PreplayGrid over the map set `ms`, each scale k's network
    make(ms, its settled rates, its stored network scales[k], world, k), each preplay through
    that network's adjacency."""
    from . import fidelity_why as why
    return [why.PreplayGrid(ms.place_rates(k), make(ms, ms.place_rates(k), scales[k], world, k),
                            float(p["reward_epsilon"]), float(p["reward_clamp"])) for k in fused]


@disk_cached
def _ideal_flows(path, nets_path):
    """_altered_flows of the curve flows' file and networks: for each IDEAL_FLOWS name, the scales
    it names through fidelity_why.ideal_network, the others through their stored networks."""
    from . import fidelity_why as why
    return _altered_flows(path, nets_path, {
        name: lambda ms, rates, net, world, k, ideal=ideal: why.ideal_network(ms, rates, net, world) if k in ideal
        else net for name, ideal in IDEAL_FLOWS.items()})


IDEAL_FLOWS_EVERY_AT_LEAST = 0.5  # (I1): the share of the 3 h flows reaching the goal with every map ideal


def ideal_flow_verdict(goal, stored):
    """(I1)-(I3) of the ideal-map flow test (docs/fidelity-why.md) from goal {(hours, IDEAL_FLOWS
    name): (flows reaching the goal, flows)} and stored {hours: (the same through the stored
    networks)}, each None without its counts."""
    every, large, long = goal.get((3, "every")), goal.get((3, "large")), goal.get((12, "every"))
    return [every[0] >= IDEAL_FLOWS_EVERY_AT_LEAST * every[1] if every else None,
            large[0] >= NEAR_FLOWS_SHORT_AT_LEAST * large[1] if large else None,
            long[0] >= stored[12][0] if long and 12 in stored else None]


def ideal_flow_test(results):
    """The ideal-map flow test (the curve flows' maps and networks): whether the stored preplay
    leads the fused flows round the Env 4 wall when the large scale's map, or every scale's, is
    ideal."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    goal, base, rows = _flow_counts(files, _ideal_flows(*files), ("stored",) + tuple(IDEAL_FLOWS))
    i1, i2, i3 = (_verdict(x) for x in ideal_flow_verdict(goal, base))
    return ["#### The ideal-map flow test\n\n",
            _flow_intro("through the stored networks, and with the readout test's ideal weights (each cell's "
                        "closeness to the goal along the way round at its place, over the largest) in place of (i) "
                        "the large scale's stored weights and (ii) every scale's, each scale's preplay through its "
                        "stored adjacency."),
            _flow_table(("stored", "(i) large ideal", "(ii) every map ideal"), rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the ideal-map flow test\"), written before the computation: "
            f"(I1) under (ii) at least {IDEAL_FLOWS_EVERY_AT_LEAST:.0%} of the 3 h flows reaching the goal: (I1) {i1}; "
            f"(I2) under (i) at least {NEAR_FLOWS_SHORT_AT_LEAST:.0%} of them: (I2) {i2}; (I3) under (ii) at least as "
            f"many 12 h flows reaching it as through the stored networks: (I3) {i3}.\n\n"]


SCREENED_FLOWS = ("ideal", "stored")  # the screened-preplay flow test's (ii') and (s)


@disk_cached
def _screened_flows(path, nets_path):
    """{(variant, seed): {name: fidelity_why.static_flow from flow_starts}} of the curve flows'
    NEAR_FLOW_HOURS mappings (_near_flow_inputs), the multiscale agent's three scales fused as
    _curve_flows fuses them, each scale's preplay screened by the wall
    (fidelity_why.ScreenedPreplayGrid), its weights fidelity_why.ideal_network's ("ideal") or its
    stored ones ("stored")."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p, fused, flow in _near_flow_inputs(res, nets):
            here = out[(variant, seed)] = {}
            for name in SCREENED_FLOWS:
                rates = {k: ms.place_rates(k) for k in fused}
                q = [why.ScreenedPreplayGrid(r, why.ideal_network(ms, r, scales[k], world) if name == "ideal"
                                             else scales[k], float(p["reward_epsilon"]), float(p["reward_clamp"]), ms,
                                             world) for k, r in rates.items()]
                here[name] = why.static_flow(ms, q, world, p, *flow)
    return out


@disk_cached
def _directions(path, nets_path):
    """{(variant, seed): {scale: (the median direction error, deg, and the median reach, m, of
    fidelity_why.preplay_directions at fidelity_why.basin_points over its points and
    headings)}} of the curve flows' mappings."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, _ in _mapping_scales(res, nets):
            points = why.basin_points(ms, world)
            here = out[(variant, seed)] = {}
            for k in ms.scales:
                error, reach = why.preplay_directions(ms, ms.place_rates(k), scales[k], points)
                here[k] = (float(np.degrees(np.nanmedian(error))), float(np.nanmedian(reach)))
    return out


DIRECTION_LONG_BELOW_DEG = 45  # (D1): the 12 h median direction error at every scale
DIRECTION_GAP_AT_LEAST_DEG = 10  # (D2): 3 h's over 12 h's at every scale


def direction_verdict(rows):
    """(D1) and (D2) of the direction test from rows {hours: {scale: [median direction errors
    over the seeds, deg]}}, each None without its lengths."""
    if 3 not in rows or 12 not in rows:
        return [None, None]
    med = lambda h, k: float(np.nanmedian(rows[h][k]))  # noqa: E731
    return [all(med(12, k) < DIRECTION_LONG_BELOW_DEG for k in rows[12]),
            all(med(3, k) - med(12, k) >= DIRECTION_GAP_AT_LEAST_DEG for k in rows[12])]


def direction_test(results):
    """The direction test (the curve flows' maps and networks): whether the stored preplay's
    predictions lie ahead along the headings they are made for, at each mapping length."""
    curve = _map_reading_files(results, CURVE_FLOW_STAGE)
    if curve is None:
        return []
    hours, found = curve_hours(), _directions(*curve)
    errors, reaches = {}, {}
    for (v, _), scales in sorted(found.items()):
        for k, (error, reach) in scales.items():
            errors.setdefault(hours[v], {}).setdefault(k, []).append(error)
            reaches.setdefault(hours[v], {}).setdefault(k, []).append(reach)
    scales = list(next(iter(errors.values())))
    table = [[f"{h:g} h"] + [f"{np.nanmedian(x[h][k]):.{d}f}" for k in scales for x, d in ((errors, 0), (reaches, 1))]
             for h in sorted(errors)]
    d1, d2 = (_verdict(x) for x in direction_verdict(errors))
    return ["#### The direction test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`: at the goal-basin test's "
            "points (the start's side, every metre, off the walls), each scale's preplayed prediction along each basis "
            "heading k from the settled rates of the point's map cell, u_k = tanh(max(0, W_k v - v)), and the centroid "
            "of the cells' places (each cell's map cell of largest rate) weighted by it. Each length and scale, the "
            f"median over the seeds ({_seed_list(found)}) of the medians over the points and headings of the direction "
            "error (the angle "
            "between the centroid's offset from the point and heading k, deg) and of the reach (that offset's length, "
            "m).\n\n",
            _table(["mapping"] + [f"{k} {what}" for k in scales for what in ("direction error", "reach")], table),
            "\n",
            "The predictions of docs/fidelity-why.md (\"the direction test\"), written before the computation: (D1) "
            f"at 12 h the direction error below {DIRECTION_LONG_BELOW_DEG} deg at every scale: (D1) {d1}; (D2) at 3 h "
            f"it exceeding 12 h's by at least {DIRECTION_GAP_AT_LEAST_DEG} deg at every scale: (D2) {d2}.\n\n"]


def screened_flow_verdict(goal, stored):
    """(X1)-(X3) of the screened-preplay flow test from goal {(hours, SCREENED_FLOWS name):
    (flows reaching the goal, flows)} and stored {hours: (the same through the stored
    networks)}, each None without its counts."""
    ideal, long, kept = goal.get((3, "ideal")), goal.get((12, "ideal")), goal.get((3, "stored"))
    return [ideal[0] >= IDEAL_FLOWS_EVERY_AT_LEAST * ideal[1] if ideal else None,
            long[0] >= stored[12][0] if long and 12 in stored else None,
            kept[0] >= NEAR_FLOWS_SHORT_AT_LEAST * kept[1] if kept else None]


def screened_flow_test(results):
    """The screened-preplay flow test (the curve flows' maps and networks): the fused flows with
    every scale's preplay screened by the wall, every map ideal or stored."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    goal, base, rows = _flow_counts(files, _screened_flows(*files), ("unscreened",) + SCREENED_FLOWS)
    x1, x2, x3 = (_verdict(x) for x in screened_flow_verdict(goal, base))
    return ["#### The screened-preplay flow test\n\n",
            _flow_intro("through the stored networks, and with every scale's preplay screened by the wall (at each "
                        "point, the predicted rates of the cells whose places lie across the wall's centre line from "
                        "it set to 0 before the Q value is read), (ii') with every map ideal (the ideal-map flow "
                        "test's weights) and (s) with the stored maps."),
            _flow_table(("stored", "(ii') screened, ideal maps", "(s) screened, stored maps"), rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the screened-preplay flow test\"), written before the "
            f"computation: (X1) under (ii') at least {IDEAL_FLOWS_EVERY_AT_LEAST:.0%} of the 3 h flows reaching the "
            f"goal: (X1) {x1}; (X2) under (ii') at least as many 12 h flows reaching it as through the stored "
            f"networks: (X2) {x2}; (X3) under (s) at least {NEAR_FLOWS_SHORT_AT_LEAST:.0%} of the 3 h flows "
            f"reaching it: (X3) {x3}.\n\n"]


# the order-and-values test's (q) and (r): each flow's name and the order its maps take (reordered_network)
REORDERED_FLOWS = {"ideal order": "ideal", "stored order": "stored"}


@disk_cached
def _reordered_flows(path, nets_path):
    """_altered_flows of the curve flows' file and networks: every scale's weights
    fidelity_why.reordered_network's in each REORDERED_FLOWS name's order."""
    from . import fidelity_why as why
    return _altered_flows(path, nets_path, {
        name: lambda ms, rates, net, world, k, order=order: why.reordered_network(ms, rates, net, world, order)
        for name, order in REORDERED_FLOWS.items()})


@disk_cached
def _start_side_levels(path, nets_path):
    """{(variant, seed): {scale: (the median over the cells with a field on the start's side of
    the stored weights over their largest, the same of the ideal map's)}} of the curve flows'
    NEAR_FLOW_HOURS mappings (fidelity_why.ideal_network, on_start_side)."""
    from . import fidelity_why as why
    from .networks import load_networks
    hours, out = curve_hours(), {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, _ in _mapping_scales(res, nets):
            if hours[variant] not in NEAR_FLOW_HOURS:
                continue
            here = out[(variant, seed)] = {}
            for k in ms.scales:
                rates = ms.place_rates(k)
                _, place, active = why._way_round_closeness(ms, rates, world)
                keep = active & why.on_start_side(place, world)
                stored, ideal = np.asarray(scales[k].reward, float), why.ideal_network(ms, rates, scales[k], world)
                here[k] = tuple(float(np.median(w[keep]) / w[active].max()) if keep.any() else float("nan")
                                for w in (stored, ideal.reward))
    return out



def _paired_medians(found):
    """({hours: {scale: [pairs over the seeds]}} of found {(variant, seed): {scale: a pair of
    values}}, its scales, and the rows of a table of them: each length, each scale's median over
    the seeds of each value of its pair, to two places)."""
    hours, by = curve_hours(), {}
    for (v, _), scales in sorted(found.items()):
        for k, pair in scales.items():
            by.setdefault(hours[v], {}).setdefault(k, []).append(pair)
    scales = list(next(iter(by.values()))) if by else []
    return by, scales, [[f"{h:g} h"] + [f"{np.nanmedian([x[i] for x in by[h][k]]):.2f}" for k in scales for i in (0, 1)]
                        for h in sorted(by)]

REORDERED_RAMP_AT_MOST = 0.5  # (M3): the 12 h flows reaching the goal under (r), over the stored networks'


def reordered_flow_verdict(goal, stored):
    """(M1)-(M3) of the order-and-values test from goal {(hours, REORDERED_FLOWS name): (flows
    reaching the goal, flows)} and stored {hours: (the same through the stored networks)}, each
    None without its counts."""
    long, short, ramp = goal.get((12, "ideal order")), goal.get((3, "ideal order")), goal.get((12, "stored order"))
    return [long[0] >= stored[12][0] if long and 12 in stored else None,
            short[0] >= NEAR_FLOWS_SHORT_AT_LEAST * short[1] if short else None,
            ramp[0] <= REORDERED_RAMP_AT_MOST * stored[12][0] if ramp and 12 in stored else None]


def _order_values_flows(files):
    """The order-and-values test's altered flows {(variant, seed): {name: flows}} (the ideal-map
    flow test's (ii) as "ramp", and each REORDERED_FLOWS name's) and its columns."""
    ramp = _ideal_flows(*files)
    return ({key: {"ramp": ramp[key]["every"], **flows} for key, flows in _reordered_flows(*files).items()},
            ("stored", "ramp") + tuple(REORDERED_FLOWS))


def order_values_test(results):
    """The order-and-values test (the curve flows' maps and networks): the fused flows with every
    scale's map in the way-round order with its stored values, and in its stored order with the
    ideal map's values, beside the stored and the ideal maps."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    goal, base, rows = _flow_counts(files, *_order_values_flows(files))
    m1, m2, m3 = (_verdict(x) for x in reordered_flow_verdict(goal, base))
    _, scales, level_rows = _paired_medians(_start_side_levels(*files))
    return ["#### The order-and-values test\n\n",
            _flow_intro("through the stored networks; with every scale's map the ideal ramp (the ideal-map flow "
                        "test's (ii)); (q) with every scale's stored values given to its cells with a field in the "
                        "order of their way-round closeness (an ideal order, the stored values); (r) with the ramp's "
                        "values given to them in the order of their stored weights (the stored order, the ramp's "
                        "values). Each preplay runs through its stored adjacency."),
            _flow_table(("stored", "ramp", "(q) ideal order, stored values", "(r) stored order, ramp values"),
                        rows), "\n",
            "The values the two maps give the start's side: each length and scale, the median over the seeds "
            f"({_seed_list(_start_side_levels(*files))}) of the median weight over the cells with a field whose "
            "place lies on the start's side, over the scale's largest weight, stored and in the ramp.\n\n",
            _table(["mapping"] + [f"{k} {m}" for k in scales for m in ("stored", "ramp")], level_rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the order-and-values test\"), written before the computation: "
            "(M1) under (q) at least as many 12 h flows reaching the goal as through the stored networks: "
            f"(M1) {m1}; (M2) under (q) at least {NEAR_FLOWS_SHORT_AT_LEAST:.0%} of the 3 h flows reaching it: (M2) "
            f"{m2}; (M3) under (r) at most {REORDERED_RAMP_AT_MOST:.0%} as many 12 h flows reaching it as through the "
            f"stored networks: (M3) {m3}.\n\n"]


@disk_cached
def _field_flows(path, nets_path):
    """_altered_flows of the curve flows' file and networks, "field order": every scale's weights
    fidelity_why.reordered_network's in the field order."""
    from . import fidelity_why as why
    return _altered_flows(path, nets_path, {
        "field order": lambda ms, rates, net, world, k: why.reordered_network(ms, rates, net, world, "field")})


def _scale_readings(path, nets_path, read):
    """{(variant, seed): {scale: read(its map set, its settled rates, its stored network, the
    world, the variant's params)}} of a curve-flow stage's NEAR_FLOW_HOURS mappings (its file and
    networks)."""
    from .networks import load_networks
    hours, out = curve_hours(), {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p in _mapping_scales(res, nets):
            if hours[variant] in NEAR_FLOW_HOURS:
                out[(variant, seed)] = {k: read(ms, ms.place_rates(k), scales[k], world, p) for k in ms.scales}
    return out


@disk_cached
def _field_agreements(path, nets_path):
    """{(variant, seed): {scale: fidelity_why.field_order_agreement of its stored weights}} of the
    curve flows' NEAR_FLOW_HOURS mappings (_scale_readings)."""
    from . import fidelity_why as why
    return _scale_readings(path, nets_path,
                           lambda ms, rates, net, world, p: why.field_order_agreement(ms, rates, net.reward, world))


POLICY_FIGURE_SEED = 1  # the field-order test's figure draws the first root seed's mappings
POLICY_MAPS = ("stored", "ramp", "stored order", "field order")  # its columns, reordered_network's orders after


@disk_cached
def _policy_fields(path, nets_path, seed):
    """{(hours, POLICY_MAPS name): fidelity_why.decision_field} of the curve flows' NEAR_FLOW_HOURS
    mappings at root seed `seed`, the multiscale agent's three scales fused, every scale's weights
    stored, the ideal ramp (fidelity_why.ideal_network), or fidelity_why.reordered_network's in
    the stored or the field order, each preplay through its stored adjacency."""
    from . import fidelity_why as why
    from .networks import load_networks
    hours, out = curve_hours(), {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, s, ms, scales, p, fused, _ in _near_flow_inputs(res, nets):
            if s != seed:
                continue
            for name in POLICY_MAPS:
                out[(hours[variant], name)] = why.decision_field(ms, _policy_grids(ms, scales, p, world, fused, name),
                                                                 world, p)
    return out


def _policy_grids(ms, scales, p, world, fused, name):
    """_preplay_grids under the POLICY_MAPS map `name`: each scale's weights stored, the ideal ramp
    (fidelity_why.ideal_network), or reordered_network's in the stored or the field order."""
    from . import fidelity_why as why
    return _preplay_grids(ms, scales, p, world, fused, lambda ms, rates, net, world, k: (
        net if name == "stored" else why.ideal_network(ms, rates, net, world) if name == "ramp" else
        why.reordered_network(ms, rates, net, world, name.split()[0])))


def _policy_flows(files):
    """{(variant, seed): {POLICY_MAPS name: flows}} of the curve flows' NEAR_FLOW_HOURS mappings:
    the stored curve flows, the ideal-map flow test's (ii), the order-and-values test's (r) and
    the field-order test's (f)."""
    ramp, reordered, stored = _ideal_flows(*files), _reordered_flows(*files), _curve_flows(*files)
    return {key: {"stored": stored[key][4], "ramp": ramp[key]["every"], "stored order": reordered[key]["stored order"],
                  **flows} for key, flows in _field_flows(*files).items()}


@disk_cached
def _goal_crossings(path, nets_path):
    """{(variant, seed): {POLICY_MAPS name: (its flows held past the wall's line, those of them
    fidelity_why.goal_crossings finds crossing the goal)}} of the curve flows' NEAR_FLOW_HOURS
    mappings (_policy_flows, _policy_grids), each from its end point at its flows' drive length."""
    from . import fidelity_why as why
    from .networks import load_networks
    flows, out = _policy_flows((path, nets_path)), {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p, fused, (_, drive, _) in _near_flow_inputs(res, nets):
            here = out[(variant, seed)] = {}
            for name in POLICY_MAPS:
                ends = [f[3] for f in flows[(variant, seed)][name] if f[0] != "goal" and _past_the_wall(f, world)]
                crossed = (why.goal_crossings(ms, _policy_grids(ms, scales, p, world, fused, name), world, p,
                                              np.array(ends), drive) if ends else np.zeros(0, bool))
                here[name] = (len(ends), int(crossed.sum()))
    return out


@disk_cached
def _near_goal_shares(path, nets_path):
    """{(variant, seed): {POLICY_MAPS name: fidelity_why.near_goal_pointing of its decision field
    (_policy_fields)}} of the curve flows' NEAR_FLOW_HOURS mappings."""
    from . import fidelity_why as why
    hours, out = curve_hours(), {}
    with load(Path(path)) as res:
        world, params = res.world_data[FLOW_WORLD], why._params(res)
        keys = [key for key in _mappings(res.trials) if hours[key[0]] in NEAR_FLOW_HOURS]
    for variant, seed in keys:
        fields = _policy_fields(path, nets_path, seed)
        out[(variant, seed)] = {name: why.near_goal_pointing(*fields[(hours[variant], name)], world, params[variant])
                                for name in POLICY_MAPS}
    return out


NEAR_GOAL_SHORT_BELOW = 0.5     # (N1), (N3): the 3 h share of the near-goal points pointing at the goal
NEAR_GOAL_LONG_AT_LEAST = 0.75  # (N2): the 12 h share under the stored maps


def near_goal_decisions_verdict(shares):
    """(N1)-(N3) of the near-goal decisions test from shares {hours: {POLICY_MAPS name: [shares over
    the seeds]}}, each None without its shares."""
    med = lambda h, k: float(np.nanmedian(shares[h][k]))  # noqa: E731
    short, long = shares.get(3, {}), shares.get(12, {})
    return [med(3, "ramp") < NEAR_GOAL_SHORT_BELOW if "ramp" in short else None,
            med(12, "stored") >= NEAR_GOAL_LONG_AT_LEAST if "stored" in long else None,
            all(med(3, k) < NEAR_GOAL_SHORT_BELOW for k in POLICY_MAPS) if all(k in short for k in POLICY_MAPS)
            else None]


def near_goal_decisions_test(results):
    """The near-goal decisions test (the curve flows' maps and networks): how often the decisions
    beside the goal, past the wall, point at it under each POLICY_MAPS map."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    from . import fidelity_why as why
    hours, found, shares = curve_hours(), _near_goal_shares(*files), {}
    for (v, _), by_name in sorted(found.items()):
        for name, share in by_name.items():
            shares.setdefault(hours[v], {}).setdefault(name, []).append(share)
    n1, n2, n3 = (_verdict(x) for x in near_goal_decisions_verdict(shares))
    rows = [[f"{h:g} h"] + [f"{np.nanmedian(shares[h][k]):.2f}" if k in shares.get(h, {}) else "-"
                            for k in POLICY_MAPS] for h in NEAR_FLOW_HOURS]
    return ["#### The near-goal decisions test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`: the decisions of the "
            "field-order test's figure, under each of its maps, at the points of a 1 m lattice past the wall's line "
            f"within {why.NEAR_GOAL_RADIUS_M:g} m of the goal's centre and outside the goal. Each length and map, the "
            f"median over the seeds ({_seed_list(found)}) of the share of those points where the fused scales name "
            f"a heading within {why.NEAR_GOAL_WITHIN_DEG:g} deg of the direction to the goal's centre.\n\n",
            _table(["mapping"] + list(POLICY_MAPS), rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the near-goal decisions test\"), written before the "
            f"computation: (N1) at 3 h under the ramp fewer than {NEAR_GOAL_SHORT_BELOW:.0%} pointing at the goal: "
            f"(N1) {n1}; (N2) at 12 h under the stored maps at least {NEAR_GOAL_LONG_AT_LEAST:.0%}: (N2) {n2}; (N3) "
            f"at 3 h under each map fewer than {NEAR_GOAL_SHORT_BELOW:.0%}: (N3) {n3}.\n\n"]

GOAL_CROSSING_AT_MOST = 0.1  # (G): the share of the held flows past the wall that cross the goal


def goal_crossing_verdict(counts):
    """(G) of the goal-crossing check from counts {(hours, name): (held flows past the wall, those
    crossing the goal)}: None without a held flow."""
    held = [(n, c) for n, c in counts.values() if n]
    return all(c <= GOAL_CROSSING_AT_MOST * n for n, c in held) if held else None


def goal_crossing_check(results):
    """The goal-crossing check (the curve flows' maps and networks): whether the flows held past the
    wall's line under each POLICY_MAPS map cross the goal in mid-drive over their next decisions."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    from . import fidelity_why as why
    hours, found, counts = curve_hours(), _goal_crossings(*files), {}
    for (v, _), by_name in found.items():
        for name, (n, c) in by_name.items():
            was = counts.get((hours[v], name), (0, 0))
            counts[(hours[v], name)] = (was[0] + n, was[1] + c)
    g = _verdict(goal_crossing_verdict(counts))
    rows = [[f"{h:g} h"] + [f"{counts[(h, k)][1]} of {counts[(h, k)][0]}" if (h, k) in counts else "-"
                            for k in POLICY_MAPS] for h in NEAR_FLOW_HOURS]
    return ["#### The goal-crossing check\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`: each flow of the "
            "field-order test held past the wall's line (not in the goal), followed from its end point for "
            f"{why.FLOW_TAIL} more decisions as the static flows decide, at its flows' drive length. Each length and "
            f"map, over the seeds ({_seed_list(found)}): the flows whose drives passed through the goal (the "
            f"variant's goal test at points every {why.GOAL_CROSSING_STEP_M * 100:g} cm along each drive), of those "
            "held past the wall.\n\n",
            _table(["mapping"] + list(POLICY_MAPS), rows), "\n",
            "The prediction of docs/fidelity-why.md (\"the goal-crossing check\"), written before the computation: "
            f"(G) under each map and at each length at most {GOAL_CROSSING_AT_MOST:.0%} of those flows crossing the "
            f"goal: (G) {g}.\n\n"]


def _policy_figure(files, flows, out_dir, figures):
    """The field-order test's figure of POLICY_FIGURE_SEED's decision fields (_policy_fields) and
    its flows' end points, {(variant, seed): {POLICY_MAPS name: flows}}; its name, or None."""
    from . import fidelity_why as why
    fields, hours = _policy_fields(*files, POLICY_FIGURE_SEED), curve_hours()
    if not fields:
        return None
    with load(Path(files[0])) as res:
        world = res.world_data[FLOW_WORLD]
    panels = []
    for (v, seed), by_name in sorted(flows.items(), key=lambda x: hours[x[0][0]]):
        if seed != POLICY_FIGURE_SEED:
            continue
        row = []
        for name in POLICY_MAPS:
            fl = by_name[name]
            outcome = ["goal" if f[0] == "goal" else "past" if _past_the_wall(f, world) else "held" for f in fl]
            points, valid, heading = fields[(hours[v], name)]
            row.append({"title": f"{hours[v]:g} h, {name}: {outcome.count('goal')} of {len(fl)} in the goal",
                        "points": points, "valid": valid, "heading": heading,
                        "ends": np.array([f[3] for f in fl]), "outcome": outcome})
        panels.append(row)
    name = "history_env4_policies.png"
    why.policy_figure(panels, world, out_dir, figures, name)
    return name


def field_order_verdict(goal, agreements):
    """(A1) and (A2) of the field-order test from goal {(hours, name): (flows reaching the goal,
    flows)} ("field order", and "stored order" the order-and-values test's (r)) and agreements
    {hours: {scale: [(the one-place order's, the field order's rank correlation) over the
    seeds]}}, each None without its counts."""
    field, ramp = goal.get((12, "field order")), goal.get((12, "stored order"))
    a1 = field[0] >= ramp[0] if field and ramp else None
    a2 = (all(np.nanmedian([x[1] for x in pairs]) > np.nanmedian([x[0] for x in pairs])
              for pairs in agreements[12].values()) if agreements.get(12) else None)
    return [a1, a2]


def _field_order_flows(flows):
    """The field-order test's altered flows {(variant, seed): {name: flows}} of _policy_flows'
    `flows` (all but the stored ones) and its columns, POLICY_MAPS."""
    return {key: {k: f for k, f in by_name.items() if k != "stored"} for key, by_name in flows.items()}, POLICY_MAPS


def field_order_test(results, out_dir=None, figures=None):
    """The field-order test (the curve flows' maps and networks): the fused flows with every
    scale's map the ramp's values in the order of its cells' field closeness, and how the stored
    weights' order agrees with that order and with the one-place order; with `out_dir`, the
    figure of one seed's decisions under each map."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    flows = _policy_flows(files)
    goal, _, rows = _flow_counts(files, *_field_order_flows(flows))
    figure = ""
    if out_dir is not None:
        name = _policy_figure(files, flows, out_dir, figures)
        figure = ("" if name is None else
                  f"The figure: at root seed {POLICY_FIGURE_SEED}, the first, each length's decisions under each map "
                  "(the heading the fused scales name at each metre, a grey dot where they name none) and the "
                  "flows' end points (green: in the goal; orange: past the wall's line; red: held on the start's "
                  f"side).\n\n![the decisions under each map, seed {POLICY_FIGURE_SEED}](fidelity/{name})\n\n")
    found = _field_agreements(*files)
    agreements, scales, table = _paired_medians(found)
    a1, a2 = (_verdict(x) for x in field_order_verdict(goal, agreements))
    return ["#### The field-order test\n\n",
            _flow_intro("through the stored networks, with every scale's map the ideal ramp, with the ramp's values "
                        "in the stored order (the order-and-values test's (r)), and (f) with the ramp's values given "
                        "to the cells with a field in the order of their field closeness (the mean of the way-round "
                        "closeness over the map's cells, weighted by the cell's settled rates there). Each preplay "
                        "runs through its stored adjacency."),
            _flow_table(("stored", "ramp", "(r) stored order", "(f) field order"), rows), "\n",
            "How the stored weights' order agrees with the two orders: each length and scale, the median over the "
            f"seeds ({_seed_list(found)}) of the rank correlation, over the cells with a field, of the stored "
            "weights with each cell's one-place way-round closeness and with its field closeness.\n\n",
            _table(["mapping"] + [f"{k} {o}" for k in scales for o in ("one place", "field")], table), "\n",
            "The predictions of docs/fidelity-why.md (\"the field-order test\"), written before the computation: (A1) "
            "under (f) at least as many 12 h flows reaching the goal as under (r): "
            f"(A1) {a1}; (A2) at 12 h, at every scale, the stored weights agreeing better with the field order than "
            f"with the one-place order: (A2) {a2}.\n\n", figure]


ONE_SCALE_ORDER = ("small", "medium", "large")  # the one-scale order test: the scale in its stored order


@disk_cached
def _one_scale_order_flows(path, nets_path):
    """_altered_flows of the curve flows' file and networks: for each ONE_SCALE_ORDER scale, that
    scale's weights fidelity_why.reordered_network's in the stored order and the others' the
    ideal ramp (fidelity_why.ideal_network)."""
    from . import fidelity_why as why
    return _altered_flows(path, nets_path, {
        alone: lambda ms, rates, net, world, k, alone=alone: why.reordered_network(ms, rates, net, world, "stored")
        if k == alone else why.ideal_network(ms, rates, net, world) for alone in ONE_SCALE_ORDER})


ONE_SCALE_OTHERS_BELOW = 0.5  # (O2): the small or medium scale alone, over every scale's stored order


def one_scale_order_verdict(goal):
    """(O1) and (O2) of the one-scale order test from goal {(hours, name): (flows reaching the
    goal, flows)} (ONE_SCALE_ORDER scales, and "stored order" the order-and-values test's (r)),
    each None without its counts."""
    every, large = goal.get((12, "stored order")), goal.get((12, "large"))
    others = [goal.get((12, k)) for k in ("small", "medium")]
    return [large[0] >= every[0] if every and large else None,
            all(x[0] < ONE_SCALE_OTHERS_BELOW * every[0] for x in others) if every and all(others) else None]


def _beside_ramp_and_order(files, flows):
    """A test's altered `flows` {(variant, seed): {name: flows}} beside the ideal-map flow test's
    (ii) ("ramp") and the order-and-values test's (r) ("stored order"), and its columns: the
    stored flows', those two, then the test's own names."""
    ramp, reordered = _ideal_flows(*files), _reordered_flows(*files)
    altered = {key: {"ramp": ramp[key]["every"], "stored order": reordered[key]["stored order"], **by_name}
               for key, by_name in flows.items()}
    return altered, ("stored", "ramp", "stored order") + tuple(next(iter(flows.values()), {}))


def one_scale_order_test(results):
    """The one-scale order test (the curve flows' maps and networks): the fused flows with every
    scale's map the ramp's values, one scale's in its stored order, for each scale in turn."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    goal, _, rows = _flow_counts(files, *_beside_ramp_and_order(files, _one_scale_order_flows(*files)))
    o1, o2 = (_verdict(x) for x in one_scale_order_verdict(goal))
    return ["#### The one-scale order test\n\n",
            _flow_intro("through the stored networks, with every scale's map the ideal ramp, with every scale's map "
                        "the ramp's values in its stored order (the order-and-values test's (r)), and with one "
                        "scale's map in its stored order and the other two the ramp, for each scale. Each preplay "
                        "runs through its stored adjacency."),
            _flow_table(("stored", "ramp", "every scale's order") + tuple(f"{k}'s order" for k in
                                                                                ONE_SCALE_ORDER), rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the one-scale order test\"), written before the computation: "
            "(O1) at 12 h with the large scale alone in its stored order at least as many flows reaching the goal as "
            f"with every scale's: (O1) {o1}; (O2) at 12 h with the small or the medium scale alone fewer than "
            f"{ONE_SCALE_OTHERS_BELOW:.0%} as many: (O2) {o2}.\n\n"]


# the two-sides order test's (a)-(c): each flow's name and its (start's side, other side) orders
TWO_SIDES_ORDERS = {"stored within both sides": ("stored", "stored"), "stored past the wall": ("ideal", "stored"),
                    "stored on the start's side": ("stored", "ideal")}


@disk_cached
def _two_sides_flows(path, nets_path):
    """_altered_flows of the curve flows' file and networks: for each TWO_SIDES_ORDERS name, every
    scale's weights fidelity_why.side_ordered_network's in the name's orders."""
    from . import fidelity_why as why
    return _altered_flows(path, nets_path, {
        name: lambda ms, rates, net, world, k, orders=orders: why.side_ordered_network(ms, rates, net, world, *orders)
        for name, orders in TWO_SIDES_ORDERS.items()})


TWO_SIDES_START_AT_MOST = 0.1  # (T2): the share of the 3 h flows reaching the goal under (c)


def two_sides_verdict(goal):
    """(T1)-(T3) of the two-sides order test from goal {(hours, name): (flows reaching the goal,
    flows)} (TWO_SIDES_ORDERS names, and "stored order" the order-and-values test's (r)), each
    None without its counts."""
    past, start = goal.get((3, "stored past the wall")), goal.get((3, "stored on the start's side"))
    long, every = goal.get((12, "stored on the start's side")), goal.get((12, "stored order"))
    return [past[0] >= NEAR_FLOWS_SHORT_AT_LEAST * past[1] if past else None,
            start[0] <= TWO_SIDES_START_AT_MOST * start[1] if start else None,
            long[0] >= every[0] if long and every else None]


def two_sides_test(results):
    """The two-sides order test (the curve flows' maps and networks): the fused flows with every
    scale's map the ramp's values on each side of the wall's line, in the stored or the way-round
    order within each side."""
    files = _map_reading_files(results, CURVE_FLOW_STAGE)
    if files is None:
        return []
    goal, _, rows = _flow_counts(files, *_beside_ramp_and_order(files, _two_sides_flows(*files)))
    t1, t2, t3 = (_verdict(x) for x in two_sides_verdict(goal))
    return ["#### The two-sides order test\n\n",
            _flow_intro("through the stored networks, with every scale's map the ideal ramp, with the ramp's values "
                        "in the stored order (the order-and-values test's (r)), and with the ramp's values kept on "
                        "each side of the wall's line (a cell's side its place's) and given to that side's cells (a) "
                        "in their stored order on both sides, (b) in the stored order past the wall and the way-round"
                        " order on the start's side, (c) the other way about. Each preplay runs through its stored "
                        "adjacency."),
            _flow_table(("stored", "ramp", "(r) stored order", "(a) stored within both sides",
                                "(b) stored past the wall", "(c) stored on the start's side"), rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the two-sides order test\"), written before the computation: "
            f"(T1) at 3 h under (b) at least {NEAR_FLOWS_SHORT_AT_LEAST:.0%} of the flows reaching the goal: (T1) "
            f"{t1}; (T2) at 3 h under (c) at most {TWO_SIDES_START_AT_MOST:.0%}: (T2) {t2}; (T3) at 12 h under (c) at "
            f"least as many as under (r): (T3) {t3}.\n\n"]


CURVE_FLOW_MORE_STAGE = "history_curve_flows_more"  # the flow tests' seed replication's mappings
CURVE_FLOW_CROSSING_STAGE = "history_curve_flows_crossings"  # the escape-crossing test's mappings
REPLICATION_SAME_AT_LEAST = 17  # (P1): the flow tests' verdicts that come out at the new seeds as at the first
REPLICATION_WITHIN_AT_MOST = 0.1  # (P5): the share of the 3 h flows reaching the goal under (a)
# the seed replication's maps: each column's name and what it is
REPLICATION_MAPS = {"stored": "the stored networks", "ramp": "every map the ideal ramp",
                    "(q)": "the stored values in the way-round order", "(r)": "the ramp's values in the stored order",
                    "(f)": "the ramp's values in the field order",
                    **{k: f"the {k} scale's stored order, the others the ramp" for k in ONE_SCALE_ORDER},
                    "(a)": "the stored order within both sides", "(b)": "the stored order past the wall",
                    "(c)": "the stored order on the start's side"}


def _flow_verdicts(files):
    """Every flow test's verdicts on the curve-flow mappings of `files` (result file, networks):
    [(the test, its predictions' letter, [each prediction held, or None where it cannot be
    asked])], each from the same counts and bounds as its section."""
    near = _flow_counts(files, _near_flows(*files), ("stored", "weights", "whole"))
    small = _small_goal(files, curve_hours())
    ideal = _flow_counts(files, _ideal_flows(*files), ("stored",) + tuple(IDEAL_FLOWS))
    screened = _flow_counts(files, _screened_flows(*files), ("unscreened",) + SCREENED_FLOWS)
    order = _flow_counts(files, *_order_values_flows(files))
    field = _flow_counts(files, *_field_order_flows(_policy_flows(files)))
    one = _flow_counts(files, *_beside_ramp_and_order(files, _one_scale_order_flows(*files)))
    two = _flow_counts(files, *_beside_ramp_and_order(files, _two_sides_flows(*files)))
    return [("the near-link flow test", "L", near_flow_verdict(*near[:2])),
            ("the small-scale flow test", "S", small_flow_verdict({k: (x[0], x[2]) for k, x in small.items()})),
            ("the ideal-map flow test", "I", ideal_flow_verdict(*ideal[:2])),
            ("the screened-preplay flow test", "X", screened_flow_verdict(*screened[:2])),
            ("the order-and-values test", "M", reordered_flow_verdict(*order[:2])),
            ("the field-order test", "A",
             field_order_verdict(field[0], _paired_medians(_field_agreements(*files))[0])),
            ("the one-scale order test", "O", one_scale_order_verdict(one[0])),
            ("the two-sides order test", "T", two_sides_verdict(two[0]))]


def _replication_counts(files):
    """The seed replication's counts of the curve-flow mappings of `files`: ({(hours,
    REPLICATION_MAPS name): (flows reaching the goal, those or ending past the wall's line,
    flows)} over the seeds, the same {(seed, hours, name): ...} of each seed, and {(seed, hours):
    (trial 0's steps, it timed out)})."""
    with load(Path(files[0])) as res:
        world = res.world_data[FLOW_WORLD]
    return _replication_tally(_curve_flows(*files), _order_values_flows(files)[0], _field_flows(*files),
                              _one_scale_order_flows(*files), _two_sides_flows(*files), world)


def _replication_tally(stored, order, field, one, two, world):
    """_replication_counts of the stored curve flows (_curve_flows), the order-and-values test's
    altered flows (_order_values_flows), the field-order, one-scale and two-sides tests' own, in
    `world`."""
    names = dict(zip(("(a)", "(b)", "(c)"), TWO_SIDES_ORDERS))
    hours, total, each, trials = curve_hours(), {}, {}, {}
    for (v, seed), by in sorted(order.items()):
        maps = {"stored": stored[(v, seed)][4], "ramp": by["ramp"], "(q)": by["ideal order"],
                "(r)": by["stored order"], "(f)": field[(v, seed)]["field order"],
                **{k: one[(v, seed)][k] for k in ONE_SCALE_ORDER},
                **{k: two[(v, seed)][name] for k, name in names.items()}}
        trials[(seed, hours[v])] = (stored[(v, seed)][1], stored[(v, seed)][0])
        for name, fl in maps.items():
            n = (sum(f[0] == "goal" for f in fl), sum(_past_the_wall(f, world) for f in fl), len(fl))
            each[(seed, hours[v], name)] = n
            total[(hours[v], name)] = tuple(a + b for a, b in zip(total.get((hours[v], name), (0, 0, 0)), n))
    return total, each, trials


def replication_verdict(first, new, counts):
    """(P1)-(P6) of the flow tests' seed replication from the first and the new seeds'
    _flow_verdicts and the new seeds' _replication_counts totals, each None without its
    counts: (P1) as (the verdicts asked at both, those alike, held); (P6) the one-scale order
    test's (O1) failing at the new seeds."""
    pairs = [(a, b) for (_, _, xs), (_, _, ys) in zip(first, new) for a, b in zip(xs, ys)
             if a is not None and b is not None]
    same = sum(a == b for a, b in pairs)
    at = counts.get
    p2 = at((12, "stored"))[0] > at((3, "stored"))[0] if at((12, "stored")) and at((3, "stored")) else None
    p3 = (at((12, "(r)"))[0] > max(at((12, "ramp"))[0], at((12, "(q)"))[0])
          if all(at((12, k)) for k in ("(r)", "ramp", "(q)")) else None)
    p4 = at((12, "(c)"))[0] >= at((12, "stored"))[0] if at((12, "(c)")) and at((12, "stored")) else None
    within, r = at((3, "(a)")), at((3, "(r)"))
    p5 = within[0] <= REPLICATION_WITHIN_AT_MOST * within[2] and within[1] > r[1] if within and r else None
    o1 = next((xs[0] for _, letter, xs in new if letter == "O"), None)
    return [(len(pairs), same, same >= REPLICATION_SAME_AT_LEAST if pairs else None), p2, p3, p4, p5,
            None if o1 is None else not o1]


def _count_cell(n):
    """A seed replication count as the flow tables write it: reaching the goal of all, and in
    brackets reaching it or ending past the wall's line."""
    return f"{n[0]} of {n[2]} ({n[1]})"


# the seed replication's later sets of seeds: each stage and the predictions asked there (docs/fidelity-why.md)
REPLICATION_STAGES = {CURVE_FLOW_MORE_STAGE: (1, 2, 3, 4, 5), CURVE_FLOW_CROSSING_STAGE: (1, 3, 4, 5, 6)}


def _replication_predictions(asked, verdicts):
    """The words of the seed replication's predictions `asked` (their numbers) at a later set of
    seeds, from replication_verdict's `verdicts` there."""
    (n, same, p1), *rest = verdicts
    words = {1: f"at least {REPLICATION_SAME_AT_LEAST} of the verdicts coming out alike at this set and the first "
                f"({same} of the {n} asked at both)",
             2: "at 12 h more flows through the stored networks reaching the goal than at 3 h",
             3: "at 12 h more under (r) than under the ramp and under (q)",
             4: "at 12 h at least as many under (c) as through the stored networks",
             5: f"at 3 h at most {REPLICATION_WITHIN_AT_MOST:.0%} under (a), and more of them reaching the goal or "
                "ending past the wall's line than under (r)",
             6: "(O1) failing"}
    held = dict(zip(range(1, 7), [p1] + rest))
    return "; ".join(f"(P{k}) {words[k]}: (P{k}) {_verdict(held[k])}" for k in asked)


def seed_replication_test(results):
    """The flow tests' seed replication (the REPLICATION_STAGES, beside the curve flows'
    mappings): every flow test's verdicts, and the order tests' maps' counts, at the curve's 3 h
    and 12 h mappings at new root seeds beside the first ones."""
    first = _map_reading_files(results, CURVE_FLOW_STAGE)
    later = {stage: files for stage in REPLICATION_STAGES
             if (files := _map_reading_files(results, stage)) is not None}
    if first is None or not later:
        return []
    sets = [first] + list(later.values())
    verdicts = [_flow_verdicts(files) for files in sets]
    counts = [_replication_counts(files) for files in sets]
    seeds = [_seed_list(_curve_flows(*files)) for files in sets]
    rows = [[f"({letter}{i + 1})", f"{test}"] + [_verdict(by[j][2][i]) for by in verdicts]
            for j, (test, letter, xs) in enumerate(verdicts[0]) for i in range(len(xs))]
    totals = [[f"{name}: {what}"] + [_count_cell(c[0][(h, name)]) if (h, name) in c[0] else "-"
                                     for h in NEAR_FLOW_HOURS for c in counts]
              for name, what in REPLICATION_MAPS.items()]
    each = {k: v for c in counts for k, v in c[1].items()}
    trials = {k: v for c in counts for k, v in c[2].items()}
    per_seed = [[str(seed)] + [f"{trials[(seed, h)][0]}{' (timed out)' if trials[(seed, h)][1] else ''}"
                               for h in NEAR_FLOW_HOURS] +
                [_count_cell(each[(seed, h, name)]) if (seed, h, name) in each else "-"
                 for h in NEAR_FLOW_HOURS for name in ("stored", "ramp", "(r)", "(c)")]
                for seed in sorted({seed for seed, _ in trials})]
    lengths = [f"{h:g} h" for h in NEAR_FLOW_HOURS]
    stages = ", ".join(f"`scripts/fidelity --stage {stage}`" for stage in later)
    asked = ["At " + seed + " (`--stage " + stage + "`): " +
             _replication_predictions(REPLICATION_STAGES[stage], replication_verdict(verdicts[0], v, c[0])) + ".\n\n"
             for stage, seed, v, c in zip(later, seeds[1:], verdicts[1:], counts[1:])]
    return ["#### The flow tests' seed replication\n\n",
            f"From the maps and networks of {stages}: the curve's {' and '.join(lengths)} mappings again at new root "
            f"seeds, with the same code, profile, name and trial as `scripts/fidelity --stage {CURVE_FLOW_STAGE}`. "
            f"Every flow test's predictions, each with its section's counts and bounds, at {seeds[0]} (the sections "
            f"above) and at each new set of seeds:\n\n",
            _table(["prediction", "test"] + seeds, rows), "\n",
            "The order tests' maps over each set of seeds: the fused flows that reached the goal, and in brackets "
            "those that reached it or ended past the wall's line.\n\n",
            _table(["map"] + [f"{h} {s}" for h in lengths for s in seeds], totals), "\n",
            "Each seed: the multiscale agent's trial 0 (steps) after each mapping, then the flows through the stored "
            "networks, the ramp, (r) and (c) at each length.\n\n",
            _table(["seed"] + [f"{h} trial 0" for h in lengths] +
                   [f"{h} {name}" for h in lengths for name in ("stored", "ramp", "(r)", "(c)")], per_seed), "\n",
            "The predictions of docs/fidelity-why.md (\"the flow tests' seed replication\" and \"the seed "
            "replication at root seeds 13-18\"), each written before its set's computation, and asked at that "
            "set:\n\n"] + asked


CROSSING_FLOWS_LEAVE_AT_LEAST = 0.5  # (E2), (E3): a mapping's stored flows leaving the start's side, of all


class TrialCrossing(NamedTuple):
    """A curve-flow mapping's trial 0 beside its stored flows, as the escape-crossing test reads
    them: the trial timed out, its steps; its stored flows (_curve_flows) reaching the goal,
    those reaching it or ending past the wall's line (_past_the_wall), all of them; its loop
    escapes, those begun on the start's side; the counted step of its path's last crossing off
    the start's side (fidelity_why.last_crossing; None if it ends there), the agent on a drive
    then (not exploring), and a loop escape begun on the start's side at or before it
    (fidelity_why.escape_before_crossing)."""
    timed_out: bool
    steps: int
    goal: int
    past: int
    flows: int
    loops: int
    start_loops: int
    crossing: object
    driving: bool
    escaped: bool


def _trial_crossing(res, idx, traj, dominant, world, flows):
    """The TrialCrossing of one trial (its trials row `idx`, path and dominant scales, in an open
    result file with its decisions) beside static `flows` of its mapping."""
    from . import fidelity_why as why
    t, d = res.trials, res.decisions(idx)
    k = why.last_crossing(traj, world, world.start)
    starts, _, before = why.escape_before_crossing(res, idx, traj, world, decisions=d)
    return TrialCrossing(
        bool(t.loc[idx, "timed_out"]), int(t.loc[idx, "steps"]), sum(f[0] == "goal" for f in flows),
        sum(_past_the_wall(f, world) for f in flows), len(flows), int((d.outcome == "loop").sum()), len(starts), k,
        bool(k is not None and dominant[k - 1] >= 0), before is not None)


@functools.lru_cache(maxsize=None)
def _trial_crossings(path, nets_path):
    """{(hours, seed): TrialCrossing} of the curve flows' NEAR_FLOW_HOURS trial 0s in a curve-flow
    stage's file and networks."""
    from . import fidelity_why as why
    hours, flows, out = curve_hours(), _curve_flows(path, nets_path), {}
    with load(Path(path)) as res:
        world = res.world_data[FLOW_WORLD]
        for (variant, seed, _), idx, traj, dominant, _ in why._episode_paths(res, world=FLOW_WORLD):
            if hours[variant] in NEAR_FLOW_HOURS:
                out[(hours[variant], seed)] = _trial_crossing(res, idx, traj, dominant, world,
                                                              flows[(variant, seed)][4])
    return out


def escape_crossing_verdict(crossings):
    """(E1)-(E3) of the escape-crossing test over {(hours, seed): TrialCrossing}, each None where
    no trial 0 asks it."""
    e1, e2, e3 = [], [], []
    for (h, _), c in crossings.items():
        if h == 3 and c.crossing is not None:
            e1.append(c.escaped)
        (e3 if c.past >= CROSSING_FLOWS_LEAVE_AT_LEAST * c.flows else e2).append(follows_flows(c))
    return [all(x) if x else None for x in (e1, e2, e3)]


def follows_flows(c):
    """Whether a trial (a TrialCrossing) did as its static flows say, the escape-crossing test's
    (E2) and (E3): where most of them reach the goal or end past the wall's line
    (CROSSING_FLOWS_LEAVE_AT_LEAST), it crossed last with no loop escape begun on the start's
    side before; where they mostly stay, it never got off that side or crossed after such an
    escape."""
    if c.past >= CROSSING_FLOWS_LEAVE_AT_LEAST * c.flows:
        return c.crossing is not None and not c.escaped
    return c.crossing is None or c.escaped


def _crossing_row(key, c):
    """A trial 0's row of the escape-crossing test's table."""
    crossed = c.crossing is not None
    return [str(key[1]), f"{key[0]:g} h", f"{c.steps}{' (timed out)' if c.timed_out else ''}",
            f"{c.goal} of {c.flows} ({c.past})", f"{c.loops} ({c.start_loops})", str(c.crossing) if crossed else "-",
            ("on a drive" if c.driving else "exploring") if crossed else "-", ("yes" if c.escaped else "no")
            if crossed else "-"]


LATER_CROSSING_STAGE = "history_last_commit"  # the escape-crossing test beyond trial 0: its trials after 0


def _later_crossings(path):
    """{(seed, trial): (timed out, steps, loop escapes, those begun on the start's side, the counted
    step of the path's last crossing off the start's side or None, the agent on a drive then, a
    loop escape begun on the start's side at or before it)} of the 3 h first attempts in a file
    that keeps paths and decisions (fidelity_why.last_crossing, escape_before_crossing)."""
    from . import fidelity_why as why
    hours, out = curve_hours(), {}
    with load(Path(path)) as res:
        world = res.world_data[FLOW_WORLD]
        for (variant, seed, _), idx, traj, dominant, _ in why._episode_paths(res, world=FLOW_WORLD):
            if hours.get(variant) != 3:
                continue
            d = res.decisions(idx)
            k = why.last_crossing(traj, world, world.start)
            starts, _, before = why.escape_before_crossing(res, idx, traj, world, decisions=d)
            out[(seed, int(res.trials.loc[idx, "index"]))] = (
                bool(res.trials.loc[idx, "timed_out"]), int(res.trials.loc[idx, "steps"]),
                int((d.outcome == "loop").sum()), len(starts), k, bool(k is not None and dominant[k - 1] >= 0),
                before is not None)
    return out


def later_crossing_verdict(crossings):
    """(E4) of the escape-crossing test over _later_crossings' {(seed, trial): ...}: every trial
    after trial 0 whose path ends off the start's side crossed last after a loop escape begun
    there; None where none does."""
    asked = [c[6] for (_, trial), c in crossings.items() if trial > 0 and c[4] is not None]
    return all(asked) if asked else None


def _later_crossing_part(results, found):
    """The escape-crossing test's part beyond trial 0 (LATER_CROSSING_STAGE's 3 h trials after
    trial 0), beside `found`, the trial 0s of the curve-flow stages {(hours, seed): TrialCrossing}."""
    path = merged_file(results / "history", "path_efficiency", LATER_CROSSING_STAGE)
    if path is None:
        return []
    later = _later_crossings(str(path))
    rows = [[str(seed), str(trial), f"{c[1]}{' (timed out)' if c[0] else ''}", f"{c[2]} ({c[3]})",
             "-" if c[4] is None else str(c[4]), "-" if c[4] is None else ("on a drive" if c[5] else "exploring"),
             "-" if c[4] is None else ("yes" if c[6] else "no")]
            for (seed, trial), c in sorted(later.items()) if trial > 0]
    zeros = [(seed, c[1]) for (seed, trial), c in later.items() if trial == 0 and (3, seed) in found]
    same = sum(found[(3, seed)].steps == steps for seed, steps in zeros)
    return [f"Beyond trial 0: the 3 h trials after trial 0 of `scripts/fidelity --stage {LATER_CROSSING_STAGE}` "
            f"({_seed_list({(None, seed) for seed, _ in later})}, the same mappings), each started from the networks "
            "the trials before it left, with the trial 0s' columns less the stored flows (the mapped networks', "
            "which these trials no longer decide by). "
            f"Its trial 0s took the same steps as the curve-flow stages' at {same} of the {len(zeros)} seeds both "
            "ran.\n\n",
            _table(["seed", "trial", "steps", "loop escapes", "last crossing", "then", "escape before"], rows), "\n",
            "The prediction of docs/fidelity-why.md (\"the escape-crossing test beyond trial 0\"), written before the "
            "computation: (E4) every one of these trials whose path ends off the start's side having crossed last "
            f"after a loop escape begun there: (E4) {_verdict(later_crossing_verdict(later))}.\n\n"]


def escape_crossing_test(results):
    """The escape-crossing test (the history_curve_flows_crossings stage, beside the curve flows'
    and the seed replication's mappings): where each 3 h and 12 h trial 0 last got off the start's
    side of the Env 4 wall, and whether a loop escape came before, beside its stored flows."""
    files = [_map_reading_files(results, stage) for stage in
             (CURVE_FLOW_STAGE, CURVE_FLOW_MORE_STAGE, CURVE_FLOW_CROSSING_STAGE)]
    if files[-1] is None:
        return []
    found = [_trial_crossings(*f) if f else {} for f in files]
    rows = [_crossing_row(key, c) for by in found for key, c in sorted(by.items(), key=lambda x: (x[0][1], x[0][0]))]
    read = [_verdict(x) for x in escape_crossing_verdict({**found[0], **found[1]})]
    asked = [_verdict(x) for x in escape_crossing_verdict(found[-1])]
    seeds = [_seed_list({(None, seed) for _, seed in by}) if by else "-" for by in found]
    cut = f"{CROSSING_FLOWS_LEAVE_AT_LEAST:.0%}"
    return ["#### The escape-crossing test\n\n",
            f"From `scripts/fidelity --stage {CURVE_FLOW_CROSSING_STAGE}` (the seed replication's mappings at "
            f"{seeds[2]}), beside `--stage {CURVE_FLOW_STAGE}` ({seeds[0]}) and `--stage {CURVE_FLOW_MORE_STAGE}` "
            f"({seeds[1]}): each {' and '.join(f'{h:g} h' for h in NEAR_FLOW_HOURS)} mapping's trial 0 of the "
            "multiscale agent; its stored flows (the curve's static-flow test's, through its stored networks) that "
            "reached the goal, and in brackets those that reached it or ended past the wall's line; its loop escapes, "
            "and in brackets those begun on the start's side; the counted step of its path's last crossing off the "
            "start's side (\"-\" if it ends there), whether the agent was on a decision's drive or exploring then, "
            "and whether a loop escape begun on the start's side came at or before it.\n\n",
            _table(["seed", "mapping", "trial 0", "stored flows", "loop escapes", "last crossing", "then",
                    "escape before"], rows), "\n",
            f"The predictions of docs/fidelity-why.md (\"the escape-crossing test\"), written after a reading of "
            f"{seeds[0]} and {seeds[1]}, before the run of {seeds[2]}, and asked there: (E1) every 3 h trial 0 whose "
            f"path ends off the start's side having crossed last after a loop escape begun there: (E1) {asked[0]}; "
            f"(E2) every trial 0 whose stored flows mostly stay on the start's side (fewer than {cut} reaching the "
            f"goal or ending past the wall's line) never getting off it or crossing last after such an escape: (E2) "
            f"{asked[1]}; (E3) every trial 0 whose stored flows mostly leave it (at least {cut}) crossing last with "
            f"no loop escape before: (E3) {asked[2]}. The same rules at the seeds read before (the reading, not a "
            f"test): {read[0]}, {read[1]} and {read[2]}.\n\n"] + _later_crossing_part(results, {**found[0], **found[1]})


def _curve_flow_stage_files(results):
    """The (result file, network file) of each curve-flow stage that has both: the curve flows' and
    the seed replication's (REPLICATION_STAGES), in that order."""
    return [found for stage in (CURVE_FLOW_STAGE,) + tuple(REPLICATION_STAGES)
            if (found := _map_reading_files(results, stage)) is not None]


LEVEL_P_BELOW = 0.05  # (V2): the one-sided Mann-Whitney test's p at one scale at least


def level_verdict(stay, leave):
    """(V1) and (V2) of the start-side level test from the start-side levels {scale: [one per
    mapping]} of the mappings whose stored flows stay and of those whose flows leave: ([(V1),
    (V2)], each None without both groups; {scale: the one-sided Mann-Whitney p, stay below
    leave})."""
    from scipy.stats import mannwhitneyu
    scales = [k for k in stay if stay[k] and leave.get(k)]
    if not scales:
        return [None, None], {}
    p = {k: float(mannwhitneyu(stay[k], leave[k], alternative="less").pvalue) for k in scales}
    return [all(np.median(stay[k]) < np.median(leave[k]) for k in scales), min(p.values()) < LEVEL_P_BELOW], p


def _flows_group(crossing):
    """A mapping's group by its stored flows (a TrialCrossing's): "leave" where at least
    CROSSING_FLOWS_LEAVE_AT_LEAST of them reach the goal or end past the wall's line (the
    escape-crossing test's rule), else "stay"."""
    return "leave" if crossing.past >= CROSSING_FLOWS_LEAVE_AT_LEAST * crossing.flows else "stay"


def _twelve_hour_groups(files, read, value=lambda x: x):
    """The 12 h mappings of curve-flow stages' (file, networks) `files`, each with read(path,
    nets)'s {(variant, seed): {scale: x}} of it: ([(seed, its stored flows that reached the goal
    or ended past the wall's line, its flows, its group, {scale: x})] by seed, {"stay" or
    "leave": {scale: [value(x) over the group's mappings]}}), a mapping's group _flows_group's."""
    hours, mappings, groups = curve_hours(), [], {"stay": {}, "leave": {}}
    for path, nets in files:
        crossings = _trial_crossings(path, nets)
        for (variant, seed), by in sorted(read(path, nets).items(), key=lambda x: x[0][1]):
            if hours[variant] != 12:
                continue
            c = crossings[(12, seed)]
            past, n, group = c.past, c.flows, _flows_group(c)
            for k, x in by.items():
                groups[group].setdefault(k, []).append(value(x))
            mappings.append((seed, past, n, group, by))
    return mappings, groups


def start_side_level_test(results):
    """The start-side level test (the 12 h mappings of the curve flows and of the seed
    replication's stages): whether the 12 h maps whose stored flows stay on the start's side are
    more peaked there than those whose flows leave."""
    found = _curve_flow_stage_files(results)
    if len(found) < 2:
        return []
    mappings, groups = _twelve_hour_groups(found, _start_side_levels, lambda pair: pair[0])
    rows = [[str(seed), f"{past} of {n}", group] + [f"{level:.2f}" for level, _ in scales.values()]
            for seed, past, n, group, scales in mappings]
    (v1, v2), p = level_verdict(groups["stay"], groups["leave"])
    scales = list(groups["leave"] or groups["stay"])
    medians = [[k, f"{np.median(groups['stay'][k]):.2f} ({len(groups['stay'][k])})" if groups["stay"].get(k) else "-",
                f"{np.median(groups['leave'][k]):.2f} ({len(groups['leave'][k])})" if groups["leave"].get(k) else "-",
                f"{p[k]:.3f}" if k in p else "-"] for k in scales]
    return ["#### The start-side level test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages: each 12 h mapping's stored flows that reached the goal or ended past the wall's "
            f"line (of its flows), whether they mostly stay on the start's side (fewer than "
            f"{CROSSING_FLOWS_LEAVE_AT_LEAST:.0%}) or leave it, and at each scale the start-side level: the median "
            "stored weight over the cells whose place lies on the start's side, over the scale's largest weight (the "
            "order-and-values test's).\n\n",
            _table(["seed", "stored flows leaving", "flows"] + [f"{k} level" for k in scales], rows), "\n",
            "Each scale: the median level of the mappings whose flows stay and of those whose flows leave (in "
            "brackets, how many mappings), and a one-sided Mann-Whitney test's p of the staying mappings' levels "
            "lying lower.\n\n",
            _table(["scale", "flows stay", "flows leave", "p"], medians), "\n",
            "The predictions of docs/fidelity-why.md (\"the start-side level test\"), written before the computation: "
            f"(V1) at every scale the staying mappings' median level below the leaving ones': (V1) {_verdict(v1)}; "
            f"(V2) at one scale at least p < {LEVEL_P_BELOW:g}: (V2) {_verdict(v2)}.\n\n"]


# the validity test's thresholds: each map's name and the threshold its stored networks are fused at
VALIDITY_THRESHOLDS = {"(t1)": 0.01, "(t0)": 0.0}  # e97aea1's, and 0db6241's none (docs/experiments.md)
VALIDITY_MAPS = ("stored", "(r)") + tuple(VALIDITY_THRESHOLDS) + ("(g)",)  # its columns, in order


@disk_cached
def _validity_flows(path, nets_path):
    """{(variant, seed): {name: fidelity_why.static_flow}} of a curve-flow stage's NEAR_FLOW_HOURS
    mappings, as _altered_flows follows them: each VALIDITY_THRESHOLDS name's through the stored
    networks fused at its threshold, and "(g)" through the order-and-values test's (r) networks
    (fidelity_why.reordered_network, the stored order), each scale gated by its stored networks
    at the variant's own threshold (fidelity_why.GatedPreplayGrid)."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p, fused, flow in _near_flow_inputs(res, nets):
            eps, clamp, threshold = float(p["reward_epsilon"]), float(p["reward_clamp"]), float(p["validity_threshold"])
            stored = _preplay_grids(ms, scales, p, world, fused, _stored_network)
            here = out[(variant, seed)] = {name: why.static_flow(ms, stored, world, {**p, "validity_threshold": t},
                                                                 *flow)
                                           for name, t in VALIDITY_THRESHOLDS.items()}
            gated = [why.GatedPreplayGrid(ms.place_rates(k), why.reordered_network(ms, ms.place_rates(k), scales[k],
                                                                                   world, "stored"),
                                          grid, eps, clamp, threshold) for k, grid in zip(fused, stored)]
            here["(g)"] = why.static_flow(ms, gated, world, p, *flow)
    return out


def _valid_shares(ms, rates, net, world, p):
    """The validity test's valid shares of one scale (_validity_shares)."""
    from . import fidelity_why as why
    eps, clamp, shares = float(p["reward_epsilon"]), float(p["reward_clamp"]), []
    for values in (net, why.reordered_network(ms, rates, net, world, "stored")):
        points, named, _ = why.decision_field(ms, why.PreplayGrid(rates, values, eps, clamp), world, p)
        shares.append(float(named[why.on_start_side(points, world)].mean()))
    return tuple(shares)


@disk_cached
def _validity_shares(path, nets_path):
    """{(variant, seed): {scale: (the share of the start's side where the scale alone names a
    heading with its stored networks, the same with the order-and-values test's (r) network)}}
    of a curve-flow stage's NEAR_FLOW_HOURS mappings (_scale_readings): the points of
    fidelity_why.decision_field's lattice on the start's side (on_start_side), each scale's
    decisions there at the variant's threshold."""
    return _scale_readings(path, nets_path, _valid_shares)


VALIDITY_LEAVE_AT_LEAST = 0.5  # (W1), (W2): the staying mappings' 12 h flows reaching the goal or past the wall
VALIDITY_SHORT_AT_MOST = 0.1  # (W3): the share of the 3 h flows reaching the goal under (t0)


def _most_leave(n):
    """Whether at least VALIDITY_LEAVE_AT_LEAST of a group's flows reached the goal or ended past
    the wall's line, from its counts n (flows reaching the goal, those or ending past the wall's
    line, flows); None without them."""
    return None if not n else n[1] >= VALIDITY_LEAVE_AT_LEAST * n[2]


def validity_verdict(totals, shares):
    """(W1)-(W4) of the validity test from totals {(hours, "stay" or "leave", VALIDITY_MAPS name):
    (flows reaching the goal, those or ending past the wall's line, flows)} over the mappings of
    each group, and shares {("stay" or "leave"): [the small scale's stored valid share at each 12
    h mapping]}, each None without its counts."""
    t1, g = totals.get((12, "stay", "(t1)")), totals.get((12, "stay", "(g)"))
    short = [n for (h, _, name), n in totals.items() if h == 3 and name == "(t0)"]
    goal, flows = sum(n[0] for n in short), sum(n[2] for n in short)
    stay, leave = shares.get("stay"), shares.get("leave")
    return [_most_leave(t1), None if not g else not _most_leave(g),
            goal <= VALIDITY_SHORT_AT_MOST * flows if flows else None,
            bool(np.median(stay) < np.median(leave)) if stay and leave else None]


def _grouped_flow_counts(files, names, altered):
    """The flows of curve-flow stages' (file, networks) `files` counted by mapping and by group: the
    stored flows ("stored"), the order-and-values test's (r) ("(r)") and altered(path, nets)'s
    {(variant, seed): {name: flows}}, each of `names` in turn. Returns ({(hours, group, name):
    (flows reaching the goal, those or ending past the wall's line, flows)} over each group's
    mappings, [(seed, hours, group, (variant, seed), [each name's counts])] by seed and length),
    a mapping's group "stay" or "leave" by its stored flows (the escape-crossing test's rule)."""
    hours, totals, found = curve_hours(), {}, []
    for path, nets in files:
        with load(Path(path)) as res:
            world = res.world_data[FLOW_WORLD]
        crossings, stored, reordered = _trial_crossings(path, nets), _curve_flows(path, nets), \
            _reordered_flows(path, nets)
        for key, by in altered(path, nets).items():
            h, c = hours[key[0]], crossings[(hours[key[0]], key[1])]
            group = _flows_group(c)
            maps = {"stored": stored[key][4], "(r)": reordered[key]["stored order"], **by}
            counts = [(sum(f[0] == "goal" for f in maps[name]), sum(_past_the_wall(f, world) for f in maps[name]),
                       len(maps[name])) for name in names]
            for name, n in zip(names, counts):
                totals[(h, group, name)] = tuple(a + b for a, b in zip(totals.get((h, group, name), (0, 0, 0)), n))
            found.append((key[1], h, group, key, counts))
    return totals, sorted(found, key=lambda x: x[:2])


def _grouped_stage_counts(results, names, altered):
    """_grouped_flow_counts over the curve-flow stages (_curve_flow_stage_files) and those stages'
    files: (totals, found, files), or None before two of them have both their files."""
    files = _curve_flow_stage_files(results)
    return (*_grouped_flow_counts(files, names, altered), files) if len(files) >= 2 else None


def _named_flows(name, flows):
    """An `altered` for _grouped_stage_counts of one set of flows: (path, nets) -> {(variant, seed):
    {name: flows(path, nets)'s flows of it}}."""
    return lambda path, nets: {key: {name: fl} for key, fl in flows(path, nets).items()}


def _group_sums(totals, names):
    """The rows of a grouped flow test's sums (_grouped_flow_counts' totals): each length and
    group, each of `names`' counts."""
    return [[f"{h:g} h", group] + [_count_cell(totals[(h, group, name)]) for name in names]
            for h in NEAR_FLOW_HOURS for group in ("stay", "leave") if (h, group, names[0]) in totals]


def _validity_tally(files):
    """The validity test's counts over curve-flow stages' (file, networks) `files`: ({(hours, group,
    VALIDITY_MAPS name): (flows reaching the goal, those or ending past the wall's line, flows)},
    {"stay" or "leave": [the small scale's stored valid share at each 12 h mapping]}, the seeds'
    table rows), each mapping's group its stored flows' (_grouped_flow_counts)."""
    totals, found = _grouped_flow_counts(files, VALIDITY_MAPS, _validity_flows)
    valid = {key: x for files_here in files for key, x in _validity_shares(*files_here).items()}
    shares, rows = {}, []
    for seed, h, group, key, counts in found:
        if h == 12:
            shares.setdefault(group, []).append(valid[key]["small"][0])
        rows.append([str(seed), f"{h:g} h", group] + [_count_cell(n) for n in counts] +
                    [f"{a:.2f} ({b:.2f})" for a, b in valid[key].values()])
    return totals, shares, rows


def validity_test(results):
    """The validity test (the 3 h and 12 h mappings of the curve flows and of the seed
    replication's stages): the static flows with the stored networks fused at e97aea1's and
    0db6241's validity thresholds, and with the ramp's values in the stored order gated by the
    stored networks' validity; each scale's valid share of the start's side."""
    files = _curve_flow_stage_files(results)
    if len(files) < 2:
        return []
    totals, shares, rows = _validity_tally(files)
    scales = list(_validity_shares(*files[0]).popitem()[1])
    w1, w2, w3, w4 = (_verdict(x) for x in validity_verdict(totals, shares))
    sums = _group_sums(totals, VALIDITY_MAPS)
    medians = [[group, f"{np.median(xs):.2f}", str(len(xs))] for group, xs in sorted(shares.items(), reverse=True)]
    return ["#### The validity test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages, at the "
            f"{' and '.join(f'{h:g} h' for h in NEAR_FLOW_HOURS)} mappings: the near-link flow test's fused flows "
            "through the stored networks (at the profile's validity threshold, 0.1); (r) with the ramp's values in the "
            f"stored order (the order-and-values test's); (t1) through the stored networks fused at e97aea1's "
            f"threshold, {VALIDITY_THRESHOLDS['(t1)']:g}; (t0) at 0db6241's, none (every scale fused where any of "
            "its Q values is above 0); (g) through (r)'s networks, each scale's Q values set to 0 at the map cells "
            "where its stored networks' largest Q value, before the obstacle mask, is below 0.1. Each mapping: its "
            "group (whether its stored flows mostly stay on the start's side or leave it, the escape-crossing test's "
            "rule), the flows that reached the goal of all and in brackets those that reached it or ended past the "
            "wall's line, and each scale's valid share of the start's side: the share of the points of a 1 m lattice "
            "there (those within the body's radius of a wall left out) where that scale alone names a heading, with "
            "its stored networks, and in brackets with (r)'s.\n\n",
            _table(["seed", "mapping", "flows"] + [f"{name}" for name in VALIDITY_MAPS] +
                   [f"{k} valid share" for k in scales], rows), "\n",
            "Each length and group, over its mappings:\n\n",
            _table(["mapping", "flows"] + list(VALIDITY_MAPS), sums), "\n",
            "The small scale's stored valid share of the start's side: its median over the 12 h mappings of each "
            "group, and how many mappings.\n\n",
            _table(["flows", "median share", "mappings"], medians), "\n",
            "The predictions of docs/fidelity-why.md (\"the validity test\"), written before the computation: (W1) at "
            "the 12 h mappings whose stored flows stay on the start's side, under (t1) at least "
            f"{VALIDITY_LEAVE_AT_LEAST:.0%} of their flows reaching the goal or ending past the wall's line: (W1) "
            f"{w1}; (W2) at the same mappings under (g) fewer than {VALIDITY_LEAVE_AT_LEAST:.0%}: (W2) {w2}; (W3) at "
            f"3 h under (t0) at most {VALIDITY_SHORT_AT_MOST:.0%} of the flows reaching the goal: (W3) {w3}; (W4) the "
            "small scale's median stored valid share of the start's side lower at the 12 h mappings whose flows stay "
            f"than at those whose flows leave: (W4) {w4}.\n\n"]


@disk_cached
def _one_scale_values_flows(path, nets_path):
    """_altered_flows of a curve-flow stage's file and networks: for each ONE_SCALE_ORDER scale,
    that scale's weights the order-and-values test's (r) (fidelity_why.reordered_network in the
    stored order) and the others' stored."""
    from . import fidelity_why as why
    return _altered_flows(path, nets_path, {
        alone: lambda ms, rates, net, world, k, alone=alone: why.reordered_network(ms, rates, net, world, "stored")
        if k == alone else net for alone in ONE_SCALE_ORDER})


def one_scale_values_verdict(totals):
    """(U1)-(U3) of the one-scale values test from totals {(hours, "stay" or "leave", name):
    (flows reaching the goal, those or ending past the wall's line, flows)} (ONE_SCALE_ORDER
    names), each None without its counts: whether at the 12 h mappings whose flows stay at least
    VALIDITY_LEAVE_AT_LEAST of them leave with the large scale's (r) alone, and fewer with the
    small's, with the medium's."""
    at = {k: totals.get((12, "stay", k)) for k in ONE_SCALE_ORDER}
    leave = {k: _most_leave(n) for k, n in at.items()}
    return [leave["large"]] + [None if leave[k] is None else not leave[k] for k in ("small", "medium")]


def one_scale_values_test(results):
    """The one-scale values test (the 3 h and 12 h mappings of the curve flows and of the seed
    replication's stages): the static flows with one scale's map the ramp's values in its
    stored order and the others stored, for each scale in turn."""
    names = ("stored", "(r)") + ONE_SCALE_ORDER
    got = _grouped_stage_counts(results, names, _one_scale_values_flows)
    if got is None:
        return []
    totals, found, _ = got
    rows = [[str(seed), group] + [_count_cell(n) for n in counts] for seed, h, group, _, counts in found if h == 12]
    u1, u2, u3 = (_verdict(x) for x in one_scale_values_verdict(totals))
    sums = _group_sums(totals, names)
    columns = ["stored", "(r) every scale"] + [f"(r) {k} alone" for k in ONE_SCALE_ORDER]
    return ["#### The one-scale values test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages, at the "
            f"{' and '.join(f'{h:g} h' for h in NEAR_FLOW_HOURS)} mappings: the near-link flow test's fused flows "
            "through the stored networks; with every scale's map the ramp's values in its stored order (the "
            "order-and-values test's (r)); and with one scale's map so and the other two scales' stored, for each "
            "scale. Each 12 h mapping: its group (the validity test's), the flows that reached the goal of all, and "
            "in brackets those that reached it or ended past the wall's line.\n\n",
            _table(["seed", "flows"] + columns, rows), "\n",
            "Each length and group, over its mappings:\n\n",
            _table(["mapping", "flows"] + columns, sums), "\n",
            "The predictions of docs/fidelity-why.md (\"the one-scale values test\"), written before the "
            "computation, at the 12 h mappings whose stored flows stay on the start's side: (U1) with the large "
            f"scale's map alone in (r) at least {VALIDITY_LEAVE_AT_LEAST:.0%} of their flows reaching the goal or "
            f"ending past the wall's line: (U1) {u1}; (U2) with the small scale's alone fewer: (U2) {u2}; (U3) with "
            f"the medium scale's alone fewer: (U3) {u3}.\n\n"]


MEDIUM_SCALE = "medium"  # the medium-scale test's scale


@disk_cached
def _medium_flows(path, nets_path):
    """{(variant, seed): {"stored": flows, "(r)": flows}} of a curve-flow stage's NEAR_FLOW_HOURS
    mappings, as _altered_flows follows them but with MEDIUM_SCALE alone (a single-scale flow):
    its stored networks, and the order-and-values test's (r) network of it
    (fidelity_why.reordered_network in the stored order)."""
    from . import fidelity_why as why
    from .networks import load_networks
    makes = {"stored": _stored_network,
             "(r)": lambda ms, rates, net, world, k: why.reordered_network(ms, rates, net, world, "stored")}
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p, _, flow in _near_flow_inputs(res, nets):
            out[(variant, seed)] = {
                name: why.static_flow(ms, _preplay_grids(ms, scales, p, world, (MEDIUM_SCALE,), make), world, p, *flow)
                for name, make in makes.items()}
    return out


@disk_cached
def _dominant_shares(path, nets_path):
    """{(variant, seed): {"stored" or "(r) medium": {scale or "none": the share of the start's side's
    points where the fused decision's dominant scale is it}}} of a curve-flow stage's
    NEAR_FLOW_HOURS mappings, every scale's stored networks fused, or MEDIUM_SCALE's the
    order-and-values test's (r) beside the others' stored: fidelity_why.DominantDecision at the
    points of decision_field's lattice on the start's side (on_start_side)."""
    from . import fidelity_why as why
    from .networks import load_networks
    makes = {"stored": _stored_network,
             "(r) medium": lambda ms, rates, net, world, k: why.reordered_network(ms, rates, net, world, "stored")
             if k == MEDIUM_SCALE else net}
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p, fused, _ in _near_flow_inputs(res, nets):
            here = out[(variant, seed)] = {}
            for name, make in makes.items():
                grids = _preplay_grids(ms, scales, p, world, fused, make)
                points = why.decision_field(ms, grids, world, p)[0]
                dominant = why.DominantDecision(ms, grids, world, p).dominant(points[why.on_start_side(points, world)])
                here[name] = {**{k: float(np.mean(dominant == i)) for i, k in enumerate(fused)},
                              "none": float(np.mean(dominant < 0))}
    return out


MEDIUM_DOMINANT_AT_LEAST = 0.5  # (H3): the medium scale's dominant share of the start's side, at the median


def medium_scale_verdict(totals, shares):
    """(H1)-(H3) of the medium-scale test from totals {(hours, "stay" or "leave", name): (flows
    reaching the goal, those or ending past the wall's line, flows)} ("medium alone", "medium
    alone (r)") and shares [the medium scale's dominant share of the start's side, every scale
    stored, at each 12 h mapping whose flows stay], each None without its counts."""
    alone, reordered = totals.get((12, "stay", "medium alone")), totals.get((12, "stay", "medium alone (r)"))
    return [None if not alone else not _most_leave(alone), _most_leave(reordered),
            bool(np.median(shares) >= MEDIUM_DOMINANT_AT_LEAST) if shares else None]


def medium_scale_test(results):
    """The medium-scale test (the 3 h and 12 h mappings of the curve flows and of the seed
    replication's stages): the medium scale alone, stored and in (r), and which scale the fused
    decisions on the start's side rest on, every scale stored and the medium's map in (r)."""
    names = ("stored", "(r) medium", "medium alone", "medium alone (r)")

    def altered(path, nets):
        one, alone = _one_scale_values_flows(path, nets), _medium_flows(path, nets)
        return {key: {"(r) medium": one[key][MEDIUM_SCALE], "medium alone": alone[key]["stored"],
                      "medium alone (r)": alone[key]["(r)"]} for key in alone}
    got = _grouped_stage_counts(results, names, altered)
    if got is None:
        return []
    totals, found, files = got
    dominant = {key: x for here in files for key, x in _dominant_shares(*here).items()}
    shown = ("small", MEDIUM_SCALE, "large", "none")
    rows = [[str(seed), group] + [_count_cell(n) for n in counts] +
            [f"{dominant[key]['stored'][k]:.2f} ({dominant[key]['(r) medium'][k]:.2f})" for k in shown]
            for seed, h, group, key, counts in found if h == 12]
    stay = [dominant[key]["stored"][MEDIUM_SCALE] for _, h, group, key, _ in found if h == 12 and group == "stay"]
    h1, h2, h3 = (_verdict(x) for x in medium_scale_verdict(totals, stay))
    columns = ["stored", "(r) medium alone, the others stored", "medium scale alone", "medium scale alone, (r)"]
    return ["#### The medium-scale test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages, at the "
            f"{' and '.join(f'{h:g} h' for h in NEAR_FLOW_HOURS)} mappings: the near-link flow test's fused flows "
            "through the stored networks, and with the medium scale's map the ramp's values in its stored order "
            "(the order-and-values test's (r)) beside the other scales' stored ones (the one-scale values test's); "
            "and the flows of the medium scale alone, with no fusion, through its stored networks and with (r)'s "
            "map. Each 12 h mapping: its group (the validity test's), the flows that reached the goal of all and in "
            "brackets those that reached it or ended past the wall's line, then each scale's dominant share of the "
            "start's side: the share of the points of a 1 m lattice there (those within the body's radius of a wall "
            "left out) where the fused decision's dominant scale (the valid scale of the largest weight) is that "
            "scale, every scale stored, and in brackets with the medium scale's map in (r); \"none\" where no scale "
            "is valid.\n\n",
            _table(["seed", "flows"] + columns + [f"{k} dominant" for k in shown], rows), "\n",
            "Each length and group, over its mappings:\n\n",
            _table(["mapping", "flows"] + columns, _group_sums(totals, names)), "\n",
            "The predictions of docs/fidelity-why.md (\"the medium-scale test\"), written before the computation, at "
            "the 12 h mappings whose stored flows stay on the start's side: (H1) with the medium scale alone and its "
            f"stored networks fewer than {VALIDITY_LEAVE_AT_LEAST:.0%} of their flows reaching the goal or ending "
            f"past the wall's line: (H1) {h1}; (H2) with the medium scale alone and (r)'s map at least "
            f"{VALIDITY_LEAVE_AT_LEAST:.0%}: (H2) {h2}; (H3) with every scale stored, the medium scale the dominant "
            f"scale over at least {MEDIUM_DOMINANT_AT_LEAST:.0%} of the start's side's points at the median of "
            f"those mappings: (H3) {h3}.\n\n"]


LEAD_SCALE = "large"  # the large-scale lead test: the scale the fusion leaves out, and whose lead it reads


@disk_cached
def _without_lead_flows(path, nets_path):
    """{(variant, seed): flows} of a curve-flow stage's NEAR_FLOW_HOURS mappings, as _altered_flows
    follows them but with the strategy's scales other than LEAD_SCALE fused, each through its
    stored networks (the pairs test's small-and-medium agent)."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p, fused, flow in _near_flow_inputs(res, nets):
            kept = tuple(k for k in fused if k != LEAD_SCALE)
            out[(variant, seed)] = why.static_flow(
                ms, _preplay_grids(ms, scales, p, world, kept, _stored_network), world, p, *flow)
    return out


def _start_side_lead(path):
    """{(hours, seed): (the counted steps a curve-flow stage's NEAR_FLOW_HOURS trial 0 spent on the
    start's side with a scale leading, the share of them LEAD_SCALE led)}, from its path and
    recorded dominant scales (fidelity_why.on_start_side of each step's position)."""
    from . import fidelity_why as why
    hours, out = curve_hours(), {}
    with load(Path(path)) as res:
        world, lead = res.world_data[FLOW_WORLD], res.scale_names.index(LEAD_SCALE)
        for (variant, seed, _), _, traj, dominant, _ in why._episode_paths(res, world=FLOW_WORLD):
            if hours[variant] in NEAR_FLOW_HOURS:
                d = np.asarray(dominant)
                led = why.on_start_side(np.asarray(traj)[:, :2], world) & (d >= 0)
                out[(hours[variant], seed)] = (int(led.sum()), float(np.mean(d[led] == lead)) if led.any()
                                               else float("nan"))
    return out


LEAD_AT_LEAST = 0.5  # (J3): the share of a trial 0's led start-side steps the large scale leads


def lead_verdict(totals, leads):
    """(J1)-(J3) of the large-scale lead test from totals {(hours, "stay" or "leave", name): (flows
    reaching the goal, those or ending past the wall's line, flows)} ("stored", "without large")
    and leads [the large scale's share of each 12 h trial 0's led start-side steps, NaN where it
    has none: not asked], each None without its counts."""
    stay, leave = totals.get((12, "stay", "without large")), totals.get((12, "leave", "without large"))
    stored, asked = totals.get((12, "leave", "stored")), [x for x in leads if np.isfinite(x)]
    return [_most_leave(stay),
            leave[0] < stored[0] if leave and stored else None,
            all(x > LEAD_AT_LEAST for x in asked) if asked else None]


def lead_test(results):
    """The large-scale lead test (the 3 h and 12 h mappings of the curve flows and of the seed
    replication's stages): the static flows fused without the large scale, and the large
    scale's lead at the steps each trial 0 spent on the start's side."""
    names = ("stored", "without large")
    got = _grouped_stage_counts(results, names, _named_flows("without large", _without_lead_flows))
    if got is None:
        return []
    totals, found, files = got
    led = {key: x for path, _ in files for key, x in _start_side_lead(path).items()}
    rows, leads = [], []
    for seed, h, group, _, counts in found:
        steps, share = led[(h, seed)]
        rows.append([str(seed), f"{h:g} h", group] + [_count_cell(n) for n in counts] +
                    [str(steps), "-" if np.isnan(share) else f"{share:.2f}"])
        if h == 12:
            leads.append(share)
    j1, j2, j3 = (_verdict(x) for x in lead_verdict(totals, leads))
    return ["#### The large-scale lead test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages, at the "
            f"{' and '.join(f'{h:g} h' for h in NEAR_FLOW_HOURS)} mappings: the near-link flow test's fused flows "
            "through the stored networks, and through the small and medium scales' stored networks fused without "
            "the large scale (the pairs test's small-and-medium agent). Each mapping: its group (the validity "
            "test's), the flows that reached the goal of all and in brackets those that reached it or ended past "
            "the wall's line; then its trial 0's counted steps on the start's side with a scale leading (its "
            "recorded dominant scale, not exploring), and the share of them the large scale led.\n\n",
            _table(["seed", "mapping", "flows", "stored", "without the large scale", "trial 0's led steps on the "
                    "start's side", "large scale's share"], rows), "\n",
            "Each length and group, over its mappings:\n\n",
            _table(["mapping", "flows", "stored", "without the large scale"], _group_sums(totals, names)), "\n",
            "The predictions of docs/fidelity-why.md (\"the large-scale lead test\"), written before the computation: "
            "(J1) at the 12 h mappings whose stored flows stay on the start's side, without the large scale at least "
            f"{VALIDITY_LEAVE_AT_LEAST:.0%} of their flows reaching the goal or ending past the wall's line: (J1) "
            f"{j1}; (J2) at the 12 h mappings whose flows leave, without the large scale fewer flows reaching the "
            f"goal than with it: (J2) {j2}; (J3) in each 12 h trial 0, the large scale leading more than "
            f"{LEAD_AT_LEAST:.0%} of the steps on the start's side with a scale leading: (J3) {j3}.\n\n"]


@disk_cached
def _large_map_flows(path, nets_path):
    """_altered_flows of a curve-flow stage's file and networks, "(l)": LEAD_SCALE's weights
    fidelity_why.reordered_network's in the way-round order (its stored values; the
    order-and-values test's (q) at that scale alone), the others' stored."""
    from . import fidelity_why as why
    return _altered_flows(path, nets_path, {
        "(l)": lambda ms, rates, net, world, k: why.reordered_network(ms, rates, net, world, "ideal")
        if k == LEAD_SCALE else net})


def large_map_verdict(totals):
    """(Y1) and (Y2) of the large-map test from totals {(hours, "stay" or "leave", name): (flows
    reaching the goal, those or ending past the wall's line, flows)} ("(i)", "(l)"): whether at
    the 12 h mappings whose flows stay at least VALIDITY_LEAVE_AT_LEAST of them leave, each None
    without its counts."""
    at = [totals.get((12, "stay", name)) for name in ("(i)", "(l)")]
    return [_most_leave(n) for n in at]


def large_map_test(results):
    """The large-map test (the 3 h and 12 h mappings of the curve flows and of the seed
    replication's stages): the static flows with the large scale's map the ideal ramp, or its
    stored values in the way-round order, beside the other scales' stored maps."""
    names = ("stored", "(r)", "(i)", "(l)")

    def altered(path, nets):
        ideal, large = _ideal_flows(path, nets), _large_map_flows(path, nets)
        return {key: {"(i)": ideal[key][LEAD_SCALE], "(l)": large[key]["(l)"]} for key in large}
    got = _grouped_stage_counts(results, names, altered)
    if got is None:
        return []
    totals, found, _ = got
    rows = [[str(seed), group] + [_count_cell(n) for n in counts] for seed, h, group, _, counts in found if h == 12]
    y1, y2 = (_verdict(x) for x in large_map_verdict(totals))
    columns = ["stored", "(r) every scale", "(i) large ideal", "(l) large stored values, way-round order"]
    return ["#### The large-map test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages, at the "
            f"{' and '.join(f'{h:g} h' for h in NEAR_FLOW_HOURS)} mappings: the near-link flow test's fused flows "
            "through the stored networks; with every scale's map the ramp's values in its stored order (the "
            "order-and-values test's (r)); (i) with the large scale's map the ideal ramp and the other scales' "
            "stored (the ideal-map flow test's (i)); (l) with the large scale's stored values given to its cells "
            "with a field in the order of their way-round closeness and the other scales' stored. Each preplay runs "
            "through its stored adjacency. Each 12 h mapping: its group (the validity test's), the flows that "
            "reached the goal of all, and in brackets those that reached it or ended past the wall's line.\n\n",
            _table(["seed", "flows"] + columns, rows), "\n",
            "Each length and group, over its mappings:\n\n",
            _table(["mapping", "flows"] + columns, _group_sums(totals, names)), "\n",
            "The predictions of docs/fidelity-why.md (\"the large-map test\"), written before the computation (at "
            "root seeds 4 and 5, (i)'s counts were in the ideal-map flow test's table), at the 12 h mappings whose "
            f"stored flows stay on the start's side: (Y1) under (i) at least {VALIDITY_LEAVE_AT_LEAST:.0%} of their "
            f"flows reaching the goal or ending past the wall's line: (Y1) {y1}; (Y2) under (l) at least "
            f"{VALIDITY_LEAVE_AT_LEAST:.0%}: (Y2) {y2}.\n\n"]


@disk_cached
def _start_side_readings(path, nets_path):
    """{(variant, seed): {scale: fidelity_why.weight_reading of its stored weights}} of a
    curve-flow stage's NEAR_FLOW_HOURS mappings: each scale's start-side reading (_scale_readings)."""
    from . import fidelity_why as why
    return _scale_readings(path, nets_path,
                           lambda ms, rates, net, world, p: why.weight_reading(ms, rates, net.reward, world))


READING_P_AT_LEAST = 0.05  # (B1): the one-sided Mann-Whitney p of the large scale's readings, at least


def large_reading_verdict(stay, leave):
    """(B1) of the large reading test from the large scale's start-side readings at the 12 h
    mappings whose flows stay and at those whose flows leave: (whether the one-sided
    Mann-Whitney p of the staying ones lying lower is at least READING_P_AT_LEAST, that p),
    (None, NaN) without both groups."""
    from scipy.stats import mannwhitneyu
    if not stay or not leave:
        return None, float("nan")
    p = float(mannwhitneyu(stay, leave, alternative="less").pvalue)
    return p >= READING_P_AT_LEAST, p


def large_reading_test(results):
    """The large reading test (the 12 h mappings of the curve flows and of the seed replication's
    stages): each scale's start-side reading, at the mappings whose stored flows stay on the
    start's side and at those whose flows leave."""
    files = _curve_flow_stage_files(results)
    if len(files) < 2:
        return []
    mappings, groups = _twelve_hour_groups(files, _start_side_readings)
    rows = [[str(seed), group] + [f"{x:.2f}" for x in by.values()] for seed, _, _, group, by in mappings]
    scales = list(groups["leave"] or groups["stay"])
    held, p = large_reading_verdict(groups["stay"].get(LEAD_SCALE), groups["leave"].get(LEAD_SCALE))
    medians = [[group] + [f"{np.nanmedian(groups[group][k]):.2f}" if groups[group].get(k) else "-" for k in scales] +
               [str(len(groups[group].get(LEAD_SCALE, [])))] for group in ("stay", "leave")]
    return ["#### The large reading test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages, at the 12 h mappings: each mapping's group (the validity test's) and each "
            "scale's start-side reading (the readout test's reading of the stored weights: their rank correlation, "
            "over the cells with a field whose place lies on the start's side, with each cell's way-round "
            "closeness).\n\n",
            _table(["seed", "flows"] + [f"{k} reading" for k in scales], rows), "\n",
            "Each group: each scale's median reading over its mappings, and how many mappings.\n\n",
            _table(["flows"] + [f"{k} median" for k in scales] + ["mappings"], medians), "\n",
            f"A one-sided Mann-Whitney test of the {LEAD_SCALE} scale's readings at the staying mappings lying lower "
            f"gives p = {p:.3f}.\n\n",
            "The prediction of docs/fidelity-why.md (\"the large reading test\"), written before the computation: (B1) "
            f"at the large scale that p at least {READING_P_AT_LEAST:g}: (B1) {_verdict(held)}.\n\n"]


def _stored_start_side(path, nets_path):
    """Each NEAR_FLOW_HOURS mapping of a curve-flow stage (its file and networks), every scale's
    stored networks fused, read at the points of decision_field's lattice on the start's side
    (on_start_side): (variant, seed, its map set, its network's scales, the fused scales, the
    points, fidelity_why.MaskedValues of the stored networks' PreplayGrids)."""
    from . import fidelity_why as why
    from .networks import load_networks
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p, fused, _ in _near_flow_inputs(res, nets):
            grids = _preplay_grids(ms, scales, p, world, fused, _stored_network)
            points = why.decision_field(ms, grids, world, p)[0]
            yield (variant, seed, ms, scales, fused, points[why.on_start_side(points, world)],
                   why.MaskedValues(ms, grids, world, p))


@disk_cached
def _variation_parts(path, nets_path):
    """{(variant, seed): {"closed points": the share of the start's side's points where the obstacle
    mask closes some heading, "dominant" and "dominant (m)": {scale: the share of them where the fused
    decision's dominant scale is it}, as the agent fuses and under the variation test's (m), scale:
    {"valid": the share of them where it is valid, "closed" and "zero": the parts of its variation
    summed over them, fidelity_why.variation_parts', "unmasked": its median variation before the
    mask where the medium and large scales are both valid before it}}} of a curve-flow stage's
    NEAR_FLOW_HOURS mappings, every scale's stored networks fused, at the points of decision_field's
    lattice on the start's side (on_start_side)."""
    from . import fidelity_why as why
    out = {}
    for variant, seed, _, _, fused, points, decide in _stored_start_side(path, nets_path):
        q, mask = decide.values(points)
        parts = why.variation_parts(q, mask, decide.threshold, decide.pairs)
        both = parts["unmasked valid"][[fused.index(k) for k in (MEDIUM_SCALE, LEAD_SCALE)]].all(axis=0)
        here = out[(variant, seed)] = {"closed points": float(np.mean(~mask.all(axis=1)))}
        for name, values in (("dominant", np.where(mask, q, 0.0)), ("dominant (m)", q)):
            dominant = why.fuse(values, decide.threshold, decide.pairs)[2]
            here[name] = {**{k: float(np.mean(dominant == i)) for i, k in enumerate(fused)},
                          "none": float(np.mean(dominant < 0))}
        for i, k in enumerate(fused):
            here[k] = {"valid": float(np.mean(parts["valid"][i])),
                       "closed": float(parts["closed"][i].sum() / max(parts["masked"][i].sum(), 1e-12)),
                       "zero": float(parts["zero"][i].sum() / max(parts["unmasked"][i].sum(), 1e-12)),
                       "unmasked": float(np.median(parts["unmasked"][i][both])) if both.any() else float("nan")}
    return out


@disk_cached
def _mask_after_flows(path, nets_path):
    """{(variant, seed): flows} of a curve-flow stage's NEAR_FLOW_HOURS mappings, as _altered_flows
    follows them but under the variation test's (m): every scale's stored networks weighed before
    the obstacle mask and the mask applied to their fused profile (fidelity_why.MaskAfterGrid)."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p, fused, flow in _near_flow_inputs(res, nets):
            grids = _preplay_grids(ms, scales, p, world, fused, _stored_network)
            after = why.MaskAfterGrid(grids, float(p["validity_threshold"]), p.get("variation_pairs", "ccw"))
            out[(variant, seed)] = why.static_flow(ms, after, world, p, *flow)
    return out


LARGE_DOMINANT_AT_LEAST = 0.5  # (Z2): the large scale's dominant share of a mapping's start side under (m)
CLOSED_PART_BELOW = 0.5  # (Z4): the median share of the large scale's variation from pairs touching a closed heading


def variation_verdict(totals, parts):
    """(Z2)-(Z5) of the variation test from totals {(hours, "stay" or "leave", name): (flows reaching
    the goal, those or ending past the wall's line, flows)} ("(m)") and parts [each 12 h mapping's
    _variation_parts reading], each None without its counts."""
    if parts:
        z2 = _most((x["dominant (m)"][LEAD_SCALE] >= LARGE_DOMINANT_AT_LEAST for x in parts), len(parts))
        larger = [x[LEAD_SCALE]["unmasked"] > x[MEDIUM_SCALE]["unmasked"] for x in parts
                  if np.isfinite(x[LEAD_SCALE]["unmasked"]) and np.isfinite(x[MEDIUM_SCALE]["unmasked"])]
        z3 = _most(larger, len(parts))
        z4 = bool(np.median([x[LEAD_SCALE]["closed"] for x in parts]) < CLOSED_PART_BELOW)
    else:
        z2 = z3 = z4 = None
    stay = _most_leave(totals.get((12, "stay", "(m)")))
    return [z2, z3, z4, None if stay is None else not stay]


def variation_test(results):
    """The variation test (the 3 h and 12 h mappings of the curve flows and of the seed replication's
    stages): what each scale's directional variation on the start's side is made of, which scale
    leads with the fusion's weights read before the obstacle mask ((m)), and the static flows
    under (m)."""
    names = ("stored", "(m)")
    got = _grouped_stage_counts(results, names, _named_flows("(m)", _mask_after_flows))
    if got is None:
        return []
    totals, found, files = got
    parts = {key: x for here in files for key, x in _variation_parts(*here).items()}
    scales = ("small", MEDIUM_SCALE, LEAD_SCALE)
    rows, twelve = [], []
    for seed, h, group, key, counts in found:
        if h != 12:
            continue
        x = parts[key]
        twelve.append(x)
        rows.append([str(seed), group] + [_count_cell(n) for n in counts] + [f"{x['closed points']:.2f}"] +
                    [f"{x[k]['valid']:.2f}" for k in scales] +
                    [f"{x[k]['unmasked']:.2f}" for k in (MEDIUM_SCALE, LEAD_SCALE)] +
                    [f"{x[LEAD_SCALE][part]:.2f}" for part in ("closed", "zero")] +
                    [f"{x['dominant'][LEAD_SCALE]:.2f} ({x['dominant (m)'][LEAD_SCALE]:.2f})"])
    z2, z3, z4, z5 = (_verdict(v) for v in variation_verdict(totals, twelve))
    three = [parts[key] for _, h, _, key, _ in found if h == 3]
    led = variation_verdict({}, three)[:2]
    z11 = _verdict(None if None in led else all(led))
    lengths = [[f"{h:g} h", str(len(by)),
                f"{sum(x[LEAD_SCALE]['unmasked'] > x[MEDIUM_SCALE]['unmasked'] for x in by)} of {len(by)}",
                f"{sum(x['dominant (m)'][LEAD_SCALE] >= LARGE_DOMINANT_AT_LEAST for x in by)} of {len(by)}"] +
               [f"{np.nanmedian([x[k]['unmasked'] for x in by]):.2f}" for k in (MEDIUM_SCALE, LEAD_SCALE)] +
               [f"{np.median([x[LEAD_SCALE]['closed'] for x in by]):.2f}",
                f"{np.median([x['dominant'][LEAD_SCALE] for x in by]):.2f} "
                f"({np.median([x['dominant (m)'][LEAD_SCALE] for x in by]):.2f})"]
               for h, by in ((12, twelve), (3, three)) if by]
    columns = (["stored flows", "(m) flows", "points with a closed heading"] + [f"{k} valid" for k in scales] +
               [f"{k} variation before the mask" for k in (MEDIUM_SCALE, LEAD_SCALE)] +
               [f"{LEAD_SCALE} variation: part at a closed heading", f"{LEAD_SCALE} variation: part at a zero Q",
                f"{LEAD_SCALE} dominant ((m))"])
    return ["#### The variation test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages, at the "
            f"{' and '.join(f'{h:g} h' for h in NEAR_FLOW_HOURS)} mappings, every scale's stored networks fused, "
            "read at the points of the medium-scale test's lattice on the start's side. Each 12 h mapping: its "
            "group (the validity test's); the near-link flow test's fused flows through the stored networks, and "
            "under (m), the mask after the fusion (each scale's validity, normalisation and directional variation "
            "read from its Q values before the obstacle mask, and the mask then applied to the fused profile), "
            "each as the flows that reached the goal of all and in brackets those that reached it or ended past the "
            "wall's line; the share of the points where the mask closes some heading; each scale's share of the "
            "points where it is valid; the medium and large scales' median variation before the mask, over the "
            "points where both are valid before it; the share of the large scale's variation, summed over the "
            "points where it is valid, from the pairs of neighbouring headings that touch a closed heading, and "
            "the share of its variation before the mask from the pairs that touch a heading whose Q is 0; and the "
            "large scale's dominant share of the points as the agent fuses, and in brackets under (m).\n\n",
            _table(["seed", "flows"] + columns, rows), "\n",
            "Each length and group, over its mappings:\n\n",
            _table(["mapping", "flows"] + ["stored flows", "(m) flows"], _group_sums(totals, names)), "\n",
            "Each length, over its mappings: how many; at how many the large scale's median variation before the "
            f"mask is larger than the medium scale's, and at how many under (m) it is the dominant scale over at least "
            f"{LARGE_DOMINANT_AT_LEAST:.0%} of the points; the medians over the mappings of the medium and large "
            "scales' variations before the mask, of the large scale's part at a closed heading, and of its dominant "
            "share as the agent fuses and in brackets under (m).\n\n",
            _table(["mapping", "mappings", "large varies more", "large leads under (m)",
                    f"{MEDIUM_SCALE} variation before the mask", f"{LEAD_SCALE} variation before the mask",
                    f"{LEAD_SCALE} variation: part at a closed heading", f"{LEAD_SCALE} dominant ((m))"],
                   lengths), "\n",
            "The prediction of docs/fidelity-why.md (\"the variation and preplay-reach tests at 3 h\"), written "
            "before the computation: (Z11) at most of the 3 h mappings the large scale's median variation before the "
            "mask larger than the medium scale's, and under (m) the large scale the dominant scale over at least "
            f"{LARGE_DOMINANT_AT_LEAST:.0%} of the start's side's points: (Z11) {z11}.\n\n",
            "The predictions of docs/fidelity-why.md (\"the variation test\"), written before the computation: "
            f"(Z2) under (m) the large scale the dominant scale over at least {LARGE_DOMINANT_AT_LEAST:.0%} of the "
            f"start's side's points at most of the 12 h mappings: (Z2) {z2}; (Z3) at most of them the large scale's "
            f"median variation before the mask larger than the medium scale's: (Z3) {z3}; (Z4) at the median of "
            f"them less than {CLOSED_PART_BELOW:.0%} of the large scale's variation from the pairs that touch a "
            f"closed heading: (Z4) {z4}; (Z5) under (m), at the 12 h mappings whose stored flows stay on the start's "
            f"side, fewer than {VALIDITY_LEAVE_AT_LEAST:.0%} of their flows reaching the goal or ending past the "
            f"wall's line: (Z5) {z5}.\n\n"]


def _length_rows(groups, medians, counts):
    """Each mapping length's summary row of a start-side test, over `groups` [(hours, [each mapping's
    reading])] that have mappings: the length (or the row's label, a string in place of hours), how many
    mappings, the median over them of each of `medians` [(read, digits): read(reading)], and at how many
    each of `counts` [rule(reading)] holds, as "k of n"."""
    return [[h if isinstance(h, str) else f"{h:g} h", str(len(by))] +
            [f"{np.nanmedian([read(x) for x in by]):.{digits}f}" for read, digits in medians] +
            [f"{sum(rule(x) for x in by)} of {len(by)}" for rule in counts] for h, by in groups if by]


def _per_scale(names, scales, digits=None):
    """_length_rows' medians of a reading's x[scale][name] for each of `names`, each of `scales` within
    it, to 2 places or as `digits` {name: places} gives them."""
    return [(lambda x, k=k, n=name: x[k][n], (digits or {}).get(name, 2)) for name in names for k in scales]


def _start_side_mappings(results, read):
    """The start-side tests' mappings, from the curve-flow stages' files (at least two of them; None
    before): (_twelve_hour_groups' 12 h mappings of read(path, nets), their readings alone, the 3 h
    mappings' readings)."""
    files = _curve_flow_stage_files(results)
    if len(files) < 2:
        return None
    mappings, hours = _twelve_hour_groups(files, read)[0], curve_hours()
    three = [x for path, nets in files for (variant, _), x in read(path, nets).items() if hours[variant] == 3]
    return mappings, [by for *_, by in mappings], three


def _both_valid_cells(points, fused, decide):
    """The map cells of `points` (a _stored_start_side mapping's) where the medium and large scales are
    both valid before the obstacle mask with their stored weights."""
    valid = dict(zip(fused, decide.values(points)[0].max(axis=2) >= decide.threshold))
    return decide.cells(points)[valid[MEDIUM_SCALE] & valid[LEAD_SCALE]]


def _profile_variations(grid, cells, weights, decide):
    """The median directional variation of a scale's stored-preplay Q profiles before the mask (through
    its PreplayGrid `grid`, at map cells `cells`) with each set of reward `weights` (S x n_place), over
    the cells where the scale is valid with that set (fidelity_why.fusion_weights): S."""
    from . import fidelity_why as why
    q = why.preplay_q_sets(grid.net, grid.v[:, cells], weights, grid.epsilon, grid.clamp)
    ok, _, variation, _ = why.fusion_weights(q, decide.threshold, decide.pairs)
    return np.array([why.finite_median(np.where(ok[i], variation[i], np.nan)) for i in range(len(weights))])


def _reach_points(ms, scales, fused, points, decide):
    """The preplay-reach test's reading at one mapping's start-side `points` (_stored_start_side's):
    ({scale: its median reach, fidelity_why.preplay_reach's, over the points where it is valid before
    the mask and the headings with a prediction}, the points where the medium and large scales are
    both valid before the mask)."""
    from . import fidelity_why as why
    q, cells = decide.values(points)[0], decide.cells(points)
    valid = dict(zip(fused, q.max(axis=2) >= decide.threshold))
    reach = {k: why.finite_median(why.preplay_reach(ms, ms.place_rates(k), scales[k], points[valid[k]],
                                                    cells[valid[k]])) for k in fused}
    return reach, points[valid[MEDIUM_SCALE] & valid[LEAD_SCALE]]


@disk_cached
def _reach_parts(path, nets_path):
    """{(variant, seed): {"distance": the medium scale's median reach, "points": how many points the
    map variations are read at, scale: {"reach": its median reach (fidelity_why.preplay_reach) over
    the points where it is valid before the mask and the headings with a prediction, "common" and
    "own": its map's median variation (fidelity_why.map_variation) read at "distance" and at its own
    median reach}}} of a curve-flow stage's NEAR_FLOW_HOURS mappings, at the variation test's points
    (decision_field's lattice on the start's side), the map variations over those where the medium and
    large scales are both valid before the mask and every reading lies on the map."""
    from . import fidelity_why as why
    out = {}
    for variant, seed, ms, scales, fused, points, decide in _stored_start_side(path, nets_path):
        reach, both = _reach_points(ms, scales, fused, points, decide)
        read = {(k, name): why.map_variation(ms, ms.reward(k), both, d, decide.pairs)
                for k in (MEDIUM_SCALE, LEAD_SCALE) for name, d in (("common", reach[MEDIUM_SCALE]), ("own", reach[k]))}
        whole = np.logical_and.reduce([np.isfinite(x) for x in read.values()])
        here = out[(variant, seed)] = {"distance": reach[MEDIUM_SCALE], "points": int(whole.sum())}
        for k in fused:
            here[k] = {"reach": reach[k], **{name: float(np.median(read[(k, name)][whole])) if whole.any()
                                             else float("nan") for name in ("common", "own") if (k, name) in read}}
    return out


def preplay_reach_verdict(parts):
    """(Z6)-(Z8) of the preplay-reach test from parts [each 12 h mapping's _reach_parts reading], each
    None without a mapping: the large scale's reach larger than the medium's at every mapping, its map's
    variation at the common distance no larger at most of them, at its own reach larger at most."""
    if not parts:
        return [None, None, None]
    return [all(x[LEAD_SCALE]["reach"] > x[MEDIUM_SCALE]["reach"] for x in parts),
            _most((x[LEAD_SCALE]["common"] <= x[MEDIUM_SCALE]["common"] for x in parts), len(parts)),
            _most((x[LEAD_SCALE]["own"] > x[MEDIUM_SCALE]["own"] for x in parts), len(parts))]


def preplay_reach_test(results):
    """The preplay-reach test (the 12 h mappings of the curve flows and of the seed replication's stages,
    and each length's summary, 3 h too): how far ahead each scale's preplay reads on the start's side,
    and how much the medium and large scales' maps vary over the headings read at one distance ahead
    and at each one's own reach."""
    files = _curve_flow_stage_files(results)
    if len(files) < 2:
        return []
    mappings = _twelve_hour_groups(files, _reach_parts)[0]
    scales = [k for k in ("small", MEDIUM_SCALE, LEAD_SCALE) if k in mappings[0][4]] if mappings else []
    rows = [[str(seed), group] + [f"{by[k]['reach']:.1f}" for k in scales] + [f"{by['distance']:.1f}"] +
            [f"{by[k][name]:.2f}" for name in ("common", "own") for k in (MEDIUM_SCALE, LEAD_SCALE)] +
            [str(by["points"])] for seed, _, _, group, by in mappings]
    z6, z7, z8 = (_verdict(v) for v in preplay_reach_verdict([by for *_, by in mappings]))
    hours = curve_hours()
    three = [x for path, nets in files for (variant, _), x in _reach_parts(path, nets).items() if hours[variant] == 3]
    more = [x[LEAD_SCALE]["common"] > x[MEDIUM_SCALE]["common"] for x in three]
    z12 = _verdict(_most(more, len(three)) if three else None)
    lengths = _length_rows(((12, [by for *_, by in mappings]), (3, three)),
                           [(lambda x, k=k: x[k]["reach"], 1) for k in scales] +
                           [(lambda x, k=k: x[k]["common"], 2) for k in (MEDIUM_SCALE, LEAD_SCALE)],
                           [lambda x, n=name: x[LEAD_SCALE][n] > x[MEDIUM_SCALE][n] for name in ("common", "own")])
    columns = ([f"{k} reach (m)" for k in scales] + ["distance (m)"] +
               [f"{k} map variation at {where}" for where in ("the distance", "its own reach")
                for k in (MEDIUM_SCALE, LEAD_SCALE)] + ["points"])
    return ["#### The preplay-reach test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages, at the 12 h mappings, read at the variation test's points on the start's side. "
            "Each mapping: its group (the validity test's); each scale's median reach, the distance from a point "
            "to the centre of a heading's stored-preplay prediction (its rates over the cells' places, each "
            "cell's place its map cell of largest rate), over the points where the scale is valid before the "
            "mask and the headings with a prediction; the distance the maps are read at, the medium scale's "
            "median reach; the medium and large scales' maps (each its reward-cell rate over the map grid) read "
            "that distance ahead along the eight headings, and then each at its own median reach, each profile "
            "normalised by its largest value, as the median of its directional variation (as the fusion reads a "
            "profile) over the points where the two scales are both valid before the mask and every reading "
            "lies on the map; and how many points those are.\n\n",
            _table(["seed", "flows"] + columns, rows), "\n",
            "Each length, over its mappings: how many; the medians over the mappings of each scale's reach and of the "
            "medium and large scales' map variations at the distance; and at how many the large scale's map varies "
            "more than the medium scale's, at the distance and each at its own reach.\n\n",
            _table(["mapping", "mappings"] + [f"{k} reach (m)" for k in scales] +
                   [f"{k} map variation at the distance" for k in (MEDIUM_SCALE, LEAD_SCALE)] +
                   ["large varies more at the distance", "large varies more at its own reach"], lengths), "\n",
            "The prediction of docs/fidelity-why.md (\"the variation and preplay-reach tests at 3 h\"), written "
            "before the computation: (Z12) at most of the 3 h mappings, read at the same distance ahead, the large "
            f"scale's map varying more over the headings than the medium scale's: (Z12) {z12}.\n\n",
            "The predictions of docs/fidelity-why.md (\"the preplay-reach test\"), written before the computation: "
            f"(Z6) the large scale's median reach larger than the medium scale's at every 12 h mapping: (Z6) {z6}; "
            "(Z7) read at the same distance ahead, the large scale's map varying no more than the medium scale's "
            f"at most of them: (Z7) {z7}; (Z8) read at each scale's own reach, the large scale's map varying more "
            f"than the medium scale's at most of them: (Z8) {z8}.\n\n"]


@disk_cached
def _profile_shapes(path, nets_path):
    """{(variant, seed): {"points": how many points it is read at, scale: {"contrast", "shape": the
    medians of fidelity_why.profile_shape's over them}}} of a curve-flow stage's NEAR_FLOW_HOURS
    mappings: the stored networks' Q values before the mask at the variation test's points
    (_stored_start_side) where the medium and large scales are both valid before it."""
    from . import fidelity_why as why
    out = {}
    for variant, seed, _, _, fused, points, decide in _stored_start_side(path, nets_path):
        contrast, shape = why.profile_shape(decide.values(points)[0], decide.threshold, decide.pairs)
        both = np.isfinite(contrast[fused.index(MEDIUM_SCALE)]) & np.isfinite(contrast[fused.index(LEAD_SCALE)])
        out[(variant, seed)] = {"points": int(both.sum()),
                                **{k: {"contrast": why.finite_median(contrast[i][both]),
                                       "shape": why.finite_median(shape[i][both])} for i, k in enumerate(fused)}}
    return out


def profile_shape_verdict(parts):
    """(Z13) and (Z14) of the profile-shape test from parts [each 12 h mapping's _profile_shapes
    reading], each None without a mapping: the large scale's median contrast larger than the medium
    scale's at most of them, its median shape no larger at most of them."""
    if not parts:
        return [None, None]
    return [_most((x[LEAD_SCALE]["contrast"] > x[MEDIUM_SCALE]["contrast"] for x in parts), len(parts)),
            _most((x[LEAD_SCALE]["shape"] <= x[MEDIUM_SCALE]["shape"] for x in parts), len(parts))]


def profile_shape_test(results):
    """The profile-shape test (the 12 h mappings of the curve flows and of the seed replication's
    stages, and each length's summary, 3 h too): each scale's Q profiles' contrast and shape on the
    start's side, where the medium and large scales are both valid before the mask."""
    found = _start_side_mappings(results, _profile_shapes)
    if found is None:
        return []
    mappings, twelve, three = found
    scales = [k for k in ("small", MEDIUM_SCALE, LEAD_SCALE) if mappings and k in mappings[0][4]]
    rows = [[str(seed), group] + [f"{by[k][part]:.2f}" for part in ("contrast", "shape") for k in scales] +
            [str(by["points"])] for seed, _, _, group, by in mappings]
    z13, z14 = (_verdict(v) for v in profile_shape_verdict(twelve))
    pair = (MEDIUM_SCALE, LEAD_SCALE)
    lengths = _length_rows(((12, twelve), (3, three)),
                           _per_scale(("contrast", "shape"), pair),
                           [lambda x, p=part: x[LEAD_SCALE][p] > x[MEDIUM_SCALE][p] for part in ("contrast", "shape")])
    return ["#### The profile-shape test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages: the stored networks' Q profiles before the obstacle mask at the variation test's "
            "points on the start's side where the medium and large scales are both valid before it. Each 12 h "
            "mapping: its group (the validity test's), each scale's median contrast (one less a valid profile's "
            "smallest value over its largest) and median shape (its directional variation over its contrast: "
            "about 2 for one peak and one trough, more for more), each over those points where the scale is valid "
            "(the shape where its contrast is above 0), and how many points.\n\n",
            _table(["seed", "flows"] + [f"{k} {part}" for part in ("contrast", "shape") for k in scales] + ["points"],
                   rows), "\n",
            "Each length, over its mappings: how many; the medians over the mappings of the medium and large "
            "scales' contrasts and shapes; and at how many the large scale's is the larger.\n\n",
            _table(["mapping", "mappings"] + [f"{k} {part}" for part in ("contrast", "shape") for k in pair] +
                   ["large contrast larger", "large shape larger"], lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the profile-shape test\"), written before the computation, "
            "at the 12 h mappings: (Z13) at most of them the large scale's median contrast larger than the medium "
            f"scale's: (Z13) {z13}; (Z14) at most of them the large scale's median shape no larger than the medium "
            f"scale's: (Z14) {z14}.\n\n"]


@disk_cached
def _weight_slopes(path, nets_path):
    """{(variant, seed): {"distance": the medium scale's median reach, "points": how many points the
    maps are read at, scale: {"fall": its stored weights' fall per metre (fidelity_why.weight_fall),
    "speed": its replay's metres per step (fidelity_why.replay_speed, the arrival from the stored
    rates at the goal through the stored adjacency), and for the medium and large scales "stored" and
    "ideal": the median variation of its stored map and of its ideal map (its weights
    fidelity_why.ideal_network's) read at "distance" (fidelity_why.map_variation)}}} of a curve-flow
    stage's NEAR_FLOW_HOURS mappings, the maps read at the preplay-reach test's points (_reach_points)
    where every reading of both lies on the map."""
    from . import fidelity_why as why
    from .networks import reward_rates
    with load(Path(path)) as res:
        params = why._params(res)
    out = {}
    for variant, seed, ms, scales, fused, points, decide in _stored_start_side(path, nets_path):
        world, steps = decide.world, int(params[variant]["replay_steps"])
        reach, both = _reach_points(ms, scales, fused, points, decide)
        grids = dict(zip(fused, decide.grids))
        read = {}
        for k in (MEDIUM_SCALE, LEAD_SCALE):
            rates, net = ms.place_rates(k), scales[k]
            ideal = reward_rates(why.ideal_network(ms, rates, net, world).reward, rates, grids[k].epsilon,
                                 grids[k].clamp)
            for name, m in (("stored", ms.reward(k)), ("ideal", ideal)):
                read[(k, name)] = why.map_variation(ms, m, both, reach[MEDIUM_SCALE], decide.pairs)
        whole = np.logical_and.reduce([np.isfinite(x) for x in read.values()])
        here = out[(variant, seed)] = {"distance": reach[MEDIUM_SCALE], "points": int(whole.sum())}
        for k in fused:
            rates, net = ms.place_rates(k), scales[k]
            arrival = why.replay_arrival(net.adjacency_a, net.adjacency_b, net.activity["v"], steps)
            here[k] = {"fall": why.weight_fall(ms, rates, net.reward, world),
                       "speed": why.replay_speed(ms, rates, net.reward, arrival, steps, world),
                       **{name: float(np.median(read[(k, name)][whole])) if whole.any() else float("nan")
                          for name in ("stored", "ideal") if (k, name) in read}}
    return out


def weight_slope_verdict(parts):
    """(Z15)-(Z17) of the weight-slope test from parts [each 12 h mapping's _weight_slopes reading],
    each None without a mapping: at most of them the large scale's ideal map varying no more than the
    medium scale's, its weights falling faster per metre, its replay advancing fewer metres per step."""
    if not parts:
        return [None, None, None]
    n = len(parts)
    return [_most((x[LEAD_SCALE]["ideal"] <= x[MEDIUM_SCALE]["ideal"] for x in parts), n),
            _most((x[LEAD_SCALE]["fall"] > x[MEDIUM_SCALE]["fall"] for x in parts), n),
            _most((x[LEAD_SCALE]["speed"] < x[MEDIUM_SCALE]["speed"] for x in parts), n)]


def weight_slope_test(results):
    """The weight-slope test (the 12 h mappings of the curve flows and of the seed replication's
    stages, and each length's summary, 3 h too): whether the large map's sharpness on the start's side
    is in its fields, its replayed weights' fall per metre, or its replay's speed."""
    from . import fidelity_why as why
    found = _start_side_mappings(results, _weight_slopes)
    if found is None:
        return []
    mappings, twelve, three = found
    scales = [k for k in ("small", MEDIUM_SCALE, LEAD_SCALE) if mappings and k in mappings[0][4]]
    pair = (MEDIUM_SCALE, LEAD_SCALE)
    rows = [[str(seed), group, f"{by['distance']:.1f}"] +
            [f"{by[k][name]:.2f}" for name in ("stored", "ideal") for k in pair] +
            [f"{by[k]['fall']:.3f}" for k in scales] + [f"{by[k]['speed']:.2f}" for k in scales] + [str(by["points"])]
            for seed, _, _, group, by in mappings]
    z15, z16, z17 = (_verdict(v) for v in weight_slope_verdict(twelve))
    rules = (("ideal", lambda x: x[LEAD_SCALE]["ideal"] <= x[MEDIUM_SCALE]["ideal"]),
             ("fall", lambda x: x[LEAD_SCALE]["fall"] > x[MEDIUM_SCALE]["fall"]),
             ("speed", lambda x: x[LEAD_SCALE]["speed"] < x[MEDIUM_SCALE]["speed"]))
    lengths = _length_rows(((12, twelve), (3, three)),
                           _per_scale(("stored", "ideal", "fall", "speed"), pair, {"fall": 3}),
                           [rule for _, rule in rules])
    return ["#### The weight-slope test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages. Each 12 h mapping: its group (the validity test's); the distance the maps are "
            "read at (the preplay-reach test's, the medium scale's median reach); the medium and large scales' "
            "stored maps and ideal maps (each cell's weight its way-round closeness over the largest, read through "
            "the scale's own place fields) read that distance ahead along the eight headings, as the median of "
            "each profile's directional variation, normalised by its largest value, over the preplay-reach test's "
            "points where every reading of the four lies on the map; each scale's weights' fall per metre (minus "
            "the Theil-Sen slope of the logarithm of a cell's stored weight over the scale's largest against the "
            "way-round length from its place to the goal, over the cells with a field whose place lies on the "
            f"start's side and whose weight is above {why.WEIGHT_FLOOR:g} of the largest) and its replay's metres per "
            "step (the Theil-Sen slope of the same cells' way-round lengths against their arrival, the first step "
            "at which a cell's replayed rate reaches 0.5, over those the replay reaches); and how many points.\n\n",
            _table(["seed", "flows", "distance (m)"] +
                   [f"{k} {name} map variation" for name in ("stored", "ideal") for k in pair] +
                   [f"{k} weight fall (1/m)" for k in scales] + [f"{k} replay (m per step)" for k in scales] +
                   ["points"], rows), "\n",
            "Each length, over its mappings: how many; the medians over the mappings of the medium and large "
            "scales' readings; and at how many the large scale's ideal map varies no more than the medium "
            "scale's, its weights fall faster per metre, and its replay advances fewer metres per step.\n\n",
            _table(["mapping", "mappings"] +
                   [f"{k} {name}" for name in ("stored map variation", "ideal map variation", "weight fall (1/m)",
                                               "replay (m per step)") for k in pair] +
                   ["large ideal varies no more", "large weights fall faster", "large replay slower"],
                   lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the weight-slope test\"), written before the computation, "
            "at the 12 h mappings: (Z15) at most of them the large scale's ideal map varying no more than the "
            f"medium scale's: (Z15) {z15}; (Z16) at most of them the large scale's weights falling faster per metre "
            f"than the medium scale's: (Z16) {z16}; (Z17) at most of them the large scale's replay advancing fewer "
            f"metres per step than the medium scale's: (Z17) {z17}.\n\n"]


@disk_cached
def _common_ramps(path, nets_path):
    """{(variant, seed): {"top": the ramp's top, "points": how many points the maps are read at, scale:
    {"stored", "ramp": the median variation of its stored map and of its common-ramp map, read at the
    medium scale's median reach (fidelity_why.map_variation), "ratio": the first over the second}}} of a
    curve-flow stage's NEAR_FLOW_HOURS mappings, for the medium and large scales: the common-ramp map's
    weights fidelity_why.ramp_network's, both scales' top the larger of their open_top; read at the
    preplay-reach test's points (_reach_points) where every reading lies on the map."""
    from . import fidelity_why as why
    from .networks import reward_rates
    out, pair = {}, (MEDIUM_SCALE, LEAD_SCALE)
    for variant, seed, ms, scales, fused, points, decide in _stored_start_side(path, nets_path):
        world, grids = decide.world, dict(zip(fused, decide.grids))
        reach, both = _reach_points(ms, scales, fused, points, decide)
        top = max(why.open_top(ms, ms.place_rates(k), world) for k in pair)
        read = {}
        for k in pair:
            rates = ms.place_rates(k)
            ramp = reward_rates(why.ramp_network(ms, rates, scales[k], world, top).reward, rates, grids[k].epsilon,
                                grids[k].clamp)
            for name, m in (("stored", ms.reward(k)), ("ramp", ramp)):
                read[(k, name)] = why.map_variation(ms, m, both, reach[MEDIUM_SCALE], decide.pairs)
        whole = np.logical_and.reduce([np.isfinite(x) for x in read.values()])
        here = out[(variant, seed)] = {"top": top, "points": int(whole.sum())}
        for k in pair:
            m = {name: float(np.median(read[(k, name)][whole])) if whole.any() else float("nan")
                 for name in ("stored", "ramp")}
            here[k] = {**m, "ratio": m["stored"] / m["ramp"] if m["ramp"] > 0 else float("nan")}
    return out


def common_ramp_verdict(parts):
    """(Z18) and (Z19) of the common-ramp test from parts [each 12 h mapping's _common_ramps reading],
    each None without a mapping: at most of them the large scale's common-ramp map varying no more than
    the medium scale's, the medium scale's stored-over-ramp ratio below the large scale's."""
    if not parts:
        return [None, None]
    return [_most((x[LEAD_SCALE]["ramp"] <= x[MEDIUM_SCALE]["ramp"] for x in parts), len(parts)),
            _most((x[MEDIUM_SCALE]["ratio"] < x[LEAD_SCALE]["ratio"] for x in parts), len(parts))]


def common_ramp_test(results):
    """The common-ramp test (the 12 h mappings of the curve flows and of the seed replication's stages,
    and each length's summary, 3 h too): the medium and large scales' maps with both scales' weights one
    ramp along the way round, beside their stored maps."""
    found = _start_side_mappings(results, _common_ramps)
    if found is None:
        return []
    mappings, twelve, three = found
    pair, names = (MEDIUM_SCALE, LEAD_SCALE), ("stored", "ramp", "ratio")
    rows = [[str(seed), group, f"{by['top']:.1f}"] + [f"{by[k][name]:.2f}" for name in names for k in pair] +
            [str(by["points"])] for seed, _, _, group, by in mappings]
    z18, z19 = (_verdict(v) for v in common_ramp_verdict(twelve))
    lengths = _length_rows(((12, twelve), (3, three)),
                           _per_scale(names, pair) +
                           [(lambda x, n=name: x[LEAD_SCALE][n] / x[MEDIUM_SCALE][n], 2) for name in names],
                           [lambda x: x[LEAD_SCALE]["ramp"] <= x[MEDIUM_SCALE]["ramp"],
                            lambda x: x[MEDIUM_SCALE]["ratio"] < x[LEAD_SCALE]["ratio"]])
    columns = [f"{k} {what}" for what in ("stored map variation", "common-ramp map variation", "stored over ramp")
               for k in pair]
    return ["#### The common-ramp test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages. Each 12 h mapping: its group (the validity test's); the ramp's top, the largest "
            "way-round length from the map's open cells to the goal; the medium and large scales' stored maps and "
            "common-ramp maps (each cell's weight the top less the way-round length from its place, over the top, "
            "the same function of place at both scales, read through the scale's own place fields), read at the "
            "preplay-reach test's distance (the medium scale's median reach) along the eight headings, as the "
            "median of each profile's directional variation, normalised by its largest value, over the "
            "preplay-reach test's points where every reading of the four lies on the map; each scale's stored "
            "map's variation over its common-ramp map's; and how many points.\n\n",
            _table(["seed", "flows", "top (m)"] + columns + ["points"], rows), "\n",
            "Each length, over its mappings: how many; the medians over the mappings; the medians of the large "
            "scale's reading over the medium scale's, for the stored maps (the gap), the common-ramp maps (the "
            "fields' part of the gap) and the stored-over-ramp ratios (the weights' part: at each mapping the gap is "
            "the fields' part times the weights' part); and at how many the large scale's common-ramp map varies no "
            "more than the medium scale's, and the medium scale's stored map varies less relative to its "
            "common-ramp map than the large scale's.\n\n",
            _table(["mapping", "mappings"] + columns + ["large over medium: stored", "... ramp (fields)",
                                                        "... ratio (weights)", "large ramp varies no more",
                                                        "medium ratio lower"], lengths),
            "\n",
            "The predictions of docs/fidelity-why.md (\"the common-ramp test\"), written before the computation, "
            "at the 12 h mappings: (Z18) at most of them the large scale's common-ramp map varying no more than the "
            f"medium scale's: (Z18) {z18}; (Z19) at most of them the medium scale's stored map varying less, "
            f"relative to its common-ramp map, than the large scale's: (Z19) {z19}.\n\n"]


NEIGHBOUR_FACTOR = 2.0  # (Z22): the neighbour weight contrast within this factor of the arrival model's


@disk_cached
def _neighbours(path, nets_path):
    """{(variant, seed): {"distance": the medium scale's median reach (_reach_parts'), scale: {"contrast",
    "spread", "model": fidelity_why.neighbour_readings' at that distance, the arrival the stored replay's
    (replay_arrival, from the stored rates at the goal through the stored adjacency)}}} of a curve-flow
    stage's NEAR_FLOW_HOURS mappings, for the medium and large scales."""
    from . import fidelity_why as why
    from .networks import load_networks
    reach, out = _reach_parts(path, nets_path), {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p, _, _ in _near_flow_inputs(res, nets):
            steps, tau, distance = int(p["replay_steps"]), float(p["replay_tau"]), reach[(variant, seed)]["distance"]
            here = out[(variant, seed)] = {"distance": distance}
            for k in (MEDIUM_SCALE, LEAD_SCALE):
                net = scales[k]
                arrival = why.replay_arrival(net.adjacency_a, net.adjacency_b, net.activity["v"], steps)
                here[k] = dict(zip(("contrast", "spread", "model"), why.neighbour_readings(
                    ms, ms.place_rates(k), net.reward, arrival, steps, world, distance, tau)))
    return out


def _near_model(x, factor=NEIGHBOUR_FACTOR):
    """Whether at a mapping's _neighbours reading both scales' neighbour weight contrast lies within
    `factor` of the arrival model's."""
    return all(x[k]["model"] > 0 and 1 / factor <= x[k]["contrast"] / x[k]["model"] <= factor
               for k in (MEDIUM_SCALE, LEAD_SCALE))


def neighbour_verdict(parts):
    """(Z20)-(Z22) of the neighbour test from parts [each 12 h mapping's _neighbours reading], each None
    without a mapping: at most of them the medium scale's neighbour weight contrast below the large
    scale's, its arrival spread below the large scale's, and both scales' contrasts near the model's."""
    if not parts:
        return [None, None, None]
    n = len(parts)
    return [_most((x[MEDIUM_SCALE]["contrast"] < x[LEAD_SCALE]["contrast"] for x in parts), n),
            _most((x[MEDIUM_SCALE]["spread"] < x[LEAD_SCALE]["spread"] for x in parts), n),
            _most((_near_model(x) for x in parts), n)]


def neighbour_test(results):
    """The neighbour test (the 12 h mappings of the curve flows and of the seed replication's stages,
    and each length's summary, 3 h too): how much the medium and large scales' stored weights differ
    among neighbouring places on the start's side, and whether their replay's arrival accounts for it."""
    found = _start_side_mappings(results, _neighbours)
    if found is None:
        return []
    mappings, twelve, three = found
    pair, names = (MEDIUM_SCALE, LEAD_SCALE), ("contrast", "spread", "model")
    rows = [[str(seed), group, f"{by['distance']:.1f}"] + [f"{by[k][name]:.2f}" for name in names for k in pair]
            for seed, _, _, group, by in mappings]
    z20, z21, z22 = (_verdict(v) for v in neighbour_verdict(twelve))
    lengths = _length_rows(((12, twelve), (3, three)),
                           _per_scale(names, pair),
                           [lambda x: x[MEDIUM_SCALE]["contrast"] < x[LEAD_SCALE]["contrast"],
                            lambda x: x[MEDIUM_SCALE]["spread"] < x[LEAD_SCALE]["spread"], _near_model])
    columns = [f"{k} {what}" for what in ("weight contrast", "arrival spread (steps)", "arrival model's contrast")
               for k in pair]
    return ["#### The neighbour test\n\n",
            f"From the networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed replication's "
            "stages. At each of the medium and large scales, the weight-slope test's cells (a field whose place "
            "lies on the start's side, a stored weight above a thousandth of the largest), each with its "
            "neighbours: those whose places lie within the preplay-reach test's distance (the medium scale's "
            "median reach) of its place, itself included. Each 12 h mapping: its group (the validity test's), "
            "the distance, and each scale's medians over the cells with another neighbour of the neighbours' "
            "weight contrast (one less their smallest stored weight over their largest), their arrival spread "
            "(the most replay steps between two of their arrivals, the first step a cell's replayed rate reaches "
            "0.5, over those the replay reaches) and the arrival model's contrast (one less exp(-spread/6): the "
            "contrast if each cell's weight were set by its arrival alone).\n\n",
            _table(["seed", "flows", "distance (m)"] + columns, rows), "\n",
            "Each length, over its mappings: how many; the medians over the mappings; and at how many the medium "
            "scale's weight contrast and arrival spread are below the large scale's, and both scales' weight "
            f"contrasts lie within a factor {NEIGHBOUR_FACTOR:g} of their arrival model's.\n\n",
            _table(["mapping", "mappings"] + columns + ["medium contrast smaller", "medium spread smaller",
                                                        "both near the model"], lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the neighbour test\"), written before the computation, at "
            "the 12 h mappings: (Z20) at most of them the medium scale's neighbour weight contrast smaller than the "
            f"large scale's: (Z20) {z20}; (Z21) at most of them its arrival spread smaller than the large scale's: "
            f"(Z21) {z21}; (Z22) at most of them, at both scales, the neighbour weight contrast within a factor "
            f"{NEIGHBOUR_FACTOR:g} of the arrival model's: (Z22) {z22}.\n\n"]


@disk_cached
def _shuffles(path, nets_path):
    """{(variant, seed): {"points": how many points the maps are read at, scale: {"stored": the median
    variation of the map of its stored weights, "shuffled": the median over fidelity_why.SHUFFLES shuffles
    (fidelity_why.shuffled_weights, a generator seeded by the root seed) of their maps' median variation,
    "below": how many of those vary less than the stored map}}} of a curve-flow stage's NEAR_FLOW_HOURS
    mappings, for the medium and large scales: each map read through the scale's rates as the model reads
    one (networks.reward_rates) at the medium scale's median reach (fidelity_why.map_variation), at the
    preplay-reach test's points (_reach_points) where every reading lies on the map."""
    from . import fidelity_why as why
    from .networks import reward_rates
    out, pair = {}, (MEDIUM_SCALE, LEAD_SCALE)
    for variant, seed, ms, scales, fused, points, decide in _stored_start_side(path, nets_path):
        world, grids, rng = decide.world, dict(zip(fused, decide.grids)), np.random.default_rng(seed)
        reach, both = _reach_points(ms, scales, fused, points, decide)
        read = {}
        for k in pair:
            rates, w = ms.place_rates(k), np.asarray(scales[k].reward, float)
            weights = [w] + [why.shuffled_weights(ms, rates, w, world, rng) for _ in range(why.SHUFFLES)]
            read[k] = np.array([why.map_variation(ms, reward_rates(x, rates, grids[k].epsilon, grids[k].clamp), both,
                                                  reach[MEDIUM_SCALE], decide.pairs) for x in weights])
        whole = np.logical_and.reduce([np.isfinite(x).all(axis=0) for x in read.values()])
        here = out[(variant, seed)] = {"points": int(whole.sum())}
        for k in pair:
            m = np.median(read[k][:, whole], axis=1) if whole.any() else np.full(len(read[k]), np.nan)
            here[k] = {"stored": float(m[0]), "shuffled": float(np.median(m[1:])), "below": int((m[1:] < m[0]).sum())}
    return out


def shuffle_verdict(parts):
    """(Z23) and (Z24) of the shuffle test from parts [each 12 h mapping's _shuffles reading], each None
    without a mapping: at most of them the medium scale's stored map varying no more than its shuffled
    maps' median, the large scale's varying more than its shuffled maps' median."""
    if not parts:
        return [None, None]
    return [_most((x[MEDIUM_SCALE]["stored"] <= x[MEDIUM_SCALE]["shuffled"] for x in parts), len(parts)),
            _most((x[LEAD_SCALE]["stored"] > x[LEAD_SCALE]["shuffled"] for x in parts), len(parts))]


def shuffle_test(results):
    """The shuffle test (the 12 h mappings of the curve flows and of the seed replication's stages, and
    each length's summary, 3 h too): whether the medium and large scales' start-side weights carry an
    order of place that their maps read over the headings."""
    from . import fidelity_why as why
    found = _start_side_mappings(results, _shuffles)
    if found is None:
        return []
    mappings, twelve, three = found
    pair, n = (MEDIUM_SCALE, LEAD_SCALE), why.SHUFFLES
    rows = [[str(seed), group] + [f"{by[k]['stored']:.2f}" for k in pair] + [f"{by[k]['shuffled']:.2f}" for k in pair] +
            [f"{by[k]['below']} of {n}" for k in pair] + [str(by["points"])] for seed, _, _, group, by in mappings]
    z23, z24 = (_verdict(v) for v in shuffle_verdict(twelve))
    lengths = _length_rows(((12, twelve), (3, three)),
                           _per_scale(("stored", "shuffled"), pair),
                           [lambda x, k=k: x[k]["stored"] > x[k]["shuffled"] for k in pair])
    columns = [f"{k} {what}" for what in ("stored map variation", "shuffled maps' variation") for k in pair]
    return ["#### The shuffle test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages. At each of the medium and large scales, the weight-slope test's cells (a field "
            "whose place lies on the start's side, a stored weight above a thousandth of the largest) given their "
            f"own stored weights in {n} random orders (a generator seeded by the mapping's root seed), the other "
            "cells keeping theirs; each map, of the stored weights and of each shuffle, read through the scale's "
            "rates as the model reads one, at the preplay-reach test's distance (the medium scale's median reach) "
            "along the eight headings, as the median of each profile's directional variation, normalised by its "
            "largest value, over the preplay-reach test's points where every reading lies on the map. Each 12 h "
            "mapping: its group (the validity test's), each scale's stored map's variation, the median of its "
            "shuffled maps', how many of those vary less than the stored map, and how many points.\n\n",
            _table(["seed", "flows"] + columns + [f"{k} shuffles varying less" for k in pair] + ["points"], rows),
            "\n",
            "Each length, over its mappings: how many; the medians over the mappings; and at how many each scale's "
            "stored map varies more than the median of its shuffled maps.\n\n",
            _table(["mapping", "mappings"] + columns + [f"{k} stored varies more" for k in pair], lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the shuffle test\"), written before the computation, at the "
            "12 h mappings: (Z23) at most of them the medium scale's stored map varying no more than the median of "
            f"its shuffled maps: (Z23) {z23}; (Z24) at most of them the large scale's stored map varying more than "
            f"the median of its shuffled maps: (Z24) {z24}.\n\n"]


@disk_cached
def _q_shuffles(path, nets_path):
    """{(variant, seed): {"points": how many points are read, scale: {"stored": the median directional
    variation of its stored-preplay Q profiles before the mask, "shuffled": the median over
    fidelity_why.SHUFFLES shuffles (fidelity_why.shuffled_weights, a generator seeded by the root seed)
    of the same with the shuffled weights, "below": how many of those vary less than the stored}}} of a
    curve-flow stage's NEAR_FLOW_HOURS mappings, for the medium and large scales, at the variation test's
    points (_stored_start_side) where both are valid before the mask with their stored weights; each
    median over the points where the scale is valid with those weights (fidelity_why.fusion_weights)."""
    from . import fidelity_why as why
    out, pair = {}, (MEDIUM_SCALE, LEAD_SCALE)
    for variant, seed, ms, scales, fused, points, decide in _stored_start_side(path, nets_path):
        world, grids, rng = decide.world, dict(zip(fused, decide.grids)), np.random.default_rng(seed)
        cells = _both_valid_cells(points, fused, decide)
        here = out[(variant, seed)] = {"points": int(cells.size)}
        for k in pair:
            rates, w = ms.place_rates(k), np.asarray(scales[k].reward, float)
            weights = np.stack([w] + [why.shuffled_weights(ms, rates, w, world, rng) for _ in range(why.SHUFFLES)])
            m = _profile_variations(grids[k], cells, weights, decide)
            here[k] = {"stored": float(m[0]), "shuffled": float(np.median(m[1:])), "below": int((m[1:] < m[0]).sum())}
    return out


def q_shuffle_verdict(parts):
    """(Z25)-(Z27) of the Q-shuffle test from parts [each 12 h mapping's _q_shuffles reading], each None
    without a mapping: at most of them each of the medium and large scales' stored profiles varying less
    than its shuffles' median, and the medium scale's stored over shuffled below the large scale's."""
    if not parts:
        return [None, None, None]
    n = len(parts)
    return [_most((x[MEDIUM_SCALE]["stored"] < x[MEDIUM_SCALE]["shuffled"] for x in parts), n),
            _most((x[LEAD_SCALE]["stored"] < x[LEAD_SCALE]["shuffled"] for x in parts), n),
            _most((_shuffle_ratio(x, MEDIUM_SCALE) < _shuffle_ratio(x, LEAD_SCALE) for x in parts), n)]


def _shuffle_ratio(x, k):
    """A scale's stored variation over its shuffles' median, in a _q_shuffles reading `x`."""
    return x[k]["stored"] / x[k]["shuffled"] if x[k]["shuffled"] > 0 else float("nan")


def q_shuffle_test(results):
    """The Q-shuffle test (the 12 h mappings of the curve flows and of the seed replication's stages, and
    each length's summary, 3 h too): the shuffle test on the stored-preplay Q profiles the fusion reads."""
    from . import fidelity_why as why
    found = _start_side_mappings(results, _q_shuffles)
    if found is None:
        return []
    mappings, twelve, three = found
    pair, n = (MEDIUM_SCALE, LEAD_SCALE), why.SHUFFLES
    rows = [[str(seed), group] + [f"{by[k][what]:.2f}" for what in ("stored", "shuffled") for k in pair] +
            [f"{_shuffle_ratio(by, k):.2f}" for k in pair] + [f"{by[k]['below']} of {n}" for k in pair] +
            [str(by["points"])] for seed, _, _, group, by in mappings]
    z25, z26, z27 = (_verdict(v) for v in q_shuffle_verdict(twelve))
    lengths = _length_rows(((12, twelve), (3, three)),
                           _per_scale(("stored", "shuffled"), pair) +
                           [(lambda x, k=k: _shuffle_ratio(x, k), 2) for k in pair],
                           [lambda x, k=k: x[k]["stored"] < x[k]["shuffled"] for k in pair] +
                           [lambda x: _shuffle_ratio(x, MEDIUM_SCALE) < _shuffle_ratio(x, LEAD_SCALE)])
    columns = ([f"{k} {what}" for what in ("stored variation", "shuffled variation") for k in pair] +
               [f"{k} stored over shuffled" for k in pair])
    return ["#### The Q-shuffle test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages: the shuffle test's shuffles of the medium and large scales' start-side weights "
            f"({n} random orders of the weight-slope test's cells' stored weights, a generator seeded by the "
            "mapping's root seed), read as the fusion reads them: each scale's stored-preplay Q profiles before "
            "the obstacle mask at the variation test's points on the start's side where both scales are valid "
            "before it with their stored weights, as the median directional variation over the points where the "
            "scale is valid with each set of weights. Each 12 h mapping: its group (the validity test's), each "
            "scale's stored variation, its shuffles' median, the first over the second, how many shuffles vary "
            "less than the stored weights, and how many points.\n\n",
            _table(["seed", "flows"] + columns + [f"{k} shuffles varying less" for k in pair] + ["points"], rows),
            "\n",
            "Each length, over its mappings: how many; the medians over the mappings; at how many each scale's "
            "stored profiles vary less than its shuffles' median; and at how many the medium scale's stored over "
            "shuffled is below the large scale's.\n\n",
            _table(["mapping", "mappings"] + columns + [f"{k} stored varies less" for k in pair] +
                   ["medium ratio lower"], lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the Q-shuffle test\"), written before the computation, at "
            "the 12 h mappings: (Z25) at most of them the medium scale's stored profiles varying less than its "
            f"shuffles' median: (Z25) {z25}; (Z26) at most of them the large scale's the same: (Z26) {z26}; (Z27) at "
            "most of them the medium scale's stored over shuffled below the large scale's: "
            f"(Z27) {z27}.\n\n"]


@disk_cached
def _value_swaps(path, nets_path):
    """{(variant, seed): {"points": how many points are read, scale: {"own": the median directional
    variation of its stored-preplay Q profiles before the mask with its stored weights, "swapped": the
    same with the other scale's start-side values in its own order (fidelity_why.valued_weights)}}} of a
    curve-flow stage's NEAR_FLOW_HOURS mappings, for the medium and large scales, at the Q-shuffle test's
    points; each median over the points where the scale is valid with those weights."""
    from . import fidelity_why as why
    out, pair = {}, (MEDIUM_SCALE, LEAD_SCALE)
    for variant, seed, ms, scales, fused, points, decide in _stored_start_side(path, nets_path):
        world, grids = decide.world, dict(zip(fused, decide.grids))
        cells = _both_valid_cells(points, fused, decide)
        w = {k: np.asarray(scales[k].reward, float) for k in pair}
        values = {k: why.start_side_values(ms, ms.place_rates(k), w[k], world) for k in pair}
        here = out[(variant, seed)] = {"points": int(cells.size)}
        for k, other in ((MEDIUM_SCALE, LEAD_SCALE), (LEAD_SCALE, MEDIUM_SCALE)):
            weights = np.stack([w[k], why.valued_weights(ms, ms.place_rates(k), w[k], world, values[other])])
            own, swapped = _profile_variations(grids[k], cells, weights, decide)
            here[k] = {"own": float(own), "swapped": float(swapped)}
    return out


def value_swap_verdict(parts):
    """(Z28) and (Z29) of the value-swap test from parts [each 12 h mapping's _value_swaps reading], each
    None without a mapping: at most of them the medium scale's profiles varying more with the large
    scale's values, the large scale's varying less with the medium scale's."""
    if not parts:
        return [None, None]
    return [_most((x[MEDIUM_SCALE]["swapped"] > x[MEDIUM_SCALE]["own"] for x in parts), len(parts)),
            _most((x[LEAD_SCALE]["swapped"] < x[LEAD_SCALE]["own"] for x in parts), len(parts))]


def value_swap_test(results):
    """The value-swap test (the 12 h mappings of the curve flows and of the seed replication's stages, and
    each length's summary, 3 h too): each of the medium and large scales' Q profiles on the start's side
    with the other scale's start-side weight values in its own order."""
    found = _start_side_mappings(results, _value_swaps)
    if found is None:
        return []
    mappings, twelve, three = found
    pair = (MEDIUM_SCALE, LEAD_SCALE)
    rows = [[str(seed), group] + [f"{by[k][what]:.2f}" for k in pair for what in ("own", "swapped")] +
            [str(by["points"])] for seed, _, _, group, by in mappings]
    z28, z29 = (_verdict(v) for v in value_swap_verdict(twelve))
    lengths = _length_rows(((12, twelve), (3, three)),
                           [(lambda x, k=k, w=what: x[k][w], 2) for k in pair for what in ("own", "swapped")],
                           [lambda x: x[MEDIUM_SCALE]["swapped"] > x[MEDIUM_SCALE]["own"],
                            lambda x: x[LEAD_SCALE]["swapped"] < x[LEAD_SCALE]["own"]])
    columns = [f"{MEDIUM_SCALE} with its own values", f"{MEDIUM_SCALE} with the {LEAD_SCALE} values",
               f"{LEAD_SCALE} with its own values", f"{LEAD_SCALE} with the {MEDIUM_SCALE} values"]
    return ["#### The value-swap test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages. At each of the medium and large scales, the weight-slope test's cells (a field "
            "whose place lies on the start's side, a stored weight above a thousandth of the largest) keep the "
            "order of their stored weights and take the other scale's values: its start-side weights over its "
            "largest, at the same ranks by quantile, times this scale's largest; the other cells keep theirs. Each "
            "scale's stored-preplay Q profiles before the obstacle mask are read at the Q-shuffle test's points "
            "(the variation test's, where both scales are valid before it with their stored weights), as the "
            "median directional variation over the points where the scale is valid with the weights read. Each "
            "12 h mapping: its group (the validity test's), each scale's median variation with its own values and "
            "with the other's, and how many points.\n\n",
            _table(["seed", "flows"] + columns + ["points"], rows), "\n",
            "Each length, over its mappings: how many; the medians over the mappings; and at how many the medium "
            "scale's profiles vary more with the large scale's values, and the large scale's less with the medium "
            "scale's.\n\n",
            _table(["mapping", "mappings"] + columns + ["medium varies more with the large values",
                                                        "large varies less with the medium values"], lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the value-swap test\"), written before the computation, at "
            "the 12 h mappings: (Z28) at most of them the medium scale's profiles varying more with the large "
            f"scale's values than with its own: (Z28) {z28}; (Z29) at most of them the large scale's varying less "
            f"with the medium scale's values than with its own: (Z29) {z29}.\n\n"]


def _turnover_cells(points, fused, decide):
    """The turnover test's map cells at one mapping's start-side `points` (_stored_start_side's): (the Q-shuffle
    test's cells, _both_valid_cells; which of them both the medium and large scales predict some activity at
    every heading and vary at; {scale: fidelity_why.turnover_parts at the Q-shuffle test's cells}; {scale: its
    PreplayGrid})."""
    from . import fidelity_why as why
    grids, pair = dict(zip(fused, decide.grids)), (MEDIUM_SCALE, LEAD_SCALE)
    cells = _both_valid_cells(points, fused, decide)
    parts = {k: why.turnover_parts(grids[k].net, grids[k].v[:, cells], grids[k].epsilon, grids[k].clamp,
                                   decide.pairs) for k in pair}
    keep = np.logical_and.reduce([x for k in pair for x in (parts[k][0], parts[k][1] > 0)])
    return cells, keep, parts, grids


def _geometric_mean(x):
    """The geometric mean of positive values x, NaN without any."""
    x = np.asarray(x, float)
    return float(np.exp(np.log(x).mean())) if x.size else float("nan")


@disk_cached
def _turnovers(path, nets_path):
    """{(variant, seed): {"points": how many points are read, "of": how many the Q-shuffle test reads, scale:
    {"turnover", "gap", "variation": the geometric means over the points of its stored-preplay profiles'
    turnover, gap (variation over turnover) and directional variation before the mask (fidelity_why.
    turnover_parts'), "breadth": the median of its predictions' breadths}}} of a curve-flow stage's
    NEAR_FLOW_HOURS mappings, for the medium and large scales, at _turnover_cells' points."""
    from . import fidelity_why as why
    out = {}
    for variant, seed, _, _, fused, points, decide in _stored_start_side(path, nets_path):
        cells, keep, parts, _ = _turnover_cells(points, fused, decide)
        here = out[(variant, seed)] = {"points": int(keep.sum()), "of": int(cells.size)}
        for k in (MEDIUM_SCALE, LEAD_SCALE):
            _, variation, turnover, breadth = (x[keep] for x in parts[k])
            here[k] = {"turnover": _geometric_mean(turnover), "gap": _geometric_mean(variation / turnover),
                       "variation": _geometric_mean(variation), "breadth": why.finite_median(breadth)}
    return out


def _large_over_medium(x, name):
    """The large scale's over the medium scale's `name` in a start-side reading `x` ({scale: {name: value}})."""
    return x[LEAD_SCALE][name] / x[MEDIUM_SCALE][name]


def _large_above(name):
    """A start-side test's rule on one mapping's reading: the large scale's `name` above the medium scale's."""
    return lambda x: x[LEAD_SCALE][name] > x[MEDIUM_SCALE][name]


def _large_below(name):
    """A start-side test's rule: the large scale's `name` below the medium scale's."""
    return lambda x: x[LEAD_SCALE][name] < x[MEDIUM_SCALE][name]


def _ratio_above(name, other):
    """A start-side test's rule: the large-over-medium ratio of `name` above that of `other`."""
    return lambda x: _large_over_medium(x, name) > _large_over_medium(x, other)


def _rules_verdict(rules, parts):
    """At most of parts [each 12 h mapping's reading] each of `rules` [rule(reading)] holding, None each
    without a mapping."""
    return [_most((rule(x) for x in parts), len(parts)) if parts else None for rule in rules]


# The turnover test's (Z30)-(Z33): the large scale's turnover and gap larger than the medium scale's, its
# breadth smaller, and the turnover's ratio (large over medium) larger than the gap's.
TURNOVER_RULES = (_large_above("turnover"), _large_above("gap"), _large_below("breadth"),
                  _ratio_above("turnover", "gap"))


def turnover_verdict(parts):
    """(Z30)-(Z33) of the turnover test from parts [each 12 h mapping's _turnovers reading] (TURNOVER_RULES)."""
    return _rules_verdict(TURNOVER_RULES, parts)


def turnover_test(results):
    """The turnover test (the 12 h mappings of the curve flows and of the seed replication's stages, and each
    length's summary, 3 h too): each of the medium and large scales' start-side variation as its
    predictions' turnover over the headings times the gap between the weights they gain and lose."""
    found = _start_side_mappings(results, _turnovers)
    if found is None:
        return []
    mappings, twelve, three = found
    pair, ratios = (MEDIUM_SCALE, LEAD_SCALE), ("variation", "turnover", "gap")
    rows = [[str(seed), group] + [f"{by[k][name]:.2f}" for name in ("turnover", "gap") for k in pair] +
            [f"{_large_over_medium(by, name):.2f}" for name in ratios] + [f"{by[k]['breadth']:.1f}" for k in pair] +
            [f"{by['points']} of {by['of']}"] for seed, _, _, group, by in mappings]
    z30, z31, z32, z33 = (_verdict(v) for v in turnover_verdict(twelve))
    lengths = _length_rows(((12, twelve), (3, three)),
                           _per_scale(("turnover", "gap"), pair) +
                           [(lambda x, n=name: _large_over_medium(x, n), 2) for name in ratios] +
                           _per_scale(("breadth",), pair, {"breadth": 1}), TURNOVER_RULES)
    columns = ([f"{k} {name}" for name in ("turnover", "gap") for k in pair] +
               [f"{name} ratio" for name in ratios] + [f"{k} breadth" for k in pair])
    return ["#### The turnover test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages. Each of the medium and large scales' stored-preplay Q profiles before the "
            "obstacle mask, at the Q-shuffle test's points (the variation test's, where both scales are valid "
            "before it with their stored weights), over those where both scales predict some activity at every "
            "heading and both profiles vary. A profile's directional variation is its turnover (over the "
            "fusion's seven pairs of neighbouring headings, the share of the normalised prediction that moves "
            "from one to the other, half their summed absolute difference) times its gap (the variation over "
            "the turnover: the turnover-weighted mean difference between the mean weight of the activity gained "
            "and of the activity lost, over the profile's peak). Each 12 h mapping: its group (the validity "
            "test's), each scale's turnover and gap (geometric means over the points), the large scale's over "
            "the medium scale's variation, turnover and gap (the first the product of the other two), each "
            "scale's breadth (the median over the points and headings of a prediction's effective number of "
            "cells, one over the sum of its normalised rates' squares), and how many of the Q-shuffle test's "
            "points are read.\n\n",
            _table(["seed", "flows"] + columns + ["points"], rows), "\n",
            "Each length, over its mappings: how many; the medians over the mappings; and at how many the large "
            "scale's turnover and gap are the larger, its breadth the smaller, and the turnover's ratio larger "
            "than the gap's.\n\n",
            _table(["mapping", "mappings"] + columns + ["large turnover larger", "large gap larger",
                                                        "large breadth smaller", "turnover ratio larger"], lengths),
            "\n",
            "The predictions of docs/fidelity-why.md (\"the turnover test\"), written before the computation, at "
            "the 12 h mappings: (Z30) at most of them the large scale's turnover larger than the medium scale's: "
            f"(Z30) {z30}; (Z31) at most of them its gap larger: (Z31) {z31}; (Z32) at most of them its breadth "
            f"smaller: (Z32) {z32}; (Z33) at most of them the turnover's ratio (large over medium) larger than the "
            f"gap's: (Z33) {z33}.\n\n"]


BREADTHS = ("activity", "drive", "prediction")  # the breadth test's breadths, each scale's


@disk_cached
def _breadths(path, nets_path):
    """{(variant, seed): {"points": how many points are read, "unsubtracted points": how many of them both
    scales vary at without the subtraction, scale: {"activity", "drive", "kept": the medians over the
    points of fidelity_why.breadth_parts' current activity's breadth and its drive breadths' and kept
    shares' medians over the headings, "prediction": of the turnover test's prediction breadth,
    "variation", "unsubtracted": the geometric means of the directional variation with the subtraction
    (turnover_parts') and without it (breadth_parts'), the latter over the points both scales vary at
    without it}}} of a curve-flow stage's NEAR_FLOW_HOURS mappings, for the medium and large scales, at
    _turnover_cells' points."""
    from . import fidelity_why as why
    out, pair = {}, (MEDIUM_SCALE, LEAD_SCALE)
    for variant, seed, _, _, fused, points, decide in _stored_start_side(path, nets_path):
        cells, keep, parts, grids = _turnover_cells(points, fused, decide)
        at = cells[keep]
        wide = {k: why.breadth_parts(grids[k].net, grids[k].v[:, at], grids[k].epsilon, grids[k].clamp,
                                     decide.pairs) for k in pair}
        varies = np.logical_and.reduce([wide[k][3] > 0 for k in pair])
        here = out[(variant, seed)] = {"points": int(at.size), "unsubtracted points": int(varies.sum())}
        for k in pair:
            activity, drive, kept, unsubtracted = wide[k]
            here[k] = {"activity": why.finite_median(activity), "drive": why.finite_median(np.median(drive, axis=0)),
                       "prediction": why.finite_median(parts[k][3][keep]),
                       "kept": why.finite_median(np.median(kept, axis=0)),
                       "variation": _geometric_mean(parts[k][1][keep]),
                       "unsubtracted": _geometric_mean(unsubtracted[varies])}
    return out


# The breadth test's (Z34)-(Z37): the large scale's current activity's breadth within a factor of 2 of the
# medium scale's, its drive breadth's ratio to the medium scale's above its prediction breadth's, its kept
# share the smaller, and its variation without the subtraction no larger than the medium scale's.
BREADTH_RULES = (lambda x: 0.5 <= _large_over_medium(x, "activity") <= 2.0, _ratio_above("drive", "prediction"),
                 _large_below("kept"), lambda x: _large_over_medium(x, "unsubtracted") <= 1.0)


def breadth_verdict(parts):
    """(Z34)-(Z37) of the breadth test from parts [each 12 h mapping's _breadths reading] (BREADTH_RULES)."""
    return _rules_verdict(BREADTH_RULES, parts)


def breadth_test(results):
    """The breadth test (the 12 h mappings of the curve flows and of the seed replication's stages, and each
    length's summary, 3 h too): each of the medium and large scales' current activity, drive and prediction
    breadths on the start's side, the drive the subtraction keeps, and the variation without it."""
    found = _start_side_mappings(results, _breadths)
    if found is None:
        return []
    mappings, twelve, three = found
    pair = (MEDIUM_SCALE, LEAD_SCALE)
    ratio = _large_over_medium
    rows = [[str(seed), group] + [f"{by[k][name]:.1f}" for name in BREADTHS for k in pair] +
            [f"{by[k]['kept']:.2f}" for k in pair] + [f"{ratio(by, n):.2f}" for n in ("variation", "unsubtracted")] +
            [f"{by['points']}", f"{by['unsubtracted points']}"] for seed, _, _, group, by in mappings]
    z34, z35, z36, z37 = (_verdict(v) for v in breadth_verdict(twelve))
    lengths = _length_rows(((12, twelve), (3, three)),
                           _per_scale(BREADTHS, pair, {name: 1 for name in BREADTHS}) + _per_scale(("kept",), pair) +
                           [(lambda x, n=n: ratio(x, n), 2) for n in ("variation", "unsubtracted")], BREADTH_RULES)
    columns = ([f"{k} {name} breadth" for name in BREADTHS for k in pair] + [f"{k} kept share" for k in pair] +
               ["variation ratio", "ratio without the subtraction"])
    return ["#### The breadth test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages, at the turnover test's points. A prediction is tanh(max(0, W_k v - v)): the "
            "adjacency's drive from the current activity v, less v. For each of the medium and large scales, as "
            "medians over the points: the breadth (the effective number of cells, the square of the rates' sum "
            "over the sum of their squares) of the current activity, of the drive max(0, W_k v) and of the "
            "prediction (the turnover test's), the last two each a median over the headings; and the kept share, "
            "the drive left after the subtraction, sum max(0, W_k v - v) over sum max(0, W_k v), a median over "
            "the headings. Then the large scale's over the medium scale's variation (geometric means over the "
            "points, the turnover test's ratio), and the same with each prediction tanh(max(0, W_k v)), the "
            "drive without the subtraction (an analysis's counterfactual: the subtraction is the paper's model), "
            "over the points where both scales vary without it. Each 12 h mapping: its group (the validity "
            "test's), these, and how many points each ratio is read at.\n\n",
            _table(["seed", "flows"] + columns + ["points", "points without the subtraction"], rows), "\n",
            "Each length, over its mappings: how many; the medians over the mappings; and at how many the large "
            "scale's current activity's breadth is within a factor of 2 of the medium scale's, its drive "
            "breadth's ratio to the medium scale's above its prediction breadth's, its kept share the smaller, "
            "and its variation without the subtraction no larger than the medium scale's.\n\n",
            _table(["mapping", "mappings"] + columns +
                   ["activity within 2x", "drive ratio above prediction ratio", "large kept share smaller",
                    "large no more varied unsubtracted"], lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the breadth test\"), written before the computation, at "
            "the 12 h mappings: (Z34) at most of them the large scale's current activity's breadth within a factor "
            f"of 2 of the medium scale's: (Z34) {z34}; (Z35) at most of them its drive breadth over the medium "
            f"scale's larger than its prediction breadth over the medium scale's: (Z35) {z35}; (Z36) at most of "
            f"them its kept share the smaller: (Z36) {z36}; (Z37) at most of them, without the subtraction, its "
            f"variation no larger than the medium scale's: (Z37) {z37}.\n\n"]


@disk_cached
def _activities(path, nets_path):
    """{(variant, seed): {"points": how many points are read, scale: {"cells": how many place cells it has,
    "count", "evenness": the medians over the points of fidelity_why.activity_parts' active count and
    evenness, "coverage" and "area": its coverage and median field area}}} of a curve-flow stage's
    NEAR_FLOW_HOURS mappings, for the medium and large scales, at _turnover_cells' points."""
    from . import fidelity_why as why
    out = {}
    for variant, seed, ms, _, fused, points, decide in _stored_start_side(path, nets_path):
        cells, keep, _, _ = _turnover_cells(points, fused, decide)
        here = out[(variant, seed)] = {"points": int(keep.sum())}
        for k in (MEDIUM_SCALE, LEAD_SCALE):
            rates = ms.place_rates(k)
            count, evenness, coverage, area = why.activity_parts(rates, cells[keep])
            here[k] = {"cells": len(rates), "count": why.finite_median(count), "evenness": why.finite_median(evenness),
                       "coverage": coverage, "area": area}
    return out


# The activity test's (Z38)-(Z41): the large scale's active count and coverage smaller than the medium
# scale's, its median field area larger, and its evenness at least two thirds of the medium scale's.
ACTIVITY_RULES = (_large_below("count"), _large_below("coverage"), _large_above("area"),
                  lambda x: x[LEAD_SCALE]["evenness"] >= 2 / 3 * x[MEDIUM_SCALE]["evenness"])


def activity_verdict(parts):
    """(Z38)-(Z41) of the activity test from parts [each 12 h mapping's _activities reading] (ACTIVITY_RULES)."""
    return _rules_verdict(ACTIVITY_RULES, parts)


def activity_test(results):
    """The activity test (the 12 h mappings of the curve flows and of the seed replication's stages, and each
    length's summary, 3 h too): each of the medium and large scales' active count and evenness at the start
    side's points, its coverage of the arena and its median field area."""
    found = _start_side_mappings(results, _activities)
    if found is None:
        return []
    mappings, twelve, three = found
    pair, names = (MEDIUM_SCALE, LEAD_SCALE), ("count", "evenness", "coverage", "area")
    digits = {"count": 1, "evenness": 2, "coverage": 1, "area": 1}
    rows = [[str(seed), group] + [f"{by[k]['cells']}" for k in pair] +
            [f"{by[k][name]:.{digits[name]}f}" for name in names for k in pair] + [str(by["points"])]
            for seed, _, _, group, by in mappings]
    z38, z39, z40, z41 = (_verdict(v) for v in activity_verdict(twelve))
    lengths = _length_rows(((12, twelve), (3, three)), _per_scale(names, pair, digits), ACTIVITY_RULES)
    labels = {"count": "active count", "evenness": "evenness", "coverage": "coverage", "area": "field area (m2)"}
    columns = [f"{k} {labels[name]}" for name in names for k in pair]
    return ["#### The activity test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages. For each of the medium and large scales, from its settled rates over the map: "
            "at the turnover test's points, the active count (how many cells' rates are above 0 at a point) and "
            "the evenness (the breadth test's activity breadth over the active count), each the median over the "
            "points; over the arena, the coverage (how many cells are active at an open map cell on average: "
            "their active areas summed over the open area) and the median half-maximum field area over the "
            "cells with a field (the edge-length test's). Each 12 h mapping: its group (the validity test's), "
            "how many place cells each scale has, these, and how many points.\n\n",
            _table(["seed", "flows"] + [f"{k} cells" for k in pair] + columns + ["points"], rows), "\n",
            "Each length, over its mappings: how many; the medians over the mappings; and at how many the large "
            "scale's active count and coverage are the smaller, its field area the larger, and its evenness at "
            "least two thirds of the medium scale's.\n\n",
            _table(["mapping", "mappings"] + columns +
                   ["large count smaller", "large coverage smaller", "large area larger", "large evenness within"],
                   lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the activity test\"), written before the computation, at "
            "the 12 h mappings: (Z38) at most of them the large scale's active count smaller than the medium "
            f"scale's: (Z38) {z38}; (Z39) at most of them its coverage smaller: (Z39) {z39}; (Z40) at most of them "
            f"its median half-maximum field area larger: (Z40) {z40}; (Z41) at most of them its evenness at least "
            f"two thirds of the medium scale's: (Z41) {z41}.\n\n"]


MEDIUM_CELLS_STAGE = "history_medium_cells"  # the cell-count test: its stage


def _by_hours_and_seed(files, read):
    """{(hours, seed): read(path, nets)'s reading of that mapping} over (file, networks) `files`."""
    hours = curve_hours()
    return {(hours[variant], seed): x for path, nets in files for (variant, seed), x in read(path, nets).items()}


def _cell_count_readings(files):
    """{(hours, seed): the cell-count test's reading of that mapping among (file, networks) `files`: {"coverage":
    {scale: its coverage (_activities')}, "unmasked": {scale: its median variation before the mask
    (_variation_parts')}, "breadth" and "gap": {scale: its prediction breadth and gap (_turnovers')}, "ratio": the
    large-over-medium variation ratio (_turnovers'), "dominant": the large scale's share of the start side's
    points it leads under (m)}}."""
    acts, parts, turns = (_by_hours_and_seed(files, read) for read in (_activities, _variation_parts, _turnovers))
    pair = (MEDIUM_SCALE, LEAD_SCALE)
    return {key: {"coverage": {k: acts[key][k]["coverage"] for k in pair},
                  **{name: {k: turns[key][k][name] for k in pair} for name in ("breadth", "gap")},
                  "unmasked": {k: parts[key][k]["unmasked"] for k in pair},
                  "ratio": _large_over_medium(turns[key], "variation"),
                  "dominant": parts[key]["dominant (m)"][LEAD_SCALE]} for key in acts}


def cell_count_verdict(fewer, stored):
    """(Z42)-(Z45) of the cell-count test from fewer and stored {seed: _cell_count_readings' reading} of the 12 h
    mappings with 500 and with 1000 medium cells, each None without a mapping with 500: at most of them the
    medium coverage at most two thirds of the same seed's with 1000 (over the seeds with both), the large
    scale's variation before the mask the larger, the median variation ratio below the median with 1000, and
    the large scale leading at least LARGE_DOMINANT_AT_LEAST of the points under (m)."""
    if not fewer:
        return [None] * 4
    n, both = len(fewer), [seed for seed in fewer if seed in stored]
    cover = lambda x: x["coverage"][MEDIUM_SCALE]  # noqa: E731
    return [_most((cover(fewer[s]) <= 2 / 3 * cover(stored[s]) for s in both), len(both)) if both else None,
            _most((x["unmasked"][LEAD_SCALE] > x["unmasked"][MEDIUM_SCALE] for x in fewer.values()), n),
            bool(np.nanmedian([x["ratio"] for x in fewer.values()]) <
                 np.nanmedian([x["ratio"] for x in stored.values()])) if stored else None,
            _most((x["dominant"] >= LARGE_DOMINANT_AT_LEAST for x in fewer.values()), n)]


def cell_count_test(results):
    """The cell-count test (the cell-count stage's 3 h and 12 h mappings with 500 medium place cells, beside the
    curve flows' and the seed replication's with 1000): the medium and large scales' coverage, variation before
    the mask and variation ratio on Env 4's start side, and the large scale's lead there under (m)."""
    files = _map_reading_files(results, MEDIUM_CELLS_STAGE)
    stored_files = _curve_flow_stage_files(results)
    if files is None or not stored_files:
        return []
    fewer, stored = _cell_count_readings([files]), _cell_count_readings(stored_files)
    pair = (MEDIUM_SCALE, LEAD_SCALE)

    def cells(x):
        return ([f"{x['coverage'][k]:.1f}" for k in pair] + [f"{x[n][k]:.{d}f}" for n, d in (("breadth", 1), ("gap", 2))
                                                               for k in pair] +
                [f"{x['unmasked'][k]:.2f}" for k in pair] + [f"{x['ratio']:.2f}", f"{x['dominant']:.2f}"])
    rows = [[str(seed), f"{stored[(h, seed)]['coverage'][MEDIUM_SCALE]:.1f}" if (h, seed) in stored else "-"] +
            cells(x) for (h, seed), x in sorted(fewer.items()) if h == 12]
    at = lambda got, h: {seed: x for (hh, seed), x in got.items() if hh == h}  # noqa: E731
    z42, z43, z44, z45 = (_verdict(v) for v in cell_count_verdict(at(fewer, 12), at(stored, 12)))
    medians = lambda by, read: f"{np.nanmedian([read(x) for x in by]):.2f}"  # noqa: E731
    lengths = []
    for h in (12, 3):
        for cells_, got in (("500", at(fewer, h)), ("1000", at(stored, h))):
            by = list(got.values())
            if by:
                lengths.append([f"{h:g} h", cells_, str(len(by))] +
                               [medians(by, lambda x, k=k: x["coverage"][k]) for k in pair] +
                               [medians(by, lambda x, k=k, n=n: x[n][k]) for n in ("breadth", "gap") for k in pair] +
                               [medians(by, lambda x, k=k: x["unmasked"][k]) for k in pair] +
                               [medians(by, lambda x: x["ratio"]), medians(by, lambda x: x["dominant"]),
                                f"{sum(x['unmasked'][LEAD_SCALE] > x['unmasked'][MEDIUM_SCALE] for x in by)} of "
                                f"{len(by)}",
                                f"{sum(x['dominant'] >= LARGE_DOMINANT_AT_LEAST for x in by)} of {len(by)}"])
    columns = ([f"{k} coverage" for k in pair] + [f"{k} {n}" for n in ("prediction breadth", "gap") for k in pair] +
               [f"{k} variation before the mask" for k in pair] +
               ["variation ratio", f"{LEAD_SCALE} share led under (m)"])
    return ["#### The cell-count test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {MEDIUM_CELLS_STAGE}` (the last commit's "
            "profile with the paper's table's 500 medium place cells in place of the code's 1000, mapped 3 h and "
            "12 h per phase, the curve flows' trial 0), beside those of the curve flows' and the seed replication's "
            "stages (1000 medium cells) at the same root seeds. Read as the variation, turnover and activity tests "
            "read the stored networks: each scale's coverage (the activity test's), its median variation before "
            "the obstacle mask over the start-side points where the medium and large scales are both valid before "
            "it (the variation test's), the large-over-medium variation ratio (the turnover test's, at its "
            "points), and the share of the start side's points the large scale leads with the fusion's weights "
            "read before the mask ((m), the variation test's); and, shown, not tested, each scale's prediction "
            "breadth and gap (the turnover test's). Each 12 h mapping with 500 medium cells: the same seed's "
            "medium coverage with 1000, and these.\n\n",
            _table(["seed", f"{MEDIUM_SCALE} coverage with 1000"] + columns, rows), "\n",
            "Each length and medium cell count, over its mappings: how many; the medians over the mappings; and "
            f"at how many the {LEAD_SCALE} scale's variation before the mask is the larger, and it leads at least "
            f"{LARGE_DOMINANT_AT_LEAST:.0%} of the start side's points under (m).\n\n",
            _table(["mapping", f"{MEDIUM_SCALE} cells", "mappings"] + columns +
                   [f"{LEAD_SCALE} varies more", f"{LEAD_SCALE} leads under (m)"], lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the cell-count test\"), written before the run, at the 12 h "
            "mappings: (Z42) at most of them the medium scale's coverage with 500 cells at most two thirds of the "
            f"same seed's with 1000: (Z42) {z42}; (Z43) at most of them the large scale's variation before the mask "
            f"still larger than the medium scale's: (Z43) {z43}; (Z44) the median variation ratio smaller than the "
            f"median with 1000 medium cells: (Z44) {z44}; (Z45) at most of them the large scale still leading at "
            f"least {LARGE_DOMINANT_AT_LEAST:.0%} of the start side's points under (m): (Z45) {z45}.\n\n"]


FOOTPRINT_PARTS = ("shift", "slope")  # the footprint test's parts of the gap, each scale's


@disk_cached
def _footprints(path, nets_path):
    """{(variant, seed): {"points": how many points are read, scale: {"gap", "shift", "slope": the geometric means
    over the points of its stored-preplay profiles' gap (_turnovers'), its shift (fidelity_why.footprint_parts',
    m) and the gap over the shift (per m)}}} of a curve-flow stage's NEAR_FLOW_HOURS mappings, for the medium
    and large scales, at _turnover_cells' points where both scales' predictions move some distance: the stored
    weights' _footprint_slopes."""
    pair = (MEDIUM_SCALE, LEAD_SCALE)
    return {key: {"points": x["points"], **{k: {"gap": x[k]["stored gap"], "shift": x[k]["shift"],
                                                "slope": x[k]["stored"]} for k in pair}}
            for key, x in _footprint_slopes(path, nets_path, {"stored": _stored_weights}).items()}


# The footprint test's (Z46)-(Z48): the large scale's shift longer and its slope steeper than the medium
# scale's, and the shift's ratio (large over medium) larger than the slope's.
FOOTPRINT_RULES = (_large_above("shift"), _large_above("slope"), _ratio_above("shift", "slope"))


def footprint_verdict(parts):
    """(Z46)-(Z48) of the footprint test from parts [each 12 h mapping's _footprints reading] (FOOTPRINT_RULES)."""
    return _rules_verdict(FOOTPRINT_RULES, parts)


def footprint_test(results):
    """The footprint test (the 12 h mappings of the curve flows and of the seed replication's stages, each length's
    summary, 3 h too, and the cell-count test's mappings' summary): each of the medium and large scales' gap on
    the start's side as the distance its predictions move their activity times the weights' change per metre."""
    found = _start_side_mappings(results, _footprints)
    if found is None:
        return []
    mappings, twelve, three = found
    pair, ratios = (MEDIUM_SCALE, LEAD_SCALE), ("gap",) + FOOTPRINT_PARTS
    digits = {"shift": 2, "slope": 3}
    rows = [[str(seed), group] + [f"{by[k][name]:.{digits[name]}f}" for name in FOOTPRINT_PARTS for k in pair] +
            [f"{_large_over_medium(by, name):.2f}" for name in ratios] + [str(by["points"])]
            for seed, _, _, group, by in mappings]
    z46, z47, z48 = (_verdict(v) for v in footprint_verdict(twelve))
    groups = [(12, twelve), (3, three)]
    fewer = _map_reading_files(results, MEDIUM_CELLS_STAGE)
    if fewer is not None:
        by = _by_hours_and_seed([fewer], _footprints)
        groups += [(f"{h} h, 500 medium cells", [x for (hh, _), x in sorted(by.items()) if hh == h]) for h in (12, 3)]
    lengths = _length_rows(groups,
                           _per_scale(FOOTPRINT_PARTS, pair, digits) +
                           [(lambda x, n=name: _large_over_medium(x, n), 2) for name in ratios], FOOTPRINT_RULES)
    columns = ([f"{k} {name}" for name in ("shift (m)", "slope (per m)") for k in pair] +
               [f"{name} ratio" for name in ratios])
    return ["#### The footprint test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages, at the turnover test's points where both scales' predictions move some distance. "
            "For each of the medium and large scales and each of the fusion's pairs of neighbouring headings, the "
            "distance between the centres of the normalised prediction's gain and of its loss from one heading to "
            "the next (each cell at its place, its map cell of largest rate); a point's shift is the "
            "turnover-weighted mean over the pairs, and its slope the turnover test's gap over the shift. Each 12 h "
            "mapping: its group (the validity test's), each scale's shift and slope (geometric means over the "
            "points), the large scale's over the medium scale's gap, shift and slope (the first the product of "
            "the other two), and how many points.\n\n",
            _table(["seed", "flows"] + columns + ["points"], rows), "\n",
            "Each length, over its mappings, and the same for the cell-count test's mappings with 500 medium cells "
            f"(`scripts/fidelity --stage {MEDIUM_CELLS_STAGE}`), shown: how many; the medians over the mappings; "
            "and at how many the large scale's shift is the longer, its slope the steeper, and the shift's ratio "
            "larger than the slope's.\n\n",
            _table(["mapping", "mappings"] + columns +
                   ["large shift longer", "large slope steeper", "shift ratio larger"], lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the footprint test\"), written before the computation, at "
            "the 12 h mappings with 1000 medium cells: (Z46) at most of them the large scale's shift longer than the "
            f"medium scale's: (Z46) {z46}; (Z47) at most of them its slope steeper: (Z47) {z47}; (Z48) at most of "
            f"them the shift's ratio (large over medium) larger than the slope's: (Z48) {z48}.\n\n"]


def _footprint_slopes(path, nets_path, weights):
    """{(variant, seed): {"points": how many points are read, "of": how many the turnover test reads, scale:
    {"shift": the geometric mean over the points of its shift (fidelity_why.footprint_parts', m), name and
    f"{name} gap": of its slope (the footprint test's gap over shift) and its gap (the turnover test's) with
    the weights weights[name](the mapping's stored scales, the scale, its variant's params) in place of its
    stored ones}}} of a
    curve-flow stage's NEAR_FLOW_HOURS mappings, for the medium and large scales, at _turnover_cells' points
    where both scales' predictions move some distance and both profiles vary with every set of weights."""
    from . import fidelity_why as why
    with load(Path(path)) as res:
        params = why._params(res)
    out, pair = {}, (MEDIUM_SCALE, LEAD_SCALE)
    for variant, seed, ms, scales, fused, points, decide in _stored_start_side(path, nets_path):
        cells, keep, _, grids = _turnover_cells(points, fused, decide)
        at, shifts, gaps = cells[keep], {}, {}
        for k in pair:
            g, v = grids[k], grids[k].v[:, at]
            shifts[k] = why.footprint_parts(g.net, v, why._places(ms, ms.place_rates(k))[0], g.epsilon, decide.pairs)
            for name, make in weights.items():
                net = SimpleNamespace(adjacency_a=g.net.adjacency_a, adjacency_b=g.net.adjacency_b,
                                      reward=make(scales, k, params[variant]))
                _, variation, turnover, _ = why.turnover_parts(net, v, g.epsilon, g.clamp, decide.pairs)
                gaps[(k, name)] = variation / turnover
        ok = np.logical_and.reduce([np.isfinite(x / shifts[k]) & (x / shifts[k] > 0) for (k, _), x in gaps.items()])
        here = out[(variant, seed)] = {"points": int(ok.sum()), "of": int(at.size)}
        for k in pair:
            here[k] = {"shift": _geometric_mean(shifts[k][ok]),
                       **{f"{name} gap": _geometric_mean(gaps[(k, name)][ok]) for name in weights},
                       **{name: _geometric_mean(gaps[(k, name)][ok] / shifts[k][ok]) for name in weights}}
    return out


def _stored_weights(scales, k, params):
    """A mapping's stored scale k's own reward weights, as _footprint_slopes takes a set of weights."""
    return np.asarray(scales[k].reward, float)


@disk_cached
def _replay_fills(path, nets_path):
    """_footprint_slopes with the stored weights ("stored") and the arrival-only ones ("arrival",
    fidelity_why.arrival_weights): the replay-fill test's reading."""
    from . import fidelity_why as why
    return _footprint_slopes(path, nets_path, {"stored": _stored_weights,
                                            "arrival": lambda scales, k, p: why.arrival_weights(scales[k], p)})


@disk_cached
def _replay_norms(path, nets_path):
    """_footprint_slopes with the stored weights ("stored") and with the replay's update under the paper's
    norm ("linf", fidelity_why.norm_weights): the replay-norm test's reading."""
    from . import fidelity_why as why
    return _footprint_slopes(path, nets_path, {"stored": _stored_weights,
                                            "linf": lambda scales, k, p: why.norm_weights(scales[k], p, "linf")})


# The replay-fill test's (Z49) and (Z50): with the arrival-only weights the large scale's slope no steeper than
# the medium scale's, and the medium scale's within a factor of 1.5 of its slope with the stored weights.
REPLAY_FILL_RULES = (lambda x: x[LEAD_SCALE]["arrival"] <= x[MEDIUM_SCALE]["arrival"],
                     lambda x: 1 / 1.5 <= x[MEDIUM_SCALE]["arrival"] / x[MEDIUM_SCALE]["stored"] <= 1.5)


def replay_fill_verdict(parts):
    """(Z49) and (Z50) of the replay-fill test from parts [each 12 h mapping's _replay_fills reading]
    (REPLAY_FILL_RULES)."""
    return _rules_verdict(REPLAY_FILL_RULES, parts)


def _slope_tables(found, names, rules, before=(), after=()):
    """The rows of a slope section (the replay-fill, replay-norm and link-strength tests) from
    _start_side_mappings' `found`: (each 12 h mapping's row: its seed, group, the cells
    [(read, digits)] of `before`, each scale's slope with each of `names` to 3 places, the cells of
    `after` and how many of the turnover test's points are read; the 12 h readings; each length's
    summary row, _length_rows of the same cells' medians and the counts of `rules`)."""
    mappings, twelve, three = found
    cells = list(before) + _per_scale(names, (MEDIUM_SCALE, LEAD_SCALE), {name: 3 for name in names}) + list(after)
    rows = [[str(seed), group] + [f"{read(by):.{digits}f}" for read, digits in cells] +
            [f"{by['points']} of {by['of']}"] for seed, _, _, group, by in mappings]
    return rows, twelve, _length_rows(((12, twelve), (3, three)), cells, rules)


def replay_fill_test(results):
    """The replay-fill test (the 12 h mappings of the curve flows and of the seed replication's stages, and each
    length's summary, 3 h too): each of the medium and large scales' footprint slope on the start's side with its
    stored weights and with the weights its replay's arrival alone would write."""
    from . import fidelity_why as why
    found = _start_side_mappings(results, _replay_fills)
    if found is None:
        return []
    pair, names = (MEDIUM_SCALE, LEAD_SCALE), ("stored", "arrival")
    ratios = [(lambda x, k=k: x[k]["arrival"] / x[k]["stored"], 2) for k in pair]
    rows, twelve, lengths = _slope_tables(found, names, REPLAY_FILL_RULES, after=ratios)
    z49, z50 = (_verdict(v) for v in replay_fill_verdict(twelve))
    columns = ([f"{k} slope, {name} weights" for name in ("stored", "arrival-only") for k in pair] +
               [f"{k} arrival-only over stored" for k in pair])
    return ["#### The replay-fill test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages. Each of the medium and large scales' stored networks replayed again from its "
            "rates at the goal, and its arrival-only weights written: each cell's replayed rate taken as 1 from "
            f"the first step it reaches {why.FRONT_RATE:g} (the replay-front test's rate) and 0 before, over the "
            "stored replay's own norm at each step, in place of the replay's update in the stored weights. Each "
            "scale's slope (the footprint test's gap over its shift; geometric means over the points) with its "
            "stored and with its arrival-only weights, at the footprint test's points where both scales' "
            "profiles vary with either. Each 12 h mapping: its group (the validity test's), these, each scale's "
            "arrival-only slope over its stored one, and how many of the turnover test's points are read.\n\n",
            _table(["seed", "flows"] + columns + ["points"], rows), "\n",
            "Each length, over its mappings: how many; the medians over the mappings; and at how many the large "
            "scale's arrival-only slope is no steeper than the medium scale's, and the medium scale's arrival-only "
            "slope within a factor of 1.5 of its stored one.\n\n",
            _table(["mapping", "mappings"] + columns + ["large arrival-only no steeper", "medium within 1.5x"],
                   lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the replay-fill test\"), written before the computation, at "
            "the 12 h mappings: (Z49) at most of them, with the arrival-only weights, the large scale's slope no "
            f"steeper than the medium scale's: (Z49) {z49}; (Z50) at most of them the medium scale's arrival-only "
            f"slope within a factor of 1.5 of its stored one: (Z50) {z50}.\n\n"]


# The replay-norm test's (Z51) and (Z52): with the paper's norm the large scale's slope still steeper than the
# medium scale's, and the large-over-medium slope ratio smaller than with the code's.
REPLAY_NORM_RULES = (_large_above("linf"), lambda x: _large_over_medium(x, "linf") < _large_over_medium(x, "stored"))


def replay_norm_verdict(parts):
    """(Z51) and (Z52) of the replay-norm test from parts [each 12 h mapping's _replay_norms reading]
    (REPLAY_NORM_RULES)."""
    return _rules_verdict(REPLAY_NORM_RULES, parts)


def replay_norm_test(results):
    """The replay-norm test (the 12 h mappings of the curve flows and of the seed replication's stages, and each
    length's summary, 3 h too): each of the medium and large scales' footprint slope on the start's side with its
    stored weights and with its replay's update under the paper's norm in place of the code's."""
    found = _start_side_mappings(results, _replay_norms)
    if found is None:
        return []
    pair, names = (MEDIUM_SCALE, LEAD_SCALE), ("stored", "linf")
    ratios = [(lambda x, n=name: _large_over_medium(x, n), 2) for name in names]
    rows, twelve, lengths = _slope_tables(found, names, REPLAY_NORM_RULES, after=ratios)
    z51, z52 = (_verdict(v) for v in replay_norm_verdict(twelve))
    labels = {"stored": "the code's norm (stored)", "linf": "the paper's norm"}
    columns = ([f"{k} slope, {labels[name]}" for name in names for k in pair] +
               [f"slope ratio, {labels[name]}" for name in names])
    return ["#### The replay-norm test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages. Each of the medium and large scales' stored networks replayed again from its "
            "rates at the goal with each step's activity divided by its largest rate (the paper's norm, "
            "`replay_norm: linf`) in place of its L2 norm (the last commit's profile's, as the authors' code "
            "has it), that update put in place of the stored one. Each scale's slope (the footprint test's gap "
            "over its shift; geometric means over the points) with its stored weights and with these, at the "
            "footprint test's points where both scales' profiles vary with either; a reading of the stored "
            "networks, not a run. Each 12 h mapping: its group (the validity test's), these, the large-over-medium "
            "slope ratio with each, and how many of the turnover test's points are read.\n\n",
            _table(["seed", "flows"] + columns + ["points"], rows), "\n",
            "Each length, over its mappings: how many; the medians over the mappings; and at how many, with the "
            "paper's norm, the large scale's slope is the steeper, and the slope ratio is smaller than with the "
            "code's norm.\n\n",
            _table(["mapping", "mappings"] + columns + ["large steeper, paper's norm", "ratio smaller"], lengths),
            "\n",
            "The predictions of docs/fidelity-why.md (\"the replay-norm test\"), written before the computation, at "
            "the 12 h mappings: (Z51) at most of them, with the paper's norm, the large scale's slope still steeper "
            f"than the medium scale's: (Z51) {z51}; (Z52) at most of them the large-over-medium slope ratio smaller "
            f"with the paper's norm than with the code's: (Z52) {z52}.\n\n"]


def _link_gain(scales, k):
    """The link-strength test's gain of a mapping's scale k (the medium or the large scale): the other
    scale's summed links over its own (fidelity_why.summed_links)."""
    from . import fidelity_why as why
    other = LEAD_SCALE if k == MEDIUM_SCALE else MEDIUM_SCALE
    summed = {j: why.summed_links(scales[j].adjacency_a, scales[j].adjacency_b) for j in (k, other)}
    return summed[other] / summed[k]


@disk_cached
def _link_strengths(path, nets_path):
    """_footprint_slopes with the stored weights ("stored") and with each scale's replay run through its
    adjacency times its _link_gain ("gain", fidelity_why.gain_weights), each scale's reading also with its
    "summed links" (fidelity_why.summed_links) and its "gain": the link-strength test's reading."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = _footprint_slopes(path, nets_path, {
        "stored": _stored_weights,
        "gain": lambda scales, k, p: why.gain_weights(scales[k], p, _link_gain(scales, k))})
    with load_networks(nets_path) as nets:
        for (variant, seed), here in out.items():
            scales = nets.network(FLOW_WORLD, root_seed=seed, variant=variant).scales
            for k in (MEDIUM_SCALE, LEAD_SCALE):
                here[k].update({"summed links": why.summed_links(scales[k].adjacency_a, scales[k].adjacency_b),
                                "link gain": _link_gain(scales, k)})
    return out


# The link-strength test's (Z53) and (Z54): the large scale's slope with its links brought to the medium
# scale's summed strength no steeper than the medium scale's stored slope, and the medium scale's with its links
# brought to the large scale's steeper than its stored slope.
LINK_STRENGTH_RULES = (lambda x: x[LEAD_SCALE]["gain"] <= x[MEDIUM_SCALE]["stored"],
                       lambda x: x[MEDIUM_SCALE]["gain"] > x[MEDIUM_SCALE]["stored"])


def link_strength_verdict(parts):
    """(Z53) and (Z54) of the link-strength test from parts [each 12 h mapping's _link_strengths reading]
    (LINK_STRENGTH_RULES)."""
    return _rules_verdict(LINK_STRENGTH_RULES, parts)


def link_strength_test(results):
    """The link-strength test (the 12 h mappings of the curve flows and of the seed replication's stages, and
    each length's summary, 3 h too): each of the medium and large scales' summed links, and its footprint slope
    on the start's side with its stored weights and with its replay run on links brought to the other scale's
    summed strength."""
    found = _start_side_mappings(results, _link_strengths)
    if found is None:
        return []
    pair, names = (MEDIUM_SCALE, LEAD_SCALE), ("stored", "gain")
    rows, twelve, lengths = _slope_tables(found, names, LINK_STRENGTH_RULES,
                                          before=_per_scale(("summed links", "link gain"), pair))
    z53, z54 = (_verdict(v) for v in link_strength_verdict(twelve))
    labels = {"stored": "stored weights", "gain": "the other scale's link strength"}
    columns = ([f"{k} summed links" for k in pair] + [f"{k} gain" for k in pair] +
               [f"{k} slope, {labels[name]}" for name in names for k in pair])
    return ["#### The link-strength test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages. Each of the medium and large scales' summed links: the median, over its cells "
            "that receive some link, of a cell's links summed (the row sums of the graph replay's matrix, the "
            "adjacency's largest value over the basis headings). Each scale's stored network replayed again from "
            "its rates at the goal with its adjacency times a gain, the other scale's summed links over its own, "
            "so that both replays run on links of the same summed strength, and that update put in place of the "
            "stored one. Each scale's slope (the footprint test's gap over its shift; geometric means over the "
            "points) with its stored weights and with these, at the footprint test's points where both scales' "
            "profiles vary with either; a reading of the stored networks, not a run. Each 12 h mapping: its group "
            "(the validity test's), these, and how many of the turnover test's points are read.\n\n",
            _table(["seed", "flows"] + columns + ["points"], rows), "\n",
            "Each length, over its mappings: how many; the medians over the mappings; and at how many the large "
            "scale's slope on the medium scale's link strength is no steeper than the medium scale's stored slope, "
            "and the medium scale's slope on the large scale's link strength is steeper than its stored one.\n\n",
            _table(["mapping", "mappings"] + columns + ["large on medium's links no steeper", "medium steeper"],
                   lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the link-strength test\"), written before the computation, "
            "at the 12 h mappings: (Z53) at most of them the large scale's slope with its links brought to the "
            f"medium scale's summed strength no steeper than the medium scale's stored slope: (Z53) {z53}; (Z54) at "
            "most of them the medium scale's slope with its links brought to the large scale's summed strength "
            f"steeper than its stored slope: (Z54) {z54}.\n\n"]


@disk_cached
def _norm_leads(path, nets_path):
    """{(variant, seed): {"dominant": the share of the start side's points (on_start_side, of decision_field's
    lattice) where the large scale is the fused decision's dominant scale as the agent fuses, "flows":
    fidelity_why.static_flow from flow_starts}} of a curve-flow stage's NEAR_FLOW_HOURS mappings, the
    multiscale agent's scales fused with every scale's replay under the paper's norm (fidelity_why.norm_weights,
    "linf") in place of its stored one: the norm-lead test's reading."""
    from . import fidelity_why as why
    from .networks import load_networks
    out = {}
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        world = res.world_data[FLOW_WORLD]
        for variant, seed, ms, scales, p, fused, flow in _near_flow_inputs(res, nets):
            def make(ms, rates, net, world, k, p=p):
                return SimpleNamespace(adjacency_a=net.adjacency_a, adjacency_b=net.adjacency_b,
                                       reward=why.norm_weights(net, p, "linf"))
            grids = _preplay_grids(ms, scales, p, world, fused, make)
            points = why.decision_field(ms, grids, world, p)[0]
            decide = why.MaskedValues(ms, grids, world, p)
            q, mask = decide.values(points[why.on_start_side(points, world)])
            dominant = why.fuse(np.where(mask, q, 0.0), decide.threshold, decide.pairs)[2]
            out[(variant, seed)] = {"dominant": float(np.mean(dominant == fused.index(LEAD_SCALE))),
                                    "flows": why.static_flow(ms, grids, world, p, *flow)}
    return out


NORM_LEAD_NAMES = ("stored", "linf")  # the norm-lead test's flows: the stored networks', and under the paper's norm


def norm_lead_verdict(totals, twelve):
    """(Z55)-(Z57) of the norm-lead test from totals {(hours, "stay" or "leave", NORM_LEAD_NAMES name): (flows
    reaching the goal, those or ending past the wall's line, flows)} and twelve [each 12 h mapping's large
    dominant share under the paper's norm], each None without its counts."""
    stay = _most_leave(totals.get((12, "stay", "linf")))
    short = [n for (h, _, name), n in totals.items() if h == 3 and name == "linf"]
    goal, flows = sum(n[0] for n in short), sum(n[2] for n in short)
    return [_most((x >= LARGE_DOMINANT_AT_LEAST for x in twelve), len(twelve)) if twelve else None,
            None if stay is None else not stay, goal <= VALIDITY_SHORT_AT_MOST * flows if flows else None]


def norm_lead_test(results):
    """The norm-lead test (the 3 h and 12 h mappings of the curve flows and of the seed replication's stages):
    the large scale's dominant share of the start's side and the static flows with every scale's replay under
    the paper's norm in place of the code's, against the stored networks'."""
    def flows(path, nets):
        return {key: {"linf": x["flows"]} for key, x in _norm_leads(path, nets).items()}
    got = _grouped_stage_counts(results, NORM_LEAD_NAMES, flows)
    if got is None:
        return []
    totals, found, files = got
    hours = curve_hours()
    stored = {key: x["dominant"][LEAD_SCALE] for here in files for key, x in _variation_parts(*here).items()}
    linf = {key: x["dominant"] for here in files for key, x in _norm_leads(*here).items()}
    rows = [[str(seed), group] + [_count_cell(n) for n in counts] + [f"{stored[key]:.2f}", f"{linf[key]:.2f}"]
            for seed, h, group, key, counts in found if h == 12]
    by_length = {h: [key for key in linf if hours[key[0]] == h] for h in NEAR_FLOW_HOURS}
    z55, z56, z57 = (_verdict(v) for v in norm_lead_verdict(totals, [linf[key] for key in by_length.get(12, [])]))
    lengths = [[f"{h:g} h", str(len(keys)), f"{np.median([stored[key] for key in keys]):.2f}",
                f"{np.median([linf[key] for key in keys]):.2f}",
                f"{sum(linf[key] >= LARGE_DOMINANT_AT_LEAST for key in keys)} of {len(keys)}"]
               for h, keys in sorted(by_length.items(), reverse=True) if keys]
    return ["#### The norm-lead test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages, at the "
            f"{' and '.join(f'{h:g} h' for h in NEAR_FLOW_HOURS)} mappings. Every scale's stored network of the "
            "multiscale agent replayed again from its rates at the goal with each step's activity divided by its "
            "largest rate (the paper's norm, `replay_norm: linf`) in place of its L2 norm (the last commit's "
            "profile's), that update put in place of the stored one, and the three scales fused as the agent "
            "fuses them; a reading of the stored networks, not a run. Each 12 h mapping: its group (the validity "
            "test's); the static flows from the near-link flow test's starts through the stored networks and "
            "through these, each as the flows that reached the goal of all and in brackets those that reached it "
            "or ended past the wall's line; and the large scale's share of the start side's points where it is "
            "the fused decision's dominant scale as the agent fuses, with the stored networks (the variation "
            "test's) and with these.\n\n",
            _table(["seed", "flows", "stored flows", "flows, the paper's norm", "large dominant, stored",
                    "large dominant, the paper's norm"], rows), "\n",
            "Each length and group, over its mappings:\n\n",
            _table(["mapping", "flows", "stored flows", "flows, the paper's norm"],
                   _group_sums(totals, NORM_LEAD_NAMES)), "\n",
            "Each length, over its mappings: how many; the medians over them of the large scale's dominant share "
            f"with the stored networks and with the paper's norm; and at how many, with the paper's norm, it is the "
            f"dominant scale over at least {LARGE_DOMINANT_AT_LEAST:.0%} of the points.\n\n",
            _table(["mapping", "mappings", "large dominant, stored", "large dominant, the paper's norm",
                    "large leads, the paper's norm"], lengths), "\n",
            "The predictions of docs/fidelity-why.md (\"the norm-lead test\"), written before the computation: (Z55) "
            "at most of the 12 h mappings, with the paper's norm, the large scale the dominant scale as the agent "
            f"fuses over at least {LARGE_DOMINANT_AT_LEAST:.0%} of the start side's points: (Z55) {z55}; (Z56) with "
            f"the paper's norm, fewer than {VALIDITY_LEAVE_AT_LEAST:.0%} of the flows of the 12 h mappings whose "
            f"stored flows stay on the start's side reaching the goal or ending past the wall's line: (Z56) {z56}; "
            f"(Z57) with the paper's norm, at most {VALIDITY_SHORT_AT_MOST:.0%} of the 3 h mappings' flows reaching "
            f"the goal: (Z57) {z57}.\n\n"]


NORM_TRIALS_STAGE = "history_norm_trials"  # the norm trials: their stage


def _norm_trials(path):
    """{(hours, seed): (steps, whether it timed out, its path's last crossing off the start's side,
    fidelity_why.last_crossing's)} of the norm trials' NEAR_FLOW_HOURS multiscale trial 0s (their result file)."""
    from . import fidelity_why as why
    hours, out = {v["name"]: v["set"]["mapping.oja_hours"] for v in NORM_TRIALS}, {}
    with load(Path(path)) as res:
        world, t = res.world_data[FLOW_WORLD], res.trials
        for (variant, seed, _), idx, traj, _, _ in why._episode_paths(res, world=FLOW_WORLD):
            if hours[variant] in NEAR_FLOW_HOURS:
                out[(hours[variant], seed)] = (int(t.loc[idx, "steps"]), bool(t.loc[idx, "timed_out"]),
                                               why.last_crossing(traj, world, world.start))
    return out


def norm_trials_verdict(found):
    """(Z58) and (Z59) of the norm trials from found [(hours, group, steps with the code's norm, steps with the
    paper's, and whether each timed out)], each None where no mapping asks it: at most of the staying 12 h
    mappings fewer steps with the paper's norm, and at no more than half of the 3 h ones."""
    stay = [paper < code for h, group, code, paper, *_ in found if h == 12 and group == "stay"]
    short = [paper < code for h, _, code, paper, *_ in found if h == 3]
    return [_most(stay, len(stay)) if stay else None, sum(short) <= len(short) / 2 if short else None]


def norm_trials_test(results):
    """The norm trials (their stage, beside the curve-flow stages' mappings and trials and the norm-lead test's
    flows): each mapping's multiscale trial 0 with the code's replay norm and with the paper's."""
    path = merged_file(results / "history", "path_efficiency", NORM_TRIALS_STAGE)
    files = _curve_flow_stage_files(results)
    if path is None or len(files) < 2:
        return []
    hours, curve, flows = curve_hours(), {}, {}
    for here in files:
        curve.update(_trial_crossings(*here))
        flows.update({(hours[variant], seed): x["flows"] for (variant, seed), x in _norm_leads(*here).items()})
    with load(Path(files[0][0])) as res:
        world = res.world_data[FLOW_WORLD]
    trials, found, rows = _norm_trials(str(path)), [], []
    steps = lambda n, out: f"{n}{' (timed out)' if out else ''}"  # noqa: E731
    for (h, seed), c in sorted(curve.items(), key=lambda x: (x[0][1], x[0][0])):
        if (h, seed) not in trials:
            continue
        n, out, crossing = trials[(h, seed)]
        fl = flows[(h, seed)]
        found.append((h, _flows_group(c), c.steps, n, c.timed_out, out))
        rows.append([str(seed), f"{h:g} h", _flows_group(c), steps(c.steps, c.timed_out), steps(n, out),
                     "-" if crossing is None else str(crossing),
                     _count_cell((sum(f[0] == "goal" for f in fl), sum(_past_the_wall(f, world) for f in fl),
                                  len(fl)))])
    z58, z59 = (_verdict(v) for v in norm_trials_verdict(found))
    groups = [(h, g) for h in (12, 3) for g in ("stay", "leave") if any(x[:2] == (h, g) for x in found)]
    sums = []
    for h, g in groups:
        by = [x for x in found if x[:2] == (h, g)]
        sums.append([f"{h:g} h", g, str(len(by)), str(sum(x[4] for x in by)), str(sum(x[5] for x in by)),
                     f"{np.median([x[2] for x in by]):.0f}", f"{np.median([x[3] for x in by]):.0f}",
                     f"{sum(x[3] < x[2] for x in by)} of {len(by)}"])
    return ["#### The norm trials\n\n",
            f"From `scripts/fidelity --stage {NORM_TRIALS_STAGE}` (the curve's 3 h and 12 h mappings again at root "
            "seeds 1-18, the same pinned code, profile, name and trial as the curve-flow stages, with the paper's "
            "replay norm, `params.replay_norm: linf`, in place of the profile's L2): the multiscale agent's trial "
            "0, beside the same trial with the code's norm (the curve-flow stages'). Each mapping: its group by its "
            "stored flows (the validity test's); the trial's steps with the code's norm and with the paper's "
            "(\"timed out\" where it did); with the paper's, its path's last crossing off the start's side (the "
            "counted step; \"-\" where it ends there); and the norm-lead test's static flows with the paper's norm "
            "(reaching the goal of all, and in brackets those reaching it or ending past the wall's line).\n\n",
            _table(["seed", "mapping", "flows", "trial 0, the code's norm", "trial 0, the paper's norm",
                    "its last crossing", "flows, the paper's norm"], rows), "\n",
            "Each length and group, over its mappings: how many; how many trial 0s timed out with each norm; the "
            "median steps with each (time-outs at the limit); and at how many the paper's norm takes fewer.\n\n",
            _table(["mapping", "flows", "mappings", "timed out, the code's norm", "timed out, the paper's norm",
                    "median steps, the code's norm", "median steps, the paper's norm", "fewer, the paper's norm"],
                   sums), "\n",
            "The predictions of docs/fidelity-why.md (\"the norm trials\"), written before the run: (Z58) at most of "
            "the 12 h mappings whose stored flows stay on the start's side, trial 0 with the paper's norm taking "
            f"fewer steps than with the code's: (Z58) {z58}; (Z59) at the 3 h mappings, trial 0 with the paper's norm "
            f"taking fewer steps than with the code's at no more than half of them: (Z59) {z59}.\n\n"]


FIRING_PEAK = 0.1  # the firing-cells reading: a cell's peak settled rate counted as above this


@disk_cached
def _firing_cells(path, nets_path):
    """{(variant, seed): {scale: fidelity_why.firing_counts of its settled rates in Env 4, above FIRING_PEAK}} of a
    curve-flow stage's NEAR_FLOW_HOURS mappings: the firing-cells reading."""
    from . import fidelity_why as why
    from .networks import load_networks
    with load(Path(path)) as res, load_networks(nets_path) as nets:
        return {(variant, seed): {k: why.firing_counts(ms.place_rates(k), FIRING_PEAK) for k in fused}
                for variant, seed, ms, _, _, fused, _ in _near_flow_inputs(res, nets)}


def firing_cells_section(results):
    """The firing-cells reading (the 3 h and 12 h mappings of the curve flows and of the seed replication's
    stages): how many of each scale's place cells fire anywhere in Env 4's settled maps, and how strongly."""
    files = _curve_flow_stage_files(results)
    if len(files) < 2:
        return []
    hours, scales = curve_hours(), ("small", MEDIUM_SCALE, LEAD_SCALE)
    found = {key: x for here in files for key, x in _firing_cells(*here).items()}
    rows = []
    for h in sorted(NEAR_FLOW_HOURS, reverse=True):
        by = [x for (variant, _), x in found.items() if hours[variant] == h]
        if by:
            rows.append([f"{h:g} h", str(len(by))] +
                        [f"{np.median([x[k][name] for x in by]):.{2 if name == 'peak' else 0}f}"
                         for k in scales for name in ("cells", "firing", "strong", "peak")])
    columns = [f"{k} {name}" for k in scales for name in ("cells", "firing", f"above {FIRING_PEAK:g}", "peak")]
    return ["#### The scales' firing cells\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}` and of the seed "
            "replication's stages (a reading, with no prediction). Each scale's place cells in Env 4's settled "
            "maps after goal discovery (the open map cells): how many there are, how many fire (a positive "
            f"settled rate somewhere), how many have a peak above {FIRING_PEAK:g}, and the largest settled rate of "
            "any; each the median over the mappings of each length.\n\n",
            _table(["mapping", "mappings"] + columns, rows), "\n"]


WORLD_LEADS_STAGE = "history_world_leads"  # the lead across the worlds: its stage
TWELVE_HOUR_WORLDS_STAGE = "history_last_commit_12h_worlds"  # ... and the stage whose 12 h trials it runs again


def _world_leads(path):
    """{(hours, world, seed): (each scale's share and the exploring share of the multiscale agent's
    steps over its trials, {scale or "exploring": share}; its mean steps; its time-outs; its trials'
    steps by trial index)} of the lead across the worlds' file, the trials that did not fail."""
    hours, out = curve_hours(), {}
    with load(Path(path)) as res:
        t = res.trials
        names = res.scale_names + ["exploring"]
        for (variant, world, seed), rows in t[(t.strategy == "multiscale") & ~t.failed].groupby(
                ["variant", "world", "root_seed"]):
            counts = np.zeros(len(names))
            for idx in rows.index:
                dominant = res.trajectory_arrays(idx)[0][1]
                counts += np.bincount(np.where(dominant < 0, len(names) - 1, dominant), minlength=len(names))
            out[(hours[variant], world, int(seed))] = (
                dict(zip(names, counts / max(counts.sum(), 1))), float(rows.steps.mean()), int(rows.timed_out.sum()),
                dict(zip(rows["index"].astype(int), rows.steps.astype(int))))
    return out


def world_leads_verdict(leads, twelve):
    """(Z9) and (Z10) of the lead across the worlds from leads (_world_leads') and twelve {(world,
    seed): {trial index: steps}} of the 12 h mapping in every world's multiscale trials, each None
    without its rows: the large scale leading more steps than the small and medium scales together
    everywhere, and every 12 h trial asked taking the same steps in both stages."""
    z9 = [s["large"] > s["small"] + s["medium"] for s, *_ in leads.values()]
    same = [steps == twelve[(w, seed)].get(i) for (h, w, seed), (*_, by) in leads.items()
            if h == 12 and (w, seed) in twelve for i, steps in by.items()]
    return [all(z9) if z9 else None, all(same) if same else None]


def world_leads_test(results):
    """The lead across the worlds (its stage, beside the 12 h mapping in every world's): which scale
    leads the multiscale agent's steps in each world, at both mapping lengths and every root seed."""
    path = merged_file(results / "history", "path_efficiency", WORLD_LEADS_STAGE)
    if path is None:
        return []
    leads = _world_leads(path)
    other, twelve = merged_file(results / "history", "path_efficiency", TWELVE_HOUR_WORLDS_STAGE), {}
    if other is not None:
        with load(other) as res:
            t = res.trials
            for (w, seed), rows in t[(t.strategy == "multiscale") & (t.variant.map(curve_hours()) == 12)].groupby(
                    ["world", "root_seed"]):
                twelve[(w, int(seed))] = dict(zip(rows["index"].astype(int), rows.steps.astype(int)))
    scales = ("small", MEDIUM_SCALE, LEAD_SCALE, "exploring")
    rows = [[f"{h:g} h", w, str(seed), f"{mean:.0f}", str(out), f"{paper.PATH_EFFICIENCY[w]['multiscale']:g}"] +
            [f"{shares[k]:.0%}" for k in scales] for (h, w, seed), (shares, mean, out, _) in sorted(leads.items())]
    z9, z10 = (_verdict(v) for v in world_leads_verdict(leads, twelve))
    return ["#### The lead across the worlds\n\n",
            f"From `scripts/fidelity --stage {WORLD_LEADS_STAGE}`: the last commit's profile mapped for 3 h and for 12 "
            "h per phase in every world, the multiscale agent's 20 trials, first attempts. Each mapping length, world "
            "and root seed: the agent's mean steps, its time-outs and the paper's multiscale mean, then the share of "
            "all its steps, pooled over the trials, that each scale led (the step's dominant scale) and the share "
            "exploring.\n\n",
            _table(["mapping", "world", "seed", "mean steps", "timed out", "paper's mean"] +
                   [f"{k} leads" if k != "exploring" else k for k in scales], rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the lead across the worlds\"), written before the run: (Z9) "
            "in every world, at every root seed and both lengths, the large scale leading more of the agent's steps "
            f"than the small and medium scales together: (Z9) {z9}; (Z10) at the 12 h mappings every multiscale "
            f"trial taking the same steps as in `--stage {TWELVE_HOUR_WORLDS_STAGE}`: (Z10) {z10}.\n\n"]


LEAD_TRIALS_STAGE = "history_lead_trials"  # the large-scale lead test in the trials: its stage
WITHOUT_LEAD = "small_medium"  # ... and its agent fused without LEAD_SCALE


def _lead_trials(path, flows):
    """{(hours, seed, strategy): TrialCrossing} of the lead-trials stage's NEAR_FLOW_HOURS trial
    0s (its result file), each beside its mapping's static flows of the same fusion: flows
    {(hours, seed, strategy): flows}, from the curve-flow stages' networks of the same mappings."""
    from . import fidelity_why as why
    hours, out = curve_hours(), {}
    with load(Path(path)) as res:
        world = res.world_data[FLOW_WORLD]
        for (variant, seed, strategy), idx, traj, dominant, _ in why._episode_paths(res, world=FLOW_WORLD):
            key = (hours[variant], seed, strategy)
            if key[0] in NEAR_FLOW_HOURS:
                out[key] = _trial_crossing(res, idx, traj, dominant, world, flows[key])
    return out


def lead_trials_verdict(found):
    """(J4)-(J6) of the large-scale lead test in the trials from found [(hours, group, the
    curve-flow stage's multiscale trial 0, this stage's, its small-and-medium one: TrialCrossings,
    the last beside its flows without the large scale)], each None where no mapping asks it."""
    j4 = [c.crossing is not None and not c.escaped for h, group, _, _, c in found
          if h == 12 and group == "stay" and c.past >= CROSSING_FLOWS_LEAVE_AT_LEAST * c.flows]
    faster = [c.steps < multi.steps for h, group, _, multi, c in found if h == 12 and group == "stay"]
    same = [curve.steps == multi.steps for _, _, curve, multi, _ in found]
    return [all(j4) if j4 else None, _most(faster, len(faster)) if faster else None, all(same) if same else None]


def lead_trials_test(results):
    """The large-scale lead test in the trials (the lead-trials stage, beside the curve-flow
    stages' mappings and trials): each mapping's trial 0 of the multiscale agent and of the
    small-and-medium agent, the latter beside the static flows without the large scale."""
    path = merged_file(results / "history", "path_efficiency", LEAD_TRIALS_STAGE)
    files = _curve_flow_stage_files(results)
    if path is None or len(files) < 2:
        return []
    hours, curve, flows = curve_hours(), {}, {}
    for here in files:
        curve.update(_trial_crossings(*here))
        for (variant, seed), fl in _curve_flows(*here).items():
            flows[(hours[variant], seed, "multiscale")] = fl[4]
        for (variant, seed), fl in _without_lead_flows(*here).items():
            flows[(hours[variant], seed, WITHOUT_LEAD)] = fl
    trials = _lead_trials(str(path), flows)
    found, rows = [], []
    for (h, seed), c in sorted(curve.items(), key=lambda x: (x[0][1], x[0][0])):
        multi, alone = trials.get((h, seed, "multiscale")), trials.get((h, seed, WITHOUT_LEAD))
        if multi is None or alone is None:
            continue
        found.append((h, _flows_group(c), c, multi, alone))
        cross = ("-" if alone.crossing is None else
                 f"{alone.crossing} ({'after an escape' if alone.escaped else 'no escape before'})")
        rows.append([str(seed), f"{h:g} h", _flows_group(c), f"{c.steps}{' (timed out)' if c.timed_out else ''}",
                     str(multi.steps), f"{alone.goal} of {alone.flows} ({alone.past})",
                     f"{alone.steps}{' (timed out)' if alone.timed_out else ''}",
                     f"{alone.loops} ({alone.start_loops})", cross])
    j4, j5, j6 = (_verdict(x) for x in lead_trials_verdict(found))
    followed = {h: (sum(follows_flows(alone) for g, _, _, _, alone in found if g == h),
                    sum(g == h for g, *_ in found)) for h in NEAR_FLOW_HOURS}
    return ["#### The large-scale lead test in the trials\n\n",
            f"From `scripts/fidelity --stage {LEAD_TRIALS_STAGE}` (the curve's 3 h and 12 h mappings again at every "
            "flow test's root seed, the same pinned code, profile, name and trial as the curve-flow stages): trial 0 "
            "of the multiscale agent and of the pairs test's small-and-medium agent. Each mapping: its group by its "
            "stored flows (the validity test's); the multiscale agent's trial 0 in the curve-flow stages and here "
            "(its steps; \"timed out\" where it did); the static flows without the large scale (the large-scale lead "
            "test's: reaching the goal of all, and in brackets those reaching it or ending past the wall's line); "
            "the small-and-medium agent's trial 0: its steps, its loop escapes (in brackets those begun on the "
            "start's side), and its path's last crossing off the start's side (the counted step; \"-\" where it "
            "ends there) with whether a loop escape begun there came at or before it.\n\n",
            _table(["seed", "mapping", "flows", "multiscale trial 0, curve stages", "multiscale trial 0, here",
                    "flows without the large scale", "small-and-medium trial 0", "its loop escapes",
                    "its last crossing"], rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the large-scale lead test in the trials\"), written before the "
            "run: (J4) at each 12 h mapping whose stored flows stay on the start's side and whose flows without the "
            f"large scale mostly leave it (at least {CROSSING_FLOWS_LEAVE_AT_LEAST:.0%} reaching the goal or ending "
            "past the wall's line), the small-and-medium agent's trial 0 crossing last with no loop escape before: "
            f"(J4) {j4}; (J5) at most of the staying 12 h mappings that trial 0 taking fewer steps than the "
            f"multiscale agent's: (J5) {j5}; (J6) every multiscale trial 0 taking the same steps as the curve-flow "
            f"stages' at its mapping: (J6) {j6}.\n\n",
            "The escape-crossing test's rule read on the small-and-medium agent's trial 0s beside their flows "
            "without the large scale (a reading, not a prediction: (E2) and (E3), the trial crossing with no "
            "escape before where most of its flows leave the start's side, and after an escape or never where they "
            "stay): " + ", ".join(f"at {h:g} h {n} of {total}" for h, (n, total) in followed.items()) + ".\n\n"]


def way_round_verdict(rows, goal):
    """(R1)-(R3) of the way-round link test (docs/fidelity-why.md) over rows {hours: {scale:
    {"stored", "round": [weights' own readings over the seeds]}}} and goal {hours: (the flows
    through the way-round near-link networks reaching the goal, flows)}, each None without its
    rows."""
    med = lambda h, k, what: float(np.nanmedian(rows[h][k][what]))  # noqa: E731
    both = 3 in rows and 12 in rows
    r1, r2 = ((med(3, k, "round") >= med(12, k, "stored")) if both else None for k in ("medium", "large"))
    r3 = goal[3][0] >= NEAR_FLOWS_SHORT_AT_LEAST * goal[3][1] if 3 in goal else None
    return [r1, r2, r3]


def way_round_link_test(results):
    """The way-round link test (the curve flows' maps and networks): the far-link and near-link
    flow tests again with the links near by the way round the wall, not in a straight line."""
    curve = _map_reading_files(results, CURVE_FLOW_STAGE)
    if curve is None:
        return []
    from . import fidelity_why as why
    hours, stored, fields = curve_hours(), _readouts(*curve), _map_fields(curve[0])
    straight, rounded = _far_links(*curve), _far_links(*curve, True)
    rows = {}
    for key, scales in sorted(rounded.items(), key=lambda x: x[0][1]):
        for k, x in scales.items():
            cell = rows.setdefault(hours[key[0]], {}).setdefault(k, {})
            for what, value in (("kept", x["kept"]), ("stored", stored[key][k][1]),
                                ("straight", straight[key][k]["weights"]), ("round", x["weights"]),
                                ("stored map", fields[key][k][1]), ("round map", x["map"])):
                cell.setdefault(what, []).append(value)
    scales = list(next(iter(rows.values())))
    med = lambda xs: "-" if not np.isfinite(xs).any() else f"{np.nanmedian(xs):.2f}"  # noqa: E731
    columns = ("kept", "stored", "straight", "round", "stored map", "round map")
    table = [[f"{h:g} h"] + [med(rows[h][k][c]) for k in scales for c in columns] for h in sorted(rows)]
    goal, flows = {}, {"stored": _curve_flows(*curve), "straight": _near_flows(*curve),
                       "round": _near_flows(*curve, None, True)}
    for what, by in flows.items():
        for (v, _), fl in by.items():
            fl = fl[4] if what == "stored" else fl["whole"]
            if hours[v] in NEAR_FLOW_HOURS:
                n, total = goal.setdefault(what, {}).get(hours[v], (0, 0))
                goal[what][hours[v]] = (n + sum(f[0] == "goal" for f in fl), total + len(fl))
    r1, r2, r3 = (_verdict(x) for x in way_round_verdict(rows, goal.get("round", {})))
    counts = [[f"{h:g} h"] + [_frac(goal[w][h]) if h in goal.get(w, {}) else "-" for w in flows]
              for h in NEAR_FLOW_HOURS]
    return ["#### The way-round link test\n\n",
            f"From the maps and networks of `scripts/fidelity --stage {CURVE_FLOW_STAGE}`: the far-link test's "
            f"replay again, with the replay's matrix kept only between cells whose places lie within "
            f"{why.NEAR_LINK_DIAMETERS:g} median field diameters of each other by the way round the wall (straight "
            f"where the segment between them clears the wall's line extended by {why.WALL_END_MARGIN_M:g} m at each "
            f"end, else by the nearer end). Each length and scale, the median over the seeds ({_seed_list(rounded)}) "
            "of: the share of the "
            "replay matrix's positive mass those links keep; the weights' own reading, stored, with the straight near "
            "links (the far-link test's) and with the way-round ones; and the map's way-round reading, stored and "
            "with the way-round links.\n\n",
            _table(["mapping"] + [f"{k} {what}" for k in scales for what in
                                  ("kept", "weights", "weights, straight", "weights, way round", "map",
                                   "map, way round")], table),
            "\n",
            "The fused flows of the near-link flow test, over the seeds: through the stored networks, through the "
            "straight near links (its (b)), and through the way-round ones (their weights and their preplay).\n\n",
            _table(["mapping", "stored", "straight near links", "way-round near links"], counts), "\n",
            "The predictions of docs/fidelity-why.md (\"the way-round link test\"), written before the computation: "
            "(R1) at 3 h the medium scale's weights with the way-round links reading at least as well as 12 h's "
            f"stored medium weights: (R1) {r1}; (R2) the same at the large scale: (R2) {r2}; (R3) at least "
            f"{NEAR_FLOWS_SHORT_AT_LEAST:.0%} of the 3 h flows through the way-round networks reaching the goal: "
            f"(R3) {r3}.\n\n"]


def phase_test(results):
    """The phase test (the history_phase_lengths stage): the last commit's profile in Env 4
    with 6 h of one mapping phase and 3 h of the other, beside the 3 h and 6 h mappings (the
    probe's rows), first attempts."""
    history = results / "history"
    oja6, adjacency6 = (v["name"] for v in PHASE_LENGTHS)
    got = beside_probe(history, "history_phase_lengths", [oja6, adjacency6])
    if got is None:
        return []
    rows, timeouts = got
    halfway, [(c1, f1), (c2, f2)] = halfway_verdict(timeouts, adjacency6, oja6)
    return ["#### The phase test\n\n",
            "From `scripts/fidelity --stage history_phase_lengths` (the history study's code; the history stage's "
            f"name): `{oja6}`, the last commit's profile with 6 h of mapping phase A (Oja: the place fields) and 3 h "
            f"of phase B (the adjacency), and `{adjacency6}`, 3 h of A and 6 h of B, a diagnostic with no source, in "
            "Env 4, every strategy, 20 first attempts, beside the 3 h and 6 h rows of the last commit's "
            "mapping-length probe (the same trial seeds). Each seed: the multiscale agent's time-outs (of 20), then "
            "its mean over the best single scale's (time-outs at the limit). Wall time: "
            f"{_wall_time(_times(history), 'exp1_history_phase_lengths')}.\n\n",
            _table(_beside_header(["A 6 h, B 3 h", "A 3 h, B 6 h"]), rows), "\n",
            "The predictions of docs/fidelity-why.md (\"the phase test\"), written before the run: (F1) 3 h of A and "
            f"6 h of B below {halfway}: {c1}, so (F1) {_verdict(f1)}; (F2) 6 h of A and 3 h of B "
            f"above it: {c2}, so (F2) {_verdict(f2)}.\n\n"]


LAST_COMMIT_SIDE_AT_LEAST = 0.9  # the last commit's trap test: a timed-out trial 0's share on the start's side


def last_commit_verdict(rows, side=LAST_COMMIT_SIDE_AT_LEAST, margin=TRAP_MARGIN, exceptions=TRAP_EXCEPTIONS):
    """The last commit's trap test's prediction (docs/fidelity-why.md): at every seed where
    trial 0 timed out, (1) it spent at least `side` of its steps on the start's side, and
    (2) at all of them but at most `exceptions`, the median over the drives the large
    scale led there lies below the start's side's by more than `margin` (trap_verdict).
    rows: {seed: (trial 0 timed out, its share on the start's side, the side's median, the
    led drives' median)}. (predicted seeds, first part held, second part held): both None
    when no seed is predicted."""
    seeds = sorted(s for s, r in rows.items() if r[0])
    if not seeds:
        return seeds, None, None
    first = all(rows[s][1] >= side for s in seeds)
    _, second = trap_verdict({s: (r[0], r[2], r[3]) for s, r in rows.items()}, margin, exceptions)
    return seeds, first, second


def last_commit_test(results):
    """The last commit's trap test (the history_last_commit stage): whether the profile's
    multiscale agent fails in Env 4 where its large scale's stored preplay misreads the map
    at the preplay's horizon, as e97aea1's large scale does."""
    from . import fidelity_why as why
    files = _map_reading_files(results, "history_last_commit")
    if files is None:
        return []
    far_m = HORIZONS_M[-1]
    far, world, trials = _stored_preplay(*files, far_m, True)
    near = _stored_preplay(*files, None, True)[0]
    with load(Path(files[0])) as res:
        where = {(v, seed): (steps, out, side) for v, seed, _, i, steps, out, _, side, _, _
                 in why.where_trials(res, "env4_occluded_goal") if i == 0}
        variant = next(iter(dict.fromkeys(res.trials.variant)))
        check = repeat_check(res.trials, results / "loops", "path_efficiency", "loop_detector_final",
                             "These trials repeat the loops study's full-size trials of the same seeds (its code, "
                             "commit 41d995f's)")
    here = results / "history"
    med, fmt = _nanmedian, lambda x: "-" if not np.isfinite(x) else f"{x:.2f}"  # noqa: E731
    rows, table = {}, []
    for key, c in sorted(far.items(), key=lambda kv: kv[0][1]):
        seed = key[1]
        steps, out, side = where[key]
        rows[seed] = (out, side, med(c["start"]), med(c["drives"]))
        table.append([str(seed), str(steps), "yes" if out else "no",
                      "yes" if out else "no (trial 0 reached the goal)", _pct(side),
                      f"{len(c['drives'])} of {c['start_drives']}", fmt(rows[seed][2]), fmt(rows[seed][3]),
                      fmt(rows[seed][2] - rows[seed][3]), fmt(med(near[key]["start"])),
                      fmt(med(near[key]["drives"])), f"{c['map_error']:.1g}"])
    seeds, first, second = last_commit_verdict(rows)
    if first is None:
        said = "no seed was predicted"
    else:
        said = (f"the first part {'held' if first else 'did not hold'} and the second "
                f"{'held' if second else 'did not hold'} (the predicted seeds: {', '.join(map(str, seeds))})")
    at = f"{far_m:g} m"
    return ["#### The last commit's trap test\n\n",
            "From `scripts/fidelity --stage history_last_commit` (the history study's code; the finals' name, so "
            f"the finals' mappings): `{variant}`, the profile as the authors' last commit has it, its multiscale "
            "agent's first three Env 4 trials (first attempts) at root seeds "
            f"{', '.join(map(str, sorted(rows)))}, with their decisions, the maps after goal discovery and the "
            "networks. Each seed: trial 0's steps, whether it timed out, its share of steps on the start's side "
            "of the wall's line; of its drives on the start's side, those the large scale led (the decision's "
            "dominant scale); the large scale's stored-preplay rank correlation (as in the stored-preplay test) "
            f"with the map read {at} ahead, the preplay's horizon: its median over the start's side's cells and "
            "over the cells of those drives (once per drive), and how far the second lies below the first; "
            f"beside them, not predicted, the same two medians with the map read {why.MAP_AHEAD_M:g} m ahead; "
            "and the map check. Wall time: "
            f"{_wall_time(_times(here), 'exp1_history_last_commit')}, and "
            f"{_wall_time(_times(here), 'exp1_history_last_commit_networks')} for `msnav map`.{check}\n\n",
            _table(["seed", "trial 0's steps", "timed out", "predicted", "start's side",
                    "start's-side drives the large scale led", f"start's side, {at}", f"their cells, {at}",
                    "below the side by", f"start's side, {why.MAP_AHEAD_M:g} m",
                    f"their cells, {why.MAP_AHEAD_M:g} m", "map check"], table), "\n",
            "The prediction of docs/fidelity-why.md (\"the last commit's trap test\"), written before the run: at "
            f"every predicted seed, (1) trial 0 spends at least {_pct(LAST_COMMIT_SIDE_AT_LEAST)} of its steps on "
            f"the start's side, and (2) at all of them but at most {TRAP_EXCEPTIONS}, the led drives' median at "
            f"{at} lies below the side's by more than {TRAP_MARGIN:g}; {said}.\n\n"]


NAVIGATED_BELOW = 0.5  # an episode that explores for less than this share of its steps navigated
EXPLORING_BINS = (0.0, 0.1, 0.5, 0.9, 1.0)  # the table's bins of an episode's exploring share
EPISODE_STAGES = FULL_STAGES + ("top_two",)  # the full-size Experiment 2 files


def episode_kinds(trials):
    """Experiment 2's scored single-scale episodes (first attempts, not failed; time-outs
    count at the limit) split by their share of steps exploring: {(variant, strategy):
    {seed: (episodes, navigated, mean steps of the navigated ones, of the others, of all,
    episodes per EXPLORING_BINS bin)}}. Navigated: exploring for under NAVIGATED_BELOW."""
    t = trials[(trials["index"] >= study.FIRST_SCORED_EPISODE) & (trials.attempt == 0) & ~trials.failed &
               trials.strategy.isin(study.SINGLE)]
    out = {}
    for (variant, strategy, seed), g in t.groupby(["variant", "strategy", "root_seed"], sort=False):
        share = (g.exploring_steps / g.steps).to_numpy()
        nav = share < NAVIGATED_BELOW
        steps = g.steps.to_numpy(dtype=float)
        bins = np.histogram(share, bins=list(EXPLORING_BINS[:-1]) + [EXPLORING_BINS[-1] + 1e-9])[0]
        out.setdefault((variant, strategy), {})[int(seed)] = (
            len(g), int(nav.sum()), float(steps[nav].mean()) if nav.any() else np.nan,
            float(steps[~nav].mean()) if (~nav).any() else np.nan, float(steps.mean()), bins)
    return out


def episode_kinds_section(results):
    """The single scales' Experiment 2 episodes, navigated or explored, pooled over the
    full-size files' seeds."""
    import pandas as pd
    kind = "policy_learning"
    tables = []
    for stage in EPISODE_STAGES:
        for path in stage_files(results, kind, stage):
            with load(path) as res:
                tables.append(res.trials)
    if not tables:
        return []
    kinds = episode_kinds(pd.concat(tables, ignore_index=True))
    rows = []
    for (variant, strategy), per_seed in sorted(kinds.items(), key=lambda kv: (kv[0][0], study.SINGLE.index(kv[0][1]))):
        cells = list(per_seed.values())
        n = sum(c[0] for c in cells)
        nav = sum(c[1] for c in cells)
        steps_nav = sum(c[1] * c[2] for c in cells if c[1]) / nav if nav else np.nan
        steps_other = sum((c[0] - c[1]) * c[3] for c in cells if c[0] > c[1]) / (n - nav) if n > nav else np.nan
        bins = sum(c[5] for c in cells)
        rows.append([variant, strategy, str(n)] + [str(int(b)) for b in bins] +
                     [_pct(nav / n), _spread([100 * c[1] / c[0] for c in cells]), _steps(steps_nav),
                      _steps(steps_other),
                      _steps(sum(c[0] * c[4] for c in cells) / n)])
    lows = [f"{100 * a:.0f}-{100 * b:.0f}%" for a, b in zip(EXPLORING_BINS[:-1], EXPLORING_BINS[1:])]
    return ["### Experiment 2: the single scales' episodes, navigated or explored\n\n",
            "Each single-scale agent's scored episodes (episodes "
            f"{study.FIRST_SCORED_EPISODE} on, first attempts, time-outs counted at the limit) over the full-size "
            "files' root seeds, by the share of the episode's steps taken exploring (no valid scale, a loop "
            "escape, or the as-coded cooldown's lock-out); an episode that explores for less than "
            f"{100 * NAVIGATED_BELOW:.0f}% of its steps is counted as navigated. The mean steps of the navigated "
            "episodes, of the others, and of all; the navigated share also per seed, as median [min, max] over "
            "the seeds.\n\n",
            _table(["variant", "strategy", "episodes"] + [f"exploring {b}" for b in lows] +
                   ["navigated", "navigated per seed (%)", "steps: navigated", "steps: the others", "steps: all"],
                   rows), "\n"]


def _steps(x):
    return "-" if not np.isfinite(x) else f"{x:.0f}"


FIRST_TURN_CARRIED, FIRST_TURN_RESET = "authors_code", "authors_without_episode_activity"
FIRST_TURN_FROZEN = "authors_without_exploit_adjacency"  # the first_turn_stdp stage's
FIRST_TURN_MOST, FIRST_TURN_FEW = 0.5, 0.25  # the predictions' shares (docs/fidelity-why.md)
FIRST_TURN_PREDICTED = {FIRST_TURN_CARRIED: "most", FIRST_TURN_RESET: "few", FIRST_TURN_FROZEN: "few"}


def first_turn_verdict(turns):
    """The first-turn tests' predictions: every strategy at every seed turns away in more
    than FIRST_TURN_MOST of its episodes under the variant predicted "most", and in at most
    FIRST_TURN_FEW under those predicted "few". turns: {(variant, seed, strategy): (n,
    away)}. {variant: held, or None without rows}."""
    holds = {"most": lambda share: share > FIRST_TURN_MOST, "few": lambda share: share <= FIRST_TURN_FEW}
    out = {}
    for variant, predicted in FIRST_TURN_PREDICTED.items():
        cells = [(n, k) for (v, _, _), (n, k) in turns.items() if v == variant and n]
        out[variant] = None if not cells else all(holds[predicted](k / n) for n, k in cells)
    return out


def first_turn_section(results):
    """The first-turn test: each strategy's share of exploiting episodes whose first
    decision turned away from the goal, with and without the carried-over layer."""
    from . import fidelity_why as why
    import pandas as pd
    paths = stage_files(results, "policy_learning", "first_turn")
    if not paths:
        return []
    turns, tables = {}, []
    for path in paths + stage_files(results, "policy_learning", "first_turn_stdp"):
        with load(path) as res:
            turns.update(why.first_turns(res))
            tables.append(res.trials)
    t = pd.concat(tables, ignore_index=True)
    first = t[(t.attempt == 0) & ~t.failed & (t["index"] >= 1)]
    explored = first.groupby(["variant", "root_seed", "strategy"]).apply(
        lambda g: g.exploring_steps.sum() / g.steps.sum())
    means = first.groupby(["variant", "root_seed", "strategy"]).steps.mean()
    episodes = int(t["index"].max())
    variants = [v for v in FIRST_TURN_PREDICTED if any(k[0] == v for k in turns)]
    strategies = [s for s in study.SINGLE + (study.MULTI,) if any(k[2] == s for k in turns)]
    seeds = sorted({k[1] for k in turns})
    rows = []
    for variant in variants:
        for seed in seeds:
            cells = []
            for st in strategies:
                n, k = turns.get((variant, seed, st), (0, 0))
                key = (variant, seed, st)
                cells.append("-" if not n else f"{k} of {n} ({_pct(explored.get(key, np.nan))}; "
                                               f"{means.get(key, np.nan):.0f})")
            rows.append([variant, str(seed)] + cells)
    verdict = first_turn_verdict(turns)
    said = "; ".join(f"under `{v}`, " + ("not run" if verdict[v] is None else "it held" if verdict[v] else
                                         "it did not hold") for v in variants)
    return ["#### The first-turn test\n\n",
            "The prediction of docs/fidelity-why.md (\"the first decision of an episode turns away from the "
            "goal\"), written before the run: under `" + FIRST_TURN_CARRIED + "`, for every strategy at every "
            f"seed, the first decision of an exploiting episode turns away from the goal (its drive heads more "
            f"than {why.AWAY_DEG:g} degrees off the bearing to the goal) in more than "
            f"{100 * FIRST_TURN_MOST:.0f}% of the episodes; under `{FIRST_TURN_RESET}` (the place-cell layer "
            f"reset at each episode's start), in at most {100 * FIRST_TURN_FEW:.0f}%; and, the second test, "
            f"written before its run (\"Which part of the carried layer turns the first decision\"): under "
            f"`{FIRST_TURN_FROZEN}` (the adjacency frozen while exploiting) in at most "
            f"{100 * FIRST_TURN_FEW:.0f}% too. From `scripts/fidelity --stage first_turn` and `--stage "
            f"first_turn_stdp` (the same trials: Experiment 2, one run of {episodes + 1} episodes with paths, "
            f"first attempts; episodes 1-{episodes}). Each cell: the episodes whose first decision turned "
            "away, of those run; in "
            "brackets the share of the episodes' steps taken exploring, and their mean steps. Wall times: "
            f"{_wall_time(_times(results), 'exp2_first_turn')} and "
            f"{_wall_time(_times(results), 'exp2_first_turn_stdp')}.\n\n",
            _table(["variant", "seed"] + strategies, rows), "\n", f"The prediction: {said}.\n\n"]


NEAR_GOAL_M = 4.0  # the prediction's radius about the goal's centre
NEAR_GOAL_PREDICTED = ("medium", "large")  # the scales the prediction names


def near_goal_verdict(lock_outs, scales=NEAR_GOAL_PREDICTED, radius=NEAR_GOAL_M):
    """The near-goal test's prediction: for each of `scales` at every seed, most locked-out
    episodes begin their lock-out within `radius` of the goal. lock_outs: {(variant, seed,
    strategy): (episodes, distances)}. A seed where a named scale was never locked out has
    nothing to test; None when no seed has."""
    cells = [d for (_, _, st), (_, d) in lock_outs.items() if st in scales and d]
    if not cells:
        return None
    return all(2 * sum(x <= radius for x in d) > len(d) for d in cells)


def _lock_outs(path):
    """A policy-learning file's lock-outs (fidelity_why.lock_outs) and its last episode."""
    from . import fidelity_why as why
    with load(path) as res:
        return why.lock_outs(res), int(res.trials["index"].max())


def _by_scale(found):
    """The items of {(variant, seed, strategy): ...} by variant, seed, then scale."""
    return sorted(found.items(), key=lambda kv: (
        kv[0][0], kv[0][1], study.SINGLE.index(kv[0][2]) if kv[0][2] in study.SINGLE else 9))


def near_goal_section(results):
    """The near-goal test: where each single scale's lock-out begins, seed by seed."""
    from . import fidelity_why as why
    path = merged_file(results, "policy_learning", "near_goal")
    if path is None:
        return []
    found, episodes = _lock_outs(path)
    found = {key: (n, [d for d, _ in onsets]) for key, (n, onsets) in found.items()}
    rows = []
    for (variant, seed, strategy), (n, d) in _by_scale(found):
        near = sum(x <= NEAR_GOAL_M for x in d)
        rows.append([variant, str(seed), strategy, str(n), str(len(d)), str(near),
                     "-" if not d else f"{np.median(d):.1f} m"])
    held = near_goal_verdict(found)
    said = ("not tested (no named scale was locked out)" if held is None else
            "it held" if held else "it did not hold")
    return ["#### Where a lone scale is locked out\n\n",
            "The prediction of docs/fidelity-why.md (\"where a lone scale is locked out once the first turn is "
            "gone\"), written before the run: with the place-cell layer reset, for the "
            f"{' and the '.join(NEAR_GOAL_PREDICTED)} scale at every seed, most locked-out exploiting episodes "
            f"begin their lock-out within {NEAR_GOAL_M:g} m of the goal's centre. From `scripts/fidelity --stage "
            f"near_goal` (Experiment 2, one run of {episodes + 1} episodes with paths, first attempts; episodes "
            f"1-{episodes}). An episode is locked out when it ends with at least {why.LOCKED_OUT_STEPS} steps no "
            "scale led; its lock-out begins at the step after the last one a scale led.\n\n",
            _table(["variant", "seed", "strategy", "episodes", "locked out", f"of those, within {NEAR_GOAL_M:g} m",
                    "median distance at the onset"], rows), "\n", f"The prediction: {said}.\n\n"]


REVERSALS_MOST = ("large",)  # the scales predicted to end most lock-outs in reversals
REVERSALS_FEW = ("small",)   # those predicted to end at most half of them so
REVERSALS_AT_LEAST = 5       # reversals among the last decisions' turns that make an ending in reversals


def reversals_verdict(lock_outs, most=REVERSALS_MOST, few=REVERSALS_FEW, at_least=REVERSALS_AT_LEAST):
    """The reversals test's prediction: at every seed, most locked-out episodes of the
    scales in `most` end in reversals (at least `at_least` of their last decisions' turns
    turn back), and at most half of those of the scales in `few`. lock_outs: {(variant,
    seed, strategy): (episodes, [(distance, (turns, reversals))])}. A seed where a named
    scale was never locked out has nothing to test; None when no seed has."""
    held = []
    for (_, _, strategy), (_, onsets) in lock_outs.items():
        if not onsets or strategy not in most + few:
            continue
        ending = sum(r >= at_least for _, (_, r) in onsets)
        held.append(2 * ending > len(onsets) if strategy in most else 2 * ending <= len(onsets))
    return all(held) if held else None


def reversals_section(results):
    """The reversals test: how each single scale's lock-outs end, seed by seed."""
    from . import fidelity_why as why
    path = merged_file(results, "policy_learning", "reversals")
    if path is None:
        return []
    found, episodes = _lock_outs(path)
    rows = []
    for (variant, seed, strategy), (n, onsets) in _by_scale(found):
        ending = sum(r >= REVERSALS_AT_LEAST for _, (_, r) in onsets)
        rows.append([variant, str(seed), strategy, str(n), str(len(onsets)), str(ending),
                     "-" if not onsets else f"{np.median([r for _, (_, r) in onsets]):.0f}",
                     "-" if not onsets else f"{np.median([d for d, _ in onsets]):.1f} m"])
    held = reversals_verdict(found)
    said = ("not tested (no named scale was locked out)" if held is None else
            "it held" if held else "it did not hold")
    turns = why.LAST_DECISIONS - 1
    return ["#### How a lone scale trips the loop detector\n\n",
            "The prediction of docs/fidelity-why.md (\"how a lone scale trips the loop detector near the goal\"), "
            f"written before the run: with the place-cell layer reset, for the {_and(list(REVERSALS_MOST))} scale "
            "at every seed, most locked-out exploiting episodes end in reversals, and for the "
            f"{_and(list(REVERSALS_FEW))} scale at every seed, at most half of them do. From `scripts/fidelity "
            f"--stage reversals` (Experiment 2, one run of {episodes + 1} episodes with paths, first attempts; "
            f"episodes 1-{episodes}). A decision is one drive (the steps a scale led, cut into pieces of the "
            "profile's decision steps), its heading the circular mean over the drive; a locked-out episode "
            f"(as in the near-goal test) ends in reversals when at least {REVERSALS_AT_LEAST} of the {turns} "
            f"turns between its last {why.LAST_DECISIONS} decisions before the lock-out exceed "
            f"{why.REVERSAL_DEG:g} degrees.\n\n",
            _table(["variant", "seed", "strategy", "episodes", "locked out", "of those, ending in reversals",
                    f"median reversals of {turns}", "median distance from the goal at the onset"], rows), "\n",
            f"The prediction: {said}.\n\n"]


WEAKEST_PREDICTED = ("large",)  # the scales whose reversing decisions the prediction names
WEAKEST_FACTOR = 0.5  # their median weakest prediction is below this x the other decisions'


def reversal_decisions_verdict(found, scales=WEAKEST_PREDICTED, factor=WEAKEST_FACTOR):
    """The decisions test's prediction: for each of `scales` at every seed with reversing
    decisions, their median weakest prediction is below `factor` x that of the other
    decisions. found: {(variant, seed, strategy): (reversing, other)} (fidelity_why.
    reversal_decisions). None when no named scale has a reversing decision."""
    held = [np.nanmedian(rev) < factor * np.nanmedian(other)
            for (_, _, strategy), (rev, other) in found.items() if strategy in scales and rev and other]
    return all(held) if held else None


def reversal_decisions_section(results):
    """The decisions test: how the reversing decisions' predictions differ, seed by seed."""
    from . import fidelity_why as why
    here = results / "decisions"
    path = merged_file(here, "policy_learning", "reversal_decisions")
    if path is None:
        return []
    with load(path) as res:
        found = why.reversal_decisions(res)
        mine = res.trials
    rows = []
    for (variant, seed, strategy), (rev, other) in _by_scale(found):
        med = lambda x: "-" if not x else f"{np.nanmedian(x):.2f}"  # noqa: E731
        ratio = "-" if not rev or not other else f"{np.nanmedian(rev) / np.nanmedian(other):.2f}"
        rows.append([variant, str(seed), strategy, str(len(rev)), med(rev), str(len(other)), med(other), ratio])
    held = reversal_decisions_verdict(found)
    said = ("not tested (no named scale had a reversing decision)" if held is None else
            "it held" if held else "it did not hold")
    check = repeat_check(mine, results, "policy_learning", "reversals",
                         "Its episodes repeat the reversals stage's, computed by the main study's older code")
    return ["#### The decisions behind the reversals\n\n",
            "The prediction of docs/fidelity-why.md (\"what the reversing decisions read\"), written before the "
            f"run: for the {_and(list(WEAKEST_PREDICTED))} scale at every seed, the reversing decisions' median "
            f"weakest prediction is below {WEAKEST_FACTOR:g} x the other decisions'. From `scripts/fidelity --stage "
            "reversal_decisions` (the reversals test's episodes again, with each decision's Q values and "
            "predictions kept, `decisions: true`; `results/fidelity/decisions/`). A decision's weakest prediction "
            "is the smallest of its eight preplayed predictions' sums over their median; a reversing decision is "
            f"one of the last {why.LAST_DECISIONS} drives before a lock-out that turns more than "
            f"{why.REVERSAL_DEG:g} degrees from the drive before it, and the other decisions are the drives not "
            f"among the last {why.LAST_DECISIONS} before a lock-out.{check}\n\n",
            _table(["variant", "seed", "strategy", "reversing decisions", "their median weakest prediction",
                    "other decisions", "theirs", "reversing / other"], rows), "\n",
            f"The prediction: {said}.\n\n"]


RANDOM_WALK_VARIANT = "authors_never_exploiting"  # the random_walk stage's variant (stages.RANDOM_WALK)
RANDOM_WALK_BASE = "authors_code"  # the variant whose single-scale means the test reads
RANDOM_WALK_FACTOR = 1.25  # the prediction: each of those means within this factor of the walk's


def walk_means(trials, kind):
    """{view: {(world, seed): (mean steps, trials, time-outs)}}: the walk's single-scale
    trials pooled (Experiment 2: the scored episodes), per view (study.views)."""
    ok = trials[~trials.failed & trials.strategy.isin(study.SINGLE)]
    if kind == "policy_learning":
        ok = ok[ok["index"] >= study.FIRST_SCORED_EPISODE]
    out = {}
    for view, rows in study.views(ok).items():
        for (world, seed), g in rows.groupby(["world", "root_seed"], sort=True):
            out.setdefault(view, {})[(world, int(seed))] = (float(g.steps.mean()), len(g), int(g.timed_out.sum()))
    return out


def random_walk_verdict(walk, base, factor=RANDOM_WALK_FACTOR):
    """The random-walk test's prediction: at every seed and in every view, each single
    scale's mean under the base lies within `factor` of the walk's pooled mean. walk:
    {view: {seed: mean}}; base: {view: {seed: {strategy: mean}}}. None when no seed of the
    walk has the base beside it."""
    ratios = [base[view][seed][s] / mean for view, seeds in walk.items() for seed, mean in seeds.items()
              if seed in base.get(view, {}) for s in study.SINGLE if s in base[view][seed]]
    return all(1 / factor <= r <= factor for r in ratios) if ratios else None


def random_walk_section(results):
    """The random-walk test (Experiment 2) and its Experiment 1 reference: the walk that
    never finds a valid scale beside authors_code's finals and the paper's means."""
    parts = []
    finals = {k: stage_files(results, k, "final") for k in SHORT}
    for kind in ("policy_learning", "path_efficiency"):
        path = merged_file(results, kind, "random_walk")
        if path is None or not finals[kind]:
            continue
        with load(path) as res:
            walk = walk_means(res.trials, kind)
        base = _claims_of(results, kind, ("final",))
        if kind == "policy_learning":
            parts.extend(_random_walk_exp2(walk, base))
        else:
            parts.extend(_random_walk_exp1(walk, base))
    if not parts:
        return []
    return ["#### The random walk\n\n",
            f"`scripts/fidelity --stage random_walk` runs `{RANDOM_WALK_VARIANT}`: `{RANDOM_WALK_BASE}` with its "
            "validity threshold above the reward clamp, so no scale is ever valid and every decision falls back "
            "to an exploration segment; everything else is the profile's (speeds, goal, time limit, protocol). "
            "It runs the three single scales, each a walk on its own seeds, under the finals' name at the finals' "
            "root seeds, and the walk's mean at a seed pools its three scales' trials.\n\n"] + parts


def _random_walk_exp2(walk, base):
    rows, by_view = [], {}
    for view in ("at_limit", "successes"):
        for (_, seed), (mean, n, timeouts) in sorted(walk.get(view, {}).items(), key=lambda kv: kv[0][1]):
            got = base.get(view, {}).get(RANDOM_WALK_BASE, {}).get(seed)
            if got is None:
                continue
            by_view.setdefault(view, {})[seed] = mean
            means = got["means"]
            cells = [f"{means[s]:.0f} ({means[s] / mean:.2f})" for s in study.SINGLE]
            rows.append([VIEW_TITLE[view].split(" (")[0], str(seed), f"{mean:.0f} ({n}, {timeouts} t/o)"] + cells +
                        [f"{means[study.MULTI]:.0f} ({means[study.MULTI] / mean:.2f})"])
    if not rows:
        return []
    base_means = {view: {seed: base[view][RANDOM_WALK_BASE][seed]["means"] for seed in seeds}
                  for view, seeds in by_view.items()}
    held = random_walk_verdict(by_view, base_means)
    said = "it held" if held else "it did not hold"
    paper_ratio = ""
    if "successes" in by_view:
        ref = float(np.median(list(by_view["successes"].values())))
        paper_ratio = ("The paper's means (the authors' analysis counts successes only) over the walk's "
                       "successes-only mean (its median over the seeds): " +
                       ", ".join(f"{s} {paper.POLICY_MEANS[s] / ref:.2f}" for s in (*study.SINGLE, study.MULTI)) +
                       ".\n\n")
    return [f"{TITLE['policy_learning']}: the prediction of docs/fidelity-why.md (\"the random-walk test\"), "
            f"written before the run: at every seed, each single scale's mean under `{RANDOM_WALK_BASE}` (the "
            f"finals' file, episodes {study.FIRST_SCORED_EPISODE} on) lies within a factor of "
            f"{RANDOM_WALK_FACTOR:g} of the walk's, in both views. The walk: one run of 51 episodes per scale, a "
            "timed-out episode replaced as in the finals. Each cell: the mean steps and, in brackets, its ratio to "
            "the walk's at that seed; the walk's cell gives its episodes and time-outs.\n\n",
            _table(["view", "seed", "walk", *study.SINGLE, f"{study.MULTI} (not predicted)"], rows), "\n",
            f"The prediction: {said}.\n\n", paper_ratio]


def _random_walk_exp1(walk, base):
    at_limit = walk.get("at_limit", {})
    ours = base.get("at_limit", {}).get(RANDOM_WALK_BASE, {})
    rows = []
    for world in sorted({w for w, _ in at_limit}):
        seeds = sorted(s for w, s in at_limit if w == world)
        walks = [at_limit[(world, s)][0] for s in seeds]
        ref = float(np.median(walks))
        n = sum(at_limit[(world, s)][1] for s in seeds)
        timeouts = sum(at_limit[(world, s)][2] for s in seeds)
        cells = []
        for s in (*study.SINGLE, study.MULTI):
            mine = _spread([ours[seed][world]["means"].get(s, np.nan) for seed in seeds if world in ours.get(seed, {})])
            given = paper.PATH_EFFICIENCY.get(world, {}).get(s)
            cells.append(f"{mine}; paper {'-' if given is None else f'{given:.0f} ({given / ref:.2f})'}")
        rows.append([_short_world(world), f"{_spread(walks)} ({n}, {timeouts} t/o)"] + cells)
    if not rows:
        return []
    return [f"{TITLE['path_efficiency']}, a reference with no prediction: the walk in each world (10 trials per "
            "scale, first attempts, time-outs counted at the limit), its mean as median [min, max] over the seeds "
            f"with its trials and time-outs; beside it `{RANDOM_WALK_BASE}`'s finals' means over the same seeds, "
            "and the paper's mean with, in brackets, its ratio to the walk's median.\n\n",
            _table(["world", "walk", *study.SINGLE, study.MULTI], rows), "\n"]


# The two versions of the authors' exploitation code that the study has run at full size:
# the branch's last commit (the profile), and the commit that sets up the 51-episode runs,
# whose driver has no scale cooldown (docs/experiments.md, "The code's history").
CODE_VERSIONS = (("528c940", "authors_code"), ("72b9ef4", "authors_without_scale_cooldown"))
VERSIONS_SETUP = "42ce5e9"  # the commit that sets up the saved 51-episode runs, on 72b9ef4's driver


def between(paper_mean, a, b):
    """Whether paper_mean lies between a and b, either way round (the ends included)."""
    return min(a, b) <= paper_mean <= max(a, b)


def code_history_section(results):
    """Experiment 2 under the code before and after the scale cooldown entered it (the
    finals' and the key stage's files) beside the paper's means, seed by seed."""
    claims = _claims_of(results, "policy_learning", ("final", "key"))
    if not all(v in claims.get("at_limit", {}) for _, v in CODE_VERSIONS):
        return []
    rows = []
    for view in ("at_limit", "successes"):
        after, before = (claims.get(view, {}).get(v, {}) for _, v in CODE_VERSIONS)
        seeds = sorted(set(after) & set(before))
        for s in (*study.SINGLE, study.MULTI):
            given = paper.POLICY_MEANS[s]
            inside = sum(between(given, after[k]["means"][s], before[k]["means"][s]) for k in seeds)
            rows.append([VIEW_TITLE[view].split(" (")[0], s, f"{given:.0f}",
                         _spread([after[k]["means"][s] for k in seeds]),
                         _spread([before[k]["means"][s] for k in seeds]), f"{inside} of {len(seeds)}"])
    (new, after_v), (old, before_v) = CODE_VERSIONS
    return ["#### The code's history: before and after the scale cooldown\n\n",
            f"The scale cooldown entered the authors' code at its branch's second-last commit ({new}), after the "
            f"commit that sets up the saved 51-episode runs ({VERSIONS_SETUP}), whose driver is {old}'s, the last "
            "without the cooldown (docs/experiments.md, \"The code's history\"). The study has run both at full size: "
            f"`{after_v}` is {new}'s code, and `{before_v}` is {old}'s (both with msnav's loop counting). Mean "
            f"steps over episodes {study.FIRST_SCORED_EPISODE} on, median [min, max] over the seeds both ran, and "
            "the seeds at which the paper's mean lies between the two versions' means.\n\n",
            _table(["view", "strategy", "paper", f"{new} (`{after_v}`)", f"{old} (`{before_v}`)",
                    "paper between them"], rows), "\n"]


def _seal_cache_keys():
    """Read the code each disk_cached function of this module rests on now, at the end of
    its import: inspect reads source from the file on disk, so read later, during a long
    report whose module file has been edited since, it would key a result by code that is
    not the code that computed it."""
    for seal in _CACHED:
        seal()


_seal_cache_keys()
