"""What the app measures of itself, for ``samen-viz bench`` and nothing else: no viser here.

The app records into one :class:`Probe`; the product never reads it. A bench or a test reads
its lists after a change has been published (``SamenApp.wait_for``).
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

KEEP = 600
"""Most entries a list keeps (the newest)."""


@dataclass
class Probe:
    """Latencies the app measured, newest last (each list keeps the last :data:`KEEP`)."""

    latencies_ms: list[float] = field(default_factory=list)
    """Per published snapshot: from the change to scene and panel set [ms]."""
    plan_latencies_ms: list[float] = field(default_factory=list)
    """Per re-plan: from the change to its Table 1 sent, before the checks [ms]."""
    plans_sent: list[tuple[float, tuple[float, ...]]] = field(default_factory=list)
    """Per plan sent (its Table 1 out, in the plan stage or with its whole snapshot): when
    (``time.monotonic()`` [s]) and its goal in world coordinates [m]."""
    frame_ms: list[float] = field(default_factory=list)
    """Wall time between animation frames [ms]."""
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def record(self, name: str, ms: float) -> None:
        """Append ``ms`` to the list ``name`` (one of the fields above)."""
        with self._lock:
            values: list[float] = getattr(self, name)
            values.append(float(ms))
            del values[:-KEEP]

    def sent(self, goal: tuple[float, ...]) -> None:
        """A plan for ``goal`` (world [m]) went out now."""
        with self._lock:
            self.plans_sent.append((time.monotonic(), tuple(map(float, goal))))
            del self.plans_sent[:-KEEP]


__all__ = ["Probe"]
