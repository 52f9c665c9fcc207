"""Tests of scripts/analyze.py on synthetic msnav result files of format versions 1
and 2 (and on real smoke results when MSNAV_BIN names the msnav executable).

Run from the repository root:
    /usr/bin/python3 -m unittest discover -s tests/python -v

Every analysis runs the script as a subprocess with Debian's python, as a user would;
they all start together (in parallel) when the first test needs one, and the tests read
their outputs.
The expected numbers are computed here independently: by hand, with scipy.stats
(f_oneway, tukey_hsd) and from the HDF5 file read directly with h5py.
"""

import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest
from concurrent.futures import ThreadPoolExecutor
from itertools import combinations
from pathlib import Path

import h5py
import numpy as np
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parent))
import msnav_synthetic as syn  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "scripts" / "analyze.py"
PYTHON = "/usr/bin/python3"
LABELS = {"small": "Small Scale", "medium": "Medium Scale", "large": "Large Scale",
          "multiscale": "Multiscale"}
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

TMP = None
_RUNS = {}  # name -> (CompletedProcess, results path, output dir), filled by runs()


def run_analyze(path, out=None, extra=()):
    cmd = [PYTHON, str(SCRIPT), str(path)] + ([] if out is None else ["--out", str(out)])
    # a hang guard, not a timing check: the runs share the CPU with each other (runs() starts them together)
    # and, on a loaded machine, with whatever else runs, so it allows far more than a run alone takes
    return subprocess.run(cmd + list(extra), capture_output=True, text=True, timeout=1200)


# ----------------------------------------------------------------------------
# Synthetic inputs
# ----------------------------------------------------------------------------

def make_inputs(tmp):
    """Writes every synthetic file; returns {name: (results path, out dir or None)}."""
    tmp.mkdir()
    rng = np.random.default_rng(20261213)
    files = {}

    # Path efficiency: known generating means/SDs; a timed-out trial, failed trials;
    # env2 medium has zero variance (Welch undefined); custom_corridor has too few
    # trials of "large" for any comparison.
    pe = {"env1_open": {s: syn.gamma_steps(rng, m, sd, 20) for s, m, sd in
                        [("small", 1605, 500), ("medium", 480, 120), ("large", 547, 150),
                         ("multiscale", 532, 60)]},
          "env2_one_obstacle": {"small": syn.gamma_steps(rng, 2327, 700, 20),
                                "medium": np.full(20, 1500),
                                "large": syn.gamma_steps(rng, 2273, 400, 20),
                                "multiscale": syn.gamma_steps(rng, 686, 90, 20)},
          "custom_corridor": {"small": syn.gamma_steps(rng, 900, 200, 12),
                              "large": syn.gamma_steps(rng, 700, 100, 2)}}
    pe["env1_open"]["small"][3] = 28125  # the time limit
    path = tmp / "pe.h5"
    syn.write_path_efficiency(
        path, pe, timed_out={("env1_open", "small", 3)},
        failed={("env1_open", "large", 0), ("env1_open", "multiscale", 7),
                ("custom_corridor", "large", 1)},
        maps={"env1_open", "env2_one_obstacle"})
    files["pe"] = (path, tmp / "pe_out")

    # The hand-derived case: F = 27, p = 0.001 exactly (see HandDerived).
    path = tmp / "hand.h5"
    syn.write_path_efficiency(path, {"env1_open": {"small": [1, 2, 3], "medium": [4, 5, 6],
                                                   "large": [7, 8, 9]}}, maps=False)
    files["hand"] = (path, tmp / "hand_out")

    # Policy learning, the paper's design: 4 strategies x 5 runs x 51 episodes.
    pl = {}
    for s, m, sd in [("small", 4301, 6180), ("medium", 1788, 1500), ("large", 1438, 1200),
                     ("multiscale", 738, 555)]:
        a = syn.gamma_steps(rng, m, sd, (5, 51))
        a[:, 0] = rng.integers(8000, 20000, 5)   # naive exploration
        a[:, 1:6] *= 2                           # still learning
        pl[s] = a
    path = tmp / "pl.h5"
    syn.write_policy_learning(path, pl, timed_out={("small", 1, 10), ("large", 3, 2)},
                              failed={("medium", 2, 30), ("small", 0, 3)})
    files["pl"] = (path, tmp / "pl_out")

    # Policy learning with fewer episodes: 20 (window 6..19) and 4 (window 1..3).
    path = tmp / "pl20.h5"
    pl20 = {"small": syn.gamma_steps(rng, 900, 300, (3, 20)),
            "multiscale": syn.gamma_steps(rng, 500, 100, (3, 20))}
    syn.write_policy_learning(path, pl20, trajectories=False, maps=False)
    files["pl20"] = (path, tmp / "pl20_out")
    smoke_dir = tmp / "smoke_like"
    smoke_dir.mkdir()
    path = smoke_dir / "pl4.h5"  # analysed without --out: the default directory
    syn.write_policy_learning(path, {"medium": syn.gamma_steps(rng, 900, 300, (1, 4)),
                                     "multiscale": syn.gamma_steps(rng, 500, 100, (1, 4))},
                              world="custom_corridor")
    files["pl4"] = (path, None)

    # Format version 2: the same trials as pe and pl20, one variant and root seed.
    path = tmp / "pe_v2.h5"
    syn.write_path_efficiency(
        path, pe, timed_out={("env1_open", "small", 3)},
        failed={("env1_open", "large", 0), ("env1_open", "multiscale", 7),
                ("custom_corridor", "large", 1)},
        maps={"env1_open", "env2_one_obstacle"}, version=2)
    files["pe_v2"] = (path, tmp / "pe_v2_out")
    path = tmp / "pl20_v2.h5"
    syn.write_policy_learning(path, pl20, trajectories=False, maps=False, version=2)
    files["pl20_v2"] = (path, tmp / "pl20_v2_out")

    # Version 2, two variants x two root seeds; "fast" seed 3 used the replace protocol.
    path = tmp / "variants.h5"
    syn.write_path_efficiency_v2(path, VARIANT_SLICES, replaced=REPLACED, shared_mapping=True,
                                 maps={"env1_open"})
    files["variants"] = (path, tmp / "variants_out")
    files["variant_fast3"] = (path, tmp / "variant_fast3_out",
                              ["--variant", "fast", "--root-seed", "3"])

    # Which scale led: hand-built dominant arrays (see ScaleLeads, ScaleLeadsPolicyLearning).
    path = tmp / "leads.h5"
    write_leads_file(path)
    files["leads"] = (path, tmp / "leads_out")
    path = tmp / "leads_pl.h5"
    write_leads_policy_file(path)
    files["leads_pl"] = (path, tmp / "leads_pl_out")
    path = tmp / "no_paths.h5"  # as `trajectories: false` writes it: the root attribute 0, no groups
    syn.write_path_efficiency(path, {"env1_open": {"small": [5, 6], "multiscale": [4, 6]}}, trajectories=False,
                              maps=False, attrs={"trajectories": np.int64(0)}, version=2)
    files["no_paths"] = (path, tmp / "no_paths_out")

    # Files to refuse.
    foreign = tmp / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["data"] = np.arange(10)
        f.attrs["kind"] = "path_efficiency"
    files["foreign"] = (foreign, tmp / "foreign_out")
    truncated = tmp / "truncated.h5"
    data = (tmp / "hand.h5").read_bytes()
    truncated.write_bytes(data[: len(data) // 2])
    files["truncated"] = (truncated, tmp / "truncated_out")
    text = tmp / "notes.h5"
    text.write_text("steps,strategy\n12,small\n")
    files["text"] = (text, tmp / "text_out")
    for name, mutate in REFUSAL_MUTATIONS.items():
        path = tmp / f"{name}.h5"
        shutil.copyfile(tmp / "hand.h5", path)
        with h5py.File(path, "r+") as f:
            mutate(f)
        files[name] = (path, tmp / f"{name}_out")
    return files


def _replace_trials(f, drop=None, rows=None):
    table = f["trials"][()]
    if drop:
        names = [n for n in table.dtype.names if n != drop]
        table = np.array(table[names].tolist(), dtype=[(n, table.dtype[n]) for n in names])
    if rows is not None:
        table = table[:rows]
    del f["trials"]
    f.create_dataset("trials", data=table, maxshape=(None,), chunks=(16,))


def set_dominant(path, rows, dominant, leaf="trial", version=2):
    """Gives the groups of `rows` chosen by `dominant` ({(world, strategy, run, index, attempt):
    dominant_scale values}) those values and a trajectory as long; a failed row's group is made."""
    with h5py.File(path, "r+") as f:
        for r in rows:
            key = (r["world"], r["strategy"], r["run"], r["index"], r.get("attempt", 0))
            if key not in dominant:
                continue
            where = syn.trial_group(f.attrs["experiment"], r, leaf, version)
            g = f.require_group(where)
            for name in ("trajectory", "dominant_scale"):
                if name in g:
                    del g[name]
            values = np.array(dominant[key], dtype=np.int8)
            g["trajectory"] = np.zeros((len(values), 3), np.float32)
            g["dominant_scale"] = values


# Scale indices: small 0, medium 1, large 2; -1 exploring.
LEADS_DOMINANT = {
    ("env1_open", "multiscale", 0, 0, 0): [-1, 0, 2, 2],
    ("env1_open", "multiscale", 0, 1, 0): [-1, -1, 1, 1, 1, 2],
    ("env1_open", "multiscale", 0, 2, 0): [0, 0, 0, 0, 0],          # failed: left out
    ("env1_open", "pair", 0, 0, 0): [0, 2],
    ("env1_open", "pair", 0, 1, 0): [-1, 2],
    ("env3_two_obstacles", "multiscale", 0, 0, 0): [1, 1, 1, -1],   # timed out, then replaced
    ("env3_two_obstacles", "multiscale", 0, 0, 1): [2, 2, 2],       # the replacement: not at the limit
    ("env3_two_obstacles", "multiscale", 0, 1, 0): [2, -1],
}


def write_leads_file(path):
    """Version 2, the `replace` protocol in env3; "pair" fuses small and large, "small" one scale."""
    steps = {"env1_open": {"small": [5, 6], "multiscale": [4, 6, 5], "pair": [2, 2]},
             "env3_two_obstacles": {"multiscale": [3, 2]}}
    fused = dict(syn.STRATEGY_SCALES, pair=["small", "large"])
    config = syn.config_yaml("synthetic_pe", "path_efficiency", list(syn.SCALES), ["small", "multiscale", "pair"],
                             version=2, variants=["default"], strategy_scales=fused)
    rows = syn.write_path_efficiency_v2(
        path, {("default", 1): steps}, failed={("default", 1, "env1_open", "multiscale", 2)},
        replaced={("default", 1, "env3_two_obstacles", "multiscale", 0): [4]}, maps=False,
        attrs={"config_yaml": config})
    set_dominant(path, rows, LEADS_DOMINANT)


def write_leads_policy_file(path):
    """Version 1, 2 runs x 8 episodes (window 6..7): every episode before the window led by
    small, so counting one would show; run 1's episode 7 failed."""
    steps = {"medium": np.full((2, 8), 3), "multiscale": np.full((2, 8), 3)}
    rows = syn.write_policy_learning(path, steps, failed={("multiscale", 1, 7)}, maps=False)
    dominant = {("env1_open", "multiscale", run, e, 0): [0, 0, 0] for run in (0, 1) for e in range(8)}
    dominant.update({("env1_open", "multiscale", 0, 6, 0): [1, 1, -1],
                     ("env1_open", "multiscale", 0, 7, 0): [2, 2, 2],
                     ("env1_open", "multiscale", 1, 6, 0): [0, -1, -1]})
    set_dominant(path, rows, dominant, leaf="episode", version=1)


_RNG = np.random.default_rng(7)
VARIANT_SLICES = {(v, rs): {"env1_open": {s: syn.gamma_steps(_RNG, m * k, m * k / 4, 6)
                                          for s, m in (("small", 900), ("multiscale", 60))},
                            "env3_two_obstacles": {s: syn.gamma_steps(_RNG, m * k, m * k / 3, 6)
                                                   for s, m in (("small", 1500), ("multiscale", 700))}}
                  for v, k in (("baseline", 1), ("fast", 2)) for rs in (11, 3)}
REPLACED = {("fast", 3, "env1_open", "small", 2): [28125],
            ("fast", 3, "env3_two_obstacles", "multiscale", 0): [28125, 28131]}

REFUSAL_MUTATIONS = {
    "wrong_type": lambda f: f.attrs.create("file_type", "other-results", dtype=syn.STR),
    "version3": lambda f: f.attrs.__setitem__("format_version", np.int32(3)),
    "v2_header_only": lambda f: f.attrs.__setitem__("format_version", np.int32(2)),
    "no_trials": lambda f: f.__delitem__("trials"),
    "empty_trials": lambda f: _replace_trials(f, rows=0),
    "no_steps": lambda f: _replace_trials(f, drop="steps"),
    "no_world": lambda f: f.__delitem__("worlds/env1_open/walls"),
}
# name -> what the one-line message must say
REFUSALS = {
    "foreign": "file_type is missing", "truncated": "truncated", "text": "not an HDF5 file",
    "wrong_type": "other-results", "version3": "unsupported format_version 3",
    "v2_header_only": "root attribute variant_names is missing", "no_trials": "/trials is missing",
    "empty_trials": "/trials is empty", "no_steps": "steps",
    "no_world": "/worlds/env1_open/walls is missing",
}


def setUpModule():
    global TMP
    TMP = Path(tempfile.mkdtemp(prefix="msnav_analyze_test_"))


def runs():
    """Writes every synthetic file and analyses them all, in parallel, on first use."""
    if not _RUNS:
        files = make_inputs(TMP / "synthetic")
        with ThreadPoolExecutor(max_workers=max(2, os.cpu_count() or 2)) as pool:
            futures = {name: pool.submit(run_analyze, *spec) for name, spec in files.items()}
        for name, (path, out, *_) in files.items():
            _RUNS[name] = (futures[name].result(), path,
                           out if out is not None else path.parent / f"{path.stem}_report")
    return _RUNS


def tearDownModule():
    if TMP is not None:
        shutil.rmtree(TMP, ignore_errors=True)


# ----------------------------------------------------------------------------
# Helpers
# ----------------------------------------------------------------------------

def read_trials(path):
    """/trials read directly: list of dicts with decoded strings."""
    with h5py.File(path, "r") as f:
        table = f["trials"][()]
    rows = []
    for r in table:
        names = table.dtype.names
        rows.append({"world": r["world"].decode(), "strategy": r["strategy"].decode(),
                     "run": int(r["run"]), "index": int(r["index"]), "steps": int(r["steps"]),
                     "timed_out": bool(r["timed_out"]), "failed": bool(r["failed"]),
                     "reached_goal": bool(r["reached_goal"]),
                     "variant": r["variant"].decode() if "variant" in names else "default",
                     "root_seed": int(r["root_seed"]) if "root_seed" in names else 1,
                     "attempt": int(r["attempt"]) if "attempt" in names else 0,
                     "replaced": bool(r["replaced"]) if "replaced" in names else False})
    return rows


def lower_median(values):
    return sorted(values)[(len(values) - 1) // 2]


def welch_by_hand(groups):
    n = np.array([len(g) for g in groups], float)
    m = np.array([np.mean(g) for g in groups])
    v = np.array([np.var(g, ddof=1) for g in groups])
    k = len(groups)
    w = n / v
    mw = (w * m).sum() / w.sum()
    a = (w * (m - mw) ** 2).sum() / (k - 1)
    lam = ((1 - w / w.sum()) ** 2 / (n - 1)).sum()
    b = 1 + 2 * (k - 2) / (k ** 2 - 1) * lam
    return a / b, k - 1, (k ** 2 - 1) / (3 * lam)


def cohen_d_by_hand(a1, a2):
    n1, n2 = len(a1), len(a2)
    sp = math.sqrt(((n1 - 1) * np.var(a1, ddof=1) + (n2 - 1) * np.var(a2, ddof=1)) / (n1 + n2 - 2))
    return (np.mean(a2) - np.mean(a1)) / sp


class Base(unittest.TestCase):
    name = None

    @classmethod
    def setUpClass(cls):
        cls.proc, cls.h5, cls.out = runs()[cls.name]
        if cls.proc.returncode != 0:
            raise AssertionError(f"analyze.py failed on {cls.name}:\n{cls.proc.stderr}")
        cls.doc = json.loads((cls.out / "stats.json").read_text())
        cls.report = (cls.out / "report.md").read_text()
        cls.trials = read_trials(cls.h5)

    def close(self, actual, expected, rel=1e-9, abs_tol=1e-12, msg=None):
        self.assertIsNotNone(actual, msg)
        self.assertTrue(math.isclose(actual, expected, rel_tol=rel, abs_tol=abs_tol),
                        f"{msg or ''}: {actual!r} != {expected!r}")

    def world(self, world):
        return self.doc["worlds_stats"][world]

    def check_tukey(self, comparison, samples):
        """Tukey rows against scipy.stats.tukey_hsd (opposite sign, no labels) and
        Cohen's d against the pooled-SD formula."""
        labels = sorted(LABELS.get(s, s) for s in samples)
        by_label = {LABELS.get(s, s): np.asarray(a, float) for s, a in samples.items()}
        ref = stats.tukey_hsd(*[by_label[l] for l in labels])
        ci = ref.confidence_interval(0.95)
        rows = comparison["tukey"]["rows"]
        self.assertEqual([(r["group1"], r["group2"]) for r in rows],
                         list(combinations(labels, 2)))
        for r in rows:
            i, j = labels.index(r["group1"]), labels.index(r["group2"])
            g1, g2 = by_label[r["group1"]], by_label[r["group2"]]
            self.close(r["meandiff"], g2.mean() - g1.mean(), msg="meandiff by hand")
            self.close(r["meandiff"], -ref.statistic[i, j], msg="meandiff vs scipy")
            self.close(r["p"], ref.pvalue[i, j], abs_tol=1e-14, msg=f"Tukey p {r}")
            self.close(r["lower"], -ci.high[i, j], rel=1e-6, msg="lower")
            self.close(r["upper"], -ci.low[i, j], rel=1e-6, msg="upper")
            self.assertEqual(r["reject"], bool(ref.pvalue[i, j] < 0.05))
            self.close(r["cohen_d"], cohen_d_by_hand(g1, g2), msg="Cohen's d")

    def check_anova(self, comparison, samples):
        groups = [np.asarray(samples[s], float) for s in comparison["groups_used"]]
        ref = stats.f_oneway(*groups)
        a = comparison["anova"]
        self.close(a["F"], ref.statistic, msg="F")
        self.close(a["p"], ref.pvalue, abs_tol=1e-300, msg="p")
        self.assertEqual(a["df_between"], len(groups) - 1)
        self.assertEqual(a["df_within"], sum(len(g) for g in groups) - len(groups))
        grand = np.concatenate(groups).mean()
        ssb = sum(len(g) * (g.mean() - grand) ** 2 for g in groups)
        sst = ((np.concatenate(groups) - grand) ** 2).sum()
        self.close(a["eta_squared"], ssb / sst, msg="eta squared")

    def check_outputs(self):
        self.assertTrue(self.proc.stdout.strip().splitlines()[-1].startswith("report: "))
        self.assertTrue(self.proc.stdout.strip().endswith(str(self.out / "report.md")))
        self.assertLessEqual(len(self.proc.stdout.strip().splitlines()), 8)
        figures = self.doc["figures"]
        self.assertTrue(figures)
        on_disk = sorted(p.name for p in self.out.glob("*.png"))
        self.assertEqual(sorted(figures), on_disk)
        links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", self.report)
        self.assertEqual(sorted(set(links)), on_disk, "every figure linked, every link a file")
        for name in figures:
            data = (self.out / name).read_bytes()
            self.assertEqual(data[:8], PNG_MAGIC, name)
            self.assertGreater(len(data), 10_000, f"{name} looks empty")
        attrs = self.doc["attributes"]
        for key in ("experiment", "kind", "msnav_version", "git_commit", "created_utc"):
            self.assertIn(str(attrs[key]), self.report.split("## ")[0], key)
        self.assertIn("## Maps", self.report)


# ----------------------------------------------------------------------------
# Path efficiency
# ----------------------------------------------------------------------------

class PathEfficiency(Base):
    name = "pe"

    def samples(self, world):
        out = {}
        for r in self.trials:
            if r["world"] == world and not r["failed"]:
                out.setdefault(r["strategy"], []).append(r["steps"])
        return out

    def test_group_stats_equal_the_hdf5(self):
        worlds = {r["world"] for r in self.trials}
        self.assertEqual(set(self.doc["worlds_stats"]), worlds)
        for world in worlds:
            for strategy, g in self.world(world)["groups"].items():
                rows = [r for r in self.trials if r["world"] == world and r["strategy"] == strategy]
                ok = [r for r in rows if not r["failed"]]
                steps = np.array([r["steps"] for r in ok], float)
                self.assertEqual(g["n_rows"], len(rows))
                self.assertEqual(g["n"], len(ok))
                self.assertEqual(g["n_failed"], len(rows) - len(ok))
                self.assertEqual(g["n_timed_out"], sum(r["timed_out"] for r in ok))
                self.assertEqual(g["steps"], [r["steps"] for r in ok])
                self.close(g["mean"], steps.mean())
                self.close(g["median"], float(np.median(steps)))
                if len(steps) >= 2:
                    self.close(g["sd"], np.std(steps, ddof=1), abs_tol=0)
                    self.close(g["sem"], np.std(steps, ddof=1) / math.sqrt(len(steps)), abs_tol=0)

    def test_failed_and_timed_out_counted(self):
        g = self.world("env1_open")["groups"]
        self.assertEqual((g["large"]["n"], g["large"]["n_failed"]), (19, 1))
        self.assertEqual(g["small"]["n_timed_out"], 1)
        self.assertIn(28125, g["small"]["steps"])  # a timed-out trial keeps its steps

    def test_anova_equals_scipy(self):
        for world in ("env1_open", "env2_one_obstacle"):
            self.check_anova(self.world(world)["comparison"], self.samples(world))

    def test_tukey_and_cohen_d_equal_scipy_and_hand(self):
        for world in ("env1_open", "env2_one_obstacle"):
            self.check_tukey(self.world(world)["comparison"], self.samples(world))

    def test_welch_and_levene(self):
        cmp = self.world("env1_open")["comparison"]
        groups = [np.asarray(self.samples("env1_open")[s], float) for s in cmp["groups_used"]]
        F, df1, df2 = welch_by_hand(groups)
        self.close(cmp["welch"]["F"], F, msg="Welch F")
        self.close(cmp["welch"]["df_denom"], df2, msg="Welch df")
        self.close(cmp["welch"]["p"], stats.f.sf(F, df1, df2), rel=1e-8, abs_tol=1e-300)
        dev = [np.abs(g - np.median(g)) for g in groups]  # Levene, center='median', by hand
        ref = stats.f_oneway(*dev)
        self.close(cmp["levene"]["W"], ref.statistic, msg="Levene W")
        self.close(cmp["levene"]["p"], ref.pvalue, abs_tol=1e-300)
        self.assertEqual(cmp["levene"]["center"], "median")

    def test_skipped_with_reasons(self):
        env2 = self.world("env2_one_obstacle")["comparison"]
        self.assertIn("zero variance", env2["welch"]["skipped"])
        corridor = self.world("custom_corridor")["comparison"]
        self.assertEqual(corridor["left_out"], {"large": "only 1 completed trial(s)"})
        self.assertIn("at least 2 strategies", corridor["anova"]["skipped"])
        self.assertIn("One-way ANOVA and Tukey HSD skipped: needs at least 2 strategies", self.report)

    def test_paper_numbers_beside(self):
        self.assertRegex(self.report, r"\| env1_open \| small \| 20 \|.*\| 1605\.35 \|")
        self.assertRegex(self.report, r"\| env2_one_obstacle \| medium \|.*\| not given \|")
        self.assertRegex(self.report, r"\| custom_corridor \| small \|.*\|  \|\n")
        self.assertEqual(self.world("env1_open")["groups"]["large"]["paper_mean"], 547.45)

    def test_trajectory_panels_show_the_median_trial(self):
        panels = self.doc["trajectory_panels"]
        self.assertEqual(set(panels), {"env1_open", "env2_one_obstacle", "custom_corridor"})
        for world, shown in panels.items():
            for p in shown:
                ok = [r for r in self.trials if r["world"] == world
                      and r["strategy"] == p["strategy"] and not r["failed"]]
                self.assertEqual(p["median_of"], len(ok))
                self.assertEqual(p["steps"], lower_median([r["steps"] for r in ok]))
                first = min((r["index"] for r in ok if r["steps"] == p["steps"]))
                self.assertEqual(p["index"], first, "ties: the lowest index")
        self.assertIn("the trial with the median step count", self.report)

    def test_outputs(self):
        self.check_outputs()
        worlds = ["env1_open", "env2_one_obstacle", "custom_corridor"]
        expected = {"steps_bar.png"} | {f"trajectories_{w}.png" for w in worlds} | {
            f"place_fields_{w}_mapping_{s}.png" for w in worlds[:2]
            for s in ("small", "medium", "large")}
        self.assertEqual(set(self.doc["figures"]), expected)
        for section in ("## Path efficiency", "Tukey HSD", "Welch", "Levene", "Cohen's d"):
            self.assertIn(section, self.report)


class HandDerived(Base):
    """small = [1,2,3], medium = [4,5,6], large = [7,8,9]: grand mean 5,
    SS_between = 3(9 + 0 + 9) = 54 on 2 df, SS_within = 3 x 2 = 6 on 6 df, so
    F = 27/1 = 27; for F(2, d) the tail is (d / (d + 2F))^(d/2) = (6/60)^3 = 0.001.
    Tukey (labels sorted: Large, Medium, Small; meandiff = mean2 - mean1):
    -3, -6, -3; s_pooled = 1, so d = -3, -6, -3. Welch: w_i = 3, A = 27,
    Lambda = 3(2/3)^2/2 = 2/3, B = 1 + (2/8)(2/3) = 7/6, F = 162/7, df = (2, 4).
    Levene (median): |x - median| = [1, 0, 1] in every group, so W = 0, p = 1."""
    name = "hand"

    def test_anova_by_hand(self):
        a = self.world("env1_open")["comparison"]["anova"]
        self.close(a["F"], 27.0)
        self.close(a["p"], 0.001)
        self.assertEqual((a["df_between"], a["df_within"]), (2, 6))
        self.close(a["ss_between"], 54.0)
        self.close(a["ss_within"], 6.0)
        self.close(a["eta_squared"], 0.9)

    def test_tukey_and_d_by_hand(self):
        rows = self.world("env1_open")["comparison"]["tukey"]["rows"]
        got = [(r["group1"], r["group2"], r["meandiff"], r["cohen_d"], r["s_pooled"]) for r in rows]
        want = [("Large Scale", "Medium Scale", -3.0, -3.0, 1.0),
                ("Large Scale", "Small Scale", -6.0, -6.0, 1.0),
                ("Medium Scale", "Small Scale", -3.0, -3.0, 1.0)]
        for g, w in zip(got, want):
            self.assertEqual(g[:2], w[:2])
            for x, y in zip(g[2:], w[2:]):
                self.close(x, y)
        self.assertEqual(len(got), 3)

    def test_welch_and_levene_by_hand(self):
        cmp = self.world("env1_open")["comparison"]
        self.close(cmp["welch"]["F"], 162 / 7)
        self.close(cmp["welch"]["df_num"], 2.0)
        self.close(cmp["welch"]["df_denom"], 4.0)
        self.close(cmp["levene"]["W"], 0.0)
        self.close(cmp["levene"]["p"], 1.0)

    def test_no_maps_is_reported(self):
        self.assertIn("No map sets under /maps.", self.report)


# ----------------------------------------------------------------------------
# Policy learning
# ----------------------------------------------------------------------------

class PolicyLearning(Base):
    name = "pl"

    def window_samples(self, first=6, last=50):
        out = {}
        for r in self.trials:
            if not r["failed"] and first <= r["index"] <= last:
                out.setdefault(r["strategy"], []).append(r["steps"])
        return out

    def test_window_and_group_stats(self):
        w = self.world("env1_open")
        self.assertEqual((w["window"]["first"], w["window"]["last"]), (6, 50))
        samples = self.window_samples()
        for strategy, g in w["groups"].items():
            steps = np.array(samples[strategy], float)
            self.assertEqual(g["n"], len(steps))
            self.assertEqual(g["steps"], samples[strategy])
            self.close(g["mean"], steps.mean())
            self.close(g["sd"], np.std(steps, ddof=1))
            self.close(g["sem"], np.std(steps, ddof=1) / math.sqrt(len(steps)))
        self.assertEqual(w["groups"]["small"]["n"], 225)    # failed episode 3: outside the window
        self.assertEqual(w["groups"]["medium"]["n"], 224)   # failed episode 30: inside
        self.assertEqual(w["groups"]["medium"]["n_failed"], 1)
        self.assertEqual(w["groups"]["small"]["n_timed_out"], 1)
        self.assertEqual(w["groups"]["large"]["n_timed_out"], 0)  # episode 2: outside

    def test_per_episode_means_and_delta(self):
        pe = self.world("env1_open")["per_episode"]["small"]
        for k, e in enumerate(pe["episode"]):
            steps = [r["steps"] for r in self.trials
                     if r["strategy"] == "small" and r["index"] == e and not r["failed"]]
            self.close(pe["mean"][k], np.mean(steps))
            self.assertEqual(pe["n_runs"][k], len(steps))
            self.close(pe["sem"][k], np.std(steps, ddof=1) / math.sqrt(len(steps)))
            if k:
                self.close(pe["delta"][k], pe["mean"][k] - pe["mean"][k - 1])
        self.assertEqual(pe["n_runs"][3], 4)  # run 0 episode 3 failed

    def test_pooled_anova_welch_levene(self):
        cmp = self.world("env1_open")["comparison"]
        samples = self.window_samples()
        self.check_anova(cmp, samples)
        groups = [np.asarray(samples[s], float) for s in cmp["groups_used"]]
        F, df1, df2 = welch_by_hand(groups)
        self.close(cmp["welch"]["F"], F)
        self.close(cmp["welch"]["df_denom"], df2)
        self.close(cmp["levene"]["W"], stats.levene(*groups, center="median").statistic)
        self.assertEqual(cmp["paper_anova"]["F"], 127.36)

    def test_tukey_cohen_d_and_paper_columns(self):
        cmp = self.world("env1_open")["comparison"]
        self.check_tukey(cmp, self.window_samples())
        paper = {(r["group1"], r["group2"]): r["paper_meandiff"] for r in cmp["tukey"]["rows"]}
        self.assertEqual(paper, {("Large Scale", "Medium Scale"): 330.4,
                                 ("Large Scale", "Multiscale"): -699.4,
                                 ("Large Scale", "Small Scale"): 2879.9,
                                 ("Medium Scale", "Multiscale"): -1029.8,
                                 ("Medium Scale", "Small Scale"): 2549.5,
                                 ("Multiscale", "Small Scale"): 3579.4})
        self.assertIn("| Large Scale | Small Scale |", self.report)
        self.assertIn("< 0.001", self.report)
        self.assertRegex(self.report, r"\| Multiscale \| Small Scale \|.*\| 3579\.4 \| < 0\.001 \| 0\.94 \|")
        self.assertIn("d = (mean_A - mean_B) / s_pooled", self.report)
        self.assertRegex(self.report, r"\| multiscale \| 5 \| 225 \|.*\| 738 \| 37 \|")

    def test_run_level(self):
        rl = self.world("env1_open")["run_level"]
        samples = {}
        for s in rl["groups"]:
            means = []
            for run in range(5):
                steps = [r["steps"] for r in self.trials if r["strategy"] == s and r["run"] == run
                         and 6 <= r["index"] <= 50 and not r["failed"]]
                means.append(np.mean(steps))
            samples[s] = means
            for got, want in zip(rl["groups"][s]["run_means"], means):
                self.close(got, want)
            self.assertEqual(rl["groups"][s]["n"], 5)
        self.check_anova(rl["comparison"], samples)
        self.assertEqual(rl["comparison"]["anova"]["df_within"], 16)
        self.assertIn("not independent", self.report)

    def test_reward_maps_have_a_colour_scale_per_panel(self):
        ranges = self.doc["reward_map_ranges"]
        self.assertEqual(len(ranges), sum(len(syn.STRATEGY_SCALES[s]) for s in
                                          ("small", "medium", "large", "multiscale")) * 3)
        with h5py.File(self.h5, "r") as f:
            for r in ranges:
                reward = f[f"{r['map_set']}/{r['scale']}/reward"][()]
                self.close(r["vmax"], float(np.nanmax(reward)), rel=1e-6, msg=r["map_set"])
                self.assertEqual(r["vmin"], min(0.0, float(np.nanmin(reward))))
        multi = {r["map_set"].rsplit("_", 1)[1]: r["vmax"] for r in ranges
                 if "/multiscale/" in r["map_set"] and r["scale"] == "large"}
        self.assertEqual(sorted(multi), ["0", "5", "50"])
        self.assertGreater(multi["50"], 2 * multi["0"], "episodes differ: one scale would hide 0")
        self.assertIn("a colour scale per panel", self.report)

    def test_trajectory_panels_show_the_median_run(self):
        panels = self.doc["trajectory_panels"]["env1_open"]
        self.assertEqual(len(panels), 4 * 3)  # strategies x episodes 0, 5, 50
        episodes = [0, 5, 50] * 4
        for p, e in zip(panels, episodes):
            ok = [r for r in self.trials if r["strategy"] == p["strategy"] and r["index"] == e
                  and not r["failed"]]
            self.assertEqual(p["index"], e)
            self.assertEqual(p["median_of"], len(ok))
            self.assertEqual(p["steps"], lower_median([r["steps"] for r in ok]))
            self.assertIn(p["run"], [r["run"] for r in ok if r["steps"] == p["steps"]])

    def test_per_episode_medians_and_quartiles(self):
        pe = self.world("env1_open")["per_episode"]["large"]
        for k, e in enumerate(pe["episode"]):
            steps = [r["steps"] for r in self.trials
                     if r["strategy"] == "large" and r["index"] == e and not r["failed"]]
            self.close(pe["median"][k], float(np.median(steps)))
            self.close(pe["q1"][k], float(np.percentile(steps, 25)))
            self.close(pe["q3"][k], float(np.percentile(steps, 75)))

    def test_outputs(self):
        self.check_outputs()
        strategies = ["small", "medium", "large", "multiscale"]
        expected = {"convergence_env1_open.png", "convergence_panels_env1_open.png",
                    "delta_steps_env1_open.png", "window_means_env1_open.png",
                    "trajectories_env1_open.png"}
        expected |= {f"reward_maps_env1_open_{s}_run0.png" for s in strategies}
        expected |= {f"place_fields_env1_open_{s}_{sc}.png" for s in strategies
                     for sc in syn.STRATEGY_SCALES[s]}
        self.assertEqual(set(self.doc["figures"]), expected)
        for section in ("Convergence", "Mean steps over episodes 6..50", "One-way ANOVA",
                        "Welch", "Levene", "Tukey HSD", "Run-level"):
            self.assertIn(section, self.report)
        self.assertEqual(self.doc["notes"], [])


class ShortPolicyLearning(Base):
    """20 episodes: the window is 6..19, said in the report."""
    name = "pl20"

    def test_window(self):
        w = self.world("env1_open")
        self.assertEqual((w["window"]["first"], w["window"]["last"]), (6, 19))
        self.assertIn("episodes 6..19", self.report)
        self.assertEqual(w["groups"]["small"]["n"], 3 * 14)
        self.assertIn("no trajectory stored", " ".join(self.doc["notes"]))


class SmokeSizedPolicyLearning(Base):
    """4 episodes, 1 run, no --out: window 1..3, default directory, every section."""
    name = "pl4"

    def test_default_directory(self):
        self.assertEqual(self.out, self.h5.parent / "pl4_report")
        self.assertTrue((self.out / "report.md").is_file())

    def test_window_and_sections(self):
        w = self.world("custom_corridor")
        self.assertEqual((w["window"]["first"], w["window"]["last"]), (1, 3))
        self.assertIn("all episodes >= 1", self.report)
        for strategy, g in w["groups"].items():
            steps = [r["steps"] for r in self.trials if r["strategy"] == strategy and r["index"] >= 1]
            self.assertEqual(g["steps"], steps)
        self.assertIn("Run-level one-way ANOVA skipped", self.report)
        self.check_anova(w["comparison"], {s: g["steps"] for s, g in w["groups"].items()})
        self.check_outputs()
        # no paper numbers for a world the paper does not have
        self.assertNotIn("paper_anova", w["comparison"])


# ----------------------------------------------------------------------------
# Format version 2
# ----------------------------------------------------------------------------

def _without_file(report):
    """A report without its file name and v2 header rows, map paths in the v1 layout."""
    return "\n".join(l.replace("/maps/default/seed_1/", "/maps/") for l in report.splitlines()
                     if not l.startswith(("| file |", "| variants |", "| root seeds |")))


class PathEfficiencyV2(Base):
    """The pe trials written as format_version 2 give the same statistics and report."""
    name = "pe_v2"

    def test_same_as_version_1(self):
        proc, _, out = runs()["pe"]
        v1 = json.loads((out / "stats.json").read_text())
        self.assertEqual(self.doc["worlds_stats"], v1["worlds_stats"])
        self.assertEqual(self.doc["trajectory_panels"], v1["trajectory_panels"])
        self.assertEqual(self.doc["format_version"], 2)
        self.assertEqual((self.doc["variant"], self.doc["root_seed"]), ("default", 1))
        self.assertEqual(_without_file(self.report),
                         _without_file((out / "report.md").read_text()))
        self.assertIn("| variants | default |", self.report)
        self.check_outputs()


class ShortPolicyLearningV2(Base):
    name = "pl20_v2"

    def test_same_as_version_1(self):
        _, _, out = runs()["pl20"]
        self.assertEqual(self.doc["worlds_stats"],
                         json.loads((out / "stats.json").read_text())["worlds_stats"])


class SeveralVariants(Base):
    """Two variants x two root seeds: a compact summary per slice, in config order."""
    name = "variants"

    def slice_rows(self, variant, seed, world, strategy):
        return [r for r in self.trials if (r["variant"], r["root_seed"], r["world"],
                                           r["strategy"]) == (variant, seed, world, strategy)]

    def test_slices_in_config_order(self):
        got = [(s["variant"], s["root_seed"]) for s in self.doc["slices"]]
        self.assertEqual(got, [("baseline", 11), ("baseline", 3), ("fast", 11), ("fast", 3)])
        self.assertNotIn("worlds_stats", self.doc)
        self.assertEqual(self.doc["variants"], ["baseline", "fast"])
        self.assertEqual(self.doc["root_seeds"], [11, 3])

    def test_each_slice_equals_its_rows(self):
        for sl in self.doc["slices"]:
            v, seed = sl["variant"], sl["root_seed"]
            for world, w in sl["worlds_stats"].items():
                samples = {}
                for strategy, g in w["groups"].items():
                    rows = self.slice_rows(v, seed, world, strategy)
                    first = [r["steps"] for r in rows if r["attempt"] == 0]
                    self.assertEqual(g["steps"], first, (v, seed, world, strategy))
                    samples[strategy] = first
                self.check_anova(w["comparison"], samples)
                self.assertIn(f"## Variant {v}, root seed {seed}", self.report)

    def test_replace_protocol_reported_both_ways(self):
        by = {(s["variant"], s["root_seed"]): s for s in self.doc["slices"]}
        self.assertEqual([k for k, s in by.items() if "worlds_stats_successes_only" in s],
                         [("fast", 3)])
        success = by[("fast", 3)]["worlds_stats_successes_only"]
        at_limit = by[("fast", 3)]["worlds_stats"]
        want = [int(x) for x in VARIANT_SLICES[("fast", 3)]["env1_open"]["small"]]
        self.assertEqual(success["env1_open"]["groups"]["small"]["steps"], want)
        want[2] = 28125
        self.assertEqual(at_limit["env1_open"]["groups"]["small"]["steps"], want)
        self.assertEqual(at_limit["env3_two_obstacles"]["groups"]["multiscale"]["n_timed_out"], 1)
        self.assertEqual(success["env3_two_obstacles"]["groups"]["multiscale"]["n_timed_out"], 0)
        section = self.report.split("## Variant fast, root seed 3")[1]
        self.assertIn("### time-outs counted at the limit", section)
        self.assertIn("### successes only", section)

    def test_figures(self):
        figures = self.doc["figures"]
        bars = {f"steps_bar_{v}_seed{s}.png" for v in ("baseline", "fast") for s in (11, 3)}
        self.assertEqual(set(figures), bars)
        links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", self.report)
        self.assertEqual(sorted(links), sorted(figures))
        for name in figures:
            self.assertEqual((self.out / name).read_bytes()[:8], PNG_MAGIC)
        self.assertIn("--variant NAME --root-seed SEED", self.report)
        lines = self.proc.stdout.strip().splitlines()
        self.assertEqual(len(lines), 1 + 4 * 2 + 1)
        self.assertIn("fast seed 3: env1_open: mean steps:", self.proc.stdout)


class OneVariantSelected(Base):
    """--variant fast --root-seed 3: the full report of that slice, both readings."""
    name = "variant_fast3"

    def test_full_report_of_the_slice(self):
        self.assertEqual((self.doc["variant"], self.doc["root_seed"]), ("fast", 3))
        self.check_outputs()
        rows = [r for r in self.trials if (r["variant"], r["root_seed"]) == ("fast", 3)]
        self.assertEqual(self.doc["n_rows"], len(rows))
        g = self.world("env3_two_obstacles")["groups"]["multiscale"]
        self.assertEqual(g["steps"][0], 28125)
        self.assertEqual(g["n_timed_out"], 1)
        s = self.doc["worlds_stats_successes_only"]["env3_two_obstacles"]["groups"]["multiscale"]
        self.assertEqual(s["steps"][0], int(VARIANT_SLICES[("fast", 3)]["env3_two_obstacles"]
                                            ["multiscale"][0]))
        self.assertIn("### The same, successes only", self.report)
        self.assertIn("time-outs counted at the limit (first attempts only", self.report)
        self.assertEqual([m["map_set"] for m in self.doc["place_field_figures"]],
                         ["/maps/fast/seed_3/env1_open/mapping"] * 3)  # a soft link
        self.assertIn("steps_bar_log.png", self.doc["figures"])  # small vs multiscale: 15x


# ----------------------------------------------------------------------------
# Which scale led
# ----------------------------------------------------------------------------

def leads_from_hdf5(path, variant=None, root_seed=None, strategy="multiscale"):
    """{world: (n, shares {scale index: share}, n_steps)} of a strategy, read directly: the first
    attempts that did not fail, every step of their dominant_scale arrays pooled."""
    counts = {}
    with h5py.File(path, "r") as f:
        version = int(f.attrs["format_version"])
        for r in read_trials(path):
            if (r["strategy"] != strategy or r["failed"] or r["attempt"] != 0
                    or (variant is not None and (r["variant"], r["root_seed"]) != (variant, root_seed))):
                continue
            values = f[syn.trial_group(f.attrs["experiment"], r, "trial", version)]["dominant_scale"][()]
            entry = counts.setdefault(r["world"], [0, []])
            entry[0] += 1
            entry[1].extend(int(v) for v in values)
    return {w: (n, {k: pooled.count(k) / len(pooled) for k in set(pooled)}, len(pooled))
            for w, (n, pooled) in counts.items()}


def section(report, title="## Which scale led"):
    return report.split(title, 1)[1].split("\n## ", 1)[0]


class ScaleLeads(Base):
    """Hand-built dominant arrays. env1_open multiscale: trials 0 and 1 pooled, 10 steps (the failed
    trial 2's five small-led steps left out): small 1, medium 3, large 3, exploring 3. pair (small +
    large): 4 steps, small 1, large 2, exploring 1. env3 multiscale at the limit: the timed-out first
    attempt of trial 0 and trial 1 (its replacement left out), 6 steps: medium 3, large 1,
    exploring 2. small fuses one scale: no row."""
    name = "leads"

    def test_shares_by_hand(self):
        leads = self.doc["scale_leads"]
        multi = leads["env1_open"]["multiscale"]
        self.assertEqual(multi["shares"], {"small": 1 / 10, "medium": 3 / 10, "large": 3 / 10})
        self.assertEqual(multi["exploring"], 3 / 10)
        self.assertEqual((multi["n"], multi["n_failed"], multi["n_steps"], multi["n_without_path"]), (2, 1, 10, 0))
        self.assertEqual(multi["scales"], ["small", "medium", "large"])
        self.assertIsNone(multi["episodes"])
        pair = leads["env1_open"]["pair"]
        self.assertEqual(pair["shares"], {"small": 1 / 4, "large": 2 / 4})
        self.assertEqual((pair["exploring"], pair["n"], pair["n_steps"]), (1 / 4, 2, 4))
        env3 = leads["env3_two_obstacles"]["multiscale"]
        self.assertEqual(env3["shares"], {"small": 0 / 6, "medium": 3 / 6, "large": 1 / 6})
        self.assertEqual((env3["exploring"], env3["n"], env3["n_steps"]), (2 / 6, 2, 6))

    def test_the_same_read_directly(self):
        for world, (n, shares, n_steps) in leads_from_hdf5(self.h5).items():
            got = self.doc["scale_leads"][world]["multiscale"]
            self.assertEqual((got["n"], got["n_steps"]), (n, n_steps))
            for k, scale in enumerate(("small", "medium", "large")):
                self.assertEqual(got["shares"][scale], shares.get(k, 0.0), (world, scale))
            self.assertEqual(got["exploring"], shares.get(-1, 0.0))

    def test_one_scale_has_no_row(self):
        self.assertEqual(list(self.doc["scale_leads"]["env1_open"]), ["multiscale", "pair"])
        self.assertNotIn("| env1_open | small |", section(self.report))

    def test_report_table(self):
        text = section(self.report)
        self.assertIn("| world | strategy | trials | steps | small | medium | large | exploring |", text)
        self.assertIn("| env1_open | multiscale | 2 | 10 | 10% | 30% | 30% | 30% |", text)
        self.assertIn("| env1_open | pair | 2 | 4 | 25% |  | 50% | 25% |", text)
        self.assertIn("| env3_two_obstacles | multiscale | 2 | 6 | 0% | 50% | 17% | 33% |", text)
        self.assertLess(self.report.index("## Which scale led"), self.report.index("## Maps"))


class ScaleLeadsPolicyLearning(Base):
    """Window 6..7 of 2 runs: run 0 episodes 6 and 7, run 1 episode 6 (its episode 7 failed):
    9 steps, small 1, medium 2, large 3, exploring 3; the episodes before the window (all small)
    left out."""
    name = "leads_pl"

    def test_window_shares_by_hand(self):
        got = self.doc["scale_leads"]["env1_open"]
        self.assertEqual(list(got), ["multiscale"])
        m = got["multiscale"]
        self.assertEqual(m["episodes"], {"first": 6, "last": 7})
        self.assertEqual(m["episodes"], {k: self.world("env1_open")["window"][k] for k in ("first", "last")})
        self.assertEqual(m["shares"], {"small": 1 / 9, "medium": 2 / 9, "large": 3 / 9})
        self.assertEqual((m["exploring"], m["n"], m["n_failed"], m["n_steps"]), (3 / 9, 3, 1, 9))
        text = section(self.report)
        self.assertIn("| world | strategy | episodes | n episodes | steps | small | medium | large | exploring |",
                      text)
        self.assertIn("| env1_open | multiscale | 6..7 | 3 | 9 | 11% | 22% | 33% | 33% |", text)


class ScaleLeadsOfOtherFiles(unittest.TestCase):
    def test_no_paths_no_table(self):
        proc, _, out = runs()["no_paths"]
        self.assertEqual(proc.returncode, 0, proc.stderr)
        self.assertIsNone(json.loads((out / "stats.json").read_text())["scale_leads"])
        text = section((out / "report.md").read_text())
        self.assertEqual(text.strip(), "The file was run with `trajectories: false`: it holds no paths, so which "
                                       "scale led each step is not known.")

    def test_groups_missing_no_table(self):
        """pl20 lacks every group but not the `trajectories` attribute: its rows are named, not tabled."""
        for name in ("pl20", "pl20_v2"):
            proc, _, out = runs()[name]
            self.assertEqual(proc.returncode, 0, proc.stderr)
            got = json.loads((out / "stats.json").read_text())["scale_leads"]["env1_open"]
            self.assertEqual(list(got), ["multiscale"])
            self.assertEqual((got["multiscale"]["n"], got["multiscale"]["n_without_path"]), (0, 3 * 14))
            self.assertEqual(got["multiscale"]["exploring"], None)
            text = section((out / "report.md").read_text())
            self.assertNotIn("|", text)
            self.assertIn("Left out: 42 of the episodes of multiscale in env1_open, which have no stored path.",
                          text)

    def test_no_multiscale_strategy(self):
        _, _, out = runs()["hand"]
        self.assertEqual(json.loads((out / "stats.json").read_text())["scale_leads"], {"env1_open": {}})
        self.assertIn("No strategy here fuses more than one scale.", section((out / "report.md").read_text()))

    def test_failed_trial_left_out_of_a_larger_file(self):
        _, h5, out = runs()["pe"]
        leads = json.loads((out / "stats.json").read_text())["scale_leads"]
        self.assertEqual(leads["env1_open"]["multiscale"]["n"], 19)  # trial 7 failed
        for world, (n, shares, n_steps) in leads_from_hdf5(h5).items():
            got = leads[world]["multiscale"]
            self.assertEqual((got["n"], got["n_steps"]), (n, n_steps))
            self.assertAlmostEqual(got["exploring"], shares.get(-1, 0.0), places=12)
        self.assertEqual(set(leads["custom_corridor"]), set(), "small and large fuse one scale each")

    def test_per_slice(self):
        _, h5, out = runs()["variants"]
        slices = json.loads((out / "stats.json").read_text())["slices"]
        self.assertEqual(len(slices), 4)
        for sl in slices:
            want = leads_from_hdf5(h5, sl["variant"], sl["root_seed"])
            self.assertEqual(set(sl["scale_leads"]), set(want))
            for world, (n, shares, n_steps) in want.items():
                got = sl["scale_leads"][world]
                self.assertEqual(list(got), ["multiscale"])
                self.assertEqual((got["multiscale"]["n"], got["multiscale"]["n_steps"]), (n, n_steps))
                for k, scale in enumerate(("small", "medium", "large")):
                    self.assertAlmostEqual(got["multiscale"]["shares"][scale], shares.get(k, 0.0), places=12)


# ----------------------------------------------------------------------------
# Refusals
# ----------------------------------------------------------------------------

class Refusals(unittest.TestCase):
    def test_each_bad_file_gets_one_clear_line(self):
        for name, phrase in REFUSALS.items():
            with self.subTest(name):
                proc, path, out = runs()[name]
                self.assertEqual(proc.returncode, 2, proc.stderr)
                lines = proc.stderr.strip().splitlines()
                self.assertEqual(len(lines), 1, proc.stderr)
                self.assertIn(str(path), lines[0])
                self.assertIn(phrase, lines[0])
                self.assertEqual(proc.stdout, "")
                self.assertFalse(out.exists(), "no output for a refused file")


# ----------------------------------------------------------------------------
# Real smoke results
# ----------------------------------------------------------------------------

class RealSmokeResults(unittest.TestCase):
    def test_smoke_experiment(self):
        binary = os.environ.get("MSNAV_BIN")
        if not binary:
            self.skipTest("MSNAV_BIN is not set: no msnav executable to produce real results "
                          "(set MSNAV_BIN=build/msnav once it is built)")
        self.assertTrue(os.access(binary, os.X_OK), f"MSNAV_BIN={binary} is not executable")
        h5 = TMP / "real" / "smoke.h5"
        h5.parent.mkdir()
        run = subprocess.run([binary, "run", str(REPO / "experiments" / "smoke.yaml"),
                              "--out", str(h5), "--quiet"], capture_output=True, text=True,
                             timeout=1800, cwd=REPO)
        self.assertEqual(run.returncode, 0, run.stderr)
        proc = run_analyze(h5)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        out = h5.parent / "smoke_report"
        doc = json.loads((out / "stats.json").read_text())
        self.assertTrue((out / "report.md").is_file())
        self.assertTrue(doc["figures"])
        for name in doc["figures"]:
            self.assertEqual((out / name).read_bytes()[:8], PNG_MAGIC, name)
        trials = read_trials(h5)
        self.assertEqual(doc["n_rows"], len(trials))
        for world, w in doc["worlds_stats"].items():
            first, last = ((w["window"]["first"], w["window"]["last"]) if "window" in w
                           else (-1, 2 ** 31))
            for strategy, g in w["groups"].items():
                rows = [r for r in trials if r["world"] == world and r["strategy"] == strategy
                        and first <= r["index"] <= last]
                ok = [r["steps"] for r in rows if not r["failed"]]
                self.assertEqual(g["n_rows"], len(rows))
                self.assertEqual(g["steps"], ok)
                if ok:
                    self.assertAlmostEqual(g["mean"], float(np.mean(ok)), places=9)


if __name__ == "__main__":
    unittest.main()


class ExploringShare(unittest.TestCase):
    """A group's share of steps taken exploring: summed over its completed rows, by hand;
    unknown (None, printed '-') where a row lacks the count."""

    def test_by_hand(self):
        import pandas as pd
        sys.path.insert(0, str(REPO / "python"))
        from msnav import report, stats as st
        rows = pd.DataFrame({"steps": [100, 300, 50], "exploring_steps": [50.0, 150.0, 50.0],
                             "failed": [False, False, True], "timed_out": [False, True, False],
                             "reached_goal": [True, False, False]})
        self.assertAlmostEqual(st.exploring_share(rows), 250 / 450)
        stat, _ = st.group_summary(rows)                    # the failed row is left out
        self.assertAlmostEqual(stat["exploring_share"], 200 / 400)
        self.assertEqual(report.fmt_share(stat["exploring_share"]), "50%")
        rows.loc[0, "exploring_steps"] = np.nan              # a file written before the count
        self.assertIsNone(st.exploring_share(rows))
        self.assertIsNone(st.group_summary(rows)[0]["exploring_share"])
        self.assertEqual(report.fmt_share(None), "-")
        self.assertIsNone(st.exploring_share(rows.iloc[:0]))
