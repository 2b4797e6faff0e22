"""The answers of an atlas's summary (``atlas.json``) in words: ``samen-viz atlas`` and the
app's Atlas tab print these lines (no pyarrow here)."""

from __future__ import annotations

from typing import Any


def _share_text(share: dict[str, Any]) -> str:
    if not share["of"]:
        return "no point"
    return f"{share['count']} of {share['of']} points ({100 * share['fraction']:.0f} %)"


def atlas_summary_lines(summary: dict[str, Any]) -> list[str]:
    """The answers of an atlas in words (``samen-viz atlas``, the app's Atlas panel)."""
    lines = [
        f"{summary['planned']} of {summary['points']} points planned and tracked"
        + (f"; {summary['failed']} could not be" if summary["failed"] else ""),
        *(
            f"  {r['count']} × {r['code']} (e.g. {r['example']})"
            for r in summary.get("failure_codes", [])[:3]
        ),
        "the robot can hang at rest at the goal at "
        + _share_text(summary["goal_statically_feasible"]),
    ]
    others = (("linear", "the straight line"), ("brachistochrone", "the brachistochrone"))
    for other, label in others:
        sv = summary[f"saved_vs_{other}"]
        rel = sv["rel"]
        median = "" if rel["median"] is None else f"; median {100 * rel['median']:+.1f} %"
        lines.append(
            f"optimal vs {label}: faster by more than {100 * sv['threshold_rel']:g} % at "
            f"{_share_text(sv['saves_more_than_threshold'])}, slower at "
            f"{sv['slower']['count']}{median}"
        )
    th = summary["theorem2"]
    dist = th["distance_m"]["median"]
    far = "" if dist is None else f"; median largest distance {1e3 * dist:.1f} mm"
    lines.append(f"Theorem 2 (optimal = brachistochrone) holds at {_share_text(th['holds'])}{far}")
    lines.append(
        "sliding mode tracks the optimal path with a smaller MAE than PID at "
        + _share_text(summary["smc_tracks_optimal_better"])
    )
    return lines


__all__ = ["atlas_summary_lines"]
