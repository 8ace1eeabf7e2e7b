"""POST /render: a scene in, an image out."""
from __future__ import annotations

import json

from fastapi import APIRouter, HTTPException, Request, Response
from fastapi.exceptions import RequestValidationError

from renderer.encode import MIME, encode_image
from renderer.scene import Scene

from .. import metrics
from ..deps import RenderDep, SettingsDep
from ..encoder import EncodeFailed, EncoderBusy, EncodeTimeout, EncodeTooSlow
from ..http_errors import server_timing, unavailable, warnings_header
from ..openapi_responses import CLIENT_GONE_RESPONSE, SCENE_BODY
from ..result_cache import CachedImage, etag_matches
from ..scene_request import validated_request

router = APIRouter(tags=["render"])

_RETRY_AFTER = {"Retry-After": {"description": "Seconds to wait before trying again.",
                                 "schema": {"type": "integer", "minimum": 1}}}
_IMAGE = {"schema": {"type": "string", "format": "binary"}}  # the encoded bytes, for client generators
_IMAGE_RESPONSES = {
    200: {"description": "The rendered image, with `Server-Timing`, `X-Render-Features` and `ETag` headers "
                         "(and `X-Render-Warnings` when the scene asks for something the image does not show).",
          "content": {"image/png": _IMAGE, "image/jpeg": _IMAGE, "image/webp": _IMAGE}},
    304: {"description": "`If-None-Match` names this scene's ETag: the image the client has is current."},
    408: {"description": "The client did not send the whole body within the read timeout."},
    413: {"description": "The request body is over the limit."},
    415: {"description": "The body is not JSON."},
    422: {"description": "The scene is invalid, or its encode could not finish within the encoder's time limit; "
                         "`detail` names each field (`loc`) and the reason."},
    503: {"description": "The render queue, the encoder queue, the validation workers or the server's budget of "
                         "request bodies is full, the renderer is restarting, or a worker failed; see `Retry-After`.",
          "headers": _RETRY_AFTER},
    **CLIENT_GONE_RESPONSE,
    504: {"description": "The validation, the render or the encode passed its time limit."},
}


# Frames encoded on the render thread right after their readback: fast PNGs at every size (ISA-L
# deflates in stripes with the GIL released: a 4096² frame of noise holds it 33 ms at most, and a
# frame sent to the encoder process instead costs a 48 MB copy each way, more than the encode),
# and JPEGs up to this many pixels (Pillow, 1-4 ms). Slower encoders (zlib level 9, WebP, large
# JPEGs) keep the encoder process, which a time limit can stop, and the render thread draws the
# next frame meanwhile.
INLINE_ENCODE_PIXELS = 1024 * 1024


def encodes_inline(scene: Scene) -> bool:
    out = scene.output
    if out.format == "png" and out.compression == "fast":
        return True
    return out.format == "jpeg" and scene.width * scene.height <= INLINE_ENCODE_PIXELS


@router.post("/render", openapi_extra=SCENE_BODY, responses=_IMAGE_RESPONSES, response_class=Response,
             summary="Render a scene to an image")
async def render(request: Request, service: RenderDep, settings: SettingsDep) -> Response:
    """Validate the scene, render it on the GPU path and return the encoded image.

    `Server-Timing` lists the stages that ran (validate, queue, geometry, draw,
    readback, encode, and shadow when a light casts shadows) in milliseconds;
    `X-Render-Features` lists the feature set used to specialise the shaders; with `camera.fit`,
    `X-Camera` gives the camera used (JSON: position, target, and height when orthographic);
    `X-Render-Warnings`, when present, is a JSON list of what the scene asks for that the image
    does not show (a planar shadow with no receiver in its plane, casting lights under technique none).
    """
    v = await validated_request(request, settings, f"{request.app.version} | {service.queue.device_tag}")
    scene, validate_ms, etag = v.scene, v.ms, v.etag
    metrics.STAGE_SECONDS.labels("validate").observe(validate_ms / 1e3)
    # If-None-Match (RFC 9110 §13.1.2). POST /render is a safe query for the image of the scene in
    # its body, and the ETag names that image: a listed tag that matches is answered 304, as a GET
    # of that image would be. `*` is false only "if the origin server has a current representation
    # for the target resource"; the target, /render, has none (GET /render is 405 and every image
    # is made for its request), so under `*` the condition holds and the image is sent. Were it
    # false, §13.1.2 would ask a 412 of a POST, never a 304; and a client that sends `*` says it
    # holds nothing to revalidate.
    if etag_matches(request.headers.get("if-none-match"), etag):
        metrics.RESULT_CACHE.labels("not_modified").inc()
        return Response(status_code=304, headers={"ETag": etag})
    cache = request.app.state.result_cache
    hit = cache.get(etag) if cache.max_bytes else None
    if hit is not None:
        metrics.RESULT_CACHE.labels("hit").inc()
        headers = {"Server-Timing": server_timing({"validate": validate_ms}), "X-Render-Features": hit.features,
                   "ETag": etag, "X-Cache": "hit", **camera_header(scene)}
        if hit.warnings:
            headers["X-Render-Warnings"] = hit.warnings
        return Response(content=hit.body, media_type=hit.media_type, headers=headers)
    async with service.memory(request, scene):       # the render's peak, held through its encode
        if encodes_inline(scene):
            done = await service.render(scene, lambda f: encode_image(f.pixels, scene.output), request)
            body, encode_ms = done.body, done.encode_ms
        else:
            encoder = service.encoder
            try:
                ticket = encoder.admit(scene.output, scene.width, scene.height)   # before the render it would waste
            except EncodeTooSlow as exc:
                raise RequestValidationError([{"type": "value_error", "loc": exc.loc, "msg": str(exc)}]) from None
            except EncoderBusy as exc:
                metrics.REJECTED.labels("encoder").inc()
                raise unavailable(exc, exc.retry_after_s) from None
            try:
                done = await service.render(scene, request=request)
                body, encode_ms = await encoder.run(ticket, done.frame.pixels, scene.output)
            except EncodeTimeout as exc:
                raise HTTPException(504, str(exc)) from None
            except EncodeFailed as exc:
                raise unavailable(exc, settings.retry_after_s) from None
            finally:
                ticket.drop()
    metrics.STAGE_SECONDS.labels("encode").observe(encode_ms / 1e3)
    stages = {"validate": validate_ms, "queue": done.queue_ms, **done.frame.timings, "encode": encode_ms}
    headers = {"Server-Timing": server_timing(stages), "X-Render-Features": ", ".join(done.frame.features),
               "ETag": etag, **camera_header(scene), **warnings_header(done.frame.warnings)}
    if cache.max_bytes:
        metrics.RESULT_CACHE.labels("miss").inc()
        cache.put(etag, CachedImage(body, MIME[scene.output.format], headers["X-Render-Features"],
                                    headers.get("X-Render-Warnings", "")))
    return Response(content=body, media_type=MIME[scene.output.format], headers=headers)


def camera_header(scene) -> dict[str, str]:
    """X-Camera: the fitted camera as JSON, so a client can keep it; nothing without `camera.fit`."""
    cam = scene.camera
    if not cam.fit:
        return {}
    used = {"position": list(cam.position), "target": list(cam.target)}
    if cam.projection == "orthographic":
        used["height"] = cam.height
    return {"X-Camera": json.dumps(used, separators=(",", ":"))}
