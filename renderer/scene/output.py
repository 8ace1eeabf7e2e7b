"""How the rendered image is encoded and which term of the equation it shows."""
from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from .base import StrictModel

Layer = Literal["combined", "ambient", "diffuse", "specular", "shadow", "normal", "depth", "uv"]


class Output(StrictModel):
    format: Literal["png", "jpeg", "webp"] = Field("png", description="Image format of the response.")
    quality: int = Field(90, strict=True, ge=1, le=100, description="JPEG and WebP quality.")
    samples: Literal[1, 2, 4, 8] = Field(
        1, description="Multisampling. Where the device has fewer, the most it has is used "
                       "(reported in X-Render-Features).")
    encoding: Literal["linear", "srgb"] = Field(
        "linear", description="linear: values as computed; srgb: colour textures decoded from sRGB "
                              "before lighting and the result encoded with the IEC 61966-2-1 curve.")
    alpha: bool = Field(False, strict=True, description="Transparent background (png and webp only).")
    layer: Layer = Field(
        "combined",
        description="combined, or one term alone: ambient (emission + ambient), diffuse, specular, "
                    "shadow (mean visibility of casting lights), normal ((N+1)/2, world space), "
                    "depth (linear eye depth: near → white, far → black), uv (fract(s), fract(t)).")
    compression: Literal["fast", "small"] = Field(
        "fast", description="PNG and WebP effort: fast (PNG: Sub-filtered rows deflated by ISA-L at level 1, "
                            "Pillow's zlib level 1 where ISA-L is not installed; WebP method 0) or small "
                            "(zlib level 9 / WebP method 6). Pixels are identical; only size and time differ.")

    @model_validator(mode="after")
    def _alpha_format(self):
        if self.alpha and self.format == "jpeg":
            raise ValueError("output.alpha needs png or webp: JPEG has no alpha channel")
        return self
