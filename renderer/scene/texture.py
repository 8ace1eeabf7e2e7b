"""Textures and bump maps: bitmap images (data URIs) and procedural functions.

Images are decoded here, during validation, so that every bad upload is a
422 naming the field: only PNG, JPEG and WebP are opened, and the pixel
count is checked from the header before any pixel is decoded.
"""
from __future__ import annotations

import base64
import binascii
import hashlib
import io
import re
import warnings
from typing import Literal, Optional

import numpy as np
from pydantic import Field, PrivateAttr, model_validator

from ..limits import get_limits
from .alternatives import Alternative, OneOfSchema
from .base import StrictModel
from .types import Color, Finite, Positive, Vec2

_DATA_URI = re.compile(r"^data:(?P<mime>[\w.+-]+/[\w.+-]+)?(?P<params>(;[\w-]+=[^;,]*)*)(?P<b64>;base64)?,", re.I)
_IMAGE_FORMATS = ("PNG", "JPEG", "WEBP")


class _Refused(ValueError):
    """One of our own checks refused the image (Pillow's ValueErrors are decoding failures)."""


def decode_base64_payload(data: str, what: str, max_bytes: int) -> tuple[bytes, Optional[str]]:
    """Decode a data URI or plain base64 string; returns (bytes, mime type or None)."""
    mime = None
    m = _DATA_URI.match(data)
    if m:
        mime = (m.group("mime") or "").lower() or None
        if not m.group("b64"):
            raise ValueError(f"{what} data URI must be base64-encoded (';base64,')")
        data = data[m.end():]
    # base64 grows 4/3: refuse before decoding what cannot fit the limit.
    if len(data) * 3 // 4 > max_bytes + 3:
        raise ValueError(f"{what} is larger than the limit of {max_bytes} bytes")
    try:
        raw = base64.b64decode("".join(data.split()), validate=True)
    except (binascii.Error, ValueError) as exc:
        raise ValueError(f"{what} is not valid base64: {exc}") from None
    if not raw:
        raise ValueError(f"{what} is empty")
    if len(raw) > max_bytes:
        raise ValueError(f"{what} is larger than the limit of {max_bytes} bytes")
    return raw, mime


def decode_image(data: str) -> np.ndarray:
    """Decode a PNG/JPEG/WebP data URI or base64 string to RGBA8.

    Returns a uint8 array of shape (rows, columns, 4), row 0 the bottom row of
    the image (texel r counts from the bottom, as in the specification).
    """
    from PIL import Image

    limits = get_limits()
    raw, mime = decode_base64_payload(data, "texture image", limits.max_texture_bytes)
    if mime is not None and mime not in ("image/png", "image/jpeg", "image/jpg", "image/webp"):
        raise ValueError(f"texture image type {mime!r} is not supported: use PNG, JPEG or WebP")
    try:
        with warnings.catch_warnings():
            # Our own pixel cap below is the bomb check; Pillow's warning would only be noise.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            img = Image.open(io.BytesIO(raw), formats=list(_IMAGE_FORMATS))
            w, h = img.size
            if w < 1 or h < 1:
                raise _Refused("texture image has no pixels")
            if w > limits.max_texture_side or h > limits.max_texture_side or w * h > limits.max_texture_pixels:
                raise _Refused(
                    f"texture image is {w}×{h} pixels, over the limit of {limits.max_texture_pixels} pixels "
                    f"({limits.max_texture_side} per side)")
            img = img.convert("RGBA")
            arr = np.asarray(img, dtype=np.uint8)
    except _Refused:
        raise
    except Image.DecompressionBombError as exc:
        raise ValueError(f"texture image is too large: {exc}") from None
    except Exception as exc:  # Pillow raises many types for corrupt data; each is a bad upload.
        raise ValueError(f"texture image could not be decoded as PNG, JPEG or WebP: {exc}") from None
    return np.ascontiguousarray(arr[::-1])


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
    _digest: Optional[str] = PrivateAttr(None)

    @model_validator(mode="after")
    def _decode(self):
        if (self.image is None) == (self.procedural is None):
            raise ValueError("give exactly one of `image` and `procedural`")
        if self.image is not None:
            self._pixels = decode_image(self.image)
            self._digest = hashlib.blake2b(self._pixels.tobytes(), digest_size=16,
                                           key=repr(self._pixels.shape).encode()).hexdigest()
        return self

    @property
    def pixels(self) -> Optional[np.ndarray]:
        """RGBA8 texels, shape (rows, columns, 4), row 0 at the bottom; None for procedural."""
        return self._pixels

    @property
    def digest(self) -> Optional[str]:
        """Content hash of the decoded image (the texture-cache key); None for procedural."""
        return self._digest


class Texture(TextureSource):
    """A texture: a source of colours and how they combine with the lighting."""

    schema_alternatives = _image_or_procedural(
        ("ImageTexture", "A texture read from a PNG, JPEG or WebP image."),
        ("ProceduralTexture", "A texture computed by a procedural function of (s, t)."))
    mode: Literal["modulate", "replace"] = Field(
        "modulate",
        description="replace: I = T, no lighting (a glowing object). modulate: "
                    "I = T ⊙ (emission + ambient + diffuse) + specular.")


class Bump(StrictModel):
    height: TextureSource = Field(description="The height field h(s, t): an image (luminance) or procedural.")
    strength: Finite = Field(1.0, description="h = strength · height(s, t).")
