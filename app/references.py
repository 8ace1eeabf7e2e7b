"""The exact reference renders of /render/compare and /render/probe: their bounds and their pool.

The reference runs in a small bounded thread pool (numpy releases the GIL in
its inner loops), so the event loop never waits on it. Scenes over its bounds
(rays, mesh triangles) get a 422 naming the field before any work; a full pool,
or a render past its time limit (checked within its inner loops), a 503 that
says which.
"""
from __future__ import annotations

import asyncio
import concurrent.futures
import math
import threading
from typing import Optional

from fastapi import HTTPException

from renderer.reference import CURVED, ReferenceTimeout, ReferenceTooCostly, tessellation_matters
from renderer.scene import Scene

from .settings import Settings


class ReferencePool:
    """A bounded pool: at most `workers` running and `queue_size` waiting."""

    def __init__(self, workers: int, queue_size: int):
        self.capacity = workers + queue_size
        self._executor = concurrent.futures.ThreadPoolExecutor(workers, thread_name_prefix="shaded-reference")
        self._lock = threading.Lock()
        self._inflight = 0

    async def run(self, fn, *args) -> Optional[object]:
        """fn(*args) in the pool; None when the pool is full."""
        with self._lock:
            if self._inflight >= self.capacity:
                return None
            self._inflight += 1
        try:
            return await asyncio.get_running_loop().run_in_executor(self._executor, fn, *args)
        finally:
            with self._lock:
                self._inflight -= 1

    def close(self) -> None:
        self._executor.shutdown(wait=False, cancel_futures=True)


def largest_fit(width: int, height: int, pixels: int) -> tuple[int, int]:
    """The largest width × height of about width:height's proportions holding at most `pixels` pixels (≥ 1 each)."""
    scale = math.sqrt(pixels / (width * height))
    w, h = max(1, math.floor(width * scale)), max(1, math.floor(height * scale))
    while w * h > pixels and (w > 1 or h > 1):     # rounding at the edge: shrink the longer side
        w, h = (w - 1, h) if w >= h else (w, h - 1)
    return w, h


class References:
    """The reference pool of one application (in `app.state` through the render service) and its bounds."""

    def __init__(self, settings: Settings):
        self.settings = settings
        self.pool = ReferencePool(settings.reference_workers, settings.reference_queue_size)

    def check_rays(self, scene: Scene, k: int) -> None:
        """422 when the scene's pixels × k² supersamples pass reference_max_rays: by how much, and in `ctx`
        the largest width × height of the scene's proportions that fits (`fit_width`, `fit_height`)."""
        w, h, per_pixel = scene.width, scene.height, k * k
        rays, limit = w * h * per_pixel, self.settings.reference_max_rays
        if rays > limit:
            ctx = {"limit": "reference_max_rays", "max_rays": limit, "rays": rays, "over": rays - limit,
                   "rays_per_pixel": per_pixel}
            fits = "no image fits at these samples"
            if limit >= per_pixel:
                ctx["fit_width"], ctx["fit_height"] = largest_fit(w, h, limit // per_pixel)
                fits = f"{ctx['fit_width']} × {ctx['fit_height']} fits"
            raise HTTPException(422, [{
                "type": "reference_too_large", "loc": ["body", "width"], "ctx": ctx,
                "msg": f"the reference renderer traces at most {limit} rays; this scene needs {w} × {h} pixels × "
                       f"{per_pixel} ray{'s' * (per_pixel > 1)} per pixel = {rays}, {rays - limit} over the limit; "
                       f"{fits}"}])

    def check_triangles(self, scene: Scene, loc: tuple = ("body",), polygons: bool = False) -> None:
        """422 when the triangles the reference traces pass reference_max_triangles: the meshes', and with
        `polygons` (the probe's surface, objects.prepare's "lecture") a flat or Gouraud primitive's
        polygons too; loc: where the scene is in the body."""
        limit = self.settings.reference_max_triangles
        tris = 0
        for i, obj in enumerate(scene.objects):
            if obj.shape == "mesh" or (polygons and scene.shading_of(obj) in ("flat", "gouraud")):
                tris += obj.triangle_count()
                if tris > limit:
                    raise HTTPException(422, [{
                        "type": "reference_too_large", "loc": [*loc, "objects", i],
                        "msg": f"the reference renderer traces at most {limit} mesh triangles; this scene has "
                               f"{tris} by this object"}])

    def traces_polygons(self, scene: Scene) -> bool:
        """Whether /render/compare adds the reference on the curved primitives' own polygons: where the
        scene has them and the meshes' and the polygons' triangles together are within the limit."""
        if not tessellation_matters(scene):
            return False
        tris = sum(o.triangle_count() for o in scene.objects if o.shape == "mesh" or o.shape in CURVED)
        return tris <= self.settings.reference_max_triangles

    async def run(self, hint: str, loc: tuple, fn, *args):
        """fn(*args) in the pool, its refusals as HTTP errors: 422 when the meshes are priced past the time
        limit (loc: where the scene is in the body), 503 past the time limit (`hint` says what to do) or
        when the pool is full."""
        try:
            out = await self.pool.run(fn, *args)
        except ReferenceTooCostly as exc:
            # Priced from the meshes' hierarchies before tracing (renderer/reference/deadline.py).
            raise HTTPException(422, [{"type": "reference_too_costly", "loc": [*loc, "objects", exc.index],
                                       "msg": str(exc)}]) from None
        except ReferenceTimeout:
            raise HTTPException(503, f"the reference render passed its time limit of "
                                     f"{self.settings.reference_timeout_s:g} s; {hint}") from None
        if out is None:
            raise HTTPException(503, "the reference renderer is busy (its queue is full)",
                                headers={"Retry-After": str(self.settings.retry_after_s)})
        return out

    def close(self) -> None:
        self.pool.close()
