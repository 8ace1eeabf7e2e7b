"""GET /presets and GET /presets/{name}: the example scenes in `app/presets/*.json`.

Each preset file holds `title`, `description`, optional `sweep` (a parameter
path and values the playground's strip shows side by side), optional `labels`
(the value labels the playground writes under and beside the image: for each
side, a template filled from each object such as "k_d = {material.diffuse}",
or one text per object) and `scene`. The
scenes are served as written: a deployment whose limits are smaller than a
preset answers its render with the usual 422 (the test suite validates every
preset against the specification's default limits).
"""
from __future__ import annotations

import functools
import json
from typing import Any

from fastapi import APIRouter, HTTPException, Path as PathParam

from renderer.package_data import package_folder

PRESETS_DIR = package_folder("app", "presets")

router = APIRouter(tags=["presets"])


@functools.lru_cache(maxsize=1)
def load_presets() -> dict[str, dict[str, Any]]:
    """name → {"title", "description", "sweep"?, "scene"}, sorted by file name."""
    out = {}
    for path in sorted(PRESETS_DIR.glob("*.json")):
        out[path.stem] = json.loads(path.read_text(encoding="utf-8"))
    return out


@router.get("/presets", summary="The list of example scenes")
async def list_presets() -> list[dict]:
    """Each preset's `name`, `title`, `description` and, where it has them, the `sweep` the
    playground's strip shows (`path` into the scene and the `values` to show side by side) and
    the value `labels` of its image (`below` and `beside`: a template such as
    "k_d = {material.diffuse}" filled from each object, or one text per object)."""
    return [{"name": name, "title": p["title"], "description": p["description"],
             **{k: p[k] for k in ("sweep", "labels") if k in p}}
            for name, p in load_presets().items()]


@router.get("/presets/{name}", summary="One example scene",
            responses={404: {"description": "No preset has this name."}})
async def get_preset(
        name: str = PathParam(description="A preset's name, as GET /presets lists them.",
                              json_schema_extra={"enum": sorted(p.stem for p in PRESETS_DIR.glob("*.json"))}),
) -> dict:
    """The scene JSON of preset `name`, ready to POST to `/render`."""
    preset = load_presets().get(name)
    if preset is None:
        raise HTTPException(404, f"no preset named {name!r}; GET /presets lists them")
    return preset["scene"]
