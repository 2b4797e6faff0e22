"""``samen-viz report``: the paper's figures and tables regenerated for a scenario.

Writes, into one folder: the analogs of Figure 3 (the three paths), Figure 4 (optimal vs
brachistochrone distance), Figure 5 (tracking by both controllers) and Figure 6 (tracking
error) as PNG and SVG; Table 1 and Table 2 as Markdown and CSV; the Theorem 2 verdict; a sweep
over ε of t_f, J and the cycloid-fit residual with its plot; and ``report.json`` with every
number. Plotting needs matplotlib (the ``report`` extra); nothing else in samen_viz imports it.

The modules: ``make`` (:func:`make_report`: the run, Figures 3 and 4, the tables, the sweep),
``tracking`` (Figures 5 and 6), ``atlas`` (a grid atlas's columns on slices) and ``output``
(matplotlib loaded, figures and tables written).
"""

from __future__ import annotations

from samen_viz.report.atlas import MAX_SLICES, atlas_figures
from samen_viz.report.make import SWEEP_EPS, Report, make_report
from samen_viz.report.output import ReportError
from samen_viz.report.tracking import tracking_figures

__all__ = [
    "MAX_SLICES",
    "SWEEP_EPS",
    "Report",
    "ReportError",
    "atlas_figures",
    "make_report",
    "tracking_figures",
]
