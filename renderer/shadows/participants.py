"""Who takes part in shadows: the lights that cast, the objects that receive, the objects each buffer holds.

* A light is *shadowed* when it has `cast_shadows`, the technique is not
  `none` and at least one object casts. Shadowed lights come first in each
  type's array of the `Lights` block (`lights_block.grouped_lights`), so a
  shader tests lights ``i < NUM_<TYPE>_LIGHT_SHADOWS``; the global shadow
  index k runs over the directional, then point, then spot shadowed lights.
* A flat `plane` caster that can hide no receiver from a light is left out
  of that light's depth pass (`plane_can_occlude`).
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

from ..lights_block import grouped_lights
from ..scene import DirectionalLight, Scene
from ..scene.shadows import world_plane
from ..vectors import unit
from .planar import planar_receiver


def shadows_active(scene: Scene) -> bool:
    return scene.shadows.technique != "none" and any(o.cast_shadows for o in scene.drawables)


def light_casts(scene: Scene, light) -> bool:
    """Whether `light` casts shadows: it asks to, under a technique other than `none`.

    The reference tests the visibility of these lights (`reference.shadows.casting_lights`).
    """
    return scene.shadows.technique != "none" and light.cast_shadows


def shadowed_lights(scene: Scene) -> tuple[list, list, list]:
    """(directional, point, spot) casting lights, in the order of the shader's arrays, when an object casts."""
    if not shadows_active(scene):
        return [], [], []
    return tuple([l for l in group if light_casts(scene, l)] for group in grouped_lights(scene))


def shadow_features(scene: Scene, obj, lit: bool, in_buffer: bool, shadowed: Optional[tuple] = None) -> dict:
    """The shadow fields of `Features` for one object.

    `lit`: the object's program computes direct terms or shows the shadow layer.
    `in_buffer`: some light's depth pass draws the object (`buffered_objects`).
    Counts are zero (no shadow code) for objects that do not receive. The
    automatic normal offset (`shadow_offset` "normal") is compiled in only for
    an object that can shadow itself, i.e. one in a buffer: elsewhere the
    lookup is the exact surface point. An explicit bias applies to every
    receiver ("explicit"). shadowed: `shadowed_lights(scene)`, when the caller has it.
    """
    none = {"num_dir_light_shadows": 0, "num_point_light_shadows": 0, "num_spot_light_shadows": 0,
            "shadow_technique": None, "shadow_filter": None, "shadow_offset": None}
    if not lit or not obj.receive_shadows:
        return none
    dirs, points, spots = shadowed_lights(scene) if shadowed is None else shadowed
    if not (dirs or points or spots):
        return none
    technique = scene.shadows.technique
    if technique == "planar" and not planar_receiver(obj, scene.shadows.plane):
        return none
    return {"num_dir_light_shadows": len(dirs), "num_point_light_shadows": len(points),
            "num_spot_light_shadows": len(spots), "shadow_technique": technique,
            "shadow_filter": scene.shadows.filter if technique == "map" else None,
            "shadow_offset": _offset_kind(scene, technique, in_buffer)}


def _offset_kind(scene: Scene, technique: str, in_buffer: bool) -> Optional[str]:
    if technique != "map":
        return None
    if scene.shadows.bias is not None:
        return "explicit"
    return "normal" if in_buffer else None


def light_side(light, point: np.ndarray, normal: np.ndarray) -> float:
    """Signed measure of which side of the plane (point, normal) the light is on (0: in the plane)."""
    if isinstance(light, DirectionalLight):
        return float(-unit(light.direction) @ normal)
    return float((np.asarray(light.position, dtype=np.float64) - point) @ normal)


def plane_can_occlude(plane_obj, light, others: np.ndarray) -> bool:
    """Whether the flat `plane` object can hide any point of the boxes `others` from `light`.

    others: (K, 3) world corners of the other objects that receive
    shadows. A flat surface never shadows itself, and it can hide a point
    only when the point and the light lie strictly on opposite sides of its
    plane (the ray between them must cross it). A ground plane under the
    objects it carries therefore takes no part in the depth pass; leaving it
    out of the buffer changes no pixel, since it would only ever write
    depths nothing behind it reads.
    """
    plane = world_plane(plane_obj)
    if plane is None:
        return True
    point, normal = plane
    side = light_side(light, point, normal)
    if side == 0.0:
        return False                               # edge-on: every ray meets the plane only at the light
    if not len(others):
        return False
    extent = float(np.abs(others - point).max())
    depth = (others - point) @ normal * math.copysign(1.0, side)
    # Points within rounding of the plane (an object resting on it) are on the light's side.
    return bool(depth.min() < -1e-9 * max(extent, 1e-300))


def buffered_objects(scene: Scene, worlds: Optional[list] = None,
                     boxes: Optional[np.ndarray] = None) -> list[frozenset[int]]:
    """Per shadowed light (global shadow index k), the indices of the objects its depth pass draws.

    The casting objects less those that can shadow no receiver from that light
    (`occluding_casters`), judged on the exact shapes' bounds, so that the
    program features (`shadow_features`) and the depth pass agree. worlds: the
    objects' (4, 4) model matrices, boxes: every object's (8, 3) world corners of
    `shape_bounds` (`box_corners`), when the caller has them.
    """
    from ..geometry import box_corners, shape_bounds
    lights = [l for group in shadowed_lights(scene) for l in group]
    if not lights or scene.shadows.technique != "map":
        return [frozenset() for _ in lights]
    cast = [i for i, o in enumerate(scene.drawables) if o.cast_shadows]
    if not any(scene.drawables[i].shape == "plane" for i in cast):
        return [frozenset(cast) for _ in lights]          # only planes are ever left out
    if boxes is not None:
        corners = boxes
    else:
        if worlds is None:
            worlds = [o.transform.to_matrix() for o in scene.drawables]
        part = [i for i, o in enumerate(scene.drawables) if o.cast_shadows or o.receive_shadows]
        corners = dict(zip(part, box_corners(np.stack([shape_bounds(scene.drawables[i]) for i in part]),
                                             np.stack([worlds[i] for i in part]))))
    casters = [(scene.drawables[i], corners[i]) for i in cast]
    receivers = [(o, corners[i]) for i, o in enumerate(scene.drawables) if o.receive_shadows]
    return [frozenset(cast[j] for j in occluding_casters(l, casters, receivers)) for l in lights]


def occluding_casters(light, casters: list, receivers: list) -> list[int]:
    """Indices into `casters` of those that can shadow a receiver from `light`.

    casters, receivers: lists of (object, world (8, 3) corners); an object may
    be in both. Only flat `plane` casters are ever left out (`plane_can_occlude`);
    when every caster would be, all are kept, so each shadowed light's buffer
    still has something to fit to.
    """
    keep = []
    for i, (obj, _) in enumerate(casters):
        if obj.shape == "plane":
            # np.concatenate, not np.vstack: vstack's per-array atleast_2d costs more than the copy.
            others = [b for o, b in receivers if o is not obj]
            if not plane_can_occlude(obj, light, np.concatenate(others) if others else np.zeros((0, 3))):
                continue
        keep.append(i)
    return keep or list(range(len(casters)))
