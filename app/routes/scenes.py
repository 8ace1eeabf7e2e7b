"""POST /scenes/import: a scene whose meshes are model files, answered as plain scene JSON.

The body is a scene as /render takes it, read and validated off the event
loop as /render's is (app/scene_request.py); writing it out (arrays as
lists, images as data URIs) runs on a thread, so the event loop only moves
bytes. renderer/scene/importer.py says what the answer holds.
"""
from __future__ import annotations

import asyncio
import json

from fastapi import APIRouter, Request, Response

from renderer.scene.importer import export_scene

from ..deps import SettingsDep
from ..openapi_responses import BODY_RESPONSES, SCENE_BODY
from ..scene_request import validated_request

router = APIRouter(tags=["scenes"])


def _answer(scene, given: set) -> bytes:
    body, notes = export_scene(scene, given)
    return json.dumps({"scene": body, "notes": notes}, separators=(",", ":")).encode()


@router.post("/scenes/import", openapi_extra=SCENE_BODY, summary="Import model files as an editable scene",
             responses={**BODY_RESPONSES,
                        422: {"description": "Invalid scene, or a model file that cannot be read (the message names "
                                             "what is wrong)."},
                        503: {"description": "The validation queue or the memory admitted for requests in flight is "
                                             "full: try again after Retry-After."},
                        504: {"description": "The validation passed its time limit."},
                        200: {
                 "description": "`scene`: the scene with every model file written out as mesh objects with inline "
                                "arrays, materials and images; `notes`: what the import decided (camera, lights, "
                                "what the file holds that is not drawn).",
                 "content": {"application/json": {}}}})
async def import_scene(request: Request, settings: SettingsDep) -> Response:
    """The scene as it would be drawn, written out: each model file's parts with their materials in
    Hill's terms, the file's lights and camera (or a fitted camera and a key/fill rig, stated)."""
    v = await validated_request(request, settings)
    body = await asyncio.to_thread(_answer, v.scene, v.scene.model_fields_set)
    return Response(content=body, media_type="application/json")
