"""The README's and docs/'s printed output is what the commands print today (no number typed
by hand), and the README stays a front door: short, its links alive, no timing typed in it."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from samen_viz.cli import main

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"


def _pages() -> list[Path]:
    """The README and every page under docs/."""
    return [README, *sorted(DOCS.glob("*.md"))]


def _text(page: str) -> str:
    """The text of README.md or of docs/<page>, whitespace folded to single spaces."""
    path = README if page == "README.md" else DOCS / page
    return " ".join(path.read_text(encoding="utf-8").split())


def _blocks(path: Path) -> list[str]:
    return re.findall(r"```text\n(.*?)```", path.read_text(encoding="utf-8"), flags=re.S)


def _block_starting(page: str, *words: str) -> str:
    """The one output block, in README.md or docs/<page>, whose header holds ``words``: a copy
    of it on another page would go untested, so there is none."""
    found = [
        (path, block)
        for path in _pages()
        for block in _blocks(path)
        if all(w in block.splitlines()[0] for w in words)
    ]
    where = [path.relative_to(ROOT).as_posix() for path, _ in found]
    expected = "README.md" if page == "README.md" else f"docs/{page}"
    assert where == [expected], (
        f"the block whose header holds {words} is in {where}, not {expected}"
    )
    return found[0][1]


def _printed(capsys, argv: list[str]) -> str:
    assert main(argv) == 0
    return capsys.readouterr().out


def test_the_plan_block_is_what_plan_prints(capsys: pytest.CaptureFixture[str]) -> None:
    """README's `samen-viz plan` block equals the command's output after its title line."""
    out = _printed(capsys, ["plan"]).splitlines()
    expected = "\n".join(out[2:]) + "\n"  # the block leaves out the title and the blank line
    assert _block_starting("README.md", "path", "bead time") == expected, (
        f"replace the block with:\n{expected}"
    )


def test_the_track_block_is_what_track_prints(capsys: pytest.CaptureFixture[str]) -> None:
    """docs/commands.md's `samen-viz track` block equals the table the command prints."""
    out = _printed(capsys, ["track"]).splitlines()
    start = next(i for i, line in enumerate(out) if line.startswith("path"))
    table = out[start : out.index("", start)]
    expected = "\n".join(table) + "\n"
    assert _block_starting("commands.md", "path", "controller") == expected, (
        f"replace the block with:\n{expected}"
    )


def test_the_shot_block_is_what_plan_prints(capsys: pytest.CaptureFixture[str]) -> None:
    """docs/commands.md's shot block is `plan` of that shot, title and notes included."""
    argv = ["plan", "--via", "5.1", "5.9", "-0.3", "--stop-at", "5.3", "5.7", "-0.6"]
    expected = _printed(capsys, [*argv, "--goal", "5.2", "5.8", "-0.8"])
    assert _block_starting("commands.md", "a shot through") == expected, (
        f"replace the block with:\n{expected}"
    )


def test_the_view_figures_are_the_apps_constants() -> None:
    """The pixel figures docs/app.md gives for the default view are the ones the app uses."""
    from samen_viz.app.view import MIN_SEPARATION_PX, SEPARATION_GOAL_PX

    text = _text("app.md")
    assert f"at least {SEPARATION_GOAL_PX:g} px from each other path" in text
    assert f"({MIN_SEPARATION_PX:g} px is the requirement" in text


def test_the_bench_table_is_made_from_the_recorded_bench_run() -> None:
    """docs/bench.md's benchmark table is `bench_markdown` of assets/bench.json, the JSON of the
    last `samen-viz bench --browser --json` run (figures measured, not typed)."""
    import json

    from samen_viz.bench import bench_markdown

    recorded = json.loads((ROOT / "assets" / "bench.json").read_text())
    table = bench_markdown(recorded)
    text = (DOCS / "bench.md").read_text(encoding="utf-8")
    assert table in text, f"put this table in docs/bench.md:\n{table}"


def test_the_bench_tables_targets_are_the_ones_the_bench_prints() -> None:
    """Each target docs/bench.md's table states is one `samen-viz bench` prints for the same run
    (one target, stated once: the bench's)."""
    import json

    from samen_viz.bench import bench_markdown
    from samen_viz.bench.runner import format_bench

    recorded = json.loads((ROOT / "assets" / "bench.json").read_text())
    printed = format_bench(recorded)
    for row in bench_markdown(recorded).splitlines()[2:]:
        label, target = row.split(" | ")[0].lstrip("| "), row.split(" | ")[-1].rstrip(" |")
        if target == "—" or target.endswith("asked"):
            continue
        assert f"target {target}" in printed or f"= {target}" in printed, (label, target)


def test_the_race_rest_is_the_apps() -> None:
    """docs/bench.md's race rest after a change is the race's REST_S."""
    from samen_viz.app.race import REST_S as RACE_REST_S

    text = _text("bench.md")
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

    atlas = load_atlas(ROOT / "assets" / "atlas-paper")
    assert atlas.record["summary"] == summarize(atlas.table)
    grid = atlas.record["inputs"]["grid"]
    spec = AtlasSpec.from_grid(Case(), tuple(grid))
    assert atlas.record["inputs"] == json_round_trip(spec.inputs())
    assert atlas.record["fingerprint"] == spec.fingerprint()
    assert f"of a {grid[0]} × {grid[1]} × {grid[2]} grid" in _text("README.md")
    expected = "\n".join(atlas_summary_lines(atlas.record["summary"])) + "\n"
    assert _block_starting("README.md", "points planned and tracked") == expected, expected


def json_round_trip(obj: object) -> object:
    """As atlas.json holds it (tuples become lists)."""
    import json

    return json.loads(json.dumps(obj))


def test_the_atlas_bench_block_is_made_from_the_recorded_run() -> None:
    """docs/bench.md's atlas figures are `format_atlas_bench` of assets/bench_atlas.json."""
    import json

    from samen_viz.bench.atlas import format_atlas_bench

    recorded = json.loads((ROOT / "assets" / "bench_atlas.json").read_text())
    expected = "\n".join(format_atlas_bench(recorded["atlas"])) + "\n"
    assert _block_starting("bench.md", "atlas,", "points") == expected, expected


def test_the_readme_fits_on_a_few_screens() -> None:
    """The README is the front door (STYLE.md): at most about 200 lines; the rest is in docs/."""
    assert len(README.read_text(encoding="utf-8").splitlines()) <= 200


def test_the_readme_types_no_timing() -> None:
    """Outside its generated output blocks the README states no time in s or ms: timings come
    from the tested blocks and from docs/bench.md."""
    prose = re.sub(r"```.*?```", "", README.read_text(encoding="utf-8"), flags=re.S)
    found = re.findall(r"\d[\d.,]*\s?(?:ms|s)\b", prose)
    assert not found, f"timings typed in the README: {found}"


def test_the_readmes_test_command_is_the_one_ci_runs() -> None:
    """The README's test command is exactly the last line .ci/run runs."""
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").strip().splitlines()[-1]
    assert ci == "python -m pytest -n 2"
    assert '```bash\npip install -e ".[test]" && python -m pytest -n 2\n```' in README.read_text()


def test_every_relative_link_leads_to_a_file_and_every_doc_is_linked() -> None:
    """Each relative link of the README and docs/ names a file that exists (a heading anchor,
    one of its headings), and the README links every page of docs/."""

    def anchors(path: Path) -> set[str]:
        heads = re.findall(r"^#+ (.*)$", path.read_text(encoding="utf-8"), flags=re.M)
        return {re.sub(r"[^\w\- ]", "", h.lower()).replace(" ", "-") for h in heads}

    for page in _pages():
        for target in re.findall(r"\]\(([^)]+)\)", page.read_text(encoding="utf-8")):
            if re.match(r"[a-z]+:", target):
                continue
            name, _, anchor = target.partition("#")
            dest = (page.parent / name).resolve() if name else page
            assert dest.exists(), f"{page.name}: {target}"
            if anchor and dest.suffix == ".md":
                assert anchor in anchors(dest), f"{page.name}: {target}"
    linked = set(re.findall(r"\(docs/([\w-]+\.md)", README.read_text(encoding="utf-8")))
    assert linked == {p.name for p in DOCS.glob("*.md")}
