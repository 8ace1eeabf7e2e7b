"""POST /render/probe: the lighting equation at chosen pixels, from the exact reference.

Over scenes of every shading mode, specular model, light type, shadow
technique, texture mode and bump: the terms sum to `color`, `value` is the
reference image's pixel, `gpu` agrees with `value` within the suite's bound on
interior pixels, background pixels have no hit; Flat and Gouraud pixels name
the centroid or corners the equation was evaluated at; hand-computed pixels
equal the lecture's formula term by term; over-long and outside pixel lists
are 422s.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from support.exact import shade, unit
from support.texturing import png_uri
from support.gpu_reference_suite import IMAGE, NOISE, _grid_mesh, _uv_sphere_mesh
from renderer.reference import render_reference
from renderer.reference.metrics import interior_mask
from renderer.scene import Scene

pytestmark = pytest.mark.gl

SIDE = 32
# Coarse meshes, so that a 32 × 32 image keeps flat facets wider than their masked borders.
BALL = _uv_sphere_mesh(10, 6)
GROUND = _grid_mesh(1, 4.0)
TOLERANCE = 8           # tests/support/gpu_reference_suite.py: interior max ≤ 8/255 on every scene

POINT = {"type": "point", "position": [1.5, 3, 2], "attenuation": [1, 0.05, 0.02], "cast_shadows": True}
DIRECTIONAL = {"type": "directional", "direction": [-1, -2.5, 0.6], "cast_shadows": True}
SPOT = {"type": "spot", "position": [1, 3.5, 1.5], "direction": [-1, -3.5, -1.5], "cutoff": 40, "exponent": 3,
        "penumbra": 0.3, "cast_shadows": True}
FILL = {"type": "directional", "direction": [1, -0.5, -1], "intensity": 0.3, "ambient": [0.05, 0.04, 0.03]}
LIGHTS = {"point": POINT, "directional": DIRECTIONAL, "spot": SPOT}
SHADOWS = {"hard": {"technique": "map", "filter": "hard", "map_size": 2048},
           "pcf": {"technique": "map", "filter": "pcf", "map_size": 2048},
           "planar": {"technique": "planar", "plane": {"point": [0, -0.8, 0], "normal": [0, 1, 0]}}}
TEXTURES = {"none": None,
            "modulate": {"image": IMAGE, "filter": "linear", "repeat": [2, 1]},
            "replace": {"procedural": {**NOISE["procedural"], "colors": [[0.9, 0.6, 0.2], [0.2, 0.3, 0.8]]},
                        "mode": "replace"}}
GROUND_TEXTURE = {"image": IMAGE, "filter": "mipmap", "repeat": [3, 3]}
BUMP = {"height": NOISE, "strength": 0.1}


def _scene(mode: str, lighting: str, light: str, shadow: str, texture: str, bump: bool) -> dict:
    ball = {**BALL, "transform": {"scale": [0.9, 0.9, 0.9], "translate": [0, 0.1, 0]},
            "material": {"color": [0.9, 0.5, 0.3], "specular": 0.5, "shininess": 20, "emission": [0.02, 0, 0.03]}}
    if TEXTURES[texture] is not None:
        ball["texture"] = TEXTURES[texture]
    if bump:
        ball["bump"] = BUMP
    ground = {**GROUND, "transform": {"translate": [0, -0.8, 0]}, "texture": GROUND_TEXTURE,
              "material": {"specular": 0.2, "shininess": 8}}
    return {"width": SIDE, "height": SIDE, "shading": mode, "lighting": lighting,
            "camera": {"position": [0.3, 1.6, 2.6], "target": [0, -0.2, 0]},
            "lights": [LIGHTS[light], FILL], "objects": [ball, ground], "shadows": SHADOWS[shadow]}


def _holes() -> np.ndarray:
    """RGBA (8, 8, 4): a grey floor tile with a checker of transparent cells."""
    img = np.full((8, 8, 4), 180, np.uint8)
    img[..., 3] = np.where((np.indices((8, 8)) // 2).sum(axis=0) % 2 == 0, 255, 0)
    return img


MODES = ("flat", "gouraud", "phong")
LIGHT_TYPES = ("point", "directional", "spot")
# Two orthogonal Latin squares over (mode, light type): every mode and every light type meets every
# shadow technique and every texture mode; the specular model and bump alternate.
MATRIX = [(m, "blinn_phong" if (i + j) % 2 else "phong", lt, ("hard", "pcf", "planar")[(i + j) % 3],
           ("none", "modulate", "replace")[(i + 2 * j) % 3], (i + j) % 2 == 0)
          for i, m in enumerate(MODES) for j, lt in enumerate(LIGHT_TYPES)]
ANALYTIC = [  # analytic shapes (exact in every mode) under other outputs and layers
    {"width": SIDE, "height": SIDE, "objects": [
        {"shape": "sphere", "segments": 256, "rings": 128, "material": {"specular": 0.6, "shininess": 30},
         "texture": {"image": IMAGE, "filter": "linear"}, "bump": BUMP},
        {"shape": "plane", "size": [4, 4], "transform": {"translate": [0, -1, 0]}, "texture": GROUND_TEXTURE}],
     "camera": {"position": [0, 1.5, 4]}, "lights": [SPOT, FILL], "output": {"encoding": "srgb", "alpha": True}},
    *({"width": SIDE, "height": SIDE, "objects": [
        {"shape": "sphere", "segments": 256, "rings": 128, "material": {"specular": 0.6, "shininess": 30},
         "texture": {"image": IMAGE, "filter": "linear"}}],
       "lights": [POINT, FILL], "output": {"layer": layer}} for layer in ("ambient", "diffuse", "specular")),
    # A normal-mapped, emission-mapped, blended sphere over a cut-out floor: the probe explains the nearest
    # surface, names what it was blended over, and its value is the reference's composite.
    {"width": SIDE, "height": SIDE, "objects": [
        {"shape": "sphere", "segments": 256, "rings": 128,
         "material": {"specular": 0.5, "shininess": 20, "emission": [0.5, 0.4, 0.3]},
         "emission_map": {"procedural": {"kind": "stripes", "scale": 5}},
         "bump": {"normal": {"image": IMAGE, "filter": "linear"}, "strength": 0.6}, "blend": {"opacity": 0.6}},
        {"shape": "plane", "size": [4, 4], "transform": {"translate": [0, -1, 0]},
         "texture": {"image": png_uri(_holes()), "filter": "nearest", "alpha_cutoff": 0.5}}],
     "camera": {"position": [0, 1.5, 4]}, "background": [0.1, 0.2, 0.4], "lights": [SPOT, FILL]},
]


def _pixels(ref) -> list[list[int]]:
    """Up to 64 pixels: interior hits spread over the image first, then others and the background."""
    interior = interior_mask(ref, ref.pixels) & (ref.ids >= 0)
    rng = np.random.default_rng(1)
    inside = np.argwhere(interior)[:, ::-1]
    others = np.argwhere(~interior)[:, ::-1]
    pick = list(inside[rng.permutation(len(inside))[:48]]) + list(others[rng.permutation(len(others))[:16]])
    return [[int(x), int(y)] for x, y in pick]


def _sum(terms: dict) -> np.ndarray:
    total = np.asarray(terms["emission"]) + np.asarray(terms["global_ambient"])
    for light in terms["lights"]:
        total = total + np.asarray(light["ambient"]) + np.asarray(light["diffuse"]) + np.asarray(light["specular"])
    return total


def _check_pixel(p: dict, scene: Scene, ref) -> None:
    x, y = p["pixel"]
    assert p["value"] == ref.pixels[y, x].tolist(), p
    if p["hit"] is None:
        assert ref.ids[y, x] == -1
        assert p["terms"] is None and p["view"] is None and p["shading"] is None
        assert p["color"] == list(scene.background)
        return
    assert p["hit"]["object"] == ref.ids[y, x]
    terms = p["terms"]
    texture = terms["texture"]
    if texture is not None and texture["mode"] == "replace" and scene.output.layer in ("combined", "ambient"):
        expected = np.asarray(texture["color"])            # T alone: no lit terms
        assert not _sum(terms).any()
    else:
        expected = _sum(terms)
    np.testing.assert_allclose(p["color"], expected, rtol=0, atol=1e-9)
    assert abs(np.linalg.norm(p["hit"]["normal"]) - 1) < 1e-9 and abs(np.linalg.norm(p["view"]) - 1) < 1e-9
    for light in terms["lights"]:
        assert light["visibility"] in (0.0, 1.0)
        if light["visibility"] == 0:
            assert not any(light["diffuse"]) and not any(light["specular"])


def _probe(client, scene: dict, pixels: list) -> dict:
    r = client.post("/render/probe", json={"scene": scene, "pixels": pixels})
    assert r.status_code == 200, r.text
    return r.json()


@pytest.mark.parametrize("case", MATRIX + ANALYTIC, ids=[f"{m}-{l}-{t}-{s}-{x}{'-bump' * b}" for m, l, t, s, x, b in MATRIX]
                         + ["analytic-srgb-alpha", "layer-ambient", "layer-diffuse", "layer-specular",
                            "maps-blend-cutout"])
def test_terms_sum_to_color_and_value_matches_reference_and_gpu(client, case):
    raw = _scene(*case) if isinstance(case, tuple) else case
    scene = Scene.model_validate(raw)
    ref = render_reference(scene)
    pixels = _pixels(ref)
    j = _probe(client, raw, pixels)
    assert j["tolerance"] == TOLERANCE and j["lighting"] == scene.lighting and j["layer"] == scene.output.layer
    interior = interior_mask(ref, ref.pixels)
    compared = 0
    for p, asked in zip(j["pixels"], pixels):
        assert p["pixel"] == asked
        _check_pixel(p, scene, ref)
        x, y = asked
        assert len(p["gpu"]) == len(p["value"]) == (4 if scene.output.alpha else 3)
        if interior[y, x]:
            assert np.abs(np.subtract(p["gpu"], p["value"])).max() <= TOLERANCE, p
            compared += p["hit"] is not None
    assert compared >= 10, "too few interior hits probed"
    hits = [p for p in j["pixels"] if p["hit"] is not None]
    assert any(p["hit"] is None for p in j["pixels"]), "no background pixel probed"
    if isinstance(case, tuple):
        mode, _, _, _, texture, _ = case
        ball = [p for p in hits if p["hit"]["object"] == 0]
        assert {p["shading"]["mode"] for p in hits} == {mode}
        if texture != "none":
            assert {p["terms"]["texture"]["mode"] for p in ball} == {texture}
        assert any(p["terms"]["lights"][0]["visibility"] == 0 for p in hits), "no shadowed pixel probed"
        assert any(p["terms"]["lights"][0]["visibility"] == 1 for p in hits)


def test_a_shadowed_pixel_keeps_only_ambient_and_emission(client):
    raw = _scene("phong", "phong", "directional", "hard", "none", False)
    raw["lights"] = [DIRECTIONAL]
    raw["objects"][1]["material"]["emission"] = [0.01, 0.02, 0.0]
    scene = Scene.model_validate(raw)
    ref = render_reference(scene)
    dark = np.argwhere((ref.visibility[..., 0] == 0) & (ref.ids == 1) & interior_mask(ref, ref.pixels))
    assert len(dark)
    y, x = dark[len(dark) // 2]
    p = _probe(client, raw, [[int(x), int(y)]])["pixels"][0]
    light = p["terms"]["lights"][0]
    assert light["visibility"] == 0 and light["n_dot_l"] > 0    # facing the light, but behind the ball
    assert not any(light["diffuse"]) and not any(light["specular"])
    ka = np.asarray(p["terms"]["material"]["ambient"])
    t = np.asarray(p["terms"]["texture"]["color"])
    np.testing.assert_allclose(p["terms"]["emission"], t * [0.01, 0.02, 0.0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(p["color"], t * ([0.01, 0.02, 0.0] + ka * np.asarray(scene.ambient)), rtol=0, atol=1e-12)


def _corners(mesh: dict, transform: np.ndarray, tri: int) -> np.ndarray:
    v = np.asarray(mesh["vertices"], dtype=np.float64)[mesh["faces"][tri]]
    return v @ transform[:3, :3].T + transform[:3, 3]


@pytest.mark.parametrize("mode", ["flat", "gouraud"])
def test_flat_and_gouraud_say_where_the_equation_was_evaluated(client, mode):
    raw = _scene(mode, "phong", "point", "hard", "modulate", False)
    scene = Scene.model_validate(raw)
    ref = render_reference(scene)
    j = _probe(client, raw, _pixels(ref))
    M = scene.objects[0].transform.to_matrix()
    seen = 0
    for p in j["pixels"]:
        if p["hit"] is None or p["hit"]["object"] != 0:
            continue
        seen += 1
        sh = p["shading"]
        corners = _corners(BALL, M, p["hit"]["triangle"])
        t = np.asarray(p["terms"]["texture"]["color"])
        if mode == "flat":
            assert sh["evaluated_at"] == "centroid" and len(sh["points"]) == 1
            np.testing.assert_allclose(sh["points"][0]["point"], corners.mean(0), atol=1e-12)
            assert sh["points"][0]["normal"] == p["hit"]["normal"]
            light = p["terms"]["lights"][0]
            L = unit(np.asarray(POINT["position"]) - corners.mean(0))   # L at the centroid, not at the hit
            np.testing.assert_allclose(light["L"], L, atol=1e-12)
            continue
        assert sh["evaluated_at"] == "vertices" and len(sh["points"]) == 3
        np.testing.assert_allclose([q["point"] for q in sh["points"]], corners, atol=1e-12)
        w = np.asarray([q["weight"] for q in sh["points"]])
        assert abs(w.sum() - 1) < 1e-12 and (w >= -1e-12).all()
        np.testing.assert_allclose(w @ corners, p["hit"]["point"], atol=1e-9)   # the weights place the hit
        for i, light in enumerate(p["terms"]["lights"]):
            assert light["L"] is None and light["n_dot_l"] is None                # evaluated at the corners
            vis = light["visibility"]
            for key, shown in (("diffuse", t), ("specular", 1.0)):
                at_corners = np.asarray([q["lights"][i][key] for q in sh["points"]])
                np.testing.assert_allclose(light[key], vis * (w @ at_corners) * shown, rtol=0, atol=1e-12)
    assert seen >= 10


def _head_on(light: dict, **scene) -> dict:
    # 33 × 33: the middle pixel's centre is the image's centre, on the axis of the camera at +z.
    return {"width": 33, "height": 33, "ambient": [0.1, 0.2, 0.3], "lights": [light],
            "objects": [{"shape": "sphere", "material": {"color": [0.9, 0.6, 0.3], "ambient": 0.5, "diffuse": 0.8,
                                                         "specular": 0.4, "shininess": 16,
                                                         "emission": [0.01, 0.02, 0.03]}}], **scene}


def test_head_on_sphere_centre_under_a_directional_light_is_the_closed_form(client):
    raw = _head_on({"type": "directional", "direction": [0, 0, -1], "color": [1, 0.9, 0.8], "intensity": 0.9})
    p = _probe(client, raw, [[16, 16]])["pixels"][0]
    assert p["hit"]["point"] == pytest.approx([0, 0, 1], abs=1e-12)
    assert p["hit"]["normal"] == pytest.approx([0, 0, 1], abs=1e-12) and p["view"] == pytest.approx([0, 0, 1])
    t = p["terms"]
    light = t["lights"][0]
    # N = L = V = R = +z: N·L = R·V = 1, no falloff.
    assert light["L"] == pytest.approx([0, 0, 1]) and light["distance"] is None
    assert light["n_dot_l"] == pytest.approx(1) and light["r_dot_v"] == pytest.approx(1)
    assert light["attenuation"] == 1 and light["spot"] == 1 and light["visibility"] == 1
    color = np.array([0.9, 0.6, 0.3])
    k_a, k_d, k_s = 0.5 * color, 0.8 * color, np.full(3, 0.4)
    I = 0.9 * np.array([1, 0.9, 0.8])
    np.testing.assert_allclose(t["emission"], [0.01, 0.02, 0.03], atol=1e-15)
    np.testing.assert_allclose(t["global_ambient"], k_a * [0.1, 0.2, 0.3], atol=1e-15)
    np.testing.assert_allclose(light["ambient"], 0, atol=0)
    np.testing.assert_allclose(light["diffuse"], k_d * I, atol=1e-15)
    np.testing.assert_allclose(light["specular"], k_s * I, atol=1e-15)
    expected = np.array([0.01, 0.02, 0.03]) + k_a * [0.1, 0.2, 0.3] + k_d * I + k_s * I
    np.testing.assert_allclose(p["color"], expected, atol=1e-14)
    assert p["value"] == np.round(np.clip(expected, 0, 1) * 255).tolist()
    assert np.abs(np.subtract(p["gpu"], p["value"])).max() <= 1


@pytest.mark.parametrize("lighting", ["phong", "blinn_phong"])
def test_an_attenuated_spot_light_off_axis_is_the_lecture_formula(client, lighting):
    """A pixel off the centre under a spot light with falloff: every factor against tests/support/exact.py."""
    light = {"type": "spot", "position": [1, 1.5, 3], "direction": [-1, -1.5, -2.5], "cutoff": 30, "exponent": 4,
             "penumbra": 0.5, "attenuation": [0.8, 0.1, 0.05], "ambient": [0.02, 0.03, 0.04], "specular": [1, 1, 0.5]}
    raw = _head_on(light, lighting=lighting, camera={"position": [0, 0, 5]})
    x, y = 19, 14
    p = _probe(client, raw, [[x, y]])["pixels"][0]
    from support.exact import camera_ray, hit_sphere
    o, d = camera_ray({"position": [0, 0, 5]}, 33, 33, x, y)
    P = hit_sphere(o, d, [0, 0, 0], 1.0)
    N, V = unit(P), unit(o - P)
    np.testing.assert_allclose(p["hit"]["point"], P, atol=1e-12)
    np.testing.assert_allclose(p["view"], V, atol=1e-12)
    to = np.asarray(light["position"]) - P
    dist = np.linalg.norm(to)
    L = to / dist
    cosb = unit(light["direction"]) @ -L
    e0, e1 = math.cos(math.radians(30)), math.cos(math.radians(15))
    s = min(max((cosb - e0) / (e1 - e0), 0), 1)
    f_spot = cosb ** 4 * s * s * (3 - 2 * s)
    f_att = 1 / (0.8 + 0.1 * dist + 0.05 * dist * dist)
    got = p["terms"]["lights"][0]
    np.testing.assert_allclose(got["L"], L, atol=1e-12)
    assert got["distance"] == pytest.approx(dist, abs=1e-12)
    assert got["attenuation"] == pytest.approx(f_att, abs=1e-12) and got["spot"] == pytest.approx(f_spot, abs=1e-12)
    assert 0 < got["spot"] < 1            # inside the penumbra: the factor is partial
    assert got["n_dot_l"] == pytest.approx(N @ L, abs=1e-12)
    spec_dot = N @ unit(L + V) if lighting == "blinn_phong" else (2 * (N @ L) * N - L) @ V
    assert got["n_dot_h" if lighting == "blinn_phong" else "r_dot_v"] == pytest.approx(spec_dot, abs=1e-12)
    assert ("r_dot_v" if lighting == "blinn_phong" else "n_dot_h") not in got
    color = np.array([0.9, 0.6, 0.3])
    k_d, k_s = 0.8 * color, np.full(3, 0.4)
    np.testing.assert_allclose(got["diffuse"], k_d * f_att * f_spot * (N @ L), atol=1e-12)
    np.testing.assert_allclose(got["specular"], k_s * np.array([1, 1, 0.5]) * f_att * f_spot * spec_dot ** 16,
                               atol=1e-12)
    np.testing.assert_allclose(got["ambient"], 0.5 * color * light["ambient"], atol=1e-15)
    whole = shade(P, N, V, raw["lights"], 0.5 * color, k_d, k_s, 16, raw["ambient"],
                  model="phong" if lighting == "phong" else "blinn", emission=[0.01, 0.02, 0.03])
    np.testing.assert_allclose(p["color"], whole, atol=1e-12)


def test_pixel_lists_over_the_limit_or_outside_the_image_are_422s(client):
    scene = {"width": SIDE, "height": 16, "objects": [{"shape": "sphere"}]}
    r = client.post("/render/probe", json={"scene": scene, "pixels": [[1, 1]] * 65})
    assert r.status_code == 422
    d = r.json()["detail"][0]
    assert d["loc"] == ["body", "pixels"] and "64" in d["msg"] + str(d.get("ctx"))
    assert client.post("/render/probe", json={"scene": scene, "pixels": [[1, 1]] * 64}).status_code == 200
    r = client.post("/render/probe", json={"scene": scene, "pixels": [[0, 0], [SIDE, 3], [4, -1], [31, 15]]})
    assert r.status_code == 422
    detail = r.json()["detail"]
    assert [d["loc"] for d in detail] == [["body", "pixels", 1], ["body", "pixels", 2]]
    assert f"{SIDE}×16" in detail[0]["msg"]
    for bad, loc in (([], ["body", "pixels"]), ([[1.5, 2]], ["body", "pixels", 0, 0]), ([[1, 2, 3]], ["body", "pixels", 0])):
        r = client.post("/render/probe", json={"scene": scene, "pixels": bad})
        assert r.status_code == 422 and r.json()["detail"][0]["loc"] == loc, r.text


def test_the_body_is_validated_as_render_validates_scenes(client):
    r = client.post("/render/probe", json={"scene": {"width": 0}, "pixels": [[0, 0]]})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "scene", "width"]
    r = client.post("/render/probe", json={"pixels": [[0, 0]]})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "scene"]
    r = client.post("/render/probe", json={"scene": {}, "pixels": [[0, 0]], "extra": 1})
    assert r.status_code == 422
    r = client.post("/render/probe", json={"scene": {"output": {"layer": "normal"}}, "pixels": [[0, 0]]})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "scene", "output", "layer"]
    r = client.post("/render/probe", content=b'{"scene": {}, "pixels": [[0, 0]]}', headers={"content-type": "text/plain"})
    assert r.status_code == 415


def test_the_probe_is_in_the_openapi_document(client):
    spec = client.get("/openapi.json").json()
    op = spec["paths"]["/render/probe"]["post"]
    schema = op["requestBody"]["content"]["application/json"]["schema"]
    assert schema["properties"]["scene"]["$ref"] == "#/components/schemas/Scene"
    assert schema["properties"]["pixels"]["maxItems"] == 64
    assert op["responses"]["200"]["content"]["application/json"]["schema"]["$ref"].endswith("/ProbeResponse")


def test_a_large_probe_body_is_validated_in_a_worker_process(client):
    """Bodies over INLINE_BYTES go to the validation workers: the probe request comes back from one whole."""
    from app.validation import INLINE_BYTES
    body = json.dumps({"scene": _head_on({"type": "directional", "direction": [0, 0, -1]}), "pixels": [[16, 16], [0, 0]]})
    padded = body[:-1] + " " * (INLINE_BYTES + 1024) + "}"
    r = client.post("/render/probe", content=padded.encode(), headers={"content-type": "application/json"})
    assert r.status_code == 200, r.text
    small = _probe(client, json.loads(body)["scene"], [[16, 16], [0, 0]])
    assert r.json() == small
    r = client.post("/render/probe", content=padded.replace("[0, 0]", "[0, 99]").encode(),
                    headers={"content-type": "application/json"})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "pixels", 1]


def _same(a, b, path="") -> None:
    """a equals b, numbers within 1e-12 (another machine's float64 may round its last bit differently)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), path
        for k in a:
            _same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert abs(a - b) <= 1e-12, (path, a, b)
    else:
        assert a == b, (path, a, b)


def test_the_documented_example_is_what_the_probe_answers(client):
    """docs/probe.md's figure and example (scripts/probe_figure.py wrote them) are current."""
    root = Path(__file__).resolve().parents[1]
    body = json.loads((root / "docs" / "probe-request.json").read_text())
    documented = json.loads((root / "docs" / "results" / "probe-example.json").read_text())
    j = _probe(client, body["scene"], body["pixels"])
    for p, q in zip(j["pixels"], documented["pixels"]):
        # The GPU's values are this device's: held to the tolerance, not to the documented bytes.
        assert np.abs(np.subtract(p.pop("gpu"), p["value"])).max() <= TOLERANCE
        q.pop("gpu")
    _same(j, documented)
    lit, shadowed = j["pixels"]               # what the page's caption says of them
    assert lit["hit"]["shape"] == "sphere" and [l["visibility"] for l in lit["terms"]["lights"]] == [1, 1]
    spot, point = shadowed["terms"]["lights"]
    assert shadowed["hit"]["shape"] == "plane" and spot["visibility"] == 0 and point["visibility"] == 1
    assert round(spot["n_dot_l"], 2) == 0.75


def test_limit_values_answer_in_finite_numbers(client):
    """A light on the surface with inverse-square falloff and huge coefficients: the equation's limit
    (saturated), every number of the answer finite, as the reference image bounds its own."""
    raw = {"width": 9, "height": 9, "camera": {"position": [0, 0, 3]},
           "lights": [{"type": "point", "position": [0, 0, 1], "attenuation": [0, 0, 1], "intensity": 1e15}],
           "objects": [{"shape": "sphere", "material": {"diffuse": 1e15, "specular": 1e15, "shininess": 0}}]}
    r = client.post("/render/probe", json={"scene": raw, "pixels": [[4, 4], [3, 4]]})
    assert r.status_code == 200, r.text
    assert "Infinity" not in r.text and "NaN" not in r.text

    def numbers(v):
        if isinstance(v, dict):
            return [x for u in v.values() for x in numbers(u)]
        if isinstance(v, list):
            return [x for u in v for x in numbers(u)]
        return [v] if isinstance(v, float) else []
    answer = r.json()["pixels"]
    assert all(math.isfinite(x) for x in numbers(answer))
    on, beside = answer
    assert on["terms"]["lights"][0]["distance"] == 0 and on["value"] == [255, 255, 255]   # L = N: saturated
    light = beside["terms"]["lights"][0]          # a sphere's point light on its surface is below the others' horizon
    assert light["n_dot_l"] < 0 and not any(light["diffuse"]) and not any(light["specular"])


PRIMITIVES = [{"shape": "sphere", "segments": 8, "rings": 6}, {"shape": "cylinder", "segments": 8},
              {"shape": "cone", "segments": 8}, {"shape": "torus", "segments": 10, "rings": 6}, {"shape": "box"}]


@pytest.mark.parametrize("mode", ["flat", "gouraud"])
@pytest.mark.parametrize("shape", PRIMITIVES, ids=lambda s: s["shape"])
def test_flat_and_gouraud_primitives_are_explained_on_their_polygons(client, shape, mode):
    """Flat and Gouraud are defined on the polygon mesh (Hill 8.3): a primitive's explanation is its
    tessellation's, the GPU's pixel within a level, where it was the smooth surface's (107 levels off
    on the flat/Gouraud/Phong preset's 8×6 sphere)."""
    raw = {"width": 48, "height": 48, "shading": mode, "camera": {"position": [2, 2.5, 4]},
           "lights": [{"type": "point", "position": [2, 3, 3]}],
           "objects": [{**shape, "material": {"specular": 0.5, "shininess": 20}, "transform": {"rotate": [10, 20, 0]}}]}
    ref = render_reference(Scene.model_validate(raw))
    inner = (ref.ids >= 0) & ~ref.edges
    ys, xs = np.nonzero(inner)
    pick = np.linspace(0, len(xs) - 1, 24).astype(int)
    j = _probe(client, raw, [[int(xs[k]), int(ys[k])] for k in pick])
    assert {p["shading"]["mode"] for p in j["pixels"]} == {mode}
    for p in j["pixels"]:
        assert p["hit"]["triangle"] is not None
        assert np.abs(np.subtract(p["gpu"], p["value"])).max() <= 1, p
