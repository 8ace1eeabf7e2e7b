"""POST /render: a scene in, an image out."""
from __future__ import annotations

import time

from fastapi import APIRouter, HTTPException, Request, Response

from renderer.encode import MIME, encode_image
from renderer.scene import Scene

from ..body import parse_json, read_body, validate_scene
from ..deps import QueueDep, SettingsDep
from ..render_queue import QueueFull, RenderThreadStopped, RenderTimeout

router = APIRouter(tags=["render"])

_SCENE_BODY = {
    "requestBody": {
        "required": True,
        "description": "The scene (see the Scene schema; every field has a default).",
        "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Scene"},
                                          "example": {"objects": [{"shape": "sphere"}]}}},
    }
}

_IMAGE_RESPONSES = {
    200: {"description": "The rendered image, with `Server-Timing` and `X-Render-Features` headers.",
          "content": {"image/png": {}, "image/jpeg": {}, "image/webp": {}}},
    413: {"description": "The request body is over the limit."},
    415: {"description": "The body is not JSON."},
    422: {"description": "The scene is invalid; `detail` names each field (`loc`) and the reason."},
    503: {"description": "The render queue is full (see `Retry-After`) or the renderer is not ready."},
    504: {"description": "The render passed its time limit."},
}


def server_timing(stages: dict[str, float]) -> str:
    return ", ".join(f"{k};dur={v:.3f}" for k, v in stages.items())


async def scene_from_request(request: Request, settings) -> tuple[Scene, float]:
    raw = await read_body(request, settings.max_body_bytes)
    t0 = time.perf_counter()
    scene = validate_scene(parse_json(request, raw))
    return scene, (time.perf_counter() - t0) * 1e3


async def render_scene(queue, settings, scene: Scene):
    """Render on the render thread, mapping queue states to HTTP errors."""
    t0 = time.perf_counter()
    try:
        frame = await queue.render(scene)
    except QueueFull as exc:
        raise HTTPException(503, str(exc), headers={"Retry-After": str(settings.retry_after_s)}) from None
    except RenderThreadStopped as exc:
        raise HTTPException(503, str(exc), headers={"Retry-After": str(settings.retry_after_s)}) from None
    except RenderTimeout as exc:
        raise HTTPException(504, str(exc)) from None
    wall = (time.perf_counter() - t0) * 1e3
    return frame, max(wall - sum(frame.timings.values()), 0.0)


@router.post("/render", openapi_extra=_SCENE_BODY, responses=_IMAGE_RESPONSES, response_class=Response,
             summary="Render a scene to an image")
async def render(request: Request, queue: QueueDep, settings: SettingsDep) -> Response:
    """Validate the scene, render it on the GPU path and return the encoded image.

    `Server-Timing` lists the stages that ran (validate, queue, geometry, draw,
    readback, encode, and shadow when a light casts shadows) in milliseconds;
    `X-Render-Features` lists the feature set used to specialise the shaders.
    """
    scene, validate_ms = await scene_from_request(request, settings)
    frame, queue_ms = await render_scene(queue, settings, scene)
    t0 = time.perf_counter()
    body = await queue.run_encoder(encode_image, frame.pixels, scene.output)
    encode_ms = (time.perf_counter() - t0) * 1e3
    stages = {"validate": validate_ms, "queue": queue_ms, **frame.timings, "encode": encode_ms}
    headers = {"Server-Timing": server_timing(stages), "X-Render-Features": ", ".join(frame.features)}
    return Response(content=body, media_type=MIME[scene.output.format], headers=headers)
