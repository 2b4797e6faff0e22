"""How the paths and the controllers are named, coloured and dashed, once for every medium
(the app's scene, panel and charts, the report's figures, the picture's caption).

The colours are Okabe & Ito's (2008) colour-blind-safe set, chosen so that every two path
colours, and the two controllers', are at least :data:`MIN_DELTA_E` apart (CIE76) in normal
vision and in simulated protanopia, deuteranopia and tritanopia
(:mod:`samen_viz.present.vision`), and every path colour at least :data:`MIN_DELTA_E_WHITE`
from the white the scene and the pictures are drawn on. Each path also has its own dash
pattern, so that a greyscale print tells them apart."""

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
    dash: tuple[float, ...] = ()
    """Its dash pattern: on, off, on, off … lengths [px] at a 2–3 px line; () is solid."""

    @property
    def rgb(self) -> tuple[int, int, int]:
        """The colour as 0–255 integers."""
        return tuple(int(self.color[i : i + 2], 16) for i in (1, 3, 5))  # type: ignore[return-value]

    def mpl_linestyle(self, linewidth: float) -> str | tuple[float, tuple[float, ...]]:
        """The dash pattern as matplotlib's ``linestyle`` for a line ``linewidth`` points wide."""
        return mpl_linestyle(self.dash, linewidth)


def mpl_linestyle(
    dash: tuple[float, ...], linewidth: float
) -> str | tuple[float, tuple[float, ...]]:
    """A dash pattern [px] as matplotlib's ``linestyle`` for a line ``linewidth`` [pt] wide
    (1 px = 0.75 pt; matplotlib scales a pattern by the line's width)."""
    if not dash:
        return "-"
    return (0.0, tuple(0.75 * d / linewidth for d in dash))


def css_dash_background(color: str, dash: tuple[float, ...]) -> str:
    """A dash pattern [px] drawn in CSS: a ``background`` of ``color`` that repeats it
    along a line (a plain fill when solid)."""
    if not dash:
        return color
    stops, x = [], 0.0
    for i, d in enumerate(dash):
        paint = color if i % 2 == 0 else "transparent"
        stops.append(f"{paint} {x:g}px {x + d:g}px")
        x += d
    return f"repeating-linear-gradient(to right, {', '.join(stops)})"


PATH_STYLES: dict[str, PathStyle] = {
    s.name: s
    for s in (
        PathStyle("optimal", "optimal", "#d55e00"),  # Okabe–Ito vermillion, solid
        PathStyle("brachistochrone", "brachistochrone", "#0072b2", (9.0, 5.0)),  # blue, dashed
        PathStyle("linear", "straight line", "#000000", (9.0, 4.0, 2.0, 4.0)),  # black, dash-dot
    )
}
"""Every path's style, in :data:`PATH_NAMES` order."""

TRACKED_COLOR = "#666666"
"""The tracked path's colour: a neutral grey (no path's colour; drawn thinner and dotted)."""

TRACKED_DASH = (2.0, 4.0)
"""The tracked path's dash pattern [px]: dotted, unlike every path's."""


def dash_of(color: str | None) -> tuple[float, ...]:
    """The dash pattern of the line drawn in ``color`` (a path's, the tracked path's; solid
    for any other): what a caption or a legend that lists colours draws beside each."""
    if color == TRACKED_COLOR:
        return TRACKED_DASH
    for s in PATH_STYLES.values():
        if s.color == color:
            return s.dash
    return ()


MIN_DELTA_E = 40.0
"""Least CIE76 ΔE between two path colours, or the two controllers', in every vision."""

MIN_DELTA_E_WHITE = 30.0
"""Least CIE76 ΔE between a path colour and white, in every vision (readable on white)."""
assert tuple(PATH_STYLES) == PATH_NAMES

CONTROLLER_LABELS = {"pid": "PID", "smc": "sliding mode"}
"""Each controller's name for people."""

CONTROLLER_COLORS = {"pid": "#e69f00", "smc": "#56b4e9"}
"""Each controller's colour (Okabe–Ito orange and sky blue), the same in the app's charts and
the report's figures."""

CONTROLLER_DASHES: dict[str, tuple[float, ...]] = {"pid": (), "smc": (7.0, 3.0)}
"""Each controller's dash pattern [px]: PID solid, sliding mode dashed."""

CONTROLLER_SHORT = {"smc": "SMC"}
"""A controller's name in a narrow table, where it differs (explained under the table)."""


__all__ = [
    "CONTROLLER_COLORS",
    "CONTROLLER_DASHES",
    "CONTROLLER_LABELS",
    "CONTROLLER_SHORT",
    "MIN_DELTA_E",
    "MIN_DELTA_E_WHITE",
    "PATH_STYLES",
    "TRACKED_COLOR",
    "TRACKED_DASH",
    "PathStyle",
    "css_dash_background",
    "dash_of",
    "mpl_linestyle",
]
