"""Settings declared once: a :class:`Param` holds a setting's name, label, unit, range, step
and default, and everything else is derived from it.

A settings dataclass (a controller's gains, the plant's disturbance, the simulation's clocks)
declares each field as ``kp: float = Param(...).field()``; then

- its ``__post_init__`` is :func:`check_params` (every value through ``validate``),
- the app's panel builds a slider from the same Param (``app/inputs.py``), and
- the command line builds a flag, its type and its help from it (``cli/flags.py``).

A Param has two ranges. ``lo``/``hi`` is what the library accepts; ``ui_lo``/``ui_hi`` is the
panel's slider, which may be narrower (a slider from 0 to 1e7 N/m could not be moved by the
newton; Python callers and the command line may still go that far). The slider's range lies
inside the accepted one (checked when the Param is made).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cache
from typing import Any

from samen_viz.validate import check_number, check_vector, range_text


def _g(x: float) -> str:
    return f"{x:g}"


@dataclass(frozen=True)
class Param:
    """One setting, declared once: what it is called, its unit, its ranges, step and default."""

    name: str
    """The dataclass field and library parameter name (``"kp"``, ``"noise_std"``)."""
    label: str
    """Short label with its symbol, for the panel and the help (``"Kp"``, ``"wind +x"``)."""
    unit: str
    """SI unit (``"N/m"``); empty for a pure number."""
    lo: float
    """Smallest value the library accepts (per component for a vector)."""
    hi: float
    """Largest value the library accepts (per component for a vector)."""
    default: Any
    """The dataclass's default: a number, or three numbers for a vector."""
    doc: str
    """What it is, in a few words (the command line's help)."""
    title: str = ""
    """How messages call it (``"PID kp"``); the name when empty."""
    step: float | None = None
    """Step of the panel's slider; None for a setting the panel does not show."""
    ui_lo: float | None = None
    """Smallest value of the panel's slider (of a vector's x component); ``lo`` when None."""
    ui_hi: float | None = None
    """Largest value of the panel's slider (of a vector's x component); ``hi`` when None."""
    lo_open: bool = False
    """``lo`` itself is refused: the range is (lo, hi]."""
    integer: bool = False
    """Only integers (a seed, a count)."""
    vector: bool = False
    """Three components (x, y, z), each within [lo, hi] = [−limit, limit]."""

    def __post_init__(self) -> None:
        if not self.title:
            object.__setattr__(self, "title", self.name)
        if self.vector and self.lo != -self.hi:
            raise ValueError(f"{self.name}: a vector's range is ±limit, got {self.lo}, {self.hi}")
        if not (self.lo <= self.slider[0] <= self.slider[1] <= self.hi):
            raise ValueError(f"{self.name}: its slider must lie within its accepted range")
        self.check(self.default)  # a default that its own check refuses is a typo

    @property
    def slider(self) -> tuple[float, float]:
        """The panel's slider range (of a vector's x component)."""
        lo = self.lo if self.ui_lo is None else self.ui_lo
        hi = self.hi if self.ui_hi is None else self.ui_hi
        return (lo, hi)

    @property
    def range_text(self) -> str:
        """The accepted range in the one wording of messages: "from 0 to 1e+07 N/m"."""
        return range_text(self.lo, self.hi, self.unit, lo_open=self.lo_open)

    @property
    def help(self) -> str:
        """One line for the command line: what, unit, accepted range and default."""
        u = f" [{self.unit}]" if self.unit else ""
        if self.vector:
            lo, hi, d = _g(self.lo), _g(self.hi), _g(self.default[0])
            return f"{self.doc} along +x{u}, from {lo} to {hi} (default {d})"
        return f"{self.doc}{u}, {self.range_text} (default {_g(self.default)})"

    def check(self, value: object) -> Any:
        """``value`` if it is within the accepted range (a vector as a tuple of floats).

        Raises:
            InvalidParameterError: naming the setting, the value and the limit.
        """
        if self.vector:
            return check_vector(self.title, value, self.hi, self.unit, param=self.name)
        return check_number(
            self.title,
            value,
            self.lo,
            self.hi,
            self.unit,
            lo_open=self.lo_open,
            integer=self.integer,
            param=self.name,
        )

    def field(self) -> Any:
        """A dataclass field with this default that carries the Param in its metadata."""
        return dataclasses.field(default=self.default, metadata={"param": self})


@cache
def params_of(cls: type) -> tuple[Param, ...]:
    """The Params of a settings dataclass, in field order.

    Raises:
        ValueError: when a Param's name is not its field's (a copy-and-paste slip).
    """
    out = []
    for f in dataclasses.fields(cls):
        p = f.metadata.get("param")
        if p is None:
            continue
        if p.name != f.name:
            raise ValueError(f"{cls.__name__}.{f.name} declares a Param named {p.name!r}")
        out.append(p)
    return tuple(out)


def param(cls: type, name: str) -> Param:
    """The Param of field ``name`` of a settings dataclass.

    Raises:
        KeyError: when that field has none.
    """
    for p in params_of(cls):
        if p.name == name:
            return p
    raise KeyError(f"{cls.__name__} has no Param {name!r}")


def check_params(obj: object) -> None:
    """Check every Param field of a frozen dataclass instance (its ``__post_init__``); a
    vector is stored back as a tuple of floats.

    Raises:
        InvalidParameterError: for the first value out of its range.
    """
    for p in params_of(type(obj)):
        value = p.check(getattr(obj, p.name))
        if p.vector or p.integer:  # as stored: a tuple of floats, an int (3.0 → 3)
            object.__setattr__(obj, p.name, value)


__all__ = ["Param", "check_params", "param", "params_of"]
