"""The benchmark table of ``docs/bench.md``: :func:`bench_markdown` of a ``samen-viz bench
--json`` object (that table is made from ``assets/bench.json``; a test checks that it is, and
that each target it states is one ``samen-viz bench`` prints)."""

from __future__ import annotations

from samen_viz.bench.browser import DRAG_PERIOD_S, DRAG_S
from samen_viz.bench.suite import Figures

_FIRST = "the first release"

_TABLE_ROWS = (
    # (label, key of the median, key of the p90 or None, unit, target)
    ("warm re-plan, 60 nodes (server)", "replan_ms_median", "replan_ms_p90", "ms", "≤ 8 ms"),
    (
        "warm re-plan, derivatives compiled",
        "replan_native_ms_median",
        "replan_native_ms_p90",
        "ms",
        "≤ 8 ms",
    ),
    ("its 1 ms motion polished (server)", "polish_ms_median", "polish_ms_p90", "ms", "—"),
    (
        "five-point shot, spread: warm re-plan",
        "shot_spread_replan_ms_median",
        "shot_spread_replan_ms_p90",
        "ms",
        "—",
    ),
    ("… ÷ a move's warm re-plan, same loop", "shot_spread_ratio", None, "×", "≤ 5 ×"),
    (
        "five-point shot, close: warm re-plan",
        "shot_close_replan_ms_median",
        "shot_close_replan_ms_p90",
        "ms",
        "—",
    ),
    ("… ÷ a move's warm re-plan, same loop", "shot_close_ratio", None, "×", "≤ 5 ×"),
    (
        "five-point shot, flying through all: warm re-plan",
        "shot_flying_replan_ms_median",
        "shot_flying_replan_ms_p90",
        "ms",
        "—",
    ),
    ("… ÷ a move's warm re-plan, same loop", "shot_flying_ratio", None, "×", "≤ 5 ×"),
    ("five-point shot, flying through all: cold plan", "shot_flying_cold_ms", None, "ms", "—"),
    (
        "six tracking runs at 1 kHz (server)",
        "track_ms_median",
        "track_ms_p90",
        "ms",
        f"≤ 0.4 × {_FIRST}",
    ),
    (
        "ε slider step, server: Table 1 sent",
        "ui_plan_ms_median",
        "ui_plan_ms_p90",
        "ms",
        f"≤ 0.2 × {_FIRST}'s whole update",
    ),
    ("ε slider step, server: whole result", "ui_update_ms_median", "ui_update_ms_p90", "ms", "—"),
    (
        "goal moved 1 cm, server: Table 1 sent",
        "ui_plan_goal_ms_median",
        "ui_plan_goal_ms_p90",
        "ms",
        f"≤ 0.2 × {_FIRST}'s whole update",
    ),
    (
        "goal moved 1 cm, server: whole result",
        "ui_update_goal_ms_median",
        "ui_update_goal_ms_p90",
        "ms",
        "—",
    ),
    ("scripted gizmo drag (server): plans sent", "drag_plans_per_s_median", None, "/s", "≥ 15"),
    (
        "scripted gizmo drag: its end → last plan sent",
        "drag_last_after_end_ms_median",
        None,
        "ms",
        "≤ 2 × a 1 cm goal change's Table 1 sent",
    ),
    (
        "robot switch to a robot shown (server)",
        "switch_cached_ms_median",
        None,
        "ms",
        "≤ a 1 cm goal change",
    ),
    ("robot switch to a robot never shown", "switch_first_ms", None, "ms", "—"),
    ("ε slider step, in the page", "browser_eps_ms_median", "browser_eps_ms_p90", "ms", "—"),
    ("goal moved 1 cm, in the page", "browser_goal_ms_median", "browser_goal_ms_p90", "ms", "—"),
    (
        "2 s drag in the page: results drawn per second",
        "browser_drag_updates_per_s",
        None,
        "/s",
        "—",
    ),
    (
        "2 s drag in the page: last result after its end",
        "browser_drag_last_after_end_ms",
        None,
        "ms",
        "—",
    ),
    (
        "launch → first result, cached",
        "first_result_cached_s_median",
        "first_result_cached_s_p90",
        "s",
        f"≤ 0.5 × {_FIRST}",
    ),
    ("launch → first result, clean cache", "first_result_clean_s", None, "s", "—"),
    (
        "animation frame (server)",
        "animation_frame_ms_median",
        "animation_frame_ms_p90",
        "ms",
        "16.7 ms",
    ),
)


def bench_markdown(result: Figures) -> str:
    """The bench figures as docs/bench.md's Markdown table (rows the result has)."""

    def fmt(value: float, unit: str) -> str:
        if unit == "s":
            return f"{value:.2f} s"
        if unit == "×":
            return f"{value:.1f} ×"
        return f"{value:.1f} {unit}" if value < 100 else f"{value:.0f} {unit}"

    lines = ["| figure | median | p90 | target |", "|---|--:|--:|---|"]
    for label, key, p90, unit, target in _TABLE_ROWS:
        if key not in result:
            continue
        spread = fmt(result[p90], unit) if p90 and p90 in result else "—"
        lines.append(f"| {label} | {fmt(result[key], unit)} | {spread} | {target} |")
        if key == "browser_drag_updates_per_s" and "browser_drag_changes" in result:
            typed = result["browser_drag_changes"] / DRAG_S
            lines.append(
                f"| 2 s drag: goals typed per second | {fmt(typed, '/s')} | — | "
                f"{1 / DRAG_PERIOD_S:g} asked |"
            )
    return "\n".join(lines) + "\n"


__all__ = ["bench_markdown"]
