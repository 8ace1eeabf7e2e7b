"""Textures and bump maps: bitmap images (data URIs) and procedural functions.

Images are checked here, during validation, so that every bad upload is a
422 naming the field: only PNG, JPEG and WebP are opened, and the format,
sides and pixel count are read from the header before any pixel is decoded
(renderer/scene/images.py). Inside a scene the pixels are decoded once the
scene's budget of decoded texture bytes is known to hold
(renderer/scene/budget.py); a texture source validated on its own decodes
its image at once.
"""
from __future__ import annotations

from typing import Literal, Optional

import numpy as np
from pydantic import Field, PrivateAttr, model_validator

from . import budget
from .alternatives import Alternative, OneOfSchema
from .base import StrictModel, errors_of
from .images import EncodedImage, read_image
from .types import Color, Finite, Positive, UnitInterval, Vec2


class Procedural(StrictModel):
    kind: Literal["checker", "stripes", "fake_sphere", "noise"] = Field(
        description="checker: colors[0] where ⌊s·scale⌋+⌊t·scale⌋ is even; stripes: colors[0] where "
                    "⌊s·scale⌋ is even; fake_sphere: the lecture's grey disc; noise: seeded value noise "
                    "blending colors[1] (0) to colors[0] (1).")
    scale: Positive = Field(8.0, description="Cells per unit of (s, t) for checker, stripes and noise.")
    colors: tuple[Color, Color] = Field(
        ((1.0, 1.0, 1.0), (0.1, 0.1, 0.1)), description="The two colours of checker, stripes and noise.")
    seed: int = Field(0, strict=True, ge=0, le=2**31 - 1, description="Seed of `noise`.")


def _image_or_procedural(image: tuple[str, str], procedural: tuple[str, str]) -> tuple[Alternative, ...]:
    """The schema's two branches of a texture source, each (name, description): `image` or `procedural`."""
    return (Alternative(*image, required=("image",), leaves_out=("procedural",)),
            Alternative(*procedural, required=("procedural",), leaves_out=("image",)))


class TextureSource(OneOfSchema):
    """Where texture values come from and how (s, t) addresses them."""

    # The schema is the oneOf of the two (renderer/scene/alternatives.py says why); `_decode` validates.
    schema_alternatives = _image_or_procedural(
        ("ImageSource", "Values read from a PNG, JPEG or WebP image (a bump's height: its luminance)."),
        ("ProceduralSource", "Values of a procedural function of (s, t)."))

    image: Optional[str] = Field(None, description="A PNG, JPEG or WebP image as a data URI or base64.")
    procedural: Optional[Procedural] = Field(None, description="A procedural texture instead of an image.")
    repeat: Vec2 = Field((1.0, 1.0), description="(s, t) = offset + repeat ⊙ uv.")
    offset: Vec2 = Field((0.0, 0.0), description="(s, t) = offset + repeat ⊙ uv.")
    wrap: Literal["repeat", "clamp", "mirror"] = Field(
        "repeat", description="Image addressing outside [0, 1): repeat, clamp (s = 1 reads the last texel), mirror.")
    filter: Literal["nearest", "linear", "mipmap"] = Field(
        "linear", description="Image filter: nearest, linear, or mipmap (trilinear).")

    _pixels: Optional[np.ndarray] = PrivateAttr(None)
    _min_alpha: Optional[int] = PrivateAttr(None)
    _digest: Optional[str] = PrivateAttr(None)
    _pending: Optional[EncodedImage] = PrivateAttr(None)

    @model_validator(mode="after")
    def _decode(self):
        # Run on an instance passed for a field too (an animation's frames reuse the body's textures): one
        # decoded already keeps its texels, not read or decoded again.
        if self._digest is not None:
            return self
        if (self.image is None) == (self.procedural is None):
            raise ValueError("give exactly one of `image` and `procedural`")
        if self.image is not None:
            scene = budget.current()
            with errors_of("image", self.image):
                if scene is None:
                    self.take_pixels(*read_image(self.image).decode())
                else:  # the scene decodes it once its budget is known to hold
                    self._pending = scene.image(self.image)
        return self

    @property
    def pending_image(self) -> Optional[EncodedImage]:
        """The image whose header was read and whose texels the scene has yet to decode, or None."""
        return self._pending

    def take_pixels(self, pixels: np.ndarray, digest: str) -> None:
        """Hold the decoded texels (shared with every source of the same image) and their digest."""
        self._pixels, self._digest, self._pending, self._min_alpha = pixels, digest, None, None

    @property
    def pixels(self) -> Optional[np.ndarray]:
        """RGBA8 texels, shape (rows, columns, 4), row 0 at the bottom; None for procedural."""
        return self._pixels

    @property
    def min_alpha(self) -> int:
        """The image's smallest stored alpha (0 … 255), read once; 255 for procedural sources (opaque)."""
        if self._pixels is None:
            return 255
        if self._min_alpha is None:
            self._min_alpha = int(self._pixels[..., 3].min())
        return self._min_alpha

    @property
    def digest(self) -> Optional[str]:
        """Content hash of the decoded image (the texture-cache key); None for procedural."""
        return self._digest


class Texture(TextureSource):
    """A texture: a source of colours and how they combine with the lighting."""

    schema_alternatives = (
        Alternative("ImageTexture", "A texture read from a PNG, JPEG or WebP image.", required=("image",),
                    leaves_out=("procedural",)),
        Alternative("ProceduralTexture", "A texture computed by a procedural function of (s, t).",
                    required=("procedural",), leaves_out=("image", "alpha_cutoff")))
    mode: Literal["modulate", "replace"] = Field(
        "modulate",
        description="replace: I = T, no lighting (a glowing object). modulate: "
                    "I = T ⊙ (emission + ambient + diffuse) + specular.")
    alpha_cutoff: Optional[UnitInterval] = Field(
        None,
        description="A cut-out: where the image's alpha (stored value / 255, read at full resolution with the "
                    "texture's filter) is below this, the surface is absent: not drawn and casting no shadow "
                    "(glTF's alphaMode MASK).")

    @model_validator(mode="after")
    def _cutout(self):
        if self.alpha_cutoff is not None and self.image is None:
            raise ValueError("`alpha_cutoff` applies to an image texture (a procedural texture is opaque)")
        return self

    @property
    def cuts(self) -> bool:
        """Whether the cut-out removes anything: some texel's alpha is below the cutoff (filtering only
        blends texels, so no lookup falls below the smallest)."""
        if self.alpha_cutoff is None or self.pixels is None:
            return False
        return self.min_alpha < self.alpha_cutoff * 255.0


class Bump(OneOfSchema):
    """Perturbation of the shading normal: Blinn's, by a height field, or a tangent-space normal map."""

    # A height field is Blinn's bump mapping (the lecture's); a normal map, what glTF's normalTexture and an
    # MTL `norm` hold, gives the perturbed normal itself in the frame (P_s, P_t, m) (docs/textures.md).
    schema_alternatives = (
        Alternative("HeightBump", "Blinn's perturbation by a height field h(s, t).", required=("height",),
                    leaves_out=("normal",)),
        Alternative("NormalMapBump", "A tangent-space normal map: the perturbed normal read from an image.",
                    required=("normal",), leaves_out=("height",),
                    types=(("normal", TextureSource._schema_models[0]),)))   # ImageSource alone

    height: Optional[TextureSource] = Field(
        None, description="The height field h(s, t): an image (luminance) or procedural.")
    normal: Optional[TextureSource] = Field(
        None, description="A tangent-space normal map (an image; its stored values, never sRGB-decoded): "
                          "n = 2·rgb − 1 in the frame (P_s, P_t, m), as glTF's normalTexture.")
    strength: Finite = Field(
        1.0, description="Height: h = strength · height(s, t). Normal map: n's s and t components are "
                         "multiplied by it (glTF's normalTexture.scale).")

    @model_validator(mode="after")
    def _one_source(self):
        if (self.height is None) == (self.normal is None):
            raise ValueError("give exactly one of `height` and `normal`")
        if self.normal is not None and self.normal.image is None:
            raise ValueError("`normal` is an image: a normal map is read from stored texels, not computed")
        return self

    @property
    def source(self) -> TextureSource:
        """The texture source that is read: the height field or the normal map."""
        return self.height if self.height is not None else self.normal

    @property
    def field(self) -> str:
        """The field that holds the source, as the client writes it: "height" or "normal"."""
        return "height" if self.height is not None else "normal"


def texture_state(obj) -> tuple:
    """What an object's programs bind of its maps (colour texture, bump, emission map): objects whose states
    are equal bind them once and may share a draw (renderer/frame_plan.py); admission prices each distinct
    state (renderer/cost.py)."""
    return (binding_state(obj.texture), binding_state(obj.bump), binding_state(obj.emission_map))


def binding_state(src) -> Optional[str]:
    """What binding a texture or bump source (or None) depends on: its fields, an image by its digest.

    Objects whose states are equal bind their textures once and may share a draw
    (renderer/frame_plan.py); admission prices each distinct state (renderer/cost.py)."""
    if src is None:
        return None
    if isinstance(src, Bump):                      # its strength, kind and source
        return repr((src.strength, src.field, binding_state(src.source)))
    return repr((src.model_dump(exclude={"image"}), src.digest or src.image))
