"""Tessellation of the analytic shapes, in object space, with numpy.

Each builder returns a `Surface`.  Texture coordinates (documented in
docs/lighting.md): sphere and plane as the specification gives; box: each face maps
the whole [0, 1]² (s to the right and t up, seen from outside with +y up, or
+z up for the top and bottom faces); cylinder and cone sides: s around the
axis as for the sphere (s = 0.5 + atan2(x, z)/2π), t = (y + h/2)/h; their
caps: s = 0.5 + x/2r, t = 0.5 − z/2r on top and t = 0.5 + z/2r below;
torus: s around the y axis as the sphere, t = φ/2π around the tube (φ = 0
at the outer equator, increasing upwards).

Every builder also gives the analytic partial derivatives ∂P/∂u and ∂P/∂v
of the smooth shape at each vertex (the bump mapping's P_u, P_v); they
vanish where the parametrisation degenerates (sphere poles, cone apex).
"""
from __future__ import annotations

import dataclasses
from typing import Optional

import numpy as np

TAU = 2.0 * np.pi


@dataclasses.dataclass(frozen=True)
class Surface:
    """Indexed triangles in object space.

    positions (n, 3) f64, normals (n, 3) f64 unit, uvs (n, 2) f64,
    faces (m, 3) i64 counter-clockwise seen from outside; dpdu, dpdv (n, 3)
    f64: the analytic ∂P/∂u, ∂P/∂v, or None (meshes: see `geometry.tangents`); colors (n, 3)
    f64: a mesh's vertex colours, or None. closed: the triangles bound a solid and face out of it, so that from
    outside the solid no back face is ever seen (the main pass may cull them).
    """
    positions: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray
    faces: np.ndarray
    dpdu: Optional[np.ndarray] = None
    dpdv: Optional[np.ndarray] = None
    closed: bool = False
    colors: Optional[np.ndarray] = None


def _grid_faces(rows: int, cols: int) -> np.ndarray:
    """Two CCW triangles per cell of a (rows+1)×(cols+1) vertex grid (row-major)."""
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    a = r * (cols + 1) + c
    b = a + 1
    d = a + (cols + 1)
    e = d + 1
    tris = np.stack([np.stack([a, b, e], -1), np.stack([a, e, d], -1)], axis=2)
    return tris.reshape(-1, 3).astype(np.int64)


def _drop_degenerate(s: Surface) -> Surface:
    p = s.positions[s.faces]
    area2 = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    scale = max(np.abs(s.positions).max(), 1e-300)
    keep = area2 > 1e-12 * scale * scale
    return dataclasses.replace(s, faces=np.ascontiguousarray(s.faces[keep]))


def sphere(radius: float, segments: int, rings: int) -> Surface:
    t = np.linspace(0.0, 1.0, rings + 1)
    s = np.linspace(0.0, 1.0, segments + 1)
    lat = (t - 0.5) * np.pi
    theta = (s - 0.5) * TAU
    lat, theta = np.meshgrid(lat, theta, indexing="ij")
    n = np.stack([np.cos(lat) * np.sin(theta), np.sin(lat), np.cos(lat) * np.cos(theta)], -1)
    _close_seam(n, axis=1)
    n = n.reshape(-1, 3)
    # The poles are exactly (0, ±1, 0): cos(±π/2) in floating point is not quite 0.
    n[: segments + 1] = (0.0, -1.0, 0.0)
    n[-(segments + 1):] = (0.0, 1.0, 0.0)
    ss, tt = np.meshgrid(s, t)
    uv = np.stack([ss, tt], -1).reshape(-1, 2)
    cos_lat = np.cos(lat)
    cos_lat[0], cos_lat[-1] = 0.0, 0.0
    zero = np.zeros_like(theta)
    dpdu = (TAU * radius) * np.stack([cos_lat * np.cos(theta), zero, -cos_lat * np.sin(theta)], -1)
    dpdv = (np.pi * radius) * np.stack([-np.sin(lat) * np.sin(theta), cos_lat, -np.sin(lat) * np.cos(theta)], -1)
    return _drop_degenerate(Surface(n * radius, n, uv, _grid_faces(rings, segments),
                                    dpdu.reshape(-1, 3), dpdv.reshape(-1, 3), closed=True))


def _box_template() -> tuple[np.ndarray, ...]:
    """The unit box's corner arrays, before scaling by the half sizes h: positions (24, 3) of n + a·r + b·u,
    normals (24, 3), uvs (24, 2), faces (12, 3), and 2·r, 2·u (24, 3) for the tangents."""
    # (normal, right, up) per face; corners = n·h + (±right, ±up)·h
    faces = [((1, 0, 0), (0, 0, -1), (0, 1, 0)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
             ((0, 1, 0), (1, 0, 0), (0, 0, -1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
             ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0))]
    pos, nor, uv, tri, du, dv = [], [], [], [], [], []
    for k, (n, r, u) in enumerate(faces):
        n, r, u = (np.array(x, dtype=np.float64) for x in (n, r, u))
        for (a, b) in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            pos.append(n + a * r + b * u)
            nor.append(n)
            uv.append(((a + 1) / 2, (b + 1) / 2))
            du.append(2.0 * r)
            dv.append(2.0 * u)
        base = 4 * k
        tri += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    arrays = (np.array(pos), np.array(nor), np.array(uv, dtype=np.float64), np.array(tri, dtype=np.int64),
              np.array(du), np.array(dv))
    for a in arrays:
        a.flags.writeable = False
    return arrays


# Made once: a scene of 10,000 boxes of distinct sizes builds each from it in microseconds.
_BOX = _box_template()


def box(size) -> Surface:
    pos, nor, uv, tri, du, dv = _BOX
    h = np.array([0.5 * float(c) for c in size])
    return Surface(pos * h, nor.copy(), uv.copy(), tri.copy(), du * h, dv * h, closed=True)


def plane(size, subdivisions: int) -> Surface:
    w, d = (float(c) for c in size)
    n = subdivisions
    s = np.linspace(0.0, 1.0, n + 1)
    ss, tt = np.meshgrid(s, s)                    # rows: t, columns: s
    x = (ss - 0.5) * w
    z = (0.5 - tt) * d
    pos = np.stack([x, np.zeros_like(x), z], -1).reshape(-1, 3)
    nor = np.tile([0.0, 1.0, 0.0], (len(pos), 1))
    uv = np.stack([ss, tt], -1).reshape(-1, 2)
    dpdu = np.tile([w, 0.0, 0.0], (len(pos), 1))
    dpdv = np.tile([0.0, 0.0, -d], (len(pos), 1))
    return Surface(pos, nor, uv, _grid_faces(n, n), dpdu, dpdv)


def _close_seam(a: np.ndarray, axis: int) -> None:
    """Make the last vertex row along `axis` of a grid exactly its first, in place.

    sin(−π) and sin(π) differ in their last bit, which would leave a crack
    one rounding wide along the seam; the rasteriser only closes shared
    edges whose vertices are identical, and culled back faces
    (`Surface.closed`) would show through it.
    """
    first = np.take(a, [0], axis=axis)
    idx = [slice(None)] * a.ndim
    idx[axis] = slice(-1, None)
    a[tuple(idx)] = first


def _around(segments: int):
    s = np.linspace(0.0, 1.0, segments + 1)
    theta = (s - 0.5) * TAU
    sx, cz = np.sin(theta), np.cos(theta)
    _close_seam(sx, 0)
    _close_seam(cz, 0)
    return s, sx, cz


def _cap(radius: float, y: float, segments: int, up: bool) -> Surface:
    _, sx, cz = _around(segments)
    ring = np.stack([radius * sx, np.full_like(sx, y), radius * cz], -1)
    pos = np.vstack([[0.0, y, 0.0], ring])
    ny = 1.0 if up else -1.0
    nor = np.tile([0.0, ny, 0.0], (len(pos), 1))
    tsign = -1.0 if up else 1.0
    uv = np.stack([0.5 + pos[:, 0] / (2 * radius), 0.5 + tsign * pos[:, 2] / (2 * radius)], -1)
    j = np.arange(segments)
    tri = np.stack([np.zeros_like(j), j + 1, j + 2], -1) if up else np.stack([np.zeros_like(j), j + 2, j + 1], -1)
    dpdu = np.tile([2.0 * radius, 0.0, 0.0], (len(pos), 1))
    dpdv = np.tile([0.0, 0.0, 2.0 * radius * tsign], (len(pos), 1))
    return Surface(pos, nor, uv, tri.astype(np.int64), dpdu, dpdv)


def _merge(*parts: Surface) -> Surface:
    offs = np.cumsum([0] + [len(p.positions) for p in parts[:-1]])
    return Surface(np.vstack([p.positions for p in parts]), np.vstack([p.normals for p in parts]),
                   np.vstack([p.uvs for p in parts]), np.vstack([p.faces + o for p, o in zip(parts, offs)]),
                   np.vstack([p.dpdu for p in parts]), np.vstack([p.dpdv for p in parts]))


def cylinder(radius: float, height: float, segments: int) -> Surface:
    s, sx, cz = _around(segments)
    h2 = 0.5 * height
    rows = []
    for y, t in ((-h2, 0.0), (h2, 1.0)):
        rows.append(np.stack([radius * sx, np.full_like(sx, y), radius * cz], -1))
    pos = np.vstack(rows)
    nor = np.vstack([np.stack([sx, np.zeros_like(sx), cz], -1)] * 2)
    uv = np.vstack([np.stack([s, np.full_like(s, t)], -1) for t in (0.0, 1.0)])
    dpdu = np.vstack([(TAU * radius) * np.stack([cz, np.zeros_like(sx), -sx], -1)] * 2)
    dpdv = np.tile([0.0, height, 0.0], (len(pos), 1))
    side = Surface(pos, nor, uv, _grid_faces(1, segments), dpdu, dpdv)
    return dataclasses.replace(_merge(side, _cap(radius, h2, segments, True), _cap(radius, -h2, segments, False)),
                               closed=True)


def cone(radius: float, height: float, segments: int) -> Surface:
    s, sx, cz = _around(segments)
    h2 = 0.5 * height
    k = np.hypot(height, radius)
    base = np.stack([radius * sx, np.full_like(sx, -h2), radius * cz], -1)
    base_n = np.stack([sx * height / k, np.full_like(sx, radius / k), cz * height / k], -1)
    # One apex vertex per segment, its normal at the segment's middle angle: the
    # apex has no normal of its own.
    mid = (s[:-1] + 0.5 / segments - 0.5) * TAU
    apex = np.tile([0.0, h2, 0.0], (segments, 1))
    apex_n = np.stack([np.sin(mid) * height / k, np.full_like(mid, radius / k), np.cos(mid) * height / k], -1)
    pos = np.vstack([base, apex])
    nor = np.vstack([base_n, apex_n])
    uv = np.vstack([np.stack([s, np.zeros_like(s)], -1),
                    np.stack([s[:-1] + 0.5 / segments, np.ones(segments)], -1)])
    j = np.arange(segments)
    tri = np.stack([j, j + 1, segments + 1 + j], -1).astype(np.int64)
    # P = (ρ sin θ, y, ρ cos θ) with ρ = r(1 − t), y = −h/2 + t·h: ∂P/∂u vanishes at the apex.
    dpdu = np.vstack([(TAU * radius) * np.stack([cz, np.zeros_like(sx), -sx], -1), np.zeros((segments, 3))])
    dpdv = np.vstack([np.stack([-radius * sx, np.full_like(sx, height), -radius * cz], -1),
                      np.stack([-radius * np.sin(mid), np.full_like(mid, height), -radius * np.cos(mid)], -1)])
    return dataclasses.replace(_merge(Surface(pos, nor, uv, tri, dpdu, dpdv), _cap(radius, -h2, segments, False)),
                               closed=True)


def torus(radius: float, tube: float, segments: int, rings: int) -> Surface:
    s = np.linspace(0.0, 1.0, segments + 1)
    t = np.linspace(0.0, 1.0, rings + 1)
    tt, ss = np.meshgrid(t, s, indexing="ij")       # rows: φ (t), columns: θ (s)
    theta = (ss - 0.5) * TAU
    phi = tt * TAU
    n = np.stack([np.cos(phi) * np.sin(theta), np.sin(phi), np.cos(phi) * np.cos(theta)], -1)
    centre = np.stack([radius * np.sin(theta), np.zeros_like(theta), radius * np.cos(theta)], -1)
    pos = centre + tube * n
    for a in (n, pos):
        _close_seam(a, 0)
        _close_seam(a, 1)
    pos = pos.reshape(-1, 3)
    uv = np.stack([ss, tt], -1).reshape(-1, 2)
    ring = radius + tube * np.cos(phi)
    dpdu = TAU * np.stack([ring * np.cos(theta), np.zeros_like(theta), -ring * np.sin(theta)], -1)
    dpdv = (TAU * tube) * np.stack([-np.sin(phi) * np.sin(theta), np.cos(phi), -np.sin(phi) * np.cos(theta)], -1)
    return Surface(pos, n.reshape(-1, 3), uv, _grid_faces(rings, segments), dpdu.reshape(-1, 3), dpdv.reshape(-1, 3),
                   closed=True)
