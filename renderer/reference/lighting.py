"""The specification's lighting equation, per light, in float64.

`direct_terms` gives, for each light, the diffuse f_att·f_spot·I_d·max(N·L, 0)
and specular f_att·f_spot·I_s·spec terms before the material coefficients
and before visibility: Gouraud interpolates them per light, and shadow
visibility (per pixel in every mode) multiplies each light's terms.

Limit values (no input puts NaN or Inf into a pixel): a light at the
surface point takes L = N; an attenuation denominator of 0 saturates
(bounded at 1e300); x⁰ = 1 for every x ≥ 0.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..scene import DirectionalLight, PointLight, Scene, SpotLight

_HUGE = 1e300


@dataclasses.dataclass(frozen=True)
class LightTerms:
    """Per light: diffuse (n, 3) and specular (n, 3), before k_d, k_s and visibility."""
    diffuse: list
    specular: list


def _unit(v):
    v = np.asarray(v, dtype=np.float64)
    v = v / np.abs(v).max()
    return v / np.linalg.norm(v)


def spec_pow(x: np.ndarray, k: float) -> np.ndarray:
    """max(x, 0)^k with x⁰ = 1."""
    if k == 0:
        return np.ones_like(x)
    with np.errstate(under="ignore"):
        return np.power(np.clip(x, 0.0, 1.0), k)


def smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    if not e1 > e0:
        return (x >= e1).astype(np.float64)
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def light_vector(light, P: np.ndarray, N: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(unit L towards the light (n, 3), distance (n,), inf for directional)."""
    if isinstance(light, DirectionalLight):
        L = np.broadcast_to(-_unit(light.direction), P.shape).copy()
        return L, np.full(len(P), np.inf)
    to = np.asarray(light.position, dtype=np.float64) - P
    d = np.linalg.norm(to, axis=1)
    L = np.where(d[:, None] > 0, to / np.where(d > 0, d, 1.0)[:, None], N)
    return L, d


def attenuation(light, d: np.ndarray) -> np.ndarray:
    """f_att = 1 / (c + l·d + q·d²), shape (n,); 1 for a directional light."""
    if isinstance(light, DirectionalLight):
        return np.ones(len(d))
    c, l, q = light.attenuation
    with np.errstate(over="ignore"):
        denom = c + l * d + q * d * d
    return np.where(denom > 1.0 / _HUGE, 1.0 / np.maximum(denom, 1.0 / _HUGE), _HUGE)


def spot_factor(light, L: np.ndarray, d: np.ndarray) -> np.ndarray:
    """f_spot, shape (n,): (cos β)^ε inside the cone, smoothed over the penumbra; 1 for other lights."""
    if not isinstance(light, SpotLight):
        return np.ones(len(L))
    D = _unit(light.direction)
    cosb = np.where(d > 0, -(L @ D), 1.0)
    cos_cut = math.cos(math.radians(light.cutoff))
    inside = cosb >= cos_cut
    f = np.where(inside, spec_pow(cosb, light.exponent), 0.0)
    if light.penumbra > 0:
        f = f * smoothstep(cos_cut, math.cos(math.radians(light.cutoff * (1 - light.penumbra))), cosb)
    return f


def falloff(light, L: np.ndarray, d: np.ndarray) -> np.ndarray:
    """f_att · f_spot, shape (n,)."""
    if isinstance(light, SpotLight):
        return attenuation(light, d) * spot_factor(light, L, d)
    return attenuation(light, d)


def direct_terms(scene: Scene, P: np.ndarray, N: np.ndarray, V: np.ndarray, shininess: float,
                 with_specular: bool = True, detail: list | None = None) -> LightTerms:
    """Each light's direct terms at points P with unit shading normals N and view vectors V, all (n, 3).

    detail: a list that receives, per light, the factors of its terms (what explains a pixel,
    renderer/reference/probe.py): {"L" (n, 3), "distance" (n,) (inf: directional),
    "attenuation" (n,), "spot" (n,), "n_dot_l" (n,), "n_dot_h" or "r_dot_v" (n,) (unclamped)}.
    """
    diff, spec = [], []
    blinn = scene.lighting == "blinn_phong"
    for light in scene.lights:
        L, d = light_vector(light, P, N)
        f = falloff(light, L, d)
        ndl = np.einsum("ij,ij->i", N, L)
        lit = (ndl > 0) & (f > 0)
        scale = np.where(lit, f, 0.0)
        Id = np.minimum(np.asarray(light.diffuse_intensity(), dtype=np.float64), _HUGE)
        Is = np.minimum(np.asarray(light.specular_intensity(), dtype=np.float64), _HUGE)
        with np.errstate(over="ignore"):
            diff.append(np.minimum((scale * np.maximum(ndl, 0.0))[:, None] * Id, _HUGE))
        if with_specular or detail is not None:
            if blinn:
                H = L + V
                hn = np.linalg.norm(H, axis=1, keepdims=True)
                H = np.where(hn > 0, H / np.where(hn > 0, hn, 1.0), N)
                c = np.einsum("ij,ij->i", N, H)
            else:
                R = 2.0 * ndl[:, None] * N - L
                c = np.einsum("ij,ij->i", R, V)
        if with_specular:
            with np.errstate(over="ignore"):
                spec.append(np.minimum((scale * spec_pow(c, shininess))[:, None] * Is, _HUGE))
        else:
            spec.append(np.zeros_like(P))
        if detail is not None:
            detail.append({"L": L, "distance": d, "attenuation": attenuation(light, d),
                           "spot": spot_factor(light, L, d), "n_dot_l": ndl,
                           ("n_dot_h" if blinn else "r_dot_v"): c})
    return LightTerms(diff, spec)


def ambient_term(scene: Scene, material, emission: bool = True) -> np.ndarray:
    """emission + k_a ⊙ (I_a + Σ A_i), shape (3,); emission False: k_a ⊙ (I_a + Σ A_i) alone."""
    total = np.asarray(scene.ambient, dtype=np.float64).copy()
    for light in scene.lights:
        total += np.asarray(light.ambient, dtype=np.float64)
    k_e = np.asarray(material.emission, dtype=np.float64) if emission else 0.0
    return k_e + np.asarray(material.k_a(), dtype=np.float64) * total
