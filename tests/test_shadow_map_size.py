"""The automatic shadow-map size (`shadows.map_size` absent) and the exact one (given)."""
from __future__ import annotations

import pytest

from renderer.shadows import buffers
from renderer.limits import get_limits
from renderer.pipeline import Renderer
from renderer.scene import Scene
from renderer.scene.shadows import auto_map_size

pytestmark = pytest.mark.gl

SPOT = {"type": "spot", "position": [1.0, 5.0, 0.5], "direction": [-1.0, -5.0, -0.5], "cutoff": 45,
        "cast_shadows": True}
POINT = {"type": "point", "position": [0.8, 4.0, 0.6], "cast_shadows": True}


def scene(width, height, light=SPOT, **shadows):
    return {"width": width, "height": height, "camera": {"position": [0, 4, 5]}, "lights": [light],
            "shadows": shadows,
            "objects": [{"shape": "plane", "size": [6, 6]},
                        {"shape": "sphere", "radius": 0.7, "transform": {"translate": [0, 1, 0]}}]}


def buffer_sizes(r: Renderer, data: dict) -> set[tuple[int, int]]:
    """Texture sizes of the depth buffers one render of `data` drew into, at full size.

    The caller turns off the casters' window (`shadows.buffers._caster_window`), which
    otherwise keeps only the part of this grid that the casters reach
    (tests/test_shadow_casters.py).
    """
    cache = r.shadow_targets.depth_targets.cache
    cache.clear()
    frame = r.render(Scene.model_validate(data))
    assert "shadow" in frame.timings
    return {(w, h) for (kind, w, h, _slot) in cache.keys() if kind == "depth"}


@pytest.mark.parametrize("width, height, want", [(512, 512, 1024), (1024, 16, 2048), (100, 60, 512),
                                                 (3000, 200, 4096), (513, 512, 2048)])
def test_absent_map_size_follows_the_output(width, height, want):
    assert auto_map_size(width, height, 1, get_limits().max_shadow_texels) == want
    assert Scene.model_validate(scene(width, height)).shadow_map_size() == want


@pytest.mark.parametrize("width, want", [(256, 1024), (512, 2048), (100, 512), (2000, 4096)])
def test_pcf_gets_twice_the_density(width, want):
    assert Scene.model_validate(scene(width, 64, filter="pcf")).shadow_map_size() == want


def test_rendered_buffers_have_the_automatic_and_the_given_size(monkeypatch):
    monkeypatch.setattr(buffers, "_caster_window", lambda extent, size, xy: (extent, size))
    r = Renderer()
    try:
        assert buffer_sizes(r, scene(512, 64)) == {(1024, 1024)}
        assert buffer_sizes(r, scene(64, 64)) == {(512, 512)}
        # A given size is used exactly, also where it is not a power of two or below the automatic one.
        assert buffer_sizes(r, scene(512, 64, map_size=300)) == {(300, 300)}
        assert buffer_sizes(r, scene(64, 64, map_size=2048)) == {(2048, 2048)}
        # A point light: six faces of the automatic size in a 3 × 2 atlas.
        assert buffer_sizes(r, scene(200, 100, light=POINT)) == {(3 * 512, 2 * 512)}
    finally:
        r.release()


def test_automatic_size_halves_to_stay_within_the_texel_limit():
    # Sixteen point lights: 96 faces; 96 · 4096² is over a limit of 2²⁹ texels, 96 · 2048² is not.
    assert auto_map_size(4096, 4096, 96, 1 << 29) == 2048
    assert auto_map_size(4096, 4096, 1, 1 << 29) == 4096
    assert auto_map_size(512, 512, 1, 100) == 64          # never below 64
    lights = [dict(POINT, position=[i, 3, 0]) for i in range(16)]
    s = Scene.model_validate({"width": 4096, "height": 4096, "lights": lights, "objects": [{"shape": "sphere"}]})
    assert s.shadow_map_size() == 2048
    # The same lights with an explicit size over the limit are still rejected (not shrunk).
    with pytest.raises(ValueError, match="shadow buffers"):
        Scene.model_validate({"width": 64, "height": 64, "lights": lights, "shadows": {"map_size": 4096},
                              "objects": [{"shape": "sphere"}]})


def test_schema_marks_map_size_optional():
    field = Scene.model_json_schema()["$defs"]["Shadows"]["properties"]["map_size"]
    assert field.get("default") is None and "automatic" in field["description"].lower()
    assert Scene.model_validate({"shadows": {"map_size": 777}}).shadows.map_size == 777
    with pytest.raises(ValueError):
        Scene.model_validate({"shadows": {"map_size": 32}})
