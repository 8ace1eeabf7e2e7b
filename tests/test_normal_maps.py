"""Normal maps (a bump's `normal`): the tangent-space normal read from an image, against the definition.

n = (2·rgb − 1) ⊙ (strength, strength, 1) in the frame (T, B, m): T along P_s, B on P_t's side
(docs/textures.md). On a head-on plane P_s is +x and P_t is +y on screen, so the `normal` layer
shows n itself; mirrored coordinates (a negative repeat) turn T and B around.
"""
from __future__ import annotations

import numpy as np
import pytest

from support.exact import unit
from support.judge import SPHERE, assert_matches_reference
from support.texturing import head_on_plane, png_uri, to_byte

pytestmark = pytest.mark.gl

SHADINGS = ["flat", "gouraud", "phong"]
N_PIX = 32


def _map(rgb) -> np.ndarray:
    return np.tile(np.asarray(rgb, dtype=np.uint8)[None, None, :], (8, 8, 1))


def _expected(rgb, strength=1.0, flip_s=1.0, flip_t=1.0) -> np.ndarray:
    n = (2.0 * np.asarray(rgb) / 255.0 - 1.0) * np.array([strength, strength, 1.0])
    return unit(n * np.array([flip_s, flip_t, 1.0]))


@pytest.mark.parametrize("shading", SHADINGS)
@pytest.mark.parametrize("rgb,strength", [((200, 128, 220), 1.0), ((90, 40, 200), 1.0), ((200, 60, 200), 0.5),
                                          ((128, 128, 255), 3.0)])
def test_a_constant_map_gives_its_normal(render, shading, rgb, strength):
    bump = {"normal": {"image": png_uri(_map(rgb)), "filter": "nearest"}, "strength": strength}
    img = render(head_on_plane(N_PIX, N_PIX, bump=bump, shading=shading, output={"layer": "normal"}))
    want = to_byte((_expected(rgb, strength) + 1) / 2)
    assert np.abs(img.astype(int) - want).max() <= 1


@pytest.mark.parametrize("repeat,flips", [((-1.0, 1.0), (-1.0, 1.0)), ((1.0, -2.0), (1.0, -1.0))])
def test_mirrored_coordinates_turn_the_frame_around(render, repeat, flips):
    rgb = (190, 80, 210)
    bump = {"normal": {"image": png_uri(_map(rgb)), "filter": "nearest", "repeat": list(repeat)}}
    img = render(head_on_plane(N_PIX, N_PIX, bump=bump, output={"layer": "normal"}))
    want = to_byte((_expected(rgb, 1.0, *flips) + 1) / 2)
    assert np.abs(img.astype(int) - want).max() <= 1


def _wavy_map(n: int = 64) -> np.ndarray:
    s = (np.arange(n) + 0.5) / n
    x = 0.6 * np.sin(2 * np.pi * 3 * s)[None, :].repeat(n, 0)
    y = 0.4 * np.cos(2 * np.pi * 2 * s)[:, None].repeat(n, 1)
    z = np.sqrt(np.clip(1 - x * x - y * y, 0, 1))
    return np.round((np.stack([x, y, z], -1) + 1) / 2 * 255).astype(np.uint8)


@pytest.mark.parametrize("shading", SHADINGS)
def test_a_normal_mapped_sphere_matches_the_reference(shading):
    scene = {"width": 64, "height": 64, "ambient": 0.1,
             "camera": {"position": [0, 0.6, 3.2], "target": [0, 0, 0]},
             "lights": [{"type": "directional", "direction": [-0.5, -0.4, -1.0]}],
             "objects": [{**SPHERE, "shading": shading,
                          "material": {"ambient": 0.2, "diffuse": 0.7, "specular": 0.3, "shininess": 12},
                          "bump": {"normal": {"image": png_uri(_wavy_map()), "filter": "linear"},
                                   "strength": 0.8}}]}
    # Gouraud and flat evaluate the map at vertices and centroids (as their bump maps do): the lecture's
    # polygon mesh in the reference, so the same bounds as every other bump test hold.
    # Flat shading's every facet edge is an edge of the image: more of it is left out of the interior.
    assert_matches_reference(scene, rmse=1.0, max_steps=4.0, masked_share=0.6 if shading == "flat" else 0.3)
