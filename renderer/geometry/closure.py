"""Whether a triangle mesh bounds a solid with its faces turned outwards.

The main pass culls the back faces of such a mesh when the whole of it lies
beyond the near plane: seen from outside a closed surface, every back face
is hidden behind a front face, so culling changes no pixel and saves their
rasterisation and shading.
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
    _, weld = np.unique(positions, axis=0, return_inverse=True)
    f = weld.reshape(-1)[faces]
    if np.any((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 2] == f[:, 0])):
        return False
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])        # directed, (3m, 2)
    n = int(f.max()) + 1
    directed = edges[:, 0] * n + edges[:, 1]
    reverse = edges[:, 1] * n + edges[:, 0]
    uniq, counts = np.unique(directed, return_counts=True)
    if np.any(counts != 1):
        return False                                                        # an edge crossed twice the same way
    if not np.all(np.isin(reverse, uniq, assume_unique=False)):
        return False                                                        # a border edge
    p = positions[faces]
    volume = float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum()) / 6.0
    return volume > 0.0
