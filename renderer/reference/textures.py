"""Texture values at exact (s, t): images with the spec's addressing, procedural kinds, bump.

Images: texel (c, r), c from the left and r from the bottom, covers
[c/C, (c+1)/C) × [r/R, (r+1)/R). ``mirror`` first folds each coordinate to
s' = 1 − |(s mod 2) − 1| and then addresses s' as ``clamp`` does (the
formula of docs/textures.md, the GL path's too). ``nearest`` reads the texel containing
the wrapped point; ``linear`` blends the four texels whose centres surround
it (OpenGL's rule, wrap applied to texel indices); ``mipmap`` is trilinear over
a pyramid of levels (each side halved, rounded down, down to 1×1; each
texel the bilinear sample of the level above at its centre, which for even
sides is the 2×2 box average), the level chosen from the exact screen footprint of the pixel
(ρ = the larger of |∂(s·C, t·R)/∂x| and |∂(s·C, t·R)/∂y| from ray
differentials, λ = log₂ ρ; λ ≤ 0 reads level 0 with ``linear``).

Procedural kinds and the bump height follow the project's shared
definitions (docs/textures.md): value noise with the fixed 32-bit hash, checker,
stripes and fake_sphere as the specification, h = strength · luminance by
central differences of one texel (images) or 1/(64·scale) (checker,
stripes, noise) or 1/512 (fake_sphere).
"""
from __future__ import annotations

import numpy as np

from ..encode import srgb_decode
from ..scene import TextureSource

LUMA = np.array([0.2126, 0.7152, 0.0722])


def fold_mirror(s: np.ndarray) -> np.ndarray:
    """`mirror`'s fold s' = 1 − |(s mod 2) − 1|; s' is then addressed as `clamp` addresses s."""
    return 1.0 - np.abs(np.mod(s, 2.0) - 1.0)


def _wrap_coord(s: np.ndarray, wrap: str) -> np.ndarray:
    """repeat or clamp (mirror is folded before, see `TextureSampler.value`)."""
    if wrap == "repeat":
        return s - np.floor(s)
    return np.clip(s, 0.0, 1.0)


def _wrap_index(i: np.ndarray, n: int, wrap: str) -> np.ndarray:
    if wrap == "repeat":
        return np.mod(i, n)
    return np.clip(i, 0, n - 1)


def _nearest(tex: np.ndarray, s, t, wrap):
    rows, cols = tex.shape[:2]
    c = np.minimum((_wrap_coord(s, wrap) * cols).astype(np.int64), cols - 1)
    r = np.minimum((_wrap_coord(t, wrap) * rows).astype(np.int64), rows - 1)
    return tex[r, c]


def _linear(tex: np.ndarray, s, t, wrap):
    rows, cols = tex.shape[:2]
    u = s * cols - 0.5
    v = t * rows - 0.5
    c0 = np.floor(u)
    r0 = np.floor(v)
    fu = (u - c0)[:, None]
    fv = (v - r0)[:, None]
    c0 = c0.astype(np.int64)
    r0 = r0.astype(np.int64)
    ca, cb = _wrap_index(c0, cols, wrap), _wrap_index(c0 + 1, cols, wrap)
    ra, rb = _wrap_index(r0, rows, wrap), _wrap_index(r0 + 1, rows, wrap)
    top = tex[ra, ca] * (1 - fu) + tex[ra, cb] * fu
    bot = tex[rb, ca] * (1 - fu) + tex[rb, cb] * fu
    return top * (1 - fv) + bot * fv


def _halve(a: np.ndarray, axis: int) -> np.ndarray:
    """Level k+1 along one axis: size ⌊n/2⌋ (at least 1), each texel the bilinear sample of level k at its
    centre, as a linear-filtered blit of the level above does (how Mesa builds mipmaps). Even sizes give
    the 2×2 box average; odd ones weigh the neighbours by where the centre falls."""
    n = a.shape[axis]
    m = max(n // 2, 1)
    x = (np.arange(m) + 0.5) * (n / m) - 0.5
    i0 = np.clip(np.floor(x).astype(np.int64), 0, n - 1)
    i1 = np.minimum(i0 + 1, n - 1)
    f = (x - np.floor(x)).reshape([-1 if k == axis else 1 for k in range(a.ndim)])
    return np.take(a, i0, axis=axis) * (1.0 - f) + np.take(a, i1, axis=axis) * f


def mip_pyramid(tex: np.ndarray) -> list[np.ndarray]:
    """Levels of halved sides (`_halve`, rows then columns), level 0 first, down to 1×1."""
    levels = [tex]
    while levels[-1].shape[0] > 1 or levels[-1].shape[1] > 1:
        levels.append(_halve(_halve(levels[-1], 0), 1))
    return levels


class TextureSampler:
    """Values of one TextureSource at lookup points; images as float RGB in [0, 1].

    `decode_srgb`: colour textures under `output.encoding = "srgb"` (never bump heights).
    """

    def __init__(self, src: TextureSource, decode_srgb: bool = False, keep_alpha: bool = False):
        self.src = src
        self.repeat = np.asarray(src.repeat, dtype=np.float64)
        self.offset = np.asarray(src.offset, dtype=np.float64)
        self.proc = src.procedural
        self.levels = None
        self.alpha = None          # (rows, cols, 1) stored alpha / 255 at full resolution, for a cut-out
        if src.image is not None:
            if getattr(src, "alpha_cutoff", None) is not None:
                self.alpha = src.pixels[..., 3:].astype(np.float64) / 255.0
            tex = src.pixels[..., :3].astype(np.float64) / 255.0
            if decode_srgb:
                tex = srgb_decode(tex)     # the spec's curve (renderer.encode), as the GPU's sRGB texture decodes
            if keep_alpha:                 # a blended object's α: filtered with the colour, never decoded
                tex = np.concatenate([tex, src.pixels[..., 3:].astype(np.float64) / 255.0], axis=-1)
            self.levels = mip_pyramid(tex) if src.filter == "mipmap" else [tex]
        # Piecewise constant: point sampling resolves its jumps only to the coordinates' precision.
        self.discontinuous = (src.filter == "nearest") if src.image is not None \
            else self.proc.kind in ("checker", "stripes", "fake_sphere")

    def lookup(self, uv: np.ndarray) -> np.ndarray:
        """(s, t) = offset + repeat ⊙ uv, shape (n, 2)."""
        return self.offset + self.repeat * uv

    def delta(self) -> tuple[float, float]:
        """The central-difference steps (δs, δt) of the bump height."""
        if self.levels is not None:
            rows, cols = self.levels[0].shape[:2]
            return 1.0 / cols, 1.0 / rows
        if self.proc.kind == "fake_sphere":
            return 1.0 / 512, 1.0 / 512
        d = 1.0 / (64.0 * self.proc.scale)
        return d, d

    def value(self, st: np.ndarray, footprint: np.ndarray | None = None) -> np.ndarray:
        """RGB (n, 3) at lookup points st (n, 2). footprint: ρ per point (mipmap only)."""
        return self._sample(st, footprint)[:, :3]

    def blend_alpha(self, st: np.ndarray, footprint: np.ndarray | None = None) -> np.ndarray:
        """The image's alpha (n,) filtered as its colour is (`keep_alpha` samplers): a blended object's α."""
        return self._sample(st, footprint)[:, 3]

    def _sample(self, st: np.ndarray, footprint: np.ndarray | None) -> np.ndarray:
        s, t = st[:, 0], st[:, 1]
        if self.levels is None:
            return procedural(self.proc, s, t)
        wrap = self.src.wrap
        if wrap == "mirror":
            s, t, wrap = fold_mirror(s), fold_mirror(t), "clamp"
        if self.src.filter == "nearest":
            return _nearest(self.levels[0], s, t, wrap)
        if self.src.filter == "linear" or footprint is None:
            return _linear(self.levels[0], s, t, wrap)
        lam = np.log2(np.maximum(footprint, 1e-300))
        out = _linear(self.levels[0], s, t, wrap)
        mini = lam > 0
        if mini.any():
            top = len(self.levels) - 1
            lm = np.minimum(lam[mini], top)
            k0 = np.floor(lm).astype(np.int64)
            fr = (lm - k0)[:, None]
            sm, tm = s[mini], t[mini]
            res = np.zeros((len(sm), out.shape[1]))
            for k in np.unique(k0):
                sel = k0 == k
                a = _linear(self.levels[k], sm[sel], tm[sel], wrap)
                b = _linear(self.levels[min(k + 1, top)], sm[sel], tm[sel], wrap)
                res[sel] = a * (1 - fr[sel]) + b * fr[sel]
            out[mini] = res
        return out

    def alpha_value(self, st: np.ndarray) -> np.ndarray:
        """The image's alpha (n,) at lookup points st (n, 2), at full resolution with the texture's
        addressing and filter (`mipmap` reads level 0 linearly): what a cut-out tests."""
        s, t = st[:, 0], st[:, 1]
        wrap = self.src.wrap
        if wrap == "mirror":
            s, t, wrap = fold_mirror(s), fold_mirror(t), "clamp"
        sample = _nearest if self.src.filter == "nearest" else _linear
        return sample(self.alpha, s, t, wrap)[:, 0]

    def cells(self, st: np.ndarray) -> np.ndarray | None:
        """Which constant piece of a discontinuous texture each point st (n, 2) lies in, (n,) int64.

        None for continuous ones (linear and mipmap images, noise).
        """
        if not self.discontinuous:
            return None
        s, t = st[:, 0], st[:, 1]
        if self.levels is not None:
            wrap = self.src.wrap
            if wrap == "mirror":
                s, t, wrap = fold_mirror(s), fold_mirror(t), "clamp"
            rows, cols = self.levels[0].shape[:2]
            c = np.minimum((_wrap_coord(s, wrap) * cols).astype(np.int64), cols - 1)
            r = np.minimum((_wrap_coord(t, wrap) * rows).astype(np.int64), rows - 1)
            return r * cols + c
        kind = self.proc.kind
        if kind == "checker":
            return ((np.floor(s * self.proc.scale) + np.floor(t * self.proc.scale)) % 2).astype(np.int64)
        if kind == "stripes":
            return (np.floor(s * self.proc.scale) % 2).astype(np.int64)
        return (np.hypot(s - 0.5, t - 0.5) < 0.3).astype(np.int64)

    def height(self, st: np.ndarray, strength: float, footprint=None) -> np.ndarray:
        """h = strength · luminance at st, shape (n,)."""
        return strength * (self.value(st, footprint) @ LUMA)

    def height_gradient(self, st: np.ndarray, strength: float, footprint=None) -> tuple[np.ndarray, np.ndarray]:
        """(h_s, h_t) by central differences, each (n,)."""
        ds, dt = self.delta()
        es, et = np.array([ds, 0.0]), np.array([0.0, dt])
        hs = (self.height(st + es, strength, footprint) - self.height(st - es, strength, footprint)) / (2 * ds)
        ht = (self.height(st + et, strength, footprint) - self.height(st - et, strength, footprint)) / (2 * dt)
        return hs, ht


def noise_hash(i: np.ndarray, j: np.ndarray, seed: int) -> np.ndarray:
    """The shared 32-bit lattice hash, as uint32 (wrapping arithmetic)."""
    with np.errstate(over="ignore"):
        h = (i.astype(np.int64).astype(np.uint32) * np.uint32(0x8DA6B343)) \
            ^ (j.astype(np.int64).astype(np.uint32) * np.uint32(0xD8163841)) \
            ^ (np.uint32(seed) * np.uint32(0xCB1AB31F))
        h ^= h >> np.uint32(16)
        h *= np.uint32(0x7FEB352D)
        h ^= h >> np.uint32(15)
        h *= np.uint32(0x846CA68B)
        h ^= h >> np.uint32(16)
    return h


def value_noise(x: np.ndarray, y: np.ndarray, seed: int) -> np.ndarray:
    """Bilinear blend of lattice values with the weight t²(3 − 2t); (n,) in [0, 1)."""
    fi, fj = np.floor(x), np.floor(y)
    fx, fy = x - fi, y - fj
    # 32-bit signed lattice indices, saturating where |x| reaches 2³¹ (as the shared definition).
    i = np.clip(fi, -2.0 ** 31, 2.0 ** 31 - 1).astype(np.int64).astype(np.int32)
    j = np.clip(fj, -2.0 ** 31, 2.0 ** 31 - 1).astype(np.int64).astype(np.int32)

    def n(a, b):
        return (noise_hash(a, b, seed) >> np.uint32(8)).astype(np.float64) / 16777216.0

    wx = fx * fx * (3 - 2 * fx)
    wy = fy * fy * (3 - 2 * fy)
    i1 = (i.astype(np.int64) + 1).astype(np.int32)
    j1 = (j.astype(np.int64) + 1).astype(np.int32)
    a = n(i, j) * (1 - wx) + n(i1, j) * wx
    b = n(i, j1) * (1 - wx) + n(i1, j1) * wx
    return a * (1 - wy) + b * wy


def procedural(proc, s: np.ndarray, t: np.ndarray) -> np.ndarray:
    """RGB (n, 3) of a procedural texture at (s, t)."""
    c0 = np.asarray(proc.colors[0], dtype=np.float64)
    c1 = np.asarray(proc.colors[1], dtype=np.float64)
    if proc.kind == "checker":
        even = (np.floor(s * proc.scale) + np.floor(t * proc.scale)) % 2 == 0
        return np.where(even[:, None], c0, c1)
    if proc.kind == "stripes":
        even = np.floor(s * proc.scale) % 2 == 0
        return np.where(even[:, None], c0, c1)
    if proc.kind == "fake_sphere":
        r = np.hypot(s - 0.5, t - 0.5)
        g = np.where(r < 0.3, 1.0 - r / 0.3, 0.2)
        return np.repeat(g[:, None], 3, axis=1)
    v = value_noise(s * proc.scale, t * proc.scale, proc.seed)[:, None]
    return c1 + v * (c0 - c1)


def bump_normal(m: np.ndarray, ps: np.ndarray, pt: np.ndarray, hs: np.ndarray, ht: np.ndarray) -> np.ndarray:
    """Blinn's perturbation m' = normalize(m + ((m × P_t)·h_s − (m × P_s)·h_t) / |P_s × P_t|).

    m: unit normals (n, 3); ps, pt: world ∂P/∂s, ∂P/∂t (n, 3); hs, ht: (n,).
    Where P_s × P_t vanishes the normal is left unperturbed.
    """
    area = np.linalg.norm(np.cross(ps, pt), axis=1)
    ok = area > 0
    inv = np.where(ok, 1.0 / np.where(ok, area, 1.0), 0.0)[:, None]
    d = (np.cross(m, pt) * hs[:, None] - np.cross(m, ps) * ht[:, None]) * inv
    out = m + d
    n = np.linalg.norm(out, axis=1, keepdims=True)
    good = ok & (n[:, 0] > 0) & np.isfinite(n[:, 0])
    return np.where(good[:, None], out / np.where(n > 0, n, 1.0), m)


def normal_map_normal(m: np.ndarray, ps: np.ndarray, pt: np.ndarray, rgb: np.ndarray, strength: float) -> np.ndarray:
    """The normal a tangent-space normal map gives: normalize(n_s·T + n_t·B + n_z·m).

    n = (2·rgb − 1) ⊙ (strength, strength, 1); T: P_s made orthogonal to m; B = ±(m × T), its sign
    that of (P_s × P_t)·m. m: unit normals (n, 3); ps, pt (n, 3): world vectors along ∂P/∂s, ∂P/∂t
    (their lengths do not matter); rgb (n, 3): the map's stored values in [0, 1]. Where P_s has no
    component across m (or vanishes) the normal is left unperturbed.
    """
    n = (2.0 * rgb - 1.0) * np.array([strength, strength, 1.0])
    t = ps - m * np.einsum("ij,ij->i", m, ps)[:, None]
    length = np.linalg.norm(t, axis=1)
    scale = np.maximum(np.abs(ps).max(axis=1), 1e-300)
    ok = length > 1e-6 * scale
    t = t / np.where(ok, length, 1.0)[:, None]
    hand = np.where(np.einsum("ij,ij->i", np.cross(ps, pt), m) < 0, -1.0, 1.0)
    b = hand[:, None] * np.cross(m, t)
    out = n[:, :1] * t + n[:, 1:2] * b + n[:, 2:] * m
    size = np.linalg.norm(out, axis=1, keepdims=True)
    good = ok & (size[:, 0] > 0) & np.isfinite(size[:, 0])
    return np.where(good[:, None], out / np.where(size > 0, size, 1.0), m)
