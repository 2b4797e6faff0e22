"""Tracking-error figures, Eq. (3.1), as one named result."""

from __future__ import annotations

from dataclasses import asdict, dataclass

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
        """The figures under the JSON names of ``samen-viz track``."""
        d = asdict(self)
        return {
            "mae_m": d["mae"],
            "sse_m2": d["sse"],
            "rms_m": d["rms"],
            "max_error_m": d["max_error"],
            "final_error_m": d["final_error"],
            "peak_tension_N": d["peak_tension"],
            "saturated_fraction": d["saturated_fraction"],
        }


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
