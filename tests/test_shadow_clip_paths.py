"""The light-clip position of a shadow-map lookup: interpolated per vertex or transformed per pixel.

Programs with up to MAX_SHADOW_CLIP_VARYINGS directional/spot shadowed
lights (shaders/chunks/shadow_count.glsl) take M·(P, 1) from the vertex
stage; programs with more transform per pixel. Both must see the same
shadow: the same light repeated past the threshold gives, per light, the
visibility of the single light.
"""
import copy

import numpy as np
import pytest

pytestmark = pytest.mark.gl

SCENE = {
    "width": 160, "height": 160, "ambient": 0.1,
    "camera": {"position": [0, 3, 6], "target": [0, 0.5, 0], "fov": 45},
    "lights": [],
    "shadows": {"technique": "map", "map_size": 512},
    "output": {"layer": "shadow"},
    "objects": [
        {"shape": "sphere", "radius": 1, "segments": 48, "rings": 24, "transform": {"translate": [0, 1, 0]}},
        {"shape": "plane", "size": [8, 8]},
    ],
}
LIGHTS = {
    "spot": {"type": "spot", "position": [2, 5, 2], "direction": [-2, -5, -2], "cutoff": 40, "cast_shadows": True},
    "directional": {"type": "directional", "direction": [-1, -2, -0.5], "cast_shadows": True},
}


@pytest.mark.parametrize("kind", sorted(LIGHTS))
@pytest.mark.parametrize("shading", ["phong", "gouraud"])
def test_per_vertex_and_per_pixel_light_clip_agree(render, kind, shading):
    one = copy.deepcopy(SCENE)
    for obj in one["objects"]:
        obj["shading"] = shading
    one["lights"] = [LIGHTS[kind]]
    many = copy.deepcopy(one)
    many["lights"] = [LIGHTS[kind]] * 5          # past the 4 interpolated light-clip positions
    a = render(one)[..., 0].astype(np.int32)
    b = render(many)[..., 0].astype(np.int32)
    below = a[a.shape[0] // 2:a.shape[0] * 7 // 10]   # rows of the plane just below the sphere
    assert 0.1 < (below < 128).mean() < 0.8           # the sphere's shadow falls there
    # Rounding of the two ways may move a lookup across a caster's edge in a few pixels.
    differ = np.abs(a - b) > 1
    assert differ.mean() < 2e-3, differ.sum()
