"""Caches: a repeated scene compiles nothing and uploads nothing but uniforms; stats count it."""
from __future__ import annotations

import pytest

from renderer.pipeline import Renderer
from renderer.scene import Scene

pytestmark = pytest.mark.gl

LIGHTS = [{"type": "directional", "direction": [-1, -1, -1]},
          {"type": "point", "position": [2, 3, 4]},
          {"type": "spot", "position": [0, 4, 0], "direction": [0, -1, 0], "cutoff": 30, "penumbra": 0.2}]

SCENES = {
    "phong, every light type": {"lights": LIGHTS, "objects": [{"shape": "sphere"}, {"shape": "plane"}]},
    "flat and gouraud": {"shading": "flat", "objects": [{"shape": "torus"},
                                                        {"shape": "cone", "shading": "gouraud"}]},
    "specular, blinn": {"lighting": "blinn_phong",
                        "objects": [{"shape": "box", "material": {"specular": 0.5, "shininess": 20}}]},
    "checker texture": {"objects": [{"shape": "sphere", "texture": {"procedural": {"kind": "checker"}}}]},
    "msaa, srgb, alpha": {"output": {"samples": 4, "encoding": "srgb", "alpha": True},
                          "objects": [{"shape": "cylinder"}]},
    "uv layer": {"output": {"layer": "uv"}, "objects": [{"shape": "sphere"}]},
    "orthographic depth": {"camera": {"projection": "orthographic", "height": 4},
                           "output": {"layer": "depth"}, "objects": [{"shape": "box"}]},
    "mesh": {"objects": [{"shape": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "faces": [[0, 1, 2]]}]},
}


@pytest.fixture(scope="module")
def renderer():
    r = Renderer()
    yield r
    r.release()


@pytest.mark.parametrize("name", list(SCENES))
def test_second_identical_render_compiles_and_uploads_nothing(renderer, name):
    scene = Scene.model_validate({"width": 24, "height": 16, **SCENES[name]})
    renderer.render(scene)
    before = renderer.stats()
    second = renderer.render(scene)
    after = renderer.stats()
    assert second.compiles == 0 and second.uploads == 0
    assert after["compiles"] == before["compiles"]
    assert after["geometry_uploads"] == before["geometry_uploads"]
    assert after["light_block_uploads"] == before["light_block_uploads"]
    for cache in ("programs", "geometry"):
        assert after[cache]["misses"] == before[cache]["misses"]
        assert after[cache]["hits"] == before[cache]["hits"] + len(scene.objects)
    assert after["framebuffers"]["misses"] == before["framebuffers"]["misses"]
    assert after["frames"] == before["frames"] + 1


def test_a_moved_object_reuses_program_and_geometry(renderer):
    a = Scene.model_validate({"width": 16, "height": 16, "objects": [{"shape": "sphere", "segments": 17}]})
    b = Scene.model_validate({"width": 16, "height": 16, "objects": [
        {"shape": "sphere", "segments": 17, "transform": {"rotate": [0, 33, 0], "translate": [0.1, 0, 0]}}]})
    renderer.render(a)
    frame = renderer.render(b)
    assert frame.compiles == 0 and frame.uploads == 0


def test_uvs_are_not_uploaded_when_nothing_samples_them(renderer):
    plain = Scene.model_validate({"width": 16, "height": 16, "objects": [{"shape": "torus", "rings": 11}]})
    frame = renderer.render(plain)
    assert frame.uploads == 3                      # positions, normals, indices: no UVs
    uv_layer = Scene.model_validate({"width": 16, "height": 16, "output": {"layer": "uv"},
                                     "objects": [{"shape": "torus", "rings": 11}]})
    frame = renderer.render(uv_layer)
    assert frame.uploads == 1                      # the same geometry, now with its UVs


def test_no_multisampled_buffers_at_one_sample(renderer):
    scene = Scene.model_validate({"width": 20, "height": 12, "objects": [{"shape": "box"}]})
    renderer.render(scene)
    fbo, resolve, color, depth, rcolor = renderer.framebuffers.cache.get((20, 12, 1), lambda: None)
    assert resolve is None and rcolor is None
    assert color.samples == 0 and depth.samples == 0


def test_framebuffer_evictions_are_counted_and_released():
    r = Renderer()
    try:
        cap = r.framebuffers.cache.capacity
        for i in range(cap + 2):
            r.render(Scene.model_validate({"width": 8 + i, "height": 8, "objects": []}))
        st = r.stats()["framebuffers"]
        assert st["size"] == cap and st["misses"] == cap + 2 and st["evictions"] == 2
    finally:
        r.release()


def test_render_thread_exposes_the_stats():
    from renderer.worker import RenderThread
    t = RenderThread(queue_size=2)
    try:
        t.submit(Scene.model_validate({"width": 8, "height": 8, "objects": [{"shape": "box"}]})).result(30)
        st = t.stats()
        assert st["frames"] == 1 and st["queue_depth"] == 0
        assert set(st["programs"]) == {"size", "bytes", "budget", "hits", "misses", "evictions"}
    finally:
        t.stop()
