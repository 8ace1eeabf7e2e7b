"""Emission maps (an object's `emission_map`): the emission term is emission ⊙ E(s, t), against the definition
and the float64 reference, and what the feature set leaves out when the map changes nothing."""
from __future__ import annotations

import numpy as np
import pytest

from renderer.features import derive_features
from renderer.scene import Scene
from support.judge import SPHERE, assert_matches_reference
from support.texturing import checker, head_on_plane, lookup, pixel_uv, png_uri, to_byte

pytestmark = pytest.mark.gl

N_PIX = 32


def _stripes_image() -> np.ndarray:
    img = np.zeros((16, 16, 3), np.uint8)
    img[::2, :, 1] = 255
    img[:, ::3, 0] = 200
    return img


def test_a_procedural_map_scales_the_emission_per_pixel(render):
    emission = (0.8, 0.5, 0.25)
    proc = {"kind": "checker", "scale": 4, "colors": [[1, 1, 1], [0.25, 0.5, 0.0]]}
    scene = head_on_plane(N_PIX, N_PIX, material={"ambient": 0.0, "emission": list(emission)}, ambient=0.0)
    scene["objects"][0]["emission_map"] = {"procedural": proc}
    img = render(scene).astype(int)
    s, t = lookup(*pixel_uv(N_PIX, N_PIX))
    want = to_byte(np.asarray(emission) * checker(s, t, 4, np.array([1.0, 1, 1]), np.array([0.25, 0.5, 0.0])))
    assert np.abs(img - want).max() <= 1


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("encoding", ["linear", "srgb"])
def test_an_image_map_matches_the_reference(shading, encoding):
    scene = {"width": 64, "height": 64, "ambient": 0.1, "output": {"encoding": encoding},
             "camera": {"position": [0, 0.5, 3.2]},
             "lights": [{"type": "directional", "direction": [-0.5, -0.4, -1]}],
             "objects": [{**SPHERE, "shading": shading,
                          "material": {"emission": [0.6, 0.5, 0.4], "ambient": 0.2, "diffuse": 0.3},
                          "texture": {"procedural": {"kind": "noise", "scale": 3}},
                          "emission_map": {"image": png_uri(_stripes_image()), "filter": "mipmap"}}]}
    assert_matches_reference(scene, masked_share=0.6 if shading == "flat" else 0.3)


@pytest.mark.parametrize("material,layer,texture,expected", [
    ({"emission": [0.5, 0.5, 0.5]}, "combined", None, "checker"),
    ({"emission": [0.5, 0.5, 0.5]}, "ambient", None, "checker"),
    ({"emission": [0.5, 0.5, 0.5]}, "diffuse", None, None),             # the emission is not in that layer
    ({"emission": [0, 0, 0]}, "combined", None, None),                  # nothing to scale
    ({"emission": [0.5, 0.5, 0.5]}, "combined", "replace", None),       # a replaced object shows T alone
])
def test_the_map_is_read_only_where_it_changes_the_image(material, layer, texture, expected):
    body = head_on_plane(8, 8, material=material, lights=[{"type": "directional", "direction": [0, 0, -1]}],
                          output={"layer": layer})
    body["objects"][0]["emission_map"] = {"procedural": {"kind": "checker"}}
    if texture:
        body["objects"][0]["texture"] = {"procedural": {"kind": "stripes"}, "mode": texture}
    (features,) = derive_features(Scene.model_validate(body))
    assert features.emission_map == expected


def test_a_mesh_without_uvs_cannot_take_one():
    body = {"objects": [{"shape": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "faces": [[0, 1, 2]],
                         "emission_map": {"procedural": {"kind": "checker"}}}]}
    with pytest.raises(ValueError, match="emission map"):
        Scene.model_validate(body)


def test_the_map_draws_apart_from_an_instanced_batch():
    # Two spheres, one emission-mapped: the mapped one draws alone (its emission is a uniform), the
    # image still matches drawing each alone.
    objs = [{**SPHERE, "transform": {"translate": [x, 0, 0]}, "material": {"emission": [0.4, 0.4, 0.4]}}
            for x in (-1.1, 1.1)]
    objs[1]["emission_map"] = {"procedural": {"kind": "stripes", "scale": 6}}
    scene = {"width": 64, "height": 32, "camera": {"position": [0, 0, 4.5]}, "objects": objs,
             "lights": [{"type": "directional", "direction": [0, 0, -1]}]}
    assert_matches_reference(scene)
