"""Figures of the stored maps: place fields beside a reward map, and reward maps over
the stored episodes of a policy-learning run."""

import warnings

import numpy as np

from .figures import MAP_KEY, draw_arena, plt, save
from .maps import _ordered

N_PLACE_FIELDS = 6


def _masked(a):
    return np.ma.masked_invalid(np.asarray(a, dtype=float))


def _extent(x, y):
    dx = (x[-1] - x[0]) / (len(x) - 1) if len(x) > 1 else 1.0
    dy = (y[-1] - y[0]) / (len(y) - 1) if len(y) > 1 else 1.0
    return [x[0] - dx / 2, x[-1] + dx / 2, y[0] - dy / 2, y[-1] + dy / 2]


def _cmap():
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("0.75")
    return cmap


def limits(arrays):
    """(vmin, vmax) over the finite values of `arrays`: vmin at most 0, vmax > vmin."""
    finite = [np.nanmax(a) for a in arrays if np.isfinite(a).any()]
    lows = [np.nanmin(a) for a in arrays if np.isfinite(a).any()]
    vmin = min(0.0, min(lows)) if lows else 0.0
    vmax = max(finite) if finite else 1.0
    return vmin, (vmax if vmax > vmin else vmin + 1.0)


def imshow_map(ax, world, ms, data, vmin, vmax):
    im = ax.imshow(_masked(data), origin="lower", extent=_extent(ms.x, ms.y), cmap=_cmap(),
                   vmin=vmin, vmax=vmax, interpolation="nearest")
    draw_arena(ax, world, overlay=True)
    return im


def top_cells(ms, scale, count):
    """Indices of the `count` cells of a map set's scale with the highest peak rate
    (ties: lower index), reading the cells in blocks."""
    n = ms.n_cells(scale)
    shape = (n, ms.y.size, ms.x.size)
    peaks = np.empty(n)
    block = max(1, 2_000_000 // max(1, int(np.prod(shape[1:]))))
    for start in range(0, n, block):
        chunk = ms.place_rates(scale, slice(start, start + block))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            flat = chunk.reshape(chunk.shape[0], -1)
            peak = np.nanmax(np.where(np.isfinite(flat), flat, -np.inf), axis=1)
        peaks[start:start + block] = peak
    order = np.argsort(-peaks, kind="stable")[:count]
    return [int(i) for i in order], [float(peaks[i]) for i in order]


def place_field_figure(out_dir, name, title, world, ms, scale, figures):
    _, sigma, _ = ms.scales[scale]
    reward = ms.reward(scale)
    cells, peaks = top_cells(ms, scale, N_PLACE_FIELDS)
    fields = [ms.place_rates(scale, i) for i in cells]
    n_cells = ms.n_cells(scale)
    fig = plt.figure(figsize=(16, 6.8))
    # columns: reward map, its colorbar, gap, three place fields, their colorbar
    gs = fig.add_gridspec(2, 7, width_ratios=[2.1, 0.08, 0.32, 1, 1, 1, 0.06],
                          wspace=0.12, hspace=0.38, left=0.045, right=0.955, top=0.86,
                          bottom=0.08)
    ax_r = fig.add_subplot(gs[:, 0])
    vmin, vmax = limits([reward])
    im = imshow_map(ax_r, world, ms, reward, vmin, vmax)
    fig.colorbar(im, cax=fig.add_subplot(gs[:, 1]), label="reward-cell rate (a.u.)")
    ax_r.set_title(f"reward map, scale {scale}")
    vmin, vmax = limits(fields)
    im = None
    for k, (cell, peak, field) in enumerate(zip(cells, peaks, fields)):
        ax = fig.add_subplot(gs[k // 3, 3 + k % 3])
        im = imshow_map(ax, world, ms, field, vmin, vmax)
        ax.set_title(f"place cell {cell} (peak {peak:.3g})", fontsize=9)
        ax.tick_params(labelsize=8)
        ax.xaxis.label.set_size(8)
        if k % 3:
            ax.set_ylabel("")
            ax.tick_params(labelleft=False)
        else:
            ax.yaxis.label.set_size(8)
    if im is not None:
        fig.colorbar(im, cax=fig.add_subplot(gs[:, 6]), label="place-cell rate (a.u.)")
    sigma_txt = f", sigma_r = {sigma:g} m" if sigma is not None else ""
    fig.suptitle(f"{title}: scale {scale}{sigma_txt}, {n_cells} place cells\n"
                 f"reward map and the {len(cells)} cells with the highest peak rate ({MAP_KEY})")
    save(fig, out_dir, name, figures, tight=False)
    return {"figure": name, "map_set": ms.where, "scale": scale, "cells": cells, "peaks": peaks}


def reward_progress_figure(out_dir, name, title, world, sets, scale_names, figures):
    """sets: {episode: MapSet} of one (strategy, run): rows = scales, columns = episodes.
    Each panel has its own colour scale (0 to its maximum), printed in its title: the
    rates grow by orders of magnitude over the episodes."""
    episodes = sorted(sets)
    scales = _ordered(scale_names, list(dict.fromkeys(s for e in episodes for s in sets[e].scales)))
    fig, axes = plt.subplots(len(scales), len(episodes), squeeze=False, layout="constrained",
                             figsize=(4.4 * len(episodes) + 0.6, 3.9 * len(scales) + 0.6))
    ranges = {}
    for r, scale in enumerate(scales):
        for c, e in enumerate(episodes):
            ax = axes[r, c]
            if scale not in sets[e].scales:
                ax.axis("off")
                continue
            data = sets[e].reward(scale)
            vmin, vmax = limits([data])
            im = imshow_map(ax, world, sets[e], data, vmin, vmax)
            ranges[(scale, e)] = (float(vmin), float(vmax))
            ax.set_title(f"scale {scale}, after episode {e}\nrate 0..{vmax:.3g}", fontsize=10)
            if c:
                ax.set_ylabel("")
            fig.colorbar(im, ax=ax, fraction=0.046, pad=0.02,
                         label=f"{scale} reward-cell rate (a.u.)" if c == len(episodes) - 1 else None)
    fig.suptitle(f"{title}\n(colour scale per panel: 0 to that panel's maximum; {MAP_KEY})")
    save(fig, out_dir, name, figures)
    return ranges
