"""What the depth pass leaves out: a ground plane nothing lies beneath, and the texels no caster reaches.

Both must change no pixel: each image is compared byte for byte with the
same frame rendered with the plane forced into the buffer or the buffer at
its full size.
"""
from __future__ import annotations

import numpy as np
import pytest

from renderer.shadows import buffers, participants
from renderer.pipeline import Renderer
from renderer.scene import Scene

pytestmark = pytest.mark.gl

SPOT = {"type": "spot", "position": [3, 6, 3], "direction": [-3, -6, -3], "cutoff": 40, "penumbra": 0.25,
        "cast_shadows": True}
DIRECTIONAL = {"type": "directional", "direction": [-1.0, -2.0, -0.5], "cast_shadows": True}
POINT = {"type": "point", "position": [2.0, 4.0, 1.0], "cast_shadows": True}


def ground_scene(light, *extra, map_size=1024, **shadow_options):
    return Scene.model_validate({
        "width": 160, "height": 120, "ambient": 0.15,
        "camera": {"position": [0, 2, 6], "target": [0, 0.5, 0]},
        "lights": [light], "shadows": {"technique": "map", "map_size": map_size, **shadow_options},
        "objects": [{"shape": "sphere", "transform": {"translate": [0, 1, 0]},
                     "material": {"specular": 0.5, "shininess": 32}},
                    {"shape": "plane", "size": [10, 10]}, *extra]})


def boxes(scene: Scene) -> list:
    """(object, world (8, 3) corners of generous bounds) per object, as the passes pass them."""
    out = []
    for obj in scene.objects:
        m = obj.transform.to_matrix()
        local = np.array([[x, y, z] for x in (-5, 5) for y in (-1, 1) for z in (-5, 5)], dtype=float)
        if obj.shape == "plane":
            local[:, 1] = 0.0
        out.append((obj, local @ m[:3, :3].T + m[:3, 3]))
    return out


@pytest.fixture(scope="module")
def renderer():
    r = Renderer()
    yield r
    r.release()


# ---------------------------------------------------------------------------- which casters
def test_a_ground_under_everything_is_left_out_for_every_light_type():
    for light in (SPOT, DIRECTIONAL, POINT):
        scene = ground_scene(light)
        items = [(o, b) for o, b in boxes(scene)]
        items[0] = (scene.objects[0], np.array([[x, y, z] for x in (-1, 1) for y in (0, 2) for z in (-1, 1)],
                                               dtype=float))
        assert participants.occluding_casters(scene.lights[0], items, items) == [0]


def test_the_ground_stays_when_something_could_be_beneath_it_or_the_light_is():
    sunk = {"shape": "box", "transform": {"translate": [0, -0.2, 0]}}   # half below the ground
    scene = ground_scene(SPOT, sunk)
    items = [(scene.objects[0], np.array([[x, y, z] for x in (-1, 1) for y in (0, 2) for z in (-1, 1)],
                                         dtype=float)),
             boxes(scene)[1],
             (scene.objects[2], np.array([[x, y, z] for x in (-.5, .5) for y in (-.7, .3) for z in (-.5, .5)],
                                         dtype=float))]
    assert participants.occluding_casters(scene.lights[0], items, items) == [0, 1, 2]
    # A light under the ground with the sphere above it: the ground hides the sphere.
    under = ground_scene({**SPOT, "position": [3, -6, 3], "direction": [-3, 6, -3]})
    items = [(under.objects[0], items[0][1]), boxes(under)[1]]
    assert participants.occluding_casters(under.lights[0], items, items) == [0, 1]


def test_a_ground_that_casts_alone_is_kept():
    scene = ground_scene(SPOT)
    only = [boxes(scene)[1]]
    assert participants.occluding_casters(scene.lights[0], only, only) == [0]


def test_a_light_in_the_ground_plane_meets_it_edge_on():
    light = {"type": "directional", "direction": [1.0, 0.0, 0.0], "cast_shadows": True}
    scene = ground_scene(light)
    sunk = np.array([[x, y, z] for x in (-1, 1) for y in (-2, -1) for z in (-1, 1)], dtype=float)
    items = [(scene.objects[0], sunk), boxes(scene)[1]]
    assert participants.occluding_casters(scene.lights[0], items, items) == [0]


def test_a_tilted_wall_is_judged_by_its_own_plane():
    wall = {"shape": "plane", "size": [4, 4], "transform": {"rotate": [0, 0, 90], "translate": [-2, 2, 0]}}
    scene = Scene.model_validate({"lights": [POINT], "shadows": {"technique": "map"},
                                  "objects": [{"shape": "sphere"}, wall]})
    behind = np.array([[x, y, z] for x in (-4, -3) for y in (0, 1) for z in (-1, 1)], dtype=float)
    front = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    wall_box = boxes(scene)[1]
    assert participants.occluding_casters(scene.lights[0], [(scene.objects[0], front), wall_box],
                                     [(scene.objects[0], front), wall_box]) == [0]
    assert participants.occluding_casters(scene.lights[0], [(scene.objects[0], behind), wall_box],
                                     [(scene.objects[0], behind), wall_box]) == [0, 1]


# ---------------------------------------------------------------------------- same pixels
def keep_every_caster(monkeypatch):
    monkeypatch.setattr(participants, "occluding_casters", lambda l, casters, receivers: list(range(len(casters))))


@pytest.mark.parametrize("light", [SPOT, DIRECTIONAL, POINT], ids=["spot", "directional", "point"])
@pytest.mark.parametrize("options", [{"bias": 0.05}, {"bias": 0.15, "filter": "pcf", "pcf_radius": 2.0}],
                         ids=["hard", "pcf"])
def test_leaving_the_ground_out_changes_no_pixel(renderer, monkeypatch, light, options):
    # Under an explicit bias the lookup is the same either way: only the buffer differs.
    scene = ground_scene(light, **options)
    lean = renderer.render(scene).pixels.copy()
    keep_every_caster(monkeypatch)
    full = renderer.render(scene).pixels.copy()
    assert (lean[..., 0] < 100).sum() > 200          # the sphere's shadow is there
    assert np.array_equal(lean, full)


@pytest.mark.parametrize("light", [SPOT, DIRECTIONAL, POINT], ids=["spot", "directional", "point"])
@pytest.mark.parametrize("options", [{}, {"filter": "pcf", "pcf_radius": 2.0}], ids=["hard", "pcf"])
def test_a_ground_out_of_every_buffer_is_looked_up_without_offset(renderer, monkeypatch, light, options):
    # Under the automatic bias a surface no buffer holds cannot shadow itself, so its lookup
    # is the exact surface point: no normal offset compiled in, and the sphere's shadow on
    # the ground at least as close to the exact one as with the offset.
    from renderer.features import derive_features
    from renderer.reference import render_reference
    scene = ground_scene(light, **options)
    assert [f.shadow_offset for f in derive_features(scene)] == ["normal", None]
    exact = render_reference(scene).pixels.astype(int)
    lean = renderer.render(scene).pixels.astype(int)
    keep_every_caster(monkeypatch)
    assert [f.shadow_offset for f in derive_features(scene)] == ["normal", "normal"]
    full = renderer.render(scene).pixels.astype(int)
    assert (lean[..., 0] < 100).sum() > 200
    assert np.abs(lean - exact).mean() <= np.abs(full - exact).mean()


def test_an_explicit_bias_too_small_for_the_ground_only_loses_its_acne(renderer, monkeypatch):
    # 0.01 scene units is less than the point light's texels at the plane's far edge: in the
    # buffer the ground shadows itself in speckles; out of it, those pixels are lit, as exact.
    scene = ground_scene(POINT, bias=0.01)
    lean = renderer.render(scene).pixels.astype(int)
    keep_every_caster(monkeypatch)
    full = renderer.render(scene).pixels.astype(int)
    assert (lean != full).any() and (lean >= full).all()


@pytest.mark.parametrize("options", [{}, {"filter": "pcf", "pcf_radius": 3.0}], ids=["hard", "pcf"])
@pytest.mark.parametrize("map_size", [512, 2048])
def test_a_spot_buffer_is_only_as_large_as_its_casters_and_draws_the_same(renderer, monkeypatch,
                                                                          options, map_size):
    scene = ground_scene(SPOT, map_size=map_size, **options)
    sides = []
    window = buffers._caster_window

    def spy(extent, size, corners):
        got = window(extent, size, corners)
        sides.append((got[1], size))
        return got
    monkeypatch.setattr(buffers, "_caster_window", spy)
    lean = renderer.render(scene).pixels.copy()
    (side, size), = sides
    assert size == map_size and side % buffers.WINDOW_STEP == 0 and side <= 0.5 * map_size
    monkeypatch.setattr(buffers, "_caster_window", lambda extent, size, corners: (extent, size))
    full = renderer.render(scene).pixels.copy()
    assert np.array_equal(lean, full)


def test_a_directional_buffer_is_a_window_of_the_same_grid(renderer, monkeypatch):
    scene = ground_scene(DIRECTIONAL, map_size=2048)
    sides = []
    window = buffers._caster_window
    monkeypatch.setattr(buffers, "_caster_window",
                        lambda *a: sides.append(window(*a)[1]) or window(*a))
    lean = renderer.render(scene).pixels.copy()
    assert sides and sides[0] <= 1024
    monkeypatch.setattr(buffers, "_caster_window", lambda extent, size, xy: (extent, size))
    assert np.array_equal(lean, renderer.render(scene).pixels)


def test_a_caster_reaching_behind_the_spot_gets_the_full_buffer():
    light = {"type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0], "cutoff": 30, "cast_shadows": True}
    scene = Scene.model_validate({"lights": [light], "shadows": {"technique": "map", "map_size": 512},
                                  "objects": [{"shape": "box", "size": [1, 8, 1]}, {"shape": "plane"}]})
    box = np.array([[x, y, z] for x in (-.5, .5) for y in (-4, 4) for z in (-.5, .5)], dtype=float)
    setup = buffers.fit_spot(scene.lights[0], np.zeros(3), [box], [box], 512)
    assert setup.size == (512, 512)


def test_the_grounds_program_has_no_offset_code(renderer):
    # The buffer's depth axis is read by the normal offset alone: the compiler keeps it only there.
    from renderer.features import derive_features
    sphere, ground = derive_features(ground_scene(SPOT))
    assert renderer.program_for(sphere)[1].get("u_shadow_axis", None) is not None
    assert renderer.program_for(ground)[1].get("u_shadow_axis", None) is None
    assert renderer.program_for(ground)[1].get("u_shadow_matrix", None) is not None
    assert "shadow_offset_normal" in sphere.labels() and "shadow_offset_normal" not in ground.labels()
