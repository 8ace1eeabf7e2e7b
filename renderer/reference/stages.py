"""The reference's two shader stages, in float64, mirroring the GL pipeline.

`vertex_stage` does what the GL vertex shader does for a mesh triangle's
corners: world positions and normals and, for Gouraud, the lighting
equation at each corner for the side the triangle shows. `fragment_stage`
does the per-pixel part: the shading normal (exact for analytic shapes,
interpolated with the ray's barycentric weights for meshes, which is the
perspective-correct interpolation), bump, shadows, textures, the layer
and the clamp. Inputs are the hits of one object; every array is (n, …).

Decisions the specification leaves open (docs/textures.md): bump mapping perturbs
the normal where the mode evaluates the equation — per pixel for `phong`
and analytic shapes (the limit of infinite tessellation), once per
triangle at its centroid's (s, t) with the triangle's tangents for `flat`,
at each corner at its own (s, t) with the vertex's tangents for `gouraud`;
a `replace` texture shows T in the `combined` and `ambient` layers and no
lit terms.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..scene import Scene
from .camera import RayCamera
from ..vectors import unit
from .lighting import LightTerms, ambient_term, direct_terms
from .objects import PreparedObject
from .shadows import casting_lights, planar_receiver, visibility
from .textures import bump_normal, normal_map_normal


@dataclasses.dataclass
class Breakdown:
    """What `fragment_stage` computed on the way to its colours, to explain them (renderer/reference/probe.py).

    uv (n, 2); view (n, 3): V at the hit; front (n,): the side seen is the front;
    ambient (3,): emission + k_a ⊙ (I_a + Σ A_i); texture (n, 3) T or None, st (n, 2) or None;
    replace: a `replace` texture; with_specular: the specular term is evaluated;
    terms: the lights' direct terms before k_d, k_s and visibility, each (n, 3), or at the
    Gouraud corners (n, 3, 3), or None where the layer evaluates none;
    lights: per light the factors of `direct_terms(detail=...)` at the evaluation points,
    each (n, …), or (n, 3, …) at the corners; points, views, normals: where the equation was
    evaluated, each (n, 3) for the hit or the flat centroid or (n, 3, 3) for the Gouraud corners
    (None there when no lit term is evaluated); weights: the corners' barycentric weights (n, 3), None elsewhere;
    vertex_color: C at the hits where it scales k_a and k_d.
    """
    uv: np.ndarray
    view: np.ndarray
    front: np.ndarray
    ambient: np.ndarray
    texture: np.ndarray | None
    st: np.ndarray | None
    replace: bool
    with_specular: bool
    terms: LightTerms | None
    lights: list | None
    points: np.ndarray | None
    views: np.ndarray | None
    normals: np.ndarray | None
    weights: np.ndarray | None
    vertex_color: np.ndarray | None = None      # (n, 3): a mesh's vertex colour C at the hits, or None
    emission_map: np.ndarray | None = None      # (n, 3): E at the hits where an emission map scales k_e, or None


@dataclasses.dataclass
class Fragments:
    """Per-hit outputs: color (n, 3) before the clamp, normal (n, 3) shading normal, vis (n, lights);
    breakdown: what the colour was made of, when asked for (`fragment_stage(explain=True)`)."""
    color: np.ndarray
    normal: np.ndarray
    vis: np.ndarray
    breakdown: Breakdown | None = None


def _flip(n: np.ndarray, front: np.ndarray) -> np.ndarray:
    return np.where(front[:, None], n, -n)


def _bumped(prep: PreparedObject, m, uv, ps_obj, pt_obj, footprint=None):
    """m perturbed by the object's bump map at texture coordinates uv; m, ps_obj, pt_obj: (n, 3)."""
    b = prep.bump
    if b is None:
        return m
    rep = b.repeat
    bump = prep.obj.bump
    if bump.normal is not None:
        # Only the directions of P_s, P_t matter, so no division by a zero repeat (the GL path's sign).
        ps = prep.vectors_to_world(ps_obj * np.sign(rep[0]))
        pt = prep.vectors_to_world(pt_obj * np.sign(rep[1]))
        return normal_map_normal(m, ps, pt, b.value(b.lookup(uv), footprint), bump.strength)
    ps = prep.vectors_to_world(ps_obj / rep[0])
    pt = prep.vectors_to_world(pt_obj / rep[1])
    hs, ht = b.height_gradient(b.lookup(uv), bump.strength, footprint)
    return bump_normal(m, ps, pt, hs, ht)


def vertex_stage(scene: Scene, cam: RayCamera, prep: PreparedObject, tri: np.ndarray, front: np.ndarray,
                 with_specular: bool, detail: dict | None = None):
    """Gouraud corners of triangles `tri` (n,): per-light terms at each corner, each (n, 3, 3).

    detail: a dict that receives the corners' "points", "views" (n, 3, 3) and, per light,
    "lights" (`direct_terms`' factors, each (n, 3, …)).

    The corner normal is the vertex normal (bumped at the corner's own
    texture coordinates with the vertex's P_s, P_t, the area-weighted average
    of its triangles'), negated for a triangle seen from its back, as the GL
    path picks its back-side vertex terms.
    """
    mesh = prep.shape
    n = len(tri)
    P = (mesh.v[mesh.f[tri]].reshape(-1, 3)) @ prep.M[:3, :3].T + prep.M[:3, 3]
    N = unit(prep.normals_to_world(mesh.corner_normals[tri].reshape(-1, 3)))
    if prep.bump is not None:
        ps, pt = mesh.corner_tangents(tri)
        N = _bumped(prep, N, mesh.corner_uv[tri].reshape(-1, 2), ps.reshape(-1, 3), pt.reshape(-1, 3))
    N = _flip(N, np.repeat(front, 3))
    V = cam.view_vectors(P)
    factors = None if detail is None else []
    terms = direct_terms(scene, P, N, V, prep.obj.material.shininess, with_specular, factors)
    shape = (n, 3, 3)
    if detail is not None:
        detail.update(points=P.reshape(shape), views=V.reshape(shape),
                      lights=[{k: a.reshape((n, 3) + a.shape[1:]) for k, a in f.items()} for f in factors])
    return LightTerms([d.reshape(shape) for d in terms.diffuse], [s.reshape(shape) for s in terms.specular]), N.reshape(shape)


def fragment_stage(scene: Scene, cam: RayCamera, prep: PreparedObject, P: np.ndarray, part: np.ndarray,
                   casters, scale: float, depth_range, footprint: np.ndarray | None = None,
                   bump_footprint: np.ndarray | None = None, emission_footprint: np.ndarray | None = None,
                   explain: bool = False) -> Fragments:
    """Shade the hits P (n, 3) on `prep` (parts `part`).

    footprint, bump_footprint, emission_footprint: the pixels' footprints (n,) in texels of the colour
    texture, the bump map and the emission map, for their mipmap filters (None: level 0). explain: also
    return the `Breakdown` of the colours.
    """
    layer = scene.output.layer
    mat = prep.obj.material
    p_obj = P @ prep.Minv[:3, :3].T + prep.Minv[:3, 3]
    surf = prep.shape.surface(p_obj, part)
    V = cam.view_vectors(P)
    # Where the surface has no normal (a sphere's centre) the one facing the viewer, as the GL
    # path falls back to the facing normal where an interpolated one vanishes.
    Ng = unit(prep.normals_to_world(surf.normal))
    Ng = np.where((Ng == 0).all(-1, keepdims=True), V, Ng)
    front = np.einsum("ij,ij->i", Ng, V) >= 0
    with_specular = mat.has_specular() and layer in ("combined", "specular")
    tex = prep.texture
    replace = tex is not None and prep.obj.texture.mode == "replace"

    # The shading normal m (before the two-sided flip) and where the equation is evaluated.
    # Mirrors shaders/chunks/normal_fragment.glsl and bump_fragment.glsl (flat: bump_pars_vertex.glsl's
    # per-triangle tangents), computed here from the exact surface.
    bary = prep.shape.barycentric(p_obj, part) if prep.is_mesh else None
    gouraud = prep.mode == "gouraud"
    if prep.mode == "exact":
        m = _bumped(prep, Ng, surf.uv, surf.dpdu, surf.dpdv, bump_footprint)
        P_shade = P
    elif prep.mode == "flat":
        # One m' per triangle: at its centroid's uv, with its own tangents, heights at full resolution.
        if prep.bump is not None:
            m = _bumped(prep, Ng, prep.shape.corner_uv[part].mean(axis=1), surf.dpdu, surf.dpdv)
        else:
            m = Ng
        P_shade = prep.shape.centroid[part] @ prep.M[:3, :3].T + prep.M[:3, 3]
    else:
        corner = prep.normals_to_world(prep.shape.corner_normals[part].reshape(-1, 3)).reshape(-1, 3, 3)
        corner = unit(corner)
        m = np.einsum("ij,ijk->ik", bary, corner)
        vanished = np.linalg.norm(m, axis=1) < 1e-12
        m = np.where(vanished[:, None], Ng, unit(m))
        if not gouraud and prep.bump is not None:
            # The vertices' tangents interpolated as the normal is.
            cu, cv = prep.shape.corner_tangents(part)
            m = _bumped(prep, m, surf.uv, np.einsum("ij,ijk->ik", bary, cu), np.einsum("ij,ijk->ik", bary, cv),
                        bump_footprint)
        P_shade = P
    N = _flip(m, front)

    # Visibility by shadow rays: what shadowmap_fragment.glsl / planar_mask_fragment.glsl approximate.
    lights = casting_lights(scene)
    receives = prep.obj.receive_shadows and (scene.shadows.technique != "planar"
                                             or planar_receiver(prep, scene))
    vis = visibility(scene, casters, scale, P, Ng, receives)

    lit_layer = layer in ("combined", "ambient", "diffuse", "specular")
    k_d = np.asarray(mat.k_d(), dtype=np.float64)
    k_s = np.asarray(mat.k_s(), dtype=np.float64)
    diffuse = np.zeros_like(P)
    specular = np.zeros_like(P)
    terms = factors = None
    corners = {} if explain else None
    # The direct terms: lights_fragment.glsl per pixel, gouraud_vertex.glsl per vertex.
    if lit_layer and scene.lights and not replace and layer != "ambient":
        if gouraud:
            terms, corner_n = vertex_stage(scene, cam, prep, part, front, with_specular, corners)
            for i in range(len(scene.lights)):
                diffuse += vis[:, i:i + 1] * np.einsum("ij,ijk->ik", bary, terms.diffuse[i])
                specular += vis[:, i:i + 1] * np.einsum("ij,ijk->ik", bary, terms.specular[i])
            N = unit(np.einsum("ij,ijk->ik", bary, corner_n))
        else:
            V_shade = cam.view_vectors(P_shade)
            factors = [] if explain else None
            terms = direct_terms(scene, P_shade, N, V_shade, mat.shininess, with_specular, factors)
            for i in range(len(scene.lights)):
                diffuse += vis[:, i:i + 1] * terms.diffuse[i]
                specular += vis[:, i:i + 1] * terms.specular[i]
        with np.errstate(over="ignore"):    # a coefficient up to 10¹⁵ times a saturated term: bounded again
            diffuse = np.minimum(k_d * diffuse, 1e300)
            specular = np.minimum(k_s * specular, 1e300) if with_specular else np.zeros_like(P)
    elif gouraud and layer == "normal":
        _, corner_n = vertex_stage(scene, cam, prep, part, front, False)
        N = unit(np.einsum("ij,ijk->ik", bary, corner_n))
    ambient = np.broadcast_to(ambient_term(scene, mat), P.shape).copy()
    E = None
    # The emission map scales the emission where the ambient term shows (emission_map_pars_fragment.glsl),
    # sampled per pixel as a colour texture is.
    if prep.emission is not None and layer in ("combined", "ambient") and not replace:
        k_e = np.asarray(mat.emission, dtype=np.float64)
        E = prep.emission.value(prep.emission.lookup(surf.uv), emission_footprint)
        with np.errstate(over="ignore"):
            ambient = ambient_term(scene, mat, emission=False) + np.minimum(k_e * E, 1e300)
    # A mesh's vertex colour C scales k_a and k_d as a modulating texture does (color_pars_vertex.glsl):
    # interpolated as the normal is, or the mean of the triangle's corners under flat shading.
    C = None
    if prep.is_mesh and prep.shape.corner_colors is not None and not replace \
            and layer in ("combined", "ambient", "diffuse"):
        corner_c = prep.shape.corner_colors[part]
        C = corner_c.mean(axis=1) if prep.mode == "flat" else np.einsum("ij,ijk->ik", bary, corner_c)
        ambient *= C
        diffuse = diffuse * C

    # Texture and layer: texture_fragment.glsl, then layer_fragment.glsl and output_fragment.glsl.
    T = None
    if tex is not None and layer in ("combined", "ambient", "diffuse", "uv"):
        st = tex.lookup(surf.uv)
        if layer == "uv":
            T = st
        else:
            T = tex.value(st, footprint)
    if layer == "combined":
        color = T if replace else ambient * (1 if T is None else T) + diffuse * (1 if T is None else T) + specular
    elif layer == "ambient":
        color = T if replace else ambient * (1 if T is None else T)
    elif layer == "diffuse":
        color = diffuse * (1 if T is None else T)
    elif layer == "specular":
        color = specular
    elif layer == "shadow":
        g = vis[:, lights].mean(axis=1) if lights else np.ones(len(P))
        color = np.repeat(g[:, None], 3, axis=1)
    elif layer == "normal":
        color = 0.5 * (N + 1.0)
    elif layer == "depth":
        near, far = depth_range
        z = cam.eye_depth(P)
        g = np.clip((far - z) / (far - near), 0.0, 1.0)
        color = np.repeat(g[:, None], 3, axis=1)
    else:  # uv
        st = T if T is not None else surf.uv
        f = st - np.floor(st)
        color = np.concatenate([f, np.zeros((len(P), 1))], axis=1)
    breakdown = None
    if explain:
        if gouraud:     # the corners, where vertex_stage evaluated the equation (none: no lit terms)
            points, views, factors = corners.get("points"), corners.get("views"), corners.get("lights")
            normals = corner_n if terms is not None else None
        else:
            points, views, normals = P_shade, cam.view_vectors(P_shade), N
        textured = T is not None and layer != "uv"
        breakdown = Breakdown(surf.uv, V, front, ambient_term(scene, mat), T if textured else None,
                              tex.lookup(surf.uv) if textured else None, replace, with_specular, terms, factors,
                              points, views, normals, bary if gouraud else None, C, E)
    return Fragments(np.asarray(color, dtype=np.float64), N, vis, breakdown)
