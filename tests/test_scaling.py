"""Dimensional analysis: a robot scaled by k in length and √k in speed, with the same mass,
drums and torques, is the same robot on a clock √k slower — every time and every J scales
by exactly √k."""

from __future__ import annotations

import dataclasses

import pytest

from samen_viz.config import Scenario, preset
from samen_viz.study.case import Case
from samen_viz.study.plan import plan_case

K = 4.0
"""Length scale; times and J scale by √K = 2."""


def _scaled(sc: Scenario, k: float) -> Scenario:
    """Anchors, floor, start and goal × k; v_max × √k; mass, drums and torques kept. With
    g fixed, accelerations are unchanged: ṡ² × k, so t × √k; the tensions are the same at the
    same fraction of the motion, so ∫ τ² dt × √k, and J = t + ε² ∫ τ² dt × √k too."""
    rb = sc.robot
    robot = dataclasses.replace(
        rb,
        anchors=tuple(tuple(k * x for x in a) for a in rb.anchors),
        floor_z=k * rb.floor_z,
        v_max=k**0.5 * rb.v_max,
    )
    return sc.replace(
        robot=robot,
        start=tuple(k * x for x in sc.start),
        goal=tuple(k * x for x in sc.goal),
    )


@pytest.fixture(scope="module")
def plans():
    sc = preset("paper")
    return plan_case(Case(sc), theorem2=False), plan_case(Case(_scaled(sc, K)), theorem2=False)


@pytest.mark.parametrize("name", ["brachistochrone", "linear"])
def test_bead_and_robot_times_scale_by_root_k(plans, name: str) -> None:
    """The bead time and the robot-feasible time of each classic path × 2, to 1e-9."""
    base, big = (p.paths[name] for p in plans)
    assert big.bead_time == pytest.approx(2.0 * base.bead_time, rel=1e-9)
    assert big.time == pytest.approx(2.0 * base.time, rel=1e-9)


def test_optimal_time_and_cost_scale_by_root_k_to_the_solvers_tolerance(plans) -> None:
    """The optimal path's t_f, its NLP's J and its exported J × 2 — to IPOPT's accuracy, not
    to rounding: the transcription is solved in SI units, and IPOPT's stopping test is not
    invariant under the change of units (t_f agrees to 2e-6, the NLP's J to 6e-8, the J of
    the 1 ms samples to 1e-5 relative)."""
    base, big = (p.paths["optimal"] for p in plans)
    assert big.time == pytest.approx(2.0 * base.time, rel=1e-5)
    assert big.optimal.nlp_cost == pytest.approx(2.0 * base.optimal.nlp_cost, rel=1e-6)
    assert big.cost == pytest.approx(2.0 * base.cost, abs=5e-5)


@pytest.mark.parametrize("name", ["brachistochrone", "linear"])
def test_every_classic_paths_cost_scales_by_root_k(plans, name: str) -> None:
    """J at the same ε × 2, to 1e-5: the classic paths' J is integrated over their own
    timing's segments, which scale with the robot (the 1 ms samples do not)."""
    base, big = (p.paths[name] for p in plans)
    assert big.cost == pytest.approx(2.0 * base.cost, abs=1e-5)
