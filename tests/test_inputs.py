"""The panel's fields and the form of accepted values (no viser)."""

from __future__ import annotations

import math

import pytest

from samen_viz.app.inputs import (
    TRACKING_FIELDS,
    Form,
    format_point,
    parse_point,
    scenario_fields,
    values_of,
)
from samen_viz.errors import InvalidParameterError, SamenVizError
from samen_viz.study.case import Case

FIELDS = {**scenario_fields(Case().scenario.robot), **TRACKING_FIELDS}


@pytest.mark.parametrize(
    ("text", "point"),
    [
        ("5.2, 5.8, -0.55", (5.2, 5.8, -0.55)),
        ("(5.2 5.8 -0.55)", (5.2, 5.8, -0.55)),
        (" 5.2;5.8; -5.5e-1 ", (5.2, 5.8, -0.55)),
        ("5.2, 5.8, -", None),
        ("5.2, 5.8", (5.2, 5.8)),
        ("", ()),
    ],
)
def test_points_are_read_from_their_text(text: str, point) -> None:
    """Commas, spaces, semicolons, brackets and exponents; a partial number is not a point."""
    assert parse_point(text) == point


def test_format_and_parse_round_trip_to_a_tenth_of_a_millimetre() -> None:
    """The text the server writes reads back to the same point (rounded to 0.1 mm)."""
    for p in [(5.2, 5.8, -0.55), (0.0, 12.0, -2.9999), (3.14159, 2.71828, -1.41421)]:
        back = parse_point(format_point(p))
        assert all(abs(a - b) <= 5e-5 for a, b in zip(back, p, strict=True))


@pytest.mark.parametrize(
    ("name", "value", "match"),
    [
        ("goal", "5.2, 5.8, -", "goal must be three numbers x, y, z in m"),
        ("goal", "11, 5.8, -0.5", "goal x must be from 0 to 10 m, got 11 m"),
        ("goal", "5, 6, 0", r"goal z must be from -3 to -0\.001 m, got 0 m"),
        ("goal", (5.0, 6.0, math.nan), "goal z must be a finite number"),
        ("eps", math.nan, "eps must be a finite number"),
        ("eps", 0.6, "eps must be from 0 to 0.5"),
        ("kp", 1e9, "kp must be from 0 to 30000 N/m, got 1e\\+09 N/m"),
        ("kp", "9600", "kp must be a finite number"),
        ("phi", 0.0, "phi must be from 0.001 to 0.5 m/s"),
    ],
)
def test_a_field_refuses_what_its_slider_cannot_hold(name, value, match) -> None:
    """Every field checks type, finiteness and its range, and names them."""
    with pytest.raises(InvalidParameterError, match=match):
        FIELDS[name].check(value)


def test_the_form_accepts_one_change_at_a_time_and_keeps_the_rest() -> None:
    """An accepted change enters the settings; a refused one changes nothing; a point out of
    reach or equal to the start is refused by the case, not only the field."""
    form = Form(FIELDS, Case())
    s = form.propose("eps", 0.3)
    assert s.scenario.eps == 0.3 and form.value("eps") == 0.3
    assert form.propose("eps", 0.3) is None  # no change, no request
    with pytest.raises(SamenVizError, match="out of reach"):
        form.propose("goal", "0.05, 0.05, -2.9")
    with pytest.raises(SamenVizError, match=r"at least 0\.001 m apart"):
        form.propose("goal", "5, 6, -0.05")
    s = form.propose("goal", "5.3, 5.7, -0.6")
    assert s.scenario.goal == (5.3, 5.7, -0.6) and s.scenario.eps == 0.3
    assert values_of(form.case) == {
        **values_of(Case()),
        "eps": 0.3,
        "goal": s.scenario.goal,
    }


def test_revert_only_undoes_a_value_still_accepted() -> None:
    """A failed computation reverts its field, unless a newer value was accepted since."""
    form = Form(FIELDS, Case())
    form.propose("kp", 5000.0)
    assert not form.revert("kp", 4000.0, 9600.0)  # 4000 is not what is accepted
    assert form.revert("kp", 5000.0, 9600.0) and form.value("kp") == 9600.0
