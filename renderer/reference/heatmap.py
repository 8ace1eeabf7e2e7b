"""The difference image: per-pixel error as a colour ramp, with a legend strip below.

Colour = the largest channel error in 1/255 steps on a log scale: black
(equal), blue (1), green (2–3), yellow (4–7), red (8–15), white (16 or more).
"""
from __future__ import annotations

import numpy as np

_STOPS = np.array([0.0, 1.0, 2.0, 4.0, 8.0, 16.0])
_COLOURS = np.array([[0, 0, 0], [40, 60, 200], [30, 190, 80], [240, 220, 40], [230, 40, 30], [255, 255, 255]],
                    dtype=np.float64)
_LEGEND_H = 22


def _ramp(err255: np.ndarray) -> np.ndarray:
    x = np.log2(1.0 + np.clip(err255, 0, 16))
    xs = np.log2(1.0 + _STOPS)
    return np.stack([np.interp(x, xs, _COLOURS[:, c]) for c in range(3)], -1)


def difference_image(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """uint8 RGB (h + legend, max(w, 160), 3): the heatmap of |a − b| (uint8 inputs) and its legend."""
    from PIL import Image, ImageDraw

    err = np.abs(a.astype(np.int64) - b.astype(np.int64)).max(axis=-1).astype(np.float64)
    h, w = err.shape
    heat = _ramp(err).astype(np.uint8)
    width = max(w, 160)
    canvas = np.zeros((h + _LEGEND_H, width, 3), dtype=np.uint8)
    canvas[:h, :w] = heat
    bar_w = width - 8
    ticks = np.linspace(0, np.log2(17), bar_w)
    bar = _ramp(2.0 ** ticks - 1.0).astype(np.uint8)
    canvas[h + 2:h + 8, 4:4 + bar_w] = bar[None]
    img = Image.fromarray(canvas)
    draw = ImageDraw.Draw(img)
    for v, label in ((0, "0/255"), (2, "2"), (4, "4"), (8, "8"), (16, "16+")):
        x = 4 + int(np.log2(1 + v) / np.log2(17) * (bar_w - 1))
        x = min(x, width - 6 * len(label) - 1)
        draw.text((x, h + 9), label, fill=(220, 220, 220))
    return np.asarray(img)
