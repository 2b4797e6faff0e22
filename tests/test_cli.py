"""The command line: Table 1, the JSON schema, and bad input (exit 2, no traceback)."""

from __future__ import annotations

import dataclasses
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
    """Every documented key is there with the paper preset's values; the scenario block is
    the whole case's scenario file."""
    from samen_viz.scenario_file import case_to_dict
    from samen_viz.study.case import Case

    out = json.loads(paper["plan_json"])
    sc = out["scenario"]["move"]
    assert out["scenario"] == case_to_dict(Case())
    assert sc == {"start": [5.0, 6.0, -0.05], "goal": [5.2, 5.8, -0.55], "eps": 0.05, "nodes": 60}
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
        np.testing.assert_allclose(p[0], sc["start"], atol=1e-12)
        np.testing.assert_allclose(p[-1], sc["goal"], atol=1e-12)
        assert T.min() >= 1.0 and T.max() <= 2000.0


def test_plan_json_has_optimal_fit_and_solver(paper) -> None:
    """The optimal planner's keys: time, cost, start used, 1 ms arrays, fit and solver."""
    out = json.loads(paper["plan_json"])
    opt, fit, solver = out["optimal"], out["fit"], out["solver"]
    assert opt["ok"] is True and opt["time_s"] > 0 and opt["cost"] >= opt["time_s"]
    assert isinstance(opt["start_used"], str)
    t = np.array(opt["t_s"])
    assert t[-1] == opt["time_s"] and len(opt["p_m"]) == len(t) == len(opt["tensions_N"])
    move = out["scenario"]["move"]
    np.testing.assert_allclose(opt["p_m"][-1], move["goal"], atol=1e-9)
    for key in ("r_m", "offset_m", "rms_m", "max_m", "is_brachistochrone", "tolerance_m"):
        assert key in fit
    chord = np.linalg.norm(np.subtract(move["goal"], move["start"]))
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
    move = out["scenario"]["move"]
    assert move["goal"] == [6.0, 6.0, -0.3] and move["eps"] == 0.2 and move["nodes"] == 30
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


def _fake_serving(monkeypatch) -> list:
    """`serve` with a stand-in for the app, interrupted at its first sleep; returns the list
    of the cases it was started on."""
    import samen_viz.app.server as server
    import samen_viz.app.serving as serving
    from samen_viz.app.listen import check_listen

    seen: list = []

    class App:
        def __init__(self, host, port, case=None, compile_nlp=False, atlas=None, listening=None):
            assert listening is not None  # serve listens before the app's modules load
            seen.append(case)
            self.url = f"http://{host}:{port}"

        def stop(self):
            pass

    def interrupt(seconds):
        raise KeyboardInterrupt

    def listen(host, port):  # the address checked as the real one checks it, nothing bound
        check_listen(host, port)
        return object()

    monkeypatch.setattr(server, "SamenApp", App)
    monkeypatch.setattr(serving, "start_server", listen)
    monkeypatch.setattr(serving.time, "sleep", interrupt)
    return seen


def test_serving_beyond_loopback_warns(capsys, monkeypatch) -> None:
    """`serve --host 0.0.0.0` says that anyone on the network can use it; loopback does not."""

    _fake_serving(monkeypatch)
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


# --------------------------------------------------------------------------------------------
# scenario files: --scenario, --preset, presets, scenario
# --------------------------------------------------------------------------------------------

GOAL_FLAGS = ["--goal", "6", "6", "-0.3", "--eps", "0.2", "--nodes", "30"]
GOAL_FILE = "[move]\ngoal = [6, 6, -0.3]\neps = 0.2\nnodes = 30\n"


def _file(tmp_path, text: str, name: str = "case.toml") -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_table_1_from_a_file_is_the_table_of_the_same_flags(tmp_path) -> None:
    """`plan --scenario` of a file that sets the goal, ε and the nodes prints, to the last
    character, what `plan` with those flags prints."""
    by_file = run(["plan", "--scenario", _file(tmp_path, GOAL_FILE)])
    by_flags = run(["plan", *GOAL_FLAGS])
    assert by_file[0] == by_flags[0] == 0
    assert "goal (6, 6, -0.3) m" in by_file[1] and by_file[1] == by_flags[1]


def test_a_plan_json_reproduces_its_table_1(tmp_path) -> None:
    """plan --json → that JSON as --scenario → the same Table 1 as the flags gave, every
    digit: the JSON's scenario block is the whole case."""
    code, out, _ = run(["plan", "--json", *GOAL_FLAGS])
    assert code == 0
    saved = _file(tmp_path, out, "plan.json")
    again = run(["plan", "--scenario", saved])
    assert again[0] == 0 and again[1] == run(["plan", *GOAL_FLAGS])[1]


def test_a_track_json_reproduces_its_runs(tmp_path) -> None:
    """track --json of a file with tracking settings → that JSON as --scenario → the same
    errors to every digit; its scenario block is the file's case."""
    from samen_viz.scenario_file import case_to_dict, load_case

    text = "[move]\nnodes = 20\n[tracking]\nkp = 5000\nmass_error = 0.0\nnoise_std = 1e-4\n"
    source = _file(tmp_path, text)
    code, out, _ = run(["track", "--json", "--path", "linear", "--scenario", source])
    assert code == 0
    first = json.loads(out)
    assert first["scenario"] == case_to_dict(load_case(source))
    assert first["settings"]["controllers"]["pid"]["kp_N_per_m"] == 5000.0
    saved = _file(tmp_path, out, "track.json")
    code, out, _ = run(["track", "--json", "--path", "linear", "--scenario", saved])
    second = json.loads(out)
    for a, b in zip(first["runs"], second["runs"], strict=True):
        assert a["error_m"] == b["error_m"] and a["sse_m2"] == b["sse_m2"]


def test_flags_override_the_files_values(tmp_path) -> None:
    """--eps and --kp given with --scenario replace the file's; the rest is the file's."""
    from samen_viz.cli import build_parser, case_from_args
    from samen_viz.config import preset
    from samen_viz.control import PID
    from samen_viz.sim import PlantParams
    from samen_viz.study.case import Case

    text = "[move]\ngoal = [6, 6, -0.3]\neps = 0.2\n[tracking]\nkp = 5000\nseed = 7\n"
    argv = ["track", "--scenario", _file(tmp_path, text), "--eps", "0.1", "--kp", "7000"]
    case = case_from_args(build_parser().parse_args([*argv, "--ideal"]))
    assert case == Case(
        scenario=preset().replace(goal=(6.0, 6.0, -0.3), eps=0.1),
        pid=PID(kp=7000.0),
        plant=dataclasses.replace(PlantParams.ideal(), seed=7),
    )


@pytest.mark.parametrize(
    "argv",
    [
        ["plan"],
        ["track"],
        ["report", "--out", "r"],
        ["atlas", "--out", "a", "--grid", "1", "1", "1"],
        ["serve"],
        ["screenshot", "--out", "s.png"],
        ["bench"],
        ["scenario"],
    ],
    ids=lambda argv: argv[0],
)
def test_every_command_takes_a_scenario_file_and_a_preset(tmp_path, argv) -> None:
    """Each command reads --scenario and --preset into the same case: the file's values on
    the named preset's base."""
    from samen_viz.cli import build_parser, case_from_args
    from samen_viz.config import preset
    from samen_viz.study.case import Case

    source = _file(tmp_path, 'preset = "paper"\n[move]\neps = 0.3\n')
    args = build_parser().parse_args([*argv, "--scenario", source, "--preset", "traverse"])
    assert case_from_args(args) == Case(scenario=preset("traverse").replace(eps=0.3))


def test_presets_lists_each_preset_in_one_line(capsys) -> None:
    """`samen-viz presets`: one line per preset, its name and what it is."""
    from samen_viz.config import PRESET_NOTES, PRESETS

    assert main(["presets"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines == [f"{name}: {PRESET_NOTES[name]}" for name in PRESETS]


def test_the_scenario_command_prints_the_file_of_the_flags(capsys) -> None:
    """`samen-viz scenario` writes the case its flags make; it reads back to that case."""
    from samen_viz.cli import build_parser, case_from_args
    from samen_viz.scenario_file import load_case

    argv = ["scenario", "--preset", "traverse", "--eps", "0.1", "--kp", "5000", "--ideal"]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert text.startswith("# samen_viz scenario") and 'preset = "traverse"' in text
    assert load_case(text) == case_from_args(build_parser().parse_args(argv))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[robot]\nmass = -1\n", "{path}: robot.mass must be above 0, got -1"),
        ("[move]\nepsilon = 0.1\n", "{path}: unknown key move.epsilon; did you mean move.eps?"),
        ("[move\n", "{path}: not valid TOML: "),
        (None, "cannot read the scenario file '{path}': No such file or directory"),
    ],
)
def test_a_bad_scenario_file_exits_2_before_any_plan(
    tmp_path, capsys, monkeypatch, text, message
) -> None:
    """`error: <file>: <key> …` on one line, exit 2, nothing planned."""
    import samen_viz.study.plan

    def no_planning(*args, **kwargs):
        raise AssertionError("planned before refusing the file")

    monkeypatch.setattr(samen_viz.study.plan, "plan_case", no_planning)
    path = tmp_path / "bad.toml"
    if text is not None:
        path.write_text(text, encoding="utf-8")
    assert main(["plan", "--scenario", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: " + message.format(path=path)) and err.count("\n") == 1


def test_serve_starts_the_app_on_the_files_case(tmp_path, monkeypatch) -> None:
    """`serve --scenario FILE --eps …` hands that case to the app."""
    from samen_viz.config import preset
    from samen_viz.study.case import Case

    seen = _fake_serving(monkeypatch)
    source = _file(tmp_path, "[move]\ngoal = [6, 6, -0.3]\n")
    assert run(["serve", "--port", "0", "--scenario", source, "--eps", "0.1"])[0] == 0
    assert seen == [Case(scenario=preset().replace(goal=(6.0, 6.0, -0.3), eps=0.1))]


def test_bench_measures_the_files_case(tmp_path, monkeypatch) -> None:
    """`bench --scenario FILE` measures that case at its nodes (--nodes overrides them)."""
    import samen_viz.bench

    seen = []
    monkeypatch.setattr(samen_viz.bench, "run_bench", lambda options: seen.append(options) or {})
    source = _file(tmp_path, "[move]\nnodes = 30\n[tracking]\nrate_hz = 500\n")
    assert run(["bench", "--scenario", source])[0] == 0
    assert run(["bench", "--scenario", source, "--nodes", "40"])[0] == 0
    assert [o.nodes for o in seen] == [30, 40]
    assert seen[0].case.sim.rate_hz == 500.0 and seen[1].case.scenario.nodes == 40


def test_run_app_takes_the_scenario_flags() -> None:
    """`python run_app.py` is `samen-viz serve`: its help lists --scenario and --preset."""
    from pathlib import Path

    script = Path(__file__).resolve().parents[1] / "run_app.py"
    proc = subprocess.run(
        [sys.executable, str(script), "--help"], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0 and "--scenario FILE" in proc.stdout and "--preset" in proc.stdout


def test_plan_check_nodes_reports_the_discretisation_error(capsys) -> None:
    out = _plan_json(capsys, "--check-nodes", "--nodes", "30", "--eps", "0.1")
    d = out["discretisation"]
    assert (d["nodes"], d["fine_nodes"]) == (30, 60)
    assert d["cost"] == out["optimal"]["cost"]
    assert d["relative_error"] == pytest.approx((d["cost"] - d["fine_cost"]) / d["fine_cost"])
    assert main(["plan", "--check-nodes", "--nodes", "240"]) == 2
    assert "error: --nodes" in capsys.readouterr().err


# --------------------------------------------------------------------------------------------
# a shot through several points (issue 21): --via and --stop-at
# --------------------------------------------------------------------------------------------

SHOT_FLAGS = ["--via", "5.1", "5.9", "-0.3", "--stop-at", "5.3", "5.7", "-0.6"]
SHOT_FLAGS += ["--goal", "5.2", "5.8", "-0.8"]


def test_via_and_stop_at_keep_their_order_between_start_and_goal() -> None:
    """--via (a pass) and --stop-at (a stop) in the order typed, wherever --start and --goal
    are; they replace a file's inner points, and a move is today's case."""
    from samen_viz.cli import build_parser, case_from_args
    from samen_viz.config import Waypoint, preset

    argv = ["plan", "--stop-at", "5.3", "5.7", "-0.6", "--goal", "5", "5", "-1"]
    argv += [
        "--via",
        "5.1",
        "5.9",
        "-0.3",
        "--start",
        "5",
        "6",
        "-0.1",
        "--stop-at",
        "5",
        "6",
        "-2",
    ]
    sc = case_from_args(build_parser().parse_args(argv), shots=True).scenario
    assert sc.points == ((5, 6, -0.1), (5.3, 5.7, -0.6), (5.1, 5.9, -0.3), (5, 6, -2), (5, 5, -1))
    assert sc.passes == (False, False, True, False, False)
    assert sc.via[1] == Waypoint((5.1, 5.9, -0.3), True)
    plain = case_from_args(build_parser().parse_args(["plan"]), shots=True)
    assert plain.scenario == preset() and not plain.scenario.is_shot


def test_plan_prints_a_shots_table_1_segment_by_segment(capsys) -> None:
    """`plan --via … --stop-at …`: Table 1 per segment with a total row for each path (the
    optimal one's phases first), the points listed, Theorem 2 per segment."""
    assert main(["plan", *SHOT_FLAGS]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0].startswith("Table 1 — preset paper: a shot through 4 points")
    header = next(i for i, line in enumerate(lines) if line.startswith("path"))
    assert "segment" in lines[header] and "robot time [s]" in lines[header]
    rows = lines[header + 1 : header + 13]
    assert [r.split()[0] for r in rows[::4]] == ["optimal", "brachistochrone", "straight"]
    assert [r.split("  ")[0] == "" for r in rows].count(True) == 9
    assert sum("total" in r for r in rows) == 3 and "1 → 2" in rows[4] and "3 → 4" in rows[6]
    assert "at rest at 2: it turns there" in rows[4]  # a classic path's pass at a corner
    assert "through 2 at" in rows[0]  # the optimal shot carries speed through it
    text = " ".join(lines)
    assert "points [m]: 1 (5, 6, -0.05) stop; 2 (5.1, 5.9, -0.3) pass; 3 (5.3, 5.7, -0.6)" in text
    assert "Theorem 2, segment 1 → 2:" in text and "Theorem 2, segment 3 → 4:" in text


def test_plan_json_of_a_shot_has_its_points_and_segments(capsys) -> None:
    """The JSON's scenario block has the shot's points and passes (the file's format, so it
    reads back as the shot), each classic path its segments and arrivals, the optimal path
    its phases, and every promise of the fuzz test holds."""
    from samen_viz.scenario_file import case_from_dict

    argv = ["plan", "--json", "--start", "5", "6", "-0.2", "--via", "5", "6", "-0.8"]
    argv += ["--goal", "5", "6", "-1.4"]
    code, out, err = run(argv)
    assert code == 0, err
    data = json.loads(out)
    assert data["scenario"]["move"]["points"] == [[5, 6, -0.2], [5, 6, -0.8], [5, 6, -1.4]]
    assert data["scenario"]["move"]["passes"] == [False, True, False]
    assert case_from_dict(data["scenario"]).scenario.is_shot
    opt = data["optimal"]
    assert opt["ok"] and opt["arrivals_s"][-1] == opt["time_s"] == opt["t_s"][-1]
    assert sum(opt["phase_costs"]) == pytest.approx(opt["cost"], rel=1e-9)
    assert opt["cost"] <= min(data["paths"][n]["cost"] for n in ("linear",))
    line = data["paths"]["linear"]
    seg = line["segments"]
    assert [s["from_point"] for s in seg] == [0, 1] and seg[0]["end_speed_mps"] > 1.0
    assert sum(s["robot_time_s"] for s in seg) == pytest.approx(line["robot_time_s"], rel=1e-12)
    assert sum(s["cost"] for s in seg) == pytest.approx(line["cost"], rel=1e-12)
    assert line["arrivals_s"][-1] == line["robot_time_s"] == line["t_s"][-1]
    assert violations(argv, out) == []


def test_track_tracks_a_shots_three_paths(capsys) -> None:
    """`track` of a shot: its three paths by both controllers, the whole shot each."""
    code, out, err = run(["track", "--json", "--ideal", *SHOT_FLAGS])
    assert code == 0, err
    data = json.loads(out)
    assert [(r["path"], r["controller"]) for r in data["runs"]] == [
        (p, c) for p in ("optimal", "brachistochrone", "linear") for c in ("pid", "smc")
    ]
    assert data["scenario"]["move"]["passes"] == [False, True, False, False]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["plan", "--via", "5", "6", "-4"],
         "error: --via: point 2 of 3 (5, 6, -4) m: z = -4 m is below the floor at z = -3 m"),
        (["plan", "--stop-at", "0.05", "0.05", "-2.9"],
         "error: --stop-at: point 2 of 3 (0.05, 0.05, -2.9) m is out of reach: the robot cannot"),
        (["plan", "--stop-at", "5", "6", "-0.05"],
         "error: --stop-at: point 2 of 3 (5, 6, -0.05) m is 0 m from point 1 before it"),
        (["plan", "--via", "5", "6", "-0.5", "--goal", "5", "16", "-1"],
         "error: --goal: point 3 of 3 (5, 16, -1) m: y = 16 m is outside the frame"),
        (["plan", "--via", "5", "6", "-0.5", "--start", "5", "6", "0.5"],
         "error: --start: point 1 of 3 (5, 6, 0.5) m: z = 0.5 m is at or above the anchor"),
        (["plan", "--via", "5", "6"], "error: argument --via: expected 3 arguments"),
        (["plan", "--via", "5", "6", "x"], "error: argument --via: invalid float value: 'x'"),
        (["plan", *[a for i in range(19) for a in ("--via", "5", "6", f"-0.{i + 1}")]],
         "error: --via and --stop-at give at most 18 points between the start and the goal "
         "(a shot has at most 20), got 19"),
        (["plan", "--via", "5", "6", "-0.5", "--indirect"],
         "error: --indirect is for a move, not a shot: the indirect method solves one"),
        (["plan", "--via", "5", "6", "-0.5", "--check-nodes"],
         "error: --check-nodes is for a move, not a shot"),
    ],
)  # fmt: skip
def test_a_bad_shot_exits_2_naming_the_flag_and_the_point(capsys, argv, message) -> None:
    """Each mistake in a shot's flags: exit 2, `error: --flag: …` naming the point by its
    place and coordinates, no traceback, nothing planned."""
    code, _, err = run(argv)
    assert code == 2 and message in err and "Traceback" not in err, err


def test_a_shots_file_is_planned_and_refused_where_shots_are_not(
    tmp_path, capsys, monkeypatch
) -> None:
    """A scenario file with points: `plan` plans it (flags --via replace its inner points),
    `scenario` writes it back, `serve` serves it (with --stop-at); the commands that plan
    moves only refuse it, exit 2."""
    import samen_viz.app as app
    from samen_viz.cli import build_parser, case_from_args

    path = _file(tmp_path, "[move]\npoints = [[5, 6, -0.1], [5, 6, -0.5], [5, 5.5, -1]]\n")
    args = build_parser().parse_args(["plan", "--scenario", path, "--via", "5.2", "6", "-0.4"])
    assert case_from_args(args, shots=True).scenario.points[1] == (5.2, 6.0, -0.4)
    code, out, _ = run(["scenario", "--scenario", path])
    assert code == 0 and "points = [[5.0, 6.0, -0.1], [5.0, 6.0, -0.5]" in out
    served = []
    monkeypatch.setattr(app, "serve", lambda **kwargs: served.append(kwargs["case"]))
    code, _, _ = run(["serve", "--port", "0", "--scenario", path, "--stop-at", "5", "6", "-0.3"])
    assert code == 0 and served[0].scenario.points[1] == (5.0, 6.0, -0.3)
    assert served[0].scenario.passes == (False, False, False)
    for argv in (["report", "--out", str(tmp_path / "r")], ["bench"]):
        code, _, err = run([*argv, "--scenario", path])
        assert code == 2 and f"error: {path} is a shot through 3 points; samen-viz " in err
