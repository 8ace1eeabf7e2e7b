"""Explain pixels: the reference's lighting equation at a pixel centre, term by term.

    from renderer.reference.probe import probe
    answers = probe(scene, [(16, 16), (3, 30)])     # one dict per pixel, JSON-ready

Each pixel's ray is the whole image's ray for that pixel (`RayCamera.rays`
with `pixels`), cast against the same prepared objects and shaded by the
same `fragment_stage` that renders the reference image, asked for its
`Breakdown`; what this module adds is only the split of that colour into
its terms:

    color = emission ⊙ t + k_a ⊙ I_a ⊙ t + Σ_i (k_a ⊙ A_i ⊙ t + vis_i · k_d ⊙ D_i ⊙ t + vis_i · k_s ⊙ S_i)

with t the texture colour T under `modulate` (1 without a texture),
D_i = f_att·f_spot·I_d·max(N·L, 0) and S_i = f_att·f_spot·I_s·spec evaluated
at the pixel (analytic shapes, `phong` meshes) or the triangle's centroid
(`flat`), or interpolated with the barycentric weights from the corners
(`gouraud`); a `replace` texture's colour is T alone. The `ambient`,
`diffuse` and `specular` layers keep only their terms. `value` is the
8-bit value of the reference image at that pixel (one ray at the centre:
under `output.samples` > 1 the reference image averages a grid of rays).
docs/probe.md describes the answer.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ..scene import Scene
from . import deadline as clock
from .camera import RayCamera
from ..vectors import unit
from .lighting import _HUGE
from .objects import PreparedObject, prepare, scene_scale
from ..scene.blending import blend_order
from .render import _Caster, _footprint, _uv_differentials, composite_over, layer_alpha, stored_color
from .stages import Breakdown, fragment_stage

# The layers whose colour is the lighting equation (or part of it): the ones a probe explains.
EXPLAINED_LAYERS = ("combined", "ambient", "diffuse", "specular")


def _vec(a) -> list[float]:
    return [float(x) + 0.0 for x in np.asarray(a, dtype=np.float64).ravel()]     # + 0.0: no −0


def _footprints(obj: PreparedObject, P, p_obj, part, dx_rays, dy_rays) -> list:
    """The mipmapped samplers' footprints (n,) in their own texels, as the reference image computes
    them from the neighbouring pixels' rays (None for other samplers): [colour texture, bump, emission map]."""
    out, diff = [], None
    for sampler in obj.samplers:
        fp = None
        if sampler is not None and sampler.levels is not None and sampler.src.filter == "mipmap":
            if diff is None:
                surf = obj.shape.surface(p_obj, part)
                Ng = unit(obj.normals_to_world(surf.normal))
                diff = _uv_differentials(P, Ng, obj.vectors_to_world(surf.dpdu), obj.vectors_to_world(surf.dpdv),
                                         *dx_rays, *dy_rays)
            rows, cols = sampler.levels[0].shape[:2]
            fp = _footprint(diff[0] * sampler.repeat, diff[1] * sampler.repeat, (cols, rows))
        out.append(fp)
    return out


def _bounded(k: np.ndarray, term: np.ndarray) -> np.ndarray:
    """k ⊙ term bounded as `fragment_stage` bounds its sums: no Inf in an answer."""
    with np.errstate(over="ignore"):
        return np.minimum(k * term, _HUGE)


def _factors(f: dict, j, k=None) -> dict:
    """One evaluation point's light factors from `direct_terms(detail=...)` arrays: hit j (corner k)."""
    at = (j,) if k is None else (j, k)
    out = {}
    for key, a in f.items():
        v = a[at]
        if key == "distance":
            out[key] = None if np.isinf(v) else float(v)
        else:
            out[key] = _vec(v) if key == "L" else float(v)
    return out


def _no_factors(blinn: bool) -> dict:
    return {"L": None, "distance": None, "attenuation": None, "spot": None, "n_dot_l": None,
            ("n_dot_h" if blinn else "r_dot_v"): None}


def _explain_hit(scene: Scene, prep: PreparedObject, bd: Breakdown, vis: np.ndarray, normal: np.ndarray,
                 color: np.ndarray, P: np.ndarray, part: int, j: int) -> dict:
    """The answer for hit j of the fragments of `prep`."""
    layer = scene.output.layer
    blinn = scene.lighting == "blinn_phong"
    mat = prep.obj.material
    k_a, k_d, k_s = (np.asarray(c, dtype=np.float64) for c in (mat.k_a(), mat.k_d(), mat.k_s()))
    emission = np.asarray(mat.emission, dtype=np.float64)
    shown_emission = emission if bd.emission_map is None else _bounded(emission, bd.emission_map[j])
    zero = np.zeros(3)
    modulate = bd.texture is not None and not bd.replace
    t = bd.texture[j] if modulate else 1.0
    if bd.vertex_color is not None:        # C scales what a modulating texture scales
        t = t * bd.vertex_color[j]
    ambient_shown = layer in ("combined", "ambient") and not bd.replace
    diffuse_shown = layer in ("combined", "diffuse") and bd.terms is not None
    specular_shown = layer in ("combined", "specular") and bd.terms is not None and bd.with_specular
    gouraud = bd.weights is not None
    evaluated = bool(bd.terms is not None)

    def interpolated(a: np.ndarray) -> np.ndarray:
        """A term at hit j: at its evaluation point, or its corners' values weighted (Gouraud)."""
        return bd.weights[j] @ a[j] if gouraud else a[j]

    lights = []
    for i, light in enumerate(scene.lights):
        entry = {"type": light.type}
        if evaluated and not gouraud:
            entry.update(_factors(bd.lights[i], j))
        else:
            entry.update(_no_factors(blinn))
        D = interpolated(bd.terms.diffuse[i]) if evaluated else zero
        S = interpolated(bd.terms.specular[i]) if evaluated else zero
        entry.update({
            "visibility": float(vis[j, i]),
            "intensity": {"ambient": _vec(light.ambient), "diffuse": _vec(light.diffuse_intensity()),
                          "specular": _vec(light.specular_intensity())},
            "ambient": _vec(k_a * np.asarray(light.ambient, dtype=np.float64) * t if ambient_shown else zero),
            "diffuse": _vec(vis[j, i] * _bounded(k_d, D) * t if diffuse_shown else zero),
            "specular": _vec(vis[j, i] * _bounded(k_s, S) if specular_shown else zero),
        })
        lights.append(entry)

    if prep.mode in ("exact", "phong"):
        shading = {"mode": prep.mode, "evaluated_at": "pixel", "points": None}
    elif prep.mode == "flat":
        shading = {"mode": "flat", "evaluated_at": "centroid",
                   "points": [{"point": _vec(bd.points[j]), "normal": _vec(bd.normals[j]),
                               "view": _vec(bd.views[j]), "weight": 1.0}]}
    else:
        points = None
        if evaluated:
            points = [{"point": _vec(bd.points[j, k]), "normal": _vec(bd.normals[j, k]),
                       "view": _vec(bd.views[j, k]), "weight": float(bd.weights[j, k]),
                       "lights": [{**_factors(bd.lights[i], j, k),
                                   "diffuse": _vec(_bounded(k_d, bd.terms.diffuse[i][j, k])),
                                   "specular": _vec(_bounded(k_s, bd.terms.specular[i][j, k]))}
                                  for i in range(len(scene.lights))]}
                      for k in range(3)]
        shading = {"mode": "gouraud", "evaluated_at": "vertices", "points": points}

    texture = None
    if bd.texture is not None:
        texture = {"mode": "replace" if bd.replace else "modulate", "color": _vec(bd.texture[j]),
                   "st": _vec(bd.st[j])}
    source = scene.source_of(prep.index)
    piece = prep.index - scene.source_of_first(source)      # which part of a model file
    hit = {"object": source, **({"part": piece} if scene.objects[source] is not prep.obj else {}),
           "shape": prep.obj.shape, "triangle": int(part) if prep.is_mesh else None,
           "point": _vec(P), "normal": _vec(normal[j]), "uv": _vec(bd.uv[j]), "front": bool(bd.front[j])}
    terms = {
        "emission": _vec(shown_emission * t if ambient_shown else zero),
        **({"emission_map": _vec(bd.emission_map[j])} if bd.emission_map is not None else {}),
        "global_ambient": _vec(k_a * np.asarray(scene.ambient, dtype=np.float64) * t if ambient_shown else zero),
        "lights": lights,
        "texture": texture,
        **({"vertex_color": _vec(bd.vertex_color[j])} if bd.vertex_color is not None else {}),
        "material": {"ambient": _vec(k_a), "diffuse": _vec(k_d), "specular": _vec(k_s),
                     "shininess": float(mat.shininess), "emission": _vec(emission)},
    }
    return {"hit": hit, "view": _vec(bd.view[j]), "shading": shading, "terms": terms, "color": _vec(color)}


def probe(scene: Scene, pixels: Sequence[Sequence[int]], deadline: float | None = None) -> list[dict]:
    """Explain each (column, row) pixel of `scene` (row 0 at the top), each inside the image.

    One dict per pixel: pixel, hit (None on the background), view, shading, terms, color (the
    linear RGB sum, unclamped) and value (the reference image's 8-bit value, with alpha under
    `output.alpha`). deadline: a time.monotonic() value past which ReferenceTimeout is raised.
    """
    if scene.output.layer not in EXPLAINED_LAYERS:
        raise ValueError(f"the probe explains the layers {', '.join(EXPLAINED_LAYERS)}, not {scene.output.layer!r}")
    with clock.scope(deadline):
        return _probe(scene, np.asarray(pixels, dtype=np.int64).reshape(-1, 2))


def _probe(scene: Scene, px: np.ndarray) -> list[dict]:
    cam = RayCamera.from_scene(scene)
    objs = prepare(scene)
    casters = [o for o in objs if o.obj.cast_shadows]
    scale = scene_scale(objs, cam.eye)
    depth_range = cam.depth_range([o.world_corners() for o in objs])
    srgb = scene.output.encoding == "srgb"
    alpha = scene.output.alpha

    o, d = cam.rays((0.5, 0.5), px)
    dx_rays, dy_rays = cam.rays((1.5, 0.5), px), cam.rays((0.5, 1.5), px)
    t_min, t_max = cam.t_range(d)
    # The opaque surface first, then the blended objects over it, farthest first (as the image is made).
    blended = [objs[i] for i in blend_order(scene)]
    t, ids, part = _Caster([ob for ob in objs if ob.blends is None]).nearest(o, d, t_min, t_max)
    hit = ids >= 0
    P = o + np.where(hit, t, 0.0)[:, None] * d
    bg = np.asarray(scene.background, dtype=np.float64)
    stored = np.tile(np.concatenate([stored_color(bg[None], srgb)[0], [0.0]]), (len(px), 1))
    layers: list[list[dict]] = [[] for _ in range(len(px))]

    answers: list[dict | None] = [None] * len(px)

    def explain(obj, sel, P_sel, part_sel):
        clock.check()
        p_obj = P_sel @ obj.Minv[:3, :3].T + obj.Minv[:3, 3]
        fps = _footprints(obj, P_sel, p_obj, part_sel, (dx_rays[0][sel], dx_rays[1][sel]),
                          (dy_rays[0][sel], dy_rays[1][sel]))
        frag = fragment_stage(scene, cam, obj, P_sel, part_sel, casters, scale, depth_range, *fps, explain=True)
        for j, g in enumerate(sel):
            answers[g] = _explain_hit(scene, obj, frag.breakdown, frag.vis, frag.normal, frag.color[j], P_sel[j],
                                      part_sel[j], j)
        return stored_color(frag.color, srgb), fps[0], frag.breakdown

    for obj in objs:
        sel = np.nonzero(ids == obj.index)[0]
        if len(sel) == 0 or obj.blends is not None:
            continue
        stored[sel, :3], _, _ = explain(obj, sel, P[sel], part[sel])
        stored[sel, 3] = 1.0
    near = np.where(hit, t, t_max)
    for obj in blended:
        tb, pb = obj.intersect(o, d, t_min, np.minimum(t_max, near))
        sel = np.nonzero(np.isfinite(tb) & (tb <= near))[0]
        if len(sel) == 0:
            continue
        c, fp, bd = explain(obj, sel, o[sel] + tb[sel, None] * d[sel], pb[sel])
        a = layer_alpha(obj, bd.uv, fp)
        stored[sel] = composite_over(stored[sel], c, a)
        near[sel] = tb[sel]
        for j, g in enumerate(sel):
            layers[g].append({"object": scene.source_of(obj.index), "alpha": float(a[j])})

    values = np.floor(stored * 255.0 + 0.5).astype(int)
    out = []
    for g, (x, y) in enumerate(px):
        a = answers[g] or {"hit": None, "view": None, "shading": None, "terms": None, "color": _vec(bg)}
        # The nearest surface is explained; blended layers (farthest first) say what it was mixed with.
        a = {**a, "value": [int(v) for v in values[g][:4 if alpha else 3]],
             **({"blend": layers[g]} if layers[g] else {})}
        out.append({"pixel": [int(x), int(y)], **a})
    return out
