"""Random command lines for `samen-viz plan` and `track`, and the invariants of what they print.

Shared by the property-based test (few examples) and by longer fuzz runs (many).
"""

from __future__ import annotations

import contextlib
import io
import json
import math

import numpy as np
from hypothesis import strategies as st

from samen_viz.cli import main
from samen_viz.config import preset

ROBOT = preset().robot
GARBAGE = ["nan", "inf", "-inf", "abc", "", "1e308", "-1e308", "0x10", "--", "1,5"]


def _number(valid: st.SearchStrategy[float], edges: list[float]) -> st.SearchStrategy[str]:
    """A flag value: mostly sensible, sometimes an edge, sometimes garbage."""
    return st.one_of(
        valid.map(lambda x: f"{x:.6g}"),
        st.sampled_from([f"{e:g}" for e in edges]),
        st.sampled_from(GARBAGE),
    )


COORD = {
    "x": _number(st.floats(0.5, 9.5), [0.0, 10.0, -0.1, 10.5]),
    "y": _number(st.floats(0.5, 11.5), [0.0, 12.0, -1.0, 13.0]),
    "z": _number(st.floats(-2.9, -0.05), [0.0, -0.0, -0.001, -3.0, -3.01, 1.0]),
}


@st.composite
def _point(draw) -> list[str]:
    return [draw(COORD[axis]) for axis in "xyz"]


def _flag(name: str, value: st.SearchStrategy) -> st.SearchStrategy[list[str]]:
    def as_list(v):
        return [name, *v] if isinstance(v, list) else [name, v]

    return st.one_of(st.just([]), value.map(as_list))


SCENARIO_FLAGS = [
    _flag("--start", _point()),
    _flag("--goal", _point()),
    _flag("--eps", _number(st.floats(0.0, 0.5), [0.0, 100.0, 100.1, -0.01])),
    _flag("--nodes", st.sampled_from(["10", "20", "30", "9", "241", "0", "-5", "1e6", "3.5"])),
]
TRACK_FLAGS = [
    _flag("--kp", _number(st.floats(0.0, 30000.0), [0.0, 1e7, 1.1e7, -1.0])),
    _flag("--kd", _number(st.floats(0.0, 1000.0), [0.0, 1e5, 2e5])),
    _flag("--smc-k", _number(st.floats(0.0, 500.0), [0.0, 1e5, -3.0])),
    _flag("--smc-phi", _number(st.floats(0.001, 0.5), [0.0, 100.0, 1e-9])),
    _flag("--wind", _number(st.floats(-20.0, 20.0), [1000.0, -1000.0, 1001.0])),
    _flag("--gust", _number(st.floats(0.0, 20.0), [1000.0, 1e308])),
    _flag("--rate", _number(st.floats(200.0, 2000.0), [100.0, 10000.0, 99.0, 0.001])),
    _flag("--settle", _number(st.floats(0.0, 0.5), [0.0, 10.0, 10.5, 1e308])),
    _flag("--seed", st.sampled_from(["0", "7", "-1", "2.5", str(2**64)])),
    _flag("--mass-error", _number(st.floats(-0.5, 0.5), [-1.0, 10.0, 11.0])),
    _flag("--path", st.sampled_from(["optimal", "linear", "all", "spiral"])),
]


@st.composite
def command_lines(draw) -> list[str]:
    """``plan`` or ``track`` with a random subset of flags, valid or not, always ``--json``."""
    command = draw(st.sampled_from(["plan", "track"]))
    flags = SCENARIO_FLAGS + (TRACK_FLAGS if command == "track" else [])
    argv = [command, "--json"]
    for flag in flags:
        argv += draw(flag)
    if command == "plan" and draw(st.booleans()):
        argv.append("--indirect")
    return argv


def run(argv: list[str]) -> tuple[int, str, str]:
    """Run the command line in-process: (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def _trajectories(plan: dict) -> list[tuple[str, dict]]:
    items = [(name, p) for name, p in plan["paths"].items()]
    if "optimal" in plan:
        items.append(("optimal", plan["optimal"]))
    return [(name, p) for name, p in items if p.get("ok") and p["t_s"]]


def violations(argv: list[str], stdout: str) -> list[str]:
    """What an exit-0 output breaks of the promises (empty when it keeps them all)."""
    data = json.loads(stdout)
    bad = []
    if argv[0] == "plan":
        eps, rd = data["scenario"]["move"]["eps"], ROBOT.drum_radius
        lo, hi = ROBOT.box_min, ROBOT.box_max
        for name, p in _trajectories(data):
            t, pos = np.array(p["t_s"]), np.array(p["p_m"])
            v, T = np.array(p["v_mps"]), np.array(p["tensions_N"])
            if np.abs(v).max() > ROBOT.v_max * (1 + 1e-9):
                bad.append(f"{name}: |v| = {np.abs(v).max():.9g} m/s")
            box = max(float(np.max(lo - pos)), float(np.max(pos - hi)))
            if box > 1e-9:
                bad.append(f"{name}: {box:.3g} m outside the box")
            if T.min() < ROBOT.tension_min * (1 - 1e-9) or T.max() > ROBOT.tension_max * (1 + 1e-9):
                bad.append(f"{name}: tension {T.min():.6g}…{T.max():.6g} N")
            J = t[-1] + eps**2 * float(np.sum(np.diff(t)[:, None] * (rd * T[:-1]) ** 2))
            if name == "optimal" and abs(J / p["cost"] - 1.0) > 1e-6:
                bad.append(f"{name}: cost {p['cost']!r} but the arrays give {J!r}")
            # a classic path's J is its timed motion's own (CONVENTIONS.md); its held 1 ms
            # samples average each bang-bang switch, so they sum a little less
            if name != "optimal" and not J * (1 - 1e-9) <= p["cost"] <= J * 1.05:
                bad.append(f"{name}: cost {p['cost']!r} but the arrays give {J!r}")
        move = data["scenario"]["move"]  # a shot's has its points in place of start, goal
        points = move.get("points") or [move["start"], move["goal"]]
        start, goal = points[0], points[-1]
        fit = data.get("fit")
        if fit is not None and goal[2] > start[2] and fit["ok"]:
            bad.append("a cycloid fit for a goal above the start")
        ind = data.get("indirect")
        applicable = ind is not None and ind["code"] != "not_applicable"
        if ind is not None and not applicable and (ind["ok"] or not ind["reason"]):
            bad.append("an inapplicable cross-check reported as solved or without a reason")
        if applicable and eps == 0.0:
            bad.append("the indirect cross-check applied at ε = 0")
        if applicable and ind["ok"] and ind["time_rel_diff"] > 1e-2:
            bad.append(f"a 'cross-check' whose t_f differs by {ind['time_rel_diff']:.2g}")
    else:
        for r in data["runs"]:
            e = np.array(r["error_m"])
            if not math.isclose(r["mae_m"], float(np.mean(e)), rel_tol=1e-9, abs_tol=1e-15):
                bad.append(f"{r['path']} {r['controller']}: MAE is not the mean of e_k")
            if not 0.0 <= r["saturated_fraction"] <= 1.0:
                bad.append(f"{r['path']} {r['controller']}: saturated share out of [0, 1]")
    return bad
