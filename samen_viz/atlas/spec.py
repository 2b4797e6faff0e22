"""What an atlas computes: a case (the settings of every point) and the start/goal pairs.

The pairs come from a regular grid of goals over the workspace box, from the case's start
(:func:`grid_goals`), or from a CSV file of pairs (:func:`read_pairs`). The spec is checked
when it is built, before any work; a point the robot cannot reach is not an input error but a
row that says why (:mod:`samen_viz.atlas.point`).
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from samen_viz.config import RobotParams
from samen_viz.errors import InvalidParameterError
from samen_viz.study.case import Case
from samen_viz.validate import check_number

FloatArray = NDArray[np.float64]

MAX_POINTS = 100_000
"""Most points of one atlas (at 0.1–3 s a point, a day of two cores is about 60 000)."""

MAX_GRID = 100
"""Most grid points along one axis."""

MAX_CHUNK = 10_000
"""Most points per task."""

DEFAULT_CHUNK = 8
"""Points per task: each task is a few seconds, long against the scheduler's milliseconds."""

PAIR_COLUMNS = ("start_x", "start_y", "start_z", "goal_x", "goal_y", "goal_z")
"""The columns of a ``--pairs`` CSV file, in metres."""


def grid_goals(robot: RobotParams, shape: tuple[int, int, int]) -> FloatArray:
    """Goals at the centres of an NX × NY × NZ grid of cells over the workspace box [m].

    Cell centres keep every goal off the box's faces (its top, the lowest anchor's height —
    the paper's anchor plane z = 0 — is not part of the workspace). Order: x slowest, z
    fastest (C order of ``(NX, NY, NZ)``).

    Returns:
        Goals. Shape (NX·NY·NZ, 3).

    Raises:
        InvalidParameterError: for a count below 1 or above ``MAX_GRID``.
    """
    shape = tuple(
        int(check_number(f"grid N{axis.upper()}", n, 1, MAX_GRID, integer=True, param="grid"))
        for axis, n in zip("xyz", shape, strict=True)
    )
    lo, hi = robot.box_min, robot.box_max
    axes = [lo[i] + (np.arange(n) + 0.5) * (hi[i] - lo[i]) / n for i, n in enumerate(shape)]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=-1)


def read_pairs(path: str | Path) -> tuple[FloatArray, FloatArray]:
    """Start and goal pairs from a CSV file with the header :data:`PAIR_COLUMNS` [m].

    Returns:
        starts, goals. Shape (N, 3) each.

    Raises:
        InvalidParameterError: for a missing or unreadable file, a missing column, or a value
            that is not a finite number — naming the line.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise InvalidParameterError(f"cannot read the pairs file {str(p)!r}: {exc}") from None
    reader = csv.DictReader(text.splitlines(), skipinitialspace=True)
    found = [f.strip() for f in reader.fieldnames or ()]
    reader.fieldnames = found
    missing = [c for c in PAIR_COLUMNS if c not in found]
    if missing:
        raise InvalidParameterError(
            f"the pairs file {str(p)!r} lacks the column(s) {', '.join(missing)}; its header "
            f"must name {', '.join(PAIR_COLUMNS)} (metres, comma-separated), and it names "
            f"{', '.join(found) or 'nothing'}"
        )
    rows: list[list[float]] = []
    for line, record in enumerate(reader, start=2):
        if record.get(None):  # more values than the header names
            raise InvalidParameterError(
                f"the pairs file {str(p)!r}, line {line}: {len(found) + len(record[None])} "
                f"values under a header of {len(found)}"
            )
        values = []
        for c in PAIR_COLUMNS:
            raw = record.get(c)
            if raw is None or raw == "":
                raise InvalidParameterError(
                    f"the pairs file {str(p)!r}, line {line}: {c} is missing"
                )
            try:
                v = float(raw)  # type: ignore[arg-type]
            except (TypeError, ValueError):
                v = math.nan
            if not math.isfinite(v):
                raise InvalidParameterError(
                    f"the pairs file {str(p)!r}, line {line}: {c} must be a finite number in m, "
                    f"got {raw!r}"
                )
            values.append(v)
        rows.append(values)
        if len(rows) > MAX_POINTS:
            raise InvalidParameterError(
                f"the pairs file {str(p)!r} has more than {MAX_POINTS} pairs"
            )
    if not rows:
        raise InvalidParameterError(f"the pairs file {str(p)!r} has no pairs")
    arr = np.asarray(rows, dtype=float)
    return arr[:, :3], arr[:, 3:]


def case_inputs(case: Case) -> dict[str, Any]:
    """Every setting of a case as plain JSON values (``atlas.json``'s ``case``); a move's
    scenario without the empty ``via`` of a shot's inner points (the inputs, and so the
    fingerprint, of an atlas written before shots existed)."""
    out = {
        part: dataclasses.asdict(getattr(case, part))
        for part in ("scenario", "pid", "smc", "plant", "sim")
    }
    if not case.scenario.via:
        del out["scenario"]["via"]
    return out


@dataclass(frozen=True, eq=False)
class AtlasSpec:
    """The inputs of an atlas: the settings shared by every point, and the points.

    Raises (when built):
        InvalidParameterError: for arrays of the wrong shape or non-finite values, no points
            or more than ``MAX_POINTS``, or a chunk size out of range.
    """

    case: Case
    """Every setting but the endpoints (robot, ε, nodes, gains, plant, clocks)."""
    starts: FloatArray
    """Start of each point [m]. Shape (N, 3)."""
    goals: FloatArray
    """Goal of each point [m]. Shape (N, 3)."""
    grid: tuple[int, int, int] | None = None
    """The grid's shape when the goals are :func:`grid_goals` (for slices); else None."""
    chunk: int = DEFAULT_CHUNK
    """Points per task."""

    def __post_init__(self) -> None:
        starts = np.array(self.starts, dtype=float)
        goals = np.array(self.goals, dtype=float)
        if starts.ndim != 2 or starts.shape[1:] != (3,) or starts.shape != goals.shape:
            raise InvalidParameterError(
                f"starts and goals must both have shape (N, 3), got {starts.shape} and "
                f"{goals.shape}"
            )
        if not (np.all(np.isfinite(starts)) and np.all(np.isfinite(goals))):
            raise InvalidParameterError("every start and goal must be finite")
        n = len(goals)
        check_number("an atlas's number of points", n, 1, MAX_POINTS, integer=True)
        chunk = check_number("chunk", self.chunk, 1, MAX_CHUNK, integer=True, param="chunk")
        object.__setattr__(self, "chunk", chunk)
        if self.grid is not None:
            grid = tuple(int(g) for g in self.grid)
            if len(grid) != 3 or math.prod(grid) != n:
                raise InvalidParameterError(f"grid {self.grid} does not have {n} points")
            object.__setattr__(self, "grid", grid)
        for arr in (starts, goals):
            arr.setflags(write=False)
        object.__setattr__(self, "starts", starts)
        object.__setattr__(self, "goals", goals)

    @classmethod
    def from_grid(
        cls, case: Case, shape: tuple[int, int, int], chunk: int = DEFAULT_CHUNK
    ) -> AtlasSpec:
        """Goals on a grid over the workspace box, all from the case's start."""
        shape = tuple(shape)  # type: ignore[assignment]
        if len(shape) != 3:
            raise InvalidParameterError(f"a grid has three counts (NX, NY, NZ), got {shape}")
        goals = grid_goals(case.scenario.robot, shape)
        starts = np.broadcast_to(case.scenario.start_world, goals.shape)
        return cls(case, starts, goals, grid=shape, chunk=chunk)

    @property
    def n_points(self) -> int:
        """Number of points."""
        return len(self.goals)

    @property
    def n_chunks(self) -> int:
        """Number of tasks."""
        return -(-self.n_points // self.chunk)

    def chunk_indices(self, k: int) -> range:
        """The points of chunk ``k``."""
        return range(k * self.chunk, min((k + 1) * self.chunk, self.n_points))

    def inputs(self) -> dict[str, Any]:
        """Everything the rows depend on, as JSON (``atlas.json``'s ``inputs``): the case
        without its goal (the points are the goals), and without its start for pairs."""
        case = case_inputs(self.case)
        case["scenario"].pop("goal")
        if self.grid is None:
            case["scenario"].pop("start")
        return {
            "case": case,
            "grid": list(self.grid) if self.grid is not None else None,
            "chunk": self.chunk,
            "n_points": self.n_points,
            "starts_m": self.starts.tolist(),
            "goals_m": self.goals.tolist(),
        }

    def difference(self, other: dict[str, Any]) -> str | None:
        """What differs between these inputs and ``other`` (an atlas.json's), in words; None
        when nothing does."""
        mine = json.loads(json.dumps(self.inputs()))
        other = json.loads(json.dumps(other))  # as atlas.json holds it: lists, not tuples
        if mine == other:
            return None
        for key in ("grid", "n_points", "starts_m", "goals_m"):
            if mine.get(key) != other.get(key):
                return "the points (the grid or the pairs)"
        if mine.get("chunk") != other.get("chunk"):
            return f"chunk: {mine.get('chunk')}, the atlas has {other.get('chunk')}"

        def walk(a: Any, b: Any, path: str) -> list[str]:
            if isinstance(a, dict) and isinstance(b, dict):
                found: list[str] = []
                for k in sorted(set(a) | set(b)):
                    found += walk(a.get(k), b.get(k), f"{path}.{k}" if path else k)
                return found
            return [] if a == b else [f"{path}: {a!r}, the atlas has {b!r}"]

        # the robot first: a robot's change moves its payload-scaled gains too
        found = sorted(walk(mine.get("case"), other.get("case"), ""), key=_robot_first)
        if not found:
            return "the inputs"
        more = f" (and {len(found) - 3} more)" if len(found) > 3 else ""
        return "; ".join(found[:3]) + more

    def fingerprint(self) -> str:
        """SHA-256 of :meth:`inputs`: a resumed run must have the same."""
        blob = json.dumps(self.inputs(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()


def _robot_first(difference: str) -> int:
    """Sort key: the robot's differences before the rest."""
    return 0 if ".robot." in difference or difference.startswith("robot.") else 1


__all__ = [
    "DEFAULT_CHUNK",
    "MAX_CHUNK",
    "MAX_GRID",
    "MAX_POINTS",
    "PAIR_COLUMNS",
    "AtlasSpec",
    "case_inputs",
    "grid_goals",
    "read_pairs",
]
