"""Camera matrices and the automatic depth range, in float64.

Rendering is camera-relative: world positions are taken relative to the eye
E before they reach float32, so the view matrix is a pure rotation.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .projections import orthographic, perspective_fov
from .scene import Camera
from .scene.camera import camera_basis


@dataclasses.dataclass(frozen=True)
class CameraSetup:
    eye: np.ndarray          # (3,) world position of E
    rotation: np.ndarray     # (3, 3) world → camera axes (rows: right, up, back)
    forward: np.ndarray      # (3,) unit view direction
    projection: np.ndarray   # (4, 4)
    near: float              # the camera's near and far: the `depth` layer's mapping
    far: float
    orthographic: bool
    buffer_near: float       # the depth range of the projection (see `depth_buffer_range`)
    buffer_far: float

    @property
    def view_proj(self) -> np.ndarray:
        """(4, 4): camera-relative world → clip."""
        v = np.eye(4)
        v[:3, :3] = self.rotation
        return self.projection @ v


def _fitted_range(cam: Camera, aspect: float, boxes: list[np.ndarray], forward) -> tuple[float, float] | None:
    """The automatic near/far of camera-relative boxes, or None when no box lies in front of the eye."""
    if len(boxes):
        corners = np.concatenate(boxes)                       # (8n, 3); vstack's per-box atleast_2d costs more
        depth = corners @ forward
        far = float(depth.max())
        if far > 0:
            far *= 1.0 + 1e-3
            if cam.projection == "perspective":
                # Distance from the eye to each box lower-bounds its points' distance; a visible
                # point's depth is at least its distance times the cosine of the corner ray angle.
                ty = math.tan(math.radians(cam.fov) / 2.0)
                cos_corner = 1.0 / math.sqrt(1.0 + ty * ty * (1.0 + aspect * aspect))
                stacked = corners.reshape(len(boxes), -1, 3)      # each box's corners, for all at once
                dist = np.linalg.norm(np.clip(0.0, stacked.min(1), stacked.max(1)), axis=1)
                nearest = float(dist.min()) * cos_corner * (1.0 - 1e-3)
            else:
                nearest = float(depth.min()) * (1.0 - 1e-3) if depth.min() > 0 else 0.0
            return max(nearest, far * 1e-5), far
    return None


def fit_depth_range(cam: Camera, aspect: float, boxes: list[np.ndarray], forward) -> tuple[float, float]:
    """The camera's near/far from world-space boxes (each (8, 3) corners, camera-relative).

    Explicit values as given; automatic: far just beyond the farthest corner,
    near the smallest depth any visible point of the boxes can have, bounded
    below by far·1e-5 (where the eye is inside a box). The reference's `depth`
    layer maps depths by this same range (`reference.camera.RayCamera.depth_range`).
    """
    return _depth_range(cam, _fitted_range(cam, aspect, boxes, forward))


def _depth_range(cam: Camera, fitted: tuple[float, float] | None) -> tuple[float, float]:
    near, far = fitted if fitted is not None else (0.1, 100.0)
    if cam.near is not None:
        near = cam.near
        far = max(far, near * 2.0) if cam.far is None else far
    if cam.far is not None:
        far = cam.far
        if cam.near is None:
            near = min(near, far * 0.5)
    return near, far


# Depth-buffer steps (of 2⁻²⁴) kept between the farthest point and the far plane: a
# perspective buffer crowds its far end into the last steps when near/far is small.
_FAR_STEPS = 16.0 / (1 << 24)


def depth_buffer_range(cam: Camera, aspect: float, boxes: list[np.ndarray], forward,
                       near: float, far: float) -> tuple[float, float]:
    """The depth range the projection uses, within the camera's (near, far).

    The buffer needs to resolve only what the scene's bounds occupy: explicit
    planes outside the fitted range clip nothing there, so the range is the
    intersection of (near, far) with the automatic fit — near = 10⁻⁶ with
    far = 10⁶ then costs no precision. For perspective, far is then moved out
    until the farthest point lies `_FAR_STEPS` in front of it in window depth
    (1 − z_w = (n/z)(f − z)/(f − n) ≥ ε), so it is never lost to rounding.
    """
    return _buffer_range(cam, _fitted_range(cam, aspect, boxes, forward), near, far)


def _buffer_range(cam: Camera, fitted: tuple[float, float] | None, near: float, far: float) -> tuple[float, float]:
    if fitted is None:
        return near, far
    n, f = max(near, fitted[0]), min(far, fitted[1])
    if not n < f:
        return near, far                 # nothing of the scene lies between the planes
    d = fitted[1] / (1.0 + 1e-3)         # the farthest corner
    if cam.projection == "perspective" and n > 2.0 * _FAR_STEPS * d:
        f = max(f, n * d * (1.0 - _FAR_STEPS) / (n - _FAR_STEPS * d))
        if cam.far is not None:
            f = min(f, cam.far)
    return n, f


def setup_camera(cam: Camera, width: int, height: int, world_boxes: list[np.ndarray]) -> CameraSetup:
    """`world_boxes`: per object the 8 world-space corners of its bounds, shape (8, 3)."""
    eye = np.asarray(cam.position, dtype=np.float64)
    forward, rotation = camera_basis(cam)
    aspect = width / height
    rel = [b - eye for b in world_boxes]
    fitted = _fitted_range(cam, aspect, rel, forward)     # once, for both ranges
    near, far = _depth_range(cam, fitted)
    bn, bf = _buffer_range(cam, fitted, near, far)
    if cam.projection == "perspective":
        proj = perspective_fov(cam.fov, aspect, bn, bf)
    else:
        hw, hh = cam.height * aspect / 2.0, cam.height / 2.0
        proj = orthographic(-hw, hw, -hh, hh, bn, bf)
    return CameraSetup(eye, rotation, forward, proj, near, far, cam.projection == "orthographic", bn, bf)
