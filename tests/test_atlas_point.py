"""One atlas point: the row holds what the planners and the simulation give for that case, and a
point that cannot be planned is a row with its reason."""

from __future__ import annotations

import numpy as np
import pytest

from samen_viz.atlas.point import COLUMNS, atlas_point
from samen_viz.checks.theorem2 import check_theorem2
from samen_viz.study.case import Case
from samen_viz.study.plan import plan_case
from samen_viz.study.track import track_case
from samen_viz.wrench import capacity_margin

CASE = Case()
COARSE = CASE.replace(scenario=CASE.scenario.replace(nodes=12))
START = CASE.scenario.start_world


def test_the_row_is_what_the_planner_and_the_simulation_give() -> None:
    """Every figure of a row against plan_case, the full Theorem 2 check and track_case."""
    goal = np.array([6.5, 4.0, -1.2])
    row = atlas_point(COARSE, 7, START, goal)
    assert set(row) == {c.name for c in COLUMNS}
    assert row["ok"] and row["code"] == "ok" and row["reason"] is None and row["index"] == 7
    case = COARSE.replace(scenario=COARSE.scenario.replace(goal=tuple(goal)))
    plan = plan_case(case)
    for name, path in plan.paths.items():
        assert row[f"{name}_ok"] is True and row[f"{name}_code"] == "ok"
        assert row[f"{name}_time_s"] == pytest.approx(path.time, rel=1e-9)
        assert row[f"{name}_cost_s"] == pytest.approx(path.cost, rel=1e-9)
    assert row["brachistochrone_bead_time_s"] == plan.paths["brachistochrone"].bead_time
    t_opt = plan.paths["optimal"].time
    for other in ("linear", "brachistochrone"):
        t = plan.paths[other].time
        assert row[f"saved_vs_{other}_s"] == pytest.approx(t - t_opt, rel=1e-9)
        assert row[f"saved_vs_{other}_rel"] == pytest.approx((t - t_opt) / t, rel=1e-9)
    full = check_theorem2(plan.optimal.trajectory, plan.cycloid, case.scenario.start, goal)
    assert row["theorem2_distance_m"] == pytest.approx(full.comparison.max_distance, rel=1e-12)
    assert row["theorem2_holds"] is full.comparison.is_brachistochrone
    report = track_case(case, plan)
    assert len(report.results) == 6
    for r in report.results:
        assert row[f"{r.path}_{r.controller}_mae_m"] == pytest.approx(r.metrics.mae, rel=1e-9)
        assert row[f"{r.path}_{r.controller}_sse_m2"] == pytest.approx(r.metrics.sse, rel=1e-9)
    assert row["goal_margin_N"] == pytest.approx(float(capacity_margin(CASE.scenario.robot, goal)))
    assert row["goal_static_feasible"] is True
    assert row["plan_ms"] + row["track_ms"] <= row["point_ms"]


def test_a_goal_the_robot_cannot_hang_at_is_a_row_with_the_reason() -> None:
    # by a side's middle, just under the anchors: two cables pull sideways, too flat to hold it
    goal = np.array([0.5, 6.0, -0.01])
    row = atlas_point(COARSE, 0, START, goal)
    assert not row["ok"] and "out of reach" in row["reason"] and row["code"] == "out_of_reach"
    assert row["goal_static_feasible"] is False and row["goal_margin_N"] < 0.0
    assert row["optimal_time_s"] is None and row["distance_m"] > 0.0


@pytest.mark.parametrize(
    ("goal", "match", "code"),
    [
        ((5.0, 6.0, -0.0504), "at least 0.001 m apart", "too_close"),
        ((5.0, 6.0, -3.5), "below the floor", "below_floor"),
        ((11.0, 6.0, -1.0), "outside the frame", "outside_frame"),
        ((5.0, 6.0, 0.5), "above the anchor plane", "above_anchors"),
    ],
)
def test_every_refused_point_keeps_its_row(goal, match, code) -> None:
    """A refused point is a row with its code and its reason."""
    row = atlas_point(COARSE, 3, START, goal)
    assert not row["ok"] and match in row["reason"] and row["code"] == code
    assert row["index"] == 3 and row["goal_x_m"] == goal[0]
    # the robot cannot hang outside the box, whatever the cables could do there
    assert row["goal_static_feasible"] is (match == "at least 0.001 m apart")


@pytest.mark.parametrize(
    "goal", [(10.01, 6.0, -1.0), (1e15, 6.0, -1.0), (5.0, 6.0, -1e300), (-1e200, 6.0, -1.0)]
)
def test_outside_the_box_the_margin_is_missing_near_and_far(goal) -> None:
    """Just outside the frame and far outside (where the cables' margin was +inf): no margin,
    not feasible; the point is still a row with its reason."""
    row = atlas_point(COARSE, 0, START, np.array(goal))
    assert row["goal_margin_N"] is None and row["goal_static_feasible"] is False
    assert not row["ok"] and row["reason"]
    assert row["distance_m"] is None or np.isfinite(row["distance_m"])


def test_just_inside_the_box_the_margin_is_given() -> None:
    row = atlas_point(COARSE, 0, START, np.array([9.99, 6.0, -1.0]))
    assert row["goal_margin_N"] is not None and np.isfinite(row["goal_margin_N"])


def test_a_goal_above_the_start_has_no_brachistochrone_and_no_verdict() -> None:
    start = np.array([4.0, 5.0, -1.5])
    row = atlas_point(COARSE, 0, start, np.array([4.5, 5.5, -0.6]))
    assert row["ok"]
    assert row["brachistochrone_ok"] is False and "descend" in row["brachistochrone_reason"]
    assert row["brachistochrone_code"] == "above_start"
    assert row["saved_vs_brachistochrone_s"] is None
    assert row["theorem2_holds"] is None and row["theorem2_reason"]
    assert row["linear_pid_mae_m"] > 0.0 and row["brachistochrone_pid_mae_m"] is None


def test_a_stadium_row_plans_below_the_lowest_anchor_and_refuses_above_it() -> None:
    """Towers of different heights: a goal under the lowest anchor is planned and tracked;
    one above it (below the higher towers) is a row with the code above_anchors."""
    from samen_viz.config import preset
    from samen_viz.study.case import case_for

    sc = preset("stadium").replace(nodes=20)
    case = case_for(sc)
    row = atlas_point(case, 0, sc.start, (70.0, 20.0, -20.0))
    assert row["ok"] and row["goal_static_feasible"] and row["goal_margin_N"] > 0
    row = atlas_point(case, 1, sc.start, (50.0, 35.0, 3.0))
    assert not row["ok"] and row["code"] == "above_anchors" and "lowest anchor" in row["reason"]
