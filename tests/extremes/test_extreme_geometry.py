"""Degenerate geometry, image sizes and object/light counts."""
from __future__ import annotations

import numpy as np
import pytest

from support.judge import SPHERE, assert_matches_reference, render_twice
from renderer.geometry import build_surface
from renderer.scene import Scene

pytestmark = pytest.mark.gl

W = 48
LIGHT = [{"type": "point", "position": [2, 2, 5]}]
TRI = {"vertices": [[-1, -1, 0], [1, -1, 0], [0, 1, 0]], "faces": [[0, 1, 2]]}


def _one(obj, **kw):
    return {"width": W, "height": W, "lights": kw.pop("lights", LIGHT), "objects": [obj], **kw}


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_one_triangle_mesh(shading):
    assert_matches_reference(_one({"shape": "mesh", **TRI, "material": {"specular": 0.5}}, shading=shading),
                             max_steps=1.0, masked_share=0.35)


def test_zero_area_triangles_draw_nothing():
    """Collinear and repeated-index faces beside a real one: exactly the real one's image."""
    mesh = {"shape": "mesh", "vertices": TRI["vertices"] + [[0, 0, 0], [1, 1, 0], [2, 2, 0]],
            "faces": [[0, 1, 2], [3, 4, 5], [0, 0, 1], [2, 2, 2]]}
    for shading in ("flat", "phong"):
        gl = render_twice(_one(mesh, shading=shading))
        assert gl.tobytes() == render_twice(_one({"shape": "mesh", **TRI}, shading=shading)).tobytes()


def test_duplicate_vertices():
    """Two copies of every vertex, the triangle drawn twice from different copies."""
    v = TRI["vertices"] * 2
    assert_matches_reference(_one({"shape": "mesh", "vertices": v, "faces": [[0, 1, 2], [3, 4, 5]]}),
                             max_steps=1.0, masked_share=0.35)


@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_vertex_normals_that_sum_to_zero(shading):
    """A sheet made of the same triangle both ways round: averaged normals cancel, each face
    takes its own normal (the reference's exact answer for the front face)."""
    mesh = {"shape": "mesh", "vertices": TRI["vertices"], "faces": [[0, 1, 2], [0, 2, 1]]}
    assert_matches_reference(_one(mesh, shading=shading), max_steps=1.0, masked_share=0.35)


@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_zero_length_supplied_normals(shading):
    """Vertices with a [0, 0, 0] normal take the face normal."""
    mesh = {"shape": "mesh", **TRI, "normals": [[0, 0, 0], [0, 0, 0], [0, 0, 1]]}
    assert_matches_reference(_one(mesh, shading=shading), max_steps=1.0, masked_share=0.35)


def test_mirroring_transform():
    """scale −1 on x: faces stay outward (front), normals by the inverse transpose."""
    assert_matches_reference(_one({"shape": "box", "transform": {"scale": [-1, 1, 1], "rotate": [20, 30, 0]},
                                   "material": {"specular": 0.5}}), max_steps=1.0, masked_share=0.35)


@pytest.mark.parametrize("axis", [1, 2])
def test_non_uniform_scale_1e6_on_one_axis(axis):
    """A sphere flattened to a disc by 10⁻⁶ on one axis: normals by the inverse transpose point
    along that axis (no overflow in the normal matrix)."""
    scale = [1.0, 1.0, 1.0]
    scale[axis] = 1e-6
    assert_matches_reference(_one({**SPHERE, "transform": {"scale": scale, "rotate": [30, 30, 0]},
                                   "material": {"specular": 0.5}}), max_steps=1.0, masked_share=0.35)


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_sphere_with_minimum_segments(shading):
    """segments 3, rings 2 (a triangular double pyramid): judged against the reference of the
    same triangles as a mesh, since the smooth sphere is not what 6 triangles approximate."""
    obj = {"shape": "sphere", "segments": 3, "rings": 2}
    surf = build_surface(Scene.model_validate({"objects": [obj]}).objects[0])
    mesh = {"shape": "mesh", "vertices": surf.positions.tolist(), "faces": surf.faces.tolist(),
            "normals": surf.normals.tolist()}
    gl = render_twice(_one(obj, shading=shading))
    gl_mesh, _ = assert_matches_reference(_one(mesh, shading=shading), max_steps=1.0, masked_share=0.35)
    assert gl.tobytes() == gl_mesh.tobytes()


@pytest.mark.parametrize("size", [(1, 1), (4096, 1), (1, 4096)], ids=["1x1", "4096x1", "1x4096"])
def test_extreme_image_shapes(size):
    """A sphere filling the view: every pixel matches the reference within 1/255."""
    w, h = size
    scene = {"width": w, "height": h, "camera": {"position": [0, 0, 2.0]}, "lights": LIGHT,
             "objects": [{**SPHERE, "radius": 5, "transform": {"translate": [0, 0, -5]}}]}
    gl, ref = assert_matches_reference(scene, max_steps=1.0, masked_share=1.0, min_coverage=0.0)
    assert gl.shape == (h, w, 3)


def test_maximum_image_size():
    """4096 × 4096 (the default limit) with a trivial scene: the right size, background and sphere."""
    scene = {"width": 4096, "height": 4096, "background": [0.2, 0.4, 0.6], "lights": [],
             "objects": [{"shape": "sphere", "segments": 8, "rings": 4, "material": {"emission": [1, 0, 0], "ambient": 0}}]}
    gl = render_twice(scene)
    assert gl.shape == (4096, 4096, 3)
    assert (gl[0, 0] == [51, 102, 153]).all() and (gl[2048, 2048] == [255, 0, 0]).all()


def test_sixteen_lights_of_every_type():
    lights = []
    for i in range(16):
        p = [3 * np.cos(i), 2.0, 3 * np.sin(i) + 2]
        kind = i % 3
        if kind == 0:
            lights.append({"type": "point", "position": p, "intensity": 0.1, "attenuation": [1, 0.1, 0.01]})
        elif kind == 1:
            lights.append({"type": "spot", "position": p, "direction": [-p[0], -p[1], -p[2]], "intensity": 0.1,
                           "cutoff": 20, "penumbra": 0.5, "exponent": 2})
        else:
            lights.append({"type": "directional", "direction": [-np.cos(i), -1, -np.sin(i)], "intensity": 0.1})
    assert_matches_reference({"width": W, "height": W, "lights": lights,
                              "objects": [{**SPHERE, "material": {"specular": 0.5}}]}, max_steps=1.0)


def test_256_objects():
    objs = [{"shape": "box", "size": [0.18, 0.18, 0.18],
             "transform": {"translate": [(i % 16 - 7.5) * 0.25, (i // 16 - 7.5) * 0.25, 0], "rotate": [i, 2 * i, 0]}}
            for i in range(256)]
    assert_matches_reference({"width": 128, "height": 128, "lights": LIGHT, "objects": objs,
                              "camera": {"position": [0, 0, 6]}}, max_steps=1.0, masked_share=0.9)


def test_no_objects():
    gl = render_twice({"width": W, "height": W, "background": [0.2, 0.4, 0.6], "objects": []})
    assert (gl == [51, 102, 153]).all()


def test_no_lights():
    """Only the ambient term: exactly 0.2·0.2·255 → 10 on the sphere."""
    gl, ref = assert_matches_reference({"width": W, "height": W, "lights": [], "objects": [SPHERE]},
                                       rmse=0.0, max_steps=0.0)
    assert (gl[ref.ids >= 0] == 10).all()
