"""Shared field types of the scene model: finite numbers, colours, vectors.

Every number in a scene must be finite (NaN and Infinity are rejected even
though Python's json module accepts them) and within ``MAX_MAGNITUDE``: past
that, squared distances no longer fit a float32 on the GPU. Sizes must be at
least ``MIN_SIZE``.
"""
from __future__ import annotations

import math
from typing import Annotated, Any

import numpy as np
from pydantic import AfterValidator, BeforeValidator, Field, WithJsonSchema
from pydantic_core import PydanticCustomError

MAX_MAGNITUDE = 1e15
# Sizes (radii, extents, view heights, clip distances, texture scales) below this
# are rejected: their squares underflow float32 on the GPU.
MIN_SIZE = 1e-12


def _check_magnitude(x: float) -> float:
    if abs(x) > MAX_MAGNITUDE:
        raise ValueError(f"magnitude {x:g} exceeds the limit {MAX_MAGNITUDE:g}")
    return x


def _reject_bool(v: Any) -> Any:
    # A number of the wrong kind, as pydantic's own float_type is: a 422 says what the field takes.
    if isinstance(v, bool):
        raise PydanticCustomError("float_type", "a number is required, not a boolean")
    return v


def _magnitude_bounds(*keys: str):
    """The magnitude limit as schema bounds, where a field states no tighter one of its own
    (`cutoff: Finite = Field(le=90)` keeps its maximum 90)."""
    limits = {"minimum": -MAX_MAGNITUDE, "maximum": MAX_MAGNITUDE}

    def extra(schema: dict) -> None:
        for key in keys:
            if key not in schema and "exclusive" + key.capitalize() not in schema:
                schema[key] = limits[key]
    return extra


# Field comes first so that the JSON schema states the bounds (after a validator they would be lost);
# strict: a number must be a JSON number, never a numeric string or a boolean.
Finite = Annotated[
    float, Field(strict=True, allow_inf_nan=False, json_schema_extra=_magnitude_bounds("minimum", "maximum")),
    BeforeValidator(_reject_bool), AfterValidator(_check_magnitude)
]
NonNegative = Annotated[
    float, Field(strict=True, ge=0, allow_inf_nan=False, json_schema_extra=_magnitude_bounds("maximum")),
    BeforeValidator(_reject_bool), AfterValidator(_check_magnitude)
]
# A fraction: an opacity, an alpha cutoff.
UnitInterval = Annotated[float, Field(strict=True, ge=0, le=1, allow_inf_nan=False)]
Positive = Annotated[
    float, Field(strict=True, ge=MIN_SIZE, allow_inf_nan=False, json_schema_extra=_magnitude_bounds("maximum")),
    BeforeValidator(_reject_bool), AfterValidator(_check_magnitude)
]


def _scalar_to_triple(v: Any) -> Any:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return (v, v, v)
    return v


_NON_NEGATIVE = {"type": "number", "minimum": 0, "maximum": MAX_MAGNITUDE}
Color = Annotated[
    tuple[NonNegative, NonNegative, NonNegative], BeforeValidator(_scalar_to_triple),
    WithJsonSchema({"anyOf": [_NON_NEGATIVE, {"type": "array", "prefixItems": [_NON_NEGATIVE] * 3,
                                              "minItems": 3, "maxItems": 3}]}),
]
"""Linear RGB: a triple of finite non-negative numbers, or one number for all three."""

Vec3 = tuple[Finite, Finite, Finite]
Vec2 = tuple[Finite, Finite]


def check_finite_rows(arr: np.ndarray, what: str) -> None:
    """Refuse an (n, k) float array holding NaN, ±Infinity or a number past MAX_MAGNITUDE, naming its first row.

    The rule of every number of a scene, for arrays: inline mesh data and what mesh files hold alike.
    """
    if arr.size and not np.abs(arr).max() <= MAX_MAGNITUDE:  # NaN compares false: refused too
        bad = ~np.isfinite(arr).all(axis=1) | (np.abs(arr) > MAX_MAGNITUDE).any(axis=1)
        raise ValueError(f"{what}[{int(np.argmax(bad))}] must hold finite numbers of magnitude ≤ {MAX_MAGNITUDE:g}")


def norm3(v: tuple[float, float, float]) -> float:
    """Euclidean length that neither overflows nor underflows for finite input."""
    m = max(abs(c) for c in v)
    if m == 0.0:
        return 0.0
    return m * math.sqrt(sum((c / m) ** 2 for c in v))


def _nonzero(v: tuple[float, float, float]) -> tuple[float, float, float]:
    if norm3(v) == 0.0:
        raise ValueError("must be a non-zero vector")
    return v


NonZeroVec3 = Annotated[Vec3, AfterValidator(_nonzero)]
