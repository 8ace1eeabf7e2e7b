"""The presets: the API serves them, every one renders, and the lecture's figures show
the relations they were drawn to show."""
from __future__ import annotations

import copy

import numpy as np
import pytest

from app.routes.presets import load_presets
from conftest import decode_png, render_array

PRESETS = load_presets()
LECTURE = ["diffuse-coefficients", "ambient-coefficients", "specular-coefficients", "colored-sphere",
           "ambient-vs-diffuse", "spotlight-cone", "flat-gouraud-phong", "phong-vs-blinn", "texture-tiling",
           "glowing-object", "modulation-highlight", "bump-mapping", "planar-vs-shadow-map"]


def test_list_and_lookup(client):
    r = client.get("/presets")
    assert r.status_code == 200
    listed = {p["name"]: p for p in r.json()}
    assert set(LECTURE) <= set(listed) and len(listed) >= len(LECTURE) + 3
    assert all(p["title"] and p["description"] for p in listed.values())
    assert listed["phong-vs-blinn"]["sweep"] == {"path": "lighting", "values": ["phong", "blinn_phong"]}
    r = client.get("/presets/diffuse-coefficients")
    assert r.status_code == 200 and r.json() == PRESETS["diffuse-coefficients"]["scene"]
    r = client.get("/presets/no-such-scene")
    assert r.status_code == 404 and "no-such-scene" in r.json()["detail"]


def test_playground_page_is_served(client):
    r = client.get("/")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    assert '<script type="module" src="/static/main.js">' in r.text
    for asset in ("main.js", "form.js", "fields.js", "playground.css"):
        assert client.get(f"/static/{asset}").status_code == 200
    assert client.post("/render", json={"width": 8, "height": 8}).status_code == 200


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_preset_renders(client, name):
    preset = PRESETS[name]
    sweep = preset.get("sweep")
    for value in (sweep["values"] if sweep else [None]):
        scene = _with(preset["scene"], sweep["path"], value) if sweep else preset["scene"]
        r = client.post("/render", json=scene)
        assert r.status_code == 200, r.text
        img = decode_png(r.content)
        assert img.shape[:2] == (scene["height"], scene["width"])


def _with(scene: dict, path: str, value) -> dict:
    out = copy.deepcopy(scene)
    keys = path.split(".")
    o = out
    for k in keys[:-1]:
        o = o.setdefault(k, {})
    o[keys[-1]] = value
    return out


def _discs(scene: dict, img: np.ndarray, shrink: float = 0.9) -> list[np.ndarray]:
    """The pixels (n, 3) of each sphere of an orthographic strip, in object order."""
    cam = scene["camera"]
    h, w = img.shape[:2]
    px = h / cam["height"]
    rows, cols = np.mgrid[0:h, 0:w]
    out = []
    for o in scene["objects"]:
        x, y, _ = o["transform"]["translate"]
        cx = w / 2 + (x - cam["target"][0]) * px
        cy = h / 2 - (y - cam["target"][1]) * px
        r = o.get("radius", 1) * px * shrink
        out.append(img[(cols + 0.5 - cx) ** 2 + (rows + 0.5 - cy) ** 2 < r * r].astype(np.float64))
    return out


def _scene(name: str, **changes) -> dict:
    s = copy.deepcopy(PRESETS[name]["scene"])
    for path, v in changes.items():
        s = _with(s, path.replace("__", "."), v)
    return s


def test_diffuse_strip_brightens_with_kd():
    s = _scene("diffuse-coefficients")
    means = [d.mean() for d in _discs(s, render_array(s))]
    assert means[0] == 0  # k_d = 0 and no ambient: a black disc on the grey background
    assert all(b > a + 5 for a, b in zip(means, means[1:])), means


def test_ambient_strip_brightens_with_ka():
    s = _scene("ambient-coefficients")
    discs = _discs(s, render_array(s))
    means = [d.mean() for d in discs]
    assert all(b > a + 5 for a, b in zip(means, means[1:])), means
    # The unlit side shows k_a · I_a alone: 0, 0.1, 0.3, 0.5, 0.7 of white.
    darkest = [np.percentile(d.mean(axis=1), 1) for d in discs]
    assert np.allclose(darkest, [0, 25.5, 76.5, 127.5, 178.5], atol=2), darkest


def _highlight_sizes(s: dict, threshold: float = 0.25 * 255):
    spec = render_array(_with(s, "output", {"layer": "specular"}))
    discs = _discs(s, spec, shrink=1.0)
    return [(d.max(axis=1) > threshold).sum() for d in discs], [d.max() for d in discs]


def test_specular_highlight_shrinks_with_exponent_and_brightens_with_ks():
    s = _scene("specular-coefficients")
    sizes, peaks = _highlight_sizes(s, threshold=0.2 * 255)
    grid = np.array(sizes).reshape(3, 5)
    for row in grid:
        assert all(b < a for a, b in zip(row, row[1:])), grid
    peak = np.array(peaks).reshape(3, 5)
    for col in peak.T:
        assert col[0] < col[1] < col[2], peak
    assert np.allclose(peak[:, 0], [0.25 * 255, 0.5 * 255, 0.75 * 255], atol=4), peak


def test_colored_sphere_is_30_45_25():
    s = _scene("colored-sphere")
    img = render_array(s).astype(np.float64)
    lit = img[img.sum(axis=2) > 0.5 * img.sum(axis=2).max()]
    ratio = lit.sum(axis=0) / lit.sum()
    assert np.allclose(ratio, [0.30, 0.45, 0.25], atol=0.01), ratio


def test_ambient_only_is_flat_diffuse_is_shaded():
    s = _scene("ambient-vs-diffuse")
    ambient, diffuse, both = _discs(s, render_array(s))
    assert ambient.std(axis=0).max() < 1 and ambient.max() > 0
    assert diffuse.std(axis=0).max() > 30 and diffuse.min() == 0
    assert both.min() > 0


def test_spotlight_lights_only_its_cone():
    s = _scene("spotlight-cone")
    img = render_array(_with(s, "objects", s["objects"][:1])).astype(np.float64)  # the floor alone
    floor = img.mean(axis=2)
    h, w = floor.shape
    # Floor colour × ambient outside the cone, far brighter inside.
    ambient = 0.2 * 0.08 * 255 * np.array([0.9, 0.9, 0.85]).mean()
    lit = np.unique(np.round(floor[floor > 0]))
    assert abs(lit.min() - ambient) < 1.5 and lit.max() > 150
    assert floor[h // 2, w // 2] > 100  # below the spot (it points at the floor's centre)


def test_gouraud_misses_the_highlight_phong_shows():
    s = _scene("flat-gouraud-phong")
    _, peaks = _highlight_sizes(s)
    flat, gouraud, phong = peaks
    assert phong > 180 and gouraud < 0.1 * phong, peaks
    img = render_array(s)
    flat_disc = _discs(s, img, shrink=0.8)[0]
    assert len(np.unique(flat_disc, axis=0)) < 40  # facets: a few uniform colours


def test_blinn_phong_highlight_is_wider_than_phong():
    s = _scene("phong-vs-blinn")
    phong, _ = _highlight_sizes(s, threshold=0.1 * 255)
    blinn, _ = _highlight_sizes(_with(s, "lighting", "blinn_phong"), threshold=0.1 * 255)
    assert all(b > 1.5 * p for p, b in zip(phong, blinn)), (phong, blinn)
    assert phong[0] > phong[1] > phong[2] and blinn[0] > blinn[1] > blinn[2]
