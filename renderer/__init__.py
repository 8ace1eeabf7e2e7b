"""shaded's renderer, usable as a library without any HTTP.

    from renderer import Scene, render, render_png
    scene = Scene.model_validate({"objects": [{"shape": "sphere"}]})
    pixels = render(scene)          # uint8 (height, width, 3 or 4), row 0 at the top
    png = render_png(scene)         # encoded bytes in scene.output.format

All GL work happens on one render thread that owns the context; these calls
block the caller until the frame is ready.
"""
from __future__ import annotations

from typing import Any, Union

import numpy as np

from . import admission
from .scene import Scene

__all__ = ["Scene", "render", "render_frame", "render_png"]


def _scene(scene: Union[Scene, dict, Any]) -> Scene:
    if isinstance(scene, Scene):
        return scene
    return admission.validate(scene)   # priced as the service prices it


def render_frame(scene):
    """Render on the library's render thread; returns a `renderer.pipeline.Frame`."""
    from .worker import default_thread
    return default_thread().submit(_scene(scene)).result()


def render(scene) -> np.ndarray:
    """The image as uint8 (height, width, 3), or (height, width, 4) with output.alpha."""
    return np.ascontiguousarray(render_frame(scene).pixels)


def render_png(scene) -> bytes:
    """The image encoded as scene.output asks (PNG by default)."""
    from .encode import encode_image
    s = _scene(scene)
    return encode_image(render_frame(s).pixels, s.output)
