"""Reading msnav results files (docs/results-format.md, format_versions 1 and 2).

    import msnav
    res = msnav.load("results/smoke.h5")
    res.trials                      # one row per trial or episode (pandas, str columns)
    res.trajectory(0)               # trials row 0: step, x, y, heading, dominant_scale, dominant
    res.decisions(0)                # its decisions (a run with `decisions: true`): Q per scale
    res.reward_map("env1_open", "large")     # ny x nx array (NaN inside obstacles)

A version 1 file reads as if every row were variant "default", root_seed = the
config's `seed`, attempt 0, not replaced; a version 2 file has those fields.
"""

import re
from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from .maps import MapIndex, read_world

FILE_TYPE = "msnav-results"
FORMAT_VERSIONS = (1, 2)
KINDS = ("path_efficiency", "policy_learning")
TRIAL_FIELDS = ("experiment", "world", "strategy", "run", "index", "steps",
                "reached_goal", "timed_out", "failed")
V2_FIELDS = ("variant", "root_seed", "attempt", "replaced")
FLAGS = ("reached_goal", "timed_out", "failed", "replaced")
# A decision row (docs/results-format.md): step, outcome, heading, dominant scale, the
# scale the cooldown left out, then eight Q values and eight prediction sums per scale.
# Files of builds before the cooled column have the first four fixed columns only.
DECISION_FIXED = 5
DECISION_FIXED_V1 = 4
HEADINGS = 8
DECISION_OUTCOMES = ("drive", "no valid scale", "loop")
COLUMN_ORDER = ("experiment", "variant", "root_seed", "world", "strategy", "run", "index",
                "attempt", "replaced", "seed", "steps", "reached_goal", "timed_out", "sim_time_s",
                "wall_time_s", "failed", "error", "exploring_steps")
DEFAULT_VARIANT = "default"
EXPLORING = "exploring"


class ResultsError(Exception):
    """The file cannot be read as msnav results; the message says what is wrong or missing."""


def text(value):
    """A fixed (NUL-padded bytes) or variable-length string as str."""
    if isinstance(value, (bytes, np.bytes_)):
        return bytes(value).split(b"\0", 1)[0].decode("utf-8", "replace")
    return str(value)


def attr_value(value):
    """An attribute as a plain Python value (str, int, float or list)."""
    if isinstance(value, (bytes, np.bytes_, str)):
        return text(value)
    if isinstance(value, np.ndarray):
        if value.ndim == 0:
            return attr_value(value[()])
        return [attr_value(v) for v in value.tolist()]
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def ordered(preferred, found):
    """`found` in the order of `preferred`, names not in it last (in their own order)."""
    return [n for n in preferred if n in found] + [n for n in found if n not in preferred]


def _as_list(value):
    return value if isinstance(value, list) else [value]


def config_seed(config_yaml):
    """The root `seed` of a resolved experiment config (a v1 file's only root seed); 0 if absent."""
    match = re.search(r"^seed:\s*(\d+)\s*$", config_yaml or "", flags=re.M)
    return int(match.group(1)) if match else 0


def load(path, verify=False):
    """Opens and validates a results file (a run's, a shard's or a merged one).

    Returns a Results (also a context manager: `with msnav.load(p) as res:`).
    Raises ResultsError naming what is wrong: not HDF5, not msnav's, an unsupported
    format_version, or missing or damaged parts the analysis needs. With `verify`,
    every dataset is read once first (checksums included), so a damaged chunk is
    named here rather than met halfway through an analysis."""
    path = Path(path)
    if not path.is_file():
        raise ResultsError("no such file")
    try:
        is_hdf5 = h5py.is_hdf5(str(path))
    except OSError as err:
        raise ResultsError(f"cannot be read: {err}") from None
    if not is_hdf5:
        raise ResultsError("not an HDF5 file")
    try:
        h5 = h5py.File(str(path), "r")
    except OSError as err:
        raise ResultsError(f"truncated or corrupt HDF5 file ({err})") from None
    try:
        if verify:
            check_datasets(h5)
        return Results(path, h5)
    except ResultsError:
        h5.close()
        raise
    except (OSError, KeyError, ValueError, RuntimeError, TypeError) as err:
        h5.close()
        raise ResultsError(f"cannot be read (truncated or corrupt?): {err}") from None


def check_datasets(h5):
    """Reads every dataset of an open file, a chunk's worth at a time; raises ResultsError
    naming the first one HDF5 cannot read (a failed Fletcher32 checksum, a damaged
    chunk, a missing filter)."""
    names = []
    h5.visititems(lambda name, obj: names.append(name) if isinstance(obj, h5py.Dataset) else None)
    for name in names:
        try:
            data = h5[name]
            if data.size == 0:
                continue
            if data.ndim == 0:
                data[()]
                continue
            step = data.chunks[0] if data.chunks else 65536
            for first in range(0, data.shape[0], step):
                data[first:first + step]
        except (OSError, KeyError, ValueError, RuntimeError, TypeError) as err:
            raise ResultsError(f"/{name} cannot be read (damaged or corrupt): {err}") from None


def _check_root(attrs):
    file_type = attrs.get("file_type")
    if file_type is None:
        raise ResultsError("not an msnav results file: root attribute file_type is missing")
    if file_type != FILE_TYPE:
        raise ResultsError(f"not an msnav results file: file_type is {file_type!r}, "
                           f"expected {FILE_TYPE!r}")
    version = attrs.get("format_version")
    if version is None:
        raise ResultsError("root attribute format_version is missing")
    if version not in FORMAT_VERSIONS:
        raise ResultsError(f"unsupported format_version {version!r} (this package reads "
                           f"{', '.join(map(str, FORMAT_VERSIONS))})")
    kind = attrs.get("kind")
    if kind not in KINDS:
        raise ResultsError(f"root attribute kind is {kind!r}, expected one of {', '.join(KINDS)}")
    needed = ["experiment", "scale_names", "strategy_names", "world_names"]
    needed += ["variant_names", "root_seeds"] if version >= 2 else []
    for name in needed:
        if name not in attrs:
            raise ResultsError(f"root attribute {name} is missing")
    return version, kind


def read_trials(h5, version, config_yaml=""):
    """/trials as a DataFrame: strings decoded, flags bool, v2 columns always present."""
    if "trials" not in h5:
        raise ResultsError("/trials is missing")
    table = h5["trials"]
    if not isinstance(table, h5py.Dataset) or table.dtype.names is None:
        raise ResultsError("/trials is not a compound dataset")
    required = TRIAL_FIELDS + (V2_FIELDS if version >= 2 else ())
    missing = [f for f in required if f not in table.dtype.names]
    if missing:
        raise ResultsError(f"/trials lacks field(s) {', '.join(missing)}"
                           + (" (format_version 2 has them)" if set(missing) & set(V2_FIELDS)
                              else ""))
    if table.shape[0] == 0:
        raise ResultsError("/trials is empty")
    raw = table[()]
    columns = {}
    for name in table.dtype.names:
        column = raw[name]
        columns[name] = [text(v) for v in column] if column.dtype.kind in "SO" else column
    trials = pd.DataFrame(columns)
    if version < 2:
        trials["variant"] = DEFAULT_VARIANT
        trials["root_seed"] = np.uint64(config_seed(config_yaml))
        trials["attempt"] = np.int32(0)
        trials["replaced"] = np.uint8(0)
    for flag in FLAGS:
        trials[flag] = trials[flag].astype(bool)
    trials["root_seed"] = trials["root_seed"].astype(np.uint64)
    # Counted steps taken exploring; NaN in files written before the column.
    if "exploring_steps" not in trials.columns:
        trials["exploring_steps"] = np.nan
    return trials[ordered(COLUMN_ORDER, list(trials.columns))]


class Results:
    """One open results file. Attributes:

    path, attrs (root attributes as plain values), format_version, kind, experiment,
    scale_names, strategies, worlds, variants, root_seeds (in config order, those with
    rows), trials (DataFrame), world_data ({world: World}), field_units and
    field_descriptions ({field: text} from /trials, empty for files without them).
    A Results from `select` (one variant and root seed) shares the open file."""

    def __init__(self, path, h5, _parent=None, _trials=None):
        self.path, self.h5 = Path(path), h5
        if _parent is not None:
            self.__dict__.update({k: v for k, v in _parent.__dict__.items()
                                  if k not in ("trials", "_parent")})
            self._parent = _parent
            self.trials = _trials
            self._orders()
            return
        self._parent = None
        self.attrs = {k: attr_value(v) for k, v in h5.attrs.items()}
        self.format_version, self.kind = _check_root(self.attrs)
        self.experiment = self.attrs["experiment"]
        self.scale_names = _as_list(self.attrs["scale_names"])
        # False for a run with `trajectories: false` (no per-trial groups).
        self.has_trajectories = bool(self.attrs.get("trajectories", 1))
        self.trials = read_trials(h5, self.format_version, self.attrs.get("config_yaml", ""))
        fields, t_attrs = h5["trials"].dtype.names, h5["trials"].attrs
        self.field_units = dict(zip(fields, attr_value(t_attrs.get("field_units", np.array([])))))
        self.field_descriptions = dict(zip(fields, attr_value(t_attrs.get("field_descriptions",
                                                                          np.array([])))))
        self._orders()
        self.world_data = {w: read_world(h5, w, ResultsError) for w in self.worlds}
        self.map_index = MapIndex(h5, self.format_version, self.kind, self.scale_names,
                                  self.strategies, self.slices(), self.worlds, ResultsError)

    def _orders(self):
        t, a = self.trials, self.attrs
        present = lambda col, preferred: ordered(preferred, list(dict.fromkeys(t[col])))  # noqa: E731
        self.strategies = present("strategy", _as_list(a["strategy_names"]))
        self.worlds = present("world", _as_list(a["world_names"]))
        self.variants = present("variant", _as_list(a.get("variant_names", [DEFAULT_VARIANT])))
        seeds = [int(s) for s in _as_list(a.get("root_seeds", []))]
        self.root_seeds = [int(s) for s in ordered(seeds, [int(s) for s in dict.fromkeys(t.root_seed)])]

    # -- context manager ---------------------------------------------------------------
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        if self._parent is None:
            self.h5.close()

    def __repr__(self):
        return (f"<msnav.Results {self.path.name}: {self.kind}, v{self.format_version}, "
                f"{len(self.trials)} rows, worlds {self.worlds}, strategies {self.strategies}, "
                f"variants {self.variants}, root seeds {self.root_seeds}>")

    # -- slices ------------------------------------------------------------------------
    def slices(self):
        """[(variant, root_seed)] with rows, in config order."""
        t = self.trials
        have = set(zip(t.variant, t.root_seed.astype(int)))
        return [(v, s) for v in self.variants for s in self.root_seeds if (v, s) in have]

    def select(self, variant=None, root_seed=None):
        """The same file restricted to one variant and root seed (each may be omitted when
        the file has only one)."""
        variant = self._only("variant", variant, self.variants)
        root_seed = self._only("root_seed", root_seed, self.root_seeds)
        t = self.trials
        rows = t[(t.variant == variant) & (t.root_seed == np.uint64(root_seed))]
        if rows.empty:
            raise ResultsError(f"no rows for variant {variant!r}, root seed {root_seed}")
        return Results(self.path, self.h5, _parent=self, _trials=rows)

    def _only(self, what, value, choices):
        if value is not None:
            return value
        if len(choices) != 1:
            raise ResultsError(f"the file has several {what}s ({', '.join(map(str, choices))}): "
                               f"name one")
        return choices[0]

    # -- per-trial data ----------------------------------------------------------------
    def _row(self, row):
        if isinstance(row, (int, np.integer)):
            return self.trials.loc[int(row)]
        return row

    def trial_group_path(self, row):
        """The HDF5 group of a trials row (an index label of `trials`, or a row)."""
        r = self._row(row)
        get = r.__getitem__ if isinstance(r, pd.Series) else lambda k: getattr(r, k)  # noqa: E731
        leaf = "trial" if self.kind == "path_efficiency" else "episode"
        experiment = get("experiment") or self.experiment
        tail = f"{get('world')}/{get('strategy')}/run_{get('run')}/{leaf}_{get('index')}"
        if self.format_version < 2:
            return f"/{experiment}/{tail}"
        attempt = int(get("attempt"))
        return (f"/{experiment}/{get('variant')}/seed_{int(get('root_seed'))}/{tail}"
                + (f"_attempt_{attempt}" if attempt > 0 else ""))

    def read(self, where, rows=None):
        """A dataset's values (or its rows[rows]) as float; read errors become ResultsError."""
        try:
            data = self.h5[where]
            return np.asarray(data[()] if rows is None else data[rows], dtype=float)
        except (OSError, KeyError, ValueError) as err:
            raise ResultsError(f"cannot read {where} (truncated or corrupt?): {err}") from None

    def trajectory_arrays(self, row):
        """(trajectory N x 3, dominant_scale N) of a trials row, or (None, reason)."""
        if not self.has_trajectories:
            return None, (f"{self.path.name} was run with `trajectories: false`: it holds no "
                          "paths (its trials table has exploring_steps)")
        where = self.trial_group_path(row)
        if where not in self.h5:
            return None, f"{where} is missing"
        group = self.h5[where]
        if "trajectory" not in group or "dominant_scale" not in group:
            return None, f"{where} lacks trajectory or dominant_scale"
        traj = self.read(f"{where}/trajectory")
        dominant = self.read(f"{where}/dominant_scale").astype(int)
        if traj.ndim != 2 or traj.shape[1] != 3 or dominant.shape != (traj.shape[0],):
            return None, (f"{where}: trajectory {traj.shape} and dominant_scale "
                          f"{dominant.shape} disagree")
        return (traj, dominant), None

    def trajectory(self, row):
        """A trial's path as a DataFrame: step (1-based), x (m), y (m), heading (rad),
        dominant_scale (index into scale_names, -1 exploring) and dominant (its name, or
        "exploring"). Raises ResultsError if the row has no stored trajectory."""
        data, why = self.trajectory_arrays(row)
        if data is None:
            raise ResultsError(why)
        traj, dominant = data
        names = np.array(self.scale_names + [EXPLORING], dtype=object)
        index = np.where((dominant >= 0) & (dominant < len(self.scale_names)), dominant, -1)
        return pd.DataFrame({"step": np.arange(1, len(traj) + 1), "x": traj[:, 0], "y": traj[:, 1],
                             "heading": traj[:, 2], "dominant_scale": dominant,
                             "dominant": names[index]})

    def strategy_scales(self, variant, strategy):
        """The scale names of a strategy under a variant, in its agent's order (the order
        of a decision row's per-scale columns), from the file's resolved config (a version 1
        file's one config for its one variant)."""
        if "_config" not in self.__dict__:  # parsed once per Results (a later select copies it)
            import yaml
            self._config = yaml.safe_load(self.attrs.get("config_yaml", "")) or {}
        configs = ([v.get("config", {}) for v in self._config.get("variants", []) if v.get("name") == variant]
                   if self.format_version >= 2 else [self._config])
        for config in configs:
            for st in config.get("strategies", []):
                if isinstance(st, dict) and st.get("name") == strategy:
                    return list(st["scales"])
        raise ResultsError(f"the config of {self.path.name} names no strategy {strategy!r} under variant "
                           f"{variant!r}")

    def decisions(self, row):
        """A trial's decisions as a DataFrame, for a file run with `decisions: true`: one row
        per decision the agent evaluated while exploiting, with step (the trajectory step,
        1-based as trajectory() numbers them, that the decision's command drives: the
        first step of its drive or of its exploration), outcome ("drive", "no valid scale"
        or "loop"), heading (rad; NaN unless a scale was valid), dominant_scale (index into
        scale_names, -1 none), cooled_scale (the scale the cooldown left out of the decision,
        index into scale_names, -1 none; <NA> in files of builds before that column), and
        for each scale s of the strategy and basis heading k (k x 45 deg): q_<s>_<k>, its
        masked Q value, and predicted_<s>_<k>, the sum of the place-cell rates its preplay
        predicts. Raises ResultsError without them."""
        if not self.has_trajectories:
            raise ResultsError(f"{self.path.name} was run with `trajectories: false`: it holds no paths, "
                               "nor decisions")
        where = f"{self.trial_group_path(row)}/decisions"
        if where not in self.h5:
            raise ResultsError(f"{where} is missing: {self.path.name} was not run with `decisions: true`")
        r = self._row(row)
        scales = self.strategy_scales(r["variant"], r["strategy"])
        values = self.read(where)
        per_scale = 2 * HEADINGS * len(scales)
        fixed = values.shape[1] - per_scale if values.ndim == 2 else None
        if fixed not in (DECISION_FIXED, DECISION_FIXED_V1):
            raise ResultsError(f"{where} has shape {values.shape}, expected D x {DECISION_FIXED + per_scale} "
                               f"for scales {', '.join(scales)}")
        out = {"step": values[:, 0].astype(int) + 1,
               "outcome": np.array(DECISION_OUTCOMES, dtype=object)[values[:, 1].astype(int)],
               "heading": values[:, 2], "dominant_scale": values[:, 3].astype(int),
               "cooled_scale": pd.array(values[:, 4].astype(int) if fixed == DECISION_FIXED else [pd.NA] * len(values),
                                        dtype="Int64")}
        for part, offset in (("q", fixed), ("predicted", fixed + HEADINGS * len(scales))):
            for i, scale in enumerate(scales):
                for k in range(HEADINGS):
                    out[f"{part}_{scale}_{k}"] = values[:, offset + HEADINGS * i + k]
        return pd.DataFrame(out)

    # -- maps --------------------------------------------------------------------------
    def map_sets(self, world=None):
        """DataFrame of the stored map sets (variant, root_seed, world, strategy, run,
        episode, path, scales) of this selection, optionally of one world."""
        table = self.map_index.table(self.slices())
        return table if world is None else table[table.world == world].reset_index(drop=True)

    def map_set(self, world, strategy=None, run=None, episode=None, variant=None, root_seed=None):
        """One MapSet (x, y, scales; .reward(scale), .place_rates(scale)). Path efficiency:
        the world's mapping; policy learning: name strategy, run (default 0) and episode
        (default the last stored)."""
        variant = self._only("variant", variant, self.variants)
        root_seed = self._only("root_seed", root_seed, self.root_seeds)
        return self.map_index.get(variant, int(root_seed), world, strategy, run, episode)

    def reward_map(self, world, scale, **where):
        """The reward-cell rate of `scale` over the map grid (ny x nx; NaN in obstacles)."""
        return self.map_set(world, **where).reward(scale)

    def place_rates(self, world, scale, **where):
        """Every place cell's rate over the map grid (n_cells x ny x nx)."""
        return self.map_set(world, **where).place_rates(scale)

    def maps_of(self, world):
        """{key: MapSet} of one world in this single-slice selection: key "mapping" (path
        efficiency) or (strategy, run, episode) (policy learning)."""
        variant = self._only("variant", None, self.variants)
        root_seed = self._only("root_seed", None, self.root_seeds)
        return self.map_index.sets(variant, int(root_seed), world)
