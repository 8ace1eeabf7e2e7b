"""The PNG writers: the fast one is lossless and gives the same pixels as Pillow's."""
from __future__ import annotations

import io
import zlib

import numpy as np
import pytest
from PIL import Image

from renderer import encode
from renderer.scene import Output


def _decode(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)))


@pytest.mark.parametrize("channels", [3, 4])
def test_fast_png_round_trips_every_byte(channels):
    rng = np.random.default_rng(7)
    px = rng.integers(0, 256, size=(37, 53, channels), dtype=np.uint8)
    px[:5] = 255                         # wrap-around of the Sub filter (0 − 255)
    px[5:9, :, 0] = 0
    back = _decode(encode.encode_png_fast(px))
    assert back.shape == px.shape and np.array_equal(back, px)


def test_fast_png_of_a_flipped_view_needs_no_copy_and_is_right():
    rng = np.random.default_rng(3)
    bottom_up = rng.integers(0, 256, size=(20, 30, 3), dtype=np.uint8)
    view = bottom_up[::-1]
    assert not view.flags.c_contiguous
    assert np.array_equal(_decode(encode.encode_png_fast(view)), bottom_up[::-1])


def test_fast_writer_is_isal_here():
    # isal is a runtime dependency; the Pillow fallback is only for platforms without its wheels.
    assert encode.fast_png_writer() == "isal"


def test_fast_and_small_give_the_same_pixels():
    rng = np.random.default_rng(5)
    px = rng.integers(0, 256, size=(16, 16, 3), dtype=np.uint8)
    fast = encode.encode_image(px, Output(compression="fast"))
    small = encode.encode_image(px, Output(compression="small"))
    assert np.array_equal(_decode(fast), _decode(small))


def test_pillow_fallback_writes_the_same_pixels(monkeypatch):
    rng = np.random.default_rng(9)
    px = rng.integers(0, 256, size=(12, 14, 4), dtype=np.uint8)
    monkeypatch.setattr(encode, "_fast_zlib", None)
    assert encode.fast_png_writer() == "pillow"
    assert np.array_equal(_decode(encode.encode_png_fast(px)), px)


def test_fast_png_of_rgb_of_rgba_view():
    rng = np.random.default_rng(4)
    rgba = rng.integers(0, 256, size=(9, 11, 4), dtype=np.uint8)
    view = rgba[::-1, :, :3]
    assert np.array_equal(_decode(encode.encode_png_fast(view)), np.ascontiguousarray(view))


@pytest.mark.parametrize("shape", [(1024, 1024, 3), (1031, 1017, 4), (1, 1 << 20, 3), (1 << 20, 1, 3)])
def test_parallel_stripes_make_one_valid_png(monkeypatch, shape):
    """Frames over PARALLEL_MIN_PIXELS deflate in stripes; the stream and its checksum are one zlib stream."""
    monkeypatch.setattr(encode, "STRIPES", 3)
    rng = np.random.default_rng(sum(shape))
    px = (rng.integers(0, 4, size=shape) * 60).astype(np.uint8)
    px[: shape[0] // 2] = 7                     # long runs and noise, so stripes differ in length
    png = encode.encode_png_fast(px[::-1])
    assert np.array_equal(_decode(png), px[::-1])
    idat = png[33 + 8: -12 - 4]                  # after IHDR and the IDAT length/type, before its CRC and IEND
    raw = zlib.decompress(idat)                  # checks the combined Adler-32
    assert len(raw) == shape[0] * (1 + shape[1] * shape[2])


def test_adler32_combine_matches_zlib():
    rng = np.random.default_rng(5)
    for n1, n2 in [(0, 5), (5, 0), (1, 1), (70000, 123457), (65521, 65521)]:
        a, b = rng.bytes(n1), rng.bytes(n2)
        assert encode._adler32_combine(zlib.adler32(a), zlib.adler32(b), n2) == zlib.adler32(a + b)
