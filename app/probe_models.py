"""The body and the answer of POST /render/probe (docs/probe.md).

`ProbeRequest` is validated where scenes are (app/validation.py), so a probe
body gets the same size bounds, worker processes and 422s as a /render
body, its errors' `loc` under `scene` or `pixels`. The answer models
document what `renderer.reference.probe.probe` returns, plus the GPU's value.
"""
from __future__ import annotations

from typing import Any, Literal, Optional

from pydantic import BaseModel, ConfigDict, Field, StrictInt, field_validator, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError, ValidationError

from renderer.reference.probe import EXPLAINED_LAYERS
from renderer.scene import Scene
from renderer.scene.base import StrictModel

MAX_PROBE_PIXELS = 64
# The GPU's value agrees with the reference's within this many 8-bit steps per channel on interior
# pixels: the bound tests/support/gpu_reference_suite.py holds every scene of the suite to (docs/accuracy.md).
GPU_TOLERANCE = 8


class ProbeRequest(StrictModel):
    """A scene and the pixels to explain."""

    # The layers it explains, in its schema for clients (the playground reads them from /openapi.json).
    model_config = ConfigDict(json_schema_extra={"x-explained-layers": list(EXPLAINED_LAYERS)})

    scene: Scene = Field(description="The scene, as POST /render takes it.")
    pixels: list[tuple[StrictInt, StrictInt]] = Field(
        min_length=1, max_length=MAX_PROBE_PIXELS,
        description=f"At most {MAX_PROBE_PIXELS} pixels [column, row]: column from the left, row from the top, "
                    "each evaluated at its centre and inside the image.")

    @field_validator("pixels", mode="before")
    @classmethod
    def _count_limit(cls, v: Any) -> Any:
        # Before the items validate: a long list costs one error, not one per item.
        if isinstance(v, (list, tuple)) and len(v) > MAX_PROBE_PIXELS:
            raise PydanticCustomError("too_long", f"{len(v)} pixels is over the limit of {MAX_PROBE_PIXELS}",
                                      {"max_length": MAX_PROBE_PIXELS, "actual_length": len(v)})
        return v

    @model_validator(mode="after")
    def _in_the_image(self) -> "ProbeRequest":
        w, h = self.scene.width, self.scene.height
        errors = [InitErrorDetails(
            type=PydanticCustomError("pixel_outside",
                                     f"pixel {i} [{x}, {y}] is outside the {w}×{h} image "
                                     f"(columns 0..{w - 1}, rows 0..{h - 1})", {"index": i}),
            loc=("pixels", i), input=[x, y]) for i, (x, y) in enumerate(self.pixels) if not (0 <= x < w and 0 <= y < h)]
        layer = self.scene.output.layer
        if layer not in EXPLAINED_LAYERS:
            errors.append(InitErrorDetails(
                type=PydanticCustomError("layer_not_explained",
                                         f"the probe explains the lighting equation: output.layer must be one of "
                                         f"{', '.join(EXPLAINED_LAYERS)}, not {layer!r}", {}),
                loc=("scene", "output", "layer"), input=layer))
        if errors:
            raise ValidationError.from_exception_data("ProbeRequest", errors)
        return self


Vec = list[float]


class ProbeHit(BaseModel):
    object: int = Field(description="Index of the object in `objects`.")
    shape: str
    triangle: Optional[int] = Field(description="The mesh triangle hit (null for analytic shapes).")
    point: Vec = Field(description="The world point the ray meets.")
    normal: Vec = Field(description="The normal used: interpolated, bumped and flipped to the side seen, "
                                     "per the shading mode (Gouraud: the corners' normals interpolated).")
    uv: Vec = Field(description="The surface's texture coordinates (before `repeat` and `offset`).")
    front: bool = Field(description="Whether the ray sees the front side (the normal was not flipped).")


class ProbeFactors(BaseModel):
    """A light's factors at one evaluation point; `n_dot_h` (blinn_phong) or `r_dot_v` (phong), unclamped."""

    L: Optional[Vec] = Field(description="Unit vector towards the light.")
    distance: Optional[float] = Field(description="Distance to the light (null for directional).")
    attenuation: Optional[float] = Field(description="f_att (1 for directional).")
    spot: Optional[float] = Field(description="f_spot (1 for point and directional lights).")
    n_dot_l: Optional[float]
    n_dot_h: Optional[float] = None
    r_dot_v: Optional[float] = None


class ProbeIntensity(BaseModel):
    ambient: Vec = Field(description="A_i")
    diffuse: Vec = Field(description="I_d = color × intensity")
    specular: Vec = Field(description="I_s = specular × intensity")


class ProbeLight(ProbeFactors):
    """One light's terms at the pixel; the factors are null under Gouraud (see `shading.points`)."""

    type: Literal["point", "directional", "spot"]
    visibility: float = Field(description="1 lit, 0 shadowed (the exact shadow ray).")
    intensity: ProbeIntensity
    ambient: Vec = Field(description="k_a ⊙ A_i (⊙ T under modulate).")
    diffuse: Vec = Field(description="vis · k_d ⊙ f_att f_spot I_d max(N·L, 0) (⊙ T under modulate).")
    specular: Vec = Field(description="vis · k_s ⊙ f_att f_spot I_s spec.")


class ProbeCornerLight(ProbeFactors):
    diffuse: Vec = Field(description="k_d ⊙ f_att f_spot I_d max(N·L, 0) at the corner, before visibility and texture.")
    specular: Vec = Field(description="k_s ⊙ f_att f_spot I_s spec at the corner, before visibility.")


class ProbePoint(BaseModel):
    point: Vec
    normal: Vec
    view: Vec
    weight: float = Field(description="Interpolation weight (1 for the flat centroid).")
    lights: Optional[list[ProbeCornerLight]] = Field(None, description="Per light, at a Gouraud corner.")


class ProbeShading(BaseModel):
    mode: Literal["exact", "flat", "gouraud", "phong"] = Field(
        description="`exact` for analytic shapes (the smooth surface in every mode).")
    evaluated_at: Literal["pixel", "centroid", "vertices"]
    points: Optional[list[ProbePoint]] = Field(
        description="Where the equation was evaluated when not at the pixel: the triangle's centroid, or its "
                    "three corners with their weights.")


class ProbeTexture(BaseModel):
    mode: Literal["modulate", "replace"]
    color: Vec = Field(description="T, the texture's colour at the hit.")
    st: Vec = Field(description="The lookup coordinates offset + repeat ⊙ uv.")


class ProbeMaterial(BaseModel):
    ambient: Vec = Field(description="k_a")
    diffuse: Vec = Field(description="k_d")
    specular: Vec = Field(description="k_s")
    shininess: float
    emission: Vec


class ProbeTerms(BaseModel):
    emission: Vec = Field(description="Emission (⊙ E under an emission map, ⊙ T under modulate).")
    emission_map: Optional[Vec] = Field(None, description="E, the emission map's value, where one scales the emission.")
    vertex_color: Optional[Vec] = Field(None, description="A mesh's vertex colour C at the hit, where it scales "
                                                          "k_a and k_d.")
    global_ambient: Vec = Field(description="k_a ⊙ I_a (⊙ T under modulate).")
    lights: list[ProbeLight]
    texture: Optional[ProbeTexture]
    material: ProbeMaterial


class ProbeBlendLayer(BaseModel):
    object: int = Field(description="The index in `objects` of a blended object drawn over the pixel.")
    alpha: float = Field(description="Its α at the pixel: value = α·its colour + (1 − α)·what was behind.")


class ProbePixel(BaseModel):
    pixel: list[int] = Field(description="[column, row] as asked.")
    hit: Optional[ProbeHit] = Field(description="Null on the background.")
    view: Optional[Vec] = Field(description="V at the hit.")
    shading: Optional[ProbeShading]
    terms: Optional[ProbeTerms]
    color: Vec = Field(description="The linear RGB sum of the terms, unclamped (T alone under replace); "
                                    "the background's colour on the background.")
    value: list[int] = Field(description="The reference's 8-bit value: clamped, encoded, rounded (alpha last "
                                         "under output.alpha).")
    gpu: list[int] = Field(description="The GPU image's value at the pixel.")
    blend: Optional[list[ProbeBlendLayer]] = Field(
        None, description="The blended objects composited at the pixel, farthest first; `hit` explains the last "
                          "(the nearest), and `value` is the composite.")


class ProbeResponse(BaseModel):
    lighting: Literal["phong", "blinn_phong"]
    layer: str
    encoding: str
    tolerance: int = Field(description="|value − gpu| ≤ tolerance per channel on interior pixels (away from "
                                       "silhouettes, part boundaries, shadow edges and texture jumps).")
    pixels: list[ProbePixel]
