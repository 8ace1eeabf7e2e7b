"""Image encoding (PNG, JPEG, WebP) and the sRGB curve.

`compression: fast` PNGs are written here: rows with PNG filter type 1
(Sub: each byte minus the one a pixel to its left), compressed by ISA-L's
deflate at level 1 (the `isal` package). On the bench frame that is about
15× faster than Pillow at zlib level 1 and a little smaller (see
`bench/floor/encoders.py`); where `isal` is not installed, Pillow at zlib
level 1 writes them instead. `small` PNGs and every JPEG and WebP go
through Pillow. Pixels are the same whichever writer runs. Frames of a
million pixels or more are deflated in one stripe of rows per core at once
(independent deflate streams joined, their Adler-32 checksums combined).
"""
from __future__ import annotations

import concurrent.futures
import io
import os
import struct
import threading
import zlib
from typing import Optional

import numpy as np

try:
    from isal import isal_zlib as _fast_zlib
except ImportError:  # the fallback is documented above: Pillow writes fast PNGs
    _fast_zlib = None

from .scene import Output

MIME = {"png": "image/png", "jpeg": "image/jpeg", "webp": "image/webp"}
_PNG_LEVEL = {"fast": 1, "small": 9}
_WEBP_METHOD = {"fast": 0, "small": 6}


# The IEC 61966-2-1 (sRGB) curve: linear below the limit, a power law with offset above. The
# shaders' srgb_encode reads these same numbers (`gpu.shader_source.SPEC_DEFINES`).
SRGB_LINEAR_LIMIT = 0.0031308      # linear value where the curve turns
SRGB_ENCODED_LIMIT = 0.04045       # its encoded value
SRGB_SLOPE = 12.92
SRGB_GAMMA = 2.4
SRGB_SCALE = 1.055
SRGB_OFFSET = 0.055


def srgb_encode(c: np.ndarray) -> np.ndarray:
    """The exact IEC 61966-2-1 encoding of linear values in [0, 1] (any shape)."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= SRGB_LINEAR_LIMIT, SRGB_SLOPE * c,
                    SRGB_SCALE * np.power(c, 1.0 / SRGB_GAMMA) - SRGB_OFFSET)


def srgb_decode(c: np.ndarray) -> np.ndarray:
    """The inverse of :func:`srgb_encode`, for values in [0, 1]."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= SRGB_ENCODED_LIMIT, c / SRGB_SLOPE, np.power((c + SRGB_OFFSET) / SRGB_SCALE, SRGB_GAMMA))


def fast_png_writer() -> str:
    """Which writer `compression: fast` PNGs use here: "isal" or "pillow"."""
    return "isal" if _fast_zlib is not None else "pillow"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(data, zlib.crc32(kind)))


# Frames from this many pixels up are deflated in horizontal stripes on every core (see
# `_deflate_parallel`); smaller ones in one call, where a thread hop costs more than it saves.
PARALLEL_MIN_PIXELS = 1 << 20
STRIPES = os.cpu_count() or 1        # one stripe per core
_pool: Optional[concurrent.futures.ThreadPoolExecutor] = None
_pool_lock = threading.Lock()


def _stripe_pool() -> concurrent.futures.ThreadPoolExecutor:
    global _pool
    with _pool_lock:
        if _pool is None:
            _pool = concurrent.futures.ThreadPoolExecutor(STRIPES, thread_name_prefix="shaded-deflate")
        return _pool


def _sub_filtered(flat: np.ndarray, c: int) -> np.ndarray:
    """PNG rows (h, 1 + w·c) with filter type Sub from pixel rows `flat` (h, w·c) of `c` channels."""
    rows = np.empty((flat.shape[0], 1 + flat.shape[1]), dtype=np.uint8)
    rows[:, 0] = 1
    rows[:, 1:1 + c] = flat[:, :c]
    np.subtract(flat[:, c:], flat[:, :-c], out=rows[:, 1 + c:])   # wraps modulo 256, as PNG wants
    return rows


def _adler32_combine(a: int, b: int, len_b: int) -> int:
    """Adler-32 of X + Y from adler32(X) = a, adler32(Y) = b and len(Y) (zlib's adler32_combine)."""
    base = 65521
    rem = len_b % base
    s1 = ((a & 0xFFFF) + (b & 0xFFFF) + base - 1) % base
    s2 = (rem * (a & 0xFFFF) + (a >> 16) + (b >> 16) + base - rem) % base
    return (s2 << 16) | s1


def _deflate_stripe(flat: np.ndarray, c: int, last: bool) -> tuple[bytes, int, int]:
    """(raw deflate data, adler32, byte count) of one stripe's filtered rows.

    A stripe's stream is independent (no back-reference leaves it) and ends on
    a byte boundary without the final-block bit (a sync flush), except the
    last, so the streams concatenate into one valid deflate stream — what
    parallel gzip tools do. ISA-L releases the GIL while it compresses.
    """
    rows = _sub_filtered(flat, c)
    z = _fast_zlib.compressobj(1, _fast_zlib.DEFLATED, -15)
    data = z.compress(rows) + z.flush(_fast_zlib.Z_FINISH if last else _fast_zlib.Z_SYNC_FLUSH)
    return data, _fast_zlib.adler32(rows), rows.nbytes


def _deflate_parallel(flat: np.ndarray, c: int) -> list[bytes]:
    """The zlib stream of the Sub-filtered rows of `flat` (h, w·c), stripes deflated side by side, as its
    pieces in order (joined once, with the rest of the file, by `encode_png_fast`)."""
    pool = _stripe_pool()
    n = min(STRIPES, flat.shape[0])
    bounds = np.linspace(0, flat.shape[0], n + 1).astype(int)
    parts = list(pool.map(lambda i: _deflate_stripe(flat[bounds[i]:bounds[i + 1]], c, i == n - 1), range(n)))
    adler = 1
    for _, a, length in parts:
        adler = _adler32_combine(adler, a, length)
    # 0x78 0x01: deflate, 32 KiB window, the "fastest" level flag (0x7801 is a multiple of 31).
    return [b"\x78\x01", *(d for d, _, _ in parts), struct.pack(">I", adler)]


def encode_png_fast(pixels: np.ndarray) -> bytes:
    """PNG of uint8 pixels (h, w, 3 or 4), row 0 at the top; any strides (a flipped view needs no copy).

    The file is joined once from its pieces: each concatenation of a 4096² frame's 37 MB of deflate
    data is a copy into fresh memory, whose page faults cost more than the copy (about 80 ms each on
    the 2-core box), all with the GIL held.
    """
    if _fast_zlib is None:
        return _pillow(pixels, "PNG", compress_level=_PNG_LEVEL["fast"])
    h, w, c = pixels.shape
    flat = pixels.reshape(h, w * c)      # a view when each row is contiguous (a flipped readback is)
    if h * w >= PARALLEL_MIN_PIXELS and STRIPES > 1:
        idat = _deflate_parallel(flat, c)
    else:
        idat = [_fast_zlib.compress(_sub_filtered(flat, c), 1)]
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 6 if c == 4 else 2, 0, 0, 0)
    crc = zlib.crc32(b"IDAT")
    for piece in idat:
        crc = zlib.crc32(piece, crc)
    size = sum(len(piece) for piece in idat)
    return b"".join([b"\x89PNG\r\n\x1a\n", _chunk(b"IHDR", ihdr), struct.pack(">I", size), b"IDAT", *idat,
                     struct.pack(">I", crc), _chunk(b"IEND", b"")])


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
