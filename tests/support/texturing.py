"""Helpers for texture and bump tests: images as data URIs, a head-on plane, and
the specification's procedural functions and addressing in float64 numpy.

Independent of the renderer: only the definitions of the specification are shared.
"""
from __future__ import annotations

import base64
import io

import numpy as np
from PIL import Image


def png_uri(rgb: np.ndarray) -> str:
    """A PNG data URI of uint8 pixels (rows, cols, 3|4), row 0 the TOP row (as Pillow)."""
    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgb)).save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def head_on_plane(width: int, height: int, texture=None, bump=None, lights=(), material=None, **scene):
    """An orthographic view filled exactly by a plane facing +z: pixel centre (col, row)
    sees uv = ((col + 0.5)/width, 1 − (row + 0.5)/height)."""
    ph = 2.0
    pw = ph * width / height
    obj = {"shape": "plane", "size": [pw, ph], "transform": {"rotate": [90, 0, 0]},
           "material": material or {"ambient": 1.0}}
    if texture is not None:
        obj["texture"] = texture
    if bump is not None:
        obj["bump"] = bump
    return {"width": width, "height": height, "ambient": 1.0, "lights": list(lights),
            "camera": {"projection": "orthographic", "height": ph, "position": [0, 0, 5]},
            "objects": [obj], **scene}


def pixel_uv(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) of each pixel centre of `head_on_plane`, each of shape (height, width)."""
    cols = (np.arange(width) + 0.5) / width
    rows = 1.0 - (np.arange(height) + 0.5) / height
    return np.meshgrid(cols, rows)


def lookup(u, v, repeat=(1.0, 1.0), offset=(0.0, 0.0)):
    return offset[0] + repeat[0] * u, offset[1] + repeat[1] * v


def texel_index(s: np.ndarray, n: int, wrap: str) -> np.ndarray:
    """The texel the specification's addressing names along one axis of n texels."""
    if wrap == "repeat":
        s = s - np.floor(s)
    elif wrap == "mirror":
        s = 1.0 - np.abs(np.mod(s, 2.0) - 1.0)
    return np.clip(np.floor(s * n), 0, n - 1).astype(int)


def near_integer(x: np.ndarray, eps: float = 1e-3) -> np.ndarray:
    f = x - np.floor(x)
    return (f < eps) | (f > 1 - eps)


def checker(s, t, scale, c0, c1):
    even = (np.floor(s * scale) + np.floor(t * scale)) % 2 == 0
    return np.where(even[..., None], np.asarray(c0, float), np.asarray(c1, float))


def stripes(s, t, scale, c0, c1):
    even = np.floor(s * scale) % 2 == 0
    return np.where(even[..., None], np.asarray(c0, float), np.asarray(c1, float))


def fake_sphere(s, t):
    r = np.hypot(s - 0.5, t - 0.5)
    g = np.where(r < 0.3, 1.0 - r / 0.3, 0.2)
    return np.repeat(g[..., None], 3, axis=-1)


M32 = 0xFFFFFFFF


def noise_hash(i: np.ndarray, j: np.ndarray, seed: int) -> np.ndarray:
    """The specification's lattice hash on uint32 with wrapping arithmetic (i, j int64 arrays)."""
    m = np.uint64(M32)
    i = (np.asarray(i, dtype=np.int64) & M32).astype(np.uint64)
    j = (np.asarray(j, dtype=np.int64) & M32).astype(np.uint64)
    h = ((i * np.uint64(0x8DA6B343)) & m) ^ ((j * np.uint64(0xD8163841)) & m) ^ np.uint64((seed * 0xCB1AB31F) & M32)
    h ^= h >> np.uint64(16)
    h = (h * np.uint64(0x7FEB352D)) & m
    h ^= h >> np.uint64(15)
    h = (h * np.uint64(0x846CA68B)) & m
    h ^= h >> np.uint64(16)
    return (h >> np.uint64(8)).astype(np.float64)


def noise_value(s, t, scale, seed):
    x, y = s * scale, t * scale
    i, j = np.floor(x), np.floor(y)
    fx, fy = x - i, y - j
    i, j = i.astype(np.int64), j.astype(np.int64)

    def n(a, b):
        return noise_hash(a, b, seed) / 16777216.0

    def w(q):
        return q * q * (3 - 2 * q)

    wx, wy = w(fx), w(fy)
    bottom = n(i, j) * (1 - wx) + n(i + 1, j) * wx
    top = n(i, j + 1) * (1 - wx) + n(i + 1, j + 1) * wx
    return bottom * (1 - wy) + top * wy


def noise(s, t, scale, c0, c1, seed):
    v = noise_value(s, t, scale, seed)[..., None]
    c0, c1 = np.asarray(c0, float), np.asarray(c1, float)
    return c1 + v * (c0 - c1)


def to_byte(x) -> np.ndarray:
    return np.round(np.clip(np.asarray(x, dtype=np.float64), 0, 1) * 255.0).astype(int)


def srgb_encode(c):
    c = np.clip(np.asarray(c, dtype=np.float64), 0, 1)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def srgb_decode(c):
    c = np.clip(np.asarray(c, dtype=np.float64), 0, 1)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
