"""Judging extreme scenes: render twice (identical bytes), compare with the float64 reference.

Every GL render here goes through the library API twice and must give the same
bytes both times (determinism). Comparisons use the reference's interior mask
(silhouettes and shadow edges left out, see renderer.reference.metrics) and
the bounds stated by each test, in 1/255 steps of the stored values.
"""
from __future__ import annotations

import copy

import numpy as np

import renderer
from renderer.reference import render_reference
from renderer.reference.metrics import compare, image_metrics
from renderer.scene import Scene

STEP = 1.0 / 255.0
SPHERE = {"shape": "sphere", "segments": 128, "rings": 64}


def render_twice(scene: dict) -> np.ndarray:
    """uint8 (h, w, c); asserts that a second render gives identical bytes."""
    s = Scene.model_validate(scene)
    a = renderer.render(s)
    b = renderer.render(Scene.model_validate(copy.deepcopy(scene)))
    assert a.dtype == np.uint8 and a.shape == (s.height, s.width, 4 if s.output.alpha else 3)
    assert a.tobytes() == b.tobytes(), "two renders of the same scene differ"
    return a


def reference(scene: dict):
    return render_reference(Scene.model_validate(scene))


def assert_matches_reference(scene: dict, rmse: float = 1.0, max_steps: float = 3.0,
                             masked_share: float = 0.3, exclude: np.ndarray | None = None,
                             min_coverage: float = 0.05):
    """GL against the reference on the interior (minus `exclude`, bool (h, w)).

    rmse and max_steps in 1/255 steps. Returns (gl pixels, ReferenceImage).
    """
    gl = render_twice(scene)
    ref = reference(scene)
    c = compare(gl, ref)
    assert c.masked_share <= masked_share, c
    assert (ref.ids >= 0).mean() >= min_coverage, "the scene shows too little to judge"
    if exclude is not None:
        from renderer.reference.metrics import interior_mask
        m = image_metrics(gl, ref.pixels, interior_mask(ref, gl) & ~exclude)
    else:
        m = c.interior
    assert m.rmse <= rmse * STEP + 1e-12, (m, c)
    assert m.max <= max_steps * STEP + 1e-9, (m, c)
    return gl, ref


def assert_equal_within(a: np.ndarray, b: np.ndarray, max_steps: int = 1, share: float = 0.0):
    """|a − b| ≤ max_steps everywhere except at most `share` of the pixels (which stay ≤ 8)."""
    d = np.abs(a.astype(np.int64) - b.astype(np.int64)).max(-1)
    assert (d > max_steps).mean() <= share, f"{(d > max_steps).mean():.4f} of the pixels differ by more than {max_steps}"
    assert d.max() <= max(max_steps, 8 if share > 0 else max_steps), d.max()


def normal_band(scene: dict, to_light, width: float = 0.03) -> np.ndarray:
    """Pixels whose exact unit normal N has |N·L| < width, L the unit vector towards a directional light.

    The equation jumps there when k = 0 (spec goes from 0 to 1 at N·L = 0), so a
    tessellated normal a hair off flips the pixel; such pixels are judged apart.
    """
    s = copy.deepcopy(scene)
    s["output"] = {**s.get("output", {}), "layer": "normal"}
    n = reference(s).color[..., :3] * 2.0 - 1.0
    L = np.asarray(to_light, dtype=np.float64)
    L = L / np.linalg.norm(L)
    return np.abs(n @ L) < width
