"""A mesh's arrays: checked against each other and the limits, normals made by a rule, digested.

One place for what inline arrays and a model file's parts both pass
(renderer/scene/objects.py, renderer/scene/file_objects.py), and for the
matrix of a mesh's `unit` and `up_axis`.
"""
from __future__ import annotations

import hashlib
from typing import Optional

import numpy as np

from ..limits import get_limits


def digest_of(items) -> str:
    h = hashlib.blake2b(digest_size=16)
    for a in items:
        h.update(b"-" if a is None else (a.encode() if isinstance(a, str) else repr(a.shape).encode() + a.tobytes()))
    return h.hexdigest()


def with_normals(v, f, n, uv, colors, angle):
    """The arrays with normals made by `angle` where n is None ("smooth": left to the renderer's average)."""
    if n is not None or angle == "smooth" or len(f) == 0 or f.min() < 0 or f.max() >= len(v):
        return v, f, n, uv, colors
    from ..geometry.creases import creased
    return creased(v, f, angle, uv, colors)


def checked_arrays(v: np.ndarray, f: np.ndarray, n: Optional[np.ndarray], uv: Optional[np.ndarray],
                    colors: Optional[np.ndarray] = None):
    """The mesh's arrays, checked against each other and the limits, and their content digest."""
    nv = len(v)
    if len(f) == 0:
        raise ValueError("a mesh needs at least one face")
    if f.min() < 0 or f.max() >= nv:
        bad = int(np.argmax((f < 0).any(axis=1) | (f >= nv).any(axis=1)))
        raise ValueError(f"faces[{bad}] indexes a vertex outside 0..{nv - 1}")
    for name, a in (("normals", n), ("uvs", uv), ("colors", colors)):
        if a is not None and len(a) != nv:
            raise ValueError(f"{name} has {len(a)} rows but there are {nv} vertices")
    if colors is not None and (colors.min() < 0 or colors.max() > 1):
        raise ValueError("colors must lie in [0, 1]")
    limit = get_limits().max_triangles_per_mesh
    if len(f) > limit:
        raise ValueError(f"mesh has {len(f)} triangles, over the limit of {limit}")
    arrays = (np.ascontiguousarray(v, dtype=np.float64), np.ascontiguousarray(f, dtype=np.int64),
              None if n is None else np.ascontiguousarray(n, dtype=np.float64),
              None if uv is None else np.ascontiguousarray(uv, dtype=np.float64),
              None if colors is None else np.ascontiguousarray(colors, dtype=np.float64))
    return arrays, digest_of(arrays)


UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "km": 1000.0, "in": 0.0254, "ft": 0.3048}


def model_matrix(mesh) -> np.ndarray:
    """(4, 4): the mesh's unit and up axis, which apply before its transform."""
    m = np.eye(4) * UNITS[mesh.unit or "m"]
    m[3, 3] = 1.0
    if mesh.up_axis == "z":          # (x, y, z) → (x, z, −y): +z becomes +y, right-handed
        m = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, -1.0, 0, 0], [0, 0, 0, 1.0]]) @ m
    return m
