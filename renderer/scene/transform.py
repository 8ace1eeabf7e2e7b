"""Object transforms: translate, rotate (x, then y, then z), scale; or a matrix."""
from __future__ import annotations

import math
from typing import Optional, Union

import numpy as np
from pydantic import Field, field_validator, model_validator

from .base import StrictModel
from .types import Finite, Vec3


class Transform(StrictModel):
    translate: Vec3 = Field((0.0, 0.0, 0.0), description="Translation T.")
    rotate: Vec3 = Field(
        (0.0, 0.0, 0.0), description="Degrees about the fixed x axis first, then y, then z: R = R_z·R_y·R_x.")
    scale: Union[Finite, Vec3] = Field(1.0, description="Scale S: a number or a triple; zero components are rejected.")
    matrix: Optional[tuple[Finite, ...]] = Field(
        None, description="16 numbers, row-major, acting on column vectors (translation in elements 3, 7, 11); "
                          "affine and invertible. Replaces translate/rotate/scale.")

    @field_validator("matrix", mode="before")
    @classmethod
    def _sixteen(cls, v):
        # Before its numbers validate: a matrix of 400,000 wrong numbers is one error.
        if isinstance(v, (list, tuple)) and len(v) != 16:
            raise ValueError(f"matrix needs 16 numbers, got {len(v)}")
        return v

    @field_validator("scale")
    @classmethod
    def _nonzero_scale(cls, v):
        comps = v if isinstance(v, tuple) else (v,)
        if any(c == 0 for c in comps):
            raise ValueError("scale components must be non-zero")
        return v

    @model_validator(mode="after")
    def _check_matrix(self):
        if self.matrix is None:
            return self
        if self.model_fields_set & {"translate", "rotate", "scale"}:
            raise ValueError("give either `matrix` or translate/rotate/scale, not both")
        m = np.array(self.matrix, dtype=np.float64).reshape(4, 4)
        if not np.array_equal(m[3], [0.0, 0.0, 0.0, 1.0]):
            raise ValueError("matrix must be affine: its last row must be [0, 0, 0, 1]")
        a = m[:3, :3]
        scale = np.abs(a).max()
        if scale == 0 or abs(np.linalg.det(a / scale)) < 1e-12:
            raise ValueError("matrix must be invertible")
        return self

    def to_matrix(self) -> np.ndarray:
        """The 4×4 float64 model matrix M = T·R·S (or `matrix`)."""
        if self.matrix is not None:
            return np.array(self.matrix, dtype=np.float64).reshape(4, 4)
        rx, ry, rz = (math.radians(a) for a in self.rotate)

        def rot(axis: int, a: float) -> np.ndarray:
            c, s = math.cos(a), math.sin(a)
            i, j = [(1, 2), (2, 0), (0, 1)][axis]
            r = np.eye(3)
            r[i, i] = c
            r[i, j] = -s
            r[j, i] = s
            r[j, j] = c
            return r

        r = rot(2, rz) @ rot(1, ry) @ rot(0, rx)
        s = self.scale if isinstance(self.scale, tuple) else (self.scale,) * 3
        m = np.eye(4)
        m[:3, :3] = r @ np.diag(s)
        m[:3, 3] = self.translate
        return m


def world_matrices(transforms: list) -> np.ndarray:
    """(n, 4, 4) float64 model matrices of `transforms` (`Transform.to_matrix`).

    M = T·R·S: the linear part R·S is made once per distinct (rotate, scale) and the
    translations fill the last column, so that the per-object work is a copy.
    """
    out = np.zeros((len(transforms), 4, 4))
    linear: dict[tuple, np.ndarray] = {}
    moved = []
    for k, t in enumerate(transforms):
        if t.matrix is not None:
            out[k] = t.to_matrix()
            continue
        key = (t.rotate, t.scale)
        if key not in linear:
            linear[key] = t.to_matrix()
            linear[key][:3, 3] = 0.0
        out[k] = linear[key]
        moved.append(k)
    if moved:
        out[moved, :3, 3] = [transforms[k].translate for k in moved]
    return out
