"""Exact ray intersection with the analytic shapes, in object space.

Every shape answers two questions for rays o + t·d (o, d: (n, 3) object
space, d not necessarily unit, so t is the world ray's parameter):

* ``intersect(o, d, t_min, t_max) -> (t (n,), part (n,) int)``: the nearest
  root in [t_min, t_max] (``inf`` where there is none) and which part of the
  shape it lies on (box face, cylinder side or cap, mesh triangle);
* ``surface(p, part) -> Surface``: the exact object-space normal, texture
  coordinates and their partial derivatives P_u, P_v at points p on it.

The normals are those of the smooth shape, the limit of infinite
tessellation. Texture coordinates follow the specification (sphere, plane)
and the parametrisation of the others in docs/lighting.md (the same as the GL path's
tessellation, so that textures agree).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..vectors import unit

TAU = 2.0 * np.pi


@dataclasses.dataclass
class Surface:
    """Object-space attributes at n points: normal (n, 3) unnormalised, uv (n, 2), dpdu, dpdv (n, 3)."""
    normal: np.ndarray
    uv: np.ndarray
    dpdu: np.ndarray
    dpdv: np.ndarray


def _pick(cands: list[np.ndarray], t_min: np.ndarray, t_max: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest candidate root in [t_min, t_max]: (t, index of the candidate) with inf where none."""
    c = np.stack(cands, -1)
    ok = np.isfinite(c) & (c >= t_min[:, None]) & (c <= t_max[:, None])
    c = np.where(ok, c, np.inf)
    k = np.argmin(c, axis=1)
    return c[np.arange(len(c)), k], k


def _quadratic(a, b, c, disc=None):
    """Both roots of a·t² + 2b·t + c = 0 (nan where none), stable, degrading to the linear case.

    disc: b² − a·c where the caller has a form of it without cancellation (else computed so).
    """
    # nan is the "no root" marker here (a negative discriminant, the missing second root of the
    # linear case) and _pick discards it, as it discards the ±inf of a = 0: the warnings those
    # intentional values raise are silenced for this block only.
    with np.errstate(invalid="ignore", divide="ignore"):
        if disc is None:
            disc = b * b - a * c
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
        q = -(b + np.copysign(sq, b))
        r1 = q / a
        r2 = c / q
        lin = np.abs(a) <= 1e-14 * (np.abs(b) + np.abs(c) + 1e-300)
        r1 = np.where(lin, -c / (2.0 * b), r1)
        r2 = np.where(lin, np.nan, r2)
    return r1, r2


def _around(p: np.ndarray):
    """θ = atan2(x, z), and s = 0.5 + θ/2π: the angle around the y axis as the primitives use it."""
    theta = np.arctan2(p[:, 0], p[:, 2])
    return theta, 0.5 + theta / TAU


class Sphere:
    def __init__(self, radius: float):
        self.r = radius

    def bounds(self) -> np.ndarray:
        return np.array([[-self.r] * 3, [self.r] * 3])

    def intersect(self, o, d, t_min, t_max):
        # |o|² − r² and b² − ac in forms without cancellation: a radius far below the distance
        # to the eye (down to 1e-12 against 5) vanishes from |o|² − r², and the ray through the
        # centre would then touch the sphere in a double root at its centre.
        a = np.einsum("ij,ij->i", d, d)
        b = np.einsum("ij,ij->i", o, d)
        dist = np.linalg.norm(o, axis=1)
        c = (dist - self.r) * (dist + self.r)
        off_axis = np.cross(o, d)
        disc = a * self.r * self.r - np.einsum("ij,ij->i", off_axis, off_axis)
        r1, r2 = _quadratic(a, b, c, disc)
        t, _ = _pick([r1, r2], t_min, t_max)
        return t, np.zeros(len(t), dtype=np.int64)

    def surface(self, p, part):
        # A point rounded onto the centre (a tiny sphere far from the origin of the rays) has no
        # normal: the zero vector, which fragment_stage replaces by the normal facing the viewer,
        # and the texture coordinates of the direction (0, 0, 0), (0.5, 0.5).
        n = unit(p)
        theta, s = _around(n)
        lat = np.arcsin(np.clip(n[:, 1], -1.0, 1.0))
        t = 0.5 + lat / np.pi
        cl, sl, ct, st = np.cos(lat), np.sin(lat), np.cos(theta), np.sin(theta)
        r = self.r
        dpdu = TAU * r * np.stack([cl * ct, np.zeros_like(cl), -cl * st], -1)
        dpdv = np.pi * r * np.stack([-sl * st, cl, -sl * ct], -1)
        return Surface(n, np.stack([s, t], -1), dpdu, dpdv)


# Box faces: (axis, sign, right, up) as docs/lighting.md parametrises them: each face maps [0, 1]²,
# s to the right and t up seen from outside (+y up; +z up for the top and bottom faces).
_BOX_FACES = [
    (0, 1, (0, 0, -1), (0, 1, 0)), (0, -1, (0, 0, 1), (0, 1, 0)),
    (1, 1, (1, 0, 0), (0, 0, -1)), (1, -1, (1, 0, 0), (0, 0, 1)),
    (2, 1, (1, 0, 0), (0, 1, 0)), (2, -1, (-1, 0, 0), (0, 1, 0)),
]


class Box:
    def __init__(self, size):
        self.h = 0.5 * np.asarray(size, dtype=np.float64)

    def bounds(self) -> np.ndarray:
        return np.stack([-self.h, self.h])

    def intersect(self, o, d, t_min, t_max):
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / d
            t1 = (-self.h - o) * inv
            t2 = (self.h - o) * inv
        lo = np.fmin(t1, t2)
        hi = np.fmax(t1, t2)
        # A ray parallel to a slab: inside it for all t, or never.
        par = d == 0
        inside = np.abs(o) <= self.h
        lo = np.where(par, np.where(inside, -np.inf, np.inf), lo)
        hi = np.where(par, np.where(inside, np.inf, -np.inf), hi)
        tn = lo.max(axis=1)
        tf = hi.min(axis=1)
        hit = tn <= tf
        t, _ = _pick([np.where(hit, tn, np.nan), np.where(hit, tf, np.nan)], t_min, t_max)
        p = o + np.where(np.isfinite(t), t, 0.0)[:, None] * d
        q = np.abs(p) / self.h
        axis = np.argmax(q, axis=1)
        sign = np.sign(p[np.arange(len(p)), axis])
        part = 2 * axis + (sign < 0)
        return t, part.astype(np.int64)

    def surface(self, p, part):
        n = np.zeros_like(p)
        uv = np.zeros((len(p), 2))
        dpdu = np.zeros_like(p)
        dpdv = np.zeros_like(p)
        for k, (axis, sign, right, up) in enumerate(_BOX_FACES):
            m = part == k
            if not m.any():
                continue
            r = np.asarray(right, dtype=np.float64)
            u = np.asarray(up, dtype=np.float64)
            n[m, axis] = sign
            hr = float(np.abs(r) @ self.h)
            hu = float(np.abs(u) @ self.h)
            uv[m, 0] = 0.5 * (p[m] @ r / hr + 1.0)
            uv[m, 1] = 0.5 * (p[m] @ u / hu + 1.0)
            dpdu[m] = 2.0 * hr * r
            dpdv[m] = 2.0 * hu * u
        return Surface(n, uv, dpdu, dpdv)


class Plane:
    """The rectangle |x| ≤ w/2, |z| ≤ d/2 of y = 0, normal +y; s along +x, t along −z."""

    def __init__(self, size):
        self.w, self.d = (float(c) for c in size)

    def bounds(self) -> np.ndarray:
        return np.array([[-self.w / 2, 0.0, -self.d / 2], [self.w / 2, 0.0, self.d / 2]])

    def intersect(self, o, d, t_min, t_max):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -o[:, 1] / d[:, 1]
        p = o + np.where(np.isfinite(t), t, 0.0)[:, None] * d
        ok = (np.abs(p[:, 0]) <= self.w / 2) & (np.abs(p[:, 2]) <= self.d / 2) & (d[:, 1] != 0)
        t, _ = _pick([np.where(ok, t, np.nan)], t_min, t_max)
        return t, np.zeros(len(t), dtype=np.int64)

    def surface(self, p, part):
        n = np.tile([0.0, 1.0, 0.0], (len(p), 1))
        uv = np.stack([p[:, 0] / self.w + 0.5, 0.5 - p[:, 2] / self.d], -1)
        return Surface(n, uv, np.tile([self.w, 0.0, 0.0], (len(p), 1)), np.tile([0.0, 0.0, -self.d], (len(p), 1)))


def _cap_surface(p, r, top: bool) -> Surface:
    n = np.tile([0.0, 1.0 if top else -1.0, 0.0], (len(p), 1))
    sgn = -1.0 if top else 1.0
    uv = np.stack([0.5 + p[:, 0] / (2 * r), 0.5 + sgn * p[:, 2] / (2 * r)], -1)
    return Surface(n, uv, np.tile([2.0 * r, 0.0, 0.0], (len(p), 1)), np.tile([0.0, 0.0, sgn * 2.0 * r], (len(p), 1)))


def _cap_root(o, d, y, r):
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (y - o[:, 1]) / d[:, 1]
    p = o + np.where(np.isfinite(t), t, 0.0)[:, None] * d
    return np.where((p[:, 0] ** 2 + p[:, 2] ** 2 <= r * r) & (d[:, 1] != 0), t, np.nan)


def _merge_surfaces(n: int, parts: np.ndarray, pieces: dict) -> Surface:
    out = Surface(np.zeros((n, 3)), np.zeros((n, 2)), np.zeros((n, 3)), np.zeros((n, 3)))
    for k, (m, s) in pieces.items():
        out.normal[m], out.uv[m], out.dpdu[m], out.dpdv[m] = s.normal, s.uv, s.dpdu, s.dpdv
    return out


class _AxialShape:
    """A shape of radius r and height h about the y axis, centred on the origin."""

    def __init__(self, radius: float, height: float):
        self.r, self.h = radius, height

    def bounds(self) -> np.ndarray:
        return np.array([[-self.r, -self.h / 2, -self.r], [self.r, self.h / 2, self.r]])


class Cylinder(_AxialShape):
    """Side x² + z² = r², |y| ≤ h/2 (part 0), top cap (1), bottom cap (2)."""

    def intersect(self, o, d, t_min, t_max):
        a = d[:, 0] ** 2 + d[:, 2] ** 2
        b = o[:, 0] * d[:, 0] + o[:, 2] * d[:, 2]
        c = o[:, 0] ** 2 + o[:, 2] ** 2 - self.r ** 2
        with np.errstate(invalid="ignore"):
            r1, r2 = _quadratic(a, b, c)
            side = []
            for root in (r1, r2):
                y = o[:, 1] + np.where(np.isfinite(root), root, 0.0) * d[:, 1]
                side.append(np.where((np.abs(y) <= self.h / 2) & (a > 0), root, np.nan))
        top = _cap_root(o, d, self.h / 2, self.r)
        bottom = _cap_root(o, d, -self.h / 2, self.r)
        t, k = _pick(side + [top, bottom], t_min, t_max)
        return t, np.array([0, 0, 1, 2])[k]

    def surface(self, p, part):
        pieces = {}
        m = part == 0
        if m.any():
            q = p[m]
            theta, s = _around(q)
            n = np.stack([np.sin(theta), np.zeros(len(q)), np.cos(theta)], -1)
            uv = np.stack([s, (q[:, 1] + self.h / 2) / self.h], -1)
            dpdu = TAU * self.r * np.stack([np.cos(theta), np.zeros(len(q)), -np.sin(theta)], -1)
            dpdv = np.tile([0.0, self.h, 0.0], (len(q), 1))
            pieces[0] = (m, Surface(n, uv, dpdu, dpdv))
        for k, top in ((1, True), (2, False)):
            m = part == k
            if m.any():
                pieces[k] = (m, _cap_surface(p[m], self.r, top))
        return _merge_surfaces(len(p), part, pieces)


class Cone(_AxialShape):
    """Apex at y = h/2, base of radius r at y = −h/2: side (part 0) and base cap (2)."""

    def intersect(self, o, d, t_min, t_max):
        k2 = (self.r / self.h) ** 2
        oY = self.h / 2 - o[:, 1]
        dY = -d[:, 1]
        a = d[:, 0] ** 2 + d[:, 2] ** 2 - k2 * dY * dY
        b = o[:, 0] * d[:, 0] + o[:, 2] * d[:, 2] - k2 * oY * dY
        c = o[:, 0] ** 2 + o[:, 2] ** 2 - k2 * oY * oY
        r1, r2 = _quadratic(a, b, c)
        side = []
        with np.errstate(invalid="ignore"):
            for root in (r1, r2):
                Y = oY + np.where(np.isfinite(root), root, 0.0) * dY
                side.append(np.where((Y >= 0) & (Y <= self.h), root, np.nan))
        bottom = _cap_root(o, d, -self.h / 2, self.r)
        t, k = _pick(side + [bottom], t_min, t_max)
        return t, np.array([0, 0, 2])[k]

    def surface(self, p, part):
        pieces = {}
        m = part == 0
        if m.any():
            q = p[m]
            theta, s = _around(q)
            L = np.hypot(self.h, self.r)
            st, ct = np.sin(theta), np.cos(theta)
            n = np.stack([st * self.h / L, np.full(len(q), self.r / L), ct * self.h / L], -1)
            rho = np.hypot(q[:, 0], q[:, 2])
            uv = np.stack([s, (q[:, 1] + self.h / 2) / self.h], -1)
            dpdu = TAU * np.stack([rho * ct, np.zeros(len(q)), -rho * st], -1)
            dpdv = np.stack([-self.r * st, np.full(len(q), self.h), -self.r * ct], -1)
            pieces[0] = (m, Surface(n, uv, dpdu, dpdv))
        m = part == 2
        if m.any():
            pieces[2] = (m, _cap_surface(p[m], self.r, False))
        return _merge_surfaces(len(p), part, pieces)


class Torus:
    """(|p|² + R² − r²)² = 4R²(x² + z²): the tube of radius r around the circle of radius R in xz.

    The quartic is solved by bracketing: f is sampled along the ray inside the
    bounding box at steps of at most r/8 (a ray cannot cross the tube between
    two samples except at grazing, silhouette incidence), the first sign change
    is bisected to float64 precision.
    """

    _CHUNK = 8192

    def __init__(self, radius: float, tube: float):
        self.R, self.r = radius, tube
        self._box = Box(2.0 * np.array([radius + tube, tube, radius + tube]))

    def bounds(self) -> np.ndarray:
        return self._box.bounds()

    def _f(self, p):
        s = np.einsum("...j,...j->...", p, p) + self.R ** 2 - self.r ** 2
        return s * s - 4.0 * self.R ** 2 * (p[..., 0] ** 2 + p[..., 2] ** 2)

    def intersect(self, o, d, t_min, t_max):
        n = len(o)
        t_out = np.full(n, np.inf)
        h = self._box.h
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (-h - o) / d
            t2 = (h - o) / d
        lo = np.where(d == 0, np.where(np.abs(o) <= h, -np.inf, np.inf), np.fmin(t1, t2)).max(1)
        hi = np.where(d == 0, np.where(np.abs(o) <= h, np.inf, -np.inf), np.fmax(t1, t2)).min(1)
        lo = np.maximum(lo, t_min)
        hi = np.minimum(hi, t_max)
        cand = np.nonzero(lo <= hi)[0]
        if len(cand) == 0:
            return t_out, np.zeros(n, dtype=np.int64)
        dn = np.linalg.norm(d, axis=1)
        span = float(np.max((hi[cand] - lo[cand]) * dn[cand]))
        steps = int(np.clip(np.ceil(span / (self.r / 8.0)), 16, 2048))
        u = np.linspace(0.0, 1.0, steps + 1)
        for start in range(0, len(cand), self._CHUNK):
            idx = cand[start:start + self._CHUNK]
            a, b = lo[idx], hi[idx]
            ts = a[:, None] + (b - a)[:, None] * u[None, :]
            f = self._f(o[idx, None, :] + ts[..., None] * d[idx, None, :])
            sign = np.signbit(f)
            change = sign[:, 1:] != sign[:, :1]
            has = change.any(1)
            if not has.any():
                continue
            j = np.argmax(change, axis=1)
            rows = np.nonzero(has)[0]
            ta = ts[rows, j[rows]]
            tb = ts[rows, j[rows] + 1]
            sa = sign[rows, 0]
            oo, dd = o[idx[rows]], d[idx[rows]]
            for _ in range(64):
                tm = 0.5 * (ta + tb)
                sm = np.signbit(self._f(oo + tm[:, None] * dd))
                same = sm == sa
                ta = np.where(same, tm, ta)
                tb = np.where(same, tb, tm)
            t_out[idx[rows]] = 0.5 * (ta + tb)
        return t_out, np.zeros(n, dtype=np.int64)

    def surface(self, p, part):
        theta, s = _around(p)
        rho = np.hypot(p[:, 0], p[:, 2])
        phi = np.arctan2(p[:, 1], rho - self.R)
        st, ct, sp, cp = np.sin(theta), np.cos(theta), np.sin(phi), np.cos(phi)
        n = np.stack([cp * st, sp, cp * ct], -1)
        t = np.mod(phi / TAU, 1.0)
        ring = self.R + self.r * cp
        dpdu = TAU * np.stack([ring * ct, np.zeros(len(p)), -ring * st], -1)
        dpdv = TAU * self.r * np.stack([-sp * st, cp, -sp * ct], -1)
        return Surface(n, np.stack([s, t], -1), dpdu, dpdv)
