"""Unit vectors, robust to huge and tiny components (scaled by the largest before the norm)."""
from __future__ import annotations

import numpy as np


def unit(v) -> np.ndarray:
    """Unit vector(s) along the last axis; a zero vector stays zero."""
    v = np.asarray(v, dtype=np.float64)
    m = np.abs(v).max(axis=-1, keepdims=True)
    m = np.where(m > 0, m, 1.0)
    w = v / m
    n = np.linalg.norm(w, axis=-1, keepdims=True)
    return w / np.where(n > 0, n, 1.0)


def cross3(a, b) -> np.ndarray:
    """The cross product (3,) of two 3-vectors, in float64.

    The same products and differences as `np.cross`, bit for bit (overflow to inf and nan
    included), without its axis handling: a twentieth of its cost on one pair of vectors.
    """
    a0, a1, a2 = float(a[0]), float(a[1]), float(a[2])
    b0, b1, b2 = float(b[0]), float(b[1]), float(b[2])
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])
