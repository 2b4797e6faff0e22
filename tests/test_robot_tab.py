"""The Robot tab and the live robot switch (``SamenApp.set_case``): a server on port 0, values
set from code, no browser."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("viser")

from samen_viz.app.inputs import scenario_fields
from samen_viz.app.panel import point_hint
from samen_viz.app.scene import gizmo_box
from samen_viz.app.server import SamenApp
from samen_viz.config import RobotParams, preset
from samen_viz.study import plan as study_plan
from samen_viz.study.case import Case


def scaled_case(k: float, floor_z: float, start, goal) -> Case:
    """The paper preset on a frame ``k`` times as large (anchors at z = 0), floor at
    ``floor_z``, with its own move (still named "paper": a scenario file names a preset)."""
    anchors = tuple(tuple(float(x) for x in a) for a in np.asarray(RobotParams().anchors) * k)
    robot = dataclasses.replace(RobotParams(), anchors=anchors, floor_z=floor_z)
    return Case(preset("paper").replace(robot=robot, start=start, goal=goal))


def small_case() -> Case:
    """A 5 m × 6 m frame, 2 m tall."""
    return scaled_case(0.5, -2.0, (2.5, 3.0, -0.3), (2.7, 2.8, -0.8))


def big_case() -> Case:
    """A 15 m × 18 m frame, 4 m tall."""
    return scaled_case(1.5, -4.0, (7.5, 9.0, -0.5), (7.7, 8.8, -1.0))


@pytest.fixture
def app(running: SamenApp):
    """The module's app on the paper preset, no refusals remembered, an export budget of the
    test's own; put back afterwards."""
    from samen_viz.app.export import ExportBudget

    _switch(running, Case())
    running.errors.clear()
    running.exporter.budget = ExportBudget()
    yield running
    _switch(running, Case())


def _switch(app: SamenApp, case: Case) -> None:
    """Switch to ``case`` and wait until it is planned and drawn."""
    if app.base != case or app.form.case != case:
        assert app.set_case(case), app.errors[-1:]
    assert app.wait_until(lambda: app.snapshot.case == case, 120), app.errors[-3:]
    assert app.settle(120)


def _table1_numbers(app: SamenApp, case: Case) -> None:
    """Table 1 is the case's plan: each path's time, as planned from scratch."""
    cold = study_plan.plan_case(case, theorem2=False)
    snap = app.snapshot
    for name, path in cold.paths.items():
        shown = snap.plan.paths[name]
        assert shown.time == pytest.approx(path.time, rel=1e-3), name
        assert f"{shown.time:.4f}" in app.panel.table1.content, name


def test_switching_to_a_preset_and_back_replans_that_case(app: SamenApp) -> None:
    """The preset menu switches to the traverse preset: its move is planned, Table 1 is its
    plan and the fields show it; the paper preset back again likewise."""
    traverse = Case(preset("traverse"))
    app.robot_tab.preset.value = "traverse"
    assert app.wait_until(lambda: app.snapshot.case == traverse, 120), app.errors[-3:]
    assert app.settle(120)
    _table1_numbers(app, traverse)
    assert app.panel.goal.value == "6.0, 7.0, -1.0" and app.base == traverse
    assert "traverse" in app.robot_tab.preset_note.content
    app.reset()  # Reset goes back to the case switched to
    assert app.settle(120) and app.snapshot.case == traverse
    app.robot_tab.preset.value = "paper"
    assert app.wait_until(lambda: app.snapshot.case == Case(), 120)
    assert app.settle(120)
    _table1_numbers(app, Case())


def test_another_robot_is_drawn_with_its_first_snapshot(app: SamenApp, monkeypatch) -> None:
    """A 5 m × 6 m robot: the floor's grid, the anchor labels (at half the paper frame's
    height above the anchors: the frame is half as large), the gizmos' box, the point
    fields' hints, the point sliders' box and "Show the whole robot" are its own — and no
    table of its numbers is shown while the old robot's frame is drawn, nor the reverse."""
    case = small_case()
    robot = case.scenario.robot
    pairs: list[bool] = []
    show_plan = app.panel.show_plan

    def recorded(c, plan):
        pairs.append(c.scenario.robot == app.scene.robot)
        show_plan(c, plan)

    monkeypatch.setattr(app.panel, "show_plan", recorded)
    assert app.set_case(case)
    assert "Switching to the paper robot (5 × 6 × 2 m, 2 kg)" in app.panel.status.content
    _switch(app, case)
    assert pairs and all(pairs)
    assert app.scene.robot == robot
    np.testing.assert_allclose(app.scene.floor.position, (2.5, 3.0, -2.0))
    for label, a in zip(app.scene.anchor_labels, robot.anchors_world, strict=True):
        np.testing.assert_allclose(label.position, a + np.array([0.0, 0.0, 0.25 * 0.5]))
    for gizmo in app.scene.gizmos.values():
        np.testing.assert_allclose(gizmo.translation_limits, gizmo_box(robot))
    assert app.panel.goal.hint == point_hint(scenario_fields(robot)["goal"])
    assert "x from 0 to 5, y from 0 to 6, z from -2" in app.panel.goal.hint
    assert [(h.min, h.max) for h in app.panel.sliders] == [(0.0, 5.0), (0.0, 6.0), (-2.0, -0.001)]
    assert tuple(h.value for h in app.panel.sliders) == case.scenario.goal
    assert app.cameras._robot == robot
    np.testing.assert_allclose(app.scene.cables.points[:, 0], robot.anchors_world)
    assert app.panel.fields["anchor2"].value == "5.0, 6.0, 0.0"
    assert app.panel.fields["floor_z"].value == -2.0
    assert "Updated" in app.panel.status.content


def test_the_fields_ranges_follow_the_robot(app: SamenApp) -> None:
    """A goal only inside the 15 m × 18 m frame is refused on the paper robot, with its
    limit beside the field, and accepted once the big robot is switched to."""
    app.panel.goal.value = "12, 9, -1"
    assert app.settle(60)
    assert "goal x must be from 0 to 10 m, got 12 m" in app.errors[-1]
    assert app.panel.notes["goal"].visible and app.snapshot.case == Case()
    _switch(app, big_case())
    assert not app.panel.notes["goal"].visible  # a switch clears every refusal
    app.panel.goal.value = "12, 9, -1"
    assert app.wait_until(lambda: app.snapshot.case.scenario.goal == (12.0, 9.0, -1.0), 60)
    assert app.settle(60) and not app.panel.notes["goal"].visible


@pytest.mark.parametrize(
    ("name", "value", "why"),
    [
        ("mass", -1.0, "mass must be from 0 to 10000 kg, got -1 kg"),
        ("mass", 0.0, "mass must be above 0, got 0"),
        ("floor_z", 0.5, "floor_z must be below the lowest anchor (z = 0 m)"),
        ("floor_z", -0.3, "goal"),  # the floor above the goal: the goal's own words
        ("torque_max", 0.01, "torque_max (0.01 N·m) must exceed torque_min"),
        ("anchor1", "1e4, 0, 0", "anchor1 x must be from -1000 to 1000 m, got 10000 m"),
        ("anchor0", "0, 0, -1", "start z = -0.05 m is at or above the lowest anchor (z = -1 m)"),
    ],
)
def test_a_refused_robot_value_keeps_the_robot_and_says_why(
    app: SamenApp, name: str, value: object, why: str
) -> None:
    """The value stays as typed, the reason shows beside it, the robot and its plan stay."""
    good = app.snapshot
    app.panel.fields[name].value = value
    assert app.settle(60)
    assert app.snapshot is good and app.scene.robot == RobotParams()
    assert app.panel.fields[name].value == value
    assert why in app.panel.notes[name].content and app.panel.notes[name].visible
    assert app.form.case.scenario.robot == RobotParams()
    app.put_back(name)
    assert app.settle(60) and not app.panel.notes[name].visible


def test_an_accepted_robot_value_switches_the_robot(app: SamenApp) -> None:
    """A heavier camera: planned and drawn with the new robot (its Table 1 that robot's)."""
    app.panel.fields["mass"].value = 3.0
    heavier = dataclasses.replace(RobotParams(), mass=3.0)
    assert app.wait_until(lambda: app.snapshot.case.scenario.robot == heavier, 120)
    assert app.settle(120)
    assert app.scene.robot == heavier and app.form.value("mass") == 3.0
    _table1_numbers(app, Case().replace(scenario=Case().scenario.replace(robot=heavier)))


def test_a_switch_outside_the_fields_ranges_changes_nothing(app: SamenApp) -> None:
    """A case whose value no field can hold (ε beyond its slider) is refused whole, saying
    why; the form, the base and the plan stay."""
    wild = Case(preset("paper").replace(eps=1.0))
    good = app.snapshot
    assert not app.set_case(wild)
    assert "cannot switch to this case: eps must be from 0 to 0.5" in app.errors[-1]
    assert app.settle(60) and app.snapshot is good
    assert app.form.case == Case() and app.base == Case()


def test_going_back_to_a_cached_robot_builds_no_planner(app: SamenApp) -> None:
    """A robot seen before is planned with the planner kept for it."""
    _switch(app, small_case())
    built = study_plan.planners_built()
    _switch(app, Case())
    _switch(app, small_case())
    assert study_plan.planners_built() == built
    assert study_plan.get_planner.cache_info().maxsize == 8


def test_an_atlas_of_another_robot_is_hidden(app: SamenApp, tiny_atlas) -> None:
    """The paper robot's atlas is hidden when another robot is switched to, and the tab says
    so; it cannot be shown on that robot."""
    from samen_viz.atlas.store import load_atlas

    atlas = load_atlas(tiny_atlas)
    app.atlas.show(atlas)
    assert app.atlas.atlas is not None
    _switch(app, small_case())
    assert app.atlas.atlas is None and app.atlas._points is None
    assert "another robot" in app.atlas.status.content
    app.atlas.show(atlas)
    assert app.atlas.atlas is None and "another robot" in app.atlas.status.content


def test_a_scenario_file_downloads_and_uploads(app: SamenApp, tmp_path, monkeypatch) -> None:
    """The case downloads as TOML (saved under exports/); uploading it back switches to it;
    a file that is not TOML is refused, naming why."""
    from samen_viz.scenario_file import case_to_toml

    monkeypatch.setattr(app.exporter, "exports", tmp_path)
    said: list[tuple[str, str]] = []
    monkeypatch.setattr(app.robot_tab, "_notify", lambda c, t, b, color: said.append((t, b)))
    _switch(app, small_case())
    app.robot_tab.download_scenario(None)
    (saved,) = tmp_path.glob("scenario-*.toml")
    assert saved.read_text() == case_to_toml(small_case())
    _switch(app, Case())
    assert app.robot_tab._on_upload(saved.read_bytes())
    assert app.wait_until(lambda: app.snapshot.case == small_case(), 120)
    assert app.settle(120)
    assert not app.robot_tab._on_upload(b"this is [not toml")
    assert said[-1][0] == "Cannot read this scenario" and "not TOML" in said[-1][1]


@pytest.mark.parametrize("name", ["lab", "stadium"])
def test_the_presets_of_other_robots_switch_whole(app: SamenApp, name: str) -> None:
    """The lab bench and the stadium (towers of different heights): the menu switches to the
    preset's case with its payload's gains, its robot is drawn and Table 1 is its plan."""
    from samen_viz.study.case import case_for

    case = case_for(preset(name))
    app.robot_tab.preset.value = name
    assert app.wait_until(lambda: app.snapshot.case == case, 120), app.errors[-3:]
    assert app.settle(120)
    assert app.scene.robot == case.scenario.robot and app.base == case
    _table1_numbers(app, case)
    assert app.panel.kp.max == pytest.approx(app.form.fields["kp"].hi)
    np.testing.assert_allclose(app.scene.cables.points[:, 0], case.scenario.robot.anchors_world)


def test_a_scenario_file_round_trips_through_the_app_to_the_command_line(
    app: SamenApp, tmp_path, monkeypatch, capsys
) -> None:
    """Scenario file → the app (uploaded) → the scenario downloaded → `samen-viz plan
    --scenario`: the same Table 1 as the first file gives, to every digit, and the classic
    paths' times the app shows are in it (the app's optimal path is solved warm)."""
    from samen_viz.cli import main

    monkeypatch.setattr(app.exporter, "exports", tmp_path)
    monkeypatch.setattr(app.robot_tab, "_notify", lambda c, t, b, color: None)
    first = tmp_path / "mine.toml"
    first.write_text(
        'preset = "paper"\n[robot]\nmass = 2.5\nanchors = [[0, 0, 0], [9, 0, 0], [9, 11, 0], '
        "[0, 11, 0]]\n[move]\nstart = [4.5, 5.5, -0.1]\ngoal = [4.8, 5.2, -0.7]\neps = 0.08\n"
    )
    assert app.robot_tab._on_upload(first.read_bytes())
    assert app.wait_until(lambda: app.snapshot.case.scenario.eps == 0.08, 120)
    assert app.settle(120)
    app.robot_tab.download_scenario(None)
    (saved,) = tmp_path.glob("scenario-*.toml")
    tables = []
    for source in (first, saved):
        assert main(["plan", "--scenario", str(source)]) == 0
        tables.append(capsys.readouterr().out)
    assert tables[0] == tables[1]
    for name in ("brachistochrone", "linear"):  # timed, not solved: the app's digits exactly
        shown = f"{app.snapshot.plan.paths[name].time:.4f}"
        assert shown in tables[0] and shown in app.panel.table1.content, name
