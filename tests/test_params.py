"""Settings declared once: a Param's range is what its dataclass accepts, nothing more or less."""

from __future__ import annotations

import math
import re

import pytest

from samen_viz.config import Scenario
from samen_viz.control import PID, SlidingMode
from samen_viz.errors import InvalidParameterError
from samen_viz.params import Param, param, params_of
from samen_viz.sim import PlantParams, SimSettings

SETTINGS = (PID, SlidingMode, PlantParams, SimSettings)
SCALARS = [(cls, p) for cls in (*SETTINGS, Scenario) for p in params_of(cls) if not p.vector]


def test_every_settings_field_but_the_name_has_a_param() -> None:
    """Each numeric field of the settings dataclasses is declared by a Param of its own name,
    whose default is the dataclass's default."""
    for cls in SETTINGS:
        names = {p.name for p in params_of(cls)}
        fields = set(cls.__dataclass_fields__) - {"name"}
        assert names == fields, cls
        made = cls()
        for p in params_of(cls):
            assert getattr(made, p.name) == p.default


@pytest.mark.parametrize(("cls", "p"), SCALARS, ids=lambda x: getattr(x, "name", str(x)))
def test_the_dataclass_accepts_exactly_the_params_range(cls: type, p: Param) -> None:
    """Both ends are accepted (but an open lower end), and the next number beyond either end
    is refused with the one wording, naming the value and the limit."""
    lo, hi = p.lo, p.hi
    if not p.lo_open:
        cls(**{p.name: lo})
    cls(**{p.name: hi})
    below = lo if p.lo_open else (lo - 1 if p.integer else math.nextafter(lo, -math.inf))
    above = hi + 1 if p.integer else math.nextafter(hi, math.inf)
    for bad in (below, above):
        with pytest.raises(
            InvalidParameterError, match=re.escape(f"{p.title} must be {p.range_text}, got ")
        ):
            cls(**{p.name: bad})


def test_a_vector_param_checks_each_component() -> None:
    """wind and gust: three numbers, each within ±limit, stored as floats."""
    wind = param(PlantParams, "wind")
    assert PlantParams(wind=(wind.hi, -wind.hi, 0)).wind == (wind.hi, -wind.hi, 0.0)
    with pytest.raises(InvalidParameterError, match="wind y must be from -1000 to 1000 N"):
        PlantParams(wind=(0.0, math.nextafter(wind.hi, math.inf), 0.0))


def test_an_integer_param_takes_a_whole_float_as_an_int() -> None:
    """seed=3.0 is stored as 3; 2.5 is refused."""
    assert PlantParams(seed=3.0).seed == 3 and isinstance(PlantParams(seed=3.0).seed, int)
    with pytest.raises(InvalidParameterError, match=r"seed must be an integer, got 2\.5"):
        PlantParams(seed=2.5)


def test_a_slider_lies_within_what_the_library_accepts() -> None:
    """A Param whose slider reaches beyond its accepted range, or whose default its own check
    refuses, is refused when declared."""
    with pytest.raises(ValueError, match="slider"):
        Param("x", "x", "m", 0.0, 1.0, 0.5, "x", ui_hi=2.0)
    with pytest.raises(InvalidParameterError, match="x must be from 0 to 1 m, got 3 m"):
        Param("x", "x", "m", 0.0, 1.0, 3.0, "x")
    for cls in SETTINGS:
        for p in params_of(cls):
            assert p.lo <= p.slider[0] <= p.slider[1] <= p.hi


def test_the_eps_field_is_the_scenarios_param() -> None:
    """The panel's ε slider is the Scenario's Param: narrower than what the planner accepts."""
    from samen_viz.app.inputs import scenario_fields

    eps = param(Scenario, "eps")
    f = scenario_fields(Scenario().robot)["eps"]
    assert (f.lo, f.hi, f.step) == (*eps.slider, eps.step) and f.hi < eps.hi


def test_help_gives_the_range_and_default() -> None:
    """The command line's help is the Param's: its unit, accepted range and default."""
    assert param(PID, "kp").help == (
        "PID proportional gain [N/m], from 0 to 1e+07 N/m (default 9600)"
    )
    assert "above 0 and at most 100 m/s" in param(SlidingMode, "phi").help
