"""Shadow geometry in float64: who takes part, light-space fits, bias and the planar projection.

Nothing here touches GL; the passes in `renderer.passes.shadow_pass` and
`renderer.passes.planar_pass` turn these numbers into draws.

* A light is *shadowed* when it has `cast_shadows`, the technique is not
  `none` and at least one object casts. Shadowed lights come first in each
  type's array of the `Lights` block (`lights_block.grouped_lights`), so a
  shader tests lights ``i < NUM_<TYPE>_LIGHT_SHADOWS``; the global shadow
  index k runs over the directional, then point, then spot shadowed lights.
* Matrices take camera-relative world positions (world minus eye), like the
  main pass, so that far-away scenes keep float32 precision.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Optional

import numpy as np

from .lights_block import grouped_lights
from .scene import DirectionalLight, PointLight, Scene, SpotLight

# The widest half-angle a single perspective shadow buffer covers; the rest of a
# wider spot cone (cutoff up to 90°) is treated as unshadowed.
MAX_SPOT_HALF_ANGLE = 85.0
# Normal offset of the lookup point in shadow-map texels (times sin θ, see `bias_params`).
NORMAL_OFFSET_TEXELS = 1.0
# Slope-scaled depth offset of the casters in the depth pass (glPolygonOffset factor, units).
POLYGON_OFFSET = (1.5, 4.0)

# Cube faces of a point light's shadow atlas: (forward, up); face f sits at tile
# (f % 3, f // 3) of a 3 × 2 atlas. shaders/chunks/shadowmap_pars_fragment.glsl holds the same table.
CUBE_FACES = (
    ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ((-1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
)


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    v = v / np.abs(v).max()
    return v / np.linalg.norm(v)


def _basis(forward: np.ndarray) -> np.ndarray:
    """(3, 3) rows right, up, back of a view looking along unit `forward`."""
    up = np.array([0.0, 1.0, 0.0]) if abs(forward[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    r = np.cross(forward, up)
    r /= np.linalg.norm(r)
    return np.stack([r, np.cross(r, forward), -forward])


def _span(lo: float, hi: float) -> tuple[float, float]:
    """(lo, hi) widened to a positive width relative to their magnitude."""
    w = max(hi - lo, 1e-6 * max(abs(lo), abs(hi)), 1e-30)
    mid = 0.5 * (lo + hi)
    return mid - 0.5 * w, mid + 0.5 * w


# ---------------------------------------------------------------------------- who takes part
def shadows_active(scene: Scene) -> bool:
    return scene.shadows.technique != "none" and any(o.cast_shadows for o in scene.objects)


def shadowed_lights(scene: Scene) -> tuple[list, list, list]:
    """(directional, point, spot) shadowed lights, in the order of the shader's arrays."""
    if not shadows_active(scene):
        return [], [], []
    return tuple([l for l in group if l.cast_shadows] for group in grouped_lights(scene))


def planar_receiver(obj, plane) -> bool:
    """Whether `obj`'s whole surface lies in the plane (a `plane` shape or a flat mesh there).

    These objects are the receivers of `planar` shadows; they never cast onto
    their own plane.
    """
    n = _unit(plane.normal)
    p0 = np.asarray(plane.point, dtype=np.float64)
    m = obj.transform.to_matrix()
    if obj.shape == "plane":
        sx, sz = obj.size
        local = np.array([[x, 0.0, z] for x in (-sx / 2, sx / 2) for z in (-sz / 2, sz / 2)])
    elif obj.shape == "mesh":
        local = obj.arrays[0]
    else:
        return False
    world = local @ m[:3, :3].T + m[:3, 3]
    diag = float(np.linalg.norm(world.max(0) - world.min(0)))
    tol = 1e-6 * (diag + float(np.linalg.norm(world.mean(0))) + float(np.linalg.norm(p0)))
    return bool(np.all(np.abs((world - p0) @ n) <= tol))


def shadow_features(scene: Scene, obj, lit: bool, in_buffer: bool) -> dict:
    """The shadow fields of `Features` for one object.

    `lit`: the object's program computes direct terms or shows the shadow layer.
    `in_buffer`: some light's depth pass draws the object (`buffered_objects`).
    Counts are zero (no shadow code) for objects that do not receive. The
    automatic normal offset (`shadow_offset` "normal") is compiled in only for
    an object that can shadow itself, i.e. one in a buffer: elsewhere the
    lookup is the exact surface point. An explicit bias applies to every
    receiver ("explicit").
    """
    none = {"num_dir_light_shadows": 0, "num_point_light_shadows": 0, "num_spot_light_shadows": 0,
            "shadow_technique": None, "shadow_filter": None, "shadow_offset": None}
    if not lit or not obj.receive_shadows:
        return none
    dirs, points, spots = shadowed_lights(scene)
    if not (dirs or points or spots):
        return none
    technique = scene.shadows.technique
    if technique == "planar" and not planar_receiver(obj, scene.shadows.plane):
        return none
    return {"num_dir_light_shadows": len(dirs), "num_point_light_shadows": len(points),
            "num_spot_light_shadows": len(spots), "shadow_technique": technique,
            "shadow_filter": scene.shadows.filter if technique == "map" else None,
            "shadow_offset": _offset_kind(scene, technique, in_buffer)}


def _offset_kind(scene: Scene, technique: str, in_buffer: bool) -> Optional[str]:
    if technique != "map":
        return None
    if scene.shadows.bias is not None:
        return "explicit"
    return "normal" if in_buffer else None


def _light_side(light, point: np.ndarray, normal: np.ndarray) -> float:
    """Signed measure of which side of the plane (point, normal) the light is on (0: in the plane)."""
    if isinstance(light, DirectionalLight):
        return float(-_unit(light.direction) @ normal)
    return float((np.asarray(light.position, dtype=np.float64) - point) @ normal)


def plane_can_occlude(plane_obj, light, others: list) -> bool:
    """Whether the flat `plane` object can hide any point of the boxes `others` from `light`.

    others: world (8, 3) corner arrays of the other objects that receive
    shadows. A flat surface never shadows itself, and it can hide a point
    only when the point and the light lie strictly on opposite sides of its
    plane (the ray between them must cross it). A ground plane under the
    objects it carries therefore takes no part in the depth pass; leaving it
    out of the buffer changes no pixel, since it would only ever write
    depths nothing behind it reads.
    """
    m = plane_obj.transform.to_matrix()
    normal = np.cross(m[:3, 2], m[:3, 0])         # local +y after the linear part (local y = 0 plane)
    length = float(np.linalg.norm(normal))
    if not length > 0 or not np.all(np.isfinite(normal)):
        return True
    normal /= length
    point = m[:3, 3]
    side = _light_side(light, point, normal)
    if side == 0.0:
        return False                               # edge-on: every ray meets the plane only at the light
    if not others:
        return False
    pts = np.vstack(others)
    extent = float(np.abs(pts - point).max())
    depth = (pts - point) @ normal * math.copysign(1.0, side)
    # Points within rounding of the plane (an object resting on it) are on the light's side.
    return bool(depth.min() < -1e-9 * max(extent, 1e-300))


def buffered_objects(scene: Scene, worlds: Optional[list] = None) -> list[frozenset[int]]:
    """Per shadowed light (global shadow index k), the indices of the objects its depth pass draws.

    The casting objects less those that can shadow no receiver from that light
    (`occluding_casters`), judged on the exact shapes' bounds, so that the
    program features (`shadow_features`) and the depth pass agree. worlds: the
    objects' (4, 4) model matrices, when the caller has them.
    """
    from .geometry import box_corners, shape_bounds
    lights = [l for group in shadowed_lights(scene) for l in group]
    if not lights or scene.shadows.technique != "map":
        return [frozenset() for _ in lights]
    cast = [i for i, o in enumerate(scene.objects) if o.cast_shadows]
    if not any(scene.objects[i].shape == "plane" for i in cast):
        return [frozenset(cast) for _ in lights]          # only planes are ever left out
    if worlds is None:
        worlds = [o.transform.to_matrix() for o in scene.objects]
    part = [i for i, o in enumerate(scene.objects) if o.cast_shadows or o.receive_shadows]
    boxes = box_corners(np.stack([shape_bounds(scene.objects[i]) for i in part]),
                        np.stack([worlds[i] for i in part]))
    corners = dict(zip(part, boxes))
    casters = [(scene.objects[i], corners[i]) for i in cast]
    receivers = [(o, corners[i]) for i, o in enumerate(scene.objects) if o.receive_shadows]
    return [frozenset(cast[j] for j in occluding_casters(l, casters, receivers)) for l in lights]


def occluding_casters(light, casters: list, receivers: list) -> list[int]:
    """Indices into `casters` of those that can shadow a receiver from `light`.

    casters, receivers: lists of (object, world (8, 3) corners); an object may
    be in both. Only flat `plane` casters are ever left out (`plane_can_occlude`);
    when every caster would be, all are kept, so each shadowed light's buffer
    still has something to fit to.
    """
    keep = []
    for i, (obj, _) in enumerate(casters):
        if obj.shape == "plane":
            others = [b for o, b in receivers if o is not obj]
            if not plane_can_occlude(obj, light, others):
                continue
        keep.append(i)
    return keep or list(range(len(casters)))


# ---------------------------------------------------------------------------- projections
def perspective(l: float, r: float, b: float, t: float, near: float, far: float) -> np.ndarray:
    """(4, 4) frustum with extents given as tangents (at unit depth)."""
    m = np.zeros((4, 4))
    m[0, 0] = 2.0 / (r - l)
    m[0, 2] = (r + l) / (r - l)
    m[1, 1] = 2.0 / (t - b)
    m[1, 2] = (t + b) / (t - b)
    m[2, 2] = -(far + near) / (far - near)
    m[2, 3] = -2.0 * far * near / (far - near)
    m[3, 2] = -1.0
    return m


def orthographic(x0: float, x1: float, y0: float, y1: float, z0: float, z1: float) -> np.ndarray:
    """(4, 4) mapping view x∈[x0,x1], y∈[y0,y1] and depth (−z) ∈ [z0, z1] to the clip cube."""
    m = np.eye(4)
    m[0, 0], m[0, 3] = 2.0 / (x1 - x0), -(x1 + x0) / (x1 - x0)
    m[1, 1], m[1, 3] = 2.0 / (y1 - y0), -(y1 + y0) / (y1 - y0)
    m[2, 2], m[2, 3] = -2.0 / (z1 - z0), -(z1 + z0) / (z1 - z0)
    return m


def _view(rotation: np.ndarray, origin_rel: np.ndarray) -> np.ndarray:
    """(4, 4) camera-relative world → a view with axes `rotation` at camera-relative `origin_rel`."""
    v = np.eye(4)
    v[:3, :3] = rotation
    v[:3, 3] = -rotation @ origin_rel
    return v


def _box_distance(p: np.ndarray, corners: np.ndarray) -> float:
    lo, hi = corners.min(0), corners.max(0)
    return float(np.linalg.norm(np.clip(p, lo, hi) - p))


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
        return _unit(row) if np.abs(row).max() > 0 else _unit(self.light[:3])


def fit_directional(light: DirectionalLight, eye: np.ndarray, casters: list, receivers: list,
                    size: int, drawn: Optional[list] = None) -> MapSetup:
    """Orthographic buffer fitted tightly to casters ∩ receivers across and to their depth range.

    casters, receivers: lists of world (8, 3) corner arrays; drawn: those of
    the casters the depth pass will draw (default: all), whose window of the
    fitted grid is the buffer.
    """
    f = _unit(light.direction)
    rot = _basis(f)
    rel_c = np.vstack(casters) - eye
    rel_r = np.vstack(receivers) - eye if receivers else rel_c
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
    xy = (np.vstack(drawn) - eye) @ rot[:2].T if drawn is not None else lc[:, :2]
    (x0, x1, y0, y1), side = _caster_window((x0, x1, y0, y1), size, xy)
    vp = orthographic(x0, x1, y0, y1, z0, z1) @ _view(rot, np.zeros(3))
    return MapSetup("dir", (side, side), [((0, 0, side, side), vp)], np.append(-f, 0.0),
                    texel, side, (z0, z1))


def fit_spot(light: SpotLight, eye: np.ndarray, casters: list, receivers: list, size: int,
             drawn: Optional[list] = None) -> MapSetup:
    """Perspective buffer along the spot's axis, fitted to its cone ∩ the receivers and to their depths.

    drawn: the corner arrays of the casters the depth pass will draw (default:
    all of `casters`); the buffer is the window of the fitted grid they reach.
    """
    f = _unit(light.direction)
    rot = _basis(f)
    pos = np.asarray(light.position, dtype=np.float64)
    tc = math.tan(math.radians(min(light.cutoff, MAX_SPOT_HALF_ANGLE)))
    l, r, b, t = -tc, tc, -tc, tc
    if receivers:
        v = (np.vstack(receivers) - pos) @ rot.T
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
    nearest = min(_box_distance(pos, c) for c in casters) * cos_corner * (1.0 - 1e-3)
    near = max(nearest, far * 1e-4)
    if near >= far:
        near = far * 0.5
    texel = max(r - l, t - b) / size
    v = (np.vstack(drawn if drawn is not None else casters) - pos) @ rot.T
    depth = -v[:, 2]
    xy = v[:, :2] / depth[:, None] if depth.min() > 0 else None
    (l, r, b, t), side = _caster_window((l, r, b, t), size, xy)
    vp = perspective(l, r, b, t, near, far) @ _view(rot, pos - eye)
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
    pts = np.vstack(receivers) if receivers else np.vstack(casters)
    far = float(np.linalg.norm(pts - pos, axis=1).max()) * (1.0 + 1e-3)
    if not far > 0:
        far = 1.0
    # Within a 90° face a point's depth is at least its distance / √3.
    nearest = min(_box_distance(pos, c) for c in casters) / math.sqrt(3.0) * (1.0 - 1e-3)
    near = max(nearest, far * 1e-4)
    proj = perspective(-1.0, 1.0, -1.0, 1.0, near, far)
    faces = []
    for i, (fw, up) in enumerate(CUBE_FACES):
        fw, up = np.asarray(fw), np.asarray(up)
        rot = np.stack([np.cross(fw, up), up, -fw])
        faces.append((((i % 3) * tile, (i // 3) * tile, tile, tile), proj @ _view(rot, pos - eye)))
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


# ---------------------------------------------------------------------------- planar
def plane_vector(plane, eye: np.ndarray) -> np.ndarray:
    """(4,) camera-relative plane π = (n, d), unit n: π·(x, 1) is the signed distance."""
    n = _unit(plane.normal)
    return np.append(n, -n @ (np.asarray(plane.point, dtype=np.float64) - eye))


def light_vector(light, eye: np.ndarray) -> np.ndarray:
    """(4,) camera-relative homogeneous light: (position, 1) or (towards the light, 0)."""
    if isinstance(light, DirectionalLight):
        return np.append(-_unit(light.direction), 0.0)
    return np.append(np.asarray(light.position, dtype=np.float64) - eye, 1.0)


def planar_projection(pi: np.ndarray, L: np.ndarray) -> Optional[np.ndarray]:
    """(4, 4) projection of points onto plane π from homogeneous light L: (π·L) I − L πᵀ.

    None when the light is at or below the plane (it casts no planar shadow).
    Points above the light get w < 0 and are clipped; points below the plane
    are discarded per fragment by the mask shader.
    """
    pl = float(pi @ L)
    scale = float(np.abs(L[:3]).max()) if L[3] else 1.0
    if not pl > 1e-12 * max(scale, 1e-300):
        return None
    return pl * np.eye(4) - np.outer(L, pi)
