"""A scripted gizmo drag through the server, as a browser's drag reaches it: a raw page
(:mod:`~samen_viz.bench.rawpage`, viser's protocol spoken directly) sends a drag start, a
new goal every 20 ms for 2 s, and the drag's end — the messages a page sends while its goal
gizmo is dragged — to the app as
``samen-viz serve`` runs it. No browser: what is timed is the server's side, from the
messages' arrival to each plan's Table 1 sent (``Probe.plans_sent``).

Figures: plans published per second of the drag, and how long after the drag's last message
the plan of its last goal went out (the issue's target: within 2 × a single goal change).
"""

from __future__ import annotations

import logging
import time
from typing import Any

from samen_viz.bench.rawpage import RawPage

log = logging.getLogger(__name__)

DRAG_S = 2.0
"""How long the drag lasts [s]."""

EVERY_S = 0.02
"""The time between two of the drag's goals [s] (a browser reports a moving gizmo at its
frame rate: 50 Hz here)."""

STEP_M = 0.002
"""How far the goal moves between two of the drag's messages [m] (10 cm/s over 2 s: a slow,
careful drag)."""

LAST_WAIT_S = 30.0
"""How long the bench waits for the last goal's plan after the drag's end [s]."""


def scripted_drag(app: Any, name: str = "goal") -> dict[str, float]:
    """Drag gizmo ``name`` of a running :class:`~samen_viz.app.server.SamenApp` (its first
    result out) along +x for :data:`DRAG_S`, one message every :data:`EVERY_S`.

    Returns:
        ``drag_goals`` (messages sent), ``drag_plans`` (plans sent while the drag lasted),
        ``drag_plans_per_s``, ``drag_last_after_end_ms`` (drag's end to the last goal's
        plan sent; NaN if it never came within :data:`LAST_WAIT_S`, and then
        ``drag_missed``: what came instead, in words).
    """
    from viser import _messages as vm

    page = RawPage(app.server.get_port())
    try:
        page.camera(width=796)  # the canvas of a 1280 × 720 window
        deadline = time.monotonic() + 30
        while not app.server.get_clients() and time.monotonic() < deadline:
            time.sleep(0.01)
        app.settle(60)
        node = f"/gizmos/{name}"
        start = app.snapshot.case.scenario
        x0, y0, z0 = start.goal_world if name == "goal" else start.start_world
        # the probe keeps only its latest plans: this drag's are told by their time, not by
        # their place in its list
        t_begin = time.monotonic()
        page.send(vm.TransformControlsDragStartMessage(name=node))
        t_start = time.monotonic()
        goals = round(DRAG_S / EVERY_S)
        last: tuple[float, float, float] = (x0, y0, z0)
        for k in range(1, goals + 1):
            time.sleep(max(0.0, t_start + k * EVERY_S - time.monotonic()))
            last = (round(x0 + STEP_M * k, 3), y0, z0)
            page.send(vm.TransformControlsUpdateMessage(node, (1.0, 0.0, 0.0, 0.0), last))
        page.send(vm.TransformControlsDragEndMessage(name=node))
        t_end = time.monotonic()

        def this_drag() -> list[tuple[float, tuple[float, ...]]]:
            return [(t, goal) for t, goal in list(app.probe.plans_sent) if t >= t_begin]

        def last_sent() -> float | None:
            for t, goal in this_drag():
                if all(abs(a - b) < 5e-4 for a, b in zip(goal, last, strict=True)):
                    return t
            return None

        while (t_last := last_sent()) is None and time.monotonic() < t_end + LAST_WAIT_S:
            time.sleep(0.005)
        sent = this_drag()
        during = sum(1 for t, _ in sent if t_start <= t <= t_end)
        missed = {}
        if t_last is None:  # say what came instead (a bench, not a test: it reports)
            shown = app.snapshot.case.scenario.goal_world if app.snapshot else None
            why = (
                f"no plan of the last goal {last} within {LAST_WAIT_S:g} s; last sent "
                f"{[g for _, g in sent[-3:]]}, shown {None if shown is None else tuple(shown)}, "
                f"refusals {app.errors[-2:]}"
            )
            log.warning("drag: %s", why)
            missed = {"drag_missed": why}
        return missed | {
            "drag_goals": float(goals),
            "drag_plans": float(during),
            "drag_plans_per_s": during / (t_end - t_start),
            "drag_last_after_end_ms": (
                float("nan") if t_last is None else 1e3 * max(0.0, t_last - t_end)
            ),
        }
    finally:
        page.close()


def drag_lines(r: dict[str, Any]) -> list[str]:
    """The drag's figures as the bench prints them (the app suite's lines)."""
    nan = float("nan")
    return [
        f"  scripted gizmo drag   {r.get('drag_plans_per_s_median', nan):8.1f} plans sent/s "
        f"(target ≥ 15); {DRAG_S:.0f} s, a goal every {1e3 * EVERY_S:.0f} ms, "
        f"{r.get('drag_plans_median', nan):.0f} plans sent",
        f"  drag's end → last plan{r.get('drag_last_after_end_ms_median', nan):8.1f} ms   "
        "(target ≤ 2 × a 1 cm goal change's Table 1 sent)",
    ]


__all__ = ["DRAG_S", "EVERY_S", "drag_lines", "scripted_drag"]
