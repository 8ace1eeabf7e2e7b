"""The camera: eye, target, up, projection and the depth range."""
from __future__ import annotations

from typing import Literal, Optional, Union

import numpy as np
from pydantic import Field, StrictBool, StrictInt, model_validator

from ..vectors import cross3, unit
from .base import StrictModel
from .types import Finite, NonZeroVec3, Positive, Vec3, norm3


class Camera(StrictModel):
    projection: Literal["perspective", "orthographic"] = Field(
        "perspective", description="Perspective (uses `fov`) or orthographic (uses `height`).")
    position: Vec3 = Field((0.0, 0.0, 5.0), description="The eye E.")
    target: Vec3 = Field((0.0, 0.0, 0.0), description="The point looked at; must differ from `position`.")
    up: NonZeroVec3 = Field(
        (0.0, 1.0, 0.0),
        description="Up direction. When parallel to the view direction, world +z (or +x when the view "
                    "is along z) is used instead, so the camera never fails.")
    fov: Finite = Field(45.0, ge=1e-6, lt=180, description="Vertical field of view in degrees (perspective), at least 10⁻⁶ (a tangent that underflows has no projection).")
    height: Positive = Field(2.0, description="Height of the view volume in scene units (orthographic).")
    near: Optional[Positive] = Field(
        None, description="Near plane distance; automatic (fitted to the scene's bounds) when absent.")
    far: Optional[Positive] = Field(
        None, description="Far plane distance; automatic (fitted to the scene's bounds) when absent.")
    fit: Optional[Union[StrictBool, list[StrictInt]]] = Field(
        None, description="Frame the objects (true) or the objects of these indices: the view direction of "
                          "position → target is kept (a three-quarter view when neither is given), the distance "
                          "(perspective) or height (orthographic) chosen so that they fill the view with "
                          "`margin`. The camera used is in the X-Camera header (extension).")
    margin: Optional[Finite] = Field(
        None, ge=0, le=0.9, description="With `fit`: the fraction of each half of the frame left empty (0.1 "
                                        "when absent).")

    @model_validator(mode="after")
    def _check(self) -> "Camera":
        d = tuple(t - p for t, p in zip(self.target, self.position))
        if norm3(d) == 0.0:
            raise ValueError("camera.target must differ from camera.position")
        if self.margin is not None and not self.fit:
            raise ValueError("camera.margin applies with camera.fit only")
        if self.near is not None and self.far is not None and not self.near < self.far:
            raise ValueError(f"camera.near ({self.near:g}) must be less than camera.far ({self.far:g})")
        return self


def camera_basis(cam: "Camera") -> tuple[np.ndarray, np.ndarray]:
    """(forward, rotation (3, 3) rows right, up, back). An `up` parallel to the view uses +z, or +x
    when the view is along z. The reference camera's basis is this one (`reference.camera`)."""
    eye = np.asarray(cam.position, dtype=np.float64)
    f = unit(np.asarray(cam.target, dtype=np.float64) - eye)
    for up in (unit(cam.up), np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])):
        r = cross3(f, up)
        if np.linalg.norm(r) > 1e-6:
            break
    r = r / np.linalg.norm(r)
    u = cross3(r, f)
    return f, np.stack([r, u, -f])
