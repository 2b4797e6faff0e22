"""Colours for values: a sequential map (viridis) and a diverging one centred on zero (blue to
red), and the colour bar the Atlas panel shows beside the points (the scale's ends:
:func:`samen_viz.present.limits`, which the report's figures use too)."""

from __future__ import annotations

import html

import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz.present import AtlasMetric

SEQUENTIAL = ("#440154", "#472d7b", "#3b528b", "#2c728e", "#21918c", "#28ae80", "#5ec962",
              "#addc30", "#fde725")  # fmt: skip
"""viridis at nine evenly spaced stops (perceptually uniform, readable in grey)."""

DIVERGING = ("#2166ac", "#4393c3", "#92c5de", "#d1e5f0", "#f7f7f7", "#fddbc7", "#f4a582",
             "#d6604d", "#b2182b")  # fmt: skip
"""Blue (negative) through white (zero) to red (positive), at nine stops."""

MISSING = (64, 64, 64)
"""The colour of a point without a value (not planned, or the figure is not defined): dark
grey, which neither map uses (the diverging map's middle is near white)."""


def _rgb(stops: tuple[str, ...]) -> NDArray[np.float64]:
    return np.array([[int(c[i : i + 2], 16) for i in (1, 3, 5)] for c in stops], dtype=float)


def colors_for(
    values: ArrayLike, lo: float, hi: float, diverging: bool = False
) -> NDArray[np.uint8]:
    """RGB (N, 3) for each value on [lo, hi]; :data:`MISSING` where a value is NaN."""
    v = np.asarray(values, dtype=float)
    stops = _rgb(DIVERGING if diverging else SEQUENTIAL)
    x = np.clip((v - lo) / (hi - lo), 0.0, 1.0) * (len(stops) - 1)
    x = np.where(np.isfinite(x), x, 0.0)
    i = np.minimum(np.floor(x).astype(int), len(stops) - 2)
    f = (x - i)[:, None]
    rgb = stops[i] * (1.0 - f) + stops[i + 1] * f
    rgb[~np.isfinite(v)] = MISSING
    return np.round(rgb).astype(np.uint8)


def colorbar_html(metric: AtlasMetric, lo: float, hi: float, missing: int = 0) -> str:
    """A horizontal colour bar with its two ends (values beyond are drawn at them), the unit
    and the count of grey points."""
    stops = ", ".join(DIVERGING if metric.diverging else SEQUENTIAL)
    note = (
        f"<div style='font-size:0.8em;color:#555'>dark grey: {missing} point"
        f"{'s' if missing != 1 else ''} without a value</div>"
        if missing
        else ""
    )
    return (
        "<div style='font-size:0.85em'>"
        f"<div><b>{html.escape(metric.label)}</b> [{html.escape(metric.unit)}]</div>"
        f"<div style='height:12px;border-radius:2px;background:linear-gradient(to right, "
        f"{stops})'></div>"
        "<div style='display:flex;justify-content:space-between'>"
        f"<span>≤ {lo:.3g}</span><span>≥ {hi:.3g}</span></div>{note}</div>"
    )


__all__ = ["DIVERGING", "MISSING", "SEQUENTIAL", "colorbar_html", "colors_for"]
