"""The winch commands: lengths, rates, tensions, torques and drum angles of every motion, the
CSV a motor controller reads and the ``--cables`` files of the command line."""

from __future__ import annotations

import csv
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from samen_viz.cli import main
from samen_viz.config import PATH_NAMES, preset
from samen_viz.study.case import Case
from samen_viz.trajectory import Trajectory, uniform_times
from samen_viz.winch import CSV_COLUMNS, winch_commands

ROBOT = preset().robot
ANCHORS = np.array([(0.0, 0.0, 0.0), (10.0, 0.0, 0.0), (10.0, 12.0, 0.0), (0.0, 12.0, 0.0)])
"""The paper preset's anchors in cable order [m], written out (CONVENTIONS.md)."""

HEADER = [
    "t_s",
    *(f"L{i}_m" for i in range(4)),
    *(f"dL{i}_m_per_s" for i in range(4)),
    *(f"T{i}_N" for i in range(4)),
    *(f"tau{i}_N_m" for i in range(4)),
    *(f"theta{i}_rad" for i in range(4)),
]
"""The documented CSV header, written out."""


@pytest.fixture(scope="module")
def tracked(paper_plan):
    """The paper plan's straight line tracked by both controllers."""
    from samen_viz.study.track import track_case

    return track_case(Case(), paper_plan, ("linear",))


def _distances(p: np.ndarray) -> np.ndarray:
    return np.sqrt(((p[:, None, :] - ANCHORS[None, :, :]) ** 2).sum(axis=2))


def _read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    with path.open(newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array([[float(x) for x in row] for row in rows[1:]])


def _length_accel(p: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """L̈_i = d²‖a_i − p‖/dt² = ((p − a_i)·p̈ + ‖v‖² − L̇_i²)/L_i [m/s²]. Shape (N, 4)."""
    d = p[:, None, :] - ANCHORS[None]
    length = np.linalg.norm(d, axis=2)
    rate = np.einsum("nij,nj->ni", d, v) / length
    return (np.einsum("nij,nj->ni", d, a) + (v**2).sum(axis=1)[:, None] - rate**2) / length


def test_lengths_are_the_distances_to_the_anchors(paper_plan, tracked) -> None:
    """L_i = ‖p − a_i‖ recomputed from the positions, for every planned path and for the
    tracked runs' actual positions; the tensions are the motion's own."""
    for name, traj in paper_plan.trajectories().items():
        cmd = winch_commands(ROBOT, traj)
        assert cmd.name == name and cmd.length.shape == (len(traj.t), 4)
        np.testing.assert_allclose(cmd.length, _distances(traj.p), rtol=1e-14)
        np.testing.assert_array_equal(cmd.t, traj.t)
        np.testing.assert_array_equal(cmd.tension, traj.tensions)
    for run in tracked.results:
        cmd = tracked.cables(run)
        assert cmd.name == f"linear-{run.controller}"
        np.testing.assert_allclose(cmd.length, _distances(run.p), rtol=1e-14)
        np.testing.assert_array_equal(cmd.tension, run.tensions)


def test_rates_are_the_central_differences_of_the_lengths(paper_plan) -> None:
    """dL/dt from the velocity equals the central differences of the lengths on each planned
    path's 1 ms grid, within their Taylor remainder: h/2 × the spread of L̈ over the three
    samples (L̈ jumps where the held tensions do) + h² max |L̈| — tied to the step h."""
    for name, traj in paper_plan.trajectories().items():
        cmd = winch_commands(ROBOT, traj)
        fd = np.gradient(cmd.length, traj.t, axis=0)[1:-1]  # second order, also the short end
        h = np.maximum(np.diff(traj.t)[1:], np.diff(traj.t)[:-1])[:, None]
        ldd = _length_accel(traj.p, traj.v, traj.a)
        window = np.stack([ldd[:-2], ldd[1:-1], ldd[2:]])
        bound = h / 2 * (window.max(axis=0) - window.min(axis=0)) + h**2 * np.abs(ldd).max()
        err = np.abs(fd - cmd.rate[1:-1])
        assert np.all(err <= bound), (name, (err / bound).max())
        assert np.median(err) < 1e-3 * np.abs(cmd.rate).max(), name  # not a loose bound alone
        np.testing.assert_array_equal(cmd.rate[0], 0.0)  # at rest at both ends
        np.testing.assert_allclose(cmd.rate[-1], 0.0, atol=1e-12)


def test_rates_converge_to_the_differences_at_second_order() -> None:
    """On a smooth motion (a sine along a slanted line) the central differences approach
    dL/dt as h²: halving the step divides the largest difference by 4."""
    p0, d, amp, w = np.array([5.0, 6.0, -1.0]), np.array([0.6, -0.48, 0.64]), 0.4, 9.0

    def commands(dt: float):
        t = uniform_times(1.0, dt)
        s = amp * np.sin(w * t)[:, None]
        traj = Trajectory(
            t=t,
            p=p0 + s * d,
            v=amp * w * np.cos(w * t)[:, None] * d,
            a=-(w**2) * s * d,
            tensions=np.ones((len(t), 4)),
        )
        cmd = winch_commands(ROBOT, traj)
        return np.abs(np.gradient(cmd.length, t, axis=0) - cmd.rate)[1:-1].max()

    coarse, fine = commands(1e-3), commands(5e-4)
    assert coarse < (1e-3) ** 2 * amp * w**3  # h² |p'''|, the Taylor remainder's scale
    assert 3.8 < coarse / fine < 4.2


def test_torques_and_drum_angles_follow_the_drum_radius(paper_plan) -> None:
    """τ = r_d T, and θ starts at 0 and is ΔL / r_d (positive paying out), for the preset's
    drum and for another one (nothing assumes 5 cm)."""
    traj = paper_plan.trajectories()["optimal"]
    for r_d in (0.05, 0.08):
        robot = dataclasses.replace(ROBOT, drum_radius=r_d)
        cmd = winch_commands(robot, traj)
        assert cmd.drum_radius == r_d
        np.testing.assert_allclose(cmd.torque, r_d * traj.tensions, rtol=1e-15)
        np.testing.assert_array_equal(cmd.drum_angle[0], 0.0)
        length = _distances(traj.p)
        np.testing.assert_allclose(
            cmd.drum_angle, (length - length[0]) / r_d, rtol=1e-9, atol=1e-12
        )
    # the paper's move goes down and towards anchor 1: cables 0, 1 reel in (θ < 0), 2, 3 pay
    # out (θ > 0), each by its length change over the drum's radius
    np.testing.assert_array_equal(np.sign(cmd.drum_angle[-1]), [-1, -1, 1, 1])
    change = _distances(np.array([preset().goal]))[0] - _distances(np.array([preset().start]))[0]
    np.testing.assert_allclose(cmd.drum_angle[-1], change / 0.08, rtol=1e-9)


def test_the_csv_reads_back_to_the_same_numbers(paper_plan, tmp_path) -> None:
    """The file has the documented header (units in the names) and one row per sample that
    reads back with the csv module to the commands, to 1e-12 relative."""
    cmd = winch_commands(ROBOT, paper_plan.trajectories()["brachistochrone"])
    path = cmd.write_csv(tmp_path / "b.csv")
    header, table = _read_csv(path)
    assert header == HEADER == list(CSV_COLUMNS)
    assert table.shape == (len(cmd.t), 21)
    col = {name: table[:, k] for k, name in enumerate(header)}
    np.testing.assert_allclose(col["t_s"], cmd.t, rtol=1e-12, atol=0)
    for i in range(4):
        for name, values in (
            (f"L{i}_m", cmd.length),
            (f"dL{i}_m_per_s", cmd.rate),
            (f"T{i}_N", cmd.tension),
            (f"tau{i}_N_m", cmd.torque),
            (f"theta{i}_rad", cmd.drum_angle),
        ):
            np.testing.assert_allclose(col[name], values[:, i], rtol=1e-12, atol=0)
    # and the lengths are the distances from the trajectory's own positions
    p = paper_plan.trajectories()["brachistochrone"].p
    np.testing.assert_allclose(table[:, 1:5], _distances(p), rtol=1e-12)


def test_the_json_has_the_cables_of_every_path(paper_plan, tracked) -> None:
    """plan's JSON: each path's ``cables`` with the five keys, each an (N, 4) list on the
    path's ``t_s``; a path with no trajectory has them empty. track's: each run's, on its
    ``t_s``."""
    d = json.loads(json.dumps(paper_plan.to_dict()))
    keys = {"length_m", "rate_m_per_s", "tension_N", "torque_N_m", "drum_angle_rad"}
    for obj in (d["optimal"], d["paths"]["brachistochrone"], d["paths"]["linear"]):
        cab = obj["cables"]
        assert set(cab) == keys
        for key in keys:
            assert np.shape(cab[key]) == (len(obj["t_s"]), 4)
        np.testing.assert_allclose(cab["length_m"], _distances(np.array(obj["p_m"])), rtol=1e-14)
        np.testing.assert_allclose(cab["tension_N"], obj["tensions_N"], rtol=0)
    runs = json.loads(json.dumps(tracked.to_dict()))["runs"]
    assert [r["controller"] for r in runs] == ["pid", "smc"]
    for r in runs:
        assert np.shape(r["cables"]["length_m"]) == (len(r["t_s"]), 4)

    from samen_viz.study.plan import plan_case

    up = Case().scenario.replace(goal=(5.2, 5.8, -0.02))  # above the start: no brachistochrone
    plan = plan_case(Case(scenario=up), optimal=False)
    b = plan.to_dict()["paths"]["brachistochrone"]
    assert b["ok"] is False and b["cables"] == {k: [] for k in keys}
    assert set(plan.cables()) == {"linear"}


def test_plan_cables_writes_one_file_per_path(tmp_path, capsys) -> None:
    """``plan --json --cables D/move.csv`` writes D/move-<path>.csv for the three paths, each
    the path's commands of the JSON it printed; stdout stays one JSON object."""
    assert main(["plan", "--json", "--cables", str(tmp_path / "move.csv")]) == 0
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(f"move-{n}.csv" for n in PATH_NAMES)
    for name in PATH_NAMES:
        obj = out["optimal"] if name == "optimal" else out["paths"][name]
        header, table = _read_csv(tmp_path / f"move-{name}.csv")
        assert header == HEADER
        np.testing.assert_allclose(table[:, 0], obj["t_s"], rtol=1e-12, atol=0)
        np.testing.assert_allclose(table[:, 1:5], _distances(np.array(obj["p_m"])), rtol=1e-12)
        np.testing.assert_allclose(table[:, 9:13], obj["tensions_N"], rtol=1e-12)
        assert f"wrote {tmp_path / f'move-{name}.csv'}" in captured.err


def test_track_cables_writes_one_file_per_run(tmp_path, capsys) -> None:
    """``track --path linear --cables FILE.csv`` writes FILE-linear-pid.csv and
    FILE-linear-smc.csv: each run's grid, from the start's lengths to near the goal's."""
    assert main(["track", "--json", "--path", "linear", "--cables", str(tmp_path / "m.csv")]) == 0
    runs = {r["controller"]: r for r in json.loads(capsys.readouterr().out)["runs"]}
    start, goal = np.array([Case().scenario.start, Case().scenario.goal], dtype=float)
    for ctrl in ("pid", "smc"):
        header, table = _read_csv(tmp_path / f"m-linear-{ctrl}.csv")
        assert header == HEADER
        np.testing.assert_allclose(table[:, 0], runs[ctrl]["t_s"], rtol=1e-12, atol=0)
        np.testing.assert_allclose(table[:, 1:5], runs[ctrl]["cables"]["length_m"], rtol=1e-12)
        np.testing.assert_allclose(table[0, 1:5], _distances(start[None])[0], rtol=1e-12)
        np.testing.assert_allclose(table[-1, 1:5], _distances(goal[None])[0], atol=1e-3)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m-linear-pid.csv", "m-linear-smc.csv"]


@pytest.mark.parametrize("command", ["plan", "track"])
@pytest.mark.parametrize(
    ("where", "message"),
    [
        ("missing/move.csv", "does not exist"),
        ("", "is a folder, not a file"),
        ("move.txt", "must name a .csv file"),
        ("dir/move.csv", "'{tmp}/dir/move-linear{ctrl}.csv' is a folder, not a file"),
    ],
)
def test_a_bad_cables_path_exits_2_before_any_solve(
    tmp_path, capsys, monkeypatch, command, where, message
) -> None:
    """A folder that does not exist, a folder for the file (or for one motion's file), a name
    that is not .csv: ``error: --cables …``, exit 2, nothing planned or written."""
    import samen_viz.study.plan

    def no_solve(*args, **kwargs):
        raise AssertionError("planned before checking --cables")

    monkeypatch.setattr(samen_viz.study.plan, "plan_case", no_solve)
    (tmp_path / "dir" / "move-linear.csv").mkdir(parents=True)
    (tmp_path / "dir" / "move-linear-pid.csv").mkdir()
    argv = [command, "--cables", str(tmp_path / where)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    expected = message.format(tmp=tmp_path, ctrl="-pid" if command == "track" else "")
    assert "error: --cables" in err and expected in err and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.rglob("*")) == sorted(
        ["dir", "move-linear.csv", "move-linear-pid.csv"]
    )
