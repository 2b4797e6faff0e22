"""The panel's fields and the form of accepted values (no viser)."""

from __future__ import annotations

import math

import pytest

from samen_viz.app.inputs import (
    TRACKING_FIELDS,
    Form,
    case_with,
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


def test_format_and_parse_round_trip_exactly() -> None:
    """The text the server writes reads back to the very same point (a typed 5.12346 is shown
    as 5.12346, not rounded), and the short values stay short."""
    for p in [(5.2, 5.8, -0.55), (0.0, 12.0, -2.9999), (5.12346, 2.718281828459045, -1e-3)]:
        assert parse_point(format_point(p)) == p
    assert format_point((5.2, 5.8, -0.55)) == "5.2, 5.8, -0.55"


def test_a_huge_value_is_not_echoed_whole() -> None:
    """Sixteen megabytes in a point field: the refusal says what it got in 40 characters."""
    with pytest.raises(InvalidParameterError) as info:
        FIELDS["goal"].check("9" * 16_000_000)
    assert len(str(info.value)) < 120 and "16000002 characters" in str(info.value)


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
        ("kp", "9600", "kp must be a number, got '9600'"),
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


def test_the_tracking_sliders_are_the_params_sliders() -> None:
    """Each tracking field's bounds, step and unit are its Param's slider, and a field
    accepts the slider's ends and refuses just beyond them."""
    from samen_viz.control import PID, SlidingMode
    from samen_viz.params import param
    from samen_viz.sim import PlantParams

    owners = {"kp": PID, "ki": PID, "kd": PID, "lam": SlidingMode, "k": SlidingMode}
    owners |= {"phi": SlidingMode, "wind": PlantParams, "gust": PlantParams}
    owners |= {"mass_error": PlantParams, "noise": PlantParams}
    assert set(TRACKING_FIELDS) == set(owners)
    for key, cls in owners.items():
        p = param(cls, "noise_std" if key == "noise" else key)
        f = TRACKING_FIELDS[key]
        assert (f.lo, f.hi, f.step, f.unit) == (*p.slider, p.step, p.unit)
        assert f.check(f.lo) == f.lo and f.check(f.hi) == f.hi
        for bad in (math.nextafter(f.lo, -math.inf), math.nextafter(f.hi, math.inf)):
            with pytest.raises(InvalidParameterError, match=f"{key} must be from"):
                f.check(bad)


def test_values_and_case_round_trip_through_the_fields() -> None:
    """case_with(values_of(case)) gives back the case; a changed field reaches its dataclass."""
    case = Case()
    assert case_with(case, values_of(case)) == case
    changed = case_with(case, {**values_of(case), "noise": 0.001, "wind": 4.0, "lam": 12.0})
    assert changed.plant.noise_std == 0.001 and changed.plant.wind == (4.0, 0.0, 0.0)
    assert changed.smc.lam == 12.0 and changed.pid == case.pid


def test_the_point_fields_end_a_millimetre_below_the_lowest_anchor() -> None:
    """The start and goal fields span the frame's footprint and reach up to robot.z_max:
    −0.001 m for the paper, as always; 1 mm below the lowest tower for the stadium."""
    from samen_viz.app.inputs import scenario_fields
    from samen_viz.config import preset

    paper = scenario_fields(preset("paper").robot)["goal"]
    assert paper.lo == (0.0, 0.0, -3.0) and paper.hi == (10.0, 12.0, -0.001)
    stadium = preset("stadium").robot
    goal = scenario_fields(stadium)["goal"]
    assert goal.lo == (0.0, 0.0, -30.0) and goal.hi == (100.0, 70.0, stadium.top_z - 0.001)


def test_the_tracking_sliders_hold_a_payloads_scaled_defaults() -> None:
    """For the 2 kg camera the tracking fields are TRACKING_FIELDS; for the stadium's 20 kg
    and the bench's 300 g the force and gain sliders scale with the payload, so the case
    case_for gives sits inside every one of them."""
    from samen_viz.app.inputs import tracking_fields, values_of
    from samen_viz.config import preset
    from samen_viz.study.case import case_for

    assert tracking_fields(preset("paper").robot) == TRACKING_FIELDS
    for name in ("lab", "stadium"):
        sc = preset(name)
        fields = tracking_fields(sc.robot)
        values = values_of(case_for(sc))
        for key, field in fields.items():
            assert field.check(values[key]) == values[key]


def test_the_form_takes_a_shot_and_checks_each_inner_point_by_its_place() -> None:
    """A case through several points (an uploaded file with move.points) is taken whole,
    its inner points in the form's values; one outside the box is refused naming its place
    and axis, one out of reach in validate_shot's words — and nothing changes."""
    from samen_viz.app.inputs import VIA
    from samen_viz.config import preset
    from samen_viz.errors import WorkspaceError

    form = Form(FIELDS, Case())
    shot = Case(preset().with_points([(5, 6, -0.05), (5.1, 5.9, -0.3), (5.2, 5.8, -0.55)]))
    assert form.check_case(shot) is shot
    form.set_case(shot)
    assert form.value(VIA) == shot.scenario.via and form.point("point 2") == (5.1, 5.9, -0.3)
    assert case_with(shot, values_of(shot)) == shot
    with pytest.raises(InvalidParameterError, match=r"point 2 of 3 x must be from 0 to 10 m"):
        form.propose_point("point 2", (11.0, 5.9, -0.3))
    with pytest.raises(WorkspaceError, match=r"point 2 of 3 \(0\.05, 0\.05, -2\.9\) m is out of"):
        form.propose_point("point 2", "0.05, 0.05, -2.9")
    with pytest.raises(InvalidParameterError, match=r"point 2 of 3 .* from point 1 before it"):
        form.propose_point("point 2", (5.0, 6.0, -0.05))
    assert form.case == shot
    case = form.propose_point("point 2", (5.12, 5.9, -0.3))
    assert case.scenario.via[0].point == (5.12, 5.9, -0.3) and case.scenario.via[0].passes is False


def _points(case: Case) -> list[tuple[tuple[float, ...], bool]]:
    sc = case.scenario
    return list(zip(sc.points, sc.passes, strict=True))


def test_the_shot_lists_buttons_make_the_shot_they_say() -> None:
    """From the paper's move: "add" makes the goal a pass and moves the goal on by the last
    segment (the goal stays selected); "insert" puts a pass in the middle of the segment
    arriving at the selected point and selects it; "toggle" makes it a stop; "down" and "up"
    swap inner points (the selection follows); "remove" takes one away and selects the next."""
    form = Form(FIELDS, Case())
    start, goal = (5.0, 6.0, -0.05), (5.2, 5.8, -0.55)
    case, sel = form.edit_shot("add", "goal")
    assert sel == "goal"
    assert _points(case) == [(start, False), (goal, True), ((5.4, 5.6, -1.05), False)]
    assert form.value("goal") == (5.4, 5.6, -1.05)
    case, sel = form.edit_shot("insert", "point 2")
    assert sel == "point 2"
    mid = (5.1, 5.9, -0.3)
    assert [p for p, _ in _points(case)] == [start, mid, goal, (5.4, 5.6, -1.05)]
    assert case.scenario.passes == (False, True, True, False)
    case, sel = form.edit_shot("toggle", sel)
    assert sel == "point 2" and case.scenario.passes == (False, False, True, False)
    case, sel = form.edit_shot("down", sel)
    assert sel == "point 3"
    assert _points(case)[1:3] == [(goal, True), (mid, False)]
    case, sel = form.edit_shot("up", sel)
    assert sel == "point 2" and _points(case)[1:3] == [(mid, False), (goal, True)]
    case, sel = form.edit_shot("remove", "point 3")
    assert sel == "goal" and _points(case)[1:] == [(mid, False), ((5.4, 5.6, -1.05), False)]
    case, sel = form.edit_shot("insert", "start")  # the first segment
    assert sel == "point 2" and case.scenario.via[0].point == (5.05, 5.95, -0.175)
    assert form.case is case


def test_a_shot_list_button_that_cannot_act_says_why_and_changes_nothing() -> None:
    """The ends cannot be removed, toggled or moved; the first inner point cannot go up;
    a goal on the floor cannot move on (every step is below it: the message says so and
    says what to do); a shot of 20 points takes no more."""
    from samen_viz.config import MAX_SHOT_POINTS, preset

    form = Form(FIELDS, Case())
    for action, match in (
        ("remove", "the goal cannot be removed"),
        ("toggle", "the goal cannot be a pass"),
        ("up", "the goal cannot be moved"),
    ):
        with pytest.raises(InvalidParameterError, match=match):
            form.edit_shot(action, "goal")
    form.edit_shot("add", "goal")
    with pytest.raises(InvalidParameterError, match="point 2 is the first inner point already"):
        form.edit_shot("up", "point 2")
    low = Case(preset().replace(goal=(5.2, 5.8, -2.95)))
    form = Form(FIELDS, low)
    with pytest.raises(InvalidParameterError, match=r"the goal cannot move on from 5\.2, 5\.8"):
        form.edit_shot("add", "goal")
    assert form.case == low
    pts = [(5.0, 6.0, -0.05 - 0.1 * i) for i in range(MAX_SHOT_POINTS)]
    full = Case(preset().with_points(pts))
    form = Form(FIELDS, full)
    with pytest.raises(InvalidParameterError, match=r"at most 20 points .* would have 21"):
        form.edit_shot("insert", "goal")
    assert form.case == full
