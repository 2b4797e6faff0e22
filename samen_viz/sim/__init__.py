"""Closed-loop simulation: the plant (:mod:`~samen_viz.sim.plant`), the compiled step
(:mod:`~samen_viz.sim.kernel`), running it (:mod:`~samen_viz.sim.run`) and the tracking
figures of Eq. (3.1) (:mod:`~samen_viz.sim.metrics`)."""

from __future__ import annotations

from samen_viz.sim.metrics import TrackingMetrics, tracking_metrics
from samen_viz.sim.plant import PlantParams
from samen_viz.sim.run import Run, SimResult, SimSettings, simulate

__all__ = [
    "PlantParams",
    "Run",
    "SimResult",
    "SimSettings",
    "TrackingMetrics",
    "simulate",
    "tracking_metrics",
]
