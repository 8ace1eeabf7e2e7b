"""Liveness and readiness."""
from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse

from renderer.scene import Scene

from ..deps import RenderDep, SettingsDep
from ..recycle import supervised
from ..render_queue import QueueFull, RenderFailed, RenderThreadStopped, RenderTimeout

router = APIRouter(tags=["operations"])

_PROBE = Scene.model_validate({"width": 1, "height": 1, "objects": [{"shape": "box"}]})
_NOT_READY = {503: {"description": "The renderer is restarting or its GL context does not render."}}


@router.get("/healthz", summary="Liveness: the process answers and is not holding too many hung render threads",
            responses={503: {"description": "Too many hung render threads are still running: under `shaded serve` "
                                            "the worker is recycling itself; elsewhere, restart this process."}})
async def healthz(service: RenderDep, settings: SettingsDep):
    """200 while fewer than `max_abandoned_threads` abandoned render threads are alive.

    The count falls as hung threads finish and release their contexts, so a
    503 turns green again once they have; under `shaded serve` the worker
    recycles itself when the limit is reached (app/recycle.py).
    """
    queue = service.queue
    abandoned = queue.abandoned
    if abandoned >= settings.max_abandoned_threads:
        action = "this worker is restarting" if queue.exhausted and supervised() else "restart this process"
        return JSONResponse({"status": "unhealthy", "abandoned": abandoned,
                             "reason": f"{abandoned} hung render threads are still running and hold their GL "
                                       f"contexts; {action}"}, status_code=503)
    return {"status": "ok"}


def _starting_pools(request: Request) -> list[str]:
    """The worker pools (validation, encoding, animation) started with the server whose first worker is
    not up yet."""
    state = request.app.state
    pools = (state.validator.pool, state.render.encoder.pool, state.animation_encoder)
    return [pool.name for pool in pools if pool.starting]


@router.get("/readyz", summary="Readiness: the render thread and the worker pools are up and a 1×1 render succeeds",
            responses=_NOT_READY)
async def readyz(service: RenderDep, request: Request):
    queue = service.queue
    starting = _starting_pools(request)
    if starting:
        return JSONResponse({"status": "not ready", "reason": f"the {', '.join(starting)} workers are starting"},
                            status_code=503, headers={"Retry-After": "1"})
    if not queue.healthy:
        return JSONResponse({"status": "not ready", "reason": queue.fault or "the renderer is starting"},
                            status_code=503, headers={"Retry-After": "1"})
    try:
        frame = await queue.render(_PROBE, timeout_s=10.0)
    except QueueFull:
        # Busy is not broken: the thread works, and a full queue already answers 503 on its own.
        return {"status": "ready", "queue": "full"}
    except (RenderThreadStopped, RenderFailed, RenderTimeout) as exc:
        return JSONResponse({"status": "not ready", "reason": str(exc)}, status_code=503,
                            headers={"Retry-After": "1"})
    dev = queue.device()
    return {"status": "ready", "pixel": frame.pixels[0, 0].tolist(),
            "device": None if dev is None else {"renderer": dev.renderer, "version": dev.version,
                                                 "max_samples": dev.max_samples}}
