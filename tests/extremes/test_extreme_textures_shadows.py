"""Textures at the edges of their coordinates, bump strength limits, shadows in odd places."""
from __future__ import annotations

import numpy as np
import pytest

from support.texturing import head_on_plane, png_uri

from support.judge import SPHERE, assert_matches_reference, render_twice

pytestmark = pytest.mark.gl

W = 48
IMG = (np.arange(4 * 4 * 3).reshape(4, 4, 3) * 5).astype(np.uint8)


@pytest.mark.parametrize("filt", ["nearest", "linear", "mipmap"])
@pytest.mark.parametrize("wrap", ["repeat", "clamp", "mirror"])
def test_lookup_exactly_at_s_t_1(wrap, filt):
    """repeat 0, offset 1: s = t = 1 at every pixel. Per the spec: repeat reads texel 0, clamp
    and mirror the last one; max 1/255 against the reference."""
    scene = head_on_plane(W, W, texture={"image": png_uri(IMG), "wrap": wrap, "filter": filt,
                                         "repeat": [0, 0], "offset": [1, 1]})
    gl, ref = assert_matches_reference(scene, max_steps=1.0, masked_share=0.0)
    assert np.ptp(gl.reshape(-1, 3), axis=0).max() == 0          # one colour everywhere


def test_repeat_1e6_reads_only_texels():
    """repeat 10⁶ with `nearest`: 2·10⁴ periods per pixel alias (the reference point-samples
    too, and float32 cannot locate s ≈ 10⁶ to a texel), so the exact value is not judged:
    every pixel must be one of the texture's own colours."""
    scene = head_on_plane(W, W, texture={"image": png_uri(IMG), "repeat": [1e6, 1e6], "filter": "nearest"})
    gl = render_twice(scene)
    texels = {tuple(c) for c in IMG.reshape(-1, 3)}
    assert {tuple(c) for c in gl.reshape(-1, 3)} <= texels


@pytest.mark.parametrize("filt", ["nearest", "linear", "mipmap"])
def test_one_texel_texture(filt):
    img = np.array([[[200, 100, 50]]], dtype=np.uint8)
    gl, _ = assert_matches_reference(head_on_plane(W, W, texture={"image": png_uri(img), "filter": filt}),
                                     rmse=0.0, max_steps=0.0, masked_share=0.0)
    assert (gl == [200, 100, 50]).all()


@pytest.mark.parametrize("strength", [0.0, 1e3])
def test_bump_strength_limits(strength):
    """strength 0 leaves the normal (the same bytes as no bump); 10³ tilts normals almost into
    the surface, still finite and as the reference (interior RMSE ≤ 1/255, max ≤ 6/255)."""
    obj = {**SPHERE, "material": {"specular": 0.5},
           "bump": {"height": {"procedural": {"kind": "noise", "scale": 8}}, "strength": strength}}
    scene = {"width": W, "height": W, "lights": [{"type": "point", "position": [2, 2, 5]}], "objects": [obj]}
    gl, _ = assert_matches_reference(scene, max_steps=6.0)
    if strength == 0:
        plain = {**scene, "objects": [{k: v for k, v in obj.items() if k != "bump"}]}
        assert gl.tobytes() == render_twice(plain).tobytes()


def _shadowed(light, technique="map"):
    return {"width": 64, "height": 64, "camera": {"position": [0, 4, 5]},
            "shadows": {"technique": technique, "map_size": 512}, "lights": [{**light, "cast_shadows": True}],
            "objects": [{**SPHERE, "radius": 0.6, "transform": {"translate": [0, 0.6, 0]}},
                        {"shape": "plane", "size": [6, 6]}]}


@pytest.mark.parametrize("technique", ["map", "planar"])
@pytest.mark.parametrize("light", [{"type": "point", "position": [0, 0.6, 0]},
                                   {"type": "spot", "position": [0, 0.6, 0], "direction": [0, -1, 0], "cutoff": 60}],
                         ids=["point", "spot"])
def test_shadow_casting_light_inside_an_object(light, technique):
    """A light inside the sphere: the floor is entirely in the sphere's shadow (ambient only),
    the sphere's inside is never seen; exact match (max 1/255)."""
    gl, ref = assert_matches_reference(_shadowed(light, technique), max_steps=1.0)


@pytest.mark.parametrize("height", [0.0, 1e-6])
def test_planar_light_at_the_plane(height):
    """A light on (or 10⁻⁶ above) the receiver plane: at or below casts no planar shadow;
    just above, the shadows stretch to the horizon; max 1/255 against the reference."""
    assert_matches_reference(_shadowed({"type": "point", "position": [2, height, 0]}, "planar"), max_steps=1.0)


@pytest.mark.parametrize("technique", ["map", "planar"])
def test_shadows_far_from_the_origin(technique):
    """The shadowed scene moved to (2·10⁶, 0, 10⁶): the same bytes as at the origin."""
    def moved(t):
        s = _shadowed({"type": "point", "position": [2 + t[0], 3, 1 + t[2]]}, technique)
        s["camera"] = {"position": [t[0], 4, 5 + t[2]], "target": [t[0], 0, t[2]]}
        for o in s["objects"]:
            o["transform"] = {"translate": [t[0] + (o.get("transform", {}).get("translate", [0, 0, 0])[0]),
                                            o.get("transform", {}).get("translate", [0, 0, 0])[1], t[2]]}
        return s
    far, _ = assert_matches_reference(moved((2e6, 0, 1e6)), max_steps=1.0)
    assert far.tobytes() == render_twice(moved((0, 0, 0))).tobytes()


@pytest.mark.parametrize("scale", [1e-6, 1e6])
def test_shadow_bias_scales_with_the_scene(scale):
    """Automatic bias at 10⁻⁶ and 10⁶ scale: no acne, no detachment (interior max 1/255)."""
    s = _shadowed({"type": "point", "position": [2 * scale, 3 * scale, 1 * scale]})
    s["camera"] = {"position": [0, 4 * scale, 5 * scale]}
    s["objects"][0].update(radius=0.6 * scale, transform={"translate": [0, 0.6 * scale, 0]})
    s["objects"][1]["size"] = [6 * scale, 6 * scale]
    # A speck under the floor keeps the floor in the depth pass, so its own bias is tested too.
    s["objects"].append({**SPHERE, "radius": 0.01 * scale, "transform": {"translate": [0, -scale, 0]}})
    assert_matches_reference(s, max_steps=1.0)
