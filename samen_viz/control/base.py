"""The controller protocol: what the closed-loop simulation needs from a tracking law.

A controller turns the tracking error into a net force request at each control sample. Its law
is written once in CasADi symbols, so the simulation can compile the whole closed-loop step
(controller, tension distribution, plant) into native code; gains enter as numbers at run time,
so moving a gain slider never recompiles. A new controller is a new module with a class that
satisfies :class:`Controller`, added to :data:`CONTROLLERS`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import casadi as ca
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

STATE_SIZE = 3
"""Size of every controller's internal state (unused entries stay zero)."""

N_GAINS = 4
"""Length of every controller's gain vector (unused entries are zero)."""


@dataclass(frozen=True)
class LawInputs:
    """Symbols a control law may use at one sample (all world frame, SI)."""

    e: ca.SX
    """Position error p_ref − p_measured [m]. (3,)"""
    de: ca.SX
    """Velocity error v_ref − v [m/s]. (3,)"""
    z: ca.SX
    """The controller's internal state (e.g. the error integral). (STATE_SIZE,)"""
    feedforward: ca.SX
    """Model feedforward m̂ (a_ref − g): the force the reference needs on the model [N]. (3,)"""
    mass_model: float
    """The controller's (possibly wrong) mass [kg]."""
    gains: ca.SX
    """The gain vector. (N_GAINS,)"""
    dt: float
    """Control period [s]."""


@dataclass(frozen=True)
class LawOutputs:
    """A control law's answer at one sample."""

    force: ca.SX
    """Requested net cable force [N]. (3,)"""
    z_next: ca.SX
    """Next internal state, used when the request is met (frozen when it saturates:
    conditional integration, one half of the anti-windup)."""


@runtime_checkable
class Controller(Protocol):
    """A tracking controller with scalar gains applied on each axis."""

    name: str
    """Short name used in results and on the command line (``"pid"``, ``"smc"``)."""

    def gain_vector(self) -> FloatArray:
        """The gains as numbers, laid out as :meth:`law` reads them. Shape (N_GAINS,)."""
        ...

    def law(self, x: LawInputs) -> LawOutputs:
        """The control law in CasADi symbols."""
        ...

    def settings(self) -> dict[str, float]:
        """Every gain with its unit in the key, for the JSON output."""
        ...


def sat(x: ca.SX) -> ca.SX:
    """The saturation function, clip(x, −1, 1)."""
    return ca.fmin(ca.fmax(x, -1.0), 1.0)
