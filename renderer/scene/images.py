"""Texture images: the header read and checked before any pixel is decoded, then one decode per image.

Only PNG, JPEG and WebP are opened. `read_image` decodes the base64 payload
and reads the header with Pillow (`Image.open` reads no pixel data), so the
format, the sides and the pixel count are checked, and the decoded size is
known, before anything is decoded. `EncodedImage.decode` decodes the pixels
once, however many textures of a scene hold the same image.

Messages are our own: Pillow's exception texts name its internals (and
sometimes the address of a buffer), so each failure is told by what failed:
the format, the header or the pixel data.
"""
from __future__ import annotations

import hashlib
import io
from typing import Optional

import numpy as np

from ..limits import get_limits
from .payloads import decode_base64_payload

MIME_TYPES = ("image/png", "image/jpeg", "image/jpg", "image/webp")
_FORMATS = ("PNG", "JPEG", "WEBP")
# Every image is decoded to RGBA8, whatever its mode in the file (a 1-bit PNG becomes 32 bits a texel).
BYTES_PER_TEXEL = 4
_NOT_DECODED = "texture image could not be decoded as PNG, JPEG or WebP"


class EncodedImage:
    """An image's bytes and its checked header (`width`, `height`); `decode` gives the texels, once."""

    __slots__ = ("raw", "width", "height", "_decoded")

    def __init__(self, raw: bytes, width: int, height: int):
        self.raw: Optional[bytes] = raw
        self.width, self.height = width, height
        self._decoded: Optional[tuple[np.ndarray, str]] = None

    @property
    def decoded_bytes(self) -> int:
        """The bytes its texels take decoded (RGBA8), known from the header."""
        return self.width * self.height * BYTES_PER_TEXEL

    def decode(self) -> tuple[np.ndarray, str]:
        """(texels, digest): uint8 (rows, columns, 4), row 0 the bottom row of the image (texel r counts
        from the bottom, as in the specification), read-only; the digest is their content hash."""
        if self._decoded is None:
            pixels = _decode_pixels(self.raw)
            digest = hashlib.blake2b(pixels, digest_size=16, key=repr(pixels.shape).encode()).hexdigest()
            self._decoded, self.raw = (pixels, digest), None
        return self._decoded


def _open(raw: bytes):
    """The image's header, parsed by the Pillow plugin of its format (PNG, JPEG or WebP); no pixel is decoded.

    Each plugin is called as `Image.open` does, less Pillow's own decompression-bomb check, so that the
    sides are known for the limit check and its message. Raises LookupError for none of the formats.
    """
    from PIL import Image

    Image.init()
    for fmt in _FORMATS:
        factory, accept = Image.OPEN[fmt]
        if accept is None or accept(raw[:16]):
            return factory(io.BytesIO(raw), None)
    raise LookupError


def read_image(data: str) -> EncodedImage:
    """Decode the base64 payload and check the image's header; no pixel is decoded."""
    limits = get_limits()
    raw, mime = decode_base64_payload(data, "texture image", limits.max_texture_bytes)
    if mime is not None and mime not in MIME_TYPES:
        raise ValueError(f"texture image type {mime!r} is not supported: use PNG, JPEG or WebP")
    try:
        with _open(raw) as img:
            w, h = img.size
    except LookupError:
        raise ValueError(f"{_NOT_DECODED}: its bytes are none of these formats") from None
    except Exception:  # Pillow raises many types for a damaged header; each is a bad upload.
        raise ValueError(f"{_NOT_DECODED}: its header is damaged") from None
    if w < 1 or h < 1:
        raise ValueError("texture image has no pixels")
    if w > limits.max_texture_side or h > limits.max_texture_side or w * h > limits.max_texture_pixels:
        raise ValueError(f"texture image is too large: {w}×{h} pixels, over the limit of {limits.max_texture_pixels} "
                         f"pixels ({limits.max_texture_side} per side)")
    return EncodedImage(raw, w, h)


def _decode_pixels(raw: bytes) -> np.ndarray:
    from PIL import Image

    try:
        with _open(raw) as img:
            # Flipped in the file's own mode (a 1-bit image is an eighth of its RGBA size at most),
            # then converted: the RGBA copy is the only large one, and numpy wraps its bytes.
            flipped = img.transpose(Image.Transpose.FLIP_TOP_BOTTOM)
        rgba = flipped if flipped.mode == "RGBA" else flipped.convert("RGBA")
        del flipped
        return np.asarray(rgba)
    except Exception:  # Pillow raises many types for damaged pixel data; each is a bad upload.
        raise ValueError(f"{_NOT_DECODED}: its pixel data is truncated or damaged") from None
