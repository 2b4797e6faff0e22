"""How the paths and the controllers are named and coloured, once for every medium (the
app's scene and panel, the report's figures, the picture's caption)."""

from __future__ import annotations

from dataclasses import dataclass

from samen_viz.config import PATH_NAMES


@dataclass(frozen=True)
class PathStyle:
    """How one path is named and drawn."""

    name: str
    """Its key (:data:`~samen_viz.config.PATH_NAMES`)."""
    label: str
    """Its name for people."""
    color: str
    """Its colour, ``#rrggbb``: line, ghost, legend and figures."""

    @property
    def rgb(self) -> tuple[int, int, int]:
        """The colour as 0–255 integers."""
        return tuple(int(self.color[i : i + 2], 16) for i in (1, 3, 5))  # type: ignore[return-value]


PATH_STYLES: dict[str, PathStyle] = {
    s.name: s
    for s in (
        PathStyle("optimal", "optimal", "#e67e22"),
        PathStyle("brachistochrone", "brachistochrone", "#2ea043"),
        PathStyle("linear", "straight line", "#3478dc"),
    )
}
"""Every path's style, in :data:`PATH_NAMES` order."""
assert tuple(PATH_STYLES) == PATH_NAMES

CONTROLLER_LABELS = {"pid": "PID", "smc": "sliding mode"}
"""Each controller's name for people."""

CONTROLLER_COLORS = {"pid": "#d62728", "smc": "#1f77b4"}
"""Each controller's colour, the same in the app's charts and the report's figures."""

CONTROLLER_SHORT = {"smc": "SMC"}
"""A controller's name in a narrow table, where it differs (explained under the table)."""


__all__ = ["CONTROLLER_COLORS", "CONTROLLER_LABELS", "CONTROLLER_SHORT", "PATH_STYLES", "PathStyle"]
