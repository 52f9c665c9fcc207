"""The network file of `msnav map` read by the msnav package (python/msnav/networks.py):
every scale's weights with consistent shapes, and the reward weights of a saved
network, read over the place fields the run drew from it, give the run's own reward
map, which peaks near the goal (runs the real binary)."""
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))
import msnav  # noqa: E402
from msnav.networks import reward_rates  # noqa: E402

MSNAV = os.environ.get("MSNAV_BIN")
SETS = ["worlds=[../worlds/env1_open.yaml]", "trials=1", "mapping.oja_hours=0.05", "mapping.adjacency_hours=0.05",
        "time_limit_minutes=4", "maps.resolution=0.5"]


@unittest.skipUnless(MSNAV and os.path.exists(MSNAV), "MSNAV_BIN (the built msnav) is not set")
class SavedNetworks(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        experiment = str(REPO / "experiments" / "smoke.yaml")
        sets = [a for s in SETS for a in ("--set", s)]
        cls.networks = os.path.join(cls.tmp.name, "networks.h5")
        cls.results = os.path.join(cls.tmp.name, "results.h5")
        subprocess.run([MSNAV, "map", experiment, "--quiet", "--out", cls.networks, *sets], check=True)
        subprocess.run([MSNAV, "run", experiment, "--quiet", "--out", cls.results, "--networks", cls.networks, *sets],
                       check=True)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_every_scale_has_its_weights(self):
        with msnav.load_networks(self.networks) as nets:
            self.assertEqual(nets.keys, [("default", 1, "env1_open")])
            net = nets.network("env1_open")
            self.assertEqual(list(net.scales), ["small", "medium", "large"])
            self.assertRegex(net.network_key, r"^[0-9a-f]{16}$")
            self.assertRegex(net.mapping_key, r"^[0-9a-f]{16}$")
            self.assertTrue(net.discovery["reached_goal"])
            self.assertEqual(net.discovery["trajectory"].shape, (net.discovery["steps"], 3))
            for s in net.scales.values():
                n = s.n_place
                self.assertEqual(s.reward.shape, (n,))
                self.assertEqual(s.adjacency().shape, (8, n, n))
                np.testing.assert_array_equal(s.adjacency(0), s.adjacency_a)
                np.testing.assert_array_equal(s.adjacency(2), s.adjacency_b)
                self.assertEqual(s.activity["v"].shape, (n,))
                self.assertTrue(np.all(np.isfinite(s.w_pb)) and np.any(s.w_pb != 0))

    def test_reward_map_from_the_network_is_the_runs_and_peaks_near_the_goal(self):
        with msnav.load_networks(self.networks) as nets, msnav.load(self.results) as res:
            net = nets.network("env1_open")
            maps = res.map_set("env1_open")
            goal = res.world_data["env1_open"].goal
            for name, scale in net.scales.items():
                with self.subTest(scale=name):
                    drawn = reward_rates(scale.reward, maps.place_rates(name))
                    stored = maps.reward(name)
                    free = np.isfinite(stored)
                    np.testing.assert_allclose(drawn[free], stored[free], rtol=1e-4, atol=1e-6)
                    # Near the goal (within 2 m) the map reaches its peak, within 10 %
                    # (a broad scale's normalised rate may tie at a far corner), and is
                    # higher on average than elsewhere.
                    x, y = np.meshgrid(maps.x, maps.y)
                    near = np.hypot(x - goal[0], y - goal[1]) < 2.0
                    self.assertGreaterEqual(np.nanmax(drawn[near]), 0.9 * np.nanmax(drawn))
                    self.assertGreater(np.mean(drawn[near & free]), np.mean(drawn[~near & free]))

    def test_a_results_file_is_not_a_network_file(self):
        with self.assertRaises(msnav.NetworksError):
            msnav.load_networks(self.results)


if __name__ == "__main__":
    unittest.main()
