"""Tests of the msnav package's reading API (python/msnav) on synthetic files of both
format versions, in-process, plus the README's five-line example run as a user would.

Run from the repository root:
    /usr/bin/python3 -m unittest discover -s tests/python -v
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(REPO / "python"))
import msnav  # noqa: E402
import msnav_synthetic as syn  # noqa: E402
from msnav import stats  # noqa: E402

PYTHON = "/usr/bin/python3"
STEPS = {"env1_open": {"small": [900, 1200, 28125, 700], "multiscale": [400, 500, 450, 620]},
         "env3_two_obstacles": {"small": [3000, 2500, 4000], "multiscale": [800, 900, 700]}}


def setUpModule():
    global TMP
    TMP = Path(tempfile.mkdtemp(prefix="msnav_package_test_"))


def tearDownModule():
    shutil.rmtree(TMP, ignore_errors=True)


class ReadBothVersions(unittest.TestCase):
    """The same trials written as v1 and as v2 read back the same, with the v2 columns."""

    @classmethod
    def setUpClass(cls):
        cls.paths = {}
        for version in (1, 2):
            path = TMP / f"same_v{version}.h5"
            syn.write_path_efficiency(path, STEPS, timed_out={("env1_open", "small", 2)},
                                      failed={("env3_two_obstacles", "small", 1)},
                                      version=version)
            cls.paths[version] = path

    def test_trials_columns(self):
        for version, path in self.paths.items():
            with self.subTest(version=version), msnav.load(path) as res:
                t = res.trials
                self.assertIsInstance(t, pd.DataFrame)
                self.assertEqual(res.format_version, version)
                for column in ("experiment", "variant", "world", "strategy", "error"):
                    self.assertTrue(all(type(v) is str for v in t[column]), column)
                self.assertEqual(set(t.variant), {"default"})
                self.assertEqual(set(t.root_seed.astype(int)), {1})  # v1: config_yaml's seed
                self.assertTrue((t.attempt == 0).all())
                self.assertFalse(t.replaced.any())
                self.assertEqual(t.timed_out.dtype, bool)
                self.assertEqual(list(t.columns[:9]), ["experiment", "variant", "root_seed",
                                                       "world", "strategy", "run", "index",
                                                       "attempt", "replaced"])
                self.assertEqual(res.slices(), [("default", 1)])
                # Files without the exploring_steps column: NaN, and their paths are read.
                self.assertTrue(t.exploring_steps.isna().all())
                self.assertTrue(res.has_trajectories)
                self.assertEqual(len(res.trajectory(0)), t.steps[0])
                self.assertEqual(res.worlds, ["env1_open", "env3_two_obstacles"])
                self.assertEqual(res.strategies, ["small", "multiscale"])

    def test_same_rows_and_trajectories(self):
        with msnav.load(self.paths[1]) as a, msnav.load(self.paths[2]) as b:
            pd.testing.assert_frame_equal(a.trials, b.trials)
            for i in (0, 2, 5):
                pd.testing.assert_frame_equal(a.trajectory(i), b.trajectory(i))
            self.assertTrue(np.array_equal(a.reward_map("env1_open", "large"),
                                           b.reward_map("env1_open", "large"), equal_nan=True))

    def test_trajectory_is_the_stored_dataset(self):
        for version, path in self.paths.items():
            with self.subTest(version=version), msnav.load(path) as res:
                row = res.trials.iloc[1]
                leaf = (f"synthetic_pe/{row.world}/{row.strategy}/run_0/trial_{row['index']}"
                        if version == 1 else
                        f"synthetic_pe/default/seed_1/{row.world}/{row.strategy}/run_0/"
                        f"trial_{row['index']}")
                self.assertEqual(res.trial_group_path(1), "/" + leaf)
                with h5py.File(path, "r") as f:
                    traj = f[leaf]["trajectory"][()]
                    dom = f[leaf]["dominant_scale"][()]
                df = res.trajectory(1)
                self.assertEqual(list(df.columns), ["step", "x", "y", "heading", "dominant_scale",
                                                    "dominant"])
                self.assertEqual(len(df), row.steps)
                self.assertTrue(np.array_equal(df[["x", "y", "heading"]].to_numpy(), traj))
                self.assertTrue(np.array_equal(df.dominant_scale.to_numpy(), dom))
                names = ["exploring" if d < 0 else res.scale_names[d] for d in dom]
                self.assertEqual(list(df.dominant), names)
                self.assertEqual(df.step.iloc[0], 1)

    def test_failed_row_has_no_trajectory(self):
        with msnav.load(self.paths[2]) as res:
            failed = res.trials.index[res.trials.failed][0]
            with self.assertRaisesRegex(msnav.ResultsError, "is missing"):
                res.trajectory(failed)

    def test_maps(self):
        with msnav.load(self.paths[2]) as res:
            table = res.map_sets()
            self.assertEqual(list(table.world), ["env1_open", "env3_two_obstacles"])
            self.assertEqual(table.path.iloc[0], "/maps/default/seed_1/env1_open/mapping")
            ms = res.map_set("env1_open")
            with h5py.File(self.paths[2], "r") as f:
                want = f["maps/default/seed_1/env1_open/mapping/medium/place_rates"][()]
            got = res.place_rates("env1_open", "medium")
            self.assertEqual(got.shape, (8, ms.y.size, ms.x.size))
            self.assertTrue(np.array_equal(got, want, equal_nan=True))
            self.assertTrue(np.array_equal(ms.place_rates("medium", 3), want[3], equal_nan=True))


class SeveralVariants(unittest.TestCase):
    """v2 with two variants x two root seeds, maps shared by soft links, and the
    replace protocol's replaced attempts."""

    @classmethod
    def setUpClass(cls):
        cls.path = TMP / "variants.h5"
        slices = {(v, rs): {"env1_open": {"small": [100 * k + rs + j for j in range(4)],
                                          "multiscale": [50 * k + rs + 3 * j for j in range(4)]}}
                  for k, v in enumerate(["baseline", "fast"], start=1) for rs in (7, 3)}
        cls.replaced = {("fast", 3, "env1_open", "small", 1): [28125, 28130]}
        syn.write_path_efficiency_v2(cls.path, slices, replaced=cls.replaced,
                                     shared_mapping=True)
        cls.slices = slices

    def test_slices_in_config_order(self):
        with msnav.load(self.path) as res:
            self.assertEqual(res.variants, ["baseline", "fast"])
            self.assertEqual(res.root_seeds, [7, 3])
            self.assertEqual(res.slices(), [("baseline", 7), ("baseline", 3), ("fast", 7),
                                            ("fast", 3)])
            with self.assertRaisesRegex(msnav.ResultsError, "several variants"):
                res.map_set("env1_open")

    def test_select_and_stats_per_slice(self):
        with msnav.load(self.path) as res:
            sub = res.select("baseline", 3)
            self.assertEqual(len(sub.trials), 8)
            pe = stats.path_efficiency_stats(sub.trials)
            self.assertEqual(pe["env1_open"]["groups"]["small"]["steps"],
                             self.slices[("baseline", 3)]["env1_open"]["small"])
            self.assertAlmostEqual(pe["env1_open"]["groups"]["multiscale"]["mean"],
                                   np.mean(self.slices[("baseline", 3)]["env1_open"]["multiscale"]))

    def test_replace_protocol_views(self):
        with msnav.load(self.path) as res:
            t = res.select("fast", 3).trials
            self.assertEqual(list(t[(t.strategy == "small") & (t["index"] == 1)].attempt), [0, 1, 2])
            self.assertTrue(stats.uses_replace(t))
            self.assertFalse(stats.uses_replace(res.select("fast", 7).trials))
            views = stats.views(t)
            at_limit = stats.path_efficiency_stats(views[stats.VIEW_AT_LIMIT])
            success = stats.path_efficiency_stats(views[stats.VIEW_SUCCESSES])
            want = list(self.slices[("fast", 3)]["env1_open"]["small"])
            self.assertEqual(success["env1_open"]["groups"]["small"]["steps"], want)
            want[1] = 28125  # the first attempt, timed out at the limit
            self.assertEqual(at_limit["env1_open"]["groups"]["small"]["steps"], want)
            self.assertEqual(at_limit["env1_open"]["groups"]["small"]["n_timed_out"], 1)
            row = t[(t.strategy == "small") & (t["index"] == 1) & (t.attempt == 2)].index[0]
            self.assertTrue(res.trial_group_path(row).endswith("/run_0/trial_1_attempt_2"))
            self.assertEqual(len(res.trajectory(row)), t.loc[row, "steps"])

    def test_soft_linked_maps(self):
        with msnav.load(self.path) as res, h5py.File(self.path, "r") as f:
            link = f["maps/fast/seed_7/env1_open"].get("mapping", getlink=True)
            self.assertIsInstance(link, h5py.SoftLink)
            a = res.reward_map("env1_open", "small", variant="baseline", root_seed=7)
            b = res.reward_map("env1_open", "small", variant="fast", root_seed=7)
            self.assertTrue(np.array_equal(a, b, equal_nan=True))
            self.assertEqual(len(res.map_sets()), 4)
            self.assertEqual(len(res.select("fast", 3).map_sets()), 1)


class PolicyLearningMaps(unittest.TestCase):
    def test_episode_maps_both_versions(self):
        steps = {"large": np.full((2, 6), 300), "multiscale": np.full((2, 6), 200)}
        for version in (1, 2):
            path = TMP / f"pl_v{version}.h5"
            syn.write_policy_learning(path, steps, version=version)
            with self.subTest(version=version), msnav.load(path) as res:
                ms = res.map_set("env1_open", strategy="large")  # run 0, the last stored episode
                self.assertTrue(ms.where.endswith("/large/run_0/episode_5"))
                self.assertEqual(list(ms.scales), ["large"])
                first = res.reward_map("env1_open", "large", strategy="large", run=1, episode=0)
                self.assertLess(np.nanmax(first), np.nanmax(ms.reward("large")))
                with self.assertRaisesRegex(msnav.ResultsError, "episode 3"):
                    res.map_set("env1_open", strategy="large", episode=3)
                self.assertEqual(len(res.map_sets("env1_open")), 2 * 2 * 2)


class Refusals(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.good = TMP / "good.h5"
        syn.write_path_efficiency(cls.good, {"env1_open": {"small": [1, 2], "large": [3, 4]}},
                                  maps=False)

    def mutated(self, name, mutate):
        path = TMP / f"{name}.h5"
        shutil.copyfile(self.good, path)
        with h5py.File(path, "r+") as f:
            mutate(f)
        return path

    def test_refused_with_a_clear_message(self):
        cases = {
            "version3": (lambda f: f.attrs.__setitem__("format_version", np.int32(3)),
                         "unsupported format_version 3"),
            "v2_header_only": (lambda f: f.attrs.__setitem__("format_version", np.int32(2)),
                               "variant_names is missing"),
            "network": (lambda f: f.attrs.create("file_type", "msnav-network", dtype=syn.STR),
                        "file_type is 'msnav-network'"),
        }
        for name, (mutate, phrase) in cases.items():
            with self.subTest(name):
                with self.assertRaisesRegex(msnav.ResultsError, re.escape(phrase)):
                    msnav.load(self.mutated(name, mutate))

    def test_v2_without_its_fields(self):
        def to_v2(f):
            f.attrs["format_version"] = np.int32(2)
            f.attrs.create("variant_names", np.array(["default"], dtype=object), dtype=syn.STR)
            f.attrs["root_seeds"] = np.array([1], dtype=np.uint64)
        with self.assertRaisesRegex(msnav.ResultsError,
                                    "lacks field.*variant, root_seed, attempt, replaced"):
            msnav.load(self.mutated("v2_no_fields", to_v2))

    def test_damaged_and_foreign(self):
        data = self.good.read_bytes()
        truncated = TMP / "cut.h5"
        truncated.write_bytes(data[: len(data) // 2])
        text = TMP / "text.h5"
        text.write_text("steps\n1\n")
        foreign = TMP / "foreign.h5"
        with h5py.File(foreign, "w") as f:
            f["x"] = np.arange(3)
        for path, phrase in ((truncated, "truncated"), (text, "not an HDF5 file"),
                             (foreign, "file_type is missing"), (TMP / "absent.h5", "no such file")):
            with self.subTest(path.name), self.assertRaisesRegex(msnav.ResultsError, phrase):
                msnav.load(path)


class DocumentedExample(unittest.TestCase):
    """The five-line example of README.md and docs/results-format.md, as written there,
    run by Debian's python3 with PYTHONPATH=python on a synthetic file."""

    def example(self, doc):
        text = (REPO / doc).read_text()
        block = re.search(r"```python\n(import msnav\n.*?)```", text, flags=re.S)
        self.assertIsNotNone(block, f"{doc} has no ```python block starting 'import msnav'")
        return block.group(1)

    def test_readme_and_format_doc_examples_run(self):
        path = TMP / "smoke.h5"
        syn.write_path_efficiency(path, STEPS)
        for doc in ("README.md", "docs/results-format.md"):
            with self.subTest(doc):
                code = self.example(doc)
                self.assertLessEqual(len(code.strip().splitlines()), 5)
                code = code.replace("results/smoke.h5", str(path))
                env = dict(os.environ, PYTHONPATH=str(REPO / "python"))
                proc = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True,
                                      env=env, cwd=TMP, timeout=120)
                self.assertEqual(proc.returncode, 0, proc.stderr)
                self.assertIn("env1_open", proc.stdout)
                self.assertIn("multiscale", proc.stdout)


    def test_install_python_path_writes_a_pth(self):
        home = TMP / "home"
        home.mkdir()
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        env.update(HOME=str(home), PYTHONUSERBASE=str(home / ".local"))
        check = [PYTHON, "-c", "import msnav; print(msnav.__file__)"]
        before = subprocess.run(check, capture_output=True, text=True, env=env, cwd=TMP)
        if before.returncode == 0:
            self.skipTest(f"msnav is importable already ({before.stdout.strip()})")
        proc = subprocess.run([str(REPO / "scripts" / "install-python-path")], capture_output=True,
                              text=True, env=env, cwd=TMP, timeout=60)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        pth = list(home.glob(".local/lib/python3*/site-packages/msnav.pth"))
        self.assertEqual(len(pth), 1, proc.stdout)
        self.assertEqual(pth[0].read_text().strip(), str(REPO / "python"))
        after = subprocess.run(check, capture_output=True, text=True, env=env, cwd=TMP)
        self.assertEqual(after.returncode, 0, after.stderr)
        self.assertEqual(after.stdout.strip(), str(REPO / "python" / "msnav" / "__init__.py"))


if __name__ == "__main__":
    unittest.main()
