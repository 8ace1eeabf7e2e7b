"""Objects that share a geometry draw instanced, and no pixel differs from drawing them one by one.

Each scene is rendered twice on one renderer: instanced (the default) and with
`render(scene, instancing=False)`, one draw call per object; the images must
be identical byte for byte. The draw calls are counted to show that the
instanced frame really draws many objects per call.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from renderer.geometry import build_surface
from renderer.gpu import resources
from renderer.limits import get_limits, set_limits
from renderer.pipeline import Renderer
from renderer.scene import Scene
from support.texturing import png_uri

pytestmark = pytest.mark.gl


@pytest.fixture(scope="module")
def renderer():
    r = Renderer()
    yield r
    r.release()


@pytest.fixture
def draw_calls(monkeypatch):
    """Counts of the frame's draw calls (each piece of a vertex array counts once)."""
    calls = []
    render = resources.VertexArrays.render

    def counted(self, instances: int = 1):
        calls.append(instances)
        render(self, instances)
    monkeypatch.setattr(resources.VertexArrays, "render", counted)
    return calls


def grid(n: int, obj, spacing: float = 1.1, y: float = 0.0):
    """n copies of dict `obj` on a square grid about the origin, each varied by `obj(i)` when callable."""
    side = math.ceil(math.sqrt(n))
    out = []
    for i in range(n):
        o = obj(i) if callable(obj) else dict(obj)
        x, z = (i % side - (side - 1) / 2) * spacing, (i // side - (side - 1) / 2) * spacing
        t = o.setdefault("transform", {})
        t["translate"] = [x + t.get("translate", [0, 0, 0])[0], y + t.get("translate", [0, 0, 0])[1], z]
        out.append(o)
    return out


def varied(i: int) -> dict:
    """A small sphere with its own material, shading and rotation/scale (some mirrored)."""
    scale = [0.45, 0.45 * (1 + (i % 3) / 3), -0.45 if i % 5 == 4 else 0.45]
    return {"shape": "sphere", "radius": 1.0, "segments": 12, "rings": 6,
            "shading": ("phong", "gouraud", "flat")[i % 3],
            "transform": {"rotate": [0, 17 * i % 90, 0], "scale": scale},
            "material": {"color": [0.2 + 0.8 * (i % 4) / 3, 0.2 + 0.8 * (i % 5) / 4, 0.5],
                         "specular": 0.5 * (i % 2), "shininess": 4 + 6 * (i % 7),
                         "emission": [0.05 * (i % 3), 0, 0], "ambient": 0.1 + 0.05 * (i % 4)}}


def scene(objects, lights=None, **extra) -> Scene:
    return Scene.model_validate({
        "width": 96, "height": 96, "ambient": 0.2,
        "camera": {"position": [0, 6, 7], "target": [0, 0, 0], "fov": 50},
        "lights": lights if lights is not None else [{"type": "point", "position": [2, 5, 3]},
                                                     {"type": "directional", "direction": [-1, -2, -1]}],
        "objects": objects, **extra})


def same_both_ways(renderer, s: Scene, draw_calls) -> np.ndarray:
    draw_calls.clear()
    one = renderer.render(s, instancing=False).pixels
    alone = len(draw_calls)
    draw_calls.clear()
    many = renderer.render(s).pixels
    assert np.array_equal(one, many)
    assert len(draw_calls) < alone, "no object was drawn instanced"
    assert max(draw_calls) > 1
    assert int(one.max()) - int(one.min()) > 40, "the image is blank"
    return many


PLANE = {"shape": "plane", "size": [9, 9], "transform": {"translate": [0, -0.5, 0]},
         "material": {"color": [0.7, 0.7, 0.7]}}


def test_materials_transforms_and_shading_modes(renderer, draw_calls):
    same_both_ways(renderer, scene(grid(25, varied) + [PLANE], lighting="blinn_phong"), draw_calls)


@pytest.mark.parametrize("layer", ["diffuse", "specular", "normal", "depth"])
def test_layers(renderer, draw_calls, layer):
    same_both_ways(renderer, scene(grid(16, varied), output={"layer": layer}), draw_calls)


def test_meshes_of_the_same_content_share_one_geometry(renderer, draw_calls):
    tetra = {"shape": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]],
             "faces": [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]}
    objs = grid(9, lambda i: {**tetra, "material": {"color": [0.3 + 0.07 * i, 0.5, 0.8]},
                              "transform": {"rotate": [10 * i, 0, 0]}}, spacing=1.5)
    same_both_ways(renderer, scene(objs), draw_calls)


def test_textures(renderer, draw_calls):
    img = np.zeros((8, 8, 3), dtype=np.uint8)
    img[::2, ::2] = (250, 40, 40)
    img[1::2, 1::2] = (40, 250, 40)
    uri = png_uri(img)

    def textured(i):
        o = varied(i)
        o["shading"] = "phong"
        if i % 3 == 0:
            o["texture"] = {"image": uri}
        elif i % 3 == 1:
            o["texture"] = {"procedural": {"kind": "checker", "scale": 4}, "mode": "modulate"}
            o["bump"] = {"height": {"procedural": {"kind": "noise", "scale": 3}}, "strength": 0.5}
        else:
            o["texture"] = {"procedural": {"kind": "stripes", "scale": 2 + i % 2}}
        return o
    same_both_ways(renderer, scene(grid(18, textured)), draw_calls)


@pytest.mark.parametrize("light", [
    {"type": "spot", "position": [2, 6, 2], "direction": [-2, -6, -2], "cutoff": 50, "cast_shadows": True},
    {"type": "point", "position": [0.5, 3, 0.5], "cast_shadows": True},
    {"type": "directional", "direction": [-1, -3, -0.5], "cast_shadows": True},
])
@pytest.mark.parametrize("shadows", [{"technique": "map", "map_size": 512},
                                     {"technique": "map", "map_size": 512, "filter": "pcf", "bias": 0.02}])
def test_shadow_maps(renderer, draw_calls, light, shadows):
    objs = grid(16, varied, y=0.1) + [PLANE]
    same_both_ways(renderer, scene(objs, lights=[light], shadows=shadows), draw_calls)


def test_planar_shadows(renderer, draw_calls):
    objs = grid(16, varied, y=0.3) + [{**PLANE, "transform": {"translate": [0, 0, 0]}}]
    light = {"type": "point", "position": [1, 5, 2], "cast_shadows": True}
    same_both_ways(renderer, scene(objs, lights=[light], shadows={"technique": "planar"}), draw_calls)


def test_back_faces_culled_for_some_instances_only(renderer, draw_calls):
    # The camera sits among the spheres: the near plane cuts some, whose back faces stay.
    objs = grid(36, lambda i: {"shape": "sphere", "radius": 0.5, "segments": 10, "rings": 5,
                               "material": {"color": [0.9, 0.3 + 0.02 * i, 0.2]}}, spacing=1.0)
    s = scene(objs, camera={"position": [0.5, 0.05, 0.5], "target": [3, 0, 3], "fov": 90, "near": 0.3})
    renderer.render(s)
    from renderer.frame_plan import plan_frame
    plan = plan_frame(s, renderer.shaders, renderer.geometry_for, renderer.textures)
    cull = plan.batches[0].cull_back
    assert cull.any() and not cull.all()
    same_both_ways(renderer, s, draw_calls)


def test_multisampling(renderer, draw_calls):
    same_both_ways(renderer, scene(grid(16, varied), output={"samples": 4}), draw_calls)


def test_a_run_splits_where_its_vertices_fill_a_piece(renderer, draw_calls):
    objs = grid(100, lambda i: {"shape": "sphere", "radius": 0.5, "segments": 64, "rings": 32,
                                "material": {"color": [0.3, 0.01 * i, 0.6]}})
    s = scene(objs)
    same_both_ways(renderer, s, draw_calls)
    per_call = resources.PIECE_VERTICES // (3 * len(build_surface(s.objects[0]).faces))
    assert max(draw_calls) == per_call < 100


def test_ten_thousand_spheres(renderer, draw_calls):
    n = 10_000
    lim = get_limits()
    set_limits(dataclasses.replace(lim, max_objects=max(lim.max_objects, n + 1)))
    try:
        objs = grid(n, lambda i: {"shape": "sphere", "radius": 0.035, "segments": 16, "rings": 8,
                                  "material": {"color": [(i % 7) / 6, (i % 5) / 4, (i % 3) / 2]}},
                    spacing=0.08)
        s = Scene.model_validate({
            "width": 256, "height": 256, "ambient": 0.2,
            "camera": {"position": [0, 7, 5], "target": [0, 0, 0], "fov": 50},
            "lights": [{"type": "spot", "position": [2, 8, 2], "direction": [-2, -8, -2], "cutoff": 45,
                        "cast_shadows": True}],
            "shadows": {"technique": "map", "map_size": 1024},
            "objects": objs + [{**PLANE, "transform": {"translate": [0, -0.035, 0]}}]})
    finally:
        set_limits(lim)
    draw_calls.clear()
    px = renderer.render(s).pixels
    # Two batches (the spheres and the plane); the spheres' runs of at most PIECE_VERTICES
    # vertices each, in the depth pass and the main pass.
    per_call = resources.PIECE_VERTICES // (3 * len(build_surface(s.objects[0]).faces))
    assert max(draw_calls) == per_call and len(draw_calls) <= 2 * math.ceil(n / per_call) + 2
    # The grid fills the middle of the view with spheres of 105 different colours.
    middle = px[96:160, 96:160].reshape(-1, 3)
    assert len(np.unique(middle // 32, axis=0)) > 20
    assert (px[0, 0] == 0).all()                       # background above the horizon
