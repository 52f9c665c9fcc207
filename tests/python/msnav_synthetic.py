"""Writes synthetic msnav result files with h5py, exactly per docs/results-format.md
(format_version 1, and format_version 2 with variants, root seeds and replaced
attempts), for testing the msnav package without the C++ program.

Step counts are given by the caller; trajectories, dominant scales and maps are made up
(deterministically from `seed`) but have the documented shapes and types.

    write_path_efficiency(path, steps)               # v1
    write_path_efficiency(path, steps, version=2)    # v2, one variant "default", root seed 1
    write_path_efficiency_v2(path, {(variant, root_seed): steps, ...}, replaced=...)
    write_policy_learning(...), write_policy_learning_v2(...)  # the same for episodes
"""

import math

import h5py
import numpy as np

SCALES = {"small": 0.5, "medium": 2.0, "large": 4.0}  # name -> sigma_r (m)
STRATEGY_SCALES = {"small": ["small"], "medium": ["medium"], "large": ["large"],
                   "multiscale": ["small", "medium", "large"]}

# The paper's four worlds (docs/worlds.md); yaw in radians as the file stores it.
WORLDS = {
    "env1_open": {"walls": [], "goal": (7.0, -7.0)},
    "env2_one_obstacle": {"walls": [(0.0, 0.0, 7.0, 0.4, 45.0), (2.089, 3.911, 3.0, 0.4, 105.0),
                                    (-2.370, -3.647, 3.0, 0.4, 105.0)], "goal": (7.0, -7.0)},
    "env3_two_obstacles": {"walls": [(0.0, 4.0, 7.0, 0.4, 45.0), (0.0, -4.0, 7.0, 0.4, 45.0)],
                           "goal": (7.0, -7.0)},
    "env4_occluded_goal": {"walls": [(0.0, 0.0, 9.0, 0.4, 45.0)], "goal": (2.0, -2.0)},
    "custom_corridor": {"walls": [(-3.0, 2.0, 8.0, 0.4, 0.0), (3.0, -2.0, 8.0, 0.4, 0.0)],
                        "goal": (7.0, -7.0)},
}
START = (-8.0, 8.0, -math.pi / 4)

TRIAL_DTYPE = np.dtype([
    ("experiment", "S64"), ("world", "S64"), ("strategy", "S64"), ("run", "<i4"),
    ("index", "<i4"), ("seed", "<u8"), ("steps", "<i8"), ("reached_goal", "u1"),
    ("timed_out", "u1"), ("sim_time_s", "<f8"), ("wall_time_s", "<f8"), ("failed", "u1"),
    ("error", "S256")])
TRIAL_DTYPE_V2 = np.dtype([
    ("experiment", "S64"), ("variant", "S64"), ("root_seed", "<u8"), ("world", "S64"),
    ("strategy", "S64"), ("run", "<i4"), ("index", "<i4"), ("attempt", "<i4"),
    ("replaced", "u1"), ("seed", "<u8"), ("steps", "<i8"), ("reached_goal", "u1"),
    ("timed_out", "u1"), ("sim_time_s", "<f8"), ("wall_time_s", "<f8"), ("failed", "u1"),
    ("error", "S256")])

STR = h5py.string_dtype("utf-8")


def _attr_str(obj, name, value):
    obj.attrs.create(name, value, dtype=STR)


def _attr_strs(obj, name, values):
    obj.attrs.create(name, np.array(list(values), dtype=object), dtype=STR)


def config_yaml(experiment, kind, scales, strategies, version=1, variants=None, root_seeds=(1,),
                strategy_scales=None):
    """A resolved config naming each strategy's scales (strategy_scales, default STRATEGY_SCALES,
    else the first scale): version 1 one config, version 2 one per variant (docs/results-format.md,
    config_yaml)."""
    fused = strategy_scales or STRATEGY_SCALES
    listed = "".join(f"  - {{name: {s}, scales: [{', '.join(fused.get(s, scales[:1]))}]}}\n"
                     for s in strategies)
    text = f"name: {experiment}\nkind: {kind}\nseed: {root_seeds[0]}\n"
    if version < 2:
        return text + "strategies:\n" + listed
    return text + "variants:\n" + "".join(
        f"  - name: {v}\n    config:\n      strategies:\n" + listed.replace("  - ", "        - ")
        for v in variants)


def write_root_attrs(f, kind, experiment, scales, strategies, worlds, task_count,
                     overrides=None, drop=(), version=1, variants=None, root_seeds=(1,)):
    attrs = {"file_type": "msnav-results", "format_version": np.int32(version), "kind": kind,
             "experiment": experiment,
             "config_yaml": config_yaml(experiment, kind, scales, strategies, version, variants, root_seeds),
             "config_hash": "0123456789abcdef", "scale_names": list(scales),
             "strategy_names": list(strategies), "world_names": list(worlds),
             "task_count": np.int64(task_count), "shard_index": np.int32(0),
             "shard_count": np.int32(1), "msnav_version": "0.0.0-synthetic",
             "git_commit": "deadbeef", "hdf5_version": "1.10.8", "ode_version": "0.16.2",
             "eigen_version": "3.4.0", "tbb_version": "2021.8", "yaml_cpp_version": "0.7.0",
             "created_utc": "2026-12-13T04:30:00Z", "host": "synthetic",
             "numerics": "g++ 12.2.0; optimised (NDEBUG); arch x86-64-v3; Eigen AVX SSE, SSE2",
             "command_line": "msnav run synthetic.yaml", "threads": np.int64(2)}
    if version >= 2:
        attrs["variant_names"] = list(variants)
        attrs["root_seeds"] = np.array(root_seeds, dtype=np.uint64)
    attrs.update(overrides or {})
    for name, value in attrs.items():
        if name in drop:
            continue
        if isinstance(value, str):
            _attr_str(f, name, value)
        elif isinstance(value, list):
            _attr_strs(f, name, value)
        else:
            f.attrs[name] = value


def write_world(f, name):
    spec = WORLDS[name]
    g = f.create_group(f"worlds/{name}")
    _attr_str(g, "yaml", f"name: {name}\n")
    g["arena_size"] = np.array([20.0, 20.0])
    walls = np.array([(cx, cy, length, thick, math.radians(yaw))
                      for cx, cy, length, thick, yaw in spec["walls"]], dtype=float).reshape(-1, 5)
    g["walls"] = walls
    g["start"] = np.array(START)
    g["goal"] = np.array([spec["goal"][0], spec["goal"][1], 0.5])


def _inside_walls(name, xx, yy):
    inside = np.zeros(xx.shape, bool)
    for cx, cy, length, thick, yaw in WORLDS[name]["walls"]:
        a = math.radians(yaw)
        u = (xx - cx) * math.cos(a) + (yy - cy) * math.sin(a)
        v = -(xx - cx) * math.sin(a) + (yy - cy) * math.cos(a)
        inside |= (np.abs(u) <= length / 2) & (np.abs(v) <= thick / 2 + 0.25)
    return inside


def write_map_set(f, where, world, scales, rng, n_cells=8, n=21, reward_gain=1.0):
    g = f.create_group(where)
    x = np.linspace(-9.5, 9.5, n)
    y = np.linspace(-9.5, 9.5, n + 2)  # ny != nx catches transposed axes
    g["x"], g["y"] = x, y
    xx, yy = np.meshgrid(x, y)
    blocked = _inside_walls(world, xx, yy)
    gx, gy = WORLDS[world]["goal"]
    for scale in scales:
        sigma = SCALES[scale]
        centres = rng.uniform(-9, 9, size=(n_cells, 2))
        peaks = rng.uniform(0.2, 1.0, size=n_cells)
        rates = peaks[:, None, None] * np.exp(
            -((xx[None] - centres[:, 0, None, None]) ** 2 + (yy[None] - centres[:, 1, None, None]) ** 2)
            / (2 * sigma ** 2))
        rates[:, blocked] = np.nan
        reward = reward_gain * np.exp(-((xx - gx) ** 2 + (yy - gy) ** 2) / (2 * (3 * sigma) ** 2))
        reward[blocked] = np.nan
        s = g.create_group(scale)
        s["place_rates"] = rates.astype(np.float32)
        s["reward"] = reward.astype(np.float32)
        s.attrs["sigma_r"] = float(sigma)
        s.attrs["n_cells"] = np.int32(n_cells)


def _trajectory(world, steps, strategy, scales, rng, reached):
    """A noisy walk from the start towards the goal (or not), N = steps points."""
    n = int(steps)
    start = np.array(START[:2])
    goal = np.array(WORLDS[world]["goal"])
    end = goal if reached else rng.uniform(-9, 9, size=2)
    t = np.linspace(0, 1, n + 1)[1:, None]
    wobble = np.cumsum(rng.normal(0, 0.05, size=(n, 2)), axis=0) * np.sin(np.pi * t)
    xy = np.clip(start + (end - start) * t + wobble, -9.8, 9.8)
    step = np.diff(np.vstack([start, xy]), axis=0)
    heading = np.arctan2(step[:, 1], step[:, 0])
    traj = np.column_stack([xy, heading]).astype(np.float32)
    own = [scales.index(s) for s in STRATEGY_SCALES.get(strategy, scales[:1])]
    dominant = np.array(own, dtype=np.int8)[(np.arange(n) // 25) % len(own)]
    dominant[: max(1, n // 10)] = -1  # exploring first
    return traj, dominant


def trial_group(experiment, r, leaf, version=1):
    """The documented group of a row: v1 /<exp>/<world>/..., v2 with variant, seed, attempt."""
    tail = f"{r['world']}/{r['strategy']}/run_{r['run']}/{leaf}_{r['index']}"
    if version < 2:
        return f"{experiment}/{tail}"
    attempt = r.get("attempt", 0)
    return (f"{experiment}/{r['variant']}/seed_{r['root_seed']}/{tail}"
            + (f"_attempt_{attempt}" if attempt else ""))


def write_trials(f, rows, experiment, scales, rng, trajectories=True, leaf="trial",
                 chunk=1024, version=1):
    table = np.zeros(len(rows), dtype=TRIAL_DTYPE if version < 2 else TRIAL_DTYPE_V2)
    for i, r in enumerate(rows):
        values = {"experiment": experiment.encode(), "world": r["world"].encode(),
                  "strategy": r["strategy"].encode(), "run": r["run"], "index": r["index"],
                  "seed": r["seed"], "steps": r["steps"], "reached_goal": r["reached_goal"],
                  "timed_out": r["timed_out"], "sim_time_s": r["steps"] * 0.256,
                  "wall_time_s": 0.01, "failed": r["failed"],
                  "error": r.get("error", "").encode()}
        if version >= 2:
            values.update(variant=r["variant"].encode(), root_seed=r["root_seed"],
                          attempt=r.get("attempt", 0), replaced=r.get("replaced", 0))
        table[i] = tuple(values[name] for name in table.dtype.names)
    f.create_dataset("trials", data=table, maxshape=(None,), chunks=(min(chunk, max(1, len(rows))),),
                     shuffle=True, compression="gzip", compression_opts=4)
    if not trajectories:
        return
    for r in rows:
        if r["failed"]:
            continue
        g = f.create_group(trial_group(experiment, r, leaf, version))
        traj, dominant = _trajectory(r["world"], r["steps"], r["strategy"], scales, rng,
                                     r["reached_goal"])
        g.create_dataset("trajectory", data=traj, chunks=True, compression="gzip")
        g.create_dataset("dominant_scale", data=dominant, chunks=True, compression="gzip")
        g.attrs["steps"] = np.int64(r["steps"])
        g.attrs["seed"] = np.uint64(r["seed"])
        g.attrs["reached_goal"] = np.uint8(r["reached_goal"])
        g.attrs["timed_out"] = np.uint8(r["timed_out"])


def _row(world, strategy, run, index, steps, timed_out=False, failed=False, seed=0):
    return {"world": world, "strategy": strategy, "run": run, "index": index,
            "seed": seed, "steps": 0 if failed else int(steps),
            "reached_goal": int(not timed_out and not failed), "timed_out": int(timed_out),
            "failed": int(failed), "error": "synthetic failure" if failed else ""}


def write_variant_groups(f, variants):
    for v in variants:
        g = f.create_group(f"variants/{v}")
        _attr_str(g, "overrides", "{}" if v == "default" else f"params:\n  tag: {v}\n")
        _attr_str(g, "config_yaml", f"variant: {v}\n")
        _attr_str(g, "config_hash", f"hash-{v}")


def write_path_efficiency(path, steps, experiment="synthetic_pe", timed_out=(), failed=(),
                          seed=1, trajectories=True, maps=True, attrs=None, drop_attrs=(),
                          version=1):
    """steps: {world: {strategy: sequence of step counts}} (one per trial, index order).
    timed_out / failed: sets of (world, strategy, index). maps: True (every world),
    False, or the worlds to write /maps/<world>/mapping for. version 2: one variant
    "default" and root seed 1."""
    if version >= 2:
        return write_path_efficiency_v2(
            path, {("default", 1): steps}, experiment=experiment,
            timed_out={("default", 1) + k for k in timed_out},
            failed={("default", 1) + k for k in failed}, seed=seed, trajectories=trajectories,
            maps=maps, attrs=attrs)
    rng = np.random.default_rng(seed)
    worlds = list(steps)
    strategies = list(dict.fromkeys(s for w in worlds for s in steps[w]))
    scales = list(SCALES)
    rows = []
    for w in worlds:
        for s in strategies:
            for i, n in enumerate(steps[w].get(s, [])):
                key = (w, s, i)
                rows.append(_row(w, s, 0, i, n, key in timed_out, key in failed,
                                 seed=1000 * worlds.index(w) + i))
    with h5py.File(path, "w") as f:
        write_root_attrs(f, "path_efficiency", experiment, scales, strategies, worlds, len(rows),
                         attrs, drop_attrs)
        write_trials(f, rows, experiment, scales, rng, trajectories, leaf="trial")
        for w in worlds:
            write_world(f, w)
            if maps is True or (maps and w in maps):
                write_map_set(f, f"maps/{w}/mapping", w, scales, rng)
    return rows


def write_path_efficiency_v2(path, slices, experiment="synthetic_pe", timed_out=(), failed=(),
                             replaced=None, seed=1, trajectories=True, maps=True, attrs=None,
                             shared_mapping=False):
    """A format_version 2 file. slices: {(variant, root_seed): {world: {strategy: steps}}},
    variants and seeds in config order. timed_out / failed: sets of (variant, root_seed,
    world, strategy, index). replaced: {(variant, root_seed, world, strategy, index):
    [steps of each timed-out attempt before the one in `slices`]} (the `replace`
    protocol: those attempts come first, timed out and replaced). shared_mapping: the
    later variants' /maps are soft links to the first variant's (same root seed)."""
    rng = np.random.default_rng(seed)
    replaced = replaced or {}
    variants = list(dict.fromkeys(v for v, _ in slices))
    root_seeds = list(dict.fromkeys(r for _, r in slices))
    worlds = list(dict.fromkeys(w for st in slices.values() for w in st))
    strategies = list(dict.fromkeys(s for st in slices.values() for w in st for s in st[w]))
    scales = list(SCALES)
    rows = []
    for v in variants:
        for rs in root_seeds:
            steps = slices.get((v, rs), {})
            for w in worlds:
                for s in strategies:
                    for i, n in enumerate(steps.get(w, {}).get(s, [])):
                        key = (v, rs, w, s, i)
                        before = list(replaced.get(key, []))
                        for a, m in enumerate(before):
                            rows.append(dict(_row(w, s, 0, i, m, True, False, seed=7 * a + i),
                                             variant=v, root_seed=rs, attempt=a, replaced=1))
                        rows.append(dict(_row(w, s, 0, i, n, key in timed_out, key in failed,
                                              seed=1000 * worlds.index(w) + i),
                                         variant=v, root_seed=rs, attempt=len(before),
                                         replaced=0))
    with h5py.File(path, "w") as f:
        write_root_attrs(f, "path_efficiency", experiment, scales, strategies, worlds,
                         sum(1 for r in rows if r["attempt"] == 0), attrs, version=2,
                         variants=variants, root_seeds=root_seeds)
        write_variant_groups(f, variants)
        write_trials(f, rows, experiment, scales, rng, trajectories, leaf="trial", version=2)
        for w in worlds:
            write_world(f, w)
        for (v, rs) in slices:
            for w in slices[(v, rs)]:
                if not (maps is True or (maps and w in maps)):
                    continue
                where = f"maps/{v}/seed_{rs}/{w}/mapping"
                first = f"/maps/{variants[0]}/seed_{rs}/{w}/mapping"
                if shared_mapping and v != variants[0] and first in f:
                    f[where] = h5py.SoftLink(first)
                else:
                    write_map_set(f, where, w, scales, rng)
    return rows


def write_policy_learning(path, steps, world="env1_open", experiment="synthetic_pl",
                          timed_out=(), failed=(), seed=2, trajectories=True, maps=True,
                          attrs=None, version=1):
    """steps: {strategy: 2-D array runs x episodes of step counts}.
    timed_out / failed: sets of (strategy, run, episode)."""
    if version >= 2:
        return write_policy_learning_v2(
            path, {("default", 1): steps}, world=world, experiment=experiment,
            timed_out={("default", 1) + k for k in timed_out},
            failed={("default", 1) + k for k in failed}, seed=seed, trajectories=trajectories,
            maps=maps, attrs=attrs)
    rng = np.random.default_rng(seed)
    strategies = list(steps)
    scales = list(SCALES)
    rows = []
    for s in strategies:
        a = np.asarray(steps[s])
        for run in range(a.shape[0]):
            for e in range(a.shape[1]):
                key = (s, run, e)
                rows.append(_row(world, s, run, e, a[run, e], key in timed_out, key in failed,
                                 seed=100 * run + e))
    with h5py.File(path, "w") as f:
        write_root_attrs(f, "policy_learning", experiment, scales, strategies, [world],
                         len(strategies) * max(np.asarray(a).shape[0] for a in steps.values()),
                         attrs)
        write_trials(f, rows, experiment, scales, rng, trajectories, leaf="episode")
        write_world(f, world)
        if maps:
            _policy_maps(f, "maps", world, steps, scales, rng)
    return rows


def _policy_maps(f, prefix, world, steps, scales, rng):
    for s in steps:
        a = np.asarray(steps[s])
        for run in range(a.shape[0]):
            for e in (0, 5, 50):
                if e < a.shape[1]:
                    write_map_set(f, f"{prefix}/{world}/{s}/run_{run}/episode_{e}", world,
                                  STRATEGY_SCALES.get(s, scales[:1]), rng,
                                  reward_gain=1.0 + e / 10)


def write_policy_learning_v2(path, slices, world="env1_open", experiment="synthetic_pl",
                             timed_out=(), failed=(), seed=2, trajectories=True, maps=True,
                             attrs=None):
    """A format_version 2 file. slices: {(variant, root_seed): {strategy: runs x episodes}};
    timed_out / failed: sets of (variant, root_seed, strategy, run, episode)."""
    rng = np.random.default_rng(seed)
    variants = list(dict.fromkeys(v for v, _ in slices))
    root_seeds = list(dict.fromkeys(r for _, r in slices))
    strategies = list(dict.fromkeys(s for st in slices.values() for s in st))
    scales = list(SCALES)
    rows = []
    for v in variants:
        for rs in root_seeds:
            steps = slices.get((v, rs), {})
            for s in strategies:
                if s not in steps:
                    continue
                a = np.asarray(steps[s])
                for run in range(a.shape[0]):
                    for e in range(a.shape[1]):
                        key = (v, rs, s, run, e)
                        rows.append(dict(_row(world, s, run, e, a[run, e], key in timed_out,
                                              key in failed, seed=100 * run + e),
                                         variant=v, root_seed=rs, attempt=0, replaced=0))
    with h5py.File(path, "w") as f:
        write_root_attrs(f, "policy_learning", experiment, scales, strategies, [world],
                         len(rows), attrs, version=2, variants=variants, root_seeds=root_seeds)
        write_variant_groups(f, variants)
        write_trials(f, rows, experiment, scales, rng, trajectories, leaf="episode", version=2)
        write_world(f, world)
        if maps:
            for (v, rs), steps in slices.items():
                _policy_maps(f, f"maps/{v}/seed_{rs}", world, steps, scales, rng)
    return rows


def gamma_steps(rng, mean, sd, size):
    """Positive integer step counts with about the given mean and SD."""
    shape = (mean / sd) ** 2
    return np.maximum(1, np.rint(rng.gamma(shape, sd ** 2 / mean, size=size))).astype(np.int64)
