"""The camera: eye, target, up, projection and the depth range."""
from __future__ import annotations

from typing import Literal, Optional

from pydantic import Field, model_validator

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

    @model_validator(mode="after")
    def _check(self) -> "Camera":
        d = tuple(t - p for t, p in zip(self.target, self.position))
        if norm3(d) == 0.0:
            raise ValueError("camera.target must differ from camera.position")
        if self.near is not None and self.far is not None and not self.near < self.far:
            raise ValueError(f"camera.near ({self.near:g}) must be less than camera.far ({self.far:g})")
        return self
