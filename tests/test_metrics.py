"""SSE, MAE and friends, Eq. (3.1), on sequences computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from samen_viz.errors import InvalidParameterError
from samen_viz.sim.metrics import TrackingMetrics, tracking_metrics


def test_hand_made_sequence() -> None:
    """e = (0, 0.1, 0.2, 0.3): SSE 0.14, MAE 0.15, RMS √0.035, max 0.3, final 0.3."""
    m = tracking_metrics([0.0, 0.1, 0.2, 0.3])
    assert m.sse == pytest.approx(0.14, rel=1e-15)
    assert m.mae == pytest.approx(0.15, rel=1e-15)
    assert m.rms == pytest.approx(math.sqrt(0.035), rel=1e-15)
    assert (m.max_error, m.final_error, m.samples) == (0.3, 0.3, 4)


def test_tensions_and_saturation() -> None:
    """Peak tension is the largest entry; the saturated fraction counts flags."""
    T = np.array([[1, 2, 3, 4], [5, 2000, 7, 8], [9, 10, 11, 12.0]])
    m = tracking_metrics([0.1, 0.1, 0.1], T, [False, True, False])
    assert m.peak_tension == 2000.0
    assert m.saturated_fraction == pytest.approx(1 / 3)
    assert set(m.to_dict()) == {
        "mae_m",
        "sse_m2",
        "rms_m",
        "max_error_m",
        "final_error_m",
        "peak_tension_N",
        "saturated_fraction",
    }


@pytest.mark.parametrize("bad", [[], [0.1, -0.2], [0.1, float("nan")]])
def test_bad_sequences_are_typed_errors(bad: list) -> None:
    """Empty, negative or non-finite errors are rejected."""
    with pytest.raises(InvalidParameterError):
        tracking_metrics(bad)


def test_every_figure_is_declared_once_and_keyed_by_its_unit() -> None:
    """METRICS names each TrackingMetrics figure (but the count) once; its key ends in its
    SI unit, and to_dict gives exactly those keys with the figures' values."""
    from dataclasses import fields

    from samen_viz.sim.metrics import METRICS

    names = [m.name for m in METRICS]
    assert sorted(names) == sorted(f.name for f in fields(TrackingMetrics) if f.name != "samples")
    units = {"m": "_m", "m²": "_m2", "N": "_N", "": "_fraction"}
    assert all(m.key.endswith(units[m.unit]) for m in METRICS)
    got = tracking_metrics([0.1, 0.2], np.ones((2, 4)), [True, False]).to_dict()
    assert list(got) == [m.key for m in METRICS]
    assert got["mae_m"] == pytest.approx(0.15) and got["saturated_fraction"] == 0.5


def test_the_atlas_and_table_2_derive_their_keys_from_the_list() -> None:
    """The atlas's tracking columns carry the declared keys and units; headers the shown
    unit."""
    from samen_viz.atlas.point import COLUMN_BY_NAME, TRACKED_METRICS
    from samen_viz.sim.metrics import METRIC

    for m in TRACKED_METRICS:
        col = COLUMN_BY_NAME[f"optimal_pid_{m.key}"]
        assert col.unit == m.unit and col.kind == "float"
    assert METRIC["sse"].header() == "SSE [mm²]"
    assert METRIC["saturated_fraction"].header(narrow=True) == "sat. [%]"
