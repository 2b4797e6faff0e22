"""Figures 5 and 6 of a report: tracking the optimal trajectory, by both controllers, with the
gust shaded."""

from __future__ import annotations

from typing import Any

from samen_viz.present import (
    CONTROLLER_COLORS,
    CONTROLLER_DASHES,
    CONTROLLER_LABELS,
    mpl_linestyle,
)
from samen_viz.study.case import Case

_CONTROLLER_LINES = {
    name: {
        "color": CONTROLLER_COLORS[name],
        "ls": mpl_linestyle(CONTROLLER_DASHES[name], 1.4),
        "lw": 1.4,
        "label": CONTROLLER_LABELS[name],
    }
    for name in ("pid", "smc")
}
"""How Figures 5 and 6 draw each controller (the app's colours, dashes and names)."""


def _mark_disturbance(ax, gust_start: float, gust_duration: float, optimal) -> None:
    """Shade the gust's window and mark where the reference motion ends."""
    ax.axvspan(gust_start, gust_start + gust_duration, color="0.85", zorder=0, label="gust")
    if optimal is not None:
        ax.axvline(optimal.time, color="0.4", ls=":", lw=1, label="reference ends (t_f)")


def tracking_figures(plt, case: Case, plan, track) -> tuple[Any, Any]:
    """Figures 5 and 6 for the optimal trajectory: each axis's deviation from the reference
    (three panels) and the 3-D error of Eq. (3.1), both controllers, the gust shaded."""
    runs = [r for r in track.results if r.path == "optimal"]
    fig5, ax5 = plt.subplots(3, 1, figsize=(6.5, 6.0), sharex=True)
    fig6, ax6 = plt.subplots(figsize=(6, 3.5))
    for r in runs:
        style = _CONTROLLER_LINES[r.controller]
        for i in range(3):
            ax5[i].plot(r.t, 1e3 * (r.p[:, i] - r.p_ref[:, i]), **style)
        ax6.plot(r.t, 1e3 * r.error, **style)
    plant = case.plant
    for ax in (*ax5, ax6):
        _mark_disturbance(ax, plant.gust_start, plant.gust_duration, plan.optimal)
    for i, axis in enumerate("xyz"):
        ax5[i].set_ylabel(f"{axis} − {axis}_ref [mm]")
        ax5[i].axhline(0.0, color="k", lw=0.6)
    ax5[-1].set_xlabel("t [s]")
    ax5[0].set_title("Figure 5 — tracking the optimal trajectory: deviation per axis")
    fig5.align_ylabels(ax5)
    _legend_below(fig5, ax5[0])
    ax6.set_xlabel("t [s]")
    ax6.set_ylabel("|p − p_ref| [mm]")
    ax6.set_title("Figure 6 — tracking error, Eq. (3.1)")
    _legend_below(fig6, ax6)
    return fig5, fig6


def _legend_below(fig, ax) -> None:
    """One legend under the axes, in a row, where it covers no curve."""
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(
        handles, labels, loc="lower center", ncol=len(labels), fontsize="small", frameon=False
    )


__all__ = ["tracking_figures"]
