"""Whether a triangle mesh bounds a solid with its faces turned outwards.

The main pass culls the back faces of such a mesh when the whole of it lies
beyond the near plane: seen from outside a closed surface, every back face
is hidden behind a front face, so culling changes no pixel and saves their
rasterisation and shading. The test runs once per mesh content (the
geometry cache keeps its answer), in a few sorts of integer keys.
"""
from __future__ import annotations

import numpy as np


def bounds_a_solid(positions: np.ndarray, faces: np.ndarray) -> bool:
    """True when every edge is shared by exactly two faces that cross it in opposite
    directions (a closed, consistently wound surface) and the enclosed signed volume
    is positive (counter-clockwise seen from outside).

    positions (n, 3), faces (m, 3). Vertices at identical positions count as one,
    so meshes split for normals or texture seams are judged by their shape.
    Degenerate or non-manifold meshes answer False.
    """
    if len(faces) < 4:
        return False
    if not _closed_topology(faces, len(positions)):
        f = _weld(positions)[faces]
        if not _closed_topology(f, len(positions)):
            return False
    p = positions[faces]
    volume = float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum()) / 6.0
    return volume > 0.0


def _closed_topology(f: np.ndarray, n: int) -> bool:
    """Every directed edge once, and its reverse once: the sorted keys of both agree."""
    if np.any((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 2] == f[:, 0])):
        return False
    a = np.concatenate([f[:, 0], f[:, 1], f[:, 2]]).astype(np.int64)
    b = np.concatenate([f[:, 1], f[:, 2], f[:, 0]]).astype(np.int64)
    directed = np.sort(a * n + b)
    if np.any(directed[1:] == directed[:-1]):
        return False                       # an edge crossed twice the same way
    return bool(np.array_equal(directed, np.sort(b * n + a)))


def _weld(positions: np.ndarray) -> np.ndarray:
    """(n,) index of a representative vertex for each vertex, equal for identical positions.

    Rows are grouped by a hash of their bits (one integer sort), then each
    group is checked to hold one position only; a group that does not (a
    hash collision) keeps its vertices apart, which can only make a mesh
    look open, never closed.
    """
    p = np.ascontiguousarray(positions, dtype=np.float64) + 0.0      # −0.0 and 0.0 alike
    bits = p.view(np.uint64)
    h = _mix(_mix(_mix(bits[:, 0]) ^ bits[:, 1]) ^ bits[:, 2])
    order = np.argsort(h)
    hs = h[order]
    start = np.ones(len(order), dtype=bool)
    start[1:] = hs[1:] != hs[:-1]
    group_first = order[np.maximum.accumulate(np.where(start, np.arange(len(order)), 0))]
    same = np.all(p[order] == p[group_first], axis=1)
    rep = np.where(same, group_first, order)
    out = np.empty(len(order), dtype=np.int64)
    out[order] = rep
    return out


def _mix(z: np.ndarray) -> np.ndarray:
    """The splitmix64 finaliser: every input bit reaches every output bit (sign bits too)."""
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))
