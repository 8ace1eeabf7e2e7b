"""The reference renderer: exact float64 ray casting of a whole scene.

One ray per pixel centre (or a k×k stratified grid per pixel with
`supersample=k`, to compare with multisampled renders: the samples'
encoded colours are averaged, as a multisample resolve averages stored
values). Rays are cast in chunks so memory stays bounded; the deadline is
checked inside the loops over objects, casters and the meshes' hierarchy
nodes (`reference.deadline`).
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..encode import srgb_encode
from ..scene import Scene
from . import deadline as clock
from .camera import RayCamera
from ..vectors import unit
from .deadline import ReferenceTimeout, ReferenceTooCostly
from .objects import PreparedObject, prepare, scene_scale, tessellation_matters
from ..scene.blending import blend_order
from .shadows import casting_lights
from .stages import fragment_stage

CHUNK = 1 << 16
# Pixels whose centre lies this close (in pixels) to a jump of a nearest-filtered image or a
# discontinuous procedural texture count as texture edges.
TEXTURE_JUMP_PX = 0.05


@dataclasses.dataclass
class ReferenceImage:
    """The exact image and its buffers; row 0 at the top.

    color: float64 (h, w, 3 or 4), the final encoded values in [0, 1] before rounding;
    pixels: uint8 of the same shape; ids: int (h, w) object index, −1 for background;
    depth: (h, w) eye depth, inf for background; visibility: (h, w, lights) mean
    visibility of each light (1 for lights that cast no shadow);
    edges: bool (h, w), pixels on a silhouette or an object/part boundary;
    texture_edges: bool (h, w), pixels whose centre is within TEXTURE_JUMP_PX of a jump of
    the colour texture they show (nearest-filtered images, checker, stripes, fake_sphere);
    shadow_edges: bool (h, w), pixels where a casting light's visibility changes.
    """
    color: np.ndarray
    pixels: np.ndarray
    ids: np.ndarray
    depth: np.ndarray
    visibility: np.ndarray
    edges: np.ndarray
    texture_edges: np.ndarray
    shadow_edges: np.ndarray
    casting_lights: list
    ms: float


def _neighbour_differs(a: np.ndarray) -> np.ndarray:
    """Pixels whose value differs from a 4-neighbour's; a: (h, w) or (h, w, k)."""
    a = a if a.ndim == 3 else a[..., None]
    out = np.zeros(a.shape[:2], dtype=bool)
    dx = (a[:, 1:] != a[:, :-1]).any(-1)
    dy = (a[1:] != a[:-1]).any(-1)
    out[:, 1:] |= dx
    out[:, :-1] |= dx
    out[1:] |= dy
    out[:-1] |= dy
    return out


def stored_color(color: np.ndarray, srgb: bool) -> np.ndarray:
    """Colours (n, 3) as the image holds them before rounding: NaN to 0, clamped, encoded."""
    c = np.clip(np.nan_to_num(color, nan=0.0, posinf=1.0, neginf=0.0), 0.0, 1.0)
    return srgb_encode(c) if srgb else c


def layer_alpha(obj: PreparedObject, uv: np.ndarray, footprint: np.ndarray | None) -> np.ndarray:
    """A blended object's α (n,) at texture coordinates uv (n, 2): its opacity, times its image texture's
    alpha filtered as its colour is (footprint: the colour texture's, for its mipmap) when it reads it."""
    a = np.full(len(uv), obj.obj.blend.opacity)
    if obj.blends == "texture":
        a = a * obj.texture.blend_alpha(obj.texture.lookup(uv), footprint)
    return np.clip(a, 0.0, 1.0)


def composite_over(behind: np.ndarray, c: np.ndarray, a: np.ndarray) -> np.ndarray:
    """α·c + (1 − α)·behind for stored colours behind (n, 3 or 4) and c (n, 3); an alpha channel becomes
    α + (1 − α)·behind's (the over operator, as the GL path's blend function has it)."""
    a = a[:, None]
    out = behind.copy()
    out[:, :3] = a * c + (1.0 - a) * behind[:, :3]
    if behind.shape[1] == 4:
        out[:, 3:] = a + (1.0 - a) * behind[:, 3:]
    return out


def _mesh_seams(objs: list[PreparedObject], ids: np.ndarray, parts: np.ndarray) -> np.ndarray:
    """Pixels (h, w) beside a 4-neighbour on the same smooth-shaded mesh whose triangle shares no vertex with
    theirs: a seam where the file split its vertices (a crease's normals, a texture's uv seam), across which
    the shading may jump as it does across a flat-shaded facet's edge. ids, parts: (h, w) object and triangle.
    (Two triangles that do not touch, under one pixel's step, count too: smaller than a pixel, the surface
    there is no interior either.)"""
    out = np.zeros(ids.shape, dtype=bool)
    for obj in objs:
        if not obj.is_mesh or obj.mode == "flat":
            continue                     # flat: every triangle boundary is an edge already
        f = obj.shape.f
        for a, b, sa, sb in ((ids[:, 1:], ids[:, :-1], np.s_[:, 1:], np.s_[:, :-1]),
                             (ids[1:], ids[:-1], np.s_[1:], np.s_[:-1])):
            both = (a == obj.index) & (b == obj.index)
            pa, pb = parts[sa][both], parts[sb][both]
            differ = pa != pb
            fa, fb = f[pa[differ]], f[pb[differ]]
            apart = ~(fa[:, :, None] == fb[:, None, :]).any(axis=(1, 2))
            seam = np.zeros(both.sum(), dtype=bool)
            seam[np.flatnonzero(differ)[apart]] = True
            mark = np.zeros(both.shape, dtype=bool)
            mark[both] = seam
            out[sa] |= mark
            out[sb] |= mark
    return out


class _Caster:
    """Rays into the scene: nearest hit over all objects."""

    def __init__(self, objs: list[PreparedObject]):
        self.objs = objs

    def nearest(self, o, d, t_min, t_max):
        best = np.full(len(o), np.inf)
        ids = np.full(len(o), -1, dtype=np.int64)
        part = np.zeros(len(o), dtype=np.int64)
        for obj in self.objs:
            t, p = obj.intersect(o, d, t_min, np.minimum(t_max, best))
            better = t < best
            best[better] = t[better]
            ids[better] = obj.index
            part[better] = p[better]
        return best, ids, part


# Bound of a texture-coordinate differential: far past any texture's size (a footprint that large
# selects the coarsest level anyway), and small enough that repeat (≤ 1e15) times texture size
# times it stays finite.
_UNBOUNDED_DIFFERENTIAL = 1e200


def _uv_differentials(P, Ng, pu, pv, o_dx, d_dx, o_dy, d_dy):
    """(∂uv/∂x, ∂uv/∂y), each (n, 2): the change of uv to the neighbouring pixels' rays on the
    tangent plane at P (n, 3) with unit normal Ng (n, 3); pu, pv (n, 3): world ∂P/∂u, ∂P/∂v.

    Zero where P_u, P_v are degenerate; ±_UNBOUNDED_DIFFERENTIAL where a neighbouring ray runs
    (almost) parallel to the plane and meets it at no finite distance.
    """
    A = np.stack([pu, pv], -1)                                 # (n, 3, 2)
    AtA = np.einsum("nki,nkj->nij", A, A)
    det = AtA[:, 0, 0] * AtA[:, 1, 1] - AtA[:, 0, 1] ** 2
    ok = np.abs(det) > 0
    inv = np.zeros_like(AtA)
    safe = np.where(ok, det, 1.0)
    inv[:, 0, 0], inv[:, 1, 1] = AtA[:, 1, 1] / safe, AtA[:, 0, 0] / safe
    inv[:, 0, 1] = inv[:, 1, 0] = -AtA[:, 0, 1] / safe
    out = []
    for o, d in ((o_dx, d_dx), (o_dy, d_dy)):
        num = np.einsum("ij,ij->i", P - o, Ng)
        den = np.einsum("ij,ij->i", d, Ng)
        # |t| = |num/den| beyond 1e100 (or den = 0): the neighbour's ray misses the plane for
        # practical purposes; guarded before dividing so that nothing overflows.
        far = ~(np.abs(num) < 1e100 * np.abs(den))
        t = num / np.where(far, 1.0, den)
        hit = o + np.where(far, 0.0, t)[:, None] * d - P
        st = np.einsum("nij,nj->ni", inv, np.einsum("nki,nk->ni", A, hit))
        st = np.clip(st, -_UNBOUNDED_DIFFERENTIAL, _UNBOUNDED_DIFFERENTIAL)
        st = np.where(far[:, None], _UNBOUNDED_DIFFERENTIAL, st)
        out.append(np.where(ok[:, None], st, 0.0))
    return out[0], out[1]


def _footprint(dx, dy, size):
    """ρ: the pixel's footprint in texels of a size = (columns, rows) image; dx, dy: ∂st/∂x, ∂st/∂y (n, 2)."""
    rho = np.zeros(len(dx))
    for st in (dx, dy):
        rho = np.maximum(rho, np.minimum(np.hypot(st[:, 0] * size[0], st[:, 1] * size[1]), 1e300))
    return rho


def _near_texture_jump(sampler, uv, dx, dy) -> np.ndarray:
    """Whether a jump of a piecewise-constant texture passes within TEXTURE_JUMP_PX of the pixel centre.

    uv: (n, 2); dx, dy: ∂st/∂x, ∂st/∂y (n, 2). Such pixels are as ambiguous as a
    silhouette's: which side the GL path's interpolated coordinates land on is
    decided by their rounding.
    """
    st = sampler.lookup(uv)
    here = sampler.cells(st)
    out = np.zeros(len(st), dtype=bool)
    for j in (dx, dy):
        for sign in (-1.0, 1.0):
            out |= sampler.cells(st + sign * TEXTURE_JUMP_PX * j) != here
    return out


def _admit(scene: Scene, objs: list[PreparedObject], k: int) -> None:
    """Raise ReferenceTooCostly when tracing the meshes would outlast the deadline (none: admit)."""
    left = clock.left()
    if left is None:
        return
    pixels = scene.height * scene.width
    chunks = -(-pixels // CHUNK) * k * k
    shadow_passes = len(casting_lights(scene))
    costs = []
    for o in objs:
        if o.is_mesh:
            passes = 1 + (shadow_passes if o.obj.cast_shadows else 0)
            costs.append((o.shape.trace_seconds(pixels * k * k * passes, chunks * passes), o.index))
    total = sum(c for c, _ in costs)
    if costs and total > left:
        seconds, index = max(costs)
        raise ReferenceTooCostly(
            f"the reference renderer would need about {total:.3g} s to trace this scene's meshes, more than the "
            f"{left:.3g} s its time limit leaves; objects[{index}] alone ≈ {seconds:.3g} s (its triangles overlap "
            f"or are many for {pixels * k * k} rays: compare fewer or smaller triangles, or fewer pixels)",
            index, total, left)


def render_reference(scene: Scene, supersample: int = 1, deadline: float | None = None,
                     surface: str = "lecture") -> ReferenceImage:
    """Render `scene` exactly. deadline: a time.monotonic() value past which it raises ReferenceTimeout
    (checked inside the inner loops, `reference.deadline`). surface: "lecture" (flat and Gouraud
    primitives on their polygon mesh, as the lecture defines those modes), "exact" (every primitive on
    its exact surface: the limit of infinite tessellation) or "polygons" (every curved primitive on its
    polygons), `objects.prepare`."""
    with clock.scope(deadline):
        return _render(scene, supersample, surface)


def reference_pair(scene: Scene, supersample: int = 1, deadline: float | None = None,
                   polygons: bool = True) -> tuple[ReferenceImage, ReferenceImage | None]:
    """(the reference on the exact surface, the reference on the same tessellation), both within one
    deadline; the second is None where no primitive is curved (the two are one image) or `polygons`
    is off. The first measures what the tessellation costs, the second what the GPU's rasterisation
    costs."""
    with clock.scope(deadline):
        exact = _render(scene, supersample, "exact")
        same = _render(scene, supersample, "polygons") if polygons and tessellation_matters(scene) else None
        return exact, same


def _render(scene: Scene, supersample: int, surface: str = "lecture") -> ReferenceImage:
    t_start = time.perf_counter()
    check = clock.check
    cam = RayCamera.from_scene(scene)
    objs = prepare(scene, surface)
    _admit(scene, objs, max(int(supersample), 1))
    # Blended objects are composited after the opaque ones, farthest first; every caster casts as opaque.
    order = blend_order(scene)
    blended = [objs[i] for i in order]
    opaque = [o for o in objs if o.blends is None]
    caster = _Caster(opaque)
    casters = [o for o in objs if o.obj.cast_shadows]
    scale = scene_scale(objs, cam.eye)
    depth_range = cam.depth_range([o.world_corners() for o in objs])
    h, w = scene.height, scene.width
    alpha = scene.output.alpha
    ch = 4 if alpha else 3
    srgb = scene.output.encoding == "srgb"
    bg = np.asarray(scene.background, dtype=np.float64)
    bg = srgb_encode(bg) if srgb else np.clip(bg, 0.0, 1.0)
    n_lights = len(scene.lights)
    shows_texture = scene.output.layer in ("combined", "ambient", "diffuse")
    jumps = [shows_texture and o.texture is not None and o.texture.discontinuous
             and not (o.obj.texture.mode == "replace" and scene.output.layer == "diffuse") for o in objs]
    mip = any(s is not None and s.src.filter == "mipmap" and s.levels is not None for o in objs for s in o.samplers)

    k = max(int(supersample), 1)
    offsets = cam.sample_offsets(k)
    acc = np.zeros((h * w, ch))
    vis_acc = np.zeros((h * w, n_lights))
    ids_all = np.zeros((len(offsets), h * w), dtype=np.int64)
    parts0 = np.zeros(h * w, dtype=np.int64)
    hit_part = np.zeros(h * w, dtype=np.int64)      # every hit's part (triangle of a mesh), first sample
    # Boundaries between parts count as edges where the value may jump across them: box faces,
    # caps, flat-shaded triangles; smooth-shaded mesh triangles meet continuously.
    faceted = np.array([not o.is_mesh or o.mode == "flat" for o in objs] + [False])
    depth0 = np.full(h * w, np.inf)
    tex_edges = np.zeros(h * w, dtype=bool)
    # Per blended object, 0 where the first sample's ray does not show it, else 1 + its part where its
    # parts' boundaries are edges: its silhouettes and facets are edges of the image too.
    blend_hits = np.zeros((h * w, len(blended)), dtype=np.int64)
    for si, off in enumerate(offsets):
        o_all, d_all = cam.rays(off)
        if mip or (si == 0 and any(jumps)):
            o_dx, d_dx = cam.rays((off[0] + 1.0, off[1]))
            o_dy, d_dy = cam.rays((off[0], off[1] + 1.0))
        for start in range(0, h * w, CHUNK):
            check()
            sl = slice(start, min(start + CHUNK, h * w))
            o, d = o_all[sl], d_all[sl]
            t_min, t_max = cam.t_range(d)
            t, ids, part = caster.nearest(o, d, t_min, t_max)
            ids_all[si, sl] = ids
            color = np.tile(np.concatenate([bg, [0.0]])[:ch], (len(o), 1))
            vis = np.ones((len(o), n_lights))
            hit = ids >= 0
            P = o + np.where(hit, t, 0.0)[:, None] * d
            if si == 0:
                depth0[sl] = np.where(hit, cam.eye_depth(P), np.inf)
                parts0[sl] = np.where(faceted[ids], part, 0)
                hit_part[sl] = part
            def shade(obj, sel, P_sel, part_sel, jump_edges: bool):
                """Encoded colours (n, 3) in [0, 1], visibility (n, lights) and the colour texture's
                footprint (n,) or None of the hits P_sel (n, 3) on `obj`; chunk rows `sel`."""
                check()
                p_obj = P_sel @ obj.Minv[:3, :3].T + obj.Minv[:3, 3]
                g = sel + start
                surf = None
                uv_diff = None

                def st_differentials(sampler):
                    # (s, t) = offset + repeat ⊙ uv is affine in uv, so ∂st/∂x = repeat ⊙ ∂uv/∂x: solved
                    # along P_u, P_v rather than P_s = P_u/repeat_u, which has no value for a zero
                    # repeat. There the lookup is a single point and its footprint zero along that
                    # coordinate, as the GL path's dFdx/dFdy of a constant give.
                    nonlocal surf, uv_diff
                    if surf is None:
                        surf = obj.shape.surface(p_obj, part_sel)
                    if uv_diff is None:
                        Ng = unit(obj.normals_to_world(surf.normal))
                        pu = obj.vectors_to_world(surf.dpdu)
                        pv = obj.vectors_to_world(surf.dpdv)
                        uv_diff = _uv_differentials(P_sel, Ng, pu, pv, o_dx[g], d_dx[g], o_dy[g], d_dy[g])
                    return uv_diff[0] * sampler.repeat, uv_diff[1] * sampler.repeat

                # Each mipmapped sampler's footprint in its own texels (colour, bump and emission maps differ).
                fps = []
                for sampler in obj.samplers:
                    fp = None
                    if mip and sampler is not None and sampler.levels is not None and sampler.src.filter == "mipmap":
                        rows, cols = sampler.levels[0].shape[:2]
                        fp = _footprint(*st_differentials(sampler), (cols, rows))
                    fps.append(fp)
                if jump_edges:
                    if surf is None:
                        surf = obj.shape.surface(p_obj, part_sel)
                    tex_edges[g] |= _near_texture_jump(obj.texture, surf.uv, *st_differentials(obj.texture))
                frag = fragment_stage(scene, cam, obj, P_sel, part_sel, casters, scale, depth_range, *fps)
                c = stored_color(frag.color, srgb)
                if surf is None and obj.blends is not None:       # a blended layer's α reads its uv
                    surf = obj.shape.surface(p_obj, part_sel)
                return c, frag.vis, fps[0], surf

            for obj in opaque:
                sel = np.nonzero(ids == obj.index)[0]
                if len(sel) == 0:
                    continue
                c, v, _, _ = shade(obj, sel, P[sel], part[sel], si == 0 and jumps[obj.index])
                color[sel, :3] = c
                if alpha:
                    color[sel, 3] = 1.0
                vis[sel] = v
            # Blended objects farthest first, each its nearest surface in front of what is drawn (the GL
            # path's depth pass then colour pass per object), composited over it (scene/blending.py).
            near = np.where(hit, t, t_max)
            for j, obj in enumerate(blended):
                check()
                tb, pb = obj.intersect(o, d, t_min, np.minimum(t_max, near))
                sel = np.nonzero(np.isfinite(tb) & (tb <= near))[0]
                if si == 0:
                    blend_hits[sl, j] = 0
                if len(sel) == 0:
                    continue
                Pb = o[sel] + tb[sel, None] * d[sel]
                c, _, fp, surf = shade(obj, sel, Pb, pb[sel], si == 0 and jumps[obj.index])
                color[sel] = composite_over(color[sel], c, layer_alpha(obj, surf.uv, fp))
                near[sel] = tb[sel]
                ids_all[si, sl][sel] = obj.index
                if si == 0:
                    blend_hits[sl, j][sel] = 1 + (pb[sel] if faceted[obj.index] else 0)
                    hit_part[sl][sel] = pb[sel]          # the nearest surface's, as ids_all holds its object
            acc[sl] += color
            vis_acc[sl] += vis
    color = (acc / len(offsets)).reshape(h, w, ch)
    vis_img = (vis_acc / len(offsets)).reshape(h, w, n_lights)
    ids_img = ids_all[0].reshape(h, w)
    mixed = (ids_all != ids_all[:1]).any(0).reshape(h, w)
    edges = _neighbour_differs(np.concatenate([np.stack([ids_img, parts0.reshape(h, w)], -1),
                                               blend_hits.reshape(h, w, -1)], -1)) | mixed \
        | _mesh_seams(objs, ids_img, hit_part.reshape(h, w))
    lights = casting_lights(scene)
    if lights:
        v = vis_img[..., lights]
        shadow_edges = _neighbour_differs(v) | ((v > 0) & (v < 1)).any(-1)
    else:
        shadow_edges = np.zeros((h, w), dtype=bool)
    pixels = np.floor(color * 255.0 + 0.5).astype(np.uint8)
    return ReferenceImage(color, pixels, ids_img, depth0.reshape(h, w), vis_img, edges,
                          tex_edges.reshape(h, w), shadow_edges,
                          lights, (time.perf_counter() - t_start) * 1e3)
