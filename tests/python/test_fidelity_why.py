"""The fidelity study's pieces: the trap measure (msnav.fidelity_why.rival_maximum) on
maps whose peaks and saddles are known by construction, and the study's variants
(msnav.study) keeping msnav's enum values such as `off`; the study script's source pin
and its trajectory-less stage files."""
import os
import subprocess
import sys
import unittest
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))

import yaml  # noqa: E402

from msnav import stages, study  # noqa: E402
from msnav.fidelity_why import rival_maximum  # noqa: E402

X = np.linspace(-10, 10, 81)  # 0.25 m cells
GX, GY = np.meshgrid(X, X)
GOAL = (2.0, -2.0)


def bump(cx, cy, height, width=2.0):
    return height * np.exp(-((GX - cx) ** 2 + (GY - cy) ** 2) / (2 * width ** 2))


class RivalMaximum(unittest.TestCase):
    def test_a_map_rising_to_the_goal_has_no_rival(self):
        cone = 1.0 - np.hypot(GX - GOAL[0], GY - GOAL[1]) / 30.0
        r = rival_maximum(cone, X, X, GOAL)
        self.assertAlmostEqual(r["goal_peak"], 1.0)
        self.assertIsNone(r["rival"])

    def test_a_second_bump_is_the_rival_and_its_saddle_is_the_valley_between(self):
        # Background 0.3, the goal bump to 1.0, a rival bump of 0.5 at (-6, 3): 9.43 m
        # away. Both bumps are narrow (sd 1.4 m), so the valley between is the background.
        m = 0.3 + bump(*GOAL, 0.7, 1.4) + bump(-6.0, 3.0, 0.5, 1.4)
        r = rival_maximum(m, X, X, GOAL)
        self.assertAlmostEqual(r["goal_peak"], 1.0, places=6)
        self.assertAlmostEqual(r["rival"], 0.8, places=6)
        self.assertEqual(r["at"], (-6.0, 3.0))
        self.assertAlmostEqual(r["distance_m"], np.hypot(8.0, 5.0), places=6)
        self.assertGreater(r["saddle"], 0.3)
        self.assertLess(r["saddle"], 0.31)

    def test_a_rival_higher_than_the_goal_is_still_the_rival(self):
        m = 0.2 + bump(*GOAL, 0.5, 1.4) + bump(-6.0, 3.0, 0.8, 1.4)
        r = rival_maximum(m, X, X, GOAL)
        self.assertAlmostEqual(r["rival"], 1.0, places=6)
        self.assertAlmostEqual(r["goal_peak"], 0.7, places=6)

    def test_an_obstacle_across_the_map_walls_the_rival_off(self):
        m = 0.3 + bump(*GOAL, 0.7, 1.4) + bump(-6.0, 3.0, 0.5, 1.4)
        m[:, 40] = np.nan  # a wall along x = 0, end to end
        r = rival_maximum(m, X, X, GOAL)
        self.assertEqual(r["saddle"], -np.inf)
        self.assertAlmostEqual(r["rival"], 0.8, places=6)

    def test_a_gap_in_the_wall_is_the_saddle(self):
        # A wall along x = 0 with one gap at y = 8 (one cell), where the map is 0.4.
        m = 0.3 + bump(*GOAL, 0.7, 1.4) + bump(-6.0, 3.0, 0.5, 1.4)
        m[:, 40] = np.nan
        gap = int(np.argmin(np.abs(X - 8.0)))
        m[gap, 40] = 0.25  # below the background: the only way through
        r = rival_maximum(m, X, X, GOAL)
        self.assertAlmostEqual(r["saddle"], 0.25, places=9)


class StudyVariants(unittest.TestCase):
    def test_msnav_yaml_keeps_off_and_on_as_words(self):
        doc = study.load_msnav_yaml("a: off\nb: true\nc: no\nd: [on, False]\ne: 1.5\n")
        self.assertEqual(doc, {"a": "off", "b": True, "c": "no", "d": ["on", False], "e": 1.5})

    def test_a_choice_taken_back_sets_the_default_word_and_is_written_quoted(self):
        choices = {"scale_cooldown": {"params.scale_cooldown": "as_coded"}}
        config = study.load_msnav_yaml("params: {scale_cooldown: off, exploit_oja: false}\n")
        variants = study.study_variants("policy_learning", choices, config)
        back = next(v for v in variants if v["name"] == "authors_without_scale_cooldown")
        self.assertEqual(back["set"], {"params.scale_cooldown": "off"})
        self.assertIn("params.scale_cooldown: 'off'", yaml.safe_dump(back))


if __name__ == "__main__":
    unittest.main()


def load_fidelity_script():
    """scripts/fidelity as a module (it has no .py suffix)."""
    from importlib.machinery import SourceFileLoader
    import importlib.util
    path = Path(__file__).resolve().parents[2] / "scripts" / "fidelity"
    loader = SourceFileLoader("fidelity_script", str(path))
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader(loader.name, loader))
    loader.exec_module(module)
    return module


def assert_the_stage_but_its_output(test, fid, stage, variants, base="screen"):
    """A stage that takes the screen's name (or `base`'s) writes that stage's experiment
    files, its own output file aside (so that stage's trials), for both experiments."""
    for kind in ("path_efficiency", "policy_learning"):
        screen = yaml.safe_load(fid.write_stage(base, kind, [1, 2, 3], variants).read_text())
        mine = yaml.safe_load(fid.write_stage(stage, kind, [1, 2, 3], variants).read_text())
        test.assertEqual(Path(mine.pop("output")).name, f"{fid.SHORT[kind]}_{stage}.h5")
        screen.pop("output")
        test.assertEqual(mine, screen)


class StageBuild(unittest.TestCase):
    """A stage whose files are all there builds and runs nothing (so --stage all on a
    checkout with some stages done builds only the pinned commits still needed); one
    with a file missing builds its study's msnav and runs."""

    def main(self, stage, present, mapped=True, also=()):
        """The calls --stage `stage` makes with its first `present` outputs there: build, map
        (networks), run (with the network file it reads, if any). `mapped`: msnav map succeeds
        (and writes the file)."""
        import tempfile
        from unittest import mock
        fid = load_fidelity_script()
        calls = self.calls = []

        def map_networks(experiment, output, threads):
            calls.append("networks")
            if mapped:
                Path(output).write_bytes(b"")
            return mapped
        with tempfile.TemporaryDirectory() as tmp:
            root = Path(tmp)
            fid.MAIN_RESULTS = root
            study = fid.study_dir(stage)
            study.mkdir(parents=True, exist_ok=True)
            fid.use_study(study)
            for name in [*fid.stage_outputs(stage, ["path_efficiency", "policy_learning"])[:present], *also]:
                (study / name).write_bytes(b"")
            fakes = {"setup_and_build": lambda: calls.append("build"),
                     "write_stage": lambda *a: root / "x.yaml", "check_source": lambda *a: None,
                     "msnav_binary": lambda: "msnav", "log_invocation": lambda *a: None,
                     "run": lambda *a: calls.append(("run", a[4] and Path(a[4]).name)), "map_networks": map_networks}
            with mock.patch.multiple(fid, **fakes), mock.patch.object(sys, "argv", ["fidelity", "--stage", stage]):
                fid.main()
        return calls

    def test_a_finished_stage_builds_nothing(self):
        self.assertEqual(stages.stage_outputs("history_map_reading"), ["exp1_history_map_reading.h5",
                                                                        "exp1_history_map_reading_networks.h5"])
        self.assertEqual(stages.stage_outputs("final", ["policy_learning"]), ["exp2_final.h5"])
        self.assertEqual(self.main("history_map_reading", 2), [])
        self.assertEqual(self.main("history_map_reading", 1), ["build", "networks"])
        # both missing: it maps first and the run reads the networks, so each mapping runs once
        self.assertEqual(self.main("history_map_reading", 0),
                         ["build", "networks", ("run", "exp1_history_map_reading_networks.h5")])
        self.assertEqual(self.main("history_mask", 0), ["build", ("run", None)])   # a stage without networks
        # one that reads another stage's networks maps nothing, and needs that stage's file
        self.assertEqual(self.main("overlap_cut_maps", 0, also=["exp1_overlap_cut_networks.h5"]),
                         ["build", ("run", "exp1_overlap_cut_networks.h5")])
        with self.assertRaises(SystemExit) as cm:
            self.main("overlap_cut_maps", 0)
        self.assertIn("--stage overlap_cut writes", str(cm.exception))
        self.assertEqual(self.main("overlap_cut_maps", 1), [])

    def test_a_failed_mapping_runs_without_networks_and_then_fails(self):
        """msnav map exits 1 when a mapping's goal discovery fails and writes nothing: the run
        then maps itself and records the failed trials, and the stage exits with a message."""
        with self.assertRaises(SystemExit) as cm:
            self.main("history_map_reading", 0, mapped=False)
        self.assertIn("a mapping failed", str(cm.exception))
        self.assertEqual(self.calls, ["build", "networks", ("run", None)])


class StudySource(unittest.TestCase):
    """The study's pin: the first stage records the binary's commit; a binary of a dirty
    tree, or of a commit whose src/ differs from the pinned one, is refused; one of the
    same code is accepted."""

    def setUp(self):
        import subprocess
        import tempfile
        self.fid = load_fidelity_script()
        self.tmp = tempfile.TemporaryDirectory()
        self.fid.SOURCE = Path(self.tmp.name) / "source.json"
        self.git = lambda *a: subprocess.run(["git", "-C", str(self.fid.ROOT)] + list(a), capture_output=True,
                                             text=True).stdout.strip()
        if not self.git("rev-parse", "HEAD"):
            self.skipTest("not a git checkout")

    def tearDown(self):
        self.tmp.cleanup()

    def fake_msnav(self, version):
        path = Path(self.tmp.name) / "msnav"
        path.write_text(f"#!/bin/sh\necho 'msnav 0.1.0 ({version})'\n")
        path.chmod(0o755)
        return str(path)

    def test_pins_then_refuses_other_code(self):
        import json
        head = self.git("rev-parse", "--short=12", "HEAD")
        with self.assertRaisesRegex(SystemExit, "uncommitted changes"):
            self.fid.check_source(self.fake_msnav(head + "-dirty"))
        self.assertFalse(self.fid.SOURCE.exists())
        self.fid.check_source(self.fake_msnav(head))
        self.assertEqual(json.loads(self.fid.SOURCE.read_text())["commit"], head)
        self.fid.check_source(self.fake_msnav(self.git("rev-parse", "HEAD")))  # the same commit, long
        # A commit whose code differs: the one before the last change to src/.
        changed = self.git("log", "--format=%H", "-n", "2", "--", "src").split()
        if len(changed) < 2:
            self.skipTest("history too shallow for a commit with other code")
        with self.assertRaisesRegex(SystemExit, "differ"):
            self.fid.check_source(self.fake_msnav(changed[1]))


class StudyFiles(unittest.TestCase):
    def assert_same_but(self, test, base, keys):
        """Two stages' experiment files agree but for `keys` and their replacement caps:
        the same name, seeds and mapping, so the same networks and trials."""
        for key in keys:
            del base[key], test[key]
        base["params"].pop("replacement_cap"), test["params"].pop("replacement_cap")
        self.assertEqual(test, base)

    def test_the_own_stage_is_a_study_of_its_own_on_the_screens_trials(self):
        import tempfile
        fid = load_fidelity_script()
        self.assertEqual(fid.study_dir("own"), fid.MAIN_RESULTS / "own")
        self.assertEqual(fid.study_dir("screen"), fid.MAIN_RESULTS)
        self.assertEqual(fid.study_dir("report"), fid.MAIN_RESULTS)  # the report reads every study
        with tempfile.TemporaryDirectory() as tmp:
            fid.use_study(Path(tmp) / "own")
            self.assertEqual(fid.SOURCE, Path(tmp) / "own" / "source.json")
            fid.EXPERIMENTS = Path(tmp)
            doc = yaml.safe_load(fid.write_stage("own", "policy_learning", [1, 2, 3], fid.OWN).read_text())
            # The screen's name (so its mapping and trial seeds), size and replacement cap.
            self.assertEqual(doc["name"], "fidelity_exp2_screen")
            self.assertEqual((doc["runs"], doc["episodes"]), (2, 16))
            self.assertEqual(doc["params"]["replacement_cap"], fid.STAGES["screen"].cap)
            self.assertFalse(doc["trajectories"])
            self.assertEqual(Path(doc["output"]).name, "exp2_own.h5")
            self.assertEqual(Path(doc["output"]).parent.name, "own")
            self.assertEqual([v["name"] for v in doc["variants"]],
                             ["default_with_cooldown_every_decision", "authors_with_cooldown_every_decision"])
            self.assertEqual({v["set"]["params.scale_cooldown"] for v in doc["variants"]}, {"every_decision"})

    def test_the_rivals_stage_is_the_finals_in_env4_at_other_seeds_with_maps(self):
        """Mapping and trial seeds derive from the root seed, the experiment's name and the
        world's: so the rivals file holds exactly the finals' Env 4 at its seeds, if every
        other key is the finals'."""
        import tempfile
        fid = load_fidelity_script()
        variants = [{"name": "default"}, {"name": "authors_code", "profile": "authors_code"}]
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            final = yaml.safe_load(fid.write_stage("final", "path_efficiency", [1, 2, 3], variants).read_text())
            rivals = yaml.safe_load(fid.write_stage("rivals", "path_efficiency", stages.RIVAL_SEEDS,
                                                    variants).read_text())
        self.assertEqual([Path(w).name for w in rivals["worlds"]], ["env4_occluded_goal.yaml"])
        self.assertIn(rivals["worlds"][0], final["worlds"])
        self.assertEqual(rivals["maps"], {"resolution": 0.25})
        self.assertFalse(rivals["trajectories"])
        self.assertEqual(Path(rivals["output"]).name, "exp1_rivals.h5")
        self.assertTrue(set(stages.RIVAL_SEEDS).isdisjoint(final["root_seeds"]))
        for key in ("worlds", "maps", "root_seeds", "output"):
            del final[key], rivals[key]
        self.assertEqual(rivals, final)  # name, sizes, strategies, cap, variants
        self.assertIn("rivals", fid.UNTRACKED)

    def test_the_pairs_stage_fuses_two_scales_on_the_finals_env4_mappings(self):
        import tempfile
        fid = load_fidelity_script()
        default = [{"name": "default"}]
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            final = yaml.safe_load(fid.write_stage("final", "path_efficiency", [1, 2, 3], default).read_text())
            pairs = yaml.safe_load(fid.write_stage("pairs", "path_efficiency", stages.PAIR_SEEDS, default).read_text())
        self.assertEqual([Path(w).name for w in pairs["worlds"]], ["env4_occluded_goal.yaml"])
        self.assertEqual(pairs["strategies"], [{"name": "medium_large", "scales": ["medium", "large"]},
                                               {"name": "small_medium", "scales": ["small", "medium"]}])
        self.assertEqual(pairs["trials"], 10)
        self.assertEqual(pairs["root_seeds"], list(range(1, 10)))
        self.assertEqual(Path(pairs["output"]).name, "exp1_pairs.h5")
        self.assertNotIn("pairs", fid.UNTRACKED)  # no maps, no paths: small enough to track
        for key in ("worlds", "strategies", "trials", "root_seeds", "output"):
            del final[key], pairs[key]
        self.assertEqual(pairs, final)  # the finals' name, mapping, limit, cap: their networks

    def test_the_cooldown_stage_reruns_the_pairs_trials_with_the_own_cooldown(self):
        """The cooldown test: the own study's variant (its code, its directory) on the pairs
        test's trials: the finals' name and Env 4 mapping, the pairs' seeds and first 10
        trials, multiscale beside medium + large, first attempts only."""
        import tempfile
        fid = load_fidelity_script()
        self.assertEqual(fid.study_dir("cooldown"), fid.MAIN_RESULTS / "own")
        variants = fid.stage_variants("path_efficiency", "cooldown")
        self.assertEqual(variants, [{"name": "authors_with_cooldown_every_decision", "profile": "authors_code",
                                     "set": {"params.scale_cooldown": "every_decision"}}])
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp) / "own")
            final = yaml.safe_load(fid.write_stage("final", "path_efficiency", [1, 2, 3], variants).read_text())
            test = yaml.safe_load(fid.write_stage("cooldown", "path_efficiency", stages.PAIR_SEEDS,
                                                  variants).read_text())
        self.assertEqual([Path(w).name for w in test["worlds"]], ["env4_occluded_goal.yaml"])
        self.assertEqual(test["strategies"], ["multiscale", {"name": "medium_large", "scales": ["medium", "large"]}])
        self.assertEqual((test["trials"], test["root_seeds"]), (10, list(range(1, 10))))
        self.assertEqual(test["params"]["replacement_cap"], 0)
        self.assertEqual(Path(test["output"]).parent.name, "own")
        self.assertNotIn("cooldown", fid.UNTRACKED)
        # The finals' name and mapping: their networks.
        self.assert_same_but(test=test, base=final, keys=("worlds", "strategies", "trials", "root_seeds", "output"))

    def test_the_escape_stage_reruns_the_rivals_large_trials_with_the_own_cooldown(self):
        """The escape test: the own study's cooldown from msnav's default on the rivals
        stage's trials (the finals' name and Env 4 mapping, its seeds), the large scale
        alone, the first 10 trials, first attempts only."""
        import tempfile
        fid = load_fidelity_script()
        self.assertEqual(fid.study_dir("escape"), fid.MAIN_RESULTS / "own")
        variants = fid.stage_variants("path_efficiency", "escape")
        self.assertEqual(variants, [{"name": "default_with_cooldown_every_decision",
                                     "set": {"params.scale_cooldown": "every_decision"}}])
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp) / "own")
            rivals = yaml.safe_load(fid.write_stage("rivals", "path_efficiency", stages.RIVAL_SEEDS,
                                                    variants).read_text())
            test = yaml.safe_load(fid.write_stage("escape", "path_efficiency", fid.stage_seeds("escape", [1]),
                                                  variants).read_text())
        self.assertEqual(test["worlds"], rivals["worlds"])
        self.assertEqual((test["strategies"], test["trials"]), (["large"], 10))
        self.assertEqual(test["root_seeds"], [4, 5, 6, 7, 8, 9])
        self.assertEqual(test["params"]["replacement_cap"], 0)
        self.assertEqual(Path(test["output"]).parent.name, "own")
        self.assertNotIn("escape", fid.UNTRACKED)
        # The rivals' name, seeds and mapping: their networks.
        self.assert_same_but(test=test, base=rivals, keys=("strategies", "trials", "output", "maps"))

    def test_the_own_pairs_stage_reruns_the_own_final_env4_trials_with_two_scale_fusions(self):
        """The own-cooldown pairs test: both own variants on the own_final stage's trials
        (the finals' name, seeds 1-3 and Env 4 mapping), small + medium and medium +
        large, the first 10 trials, first attempts only, in the own study."""
        import tempfile
        fid = load_fidelity_script()
        self.assertEqual(fid.study_dir("own_pairs"), fid.MAIN_RESULTS / "own")
        variants = fid.stage_variants("path_efficiency", "own_pairs")
        self.assertEqual([v["name"] for v in variants], ["default_with_cooldown_every_decision",
                                                         "authors_with_cooldown_every_decision"])
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp) / "own")
            own_final = yaml.safe_load(fid.write_stage("own_final", "path_efficiency", [1, 2, 3],
                                                       variants).read_text())
            test = yaml.safe_load(fid.write_stage("own_pairs", "path_efficiency",
                                                  fid.stage_seeds("own_pairs", [7]), variants).read_text())
        self.assertEqual(len(test["worlds"]), 1)
        self.assertTrue(test["worlds"][0].endswith("/worlds/env4_occluded_goal.yaml"))
        self.assertIn(test["worlds"][0], own_final["worlds"])
        self.assertEqual([s["scales"] for s in test["strategies"]], [["small", "medium"], ["medium", "large"]])
        self.assertEqual(test["trials"], 10)
        self.assertEqual(test["root_seeds"], [1, 2, 3])  # the stage's own, whatever --seeds says
        self.assertEqual(test["params"]["replacement_cap"], 0)
        self.assertEqual(Path(test["output"]).parent.name, "own")
        self.assertNotIn("own_pairs", fid.UNTRACKED)
        # The own_final stage's name, seeds and variants.
        self.assert_same_but(test=test, base=own_final, keys=("worlds", "strategies", "trials", "output"))

    def test_the_first_turn_stage_runs_the_profile_with_and_without_carried_activity(self):
        """The first-turn test: authors_code and authors_code with episode_activity reset,
        Experiment 2 only, every strategy, one run of 11 episodes with paths, seeds 3-5,
        first attempts, untracked (its paths)."""
        import tempfile
        fid = load_fidelity_script()
        self.assertNotIn("path_efficiency", fid.STAGES["first_turn"].sizes)
        variants = [{"name": "authors_code", "profile": "authors_code"},
                    {"name": "authors_without_episode_activity", "profile": "authors_code",
                     "set": {"params.episode_activity": "reset"}}]
        by_name = {v["name"]: v for v in variants}
        fid.all_variants = lambda kind: [{"name": "default"}] + variants  # no binary needed
        self.assertEqual(fid.stage_variants("policy_learning", "first_turn"),
                         [by_name[n] for n in fid.FIRST_TURN_VARIANTS])
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp))
            test = yaml.safe_load(fid.write_stage("first_turn", "policy_learning", fid.stage_seeds("first_turn", [1]),
                                                  variants).read_text())
        self.assertEqual((test["runs"], test["episodes"]), (1, 11))
        self.assertEqual(test["strategies"], ["small", "medium", "large", "multiscale"])
        self.assertEqual(test["root_seeds"], [3, 4, 5])
        self.assertEqual(test["params"]["replacement_cap"], 0)
        self.assertTrue(test.get("trajectories", True))  # the default: paths kept
        self.assertEqual(test["maps"], {"enabled": False})
        self.assertIn("first_turn", fid.UNTRACKED)
        self.assertIn("first_turn", fid.WITH_PATHS)

    def test_the_own_final_stage_is_the_finals_with_the_own_variants(self):
        """At full size the own variants run under the finals' name and sizes, so on their
        mappings and trial seeds, into the own study's directory."""
        import tempfile
        fid = load_fidelity_script()
        self.assertEqual(fid.study_dir("own_final"), fid.MAIN_RESULTS / "own")
        self.assertEqual(fid.stage_variants("policy_learning", "own_final"), fid.OWN)
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            for kind in ("path_efficiency", "policy_learning"):
                fid.use_study(Path(tmp))
                final = yaml.safe_load(fid.write_stage("final", kind, [1, 2, 3], fid.OWN).read_text())
                fid.use_study(Path(tmp) / "own")
                own = yaml.safe_load(fid.write_stage("own_final", kind, [1, 2, 3], fid.OWN).read_text())
                self.assertEqual(Path(own.pop("output")).parent.name, "own")
                final.pop("output")
                self.assertEqual(own, final)

    def test_the_top_two_stage_is_the_finals_at_more_seeds(self):
        """The top two run under the finals' name and sizes (so on the finals' mappings and
        trial seeds, were the finals run at those seeds), at seeds the study has not run."""
        import tempfile
        fid = load_fidelity_script()
        self.assertEqual(fid.study_dir("top_two"), fid.MAIN_RESULTS)
        self.assertFalse(set(stages.MORE_SEEDS) & {1, 2, 3})
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp))
            for kind in ("path_efficiency", "policy_learning"):
                variants = [{"name": n} for n in fid.TOP_TWO]
                final = yaml.safe_load(fid.write_stage("final", kind, [1, 2, 3], variants).read_text())
                top = yaml.safe_load(fid.write_stage("top_two", kind, fid.stage_seeds("top_two", [1, 2, 3]),
                                                     variants).read_text())
                self.assertEqual(top.pop("root_seeds"), stages.MORE_SEEDS)
                self.assertEqual(Path(top.pop("output")).name, f"{fid.SHORT[kind]}_top_two.h5")
                # Experiment 1 keeps first attempts only: the view the ranking reads.
                self.assertEqual(top["params"].pop("replacement_cap"),
                                 {"path_efficiency": 0, "policy_learning": 10}[kind])
                final.pop("root_seeds"), final.pop("output"), final["params"].pop("replacement_cap")
                self.assertEqual(top, final)

    def test_the_replay_stage_is_the_screen_with_the_papers_replay(self):
        """The replay stage: the screen's name, sizes, seeds and cap (so its trials), with the
        paper's trajectory replay from either base as its only variants, tracked."""
        import tempfile
        fid = load_fidelity_script()
        self.assertEqual(fid.study_dir("replay"), fid.MAIN_RESULTS)
        self.assertTrue(fid.STAGES["replay"].tracked)
        replayed = {"params.replay": "trajectory"}
        variants = fid.stage_variants("policy_learning", "replay")
        self.assertEqual([(v["name"], v.get("profile"), v["set"]) for v in variants],
                         [("default_with_trajectory_replay", None, replayed),
                          ("authors_with_trajectory_replay", "authors_code", replayed)])
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp))
            assert_the_stage_but_its_output(self, fid, "replay", stages.REPLAY)

    def test_the_random_walk_stage_is_the_finals_singles_never_valid(self):
        """The random-walk stage: the finals' name, seeds and Experiment 2 cap (so each run's
        episode 0 is the finals' own), the single scales only, and one variant: the profile
        with a validity threshold no reward rate reaches (the clamp), tracked."""
        import tempfile
        fid = load_fidelity_script()
        self.assertEqual(fid.study_dir("random_walk"), fid.MAIN_RESULTS)
        self.assertTrue(fid.STAGES["random_walk"].tracked)
        [walk] = fid.stage_variants("policy_learning", "random_walk")
        self.assertEqual(walk["profile"], "authors_code")
        self.assertEqual(list(walk["set"]), ["params.validity_threshold"])
        self.assertGreater(walk["set"]["params.validity_threshold"], 1e6)  # reward_clamp's default
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp))
            for kind, cap in (("path_efficiency", 0), ("policy_learning", fid.STAGES["final"].cap)):
                final = yaml.safe_load(fid.write_stage("final", kind, [1, 2, 3], [walk]).read_text())
                doc = yaml.safe_load(fid.write_stage("random_walk", kind, [1, 2, 3], [walk]).read_text())
                self.assertEqual(doc["name"], final["name"])
                self.assertEqual(doc["root_seeds"], [1, 2, 3])
                self.assertEqual(doc["strategies"], ["small", "medium", "large"])
                self.assertEqual(doc["params"]["replacement_cap"], cap)
                self.assertFalse(doc["trajectories"])
                self.assertEqual(doc["runs" if kind == "policy_learning" else "trials"],
                                 1 if kind == "policy_learning" else 10)

    def test_the_loop_detector_stage_is_the_screen_with_the_codes_loop_counting(self):
        """The loop-detector stage: its own study (newer code), the screen's name, sizes, seeds
        and cap (so its trials), the profile beside the profile with the code's loop counting."""
        import tempfile
        fid = load_fidelity_script()
        self.assertEqual(fid.study_dir("loop_detector"), fid.MAIN_RESULTS / "loops")
        self.assertTrue(fid.STAGES["loop_detector"].tracked)
        fid.all_variants = lambda kind: [{"name": "default"}, {"name": "authors_code", "profile": "authors_code"}]
        variants = fid.stage_variants("policy_learning", "loop_detector")
        self.assertEqual([(v["name"], v.get("profile"), v.get("set")) for v in variants],
                         [("authors_code", "authors_code", None),
                          ("authors_with_loop_detector_as_coded", "authors_code",
                           {"params.loop_detector": "as_coded"})])
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp))
            assert_the_stage_but_its_output(self, fid, "loop_detector", variants)

    def test_the_full_size_loop_detector_stage_is_the_finals_with_the_codes_loop_counting(self):
        """The loop-detector test at full size: the loops study (its code), the finals' name,
        sizes, seeds and cap (so their mappings and trials, beside their authors_code rows),
        and the code's loop counting alone."""
        import tempfile
        fid = load_fidelity_script()
        self.assertEqual(fid.study_dir("loop_detector_final"), fid.MAIN_RESULTS / "loops")
        self.assertTrue(fid.STAGES["loop_detector_final"].tracked)
        variants = fid.stage_variants("policy_learning", "loop_detector_final")
        self.assertEqual(variants, stages.LOOP_DETECTOR)
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp))
            assert_the_stage_but_its_output(self, fid, "loop_detector_final", variants, base="final")

    def test_the_full_size_replay_stage_is_the_finals_with_the_papers_replay(self):
        """The paper's replay at full size: the main study, the finals' name, sizes, seeds and
        cap (so their trial seeds, beside their default and authors_code rows), and the two
        trajectory-replay variants, each toggled from one of those two."""
        import tempfile
        fid = load_fidelity_script()
        self.assertEqual(fid.study_dir("replay_final"), fid.MAIN_RESULTS)
        self.assertTrue(fid.STAGES["replay_final"].tracked)
        variants = fid.stage_variants("policy_learning", "replay_final")
        self.assertEqual(variants, stages.REPLAY)
        self.assertTrue(all(v["set"] == {"params.replay": "trajectory"} for v in variants))
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp))
            assert_the_stage_but_its_output(self, fid, "replay_final", variants, base="final")

    def test_the_history_paths_stage_repeats_the_history_stages_first_env4_trials(self):
        """The history-paths test: the history study, the finals' name and the history stage's
        variant (so its mappings and trials), Env 4's large and multiscale agents, the first
        trials, first attempts, with paths and maps, untracked."""
        import tempfile
        fid = load_fidelity_script()
        st = fid.STAGES["history_paths"]
        self.assertEqual(fid.study_dir("history_paths"), fid.MAIN_RESULTS / "history")
        self.assertFalse(st.tracked)
        self.assertTrue(st.paths)
        self.assertEqual(fid.stage_variants("path_efficiency", "history_paths"), stages.HISTORY)
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp))
            history = yaml.safe_load(fid.write_stage("history", "path_efficiency", [1, 2, 3], stages.HISTORY)
                                     .read_text())
            doc = yaml.safe_load(fid.write_stage("history_paths", "path_efficiency", [1, 2, 3], stages.HISTORY)
                                 .read_text())
        self.assertEqual(doc["name"], history["name"])
        self.assertEqual(doc["variants"], history["variants"])
        self.assertEqual(doc["root_seeds"], [1, 2, 3])
        self.assertEqual([Path(w).name for w in doc["worlds"]], ["env4_occluded_goal.yaml"])
        self.assertEqual(doc["strategies"], ["large", "multiscale"])
        self.assertEqual((doc["trials"], doc["params"]["replacement_cap"]), (3, 0))
        self.assertTrue(doc["maps"]["resolution"] > 0)
        self.assertNotEqual(doc.get("trajectories", True), False)

    def test_the_history_decisions_stage_repeats_the_large_scales_trials_with_decisions(self):
        import tempfile
        fid = load_fidelity_script()
        st = fid.STAGES["history_decisions"]
        self.assertEqual(fid.study_dir("history_decisions"), fid.MAIN_RESULTS / "history")
        self.assertEqual((st.tracked, st.paths, st.decisions, st.name), (False, True, True, "final"))
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp))
            paths = yaml.safe_load(fid.write_stage("history_paths", "path_efficiency", [1, 2, 3], stages.HISTORY)
                                   .read_text())
            doc = yaml.safe_load(fid.write_stage("history_decisions", "path_efficiency", [1, 2, 3],
                                                 stages.HISTORY).read_text())
        self.assertEqual(doc["decisions"], True)
        self.assertEqual(doc["strategies"], ["large"])
        self.assertEqual({k: v for k, v in doc.items() if k not in ("output", "decisions", "strategies", "maps")},
                         {k: v for k, v in paths.items() if k not in ("output", "strategies", "maps")})

    def test_the_history_stage_is_the_finals_experiment_1_as_e97aea1_ran_it(self):
        """The history stage: its own study (trial_learning is newer than the main study's
        code), Experiment 1 alone at the finals' name, size and seeds (their trial seeds),
        and the profile with that commit's differences, each a key msnav knows."""
        import tempfile
        fid = load_fidelity_script()
        self.assertEqual(fid.study_dir("history"), fid.MAIN_RESULTS / "history")
        self.assertTrue(fid.STAGES["history"].tracked)
        self.assertEqual(list(fid.STAGES["history"].sizes), ["path_efficiency"])
        [variant] = fid.stage_variants("path_efficiency", "history")
        self.assertEqual(variant["profile"], "authors_code")
        self.assertEqual(variant["set"]["params.scale_cooldown"], "off")             # no cooldown before 528c940
        self.assertEqual(variant["set"]["params.trial_learning"], "oja_and_adjacency")
        self.assertEqual(variant["set"]["params.trial_protocol"], "count_timeouts")
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp))
            final = yaml.safe_load(fid.write_stage("final", "path_efficiency", [1, 2, 3], [variant]).read_text())
            path = fid.write_stage("history", "path_efficiency", [1, 2, 3], [variant])
            doc = yaml.safe_load(path.read_text())
            self.assertEqual({k: v for k, v in doc.items() if k != "output"},
                             {k: v for k, v in final.items() if k != "output"})
            msnav = os.environ.get("MSNAV_BIN")
            if msnav:   # every key resolves: config refuses an unknown key with exit 2
                out = subprocess.run([msnav, "config", str(path)], capture_output=True, text=True)
                self.assertEqual(out.returncode, 0, out.stderr)
                self.assertIn("trial_learning: oja_and_adjacency", out.stdout)
                self.assertIn("place_cells: 500", out.stdout)

    def test_the_mask_stage_changes_e97aea1s_decision_rule_alone_on_the_history_stages_trials(self):
        """The mask test: the history study, tracked, the history stage's name, size and seeds
        (so its mappings and trial seeds) in Env 4 alone, and e97aea1's variant with 0db6241's
        1.5 m mask, then that with no validity threshold: nothing else changed."""
        import tempfile
        fid = load_fidelity_script()
        st = fid.STAGES["history_mask"]
        self.assertEqual(fid.study_dir("history_mask"), fid.MAIN_RESULTS / "history")
        self.assertEqual((st.tracked, st.paths, st.name, st.seeds), (True, False, "final", None))
        variants = fid.stage_variants("path_efficiency", "history_mask")
        self.assertEqual(variants, stages.HISTORY_MASK)
        base = stages.HISTORY[0]["set"]
        changed = [{k: v for k, v in variant["set"].items() if base.get(k) != v} for variant in variants]
        self.assertEqual(changed, [{"params.d_safe": 1.5}, {"params.d_safe": 1.5, "params.validity_threshold": 0.0}])
        self.assertTrue(all(variant["profile"] == "authors_code" for variant in variants))
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp))
            history = yaml.safe_load(fid.write_stage("history", "path_efficiency", [1, 2, 3], stages.HISTORY)
                                     .read_text())
            path = fid.write_stage("history_mask", "path_efficiency", [1, 2, 3], variants)
            doc = yaml.safe_load(path.read_text())
            self.assertEqual([Path(w).name for w in doc["worlds"]], ["env4_occluded_goal.yaml"])
            self.assertEqual({k: v for k, v in doc.items() if k not in ("output", "worlds", "variants")},
                             {k: v for k, v in history.items() if k not in ("output", "worlds", "variants")})
            msnav = os.environ.get("MSNAV_BIN")
            if msnav:   # every key resolves: config refuses an unknown key with exit 2
                out = subprocess.run([msnav, "config", str(path)], capture_output=True, text=True)
                self.assertEqual(out.returncode, 0, out.stderr)
                self.assertIn("d_safe: 1.5", out.stdout)

    def test_git_ignores_the_files_with_paths_and_tracks_the_rest(self):
        """Every file a stage writes (the merged file, its shards, their journals and locks):
        ignored for the stages that keep paths or maps, tracked for the others (locks
        excepted), so a commit of results/fidelity/ checkpoints a study and nothing large."""
        import shutil
        import subprocess
        fid = load_fidelity_script()
        if shutil.which("git") is None or subprocess.run(["git", "-C", str(fid.ROOT), "rev-parse"],
                                                         capture_output=True).returncode:
            self.skipTest("not a git checkout")
        stages = list(fid.STAGES)
        self.assertTrue(set(fid.WITH_PATHS) < set(fid.UNTRACKED) < set(stages))
        for stage in stages:
            for kind in ("exp1", "exp2"):
                base = f"{fid.study_dir(stage).relative_to(fid.ROOT)}/{kind}_{stage}"
                for name in (f"{base}.h5", f"{base}.h5.journal", f"{base}.shard-0-of-3.h5",
                             f"{base}.shard-2-of-3.h5.journal", f"{base}.shard-1-of-3.h5.lock"):
                    ignored = subprocess.run(["git", "-C", str(fid.ROOT), "check-ignore", "-q", "--no-index", name],
                                             capture_output=True).returncode == 0
                    want = stage in fid.UNTRACKED or name.endswith(".lock")
                    self.assertEqual(ignored, want, name)

    def test_full_size_stages_keep_no_paths(self):
        import tempfile
        root = Path(__file__).resolve().parents[2]
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "exp.yaml"
            for paths in (True, False):
                study.write_experiment(root / "experiments" / "exp2_policy_learning.yaml", out, "t", {"runs": 1},
                                       [1, 2, 3], [{"name": "default"}], output=Path(tmp) / "t.h5",
                                       trajectories=paths)
                doc = yaml.safe_load(out.read_text())
                self.assertEqual(doc.get("trajectories", True), paths)
                self.assertEqual(doc["root_seeds"], [1, 2, 3])

    def test_wall_times_count_completed_runs_and_name_cut_ones(self):
        import json
        import tempfile
        from msnav import fidelity_report
        fid = load_fidelity_script()
        with tempfile.TemporaryDirectory() as tmp:
            fid.RESULTS = Path(tmp)
            fid.log_invocation("screen", "policy_learning", 1000.0)          # cut short
            fid.log_invocation("screen", "policy_learning", 5000.0)
            fid.log_invocation("screen", "policy_learning", 5000.0, 5000.0 + 90 * 60)
            times = json.loads((Path(tmp) / "times.json").read_text())
            self.assertEqual(times["exp2_screen"], 90 * 60)
            self.assertEqual(len(times["invocations"]["exp2_screen"]), 2)
            self.assertEqual(fidelity_report._wall_time(times, "exp2_screen"),
                             "90 min (+ 1 run cut short or still going, not timed)")
            self.assertEqual(fidelity_report._wall_time(times, "exp1_screen"), "-")

    def test_a_run_that_stops_on_an_error_is_logged_as_failed_and_not_timed(self):
        import json
        import tempfile
        from msnav import fidelity_report
        fid = load_fidelity_script()
        with tempfile.TemporaryDirectory() as tmp:
            fid.RESULTS = Path(tmp)
            from unittest import mock
            clock = iter([1000.0, 1000.0 + 30, 2000.0, 2000.0 + 5 * 60])
            with mock.patch.object(fid.time, "time", lambda: next(clock)):
                with self.assertRaises(SystemExit):                         # a failed msnav command
                    fid.timed("maps", "path_efficiency", lambda: sys.exit("fidelity: msnav map exited with 2"))
                self.assertEqual(fid.timed("maps", "path_efficiency", lambda: "done"), "done")
            times = json.loads((Path(tmp) / "times.json").read_text())
            self.assertEqual(times["invocations"]["exp1_maps"][0],
                             {"start": "1970-01-01T00:16:40Z", "failed": "1970-01-01T00:17:10Z"})
            self.assertEqual(times["exp1_maps"], 5 * 60)                    # the failed run adds nothing
            self.assertNotIn("remade", times)
            self.assertEqual(fidelity_report._wall_time(times, "exp1_maps"),
                             "5 min (+ 1 run stopped on an error, not timed)")

    def test_a_stage_run_again_after_completing_is_remade_and_keeps_its_first_time(self):
        import json
        import tempfile
        from msnav import fidelity_report
        fid = load_fidelity_script()
        with tempfile.TemporaryDirectory() as tmp:
            fid.RESULTS = Path(tmp)
            fid.log_invocation("why", "path_efficiency", 1000.0)
            fid.log_invocation("why", "path_efficiency", 1000.0, 1000.0 + 6 * 60)   # the first run: 6 min
            fid.log_invocation("why", "path_efficiency", 9000.0)                     # its file lost, run again
            times = json.loads((Path(tmp) / "times.json").read_text())
            self.assertEqual(times["remade"]["exp1_why"], [{"start": "1970-01-01T02:30:00Z"}])
            fid.log_invocation("why", "path_efficiency", 9000.0, 9000.0 + 9 * 60)
            times = json.loads((Path(tmp) / "times.json").read_text())
            self.assertEqual(times["exp1_why"], 6 * 60)
            self.assertEqual(len(times["invocations"]["exp1_why"]), 1)
            self.assertEqual(times["remade"]["exp1_why"][0]["end"], "1970-01-01T02:39:00Z")
            self.assertEqual(fidelity_report._wall_time(times, "exp1_why"), "6 min")
            fid.log_invocation("maps", "path_efficiency", 100.0)                     # cut short, then resumed:
            fid.log_invocation("maps", "path_efficiency", 200.0)                     # not a remake
            fid.log_invocation("maps", "path_efficiency", 200.0, 200.0 + 60)
            times = json.loads((Path(tmp) / "times.json").read_text())
            self.assertNotIn("exp1_maps", times["remade"])
            self.assertEqual(times["exp1_maps"], 60)

    def test_every_listed_variant_name_is_one_msnav_takes(self):
        """msnav refuses a variant name over 63 characters (docs/experiments.md, Names), so a
        list whose suffix makes one fails at its stage's first shard: every variant list of
        msnav.stages (those the stages name by rule) has names that fit."""
        lists = [value for value in vars(stages).values()
                 if isinstance(value, list) and value and all(isinstance(v, dict) and "name" in v for v in value)]
        names = {v["name"] for variants in lists for v in variants}
        self.assertIn("authors_with_loop_detector_as_coded_replay_norm_linf_td_normed", names)
        self.assertGreater(len(lists), 20)
        self.assertEqual(sorted(n for n in names if not 1 <= len(n) <= 63), [])

    def test_git_ignores_every_untracked_stage_file(self):
        """A stage git does not track (stages.untracked_files) writes files of hundreds of MB: a
        stage added without its .gitignore line would put them in the next commit."""
        root = Path(__file__).resolve().parents[2]
        paths = [f"results/fidelity/{name}" for name, _ in stages.untracked_files()]
        found = subprocess.run(["git", "-C", str(root), "check-ignore", "--no-index", "--stdin"],
                               input="\n".join(paths), capture_output=True, text=True, check=False)
        self.assertEqual(sorted(set(paths) - set(found.stdout.split())), [])
        self.assertIn("results/fidelity/history/exp2_history_norm_decisions_td_normalized.h5", paths)

    def test_the_report_names_the_mechanism_files_a_checkout_lacks(self):
        """Git tracks no why or maps file: the report's Why section says which are missing
        and how to make them, instead of dropping its tables without a word."""
        import contextlib
        import io
        import tempfile
        from msnav import fidelity_report
        with tempfile.TemporaryDirectory() as tmp:
            results = Path(tmp) / "results"
            results.mkdir()
            # git tracks none of these: the untracked stages' merged files, in the stages' order
            untracked = ["exp1_why.h5", "exp2_why.h5", "exp1_maps.h5", "exp1_rivals.h5",
                         "exp1_leads.h5", "exp2_first_turn.h5", "exp2_first_turn_stdp.h5",
                         "exp2_near_goal.h5", "exp2_reversals.h5",
                         "decisions/exp2_reversal_decisions.h5", "history/exp1_history_paths.h5",
                         "history/exp1_history_decisions.h5", "history/exp1_history_decisions_more.h5",
                         "history/exp1_history_map_reading.h5", "history/exp1_history_map_reading_networks.h5",
                         "history/exp1_history_map_reading_more.h5",
                         "history/exp1_history_map_reading_more_networks.h5",
                         "history/exp1_history_last_commit.h5", "history/exp1_history_last_commit_networks.h5",
                         "history/exp1_history_frozen_paths.h5",
                         "history/exp1_history_mapping_curve_networks.h5",
                         "history/exp1_history_adjacency_strength_networks.h5",
                         "history/exp1_history_curve_flows.h5", "history/exp1_history_curve_flows_networks.h5",
                         "history/exp1_history_curve_flows_more.h5",
                         "history/exp1_history_curve_flows_more_networks.h5",
                         "history/exp1_history_curve_flows_crossings.h5",
                         "history/exp1_history_curve_flows_crossings_networks.h5",
                         "history/exp1_history_lead_trials.h5",
                         "history/exp1_history_world_leads.h5", "history/exp1_history_medium_cells.h5",
                         "history/exp1_history_medium_cells_networks.h5", "history/exp1_history_norm_trials.h5",
                         "history/exp2_history_norm_decisions.h5", "history/exp2_history_norm_decisions_again.h5",
                         "history/exp2_history_norm_decisions_td_off.h5",
                         "history/exp2_history_norm_decisions_td_normalized.h5",
                         "history/exp2_history_norm_decisions_td_normalized_again.h5",
                         "history/exp2_history_norm_decisions_td_normalized_large.h5",
                         "history/exp2_history_norm_decisions_td_rates.h5",
                         "history/exp2_history_norm_decisions_td_rates_again.h5",
                         "history/exp2_history_norm_maps.h5", "history/exp2_history_norm_maps_again.h5",
                         "overlap/exp1_overlap_cut_networks.h5",
                         "overlap/exp1_overlap_cut_maps.h5",
                         "overlap/exp1_overlap_cut_sized_networks.h5", "overlap/exp1_overlap_cut_sized_maps.h5"]
            self.assertEqual(fidelity_report.missing_mechanism_files(results), untracked)
            (results / "exp2_why.h5").touch()
            self.assertEqual(fidelity_report.missing_mechanism_files(results),
                             [name for name in untracked if name != "exp2_why.h5"])
            (results / "exp2_why.h5").unlink()
            err = io.StringIO()
            with contextlib.redirect_stderr(err):
                text = "".join(fidelity_report.why_section(Path(tmp), results))
            self.assertIn("Not here: " + ", ".join(f"`{name}`" for name in untracked) + ".", text)
            self.assertIn("--stage first_turn", text)
            self.assertIn("`--stage history_frozen_paths`, `--stage history_mapping_curve`, "
                          "`--stage history_adjacency_strength`, `--stage history_curve_flows`, "
                          "`--stage history_curve_flows_more`, `--stage history_curve_flows_crossings`, "
                          "`--stage history_lead_trials`, `--stage history_world_leads`, "
                          "`--stage history_medium_cells`, `--stage history_norm_trials`, "
                          "`--stage history_norm_decisions`, `--stage history_norm_decisions_again`, "
                          "`--stage history_norm_decisions_td_off`, `--stage history_norm_decisions_td_normalized`, "
                          "`--stage history_norm_decisions_td_normalized_again`, "
                          "`--stage history_norm_decisions_td_normalized_large`, "
                          "`--stage history_norm_decisions_td_rates`, `--stage history_norm_decisions_td_rates_again`, "
                          "`--stage history_norm_maps`, `--stage history_norm_maps_again`, "
                          "`--stage overlap_cut`, "
                          "`--stage overlap_cut_maps`, "
                          "`--stage overlap_cut_sized` and "
                          "`--stage overlap_cut_sized_maps` "
                          "make them again", text)
            self.assertIn("(they hold maps, every trial's path or the mappings' networks)", text)
            self.assertIn("scripts/fidelity --stage why", text)
            self.assertIn("`scripts/fidelity --stage all` does it all in one command", text)
            self.assertNotIn("###", text)  # no table without its file
            self.assertIn("exp1_why.h5", err.getvalue())


class Background(unittest.TestCase):
    """--background: the study runs niced in a session of its own, whose autogroup is at
    19; the caller keeps its own; an exit status and a termination pass through."""

    CHILD = """
import os, sys, time
from importlib.machinery import SourceFileLoader
import importlib.util
loader = SourceFileLoader("fidelity_script", sys.argv[1])
module = importlib.util.module_from_spec(importlib.util.spec_from_loader(loader.name, loader))
loader.exec_module(module)
module.background()
group = open("/proc/self/autogroup").read().split()[-1] if os.path.exists("/proc/self/autogroup") else "-"
print(os.getpid(), os.getsid(0) == os.getpid(), os.nice(0), group, flush=True)
if sys.argv[2] == "sleep":
    time.sleep(60)
sys.exit(3)
"""

    def run_child(self, mode):
        import subprocess
        script = Path(__file__).resolve().parents[2] / "scripts" / "fidelity"
        return subprocess.Popen([sys.executable, "-c", self.CHILD, str(script), mode], stdout=subprocess.PIPE,
                                text=True)

    def test_runs_niced_in_a_session_of_its_own_and_passes_the_status_on(self):
        from pathlib import Path as P
        before = P("/proc/self/autogroup").read_text() if P("/proc/self/autogroup").exists() else None
        child = self.run_child("exit")
        out, _ = child.communicate(timeout=600)  # a hang guard: niced, it waits for the CPU
        _, own_session, nice, group = out.split()
        self.assertEqual((own_session, nice), ("True", "19"))
        if before is not None:
            self.assertEqual(group, "19")
            self.assertEqual(P("/proc/self/autogroup").read_text(), before)  # the caller's untouched
        self.assertEqual(child.returncode, 3)

    def test_a_termination_reaches_the_study_and_ends_the_caller(self):
        import os
        import signal
        import time
        child = self.run_child("sleep")
        self.addCleanup(child.stdout.close)
        pid = int(child.stdout.readline().split()[0])
        child.send_signal(signal.SIGTERM)
        self.assertEqual(child.wait(timeout=600), -signal.SIGTERM)
        for _ in range(1200):  # up to a minute for the niced process to be reaped
            try:
                os.kill(pid, 0)
            except ProcessLookupError:
                break
            time.sleep(0.05)
        else:
            self.fail("the study's process outlived the termination")


class EmptyMaps(unittest.TestCase):
    """The maps a goal discovery left without reward, beside their scale's own agent."""

    def test_lists_the_maps_below_the_floor_with_that_scales_agent_at_each_seed(self):
        import pandas as pd
        from msnav import fidelity_report
        found = [{"variant": "v", "seed": s, "world": "env1_open", "scale": sc, "goal_peak": g}
                 for s, sc, g in ((1, "small", 0.9), (2, "small", 2e-4), (2, "large", 0.005), (3, "small", 0.01))]
        trials = pd.DataFrame({"variant": "v", "world": "env1_open", "attempt": [0, 0, 0, 0, 1, 0],
                               "root_seed": [1, 2, 2, 3, 2, 2], "strategy": ["small"] * 5 + ["large"],
                               "steps": [300, 6000, 7000, 400, 100, 800]})
        means = fidelity_report._strategy_means(trials)
        self.assertEqual(means[("v", 2, "env1_open", "small")], 6500)  # the replacement (attempt 1) left out
        text = "".join(fidelity_report._empty_maps(found, means))
        rows = [line for line in text.splitlines() if line.startswith("| v ")]
        # 0.01 is not under the floor; the small map at seed 2 and the large one are.
        self.assertEqual(rows, ["| v | env1 | 2 | small | 0.0002 | 6500 | 300, 400 |",
                                "| v | env1 | 2 | large | 0.005 | 800 | - |"])
        self.assertEqual(fidelity_report._empty_maps(found[:1], means), [])


class RivalTest(unittest.TestCase):
    """The rival reading's test: the largest scale's rival per seed beside the ratio, and
    the rank correlation the prediction is judged by."""

    def test_rows_measure_the_largest_scales_rival_from_the_start(self):
        from msnav import fidelity_report as fr
        world = fr.RIVAL_WORLD

        def rival(seed, scale, at, share, saddle):
            return {"variant": "v", "seed": seed, "world": world, "scale": scale, "goal_peak": 1.0,
                    "rival": None if at is None else share, "at": at, "rival_share": share,
                    "saddle_share": saddle}
        found = [rival(1, "small", (0.0, 0.0), 0.9, 0.1),  # not the largest scale: ignored
                 rival(1, "large", (3.0, 4.0), 0.8, 0.3),
                 rival(2, "large", (6.0, 8.0), 0.7, float("nan")),  # walled off: saddle 0
                 rival(3, "large", None, float("nan"), float("nan")),  # no rival
                 rival(4, "large", (1.0, 1.0), 0.5, 0.5)]  # no trials at this seed: no row
        ratios = {("v", s, world): r for s, r in ((1, 2.0), (2, 1.0), (3, 3.0))}
        means = {("v", 1, world, "multiscale"): 900.0}
        found.append({**rival(2, "small", (0.0, 0.0), 9.0, 0.0), "goal_peak": 1e-4})  # left empty
        rows = fr.rival_rows(found, {world: (0.0, 0.0)}, ratios, means)
        self.assertEqual([r["empty"] for r in rows], [[], ["small"], []])
        self.assertEqual([r["seed"] for r in rows], [1, 2, 3])
        self.assertAlmostEqual(rows[0]["from_start"], 5.0)
        self.assertAlmostEqual(rows[0]["prominence"], 0.5)
        self.assertAlmostEqual(rows[1]["from_start"], 10.0)
        self.assertAlmostEqual(rows[1]["prominence"], 0.7)
        self.assertTrue(np.isnan(rows[2]["from_start"]) and np.isnan(rows[2]["prominence"]))
        self.assertEqual([r["ratio"] for r in rows], [2.0, 1.0, 3.0])
        self.assertEqual(rows[0]["multiscale"], 900.0)
        self.assertTrue(np.isnan(rows[1]["multiscale"]))

    def test_rank_correlation_drops_missing_pairs_and_judges_the_sign(self):
        from msnav import fidelity_report as fr
        rho, p, n = fr.rank_correlation([1, 2, 3, 4, 5, np.nan], [10, 8, 6, 4, 2, 100])
        self.assertAlmostEqual(rho, -1.0)
        self.assertEqual(n, 5)
        self.assertAlmostEqual(p, 2 / 120)  # exact: the two orderings with |rho| = 1 of 5!
        rho, p, n = fr.rank_correlation([1, 2, 3, 4], [1, 3, 2, 4])  # d = 0,1,1,0: 1 - 6*2/60
        self.assertAlmostEqual(rho, 0.8)
        # |rho| = |1 - sum d^2 / 10| >= 0.8 of the 24 orderings of 4 ranks: sum d^2 <= 2 or
        # >= 18, that is the identity, the 3 adjacent swaps and the reversals of those 4.
        self.assertAlmostEqual(p, 8 / 24)
        # 3 ranks: rho is 1, 1/2 (twice), -1/2 (twice) or -1; an observed -1/2 is matched by all 6.
        self.assertEqual(fr.rank_correlation([1, 2, 3], [2, 3, 1])[:2], (-0.5, 1.0))
        self.assertAlmostEqual(fr.rank_correlation([3, 1, 2], [1, 3, 2])[1], 2 / 6)  # rho -1
        self.assertTrue(np.isnan(fr.rank_correlation([1, 2], [2, 1])[0]))
        self.assertEqual(fr.rival_verdict(["a", "b"], [True, True]), "The prediction held under every variant.")
        self.assertIn("under `b` only", fr.rival_verdict(["a", "b"], [False, True]))
        self.assertIn("under no variant", fr.rival_verdict(["a", "b"], [False, False]))


class PairsTest(unittest.TestCase):
    """The pairs test: a fusion's mean against multiscale's over the same first trials, at
    the seeds where multiscale timed out in most of them."""

    def trials(self, rows):
        import pandas as pd
        return pd.DataFrame([{"variant": v, "root_seed": seed, "world": "env4_occluded_goal", "strategy": st,
                              "index": i, "attempt": a, "steps": steps, "timed_out": out}
                             for v, seed, st, i, a, steps, out in rows])

    def test_means_over_the_first_trials_and_the_verdict_at_the_slow_seeds(self):
        from msnav import fidelity_report as fr
        n = 10  # the pairs file's trials: indices 0..n-1
        finals = self.trials(
            # seed 1: multiscale times out in 6 of its first n (slow); trial n is past them
            [("default", 1, "multiscale", i, 0, 30000 if i < 6 else 1000, i < 6) for i in range(n)]
            + [("default", 1, "multiscale", n, 0, 1, False), ("authors_code", 1, "multiscale", 0, 0, 5, False)]
            # seed 2: 5 of n time out: not most, so not slow
            + [("default", 2, "multiscale", i, 0, 30000 if i < 5 else 1000, i < 5) for i in range(n)]
            + [("default", 1, "medium", 0, 0, 400, False)])
        pairs = self.trials([("default", 1, "medium_large", i, 0, 9000, False) for i in range(n)]
                            + [("default", 1, "small_medium", i, 0, 9500, False) for i in range(n)]
                            + [("default", 2, "medium_large", i, 0, 50000, True) for i in range(n)])
        rows = fr.pair_rows(finals, pairs)
        self.assertEqual(sorted(rows), [1, 2])
        self.assertEqual(rows[1]["multiscale"][:3], ((6 * 30000 + 4 * 1000) / n, 6, n))  # trial n left out
        self.assertEqual(rows[1]["medium"][:3], (400.0, 0, 1))
        self.assertTrue(np.isnan(rows[1]["medium"][3]))  # no exploring_steps column: unknown
        self.assertEqual(rows[2]["multiscale"][1:3], (5, n))
        explored = pairs.assign(exploring_steps=pairs.steps // 4)
        explored.loc[explored.index[:3], "exploring_steps"] = 0  # 3 of seed 1's 10 medium_large trials
        self.assertEqual(fr.pair_rows(finals.assign(exploring_steps=0), explored)[1]["medium_large"][3], 0.25)
        verdicts, slow = fr.pair_verdicts(rows, ["medium_large", "small_medium"])
        self.assertEqual(slow, [1])
        # seed 1: multiscale's mean is 18400; 9000 is under half of it, 9500 is not (9200).
        self.assertEqual(verdicts, {"medium_large": True, "small_medium": False})
        verdicts, slow = fr.pair_verdicts({2: rows[2]}, ["medium_large"])
        self.assertEqual((verdicts, slow), ({"medium_large": None}, []))


class DominantShares(unittest.TestCase):
    """Each scale's share of the steps it led over a strategy's trials (the leads table)."""

    def test_counts_every_step_of_the_strategys_trials_that_did_not_fail(self):
        import pandas as pd
        from msnav.fidelity_why import dominant_shares
        paths = {0: [0, 0, 1, -1], 1: [2, 2, -1, -1], 2: [1] * 50, 3: [0] * 9}

        class Sel:
            scale_names = ["small", "medium", "large"]
            trials = pd.DataFrame({"strategy": ["multiscale", "multiscale", "medium_large", "multiscale"],
                                   "failed": [False, False, False, True]})

            def trajectory(self, idx):
                return pd.DataFrame({"dominant_scale": paths[idx]})

        class Res:
            def select(self, variant, seed):
                self.asked = (variant, seed)
                return Sel()
        res = Res()
        shares = dominant_shares(res, "authors_code", "multiscale", 4)
        self.assertEqual(res.asked, ("authors_code", 4))
        # rows 0 and 1 (row 2 is another strategy, row 3 failed): 8 steps.
        self.assertEqual(shares, {"small": 2 / 8, "medium": 1 / 8, "large": 2 / 8, "exploring": 3 / 8})


class LongestLeads(unittest.TestCase):
    """The leads table's last column: per trial, the longest unbroken run a scale led."""

    def test_the_longest_run_per_trial_including_runs_at_either_end(self):
        import pandas as pd
        from msnav.fidelity_why import longest_leads
        paths = {0: [1, 1, 2, 1, 1, 1, -1], 1: [2, 1, 1, 1, 1], 2: [0, 2, -1], 3: [1] * 9, 4: [1] * 4}

        class Sel:
            scale_names = ["small", "medium", "large"]
            trials = pd.DataFrame({"strategy": ["multiscale"] * 4 + ["medium_large"],
                                   "failed": [False, False, False, True, False]})

            def trajectory(self, idx):
                return pd.DataFrame({"dominant_scale": paths[idx]})

        class Res:
            def select(self, variant, seed):
                return Sel()
        # row 0: runs of 2 and 3; row 1: 4 at the end; row 2: none; row 3 failed; row 4 another strategy
        self.assertEqual(longest_leads(Res(), "authors_code", "multiscale", "medium", 1), [3, 4, 0])
        self.assertEqual(longest_leads(Res(), "authors_code", "medium_large", "medium", 1), [4])
        self.assertEqual(longest_leads(Res(), "authors_code", "multiscale", "small", 1), [0, 0, 1])


class CooldownTest(unittest.TestCase):
    """The cooldown test's verdict: the predicted seeds are those where the base's
    multiscale agent is slow and its medium + large fusion is not; the prediction holds
    if the test variant's multiscale agent is slow at none of them."""

    def test_the_escape_verdict_asks_the_slow_seeds_only(self):
        from msnav import fidelity_report as fr
        base = {4: {"large": (26000.0, 10, 10, 0.2)}, 5: {"large": (20000.0, 6, 10, 0.2)},
                7: {"large": (900.0, 0, 10, 0.2)}}      # 4 and 5 slow (most timed out); 7 not
        fast = {s: {"large": (3000.0, k, 10, 0.4)} for s, k in ((4, 0), (5, 5), (7, 9))}
        self.assertEqual(fr.escape_verdict(base, fast), ([4, 5], True))   # 5 of 10 is not most
        slow = {**fast, 5: {"large": (20000.0, 6, 10, 0.3)}}
        self.assertEqual(fr.escape_verdict(base, slow), ([4, 5], False))
        self.assertEqual(fr.escape_verdict(base, {4: fast[4]}), ([4, 5], None))  # seed 5 untested
        self.assertEqual(fr.escape_verdict({7: base[7]}, fast), ([], None))

    def test_the_own_pairs_verdict_asks_the_seeds_where_multiscale_misses_the_claim(self):
        from msnav import fidelity_report as fr
        single = {"small": (600.0, 0, 10, .3), "medium": (900.0, 0, 10, .2), "large": (3000.0, 0, 10, .4)}
        rows = {1: {**single, "multiscale": (950.0, 0, 10, .2), "small_medium": (650.0, 0, 10, .2)},  # 950 > 660
                2: {**single, "multiscale": (640.0, 0, 10, .2), "small_medium": (2000.0, 0, 10, .2)},  # 640 <= 660
                3: {**single, "multiscale": (4000.0, 2, 10, .2), "small_medium": (660.0, 0, 10, .2)}}  # at 1.1 x
        self.assertEqual(fr.own_pairs_verdict(rows), ([1, 3], True))  # seed 2 holds the claim: not asked
        slower = {**rows, 3: {**rows[3], "small_medium": (661.0, 0, 10, .2)}}
        self.assertEqual(fr.own_pairs_verdict(slower), ([1, 3], False))
        self.assertEqual(fr.own_pairs_verdict({1: {k: v for k, v in rows[1].items() if k != "small_medium"}}),
                         ([1], None))  # the fusion was not run at a predicted seed
        no_large = {1: {k: v for k, v in rows[1].items() if k != "large"}}
        self.assertEqual(fr.own_pairs_verdict(no_large), ([], None))  # no best single without every scale
        self.assertEqual(fr._best_single(rows[1]), 600.0)

    def test_predicted_seeds_and_verdict(self):
        from msnav import fidelity_report as fr
        # (mean, timed out, trials, exploring share)
        base = {1: {"multiscale": (9000, 6, 10, .2), "medium_large": (2000, 0, 10, .2)},  # predicted
                2: {"multiscale": (9000, 9, 10, .2), "medium_large": (9000, 6, 10, .2)},  # both slow: not
                3: {"multiscale": (1000, 5, 10, .2), "medium_large": (900, 0, 10, .2)},   # 5 of 10: not slow
                4: {"multiscale": (9000, 10, 10, .2), "medium_large": (1500, 5, 10, .2)}}  # predicted
        fast = {s: {"multiscale": (800, 5, 10, .2)} for s in (1, 2, 3, 4)}
        self.assertEqual(fr.cooldown_verdict(base, fast), ([1, 4], True))
        slow_at_4 = {**fast, 4: {"multiscale": (9000, 6, 10, .2)}}
        self.assertEqual(fr.cooldown_verdict(base, slow_at_4), ([1, 4], False))
        slow_at_2 = {**fast, 2: {"multiscale": (9000, 10, 10, .2)}}  # not a predicted seed
        self.assertEqual(fr.cooldown_verdict(base, slow_at_2), ([1, 4], True))
        self.assertEqual(fr.cooldown_verdict(base, {1: fast[1]}), ([1, 4], None))  # seed 4 not run
        self.assertEqual(fr.cooldown_verdict({2: base[2]}, fast), ([], None))


class PathEfficiencyClaims(unittest.TestCase):
    """Experiment 1's claims on trials worked by hand, and the screen's caveat quoting the
    number of trials behind them."""

    def trials(self, steps):
        import pandas as pd
        rows = [{"variant": "v", "root_seed": 1, "world": w, "strategy": s, "steps": x, "exploring_steps": 10,
                 "timed_out": False, "reached_goal": True, "failed": False, "replaced": False, "attempt": 0}
                for (w, s), xs in steps.items() for x in xs]
        return pd.DataFrame(rows)

    def test_ratio_and_sd_against_the_best_single_scale(self):
        table = self.trials({("a", "small"): [200, 220], ("a", "medium"): [110, 130], ("a", "large"): [300, 500],
                             ("a", "multiscale"): [100, 120],
                             ("b", "small"): [100, 100], ("b", "medium"): [400, 400], ("b", "large"): [400, 400],
                             ("b", "multiscale"): [100, 150]})
        a, b = (study.path_efficiency_claims(table)[w] for w in ("a", "b"))
        self.assertEqual(a["best"], "medium")
        self.assertAlmostEqual(a["ratio"], 110 / 120)       # means 110 and 120
        self.assertTrue(a["passes_ratio"])
        self.assertTrue(a["passes_sd"])                      # both SDs are sqrt(200)
        self.assertEqual(a["n"], {"small": 2, "medium": 2, "large": 2, "multiscale": 2})
        self.assertAlmostEqual(a["exploring"]["single"], 60 / 1460)   # six trials of 10 exploring steps
        self.assertAlmostEqual(a["exploring"]["multiscale"], 20 / 220)
        self.assertAlmostEqual(b["ratio"], 1.25)            # 125 / 100
        self.assertFalse(b["passes_ratio"])
        self.assertFalse(b["passes_sd"])                     # sqrt(1250) against 0

    def test_the_ranking_counts_claims_held_at_every_seed_then_seed_passes(self):
        """Hand-made claims at two seeds: a holds the ratio at both and Experiment 2 at one;
        b the ratio at one, the SD at both, and Experiment 2 at both."""
        from msnav import fidelity_report as fr
        e1 = lambda ratio, sd: {"w": {"passes_ratio": ratio, "passes_sd": sd}}  # noqa: E731
        e2 = lambda ok: {f"passes_{n}": ok for n in ("lowest", "anova", "tukey", "order")}  # noqa: E731
        per_kind = {"path_efficiency": {"a": {1: e1(True, False), 2: e1(True, False)},
                                        "b": {1: e1(True, True), 2: e1(False, True)}},
                    "policy_learning": {"a": {1: e2(True), 2: e2(False)}, "b": {1: e2(True), 2: e2(True)}}}
        held = fr._held(per_kind)
        self.assertEqual(held["a"], (1, 2 + 0 + 4, 6))   # the ratio; passes 2 (ratio) + 4 (seed 1)
        self.assertEqual(held["b"], (5, 1 + 2 + 8, 6))   # the SD and Experiment 2's four
        self.assertEqual(fr._first_by_rule(held), "b")
        self.assertIn("**b**", fr.top_two_verdict(held, ["a", "b"], []))
        # Equal on claims held, more seed-passes wins; equal on both keeps the default.
        self.assertIn("**a**", fr.top_two_verdict({"a": (1, 7, 6), "b": (1, 6, 6)}, ["a", "b"], []))
        tie = fr.top_two_verdict({"a": (1, 6, 6), "b": (1, 6, 6)}, ["a", "b"], [])
        self.assertIn(f"**{fr.TOP_TWO_DEFAULT}**", tie)
        self.assertIn("tie", tie)
        self.assertIn("Not decided", fr.top_two_verdict(held, ["a", "b"], ["Experiment 1"]))
        self.assertIn("Not decided", fr.top_two_verdict({"a": held["a"]}, ["a", "b"], []))
        # A variant missing from one experiment is not ranked.
        self.assertNotIn("c", fr._held({"path_efficiency": {"c": {1: e1(True, True)}}, "policy_learning": {}}))

    def test_the_summary_names_the_rules_choice_its_claims_and_whether_reproduce_runs_it(self):
        """Hand-made claims: a (chosen before the top two ran) holds the ratio at both seeds and
        Experiment 2 at one, b the SD alone; with the top two's counts b holds Experiment 2 at
        every seed and is the choice; the own
        study's full-size claims count for whether any configuration holds every claim."""
        import tempfile
        from msnav import fidelity_report as fr
        e1 = lambda ratio, sd: {"w": {"passes_ratio": ratio, "passes_sd": sd}}  # noqa: E731
        e2 = lambda ok: {f"passes_{n}": ok for n in ("lowest", "anova", "tukey", "order")}  # noqa: E731
        kinds = ["path_efficiency", "policy_learning"]
        full = {"path_efficiency": {"a": {1: e1(True, False), 2: e1(True, False)},
                                    "b": {1: e1(False, True), 2: e1(False, True)}},
                "policy_learning": {"a": {1: e2(True), 2: e2(False)}, "b": {1: e2(False), 2: e2(False)}}}
        with tempfile.TemporaryDirectory() as tmp:
            root = Path(tmp)
            (root / "scripts").mkdir()
            (root / "docs").mkdir()
            (root / "scripts" / "reproduce").write_text('#!/bin/bash\nprofile="b"\n')
            text = "".join(fr.summary_section(root, kinds, full, None, {}))
            self.assertIn("None of the 2 configurations", text)
            self.assertIn("**a**", text)                       # 1 claim held each; seed-passes 6 against 2
            self.assertIn("runs `b` by default, not it", text)
            self.assertIn("holds 1 of 6 claims at every seed (exp1 ratio:w)", text)
            self.assertIn("exp1 sd:w at 0 of 2", text)
            # The top two at more seeds: with them, b holds Experiment 2 at every seed.
            more = {k: {v: dict(full[k][v]) for v in full[k]} for k in kinds}
            more["policy_learning"]["b"].update({1: e2(True), 2: e2(True)})
            counted = ({k: ["file"] for k in kinds}, ["a", "b"], more)
            (root / "docs" / "fidelity-summary.md").write_text("The reading.\n")
            text = "".join(fr.summary_section(root, kinds, full, counted, {}))
            self.assertIn("**b**", text)
            self.assertIn("\"The top two at more seeds\"", text)
            self.assertIn("`scripts/reproduce` runs it by default", text)
            self.assertIn("holds 5 of 6 claims", text)
            self.assertTrue(text.endswith("The reading.\n\n"))
            own = {"path_efficiency": {"c": {1: e1(True, True)}}, "policy_learning": {"c": {1: e2(True)}}}
            self.assertIn("At full size, `c` hold every claim", "".join(fr.summary_section(root, kinds, full, None,
                                                                                            own)))
            # The comparison with TD's prediction normalised puts another first: scripts/reproduce should run that
            # one's profile, not the ranking's first.
            base, normed = fr.FOUR_WAY_BASE, next(v for v in fr.FOUR_WAY_PROFILES if v != fr.FOUR_WAY_BASE)
            profile = fr.FOUR_WAY_PROFILES[normed]
            (root / "scripts" / "reproduce").write_text(f'#!/bin/bash\nprofile="{profile}"\n')
            text = "".join(fr.summary_section(root, kinds, full, counted, {}, (normed, profile, [1, 2, 9])))
            self.assertIn("**b**", text)
            self.assertNotIn("runs it by default", text)
            self.assertIn(f"(`{base}`), the same rule over root seeds 1, 2, 9 of both experiments puts `{normed}` "
                          f"first (\"The four at a ninth seed\"): the profile `{profile}`, which `scripts/reproduce` "
                          "runs by default.", text)
            (root / "scripts" / "reproduce").write_text('#!/bin/bash\nprofile="b"\n')
            text = "".join(fr.summary_section(root, kinds, full, counted, {}, (normed, profile, [1])))
            self.assertIn("`scripts/reproduce` runs `b` by default, not it: one of the two is out of date.", text)
            # ... and where its first is the profile as it stands, the ranking's sentence is as before
            text = "".join(fr.summary_section(root, kinds, full, counted, {}, (base, "authors_code", [1])))
            self.assertIn("`scripts/reproduce` runs it by default", text)
            self.assertNotIn("Beside the profile", text)
        self.assertEqual(fr.reproduce_profile(Path(__file__).resolve().parents[2]), "authors_td_normalized")

    def test_the_screen_caveat_quotes_its_own_trial_count(self):
        from msnav import fidelity_report
        table = self.trials({("a", s): [100, 110, 120] for s in ("small", "medium", "large", "multiscale")})
        claims = {"path_efficiency": study.claims(table, "path_efficiency")}
        text = fidelity_report._screen_caveat(claims)
        self.assertIn("each root seed runs 3 trials per world and strategy, against the paper's 20", text)
        self.assertNotIn("Experiment 2", text)

    def test_same_trials_finds_the_rows_a_newer_build_changed(self):
        from msnav import fidelity_report
        table = self.trials({("a", "small"): [100, 110], ("a", "multiscale"): [90, 95]})
        table["run"], table["index"], table["seed"] = 0, range(len(table)), 7
        other = table.copy()
        other.loc[3, "steps"] = 96
        self.assertEqual(fidelity_report.same_trials(table, table, ["v"]), (4, 0))
        self.assertEqual(fidelity_report.same_trials(table, other, ["v"]), (4, 1))
        self.assertEqual(fidelity_report.same_trials(table, other, ["w"]), (0, 0))


class RunTable(unittest.TestCase):
    """The report's run table: a stage file's protocol, with how it treats a timed-out
    trial, read from the file's resolved config."""

    def test_the_protocol_names_the_replacement_cap(self):
        import tempfile
        from msnav import fidelity_report as fr
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        import msnav_synthetic as syn
        self.assertEqual(fr._replacements(set()), "")
        self.assertEqual(fr._replacements({0}), "; first attempts only")
        self.assertEqual(fr._replacements({10, 3}), "; a timed-out trial replaced up to 3 or 10 times")
        self.assertEqual(fr._replacements({0, 3}), "; a timed-out trial replaced up to 3 times")
        # A cap binds only a variant that replaces time-outs.
        self.assertEqual(fr._cap({"replacement_cap": 10, "trial_protocol": "count_timeouts"}), 0)
        self.assertEqual(fr._cap({"replacement_cap": 10, "trial_protocol": "replace_timeouts"}), 10)
        config = ("name: x\nkind: policy_learning\nvariants:\n"
                  "  - {name: a, config: {params: {replacement_cap: 0}}}\n"
                  "  - {name: b, config: {params: {replacement_cap: 0}}}\n")
        steps = {"multiscale": np.full((1, 8), 500), "small": np.full((1, 8), 900)}
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "exp2_x.h5"
            syn.write_policy_learning_v2(path, {("a", 1): steps, ("b", 1): steps}, trajectories=False,
                                         maps=False, attrs={"config_yaml": config})
            s = fr._sizes([path])
        self.assertEqual(s["size"], f"1 run x 8 episodes per strategy (episodes {study.FIRST_SCORED_EPISODE}..7 "
                                    "scored); first attempts only")
        self.assertEqual((s["variants"], s["seeds"], s["missing"]), (["a", "b"], [1], []))

    def test_a_duration_below_a_tenth_of_an_hour_is_in_minutes(self):
        from msnav import fidelity_report as fr
        self.assertEqual(fr._duration(48), "1 min")       # 0.8 min, once printed as 0.0 h
        self.assertEqual(fr._duration(359), "6 min")
        self.assertEqual(fr._duration(360), "0.1 h")
        self.assertEqual(fr._duration(5 * 3600 + 1000), "5.3 h")


class EpisodeKinds(unittest.TestCase):
    """Experiment 2's single-scale episodes split by their exploring share: the scored
    first attempts only, navigated below half, the means of each kind by hand."""

    def test_the_split_and_its_means(self):
        import pandas as pd
        from msnav import fidelity_report as fr
        first = study.FIRST_SCORED_EPISODE
        rows = [  # (strategy, index, attempt, failed, steps, exploring_steps)
            ("small", first, 0, False, 400, 40),        # 10%: navigated, bin 10-50%
            ("small", first + 1, 0, False, 600, 0),     # 0%: navigated, bin 0-10%
            ("small", first + 2, 0, False, 6000, 5700),  # 95%: explored, bin 90-100%
            ("small", first + 3, 0, False, 5000, 2500),  # exactly half: explored, bin 50-90%
            ("small", first + 2, 1, False, 300, 0),     # a replacement: not scored here
            ("small", first + 4, 0, True, 50, 0),       # failed: left out
            ("small", first - 1, 0, False, 9000, 9000),  # before the scored episodes
            ("multiscale", first, 0, False, 700, 0),    # not a single scale
        ]
        t = pd.DataFrame(rows, columns=["strategy", "index", "attempt", "failed", "steps", "exploring_steps"])
        t["variant"], t["root_seed"] = "v", 1
        got = fr.episode_kinds(t)
        self.assertEqual(list(got), [("v", "small")])
        n, nav, steps_nav, steps_other, steps_all, bins = got[("v", "small")][1]
        self.assertEqual((n, nav), (4, 2))
        self.assertAlmostEqual(steps_nav, 500.0)
        self.assertAlmostEqual(steps_other, 5500.0)
        self.assertAlmostEqual(steps_all, 3000.0)
        self.assertEqual(list(bins), [1, 1, 1, 1])


class FirstTurn(unittest.TestCase):
    """The first-turn measure on paths built by hand, and the test's verdict."""

    def test_a_drive_against_the_bearing_turns_away_and_one_along_it_does_not(self):
        from msnav.fidelity_why import first_turn
        goal = (7.0, -7.0)
        n = 30
        traj = np.zeros((n, 3))
        traj[:, 0], traj[:, 1] = -8.0, 8.0                    # at the start; the bearing is -45 deg
        dom = np.full(n, -1)
        dom[10:20] = 0                                         # sensing, then the first drive
        traj[10:20, 2] = np.radians(135.0)                     # backwards: 180 deg off
        self.assertTrue(first_turn(traj, dom, goal, 10))
        traj[10:20, 2] = np.radians(-45.0 + 80.0)              # 80 deg off: not away
        self.assertFalse(first_turn(traj, dom, goal, 10))
        # The circular mean: headings either side of 180 deg average to 180, not to 0.
        traj[10:15, 2], traj[15:20, 2] = np.radians(179.0), np.radians(-179.0)
        self.assertTrue(first_turn(traj, dom, goal, 10))
        # Only the first drive counts (at most drive_steps steps), not what follows it.
        traj[10:20, 2] = np.radians(-45.0)
        traj[20:, 2] = np.radians(135.0)
        dom[20:] = 0
        self.assertFalse(first_turn(traj, dom, goal, 10))
        self.assertIsNone(first_turn(traj, np.full(n, -1), goal, 10))  # no decision at all

    def test_the_verdict(self):
        from msnav import fidelity_report as fr
        carried, reset = fr.FIRST_TURN_CARRIED, fr.FIRST_TURN_RESET
        turns = {(carried, 3, "small"): (10, 6), (carried, 3, "large"): (10, 10),
                 (reset, 3, "small"): (10, 2), (reset, 3, "large"): (8, 2)}   # 6/10 > half; 2/8 = a quarter
        frozen = fr.FIRST_TURN_FROZEN
        self.assertEqual(fr.first_turn_verdict(turns), {carried: True, reset: True, frozen: None})
        turns[(frozen, 3, "large")] = (10, 2)                                # predicted few, like reset
        self.assertTrue(fr.first_turn_verdict(turns)[frozen])
        turns[(carried, 4, "medium")] = (10, 5)                              # exactly half: not more
        turns[(reset, 4, "medium")] = (10, 3)
        turns[(frozen, 4, "medium")] = (10, 6)
        self.assertEqual(fr.first_turn_verdict(turns), {carried: False, reset: False, frozen: False})
        self.assertEqual(fr.first_turn_verdict({}), {carried: None, reset: None, frozen: None})


class NearGoal(unittest.TestCase):
    """Where a lone scale's lock-out begins, on paths built by hand, and the verdict."""

    def test_the_onset_is_after_the_last_led_step_when_enough_follow(self):
        from msnav.fidelity_why import LOCKED_OUT_STEPS, lock_out_onset
        n = 100 + LOCKED_OUT_STEPS
        traj = np.zeros((n, 3))
        traj[:, 0] = np.arange(n) * 0.01
        dom = np.full(n, -1)
        dom[10:100] = 2                                  # led to step 99, then explored to the end
        self.assertEqual(lock_out_onset(traj, dom), (100, 1.0, 0.0))
        dom[101] = 2                                     # one step led later: too few follow
        self.assertIsNone(lock_out_onset(traj, dom))
        self.assertIsNone(lock_out_onset(traj, np.full(n, -1)))  # never led: not a lock-out

    def test_the_verdict_asks_most_onsets_of_each_named_scale_at_every_seed(self):
        from msnav import fidelity_report as fr
        v = "authors_without_episode_activity"
        found = {(v, 6, "large"): (10, [1.0, 2.0, 9.0]), (v, 6, "medium"): (10, [3.9, 4.0]),
                 (v, 6, "small"): (10, [12.0, 15.0])}          # small: nothing predicted
        self.assertTrue(fr.near_goal_verdict(found))
        found[(v, 7, "medium")] = (10, [1.0, 5.0])             # one of two: not most
        self.assertFalse(fr.near_goal_verdict(found))
        found[(v, 7, "medium")] = (10, [])                      # no lock-out there: nothing to test
        self.assertTrue(fr.near_goal_verdict(found))
        self.assertIsNone(fr.near_goal_verdict({(v, 6, "large"): (10, []), (v, 6, "small"): (10, [9.0])}))
        self.assertIsNone(fr.near_goal_verdict({}))


class Reversals(unittest.TestCase):
    """How a lock-out's last decisions turn, on paths built by hand, and the verdict."""

    def test_decisions_are_the_led_runs_cut_into_drives(self):
        from msnav.fidelity_why import decisions
        dom = np.full(60, -1)
        dom[10:35] = 1                 # 25 steps led: drives of 10, 10 and 5
        dom[40:50] = 0                 # after an exploring gap, one more
        self.assertEqual(decisions(dom, 10), [(10, 20), (20, 30), (30, 35), (40, 50)])
        self.assertEqual(decisions(dom, 10, end=25), [(10, 20), (20, 25)])
        self.assertEqual(decisions(np.full(5, -1), 10), [])

    def test_back_and_forth_counts_reversals_and_a_circuit_none(self):
        from msnav.fidelity_why import reversals_before
        n = 150
        traj, dom = np.zeros((n, 3)), np.full(n, -1)
        dom[:120] = 2                                           # 12 decisions, then locked out
        for d in range(12):
            traj[10 * d:10 * d + 10, 2] = np.radians(170.0 if d % 2 else -5.0)   # 175 deg each turn
        self.assertEqual(reversals_before(traj, dom, 120, 10), (9, 9))           # the last ten: 9 turns
        traj[10:20, 2] = np.radians(30.0)   # an early decision: outside the last ten, no change
        self.assertEqual(reversals_before(traj, dom, 120, 10), (9, 9))
        traj[110:120, 2] = np.radians(-5.0 + 130.0)             # the last turn: 135 deg from 170 is not back
        self.assertEqual(reversals_before(traj, dom, 120, 10), (9, 8))
        for d in range(12):                                     # a circuit: 72 deg a decision
            traj[10 * d:10 * d + 10, 2] = np.radians((72.0 * d + 180.0) % 360.0 - 180.0)
        self.assertEqual(reversals_before(traj, dom, 120, 10), (9, 0))
        self.assertEqual(reversals_before(traj, dom, 10, 10), (0, 0))            # one decision: no turn

    def test_the_verdict_asks_most_of_large_and_at_most_half_of_small_at_every_seed(self):
        from msnav import fidelity_report as fr
        v = "authors_without_episode_activity"
        back, circuit = (9, 7), (9, 1)
        found = {(v, 9, "large"): (10, [(2.0, back), (2.5, back), (9.0, circuit)]),
                 (v, 9, "medium"): (10, [(1.0, circuit)]),               # medium: nothing predicted
                 (v, 9, "small"): (10, [(12.0, circuit), (11.0, back)])}  # one of two: at most half
        self.assertTrue(fr.reversals_verdict(found))
        found[(v, 10, "small")] = (10, [(12.0, back), (11.0, back), (3.0, circuit)])
        self.assertFalse(fr.reversals_verdict(found))
        found[(v, 10, "small")] = (10, [])                                # nothing to test there
        found[(v, 10, "large")] = (10, [(2.0, back), (2.0, circuit)])    # one of two: not most
        self.assertFalse(fr.reversals_verdict(found))
        found[(v, 10, "large")] = (10, [(2.0, (9, fr.REVERSALS_AT_LEAST)), (2.0, (9, 9))])  # exactly at least
        self.assertTrue(fr.reversals_verdict(found))
        self.assertIsNone(fr.reversals_verdict({(v, 9, "medium"): (10, [(1.0, back)])}))
        self.assertIsNone(fr.reversals_verdict({}))


class OneFileSections(unittest.TestCase):
    """A section that reads one stage's file waits for its merge: while only some seeds'
    shards are done it shows nothing, rather than one seed's shard as the stage."""

    def test_a_shard_alone_is_not_the_stage(self):
        import tempfile
        from msnav import fidelity_report as fr
        with tempfile.TemporaryDirectory() as tmp:
            results = Path(tmp)
            (results / "exp2_reversals.shard-0-of-3.h5").write_text("not read")
            self.assertEqual(fr.stage_files(results, "policy_learning", "reversals"),
                             [results / "exp2_reversals.shard-0-of-3.h5"])
            self.assertIsNone(fr.merged_file(results, "policy_learning", "reversals"))
            self.assertEqual(fr.reversals_section(results), [])
            self.assertEqual(fr.near_goal_section(results), [])
            (results / "exp2_reversals.h5").write_text("")
            self.assertEqual(fr.merged_file(results, "policy_learning", "reversals"), results / "exp2_reversals.h5")


class ReversalDecisions(unittest.TestCase):
    """The weakest prediction of the reversing decisions and of the others, on a file
    stand-in built by hand, and the verdict."""

    def test_weakest_prediction_is_the_smallest_sum_over_the_median(self):
        from msnav.fidelity_why import weakest_prediction
        got = weakest_prediction([[1, 2, 2, 2, 4, 4, 4, 4], [0.5] * 8, [0] * 8])
        self.assertAlmostEqual(got[0], 1 / 3)   # median of the eight: (2 + 4) / 2
        self.assertAlmostEqual(got[1], 1.0)
        self.assertTrue(np.isnan(got[2]))        # nothing predicted at all

    def test_the_last_ten_drives_that_turn_back_are_the_reversing_ones(self):
        import pandas as pd
        from msnav.fidelity_why import LOCKED_OUT_STEPS, reversal_decisions

        n = 200 + LOCKED_OUT_STEPS
        dom = np.full(n, -1)
        dom[:200] = 2                                         # 20 drives, then locked out
        heading = [0.0] * 10 + [0.0 if d % 2 else np.pi for d in range(10)]   # the last ten turn back
        weak = [0.6] * 10 + [0.1] * 10
        decisions = pd.DataFrame({"step": [10 * d + 1 for d in range(20)], "outcome": ["drive"] * 20,
                                  "heading": heading, "dominant_scale": [2] * 20})
        for k in range(8):
            decisions[f"predicted_large_{k}"] = [w if k == 3 else 1.0 for w in weak]
        explored = pd.DataFrame({"step": [201], "outcome": ["no valid scale"], "heading": [np.nan],
                                 "dominant_scale": [-1], **{f"predicted_large_{k}": [0.0] for k in range(8)}})

        class File:
            trials = pd.DataFrame({"variant": ["v"], "root_seed": [9], "strategy": ["large"], "world": ["w"],
                                   "index": [1], "attempt": [0], "failed": [False]})
            world_data = {"w": type("World", (), {"goal": np.array([7.0, -7.0, 0.3])})}

            def trajectory_arrays(self, idx):
                return (np.zeros((n, 3)), dom), None

            def strategy_scales(self, variant, strategy):
                return ["large"]

            def decisions(self, idx):
                return pd.concat([decisions, explored], ignore_index=True)

        rev, other = reversal_decisions(File())[("v", 9, "large")]
        # The first of the last ten turns 180 deg from the drive before it too: ten reversing.
        self.assertEqual(len(rev), 10)
        self.assertTrue(np.allclose(rev, 0.1))
        self.assertEqual(len(other), 10)
        self.assertTrue(np.allclose(other, 0.6))
        dom[-1] = 2                                           # a step led at the end: no lock-out,
        rev, other = reversal_decisions(File())[("v", 9, "large")]   # so every drive is another
        self.assertEqual((len(rev), len(other)), (0, 20))

    def test_the_verdict(self):
        from msnav import fidelity_report as fr
        v = "authors_without_episode_activity"
        found = {(v, 9, "large"): ([0.1, 0.2], [0.5, 0.6]),      # 0.15 < 0.5 x 0.55
                 (v, 9, "small"): ([0.5], [0.5])}                 # small: nothing predicted
        self.assertTrue(fr.reversal_decisions_verdict(found))
        found[(v, 10, "large")] = ([0.3], [0.6])                  # 0.3 = 0.5 x 0.6: not below
        self.assertFalse(fr.reversal_decisions_verdict(found))
        found[(v, 10, "large")] = ([], [0.6])                     # no reversing decision: nothing to test
        self.assertTrue(fr.reversal_decisions_verdict(found))
        self.assertIsNone(fr.reversal_decisions_verdict({(v, 9, "small"): ([0.1], [0.9])}))



class RandomWalk(unittest.TestCase):
    """The random-walk test: the walk's single scales pooled per world and seed, scored
    episodes only, in both views; the verdict's factor on both sides."""

    def test_the_walk_pools_the_single_scales_scored_trials(self):
        import pandas as pd
        from msnav import fidelity_report as fr
        first = study.FIRST_SCORED_EPISODE
        rows = [  # (strategy, index, attempt, replaced, reached_goal, timed_out, failed, steps)
            ("small", first, 0, False, True, False, False, 4000),
            ("medium", first, 0, True, False, True, False, 12000),     # timed out, replaced
            ("medium", first, 1, False, True, False, False, 2000),     # its replacement
            ("large", first + 1, 0, False, True, False, False, 6000),
            ("large", first - 1, 0, False, True, False, False, 100),   # before the scored episodes
            ("large", first + 2, 0, False, False, False, True, 50),    # failed: left out
            ("multiscale", first, 0, False, True, False, False, 700),  # not a single scale
        ]
        t = pd.DataFrame(rows, columns=["strategy", "index", "attempt", "replaced", "reached_goal", "timed_out",
                                        "failed", "steps"])
        t["variant"], t["root_seed"], t["world"] = "w", 2, "env1_open"
        got = fr.walk_means(t, "policy_learning")
        self.assertEqual(set(got), {"at_limit", "successes"})
        mean, n, timeouts = got["at_limit"][("env1_open", 2)]   # first attempts: 4000, 12000, 6000
        self.assertAlmostEqual(mean, 22000 / 3)
        self.assertEqual((n, timeouts), (3, 1))
        mean, n, timeouts = got["successes"][("env1_open", 2)]  # 4000, 2000, 6000
        self.assertAlmostEqual(mean, 4000.0)
        self.assertEqual((n, timeouts), (3, 0))
        exp1 = fr.walk_means(t, "path_efficiency")               # no episodes to skip in Experiment 1
        self.assertAlmostEqual(exp1["at_limit"][("env1_open", 2)][0], 22100 / 4)

    def test_the_verdict_asks_every_ratio_within_the_factor(self):
        from msnav import fidelity_report as fr
        f = fr.RANDOM_WALK_FACTOR
        walk = {"at_limit": {1: 5000.0, 2: 4000.0}, "successes": {1: 4000.0}}
        base = {"at_limit": {1: {"small": 5000 * f, "medium": 5000 / f, "large": 5000, "multiscale": 500},
                             2: {"small": 4000, "medium": 4000, "large": 4000, "multiscale": 500}},
                "successes": {1: {"small": 4000, "medium": 4000, "large": 4000, "multiscale": 500}}}
        self.assertTrue(fr.random_walk_verdict(walk, base))     # the factor itself is within; multiscale is not read
        base["successes"][1]["large"] = 4000 * f * 1.01
        self.assertFalse(fr.random_walk_verdict(walk, base))
        base["successes"][1]["large"] = 4000 / f / 1.01
        self.assertFalse(fr.random_walk_verdict(walk, base))
        self.assertIsNone(fr.random_walk_verdict(walk, {"at_limit": {3: base["at_limit"][1]}}))


class LoopDetector(unittest.TestCase):
    def test_the_verdict_asks_every_seed_above_the_share(self):
        from msnav import fidelity_report as fr
        above = fr.LOOP_EXPLORING_ABOVE
        per_seed = {1: {"exploring": {"single": 0.97, "multiscale": 0.2}},
                    2: {"exploring": {"single": above + 0.01, "multiscale": 0.9}}}
        self.assertTrue(fr.loop_detector_verdict(per_seed))
        per_seed[3] = {"exploring": {"single": above, "multiscale": 0.1}}   # at the share: not above it
        self.assertFalse(fr.loop_detector_verdict(per_seed))
        self.assertIsNone(fr.loop_detector_verdict({}))

    def test_the_full_size_verdict_asks_the_claims_the_profile_holds_at_every_seed(self):
        from msnav import fidelity_report as fr

        def seed(single, lowest=True, anova=True, tukey=True, order=False):
            return {"exploring": {"single": single}, "passes_lowest": lowest, "passes_anova": anova,
                    "passes_tukey": tukey, "passes_order": order}
        base = {1: seed(0.97), 2: seed(0.96, tukey=False), 3: seed(0.97)}   # Tukey fails at seed 2
        coded = {1: seed(0.95, tukey=False), 2: seed(0.97), 3: seed(0.96)}
        self.assertTrue(fr.loop_detector_full_verdict(coded, base))     # Tukey and ordering not asked
        coded[3] = seed(0.96, anova=False)
        self.assertFalse(fr.loop_detector_full_verdict(coded, base))    # the profile holds ANOVA at every seed
        coded[3] = seed(fr.LOOP_EXPLORING_ABOVE)
        self.assertFalse(fr.loop_detector_full_verdict(coded, base))    # the screen's share, not above it
        self.assertIsNone(fr.loop_detector_full_verdict({}, base))
        self.assertIsNone(fr.loop_detector_full_verdict(coded, {}))


@unittest.skipUnless(os.environ.get("MSNAV_BIN"), "MSNAV_BIN (the built msnav) is not set")
class HistoryProfiles(unittest.TestCase):
    def test_each_profile_resolves_to_the_study_variant_of_its_commit(self):
        """`profile: authors_at_e97aea1` is the history stage's variant (authors_code and
        e97aea1's sets), and `profile: authors_at_42ce5e9` the study's
        authors_without_scale_cooldown: the same resolved configuration, in the experiment
        each was run in."""
        msnav = os.environ["MSNAV_BIN"]
        experiments = Path(__file__).resolve().parents[2] / "experiments"
        [e97aea1] = stages.HISTORY
        cases = [("authors_at_e97aea1", "exp1_path_efficiency.yaml",
                  [f"{k}={v}" for k, v in e97aea1["set"].items()]),
                 ("authors_at_42ce5e9", "exp2_policy_learning.yaml", ["params.scale_cooldown=off"])]
        for profile, experiment, sets in cases:
            with self.subTest(profile=profile):
                named = study.resolved_default(msnav, experiments / experiment, [f"profile={profile}"])
                by_sets = study.resolved_default(msnav, experiments / experiment,
                                                 ["profile=authors_code"] + sets)
                self.assertEqual(named, by_sets)
                base = study.resolved_default(msnav, experiments / experiment, ["profile=authors_code"])
                self.assertNotEqual(named, base)


class HistoryPaths(unittest.TestCase):
    def test_the_start_side_is_the_side_of_the_wall_line_the_start_lies_on(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        # Env 4's wall: centred at the origin, at 45 deg; the start at (-8, 8), the goal at (2, -2).
        world = SimpleNamespace(walls=np.array([[0.0, 0.0, 9.0, 0.4, np.pi / 4]]), start=np.array([-8.0, 8.0, 0.0]),
                                goal=np.array([2.0, -2.0, 0.0]))
        traj = np.array([[-8.0, 8.0, 0.0], [-1.0, 0.5, 0.0], [2.0, -2.0, 0.0], [9.0, 8.0, 0.0]])
        # (-1, 0.5) and (-8, 8) lie above the line y = x, (2, -2) and (9, 8) below it
        self.assertEqual(why.start_side_share(traj, world), 0.5)
        self.assertAlmostEqual(why.goal_to_wall_m(world), 2 * np.sqrt(2))   # |(2, -2) . (-1, 1) / sqrt 2|
        self.assertTrue(np.isnan(why.start_side_share(traj, SimpleNamespace(walls=np.zeros((0, 5)),
                                                                           start=world.start))))

    def test_the_verdict_asks_most_time_outs_away_from_the_goal_at_every_seed_with_one(self):
        from msnav import fidelity_report as fr
        below = fr.AWAY_NEAR_GOAL_BELOW

        def row(seed, near, timed_out=True, strategy="large"):
            return ("authors_at_e97aea1", seed, strategy, 0, 28800, timed_out, near, 1.0, 5.0, 0.2)
        rows = [row(1, 0.0), row(1, 0.0), row(1, 0.9),           # seed 1: two of three away
                row(2, 0.9, timed_out=False), row(2, 0.0),        # seed 2: the one time-out away
                row(3, 0.9, strategy="multiscale"),               # seed 3: no large time-out, not asked
                row(3, 0.5, timed_out=False)]
        self.assertEqual(fr.history_paths_verdict(rows), ([1, 2], True))
        rows.append(row(2, below))                                # at the bound: not below it; one of two
        self.assertEqual(fr.history_paths_verdict(rows), ([1, 2], False))
        self.assertEqual(fr.history_paths_verdict([row(1, 0.0, timed_out=False)]), ([], None))


class HistoryDecisions(unittest.TestCase):
    def test_the_contrast_is_how_far_the_best_open_heading_stands_above_the_median(self):
        from msnav import fidelity_why as why
        # open headings 4, 2, 2, 1 (the rest masked to 0): median 2, so (4 - 2) / 4
        self.assertAlmostEqual(why.q_contrast([4, 0, 2, 0, 2, 1, 0, 0]), 0.5)
        self.assertAlmostEqual(why.q_contrast([3, 3, 3, 3, 3, 3, 3, 3]), 0.0)
        self.assertTrue(np.isnan(why.q_contrast([5, 0, 0, 0, 0, 0, 0, 0])))   # one open heading

    def test_the_verdict_asks_a_flatter_start_side_at_every_seed_with_enough_goal_side_decisions(self):
        from msnav import fidelity_report as fr
        least = fr.GOAL_SIDE_AT_LEAST

        def cell(start, goal, goal_n=least):
            return {"start": (len(start), 0, start, []), "goal": (goal_n, 0, goal, [])}
        cells = {("v", 1): cell([0.1, 0.2, 0.1], [0.6, 0.5]),                  # 0.1 < 0.5 x 0.55
                 ("v", 2): cell([0.3], [0.5], goal_n=least - 1)}               # too few on the goal's side
        self.assertEqual(fr.history_decisions_verdict(cells), ([1], True))
        cells[("v", 3)] = cell([0.3, np.nan], [0.6])                            # 0.3 is not under 0.3
        self.assertEqual(fr.history_decisions_verdict(cells), ([1, 3], False))
        self.assertEqual(fr.history_decisions_verdict({("v", 2): cells[("v", 2)]}), ([], None))


class HeadingTest(unittest.TestCase):
    def test_the_verdict_asks_slow_seeds_above_the_split_and_fast_ones_below(self):
        from msnav import fidelity_report as fr
        split = fr.OFF_GOAL_DEG
        rows = {4: (3, 2, split + 10), 5: (3, 0, split - 10), 6: (3, 1, 10.0)}   # seed 6: one time-out
        self.assertEqual(fr.heading_verdict(rows), ([4, 5], True))
        rows[7] = (3, 3, split)                                                  # slow, at the split: not above
        self.assertEqual(fr.heading_verdict(rows), ([4, 5, 7], False))
        rows[7] = (3, 3, split + 1)
        rows[8] = (3, 0, split + 1)                                              # fast, above the split
        self.assertEqual(fr.heading_verdict(rows), ([4, 5, 7, 8], False))
        self.assertEqual(fr.heading_verdict({6: (3, 1, 10.0)}), ([], None))


class MapReading(unittest.TestCase):
    # Env 4's wall: centred at the origin, 9 m long at 45 deg; the goal at (2, -2). With the
    # 0.5 m margin its extended ends lie at -/+ 5 (cos 45, sin 45) = -/+ (3.5355, 3.5355).
    WORLD = dict(walls=np.array([[0.0, 0.0, 9.0, 0.4, np.pi / 4]]), start=np.array([-8.0, 8.0, 0.0]),
                 goal=np.array([2.0, -2.0, 0.5]))

    def world(self):
        from types import SimpleNamespace
        return SimpleNamespace(**self.WORLD)

    def test_the_way_round_is_the_goals_bearing_when_clear_else_the_shorter_extended_end(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        w, deg = self.world(), np.degrees
        # (4, -4) sees the goal: its bearing, atan2(2, -2)
        self.assertAlmostEqual(deg(why.way_round((4.0, -4.0), w)), 135.0)
        # (-6, 4): via (-3.54, -3.54) 7.93 + 5.75 m, via (3.54, 3.54) 9.55 + 5.75 m: the first end,
        # atan2(-7.5355, 2.4645)
        self.assertAlmostEqual(deg(why.way_round((-6.0, 4.0), w)), deg(np.arctan2(-7.5355339, 2.4644661)), places=5)
        self.assertAlmostEqual(deg(why.way_round((-6.0, 4.0), w)), -71.89, places=2)
        # (4, 6): the other end is the shorter, atan2(-2.4645, -0.4645)
        self.assertAlmostEqual(deg(why.way_round((4.0, 6.0), w)), deg(np.arctan2(-2.4644661, -0.4644661)), places=5)
        # the start lies on the wall's perpendicular bisector: a tie, the first end
        self.assertAlmostEqual(deg(why.way_round((-8.0, 8.0), w)), deg(np.arctan2(-11.5355339, 4.4644661)), places=5)
        # (-5, -3): its line to the goal crosses the wall's at (-2.67, -2.67), inside the extended end
        self.assertAlmostEqual(deg(why.way_round((-5.0, -3.0), w)), deg(np.arctan2(-0.5355339, 1.4644661)), places=5)
        # (-6, -5.5), on the start's side too: its line crosses the wall's at (-5.11, -5.11), beyond the end
        self.assertAlmostEqual(deg(why.way_round((-6.0, -5.5), w)), deg(np.arctan2(3.5, 8.0)))
        no_wall = SimpleNamespace(walls=np.zeros((0, 5)), goal=w.goal)
        self.assertAlmostEqual(deg(why.way_round((-6.0, 4.0), no_wall)), deg(np.arctan2(-6.0, 8.0)))

    def test_the_map_ahead_is_the_nearest_cell_a_metre_along_each_heading(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        ms = SimpleNamespace(x=np.arange(5.0), y=np.arange(5.0))
        reward = 10 * np.arange(5.0)[:, None] + np.arange(5.0)[None, :]    # row (y) x 10 + column (x)
        reward[3, 1] = np.nan                                               # inside an obstacle
        # from (2, 2): east (3, 2) -> 23; north-east (2.71, 2.71) -> (3, 3) -> 33; north (2, 3) -> 32;
        # north-west (1.29, 2.71) -> (1, 3), the obstacle; west 21; south-west (1, 1) 11; south 12;
        # south-east (3, 1) 13
        np.testing.assert_array_equal(why.map_ahead(ms, reward, (2.0, 2.0)),
                                      [23, 33, 32, np.nan, 21, 11, 12, 13])
        ahead = why.map_ahead(ms, reward, (4.0, 4.0))                      # the corner: five headings off the grid
        np.testing.assert_array_equal(np.isfinite(ahead), [False, False, False, False, True, True, True, False])
        self.assertEqual(ahead[5], 33)                                      # (3.29, 3.29) -> (3, 3)

    def test_a_decision_reads_the_map_when_its_q_ranks_the_headings_as_the_map_does(self):
        import pandas as pd
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        w = self.world()
        grid = np.arange(-10.0, 10.01, 0.25)
        reward = np.repeat(-grid[:, None], grid.size, axis=1)              # rising to the south
        ms = SimpleNamespace(x=grid, y=grid, reward=lambda scale: reward)
        traj = np.zeros((10, 3))
        traj[:6, :2] = (-6.0, 4.0)                                          # the start's side
        traj[6:, :2] = (4.0, -4.0)                                          # the goal's side
        ahead_start, ahead_goal = why.map_ahead(ms, reward, (-6.0, 4.0)), why.map_ahead(ms, reward, (4.0, -4.0))
        q = np.array([ahead_start + 10, ahead_start + 10, 10 - ahead_start, ahead_goal + 10, ahead_goal + 10])
        q[1, [2, 6]] = 0                                                    # two headings masked: six shared
        d = pd.DataFrame({"step": [1, 2, 4, 5, 8], "outcome": ["drive", "drive", "drive", "loop", "drive"],
                          **{f"q_large_{k}": q[[0, 1, 2, 3, 4], k] for k in range(8)}})
        trials = pd.DataFrame({"attempt": [0, 0], "failed": [False, False], "index": [0, 1],
                               "world": ["env4"] * 2, "variant": ["v"] * 2, "root_seed": [4, 4],
                               "strategy": ["large"] * 2})
        res = SimpleNamespace(world_data={"env4": w}, trials=trials, decisions=lambda idx: d,
                              trajectory_arrays=lambda idx: ((traj, np.zeros(10, int)), None),
                              map_set=lambda world, variant, root_seed: ms)
        cells = why.map_reading(res, "env4", "large")
        self.assertEqual(list(cells), [("v", 4)])                          # trial 1 left out
        rho, early, angles = cells[("v", 4)]["start"]
        np.testing.assert_allclose(rho, [1.0, 1.0, -1.0])                   # the loop's decision left out
        self.assertEqual(early, rho)
        # the map's best heading is south (-90 deg); the way round from (-6, 4) is -71.89 deg
        np.testing.assert_allclose(angles, [90 - 71.89] * 3, atol=0.01)
        rho, _, angles = cells[("v", 4)]["goal"]
        np.testing.assert_allclose(rho, [1.0])
        np.testing.assert_allclose(angles, [135.0])                         # south against the goal's 135 deg
        self.assertEqual(why.map_reading(res, "env4", "large", first=1)[("v", 4)]["start"][1], [1.0])

    def test_the_verdict_asks_both_halves_at_the_predicted_seeds_where_trial_0_timed_out(self):
        from msnav import fidelity_report as fr
        above, off = fr.READS_ABOVE, fr.ROUND_OFF_DEG
        rows = {1: (True, 0.0, 0.0),                  # not predicted: its maps were looked at
                4: (True, above + 0.1, off + 10), 5: (True, 0.9, 120.0),
                6: (False, 0.0, 0.0)}                 # trial 0 reached the goal: not asked
        self.assertEqual(fr.map_reading_verdict(rows), ([4, 5], (True, True)))
        rows[5] = (True, above, 120.0)                # at the bound: not above it
        self.assertEqual(fr.map_reading_verdict(rows), ([4, 5], (False, True)))
        rows[5] = (True, 0.9, off)
        self.assertEqual(fr.map_reading_verdict(rows), ([4, 5], (True, False)))
        self.assertEqual(fr.map_reading_verdict({1: (True, 1.0, 90.0)}), ([], (None, None)))


class StoredPreplay(unittest.TestCase):
    def test_the_preplay_q_is_the_reward_weights_mean_over_the_predicted_cells(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        # two cells: A links cell 1 to cell 0 (W[0] = A: heading 0 deg), B cell 0 to cell 1 (W[2] = B)
        net = SimpleNamespace(adjacency_a=np.array([[0.0, 1.0], [0.0, 0.0]], np.float32),
                              adjacency_b=np.array([[0.0, 0.0], [1.0, 0.0]], np.float32),
                              reward=np.array([1.0, 0.2], np.float32))
        v = np.array([[0.0, 0.4], [0.5, 0.0]])                  # two places: cell 1 at 0.5; cell 0 at 0.4
        q = why.preplay_q(net, v, 1e-4, 1e6)
        self.assertEqual(q.shape, (2, 8))
        # place 1, heading 0: A v - v = (0.5, -0.5): u = (tanh 0.5, 0), Q = 1 x tanh 0.5 / tanh 0.5
        self.assertAlmostEqual(q[0, 0], 1.0)
        # headings 90 and 180 deg: B v - v = (0, -0.5), -A v - v = (-0.5, -0.5): nothing predicted, Q = 0
        self.assertEqual(q[0, 2], 0.0)
        self.assertEqual(q[0, 4], 0.0)
        # place 2, heading 90 deg: B v - v = (-0.4, 0.4): u = (0, tanh 0.4), Q = cell 1's weight
        self.assertAlmostEqual(q[1, 2], 0.2, places=6)
        # heading 45 deg: (A v + B v) / sqrt 2 - v = (-0.4, 0.283): cell 1 alone again
        self.assertAlmostEqual(q[1, 1], 0.2, places=6)
        self.assertEqual(q[1, 0], 0.0)                           # A v = 0
        self.assertTrue(np.allclose(why.preplay_q(net, v, 1e-4, 0.5)[0, 0], 0.5))   # clamped

    def test_a_way_crosses_a_wall_within_its_ends_and_half_its_thickness_beyond(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        # Env 4's wall: 9 m at 45 deg, 0.4 m thick: its line reaches (9 + 0.4) / 2 = 4.7 m from the centre,
        # to (-3.323, -3.323)
        w = SimpleNamespace(walls=np.array([[0.0, 0.0, 9.0, 0.4, np.pi / 4]]))
        self.assertTrue(why._crosses_a_wall(np.array([-1.0, 1.0]), np.array([1.0, -1.0]), w))
        self.assertTrue(why._crosses_a_wall(np.array([-3.5, -3.0]), np.array([-3.0, -3.5]), w))    # at 3.25
        self.assertFalse(why._crosses_a_wall(np.array([-4.0, -3.0]), np.array([-3.0, -4.0]), w))   # at 3.5
        self.assertFalse(why._crosses_a_wall(np.array([-1.0, 1.0]), np.array([-0.5, 0.5]), w))     # short of it
        self.assertFalse(why._crosses_a_wall(np.array([-1.0, 1.0]), np.array([1.0, -1.0]),
                                             SimpleNamespace(walls=np.zeros((0, 5)))))

    def test_the_wall_distance_is_to_the_boundary_or_the_walls_face(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        w = SimpleNamespace(arena_size=np.array([20.0, 20.0]), walls=np.array([[0.0, 0.0, 9.0, 0.4, np.pi / 4]]))
        # (-1, 1): the wall's centre line is nearest at the origin, sqrt 2 away, less half its 0.4 m
        # (9, 0): the boundary, 1 m; (-9.5, 9.5): 0.5 m; (4, 4): past the wall's end at (3.18, 3.18)
        d = why.wall_distance(np.array([[-1.0, 1.0], [9.0, 0.0], [-9.5, 9.5], [4.0, 4.0]]), w)
        beyond_end = np.sqrt(2) * (4 - 4.5 / np.sqrt(2)) - 0.2
        np.testing.assert_allclose(d, [np.sqrt(2) - 0.2, 1.0, 0.5, beyond_end])

    def test_the_rank_correlation_counts_the_entries_finite_in_both(self):
        from msnav import fidelity_why as why
        nan = np.nan
        self.assertAlmostEqual(why._rank_correlation(np.array([1, 2, 3, 4, nan]), np.array([2, 4, 6, 8, 0])), 1.0)
        self.assertAlmostEqual(why._rank_correlation(np.array([1, 2, 3, 4, 5]), np.array([9, 7, 5, 3, nan])), -1.0)
        self.assertTrue(np.isnan(why._rank_correlation(np.array([1, 2, 3, nan]), np.array([1, 2, 3, 4]))))
        self.assertTrue(np.isnan(why._rank_correlation(np.array([1, 1, 1, 1]), np.array([1, 2, 3, 4]))))

    def test_the_verdict_asks_every_seed_below_the_bound_and_below_its_goal_side(self):
        from msnav import fidelity_report as fr
        below = fr.STORED_BELOW
        rows = {1: (0.1, 0.6), 2: (below - 0.01, below)}
        self.assertEqual(fr.stored_preplay_verdict(rows), ([1, 2], True))
        rows[3] = (0.2, 0.1)                                     # below the bound, not below its goal side
        self.assertEqual(fr.stored_preplay_verdict(rows), ([1, 2, 3], False))
        rows[3] = (below, 0.9)                                   # at the bound: not below it
        self.assertEqual(fr.stored_preplay_verdict(rows), ([1, 2, 3], False))
        self.assertEqual(fr.stored_preplay_verdict({}), ([], None))


class ThroughWall(unittest.TestCase):
    def test_a_predicted_place_is_the_best_matching_cell_and_lies_through_a_wall_its_line_crosses(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        # a 4 x 2 grid, one place cell per grid cell (cell i = row * 4 + column), and a wall at x = 1.5
        # across both rows: the start (0, 0.5) is west of it
        x, y = np.arange(4.0), np.arange(2.0)
        rates = np.eye(8).reshape(8, 2, 4)
        ms = SimpleNamespace(x=x, y=y, place_rates=lambda scale: rates)
        world = SimpleNamespace(walls=np.array([[1.5, 0.5, 2.0, 0.1, np.pi / 2]]), start=np.array([0.0, 0.5, 0.0]))
        # A links each cell to its east neighbour: W[k] v for k = 0, 45 and 315 deg predicts it; the
        # other headings predict nothing and are left out
        a = np.zeros((8, 8))
        for i in range(8):
            if i % 4 < 3:
                a[i + 1, i] = 1.0
        net = SimpleNamespace(adjacency_a=a, adjacency_b=np.zeros((8, 8)))
        rho = np.full((2, 4), np.nan)
        rho[:, 0] = -0.5                       # the west column misreads the map; its predictions, the
        rho[:, 1] = 0.9                        # next column, stay west of the wall; the next column reads
        out = why.predicted_places(ms, net, world, "large", rho, every=1)   # it, and predicts through the wall
        self.assertEqual(out["misreads"], (6, 0.0, 1.0))
        self.assertEqual(out["reads"], (6, 1.0, 1.0))
        out = why.predicted_places(ms, net, world, "large", rho, every=2)   # cells 0 and 4: both misread
        self.assertEqual(out["misreads"], (6, 0.0, 1.0))
        self.assertEqual(out["reads"][0], 0)


class TrapTest(unittest.TestCase):
    def test_the_verdict_allows_one_predicted_seed_the_other_way(self):
        from msnav import fidelity_report as fr
        margin = fr.TRAP_MARGIN
        rows = {10: (True, 0.6, 0.2), 11: (True, 0.5, 0.5),     # seed 11 the other way: the one allowed
                12: (False, 0.6, 0.9)}                           # trial 0 reached the goal: not predicted
        self.assertEqual(fr.trap_verdict(rows), ([10, 11], True))
        rows[13] = (True, 0.6, 0.6 - margin)                    # by the margin exactly: not more than it
        self.assertEqual(fr.trap_verdict(rows), ([10, 11, 13], False))
        rows[13] = (True, 0.6, np.nan)                          # no drives on the start's side: not below
        self.assertEqual(fr.trap_verdict(rows), ([10, 11, 13], False))
        self.assertEqual(fr.trap_verdict({12: (False, 0.6, 0.2)}), ([], None))


class LastCommitTrapTest(unittest.TestCase):
    def fake(self):
        """A result file of one first-attempt trial with two drives on a 3 x 3 grid (1 m
        apart), the first led by the large scale from the centre, the second by the small
        from (1, 0), and networks of 4 place cells; a wall far north, so every cell lies on
        the start's side."""
        import pandas as pd
        import yaml
        from types import SimpleNamespace
        rng = np.random.default_rng(3)
        grid = np.arange(-1.0, 1.01, 1.0)
        reward = rng.random((3, 3))
        rates = rng.random((4, 3, 3))
        ms = SimpleNamespace(x=grid, y=grid, reward=lambda scale: reward, place_rates=lambda scale: rates)
        net = SimpleNamespace(adjacency_a=rng.random((4, 4)).astype(np.float32),
                              adjacency_b=rng.random((4, 4)).astype(np.float32),
                              reward=rng.random(4).astype(np.float32))
        nets = SimpleNamespace(network=lambda world, root_seed, variant: SimpleNamespace(scales={"large": net}))
        world = SimpleNamespace(walls=np.array([[0.0, 8.0, 1.0, 0.1, 0.0]]), start=np.array([0.0, -1.0, 0.0]),
                                goal=np.array([0.0, 9.0, 0.5]), arena_size=(20.0, 20.0))
        traj = np.zeros((6, 3))
        traj[3:, 0] = 1.0                                                   # steps 4-6 at (1, 0)
        q = rng.random((2, 8))
        d = pd.DataFrame({"step": [1, 4], "outcome": ["drive", "drive"], "dominant_scale": [2, 0],
                          **{f"q_large_{k}": q[:, k] for k in range(8)}})
        trials = pd.DataFrame({"attempt": [0], "failed": [False], "index": [0], "world": ["env4"],
                               "variant": ["v"], "root_seed": [2], "strategy": ["multiscale"]})
        config = yaml.safe_dump({"variants": [{"name": "v", "config": {"params": {"reward_epsilon": 1e-4,
                                                                                   "reward_clamp": 1e6}}}]})
        res = SimpleNamespace(world_data={"env4": world}, trials=trials, decisions=lambda idx: d,
                              trajectory_arrays=lambda idx: ((traj, np.zeros(6, int)), None),
                              map_set=lambda world, variant, root_seed: ms, attrs={"config_yaml": config},
                              scale_names=["small", "medium", "large"])
        return res, nets

    def test_led_keeps_only_the_drives_the_scale_led(self):
        from msnav import fidelity_why as why
        res, nets = self.fake()
        every = why.stored_preplay(res, nets, "env4", "large")[("v", 2)]
        led = why.stored_preplay(res, nets, "env4", "large", led=True)[("v", 2)]
        centre, east = every["grid"][1, 1], every["grid"][1, 2]
        self.assertTrue(np.isfinite(centre) and np.isfinite(east) and centre != east)
        np.testing.assert_array_equal(every["drives"], [centre, east])
        np.testing.assert_array_equal(led["drives"], [centre])             # the small scale's drive left out
        self.assertEqual((every["start_drives"], led["start_drives"]), (2, 2))   # counted before the filter
        self.assertEqual(len(led["live"]), 1)
        np.testing.assert_array_equal(led["grid"], every["grid"])          # the cells' reading is the same

    def test_the_verdict_asks_the_side_at_every_predicted_seed_and_the_trap_at_all_but_one(self):
        from msnav import fidelity_report as fr
        side, margin = fr.LAST_COMMIT_SIDE_AT_LEAST, fr.TRAP_MARGIN
        rows = {1: (True, 0.99, 0.7, 0.3), 2: (True, side, 0.6, 0.6),      # seed 2: the one trap exception
                3: (False, 0.5, 0.7, 0.9)}                                  # trial 0 reached the goal: not asked
        self.assertEqual(fr.last_commit_verdict(rows), ([1, 2], True, True))
        rows[4] = (True, side - 0.01, 0.7, 0.7 - margin - 0.01)            # off the start's side too often
        self.assertEqual(fr.last_commit_verdict(rows), ([1, 2, 4], False, True))
        rows[4] = (True, 1.0, 0.7, 0.7 - margin)                           # by the margin exactly: a second exception
        self.assertEqual(fr.last_commit_verdict(rows), ([1, 2, 4], True, False))
        self.assertEqual(fr.last_commit_verdict({3: rows[3]}), ([], None, None))


class StaticFlow(unittest.TestCase):
    # A 20 x 20 m arena with one wall box 4 m long and 0.4 m thick along x at the origin.
    @staticmethod
    def world(walls=((0.0, 0.0, 4.0, 0.4, 0.0),), start=(-5.0, 0.0), goal=(-3.0, 0.0)):
        from types import SimpleNamespace
        return SimpleNamespace(walls=np.array(walls), arena_size=(20.0, 20.0), start=np.array([*start, 0.0]),
                               goal=np.array([*goal, 0.5]))

    def test_a_range_is_the_distance_to_the_nearest_face_along_the_beam(self):
        from msnav import fidelity_why as why
        r = why.ranges_at([(0.0, -3.0)], self.world(), beams=8)[0]
        # east to x = 10; north-east misses the box (it would meet y = -0.2 at x = 2.8) and meets
        # x = 10 at t = 10 sqrt 2; north the box's lower face at y = -0.2; west x = -10; south y = -10
        np.testing.assert_allclose(r[[0, 1, 2, 4, 6]], [10.0, 10 * np.sqrt(2), 2.8, 10.0, 7.0])
        self.assertAlmostEqual(why.ranges_at([(0.0, -3.0)], self.world(), beams=8, reach=5.0)[0, 0], 5.0)

    def test_the_mask_closes_a_heading_whose_sector_holds_a_near_range(self):
        from msnav import fidelity_why as why
        ranges = np.array([[2.0] * 7 + [0.5]])                  # 8 beams, 45 deg apart: beam 7 (315 deg) near
        # centred, 90 deg wide: heading k's sector is beams k-1, k, k+1
        np.testing.assert_array_equal(why.obstacle_mask(ranges, 1.0, 90.0, False)[0],
                                      [False, True, True, True, True, True, False, False])
        # from the heading clockwise, one beam less than 90 deg: beams k-1 and k
        np.testing.assert_array_equal(why.obstacle_mask(ranges, 1.0, 90.0, True)[0],
                                      [False, True, True, True, True, True, True, False])

    def test_a_flow_drives_the_mean_heading_until_the_goal_a_closed_way_or_the_limit(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        grid = np.arange(-10.0, 10.01, 0.5)
        ms = SimpleNamespace(x=grid, y=grid)
        q = np.zeros((grid.size, grid.size, 8))
        q[grid > -4, :, 0] = 1.0                                 # east, north of y = -4; nothing south of it
        q = q.reshape(-1, 8)
        world = self.world(walls=((0.0, 8.0, 1.0, 0.4, 0.0),))  # far north: every start on the start's side
        params = dict(obstacle_sector="centred", obstacle_sector_deg=45.0, d_safe=1.0, validity_threshold=0.1,
                      goal_shape="square", goal_radius=0.5)
        starts = [(-5.0, 0.0), (-5.0, 2.0), (0.0, -6.0)]
        flows = why.static_flow(ms, q, world, params, starts, 0.6, 40, tail=2)
        # -5, -4.4, -3.8, -3.2: in the goal square after 3 drives
        self.assertEqual(flows[0][:3], ("goal", 3, 1.0))
        np.testing.assert_allclose(flows[0][3], (-3.2, 0.0), atol=1e-12)
        np.testing.assert_allclose(flows[0][4:], (1.2, 1.2), atol=1e-9)   # its last 2 drives: -4.4 to -3.2
        # 2 m north of it: east to x = 9.4 after 24 drives, where the east wall lies 0.6 m ahead
        self.assertEqual(flows[1][:2], ("no valid heading", 24))
        np.testing.assert_allclose(flows[1][3], (9.4, 2.0), atol=1e-9)
        self.assertEqual(flows[2][:2], ("no valid heading", 0))  # no Q value there
        self.assertEqual(flows[2][4:], (0.0, 0.0))
        # with no safe distance the 25th drive would end 0 m from the wall: it stays, held to the limit
        flows = why.static_flow(ms, q, world, dict(params, d_safe=0.0), starts[1:2], 0.6, 40)
        self.assertEqual(flows[0][:2], ("held", 40))
        np.testing.assert_allclose(flows[0][3], (9.4, 2.0), atol=1e-9)
        self.assertEqual(flows[0][4:], (0.0, 0.0))               # standing at the wall for its last decisions

    def test_a_goal_crossing_is_a_drive_through_the_goal_that_the_flow_makes(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        grid = np.arange(-10.0, 10.01, 0.5)
        ms = SimpleNamespace(x=grid, y=grid)
        q = np.zeros((grid.size, grid.size, 8))
        q[:, :, 0] = 1.0                                         # east everywhere
        params = dict(obstacle_sector="centred", obstacle_sector_deg=45.0, d_safe=1.0, validity_threshold=0.1,
                      goal_shape="square", goal_radius=0.5)
        world = self.world(walls=((0.0, 8.0, 1.0, 0.4, 0.0),))  # the goal square: x and y within 0.5 of (-3, 0)
        # a 2 m drive from (-4, 0) ends at (-2, 0), outside the square, through it; 2 m north of it, past it
        crossed = why.goal_crossings(ms, q.reshape(-1, 8), world, params, [(-4.0, 0.0), (-4.0, 2.0)], 2.0, 3)
        np.testing.assert_array_equal(crossed, [True, False])
        self.assertEqual(why.static_flow(ms, q.reshape(-1, 8), world, params, [(-4.0, 0.0)], 2.0, 1)[0][0], "held")
        # by the east wall: the drive from (8, 0) would end at x = 10, on the wall, so it is not made
        world = self.world(walls=((0.0, 8.0, 1.0, 0.4, 0.0),), goal=(9.0, 0.0))
        np.testing.assert_array_equal(why.goal_crossings(ms, q.reshape(-1, 8), world, params, [(8.0, 0.0)], 2.0),
                                      [False])
        np.testing.assert_array_equal(why.goal_crossings(ms, q.reshape(-1, 8), world, params, [(7.5, 0.0)], 1.0),
                                      [True])                    # 1 m: to 8.5, inside the square at 9
        # the decisions on a 5 m lattice: 16 points, none within the body's radius of a wall, all east
        points, valid, heading = why.decision_field(ms, q.reshape(-1, 8), world, params, step_m=5.0)
        np.testing.assert_allclose(np.unique(points[:, 0]), [-7.5, -2.5, 2.5, 7.5])
        self.assertEqual(len(points), 16)
        self.assertTrue(valid.all())
        np.testing.assert_allclose(heading, 0.0, atol=1e-12)

    def test_the_near_goal_share_counts_the_points_past_the_wall_that_point_at_the_goal(self):
        from msnav import fidelity_why as why
        world = self.world(start=(0.0, -5.0), goal=(0.0, 3.0))   # the wall's line y = 0 between them
        params = dict(goal_shape="square", goal_radius=0.5)
        points = [(0.0, 1.0), (1.0, 3.0), (-1.0, 3.0), (2.0, 1.0), (0.0, -1.0), (0.0, 3.2), (0.0, 6.5)]
        valid = [True, True, False, True, True, True, True]
        # north at (0, 1) and west at (1, 3) point at the goal; 80 deg at (2, 1) is 55 deg off its 135;
        # (0, -1) is on the start's side, (0, 3.2) in the goal square, (0, 6.5) 3.5 m away
        heading = np.radians([90.0, 180.0, 0.0, 80.0, 90.0, 0.0, 0.0])
        self.assertAlmostEqual(why.near_goal_pointing(points, valid, heading, world, params), 2 / 4)
        self.assertTrue(np.isnan(why.near_goal_pointing(points[4:], valid[4:], heading[4:], world, params)))

    def test_the_near_goal_decisions_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        shares = {3: {k: [0.4, 0.3] for k in fr.POLICY_MAPS}, 12: {"stored": [0.8, 0.75]}}
        self.assertEqual(fr.near_goal_decisions_verdict(shares), [True, True, True])
        shares[3]["ramp"], shares[3]["stored"], shares[12]["stored"] = [0.5], [0.4, 0.6], [0.7]
        self.assertEqual(fr.near_goal_decisions_verdict(shares), [False, False, False])
        self.assertEqual(fr.near_goal_decisions_verdict({}), [None, None, None])

    def test_the_goal_crossing_verdict_reads_every_count(self):
        from msnav import fidelity_report as fr
        self.assertTrue(fr.goal_crossing_verdict({(3, "ramp"): (10, 1), (12, "stored"): (0, 0)}))
        self.assertFalse(fr.goal_crossing_verdict({(3, "ramp"): (10, 1), (12, "stored"): (9, 1)}))
        self.assertIsNone(fr.goal_crossing_verdict({(3, "ramp"): (0, 0)}))

    def test_the_settled_decision_reads_the_nearest_open_cell_and_the_mask(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        grid = np.arange(-10.0, 10.01, 0.5)
        ms = SimpleNamespace(x=grid, y=grid)
        q = np.zeros((grid.size, grid.size, 8))
        q[:, :, 2] = 1.0                                         # north everywhere
        q[:, grid > 5, :] = np.nan                                # closed cells east of x = 5
        world = self.world(walls=((0.0, 8.0, 1.0, 0.4, 0.0),))
        params = dict(obstacle_sector="centred", obstacle_sector_deg=45.0, d_safe=1.0, validity_threshold=0.1)
        decide = why.SettledDecision(ms, q.reshape(-1, 8), world, params)
        # north in the open; at (7, 0), closed, the nearest open cell's Q (north); under the
        # wall box (its lower face at y = 7.8, 0.8 m ahead) north is closed: nothing named
        named, heading = decide(np.array([[0.0, 0.0], [7.0, 0.0], [0.0, 7.0]]))
        self.assertEqual(list(named), [True, True, False])
        np.testing.assert_allclose(heading[:2], [np.pi / 2, np.pi / 2])

    def test_the_dominant_decision_names_the_valid_scale_of_the_largest_variation(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        grid = np.arange(-10.0, 10.01, 0.5)
        ms = SimpleNamespace(x=grid, y=grid)
        q0, q1 = np.zeros((grid.size, grid.size, 8)), np.zeros((grid.size, grid.size, 8))
        q0[:, :, 2] = 1.0                          # north: a variation of 2 over the 7 pairs
        q1[:, :, [2, 4]] = 1.0                     # north and west: a variation of 4, so it leads where valid
        q0[grid < -5, :, :] = 0.0                  # scale 0 silent south of y = -5
        q1[:, grid < -5, :] = 0.0                  # scale 1 silent west of x = -5
        world = self.world(walls=((0.0, 8.0, 1.0, 0.4, 0.0),))
        params = dict(obstacle_sector="centred", obstacle_sector_deg=45.0, d_safe=1.0, validity_threshold=0.1)
        decide = why.DominantDecision(ms, [q0.reshape(-1, 8), q1.reshape(-1, 8)], world, params)
        # in the open scale 1; under the wall box north is closed, scale 0 has nothing left and
        # scale 1 still leads; west of x = -5 scale 0 alone; south-west of both, none
        points = np.array([[0.0, 0.0], [0.0, 7.0], [-7.0, 0.0], [-7.0, -7.0]])
        np.testing.assert_array_equal(decide.dominant(points), [1, 1, 0, -1])
        named, _ = decide(points)
        self.assertEqual(list(named), [True, True, True, False])

    def test_the_variation_parts_split_a_scales_variation_at_the_closed_and_the_zero_headings(self):
        from msnav import fidelity_why as why
        q = np.array([[[1.0] * 8], [[0.5, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0]]])   # 2 scales x 1 point
        mask = np.ones((1, 8), bool)
        mask[0, 2] = False                                          # north closed
        got = why.variation_parts(q, mask, 0.1, "ccw")
        # flat scale 0: masked [1, 1, 0, 1, ...] varies by 2, all at the pairs (1, 2) and (2, 3);
        # unmasked it does not vary. Scale 1 masked [.5, 1, 0, 0, ...]: .5 + 1 = 1.5, of which 1
        # at the closed pairs; unmasked .5 + .5 + .5 = 1.5, of which .5 at the pair (2, 3) touching
        # the zero at heading 3
        np.testing.assert_allclose(got["masked"][:, 0], [2.0, 1.5], rtol=1e-5)
        np.testing.assert_allclose(got["closed"][:, 0], [2.0, 1.0], rtol=1e-5)
        np.testing.assert_allclose(got["unmasked"][:, 0], [0.0, 1.5], rtol=1e-5)
        np.testing.assert_allclose(got["zero"][:, 0], [0.0, 0.5], rtol=1e-5)
        np.testing.assert_array_equal(got["valid"][:, 0], [True, True])
        # the mask hands the flat scale the weight: 2 against 1.5 masked, 0 against 1.5 before it
        self.assertEqual(why.fuse(np.where(mask, q, 0.0), 0.1, "ccw")[2][0], 0)
        self.assertEqual(why.fuse(q, 0.1, "ccw")[2][0], 1)
        # a scale whose peak is below the threshold is invalid, its variation 0
        low = why.variation_parts(0.05 * q, mask, 0.1, "ccw")
        self.assertFalse(low["valid"].any())
        np.testing.assert_array_equal(low["masked"], 0.0)

    def test_the_mask_after_the_fusion_weighs_the_scales_before_masking(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        grid = np.arange(-10.0, 10.01, 0.5)
        ms = SimpleNamespace(x=grid, y=grid)
        flat, peaked = np.ones((grid.size ** 2, 8)), np.zeros((grid.size ** 2, 8))
        peaked[:, [2, 3]] = 1.0                                      # north and north-west
        net = SimpleNamespace(adjacency_a=np.zeros((1, 1)), adjacency_b=np.zeros((1, 1)), reward=np.zeros(1))
        grids = [why.PreplayGrid(np.zeros((1, grid.size, grid.size)), net, 1e-3, 1.0) for _ in range(2)]
        for g, q in zip(grids, (flat, peaked)):
            g.q[:], g.known[:] = q, True                             # the Q values, already known
        after = why.MaskAfterGrid(grids, 0.1, "ccw")
        # before the mask the flat scale does not vary, so the fused profile is the peaked one's
        np.testing.assert_allclose(after[[0]][0] / why.FUSED_SCALE, [0, 0, 1, 1, 0, 0, 0, 0], atol=1e-5)
        world = StaticFlow.world(walls=((0.0, 8.0, 1.0, 0.4, 0.0),))
        params = dict(obstacle_sector="centred", obstacle_sector_deg=45.0, d_safe=1.0, validity_threshold=0.1)
        points = np.array([[0.0, 0.0], [0.0, 7.0]])
        # in the open: between north and north-west, 112.5 deg, as the agent's fusion
        named, heading = why.SettledDecision(ms, after, world, params)(points)
        self.assertEqual(list(named), [True, False])
        self.assertAlmostEqual(np.degrees(heading[0]), 112.5)
        # under the wall box the mask closes north-east, north and north-west (the wall's face
        # 0.8 m north, 0.87 m at 67.5 deg): the agent's masked fusion still leads, by the flat
        # scale, south; after the fusion nothing is left open of the peaked profile
        named, heading = why.SettledDecision(ms, grids, world, params)(points)
        self.assertEqual(list(named), [True, True])
        self.assertAlmostEqual(np.degrees(heading[1]) % 360, 270.0, places=4)

    def test_the_variation_verdict_counts_the_mappings_and_the_staying_flows(self):
        from msnav import fidelity_report as fr

        def reading(large_m, large, medium, closed):
            return {"dominant (m)": {"large": large_m}, "large": {"unmasked": large, "closed": closed},
                    "medium": {"unmasked": medium}}
        # three mappings: the large scale leads two of them under (m) and varies more before the
        # mask at two (one medium reading missing); closed parts .2, .4, .9: median .4
        parts = [reading(0.8, 1.2, 0.6, 0.2), reading(0.5, 1.0, float("nan"), 0.4), reading(0.3, 0.9, 0.4, 0.9)]
        totals = {(12, "stay", "(m)"): (3, 40, 100)}                # 40 of 100 past the wall: fewer than half
        self.assertEqual(fr.variation_verdict(totals, parts), [True, True, True, True])
        parts[1]["dominant (m)"]["large"], parts[2]["large"]["unmasked"] = 0.4, 0.1   # one mapping led, one larger
        totals[(12, "stay", "(m)")] = (3, 50, 100)                  # half: (Z5) fails
        self.assertEqual(fr.variation_verdict(totals, parts), [False, False, True, False])
        self.assertEqual(fr.variation_verdict({}, []), [None, None, None, None])

    def test_the_preplay_reach_is_the_distance_to_the_predictions_centre(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        grid = np.arange(-2.0, 2.01, 1.0)
        ms = SimpleNamespace(x=grid, y=grid)
        rates = np.full((3, 5, 5), 0.05)
        rates[0, 2, 2], rates[1, 2, 4], rates[2, 4, 2] = 1.0, 1.0, 1.0   # places (0, 0), (2, 0), (0, 2)
        rates[1:, 2, 2] = 0.2                                             # cells 1 and 2 at 0.2 at the origin
        a, b = np.zeros((3, 3)), np.zeros((3, 3))
        a[1, 0], b[2, 0] = 2.0, 1.6          # cell 0 predicts cell 1 eastwards, cell 2 northwards
        net = SimpleNamespace(adjacency_a=a, adjacency_b=b)
        got = why.preplay_reach(ms, rates, net, np.array([[0.0, 0.0]]), np.array([2 * 5 + 2]))[0]
        # east: u = tanh(max(0, (0, 2, 0) - (1, .2, .2))) is cell 1 alone, 2 m off; west and south
        # predict nothing; north-east: cells 1 and 2 at tanh(1.414 - .2) and tanh(1.131 - .2)
        u1, u2 = np.tanh(2 * np.sqrt(0.5) - 0.2), np.tanh(1.6 * np.sqrt(0.5) - 0.2)
        self.assertAlmostEqual(got[0], 2.0)
        self.assertAlmostEqual(got[1], np.hypot(2 * u1, 2 * u2) / (u1 + u2))
        self.assertTrue(np.isnan(got[[4, 5, 6]]).all())
        self.assertAlmostEqual(got[2], 2.0)                 # north: cell 2 alone

    def test_the_map_variation_reads_the_map_ahead_along_the_headings(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        grid = np.arange(-2.0, 2.01, 1.0)
        ms = SimpleNamespace(x=grid, y=grid)
        reward = np.tile(grid + 3.0, (5, 1))                 # x + 3: rising eastwards
        # 1 m ahead, the nearest cells read E 4, NE 4, N 3, NW 2, W 2, SW 2, S 3, SE 4; normalised by
        # 4, the neighbouring pairs differ by 0, .25, .25, 0, 0, .25, .25
        got = why.map_variation(ms, reward, np.array([[0.0, 0.0], [2.0, 0.0]]), 1.0, "ccw")
        self.assertAlmostEqual(got[0], 1.0, places=5)
        self.assertTrue(np.isnan(got[1]))                    # east of (2, 0) lies off the grid
        reward[2, 3] = np.nan                                # inside an obstacle: no reading
        self.assertTrue(np.isnan(why.map_variation(ms, reward, np.array([[0.0, 0.0]]), 1.0, "ccw")[0]))

    def test_the_world_leads_verdict_compares_the_large_lead_and_the_12h_trials(self):
        from msnav import fidelity_report as fr
        led = {"small": 0.1, "medium": 0.2, "large": 0.6, "exploring": 0.1}
        leads = {(3, "env1_open", 1): (led, 240.0, 0, {0: 240}),
                 (12, "env1_open", 1): (led, 233.0, 0, {0: 233, 1: 250})}
        twelve = {("env1_open", 1): {0: 233, 1: 250}, ("env2_one_obstacle", 1): {0: 999}}
        self.assertEqual(fr.world_leads_verdict(leads, twelve), [True, True])
        # the large scale at .3 of the steps against .1 + .2: not more; one 12 h trial took other steps
        leads[(3, "env1_open", 1)] = ({**led, "large": 0.3}, 240.0, 0, {0: 240})
        twelve[("env1_open", 1)][1] = 251
        self.assertEqual(fr.world_leads_verdict(leads, twelve), [False, False])
        self.assertEqual(fr.world_leads_verdict({}, {}), [None, None])

    def test_the_world_leads_pool_each_worlds_multiscale_steps_by_their_dominant_scale(self):
        import contextlib
        from types import SimpleNamespace
        from unittest import mock
        import pandas as pd
        from msnav import fidelity_report as fr
        v12 = next(n for n, h in fr.curve_hours().items() if h == 12)
        trials = pd.DataFrame({"variant": [v12] * 4, "world": ["env1_open"] * 3 + ["env2_one_obstacle"],
                               "root_seed": [1, 1, 1, 1],
                               "strategy": ["multiscale", "multiscale", "large", "multiscale"],
                               "failed": [False, False, False, True], "index": [0, 1, 0, 0],
                               "steps": [4, 2, 9, 9], "timed_out": [False, True, False, False]})
        dominant = {0: np.array([2, 2, -1, 1]), 1: np.array([0, 2])}     # row 0: large twice, exploring, medium
        res = SimpleNamespace(trials=trials, scale_names=["small", "medium", "large"],
                              trajectory_arrays=lambda idx: ((None, dominant[idx]), None))
        with mock.patch.object(fr, "load", lambda path: contextlib.nullcontext(res)):
            got = fr._world_leads("f")
        # the large agent's row and the failed row left out: env1's two multiscale trials, 6 steps
        self.assertEqual(list(got), [(12, "env1_open", 1)])
        shares, mean, out, steps = got[(12, "env1_open", 1)]
        self.assertEqual(shares, {"small": 1 / 6, "medium": 1 / 6, "large": 3 / 6, "exploring": 1 / 6})
        self.assertEqual((mean, out, steps), (3.0, 1, {0: 4, 1: 2}))

    def test_the_profile_shape_splits_the_variation_into_contrast_and_shape(self):
        from msnav import fidelity_why as why
        one = [0.5, 0.5, 0.5, 1.0, 0.5, 0.5, 0.5, 0.5]            # one peak: variation .5 + .5 over contrast .5
        two = [0.5, 1.0, 0.5, 1.0, 0.5, 0.5, 0.5, 0.5]            # two peaks: 2 over .5
        q = np.array([[one, two, [0.3] * 8, [0.05] * 8]])         # 1 scale x 4 points
        contrast, shape = why.profile_shape(q, 0.1, "ccw")
        np.testing.assert_allclose(contrast[0, :3], [0.5, 0.5, 0.0])
        np.testing.assert_allclose(shape[0, :2], [2.0, 4.0], rtol=1e-5)
        self.assertTrue(np.isnan(shape[0, 2]))                    # flat: no contrast, no shape
        self.assertTrue(np.isnan(contrast[0, 3]) and np.isnan(shape[0, 3]))   # below the threshold

    def test_the_profile_shape_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(large, medium):
            return {"large": {"contrast": large[0], "shape": large[1]},
                    "medium": {"contrast": medium[0], "shape": medium[1]}}
        # the large contrast larger at two of three; its shape no larger at two of three
        parts = [reading((0.6, 2.0), (0.3, 2.5)), reading((0.5, 3.0), (0.2, 2.0)), reading((0.1, 2.0), (0.4, 2.0))]
        self.assertEqual(fr.profile_shape_verdict(parts), [True, True])
        parts[1]["large"]["contrast"], parts[2]["large"]["shape"] = 0.1, 2.1    # larger at one; no larger at one
        self.assertEqual(fr.profile_shape_verdict(parts), [False, False])
        self.assertEqual(fr.profile_shape_verdict([]), [None, None])

    def slope_case(self):
        """A wall along y = 0 (x in -2..2), the start's side y > 0 and the goal at (10, 1): cells 0-3
        have their places at (7, 1), (5, 1), (3, 1), (1, 1), 3, 5, 7 and 9 m straight from the goal,
        and weights exp(-L / 2); cell 4 lies past the wall's line at weight 1, the largest; cell 5,
        at (2, 1), weighs 1e-5, below a thousandth of it."""
        from types import SimpleNamespace
        ms = SimpleNamespace(x=np.arange(0.0, 10.01, 1.0), y=np.array([-1.0, 0.0, 1.0]))
        rates = np.zeros((6, 3, 11))
        for cell, (x, y) in enumerate([(7, 1), (5, 1), (3, 1), (1, 1), (5, -1), (2, 1)]):
            rates[cell, y + 1, x] = 1.0
        weights = np.append(np.exp(-np.array([3.0, 5.0, 7.0, 9.0]) / 2), [1.0, 1e-5])
        return ms, rates, weights, self.world(start=(-5.0, 1.0), goal=(10.0, 1.0))

    def test_the_weight_fall_is_the_log_weights_slope_per_way_round_metre(self):
        from msnav import fidelity_why as why
        ms, rates, weights, world = self.slope_case()
        # over cells 0-3 alone, log(w / 1) = -L / 2: a fall of 0.5 per metre; cells 4 and 5 would break it
        self.assertAlmostEqual(why.weight_fall(ms, rates, weights, world), 0.5)
        keep, length = why.slope_cells(ms, rates, weights, world)
        np.testing.assert_array_equal(keep, [True, True, True, True, False, False])
        np.testing.assert_allclose(length[:4], [3.0, 5.0, 7.0, 9.0])
        # a floor above exp(-2.5) leaves cells 0 and 1: too few for a slope
        self.assertTrue(np.isnan(why.weight_fall(ms, rates, weights, world, floor=0.05)))

    def test_the_replay_speed_is_the_way_round_metres_per_replay_step(self):
        from msnav import fidelity_why as why
        ms, rates, weights, world = self.slope_case()
        # cells 0-2 arrive at steps 1, 2 and 3 at 3, 5 and 7 m: 2 m a step; cell 3 is never reached (20)
        arrival = np.array([1, 2, 3, 20, 0, 0])
        self.assertAlmostEqual(why.replay_speed(ms, rates, weights, arrival, 20, world), 2.0)
        # every cell arriving at one step: no slope
        self.assertTrue(np.isnan(why.replay_speed(ms, rates, weights, np.full(6, 4), 20, world)))

    def test_the_common_ramp_is_one_function_of_place_for_every_scale(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        ms, rates, _, world = self.slope_case()
        net = SimpleNamespace(adjacency_a=np.eye(6), adjacency_b=np.eye(6))
        rates[5] = 0.0                                              # cell 5 without a field
        rates[:, :2, 0] = np.nan                                    # (0, -1) and (0, 0) inside an obstacle
        # the open cells' farthest from (10, 1): (0, 1), 10 m straight; (1, -1) is hypot(9, 2) m, (1, 0)
        # on the wall's line 1.5 m from its end, 1.5 + hypot(7.5, 1)
        self.assertAlmostEqual(why.open_top(ms, rates, world), 10.0)
        got = why.ramp_network(ms, rates, net, world, 8.0).reward
        # cells 0-3 at 3, 5, 7 and 9 m: (8 - L) / 8, at least 0; cell 4 at (5, -1) is hypot(5, 2) m away
        np.testing.assert_allclose(got, [5 / 8, 3 / 8, 1 / 8, 0.0, (8 - np.hypot(5.0, 2.0)) / 8, 0.0])
        self.assertIs(got.__class__, np.ndarray)
        np.testing.assert_array_equal(why.ramp_network(ms, rates, net, world, 0.0).reward, np.zeros(6))
        # the ideal network is the ramp whose top is its own farthest place, cell 3's 9 m, over its
        # largest weight, cell 0's (9 - 3) / 9: so that cell weighs 1
        ideal = why.ideal_network(ms, rates, net, world).reward
        np.testing.assert_allclose(ideal, why.ramp_network(ms, rates, net, world, 9.0).reward * 9.0 / 6.0)
        np.testing.assert_array_equal(ideal, why.ramp_network(ms, rates, net, world, 9.0, peak_one=True).reward)
        self.assertEqual(ideal.max(), 1.0)

    def test_the_common_ramp_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(large, medium):
            return {k: dict(zip(("ramp", "ratio"), x)) for k, x in (("large", large), ("medium", medium))}
        # the large ramp map varies no more at two of three; the medium ratio lower at two of three
        parts = [reading((0.5, 0.9), (0.6, 0.3)), reading((0.7, 0.8), (0.7, 0.2)), reading((0.9, 0.1), (0.4, 0.5))]
        self.assertEqual(fr.common_ramp_verdict(parts), [True, True])
        parts[1]["large"].update(ramp=0.8, ratio=0.2)               # each now at one of three
        self.assertEqual(fr.common_ramp_verdict(parts), [False, False])
        self.assertEqual(fr.common_ramp_verdict([]), [None, None])

    def test_the_neighbours_weight_contrast_and_arrival_spread_are_read_within_the_distance(self):
        from msnav import fidelity_why as why
        ms, rates, weights, world = self.slope_case()
        # the start side's cells 0-3 at x = 7, 5, 3, 1 (y = 1), weights exp(-L / 2); within 2 m the
        # neighbourhoods {0, 1}, {0, 1, 2}, {1, 2, 3}, {2, 3}: spans of 2, 4, 4 and 2 m of L, contrasts
        # 1 - exp(-1), 1 - exp(-2), 1 - exp(-2), 1 - exp(-1)
        arrival = np.array([1, 3, 4, 20, 0, 0])            # cell 3 never reached
        contrast, spread, model = why.neighbour_readings(ms, rates, weights, arrival, 20, world, 2.0, 6.0)
        self.assertAlmostEqual(contrast, 1 - (np.exp(-1.0) + np.exp(-2.0)) / 2)
        # neighbourhoods {0, 1}: spread 2; {0, 1, 2}: 3; {1, 2, 3}: 1 (3 unreached); {2, 3}: 0
        self.assertAlmostEqual(spread, 1.5)
        self.assertAlmostEqual(model, np.median(1 - np.exp(-np.array([2.0, 3.0, 1.0, 0.0]) / 6)))
        # within 1 m no cell has another: nothing to read
        self.assertTrue(np.isnan(why.neighbour_readings(ms, rates, weights, arrival, 20, world, 1.0, 6.0)).all())

    def test_the_neighbour_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(medium, large):
            return {k: dict(zip(("contrast", "spread", "model"), x)) for k, x in (("medium", medium), ("large", large))}
        # the medium contrast and spread smaller at two of three; both near the model at two of three
        parts = [reading((0.1, 1.0, 0.15), (0.4, 3.0, 0.39)), reading((0.2, 2.0, 0.28), (0.3, 2.5, 0.34)),
                 reading((0.5, 4.0, 0.1), (0.3, 1.0, 0.2))]
        self.assertEqual(fr.neighbour_verdict(parts), [True, True, True])
        parts[1]["medium"].update(contrast=0.6, spread=3.0)    # smaller at one of three; 0.6 over 0.28 is off
        self.assertEqual(fr.neighbour_verdict(parts), [False, False, False])
        self.assertFalse(fr._near_model(reading((0.1, 0.0, 0.0), (0.3, 1.0, 0.3))))   # no spread: no model
        self.assertEqual(fr.neighbour_verdict([]), [None, None, None])

    def test_a_shuffle_reorders_the_start_sides_weights_alone(self):
        from msnav import fidelity_why as why
        ms, rates, weights, world = self.slope_case()
        got = why.shuffled_weights(ms, rates, weights, world, np.random.default_rng(1))
        # cells 0-3 trade their weights among themselves; 4 (past the wall's line) and 5 (below the
        # floor) keep theirs
        np.testing.assert_array_equal(np.sort(got[:4]), np.sort(weights[:4]))
        np.testing.assert_array_equal(got[4:], weights[4:])
        orders = {tuple(why.shuffled_weights(ms, rates, weights, world, np.random.default_rng(s))[:4])
                  for s in range(20)}
        self.assertGreater(len(orders), 1)                         # the orders differ with the generator
        again = why.shuffled_weights(ms, rates, weights, world, np.random.default_rng(1))
        np.testing.assert_array_equal(again, got)                  # and repeat with its seed

    def test_the_shuffle_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(medium, large):
            return {k: dict(zip(("stored", "shuffled"), x)) for k, x in (("medium", medium), ("large", large))}
        # the medium stored map no more varied than its shuffles at two of three; the large more at two
        parts = [reading((0.2, 0.3), (0.9, 0.5)), reading((0.4, 0.4), (0.8, 0.6)), reading((0.5, 0.3), (0.4, 0.6))]
        self.assertEqual(fr.shuffle_verdict(parts), [True, True])
        parts[1]["medium"]["stored"], parts[1]["large"]["stored"] = 0.5, 0.6     # each now at one of three
        self.assertEqual(fr.shuffle_verdict(parts), [False, False])
        self.assertEqual(fr.shuffle_verdict([]), [None, None])

    def test_the_q_values_of_several_weight_sets_are_each_sets_own(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        rng = np.random.default_rng(3)
        a, b = rng.normal(size=(5, 5)), rng.normal(size=(5, 5))
        v = rng.uniform(size=(5, 4))
        weights = rng.uniform(size=(3, 5))
        got = why.preplay_q_sets(SimpleNamespace(adjacency_a=a, adjacency_b=b), v, weights, 1e-4, 1e6)
        self.assertEqual(got.shape, (3, 4, 8))
        for i, w in enumerate(weights):
            np.testing.assert_allclose(got[i], why.preplay_q(SimpleNamespace(adjacency_a=a, adjacency_b=b, reward=w),
                                                             v, 1e-4, 1e6), rtol=1e-12)
        # by hand at heading 0 (east): u = tanh(max(0, A v - v)), Q = w . u / |u|_1
        u = np.tanh(np.maximum(0.0, a @ v - v))
        np.testing.assert_allclose(got[1, :, 0], weights[1] @ u / u.sum(axis=0), rtol=1e-12)

    def test_the_q_shuffle_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(medium, large):
            return {k: dict(zip(("stored", "shuffled"), x)) for k, x in (("medium", medium), ("large", large))}
        # each scale's stored below its shuffles at two of three; the medium ratio lower at two of three
        parts = [reading((0.2, 0.6), (0.8, 1.0)), reading((0.2, 0.5), (0.7, 1.4)), reading((0.9, 0.6), (0.4, 0.3))]
        self.assertEqual(fr.q_shuffle_verdict(parts), [True, True, True])
        parts[0]["medium"]["stored"], parts[0]["large"]["stored"] = 0.7, 1.1     # each now at one of three
        self.assertEqual(fr.q_shuffle_verdict(parts), [False, False, False])
        self.assertTrue(np.isnan(fr._shuffle_ratio(reading((0.2, 0.0), (0.1, 0.1)), "medium")))
        self.assertEqual(fr.q_shuffle_verdict([]), [None, None, None])

    def test_a_value_swap_keeps_the_order_and_takes_the_other_values(self):
        from msnav import fidelity_why as why
        ms, rates, weights, world = self.slope_case()
        # the start side's cells 0-3 over the largest weight (cell 4's 1): exp(-L / 2) at L = 3, 5, 7, 9
        np.testing.assert_allclose(why.start_side_values(ms, rates, weights, world),
                                   np.exp(-np.array([3.0, 5, 7, 9]) / 2))
        # given the values 0.1, 0.2, 0.4, 0.8: cell 0, the largest of the four, takes 0.8, cell 3 the
        # smallest 0.1 (times the largest weight, 1); cells 4 and 5 keep theirs
        got = why.valued_weights(ms, rates, weights, world, np.array([0.4, 0.1, 0.8, 0.2]))
        np.testing.assert_allclose(got, [0.8, 0.4, 0.2, 0.1, 1.0, 1e-5])
        # two values for four cells: by quantile, 0.1, then a third and two thirds of the way, then 0.4
        got = why.valued_weights(ms, rates, weights * 2.0, world, np.array([0.1, 0.4]))
        np.testing.assert_allclose(got[:4], 2.0 * np.array([0.4, 0.3, 0.2, 0.1]))

    def test_the_value_swap_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(medium, large):
            return {k: dict(zip(("own", "swapped"), x)) for k, x in (("medium", medium), ("large", large))}
        # the medium profiles vary more with the large values at two of three; the large less at two
        parts = [reading((0.2, 0.4), (0.5, 0.3)), reading((0.2, 0.3), (0.5, 0.2)), reading((0.4, 0.3), (0.5, 0.6))]
        self.assertEqual(fr.value_swap_verdict(parts), [True, True])
        parts[1]["medium"]["swapped"], parts[1]["large"]["swapped"] = 0.1, 0.7   # each now at one of three
        self.assertEqual(fr.value_swap_verdict(parts), [False, False])
        self.assertEqual(fr.value_swap_verdict([]), [None, None])

    def test_the_turnover_parts_of_a_preplay_turning_round_four_cells(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        # from cell 0, east leads to cell 1, north to 2, west to 3, south to 4: each basis heading's
        # prediction is one cell (even headings) or two cells' halves (odd ones)
        a, b = np.zeros((5, 5)), np.zeros((5, 5))
        a[1, 0], a[3, 0], b[2, 0], b[4, 0] = 3.0, -3.0, 3.0, -3.0
        w = np.array([0.0, 1.0, 0.5, 0.25, 0.75])
        net = SimpleNamespace(adjacency_a=a, adjacency_b=b, reward=w)
        v = np.zeros((5, 2))
        v[0, 0] = 1.0                                  # the second column predicts nothing at any heading
        full, variation, turnover, breadth = why.turnover_parts(net, v, 1e-4, 1e6, "ccw")
        np.testing.assert_array_equal(full, [True, False])
        # Q = 1, 0.75, 0.5, 0.375, 0.25, 0.5, 0.75, 0.875: its seven ccw steps sum to 1.375
        self.assertAlmostEqual(variation[0], 1.375 / (1 + 1e-6), places=12)
        self.assertEqual(variation[1], 0.0)
        # half of each pair's prediction moves, over seven pairs; breadths 1 and 2 by turns
        self.assertAlmostEqual(turnover[0], 3.5, places=12)
        self.assertAlmostEqual(breadth[0], 1.5, places=12)
        self.assertTrue(np.isnan(turnover[1]) and np.isnan(breadth[1]))
        # the gap of the first pair: half the activity moves from cell 1 (weight 1) to cell 2 (0.5)
        self.assertAlmostEqual(variation[0] / turnover[0], 1.375 / 3.5 / (1 + 1e-6), places=12)
        # the code's pairs (0, 7, ..., 1) sum to 1.25 over the same turnover
        _, coded, coded_turnover, _ = why.turnover_parts(net, v, 1e-4, 1e6, "as_coded")
        self.assertAlmostEqual(coded[0], 1.25 / (1 + 1e-6), places=12)
        self.assertAlmostEqual(coded_turnover[0], 3.5, places=12)
        # the variation is the fusion's, of preplay_q's Q values, at any adjacency
        rng = np.random.default_rng(5)
        net = SimpleNamespace(adjacency_a=rng.normal(size=(6, 6)), adjacency_b=rng.normal(size=(6, 6)),
                              reward=rng.uniform(size=6))
        v = rng.uniform(size=(6, 4))
        q = why.preplay_q(net, v, 1e-4, 1e6)
        for pairs in ("ccw", "as_coded"):
            np.testing.assert_allclose(why.turnover_parts(net, v, 1e-4, 1e6, pairs)[1],
                                       why.fusion_weights(q[None], 0.0, pairs)[2][0], rtol=1e-12)

    def test_the_breadth_parts_of_a_preplay_by_hand(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        h = np.sqrt(0.5)
        # cell 0 drives cell 1 east (3) and cell 3 north (2); cell 1 drives cell 2 east (2)
        a, b = np.zeros((5, 5)), np.zeros((5, 5))
        a[1, 0], a[2, 1], b[3, 0] = 3.0, 2.0, 2.0
        w = np.array([0.0, 1.0, 0.5, 0.25, 0.75])
        v = np.array([[1.0], [0.5], [0.0], [0.0], [0.0]])
        activity, drive, kept, unsubtracted = why.breadth_parts(
            SimpleNamespace(adjacency_a=a, adjacency_b=b, reward=w), v, 1e-4, 1e6, "ccw")
        self.assertAlmostEqual(activity[0], 1.5 ** 2 / 1.25, places=12)
        # the drives: east (0, 3, 1, 0, 0); north-east h (0, 3, 1, 2, 0); north and north-west cell 3
        # alone; none from west to south; south-east h (0, 3, 1, 0, 0)
        np.testing.assert_allclose(drive[:, 0], [1.6, 18 / 7, 1, 1, np.nan, np.nan, np.nan, 1.6], rtol=1e-12)
        # the subtraction takes cell 1's rate 0.5 from its drive, where it is driven; cell 0 is not
        np.testing.assert_allclose(kept[:, 0], [3.5 / 4, (6 * h - 0.5) / (6 * h), 1, 1, np.nan, np.nan, np.nan,
                                                (4 * h - 0.5) / (4 * h)], rtol=1e-12)
        # without the subtraction each heading's Q is the mean weight under tanh of its drive
        t = np.tanh
        q = np.array([(t(3) + 0.5 * t(1)) / (t(3) + t(1)),
                      (t(3 * h) + 0.5 * t(h) + 0.25 * t(2 * h)) / (t(3 * h) + t(h) + t(2 * h)), 0.25, 0.25, 0, 0, 0,
                      (t(3 * h) + 0.5 * t(h)) / (t(3 * h) + t(h))])
        self.assertAlmostEqual(unsubtracted[0], np.abs(np.diff(q)).sum() / (q.max() + 1e-6), places=12)
        self.assertTrue(np.isnan(why.effective_cells(np.zeros((3, 1)))[0]))

    def test_the_breadth_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr
        names = ("activity", "drive", "prediction", "kept", "unsubtracted")

        def reading(medium, large):
            return {k: dict(zip(names, x)) for k, x in (("medium", medium), ("large", large))}
        # the large activity within 2x at two of three (1.5x, 0.6x; 3x); its drive ratio (0.5, 0.4, 0.1)
        # above its prediction ratio (0.2, 0.3, 0.2) at two; its kept share smaller at two; unsubtracted
        # no more varied at two (0.8, 1.0; 1.2)
        parts = [reading((20, 30, 30, 0.9, 1.0), (30, 15, 6, 0.5, 0.8)),
                 reading((20, 30, 30, 0.9, 1.0), (12, 12, 9, 0.6, 1.0)),
                 reading((10, 30, 30, 0.5, 1.0), (30, 3, 6, 0.6, 1.2))]
        self.assertEqual(fr.breadth_verdict(parts), [True, True, True, True])
        parts[1]["large"].update(activity=50, drive=6, kept=0.95, unsubtracted=1.1)   # each now at one of three
        self.assertEqual(fr.breadth_verdict(parts), [False, False, False, False])
        self.assertEqual(fr.breadth_verdict([]), [None] * 4)

    def test_the_activity_parts_of_three_cells_by_hand(self):
        from msnav import fidelity_why as why
        nan = np.nan
        rates = np.array([[[1.0, 0.5, 0.0], [0.0, 0.0, nan]],
                          [[0.0, 1.0, 0.6], [0.7, 0.2, nan]],
                          [[0.0, 0.0, 0.0], [0.0, 0.0, nan]]])      # a silent cell; one closed map cell
        count, evenness, coverage, area = why.activity_parts(rates, np.array([1, 3]))
        # map cell 1 holds cells 0 (0.5) and 1 (1.0): 2 active, breadth 1.5^2 / 1.25 = 1.8; map cell 3 cell 1 alone
        np.testing.assert_array_equal(count, [2, 1])
        np.testing.assert_allclose(evenness, [0.9, 1.0], rtol=1e-12)
        # active counts 1, 2, 1, 1, 1 over the five open map cells
        self.assertAlmostEqual(coverage, 1.2, places=12)
        # half-maximum fields of 2 and 3 map cells (0.0625 m2 each); the silent cell has none
        self.assertAlmostEqual(area, 2.5 * 0.0625, places=12)

    def test_the_activity_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr
        names = ("count", "coverage", "area", "evenness")

        def reading(medium, large):
            return {k: dict(zip(names, x)) for k, x in (("medium", medium), ("large", large))}
        # the large count and coverage smaller, its area larger, its evenness within two thirds, at two of three
        parts = [reading((20, 30, 2.0, 0.3), (5, 10, 8.0, 0.25)), reading((20, 30, 2.0, 0.3), (6, 12, 6.0, 0.2)),
                 reading((5, 10, 8.0, 0.3), (20, 30, 2.0, 0.1))]
        self.assertEqual(fr.activity_verdict(parts), [True, True, True, True])
        parts[1]["large"].update(count=25, coverage=40, area=1.0, evenness=0.19)   # each now at one of three
        self.assertEqual(fr.activity_verdict(parts), [False, False, False, False])
        self.assertEqual(fr.activity_verdict([]), [None] * 4)

    def test_the_cell_count_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(medium_coverage, medium, large, ratio, dominant):
            return {"coverage": {"medium": medium_coverage, "large": 2.5},
                    "unmasked": {"medium": medium, "large": large}, "ratio": ratio, "dominant": dominant}
        stored = {1: reading(9.0, 0.2, 0.5, 2.0, 0.9), 2: reading(8.0, 0.2, 0.5, 2.2, 0.9),
                  3: reading(9.0, 0.2, 0.5, 1.8, 0.9)}
        # with 500: coverages 5.0 and 5.0 within two thirds of 9.0 and 8.0, 7.0 not; the large the more varied
        # and leading at two of three; the median ratio 1.5 below the stored median 2.0
        fewer = {1: reading(5.0, 0.3, 0.4, 1.5, 0.6), 2: reading(5.0, 0.3, 0.2, 1.2, 0.4),
                 3: reading(7.0, 0.3, 0.5, 1.9, 0.5)}
        self.assertEqual(fr.cell_count_verdict(fewer, stored), [True, True, True, True])
        fewer[1].update(coverage={"medium": 8.0, "large": 2.5}, unmasked={"medium": 0.5, "large": 0.4}, ratio=2.5,
                        dominant=0.3)                                             # each now at one of three
        fewer[2]["ratio"] = 2.1                                                   # the median ratio now 2.1
        self.assertEqual(fr.cell_count_verdict(fewer, stored), [False, False, False, False])
        # the coverage compared only at seeds with both; no 500-cell mapping, no verdict
        self.assertIsNone(fr.cell_count_verdict({4: fewer[1]}, stored)[0])
        self.assertEqual(fr.cell_count_verdict({}, stored), [None] * 4)

    def test_the_footprint_shift_of_a_preplay_by_hand(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        # the turnover test's ring: from cell 0, east leads to cell 1, north to 2, west to 3, south to 4
        a, b = np.zeros((5, 5)), np.zeros((5, 5))
        a[1, 0], a[3, 0], b[2, 0], b[4, 0] = 3.0, -3.0, 3.0, -3.0
        net = SimpleNamespace(adjacency_a=a, adjacency_b=b)
        v = np.zeros((5, 2))
        v[0, 0] = 1.0
        ring = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [-2.0, 0.0], [0.0, -2.0]])
        # each pair moves half the activity from one cell of the ring to the next, 2 sqrt(2) m apart
        shift = why.footprint_parts(net, v, ring, 1e-4, "ccw")
        self.assertAlmostEqual(shift[0], 2 * np.sqrt(2), places=12)
        self.assertTrue(np.isnan(shift[1]))                                   # nothing predicted
        self.assertAlmostEqual(why.footprint_parts(net, v, ring, 1e-4, "as_coded")[0], 2 * np.sqrt(2), places=12)
        # cell 3 moved to (-6, 0): the four pairs from north (2) to south (6) gain or lose it, each moving
        # half the activity between (-6, 0) and (0, 2) or (0, -2), 2 sqrt(10) m; the other three as before
        far = ring.copy()
        far[3] = [-6.0, 0.0]
        d = np.array([np.hypot(2, 2), np.hypot(2, 2), np.hypot(6, 2), np.hypot(6, 2), np.hypot(6, 2), np.hypot(6, 2),
                      np.hypot(2, 2)])
        self.assertAlmostEqual(why.footprint_parts(net, v, far, 1e-4, "ccw")[0], d.mean(), places=12)

    def test_the_footprint_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(medium, large):
            return {k: dict(zip(("shift", "slope"), x)) for k, x in (("medium", medium), ("large", large))}
        # the large shift longer and slope steeper at two of three; its shift ratio (2, 1.5) above its slope
        # ratio (1.2, 1.1) at two
        parts = [reading((1.0, 0.05), (2.0, 0.06)), reading((1.0, 0.1), (1.5, 0.11)), reading((2.0, 0.1), (1.0, 0.05))]
        self.assertEqual(fr.footprint_verdict(parts), [True, True, True])
        parts[1]["large"].update(shift=0.5, slope=0.09)                           # each now at one of three
        self.assertEqual(fr.footprint_verdict(parts), [False, False, False])
        self.assertEqual(fr.footprint_verdict([]), [None] * 3)

    def test_the_arrival_only_replay_by_hand(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        # two cells: the goal's cell 0 drives cell 1 at 0.3; vbar(t + 1) = tanh(max(0, M vbar + vbar))
        a, b = np.zeros((2, 2)), np.zeros((2, 2))
        a[1, 0] = 0.3
        t = np.tanh
        rates = [np.array([1.0, 0.0])]
        for _ in range(3):
            x = rates[-1]
            rates.append(t(np.array([x[0], 0.3 * x[0] + x[1]])))
        self.assertLess(rates[2][1], 0.5)
        self.assertGreaterEqual(rates[3][1], 0.5)         # cell 1 reaches 0.5 at step 3; cell 0 is there at 0
        size = [x.max() for x in rates]
        d = why.arrival_replay(a, b, rates[0], 4, 6.0, "linf", 0.5)
        # cell 0 counts 1 at every step, though its rate falls below 0.5 again; cell 1 from step 3
        np.testing.assert_allclose(d, [sum(np.exp(-k / 6) / size[k] for k in range(4)), np.exp(-3 / 6) / size[3]],
                                   rtol=1e-12)
        l2 = why.arrival_replay(a, b, rates[0], 4, 6.0, "l2", 0.5)
        self.assertAlmostEqual(l2[1], np.exp(-3 / 6) / np.linalg.norm(rates[3]), places=12)
        # the weights: the stored replay's update taken out, the arrival-only one put in
        params = {"replay_steps": 4, "replay_tau": 6.0, "replay_norm": "linf"}
        stored = why.replay_update(why.graph_replay(a, b, rates[0], 4, 6.0, "linf"))
        net = SimpleNamespace(adjacency_a=a, adjacency_b=b, activity={"v": rates[0]}, reward=stored + 0.25)
        np.testing.assert_allclose(why.arrival_weights(net, params), 0.25 + d / d.max(), rtol=1e-12)

    def test_the_replay_norm_weights_swap_the_norm_alone(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        a, b = np.zeros((2, 2)), np.zeros((2, 2))
        a[1, 0] = 0.3
        v = np.array([1.0, 0.0])
        params = {"replay_steps": 4, "replay_tau": 6.0, "replay_norm": "l2"}
        l2, linf = (why.replay_update(why.graph_replay(a, b, v, 4, 6.0, n)) for n in ("l2", "linf"))
        self.assertFalse(np.allclose(l2, linf))                  # the two norms weigh the steps differently
        net = SimpleNamespace(adjacency_a=a, adjacency_b=b, activity={"v": v}, reward=l2 + 0.25)
        np.testing.assert_allclose(why.norm_weights(net, params, "linf"), 0.25 + linf, rtol=1e-12)
        np.testing.assert_allclose(why.norm_weights(net, params, "l2"), net.reward, rtol=1e-12)

    def test_the_summed_links_by_hand(self):
        from msnav import fidelity_why as why
        # b = 0 and a >= 0, so M = max over the basis of cos * a = a (the basis has heading 0, cos 1)
        a, b = np.zeros((3, 3)), np.zeros((3, 3))
        a[1, 0], a[1, 2], a[2, 0] = 0.3, 0.5, 0.2          # cell 0 receives nothing; cells 1 and 2 sum 0.8, 0.2
        self.assertAlmostEqual(why.summed_links(a, b), 0.5, places=12)
        # a link along heading pi/2 alone (b) counts at its full strength, through the basis's sin 1
        b[0, 1] = 0.9                                         # cell 0 now receives 0.9: median of 0.9, 0.8, 0.2
        self.assertAlmostEqual(why.summed_links(a, b), 0.8, places=12)
        self.assertTrue(np.isnan(why.summed_links(np.zeros((3, 3)), np.zeros((3, 3)))))

    def test_the_gain_weights_replay_through_scaled_links(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        # the two-cell replay: cell 0 drives cell 1 at 0.3; at gain 2 it drives it at 0.6, by hand
        a, b = np.zeros((2, 2)), np.zeros((2, 2))
        a[1, 0] = 0.3
        v = np.array([1.0, 0.0])
        rates = [v]
        for _ in range(3):
            x = rates[-1]
            rates.append(np.tanh(np.array([x[0], 0.6 * x[0] + x[1]])))
        d = sum(np.exp(-k / 6.0) * x / np.linalg.norm(x) for k, x in enumerate(rates))
        params = {"replay_steps": 4, "replay_tau": 6.0, "replay_norm": "l2"}
        stored = why.replay_update(why.graph_replay(a, b, v, 4, 6.0, "l2"))
        net = SimpleNamespace(adjacency_a=a, adjacency_b=b, activity={"v": v}, reward=stored + 0.25)
        np.testing.assert_allclose(why.gain_weights(net, params, 2.0), 0.25 + d / d.max(), rtol=1e-12)
        np.testing.assert_allclose(why.gain_weights(net, params, 1.0), net.reward, rtol=1e-12)
        self.assertGreater(why.gain_weights(net, params, 2.0)[1], net.reward[1])  # stronger links reach it sooner

    def test_the_link_gain_is_the_other_scales_summed_links_over_its_own(self):
        from types import SimpleNamespace
        from msnav import fidelity_report as fr
        zeros = np.zeros((2, 2))
        medium, large = np.zeros((2, 2)), np.zeros((2, 2))
        medium[1, 0] = 2.0                                    # summed links 2
        large[0, 1], large[1, 0] = 0.4, 0.6                   # median of 0.4, 0.6: 0.5
        scales = {"medium": SimpleNamespace(adjacency_a=medium, adjacency_b=zeros),
                  "large": SimpleNamespace(adjacency_a=large, adjacency_b=zeros)}
        self.assertAlmostEqual(fr._link_gain(scales, "medium"), 0.25, places=12)
        self.assertAlmostEqual(fr._link_gain(scales, "large"), 4.0, places=12)

    def test_the_link_strength_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(medium, large):
            return {k: dict(zip(("stored", "gain"), x)) for k, x in (("medium", medium), ("large", large))}
        # the large on the medium's links no steeper than the medium's stored slope at two of three; the medium
        # on the large's links steeper than its stored at two
        parts = [reading((0.010, 0.020), (0.020, 0.010)), reading((0.010, 0.015), (0.030, 0.009)),
                 reading((0.010, 0.005), (0.020, 0.012))]
        self.assertEqual(fr.link_strength_verdict(parts), [True, True])
        parts[0]["large"]["gain"] = 0.011                     # now at one of three; and the medium's
        parts[1]["medium"]["gain"] = 0.010                    # equal is not steeper
        self.assertEqual(fr.link_strength_verdict(parts), [False, False])
        self.assertEqual(fr.link_strength_verdict([]), [None, None])

    def test_the_norm_lead_verdict_reads_the_leads_and_the_flows(self):
        from msnav import fidelity_report as fr
        # 12 h staying flows: 4 of 10 reach the goal or pass the wall's line, under half; 3 h: 3 of 40 reach the
        # goal, within a tenth; the large leads over at least half the points at two of three 12 h mappings
        totals = {(12, "stay", "linf"): (1, 4, 10), (12, "leave", "linf"): (9, 10, 10),
                  (3, "stay", "linf"): (2, 2, 30), (3, "leave", "linf"): (1, 1, 10),
                  (3, "stay", "stored"): (30, 30, 30)}
        self.assertEqual(fr.norm_lead_verdict(totals, [0.6, 0.5, 0.2]), [True, True, True])
        totals[(12, "stay", "linf")] = (1, 5, 10)             # half now leave: not fewer than half
        totals[(3, "leave", "linf")] = (2, 2, 10)             # 4 of 40 is still a tenth at most
        self.assertEqual(fr.norm_lead_verdict(totals, [0.6, 0.49, 0.2]), [False, False, True])
        totals[(3, "leave", "linf")] = (3, 3, 10)             # 5 of 40: more than a tenth
        self.assertEqual(fr.norm_lead_verdict(totals, [0.6, 0.5, 0.2])[2], False)
        self.assertEqual(fr.norm_lead_verdict({}, []), [None, None, None])

    def test_the_norm_trials_verdict_counts_the_staying_and_the_short_mappings(self):
        from msnav import fidelity_report as fr
        # (hours, group, steps with the code's norm, with the paper's, timed out with each)
        found = [(12, "stay", 12000, 900, True, False), (12, "stay", 1100, 1000, False, False),
                 (12, "stay", 600, 800, False, False), (12, "leave", 300, 9000, False, False),
                 (3, "stay", 12000, 12000, True, True), (3, "stay", 900, 700, False, False)]
        # the staying 12 h mappings: fewer at two of three; the 3 h: fewer at one of two (equal steps are not fewer)
        self.assertEqual(fr.norm_trials_verdict(found), [True, True])
        found[1] = (12, "stay", 1100, 1100, False, False)     # now one of three; the leaving one does not count
        found[4] = (3, "stay", 12000, 5000, True, False)      # now both of the 3 h mappings
        self.assertEqual(fr.norm_trials_verdict(found), [False, False])
        self.assertEqual(fr.norm_trials_verdict([]), [None, None])

    def test_the_norm_worlds_verdict_compares_the_seeds_both_have(self):
        from msnav import fidelity_report as fr

        def claims(multi, held):
            return {"env4_occluded_goal": {"means": {"multiscale": multi, "large": 500.0}, "passes_ratio": held},
                    "env1_open": {"means": {"multiscale": 1.0}, "passes_ratio": False}}
        paper = {1: claims(800.0, True), 2: claims(3000.0, False), 3: claims(900.0, False), 4: claims(1.0, True)}
        code = {1: claims(2000.0, False), 2: claims(2500.0, False), 3: claims(1000.0, False)}
        # seed 4 has no code's row and is left out: lower at 1 and 3 of three; the ratio at one against none
        self.assertEqual(fr.norm_worlds_verdict(paper, code), ((2, 3), (1, 0), True, True))
        code[3] = claims(850.0, True)                         # now lower at one of three, held at one against one
        self.assertEqual(fr.norm_worlds_verdict(paper, code), ((1, 3), (1, 1), False, False))
        self.assertEqual(fr.norm_worlds_verdict(paper, {}), ((0, 0), (0, 0), None, None))

    def test_the_norm_worlds_more_verdict_counts_env4_and_every_world(self):
        from msnav import fidelity_report as fr

        def claims(env4, env1=(True, True)):
            return {"env4_occluded_goal": {"passes_ratio": env4[0], "passes_sd": env4[1]},
                    "env1_open": {"passes_ratio": env1[0], "passes_sd": env1[1]}}
        paper = {4: claims((True, True)), 5: claims((True, False)), 6: claims((False, True)),
                 7: claims((True, True), (False, True)), 10: claims((True, True))}
        code = {4: claims((False, True)), 5: claims((True, True)), 6: claims((False, True)),
                7: claims((False, False))}
        # seed 10 has no code's row: Env 4's ratio at 3 against 1; every world at once at seed 4 alone, against
        # seed 5 alone: not more, nor half of four
        self.assertEqual(fr.norm_worlds_more_verdict(paper, code), ((3, 1), (1, 1), 4, True, False))
        paper[5] = claims((True, True))                       # every world now at 4 and 5, against 5: more, half
        self.assertEqual(fr.norm_worlds_more_verdict(paper, code), ((3, 1), (2, 1), 4, True, True))
        code[6] = code[7] = claims((True, True))              # Env 4 at 3 against 3: not more
        self.assertEqual(fr.norm_worlds_more_verdict(paper, code)[3], False)
        self.assertEqual(fr.norm_worlds_more_verdict(paper, {}), ((0, 0), (0, 0), 0, None, None))

    def test_the_norm_screen_verdict_counts_lowest_and_slower(self):
        from msnav import fidelity_report as fr

        def claims(multi, lowest):
            return {"means": {"multiscale": multi, "small": 5000.0}, "passes_lowest": lowest}
        paper = {1: claims(900.0, True), 2: claims(1500.0, True), 3: claims(700.0, False), 4: claims(1.0, False)}
        code = {1: claims(800.0, True), 2: claims(1600.0, True), 3: claims(600.0, True)}
        # seed 4 has no code's row: lowest at two of three with the paper's norm; slower at 1 and 3
        self.assertEqual(fr.norm_screen_verdict(paper, code), (2, 2, 3, True, True))
        paper[2] = claims(1600.0, False)                      # equal is not slower; lowest at one of three
        paper[3] = claims(500.0, False)
        self.assertEqual(fr.norm_screen_verdict(paper, code), (1, 1, 3, False, False))
        self.assertEqual(fr.norm_screen_verdict(paper, {}), (0, 0, 0, None, None))

    def test_the_norm_policy_verdict_counts_lowest_and_all_four(self):
        from msnav import fidelity_report as fr

        def claims(lowest, anova=True, tukey=True, order=True):
            return {"passes_lowest": lowest, "passes_anova": anova, "passes_tukey": tukey, "passes_order": order}
        paper = {1: claims(True), 2: claims(True, order=False), 3: claims(True), 4: claims(False)}
        code = {1: claims(True, tukey=False), 2: claims(True), 3: claims(True, order=False)}
        # seed 4 has no code's row: lowest at three of three; all four at 1 and 3 (paper) against 2 (code)
        self.assertEqual(fr.norm_policy_verdict(paper, code), (3, (2, 1), 3, True, False))
        paper[1] = claims(False)                             # lowest fails, and so all four: 1 against 1
        self.assertEqual(fr.norm_policy_verdict(paper, code), (2, (1, 1), 3, False, True))
        self.assertEqual(fr.norm_policy_verdict(paper, {}), (0, (0, 0), 0, None, None))

    def test_the_norm_policy_more_verdict_counts_lowest_with_tukey_and_the_medium_scale(self):
        from msnav import fidelity_report as fr

        def claims(medium, lowest=True, tukey=True):
            return {"means": {"medium": medium}, "passes_lowest": lowest, "passes_tukey": tukey}
        paper = {4: claims(4000.0), 5: claims(5000.0, tukey=False), 6: claims(6000.0), 7: claims(1.0)}
        code = {4: claims(4500.0), 5: claims(5000.0), 6: claims(6100.0, lowest=False)}
        # seed 7 has no code's row; lowest with Tukey at 4, 6 (paper) and 4, 5 (code); medium lower at 4, 6
        self.assertEqual(fr.norm_policy_more_verdict(paper, code), ((2, 2), 2, 3, False, False))
        paper[5], code[6] = claims(4999.0), claims(6100.0)
        self.assertEqual(fr.norm_policy_more_verdict(paper, code), ((3, 3), 3, 3, True, True))
        self.assertEqual(fr.norm_policy_more_verdict(paper, {}), ((0, 0), 0, 0, None, None))

    def test_the_norm_policy_again_verdict_counts_separation_and_the_medium_map_led_share(self):
        from msnav import fidelity_report as fr

        def claims(lowest=True, tukey=True):
            return {"means": {"medium": 1.0}, "passes_lowest": lowest, "passes_tukey": tukey}
        paper, code = {7: claims(), 8: claims(tukey=False), 9: claims()}, {7: claims(), 8: claims()}
        led = {7: (0.2, 0.01), 8: (0.1, 0.1)}                # seed 9 has no code's row; at 8 the shares are equal
        self.assertEqual(fr.norm_policy_again_verdict(paper, code, led), ((1, 2), 1, 2, False, False))
        paper[8], led[8] = claims(), (0.3, 0.0)
        self.assertEqual(fr.norm_policy_again_verdict(paper, code, led), ((2, 2), 2, 2, True, True))
        self.assertEqual(fr.norm_policy_again_verdict(paper, code, {}), ((0, 0), 0, 0, None, None))

    def test_the_norm_ranking_counts_only_the_seeds_named(self):
        from msnav import fidelity_report as fr

        def e1(ratio, sd):
            return {"env1_open": {"passes_ratio": ratio, "passes_sd": sd}}

        def e2(*passes):
            return {f"passes_{n}": p for n, p in zip(("lowest", "anova", "tukey", "order"), passes)}
        per_kind = {"path_efficiency": {"a": {1: e1(True, True), 2: e1(True, False), 3: e1(False, False)},
                                        "b": {1: e1(True, True), 2: e1(True, True), 3: e1(True, True)}},
                    "policy_learning": {"a": {1: e2(True, True, True, True), 2: e2(True, True, True, False)},
                                        "b": {1: e2(True, False, True, False), 2: e2(True, True, False, False)}}}
        # at seeds 1-2 (seed 3 has no Experiment 2 row and is not named): a holds the ratio, lowest, ANOVA and
        # Tukey at both, 3 + 7 passes; b holds the ratio, the SD and lowest at both, 4 + 4 passes
        self.assertEqual(fr.norm_ranking(per_kind, [1, 2]), {"a": (4, 10, 6), "b": (3, 8, 6)})
        self.assertEqual(fr._first_by_rule(fr.norm_ranking(per_kind, [1, 2])), "a")
        # at seed 1 alone both hold everything they pass: a 6 of 6, b 4 of 6
        self.assertEqual(fr.norm_ranking(per_kind, [1]), {"a": (6, 6, 6), "b": (4, 4, 6)})

    def test_the_map_led_episodes_by_hand(self):
        import pandas as pd
        from msnav import fidelity_why as why
        # one variant, seed 1: medium's scored first attempts explore 10 of 100, 60 of 100 and 49 of 100 steps
        # (two led, steps 100 and 100), one unscored episode and one replaced attempt that do not count; small has
        # no led episode
        rows = [("v", 1, "medium", 6, 0, 100, 10), ("v", 1, "medium", 7, 0, 100, 60), ("v", 1, "medium", 8, 0, 100, 49),
                ("v", 1, "medium", 5, 0, 100, 0), ("v", 1, "medium", 8, 1, 300, 0), ("v", 1, "small", 6, 0, 400, 300)]
        trials = pd.DataFrame(rows, columns=["variant", "root_seed", "strategy", "index", "attempt", "steps",
                                             "exploring_steps"])
        got = why.map_led(trials, 6, 0.5)
        self.assertEqual(got[("v", 1, "medium")], (2 / 3, 100.0))
        self.assertEqual(got[("v", 1, "small")][0], 0.0)
        self.assertTrue(np.isnan(got[("v", 1, "small")][1]))
        # below a tenth the 10-of-100 episode is not led (strictly less); below 0.11 it alone is
        self.assertEqual(why.map_led(trials, 6, 0.1)[("v", 1, "medium")][0], 0.0)
        self.assertEqual(why.map_led(trials, 6, 0.11)[("v", 1, "medium")], (1 / 3, 100.0))

    def test_the_decision_kinds_by_hand(self):
        import pandas as pd
        from msnav import fidelity_why as why
        # a drive; no valid scale, none cooled (below); no valid scale with scale 1 cooled (locked); a loop; a
        # file of an older build whose cooled column is <NA> reads as none cooled
        d = pd.DataFrame({"outcome": ["drive", "no valid scale", "no valid scale", "loop", "no valid scale"],
                          "cooled_scale": pd.array([-1, -1, 1, -1, pd.NA], dtype="Int64")})
        self.assertEqual(list(why.decision_kinds_of(d)), ["drive", "below", "locked", "loop", "below"])

    def test_the_decision_kinds_of_a_file_by_hand(self):
        import pandas as pd
        from msnav import fidelity_why as why

        class Res:
            # medium alone: its scored episode 6 opens below (largest Q 0.05) then drives and is locked out; episode
            # 7 opens with a drive (largest Q 0.4); episode 5 is not scored, a replacement and a two-scale agent not
            # counted
            trials = pd.DataFrame([("v", 1, "medium", 6, 0, False), ("v", 1, "medium", 7, 0, False),
                                   ("v", 1, "medium", 5, 0, False), ("v", 1, "medium", 7, 1, False),
                                   ("v", 1, "pair", 6, 0, False)],
                                  columns=["variant", "root_seed", "strategy", "index", "attempt", "failed"])

            def strategy_scales(self, variant, strategy):
                return ["medium"] if strategy == "medium" else ["medium", "large"]

            def decisions(self, idx):
                rows = {0: [("no valid scale", -1, 0.05), ("drive", -1, 0.3), ("no valid scale", 1, 0.2)],
                        1: [("drive", -1, 0.4)]}.get(idx, [("loop", -1, 0.0)])
                d = pd.DataFrame(rows, columns=["outcome", "cooled_scale", "q_medium_3"])
                d["cooled_scale"] = d.cooled_scale.astype("Int64")
                for k in range(8):
                    d[f"q_medium_{k}"] = d.q_medium_3 if k == 3 else 0.0
                return d
        got = why.decision_kinds(Res(), 6)
        self.assertEqual(list(got), [("v", 1, "medium")])
        g = got[("v", 1, "medium")]
        self.assertEqual(g["episodes"], 2)
        self.assertEqual(g["opening"], {"drive": 1, "below": 1, "locked": 0, "loop": 0})
        self.assertEqual(g["opening_q"], [0.05, 0.4])
        self.assertEqual(g["kinds"], {"drive": 2, "below": 1, "locked": 1, "loop": 0})

    def test_the_norm_decisions_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr

        def got(episodes, opens_below, opens_drive, below, locked, drive):
            return {"episodes": episodes, "opening": {"below": opens_below, "drive": opens_drive},
                    "kinds": {"drive": drive, "below": below, "locked": locked, "loop": 0}}
        found = {("c", 4, "medium"): got(10, 6, 4, 30, 60, 10), ("p", 4, "medium"): got(10, 2, 8, 5, 20, 75),
                 ("c", 4, "large"): got(10, 0, 6, 0, 0, 1), ("p", 4, "large"): got(10, 0, 9, 0, 0, 1),
                 ("c", 5, "medium"): got(10, 1, 9, 10, 80, 10), ("p", 5, "medium"): got(10, 1, 9, 10, 10, 80),
                 ("c", 5, "large"): got(10, 0, 5, 0, 0, 1), ("p", 5, "large"): got(10, 0, 9, 0, 0, 1),
                 ("c", 6, "medium"): got(10, 9, 1, 1, 1, 1)}  # seed 6 lacks the paper's norm
        # seed 4: opens below 0.6 > 0.2; below of those not locked 30/40 > 5/80; large drives 6 and 9 of 10
        # seed 5: opens below 0.1 = 0.1; 10/20 > 10/90; large drives 5 of 10 with the code's norm: not most
        self.assertEqual(fr.norm_decisions_verdict(found, "p", "c"), ([4, 5], 1, 2, 1, False, True, False))
        found[("c", 5, "medium")]["opening"]["below"], found[("c", 5, "large")]["opening"]["drive"] = 2, 6
        self.assertEqual(fr.norm_decisions_verdict(found, "p", "c"), ([4, 5], 2, 2, 2, True, True, True))
        self.assertEqual(fr.norm_decisions_verdict({}, "p", "c"), ([], 0, 0, 0, None, None, None))

    def test_where_the_drives_point_before_the_first_loop_by_hand(self):
        import pandas as pd
        from msnav import fidelity_why as why

        class World:
            goal = np.array([10.0, 0.0, 0.5])

        class Res:
            # one lone-scale episode at the origin, the goal due east: drives heading west (180 deg off), north
            # (90 off) and east (0 off), then a loop trip, then a drive after it that does not count; a two-scale
            # episode not counted
            trials = pd.DataFrame([("v", 1, "medium", 6, 0, False, "w"), ("v", 1, "pair", 6, 0, False, "w")],
                                  columns=["variant", "root_seed", "strategy", "index", "attempt", "failed", "world"])
            world_data = {"w": World()}

            def strategy_scales(self, variant, strategy):
                return ["medium"] if strategy == "medium" else ["medium", "large"]

            def decisions(self, idx):
                d = pd.DataFrame({"step": [11, 21, 31, 41, 51], "outcome": ["drive", "drive", "drive", "loop", "drive"],
                                  "heading": [np.pi, np.pi / 2, 0.0, np.nan, np.pi]})
                d["cooled_scale"] = pd.array([-1] * 5, dtype="Int64")
                return d

            def trajectory_arrays(self, idx):
                return (np.zeros((60, 3)), np.zeros(60, int)), None
        got = why.loop_approach(Res(), 6)
        self.assertEqual(list(got), [("v", 1, "medium")])
        g = got[("v", 1, "medium")]
        self.assertEqual((g["episodes"], g["looped"]), (1, 1))
        np.testing.assert_allclose(g["first_off"], [180.0])
        np.testing.assert_allclose(g["after_off"], [90.0, 0.0], atol=1e-9)
        np.testing.assert_allclose(g["turns"], [90.0, 90.0])

    def test_the_away_test_splits_the_drives_by_hand(self):
        import pandas as pd

        class World:
            goal = np.array([10.0, 0.0, 0.5])

        # one lone-scale episode, the goal at (10, 0). Decisions (step: kind at place):
        # 11 drive (0, 0), the first, not counted; 21 drive north at (0, 2): earlier places (0, 0), away 90 deg,
        # the goal -11 deg, 101 apart: counted, nearer away; 26 no valid scale at (0, 4), a place but no drive;
        # 31 drive at (3, 0): centroid (0, 2), away -34 deg, the goal 0: 34 apart, not counted; 41 drive at
        # (0.75, 1.8): 0.3 m from the centroid (0.75, 1.5), not counted; 51 drive east at (-3, 1.56): centroid
        # (0.75, 1.56), away 180 deg, the goal -7: counted, nearer the goal; 61 loop; 71 drive after it, not counted
        places = {21: (0, 2), 26: (0, 4), 31: (3, 0), 41: (0.75, 1.8), 51: (-3, 1.56), 71: (5, 5)}

        class Res:
            trials = pd.DataFrame([("v", 1, "medium", 6, 0, False, "w"), ("v", 1, "medium", 5, 0, False, "w")],
                                  columns=["variant", "root_seed", "strategy", "index", "attempt", "failed", "world"])
            world_data = {"w": World()}

            def strategy_scales(self, variant, strategy):
                return ["medium"]

            def decisions(self, idx):
                d = pd.DataFrame({"step": [11, 21, 26, 31, 41, 51, 61, 71],
                                  "outcome": ["drive", "drive", "no valid scale", "drive", "drive", "drive", "loop",
                                              "drive"],
                                  "heading": [0.0, np.pi / 2, np.nan, 0.0, np.pi, 0.0, np.nan, np.pi]})
                d["cooled_scale"] = pd.array([-1] * 8, dtype="Int64")
                return d

            def trajectory_arrays(self, idx):
                traj = np.zeros((80, 3))
                for step, xy in places.items():
                    traj[step - 1, :2] = xy
                return (traj, np.zeros(80, int)), None
        self.assertEqual(trial_reading(0, Res()), (2, 1))
        # episode 5 is before the scored ones: only episode 6 counts
        self.assertEqual(file_reading(0, Res(), 6), {("v", 1, "medium"): (2, 1)})
        places[51] = (-3, 5.0)  # now 0.75, 1.56 -> -3, 5: away 137 deg, the goal -14 deg; heading east nearer the goal
        self.assertEqual(trial_reading(0, Res()), (2, 1))
        # step 21 0.3 m from the one earlier place: not counted; with it there step 41's centroid is (0.75, 1.08),
        # 0.7 m off: away 90 deg, the goal -11, its heading west 90 and 169 off them: counted, nearer away
        places[21] = (0, 0.3)
        self.assertEqual(trial_reading(0, Res()), (2, 1))
        places[41] = (0.75, 1.3)  # 0.2 m from its centroid now: step 51 alone, nearer the goal
        self.assertEqual(trial_reading(0, Res()), (1, 0))

    def test_the_side_test_by_hand(self):
        import pandas as pd
        from msnav import fidelity_why as why

        class World:
            goal = np.array([0.0, 10.0, 0.5])

        # the goal at (0, 10). 11 drive at (0, 0), the first; 21 drive at (2, 0) heading west: away 0 deg (east),
        # back 180, the goal 101 deg off away and 79 off back: to the side; west is nearest back. 31 drive at
        # (-1, 0) heading north: centroid (1, 0), away 180, back 0, the goal 96 off away, 84 off back: to the side,
        # nearest the goal. 41 drive at (0, 8) heading south: centroid (1/3, 0), away 92 deg, the goal 90: 2 deg
        # from away, not to the side but ahead, and south turns back (178 deg off away)
        places = {21: (2, 0), 31: (-1, 0), 41: (0, 8)}
        headings = [0.0, np.pi, np.pi / 2, -np.pi / 2]

        class Res:
            trials = pd.DataFrame([("v", 1, "medium", 6, 0, False, "w")],
                                  columns=["variant", "root_seed", "strategy", "index", "attempt", "failed", "world"])
            world_data = {"w": World()}

            def strategy_scales(self, variant, strategy):
                return ["medium"]

            def decisions(self, idx):
                d = pd.DataFrame({"step": [11, 21, 31, 41], "outcome": ["drive"] * 4, "heading": headings})
                d["cooled_scale"] = pd.array([-1] * 4, dtype="Int64")
                return d

            def trajectory_arrays(self, idx):
                traj = np.zeros((50, 3))
                for step, xy in places.items():
                    traj[step - 1, :2] = xy
                return (traj, np.zeros(50, int)), None
        # counted: 21 (nearest back) and 31 (nearest the goal), in SIDE_BEARINGS' order away, back, goal
        self.assertEqual(trial_reading(1, Res()), (2, 0, 1, 1))
        self.assertEqual(file_reading(1, Res(), 6), {("v", 1, "medium"): (2, 0, 1, 1)})
        self.assertEqual(why.away_readings(Res(), 7), {})
        # the goal ahead at 41 alone, which turns back; heading north there it goes on
        self.assertEqual(trial_reading(2, Res()), (1, 1))
        headings[3] = np.pi / 2
        self.assertEqual(file_reading(2, Res(), 6), {("v", 1, "medium"): (1, 0)})
        self.assertEqual(trial_reading(1, Res()), (2, 0, 1, 1))
        # the map-back test at 41, going on (north): the map read 2 m behind near (0.1, 6) and ahead near (-0.1, 10)
        from types import SimpleNamespace
        ms = SimpleNamespace(x=np.arange(-10.0, 10.5, 0.5), y=np.arange(-10.0, 10.5, 0.5))
        rising = np.repeat(ms.y[:, None], ms.x.size, axis=1)  # the map's value is y: higher ahead
        self.assertEqual(why.map_back_of(Res(), 0, Res.trials.iloc[0], ms, rising), ((0, 0), (1, 0)))
        self.assertEqual(why.map_back_of(Res(), 0, Res.trials.iloc[0], ms, -rising), ((0, 0), (1, 1)))
        headings[3] = -np.pi / 2  # turning back, the map higher behind
        self.assertEqual(why.map_back_of(Res(), 0, Res.trials.iloc[0], ms, -rising), ((1, 1), (0, 0)))
        closed = -rising.copy()
        closed[ms.y == 10.0, :] = np.nan  # the point ahead in an obstacle: not read
        self.assertEqual(why.map_back_of(Res(), 0, Res.trials.iloc[0], ms, closed), ((0, 0), (0, 0)))

    def test_the_map_back_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr
        readings = {("c", 4): ((10, 6), (10, 3)), ("c", 5): ((10, 5), (10, 4)), ("c", 6): ((0, 0), (5, 1))}
        # seed 4: 0.6 behind (more than half), above 0.3; seed 5: 0.5 (not more), above 0.4; seed 6: no drive turning
        # back read (no share)
        self.assertEqual(fr.map_back_verdict(readings, "c", [4, 5, 6]), (1, 2, False, False))
        self.assertEqual(fr.map_back_verdict(readings, "c", [4]), (1, 1, True, True))
        self.assertEqual(fr.map_back_verdict(readings, "c", []), (0, 0, None, None))

    def test_the_ahead_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr
        code, code_x4, paper, paper_quarter = (c[1] for c in fr._away_conditions()[:4])
        split = {(code, 4): (10, 6), (code_x4, 4): (10, 4), (paper, 4): (10, 5), (paper_quarter, 4): (10, 5),
                 (code, 5): (10, 5), (code_x4, 5): (20, 8), (paper, 5): (10, 2), (paper_quarter, 5): (8, 6)}
        # seed 4: the code's norm 0.4 < 0.6, the paper's 0.5 = 0.5 (not lower); turning back in more than half 0.6
        # with the code's at 0.1, 0.5 with the paper's at 0.025 (not more). Seed 5: 0.4 < 0.5, 0.2 < 0.75; 0.5 (not
        # more) and 0.75
        self.assertEqual(fr.ahead_verdict(split, [4, 5]), ([2, 1], [1, 1], False, False))
        self.assertEqual(fr.ahead_verdict(split, []), ([0, 0], [0, 0], None, None))
        split[(paper, 4)], split[(paper_quarter, 4)], split[(code, 5)] = (10, 4), (10, 6), (10, 6)
        self.assertEqual(fr.ahead_verdict(split, [4, 5]), ([2, 2], [2, 2], True, True))

    def test_the_side_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr
        code, code_x4, paper, paper_quarter = (c[1] for c in fr._away_conditions()[:4])
        split = {(code, 4): (10, 1, 6, 3), (paper_quarter, 4): (10, 1, 4, 5), (code_x4, 4): (12, 2, 6, 4),
                 (paper, 4): (12, 2, 7, 3),
                 (code, 5): (10, 1, 5, 4), (paper_quarter, 5): (10, 1, 5, 4), (code_x4, 5): (8, 2, 3, 3),
                 (paper, 5): (8, 1, 4, 3)}
        # seed 4: back above the goal with the code's norm at 0.1 (6 > 3), not with the paper's at 0.025 (4 < 5);
        # nearest the goal 4 of 12 (above a quarter) and 3 of 12 (a quarter, not above). Seed 5: both back above;
        # 3 of 8 and 3 of 8, both above a quarter
        self.assertEqual(fr.side_verdict(split, [4, 5]), ([2, 1], [2, 1], False, False))
        self.assertEqual(fr.side_verdict(split, [5]), ([1, 1], [1, 1], True, True))
        self.assertEqual(fr.side_verdict(split, []), ([0, 0], [0, 0], None, None))

    def test_the_away_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr
        code, code_x4, paper, paper_quarter = (c[1] for c in fr._away_conditions()[:4])
        split = {(code, 4): (10, 3), (code_x4, 4): (10, 6), (paper, 4): (20, 11), (paper_quarter, 4): (5, 1),
                 (code, 5): (10, 6), (code_x4, 5): (10, 5), (paper, 5): (0, 0), (paper_quarter, 5): (4, 1)}
        # seed 4: 0.6 and 0.55 above a half, each above its other (0.3, 0.2); seed 5: the code's norm at 0.4 at a half
        # (not above) and below its 0.6 at 0.1, the paper's norm with no drive counted (no share: neither above a
        # half nor above 0.25)
        self.assertEqual(fr.away_verdict(split, [4, 5]), ([1, 1], [1, 1], False, False))
        self.assertEqual(fr.away_verdict(split, [4]), ([1, 1], [1, 1], True, True))
        self.assertEqual(fr.away_verdict(split, []), ([0, 0], [0, 0], None, None))

    def test_the_norm_approach_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr

        def got(first_off, after_off, turns):
            return {"first_off": first_off, "after_off": after_off, "turns": turns}
        approach = {("p", 7, "medium"): got([170, 175, 20], [20, 30], [80, 100]),
                    ("c", 7, "medium"): got([170, 100, 95], [60, 70], [140, 150]),
                    ("p", 8, "medium"): got([170, 10, 20], [65], [150]),
                    ("c", 8, "medium"): got([170, 175, 95], [60], [140])}
        # seed 7: nearer (25 < 65), calmer (90 < 145), first away in 2 of 3 and 3 of 3; seed 8: none of it (the
        # paper's norm's first drive away in 1 of 3)
        self.assertEqual(fr.norm_approach_verdict(approach, "p", "c", [7, 8]), (1, 1, 1, False, False, False))
        self.assertEqual(fr.norm_approach_verdict(approach, "p", "c", [7]), (1, 1, 1, True, True, True))
        self.assertEqual(fr.norm_approach_verdict(approach, "p", "c", []), (0, 0, 0, None, None, None))

    def test_the_td_normalised_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr

        def got(episodes, looped, after_off):
            return {"episodes": episodes, "looped": looped, "after_off": after_off}
        approach = {("p", 4, "medium"): got(100, 95, [40, 60, 70]),   # 95% trip (at the bar), median 60 deg
                    ("p", 5, "medium"): got(100, 94, [20, 30, 80]),   # 94% trip, median 30 deg: neither
                    ("p", 6, "medium"): got(40, 40, [49, 50, 51]),    # all trip, median 50 deg (at the bar)
                    ("c", 5, "medium"): got(100, 100, [90])}          # the code's norm's rows count for nothing
        self.assertEqual(fr.norm_td_normalized_verdict(approach, "p", [4, 5, 6]), (2, 2, False, False))
        self.assertEqual(fr.norm_td_normalized_verdict(approach, "p", [4, 6]), (2, 2, True, True))
        self.assertEqual(fr.norm_td_normalized_verdict(approach, "p", []), (0, 0, None, None))

    def test_the_td_normalised_again_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr

        def got(episodes, looped, turns):
            return {"episodes": episodes, "looped": looped, "turns": turns}
        approach = {("p", 7, "medium"): got(100, 90, [120, 130, 140]),  # turns 130 (at the bar), 90% trip (at it)
                    ("p", 8, "medium"): got(100, 95, [90, 129, 160]),   # turns 129: under; 95% trip
                    ("c", 8, "medium"): got(100, 10, [170])}            # the code's norm's rows count for nothing
        self.assertEqual(fr.norm_td_normalized_again_verdict(approach, "p", [7, 8]), (1, 2, False, True))
        self.assertEqual(fr.norm_td_normalized_again_verdict(approach, "p", [7]), (1, 1, True, True))
        self.assertEqual(fr.norm_td_normalized_again_verdict(approach, "p", []), (0, 0, None, None))

    def test_the_td_rates_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr

        def got(episodes, looped, turns):
            return {"episodes": episodes, "looped": looped, "turns": turns}
        probe = {("c4", 4, "medium"): got(100, 90, [100, 120, 170]),   # turns 120 < 130; 90% < 97%
                 ("p4", 4, "medium"): got(100, 80, [130, 130, 20]),    # turns 130 (at the bar)
                 ("c4", 5, "medium"): got(50, 49, [129.9]),            # turns under the bar; 98% = 98%: not fewer
                 ("p4", 5, "medium"): got(100, 80, [90, 100])}         # turns 95: under
        with_td = {("c", 4, "medium"): got(100, 97, [140]), ("c", 5, "medium"): got(100, 98, [140])}
        self.assertEqual(fr.norm_td_rates_verdict(probe, with_td, "p4", "c4", "p", "c", [4, 5]),
                         (2, 1, 1, True, False, False))
        self.assertEqual(fr.norm_td_rates_verdict(probe, with_td, "p4", "c4", "p", "c", [4]),
                         (1, 1, 1, True, True, True))
        self.assertEqual(fr.norm_td_rates_verdict(probe, with_td, "p4", "c4", "p", "c", []),
                         (0, 0, 0, None, None, None))

    def test_the_td_normalised_large_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr
        from msnav.stages import NORM_TD_NORMALIZED
        (code_normed, paper_normed), (code, paper) = (v["name"] for v in NORM_TD_NORMALIZED), fr.WITH_TD[1]

        def got(episodes, looped, turns):
            return {"episodes": episodes, "looped": looped, "turns": turns}
        with_td = {(code, 4, "large"): got(100, 96, [130]), (paper, 4, "large"): got(100, 92, [130]),
                   (code, 5, "large"): got(100, 96, [130]), (paper, 5, "large"): got(100, 92, [130])}
        probe = {(code_normed, 4, "large"): got(50, 47, [100, 120]),     # 94% < 96%, turns 110 < 130
                 (paper_normed, 4, "large"): got(100, 91, [129]),        # 91% < 92%, 129 < 130
                 (code_normed, 5, "large"): got(100, 90, [90]),          # fewer and calmer
                 (paper_normed, 5, "large"): got(100, 92, [130, 130])}   # as many (92%), turns as much: neither
        self.assertEqual(fr.norm_td_normalized_large_verdict(probe, with_td, [4, 5]), (1, 1, False, False))
        self.assertEqual(fr.norm_td_normalized_large_verdict(probe, with_td, [4]), (1, 1, True, True))
        self.assertEqual(fr.norm_td_normalized_large_verdict(probe, with_td, []), (0, 0, None, None))

    def test_the_claims_with_td_normalised_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr

        def claims(lowest, tukey, small):
            return {"passes_lowest": lowest, "passes_tukey": tukey, "means": {"small": small}}
        normed = {4: claims(True, True, 6000), 5: claims(True, False, 6000), 6: claims(True, True, 5000)}
        raw = {4: claims(True, True, 5500), 5: claims(True, True, 5500), 6: claims(True, True, 5000), 7: {}}
        code = {4: claims(True, True, 1), 5: claims(True, True, 1), 6: claims(False, True, 1)}
        # seed 4: separated with both norms, small slower; 5: not separated with the paper's norm, slower; 6: the
        # code's norm's multiscale not the lowest, small as fast (not higher); seed 7 only in one: not counted
        self.assertEqual(fr.norm_policy_td_normalized_verdict(normed, raw, code), (3, 1, 2, False, False))
        self.assertEqual(fr.norm_policy_td_normalized_verdict({4: normed[4]}, raw, code), (1, 1, 1, True, True))
        self.assertEqual(fr.norm_policy_td_normalized_verdict({}, raw, code), (0, 0, 0, None, None))

    def test_the_claims_with_td_normalised_again_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr

        def claims(lowest, tukey, medium, large):
            return {"passes_lowest": lowest, "passes_tukey": tukey, "means": {"medium": medium, "large": large}}
        normed = {7: claims(True, True, 6000, 5000), 8: claims(True, True, 5000, 5000), 9: claims(True, True, 2, 1)}
        code = {7: claims(True, False, 1, 1), 8: claims(True, True, 1, 1)}
        # seed 7: large below medium, the code's norm not separated; 8: large as high as medium (not below),
        # separated with both; seed 9 only in one: not counted
        self.assertEqual(fr.norm_policy_td_normalized_again_verdict(normed, code), (2, 1, 1, False, False))
        self.assertEqual(fr.norm_policy_td_normalized_again_verdict({7: normed[7]}, {7: normed[7]}),
                         (1, 1, 1, True, True))
        self.assertEqual(fr.norm_policy_td_normalized_again_verdict({}, code), (0, 0, 0, None, None))

    def test_the_claims_with_td_normalised_in_every_world_verdict_sums_the_time_outs(self):
        from msnav import fidelity_report as fr

        def claims(timed_out, ratio):
            return {"env4_occluded_goal": {"timed_out": {"multiscale": timed_out}, "passes_ratio": ratio}}
        per = {"code": {1: claims(5, False), 2: claims(3, False), 3: claims(9, True)},
               "code_n": {1: claims(2, True), 2: claims(3, False)},
               "paper": {1: claims(1, True), 2: claims(0, True)},
               "paper_n": {1: claims(0, True), 2: claims(1, True), 9: claims(0, True)}}
        pairs = [("code", "code_n"), ("paper", "paper_n")]
        # seeds 1 and 2 alone in every variant: the code's norm 5 + 3 = 8 raw against 2 + 3 = 5 normalised (fewer),
        # the paper's 1 + 0 = 1 against 0 + 1 = 1 (not fewer); Env 4's ratio normalised at 1 and 2 seeds of 2, and 2
        # is more than half
        self.assertEqual(fr.norm_worlds_td_normalized_verdict(per, pairs, [1, 2, 3, 9]),
                         ([1, 2], [(8, 5), (1, 1)], [1, 2], False, False))
        # only the seeds asked: seed 1 alone, the code's 5 against 2, the paper's 1 against 0, each ratio at 1 of 1
        self.assertEqual(fr.norm_worlds_td_normalized_verdict(per, pairs, [1]),
                         ([1], [(5, 2), (1, 0)], [1, 1], True, False))
        per["paper"][2] = claims(4, True)
        per["paper_n"][2] = claims(1, False)
        # the paper's norm now 1 + 4 = 5 against 0 + 1 = 1, its ratio at 1 of 2: both hold
        self.assertEqual(fr.norm_worlds_td_normalized_verdict(per, pairs, [1, 2]),
                         ([1, 2], [(8, 5), (5, 1)], [1, 1], True, True))
        per["code_n"] = {}
        self.assertEqual(fr.norm_worlds_td_normalized_verdict(per, pairs, [1, 2]),
                         ([], [(0, 0), (0, 0)], [0, 0], None, None))

    def test_the_td_norm_claims_put_the_four_variants_together(self):
        from msnav import fidelity_report as fr
        order, pairs = fr._td_norm_order()
        # the profile as it is first, as the ranking's prediction names it; each norm's raw and normalised paired
        self.assertEqual(order[0], "authors_with_loop_detector_as_coded")
        self.assertEqual(pairs, [(order[0], order[2]), (order[1], order[3])])
        self.assertEqual([n[:len(r)] for r, n in pairs], [r for r, _ in pairs])
        self.assertEqual(fr._at_seeds({"a": {1: "x", 2: "y"}, "b": {3: "z"}}, [2, 3]), {"a": {2: "y"}, "b": {3: "z"}})

    def test_the_td_norm_claims_take_the_raw_experiment_1_rows_only_where_the_check_repeats_them(self):
        from pathlib import Path
        from unittest import mock
        from msnav import fidelity_report as fr
        (code, paper, code_n, paper_n), _ = fr._td_norm_order()
        raw_worlds = {code: {1: "c1", 4: "c4"}, paper: {1: "p1", 4: "p4"}}
        check_rows = {code_n: {4: "check c4"}, paper_n: {4: "check p4"}}

        def claims_of(where, kind, stages):
            if kind == "path_efficiency":
                return {"at_limit": check_rows}
            if stages == fr.NORMED_POLICY_STAGES:
                return {"at_limit": {code_n: {4: "n4"}, paper_n: {4: "m4"}}}
            return {"at_limit": {code: {9: "r9"}}}
        with mock.patch.object(fr, "_raw_norm_worlds", return_value=raw_worlds), \
                mock.patch.object(fr, "_with_loops_rows", return_value={code: {1: "loops"}}), \
                mock.patch.object(fr, "_claims_of", side_effect=claims_of):
            with mock.patch.object(fr, "_td_exp1_check", return_value=(640, 0)):
                got = fr._td_norm_claims(Path("nowhere"))
            # every trial repeated: each normalised variant takes its own norm's raw rows at every seed
            self.assertEqual(got["path_efficiency"][code_n], raw_worlds[code])
            self.assertEqual(got["path_efficiency"][paper_n], raw_worlds[paper])
            self.assertEqual(got["policy_learning"], {code: {1: "loops", 9: "r9"}, code_n: {4: "n4"},
                                                      paper_n: {4: "m4"}})
            for check in ((640, 1), (0, 0), None):
                with mock.patch.object(fr, "_td_exp1_check", return_value=check):
                    got = fr._td_norm_claims(Path("nowhere"))
                # one trial differs, or none compared: the check's own rows alone
                self.assertEqual(got["path_efficiency"][code_n], check_rows[code_n])
                self.assertEqual(got["path_efficiency"][paper_n], check_rows[paper_n])

    def test_a_maps_pointing_at_the_start_side_by_hand(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        ms = SimpleNamespace(x=np.arange(-10.0, 10.5, 0.5), y=np.arange(-10.0, 10.5, 0.5))
        gx, gy = np.meshgrid(ms.x, ms.y)
        world = SimpleNamespace(start=np.array([0.0, 0.0, 0.0]), goal=np.array([10.0, 0.0, 0.5]))
        # rising to the east, the goal's way: every start-side point's best heading is east, within 45 deg of the
        # bearing to the goal from anywhere within 5 m of the start (at most atan(5 / 5) off); 30 over 20 at the start
        share, ratio = why.map_pointing(ms, gx + 20.0, world)
        self.assertEqual(share, 1.0)
        self.assertAlmostEqual(ratio, 1.5)
        # rising to the north: the best heading is north, 90 deg off the bearing at the start and more than 45 off
        # within 5 m of it (the bearing there is at most 45 deg from east, reached only at the start side's edge)
        share, _ = why.map_pointing(ms, gy + 20.0, world)
        self.assertEqual(share, 0.0)
        # an obstacle (NaN) over the start's cell alone: no ratio, and that point is not read; of the other 316
        # within 5 m, the one 1 m west of it reads NaN east, and its best readable heading, north-east, lies 45 deg
        # off the bearing, not within it
        reward = gx + 20.0
        reward[np.hypot(gx, gy) < 0.1] = np.nan
        share, ratio = why.map_pointing(ms, reward, world)
        self.assertAlmostEqual(share, 315 / 316)
        self.assertTrue(np.isnan(ratio))

    def test_the_norm_maps_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr
        # seed 4: shares' medians 0.6 (paper) and 0.7 (code), ratios' 2 (paper) against 5 (code); seed 5: the
        # code's median share 0.5, not above a half, and its ratio 1 below the paper's 3; seed 6 lacks the code's
        readings = {("p", 4): [(0.6, 2.0), (0.9, 1.0), (0.1, 9.0)], ("c", 4): [(0.7, 5.0)],
                    ("p", 5): [(0.8, 3.0)], ("c", 5): [(0.4, 1.0), (0.6, 1.0)], ("p", 6): [(1.0, 1.0)]}
        self.assertEqual(fr.norm_maps_verdict(readings, "p", "c"), ([4, 5], 1, 1, False, False))
        readings[("c", 5)] = [(0.9, 4.0)]
        self.assertEqual(fr.norm_maps_verdict(readings, "p", "c"), ([4, 5], 2, 2, True, True))
        self.assertEqual(fr.norm_maps_verdict({}, "p", "c"), ([], 0, 0, None, None))

    def test_the_weakest_preplay_leads_by_hand(self):
        import pandas as pd
        from msnav import fidelity_why as why

        class Res:
            # one lone-scale episode: a first drive (not counted), then two drives and a loop trip, then a drive after
            # it (not counted). Drive 2: headings 0-3 open, heading 2 predicts least (0.1) and has the largest Q: at
            # the weakest, chance 1/4. Drive 3: all eight open, heading 5 predicts least, heading 0's Q largest: not
            # at it, chance 1/8. Masked heading 6 predicts even less in drive 2, but is closed (Q 0).
            trials = pd.DataFrame([("v", 1, "medium", 6, 0, False)],
                                  columns=["variant", "root_seed", "strategy", "index", "attempt", "failed"])

            def strategy_scales(self, variant, strategy):
                return ["medium"]

            def decisions(self, idx):
                q = [[1.0] * 8, [1, 2, 3, 1, 0, 0, 0, 0], [5, 1, 1, 1, 1, 1, 1, 1], [0.0] * 8, [1.0] * 8]
                p = [[1.0] * 8, [1, 1, 0.1, 1, 1, 1, 0.01, 1], [1, 1, 1, 1, 1, 0.2, 1, 1], [1.0] * 8, [0.1] * 8]
                d = pd.DataFrame({"outcome": ["drive", "drive", "drive", "loop", "drive"],
                                  "cooled_scale": pd.array([-1] * 5, dtype="Int64")})
                for k in range(8):
                    d[f"q_medium_{k}"] = [row[k] for row in q]
                    d[f"predicted_medium_{k}"] = [row[k] for row in p]
                return d
        n, k, chance = why.weakest_leads(Res(), 6)[("v", 1, "medium")]
        self.assertEqual((n, k), (2, 1))
        self.assertAlmostEqual(chance, 1 / 4 + 1 / 8)

    def test_the_norm_weakest_verdict_counts_the_seeds(self):
        from msnav import fidelity_report as fr
        # seed 4: code's 30 of 100 against the paper's 20 of 100, above its chance 12.5; seed 5: code's 10 of 100,
        # not above the paper's 10 of 100 nor its chance 12.5; seed 6 lacks the paper's norm
        found = {("c", 4, "medium"): (100, 30, 12.5), ("p", 4, "medium"): (100, 20, 12.5),
                 ("c", 5, "medium"): (100, 10, 12.5), ("p", 5, "medium"): (100, 10, 12.5),
                 ("c", 6, "medium"): (100, 90, 12.5)}
        self.assertEqual(fr.norm_weakest_verdict(found, "p", "c"), ([4, 5], 1, 1, False, False))
        found[("c", 5, "medium")] = (100, 20, 12.5)
        self.assertEqual(fr.norm_weakest_verdict(found, "p", "c"), ([4, 5], 2, 2, True, True))
        self.assertEqual(fr.norm_weakest_verdict({}, "p", "c"), ([], 0, 0, None, None))

    def test_the_firing_counts_by_hand(self):
        from msnav import fidelity_why as why
        # three cells over a 2 x 2 map whose last cell is closed (NaN for every cell): cell 0 peaks at 0.3,
        # cell 1 at 0.05, cell 2 never fires; the closed cell's would-be rates do not count
        rates = np.array([[[0.1, 0.3], [0.0, np.nan]], [[0.05, 0.0], [0.02, np.nan]], [[0.0, 0.0], [0.0, np.nan]]])
        self.assertEqual(why.firing_counts(rates, 0.1), {"cells": 3, "firing": 2, "strong": 1, "peak": 0.3})
        self.assertEqual(why.firing_counts(rates, 0.01)["strong"], 2)

    def test_the_replay_norm_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(medium, large):
            return {k: dict(zip(("stored", "linf"), x)) for k, x in (("medium", medium), ("large", large))}
        # with the paper's norm the large steeper at two of three; its ratio (1.5, 1.1; 2.5) below the
        # stored ratio (2, 1.2; 2) at two
        parts = [reading((0.010, 0.010), (0.020, 0.015)), reading((0.010, 0.010), (0.012, 0.011)),
                 reading((0.010, 0.004), (0.020, 0.010))]
        self.assertEqual(fr.replay_norm_verdict(parts), [True, True])
        for x in parts[:2]:                     # the large now shallower with either norm, its ratio 0.9 above 0.8
            x["large"].update(stored=0.008, linf=0.009)
        self.assertEqual(fr.replay_norm_verdict(parts), [False, False])
        self.assertEqual(fr.replay_norm_verdict([]), [None, None])

    def test_the_replay_fill_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(medium, large):
            return {k: dict(zip(("stored", "arrival"), x)) for k, x in (("medium", medium), ("large", large))}
        # the large arrival-only slope no steeper at two of three (0.01 and 0.012 against 0.012; 0.04 against
        # 0.03); the medium arrival-only over stored within 1.5x at two (1.2, 0.8; 3)
        parts = [reading((0.010, 0.012), (0.02, 0.010)), reading((0.015, 0.012), (0.02, 0.012)),
                 reading((0.010, 0.030), (0.02, 0.040))]
        self.assertEqual(fr.replay_fill_verdict(parts), [True, True])
        parts[1]["large"]["arrival"], parts[1]["medium"]["arrival"] = 0.05, 0.002     # each now at one of three
        self.assertEqual(fr.replay_fill_verdict(parts), [False, False])
        self.assertEqual(fr.replay_fill_verdict([]), [None, None])

    def test_the_turnover_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(medium, large):
            return {k: dict(zip(("turnover", "gap", "breadth"), x)) for k, x in (("medium", medium), ("large", large))}
        # the large turnover and gap larger and its breadth smaller at two of three; its turnover's ratio
        # larger than its gap's at two of three (2 against 1.5, 1.2 against 1.1)
        parts = [reading((1.0, 0.2, 9.0), (2.0, 0.3, 4.0)), reading((1.0, 0.2, 9.0), (1.2, 0.22, 4.0)),
                 reading((2.0, 0.4, 3.0), (1.0, 0.2, 5.0))]
        self.assertEqual(fr.turnover_verdict(parts), [True, True, True, True])
        self.assertAlmostEqual(fr._large_over_medium(parts[0], "gap"), 1.5)
        parts[1]["large"].update(turnover=0.5, gap=0.18, breadth=10.0)   # each now at one of three
        self.assertEqual(fr.turnover_verdict(parts), [False, False, False, False])
        self.assertEqual(fr.turnover_verdict([]), [None] * 4)

    def test_the_weight_slope_verdict_counts_the_mappings(self):
        from msnav import fidelity_report as fr

        def reading(large, medium):
            return {k: dict(zip(("ideal", "fall", "speed"), x)) for k, x in (("large", large), ("medium", medium))}
        # the large ideal map varies no more at two of three, its weights fall faster at two, its replay
        # is slower at two
        parts = [reading((0.3, 0.9, 1.0), (0.4, 0.2, 2.0)), reading((0.5, 0.8, 1.0), (0.5, 0.4, 3.0)),
                 reading((0.9, 0.1, 4.0), (0.2, 0.5, 2.0))]
        self.assertEqual(fr.weight_slope_verdict(parts), [True, True, True])
        parts[1]["large"].update(ideal=0.6, fall=0.4, speed=3.0)        # each now at one of three
        self.assertEqual(fr.weight_slope_verdict(parts), [False, False, False])
        self.assertEqual(fr.weight_slope_verdict([]), [None, None, None])

    def test_the_start_side_lead_counts_the_led_steps_on_the_start_side(self):
        import contextlib
        from types import SimpleNamespace
        from unittest import mock
        from msnav import fidelity_report as fr
        from msnav import fidelity_why as why
        world = self.world(walls=((0.0, 0.0, 4.0, 0.4, 0.0),))    # the wall's line y = 0
        world.start = np.array([-5.0, 1.0, 0.0])                  # the start's side: y > 0
        v3, v12 = (next(n for n, h in fr.curve_hours().items() if h == hours) for hours in (3, 12))
        traj = np.zeros((6, 3))
        traj[:, 1] = [0.5, 0.5, 0.5, 0.5, 0.5, -0.5]              # five steps on the start's side, then off
        dominant = np.array([-1, 2, 2, 1, 2, 0])                  # exploring at the first; the last is off it
        res = SimpleNamespace(world_data={fr.FLOW_WORLD: world}, scale_names=["small", "medium", "large"])
        paths = [((v12, 4, "multiscale"), 0, traj, dominant, None),
                 ((v3, 5, "multiscale"), 1, traj, np.full(6, -1), None)]   # exploring throughout
        with mock.patch.object(fr, "load", lambda path: contextlib.nullcontext(res)), \
                mock.patch.object(why, "_episode_paths", lambda res, world=None: iter(paths)):
            got = fr._start_side_lead("f")
        self.assertEqual(list(got), [(12, 4), (3, 5)])
        self.assertEqual(got[(3, 5)][0], 0)                        # no led step: no share
        self.assertTrue(np.isnan(got[(3, 5)][1]))
        self.assertEqual(got[(12, 4)][0], 4)                       # steps 1-4: led, on the start's side
        self.assertAlmostEqual(got[(12, 4)][1], 0.75)              # the large scale (index 2) led 3 of them

    def test_the_last_crossing_is_the_last_step_off_the_start_side(self):
        from msnav import fidelity_why as why
        world = self.world(walls=((0.0, 0.0, 4.0, 0.4, 0.0),))    # the wall's line y = 0
        world.start = np.array([-5.0, 1.0, 0.0])                  # the start's side: y > 0
        traj = np.zeros((6, 3))
        traj[:, 1] = [0.5, -0.5, 0.5, 0.2, -0.1, -0.3]           # off after step 2, back at 3, off again at 5
        self.assertEqual(why.last_crossing(traj, world, world.start), 5)
        self.assertIsNone(why.last_crossing(traj[:4], world, world.start))      # ends on the start's side
        self.assertEqual(why.last_crossing(traj[:2], world, world.start), 2)

    def test_the_crossing_decision_compares_the_agents_heading_with_the_settled_one(self):
        import pandas as pd
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        world = self.world()
        world.start = np.array([-5.0, 1.0, 0.0])                  # the wall's line y = 0; the start's side y > 0
        traj = np.zeros((30, 3))
        traj[:, 1] = 0.85 - 0.1 * np.arange(30)                  # after step k: y = 0.85 - 0.1 (k - 1)
        traj[:, 0] = -5.0
        dominant = np.zeros(30, int)
        d = pd.DataFrame({"step": [1, 6, 11, 21], "outcome": ["drive", "drive", "loop", "drive"],
                          "heading": [0.0, np.pi / 2, np.nan, -np.pi / 2]})
        reads = []
        res = SimpleNamespace(decisions=lambda idx: reads.append(idx) or d)
        decide = lambda points: (np.array([True] * len(points)), np.full(len(points), np.pi / 4))  # noqa: E731
        got = why.crossing_decision(res, 0, traj, dominant, world, world.start, decide)
        self.assertEqual(reads, [0])                              # the decisions read once
        # off the side at step 10 (y -0.05), in the drive of the decision at step 6 (heading 90 deg
        # against the settled 45);
        # the start's-side drives, at steps 1 and 6: 45 and 45 deg off: median 45
        self.assertEqual((got["step"], got["driving"]), (10, True))
        self.assertAlmostEqual(got["off_deg"], 45.0)
        self.assertAlmostEqual(got["start_deg"], 45.0)
        np.testing.assert_allclose(got["pose"], traj[4, :2])     # the pose after step 5
        dominant[9] = -1                                          # exploring at the crossing
        got = why.crossing_decision(res, 0, traj, dominant, world, world.start, decide)
        self.assertEqual((got["driving"], "pose" in got, got["after"]), (False, False, "drive"))
        traj[:, 1] = 1.0                                          # never off the start's side
        self.assertIsNone(why.crossing_decision(res, 0, traj, dominant, world, world.start, decide))

    def test_the_finite_median_leaves_out_what_is_not_finite(self):
        from msnav import fidelity_why as why
        self.assertEqual(why.finite_median([4.0, np.nan, 1.0, 10.0, np.inf]), 4.0)
        self.assertEqual(why.finite_median([2.0, 1.0]), 1.5)
        self.assertTrue(np.isnan(why.finite_median([np.nan, np.nan])))
        self.assertTrue(np.isnan(why.finite_median([])))

    def test_the_crossing_verdict_counts_flows_to_the_goal_and_headings_farther_off(self):
        from msnav import fidelity_report as fr
        rows = [(True, 10.0, 20.0), (False, 30.0, 20.0), (False, np.nan, 20.0)]
        # 1 of 3 flows reach the goal (at most half: held); 2 of 3 farther off (an unnamed one counts)
        self.assertEqual(fr.crossing_verdict(rows), (True, True, 1, 2))
        self.assertEqual(fr.crossing_verdict(rows[:2]), (True, False, 1, 1))    # half: (a) held, (b) not
        self.assertEqual(fr.crossing_verdict([]), (None, None, 0, 0))

    def test_a_perturbed_flow_turns_and_drives_by_its_own_draws(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        grid = np.arange(-10.0, 10.01, 0.5)
        ms = SimpleNamespace(x=grid, y=grid)
        q = np.zeros((grid.size, grid.size, 8))
        q[:, :, 0] = 1.0                                         # east everywhere
        world = self.world(walls=((0.0, 8.0, 1.0, 0.4, 0.0),))
        params = dict(obstacle_sector="centred", obstacle_sector_deg=45.0, d_safe=1.0, validity_threshold=0.1,
                      goal_shape="square", goal_radius=0.5)
        turns, drives = np.zeros((2, 3)), np.ones((2, 3))
        turns[1, 0] = np.pi / 2                                  # the second flow's first decision turns north
        flows = why.static_flow(ms, q.reshape(-1, 8), world, params, [(-5.0, 0.0)] * 2, 0.6, 3,
                                perturb=(turns, drives))
        # 1 m drives east: -5, -4, -3 (in the goal after 2); the other north to (-5, 1), then east
        self.assertEqual(flows[0][:2], ("goal", 2))
        self.assertEqual(flows[1][:2], ("held", 3))
        np.testing.assert_allclose(flows[1][3], (-3.0, 1.0), atol=1e-9)

    def test_an_exploring_flow_walks_where_no_heading_is_named_and_turns_after_a_segment(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        grid = np.arange(-10.0, 10.01, 0.5)
        ms = SimpleNamespace(x=grid, y=grid)
        q = np.zeros((grid.size, grid.size, 8))
        q[:, grid >= -4.0, 0] = 1.0                              # east from x = -4 on; nothing named west of it
        world = self.world(walls=((0.0, 8.0, 1.0, 0.4, 0.0),))
        params = dict(obstacle_sector="centred", obstacle_sector_deg=45.0, d_safe=1.0, validity_threshold=0.1,
                      goal_shape="square", goal_radius=0.5)
        n, k = 2, 3
        turns, lengths, bumps, first = np.zeros((n, k)), np.ones((n, k)), np.zeros((n, k)), np.zeros(n)
        turns[:, 0] = np.pi / 2                                  # not used: the first segment keeps its heading
        turns[1, 1], turns[1, 2] = np.pi / 2, -np.pi / 2         # the second flow: north, then east again
        starts = [(-6.0, 0.0)] * n
        flows = why.static_flow(ms, q.reshape(-1, 8), world, params, starts, 0.6, k,
                                explore=(turns, lengths, bumps, first))
        # the first: segments to (-5, 0) and (-4, 0), then a 0.6 m drive east into the goal at (-3, 0)
        self.assertEqual(flows[0][:2], ("goal", 3))
        np.testing.assert_allclose(flows[0][3], (-3.4, 0.0), atol=1e-9)
        # the second: (-5, 0), north to (-5, 1), east to (-4, 1): its decisions run out there
        self.assertEqual(flows[1][:2], ("held", 3))
        np.testing.assert_allclose(flows[1][3], (-4.0, 1.0), atol=1e-9)
        self.assertEqual(why.static_flow(ms, q.reshape(-1, 8), world, params, starts[:1], 0.6, k)[0][:2],
                         ("no valid heading", 0))                # without exploring it stops at once

    def test_an_exploring_segment_neither_leaves_the_arena_nor_passes_through_a_wall(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        grid = np.arange(-10.0, 10.01, 0.5)
        ms = SimpleNamespace(x=grid, y=grid)
        q = np.zeros((grid.size * grid.size, 8))                 # nothing named anywhere
        world = self.world(walls=((0.0, 5.0, 4.0, 0.4, 0.0),), goal=(8.0, -8.0))   # a wall along y = 5
        params = dict(obstacle_sector="centred", obstacle_sector_deg=45.0, d_safe=1.0, validity_threshold=0.1,
                      goal_shape="square", goal_radius=0.5)
        lengths, bumps = np.ones((2, 1)), np.full((2, 1), np.pi)
        first = np.array([np.pi / 2, np.pi / 2])                 # both head north
        flows = why.static_flow(ms, q, world, params, [(0.0, 4.5), (-6.0, 9.5)], 0.6, 1,
                                explore=(np.zeros((2, 1)), lengths, bumps, first))
        # (0, 4.5) -> (0, 5.5) would pass through the wall; (-6, 9.5) -> (-6, 10.5) leaves the arena
        np.testing.assert_allclose([f[3] for f in flows], [(0.0, 4.5), (-6.0, 9.5)], atol=1e-9)

    def test_explorations_keep_their_own_streams_and_shapes(self):
        from msnav import fidelity_why as why
        turns, lengths, bumps, first = why.explorations(3, 5000, 30.0, [0.8, 0.9], 7)
        self.assertEqual((turns.shape, lengths.shape, bumps.shape, first.shape), ((3, 5000),) * 3 + ((3,),))
        self.assertAlmostEqual(np.degrees(turns.std()), 30.0, delta=1.0)
        self.assertTrue(set(np.unique(lengths)) <= {0.8, 0.9})
        self.assertTrue(np.all(np.abs(bumps) <= np.pi) and np.all(np.abs(first) <= np.pi))
        again = why.explorations(1, 5000, 30.0, [0.8, 0.9], 7)
        np.testing.assert_array_equal(again[0][0], turns[0])     # a flow's draws do not depend on n
        turned, _ = why.perturbations(1, 5000, 4.0, [0.4], 7)
        self.assertFalse(np.allclose(np.sign(turned[0]), np.sign(turns[0])))   # apart from the perturbations

    def test_segment_lengths_cut_each_exploring_run_into_full_segments(self):
        from msnav import fidelity_why as why
        traj = np.zeros((30, 3))
        traj[:, 0] = np.arange(30) * 0.1                          # 0.1 m a step along x
        dominant = np.zeros(30, int)
        dominant[5:27] = -1                                       # 22 steps exploring: two full segments of 10
        got = why.segment_lengths(traj, dominant, 10)
        # from the pose before step index 5 (index 4) to index 14, and from 14 to 24: 1 m each
        np.testing.assert_allclose(got, [1.0, 1.0])
        dominant[:] = -1                                          # from the first step: no pose before it
        self.assertEqual(len(why.segment_lengths(traj, dominant, 10)), 0)

    def test_perturbations_have_the_asked_median_and_each_flow_its_own_stream(self):
        from msnav import fidelity_why as why
        turns, drives = why.perturbations(2, 40001, 4.0, [0.4, 0.5], 7)
        self.assertAlmostEqual(np.degrees(np.median(np.abs(turns[0]))), 4.0, delta=0.1)
        self.assertEqual(set(np.unique(drives)), {0.4, 0.5})
        again = why.perturbations(1, 40001, 4.0, [0.4, 0.5], 7)
        np.testing.assert_array_equal(again[0][0], turns[0])    # flow 0's draws do not depend on the others
        self.assertFalse(np.array_equal(turns[0], turns[1]))
        self.assertFalse(np.array_equal(why.perturbations(1, 5, 4.0, [0.4], (7, 1))[0], turns[:1, :5]))

    def test_the_perturbed_verdict_asks_every_trial_and_the_pooled_ratio(self):
        from msnav import fidelity_report as fr
        rows = [((1, 16), (2, 64)), ((3, 16), (0, 32))]           # before 4/32 = 12.5%, others 2/96
        a, b, sb, so = fr.perturbed_verdict(rows)
        self.assertEqual((a, b), (True, True))
        self.assertAlmostEqual(sb, 4 / 32)
        self.assertAlmostEqual(so, 2 / 96)
        self.assertEqual(fr.perturbed_verdict([((0, 16), (0, 16)), ((3, 16), (0, 32))])[:2], (False, True))
        self.assertEqual(fr.perturbed_verdict([((1, 16), (8, 64))])[:2], (True, False))   # 6.25% < 2 x 12.5%
        self.assertEqual(fr.perturbed_verdict([((0, 16), (0, 16))])[:2], (False, False))  # nothing reaches it
        self.assertEqual(fr.perturbed_verdict([])[:2], (None, None))

    def test_the_verdict_asks_most_timed_out_seeds_held_and_every_other_led(self):
        from msnav import fidelity_report as fr
        least = fr.FLOW_HELD_AT_LEAST
        rows = {s: (True, 8, 17) for s in range(1, least + 1)}               # 8 of 17: fewer than half
        rows[least + 1] = (True, 9, 17)                                      # a timed-out seed led: allowed
        rows[50] = (False, 9, 17)                                            # at least half
        (out, held), (reached, led), a, b = fr.static_flow_verdict(rows)
        self.assertEqual((len(out), len(held), reached, led, a, b), (least + 1, least, [50], [50], True, True))
        rows[1] = (True, 9, 17)                                              # one held seed fewer
        self.assertEqual(fr.static_flow_verdict(rows)[2:], (False, True))
        rows[51] = (False, 8, 17)                                            # a seed that reached the goal, held
        self.assertEqual(fr.static_flow_verdict(rows)[2:], (False, False))
        self.assertEqual(fr.static_flow_verdict({50: (False, 9, 17)})[2:], (None, True))
        # with one exception allowed of each kind: 2 of 3 held and 1 of 2 led pass, 1 of 3 does not
        rows = {1: (True, 0, 17), 2: (True, 3, 17), 3: (True, 9, 17), 4: (False, 9, 17), 5: (False, 0, 17)}
        self.assertEqual(fr.static_flow_verdict(rows, exceptions=1)[2:], (True, True))
        rows[2] = (True, 12, 17)
        self.assertEqual(fr.static_flow_verdict(rows, exceptions=1)[2:], (False, True))
        rows[4] = (False, 8, 17)
        self.assertEqual(fr.static_flow_verdict(rows, exceptions=1)[2:], (False, False))

    def test_the_fusion_weights_the_valid_scales_by_their_variation_in_the_pair_order(self):
        from msnav import fidelity_why as why
        a = np.array([1.0, 0, 0, 0, 0, 0, 0, 1.0])               # east and south-east
        b = np.array([0.0, 0, 2.0, 2.0, 0, 0, 0, 0])             # north and north-west
        c = np.full(8, 0.05)                                     # below the threshold: left out
        q = np.stack([a, b, c])[:, None, :]
        # ccw pairs 0-1 .. 6-7: a varies by 2 (0-1, 6-7), b by 2 (1-2, 3-4): alpha 1/2 each
        named, heading, dominant = why.fuse(q, 0.1, "ccw")
        fused = 0.5 * a + 0.5 * b / 2
        theta = np.arange(8) * np.pi / 4
        self.assertTrue(named[0])
        self.assertAlmostEqual(heading[0], np.arctan2(fused @ np.sin(theta), fused @ np.cos(theta)), places=5)
        # b's values normalise to 2 / (2 + 1e-6), nearer 1 than a's 1 / (1 + 1e-6): b leads by a hair
        self.assertEqual(dominant[0], 1)
        self.assertEqual(why.fuse(q[[0, 0]], 0.1, "ccw")[2][0], 0)    # an exact tie: the first
        # the code's order 0, 7, 6, ..., 1: a varies by 1 (7-6), b by 2 (4-3, 2-1): alpha 1/3, 2/3
        named, heading, dominant = why.fuse(q, 0.1, "as_coded")
        fused = a / 3 + 2 / 3 * b / 2
        self.assertAlmostEqual(heading[0], np.arctan2(fused @ np.sin(theta), fused @ np.cos(theta)), places=5)
        # fused (1/3, 0, 2/3, 2/3, 0, 0, 0, 1/3): y = 2/3 (1 + r) - r/3, x = 1/3 (1 + r) - 2/3 r, r = sqrt 1/2
        r = np.sqrt(0.5)
        self.assertAlmostEqual(heading[0], np.arctan2(2 / 3 * (1 + r) - r / 3, (1 + r) / 3 - 2 / 3 * r), places=5)
        self.assertEqual(dominant[0], 1)
        named, _, dominant = why.fuse(c[None, None, :], 0.1, "ccw")
        self.assertEqual((bool(named[0]), int(dominant[0])), (False, -1))

    def test_a_preplay_grid_gives_the_whole_grids_q_values_cell_by_cell(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        rng = np.random.default_rng(5)
        rates = rng.random((6, 3, 4))
        rates[:, 1, 2] = np.nan                                   # a closed cell
        net = SimpleNamespace(adjacency_a=rng.random((6, 6)).astype(np.float32),
                              adjacency_b=rng.random((6, 6)).astype(np.float32),
                              reward=rng.random(6).astype(np.float32))
        ms = SimpleNamespace(x=np.arange(4.0), y=np.arange(3.0))
        _, open_cells, whole = why.grid_preplay_q(ms, rates, net, 1e-4, 1e6)
        grid = why.PreplayGrid(rates, net, 1e-4, 1e6)
        np.testing.assert_array_equal(grid.open, open_cells)
        np.testing.assert_allclose(grid[[3, 6, 3]], whole[[3, 6, 3]], rtol=1e-12)
        self.assertTrue(np.isnan(grid[[6]]).all())                 # row 1, column 2: closed
        np.testing.assert_allclose(grid[np.arange(12)], whole, rtol=1e-12)

    def test_the_safe_band_counts_the_held_flows_ending_near_the_safe_distance_from_a_wall(self):
        from msnav import fidelity_report as fr
        world = self.world()                                     # the box's faces at y = -/+ 0.2 for |x| <= 2
        flow = lambda outcome, x, y: (outcome, 10, 1.0, np.array([x, y]), 0.0, 0.0)  # noqa: E731
        flows = {4: (True, 0.5, 10, [flow("held", 0.0, -1.2),       # 1.0 m below the box's face: in the band
                                     flow("held", -9.2, 5.0),       # 0.8 m from the west boundary: in it
                                     flow("held", 0.0, 5.0),        # 4.8 m from the box, 5 m from the north: out
                                     flow("goal", 0.0, -1.0)])}     # not held: not counted
        n, median, share = fr.safe_band(world, 1.0, flows)[4]
        self.assertEqual(n, 3)
        self.assertAlmostEqual(median, 1.0)
        self.assertAlmostEqual(share, 2 / 3)
        self.assertTrue(np.isnan(fr.safe_band(world, 1.0, {5: (True, 0.5, 10, [flow("goal", 0, 0)])})[5][1]))

    def test_the_basin_points_are_the_lattice_cells_on_the_start_side_clear_of_the_walls(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        world = self.world(start=(0.0, -5.0))                    # the box along y = 0: the start's side is y < 0
        grid = np.arange(-10.0, 10.01, 0.25)
        points = why.basin_points(SimpleNamespace(x=grid, y=grid), world)
        # every 4th cell: x, y in -10, -9, ..., 10; y < 0 leaves y = -10..-1; the boundary rows and
        # columns (0 m from a wall) are dropped, so x in -9..9 and y in -9..-1: 19 x 9
        self.assertEqual(len(points), 19 * 9)
        self.assertEqual(set(np.unique(points[:, 1])), set(np.arange(-9.0, -0.5, 1.0)))
        self.assertTrue(np.all(why.wall_distance(points, world) >= why.BODY_RADIUS_M))

    def test_the_drive_lengths_are_the_distances_of_the_drives_steps(self):
        import pandas as pd
        import yaml
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        traj = np.zeros((45, 3))
        traj[:, 0] = 0.1 * np.arange(45)                         # 0.1 m a step
        traj[20:, 0] = traj[20, 0]                               # standing still from step 21
        d = pd.DataFrame({"step": [1, 11, 21, 31, 37], "outcome": ["drive", "loop", "drive", "drive", "drive"]})
        config = yaml.safe_dump({"variants": [{"name": "v", "config": {"params": {"decision_steps": 10}}}]})
        res = SimpleNamespace(trials=pd.DataFrame({"variant": ["v"]}), decisions=lambda idx: d,
                              attrs={"config_yaml": config})
        # drives from steps 1 (1.0 m), 21 and 31 (0 m); the one at 37 runs past the path's end
        np.testing.assert_allclose(why.drive_lengths(res, 0, traj), [1.0, 0.0, 0.0], atol=1e-12)
        self.assertAlmostEqual(why.finite_median(why.drive_lengths(res, 0, traj)), 0.0)
        # decisions given are read instead of the file's
        given = d.copy()
        given.loc[3, "outcome"] = "loop"
        res.decisions = lambda idx: self.fail("read the file's decisions")
        np.testing.assert_allclose(why.drive_lengths(res, 0, traj, decisions=given), [1.0, 0.0], atol=1e-12)

    def test_an_escape_ends_at_the_next_decision_and_only_the_last_lets_a_successful_trial_out(self):
        import pandas as pd
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        traj = np.zeros((60, 3))
        traj[:, 0] = 0.1 * np.arange(1, 61)                      # after step k (1-based): x = 0.1 k
        start = np.array([0.0, 0.0, 0.0])
        d = pd.DataFrame({"step": [1, 11, 31, 41, 51], "outcome": ["drive", "loop", "no valid scale", "loop", "loop"]})
        trials = pd.DataFrame({"reached_goal": [True]})
        res = SimpleNamespace(trials=trials, decisions=lambda idx: d)
        starts, ends, out = why.escape_ends(res, 0, traj, start)
        # the loop at step 11 starts after step 10 (x = 1.0) and ends at the decision of step 31
        # (its pose after step 30: x = 3.0), the one at 41 (x = 4.0) at step 51's (x = 5.0), the
        # last (x = 5.0) at the trial's last pose (x = 6.0)
        np.testing.assert_allclose(starts[:, 0], [1.0, 4.0, 5.0])
        np.testing.assert_allclose(ends, [[3.0, 0.0], [5.0, 0.0], [6.0, 0.0]])
        self.assertEqual(list(out), [False, False, True])
        trials.loc[0, "reached_goal"] = False                     # a timed-out trial: every escape caught it
        self.assertEqual(list(why.escape_ends(res, 0, traj, start)[2]), [False] * 3)
        d.loc[0, "outcome"] = "loop"                              # a loop at the first step: from the start pose
        self.assertEqual(list(why.escape_ends(res, 0, traj, start)[0][0]), [0.0, 0.0])
        d["outcome"] = "drive"                                    # no escape at all
        starts, ends, out = why.escape_ends(res, 0, traj, start)
        self.assertEqual((starts.shape, ends.shape, out.shape), ((0, 2), (0, 2), (0,)))

    def test_the_wall_end_distance_is_to_the_nearer_end_of_the_centre_line(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        world = SimpleNamespace(walls=np.array([[0.0, 0.0, 8.0, 0.4, np.pi / 2]]))   # ends (0, -4) and (0, 4)
        got = why.wall_end_distance(np.array([[3.0, 4.0], [0.0, -1.0], [0.0, 0.0]]), world)
        np.testing.assert_allclose(got, [3.0, 3.0, 4.0], atol=1e-12)

    def test_the_gap_distance_is_to_the_walls_line_beyond_its_ends_inside_the_arena(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        # a wall from (0, -4) to (0, 4) in a 20 m arena: the gaps are x = 0, 4 <= |y| <= 10
        world = SimpleNamespace(walls=np.array([[0.0, 0.0, 8.0, 0.4, np.pi / 2]]), arena_size=np.array([20.0, 20.0]))
        got = why.gap_distance(np.array([[3.0, 6.0], [2.0, 0.0], [0.0, -9.0], [1.0, 11.0]]), world)
        # the last point lies outside the arena: the gap ends at its boundary, (0, 10)
        np.testing.assert_allclose(got, [3.0, np.hypot(2.0, 4.0), 0.0, np.hypot(1.0, 1.0)], atol=1e-9)

    def test_the_escape_end_verdict_bounds_each_kinds_share_of_flows_reaching_the_goal(self):
        from msnav import fidelity_report as fr
        self.assertEqual(fr.escape_end_verdict((5, 10), (2, 10)), (True, True))     # exactly the bounds
        self.assertEqual(fr.escape_end_verdict((6, 10), (3, 10)), (False, False))   # one more of each
        self.assertEqual(fr.escape_end_verdict((0, 0), (0, 4)), (None, True))       # no escape let it out

    def test_the_wall_end_verdict_bounds_the_off_side_starts_and_the_rank_correlation(self):
        from msnav import fidelity_report as fr
        pairs = [(1.0, 5), (2.0, 3), (3.0, 2), (4.0, 0)]           # nearer traps, more trials out: rho -1
        a, rho, b = fr.wall_end_verdict([0.5, 3.0], pairs)
        self.assertEqual((a, b), (True, True))
        self.assertAlmostEqual(rho, -1.0)
        self.assertEqual(fr.wall_end_verdict([3.01], pairs)[0], False)            # one start beyond 3 m
        self.assertIsNone(fr.wall_end_verdict([], pairs)[0])
        # ranks 1 2 3 4 against 2 1 4 3: rho = 1 - 6 * 4 / (4 * 15) = 0.6, not below -0.5
        a, rho, b = fr.wall_end_verdict([1.0], [(1.0, 1), (2.0, 0), (3.0, 3), (4.0, 2)])
        self.assertAlmostEqual(rho, 0.6)
        self.assertFalse(b)
        a, rho, b = fr.wall_end_verdict([1.0], [(1.0, 0), (2.0, 0), (3.0, 0)])   # constant: no correlation
        self.assertTrue(np.isnan(rho))
        self.assertFalse(b)


def wall_world():
    """A world whose wall runs from (-3, -3) to (3, 3), the start at (-8, 8): the start's side is y > x."""
    from types import SimpleNamespace
    return SimpleNamespace(walls=np.array([[0.0, 0.0, 6 * np.sqrt(2), 0.4, np.pi / 4]]),
                           start=np.array([-8.0, 8.0, 0.0]), arena_size=np.array([20.0, 20.0]))


def made_flow(outcome, end):
    """A static_flow tuple of `outcome` ending at `end`, 5 decisions made."""
    return (outcome, 5, 1.0, np.array(end), 0.0, 0.0)


def patch_all(test, module, patches):
    """Patch each of `patches` (name: value) in `module`, undone at the test's end."""
    from unittest import mock
    for name, value in patches.items():
        patch = mock.patch.object(module, name, value)
        patch.start()
        test.addCleanup(patch.stop)


def patch_flows(test, flows, world, **more):
    """Patch fidelity_report for a section over made-up flows, undone at the test's end:
    the stages "a" and "b" (e97aea1's) and "c" (the last commit's), each file named as its
    stage, `world` for each, _static_flows from `flows` ({file: its dict}), and each of
    `more` (name: value)."""
    from msnav import fidelity_report as fr
    patches = {"LEARNING_STAGES": ("a", "b"),
               "_map_reading_files": lambda results, stage: {"history_last_commit": "c"}.get(stage, stage),
               "_world_and_safe_distance": lambda path: (world, 0.5),
               "_static_flows": lambda files, starts: flows[files], **more}
    patch_all(test, fr, patches)


class EscapeSections(unittest.TestCase):
    """The escape-end and wall-end sections, over made-up flows: each side is read at the
    escape's own end (the flow's start), not where its flow ended."""

    def sections(self):
        import pandas as pd
        from msnav import fidelity_report as fr
        world = wall_world()
        # flow tuple: (outcome, decisions, share, flow's end, extent, path, lets out, escape start, escape end)
        out = ("goal", 0, np.nan, np.array([2.0, -2.0]), 0.0, 0.0, True, np.array([-3.0, -5.0]), np.array([2.0, -2.0]))
        caught = [("held", 9, 1.0, np.array([2.0, -2.5]), 1.0, 1.0, False, np.array([-3.0, -1.0]),
                   np.array([-4.0, -2.0])),                        # ends on the start's side; its flow ends off it
                  ("goal", 5, 1.0, np.array([2.0, -2.0]), 1.0, 1.0, False, np.array([-3.0, 2.0]),
                   np.array([-1.0, 0.0]))]
        flows = {"a": {1: (False, 0.45, 100, [out] + caught)}, "b": {7: (True, 0.45, 100, [])},
                 "c": {2: (True, 0.8, 90, caught[:1])}}
        firsts = pd.DataFrame({"root_seed": [1, 1, 1, 7], "index": [0, 1, 2, 1],
                               "timed_out": [False, False, True, True], "steps": [10, 20, 30, 40]})
        patch_flows(self, flows, world, _history_firsts=lambda results, stages: firsts)
        return "".join(fr.escape_end_test(None)), "".join(fr.wall_end_test(None))

    def test_each_kind_of_escape_is_counted_where_it_ended(self):
        escape, _ = self.sections()
        self.assertIn("| e97aea1 | 1 | yes | 100 | 1 | 1 | 1 | 2 | 0 | 1 | yes |", escape)
        self.assertIn("| e97aea1 | 7 | no | 100 | 0 | 0 | 0 | 0 | 0 | 0 | - |", escape)
        self.assertIn("| the last commit | 2 | no | 90 | 0 | 0 | 0 | 1 | 0 | 0 | - |", escape)
        # (a) 1 of 1 letting it out reaches the goal (> 50%); (b) 1 of 3 caught (> 20%)
        self.assertIn("1 of 1, so (a) did not hold", escape)
        self.assertIn("1 of 3, so (b) did not hold", escape)

    def test_the_wall_end_table_measures_each_escapes_start(self):
        _, wall = self.sections()
        # seed 1's starts lie 2, 2 and 5 m from the nearer end (-3, -3): median 2; one ended off
        # the side (started off it too, 2 m from the end); other trials: seed 1's trials 1, 2 of
        # the learning table (one reached the goal) and its three of the frozen one (two did).
        # From the gaps (the line y = x beyond (-3, -3) and (3, 3)): 1.41 m for (-3, -5) (its
        # nearest gap point (-4, -4)), 2 m for (-3, -1), 5 m for (-3, 2): median 2
        self.assertIn("| e97aea1 | 1 | yes | 3 | 2.0 m | 1 | 1 | 2.0 m | 3 of 5 | 2.0 m | 1.4 m |", wall)
        self.assertIn("| e97aea1 | 7 | no | 0 | - |", wall)
        self.assertIn("1 of 1 did, so (a) held", wall)


class PerturbedSection(unittest.TestCase):
    def test_each_trial_counts_its_flows_by_escape_and_where_they_ended(self):
        from msnav import fidelity_report as fr
        world, flow = wall_world(), made_flow
        before = [flow("goal", [2.0, -2.0]), flow("no valid heading", [4.0, 3.0]), flow("held", [-4.0, 0.0])]
        other = [flow("held", [-4.0, 0.0])] * 4 + [flow("goal", [2.0, -2.0])]
        cross = {"start_deg": 3.2}
        flows = {"a": {15: (False, 0.45, 100, (cross, [(0, False, other[:2]), (1, True, before),
                                                         (2, False, other[2:])]))}, "b": {}, "c": {}}
        patch_flows(self, flows, world)
        text = "".join(fr.perturbed_flow_test(None))
        # before: 1 of 3 reach the goal, 2 end off the side (the goal and (4, 3)); the others 1 of 5, 1 off
        self.assertIn("| e97aea1 | 15 | 3 | 3 | yes | 1 of 3 | 1 of 5 | 20% | 2 | 1 |", text)
        self.assertIn("(33%) is at least 2 times the other escape ends' (20%): did not hold", text)


class EscapeBasinSection(unittest.TestCase):
    def test_each_mapping_counts_the_flows_that_got_round_and_the_rank_correlation(self):
        import pandas as pd
        from msnav import fidelity_report as fr
        world, flow = wall_world(), made_flow
        held, off, goal = flow("held", [-4.0, 0.0]), flow("no valid heading", [4.0, 3.0]), flow("goal", [2.0, -2.0])
        # three mappings: 0, 1 and 3 of 4 flows got round (the goal counts), against 0, 2 and 5 other trials
        flows = {"a": {1: (True, 0.45, 100, (3.0, [held] * 4)), 2: (True, 0.45, 100, (5.0, [held] * 3 + [off])),
                       3: (False, 0.45, 100, (2.6, [held, off, off, goal]))}, "b": {}, "c": {}}
        reached = {1: 0, 2: 2, 3: 5}
        # per seed six rows: learning trials 0, 1, 2 then frozen trials 0, 1, 2; of the five but the
        # learning trial 0, the first reached[s] reached the goal
        firsts = pd.DataFrame({"root_seed": [s for s in reached for _ in range(6)], "index": [0, 1, 2] * 6,
                               "timed_out": [False] * 18, "steps": [100] * 18})
        for s, n in reached.items():
            rows = firsts.index[firsts.root_seed == s]
            firsts.loc[rows, "timed_out"] = [True] + [k >= n for k in range(5)]
        learning, frozen = firsts[firsts.index % 6 < 3], firsts[firsts.index % 6 >= 3]
        firsts = lambda results, stages, *strategy: frozen if stages == ("history_frozen",) else learning  # noqa: E731
        patch_flows(self, flows, world, _history_firsts=firsts)
        text = "".join(fr.escape_basin_test(None))
        self.assertIn("| e97aea1 | 1 | no | 3 | 1 | 4 | 0 | 0% | 0 | 0 of 5 |", text)
        self.assertIn("| e97aea1 | 2 | no | 5 | 1 | 4 | 1 | 25% | 0 | 2 of 5 |", text)
        self.assertIn("| e97aea1 | 3 | yes | 3 | 1 | 4 | 3 | 75% | 1 | 5 of 5 |", text)
        self.assertIn("it is 1.00, so it held", text)


class WallEndReplication(unittest.TestCase):
    def test_the_new_trials_are_counted_beside_the_old_and_the_repeat_is_checked(self):
        import pandas as pd
        from pathlib import Path
        from msnav import fidelity_report as fr
        world = wall_world()
        esc = lambda start: ("held", 5, 1.0, np.zeros(2), 0.0, 0.0, False, np.array(start), np.zeros(2))  # noqa: E731
        # three mappings whose escapes start 1, 2 and 4 m from the end (-3, -3)
        flows = {"a": {1: (True, 0.45, 100, [esc([-3.0, -2.0])] * 3), 2: (True, 0.45, 100, [esc([-3.0, -1.0])]),
                       3: (True, 0.45, 100, [esc([-3.0, 1.0])] * 2)}, "b": {}}
        new = {1: 6, 2: 3, 3: 0}                                # new trials reaching the goal, of 17
        more = pd.DataFrame([{"root_seed": s, "index": k, "steps": 100 + k, "timed_out": not (k >= 3 and k - 3 < n),
                              "reached_goal": k >= 3 and k - 3 < n} for s, n in new.items() for k in range(20)])
        frozen = more[more["index"] < 3].copy()
        others = {1: ((2, 2, 1.0), (3, 3, 1.0)), 2: ((1, 2, 1.0), (0, 3, 1.0)), 3: ((0, 2, 1.0), (0, 3, 1.0))}

        def firsts(results, stages):
            return more if stages == ("history_frozen_more",) else frozen

        patch_flows(self, flows, world, _history_firsts=firsts, _other_five=lambda results: others,
                    _times=lambda here: {}, _wall_time=lambda times, name: "-")
        text = "".join(fr.wall_end_replication(Path("/nonexistent")))
        self.assertIn("| 1 | 1.0 m | 5 of 5 | 6 of 17 | 106 |", text)      # trials 3-8: steps 103..108
        self.assertIn("| 3 | 4.0 m | 0 of 5 | 0 of 17 | - |", text)
        self.assertIn("step for step, with the same outcomes", text)
        self.assertIn("it is -1.00, so (a) held", text)                 # nearer, more new trials out
        self.assertIn("it is 1.00, so (b) held", text)
        frozen.loc[frozen.index[0], "steps"] = 99                      # a trial that does not repeat
        self.assertIn("NOT step for step", "".join(fr.wall_end_replication(Path("/nonexistent"))))

    def test_the_rank_correlation_is_nan_when_a_side_is_constant_or_short(self):
        from msnav import fidelity_report as fr
        self.assertAlmostEqual(fr._rho([1, 2, 3], [3, 2, 1]), -1.0)
        self.assertTrue(np.isnan(fr._rho([1, 2, 3], [0, 0, 0])))
        self.assertTrue(np.isnan(fr._rho([1, 2], [1, 2])))


class DriftSection(unittest.TestCase):
    def test_the_ratio_of_the_last_drives_median_to_the_first_is_asked_of_timed_out_trials(self):
        from msnav import fidelity_report as fr
        flows = {"a": {1: (True, 0.45, 100, (900, 5.0, 12.0)), 2: (True, 0.45, 100, (500, 4.0, 6.0)),
                       3: (False, 0.45, 100, (300, np.nan, np.nan))},
                 "b": {}, "c": {4: (True, 0.8, 90, (800, 2.0, 8.0))}}
        patch_flows(self, flows, wall_world(), DRIFT_AT_LEAST=1)
        text = "".join(fr.drift_test(None))
        self.assertIn("| e97aea1 | 1 | no | 900 | 5.0 | 12.0 | 2.4 |", text)
        self.assertIn("| e97aea1 | 3 | yes | 300 | - | - | - |", text)
        # seed 1 grew 2.4 times, seed 2 1.5 times; the last commit's seed 4 is not asked
        self.assertIn("it is at 1 of 2 (1), so it held", text)


class EscapeRate(unittest.TestCase):
    def test_the_start_sides_decisions_and_the_escapes_begun_there_are_counted(self):
        import pandas as pd
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        world = wall_world()                                     # the start's side: y > x
        traj = np.zeros((8, 3))
        traj[1, :2], traj[3, :2], traj[5, :2] = (-1.0, 2.0), (2.0, -1.0), (0.0, 5.0)
        d = pd.DataFrame({"step": [1, 3, 5, 7], "outcome": ["drive", "loop", "loop", "drive"]})
        res = SimpleNamespace(decisions=lambda idx: d)
        made, escapes, starts = why.start_side_escapes(res, 0, traj, world)
        # step 1 at the start (-8, 8), step 3 at (-1, 2) (a loop), step 5 at (2, -1) off the side
        # (a loop, not counted), step 7 at (0, 5)
        self.assertEqual((made, escapes), (3, 1))
        np.testing.assert_allclose(starts, [[-1.0, 2.0]])
        read = SimpleNamespace(decisions=lambda idx: self.fail("read the file's decisions"))
        self.assertEqual(why.start_side_escapes(read, 0, traj, world, decisions=d)[:2], (3, 1))

    def test_the_verdict_asks_no_rank_of_the_rate_and_a_negative_one_of_the_distance(self):
        from msnav import fidelity_report as fr
        # ranks of the rate 2 4 1 3 against 1 2 3 4: rho = 1 - 6 * 10 / (4 * 15) = 0; nearer, more out: -1
        rows = [(0, 0.02, 6.0), (3, 0.04, 4.0), (10, 0.01, 2.0), (17, 0.03, 1.0)]
        rho_a, rho_b, a, b = fr.escape_rate_verdict(rows)
        self.assertAlmostEqual(rho_a, 0.0)
        self.assertAlmostEqual(rho_b, -1.0)
        self.assertEqual((a, b), (True, True))
        rows = [(0, 0.01, 1.0), (3, 0.02, 2.0), (10, 0.03, np.nan), (17, 0.04, 4.0)]
        rho_a, rho_b, a, b = fr.escape_rate_verdict(rows)        # a rate that ranks them; the NaN left out
        self.assertAlmostEqual(rho_a, 1.0)
        self.assertAlmostEqual(rho_b, 1.0)
        self.assertEqual((a, b), (False, False))
        self.assertEqual(fr.escape_rate_verdict([(0, 0.01, 1.0), (0, 0.02, 2.0), (0, 0.03, 3.0)])[2:],
                         (None, None))                           # no trial out anywhere: nothing to rank

    def test_the_section_pools_each_mappings_trials_and_checks_the_repeat(self):
        import pandas as pd
        from pathlib import Path
        from msnav import fidelity_report as fr
        world = wall_world()                                     # the wall's ends at (-3, -3) and (3, 3)
        at = lambda *p: np.array(p, float).reshape(-1, 2)        # noqa: E731
        by_seed = {1: [(0, 0, 100, True, False, (40, 4, at(-3, -2, -3, -1, -3, 0, -3, 1))),
                       (1, 1, 50, False, True, (10, 1, at(-3, -2)))],
                   2: [(2, 0, 100, True, False, (50, 1, at(-3, 2))), (3, 1, 100, True, False, (50, 1, at(-3, 3)))],
                   3: [(4, 0, 30, False, True, (10, 3, at(-3, -2.5, -3, -2.5, -3, -2.5)))] * 2}
        more = pd.DataFrame([{"root_seed": s, "index": e[1], "steps": e[2], "timed_out": e[3]}
                             for s, es in by_seed.items() for e in es])
        patches = {"merged_file": lambda *a: Path("x.h5"), "_history_firsts": lambda results, stages: more,
                   "_escape_rates": lambda path: (by_seed, world), "_times": lambda here: {},
                   "_wall_time": lambda times, name: "-"}
        patch_all(self, fr, patches)
        text = "".join(fr.escape_rate_test(Path("/nonexistent")))
        # seed 1: 5 escapes in 50 decisions; starts 1, 2, 3, 4, 1 m from (-3, -3): median 2
        self.assertIn("| 1 | 1 of 2 | 50 | 5 | 10.0 | 2.0 m | 20.0 | 1 |", text)
        self.assertIn("| 2 | 0 of 2 | 100 | 2 | 2.0 | 5.5 m | 0.0 | - |", text)
        self.assertIn("step for step, with the same outcomes", text)
        self.assertIn("| 3 | 2 of 2 | 20 | 6 | 30.0 | 0.5 m | 33.3 | 3 |", text)
        self.assertIn("it is 1.00, so (a) did not hold", text)   # the higher rate, the more out
        self.assertIn("it is -1.00, so (b) held", text)          # the nearer, the more out
        more.loc[0, "steps"] = 99
        self.assertIn("NOT step for step", "".join(fr.escape_rate_test(Path("/nonexistent"))))


class EscapeStart(unittest.TestCase):
    def test_the_escape_before_the_crossing_is_the_last_begun_on_the_start_side_before_it(self):
        import pandas as pd
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        world = wall_world()                                     # the start's side: y > x
        traj = np.tile([-1.0, 2.0, 0.0], (10, 1))
        traj[3, :2], traj[5, :2], traj[6:, :2] = (-2.0, 1.0), (2.0, -1.0), (3.0, 0.0)
        d = pd.DataFrame({"step": [1, 3, 5, 7, 9], "outcome": ["drive", "loop", "loop", "loop", "drive"]})
        res = SimpleNamespace(decisions=lambda idx: d, trials=pd.DataFrame({"reached_goal": [True]}))
        starts, ends, k = why.escape_before_crossing(res, 0, traj, world)
        # loops at steps 3, 5, 7 begin at the poses after steps 2, 4, 6: (-1, 2), (-2, 1), (2, -1),
        # the last off the side; each ends at the next decision's pose; the path leaves the side
        # at step 6, so the loop at step 5 is the last before it
        np.testing.assert_allclose(starts, [[-1.0, 2.0], [-2.0, 1.0]])
        np.testing.assert_allclose(ends, [[-2.0, 1.0], [2.0, -1.0]])
        self.assertEqual(k, 1)
        # the trial's decisions given, the file's are not read, and the answer is the same
        read = SimpleNamespace(decisions=lambda idx: self.fail("read the file's decisions"), trials=res.trials)
        given = why.escape_before_crossing(read, 0, traj, world, decisions=d)
        np.testing.assert_allclose(given[0], starts)
        np.testing.assert_allclose(given[1], ends)
        self.assertEqual(given[2], 1)
        traj[:, :2] = (-1.0, 2.0)                                # never off the side
        self.assertIsNone(why.escape_before_crossing(res, 0, traj, world)[2])

    def test_the_verdict_pools_the_escapes_nearer_than_their_mappings_median(self):
        from msnav import fidelity_report as fr
        rows = [([1.0, 2.0, 5.0], 3.0), ([0.5], 1.0)]           # 3 of 4 nearer
        self.assertEqual(fr.escape_start_verdict(rows), (3, 4, True))
        self.assertEqual(fr.escape_start_verdict(rows, share=0.8), (3, 4, False))
        self.assertEqual(fr.escape_start_verdict([([], 1.0)]), (0, 0, None))

    def test_the_section_sets_each_crossings_escape_beside_the_mappings_others(self):
        from pathlib import Path
        from msnav import fidelity_report as fr
        world = wall_world()                                     # the wall's ends at (-3, -3) and (3, 3)
        at = lambda *p: np.array(p, float).reshape(-1, 2)        # noqa: E731
        # seed 1: a trial out whose first escape came before its crossing (start 1 m, end 0.5 m from
        # (-3, -3)) and one other (3 m, 4 m); a trial timed out with one escape (5 m, 6 m)
        by_seed = {1: [(0, 0, 100, False, True, None, (at(-3, -2, -3, 0), at(-3, -2.5, -3, 1), 0)),
                       (1, 1, 200, True, False, None, (at(-3, 2), at(-3, 3), None))],
                   2: [(2, 0, 200, True, False, None, (at(-3, 2), at(-3, 3), None))]}
        patches = {"merged_file": lambda *a: Path("x.h5"), "_escape_rates": lambda path: (by_seed, world),
                   "ESCAPE_START_LEAST": 1}
        patch_all(self, fr, patches)
        text = "".join(fr.escape_start_test(Path("/nonexistent")))
        # the others' medians: starts of 3 and 5 m, 4 m; ends of 4 and 6 m, 5 m; seed 2 not asked
        # the escape before the crossing ended at (-3, -2.5), on the start's side (y > x)
        self.assertIn("| 1 | 1 of 2 | 1 | 0 | 2 | 4.0 m | 1.0 m | 1 | 5.0 m | 0.5 m | 1 |", text)
        self.assertNotIn("\n| 2 |", text)
        self.assertIn("by their starts, 1 of 1, so (a) held", text)
        self.assertIn("by their ends, 1 of 1, so (b) held", text)


class EscapeWalk(unittest.TestCase):
    def test_the_verdict_sets_the_near_escapes_share_against_the_far(self):
        from msnav import fidelity_report as fr
        dist = [0.5, 1.5, 1.9, 3.0, 5.0, 6.0, 7.0, 9.0, 9.5, 10.0]
        off = [True, False, False, True, False, False, False, False, False, True]
        # within 2 m: 1 of 3; beyond 4 m: 1 of 6; 3 m is neither
        near, far, held = fr.escape_walk_verdict(dist, off)
        self.assertAlmostEqual(near, 1 / 3)
        self.assertAlmostEqual(far, 1 / 6)
        self.assertFalse(held)                                   # 2 times, not 10
        self.assertTrue(fr.escape_walk_verdict(dist, off, factor=2.0)[2])
        self.assertIsNone(fr.escape_walk_verdict([0.5], [True])[2])

    def test_the_section_bins_every_escape_by_its_start(self):
        from pathlib import Path
        from msnav import fidelity_report as fr
        world = wall_world()                                     # the wall's ends at (-3, -3) and (3, 3)
        at = lambda *p: np.array(p, float).reshape(-1, 2)        # noqa: E731
        # seed 1: escapes from 0.5 m (ending off the side, y < x) and from 5 m (back on it);
        # seed 2: one from 0.5 m that stays on the side
        by_seed = {1: [(0, 0, 100, False, True, None, (at(-3, -2.5, -3, 2), at(0, -2, -3, 3), 0), True)],
                   2: [(1, 0, 100, True, False, None, (at(-3, -2.5), at(-4, 0), None), None)]}
        patch_all(self, fr, {"merged_file": lambda *a: Path("x.h5"), "_escape_rates": lambda path: (by_seed, world)})
        text = "".join(fr.escape_walk_test(Path("/nonexistent")))
        self.assertIn("| 0-1 m | 2 | 1 | 50.0% | 2 |", text)
        self.assertIn("| 4-6 m | 1 | 0 | 0.0% | 1 |", text)
        self.assertIn("| 8 m and more | 0 | 0 | - | 0 |", text)
        self.assertIn("50.0% against 0.0%, so it held", text)



def whole_rows(variant, seed, world, strategy, steps, draw_free=True, reached=True, attempts=None):
    """Trials rows of one cell: trial i took steps[i] (attempt 0), or, given attempts[i], a
    list of (steps, reached) attempts of trial i, the last one counted."""
    import pandas as pd
    rows = []
    for i, st in enumerate(steps):
        for k, (n, ok) in enumerate((attempts or {}).get(i, [(st, reached)])):
            rows.append({"variant": variant, "root_seed": seed, "world": world, "strategy": strategy, "index": i,
                         "attempt": k, "steps": n, "reached_goal": ok, "draw_free": draw_free})
    return pd.DataFrame(rows)


class WholeMean(unittest.TestCase):
    def test_cells_count_each_trials_last_attempt_as_the_paper_does(self):
        import pandas as pd
        from msnav import fidelity_report as fr
        t = pd.concat([
            # 20 trials of 376 steps, trial 3 after a timed-out attempt of 900: identical, whole
            whole_rows("v", 1, "w", "medium", [376] * 20, draw_free=False, attempts={3: [(900, False), (376, True)]}),
            # 19 of 100 and one of 120: sum 2020, a whole mean of 101, not identical
            whole_rows("v", 1, "w", "small", [100] * 19 + [120]),
            # 19 of 100 and one of 110: sum 2010, mean 100.5
            whole_rows("v", 2, "w", "small", [100] * 19 + [110], draw_free=False),
            # a trial that never reached the goal: not complete
            whole_rows("v", 3, "w", "small", [100] * 20, attempts={0: [(900, False)]})], ignore_index=True)
        cells = fr.whole_cells(t)
        c = cells[("v", 1, "w", "medium")]
        self.assertEqual((c["complete"], c["identical"], c["whole"], c["explored"]), (True, True, True, True))
        self.assertEqual((c["draw_free"], c["attempts"], c["free_steps"]), (0, 21, 0))
        c = cells[("v", 1, "w", "small")]
        self.assertEqual((c["complete"], c["identical"], c["whole"], c["free_steps"]), (True, False, True, 2))
        c = cells[("v", 2, "w", "small")]
        self.assertEqual((c["complete"], c["identical"], c["whole"]), (True, False, False))
        c = cells[("v", 3, "w", "small")]
        self.assertEqual((c["complete"], c["identical"], c["whole"]), (False, False, False))

    def test_the_verdict_asks_the_three_parts(self):
        from msnav import fidelity_report as fr
        cell = lambda complete, identical, whole, free, n, steps: {  # noqa: E731
            "complete": complete, "identical": identical, "whole": whole, "explored": False, "draw_free": free,
            "attempts": n, "free_steps": steps}
        cells = {("a", 1, "e", "small"): cell(True, False, True, 0, 20, 0),     # varying, whole
                 ("a", 2, "e", "small"): cell(True, False, False, 0, 20, 0),    # varying, not
                 ("a", 3, "e", "small"): cell(True, True, True, 20, 20, 1),     # draw-free and identical
                 ("code", 1, "env4_occluded_goal", "medium"): cell(False, False, False, 1, 20, 1),
                 ("code", 1, "env4_occluded_goal", "small"): cell(False, False, False, 0, 20, 0),
                 ("code", 1, "env4_occluded_goal", "large"): cell(False, False, False, 20, 20, 1)}
        share, n, a, b, worst, c = fr.whole_mean_verdict(cells, share=(0.4, 0.6), code=("code",))
        self.assertEqual((share, n, a, b), (0.5, 2, True, True))
        self.assertAlmostEqual(worst, 1 / 40)                     # the large scale's trials not asked
        self.assertTrue(c)
        self.assertFalse(fr.whole_mean_verdict(cells, share=(0.4, 0.6), code=("code",), at_most=0.01)[5])
        self.assertFalse(fr.whole_mean_verdict(cells, share=(0.6, 0.9))[2])
        cells[("a", 4, "e", "small")] = cell(True, False, False, 20, 20, 3)   # draw-free, varying
        self.assertFalse(fr.whole_mean_verdict(cells)[3])
        share, n, a, b, worst, c = fr.whole_mean_verdict({})
        self.assertEqual((n, a, b, c), (0, None, True, None))

    def test_the_section_sets_msnavs_identical_cells_beside_the_papers_whole_means(self):
        from pathlib import Path
        import pandas as pd
        from msnav import fidelity_report as fr
        t = pd.concat([whole_rows("default", 1, "env4_occluded_goal", "medium", [500] * 20),
                       whole_rows("default", 2, "env4_occluded_goal", "medium", [500] * 19 + [520],
                                  draw_free=False),
                       whole_rows("mine", 1, "env4_occluded_goal", "medium", [400] * 20, draw_free=False)],
                      ignore_index=True)
        patch_all(self, fr, {"_whole_trials": lambda results: t})
        text = "".join(fr.whole_mean_test(Path("/nonexistent")))
        expected = (
            # the table's columns: the shown variants present, then the others; the paper's Env 4
            # medium mean 2616 is whole, and default is identical there at 1 of its 2 seeds
            "| world | strategy | paper | whole | `default` | the others |",
            "| env4 | medium | 2616 | yes | 1 of 2 | 1 of 1 |",
            "| env4 | small | 995 | yes | 0 of 0 | 0 of 0 |",
            "| env3 | small | 838.90 | no |",
            "| env2 | medium | not given | - |",
            "the other 1 variants' cells together (`mine`)",
            # 7 whole of 15: binom.sf(6, 15, 0.05) = 3.5e-6; the varying cell's share (1 of 1) gives 1
            "a chance of 4e-06 at 5.0% each and 1 at 100.0% each",
            "2 of 3 cells are identical, 1 of them with trials that explored",
            # (7/15 - 0.05) / 0.95 = 0.439 identical; 0.439 / (0.439 + 0.561 * 0.05) = 0.94
            "44% of the paper's cells were identical, and each whole mean an identical cell's with a chance of 0.94",
            "1 complete cells whose trials are not identical",
            "100.0%, so (a) did not hold",
            "(b) held",
            "so (c) could not be asked",
            # default: seed 1's Env 4 medium identical where the paper's 2616 is whole; seed 2's not
            "| `default` | 1, 2 | 1, 0 | 1, 0 | 0, 0 |",
            "| `mine` | 1 | 1 | 1 | 0 |",
            "A rule that called every cell varying would match 8.")
        for part in expected:
            self.assertIn(part, text)


def mask_cell(variant, seed, strategy, steps, timed_out=()):
    """One Env 4 cell's trials for the mask test: trial i took steps[i], timed out where its
    index is in `timed_out`."""
    t = whole_rows(variant, seed, "env4_occluded_goal", strategy, steps)
    t["timed_out"] = t["index"].isin(list(timed_out))
    t["reached_goal"] = ~t.timed_out
    return t


class Mask(unittest.TestCase):
    def cells(self, variant="m", seed=1):
        import pandas as pd
        return pd.concat([mask_cell(variant, seed, "small", [100] * 20),                 # identical
                          mask_cell(variant, seed, "medium", [200] * 19 + [260]),        # varying, mean 203
                          mask_cell(variant, seed, "large", [1000] * 10 + [500] * 10,    # 10 time-outs, mean 750
                                    timed_out=range(10)),
                          mask_cell(variant, seed, "multiscale", [300] * 20)], ignore_index=True)

    def test_rows_count_time_outs_at_the_limit_and_the_ratio_to_the_best_single_scale(self):
        from msnav import fidelity_report as fr
        cells, ratios = fr.mask_rows(self.cells())
        self.assertEqual(cells[("m", 1, "medium")], {"mean": 203.0, "timeouts": 0, "trials": 20, "identical": False})
        self.assertEqual(cells[("m", 1, "large")], {"mean": 750.0, "timeouts": 10, "trials": 20, "identical": False})
        self.assertTrue(cells[("m", 1, "small")]["identical"] and cells[("m", 1, "multiscale")]["identical"])
        self.assertEqual(ratios, {("m", 1): 3.0})                   # 300 over the small scale's 100

    def test_the_verdict_asks_each_variant_the_three_parts(self):
        from msnav import fidelity_report as fr
        cells, ratios = fr.mask_rows(self.cells())
        # two identical cells of the three asked; 10 time-outs; the ratio 3 above 1.1 at one seed
        self.assertEqual(fr.mask_verdict(cells, ratios, ["m"]), {"m": ((2, False), (10, False), (1, False))})
        self.assertEqual(fr.mask_verdict(cells, ratios, ["m"], identical=2, timeouts=(5, 15), seeds=1),
                         {"m": ((2, True), (10, True), (1, True))})
        self.assertEqual(fr.mask_verdict(cells, ratios, ["m"], whole=("medium",), above=3.0)["m"][0::2],
                         ((0, True), (0, False)))                  # the ratio must lie above, not at

    def test_the_section_sets_each_variant_beside_the_history_stages_trials(self):
        from pathlib import Path
        import pandas as pd
        from msnav import fidelity_report as fr
        from msnav import stages
        base, wide = stages.HISTORY[0]["name"], stages.HISTORY_MASK[0]["name"]
        files = {"history": pd.concat([self.cells(base, 1), self.cells(base, 9),      # seed 9: not the test's
                                       mask_cell(base, 1, "small", [5] * 20).assign(world="env1_open")]),
                 "history_mask": self.cells(wide, 1)}
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: Path(stage),
                             "_draw_free_trials": lambda path: files[path.name], "_times": lambda d: {}})
        text = "".join(fr.mask_test(Path("/nonexistent")))
        for part in ("| strategy | root seed | `authors_at_e97aea1` | `authors_at_e97aea1_mask_1_5` | "
                     "`authors_at_e97aea1_rule_of_0db6241` |",
                     "| large | 1 | 750 (10; varying) | 750 (10; varying) | - |",
                     "| small | 1 | 100 (0; identical) | 100 (0; identical) | - |",
                     "| 1 | 3.00 | 3.00 | - |",
                     "The paper's Env 4 means: small 995, medium 2616, large 3752.35, multiscale 780",
                     "`authors_at_e97aea1_mask_1_5`: (a) 2 identical, so (a) did not hold; (b) 10 time-outs, so (b) "
                     "did not hold; (c) above 1.1 at 1 of 1 seeds, so (c) did not hold",
                     "(b) the large scale's time-outs between 25 and 55 of 20"):
            self.assertIn(part, text)
        self.assertNotIn("| 9 |", text)
        files.pop("history_mask")
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: None if stage == "history_mask" else stage})
        self.assertEqual(fr.mask_test(Path("/nonexistent")), [])


class MappingHours(unittest.TestCase):
    def test_the_verdict_adds_the_cells_matched_to_the_mask_tests_parts(self):
        from msnav import fidelity_report as fr
        cells, ratios = fr.mask_rows(Mask().cells("m4"))
        agreement = {"m4": [(1, 9, 2, 7), (2, 11, 4, 7)], "other": [(1, 15, 7, 8)]}
        a, b, c, d = fr.mapping_hours_verdict(cells, ratios, agreement, "m4")
        self.assertEqual((a, b, c), ((2, False), (10, False), (1, False)))
        self.assertEqual(d, (11, False))                           # 11 matched at seed 2, above 10
        self.assertEqual(fr.mapping_hours_verdict(cells, ratios, agreement, "m4", at_most=11)[3], (11, True))
        self.assertEqual(fr.mapping_hours_verdict(cells, ratios, {}, "m4")[3], (None, None))

    def test_the_section_sets_the_longer_mapping_beside_the_history_stage_at_its_seeds(self):
        from pathlib import Path
        import pandas as pd
        from msnav import fidelity_report as fr
        from msnav import stages
        base, longer = stages.HISTORY[0]["name"], stages.HISTORY_MAPPED_4H[0]["name"]
        # the paper's Env 1 medium mean (480) is whole: identical there matches; its small (1605.35) is not
        env1 = lambda v, seed, strategy, steps: mask_cell(v, seed, strategy, steps).assign(world="env1_open")  # noqa
        files = {"history": pd.concat([Mask().cells(base, 1), Mask().cells(base, 2),
                                       env1(base, 1, "medium", [480] * 20)]),
                 "history_mapped_4h": pd.concat([Mask().cells(longer, 1), env1(longer, 1, "medium", [470] * 19 + [490]),
                                                 env1(longer, 1, "small", [1600] * 20)])}
        claims = {"at_limit": {base: {1: "c1", 2: "c2"}, longer: {1: "c3"}}}
        seen = {}
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: Path(stage),
                             "_draw_free_trials": lambda path: files[path.name], "_times": lambda d: {},
                             "_claims_of": lambda where, kind, st: claims,
                             "exp1_section": lambda c, order: seen.setdefault("claims", (c, order)) and "CLAIMS",
                             "exp1_means": lambda c, order: "MEANS"})
        text = "".join(fr.mapping_hours_test(Path("/nonexistent")))
        self.assertEqual(seen["claims"], ({base: {1: "c1"}, longer: {1: "c3"}}, [base, longer]))  # seed 2: not run
        for part in ("CLAIMS", "MEANS", f"beside `{base}`, the history stage's 3 h + 3 h, at root seeds 1,",
                     # base at seed 1: Env 4 small and multiscale identical where whole (2), Env 4 medium and
                     # large varying (large's paper mean is not whole: 1 match), Env 1 medium identical (1),
                     # and the other 10 cells of the paper, absent, not counted
                     f"| `{base}` | 1 | 4 | 3 |", f"| `{longer}` | 1 | 3 | 2 |",
                     "(a) at most 1 of the 3 Env 4 small, medium and multiscale cells identical: 2, so (a) did not",
                     "(d) at most 10 of the paper's cells matched at every seed: at most 3, so (d) held"):
            self.assertIn(part, text)
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: None if stage == "history" else stage})
        self.assertEqual(fr.mapping_hours_test(Path("/nonexistent")), [])


class MappingReplication(unittest.TestCase):
    def trials(self):
        import pandas as pd
        longer = lambda seed: pd.concat([  # noqa: E731
            mask_cell("m4", seed, "small", [100] * 20),                                     # identical
            mask_cell("m4", seed, "medium", [200] * 19 + [260]),
            mask_cell("m4", seed, "large", [1000] * 5 + [500] * 15, timed_out=range(5)),    # 5 time-outs
            mask_cell("m4", seed, "multiscale", [300] * 19 + [310])])                       # varying: 300.5
        return pd.concat([Mask().cells("m3", 4), Mask().cells("m3", 5), longer(4), longer(5)], ignore_index=True)

    def test_rows_read_each_seeds_time_outs_ratio_identical_cells_and_matches(self):
        from msnav import fidelity_report as fr
        rows = fr.mapping_replication_rows(self.trials(), "m3", "m4")
        self.assertEqual(sorted(rows), [4, 5])
        r = rows[4]
        self.assertEqual((r["timeouts"], r["identical"]), ({"m3": 10, "m4": 5}, {"m3": 2, "m4": 1}))
        self.assertAlmostEqual(r["ratio"]["m4"], 300.5 / 100)
        # Env 4 alone: small and large match under both; multiscale too under m3 (identical, whole)
        self.assertEqual(r["matched"], {"m3": 3, "m4": 2})

    def test_the_verdict_asks_the_four_parts(self):
        from msnav import fidelity_report as fr
        rows = fr.mapping_replication_rows(self.trials(), "m3", "m4")
        self.assertEqual(fr.mapping_replication_verdict(rows, "m3", "m4"),
                         [(2, False), (2, False), (2, True), (-1.0, True)])
        self.assertEqual(fr.mapping_replication_verdict(rows, "m3", "m4", fewer=2, ratio=2, identical=1, within=0.5),
                         [(2, True), (2, True), (2, False), (-1.0, False)])

    def test_the_pooled_counts_sum_the_seeds_both_mappings_ran(self):
        from msnav import fidelity_report as fr
        rows = {1: {"timeouts": {"a": 10, "b": 4}, "ratio": {"a": 2.0, "b": 1.1}},
                2: {"timeouts": {"a": 3, "b": 5}, "ratio": {"a": 1.05, "b": 3.0}},
                3: {"timeouts": {"a": 7, "b": 7}},                    # no multiscale row: not passed
                4: {"timeouts": {"a": 20}, "ratio": {"b": 0.5}}}      # b's large scale absent: not pooled
        self.assertEqual(fr.mapping_pooled(rows, "a", "b"),
                         {"timeouts": (20, 16), "trials": 60, "fewer": 1, "more": 1, "passed": (1, 2)})

    def test_the_section_tables_the_seeds_and_says_the_verdict(self):
        from pathlib import Path
        from msnav import fidelity_report as fr
        from msnav import stages
        t = self.trials().replace({"variant": {"m3": stages.HISTORY[0]["name"],
                                               "m4": stages.HISTORY_MAPPED_4H[0]["name"]}})
        more = lambda results, kind, stage: Path(stage) if stage.endswith("_more") else None  # noqa: E731
        patch_all(self, fr, {"merged_file": more,
                             "_draw_free_trials": lambda path: t, "_times": lambda d: {},
                             "_claims_of": lambda where, kind, st: {}, "exp1_section": lambda c, order: "",
                             "exp1_means": lambda c, order: ""})
        text = "".join(fr.mapping_hours_replication(Path("/nonexistent")))
        for part in ("| root seed | large t/o, 3 h | large t/o, 4 h | ratio, 3 h | ratio, 4 h | identical, 3 h |",
                     "| 4 | 10 | 5 | 3.00 | 3.00 | 2 | 1 | 3 | 2 |",      # 300.5 / 100 printed to hundredths
                     "at root seeds 4, 5, new to both",
                     "at 2, so (R1) did not hold", "4 h minus 3 h is -1.00, so (R4) held",
                     # without the first test's files, pooled over the replication's seeds alone
                     "Over both tests' seeds (4, 5): the large scale's Env 4 time-outs are 20 of 40 under 3 h and 10"):
            self.assertIn(part, text)
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: None})
        self.assertEqual(fr.mapping_hours_replication(Path("/nonexistent")), [])


class MappingLength(unittest.TestCase):
    def test_time_outs_count_each_trials_last_attempt_in_env4(self):
        import pandas as pd
        from msnav import fidelity_report as fr
        t = pd.concat([mask_cell("a", 1, "large", [900] * 3 + [100] * 17, timed_out=range(3)),
                       mask_cell("a", 1, "small", [900] * 5 + [100] * 15, timed_out=range(5)).assign(world="env1_open"),
                       whole_rows("a", 1, "env4_occluded_goal", "multiscale", [100] * 20,
                                  attempts={0: [(900, False), (100, True)]})])
        t["timed_out"] = t.timed_out.fillna(~t.reached_goal).astype(bool)
        # the Env 1 cell is not counted; the multiscale trial that timed out once, then reached it, counts once
        cells, _ = fr.mask_rows(t[t.world == "env4_occluded_goal"])
        self.assertEqual(fr.probe_timeouts(cells), {("a", 1, "large"): 3, ("a", 1, "multiscale"): 0})

    def test_the_verdict_pools_the_seeds_and_counts_those_no_worse(self):
        from msnav import fidelity_report as fr
        timeouts = {("4", 1, "large"): 10, ("6", 1, "large"): 4, ("4", 2, "large"): 3, ("6", 2, "large"): 5,
                    ("4", 1, "multiscale"): 2, ("6", 1, "multiscale"): 2}        # seed 2's multiscale: none
        self.assertEqual(fr.probe_verdict(timeouts, "4", "6", [1, 2]),
                         [((13, 9), True), (1, False), ((2, 2), False)])
        self.assertEqual(fr.probe_verdict(timeouts, "4", "6", [1, 2], at_least=1)[1], (1, True))

    def test_the_section_sets_the_three_mappings_side_by_side(self):
        from pathlib import Path
        import pandas as pd
        from msnav import fidelity_report as fr
        from msnav import stages
        v3, v4, v6 = (v[0]["name"] for v in (stages.HISTORY, stages.HISTORY_MAPPED_4H, stages.HISTORY_MAPPED_6H))
        large = lambda v, seed, n: mask_cell(v, seed, "large", [900] * n + [100] * (20 - n), timed_out=range(n))  # noqa
        files = {"history": large(v3, 1, 18), "history_mapped_4h": large(v4, 1, 12),
                 "history_mapped_4h_more": pd.concat([large(v3, 4, 20), large(v4, 4, 20)]),
                 "history_mapped_6h": pd.concat([large(v6, 1, 5), large(v6, 4, 19),
                                                 mask_cell(v6, 9, "multiscale", [663] * 20)])}
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: Path(stage),
                             "_draw_free_trials": lambda path: files[path.name], "_times": lambda d: {}})
        text = "".join(fr.mapping_length_probe(Path("/nonexistent")))
        for part in ("| root seed | large, 3 h | large, 4 h | large, 6 h | multiscale, 3 h |",
                     "| 1 | 18 | 12 | 5 | - | - | - | - | - |", "| 4 | 20 | 20 | 19 | - | - | - | - | - |",
                     "| 9 | - | - | - | - | - | 0 | 663 | yes |",        # seed 9: its multiscale cell alone
                     "The paper's Env 4 multiscale mean: 780.",
                     "6 h than under 4 h: 24 against 32, so (P1) held", "at 3, so (P2) did not hold"):
            self.assertIn(part, text)
        files.pop("history_mapped_6h")
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: None if stage.endswith("6h") else Path(stage)})
        self.assertEqual(fr.mapping_length_probe(Path("/nonexistent")), [])


class LastCommitMappingProbe(unittest.TestCase):
    def trials(self, short, longer):
        import pandas as pd
        six = lambda seed, steps, out=(): [  # noqa: E731
            mask_cell(longer, seed, "small", [1000] * 20), mask_cell(longer, seed, "medium", [1200] * 20),
            mask_cell(longer, seed, "large", [900] * 20), mask_cell(longer, seed, "multiscale", steps, timed_out=out)]
        return pd.concat([Mask().cells(short, 1), Mask().cells(short, 2)]      # ratio 3 at both, no t/o
                         + six(1, [800] * 20) + six(2, [5000] * 2 + [700] * 18, range(2)), ignore_index=True)

    def test_the_verdict_reads_time_outs_ratios_and_clean_seeds(self):
        from msnav import fidelity_report as fr
        cells, ratios = fr.mask_rows(self.trials("a", "b"))
        # b: seed 1 800 / 900 = 0.89 passes; seed 2 (10000 + 12600) / 20 = 1130 over 900 does not
        self.assertAlmostEqual(ratios[("b", 2)], 1130 / 900)
        self.assertEqual(fr.last_commit_probe_verdict(cells, ratios, "a", "b", [1, 2]),
                         [((0, 2), False), ((0, 1), True), (1, False)])
        self.assertEqual(fr.last_commit_probe_verdict(cells, ratios, "a", "b", [1, 2], clean=1)[2], (1, True))

    def test_the_section_counts_first_attempts(self):
        from pathlib import Path
        from msnav import fidelity_report as fr
        from msnav import stages
        short, longer = (v["name"] for v in stages.LAST_COMMIT_MAPPINGS)
        import pandas as pd
        t = self.trials(short, longer)
        t = pd.concat([t, t.head(1).assign(attempt=1, steps=1)], ignore_index=True)  # a replacement: not counted
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: Path(stage),
                             "_draw_free_trials": lambda path: t, "_times": lambda d: {}})
        text = "".join(fr.last_commit_mapping_probe(Path("/nonexistent")))
        for part in ("| 1 | 0 | 0 | 300 | 800 | 3.00 | 0.89 | yes |", "| 2 | 0 | 2 | 300 | 1130 | 3.00 | 1.26 | no |",
                     "The paper's Env 4 multiscale mean: 780.", "2 against 0, so (Q1) did not hold",
                     "at 1 against 0, so (Q2) held", "at 1, so (Q3) did not hold"):
            self.assertIn(part, text)
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: None})
        self.assertEqual(fr.last_commit_mapping_probe(Path("/nonexistent")), [])


class WorldsProbe(unittest.TestCase):
    def claims(self, env4, others=True):
        return {"env1_open": {"passes_ratio": others}, "env4_occluded_goal": {"passes_ratio": env4}}

    def test_the_verdict_counts_env4s_seeds_and_those_passing_everywhere(self):
        from msnav import fidelity_report as fr
        per_seed = {1: self.claims(True), 2: self.claims(True, others=False), 3: self.claims(False)}
        self.assertEqual(fr.worlds_probe_verdict(per_seed), [(2, True), (1, True)])
        self.assertEqual(fr.worlds_probe_verdict(per_seed, env4=3, every=2), [(2, False), (1, False)])

    def test_the_section_sets_the_loops_studys_rows_beside_at_the_probes_seeds(self):
        from pathlib import Path
        from msnav import fidelity_report as fr
        from msnav import stages
        short, longer = (v["name"] for v in stages.LAST_COMMIT_MAPPINGS)
        seen = {}
        mine = {"at_limit": {longer: {1: self.claims(True), 2: self.claims(False)}}}
        loops = {"at_limit": {short: {1: self.claims(False), 2: self.claims(False), 3: self.claims(True)}}}
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: Path(stage), "_times": lambda d: {},
                             "_claims_of": lambda where, kind, st: loops if where.name == "loops" else mine,
                             "exp1_section": lambda c, order: seen.setdefault("claims", (c, order)) and "",
                             "exp1_means": lambda c, order: ""})
        text = "".join(fr.last_commit_worlds_probe(Path("/results")))
        self.assertEqual(seen["claims"][1], [short, longer])
        self.assertEqual(sorted(seen["claims"][0][short]), [1, 2])          # the loops study's seed 3: not run here
        self.assertIn("at 1, so (W1) did not hold", text)
        self.assertIn("at 1, so (W2) held", text)
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: None})
        self.assertEqual(fr.last_commit_worlds_probe(Path("/results")), [])


class Landing(unittest.TestCase):
    def test_the_verdict_ranks_the_shares_and_pools_the_ends_before_crossings(self):
        from msnav import fidelity_report as fr
        # shares 0, 0.1, 0.5 against trials out per escape 0, 0.02, 0.5: rho 1; before-crossing
        # ends at the last two mappings: 6 of 10 round against 55 of 200 (27.5%): 2.2 times
        rows = [(0, 100, 0, 0, 0.0), (10, 100, 2, 4, 0.02), (50, 100, 4, 6, 0.5)]
        rho, a, (before, sampled), b = fr.landing_verdict(rows)
        self.assertAlmostEqual(rho, 1.0)
        self.assertTrue(a)
        self.assertAlmostEqual(before, 0.6)
        self.assertAlmostEqual(sampled, 0.3)
        self.assertTrue(b)
        self.assertFalse(fr.landing_verdict(rows, factor=2.5)[3])
        self.assertIsNone(fr.landing_verdict([(0, 100, 0, 0, 0.0)] * 3)[3])   # no such ends
        self.assertFalse(fr.landing_verdict([(0, 100, 0, 0, 0.0)] * 3)[1])    # a constant share: no rho

    def test_the_section_counts_the_flows_that_get_round_beside_the_trials_out(self):
        from pathlib import Path
        from msnav import fidelity_report as fr
        world = wall_world()                                     # the start's side: y > x
        on, off = made_flow("held", (-5.0, 5.0)), made_flow("no valid heading", (5.0, -5.0))
        stuck = made_flow("no valid heading", (-5.0, 5.0))      # stopped on the start's side
        # trial k of two: out if k < `out`; trial 0 crossed while exploring
        es = lambda out, escapes: [(0, k, 100, k >= out, k < out, (100, escapes[k], None), None, k == 0)  # noqa: E731
                                   for k in range(len(escapes))]
        by_seed = {1: es(0, [30, 20]), 2: es(1, [5, 15]), 3: es(2, [1, 3])}   # out per escape 0, 1/20, 2/4
        landing = {"a": {1: (3.0, 50, [on] * 3 + [stuck], []), 2: (4.0, 30, [on] * 3 + [off], [off, stuck])},
                   "b": {3: (5.0, 9, [on, off, off, off], [off, off])}}
        goal = made_flow("goal", (5.0, -5.0))
        exploring = {"a": {1: (3.0, 50, [on, on, off, goal], []), 2: (4.0, 30, [off] * 4, [goal, goal])},
                     "b": {3: (5.0, 9, [off, off, off, off], [off, goal])}}
        patches = {"merged_file": lambda *a: Path("x.h5"), "_escape_rates": lambda path: (by_seed, world),
                   "LEARNING_STAGES": ("a", "b"), "_map_reading_files": lambda results, stage: (stage, "nets"),
                   "_landing_flows": lambda path, nets, frozen, explore: (exploring if explore else landing)[path],
                   "LANDING_FLOWS": 2,
                   "_first_predictions": lambda path, other: {1: (0.01, 0.4), 2: (0.02, 0.5), 3: (0.5, 0.6)}}
        patch_all(self, fr, patches)
        text = "".join(fr.landing_test(Path("/nonexistent")))
        self.assertIn("| 1 | 0 of 2 | 0.0 | 3.0 | 50 | 4 | 0 "
                      "| 0.0% | 1 | 0 | 0 | 0 | - | 0 | 0 | 1.0% | 40.0% |", text)
        self.assertIn("| 2 | 1 of 2 | 5.0 | 4.0 | 30 | 4 | 1 "
                      "| 25.0% | 0 | 1 | 2 | 1 | 50.0% | 1 | 1 | 2.0% | 50.0% |", text)
        self.assertIn("| 3 | 2 of 2 | 50.0 | 5.0 | 9 | 4 | 3 "
                      "| 75.0% | 0 | 1 | 2 | 2 | 100.0% | 0 | 1 | 50.0% | 60.0% |", text)
        self.assertIn("it is 1.00, so (a) held", text)
        # pooled over seeds 2 and 3: 3 of 4 before-crossing flows round against 4 of 8 sampled
        self.assertIn("75.0% against 50.0%, so (b) did not hold", text)
        text = "".join(fr.exploring_flow_test(Path("/nonexistent")))
        # seed 1: 2 of 4 round, 1 in the goal; beside the landing test's 0 of 4
        self.assertIn("| 1 | 0 of 2 | 0.0 | 4 | 2 | 50.0% | 25.0% | 0.0% | 0 | 0 | - | - | - |", text)
        self.assertIn("| 2 | 1 of 2 | 5.0 | 4 | 4 | 100.0% | 0.0% | 25.0% "
                      "| 2 | 2 | 100.0% | 100.0% | 50.0% |", text)
        self.assertIn("| 3 | 2 of 2 | 50.0 | 4 | 4 | 100.0% | 0.0% | 75.0% "
                      "| 2 | 2 | 100.0% | 50.0% | 100.0% |", text)
        self.assertIn("it is 0.87, so (a) held", text)          # shares 0.5, 1, 1 against 0, 0.05, 0.5
        self.assertIn("100.0% against 100.0%, so (b) did not hold", text)


class FlowCache(unittest.TestCase):
    def test_a_result_is_recomputed_only_when_a_file_or_an_argument_changes(self):
        import tempfile
        from pathlib import Path
        from msnav import fidelity_report as fr
        calls = []

        def flows(path, nets_path, starts="start"):
            calls.append(starts)
            return {1: (Path(path).read_text(), starts)}

        with tempfile.TemporaryDirectory() as d:
            path, nets = Path(d) / "a.h5", Path(d) / "a_networks.h5"
            path.write_text("one")
            nets.write_text("nets")
            self.assertEqual(fr.disk_cached(flows)(str(path), str(nets)), {1: ("one", "start")})
            again = fr.disk_cached(flows)                        # a new run: its memory is empty
            self.assertEqual(again(str(path), str(nets)), {1: ("one", "start")})
            self.assertEqual(calls, ["start"])                   # read back from the disk
            self.assertEqual(again(str(path), str(nets), "basin"), {1: ("one", "basin")})
            path.write_text("two")                               # the same name, other contents
            self.assertEqual(fr.disk_cached(flows)(str(path), str(nets)), {1: ("two", "start")})
            self.assertEqual(calls, ["start", "basin", "start"])
            self.assertEqual(len(list((Path(d) / fr.FLOW_CACHE).glob("*.pkl"))), 3)
            self.assertEqual(list((Path(d) / fr.FLOW_CACHE).glob("*.part")), [])
        self.assertNotEqual(fr.content_key([], "a", "b"), fr.content_key([], "ab"))

    def test_the_keys_code_is_read_once_as_the_module_is_imported(self):
        from unittest import mock
        from msnav import fidelity_report as fr
        sealed = {f: f.seal() for f in (fr._point_flows, fr._landing_flows)}
        self.assertIn(fr._landing_flows.seal, fr._CACHED)
        with mock.patch.object(fr, "code_closure", side_effect=AssertionError("read again")):
            for f, code in sealed.items():
                self.assertIs(f.seal(), code)                    # not read again from the disk

    def test_the_code_closure_follows_names_into_the_modules_and_reads_constants(self):
        import inspect
        from unittest import mock
        from msnav import fidelity_report as fr, fidelity_why as why
        modules = (fr, why)
        text = fr.code_closure(fr._escape_flows.cached, modules)
        for reached in (why.escape_ends, why.static_flow, why.ranges_at, fr._flow_trials, fr._FlowTrial):
            self.assertIn(inspect.getsource(reached), text)
        self.assertNotIn(inspect.getsource(why.trough), text)            # not reached from the flows
        self.assertIn("msnav.fidelity_why.BODY_RADIUS_M = 0.1675", text)  # a constant static_flow reads
        self.assertIn(repr(why.static_flow.__defaults__), text)          # its defaults (FLOW_TAIL)
        self.assertEqual(text, fr.code_closure(fr._escape_flows.cached, modules))   # no addresses
        with mock.patch.object(why, "BODY_RADIUS_M", 0.2):
            self.assertNotEqual(fr.code_closure(fr._escape_flows.cached, modules), text)
        with mock.patch.object(why, "trough", lambda: None):              # an unrelated change
            self.assertEqual(fr.code_closure(fr._escape_flows.cached, modules), text)

    def test_the_cache_key_covers_the_code_that_reads_the_files(self):
        import inspect
        from msnav import fidelity_report as fr, networks, results
        sealed = fr._landing_flows.seal()
        for reached in (results.load, results.Results, networks.load_networks, networks.Networks):
            self.assertIn(inspect.getsource(reached), sealed)


class TrialLearning(unittest.TestCase):
    def test_each_seed_counts_the_trials_that_reached_the_goal_in_each_table(self):
        import pandas as pd
        from msnav import fidelity_report as fr
        on = pd.DataFrame({"root_seed": [1, 1, 1, 2], "timed_out": [False, True, True, False],
                           "steps": [100, 400, 400, 50]})
        off = pd.DataFrame({"root_seed": [1, 1, 3], "timed_out": [True, True, False], "steps": [400, 400, 70]})
        got = fr.reached_by_seed(on, off)
        self.assertEqual(list(got), [1, 2, 3])
        self.assertEqual(got[1], ((1, 3, 300.0), (0, 2, 400.0)))
        self.assertEqual(got[2][0], (1, 1, 50.0))
        self.assertEqual(got[2][1][:2], (0, 0))                  # seed 2 not in the second table
        self.assertTrue(np.isnan(got[2][1][2]))
        self.assertEqual(got[3], ((0, 0, got[3][0][2]), (1, 1, 70.0)))
        table, reached = fr._reached_table({"on": on, "off": off})
        self.assertEqual(reached, {"on": 2, "off": 1})
        # the last row: every trial of each table, 2 of 4 (mean 237.5 -> 238) and 1 of 3 (290)
        self.assertEqual(table.strip().splitlines()[-1], "| all | 2 of 4 | 238 | 1 of 3 | 290 |")
        self.assertIn("| 2 | 1 of 1 | 50 | 0 of 0 | - |", table)


class UnfinishedStage(unittest.TestCase):
    def test_a_stage_with_journals_and_no_finished_seed_is_running_not_unrun(self):
        import tempfile
        from msnav import fidelity_report as fr
        with tempfile.TemporaryDirectory() as tmp:
            results = Path(tmp)
            text = "".join(fr._tables_beside(results, "replay_final", "final", {"path_efficiency": []},
                                             ["path_efficiency"]))
            self.assertIn("not run yet (`scripts/fidelity --stage replay_final --only path_efficiency`)", text)
            (results / "exp2_replay_final.shard-0-of-3.h5.journal").touch()     # the other experiment's
            text = "".join(fr._tables_beside(results, "replay_final", "final", {"path_efficiency": []},
                                             ["path_efficiency"]))
            self.assertIn("not run yet", text)
            (results / "exp1_replay_final.shard-1-of-3.h5.journal").touch()
            text = "".join(fr._tables_beside(results, "replay_final", "final", {"path_efficiency": []},
                                             ["path_efficiency"]))
            self.assertIn("running, no root seed finished yet", text)
            self.assertNotIn("not run yet", text)


class ReplayAtFullSize(unittest.TestCase):
    def test_policy_learning_asks_that_no_seed_holds_all_four(self):
        from msnav import fidelity_report as fr

        def seed(lowest=True, anova=True, tukey=True, order=True):
            return {"passes_lowest": lowest, "passes_anova": anova, "passes_tukey": tukey, "passes_order": order}
        claims = {"default": {1: seed()}, "authors_code": {1: seed()},
                  "default_with_trajectory_replay": {1: seed(order=False), 2: seed(anova=False)},
                  "authors_with_trajectory_replay": {1: seed(lowest=False)}}
        self.assertTrue(fr.replay_full_verdict("policy_learning", claims))   # the bases may hold them
        claims["authors_with_trajectory_replay"][2] = seed()
        self.assertFalse(fr.replay_full_verdict("policy_learning", claims))
        del claims["authors_code"]
        self.assertIsNone(fr.replay_full_verdict("policy_learning", claims))

    def test_path_efficiency_also_asks_more_exploring_than_the_base_at_every_seed(self):
        from msnav import fidelity_report as fr

        def world(multi, ratio=False, sd=True):
            return {"passes_ratio": ratio, "passes_sd": sd, "exploring": {"single": 0.5, "multiscale": multi}}

        def seed(*shares, passing=False):   # one world per share; the median is the middle one
            return {f"env{i}": world(x, ratio=passing) for i, x in enumerate(shares, 1)}
        claims = {"default": {1: seed(0.1, 0.2, 0.9), 2: seed(0.1, 0.1, 0.1)},
                  "authors_code": {1: seed(0.2, 0.2, 0.2), 2: seed(0.2, 0.2, 0.2)},
                  "default_with_trajectory_replay": {1: seed(0.0, 0.3, 0.3), 2: seed(0.5, 0.6, 0.0)},
                  "authors_with_trajectory_replay": {1: seed(0.6, 0.6, 0.6), 2: seed(0.3, 0.3, 0.3)}}
        self.assertEqual(fr._median_multi_exploring(claims["default"][1]), 0.2)
        self.assertTrue(fr.replay_full_verdict("path_efficiency", claims))
        claims["default_with_trajectory_replay"][1] = seed(0.0, 0.2, 0.3)   # at the base's median: not above
        self.assertFalse(fr.replay_full_verdict("path_efficiency", claims))
        claims["default_with_trajectory_replay"][1] = seed(0.9, 0.9, 0.9, passing=True)   # every world passes
        self.assertFalse(fr.replay_full_verdict("path_efficiency", claims))
        claims["default_with_trajectory_replay"][1] = seed(0.9, 0.9, 0.9)
        claims["default_with_trajectory_replay"][3] = seed(0.9, 0.9, 0.9)   # no base at seed 3
        self.assertFalse(fr.replay_full_verdict("path_efficiency", claims))


class CodeHistory(unittest.TestCase):
    def test_between_takes_either_order_and_the_ends(self):
        from msnav import fidelity_report as fr
        self.assertTrue(fr.between(2.0, 1.0, 3.0))
        self.assertTrue(fr.between(2.0, 3.0, 1.0))
        self.assertTrue(fr.between(3.0, 1.0, 3.0))
        self.assertFalse(fr.between(0.5, 1.0, 3.0))
        self.assertFalse(fr.between(3.5, 3.0, 1.0))

    def test_the_section_counts_the_seeds_where_the_papers_mean_lies_between_the_versions(self):
        from msnav import fidelity_report as fr
        from msnav import paper
        (_, after), (_, before) = fr.CODE_VERSIONS
        p = paper.POLICY_MEANS

        def at(factor):   # every strategy's mean as that factor of the paper's
            return {"means": {s: p[s] * factor for s in p}}
        views = {"at_limit": {after: {1: at(2.0), 2: at(2.0), 3: at(0.9)},
                              before: {1: at(0.5), 2: at(1.5), 3: at(0.8), 4: at(0.5)}},   # seed 4: one version only
                 "successes": {after: {1: at(1.0)}, before: {1: at(0.5)}}}
        saved = fr._claims_of
        fr._claims_of = lambda results, kind, stages: views
        try:
            text = "".join(fr.code_history_section(Path("unused")))
            fr._claims_of = lambda results, kind, stages: {"at_limit": {after: views["at_limit"][after]}}
            self.assertEqual(fr.code_history_section(Path("unused")), [])   # one version alone: no section
        finally:
            fr._claims_of = saved
        rows = [line for line in text.splitlines() if line.startswith("| time-outs") or line.startswith("| successes")]
        self.assertEqual(len(rows), 8)
        self.assertTrue(all(r.endswith("| 1 of 3 |") for r in rows[:4]), rows)   # seed 1 alone between
        self.assertTrue(all(r.endswith("| 1 of 1 |") for r in rows[4:]), rows)   # the paper's mean at an end



class HistoryTest(unittest.TestCase):
    def test_the_question_asks_both_claims_in_every_world_at_every_seed(self):
        from msnav import fidelity_report as fr

        def seed(**fails):
            return {w: {"passes_ratio": not fails.get(f"ratio_{w}"), "passes_sd": not fails.get(f"sd_{w}")}
                    for w in ("env1", "env4")}
        self.assertTrue(fr.history_verdict({1: seed(), 2: seed()}))
        self.assertFalse(fr.history_verdict({1: seed(), 2: seed(ratio_env4=True)}))
        self.assertFalse(fr.history_verdict({1: seed(sd_env1=True), 2: seed()}))
        self.assertIsNone(fr.history_verdict({}))


class MappingCurve(unittest.TestCase):
    def nets(self, lengths=(1, 2, 8, 12), seeds=(1, 2), change=None, adjacency=None):
        """curve_networks' rows: the weights change 0.1 / h per hour and the adjacency norm is
        10 h, unless `change` or `adjacency` (hours, seed) -> value says otherwise."""
        change, adjacency = change or {}, adjacency or {}
        return {(h, s): {"pace": 16000.0, "scales": {"small": {
            "change": None if h == lengths[0] else change.get((h, s), 0.1 / h),
            "adjacency": adjacency.get((h, s), 10.0 * h)}}} for h in lengths for s in seeds}

    def test_the_pace_bound_gives_the_code_each_turn_at_its_rate_and_two_ticks_more(self):
        import math
        from msnav import fidelity_report as fr
        # 10 steps heading 0, a 30 deg turn, 10 steps heading 30 deg (a drift of 0.001 rad is no turn),
        # in 20 x 0.192 s of driving and 0.4 s of turning
        headings = [0.0] * 9 + [0.001] + [math.pi / 6] * 10
        pace, bound, turns = fr.exploring_pace(headings, 20 * 0.192 + 0.4)
        self.assertEqual(turns, 1)
        self.assertAlmostEqual(pace, 3600 * 20 / 4.24)
        rate = 2 * 0.031 * 8 / 0.271756                   # 1.825 rad/s at 8 rad/s
        turned = math.pi / 6 - 0.001 - math.radians(0.25)  # the angle less the tolerance, at 1.825 rad/s
        self.assertAlmostEqual(bound, 3600 * 20 / (20 * 0.192 + turned / rate + 0.192))
        self.assertLess(bound, pace)                       # msnav's 0.4 s turn is under the code's 0.47 s
        # a turn across +-pi is the short way round: 0.083 rad, not 6.2
        _, across, n = fr.exploring_pace([3.1, -3.1], 0.384)
        self.assertEqual(n, 1)
        self.assertAlmostEqual(across, 3600 * 2 / (2 * 0.192 + (2 * math.pi - 6.2 - math.radians(0.25)) / rate + 0.192))

    def test_the_weight_change_is_relative_to_the_longer_mapping_and_per_hour(self):
        from msnav import fidelity_report as fr
        self.assertAlmostEqual(fr.weight_change([[0, 0]], [[3, 4]], 4), 0.25)   # |(3, 4)| / 5 / 4 h
        self.assertAlmostEqual(fr.weight_change([[3, 0]], [[3, 4]], 2), 0.4)    # 4 / 5 / 2 h

    def test_the_verdict_reads_the_four_parts(self):
        from msnav import fidelity_report as fr
        timeouts = {1: 50, 2: 40, 3: 30, 4: 25, 6: 20, 8: 10, 12: 5}
        passed = {1: 0, 2: 1, 3: 0, 4: 1, 6: 3, 8: 3, 12: 4}
        self.assertEqual(fr.curve_verdict(timeouts, passed, self.nets()), [True, True, True, True])
        self.assertEqual(fr.curve_verdict({**timeouts, 12: 30}, passed, self.nets())[0], False)  # not below 3 h's
        self.assertEqual(fr.curve_verdict({**timeouts, 2: 20}, passed, self.nets())[0], False)   # not above 6 h's
        self.assertEqual(fr.curve_verdict(timeouts, {**passed, 8: 2}, self.nets())[1], False)
        self.assertEqual(fr.curve_verdict(timeouts, {**passed, 1: 2}, self.nets())[1], False)
        # seed 2's small scale changes 0.06 / h from 8 to 12 h, more than 0.05 from 1 to 2 h
        self.assertEqual(fr.curve_verdict(timeouts, passed, self.nets(change={(12, 2): 0.06}))[2:], [False, True])
        self.assertEqual(fr.curve_verdict(timeouts, passed, self.nets(adjacency={(12, 1): 80.0}))[2:],
                         [True, False])                                      # 80 is not above 8 h's 80
        no_12 = {h: v for h, v in timeouts.items() if h != 12}
        self.assertEqual(fr.curve_verdict(no_12, passed, self.nets(lengths=(1, 2, 8))), [None, None, None, True])
        self.assertEqual(fr.curve_verdict(timeouts, passed, {}), [True, True, None, None])

    def test_the_section_reads_first_attempts_by_length_and_checks_the_probes_rows(self):
        from pathlib import Path
        import pandas as pd
        from msnav import fidelity_report as fr
        from msnav import stages
        names = {v["set"]["mapping.oja_hours"]: v["name"] for v in stages.LAST_COMMIT_CURVE}
        self.assertEqual(names[3.0], stages.LAST_COMMIT_MAPPINGS[0]["name"])
        self.assertEqual(names[6.0], stages.LAST_COMMIT_MAPPINGS[1]["name"])

        def cell(h, seed, multi, out=()):
            return [mask_cell(names[h], seed, "small", [1000] * 20), mask_cell(names[h], seed, "medium", [1200] * 20),
                    mask_cell(names[h], seed, "large", [900] * 20),
                    mask_cell(names[h], seed, "multiscale", multi, timed_out=out)]
        # 3 h: seed 1 times out twice (mean (2 x 5000 + 18 x 700) / 20 = 1130, ratio 1.26); 6 h: 800, ratio 0.89
        t = pd.concat(cell(3, 1, [5000] * 2 + [700] * 18, range(2)) + cell(3, 2, [800] * 20)
                      + cell(6, 1, [800] * 20) + cell(6, 2, [800] * 20), ignore_index=True)
        probe = t.copy()
        t = pd.concat([t, t.head(1).assign(attempt=1, steps=1)], ignore_index=True)   # a replacement: not counted
        files = {"history_mapping_curve": t, "history_last_commit_6h": probe}
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: Path(stage) if stage in files else None,
                             "_draw_free_trials": lambda path: files[str(path)], "_times": lambda d: {}})
        text = "".join(fr.mapping_curve(Path("/nonexistent")))
        for part in ("| 3 | 2 of 40 | 1 | 1 | 1.07 (0.89-1.26) | 965 (800-1130) | 0 | 0 | 0 |",
                     "| 6 | 0 of 40 | 2 | 2 | 0.89 (0.89-0.89) | 800 (800-800) | 0 | 0 | 0 |",
                     "root seeds 1, 2", "320 first attempts here, 320 there, every one with the same steps",
                     "so (M1) could not be asked", "(M3) could not be asked"):
            self.assertIn(part, text)
        self.assertNotIn("The networks", text)                             # no network file here
        files["history_last_commit_6h"] = probe.assign(steps=probe.steps + 1)
        self.assertIn("not the same steps", "".join(fr.mapping_curve(Path("/nonexistent"))))
        files.pop("history_mapping_curve")
        self.assertEqual(fr.mapping_curve(Path("/nonexistent")), [])

    def test_the_stage_changes_the_mapping_alone_and_keeps_the_probes_names(self):
        """The curve: the history study, tracked (its networks not), the probe's name, seeds and
        size, and the last commit's profile with each length for both phases and nothing else;
        MODEL.md's 3 h under the probe's own name, so its rows are the probe's."""
        import tempfile
        fid = load_fidelity_script()
        st = fid.STAGES["history_mapping_curve"]
        self.assertEqual((st.tracked, st.paths, st.networks, st.name, st.seeds),
                         (True, False, True, "final", stages.LAST_COMMIT_PROBE_SEEDS))
        self.assertIn(("history/exp1_history_mapping_curve_networks.h5", "history_mapping_curve"),
                      stages.untracked_files())
        self.assertNotIn(("history/exp1_history_mapping_curve.h5", "history_mapping_curve"), stages.untracked_files())
        variants = fid.stage_variants("path_efficiency", "history_mapping_curve")
        self.assertEqual([v["set"]["mapping.oja_hours"] for v in variants], [1, 2, 3, 4, 6, 8, 12])
        base = stages.LOOP_DETECTOR[0]["set"]
        for v in variants:
            h = v["set"]["mapping.oja_hours"]
            self.assertEqual(v["set"], {**base, "mapping.oja_hours": h, "mapping.adjacency_hours": h})
        self.assertEqual([v["name"] for v in variants if v["set"]["mapping.oja_hours"] in (3, 6)],
                         [v["name"] for v in stages.LAST_COMMIT_MAPPINGS])
        with tempfile.TemporaryDirectory() as tmp:
            fid.EXPERIMENTS = Path(tmp)
            fid.use_study(Path(tmp))
            probe = yaml.safe_load(fid.write_stage("history_last_commit_6h", "path_efficiency", [1],
                                                   stages.LAST_COMMIT_MAPPINGS).read_text())
            path = fid.write_stage("history_mapping_curve", "path_efficiency", [1], variants)
            doc = yaml.safe_load(path.read_text())
            self.assertEqual({k: v for k, v in doc.items() if k not in ("output", "variants")},
                             {k: v for k, v in probe.items() if k not in ("output", "variants")})
            msnav = os.environ.get("MSNAV_BIN")
            if msnav:   # every key resolves, and the 3 h variant's mapping is MODEL.md's
                out = subprocess.run([msnav, "config", str(path)], capture_output=True, text=True)
                self.assertEqual(out.returncode, 0, out.stderr)
                self.assertIn("oja_hours: 12", out.stdout)

    def test_the_networks_table_reads_each_lengths_medians_over_the_seeds(self):
        import tempfile
        from pathlib import Path
        from msnav import fidelity_report as fr
        nets = self.nets(lengths=(3, 6))
        nets[(6, 2)] = {"pace": 17000.0, "bound": 17500.0, "turns": 9,
                        "scales": {"small": {"change": 0.02, "adjacency": 70.0}}}
        for (h, s), row in nets.items():
            row.setdefault("bound", 15000.0)
        t = LastCommitMappingProbe().trials(*(v["name"] for v in stages.LAST_COMMIT_MAPPINGS))
        with tempfile.TemporaryDirectory() as tmp:
            (Path(tmp) / "history").mkdir()
            (Path(tmp) / "history" / "exp1_history_mapping_curve_networks.h5").write_bytes(b"")
            patch_all(self, fr, {"merged_file": lambda results, kind, stage: Path(stage)
                                 if stage == "history_mapping_curve" else None,
                                 "_draw_free_trials": lambda path: t, "_times": lambda d: {},
                                 "curve_networks": lambda path: nets})
            text = "".join(fr.mapping_curve(Path(tmp)))
        # 3 h: no change row (the shortest), 30 norm at both seeds; 6 h: seed 1 0.1 / 6, seed 2 0.02
        self.assertIn("| 3 | 16000 (16000-16000) | 15000 (15000-15000) | 2 | - | 30 (30-30) |", text)
        self.assertIn("| 6 | 16500 (16000-17000) | 16250 (15000-17500) | 1 | 0.0183 (0.0167-0.0200) | 65 (60-70) |",
                      text)
        self.assertIn("(M4) held", text)


def patch_beside(test, fr, stage, mine, short, longer, singles=("large",)):
    """Patch the report to read `stage`'s trials and the probe's, Env 4 at root seeds 1 and 2:
    each variant's multiscale agent times out in the first (time-outs) of its 20 trials at each
    seed ({variant: (seed 1's, seed 2's)}; the probe's 3 h and 6 h: `short`, `longer`), at 5000
    steps, and reaches the goal in 700 in the rest; each of `singles` takes 900 (1000, 1200 for
    the small and medium scales). The files, by stage."""
    from pathlib import Path
    import pandas as pd
    steps = {"small": 1000, "medium": 1200, "large": 900}

    def cells(variants):
        return pd.concat([mask_cell(v, seed, s, [steps[s]] * 20) for v, outs in variants.items()
                          for seed in (1, 2) for s in singles]
                         + [mask_cell(v, seed, "multiscale", [5000] * out + [700] * (20 - out), timed_out=range(out))
                            for v, outs in variants.items() for seed, out in zip((1, 2), outs)], ignore_index=True)
    base3, base6 = (v["name"] for v in stages.LAST_COMMIT_MAPPINGS)
    files = {stage: cells(mine), "history_last_commit_6h": cells({base3: short, base6: longer})}
    patch_all(test, fr, {"merged_file": lambda results, kind, st: Path(st) if st in files else None,
                         "_draw_free_trials": lambda path: files[str(path)], "_times": lambda d: {}})
    return files


class AdjacencyStrength(unittest.TestCase):
    def test_the_variants_scale_the_curves_3_h_and_6_h_mappings_alone(self):
        from msnav import fidelity_report as fr
        doubled, halved = stages.ADJACENCY_STRENGTH
        base3, base6 = (v["name"] for v in stages.LAST_COMMIT_MAPPINGS)
        self.assertEqual(fr.strength_pairs(), [(doubled["name"], base3, 2.0), (halved["name"], base6, 0.5)])
        self.assertEqual(doubled["set"], {**stages.LOOP_DETECTOR[0]["set"], "params.r_pp": 2.0})
        self.assertEqual(halved["set"], {**stages.LAST_COMMIT_MAPPINGS[1]["set"], "params.r_pp": 0.5})
        fid = load_fidelity_script()
        st = fid.STAGES["history_adjacency_strength"]
        self.assertEqual((st.tracked, st.networks, st.name, st.seeds), (True, True, "final",
                                                                        stages.LAST_COMMIT_PROBE_SEEDS))
        self.assertEqual(fid.stage_variants("path_efficiency", "history_adjacency_strength"),
                         stages.ADJACENCY_STRENGTH)

    def test_scaled_exactly_wants_equal_fields_and_the_factor_bit_for_bit(self):
        from msnav import fidelity_report as fr
        from msnav.networks import ScaleNetwork
        a = np.array([[0.0, 0.3], [-0.1, 0.0]], dtype=np.float32)
        net = lambda w, k, j=0.0: ScaleNetwork("s", w_pb=np.float32(w) * np.ones((2, 3), np.float32),  # noqa: E731
                                               adjacency_a=np.float32(k) * a, adjacency_b=np.float32(k) * a + j,
                                               reward=np.zeros(2), reward_lasting=np.zeros(2), activity={})
        self.assertEqual(fr.scaled_exactly(net(1, 2), net(1, 1), 2.0), (True, True, 0.0))
        self.assertEqual(fr.scaled_exactly(net(1, 0.5), net(1, 1), 0.5), (True, True, 0.0))
        self.assertEqual(fr.scaled_exactly(net(2, 2), net(1, 1), 2.0), (False, True, 0.0))
        fields, exact, off = fr.scaled_exactly(net(1, 2, 1e-3), net(1, 1), 2.0)
        self.assertEqual((fields, exact), (True, False))
        self.assertAlmostEqual(off, 1e-3 / 0.6, delta=1e-6)   # 1e-3 off, over the largest weight 2 x 0.3

    def test_the_section_sets_the_doubled_and_halved_beside_the_probes_rows(self):
        from pathlib import Path
        from msnav import fidelity_report as fr
        (doubled, _, _), (halved, _, _) = fr.strength_pairs()
        # pooled multiscale time-outs: 3 h 20, 6 h 4, so halfway 12; doubled 6 (below), halved 10 (not above)
        files = patch_beside(self, fr, "history_adjacency_strength", {doubled: (6, 0), halved: (10, 0)},
                             (12, 8), (4, 0), singles=("small", "medium", "large"))
        text = "".join(fr.mapping_curve(Path("/nonexistent")) + fr.adjacency_strength_test(Path("/nonexistent")))
        # seed 1, 3 h: (12 x 5000 + 8 x 700) / 20 = 3280 over 900
        self.assertIn(f"| 1 | 12 | 6 | 10 | 4 | {3280 / 900:.2f} |", text)
        self.assertIn("| pooled | 20 | 6 | 10 | 4 |", text)
        for part in ("below halfway (12) between the 3 h and 6 h mappings' pooled multiscale time-outs (20 and 4): 6, "
                     "so (S2) held", "above it: 10, so (S3) did not hold", "(S1) could not be asked"):
            self.assertIn(part, text)
        files.pop("history_adjacency_strength")
        self.assertEqual(fr.adjacency_strength_test(Path("/nonexistent")), [])


class PhaseTest(unittest.TestCase):
    def test_the_variants_cross_the_two_phases_lengths(self):
        oja6, adjacency6 = stages.PHASE_LENGTHS
        base = stages.LOOP_DETECTOR[0]["set"]
        self.assertEqual(oja6["set"], {**base, "mapping.oja_hours": 6.0, "mapping.adjacency_hours": 3.0})
        self.assertEqual(adjacency6["set"], {**base, "mapping.oja_hours": 3.0, "mapping.adjacency_hours": 6.0})
        fid = load_fidelity_script()
        st = fid.STAGES["history_phase_lengths"]
        self.assertEqual((st.tracked, st.networks, st.name, st.seeds), (True, False, "final",
                                                                         stages.LAST_COMMIT_PROBE_SEEDS))
        self.assertEqual(fid.stage_variants("path_efficiency", "history_phase_lengths"), stages.PHASE_LENGTHS)

    def test_the_section_asks_which_side_of_halfway_each_falls(self):
        from pathlib import Path
        from msnav import fidelity_report as fr
        oja6, adjacency6 = (v["name"] for v in stages.PHASE_LENGTHS)
        short, longer = (v["name"] for v in stages.LAST_COMMIT_MAPPINGS)
        # 3 h 30, 6 h 10: halfway 20; 6 h of B 19 (below), 6 h of A 21 (above)
        files = patch_beside(self, fr, "history_phase_lengths", {adjacency6: (19, 0), oja6: (20, 1)}, (20, 10),
                             (10, 0))
        text = "".join(fr.phase_test(Path("/nonexistent")))
        self.assertIn("| pooled | 30 | 21 | 19 | 10 |", text)
        self.assertIn("| 2 | 10 | 1 | 0 | 0 |", text)
        self.assertIn("below halfway (20) between the 3 h and 6 h mappings' pooled multiscale time-outs (30 and 10): "
                      "19, so (F1) held; (F2) 6 h of A and 3 h of B above it: 21, so (F2) held", text)
        self.assertEqual(fr.halfway_verdict({short: 30, longer: 10, oja6: 20, adjacency6: 20}, adjacency6, oja6)[1],
                         [(20, False), (20, False)])                           # halfway itself is neither
        files.pop("history_phase_lengths")
        self.assertEqual(fr.phase_test(Path("/nonexistent")), [])


class CurveFlows(unittest.TestCase):
    def test_the_stage_runs_the_curves_mappings_trial_0_with_what_the_flows_read(self):
        fid = load_fidelity_script()
        st = fid.STAGES["history_curve_flows"]
        self.assertEqual((st.tracked, st.networks, st.paths, st.decisions, st.name, st.seeds),
                         (False, True, True, True, "final", stages.LAST_COMMIT_PROBE_SEEDS))
        self.assertEqual(st.sizes["path_efficiency"][0]["trials"], 1)
        self.assertEqual(st.sizes["path_efficiency"][1], {"resolution": 0.25})
        self.assertEqual(fid.stage_variants("path_efficiency", "history_curve_flows"), stages.LAST_COMMIT_CURVE)
        self.assertIn(("history/exp1_history_curve_flows.h5", "history_curve_flows"), stages.untracked_files())

    def test_the_seed_replication_runs_the_curves_3_and_12_h_mappings_again_at_new_seeds(self):
        fid = load_fidelity_script()
        st, first = fid.STAGES["history_curve_flows_more"], fid.STAGES["history_curve_flows"]
        self.assertEqual(st._replace(variants=first.variants, seeds=first.seeds, label=first.label), first)
        self.assertEqual(st.seeds, list(range(7, 13)))
        self.assertFalse(set(st.seeds) & set(first.seeds))
        hours = [v["set"]["mapping.oja_hours"] for v in fid.stage_variants("path_efficiency", "history_curve_flows_more")]
        self.assertEqual(hours, [3.0, 12.0])
        self.assertEqual(fid.stage_variants("path_efficiency", "history_curve_flows_more"),
                         [v for v in stages.LAST_COMMIT_CURVE if v["set"]["mapping.oja_hours"] in (3.0, 12.0)])
        self.assertIn(("history/exp1_history_curve_flows_more.h5", "history_curve_flows_more"),
                      stages.untracked_files())

    def test_the_escape_crossing_stage_maps_the_same_at_more_seeds(self):
        fid = load_fidelity_script()
        st, more = fid.STAGES["history_curve_flows_crossings"], fid.STAGES["history_curve_flows_more"]
        self.assertEqual(st._replace(seeds=more.seeds, label=more.label), more)
        self.assertEqual(st.seeds, list(range(13, 19)))
        self.assertFalse(set(st.seeds) & (set(more.seeds) | set(fid.STAGES["history_curve_flows"].seeds)))
        self.assertIn(("history/exp1_history_curve_flows_crossings.h5", "history_curve_flows_crossings"),
                      stages.untracked_files())

    def test_the_lead_trials_stage_runs_both_agents_at_every_flow_tests_mapping(self):
        fid = load_fidelity_script()
        st, curve = fid.STAGES["history_lead_trials"], fid.STAGES["history_curve_flows_more"]
        seeds = set(curve.seeds) | set(fid.STAGES["history_curve_flows"].seeds) | \
            set(fid.STAGES["history_curve_flows_crossings"].seeds)
        self.assertEqual(set(st.seeds), seeds)                     # every flow test's root seed, 1-18
        self.assertEqual((st.variants, st.name, st.study, st.decisions, st.paths), (curve.variants, curve.name,
                                                                                    curve.study, True, True))
        sizes, maps = st.sizes["path_efficiency"]
        self.assertEqual(sizes["strategies"], ["multiscale", stages.SMALL_MEDIUM])
        self.assertEqual((sizes["trials"], maps), (1, None))
        self.assertIn(("history/exp1_history_lead_trials.h5", "history_lead_trials"), stages.untracked_files())

    def test_the_world_leads_stage_runs_the_multiscale_agent_in_every_world_at_the_12h_worlds_seeds(self):
        fid = load_fidelity_script()
        st, lead = fid.STAGES["history_world_leads"], fid.STAGES["history_lead_trials"]
        self.assertEqual(st.seeds, [1, 2, 3])                   # the 12 h mapping in every world's seeds
        self.assertEqual((st.variants, st.name, st.study, st.paths, st.decisions), (lead.variants, lead.name,
                                                                                  lead.study, True, False))
        sizes, maps = st.sizes["path_efficiency"]
        self.assertEqual((sizes["strategies"], sizes["trials"], maps), (["multiscale"], 20, None))
        self.assertNotIn("worlds", sizes)                          # the paper's four
        names = lambda stage: {v["name"] for v in fid.stage_variants("path_efficiency", stage)}  # noqa: E731
        self.assertTrue(names("history_last_commit_12h_worlds") <= names("history_world_leads"))
        self.assertIn(("history/exp1_history_world_leads.h5", "history_world_leads"), stages.untracked_files())

    def test_the_flows_decisions_pool_every_lengths_timed_out_trial_0(self):
        import pandas as pd
        from msnav import fidelity_report as fr
        t = pd.DataFrame({"timed_out": [True, True, True, False, True, True],
                          "index": [0, 0, 0, 0, 1, 0], "attempt": [0, 0, 0, 0, 0, 1],
                          "steps": [13009, 13200, 12900, 500, 20000, 30000]})
        self.assertEqual(fr.pooled_flow_decisions(t, 10), 1300)   # median of 13009, 13200, 12900; a trial 1 and
        #                                                            a replacement left out

    def test_the_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        led = {1: 0, 2: 1, 3: 1, 4: 2, 12: 4}
        self.assertEqual(fr.curve_flow_verdict(led, 0.6), [True, True])
        self.assertEqual(fr.curve_flow_verdict({**led, 12: 3}, 0.6), [False, True])
        self.assertEqual(fr.curve_flow_verdict({**led, 2: 2}, 0.5), [False, False])   # 0.5 is not above 0.5
        self.assertEqual(fr.curve_flow_verdict({1: 0, 12: 6}, np.nan), [None, None])

    def test_the_section_counts_each_mappings_flows_beside_the_curves_first_attempts(self):
        from pathlib import Path
        import pandas as pd
        from msnav import fidelity_report as fr
        names = {v["set"]["mapping.oja_hours"]: v["name"] for v in stages.LAST_COMMIT_CURVE}
        goal, held = made_flow("goal", [5.0, -5.0]), made_flow("held", [-6.0, 6.0])
        # (variant, seed): (timed out, steps, drive, decisions, flows); 17 flows each
        flows = {(names[3.0], 1): (True, 13000, 0.4, 1300, [held] * 17),
                 (names[3.0], 2): (False, 900, 0.4, 1300, [goal] * 9 + [held] * 8),
                 (names[12.0], 1): (False, 700, 0.5, 1300, [goal] * 17),
                 (names[12.0], 2): (False, 650, 0.5, 1300, [goal] * 8 + [made_flow("no valid heading", [0, 0])] * 9)}
        curve = pd.concat([mask_cell(names[3.0], 1, "multiscale", [13000] * 20, timed_out=range(20)),
                           mask_cell(names[3.0], 2, "multiscale", [900] * 20, timed_out=range(5, 20)),
                           mask_cell(names[12.0], 1, "multiscale", [700] * 20),
                           mask_cell(names[12.0], 2, "multiscale", [651] + [650] * 19),
                           mask_cell(names[3.0], 1, "large", [1] * 20)], ignore_index=True)
        patch_all(self, fr, {"_map_reading_files": lambda results, stage: ("r", "n"),
                             "merged_file": lambda results, kind, stage: Path(stage),
                             "_curve_flows": lambda path, nets: flows,
                             "_draw_free_trials": lambda path: curve})
        text = "".join(fr.curve_flow_test(Path("/nonexistent")))
        self.assertIn("| 1 | 0 of 17 (0) | 17 of 17 (20) |", text)
        self.assertIn("| 2 | 9 of 17 (5) | 8 of 17 (20) |", text)
        # seed 2's 12 h trial 0 took 651 steps in the curve, 650 here: 3 of 4 the same
        self.assertIn("those of the curve's first attempt at 3 of 4 mappings", text)
        self.assertIn("| 3 | 1 | 1 | 9 of 34 | 5 | 0 | 25 |", text)
        self.assertIn("| 12 | 0 | 1 | 25 of 34 | 5 | 9 | 0 |", text)
        # flows reaching the goal 0, 9, 17, 8 against successes 0, 5, 20, 20: ranks 1 3 4 2 and 1 2 3.5 3.5,
        # deviations (-1.5, 0.5, 1.5, -0.5) and (-1.5, -0.5, 1, 1): rho = 3 / sqrt(5 x 4.5) = 0.63
        self.assertIn("it is 0.63, so (C2) held", text)
        self.assertIn("(C1) at least half the flows reach the goal at 4 or more of the seeds at 12 h (1)", text)
        self.assertIn("so (C1) could not be asked", text)                       # no 1 h or 2 h mappings here
        self.assertIn("pooled over the lengths (1300)", text)


class CurveFields(unittest.TestCase):
    def world(self):
        w = wall_world()          # the wall from (-3, -3) to (3, 3); the start's side is y > x
        w.goal = np.array([5.0, -5.0, 0.0])
        return w

    def test_the_way_round_goes_straight_where_it_clears_the_wall_and_by_the_nearer_end_where_not(self):
        import math
        from msnav import fidelity_why as why
        w = self.world()
        e = 3 * math.sqrt(2) + 0.5                      # each end 0.5 m beyond the wall's: +-(e, e) / sqrt(2)
        a, b = np.array([-e, -e]) / math.sqrt(2), np.array([e, e]) / math.sqrt(2)
        g = np.array([5.0, -5.0])
        via = lambda p, end: math.dist(p, end) + math.dist(end, g)  # noqa: E731
        # (-6, 2) to the goal crosses y = x at x = -1.1, on the wall: by the lower end; (-8, -6) crosses
        # it at x = -5.8, beyond the end: straight
        got = why.way_round_length(np.array([[-6.0, 2.0], [-8.0, -6.0]]), w)
        self.assertAlmostEqual(got[0], min(via((-6, 2), a), via((-6, 2), b)))
        self.assertAlmostEqual(got[0], 14.486, places=3)
        self.assertAlmostEqual(got[1], math.hypot(13, 1))

    def test_the_silent_share_counts_open_cells_where_every_cell_is_at_0(self):
        from msnav import fidelity_why as why
        rates = np.array([[[0.0, 1.0], [0.0, 0.0]], [[0.0, 0.0], [0.0, 2.0]]])
        open_cells = np.array([[True, True], [False, True]])    # (1, 0) is inside an obstacle
        self.assertAlmostEqual(why.silent_share(rates, open_cells), 1 / 3)   # only (0, 0) of three

    def test_the_reading_ranks_the_start_sides_open_cells_by_closeness_along_the_way_round(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        w = self.world()
        ms = SimpleNamespace(x=np.arange(-9.0, 10.0, 2.0), y=np.arange(-9.0, 10.0, 2.0))
        gx, gy = np.meshgrid(ms.x, ms.y)
        close = -why.way_round_length(np.stack([gx.ravel(), gy.ravel()], axis=1), w).reshape(gx.shape)
        start_side = why.on_start_side(np.stack([gx, gy], axis=-1), w)   # y > x, and the diagonal's cells by
        self.assertTrue(start_side[1, 0] and not start_side[0, 1])          # rounding; [row y, column x]
        self.assertAlmostEqual(why.way_round_reading(ms, close, w), 1.0)
        self.assertAlmostEqual(why.way_round_reading(ms, -close, w), -1.0)
        # the goal's side and the obstacle cells (NaN) do not count
        noisy = np.where(start_side, close, np.random.default_rng(1).normal(size=close.shape))
        noisy[1, 0] = noisy[0, 1] = np.nan               # one cell on each side
        self.assertAlmostEqual(why.way_round_reading(ms, noisy, w), 1.0)

    def test_the_verdict_reads_the_three_parts(self):
        from msnav import fidelity_report as fr
        hours = {"a": 3, "b": 12, "c": 6}
        f = lambda small, large: {"small": (small, 0.1), "large": (0.0, large)}  # noqa: E731
        fields = {("a", 1): f(0.3, 0.1), ("a", 2): f(0.2, 0.2), ("b", 1): f(0.1, 0.5), ("b", 2): f(0.1, 0.6),
                  ("c", 1): f(0.2, 0.3)}
        goal = {("a", 1): 0, ("a", 2): 1, ("b", 1): 10, ("b", 2): 17, ("c", 1): 5}
        # small's median reading 0.1 at both lengths: (G2) fails on it; large readings rank as the goals do
        parts, rho = fr.curve_fields_verdict(fields, goal, hours)
        self.assertEqual(parts, [True, False, True])
        self.assertAlmostEqual(rho, 1.0)
        fields[("b", 2)] = f(0.25, 0.6)                 # seed 2's silent share rises from 0.2 to 0.25
        self.assertEqual(fr.curve_fields_verdict(fields, goal, hours)[0][0], False)
        parts, rho = fr.curve_fields_verdict({k: v for k, v in fields.items() if k[0] == "c"}, goal, hours)
        self.assertEqual(parts, [None, None, None])

    def test_the_section_gives_each_lengths_medians(self):
        from pathlib import Path
        from msnav import fidelity_report as fr
        names = {v["set"]["mapping.oja_hours"]: v["name"] for v in stages.LAST_COMMIT_CURVE}
        f = lambda small, large: {"small": (small, 0.2), "large": (0.01, large)}  # noqa: E731
        fields = {(names[3.0], 1): f(0.3, -0.2), (names[3.0], 2): f(0.1, 0.0),
                  (names[12.0], 1): f(0.05, 0.4), (names[12.0], 2): f(0.07, 0.8)}
        goal, held = made_flow("goal", [5.0, -5.0]), made_flow("held", [-6.0, 6.0])
        flows = {k: (False, 1, 0.5, 100, [goal] * n + [held] * (17 - n))
                 for k, n in zip(sorted(fields), (0, 3, 17, 10))}
        patch_all(self, fr, {"_map_reading_files": lambda results, stage: ("r", "n"),
                             "_map_fields": lambda path: fields, "_curve_flows": lambda path, nets: flows})
        text = "".join(fr.curve_fields_test(Path("/nonexistent")))
        self.assertIn("| 3 | 20 (10-30)% | 1 (1-1)% | 0.20 (0.20-0.20) | -0.10 (-0.20-0.00) |", text)
        self.assertIn("| 12 | 6 (5-7)% | 1 (1-1)% | 0.20 (0.20-0.20) | 0.60 (0.40-0.80) |", text)
        self.assertIn("(G1) the small scale's silent share lower at 12 h than at 3 h at every seed: (G1) held", text)
        self.assertIn("(G2) did not hold", text)
        # large readings -0.2, 0.0, 0.4, 0.8 against 0, 3, 17 and 10 flows: ranks 1 2 3 4 and 1 2 4 3,
        # rho = 1 - 6 x 2 / (4 x 15) = 0.8
        self.assertIn("it is 0.80, so (G3) held", text)


class Worlds12h(unittest.TestCase):
    def claims(self, env1, env4, sd=True):
        return {"env1_open": {"passes_ratio": env1, "passes_sd": sd},
                "env4_occluded_goal": {"passes_ratio": env4, "passes_sd": True}}

    def test_the_verdict_compares_each_world_but_env4_and_the_whole_claim(self):
        from msnav import fidelity_report as fr
        six = {1: self.claims(True, True), 2: self.claims(True, True), 3: self.claims(False, False)}
        longest = {1: self.claims(True, False), 2: self.claims(True, True, sd=False), 3: self.claims(True, True)}
        # Env 1's ratio at 3 seeds against 2; whole claim (ratio and SD everywhere) at 1 (seed 3) against 2
        self.assertEqual(fr.worlds_12h_verdict(longest, six), ({"env1_open": (3, 2)}, (1, 2), True, True))
        fewer = {**longest, 3: self.claims(False, True)}
        self.assertEqual(fr.worlds_12h_verdict(fewer, six), ({"env1_open": (2, 2)}, (0, 2), True, True))
        self.assertEqual(fr.worlds_12h_verdict(six, longest)[2:], (False, False))

    def test_the_section_sets_the_6h_and_loops_rows_beside_and_checks_env4_against_the_curve(self):
        from pathlib import Path
        import pandas as pd
        from msnav import fidelity_report as fr
        short, six = (v["name"] for v in stages.LAST_COMMIT_MAPPINGS)
        longest = stages.LAST_COMMIT_12H[0]["name"]
        self.assertEqual(stages.LAST_COMMIT_12H[0], stages.LAST_COMMIT_CURVE[-1])   # the curve's own 12 h
        c = self.claims
        by_stage = {"history_last_commit_12h_worlds": {"at_limit": {longest: {1: c(True, True), 2: c(True, False)}}},
                    "history_last_commit_6h_worlds": {"at_limit": {six: {1: c(False, True), 2: c(True, True),
                                                                         3: c(True, True)}}},
                    "loop_detector_final": {"at_limit": {short: {1: c(False, False), 2: c(False, False)}}}}
        seen = {}
        rows = pd.concat([mask_cell(longest, 1, "multiscale", [700] * 20), mask_cell(longest, 2, "small", [900] * 20)],
                         ignore_index=True)
        curve = pd.concat([rows, mask_cell(longest, 3, "small", [1] * 20)], ignore_index=True)  # seed 3: not run here
        files = {"history_last_commit_12h_worlds": rows, "history_mapping_curve": curve}
        patch_all(self, fr, {"merged_file": lambda results, kind, stage: Path(stage), "_times": lambda d: {},
                             "_claims_of": lambda where, kind, st: by_stage[st[0]],
                             "_draw_free_trials": lambda path: files[str(path)],
                             "exp1_section": lambda cl, order: seen.setdefault("claims", (cl, order)) and "",
                             "exp1_means": lambda cl, order: ""})
        text = "".join(fr.last_commit_12h_worlds(Path("/results")))
        self.assertEqual(seen["claims"][1], [short, six, longest])
        self.assertEqual(sorted(seen["claims"][0][six]), [1, 2])            # the 6 h probe's seed 3: not run here
        self.assertIn("40 here, 40 there, every one with the same steps", text)
        # Env 1: 2 seeds against 1; whole: 1 (seed 1) against 1 (seed 2)
        self.assertIn("env1 2 against 1, so (X1) held", text)
        self.assertIn("1 against 1, so (X2) did not hold", text)
        files["history_mapping_curve"] = curve.assign(steps=curve.steps + 1)
        self.assertIn("not the same steps", "".join(fr.last_commit_12h_worlds(Path("/results"))))


class ReadingTest(unittest.TestCase):
    def test_the_large_scales_reading_is_ranked_against_each_mappings_frozen_trials(self):
        from pathlib import Path
        import pandas as pd
        from msnav import fidelity_report as fr
        r = lambda large: {"small": (0.0, 0.1), "large": (0.0, large)}  # noqa: E731
        maps = {"a": {("v", 1): r(0.2), ("v", 2): r(-0.1)}, "b": {("v", 3): r(0.5), ("v", 9): r(0.9)}}
        # seeds 1-3 reach the goal 5, 0 and 20 times of 20; seed 9 has maps but no trials: left out
        more = pd.concat([mask_cell("v", 1, "large", [1] * 20, timed_out=range(15)),
                          mask_cell("v", 2, "large", [1] * 20, timed_out=range(20)),
                          mask_cell("v", 3, "large", [1] * 20)], ignore_index=True)
        patch_all(self, fr, {"LEARNING_STAGES": ("a", "b"), "_history_firsts": lambda results, stages: more,
                             "_map_reading_files": lambda results, stage: (stage, stage + "_networks"),
                             "_map_fields": lambda path: maps[path]})
        text = "".join(fr.reading_test(Path("/nonexistent")))
        self.assertIn("| 1 | 0.10 | 0.20 | 5 of 20 |", text)
        self.assertIn("| 3 | 0.10 | 0.50 | 20 of 20 |", text)
        self.assertNotIn("| 9 |", text)
        # readings 0.2, -0.1, 0.5 against 5, 0, 20: the same ranks, rho 1
        self.assertIn("it is 1.00, so (R1) held", text)
        maps["b"][("v", 3)] = r(-0.5)          # ranks 3 2 1 against 2 1 3: rho = 1 - 6 x 6 / 24 = -0.5
        fr_text = "".join(fr.reading_test(Path("/nonexistent")))
        self.assertIn("it is -0.50, so (R1) did not hold", fr_text)
        patch_all(self, fr, {"_history_firsts": lambda results, stages: None})
        self.assertEqual(fr.reading_test(Path("/nonexistent")), [])


class TwoSided(unittest.TestCase):
    def grid(self):
        """A 5 x 5 grid at 1 m, x and y from -2 to 2, and a world whose 2 m wall lies along the x axis
        (yaw 0, so y > 0 is the start's side with the start at (0, 3))."""
        from types import SimpleNamespace
        ms = SimpleNamespace(x=np.arange(-2.0, 3.0), y=np.arange(-2.0, 3.0))
        world = SimpleNamespace(walls=np.array([[0.0, 0.0, 2.0, 0.2, 0.0]]), start=np.array([0.0, 3.0, 0.0]))
        return ms, world

    def test_the_strips_lie_beside_the_wall_on_each_side_of_its_line(self):
        from msnav import fidelity_why as why
        ms, world = self.grid()
        start, other = why.wall_strips(ms, world)
        # columns x = -1, 0, 1 lie within the wall's length; rows y = 1, 2 on the start's side, y = -2, -1 on the
        # other, y = 0 (the line) in neither
        want = np.zeros((5, 5), bool)
        want[3:, 1:4] = True
        np.testing.assert_array_equal(start, want)
        np.testing.assert_array_equal(other, want[::-1])
        world.start = np.array([0.0, -3.0, 0.0])     # the start below the line: the strips swap
        np.testing.assert_array_equal(why.wall_strips(ms, world)[0], want[::-1])

    def test_a_cell_is_two_sided_when_its_half_maximum_field_reaches_both_strips(self):
        from msnav import fidelity_why as why
        ms, world = self.grid()
        strips = why.wall_strips(ms, world)
        open_cells = np.ones((5, 5), bool)
        rates = np.zeros((4, 5, 5))
        rates[0, 4, 2], rates[0, 0, 2] = 1.0, 0.5    # peaks above and at half below: two-sided
        rates[1, 4, 2], rates[1, 0, 2] = 1.0, 0.4    # the other side under half: one-sided
        rates[2, 2, 0] = 1.0                         # beyond the wall's end (x = -2): touches neither strip
        rates[3, 3, 1], rates[3, 1, 3] = 1.0, 0.9    # (y 1, x -1) and (y -1, x 1): two-sided
        self.assertAlmostEqual(why.two_sided_share(rates, open_cells, strips), 2 / 3)
        open_cells[0, 2] = False                     # cell 0's lower peak inside an obstacle: it no longer counts
        self.assertAlmostEqual(why.two_sided_share(rates, open_cells, strips), 1 / 3)
        self.assertTrue(np.isnan(why.two_sided_share(rates[2:3], open_cells, strips)))

    def test_the_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        hours = {"a": 3, "b": 12}
        f = lambda small, medium, reading: {"small": (0, reading, small), "medium": (0, 0, medium)}  # noqa: E731
        fields = {("a", 1): f(0.3, 0.2, 0.1), ("a", 2): f(0.4, 0.3, 0.0), ("b", 1): f(0.1, 0.1, 0.8),
                  ("b", 2): f(0.2, 0.1, 0.7)}
        parts, rho = fr.two_sided_verdict(fields, hours)
        self.assertEqual(parts, [True, True])
        self.assertAlmostEqual(rho, -1.0)            # shares 0.3 0.4 0.1 0.2 against readings 0.1 0.0 0.8 0.7
        fields[("b", 2)] = f(0.2, 0.4, 0.7)          # medium's median 0.25 at both lengths: not lower
        self.assertEqual(fr.two_sided_verdict(fields, hours)[0][0], False)
        self.assertEqual(fr.two_sided_verdict({k: v for k, v in fields.items() if k[0] == "a"}, hours)[0][0], None)

    def test_the_section_gives_each_lengths_medians_and_the_verdict(self):
        from pathlib import Path
        from msnav import fidelity_report as fr
        names = {v["set"]["mapping.oja_hours"]: v["name"] for v in stages.LAST_COMMIT_CURVE}
        f = lambda small, reading: {"small": (0, reading, small), "medium": (0, 0, 0.5 * small)}  # noqa: E731
        fields = {(names[3.0], 1): f(0.3, 0.1), (names[3.0], 2): f(0.5, 0.2),
                  (names[12.0], 1): f(0.1, 0.8), (names[12.0], 2): f(0.2, 0.6)}
        patch_all(self, fr, {"_map_reading_files": lambda results, stage: ("r", "n"),
                             "_map_fields": lambda path: fields})
        text = "".join(fr.two_sided_test(Path("/nonexistent")))
        self.assertIn("| 3 | 40 (30-50)% | 20 (15-25)% |", text)
        self.assertIn("| 12 | 15 (10-20)% | 8 (5-10)% |", text)
        # shares 0.3 0.5 0.1 0.2 (ranks 3 4 1 2) against readings 0.1 0.2 0.8 0.6 (ranks 1 2 4 3): rho = 1 - 6 x 18 / 60
        self.assertIn("(T1) held", text)
        self.assertIn("it is -0.80, so (T2) held", text)


class ReplayCut(unittest.TestCase):
    def test_the_graph_replay_spreads_through_the_max_over_headings_and_a_cut_stops_it(self):
        import math
        from msnav import fidelity_why as why
        a, b = np.array([[0.0, 1.0], [0.0, 0.0]]), np.zeros((2, 2))   # M[0][1] = max_k cos(k 45 deg) = 1
        e = math.exp(-1 / 6)
        # t = 0: (0, 1); t = 1: tanh((1, 1)) = (0.76, 0.76), over its L2 norm (0.71, 0.71), weighted e^(-1/6)
        np.testing.assert_allclose(why.graph_replay(a, b, [0.0, 1.0], 2, 6.0, "l2"),
                                   [e / math.sqrt(2), 1 + e / math.sqrt(2)])
        np.testing.assert_allclose(why.graph_replay(a, b, [0.0, 1.0], 2, 6.0, "linf"), [e, 1 + e])
        # cell 0 cut: nothing reaches it; cell 1 keeps its own activity, tanh(1) over itself
        np.testing.assert_allclose(why.graph_replay(a, b, [0.0, 1.0], 2, 6.0, "l2", cut=np.array([True, False])),
                                   [0.0, 1 + e])
        # B alone: W[k] = sin(k 45 deg) B, largest at k = 2 (1); a negative weight's largest is at k = 6
        np.testing.assert_allclose(why.graph_replay(b, -a, [0.0, 1.0], 2, 6.0, "linf"), [e, 1 + e])
        np.testing.assert_allclose(why.replay_update(np.array([1.0, -2.0])), [0.5, -1.0])

    def test_the_cut_replays_from_the_stored_rates_without_the_two_sided_cells(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        from msnav.networks import reward_rates
        ms, world = TwoSided().grid()                 # the 2 m wall along the x axis, the start's side y > 0
        world.goal = np.array([0.0, -2.0, 0.0])
        rates = np.zeros((3, 5, 5))
        rates[0, 3, 2], rates[0, 1, 2] = 1.0, 0.8     # cell 0: both strips (two-sided)
        rates[1, 0, 2], rates[1, 0, 1] = 1.0, 0.6     # cell 1: at the goal, the other strip only (one-sided)
        rates[2, 4, 0], rates[2, 3, 1] = 1.0, 0.3     # cell 2: the start's corner, its field (x = -2) off the strips
        a = np.zeros((3, 3))
        a[0, 1] = a[2, 0] = 1.0                       # the replay goes 1 -> 0 -> 2
        w0 = np.array([1e-4, -1e-4, 2e-4])
        params = {"reward_epsilon": 1e-4, "reward_clamp": 1e6, "replay_steps": 3, "replay_tau": 6.0,
                  "replay_norm": "l2"}
        v = np.array([0.0, 1.0, 0.0])
        full = why.replay_update(why.graph_replay(a, np.zeros((3, 3)), v, 3, 6.0, "l2"))
        self.assertTrue((full > 0).all())             # three steps reach cell 2
        net = SimpleNamespace(adjacency_a=a, adjacency_b=np.zeros((3, 3)), activity={"v": v}, reward_lasting=w0 + full)
        got = why.two_sided_cut(ms, rates, net, world, params, np.random.default_rng(1))
        self.assertAlmostEqual(got["residual"], 2e-4)
        self.assertEqual(got["cells"], 1)
        read = lambda w: why.way_round_reading(ms, reward_rates(w, rates), world)  # noqa: E731
        self.assertAlmostEqual(got["stored"], read(w0 + full))
        # cut at cell 0, the replay stays on cell 1: its update is (0, 1, 0)
        self.assertAlmostEqual(got["cut"], read(w0 + np.array([0.0, 1.0, 0.0])))
        self.assertAlmostEqual(got["dropped"], read(np.array([0.0, 1.0 - 1e-4, 2e-4])))
        # the control removes the one one-sided cell, cell 1 (the goal's): the replay then stays in the
        # goal's rates, cell 1 with no M in or out, so the same (0, 1, 0)
        self.assertAlmostEqual(got["control"], read(w0 + np.array([0.0, 1.0, 0.0])))
        rates[1, 0, 2] = rates[1, 0, 1] = 0.0         # no one-sided cell left to draw: no control
        rates[1, 2, 4] = 1.0
        self.assertTrue(np.isnan(why.two_sided_cut(ms, rates, net, world, params, np.random.default_rng(1))["control"]))

    def test_the_verdict_reads_the_three_parts(self):
        from msnav import fidelity_report as fr
        hours = {"a": 1, "b": 2, "c": 3, "d": 12}
        r = lambda stored, cut, control, residual=1e-4: {"small": {  # noqa: E731
            "residual": residual, "stored": stored, "cut": cut, "control": control}}
        cuts = {("a", 1): r(0.0, 0.1, 0.05), ("b", 1): r(0.1, 0.2, 0.1), ("c", 1): r(0.1, 0.5, 0.2),
                ("d", 1): r(0.8, 0.8, 0.8)}
        self.assertEqual(fr.replay_cut_verdict(cuts, hours), [True, True, True])   # 0.5 is above (0.1 + 0.8) / 2
        cuts[("c", 1)] = r(0.1, 0.4, 0.5, residual=2e-3)
        self.assertEqual(fr.replay_cut_verdict(cuts, hours), [False, False, False])
        self.assertEqual(fr.replay_cut_verdict({("d", 1): r(0.8, 0.8, 0.8)}, hours), [True, None, None])


class ReplayReach(unittest.TestCase):
    def test_the_reach_counts_the_start_sides_open_cells_above_the_initial_weights(self):
        from msnav import fidelity_why as why
        ms, world = TwoSided().grid()                 # the start's side: y > 0, rows 3 and 4 (10 cells)
        reward = np.full((5, 5), 1e-4)
        reward[4, :] = 0.5                             # 5 of them above 1e-3
        reward[3, 0] = np.nan                          # one inside an obstacle: 5 of 9
        reward[0, :] = 1.0                             # the other side does not count
        self.assertAlmostEqual(why.replay_reach(ms, reward, world), 5 / 9)
        self.assertAlmostEqual(why.replay_reach(ms, reward, world, above=0.6), 0.0)

    def test_the_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        hours = {"a": 3, "b": 12}
        f = lambda reach, reading: {"small": (0, reading, 0, reach)}  # noqa: E731
        fields = {("a", 1): f(0.2, 0.1), ("a", 2): f(0.4, 0.2), ("b", 1): f(0.9, 0.7), ("b", 2): f(1.0, 0.8)}
        parts, rho = fr.reach_verdict(fields, hours)
        self.assertEqual(parts, [True, True])
        self.assertAlmostEqual(rho, 1.0)
        fields[("a", 2)] = f(0.9, 0.2)                # 3 h's median 0.55: not under one half
        self.assertEqual(fr.reach_verdict(fields, hours)[0], [False, True])


class MultiField(unittest.TestCase):
    def test_a_cells_fields_are_its_half_maximum_pieces_of_at_least_four_map_cells(self):
        from msnav import fidelity_why as why
        rates = np.zeros((3, 6, 6))
        rates[0, 0:2, 0:2] = 1.0                       # one 2 x 2 piece
        rates[0, 4:6, 4:6] = 0.6                       # and another at 0.6 (above half): two fields
        rates[1, 0:2, 0:2] = 1.0
        rates[1, 2, 2] = 0.9                           # touches the first diagonally: one piece of 5
        rates[1, 5, 0:3] = 0.8                         # a piece of 3 cells: too small to count
        rates[2, 3, 3] = 1.0                           # a single cell: no field of 4
        open_cells = np.ones((6, 6), bool)
        np.testing.assert_array_equal(why.field_pieces(rates, open_cells), [2, 1, 0])
        open_cells[4, 4] = False                       # the second piece of cell 0 loses a cell: 3, too small
        np.testing.assert_array_equal(why.field_pieces(rates, open_cells), [1, 1, 0])

    def test_the_section_reports_the_share_and_the_verdict(self):
        from pathlib import Path
        from msnav import fidelity_report as fr
        names = {v["set"]["mapping.oja_hours"]: v["name"] for v in stages.LAST_COMMIT_CURVE}
        c = lambda share, stored, cut, control: {"small": {  # noqa: E731
            "share": share, "cells": 10, "residual": 0.0, "stored": stored, "cut": cut, "control": control,
            "dropped": cut}}
        cuts = {(names[h], 1): c(share, 0.1 * h, 0.1 * h + 0.01, 0.1 * h)
                for h, share in ((1.0, 0.1), (2.0, 0.1), (3.0, 0.2), (12.0, 0.0))}
        patch_all(self, fr, {"_map_reading_files": lambda results, stage: ("r", "n"),
                             "_replay_cuts": lambda path, nets, kind: cuts})
        text = "".join(fr.multi_field_test(Path("/nonexistent")))
        self.assertIn("| 3 | small | 20 (20-20)% | 10 (10-10) | 0.30 (0.30-0.30) | 0.31 (0.31-0.31) |", text)
        self.assertIn("(MF1) held", text)
        self.assertIn("(MF2) held", text)
        self.assertIn("(MF3) did not hold", text)                # 0.31 is under (0.3 + 1.2) / 2


class ReplayFront(unittest.TestCase):
    def test_a_cells_arrival_is_the_first_replay_step_its_rate_reaches_one_half(self):
        from msnav import fidelity_why as why
        a = np.zeros((3, 3))
        a[1, 0] = 1.0                                  # 0 -> 1 strongly: tanh(1) = 0.76 at step 1
        a[2, 1] = 0.1                                  # 1 -> 2 weakly: tanh(0.076) at step 2, then growing
        got = why.replay_arrival(a, np.zeros((3, 3)), [1.0, 0.0, 0.0], 20)
        self.assertEqual(list(got[:2]), [0, 1])
        # cell 2: x(t+1) = tanh(0.1 x1(t) + x2(t)); hand-iterated with x1 = 0.76 then 0.88, 0.94, ...:
        # 0, 0.076, 0.236, ... reaches 0.5 at a later step, still within 20
        x1, x2, t = 0.0, 0.0, 0
        x0 = 1.0
        while x2 < 0.5:
            x0, x1, x2, t = np.tanh(x0), np.tanh(1.0 * x0 + x1), np.tanh(0.1 * x1 + x2), t + 1
        self.assertEqual(got[2], t)
        self.assertEqual(list(why.replay_arrival(a, np.zeros((3, 3)), [1.0, 0.0, 0.0], 2)), [0, 1, 2])  # never: 2

    def test_the_front_reads_the_arrival_of_the_most_active_cell(self):
        from msnav import fidelity_why as why
        from types import SimpleNamespace
        ms, world = TwoSided().grid()
        world.goal = np.array([0.0, -2.0, 0.0])
        # two cells: cell 0 most active at the start's side's left half (x < 0), cell 1 at its right half
        rates = np.zeros((2, 5, 5))
        rates[0, :, :2], rates[1, :, 2:] = 1.0, 1.0
        gx, gy = np.meshgrid(ms.x, ms.y)
        front = -np.where(gx < 0, 3.0, 1.0)            # arrivals 3 (left) and 1 (right), negated
        self.assertAlmostEqual(why.front_reading(ms, rates, np.array([3, 1]), world),
                               why.way_round_reading(ms, front, world))
        # the right half (x = 0, 1, 2) arrives first, but holds x = 0, the farthest from either way round: negative
        self.assertLess(why.front_reading(ms, rates, np.array([3, 1]), world), 0.0)
        rates[:, 4, 4] = 0.0                           # no cell active there: the cell is left out
        rates[:, 4, 3] = np.nan                        # and an obstacle cell
        front[4, 4] = front[4, 3] = np.nan
        self.assertAlmostEqual(why.front_reading(SimpleNamespace(x=ms.x, y=ms.y), rates, np.array([3, 1]), world),
                               why.way_round_reading(ms, front, world))

    def test_the_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        hours = {"a": 3, "b": 12}
        fronts = {("a", 1): {"small": (0.1, 0.1)}, ("a", 2): {"small": (0.2, 0.3)},
                  ("b", 1): {"small": (0.7, 0.65)}, ("b", 2): {"small": (0.8, 0.7)}}
        parts, rho = fr.front_verdict(fronts, hours)
        self.assertEqual(parts, [True, True])
        self.assertAlmostEqual(rho, 1.0)
        fronts[("b", 1)] = {"small": (0.7, 0.4)}       # 12 h's median front 0.55: not above 0.6
        self.assertEqual(fr.front_verdict(fronts, hours)[0][0], False)


class EdgeLength(unittest.TestCase):
    def test_the_field_area_counts_the_half_maximum_cells(self):
        from msnav import fidelity_why as why
        rates = np.zeros((2, 4, 4))
        rates[0, 0, :3] = [1.0, 0.5, 0.4]             # 2 cells at or above half
        open_cells = np.ones((4, 4), bool)
        np.testing.assert_allclose(why.field_areas(rates, open_cells), [2 * 0.0625, 0.0])

    def test_the_edge_length_weights_each_links_distance_by_its_entry(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        ms = SimpleNamespace(x=np.arange(0.0, 4.0), y=np.arange(0.0, 2.0))
        rates = np.zeros((4, 2, 4))
        rates[0, 0, 0] = rates[1, 0, 3] = rates[2, 1, 0] = 1.0   # places (0, 0), (3, 0), (0, 1); cell 3 silent
        a = np.zeros((4, 4))
        a[1, 0], a[2, 0], a[0, 0], a[3, 0] = 1.0, 3.0, 5.0, 9.0   # the diagonal and the silent cell left out
        # (1 x 3 m + 3 x 1 m) / 4 = 1.5 m
        self.assertAlmostEqual(why.edge_length(ms, rates, a, np.zeros((4, 4))), 1.5)
        self.assertTrue(np.isnan(why.edge_length(ms, rates, np.zeros((4, 4)), np.zeros((4, 4)))))

    def test_the_verdict_reads_the_three_parts(self):
        from msnav import fidelity_report as fr
        hours = {"a": 3, "b": 12}
        edges = {("a", 1): {"small": (0.8, 4.0)}, ("a", 2): {"small": (0.9, 4.5)},
                 ("b", 1): {"small": (0.6, 2.5)}, ("b", 2): {"small": (0.5, 2.6)}}
        fronts = {("a", 1): {"small": (0, 0.0)}, ("a", 2): {"small": (0, np.nan)},
                  ("b", 1): {"small": (0, 0.4)}, ("b", 2): {"small": (0, 0.3)}}
        parts, rho = fr.edge_verdict(edges, fronts, hours)
        self.assertEqual(parts, [True, True, True])   # seed 2's 3 h front left out: 4.0, 2.5, 2.6 against 0, 0.4, 0.3
        self.assertAlmostEqual(rho, -1.0)
        edges[("b", 2)] = {"small": (0.95, 2.6)}      # 12 h's median area 0.775, 3 h's 0.85: still larger at 3 h
        self.assertEqual(fr.edge_verdict(edges, fronts, hours)[0][0], True)
        edges[("b", 1)] = {"small": (0.95, 2.5)}
        self.assertEqual(fr.edge_verdict(edges, fronts, hours)[0][0], False)


class Spill(unittest.TestCase):
    def test_the_spill_is_the_rate_outside_the_half_maximum_field(self):
        from msnav import fidelity_why as why
        rates = np.zeros((2, 2, 3))
        rates[0, 0] = [1.0, 0.6, 0.4]                  # inside 1.6, outside 0.4: spill 0.2
        rates[0, 1, 2] = np.nan                        # inside an obstacle: not counted
        open_cells = np.ones((2, 3), bool)
        open_cells[1, 2] = False
        spill = why.field_spill(rates, open_cells)
        self.assertAlmostEqual(spill[0], 0.2)
        self.assertTrue(np.isnan(spill[1]))            # silent everywhere

    def test_the_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        hours = {"a": 1, "b": 2, "c": 3, "d": 12}
        edges = {(v, 1): {"small": (0.5, length, spill)}
                 for v, length, spill in (("a", 6.0, 0.3), ("b", 5.0, 0.28), ("c", 4.0, 0.27), ("d", 2.5, 0.24))}
        parts, rho = fr.spill_verdict(edges, hours)
        self.assertEqual(parts, [True, True])
        self.assertAlmostEqual(rho, 1.0)
        edges[("b", 1)] = {"small": (0.5, 5.0, 0.24)}  # 2 h's spill no higher than 12 h's
        self.assertEqual(fr.spill_verdict(edges, hours)[0][0], False)


class Overlap(unittest.TestCase):
    def test_the_overlap_length_weights_each_pairs_distance_by_their_rates_product(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        ms = SimpleNamespace(x=np.arange(0.0, 4.0), y=np.arange(0.0, 1.0))
        rates = np.zeros((3, 1, 4))
        rates[0, 0] = [1.0, 0.5, 0.0, 0.0]            # place x = 0
        rates[1, 0] = [0.0, 1.0, 0.0, 0.5]            # place x = 1: overlaps cell 0 by 0.5
        rates[2, 0] = [0.0, 0.0, 0.0, 1.0]            # place x = 3: overlaps cell 1 by 0.5, cell 0 by 0
        # pairs (0, 1) and (1, 0) at 1 m, weight 0.5 each; (1, 2) and (2, 1) at 2 m, weight 0.5: mean 1.5 m
        self.assertAlmostEqual(why.overlap_length(ms, rates), 1.5)
        rates[1, 0, 3] = np.nan                        # an obstacle cell counts as 0: cell 1 no longer meets 2
        self.assertAlmostEqual(why.overlap_length(ms, rates), 1.0)

    def test_the_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        hours = {"a": 3, "b": 12}
        overlaps = {("a", 1): {"small": 2.3}, ("a", 2): {"small": 2.0}, ("b", 1): {"small": 0.6}}
        edges = {("a", 1): {"small": (0.8, 4.2)}, ("a", 2): {"small": (0.8, 4.0)}, ("b", 1): {"small": (0.6, 2.5)}}
        parts, rho = fr.overlap_verdict(overlaps, edges, hours)
        self.assertEqual(parts, [True, True])
        self.assertAlmostEqual(rho, 1.0)
        overlaps[("b", 1)] = {"small": 2.4}            # 12 h's longer than 3 h's median 2.15; ranks 2 1 3 against 3 2 1
        parts, rho = fr.overlap_verdict(overlaps, edges, hours)
        self.assertEqual(parts, [False, False])
        self.assertAlmostEqual(rho, -0.5)


class OverlapCut(unittest.TestCase):
    def test_the_stages_run_the_uncut_3h_mapping_and_the_cuts_in_a_study_of_their_own(self):
        fid = load_fidelity_script()
        first, maps = fid.STAGES["overlap_cut"], fid.STAGES["overlap_cut_maps"]
        self.assertEqual((first.study, first.tracked, first.networks, first.name, first.seeds),
                         ("overlap", True, True, "final", stages.LAST_COMMIT_PROBE_SEEDS))
        self.assertEqual((maps.study, maps.tracked, maps.networks, maps.sizes["path_efficiency"][1]),
                         ("overlap", False, False, {"resolution": 0.25}))
        variants = fid.stage_variants("path_efficiency", "overlap_cut")
        self.assertEqual(variants, fid.stage_variants("path_efficiency", "overlap_cut_maps"))
        self.assertEqual(variants[0], stages.LAST_COMMIT_MAPPINGS[0])        # the control: MODEL.md's 3 h
        self.assertEqual([v["set"]["params.stdp_rate_share"] for v in variants[1:]], [0.5, 0.75, 0.9])
        for v in variants[1:]:                                               # nothing else differs
            self.assertEqual({k: x for k, x in v["set"].items() if k != "params.stdp_rate_share"},
                             stages.LAST_COMMIT_MAPPINGS[0]["set"])
        self.assertEqual(variants[3]["name"], "authors_with_loop_detector_as_coded_stdp_share_90")
        self.assertIn(("overlap/exp1_overlap_cut_networks.h5", "overlap_cut"), stages.untracked_files())
        self.assertIn(("overlap/exp1_overlap_cut_maps.h5", "overlap_cut_maps"), stages.untracked_files())

    def test_the_cut_keeps_at_each_map_cell_the_rates_of_at_least_the_share_of_its_largest(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        rates = np.zeros((3, 1, 4))
        rates[0, 0] = [1.0, 0.5, 0.0, 0.0]
        rates[1, 0] = [0.4, 1.0, 0.0, 0.5]
        rates[2, 0] = [0.0, 0.2, np.nan, 1.0]
        # share 0.5: at x = 0 the largest is 1.0, so 0.4 goes; at x = 1, 0.5 stays and 0.2 goes;
        # at x = 3, 0.5 stays; the obstacle cell counts as 0
        np.testing.assert_array_equal(why.cut_rates(rates, 0.5)[:, 0],
                                      [[1.0, 0.5, 0.0, 0.0], [0.0, 1.0, 0.0, 0.5], [0.0, 0.0, 0.0, 1.0]])
        ms = SimpleNamespace(x=np.arange(0.0, 4.0), y=np.arange(0.0, 1.0))
        # cut at 0.5: places 0, 1, 3; pairs (0, 1) overlap 0.5 at 1 m, (1, 2) 0.5 at 2 m: 1.5 m, as uncut
        # rates with the same products (the overlap test's case); at 0.6, 0.5 goes everywhere: no pair
        self.assertAlmostEqual(why.cut_overlap_length(ms, rates, 0.5), 1.5)
        self.assertTrue(np.isnan(why.cut_overlap_length(ms, rates, 0.6)))
        # share 0 keeps every rate: the overlap test's own length
        self.assertAlmostEqual(why.cut_overlap_length(ms, rates, 0.0), why.overlap_length(ms, rates))

    def test_the_verdict_reads_each_part(self):
        from msnav import fidelity_report as fr
        base, *cuts = (v["name"] for v in stages.OVERLAP_CUT)
        short, longer = (v["name"] for v in stages.LAST_COMMIT_MAPPINGS)
        timeouts = {short: 93, longer: 36, **{c: 60 for c in cuts}}
        # {scale: (way-round reading, front reading, edge length)}, edge falling 4.2, 3.5, 3.0, 2.6
        graphs = {(v, s): {"small": (0.5 if v == cuts[-1] else 0.1, 0.0, e + 0.1 * s)}
                  for v, e in zip([base, *cuts], (4.2, 3.5, 3.0, 2.6)) for s in (1, 2)}
        nets = {(base, 1): (True, True, {}), (cuts[0], 1): (True, False, {}), (cuts[-1], 1): (True, False, {})}
        control = (True, {1: (True, True)})
        self.assertEqual(fr.overlap_cut_verdict(timeouts, graphs, nets, control), [True, True, True, True, True])
        timeouts[cuts[-1]] = 65                                   # halfway is 64.5: not below
        nets[(cuts[0], 1)] = (False, False, {})                   # a cut changed the fields
        graphs[(cuts[1], 1)]["small"] = (0.1, 0.0, 9.0)           # 0.75's median edge now above 0.5's
        graphs[(cuts[1], 2)]["small"] = (0.1, 0.0, 9.0)
        self.assertEqual(fr.overlap_cut_verdict(timeouts, graphs, nets, (True, {1: (True, False)})),
                         [False, False, False, True, False])
        graphs[(cuts[-1], 1)]["small"] = (0.3, 0.0, 2.6)          # the strongest cut's median reading 0.4: not above
        self.assertFalse(fr.overlap_cut_verdict(timeouts, graphs, nets, control)[3])
        self.assertTrue(fr.overlap_cut_verdict(timeouts, graphs, nets, control)[0])   # the control alone holds

    def test_the_size_matched_cut_is_the_strongest_cut_with_each_scales_adjacency_rate_raised(self):
        fid = load_fidelity_script()
        [sized] = fid.stage_variants("path_efficiency", "overlap_cut_sized")
        self.assertEqual(fid.stage_variants("path_efficiency", "overlap_cut_sized_maps"), [sized])
        self.assertEqual(sized["set"], {**stages.OVERLAP_CUT[-1]["set"], "scales.small.params.r_pp": 4.17,
                                        "scales.medium.params.r_pp": 5.01, "scales.large.params.r_pp": 1.96})
        self.assertEqual(fid.STAGES["overlap_cut_sized_maps"].networks_from, "overlap_cut_sized")
        self.assertIn(("overlap/exp1_overlap_cut_sized_networks.h5", "overlap_cut_sized"), stages.untracked_files())

    def test_the_size_matched_verdict_reads_each_part(self):
        from msnav import fidelity_report as fr
        sized = stages.OVERLAP_CUT_SIZED[0]["name"]
        short, longer = (v["name"] for v in stages.LAST_COMMIT_MAPPINGS)
        timeouts = {short: 93, longer: 36, sized: 40}
        uncut = {1: {"small": 80.0, "large": 10.0}, 2: {"small": 90.0, "large": 10.0}}
        # norms 87 of 80 (8.75% over) and 9.2 of 10 (8% under) are within 10%; readings' median 0.45
        nets = {(sized, 1): (True, False, {"small": 87.0, "large": 9.2}),
                (sized, 2): (True, False, {"small": 90.0, "large": 10.0})}
        self.assertEqual(fr.size_matched_verdict(timeouts, [0.5, 0.4], nets, uncut), [True, True, True])
        nets[(sized, 2)] = (True, False, {"small": 100.0, "large": 10.0})   # 11% over at seed 2
        timeouts[sized] = 65                                                 # halfway 64.5: not below
        self.assertEqual(fr.size_matched_verdict(timeouts, [0.5, 0.3], nets, uncut), [False, False, False])
        nets[(sized, 2)] = (False, False, {"small": 90.0, "large": 10.0})   # the fields changed
        self.assertFalse(fr.size_matched_verdict(timeouts, [0.5], nets, uncut)[0])


class Readout(unittest.TestCase):
    """A 7 x 7 m map, one cell a place, a 2 m wall along y = 0 between the start (y < 0) and the goal."""

    def setUp(self):
        from types import SimpleNamespace
        self.ms = SimpleNamespace(x=np.arange(-3.0, 4.0), y=np.arange(-3.0, 4.0))
        self.world = SimpleNamespace(walls=np.array([[0.0, 0.0, 2.0, 0.1, 0.0]]), start=np.array([0.0, -2.0, 0.0]),
                                     goal=np.array([0.0, 2.0, 0.3]))
        self.rates = np.zeros((49, 7, 7))
        for i in range(49):
            self.rates[i, i // 7, i % 7] = 1.0              # cell i fires at map cell i alone

    def test_the_ideal_readout_is_exact_through_point_fields_and_blurred_across_the_wall(self):
        from msnav import fidelity_why as why
        self.assertAlmostEqual(why.ideal_readout(self.ms, self.rates, self.world), 1.0)
        # each cell fires at half its rate at its mirror place across the wall: the start's side
        # reads some of the goal side's closeness, which does not follow the way round
        blur = self.rates.copy()
        for i in range(49):
            blur[i, 6 - i // 7, i % 7] += 0.5
        self.assertLess(why.ideal_readout(self.ms, blur, self.world), 0.95)

    def test_the_weights_reading_ranks_the_start_sides_cells_by_their_closeness(self):
        from msnav import fidelity_why as why
        closeness, place, active = why._way_round_closeness(self.ms, self.rates, self.world)
        self.assertTrue(active.all())
        # the cell at (0, -1) is 1 + 1.5 + ... : by the wall's end (1.5, 0): hypot(1.5, 1) + hypot(1.5, 2)
        at = np.flatnonzero((place[:, 0] == 0) & (place[:, 1] == -1))[0]
        top = why.way_round_length(place, self.world).max()
        self.assertAlmostEqual(closeness[at], top - (np.hypot(1.5, 1.0) + np.hypot(1.5, 2.0)))
        self.assertAlmostEqual(why.weight_reading(self.ms, self.rates, closeness, self.world), 1.0)
        self.assertAlmostEqual(why.weight_reading(self.ms, self.rates, -closeness, self.world), -1.0)
        w = np.where(place[:, 1] > 0, -closeness, closeness)   # the goal side's weights are not read
        self.assertAlmostEqual(why.weight_reading(self.ms, self.rates, w, self.world), 1.0)

    def test_the_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        # (ideal, weights, map, arrival) over the seeds; the curve's weights and arrivals rank alike
        rows = {"3 h": {"small": ([0.5, 0.55], [0.2, 0.1], [0.1, 0.1], [0.3, 0.2])},
                "12 h": {"small": ([0.9, 0.85], [0.8, 0.7], [0.8, 0.8], [0.7, 0.65])},
                "share 0.9": {"small": ([0.5], [0.6, 0.5], [0.3, 0.3], [0.0, 0.0])}}
        self.assertEqual(fr.readout_verdict(rows), ([True, True, True, True], 1.0))   # 0.55 - 0.3 >= 0.2
        rows["3 h"]["small"] = ([0.6, 0.7], [0.2, 0.1], [0.1, 0.1], [0.9, 0.95])   # 3 h's ideal 0.65; arrivals reversed
        rows["12 h"]["small"] = ([0.9, 0.85], [0.8, 0.7], [0.8, 0.8], [0.5, 0.6])  # 12 h's arrival 0.55
        rows["share 0.9"]["small"] = ([0.5], [0.45], [0.3], [0.0])                 # a gap of 0.15
        verdicts, rho = fr.readout_verdict(rows)
        self.assertEqual(verdicts, [False, False, False, False])
        self.assertAlmostEqual(rho, -1.0)
        self.assertEqual(fr.readout_verdict({"3 h": rows["3 h"]})[0], [None, None, None, None])

    def test_the_start_cut_replays_from_the_strongest_rates_at_the_goal(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        from msnav.networks import reward_rates
        params = {"replay_steps": 5, "replay_tau": 6.0, "replay_norm": "l2", "reward_epsilon": 1e-4,
                  "reward_clamp": 1e6}
        rng = np.random.default_rng(3)
        n = 49
        a, b = rng.uniform(0, 0.2, (n, n)), np.zeros((n, n))
        v = np.zeros(n)
        v[[45, 46, 47]] = [1.0, 0.5, 0.95]                 # the goal's cells, near (0, 2) and (1, 2)
        w0 = rng.normal(0, 1e-4, n)
        update = why.replay_update(why.graph_replay(a, b, v, 5, 6.0, "l2"))
        net = SimpleNamespace(adjacency_a=a, adjacency_b=b, activity={"v": v}, reward_lasting=w0 + update)
        np.testing.assert_allclose(why.initial_reward(net, params), w0, atol=1e-15)
        # share 0 replays the stored start: the stored weights' readings
        lasting = w0 + update
        self.assertEqual(why.start_cut(self.ms, self.rates, net, self.world, params, 0.0),
                         (why.weight_reading(self.ms, self.rates, lasting, self.world),
                          why.way_round_reading(self.ms, reward_rates(lasting, self.rates), self.world)))
        # share 0.9 drops cell 46 (0.5 < 0.9): the same as replaying from (1, 0, 0.95) by hand
        cut = v.copy()
        cut[46] = 0.0
        by_hand = w0 + why.replay_update(why.graph_replay(a, b, cut, 5, 6.0, "l2"))
        self.assertEqual(why.start_cut(self.ms, self.rates, net, self.world, params, 0.9)[0],
                         why.weight_reading(self.ms, self.rates, by_hand, self.world))

    def test_the_start_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        rows = {"3 h": {"small": ([0.1, 0.1], [0.3, 0.4], [0.1], [0.2])},
                "share 0.9": {"small": ([0.3], [0.5], [0.3], [0.45, 0.5])}}
        self.assertEqual(fr.start_verdict(rows), [True, True])          # 0.35 - 0.1 >= 0.2; 0.475 > 0.4
        rows["3 h"]["small"] = ([0.1, 0.1], [0.2, 0.25], [0.1], [0.2])  # a gain of 0.125
        rows["share 0.9"]["small"] = ([0.3], [0.5], [0.3], [0.4])
        self.assertEqual(fr.start_verdict(rows), [False, False])
        self.assertEqual(fr.start_verdict({}), [None, None])

    def test_the_two_step_spread_is_two_hops_of_the_replay(self):
        from msnav import fidelity_why as why
        # a chain 0 -> 1 -> 2 (M[i][j] from j to i; B = 0, so M = A): M v = (0, 1, 0), plus v and
        # through tanh (t, t, 0) with t = tanh(1), and M of that (0, t, t)
        a = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
        t = np.tanh(1.0)
        np.testing.assert_allclose(why.two_step_spread(a, np.zeros((3, 3)), np.array([1.0, 0, 0])), [0.0, t, t])
        # graph_replay's links keep M where set: with the link 1 -> 2 left out, the spread stops at 1
        links = np.array([[1, 1, 1], [1, 1, 1], [1, 0, 1]], bool)
        d = why.graph_replay(a, np.zeros((3, 3)), np.array([1.0, 0, 0]), 3, 6.0, "linf", links=links)
        self.assertEqual(d[2], 0.0)
        self.assertGreater(d[1], 0.0)

    def test_the_near_links_join_the_places_within_the_field_diameters(self):
        from msnav import fidelity_why as why
        # each field is one map cell, of the 0.25 m map's area (field_areas): a diameter of
        # 2 sqrt(0.0625 / pi) m; 1.5 m of it keeps the eight neighbours (1 and 1.41 m) and not 2 m
        one = 2 * np.sqrt(0.0625 / np.pi)
        links, diameter = why.near_links(self.ms, self.rates, 1.5 / one)
        self.assertAlmostEqual(diameter, one)
        centre = 3 * 7 + 3
        self.assertEqual(links[centre].sum(), 9)              # itself and its eight neighbours
        self.assertTrue(links[centre, centre + 8] and not links[centre, centre + 2])
        np.testing.assert_array_equal(links, links.T)

    def test_the_way_round_pairs_go_by_the_walls_ends(self):
        from msnav import fidelity_why as why
        # the 2 m wall along y = 0, its ends at x = -1 and 1, the way round 0.5 m beyond them
        points = np.array([[0.0, -1.0], [0.0, 1.0], [-3.0, -1.0], [-3.0, 1.0]])
        d = why.way_round_pairs(points, self.world)
        self.assertAlmostEqual(d[0, 1], 2 * np.hypot(1.5, 1.0))     # across the wall: by an end
        self.assertAlmostEqual(d[2, 3], 2.0)                        # beside it: straight
        self.assertAlmostEqual(d[0, 2], np.hypot(3.0, 0.0))         # both on the start's side
        np.testing.assert_allclose(d, d.T)
        # the near links by the way round drop the links across the wall that a straight line keeps
        one = 2 * np.sqrt(0.0625 / np.pi)
        straight, _ = why.near_links(self.ms, self.rates, 2.5 / one)
        rounded, _ = why.near_links(self.ms, self.rates, 2.5 / one, self.world)
        below, above = 2 * 7 + 3, 4 * 7 + 3                         # the places (0, -1) and (0, 1)
        self.assertTrue(straight[below, above] and not rounded[below, above])
        self.assertTrue(rounded[below, below - 1] and not (rounded & ~straight).any())

    def test_the_far_link_replay_keeps_the_near_links_only(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        params = {"replay_steps": 4, "replay_tau": 6.0, "replay_norm": "l2", "reward_epsilon": 1e-4,
                  "reward_clamp": 1e6}
        rng = np.random.default_rng(7)
        a, b = rng.uniform(0, 0.1, (49, 49)), np.zeros((49, 49))
        v = np.zeros(49)
        v[[45, 46]] = [1.0, 0.7]
        w0 = rng.normal(0, 1e-4, 49)
        net = SimpleNamespace(adjacency_a=a, adjacency_b=b, activity={"v": v},
                              reward_lasting=w0 + why.replay_update(why.graph_replay(a, b, v, 4, 6.0, "l2")))
        # links wider than the map keep every link: the stored weights again, all the mass kept
        whole = why.far_link_replay(self.ms, self.rates, net, self.world, params, diameters=100.0)
        self.assertEqual(whole["weights"], why.weight_reading(self.ms, self.rates, net.reward_lasting, self.world))
        self.assertAlmostEqual(whole["kept"], 1.0)
        # the eight neighbours' links only: the replay by hand through A kept there, and their share of A
        one = 2 * np.sqrt(0.0625 / np.pi)
        near = why.far_link_replay(self.ms, self.rates, net, self.world, params, diameters=1.5 / one)
        links, _ = why.near_links(self.ms, self.rates, 1.5 / one)
        by_hand = w0 + why.replay_update(why.graph_replay(np.where(links, a, 0.0), b, v, 4, 6.0, "l2"))
        self.assertEqual(near["weights"], why.weight_reading(self.ms, self.rates, by_hand, self.world))
        self.assertAlmostEqual(near["kept"], a[links].sum() / a.sum())
        self.assertLess(near["kept"], 0.25)                 # at most 9 of 49 links a cell

    def test_the_near_link_network_swaps_the_replays_update(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        params = {"replay_steps": 4, "replay_tau": 6.0, "replay_norm": "l2"}
        rng = np.random.default_rng(11)
        a, b = rng.uniform(0, 0.1, (49, 49)), rng.uniform(-0.02, 0.02, (49, 49))
        v = np.zeros(49)
        v[[44, 45]] = [0.8, 1.0]
        w = rng.normal(0, 1e-4, 49) + why.replay_update(why.graph_replay(a, b, v, 4, 6.0, "l2"))
        net = SimpleNamespace(adjacency_a=a, adjacency_b=b, activity={"v": v}, reward=w)
        # every link near: the stored network again
        whole = why.near_link_network(self.ms, self.rates, net, params, preplay=True, diameters=100.0)
        np.testing.assert_allclose(whole.reward, w, atol=1e-15)
        np.testing.assert_array_equal(whole.adjacency_a, a)
        # the eight neighbours' links: the update through them in place of the stored one
        one = 2 * np.sqrt(0.0625 / np.pi)
        links, _ = why.near_links(self.ms, self.rates, 1.5 / one)
        near_a, near_b = np.where(links, a, 0.0), np.where(links, b, 0.0)
        by_hand = (w + why.replay_update(why.graph_replay(near_a, near_b, v, 4, 6.0, "l2"))
                   - why.replay_update(why.graph_replay(a, b, v, 4, 6.0, "l2")))
        both = why.near_link_network(self.ms, self.rates, net, params, preplay=True, diameters=1.5 / one)
        np.testing.assert_allclose(both.reward, by_hand, atol=1e-15)
        np.testing.assert_array_equal(both.adjacency_b, near_b)
        weights = why.near_link_network(self.ms, self.rates, net, params, preplay=False, diameters=1.5 / one)
        np.testing.assert_allclose(weights.reward, by_hand, atol=1e-15)
        np.testing.assert_array_equal(weights.adjacency_a, a)   # the preplay through the stored adjacency

    def test_the_near_flow_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        goal = {(3, "whole"): (34, 102), (3, "weights"): (10, 102), (12, "whole"): (56, 102)}
        self.assertEqual(fr.near_flow_verdict(goal, {12: (56, 102)}), [True, True, True])
        goal = {(3, "whole"): (33, 102), (3, "weights"): (33, 102), (12, "whole"): (55, 102)}
        self.assertEqual(fr.near_flow_verdict(goal, {12: (56, 102)}), [False, False, False])
        self.assertEqual(fr.near_flow_verdict({}, {}), [None, None, None])
        # the small-scale flow test: (b) at a third or more, the stored network at a tenth or less
        self.assertEqual(fr.small_flow_verdict({(3, "whole"): (34, 102), (3, "stored"): (10, 102)}), [True, True])
        self.assertEqual(fr.small_flow_verdict({(3, "whole"): (33, 102), (3, "stored"): (11, 102)}), [False, False])
        self.assertEqual(fr.small_flow_verdict({}), [None, None])

    def test_the_ideal_network_weighs_each_cell_by_its_closeness(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        a, b = np.eye(49), np.zeros((49, 49))
        net = SimpleNamespace(adjacency_a=a, adjacency_b=b, reward=np.zeros(49))
        ideal = why.ideal_network(self.ms, self.rates, net, self.world)
        closeness, place, _ = why._way_round_closeness(self.ms, self.rates, self.world)
        self.assertIs(ideal.adjacency_a, a)
        self.assertAlmostEqual(ideal.reward.max(), 1.0)
        # the goal's place (0, 2) weighs 1; the cell at (0, -1), behind the wall, by its way round
        at = lambda x, y: np.flatnonzero((place[:, 0] == x) & (place[:, 1] == y))[0]  # noqa: E731
        self.assertAlmostEqual(ideal.reward[at(0, 2)], 1.0)
        self.assertAlmostEqual(ideal.reward[at(0, -1)], closeness[at(0, -1)] / closeness.max())
        self.assertLess(ideal.reward[at(0, -1)], ideal.reward[at(-3, -1)])   # beside the wall is nearer the goal

    def test_the_preplay_directions_point_where_the_adjacency_leads(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        # W = cos(k 45 deg) A: A links each cell to the cell 1 m along +x (from j to i)
        a = np.zeros((49, 49))
        for j in range(49):
            if j % 7 < 6:
                a[j + 1, j] = 1.0
        net = SimpleNamespace(adjacency_a=a, adjacency_b=np.zeros((49, 49)))
        error, reach = why.preplay_directions(self.ms, self.rates, net, np.array([[0.0, -2.0], [3.0, 1.0]]))
        # from (0, -2): heading 0 predicts (1, -2), straight ahead; 45 and 315 deg the same place, 45 deg
        # off; the headings whose cosine is 0 or less predict nothing
        np.testing.assert_allclose(error[0, [0, 1, 7]], [0.0, np.pi / 4, np.pi / 4], atol=1e-12)
        np.testing.assert_allclose(reach[0, [0, 1, 7]], 1.0)
        self.assertTrue(np.isnan(error[0, [2, 3, 4, 5, 6]]).all())
        self.assertTrue(np.isnan(error[1]).all())                   # at the map's +x edge: no cell ahead

    def test_the_screened_preplay_drops_the_predictions_across_the_wall(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        at = lambda x, y: int((y + 3) * 7 + (x + 3))                 # noqa: E731  the cell placed at (x, y)
        b, w = np.zeros((49, 49)), np.zeros(49)
        b[at(0, 1), at(0, -1)] = 1.0                                 # 90 deg from (0, -1) across the wall
        b[at(-3, 1), at(-3, -1)] = 1.0                               # 90 deg from (-3, -1) beside it
        w[[at(0, 1), at(-3, 1)]] = 1.0
        net = SimpleNamespace(adjacency_a=np.zeros((49, 49)), adjacency_b=b, reward=w)
        plain = why.PreplayGrid(self.rates, net, 1e-4, 1e6)
        screened = why.ScreenedPreplayGrid(self.rates, net, 1e-4, 1e6, self.ms, self.world)
        cells = [at(0, -1), at(-3, -1)]
        np.testing.assert_allclose(plain[cells][:, 2], [1.0, 1.0])
        np.testing.assert_allclose(screened[cells][:, 2], [0.0, 1.0])  # the prediction across the wall is gone
        np.testing.assert_allclose(screened[cells][:, [0, 4, 6]], 0.0)

    def test_the_screened_flow_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        goal = {(3, "ideal"): (51, 102), (12, "ideal"): (56, 102), (3, "stored"): (34, 102)}
        self.assertEqual(fr.screened_flow_verdict(goal, {12: (56, 102)}), [True, True, True])
        goal = {(3, "ideal"): (50, 102), (12, "ideal"): (55, 102), (3, "stored"): (33, 102)}
        self.assertEqual(fr.screened_flow_verdict(goal, {12: (56, 102)}), [False, False, False])
        self.assertEqual(fr.screened_flow_verdict({}, {}), [None, None, None])

    def test_the_direction_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        rows = {3: {"small": [40, 50], "large": [40]}, 12: {"small": [20, 30], "large": [30]}}
        self.assertEqual(fr.direction_verdict(rows), [True, True])   # 45 - 25 and 40 - 30 >= 10
        rows[3]["large"] = [39]
        rows[12]["small"] = [50, 40]
        self.assertEqual(fr.direction_verdict(rows), [False, False])
        self.assertEqual(fr.direction_verdict({}), [None, None])

    def test_the_flow_tally_counts_the_goal_and_past_the_wall(self):
        from msnav import fidelity_report as fr
        by_hours = {h: v for v, h in fr.curve_hours().items()}
        flow = lambda outcome, end: (outcome, 5, 0.5, np.array(end), 1.0, 2.0)  # noqa: E731
        held_start, held_past, goal = flow("held", [0.0, -2.0]), flow("held", [0.0, 2.5]), flow("goal", [0.0, 2.0])
        stored = {(by_hours[3], 1): (True, 100, 0.5, 10, [held_start, held_start]),
                  (by_hours[12], 1): (False, 50, 0.5, 10, [goal, held_past])}
        altered = {(by_hours[3], 1): {"ideal": [goal, held_past]}, (by_hours[12], 1): {"ideal": [held_start, goal]}}
        self.assertFalse(fr._past_the_wall(held_start, self.world))
        self.assertTrue(fr._past_the_wall(held_past, self.world) and fr._past_the_wall(goal, self.world))
        goal_counts, rows = fr._flow_tally(stored, altered, ("stored", "ideal"), self.world)
        self.assertEqual(goal_counts, {(3, "stored"): (0, 2), (3, "ideal"): (1, 2), (12, "stored"): (1, 2),
                                       (12, "ideal"): (1, 2)})
        self.assertEqual(rows, [["1", "0 of 2 (0)", "1 of 2 (2)", "1 of 2 (2)", "1 of 2 (1)"],
                                ["all", "0/2 (0)", "1/2 (2)", "1/2 (2)", "1/2 (1)"]])
        with self.assertRaisesRegex(ValueError, "'stored'"):   # an altered column named as the stored one
            fr._flow_tally(stored, {key: {"stored": fl["ideal"]} for key, fl in altered.items()}, ("stored",),
                           self.world)

    def test_the_seed_replication_tallies_each_map_and_seed(self):
        from msnav import fidelity_report as fr
        by_hours = {h: v for v, h in fr.curve_hours().items()}
        flow = lambda outcome, end: (outcome, 5, 0.5, np.array(end), 1.0, 2.0)  # noqa: E731
        start, past, goal = flow("held", [0.0, -2.0]), flow("held", [0.0, 2.5]), flow("goal", [0.0, 2.0])
        short, long = (by_hours[3], 7), (by_hours[12], 7)
        stored = {short: (True, 100, 0.5, 10, [start, start]), long: (False, 50, 0.5, 10, [goal, past])}
        order = {k: {"ramp": [past, start], "ideal order": [start, start], "stored order": [goal, goal]}
                 for k in (short, long)}
        field = {k: {"field order": [past, past]} for k in (short, long)}
        one = {k: {"small": [goal, goal], "medium": [goal, goal], "large": [start, goal]} for k in (short, long)}
        two = {k: {name: fl for name, fl in zip(fr.TWO_SIDES_ORDERS, ([goal, past], [start, past], [goal, start]))}
               for k in (short, long)}
        two[long]["stored on the start's side"] = [goal, goal]
        total, each, trials = fr._replication_tally(stored, order, field, one, two, self.world)
        self.assertEqual(set(total), {(h, name) for h in (3, 12) for name in fr.REPLICATION_MAPS})
        self.assertEqual(total[(3, "stored")], (0, 0, 2))
        self.assertEqual(total[(12, "stored")], (1, 2, 2))
        self.assertEqual(total[(3, "ramp")], (0, 1, 2))
        self.assertEqual(total[(3, "(q)")], (0, 0, 2))
        self.assertEqual(total[(12, "(r)")], (2, 2, 2))
        self.assertEqual(total[(3, "(f)")], (0, 2, 2))
        self.assertEqual([total[(3, k)] for k in ("small", "medium", "large")], [(2, 2, 2), (2, 2, 2), (1, 1, 2)])
        self.assertEqual([total[(3, k)] for k in ("(a)", "(b)", "(c)")], [(1, 2, 2), (0, 1, 2), (1, 1, 2)])
        self.assertEqual(total[(12, "(c)")], (2, 2, 2))
        self.assertEqual(each[(7, 12, "(c)")], (2, 2, 2))
        self.assertEqual(trials, {(7, 3): (100, True), (7, 12): (50, False)})

    def test_the_ideal_flow_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        goal = {(3, "every"): (51, 102), (3, "large"): (34, 102), (12, "every"): (56, 102)}
        self.assertEqual(fr.ideal_flow_verdict(goal, {12: (56, 102)}), [True, True, True])
        goal = {(3, "every"): (50, 102), (3, "large"): (33, 102), (12, "every"): (55, 102)}
        self.assertEqual(fr.ideal_flow_verdict(goal, {12: (56, 102)}), [False, False, False])
        self.assertEqual(fr.ideal_flow_verdict({}, {}), [None, None, None])

    def test_the_reordered_networks_swap_the_maps_order_and_values(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        rates = self.rates.copy()
        rates[48] = 0.0                                        # cell 48 has no field
        stored = np.random.default_rng(3).permutation(49) / 48.0
        net = SimpleNamespace(adjacency_a=np.eye(49), adjacency_b=np.zeros((49, 49)), reward=stored)
        ideal = why.ideal_network(self.ms, rates, net, self.world).reward
        closeness, place, active = why._way_round_closeness(self.ms, rates, self.world)
        at = lambda x, y: np.flatnonzero((place[:, 0] == x) & (place[:, 1] == y))[0]  # noqa: E731
        q = why.reordered_network(self.ms, rates, net, self.world, "ideal")
        self.assertIs(q.adjacency_a, net.adjacency_a)
        # (q): the stored values, the goal's cell the largest of the 48 with a field, in closeness order
        np.testing.assert_array_equal(np.sort(q.reward[active]), np.sort(stored[active]))
        self.assertEqual(q.reward[at(0, 2)], stored[active].max())
        self.assertEqual(q.reward[48], stored[48])
        nearer = closeness[active][:, None] > closeness[active][None, :]
        self.assertTrue((q.reward[active][:, None] > q.reward[active][None, :])[nearer].all())
        # (r): the ramp's values in the stored order; the cell without a field at 0
        r = why.reordered_network(self.ms, rates, net, self.world, "stored")
        np.testing.assert_array_equal(np.sort(r.reward[active]), np.sort(ideal[active]))
        self.assertEqual(r.reward[48], 0.0)
        higher = stored[active][:, None] > stored[active][None, :]
        self.assertTrue((r.reward[active][:, None] >= r.reward[active][None, :])[higher].all())
        self.assertEqual(r.reward[np.argmax(np.where(active, stored, -1))], ideal.max())

    def test_the_field_closeness_reads_each_cells_whole_field(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        # point fields: each cell's field closeness is its one place's
        one, _, _ = why._way_round_closeness(self.ms, self.rates, self.world)
        field, active = why.field_closeness(self.ms, self.rates, self.world)
        np.testing.assert_allclose(field, one)
        net = SimpleNamespace(adjacency_a=np.eye(49), adjacency_b=np.zeros((49, 49)), reward=np.zeros(49))
        np.testing.assert_array_equal(why.reordered_network(self.ms, self.rates, net, self.world, "field").reward,
                                      why.ideal_network(self.ms, self.rates, net, self.world).reward)
        # the goal's cell (0, 2) fires at (0, -2) as well, first in the map's order: its one place is
        # (0, -2), 5 m from the goal by the wall's end (1.5, 0); its field lies half at the goal
        rates = self.rates.copy()
        rates[38, 1, 3] = 1.0
        one, place, _ = why._way_round_closeness(self.ms, rates, self.world)
        field, _ = why.field_closeness(self.ms, rates, self.world)
        top = why.way_round_length(place, self.world).max()
        np.testing.assert_allclose(place[38], [0.0, -2.0])
        self.assertAlmostEqual(one[38], top - 5.0)
        self.assertAlmostEqual(field[38], top - 2.5)
        np.testing.assert_allclose(np.delete(field, 38), np.delete(one, 38))
        place_corr, field_corr = why.field_order_agreement(self.ms, rates, field, self.world)
        self.assertAlmostEqual(field_corr, 1.0)
        self.assertLess(place_corr, 1.0)

    def test_the_field_order_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        goal = {(12, "field order"): (51, 102), (12, "stored order"): (51, 102)}
        agreements = {12: {"small": [(0.2, 0.3), (0.4, 0.5)], "large": [(0.1, 0.2)]}}
        self.assertEqual(fr.field_order_verdict(goal, agreements), [True, True])
        goal[(12, "field order")] = (50, 102)
        agreements[12]["large"] = [(0.2, 0.2)]
        self.assertEqual(fr.field_order_verdict(goal, agreements), [False, False])
        self.assertEqual(fr.field_order_verdict({}, {}), [None, None])

    def test_the_reordered_flow_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        goal = {(12, "ideal order"): (56, 102), (3, "ideal order"): (34, 102), (12, "stored order"): (28, 102)}
        self.assertEqual(fr.reordered_flow_verdict(goal, {12: (56, 102)}), [True, True, True])
        goal = {(12, "ideal order"): (55, 102), (3, "ideal order"): (33, 102), (12, "stored order"): (29, 102)}
        self.assertEqual(fr.reordered_flow_verdict(goal, {12: (56, 102)}), [False, False, False])
        self.assertEqual(fr.reordered_flow_verdict({}, {}), [None, None, None])

    def test_the_side_ordered_network_reorders_within_each_side_alone(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        stored = np.random.default_rng(5).permutation(49) / 48.0
        net = SimpleNamespace(adjacency_a=np.eye(49), adjacency_b=np.zeros((49, 49)), reward=stored)
        ideal = why.ideal_network(self.ms, self.rates, net, self.world).reward
        _, place, _ = why._way_round_closeness(self.ms, self.rates, self.world)
        start = why.on_start_side(place, self.world)
        self.assertTrue(start.any() and (~start).any())
        np.testing.assert_array_equal(why.side_ordered_network(self.ms, self.rates, net, self.world, "ideal",
                                                               "ideal").reward, ideal)
        for start_order, goal_order, moved in (("stored", "ideal", start), ("ideal", "stored", ~start)):
            w = why.side_ordered_network(self.ms, self.rates, net, self.world, start_order, goal_order).reward
            np.testing.assert_array_equal(w[~moved], ideal[~moved])            # the other side as in the ramp
            np.testing.assert_array_equal(np.sort(w[moved]), np.sort(ideal[moved]))  # this side's ramp values
            higher = stored[moved][:, None] > stored[moved][None, :]
            self.assertTrue((w[moved][:, None] >= w[moved][None, :])[higher].all())  # in the stored order

    def test_the_two_sides_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        goal = {(3, "stored past the wall"): (34, 102), (3, "stored on the start's side"): (10, 102),
                (12, "stored on the start's side"): (51, 102), (12, "stored order"): (51, 102)}
        self.assertEqual(fr.two_sides_verdict(goal), [True, True, True])
        goal.update({(3, "stored past the wall"): (33, 102), (3, "stored on the start's side"): (11, 102),
                     (12, "stored on the start's side"): (50, 102)})
        self.assertEqual(fr.two_sides_verdict(goal), [False, False, False])
        self.assertEqual(fr.two_sides_verdict({}), [None, None, None])

    def test_the_seed_replication_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        # 21 verdicts asked at both seed sets, 17 alike; one more pair not asked at the new seeds
        first = [("a", "L", [True] * 10 + [False] * 11 + [True])]
        new = [("a", "L", [True] * 10 + [False] * 7 + [True] * 4 + [None])]
        counts = {(3, "stored"): (0, 30, 102), (12, "stored"): (1, 40, 102), (12, "(r)"): (11, 90, 102),
                  (12, "ramp"): (10, 30, 102), (12, "(q)"): (5, 40, 102), (12, "(c)"): (1, 90, 102),
                  (3, "(a)"): (10, 35, 102), (3, "(r)"): (0, 34, 102)}
        self.assertEqual(fr.replication_verdict(first, new, counts), [(21, 17, True), True, True, True, True, None])
        new[0][2][17] = False                                       # 18 alike
        counts.update({(12, "stored"): (0, 40, 102), (12, "(q)"): (11, 40, 102), (12, "(c)"): (0, 90, 102)})
        got = fr.replication_verdict(first, new, counts)
        self.assertEqual(got[:4], [(21, 18, True), False, False, True])   # 0 > 0 fails; 11 > 11 fails
        counts[(3, "(a)")] = (11, 35, 102)                          # 11 > 10.2
        self.assertFalse(fr.replication_verdict(first, new, counts)[4])
        counts[(3, "(a)")] = (10, 34, 102)                          # not more past the wall than (r)
        self.assertFalse(fr.replication_verdict(first, new, counts)[4])
        new[0][2][:5] = [False] * 5                                 # 13 alike
        self.assertEqual(fr.replication_verdict(first, new, counts)[0], (21, 13, False))
        self.assertEqual(fr.replication_verdict([], [], {}), [(0, 0, None), None, None, None, None, None])
        # (P6): the one-scale order test's (O1) failing at the new seeds
        one = [("the one-scale order test", "O", [True, False])]
        self.assertEqual(fr.replication_verdict(one, [("the one-scale order test", "O", [False, False])], {})[5], True)
        self.assertEqual(fr.replication_verdict(one, one, {})[5], False)

    def test_the_seed_replication_words_each_asked_prediction(self):
        from msnav import fidelity_report as fr
        text = fr._replication_predictions((1, 3, 6), [(21, 18, True), None, False, True, None, True])
        self.assertEqual(text, "(P1) at least 17 of the verdicts coming out alike at this set and the first (18 of "
                               "the 21 asked at both): (P1) held; (P3) at 12 h more under (r) than under the ramp and "
                               "under (q): (P3) did not hold; (P6) (O1) failing: (P6) held")
        self.assertEqual(set(fr.REPLICATION_STAGES), {fr.CURVE_FLOW_MORE_STAGE, fr.CURVE_FLOW_CROSSING_STAGE})
        self.assertNotIn(2, fr.REPLICATION_STAGES[fr.CURVE_FLOW_CROSSING_STAGE])   # its stored flows were seen

    def test_the_escape_crossing_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        c = lambda past, crossing, escaped: fr.TrialCrossing(False, 500, 0, past, 17, 3, 2, crossing,  # noqa: E731
                                                              True, escaped)
        crossings = {(3, 1): c(0, 400, True),     # (E1), and (E2): its flows stay
                     (3, 2): c(8, None, False),   # (E2): 8 of 17 is below half; never crossed
                     (12, 1): c(9, 150, False),   # (E3): 9 of 17 leave; crossed with no escape
                     (12, 2): c(0, 900, True)}    # (E2)
        self.assertEqual(fr.escape_crossing_verdict(crossings), [True, True, True])
        crossings[(3, 2)] = c(8, 300, False)      # a 3 h crossing with no escape breaks (E1) and (E2)
        crossings[(12, 1)] = c(9, 150, True)      # an escape before a crossing its flows lead breaks (E3)
        self.assertEqual(fr.escape_crossing_verdict(crossings), [False, False, False])
        crossings[(12, 1)] = c(17, None, False)   # flows that leave but a trial that never does breaks (E3)
        self.assertFalse(fr.escape_crossing_verdict(crossings)[2])
        self.assertEqual(fr.escape_crossing_verdict({(12, 1): c(9, 150, False)}), [None, None, True])
        self.assertEqual(fr.escape_crossing_verdict({}), [None, None, None])

    def test_the_start_side_level_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        # every staying level below every leaving one: the exact one-sided p is 1 / C(7, 3) = 1/35
        stay, leave = {"large": [0.1, 0.2, 0.3]}, {"large": [0.4, 0.5, 0.6, 0.7]}
        (v1, v2), p = fr.level_verdict(stay, leave)
        self.assertEqual((v1, v2), (True, True))
        self.assertAlmostEqual(p["large"], 1 / 35)
        # 3 vs 3 at best gives 1 / C(6, 3) = 0.05, not below it; medians 0.2 < 0.5 still
        (v1, v2), p = fr.level_verdict({"large": [0.1, 0.2, 0.3]}, {"large": [0.4, 0.5, 0.6]})
        self.assertEqual((v1, v2), (True, False))
        self.assertAlmostEqual(p["large"], 0.05)
        # a second scale whose staying median is the higher breaks (V1), not (V2)
        (v1, v2), _ = fr.level_verdict({**stay, "small": [0.5, 0.6, 0.7]}, {**leave, "small": [0.1, 0.2, 0.3, 0.4]})
        self.assertEqual((v1, v2), (False, True))
        self.assertEqual(fr.level_verdict({"large": []}, leave), ([None, None], {}))

    def test_the_validity_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        totals = {(12, "stay", "(t1)"): (2, 60, 119),    # 60 of 119 is above half
                  (12, "stay", "(g)"): (0, 59, 119),     # 59 is below half
                  (12, "leave", "(g)"): (100, 187, 187),
                  (3, "stay", "(t0)"): (20, 40, 204), (3, "leave", "(t0)"): (10, 17, 102)}  # 30 of 306, below 30.6
        shares = {"stay": [0.2, 0.3, 0.9], "leave": [0.4, 0.5]}   # medians 0.3 < 0.45
        self.assertEqual(fr.validity_verdict(totals, shares), [True, True, True, True])
        totals.update({(12, "stay", "(t1)"): (0, 59, 119), (12, "stay", "(g)"): (0, 60, 119),
                       (3, "leave", "(t0)"): (11, 17, 102)})
        self.assertEqual(fr.validity_verdict(totals, {"stay": [0.45], "leave": [0.4, 0.5]}),
                         [False, False, False, False])            # 31 of 306; 0.45 is not below 0.45
        self.assertEqual(fr.validity_verdict({}, {"stay": [0.1]}), [None, None, None, None])

    def test_the_validity_thresholds_are_the_codes_that_set_them(self):
        from msnav import fidelity_report as fr
        from msnav import stages
        e97aea1 = next(v for v in stages.HISTORY if v["name"] == "authors_at_e97aea1")
        self.assertEqual(fr.VALIDITY_THRESHOLDS["(t1)"], e97aea1["set"]["params.validity_threshold"])
        rule = next(v for v in stages.HISTORY_MASK if v["name"] == "authors_at_e97aea1_rule_of_0db6241")
        self.assertEqual(fr.VALIDITY_THRESHOLDS["(t0)"], rule["set"]["params.validity_threshold"])
        self.assertEqual(fr.VALIDITY_MAPS, ("stored", "(r)", "(t1)", "(t0)", "(g)"))

    def test_the_grouped_flow_counts_split_the_mappings_by_their_stored_flows(self):
        import contextlib
        from types import SimpleNamespace
        from unittest import mock
        from msnav import fidelity_report as fr
        v3, v12 = (next(n for n, h in fr.curve_hours().items() if h == hours) for hours in (3, 12))
        goal, past, held = ("goal", True), ("held", True), ("held", False)       # (outcome, past the wall)
        crossing = lambda past: fr.TrialCrossing(False, 500, 0, past, 4, 0, 0, None, False, False)  # noqa: E731
        crossings = {(12, 1): crossing(2), (3, 1): crossing(1), (12, 2): crossing(1)}  # 2 of 4 leave, 1 stays
        stored = {(v12, 1): (0, 0, 0, 0, [goal, past, held, held]), (v3, 1): (0, 0, 0, 0, [held] * 4),
                  (v12, 2): (0, 0, 0, 0, [past, held, held, held])}
        altered = {(v12, 2): {"x": [goal] * 4}, (v12, 1): {"x": [held] * 4}, (v3, 1): {"x": [past] * 4}}
        res = SimpleNamespace(world_data={fr.FLOW_WORLD: None})
        with mock.patch.object(fr, "load", lambda path: contextlib.nullcontext(res)), \
                mock.patch.object(fr, "_trial_crossings", return_value=crossings), \
                mock.patch.object(fr, "_curve_flows", return_value=stored), \
                mock.patch.object(fr, "_reordered_flows", return_value={k: {"stored order": [goal, held, held, held]}
                                                                        for k in stored}), \
                mock.patch.object(fr, "_past_the_wall", lambda flow, world: flow[1]):
            totals, found = fr._grouped_flow_counts([("f", "n")], ("stored", "(r)", "x"), lambda p, n: altered)
        self.assertEqual([x[:3] for x in found], [(1, 3, "stay"), (1, 12, "leave"), (2, 12, "stay")])
        self.assertEqual(found[1][4], [(1, 2, 4), (1, 1, 4), (0, 0, 4)])
        self.assertEqual(totals[(12, "stay", "x")], (4, 4, 4))
        self.assertEqual(totals[(3, "stay", "stored")], (0, 0, 4))
        self.assertEqual(totals[(12, "stay", "(r)")], (1, 1, 4))
        self.assertEqual(fr._group_sums(totals, ("stored", "x")),
                         [["3 h", "stay", "0 of 4 (0)", "0 of 4 (4)"], ["12 h", "stay", "0 of 4 (1)", "4 of 4 (4)"],
                          ["12 h", "leave", "1 of 4 (2)", "0 of 4 (0)"]])

    def test_the_one_scale_values_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        totals = {(12, "stay", "large"): (0, 60, 119), (12, "stay", "small"): (50, 59, 119),
                  (12, "stay", "medium"): (0, 0, 119), (12, "leave", "large"): (0, 0, 187)}
        self.assertEqual(fr.one_scale_values_verdict(totals), [True, True, True])
        totals.update({(12, "stay", "large"): (0, 59, 119), (12, "stay", "small"): (0, 60, 119),
                       (12, "stay", "medium"): (60, 60, 119)})
        self.assertEqual(fr.one_scale_values_verdict(totals), [False, False, False])
        self.assertEqual(fr.one_scale_values_verdict({}), [None, None, None])

    def test_the_medium_scale_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        totals = {(12, "stay", "medium alone"): (0, 59, 119), (12, "stay", "medium alone (r)"): (50, 60, 119)}
        self.assertEqual(fr.medium_scale_verdict(totals, [0.2, 0.5, 0.9]), [True, True, True])   # median 0.5
        totals = {(12, "stay", "medium alone"): (0, 60, 119), (12, "stay", "medium alone (r)"): (59, 59, 119)}
        self.assertEqual(fr.medium_scale_verdict(totals, [0.2, 0.4, 0.9]), [False, False, False])
        self.assertEqual(fr.medium_scale_verdict({}, []), [None, None, None])

    def test_the_lead_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        totals = {(12, "stay", "without large"): (0, 60, 119), (12, "leave", "without large"): (100, 150, 187),
                  (12, "leave", "stored"): (128, 176, 187)}
        self.assertEqual(fr.lead_verdict(totals, [0.6, 0.9, float("nan")]), [True, True, True])  # NaN: not asked
        totals.update({(12, "stay", "without large"): (0, 59, 119), (12, "leave", "without large"): (128, 150, 187)})
        self.assertEqual(fr.lead_verdict(totals, [0.6, 0.5]), [False, False, False])   # 0.5 is not most
        self.assertEqual(fr.lead_verdict({}, [float("nan")]), [None, None, None])

    def test_the_large_map_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        totals = {(12, "stay", "(i)"): (0, 60, 119), (12, "stay", "(l)"): (59, 59, 119),
                  (12, "leave", "(l)"): (187, 187, 187)}                      # the leaving mappings not asked
        self.assertEqual(fr.large_map_verdict(totals), [True, False])
        self.assertEqual(fr.large_map_verdict({(12, "stay", "(l)"): (0, 60, 119)}), [None, True])

    def test_the_large_reading_verdict_asks_that_the_readings_not_set_the_groups_apart(self):
        from msnav import fidelity_report as fr
        # every staying reading below every leaving one: the exact one-sided p is 1 / C(7, 3) = 1/35
        held, p = fr.large_reading_verdict([0.1, 0.2, 0.3], [0.4, 0.5, 0.6, 0.7])
        self.assertFalse(held)
        self.assertAlmostEqual(p, 1 / 35)
        held, p = fr.large_reading_verdict([0.5, 0.6, 0.7], [0.1, 0.2, 0.3, 0.4])   # the other way: p = 1
        self.assertTrue(held)
        self.assertAlmostEqual(p, 1.0)
        held, p = fr.large_reading_verdict([], [0.4])
        self.assertIsNone(held)
        self.assertTrue(np.isnan(p))

    def test_the_twelve_hour_groups_read_the_12_h_mappings_by_their_stored_flows(self):
        from unittest import mock
        from msnav import fidelity_report as fr
        v3, v12 = (next(n for n, h in fr.curve_hours().items() if h == hours) for hours in (3, 12))
        crossing = lambda past: fr.TrialCrossing(False, 500, 0, past, 4, 0, 0, None, False, False)  # noqa: E731
        crossings = {(12, 2): crossing(2), (12, 1): crossing(1), (3, 1): crossing(4)}   # 2 of 4: leave
        read = {(v12, 2): {"small": (0.2, 9.0), "large": (0.5, 9.0)}, (v12, 1): {"small": (0.1, 9.0)},
                (v3, 1): {"small": (0.9, 9.0)}}                     # 3 h: not read
        with mock.patch.object(fr, "_trial_crossings", return_value=crossings):
            mappings, groups = fr._twelve_hour_groups([("f", "n")], lambda p, n: read, lambda x: x[0])
        self.assertEqual([m[:4] for m in mappings], [(1, 1, 4, "stay"), (2, 2, 4, "leave")])
        self.assertEqual(groups, {"stay": {"small": [0.1]}, "leave": {"small": [0.2], "large": [0.5]}})
        self.assertEqual(fr._flows_group(crossing(2)), "leave")
        self.assertEqual(fr._flows_group(crossing(1)), "stay")

    def test_the_lead_trials_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        c = lambda steps, past, crossing, escaped: fr.TrialCrossing(  # noqa: E731
            False, steps, 0, past, 17, 0, 0, crossing, True, escaped)
        found = [(12, "stay", c(900, 0, None, False), c(900, 0, None, False), c(300, 9, 200, False)),  # (J4), faster
                 (12, "stay", c(700, 0, None, False), c(700, 0, None, False), c(800, 8, None, False)),  # 8 of 17: not
                 (12, "stay", c(600, 0, None, False), c(600, 0, None, False), c(500, 17, 150, False)),
                 (12, "leave", c(200, 17, 150, False), c(200, 17, 150, False), c(9000, 17, None, False)),
                 (3, "stay", c(9000, 0, None, False), c(9000, 0, None, False), c(100, 17, None, False))]
        self.assertEqual(fr.lead_trials_verdict(found), [True, True, True])     # faster at 2 of 3
        found[2] = (12, "stay", c(600, 0, None, False), c(601, 0, None, False), c(700, 17, 150, True))
        # an escape before the crossing breaks (J4); slower at 2 of 3 breaks (J5); 600 != 601 breaks (J6)
        self.assertEqual(fr.lead_trials_verdict(found), [False, False, False])
        self.assertEqual(fr.lead_trials_verdict([]), [None, None, None])

    def test_a_trial_follows_its_flows_as_the_escape_crossing_rule_says(self):
        from msnav import fidelity_report as fr
        c = lambda past, crossing, escaped: fr.TrialCrossing(  # noqa: E731
            False, 500, 0, past, 17, 0, 0, crossing, True, escaped)
        self.assertTrue(fr.follows_flows(c(9, 150, False)))       # 9 of 17 leave: crossed, no escape before
        self.assertFalse(fr.follows_flows(c(9, 150, True)))       # ... but after an escape
        self.assertFalse(fr.follows_flows(c(9, None, False)))     # ... or never
        self.assertTrue(fr.follows_flows(c(8, None, False)))      # 8 of 17 stay: never crossed
        self.assertTrue(fr.follows_flows(c(8, 900, True)))        # ... or after an escape
        self.assertFalse(fr.follows_flows(c(8, 150, False)))      # ... not on its own drives

    def test_a_gated_preplay_grid_keeps_its_q_values_only_where_the_gate_is_valid(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        rng = np.random.default_rng(7)
        rates = rng.random((6, 2, 3))
        rates[:, 1, 2] = np.nan                                   # a closed cell
        net = lambda scale: SimpleNamespace(  # noqa: E731
            adjacency_a=rng.random((6, 6)), adjacency_b=rng.random((6, 6)), reward=scale * rng.random(6))
        values, gate = why.PreplayGrid(rates, net(1.0), 1e-4, 1e6), why.PreplayGrid(rates, net(0.2), 1e-4, 1e6)
        peak = gate[np.arange(5)].max(axis=1)
        threshold = float(np.median(peak))                        # some cells at or above it, some below
        gated = why.GatedPreplayGrid(rates, values.net, gate, 1e-4, 1e6, threshold)
        got, want = gated[np.arange(5)], values[np.arange(5)]
        np.testing.assert_allclose(got[peak >= threshold], want[peak >= threshold], rtol=1e-12)
        self.assertTrue((got[peak < threshold] == 0).all() and (peak < threshold).any())
        self.assertTrue((want[peak < threshold] > 0).any())       # the gate, not the values, made those 0s
        np.testing.assert_array_equal(gated.open, values.open)

    def test_the_later_crossing_verdict_asks_only_the_trials_after_trial_0_that_crossed(self):
        from msnav import fidelity_report as fr
        c = lambda crossing, escaped: (False, 900, 5, 5, crossing, True, escaped)  # noqa: E731
        crossings = {(1, 0): c(300, False),                    # trial 0: not asked
                     (1, 1): c(700, True), (1, 2): c(None, False), (2, 1): c(800, True)}
        self.assertTrue(fr.later_crossing_verdict(crossings))
        crossings[(2, 2)] = c(850, False)                        # a crossing with no escape before
        self.assertFalse(fr.later_crossing_verdict(crossings))
        self.assertIsNone(fr.later_crossing_verdict({(1, 0): c(300, True), (1, 1): c(None, False)}))

    def test_the_escape_crossing_row_says_what_the_trial_did(self):
        from msnav import fidelity_report as fr
        row = fr._crossing_row((3, 13), fr.TrialCrossing(True, 12000, 0, 2, 17, 50, 49, 11000, False, True))
        self.assertEqual(row, ["13", "3 h", "12000 (timed out)", "0 of 17 (2)", "50 (49)", "11000", "exploring",
                               "yes"])
        row = fr._crossing_row((12, 14), fr.TrialCrossing(False, 240, 17, 17, 17, 0, 0, None, False, False))
        self.assertEqual(row, ["14", "12 h", "240", "17 of 17 (17)", "0 (0)", "-", "-", "-"])

    def test_a_test_beside_the_ramp_and_the_stored_order_keeps_its_columns_in_order(self):
        from unittest import mock
        from msnav import fidelity_report as fr
        key = ("v", 1)
        with mock.patch.object(fr, "_ideal_flows", return_value={key: {"every": ["r"], "large": ["x"]}}), \
                mock.patch.object(fr, "_reordered_flows", return_value={key: {"stored order": ["o"]}}):
            altered, kinds = fr._beside_ramp_and_order(("f", "n"), {key: {"b": ["b"], "a": ["a"]}})
        self.assertEqual(kinds, ("stored", "ramp", "stored order", "b", "a"))
        self.assertEqual(altered, {key: {"ramp": ["r"], "stored order": ["o"], "b": ["b"], "a": ["a"]}})

    def test_the_one_scale_order_verdict_reads_both_parts(self):
        from msnav import fidelity_report as fr
        goal = {(12, "stored order"): (51, 102), (12, "large"): (51, 102), (12, "small"): (25, 102),
                (12, "medium"): (0, 102)}
        self.assertEqual(fr.one_scale_order_verdict(goal), [True, True])     # 25 < 25.5
        goal[(12, "large")], goal[(12, "medium")] = (50, 102), (26, 102)
        self.assertEqual(fr.one_scale_order_verdict(goal), [False, False])
        self.assertEqual(fr.one_scale_order_verdict({}), [None, None])

    def test_the_way_round_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        rows = {3: {"medium": {"round": [0.6, 0.7], "stored": [0.1, 0.1]}, "large": {"round": [0.4], "stored": [0.0]}},
                12: {"medium": {"round": [0.9], "stored": [0.6, 0.6]}, "large": {"round": [0.5], "stored": [0.4]}}}
        self.assertEqual(fr.way_round_verdict(rows, {3: (34, 102)}), [True, True, True])
        rows[3]["medium"]["round"] = [0.5, 0.6]                     # a median of 0.55, below 0.6
        rows[3]["large"]["round"] = [0.3]
        self.assertEqual(fr.way_round_verdict(rows, {3: (33, 102)}), [False, False, False])
        self.assertEqual(fr.way_round_verdict({}, {}), [None, None, None])

    def test_the_far_link_verdict_reads_every_part(self):
        from msnav import fidelity_report as fr
        cell = lambda spread, stored, weights, stored_map, reading: {  # noqa: E731
            "spread": spread, "stored": stored, "weights": weights, "stored map": stored_map, "map": reading}
        rows = {3: {"small": cell([0.95] * 6, [0.1] * 6, [0.8] * 6, [0.1] * 6, [0.7] * 6),
                    "medium": cell([0.92] * 6, [0.1] * 6, [0.6] * 6, [0.2] * 6, [0.5] * 6)},
                12: {"small": cell([0.99] * 6, [0.75] * 6, [0.9] * 5 + [0.7], [0.7] * 6, [0.9] * 6),
                     "medium": cell([0.9] * 6, [0.6] * 6, [0.8] * 6, [0.6] * 6, [0.8] * 6)}}
        self.assertEqual(fr.far_link_verdict(rows), [True, True, True, True, True])
        rows[3]["medium"]["spread"] = [0.85] * 6            # one scale's spread below 0.9
        rows[12]["small"]["weights"] = [0.9] * 4 + [0.7] * 2  # better at 4 seeds of 6 only
        rows[3]["medium"]["weights"] = [0.5] * 6            # below 12 h's stored 0.6
        rows[3]["small"]["map"] = [0.65] * 6                # below 12 h's stored map 0.7
        rows[3]["small"]["weights"] = [0.7] * 6             # below 12 h's stored 0.75
        self.assertEqual(fr.far_link_verdict(rows), [False, False, False, False, False])
        self.assertEqual(fr.far_link_verdict({}), [None, None, None, None, None])

    def test_the_sized_replay_multiplies_the_adjacency(self):
        from types import SimpleNamespace
        from msnav import fidelity_why as why
        self.assertAlmostEqual(why.adjacency_norm(SimpleNamespace(adjacency_a=np.array([[3.0]]),
                                                                  adjacency_b=np.array([[0.0, 4.0]]))), 5.0)
        params = {"replay_steps": 4, "replay_tau": 6.0, "replay_norm": "linf", "reward_epsilon": 1e-4,
                  "reward_clamp": 1e6}
        rng = np.random.default_rng(5)
        a, b = rng.uniform(0, 0.1, (49, 49)), rng.uniform(-0.05, 0.05, (49, 49))
        v = np.zeros(49)
        v[[45, 46]] = [1.0, 0.6]
        w0 = rng.normal(0, 1e-4, 49)
        net = SimpleNamespace(adjacency_a=a, adjacency_b=b, activity={"v": v},
                              reward_lasting=w0 + why.replay_update(why.graph_replay(a, b, v, 4, 6.0, "linf")))
        # factor 3: the replay of 3 A and 3 B from the same start, added to the same initial weights
        by_hand = w0 + why.replay_update(why.graph_replay(3 * a, 3 * b, v, 4, 6.0, "linf"))
        self.assertEqual(why.replay_again(self.ms, self.rates, net, self.world, params, factor=3.0)[0],
                         why.weight_reading(self.ms, self.rates, by_hand, self.world))


class SectionsInPlace(unittest.TestCase):
    """scripts/fidelity --stage report --sections: named sections written into docs/fidelity.md in place."""

    HEAD = "# Fidelity\n\nGenerated by `scripts/fidelity report` (commit abc). Do not edit by hand.\n\n"
    BODY = ("## In short\n\nThe computed paragraph.\n\nThe old summary.\n\n## How the study ran\n\nRuns.\n\n"
            "## Why: the mechanisms\n\n#### Alpha\n\nold alpha\n\n| a |\n|---|\n\n#### Beta\n\nold beta\n\n"
            "##### Beta's detail\n\nold detail\n\n#### Beta's second part\n\nold second\n\n"
            "### Reading the mechanisms\n\nold notes\n")

    def setUp(self):
        import tempfile
        self.root = Path(tempfile.mkdtemp())
        self.addCleanup(__import__("shutil").rmtree, self.root)
        (self.root / "docs").mkdir()
        self.doc = self.root / "docs" / "fidelity.md"
        self.doc.write_text(self.HEAD + self.BODY)
        (self.root / "docs" / "fidelity-why.md").write_text("### Reading the mechanisms\n\nnew notes\n")
        (self.root / "docs" / "fidelity-summary.md").write_text("The new summary.\n")

    alpha_more = ""  # more of alpha's new text

    def write(self, *names):
        from unittest import mock
        from msnav import fidelity_report as fr

        def section(heading, text):
            f = (lambda results: [f"#### {heading}\n\n", text]) if heading else (lambda results: [])
            f.__name__ = (heading or "delta").lower()
            return f
        sections = (section("Alpha", "new alpha\n\n" + self.alpha_more),
                    section("Beta", "new beta\n\n#### Beta's second part\n\nnew second\n\n"),
                    section("Gamma", "gamma\n\n"), section(None, ""))
        with mock.patch.object(fr, "why_sections", lambda: (sections, ())):
            fr.write_sections(self.root, self.root / "results", list(names))

    def test_a_new_section_goes_after_the_one_before_it(self):
        self.write("beta", "gamma")
        got = self.doc.read_text()
        # beta's two parts replaced together (its deeper heading with them), gamma after them
        self.assertIn("#### Alpha\n\nold alpha\n\n| a |\n|---|\n\n#### Beta\n\nnew beta\n\n#### Beta's second part\n\n"
                      "new second\n\n#### Gamma\n\ngamma\n\n### Reading the mechanisms\n\nnew notes\n", got)
        self.assertFalse(any(x in got for x in ("old beta", "old detail", "old second", "old notes")))
        self.assertTrue(got.endswith("new notes\n"))
        self.assertIn("## In short\n\nThe computed paragraph.\n\nThe new summary.\n\n## How the study ran\n", got)
        head = self.HEAD + fr_note("`beta`, `gamma`")
        self.assertTrue(got.startswith(head), got[:300])
        # a second run replaces a section in place and adds its entry to the header's
        self.write("alpha")
        got = self.doc.read_text()
        self.assertIn("#### Alpha\n\nnew alpha\n\n#### Beta\n\nnew beta\n\n#### Beta's second part", got)
        self.assertEqual(got.count("#### Gamma"), 1)
        self.assertIn("`beta`, `gamma` (commit ", got.split("\n\n")[2])
        self.assertIn("; `alpha` (commit ", got.split("\n\n")[2])
        # writing beta again names it once, at its last writing: the first entry keeps gamma alone
        self.write("beta")
        note = self.doc.read_text().split("\n\n")[2]
        entry = r"\(commit [0-9a-f]*\)"
        self.assertRegex(note, rf": `gamma` {entry}; `alpha` {entry}; `beta` {entry}\.$")
        self.write("alpha", "beta", "gamma")                    # every entry written again: one entry left
        note = self.doc.read_text().split("\n\n")[2]
        self.assertRegex(note, rf": `alpha`, `beta`, `gamma` {entry}\.$")

    def test_a_section_with_nowhere_to_go_or_no_files_leaves_the_file_as_it_was(self):
        for names, says in ((("gamma",), "name beta too"), (("delta",), "no result files"),
                            (("alpha", "omega"), "no section omega")):
            with self.subTest(names=names):
                with self.assertRaises(SystemExit) as e:
                    self.write(*names)
                self.assertIn(says, str(e.exception))
                self.assertEqual(self.doc.read_text(), self.HEAD + self.BODY)
        self.alpha_more = "#### Alpha's new part\n\nmore\n\n"                 # a heading the file lacks
        with self.assertRaises(SystemExit) as e:
            self.write("alpha")
        self.assertIn("other headings", str(e.exception))
        self.assertEqual(self.doc.read_text(), self.HEAD + self.BODY)
        self.assertEqual([p.name for p in (self.root / "docs").iterdir() if p.name.startswith(".")], [])  # no part

    def test_the_run_table_is_computed_again_and_keeps_the_rows_of_stages_whose_files_are_absent(self):
        import json
        from msnav import stages
        old = ("| file | size | protocol | variants | root seeds | wall time |\n|---|---|---|---|---|---|\n"
               "| history/exp1_history_norm_trials | an old label | 1 trial per world and strategy | 2 | 1, 2 "
               "| 3 min |\n"
               "| exp9_gone | no stage | - | 1 | 1 | 1 min |\n")
        self.doc.write_text(self.HEAD + self.BODY.replace("Runs.\n\n", old + "\nOld total.\n\n"))
        (self.root / "results" / "history").mkdir(parents=True)
        (self.root / "results" / "history" / "times.json").write_text(json.dumps({"exp1_history_norm_trials": 600.0}))
        self.write("alpha")
        got = self.doc.read_text()
        how = got[got.index("## How the study ran\n"):got.index("## Why: the mechanisms")]
        # the absent stage's row kept, with the stage's label and its wall time read again; a row of no stage gone
        row = (f"| history/exp1_history_norm_trials | {stages.STAGES['history_norm_trials'].label} | 1 trial per world "
               "and strategy | 2 | 1, 2 | 10 min |")
        self.assertIn(row, how)
        self.assertNotIn("exp9_gone", how)
        self.assertNotIn("Old total.", how)
        self.assertIn("add up to 0.2 h (0 min for the main study; 0.2 h for the history study's, in "
                      "`results/fidelity/history/`)", how)
        self.assertIn("#### Alpha\n\nnew alpha", got)

    def test_in_short_is_computed_again_where_the_full_size_files_are_here(self):
        from unittest import mock
        from msnav import fidelity_report as fr
        fresh = ["## In short\n\n", "A fresh paragraph.\n\n", "The new summary.\n\n"]
        with mock.patch.object(fr, "in_short", lambda root, results: fresh):
            self.write("alpha")
        got = self.doc.read_text()
        self.assertIn("## In short\n\nA fresh paragraph.\n\nThe new summary.\n\n## How the study ran\n", got)
        self.assertNotIn("The computed paragraph.", got)

    def test_the_header_names_each_section_once_at_its_last_writing(self):
        from msnav import fidelity_report as fr
        # c is written now; b was written again at commit 2, so the first entry keeps a alone
        self.assertEqual(fr._sections_entries("`a`, `b` (commit 1); `b`, `c` (commit 2)", {"c": ""}),
                         [(["a"], "1"), (["b"], "2")])
        self.assertEqual(fr._sections_entries("`a` (commit 1)", {"a": ""}), [])


def trial_reading(k, res):
    """The k-th test of fidelity_why.away_readings (AWAY_READINGS: away, side, ahead) on trial 0 of `res`."""
    from msnav import fidelity_why as why
    found = why._away_geometry(res, 0, res.trials.iloc[0], why.AWAY_FROM_M)
    return None if found is None else why.AWAY_READINGS[k](found, why.AWAY_APART_DEG)


def file_reading(k, res, first):
    """The k-th test of fidelity_why.away_readings over `res`'s first attempts from episode `first` on."""
    from msnav import fidelity_why as why
    return {key: got[k] for key, got in why.away_readings(res, first).items()}


def fr_note(entry):
    from msnav import fidelity_report as fr
    return f"{fr.SECTIONS_NOTE}{entry} (commit "
