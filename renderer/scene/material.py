"""Surface material: the reflection coefficients of the lighting equation."""
from __future__ import annotations

from typing import Union

from pydantic import Field

from .base import StrictModel
from .types import Color, NonNegative

Coefficient = Union[NonNegative, Color]


def _as_triple(c: Union[float, tuple]) -> tuple[float, float, float]:
    if isinstance(c, tuple):
        return c
    return (float(c),) * 3


class Material(StrictModel):
    color: Color = Field((1.0, 1.0, 1.0), description="Surface colour C.")
    ambient: Coefficient = Field(0.2, description="k_a: a number multiplies C; a triple is used as given.")
    diffuse: Coefficient = Field(0.8, description="k_d: a number multiplies C; a triple is used as given.")
    specular: Coefficient = Field(
        0.0, description="k_s: a number or triple, never multiplied by C (highlights take the light's colour).")
    shininess: NonNegative = Field(32.0, description="Phong exponent k ≥ 0; x⁰ = 1; 10⁶ works.")
    emission: Color = Field((0.0, 0.0, 0.0), description="Added to the result, unlit.")

    def _scaled(self, c: Union[float, tuple]) -> tuple[float, float, float]:
        if isinstance(c, tuple):
            return c
        return tuple(float(c) * x for x in self.color)

    def k_a(self) -> tuple[float, float, float]:
        return self._scaled(self.ambient)

    def k_d(self) -> tuple[float, float, float]:
        return self._scaled(self.diffuse)

    def k_s(self) -> tuple[float, float, float]:
        return _as_triple(self.specular)

    def has_specular(self) -> bool:
        return any(c > 0 for c in self.k_s())
