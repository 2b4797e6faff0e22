"""The desk's page side as a unit: its thread, its outlet into the real panel and scene on a
real viser server, and the vetting of browser values; cases it plans are recorded."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

pytest.importorskip("viser")

from fakes import FakeClient, build_page, patch_clients, viser_server

from samen_viz.app.desk import MAX_TEXT_SENT, PageDesk
from samen_viz.app.fields import MAX_TEXT
from samen_viz.app.inputs import TRACKING_FIELDS, Form, ranged_fields, scenario_fields
from samen_viz.app.internals import input_uuid
from samen_viz.app.publisher import Published
from samen_viz.errors import SamenVizError
from samen_viz.study.case import Case

QUIET = 0.05
"""The desk's quiet time in these tests [s] (1 s for people): refusals show soon."""

WAIT_S = 20.0
"""Longest wait for the desk's thread (it only bounds a hang) [s]."""


class Desk:
    """A page desk on a fresh server, with what it plans recorded."""

    def __init__(self, server) -> None:
        case = Case()
        self.base = case
        self.page = build_page(server, case)
        self.panel, self.server = self.page.panel, server
        self.submitted: list[Case] = []
        self.gate: threading.Event | None = None  # set: submit waits on it
        self.news = Published()  # the app's waiters: woken after every change
        fields = {**scenario_fields(case.scenario.robot), **TRACKING_FIELDS}
        self.desk = PageDesk(
            server,
            self.panel,
            self.page.scene,
            Form(fields, case, fields_of=ranged_fields),  # ranges follow the robot, as the app's
            self._submit,
            self.news.news,
            time.monotonic,
            QUIET,
        )
        self.page.route["field"] = self.desk.on_field
        self.page.route["marker"] = self.desk.on_marker
        self.page.route["axis"] = self.desk.on_axis
        sc = case.scenario  # the markers and gizmos on the first case, as the app puts them
        self.page.scene.set_endpoints(sc.start_world, sc.goal_world)

    def _submit(self, case: Case) -> None:
        if self.gate is not None:
            assert self.gate.wait(WAIT_S)
        self.submitted.append(case)

    def settle(self) -> None:
        assert self.news.wait_until(self.desk.idle, WAIT_S), "the desk did not become idle"


@pytest.fixture
def d():
    with viser_server() as server:
        desk = Desk(server)
        yield desk
        desk.desk.stop()


def _uuid(d: Desk, name: str) -> str:
    uuid = input_uuid(d.panel.fields[name])
    assert uuid is not None
    return uuid


# --- the thread ------------------------------------------------------------------------------


def test_a_burst_from_two_threads_arrives_whole_and_in_order(d) -> None:
    """Two threads drag two sliders at once, 40 values each: every value reaches the desk,
    each field's values are planned in the order they came, and the last value of each
    field is the one planned last."""
    kp = [100.0 * (i + 1) for i in range(40)]
    kd = [5.0 * (i + 1) for i in range(40)]
    start = threading.Barrier(2)

    def drag(handle, values) -> None:
        start.wait(WAIT_S)
        for v in values:
            handle.value = v

    threads = [
        threading.Thread(target=drag, args=(d.panel.kp, kp)),
        threading.Thread(target=drag, args=(d.panel.kd, kd)),
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join(WAIT_S)
    d.settle()
    assert d.desk.changes == 80 and len(d.submitted) == 80

    def runs(values: list[float]) -> list[float]:
        """The values in the order they changed (consecutive repeats dropped)."""
        return [v for i, v in enumerate(values) if i == 0 or v != values[i - 1]]

    assert d.base.pid.kp not in kp and d.base.pid.kd not in kd  # every value a change
    seen_kp = [c.pid.kp for c in d.submitted]
    seen_kd = [c.pid.kd for c in d.submitted]
    assert runs([v for v in seen_kp if v in kp]) == kp
    assert runs([v for v in seen_kd if v in kd]) == kd
    last = d.submitted[-1]
    assert (last.pid.kp, last.pid.kd) == (kp[-1], kd[-1])
    assert d.desk.desk.form.case == last


def test_changes_are_applied_in_the_order_queued(d) -> None:
    """One field changed ten times in a row: the cases planned carry its values in that
    order, each with the value its change carried."""
    values = [0.01 * (i + 1) for i in range(10)]
    for v in values:
        d.desk.on_field("eps", v, None)
    d.settle()
    assert [c.scenario.eps for c in d.submitted] == values


def test_idle_is_false_until_a_queued_change_is_applied(d) -> None:
    """While a queued change is still being applied, the desk is not idle; once it has
    been, it is."""
    d.gate = threading.Event()
    d.desk.on_field("eps", 0.1, None)
    assert not d.desk.idle()
    d.gate.set()
    d.settle()
    assert d.desk.idle() and d.submitted[-1].scenario.eps == 0.1


def test_the_desks_own_write_is_not_a_change(d) -> None:
    """A gizmo's point written into its field by the desk does not come back as a change:
    one change counted, one case planned."""
    d.desk.on_marker("goal", np.array([5.3004, 5.7, -0.6]), True)
    d.settle()
    assert d.panel.goal.value == "5.3, 5.7, -0.6"
    assert d.desk.changes == 1 and len(d.submitted) == 1
    assert d.submitted[0].scenario.goal == (5.3, 5.7, -0.6)


def test_a_gizmo_being_dragged_is_not_moved_under_the_mouse(d) -> None:
    """While a gizmo is dragged the desk says so and moves the goal's marker, not its gizmo;
    the drag's end clears it."""
    held = (1.0, 1.0, -1.0)
    d.page.scene.gizmos["goal"].position = held
    d.desk.on_marker("goal", np.array([5.3, 5.7, -0.6]), False)
    assert d.desk.dragging
    d.settle()
    np.testing.assert_allclose(d.page.scene.gizmos["goal"].position, held)
    np.testing.assert_allclose(d.page.scene.markers["goal"].position, (5.3, 5.7, -0.6))
    d.desk.on_marker("goal", np.array([5.3, 5.7, -0.6]), True)
    assert not d.desk.dragging


def test_a_refused_text_is_shown_beside_its_field_after_it_rests(d) -> None:
    """A goal above the anchors stays in its field; once the field has rested the reason
    shows beside it with the put-back button, and the put-back writes the accepted goal."""
    d.panel.goal.value = "5, 6, 0.5"
    assert d.news.wait_until(lambda: d.panel.notes["goal"].visible, WAIT_S)
    assert "goal z must be from -3 to -0.001 m, got 0.5 m" in d.panel.notes["goal"].content
    assert d.panel.put_back["goal"].visible and d.panel.goal.value == "5, 6, 0.5"
    assert d.submitted == [] and any("goal z" in e for e in d.desk.desk.errors)
    d.desk.put_back("goal")
    d.settle()
    assert d.panel.goal.value == "5.2, 5.8, -0.55" and not d.panel.notes["goal"].visible


def test_a_failed_plan_is_shown_beside_the_field(d) -> None:
    """A plan the worker could not make: the field keeps its text and the reason shows
    beside it."""
    d.panel.goal.value = "5.3, 5.7, -0.6"
    d.settle()
    d.desk.plan_refused(d.submitted[-1], d.base, "the solver failed")
    assert d.news.wait_until(lambda: d.panel.notes["goal"].visible, WAIT_S)
    assert "not planned: the solver failed" in d.panel.notes["goal"].content
    assert d.panel.goal.value == "5.3, 5.7, -0.6"


def test_reset_shows_and_plans_the_first_case(d) -> None:
    """Reset after changes: every field shows the first case again and it is planned."""
    d.panel.eps.value = 0.2
    d.panel.kp.value = 5000.0
    d.settle()
    d.desk.reset(d.base)
    d.settle()
    assert d.panel.eps.value == 0.05 and d.panel.kp.value == d.base.pid.kp
    assert d.submitted[-1] == d.base


def test_propose_many_rounds_to_a_millimetre(d) -> None:
    """An atlas pick of start and goal is rounded to 1 mm and planned whole; a refused pair
    changes nothing."""
    d.desk.propose_many({"start": (4.0004, 5.0, -0.1), "goal": (6.0, 7.0006, -1.0)})
    assert d.submitted[-1].scenario.start == (4.0, 5.0, -0.1)
    assert d.submitted[-1].scenario.goal == (6.0, 7.001, -1.0)
    with pytest.raises(SamenVizError):
        d.desk.propose_many({"start": (4.0, 5.0, -0.1), "goal": (4.0, 5.0, -0.1)})
    assert len(d.submitted) == 1


def test_stop_ends_the_thread_even_with_a_refusal_waiting(d) -> None:
    """``stop()`` ends the desk's thread, even while a refusal waits to be shown."""
    d.desk.desk.change("goal", "5, 6, 0.5")  # a refusal due in QUIET
    d.desk.stop()
    assert not d.desk._thread.is_alive()


# --- vetting ---------------------------------------------------------------------------------


@pytest.mark.parametrize("value", ["0.1", True, None, [0.1]])
def test_vet_refuses_what_no_slider_sends(d, monkeypatch, value) -> None:
    """A slider sent a string, a bool, None or a list: viser is not given it, the desk is,
    which puts the slider back and tells that browser why."""
    browser = FakeClient(5)
    patch_clients(monkeypatch, d.server, browser)
    assert d.desk._vet(5, _uuid(d, "eps"), value) == (False, value)
    d.settle()
    assert d.panel.eps.value == 0.05 and d.submitted == []
    assert browser.titles() == ["Cannot plan this"]
    assert "eps must be a finite number" in browser.notifications[0].body


@pytest.mark.parametrize("value", [0.1, 1, 1e9])
def test_vet_passes_numbers_to_a_slider(d, value) -> None:
    """A number for a slider goes to viser as it came (the desk judges its range later)."""
    assert d.desk._vet(5, _uuid(d, "eps"), value) == (True, value)
    assert d.desk.idle() and d.desk.changes == 0


def test_vet_strips_a_text(d) -> None:
    """Spaces around a point's text are stripped before viser takes it."""
    assert d.desk._vet(5, _uuid(d, "goal"), "   5.3, 5.7, -0.6  ") == (True, "5.3, 5.7, -0.6")


def test_vet_takes_a_text_of_exactly_the_cap(d) -> None:
    """A text of exactly ``MAX_TEXT_SENT`` characters is taken (stripped)."""
    text = " " * (MAX_TEXT_SENT - 14) + "5.3, 5.7, -0.6"
    assert len(text) == MAX_TEXT_SENT
    assert d.desk._vet(5, _uuid(d, "goal"), text) == (True, "5.3, 5.7, -0.6")


def test_vet_refuses_a_text_longer_than_the_cap(d, monkeypatch) -> None:
    """A text longer than ``MAX_TEXT_SENT`` never reaches viser (nor other browsers): the
    desk puts the field back at once and tells the sender the desk's own limit."""
    browser = FakeClient(5)
    patch_clients(monkeypatch, d.server, browser)
    text = " " * MAX_TEXT_SENT + "5.3, 5.7, -0.6"
    assert d.desk._vet(5, _uuid(d, "goal"), text) == (False, text)
    d.settle()
    assert d.panel.goal.value == "5.2, 5.8, -0.55" and d.submitted == []
    assert f"at most {MAX_TEXT} characters" in browser.notifications[-1].body
    assert MAX_TEXT < MAX_TEXT_SENT


def test_vet_refuses_a_number_for_a_text(d) -> None:
    """A point's field sent a number: viser is not given it, and the desk hears of it."""
    assert d.desk._vet(5, _uuid(d, "goal"), 5.0) == (False, 5.0)
    d.settle()
    assert d.desk.changes == 1 and d.submitted == []


def test_vet_leaves_other_inputs_alone(d) -> None:
    """An input that is not one of the desk's fields (a dropdown, the scrubber) is passed
    through untouched and nothing is queued."""
    assert d.desk._vet(5, input_uuid(d.panel.time), "x") == (True, "x")
    assert d.desk._vet(5, "no-such-uuid", "x") == (True, "x")
    assert d.desk.idle() and d.desk.changes == 0


def test_the_guard_is_installed(d) -> None:
    """On this viser, browser values are vetted before viser applies them."""
    assert d.desk.vetted


# --- the point sliders -------------------------------------------------------------------------


def _views(d: Desk, name: str) -> dict[str, tuple[float, ...]]:
    """Where the three views of endpoint ``name`` put it: its typed field, the point sliders
    (which must be showing it) and its gizmo; and its marker."""
    assert d.panel.sliders_show == name
    return {
        "typed": tuple(float(x) for x in d.panel.fields[name].value.split(",")),
        "sliders": tuple(h.value for h in d.panel.sliders),
        "gizmo": tuple(float(x) for x in d.page.scene.gizmos[name].position),
        "marker": tuple(float(x) for x in d.page.scene.markers[name].position),
    }


def _all_show(d: Desk, name: str, point: tuple[float, ...]) -> None:
    """The accepted value of ``name`` is ``point``, and every view shows it."""
    assert d.desk.desk.form.value(name) == point
    for view, shown in _views(d, name).items():
        np.testing.assert_allclose(shown, point, atol=1e-12, err_msg=view)


def test_slider_typed_field_and_gizmo_show_the_same_accepted_goal(d) -> None:
    """A goal-z slider move, then a typed goal, then a gizmo drop: after each, the typed
    field, the x, y, z sliders and the gizmo all show the goal that was planned."""
    _all_show(d, "goal", (5.2, 5.8, -0.55))
    d.panel.sliders[2].value = -0.6
    d.settle()
    assert d.submitted[-1].scenario.goal == (5.2, 5.8, -0.6)
    _all_show(d, "goal", (5.2, 5.8, -0.6))
    d.panel.goal.value = "5.3, 5.7, -0.7"
    d.settle()
    _all_show(d, "goal", (5.3, 5.7, -0.7))
    d.desk.on_marker("goal", np.array([5.1004, 5.9, -0.8]), True)
    d.settle()
    _all_show(d, "goal", (5.1, 5.9, -0.8))
    assert [c.scenario.goal for c in d.submitted] == [
        (5.2, 5.8, -0.6),
        (5.3, 5.7, -0.7),
        (5.1, 5.9, -0.8),
    ]
    assert d.desk.changes == 3  # the desk's own writes of the sliders were not changes


def test_a_refused_slider_value_comes_back_with_the_reason_beside_the_field(d) -> None:
    """The goal-z slider pushed to -0.001 m (out of reach): nothing is planned, the reason
    shows beside the goal's field once it rests, and the slider is back at the planned z."""
    d.panel.sliders[2].value = -0.001
    assert d.news.wait_until(lambda: d.panel.notes["goal"].visible, WAIT_S)
    d.settle()
    assert "out of reach" in d.panel.notes["goal"].content and d.submitted == []
    _all_show(d, "goal", (5.2, 5.8, -0.55))


def test_a_browsers_slider_is_not_written_back_under_the_hand(d) -> None:
    """A drag's value from a browser is planned and written into the typed field, but the
    slider itself is not written (its later values may be on their way)."""
    d.desk.on_axis(2, -0.6, FakeClient(5))
    d.settle()
    assert d.submitted[-1].scenario.goal == (5.2, 5.8, -0.6)
    assert d.panel.goal.value == "5.2, 5.8, -0.6"
    assert d.panel.sliders[2].value == -0.55  # as the browser left it: not the desk's


def test_the_sliders_move_the_endpoint_the_gizmo_choice_names(d) -> None:
    """Choosing "start" puts the start on the sliders (labels and values) and their moves
    edit it; "off" keeps them on the start; "goal" brings the goal back."""
    d.panel.gizmo.value = "start"
    d.settle()
    assert [h.label for h in d.panel.sliders] == ["start x [m]", "start y [m]", "start z [m]"]
    _all_show(d, "start", (5.0, 6.0, -0.05))
    d.panel.sliders[0].value = 4.9
    d.settle()
    assert d.submitted[-1].scenario.start == (4.9, 6.0, -0.05)
    assert d.submitted[-1].scenario.goal == (5.2, 5.8, -0.55)
    d.panel.gizmo.value = "off"
    d.panel.sliders[1].value = 6.1
    d.settle()
    _all_show(d, "start", (4.9, 6.1, -0.05))
    d.panel.gizmo.value = "goal"
    d.settle()
    assert d.panel.sliders[0].label == "goal x [m]"
    _all_show(d, "goal", (5.2, 5.8, -0.55))


def test_a_switch_of_robot_gives_the_sliders_its_box(d) -> None:
    """Another robot (the stadium's 100 m × 70 m, floor 30 m down): the point sliders take
    its box and its goal, range and value together; back on the paper robot, the paper's."""
    from samen_viz.config import preset

    stadium = Case(preset("stadium"))
    d.desk.set_case(stadium)
    d.settle()
    box = [(h.min, h.max) for h in d.panel.sliders]
    assert box == [(0.0, 100.0), (0.0, 70.0), (-30.0, -0.001)]
    _all_show(d, "goal", (56.0, 30.0, -14.0))
    d.desk.set_case(Case())
    d.settle()
    assert [(h.min, h.max) for h in d.panel.sliders] == [(0.0, 10.0), (0.0, 12.0), (-3.0, -0.001)]
    _all_show(d, "goal", (5.2, 5.8, -0.55))


@pytest.mark.parametrize("value", ["0.1", True, None])
def test_vet_refuses_what_no_point_slider_sends(d, monkeypatch, value) -> None:
    """A point slider sent a string, a bool or None: viser is not given it; the desk puts
    the sliders back and tells that browser why."""
    browser = FakeClient(5)
    patch_clients(monkeypatch, d.server, browser)
    uuid = input_uuid(d.panel.sliders[2])
    assert d.desk._vet(5, uuid, value) == (False, value)
    assert d.desk._vet(5, uuid, -0.6) == (True, -0.6)
    d.settle()
    assert d.submitted == [] and d.panel.sliders[2].value == -0.55
    assert "goal z must be a finite number" in browser.notifications[0].body


# --- the Shot list -------------------------------------------------------------------------


def test_a_shot_points_gizmo_and_sliders_move_the_point_picked_in_the_list(d) -> None:
    """The goal added as a point, then row 2 picked: the sliders (labelled "point 2"), the
    "point" gizmo and the row's colour are on it; its gizmo's drop and a slider move re-plan
    the shot with point 2 moved (the goal kept); the goal picked again takes the gizmo back."""
    scene = d.page.scene
    d.desk.on_shot("add", None)
    d.settle()
    assert [w.point for w in d.submitted[-1].scenario.via] == [(5.2, 5.8, -0.55)]
    assert [r.label for r in d.panel.shot_rows if r.visible] == [
        "1 · start · 5, 6, -0.05",
        "2 · pass · 5.2, 5.8, -0.55",
        "3 · goal · 5.4, 5.6, -1.05",
    ]
    assert scene.passes[0].visible and scene.point_labels[0].text == "2 pass"
    d.desk.edit("point 2")
    d.settle()
    assert d.desk.editing == "point 2" and scene.active_gizmo == "point"
    assert d.panel.shot_rows[1].color == "blue" and d.panel.shot_rows[2].color == "gray"
    assert [h.label for h in d.panel.sliders] == [f"point 2 {a} [m]" for a in "xyz"]
    np.testing.assert_allclose(scene.gizmos["point"].position, (5.2, 5.8, -0.55))
    d.desk.on_marker("point", np.array([5.2504, 5.8, -0.55]), True)
    d.settle()
    sc = d.submitted[-1].scenario
    assert sc.via[0].point == (5.25, 5.8, -0.55) and sc.goal == (5.4, 5.6, -1.05)
    np.testing.assert_allclose(scene.passes[0].position, (5.25, 5.8, -0.55))
    d.panel.sliders[2].value = -0.6
    d.settle()
    assert d.submitted[-1].scenario.via[0].point == (5.25, 5.8, -0.6)
    assert d.panel.shot_rows[1].label == "2 · pass · 5.25, 5.8, -0.6"
    d.panel.gizmo.value = "goal"
    d.settle()
    assert d.desk.editing == "goal" and scene.gizmos["goal"].visible
    assert not scene.gizmos["point"].visible


def test_the_point_being_edited_goes_when_its_point_does(d) -> None:
    """Point 2 edited and removed: the goal is edited (the row after it); a Reset to the
    move leaves no inner point to edit either, and no inner marker drawn."""
    d.desk.on_shot("add", None)
    d.desk.edit("point 2")
    d.desk.on_shot("remove", None)
    d.settle()
    assert d.submitted[-1].scenario.via == () and d.desk.editing == "goal"
    d.desk.on_shot("add", None)
    d.desk.edit("point 2")
    d.desk.reset(d.base)
    d.settle()
    assert d.desk.editing == "goal" and d.submitted[-1] == d.base
    assert not any(m.visible for m in (*d.page.scene.stops, *d.page.scene.passes))
