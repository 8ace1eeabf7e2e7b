"""Back faces of closed surfaces are culled, in the main pass and the depth pass, and no pixel changes.

Each image is compared byte for byte with the same frame drawn with culling
turned off (`culling.cull_back_faces` / `culling.outside_box` patched).
"""
from __future__ import annotations

import numpy as np
import pytest

from renderer import culling
from renderer.geometry import build_surface
from renderer.geometry.closure import bounds_a_solid
from renderer.pipeline import Renderer
from renderer.scene import Scene

pytestmark = pytest.mark.gl

TETRA = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
TETRA_FACES = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])


@pytest.fixture(scope="module")
def renderer():
    r = Renderer()
    yield r
    r.release()


# ---------------------------------------------------------------------------- which surfaces are closed
@pytest.mark.parametrize("obj, closed", [
    ({"shape": "sphere"}, True), ({"shape": "box"}, True), ({"shape": "cylinder"}, True),
    ({"shape": "cone"}, True), ({"shape": "torus"}, True), ({"shape": "sphere", "segments": 3, "rings": 2}, True),
    ({"shape": "plane"}, False),
    ({"shape": "mesh", "vertices": TETRA.tolist(), "faces": TETRA_FACES.tolist()}, True),
    ({"shape": "mesh", "vertices": TETRA.tolist(), "faces": TETRA_FACES[:, ::-1].tolist()}, False),
    ({"shape": "mesh", "vertices": TETRA.tolist(), "faces": TETRA_FACES[:3].tolist()}, False),
])
def test_closed_surfaces(obj, closed):
    scene = Scene.model_validate({"objects": [obj]})
    assert build_surface(scene.objects[0]).closed is closed


def test_a_closed_mesh_with_split_vertices_is_still_closed():
    # One private vertex per face corner (as files with per-face normals arrive).
    positions = TETRA[TETRA_FACES].reshape(-1, 3)
    faces = np.arange(12).reshape(4, 3)
    assert bounds_a_solid(positions, faces)
    # A face used twice, or a repeated corner, is not a solid's surface.
    assert not bounds_a_solid(TETRA, np.vstack([TETRA_FACES, TETRA_FACES[:1]]))
    assert not bounds_a_solid(TETRA, np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 2]]))


def test_mirror_symmetric_vertices_weld_by_position():
    # An octahedron split per face: its corners differ only in signs, which a weak hash of
    # their bits would confuse (±x with ∓y); the weld must still find each corner's copies.
    corners = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)
    faces = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    assert bounds_a_solid(corners, faces)
    split = corners[faces].reshape(-1, 3)
    assert bounds_a_solid(split, np.arange(24).reshape(8, 3))
    # −0.0 and 0.0 are one position.
    assert bounds_a_solid(np.where(split == 0, -0.0, split) * np.array([1, 1, 1]), np.arange(24).reshape(8, 3))
    s = build_surface(Scene.model_validate({"objects": [{"shape": "sphere", "segments": 48, "rings": 24}]}).objects[0])
    assert bounds_a_solid(s.positions[s.faces].reshape(-1, 3), np.arange(3 * len(s.faces)).reshape(-1, 3))


def test_the_primitives_face_out_of_their_solids():
    # Every triangle's winding agrees with the outward vertex normals: culling keeps what is seen.
    for obj in ({"shape": "sphere"}, {"shape": "box"}, {"shape": "cylinder"}, {"shape": "cone"},
                {"shape": "torus"}):
        s = build_surface(Scene.model_validate({"objects": [obj]}).objects[0])
        p = s.positions[s.faces]
        n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        assert (np.einsum("ij,ij->i", n, s.normals[s.faces].mean(1)) > 0).all(), obj


# ---------------------------------------------------------------------------- same pixels
SHAPES = [{"shape": "sphere", "segments": 24, "rings": 12}, {"shape": "box", "size": [1.2, 0.8, 1]},
          {"shape": "cylinder", "segments": 20}, {"shape": "cone", "segments": 20},
          {"shape": "torus", "segments": 24, "rings": 12},
          {"shape": "mesh", "vertices": TETRA.tolist(), "faces": TETRA_FACES.tolist()}]


def scene(obj, shading="phong", **extra):
    return Scene.model_validate({
        "width": 96, "height": 72, "shading": shading,
        "camera": {"position": [1.5, 1.2, 3.0], "target": [0, 0, 0]},
        "lights": [{"type": "point", "position": [2, 3, 2], "cast_shadows": True}],
        "shadows": {"technique": "map", "map_size": 256},
        "objects": [{**obj, "material": {"specular": 0.6, "shininess": 20}},
                    {"shape": "plane", "size": [6, 6], "transform": {"translate": [0, -1, 0]}}], **extra})


def without_culling(monkeypatch):
    monkeypatch.setattr(culling, "cull_back_faces", lambda closed, corners, camera: False)
    monkeypatch.setattr(culling, "outside_box", lambda light, corners: False)


@pytest.mark.parametrize("bias", [None, 0.02], ids=["automatic-bias", "explicit-bias"])
@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("obj", SHAPES, ids=[o["shape"] for o in SHAPES])
def test_culling_changes_no_pixel(renderer, monkeypatch, obj, shading, bias):
    s = scene(obj, shading)
    if bias is not None:
        s = s.model_copy(update={"shadows": s.shadows.model_copy(update={"bias": bias})})
    frame = renderer.render(s)
    assert "back_faces_culled=1" in frame.features
    lean = frame.pixels.copy()
    without_culling(monkeypatch)
    full = renderer.render(s)
    assert "back_faces_culled=1" not in full.features
    assert np.array_equal(lean, full.pixels)


@pytest.mark.parametrize("angle", [0, 20, 45])
def test_the_automatic_bias_keeps_the_back_faces_in_the_depth_pass(renderer, monkeypatch, angle):
    # A tilted torus seen at grazing angles from the light: its front faces' slope-scaled
    # offset alone would let light through at a few floor pixels the exact answer shadows.
    obj = {"shape": "torus", "segments": 24, "rings": 12, "transform": {"rotate": [angle, 0, 0]}}
    calls = []
    outside = culling.outside_box
    monkeypatch.setattr(culling, "outside_box", lambda light, corners: calls.append(1) or outside(light, corners))
    renderer.render(scene(obj))
    assert calls == []


def test_a_mirrored_closed_object_keeps_its_outside(renderer, monkeypatch):
    obj = {"shape": "torus", "segments": 24, "rings": 12, "transform": {"scale": [-1, 1, 1], "rotate": [30, 0, 0]}}
    s = scene(obj)
    s = s.model_copy(update={"shadows": s.shadows.model_copy(update={"bias": 0.02})})
    lean = renderer.render(s).pixels.copy()
    without_culling(monkeypatch)
    assert np.array_equal(lean, renderer.render(s).pixels)


def test_an_object_the_near_plane_cuts_is_drawn_whole(renderer, monkeypatch):
    # The near plane opens the sphere: its inside (back faces) is what the middle of the image shows.
    s = Scene.model_validate({"width": 64, "height": 64, "background": [1, 0, 0],
                              "camera": {"position": [0, 0, 3], "target": [0, 0, 0], "near": 2.5, "far": 10},
                              "objects": [{"shape": "sphere"}]})
    frame = renderer.render(s)
    assert not any(f.startswith("back_faces_culled") for f in frame.features)
    assert not (frame.pixels[32, 32] == [255, 0, 0]).all()   # not the background: the inside is drawn
    lean = frame.pixels.copy()
    without_culling(monkeypatch)
    assert np.array_equal(lean, renderer.render(s).pixels)


def test_a_light_inside_a_closed_caster_draws_its_back_faces(renderer, monkeypatch):
    light = {"type": "point", "position": [0, 0.5, 0], "cast_shadows": True}
    s = Scene.model_validate({"width": 64, "height": 64, "lights": [light],
                              "camera": {"position": [0, 4, 5], "target": [0, 0, 0]},
                              "shadows": {"technique": "map", "map_size": 256},
                              "objects": [{"shape": "sphere", "transform": {"translate": [0, 0.5, 0]}},
                                          {"shape": "plane", "size": [6, 6], "transform": {"translate": [0, -1, 0]}}]})
    assert not culling.outside_box(s.lights[0],
                                   np.array([[x, y, z] for x in (-1, 1) for y in (-.5, 1.5) for z in (-1, 1)]))
    lean = renderer.render(s).pixels.copy()
    # The floor is in the sphere's shadow: ambient only.
    assert lean[60, 32].max() < 80
    without_culling(monkeypatch)
    assert np.array_equal(lean, renderer.render(s).pixels)
