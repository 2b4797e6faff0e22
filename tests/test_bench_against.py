"""``samen-viz bench --against DIR``: the other checkout's environment found and checked, the
two benches run alternately in fresh processes, and the ratios of the figures they share.

The benches themselves are ``samen-viz bench``'s (tests/test_bench.py); here a bench run is a
small script of known output, or an injected function, so that nothing here is timed.
"""

from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

import pytest

from samen_viz.bench.against import (
    FIGURES,
    AgainstError,
    bench_command,
    compare,
    environment_python,
    format_against,
    own_figures,
    run_against,
    run_one,
)
from samen_viz.cli import main


def _checkout(tmp_path: Path) -> Path:
    """A folder with an environment: ``.venv/bin/python`` is this interpreter."""
    bin_dir = tmp_path / "other" / ".venv" / "bin"
    bin_dir.mkdir(parents=True)
    (bin_dir / "python").symlink_to(sys.executable)
    return tmp_path / "other"


def test_a_folder_without_an_environment_is_refused_by_name(tmp_path) -> None:
    with pytest.raises(AgainstError, match="the other checkout must be a folder"):
        environment_python(tmp_path / "nowhere")
    with pytest.raises(AgainstError, match=r"no environment at .*\.venv/bin/python"):
        environment_python(tmp_path)
    assert (
        environment_python(_checkout(tmp_path)) == tmp_path / "other" / ".venv" / "bin" / "python"
    )


def test_the_command_line_says_what_is_wrong_and_exits_2(tmp_path, capsys) -> None:
    assert main(["bench", "--against", str(tmp_path / "nowhere")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "nowhere" in err and "Traceback" not in err
    assert main(["bench", "--against", str(_checkout(tmp_path)), "--rounds", "0"]) == 2
    assert "--rounds must be at least 1, got 0" in capsys.readouterr().err


def test_the_sides_alternate_in_fresh_processes_of_their_own_environments(tmp_path) -> None:
    """Two rounds: the other checkout's bench, then this one's, twice; each side's command
    is its own interpreter running ``-m samen_viz bench --json`` in its own folder."""
    other = _checkout(tmp_path)
    calls = []

    def run(cmd, cwd):
        calls.append((list(cmd), Path(cwd)))
        return {"replan_ms_median": 10.0 * len(calls)}

    here = tmp_path / "here"
    result = run_against(other, nodes=40, rounds=2, here=here, run=run)
    python = str(other / ".venv" / "bin" / "python")
    assert [c[0][0] for c in calls] == [python, sys.executable, python, sys.executable]
    assert [c[1] for c in calls] == [other, here, other, here]
    assert all(c[0][1:] == ["-m", "samen_viz", "bench", "--json", "--nodes", "40"] for c in calls)
    assert [r["replan_ms_median"] for r in result["other"]] == [10.0, 30.0]
    assert [r["replan_ms_median"] for r in result["this"]] == [20.0, 40.0]


def test_launches_are_timed_for_both_sides_and_compared_in_ms(tmp_path) -> None:
    """With launches, each side's interpreter and folder go to the launch timer (the other
    first) and the launch figure is this side's median ÷ the other's, judged by ≤ 0.5."""
    other = _checkout(tmp_path)
    seen = []

    def launch(sides, n):
        seen.append((sides, n))
        return [[8.0, 9.0, 10.0], [4.0, 4.2, 6.0]]

    here = tmp_path / "here"
    result = run_against(
        other, rounds=1, here=here, run=lambda cmd, cwd: {}, launches=3, launch=launch
    )
    ((sides, n),) = seen
    assert n == 3 and [Path(s[1]) for s in sides] == [other, here]
    assert str(sides[0][0]) == str(other / ".venv" / "bin" / "python")
    (fig,) = [f for f in result["figures"] if f["figure"].startswith("launch")]
    assert fig["other_ms"] == [8000.0, 9000.0, 10000.0]
    assert fig["ratio"] == pytest.approx(4200.0 / 9000.0) and fig["met"] is True
    assert result["launch_s"] == {"other": [8.0, 9.0, 10.0], "this": [4.0, 4.2, 6.0]}


def test_the_ratio_is_this_sides_median_over_the_others_and_judged_by_its_target() -> None:
    """Per figure: the median of each side's runs, this ÷ other, met when at most the target;
    a figure one side lacks has no ratio (the first release timed no Table 1 on its own)."""
    theirs = [{"replan_ms_median": 30.0, "track_ms_median": 50.0}] * 3
    ours = [{"replan_ms_median": v, "track_ms_median": 40.0} for v in (9.0, 11.0, 13.0)]
    by_label = {c.figure.label: c for c in compare(theirs, ours)}
    replan = by_label["warm re-plan"]
    assert replan.ratio == pytest.approx(statistics.median([9.0, 11.0, 13.0]) / 30.0)
    assert replan.met is (replan.ratio <= replan.figure.target)
    track = by_label["six tracking runs"]
    assert track.ratio == pytest.approx(0.8) and track.met is False
    assert by_label["ε step, server: Table 1 sent"].ratio is None
    assert len(by_label) == len(FIGURES)
    text = format_against(
        {"against": "first", "rounds": 3, "figures": [c.to_dict() for c in compare(theirs, ours)]}
    )
    assert "0.37" in text and "NOT met" in text and "(reported)" in text


def test_this_sides_own_figures_are_judged_by_their_own_limits() -> None:
    """The drag's rate against 15 a second, its last plan against 2 × this side's goal
    change, a cached switch against one goal change; a drag whose last plan never came (NaN)
    is not met, and a figure missing from the runs has no verdict."""
    runs = [
        {
            "drag_plans_per_s_median": rate,
            "drag_last_after_end_ms_median": last,
            "ui_plan_goal_ms_median": 40.0,
        }
        for rate, last in ((14.0, 70.0), (16.0, 90.0), (18.0, float("nan")))
    ]
    rows = {r["figure"]: r for r in own_figures(runs)}
    rate = rows["gizmo drag: plans sent per second"]
    assert rate["this"] == 16.0 and rate["limit"] == 15.0 and rate["met"] is True
    last = rows["drag's end → its last plan sent"]
    assert last["limit"] == 80.0
    assert last["this"] != last["this"] and last["met"] is False  # a run's NaN: not met
    switch = rows["robot switch, to a robot shown"]
    assert switch["this"] is None and switch["met"] is None
    ok = own_figures([{**runs[0], "drag_last_after_end_ms_median": 60.0}])
    assert {r["figure"]: r["met"] for r in ok}["drag's end → its last plan sent"] is True
    text = format_against({"against": "x", "rounds": 1, "figures": [], "own": ok})
    assert "this checkout alone" in text and "≥ 15.0 (NOT met)" in text


def test_one_run_is_its_json_or_a_clear_error(tmp_path) -> None:
    """A bench run's stdout is its JSON object; a failing run says its exit code and the end
    of its stderr; a run that prints something else says so."""
    good = {"replan_ms_median": 12.5}
    ok = [sys.executable, "-c", f"import json; print(json.dumps({json.dumps(good)}))"]
    assert run_one(ok, tmp_path) == good
    bad = [sys.executable, "-c", "import sys; sys.stderr.write('boom\\n'); sys.exit(3)"]
    with pytest.raises(AgainstError, match="exited 3: boom"):
        run_one(bad, tmp_path)
    with pytest.raises(AgainstError, match="no JSON object"):
        run_one([sys.executable, "-c", "print('hello')"], tmp_path)


def test_bench_command_is_an_argument_list() -> None:
    assert bench_command("py", None) == ["py", "-m", "samen_viz", "bench", "--json"]
