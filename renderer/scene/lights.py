"""Light sources: point, directional and spot, plus the homogeneous form."""
from __future__ import annotations

from typing import Annotated, Any, Literal, Optional, Union

from pydantic import BeforeValidator, Field, field_validator

from .base import StrictModel, field_error, known_tag
from .types import Color, Finite, NonNegative, NonZeroVec3, Vec3

Attenuation = tuple[NonNegative, NonNegative, NonNegative]


class LightBase(StrictModel):
    color: Color = Field((1.0, 1.0, 1.0), description="Diffuse colour; I_d = color × intensity.")
    intensity: NonNegative = Field(1.0, description="Scales the diffuse and specular intensities.")
    ambient: Color = Field(
        (0.0, 0.0, 0.0),
        description="Local ambient contribution A of this light: added to the global ambient, "
                    "not attenuated, not shadowed, not scaled by intensity.")
    specular: Optional[Color] = Field(
        None, description="Specular colour; I_s = specular × intensity. Null means the same as `color`.")
    cast_shadows: bool = Field(False, strict=True, description="Whether this light is occluded by shadow casters.")

    def diffuse_intensity(self) -> tuple[float, float, float]:
        return tuple(c * self.intensity for c in self.color)

    def specular_intensity(self) -> tuple[float, float, float]:
        s = self.color if self.specular is None else self.specular
        return tuple(c * self.intensity for c in s)


class _Attenuated(StrictModel):
    attenuation: Attenuation = Field(
        (1.0, 0.0, 0.0),
        description="[c, l, q]: f_att = 1 / (c + l·d + q·d²). [1, 0, 0] is no falloff, [0, 0, 1] inverse square.")

    @field_validator("attenuation")
    @classmethod
    def _not_all_zero(cls, v: Attenuation) -> Attenuation:
        if not any(v):
            raise ValueError("attenuation c, l, q must not all be zero")
        return v


class PointLight(LightBase, _Attenuated):
    type: Literal["point"]
    position: Vec3 = Field(description="Position of the light.")


class DirectionalLight(LightBase):
    type: Literal["directional"]
    direction: NonZeroVec3 = Field(description="The direction the light travels (towards the scene).")


class SpotLight(LightBase, _Attenuated):
    type: Literal["spot"]
    position: Vec3 = Field(description="Position of the light.")
    direction: NonZeroVec3 = Field(description="The axis of the cone: the direction the light travels.")
    cutoff: Finite = Field(30.0, gt=0, le=90, description="Half-angle of the cone in degrees, 0 < cutoff ≤ 90.")
    exponent: NonNegative = Field(0.0, description="ε in f_spot = cos^ε β.")
    penumbra: Finite = Field(
        0.0, ge=0, le=1,
        description="Softens the edge: f_spot × smoothstep(cos(cutoff), cos(cutoff·(1−p)), cos β).")


LIGHT_TYPES = ("point", "directional", "spot")


def _homogeneous_form(v: Any) -> Any:
    """`{"position": [x, y, z, w]}` without a type: w = 1 point, w = 0 directional."""
    known_tag(v, "type", LIGHT_TYPES, "light type")
    if isinstance(v, dict) and "type" not in v:
        pos = v.get("position")
        if isinstance(pos, (list, tuple)) and len(pos) == 4:
            w = pos[3]
            rest = {k: val for k, val in v.items() if k != "position"}
            if w == 1:
                return {**rest, "type": "point", "position": list(pos[:3])}
            if w == 0:
                # L = normalize(x, y, z) points towards the light: it travels along −(x, y, z).
                xyz = pos[:3]
                if all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in xyz):
                    return {**rest, "type": "directional", "direction": [-c for c in xyz]}
                return {**rest, "type": "directional", "direction": xyz}
            raise field_error("position", pos, "a homogeneous light position x, y, z, w needs w = 1 (point) or w = 0 "
                              "(directional)")
        raise ValueError("a light needs a type (point, directional, spot) or a homogeneous position x, y, z, w")
    return v


Light = Annotated[
    Union[PointLight, DirectionalLight, SpotLight],
    Field(discriminator="type"),
    BeforeValidator(_homogeneous_form),
]


def default_lights() -> list:
    """One white directional key light from the upper left, in front."""
    return [DirectionalLight(type="directional", direction=(1.0, -1.0, -1.0))]
