"""POST /render/animation: a scene, tracks and a turntable in, one animated image (WebP, APNG, GIF) out.

The request path, each step before the work it bounds:

1. the body is read and validated as an `AnimationRequest` (app/validation.py: a thread, or a worker
   process for a large body), as /render's is;
2. frames and frames × pixels against `max_animation_frames` and `max_animation_pixels` (422 naming
   the setting);
3. every frame's scene is made (renderer/animation.py) and validated as a scene, what no track touches
   reused from the body's validated scene (the first frame's validation time prices the others against
   `validation_timeout_s`), and the frames' estimated
   render cost summed (renderer/cost.py: each frame priced as /render prices it) against
   `max_render_cost_s`, in a thread: a track that makes a frame invalid is a 422 naming the track and
   the frame;
4. the encode is priced (renderer/animation.py's rates per megapixel of all frames) against
   `encode_timeout_s`;
5. the frames render one render-thread job each, through the render queue (other requests' renders
   take turns between them), with the renderer's caches: only what changes from frame to frame is
   uploaded; a client that disconnects stops them (`render_frames`: 499, the rest dropped);
6. the frames are written as one animated image in the animation encoder's worker process (its own
   bounded pool, app/workers.py), never on the event loop.
"""
from __future__ import annotations

import asyncio
import contextlib
import time

import numpy as np
from fastapi import APIRouter, FastAPI, HTTPException, Request, Response
from fastapi.exceptions import RequestValidationError

from renderer.animation import (MIME, TrackError, encode_animation, encode_cost_s, frame_input, frame_scene,
                                frame_times, path_parts, touched_paths)
from renderer.scene import Scene

from .. import metrics
from ..animation_models import AnimationRequest
from ..body import validate_scene
from ..deps import RenderDep, SettingsDep
from ..http_errors import server_timing, unavailable, warnings_header
from ..openapi_responses import BODY_RESPONSES, CLIENT_GONE_RESPONSE
from ..recycle import supervised
from ..render_service import CLIENT_GONE, RenderService
from ..scene_request import validated_request
from ..workers import PoolBusy, PoolFailed, PoolTimeout, WorkerPool


@contextlib.asynccontextmanager
async def _encoder_pool(app: FastAPI):
    """The animation encoder's worker pool, for the app's lifetime (merged into the app's lifespan)."""
    s = app.state.settings
    app.state.animation_encoder = WorkerPool("animation", "app.routes.animation:encode_job", 1,
                                             s.encoder_queue_size, s.encode_timeout_s, s.limits())
    if supervised():    # `shaded serve`: the first animation finds its encoder up
        app.state.animation_encoder.start()
    try:
        yield
    finally:
        app.state.animation_encoder.close()


router = APIRouter(tags=["render"], lifespan=_encoder_pool)


def encode_job(header: tuple, payload: bytes) -> bytes:
    """The animation encoder's job (app/workers.py): header (format, shape (n, h, w, c), frame ms, quality,
    compression), the frames' bytes (row 0 at the top) in, the animated image out."""
    fmt, shape, duration_ms, quality, compression = header
    frames = np.frombuffer(payload, dtype=np.uint8).reshape(shape)
    return encode_animation(frames, fmt, duration_ms, quality, compression)


def _schema() -> dict:
    """AnimationRequest's JSON schema: the Scene by reference (a component of the document already), its
    own parts (Track, Turntable) inline."""
    schema = AnimationRequest.model_json_schema(ref_template="#/components/schemas/{model}")
    defs = schema.pop("$defs", {})
    own = {name: defs[name] for name in ("Track", "Turntable")}

    def inline(node):
        if isinstance(node, dict):
            ref = node.get("$ref", "")
            name = ref.rsplit("/", 1)[-1]
            if name in own:
                return inline(own[name])
            return {k: inline(v) for k, v in node.items()}
        if isinstance(node, list):
            return [inline(v) for v in node]
        return node
    return inline(schema)


_EXAMPLE = {"scene": {"width": 96, "height": 96, "objects": [{"shape": "torus"}],
                      "lights": [{"type": "point", "position": [3, 4, 3]}]},
            "frames": 12, "fps": 12, "format": "webp",
            "tracks": [{"path": "objects.0.material.color", "keys": [[0, [1, 0.2, 0.2]], [1, [0.2, 0.2, 1]]]}],
            "turntable": {"degrees": 360}}
_BODY = {"requestBody": {"required": True, "description": "A scene, its frames, tracks and turntable.",
                         "content": {"application/json": {"schema": _schema(), "example": _EXAMPLE}}}}
_IMAGE = {"schema": {"type": "string", "format": "binary"}}
_RESPONSES = {
    200: {"description": "The animated image, with a `Server-Timing` header.",
          "content": {MIME[f]: _IMAGE for f in ("webp", "apng", "gif")}},
    **BODY_RESPONSES,
    **CLIENT_GONE_RESPONSE,
    422: {"description": "An invalid request or scene; a track that makes a frame invalid (`loc` names the "
                         "track, `msg` the frame); more frames or frames × pixels than the server's limits; or "
                         "frames whose render or encode is estimated past the time limits."},
    503: {"description": "A queue is full, the renderer is restarting or a worker failed; see `Retry-After`."},
    504: {"description": "The validation, a frame's render or the encode passed its time limit."},
}


def _refuse(kind: str, loc: tuple, msg: str, **ctx) -> RequestValidationError:
    item = {"type": kind, "loc": ("body", *loc), "msg": msg}
    if ctx:
        item["ctx"] = ctx
    return RequestValidationError([item])


def check_frame_limits(req: AnimationRequest, settings) -> None:
    """422 naming the setting when the frames or frames × pixels pass the server's limits."""
    n, w, h = req.frames, req.scene.width, req.scene.height
    if n > settings.max_animation_frames:
        raise _refuse("animation_frames", ("frames",),
                      f"{n} frames is over the limit of {settings.max_animation_frames} (max_animation_frames)",
                      limit=settings.max_animation_frames)
    if n * w * h > settings.max_animation_pixels:
        raise _refuse("animation_pixels", ("frames",),
                      f"{n} frames of {w}×{h} are {n * w * h:,} pixels, over the limit of "
                      f"{settings.max_animation_pixels:,} (max_animation_pixels): fewer frames or a smaller image",
                      limit=settings.max_animation_pixels)


def _owns(parts: list, loc: tuple) -> bool:
    """Whether an error at scene `loc` is at or under a track's path: the path's parts in order, the
    union tags pydantic adds between them (`objects.0.sphere.segments`) skipped."""
    if not loc or loc[0] != parts[0]:
        return False
    it = iter(loc)
    return all(any(p == q for q in it) for p in parts)


def _frame_errors(errors: list[dict], req: AnimationRequest, i: int, t: float) -> list[dict]:
    """A frame's scene errors, each laid at the track (or the turntable) that set the field."""
    paths = [path_parts(tr.path) for tr in req.tracks]
    out = []
    for e in errors:
        scene_loc = tuple(e["loc"][1:])
        where = ".".join(str(p) for p in scene_loc) or "the scene"
        owner = next((j for j, parts in enumerate(paths) if _owns(parts, scene_loc)), None)
        if owner is None and len(paths) == 1 and req.turntable is None:
            owner = 0
        if owner is not None:
            part = "path" if e["type"] == "extra_forbidden" else "keys"
            loc = ("body", "tracks", owner, part)
            what = f"track {owner} ({req.tracks[owner].path})"
        elif req.turntable is not None and not paths:
            loc, what = ("body", "turntable", "degrees"), "the turntable"
        else:
            loc, what = ("body", "tracks"), "the tracks"
        out.append({**e, "loc": loc, "msg": f"frame {i} (time {t:g}): {what} make{'s' * (what != 'the tracks')} "
                                            f"the scene invalid at {where}: {e['msg']}",
                    "ctx": {**e.get("ctx", {}), "frame": i, "time": t}})
    return out


def _validate_frame(data: dict, built: dict, req: AnimationRequest, i: int, t: float,
                    priced: list[float]) -> Scene:
    """The frame's scene from `built` (frame_input's dict), its price appended to `priced`; 422 at the track
    when it is invalid, the errors those of the frame's plain dict (quoted from what the client's tracks made)."""
    try:
        return validate_scene(built, priced=priced)
    except RequestValidationError as exc:
        errors = list(exc.errors())
    try:
        validate_scene(data)
    except RequestValidationError as exc:
        errors = list(exc.errors())
    raise RequestValidationError(_frame_errors(errors, req, i, t)) from None


def plan_frames(req: AnimationRequest, max_cost_s: float, time_limit_s: float) -> list[Scene]:
    """Every frame's scene, validated, and their summed estimated cost under `max_cost_s` (a thread's work).

    Each frame validates from renderer/animation.py's `frame_input`: what no track touches is the body's
    validated scene, reused; the scene's own checks (limits, price) run for every frame. The first frame's
    validation time prices each of the others against `time_limit_s` before they are made.
    RequestValidationError (422) otherwise."""
    tracks = [(tr.path, tr.keys) for tr in req.tracks]
    degrees = req.turntable.degrees if req.turntable is not None else None
    paths = touched_paths(tracks, degrees)
    size = (req.scene.width, req.scene.height)
    scenes, total, costliest, priced = [], 0.0, (0.0, 0), []
    for i, t in enumerate(frame_times(req.frames)):
        try:
            data = frame_scene(req.raw_scene, tracks, degrees, t, req.scene)
        except TrackError as exc:
            raise _refuse(f"track_{exc.part}", ("tracks", exc.track, exc.part), f"track {exc.track}: {exc}") from None
        t0 = time.perf_counter()
        scene = _validate_frame(data, frame_input(req.scene, data, paths), req, i, t, priced)
        # The first frame is bounded by the body's own validation (what it validates again is a part of
        # the body, its values numbers the tracks set); every frame after it validates the same parts.
        if i == 0:
            each_s = time.perf_counter() - t0
            if each_s * req.frames > time_limit_s:
                raise _refuse("validation_cost", ("frames",),
                              f"validating {req.frames} frames of this scene takes about {each_s * req.frames:.3g} s "
                              f"({each_s * 1e3:.0f} ms each, as the first frame took: the objects the tracks "
                              f"change validate again every frame), over the limit of {time_limit_s:g} s: fewer "
                              "frames, or tracks on objects with smaller inline arrays", limit_s=time_limit_s)
        if (scene.width, scene.height) != size:
            raise _refuse("animation_size", ("tracks",),
                          f"frame {i} (time {t:g}) is {scene.width}×{scene.height}: every frame keeps the scene's "
                          f"size ({size[0]}×{size[1]})")
        cost = priced[-1]         # the admission's own estimate of the frame, not made again
        total += cost
        costliest = max(costliest, (cost, i))
        scenes.append(scene)
    if total > max_cost_s:
        raise _refuse("render_cost", ("frames",),
                      f"these {req.frames} frames would take about {total:.3g} s to render, over the limit of "
                      f"{max_cost_s:g} s (each frame priced as /render prices it; frame {costliest[1]} is the "
                      f"costliest, {costliest[0]:.3g} s): fewer frames, a smaller image or a cheaper scene",
                      estimate_s=round(total, 3), limit_s=max_cost_s)
    return scenes


def check_encode_cost(req: AnimationRequest, settings) -> None:
    """422 naming the knob when the encode is estimated past encode_timeout_s (renderer/animation.py's
    rates)."""
    out, n, w, h = req.scene.output, req.frames, req.scene.width, req.scene.height
    cost = encode_cost_s(req.format, req.quality, out.compression, n, w, h)
    if cost > settings.encode_timeout_s:
        loc = ("scene", "output", "compression") if out.compression == "small" and req.format != "gif" else ("frames",)
        advice = "compression fast, fewer frames or a smaller image" if loc[-1] == "compression" else \
            "fewer frames or a smaller image"
        raise _refuse("encode_cost", loc,
                      f"encoding {n} frames of {w}×{h} as {req.format} at compression {out.compression} takes about "
                      f"{cost:.3g} s here, over the encoder's time limit of {settings.encode_timeout_s:g} s: {advice}",
                      estimate_s=round(cost, 3), limit_s=settings.encode_timeout_s)


async def render_frames(request: Request, service: RenderService, scenes: list[Scene]) -> list:
    """The frames' pixels, rendered one job each, while the client stays.

    Each frame's render watches the connection as /render's does (app/render_service.py): a frame still
    queued when the client goes is dropped, never run. A frame already drawing when it goes is the last:
    the connection is looked at again before each frame is sent. Either way the frames not rendered are
    counted dropped (`shaded_renders_dropped_total{reason="client_gone"}`) and the request ends as a 499."""
    def stopped(i: int, uncounted: int, headers) -> HTTPException:
        metrics.RENDERS_DROPPED.labels("client_gone").inc(uncounted)
        return HTTPException(CLIENT_GONE, f"the client disconnected: the animation stopped after {i} of its "
                                          f"{len(scenes)} frames", headers=headers)

    pixels, warnings = [], []
    for i, scene in enumerate(scenes):
        if await request.is_disconnected():
            raise stopped(i, len(scenes) - i, None)
        try:
            frame = (await service.render(scene, request=request)).frame
            pixels.append(frame.pixels)
            warnings += [w for w in frame.warnings if w not in warnings]
        except HTTPException as exc:
            if exc.status_code != CLIENT_GONE:
                raise
            raise stopped(i, len(scenes) - i - 1, exc.headers) from None     # frame i: dropped and counted
    return pixels, warnings


@router.post("/render/animation", openapi_extra=_BODY, responses=_RESPONSES, response_class=Response,
             summary="Render an animation: a scene whose parameters change over its frames")
async def render_animation(request: Request, service: RenderDep, settings: SettingsDep) -> Response:
    """Render every frame of the scene as its tracks and turntable set it, and return one animated image.

    Frame i of N is at time i / (N - 1) (a single frame at time 0). `Server-Timing` lists validate,
    frames (making and validating the frames' scenes), render (every frame's queue and render time) and
    encode, in milliseconds."""
    v = await validated_request(request, settings, model=AnimationRequest)
    req: AnimationRequest = v.request
    check_frame_limits(req, settings)
    check_encode_cost(req, settings)
    t0 = time.perf_counter()
    try:
        scenes = await asyncio.wait_for(asyncio.to_thread(plan_frames, req, settings.max_render_cost_s,
                                                          settings.validation_timeout_s),
                                        settings.validation_timeout_s)
    except TimeoutError:
        # A thread cannot be stopped; it finishes on its own (N validations of a scene the body's bounds
        # bound, priced by the first), the client is not kept waiting for it.
        raise HTTPException(504, f"validating the frames passed the time limit of "
                                 f"{settings.validation_timeout_s:g} s") from None
    frames_ms = (time.perf_counter() - t0) * 1e3
    t0 = time.perf_counter()
    pixels, warnings = await render_frames(request, service, scenes)
    render_ms = (time.perf_counter() - t0) * 1e3
    t0 = time.perf_counter()
    stacked = await asyncio.to_thread(np.stack, pixels)
    del pixels
    header = (req.format, stacked.shape, max(round(1000 / req.fps), 1), req.quality, req.scene.output.compression)
    try:
        body = await request.app.state.animation_encoder.run(header, stacked.reshape(-1))
    except PoolBusy as exc:
        raise unavailable(exc, settings.retry_after_s) from None
    except PoolTimeout:
        raise HTTPException(504, f"the encode passed its time limit of {settings.encode_timeout_s:g} s") from None
    except PoolFailed as exc:
        raise unavailable(exc, settings.retry_after_s) from None
    encode_ms = (time.perf_counter() - t0) * 1e3
    stages = {"validate": v.ms, "frames": frames_ms, "render": render_ms, "encode": encode_ms}
    return Response(content=body, media_type=MIME[req.format],
                    headers={"Server-Timing": server_timing(stages), **warnings_header(warnings)})
