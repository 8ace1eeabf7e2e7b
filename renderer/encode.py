"""Image encoding (PNG, JPEG, WebP through Pillow) and the sRGB curve."""
from __future__ import annotations

import io

import numpy as np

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


def encode_image(pixels: np.ndarray, output: Output) -> bytes:
    """Encode uint8 pixels of shape (h, w, 3) or (h, w, 4), row 0 at the top."""
    from PIL import Image

    mode = "RGBA" if pixels.shape[2] == 4 else "RGB"
    img = Image.frombuffer(mode, (pixels.shape[1], pixels.shape[0]), np.ascontiguousarray(pixels), "raw", mode, 0, 1)
    buf = io.BytesIO()
    if output.format == "png":
        img.save(buf, format="PNG", compress_level=_PNG_LEVEL[output.compression])
    elif output.format == "jpeg":
        img.save(buf, format="JPEG", quality=output.quality)
    else:
        img.save(buf, format="WEBP", quality=output.quality, method=_WEBP_METHOD[output.compression],
                 exact=True)
    return buf.getvalue()
