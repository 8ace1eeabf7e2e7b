"""Vertex normals split at a crease angle, for meshes whose file gives none.

A corner's normal is the area-weighted sum of the normals of the faces that
meet at its position (not its index: files split vertices at texture seams)
and lie within the crease angle of the corner's own face; corners of one
vertex that end with the same normal share a vertex again, the others get
their own copies. So a cube's 8 shared corners become 24 (each face flat),
while a coarse sphere's stay shared and smooth. This is what Blender's
"smooth by angle" and three.js's `toCreasedNormals` do.

The default angle, 60° (`DEFAULT_CREASE_DEG`), is three.js's: it keeps a
surface of revolution smooth down to six segments a turn, and splits the
right angles of boxes and machined parts. Blender's 30° would facet any
tessellation coarser than twelve segments a turn, which files meant to be
smooth often are.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from .mesh_normals import face_normals, unit_rows

DEFAULT_CREASE_DEG = 60.0
# Corner pairs (sharing a position) weighed at once: a bound on the transient arrays, ~100 MB.
_PAIRS_PER_BLOCK = 2_000_000


def _groups(columns: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Rows equal in every column (each (k,)) as one group: (first row of each group, group id per row).

    A lexsort and a comparison of neighbours: several times faster than np.unique over rows.
    """
    order = np.lexsort(columns[::-1])
    change = np.zeros(len(order), dtype=bool)
    change[0] = True
    for c in columns:
        s = c[order]
        change[1:] |= s[1:] != s[:-1]
    ids = np.cumsum(change) - 1
    inverse = np.empty(len(order), dtype=np.int64)
    inverse[order] = ids
    return order[change], inverse


def _corner_sums(fn: np.ndarray, unit: np.ndarray, position: np.ndarray, cos_limit: float) -> np.ndarray:
    """(3m, 3): per corner, the sum of fn over the faces at its position within the crease of its own.

    fn, unit: (m, 3) unnormalised and unit face normals; position (3m,): a position id per corner.
    """
    corners = len(position)
    face = np.arange(corners) // 3
    order = np.argsort(position, kind="stable")
    sorted_pos = position[order]
    starts = np.flatnonzero(np.r_[True, sorted_pos[1:] != sorted_pos[:-1]])
    sizes = np.diff(np.r_[starts, corners])
    size_of = np.repeat(sizes, sizes)                 # per sorted corner: its group's size
    start_of = np.repeat(starts, sizes)
    out = np.zeros((corners, 3))
    # Blocks of sorted corners whose pair counts add up to about _PAIRS_PER_BLOCK.
    cum = np.cumsum(size_of)
    bounds = np.searchsorted(cum, np.arange(0, cum[-1], _PAIRS_PER_BLOCK), side="right")
    bounds = np.unique(np.r_[0, bounds, corners])
    for a, b in zip(bounds[:-1], bounds[1:]):
        k = size_of[a:b]
        i_sorted = np.repeat(np.arange(a, b), k)
        offs = np.arange(len(i_sorted)) - np.repeat(np.cumsum(k) - k, k)
        j_sorted = np.repeat(start_of[a:b], k) + offs
        fi, fj = face[order[i_sorted]], face[order[j_sorted]]
        keep = np.einsum("ij,ij->i", unit[fi], unit[fj]) >= cos_limit
        target = order[i_sorted[keep]]
        contrib = fn[fj[keep]]
        for c in range(3):
            out[:, c] += np.bincount(target, weights=contrib[:, c], minlength=corners)
    return out


def creased(vertices: np.ndarray, faces: np.ndarray, angle, uvs: Optional[np.ndarray] = None,
            colors: Optional[np.ndarray] = None):
    """The mesh with normals split at `angle` (degrees, or "flat": each face its own normal).

    vertices (n, 3), faces (m, 3), uvs (n, 2) or None, colors (n, 3) or None. Returns
    (vertices (n', 3), faces (m, 3), normals (n', 3), uvs (n', 2) or None, colors (n', 3) or None):
    the vertices copied where their corners' normals differ. A corner whose sum vanishes (a
    degenerate face alone at its position) gets a zero normal, which `mesh_surface` repairs as
    the specification says (the face's normal).
    """
    fn = face_normals(vertices, faces)
    unit, _ = unit_rows(fn)
    if angle == "flat":
        corner_n = np.repeat(unit, 3, axis=0)
    else:
        _, position = _groups([vertices[:, 0], vertices[:, 1], vertices[:, 2]])
        position = position[faces.reshape(-1)]
        # A hair below the cosine, so that coplanar faces (dot 1 − ε in floating point) always join.
        cos_limit = float(np.cos(np.radians(min(max(float(angle), 0.0), 180.0)))) - 1e-9
        corner_n, _ = unit_rows(_corner_sums(fn, unit, position, cos_limit))
    vid = faces.reshape(-1)
    first, inverse = _groups([vid, corner_n[:, 0], corner_n[:, 1], corner_n[:, 2]])
    src = vid[first]
    return (vertices[src], inverse.reshape(-1, 3).astype(np.int64), corner_n[first],
            None if uvs is None else uvs[src], None if colors is None else colors[src])
