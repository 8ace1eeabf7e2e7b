"""The deployment's limits, written into the OpenAPI schema it serves.

The scene model enforces limits that are settings (image size, segments,
lights, objects); the schema states them as `maximum` / `maxItems`, so
that clients and schema-driven tools know what this server accepts.
"""
from __future__ import annotations

from .settings import Settings


def apply_limits(components: dict, settings: Settings) -> None:
    """Edit the Scene schema components (as `get_openapi` returns them) in place."""
    scene = components["Scene"]["properties"]
    scene["width"]["maximum"] = settings.max_width
    scene["height"]["maximum"] = settings.max_height
    scene["lights"]["maxItems"] = settings.max_lights
    scene["objects"]["maxItems"] = settings.max_objects
    for model in components.values():
        for name in ("segments", "rings"):
            prop = model.get("properties", {}).get(name)
            if prop is not None:
                prop["maximum"] = settings.max_segments
