"""Scenario files: a written file reads back to an equal case, a missing key is the preset's,
and every mistake names the file, the key and the limit."""

from __future__ import annotations

import dataclasses
import json
import math
import sys

import pytest
from hypothesis import HealthCheck, given, reject, settings
from hypothesis import strategies as st

from samen_viz.config import PRESETS, RobotParams, Scenario, preset
from samen_viz.control import PID, SlidingMode
from samen_viz.errors import InvalidParameterError, ScenarioFileError
from samen_viz.outcome import Code
from samen_viz.params import params_of
from samen_viz.scenario_file import (
    KEYS,
    SHOT_KEYS,
    case_from_dict,
    case_to_dict,
    case_to_toml,
    load_case,
    scenario_to_dict,
)
from samen_viz.scenario_file.keys import move_keys
from samen_viz.sim import PlantParams, SimSettings
from samen_viz.study.case import Case

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

TRACKING = {"pid": PID, "smc": SlidingMode, "plant": PlantParams, "sim": SimSettings}


# --------------------------------------------------------------------------------------------
# the round trip
# --------------------------------------------------------------------------------------------


def _floats(lo: float, hi: float, *, lo_open: bool = False) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False, exclude_min=lo_open)


def _param_value(p) -> st.SearchStrategy:
    if p.integer:
        return st.integers(int(p.lo), int(p.hi))
    if p.vector:
        return st.tuples(*[_floats(p.lo, p.hi)] * 3)
    return _floats(p.lo, p.hi, lo_open=p.lo_open)


@st.composite
def cases(draw) -> Case:
    """A valid case: a rectangular frame anywhere, any bounds that let the robot hang, points
    inside it, and every tracking setting anywhere in its accepted range."""
    x0, y0 = draw(_floats(-50.0, 50.0)), draw(_floats(-50.0, 50.0))
    w, d = draw(_floats(2.0, 30.0)), draw(_floats(2.0, 30.0))
    anchors = ((x0, y0, 0.0), (x0 + w, y0, 0.0), (x0 + w, y0 + d, 0.0), (x0, y0 + d, 0.0))
    torque_min = draw(_floats(1e-3, 1.0))
    robot = RobotParams(
        anchors=anchors,
        mass=draw(_floats(0.1, 20.0)),
        drum_radius=draw(_floats(0.01, 0.5)),
        torque_min=torque_min,
        torque_max=torque_min * draw(_floats(100.0, 1e4)),
        v_max=draw(_floats(0.1, 20.0)),
        floor_z=draw(_floats(-20.0, -0.5)),
    )

    def point() -> tuple[float, float, float]:
        fx, fy, fz = (draw(_floats(0.2, 0.8)) for _ in range(3))
        return (x0 + fx * w, y0 + fy * d, robot.floor_z * fz)

    scenario = Scenario(
        robot=robot,
        start=point(),
        goal=point(),
        eps=draw(_floats(0.0, 100.0)),
        nodes=draw(st.integers(10, 240)),
        preset=draw(st.sampled_from(list(PRESETS))),
    )
    parts = {
        part: cls(**{p.name: draw(_param_value(p)) for p in params_of(cls)})
        for part, cls in TRACKING.items()
    }
    try:
        return Case(scenario=scenario, **parts)
    except InvalidParameterError:  # a point where this robot cannot hang
        reject()


@pytest.mark.parametrize("name", list(PRESETS))
def test_a_preset_reads_back_exactly(name: str) -> None:
    """Each preset's file, and its JSON block, read back to an equal case."""
    case = Case(scenario=preset(name))
    assert load_case(case_to_toml(case)) == case
    assert load_case(json.loads(json.dumps(case_to_dict(case)))) == case


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(case=cases())
def test_a_random_case_reads_back_exactly(case: Case) -> None:
    """Any valid case: its TOML and its JSON read back to an equal case, and writing that
    again gives the same text (so no sign of a zero or last bit is lost either)."""
    text = case_to_toml(case)
    back = load_case(text)
    assert back == case
    assert case_to_toml(back) == text
    assert load_case(json.loads(json.dumps(case_to_dict(case)))) == case


def test_the_keys_are_the_dataclass_fields() -> None:
    """[robot] has RobotParams' fields, [move] the Scenario's (its robot and preset are the
    section and the top key; its via, a shot's inner points, is written with the start and
    goal as the shot's points and passes, in their place), [tracking] every field of the four
    settings dataclasses but the controllers' names: in that order, each with its unit where
    it has one."""
    names = {s: [k.name for k in keys] for s, keys in KEYS.items()}
    assert names["robot"] == [f.name for f in dataclasses.fields(RobotParams)]
    assert names["move"] == [
        f.name for f in dataclasses.fields(Scenario) if f.name not in ("robot", "preset", "via")
    ]
    assert [k.name for k in move_keys(shot=True)] == ["points", "passes", "eps", "nodes"]
    assert all(hasattr(Scenario(), k.name) for k in SHOT_KEYS)  # its properties
    assert names["tracking"] == [
        f.name for cls in TRACKING.values() for f in dataclasses.fields(cls) if f.name != "name"
    ]
    for key in KEYS["robot"]:  # RobotParams declares no Params: the file's table gives these
        assert key.unit and key.doc, f"robot.{key.name} has no unit or words in scenario_file"


def test_the_written_file_has_every_key_with_its_unit() -> None:
    """The TOML parses to exactly case_to_dict, and every key's line says its unit."""
    case = Case()
    text = case_to_toml(case)
    assert tomllib.loads(text) == case_to_dict(case)
    lines = {line.split(" = ")[0]: line for line in text.splitlines() if " = " in line}
    assert lines["mass"] == "mass = 2.0  # kg, end-effector (camera) mass"
    assert lines["kp"].startswith("kp = 9600.0  # N/m, ")
    assert lines["nodes"] == "nodes = 60  # optimal planner's grid nodes"
    for keys in KEYS.values():
        for k in keys:
            assert k.unit in lines[k.name].split("#", 1)[1]


def test_a_number_is_written_as_its_repr() -> None:
    """A float that needs all 17 digits is written with them, and an integer stays one."""
    x = math.nextafter(0.05, 1.0)
    case = Case(scenario=preset().replace(eps=x), plant=PlantParams(seed=2**63 - 1))
    text = case_to_toml(case)
    assert f"eps = {x!r}  #" in text and f"seed = {2**63 - 1}  #" in text
    assert load_case(text).scenario.eps == x


# --------------------------------------------------------------------------------------------
# what is left out, and where it comes from
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(PRESETS))
def test_a_file_with_only_a_goal_is_the_preset_with_that_goal(name: str) -> None:
    """`[move] goal = …` alone: every other value is the preset's (its tracking the defaults
    scaled to its payload, as the command line's preset is: ``case_for``)."""
    from samen_viz.study.case import case_for

    sc = preset(name)
    goal = tuple(float(0.5 * (s + g)) for s, g in zip(sc.start, sc.goal, strict=True))
    text = f'preset = "{name}"\n[move]\ngoal = [{", ".join(map(repr, goal))}]\n'
    assert load_case(text) == case_for(sc.replace(goal=goal))


def test_an_empty_file_is_the_paper_preset() -> None:
    """Nothing at all is the paper preset with the default settings."""
    assert load_case("") == Case()


def test_the_preset_argument_replaces_the_files_base() -> None:
    """`preset=` (the command line's --preset) is the base of what the file leaves out."""
    text = 'preset = "paper"\n[move]\neps = 0.2\n'
    case = load_case(text, preset="traverse")
    assert case == Case(scenario=preset("traverse").replace(eps=0.2))


def test_the_tracking_section_sets_the_settings() -> None:
    """[tracking] keys reach their dataclasses; the others keep their defaults."""
    case = load_case("[tracking]\nkp = 5000\nphi = 0.1\nwind = [0, 1, 0]\nsubsteps = 4\n")
    assert case.pid == PID(kp=5000.0) and case.smc == SlidingMode(phi=0.1)
    assert case.plant == PlantParams(wind=(0.0, 1.0, 0.0)) and case.sim == SimSettings(substeps=4)


def test_files_are_read_by_path_and_json_by_its_scenario_block(tmp_path) -> None:
    """A .toml path (a Path or a str), a .json file's `scenario` block, and the app's Results
    JSON (its plan's block) all give the case written."""
    case = Case(scenario=preset("traverse").replace(eps=0.3), pid=PID(kp=1234.5))
    toml_file = tmp_path / "case.toml"
    toml_file.write_text(case_to_toml(case), encoding="utf-8")
    assert load_case(toml_file) == load_case(str(toml_file)) == case
    plan_json = tmp_path / "plan.json"
    plan_json.write_text(json.dumps({"scenario": case_to_dict(case), "paths": {}}))
    assert load_case(plan_json) == case
    results = tmp_path / "results.json"
    results.write_text(json.dumps({"plan": {"scenario": case_to_dict(case)}, "track": {}}))
    assert load_case(results) == case
    no_suffix = tmp_path / "scenario"
    no_suffix.write_text("[move]\neps = 0.3\n")
    assert load_case(str(no_suffix)) == Case(scenario=preset().replace(eps=0.3))


def test_a_plans_scenario_block_without_a_case_is_its_scenario() -> None:
    """scenario_to_dict (a plan's block when no case is given) reads back with the default
    tracking settings."""
    sc = preset("traverse").replace(nodes=30)
    assert "tracking" not in scenario_to_dict(sc)
    assert case_from_dict(scenario_to_dict(sc)) == Case(scenario=sc)


def test_what_a_file_cannot_say_is_refused_when_written() -> None:
    """A base that is no preset, or a renamed controller, would not read back: refused."""
    with pytest.raises(ScenarioFileError, match="preset must be one of paper"):
        case_to_dict(Case(scenario=Scenario(preset="mine")))
    with pytest.raises(ScenarioFileError, match="cannot name a controller: pid is always 'pid'"):
        case_to_toml(Case(pid=PID(name="mine")))


# --------------------------------------------------------------------------------------------
# every mistake, in words
# --------------------------------------------------------------------------------------------

NARROW = "[robot]\nanchors = [[0, 0, 0], [4, 0, 0], [4, 12, 0], [0, 12, 0]]\n"


@pytest.mark.parametrize(
    ("text", "words", "key"),
    [
        # the file's structure
        ("[robot]\nmass = = 2\n", "s.toml: not valid TOML: Invalid value (at line 2, column 8)",
         None),
        ("[robot]\nmas = 2\n", "s.toml: unknown key robot.mas; did you mean robot.mass?",
         "robot.mas"),
        ("[tracking]\nrate = 500\n", "unknown key tracking.rate; did you mean tracking.rate_hz?",
         "tracking.rate"),
        ("[robot]\nzzz = 1\n", "unknown key robot.zzz; [robot] has anchors, mass, drum_radius, "
         "torque_min, torque_max, v_max, floor_z", "robot.zzz"),
        ("[move]\nmass = 2\n", "unknown key move.mass; mass belongs in [robot]", "move.mass"),
        ("mass = 2\n", "unknown key mass at the top level; it belongs in [robot]", "mass"),
        ("presets = 'paper'\n", "unknown key presets at the top level; did you mean preset?",
         "presets"),
        ("[robots]\nmass = 2\n", "unknown section [robots]; did you mean [robot]?", "robots"),
        ("robot = 3\n", "robot must be a section ([robot]) of keys, got 3", "robot"),
        ('preset = "papr"\n', "preset 'papr' is not a preset; did you mean 'paper'? (known: "
         "paper, traverse, lab, stadium)", "preset"),
        ("preset = 3\n", "preset must be a preset's name (paper, traverse, lab, stadium), "
         "got 3", "preset"),
        # shapes
        ("[robot]\nanchors = [[0, 0, 0], [10, 0, 0], [10, 12, 0]]\n",
         "robot.anchors must be four points [x, y, z] in m, one per cable, got [[0, 0, 0], [10, "
         "0, 0], [10, 12, 0]]", "robot.anchors"),
        ("[robot]\nanchors = [[0, 0, 0], [10, 0], [10, 12, 0], [0, 12, 0]]\n",
         "robot.anchors[1] must be three numbers [x, y, z] in m, got [10, 0]", "robot.anchors"),
        ("[move]\nstart = [5, 6]\n", "move.start must be three numbers [x, y, z] in m, got [5, 6]",
         "move.start"),
        ('[move]\ngoal = "5, 6, -1"\n',
         "move.goal must be three numbers [x, y, z] in m, got '5, 6, -1'", "move.goal"),
        ("[tracking]\nwind = [1, 2]\n",
         "tracking.wind must be three numbers [x, y, z] in N, got [1, 2]", "tracking.wind"),
        # types
        ('[robot]\nmass = "two"\n', "robot.mass must be a number in kg, got 'two'", "robot.mass"),
        ('[move]\nnodes = "60"\n', "move.nodes must be an integer, got '60'", "move.nodes"),
        ("[tracking]\nkp = true\n", "tracking.kp must be a number in N/m, got True", "tracking.kp"),
        ("[move]\nstart = [5, 6, true]\n",
         "move.start must be three numbers [x, y, z] in m, got [5, 6, True]", "move.start"),
        ("[robot]\nmass = nan\n", "robot.mass must be a finite number, got nan", "robot.mass"),
        # the dataclasses' ranges, their fields named as the file's keys
        ("[robot]\nmass = -1\n", "s.toml: robot.mass must be above 0, got -1", "robot.mass"),
        ("[robot]\ntorque_max = 0.01\n",
         "robot.torque_max (0.01 N·m) must exceed torque_min (0.05 N·m)", "robot.torque_max"),
        ("[robot]\nfloor_z = 1\n",
         "robot.floor_z must be below the lowest anchor (z = 0 m) by more than 0.001 m, got 1.0 m",
         "robot.floor_z"),
        ("[move]\neps = 1e9\n", "move.eps must be from 0 to 100 1/(N·m), got 1e+09 1/(N·m)",
         "move.eps"),
        ("[move]\nnodes = 5\n", "move.nodes must be from 10 to 240, got 5", "move.nodes"),
        ("[move]\nnodes = 60.5\n", "move.nodes must be an integer, got 60.5", "move.nodes"),
        ("[tracking]\nkp = -1\n", "tracking.kp must be from 0 to 1e+07 N/m, got -1 N/m",
         "tracking.kp"),
        ("[tracking]\nphi = 0\n", "tracking.phi must be above 0 and at most 100 m/s, got 0 m/s",
         "tracking.phi"),
        ("[tracking]\nwind = [1, 2, 2000]\n", "tracking.wind z must be from -1000 to 1000 N, got "
         "2000 N", "tracking.wind"),
        ("[tracking]\nrate_hz = 50\n", "tracking.rate_hz must be from 100 to 10000 Hz, got 50 Hz",
         "tracking.rate_hz"),
        ("[tracking]\nseed = -1\n", "tracking.seed must be from 0 to 9223372036854775807, got -1",
         "tracking.seed"),
        ("[tracking]\nmass_error = -1\n",
         "tracking.mass_error must be above -1 and at most 10, got -1", "tracking.mass_error"),
        # the points in the robot's workspace
        ("[move]\nstart = [20, 6, -1]\n",
         "move.start x = 20 m is outside the frame, which spans 0 … 10 m", "move.start"),
        (NARROW, "move.start x = 5 m is outside the frame, which spans 0 … 4 m (the preset's "
         "start: the file does not set move.start)", "move.start"),
        ("[move]\ngoal = [5, 6, -0.05]\n",
         "[move]: start and goal must be at least 0.001 m apart, they are 0 m apart", None),
    ],
)  # fmt: skip
def test_each_mistake_names_the_file_the_key_and_the_limit(
    text: str, words: str, key: str | None
) -> None:
    """The error is a ScenarioFileError (an InvalidParameterError), starts with the file's
    name, and says what is wrong with which key, with the limit."""
    with pytest.raises(ScenarioFileError) as info:
        load_case(text, name="s.toml")
    message = str(info.value)
    assert message.startswith("s.toml: ") and words in message, message
    assert info.value.key == key and info.value.file == "s.toml"
    assert isinstance(info.value, InvalidParameterError)


def test_a_point_out_of_reach_keeps_its_code() -> None:
    """The workspace's code survives the file's words (the atlas and the app read codes)."""
    with pytest.raises(ScenarioFileError) as info:
        load_case("[move]\ngoal = [5, 6, -4]\n")
    assert info.value.code == Code.BELOW_FLOOR
    assert str(info.value).startswith("the scenario text: move.goal z = -4 m is below the floor")


@pytest.mark.parametrize(
    ("name", "content", "words"),
    [
        ("missing.toml", None, "cannot read the scenario file '{path}': No such file"),
        ("latin.toml", b"[move]\n# \xe9\n", "{path}: not UTF-8 text"),
        ("bad.json", b"{", "{path}: not valid JSON: Expecting property name"),
        ("list.json", b"[1]", "{path}: a JSON object is needed, got [1]"),
        ("none.json", b'{"paths": {}}', "{path}: no scenario block (a JSON file is read by"),
        ("str.json", b'{"scenario": "paper"}', "{path}: its scenario block must be an object"),
        ("old.json", b'{"scenario": {"start_m": [5, 6, -1]}}',
         "{path}: unknown key start_m at the top level"),
    ],
)  # fmt: skip
def test_a_file_that_cannot_be_read_says_why(tmp_path, name, content, words) -> None:
    """Missing, not UTF-8, not JSON, no scenario block, an old block: each in words."""
    path = tmp_path / name
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(ScenarioFileError) as info:
        load_case(path)
    assert words.format(path=path) in str(info.value)


def test_an_unknown_preset_argument_is_the_presets_error() -> None:
    """A base given by the caller (--preset) that is no preset: config's own error."""
    with pytest.raises(InvalidParameterError, match="unknown preset 'moon'; known presets"):
        load_case("", preset="moon")


def test_the_readmes_example_is_a_scenario_file() -> None:
    """The README's example reads as the case it describes."""
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    (block,) = re.findall(r"```toml\n(.*?)```", readme, flags=re.S)
    from samen_viz.study.case import scaled_to_mass

    base = preset("paper")
    pid, smc, plant, sim = scaled_to_mass(2.5)  # the keys it leaves out: scaled to 2.5 kg
    assert load_case(block) == Case(
        scenario=base.replace(
            robot=dataclasses.replace(base.robot, mass=2.5), goal=(5.2, 5.8, -0.8), eps=0.1
        ),
        pid=dataclasses.replace(pid, kp=5000.0),
        smc=smc,
        plant=dataclasses.replace(plant, wind=(0.0, 4.0, 0.0)),
        sim=sim,
    )


# --------------------------------------------------------------------------------------------
# a shot through several points (issue 21): [move] points and passes
# --------------------------------------------------------------------------------------------

SHOT = ((5.0, 6.0, -0.05), (5.1, 5.9, -0.3), (5.3, 5.7, -0.3), (5.2, 5.8, -0.55))


def test_a_shots_file_has_points_and_passes_and_reads_back_exactly() -> None:
    """A shot writes [move] points and passes in place of start and goal, with their units,
    and reads back to an equal case (TOML and JSON); a move's file has no points at all."""
    sc = preset().with_points(SHOT, [False, True, False, False])
    case = Case(scenario=sc)
    text = case_to_toml(case)
    move = tomllib.loads(text)["move"]
    assert list(move) == ["points", "passes", "eps", "nodes"]
    assert move["points"] == [list(p) for p in SHOT]
    assert move["passes"] == [False, True, False, False]
    assert "passes = [false, true, false, false]  # per point: " in text
    assert load_case(text) == case and case_to_toml(load_case(text)) == text
    assert load_case(json.loads(json.dumps(case_to_dict(case)))) == case
    assert list(case_to_dict(Case())["move"]) == ["start", "goal", "eps", "nodes"]


def test_passes_left_out_are_stops_and_two_points_are_a_move() -> None:
    """`points` alone: every point a stop; two points: the move of that start and goal, equal
    to one written with start and goal."""
    shot = load_case("[move]\npoints = [[5, 6, -0.05], [5.1, 5.9, -0.3], [5.2, 5.8, -0.55]]\n")
    assert shot.scenario.passes == (False, False, False) and shot.scenario.is_shot
    two = load_case("[move]\npoints = [[5, 6, -0.05], [5.2, 5.8, -0.8]]\n")
    assert two == load_case("[move]\nstart = [5, 6, -0.05]\ngoal = [5.2, 5.8, -0.8]\n")
    assert not two.scenario.is_shot


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(
    points=st.lists(
        st.tuples(_floats(1.0, 9.0), _floats(1.0, 11.0), _floats(-2.9, -0.05)),
        min_size=2,
        max_size=20,
    ),
    flags=st.lists(st.booleans(), min_size=20, max_size=20),
)
def test_a_random_shot_reads_back_exactly(points, flags) -> None:
    """Any valid shot of 2 to 20 points, any passes: write → read is the same case."""
    passes = [False, *flags[1 : len(points) - 1], False][: len(points)]
    try:
        case = Case(scenario=preset().with_points(points, passes))
    except InvalidParameterError:  # two points too close, one out of reach
        reject()
    text = case_to_toml(case)
    assert load_case(text) == case and case_to_toml(load_case(text)) == text


@pytest.mark.parametrize(
    ("text", "words", "key"),
    [
        ("[move]\npoints = [[5, 6, -0.05]]\n",
         "move.points must be 2 to 20 points [x, y, z] in m, start to goal, got [[5, 6, -0.05]]",
         "move.points"),
        ("[move]\npoints = [" + ", ".join(["[5, 6, -1]"] * 21) + "]\n",
         "move.points must be 2 to 20 points", "move.points"),
        ("[move]\npoints = [[5, 6, -0.05], [5, 6]]\n",
         "move.points[1] must be three numbers [x, y, z] in m, got [5, 6]", "move.points"),
        ("[move]\npoints = [[5, 6, -0.05], [5, 6, -1]]\ngoal = [5, 6, -1]\n",
         "move.points and move.goal are both given: move.points is the whole shot, its start "
         "and goal included, so give either move.points or move.start and move.goal",
         "move.points"),
        ("[move]\npasses = [false, false]\n",
         "move.passes says which of move.points are passed, and the file gives no move.points",
         "move.passes"),
        ("[move]\npoints = [[5, 6, -0.05], [5, 6, -0.5], [5, 6, -1]]\npasses = [false, true]\n",
         "move.passes must have one true or false per point of move.points (3), got 2",
         "move.passes"),
        ("[move]\npoints = [[5, 6, -0.05], [5, 6, -0.5], [5, 6, -1]]\n"
         "passes = [false, true, true]\n",
         "move.passes[2] must be false: a shot ends at rest (its first and last points are "
         "stops), got true", "move.passes"),
        ("[move]\npoints = [[5, 6, -0.05], [5, 6, -1]]\npasses = [0, 0]\n",
         "move.passes must be a list of true (passed) or false (a stop), one per point, got "
         "[0, 0]", "move.passes"),
        ("[move]\npoints = [[5, 6, -0.05], [5, 6, -4], [5, 6, -1]]\n",
         "move.points: point 2 of 3 (5, 6, -4) m: z = -4 m is below the floor at z = -3 m",
         "move.points"),
        ("[move]\npoints = [[5, 6, -0.05], [0.05, 0.05, -2.9], [5, 6, -1]]\n",
         "move.points: point 2 of 3 (0.05, 0.05, -2.9) m is out of reach: the robot cannot hang",
         "move.points"),
        ("[move]\npoints = [[5, 6, -0.05], [5, 6, -1], [5, 6, -1]]\n",
         "move.points: point 3 of 3 (5, 6, -1) m is 0 m from point 2 before it: consecutive "
         "points must be at least 0.001 m apart (a segment of zero length)", "move.points"),
        ("[move]\npoints = [[5, 6, 0.5], [5, 6, -1]]\n",
         "move.points: start z = 0.5 m is at or above the anchor plane", "move.points"),
    ],
)  # fmt: skip
def test_each_mistake_in_a_shot_names_the_key_and_the_point(
    text: str, words: str, key: str
) -> None:
    """A shot's mistakes: the count, a point's shape, points with start or goal, passes that
    do not fit the points or pass at an end, a point out of the workspace or repeated — each
    naming the file, the key and the point by its place in the shot."""
    with pytest.raises(ScenarioFileError) as info:
        load_case(text, name="s.toml")
    message = str(info.value)
    assert message.startswith("s.toml: ") and words in message, message
    assert info.value.key == key


def test_a_loop_back_to_an_earlier_point_is_a_shot() -> None:
    """Back to the start through another point: not a repeat (only consecutive points are)."""
    case = load_case("[move]\npoints = [[5, 6, -0.5], [5, 6.5, -1], [5, 6, -0.5]]\n")
    assert case.scenario.start == case.scenario.goal
