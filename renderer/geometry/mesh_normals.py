"""Vertex normals of triangle meshes, and the repair of vanishing ones.

Absent normals are the area-weighted average of the adjacent faces' normals
(the sum of unnormalised cross products).  A vertex whose face normals
cancel, or whose supplied normal has zero length, is split into one vertex
per adjacent face carrying that face's normal: the specification's "the
face normal where a vertex normal vanishes".
"""
from __future__ import annotations

import numpy as np

from .closure import bounds_a_solid
from .primitives import Surface


def face_normals(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unnormalised (length = 2·area) geometric normals, shape (m, 3)."""
    p = positions[faces]
    return np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])


def unit_rows(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows of v scaled to unit length (robust to tiny and huge values), and a mask of zero rows."""
    m = np.abs(v).max(axis=1, keepdims=True)
    zero = (m[:, 0] == 0) | ~np.isfinite(m[:, 0])
    safe = np.where(zero[:, None], 1.0, m)
    w = v / safe
    n = np.linalg.norm(w, axis=1, keepdims=True)
    zero |= n[:, 0] < 1e-12
    return np.where(zero[:, None], 0.0, w / np.where(n == 0, 1.0, n)), zero


def vertex_normals(vertices: np.ndarray, faces: np.ndarray, fn: np.ndarray, normals) -> tuple[np.ndarray, np.ndarray]:
    """(unit vertex normals (n, 3), mask (n,) of vertices whose normal vanishes).

    vertices (n, 3), faces (m, 3); fn: their unnormalised face normals (m, 3) (`face_normals`); normals: the
    mesh's own (n, 3), or None to average the adjacent faces' by area. Where
    the mask is set, each corner takes its face's normal: the GL path splits
    those vertices (`mesh_surface`), the reference picks per corner.
    """
    if normals is None:
        acc = np.zeros_like(vertices)
        for k in range(3):
            np.add.at(acc, faces[:, k], fn)
        return unit_rows(acc)
    return unit_rows(np.asarray(normals, dtype=np.float64))


def mesh_surface(vertices: np.ndarray, faces: np.ndarray, normals, uvs, colors=None) -> Surface:
    """The GL path's surface of a mesh's arrays (those of `Mesh.arrays`); colors (n, 3) or None."""
    fn = face_normals(vertices, faces)
    fn_unit, _ = unit_rows(fn)
    vn, bad = vertex_normals(vertices, faces, fn, normals)
    uv = np.zeros((len(vertices), 2)) if uvs is None else np.asarray(uvs, dtype=np.float64)
    closed = bounds_a_solid(vertices, faces)
    if not bad.any():
        return Surface(vertices, vn, uv, faces, closed=closed, colors=colors)
    # Split each bad vertex: every face corner that uses it gets a private copy.
    pos, nor, tex = [vertices], [vn], [uv]
    faces = faces.copy()
    corner_bad = bad[faces]
    fi, ci = np.nonzero(corner_bad)
    idx = faces[fi, ci]
    n0 = len(vertices)
    pos.append(vertices[idx])
    nor.append(fn_unit[fi])
    tex.append(uv[idx])
    faces[fi, ci] = n0 + np.arange(len(idx))
    col = None if colors is None else np.vstack([colors, colors[idx]])
    return Surface(np.vstack(pos), np.vstack(nor), np.vstack(tex), faces, closed=closed, colors=col)
