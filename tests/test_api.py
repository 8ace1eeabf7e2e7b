"""The HTTP API through FastAPI's TestClient."""
from __future__ import annotations

import io
import json

import numpy as np
import pytest
from PIL import Image

from renderer.limits import Limits

pytestmark = pytest.mark.gl

SPHERE = {"width": 64, "height": 64, "objects": [{"shape": "sphere"}]}


def test_render_png_with_headers(client):
    r = client.post("/render", json=SPHERE)
    assert r.status_code == 200
    assert r.headers["content-type"] == "image/png"
    img = Image.open(io.BytesIO(r.content))
    assert img.size == (64, 64) and img.mode == "RGB"
    stages = [s.split(";")[0] for s in r.headers["server-timing"].split(", ")]
    assert stages[:2] == ["validate", "queue"] and {"geometry", "draw", "readback", "encode"} <= set(stages)
    assert "shadow" not in stages
    feats = r.headers["x-render-features"]
    assert "shading_phong" in feats and "num_dir_lights=1" in feats


@pytest.mark.parametrize("fmt,mime", [("jpeg", "image/jpeg"), ("webp", "image/webp")])
def test_other_formats(client, fmt, mime):
    r = client.post("/render", json={**SPHERE, "output": {"format": fmt, "quality": 80}})
    assert r.status_code == 200 and r.headers["content-type"] == mime
    assert Image.open(io.BytesIO(r.content)).size == (64, 64)


def test_alpha_background(client):
    r = client.post("/render", json={**SPHERE, "output": {"alpha": True}})
    img = np.asarray(Image.open(io.BytesIO(r.content)))
    assert img.shape == (64, 64, 4)
    assert img[0, 0, 3] == 0 and img[32, 32, 3] == 255


def test_compression_choice_same_pixels(client):
    fast = client.post("/render", json={**SPHERE, "output": {"compression": "fast"}})
    small = client.post("/render", json={**SPHERE, "output": {"compression": "small"}})
    a = np.asarray(Image.open(io.BytesIO(fast.content)))
    b = np.asarray(Image.open(io.BytesIO(small.content)))
    assert np.array_equal(a, b) and len(small.content) <= len(fast.content)


def test_srgb_encoding_of_background(client):
    r = client.post("/render", json={"width": 4, "height": 4, "background": 0.2, "output": {"encoding": "srgb"}})
    px = np.asarray(Image.open(io.BytesIO(r.content)))[0, 0]
    expected = round((1.055 * 0.2 ** (1 / 2.4) - 0.055) * 255)
    assert abs(int(px[0]) - expected) <= 1


def test_multisampling_reports_samples_used(client):
    r = client.post("/render", json={**SPHERE, "output": {"samples": 8}})
    assert r.status_code == 200
    feats = r.headers["x-render-features"]
    assert "samples=" in feats
    dev = client.get("/readyz").json()["device"]["max_samples"]
    if dev < 8:
        assert f"samples={dev} (asked 8)" in feats


def test_multisampling_smooths_edges(client):
    one = np.asarray(Image.open(io.BytesIO(client.post("/render", json=SPHERE).content)))[..., 0]
    four = np.asarray(Image.open(io.BytesIO(client.post("/render", json={**SPHERE, "output": {"samples": 4}}).content)))[..., 0]
    partial = lambda a: ((a > 0) & (a < 20)).sum()
    assert partial(four) > partial(one)


def test_healthz_and_readyz(client):
    assert client.get("/healthz").json() == {"status": "ok"}
    r = client.get("/readyz")
    assert r.status_code == 200 and r.json()["status"] == "ready"


def test_openapi_documents_the_scene(client):
    spec = client.get("/openapi.json").json()
    scene = spec["components"]["schemas"]["Scene"]
    assert "lights" in scene["properties"] and "description" in scene["properties"]["lights"]
    body = spec["paths"]["/render"]["post"]["requestBody"]["content"]["application/json"]["schema"]
    assert body == {"$ref": "#/components/schemas/Scene"}
    assert client.get("/docs").status_code == 200


def _post_raw(client, text):
    return client.post("/render", content=text.encode(), headers={"content-type": "application/json"})


def _locs(r):
    assert r.status_code == 422, r.text
    return [tuple(e["loc"]) for e in r.json()["detail"]]


@pytest.mark.parametrize("text,loc", [
    ('{"width": NaN}', ("body", "width")),
    ('{"ambient": Infinity}', ("body", "ambient")),
    ('{"ambient": [0.1, -Infinity, 0]}', ("body", "ambient", 1)),
    ('{"camera": {"fov": 1e400}}', ("body", "camera", "fov")),
    ('{"background": [0, -0.1, 0]}', ("body", "background", 1)),
    ('{"lights": [{"type": "directional", "direction": [0, 0, 0]}]}', ("body", "lights", 0, "direction")),
    ('{"camera": {"position": [1, 2, 3], "target": [1, 2, 3]}}', ("body", "camera")),
    ('{"objects": [{"shape": "teapot"}]}', ("body", "objects", 0, "shape")),
    ('{"objects": [{"shape": "sphere", "colour": 1}]}', ("body", "objects", 0, "colour")),
    ('{"wdith": 5}', ("body", "wdith")),
    ('{"width": 4097}', ("body", "width")),
    ('{"width": 0}', ("body", "width")),
    ('{"objects": [{"shape": "sphere", "material": {"shininess": -1}}]}',
     ("body", "objects", 0, "material", "shininess")),
    ('{"objects": [{"shape": "box", "transform": {"scale": [1, 0, 1]}}]}',
     ("body", "objects", 0, "transform", "scale")),
    ('{"lights": [{"type": "spot", "position": [0,0,0], "direction": [0,-1,0], "cutoff": 91}]}',
     ("body", "lights", 0, "cutoff")),
    ('{"lights": [{"type": "point", "position": [0,0,0], "attenuation": [0, 0, 0]}]}',
     ("body", "lights", 0, "attenuation")),
    ('{"output": {"samples": 3}}', ("body", "output", "samples")),
    ('{"output": {"format": "jpeg", "alpha": true}}', ("body", "output")),
    ('{"objects": [{"shape": "mesh", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "faces": [[0,1,3]]}]}',
     ("body", "objects", 0)),
])
def test_rejections_name_the_field(client, text, loc):
    locs = _locs(_post_raw(client, text))
    assert loc in locs, locs


def test_too_many_lights_and_objects(client):
    lights = [{"type": "directional", "direction": [0, -1, 0]}] * 17
    r = client.post("/render", json={"lights": lights})
    assert r.status_code == 422 and "17 lights" in r.text
    over = Limits().max_objects + 1
    r = client.post("/render", json={"objects": [{"shape": "box"}] * over})
    assert r.status_code == 422 and f"{over} objects" in r.text


def test_homogeneous_light_form(client, render):
    a = render({"width": 32, "height": 32, "objects": [{"shape": "sphere"}],
                "lights": [{"position": [1, 1, 1, 0]}]})
    b = render({"width": 32, "height": 32, "objects": [{"shape": "sphere"}],
                "lights": [{"type": "directional", "direction": [-1, -1, -1]}]})
    assert np.array_equal(a, b)
    c = render({"width": 32, "height": 32, "objects": [{"shape": "sphere"}], "lights": [{"position": [1, 2, 3, 1]}]})
    d = render({"width": 32, "height": 32, "objects": [{"shape": "sphere"}],
                "lights": [{"type": "point", "position": [1, 2, 3]}]})
    assert np.array_equal(c, d)
    r = client.post("/render", json={"lights": [{"position": [1, 2, 3, 2]}]})
    assert r.status_code == 422


def test_not_json_and_bad_json(client):
    r = client.post("/render", content=b"width=3", headers={"content-type": "application/x-www-form-urlencoded"})
    assert r.status_code == 415
    r = _post_raw(client, '{"width": ')
    assert r.status_code == 422 and "invalid JSON" in r.text
    r = _post_raw(client, "[" * 100000 + "]" * 100000)
    assert r.status_code == 422


def test_empty_lights_means_no_lights(render):
    img = render({"width": 16, "height": 16, "lights": [], "objects": [{"shape": "sphere"}]})
    # only the ambient term: 0.2 · 0.2 = 0.04
    assert img[8, 8, 0] == round(0.04 * 255)


def test_zero_objects_is_background(render):
    img = render({"width": 8, "height": 8, "background": [0.5, 0.25, 1]})
    assert tuple(img[3, 3]) == (128, 64, 255)


def test_fast_encodes_run_on_the_render_thread_and_give_the_same_bytes(client, monkeypatch):
    from app.routes import render as route
    from renderer.scene import Scene

    assert route.encodes_inline(Scene.model_validate(SPHERE))
    assert route.encodes_inline(Scene.model_validate({**SPHERE, "output": {"format": "jpeg"}}))
    assert not route.encodes_inline(Scene.model_validate({**SPHERE, "output": {"compression": "small"}}))
    assert not route.encodes_inline(Scene.model_validate({**SPHERE, "output": {"format": "webp"}}))
    assert route.encodes_inline(Scene.model_validate({**SPHERE, "width": 4096, "height": 4096}))
    assert not route.encodes_inline(Scene.model_validate({**SPHERE, "width": 1025, "height": 1024,
                                                          "output": {"format": "jpeg"}}))
    jpeg = {**SPHERE, "output": {"format": "jpeg"}}
    inline = client.post("/render", json=jpeg)
    monkeypatch.setattr(route, "INLINE_ENCODE_PIXELS", 0)   # the same scene through the encoder process
    pooled = client.post("/render", json=jpeg)
    assert inline.status_code == pooled.status_code == 200
    assert inline.content == pooled.content
    for r in (inline, pooled):
        stages = [s.split(";")[0] for s in r.headers["server-timing"].split(", ")]
        assert stages[:2] == ["validate", "queue"] and stages[-1] == "encode"
