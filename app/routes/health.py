"""Liveness and readiness."""
from __future__ import annotations

import asyncio

from fastapi import APIRouter
from fastapi.responses import JSONResponse

from renderer.scene import Scene

from ..deps import QueueDep

router = APIRouter(tags=["operations"])

_PROBE = Scene.model_validate({"width": 1, "height": 1, "objects": [{"shape": "box"}]})


@router.get("/healthz", summary="Liveness: the process answers")
async def healthz() -> dict:
    return {"status": "ok"}


@router.get("/readyz", summary="Readiness: a 1×1 render succeeds",
            responses={503: {"description": "The GL context does not render."}})
async def readyz(queue: QueueDep):
    try:
        frame = await queue.render(_PROBE, timeout_s=10.0)
    except (RuntimeError, asyncio.TimeoutError) as exc:
        return JSONResponse({"status": "not ready", "reason": str(exc)}, status_code=503)
    dev = queue.thread.renderer.device if queue.thread.renderer is not None else None
    return {"status": "ready", "pixel": frame.pixels[0, 0].tolist(),
            "device": None if dev is None else {"renderer": dev.renderer, "version": dev.version,
                                                 "max_samples": dev.max_samples}}
