"""The benchmark table of ``docs/bench.md``: :func:`bench_markdown` of a ``samen-viz bench
--json`` object (that table is made from ``assets/bench.json``; a test checks that it is, and
that each target it states is one ``samen-viz bench`` prints)."""

from __future__ import annotations

from samen_viz.bench.browser import DRAG_PERIOD_S, DRAG_S
from samen_viz.bench.suite import Figures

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
    (
        "six tracking runs at 1 kHz (server)",
        "track_ms_median",
        "track_ms_p90",
        "ms",
        "≤ 30 ms",
    ),
    ("ε slider step, server: Table 1 sent", "ui_plan_ms_median", "ui_plan_ms_p90", "ms", "≤ 40 ms"),
    ("ε slider step, server: whole result", "ui_update_ms_median", "ui_update_ms_p90", "ms", "—"),
    (
        "goal moved 1 cm, server: Table 1 sent",
        "ui_plan_goal_ms_median",
        "ui_plan_goal_ms_p90",
        "ms",
        "≤ 50 ms",
    ),
    (
        "goal moved 1 cm, server: whole result",
        "ui_update_goal_ms_median",
        "ui_update_goal_ms_p90",
        "ms",
        "—",
    ),
    (
        "ε slider step, in the page",
        "browser_eps_ms_median",
        "browser_eps_ms_p90",
        "ms",
        "≤ 100 ms",
    ),
    (
        "goal moved 1 cm, in the page",
        "browser_goal_ms_median",
        "browser_goal_ms_p90",
        "ms",
        "≤ 120 ms",
    ),
    ("2 s drag: results drawn per second", "browser_drag_updates_per_s", None, "/s", "≥ 8"),
    (
        "2 s drag: last result after its end",
        "browser_drag_last_after_end_ms",
        None,
        "ms",
        "≤ 150 ms",
    ),
    (
        "launch → first result, cached",
        "first_result_cached_s_median",
        "first_result_cached_s_p90",
        "s",
        "≤ 2 s",
    ),
    ("launch → first result, clean cache", "first_result_clean_s", None, "s", "≤ 6 s"),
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
