"""One result convention: a machine-readable :class:`Code` beside the human ``reason``.

Every result that may not exist — a path, a timing, a fit, a comparison, a solve — carries
``code: Code`` (``Code.OK`` when it exists) and ``reason: str | None`` (the words, with the
numbers; None when ok), and derives ``ok`` from the code (:class:`Outcome`). A program
(the atlas's summary, a test) reads the code; a person reads the reason. Errors carry a code
too (:class:`~samen_viz.errors.SamenVizError`), so a failed atlas point gets one.
"""

from __future__ import annotations

from enum import StrEnum


class Code(StrEnum):
    """Why a result exists or not, as a short constant (its value is what files store)."""

    OK = "ok"
    """It exists and is within every bound."""
    INVALID = "invalid"
    """A setting is out of its range."""
    OUTSIDE_FRAME = "outside_frame"
    """A point lies outside the frame's box in x or y."""
    ABOVE_ANCHORS = "above_anchors"
    """A point lies at or above the anchor plane z = 0 (or so close that the cables are flat)."""
    BELOW_FLOOR = "below_floor"
    """A point, or a curve, lies below the floor."""
    OUT_OF_REACH = "out_of_reach"
    """The robot cannot hang at a point (or somewhere along a path) within its tensions."""
    TOO_CLOSE = "too_close"
    """Start and goal coincide, or lie closer than the shortest move planned."""
    ABOVE_START = "above_start"
    """The goal is above the start: no brachistochrone, no cycloid of (2.26)."""
    NO_TIMING = "no_timing"
    """No rest-to-rest timing of the path keeps the robot within its bounds."""
    TOO_FEW_POINTS = "too_few_points"
    """Too few points to fit."""
    SOLVER_FAILED = "solver_failed"
    """A numerical solver did not converge or degenerated."""
    NOT_APPLICABLE = "not_applicable"
    """The method does not describe this problem (nothing was solved)."""
    INFEASIBLE = "infeasible"
    """A motion or force cannot be produced within the robot's bounds."""
    FAILED = "failed"
    """Some other deliberate refusal of the package."""
    INTERNAL = "internal"
    """A bug: an unexpected exception."""


class Outcome:
    """Mixin of a frozen result dataclass with a ``code`` field: ``ok`` derived from it.

    ``available`` and ``success`` are old names of ``ok``, kept read-only for callers not yet
    changed (other branches); new code reads ``ok``.
    """

    code: Code

    def __post_init__(self) -> None:
        # a code given as its text becomes the constant; a bool is the old ``available``
        # written in the code's place (positionally): refused, not read as "not ok"
        if isinstance(self.code, bool) or self.code not in set(Code):
            raise TypeError(
                f"{type(self).__name__}.code must be a samen_viz.outcome.Code, got "
                f"{self.code!r} (results carry a code, ok is derived from it)"
            )
        object.__setattr__(self, "code", Code(self.code))

    @property
    def ok(self) -> bool:
        """Whether the result exists (``code`` is ``Code.OK``)."""
        return self.code == Code.OK

    @property
    def available(self) -> bool:
        """Old name of :attr:`ok` (read-only)."""
        return self.ok

    @property
    def success(self) -> bool:
        """Old name of :attr:`ok` (read-only)."""
        return self.ok


__all__ = ["Code", "Outcome"]
