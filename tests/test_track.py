"""Tracking a plan: every path by both controllers, the case's settings in the JSON."""

from __future__ import annotations

import numpy as np
import pytest

from samen_viz.control import PID
from samen_viz.errors import InvalidParameterError
from samen_viz.study.case import Case
from samen_viz.study.plan import plan_case
from samen_viz.study.track import track_case


@pytest.fixture(scope="module")
def plan(paper_plan):
    return paper_plan


def test_six_runs_in_table_2_order(plan) -> None:
    """Three paths × two controllers, each run's MAE the mean of its own errors (3.1)."""
    report = track_case(Case(), plan)
    assert [(r.path, r.controller) for r in report.results] == [
        (p, c) for p in ("optimal", "brachistochrone", "linear") for c in ("pid", "smc")
    ]
    for r in report.results:
        assert r.metrics.mae == pytest.approx(float(np.mean(r.error)), rel=1e-12)
    assert report.run("linear", "smc") is report.results[-1]


def test_the_case_reaches_the_simulation_and_the_json(plan) -> None:
    """A softer PID tracks worse; its gains and the plant are in the JSON settings."""
    soft = Case(pid=PID(kp=2000.0))
    a, b = track_case(Case(), plan, ("linear",)), track_case(soft, plan, ("linear",))
    assert b.run("linear", "pid").metrics.mae > a.run("linear", "pid").metrics.mae
    s = b.to_dict()["settings"]
    assert s["controllers"]["pid"]["kp_N_per_m"] == 2000.0 and s["wind_N"] == [2.0, 0.0, 0.0]
    assert s["saturation_tol_N"] == 0.1


def test_unknown_and_missing_paths(plan) -> None:
    """An unknown name is a typed error; a path without a trajectory is skipped with why."""
    with pytest.raises(InvalidParameterError, match="unknown path 'spiral'"):
        track_case(Case(), plan, ("spiral",))
    up = Case(Case().scenario.replace(goal=(5.0, 6.5, -0.03)))
    report = track_case(up, plan_case(up), ("brachistochrone", "linear"))
    assert "above the start" in report.skipped["brachistochrone"]
    assert {r.path for r in report.results} == {"linear"}


@pytest.mark.parametrize("name", ["lab", "stadium"])
def test_each_preset_tracks_with_gains_scaled_to_its_payload(name: str) -> None:
    """The default gains and disturbance are made for the 2 kg camera; scaled to the
    preset's payload (case_for) both controllers track every path of the 300 g bench and of
    the 20 kg stadium camera, to the end at rest within millimetres."""
    from samen_viz.config import preset
    from samen_viz.study.case import case_for

    case = case_for(preset(name))
    report = track_case(case, plan_case(case, theorem2=False))
    assert len(report.results) == 6
    for r in report.results:
        assert r.metrics.final_error < 5e-3, (r.path, r.controller)
        assert r.metrics.saturated_fraction < 0.5


def test_the_paper_case_is_its_own_scaled_case() -> None:
    """At the 2 kg camera case_for gives the defaults themselves."""
    from samen_viz.study.case import case_for

    assert case_for(Case().scenario) == Case()
