"""The motion taken to the winches: per-cable length, rate, tension, torque and drum angle.

A motor controller drives cable lengths, not end-effector positions. :func:`winch_commands`
turns a sampled motion — a planned :class:`~samen_viz.trajectory.Trajectory` or a tracked run
(:class:`~samen_viz.sim.run.SimResult`: its commanded tensions and actual positions) — into
what each of the four winches must do at each sample, from the one cable model
(:mod:`samen_viz.robot`):

- length L_i = ‖a_i − p‖ [m];
- rate dL_i/dt = J_i v = −u_i · v [m/s] (J = ∂L/∂p, rows −u_iᵀ): exact for the sampled
  velocity, no differencing; positive while the cable pays out (lengthens);
- tension T_i [N], held over [t_k, t_{k+1}) as the motion's;
- motor torque τ_i = r_d T_i [N·m];
- drum angle θ_i = (L_i − L_i(0)) / r_d [rad]: the drum's turn from the start, positive in
  the direction that pays the cable out.

:meth:`WinchCommands.to_csv` writes one motion a file, one row a sample, the units in the
column names (:data:`CSV_COLUMNS`); :meth:`WinchCommands.to_dict` is the ``cables`` object of
the Results JSON.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from samen_viz.config import RobotParams
from samen_viz.errors import InvalidParameterError
from samen_viz.files import replace_text
from samen_viz.robot import cable_lengths, jacobian

FloatArray = NDArray[np.float64]

N_CABLES = 4
"""Cables of the robot, in cable order (CONVENTIONS.md)."""

_CSV_GROUPS = (
    ("length", "L{i}_m"),
    ("rate", "dL{i}_m_per_s"),
    ("tension", "T{i}_N"),
    ("torque", "tau{i}_N_m"),
    ("drum_angle", "theta{i}_rad"),
)
"""Attribute → the CSV column of cable i, unit in the suffix."""

CSV_COLUMNS: tuple[str, ...] = (
    "t_s",
    *(pattern.format(i=i) for _, pattern in _CSV_GROUPS for i in range(N_CABLES)),
)
"""The CSV's header: ``t_s``, ``L0_m`` … ``L3_m``, ``dL0_m_per_s`` …, ``T0_N`` …,
``tau0_N_m`` …, ``theta0_rad`` … ``theta3_rad`` (21 columns)."""

JSON_KEYS = {
    "length": "length_m",
    "rate": "rate_m_per_s",
    "tension": "tension_N",
    "torque": "torque_N_m",
    "drum_angle": "drum_angle_rad",
}
"""Attribute → its key in the ``cables`` JSON object (each an (N, 4) list of lists)."""


class Motion(Protocol):
    """A sampled motion: a :class:`~samen_viz.trajectory.Trajectory` or a tracked run."""

    @property
    def t(self) -> FloatArray:
        """Sample times [s]. Shape (N,)."""
        ...

    @property
    def p(self) -> FloatArray:
        """Positions [m]. Shape (N, 3)."""
        ...

    @property
    def v(self) -> FloatArray:
        """Velocities [m/s]. Shape (N, 3)."""
        ...

    @property
    def tensions(self) -> FloatArray:
        """Tensions held over [t_k, t_{k+1}) [N]. Shape (N, 4)."""
        ...


@dataclass(frozen=True)
class WinchCommands:
    """What each winch does at each sample of one motion, in cable order."""

    t: FloatArray
    """Sample times, from 0 [s]. Shape (N,)."""
    length: FloatArray
    """Cable lengths L_i = ‖a_i − p‖ [m]. Shape (N, 4)."""
    rate: FloatArray
    """Cable rates dL_i/dt = −u_i · v, positive paying out [m/s]. Shape (N, 4)."""
    tension: FloatArray
    """Cable tensions T_i, positive pulling, held over [t_k, t_{k+1}) [N]. Shape (N, 4)."""
    torque: FloatArray
    """Motor torques τ_i = r_d T_i [N·m]. Shape (N, 4)."""
    drum_angle: FloatArray
    """Drum angles θ_i = (L_i − L_i(0)) / r_d from the start, positive paying out [rad].
    Shape (N, 4)."""
    drum_radius: float
    """r_d [m]."""
    name: str = ""
    """Which motion (``"optimal"``, ``"linear-pid"``, …)."""

    def __post_init__(self) -> None:
        n = np.shape(self.t)[0] if np.ndim(self.t) == 1 else -1
        if n < 1:
            raise InvalidParameterError("winch commands need a 1-D time array of ≥ 1 sample")
        for attr in JSON_KEYS:
            shape = np.shape(getattr(self, attr))
            if shape != (n, N_CABLES):
                raise InvalidParameterError(
                    f"winch commands' {attr} must have shape ({n}, {N_CABLES}), got {shape}"
                )

    def __len__(self) -> int:
        return len(self.t)

    def table(self) -> FloatArray:
        """Every column of :data:`CSV_COLUMNS`, one row a sample. Shape (N, 21)."""
        return np.column_stack([self.t, *(getattr(self, attr) for attr, _ in _CSV_GROUPS)])

    def to_csv(self) -> str:
        """The CSV a motor controller reads: the header :data:`CSV_COLUMNS`, then one row a
        sample, every number as the shortest text that reads back to the same float."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(CSV_COLUMNS)
        writer.writerows([repr(float(x)) for x in row] for row in self.table())
        return buf.getvalue()

    def write_csv(self, path: Path | str) -> Path:
        """Write :meth:`to_csv` to ``path``, whole or not at all, never through a planted
        link (:func:`samen_viz.files.replace_with`); returns the path."""
        return replace_text(Path(path), self.to_csv())

    def to_dict(self) -> dict[str, list]:
        """The ``cables`` JSON object: :data:`JSON_KEYS`, each an (N, 4) list of 4-lists
        sampled at the motion's ``t_s``."""
        return {key: getattr(self, attr).tolist() for attr, key in JSON_KEYS.items()}


def empty_cables_dict() -> dict[str, list]:
    """The ``cables`` object of a path with no trajectory: every key, empty lists."""
    return {key: [] for key in JSON_KEYS.values()}


def winch_commands(robot: RobotParams, motion: Motion, name: str | None = None) -> WinchCommands:
    """The winch commands of a sampled motion (see the module's docstring).

    Args:
        robot: the robot (anchors, drum radius).
        motion: a trajectory, or a tracked run (its actual p, v and its commanded tensions).
        name: what to call it (default: the motion's ``name``, if it has one).

    Raises:
        InvalidParameterError: for arrays of the wrong shapes.
    """
    t = np.asarray(motion.t, dtype=float)
    p = np.asarray(motion.p, dtype=float)
    v = np.asarray(motion.v, dtype=float)
    tension = np.asarray(motion.tensions, dtype=float)
    n = len(t)
    if p.shape != (n, 3) or v.shape != (n, 3):
        raise InvalidParameterError(
            f"a motion needs positions and velocities of shape ({n}, 3), got {p.shape}, {v.shape}"
        )
    r_d = robot.drum_radius
    length = cable_lengths(robot, p)
    rate = np.einsum("nij,nj->ni", jacobian(robot, p), v)
    return WinchCommands(
        t=t,
        length=length,
        rate=rate,
        tension=tension,
        torque=r_d * tension,
        drum_angle=(length - length[:1]) / r_d,
        drum_radius=r_d,
        name=str(getattr(motion, "name", "")) if name is None else name,
    )


def motion_file(path: Path | str, name: str) -> Path:
    """The file of one motion beside a named CSV: ``FILE.csv`` → ``FILE-<name>.csv``."""
    path = Path(path)
    stem = path.name[:-4] if path.name.lower().endswith(".csv") else path.name
    return path.with_name(f"{stem}-{name}.csv")


__all__ = [
    "CSV_COLUMNS",
    "JSON_KEYS",
    "Motion",
    "WinchCommands",
    "empty_cables_dict",
    "motion_file",
    "winch_commands",
]
