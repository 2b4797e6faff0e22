"""Range checks of settings, one wording everywhere: the error names the value and the limit.

Every range check of the package goes through :func:`check_number` (and :func:`check_vector`
for three components): the settings dataclasses (through :mod:`samen_viz.params`), the app's
fields, the command line's own values. The wording: "kp must be from 0 to 1e+07 N/m, got
-1 N/m"; "phi must be above 0 and at most 100 m/s, got 0 m/s"; "seed must be an integer, got
2.5"; "eps must be a finite number, got nan".
"""

from __future__ import annotations

import math
import numbers

from samen_viz.errors import InvalidParameterError


def _fmt(x: float) -> str:
    # an integer limit exactly (a seed's 2**63 - 1), anything else to six digits
    return str(x) if isinstance(x, numbers.Integral) else f"{x:g}"


def shown(value: object, limit: int = 40) -> str:
    """A value for a message: its repr, cut to ``limit`` characters (a browser may send
    megabytes)."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[: limit - 12]}… ({len(text)} characters)"


def range_text(lo: float, hi: float, unit: str = "", *, lo_open: bool = False) -> str:
    """A range in the one wording of messages: "from 0 to 10 m", "above 0 and at most 100 m/s";
    with no upper limit (``hi`` = inf) "at least 10", "above 0 s"."""
    u = f" {unit}" if unit else ""
    if math.isinf(hi):
        return f"{'above' if lo_open else 'at least'} {_fmt(lo)}{u}"
    span = f"above {_fmt(lo)} and at most" if lo_open else f"from {_fmt(lo)} to"
    return f"{span} {_fmt(hi)}{u}"


def check_number(
    name: str,
    value: object,
    lo: float,
    hi: float,
    unit: str = "",
    *,
    lo_open: bool = False,
    integer: bool = False,
    param: str | None = None,
) -> float:
    """``value`` as a number within [lo, hi] (or (lo, hi] with ``lo_open``), else a typed error.

    With ``integer``, a whole number is required: an int, or a float with no fraction (a
    browser's number field sends 300.0), returned as an int. ``param`` names the library
    parameter on the error (``InvalidParameterError.param``; the command line maps it to its
    flag); the message names ``name``.

    Raises:
        InvalidParameterError: for a bool, a non-number, NaN or infinity, a non-integer where an
            integer is required, or a value out of range — naming the value and the range.
    """
    u = f" {unit}" if unit else ""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        what = "an integer" if integer else "a number"
        raise InvalidParameterError(f"{name} must be {what}, got {shown(value)}", param=param)
    if not math.isfinite(float(value)):
        raise InvalidParameterError(
            f"{name} must be a finite number, got {shown(value)}", param=param
        )
    if integer and not isinstance(value, numbers.Integral):
        if not float(value).is_integer():
            raise InvalidParameterError(
                f"{name} must be an integer, got {_fmt(float(value))}{u}", param=param
            )
        value = int(value)
    below = value <= lo if lo_open else value < lo
    if below or value > hi:
        raise InvalidParameterError(
            f"{name} must be {range_text(lo, hi, unit, lo_open=lo_open)}, "
            f"got {_fmt(float(value))}{u}",
            param=param,
        )
    return value  # type: ignore[return-value]


def check_vector(
    name: str, value: object, limit: float, unit: str, *, param: str | None = None
) -> tuple[float, float, float]:
    """Three finite numbers, each within ±limit, as a tuple of floats (``param`` as in
    :func:`check_number`)."""
    try:
        parts = tuple(value)  # type: ignore[arg-type]
    except TypeError:
        raise InvalidParameterError(
            f"{name} must be three numbers in {unit}, got {shown(value)}", param=param
        ) from None
    if len(parts) != 3:
        raise InvalidParameterError(
            f"{name} must be three numbers in {unit}, got {shown(value)}", param=param
        )
    for axis, x in zip("xyz", parts, strict=True):
        check_number(f"{name} {axis}", x, -limit, limit, unit, param=param)
    return tuple(float(x) for x in parts)  # type: ignore[return-value]


__all__ = ["check_number", "check_vector", "range_text", "shown"]
