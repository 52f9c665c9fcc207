"""Figures of step counts and paths: the colours, the arena, bar charts, trajectories.

Every function draws from plain data (the dicts of msnav.stats, arrays of a
Results) and writes one PNG into `out_dir`, appending its name to `figures`.
"""

import math
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, FancyArrow, Patch, Polygon, Rectangle  # noqa: E402

DPI = 120
# One colour per strategy and per scale in every figure; a strategy and a scale
# of the same name share it (the single-scale strategy "small" uses scale "small").
FIXED_COLOURS = {"small": "#1f77b4", "medium": "#ff7f0e", "large": "#2ca02c",
                 "multiscale": "#d62728"}
PALETTE = ["#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#393b79", "#637939",
           "#843c39", "#7b4173", "#3182bd"]
EXPLORING_COLOUR = "#9e9e9e"
EXPLORING_LABEL = "exploring"
TIMED_OUT_HATCH = "///"
LOG_RATIO = 10.0  # groups whose means differ by this factor get a log-axis version too
MAP_KEY = "arrow: start and heading, circle: goal, outlines: walls, grey: inside an obstacle"
START_ARROW = r"$\rightarrow$"


class Colours:
    """Fixed colours for the paper's names, palette colours for the rest, in a
    deterministic order: strategies (config order) first, then scales."""

    def __init__(self, strategies, scales):
        self.map = dict(FIXED_COLOURS)
        spare = [c for c in PALETTE if c not in self.map.values()]
        for name in list(strategies) + list(scales):
            if name not in self.map:
                self.map[name] = spare.pop(0) if spare else plt.cm.tab20(len(self.map) % 20)

    def __getitem__(self, name):
        return self.map[name]


def safe(name):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", str(name))


def save(fig, out_dir, name, figures, tight=True):
    """Writes the figure; `tight` crops to its content (a second draw: slow for big figures,
    so figures laid out by hand or by constrained layout pass False)."""
    fig.savefig(out_dir / name, dpi=DPI, bbox_inches="tight" if tight else None)
    plt.close(fig)
    figures.append(name)
    return name


def _wall_corners(wall):
    cx, cy, length, thickness, yaw = wall
    u = np.array([math.cos(yaw), math.sin(yaw)]) * length / 2
    v = np.array([-math.sin(yaw), math.cos(yaw)]) * thickness / 2
    c = np.array([cx, cy])
    return np.array([c + u + v, c - u + v, c - u - v, c + u - v])


def draw_start(ax, world, overlay=False):
    """The start as a dot with an arrow along the start heading (2 m long in a 20 m arena)."""
    x, y, heading = world.start
    length = 0.1 * max(world.arena_size)
    face, edge = ("white", "black") if overlay else ("black", "white")
    ax.add_patch(FancyArrow(x, y, length * math.cos(heading), length * math.sin(heading),
                            width=0.16 * length, head_width=0.55 * length, head_length=0.45 * length,
                            length_includes_head=True, fc=face, ec=edge, lw=0.8, zorder=6))
    ax.plot([x], [y], marker="o", ms=5, color=face, mec=edge, ls="none", zorder=7)


def draw_arena(ax, world, overlay=False):
    """Boundary, obstacle walls, start and goal; `overlay` draws outlines only (on maps)."""
    sx, sy = world.arena_size
    ax.add_patch(Rectangle((-sx / 2, -sy / 2), sx, sy, fill=False, ec="black", lw=2, zorder=3))
    for wall in world.walls:
        ax.add_patch(Polygon(_wall_corners(wall), closed=True, zorder=3,
                             fc="none" if overlay else "0.3", ec="white" if overlay else "black",
                             lw=1.0))
    gx, gy, gr = world.goal
    ax.add_patch(Circle((gx, gy), gr, fc="none" if overlay else "#ffd700", ec="black" if not overlay
                        else "white", lw=1.5, zorder=4))
    draw_start(ax, world, overlay)
    margin = 0.05 * max(sx, sy)
    ax.set_xlim(-sx / 2 - margin, sx / 2 + margin)
    ax.set_ylim(-sy / 2 - margin, sy / 2 + margin)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def arena_legend_handles(world):
    walls = [Patch(fc="0.3", ec="black", label="obstacle wall")] if len(world.walls) else []
    return ([Line2D([], [], marker=START_ARROW, color="black", ls="none", ms=14,
                    label="start, arrow along its heading")] +
            [Patch(fc="#ffd700", ec="black", label=f"goal (r = {world.goal[2]:g} m)")] + walls +
            [Line2D([], [], marker="x", color="black", ls="none", ms=8, label="end of path")])


def draw_path(ax, world, traj, dominant, colours, scale_names):
    """A path from the start, each step coloured by its dominant scale (grey: exploring).
    Returns the scale indices used."""
    points = np.vstack([world.start[:2], traj[:, :2]])
    segments = np.stack([points[:-1], points[1:]], axis=1)
    seg_colours = [EXPLORING_COLOUR if d < 0 or d >= len(scale_names) else colours[scale_names[d]]
                   for d in dominant]
    ax.add_collection(LineCollection(segments, colors=seg_colours, linewidths=1.3, zorder=2))
    ax.plot(points[-1, 0], points[-1, 1], marker="x", color="black", ms=8, mew=2, zorder=6)
    return set(int(d) for d in np.unique(dominant))


def scale_legend_handles(used, colours, scale_names):
    handles = [Line2D([], [], color=colours[scale_names[d]], lw=2.5,
                      label=f"{scale_names[d]} scale dominant")
               for d in sorted(used) if 0 <= d < len(scale_names)]
    if any(d < 0 or d >= len(scale_names) for d in used):
        handles.append(Line2D([], [], color=EXPLORING_COLOUR, lw=2.5, label=EXPLORING_LABEL))
    return handles


def needs_log(groups):
    """True if the drawn group means differ by LOG_RATIO or more."""
    means = [g["mean"] for cat in groups.values() for g in cat.values()
             if g and g.get("mean") is not None and g["mean"] > 0]
    return len(means) >= 2 and max(means) / min(means) >= LOG_RATIO


def bar_chart(out_dir, name, title, categories, strategies, groups, colours, figures, xlabel,
              category_labels=True, log=False):
    """Grouped bars (category x strategy) of mean steps with SEM error bars and the
    paper's means as markers. groups[category][strategy] holds mean, sem, paper_mean,
    n and n_timed_out: a bar with timed-out trials is hatched and says how many."""
    width = 0.8 / max(1, len(strategies))
    fig, ax = plt.subplots(figsize=(max(6.0, 1.8 * len(categories) + 2.5), 4.8))
    drawn = {"paper": False, "timed_out": False}
    tops = []
    for k, strategy in enumerate(strategies):
        bars = []  # (x, mean, sem, n_timed_out, n)
        for c, category in enumerate(categories):
            g = groups[category].get(strategy)
            if not g or g["mean"] is None:
                continue
            bars.append((c - 0.4 + width * (k + 0.5), g["mean"], g["sem"] or 0.0,
                         g.get("n_timed_out", 0), g["n"], g.get("paper_mean")))
        xs = [b[0] for b in bars]
        ax.bar(xs, [b[1] for b in bars], width * 0.92, yerr=[b[2] for b in bars], capsize=3,
               color=colours[strategy], ecolor="black", error_kw={"lw": 1},
               hatch=[TIMED_OUT_HATCH if b[3] else "" for b in bars] if bars else None,
               edgecolor="black", linewidth=0.6,
               label=strategy if xs else f"{strategy} (no completed trials)")
        for x, mean, sem, n_out, n, paper_mean in bars:
            tops.append(mean + sem)
            if paper_mean is not None:
                ax.plot([x], [paper_mean], ls="none", marker="D", ms=6, mfc="white", mec="black",
                        label=None if drawn["paper"] else "paper's mean", zorder=5)
                drawn["paper"] = True
            if n_out:
                drawn["timed_out"] = True
                ax.annotate(f"{n_out}/{n} timed out", (x, mean + sem), xytext=(0, 4),
                            textcoords="offset points", rotation=90, ha="center", va="bottom",
                            fontsize=7.5, zorder=6)
    handles, labels = ax.get_legend_handles_labels()
    if drawn["timed_out"]:
        handles.append(Patch(fc="white", ec="black", hatch=TIMED_OUT_HATCH))
        labels.append("has timed-out trials:\nsteps stop at the limit,\nso mean and SEM are too low")
    ax.set_xticks(range(len(categories)))
    ax.set_xticklabels(categories if category_labels else [""] * len(categories))
    ax.set_xlabel(xlabel)
    ax.set_title(title)
    if log:
        ax.set_yscale("log")
        ax.set_ylabel("steps to goal (mean ± SEM, log scale)")
        ax.grid(axis="y", alpha=0.3, which="both")
        if tops:
            ax.set_ylim(top=max(tops) * 4)
    else:
        ax.set_ylabel("steps to goal (mean ± SEM)")
        ax.set_ylim(bottom=0, top=max(tops) * 1.45 if tops and drawn["timed_out"] else None)
        ax.grid(axis="y", alpha=0.3)
    order = sorted(range(len(labels)), key=lambda i: labels[i] == "paper's mean")
    ax.legend([handles[i] for i in order], [labels[i] for i in order], loc="upper left",
              bbox_to_anchor=(1.01, 1.0), frameon=False)
    return save(fig, out_dir, name, figures)


def _grid(n, per_row):
    cols = max(1, min(n, per_row))
    return (n + cols - 1) // cols, cols


def median_row(rows):
    """The completed (not failed) row whose step count is the median (the lower of the two
    middle ones for an even count; ties: lowest run, then index), and how many there were."""
    ok = rows[~rows.failed].sort_values(["run", "index"], kind="stable")
    if ok.empty:
        return None, 0
    median = np.sort(ok.steps.to_numpy())[(len(ok) - 1) // 2]
    return next(ok[ok.steps == median].itertuples(index=False)), len(ok)


def trajectory_figure(res, out_dir, name, title, world, panels, colours, figures, per_row=4):
    """panels: list of (panel title, trials row or None). Returns (figure name or None,
    notes); None for a file without trajectories (`trajectories: false`)."""
    if not res.has_trajectories:
        return None, [f"no trajectory figure for {world.name}: the file was run with `trajectories: false`"]
    rows, cols = _grid(len(panels), per_row)
    height = 4.4 * rows + 1.0
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, height), squeeze=False)
    used = set()
    notes = []
    for ax, (panel_title, row) in zip(axes.flat, panels):
        draw_arena(ax, world)
        if row is None:
            ax.set_title(f"{panel_title}\n(no completed trial)", fontsize=10)
            continue
        data, why = res.trajectory_arrays(row)
        if data is None:
            notes.append(f"no trajectory stored: {why}")
            ax.set_title(f"{panel_title}\n(no trajectory stored)", fontsize=10)
            continue
        used |= draw_path(ax, world, *data, colours, res.scale_names)
        outcome = ("reached goal" if row.reached_goal else
                   ("timed out" if row.timed_out else "did not reach goal"))
        ax.set_title(f"{panel_title}\n{row.steps} steps, {outcome}", fontsize=10)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    handles = scale_legend_handles(used, colours, res.scale_names) + arena_legend_handles(world)
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 5), frameon=False,
               bbox_to_anchor=(0.5, 0.0))
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0.7 / height, 1, 1 - 0.35 / height))
    return save(fig, out_dir, name, figures), notes
