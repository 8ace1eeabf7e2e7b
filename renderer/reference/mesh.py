"""Triangle meshes for the reference: vertex normals and a bounding-volume hierarchy.

Vertex normals, when a mesh has none, are the area-weighted average of the
adjacent faces' normals (the sum of the unnormalised cross products); where
that sum (or a supplied normal) vanishes, each corner takes its own face's
normal. This is the rule of docs/lighting.md, one function with the GL path
(`geometry.mesh_normals.vertex_normals`), applied here per corner.

Rays are traced through a binary BVH of axis-aligned boxes (median splits
along the longest axis, leaves of at most ``LEAF`` triangles), traversed
with whole ray subsets at a time so that every step is a numpy operation.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..geometry.mesh_normals import unit_rows, vertex_normals
from ..geometry.tangents import area_weighted
from . import deadline
from .shapes import Surface

LEAF = 16
# What tracing costs here, for admission (`TriangleMesh.trace_seconds`): numpy on two cores of the
# machine renderer/cost.py names. One traversal step (a node's box test on its subset of rays)
# takes about 40 µs: 2.5 s for 4,096 rays over a 500 k-triangle grid, whose 62 k nodes they all
# reach; one ray-triangle test in a leaf 0.2 µs (4,096 rays × 20 k identical triangles: 16 s).
NODE_S = 4e-5
TEST_S = 2e-7


@dataclasses.dataclass
class _Node:
    lo: np.ndarray
    hi: np.ndarray
    tris: np.ndarray | None = None      # leaf: triangle indices
    kids: tuple | None = None


def _build(centroids, tri_lo, tri_hi, idx) -> _Node:
    deadline.check()
    lo, hi = tri_lo[idx].min(0), tri_hi[idx].max(0)
    if len(idx) <= LEAF:
        return _Node(lo, hi, tris=idx)
    c = centroids[idx]
    axis = int(np.argmax(c.max(0) - c.min(0)))
    order = idx[np.argsort(c[:, axis], kind="stable")]
    half = len(order) // 2
    return _Node(lo, hi, kids=(_build(centroids, tri_lo, tri_hi, order[:half]),
                               _build(centroids, tri_lo, tri_hi, order[half:])))


def _area(node: _Node) -> float:
    """Surface area of a node's box (a flat box keeps its two faces)."""
    dx, dy, dz = np.maximum(node.hi - node.lo, 0.0)
    return float(2.0 * (dx * dy + dy * dz + dz * dx))


def _box_enter(o, inv, lo, hi, t_max):
    """Entry parameter of rays (o, 1/d) into [lo, hi], +inf where missed or beyond t_max."""
    with np.errstate(invalid="ignore"):
        t1 = (lo - o) * inv
        t2 = (hi - o) * inv
    tn = np.nan_to_num(np.fmin(t1, t2), nan=-np.inf).max(1)
    tf = np.nan_to_num(np.fmax(t1, t2), nan=np.inf).min(1)
    ok = (tn <= tf) & (tf >= 0) & (tn <= t_max)
    return np.where(ok, tn, np.inf)


class TriangleMesh:
    """vertices (n, 3), faces (m, 3), normals (n, 3) or None, uvs (n, 2) or None, colors (n, 3) or None;
    object space."""

    def __init__(self, vertices, faces, normals=None, uvs=None, colors=None):
        self.v = np.asarray(vertices, dtype=np.float64)
        self.f = np.asarray(faces, dtype=np.int64)
        p = self.v[self.f]                                         # (m, 3, 3)
        self.p0 = p[:, 0]
        self.e1 = p[:, 1] - p[:, 0]
        self.e2 = p[:, 2] - p[:, 0]
        cross = np.cross(self.e1, self.e2)
        self.face_normal, degenerate = unit_rows(cross)
        self.centroid = p.mean(axis=1)
        vn, bad = vertex_normals(self.v, self.f, cross, normals)     # the spec's rule, the GL path's
        corner = vn[self.f]                                        # (m, 3, 3)
        corner_bad = bad[self.f]
        self.corner_normals = np.where(corner_bad[..., None], self.face_normal[:, None, :], corner)
        self.has_uv = uvs is not None
        self.corner_uv = (np.zeros((len(self.f), 3, 2)) if uvs is None
                          else np.asarray(uvs, dtype=np.float64)[self.f])
        self.corner_colors = None if colors is None else np.asarray(colors, dtype=np.float64)[self.f]  # (m, 3, 3)
        self._corner_tangents = None
        keep = np.nonzero(~degenerate)[0]
        self._root = _build(self.centroid, p.min(1), p.max(1), keep) if len(keep) else None

    def bounds(self) -> np.ndarray:
        return np.stack([self.v.min(0), self.v.max(0)])

    def trace_seconds(self, rays: int, batches: int) -> float:
        """Estimated seconds to trace `rays` rays in `batches` traversals (chunks × passes).

        Each traversal may step through every node once (the steps take whole ray
        subsets); each ray tests the triangles of the leaves it enters, whose
        expected number is the surface-area heuristic's: the sum over leaves of
        their size times the chance a ray through the root box enters theirs
        (their surface area over the root's). Overlapping triangles defeat the
        hierarchy: 300 k identical ones give 300 k tests per ray.
        """
        if self._root is None:
            return 0.0
        nodes, tests = 0, 0.0
        root_area = _area(self._root)
        stack = [self._root]
        while stack:
            node = stack.pop()
            nodes += 1
            if node.kids is not None:
                stack.extend(node.kids)
            else:
                share = _area(node) / root_area if root_area > 0 else 1.0
                tests += min(share, 1.0) * len(node.tris)
        return batches * nodes * NODE_S + rays * tests * TEST_S

    def triangle_uv_derivatives(self, tri: np.ndarray, repeat=(1.0, 1.0)):
        """Object-space P_s, P_t (k, 3) of triangles `tri` along (s, t) = offset + repeat ⊙ uv.

        Zero vectors where the triangle's texture coordinates are degenerate.
        """
        uv = self.corner_uv[tri] * np.asarray(repeat, dtype=np.float64)
        du1, du2 = uv[:, 1] - uv[:, 0], uv[:, 2] - uv[:, 0]
        det = du1[:, 0] * du2[:, 1] - du2[:, 0] * du1[:, 1]
        ok = np.abs(det) > 1e-300
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)[:, None]
        e1, e2 = self.e1[tri], self.e2[tri]
        ps = (e1 * du2[:, 1:2] - e2 * du1[:, 1:2]) * inv
        pt = (e2 * du1[:, 0:1] - e1 * du2[:, 0:1]) * inv
        return ps, pt

    def corner_tangents(self, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Object-space P_u, P_v at the corners of triangles `tri`, each (k, 3, 3).

        The vertex's tangents: the area-weighted average of the adjacent triangles'
        (those with degenerate texture coordinates count as zero), as smooth shading
        on meshes uses them (docs/textures.md, bump mapping).
        """
        if self._corner_tangents is None:
            pu, pv = self.triangle_uv_derivatives(np.arange(len(self.f)))
            vu, vv = area_weighted(self.v, self.f, pu, pv)             # the spec's average, the GL path's
            self._corner_tangents = (vu[self.f], vv[self.f])
        cu, cv = self._corner_tangents
        return cu[tri], cv[tri]

    def barycentric(self, p: np.ndarray, tri: np.ndarray) -> np.ndarray:
        """(k, 3) barycentric weights of points p on triangles tri."""
        e1, e2 = self.e1[tri], self.e2[tri]
        w = p - self.p0[tri]
        d11 = np.einsum("ij,ij->i", e1, e1)
        d12 = np.einsum("ij,ij->i", e1, e2)
        d22 = np.einsum("ij,ij->i", e2, e2)
        w1 = np.einsum("ij,ij->i", w, e1)
        w2 = np.einsum("ij,ij->i", w, e2)
        den = d11 * d22 - d12 * d12
        # A sliver the ray still meets (a torus of radius 1e15 and tube 0.25, tessellated: its edges'
        # squared lengths cancel in `den`) has no usable weights: its centroid's, finite, stand in.
        ok = np.isfinite(den) & (np.abs(den) > 0)
        safe = np.where(ok, den, 1.0)
        with np.errstate(over="ignore", invalid="ignore"):
            b1 = (d22 * w1 - d12 * w2) / safe
            b2 = (d11 * w2 - d12 * w1) / safe
        ok &= np.isfinite(b1) & np.isfinite(b2)
        b1 = np.where(ok, b1, 1.0 / 3.0)
        b2 = np.where(ok, b2, 1.0 / 3.0)
        return np.stack([1.0 - b1 - b2, b1, b2], -1)

    def intersect(self, o, d, t_min, t_max):
        n = len(o)
        best = np.full(n, np.inf)
        tri = np.zeros(n, dtype=np.int64)
        if self._root is None:
            return best, tri
        with np.errstate(divide="ignore"):
            inv = 1.0 / d
        limit = t_max.copy()
        stack = [(self._root, np.arange(n))]
        while stack:
            deadline.check()      # a node's test takes milliseconds; a degenerate hierarchy has many
            node, rays = stack.pop()
            enter = _box_enter(o[rays], inv[rays], node.lo, node.hi, np.minimum(limit[rays], best[rays]))
            rays = rays[np.isfinite(enter)]
            if len(rays) == 0:
                continue
            if node.kids is not None:
                stack.extend((k, rays) for k in node.kids)
                continue
            t, k = self._leaf(o[rays], d[rays], node.tris, t_min[rays], np.minimum(limit[rays], best[rays]))
            better = t < best[rays]
            best[rays[better]] = t[better]
            tri[rays[better]] = k[better]
        return best, tri

    def _leaf(self, o, d, tris, t_min, t_max):
        """Möller–Trumbore for rays (k,) against triangles (L,): nearest (t, triangle) per ray."""
        e1, e2, p0 = self.e1[tris][None], self.e2[tris][None], self.p0[tris][None]
        dd = d[:, None, :]
        pv = np.cross(dd, e2)
        det = np.einsum("ijk,ijk->ij", e1, pv)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            s = o[:, None, :] - p0
            u = np.einsum("ijk,ijk->ij", s, pv) * inv
            q = np.cross(s, e1)
            v = np.einsum("ijk,ijk->ij", dd, q) * inv
            t = np.einsum("ijk,ijk->ij", e2, q) * inv
            # Edges are shared half-open by neighbours only approximately; a tiny tolerance closes cracks.
            # (A ray in a triangle's plane has det 0: u, v, t are not numbers there, and are not taken.)
            eps = 1e-12
            ok = (det != 0) & (u >= -eps) & (v >= -eps) & (u + v <= 1 + eps) & (t >= t_min[:, None]) \
                & (t <= t_max[:, None])
        t = np.where(ok, t, np.inf)
        j = np.argmin(t, axis=1)
        return t[np.arange(len(t)), j], tris[j]

    def surface(self, p, part):
        """Geometric normal and interpolated uv; P_u, P_v from the triangle's uv derivatives."""
        bary = self.barycentric(p, part)
        uv = np.einsum("ij,ijk->ik", bary, self.corner_uv[part])
        dpdu, dpdv = self.triangle_uv_derivatives(part)
        return Surface(self.face_normal[part].copy(), uv, dpdu, dpdv)
