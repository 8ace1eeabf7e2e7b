"""The reference renderer against values computed by hand from the equation.

A two-triangle quad in z = 0 with tilted vertex normals, seen head-on, under
each light type and in each shading mode; then textures, bump, shadows and
the encodings at chosen pixels.
"""
from __future__ import annotations

import base64
import io
import math

import numpy as np
import pytest
from PIL import Image

from support.exact import camera_ray, shade, unit
from renderer.reference import render_reference
from renderer.reference.textures import noise_hash, value_noise
from renderer.scene import Scene

W = H = 16
CAM = {"position": [0.2, 0.1, 4], "target": [0, 0, 0], "fov": 40}
QUAD_V = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], dtype=float)
QUAD_F = np.array([[0, 1, 2], [0, 2, 3]])
QUAD_N = np.array([unit([-0.4, -0.3, 1]), unit([0.5, -0.2, 1]), unit([0.3, 0.6, 1]), unit([-0.5, 0.4, 1])])
MAT = {"color": [0.9, 0.6, 0.3], "ambient": 0.25, "diffuse": 0.7, "specular": 0.5, "shininess": 8}
LIGHTS = {
    "directional": {"type": "directional", "direction": [0.3, -0.4, -1], "color": [1, 0.9, 0.8]},
    "point": {"type": "point", "position": [0.8, 0.6, 1.5], "attenuation": [0.6, 0.2, 0.1], "ambient": 0.05},
    "spot": {"type": "spot", "position": [0.2, 0.1, 2], "direction": [0, 0, -1], "cutoff": 35, "exponent": 3,
             "penumbra": 0.5, "intensity": 1.2},
}


def _quad_scene(light, shading, lighting="phong"):
    return {"width": W, "height": H, "camera": CAM, "shading": shading, "lighting": lighting,
            "lights": [light], "ambient": 0.1,
            "objects": [{"shape": "mesh", "vertices": QUAD_V.tolist(), "faces": QUAD_F.tolist(),
                         "normals": QUAD_N.tolist(), "material": MAT}]}


def _expected(scene, light, col, row):
    o, d = camera_ray(scene["camera"], W, H, col, row)
    t = -o[2] / d[2]
    P = o + t * d
    tri = 0 if P[1] <= P[0] else 1
    a, b, c = QUAD_V[QUAD_F[tri]]
    # barycentric weights by areas
    def area(p, q, r):
        return np.cross(q - p, r - p)[2] / 2
    full = area(a, b, c)
    w = np.array([area(P, b, c), area(a, P, c), area(a, b, P)]) / full
    C = np.array(MAT["color"])
    ka, kd, ks = C * MAT["ambient"], C * MAT["diffuse"], np.full(3, MAT["specular"])
    args = dict(ka=ka, kd=kd, ks=ks, shininess=MAT["shininess"], ambient=(0.1,) * 3, model=scene["lighting"])
    mode = scene["shading"]
    if mode == "flat":
        cen = (a + b + c) / 3
        return shade(cen, np.array([0, 0, 1.0]), unit(o - cen), [light], **args)
    if mode == "phong":
        N = unit(w @ QUAD_N[QUAD_F[tri]])
        return shade(P, N, unit(o - P), [light], **args)
    # gouraud: the equation at the three corners, interpolated (the ambient part is constant)
    corners = [shade(v, n, unit(o - v), [light], **args) for v, n in zip(QUAD_V[QUAD_F[tri]], QUAD_N[QUAD_F[tri]])]
    return w @ np.array(corners)


PIXELS = [(3, 4), (11, 5), (5, 11), (12, 12), (8, 8)]


@pytest.mark.parametrize("lighting", ["phong", "blinn_phong"])
@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("kind", list(LIGHTS))
def test_quad_pixels_match_the_equation(kind, shading, lighting):
    light = LIGHTS[kind]
    scene = _quad_scene(light, shading, lighting)
    ref = render_reference(Scene.model_validate(scene))
    for col, row in PIXELS:
        want = np.clip(_expected(scene, light, col, row), 0, 1)
        got = ref.color[row, col]
        assert np.allclose(got, want, atol=1e-9), (col, row, got, want)
        assert ref.ids[row, col] == 0


def _png(arr: np.ndarray) -> str:
    buf = io.BytesIO()
    Image.fromarray(arr).save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def _plane_scene(texture=None, bump=None, layer="combined", **kw):
    obj = {"shape": "plane", "size": [2, 2], "transform": {"rotate": [90, 0, 0]}}
    if texture:
        obj["texture"] = texture
    if bump:
        obj["bump"] = bump
    return {"width": 16, "height": 16, "camera": {"projection": "orthographic", "height": 2},
            "lights": [{"type": "directional", "direction": [0, 0, -1]}], "objects": [obj],
            "output": {"layer": layer}, **kw}


def test_checker_replace_texture_per_pixel():
    tex = {"procedural": {"kind": "checker", "scale": 4, "colors": [[1, 0, 0], [0, 0, 1]]}, "mode": "replace"}
    ref = render_reference(Scene.model_validate(_plane_scene(tex)))
    # Rotated +90° about x the plane faces +z and its object z is −y: s = (x + 1)/2, t = (y + 1)/2.
    for col, row in [(0, 0), (3, 0), (4, 0), (5, 9), (15, 15)]:
        x = 2 * (col + 0.5) / 16 - 1
        y = 1 - 2 * (row + 0.5) / 16
        s, t = (x + 1) / 2, (y + 1) / 2
        even = (math.floor(4 * s) + math.floor(4 * t)) % 2 == 0
        assert np.allclose(ref.color[row, col], [1, 0, 0] if even else [0, 0, 1]), (col, row)


def test_image_texture_nearest_addresses_texels_from_the_bottom():
    img = np.zeros((2, 4, 3), dtype=np.uint8)          # PIL rows: top first
    img[0, :, 0] = [10, 20, 30, 40]                    # the top row of the image is texel row r = 1
    img[1, :, 1] = [50, 60, 70, 80]                    # the bottom row is r = 0
    tex = {"image": _png(img), "filter": "nearest", "mode": "replace"}
    ref = render_reference(Scene.model_validate(_plane_scene(tex)))
    # pixel (col 1, row 14): x = −0.8125 → s = 0.09 → c = 0; y = −0.8125 → t = 0.09 → r = 0 (bottom row)
    assert np.allclose(ref.color[14, 1] * 255, [0, 50, 0])
    assert np.allclose(ref.color[1, 14] * 255, [40, 0, 0])


def test_linear_filter_and_clamp_wrap():
    img = np.zeros((1, 2, 3), dtype=np.uint8)
    img[0, 0] = 0
    img[0, 1] = 200
    tex = {"image": _png(img), "filter": "linear", "wrap": "clamp", "mode": "replace"}
    ref = render_reference(Scene.model_validate(_plane_scene(tex)))
    for col in range(16):
        s = (col + 0.5) / 16
        u = min(max(s * 2 - 0.5, 0.0), 1.0)            # between the texel centres 0.25 and 0.75
        assert ref.color[8, col, 0] * 255 == pytest.approx(200 * u, abs=1e-9)


def test_noise_hash_matches_the_shared_definition():
    def h(i, j, seed):
        m = 0xFFFFFFFF
        x = ((i & m) * 0x8da6b343 & m) ^ ((j & m) * 0xd8163841 & m) ^ ((seed & m) * 0xcb1ab31f & m)
        x ^= x >> 16
        x = x * 0x7feb352d & m
        x ^= x >> 15
        x = x * 0x846ca68b & m
        x ^= x >> 16
        return x
    for i, j, seed in [(0, 0, 0), (1, 2, 3), (-5, 7, 11), (123456, -98765, 2**31 - 1)]:
        assert int(noise_hash(np.array([i]), np.array([j]), seed)[0]) == h(i, j, seed)
    # at a lattice point the noise is the lattice value; between, the smooth blend
    assert value_noise(np.array([3.0]), np.array([-2.0]), 5)[0] == (h(3, -2, 5) >> 8) / 2**24
    n00, n10 = (h(3, -2, 5) >> 8) / 2**24, (h(4, -2, 5) >> 8) / 2**24
    w = 0.25 ** 2 * (3 - 2 * 0.25)
    assert value_noise(np.array([3.25]), np.array([-2.0]), 5)[0] == pytest.approx(n00 + w * (n10 - n00), abs=1e-15)


def test_bump_ramp_tilts_the_normal_by_the_true_slope():
    ramp = np.tile(np.arange(16, dtype=np.uint8)[None, :] * 16, (4, 1))      # grey ramp along s
    img = np.repeat(ramp[..., None], 3, axis=2)
    bump = {"height": {"image": _png(img), "filter": "linear", "wrap": "clamp"}, "strength": 0.5}
    ref = render_reference(Scene.model_validate(_plane_scene(bump=bump, layer="normal")))
    # h(s) = 0.5 · 16·c/255 at texel centres: slope per unit s = 0.5 · 16 · 16 / 255; the plane is
    # 2 wide so per unit x it is half that; the normal of z = f(x) is (−f', 0, 1) normalised.
    slope = 0.5 * 16 * 16 / 255 / 2
    want = unit([-slope, 0, 1])
    assert np.allclose(ref.color[8, 8], 0.5 * (want + 1), atol=1e-9)


def test_exact_shadows_map_and_planar():
    def scene(technique, light_y=2.5):
        return {"width": 32, "height": 32, "ambient": 0.2,
                "camera": {"position": [0, 6, 0.01], "target": [0, 0, 0]},
                "lights": [{"type": "point", "position": [0, light_y, 0], "cast_shadows": True}],
                "shadows": {"technique": technique},
                "objects": [{"shape": "plane", "size": [6, 6], "material": {"ambient": 1, "diffuse": 1}},
                            {"shape": "sphere", "radius": 0.5, "transform": {"translate": [0, 1.5, 0]},
                             "receive_shadows": True}]}
    for technique in ("map", "planar"):
        ref = render_reference(Scene.model_validate(scene(technique)))
        # A plane pixel 1.16 from the centre: outside the sphere's disc as the camera sees it (0.67),
        # inside its shadow (radius 2.5·tan(asin(0.5/1)) = 1.44): only the ambient term 1·0.2 is left.
        col, row = 16, 16 + 7
        assert ref.ids[row, col] == 0
        assert ref.visibility[row, col, 0] == 0.0
        assert np.allclose(ref.color[row, col], 0.2)
        # a corner of the plane is lit
        assert ref.visibility[1, 1, 0] == 1.0
    # planar does not darken the sphere's own far side... nor anything when the light is below the plane
    below = render_reference(Scene.model_validate(scene("planar", light_y=-1.0)))
    assert (below.visibility == 1).all()
    none = render_reference(Scene.model_validate(scene("none")))
    assert (none.visibility == 1).all() and none.casting_lights == []


def test_srgb_encoding_alpha_and_background():
    s = _plane_scene(ambient=0.0, background=[0.5, 0.5, 0.5],
                     camera={"projection": "orthographic", "height": 4})
    s["output"] = {"encoding": "srgb", "alpha": True}
    ref = render_reference(Scene.model_validate(s))
    c = 0.8                                            # k_d = 0.8, N·L = 1
    enc = 1.055 * c ** (1 / 2.4) - 0.055
    assert np.allclose(ref.color[8, 8], [enc, enc, enc, 1.0])
    bg = 1.055 * 0.5 ** (1 / 2.4) - 0.055
    assert np.allclose(ref.color[0, 0], [bg, bg, bg, 0.0])
    assert ref.ids[0, 0] == -1 and ref.ids[8, 8] == 0


def test_vanishing_vertex_normal_takes_the_face_normal():
    # Two triangles folded so that the shared vertices' summed normals cancel at one vertex.
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    f = [[0, 1, 2], [0, 2, 1]]                      # the same triangle twice, opposite windings
    s = {"width": 8, "height": 8, "camera": {"position": [0.3, 0.3, 3], "target": [0.3, 0.3, 0]},
         "lights": [{"type": "directional", "direction": [0, 0, -1]}], "shading": "phong",
         "objects": [{"shape": "mesh", "vertices": v, "faces": f}]}
    ref = render_reference(Scene.model_validate(s))
    assert np.isfinite(ref.color).all()
    # the face seen (either) gives N = ±z, two-sided: the full diffuse 0.8 plus ambient 0.04
    assert np.allclose(ref.color[4, 3], 0.84)
