"""The asyncio side of the render thread: await a frame without blocking the loop.

The render thread and its watchdog are `renderer.supervisor.RenderSupervisor`;
this wrapper adds the per-render time limit and turns the renderer's outcomes
into the exceptions the routes map to HTTP. The encode stage is app/encoder.py.

A job still waiting in the queue when nobody wants it any more is dropped: it
never runs (the render thread skips a cancelled future) and its slot is free
at once. That is so when the client has gone (`gone` returns: the route's
watcher saw the connection close), when the awaiting task is cancelled, and
when the time limit passes before the job started; each is counted on
`shaded_renders_dropped_total{reason}`.
"""
from __future__ import annotations

import asyncio
import logging
import time
from typing import Awaitable, Callable, Optional

from renderer.gpu.context import DeviceInfo
from renderer.pipeline import Frame, Renderer
from renderer.scene import Scene
from renderer.supervisor import RenderSupervisor
from renderer.worker import QueueFull, RenderThreadStopped

from . import metrics
from .priority import lower_rasteriser_threads
from .recycle import recycle_worker, supervised

__all__ = ["RenderQueue", "QueueFull", "RenderTimeout", "RenderThreadStopped", "RenderFailed", "ClientGone"]

log = logging.getLogger("shaded.render")


class RenderTimeout(RuntimeError):
    """A render passed its time limit: `queue_ms` waited, `dropped` when it had not started (so never ran)."""

    def __init__(self, msg: str, queue_ms: float, dropped: bool):
        super().__init__(msg)
        self.queue_ms, self.dropped = queue_ms, dropped


class ClientGone(RuntimeError):
    """The client disconnected while its render was still queued: the render was dropped after `queue_ms`."""

    def __init__(self, queue_ms: float):
        super().__init__("the client disconnected before its render started; the render was dropped")
        self.queue_ms = queue_ms


class RenderFailed(RuntimeError):
    """The renderer raised while drawing a valid scene (a GL fault, never the input's fault)."""


def _in_background(factory: Callable[[], Renderer]) -> Callable[[], Renderer]:
    """The factory, then the rasteriser threads its GL context started put below the event loop's
    priority (app/priority.py)."""
    def make() -> Renderer:
        renderer = factory()
        lower_rasteriser_threads()
        return renderer
    return make


class RenderQueue:
    def __init__(self, queue_size: int, timeout_s: float, hang_timeout_s: float = 60.0,
                 max_renders: int = 0, renderer_factory: Callable[[], Renderer] = Renderer,
                 max_abandoned: int = 0):
        self.timeout_s = timeout_s
        # Too many hung threads alive at once: the worker exits for its supervisor to replace (app/recycle.py).
        def exhausted(reason: str) -> None:
            recycle_worker(reason, grace_s=timeout_s + hang_timeout_s)
        self.supervisor = RenderSupervisor(queue_size, hang_timeout_s, max_renders,
                                           _in_background(renderer_factory),
                                           on_event=self._on_event, max_abandoned=max_abandoned,
                                           on_exhausted=exhausted if supervised() else None)
        self.observer = metrics.RendererObserver()
        dev = self.supervisor.thread.renderer.device
        self.device_tag = f"{dev.renderer} | {dev.version}"

    @staticmethod
    def _on_event(kind: str, detail: str) -> None:
        metrics.THREAD_EVENTS.labels(kind).inc()
        level = logging.INFO if kind in ("recovered", "recycled", "released") else logging.ERROR
        log.log(level, f"render thread {kind}: {detail}", extra={"event": kind})

    async def call(self, fn, timeout_s: Optional[float] = None,
                   gone: Optional[Callable[[], Awaitable[object]]] = None):
        """Run fn(renderer) on the render thread and await its result.

        `gone`, when given, is a coroutine function that returns once the
        client has disconnected: if it does while the job is still queued,
        the job is dropped and ClientGone raised (a job that has started is
        awaited as usual: a render cannot be stopped midway).
        """
        limit = timeout_s or self.timeout_s
        t0 = time.perf_counter()
        fut = self.supervisor.call(fn)
        metrics.QUEUE_DEPTH.set(self.supervisor.depth)
        result = asyncio.wrap_future(fut)
        watcher = asyncio.ensure_future(gone()) if gone is not None else None
        try:
            waiting = {result} if watcher is None else {result, watcher}
            done, _ = await asyncio.wait(waiting, timeout=limit, return_when=asyncio.FIRST_COMPLETED)
            if watcher is not None and watcher in done and result not in done:
                failed = watcher.exception()
                if failed is not None:      # the connection's state is unknown: the job is kept
                    log.error(f"the client's connection could not be watched: {failed!r}")
                elif self._drop(fut, "client_gone"):
                    raise ClientGone(self._since(t0))
                # Started already (its frame is wanted by nobody), or kept: awaited within the limit.
                left = max(limit - self._since(t0) / 1e3, 0.0)
                done, _ = await asyncio.wait({result}, timeout=left)
            if result in done:
                return result.result()
            dropped = self._drop(fut, "timeout")
            raise RenderTimeout(f"the render passed its time limit of {limit:g} s", self._since(t0), dropped)
        except asyncio.CancelledError:
            self._drop(fut, "cancelled")
            raise
        finally:
            if watcher is not None:
                watcher.cancel()
            result.cancel()     # nothing awaits it any more (a job still running ends unheard)
            self.publish_metrics()

    @staticmethod
    def _since(t0: float) -> float:
        return (time.perf_counter() - t0) * 1e3

    @staticmethod
    def _drop(fut, reason: str) -> bool:
        """Cancel the job if it has not started; True (and counted) when it is dropped so."""
        if fut.cancel():
            metrics.RENDERS_DROPPED.labels(reason).inc()
            return True
        return False

    async def render(self, scene: Scene, timeout_s: Optional[float] = None,
                     gone: Optional[Callable[[], Awaitable[object]]] = None) -> Frame:
        return await self._render(lambda r: r.render(scene), timeout_s, gone)

    async def render_encoded(self, scene: Scene, encode: Callable[[Frame], bytes],
                             timeout_s: Optional[float] = None,
                             gone: Optional[Callable[[], Awaitable[object]]] = None) -> tuple[Frame, bytes, float]:
        """Render, then encode on the render thread in the same job: (frame, body, encode ms).

        For small frames and fast encoders this is cheaper than a second
        thread hop to the encoder pool (one wake-up of the event loop, not two).
        """
        def job(r: Renderer):
            frame = r.render(scene)
            t0 = time.perf_counter()
            body = encode(frame)
            return frame, body, (time.perf_counter() - t0) * 1e3
        return await self._render(job, timeout_s, gone)

    async def _render(self, fn, timeout_s: Optional[float], gone):
        try:
            return await self.call(fn, timeout_s, gone)
        except (QueueFull, RenderThreadStopped, RenderTimeout, ClientGone):
            raise
        except Exception as exc:  # a fault of the renderer, logged in full and answered 503
            log.exception("render failed")
            raise RenderFailed(f"the renderer failed: {type(exc).__name__}: {exc}") from None

    def publish_metrics(self) -> None:
        """Set the queue depth and add the render thread's counters since the last look to /metrics."""
        metrics.QUEUE_DEPTH.set(self.supervisor.depth)
        self.observer.observe(self.supervisor.thread)

    @property
    def healthy(self) -> bool:
        """The render thread is up and its context trusted."""
        return self.supervisor.healthy

    @property
    def fault(self) -> Optional[str]:
        """Why the renderer is not healthy now (or was last); None if it never failed."""
        return self.supervisor.fault

    @property
    def abandoned(self) -> int:
        """Hung render threads still alive, each holding its GL context."""
        return self.supervisor.abandoned

    @property
    def exhausted(self) -> Optional[str]:
        """Why too many hung threads are alive, once they were; None otherwise."""
        return self.supervisor.exhausted

    def device(self) -> Optional[DeviceInfo]:
        """The current GL context's device (read when it was made); None while it is being replaced."""
        t = self.supervisor.thread
        r = t.renderer if t is not None else None
        return None if r is None else r.device

    @property
    def thread(self):
        return self.supervisor.thread

    @property
    def depth(self) -> int:
        return self.supervisor.depth

    def close(self) -> None:
        self.supervisor.close()
