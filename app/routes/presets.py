"""GET /presets and GET /presets/{name}: the example scenes in `app/presets/*.json`.

Each preset file holds `title`, `description`, optional `sweep` (a parameter
path and values the playground's strip shows side by side) and `scene`. Every
scene is validated when the list is first read, so a broken preset fails loudly
at start-up of the route rather than at a user's click.
"""
from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import Any

from fastapi import APIRouter, HTTPException

from renderer.scene import Scene

PRESETS_DIR = Path(__file__).resolve().parents[1] / "presets"

router = APIRouter(tags=["presets"])


@functools.lru_cache(maxsize=1)
def load_presets() -> dict[str, dict[str, Any]]:
    """name → {"title", "description", "sweep"?, "scene"}, sorted by file name."""
    out = {}
    for path in sorted(PRESETS_DIR.glob("*.json")):
        data = json.loads(path.read_text(encoding="utf-8"))
        Scene.model_validate(data["scene"])
        out[path.stem] = data
    return out


@router.get("/presets", summary="The list of example scenes")
async def list_presets() -> list[dict]:
    """Each preset's `name`, `title`, `description` and, where it has one, the `sweep` the
    playground's strip shows (`path` into the scene and the `values` to show side by side)."""
    return [{"name": name, "title": p["title"], "description": p["description"],
             **({"sweep": p["sweep"]} if "sweep" in p else {})}
            for name, p in load_presets().items()]


@router.get("/presets/{name}", summary="One example scene",
            responses={404: {"description": "No preset has this name."}})
async def get_preset(name: str) -> dict:
    """The scene JSON of preset `name`, ready to POST to `/render`."""
    preset = load_presets().get(name)
    if preset is None:
        raise HTTPException(404, f"no preset named {name!r}; GET /presets lists them")
    return preset["scene"]
