"""How a colour looks to people with colour-vision deficiencies, and how far apart two colours
are: sRGB → linear RGB → (simulated deficiency) → CIELAB (D65), and the CIE76 difference ΔE.

The simulation is Machado, Oliveira & Fernandes (2009), "A physiologically-based model for
simulation of color vision deficiency", IEEE TVCG 15(6), at severity 1.0 (protanopia,
deuteranopia, tritanopia): their published 3 × 3 matrices, applied in linear RGB. Pure NumPy;
the palette of :mod:`samen_viz.present.styles` is checked with it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

MACHADO: dict[str, FloatArray] = {
    "protanopia": np.array(
        [
            [0.152286, 1.052583, -0.204868],
            [0.114503, 0.786281, 0.099216],
            [-0.003882, -0.048116, 1.051998],
        ]
    ),
    "deuteranopia": np.array(
        [
            [0.367322, 0.860646, -0.227968],
            [0.280085, 0.672501, 0.047413],
            [-0.011820, 0.042940, 0.968881],
        ]
    ),
    "tritanopia": np.array(
        [
            [1.255528, -0.076749, -0.178779],
            [-0.078411, 0.930809, 0.147602],
            [0.004733, 0.691367, 0.303900],
        ]
    ),
}
"""Machado et al. (2009), severity 1.0: linear RGB → the RGB that deficiency sees."""

VISIONS = ("normal", *MACHADO)
"""Normal vision and the three simulated deficiencies."""

_SRGB_TO_XYZ = np.array(
    [[0.4124564, 0.3575761, 0.1804375], [0.2126729, 0.7151522, 0.0721750],
     [0.0193339, 0.1191920, 0.9503041]]
)  # fmt: skip
_WHITE_D65 = np.array([0.95047, 1.0, 1.08883])


def hex_rgb(color: str) -> FloatArray:
    """``#rrggbb`` as sRGB on [0, 1]. Shape (3,)."""
    return np.array([int(color[i : i + 2], 16) for i in (1, 3, 5)], dtype=float) / 255.0


def srgb_to_linear(rgb: FloatArray) -> FloatArray:
    """Undo the sRGB transfer curve (IEC 61966-2-1)."""
    c = np.asarray(rgb, dtype=float)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def simulate(linear_rgb: FloatArray, vision: str) -> FloatArray:
    """Linear RGB as ``vision`` sees it (clipped to the gamut); "normal" changes nothing.

    Raises:
        ValueError: for an unknown vision.
    """
    if vision == "normal":
        return np.asarray(linear_rgb, dtype=float)
    if vision not in MACHADO:
        raise ValueError(f"vision must be one of {VISIONS}, got {vision!r}")
    return np.clip(np.asarray(linear_rgb, dtype=float) @ MACHADO[vision].T, 0.0, 1.0)


def linear_to_lab(linear_rgb: FloatArray) -> FloatArray:
    """Linear sRGB → CIELAB (L*, a*, b*) under D65."""
    xyz = np.asarray(linear_rgb, dtype=float) @ _SRGB_TO_XYZ.T / _WHITE_D65
    d = 6.0 / 29.0
    f = np.where(xyz > d**3, np.cbrt(xyz), xyz / (3 * d * d) + 4.0 / 29.0)
    return np.stack(
        [
            116.0 * f[..., 1] - 16.0,
            500.0 * (f[..., 0] - f[..., 1]),
            200.0 * (f[..., 1] - f[..., 2]),
        ],
        axis=-1,
    )


def lab(color: str, vision: str = "normal") -> FloatArray:
    """The CIELAB of ``#rrggbb`` as ``vision`` sees it. Shape (3,)."""
    return linear_to_lab(simulate(srgb_to_linear(hex_rgb(color)), vision))


def delta_e(a: str, b: str, vision: str = "normal") -> float:
    """CIE76 ΔE between two ``#rrggbb`` colours as ``vision`` sees them (about 2.3 is just
    noticeable; 40 is far apart)."""
    return float(np.linalg.norm(lab(a, vision) - lab(b, vision)))


__all__ = [
    "MACHADO",
    "VISIONS",
    "delta_e",
    "hex_rgb",
    "lab",
    "linear_to_lab",
    "simulate",
    "srgb_to_linear",
]
