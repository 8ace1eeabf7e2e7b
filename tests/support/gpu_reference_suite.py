"""Scenes the GPU path must render as the exact reference does, with their tolerances.

Adding a scene is one entry: a name, the scene dict and, where the defaults
(interior RMSE ≤ 2/255, interior max ≤ 8/255, masked share ≤ 0.25, and for
shadowed scenes a lit/shadowed state wrong on at most 1 % of the covered
pixels) do not fit, its own bounds. High quality settings stand for "the
limit": fine tessellation of curved shapes, large shadow buffers. Meshes
are their own exact definition in every shading mode (the reference shades
their triangles as the GL path does), so flat and Gouraud bump mapping is
checked on meshes; analytic shapes are the limit of infinite tessellation.
"""
from __future__ import annotations

import base64
import io

import numpy as np
import trimesh
from PIL import Image

W = H = 96
FINE = {"segments": 256, "rings": 128}
POINT = {"type": "point", "position": [2, 3, 4]}
SPOT = {"type": "spot", "position": [1, 3, 3], "direction": [-1, -3, -3], "cutoff": 25, "exponent": 6, "penumbra": 0.4}
_ico = trimesh.creation.icosphere(subdivisions=1)
ICO = {"shape": "mesh", "vertices": _ico.vertices.tolist(), "faces": _ico.faces.tolist(),
       "material": {"color": [0.9, 0.7, 0.4], "specular": 0.5, "shininess": 24}}
SHINY = {"color": [0.8, 0.3, 0.25], "specular": 0.6, "shininess": 40}


def _png(rgb: np.ndarray) -> str:
    """A PNG data URI of uint8 (rows, cols, 3), row 0 the top row."""
    buf = io.BytesIO()
    Image.fromarray(rgb).save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


# A 7×5 image of random colours (non-power-of-two, every texel different) and a
# smooth 32×32 height map.
_rng = np.random.default_rng(7)
IMAGE = _png(_rng.integers(0, 256, (5, 7, 3), dtype=np.uint8))
_yy, _xx = np.mgrid[0:32, 0:32] / 32.0
HEIGHTS = _png(np.repeat((127.5 + 127.5 * np.sin(2 * np.pi * _xx) * np.cos(2 * np.pi * _yy)).round()
                         .astype(np.uint8)[..., None], 3, axis=2))


def _grid_mesh(n: int, size: float = 3.0) -> dict:
    """An n×n-cell square in the xz plane, normal +y, with the plane shape's uvs."""
    c = np.linspace(-size / 2, size / 2, n + 1)
    x, z = np.meshgrid(c, c)
    v = np.stack([x.ravel(), np.zeros(x.size), z.ravel()], 1)
    uv = np.stack([(x.ravel() + size / 2) / size, (size / 2 - z.ravel()) / size], 1)
    i = np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]
    a, b, d = i.ravel(), i.ravel() + 1, i.ravel() + n + 1
    faces = np.concatenate([np.stack([a, d, b], 1), np.stack([b, d, d + 1], 1)])
    return {"shape": "mesh", "vertices": v.tolist(), "faces": faces.tolist(), "uvs": uv.tolist()}


def _uv_sphere_mesh(seg: int, rings: int) -> dict:
    """A unit UV sphere (seam and poles duplicated) with the sphere shape's uvs."""
    s = np.linspace(0, 1, seg + 1)
    t = np.linspace(0, 1, rings + 1)
    S, T = np.meshgrid(s, t)
    th, ph = (S - 0.5) * 2 * np.pi, (T - 0.5) * np.pi
    v = np.stack([np.cos(ph) * np.sin(th), np.sin(ph), np.cos(ph) * np.cos(th)], -1).reshape(-1, 3)
    i = (np.arange(rings)[:, None] * (seg + 1) + np.arange(seg)[None, :]).ravel()
    a, b, c, d = i, i + 1, i + seg + 1, i + seg + 2
    faces = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)])
    p = v[faces]
    keep = np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1) > 1e-9
    return {"shape": "mesh", "vertices": v.tolist(), "faces": faces[keep].tolist(),
            "uvs": np.stack([S.ravel(), T.ravel()], 1).tolist()}


GRID = _grid_mesh(5)
# Every facet boundary of a flat-shaded mesh is masked (with its neighbours).
FACETED = {"flat": {"masked_share": 0.35}}
UV_SPHERE = _uv_sphere_mesh(16, 8)
NOISE = {"procedural": {"kind": "noise", "scale": 6, "seed": 3}}
BUMP = {"height": NOISE, "strength": 0.12}
PLANE_VIEW = {"position": [0.3, 2.2, 2.6], "target": [0, 0, 0]}
TEX_PLANE_VIEW = {"position": [0, 3, 2.2], "target": [0, 0, 0.1]}


def _proc(kind: str, scale: float = 4) -> dict:
    return {"procedural": {"kind": kind, "scale": scale, "seed": 5,
                           "colors": [[0.95, 0.85, 0.3], [0.15, 0.3, 0.7]]}}


TEX_LIGHTS = [POINT, {"type": "directional", "direction": [1, -1, -1], "intensity": 0.5}]


def _tex_sphere(texture: dict, **kw):
    return _scene([{"shape": "sphere", **FINE, "material": {"specular": 0.5, "shininess": 30}, "texture": texture}],
                  TEX_LIGHTS, camera={"position": [0.5, 0.8, 3]}, **kw)


def _tex_plane(texture: dict, **kw):
    return _scene([{"shape": "plane", "size": [3, 3], "material": {"specular": 0.3, "shininess": 16},
                    "texture": texture}], TEX_LIGHTS, camera=TEX_PLANE_VIEW, **kw)


def _image(filter: str, wrap: str) -> dict:
    # (s, t) from −0.8 to 1.9 and −0.5 to 1.6: every wrap reaches outside [0, 1] on both axes.
    return {"image": IMAGE, "filter": filter, "wrap": wrap, "repeat": [2.7, 2.1], "offset": [-0.8, -0.5]}


def _bump_scene(obj: dict, shading: str, camera=None, strength=None):
    bump = BUMP if strength is None else {**BUMP, "strength": strength}
    # Flat facets are part boundaries (masked): a larger image keeps an interior to compare.
    size = {"width": 160, "height": 160} if shading == "flat" else {}
    return _scene([{**obj, "material": SHINY, "bump": bump}], [POINT], shading=shading,
                  **({"camera": camera} if camera else {}), **size)


def _shadow_scene(lights, technique="map", filter="hard", **shadows):
    return _scene([
        {"shape": "plane", "size": [5, 5], "material": {"specular": 0.2, "shininess": 8}},
        {"shape": "sphere", **FINE, "radius": 0.6, "transform": {"translate": [-0.3, 0.9, 0]}, "material": SHINY},
        {"shape": "box", "size": [0.6, 0.8, 0.6], "transform": {"translate": [0.9, 0.4, 0.5], "rotate": [0, 30, 0]}}],
        lights, camera={"position": [0, 3.5, 4.5]},
        shadows={"technique": technique, "filter": filter, "map_size": 4096, **shadows})


SHADOW_SPOT = {"type": "spot", "position": [1.5, 4, 1.5], "direction": [-1.5, -4, -1.5], "cutoff": 45,
               "exponent": 2, "cast_shadows": True}
SHADOW_DIR = {"type": "directional", "direction": [-1, -2, -0.5], "cast_shadows": True}
SHADOW_POINT = {"type": "point", "position": [-1.5, 3, 1.5], "cast_shadows": True}


def _scene(objects, lights=None, **kw):
    s = {"width": W, "height": H, "objects": objects, **kw}
    if lights is not None:
        s["lights"] = lights
    return s


SUITE = [
    {"name": "sphere_directional", "scene": _scene([{"shape": "sphere", **FINE, "material": SHINY}])},
    {"name": "sphere_point_falloff", "scene": _scene(
        [{"shape": "sphere", **FINE, "material": SHINY}],
        [{"type": "point", "position": [1.5, 2, 2.5], "attenuation": [0.5, 0.1, 0.05], "intensity": 1.5}],
        lighting="blinn_phong")},
    {"name": "sphere_spot_penumbra", "scene": _scene([{"shape": "sphere", **FINE, "material": SHINY}], [SPOT])},
    {"name": "sphere_three_lights_ambient_emission", "scene": _scene(
        [{"shape": "sphere", **FINE, "material": {**SHINY, "emission": [0.05, 0.0, 0.1], "ambient": [0.1, 0.2, 0.3]}}],
        [POINT, {"type": "directional", "direction": [1, 0.5, -1], "color": [0.2, 0.3, 0.8], "ambient": 0.1},
         {**SPOT, "specular": [1, 0.5, 0.2]}])},
    {"name": "mesh_flat", "scene": _scene([ICO], [POINT], shading="flat")},
    {"name": "mesh_gouraud", "scene": _scene([ICO], [POINT], shading="gouraud")},
    {"name": "mesh_phong", "scene": _scene([ICO], [POINT], shading="phong", lighting="blinn_phong")},
    {"name": "mesh_mirrored", "scene": _scene(
        [{**ICO, "transform": {"scale": [-1, 1, 1], "rotate": [20, 30, 0]}}], [POINT], shading="phong")},
    {"name": "box_flat_head_on", "scene": _scene([{"shape": "box"}], [{"type": "directional", "direction": [0, 0, -1]}],
                                                 shading="flat")},
    {"name": "box_rotated_point", "scene": _scene(
        [{"shape": "box", "size": [1.5, 1, 1], "transform": {"rotate": [30, 40, 10]}, "material": SHINY}], [POINT])},
    {"name": "plane_spot", "scene": _scene(
        [{"shape": "plane", "size": [4, 4], "material": {"specular": 0.4, "shininess": 12}}],
        [{"type": "spot", "position": [0.5, 2, 0.5], "direction": [0, -1, 0], "cutoff": 40, "exponent": 2,
          "penumbra": 0.5}], camera={"position": [0, 3, 4]})},
    {"name": "plane_from_below", "scene": _scene(
        [{"shape": "plane", "size": [4, 4]}], [{"type": "point", "position": [0.5, -2, 0.5]}],
        camera={"position": [0, -3, 4]})},
    {"name": "cylinder", "scene": _scene([{"shape": "cylinder", "segments": 512, "material": SHINY}], [POINT],
                                         camera={"position": [2, 3, 4]})},
    {"name": "cone", "scene": _scene([{"shape": "cone", "segments": 1024, "material": SHINY}], [POINT],
                                     camera={"position": [2, 1, 4]})},
    {"name": "torus", "scene": _scene([{"shape": "torus", "segments": 512, "rings": 256, "material": SHINY}], [POINT],
                                      camera={"position": [0, 3, 3]})},
    {"name": "orthographic", "scene": _scene([{"shape": "sphere", **FINE, "material": SHINY}], [POINT],
                                             camera={"projection": "orthographic", "height": 2.5})},
    {"name": "srgb_encoding", "scene": _scene([{"shape": "sphere", **FINE, "material": SHINY}], [POINT],
                                              output={"encoding": "srgb"})},
    {"name": "normal_layer", "scene": _scene([{"shape": "sphere", **FINE}], [POINT], output={"layer": "normal"})},
    {"name": "depth_layer", "scene": _scene([{"shape": "sphere", **FINE}, {"shape": "plane", "size": [3, 3],
                                              "transform": {"translate": [0, -1, 0]}}], [POINT],
                                            camera={"position": [0, 1, 4]}, output={"layer": "depth"})},
    {"name": "hero_scene", "scene": _scene([
        {"shape": "sphere", **FINE, "transform": {"translate": [-1.2, 0, 0]}, "radius": 0.7, "material": SHINY},
        {"shape": "box", "transform": {"translate": [1.2, 0, 0], "rotate": [0, 25, 0]}},
        {"shape": "plane", "size": [6, 6], "transform": {"translate": [0, -0.7, 0]}}],
        [SPOT, {"type": "point", "position": [-4, 2, 2], "color": [0.3, 0.4, 0.9], "intensity": 0.8}],
        camera={"position": [0, 1.5, 5]})},
    # Textures: procedural kinds on a sphere and a plane, images under each filter and wrap.
    {"name": "checker_sphere", "scene": _tex_sphere(_proc("checker", 8))},
    {"name": "checker_plane", "scene": _tex_plane(_proc("checker"))},
    {"name": "stripes_sphere", "scene": _tex_sphere(_proc("stripes", 8))},
    {"name": "stripes_plane", "scene": _tex_plane(_proc("stripes"))},
    {"name": "fake_sphere_sphere", "scene": _tex_sphere(_proc("fake_sphere"))},
    {"name": "fake_sphere_plane", "scene": _tex_plane(_proc("fake_sphere"))},
    {"name": "noise_sphere", "scene": _tex_sphere(_proc("noise", 8))},
    {"name": "noise_plane", "scene": _tex_plane(_proc("noise", 8))},
    {"name": "image_nearest_repeat", "scene": _tex_plane(_image("nearest", "repeat"))},
    {"name": "image_nearest_clamp", "scene": _tex_plane(_image("nearest", "clamp"))},
    {"name": "image_nearest_mirror", "scene": _tex_plane(_image("nearest", "mirror"))},
    {"name": "image_linear_repeat", "scene": _tex_plane(_image("linear", "repeat"))},
    {"name": "image_linear_clamp", "scene": _tex_plane(_image("linear", "clamp"))},
    {"name": "image_linear_mirror", "scene": _tex_plane(_image("linear", "mirror"))},
    {"name": "image_sphere_srgb", "scene": _tex_sphere({"image": IMAGE, "filter": "linear"},
                                                      output={"encoding": "srgb"})},
    {"name": "replace_sphere", "scene": _tex_sphere({**_proc("noise", 8), "mode": "replace"})},
    {"name": "replace_image_ambient_layer", "scene": _tex_plane({**_image("linear", "mirror"), "mode": "replace"},
                                                                output={"layer": "ambient"})},
    {"name": "uv_layer_textured", "scene": _tex_plane({"image": IMAGE, "repeat": [0.8, 0.9], "offset": [0.1, 0.05]},
                                                      output={"layer": "uv"})},
    {"name": "image_mipmap", "scene": _scene(
        [{"shape": "plane", "size": [8, 8], "texture": {"image": HEIGHTS, "filter": "mipmap", "repeat": [6, 6]}}],
        TEX_LIGHTS, camera={"position": [0, 1, 4]})},
    # Bump mapping: meshes in the three modes (their exact definitions), analytic shapes per pixel.
    *({"name": f"bump_grid_{m}", "scene": _bump_scene(GRID, m, PLANE_VIEW), **FACETED.get(m, {})}
      for m in ("flat", "gouraud", "phong")),
    *({"name": f"bump_uv_sphere_{m}", "scene": _bump_scene(UV_SPHERE, m, {"position": [0.4, 0.6, 2.6]}, strength=0.8),
       **FACETED.get(m, {})} for m in ("flat", "gouraud", "phong")),
    {"name": "bump_sphere", "scene": _bump_scene({"shape": "sphere", **FINE}, "phong", strength=0.8)},
    {"name": "bump_normal_layer", "scene": {**_bump_scene({"shape": "sphere", **FINE}, "phong", strength=0.8),
                                            "output": {"layer": "normal"}}},
    {"name": "bump_mipmap_under_texture", "scene": _scene(
        [{"shape": "plane", "size": [8, 8], "material": SHINY, "texture": _proc("noise", 3),
          "bump": {"height": {"image": HEIGHTS, "filter": "mipmap", "repeat": [6, 6]}, "strength": 0.08}}],
        TEX_LIGHTS, camera={"position": [0, 1, 4]})},
    {"name": "bump_plane_image", "scene": _scene(
        [{"shape": "plane", "size": [3, 3], "material": SHINY,
          "bump": {"height": {"image": HEIGHTS, "filter": "linear", "repeat": [2, 2]}, "strength": 0.1}}],
        [POINT], camera=PLANE_VIEW)},
    # Shadows: buffers for each light type, hard and pcf; planar; several casting lights.
    {"name": "shadow_spot_hard", "scene": _shadow_scene([SHADOW_SPOT])},
    {"name": "shadow_spot_pcf", "scene": _shadow_scene([SHADOW_SPOT], filter="pcf")},
    {"name": "shadow_directional_hard", "scene": _shadow_scene([SHADOW_DIR])},
    {"name": "shadow_directional_pcf", "scene": _shadow_scene([SHADOW_DIR], filter="pcf")},
    {"name": "shadow_point_hard", "scene": _shadow_scene([SHADOW_POINT])},
    {"name": "shadow_point_pcf", "scene": _shadow_scene([SHADOW_POINT], filter="pcf")},
    {"name": "shadow_planar", "scene": _shadow_scene([SHADOW_SPOT, SHADOW_POINT], technique="planar")},
    {"name": "shadow_planar_mesh_receiver", "scene": _scene(
        [{**GRID, "material": {"color": 0.8}},
         {"shape": "sphere", **FINE, "radius": 0.6, "transform": {"translate": [0.2, 0.25, 0]}, "material": SHINY},
         {"shape": "torus", "radius": 0.45, "tube": 0.12, "segments": 256, "rings": 128,
          "transform": {"translate": [-0.8, 0.7, 0.6], "rotate": [60, 0, 0]}}],
        [{**SHADOW_DIR, "intensity": 0.6}, {**SHADOW_SPOT, "intensity": 0.5}],
        camera={"position": [0, 3.5, 4]}, shadows={"technique": "planar"})},
    {"name": "shadow_layer_pcf", "scene": {**_shadow_scene([SHADOW_SPOT, SHADOW_DIR], filter="pcf"),
                                           "output": {"layer": "shadow"}}},
    *({"name": f"shadow_mesh_{m}", "scene": _scene(
        [{**GRID, "material": {"color": 0.7, "specular": 0.3, "shininess": 10}},
         {"shape": "sphere", **FINE, "radius": 0.5, "transform": {"translate": [0, 0.8, 0]}, "material": SHINY,
          "shading": "phong"}],
        [{**SHADOW_DIR, "intensity": 0.5}, {**SHADOW_SPOT, "intensity": 0.5}], shading=m, camera={"position": [0, 3.5, 4]}),
        **FACETED.get(m, {})} for m in ("flat", "gouraud")),
    {"name": "shadow_three_lights", "scene": _shadow_scene(
        [{**SHADOW_SPOT, "intensity": 0.5}, {**SHADOW_DIR, "color": [0.3, 0.4, 0.8], "intensity": 0.4},
         {**SHADOW_POINT, "color": [0.9, 0.5, 0.2], "intensity": 0.4}, {**POINT, "intensity": 0.2}],
        filter="pcf")},
]
