"""Scenes the GPU path must render as the exact reference does, with their tolerances.

Adding a scene is one entry: a name, the scene dict and, where the defaults
(interior RMSE ≤ 2/255, interior max ≤ 8/255, masked share ≤ 0.25) do not
fit, its own bounds. High quality settings stand for "the limit": fine
tessellation of curved shapes.
"""
from __future__ import annotations

import trimesh

W = H = 96
FINE = {"segments": 256, "rings": 128}
POINT = {"type": "point", "position": [2, 3, 4]}
SPOT = {"type": "spot", "position": [1, 3, 3], "direction": [-1, -3, -3], "cutoff": 25, "exponent": 6, "penumbra": 0.4}
_ico = trimesh.creation.icosphere(subdivisions=1)
ICO = {"shape": "mesh", "vertices": _ico.vertices.tolist(), "faces": _ico.faces.tolist(),
       "material": {"color": [0.9, 0.7, 0.4], "specular": 0.5, "shininess": 24}}
SHINY = {"color": [0.8, 0.3, 0.25], "specular": 0.6, "shininess": 40}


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
]
