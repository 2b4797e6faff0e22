"""The benchmark runs and reports every documented figure (its numbers are not judged), and its
progress bar counts exactly the steps its suites declare."""

from __future__ import annotations

import dataclasses
import io
import json

import pytest
from tqdm import tqdm

from samen_viz.bench import SUITES, BenchOptions, Suite, format_bench, run_bench, total_steps
from samen_viz.bench.suite import Progress
from samen_viz.cli import main
from samen_viz.errors import InvalidParameterError

TINY = BenchOptions(
    nodes=20,
    replans=3,
    scaling_nodes=(20, 30),
    repeats=1,
    track_repeats=2,
    ui_updates=0,  # the app in-process: the slow test below
    drags=1,
    switches=2,
    kernel_cache=False,  # two fresh processes: test_native checks the cache
    compile_nlp=False,  # a minute of compiling: test_optimal checks compiled re-plans
    shots=False,  # the shot suite: its own test below
)


def _counted(suites: tuple[Suite, ...], counts: dict[str, int]) -> list[Suite]:
    """The suites, each counting the steps its run takes into ``counts``."""

    def wrap(suite: Suite) -> Suite:
        def run(o: BenchOptions, progress: Progress) -> dict:
            def advance(what: str) -> None:
                counts[suite.name] = counts.get(suite.name, 0) + 1
                progress.advance(what)

            return suite.run(o, Progress(advance, progress.note))

        return dataclasses.replace(suite, run=run)

    return [wrap(s) for s in suites]


def _run_counted(options: BenchOptions) -> tuple[dict, tqdm, dict[str, int]]:
    bars: list[tqdm] = []

    def make(total: int, label: str) -> tqdm:
        bars.append(tqdm(total=total, desc=label, file=io.StringIO()))
        return bars[-1]

    counts: dict[str, int] = {}
    out = run_bench(options, progress=make, suites=_counted(SUITES, counts))
    return out, bars[0], counts


def _check_steps(options: BenchOptions, bar: tqdm, counts: dict[str, int]) -> None:
    declared = {s.name: s.steps(options) for s in SUITES if s.steps(options) > 0}
    assert counts == declared  # each suite took the steps it declared, and only those ran
    assert bar.total == total_steps(SUITES, options) == sum(declared.values())
    assert bar.n == bar.total


def test_bench_reports_the_documented_keys_and_counts_its_steps() -> None:
    """A short run has the JSON keys of `samen-viz bench --json`, with sane values, and its
    progress total is the steps the planner and tracking suites declare and take."""
    out, bar, counts = _run_counted(TINY)
    _check_steps(TINY, bar, counts)
    assert set(counts) == {"planner", "tracking"}
    for key in (
        "replan_ms_median",
        "replan_ms_p90",
        "cold_build_ms",
        "cold_plan_ms",
        "nodes",
        "scaling",
        "track_ms_median",
        "track_build_ms",
    ):
        assert key in out
    assert out["nodes"] == 20 and out["replans"] == 3
    assert 0 < out["replan_ms_median"] <= out["replan_ms_p90"]
    assert [row["nodes"] for row in out["scaling"]] == [20, 30]
    assert all(row["solve_ms"] > 0 for row in out["scaling"])
    text = format_bench(out)
    assert "warm re-plan median" in text and "six runs" in text and "SLSQP" not in text
    json.dumps(out)  # serializable as is


def test_the_shot_suite_times_shots_against_a_move() -> None:
    """The shot suite takes the steps it declares and reports, for each shot, its warm
    re-plans, the move's in the same loop, their ratio, and the classic re-timing."""
    from samen_viz.bench.shot import SHOTS

    options = dataclasses.replace(TINY, shots=True, replans=2)
    out, bar, counts = _run_counted(options)
    _check_steps(options, bar, counts)
    assert set(counts) == {"planner", "tracking", "shot"}
    for name in SHOTS:
        shot, move = out[f"shot_{name}_replan_ms_median"], out[f"shot_{name}_move_replan_ms_median"]
        assert shot > 0 and move > 0 and out[f"shot_{name}_ratio"] == pytest.approx(shot / move)
        assert out[f"shot_{name}_classic_ms_median"] > 0 and out[f"shot_{name}_cost"] > 0
    assert "shots of 5 points" in format_bench(out)


@pytest.mark.slow
def test_the_peer_and_app_suites_take_the_steps_they_declare() -> None:
    """With the SLSQP comparison and the app in-process on, the progress total is still the
    steps every suite declares, each suite takes its own, and the figures read back."""
    options = dataclasses.replace(  # SLSQP capped: its convergence is bench --peer's business
        TINY, scaling_nodes=(20,), peer=True, peer_nodes=10, peer_cap_s=0.2, ui_updates=1
    )
    out, bar, counts = _run_counted(options)
    _check_steps(options, bar, counts)
    assert set(counts) == {"planner", "tracking", "peer", "app"}
    for key in ("peer_slsqp_status", "peer_slsqp_violation", "peer_ipopt_cost", "indirect_ms"):
        assert key in out
    assert "ui_update_ms_median" in out
    # one drag of 100 goals: some planned while it lasted, its last goal's plan sent after it
    assert out["drag_goals_median"] == 100 and out["drag_plans_median"] >= 1
    assert out["drag_last_after_end_ms_median"] >= 0.0  # NaN (never sent) fails
    assert out["switch_first_ms"] > 0 and out["switch_cached_ms_median"] > 0
    text = format_bench(out)
    assert "SLSQP" in text and "IPOPT" in text and "animation frame" in text
    assert "scripted gizmo drag" in text and "robot switch" in text
    json.dumps(out)


def test_the_browser_suite_declares_what_bench_browser_does() -> None:
    """The browser suite's steps are those of `bench_browser` with the options' arguments,
    and none unless asked for."""
    from samen_viz.bench.browser import BROWSER, browser_steps

    assert BROWSER.steps(TINY) == 0
    on = dataclasses.replace(TINY, browser=True, browser_steps=2, launches=1, clean_launch=False)
    assert BROWSER.steps(on) == browser_steps(2, 1, False) == 1 + 2 * 2 + 1


def test_bench_options_name_the_bad_value() -> None:
    """A bench option out of range is refused with its name and range."""
    with pytest.raises(InvalidParameterError, match="replans must be from 1 to 10000, got 0"):
        BenchOptions(replans=0)
    with pytest.raises(InvalidParameterError, match="nodes must be from 10 to 240, got 5"):
        BenchOptions(nodes=5)


def test_bench_rejects_a_bad_node_count(capsys) -> None:
    """`samen-viz bench --nodes 3` exits 2 with an error naming the limit."""
    assert main(["bench", "--nodes", "3"]) == 2
    assert "nodes must be from 10 to 240, got 3" in capsys.readouterr().err


def test_bench_help_lists_the_suites_flags(capsys) -> None:
    """`samen-viz bench --help` names --peer (and the other suites' flags)."""
    assert main(["bench", "--help"]) == 0
    text = capsys.readouterr().out
    assert "--peer" in text and "--browser" in text and "--atlas" in text


def test_the_browser_bench_says_what_it_needs_without_chromium(monkeypatch) -> None:
    """Without a Chromium on the PATH, `bench --browser` stops with an error naming the
    package to install, before starting any server."""
    import shutil

    from samen_viz.app.browser import BrowserError
    from samen_viz.bench.browser import bench_browser

    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(BrowserError, match="apt-get install -y chromium"):
        bench_browser(steps=1, launches=1, clean=False)


def test_a_suite_that_takes_other_steps_than_it_declares_is_a_bench_error() -> None:
    """Every bench run checks each suite's steps against its declaration (so the in-page and
    compiled suites, too costly for the tests, are checked whenever they run): one step too
    many or too few raises, naming the suite."""
    from samen_viz.errors import SamenVizError

    def liar(took: int) -> Suite:
        def run(o: BenchOptions, progress: Progress) -> dict:
            for _ in range(took):
                progress.advance("a step")
            return {"liar": took}

        return Suite("liar", lambda o: 2, run, lambda r: [], "liar")

    bar = lambda total, label: tqdm(total=total, desc=label, file=io.StringIO())  # noqa: E731
    assert run_bench(TINY, progress=bar, suites=(liar(2),))["liar"] == 2
    for took in (1, 3):
        with pytest.raises(SamenVizError, match=f"'liar' took {took} steps but declared 2"):
            run_bench(TINY, progress=bar, suites=(liar(took),))
