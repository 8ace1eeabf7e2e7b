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

__all__ = ["Surface", "geometry_key", "build_surface", "flat_arrays", "FLAT_ATTRIBUTES", "face_normals", "unit_rows",
           "shape_bounds", "box_corners", "surface_bytes", "per_corner"]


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


FLAT_ATTRIBUTES = ("a_position", "a_face_normal", "a_centroid", "a_uv", "a_face_color")


def per_corner(a: np.ndarray) -> np.ndarray:
    """Per-triangle rows (m, k) repeated for the triangle's three corners: (3m, k).

    A copy of a broadcast view rather than np.repeat, which keeps Python's GIL
    throughout (37 ms for 2.5 M triangles, while the event loop waited).
    """
    return np.ascontiguousarray(np.broadcast_to(a[:, None, :], (len(a), 3, a.shape[1]))).reshape(-1, a.shape[1])


def flat_arrays(s: Surface, names=FLAT_ATTRIBUTES) -> dict[str, np.ndarray]:
    """De-indexed corner arrays for flat shading, each float32 of shape (3m, k), only those in `names`.

    Each corner carries its triangle's position, geometric normal, centroid,
    uv and colour (the mean of its corners' vertex colours: one colour a face). Only the asked attributes are made, in float32 (what the GPU
    reads), so that a large tessellation's transient arrays stay as small
    as its buffers.
    """
    out: dict[str, np.ndarray] = {}
    need_p = any(n in names for n in ("a_position", "a_face_normal", "a_centroid"))
    p = s.positions[s.faces] if need_p else None              # (m, 3, 3) f64
    if "a_position" in names:
        out["a_position"] = p.reshape(-1, 3).astype(np.float32)
    if "a_face_normal" in names:
        fn, _ = unit_rows(face_normals(s.positions, s.faces))
        out["a_face_normal"] = per_corner(fn.astype(np.float32))
    if "a_centroid" in names:
        out["a_centroid"] = per_corner(p.mean(axis=1).astype(np.float32))
    if "a_uv" in names:
        out["a_uv"] = s.uvs[s.faces].reshape(-1, 2).astype(np.float32)
    if "a_face_color" in names and s.colors is not None:
        out["a_face_color"] = per_corner(s.colors[s.faces].mean(axis=1).astype(np.float32))
    return out


def surface_bytes(s: Surface) -> int:
    """Bytes of a surface's arrays (what a cached tessellation keeps on the CPU side)."""
    arrays = (s.positions, s.normals, s.uvs, s.faces, s.dpdu, s.dpdv, s.colors)
    return sum(a.nbytes for a in arrays if a is not None)


def bounds(s: Surface) -> np.ndarray:
    """Object-space axis-aligned bounds, shape (2, 3): min row, max row."""
    return np.stack([s.positions.min(axis=0), s.positions.max(axis=0)])


def shape_bounds(obj) -> np.ndarray:
    """Object-space bounds (2, 3) of the exact shape, from its parameters alone.

    They contain the tessellation's (`bounds`), which lies on or inside the
    exact surface; a mesh's are its vertices'. Used where a decision must be
    made from the scene before any geometry is built (`shadows.participants.buffered_objects`).
    """
    shape = obj.shape
    if shape == "sphere":
        x = y = z = obj.radius
    elif shape == "box":
        x, y, z = (0.5 * c for c in obj.size)
    elif shape == "plane":
        x, y, z = 0.5 * obj.size[0], 0.0, 0.5 * obj.size[1]
    elif shape in ("cylinder", "cone"):
        x, y, z = obj.radius, 0.5 * obj.height, obj.radius
    elif shape == "torus":
        x, y, z = obj.radius + obj.tube, obj.tube, obj.radius + obj.tube
    elif shape == "mesh":
        v = obj.arrays[0]
        return np.stack([v.min(axis=0), v.max(axis=0)])
    else:
        raise ValueError(f"unknown shape {shape!r}")
    return np.array([[-x, -y, -z], [x, y, z]], dtype=np.float64)


# (8, 3): for each corner of a box, which bound (0 min, 1 max) it takes on each axis.
_CORNER_BOUNDS = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
_AXES = np.arange(3)


def box_corners(b: np.ndarray, model: np.ndarray) -> np.ndarray:
    """World corners (..., 8, 3) of object-space bounds b (..., 2, 3) under models (..., 4, 4)."""
    corners = b[..., _CORNER_BOUNDS, _AXES]
    return np.einsum("...ij,...cj->...ci", model[..., :3, :3], corners) + model[..., None, :3, 3]
