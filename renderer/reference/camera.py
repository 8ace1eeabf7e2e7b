"""The reference camera: one ray per pixel (sub)sample, derived from the spec.

Conventions (the specification's): vertical field of view, aspect = width /
height, pixel (col, row) has its centre at (col + ½, row + ½) with row 0 at
the top. Two of the spec's decisions are the GL path's own functions, imported
(`renderer.camera_setup`): the basis, where an `up` parallel to the view is
replaced by world +z, or +x when the view itself is along z (`camera_basis`),
and the automatic depth range the `depth` layer maps (`fit_depth_range`).
The rays themselves are cast here (mirroring shaders/chunks/transform_vertex.glsl's
projection): automatic near/far include everything in front of the eye (the
reference clips nothing); explicit near/far clip at those eye depths, as the
GL path's depth range does.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..camera_setup import fit_depth_range
from ..scene.camera import camera_basis
from ..scene import Camera, Scene
from ..vectors import unit

@dataclasses.dataclass(frozen=True)
class RayCamera:
    """An explicit camera: eye, orthonormal basis and the image plane.

    right, up, forward: (3,) unit vectors, right-handed (right × up = −forward).
    """
    eye: np.ndarray
    right: np.ndarray
    up: np.ndarray
    forward: np.ndarray
    width: int
    height: int
    orthographic: bool
    half_h: float            # half the image-plane height at unit depth (perspective) or in units (ortho)
    near: float | None       # explicit clip depths; None = automatic
    far: float | None
    camera: Camera           # the scene's, for the automatic depth range

    @classmethod
    def from_scene(cls, scene: Scene) -> "RayCamera":
        cam: Camera = scene.camera
        eye = np.asarray(cam.position, dtype=np.float64)
        f, rotation = camera_basis(cam)
        r, u = rotation[0], rotation[1]
        ortho = cam.projection == "orthographic"
        half = cam.height / 2.0 if ortho else math.tan(math.radians(cam.fov) / 2.0)
        return cls(eye, r, u, f, scene.width, scene.height, ortho, half, cam.near, cam.far, cam)

    @property
    def aspect(self) -> float:
        return self.width / self.height

    def sample_offsets(self, k: int) -> np.ndarray:
        """(k², 2) sub-pixel positions of a k×k stratified grid, in [0, 1)², centre first when k is odd."""
        g = (np.arange(k) + 0.5) / k
        xs, ys = np.meshgrid(g, g)
        off = np.stack([xs.ravel(), ys.ravel()], -1)
        order = np.argsort(np.hypot(off[:, 0] - 0.5, off[:, 1] - 0.5), kind="stable")
        return off[order]

    def rays(self, offset=(0.5, 0.5), pixels: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(origins (h·w, 3), unit directions (h·w, 3)) through the pixels at `offset` in each pixel.

        Rows are row-major with row 0 at the top of the image. pixels: (n, 2) (column, row)
        pairs to cast only those n rays instead, each the same as the whole image's.
        """
        if pixels is None:
            rows, cols = np.mgrid[0:self.height, 0:self.width]
        else:
            cols, rows = np.asarray(pixels, dtype=np.int64).T
        x = 2.0 * (cols.ravel() + offset[0]) / self.width - 1.0
        y = 1.0 - 2.0 * (rows.ravel() + offset[1]) / self.height
        sx = (x * self.half_h * self.aspect)[:, None]
        sy = (y * self.half_h)[:, None]
        if self.orthographic:
            o = self.eye + sx * self.right + sy * self.up
            d = np.broadcast_to(self.forward, o.shape).copy()
            return o, d
        d = unit(self.forward + sx * self.right + sy * self.up)
        return np.broadcast_to(self.eye, d.shape).copy(), d

    def t_range(self, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per-ray parameter interval [t_min, t_max] that the clip depths allow. d: (n, 3) unit."""
        cos = d @ self.forward
        near = 0.0 if self.near is None else self.near
        t_min = np.full(len(d), near) / cos
        t_max = np.full(len(d), np.inf) if self.far is None else self.far / cos
        return t_min, t_max

    def eye_depth(self, p: np.ndarray) -> np.ndarray:
        """Depth along the view direction of world points p (n, 3)."""
        return (p - self.eye) @ self.forward

    def view_vectors(self, p: np.ndarray) -> np.ndarray:
        """Unit V at world points p (n, 3): towards the eye, or −forward for orthographic."""
        if self.orthographic:
            return np.broadcast_to(-self.forward, p.shape).copy()
        return unit(self.eye - p)

    def depth_range(self, world_corners: list[np.ndarray]) -> tuple[float, float]:
        """(near, far) of the `depth` layer: the GL path's range (`camera_setup.fit_depth_range`).

        world_corners: per object the 8 world corners of its bounds, (8, 3).
        """
        return fit_depth_range(self.camera, self.aspect, [c - self.eye for c in world_corners], self.forward)
