"""POST /render/probe: the lighting equation at chosen pixels, from the exact reference, beside the GPU's value.

The body is read and validated as /render's is (app/validation.py, as
`ProbeRequest`); the reference explains the pixels in the render service's
bounded reference pool (app/references.py), while the GPU image renders
through the render queue, so the event loop waits on neither. docs/probe.md
describes the answer.
"""
from __future__ import annotations

import asyncio
import time

from fastapi import APIRouter, Request

from renderer.reference.probe import probe

from ..deps import RenderDep, SettingsDep
from ..openapi_responses import BODY_RESPONSES, CLIENT_GONE_RESPONSE
from ..probe_models import GPU_TOLERANCE, ProbeRequest, ProbeResponse
from ..scene_request import validated_request

router = APIRouter(tags=["render"])

_schema = ProbeRequest.model_json_schema(ref_template="#/components/schemas/{model}")
_schema.pop("$defs", None)          # the Scene and its parts are components of the document already
_PROBE_BODY = {
    "requestBody": {
        "required": True,
        "description": "A scene and the pixels to explain.",
        "content": {"application/json": {"schema": _schema,
                                          "example": {"scene": {"width": 33, "height": 33,
                                                                "objects": [{"shape": "sphere"}]},
                                                      "pixels": [[16, 16], [0, 0]]}}},
    }
}


@router.post("/render/probe", openapi_extra=_PROBE_BODY, response_model=ProbeResponse,
             response_model_exclude_unset=True, summary="Explain pixels: the lighting equation's terms there",
             responses={**BODY_RESPONSES, **CLIENT_GONE_RESPONSE,
                        422: {"description": "Invalid scene, more than 64 pixels, a pixel outside the image, a layer "
                                             "that is not the lighting equation, or too big for the reference."},
                        503: {"description": "A queue is full, or the reference passed its time limit."},
                        504: {"description": "The GPU render passed its time limit."}})
async def render_probe(request: Request, service: RenderDep, settings: SettingsDep) -> dict:
    """For each pixel: what the ray hits, the normal and view vector used, every term of the lighting
    equation per light (with its shadow state and the texture), their linear sum, the reference's
    8-bit value and the GPU image's value there."""
    req = (await validated_request(request, settings, model=ProbeRequest)).request
    scene = req.scene
    service.references.check_triangles(scene, ("body", "scene"), polygons=True)
    deadline = time.monotonic() + settings.reference_timeout_s

    async def gpu():
        return (await service.render(scene, request=request)).frame.pixels

    image, answers = await asyncio.gather(
        gpu(), service.references.run("probe a smaller scene", ("body", "scene"), probe, scene, req.pixels, deadline))
    for a in answers:
        x, y = a["pixel"]
        a["gpu"] = [int(v) for v in image[y, x]]
    return {"lighting": scene.lighting, "layer": scene.output.layer, "encoding": scene.output.encoding,
            "tolerance": GPU_TOLERANCE, "pixels": answers}
