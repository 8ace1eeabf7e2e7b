"""Image encoding (PNG, JPEG, WebP) and the sRGB curve.

`compression: fast` PNGs are written here: rows with PNG filter type 1
(Sub: each byte minus the one a pixel to its left), compressed by ISA-L's
deflate at level 1 (the `isal` package). On the bench frame that is about
15× faster than Pillow at zlib level 1 and a little smaller (see
`bench/floor/encoders.py`); where `isal` is not installed, Pillow at zlib
level 1 writes them instead. `small` PNGs and every JPEG and WebP go
through Pillow. Pixels are the same whichever writer runs.
"""
from __future__ import annotations

import io
import struct
import zlib

import numpy as np

try:
    from isal import isal_zlib as _fast_zlib
except ImportError:  # the fallback is documented above: Pillow writes fast PNGs
    _fast_zlib = None

from .scene import Output

MIME = {"png": "image/png", "jpeg": "image/jpeg", "webp": "image/webp"}
_PNG_LEVEL = {"fast": 1, "small": 9}
_WEBP_METHOD = {"fast": 0, "small": 6}


def srgb_encode(c: np.ndarray) -> np.ndarray:
    """The exact IEC 61966-2-1 encoding of linear values in [0, 1] (any shape)."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


def srgb_decode(c: np.ndarray) -> np.ndarray:
    """The inverse of :func:`srgb_encode`, for values in [0, 1]."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, np.power((c + 0.055) / 1.055, 2.4))


def fast_png_writer() -> str:
    """Which writer `compression: fast` PNGs use here: "isal" or "pillow"."""
    return "isal" if _fast_zlib is not None else "pillow"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(data, zlib.crc32(kind)))


def encode_png_fast(pixels: np.ndarray) -> bytes:
    """PNG of uint8 pixels (h, w, 3 or 4), row 0 at the top; any strides (a flipped view needs no copy)."""
    if _fast_zlib is None:
        return _pillow(pixels, "PNG", compress_level=_PNG_LEVEL["fast"])
    h, w, c = pixels.shape
    flat = pixels.reshape(h, w * c)      # a view when each row is contiguous (a flipped readback is)
    rows = np.empty((h, 1 + w * c), dtype=np.uint8)
    rows[:, 0] = 1                                            # filter type Sub on every row
    rows[:, 1:1 + c] = flat[:, :c]
    np.subtract(flat[:, c:], flat[:, :-c], out=rows[:, 1 + c:])   # wraps modulo 256, as PNG wants
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 6 if c == 4 else 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", ihdr)
            + _chunk(b"IDAT", _fast_zlib.compress(rows, 1)) + _chunk(b"IEND", b""))


def _pillow(pixels: np.ndarray, fmt: str, **options) -> bytes:
    from PIL import Image

    mode = "RGBA" if pixels.shape[2] == 4 else "RGB"
    img = Image.frombuffer(mode, (pixels.shape[1], pixels.shape[0]), np.ascontiguousarray(pixels), "raw", mode, 0, 1)
    buf = io.BytesIO()
    img.save(buf, format=fmt, **options)
    return buf.getvalue()


def encode_image(pixels: np.ndarray, output: Output) -> bytes:
    """Encode uint8 pixels of shape (h, w, 3) or (h, w, 4), row 0 at the top."""
    if output.format == "png" and output.compression == "fast":
        return encode_png_fast(pixels)
    if output.format == "png":
        return _pillow(pixels, "PNG", compress_level=_PNG_LEVEL[output.compression])
    if output.format == "jpeg":
        return _pillow(pixels, "JPEG", quality=output.quality)
    return _pillow(pixels, "WEBP", quality=output.quality, method=_WEBP_METHOD[output.compression], exact=True)
