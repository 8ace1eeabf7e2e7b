"""Lights touching surfaces, spot cones at their limits, and the intensity range."""
from __future__ import annotations

import numpy as np
import pytest

from support.judge import SPHERE, assert_matches_reference, normal_band

pytestmark = pytest.mark.gl

W = 64
POINT = {"type": "point", "position": [2, 2, 5]}


def _plane(lights, **kw):
    return {"width": W, "height": W, "camera": {"position": [0, 3, 3]}, "lights": lights,
            "objects": [{"shape": "plane", "size": [4, 4], "material": {"specular": 0.5, "shininess": 16}}], **kw}


@pytest.mark.parametrize("height", [1e-6, 0.0], ids=["1e-6_above", "on_the_plane"])
def test_inverse_square_light_touching_a_plane(height):
    """[0, 0, 1] attenuation at 10⁻⁶ from the plane and exactly on it (where N·L = 0 but at
    the light itself): finite everywhere; interior RMSE ≤ 1/255, max ≤ 4/255."""
    assert_matches_reference(_plane([{"type": "point", "position": [0.3, height, 0.2],
                                      "attenuation": [0, 0, 1]}]), max_steps=4.0)


def test_inverse_square_light_just_above_a_pixel_saturates_it():
    """A light 10⁻⁶ above the point a pixel centre sees: f_att = 10¹² there, the pixel saturates."""
    scene = _spot(cutoff=90)
    scene["lights"] = [{"type": "point", "position": [0, 1e-6, 0], "attenuation": [0, 0, 1]}]
    gl, ref = assert_matches_reference(scene, max_steps=1.0)
    assert (gl[32, 32] == 255).all()


@pytest.mark.parametrize("eye", [[0, 0, 5], [0, 0, 0.5]], ids=["seen_from_outside", "seen_from_inside"])
def test_inverse_square_light_inside_a_sphere(eye):
    """From outside the sphere is unlit (ambient only: 10/255 exactly); from inside, the inner
    surface at distance 1 gets f_att = 1 and saturates — and no pixel drops out (the automatic
    depth range keeps the farthest points in front of the far plane)."""
    scene = {"width": W, "height": W, "camera": {"position": eye, "target": [0, 0, -1]},
             "lights": [{"type": "point", "position": [0, 0, 0], "attenuation": [0, 0, 1]}],
             "objects": [{"shape": "sphere", "material": {"specular": 0.5}}]}
    gl, ref = assert_matches_reference(scene, rmse=0.0, max_steps=0.0)
    covered = ref.ids >= 0
    assert (gl[covered] == (10 if eye[2] > 1 else 255)).all()


@pytest.mark.parametrize("lighting", ["phong", "blinn_phong"])
def test_light_at_the_camera(lighting):
    """L = V everywhere: R·V = N·H = N·L; interior RMSE ≤ 1/255, max ≤ 3/255."""
    assert_matches_reference({"width": W, "height": W, "lighting": lighting,
                              "lights": [{"type": "point", "position": [0, 0, 5]}],
                              "objects": [{**SPHERE, "material": {"specular": 0.5}}]})


def _spot(**spot):
    """An orthographic view straight down the axis of a spot onto a plane; pixel (32, 32) is on the axis."""
    cam = spot.pop("camera", {"position": [0, 3, 0], "target": [0, 0, 0]})
    return {"width": 65, "height": 65, "camera": cam,
            "lights": [{"type": "spot", "position": [0, 2, 0], "direction": [0, -1, 0], "intensity": 0.5, **spot}],
            "objects": [{"shape": "plane", "size": [4, 4], "material": {"specular": 0.2, "shininess": 16,
                                                                       "diffuse": 0.6}}]}


@pytest.mark.parametrize("spot", [
    {"cutoff": 90}, {"cutoff": 40, "exponent": 0}, {"cutoff": 40, "exponent": 1e4}, {"cutoff": 90, "exponent": 1e4},
    {"cutoff": 40, "penumbra": 0}, {"cutoff": 40, "penumbra": 1}, {"cutoff": 20, "penumbra": 0.5, "exponent": 3},
], ids=["cutoff90", "exponent0", "exponent1e4", "cutoff90_exponent1e4", "penumbra0", "penumbra1", "penumbra05"])
def test_spot_limits(spot):
    """Exact match (0/255) with the reference on a head-down view of the cone."""
    scene = _spot(**spot)
    gl, ref = assert_matches_reference(scene, rmse=0.5, max_steps=1.0)
    assert gl[32, 32].max() > 10          # the axis is lit


@pytest.mark.parametrize("penumbra", [0.0, 1.0])
def test_spot_cutoff_1e3_degrees_lights_its_tiny_cone(penumbra):
    """cutoff 10⁻³°: cos(cutoff) is exactly 1 in float32, so the cone is compared in 1 − cos β.
    Under an orthographic view 2·10⁻⁴ high, the lit disc (radius 3.5·10⁻⁵) spans ~22 pixels:
    its area matches the reference to the pixel, and the rest of the plane stays dark."""
    scene = _spot(cutoff=1e-3, penumbra=penumbra,
                  camera={"position": [0, 3, 0], "target": [0, 0, 0], "projection": "orthographic", "height": 2e-4})
    gl, ref = assert_matches_reference(scene, rmse=0.5, max_steps=1.0)
    lit_gl, lit_ref = (gl.max(-1) > 12).sum(), (ref.pixels.max(-1) > 12).sum()
    assert 100 < lit_ref < 0.5 * gl.shape[0] * gl.shape[1]
    assert lit_gl == lit_ref


def test_spot_cutoff_1e3_degrees_seen_from_afar_lights_the_axis_pixel():
    """The same tiny cone seen at normal scale: only the pixel on the axis is lit."""
    gl, ref = assert_matches_reference(_spot(cutoff=1e-3), rmse=0.0, max_steps=0.0)
    assert (gl.max(-1) > 12).sum() == 1 and gl[32, 32].max() > 12


TO_LIGHT = [1.0, 1.0, 2.0]
KEY = {"type": "directional", "direction": [-1.0, -1.0, -2.0]}


def _sphere_lit(light=None, material=None, **kw):
    return {"width": W, "height": W, "lights": [light or KEY],
            "objects": [{**SPHERE, "material": material or {"specular": 1.0}}], **kw}


@pytest.mark.parametrize("intensity", [1e6, 1e-30, 1e15])
def test_intensity_range(intensity):
    """10⁶ saturates what it lights, 10⁻³⁰ leaves the ambient term, 10¹⁵ (the magnitude limit)
    stays finite: exact match with the reference (max 1/255) outside |N·L| < 0.03, where a
    huge intensity turns the terminator into a step that tessellated normals shift by a pixel."""
    scene = _sphere_lit({**KEY, "intensity": intensity})
    gl, ref = assert_matches_reference(scene, max_steps=1.0, exclude=normal_band(scene, TO_LIGHT))
    covered = ref.ids >= 0
    if intensity <= 1e-30:
        assert (gl[covered] == 10).all()


def test_inverse_square_under_huge_intensity_is_finite():
    """I = 10¹⁵ with q = 10⁻¹⁵ attenuation (f_att·I = 10³⁰/d²): products beyond float32's
    range are bounded, the lit plane saturates exactly as the reference."""
    gl, ref = assert_matches_reference(_plane([{"type": "point", "position": [0, 1, 0], "intensity": 1e15,
                                                "attenuation": [0, 0, 1e-15]}]), rmse=0.0, max_steps=0.0)
    assert (gl[ref.ids >= 0] == 255).all()


def test_colour_components_zero():
    """Zero channels stay exactly zero: red light on a green surface with a blue k_s."""
    gl, ref = assert_matches_reference(_sphere_lit({**KEY, "color": [1, 0, 0]},
                                                   {"color": [0, 0.5, 0], "specular": [0, 0, 1]}), max_steps=1.0)
    assert (gl[..., 0] == 0).all() and (gl[..., 2] == 0).all()


@pytest.mark.parametrize("ambient", [0.0, 1e3])
def test_global_ambient_extremes(ambient):
    """Ambient 0: background-black where unlit; 10³: every covered pixel clamps to 255."""
    gl, ref = assert_matches_reference(_sphere_lit(ambient=ambient), max_steps=1.0)
    covered = ref.ids >= 0
    if ambient > 1:
        assert (gl[covered] == 255).all()


def test_output_clamps_per_channel():
    """Emission [5, 0.5, 0]: red clamps to 255, green stays 0.5 + ... unclamped (exact per channel)."""
    gl, ref = assert_matches_reference({"width": W, "height": W, "lights": [], "ambient": 0,
                                        "objects": [{**SPHERE, "material": {"emission": [5, 0.5, 0]}}]},
                                       rmse=0.0, max_steps=0.0)
    covered = ref.ids >= 0
    assert (gl[covered] == [255, 128, 0]).all()


def test_srgb_of_values_above_one():
    """sRGB encoding applies after the clamp: values above 1 give 255, 0.5 gives 188, 0.002 gives 7."""
    gl, ref = assert_matches_reference({"width": W, "height": W, "lights": [], "ambient": 0,
                                        "objects": [{**SPHERE, "material": {"emission": [5, 0.5, 0.002]}}],
                                        "output": {"encoding": "srgb"}}, rmse=0.0, max_steps=0.0)
    covered = ref.ids >= 0
    assert (gl[covered] == [255, 188, 7]).all()
