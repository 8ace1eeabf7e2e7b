"""Planar shadows' geometry: the receivers lying in the plane and the projection onto it.

Vectors are camera-relative (world minus eye). `renderer.passes.planar_pass`
draws the masks with these matrices.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..scene import DirectionalLight
from ..vectors import unit


def planar_receiver(obj, plane) -> bool:
    """Whether `obj`'s whole surface lies in the plane (a `plane` shape or a flat mesh there).

    These objects are the receivers of `planar` shadows; they never cast onto
    their own plane. "In the plane" is within 10⁻⁶ of the object's extent plus its
    and the plane point's distance from the origin (float64 rounding there). The
    reference uses this same test (`reference.shadows.planar_receiver`).
    """
    n = unit(plane.normal)
    p0 = np.asarray(plane.point, dtype=np.float64)
    m = obj.transform.to_matrix()
    if obj.shape == "plane":
        sx, sz = obj.size
        local = np.array([[x, 0.0, z] for x in (-sx / 2, sx / 2) for z in (-sz / 2, sz / 2)])
    elif obj.shape == "mesh":
        local = obj.arrays[0]
    else:
        return False
    world = local @ m[:3, :3].T + m[:3, 3]
    diag = float(np.linalg.norm(world.max(0) - world.min(0)))
    tol = 1e-6 * (diag + float(np.linalg.norm(world.mean(0))) + float(np.linalg.norm(p0)))
    return bool(np.all(np.abs((world - p0) @ n) <= tol))


def plane_vector(plane, eye: np.ndarray) -> np.ndarray:
    """(4,) camera-relative plane π = (n, d), unit n: π·(x, 1) is the signed distance."""
    n = unit(plane.normal)
    return np.append(n, -n @ (np.asarray(plane.point, dtype=np.float64) - eye))


def light_vector(light, eye: np.ndarray) -> np.ndarray:
    """(4,) camera-relative homogeneous light: (position, 1) or (towards the light, 0)."""
    if isinstance(light, DirectionalLight):
        return np.append(-unit(light.direction), 0.0)
    return np.append(np.asarray(light.position, dtype=np.float64) - eye, 1.0)


def planar_projection(pi: np.ndarray, L: np.ndarray) -> Optional[np.ndarray]:
    """(4, 4) projection of points onto plane π from homogeneous light L: (π·L) I − L πᵀ.

    None when the light is at or below the plane (it casts no planar shadow).
    Points above the light get w < 0 and are clipped; points below the plane
    are discarded per fragment by the mask shader.
    """
    pl = float(pi @ L)
    scale = float(np.abs(L[:3]).max()) if L[3] else 1.0
    if not pl > 1e-12 * max(scale, 1e-300):
        return None
    return pl * np.eye(4) - np.outer(L, pi)
