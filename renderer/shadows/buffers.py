"""Shadow buffers: each shadowed light's depth buffer fitted to its casters and receivers, and the bias.

Matrices take camera-relative world positions (world minus eye), like the
main pass, so that far-away scenes keep float32 precision. Nothing here
touches GL: `renderer.passes.shadow_pass` draws these setups.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Optional

import numpy as np

from ..projections import orthographic, perspective, view
from ..scene import DirectionalLight, PointLight, Scene, SpotLight
from ..vectors import cross3, unit

# The widest half-angle a single perspective shadow buffer covers; the rest of a
# wider spot cone (cutoff up to 90°) is treated as unshadowed.
MAX_SPOT_HALF_ANGLE = 85.0
# Normal offset of the lookup point in shadow-map texels (times sin θ, see `bias_params`).
NORMAL_OFFSET_TEXELS = 1.0
# Slope-scaled depth offset of the casters in the depth pass (glPolygonOffset factor, units).
POLYGON_OFFSET = (1.5, 4.0)

# Cube faces of a point light's shadow atlas: (forward, up); face f sits at tile
# (f % 3, f // 3) of a 3 × 2 atlas. The shaders' CUBE_FORWARD / CUBE_UP are generated from it
# (`gpu.shader_source.SPEC_DEFINES`).
CUBE_FACES = (
    ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ((-1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
)
# Each face's view rotation (3, 3), rows right, up, back: the same for every point light.
_CUBE_ROTATIONS = tuple(np.stack([cross3(fw, up), np.asarray(up), -np.asarray(fw)]) for fw, up in CUBE_FACES)
for _rot in _CUBE_ROTATIONS:
    _rot.flags.writeable = False          # shared by every buffer fitted


def _basis(forward: np.ndarray) -> np.ndarray:
    """(3, 3) rows right, up, back of a view looking along unit `forward`."""
    up = np.array([0.0, 1.0, 0.0]) if abs(forward[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    r = cross3(forward, up)
    r /= np.linalg.norm(r)
    return np.stack([r, cross3(r, forward), -forward])


def _span(lo: float, hi: float) -> tuple[float, float]:
    """(lo, hi) widened to a positive width relative to their magnitude."""
    w = max(hi - lo, 1e-6 * max(abs(lo), abs(hi)), 1e-30)
    mid = 0.5 * (lo + hi)
    return mid - 0.5 * w, mid + 0.5 * w


def _box_distance(p: np.ndarray, corners: list) -> float:
    """The least distance from p to the axis-aligned hulls of boxes `corners` (each (8, 3))."""
    c = np.asarray(corners)
    lo, hi = c.min(1), c.max(1)
    return float(np.linalg.norm(np.clip(p, lo, hi) - p, axis=1).min())


@dataclasses.dataclass
class MapSetup:
    """One shadowed light's buffer: where to draw and how the shader reads it.

    faces: list of (viewport (x, y, w, h), view_proj (4, 4) camera-relative world → clip).
    """
    kind: str                       # dir | point | spot
    size: tuple[int, int]           # texture width, height
    faces: list
    light: np.ndarray               # (4,) camera-relative position (w = 1) or unit vector to the light (w = 0)
    texel_scale: float              # world size of a texel per unit of clip w (point: per unit face depth)
    tile: int                       # texels per side of one face
    depth_range: tuple[float, float]  # near, far (used by point lights)

    @property
    def matrix(self) -> np.ndarray:
        """The lookup matrix of a single-face buffer (identity for a point light's atlas)."""
        return self.faces[0][1] if self.kind != "point" else np.eye(4)

    @property
    def depth_axis(self) -> np.ndarray:
        """(3,) unit depth axis of a single-face buffer: the direction of its matrix's clip-w row.

        The row is zero across an orthographic (directional) buffer, whose depth
        axis is the light direction itself (towards the light, as `light`).
        A point light's axis depends on the face, so the shader picks it.
        """
        if self.kind == "point":
            return np.zeros(3)
        row = self.matrix[3, :3]
        return unit(row) if np.abs(row).max() > 0 else unit(self.light[:3])


def fit_directional(light: DirectionalLight, eye: np.ndarray, casters: list, receivers: list,
                    size: int, drawn: Optional[list] = None) -> MapSetup:
    """Orthographic buffer fitted tightly to casters ∩ receivers across and to their depth range.

    casters, receivers: lists of world (8, 3) corner arrays; drawn: those of
    the casters the depth pass will draw (default: all), whose window of the
    fitted grid is the buffer.
    """
    f = unit(light.direction)
    rot = _basis(f)
    rel_c = np.concatenate(casters) - eye
    rel_r = np.concatenate(receivers) - eye if receivers else rel_c
    lc, lr = rel_c @ rot.T, rel_r @ rot.T            # x, y across; −z = depth along travel
    x0, x1 = max(lc[:, 0].min(), lr[:, 0].min()), min(lc[:, 0].max(), lr[:, 0].max())
    y0, y1 = max(lc[:, 1].min(), lr[:, 1].min()), min(lc[:, 1].max(), lr[:, 1].max())
    if x0 >= x1 or y0 >= y1:   # no caster can reach a receiver: any valid frame will do
        x0, x1, y0, y1 = lr[:, 0].min(), lr[:, 0].max(), lr[:, 1].min(), lr[:, 1].max()
    # A margin of one texel keeps the outermost caster texels inside the buffer.
    mx, my = (x1 - x0) / size, (y1 - y0) / size
    x0, x1 = _span(x0 - mx, x1 + mx)
    y0, y1 = _span(y0 - my, y1 + my)
    z0, z1 = -lc[:, 2].max(), -lr[:, 2].min()
    z0, z1 = min(z0, z1), max(z0, z1)
    dz = (z1 - z0) * 1e-3
    z0, z1 = _span(z0 - dz, z1 + dz)
    texel = max(x1 - x0, y1 - y0) / size
    xy = (np.concatenate(drawn) - eye) @ rot[:2].T if drawn is not None else lc[:, :2]
    (x0, x1, y0, y1), side = _caster_window((x0, x1, y0, y1), size, xy)
    vp = orthographic(x0, x1, y0, y1, z0, z1) @ view(rot, np.zeros(3))
    return MapSetup("dir", (side, side), [((0, 0, side, side), vp)], np.append(-f, 0.0),
                    texel, side, (z0, z1))


def fit_spot(light: SpotLight, eye: np.ndarray, casters: list, receivers: list, size: int,
             drawn: Optional[list] = None) -> MapSetup:
    """Perspective buffer along the spot's axis, fitted to its cone ∩ the receivers and to their depths.

    drawn: the corner arrays of the casters the depth pass will draw (default:
    all of `casters`); the buffer is the window of the fitted grid they reach.
    """
    f = unit(light.direction)
    rot = _basis(f)
    pos = np.asarray(light.position, dtype=np.float64)
    tc = math.tan(math.radians(min(light.cutoff, MAX_SPOT_HALF_ANGLE)))
    l, r, b, t = -tc, tc, -tc, tc
    if receivers:
        v = (np.concatenate(receivers) - pos) @ rot.T
        depth = -v[:, 2]
        if depth.min() > 0:
            tx, ty = v[:, 0] / depth, v[:, 1] / depth
            l, r = max(l, tx.min()), min(r, tx.max())
            b, t = max(b, ty.min()), min(t, ty.max())
            if l >= r or b >= t:
                l, r, b, t = -tc, tc, -tc, tc
        far = float(depth.max()) * (1.0 + 1e-3)
    else:
        far = 1.0
    # One texel of margin on each side.
    ml, mb = (r - l) / size, (t - b) / size
    l, r = _span(l - ml, r + ml)
    b, t = _span(b - mb, t + mb)
    if far <= 0:
        far = 1.0
    cos_corner = 1.0 / math.sqrt(1.0 + max(l * l, r * r) + max(b * b, t * t))
    nearest = _box_distance(pos, casters) * cos_corner * (1.0 - 1e-3)
    near = max(nearest, far * 1e-4)
    if near >= far:
        near = far * 0.5
    texel = max(r - l, t - b) / size
    v = (np.concatenate(drawn if drawn is not None else casters) - pos) @ rot.T
    depth = -v[:, 2]
    xy = v[:, :2] / depth[:, None] if depth.min() > 0 else None
    (l, r, b, t), side = _caster_window((l, r, b, t), size, xy)
    vp = perspective(l, r, b, t, near, far) @ view(rot, pos - eye)
    return MapSetup("spot", (side, side), [((0, 0, side, side), vp)], np.append(pos - eye, 1.0),
                    texel, side, (near, far))


# Window sides are multiples of this many texels, so that a moving caster reuses its buffer.
WINDOW_STEP = 64


def _caster_window(extent: tuple, size: int, xy: Optional[np.ndarray]) -> tuple[tuple, int]:
    """The square part of a buffer's texel grid that the drawn casters can reach.

    extent: (l, r, b, t) of the full `size`² buffer in its projection's
    across coordinates (tangents for a perspective buffer, view units for an
    orthographic one); xy: (N, 2) the drawn casters' box corners in the same
    coordinates, or None when a corner lies behind a perspective buffer's eye.
    Returns the window's extents, on the same grid (texel for texel the same
    depths as the full buffer), and its side in texels. Outside the window no
    caster projects, so every lookup there is lit, which is what the full
    buffer's cleared texels would have answered: the buffer is cleared and
    stored only where a caster can be. The window keeps a margin of two
    texels (the bilinear comparison footprint) and is the full buffer when
    xy is None or the window would not be smaller.
    """
    l, r, b, t = extent
    if xy is None:
        return extent, size
    tx, ty = xy[:, 0], xy[:, 1]
    dx, dy = (r - l) / size, (t - b) / size
    i0 = max(math.floor((tx.min() - l) / dx) - 2, 0)
    i1 = min(math.ceil((tx.max() - l) / dx) + 2, size)
    j0 = max(math.floor((ty.min() - b) / dy) - 2, 0)
    j1 = min(math.ceil((ty.max() - b) / dy) + 2, size)
    if i1 <= i0 or j1 <= j0:                 # the casters are outside the cone: nothing is shadowed
        i0, i1, j0, j1 = 0, 1, 0, 1
    side = -(-max(i1 - i0, j1 - j0) // WINDOW_STEP) * WINDOW_STEP
    if side >= size:
        return extent, size
    # Centre the square on the casters' texels; it may reach past the full buffer (same grid).
    i0 -= (side - (i1 - i0)) // 2
    j0 -= (side - (j1 - j0)) // 2
    return (l + i0 * dx, l + (i0 + side) * dx, b + j0 * dy, b + (j0 + side) * dy), side


def fit_point(light: PointLight, eye: np.ndarray, casters: list, receivers: list, size: int,
              max_texture_size: int) -> MapSetup:
    """Six 90° faces in a 3 × 2 atlas; depth range from the nearest caster to the farthest receiver.

    The face size is `size`, bounded by the device's texture size / 3 (a
    documented physical limit).
    """
    tile = max(1, min(size, max_texture_size // 3))
    pos = np.asarray(light.position, dtype=np.float64)
    pts = np.concatenate(receivers) if receivers else np.concatenate(casters)
    far = float(np.linalg.norm(pts - pos, axis=1).max()) * (1.0 + 1e-3)
    if not far > 0:
        far = 1.0
    # Within a 90° face a point's depth is at least its distance / √3.
    nearest = _box_distance(pos, casters) / math.sqrt(3.0) * (1.0 - 1e-3)
    near = max(nearest, far * 1e-4)
    proj = perspective(-1.0, 1.0, -1.0, 1.0, near, far)
    faces = []
    for i, rot in enumerate(_CUBE_ROTATIONS):
        faces.append((((i % 3) * tile, (i // 3) * tile, tile, tile), proj @ view(rot, pos - eye)))
    return MapSetup("point", (3 * tile, 2 * tile), faces, np.append(pos - eye, 1.0), 2.0 / tile, tile,
                    (near, far))


def bias_params(scene: Scene) -> tuple[float, float]:
    """(normal offset in texels, explicit bias in scene units or −1 for automatic).

    Automatic: the caster depths get a slope-scaled offset (`POLYGON_OFFSET`)
    and the lookup point moves off the surface along its geometric normal by
    (1 + pcf radius) · texel · sin θ (θ between normal and light), which keeps
    every PCF tap above the surface's own depth whatever the scene's scale.
    Explicit: the lookup point moves `bias` scene units towards the light, and
    nothing else is offset.
    """
    sh = scene.shadows
    if sh.bias is not None:
        return 0.0, float(sh.bias)
    radius = sh.pcf_radius if sh.filter == "pcf" else 0.0
    return NORMAL_OFFSET_TEXELS * (1.0 + radius), -1.0
