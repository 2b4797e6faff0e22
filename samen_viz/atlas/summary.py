"""The figures an atlas answers, from its table: where the optimal path saves time, where
Theorem 2 holds, where the robot can hang, how well each controller tracks."""

from __future__ import annotations

from collections import Counter
from typing import Any

import numpy as np
import pyarrow as pa

from samen_viz.atlas.point import CONTROLLERS, SAVING_THRESHOLD
from samen_viz.config import PATH_NAMES
from samen_viz.outcome import Code
from samen_viz.sim.metrics import METRIC


def _floats(table: pa.Table, name: str) -> np.ndarray:
    """A float column with nulls as NaN."""
    return np.asarray(table.column(name).to_numpy(zero_copy_only=False), dtype=float)


def _flags(table: pa.Table, name: str) -> tuple[np.ndarray, np.ndarray]:
    """A bool column as (value, present) arrays."""
    values = table.column(name).to_pylist()
    present = np.array([v is not None for v in values], dtype=bool)
    return np.array([bool(v) for v in values], dtype=bool), present


def _stats(x: np.ndarray) -> dict[str, float | None]:
    x = x[np.isfinite(x)]
    if x.size == 0:
        return {"median": None, "min": None, "max": None}
    return {"median": float(np.median(x)), "min": float(np.min(x)), "max": float(np.max(x))}


def _share(hits: int, of: int) -> dict[str, Any]:
    return {"count": int(hits), "of": int(of), "fraction": hits / of if of else None}


def _codes(table: pa.Table, code: str, reason: str, where: np.ndarray) -> list[dict[str, Any]]:
    """How often each code occurs on the rows ``where`` (commonest first), each with the
    first row's reason as an example (the reasons embed coordinates: they are not counted)."""
    codes = table.column(code).to_pylist()
    why = table.column(reason).to_pylist()
    counts: Counter[str] = Counter()
    example: dict[str, str | None] = {}
    for c, r, w in zip(codes, why, where, strict=True):
        if w:
            c = c or str(Code.INTERNAL)  # a row without a code is a bug's
            counts[c] += 1
            example.setdefault(c, r)
    return [{"code": c, "count": k, "example": example[c]} for c, k in counts.most_common()]


def summarize(table: pa.Table) -> dict[str, Any]:
    """The summary statistics of ``atlas.json``.

    Failures are counted by code (``failure_codes``; per path, of the points planned,
    ``path_codes``). Shares are of the points where the quantity is defined: savings of the
    points planned (``ok``) that have the other path, Theorem 2 of those with a
    brachistochrone to compare.
    """
    n = table.num_rows
    ok, _ = _flags(table, "ok")
    feasible, has_margin = _flags(table, "goal_static_feasible")
    out: dict[str, Any] = {
        "points": n,
        "planned": int(ok.sum()),
        "failed": int(n - ok.sum()),
        "failure_codes": _codes(table, "code", "reason", ~ok),
        "path_codes": {
            p: _codes(table, f"{p}_code", f"{p}_reason", ok & ~_flags(table, f"{p}_ok")[0])
            for p in PATH_NAMES
        },
        "goal_statically_feasible": _share(int((feasible & has_margin).sum()), n),
        "goal_margin_N": _stats(_floats(table, "goal_margin_N")),
    }
    for other in ("linear", "brachistochrone"):
        rel = _floats(table, f"saved_vs_{other}_rel")
        defined = ok & np.isfinite(rel)
        out[f"saved_vs_{other}"] = {
            "saves_more_than_threshold": _share(
                int((rel[defined] > SAVING_THRESHOLD).sum()), int(defined.sum())
            ),
            "threshold_rel": SAVING_THRESHOLD,
            "slower": _share(int((rel[defined] < 0.0).sum()), int(defined.sum())),
            "rel": _stats(rel[defined]),
            "s": _stats(_floats(table, f"saved_vs_{other}_s")[defined]),
        }
    holds, compared = _flags(table, "theorem2_holds")
    out["theorem2"] = {
        "holds": _share(int((holds & compared & ok).sum()), int((compared & ok).sum())),
        "distance_m": _stats(_floats(table, "theorem2_distance_m")[ok]),
    }
    tracking: dict[str, Any] = {}
    for p in PATH_NAMES:
        for c in CONTROLLERS:
            tracking[f"{p}_{c}"] = {
                m.key: _stats(_floats(table, f"{p}_{c}_{m.key}"))
                for m in (METRIC["mae"], METRIC["max_error"])
            }
    out["tracking"] = tracking
    mae = METRIC["mae"].key
    pid = _floats(table, f"optimal_pid_{mae}")
    smc = _floats(table, f"optimal_smc_{mae}")
    both = np.isfinite(pid) & np.isfinite(smc)
    out["smc_tracks_optimal_better"] = _share(int((smc[both] < pid[both]).sum()), int(both.sum()))
    return out


__all__ = ["summarize"]
