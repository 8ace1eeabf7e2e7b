"""The GPU path against the exact reference on the suite in gpu_reference_suite.py."""
from __future__ import annotations

import pytest

from gpu_reference_suite import SUITE
from renderer.reference import render_reference
from renderer.reference.metrics import compare
from renderer.scene import Scene


@pytest.mark.parametrize("entry", SUITE, ids=[e["name"] for e in SUITE])
def test_gpu_matches_reference(render, entry):
    assert len(SUITE) >= 12
    scene = Scene.model_validate(entry["scene"])
    ref = render_reference(scene)
    gl = render(entry["scene"])
    c = compare(gl, ref)
    print(f"{entry['name']}: interior rmse {c.interior.rmse * 255:.3f}/255, max {c.interior.max * 255:.0f}/255, "
          f"masked share {c.masked_share:.3f}; all-pixel rmse {c.all.rmse * 255:.3f}/255")
    assert c.interior.rmse <= entry.get("rmse", 2 / 255), c
    assert c.interior.max <= entry.get("max", 8 / 255) + 1e-9, c
    assert c.masked_share <= entry.get("masked_share", 0.25), c
    assert (ref.ids >= 0).mean() > 0.05          # the scene shows something
