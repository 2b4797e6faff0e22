"""The benchmark runs and reports every documented figure (its numbers are not judged)."""

from __future__ import annotations

import json

from tqdm import tqdm

from samen_viz.bench import format_bench, run_bench
from samen_viz.cli import main


def test_bench_reports_the_documented_keys() -> None:
    """A short run has the JSON keys of `samen-viz bench --json`, with sane values."""
    quiet = lambda total, label: tqdm(total=total, disable=True)  # noqa: E731
    out = run_bench(
        nodes=20,
        replans=3,
        scaling_nodes=(20, 30),
        repeats=1,
        track_repeats=2,
        ui_updates=0,
        peer_nodes=0,  # the SLSQP comparison takes seconds: test_peer checks it
        kernel_cache=False,  # two fresh processes: test_native checks the cache
        compile_nlp=False,  # a minute of compiling: test_optimal checks compiled re-plans
        progress=quiet,
    )
    for key in (
        "replan_ms_median",
        "replan_ms_p90",
        "cold_build_ms",
        "nodes",
        "scaling",
        "track_ms_median",
    ):
        assert key in out
    assert out["nodes"] == 20
    assert 0 < out["replan_ms_median"] <= out["replan_ms_p90"]
    assert [row["nodes"] for row in out["scaling"]] == [20, 30]
    assert all(row["solve_ms"] > 0 for row in out["scaling"])
    assert "warm re-plan median" in format_bench(out)
    json.dumps(out)  # serializable as is


def test_bench_rejects_a_bad_node_count(capsys) -> None:
    """`samen-viz bench --nodes 3` exits 2 with an error naming the limit."""
    assert main(["bench", "--nodes", "3"]) == 2
    assert "nodes must be from 10 to 240, got 3" in capsys.readouterr().err


def test_the_browser_bench_says_what_it_needs_without_chromium(monkeypatch) -> None:
    """Without a Chromium on the PATH, `bench --browser` stops with an error naming the
    package to install, before starting any server."""
    import shutil

    import pytest

    from samen_viz.app.bench_browser import bench_browser
    from samen_viz.app.browser import BrowserError

    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(BrowserError, match="apt-get install -y chromium"):
        bench_browser(steps=1, launches=1, clean=False)


def test_the_peer_comparison_stops_at_its_time_cap_and_says_so() -> None:
    """SLSQP on the planner's NLP stops at the cap, reports it, and has moved its progress
    line (one call an iteration)."""
    from samen_viz.checks.peer import solve_with_slsqp
    from samen_viz.config import preset
    from samen_viz.planning.optimal import OptimalPlanner
    from samen_viz.study.case import Case
    from samen_viz.study.plan import plan_case

    sc = preset("paper").replace(nodes=10)
    seed = plan_case(Case(sc), optimal=False).paths["linear"].trajectory
    seen: list[int] = []
    res = solve_with_slsqp(
        OptimalPlanner(sc.robot, 10),
        sc.start_world,
        sc.goal_world,
        sc.eps,
        seed,
        time_cap_s=0.0,
        on_iteration=lambda k, s: seen.append(k),
    )
    assert seen == [1] and res.iterations <= 2
    assert res.message == "stopped at the 0 s cap" and not res.ok
