"""Prometheus metrics (prometheus-client).

With several worker processes (`shaded serve --workers N`) the metrics are
shared through prometheus-client's multiprocess mode: `shaded serve` points
`PROMETHEUS_MULTIPROC_DIR` at a fresh directory before the workers start, and
/metrics then sums every worker's values.

The renderer's own counters (frames, cache hits, compiles, GL errors) are
snapshots the render thread takes after each job (`RenderThread.stats()`);
`RendererObserver` adds what changed since it last looked, so counters survive
a render thread being replaced.
"""
from __future__ import annotations

import os
import weakref

from prometheus_client import CONTENT_TYPE_LATEST, CollectorRegistry, Counter, Gauge, Histogram, generate_latest
from prometheus_client import multiprocess

_LATENCY = (0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0, 30.0)

REQUESTS = Counter("shaded_http_requests_total", "HTTP requests answered.", ["route", "method", "status"])
REQUEST_SECONDS = Histogram("shaded_http_request_duration_seconds", "Time to answer a request.", ["route"],
                            buckets=_LATENCY)
STAGE_SECONDS = Histogram("shaded_render_stage_seconds", "Time of each render stage (validate, queue, "
                          "geometry, shadow, draw, readback, encode).", ["stage"], buckets=_LATENCY)
QUEUE_DEPTH = Gauge("shaded_render_queue_depth", "Renders waiting in the queue.", multiprocess_mode="livesum")
QUEUE_REJECTED = Counter("shaded_render_queue_rejected_total", "Renders refused with 503 because the queue was full.")
RENDER_TIMEOUTS = Counter("shaded_render_timeouts_total", "Renders answered 504 for passing their time limit.")
RENDERS_DROPPED = Counter("shaded_renders_dropped_total", "Queued renders dropped before they started, never run: "
                          "the client disconnected (client_gone), the request was cancelled (cancelled), or "
                          "the time limit passed while it waited (timeout).", ["reason"])
for _reason in ("client_gone", "cancelled", "timeout"):     # each reason on /metrics from the start, at 0
    RENDERS_DROPPED.labels(_reason)
RENDER_FAILURES = Counter("shaded_render_failures_total", "Renders that failed inside the renderer (503).")
CACHE_EVENTS = Counter("shaded_cache_events_total", "Renderer cache lookups and evictions.", ["cache", "event"])
CACHE_SIZE = Gauge("shaded_cache_entries", "Entries held by a renderer cache.", ["cache"], multiprocess_mode="livesum")
CACHE_BYTES = Gauge("shaded_cache_bytes", "Bytes held by a renderer cache (CPU arrays and GPU memory; programs "
                    "estimated).", ["cache"], multiprocess_mode="livesum")
CACHE_BUDGET = Gauge("shaded_cache_budget_bytes", "Byte budget of a renderer cache.", ["cache"],
                     multiprocess_mode="livesum")
RENDERS = Counter("shaded_renders_total", "Frames the renderer drew (/readyz's 1×1 probe frames included).")
SHADER_COMPILES = Counter("shaded_shader_compiles_total", "Shader programs compiled.")
GL_ERRORS = Counter("shaded_gl_errors_total", "glGetError reports after a frame.", ["error"])
THREAD_EVENTS = Counter("shaded_render_thread_events_total",
                        "Render-thread faults and recoveries (hang, context_lost, died, recovered, recycled).",
                        ["event"])
REJECTED = Counter("shaded_rejected_total", "Requests refused with 503 before their work because something was "
                   "full: connections, bodies (the body budget), validation, encoder.", ["stage"])
RESULT_CACHE = Counter("shaded_result_cache_total", "Result-cache lookups (hit, miss) and 304s (not_modified).",
                       ["event"])


class RendererObserver:
    """Turns the render thread's cumulative counts (its `stats()` snapshots) into counter increments."""

    def __init__(self):
        self._seen: "weakref.WeakKeyDictionary[object, dict]" = weakref.WeakKeyDictionary()

    def _delta(self, owner, key: tuple, value: int) -> int:
        seen = self._seen.setdefault(owner, {})
        d = value - seen.get(key, 0)
        seen[key] = value
        return max(d, 0)

    def observe(self, thread) -> None:
        """Publish the counters of `thread` (a RenderThread, or None while it is being replaced)."""
        stats = thread.stats() if thread is not None else {}
        if "frames" not in stats:
            return      # its renderer is not made yet
        errors = stats.pop("gl_errors")
        for cache, st in stats.items():
            if not isinstance(st, dict):
                continue    # a total; every dict of Renderer.stats() is a cache's
            for event in ("hits", "misses", "evictions"):
                n = self._delta(thread, (cache, event), st[event])
                if n:
                    CACHE_EVENTS.labels(cache, event).inc(n)
            CACHE_SIZE.labels(cache).set(st["size"])
            CACHE_BYTES.labels(cache).set(st["bytes"])
            CACHE_BUDGET.labels(cache).set(st["budget"])
        for counter, key in ((RENDERS, "frames"), (SHADER_COMPILES, "compiles")):
            n = self._delta(thread, (key,), stats[key])
            if n:
                counter.inc(n)
        for err, count in errors.items():
            n = self._delta(thread, ("gl_error", err), count)
            if n:
                GL_ERRORS.labels(err).inc(n)


def exposition() -> tuple[bytes, str]:
    """The metrics text of this process, or of every worker in multiprocess mode."""
    if os.environ.get("PROMETHEUS_MULTIPROC_DIR"):
        registry = CollectorRegistry()
        multiprocess.MultiProcessCollector(registry)
        return generate_latest(registry), CONTENT_TYPE_LATEST
    from prometheus_client import REGISTRY
    return generate_latest(REGISTRY), CONTENT_TYPE_LATEST


def worker_exited() -> None:
    """Drop this process's live gauges (multiprocess mode) when it shuts down."""
    if os.environ.get("PROMETHEUS_MULTIPROC_DIR"):
        multiprocess.mark_process_dead(os.getpid())
