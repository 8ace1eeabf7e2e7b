"""Scale, distance from the origin, explicit depth ranges and cameras at their limits."""
from __future__ import annotations

import numpy as np
import pytest

from support.judge import SPHERE, assert_equal_within, assert_matches_reference, render_twice

pytestmark = pytest.mark.gl

W = 64


def _scene(s=1.0, t=(0.0, 0.0, 0.0), **camera):
    """A sphere, a box and a floor under a point and a spot light, scaled by s and moved by t."""
    t = np.asarray(t, dtype=np.float64)

    def P(p):
        return list(np.asarray(p, dtype=np.float64) * s + t)
    return {"width": W, "height": W, "camera": {"position": P([0, 1, 5]), "target": P([0, 0, 0]), **camera},
            "lights": [{"type": "point", "position": P([2, 2, 5])},
                       {"type": "spot", "position": P([-1, 3, 1]), "direction": [1, -3, -1], "cutoff": 25,
                        "penumbra": 0.3}],
            "objects": [{**SPHERE, "radius": s, "transform": {"translate": P([0, 0, 0])},
                         "material": {"color": [0.6, 0.3, 0.2], "specular": 0.8, "shininess": 32}},
                        {"shape": "box", "size": [0.5, 0.5, 0.5], "transform": {"translate": P([1.2, 0.3, 0.9]), "scale": s}},
                        {"shape": "plane", "size": [6 * s, 6 * s], "transform": {"translate": P([0, -1, 0])}}]}


@pytest.mark.parametrize("s,t", [(1e-6, 0.0), (1e6, 0.0), (1.0, 1e6), (1e-6, 1e6), (1e3, 1e9)],
                         ids=["scale1e-6", "scale1e6", "at1e6", "scale1e-6_at1e6", "scale1e3_at1e9"])
def test_scaled_and_moved_scene_renders_as_at_unit_scale(s, t):
    """The same image as at unit scale at the origin: ≤ 1/255 everywhere (measured: identical
    or one step), and against the reference as at unit scale (interior RMSE ≤ 1/255, max ≤ 3/255)."""
    unit = render_twice(_scene())
    gl, _ = assert_matches_reference(_scene(s, (t, -t, 0.5 * t)))
    assert_equal_within(gl, unit, max_steps=1)


@pytest.mark.parametrize("near,far", [(1e-6, 1e6), (1e-6, None), (None, 1e6), (1e-6, 10.0)],
                         ids=["near1e-6_far1e6", "near1e-6", "far1e6", "near1e-6_far10"])
def test_explicit_depth_range(near, far):
    """Explicit near/far far outside the scene clip nothing and cost no depth precision: no
    z-fighting speckles between the sphere and the box (interior max ≤ 3/255)."""
    cam = {k: v for k, v in (("near", near), ("far", far)) if v is not None}
    assert_matches_reference(_scene(**cam))


def test_explicit_planes_inside_the_scene_clip_there():
    """near = 4.6 cuts the sphere's front cap open, as the reference clips (interior max ≤ 3/255)."""
    assert_matches_reference(_scene(near=4.6, far=7.0), masked_share=0.35)


@pytest.mark.parametrize("camera", [
    {"position": [0, 5, 0], "up": [0, 1, 0]}, {"position": [0, -5, 0], "up": [0, 1, 0]},
    {"position": [0, 0, 5], "up": [0, 0, -3]}], ids=["down_y", "up_y", "along_z"])
def test_up_parallel_to_the_view(camera):
    """A perpendicular up is chosen (+z, or +x along z), as the reference does (max ≤ 3/255)."""
    assert_matches_reference({"width": W, "height": W, "camera": camera,
                              "lights": [{"type": "point", "position": [2, 2, 5]}, {"type": "point", "position": [1, -3, 1]}],
                              "objects": [{**SPHERE, "material": {"specular": 0.5}}]})


def test_fov_1e3_degrees():
    """fov 10⁻³° framing a sphere of radius 10⁻⁴ at distance 5."""
    assert_matches_reference({"width": W, "height": W, "camera": {"position": [0, 0, 5], "fov": 1e-3},
                              "lights": [{"type": "point", "position": [2, 2, 5]}],
                              "objects": [{**SPHERE, "radius": 4e-5, "material": {"specular": 0.5}}]},
                             masked_share=0.35)


def test_fov_179_9_degrees():
    """fov 179.9°: a wall at distance 1 seen out to 89.95° off axis (x up to ±1146)."""
    assert_matches_reference({"width": 65, "height": 65, "camera": {"position": [0, 0, 1], "fov": 179.9},
                              "lights": [{"type": "point", "position": [0.5, 0.5, 2], "attenuation": [0, 0, 1]}],
                              "objects": [{"shape": "plane", "size": [4000, 4000], "transform": {"rotate": [90, 0, 0]},
                                           "material": {"specular": 0.5}}]})


@pytest.mark.parametrize("radius", [1.0, 1e-6])
def test_orthographic_height_1e6(radius):
    """A view 10⁻⁶ high: the middle of a unit sphere (nearly flat) and a whole sphere of radius 10⁻⁶."""
    assert_matches_reference({"width": W, "height": W, "camera": {"position": [0, 0, 5], "projection": "orthographic",
                                                                  "height": 2.5e-6 if radius < 1 else 1e-6},
                              "lights": [{"type": "point", "position": [2, 2, 5]}],
                              "objects": [{**SPHERE, "radius": radius, "material": {"specular": 0.5}}]})
