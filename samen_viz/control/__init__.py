"""Tracking controllers: one protocol, one module per law."""

from __future__ import annotations

from samen_viz.control.base import Controller, LawInputs, LawOutputs
from samen_viz.control.pid import PID
from samen_viz.control.sliding_mode import SlidingMode

CONTROLLERS: dict[str, type] = {"pid": PID, "smc": SlidingMode}
"""Controller classes by name; the simulation compiles every one of them into its step."""

__all__ = ["CONTROLLERS", "PID", "Controller", "LawInputs", "LawOutputs", "SlidingMode"]
