"""The planner's derivatives compiled (or loaded from the private cache) after the first
result, on a thread of its own: warm re-plans use them from then on."""

from __future__ import annotations

import logging
import threading

from samen_viz.native import stop_builds
from samen_viz.study.case import Case
from samen_viz.study.plan import get_planner

log = logging.getLogger(__name__)

COMPILE_AFTER_S = 5.0
"""How long after the first result the derivatives are compiled or loaded [s]: even a cache
load takes a core for most of a second, which the page's start would miss."""


class Warmup:
    """Compiles the planner's Jacobian and Hessian once, when told (see ``start``)."""

    def __init__(self, enabled: bool) -> None:
        """Do nothing unless ``enabled``."""
        self._enabled = enabled
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.done = threading.Event()
        """Set once the derivatives are compiled (or could not be)."""
        self.note: str | None = None
        """How the compile went, in words (None before it ends)."""

    def start(self, case: Case) -> None:
        """Compile ``case``'s planner ``COMPILE_AFTER_S`` from now (once; if enabled)."""
        if not self._enabled or self._thread is not None:
            return
        self._thread = threading.Thread(
            target=self._compile, args=(case,), name="samen-compile", daemon=True
        )
        self._thread.start()

    def stop(self) -> None:
        """A compile still running dies with the app (and cleans its build folder up)."""
        self._stop.set()
        if self._thread is not None and not self.done.is_set():
            stop_builds()
            self._thread.join(timeout=5.0)

    def _compile(self, case: Case) -> None:
        if self._stop.wait(COMPILE_AFTER_S):
            self.note = "not compiled: the app stopped first"
            self.done.set()
            return
        sc = case.scenario
        try:
            # the engine's planner (compile_nlp: it looked in the cache when it was built)
            built = get_planner(sc.robot, sc.nodes, True).ocp.compile_derivatives()
            self.note = "; ".join(
                f"{name}: {b.source} ({b.build_ms / 1e3:.1f} s)"
                + (f", {b.reason}" if b.reason else "")
                for name, b in built.items()
            )
        except Exception as exc:  # the VM keeps working: say so, never fail the app
            self.note = f"not compiled: {exc!r}"
        log.info("planner derivatives: %s", self.note)
        self.done.set()


__all__ = ["COMPILE_AFTER_S", "Warmup"]
