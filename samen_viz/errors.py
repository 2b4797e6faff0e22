"""Exceptions raised by samen_viz.

Every error the package raises on purpose derives from :class:`SamenVizError`, so a caller
(the command line, the app) can catch one type and show its message. Messages name the
offending value and the limit it broke.
"""

from __future__ import annotations


class SamenVizError(Exception):
    """Base class of every error samen_viz raises on purpose."""


class InvalidParameterError(SamenVizError, ValueError):
    """A setting is out of its allowed range (non-finite, negative, too small, unknown)."""


class WorkspaceError(InvalidParameterError):
    """A point lies outside the workspace or where the robot cannot hang within its bounds."""


class InfeasibleError(SamenVizError):
    """A requested motion or force cannot be produced within the robot's bounds."""


class SolverError(SamenVizError):
    """A numerical solver failed and produced no usable answer."""
