"""A watchdog over the render thread: replace it when it hangs, dies or loses its context.

One `RenderSupervisor` per process holds the current `RenderThread`. Its
watchdog thread checks it every `check_interval_s`:

* busy on one job for longer than `hang_timeout_s`, dead, or `broken`
  (context lost, GL out of memory, a GL exception): the thread is abandoned
  (every job it held fails with `RenderThreadStopped`, so no caller is left
  waiting) and a new thread with a new context takes its place. `healthy`
  is False from the fault until the new context has rendered a probe frame.
* `max_renders` frames rendered: the thread is recycled. The new thread
  starts first; the old one finishes what it had queued, then releases its
  context, so nothing is dropped.

On Mesa llvmpipe every context of a process shares one rasterizer: a
replacement context draws nothing until a hung frame has drained (a 1×1
probe waited 7 s behind a 7 s frame), so its probe times out after
`PROBE_TIMEOUT_S` and it is abandoned too. With the service's default of
two, a worker whose frame truly hangs therefore recycles itself about ten
seconds after the hang is detected; a slow frame that ends within that
time leaves the replacement in service.

A hung thread cannot be killed in Python: it is left to finish on its own,
and when it does it releases its context. `abandoned` counts the abandoned
threads still alive (still holding a context), so it falls again as they
finish; `abandoned_total` counts every one. Once `max_abandoned` are alive
at the same time, `on_exhausted(reason)` is called (once): the service
recycles the worker process then, the only way to free a context whose
thread never returns.
"""
from __future__ import annotations

import collections
import concurrent.futures
import dataclasses
import threading
import time
from typing import Callable, Optional

from .pipeline import Renderer
from .scene import Scene
from .worker import QueueFull, RenderThread, RenderThreadStopped

__all__ = ["RenderSupervisor", "Fault", "QueueFull", "RenderThreadStopped"]

_PROBE = {"width": 1, "height": 1, "objects": [{"shape": "box"}]}
# Least time a new context's probe frame is given: it waits for any frame an abandoned thread
# is still rasterising (one rasterizer per process on llvmpipe).
PROBE_TIMEOUT_S = 10.0


@dataclasses.dataclass(frozen=True)
class Fault:
    """Why a render thread is replaced: `kind` (hang, context_lost, died) and the reason in words."""
    kind: str
    reason: str


class RenderSupervisor:
    def __init__(self, queue_size: int, hang_timeout_s: float, max_renders: int = 0,
                 renderer_factory: Callable[[], Renderer] = Renderer, check_interval_s: float = 0.05,
                 restart_backoff_s: float = 0.5, on_event: Optional[Callable[[str, str], None]] = None,
                 max_abandoned: int = 0, on_exhausted: Optional[Callable[[str], None]] = None):
        self.queue_size = queue_size
        self.hang_timeout_s = hang_timeout_s
        self.max_renders = max_renders
        self.renderer_factory = renderer_factory
        self.check_interval_s = check_interval_s
        self.restart_backoff_s = restart_backoff_s
        self._on_event = on_event or (lambda kind, detail: None)
        self._lock = threading.Lock()
        self._stopping = threading.Event()
        self.replacements: "collections.Counter[str]" = collections.Counter()
        self.max_abandoned = max_abandoned
        self._on_exhausted = on_exhausted
        self.exhausted: Optional[str] = None          # why on_exhausted was called, once it was
        self._abandoned: list[RenderThread] = []       # abandoned threads not yet seen to end
        self._abandoned_lock = threading.Lock()        # the watchdog and the retiring thread both add
        self.abandoned_total = 0
        self.last_fault: Optional[str] = None
        self._thread: Optional[RenderThread] = self._start()
        self._probe_scene = Scene.model_validate(_PROBE)
        self._watchdog = threading.Thread(target=self._watch, name="shaded-watchdog", daemon=True)
        self._watchdog.start()

    # ------------------------------------------------------------------ callers
    @property
    def thread(self) -> Optional[RenderThread]:
        """The current render thread; None while it is being replaced."""
        return self._thread

    @property
    def healthy(self) -> bool:
        t = self._thread
        return t is not None and t.alive and t.broken is None

    @property
    def fault(self) -> Optional[str]:
        """Why the renderer is not healthy now (or was last), None if it never failed."""
        t = self._thread
        fault = self._fault(t) if t is not None else None
        return fault.reason if fault is not None else self.last_fault

    @property
    def abandoned(self) -> int:
        """Abandoned render threads still alive, each holding its GL context until it returns."""
        with self._abandoned_lock:
            return sum(1 for t in self._abandoned if t.alive)

    @property
    def depth(self) -> int:
        t = self._thread
        return 0 if t is None else t.depth

    def call(self, fn) -> concurrent.futures.Future:
        with self._lock:  # serialised with the swap, so no job lands on a retired thread
            t = self._thread
            if t is None:
                raise RenderThreadStopped(f"the renderer is restarting ({self.last_fault})")
            return t.call(fn)

    def submit(self, scene: Scene) -> concurrent.futures.Future:
        return self.call(lambda r: r.render(scene))

    def close(self) -> None:
        self._stopping.set()
        self._watchdog.join(5.0)
        with self._lock:
            t, self._thread = self._thread, None
        if t is not None and not t.stop(timeout=self.hang_timeout_s):
            t.abandon("the service is shutting down")

    # ------------------------------------------------------------------ watchdog
    def _start(self) -> RenderThread:
        return RenderThread(queue_size=self.queue_size, renderer_factory=self.renderer_factory)

    def _fault(self, t: RenderThread) -> Optional[Fault]:
        if t.broken is not None:
            return Fault("context_lost", f"context lost: {t.broken}")
        if not t.alive:
            return Fault("died", "the render thread died")
        busy = t.busy_for()
        if busy > self.hang_timeout_s:
            return Fault("hang", f"a render hung for {busy:.1f} s (limit {self.hang_timeout_s:g} s)")
        return None

    def _watch(self) -> None:
        while not self._stopping.wait(self.check_interval_s):
            self._reap()
            t = self._thread
            if t is None:
                continue
            fault = self._fault(t)
            if fault is not None:
                self._replace(t, fault)
            elif self.max_renders and t.renders >= self.max_renders:
                self._recycle(t)

    def _abandon(self, t: RenderThread, reason: str) -> None:
        t.abandon(reason)
        if t.alive:
            with self._abandoned_lock:
                self._abandoned.append(t)
                self.abandoned_total += 1
            self._check_exhausted()

    def _reap(self) -> None:
        """Forget abandoned threads that have ended: their contexts are released."""
        with self._abandoned_lock:
            ended = [t for t in self._abandoned if not t.alive]
            for t in ended:
                self._abandoned.remove(t)
            left = len(self._abandoned)
        if ended and self.exhausted is not None and self._on_exhausted is None and left < self.max_abandoned:
            self.exhausted = None        # below the limit again, where nothing recycles the process
        for _ in ended:
            self._on_event("released", f"an abandoned render thread finished and released its context "
                                       f"({left} still running)")

    def _check_exhausted(self) -> None:
        alive = self.abandoned
        if self.max_abandoned and alive >= self.max_abandoned and self.exhausted is None:
            self.exhausted = (f"{alive} abandoned render threads are still running, holding their GL contexts "
                              f"(limit {self.max_abandoned})")
            self._on_event("exhausted", self.exhausted)
            if self._on_exhausted is not None:
                self._on_exhausted(self.exhausted)

    def _fresh_thread(self) -> Optional[RenderThread]:
        """A new render thread whose context has rendered the probe frame; None on failure."""
        try:
            t = self._start()
        except Exception as exc:  # context creation failed: stay unhealthy, retry after a pause
            self.last_fault = f"a new GL context failed: {exc}"
            self._on_event("restart_failed", self.last_fault)
            return None
        try:
            t.submit(self._probe_scene).result(timeout=max(self.hang_timeout_s, PROBE_TIMEOUT_S))
        except Exception as exc:  # the probe failed: this context is no better
            self.last_fault = f"the new GL context failed its probe render: {str(exc) or type(exc).__name__}"
            self._on_event("restart_failed", self.last_fault)
            self._abandon(t, self.last_fault)
            return None
        return t

    def _replace(self, old: RenderThread, fault: Fault) -> None:
        reason = self.last_fault = fault.reason
        with self._lock:
            self._thread = None
        self._abandon(old, f"the render thread was replaced: {reason}")
        self.replacements[fault.kind] += 1
        self._on_event(fault.kind, reason)
        while not self._stopping.is_set():
            new = self._fresh_thread()
            if new is not None:
                with self._lock:
                    self._thread = new
                self._on_event("recovered", reason)
                return
            time.sleep(self.restart_backoff_s)

    def _recycle(self, old: RenderThread) -> None:
        new = self._fresh_thread()
        if new is None:
            return  # keep the working thread; the next check tries again
        with self._lock:
            self._thread = new
        self.replacements["recycled"] += 1
        self._on_event("recycled", f"after {old.renders} renders")
        threading.Thread(target=self._retire, args=(old,), name="shaded-retire", daemon=True).start()

    def _retire(self, old: RenderThread) -> None:
        if not old.stop(timeout=self.hang_timeout_s):
            self._abandon(old, "the retired render thread did not finish its queue in time")
