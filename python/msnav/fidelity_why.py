"""The mechanisms behind the fidelity study's failures: figures and the numbers that
go with them, computed from the study's "why" result files (scripts/fidelity why).

- the reward map under TD over episodes, with each episode's path over it (the
  path-shaped trough): reward on the cells the path crossed against the rest;
- the decisions near a goal a scale cannot resolve (Env 4's circling): the share of a
  timed-out trial spent within 3 m of the goal, over the scale's reward map;
- the wall between the agent and the goal (Env 3's dithering): the share of a trial
  spent within 1.5 m of an obstacle, over the reward map;
- a rival maximum of a reward map (a trap for an agent that climbs its reward): the
  highest peak away from the goal and the lowest level any obstacle-free route from it
  to the goal must descend to (its saddle), from a superlevel-set union-find;
- a decision's reading of its map: how its Q values rank the basis headings against the
  map's values a metre ahead along each, and where the map's best heading points against
  the way round the wall.
"""

import numpy as np

from .figures import Colours, draw_path, plt, save
from .map_figures import imshow_map, limits
from .results import HEADINGS

NEAR_GOAL_M = 3.0
NEAR_WALL_M = 1.5
GOAL_PEAK_M = 1.0  # the goal's peak: the highest map cell within this of the goal centre
RIVAL_AWAY_M = 3.0  # a rival peak lies farther than this from the goal centre


def _cells_on_path(ms, traj):
    """Boolean ny x nx: the map cells the path passes through."""
    dx = ms.x[1] - ms.x[0] if len(ms.x) > 1 else 1.0
    dy = ms.y[1] - ms.y[0] if len(ms.y) > 1 else 1.0
    ix = np.clip(np.round((traj[:, 0] - ms.x[0]) / dx).astype(int), 0, len(ms.x) - 1)
    iy = np.clip(np.round((traj[:, 1] - ms.y[0]) / dy).astype(int), 0, len(ms.y) - 1)
    on = np.zeros((len(ms.y), len(ms.x)), bool)
    on[iy, ix] = True
    return on


def path_contrast(reward, on_path):
    """Median reward on the path's cells over the median elsewhere (finite cells)."""
    finite = np.isfinite(reward)
    on, off = reward[finite & on_path], reward[finite & ~on_path]
    if not len(on) or not len(off) or np.median(off) == 0:
        return np.nan
    return float(np.median(on) / np.median(off))


def _episode_row(res, strategy, run, episode):
    t = res.trials
    rows = t[(t.strategy == strategy) & (t.run == run) & (t["index"] == episode) & ~t.replaced]
    return rows.index[0] if len(rows) else None


def trough(res, variant, world, strategy, scale, episodes, out_dir, figures, run=0, seed=None):
    """Reward maps of `scale` in a policy-learning run after each of `episodes`, each with
    that episode's path. Returns {episode: path contrast} and draws one figure."""
    sel = res.select(variant, seed)
    contrast = {}
    fig, axes = plt.subplots(1, len(episodes), figsize=(4.2 * len(episodes), 4.2), squeeze=False)
    colours = Colours(sel.strategies, sel.scale_names)
    for ax, ep in zip(axes[0], episodes):
        ms = sel.map_set(world, strategy=strategy, run=run, episode=ep)
        reward = ms.reward(scale)
        vmin, vmax = limits([reward])
        im = imshow_map(ax, sel.world_data[world], ms, reward, vmin, vmax)
        fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
        row = _episode_row(sel, strategy, run, ep)
        if row is not None:
            traj = sel.trajectory(row)[["x", "y", "heading"]].to_numpy()
            dom = sel.trajectory(row).dominant_scale.to_numpy()
            draw_path(ax, sel.world_data[world], traj, dom, colours, sel.scale_names)
            contrast[ep] = path_contrast(reward, _cells_on_path(ms, traj))
        ax.set_title(f"episode {ep}: {scale} reward 0..{vmax:.3g}\n"
                     f"path / elsewhere {contrast.get(ep, np.nan):.2f}", fontsize=9)
    fig.suptitle(f"{variant}: {strategy} run {run}, {scale}-scale reward map and that episode's path")
    save(fig, out_dir, f"why_trough_{variant}_{strategy}_{scale}.png", figures)
    return contrast


def _near(traj, point, radius):
    return float(np.mean(np.hypot(traj[:, 0] - point[0], traj[:, 1] - point[1]) <= radius))


def _to_centre_line(points, wall):
    """Each point's distance (m) to an obstacle wall's centre line segment."""
    cx, cy, length, _, yaw = wall
    u = np.array([np.cos(yaw), np.sin(yaw)])
    along = np.clip((points[:, :2] - [cx, cy]) @ u, -length / 2, length / 2)
    return np.hypot(*(points[:, :2] - (np.array([cx, cy]) + along[:, None] * u)).T)


def _wall_ends(wall, beyond):
    """The two ends of an obstacle wall's centre line, each extended by `beyond` m."""
    cx, cy, length, _, yaw = wall
    u = np.array([np.cos(yaw), np.sin(yaw)]) * (length / 2 + beyond)
    return np.array([cx, cy]) - u, np.array([cx, cy]) + u


def _near_walls(traj, world, radius):
    """Share of steps within `radius` of any obstacle wall's centre line segment."""
    if not len(world.walls):
        return 0.0
    best = np.min([_to_centre_line(traj, wall) for wall in world.walls], axis=0)
    return float(np.mean(best <= radius))


def on_start_side(points, world):
    """Whether each point (rows of x, y, ...) lies on the start's side of the line through
    the world's first obstacle wall (its centre line, extended across the arena); None in
    a world without one."""
    if not len(world.walls):
        return None
    cx, cy, _, _, yaw = world.walls[0]
    normal = np.array([-np.sin(yaw), np.cos(yaw)])
    side = lambda p: np.sign((np.asarray(p)[..., :2] - np.array([cx, cy])) @ normal)  # noqa: E731
    return side(points) == side(world.start)


def start_side_share(traj, world):
    """Share of steps on the start's side of the wall's line (on_start_side); NaN in a
    world without a wall."""
    start = on_start_side(traj, world)
    return np.nan if start is None else float(np.mean(start))


def q_contrast(q):
    """How much a decision's best heading stands out: (max - median) / max over the Q
    values of its open headings (those the obstacle mask left above 0); NaN with fewer
    than two open."""
    q = np.asarray(q, dtype=float)
    q = q[q > 0]
    return float((q.max() - np.median(q)) / q.max()) if len(q) >= 2 else np.nan


def decisions_by_side(res, world, scale):
    """{(variant, root seed): {side: (decisions, of them loop trips, [their Q contrasts],
    [each drive's heading off the bearing to the goal, deg])}}, side "start" or "goal" of
    the wall's line at the decision's step, over the first attempts of `world` of a file
    run with `decisions: true`; the Q values are `scale`'s."""
    w = res.world_data[world]
    out = {}
    for (variant, seed, _), idx, traj, _, goal in _episode_paths(res, world=world):
        d = res.decisions(idx)
        where = traj[np.clip(d.step.to_numpy() - 1, 0, len(traj) - 1)]
        start = on_start_side(where, w)
        q = d[[f"q_{scale}_{k}" for k in range(HEADINGS)]].to_numpy()
        outcome = d.outcome.to_numpy()
        bearing = np.arctan2(goal[1] - where[:, 1], goal[0] - where[:, 0])
        off = [_turn_deg(b, h) for b, h in zip(bearing, d.heading.to_numpy())]
        cell = out.setdefault((variant, seed), {"start": (0, 0, [], []), "goal": (0, 0, [], [])})
        for side, mask in (("start", start), ("goal", ~start)):
            n, loops, contrasts, offs = cell[side]
            cell[side] = (n + int(mask.sum()), loops + int((outcome[mask] == "loop").sum()),
                          contrasts + [q_contrast(x) for x in q[mask]],
                          offs + [a for a, m, o in zip(off, mask, outcome) if m and o == "drive"])
    return out


def where_trials(res, world):
    """Where each first-attempt trial of `world` spent its steps, in row order: (variant,
    root seed, strategy, trial index, steps, timed out, share within NEAR_GOAL_M of the
    goal, share on the start's side of the wall, closest approach to the goal in m, share
    exploring), from a file that keeps paths."""
    w = res.world_data[world]
    out = []
    for key, idx, traj, dominant, goal in _episode_paths(res, world=world):
        row = res.trials.loc[idx]
        closest = float(np.min(np.hypot(traj[:, 0] - goal[0], traj[:, 1] - goal[1])))
        out.append(key + (int(row["index"]), int(row.steps), bool(row.timed_out), _near(traj, goal, NEAR_GOAL_M),
                          start_side_share(traj, w), closest, float(np.mean(dominant < 0))))
    return out


MAP_AHEAD_M = 1.0  # the map-reading test: how far ahead along each heading the map is read
WALL_END_MARGIN_M = 0.5  # the way round passes this far beyond a wall's end
LEAST_SHARED = 4  # a decision's rank correlation needs this many headings open to Q and map
FIRST_DRIVES = 100  # the map-reading table's early column: the first drives of the trial


def _cell_index(ms, points):
    """(row, column) of the map grid cell nearest each point (rows of x, y), unclipped:
    off the grid where either lies outside 0..n-1."""
    step = lambda axis: axis[1] - axis[0] if axis.size > 1 else 1.0  # noqa: E731
    pts = np.asarray(points, float)
    return (np.rint((pts[..., 1] - ms.y[0]) / step(ms.y)).astype(int),
            np.rint((pts[..., 0] - ms.x[0]) / step(ms.x)).astype(int))


def _ahead_points(points, ahead):
    """The points `ahead` m from each of `points` (N x 2) along each basis heading: N x 8 x 2."""
    a = np.arange(HEADINGS) * 2 * np.pi / HEADINGS
    return np.asarray(points, float)[:, None, :2] + ahead * np.stack([np.cos(a), np.sin(a)], axis=1)


def _map_at(ms, reward, points):
    """The map's value at the grid cell nearest each of `points` (... x 2); NaN inside an obstacle or off the grid."""
    i, j = _cell_index(ms, points)
    on = (i >= 0) & (i < ms.y.size) & (j >= 0) & (j < ms.x.size)
    out = np.full(i.shape, np.nan)
    out[on] = reward[i[on], j[on]]
    return out


def maps_ahead(ms, reward, points, ahead=MAP_AHEAD_M):
    """map_ahead for each of `points` (N x 2): N x HEADINGS."""
    return _map_at(ms, reward, _ahead_points(points, ahead))


def map_ahead(ms, reward, point, ahead=MAP_AHEAD_M):
    """The map's value `ahead` m from `point` along each basis heading (k x 45 deg): the
    grid cell nearest that point; NaN inside an obstacle (NaN in the map) or off the grid."""
    return maps_ahead(ms, reward, np.asarray(point, float)[None, :2], ahead)[0]


def _crosses(p, q, a, b):
    """Whether segments p-q and a-b cross (touching counts); p and q may be arrays of
    points (... x 2), the answer then one per pair."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    cross = lambda o, u, v: (u[..., 0] - o[..., 0]) * (v[..., 1] - o[..., 1]) - \
        (u[..., 1] - o[..., 1]) * (v[..., 0] - o[..., 0])  # noqa: E731
    d1, d2, d3, d4 = cross(a, b, p), cross(a, b, q), cross(p, q, a), cross(p, q, b)
    return (d1 * d2 <= 0) & (d3 * d4 <= 0)


def way_round(point, world, margin=WALL_END_MARGIN_M):
    """Bearing (rad) of the shortest way to the goal past the world's first obstacle wall:
    the goal's bearing where the segment to it clears the wall's centre line extended by
    `margin` at each end; otherwise the bearing to that extended end whose path
    point-end-goal is the shorter (the first end on a tie). The goal's bearing in a world
    without a wall."""
    p, g = np.asarray(point[:2], float), np.asarray(world.goal[:2], float)
    bearing = lambda q: float(np.arctan2(q[1] - p[1], q[0] - p[0]))  # noqa: E731
    if not len(world.walls):
        return bearing(g)
    ends = _wall_ends(world.walls[0], margin)
    if not _crosses(p, g, *ends):
        return bearing(g)
    paths = [np.hypot(*(e - p)) + np.hypot(*(g - e)) for e in ends]
    return bearing(ends[int(np.argmin(paths))])


def way_round_length(points, world, margin=WALL_END_MARGIN_M):
    """The length (m) of the shortest way from each of `points` (N x 2) to the goal past the
    world's first obstacle wall, as way_round takes it: straight where the segment to the
    goal clears the wall's centre line extended by `margin` at each end, otherwise by the
    nearer of those ends; straight in a world without a wall."""
    p, g = np.asarray(points, float)[:, :2], np.asarray(world.goal[:2], float)
    straight = np.hypot(*(g - p).T)
    if not len(world.walls):
        return straight
    ends = _wall_ends(world.walls[0], margin)
    blocked = _crosses(p, np.broadcast_to(g, p.shape), *ends)
    by_end = np.min([np.hypot(*(e - p).T) + np.hypot(*(g - e)) for e in ends], axis=0)
    return np.where(blocked, by_end, straight)


def silent_share(rates, open_cells):
    """The share of the open map cells (`open_cells`, a ny x nx mask) where no place cell is
    active: every one of `rates` (n_cells x ny x nx) exactly 0 there."""
    silent = np.all(np.asarray(rates) == 0, axis=0) & open_cells
    return float(silent.sum() / open_cells.sum())


def wall_strips(ms, world):
    """The first obstacle wall's two strips on a map grid, (start's side, other side), each a
    ny x nx mask: the cells whose position along the wall's axis lies within its length, on
    the start's side of its line and on the other (cells on the line in neither)."""
    cx, cy, length, _, yaw = world.walls[0]
    gx, gy = np.meshgrid(ms.x, ms.y)
    within = np.abs((gx - cx) * np.cos(yaw) + (gy - cy) * np.sin(yaw)) <= length / 2
    side = np.sign((gy - cy) * np.cos(yaw) - (gx - cx) * np.sin(yaw))
    start = np.sign((world.start[1] - cy) * np.cos(yaw) - (world.start[0] - cx) * np.sin(yaw))
    return within & (side == start), within & (side == -start)


def half_max_fields(rates, open_cells):
    """Each place cell's field: (its rates, of `rates` (n_cells x ny x nx), over the open cells
    (`open_cells`, ny x nx) and 0 elsewhere; the open cells where its rate is at least half its
    largest over them, n_cells x ny x nx, none for a cell silent everywhere)."""
    r = np.where(open_cells, np.asarray(rates), 0.0)
    peak = r.max(axis=(1, 2))[:, None, None]
    return r, (peak > 0) & (r >= 0.5 * peak)


def strip_cells(rates, open_cells, strips):
    """(the place cells whose field (half_max_fields) touches both of the wall's `strips`
    (wall_strips), those whose field touches either), two n_cells masks."""
    _, field = half_max_fields(rates, open_cells)
    a, b = ((field & strip).any(axis=(1, 2)) for strip in strips)
    return a & b, a | b


def two_sided_share(rates, open_cells, strips):
    """The share of place cells whose field touches either of the wall's `strips` that touches
    both (strip_cells). NaN when no field touches a strip."""
    both, touch = strip_cells(rates, open_cells, strips)
    return float(both.sum() / touch.sum()) if touch.any() else np.nan


def replay_matrix(adjacency_a, adjacency_b):
    """The graph replay's matrix M: the adjacency's max over the basis headings, M[i][j] =
    max_k W[k][i][j] (model/reward_cells.cpp, max_over_headings), in float64."""
    from .networks import BASIS_COS, BASIS_SIN
    a, b = np.asarray(adjacency_a, float), np.asarray(adjacency_b, float)
    return np.max([c * a + s * b for c, s in zip(BASIS_COS, BASIS_SIN)], axis=0)


def graph_replay(adjacency_a, adjacency_b, v_goal, steps, tau, norm, cut=None, links=None):
    """The graph replay's accumulator D from the rates at the goal `v_goal` (model/reward_cells.cpp,
    replay_through_graph and replay_accumulator, in float64): vbar(0) = v_goal, vbar(t+1) =
    tanh(max(0, M vbar(t) + vbar(t))) with M = max over the basis headings of the adjacency,
    D = sum over t < steps of exp(-t / tau) vbar(t) / |vbar(t)| (norm "l2" or "linf"; a zero
    vbar adds nothing). `cut` (an n_place mask): those cells' rows and columns of M set to 0,
    so the replay cannot pass through them. `links` (an n_place x n_place mask): M kept only
    where it is set."""
    m = replay_matrix(adjacency_a, adjacency_b)
    if cut is not None:
        m[cut, :] = 0.0
        m[:, cut] = 0.0
    if links is not None:
        m = np.where(links, m, 0.0)
    vbar, d = np.asarray(v_goal, float), np.zeros(len(v_goal))
    for t in range(steps):
        size = np.linalg.norm(vbar) if norm == "l2" else np.max(np.abs(vbar))
        if size > 0:
            d += np.exp(-t / tau) * vbar / size
        vbar = np.tanh(np.maximum(0.0, m @ vbar + vbar))
    return d


def arrival_replay(adjacency_a, adjacency_b, v_goal, steps, tau, norm, at):
    """The replay-fill test's arrival-only accumulator: graph_replay's D from `v_goal` with each cell's
    replayed rate taken as 1 from the first step its rate vbar(t) reaches `at` and 0 before, over the
    replay's own norm of vbar(t) at each step (norm "l2" or "linf")."""
    m = replay_matrix(adjacency_a, adjacency_b)
    vbar, d = np.asarray(v_goal, float), np.zeros(len(v_goal))
    arrived = np.zeros(len(vbar), bool)
    for t in range(steps):
        arrived |= vbar >= at
        size = np.linalg.norm(vbar) if norm == "l2" else np.max(np.abs(vbar))
        if size > 0:
            d += np.exp(-t / tau) * arrived / size
        vbar = np.tanh(np.maximum(0.0, m @ vbar + vbar))
    return d


def replaced_weights(net, params, accumulate):
    """A stored network `net`'s reward weights with the update of its replay from its rates at the goal
    (graph_replay under the variant's `params`, replay_update) replaced by that of the accumulator
    accumulate(adjacency_a, adjacency_b, v_goal, steps, tau, norm)."""
    steps, tau, norm = int(params["replay_steps"]), float(params["replay_tau"]), params["replay_norm"]
    a, b, v = net.adjacency_a, net.adjacency_b, np.asarray(net.activity["v"], float)
    return (np.asarray(net.reward, float) - replay_update(graph_replay(a, b, v, steps, tau, norm)) +
            replay_update(accumulate(a, b, v, steps, tau, norm)))


def arrival_weights(net, params, at=None):
    """The replay-fill test's weights of a stored network `net`: replaced_weights with the arrival-only
    accumulator (arrival_replay at `at`, FRONT_RATE unless given)."""
    at = FRONT_RATE if at is None else at
    return replaced_weights(net, params, lambda *args: arrival_replay(*args, at))


def norm_weights(net, params, norm):
    """The replay-norm test's weights of a stored network `net`: replaced_weights with its graph replay
    under the norm `norm` ("l2" or "linf") in place of the variant's."""
    return replaced_weights(net, params, lambda a, b, v, steps, tau, _: graph_replay(a, b, v, steps, tau, norm))


def summed_links(adjacency_a, adjacency_b):
    """The link-strength test's summed links of a scale: the median, over the cells that receive some link
    (a row of the graph replay's matrix M with a positive entry), of a cell's summed links, the sum over j of
    M[i][j] (replay_matrix). NaN when no cell receives a link."""
    m = replay_matrix(adjacency_a, adjacency_b)
    linked = (m > 0).any(axis=1)
    return float(np.median(m[linked].sum(axis=1))) if linked.any() else np.nan


def gain_weights(net, params, gain):
    """The link-strength test's weights of a stored network `net`: replaced_weights with its graph replay
    run through its adjacency times `gain` (> 0; M scales with it, replay_matrix)."""
    return replaced_weights(net, params, lambda a, b, *args: graph_replay(gain * np.asarray(a, float),
                                                                          gain * np.asarray(b, float), *args))


def firing_counts(rates, above):
    """The firing-cells reading of a scale's settled rates `rates` (n_cells x map cells, NaN at closed cells):
    {"cells": its cells, "firing": those with a positive rate at some open cell, "strong": those whose peak
    there is above `above`, "peak": the largest rate of any cell}."""
    r = np.asarray(rates, float).reshape(len(rates), -1)
    peak = r[:, np.isfinite(r).all(axis=0)].max(axis=1)
    return {"cells": int(peak.size), "firing": int((peak > 0).sum()), "strong": int((peak > above).sum()),
            "peak": float(peak.max())}


def map_led(trials, first, below):
    """The map-led episodes of Experiment 2's trials (a trials table's rows): {(variant, root_seed, strategy):
    (the share of its first attempts from episode `first` on that explored for less than `below` of their steps,
    the median steps of those, NaN with none)}."""
    rows = trials[(trials.attempt == 0) & (trials["index"] >= first)]
    out = {}
    for key, group in rows.groupby(["variant", "root_seed", "strategy"]):
        led = group.steps[group.exploring_steps < below * group.steps]
        out[key] = (float(len(led) / len(group)), float(led.median()) if len(led) else float("nan"))
    return out


DECISION_KINDS = ("drive", "below", "locked", "loop")


def decision_kinds_of(d):
    """Each row's kind of a decisions DataFrame (Results.decisions): "drive"; "below", no valid scale with none left
    out by the cooldown (no Q value reached the validity threshold); "locked", no valid scale with a scale left out
    (a lone scale's lock-out); or "loop", the loop limit tripped."""
    none_valid = (d.outcome == "no valid scale").to_numpy()
    cooled = d.cooled_scale.fillna(-1).to_numpy(dtype=int) >= 0
    return np.where(d.outcome.to_numpy() == "drive", "drive",
                    np.where(none_valid & cooled, "locked", np.where(none_valid, "below", "loop")))


def _scored_first_attempts(res, first):
    """(row index, row) of a results file's first attempts that did not fail, from episode `first` on."""
    t = res.trials
    return t[(t.attempt == 0) & ~t.failed & (t["index"] >= first)].iterrows()


def decision_kinds(res, first):
    """The single-scale agents' decisions in a policy-learning file run with decisions: {(variant, root_seed,
    strategy): {"episodes": its first attempts from episode `first` on with a decision, "opening": {kind: those whose
    first decision is of it}, "opening_q": each one's largest Q value at that decision, "kinds": {kind: its
    decisions of it over those episodes}}} (decision_kinds_of)."""
    out = {}
    for idx, row in _scored_first_attempts(res, first):
        scales = res.strategy_scales(row.variant, row.strategy)
        d = res.decisions(idx)
        if len(scales) != 1 or not len(d):
            continue
        kinds = decision_kinds_of(d)
        q = d[[f"q_{scales[0]}_{k}" for k in range(HEADINGS)]].to_numpy()
        key = (row.variant, int(row.root_seed), row.strategy)
        got = out.setdefault(key, {"episodes": 0, "opening": dict.fromkeys(DECISION_KINDS, 0), "opening_q": [],
                                   "kinds": dict.fromkeys(DECISION_KINDS, 0)})
        got["episodes"] += 1
        got["opening"][kinds[0]] += 1
        got["opening_q"].append(float(q[0].max()))
        for kind in DECISION_KINDS:
            got["kinds"][kind] += int((kinds == kind).sum())
    return out


def _off_goal_deg(heading, points, goal):
    """How far each heading (rad) points from the bearing to the goal's centre from its point (N x 2), in degrees,
    0..180."""
    return _angle_deg(heading, np.arctan2(goal[1] - points[:, 1], goal[0] - points[:, 0]))


def _drives_before_loop(res, idx, row):
    """A lone scale's drives before its first loop trip in trial row `idx` (its trials row `row`): (it trips the loop
    limit, those drives' rows of its decisions, indexed by their place among them, its one scale's name, every
    decision before that trip), or None where it fuses several scales."""
    scales = res.strategy_scales(row.variant, row.strategy)
    if len(scales) != 1:
        return None
    d = res.decisions(idx)
    kinds = decision_kinds_of(d)
    loops = np.flatnonzero(kinds == "loop")
    before = d.iloc[:loops[0] if len(loops) else len(d)]
    return len(loops) > 0, before[kinds[:len(before)] == "drive"], scales[0], before


def approach_of(res, idx, row):
    """Where a lone scale's drives point before its first loop trip in trial row `idx` (its trials row `row`): (it
    trips the loop limit, how far each drive before that trip points from the goal (_off_goal_deg), the turn between
    consecutive ones, degrees), or None where it has no such drive or fuses several scales."""
    found = _drives_before_loop(res, idx, row)
    if found is None or not len(found[1]):
        return None
    looped, drives, _, _ = found
    (traj, _), _ = res.trajectory_arrays(idx)
    at = traj[np.clip(drives.step.to_numpy() - 1, 0, len(traj) - 1), :2]
    heading = drives.heading.to_numpy()
    return (looped, _off_goal_deg(heading, at, res.world_data[row.world].goal[:2]),
            np.degrees(np.abs(np.angle(np.exp(1j * np.diff(heading))))))


AWAY_APART_DEG = 60  # the away test: the bearing away from the earlier decision places and the goal's this far apart
AWAY_FROM_M = 0.5  # ... with the agent at least this far from those places' centroid


def _away_geometry(res, idx, row, least):
    """The bearings of the away and side tests for trial row `idx` (its trials row `row`), a lone scale's drives before
    its first loop trip after the first one: (their headings, the bearing from the centroid of the places of the
    episode's earlier decisions to the agent, the bearing to the goal's centre, whether the agent lies at least
    `least` m from that centroid, where it is: N x 2), or None where it has fewer than two such drives or fuses
    several scales."""
    found = _drives_before_loop(res, idx, row)
    if found is None or len(found[1]) < 2:
        return None
    _, drives, _, before = found
    (traj, _), _ = res.trajectory_arrays(idx)
    places = traj[np.clip(before.step.to_numpy() - 1, 0, len(traj) - 1), :2]
    where = drives.index.to_numpy()[1:]
    at = places[where]
    centroid = np.array([places[:i].mean(axis=0) for i in where])
    away = np.arctan2(at[:, 1] - centroid[:, 1], at[:, 0] - centroid[:, 0])
    goal = res.world_data[row.world].goal[:2]
    to_goal = np.arctan2(goal[1] - at[:, 1], goal[0] - at[:, 0])
    return drives.heading.to_numpy()[1:], away, to_goal, np.hypot(*(at - centroid).T) >= least, at


def _away_counts(found, apart):
    """The away test's counts from _away_geometry's drives: (those where the bearing away from the earlier decision
    places and the bearing to the goal lie `apart` deg apart or more, with the agent far enough from those places'
    centroid; those of them whose heading lies nearer the first bearing)."""
    heading, away, to_goal, far, _ = found
    split = (_angle_deg(away, to_goal) >= apart) & far
    nearer = _angle_deg(heading, away) < _angle_deg(heading, to_goal)
    return int(split.sum()), int((split & nearer).sum())


SIDE_BEARINGS = ("away", "back", "goal")  # the side test's three bearings, in the order _side_counts counts them


def _side_counts(found, apart):
    """The side test's counts from _away_geometry's drives: (those whose bearing to the goal lies at least `apart`
    deg from both the bearing away from the earlier decision places and its reverse, the bearing back to them, with
    the agent far enough from those places' centroid; and, per SIDE_BEARINGS, those of them whose heading lies
    nearest that bearing). Headings at random lie nearest the goal's a quarter of the time: its arc is half the
    half-circle between the other two."""
    heading, away, to_goal, far, _ = found
    side = far & (_angle_deg(away, to_goal) >= apart) & (_angle_deg(away + np.pi, to_goal) >= apart)
    nearest = np.argmin([_angle_deg(heading, b) for b in (away, away + np.pi, to_goal)], axis=0)
    return int(side.sum()), *(int((side & (nearest == k)).sum()) for k in range(len(SIDE_BEARINGS)))


def _goal_ahead(found, apart):
    """The ahead test's drives from _away_geometry's: (those whose bearing to the goal lies within `apart` deg of the
    bearing away, with the agent far enough from the earlier places' centroid; those whose heading turns back, more
    than a right angle from the bearing away; where the agent is; the bearing away)."""
    heading, away, to_goal, far, at = found
    return far & (_angle_deg(away, to_goal) < apart), _angle_deg(heading, away) > 90, at, away


def _ahead_counts(found, apart):
    """The ahead test's counts from _away_geometry's drives: (the goal-ahead drives (_goal_ahead), those of them
    whose heading turns back towards the earlier decision places)."""
    ahead, back, _, _ = _goal_ahead(found, apart)
    return int(ahead.sum()), int((ahead & back).sum())


AWAY_READINGS = (_away_counts, _side_counts, _ahead_counts)  # the away, side and ahead tests, in away_readings' order


MAP_BACK_M = 2.0  # the map-back test: how far behind and ahead the lasting map is read


def map_back_of(res, idx, row, ms, reward, apart=AWAY_APART_DEG, least=AWAY_FROM_M, back_m=MAP_BACK_M):
    """The map-back test's reading of trial row `idx` (its trials row `row`) beside the lasting reward map its episode
    starts from (`reward` on map set `ms`): over the ahead test's drives (the goal ahead), those turning back and
    those going on, each as (how many have the map read both `back_m` m along the bearing back to the earlier
    decision places and along the bearing away from them, those where it is higher behind); None without drives."""
    found = _away_geometry(res, idx, row, least)
    if found is None:
        return None
    ahead, turned, at, away = _goal_ahead(found, apart)
    behind, before = (_map_at(ms, reward, at + back_m * np.stack([np.cos(b), np.sin(b)], axis=1))
                      for b in (away + np.pi, away))
    read_both = ahead & np.isfinite(behind) & np.isfinite(before)
    higher = behind > before
    return tuple((int((read_both & (turned == t)).sum()), int((read_both & (turned == t) & higher).sum()))
                 for t in (True, False))


def away_readings(res, first):
    """The away, side and ahead tests over a policy-learning file run with decisions, in one pass over its trials:
    {(variant, root_seed, strategy): (each test's counts (AWAY_READINGS) summed over its first attempts from episode
    `first` on)}."""
    out = {}
    for idx, row in _scored_first_attempts(res, first):
        found = _away_geometry(res, idx, row, AWAY_FROM_M)
        if found is None:
            continue
        key = (row.variant, int(row.root_seed), row.strategy)
        got = [counts(found, AWAY_APART_DEG) for counts in AWAY_READINGS]
        was = out.get(key, [(0,) * len(g) for g in got])
        out[key] = tuple(tuple(a + b for a, b in zip(w, g)) for w, g in zip(was, got))
    return out




def weakest_leads(res, first):
    """How often a lone scale's largest Q value lies at its weakest preplay, in a policy-learning file run with
    decisions: {(variant, root_seed, strategy): (its drives before each episode's first loop trip, after the first,
    from episode `first` on (first attempts) with an open heading (Q above 0), those whose largest Q value is at the
    open heading whose preplay predicts the least (the smallest predicted sum), the chance of that summed over them:
    one over the number of open headings)}."""
    out = {}
    for idx, row in _scored_first_attempts(res, first):
        found = _drives_before_loop(res, idx, row)
        if found is None or len(found[1]) < 2:
            continue
        _, drives, scale, _ = found
        q = drives[[f"q_{scale}_{k}" for k in range(HEADINGS)]].to_numpy()[1:]
        predicted = drives[[f"predicted_{scale}_{k}" for k in range(HEADINGS)]].to_numpy()[1:]
        open_ = q > 0
        some = open_.any(axis=1)
        weakest = np.argmin(np.where(open_, predicted, np.inf), axis=1)
        n, k, chance = out.get((row.variant, int(row.root_seed), row.strategy), (0, 0, 0.0))
        out[(row.variant, int(row.root_seed), row.strategy)] = (
            n + int(some.sum()), k + int((np.argmax(q, axis=1) == weakest)[some].sum()),
            chance + float((1 / open_[some].sum(axis=1)).sum()))
    return out


def loop_approach(res, first):
    """Where a lone scale's drives point before its first loop trip, in a policy-learning file run with decisions:
    {(variant, root_seed, strategy): {"episodes": its first attempts from episode `first` on with a drive, "looped":
    those with a loop trip, "first_off": how far each one's first drive points from the goal (_off_goal_deg),
    "after_off": the same for every later drive before the episode's first loop trip, "turns": the turn between
    consecutive drives before it, degrees}} (approach_of)."""
    out = {}
    for idx, row in _scored_first_attempts(res, first):
        found = approach_of(res, idx, row)
        if found is None:
            continue
        looped, off, turns = found
        key = (row.variant, int(row.root_seed), row.strategy)
        got = out.setdefault(key, {"episodes": 0, "looped": 0, "first_off": [], "after_off": [], "turns": []})
        got["episodes"] += 1
        got["looped"] += int(looped)
        got["first_off"].append(float(off[0]))
        got["after_off"].extend(off[1:].tolist())
        got["turns"].extend(turns.tolist())
    return out


NEAR_START_M = 5.0  # the norm's maps: a map's start side is its open points this near the start
TOWARD_GOAL_DEG = 45  # ... and a heading within this of the bearing to the goal's centre points to it


def map_pointing(ms, reward, world, near=NEAR_START_M, ahead=MAP_AHEAD_M, within=TOWARD_GOAL_DEG):
    """A reward map's reading at the start's side (ms its map set, reward ny x nx with NaN in obstacles, world its
    World): (the share of its open points within `near` m of the start whose best heading, the basis heading
    along which the map `ahead` m on is largest, lies within `within` deg of the bearing to the goal's centre; the
    map's largest value over its value at the start's grid cell, NaN where that is not positive)."""
    gx, gy = np.meshgrid(ms.x, ms.y)
    start, goal = np.asarray(world.start[:2], float), np.asarray(world.goal[:2], float)
    near_start = np.isfinite(reward) & (np.hypot(gx - start[0], gy - start[1]) <= near)
    points = np.stack([gx[near_start], gy[near_start]], axis=1)
    values = maps_ahead(ms, reward, points, ahead)
    read = np.isfinite(values).any(axis=1)
    best = np.nanargmax(np.where(np.isfinite(values[read]), values[read], -np.inf), axis=1) * 2 * np.pi / HEADINGS
    share = float(np.mean(_off_goal_deg(best, points[read], goal) < within)) if read.any() else float("nan")
    i, j = _cell_index(ms, start[None, :])
    at_start = reward[i[0], j[0]]
    return share, float(np.nanmax(reward) / at_start) if at_start > 0 else float("nan")


def replay_update(d):
    """What a replay adds to the reward weights: D over its largest magnitude (apply_replay)."""
    peak = np.max(np.abs(d), initial=0.0)
    return d / peak if peak > 0 else d


REACHED_ABOVE = 1e-3  # the replay-reach test: a reward rate above this is the replay's (ten times the initial spread)


def replay_reach(ms, reward, world, above=REACHED_ABOVE):
    """The share of a reward map's open cells (finite in `reward`, ny x nx) on the start's side
    of the wall's line where it is above `above`. NaN with no such open cell."""
    gx, gy = np.meshgrid(ms.x, ms.y)
    side = on_start_side(np.stack([gx, gy], axis=-1), world)
    r = np.asarray(reward, float)
    here = side & np.isfinite(r)
    return float((r[here] > above).mean()) if here.any() else np.nan


def way_round_reading(ms, reward, world, margin=WALL_END_MARGIN_M):
    """How a reward map reads the way to the goal: the rank correlation, over its open map
    cells (finite in `reward`, ny x nx) on the start's side of the wall's line, between the
    map and the closeness to the goal along the way round the wall (way_round_length,
    negated). NaN when either is constant."""
    gx, gy = np.meshgrid(ms.x, ms.y)
    points = np.stack([gx.ravel(), gy.ravel()], axis=1)
    r = np.asarray(reward, float).ravel()
    keep = on_start_side(points, world)
    return _rank_correlation(r[keep], -way_round_length(points[keep], world, margin))


def map_reading(res, world, scale, trial=0, first=FIRST_DRIVES, ahead=MAP_AHEAD_M):
    """{(variant, root seed): {side: ([each drive's rank correlation between its Q values
    and the map ahead], [the same over the trial's first `first` drives on that side],
    [the angle between the map's best heading ahead and the way round, deg])}}, side
    "start" or "goal" of the wall's line, over the drives of first-attempt trial `trial` of
    `world`, from a file run with `decisions: true` and maps; the Q values and the map
    (after goal discovery) are `scale`'s, the map read `ahead` m ahead. A correlation
    needs LEAST_SHARED headings open to both (Q above 0, the map finite) and values that
    are not all tied; an angle, one finite map value."""
    w = res.world_data[world]
    out = {}
    for (variant, seed, _), idx, traj, _, _ in _episode_paths(res, world=world):
        if int(res.trials.loc[idx, "index"]) != trial:
            continue
        ms = res.map_set(world, variant=variant, root_seed=seed)
        reward = ms.reward(scale)
        d = res.decisions(idx)
        d = d[d.outcome == "drive"]
        where = traj[np.clip(d.step.to_numpy() - 1, 0, len(traj) - 1)]
        start = on_start_side(where, w)
        q = d[[f"q_{scale}_{k}" for k in range(HEADINGS)]].to_numpy()
        cell = out.setdefault((variant, seed), {"start": ([], [], []), "goal": ([], [], [])})
        for point, qs, side in zip(where, q, np.where(start, "start", "goal")):
            rhos, early, angles = cell[side]
            values = map_ahead(ms, reward, point, ahead)
            if np.isfinite(values).any():
                best = int(np.nanargmax(values)) * 2 * np.pi / HEADINGS
                angles.append(_turn_deg(way_round(point, w), best))
            rho = _rank_correlation(np.where(qs > 0, qs, np.nan), values)
            if len(rhos) < first:
                early.append(rho)
            rhos.append(rho)
    return out


def preplay_q(net, v, epsilon, clamp):
    """A scale's Q values over the basis headings for each column of the place-cell rates v
    (n_place x m), as a decision computes them from its network `net`
    (networks.ScaleNetwork): the reward rate, w . u / max(|u|_1, epsilon) clamped to [0,
    clamp], of the preplay's prediction u = tanh(max(0, W_k v - v)) (model/adjacency.cpp,
    preplay; model/reward_cells.cpp, reward_rate). Returns m x HEADINGS."""
    w = np.asarray(net.reward, dtype=float)
    out = np.empty((v.shape[1], HEADINGS))
    for k, u in enumerate(_predictions(net, v)):
        out[:, k] = np.clip(w @ u / np.maximum(np.abs(u).sum(axis=0), epsilon), 0.0, clamp)
    return out


def _predictions(net, v):
    """Each basis heading's preplayed prediction u_k = tanh(max(0, W_k v - v)) of the place-cell
    rates v (n_place x m) through `net`'s adjacency, in heading order."""
    from .networks import BASIS_COS, BASIS_SIN
    as_float = lambda m: np.asarray(m, dtype=float)  # noqa: E731  (no copy of weights already float64)
    a, b = as_float(net.adjacency_a) @ v, as_float(net.adjacency_b) @ v
    for k in range(HEADINGS):
        yield np.tanh(np.maximum(0.0, BASIS_COS[k] * a + BASIS_SIN[k] * b - v))


def preplay_q_sets(net, v, weights, epsilon, clamp):
    """preplay_q's Q values for several sets of reward weights at once, `weights` (S x n_place) in
    place of `net`'s: the predictions depend on the adjacency and v alone. S x m x HEADINGS."""
    w = np.asarray(weights, dtype=float)
    out = np.empty((len(w), v.shape[1], HEADINGS))
    for k, u in enumerate(_predictions(net, v)):
        out[:, :, k] = np.clip(w @ u / np.maximum(np.abs(u).sum(axis=0), epsilon), 0.0, clamp)
    return out


def effective_cells(x, axis=0):
    """The effective number of cells of non-negative rates x along `axis`: (sum x)^2 / sum x^2, NaN where
    all are 0."""
    x = np.asarray(x, float)
    total, square = x.sum(axis=axis), (x ** 2).sum(axis=axis)
    return np.where(square > 0, total ** 2 / np.where(square > 0, square, 1.0), np.nan)


def _heading_q(w, u, epsilon, clamp):
    """The reward rate of each heading's prediction u (HEADINGS x n_place x m) with weights w, as
    preplay_q reads it: HEADINGS x m."""
    return np.clip(np.einsum("i,kim->km", w, u) / np.maximum(np.abs(u).sum(axis=1), epsilon), 0.0, clamp)


def _heading_variation(q, pairs):
    """The directional variation of Q profiles q (HEADINGS x m) as fusion_weights reads a valid scale's,
    over `pairs`' order: m."""
    return np.abs(np.diff(q[_pair_order(pairs)] / (q.max(axis=0) + 1e-6), axis=0)).sum(axis=0)


def turnover_parts(net, v, epsilon, clamp, pairs):
    """The turnover test's reading of a scale's preplay at each column of the place-cell rates v
    (n_place x m), through `net` (its adjacency and reward weights): (whether every heading predicts
    some activity, |u_k|_1 at least `epsilon`; the directional variation of its Q profile, preplay_q's,
    as fusion_weights reads it over `pairs`' order; its turnover, the share of the normalised
    prediction p_k = u_k / |u_k|_1 that moves between two neighbouring headings, half of |p_a - p_b|_1,
    summed over the same pairs; its breadth, the median over the headings of each prediction's
    effective number of cells, 1 / sum p_k^2), each of length m, the last two NaN where some heading
    predicts nothing. The variation over the turnover is the gap: where no Q value is clamped, the
    turnover-weighted mean over the pairs of the difference between the mean weight of the activity
    gained and of the activity lost, over the profile's peak."""
    u, full, p = _normalised_predictions(net, v, epsilon)
    variation = _heading_variation(_heading_q(np.asarray(net.reward, dtype=float), u, epsilon, clamp), pairs)
    turnover = 0.5 * np.abs(np.diff(p[_pair_order(pairs)], axis=0)).sum(axis=(0, 1))
    return full, variation, turnover, np.median(effective_cells(p, axis=1), axis=0)


def _normalised_predictions(net, v, epsilon):
    """Each basis heading's prediction u_k of the place-cell rates v (n_place x m) through `net`
    (_predictions', HEADINGS x n_place x m), whether every heading predicts some activity (|u_k|_1
    at least `epsilon`, m), and the predictions over their sums, NaN where a heading predicts less."""
    u = np.stack(list(_predictions(net, v)))
    mass = np.abs(u).sum(axis=1)
    return u, (mass >= epsilon).all(axis=0), u / np.where(mass >= epsilon, mass, np.nan)[:, None, :]


def footprint_parts(net, v, place, epsilon, pairs):
    """The footprint test's shift of a scale's preplay at each column of the place-cell rates v
    (n_place x m), through `net`, its cells at `place` (n_place x 2, m): over the fusion's pairs of
    neighbouring headings (`pairs`' order), the turnover-weighted mean of the distance between the
    centres of the normalised prediction's gain and of its loss from one heading to the next, each
    cell at its place (m; NaN where some heading predicts nothing or no activity moves)."""
    _, _, p = _normalised_predictions(net, v, epsilon)
    d = np.diff(p[_pair_order(pairs)], axis=0)
    gained, lost = np.maximum(d, 0.0), np.maximum(-d, 0.0)
    moved = gained.sum(axis=1)
    where = np.asarray(place, float)

    def centre(x):
        return np.einsum("kim,ix->kmx", x, where) / np.where(moved > 0, moved, np.nan)[..., None]
    distance = np.hypot(*(centre(gained) - centre(lost)).transpose(2, 0, 1))
    total = moved.sum(axis=0)
    return np.where(total > 0, np.where(moved > 0, moved * distance, 0.0).sum(axis=0) / np.where(total > 0, total, 1.0),
                    np.nan)


def breadth_parts(net, v, epsilon, clamp, pairs):
    """The breadth test's reading of a scale's preplay at each column of the place-cell rates v
    (n_place x m), through `net`: (the current activity's breadth, effective_cells of v, m; each
    heading's drive breadth, effective_cells of max(0, W_k v), HEADINGS x m; each heading's kept share,
    sum max(0, W_k v - v) over sum max(0, W_k v), NaN where the heading drives nothing, HEADINGS x m;
    the directional variation, as turnover_parts reads it, of the Q profile whose predictions are
    tanh(max(0, W_k v)), the drive without the subtraction, m)."""
    from .networks import BASIS_COS, BASIS_SIN
    a, b = np.asarray(net.adjacency_a, float) @ v, np.asarray(net.adjacency_b, float) @ v
    raw = np.stack([c * a + s * b for c, s in zip(BASIS_COS, BASIS_SIN)])
    drive = np.maximum(0.0, raw)
    total = drive.sum(axis=1)
    kept = np.maximum(0.0, raw - v).sum(axis=1) / np.where(total > 0, total, np.nan)
    q = _heading_q(np.asarray(net.reward, dtype=float), np.tanh(drive), epsilon, clamp)
    return effective_cells(v, axis=0), effective_cells(drive, axis=1), kept, _heading_variation(q, pairs)


def grid_preplay_q(ms, rates, net, epsilon, clamp):
    """The stored preplay's Q values at every cell of a map grid (preplay_q of the map's
    place-cell rates `rates`, n_place x ny x nx, there): (the cells' points, ny*nx x 2;
    which cells are open, the rates finite; their Q values, ny*nx x HEADINGS, NaN at the
    closed ones)."""
    gx, gy = np.meshgrid(ms.x, ms.y)
    points = np.stack([gx.ravel(), gy.ravel()], axis=1)
    v = rates.reshape(rates.shape[0], -1)
    open_cells = np.isfinite(v).all(axis=0)
    q = np.full((v.shape[1], HEADINGS), np.nan)
    q[open_cells] = preplay_q(net, v[:, open_cells], epsilon, clamp)
    return points, open_cells, q


def _crosses_a_wall(p, q, world):
    """Whether segment p-q crosses an obstacle wall's centre line (extended by half the
    wall's thickness at each end); p and q may be arrays of points, as for _crosses."""
    out = np.zeros(np.broadcast_shapes(np.shape(p)[:-1], np.shape(q)[:-1]), bool)
    for wall in world.walls:
        out |= _crosses(p, q, *_wall_ends(wall, wall[3] / 2))
    return out


def _rank_correlation(a, b, least=LEAST_SHARED):
    """Spearman's rank correlation of a and b over the entries finite in both (NaN with
    fewer than `least`, or with either all tied)."""
    from scipy.stats import spearmanr
    both = np.isfinite(a) & np.isfinite(b)
    if both.sum() < least or np.ptp(a[both]) == 0 or np.ptp(b[both]) == 0:
        return np.nan
    return float(spearmanr(a[both], b[both])[0])


BAND_M = 0.5  # the stored-preplay control: cells compared within bands of this width of distance from a wall


def wall_distance(points, world):
    """Each point's distance (m) to the nearest wall: the arena's boundary, or an obstacle
    wall's face (its centre line segment less half its thickness)."""
    pts = np.asarray(points, float)[:, :2]
    sx, sy = world.arena_size
    d = np.minimum.reduce([pts[:, 0] + sx / 2, sx / 2 - pts[:, 0], pts[:, 1] + sy / 2, sy / 2 - pts[:, 1]])
    for wall in world.walls:
        d = np.minimum(d, _to_centre_line(pts, wall) - wall[3] / 2)
    return d


def stored_preplay(res, nets, world, scale, trial=0, ahead=MAP_AHEAD_M, led=False):
    """The stored networks' reading of their map: {(variant, root seed): {"start", "goal":
    [each open grid cell's rank correlation between the stored preplay's Q values there
    and the map `ahead` m ahead, over the headings whose way there crosses no wall and
    stays on the grid], "drives": [the start's-side cell's of each of trial `trial`'s
    drives there], "start_drives": how many of trial `trial`'s drives lie on the start's side
    (before `led` keeps some), "matched": [for each of those drives, the median over the start's side's
    cells as far from a wall as the drive's cell, within BAND_M], "live": [there, the rank
    correlation between the stored preplay's Q and the drive's own, over the headings open
    to the drive], "map_error": the largest
    difference between the stored map and the stored reward weights over its place
    fields, "grid": the cells' correlations (ny x nx), "path": trial `trial`'s path (x, y),
    "map": the map set}}, of a file run with `decisions: true` and maps and the networks
    file `nets` of its mappings (networks.Networks); `scale`'s. led: of trial `trial`'s
    drives, only those `scale` led (the decision's dominant scale: in a fusion, the drives
    whose heading it set)."""
    from .networks import reward_rates
    w = res.world_data[world]
    params = _params(res)
    out = {}
    for (variant, seed, _), idx, traj, _, _ in _episode_paths(res, world=world):
        if int(res.trials.loc[idx, "index"]) != trial:
            continue
        ms = res.map_set(world, variant=variant, root_seed=seed)
        reward, rates = ms.reward(scale), ms.place_rates(scale)
        net = nets.network(world, root_seed=seed, variant=variant).scales[scale]
        eps, clamp = float(params[variant]["reward_epsilon"]), float(params[variant]["reward_clamp"])
        error = float(np.nanmax(np.abs(reward_rates(net.reward, rates, eps, clamp) - reward)))
        ny, nx = reward.shape
        points, open_cells, q = grid_preplay_q(ms, rates, net, eps, clamp)
        values = maps_ahead(ms, reward, points, ahead)
        values[_crosses_a_wall(points[:, None, :], _ahead_points(points, ahead), w)] = np.nan
        rho = np.full(ny * nx, np.nan)
        for c in np.flatnonzero(open_cells):
            rho[c] = _rank_correlation(q[c], values[c])
        start = on_start_side(points, w)
        band = (wall_distance(points, w) // BAND_M).astype(int)
        side = open_cells & start & np.isfinite(rho)
        by_band = {b: float(np.median(rho[side & (band == b)])) for b in np.unique(band[side])}
        cell = {"start": list(rho[open_cells & start]), "goal": list(rho[open_cells & ~start]),
                "drives": [], "matched": [], "live": [], "map_error": error, "grid": rho.reshape(ny, nx),
                "path": traj[:, :2],
                "map": ms}
        d = res.decisions(idx)
        d = d[d.outcome == "drive"]
        where = traj[np.clip(d.step.to_numpy() - 1, 0, len(traj) - 1)]
        there = on_start_side(where, w)
        cell["start_drives"] = int(there.sum())
        if led:
            mine = (d.dominant_scale == res.scale_names.index(scale)).to_numpy()
            d, where, there = d[mine], where[mine], there[mine]
        live = d[[f"q_{scale}_{k}" for k in range(HEADINGS)]].to_numpy()
        i, j = _cell_index(ms, where[there])
        for c, qs in zip(np.clip(i, 0, ny - 1) * nx + np.clip(j, 0, nx - 1), live[there]):
            cell["drives"].append(rho[c])
            cell["matched"].append(by_band.get(band[c], np.nan))
            cell["live"].append(_rank_correlation(q[c], np.where(qs > 0, qs, np.nan)))
        out[(variant, seed)] = cell
    return out


EVERY_NTH_CELL = 3  # the through-wall test: every third start's-side cell, in grid order
MISREADS_BELOW = 0.0  # a cell whose stored-preplay rank correlation is below this misreads the map
READS_MAP_ABOVE = 0.5  # one above this reads it


def predicted_places(ms, net, world, scale, rho_grid, every=EVERY_NTH_CELL):
    """Where the stored preplay sends its prediction: from every `every`-th open cell of
    the start's side with a rank correlation (stored_preplay's grid, in grid order), for
    each basis heading whose prediction is not empty, the place predicted: the grid cell
    whose place-cell rates have the highest cosine similarity with the prediction.
    {"misreads": ..., "reads": ...}, from the cells below MISREADS_BELOW and above
    READS_MAP_ABOVE: (predictions, the share lying through an obstacle wall (the straight line
    to them crosses it), their median distance in m)."""
    from .networks import BASIS_COS, BASIS_SIN
    rates = ms.place_rates(scale)
    v = rates.reshape(rates.shape[0], -1)
    gx, gy = np.meshgrid(ms.x, ms.y)
    points = np.stack([gx.ravel(), gy.ravel()], axis=1)
    open_cells = np.isfinite(v).all(axis=0)
    rho = rho_grid.ravel()
    chosen = np.flatnonzero(open_cells & on_start_side(points, world) & np.isfinite(rho))[::every]
    unit = lambda m: m / np.maximum(np.linalg.norm(m, axis=0), 1e-12)  # noqa: E731
    grid = unit(v[:, open_cells])
    here = v[:, chosen]
    a, b = net.adjacency_a.astype(float) @ here, net.adjacency_b.astype(float) @ here
    through = np.zeros((HEADINGS, len(chosen)), bool)
    dist = np.full((HEADINGS, len(chosen)), np.nan)
    for k in range(HEADINGS):
        u = np.tanh(np.maximum(0.0, BASIS_COS[k] * a + BASIS_SIN[k] * b - here))
        some = u.sum(axis=0) > 0
        best = points[open_cells][np.argmax(unit(u).T @ grid, axis=1)]
        dist[k, some] = np.hypot(*(best[some] - points[chosen[some]]).T)
        through[k, some] = _crosses_a_wall(points[chosen[some]], best[some], world)
    out = {}
    for name, mask in (("misreads", rho[chosen] < MISREADS_BELOW), ("reads", rho[chosen] > READS_MAP_ABOVE)):
        d = dist[:, mask]
        made = np.isfinite(d)
        out[name] = (int(made.sum()), float(through[:, mask][made].mean()) if made.any() else np.nan,
                     float(np.median(d[made])) if made.any() else np.nan)
    return out


BEAMS = 720  # the rangefinder's beams, beam j at world angle 2 pi j / BEAMS (sim/rangefinder.h)
BODY_RADIUS_M = 0.1675  # the robot's body (sim/simulation.h): a drive stops short of a wall by this
FLOW_RING_M = 0.5  # the static-flow test: flows start at the start and at FLOW_RING_POINTS this far around it
FLOW_RING_POINTS = 16


def _wall_segments(world):
    """The segments (S x 2 x 2) a beam can hit: the arena boundary's inner faces and each
    obstacle box's four edges."""
    sx, sy = np.asarray(world.arena_size, float) / 2
    corners = [np.array([[-sx, -sy], [sx, -sy], [sx, sy], [-sx, sy]])]
    for cx, cy, length, thick, yaw in world.walls:
        u, n = np.array([np.cos(yaw), np.sin(yaw)]), np.array([-np.sin(yaw), np.cos(yaw)])
        corners.append(np.array([[cx, cy] + a * length / 2 * u + b * thick / 2 * n
                                 for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]))
    return np.array([[c[i], c[(i + 1) % 4]] for c in corners for i in range(4)])


def ranges_at(points, world, beams=BEAMS, reach=np.inf):
    """The ranges a rangefinder at each of `points` (N x 2) would read: the distance along
    each beam's world angle 2 pi j / beams to the nearest wall, at most `reach` (N x beams)."""
    a = 2 * np.pi * np.arange(beams) / beams
    d = np.stack([np.cos(a), np.sin(a)], axis=1)                        # beams x 2
    seg = _wall_segments(world)
    o = np.asarray(points, float)[:, None, None, :2]                    # N x 1 x 1 x 2
    a0, e = seg[None, None, :, 0], (seg[:, 1] - seg[:, 0])[None, None]  # 1 x 1 x S x 2
    dd = d[None, :, None, :]                                            # 1 x beams x 1 x 2
    cross = lambda u, v: u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]  # noqa: E731
    denom = cross(dd, e)
    with np.errstate(divide="ignore", invalid="ignore"):
        t, s = cross(a0 - o, e) / denom, cross(a0 - o, dd) / denom
    hit = (denom != 0) & (t >= 0) & (s >= 0) & (s <= 1)
    return np.minimum(np.where(hit, t, np.inf).min(axis=2), reach)


def obstacle_mask(ranges, d_safe, sector_deg, from_heading):
    """Which basis headings the agent leaves open (N x HEADINGS) given ranges (N x beams),
    as model/fusion.cpp's obstacle_mask: a heading is open when its sector's nearest range
    is at least d_safe; the sector is centred on the heading, or (from_heading) the beams
    from the heading clockwise over the sector's width less one beam."""
    beams = ranges.shape[1]
    spacing, half = 2 * np.pi / beams, np.radians(sector_deg) / 2
    j = spacing * np.arange(beams)
    out = np.empty((ranges.shape[0], HEADINGS), bool)
    for k in range(HEADINGS):
        theta = k * 2 * np.pi / HEADINGS
        mid, width = (theta - half + spacing / 2, half - spacing / 2) if from_heading else (theta, half)
        sector = np.abs(np.angle(np.exp(1j * (j - mid)))) <= width + 1e-9
        out[:, k] = ranges[:, sector].min(axis=1) >= d_safe
    return out


def flow_starts(world, ring=FLOW_RING_M, points=FLOW_RING_POINTS):
    """The static-flow test's starting points: the start and `points` around it, `ring` m away."""
    a = 2 * np.pi * np.arange(points) / points
    s = np.asarray(world.start[:2], float)
    return np.vstack([s, s + ring * np.stack([np.cos(a), np.sin(a)], axis=1)])


BASIN_EVERY = 4  # the goal-basin test: its flows start from every 4th map cell each way (1 m at 0.25 m cells)


def basin_points(ms, world, every=BASIN_EVERY):
    """The goal-basin test's starting points: the map cells of every `every`-th row and
    column that lie on the start's side of the wall's line, off the walls by the body's
    radius (N x 2)."""
    gx, gy = np.meshgrid(ms.x[::every], ms.y[::every])
    points = np.stack([gx.ravel(), gy.ravel()], axis=1)
    keep = on_start_side(points, world) & (wall_distance(points, world) >= BODY_RADIUS_M)
    return points[keep]


def _in_goal(points, world, params):
    r, g = float(params["goal_radius"]), np.asarray(world.goal[:2], float)
    off = np.abs(np.asarray(points, float) - g)
    return (off.max(axis=-1) if params["goal_shape"] == "square" else np.hypot(*off.T)) <= r


FLOW_TAIL = 12  # the static-flow test: a held flow's last decisions, over which its extent and path are measured


class PreplayGrid:
    """A scale's stored-preplay Q values over a map grid (grid_preplay_q's), each cell's
    computed when first asked for: a flow visits few of the grid's cells, and at a scale of
    thousands of place cells the whole grid takes a minute. grid[cells] gives the cells'
    Q values (len(cells) x HEADINGS, NaN at closed cells); open: which cells are open."""

    def __init__(self, rates, net, epsilon, clamp):
        from types import SimpleNamespace
        self.v = rates.reshape(rates.shape[0], -1)
        self.open = np.isfinite(self.v).all(axis=0)
        self.net = SimpleNamespace(adjacency_a=net.adjacency_a.astype(float), adjacency_b=net.adjacency_b.astype(float),
                                   reward=net.reward.astype(float))
        self.epsilon, self.clamp = epsilon, clamp
        self.q = np.full((self.v.shape[1], HEADINGS), np.nan)
        self.known = ~self.open

    def __getitem__(self, cells):
        cells = np.asarray(cells, int)
        need = np.unique(cells[~self.known[cells]])
        if need.size:
            self.q[need] = preplay_q(self.net, self.v[:, need], self.epsilon, self.clamp)
            self.known[need] = True
        return self.q[cells]


class ScreenedPreplayGrid(PreplayGrid):
    """A PreplayGrid whose preplay is screened by the wall (the screened-preplay flow test): at
    each map cell, the predicted rates of the place cells whose places (_places, of `ms`'s map
    of `rates`) lie across `world`'s first wall's centre line from the cell are set to 0 before
    the Q value is read."""

    def __init__(self, rates, net, epsilon, clamp, ms, world):
        super().__init__(rates, net, epsilon, clamp)
        gx, gy = np.meshgrid(ms.x, ms.y)
        self.points = np.stack([gx.ravel(), gy.ravel()], axis=1)
        self.place = _places(ms, rates)[0]
        self.ends = _wall_ends(world.walls[0], 0.0) if len(world.walls) else None

    def __getitem__(self, cells):
        from .networks import BASIS_COS, BASIS_SIN
        cells = np.asarray(cells, int)
        need = np.unique(cells[~self.known[cells]])
        if need.size:
            v, net = self.v[:, need], self.net
            shape = (len(self.place), len(need), 2)
            keep = np.ones(shape[:2], bool) if self.ends is None else ~_crosses(
                np.broadcast_to(self.place[:, None, :], shape), np.broadcast_to(self.points[need][None, :, :], shape),
                *self.ends)
            a, b = net.adjacency_a @ v, net.adjacency_b @ v
            for k in range(HEADINGS):
                u = np.where(keep, np.tanh(np.maximum(0.0, BASIS_COS[k] * a + BASIS_SIN[k] * b - v)), 0.0)
                self.q[need, k] = np.clip((net.reward @ u) / np.maximum(np.abs(u).sum(axis=0), self.epsilon), 0.0,
                                          self.clamp)
            self.known[need] = True
        return self.q[cells]


class GatedPreplayGrid(PreplayGrid):
    """A PreplayGrid of `net` gated by another scale's grid (the validity test's (g)): at each
    map cell its Q values, or 0 at every heading where `gate`'s largest Q value there, before
    the obstacle mask, is below `threshold`, so that the scale counts in the fusion only where
    the gate's values would let it."""

    def __init__(self, rates, net, gate, epsilon, clamp, threshold):
        super().__init__(rates, net, epsilon, clamp)
        self.gate, self.threshold = gate, threshold

    def __getitem__(self, cells):
        q = super().__getitem__(cells)
        shut = self.gate[cells].max(axis=1) < self.threshold
        return np.where(shut[:, None], 0.0, q)


def fuse(q, threshold, pairs):
    """The fusion's decision (model/fusion.cpp, fuse) over the masked Q values q (scales x
    N x HEADINGS): the scales whose largest Q reaches `threshold` are valid, each
    normalised by its peak and weighted by its directional variation (the sum of the
    differences of neighbouring headings, in the order "ccw" 0..7 or "as_coded" 0, 7,
    ..., 1) over all valid scales' sum; the heading is the fused profile's circular mean.
    Returns (whether a heading is named, N; the heading, rad, N; the dominant scale's
    index, the valid scale of the largest weight, -1 without one, N)."""
    q = np.asarray(q, float)
    peak = q.max(axis=2)
    ok = peak >= threshold
    qn = q / (peak[..., None] + 1e-6)
    order = np.arange(HEADINGS) if pairs == "ccw" else (HEADINGS - np.arange(HEADINGS)) % HEADINGS
    variation = np.where(ok, np.abs(np.diff(qn[..., order], axis=2)).sum(axis=2), 0.0)
    alpha = np.where(ok, variation / (variation.sum(axis=0) + 1e-6), 0.0)
    fused = (alpha[..., None] * np.where(ok[..., None], qn, 0.0)).sum(axis=0)
    a = np.arange(HEADINGS) * 2 * np.pi / HEADINGS
    sx, sy = fused @ np.cos(a), fused @ np.sin(a)
    dominant = np.where(ok.any(axis=0), np.argmax(np.where(ok, alpha, -1.0), axis=0), -1)
    named = (dominant >= 0) & ((sx != 0) | (sy != 0))
    return named, np.where(named, np.arctan2(sy, sx), 0.0), np.where(named, dominant, -1)


class SettledDecision:
    """The static flows' decision at points, reading settled rates: each scale's Q values
    (q: one array, ny*nx x HEADINGS with NaN at closed cells, or a PreplayGrid, or a list
    of either, one per scale of the strategy) at the nearest open map cell, each heading
    the obstacle rule closes there zeroed (the variant's d_safe and sector, from
    ranges_at), fused as the agent fuses them (fuse: the variant's validity threshold and
    pair order). decide(points) gives (whether a heading is named, N; the heading, rad, N)."""

    def __init__(self, ms, q, world, params):
        from scipy.ndimage import distance_transform_edt
        self.grids = [q] if isinstance(q, (np.ndarray, PreplayGrid)) else list(q)
        self.ms, self.world = ms, world
        ny, nx = ms.y.size, ms.x.size
        closed = ~np.logical_and.reduce([g.open if isinstance(g, PreplayGrid) else np.isfinite(g).all(axis=1)
                                         for g in self.grids]).reshape(ny, nx)
        _, (ni, nj) = distance_transform_edt(closed, return_indices=True)
        self.nearest_open = (ni * nx + nj).ravel()
        self.sector_rule = params["obstacle_sector"] == "from_heading"
        self.d_safe, self.sector = float(params["d_safe"]), float(params["obstacle_sector_deg"])
        self.threshold, self.pairs = float(params["validity_threshold"]), params.get("variation_pairs", "ccw")

    def __call__(self, points):
        ny, nx = self.ms.y.size, self.ms.x.size
        i, j = _cell_index(self.ms, points)
        cells = self.nearest_open[np.clip(i, 0, ny - 1) * nx + np.clip(j, 0, nx - 1)]
        mask = obstacle_mask(ranges_at(points, self.world, reach=self.d_safe + 1.0), self.d_safe, self.sector,
                             self.sector_rule)
        valid, heading, _ = fuse(np.where(mask, np.stack([g[cells] for g in self.grids]), 0.0), self.threshold,
                                 self.pairs)
        return valid, heading


class MaskedValues(SettledDecision):
    """A SettledDecision that gives, at points, what its fusion reads there: values(points) is
    (each scale's Q values at the nearest open map cell before the obstacle mask, scales x N x
    HEADINGS; the headings the mask leaves open, N x HEADINGS)."""

    def cells(self, points):
        """The nearest open map cell of each point (N), whose Q values the decision reads."""
        ny, nx = self.ms.y.size, self.ms.x.size
        i, j = _cell_index(self.ms, points)
        return self.nearest_open[np.clip(i, 0, ny - 1) * nx + np.clip(j, 0, nx - 1)]

    def values(self, points):
        cells = self.cells(points)
        mask = obstacle_mask(ranges_at(points, self.world, reach=self.d_safe + 1.0), self.d_safe, self.sector,
                             self.sector_rule)
        return np.stack([g[cells] for g in self.grids]), mask


class DominantDecision(MaskedValues):
    """A SettledDecision that gives, at points, which scale its fused decision rests on most:
    dominant(points) is fuse's dominant scale there (the index into its scales of the valid
    scale of the largest weight, -1 where none is valid), from the same masked Q values."""

    def dominant(self, points):
        q, mask = self.values(points)
        return fuse(np.where(mask, q, 0.0), self.threshold, self.pairs)[2]


def _pair_order(pairs):
    """The headings in the order the variation pairs them (fuse's): "ccw" 0..7, "as_coded" 0, 7, ..., 1."""
    return np.arange(HEADINGS) if pairs == "ccw" else (HEADINGS - np.arange(HEADINGS)) % HEADINGS


def fusion_weights(q, threshold, pairs):
    """fuse's weighing of Q values q (scales x N x HEADINGS): (each scale valid, its peak reaching
    `threshold`; its profile normalised by its peak; its directional variation, 0 where invalid;
    its weight, that variation over all valid scales' sum), each scales x N (the profile scales x
    N x HEADINGS)."""
    q = np.asarray(q, float)
    peak = q.max(axis=2)
    ok = peak >= threshold
    qn = q / (peak[..., None] + 1e-6)
    variation = np.where(ok, np.abs(np.diff(qn[..., _pair_order(pairs)], axis=2)).sum(axis=2), 0.0)
    return ok, qn, variation, np.where(ok, variation / (variation.sum(axis=0) + 1e-6), 0.0)


def variation_parts(q, mask, threshold, pairs):
    """The variation test's reading of Q values q (scales x N x HEADINGS, before the obstacle mask)
    at points whose open headings are `mask` (N x HEADINGS): {"valid": each scale valid as the
    fusion reads it (masked), "masked": its variation as the fusion reads it, "closed": the part
    of that from the pairs of neighbouring headings (fuse's pairs) that touch a closed heading,
    "unmasked valid" and "unmasked": its validity and variation read before the mask, "zero": the
    part of the latter from the pairs that touch a heading whose Q is 0}, each scales x N, the
    variations 0 where the scale is invalid."""
    q = np.asarray(q, float)
    order = _pair_order(pairs)

    def touching(flags):
        f = flags[..., order]
        return f[..., 1:] | f[..., :-1]

    def parts(values, marks):
        ok, qn, variation, _ = fusion_weights(values, threshold, pairs)
        steps = np.abs(np.diff(qn[..., order], axis=2))
        return ok, variation, np.where(ok, np.where(touching(marks), steps, 0.0).sum(axis=2), 0.0)

    ok, masked, closed = parts(np.where(mask, q, 0.0), np.broadcast_to(~mask, q.shape))
    free, unmasked, zero = parts(q, q == 0)
    return {"valid": ok, "masked": masked, "closed": closed, "unmasked valid": free, "unmasked": unmasked,
            "zero": zero}


def preplay_reach(ms, rates, net, points, cells):
    """The preplay-reach test's reach: at each of `points` (N x 2), read at its map cell `cells` (N), the
    distance (m) from the point to the centre of each basis heading's stored-preplay prediction
    (preplay_q's u, from the settled rates `rates`, n_place x ny x nx, through `net`'s adjacency):
    the prediction's rates over the cells' places (_places: each cell's map cell of largest rate).
    N x HEADINGS, NaN where a heading predicts nothing."""
    from .networks import BASIS_COS, BASIS_SIN
    place = _places(ms, rates)[0]
    v = np.asarray(rates, float).reshape(len(rates), -1)[:, cells]
    a, b = net.adjacency_a.astype(float) @ v, net.adjacency_b.astype(float) @ v
    points = np.asarray(points, float)[:, :2]
    out = np.full((len(cells), HEADINGS), np.nan)
    for k in range(HEADINGS):
        u = np.tanh(np.maximum(0.0, BASIS_COS[k] * a + BASIS_SIN[k] * b - v))
        total = u.sum(axis=0)
        some = total > 0
        out[some, k] = np.hypot(*((u[:, some].T @ place) / total[some, None] - points[some]).T)
    return out


def map_variation(ms, reward, points, ahead, pairs):
    """The preplay-reach test's map variation: a scale's map `reward` (ny x nx) read `ahead` m from each of
    `points` (N x 2) along each basis heading (maps_ahead), normalised by its largest value there,
    and its directional variation as the fusion reads a profile (fusion_weights, every profile
    valid). N, NaN where a reading lies off the grid or inside an obstacle."""
    m = maps_ahead(ms, reward, points, ahead)
    whole = np.isfinite(m).all(axis=1)
    variation = fusion_weights(np.where(whole[:, None], m, 0.0)[None], -np.inf, pairs)[2][0]
    return np.where(whole, variation, np.nan)


def profile_shape(q, threshold, pairs):
    """The profile-shape test's reading of Q values q (scales x N x HEADINGS, before the obstacle
    mask): (each valid profile's contrast, one less its smallest value over its largest; its shape,
    its directional variation as the fusion reads it over that contrast), each scales x N, NaN where
    the scale is invalid (and the shape where the contrast is 0)."""
    q = np.asarray(q, float)
    ok, _, variation, _ = fusion_weights(q, threshold, pairs)
    with np.errstate(divide="ignore", invalid="ignore"):
        contrast = np.where(ok, 1.0 - q.min(axis=2) / q.max(axis=2), np.nan)
        shape = np.where(ok & (contrast > 0), variation / contrast, np.nan)
    return contrast, shape


WEIGHT_FLOOR = 1e-3  # the weight-slope test: its cells' stored weights above this share of the scale's largest
LEAST_SLOPE_CELLS = 3  # ... and the fewest cells a slope is read over


def slope_cells(ms, rates, weights, world, floor=WEIGHT_FLOOR):
    """The weight-slope test's cells of one scale: (which cells have a field whose place, _places',
    lies on the start's side and whose weight of `weights` is above `floor` of the largest; each
    cell's way-round length from its place to the goal, way_round_length, m)."""
    place, active, _ = _places(ms, rates)
    w = np.asarray(weights, float)
    keep = active & on_start_side(place, world) & (w > floor * w.max()) if w.max() > 0 else np.zeros(len(w), bool)
    return keep, way_round_length(place, world)


def _theil_sen(y, x):
    """The Theil-Sen slope of y against x, NaN over fewer than LEAST_SLOPE_CELLS points or one x alone."""
    from scipy.stats import theilslopes
    if len(x) < LEAST_SLOPE_CELLS or np.unique(x).size < 2:
        return float("nan")
    return float(theilslopes(y, x)[0])


def weight_fall(ms, rates, weights, world, floor=WEIGHT_FLOOR):
    """The weight-slope test's fall of a scale's `weights` per metre: over its slope_cells, minus
    the Theil-Sen slope of the logarithm of each weight over the largest against the cell's
    way-round length (1/m; NaN over too few cells)."""
    keep, length = slope_cells(ms, rates, weights, world, floor)
    w = np.asarray(weights, float)
    return -_theil_sen(np.log(w[keep] / w.max()), length[keep]) if keep.any() else float("nan")


def replay_speed(ms, rates, weights, arrival, steps, world, floor=WEIGHT_FLOOR):
    """The weight-slope test's replay speed of a scale: over its slope_cells that the replay
    reaches (`arrival`, replay_arrival's, below `steps`), the Theil-Sen slope of the cells'
    way-round length against their arrival (m per replay step; NaN over too few cells)."""
    keep, length = slope_cells(ms, rates, weights, world, floor)
    keep &= np.asarray(arrival) < steps
    return _theil_sen(length[keep], np.asarray(arrival, float)[keep])


def neighbour_readings(ms, rates, weights, arrival, steps, world, distance, tau, floor=WEIGHT_FLOOR):
    """The neighbour test at one scale: over its slope_cells that have at least one other within
    `distance` (m, between places, _places'), each with those neighbours (itself included), the
    medians of (their weight contrast, one less the smallest of their `weights` over the largest;
    their arrival spread, the most steps between two of their `arrival`s below `steps`; the arrival
    model's contrast, one less exp(-spread / `tau`)), NaN without such a cell or arrival."""
    keep, _ = slope_cells(ms, rates, weights, world, floor)
    place = _places(ms, rates)[0][keep]
    w, a = np.asarray(weights, float)[keep], np.asarray(arrival, float)[keep]
    near = np.hypot(*(place[:, None, :] - place[None, :, :]).transpose(2, 0, 1)) <= distance
    contrast, spread = [], []
    for n in near[near.sum(axis=1) > 1]:
        contrast.append(1.0 - w[n].min() / w[n].max())
        r = a[n & (a < steps)]
        spread.append(r.max() - r.min() if r.size else np.nan)
    if not contrast:
        return float("nan"), float("nan"), float("nan")
    spread = np.asarray(spread)
    return float(np.median(contrast)), finite_median(spread), finite_median(1.0 - np.exp(-spread / tau))


SHUFFLES = 20  # the shuffle test: the random orders of a scale's start-side weights read per mapping


def shuffled_weights(ms, rates, weights, world, rng, floor=WEIGHT_FLOOR):
    """The shuffle test's weights of one scale: `weights` with those of its slope_cells given to the
    same cells in a random order drawn from `rng` (a numpy Generator), the other cells keeping theirs."""
    keep, _ = slope_cells(ms, rates, weights, world, floor)
    w, cells = np.asarray(weights, float).copy(), np.flatnonzero(keep)
    w[cells] = w[rng.permutation(cells)]
    return w


def start_side_values(ms, rates, weights, world, floor=WEIGHT_FLOOR):
    """The value-swap test's values of one scale: its slope_cells' weights over its largest weight."""
    keep, _ = slope_cells(ms, rates, weights, world, floor)
    w = np.asarray(weights, float)
    return w[keep] / w.max() if keep.any() else np.zeros(0)


def valued_weights(ms, rates, weights, world, values, floor=WEIGHT_FLOOR):
    """The value-swap test's weights of one scale: `weights` with its slope_cells given, in their own
    order, `values` (another scale's start_side_values) at the same ranks, by quantile, times this
    scale's largest weight; the other cells keeping theirs (all kept without cells or values)."""
    keep, _ = slope_cells(ms, rates, weights, world, floor)
    w, cells = np.asarray(weights, float).copy(), np.flatnonzero(keep)
    if cells.size and len(values):
        ranks = np.argsort(np.argsort(w[cells], kind="stable"), kind="stable")
        share = ranks / (cells.size - 1) if cells.size > 1 else np.full(1, 0.5)
        w[cells] = np.quantile(np.asarray(values, float), share) * w.max()
    return w


FUSED_SCALE = 1e9  # MaskAfterGrid: its fused profile's scale, so that no validity threshold applies to it again


class MaskAfterGrid(PreplayGrid):
    """The variation test's (m), the mask after the fusion, as one grid a SettledDecision reads as
    a single scale: at each map cell, `grids`' (PreplayGrids, one per scale) Q values weighed
    before the obstacle mask (fusion_weights: each scale's validity, normalisation and variation
    from its unmasked values), their fused profile times FUSED_SCALE, 0 where no scale is valid.
    The decision then masks that profile and takes its circular mean, as the fusion does: a
    single scale's weight is 1 wherever its masked profile varies, and scaling changes neither
    the heading nor, past the threshold, the validity."""

    def __init__(self, grids, threshold, pairs):
        self.grids, self.threshold, self.pairs = list(grids), threshold, pairs
        self.open = np.logical_and.reduce([g.open for g in self.grids])

    def __getitem__(self, cells):
        ok, qn, _, alpha = fusion_weights(np.stack([g[cells] for g in self.grids]), self.threshold, self.pairs)
        return FUSED_SCALE * (alpha[..., None] * np.where(ok[..., None], qn, 0.0)).sum(axis=0)


def static_flow(ms, q, world, params, starts, drive_m, decisions, tail=FLOW_TAIL, perturb=None, explore=None):
    """The stored networks' decisions followed with nothing a trial adds (no learning, no
    noise, no loop escapes, so no scale cooldown), from each of `starts` (N x 2): at a
    point, each scale's Q values (q: one array, ny*nx x HEADINGS with NaN at closed
    cells, or a PreplayGrid, or a list of either, one per scale of the strategy) at the
    nearest open map cell, each heading the obstacle rule closes at that point zeroed (the
    variant's d_safe and sector, from ranges_at), fused as the agent fuses them (fuse, the variant's
    validity threshold and pair order; one scale is the same with one); if that names a
    heading, a drive of `drive_m` along it, or no move if that would end within the body's
    radius of a wall. Runs `decisions` decisions, or until the point is in the goal (the
    variant's goal test) or no heading is named. Returns, per start: (outcome "goal", "no
    valid heading" or "held", decisions made, the share of them on the start's side of
    the wall's line, the end point, and over the last `tail` decisions (or as many as it
    made) the extent of the points it reached (the larger of their x and y ranges) and the
    length of its path between them). `perturb`: None, or (turns, drive lengths), each
    len(starts) x decisions (perturbations): a flow's k-th decision then turns its heading
    by its turns[k] and drives its lengths[k] instead of `drive_m`. `explore`: None, or
    (turns, lengths, bump turns: each len(starts) x decisions; first headings, len(starts))
    (explorations): a decision that names no heading then explores one segment, as the
    agent's fallback does, instead of ending the flow: the flow moves lengths[k] along its
    heading (its first heading, or its last move's), turned by turns[k] if its last move was
    a segment too; a segment that would end within the body's radius of a wall, or pass
    through an obstacle wall, does not move and turns the heading by bump turns[k] (the
    bumper's random turn). A flow that
    explores is then never "no valid heading": "held" means it was not in the goal when its
    decisions ran out."""
    decide = SettledDecision(ms, q, world, params)
    p = np.asarray(starts, float)[:, :2].copy()
    live = np.ones(len(p), bool)
    outcome = np.full(len(p), "held", dtype=object)
    made, on_start = np.zeros(len(p), int), np.zeros(len(p), int)
    last = np.full((tail + 1, len(p), 2), np.nan)   # the points after each of the last decisions, oldest first
    last[-1] = p
    if explore is not None:
        now, roamed = np.asarray(explore[3], float).copy(), np.zeros(len(p), bool)
    for _ in range(decisions):
        done = _in_goal(p, world, params) & live
        outcome[done], live[done] = "goal", False
        if not live.any():
            break
        idx = np.flatnonzero(live)
        valid, heading = decide(p[idx])
        if explore is None:
            outcome[idx[~valid]], live[idx[~valid]] = "no valid heading", False
            idx, heading = idx[valid], heading[valid]
        drive = drive_m
        if perturb is not None:  # each flow's own turn and drive length at its decision
            heading, drive = heading + perturb[0][idx, made[idx]], perturb[1][idx, made[idx]][:, None]
        if explore is not None:  # no heading named: one segment from the flow's own heading
            k = made[idx]
            roam = now[idx] + np.where(roamed[idx], explore[0][idx, k], 0.0)
            heading = np.where(valid, heading, roam)
            drive = np.where(valid[:, None], drive, explore[1][idx, k][:, None])
        to = p[idx] + drive * np.stack([np.cos(heading), np.sin(heading)], axis=1)
        free = wall_distance(to, world) >= BODY_RADIUS_M
        if explore is not None:  # nor may a segment pass through an obstacle wall
            free &= valid | ~_crosses_a_wall(p[idx], to, world)
            now[idx] = np.where(valid | free, heading, heading + explore[2][idx, k])
            roamed[idx] = ~valid
        made[idx] += 1
        on_start[idx] += on_start_side(p[idx], world)
        p[idx[free]] = to[free]
        last[:-1, idx], last[-1, idx] = last[1:, idx], p[idx]
    done = _in_goal(p, world, params) & live
    outcome[done] = "goal"
    share = np.where(made > 0, on_start / np.maximum(made, 1), np.nan)
    with np.errstate(invalid="ignore"):
        extent = np.nanmax(np.nanmax(last, axis=0) - np.nanmin(last, axis=0), axis=1)
    path = np.nansum(np.hypot(*np.moveaxis(np.diff(last, axis=0), -1, 0)), axis=0)
    return [(o, int(m), float(sh), pt, float(e), float(ln))
            for o, m, sh, pt, e, ln in zip(outcome, made, share, p, extent, path)]


GOAL_CROSSING_STEP_M = 5e-2  # the goal-crossing check: the goal test's points along a drive


def goal_crossings(ms, q, world, params, starts, drive_m, decisions=FLOW_TAIL, step_m=GOAL_CROSSING_STEP_M):
    """The goal-crossing check: from each of `starts` (N x 2), `decisions` more of static_flow's
    decisions (from `q` as it reads it, with nothing added: no perturbation or exploring), and
    whether any drive passes through the goal (the variant's goal test, _in_goal, at points every
    `step_m` along its segment). A flow stops at its first crossing, or where no heading is
    named; a drive that static_flow would not make (ending within the body's radius of a wall)
    crosses nothing. Returns N bools."""
    decide = SettledDecision(ms, q, world, params)
    p = np.asarray(starts, float)[:, :2].copy()
    live, crossed = np.ones(len(p), bool), np.zeros(len(p), bool)
    along = np.linspace(0.0, 1.0, int(np.ceil(drive_m / step_m)) + 1)
    for _ in range(decisions):
        idx = np.flatnonzero(live & ~crossed)
        if not idx.size:
            break
        valid, heading = decide(p[idx])
        live[idx[~valid]] = False
        idx, heading = idx[valid], heading[valid]
        to = p[idx] + drive_m * np.stack([np.cos(heading), np.sin(heading)], axis=1)
        free = wall_distance(to, world) >= BODY_RADIUS_M
        segment = p[idx, None, :] + along[None, :, None] * (to - p[idx])[:, None, :]
        crossed[idx] |= free & _in_goal(segment.reshape(-1, 2), world, params).reshape(len(idx), -1).any(axis=1)
        p[idx[free]] = to[free]
    return crossed


def decision_field(ms, q, world, params, step_m=1.0):
    """The static flows' decisions (SettledDecision, from `q` as static_flow reads it) at the
    points of a `step_m` lattice over the arena, those within the body's radius of a wall left
    out: (the points, N x 2; whether a heading is named, N; the heading, rad, N)."""
    sx, sy = world.arena_size
    gx, gy = np.meshgrid(np.arange(-sx / 2 + step_m / 2, sx / 2, step_m),
                         np.arange(-sy / 2 + step_m / 2, sy / 2, step_m))
    points = np.stack([gx.ravel(), gy.ravel()], axis=1)
    points = points[wall_distance(points, world) >= BODY_RADIUS_M]
    valid, heading = SettledDecision(ms, q, world, params)(points)
    return points, valid, heading


NEAR_GOAL_RADIUS_M = 3.0  # the near-goal decisions test: the points within this of the goal's centre
NEAR_GOAL_WITHIN_DEG = 45.0  # ... point at the goal when the heading named lies within this of its direction


def near_goal_pointing(points, valid, heading, world, params, radius_m=NEAR_GOAL_RADIUS_M,
                       within_deg=NEAR_GOAL_WITHIN_DEG):
    """The near-goal decisions test at one map (decision_field's points, valid, heading): the share
    of the points past the wall's line (off on_start_side), within `radius_m` of the goal's centre
    and outside the goal (the variant's goal test), where a heading is named within `within_deg` of
    the direction to the goal's centre; NaN with no such point."""
    pts = np.asarray(points, float)
    off = np.asarray(world.goal[:2], float) - pts
    keep = ~on_start_side(pts, world) & (np.hypot(*off.T) <= radius_m) & ~_in_goal(pts, world, params)
    if not keep.any():
        return float("nan")
    turn = np.angle(np.exp(1j * (np.asarray(heading, float) - np.arctan2(off[:, 1], off[:, 0]))))
    return float(np.mean((np.asarray(valid, bool) & (np.abs(turn) <= np.radians(within_deg)))[keep]))


def policy_figure(panels, world, out_dir, figures, name):
    """Rows of panels, each {"title", "points", "valid", "heading": decision_field's; "ends": the
    flows' end points, N x 2; "outcome": each flow's, "goal", "past" (the wall's line) or
    "held"}: the heading named at each point as an arrow (a grey dot where none is), and each
    flow's end point by its outcome."""
    from .figures import draw_arena
    rows, cols = len(panels), max(len(r) for r in panels)
    fig, axes = plt.subplots(rows, cols, figsize=(3.1 * cols, 3.2 * rows), squeeze=False)
    marks = {"goal": ("o", "tab:green"), "past": ("s", "tab:orange"), "held": ("x", "tab:red")}
    for ax_row, row in zip(axes, panels):
        for ax, c in zip(ax_row, row):
            draw_arena(ax, world)
            v, pts = np.asarray(c["valid"], bool), np.asarray(c["points"], float)
            ax.quiver(pts[v, 0], pts[v, 1], np.cos(c["heading"][v]), np.sin(c["heading"][v]), angles="xy",
                      scale_units="xy", scale=1.4, width=0.006, color="tab:blue", zorder=2)
            ax.plot(pts[~v, 0], pts[~v, 1], ".", color="0.6", ms=2, zorder=2)
            ends = np.asarray(c["ends"], float)
            for outcome, (marker, colour) in marks.items():
                at = np.asarray(c["outcome"]) == outcome
                ax.plot(ends[at, 0], ends[at, 1], marker, color=colour, ms=4, mew=1.2, zorder=4, ls="none",
                        label=f"flow ends: {outcome}")
            ax.set_title(c["title"], fontsize=8)
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_xlabel("")
            ax.set_ylabel("")
        for ax in ax_row[len(row):]:
            ax.axis("off")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(marks), fontsize=8, frameon=False)
    fig.subplots_adjust(bottom=0.07, top=0.95, wspace=0.05, hspace=0.15)
    save(fig, out_dir, name, figures, tight=False)


def drive_lengths(res, idx, traj, decisions=None):
    """The distances (m) a trial's drives covered: from a drive's first step to
    decision_steps steps on, for each of its decisions with outcome "drive" whose span
    the path holds (its decisions: res.decisions, or `decisions` if given)."""
    steps = _drive_steps(res)[res.trials.loc[idx, "variant"]]
    d = res.decisions(idx) if decisions is None else decisions
    s = d[d.outcome == "drive"].step.to_numpy() - 1
    s = s[s + steps < len(traj)]
    return np.hypot(*(traj[s + steps, :2] - traj[s, :2]).T)


def perturbations(n, decisions, median_deg, lengths, seed):
    """Perturbations for `n` static flows of up to `decisions` decisions, each flow's from
    its own generator (seeded by (seed, its index); seed an int or a sequence of them):
    (heading turns, rad, n x decisions:
    normal deviates whose median size is `median_deg`; drive lengths, m, n x decisions:
    drawn from `lengths`)."""
    from scipy.stats import norm
    sd = np.radians(median_deg) / norm.ppf(0.75)
    turns, drives = np.zeros((n, decisions)), np.zeros((n, decisions))
    for i in range(n):
        g = np.random.default_rng([*np.atleast_1d(seed).tolist(), i])
        turns[i], drives[i] = g.normal(0.0, sd, decisions), g.choice(np.asarray(lengths, float), decisions)
    return turns, drives


def explorations(n, decisions, sigma_deg, lengths, seed):
    """Exploration for `n` static flows of up to `decisions` decisions (static_flow's
    `explore`), each flow's from its own generator, seeded by (seed, its index, 1) (so
    apart from its perturbations'): (turns, rad, n x decisions: normal, sd `sigma_deg`;
    segment lengths, m, n x decisions: drawn from `lengths`; bump turns, rad, n x
    decisions: uniform on (-pi, pi); first headings, rad, n: uniform)."""
    turns, segments, bumps = (np.zeros((n, decisions)) for _ in range(3))
    first = np.zeros(n)
    for i in range(n):
        g = np.random.default_rng([*np.atleast_1d(seed).tolist(), i, 1])
        turns[i], segments[i] = g.normal(0.0, np.radians(sigma_deg), decisions), g.choice(
            np.asarray(lengths, float), decisions)
        bumps[i], first[i] = g.uniform(-np.pi, np.pi, decisions), g.uniform(-np.pi, np.pi)
    return turns, segments, bumps, first


def segment_lengths(traj, dominant, steps):
    """The distances (m) a path covered over each full exploration segment: each run of
    steps with no scale leading (dominant -1) cut into pieces of `steps` steps from its
    first, a piece's distance from the pose before it to its last (runs from the first
    step, which has no pose before it in the path, left out)."""
    explore = np.asarray(dominant) < 0
    edges = np.flatnonzero(np.diff(np.concatenate([[0], explore.astype(int), [0]])))
    out = []
    for a, b in zip(edges[::2], edges[1::2]):
        if a < 1:
            continue
        for s in range(a, b - steps + 1, steps):
            out.append(np.hypot(*(traj[s + steps - 1, :2] - traj[s - 1, :2])))
    return np.asarray(out, float)


def escape_ends(res, idx, traj, start, decisions=None):
    """Where each of a trial's loop escapes started and where it left the agent, and what
    followed: (the starts, N x 2: the pose before the step of the escape's loop decision;
    the ends, N x 2: the pose before the step of the first decision after it, or the
    trial's last pose if none followed; whether the escape let the agent out, N: the trial
    reached the goal with no loop decision after it). `start`: the trial's start pose, the
    pose before its first step. `decisions`: the trial's res.decisions, if read already."""
    d = res.decisions(idx) if decisions is None else decisions
    steps, loops = d.step.to_numpy(), np.flatnonzero(d.outcome.to_numpy() == "loop")
    poses = np.vstack([np.asarray(start, float)[:2], traj[:, :2]])  # poses[k]: after k counted steps
    starts = poses[steps[loops] - 1].reshape(-1, 2)
    ends = [poses[steps[k + 1] - 1] if k + 1 < len(steps) else poses[-1] for k in loops]
    out = np.zeros(len(loops), bool)
    if len(loops) and bool(res.trials.loc[idx, "reached_goal"]):
        out[-1] = True
    return starts, np.asarray(ends, float).reshape(-1, 2), out


def start_side_escapes(res, idx, traj, world, decisions=None):
    """A trial's decisions on the start's side of the wall's line, and its loop escapes
    begun there (a decision's pose: the pose before the step of its command, as
    escape_ends has it): (the decisions made there, the escapes begun there, those
    escapes' starts, N x 2). `decisions`: the trial's res.decisions, if read already."""
    d = res.decisions(idx) if decisions is None else decisions
    at = np.vstack([np.asarray(world.start, float)[:2], traj[:, :2]])[d.step.to_numpy() - 1].reshape(-1, 2)
    side = on_start_side(at, world)
    loop = side & (d.outcome.to_numpy() == "loop")
    return int(side.sum()), int(loop.sum()), at[loop]


def escape_before_crossing(res, idx, traj, world, decisions=None):
    """A trial's loop escapes begun on the start's side of the wall's line, and which of them
    came last at or before the path's last crossing off that side (last_crossing): (their
    starts, N x 2, and ends, N x 2, as escape_ends has them; the index of that escape among
    them, None if the path never crossed or no such escape came before). `decisions`: the
    trial's res.decisions, if read already."""
    d = res.decisions(idx) if decisions is None else decisions
    starts, ends, _ = escape_ends(res, idx, traj, world.start, decisions=d)
    steps = d.step.to_numpy()[d.outcome.to_numpy() == "loop"]
    side = on_start_side(starts, world) if len(starts) else np.zeros(0, bool)
    k = last_crossing(traj, world, world.start)
    before = np.flatnonzero(steps[side] <= k) if k is not None else []
    return starts[side], ends[side], int(before[-1]) if len(before) else None


def wall_end_distance(points, world):
    """Each point's distance (m) from the nearer end of the world's first obstacle wall's
    centre line."""
    a, b = _wall_ends(world.walls[0], 0.0)
    p = np.asarray(points, float).reshape(-1, 2)
    return np.minimum(np.hypot(*(p - a).T), np.hypot(*(p - b).T))


GAP_SAMPLE_M = 0.05  # gap_distance: the spacing of the points sampled along the gaps


def gap_distance(points, world, every=GAP_SAMPLE_M):
    """Each point's distance (m) from the gaps: the line of the world's first obstacle
    wall's centre line, beyond the wall's ends, inside the arena (the way from one side
    of that line to the other that does not cross the wall)."""
    cx, cy, length, _, yaw = world.walls[0]
    u = np.array([np.cos(yaw), np.sin(yaw)])
    half = np.asarray(world.arena_size, float) / 2
    beyond = length / 2 + np.arange(0.0, 2 * np.hypot(*half), every)
    s = np.concatenate([-beyond, beyond])
    line = np.array([cx, cy]) + s[:, None] * u
    keep = np.all(np.abs(line) <= half, axis=1)
    p = np.asarray(points, float).reshape(-1, 2)
    return np.min(np.hypot(*(p[:, None, :] - line[keep][None]).transpose(2, 0, 1)), axis=1)


def last_crossing(traj, world, start):
    """The counted step (1-based, as decisions number them) at which a path last passed
    from the start's side of the wall's line to the other side, or None if it ends on the
    start's side or never left it. `start`: the pose before the first step."""
    side = on_start_side(np.vstack([np.asarray(start, float)[:2], traj[:, :2]]), world)
    if side[-1]:
        return None
    back = np.flatnonzero(side[:-1] & ~side[1:])  # poses k -> k + 1: step k + 1 left the side
    return int(back[-1]) + 1 if len(back) else None


def _angle_deg(a, b):
    """The absolute difference of two headings (rad), in degrees, 0 to 180."""
    return np.degrees(np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b))))))


def heading_differences(res, idx, traj, world, start, decide, decisions=None):
    """The agent's drives beside the settled-rate policy (decide: a SettledDecision): (the
    drives, DataFrame rows of res.decisions (or of `decisions`, the trial's, if given);
    their poses, N x 2; the settled-rate headings there, rad, NaN where none is named; each
    drive's heading difference from it, deg, NaN where none is named; whether each lies on
    the start's side)."""
    d = res.decisions(idx) if decisions is None else decisions
    drives = d[d.outcome == "drive"]
    poses = np.vstack([np.asarray(start, float)[:2], traj[:, :2]])
    at = poses[drives.step.to_numpy() - 1]
    named, settled = decide(at)
    settled = np.where(named, settled, np.nan)
    off = np.where(named, _angle_deg(settled, drives.heading.to_numpy()), np.nan)
    return drives, at, settled, off, on_start_side(at, world)


def finite_median(values):
    """The median of `values`' finite entries (NaN without one)."""
    values = np.asarray(values, float)
    return float(np.median(values[np.isfinite(values)])) if np.isfinite(values).any() else np.nan


def start_side_median(off, on_start):
    """The median of heading_differences' differences over the drives on the start's side
    (NaN without one named there)."""
    return finite_median(off[on_start])


def crossing_decision(res, idx, traj, dominant, world, start, decide):
    """How a trial's path last got off the start's side (last_crossing), and what the
    settled-rate policy (decide: a SettledDecision) says at the agent's drives: None if it
    never did; else {"step": the crossing's step, "driving": whether the agent was on a
    decision's drive then (not exploring), "after": the outcome of the last decision at or
    before that step (None before the first), "start_deg": start_side_median of the
    trial's heading_differences, and if driving: "pose": that decision's pose (x, y),
    "live": its recorded heading, "settled": the settled-rate heading there (NaN if none
    is named), "off_deg": the two's difference}."""
    k = last_crossing(traj, world, start)
    if k is None:
        return None
    out = {"step": k, "driving": bool(dominant[k - 1] >= 0)}
    d = res.decisions(idx)
    before = np.flatnonzero(d.step.to_numpy() <= k)
    out["after"] = d.outcome.iloc[before[-1]] if len(before) else None
    drives, at, settled, off, on_start = heading_differences(res, idx, traj, world, start, decide, decisions=d)
    out["start_deg"] = start_side_median(off, on_start)
    if out["driving"]:
        j = int(np.flatnonzero(drives.step.to_numpy() <= k)[-1])
        out.update(pose=at[j], live=float(drives.heading.iloc[j]), settled=float(settled[j]), off_deg=float(off[j]))
    return out


def stored_preplay_figure(cells, world, out_dir, figures, name):
    """Each seed's stored-preplay reading of its map (stored_preplay: the rank correlation
    at each grid cell, -1 to 1) with its trial's path over it, one panel a seed."""
    seeds = sorted(cells, key=lambda k: k[1])
    cols = min(3, len(seeds))
    rows = -(-len(seeds) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.4 * cols, 3.4 * rows), squeeze=False)
    from .figures import draw_arena
    from .map_figures import _extent
    im = None
    for ax, key in zip(axes.ravel(), seeds):
        c = cells[key]
        im = ax.imshow(np.ma.masked_invalid(c["grid"]), origin="lower", extent=_extent(c["map"].x, c["map"].y),
                       cmap="RdBu", vmin=-1, vmax=1, interpolation="nearest")
        draw_arena(ax, world, overlay=True)
        ax.plot(c["path"][:, 0], c["path"][:, 1], color="black", lw=0.4, alpha=0.6)
        ax.set_title(f"seed {key[1]}", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    for ax in axes.ravel()[len(seeds):]:
        ax.axis("off")
    if im is not None:
        fig.colorbar(im, ax=axes.ravel().tolist(), fraction=0.03, pad=0.02,
                     label="rank correlation, stored Q against the map ahead")
    save(fig, out_dir, name, figures, tight=False)


def goal_to_wall_m(world):
    """The goal centre's distance from the centre line of the world's first obstacle wall
    (extended), in m; NaN in a world without one."""
    if not len(world.walls):
        return np.nan
    cx, cy, _, _, yaw = world.walls[0]
    return float(abs((world.goal[0] - cx) * -np.sin(yaw) + (world.goal[1] - cy) * np.cos(yaw)))


def trial_over_map(res, variant, world, strategy, scale, out_dir, figures, seed=None, pick="median", name=None):
    """The median (or, pick="slowest", the slowest) trial of a path-efficiency strategy over
    its scale's reward map, into `name` (by default why_<world>_<strategy>_<variant>.png);
    returns the shares of its steps near the goal and near the walls, and its outcome."""
    sel = res.select(variant, seed)
    t = sel.trials
    rows = t[(t.world == world) & (t.strategy == strategy) & (t.attempt == 0)].sort_values("steps")
    if rows.empty:
        return None
    idx = rows.index[-1 if pick == "slowest" else len(rows) // 2]
    path = sel.trajectory(idx)
    traj = path[["x", "y", "heading"]].to_numpy()
    w = sel.world_data[world]
    ms = sel.map_set(world)
    reward = ms.reward(scale)
    fig, ax = plt.subplots(figsize=(5.2, 5.2))
    vmin, vmax = limits([reward])
    im = imshow_map(ax, w, ms, reward, vmin, vmax)
    fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
    colours = Colours(sel.strategies, sel.scale_names)
    draw_path(ax, w, traj, path.dominant_scale.to_numpy(), colours, sel.scale_names)
    out = {"steps": int(t.loc[idx, "steps"]), "timed_out": bool(t.loc[idx, "timed_out"]),
           "near_goal": _near(traj, w.goal[:2], NEAR_GOAL_M), "near_walls": _near_walls(traj, w, NEAR_WALL_M),
           "exploring": float(np.mean(path.dominant_scale.to_numpy() < 0))}
    ax.set_title(f"{variant}{'' if seed is None else f' seed {seed}'}: {world} {strategy}, {pick} trial "
                 f"({out['steps']} steps"
                 f"{', timed out' if out['timed_out'] else ''})\nover the {scale}-scale reward map "
                 f"(0..{vmax:.3g})", fontsize=9)
    save(fig, out_dir, name or f"why_{world}_{strategy}_{variant}.png", figures)
    return out


def dominant_shares(res, variant, strategy="multiscale", seed=None):
    """{scale: share of the decision steps it dominated} over a file's rows of a strategy."""
    sel = res.select(variant, seed)
    t = sel.trials
    counts = np.zeros(len(sel.scale_names) + 1)
    for idx in t[(t.strategy == strategy) & ~t.failed].index:
        dom = sel.trajectory(idx).dominant_scale.to_numpy()
        counts += np.bincount(np.where(dom < 0, len(sel.scale_names), dom), minlength=len(counts))
    total = counts.sum()
    names = sel.scale_names + ["exploring"]
    return {n: float(c / total) if total else np.nan for n, c in zip(names, counts)}


def longest_leads(res, variant, strategy, scale, seed=None):
    """Per trial of a strategy that did not fail, in row order: the longest run of
    consecutive steps that `scale` led (0 where it led none)."""
    sel = res.select(variant, seed)
    t = sel.trials
    which = sel.scale_names.index(scale)
    out = []
    for idx in t[(t.strategy == strategy) & ~t.failed].index:
        led = np.concatenate([[0], sel.trajectory(idx).dominant_scale.to_numpy() == which, [0]]).astype(int)
        edges = np.flatnonzero(np.diff(led))  # run starts and ends, alternately
        out.append(int((edges[1::2] - edges[::2]).max()) if len(edges) else 0)
    return out


def exploring_counts(res, first_index=0):
    """{(variant, strategy): (steps exploring, counted steps)} over a file's final rows
    with index >= first_index (every root seed): from the exploring_steps column, or
    from the trajectories in files written before it."""
    t = res.trials
    t = t[~t.failed & (t["index"] >= first_index)]
    out = {}
    for (variant, strategy), g in t.groupby(["variant", "strategy"], sort=False):
        if g.exploring_steps.notna().all():  # the column (files of newer builds)
            out[(variant, strategy)] = (int(g.exploring_steps.sum()), int(g.steps.sum()))
            continue
        explored = total = 0
        for idx in g.index:
            data, _ = res.trajectory_arrays(idx)
            if data is None:
                continue
            explored += int((data[1] < 0).sum())
            total += len(data[1])
        out[(variant, strategy)] = (explored, total)
    return out


def exploring_shares(res, first_index=0):
    """{(variant, strategy): share of counted steps exploring}."""
    return {k: (e / n if n else np.nan) for k, (e, n) in exploring_counts(res, first_index).items()}


def rival_maximum(reward, x, y, goal):
    """The strongest trap of a reward map (ny x nx over grid x, y; NaN inside obstacles).

    Cells are added from the highest down, each joined to its added 4-neighbours. When
    two regions meet at a cell, the one without the goal's peak (or, if neither holds
    it, the one with the lower peak) ends there, and that cell's value is its saddle:
    the lowest level every obstacle-free route from its peak towards a higher one must
    descend to. The goal's peak is the highest cell within GOAL_PEAK_M of `goal`.
    Returns {"goal_peak", "rival", "saddle", "distance_m", "at"}: the most prominent
    (peak minus saddle) ended peak farther than RIVAL_AWAY_M from the goal; rival, saddle,
    distance_m and at are None when no peak is that far."""
    ny, nx = reward.shape
    gx, gy = np.meshgrid(x, y)
    flat, finite = reward.ravel(), np.isfinite(reward.ravel())
    dist = np.hypot(gx - goal[0], gy - goal[1]).ravel()
    near = np.flatnonzero(finite & (dist <= GOAL_PEAK_M))
    if not len(near):
        return None
    goal_cell = int(near[np.argmax(flat[near])])
    order = np.flatnonzero(finite)[np.argsort(-flat[finite], kind="stable")]
    parent = np.full(flat.size, -1)
    peak = np.arange(flat.size)

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    def holds_goal(root):
        return parent[goal_cell] >= 0 and find(goal_cell) == root

    ended = []  # (peak cell, saddle value)
    for i in order:
        parent[i] = i
        r, c = divmod(int(i), nx)
        for j in ((r - 1) * nx + c if r > 0 else -1, (r + 1) * nx + c if r + 1 < ny else -1,
                  i - 1 if c > 0 else -1, i + 1 if c + 1 < nx else -1):
            if j < 0 or parent[j] < 0:
                continue
            a, b = find(i), find(j)
            if a == b:
                continue
            if holds_goal(b) or (not holds_goal(a) and flat[peak[b]] > flat[peak[a]]):
                a, b = b, a  # a survives
            if peak[b] != i:
                ended.append((int(peak[b]), float(flat[i])))
            parent[b] = a
    # Regions never joined to the goal's (walled off from it) end at no level at all.
    roots = {int(find(i)) for i in order}
    ended += [(int(peak[r]), -np.inf) for r in roots if not holds_goal(r)]
    out = {"goal_peak": float(flat[goal_cell]), "rival": None, "saddle": None, "distance_m": None, "at": None}
    rivals = [(p, sad) for p, sad in ended if dist[p] > RIVAL_AWAY_M]
    if rivals:
        p, sad = max(rivals, key=lambda t: flat[t[0]] - t[1])
        out.update(rival=float(flat[p]), saddle=sad, distance_m=float(dist[p]),
                   at=(float(gx.ravel()[p]), float(gy.ravel()[p])))
    return out


AWAY_DEG = 90.0  # a first decision turns away when its drive heads more than this off the goal


def _circular_mean(angles):
    return float(np.arctan2(np.sin(angles).mean(), np.cos(angles).mean()))


def _turn_deg(a, b):
    """|b - a| wrapped to [0, 180] degrees."""
    return float(np.degrees(np.abs((b - a + np.pi) % (2 * np.pi) - np.pi)))


def decisions(dominant, drive_steps, end=None):
    """(first step, last step + 1) of each decision's drive before step `end`: the runs of
    steps a scale led, cut into pieces of `drive_steps`."""
    led = dominant[:end] >= 0
    out, k = [], 0
    while k < len(led):
        if not led[k]:
            k += 1
            continue
        stop = k
        while stop < len(led) and stop - k < drive_steps and led[stop]:
            stop += 1
        out.append((k, stop))
        k = stop
    return out


def first_turn(traj, dominant, goal, drive_steps):
    """Whether an episode's first decision turns away from the goal: the circular mean of
    the heading over the first decision's drive (the first run of steps a scale led, at
    most `drive_steps` of them) against the bearing to the goal at its first step. None
    when the episode has no decision."""
    drives = decisions(dominant, drive_steps)
    if not drives:
        return None
    k, end = drives[0]
    bearing = np.arctan2(goal[1] - traj[k, 1], goal[0] - traj[k, 0])
    return _turn_deg(bearing, _circular_mean(traj[k:end, 2])) > AWAY_DEG


REVERSAL_DEG = 135.0  # a turn between two decisions' headings beyond this turns back
LAST_DECISIONS = 10  # the decisions before a lock-out whose turns count


def reversals_before(traj, dominant, step, drive_steps, last=LAST_DECISIONS):
    """(turns, reversals) among the last `last` decisions before `step`: the turns between
    consecutive decisions' headings (each the circular mean over its drive), and how many
    of them exceed REVERSAL_DEG."""
    headings = [_circular_mean(traj[a:b, 2]) for a, b in decisions(dominant, drive_steps, step)[-last:]]
    turns = [_turn_deg(a, b) for a, b in zip(headings, headings[1:])]
    return len(turns), sum(t > REVERSAL_DEG for t in turns)


def _episode_paths(res, first_episode=0, world=None, seed=None):
    """((variant, seed, strategy), trials row, path, dominant scales, goal) of each first
    attempt that did not fail, from `first_episode` on (of `world` alone, and of root seed
    `seed` alone, if given), in a file that keeps paths."""
    t = res.trials
    t = t[(t.attempt == 0) & ~t.failed & (t["index"] >= first_episode)]
    if world is not None:
        t = t[t.world == world]
    if seed is not None:
        t = t[t.root_seed == seed]
    for idx, row in t.iterrows():
        data, _ = res.trajectory_arrays(idx)
        if data is not None:
            yield ((row.variant, int(row.root_seed), row.strategy), idx, data[0], data[1],
                   res.world_data[row.world].goal[:2])


def _params(res):
    """{variant: its resolved model parameters} of a result file."""
    import yaml
    config = yaml.safe_load(res.attrs["config_yaml"])
    return {v["name"]: v["config"]["params"] for v in config["variants"]}


def _drive_steps(res):
    """{variant: its decision steps} of a result file."""
    return {name: int(p["decision_steps"]) for name, p in _params(res).items()}


def first_turns(res, first_episode=1):
    """{(variant, seed, strategy): (episodes with a decision, those whose first decision
    turned away)} over a policy-learning file's first attempts from `first_episode` on."""
    steps = _drive_steps(res)
    out = {}
    for key, _, traj, dominant, goal in _episode_paths(res, first_episode):
        away = first_turn(traj, dominant, goal, steps[key[0]])
        if away is None:
            continue
        n, k = out.get(key, (0, 0))
        out[key] = (n + 1, k + int(away))
    return out


LOCKED_OUT_STEPS = 300  # an episode ending with at least this many steps no scale led is locked out


def lock_out_onset(traj, dominant, min_steps=LOCKED_OUT_STEPS):
    """(step, x, y) where an episode's lock-out begins: the step after the last one a scale
    led, when at least `min_steps` steps follow it to the episode's end; None otherwise
    (also when no scale ever led)."""
    led = np.flatnonzero(dominant >= 0)
    if not len(led):
        return None
    k = int(led[-1]) + 1
    if len(dominant) - k < min_steps:
        return None
    return k, float(traj[k, 0]), float(traj[k, 1])


def lock_outs(res, first_episode=1):
    """{(variant, seed, strategy): (episodes, [(distance from the goal's centre, (turns,
    reversals) of its last decisions) at each locked-out episode's onset])} over a
    policy-learning file's first attempts from `first_episode` on."""
    steps = _drive_steps(res)
    out = {}
    for key, _, traj, dominant, goal in _episode_paths(res, first_episode):
        n, found = out.get(key, (0, []))
        onset = lock_out_onset(traj, dominant)
        if onset is not None:
            found = found + [(float(np.hypot(onset[1] - goal[0], onset[2] - goal[1])),
                              reversals_before(traj, dominant, onset[0], steps[key[0]]))]
        out[key] = (n + 1, found)
    return out


def weakest_prediction(predicted):
    """Per decision (rows of eight prediction sums, |vhat_k|_1): the smallest over the
    ring's median, NaN where the median is 0."""
    predicted = np.asarray(predicted, float)
    median = np.median(predicted, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(median > 0, predicted.min(axis=1) / median, np.nan)


def reversal_decisions(res, first_episode=1):
    """{(variant, seed, strategy): (weakest predictions of the reversing decisions, of the
    other decisions)} over the single-scale agents' first attempts from `first_episode`
    on, in a file run with `decisions: true`. Decisions are the drives logged; a
    reversing one is among the last LAST_DECISIONS before a lock-out (lock_out_onset)
    and turns more than REVERSAL_DEG from the drive before it; the others are those not
    among the last LAST_DECISIONS before a lock-out."""
    out = {}
    for key, idx, traj, dominant, _ in _episode_paths(res, first_episode):
        scales = res.strategy_scales(key[0], key[2])
        if len(scales) != 1:
            continue
        d = res.decisions(idx)
        d = d[d.outcome == "drive"]
        weakest = weakest_prediction(d[[f"predicted_{scales[0]}_{k}" for k in range(8)]].to_numpy())
        heading = d.heading.to_numpy()
        turns = np.array([0.0] + [_turn_deg(a, b) for a, b in zip(heading, heading[1:])])
        last = np.zeros(len(d), bool)
        onset = lock_out_onset(traj, dominant)
        if onset is not None:
            # a decision's step column is 1-based (the step its command drives)
            last[np.flatnonzero(d.step.to_numpy() - 1 < onset[0])[-LAST_DECISIONS:]] = True
        rev, other = out.get(key, ([], []))
        out[key] = (rev + list(weakest[last & (turns > REVERSAL_DEG)]), other + list(weakest[~last]))
    return out


FIELD_LEAST_CELLS = 4  # the multi-field cut test: a field's piece counts from this many map cells


def field_pieces(rates, open_cells, least=FIELD_LEAST_CELLS):
    """How many fields each place cell has: the connected pieces (8-neighbour) of at least
    `least` map cells of its half-maximum field (half_max_fields) over the open cells. An
    n_cells int array."""
    from scipy import ndimage
    _, field = half_max_fields(rates, open_cells)
    out = np.zeros(len(field), int)
    for i in np.flatnonzero(field.any(axis=(1, 2))):
        labels, _ = ndimage.label(field[i], structure=np.ones((3, 3)))
        out[i] = int((np.bincount(labels.ravel())[1:] >= least).sum())
    return out


def initial_reward(net, params):
    """The reward weights before a stored network's replay: its lasting weights less the update
    of the replay from its rates at the goal (graph_replay, replay_update; float64), under the
    variant's `params`."""
    steps, tau, norm = int(params["replay_steps"]), float(params["replay_tau"]), params["replay_norm"]
    d = graph_replay(net.adjacency_a, net.adjacency_b, net.activity["v"], steps, tau, norm)
    return np.asarray(net.reward_lasting, float) - replay_update(d)


def replay_again(ms, rates, net, world, params, start=None, factor=1.0, links=None):
    """The stored network `net` replayed again (graph_replay, float64) from `start` (its rates at
    the goal unless given) with its adjacency times `factor` and only its `links` (graph_replay;
    all unless given), the update added to initial_reward: (the weights' own reading,
    weight_reading; the reward map's, over the map grid's place-cell `rates`, way_round_reading)."""
    from .networks import reward_rates
    v = np.asarray(net.activity["v"], float) if start is None else start
    steps, tau, norm = int(params["replay_steps"]), float(params["replay_tau"]), params["replay_norm"]
    a, b = (factor * np.asarray(m, float) for m in (net.adjacency_a, net.adjacency_b))
    w = initial_reward(net, params) + replay_update(graph_replay(a, b, v, steps, tau, norm, links=links))
    eps, clamp = float(params["reward_epsilon"]), float(params["reward_clamp"])
    return weight_reading(ms, rates, w, world), way_round_reading(ms, reward_rates(w, rates, eps, clamp), world)


def start_cut(ms, rates, net, world, params, share):
    """The start test at one scale: replay_again from the stored rates at the goal cut at
    `share` of their largest (the cells below it set to 0)."""
    v = np.asarray(net.activity["v"], float)
    return replay_again(ms, rates, net, world, params, start=np.where(v >= share * v.max(), v, 0.0))


def two_step_spread(adjacency_a, adjacency_b, v_goal):
    """The far-link test's two-step spread of the graph replay from `v_goal`: M vbar(1), with
    vbar(1) = tanh(max(0, M v_goal + v_goal)) and M the replay's matrix (replay_matrix)."""
    m = replay_matrix(adjacency_a, adjacency_b)
    v = np.asarray(v_goal, float)
    return m @ np.tanh(np.maximum(0.0, m @ v + v))


NEAR_LINK_DIAMETERS = 2.0  # the far-link test: links kept between cells within this many field diameters


def way_round_pairs(points, world, margin=WALL_END_MARGIN_M):
    """The way-round length (m) between every two of `points` (N x 2) past the world's first
    obstacle wall, as way_round_length takes it to the goal: straight where the segment
    between them clears the wall's centre line extended by `margin` at each end, otherwise by
    the nearer of those ends. N x N."""
    p = np.asarray(points, float)[:, :2]
    straight = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])
    if not len(world.walls):
        return straight
    ends = _wall_ends(world.walls[0], margin)
    blocked = _crosses(np.broadcast_to(p[:, None, :], straight.shape + (2,)),
                       np.broadcast_to(p[None, :, :], straight.shape + (2,)), *ends)
    to_end = [np.hypot(*(e - p).T) for e in ends]
    return np.where(blocked, np.minimum(*(d[:, None] + d[None, :] for d in to_end)), straight)


def near_links(ms, rates, diameters=NEAR_LINK_DIAMETERS, world=None):
    """The far-link test's near links of a mapping's scale: (an n_place x n_place mask of the
    pairs of cells whose places (each cell's map cell of largest rate, of `rates`, n_place x ny x
    nx) lie within `diameters` times the median field diameter of each other, in a straight
    line, or by the way round `world`'s wall if given (way_round_pairs); that median diameter
    (m): over the cells with a field, of the circle as large as its half-maximum field,
    field_areas)."""
    place, _, _ = _places(ms, rates)
    area = field_areas(rates, np.isfinite(np.asarray(rates, float)).all(axis=0))
    diameter = float(np.median(2.0 * np.sqrt(area[area > 0] / np.pi)))
    if world is None:
        d = np.hypot(place[:, None, 0] - place[None, :, 0], place[:, None, 1] - place[None, :, 1])
    else:
        d = way_round_pairs(place, world)
    return d <= diameters * diameter, diameter


def far_link_replay(ms, rates, net, world, params, diameters=NEAR_LINK_DIAMETERS, way_round=False):
    """The far-link test at one scale of one mapping: {"spread": the rank correlation over the
    cells with a field placed on the start's side between the stored replay's update (recomputed,
    graph_replay) and the two-step spread (two_step_spread), "weights", "map": replay_again with
    only the near links (near_links, by the way round the wall if `way_round`), "kept": the
    share of the replay matrix's positive mass between cells with a field that those links keep,
    "diameter": the median field diameter}."""
    steps, tau, norm = int(params["replay_steps"]), float(params["replay_tau"]), params["replay_norm"]
    v = np.asarray(net.activity["v"], float)
    update = graph_replay(net.adjacency_a, net.adjacency_b, v, steps, tau, norm)
    spread = two_step_spread(net.adjacency_a, net.adjacency_b, v)
    _, place, active = _way_round_closeness(ms, rates, world)
    keep = active & on_start_side(place, world)
    links, diameter = near_links(ms, rates, diameters, world if way_round else None)
    m = np.maximum(replay_matrix(net.adjacency_a, net.adjacency_b), 0.0)[np.ix_(active, active)]
    weights, reward_map = replay_again(ms, rates, net, world, params, links=links)
    return {"spread": _rank_correlation(update[keep], spread[keep]), "weights": weights, "map": reward_map,
            "kept": float(m[links[np.ix_(active, active)]].sum() / m.sum()) if m.sum() > 0 else np.nan,
            "diameter": diameter}


def near_link_network(ms, rates, net, params, preplay, diameters=NEAR_LINK_DIAMETERS, world=None):
    """The near-link flow test's network of one scale: `net`'s weights plus the near-link
    replay's update (graph_replay through near_links, by the way round `world`'s wall if given,
    from its stored rates at the goal) less the stored replay's; its adjacency the near links
    only if `preplay`, else its own. A SimpleNamespace of adjacency_a, adjacency_b and reward
    (float64), as PreplayGrid reads."""
    from types import SimpleNamespace
    links, _ = near_links(ms, rates, diameters, world)
    steps, tau, norm = int(params["replay_steps"]), float(params["replay_tau"]), params["replay_norm"]
    a, b, v = (np.asarray(x, float) for x in (net.adjacency_a, net.adjacency_b, net.activity["v"]))
    near_a, near_b = np.where(links, a, 0.0), np.where(links, b, 0.0)
    reward = (np.asarray(net.reward, float) + replay_update(graph_replay(near_a, near_b, v, steps, tau, norm))
              - replay_update(graph_replay(a, b, v, steps, tau, norm)))
    return SimpleNamespace(adjacency_a=near_a if preplay else a, adjacency_b=near_b if preplay else b, reward=reward)


def adjacency_norm(net):
    """A scale's adjacency norm: A and B together (Frobenius), in float64."""
    return float(np.hypot(np.linalg.norm(np.asarray(net.adjacency_a, float)),
                          np.linalg.norm(np.asarray(net.adjacency_b, float))))


def replay_cut(ms, rates, net, world, params, rng, cut, pool):
    """The replay-cut tests at one scale of one mapping (docs/fidelity-why.md): the stored
    network `net` (networks.ScaleNetwork) replayed again from its rates at the goal with the
    `cut` cells' adjacency removed (an n_place mask; graph_replay's cut), with as many cells of
    `pool` (a mask) drawn by `rng` removed instead, and with the cut cells' reward weights also
    set to 0, each reward map over the map grid's place-cell `rates` read by
    way_round_reading. Returns {"residual": the largest stored lasting weight less the
    recomputed replay's update (the initial weights), "cells": the cut cells, "stored", "cut",
    "control", "dropped": the readings}; the control NaN with fewer pool cells than cut ones."""
    from .networks import reward_rates
    eps, clamp = float(params["reward_epsilon"]), float(params["reward_clamp"])
    steps, tau, norm = int(params["replay_steps"]), float(params["replay_tau"]), params["replay_norm"]
    lasting = np.asarray(net.reward_lasting, float)
    w0 = initial_reward(net, params)
    reading = lambda w: way_round_reading(ms, reward_rates(w, rates, eps, clamp), world)  # noqa: E731

    def replayed(cells):
        return w0 + replay_update(graph_replay(net.adjacency_a, net.adjacency_b, net.activity["v"], steps, tau,
                                               norm, cut=cells))
    control, candidates = np.nan, np.flatnonzero(pool)
    if len(candidates) >= cut.sum():
        picked = np.zeros(len(lasting), bool)
        picked[rng.choice(candidates, size=int(cut.sum()), replace=False)] = True
        control = reading(replayed(picked))
    without = replayed(cut)
    return {"residual": float(np.max(np.abs(w0))), "cells": int(cut.sum()), "stored": reading(lasting),
            "cut": reading(without), "control": control, "dropped": reading(np.where(cut, 0.0, without))}


def two_sided_cut(ms, rates, net, world, params, rng):
    """replay_cut of the two-sided cells (strip_cells), the control drawn from the one-sided."""
    both, touch = strip_cells(rates, np.isfinite(rates).all(axis=0), wall_strips(ms, world))
    return replay_cut(ms, rates, net, world, params, rng, both, touch & ~both)


def multi_field_cut(ms, rates, net, world, params, rng):
    """replay_cut of the multi-field cells (field_pieces: two or more), the control drawn from
    the single-field ones, with "share": the multi-field cells over the cells with a field."""
    pieces = field_pieces(rates, np.isfinite(rates).all(axis=0))
    out = replay_cut(ms, rates, net, world, params, rng, pieces >= 2, pieces == 1)
    out["share"] = float((pieces >= 2).sum() / max((pieces >= 1).sum(), 1))
    return out


FRONT_RATE = 0.5  # the replay-front test: a cell's arrival is the first replay step its replayed rate reaches this


def replay_arrival(adjacency_a, adjacency_b, v_goal, steps, at=FRONT_RATE):
    """Each place cell's arrival in the graph replay from `v_goal` (graph_replay's spread): the
    first step t < steps at which its replayed rate vbar(t) reaches `at`, or `steps` if it
    never does. An n_place int array."""
    m = replay_matrix(adjacency_a, adjacency_b)
    vbar = np.asarray(v_goal, float)
    out = np.full(len(vbar), steps)
    for t in range(steps):
        out[(out == steps) & (vbar >= at)] = t
        vbar = np.tanh(np.maximum(0.0, m @ vbar + vbar))
    return out


def front_reading(ms, rates, arrival, world, margin=WALL_END_MARGIN_M):
    """The replay front's reading of the way round: each open map cell takes the `arrival` of
    the place cell most active there (of `rates`, n_place x ny x nx; NaN inside obstacles, and
    at cells where no place cell is active), and way_round_reading reads that arrival, negated."""
    r = np.asarray(rates, float)
    open_cells = np.isfinite(r).all(axis=0)
    filled = np.where(open_cells, r, -np.inf)
    front = -np.asarray(arrival, float)[np.argmax(filled, axis=0)]
    front[~open_cells | ~(np.where(open_cells, r, 0.0) > 0).any(axis=0)] = np.nan
    return way_round_reading(ms, front, world, margin)


MAP_CELL_AREA_M2 = 0.0625  # the edge-length test's field areas: a 0.25 m map cell


def field_areas(rates, open_cells, cell_area=MAP_CELL_AREA_M2):
    """Each place cell's field area (m2): its half-maximum field's cells (half_max_fields) times
    `cell_area`; 0 for a cell silent everywhere."""
    return half_max_fields(rates, open_cells)[1].sum(axis=(1, 2)) * cell_area


def activity_parts(rates, cells, cell_area=MAP_CELL_AREA_M2):
    """The activity test's reading of a scale's settled rates (n_place x ny x nx, NaN off the open map):
    (at each map cell of `cells` (flat indices), its active count, how many cells' rates are above 0,
    and its evenness, effective_cells of the rates over that count; the coverage, how many cells are
    active at an open map cell on average, their active areas summed over the open area; the median
    field area, field_areas', over the cells with a field)."""
    r = np.asarray(rates, float)
    open_cells = np.isfinite(r).all(axis=0)
    v = np.where(open_cells, r, 0.0).reshape(len(r), -1)
    count = (v[:, cells] > 0).sum(axis=0)
    evenness = effective_cells(v[:, cells], axis=0) / np.where(count > 0, count, np.nan)
    areas = field_areas(r, open_cells, cell_area)
    coverage = float((v[:, open_cells.ravel()] > 0).sum(axis=0).mean()) if open_cells.any() else float("nan")
    return count, evenness, coverage, float(np.median(areas[areas > 0])) if (areas > 0).any() else float("nan")


def _places(ms, rates):
    """(each place cell's place, its map cell of largest rate (n_place x 2, m), which cells are
    active somewhere, the rates flattened with NaN as 0 (n_place x cells))."""
    r = np.nan_to_num(np.asarray(rates, float), nan=0.0).reshape(len(rates), -1)
    gx, gy = np.meshgrid(ms.x, ms.y)
    return np.stack([gx.ravel(), gy.ravel()], axis=1)[np.argmax(r, axis=1)], r.max(axis=1) > 0, r


def _weighted_distance(place, active, weights):
    """The mean distance between the places of the cells every positive entry of `weights`
    (n_place x n_place) links, weighted by the entry, the diagonal and inactive cells left out;
    NaN with no such entry."""
    w = np.where((weights > 0) & active[:, None] & active[None, :], weights, 0.0)
    np.fill_diagonal(w, 0.0)
    d = np.hypot(place[:, None, 0] - place[None, :, 0], place[:, None, 1] - place[None, :, 1])
    total = w.sum()
    return float((w * d).sum() / total) if total > 0 else np.nan


def overlap_length(ms, rates):
    """The fields' overlap length (m): _weighted_distance with every two cells weighted by the
    overlap of their rates (of `rates`, n_place x ny x nx; the sum over the open map cells of the
    product of the two)."""
    place, active, r = _places(ms, rates)
    return _weighted_distance(place, active, r @ r.T)


def edge_length(ms, rates, adjacency_a, adjacency_b):
    """The replay graph's edge length (m): the mean distance between the places (each cell's
    map cell of largest rate, of `rates`, n_place x ny x nx) of the cells each positive entry of
    the replay's matrix (the adjacency's max over the basis headings) links, weighted by the
    entry, the diagonal and the cells silent everywhere left out. NaN with no such entry."""
    place, active, _ = _places(ms, rates)
    return _weighted_distance(place, active, replay_matrix(adjacency_a, adjacency_b))


def field_spill(rates, open_cells):
    """Each place cell's spill: the share of its rate (of `rates`, n_cells x ny x nx), summed
    over the open cells (`open_cells`, ny x nx), that lies outside its half-maximum field
    (half_max_fields); NaN for a cell silent everywhere."""
    r, field = half_max_fields(rates, open_cells)
    total = r.sum(axis=(1, 2))
    inside = np.where(field, r, 0.0).sum(axis=(1, 2))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(total > 0, 1.0 - inside / total, np.nan)


def cut_rates(rates, share):
    """The settled rates as the overlap-cut test's rule would see them at each map cell: a
    place cell's rate (of `rates`, n_place x ny x nx) where it is at least `share` times the
    largest rate there, else 0; NaN (obstacles) as 0."""
    r = np.nan_to_num(np.asarray(rates, float), nan=0.0)
    return np.where(r >= share * r.max(axis=0, keepdims=True), r, 0.0)


def cut_overlap_length(ms, rates, share):
    """overlap_length of the cut rates (cut_rates at `share`), each cell's place kept at the
    largest of its uncut rates: the fields' overlap as the cut rule sees it (m)."""
    from scipy import sparse
    place, active, _ = _places(ms, rates)
    cut = sparse.csr_matrix(cut_rates(rates, share).reshape(len(rates), -1))
    return _weighted_distance(place, active, (cut @ cut.T).toarray())


def _way_round_closeness(ms, rates, world):
    """(each cell's closeness to the goal along the way round at its place: the longest
    way_round_length among the cells with a field less its own, 0 for a silent cell; its
    place; which cells have a field) over a mapping's settled `rates` (n_place x ny x nx)."""
    place, active, _ = _places(ms, rates)
    length = way_round_length(place, world)
    top = length[active].max() if active.any() else 0.0
    return np.where(active, top - length, 0.0), place, active


def ideal_readout(ms, rates, world, epsilon=1e-4, clamp=1e6):
    """The readout test's ideal reading: the reward weights set to each cell's way-round
    closeness (_way_round_closeness), read over the map through `rates` as the model reads a
    reward map (networks.reward_rates), then by way_round_reading."""
    from .networks import reward_rates
    w, _, _ = _way_round_closeness(ms, rates, world)
    return way_round_reading(ms, reward_rates(w, rates, epsilon, clamp), world)


def ideal_network(ms, rates, net, world):
    """The ideal-map flow test's network of one scale: `net`'s adjacency, its reward weights each
    cell's way-round closeness (_way_round_closeness) over the largest, so that the goal's cells
    weigh 1: ramp_network's, its top the largest way-round length of the cells' places, over its
    largest weight. A SimpleNamespace of adjacency_a, adjacency_b and reward, as PreplayGrid reads."""
    place, active, _ = _places(ms, rates)
    top = way_round_length(place, world)[active].max() if active.any() else 0.0
    return ramp_network(ms, rates, net, world, top, peak_one=True)


def ramp_network(ms, rates, net, world, top, peak_one=False):
    """A network of one scale whose reward weights are a ramp along the way round: `net`'s
    adjacency, each cell's weight `top` less the way-round length from its place (_places',
    way_round_length), at least 0, over `top` (over the largest of them if `peak_one`); 0 for a
    cell without a field, and every weight 0 where the divisor is not above 0. The common-ramp
    test gives both scales one `top` (open_top)."""
    from types import SimpleNamespace
    place, active, _ = _places(ms, rates)
    w = np.where(active, np.maximum(top - way_round_length(place, world), 0.0), 0.0)
    over = w.max() if peak_one else top
    return SimpleNamespace(adjacency_a=net.adjacency_a, adjacency_b=net.adjacency_b,
                           reward=w / over if over > 0 else np.zeros_like(w))


def open_top(ms, rates, world):
    """The largest way-round length (way_round_length) from the open map cells of `rates`
    (n_place x ny x nx, NaN inside obstacles)."""
    gx, gy = np.meshgrid(ms.x, ms.y)
    cells = np.isfinite(np.asarray(rates, float)).all(axis=0).ravel()
    return float(way_round_length(np.stack([gx.ravel(), gy.ravel()], axis=1)[cells], world).max())


def field_closeness(ms, rates, world):
    """(each cell's field closeness: the largest way_round_length among the cells' places, as in
    _way_round_closeness, less the mean way_round_length over the map's cells weighted by the
    cell's settled `rates` there, 0 for a silent cell; which cells have a field)."""
    place, active, r = _places(ms, rates)
    gx, gy = np.meshgrid(ms.x, ms.y)
    length = way_round_length(np.stack([gx.ravel(), gy.ravel()], axis=1), world)
    if not active.any():
        return np.zeros(len(r)), active
    mean = (r @ length) / np.where(active, r.sum(axis=1), 1.0)
    return np.where(active, way_round_length(place, world)[active].max() - mean, 0.0), active


def field_order_agreement(ms, rates, weights, world):
    """The field-order test's agreement of `weights` with the two orders: (their rank
    correlation with the one-place way-round closeness, with the field closeness), over the
    cells with a field (_way_round_closeness, field_closeness)."""
    place_order, _, active = _way_round_closeness(ms, rates, world)
    field_order, _ = field_closeness(ms, rates, world)
    w = np.asarray(weights, float)[active]
    return _rank_correlation(w, place_order[active]), _rank_correlation(w, field_order[active])


def reordered_network(ms, rates, net, world, order):
    """The order-and-values and field-order tests' network of one scale: `net`'s adjacency, and
    over the cells with a field one map's values given to the cells in another's order, the
    largest value to the first cell. `order` "ideal": the stored weights' values in the order
    of the cells' way-round closeness (_way_round_closeness), the cells without a field keeping
    their stored weights; "stored": the ideal map's values (ideal_network's) in the order of the
    stored weights, the cells without a field at 0 as there; "field": the ideal map's values in
    the order of the cells' field closeness (field_closeness), the same 0s. Ties keep the
    cells' index order."""
    from types import SimpleNamespace
    ideal = ideal_network(ms, rates, net, world)
    _, _, active = _way_round_closeness(ms, rates, world)
    stored = np.asarray(net.reward, float)
    if order == "field":
        source, ranker = ideal.reward, field_closeness(ms, rates, world)[0]
    else:
        source, ranker = {"ideal": (stored, ideal.reward), "stored": (ideal.reward, stored)}[order]
    reward = source.copy()
    cells = np.flatnonzero(active)
    reward[cells[np.argsort(-ranker[cells], kind="stable")]] = np.sort(source[cells])[::-1]
    return SimpleNamespace(adjacency_a=net.adjacency_a, adjacency_b=net.adjacency_b, reward=reward)


def side_ordered_network(ms, rates, net, world, start_order, goal_order):
    """The two-sides order test's network of one scale: `net`'s adjacency, and the ideal map's
    values (ideal_network's) kept on each side of the wall's line, a cell's side its place's
    (on_start_side): within the start's side given to its cells with a field in `start_order`,
    within the other side in `goal_order`, each "ideal" (the way-round order, the ideal map's
    own) or "stored" (the order of the stored weights), the largest value to the first cell.
    The cells without a field weigh 0, as in the ideal map; ties keep the cells' index order."""
    from types import SimpleNamespace
    ideal = ideal_network(ms, rates, net, world)
    _, place, active = _way_round_closeness(ms, rates, world)
    start = on_start_side(place, world)
    rankers = {"ideal": ideal.reward, "stored": np.asarray(net.reward, float)}
    reward = ideal.reward.copy()
    for side, order in ((start, start_order), (~start, goal_order)):
        cells = np.flatnonzero(active & side)
        reward[cells[np.argsort(-rankers[order][cells], kind="stable")]] = np.sort(ideal.reward[cells])[::-1]
    return SimpleNamespace(adjacency_a=net.adjacency_a, adjacency_b=net.adjacency_b, reward=reward)


def preplay_directions(ms, rates, net, points):
    """The direction test at one scale: at each of `points` (N x 2), from the settled rates v of
    its map cell (of `rates`, n_place x ny x nx; NaN as 0), each basis heading k's preplayed
    prediction u_k = tanh(max(0, W_k v - v)) (preplay_q's) and the centroid of the cells' places
    (_places) weighted by it. Returns (the angle between the centroid's offset from the point
    and heading k, rad, in [0, pi]; the offset's length, m), each N x HEADINGS, NaN where u_k is
    0 everywhere."""
    from .networks import BASIS_COS, BASIS_SIN
    place, _, _ = _places(ms, rates)
    rows, cols = _cell_index(ms, points)
    v = np.nan_to_num(np.asarray(rates, float), nan=0.0)[:, rows, cols]
    a, b = np.asarray(net.adjacency_a, float) @ v, np.asarray(net.adjacency_b, float) @ v
    p = np.asarray(points, float)[:, :2]
    error, reach = np.full((len(p), HEADINGS), np.nan), np.full((len(p), HEADINGS), np.nan)
    for k in range(HEADINGS):
        u = np.tanh(np.maximum(0.0, BASIS_COS[k] * a + BASIS_SIN[k] * b - v))
        total = u.sum(axis=0)
        seen = total > 0
        offset = (u.T @ place)[seen] / total[seen, None] - p[seen]
        turn = np.arctan2(offset[:, 1], offset[:, 0]) - k * np.pi / 4
        error[seen, k] = np.abs(np.angle(np.exp(1j * turn)))
        reach[seen, k] = np.hypot(*offset.T)
    return error, reach


def weight_reading(ms, rates, weights, world):
    """The readout test's reading of the reward weights themselves: the rank correlation, over
    the cells with a field whose place lies on the start's side, between `weights` and each
    cell's way-round closeness (_way_round_closeness)."""
    closeness, place, active = _way_round_closeness(ms, rates, world)
    keep = active & on_start_side(place, world)
    return _rank_correlation(np.asarray(weights, float)[keep], closeness[keep])
