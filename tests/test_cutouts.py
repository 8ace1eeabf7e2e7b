"""Cut-outs (a texture's `alpha_cutoff`, glTF's alphaMode MASK): holes where the image's alpha is below the
cutoff, in the main pass, the shadow maps and the planar masks alike, against the float64 reference."""
from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from renderer.features import derive_features
from renderer.scene import Scene
from support.judge import SPHERE, assert_matches_reference
from support.texturing import head_on_plane, png_uri

pytestmark = pytest.mark.gl

N_PIX = 32


def _checker_alpha(n: int = 32, cell: int = 4, keep_centre: bool = True) -> np.ndarray:
    """RGBA (n, n, 4), row 0 the top: opaque orange where the cell checker is even (and in a central disc)."""
    img = np.zeros((n, n, 4), np.uint8)
    img[..., :3] = (200, 120, 60)
    yy, xx = np.mgrid[:n, :n]
    keep = (xx // cell + yy // cell) % 2 == 0
    if keep_centre:
        keep |= (xx - n / 2) ** 2 + (yy - n / 2) ** 2 < 40
    img[..., 3] = np.where(keep, 255, 0)
    return img


@pytest.mark.parametrize("cutoff", [0.2, 0.5, 0.8])
def test_a_hole_shows_what_is_behind_it(render, cutoff):
    # A horizontal alpha ramp on a head-on plane over a blue one (pixel column c reads texel c): where the
    # alpha is below the cutoff the blue plane shows.
    ramp = np.zeros((4, 64, 4), np.uint8)
    ramp[..., :3] = 255
    ramp[..., 3] = (np.arange(64) * 4 + 2).astype(np.uint8)[None, :]
    scene = head_on_plane(64, 8, texture={"image": png_uri(ramp), "filter": "nearest", "alpha_cutoff": cutoff,
                                          "mode": "replace"})
    scene["objects"].append({"shape": "plane", "size": [40, 40], "transform": {"rotate": [90, 0, 0],
                             "translate": [0, 0, -1]}, "material": {"ambient": 1.0, "color": [0, 0, 1]}})
    img = render(scene).astype(int)
    alpha = (np.arange(64) * 4 + 2) / 255.0
    holes = alpha < cutoff
    assert (img[:, holes] == [0, 0, 255]).all() and (img[:, ~holes] == [255, 255, 255]).all()


@pytest.mark.parametrize("technique", ["map", "planar"])
@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_a_cut_out_sphere_and_its_shadow_match_the_reference(technique, shading):
    scene = {"width": 96, "height": 96, "ambient": 0.2, "camera": {"position": [0, 2.5, 4], "target": [0, 0, 0]},
             "shadows": {"technique": technique},
             "lights": [{"type": "point", "position": [1, 4, 2], "cast_shadows": True}],
             "objects": [{**SPHERE, "shading": shading, "material": {"diffuse": 0.8},
                          "texture": {"image": png_uri(_checker_alpha()), "filter": "nearest", "alpha_cutoff": 0.5}},
                         {"shape": "plane", "size": [6, 6], "transform": {"translate": [0, -1.2, 0]},
                          "material": {"diffuse": 0.7}}]}
    # The holes' rims are silhouettes (left out of the interior as every edge is); the holes' shadows on the
    # plane are shadow edges. Inside them, the images agree as every other shadow test's do.
    gl, ref = assert_matches_reference(scene, masked_share=0.8, rmse=1.5, max_steps=8)
    # Some light passes through the holes onto the plane, inside the sphere's shadow.
    lit_plane = (ref.ids == 1) & (ref.visibility[..., 0] == 1)
    shadowed_plane = (ref.ids == 1) & (ref.visibility[..., 0] == 0)
    assert lit_plane.sum() > 100 and shadowed_plane.sum() > 100


def test_an_image_without_holes_under_the_cutoff_reads_no_alpha():
    opaque = _checker_alpha()
    opaque[..., 3] = 200
    body = head_on_plane(8, 8, texture={"image": png_uri(opaque), "alpha_cutoff": 0.5})
    (features,) = derive_features(Scene.model_validate(body))
    assert not features.alpha_cutoff
    body["objects"][0]["texture"]["alpha_cutoff"] = 0.9
    (features,) = derive_features(Scene.model_validate(body))
    assert features.alpha_cutoff


def test_the_cut_is_made_in_every_layer():
    body = head_on_plane(8, 8, texture={"image": png_uri(_checker_alpha()), "alpha_cutoff": 0.5},
                         output={"layer": "normal"})
    (features,) = derive_features(Scene.model_validate(body))
    assert features.alpha_cutoff and features.texture is None and features.uv


@pytest.mark.parametrize("texture,message", [
    ({"procedural": {"kind": "checker"}, "alpha_cutoff": 0.5}, "applies to an image"),
    ({"image": png_uri(_checker_alpha()), "alpha_cutoff": 1.5}, "less than or equal to 1"),
    ({"image": png_uri(_checker_alpha()), "alpha_cutoff": -0.1}, "greater than or equal to 0"),
])
def test_a_bad_cutoff_is_refused(texture, message):
    with pytest.raises(ValidationError, match=message):
        Scene.model_validate({"objects": [{"shape": "sphere", "texture": texture}]})
