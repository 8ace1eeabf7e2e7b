"""The render thread: the one thread that owns the GL context.

Callers submit scenes and get `concurrent.futures.Future`s back; the queue
is bounded, and `submit` raises `QueueFull` instead of waiting when it is
full. A future cancelled while its job waits drops the job: it leaves the
queue at once and never runs. Nothing here knows about HTTP.

A thread reports its own health for the watchdog (`renderer.supervisor`):
`busy_for()` says how long the current job has run (a hang), `broken` names
why its context can no longer be trusted (glGetError reported it lost or
out of memory, or a job raised `ContextLost`). `abandon()` fails every job it holds so that no caller waits on
a thread that will never answer.
"""
from __future__ import annotations

import collections
import concurrent.futures
import queue
import threading
import time
from typing import Callable, Optional

from .pipeline import Frame, Renderer
from .scene import Scene


class QueueFull(RuntimeError):
    """The render queue is at capacity; try again later."""


class RenderThreadStopped(RuntimeError):
    """The render thread is not running (stopped, replaced, or its context failed)."""


class ContextLost(RuntimeError):
    """The GL context stopped working; the thread that owns it must be replaced."""


_STOP = object()
# glGetError codes after which the context is not trusted with another frame.
_FATAL_GL_ERRORS = ("GL_CONTEXT_LOST", "GL_OUT_OF_MEMORY")


class RenderThread:
    def __init__(self, queue_size: int = 16, renderer_factory: Callable[[], Renderer] = Renderer,
                 name: str = "shaded-render"):
        self._queue: "queue.Queue" = queue.Queue(maxsize=queue_size)
        self._factory = renderer_factory
        self._ready = threading.Event()
        self._startup_error: Optional[BaseException] = None
        self._lock = threading.Lock()
        self._closed: Optional[str] = None      # why no more jobs are taken
        self._current: Optional[concurrent.futures.Future] = None
        self._busy_since: Optional[float] = None
        self.broken: Optional[str] = None
        self.renders = 0
        self.gl_errors: "collections.Counter[str]" = collections.Counter()
        self.renderer: Optional[Renderer] = None
        self._stats: dict = {}                  # the last snapshot of the counters, taken on this thread
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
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
        self._snapshot()
        self._ready.set()
        while True:
            job = self._queue.get()
            if job is _STOP:
                break
            fn, fut = job
            if not fut.set_running_or_notify_cancel():
                continue
            with self._lock:
                if self.broken is not None:  # never draw on a context that is not trusted
                    fut.set_exception(RenderThreadStopped(self._closed or f"the GL context failed: {self.broken}"))
                    continue
                self._current, self._busy_since = fut, time.monotonic()
            try:
                result = fn(self.renderer)
                self._check_gl()
            except BaseException as exc:  # delivered to the caller through its future
                if isinstance(exc, ContextLost):
                    self.broken = self.broken or f"{type(exc).__name__}: {exc}"
                self._snapshot()        # before the caller wakes, so that it sees this job counted
                self._finish(fut, exc=exc)
            else:
                self._snapshot()
                self._finish(fut, result=result)
            if self._closed is not None and self.broken is not None:
                break  # abandoned: the queue was failed already
        self._fail_queued(self._closed or "the render thread stopped")
        self.renderer.release()
        self.renderer = None

    def _check_gl(self) -> None:
        err = self.renderer.ctx.error
        if err != "GL_NO_ERROR":
            self.gl_errors[err] += 1
            if err in _FATAL_GL_ERRORS:
                raise ContextLost(f"the GL context reported {err}")

    def _finish(self, fut, result=None, exc=None) -> None:
        with self._lock:
            self._current, self._busy_since = None, None
            if fut.done():  # failed by abandon() while it ran
                return
            self.renders += 1
            if exc is None:
                fut.set_result(result)
            else:
                fut.set_exception(exc)

    def _fail_queued(self, reason: str) -> None:
        while True:
            try:
                job = self._queue.get_nowait()
            except queue.Empty:
                return
            if job is not _STOP and job[1].set_running_or_notify_cancel():
                job[1].set_exception(RenderThreadStopped(reason))

    def _snapshot(self) -> None:
        """Take the renderer's counters (`Renderer.stats()`) here, on the thread that changes them.

        The snapshot is a new dict swapped in whole, so another thread (a
        /metrics route) reads a consistent one without GL and without a lock.
        """
        self._stats = {**self.renderer.stats(), "gl_errors": dict(self.gl_errors)}

    def stats(self) -> dict:
        """The counters as of the last job (`Renderer.stats()`: totals, and each cache by its name),
        `gl_errors` (code → count) and the queue depth now; only the depth before the renderer exists."""
        return {**self._stats, "queue_depth": self.depth}

    @property
    def depth(self) -> int:
        """Jobs waiting in the queue."""
        return self._queue.qsize()

    @property
    def capacity(self) -> int:
        return self._queue.maxsize

    @property
    def alive(self) -> bool:
        return self._thread.is_alive()

    def busy_for(self) -> float:
        """Seconds the current job has run; 0 when idle."""
        since = self._busy_since
        return 0.0 if since is None else time.monotonic() - since

    def call(self, fn: Callable[[Renderer], object]) -> concurrent.futures.Future:
        """Run fn(renderer) on the render thread (also the hook tests use to inject faults)."""
        if self._closed is not None or not self._thread.is_alive():
            raise RenderThreadStopped(self._closed or "the render thread is not running")
        fut: concurrent.futures.Future = concurrent.futures.Future()
        job = (fn, fut)
        try:
            self._queue.put_nowait(job)
        except queue.Full:
            raise QueueFull(f"the render queue is full ({self._queue.maxsize} waiting)") from None
        fut.add_done_callback(lambda f: f.cancelled() and self._forget(job))
        return fut

    def _forget(self, job) -> None:
        """Take a cancelled job out of the queue, so that its slot is free before the thread reaches it.

        (The thread would skip it anyway: `set_running_or_notify_cancel` is False for it.)
        """
        q = self._queue
        with q.mutex:
            try:
                q.queue.remove(job)
            except ValueError:
                return      # taken by the thread already, which skips it
            q.not_full.notify()

    def submit(self, scene: Scene) -> "concurrent.futures.Future[Frame]":
        return self.call(lambda r: r.render(scene))

    def abandon(self, reason: str) -> None:
        """Give up on this thread: its running and queued jobs fail with RenderThreadStopped.

        A hung thread cannot be killed; it is left to finish (or not) on its
        own, and its late result is dropped. It releases its context if it
        ever returns.
        """
        with self._lock:
            self._closed = reason
            self.broken = self.broken or reason
            running = self._current
        if running is not None and not running.done():
            running.set_exception(RenderThreadStopped(reason))
        self._fail_queued(reason)
        try:
            self._queue.put_nowait(_STOP)
        except queue.Full:
            pass  # the loop also exits on `broken` once it is closed

    def stop(self, timeout: float = 10.0) -> bool:
        """Finish the queued jobs, then release the context; True once the thread has ended."""
        if self._thread.is_alive():
            with self._lock:
                self._closed = self._closed or "the render thread is shutting down"
            try:
                self._queue.put(_STOP, timeout=timeout)
            except queue.Full:
                return False
            self._thread.join(timeout)
        return not self._thread.is_alive()


_default: Optional[RenderThread] = None
_default_lock = threading.Lock()


def default_thread() -> RenderThread:
    """The process-wide render thread of the library API, started on first use."""
    global _default
    with _default_lock:
        if _default is None:
            _default = RenderThread()
        return _default
