"""Tracking-error figures, Eq. (3.1), as one named result, and the one list of them.

:data:`METRICS` declares every figure once — its field, its JSON and column key with the
unit, its label, and how people read it (mm, %, digits) — and everything that names a figure
derives from it: :meth:`TrackingMetrics.to_dict`, Table 2 (``present``), the atlas's columns
and summary (``atlas/``), the app's table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from samen_viz.errors import InvalidParameterError


@dataclass(frozen=True)
class TrackingMetrics:
    """How well a run tracked its reference; e_k = ‖p_k − p_ref,k‖ at the control samples."""

    sse: float
    """Sum of squared errors, Σ e_k², Eq. (3.1) [m²]."""
    mae: float
    """Mean absolute error, Σ e_k / n, Eq. (3.1) [m]."""
    rms: float
    """Root mean square error, √(SSE / n) [m]."""
    max_error: float
    """Largest e_k [m]."""
    final_error: float
    """e at the last sample, after the settle time [m]."""
    peak_tension: float
    """Largest applied tension [N]."""
    saturated_fraction: float
    """Share of samples whose force request was out of reach [-]."""
    samples: int
    """n, the number of control samples."""

    def to_dict(self) -> dict[str, float]:
        """The figures under their keys (:data:`METRICS`), as ``samen-viz track`` prints them."""
        return {m.key: getattr(self, m.name) for m in METRICS}


@dataclass(frozen=True)
class MetricSpec:
    """One tracking figure: where it lives, what it is called, how people read it."""

    name: str
    """The :class:`TrackingMetrics` field (``"mae"``)."""
    key: str
    """JSON key and column suffix, with the SI unit (``"mae_m"``)."""
    label: str
    """Its name for people (``"MAE"``)."""
    unit: str
    """SI unit of the value (``"m"``; ``""`` for a fraction)."""
    doc: str
    """What it is, in a few words."""
    shown_unit: str
    """The unit people read it in (``"mm"``)."""
    scale: float
    """Shown value = value × scale (1e3 for mm)."""
    digits: int = 3
    """Digits shown: decimals (``style`` "f") or significant digits ("g")."""
    style: str = "f"
    """``"f"`` or ``"g"`` (a format type)."""
    short: str = ""
    """Its label in a narrow table, where it differs."""

    def header(self, narrow: bool = False) -> str:
        """A table header with the shown unit: ``"MAE [mm]"``."""
        return f"{(narrow and self.short) or self.label} [{self.shown_unit}]"


METRICS: tuple[MetricSpec, ...] = (
    MetricSpec("mae", "mae_m", "MAE", "m", "mean absolute error Σ e_k / n, Eq. (3.1)", "mm", 1e3),
    MetricSpec(
        "sse",
        "sse_m2",
        "SSE",
        "m²",
        "sum of squared errors Σ e_k², Eq. (3.1)",
        "mm²",
        1e6,
        style="g",
    ),
    MetricSpec("rms", "rms_m", "RMS", "m", "root mean square error √(SSE / n)", "mm", 1e3),
    MetricSpec("max_error", "max_error_m", "max", "m", "largest error", "mm", 1e3),
    MetricSpec(
        "final_error", "final_error_m", "final", "m", "error after the settle time", "mm", 1e3
    ),
    MetricSpec(
        "peak_tension",
        "peak_tension_N",
        "peak T",
        "N",
        "largest applied tension",
        "N",
        1.0,
        digits=1,
    ),
    MetricSpec(
        "saturated_fraction",
        "saturated_fraction",
        "saturated",
        "",
        "share of samples whose force request was out of reach",
        "%",
        100.0,
        digits=1,
        short="sat.",
    ),
)
"""Every tracking figure, in Table 2's order."""

METRIC: dict[str, MetricSpec] = {m.name: m for m in METRICS}
"""The figures by :class:`TrackingMetrics` field name."""


def tracking_metrics(
    error: ArrayLike, tensions: ArrayLike | None = None, saturated: ArrayLike | None = None
) -> TrackingMetrics:
    """SSE, MAE (Eq. (3.1)), RMS, max and final error of an error sequence.

    Args:
        error: e_k ≥ 0 at each control sample [m]. Shape (n,).
        tensions: applied tensions [N]. Shape (n, 4); peak tension 0 when absent.
        saturated: per-sample saturation flags. Shape (n,); none saturated when absent.
    """
    e = np.asarray(error, dtype=float)
    if e.ndim != 1 or e.size == 0:
        raise InvalidParameterError(f"error must be a non-empty 1-D sequence, got {e.shape}")
    if np.any(e < 0) or not np.all(np.isfinite(e)):
        raise InvalidParameterError("errors must be finite distances ≥ 0")
    sse = float(np.sum(e**2))
    n = e.size
    peak = 0.0 if tensions is None else float(np.max(tensions))
    frac = 0.0 if saturated is None else float(np.mean(np.asarray(saturated, dtype=bool)))
    return TrackingMetrics(
        sse=sse,
        mae=float(np.sum(np.abs(e)) / n),
        rms=float(np.sqrt(sse / n)),
        max_error=float(np.max(e)),
        final_error=float(e[-1]),
        peak_tension=peak,
        saturated_fraction=frac,
        samples=n,
    )


__all__ = ["METRIC", "METRICS", "MetricSpec", "TrackingMetrics", "tracking_metrics"]
