"""The atlas summary counts what its table says, on a table whose answers are known."""

from __future__ import annotations

import pyarrow as pa
import pytest

from samen_viz.atlas.point import empty_row
from samen_viz.atlas.store import SCHEMA
from samen_viz.atlas.summary import summarize
from samen_viz.present import atlas_summary_lines


def _table() -> pa.Table:
    rows = []
    # (ok, saved vs line, saved vs brachistochrone, Theorem 2, PID MAE, SMC MAE)
    cases = [
        (True, 0.20, 0.30, False, 2e-3, 1e-3),
        (True, 0.005, None, None, 1e-3, 2e-3),
        (True, -0.10, 0.02, True, 3e-3, 1e-3),
        (False, None, None, None, None, None),
    ]
    for i, (ok, line, brach, holds, pid, smc) in enumerate(cases):
        row = empty_row(i, (5, 6, -0.05), (5, 6, -1.0 - i))
        row |= {
            "ok": ok,
            "code": "ok" if ok else "out_of_reach",
            "reason": None if ok else "the goal is out of reach",
            "goal_static_feasible": ok,
            "goal_margin_N": 10.0 if ok else -2.0,
            "saved_vs_linear_rel": line,
            "saved_vs_brachistochrone_rel": brach,
            "theorem2_holds": holds,
            "theorem2_distance_m": None if holds is None else (0.001 if holds else 0.5),
            "optimal_pid_mae_m": pid,
            "optimal_smc_mae_m": smc,
        }
        rows.append(row)
    return pa.Table.from_pylist(rows, schema=SCHEMA)


def test_the_summary_counts_only_where_a_figure_is_defined() -> None:
    s = summarize(_table())
    assert (s["points"], s["planned"], s["failed"]) == (4, 3, 1)
    assert s["failure_codes"] == [
        {"code": "out_of_reach", "count": 1, "example": "the goal is out of reach"}
    ]
    assert s["goal_statically_feasible"] == {"count": 3, "of": 4, "fraction": 0.75}
    line = s["saved_vs_linear"]
    assert (
        line["saves_more_than_threshold"]["count"] == 1
        and line["saves_more_than_threshold"]["of"] == 3
    )
    assert line["slower"]["count"] == 1
    assert line["rel"]["median"] == pytest.approx(0.005)
    brach = s["saved_vs_brachistochrone"]
    assert brach["saves_more_than_threshold"] == {"count": 2, "of": 2, "fraction": 1.0}
    assert s["theorem2"]["holds"] == {"count": 1, "of": 2, "fraction": 0.5}
    assert s["theorem2"]["distance_m"]["min"] == pytest.approx(0.001)
    assert s["smc_tracks_optimal_better"] == {"count": 2, "of": 3, "fraction": 2 / 3}
    assert s["goal_margin_N"]["min"] == -2.0


def test_the_summary_in_words() -> None:
    text = "\n".join(atlas_summary_lines(summarize(_table())))
    assert "3 of 4 points planned and tracked; 1 could not be" in text
    assert "faster by more than 1 % at 1 of 3 points (33 %), slower at 1" in text
    assert "Theorem 2 (optimal = brachistochrone) holds at 1 of 2 points (50 %)" in text


def test_failures_are_counted_by_code_not_by_their_words() -> None:
    """Reasons that differ only in their coordinates are one code with its count; a path's
    codes are counted over the points planned; a row without a code counts as internal."""
    rows = []
    for i, (ok, code, brach) in enumerate(
        [
            (False, "out_of_reach", None),
            (False, "out_of_reach", None),
            (False, "too_close", None),
            (False, None, None),
            (True, "ok", "above_start"),
            (True, "ok", "above_start"),
            (True, "ok", "ok"),
        ]
    ):
        row = empty_row(i, (5, 6, -0.05), (5, 6, -1.0 - i / 10))
        row |= {"ok": ok, "code": code, "reason": None if ok else f"goal ({i}, 6, -1) m is bad"}
        if ok:
            for p in ("optimal", "linear", "brachistochrone"):
                good = p != "brachistochrone" or brach == "ok"
                row |= {f"{p}_ok": good, f"{p}_code": "ok" if good else brach}
                row[f"{p}_reason"] = None if good else f"the goal is {i} m above the start"
        rows.append(row)
    s = summarize(pa.Table.from_pylist(rows, schema=SCHEMA))
    assert [(r["code"], r["count"]) for r in s["failure_codes"]] == [
        ("out_of_reach", 2),
        ("too_close", 1),
        ("internal", 1),
    ]
    assert s["failure_codes"][0]["example"] == "goal (0, 6, -1) m is bad"
    assert s["path_codes"]["brachistochrone"] == [
        {"code": "above_start", "count": 2, "example": "the goal is 4 m above the start"}
    ]
    assert s["path_codes"]["optimal"] == []
    assert "2 × out_of_reach (e.g. goal (0, 6, -1) m is bad)" in atlas_summary_lines(s)[1]
