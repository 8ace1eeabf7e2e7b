"""Exact shadows by shadow rays: the ground truth of both `map` and `planar`.

vis_i = 1 where the segment from P to light i (for a directional light, the
ray towards −direction) meets no object with `cast_shadows`, else 0.

`planar` keeps that meaning, restricted to what the technique can draw:
only points of the receivers — objects that receive shadows and whose whole
surface lies in the plane (a `plane` shape or a mesh; the GL path's test,
`shadows.planar.planar_receiver`) — are darkened, and only by lights
strictly on the plane's lit (normal) side; points off the plane and lights
at or below it see no planar shadow. Casters behind the plane (on the side
away from the light) do not darken it, since the segment to the light
never meets them.
"""
from __future__ import annotations

import numpy as np

from ..scene import DirectionalLight, Scene
from ..shadows.participants import light_casts
from ..shadows.planar import planar_receiver as gl_planar_receiver
from ..vectors import unit
from . import deadline

_OFFSET = 1e-7     # shadow-ray start offset along the geometric normal, relative to the scene size


def casting_lights(scene: Scene) -> list[int]:
    """Indices of the lights whose visibility is tested (none when technique is "none")."""
    return [i for i, l in enumerate(scene.lights) if light_casts(scene, l)]


def planar_receiver(prep, scene: Scene) -> bool:
    """Whether the prepared object's whole surface lies in the `planar` receiver plane: the GL
    path's own test (`shadows.planar.planar_receiver`), a decision of the spec, not a check."""
    return gl_planar_receiver(prep.obj, scene.shadows.plane)


def occluded(casters, o: np.ndarray, d: np.ndarray, t_max: np.ndarray) -> np.ndarray:
    """Whether rays o + t·d, 0 < t < t_max, meet any caster. casters: prepared objects."""
    hit = np.zeros(len(o), dtype=bool)
    for obj in casters:
        deadline.check()
        todo = np.nonzero(~hit)[0]
        if len(todo) == 0:
            break
        t, _ = obj.intersect(o[todo], d[todo], np.zeros(len(todo)), t_max[todo])
        hit[todo[np.isfinite(t)]] = True
    return hit


def visibility(scene: Scene, casters, scale: float, P: np.ndarray, Ng: np.ndarray,
               receives: bool) -> np.ndarray:
    """vis (n, number of lights): 0 or 1 for casting lights, 1 for the others.

    P: world points (n, 3); Ng: unit geometric normals (n, 3); scale: the scene's size;
    receives: the object receives (for `planar`: and is a receiver, see planar_receiver).
    """
    n = len(P)
    vis = np.ones((n, len(scene.lights)))
    lights = casting_lights(scene)
    if not lights or not receives or n == 0 or not casters:
        return vis
    planar = scene.shadows.technique == "planar"
    if planar:
        q = np.asarray(scene.shadows.plane.point, dtype=np.float64)
        pn = unit(scene.shadows.plane.normal)
    for i in lights:
        light = scene.lights[i]
        if planar:
            above = (-unit(light.direction) @ pn > 0) if isinstance(light, DirectionalLight) \
                else ((np.asarray(light.position) - q) @ pn > 0)
            if not above:
                continue
        sel = np.arange(n)
        p, ng = P, Ng
        if isinstance(light, DirectionalLight):
            d = np.broadcast_to(-unit(light.direction), p.shape).copy()
        else:
            d = np.asarray(light.position, dtype=np.float64) - p
        side = np.sign(np.einsum("ij,ij->i", ng, d))
        side = np.where(side == 0, 1.0, side)
        o = p + ng * (side * _OFFSET * scale)[:, None]
        if isinstance(light, DirectionalLight):
            t_max = np.full(len(p), np.inf)
        else:
            d = np.asarray(light.position, dtype=np.float64) - o
            t_max = np.full(len(p), 1.0 - 1e-9)
        blocked = occluded(casters, o, d, t_max)
        vis[sel[blocked], i] = 0.0
    return vis
