"""What an atlas can be coloured by, and its colour scale: the maps, their ends and ticks, one
choice for the app's Atlas tab and the report's atlas maps (no pyarrow, no plotting library
here).

A column is drawn on a **sequential** map unless its values lie on both sides of a zero that
means something (a saving that can be a loss, a margin whose sign says whether the robot can
hang): only then on a **diverging** map, white at zero. A one-signed column — the paper
atlas's capacity margins, all positive — uses its whole bar instead of the half of a
symmetric one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from samen_viz.present.styles import CONTROLLER_LABELS
from samen_viz.sim.metrics import METRIC

FloatArray = NDArray[np.float64]

SEQUENTIAL = ("#440154", "#472d7b", "#3b528b", "#2c728e", "#21918c", "#28ae80", "#5ec962",
              "#addc30", "#fde725")  # fmt: skip
"""viridis at nine evenly spaced stops (perceptually uniform, readable in grey; neither grey
nor magenta, the cables' tension scale)."""

DIVERGING = ("#8c510a", "#bf812d", "#dfc27d", "#f6e8c3", "#f5f5f5", "#c7eae5", "#80cdc1",
             "#35978f", "#01665e")  # fmt: skip
"""ColorBrewer's BrBG at nine stops: brown (negative) through white (zero) to teal
(positive). Not blue–red: its ends are the paths' own blue and vermillion."""


@dataclass(frozen=True)
class AtlasMetric:
    """A column of the atlas as the app colours points by it and the report maps it."""

    key: str
    """Its name in menus and files."""
    label: str
    """Its name for people, with the unit shown."""
    column: str
    """The atlas column (:data:`~samen_viz.atlas.point.COLUMNS`)."""
    scale: float
    """Shown value = column × scale (e.g. 100 for a fraction in %)."""
    unit: str
    """The shown value's unit."""
    signed: bool = False
    """Its zero means something (a saving that can be a loss, a margin whose sign says whether
    the robot can hang): values on both sides of it get a diverging map centred on it."""


ATLAS_METRICS: dict[str, AtlasMetric] = {
    m.key: m
    for m in (
        AtlasMetric(
            "saved_vs_linear",
            "time saved vs the straight line",
            "saved_vs_linear_rel",
            100.0,
            "%",
            signed=True,
        ),
        AtlasMetric(
            "saved_vs_brachistochrone",
            "time saved vs the brachistochrone",
            "saved_vs_brachistochrone_rel",
            100.0,
            "%",
            signed=True,
        ),
        AtlasMetric(
            "theorem2_distance",
            "optimal ↔ brachistochrone, largest distance",
            "theorem2_distance_m",
            1e3,
            "mm",
        ),
        AtlasMetric("optimal_time", "optimal time t_f", "optimal_time_s", 1.0, "s"),
        AtlasMetric(
            "margin", "capacity margin at the goal", "goal_margin_N", 1.0, "N", signed=True
        ),
        *(
            AtlasMetric(
                f"{c}_mae",
                f"{CONTROLLER_LABELS[c]} {METRIC['mae'].label} on the optimal path",
                f"optimal_{c}_{METRIC['mae'].key}",
                METRIC["mae"].scale,
                METRIC["mae"].shown_unit,
            )
            for c in ("pid", "smc")
        ),
        AtlasMetric("solver_ms", "optimal planner's solve time", "solver_ms", 1.0, "ms"),
    )
}
"""What an atlas can be coloured by, in menu order."""


LIMIT_PERCENTILES = (2.0, 98.0)
"""The colour scale spans these percentiles of the values (a few extreme points would
otherwise wash the rest out); values beyond are drawn at the scale's ends."""


@dataclass(frozen=True)
class ColorScale:
    """Where a value falls on a column's colour bar: its ends, its map and its ticks.

    A diverging scale has zero in the middle of its bar and each side linear from zero to its
    own end (matplotlib's ``TwoSlopeNorm``): a column that is mostly gains and a few losses
    still shows its losses in full colour, and the ticks say how far each side reaches.
    """

    lo: float
    """The value at the bar's left end (values below are drawn there)."""
    hi: float
    """The value at the bar's right end."""
    diverging: bool
    """On :data:`DIVERGING`, zero in the middle (lo < 0 < hi); else on :data:`SEQUENTIAL`."""
    below: bool = False
    """Some values lie below ``lo`` (the bar's left label says "≤")."""
    above: bool = False
    """Some values lie above ``hi``."""

    @property
    def stops(self) -> tuple[str, ...]:
        """The map's colours, from the left end to the right."""
        return DIVERGING if self.diverging else SEQUENTIAL

    def position(self, values: ArrayLike) -> FloatArray:
        """Where each value falls along the bar, 0 (left) to 1 (right), clipped; NaN stays NaN."""
        v = np.asarray(values, dtype=float)
        with np.errstate(invalid="ignore", divide="ignore"):
            if self.diverging:
                x = np.where(v < 0.0, 0.5 - 0.5 * v / self.lo, 0.5 + 0.5 * v / self.hi)
            else:
                x = (v - self.lo) / (self.hi - self.lo)
        return np.clip(x, 0.0, 1.0)

    @property
    def ticks(self) -> tuple[float, ...]:
        """The values the bar labels, left to right: its ends, its middle and zero (when zero
        is on the bar). A diverging bar's middle is zero; it also gets each side's middle."""
        if self.diverging:
            return (self.lo, 0.5 * self.lo, 0.0, 0.5 * self.hi, self.hi)
        ticks = {self.lo, 0.5 * (self.lo + self.hi), self.hi}
        if self.lo < 0.0 < self.hi:
            ticks.add(0.0)
        return tuple(sorted(ticks))

    def text(self, value: float) -> str:
        """A tick as people read it, to the digits the bar's span needs ("-10.0", "0",
        "1588")."""
        if value == 0.0:
            return "0"
        span = max(self.hi - self.lo, 1e-12)
        decimals = max(0, 2 - math.floor(math.log10(span)))
        return f"{value:.{decimals}f}"


def color_scale(values: Any, metric: AtlasMetric) -> ColorScale:
    """A column's colour scale: the :data:`LIMIT_PERCENTILES` of its finite values, diverging
    only when the metric is ``signed`` and its values lie on both sides of zero (an end whose
    percentile is on the wrong side of zero is that side's most extreme value instead, so a
    single loss among gains still reads as a loss)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return ColorScale(0.0, 1.0, False)
    lo, hi = (float(x) for x in np.percentile(v, LIMIT_PERCENTILES))
    vmin, vmax = float(v.min()), float(v.max())
    if metric.signed and vmin < 0.0 < vmax:
        lo = vmin if lo >= 0.0 else lo
        hi = vmax if hi <= 0.0 else hi
        return ColorScale(lo, hi, True, below=vmin < lo, above=vmax > hi)
    if hi <= lo:
        return ColorScale(lo - 0.5, hi + 0.5, False)
    return ColorScale(lo, hi, False, below=vmin < lo, above=vmax > hi)


__all__ = [
    "ATLAS_METRICS",
    "DIVERGING",
    "LIMIT_PERCENTILES",
    "SEQUENTIAL",
    "AtlasMetric",
    "ColorScale",
    "color_scale",
]
