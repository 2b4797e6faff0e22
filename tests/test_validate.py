"""Range checks: one wording, every bad kind of value named."""

from __future__ import annotations

import math

import numpy as np
import pytest

from samen_viz.errors import InvalidParameterError
from samen_viz.validate import check_number, check_vector


@pytest.mark.parametrize(
    ("value", "kwargs", "match"),
    [
        (-1.0, {}, "x must be from 0 to 10 m, got -1 m"),
        (11, {}, "x must be from 0 to 10 m, got 11 m"),
        (0.0, {"lo_open": True}, "x must be above 0 and at most 10 m, got 0 m"),
        (math.nan, {}, "x must be a finite number, got nan"),
        (math.inf, {}, "x must be a finite number, got inf"),
        (True, {}, "x must be a number, got True"),
        ("5", {}, "x must be a number, got '5'"),
        (2.5, {"integer": True}, "x must be an integer, got 2.5"),
    ],
)
def test_bad_values_are_named_with_their_limit(value, kwargs, match) -> None:
    """Out of range, non-finite, not a number, not an integer: a typed error naming both."""
    with pytest.raises(InvalidParameterError, match=match):
        check_number("x", value, 0, 10, "m", **kwargs)


def test_good_values_pass_through() -> None:
    """Ends included (unless open), NumPy numbers accepted."""
    assert check_number("x", 0.0, 0, 10) == 0.0 and check_number("x", 10, 0, 10) == 10
    assert check_number("n", np.int64(7), 0, 10, integer=True) == 7
    assert check_vector("wind", np.array([1, 2, 3]), 5.0, "N") == (1.0, 2.0, 3.0)
    with pytest.raises(InvalidParameterError, match="wind z must be from -5 to 5 N, got 6 N"):
        check_vector("wind", (1, 2, 6), 5.0, "N")
    with pytest.raises(InvalidParameterError, match="wind must be three numbers in N"):
        check_vector("wind", 3.0, 5.0, "N")
