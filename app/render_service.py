"""The render service of one application: the render queue, the encoder and the reference pool.

`create_app`'s lifespan makes one and keeps it in `app.state.render`; routes
reach it through `deps.RenderDep`. `render` maps the queue's outcomes to HTTP
errors and returns one shape, `RenderOutcome`, whatever it is asked.

Given the request, `render` watches its connection while the render waits in
the queue: a client that disconnects (or half-closes) before its render
starts has it dropped, never run (app/render_queue.py); the request ends as
a 499 (logged and counted; the connection is gone, so nobody reads it). uvicorn
does not cancel a request's task when its client goes, so the watcher awaits
the ASGI `http.disconnect` message itself. A render still queued at its time
limit is dropped too, and its 504 says so: `Server-Timing: queue;dur=…,
dropped;desc="timeout"`.
"""
from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import time
from typing import AsyncIterator, Callable, Optional

from fastapi import HTTPException, Request

from renderer.memory import render_peak
from renderer.pipeline import Frame
from renderer.scene import Scene

from . import metrics
from .encoder import Encoder
from .http_errors import server_timing, unavailable
from .recycle import supervised
from .references import References
from .render_queue import ClientGone, QueueFull, RenderFailed, RenderQueue, RenderThreadStopped, RenderTimeout
from .settings import Settings


@dataclasses.dataclass(frozen=True)
class RenderOutcome:
    """A frame rendered through the queue.

    frame.pixels is (height, width, 3 or 4) uint8; queue_ms is the time it
    waited for the render thread; body and encode_ms are the encoded image
    and its encode time when the encode ran on the render thread (None and 0
    otherwise).
    """
    frame: Frame
    queue_ms: float
    body: Optional[bytes] = None
    encode_ms: float = 0.0


# The status of a request whose client disconnected before its render started (nginx's "client
# closed request"): the access log and shaded_http_requests_total show it; no client reads it.
CLIENT_GONE = 499


def dropped_timing(queue_ms: float, reason: str) -> str:
    """The Server-Timing of an answer whose render was dropped: how long it waited, and why it never ran."""
    return f'{server_timing({"queue": queue_ms})}, dropped;desc="{reason}"'


async def disconnected(request: Request) -> None:
    """Return once the client of `request` has disconnected.

    Called after the body has been read, so the ASGI server's next message
    is `http.disconnect` (uvicorn also sends it when the response is done).
    """
    while (await request.receive())["type"] != "http.disconnect":
        pass


# Set while a request holds its render's memory (RenderService.memory), so a render inside the block
# does not reserve it twice.
_memory_held: contextvars.ContextVar[bool] = contextvars.ContextVar("memory_held", default=False)


class RenderService:
    def __init__(self, settings: Settings):
        self.settings = settings
        self.queue = RenderQueue(settings.queue_size, settings.render_timeout_s, settings.hang_timeout_s,
                                 settings.max_renders_per_context, max_abandoned=settings.max_abandoned_threads)
        self.encoder = Encoder(settings.encoder_queue_size, settings.encode_timeout_s, settings.limits())
        self.references = References(settings)
        if supervised():    # `shaded serve`: the first slow encode finds its worker up
            self.encoder.pool.start()

    @contextlib.asynccontextmanager
    async def memory(self, request: Request, scene: Scene, what: str = "this scene's render") -> AsyncIterator[None]:
        """The render's estimated peak (renderer/memory.py) reserved in the pod's ledger for the block
        (app/memory_ledger.py): a route that encodes after the render holds it through the encode."""
        if _memory_held.get():
            yield
            return
        s = self.settings
        async with request.app.state.memory.hold(render_peak(scene), s.memory_wait_s, s.retry_after_s, what,
                                                 ("body",)):
            token = _memory_held.set(True)
            try:
                yield
            finally:
                _memory_held.reset(token)

    async def render(self, scene: Scene, encode: Optional[Callable[[Frame], bytes]] = None,
                     request: Optional[Request] = None) -> RenderOutcome:
        if request is None or _memory_held.get():
            return await self._render(scene, encode, request)
        async with self.memory(request, scene):
            return await self._render(scene, encode, request)

    async def _render(self, scene: Scene, encode: Optional[Callable[[Frame], bytes]] = None,
                      request: Optional[Request] = None) -> RenderOutcome:
        """Render on the render thread (and with `encode`, frame → bytes, encode there after the frame),
        mapping the queue's states to HTTP errors: 503 full or failed, 504 past the time limit, 499 when
        the client of `request` disconnected before the render started (it is dropped)."""
        retry_after_s = self.settings.retry_after_s
        gone = None if request is None else (lambda: disconnected(request))
        t0 = time.perf_counter()
        try:
            if encode is None:
                frame, body, encode_ms = await self.queue.render(scene, gone=gone), None, 0.0
            else:
                frame, body, encode_ms = await self.queue.render_encoded(scene, encode, gone=gone)
        except ClientGone as exc:
            raise HTTPException(CLIENT_GONE, str(exc),
                                headers={"Server-Timing": dropped_timing(exc.queue_ms, "client_gone")}) from None
        except QueueFull as exc:
            metrics.QUEUE_REJECTED.inc()
            raise unavailable(exc, retry_after_s) from None
        except RenderFailed as exc:
            metrics.RENDER_FAILURES.inc()
            raise unavailable(exc, retry_after_s) from None
        except RenderThreadStopped as exc:
            raise unavailable(exc, retry_after_s) from None
        except RenderTimeout as exc:
            metrics.RENDER_TIMEOUTS.inc()
            timing = dropped_timing(exc.queue_ms, "timeout") if exc.dropped else None
            raise HTTPException(504, str(exc), headers=timing and {"Server-Timing": timing}) from None
        wall = (time.perf_counter() - t0) * 1e3
        queue_ms = max(wall - sum(frame.timings.values()) - encode_ms, 0.0)
        for stage, ms in (("queue", queue_ms), *frame.timings.items()):
            metrics.STAGE_SECONDS.labels(stage).observe(ms / 1e3)
        return RenderOutcome(frame, queue_ms, body, encode_ms)

    def close(self) -> None:
        self.encoder.close()
        self.queue.close()
        self.references.close()
