"""Shadows against the exact visibility: ray–sphere and ray–box tests in float64, per pixel.

The shadow layer shows the mean visibility of the casting lights; each test
compares it (or the combined image) with the exact visibility at every pixel
of the receiving plane, except within a band of one shadow-map texel's
footprint around the exact outline (one camera pixel's for `planar`).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from support.exact import camera_ray, unit

pytestmark = pytest.mark.gl

W = H = 128
PLANE = 8.0


# ---------------------------------------------------------------------------- exact geometry
def _rays(cam: dict, w: int, h: int):
    """Origins and unit directions (h, w, 3) through every pixel centre."""
    o = np.zeros((h, w, 3))
    d = np.zeros((h, w, 3))
    for row in range(h):
        for col in range(w):
            o[row, col], d[row, col] = camera_ray(cam, w, h, col, row)
    return o, d


def _sphere_hit(p, u, tmax, centre, radius):
    """Whether rays p + t·u, 0 < t < tmax, meet the sphere. p, u: (..., 3); tmax: (...)."""
    oc = p - np.asarray(centre, dtype=np.float64)
    b = np.sum(oc * u, -1)
    c = np.sum(oc * oc, -1) - radius * radius
    disc = b * b - c
    s = np.sqrt(np.maximum(disc, 0.0))
    return (disc >= 0) & (-b + s > 0) & (-b - s < tmax)


def _box_hit(p, u, tmax, lo, hi):
    """Whether rays p + t·u, 0 < t < tmax, meet the axis-aligned box [lo, hi]."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / u
        t0 = (np.asarray(lo) - p) * inv
        t1 = (np.asarray(hi) - p) * inv
    tn = np.nanmax(np.minimum(t0, t1), -1)
    tf = np.nanmin(np.maximum(t0, t1), -1)
    return (tn <= tf) & (tf > 0) & (tn < tmax)


def _to_light(P, light, scale=1.0):
    """(unit vectors towards the light, distances) from points P (..., 3)."""
    if light["type"] == "directional":
        L = -unit(light["direction"])
        return np.broadcast_to(L, P.shape), np.full(P.shape[:-1], np.inf)
    v = np.asarray(light["position"], dtype=np.float64) - P
    dist = np.linalg.norm(v, axis=-1)
    return v / dist[..., None], dist


def exact_visibility(P, light, occluders):
    """1 where the segment from P to the light meets no occluder, else 0. occluders: list of dicts."""
    u, dist = _to_light(P, light)
    blocked = np.zeros(P.shape[:-1], dtype=bool)
    for occ in occluders:
        if occ["kind"] == "sphere":
            blocked |= _sphere_hit(P, u, dist, occ["centre"], occ["radius"])
        else:
            blocked |= _box_hit(P, u, dist, occ["lo"], occ["hi"])
    return (~blocked).astype(np.float64)


def texel_footprint(P, light, map_size, scene_extent):
    """An upper bound of one shadow-map texel's size on the plane y = 0 at P (..., 3)."""
    u, dist = _to_light(P, light)
    cos_inc = np.abs(u[..., 1])
    if light["type"] == "directional":
        texel = np.full(P.shape[:-1], scene_extent * math.sqrt(2.0) / map_size)
    elif light["type"] == "spot":
        axis = unit(light["direction"])
        depth = np.sum((P - np.asarray(light["position"])) * axis, -1)
        texel = depth * 2.0 * math.tan(math.radians(light.get("cutoff", 30))) / map_size
    else:
        d = P - np.asarray(light["position"])
        texel = np.abs(d).max(-1) * 2.0 / map_size
    return texel / np.maximum(cos_inc, 1e-3)


def plane_pixels(scene):
    """Plane points (h, w, 3) seen at each pixel and whether the pixel sees the plane (not an occluder)."""
    o, d = _rays(scene["camera"], scene["width"], scene["height"])
    t = -o[..., 1] / d[..., 1]
    P = o + t[..., None] * d
    half = scene["_plane_half"]
    on = (t > 0) & (np.abs(P[..., 0]) < half * 0.98) & (np.abs(P[..., 2]) < half * 0.98)
    for occ in scene["_occluders"]:
        inf = np.full(t.shape, np.inf)
        if occ["kind"] == "sphere":
            on &= ~_sphere_hit(o, d, inf, occ["centre"], occ["radius"] * 1.02)
        else:
            pad = 0.02 * (np.asarray(occ["hi"]) - np.asarray(occ["lo"]))
            on &= ~_box_hit(o, d, inf, np.asarray(occ["lo"]) - pad, np.asarray(occ["hi"]) + pad)
    return P, on


def band(P, light, occluders, delta):
    """Whether exact visibility changes within distance delta (..., ) of P on the plane."""
    v0 = exact_visibility(P, light, occluders)
    near = np.zeros(v0.shape, dtype=bool)
    for phi in np.linspace(0, 2 * math.pi, 24, endpoint=False):
        for frac in (0.5, 1.0):
            off = np.stack([np.cos(phi) * delta * frac, np.zeros_like(delta), np.sin(phi) * delta * frac], -1)
            near |= exact_visibility(P + off, light, occluders) != v0
    return near


def pixel_footprint(P):
    """Distance on the plane between neighbouring pixels' points (h, w)."""
    dx = np.linalg.norm(np.diff(P, axis=1), axis=-1)
    dy = np.linalg.norm(np.diff(P, axis=0), axis=-1)
    fx = np.pad(dx, ((0, 0), (0, 1)), mode="edge")
    fy = np.pad(dy, ((0, 1), (0, 0)), mode="edge")
    return np.maximum(fx, fy)


# ---------------------------------------------------------------------------- scenes
def sphere_scene(light, technique="map", map_size=512, s=1.0, layer="shadow", ground_casts=False, **shadows):
    """A sphere above a plane. ground_casts: also a tiny receiver under the plane, out of
    view and in no light's path to the plane, so that the plane itself stays in the depth
    pass (a ground with nothing beneath it is left out: `shadows.participants.plane_can_occlude`) and
    its own depths are what the bias must keep it from shadowing itself with."""
    r, h = 0.6 * s, 1.5 * s
    occ = [{"kind": "sphere", "centre": (0.0, h, 0.0), "radius": r}]
    buried = [{"shape": "sphere", "radius": 0.01 * s, "transform": {"translate": [0, -1.0 * s, 0]}}]
    return {
        "width": W, "height": H, "ambient": 0.2,
        "camera": {"position": [0, 7 * s, 4 * s], "target": [0, 0, 0]},
        "lights": [light],
        "shadows": {"technique": technique, "map_size": map_size, **shadows},
        "objects": [{"shape": "sphere", "radius": r, "segments": 192, "rings": 96,
                     "transform": {"translate": [0, h, 0]}},
                    {"shape": "plane", "size": [PLANE * s, PLANE * s]}] + (buried if ground_casts else []),
        "output": {"layer": layer},
        "_occluders": occ, "_plane_half": PLANE * s / 2,
    }


def box_scene(light, technique="map", map_size=512):
    size = (1.0, 1.2, 0.8)
    occ = [{"kind": "box", "lo": (-0.5, 0.0, -0.4), "hi": (0.5, 1.2, 0.4)}]
    return {
        "width": W, "height": H,
        "camera": {"position": [2, 6, 5], "target": [0, 0, 0]},
        "lights": [light], "shadows": {"technique": technique, "map_size": map_size},
        "objects": [{"shape": "box", "size": list(size), "transform": {"translate": [0, 0.6, 0]}},
                    {"shape": "plane", "size": [PLANE, PLANE]}],
        "output": {"layer": "shadow"}, "_occluders": occ, "_plane_half": PLANE / 2,
    }


def public(scene):
    return {k: v for k, v in scene.items() if not k.startswith("_")}


LIGHTS = {
    "spot": {"type": "spot", "position": [1.0, 5.0, 0.5], "direction": [-1.0, -5.0, -0.5], "cutoff": 45,
             "cast_shadows": True},
    "directional": {"type": "directional", "direction": [-0.6, -2.0, -0.8], "cast_shadows": True},
    "point": {"type": "point", "position": [0.8, 4.0, 0.6], "cast_shadows": True},
}


def compare_outline(render, scene, light, footprint):
    """(mismatches outside the band, shadowed pixels checked, lit pixels checked)."""
    img = render(public(scene))[..., 0].astype(np.float64) / 255.0
    P, on = plane_pixels(scene)
    vis = exact_visibility(P, light, scene["_occluders"])
    in_band = band(P, light, scene["_occluders"], footprint)
    check = on & ~in_band
    wrong = check & (np.abs(img - vis) > 0.5)
    return int(wrong.sum()), int((check & (vis == 0)).sum()), int((check & (vis == 1)).sum()), img, vis, check


# ---------------------------------------------------------------------------- outline
@pytest.mark.parametrize("kind", ["spot", "directional", "point"])
def test_map_outline_matches_exact(render, kind):
    light = LIGHTS[kind]
    scene = sphere_scene(light)
    P, _ = plane_pixels(scene)
    fp = texel_footprint(P, light, 512, PLANE)
    wrong, shadowed, lit, *_ = compare_outline(render, scene, light, fp)
    assert shadowed > 100 and lit > 2000
    assert wrong == 0


@pytest.mark.parametrize("kind", ["spot", "directional", "point"])
def test_planar_outline_matches_exact(render, kind):
    light = LIGHTS[kind]
    scene = sphere_scene(light, technique="planar")
    P, _ = plane_pixels(scene)
    wrong, shadowed, lit, *_ = compare_outline(render, scene, light, pixel_footprint(P))
    assert shadowed > 100 and lit > 2000
    assert wrong == 0


@pytest.mark.parametrize("technique", ["map", "planar"])
def test_box_shadow_touches_its_base(render, technique):
    # No detachment: the band is one texel's footprint, so a shadow that starts
    # further than that from the base leaves lit pixels where the exact answer is 0.
    light = {"type": "directional", "direction": [0.7, -1.0, 0.9], "cast_shadows": True}
    scene = box_scene(light, technique)
    P, _ = plane_pixels(scene)
    fp = texel_footprint(P, light, 512, PLANE) if technique == "map" else pixel_footprint(P)
    wrong, shadowed, lit, *_ = compare_outline(render, scene, light, fp)
    assert shadowed > 300 and lit > 2000
    assert wrong == 0


# ---------------------------------------------------------------------------- acne and scale
@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
@pytest.mark.parametrize("elevation", [10, 45, 85])
@pytest.mark.parametrize("kind", ["directional", "spot"])
def test_no_acne_at_any_angle_or_scale(render, kind, elevation, scale):
    e = math.radians(elevation)
    travel = [-math.cos(e), -math.sin(e), -0.3 * math.cos(e)]
    if kind == "directional":
        light = {"type": "directional", "direction": travel, "cast_shadows": True}
    else:
        dist = 12.0 * scale
        pos = [-dist * t for t in travel]
        light = {"type": "spot", "position": pos, "direction": travel, "cutoff": 30, "cast_shadows": True}
    scene = sphere_scene(light, map_size=2048, s=scale, ground_casts=True)
    P, _ = plane_pixels(scene)
    fp = texel_footprint(P, light, 2048, PLANE * scale)
    wrong, shadowed, lit, img, vis, check = compare_outline(render, scene, light, fp)
    assert lit > 2000
    acne = check & (vis == 1) & (img < 1.0)
    assert int(acne.sum()) == 0
    assert wrong == 0


# ---------------------------------------------------------------------------- filters
def assert_fractional_only_near_edges(render, light, pcf_radius: float, band_texels: float) -> None:
    """PCF: some plane pixels are fractional, and all of them lie within `band_texels`
    texel footprints of the exact outline."""
    scene = sphere_scene(light, filter="pcf", pcf_radius=pcf_radius)
    img = render(public(scene))[..., 0]
    P, on = plane_pixels(scene)
    frac = on & (img > 0) & (img < 255)
    assert frac.sum() > 50
    near = band(P, light, scene["_occluders"], band_texels * texel_footprint(P, light, 512, PLANE))
    assert int((frac & ~near).sum()) == 0


def test_hard_is_binary_and_pcf_fractional_only_near_edges(render):
    light = LIGHTS["spot"]
    hard = render(public(sphere_scene(light)))[..., 0]
    assert set(np.unique(hard)) <= {0, 255}
    # (radius + 1) texels of footprint each side of the exact outline hold every fractional pixel.
    assert_fractional_only_near_edges(render, light, pcf_radius=2, band_texels=3.5)


def test_pcf_point_light_is_fractional_near_edges(render):
    assert_fractional_only_near_edges(render, LIGHTS["point"], pcf_radius=1.5, band_texels=3.0)


# ---------------------------------------------------------------------------- the equation
def _plane_value(lights, vis, kd=0.8, ka=0.2, ambient=0.2, emission=0.0):
    """Exact combined grey value of the plane (normal +y) under directional lights."""
    I = emission + ka * (ambient + sum(l.get("ambient", 0.0) for l in lights))
    for l, v in zip(lights, vis):
        ndl = max(-unit(l["direction"])[1], 0.0)
        I = I + v * kd * l.get("intensity", 1.0) * ndl
    return I


@pytest.mark.parametrize("technique", ["map", "planar"])
@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_each_light_removes_only_its_own_direct_term(render, shading, technique):
    a = {"type": "directional", "direction": [-0.3, -1.6, -0.1], "intensity": 0.4, "cast_shadows": True,
         "ambient": 0.05}
    b = {"type": "directional", "direction": [0.3, -1.5, 0.2], "intensity": 0.3, "cast_shadows": True}
    c = {"type": "directional", "direction": [0.0, -1.0, 0.0], "intensity": 0.1}    # never shadowed
    scene = sphere_scene(a, technique=technique, layer="combined")
    scene["lights"] = [c, a, b]
    scene["shading"] = shading
    scene["objects"][1]["material"] = {"emission": [0.05, 0.05, 0.05]}
    img = render(public(scene))[..., 0].astype(np.float64)
    P, on = plane_pixels(scene)
    occ = scene["_occluders"]
    va, vb = exact_visibility(P, a, occ), exact_visibility(P, b, occ)
    fp = pixel_footprint(P) if technique == "planar" else np.maximum(
        texel_footprint(P, a, 512, PLANE), texel_footprint(P, b, 512, PLANE))
    check = on & ~band(P, a, occ, fp) & ~band(P, b, occ, fp)
    seen = 0
    for sa in (0, 1):
        for sb in (0, 1):
            mask = check & (va == sa) & (vb == sb)
            want = round(min(_plane_value([c, a, b], [1, sa, sb], emission=0.05), 1.0) * 255)
            assert mask.sum() > 20, (sa, sb)
            assert np.abs(img[mask] - want).max() <= 1, (sa, sb, want, np.unique(img[mask]))
            seen += 1
    assert seen == 4


# ---------------------------------------------------------------------------- flags and cost
def test_receive_false_is_never_darkened(render):
    light = LIGHTS["spot"]
    scene = sphere_scene(light, layer="combined")
    base = render(public(scene))
    scene["objects"][1]["receive_shadows"] = False
    off = render(public(scene))
    P, on = plane_pixels(scene)
    scene["lights"] = [dict(light, cast_shadows=False)]
    unshadowed = render(public(scene))
    assert np.array_equal(off[on], unshadowed[on])
    assert (base[on].astype(int) < unshadowed[on].astype(int) - 20).sum() > 200


@pytest.mark.parametrize("technique", ["map", "planar"])
def test_cast_false_never_darkens(render, technique):
    scene = sphere_scene(LIGHTS["directional"], technique=technique)
    scene["objects"][0]["cast_shadows"] = False
    img = render(public(scene))
    P, on = plane_pixels(scene)
    assert np.all(img[on] == 255)


def test_planar_light_below_plane_and_caster_below_plane(render):
    scene = sphere_scene({"type": "point", "position": [0.5, -3.0, 0.2], "cast_shadows": True}, technique="planar")
    P, on = plane_pixels(scene)
    assert np.all(render(public(scene))[on] == 255)
    # A sphere below the plane casts nothing onto its lit side.
    scene = sphere_scene(LIGHTS["point"], technique="planar")
    scene["objects"][0]["transform"] = {"translate": [0, -1.5, 0]}
    assert np.all(render(public(scene))[on] == 255)


def test_technique_none_and_no_casting_light_run_no_shadow_pass():
    from renderer.pipeline import Renderer
    from renderer.scene import Scene

    r = Renderer()
    try:
        cast = public(sphere_scene(LIGHTS["spot"], layer="combined"))
        frame = r.render(Scene.model_validate(cast))
        assert "shadow" in frame.timings
        assert "shadow_technique_map" in frame.features and "num_spot_light_shadows=1" in frame.features
        for variant in (dict(cast, shadows={"technique": "none"}),
                        dict(cast, lights=[dict(LIGHTS["spot"], cast_shadows=False)]),
                        dict(cast, objects=[dict(o, cast_shadows=False) for o in cast["objects"]])):
            frame = r.render(Scene.model_validate(variant))
            assert "shadow" not in frame.timings
            assert not [f for f in frame.features if "shadow" in f]
    finally:
        r.release()


def test_http_reports_the_shadow_stage(client):
    scene = public(sphere_scene(LIGHTS["directional"], technique="planar", layer="combined"))
    res = client.post("/render", json=scene)
    assert res.status_code == 200
    assert "shadow;dur=" in res.headers["server-timing"]
    assert "shadow_technique_planar" in res.headers["x-render-features"]
    scene["lights"] = [dict(LIGHTS["directional"], cast_shadows=False)]
    res = client.post("/render", json=scene)
    assert "shadow" not in res.headers["server-timing"] and "shadow" not in res.headers["x-render-features"]


def test_shadow_maps_are_reused_and_bounded():
    from renderer.pipeline import Renderer
    from renderer.scene import Scene

    r = Renderer()
    try:
        scene = Scene.model_validate(public(sphere_scene(LIGHTS["spot"])))
        r.render(scene)
        cache = r.shadow_targets.depth_targets.cache
        misses = cache.misses
        again = r.render(scene)
        assert cache.misses == misses and again.compiles == 0 and again.uploads == 0
        for size in (64, 128, 256, 512, 1024) * 6:
            r.render(Scene.model_validate(public(sphere_scene(LIGHTS["spot"], map_size=size))))
        assert len(cache) <= cache.capacity
    finally:
        r.release()


def test_shadow_layer_is_the_mean_over_casting_lights(render):
    a = LIGHTS["directional"]
    b = {"type": "directional", "direction": [0.0, -1.0, 0.001], "cast_shadows": True}
    scene = sphere_scene(a)
    scene["lights"] = [a, b, {"type": "point", "position": [0, 3, 0]}]
    img = render(public(scene))[..., 0].astype(np.float64) / 255.0
    P, on = plane_pixels(scene)
    occ = scene["_occluders"]
    fp = np.maximum(texel_footprint(P, a, 512, PLANE), texel_footprint(P, b, 512, PLANE))
    check = on & ~band(P, a, occ, fp) & ~band(P, b, occ, fp)
    want = 0.5 * (exact_visibility(P, a, occ) + exact_visibility(P, b, occ))
    assert (check & (want == 0.5)).sum() > 100
    assert np.abs(img[check] - want[check]).max() <= 1 / 255 + 1e-9


def test_shadow_memory_over_the_limit_is_rejected(client):
    lights = [{"type": "point", "position": [i, 3, 0], "cast_shadows": True} for i in range(4)]
    scene = {"lights": lights, "shadows": {"map_size": 8192}, "objects": [{"shape": "sphere"}]}
    res = client.post("/render", json=scene)
    assert res.status_code == 422 and "shadow buffers" in res.text
    scene["shadows"]["technique"] = "planar"      # planar needs no buffers
    assert client.post("/render", json=dict(scene, width=16, height=16)).status_code == 200


def test_explicit_bias_replaces_the_automatic_one(render):
    # A grazing light: with no offset at all the plane shadows itself (acne); a bias of a
    # few texels' world size in scene units removes it again.
    light = {"type": "directional", "direction": [-1.0, -0.25, -0.3], "cast_shadows": True}
    P, on = plane_pixels(sphere_scene(light))
    vis = exact_visibility(P, light, sphere_scene(light)["_occluders"])
    lit = on & (vis == 1) & ~band(P, light, sphere_scene(light)["_occluders"],
                                  3 * texel_footprint(P, light, 512, PLANE))
    zero = render(public(sphere_scene(light, bias=0.0, ground_casts=True)))[..., 0]
    assert (zero[lit] < 255).sum() > 0.05 * lit.sum()
    some = render(public(sphere_scene(light, bias=0.2, ground_casts=True)))[..., 0]
    assert (some[lit] < 255).sum() == 0
    # With nothing beneath it the plane is not in the buffer at all: no acne even at bias 0.
    alone = render(public(sphere_scene(light, bias=0.0)))[..., 0]
    assert (alone[lit] < 255).sum() == 0


def test_sixteen_shadowed_lights_compile_in_every_mode():
    from renderer.features import Features
    from renderer.pipeline import Renderer

    r = Renderer()
    try:
        for shading in ("flat", "gouraud", "phong"):
            for technique, filt in (("map", "pcf"), ("planar", None)):
                r.program_for(Features(shading=shading, specular=True, num_dir_lights=6, num_point_lights=5,
                                       num_spot_lights=5, num_dir_light_shadows=6, num_point_light_shadows=5,
                                       num_spot_light_shadows=5, shadow_technique=technique, shadow_filter=filt))
    finally:
        r.release()
