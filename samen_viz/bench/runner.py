"""Runs the suites in order on one progress bar whose total is the steps they declare, and
reads their figures back as lines (``samen-viz bench``)."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from contextlib import AbstractContextManager
from typing import Any, Protocol

from tqdm import tqdm

from samen_viz.bench.app import APP
from samen_viz.bench.atlas import ATLAS
from samen_viz.bench.browser import BROWSER
from samen_viz.bench.core import KERNEL_CACHE, PLANNER, TRACKING, bench_scenario
from samen_viz.bench.peer import PEER
from samen_viz.bench.shot import SHOT
from samen_viz.bench.suite import BenchOptions, Figures, Progress, Suite, total_steps
from samen_viz.errors import SamenVizError

SUITES: tuple[Suite, ...] = (PLANNER, TRACKING, SHOT, KERNEL_CACHE, PEER, APP, BROWSER, ATLAS)
"""Every suite, in the order they run and read."""


class Bar(Protocol):
    """What the runner needs of a progress bar (a :class:`tqdm.tqdm` has it)."""

    def update(self, n: int = 1) -> Any:
        """Count ``n`` steps done."""

    def set_postfix_str(self, s: str = "", refresh: bool = True) -> Any:
        """Say what goes on."""


MakeBar = Callable[[int, str], AbstractContextManager[Bar]]
"""Makes the progress bar from its total and its label."""


def _stderr_bar(total: int, label: str) -> tqdm:
    return tqdm(total=total, desc=label, file=sys.stderr)


def run_bench(
    options: BenchOptions | None = None,
    progress: MakeBar | None = None,
    suites: Sequence[Suite] = SUITES,
) -> Figures:
    """Run every suite that has steps with ``options``; returns the ``samen-viz bench --json``
    object.

    ``progress(total, label)`` makes the progress bar (default: tqdm on stderr); its total
    is the sum of the suites' declared steps, and each suite advances it once a step. Every
    run checks it: a suite that takes another number of steps than it declares is a bench
    bug, and raises.

    Raises:
        SamenVizError: a suite took another number of steps than it declared.
    """
    o = options or BenchOptions()
    sc = bench_scenario(o)
    out: Figures = {"nodes": o.nodes, "preset": sc.preset, "eps": sc.eps, "replans": o.replans}
    chosen = [s for s in suites if s.steps(o) > 0]
    with (progress or _stderr_bar)(total_steps(chosen, o), "bench") as bar:
        taken = [0]

        def advance(what: str) -> None:
            taken[0] += 1
            bar.set_postfix_str(what, refresh=False)
            bar.update()

        def note(what: str) -> None:
            bar.set_postfix_str(what)

        for suite in chosen:
            note(suite.name)
            taken[0] = 0
            out.update(suite.run(o, Progress(advance, note)))
            if taken[0] != suite.steps(o):
                raise SamenVizError(
                    f"bench suite {suite.name!r} took {taken[0]} steps but declared "
                    f"{suite.steps(o)}: the progress bar would lie"
                )
    return out


def format_bench(result: Figures, suites: Sequence[Suite] = SUITES) -> str:
    """The bench figures as readable lines (of each suite the result has)."""
    lines: list[str] = []
    for suite in suites:
        if suite.marker in result:
            lines += suite.lines(result)
    return "\n".join(lines)


__all__ = ["SUITES", "Bar", "MakeBar", "format_bench", "run_bench"]
