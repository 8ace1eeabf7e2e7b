"""POST /render/compare: the GPU render against the exact float64 reference.

The GPU render goes through the render queue like /render; the reference
runs in a small bounded thread pool (numpy releases the GIL in its inner
loops), so the event loop never waits on either. Scenes over the
reference's bounds get a 422 naming the field, as do scenes whose meshes
the reference prices past its time limit once their hierarchies are built
(overlapping triangles defeat them); a full reference pool, or a reference
render past its time limit (checked within its inner loops), a 503 that
says which.
"""
from __future__ import annotations

import asyncio
import base64
import concurrent.futures
import threading
import time

from fastapi import APIRouter, HTTPException, Request

from renderer.encode import encode_image
from renderer.reference import ReferenceTimeout, ReferenceTooCostly, render_reference
from renderer.reference.heatmap import difference_image
from renderer.reference.metrics import compare
from renderer.reference.shadows import casting_lights
from renderer.scene import Output, Scene

from .render import _SCENE_BODY, render_scene, scene_from_request
from ..deps import QueueDep, SettingsDep
from ..openapi_responses import BODY_RESPONSES

router = APIRouter(tags=["render"])

# Reference rays per pixel (a k×k grid) for the GPU's multisample counts.
SUPERSAMPLE = {1: 1, 2: 2, 4: 2, 8: 3}


class ReferencePool:
    """A bounded pool: at most `workers` running and `queue_size` waiting."""

    def __init__(self, workers: int, queue_size: int):
        self.capacity = workers + queue_size
        self._executor = concurrent.futures.ThreadPoolExecutor(workers, thread_name_prefix="shaded-reference")
        self._lock = threading.Lock()
        self._inflight = 0

    async def run(self, fn, *args):
        with self._lock:
            if self._inflight >= self.capacity:
                return None
            self._inflight += 1
        try:
            return await asyncio.get_running_loop().run_in_executor(self._executor, fn, *args)
        finally:
            with self._lock:
                self._inflight -= 1


_pools: dict[tuple, ReferencePool] = {}
_pools_lock = threading.Lock()


def reference_pool(settings) -> ReferencePool:
    key = (settings.reference_workers, settings.reference_queue_size)
    with _pools_lock:
        if key not in _pools:
            _pools[key] = ReferencePool(*key)
        return _pools[key]


def _too_big(scene: Scene, settings, k: int) -> None:
    rays = scene.width * scene.height * k * k
    if rays > settings.reference_max_rays:
        raise HTTPException(422, [{
            "type": "reference_too_large", "loc": ["body", "width"],
            "msg": f"the reference renderer traces at most {settings.reference_max_rays} rays; this scene needs "
                   f"{scene.width}×{scene.height} pixels × {k * k} samples = {rays} (make it smaller)"}])
    too_many_triangles(scene, settings)


def too_many_triangles(scene: Scene, settings, loc: tuple = ("body",)) -> None:
    """422 when the scene's meshes pass reference_max_triangles; loc: where the scene is in the body."""
    tris = 0
    for i, obj in enumerate(scene.objects):
        if obj.shape == "mesh":
            tris += obj.triangle_count()
            if tris > settings.reference_max_triangles:
                raise HTTPException(422, [{
                    "type": "reference_too_large", "loc": [*loc, "objects", i],
                    "msg": f"the reference renderer traces at most {settings.reference_max_triangles} mesh "
                           f"triangles; this scene has {tris} by this object"}])


async def run_reference(settings, hint: str, loc: tuple, fn, *args):
    """fn(*args) in the bounded reference pool, its refusals as HTTP errors: 422 when the meshes are priced
    past the time limit (loc: where the scene is in the body), 503 past the time limit (`hint` says what
    to do) or when the pool is full."""
    try:
        out = await reference_pool(settings).run(fn, *args)
    except ReferenceTooCostly as exc:
        # Priced from the meshes' hierarchies before tracing (renderer/reference/deadline.py).
        raise HTTPException(422, [{"type": "reference_too_costly", "loc": [*loc, "objects", exc.index],
                                   "msg": str(exc)}]) from None
    except ReferenceTimeout:
        raise HTTPException(503, f"the reference render passed its time limit of {settings.reference_timeout_s:g} s; "
                                 f"{hint}") from None
    if out is None:
        raise HTTPException(503, "the reference renderer is busy (its queue is full)",
                            headers={"Retry-After": str(settings.retry_after_s)})
    return out


def _data_uri(pixels) -> str:
    png = encode_image(pixels, Output())
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def _shadow_layer_scene(scene: Scene) -> Scene:
    out = scene.output.model_copy(update={"layer": "shadow", "samples": 1, "alpha": False})
    return scene.model_copy(update={"output": out})


@router.post("/render/compare", openapi_extra=_SCENE_BODY, summary="Compare the GPU render with the exact reference",
             responses={**BODY_RESPONSES,
                        422: {"description": "Invalid scene, too big for the reference renderer, or priced past "
                                             "its time limit once its meshes' hierarchies are built."},
                        503: {"description": "A queue is full, or the reference passed its time limit."},
                        504: {"description": "The GPU render passed its time limit."}})
async def render_compare(request: Request, queue: QueueDep, settings: SettingsDep) -> dict:
    """Render the scene on the GPU path and with the float64 reference; return both, the difference and metrics.

    Metrics are on the 0–1 scale (PSNR in dB): on all pixels and on the
    interior (silhouette, boundary and shadow-edge pixels masked).
    """
    scene, _ = await scene_from_request(request, settings)
    k = SUPERSAMPLE[scene.output.samples]
    _too_big(scene, settings, k)
    deadline = time.monotonic() + settings.reference_timeout_s

    async def reference():
        return await run_reference(settings, "compare a smaller scene", ("body",), render_reference, scene, k, deadline)

    async def gpu():
        frame, _ = await render_scene(queue, settings, scene)
        shadow = None
        if casting_lights(scene) and scene.objects:
            shadow_frame, _ = await render_scene(queue, settings, _shadow_layer_scene(scene))
            shadow = shadow_frame.pixels
        return frame, shadow

    (frame, shadow), ref = await asyncio.gather(gpu(), reference())
    result = compare(frame.pixels, ref, shadow)
    diff = difference_image(frame.pixels, ref.pixels)
    return {
        "render": {"ms": float(sum(frame.timings.values())), "image": _data_uri(frame.pixels)},
        "reference": {"ms": float(ref.ms), "image": _data_uri(ref.pixels)},
        "difference": {"image": _data_uri(diff), "max_error": result.max_error},
        "metrics": result.as_dict(),
        "features": frame.features,
    }
