"""Pixels against the spec's equation computed independently in float64."""
from __future__ import annotations

import math

import numpy as np
import pytest

from support.exact import camera_ray, hit_plane, hit_sphere, pixel_of, shade, to_byte, unit

pytestmark = pytest.mark.gl

W = H = 128
CAM = {"position": [0, 0, 5], "target": [0, 0, 0], "fov": 45}


def _sphere_scene(lights, material, **kw):
    return {"width": W, "height": H, "camera": CAM, "lights": lights,
            "objects": [{"shape": "sphere", "segments": 256, "rings": 128, "material": material}], **kw}


def _expected_sphere(scene, col, row, model="phong"):
    o, d = camera_ray(scene["camera"], W, H, col, row)
    P = hit_sphere(o, d, (0, 0, 0), 1.0)
    assert P is not None
    N = unit(P)
    V = unit(o - P)
    m = scene["objects"][0]["material"]
    C = np.asarray(m.get("color", (1, 1, 1)), dtype=np.float64)
    ka = C * m.get("ambient", 0.2)
    kd = C * m.get("diffuse", 0.8)
    ks = np.full(3, m.get("specular", 0.0))
    return to_byte(shade(P, N, V, scene["lights"], ka, kd, ks, m.get("shininess", 32),
                         scene.get("ambient", (0.2, 0.2, 0.2)), model=model))


def test_centre_of_sphere_head_on_directional(render):
    scene = _sphere_scene([{"type": "directional", "direction": [0, 0, -1]}], {})
    img = render(scene)
    # The centre pixel sees N = L = V: I = 0.2·0.2 + 0.8·1.
    c = img[H // 2, W // 2].astype(int)
    assert np.all(np.abs(c - round(0.84 * 255)) <= 1), c
    for col, row in [(64, 64), (50, 60), (80, 50), (55, 80)]:
        assert np.all(np.abs(img[row, col].astype(int) - _expected_sphere(scene, col, row)) <= 1)


def test_point_light_inverse_square_ratio(render):
    # A plane facing the camera, a point light on the axis at distance 2 and 4 (in front of it).
    def scene(dist):
        return {"width": W, "height": H, "camera": CAM, "ambient": 0,
                "lights": [{"type": "point", "position": [0, 0, dist], "intensity": 2.0, "attenuation": [0, 0, 1]}],
                "objects": [{"shape": "plane", "size": [4, 4], "transform": {"rotate": [90, 0, 0]},
                             "material": {"diffuse": 0.8, "ambient": 0}}],
                "output": {"layer": "diffuse"}}
    near, far = render(scene(2.0)), render(scene(4.0))
    # centre: 0.8 · 2 / d²  → 0.4 at d = 2, 0.1 at d = 4
    assert abs(int(near[H // 2, W // 2, 0]) - round(0.4 * 255)) <= 1
    assert abs(int(far[H // 2, W // 2, 0]) - round(0.1 * 255)) <= 1
    ratio = near[H // 2 - 2:H // 2 + 2, W // 2 - 2:W // 2 + 2, 0].mean() / far[H // 2 - 2:H // 2 + 2, W // 2 - 2:W // 2 + 2, 0].mean()
    assert ratio == pytest.approx(4.0, rel=0.03)
    # off-axis pixels follow the exact equation too
    s = scene(2.0)
    for col, row in [(20, 30), (100, 64), (64, 110)]:
        o, d = camera_ray(CAM, W, H, col, row)
        P = hit_plane(o, d, (0, 0, 0), (0, 0, 1))
        if max(abs(P[0]), abs(P[1])) > 2:
            continue
        I = shade(P, np.array([0, 0, 1.0]), unit(o - P), s["lights"], (0, 0, 0), (0.8,) * 3, (0, 0, 0), 32, (0, 0, 0))
        assert abs(int(near[row, col, 0]) - to_byte(I)[0]) <= 1


def test_spotlight_cone_edge(render):
    light = {"type": "spot", "position": [0, 0, 3], "direction": [0, 0, -1], "cutoff": 20, "exponent": 8}
    scene = {"width": W, "height": H, "camera": CAM, "ambient": 0.25, "lights": [light],
             "objects": [{"shape": "plane", "size": [6, 6], "transform": {"rotate": [90, 0, 0]},
                          "material": {"ambient": 1.0, "diffuse": 0.7}}]}
    img = render(scene).astype(int)
    ambient_only = round(0.25 * 255)
    radius = 3 * math.tan(math.radians(20))          # cone edge on the plane z = 0
    inside = outside = 0
    for col in range(0, W, 3):
        o, d = camera_ray(CAM, W, H, col, H // 2)
        P = hit_plane(o, d, (0, 0, 0), (0, 0, 1))
        r = math.hypot(P[0], P[1])
        if abs(r - radius) < 0.08 or abs(P[0]) > 3:
            continue
        if r > radius:
            assert img[H // 2, col, 0] == ambient_only
            outside += 1
        else:
            cosb = 3 / math.sqrt(9 + r * r)
            expected = 0.25 + 0.7 * cosb ** 8 * (unit([0, 0, 3] - P) @ [0, 0, 1])
            assert abs(img[H // 2, col, 0] - round(expected * 255)) <= 1
            inside += 1
    assert inside > 5 and outside > 5


def test_two_coloured_lights_sum_per_channel(render):
    lights = [{"type": "directional", "direction": [0, 0, -1], "color": [0.6, 0.1, 0]},
              {"type": "directional", "direction": [-1, 0, -1], "color": [0, 0.3, 0.5]}]
    scene = _sphere_scene(lights, {"ambient": 0.1, "diffuse": 0.9})
    img = render(scene).astype(int)
    one = render(_sphere_scene(lights[:1], {"ambient": 0.1, "diffuse": 0.9})).astype(int)
    for col, row in [(64, 64), (45, 64), (80, 70)]:
        assert np.all(np.abs(img[row, col] - _expected_sphere(scene, col, row)) <= 1)
    assert img[64, 45, 2] > one[64, 45, 2]          # the second light's blue adds


@pytest.mark.parametrize("model", ["phong", "blinn_phong"])
def test_specular_models_match_their_formula(render, model):
    lights = [{"type": "point", "position": [3, 3, 4]}]
    scene = _sphere_scene(lights, {"ambient": 0.1, "diffuse": 0.3, "specular": 0.6, "shininess": 20},
                          lighting=model)
    img = render(scene).astype(int)
    for col, row in [(64, 64), (72, 56), (78, 50), (60, 70), (85, 45)]:
        assert np.all(np.abs(img[row, col] - _expected_sphere(scene, col, row, model)) <= 1), (col, row)


def test_blinn_highlight_wider_than_phong_at_same_exponent(render):
    lights = [{"type": "directional", "direction": [-1, -1, -1]}]
    mat = {"ambient": 0, "diffuse": 0, "specular": 1, "shininess": 40}
    p = render(_sphere_scene(lights, mat, lighting="phong"))[..., 0]
    b = render(_sphere_scene(lights, mat, lighting="blinn_phong"))[..., 0]
    assert (b > 128).sum() > 2 * (p > 128).sum() > 0
    # Both peak where N bisects L and V.
    peak_p = np.unravel_index(np.argmax(p), p.shape)
    peak_b = np.unravel_index(np.argmax(b), b.shape)
    assert abs(peak_p[0] - peak_b[0]) <= 2 and abs(peak_p[1] - peak_b[1]) <= 2


def test_shininess_zero_is_uniform_specular(render):
    lights = [{"type": "directional", "direction": [0, 0, -1]}]
    scene = _sphere_scene(lights, {"ambient": 0, "diffuse": 0, "specular": 0.5, "shininess": 0})
    img = render(scene)
    # x⁰ = 1 wherever N·L > 0: every lit sphere pixel is exactly 0.5.
    lit = img[50:78, 50:78, 0]
    assert set(np.unique(lit)) <= {128}


def test_shininess_ten_thousand_is_a_tiny_finite_highlight(render):
    lights = [{"type": "directional", "direction": [0, 0, -1]}]
    scene = _sphere_scene(lights, {"ambient": 0, "diffuse": 0, "specular": 1, "shininess": 1e4})
    img = render(scene)
    # Narrower than a pixel: only the pixels nearest the peak light up, each as the equation says.
    assert (img[..., 0] > 0).sum() < 16
    for col, row in [(63, 63), (64, 64), (63, 64), (62, 63), (60, 60)]:
        assert np.all(np.abs(img[row, col].astype(int) - _expected_sphere(scene, col, row)) <= 1)
    wide = _sphere_scene(lights, {"ambient": 0, "diffuse": 0, "specular": 1, "shininess": 1e4},
                         camera={"position": [0, 0, 5], "fov": 0.5})
    big = render(wide)[..., 0].astype(int)
    assert big.max() >= 200 and np.isfinite(big).all()


def test_local_ambient_and_emission(render):
    lights = [{"type": "directional", "direction": [0, 0, -1], "ambient": [0.1, 0.2, 0.3], "intensity": 0}]
    scene = _sphere_scene(lights, {"ambient": 0.5, "emission": [0.1, 0, 0]}, ambient=0.2)
    c = render(scene)[64, 64].astype(int)
    expected = to_byte([0.1 + 0.5 * 0.3, 0.5 * 0.4, 0.5 * 0.5])
    assert np.all(np.abs(c - expected) <= 1)


def test_default_scene_is_a_lit_white_sphere(render):
    img = render({"objects": [{"shape": "sphere"}]})
    assert img.shape == (512, 512, 3)
    assert tuple(img[0, 0]) == (0, 0, 0)
    centre = img[256, 256].astype(int)
    assert centre[0] == centre[1] == centre[2] > 100
    # key light from the upper left, in front: the upper-left of the sphere is brighter
    assert img[200, 200, 0] > img[310, 310, 0]


def test_orthographic_pixel_positions(render):
    cam = {"projection": "orthographic", "height": 4, "position": [0, 0, 5]}
    scene = {"width": 64, "height": 64, "camera": cam, "lights": [{"type": "directional", "direction": [0, 0, -1]}],
             "objects": [{"shape": "sphere", "radius": 1, "segments": 128, "rings": 64}]}
    img = render(scene)[..., 0]
    covered = img > 0
    # radius 1 in a 4-unit-high view of 64 px: 16 px, area ≈ π·16²
    assert covered.sum() == pytest.approx(math.pi * 16 * 16, rel=0.03)
