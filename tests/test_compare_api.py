"""POST /render/compare through the HTTP API."""
from __future__ import annotations

import base64
import io

import numpy as np
import pytest
from PIL import Image

from app.main import create_app
from app.settings import Settings
from fastapi.testclient import TestClient

pytestmark = pytest.mark.gl

BOX = {"width": 64, "height": 64, "shading": "flat", "objects": [{"shape": "box"}],
       "lights": [{"type": "directional", "direction": [0, 0, -1]}]}


def _image(uri: str) -> np.ndarray:
    assert uri.startswith("data:image/png;base64,")
    return np.asarray(Image.open(io.BytesIO(base64.b64decode(uri.split(",", 1)[1]))))


def _check_metrics(m: dict) -> None:
    assert set(m) == {"all", "interior", "masked_share", "shadow_state_wrong"}
    for k in ("all", "interior"):
        assert set(m[k]) == {"rmse", "psnr", "max", "over_1", "over_8"}


def _check_shape(j: dict, tessellated: bool = False) -> None:
    """The answer's fields; `same_tessellation` exactly where a primitive is shaded flat or Gouraud."""
    assert set(j) == {"render", "reference", "difference", "metrics", "features"} | ({"same_tessellation"} if tessellated else set())
    for part in ("render", "reference"):
        assert isinstance(j[part]["ms"], float) and j[part]["ms"] >= 0
    assert isinstance(j["difference"]["max_error"], float)
    _check_metrics(j["metrics"])
    if tessellated:
        same = j["same_tessellation"]
        assert set(same) == {"reference", "difference", "metrics"} and same["reference"]["ms"] >= 0
        _check_metrics(same["metrics"])
    assert all(isinstance(f, str) for f in j["features"])


@pytest.mark.parametrize("mode", ["flat", "gouraud"])
def test_flat_and_gouraud_are_measured_against_the_exact_surface_and_their_own_polygons(client, mode):
    """An 8 × 6 sphere: far from the exact sphere (what its tessellation costs), and within the suite's
    bound of the reference on its own polygons (what the GPU's rasterisation costs); Phong too."""
    scene = {"width": 96, "height": 96, "shading": mode, "lights": [{"type": "point", "position": [2, 3, 4]}],
             "objects": [{"shape": "sphere", "segments": 8, "rings": 6, "material": {"specular": 0.6, "shininess": 32}}]}
    r = client.post("/render/compare", json=scene)
    assert r.status_code == 200, r.text
    j = r.json()
    _check_shape(j, tessellated=True)
    exact, same = j["metrics"]["interior"], j["same_tessellation"]["metrics"]["interior"]
    assert exact["rmse"] > 5 / 255, exact
    assert same["rmse"] <= 2 / 255 and same["rmse"] < exact["rmse"] / 10, (same, exact)
    ref, poly = _image(j["reference"]["image"]), _image(j["same_tessellation"]["reference"]["image"])
    assert np.abs(ref.astype(int) - poly.astype(int)).max() > 40     # two different references
    phong = client.post("/render/compare", json={**scene, "shading": "phong"}).json()
    assert phong["same_tessellation"]["metrics"]["interior"]["rmse"] <= 2 / 255
    assert phong["same_tessellation"]["metrics"]["interior"]["rmse"] < phong["metrics"]["interior"]["rmse"]


def test_flat_box_head_on_is_exact(client):
    r = client.post("/render/compare", json=BOX)
    assert r.status_code == 200, r.text
    j = r.json()
    _check_shape(j)                 # a box's polygons are its exact surface: one reference
    m = j["metrics"]
    for k in ("all", "interior"):
        assert m[k]["max"] <= 1 / 255 + 1e-9 and m[k]["over_1"] == 0.0
    assert m["shadow_state_wrong"] is None
    render, ref = _image(j["render"]["image"]), _image(j["reference"]["image"])
    assert render.shape == ref.shape == (64, 64, 3)
    assert np.abs(render.astype(int) - ref.astype(int)).max() <= 1
    assert ref[32, 32].tolist() == [round(0.84 * 255)] * 3     # ambient 0.04 + diffuse 0.8
    diff = _image(j["difference"]["image"])
    assert diff.shape[0] > 64 and diff.shape[1] >= 64          # the legend below


def test_error_grows_as_segments_shrink(client):
    errs = []
    for seg in (64, 16, 6):
        scene = {"width": 64, "height": 64, "objects": [{"shape": "sphere", "segments": seg, "rings": max(seg // 2, 2),
                                                           "material": {"specular": 0.5}}],
                 "lights": [{"type": "point", "position": [2, 2, 4]}]}
        j = client.post("/render/compare", json=scene).json()
        errs.append(j["metrics"]["interior"]["rmse"])
        assert j["metrics"]["interior"]["psnr"] < 100
    assert errs[0] < errs[1] < errs[2], errs


def test_shadow_state_is_reported_when_a_light_casts(client):
    scene = {"width": 32, "height": 32, "camera": {"position": [0, 4, 3]},
             "lights": [{"type": "directional", "direction": [0, -1, 0], "cast_shadows": True}],
             "objects": [{"shape": "plane", "size": [4, 4]},
                         {"shape": "sphere", "transform": {"translate": [0, 1, 0]}, "radius": 0.5}]}
    j = client.post("/render/compare", json=scene).json()
    assert isinstance(j["metrics"]["shadow_state_wrong"], float)


def test_too_big_for_the_reference_is_a_422_naming_the_field():
    settings = Settings(reference_max_rays=1000, reference_max_triangles=10)
    with TestClient(create_app(settings)) as c:
        r = c.post("/render/compare", json={"width": 64, "height": 64, "objects": [{"shape": "sphere"}]})
        assert r.status_code == 422
        d = r.json()["detail"][0]
        assert d["loc"] == ["body", "width"] and "1000" in d["msg"]
        mesh = {"shape": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "faces": [[0, 1, 2]] * 11}
        r = c.post("/render/compare", json={"width": 8, "height": 8, "objects": [mesh]})
        assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "objects", 0]


def test_reference_time_limit_is_a_503():
    settings = Settings(reference_timeout_s=1e-6)
    with TestClient(create_app(settings)) as c:
        r = c.post("/render/compare", json=BOX)
        assert r.status_code == 503 and "time limit" in r.json()["detail"]


def test_invalid_scene_is_a_422(client):
    r = client.post("/render/compare", json={"width": -1})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"][:2] == ["body", "width"]


SHADOWED = {"width": 80, "height": 80, "camera": {"position": [0, 4, 4]},
            "lights": [{"type": "spot", "position": [1.5, 4, 1], "direction": [-1.5, -4, -1], "cutoff": 40,
                        "cast_shadows": True}],
            "shadows": {"map_size": 2048},
            "objects": [{"shape": "plane", "size": [5, 5]},
                        {"shape": "sphere", "segments": 256, "rings": 128, "radius": 0.6,
                         "transform": {"translate": [0, 0.8, 0]}}]}


def test_shadowed_scene_agrees_and_reports_its_lit_shadowed_state(client):
    j = client.post("/render/compare", json=SHADOWED).json()
    _check_shape(j, tessellated=True)
    m = j["metrics"]
    assert m["interior"]["rmse"] <= 2 / 255 and m["interior"]["max"] <= 8 / 255 + 1e-9, m
    assert 0.0 < m["masked_share"] < 0.3
    assert isinstance(m["shadow_state_wrong"], float) and m["shadow_state_wrong"] < 0.01, m
    assert "shadow_technique_map" in j["features"]
    ref = _image(j["reference"]["image"])
    plane_dark = (ref[..., 0] < 20).mean()                 # the shadow on the plane keeps only ambient
    assert 0.02 < plane_dark < 0.5, plane_dark
    # A coarse buffer gets more of the shadow's outline wrong, on more pixels.
    coarse = client.post("/render/compare", json={**SHADOWED, "shadows": {"map_size": 64}}).json()["metrics"]
    assert coarse["shadow_state_wrong"] > 2 * m["shadow_state_wrong"] and coarse["all"]["rmse"] > m["all"]["rmse"]


def test_textured_scene_agrees(client):
    scene = {"width": 80, "height": 80, "camera": {"position": [0, 3, 2.5]},
             "lights": [{"type": "point", "position": [1, 3, 2]}],
             "objects": [{"shape": "plane", "size": [3, 3], "material": {"specular": 0.4, "shininess": 20},
                          "texture": {"procedural": {"kind": "checker", "scale": 6,
                                                     "colors": [[0.9, 0.2, 0.1], [0.1, 0.3, 0.9]]}}}]}
    j = client.post("/render/compare", json=scene).json()
    _check_shape(j)
    m = j["metrics"]
    assert m["interior"]["rmse"] <= 2 / 255 and m["interior"]["max"] <= 8 / 255 + 1e-9, m
    assert m["interior"]["psnr"] > 45 and m["shadow_state_wrong"] is None
    assert {"texture_checker", "use_texture"} <= set(j["features"]), j["features"]
    ref = _image(j["reference"]["image"])
    assert ref[..., 0].max() > 3 * ref[..., 0].min() + 30 and ref[..., 2].max() > 100    # both colours show
    # The same plane with an image of its checker at 12×12 texels, linearly filtered, blurs every edge:
    # the reference of that scene is that image, so GPU and reference still agree.
    img = np.where((np.add.outer(np.arange(12) // 2, np.arange(12) // 2) % 2 == 0)[..., None],
                   np.array([230, 51, 26], np.uint8), np.array([26, 77, 230], np.uint8)).astype(np.uint8)
    buf = io.BytesIO()
    Image.fromarray(img).save(buf, format="PNG")
    uri = "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()
    scene["objects"][0]["texture"] = {"image": uri, "filter": "linear", "wrap": "mirror"}
    m2 = client.post("/render/compare", json=scene).json()["metrics"]
    assert m2["interior"]["rmse"] <= 2 / 255 and m2["interior"]["max"] <= 8 / 255 + 1e-9, m2


def test_the_polygons_the_reference_traces_are_bounded_before_it_traces():
    """The probe traces a flat or Gouraud primitive's polygons: they count against
    reference_max_triangles (a 422); /render/compare leaves its second reference out instead."""
    sphere = {"width": 16, "height": 16, "objects": [{"shape": "sphere", "segments": 64, "rings": 32}]}
    with TestClient(create_app(Settings(reference_max_triangles=1000))) as c:
        r = c.post("/render/probe", json={"scene": {**sphere, "shading": "flat"}, "pixels": [[8, 8]]})
        assert r.status_code == 422 and r.json()["detail"][0]["type"] == "reference_too_large", r.text
        ok = c.post("/render/probe", json={"scene": sphere, "pixels": [[8, 8]]})     # phong: the exact sphere
        assert ok.status_code == 200, ok.text
        j = c.post("/render/compare", json={**sphere, "shading": "flat"}).json()
        assert "same_tessellation" not in j and j["metrics"]["interior"]["rmse"] < 0.2
