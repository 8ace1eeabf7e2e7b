"""Random valid scenes with extreme magnitudes: always a 200 with a finite image, or a 422."""
from __future__ import annotations

import io
import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from PIL import Image

pytestmark = pytest.mark.gl

MAGS = st.sampled_from([0.0, 1e-30, 1e-12, 1e-6, 1e-3, 0.5, 1.0, 3.0, 1e3, 1e6, 1e12, 1e15])
SIGNED = st.builds(lambda m, s: m * s, MAGS, st.sampled_from([-1.0, 1.0]))
VEC = st.lists(SIGNED, min_size=3, max_size=3)
COLOR = st.one_of(MAGS, st.lists(MAGS, min_size=3, max_size=3))
ANGLE = st.sampled_from([1e-3, 0.1, 1.0, 30.0, 89.9, 90.0])

LIGHT = st.one_of(
    st.fixed_dictionaries({"type": st.just("directional"), "direction": VEC, "intensity": MAGS, "color": COLOR}),
    st.fixed_dictionaries({"type": st.just("point"), "position": VEC, "intensity": MAGS,
                           "attenuation": st.lists(MAGS, min_size=3, max_size=3)}),
    st.fixed_dictionaries({"type": st.just("spot"), "position": VEC, "direction": VEC, "cutoff": ANGLE,
                           "exponent": MAGS, "penumbra": st.sampled_from([0.0, 0.5, 1.0]), "intensity": MAGS}),
)
MATERIAL = st.fixed_dictionaries({"color": COLOR, "specular": MAGS, "shininess": MAGS, "emission": COLOR})
OBJECT = st.fixed_dictionaries({
    "shape": st.sampled_from(["sphere", "box", "plane", "cylinder", "cone", "torus"]),
    "material": MATERIAL,
    "transform": st.fixed_dictionaries({"translate": VEC, "scale": st.one_of(MAGS, st.lists(SIGNED, min_size=3, max_size=3)),
                                        "rotate": VEC}),
})
CAMERA = st.fixed_dictionaries({
    "projection": st.sampled_from(["perspective", "orthographic"]), "position": VEC, "target": VEC,
    "up": VEC, "fov": st.sampled_from([1e-3, 1.0, 45.0, 179.9]), "height": MAGS,
})
SCENE = st.fixed_dictionaries({
    "width": st.sampled_from([1, 7, 16]), "height": st.sampled_from([1, 9, 16]),
    "ambient": COLOR, "lighting": st.sampled_from(["phong", "blinn_phong"]),
    "shading": st.sampled_from(["flat", "gouraud", "phong"]),
    "camera": CAMERA, "lights": st.lists(LIGHT, max_size=3), "objects": st.lists(OBJECT, max_size=3),
    "output": st.fixed_dictionaries({"encoding": st.sampled_from(["linear", "srgb"])}),
})


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(SCENE)
def test_random_extreme_scene_is_a_200_or_a_422(client, scene):
    r = client.post("/render", content=json.dumps(scene), headers={"Content-Type": "application/json"})
    assert r.status_code in (200, 422), (r.status_code, r.text[:500])
    if r.status_code == 422:
        assert all(d["loc"] and d["msg"] for d in r.json()["detail"])
        return
    img = np.asarray(Image.open(io.BytesIO(r.content)))
    assert img.shape[:2] == (scene["height"], scene["width"])
    again = client.post("/render", content=json.dumps(scene), headers={"Content-Type": "application/json"})
    assert again.status_code == 200 and again.content == r.content
