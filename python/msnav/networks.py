"""Saved networks: a network file written by `msnav map` (docs/results-format.md,
Network files), its learned weights per mapping and scale.

    import msnav
    with msnav.load_networks("networks.h5") as nets:
        net = nets.network("env1_open")            # root seed and variant when several
        large = net.scales["large"]
        large.w_pb                                 # n_place x n_bvc, BVC -> place cell
        large.adjacency(2)                         # W[2] (heading 90 deg), n_place x n_place
        large.reward                               # n_place, place cell -> reward cell

With a result file of the same run, `reward_rates` turns a network's reward weights
and a map set's place fields into the reward map the model reads.
"""

from dataclasses import dataclass, field

import h5py
import numpy as np

FILE_TYPE = "msnav-networks"
FORMAT_VERSIONS = (1, 2)  # 2 adds each network's network_key
HEADINGS = 8

# cos and sin of the basis headings k * 45 deg, exact at the axes (as the model's are).
_H = np.sqrt(0.5)
BASIS_COS = np.array([1, _H, 0, -_H, -1, -_H, 0, _H])
BASIS_SIN = np.array([0, _H, 1, _H, 0, -_H, -1, -_H])


class NetworksError(ValueError):
    """The file is not a readable msnav network file, or lacks what was asked for."""


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


@dataclass
class ScaleNetwork:
    """One scale's learned weights and the activity at the goal (arrays, float32)."""
    name: str
    w_pb: np.ndarray            # n_place x n_bvc
    adjacency_a: np.ndarray     # n_place x n_place: W[k] = cos(k 45deg) A + sin(k 45deg) B
    adjacency_b: np.ndarray
    reward: np.ndarray          # n_place
    reward_lasting: np.ndarray  # n_place
    activity: dict = field(repr=False)  # the datasets and attributes of .../activity

    @property
    def n_place(self):
        return self.w_pb.shape[0]

    def adjacency(self, k=None):
        """W[k][i][j] (from cell j to cell i) for heading k, or all eight: 8 x n x n."""
        if k is None:
            return np.stack([self.adjacency(h) for h in range(HEADINGS)])
        return BASIS_COS[k] * self.adjacency_a + BASIS_SIN[k] * self.adjacency_b


@dataclass
class Network:
    """The network of one mapping: a world mapped for a root seed under one mapping key."""
    variant: str
    root_seed: int
    world: str
    mapping_key: str
    network_key: str         # what `msnav run --networks` matches (format 2; '' in format 1)
    mapping_seed: int
    variants: list           # every variant that shares this mapping
    config_hash: str         # of `variant`'s configuration
    scales: dict             # name -> ScaleNetwork, in the experiment's scale order
    discovery: dict          # steps, reached_goal, timed_out, sim_time_s, trajectory, dominant_scale


def reward_rates(reward, place_rates, epsilon=1e-4, clamp=1e6):
    """The reward-cell rate over a map set's grid: sum_i w_i v_i / max(sum_i |v_i|, epsilon),
    clamped to [0, clamp] (model/reward_cells.cpp; the defaults are the model's). `place_rates`
    is n_place x ny x nx (NaN inside obstacles); returns ny x nx."""
    v = np.asarray(place_rates, dtype=float)
    w = np.asarray(reward, dtype=float)
    r = np.tensordot(w, v, axes=1) / np.maximum(np.abs(v).sum(axis=0), epsilon)
    return r if clamp is None else np.clip(r, 0.0, clamp)


class Networks:
    """An open network file; the networks are read when asked for."""

    def __init__(self, path):
        self.path = str(path)
        try:
            self.h5 = h5py.File(self.path, "r")
        except OSError as err:
            raise NetworksError(f"{self.path}: not an HDF5 file, or unreadable ({err})") from None
        attrs = self.h5.attrs
        if _text(attrs.get("file_type", "")) != FILE_TYPE:
            self.h5.close()
            raise NetworksError(f"{self.path}: not an msnav network file (msnav map writes them)")
        if int(attrs["format_version"]) not in FORMAT_VERSIONS:
            self.h5.close()
            raise NetworksError(f"{self.path}: network format {int(attrs['format_version'])} is not supported")
        self.experiment = _text(attrs["experiment"])
        self.config_hash = _text(attrs["config_hash"])
        self.numerics = _text(attrs["numerics"])
        self.keys = []  # (variant, root_seed, world) of every network in the file
        for variant, seeds in self.h5.get("networks", {}).items():
            for seed, worlds in seeds.items():
                for world in worlds:
                    self.keys.append((variant, int(seed.removeprefix("seed_")), world))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        self.h5.close()

    def __repr__(self):
        return f"Networks({self.path!r}, {len(self.keys)} networks)"

    def network(self, world, root_seed=None, variant=None):
        """The network of `world`; root_seed and variant may be left out when the file
        holds one choice of them for that world."""
        found = [k for k in self.keys if k[2] == world and (root_seed is None or k[1] == root_seed)
                 and (variant is None or k[0] == variant)]
        if len(found) != 1:
            held = ", ".join(f"{w} seed {s} ({v})" for v, s, w in self.keys) or "none"
            what = "no network" if not found else "several networks (name root_seed and variant)"
            raise NetworksError(f"{self.path}: {what} of {world}; the file holds {held}")
        variant, seed, world = found[0]
        where = f"networks/{variant}/seed_{seed}/{world}"
        g = self.h5[where]
        try:
            scales = {}
            for name in [_text(s) for s in g.attrs["scale_names"]]:
                s = g[f"scales/{name}"]
                act = s["activity"]
                activity = {k: act[k][()] for k in act}
                activity.update({k: act.attrs[k][()] for k in act.attrs})
                scales[name] = ScaleNetwork(name=name, w_pb=s["w_pb"][()], adjacency_a=s["adjacency_a"][()],
                                            adjacency_b=s["adjacency_b"][()], reward=s["reward"][()],
                                            reward_lasting=s["reward_lasting"][()], activity=activity)
            d = g["discovery"]
            discovery = {k: d.attrs[k][()] for k in d.attrs}
            discovery.update({k: d[k][()] for k in d})
            return Network(variant=variant, root_seed=seed, world=_text(g.attrs["world"]),
                           mapping_key=_text(g.attrs["mapping_key"]),
                           network_key=_text(g.attrs["network_key"]) if "network_key" in g.attrs else "",
                           mapping_seed=int(g.attrs["mapping_seed"]),
                           variants=[_text(v) for v in g.attrs["variants"]],
                           config_hash=_text(g.attrs["config_hash"]), scales=scales, discovery=discovery)
        except (KeyError, OSError) as err:
            raise NetworksError(f"{self.path}: cannot read /{where} (truncated or corrupt?): {err}") from None


def load_networks(path):
    """Opens a network file (use it in a with statement, or close it)."""
    return Networks(path)
