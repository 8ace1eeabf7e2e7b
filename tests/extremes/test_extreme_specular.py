"""Specular exponents from 0 to 10⁶ with both models, and grazing light and view."""
from __future__ import annotations

import numpy as np
import pytest

from support.judge import SPHERE, assert_matches_reference, normal_band, reference, render_twice

pytestmark = pytest.mark.gl

W = 64
TO_LIGHT = [1.0, 1.0, 2.0]          # a directional light from the upper right, in front


def _shiny(shininess, lighting, to_light=TO_LIGHT):
    return {"width": W, "height": W, "lighting": lighting,
            "lights": [{"type": "directional", "direction": [-c for c in to_light]}],
            "objects": [{**SPHERE, "material": {"color": [0.6, 0.3, 0.2], "specular": 0.8,
                                                "shininess": shininess}}]}


@pytest.mark.parametrize("lighting", ["phong", "blinn_phong"])
@pytest.mark.parametrize("shininess", [0, 1e-6, 1, 128, 1e4, 1e6])
def test_specular_exponent(lighting, shininess):
    """Interior RMSE ≤ 1/255, max ≤ 3/255 against the reference. Pixels with |N·L| < 0.03 are
    judged apart: with k ≈ 0 the term jumps from 0 to k_s at the terminator, so there only
    the value set {without, with the highlight} is checked."""
    scene = _shiny(shininess, lighting)
    band = normal_band(scene, TO_LIGHT)
    gl, ref = assert_matches_reference(scene, exclude=band)
    if shininess >= 1e4:
        # A highlight narrower than a pixel neither floods the sphere nor turns into NaN (black).
        covered = ref.ids >= 0
        assert (gl[covered].max(-1) > 0).all()
        assert (gl[covered].astype(int) - ref.pixels[covered]).max() <= 3


def test_shininess_zero_is_one_everywhere_lit():
    """k = 0: x⁰ = 1 wherever N·L > 0 — the lit part of a white sphere saturates
    (k_d·N·L + k_s·1 ≥ 1 with k_s = 1), exactly as the reference."""
    side = [1.0, 0.5, 0.0]
    scene = _shiny(0, "phong", side)
    scene["objects"][0]["material"] = {"color": 1.0, "diffuse": 0.0, "ambient": 0.0, "specular": 1.0, "shininess": 0}
    gl = render_twice(scene)
    ref = reference(scene)
    band = normal_band(scene, side)
    lit = (ref.pixels[..., 0] == 255) & ~band
    dark = (ref.ids >= 0) & (ref.pixels[..., 0] == 0) & ~band
    assert lit.mean() > 0.05 and dark.mean() > 0.05
    assert (gl[lit] == 255).all() and (gl[dark] == 0).all()


def _plane_lit_by(direction, **kw):
    return {"width": W, "height": W, "camera": {"position": [0, 3, 3]},
            "lights": [{"type": "directional", "direction": direction}],
            "objects": [{"shape": "plane", "size": [4, 4], "material": {"specular": 1.0, "shininess": 0}}], **kw}


@pytest.mark.parametrize("direction", [[1, 0, 0], [1, 1e-7, 0]], ids=["tangent", "1e-7_below"])
def test_grazing_light_gives_no_direct_term(direction):
    """N·L = 0 and N·L < 0: the specular cut leaves ambient only, even with k = 0 (exact:
    ambient 0.2·0.2 → 10/255 on every covered pixel)."""
    gl, ref = assert_matches_reference(_plane_lit_by(direction), rmse=0.0, max_steps=0.0)
    covered = ref.ids >= 0
    assert (gl[covered] == 10).all()


def test_light_1e7_above_tangent_lights_the_plane():
    """N·L = 10⁻⁷ > 0: diffuse ~0, but x⁰ = 1 turns the specular term on (k_s = 1 saturates)."""
    gl, ref = assert_matches_reference(_plane_lit_by([1, -1e-7, 0]), rmse=0.0, max_steps=0.0)
    assert (gl[ref.ids >= 0] == 255).all()


def test_view_edge_on_to_a_plane():
    """The eye in the plane's own plane: the plane covers no pixel (or a line of them), never NaN."""
    scene = {"width": W, "height": W + 1, "camera": {"position": [0, 0, 5]},
             "objects": [{"shape": "plane", "size": [4, 4]}, {**SPHERE, "radius": 0.5,
                                                               "transform": {"translate": [0, 1, 0]}}]}
    gl, ref = assert_matches_reference(scene, min_coverage=0.01)
    # The row through the plane shows either background or the plane's lit/unlit value.
    row = gl[W // 2]
    assert np.isin(row[..., 0], np.unique(np.concatenate([ref.pixels[..., 0].ravel(), [0, 10]]))).all()
