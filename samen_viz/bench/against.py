"""``samen-viz bench --against DIR``: this checkout's benchmark beside another's, run
alternately on one machine, and the ratios of the figures they share.

DIR is another checkout of samen_viz with its own installed environment in ``DIR/.venv``
(``docs/bench.md`` shows how to make one of the first release with ``git worktree``). Each
run is a fresh process — ``python -m samen_viz bench --json`` of DIR's environment in DIR, then
this one's — so that neither side keeps the other's caches or warm starts; the rounds
alternate so that a machine's drift falls on both. Nothing is installed or downloaded: the
other side runs what DIR already has.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from samen_viz.errors import SamenVizError


class AgainstError(SamenVizError):
    """The other checkout cannot be benchmarked: no environment, not its owner's, or its
    bench failed."""


@dataclass(frozen=True)
class Figure:
    """A figure both benches report, and the target for this side's ÷ the other's."""

    label: str
    """What it measures, in words."""
    ours: str
    """Its key in this checkout's ``bench --json`` [ms]."""
    theirs: str
    """Its key in the other checkout's (the first release's names) [ms]."""
    target: float | None = None
    """Greatest ratio this side ÷ the other that meets the target (None: reported only)."""


_GOAL = "ui_update_goal_ms_median"
_GOAL_PLAN = "ui_plan_goal_ms_median"

FIGURES = (
    Figure("warm re-plan", "replan_ms_median", "replan_ms_median", 0.4),
    Figure("warm re-plan, compiled derivatives", "replan_native_ms_median", "replan_ms_median"),
    Figure("six tracking runs", "track_ms_median", "track_ms_median", 0.4),
    Figure("ε step, server: Table 1 sent", "ui_plan_ms_median", "ui_update_ms_median", 0.2),
    Figure("ε step, server: whole update", "ui_update_ms_median", "ui_update_ms_median"),
    Figure(
        "1 cm goal, server: Table 1 sent", "ui_plan_goal_ms_median", "ui_update_goal_ms_median", 0.2
    ),
    Figure(
        "1 cm goal, server: whole update", "ui_update_goal_ms_median", "ui_update_goal_ms_median"
    ),
)
"""The figures compared (issue 20's table). The first release timed only the whole update of
an ε step or a goal change: this side's "Table 1 sent" is compared with it, as the issue's
targets say."""


@dataclass(frozen=True)
class Own:
    """A figure of this side alone (the first release had no such figure), with its target:
    at most (``at_most``) or at least ``factor`` × this side's figure ``of`` (None: the
    number ``factor``)."""

    label: str
    key: str
    factor: float
    of: str | None = None
    at_most: bool = True


OWN = (
    Own("gizmo drag: plans sent per second", "drag_plans_per_s_median", 15.0, at_most=False),
    Own(
        "drag's end → its last plan sent",
        "drag_last_after_end_ms_median",
        2.0,
        _GOAL_PLAN,
    ),
    Own("robot switch, to a robot shown", "switch_cached_ms_median", 1.0, _GOAL_PLAN),
)
"""This side's figures with targets of their own (issue 20): a scripted gizmo drag publishes
≥ 15 plans a second and its last one within 2 × a 1 cm goal change's Table 1 sent; a switch
to a robot shown before takes at most one goal change."""


def own_figures(ours: list[dict]) -> list[dict[str, Any]]:
    """:data:`OWN` over this side's runs: the median, the limit and whether it is met."""

    def median(key: str) -> float | None:
        vals = [float(r[key]) for r in ours if isinstance(r.get(key), (int, float))]
        if any(v != v for v in vals):  # NaN: a run's last plan never came
            return float("nan")
        return statistics.median(vals) if vals else None

    rows = []
    for f in OWN:
        value = median(f.key)
        base = 1.0 if f.of is None else median(f.of)
        limit = None if base is None else f.factor * base
        met = None
        if value is not None and limit is not None and value == value:  # NaN: not met
            met = value <= limit if f.at_most else value >= limit
        elif value is not None:
            met = False
        rows.append(
            {"figure": f.label, "this": value, "limit": limit, "at_most": f.at_most, "met": met}
        )
    return rows


ROUNDS = 2
"""Runs of each side, alternating (the issue: two runs each)."""

LAUNCHES = 3
"""Launches of each side timed with ``--browser`` (after one untimed launch each)."""

LAUNCH = Figure("launch → Table 1 in the page, cached", "launch_ms", "launch_ms", 0.5)
"""Both sides' servers started by this side and timed in one headless Chromium: from the
process's start to Table 1 drawn, its compiled artefacts cached (issue 20: ≤ 0.5 ×)."""

BENCH_TIMEOUT_S = 1800.0
"""Longest a single bench run may take [s]."""


def environment_python(checkout: Path) -> Path:
    """The Python of a checkout's own environment (``DIR/.venv/bin/python``), checked: the
    folder and the interpreter exist and belong to the user running this (nothing someone
    else planted is run).

    Raises:
        AgainstError: naming what is missing or whose it is.
    """
    checkout = Path(checkout)
    if not checkout.is_dir():
        raise AgainstError(f"the other checkout must be a folder, got {str(checkout)!r}")
    python = checkout / ".venv" / "bin" / "python"
    if not python.exists():
        raise AgainstError(
            f"the other checkout {str(checkout)!r} has no environment at {str(python)!r}: make one "
            "with python -m venv .venv and pip install -e . inside it (docs/bench.md)"
        )
    for path in (checkout, checkout / ".venv", python.resolve()):
        if hasattr(os, "getuid") and path.stat().st_uid not in (os.getuid(), 0):
            raise AgainstError(
                f"{str(path)!r} belongs to another user (uid {path.stat().st_uid}): not run"
            )
    return python


def bench_command(python: Path | str, nodes: int | None) -> list[str]:
    """The argument list of one bench run (no shell)."""
    cmd = [str(python), "-m", "samen_viz", "bench", "--json"]
    return cmd + (["--nodes", str(nodes)] if nodes is not None else [])


def run_one(cmd: Sequence[str], cwd: Path) -> dict[str, Any]:
    """One bench run: its JSON object.

    Raises:
        AgainstError: when it fails or prints no JSON object.
    """
    done = subprocess.run(  # an argument list, of the user's own checkouts
        list(cmd), cwd=cwd, capture_output=True, text=True, timeout=BENCH_TIMEOUT_S, check=False
    )
    if done.returncode != 0:
        tail = done.stderr.strip().splitlines()[-3:]
        raise AgainstError(f"{' '.join(cmd)} in {cwd} exited {done.returncode}: {' | '.join(tail)}")
    try:
        out = json.loads(done.stdout)
    except json.JSONDecodeError as exc:
        raise AgainstError(f"{' '.join(cmd)} in {cwd} printed no JSON object: {exc}") from exc
    if not isinstance(out, dict):
        raise AgainstError(f"{' '.join(cmd)} in {cwd} printed no JSON object")
    return out


@dataclass(frozen=True)
class Compared:
    """One figure on both sides: the medians of each side's runs, their ranges, the ratio."""

    figure: Figure
    theirs: list[float]
    """The other side's run medians [ms]."""
    ours: list[float]
    """This side's [ms]."""

    @property
    def ratio(self) -> float | None:
        """This side's median ÷ the other's (None where a side lacks the figure)."""
        if not self.theirs or not self.ours:
            return None
        return statistics.median(self.ours) / statistics.median(self.theirs)

    @property
    def met(self) -> bool | None:
        """Whether the ratio meets the figure's target (None: no target or no ratio)."""
        r = self.ratio
        return None if r is None or self.figure.target is None else r <= self.figure.target

    def to_dict(self) -> dict[str, Any]:
        return {
            "figure": self.figure.label,
            "other_ms": self.theirs,
            "this_ms": self.ours,
            "ratio": self.ratio,
            "target": self.figure.target,
            "met": self.met,
        }


def compare(theirs: list[dict], ours: list[dict]) -> list[Compared]:
    """The shared figures of both sides' runs."""

    def values(runs: list[dict], key: str) -> list[float]:
        return [float(r[key]) for r in runs if isinstance(r.get(key), (int, float))]

    return [Compared(f, values(theirs, f.theirs), values(ours, f.ours)) for f in FIGURES]


def run_against(
    checkout: Path,
    nodes: int | None = None,
    rounds: int = ROUNDS,
    here: Path | None = None,
    advance: Callable[[str], None] = lambda what: None,
    run: Callable[[Sequence[str], Path], dict] = run_one,
    launches: int = 0,
    launch: Callable[[list, int], list[list[float]]] | None = None,
) -> dict[str, Any]:
    """Run the other checkout's bench and this one's alternately, ``rounds`` times each.

    Args:
        checkout: the other checkout (with ``.venv``).
        nodes: grid nodes for both (None: each side's default).
        rounds: runs of each side.
        here: this checkout's folder (default: the one this package is imported from).
        advance: called after each run with what ran (a progress bar).
        run: runs one bench (argument list, folder) and returns its JSON (tests inject it).
        launches: also time this many launches of each side to Table 1 in the page
            (:func:`~samen_viz.bench.browser.launch_seconds`, which ``launch`` replaces in
            tests), alternating.

    Returns:
        ``{"against", "rounds", "other", "this", "figures"}``: both sides' runs and the
        compared figures.
    """
    if rounds < 1:
        raise AgainstError(f"rounds must be at least 1, got {rounds}")
    python = environment_python(checkout)
    here = Path(here) if here is not None else Path(__file__).resolve().parents[2]
    theirs, ours = [], []
    for k in range(rounds):
        theirs.append(run(bench_command(python, nodes), Path(checkout)))
        advance(f"the other checkout, run {k + 1} of {rounds}")
        ours.append(run(bench_command(sys.executable, nodes), here))
        advance(f"this checkout, run {k + 1} of {rounds}")
    figures = compare(theirs, ours)
    out: dict[str, Any] = {"against": str(checkout), "rounds": rounds}
    if launches > 0:
        if launch is None:
            from samen_viz.bench.browser import launch_seconds as launch
        other_s, this_s = launch([(python, Path(checkout)), (sys.executable, here)], launches)
        figures.append(Compared(LAUNCH, [1e3 * t for t in other_s], [1e3 * t for t in this_s]))
        out["launch_s"] = {"other": other_s, "this": this_s}
        advance(f"{launches} launches of each side")
    return out | {
        "other": theirs,
        "this": ours,
        "figures": [c.to_dict() for c in figures],
        "own": own_figures(ours),
    }


def format_against(result: dict[str, Any]) -> str:
    """The comparison as a table a person reads: each side's median (and range) over its
    runs, the ratio, the target and whether it is met."""

    def side(ms: list[float]) -> str:
        if not ms:
            return "—"
        med = statistics.median(ms)
        return f"{med:.1f} ({min(ms):.1f}–{max(ms):.1f})" if len(ms) > 1 else f"{med:.1f}"

    rows = [
        f"this checkout against {result['against']}, {result['rounds']} runs each, alternating "
        "(medians of the runs' medians, their range) [ms]",
        f"  {'figure':34s} {'other':>20s} {'this':>20s} {'ratio':>7s}  target",
    ]
    for c in result["figures"]:
        ratio = "—" if c["ratio"] is None else f"{c['ratio']:.2f}"
        if c["target"] is None:
            target = "(reported)"
        else:
            verdict = {True: "met", False: "NOT met", None: "—"}[c["met"]]
            target = f"≤ {c['target']:g} × ({verdict})"
        rows.append(
            f"  {c['figure']:34s} {side(c['other_ms']):>20s} {side(c['this_ms']):>20s} "
            f"{ratio:>7s}  {target}"
        )
    own = result.get("own", [])
    if own:
        rows.append("  this checkout alone (the other has no such figure):")
    for o in own:
        value = "—" if o["this"] is None else f"{o['this']:.1f}"
        limit = "—" if o["limit"] is None else f"{o['limit']:.1f}"
        verdict = {True: "met", False: "NOT met", None: "—"}[o["met"]]
        sign = "≤" if o["at_most"] else "≥"
        rows.append(f"  {o['figure']:34s} {value:>20s}   target {sign} {limit} ({verdict})")
    return "\n".join(rows)


__all__ = [
    "FIGURES",
    "LAUNCH",
    "LAUNCHES",
    "OWN",
    "ROUNDS",
    "AgainstError",
    "Compared",
    "Figure",
    "bench_command",
    "compare",
    "environment_python",
    "format_against",
    "own_figures",
    "run_against",
    "run_one",
]
