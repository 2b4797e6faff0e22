"""Tracking a planned case: every path by both controllers in closed loop (Table 2)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from samen_viz.config import PATH_NAMES
from samen_viz.errors import InvalidParameterError
from samen_viz.scenario_file import case_to_dict
from samen_viz.sim.kernel import kernel
from samen_viz.sim.run import Run, SimResult, simulate
from samen_viz.study.case import Case
from samen_viz.study.plan import Plan
from samen_viz.winch import WinchCommands, winch_commands


@dataclass(frozen=True)
class TrackReport:
    """Every tracking run of a plan (Table 2) and the case it ran with."""

    case: Case
    """The gains, plant and clocks used."""
    results: list[SimResult]
    """One result per (path, controller), paths in PATH_NAMES order."""
    skipped: dict[str, str]
    """Paths that could not be tracked, with the reason (no trajectory)."""
    elapsed_ms: float
    """Wall time of the simulation [ms], without the one-time kernel build."""
    build_ms: float = 0.0
    """Wall time spent building (or loading) the simulation kernel in this call [ms]."""

    def run(self, path: str, controller: str) -> SimResult | None:
        """The run of a path by a controller (``"pid"``, ``"smc"``), if it was tracked."""
        for r in self.results:
            if r.path == path and r.controller == controller:
                return r
        return None

    def cables(self, result: SimResult) -> WinchCommands:
        """The winch commands of a run, named ``<path>-<controller>``: its commanded
        (applied) tensions and its actual positions and velocities, on the control grid."""
        name = f"{result.path}-{result.controller}"
        return winch_commands(self.case.scenario.robot, result, name)

    def settings(self) -> dict[str, Any]:
        """Every gain and disturbance used, with units in the keys (the JSON ``settings``)."""
        c = self.case
        pl, sim = c.plant, c.sim
        return {
            "rate_hz": sim.rate_hz,
            "settle_s": sim.settle,
            "plant_substeps": sim.substeps,
            "saturation_tol_N": sim.saturation_tol,
            "mass_error": pl.mass_error,
            "wind_N": list(pl.wind),
            "gust_peak_N": list(pl.gust),
            "gust_start_s": pl.gust_start,
            "gust_duration_s": pl.gust_duration,
            "noise_std_m": pl.noise_std,
            "noise_seed": pl.seed,
            "controllers": {ctrl.name: ctrl.settings() for ctrl in c.controllers},
        }

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``samen-viz track --json``; its ``scenario`` block is the
        case's scenario file (:func:`~samen_viz.scenario_file.case_to_dict`)."""
        return {
            "scenario": case_to_dict(self.case),
            "runs": [
                {
                    "path": r.path,
                    "controller": r.controller,
                    **r.metrics.to_dict(),
                    "t_s": r.t.tolist(),
                    "error_m": r.error.tolist(),
                    "cables": self.cables(r).to_dict(),
                }
                for r in self.results
            ],
            "skipped": [{"path": k, "reason": v} for k, v in self.skipped.items()],
            "settings": self.settings(),
            "elapsed_ms": self.elapsed_ms,
            "build_ms": self.build_ms,
        }


def track_case(case: Case, plan: Plan, paths: Sequence[str] = PATH_NAMES) -> TrackReport:
    """Track each planned trajectory with both of the case's controllers (Table 2).

    Raises:
        InvalidParameterError: for an unknown path name.
    """
    runs, skipped = [], {}
    for name in paths:
        if name not in PATH_NAMES:
            raise InvalidParameterError(f"unknown path {name!r}; known: {', '.join(PATH_NAMES)}")
        path = plan.paths.get(name)
        if path is None or path.trajectory is None:
            skipped[name] = (path.reason if path is not None else None) or "not planned"
            continue
        runs += [Run(name, path.trajectory, c) for c in case.controllers]
    robot, sim = plan.scenario.robot, case.sim
    t0 = time.perf_counter()
    kernel(robot, sim.rate_hz, sim.substeps)  # compiled (or loaded) once a process
    build_ms = 1e3 * (time.perf_counter() - t0)
    t0 = time.perf_counter()
    results = simulate(robot, runs, case.plant, sim)
    elapsed = 1e3 * (time.perf_counter() - t0)
    return TrackReport(case, results, skipped, elapsed, build_ms)


__all__ = ["TrackReport", "track_case"]
