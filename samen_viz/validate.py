"""Range checks of settings, one wording everywhere: the error names the value and the limit."""

from __future__ import annotations

import math
import numbers

from samen_viz.errors import InvalidParameterError


def _fmt(x: float) -> str:
    return f"{x:g}"


def check_number(
    name: str,
    value: object,
    lo: float,
    hi: float,
    unit: str = "",
    *,
    lo_open: bool = False,
    integer: bool = False,
    whole: bool = False,
) -> float:
    """``value`` as a number within [lo, hi] (or (lo, hi] with ``lo_open``), else a typed error;
    ``integer`` asks for an int, ``whole`` for a number with no fraction (1280.0 from a
    browser's number field).

    Raises:
        InvalidParameterError: for a bool, a non-number, NaN or infinity, a non-integer where an
            integer is required, or a value out of range — naming the value and the range.
    """
    u = f" {unit}" if unit else ""
    kind = numbers.Integral if integer else numbers.Real
    if isinstance(value, bool) or not isinstance(value, kind):
        what = "an integer" if integer else "a number"
        raise InvalidParameterError(f"{name} must be {what}, got {value!r}")
    if not math.isfinite(float(value)):
        raise InvalidParameterError(f"{name} must be a finite number, got {value!r}")
    if whole and float(value) != int(value):  # type: ignore[arg-type]
        of = f" of {unit}" if unit else ""
        raise InvalidParameterError(f"{name} must be a whole number{of}, got {value!r}")
    below = value <= lo if lo_open else value < lo
    if below or value > hi:
        span = f"above {_fmt(lo)} and at most" if lo_open else f"from {_fmt(lo)} to"
        raise InvalidParameterError(
            f"{name} must be {span} {_fmt(hi)}{u}, got {_fmt(float(value))}{u}"
        )
    return value  # type: ignore[return-value]


def check_vector(name: str, value: object, limit: float, unit: str) -> tuple[float, float, float]:
    """Three finite numbers, each within ±limit, as a tuple of floats."""
    try:
        parts = tuple(value)  # type: ignore[arg-type]
    except TypeError:
        raise InvalidParameterError(
            f"{name} must be three numbers in {unit}, got {value!r}"
        ) from None
    if len(parts) != 3:
        raise InvalidParameterError(f"{name} must be three numbers in {unit}, got {value!r}")
    for axis, x in zip("xyz", parts, strict=True):
        check_number(f"{name} {axis}", x, -limit, limit, unit)
    return tuple(float(x) for x in parts)  # type: ignore[return-value]


__all__ = ["check_number", "check_vector"]
