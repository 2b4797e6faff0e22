"""What is shown: labels and colours once, tables whose cells hold the exact values and read at
a stated precision, verdicts in words."""

from __future__ import annotations

import pytest

from samen_viz.config import PATH_NAMES
from samen_viz.present import (
    PATH_STYLES,
    Cell,
    Column,
    Table,
    cycloid_fit_text,
    number,
    table1,
    table2,
    theorem2_verdict,
)
from samen_viz.study.case import Case
from samen_viz.study.track import track_case


@pytest.fixture(scope="module")
def planned(paper_plan):
    return paper_plan, track_case(Case(), paper_plan)


def test_every_path_has_a_label_and_a_colour() -> None:
    """In PATH_NAMES order; hex and RGB are the same colour."""
    assert tuple(PATH_STYLES) == PATH_NAMES
    for s in PATH_STYLES.values():
        assert "#{:02x}{:02x}{:02x}".format(*s.rgb) == s.color


def test_numbers_read_at_their_precision_and_keep_their_value() -> None:
    """number() keeps the SI value; its text is scaled and rounded; none is a dash."""
    c = number(0.000193, 3, 1e3)
    assert c.value == 0.000193 and c.text == "0.193"
    assert number(3.1e-5, 3, 1e6, style="g").text == "31"
    assert number(None, 4) == Cell(None, "—")


def test_table_1_holds_the_plan(planned) -> None:
    """Its values are the plan's own (full precision); its text rounds to 0.1 ms."""
    plan, _ = planned
    t = table1(plan)
    records = {r["path"]: r for r in t.records()}
    for name, p in plan.paths.items():
        assert records[name]["robot_time_s"] == p.time and records[name]["cost"] == p.cost
    row = t.rows[0]
    assert (
        row["path"].text == "optimal"
        and row["robot_time_s"].text == f"{plan.paths['optimal'].time:.4f}"
    )
    assert "Table 1" in t.title and "Eq. (2.20)" in t.notes[0]


def test_table_2_names_its_units_and_its_saturation_tolerance(planned) -> None:
    """Errors in mm, SSE in m², saturation in %, and the tolerance in the notes."""
    _, report = planned
    t = table2(report)
    headers = [c.header for c in t.columns]
    assert "MAE [mm]" in headers and "SSE [mm²]" in headers and "saturated [%]" in headers
    assert "0.1 N" in t.notes[-1]
    mae = t.rows[0]["mae_m"]
    assert mae.value == report.results[0].metrics.mae and mae.text == f"{1e3 * mae.value:.3f}"


def test_text_and_markdown_layouts_keep_columns_apart() -> None:
    """Fixed-width text pads every column; Markdown has one cell per column."""
    t = Table(
        "t",
        (Column("a", "alpha", numeric=False), Column("b", "b [s]")),
        (
            {"a": Cell("x", "x"), "b": Cell(1.0, "1.0000")},
            {"a": Cell("yy", "yy"), "b": Cell(2.0, "22.0000")},
        ),
    )
    lines = t.text().splitlines()
    assert (
        lines[0] == "alpha    b [s]"
        and lines[1] == "x       1.0000"
        and lines[2] == "yy     22.0000"
    )
    assert t.markdown().splitlines()[1] == "|:--|--:|"
    assert [c.key for c in t.select("b").columns] == ["b"]


def test_the_verdict_says_what_the_numbers_say(planned) -> None:
    """The paper preset: does not hold, with the distance and tolerance of the check."""
    plan, _ = planned
    c = plan.theorem2.comparison
    verdict = theorem2_verdict(plan)
    assert "does not hold" in verdict and f"{1e3 * c.max_distance:.1f} mm" in verdict
    assert f"r = {plan.theorem2.fit.r:.4f} m" in cycloid_fit_text(plan)
