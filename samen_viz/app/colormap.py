"""Colours for an atlas column's values on its :class:`~samen_viz.atlas.colors.ColorScale`
(viridis, or brown–white–teal around a meaningful zero), and the colour bar the Atlas panel
shows beside the points, with its ticks at the ends, the middle and zero."""

from __future__ import annotations

import html

import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz.present import AtlasMetric, ColorScale

MISSING = (64, 64, 64)
"""The colour of a point without a value (not planned, or the figure is not defined): dark
grey, which neither map uses (the diverging map's middle is near white)."""


def _rgb(stops: tuple[str, ...]) -> NDArray[np.float64]:
    return np.array([[int(c[i : i + 2], 16) for i in (1, 3, 5)] for c in stops], dtype=float)


def colors_for(values: ArrayLike, scale: ColorScale) -> NDArray[np.uint8]:
    """RGB (N, 3) for each value on ``scale``; :data:`MISSING` where a value is NaN."""
    v = np.asarray(values, dtype=float)
    stops = _rgb(scale.stops)
    x = scale.position(v) * (len(stops) - 1)
    x = np.where(np.isfinite(x), x, 0.0)
    i = np.minimum(np.floor(x).astype(int), len(stops) - 2)
    f = (x - i)[:, None]
    rgb = stops[i] * (1.0 - f) + stops[i + 1] * f
    rgb[~np.isfinite(v)] = MISSING
    return np.round(rgb).astype(np.uint8)


def _tick(scale: ColorScale, value: float) -> str:
    """One tick: a mark on the bar and its label under it (the end labels inside the bar's
    width, "≤" / "≥" where values lie beyond the end)."""
    at = 100.0 * float(scale.position(value))
    text = scale.text(value)
    if value == scale.lo and scale.below:
        text = f"≤ {text}"
    if value == scale.hi and scale.above:
        text = f"≥ {text}"
    shift = "0" if at <= 0.0 else "-100%" if at >= 100.0 else "-50%"
    return (
        f"<span style='position:absolute;left:{at:.2f}%;top:0;width:1px;height:5px;"
        "background:#333'></span>"
        f"<span style='position:absolute;left:{at:.2f}%;top:5px;transform:translateX({shift});"
        f"white-space:nowrap'>{html.escape(text)}</span>"
    )


def colorbar_html(metric: AtlasMetric, scale: ColorScale, missing: int = 0) -> str:
    """A horizontal colour bar: the column and its unit, the map, ticks at its ends, its
    middle and zero (:attr:`ColorScale.ticks`), and the count of grey points."""
    note = (
        f"<div style='font-size:0.8em;color:#555'>dark grey: {missing} point"
        f"{'s' if missing != 1 else ''} without a value</div>"
        if missing
        else ""
    )
    ticks = "".join(_tick(scale, v) for v in scale.ticks)
    return (
        "<div style='font-size:0.85em;padding:0 0.4em'>"
        f"<div><b>{html.escape(metric.label)}</b> [{html.escape(metric.unit)}]</div>"
        f"<div style='height:12px;border-radius:2px;background:linear-gradient(to right, "
        f"{', '.join(scale.stops)})'></div>"
        f"<div style='position:relative;height:1.6em'>{ticks}</div>{note}</div>"
    )


__all__ = ["MISSING", "colorbar_html", "colors_for"]
