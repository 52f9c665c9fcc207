"""Figures of learning over episodes (policy learning): the paper's mean +/- SEM
convergence curve, small multiples of medians with interquartile bands, and the
change between successive episodes."""

import numpy as np
from matplotlib.patches import Patch
from matplotlib.ticker import LogFormatter, MaxNLocator

from .figures import plt, save


def _phases(ax, max_ep, labels=True):
    phases = [(-0.5, 0.5, "naive: episode 0", "#e6e6e6"),
              (0.5, 5.5, f"learning: episodes 1..{min(5, max_ep)}", "#dde7f2"),
              (5.5, max_ep + 0.5, f"trained: episodes 6..{max_ep}", "#eaf3e1")]
    handles = []
    for lo, hi, label, colour in phases:
        hi = min(hi, max_ep + 0.5)
        if hi > lo:
            ax.axvspan(lo, hi, color=colour, zorder=0)
            handles.append(Patch(fc=colour, label=label))
    return handles


def _log_axis(ax, max_ep):
    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(LogFormatter(labelOnlyBase=False))
    ax.yaxis.set_minor_formatter(LogFormatter(labelOnlyBase=False, minor_thresholds=(1.2, 0.6)))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True, steps=[1, 2, 5, 10]))
    ax.set_xlim(-0.5, max_ep + 0.5)
    ax.grid(alpha=0.3, which="major", axis="y")


def convergence_figure(out_dir, name, world, pl, strategies, colours, figures):
    """The paper's figure: mean over runs per episode with SEM shading, all strategies."""
    first, last = pl["window"]["first"], pl["window"]["last"]
    fig, ax = plt.subplots(figsize=(10, 5.2))
    max_ep = max(max(pl["per_episode"][s]["episode"]) for s in strategies)
    phase_handles = _phases(ax, max_ep)
    for s in strategies:
        ep = pl["per_episode"][s]
        x = np.array(ep["episode"])
        m = np.array(ep["mean"])
        sem = np.array([v if v is not None else np.nan for v in ep["sem"]])
        ax.plot(x, m, color=colours[s], lw=1.6, marker="o", ms=3, label=s)
        ok = np.isfinite(sem)
        low = np.maximum(m - sem, 0.5 * m)  # the log axis cannot show <= 0
        ax.fill_between(x[ok], low[ok], (m + sem)[ok], color=colours[s], alpha=0.2, lw=0)
        wmean = pl["groups"][s]["mean"]
        if wmean is not None:
            ax.hlines(wmean, first - 0.5, last + 0.5, colors=colours[s], linestyles=":", lw=2)
    ax.plot([], [], color="0.3", ls=":", lw=2, label=f"mean over episodes {first}..{last}")
    handles = ax.get_legend_handles_labels()[0] + phase_handles
    _log_axis(ax, max_ep)
    ax.set_xlabel("episode")
    ax.set_ylabel("steps to goal (mean over runs ± SEM, log scale)")
    ax.set_title(f"{world}: step-count convergence (mean across runs, SEM shading)")
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    return save(fig, out_dir, name, figures)


def convergence_panels_figure(out_dir, name, world, pl, runs, strategies, colours, figures):
    """One panel per strategy (shared log axis): each run's steps as a thin line (x: a
    timed-out episode), the median over runs and its interquartile band.
    runs: {strategy: {run: (episodes, steps, timed_out)}}."""
    first, last = pl["window"]["first"], pl["window"]["last"]
    max_ep = max(max(pl["per_episode"][s]["episode"]) for s in strategies)
    cols = 2 if len(strategies) > 1 else 1
    rows = (len(strategies) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6.2 * cols, 3.3 * rows + 0.9), sharex=True,
                             sharey=True, squeeze=False)
    phase_handles = []
    for ax, s in zip(axes.flat, strategies):
        phase_handles = _phases(ax, max_ep)
        ep = pl["per_episode"][s]
        x = np.array(ep["episode"])
        for episodes, steps, timed_out in runs.get(s, {}).values():
            ax.plot(episodes, steps, color=colours[s], lw=0.6, alpha=0.35, zorder=2)
            ax.plot(episodes[timed_out], steps[timed_out], ls="none", marker="x", ms=4,
                    mew=0.8, color="0.25", zorder=3)
        ax.fill_between(x, ep["q1"], ep["q3"], color=colours[s], alpha=0.3, lw=0, zorder=3)
        ax.plot(x, ep["median"], color=colours[s], lw=2, zorder=4)
        g = pl["groups"][s]
        median = g["median"]
        if median is not None:
            ax.hlines(median, first - 0.5, last + 0.5, colors="black", linestyles=":", lw=1.3,
                      zorder=5)
        ax.set_title(f"{s}: {len(runs.get(s, {}))} runs; median over episodes {first}..{last} "
                     f"{median:.0f}" if median is not None else s, fontsize=10, loc="left",
                     color=colours[s])
        _log_axis(ax, max_ep)
    for ax in list(axes.flat)[len(strategies):]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("episode")
    for ax in axes[:, 0]:
        ax.set_ylabel("steps to goal (log)")
    key = [plt.Line2D([], [], color="0.2", lw=2, label="median over runs"),
           Patch(fc="0.2", alpha=0.3, label="interquartile range over runs"),
           plt.Line2D([], [], color="0.2", lw=0.6, alpha=0.5, label="one run"),
           plt.Line2D([], [], color="0.25", ls="none", marker="x", ms=4, mew=0.8,
                      label="timed out (steps at the limit)"),
           plt.Line2D([], [], color="black", ls=":", lw=1.3,
                      label=f"median over episodes {first}..{last}, all runs")]
    height = 3.3 * rows + 0.9
    fig.legend(handles=key + phase_handles, loc="lower center", ncol=4, frameon=False,
               fontsize=9)
    fig.suptitle(f"{world}: step-count convergence per strategy (medians, shared log axis)")
    fig.tight_layout(rect=(0, 0.75 / height, 1, 1))
    return save(fig, out_dir, name, figures)


def delta_figure(out_dir, name, world, pl, strategies, colours, figures):
    first, last = pl["window"]["first"], pl["window"]["last"]
    fig, axes = plt.subplots(len(strategies), 1, sharex=True, sharey=True, squeeze=False,
                             figsize=(10, 1.9 * len(strategies) + 1.2))
    for ax, s in zip(axes[:, 0], strategies):
        ep = pl["per_episode"][s]
        x = np.array(ep["episode"][1:])
        d = np.array(ep["delta"][1:], dtype=float)
        ax.axhline(0, color="black", ls=":", lw=1)
        ax.bar(x, d, color=colours[s], width=0.8)
        ax.set_ylabel("Δ steps")
        inside = d[(x > first) & (x <= last)]
        spread = (f" (SD of Δ over episodes {first + 1}..{last}: {np.std(inside, ddof=1):.0f} steps)"
                  if inside.size >= 2 else "")
        ax.set_title(f"{s}{spread}", fontsize=10, loc="left", color=colours[s])
        ax.grid(alpha=0.3, axis="y")
    axes[-1, 0].xaxis.set_major_locator(MaxNLocator(integer=True, steps=[1, 2, 5, 10]))
    axes[-1, 0].set_xlabel("episode (Δ = mean steps of this episode − previous episode)")
    fig.suptitle(f"{world}: change in mean step count between successive episodes "
                 "(below 0: improvement; shared y axis)")
    fig.tight_layout()
    return save(fig, out_dir, name, figures)
