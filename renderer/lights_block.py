"""Packing of the scene's lights into the std140 `Lights` uniform block.

Lights are grouped by type (directional, point, spot), each group in scene
order, as the shader's arrays expect. Everything is computed in float64 and
camera-relative (world minus eye) before the cast to float32.
"""
from __future__ import annotations

import math

import numpy as np

from .scene import DirectionalLight, PointLight, Scene, SpotLight
from .vectors import unit

# The light types in the order of the block's arrays, each with its name in the shaders'
# defines (NUM_<NAME>_LIGHTS, NUM_<NAME>_LIGHT_SHADOWS). The global shadow index k runs over the
# shadowed lights in the same order (`gpu.shader_source.SPEC_DEFINES`, SHADOW_BASE_<NAME>).
LIGHT_TYPES = (("DIR", DirectionalLight), ("POINT", PointLight), ("SPOT", SpotLight))

# Intensities are bounded here so that products in the shader stay finite in float32.
_MAX_INTENSITY = 1e15


def _rgb(c) -> list[float]:
    return [min(float(x), _MAX_INTENSITY) for x in c] + [0.0]


def grouped_lights(scene: Scene) -> tuple[list, list, list]:
    """(directional, point, spot) lights in the order of the shader's arrays.

    Within each type the lights with `cast_shadows` come first (in scene
    order), so that shadowed lights are the indices below NUM_<TYPE>_LIGHT_SHADOWS.
    """
    def group(kind):
        return sorted((l for l in scene.lights if isinstance(l, kind)), key=lambda l: not l.cast_shadows)
    return tuple(group(kind) for _, kind in LIGHT_TYPES)


def one_minus_cos(deg: float) -> float:
    """1 − cos(deg) as 2·sin²(deg/2): no cancellation, so a cone of 10⁻³° keeps its width
    (in float32, cos(10⁻³°) is exactly 1)."""
    s = math.sin(math.radians(deg) / 2.0)
    return 2.0 * s * s


def spot_cone(light: SpotLight) -> list[float]:
    """[1 − cos(cutoff), 1 − cos(cutoff·(1 − penumbra)), penumbra, 0]: the shader compares
    1 − cos β, computed as |D + L|²/2, with these (see lighting_pars.glsl)."""
    outer = one_minus_cos(light.cutoff)
    inner = one_minus_cos(light.cutoff * (1.0 - light.penumbra))
    return [outer, inner, light.penumbra, 0.0]


def pack_lights(scene: Scene, eye: np.ndarray) -> bytes:
    """The bytes of the `Lights` block (possibly empty when there are no lights)."""
    dirs, points, spots = grouped_lights(scene)
    rows: list[list[float]] = []
    for l in dirs:
        rows += [list(-unit(l.direction)) + [0.0], _rgb(l.diffuse_intensity()), _rgb(l.specular_intensity())]
    for l in points:
        rows += [list(np.asarray(l.position) - eye) + [1.0], _rgb(l.diffuse_intensity()),
                 _rgb(l.specular_intensity()), list(l.attenuation) + [0.0]]
    for l in spots:
        rows += [list(np.asarray(l.position) - eye) + [1.0], list(unit(l.direction)) + [min(l.exponent, 1e30)],
                 _rgb(l.diffuse_intensity()), _rgb(l.specular_intensity()), list(l.attenuation) + [0.0],
                 spot_cone(l)]
    return np.asarray(rows, dtype=np.float32).tobytes()


def ambient_sum(scene: Scene) -> np.ndarray:
    """I_a + Σ A_i, shape (3,), float64."""
    total = np.asarray(scene.ambient, dtype=np.float64).copy()
    for l in scene.lights:
        total += np.asarray(l.ambient, dtype=np.float64)
    return total
