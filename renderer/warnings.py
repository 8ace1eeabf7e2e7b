"""What a valid scene asks for that its image will not show, said before a client wonders why.

`scene_warnings` is pure (no GL): the render route sends its lines as
`X-Render-Warnings`, and the playground prints them beside the image, each
strip's image and an animation. Each line names the field as the client
wrote it, then says what is not drawn and why.
"""
from __future__ import annotations

import numpy as np

from .scene import Scene
from .scene.blending import blend_kind
from .shadows.participants import light_side
from .shadows.planar import planar_receiver
from .vectors import unit


def scene_warnings(scene: Scene) -> list[str]:
    """The scene's warnings, in field order; [] for a scene whose every request shows."""
    return _shadow_warnings(scene) + _object_warnings(scene)


def _object_warnings(scene: Scene) -> list[str]:
    """Maps and translucency an object asks for that change nothing in its image (its own fields, as written:
    a model file's materials are the file's)."""
    out: list[str] = []
    for i, obj in enumerate(scene.objects):
        at = f"objects.{i}"
        from_file = getattr(obj, "data", None) is not None
        if obj.emission_map is not None and not from_file and max(obj.material.emission) == 0:
            out.append(f"{at}.emission_map: the material's emission is 0, so the map scales nothing")
        tex = obj.texture
        if tex is not None and tex.alpha_cutoff is not None and tex.alpha_cutoff > 0 and not tex.cuts:
            out.append(f"{at}.texture.alpha_cutoff: no texel's alpha is below {tex.alpha_cutoff:g}, so nothing is cut")
        if obj.blend is not None and not from_file and blend_kind(obj) is None:
            out.append(f"{at}.blend: α is 1 everywhere (opacity 1, no texture alpha below 1), so it draws opaque")
    return out


def _shadow_warnings(scene: Scene) -> list[str]:
    out: list[str] = []
    sh = scene.shadows
    casting = [i for i, light in enumerate(scene.lights) if light.cast_shadows]
    if not casting:
        # Only where the request asks for a technique: every scene without shadows would warn else.
        if "technique" in sh.model_fields_set and sh.technique != "none":
            out.append(f"shadows.technique: no light has cast_shadows, so \"{sh.technique}\" draws no shadow")
        return out
    if sh.technique == "none":
        out.append(f"lights.{casting[0]}.cast_shadows: shadows.technique is \"none\", so no light casts a shadow")
        return out
    if not any(o.cast_shadows for o in scene.drawables):
        out.append("objects: no object has cast_shadows, so the casting lights cast no shadow")
        return out
    if sh.technique == "planar":
        point = np.asarray(sh.plane.point, dtype=np.float64)
        normal = unit(sh.plane.normal)
        where = f"point {list(sh.plane.point)}, normal {list(sh.plane.normal)}"
        if not any(o.receive_shadows and planar_receiver(o, sh.plane) for o in scene.drawables):
            out.append(f"shadows.plane: no object that receives shadows lies in the receiver plane ({where}), "
                       "so no planar shadow is drawn")
        elif not any(light_side(scene.lights[i], point, normal) > 0 for i in casting):
            out.append(f"shadows.plane: every casting light is at or below the receiver plane ({where}), "
                       "so none casts a planar shadow")
    return out
