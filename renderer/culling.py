"""When back faces can be culled: in the main pass (seen from the camera) and in a depth pass (from a light).

Culling is only ever an optimisation: each test answers True only where the
culled faces could change no pixel.
"""
from __future__ import annotations

import numpy as np

from .scene import DirectionalLight


def cull_back_faces(closed: bool, corners: np.ndarray, camera) -> np.ndarray:
    """Whether objects' back faces can be culled, (...) bool: their surface is `closed`
    (`Surface.closed`) and all world corners (..., 8, 3) of their bounds lie beyond the
    projection's near plane, so that no clipped front face can open a view of the inside
    (the far plane never can: a back face lies behind the front face a ray enters through)."""
    if not closed:
        return np.zeros(corners.shape[:-2], dtype=bool)
    depth = (corners - camera.eye) @ camera.forward
    near = camera.buffer_near
    return depth.min(axis=-1) > near + 1e-3 * abs(near)


def outside_box(light, corners: np.ndarray) -> np.ndarray:
    """Whether `light` lies outside the axis-aligned hull of each box of world corners (..., 8, 3): (...) bool.

    A directional light always does. Every buffer's near plane lies in front
    of its nearest caster (`shadow_buffers.fit_*`), so no caster is clipped open.
    """
    if isinstance(light, DirectionalLight):
        return np.ones(corners.shape[:-2], dtype=bool)
    p = np.asarray(light.position, dtype=np.float64)
    return np.any(p < corners.min(-2), axis=-1) | np.any(p > corners.max(-2), axis=-1)
