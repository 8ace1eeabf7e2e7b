"""`planar` shadows fall on the ground the scene has, and what a scene asks for that its image does
not show comes back as X-Render-Warnings (renderer/warnings.py) on /render and /render/animation."""
from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import decode_png
from renderer.reference import render_reference
from renderer.reference.metrics import compare
from renderer.scene import Scene
from renderer.warnings import scene_warnings

pytestmark = pytest.mark.gl

LIGHT = {"type": "point", "position": [-2, 4, 1], "cast_shadows": True}
FLOOR = {"shape": "plane", "size": [8, 8], "transform": {"translate": [0, -1, 0]}}
SCENE = {"width": 96, "height": 72, "camera": {"position": [0, 3, 6], "target": [0, -0.5, 0]},
         "lights": [LIGHT], "shadows": {"technique": "planar"},
         "objects": [{"shape": "sphere", "radius": 0.6}, FLOOR]}


def test_the_receiver_is_the_lowest_upward_plane_unless_the_request_names_one():
    scene = Scene.model_validate(SCENE)
    assert scene.shadows.plane.point == (0.0, -1.0, 0.0) and scene.shadows.plane.normal == (0.0, 1.0, 0.0)
    wall = {"shape": "plane", "transform": {"translate": [0, 0, -3], "rotate": [90, 0, 0]}}
    shelf = {"shape": "plane", "size": [1, 1], "transform": {"translate": [2, 0.5, 0]}}
    tilted = Scene.model_validate({**SCENE, "objects": [wall, shelf, *SCENE["objects"]]})
    assert tilted.shadows.plane.point == (0.0, -1.0, 0.0)        # the floor, not the wall or the shelf above it
    named = Scene.model_validate({**SCENE, "shadows": {"technique": "planar", "plane": {"point": [0, 0, 0]}}})
    assert named.shadows.plane.point == (0.0, 0.0, 0.0)           # as written: the spec's plane
    bare = Scene.model_validate({**SCENE, "objects": [{"shape": "sphere"}]})
    assert bare.shadows.plane.point == (0.0, 0.0, 0.0)            # no ground: the spec's default
    assert Scene.model_validate({**SCENE, "shadows": {"technique": "map"}}).shadows.plane.point == (0, 0, 0)


def test_the_default_planar_shadow_darkens_the_floor_as_the_reference_does(render):
    planar = render(SCENE)
    none = render({**SCENE, "shadows": {"technique": "none"}})
    shadowed = np.abs(planar.astype(int) - none.astype(int)).max(axis=2) > 20
    assert shadowed.sum() > 50, "the planar shadow fell nowhere"
    ref = render_reference(Scene.model_validate(SCENE))
    c = compare(planar, ref, render({**SCENE, "output": {"layer": "shadow"}}))
    assert c.interior.rmse <= 2 / 255 and c.shadow_state_wrong <= 0.01, c
    assert (ref.visibility[..., ref.casting_lights] < 0.5).any(), "the reference has no shadow in view"


@pytest.fixture(scope="module")
def cached():
    """A client of a server whose result cache is on."""
    from fastapi.testclient import TestClient

    from app.main import create_app
    from app.settings import Settings

    with TestClient(create_app(Settings(result_cache_bytes=8 << 20))) as c:
        yield c


@pytest.mark.parametrize("shadows,objects,fragment", [
    ({"technique": "planar", "plane": {"point": [0, 0, 0]}}, None, "no object that receives shadows lies in"),
    ({"technique": "planar", "plane": {"point": [0, 9, 0]}},
     [{"shape": "sphere"}, {"shape": "plane", "transform": {"translate": [0, 9, 0]}}], "at or below the receiver"),
    ({"technique": "none"}, None, 'lights.0.cast_shadows: shadows.technique is "none"'),
    ({"technique": "planar"}, None, 'shadows.technique: no light has cast_shadows, so "planar" draws no shadow'),
    ({"technique": "map"}, [{"shape": "sphere", "cast_shadows": False}, {**FLOOR, "cast_shadows": False}],
     "no object has cast_shadows"),
])
def test_a_shadow_the_image_cannot_show_is_a_warning(cached, shadows, objects, fragment):
    scene = {**SCENE, "shadows": shadows, "objects": objects or SCENE["objects"]}
    if "no light has cast_shadows" in fragment:
        scene["lights"] = [{**LIGHT, "cast_shadows": False}]
    (line,) = scene_warnings(Scene.model_validate(scene))
    assert fragment in line
    r = cached.post("/render", json=scene)
    assert r.status_code == 200 and json.loads(r.headers["x-render-warnings"]) == [line]
    again = cached.post("/render", json=scene)                  # the result cache keeps the warning
    assert again.headers.get("x-cache") == "hit" and again.headers["x-render-warnings"] == r.headers["x-render-warnings"]


def test_a_scene_that_shows_what_it_asks_has_no_warning_and_an_animation_carries_its_frames(client):
    assert scene_warnings(Scene.model_validate(SCENE)) == []
    r = client.post("/render", json=SCENE)
    assert r.status_code == 200 and "x-render-warnings" not in r.headers
    assert decode_png(r.content).shape == (72, 96, 3)
    anim = client.post("/render/animation", json={
        "scene": {**SCENE, "width": 32, "height": 24, "shadows": {"technique": "none"}}, "frames": 2,
        "turntable": {"degrees": 30}})
    assert anim.status_code == 200, anim.text
    assert json.loads(anim.headers["x-render-warnings"]) == [
        'lights.0.cast_shadows: shadows.technique is "none", so no light casts a shadow']


def _opaque_png() -> str:
    import base64
    import io

    from PIL import Image
    buf = io.BytesIO()
    Image.new("RGBA", (4, 4), (200, 100, 50, 200)).save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


@pytest.mark.parametrize("obj,fragment", [
    ({"shape": "sphere", "emission_map": {"procedural": {"kind": "checker"}}},
     "objects.0.emission_map: the material's emission is 0, so the map scales nothing"),
    ({"shape": "sphere", "texture": {"image": "@png", "alpha_cutoff": 0.5}},
     "objects.0.texture.alpha_cutoff: no texel's alpha is below 0.5, so nothing is cut"),
    ({"shape": "sphere", "blend": {"opacity": 1.0}},
     "objects.0.blend: α is 1 everywhere (opacity 1, no texture alpha below 1), so it draws opaque"),
])
def test_a_map_or_blend_that_changes_nothing_is_a_warning(obj, fragment):
    if "texture" in obj:
        obj = {**obj, "texture": {**obj["texture"], "image": _opaque_png()}}
    scene = {**SCENE, "shadows": {"technique": "none"}, "lights": [{**LIGHT, "cast_shadows": False}], "objects": [obj]}
    assert scene_warnings(Scene.model_validate(scene)) == [fragment]
    # The same fields where they do change the image: no warning.
    live = {**obj, "material": {"emission": [0.5, 0.5, 0.5]}, "blend": {"opacity": 0.5}}
    if "texture" in live:
        live["texture"] = {**live["texture"], "alpha_cutoff": 0.9}
    assert scene_warnings(Scene.model_validate({**scene, "objects": [live]})) == []
