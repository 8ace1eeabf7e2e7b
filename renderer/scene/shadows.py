"""Scene-wide shadow settings."""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np
from pydantic import Field

from .base import StrictModel
from .types import Finite, NonNegative, NonZeroVec3, Vec3


class ShadowPlane(StrictModel):
    point: Vec3 = Field((0.0, 0.0, 0.0), description="A point on the receiver plane.")
    normal: NonZeroVec3 = Field((0.0, 1.0, 0.0), description="The receiver plane's normal (its lit side).")


class Shadows(StrictModel):
    technique: Literal["map", "planar", "none"] = Field(
        "map", description="map: shadow buffers; planar: projected onto `plane`; none: no shadows at all.")
    map_size: Optional[int] = Field(
        None, strict=True, ge=64, le=8192,
        description="Shadow buffer resolution in texels per side, used exactly when given. Absent (an extension "
                    "of the spec, whose default is 2048): automatic, the output's larger side times 2 (hard) or "
                    "4 (pcf) rounded up to a power of two, 512..4096, halved while the casting lights' "
                    "buffers would pass the shadow-texel limit.")
    filter: Literal["hard", "pcf"] = Field("hard", description="hard (0 or 1) or pcf (percentage-closer).")
    pcf_radius: Finite = Field(1.0, gt=0, le=16, description="PCF kernel radius in texels.")
    bias: Optional[NonNegative] = Field(
        None, description="Depth bias in scene units: the shadow test is made at the point moved this far "
                          "towards the light. Automatic (slope-scaled plus normal offset) when absent.")
    plane: ShadowPlane = Field(
        default_factory=ShadowPlane,
        description="Receiver plane of `planar`. Absent (an extension of the spec, whose default is y = 0): the "
                    "scene's ground, the lowest `plane` object that faces up (its normal within 60° of +y), "
                    "else y = 0.")


def world_plane(obj) -> Optional[tuple[np.ndarray, np.ndarray]]:
    """(point (3,), unit normal (3,)) of a `plane` object's world plane, None where its transform
    collapses it. A plane shape is the local y = 0 square: its plane passes through the transform's
    translation, its normal is local +y under the inverse transpose (∝ the cross of the z and x columns)."""
    m = obj.transform.to_matrix()
    normal = np.cross(m[:3, 2], m[:3, 0])
    length = float(np.linalg.norm(normal))
    if not (length > 0 and np.all(np.isfinite(normal))):
        return None
    return m[:3, 3], normal / length


def ground_plane(objects) -> Optional[ShadowPlane]:
    """The lowest `plane` object among `objects` whose normal lies within 60° of +y, as a receiver
    plane; None when there is none."""
    best = None
    for obj in objects:
        plane = world_plane(obj) if obj.shape == "plane" else None
        if plane is None or plane[1][1] < 0.5:
            continue
        if best is None or plane[0][1] < best[0][1]:
            best = plane
    if best is None:
        return None
    return ShadowPlane(point=tuple(float(x) for x in best[0]), normal=tuple(float(x) for x in best[1]))


AUTO_MAP_MIN, AUTO_MAP_MAX = 512, 4096


def auto_map_size(width: int, height: int, buffers: int, max_texels: int, pcf: bool = False) -> int:
    """The automatic `map_size`: two texels per output pixel (four with PCF) where a buffer spans the view.

    PCF gets twice the density because its kernel is sized in texels: a
    coarser buffer widens the penumbra, which `shaded report` shows as error
    (2× was enough for hard shadows there, not for PCF).
    k·max(width, height), k = 4 with PCF else 2, rounded up to a power of two within
    [AUTO_MAP_MIN, AUTO_MAP_MAX], halved (not below 64) while `buffers`
    square buffers of that size (a point light counts six) pass `max_texels`.
    """
    size = AUTO_MAP_MIN
    need = (4 if pcf else 2) * max(width, height)
    while size < AUTO_MAP_MAX and size < need:
        size *= 2
    while size > 64 and buffers * size * size > max_texels:
        size //= 2
    return size
