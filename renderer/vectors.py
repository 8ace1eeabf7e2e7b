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
