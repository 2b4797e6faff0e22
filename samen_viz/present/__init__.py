"""What samen_viz shows, decided once, split by what it presents:

- :mod:`~samen_viz.present.styles`: the paths' and controllers' labels, colours and dashes;
- :mod:`~samen_viz.present.vision`: colour-blindness simulation and ΔE (the palette's check);
- :mod:`~samen_viz.present.table`: the one table model (:class:`Table`, :meth:`Table.select`);
- :mod:`~samen_viz.present.tables`: the paper's Table 1 (a shot's too) and Table 2;
- :mod:`~samen_viz.present.theorem2`: the Theorem 2 verdict and the cycloid fit in words;
- the atlas's colourings and colour scales (:mod:`samen_viz.atlas.colors`) and its summary in
  words (:mod:`samen_viz.atlas.words`) live next to the atlas, re-exported here.

The command line, the app's panel and the report only lay these out in their medium; the
JSON keeps full precision. ``from samen_viz.present import X`` keeps working for every name.
"""

from __future__ import annotations

from typing import Any

from samen_viz.present.styles import (
    CONTROLLER_COLORS,
    CONTROLLER_DASHES,
    CONTROLLER_LABELS,
    CONTROLLER_SHORT,
    PATH_STYLES,
    TRACKED_COLOR,
    TRACKED_DASH,
    PathStyle,
    css_dash_background,
    mpl_linestyle,
)
from samen_viz.present.table import Cell, Column, Table, number, word
from samen_viz.present.tables import shot_table1, start_words, table1, table2
from samen_viz.present.theorem2 import cycloid_fit_text, segment_verdicts, theorem2_verdict

_ATLAS = {
    "ATLAS_METRICS": "colors",
    "LIMIT_PERCENTILES": "colors",
    "AtlasMetric": "colors",
    "ColorScale": "colors",
    "color_scale": "colors",
    "atlas_summary_lines": "words",
}
"""Names re-exported from ``samen_viz.atlas.colors`` and ``.words``, looked up when first
asked for (those modules use the styles here: imported eagerly, the two would be a cycle)."""


def __getattr__(name: str) -> Any:
    if name in _ATLAS:
        from importlib import import_module

        return getattr(import_module(f"samen_viz.atlas.{_ATLAS[name]}"), name)
    raise AttributeError(f"module 'samen_viz.present' has no attribute {name!r}")


__all__ = [
    "ATLAS_METRICS",
    "CONTROLLER_COLORS",
    "CONTROLLER_DASHES",
    "CONTROLLER_LABELS",
    "CONTROLLER_SHORT",
    "LIMIT_PERCENTILES",
    "PATH_STYLES",
    "TRACKED_COLOR",
    "TRACKED_DASH",
    "AtlasMetric",
    "Cell",
    "ColorScale",
    "Column",
    "PathStyle",
    "Table",
    "atlas_summary_lines",
    "color_scale",
    "css_dash_background",
    "cycloid_fit_text",
    "mpl_linestyle",
    "number",
    "segment_verdicts",
    "shot_table1",
    "start_words",
    "table1",
    "table2",
    "theorem2_verdict",
    "word",
]
