"""Blended objects (an object's `blend`, glTF's alphaMode BLEND, an MTL d below 1): composited over what is
behind them, farthest first, against the definition and the float64 reference."""
from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from renderer.features import derive_features
from renderer.scene import Scene
from renderer.scene.blending import blend_order
from support.judge import SPHERE, assert_matches_reference
from support.texturing import head_on_plane, png_uri

pytestmark = pytest.mark.gl


def _ramp(n: int = 16) -> np.ndarray:
    img = np.zeros((n, n, 4), np.uint8)
    img[..., :3] = (60, 200, 90)
    img[..., 3] = np.linspace(0, 255, n).astype(np.uint8)[None, :]
    return img


def _spheres(encoding="linear", alpha=False, shading=None) -> dict:
    near = {**SPHERE, "transform": {"translate": [-0.8, 0, 0]}, "blend": {"opacity": 0.5},
            "material": {"color": [1, 0.2, 0.2], "specular": 0.5}}
    far = {**SPHERE, "transform": {"translate": [0.6, 0, -1]}, "material": {"color": [0.2, 0.3, 1]},
           "texture": {"image": png_uri(_ramp()), "filter": "mipmap"}, "blend": {"opacity": 0.9}}
    if shading:
        near["shading"] = far["shading"] = shading
    return {"width": 96, "height": 72, "ambient": 0.2, "camera": {"position": [0, 1, 5]},
            "output": {"encoding": encoding, "alpha": alpha}, "shadows": {"technique": "map"},
            "lights": [{"type": "directional", "direction": [-0.4, -0.6, -1], "cast_shadows": True}],
            "objects": [{"shape": "box", "size": [4, 0.2, 2], "transform": {"translate": [0, -1, 0]},
                         "material": {"color": [0.9, 0.9, 0.2]}}, near, far]}


@pytest.mark.parametrize("opacity", [0.0, 0.3, 1.0])
def test_a_constant_opacity_mixes_with_what_is_behind(render, opacity):
    # A white replaced plane in front of a blue one: each pixel is opacity·white + (1 − opacity)·blue.
    scene = head_on_plane(16, 16, texture={"procedural": {"kind": "checker", "colors": [[1, 1, 1], [1, 1, 1]]},
                                           "mode": "replace"})
    scene["objects"][0]["blend"] = {"opacity": opacity}
    scene["objects"].append({"shape": "plane", "size": [40, 40], "material": {"ambient": 1.0, "color": [0, 0, 1]},
                             "transform": {"rotate": [90, 0, 0], "translate": [0, 0, -1]}})
    img = render(scene).astype(int)
    want = np.floor(np.array([opacity, opacity, 1.0]) * 255 + 0.5)
    assert np.abs(img - want).max() <= 1


def test_the_alpha_channel_composites_over():
    scene = head_on_plane(8, 8, texture={"procedural": {"kind": "checker", "colors": [[1, 1, 1], [1, 1, 1]]},
                                         "mode": "replace"}, output={"alpha": True}, background=[0, 0, 0])
    scene["objects"][0]["blend"] = {"opacity": 0.4}
    from renderer import render
    img = render(scene).astype(int)
    assert np.abs(img[..., 3] - 102).max() <= 1 and np.abs(img[..., 0] - 102).max() <= 1   # 0.4 over nothing


@pytest.mark.parametrize("encoding,alpha", [("linear", False), ("linear", True), ("srgb", False), ("srgb", True)])
def test_two_blended_spheres_and_their_shadows_match_the_reference(encoding, alpha):
    assert_matches_reference(_spheres(encoding, alpha), masked_share=0.5)


@pytest.mark.parametrize("shading", ["flat", "gouraud"])
def test_blending_in_the_other_shading_modes(shading):
    assert_matches_reference(_spheres(shading=shading), masked_share=0.7 if shading == "flat" else 0.5)


def test_blended_objects_draw_farthest_first():
    scene = Scene.model_validate(_spheres())
    assert blend_order(scene) == [2, 1]            # the far sphere first, then the near one; the box is opaque


@pytest.mark.parametrize("blend,texture,expected", [
    ({"opacity": 1.0}, None, None),                                 # α = 1 everywhere: drawn opaque
    ({"opacity": 0.5}, None, "constant"),
    ({"opacity": 1.0}, "ramp", "texture"),
    ({"opacity": 1.0, "texture_alpha": False}, "ramp", None),
    ({"opacity": 1.0}, "opaque", None),                             # an image whose alpha is 255 throughout
])
def test_what_the_program_reads_of_alpha(blend, texture, expected):
    body = head_on_plane(8, 8)
    if texture:
        img = _ramp()
        if texture == "opaque":
            img[..., 3] = 255
        body["objects"][0]["texture"] = {"image": png_uri(img)}
    body["objects"][0]["blend"] = blend
    (features,) = derive_features(Scene.model_validate(body))
    assert features.blend == expected


@pytest.mark.parametrize("blend,message", [({"opacity": 1.5}, "less than or equal to 1"),
                                           ({"opacity": -0.5}, "greater than or equal to 0"),
                                           ({"opacity": 0.5, "alpha": 1}, "Extra inputs")])
def test_a_bad_blend_is_refused(blend, message):
    with pytest.raises(ValidationError, match=message):
        Scene.model_validate({"objects": [{"shape": "sphere", "blend": blend}]})
