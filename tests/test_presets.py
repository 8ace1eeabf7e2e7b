"""The presets: the API serves them, every one renders, and the lecture's figures show
the relations they were drawn to show."""
from __future__ import annotations

import copy

import numpy as np
import pytest

from app.routes.presets import load_presets
from conftest import decode_png, render_array

pytestmark = pytest.mark.gl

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


# ---------- the texture, bump and shadow figures ----------

def _square_pixels(scene: dict, img: np.ndarray, obj: dict):
    """(pixels (n, 3), u (n,), v (n,)) of a head-on plane square of an orthographic strip."""
    cam = scene["camera"]
    h, w = img.shape[:2]
    px = h / cam["height"]
    rows, cols = np.mgrid[0:h, 0:w]
    x = (cols + 0.5 - w / 2) / px + cam["target"][0]
    y = (h / 2 - rows - 0.5) / px + cam["target"][1]
    cx, cy, _ = obj["transform"]["translate"]
    half = obj["size"][0] / 2
    u, v = (x - cx + half) / (2 * half), (y - cy + half) / (2 * half)
    inside = (u > 0.01) & (u < 0.99) & (v > 0.01) & (v < 0.99)
    return img[inside].astype(np.float64), u[inside], v[inside]


def test_texture_tiling_shows_one_a_quarter_and_four_copies():
    s = _scene("texture-tiling")
    img = render_array(s)
    squares = [_square_pixels(s, img, o) for o in s["objects"]]
    repeats = [o["texture"]["repeat"][0] for o in s["objects"]]
    assert repeats == [1, 0.5, 2]
    for (pix, u, v), k in zip(squares, repeats):
        # The lecture's fakeSphere at fract(k·(u, v)), away from its jump at r = 0.3.
        fs, ft = np.mod(k * u, 1.0), np.mod(k * v, 1.0)
        r = np.hypot(fs - 0.5, ft - 0.5)
        want = np.where(r < 0.3, 1 - r / 0.3, 0.2) * 255
        smooth = np.abs(r - 0.3) > 0.02 * max(k, 1)
        assert np.abs(pix[smooth, 0] - want[smooth]).max() < 4, k
        # Copies of the pattern's period: count the bright centres (value > 0.8) by their quadrants.
        bright = pix[:, 0] > 0.8 * 255
        quads = {(int(a), int(b)) for a, b in zip(u[bright] * 2, v[bright] * 2)}
        assert len(quads) == {1: 4, 0.5: 1, 2: 4}[k], (k, quads)
    # Copies' worth of the period: the slope of the disc's ramp (1/0.3 per period) in pixels
    # gives the period on screen, and (side / period)² the number of copies in a square.
    h, w = img.shape[:2]
    px = h / s["camera"]["height"]
    copies = []
    for o in s["objects"]:
        c = int(round(w / 2 + o["transform"]["translate"][0] * px))
        half = int(px * o["size"][0] / 2) - 3
        sq = img[h // 2 - half:h // 2 + half, c - half:c + half, 0].astype(np.float64)
        gy, gx = np.gradient(sq)
        grad = np.hypot(gx, gy)
        ramp = (sq > 80) & (sq < 220) & (grad < 30)
        period = 255 / (0.3 * np.median(grad[ramp]))
        copies.append((2 * half / period) ** 2)
    assert np.allclose(copies, [1, 0.25, 4], rtol=0.1), copies
    # Periodicity along a row through the upper discs of repeat 2: it repeats itself after half
    # the square; repeat 1 does not.
    row = img[int(h / 2 - px / 2), :, 0].astype(np.float64)
    xs = np.arange(w, dtype=np.float64)

    def shift_error(obj, shift):
        c = w / 2 + obj["transform"]["translate"][0] * px  # the square's centre column
        a = np.arange(int(c - px) + 4, int(c) - 4)  # its left half, then shifted right
        return np.abs(row[a] - np.interp(a + shift, xs, row)).mean()
    one, _, two = s["objects"]
    assert shift_error(two, px) < 2 and shift_error(one, px) > 10 and shift_error(two, px / 2) > 10


def _noise_colour(tex: dict, s, t):
    from support.texturing import noise
    p = tex["procedural"]
    return noise(s, t, p["scale"], p["colors"][0], p["colors"][1], p["seed"])


def test_glowing_object_ignores_light_and_shows_its_texture():
    s = _scene("glowing-object", output={"samples": 1})
    lamp = s["objects"][0]
    assert lamp["texture"]["mode"] == "replace"
    img = render_array(s).astype(np.int64)
    alone = render_array({**s, "objects": [lamp], "background": 0}).astype(np.int64)
    mask = alone[..., 0] > 200  # both noise colours have red 1
    assert mask.sum() > 4000
    # Nothing else in the scene, no light, no ambient change moves a lamp pixel.
    dark = render_array({**s, "lights": [], "ambient": 0, "background": 0}).astype(np.int64)
    other = render_array({**s, "ambient": [0, 0, 1], "lights": [
        {"type": "directional", "direction": [0, 0, -1], "color": [0, 0, 1], "intensity": 4}]}).astype(np.int64)
    for variant in (img, dark, other):
        assert np.array_equal(variant[mask], alone[mask])
    # I = texture(s, t): the value noise at the uv the uv layer shows (8-bit; the seam left out).
    uv = render_array({**s, "objects": [lamp], "output": {"layer": "uv"}}).astype(np.float64)
    st = (uv[..., :2] + 0.5) / 256
    ok = mask & (uv[..., 0] > 2) & (uv[..., 0] < 253)
    want = _noise_colour(lamp["texture"], st[ok, 0], st[ok, 1]) * 255
    err = np.abs(alone[ok] - want)
    assert err.max() < 6 and err.mean() < 1.5, (err.max(), err.mean())


def test_modulated_checker_keeps_a_white_highlight():
    s = _scene("modulation-highlight")
    assert s["objects"][0]["texture"]["mode"] == "modulate"
    img = render_array(s).astype(np.float64)
    spec = render_array(_with(s, "output", {"layer": "specular"})).astype(np.float64)
    peak = np.unravel_index(spec[..., 0].argmax(), spec.shape[:2])
    assert spec[peak].min() > 200  # white light: the highlight is grey in the specular layer
    assert img[peak].min() > 245  # and white in the image, on a red and yellow checker
    lit = (img.max(axis=2) > 80) & (spec.max(axis=2) < 2)
    assert lit.sum() > 10000
    chroma = img[lit]
    assert (chroma[:, 2] < 0.4 * chroma[:, 0]).mean() > 0.99  # the texture colours the diffuse light
    # Both checker colours show.
    greenish = chroma[:, 1] / chroma[:, 0]
    assert (greenish < 0.3).mean() > 0.2 and (greenish > 0.7).mean() > 0.2


def test_bump_mapping_changes_normals_not_silhouettes():
    s = _scene("bump-mapping")
    normal = render_array(_with(s, "output", {"layer": "normal"})).astype(np.float64)
    cov = normal.sum(axis=2) > 0
    cam = s["camera"]
    h, w = cov.shape
    px = h / cam["height"]
    half = int(px * 1.1)
    cols = [int(round(w / 2 + o["transform"]["translate"][0] * px)) for o in s["objects"]]
    crops = [(cov[:, c - half:c + half], normal[:, c - half:c + half] / 255 * 2 - 1) for c in cols]
    smooth_cov, smooth_n = crops[0]
    for bumped_cov, bumped_n in crops[1:]:
        assert (bumped_cov != smooth_cov).sum() < 8  # the same round silhouette
        both = bumped_cov & smooth_cov
        a, b = smooth_n[both], bumped_n[both]
        cosine = (a * b).sum(axis=1) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1)
        angle = np.degrees(np.arccos(np.clip(cosine, -1, 1)))
        assert angle.mean() > 1.5 and np.percentile(angle, 99) < 60, angle.mean()


def _floor_shadow(scene: dict, technique: str) -> np.ndarray:
    """bool (h, w): floor pixels darker than the same scene without shadows."""
    lit = render_array(_with(scene, "shadows.technique", "none")).astype(np.float64).sum(axis=2)
    shaded = render_array(_with(scene, "shadows.technique", technique)).astype(np.float64).sum(axis=2)
    return (lit - shaded) > 30


def test_planar_and_map_shadows_agree_on_the_floor():
    from support.exact import pixel_of

    s = _scene("planar-vs-shadow-map")
    floor_only = render_array({**s, "objects": s["objects"][:1]}).astype(np.int64)
    full = render_array(_with(s, "shadows.technique", "none")).astype(np.int64)
    floor = (floor_only == full).all(axis=2) & (floor_only.sum(axis=2) > 0)
    planar, smap = _floor_shadow(s, "planar") & floor, _floor_shadow(s, "map") & floor
    assert planar.sum() > 3000
    # Where the light's ray through each caster's centre meets the floor, both are dark with
    # the ambient term alone: k_a · C · I_a.
    light = np.array(s["lights"][0]["position"], dtype=np.float64)
    floor_y = s["shadows"]["plane"]["point"][1]
    img = render_array(s).astype(np.float64)
    img_map = render_array(_with(s, "shadows.technique", "map")).astype(np.float64)
    want = 0.2 * np.array(s["objects"][0]["material"]["color"]) * s["ambient"] * 255
    seen = 0
    for caster in s["objects"][1:]:
        c = np.array(caster["transform"]["translate"], dtype=np.float64)
        p = light + (c - light) * (light[1] - floor_y) / (light[1] - c[1])
        col, row = (int(round(x)) for x in pixel_of(s["camera"], s["width"], s["height"], p))
        if not floor[row, col]:
            continue  # the caster itself hides that point from the camera
        seen += 1
        assert planar[row, col] and smap[row, col], caster["shape"]
        for im in (img, img_map):
            assert np.abs(im[row, col] - want).max() < 2, (caster["shape"], im[row, col], want)
    assert seen >= 1
    # They disagree only within a narrow band along the shadow's outline.
    edge = planar.copy()
    for _ in range(2):
        edge = edge | np.roll(edge, 1, 0) | np.roll(edge, -1, 0) | np.roll(edge, 1, 1) | np.roll(edge, -1, 1)
    inner = planar.copy()
    for _ in range(2):
        inner = inner & np.roll(inner, 1, 0) & np.roll(inner, -1, 0) & np.roll(inner, 1, 1) & np.roll(inner, -1, 1)
    differ = planar ^ smap
    assert (differ & ~(edge & ~inner)).sum() == 0
    assert differ.sum() < 0.05 * planar.sum()
    # Only the shadow buffer darkens the box where the sphere stands between it and the light.
    box_shadow = (full - img_map.astype(np.int64)).sum(axis=2) > 30
    assert (box_shadow & ~floor & (full.sum(axis=2) > 0)).sum() > 500
    assert (((full - img.astype(np.int64)).sum(axis=2) > 30) & ~floor).sum() == 0
