"""Blended (translucent) objects: an object's `blend` and the order in which blended objects are drawn.

*An extension of the specification.* A blended object is drawn over what is
behind it: with α = opacity × (its image texture's alpha, when
`texture_alpha`), the stored colour becomes α·I + (1 − α)·behind, and the
alpha channel α + (1 − α)·behind. Each blended object shows its own
nearest surface in front of what is drawn before it; blended objects are
drawn after the opaque ones, one at a time, farthest first. The order is
decided here, once, from the scene alone (the GL path and the reference
both follow it): by the distance from the camera's position to the world
centre of each object's bounds, ties in scene order. It is exact where
blended objects do not overlap along a pixel's ray in the other order, and
an approximation where they interpenetrate (as every renderer that sorts
per object is). Blended objects cast shadows as opaque ones do
(`cast_shadows: false` lets light through).
"""
from __future__ import annotations

from typing import Optional

import numpy as np
from pydantic import Field

from .base import StrictModel
from .types import UnitInterval


class Blend(StrictModel):
    """Translucency: the object is composited over what lies behind it."""

    opacity: UnitInterval = Field(1.0, description="α's constant factor (glTF's baseColorFactor alpha, an MTL d).")
    texture_alpha: bool = Field(True, strict=True,
                                description="Whether α is also multiplied by the image texture's alpha "
                                            "(filtered as its colour is).")


def blend_kind(obj) -> Optional[str]:
    """How `obj`'s α varies: "texture" (its image texture's alpha, times the opacity), "constant" (the opacity
    alone, below 1), or None where it draws opaque (no `blend`, or α = 1 everywhere)."""
    b = getattr(obj, "blend", None)
    if b is None:
        return None
    tex = obj.texture
    if b.texture_alpha and tex is not None and tex.min_alpha < 255:
        return "texture"
    return "constant" if b.opacity < 1.0 else None


def blend_order(scene) -> list[int]:
    """Indices into `scene.drawables` of the blended objects (`blend_kind`), farthest first."""
    from ..geometry import box_corners, shape_bounds

    eye = np.asarray(scene.camera.position, dtype=np.float64)
    keyed = []
    for i, obj in enumerate(scene.drawables):
        if blend_kind(obj) is None:
            continue
        centre = box_corners(shape_bounds(obj), obj.transform.to_matrix()).mean(axis=0)
        keyed.append((-float(np.linalg.norm(centre - eye)), i))
    return [i for _, i in sorted(keyed)]
