"""The race as an offline HTML page, seen from the camera the user had, with a legend.

viser's scene serializer records the scene and replays it in a self-contained page, but its
camera is the server's initial one. The page starts from the camera these messages set
(recorded first, at time 0, as an *initial* camera — a viewer may still orbit); the legend is
a fixed box added to the page.
"""

from __future__ import annotations

import html

from samen_viz.app.internals import insert_initial_camera
from samen_viz.app.view import View
from samen_viz.present.styles import css_dash_background, dash_of


def record_camera(serializer, view: View) -> None:
    """Record ``view`` as the page's starting camera (see ``app.internals``)."""
    insert_initial_camera(serializer, view.up, view.fov, view.eye, view.target)


def with_legend(page: str, lines: list[tuple[str | None, str]]) -> str:
    """The page with a legend box (the paths' colours and times, ε) in its bottom-left corner,
    above the page's playback bar."""
    rows = []
    for color, text in lines:
        swatch = (
            '<span style="display:inline-block;width:2.2em;height:3px;'
            f"background:{css_dash_background(color, dash_of(color))};"
            'vertical-align:middle;margin-right:0.5em"></span>'
            if color
            else ""
        )
        rows.append(f"<div>{swatch}{html.escape(text)}</div>")
    box = (
        '<div id="samen-legend" style="position:fixed;left:12px;bottom:60px;z-index:1000;'
        "background:rgba(255,255,255,0.88);padding:6px 10px;border-radius:6px;"
        'font:13px sans-serif;color:#222;pointer-events:none">'
        "<div style='font-weight:bold;margin-bottom:2px'>samen_viz — one lap of the race</div>"
        + "".join(rows)
        + "</div>"
    )
    end = page.rindex("</body>")
    return page[:end] + box + page[end:]


__all__ = ["record_camera", "with_legend"]
