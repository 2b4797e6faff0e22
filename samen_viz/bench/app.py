"""The app's own benchmark, in-process: from a GUI change to its Table 1 sent (the plan
stage) and to plan, tracking, tables, plots and scene handles set, with the 60 fps animation
running (``samen-viz bench`` calls it).

It reads only the app's :class:`~samen_viz.app.probe.Probe` and its public methods and panel
handles; viser is imported when it runs, not when this module is.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable
from typing import Any

from samen_viz.bench.drag import drag_lines, scripted_drag
from samen_viz.bench.suite import BenchOptions, Figures, Progress, Suite, spread

SETTLE_S = 2.0
"""How long the animation runs undisturbed before its frame times are read [s]."""

SWITCH_TO = "lab"
"""The robot the app is switched to and back from (a preset of another size and mass)."""


def bench_app(
    updates: int,
    advance: Callable[[str], None] = lambda what: None,
    drags: int = 3,
    switches: int = 4,
) -> Figures:
    """An ε slider dragged a step at a time, then the goal moved 1 cm at a time, then
    ``drags`` scripted gizmo drags (:func:`~samen_viz.bench.drag.scripted_drag`), then
    ``switches`` robot switches in the Robot tab (paper → lab → paper …), in the app as
    ``samen-viz serve`` runs it (its planner's derivatives compiled once the first result is
    out; ``ui_derivatives`` says how that went).

    Returns:
        Medians and 90th percentiles of both latencies and of the animation's frame time
        [ms]; the drags' medians; the first switch (to a robot never shown: its NLP built) and
        the median of the others (to a robot shown before), from the change to the new
        robot's tables shown [ms].
    """
    from samen_viz.app.inputs import format_point
    from samen_viz.app.server import SamenApp

    app = SamenApp(port=0, compile_nlp=True)  # as `samen-viz serve` runs it
    try:
        app.wait_for(1, 120)
        # the served app compiles the planner's derivatives (or loads them from the private
        # cache) a few seconds after its first result: time the app a user then has
        app.warmup.done.wait(300)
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
        time.sleep(SETTLE_S)  # a benchmark, not a test: let the animation run undisturbed
        frames = list(app.probe.frame_ms)[5:]
        dragged = []
        for _ in range(drags):
            dragged.append(scripted_drag(app))
            app.settle(60)
            advance("gizmo drag")
        switch_ms = []
        for i in range(switches):
            gen = app.snapshot.generation
            app.robot_tab.preset.value = SWITCH_TO if i % 2 == 0 else "paper"
            app.wait_for(gen + 1, 300)
            switch_ms.append(app.probe.latencies_ms[-1])
            app.settle(60)
            advance("robot switch")
    finally:
        app.stop()
    drag: dict[str, Any] = {
        # NaN (a drag's last plan never came) wins: that figure is then not met
        f"{k}_median": (
            math.nan
            if any(math.isnan(d[k]) for d in dragged)
            else statistics.median(d[k] for d in dragged)
        )
        for k in dragged[0]
        if k != "drag_missed"
    }
    missed = [d["drag_missed"] for d in dragged if "drag_missed" in d]
    if missed:  # a drag whose last goal's plan never came: what came instead
        drag["drag_missed"] = missed
    return (
        {"ui_derivatives": app.warmup.note}
        | drag
        | {
            "switch_first_ms": switch_ms[0],
            "switch_cached_ms_median": statistics.median(switch_ms[1:]),
        }
        | (
            spread("animation_frame_ms", frames)
            | spread("ui_update_ms", eps_ms)
            | spread("ui_update_goal_ms", goal_ms)
            | spread("ui_plan_ms", eps_plan_ms)
            | spread("ui_plan_goal_ms", goal_plan_ms)
        )
    )


def _lines(r: dict[str, Any]) -> list[str]:
    nan = float("nan")
    return [
        "app in-process, GUI change → Table 1 sent (the plan) / whole result set (medians)",
        f"  ε slider step         {r.get('ui_plan_ms_median', nan):8.1f} ms   "
        f"(target ≤ 0.2 × the first release's whole update) / "
        f"{r['ui_update_ms_median']:.1f} ms; "
        f"p90 {r.get('ui_plan_ms_p90', nan):.1f} / {r['ui_update_ms_p90']:.1f} ms",
        f"  goal moved 1 cm       {r.get('ui_plan_goal_ms_median', nan):8.1f} ms"
        f"   (target ≤ 0.2 × the first release's whole update) / "
        f"{r['ui_update_goal_ms_median']:.1f} ms; "
        f"p90 {r.get('ui_plan_goal_ms_p90', nan):.1f} / {r['ui_update_goal_ms_p90']:.1f} ms",
        f"  animation frame       {r['animation_frame_ms_median']:8.1f} ms   "
        f"(60 fps = 16.7 ms); p90 {r['animation_frame_ms_p90']:.1f} ms",
        *drag_lines(r),
        f"  robot switch, cached  {r.get('switch_cached_ms_median', nan):8.1f} ms   "
        f"(target ≤ a 1 cm goal change); to a robot never shown "
        f"{r.get('switch_first_ms', nan):.0f} ms",
    ]


def _run(o: BenchOptions, progress: Progress) -> Figures:
    return bench_app(o.ui_updates, progress.advance, o.drags, o.switches)


def _steps(o: BenchOptions) -> int:
    return 2 * o.ui_updates + o.drags + o.switches if o.ui_updates > 0 else 0


APP = Suite("app", _steps, _run, _lines, "ui_update_ms_median")
"""The app in-process: GUI change to result, and the animation's frame time."""


__all__ = ["APP", "SETTLE_S", "bench_app"]
