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


def test_an_integer_may_come_as_a_whole_float() -> None:
    """300.0 (a browser's number field) is the integer 300; 300.5 is refused, and so is a
    whole float out of range."""
    got = check_number("width", 300.0, 64, 4096, "px", integer=True)
    assert got == 300 and isinstance(got, int)
    with pytest.raises(InvalidParameterError, match=r"width must be an integer, got 300\.5 px"):
        check_number("width", 300.5, 64, 4096, "px", integer=True)
    with pytest.raises(InvalidParameterError, match="width must be from 64 to 4096 px, got 5000"):
        check_number("width", 5000.0, 64, 4096, "px", integer=True)


def test_no_upper_limit_reads_at_least_or_above() -> None:
    """An open-ended range is worded "at least" (or "above" when its end is open)."""
    with pytest.raises(InvalidParameterError, match="n must be at least 10, got 3"):
        check_number("n", 3, 10, math.inf, integer=True)
    with pytest.raises(InvalidParameterError, match="dt must be above 0 s, got 0 s"):
        check_number("dt", 0.0, 0.0, math.inf, "s", lo_open=True)
    assert check_number("n", 10**9, 10, math.inf, integer=True) == 10**9


def test_the_error_names_the_parameter_for_the_caller() -> None:
    """``param`` rides on the error (the command line maps it to its flag), not in the text."""
    with pytest.raises(InvalidParameterError) as info:
        check_number("PID kp", -1.0, 0, 10, "N/m", param="kp")
    assert info.value.param == "kp" and str(info.value).startswith("PID kp must be")
    with pytest.raises(InvalidParameterError) as info:
        check_vector("wind", (0, 0, 9), 5.0, "N", param="wind")
    assert info.value.param == "wind"
