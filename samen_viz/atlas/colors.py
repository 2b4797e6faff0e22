"""What an atlas can be coloured by, and the colour scale's ends: one list for the app's
Atlas tab and the report's atlas maps (no pyarrow, no plotting library here)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from samen_viz.present.styles import CONTROLLER_LABELS
from samen_viz.sim.metrics import METRIC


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
    diverging: bool = False
    """Centred on zero (a saving that can be a loss), else sequential."""


ATLAS_METRICS: dict[str, AtlasMetric] = {
    m.key: m
    for m in (
        AtlasMetric(
            "saved_vs_linear",
            "time saved vs the straight line",
            "saved_vs_linear_rel",
            100.0,
            "%",
            diverging=True,
        ),
        AtlasMetric(
            "saved_vs_brachistochrone",
            "time saved vs the brachistochrone",
            "saved_vs_brachistochrone_rel",
            100.0,
            "%",
            diverging=True,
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
            "margin", "capacity margin at the goal", "goal_margin_N", 1.0, "N", diverging=True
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


def limits(values: Any, diverging: bool) -> tuple[float, float]:
    """The colour scale's ends: the :data:`LIMIT_PERCENTILES` of the finite values; symmetric
    about 0 when diverging."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return (-1.0, 1.0) if diverging else (0.0, 1.0)
    lo, hi = (float(x) for x in np.percentile(v, LIMIT_PERCENTILES))
    if diverging:
        m = max(abs(lo), abs(hi)) or 1.0
        return -m, m
    if hi <= lo:
        return lo - 0.5, hi + 0.5
    return lo, hi


__all__ = ["ATLAS_METRICS", "LIMIT_PERCENTILES", "AtlasMetric", "limits"]
