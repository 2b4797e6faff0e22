"""Exceptions raised by samen_viz.

Every error the package raises on purpose derives from :class:`SamenVizError`, so a caller
(the command line, the app) can catch one type and show its message. Messages name the
offending value and the limit it broke, and never a command-line flag: an error may carry the
library parameter's name (``param``), which the command line maps to its flag. Each error has a
machine-readable :class:`~samen_viz.outcome.Code` (``code``) beside its words.
"""

from __future__ import annotations

from samen_viz.outcome import Code


class SamenVizError(Exception):
    """Base class of every error samen_viz raises on purpose.

    Args:
        message: the words: the value and the limit.
        param: the library parameter the error is about (``"workers"``), if one.
        code: why, as a constant; the class's ``default_code`` when None.
    """

    default_code: Code = Code.FAILED

    def __init__(self, message: str, *, param: str | None = None, code: Code | None = None):
        super().__init__(message)
        self.param = param
        """The library parameter's name (``"workers"``, ``"kp"``), or None."""
        self.code = code if code is not None else self.default_code
        """Why, as a constant."""


class InvalidParameterError(SamenVizError, ValueError):
    """A setting is out of its allowed range (non-finite, negative, too small, unknown)."""

    default_code = Code.INVALID


class WorkspaceError(InvalidParameterError):
    """A point lies outside the workspace or where the robot cannot hang within its bounds."""

    default_code = Code.OUT_OF_REACH


class InfeasibleError(SamenVizError):
    """A requested motion or force cannot be produced within the robot's bounds."""

    default_code = Code.INFEASIBLE


class SolverError(SamenVizError):
    """A numerical solver failed and produced no usable answer."""

    default_code = Code.SOLVER_FAILED


class ScenarioFileError(InvalidParameterError):
    """A scenario file (or a JSON's ``scenario`` block) that does not describe a valid case:
    unreadable, not TOML, an unknown section or key, a wrong shape or type, a value out of its
    range. The message names the file, the key and the limit.

    Args:
        message: the words, starting with the file's name.
        file: the file's name as the message gives it, if one.
        key: the key the error is about (``"robot.mass"``), if one.
        code: why, as a constant (a point out of reach keeps ``out_of_reach``).
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        key: str | None = None,
        code: Code | None = None,
    ):
        super().__init__(message, code=code)
        self.file = file
        """The file's name as the message gives it, or None."""
        self.key = key
        """The file's key (``"robot.mass"``, ``"preset"``), or None."""
