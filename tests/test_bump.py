"""Bump mapping: Blinn's perturbation against the definition, in float64, in every shading mode."""
from __future__ import annotations

import math

import numpy as np
import pytest

from support.exact import shade, unit
from support.texturing import fake_sphere, head_on_plane, lookup, noise, pixel_uv, png_uri, srgb_encode, to_byte

pytestmark = pytest.mark.gl

SHADINGS = ["flat", "gouraud", "phong"]
N_PIX = 64
LUM = np.array([0.2126, 0.7152, 0.0722])

# A 64-column grey ramp: texel c holds 4c, so with `linear` filtering the stored value
# between texel centres is (4/255)·(64 s − 0.5) and its central difference is 4·64/255 per unit s.
RAMP_S = np.repeat(np.repeat((4 * np.arange(64)).astype(np.uint8)[None, :, None], 4, axis=0), 3, axis=2)
RAMP_T = np.ascontiguousarray(np.transpose(RAMP_S, (1, 0, 2))[::-1])      # grows upwards (t)
SLOPE_PER_S = 4 * 64 / 255.0
# repeat 0.5 / offset 0.25 keeps every lookup (vertices and central differences) inside the ramp.
HEIGHT = {"filter": "linear", "wrap": "clamp", "repeat": [0.5, 0.5], "offset": [0.25, 0.25]}
PLANE_SIZE = 2.0                                                             # head_on_plane, square view


def _ramp_normal(strength: float, along: str) -> np.ndarray:
    # h along x: dh/dx = h_s · ds/dx = strength · SLOPE_PER_S · 0.5 / plane width
    slope = strength * SLOPE_PER_S * 0.5 / PLANE_SIZE
    return unit([-slope, 0, 1]) if along == "s" else unit([0, -slope, 1])


def _bump(image, strength, **kw):
    return {"height": {"image": png_uri(image), **HEIGHT, **kw}, "strength": strength}


@pytest.mark.parametrize("shading", SHADINGS)
@pytest.mark.parametrize("along,strength", [("s", 2.0), ("t", 2.0), ("s", -3.0)])
def test_linear_ramp_tilts_the_normal_by_the_slope(render, shading, along, strength):
    image = RAMP_S if along == "s" else RAMP_T
    scene = head_on_plane(N_PIX, N_PIX, bump=_bump(image, strength), shading=shading, output={"layer": "normal"})
    img = render(scene).astype(int)
    m = _ramp_normal(strength, along)
    # the tilt is atan(strength × slope), slope the height per unit length of the surface
    tilt = math.degrees(math.acos(m[2]))
    assert tilt == pytest.approx(math.degrees(math.atan(abs(strength) * SLOPE_PER_S * 0.5 / PLANE_SIZE)))
    assert np.abs(img - to_byte((m + 1) / 2)).max() <= 1


@pytest.mark.parametrize("shading", SHADINGS)
def test_ramp_shading_matches_the_equation(render, shading):
    light = {"type": "directional", "direction": [0.6, -0.3, -1.0]}
    material = {"ambient": 0.1, "diffuse": 0.7, "specular": 0.5, "shininess": 8}
    scene = head_on_plane(N_PIX, N_PIX, bump=_bump(RAMP_S, 2.5), shading=shading, lights=[light],
                          material=material, ambient=0.2)
    img = render(scene).astype(int)
    N = _ramp_normal(2.5, "s")
    I = shade(np.zeros(3), N, np.array([0, 0, 1.0]), [light], (0.1,) * 3, (0.7,) * 3, (0.5,) * 3, 8, (0.2,) * 3)
    assert np.abs(img - to_byte(I)).max() <= 1
    flat = render(head_on_plane(N_PIX, N_PIX, shading=shading, lights=[light], material=material, ambient=0.2))
    assert np.abs(flat.astype(int) - img).min() >= 15         # the bump visibly changes the light


@pytest.mark.parametrize("shading", SHADINGS)
def test_mesh_tangents_come_from_its_uvs(render, shading):
    # The same ramp on a two-triangle mesh quad with its own uvs (tangents from the UV derivatives).
    v = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]
    scene = head_on_plane(N_PIX, N_PIX, shading=shading, output={"layer": "normal"})
    scene["objects"] = [{"shape": "mesh", "vertices": v, "faces": [[0, 1, 2], [0, 2, 3]],
                         "uvs": [[0, 0], [1, 0], [1, 1], [0, 1]], "bump": _bump(RAMP_S, 2.0)}]
    img = render(scene).astype(int)
    assert np.abs(img - to_byte((_ramp_normal(2.0, "s") + 1) / 2)).max() <= 1


def test_heights_are_never_srgb_decoded(render):
    scene = head_on_plane(N_PIX, N_PIX, bump=_bump(RAMP_S, 2.0), output={"layer": "normal", "encoding": "srgb"})
    img = render(scene).astype(int)
    assert np.abs(img - to_byte(srgb_encode((_ramp_normal(2.0, "s") + 1) / 2))).max() <= 1


CONSTANT_HEIGHTS = {
    "grey image": lambda: {"image": png_uri(np.full((3, 5, 3), 128, dtype=np.uint8))},
    "grey image, mipmap": lambda: {"image": png_uri(np.full((4, 4, 3), 77, dtype=np.uint8)), "filter": "mipmap"},
    "checker of one colour": lambda: {"procedural": {"kind": "checker", "colors": [[0.4, 0.5, 0.6]] * 2}},
    "noise of one colour": lambda: {"procedural": {"kind": "noise", "colors": [[0.3, 0.3, 0.3]] * 2}},
}


@pytest.mark.parametrize("height", list(CONSTANT_HEIGHTS))
@pytest.mark.parametrize("shading", SHADINGS)
def test_constant_height_leaves_the_image_unchanged(render, height, shading):
    objects = [{"shape": "sphere", "segments": 24, "rings": 12, "transform": {"translate": [-1.2, 0.6, 0]}},
               {"shape": "torus", "segments": 24, "rings": 12, "transform": {"translate": [1.2, 0.6, 0],
                                                                             "rotate": [60, 0, 0]}},
               {"shape": "cone", "segments": 16, "transform": {"translate": [-1.2, -1, 0]}},
               {"shape": "box", "transform": {"translate": [1.2, -1, 0], "rotate": [30, 40, 0]}}]
    for o in objects:
        o["material"] = {"specular": 0.8, "shininess": 20, "color": [0.8, 0.6, 0.4]}
    base = {"width": 96, "height": 96, "shading": shading, "camera": {"position": [0, 0, 6]},
            "lights": [{"type": "point", "position": [2, 3, 4]}, {"type": "directional", "direction": [1, 0, -1]}],
            "objects": objects}
    bumped = {**base, "objects": [{**o, "bump": {"height": CONSTANT_HEIGHTS[height](), "strength": 5.0}}
                                  for o in objects]}
    assert np.array_equal(render(base), render(bumped))


def _procedural_normals(fn, delta, strength, repeat, offset):
    """m' per pixel of the head-on plane for a procedural height fn(s, t) → colour (float64)."""
    s, t = lookup(*pixel_uv(N_PIX, N_PIX), repeat, offset)

    def h(a, b):
        return strength * fn(a, b) @ LUM

    hs = (h(s + delta, t) - h(s - delta, t)) / (2 * delta)
    ht = (h(s, t + delta) - h(s, t - delta)) / (2 * delta)
    # P_s = (width/repeat_u) x̂, P_t = (height/repeat_v) ŷ, m = ẑ on the head-on plane
    n = np.stack([-hs * repeat[0] / PLANE_SIZE, -ht * repeat[1] / PLANE_SIZE, np.ones_like(s)], -1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True), s, t


def test_noise_height_matches_the_definition(render):
    repeat, offset, scale = (1.5, 1.0), (-0.4, 0.2), 3.0
    proc = {"kind": "noise", "scale": scale, "seed": 9, "colors": [[1, 1, 1], [0, 0, 0]]}
    bump = {"height": {"procedural": proc, "repeat": list(repeat), "offset": list(offset)}, "strength": 0.15}
    img = render(head_on_plane(N_PIX, N_PIX, bump=bump, output={"layer": "normal"})).astype(int)
    n, _, _ = _procedural_normals(lambda a, b: noise(a, b, scale, (1, 1, 1), (0, 0, 0), 9),
                                  1 / (64 * scale), 0.15, repeat, offset)
    assert np.abs(img - to_byte((n + 1) / 2)).max() <= 1
    assert img[..., 0].std() > 5


def test_fake_sphere_height_matches_the_definition(render):
    bump = {"height": {"procedural": {"kind": "fake_sphere"}}, "strength": 0.5}
    img = render(head_on_plane(N_PIX, N_PIX, bump=bump, output={"layer": "normal"})).astype(int)
    n, s, t = _procedural_normals(fake_sphere, 1 / 512, 0.5, (1, 1), (0, 0))
    keep = np.abs(np.hypot(s - 0.5, t - 0.5) - 0.3) > 4 / 512      # away from the disc's rim
    assert np.abs(img - to_byte((n + 1) / 2))[keep].max() <= 1
    # inside the disc the height falls outwards: the normal leans outwards
    assert img[N_PIX // 2, N_PIX // 2 + 8, 0] > 140 and img[N_PIX // 2, N_PIX // 2 - 8, 0] < 115


def test_back_faces_negate_the_perturbed_normal(render):
    # The plane seen from behind: the normal layer shows −m', not the flip of an unbumped normal.
    scene = head_on_plane(N_PIX, N_PIX, bump=_bump(RAMP_S, 2.0), output={"layer": "normal"})
    scene["objects"][0]["transform"]["rotate"] = [-90, 0, 0]          # normal now −z, away from the eye
    img = render(scene).astype(int)
    m = _ramp_normal(2.0, "s")
    # rotating by −90° about x maps the plane's t direction to −y: the ramp still runs along +x
    assert np.abs(img - to_byte((-np.array([m[0], 0, -m[2]]) + 1) / 2)).max() <= 1


def test_sphere_bump_is_finite_at_the_poles(render):
    # Looking down on the pole, where ∂P/∂u vanishes: unperturbed there, no holes anywhere.
    scene = {"width": 64, "height": 64, "camera": {"position": [0, 5, 0.001]},
             "lights": [{"type": "directional", "direction": [0, -1, 0]}],
             "objects": [{"shape": "sphere", "bump": {"height": {"procedural": {"kind": "noise", "scale": 10}},
                                                     "strength": 0.05}}]}
    for shading in SHADINGS:
        img = render({**scene, "shading": shading}).astype(int)
        assert img[22:42, 22:42].min() > 60, shading          # the disc's radius is about 15 pixels
