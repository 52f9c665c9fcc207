"""The worlds and map sets of a results file (/worlds, /maps), in both layouts:

    v1: /maps/<world>/mapping, /maps/<world>/<strategy>/run_<r>/episode_<e>
    v2: /maps/<variant>/seed_<root_seed>/<world>/... (the same below; soft links
        where variants share a mapping, which h5py follows)
"""

import re
from dataclasses import dataclass, field

import h5py
import numpy as np
import pandas as pd

WORLD_ITEMS = {"arena_size": (2,), "walls": (None, 5), "start": (3,), "goal": (3,)}


@dataclass
class World:
    name: str
    arena_size: np.ndarray  # (2,) m
    walls: np.ndarray       # (K, 5): cx, cy, length, thickness, yaw (rad)
    start: np.ndarray       # (3,) x, y, heading (rad)
    goal: np.ndarray        # (3,) x, y, radius (m)


def read_world(h5, name, error):
    where = f"/worlds/{name}"
    if where not in h5:
        raise error(f"{where} is missing (world of rows in /trials)")
    values = {}
    for item, shape in WORLD_ITEMS.items():
        if item not in h5[where]:
            raise error(f"{where}/{item} is missing")
        data = np.asarray(h5[where][item][()], dtype=float)
        if data.size == 0 and item == "walls":
            data = data.reshape(0, 5)
        if data.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, data.shape)):
            want = " x ".join("K" if s is None else str(s) for s in shape)
            raise error(f"{where}/{item} has shape {data.shape}, expected {want}")
        values[item] = data
    return World(name=name, **values)


@dataclass
class MapSet:
    """One stored map set: grid x (nx), y (ny) in m and, per scale, (group path,
    sigma_r in m or None, n_cells or None). Arrays are read on demand."""
    where: str
    x: np.ndarray
    y: np.ndarray
    scales: dict
    h5: object = field(default=None, repr=False)
    error: type = field(default=ValueError, repr=False)

    def _read(self, where, rows=None):
        try:
            data = self.h5[where]
            return np.asarray(data[()] if rows is None else data[rows], dtype=float)
        except (OSError, KeyError, ValueError) as err:
            raise self.error(f"cannot read {where} (truncated or corrupt?): {err}") from None

    def _scale(self, scale):
        if scale not in self.scales:
            raise self.error(f"{self.where} has no scale {scale!r} (has {', '.join(self.scales)})")
        return self.scales[scale][0]

    def reward(self, scale):
        """The scale's reward-cell rate, ny x nx (NaN inside obstacles)."""
        return self._read(f"{self._scale(scale)}/reward")

    def place_rates(self, scale, cells=None):
        """Place-cell rates, n_cells x ny x nx (or the rows `cells`: an int, slice or list)."""
        return self._read(f"{self._scale(scale)}/place_rates", cells)

    def n_cells(self, scale):
        return self.h5[f"{self._scale(scale)}/place_rates"].shape[0]


def _ordered(preferred, found):
    return [n for n in preferred if n in found] + [n for n in found if n not in preferred]


def read_map_set(h5, where, scale_names, error):
    group = h5[where]
    for item in ("x", "y"):
        if item not in group:
            raise error(f"{where}/{item} is missing")
    x = np.asarray(group["x"][()], float)
    y = np.asarray(group["y"][()], float)
    if x.ndim != 1 or y.ndim != 1 or not x.size or not y.size:
        raise error(f"{where}: x and y must be non-empty 1-D (have {x.shape}, {y.shape})")
    scales = {}
    for scale in _ordered(scale_names, [k for k in group if isinstance(group[k], h5py.Group)]):
        sub = group[scale]
        for item, want in (("place_rates", (None, y.size, x.size)), ("reward", (y.size, x.size))):
            if item not in sub:
                raise error(f"{where}/{scale}/{item} is missing")
            shape = sub[item].shape
            if len(shape) != len(want) or any(w is not None and w != d for w, d in zip(want, shape)):
                text = " x ".join("n_cells" if w is None else str(w) for w in want)
                raise error(f"{where}/{scale}/{item} has shape {shape}, expected {text} "
                            "(ny x nx from y and x)")
        sigma, ncells = sub.attrs.get("sigma_r"), sub.attrs.get("n_cells")
        scales[scale] = (f"{where}/{scale}",
                         None if sigma is None else float(np.asarray(sigma)),
                         None if ncells is None else int(np.asarray(ncells)))
    return MapSet(where=where, x=x, y=y, scales=scales, h5=h5, error=error)


def _numbered(group, prefix):
    """{number: name} of the members named <prefix><number>, in numeric order."""
    found = {int(m.group(1)): k for k in group
             if (m := re.fullmatch(rf"{prefix}(\d+)", k)) and isinstance(group[k], h5py.Group)}
    return dict(sorted(found.items()))


def _world_maps(h5, base, kind, strategies, scale_names, error):
    """{key: MapSet} below `base` (= the world's map group): key "mapping" or
    (strategy, run, episode)."""
    if base not in h5:
        return {}
    if kind == "path_efficiency":
        where = f"{base}/mapping"
        return {"mapping": read_map_set(h5, where, scale_names, error)} if where in h5 else {}
    found = {}
    for strategy in _ordered(strategies, list(h5[base])):
        if not isinstance(h5[base].get(strategy), h5py.Group):
            continue
        for run, run_name in _numbered(h5[f"{base}/{strategy}"], "run_").items():
            where = f"{base}/{strategy}/{run_name}"
            for episode, ep_name in _numbered(h5[where], "episode_").items():
                found[(strategy, run, episode)] = read_map_set(h5, f"{where}/{ep_name}",
                                                               scale_names, error)
    return found


class MapIndex:
    """Every map set of a file, by (variant, root_seed, world), read and checked at load."""

    def __init__(self, h5, version, kind, scale_names, strategies, slices, worlds, error):
        self.kind, self.error = kind, error
        self.sets_by = {}
        for variant, seed in slices:
            prefix = "/maps" if version < 2 else f"/maps/{variant}/seed_{seed}"
            for world in worlds:
                self.sets_by[(variant, seed, world)] = _world_maps(
                    h5, f"{prefix}/{world}", kind, strategies, scale_names, error)

    def sets(self, variant, root_seed, world):
        return self.sets_by.get((variant, root_seed, world), {})

    def table(self, slices):
        rows = []
        for variant, seed in slices:
            for (v, s, world), sets in self.sets_by.items():
                if (v, s) != (variant, seed):
                    continue
                for key, ms in sets.items():
                    strategy, run, episode = (None, None, None) if key == "mapping" else key
                    rows.append({"variant": v, "root_seed": s, "world": world,
                                 "strategy": strategy, "run": run, "episode": episode,
                                 "path": ms.where, "scales": list(ms.scales)})
        return pd.DataFrame(rows, columns=["variant", "root_seed", "world", "strategy", "run",
                                           "episode", "path", "scales"])

    def get(self, variant, root_seed, world, strategy=None, run=None, episode=None):
        sets = self.sets(variant, root_seed, world)
        if not sets:
            raise self.error(f"no map sets for world {world!r} (variant {variant!r}, "
                             f"root seed {root_seed})")
        if self.kind == "path_efficiency":
            return sets["mapping"]
        if strategy is None:
            raise self.error("policy-learning maps are per strategy: name strategy=")
        run = 0 if run is None else run
        episodes = sorted(e for (s, r, e) in sets if s == strategy and r == run)
        if not episodes:
            raise self.error(f"no map sets for {world} {strategy} run {run}")
        if episode is None:
            episode = episodes[-1]
        if (strategy, run, episode) not in sets:
            raise self.error(f"no map set for {world} {strategy} run {run} episode {episode} "
                             f"(stored: episodes {', '.join(map(str, episodes))})")
        return sets[(strategy, run, episode)]
