"""The app's own benchmark, in-process: from a GUI change to its Table 1 sent (the plan
stage) and to plan, tracking, tables, plots and scene handles set, with the 60 fps animation
running (``samen-viz bench`` calls it)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from samen_viz.app.inputs import format_point
from samen_viz.app.server import SamenApp


def bench_app(updates: int, advance: Callable[[str], None] = lambda what: None) -> dict[str, Any]:
    """An ε slider dragged a step at a time, then the goal moved 1 cm at a time.

    Returns:
        Medians and 90th percentiles of both latencies and of the animation's frame time [ms].
    """
    app = SamenApp(port=0)
    try:
        app.wait_for(1, 120)
        eps_ms, goal_ms, eps_plan_ms, goal_plan_ms = [], [], [], []
        for i in range(updates):
            gen = app.snapshot.generation
            app.panel.eps.value = round(0.05 + 0.005 * (1 + i % 10), 3)
            app.wait_for(gen + 1, 60)
            eps_ms.append(app.probe.latencies_ms[-1])
            eps_plan_ms.append(app.probe.plan_latencies_ms[-1])
            advance("ε slider")
        app.panel.eps.value = 0.05
        app.settle(60)
        goal = app.snapshot.case.scenario.goal
        for i in range(updates):
            gen = app.snapshot.generation
            app.panel.goal.value = format_point((goal[0] + 0.01 * (i + 1), goal[1], goal[2]))
            app.wait_for(gen + 1, 60)
            goal_ms.append(app.probe.latencies_ms[-1])
            goal_plan_ms.append(app.probe.plan_latencies_ms[-1])
            advance("goal")
        time.sleep(2.0)  # a benchmark, not a test: let the animation run undisturbed
        frames = list(app.probe.frame_ms)[5:]
    finally:
        app.stop()
    return {
        "animation_frame_ms_median": statistics.median(frames),
        "animation_frame_ms_p90": float(np.percentile(frames, 90)),
        "ui_update_ms_median": statistics.median(eps_ms),
        "ui_update_ms_p90": float(np.percentile(eps_ms, 90)),
        "ui_update_goal_ms_median": statistics.median(goal_ms),
        "ui_update_goal_ms_p90": float(np.percentile(goal_ms, 90)),
        "ui_plan_ms_median": statistics.median(eps_plan_ms),
        "ui_plan_ms_p90": float(np.percentile(eps_plan_ms, 90)),
        "ui_plan_goal_ms_median": statistics.median(goal_plan_ms),
        "ui_plan_goal_ms_p90": float(np.percentile(goal_plan_ms, 90)),
    }


__all__ = ["bench_app"]
