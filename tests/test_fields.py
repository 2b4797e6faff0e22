"""The field desk as a pure unit: a fake clock, a fake outlet, fake browsers."""

from __future__ import annotations

import math

import pytest

from samen_viz.app.fields import MAX_TEXT, FieldDesk
from samen_viz.app.inputs import TRACKING_FIELDS, Form, scenario_fields
from samen_viz.study.case import Case

QUIET = 1.0


class Clock:
    """A clock that moves only when told [s]."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class Outlet:
    """Records what the desk does to the page."""

    def __init__(self) -> None:
        self.submitted: list[Case] = []
        self.writes: list[tuple[str, object]] = []
        self.notes: dict[str, str | None] = {}
        self.told: list[tuple[str, object]] = []
        self.markers: list[tuple] = []
        self.held: list[tuple[str, int] | None] = []
        self.vias: list[tuple] = []

    def submit(self, case: Case) -> None:
        self.submitted.append(case)

    def write(self, name: str, shown: object) -> None:
        self.writes.append((name, shown))

    def note(self, name: str, text: str | None) -> None:
        self.notes[name] = text

    def refused(self, message: str, client: object | None) -> None:
        self.told.append((message, client))

    def endpoints(self, start, goal, held=None, via=()) -> None:
        self.markers.append((start, goal))
        self.held.append(held)
        self.vias.append(via)


@pytest.fixture
def desk():
    case = Case()
    fields = {**scenario_fields(case.scenario.robot), **TRACKING_FIELDS}
    clock, out = Clock(), Outlet()
    return FieldDesk(Form(fields, case), out, clock, QUIET), clock, out


def _rest(desk: FieldDesk, clock: Clock, seconds: float) -> None:
    """Let ``seconds`` pass, polling whenever the desk says something is due."""
    end = clock.now + seconds
    while (due := desk.next_due()) is not None and due <= end:
        clock.now = due
        desk.poll()
    clock.now = end
    desk.poll()


@pytest.mark.parametrize("pause", [0.1, 1.0, 5.0, 30.0])
def test_pauses_mid_typing_never_overwrite_the_field(desk, pause: float) -> None:
    """Typing "-0.3" key by key with a pause after each key: the desk never writes into the
    field; a refusal shows beside it only after a pause of at least the quiet time, and goes
    once the typing makes a valid value, which is planned."""
    d, clock, out = desk
    for text in ("5.2, 5.8, ", "5.2, 5.8, -", "5.2, 5.8, -0", "5.2, 5.8, -0.", "5.2, 5.8, -0.3"):
        d.change("goal", text, client="A")
        _rest(d, clock, pause)
        if text.endswith("-0"):
            shown = d.refusal("goal")
            assert (shown is not None) == (pause >= QUIET)
            if shown:
                assert "goal z must be from -3 to -0.001 m, got -0 m" in shown
    assert out.writes == []
    assert out.submitted[-1].scenario.goal == (5.2, 5.8, -0.3)
    assert d.refusal("goal") is None and out.notes.get("goal") is None
    assert len(out.told) == (4 if pause >= QUIET else 0)  # "", "-", "-0", "-0." refused


def test_a_note_goes_when_the_typing_goes_on_and_ends_valid(desk) -> None:
    """A busy page: the keys of "-0.3" arrive with a long gap after "-" and none after it.
    The note of "-" shows after the gap; the next key takes it away (it no longer says what
    the field holds), and the valid value at the end leaves no note beside the field."""
    d, clock, out = desk
    d.change("goal", "5.2, 5.8, -", client="A")
    _rest(d, clock, 2 * QUIET)
    assert "got '5.2, 5.8, -'" in out.notes["goal"]
    d.change("goal", "5.2, 5.8, -0", client="A")
    assert out.notes["goal"] is None and d.refusal("goal") is None
    d.change("goal", "5.2, 5.8, -0.", client="A")
    d.change("goal", "5.2, 5.8, -0.3", client="A")
    _rest(d, clock, 2 * QUIET)
    assert out.notes["goal"] is None and d.refusal("goal") is None
    assert out.submitted[-1].scenario.goal == (5.2, 5.8, -0.3)


def test_two_browsers_typing_at_once_keep_what_each_typed(desk) -> None:
    """A types the goal and B the start, key by key and interleaved: nothing is written into
    either field and both typed points are planned."""
    d, clock, out = desk
    goal = ("5.3, 5.7, -", "5.3, 5.7, -0", "5.3, 5.7, -0.6")
    start = ("4.9, 6, -", "4.9, 6, -0.", "4.9, 6, -0.1")
    for g, s in zip(goal, start, strict=True):
        d.change("goal", g, client="A")
        _rest(d, clock, 2.0)
        d.change("start", s, client="B")
        _rest(d, clock, 2.0)
    assert out.writes == []
    final = out.submitted[-1].scenario
    assert (final.start, final.goal) == ((4.9, 6.0, -0.1), (5.3, 5.7, -0.6))
    assert {who for _, who in out.told} == {"A", "B"}  # each told of its own refusals


def test_a_refusal_is_put_back_only_on_the_explicit_action(desk) -> None:
    """A refused goal stays in the field with the limit beside it, however long it rests;
    the put-back button writes the accepted goal back and clears the words."""
    d, clock, out = desk
    d.change("goal", "5, 6, 0.5", client="A")
    _rest(d, clock, 3600.0)
    assert out.writes == [] and out.submitted == []
    assert "goal z must be from -3 to -0.001 m, got 0.5 m" in out.notes["goal"]
    assert "the plan keeps 5.2, 5.8, -0.55" in out.notes["goal"]
    d.put_back("goal")
    assert out.writes == [("goal", "5.2, 5.8, -0.55")] and out.notes["goal"] is None


def test_another_browsers_accepted_change_replaces_a_refusal(desk) -> None:
    """A's refused goal is replaced by B's accepted one: the words go, B's goal is planned."""
    d, clock, out = desk
    d.change("goal", "11, 5.8, -0.55", client="A")
    _rest(d, clock, 2.0)
    assert out.notes["goal"] is not None
    d.change("goal", "5.3, 5.7, -0.6", client="B")
    assert out.notes["goal"] is None and out.submitted[-1].scenario.goal == (5.3, 5.7, -0.6)


def test_a_refused_field_keeps_the_others_accepted(desk) -> None:
    """ε accepted, then a refused goal: the next request has the new ε and the old goal."""
    d, _, out = desk
    d.change("eps", 0.1)
    d.change("goal", "5, 6, 0.5")
    d.change("kp", 5000.0)
    sc = out.submitted[-1]
    assert (sc.scenario.eps, sc.scenario.goal, sc.pid.kp) == (0.1, (5.2, 5.8, -0.55), 5000.0)


@pytest.mark.parametrize("value", ["0.1", float("nan"), math.inf, True, None, [1.0]])
def test_a_value_no_slider_can_send_is_put_back_at_once(desk, value: object) -> None:
    """A slider given a string, NaN, infinity, a bool, None or a list: put back at once,
    the sender told, nothing planned."""
    d, _, out = desk
    d.change("eps", value, client="A")
    assert out.writes == [("eps", 0.05)] and out.submitted == []
    assert out.told and out.told[-1][1] == "A" and "eps must be a finite number" in out.told[-1][0]


def test_a_text_longer_than_the_cap_is_put_back_at_once(desk) -> None:
    """16 MB of spaces around a valid goal: refused by its length, put back at once."""
    d, _, out = desk
    d.change("goal", " " * 2**24 + "5.3, 5.7, -0.6", client="A")
    assert out.writes == [("goal", "5.2, 5.8, -0.55")] and out.submitted == []
    assert f"at most {MAX_TEXT} characters" in out.told[-1][0]


def test_padding_within_the_cap_is_stripped(desk) -> None:
    """Spaces around a valid goal are read as the goal."""
    d, _, out = desk
    d.change("goal", "   5.3, 5.7, -0.6   ")
    assert out.submitted[-1].scenario.goal == (5.3, 5.7, -0.6)


def test_the_gizmo_proposes_a_point_with_no_text_round_trip(desk) -> None:
    """A gizmo's point is taken to 1 mm, planned and written into the field once; one out of
    reach is refused beside the field at once and the marker goes back."""
    d, _, out = desk
    assert d.propose_point("goal", (5.3004, 5.7, -0.6))
    assert out.submitted[-1].scenario.goal == (5.3, 5.7, -0.6)
    assert out.writes == [("goal", "5.3, 5.7, -0.6")]
    assert not d.propose_point("goal", (0.05, 0.05, -2.9))
    assert "out of reach" in out.notes["goal"]
    assert out.markers[-1][1] == (5.3, 5.7, -0.6)


def test_a_failed_plan_reverts_the_form_but_not_the_text(desk) -> None:
    """The worker could not plan an accepted goal: the form goes back to the good goal, the
    field keeps its text, and the reason shows beside it after the quiet time."""
    d, clock, out = desk
    good = d.form.case
    d.change("goal", "5.3, 5.7, -0.6")
    bad = out.submitted[-1]
    d.plan_refused(bad, good, "the solver failed")
    assert d.form.value("goal") == (5.2, 5.8, -0.55) and out.writes == []
    _rest(d, clock, 2.0)
    assert out.notes["goal"].startswith("not planned: the solver failed")
    assert out.told == []  # the app's own refusal notice has said it


def test_reset_writes_every_field_and_clears_the_refusals(desk) -> None:
    """Reset: every field shows the first case, the words go, the first case is planned."""
    d, clock, out = desk
    first = d.form.case
    d.change("eps", 0.2)
    d.change("goal", "5, 6, 0.5")
    _rest(d, clock, 2.0)
    d.reset(first)
    assert dict(out.writes)["goal"] == "5.2, 5.8, -0.55" and dict(out.writes)["eps"] == 0.05
    assert out.notes["goal"] is None and out.submitted[-1] == first


def test_an_atlas_pair_is_accepted_whole_or_not_at_all(desk) -> None:
    """Start and goal together: both written and planned, or neither changed."""
    from samen_viz.errors import SamenVizError

    d, _, out = desk
    d.propose_many({"start": (4.0, 5.0, -0.1), "goal": (6.0, 7.0, -1.0)})
    assert out.submitted[-1].scenario.start == (4.0, 5.0, -0.1)
    with pytest.raises(SamenVizError):
        d.propose_many({"start": (4.0, 5.0, -0.1), "goal": (4.0, 5.0, -0.1)})
    assert d.form.value("goal") == (6.0, 7.0, -1.0)


def test_a_switch_writes_every_field_and_clears_every_refusal(desk) -> None:
    """set_case: the whole case is taken (the base Reset goes back to), every field written
    with its value, the refusal beside the goal cleared, and the case planned."""
    from samen_viz.config import preset

    d, clock, out = desk
    d.change("goal", "5, 6, 0.5", client="A")
    _rest(d, clock, 2.0)
    assert d.refusal("goal") is not None
    traverse = Case(preset("traverse"))
    d.set_case(traverse)
    assert d.refusal("goal") is None and out.notes["goal"] is None
    assert out.submitted[-1] == traverse and d.form.case == traverse and d.base == traverse
    written = dict(out.writes)
    assert set(written) >= set(d.form.fields) and written["goal"] == "6.0, 7.0, -1.0"


def test_a_switch_outside_the_fields_ranges_changes_nothing(desk) -> None:
    """A case with a value no field holds (ε beyond its slider) is refused whole."""
    from samen_viz.config import preset
    from samen_viz.errors import SamenVizError

    d, _clock, out = desk
    with pytest.raises(SamenVizError, match=r"eps must be from 0 to 0\.5"):
        d.set_case(Case(preset("paper").replace(eps=1.0)))
    assert d.form.case == Case() and d.base == Case() and out.submitted == []


def test_a_switch_not_planned_puts_the_last_good_case_back_whole(desk) -> None:
    """The worker could not plan a switch: the form and the base are the good case again,
    every field shows it."""
    from samen_viz.config import preset

    d, _clock, out = desk
    traverse = Case(preset("traverse"))
    d.set_case(traverse)
    out.writes.clear()
    d.plan_refused(traverse, Case(), "the solver failed")
    assert d.form.case == Case() and d.base == Case()
    assert dict(out.writes)["goal"] == "5.2, 5.8, -0.55"


# --- the point sliders (one coordinate of the endpoint being edited) --------------------------


def test_a_slider_moves_one_coordinate_to_a_millimetre(desk) -> None:
    """A browser's goal-z slider at -0.6004 m: the accepted goal with z = -0.6 is planned,
    written into the goal's field and onto the markers, the moved slider left as it is."""
    d, _, out = desk
    d.change_axis("goal", 2, -0.6004, client="A")
    assert out.submitted[-1].scenario.goal == (5.2, 5.8, -0.6)
    assert out.writes == [("goal", "5.2, 5.8, -0.6")]
    assert out.markers[-1] == ((5.0, 6.0, -0.05), (5.2, 5.8, -0.6))
    assert out.held[-1] == ("goal", 2)


def test_a_slider_set_by_code_is_written_back_whole(desk) -> None:
    """The server's code moves the start's x slider: nothing is being dragged, so every
    slider is written with the accepted start (no slider held)."""
    d, _, out = desk
    d.change_axis("start", 0, 4.5)
    assert out.submitted[-1].scenario.start == (4.5, 6.0, -0.05)
    assert out.held[-1] is None


def test_a_refused_slider_value_is_noted_and_the_slider_comes_back(desk) -> None:
    """A goal z the robot cannot hang at (-0.001 m, cables too flat): nothing is planned or
    written into the field; once it rests the reason shows beside the goal's field and the
    sliders are put back on the accepted goal."""
    d, clock, out = desk
    d.change_axis("goal", 2, -0.001, client="A")
    assert out.submitted == [] and out.writes == [] and out.markers == []
    _rest(d, clock, 2.0)
    assert "out of reach" in out.notes["goal"]
    assert "the plan keeps 5.2, 5.8, -0.55" in out.notes["goal"]
    assert out.markers[-1][1] == (5.2, 5.8, -0.55) and out.held[-1] is None
    assert out.told[-1][1] == "A"
    d.change_axis("goal", 2, -0.6, client="A")  # dragged back inside: the words go
    assert out.notes["goal"] is None and out.submitted[-1].scenario.goal == (5.2, 5.8, -0.6)


@pytest.mark.parametrize("value", ["0.1", float("nan"), True, None])
def test_a_value_no_point_slider_can_send_is_put_back_at_once(desk, value: object) -> None:
    """A point slider given a string, NaN, a bool or None: the sliders go back at once,
    the sender is told, the typed field is not written and nothing is planned."""
    d, _, out = desk
    d.change_axis("goal", 1, value, client="A")
    assert out.markers == [((5.0, 6.0, -0.05), (5.2, 5.8, -0.55))]
    assert out.writes == [] and out.submitted == []
    assert "goal y must be a finite number" in out.told[-1][0] and out.told[-1][1] == "A"


def test_a_sliders_refusal_does_not_overwrite_what_was_typed(desk) -> None:
    """A refused goal typed into the field, then a refused goal-z slider: the field keeps
    what was typed (only the sliders come back)."""
    d, clock, out = desk
    d.change("goal", "5, 6, 0.5", client="A")
    d.change_axis("goal", 2, -0.001, client="A")
    _rest(d, clock, 2.0)
    assert out.writes == [] and "out of reach" in out.notes["goal"]


def test_another_robot_moves_the_sliders_ranges(desk) -> None:
    """A robot value changed (the floor): the endpoints are shown again, so the point
    sliders take the new box."""
    from samen_viz.app.inputs import ROBOT_FIELDS, ranged_fields

    _, clock, _ = desk
    case, out = Case(), Outlet()
    form = Form({**ROBOT_FIELDS, **ranged_fields(case.scenario.robot)}, case, ranged_fields)
    d = FieldDesk(form, out, clock, QUIET)
    d.change("floor_z", -4.0)
    assert out.markers and d.form.fields["goal"].lo[2] == -4.0
    out.markers.clear()
    d.change("kp", 5000.0)  # the same robot: nothing to show
    assert out.markers == []


def test_a_shot_list_button_plans_the_shot_and_shows_it(desk) -> None:
    """The goal added as a point ("add"): the shot is planned, the list and the markers show its
    inner point, the goal's field its moved-on goal; the point selected next is the goal."""
    d, _, out = desk
    assert d.edit_shot("add", "goal", client="A") == "goal"
    sc = out.submitted[-1].scenario
    assert [w.point for w in sc.via] == [(5.2, 5.8, -0.55)] and sc.goal == (5.4, 5.6, -1.05)
    assert ("goal", "5.4, 5.6, -1.05") in out.writes and ("via", sc.via) in out.writes
    assert out.vias[-1] == sc.via and out.markers[-1][1] == sc.goal
    assert d.edit_shot("toggle", "point 2", client="A") == "point 2"
    assert out.submitted[-1].scenario.passes == (False, False, False)


def test_a_shot_list_button_that_cannot_act_is_told_at_once(desk) -> None:
    """A click is not typing: a refused Shot list button tells that browser at once, and
    nothing is planned or written."""
    d, _, out = desk
    assert d.edit_shot("remove", "goal", client="A") == "goal"
    assert out.told == [("the goal cannot be removed; pick an inner point in the Shot list", "A")]
    assert out.submitted == [] and out.writes == []


def test_an_inner_point_dragged_out_of_reach_is_refused_beside_the_list(desk) -> None:
    """The gizmo drags inner point 2: accepted, it is planned and the list shows it; out of
    reach, the refusal (naming the point) shows beside the Shot list at once, the markers go
    back to the planned shot, and the last good case is the one planned."""
    d, _, out = desk
    d.edit_shot("add", "goal")
    assert d.propose_point("point 2", (5.2104, 5.8, -0.55))
    good = out.submitted[-1]
    assert good.scenario.via[0].point == (5.21, 5.8, -0.55)
    assert not d.propose_point("point 2", (0.05, 0.05, -2.9))
    assert out.submitted[-1] is good and d.form.case is good
    assert out.notes["via"].startswith("point 2 of 3 (0.05, 0.05, -2.9) m is out of reach")
    assert out.told[-1][0].startswith("point 2 of 3 (0.05, 0.05, -2.9) m is out of reach")
    assert out.vias[-1] == good.scenario.via
    assert d.propose_point("point 2", (5.22, 5.8, -0.55))  # a good one clears the note
    assert out.notes["via"] is None


def test_an_inner_points_slider_refusal_waits_for_the_quiet_time(desk) -> None:
    """Point 2's z slider moved: one coordinate to 1 mm, planned; moved above the frame's
    top, refused beside the Shot list once it has rested; the plan keeps the last good one."""
    d, clock, out = desk
    d.edit_shot("add", "goal")
    d.change_axis("point 2", 2, -0.6004, client="A")
    assert out.submitted[-1].scenario.via[0].point == (5.2, 5.8, -0.6)
    d.change_axis("point 2", 2, 0.5, client="A")
    assert d.refusal("via") is None
    _rest(d, clock, 2 * QUIET)
    assert "point 2 of 3 z must be from -3 to -0.001 m, got 0.5 m" in out.notes["via"]
    assert d.form.point("point 2") == (5.2, 5.8, -0.6)


def test_a_failed_shot_plan_puts_the_good_shot_back_in_the_list(desk) -> None:
    """The worker could not plan an accepted shot: the form's inner points go back, the list
    shows them again (nothing typed to keep), and why shows beside it."""
    d, clock, out = desk
    good = d.form.case
    d.edit_shot("add", "goal")
    bad = out.submitted[-1]
    d.plan_refused(bad, good, "the solver failed")
    assert d.form.value("via") == () and out.writes[-1] == ("via", ())
    _rest(d, clock, 2.0)
    assert out.notes["via"].startswith("not planned: the solver failed")
