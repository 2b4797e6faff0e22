"""The paper's routes, ``samen-viz bench --peer``: SLSQP on the planner's own NLP against
IPOPT (time, J, constraint violation and how each ended), and the indirect boundary-value
solve.

How well SLSQP converges is scipy's business, not a property of this project, so it is
measured here rather than asserted by a test: on scipy 1.17.1 at 10 nodes, for one, SLSQP
stops with "Positive directional derivative for linesearch" at a violation of 2.4e-5.
"""

from __future__ import annotations

import statistics
from typing import Any

from samen_viz.bench.core import seeds_of
from samen_viz.bench.suite import BenchOptions, Figures, Progress, Suite
from samen_viz.config import preset
from samen_viz.planning.optimal import OptimalPlanner
from samen_viz.study.case import Case
from samen_viz.study.plan import plan_case

INDIRECT_REPEATS = 3
"""Repeats of the indirect solve (the median is reported)."""


def _steps(o: BenchOptions) -> int:
    return 3 if o.peer else 0


def _run(o: BenchOptions, progress: Progress) -> Figures:
    """SLSQP and IPOPT from the same seed on the same NLP at ``peer_nodes``; the indirect
    solve at the paper preset's grid."""
    from samen_viz.checks.indirect import solve_indirect
    from samen_viz.checks.peer import PeerNLP, solve_with_slsqp

    sc = preset("paper").replace(nodes=o.peer_nodes)
    seed = seeds_of(sc)["linear"]
    planner = OptimalPlanner(sc.robot, o.peer_nodes)
    ipopt = planner.solve_from(sc.start, sc.goal, sc.eps, seed)
    ipopt_violation = PeerNLP.of(planner, sc.start, sc.goal, sc.eps).violation(ipopt.raw[0])
    progress.advance("IPOPT")

    def moved(k: int, seconds: float) -> None:
        progress.note(f"SLSQP iteration {k}, {seconds:.0f} s of {o.peer_cap_s:g}")

    peer = solve_with_slsqp(
        planner,
        sc.start,
        sc.goal,
        sc.eps,
        seed,
        time_cap_s=o.peer_cap_s,
        on_iteration=moved,
    )
    progress.advance("SLSQP")
    sc60 = preset("paper")
    direct = plan_case(Case(sc60)).optimal
    ind_ms = [solve_indirect(sc60, direct).solve_ms for _ in range(INDIRECT_REPEATS)]
    progress.advance("indirect")
    return {
        "peer_nodes": o.peer_nodes,
        "peer_slsqp_ms": peer.solve_ms,
        "peer_ipopt_ms": ipopt.solve_ms,
        "speedup_vs_slsqp": peer.solve_ms / ipopt.solve_ms,
        # both J of the same NLP (the transcription's), not of the exported 1 ms trajectory
        "peer_cost_rel_diff": (peer.cost - ipopt.cost) / ipopt.cost,
        "peer_slsqp_status": peer.message,
        "peer_slsqp_success": peer.ok,
        "peer_slsqp_cost": peer.cost,
        "peer_slsqp_violation": peer.max_violation,
        "peer_slsqp_iterations": peer.iterations,
        "peer_ipopt_status": ipopt.status,
        "peer_ipopt_success": ipopt.ok,
        "peer_ipopt_cost": ipopt.cost,
        "peer_ipopt_violation": ipopt_violation,
        "peer_ipopt_iterations": ipopt.iterations,
        "peer_tolerance": peer.tolerance,
        "indirect_ms": statistics.median(ind_ms),
    }


def _lines(r: dict[str, Any]) -> list[str]:
    def verdict(success: bool) -> str:
        return "accepted" if success else "not accepted"

    tol = r.get("peer_tolerance", float("nan"))
    lines = [
        f"the paper's routes (SLSQP at {r['peer_nodes']} nodes; indirect at 60)",
        f"  SLSQP                 {r['peer_slsqp_ms']:8.0f} ms   "
        f"(×{r['speedup_vs_slsqp']:.0f} IPOPT's {r['peer_ipopt_ms']:.0f} ms; "
        f"J {100 * r['peer_cost_rel_diff']:+.2f} %; {r['peer_slsqp_status']})",
    ]
    if "peer_slsqp_cost" in r:
        lines += [
            f"    SLSQP  J {r['peer_slsqp_cost']:.9f} s, largest violation "
            f"{r['peer_slsqp_violation']:.1e} (tolerance {tol:g}), "
            f"{r['peer_slsqp_iterations']} iterations: {verdict(r['peer_slsqp_success'])}",
            f"    IPOPT  J {r['peer_ipopt_cost']:.9f} s, largest violation "
            f"{r['peer_ipopt_violation']:.1e}, {r['peer_ipopt_iterations']} iterations: "
            f"{r['peer_ipopt_status']}",
        ]
    lines.append(f"  indirect (solve_bvp)  {r['indirect_ms']:8.0f} ms")
    return lines


PEER = Suite("peer", _steps, _run, _lines, "peer_slsqp_ms")
"""The paper's routes: SLSQP against IPOPT, and the indirect solve."""


__all__ = ["INDIRECT_REPEATS", "PEER"]
