"""What a valid scene asks for that its image will not show, said before a client wonders why.

`scene_warnings` is pure (no GL): the render route sends its lines as
`X-Render-Warnings`, and the playground prints them beside the image, each
strip's image and an animation. Each line names the field as the client
wrote it, then says what is not drawn and why.
"""
from __future__ import annotations

import numpy as np

from .scene import Scene
from .shadows.participants import light_side
from .shadows.planar import planar_receiver
from .vectors import unit


def scene_warnings(scene: Scene) -> list[str]:
    """The scene's warnings, in field order; [] for a scene whose every request shows."""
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
