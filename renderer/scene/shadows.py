"""Scene-wide shadow settings."""
from __future__ import annotations

from typing import Literal, Optional

from pydantic import Field

from .base import StrictModel
from .types import Finite, NonNegative, NonZeroVec3, Vec3


class ShadowPlane(StrictModel):
    point: Vec3 = Field((0.0, 0.0, 0.0), description="A point on the receiver plane.")
    normal: NonZeroVec3 = Field((0.0, 1.0, 0.0), description="The receiver plane's normal (its lit side).")


class Shadows(StrictModel):
    technique: Literal["map", "planar", "none"] = Field(
        "map", description="map: shadow buffers; planar: projected onto `plane`; none: no shadows at all.")
    map_size: int = Field(2048, strict=True, ge=64, le=8192, description="Shadow buffer resolution in texels per side.")
    filter: Literal["hard", "pcf"] = Field("hard", description="hard (0 or 1) or pcf (percentage-closer).")
    pcf_radius: Finite = Field(1.0, gt=0, le=16, description="PCF kernel radius in texels.")
    bias: Optional[NonNegative] = Field(
        None, description="Depth bias in scene units: the shadow test is made at the point moved this far "
                          "towards the light. Automatic (slope-scaled plus normal offset) when absent.")
    plane: ShadowPlane = Field(default_factory=ShadowPlane, description="Receiver plane of `planar`.")
