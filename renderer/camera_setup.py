"""Camera matrices and the automatic depth range, in float64.

Rendering is camera-relative: world positions are taken relative to the eye
E before they reach float32, so the view matrix is a pure rotation.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .scene import Camera


@dataclasses.dataclass(frozen=True)
class CameraSetup:
    eye: np.ndarray          # (3,) world position of E
    rotation: np.ndarray     # (3, 3) world → camera axes (rows: right, up, back)
    forward: np.ndarray      # (3,) unit view direction
    projection: np.ndarray   # (4, 4)
    near: float
    far: float
    orthographic: bool

    @property
    def view_proj(self) -> np.ndarray:
        """(4, 4): camera-relative world → clip."""
        v = np.eye(4)
        v[:3, :3] = self.rotation
        return self.projection @ v


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    m = np.abs(v).max()
    v = v / m
    return v / np.linalg.norm(v)


def camera_basis(cam: Camera) -> tuple[np.ndarray, np.ndarray]:
    """(forward, rotation). An `up` parallel to the view uses +z, or +x when the view is along z."""
    eye = np.asarray(cam.position, dtype=np.float64)
    f = _unit(np.asarray(cam.target, dtype=np.float64) - eye)
    for up in (_unit(cam.up), np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])):
        r = np.cross(f, up)
        if np.linalg.norm(r) > 1e-6:
            break
    r = r / np.linalg.norm(r)
    u = np.cross(r, f)
    return f, np.stack([r, u, -f])


def _perspective(fov_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    t = 1.0 / math.tan(math.radians(fov_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = t / aspect
    m[1, 1] = t
    m[2, 2] = -(far + near) / (far - near)
    m[2, 3] = -2.0 * far * near / (far - near)
    m[3, 2] = -1.0
    return m


def _orthographic(height: float, aspect: float, near: float, far: float) -> np.ndarray:
    m = np.eye(4)
    m[0, 0] = 2.0 / (height * aspect)
    m[1, 1] = 2.0 / height
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return m


def fit_depth_range(cam: Camera, aspect: float, boxes: list[np.ndarray], forward, rotation) -> tuple[float, float]:
    """Automatic near/far from world-space boxes (each (8, 3) corners, camera-relative).

    far is just beyond the farthest corner; near is the smallest depth any
    visible point of the boxes can have, bounded below by far·1e-5 (where the
    eye is inside a box).
    """
    if not boxes:
        near, far = 0.1, 100.0
    else:
        corners = np.vstack(boxes)
        depth = corners @ forward
        far = float(depth.max())
        if far <= 0:
            near, far = 0.1, 100.0
        else:
            far *= 1.0 + 1e-3
            if cam.projection == "perspective":
                # Distance from the eye to each box lower-bounds its points' distance; a visible
                # point's depth is at least its distance times the cosine of the corner ray angle.
                ty = math.tan(math.radians(cam.fov) / 2.0)
                cos_corner = 1.0 / math.sqrt(1.0 + ty * ty * (1.0 + aspect * aspect))
                dist = [np.linalg.norm(np.clip(0.0, b.min(0), b.max(0))) for b in boxes]
                nearest = min(dist) * cos_corner * (1.0 - 1e-3)
            else:
                nearest = float(depth.min()) * (1.0 - 1e-3) if depth.min() > 0 else 0.0
            near = max(nearest, far * 1e-5)
    if cam.near is not None:
        near = cam.near
        far = max(far, near * 2.0) if cam.far is None else far
    if cam.far is not None:
        far = cam.far
        if cam.near is None:
            near = min(near, far * 0.5)
    return near, far


def setup_camera(cam: Camera, width: int, height: int, world_boxes: list[np.ndarray]) -> CameraSetup:
    """`world_boxes`: per object the 8 world-space corners of its bounds, shape (8, 3)."""
    eye = np.asarray(cam.position, dtype=np.float64)
    forward, rotation = camera_basis(cam)
    aspect = width / height
    rel = [b - eye for b in world_boxes]
    near, far = fit_depth_range(cam, aspect, rel, forward, rotation)
    if cam.projection == "perspective":
        proj = _perspective(cam.fov, aspect, near, far)
    else:
        proj = _orthographic(cam.height, aspect, near, far)
    return CameraSetup(eye, rotation, forward, proj, near, far, cam.projection == "orthographic")
