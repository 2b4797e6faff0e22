"""The command line: Table 1, the JSON schema, and bad input (exit 2, no traceback)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from cli_fuzz import command_lines, run, violations
from hypothesis import HealthCheck, given, settings

from samen_viz.cli import FLAGS, TRACK_FLAGS, main
from samen_viz.errors import InvalidParameterError


def _plan_json(capsys: pytest.CaptureFixture[str], *flags: str) -> dict:
    assert main(["plan", "--json", *flags]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.fixture(scope="module")
def paper() -> dict[str, str]:
    """What `plan --json`, `plan` and `track --json` print for the paper preset (text: each
    test parses its own copy)."""
    return {
        key: run(argv)[1]
        for key, argv in (
            ("plan_json", ["plan", "--json"]),
            ("plan_text", ["plan"]),
            ("track_json", ["track", "--json"]),
        )
    }


def test_plan_json_has_the_documented_schema(paper) -> None:
    """Every documented key is there with the paper preset's values."""
    out = json.loads(paper["plan_json"])
    sc = out["scenario"]
    assert sc == {
        "preset": "paper",
        "start_m": [5.0, 6.0, -0.05],
        "goal_m": [5.2, 5.8, -0.55],
        "eps": 0.05,
        "mass_kg": 2.0,
        "tension_bounds_N": [1.0, 2000.0],
        "v_max_mps": 5.0,
    }
    b = out["paths"]["brachistochrone"]
    for key in ("ok", "code", "reason", "bead_time_s", "robot_time_s", "r_m", "theta_end_rad"):
        assert key in b
    line = out["paths"]["linear"]
    assert line["ok"] is True and line["code"] == "ok" and line["bead_time_s"] > 0
    for path in (b, line):
        t = np.array(path["t_s"])
        p, v, T = (np.array(path[k]) for k in ("p_m", "v_mps", "tensions_N"))
        assert p.shape == v.shape == (len(t), 3) and T.shape == (len(t), 4)
        assert t[0] == 0.0 and t[-1] == path["robot_time_s"]
        np.testing.assert_allclose(np.diff(t[:-1]), 1e-3, rtol=1e-9)
        np.testing.assert_allclose(p[0], sc["start_m"], atol=1e-12)
        np.testing.assert_allclose(p[-1], sc["goal_m"], atol=1e-12)
        assert T.min() >= 1.0 and T.max() <= 2000.0


def test_plan_json_has_optimal_fit_and_solver(paper) -> None:
    """The optimal planner's keys: time, cost, start used, 1 ms arrays, fit and solver."""
    out = json.loads(paper["plan_json"])
    opt, fit, solver = out["optimal"], out["fit"], out["solver"]
    assert opt["ok"] is True and opt["time_s"] > 0 and opt["cost"] >= opt["time_s"]
    assert isinstance(opt["start_used"], str)
    t = np.array(opt["t_s"])
    assert t[-1] == opt["time_s"] and len(opt["p_m"]) == len(t) == len(opt["tensions_N"])
    np.testing.assert_allclose(opt["p_m"][-1], out["scenario"]["goal_m"], atol=1e-9)
    for key in ("r_m", "offset_m", "rms_m", "max_m", "is_brachistochrone", "tolerance_m"):
        assert key in fit
    chord = np.linalg.norm(np.subtract(out["scenario"]["goal_m"], out["scenario"]["start_m"]))
    assert fit["tolerance_m"] == pytest.approx(0.01 * chord)
    # the paper preset's finding: the optimal path is not the brachistochrone
    assert fit["is_brachistochrone"] is False
    assert fit["max_distance_to_brachistochrone_m"] > 5 * fit["tolerance_m"]
    assert solver["status"] and solver["iterations"] >= 0 and solver["solve_ms"] > 0
    # never worse than the timed paths, in J
    assert opt["cost"] <= min(p["cost"] for p in out["paths"].values() if p["ok"])


def test_plan_flags_override_the_preset(capsys: pytest.CaptureFixture[str]) -> None:
    """--start/--goal/--eps/--nodes replace the preset's values."""
    out = _plan_json(capsys, "--goal", "6", "6", "-0.3", "--eps", "0.2", "--nodes", "30")
    assert out["scenario"]["goal_m"] == [6.0, 6.0, -0.3] and out["scenario"]["eps"] == 0.2
    assert out["paths"]["brachistochrone"]["theta_end_rad"] > np.pi


def test_unavailable_brachistochrone_is_reported_in_json(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """A goal above the start: ok false, its code, the reason, nulls and empty arrays."""
    b = _plan_json(capsys, "--goal", "5", "6.5", "-0.03")["paths"]["brachistochrone"]
    assert b["ok"] is False and b["code"] == "above_start" and "above the start" in b["reason"]
    assert b["bead_time_s"] is None and b["robot_time_s"] is None and b["t_s"] == []
    assert b["cost"] is None and b["r_m"] is None and b["theta_end_rad"] is None


@pytest.mark.parametrize(
    ("flags", "why"),
    [
        (["--goal", "5", "6.5", "-0.03"], "above the start"),
        (["--start", "0.5", "6", "-1", "--goal", "9.5", "6", "-1"], "below the floor"),
    ],
)
def test_table_reports_an_unavailable_brachistochrone(
    capsys: pytest.CaptureFixture[str], flags: list[str], why: str
) -> None:
    """Table 1 still prints, saying why the brachistochrone is missing."""
    assert main(["plan", *flags]) == 0
    text = capsys.readouterr().out
    assert "unavailable:" in text and why in text


def test_plan_prints_table_1(paper) -> None:
    """The readable output is Table 1 with both paths and their times."""
    text = paper["plan_text"]
    assert "Table 1" in text and "brachistochrone" in text and "straight line" in text
    assert "optimal" in text and "Theorem 2" in text and "cycloid fit (2.26)" in text
    out = json.loads(paper["plan_json"])
    assert f"{out['paths']['linear']['robot_time_s']:.4f}" in text


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--goal", "5", "6", "0.1"], "goal z = 0.1 m is at or above the anchor plane"),
        (["--goal", "5", "6", "-4"], "goal z = -4 m is below the floor at z = -3 m"),
        (["--start", "12", "6", "-1"], "start x = 12 m is outside the frame"),
        (["--goal", "5", "6", "nan"], "goal must be finite"),
        (["--goal", "5", "6", "-0.05"], "start and goal must be at least 0.001 m apart"),
        (["--goal", "5.0005", "6", "-0.05"], "must be at least 0.001 m apart, they are 0.0005"),
        (["--nodes", "1001"], "nodes must be from 10 to 240, got 1001"),
        (["--eps", "1e300"], "eps must be from 0 to 100 1/(N·m), got 1e+300"),
        (["--eps", "-1"], "eps must be from 0 to 100"),
        (["--nodes", "3"], "nodes must be from 10 to 240, got 3"),
        (["--preset", "moon"], "unknown preset 'moon'"),
        (["--goal", "5", "6"], "argument --goal: expected 3 arguments"),
        (["--nodes", "ten"], "argument --nodes: invalid int value"),
        (["--goal", "5", "6", "-5e-1", "--nodes", "9"], "nodes must be from 10 to 240, got 9"),
        (["--goal", "5", "6", "-inf"], "goal must be finite"),
        (["--goal", "5", "-.5", "-1"], "goal y = -0.5 m is outside the frame"),
    ],
)
def test_bad_input_exits_2_with_error(
    capsys: pytest.CaptureFixture[str], flags: list[str], message: str
) -> None:
    """Bad input: `error: …` on stderr naming the value and limit, exit status 2."""
    assert main(["plan", *flags]) == 2
    err = capsys.readouterr().err
    assert "error: " in err and message in err
    assert "Traceback" not in err


def test_console_entry_point_has_no_traceback() -> None:
    """`python -m samen_viz` behaves as samen-viz: exit 2, one error line, no traceback."""
    proc = subprocess.run(
        [sys.executable, "-m", "samen_viz", "plan", "--goal", "5", "6", "1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: --goal z = 1 m is at or above the anchor plane")
    assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_track_json_has_the_documented_schema(paper) -> None:
    """Six runs; error_m holds exactly the e_k of (3.1), so MAE and SSE recompute from it."""
    out = json.loads(paper["track_json"])
    runs = out["runs"]
    assert [(r["path"], r["controller"]) for r in runs] == [
        (p, c) for p in ("optimal", "brachistochrone", "linear") for c in ("pid", "smc")
    ]
    for r in runs:
        e = np.array(r["error_m"])
        assert len(e) == len(r["t_s"])
        assert r["sse_m2"] == pytest.approx(float(np.sum(e**2)), rel=1e-12)
        assert r["mae_m"] == pytest.approx(float(np.mean(e)), rel=1e-12)
        assert r["max_error_m"] == pytest.approx(float(e.max()))
        assert r["final_error_m"] == pytest.approx(float(e[-1]))
        assert 1.0 <= r["peak_tension_N"] <= 2000.0 and 0.0 <= r["saturated_fraction"] <= 1.0
    st = out["settings"]
    assert st["controllers"]["pid"]["kp_N_per_m"] == 9600.0 and st["mass_error"] == 0.1
    assert out["elapsed_ms"] > 0


def test_track_flags_reach_the_simulation(capsys: pytest.CaptureFixture[str]) -> None:
    """--ideal, --path and the gains show up in the settings and the runs."""
    assert (
        main(["track", "--json", "--ideal", "--path", "linear", "--kp", "5000", "--smc-phi", "0.1"])
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert {r["path"] for r in out["runs"]} == {"linear"}
    st = out["settings"]
    assert st["mass_error"] == 0.0 and st["wind_N"] == [0.0, 0.0, 0.0]
    assert st["controllers"]["pid"]["kp_N_per_m"] == 5000.0
    assert st["controllers"]["smc"]["phi_m_per_s"] == 0.1
    assert max(r["max_error_m"] for r in out["runs"]) < 1e-3


def test_track_prints_table_2(capsys: pytest.CaptureFixture[str]) -> None:
    """The readable output is Table 2 with both controllers."""
    assert main(["track", "--path", "optimal"]) == 0
    text = capsys.readouterr().out
    assert "Table 2" in text and "PID" in text and "sliding mode" in text and "MAE" in text


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--kp", "-1"], "PID kp must be from 0 to"),
        (["--smc-phi", "0"], "phi must be above 0 and at most 100 m/s, got 0 m/s"),
        (["--smc-k", "-3"], "sliding-mode k must be from 0 to 100000 N, got -3 N"),
        (["--rate", "0"], "control rate must be from 100 to 10000 Hz, got 0 Hz"),
        (["--path", "spiral"], "argument --path: invalid choice: 'spiral'"),
        (["--mass-error", "-2"], "--mass-error must be above -1 and at most 10"),
        (["--seed", "-1"], "seed must be from 0 to"),
        (["--settle", "1e308"], "settle time must be from 0 to 10 s, got 1e+308 s"),
        (["--wind", "1e308"], "wind x must be from -1000 to 1000 N, got 1e+308 N"),
        (["--gust", "1e308"], "gust x must be from -1000 to 1000 N"),
        (["--rate", "0.001"], "control rate must be from 100 to 10000 Hz, got 0.001 Hz"),
        (["--kd", "nan"], "PID kd must be a finite number, got nan"),
        (["--goal", "5", "6", "-5e-1", "--nodes", "1000"], "nodes must be from 10 to 240"),
    ],
)
def test_track_bad_settings_exit_2(
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    flags: list[str],
    message: str,
) -> None:
    """Bad tracking settings: `error: …` naming the value, exit 2, before any plan is made."""
    import samen_viz.study.plan

    def no_planning(*args, **kwargs):
        raise AssertionError("planned before refusing the input")

    monkeypatch.setattr(samen_viz.study.plan, "plan_case", no_planning)
    assert main(["track", *flags]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["serve", "--port", "70000"], "port must be from 0 to 65535, got 70000"),
        (["screenshot", "--out", "x.jpg"], "--out must name a .png file"),
        (["screenshot", "--out", "x.png", "--width", "10"], "width must be from 64 to 4096 px"),
        (["screenshot", "--out", "x.png", "--goal", "5", "6", "1"], "goal z = 1 m is at or above"),
    ],
)
def test_app_commands_reject_bad_input(
    capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    """serve and screenshot check their input before starting anything: exit 2."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_screenshot_without_chromium_is_a_clear_error(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path
) -> None:
    """No Chromium on the PATH: `error: no Chromium found …`, exit 2, no file written."""
    monkeypatch.setenv("PATH", str(tmp_path))  # an empty folder
    out = tmp_path / "shot.png"
    assert main(["screenshot", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "error: no Chromium found" in err and "apt-get install -y chromium" in err
    assert not out.exists()


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(argv=command_lines())
def test_no_command_line_crashes_or_breaks_a_promise(argv: list[str]) -> None:
    """Random flags — in and out of the frame, edges, nan/inf, strings, extreme gains and
    node counts: exit 0 or 2 only, never a traceback; every exit-0 output keeps the bounds,
    J (the optimal path's of its arrays, a classic path's of its own timing) and the
    cross-checks' honesty."""
    code, out, err = run(argv)
    assert code in (0, 2), (argv, err)
    assert "Traceback" not in err and "internal failure" not in err, (argv, err)
    if code == 2:
        assert "error: " in err, (argv, err)
    else:
        assert violations(argv, out) == [], argv


def test_serving_beyond_loopback_warns(capsys, monkeypatch) -> None:
    """`serve --host 0.0.0.0` says that anyone on the network can use it; loopback does not."""
    import samen_viz.app.server as server

    class App:
        def __init__(self, host, port, compile_nlp=False, atlas=None):
            self.url = f"http://{host}:{port}"

        def stop(self):
            pass

    def interrupt(seconds):
        raise KeyboardInterrupt

    monkeypatch.setattr(server, "SamenApp", App)
    monkeypatch.setattr(server.time, "sleep", interrupt)
    main(["serve", "--host", "0.0.0.0", "--port", "0"])
    err = capsys.readouterr().err
    assert "warning: serving on 0.0.0.0" in err and "no authentication" in err
    main(["serve", "--port", "0"])
    assert "warning" not in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["serve", "--host", "203.0.113.5", "--port", "0"], "cannot serve on 203.0.113.5:0"),
        (["serve", "--host", "no such host"], "cannot serve on host 'no such host'"),
        (["plan", "--start", "5", "6", "-1e-12"], "start z = -1e-12 m is too close to the anchor"),
        (["track", "--ideal", "--wind", "1e9"], "wind x must be from -1000 to 1000 N"),
        (["report", "--out", "/proc/version"], "is a file, not a folder"),
    ],
)
def test_more_bad_input_is_refused_at_once(capsys, argv, message) -> None:
    """Found by trying to break it: each exits 2 with the reason, before any work."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_serve_refuses_a_folder_that_holds_no_atlas(tmp_path, capsys) -> None:
    """`serve --atlas` checks the folder before the app starts: exit 2, naming it."""
    assert main(["serve", "--port", "0", "--atlas", str(tmp_path)]) == 2
    assert "holds no atlas" in capsys.readouterr().err


@pytest.mark.parametrize("flag", TRACK_FLAGS, ids=lambda f: f.flag)
def test_a_tracking_flag_accepts_exactly_its_params_range(flag) -> None:
    """Each derived flag takes both ends of its Param's accepted range (an open lower end
    excepted) and refuses the next number beyond either end, naming the flag."""
    import math

    from samen_viz.cli import build_parser, case_from_args

    p = flag.param

    def case(value: float):
        text = str(int(value)) if p.integer else repr(float(value))
        return case_from_args(build_parser().parse_args(["track", flag.flag, text]))

    lo, hi = p.lo, p.hi
    if not p.lo_open:
        case(lo)
    case(hi)
    below = lo if p.lo_open else (lo - 1 if p.integer else math.nextafter(lo, -math.inf))
    above = hi + 1 if p.integer else math.nextafter(hi, math.inf)
    for bad in (below, above):
        with pytest.raises(InvalidParameterError):
            case(bad)
    assert f"{p.doc}" in flag.param.help and flag.flag == FLAGS[p.name]
