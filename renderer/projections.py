"""Projection and view matrices, (4, 4) float64, OpenGL clip conventions (depth −z, clip cube [−1, 1]³).

The camera (`camera_setup`) and the shadow buffers (`shadows.buffers`) both
build theirs here.
"""
from __future__ import annotations

import math

import numpy as np


def _frustum(sx: float, sy: float, cx: float, cy: float, near: float, far: float) -> np.ndarray:
    """A perspective matrix from its scale (sx, sy) and centre shift (cx, cy) across."""
    m = np.zeros((4, 4))
    m[0, 0] = sx
    m[0, 2] = cx
    m[1, 1] = sy
    m[1, 2] = cy
    m[2, 2] = -(far + near) / (far - near)
    m[2, 3] = -2.0 * far * near / (far - near)
    m[3, 2] = -1.0
    return m


def perspective(l: float, r: float, b: float, t: float, near: float, far: float) -> np.ndarray:
    """Frustum with extents given as tangents (at unit depth)."""
    return _frustum(2.0 / (r - l), 2.0 / (t - b), (r + l) / (r - l), (t + b) / (t - b), near, far)


def perspective_fov(fov_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """Symmetric frustum of vertical field of view `fov_deg` and aspect width / height."""
    t = 1.0 / math.tan(math.radians(fov_deg) / 2.0)
    return _frustum(t / aspect, t, 0.0, 0.0, near, far)


def orthographic(x0: float, x1: float, y0: float, y1: float, z0: float, z1: float) -> np.ndarray:
    """Mapping view x∈[x0,x1], y∈[y0,y1] and depth (−z) ∈ [z0, z1] to the clip cube."""
    m = np.eye(4)
    m[0, 0], m[0, 3] = 2.0 / (x1 - x0), -(x1 + x0) / (x1 - x0)
    m[1, 1], m[1, 3] = 2.0 / (y1 - y0), -(y1 + y0) / (y1 - y0)
    m[2, 2], m[2, 3] = -2.0 / (z1 - z0), -(z1 + z0) / (z1 - z0)
    return m


def view(rotation: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Camera-relative world → a view with axes `rotation` (3, 3) (rows) at camera-relative `origin` (3,)."""
    v = np.eye(4)
    v[:3, :3] = rotation
    v[:3, 3] = -rotation @ origin
    return v
