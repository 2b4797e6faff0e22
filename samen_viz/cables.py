"""The cable model in CasADi symbols, Eqs. (2.1)–(2.2): written once, used by every symbolic
computation — the optimal planner's transcription, the compiled closed-loop kernel and the
indirect (Pontryagin) cross-check. The NumPy model of the same equations is
:mod:`samen_viz.robot`; the tests hold the two against each other.
"""

from __future__ import annotations

import casadi as ca

from samen_viz.config import RobotParams

Sym = ca.SX | ca.MX


def unit_vectors(robot: RobotParams, p: Sym) -> list[Sym]:
    """u_i = (a_i − p)/‖a_i − p‖, from the end effector towards anchor i, in cable order."""
    out = []
    for anchor in robot.anchors_world:
        d = ca.DM(anchor) - p
        out.append(d / ca.norm_2(d))
    return out


def wrench(robot: RobotParams, p: Sym) -> Sym:
    """W = −Jᵀ = [u_0 … u_3]: the net cable force is W T. Shape (3, 4)."""
    return ca.horzcat(*unit_vectors(robot, p))


def acceleration(
    robot: RobotParams,
    p: Sym,
    tensions: Sym,
    f_disturbance: Sym | None = None,
    mass: Sym | float | None = None,
) -> Sym:
    """p̈ = (W(p) T + f_d)/m + g, Eqs. (2.1)–(2.2) [m/s²]. (3,)

    Args:
        robot: the robot.
        p: position [m]. (3,)
        tensions: cable tensions T [N]. (4,)
        f_disturbance: external force f_d [N] (3,); none when omitted.
        mass: the mass to use [kg] (a plant may differ from the model); ``robot.mass`` when
            omitted.
    """
    m = robot.mass if mass is None else mass
    force = wrench(robot, p) @ tensions
    if f_disturbance is not None:
        force = force + f_disturbance
    return force / m + ca.DM(robot.gravity_world)


def acceleration_function(robot: RobotParams) -> ca.Function:
    """a(p, T) of :func:`acceleration` with the model's mass, as a CasADi function."""
    p, T = ca.SX.sym("p", 3), ca.SX.sym("T", 4)
    return ca.Function("accel", [p, T], [acceleration(robot, p, T)], ["p", "T"], ["a"])


__all__ = ["acceleration", "acceleration_function", "unit_vectors", "wrench"]
