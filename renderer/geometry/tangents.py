"""Surface tangents ∂P/∂u, ∂P/∂v for bump mapping, and their vertex attributes.

A triangle's tangents come from its UV derivatives: with edges
e1 = p1 − p0, e2 = p2 − p0 and (Δu1, Δv1), (Δu2, Δv2) the matching UV
differences, [P_u P_v] = [e1 e2] · [[Δu1 Δu2], [Δv1 Δv2]]⁻¹ (zero where the
UV triangle is degenerate, which leaves the normal unperturbed).

Smooth shading reads per-vertex tangents: the primitives' analytic ones, or
for meshes the area-weighted average of the adjacent triangles' tangents.
Flat shading reads each triangle's own tangents and its centroid's uv.
"""
from __future__ import annotations

import numpy as np

from . import per_corner
from .primitives import Surface

# Attributes a bump-mapping program may read, per geometry variant.
SMOOTH_ATTRIBUTES = ("a_tangent_u", "a_tangent_v")
FLAT_ATTRIBUTES = ("a_face_tangent_u", "a_face_tangent_v", "a_centroid_uv")
TWO_COMPONENT = ("a_uv", "a_centroid_uv")


def triangle_tangents(positions: np.ndarray, uvs: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-triangle (P_u, P_v), each of shape (m, 3), from positions (n, 3), uvs (n, 2), faces (m, 3)."""
    p = positions[faces]
    t = uvs[faces]
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    d1, d2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    scale = np.maximum(np.abs(d1).max(axis=1), np.abs(d2).max(axis=1))
    ok = np.abs(det) > 1e-12 * np.maximum(scale * scale, 1e-300)
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)[:, None]
    # Inverse of [[Δu1 Δu2], [Δv1 Δv2]] is [[Δv2 −Δu2], [−Δv1 Δu1]] / det.
    pu = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inv
    pv = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inv
    return pu, pv


def vertex_tangents(s: Surface) -> tuple[np.ndarray, np.ndarray]:
    """Per-vertex (P_u, P_v), each (n, 3): analytic where the surface has them, else averaged."""
    if s.dpdu is not None and s.dpdv is not None:
        return s.dpdu, s.dpdv
    pu, pv = triangle_tangents(s.positions, s.uvs, s.faces)
    return area_weighted(s.positions, s.faces, pu, pv)


def area_weighted(positions: np.ndarray, faces: np.ndarray, pu: np.ndarray, pv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A mesh's vertex tangents (n, 3) each: the area-weighted average of the adjacent triangles'
    (pu, pv), each (m, 3) (docs/textures.md). The reference averages its own triangles' the same way."""
    p = positions[faces]
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    acc_u = np.zeros_like(positions)
    acc_v = np.zeros_like(positions)
    weight = np.zeros(len(positions))
    for k in range(3):
        np.add.at(acc_u, faces[:, k], pu * area[:, None])
        np.add.at(acc_v, faces[:, k], pv * area[:, None])
        np.add.at(weight, faces[:, k], area)
    w = np.where(weight > 0, weight, 1.0)[:, None]
    return acc_u / w, acc_v / w


def smooth_arrays(s: Surface) -> dict[str, np.ndarray]:
    """Indexed per-vertex tangent attributes, each (n, 3)."""
    pu, pv = vertex_tangents(s)
    return {"a_tangent_u": pu, "a_tangent_v": pv}


def flat_arrays(s: Surface) -> dict[str, np.ndarray]:
    """De-indexed corner attributes (3m, k): each triangle's tangents and its centroid's uv."""
    pu, pv = triangle_tangents(s.positions, s.uvs, s.faces)
    centroid_uv = s.uvs[s.faces].mean(axis=1)
    return {"a_face_tangent_u": per_corner(pu), "a_face_tangent_v": per_corner(pv),
            "a_centroid_uv": per_corner(centroid_uv)}
