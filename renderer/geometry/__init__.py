"""Object-space geometry of scene objects, keyed for caching.

`geometry_key(obj)` names the tessellation an object needs (shape and its
parameters, or a mesh's content hash), independent of transform and
material; `build_surface(obj)` computes it.  `flat_arrays` de-indexes a
surface for flat shading (each corner carries its triangle's centroid and
geometric normal).
"""
from __future__ import annotations

import numpy as np

from . import primitives
from .mesh_normals import face_normals, mesh_surface, unit_rows
from .primitives import Surface

__all__ = ["Surface", "geometry_key", "build_surface", "flat_arrays", "face_normals", "unit_rows", "shape_bounds"]


def geometry_key(obj) -> tuple:
    shape = obj.shape
    if shape == "sphere":
        return (shape, obj.radius, obj.segments, obj.rings)
    if shape == "box":
        return (shape, obj.size)
    if shape == "plane":
        return (shape, obj.size, obj.subdivisions)
    if shape in ("cylinder", "cone"):
        return (shape, obj.radius, obj.height, obj.segments)
    if shape == "torus":
        return (shape, obj.radius, obj.tube, obj.segments, obj.rings)
    if shape == "mesh":
        return (shape, obj.digest)
    raise ValueError(f"unknown shape {shape!r}")


def build_surface(obj) -> Surface:
    shape = obj.shape
    if shape == "sphere":
        return primitives.sphere(obj.radius, obj.segments, obj.rings)
    if shape == "box":
        return primitives.box(obj.size)
    if shape == "plane":
        return primitives.plane(obj.size, obj.subdivisions)
    if shape == "cylinder":
        return primitives.cylinder(obj.radius, obj.height, obj.segments)
    if shape == "cone":
        return primitives.cone(obj.radius, obj.height, obj.segments)
    if shape == "torus":
        return primitives.torus(obj.radius, obj.tube, obj.segments, obj.rings)
    if shape == "mesh":
        return mesh_surface(*obj.arrays)
    raise ValueError(f"unknown shape {shape!r}")


def flat_arrays(s: Surface) -> dict[str, np.ndarray]:
    """De-indexed corner arrays for flat shading, each of shape (3m, k)."""
    p = s.positions[s.faces]                                  # (m, 3, 3)
    fn, _ = unit_rows(face_normals(s.positions, s.faces))
    centroid = p.mean(axis=1)
    return {
        "a_position": p.reshape(-1, 3),
        "a_face_normal": np.repeat(fn, 3, axis=0),
        "a_centroid": np.repeat(centroid, 3, axis=0),
        "a_uv": s.uvs[s.faces].reshape(-1, 2),
    }


def bounds(s: Surface) -> np.ndarray:
    """Object-space axis-aligned bounds, shape (2, 3): min row, max row."""
    return np.stack([s.positions.min(axis=0), s.positions.max(axis=0)])


def shape_bounds(obj) -> np.ndarray:
    """Object-space bounds (2, 3) of the exact shape, from its parameters alone.

    They contain the tessellation's (`bounds`), which lies on or inside the
    exact surface; a mesh's are its vertices'. Used where a decision must be
    made from the scene before any geometry is built (`shadows.buffered_objects`).
    """
    shape = obj.shape
    if shape == "sphere":
        r = (obj.radius,) * 3
    elif shape == "box":
        r = tuple(0.5 * c for c in obj.size)
    elif shape == "plane":
        r = (0.5 * obj.size[0], 0.0, 0.5 * obj.size[1])
    elif shape in ("cylinder", "cone"):
        r = (obj.radius, 0.5 * obj.height, obj.radius)
    elif shape == "torus":
        r = (obj.radius + obj.tube, obj.tube, obj.radius + obj.tube)
    elif shape == "mesh":
        v = obj.arrays[0]
        return np.stack([v.min(axis=0), v.max(axis=0)])
    else:
        raise ValueError(f"unknown shape {shape!r}")
    hi = np.asarray(r, dtype=np.float64)
    return np.stack([-hi, hi])
