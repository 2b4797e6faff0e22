"""One result convention: ok derived from a code, the code beside the words, on errors too."""

from __future__ import annotations

import pickle

import pytest

from samen_viz.config import RobotParams
from samen_viz.errors import InvalidParameterError, SolverError, WorkspaceError
from samen_viz.outcome import Code
from samen_viz.planning.brachistochrone import solve_cycloid
from samen_viz.robot import validate_point
from samen_viz.study.case import Case
from samen_viz.study.plan import plan_classic


def test_ok_follows_the_code_and_the_old_name_reads_it() -> None:
    """ok is code == OK; available (the old name) says the same and cannot be set."""
    good = solve_cycloid((5.0, 6.0, -0.05), (6.0, 6.0, -1.0))
    bad = solve_cycloid((5.0, 6.0, -1.0), (5.0, 6.0, -1.0))
    assert good.ok and good.code == Code.OK and good.reason is None and good.available
    assert not bad.ok and bad.code == Code.TOO_CLOSE and bad.reason and not bad.available
    with pytest.raises(AttributeError):
        good.available = False  # type: ignore[misc]


def test_a_path_carries_the_code_of_what_stopped_it() -> None:
    """A goal above the start: the brachistochrone path's code is the cycloid's."""
    sc = Case().scenario.replace(start=(5.0, 6.0, -1.5), goal=(5.5, 6.5, -0.6))
    plan = plan_classic(sc)
    b, line = plan.paths["brachistochrone"], plan.paths["linear"]
    assert (b.ok, b.code, line.ok, line.code) == (False, "above_start", True, "ok")
    assert b.to_dict()["code"] == "above_start" and b.to_dict()["ok"] is False


@pytest.mark.parametrize(
    ("point", "code"),
    [
        ((11.0, 6.0, -1.0), Code.OUTSIDE_FRAME),
        ((5.0, 6.0, 0.5), Code.ABOVE_ANCHORS),
        ((5.0, 6.0, -3.5), Code.BELOW_FLOOR),
        ((0.5, 6.0, -0.01), Code.OUT_OF_REACH),
        ((5.0, float("nan"), -1.0), Code.INVALID),
    ],
)
def test_a_refused_point_says_why_as_a_code(point, code: Code) -> None:
    """validate_point's errors carry the code and the parameter's name."""
    with pytest.raises(WorkspaceError) as info:
        validate_point(RobotParams(), point, "goal")
    assert info.value.code == code and info.value.param == "goal"


def test_errors_have_a_default_code_and_survive_pickling() -> None:
    """Each error class has its code; code and param cross a process boundary (Dask)."""
    assert InvalidParameterError("x").code == Code.INVALID
    assert SolverError("x").code == Code.SOLVER_FAILED
    err = pickle.loads(pickle.dumps(InvalidParameterError("w", param="workers")))
    assert (str(err), err.param, err.code) == ("w", "workers", Code.INVALID)


def test_a_bool_in_the_codes_place_is_refused() -> None:
    """Code given as text becomes the constant; the old boolean flag, passed where the code
    now goes, is a TypeError rather than a silent "not ok"."""
    from samen_viz.planning.brachistochrone import Cycloid

    c = Cycloid("above_start", "up", None, None, None, None, None)
    assert c.code is Code.ABOVE_START
    with pytest.raises(TypeError, match=r"must be a samen_viz\.outcome\.Code"):
        Cycloid(True, None, None, None, None, None, None)  # type: ignore[arg-type]
