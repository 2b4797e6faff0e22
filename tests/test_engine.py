"""The app's engine without viser: what each change recomputes, and what it reuses."""

from __future__ import annotations

from samen_viz.app.engine import Engine
from samen_viz.control import PID
from samen_viz.study.case import Case


def test_each_change_recomputes_only_what_it_moves() -> None:
    """First: everything. ε: the optimal plan and tracking, the timed classic paths kept.
    Gains: tracking alone, the plan kept. Goal: everything again."""
    engine, case = Engine(), Case()
    first = engine.compute(case)
    assert set(first.compute_ms) == {"classic", "optimal", "track"} and first.generation == 1
    eps = engine.compute(case.replace(scenario=case.scenario.replace(eps=0.1)))
    assert set(eps.compute_ms) == {"optimal", "track"}
    assert eps.plan.paths["linear"].trajectory is first.plan.paths["linear"].trajectory
    assert eps.plan.paths["optimal"].time > first.plan.paths["optimal"].time
    gains = engine.compute(eps.case.replace(pid=PID(kp=3000.0)))
    assert set(gains.compute_ms) == {"track"} and gains.plan is eps.plan
    moved = engine.compute(
        gains.case.replace(scenario=gains.case.scenario.replace(goal=(5.3, 5.8, -0.55)))
    )
    assert set(moved.compute_ms) == {"classic", "optimal", "track"} and moved.generation == 4


def test_a_snapshot_knows_its_race() -> None:
    """Its trajectories are the plan's; one lap is the longest plus the settle time."""
    snap = Engine().compute(Case())
    longest = max(t.duration for t in snap.trajectories.values())
    assert snap.duration == longest + snap.case.sim.settle
    assert snap.run("optimal", "smc") is snap.track.run("optimal", "smc")
