"""When back faces can be culled: in the main pass (seen from the camera) and in a depth pass (from a light).

Culling is only ever an optimisation: each test answers True only where the
culled faces could change no pixel.
"""
from __future__ import annotations

import numpy as np

from .scene import DirectionalLight


def cull_back_faces(closed: bool, corners: np.ndarray, camera) -> bool:
    """Whether an object's back faces can be culled: it is `closed` (`Surface.closed`) and
    all world corners (8, 3) of its bounds lie beyond the projection's near plane, so that
    no clipped front face can open a view of its inside (the far plane never can: a back
    face lies behind the front face a ray enters through)."""
    if not closed:
        return False
    depth = (corners - camera.eye) @ camera.forward
    near = camera.buffer_near
    return bool(depth.min() > near + 1e-3 * abs(near))


def outside_box(light, corners: np.ndarray) -> bool:
    """Whether `light` lies outside the axis-aligned hull of world corners (8, 3).

    A directional light always does. Every buffer's near plane lies in front
    of its nearest caster (`shadow_buffers.fit_*`), so no caster is clipped open.
    """
    if isinstance(light, DirectionalLight):
        return True
    p = np.asarray(light.position, dtype=np.float64)
    return bool(np.any(p < corners.min(0)) or np.any(p > corners.max(0)))
