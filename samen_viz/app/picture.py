"""A screenshot as a picture to keep: the 3-D render on the scene's white background (or
transparent), with an optional caption — the paths' colours, their times and J, ε — in
the corner where it hides the least. The app's
Screenshot button and ``samen-viz screenshot`` both make their PNG here, from the same
defaults. No viser here (the render comes in as pixels)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from PIL import Image, ImageDraw, ImageFont

from samen_viz.present import PATH_STYLES, TRACKED_COLOR
from samen_viz.present.styles import dash_of

BACKGROUNDS = ("white", "transparent")
"""Backgrounds of a picture."""


def on_background(image: NDArray[np.uint8], background: str = "white") -> Image.Image:
    """The render (RGBA from viser, its background transparent) on white, or kept transparent.

    Raises:
        ValueError: for an unknown background.
    """
    if background not in BACKGROUNDS:
        raise ValueError(f"background must be one of {BACKGROUNDS}, got {background!r}")
    img = Image.fromarray(np.ascontiguousarray(image, dtype=np.uint8))
    img = img.convert("RGBA")
    if background == "transparent":
        return img
    white = Image.new("RGBA", img.size, (255, 255, 255, 255))
    return Image.alpha_composite(white, img).convert("RGB")


def caption_lines(plan, tracked: str | None = None) -> list[tuple[str | None, str]]:
    """The caption's lines as (colour or None, text): one per path, the tracked run (``tracked``
    says what it is, e.g. "tracked by PID, error × 100"), then ε."""
    lines: list[tuple[str | None, str]] = []
    for name, p in plan.paths.items():
        style = PATH_STYLES[name]
        if p.ok and p.time is not None:
            lines.append((style.color, f"{style.label}: {p.time:.3f} s, J = {p.cost:.3f} s"))
        else:
            lines.append((style.color, f"{style.label}: none"))
    if tracked:
        lines.append((TRACKED_COLOR, tracked))
    lines.append((None, f"ε = {plan.scenario.eps:g} 1/(N·m)"))
    return lines


def _font(size: int) -> ImageFont.ImageFont:
    for name in ("DejaVuSans.ttf", "LiberationSans-Regular.ttf", "Arial.ttf"):
        try:
            return ImageFont.truetype(name, size)
        except OSError:
            continue
    return ImageFont.load_default(size)


def ink(img: Image.Image | NDArray[np.uint8]) -> NDArray[np.bool_]:
    """Pixels that carry the picture (a coloured path, a marker, a label's text, the robot),
    not its white or grey background and grid: saturated or dark. Shape (H, W)."""
    if not isinstance(img, Image.Image):
        img = Image.fromarray(np.ascontiguousarray(img, dtype=np.uint8))
    rgb = np.asarray(img.convert("RGB")).astype(np.int16)
    spread = rgb.max(axis=2) - rgb.min(axis=2)
    return (spread > 60) | (rgb.max(axis=2) < 90)


def caption_corner(img: Image.Image, width: int, height: int) -> tuple[int, int]:
    """Top-left corner (x, y) of a ``width`` × ``height`` box in whichever corner of the
    picture hides the least of it (top-left on a tie)."""
    drawn = ink(img)
    h, w = drawn.shape
    corners = [(0, 0), (w - width, 0), (0, h - height), (w - width, h - height)]
    corners = [(max(0, x), max(0, y)) for x, y in corners]
    hidden = [int(drawn[y : y + height, x : x + width].sum()) for x, y in corners]
    return corners[int(np.argmin(hidden))]


def _dash_spans(dash: tuple[float, ...], length: float, scale: float) -> list[tuple[float, float]]:
    """The drawn stretches (start, end) [px] of a swatch ``length`` long in ``dash`` (on/off
    lengths [px] at ``scale`` times; one stretch when solid)."""
    if not dash:
        return [(0.0, length)]
    spans, x, i = [], 0.0, 0
    while x < length:
        d = dash[i % len(dash)] * scale
        if i % 2 == 0:
            spans.append((x, min(length, x + d)))
        x, i = x + d, i + 1
    return spans


def add_caption(img: Image.Image, lines: list[tuple[str | None, str]]) -> Image.Image:
    """Draw the caption on a light box, in the corner where it hides the least of the
    picture (the paths, the markers): at some views the start sits in the top-left."""
    out = img.copy()
    draw = ImageDraw.Draw(out, "RGBA")
    size = max(11, round(out.height / 45))
    font = _font(size)
    pad, swatch, step = size // 2, 2 * size, round(1.45 * size)
    width = round(max(draw.textlength(text, font=font) for _, text in lines) + swatch + 3 * pad)
    height = step * len(lines) + 2 * pad
    x0, y0 = caption_corner(img, width + 2 * pad, height + 2 * pad)
    x0, y0 = x0 + pad, y0 + pad
    draw.rectangle((x0, y0, x0 + width, y0 + height), fill=(255, 255, 255, 215))
    y = y0 + pad
    for color, text in lines:
        x = x0 + pad
        if color is not None:
            mid = y + step // 2 - 1
            for a, b in _dash_spans(dash_of(color), swatch - pad, size / 12.0):
                draw.line((x + a, mid, x + b, mid), fill=color, width=max(2, size // 4))
        draw.text((x + swatch, y), text, fill=(20, 20, 20, 255), font=font)
        y += step
    return out


def picture(
    render: NDArray[np.uint8],
    plan=None,
    background: str = "white",
    caption: bool = True,
    tracked: str | None = None,
) -> Image.Image:
    """The picture to save: the render on its background, captioned from ``plan``."""
    img = on_background(render, background)
    if caption and plan is not None:
        img = add_caption(img, caption_lines(plan, tracked))
    return img


__all__ = [
    "BACKGROUNDS",
    "TRACKED_COLOR",
    "add_caption",
    "caption_corner",
    "caption_lines",
    "ink",
    "on_background",
    "picture",
]
