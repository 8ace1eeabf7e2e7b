"""The GPU path against the exact reference on the suite in gpu_reference_suite.py."""
from __future__ import annotations

import pytest

from support.gpu_reference_suite import SUITE
from renderer.reference import render_reference
from renderer.reference.metrics import compare
from renderer.scene import Scene

pytestmark = pytest.mark.gl


def test_the_suite_covers_textures_bump_and_shadows():
    assert len(SUITE) >= 12
    scenes = [Scene.model_validate(e["scene"]) for e in SUITE]
    objs = [o for s in scenes for o in s.objects]
    kinds = {o.texture.procedural.kind for o in objs if o.texture is not None and o.texture.procedural is not None}
    assert kinds == {"checker", "stripes", "fake_sphere", "noise"}
    images = {(o.texture.filter, o.texture.wrap) for o in objs if o.texture is not None and o.texture.image is not None}
    assert {(f, w) for f in ("nearest", "linear") for w in ("repeat", "clamp", "mirror")} <= images
    assert {o.texture.mode for o in objs if o.texture is not None} == {"modulate", "replace"}
    assert {s.shading_of(o) for s in scenes for o in s.objects if o.bump is not None} == {"flat", "gouraud", "phong"}
    shadowed = {(s.shadows.technique, s.shadows.filter, type(l).__name__) for s in scenes for l in s.lights
                if l.cast_shadows}
    for f in ("hard", "pcf"):
        assert {("map", f, k) for k in ("SpotLight", "DirectionalLight", "PointLight")} <= shadowed
    assert any(t == "planar" for t, _, _ in shadowed)
    assert any(sum(l.cast_shadows for l in s.lights) >= 3 for s in scenes)


@pytest.mark.parametrize("entry", SUITE, ids=[e["name"] for e in SUITE])
def test_gpu_matches_reference(render, entry):
    scene = Scene.model_validate(entry["scene"])
    ref = render_reference(scene)
    gl = render(entry["scene"])
    shadow_layer = None
    if ref.casting_lights:
        shadow_layer = render({**entry["scene"], "output": {**entry["scene"].get("output", {}), "layer": "shadow"}})
    c = compare(gl, ref, shadow_layer)
    wrong = "" if c.shadow_state_wrong is None else f", shadow state wrong {c.shadow_state_wrong:.4f}"
    print(f"{entry['name']}: interior rmse {c.interior.rmse * 255:.3f}/255, max {c.interior.max * 255:.0f}/255, "
          f"masked share {c.masked_share:.3f}; all-pixel rmse {c.all.rmse * 255:.3f}/255{wrong}")
    assert c.interior.rmse <= entry.get("rmse", 2 / 255), c
    assert c.interior.max <= entry.get("max", 8 / 255) + 1e-9, c
    assert c.masked_share <= entry.get("masked_share", 0.25), c
    assert (ref.ids >= 0).mean() > 0.05          # the scene shows something
    if ref.casting_lights:
        assert c.shadow_state_wrong <= entry.get("shadow_state_wrong", 0.01), c
        assert (ref.visibility[..., ref.casting_lights] < 0.5).any(), "no shadow in view"
