"""The README's printed output is what the commands print today (no number typed by hand)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from samen_viz.cli import main

README = Path(__file__).resolve().parents[1] / "README.md"


def _blocks() -> list[str]:
    return re.findall(r"```text\n(.*?)```", README.read_text(), flags=re.S)


def _block_starting(*words: str) -> str:
    for block in _blocks():
        head = block.splitlines()[0]
        if all(w in head for w in words):
            return block
    raise AssertionError(f"the README has no output block whose header holds {words}")


def _printed(capsys, argv: list[str]) -> str:
    assert main(argv) == 0
    return capsys.readouterr().out


def test_the_plan_block_is_what_plan_prints(capsys: pytest.CaptureFixture[str]) -> None:
    """README's `samen-viz plan` block equals the command's output after its title line."""
    out = _printed(capsys, ["plan"]).splitlines()
    expected = "\n".join(out[2:]) + "\n"  # the block leaves out the title and the blank line
    assert _block_starting("path", "bead time") == expected, f"replace the block with:\n{expected}"


def test_the_track_block_is_what_track_prints(capsys: pytest.CaptureFixture[str]) -> None:
    """README's `samen-viz track` block equals the table the command prints."""
    out = _printed(capsys, ["track"]).splitlines()
    start = next(i for i, line in enumerate(out) if line.startswith("path"))
    table = out[start : out.index("", start)]
    expected = "\n".join(table) + "\n"
    assert _block_starting("path", "controller") == expected, f"replace the block with:\n{expected}"


def test_the_view_figures_are_the_apps_constants() -> None:
    """The pixel figures the README gives for the default view are the ones the app uses."""
    from samen_viz.app.view import MIN_SEPARATION_PX, SEPARATION_GOAL_PX

    text = " ".join(README.read_text().split())
    assert f"at least {SEPARATION_GOAL_PX:g} px from each other path" in text
    assert f"({MIN_SEPARATION_PX:g} px is the requirement" in text


def test_the_bench_table_is_made_from_the_recorded_bench_run() -> None:
    """The README's benchmark table is `bench_markdown` of assets/bench.json, the JSON of the
    last `samen-viz bench --browser --json` run (figures measured, not typed)."""
    import json

    from samen_viz.bench import bench_markdown

    recorded = json.loads((README.parent / "assets" / "bench.json").read_text())
    table = bench_markdown(recorded)
    assert table in README.read_text(), f"put this table in the README:\n{table}"


def test_the_race_rest_is_the_apps() -> None:
    """The README's race rest after a change is the race's REST_S."""
    from samen_viz.app.race import REST_S as RACE_REST_S

    text = " ".join(README.read_text().split())
    assert f"for {RACE_REST_S:g} s after it" in text


def test_the_atlas_summary_is_the_recorded_paper_preset_atlas() -> None:
    """The README's atlas summary is what `samen-viz atlas` prints for the atlas in
    assets/atlas-paper, whose summary is its own table's, computed for the paper preset's
    case on the grid the README names."""
    from samen_viz.atlas.spec import AtlasSpec
    from samen_viz.atlas.store import load_atlas
    from samen_viz.atlas.summary import summarize
    from samen_viz.present import atlas_summary_lines
    from samen_viz.study.case import Case

    atlas = load_atlas(README.parent / "assets" / "atlas-paper")
    assert atlas.record["summary"] == summarize(atlas.table)
    grid = atlas.record["inputs"]["grid"]
    spec = AtlasSpec.from_grid(Case(), tuple(grid))
    assert atlas.record["inputs"] == json_round_trip(spec.inputs())
    assert atlas.record["fingerprint"] == spec.fingerprint()
    assert f"on a {grid[0]} × {grid[1]} × {grid[2]} grid" in " ".join(README.read_text().split())
    expected = "\n".join(atlas_summary_lines(atlas.record["summary"])) + "\n"
    assert _block_starting("points planned and tracked") == expected, expected


def json_round_trip(obj: object) -> object:
    """As atlas.json holds it (tuples become lists)."""
    import json

    return json.loads(json.dumps(obj))


def test_the_atlas_bench_block_is_made_from_the_recorded_run() -> None:
    """The README's atlas figures are `format_atlas_bench` of assets/bench_atlas.json."""
    import json

    from samen_viz.bench.atlas import format_atlas_bench

    recorded = json.loads((README.parent / "assets" / "bench_atlas.json").read_text())
    expected = "\n".join(format_atlas_bench(recorded["atlas"])) + "\n"
    assert _block_starting("atlas,", "points") == expected, expected
