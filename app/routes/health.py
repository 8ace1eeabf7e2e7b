"""Liveness and readiness."""
from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse

from renderer.scene import Scene

from ..deps import QueueDep, SettingsDep
from ..recycle import supervised
from ..render_queue import QueueFull, RenderFailed, RenderThreadStopped, RenderTimeout

router = APIRouter(tags=["operations"])

_PROBE = Scene.model_validate({"width": 1, "height": 1, "objects": [{"shape": "box"}]})
_NOT_READY = {503: {"description": "The renderer is restarting or its GL context does not render."}}


@router.get("/healthz", summary="Liveness: the process answers and is not holding too many hung render threads",
            responses={503: {"description": "Too many hung render threads are still running: under `shaded serve` "
                                            "the worker is recycling itself; elsewhere, restart this process."}})
async def healthz(queue: QueueDep, settings: SettingsDep):
    """200 while fewer than `max_abandoned_threads` abandoned render threads are alive.

    The count falls as hung threads finish and release their contexts, so a
    503 turns green again once they have; under `shaded serve` the worker
    recycles itself when the limit is reached (app/recycle.py).
    """
    sup = queue.supervisor
    abandoned = sup.abandoned
    if abandoned >= settings.max_abandoned_threads:
        action = "this worker is restarting" if sup.exhausted and supervised() else "restart this process"
        return JSONResponse({"status": "unhealthy", "abandoned": abandoned,
                             "reason": f"{abandoned} hung render threads are still running and hold their GL "
                                       f"contexts; {action}"}, status_code=503)
    return {"status": "ok"}


@router.get("/readyz", summary="Readiness: the render thread is up and a 1×1 render succeeds",
            responses=_NOT_READY)
async def readyz(queue: QueueDep):
    sup = queue.supervisor
    if not sup.healthy:
        return JSONResponse({"status": "not ready", "reason": sup.fault or "the renderer is starting"},
                            status_code=503, headers={"Retry-After": "1"})
    try:
        frame = await queue.render(_PROBE, timeout_s=10.0)
    except QueueFull:
        # Busy is not broken: the thread works, and a full queue already answers 503 on its own.
        return {"status": "ready", "queue": "full"}
    except (RenderThreadStopped, RenderFailed, RenderTimeout) as exc:
        return JSONResponse({"status": "not ready", "reason": str(exc)}, status_code=503,
                            headers={"Retry-After": "1"})
    thread = queue.thread
    dev = thread.renderer.device if thread is not None and thread.renderer is not None else None
    return {"status": "ready", "pixel": frame.pixels[0, 0].tolist(),
            "device": None if dev is None else {"renderer": dev.renderer, "version": dev.version,
                                                 "max_samples": dev.max_samples}}
