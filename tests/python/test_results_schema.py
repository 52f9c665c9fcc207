"""The msnav result file opens in Debian's h5py and has the layout of
docs/results-format.md, for both experiment kinds (runs the real binary)."""
import os
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MSNAV = os.environ.get("MSNAV_BIN")
# The keys a variant may change (the rest are the tasks every variant shares).
VARIANT_KEYS = ("params", "scales", "mapping", "time_limit_minutes", "discovery_limit_minutes", "robot", "maps")
FIELDS = ["experiment", "variant", "root_seed", "world", "strategy", "run", "index", "attempt", "replaced", "seed",
          "steps", "reached_goal", "timed_out", "sim_time_s", "wall_time_s", "failed", "error", "exploring_steps"]
ROOT_ATTRS = ["file_type", "format_version", "kind", "experiment", "config_yaml", "config_hash", "scale_names",
              "strategy_names", "world_names", "task_count", "shard_index", "shard_count", "msnav_version",
              "git_commit", "hdf5_version", "ode_version", "eigen_version", "tbb_version", "yaml_cpp_version",
              "created_utc", "host", "variant_names", "root_seeds", "numerics", "command_line", "threads", "trajectories"]


@unittest.skipUnless(MSNAV and os.path.exists(MSNAV), "MSNAV_BIN (the built msnav) is not set")
class ResultsSchema(unittest.TestCase):
    def run_experiment(self, name, *sets):
        out = os.path.join(self.tmp.name, name + ".h5")
        args = [MSNAV, "run", os.path.join(ROOT, "experiments", name + ".yaml"), "--quiet", "--out", out]
        for s in sets:
            args += ["--set", s]
        subprocess.run(args, check=True)
        self.sets = sets
        return h5py.File(out, "r")

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def check_common(self, f, kind, leaf):
        for a in ROOT_ATTRS:
            self.assertIn(a, f.attrs, a)
        self.assertEqual(f.attrs["file_type"], "msnav-results")
        self.assertEqual(f.attrs["format_version"], 2)
        self.assertEqual(f.attrs["kind"], kind)
        self.assertIsInstance(f.attrs["config_yaml"], str)
        self.assertIn("params:", f.attrs["config_yaml"])
        t = f["trials"][:]
        self.assertEqual(list(t.dtype.names), FIELDS)
        self.assertEqual(t.dtype["seed"], np.uint64)
        self.assertEqual(t.dtype["steps"], np.int64)
        self.assertEqual(t.dtype["world"].itemsize, 64)
        self.assertEqual(t.dtype["root_seed"], np.uint64)
        self.assertGreater(len(t), 0)
        exp = f.attrs["experiment"]
        scales = list(f.attrs["scale_names"])
        self.assertEqual(list(f.attrs["variant_names"]), ["default"])
        v = f["variants/default"]
        # The variant's record holds the command line's sets, in their order, as YAML:
        # those a variant may change (docs/experiments.md), not the tasks (runs, episodes).
        want = {k: yaml.safe_load(x) for k, x in (a.split("=", 1) for a in self.sets)
                if k.split(".")[0] in VARIANT_KEYS}
        self.assertEqual(yaml.safe_load(v.attrs["overrides"]), want)
        self.assertEqual(list(yaml.safe_load(v.attrs["overrides"])), list(want))
        self.assertIn("params:", v.attrs["config_yaml"])
        for row in t:
            self.assertEqual(row["variant"].decode(), "default")
            self.assertEqual(row["root_seed"], f.attrs["root_seeds"][0])
            self.assertEqual((row["attempt"], row["replaced"]), (0, 0))
            g = f[f"{exp}/default/seed_{row['root_seed']}/{row['world'].decode()}/{row['strategy'].decode()}"
                  f"/run_{row['run']}/{leaf}_{row['index']}"]
            traj, dom = g["trajectory"], g["dominant_scale"]
            self.assertEqual(traj.shape, (row["steps"], 3))
            self.assertEqual(traj.dtype, np.float32)
            self.assertEqual(dom.shape, (row["steps"],))
            self.assertEqual(dom.dtype, np.int8)
            self.assertIsNotNone(traj.compression)
            d = dom[:]
            self.assertTrue(((d >= -1) & (d < len(scales))).all())
            self.assertEqual(row["exploring_steps"], int((d < 0).sum()))
            self.assertEqual(g.attrs["steps"], row["steps"])
            self.assertEqual(g.attrs["seed"], row["seed"])
            # Positions stay inside the arena.
            self.assertLess(np.abs(traj[:, :2]).max(), 10.0)
        for w in f.attrs["world_names"]:
            g = f[f"worlds/{w}"]
            self.assertIn("name: " + w, g.attrs["yaml"])
            self.assertEqual(g["arena_size"].shape, (2,))
            self.assertEqual(g["walls"].shape[1], 5)
            self.assertEqual(g["start"].shape, (3,))
            self.assertEqual(g["goal"].shape, (3,))
        return t

    def check_units(self, f):
        """Every dataset says its units and meaning; /trials says each field's, in order."""
        undescribed = []

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                for a in ("units", "description"):
                    if not isinstance(obj.attrs.get(a), str):
                        undescribed.append(f"{name}: {a}")
        f.visititems(visit)
        self.assertEqual(undescribed, [])
        t = f["trials"]
        units, descriptions = list(t.attrs["field_units"]), list(t.attrs["field_descriptions"])
        self.assertEqual(len(units), len(t.dtype.names))
        self.assertEqual(len(descriptions), len(t.dtype.names))
        self.assertNotIn("not described", descriptions)
        by_field = dict(zip(t.dtype.names, units))
        self.assertEqual((by_field["sim_time_s"], by_field["wall_time_s"], by_field["steps"]),
                         ("s", "s", "steps"))
        self.assertIn("counted steps", dict(zip(t.dtype.names, descriptions))["steps"])
        w = f["worlds"][list(f.attrs["world_names"])[0]]
        self.assertEqual(w["walls"].attrs["units"], "m, m, m, m, rad")
        self.assertEqual(w["goal"].attrs["units"], "m, m, m")

    def check_map(self, g, scales):
        nx, ny = len(g["x"]), len(g["y"])
        for s in scales:
            self.assertEqual(g[s]["place_rates"].shape, (g[s].attrs["n_cells"], ny, nx))
            self.assertEqual(g[s]["reward"].shape, (ny, nx))
            self.assertGreater(g[s].attrs["sigma_r"], 0)
            r = g[s]["reward"][:]
            self.assertTrue(np.isfinite(r).any())

    def test_path_efficiency(self):
        with self.run_experiment("smoke", "mapping.oja_hours=0.05", "mapping.adjacency_hours=0.05",
                                 "time_limit_minutes=3", "maps.resolution=1.0") as f:
            t = self.check_common(f, "path_efficiency", "trial")
            self.assertEqual(len(t), 8)
            self.assertEqual(f.attrs["task_count"], 8)
            for w in f.attrs["world_names"]:
                self.check_map(f[f"maps/default/seed_1/{w}/mapping"], f.attrs["scale_names"])
            self.assertEqual(f["worlds/env3_two_obstacles/walls"].shape, (2, 5))
            self.check_units(f)
            sys.path.insert(0, os.path.join(ROOT, "python"))
            import msnav
            with msnav.load(f.filename) as res:
                self.assertEqual(res.field_units["sim_time_s"], "s")
                self.assertIn("time limit", res.field_descriptions["timed_out"])
            g = f["maps/default/seed_1/env1_open/mapping"]
            self.assertEqual((g["x"].attrs["units"], g["large/reward"].attrs["units"]), ("m", "1"))
            traj = f["smoke/default/seed_1/env1_open/medium/run_0/trial_0/trajectory"]
            self.assertEqual(traj.attrs["units"], "m, m, rad")

    def test_merged_shards_keep_the_units(self):
        sets = ["mapping.oja_hours=0.05", "mapping.adjacency_hours=0.05", "time_limit_minutes=3",
                "maps.resolution=2.0"]
        shards = []
        for k in (0, 1):
            out = os.path.join(self.tmp.name, f"shard{k}.h5")
            args = [MSNAV, "run", os.path.join(ROOT, "experiments", "smoke.yaml"), "--quiet",
                    "--out", out, "--shard", f"{k}/2"]
            for s in sets:
                args += ["--set", s]
            subprocess.run(args, check=True)
            shards.append(out)
            with h5py.File(out, "r") as f:
                self.check_units(f)
        merged = os.path.join(self.tmp.name, "merged.h5")
        subprocess.run([MSNAV, "merge", merged] + shards, check=True)
        with h5py.File(merged, "r") as f:
            self.check_units(f)
            self.assertEqual(f.attrs["shard_count"], 1)

    def test_policy_learning(self):
        with self.run_experiment("smoke_policy", "runs=1", "episodes=3", "time_limit_minutes=3",
                                 "maps.episodes=[0, 2]") as f:
            t = self.check_common(f, "policy_learning", "episode")
            self.assertEqual(sorted(set(t["index"])), [0, 1, 2])
            self.assertEqual(len(t), 2 * 3)
            m = "maps/default/seed_3/env1_open"
            self.check_map(f[f"{m}/multiscale/run_0/episode_2"], ["small", "medium", "large"])
            self.check_map(f[f"{m}/large/run_0/episode_0"], ["large"])
            self.assertNotIn("small", f[f"{m}/large/run_0/episode_0"])
            self.check_units(f)

    def test_without_trajectories(self):
        """`trajectories: false`: the same rows, exploring_steps kept, no per-trial groups,
        and the package says why a path is not there."""
        sets = ("runs=1", "episodes=3", "time_limit_minutes=3", "maps.enabled=false")
        with self.run_experiment("smoke_policy", *sets) as f:
            full = f["trials"][:]
        os.rename(os.path.join(self.tmp.name, "smoke_policy.h5"), os.path.join(self.tmp.name, "full.h5"))
        with self.run_experiment("smoke_policy", *sets, "trajectories=false") as f:
            bare = f["trials"][:]
            self.assertEqual(f.attrs["trajectories"], 0)
            self.assertNotIn(f.attrs["experiment"], f)
            self.assertIn("trajectories: false", f.attrs["config_yaml"])
            self.check_units(f)
        for field in ("steps", "seed", "exploring_steps", "timed_out"):
            self.assertEqual(list(bare[field]), list(full[field]), field)
        self.assertTrue((bare["exploring_steps"] <= bare["steps"]).all())
        self.assertTrue((bare["exploring_steps"][bare["index"] == 0] == bare["steps"][bare["index"] == 0]).all())
        sys.path.insert(0, os.path.join(ROOT, "python"))
        import msnav
        with msnav.load(os.path.join(self.tmp.name, "smoke_policy.h5")) as res:
            self.assertFalse(res.has_trajectories)
            with self.assertRaisesRegex(msnav.ResultsError, "trajectories: false"):
                res.trajectory(0)

    def test_decisions(self):
        """`decisions: true`: each episode's decisions beside its path, described, and read
        with named columns; every drive's row is at a step its scale leads, and a run
        without the key has none and says so."""
        sets = ("runs=1", "episodes=3", "time_limit_minutes=3", "maps.enabled=false", "decisions=true")
        with self.run_experiment("smoke_policy", *sets) as f:
            self.check_units(f)
            self.assertIn("decisions: true", f.attrs["config_yaml"])
            exp = f.attrs["experiment"]
            widths = {}
            for strategy, scales in (("large", 1), ("multiscale", 3)):
                g = f[f"{exp}/default/seed_3/env1_open/{strategy}/run_0"]
                for episode in g:
                    self.assertEqual(g[episode]["decisions"].shape[1], 5 + 16 * scales, episode)
                    self.assertEqual(g[episode]["decisions"].dtype, np.float32)
                    widths[(strategy, episode)] = g[episode]["decisions"].shape[0]
            self.assertEqual(widths[("large", "episode_0")], 0)  # episode 0 explores: no decision
        kept = os.path.join(self.tmp.name, "decisions.h5")
        os.rename(os.path.join(self.tmp.name, "smoke_policy.h5"), kept)
        sys.path.insert(0, os.path.join(ROOT, "python"))
        import msnav
        with msnav.load(kept) as res:
            t = res.trials
            row = t[(t.strategy == "multiscale") & (t["index"] == 1)].index[0]
            d, path = res.decisions(row), res.trajectory(row)
            self.assertEqual(list(d.columns[:5]), ["step", "outcome", "heading", "dominant_scale", "cooled_scale"])
            self.assertEqual(len(d.columns), 5 + 16 * 3)
            self.assertTrue((d.cooled_scale == -1).all())  # msnav's default has no cooldown
            self.assertIn("q_small_0", d.columns)
            self.assertIn("predicted_large_7", d.columns)
            self.assertTrue(set(d.outcome) <= {"drive", "no valid scale", "loop"})
            drives = d[d.outcome == "drive"]
            self.assertGreater(len(drives), 0)
            led = path.set_index("step").dominant_scale
            self.assertTrue((led.loc[drives.step].to_numpy() == drives.dominant_scale.to_numpy()).all())
            self.assertTrue(d.heading[d.outcome == "no valid scale"].isna().all())
            self.assertTrue((d.step.diff().dropna() >= 0).all())
            where = res.trial_group_path(row) + "/decisions"
        with h5py.File(kept, "r+") as f:  # a file of a build before the cooled column: 4 fixed columns
            table = f[where][()]
            del f[where]
            f[where] = np.delete(table, 4, axis=1)
        with msnav.load(kept) as res:
            old = res.decisions(row)
            self.assertTrue(old.cooled_scale.isna().all())
            self.assertTrue(old.drop(columns="cooled_scale").equals(d.drop(columns="cooled_scale")))
        with h5py.File(kept, "r+") as f:  # a foreign table: one column
            del f[where]
            f[where] = np.arange(3, dtype=np.float32)
        with msnav.load(kept) as res:
            with self.assertRaisesRegex(msnav.ResultsError, f"{where} has shape"):
                res.decisions(row)
        with self.run_experiment("smoke_policy", *sets[:-1]) as f:
            self.assertNotIn("decisions", f[f"{f.attrs['experiment']}/default/seed_3/env1_open/large/run_0/episode_1"])
        with msnav.load(os.path.join(self.tmp.name, "smoke_policy.h5")) as res:
            with self.assertRaisesRegex(msnav.ResultsError, "decisions: true"):
                res.decisions(1)


if __name__ == "__main__":
    unittest.main()
