"""The render thread: the one thread that owns the GL context.

Callers submit scenes and get `concurrent.futures.Future`s back; the queue
is bounded, and `submit` raises `QueueFull` instead of waiting when it is
full. Nothing here knows about HTTP.
"""
from __future__ import annotations

import concurrent.futures
import queue
import threading
from typing import Callable, Optional

from .pipeline import Frame, Renderer
from .scene import Scene


class QueueFull(RuntimeError):
    """The render queue is at capacity; try again later."""


class RenderThreadStopped(RuntimeError):
    """The render thread is not running (stopped, or its context failed)."""


_STOP = object()


class RenderThread:
    def __init__(self, queue_size: int = 16, renderer_factory: Callable[[], Renderer] = Renderer):
        self._queue: "queue.Queue" = queue.Queue(maxsize=queue_size)
        self._factory = renderer_factory
        self._ready = threading.Event()
        self._startup_error: Optional[BaseException] = None
        self.renderer: Optional[Renderer] = None
        self._thread = threading.Thread(target=self._run, name="shaded-render", daemon=True)
        self._thread.start()
        self._ready.wait()
        if self._startup_error is not None:
            raise self._startup_error

    def _run(self) -> None:
        try:
            self.renderer = self._factory()
        except BaseException as exc:  # reported to the constructor, which re-raises it
            self._startup_error = exc
            self._ready.set()
            return
        self._ready.set()
        while True:
            job = self._queue.get()
            if job is _STOP:
                break
            fn, fut = job
            if not fut.set_running_or_notify_cancel():
                continue
            try:
                fut.set_result(fn(self.renderer))
            except BaseException as exc:  # delivered to the caller through its future
                fut.set_exception(exc)
        self.renderer.release()
        self.renderer = None

    def stats(self) -> dict:
        """The renderer's cache and work counters (`Renderer.stats()`) plus the queue depth.

        The counters are plain ints that the render thread only ever
        increments, so reading them from another thread (a /metrics route)
        needs no GL and no lock; an empty dict before the renderer exists.
        """
        r = self.renderer
        return {**(r.stats() if r is not None else {}), "queue_depth": self.depth}

    @property
    def depth(self) -> int:
        """Jobs waiting in the queue."""
        return self._queue.qsize()

    def call(self, fn: Callable[[Renderer], object]) -> concurrent.futures.Future:
        """Run fn(renderer) on the render thread."""
        if not self._thread.is_alive():
            raise RenderThreadStopped("the render thread is not running")
        fut: concurrent.futures.Future = concurrent.futures.Future()
        try:
            self._queue.put_nowait((fn, fut))
        except queue.Full:
            raise QueueFull(f"the render queue is full ({self._queue.maxsize} waiting)") from None
        return fut

    def submit(self, scene: Scene) -> "concurrent.futures.Future[Frame]":
        return self.call(lambda r: r.render(scene))

    def stop(self, timeout: float = 10.0) -> None:
        if self._thread.is_alive():
            self._queue.put(_STOP)
            self._thread.join(timeout)


_default: Optional[RenderThread] = None
_default_lock = threading.Lock()


def default_thread() -> RenderThread:
    """The process-wide render thread of the library API, started on first use."""
    global _default
    with _default_lock:
        if _default is None:
            _default = RenderThread()
        return _default
