"""Flat, Gouraud and Phong shading: the lecture's claims, measured."""
from __future__ import annotations

import numpy as np
import pytest

pytestmark = pytest.mark.gl

W = H = 160


def _coarse(shading, light=None, **mat):
    return {"width": W, "height": H, "shading": shading, "camera": {"position": [0, 0, 4]},
            "lights": [light or {"type": "point", "position": [1.2, 1.4, 5]}],
            "objects": [{"shape": "sphere", "segments": 8, "rings": 4,
                         "material": {"specular": 0.9, "shininess": 60, **mat}}]}


def _triangle_ids(width, height, tris_screen):
    """Which triangle covers each pixel centre (-1 none). tris_screen: (m, 3, 2) in pixel units."""
    ys, xs = np.mgrid[0:height, 0:width] + 0.5
    ids = np.full((height, width), -1)
    margin = np.zeros((height, width), dtype=bool)
    for k, t in enumerate(tris_screen):
        a, b, c = t
        def edge(p, q):
            return (q[0] - p[0]) * (ys - p[1]) - (q[1] - p[1]) * (xs - p[0])
        e = np.stack([edge(a, b), edge(b, c), edge(c, a)])
        inside = (e > 0).all(0) | (e < 0).all(0)
        ids[inside] = k
        scale = np.array([np.hypot(*(b - a)), np.hypot(*(c - b)), np.hypot(*(a - c))])[:, None, None]
        margin |= inside & (np.abs(e) / np.maximum(scale, 1e-9) < 1.5).any(0)
    return ids, margin


def test_flat_is_one_colour_per_triangle(render):
    # An orthographic octahedron: each face's pixels (away from edges) share one value.
    v = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
    f = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]
    scene = {"width": W, "height": H, "shading": "flat",
             "camera": {"projection": "orthographic", "height": 3, "position": [1.5, 2, 4]},
             "lights": [{"type": "point", "position": [2, 3, 3]}],
             "objects": [{"shape": "mesh", "vertices": v, "faces": f,
                          "material": {"specular": 0.5, "shininess": 10}}]}
    img = render(scene).astype(int)
    # project the vertices with the same camera to find each pixel's triangle
    from support.exact import unit
    eye = np.array([1.5, 2, 4.0])
    fwd = unit(-eye)
    r = unit(np.cross(fwd, [0, 1, 0]))
    u = np.cross(r, fwd)
    V = np.array(v, dtype=float)
    sx = (V @ r) / 1.5 * (W / 2) + W / 2
    sy = H / 2 - (V @ u) / 1.5 * (H / 2)
    F = np.array(f)
    tri3 = V[F]
    normal = np.cross(tri3[:, 1] - tri3[:, 0], tri3[:, 2] - tri3[:, 0])
    front = np.einsum("ij,ij->i", normal, eye - tri3.mean(1)) > 0   # a convex solid: no overlap
    tris = np.stack([sx, sy], -1)[F[front]]
    ids, margin = _triangle_ids(W, H, tris)
    faces_seen = 0
    for k in range(len(tris)):
        px = img[(ids == k) & ~margin]
        if len(px) < 20:
            continue
        faces_seen += 1
        assert (px == px[0]).all(), f"triangle {k} has {len(np.unique(px, axis=0))} colours"
    assert faces_seen >= 3


def test_gouraud_misses_the_highlight_phong_shows_it(render):
    # The light and eye put the highlight between the vertices of a coarse sphere.
    phong = render(_coarse("phong"))[..., 0].astype(int)
    gouraud = render(_coarse("gouraud"))[..., 0].astype(int)
    assert phong.max() >= 250
    assert gouraud.max() < phong.max() - 40
    assert (phong >= 250).sum() > 5 * max((gouraud >= 250).sum(), 1)


def test_gouraud_is_smooth_flat_is_not(render):
    flat = render(_coarse("flat", specular=0))[..., 0].astype(int)
    gouraud = render(_coarse("gouraud", specular=0))[..., 0].astype(int)
    row = H // 2
    jumps = lambda a: np.abs(np.diff(a[row][a[row] > 0])).max()
    assert jumps(flat) > 3 * jumps(gouraud)


def test_per_object_shading_overrides_the_scene(render):
    scene = _coarse("phong")
    scene["objects"][0]["shading"] = "flat"
    flat = render(scene)
    assert np.array_equal(flat, render(_coarse("flat")))


def test_two_sided_lighting_of_a_back_face(render):
    # A single triangle whose front faces away from the camera, lit from the camera side:
    # seen from its back, its normal is negated, so it is lit, not black.
    scene = {"width": 64, "height": 64, "ambient": 0,
             "lights": [{"type": "directional", "direction": [0, 0, -1]}],
             "objects": [{"shape": "mesh", "vertices": [[-1, -1, 0], [0, 1, 0], [1, -1, 0]],
                          "faces": [[0, 1, 2]], "material": {"diffuse": 1}}]}
    img = render(scene)
    assert img[32, 32, 0] == 255


def test_mirroring_transform_keeps_normals_outward(render):
    base = {"width": 96, "height": 96, "lights": [{"type": "directional", "direction": [0, 0, -1]}],
            "objects": [{"shape": "box", "transform": {"rotate": [20, 30, 0]}}]}
    mirrored = {**base, "objects": [{"shape": "box", "transform": {"rotate": [20, 30, 0], "scale": [-1, 1, 1]}}]}
    a, b = render(base).astype(int), render(mirrored).astype(int)
    # A box mirrored in its own x is the same box: the same image, lit from the front
    # (without outward normals and the reversed winding, its faces would go dark).
    assert np.abs(a - b).max() <= 1
    assert b[48, 48, 0] > 100
