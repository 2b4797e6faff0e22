"""A grid atlas's columns on slices, for a report (``samen-viz report --atlas``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from samen_viz.files import replace_with
from samen_viz.present import ATLAS_METRICS, color_scale
from samen_viz.report.output import ReportError, pyplot

MAX_SLICES = 6
"""Most horizontal slices drawn for one column (evenly chosen heights beyond that)."""


def atlas_figures(
    atlas: Any, folder: Path, metrics: tuple[str, ...] = tuple(ATLAS_METRICS)
) -> list[Path]:
    """Columns of a grid atlas on slices, one PNG each (``atlas_<metric>.png``): above,
    horizontal slices (one panel a height, the top first, ★ the start); below, the vertical
    slices through the middle of the frame along x and along y. Dark grey: no value there.

    Raises:
        ReportError: for an atlas of pairs (it has no slices), or without matplotlib.
    """
    plt = pyplot()
    from matplotlib import colors

    inputs = atlas.record["inputs"]
    grid = inputs["grid"]
    if grid is None:
        raise ReportError(
            f"the atlas in {str(atlas.folder)!r} is of pairs, not a grid: it has no slices"
        )
    nx, ny, nz = grid
    robot = inputs["case"]["scenario"]["robot"]
    anchors = np.asarray(robot["anchors"], dtype=float)
    lo = np.array([anchors[:, 0].min(), anchors[:, 1].min(), robot["floor_z"]])
    hi = np.array([anchors[:, 0].max(), anchors[:, 1].max(), anchors[:, 2].min()])
    edges = [np.linspace(lo[d], hi[d], n + 1) for d, n in enumerate(grid)]
    centre = [0.5 * (e[:-1] + e[1:]) for e in edges]
    start = np.asarray(inputs["starts_m"][0], dtype=float)
    levels = np.unique(np.linspace(nz - 1, 0, min(nz, MAX_SLICES)).round().astype(int))[::-1]
    files: list[Path] = []
    for key in metrics:
        metric = ATLAS_METRICS[key]
        v = (atlas.column(metric.column) * metric.scale).reshape(nx, ny, nz)
        scale = color_scale(v, metric)  # the app's map, ends and ticks
        cmap = colors.LinearSegmentedColormap.from_list(metric.key, scale.stops)
        cmap = cmap.with_extremes(bad="#404040")
        norm = (
            colors.TwoSlopeNorm(0.0, scale.lo, scale.hi)
            if scale.diverging
            else colors.Normalize(scale.lo, scale.hi)
        )
        style = {"cmap": cmap, "norm": norm, "shading": "flat"}
        label = f"{metric.label} [{metric.unit}]"
        fig = plt.figure(figsize=(max(9.0, 2.6 * len(levels)), 6.6), layout="constrained")
        top, bottom = fig.subfigures(2, 1, height_ratios=(1.25, 1.0))
        axes = top.subplots(1, len(levels), squeeze=False)[0]
        for n, (ax, zk) in enumerate(zip(axes, levels, strict=True)):
            mesh = ax.pcolormesh(edges[0], edges[1], np.ma.masked_invalid(v[:, :, zk].T), **style)
            ax.plot(*start[:2], marker="*", color="k", ms=9, ls="")
            ax.set_title(f"z = {centre[2][zk]:.2f} m", fontsize="medium")
            ax.set_aspect("equal")
            ax.set_xlabel("x [m]")
            if n == 0:
                ax.set_ylabel("y [m]")
        ax_x, ax_y = bottom.subplots(1, 2)
        j, i = ny // 2, nx // 2
        ax_x.pcolormesh(edges[0], edges[2], np.ma.masked_invalid(v[:, j, :].T), **style)
        ax_x.set_title(f"vertical slice y = {centre[1][j]:.2f} m", fontsize="medium")
        ax_x.set_xlabel("x [m]")
        ax_y.pcolormesh(edges[1], edges[2], np.ma.masked_invalid(v[i, :, :].T), **style)
        ax_y.set_title(f"vertical slice x = {centre[0][i]:.2f} m", fontsize="medium")
        ax_y.set_xlabel("y [m]")
        for ax in (ax_x, ax_y):
            ax.set_ylabel("z [m]")
        for sub, axs in ((top, list(axes)), (bottom, [ax_x, ax_y])):
            bar = sub.colorbar(mesh, ax=axs, shrink=0.9, ticks=scale.ticks)
            bar.ax.set_yticklabels([scale.text(t) for t in scale.ticks])
            bar.set_label(f"[{metric.unit}]")
        sc = inputs["case"]["scenario"]
        fig.suptitle(
            f"{atlas.folder.name}: {label} — ε = {sc['eps']:g}, {sc['nodes']} nodes "
            "(★ the start; dark grey: no value)"
        )
        files.append(
            replace_with(
                folder / f"atlas_{metric.key}.png",
                lambda fh, fig=fig: fig.savefig(fh, format="png", dpi=120),
            )
        )
        plt.close(fig)
    return files


__all__ = ["MAX_SLICES", "atlas_figures"]
