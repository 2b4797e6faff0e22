"""What the app measures of itself, for ``samen-viz bench`` and nothing else: no viser here.

The app records into one :class:`Probe`; the product never reads it. A bench or a test reads
its lists after a change has been published (``SamenApp.wait_for``).
"""

from __future__ import annotations

import threading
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
    frame_ms: list[float] = field(default_factory=list)
    """Wall time between animation frames [ms]."""
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def record(self, name: str, ms: float) -> None:
        """Append ``ms`` to the list ``name`` (one of the fields above)."""
        with self._lock:
            values: list[float] = getattr(self, name)
            values.append(float(ms))
            del values[:-KEEP]


__all__ = ["Probe"]
