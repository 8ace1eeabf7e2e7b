"""`shaded serve`'s HTTP server: uvicorn with a connection protocol a hostile client cannot exhaust.

uvicorn's HTTP/1.1 protocol (h11) starts no timer when a connection opens, so a
client that connects and sends nothing, or sends a request head a byte at a
time, holds its socket for ever; enough of them exhaust the file descriptors,
after which every accept() fails and asyncio logs a traceback for each. Here:

- the open-file limit is raised to its hard limit at start, and connections
  are capped below it (`max_connections`): one past the cap gets a canned 503
  with Retry-After and is closed at once, before any parsing;
- from its start, and from the end of each response, a connection has
  `header_timeout_s` to send a complete request head (a body then has
  `body_read_timeout_s`, app/body.py); past it the connection is closed (a
  partial head first gets a 408);
- refusals and any accept() failure are logged as one line at most every
  LOG_EVERY_S seconds with their count, never a traceback each.
"""
from __future__ import annotations

import asyncio
import logging
import resource
import time
from typing import Optional

import h11
from uvicorn.protocols.http.h11_impl import H11Protocol

from . import metrics
from .settings import Settings, get_settings

log = logging.getLogger("shaded.server")

# File descriptors kept free of client connections: the GL driver, the log, the validation
# workers' pipes, the forkserver, eventfds of the thread pools (a worker uses about 60).
RESERVED_FDS = 256
LOG_EVERY_S = 10.0


def raise_open_file_limit() -> int:
    """Raise the soft RLIMIT_NOFILE to the hard limit; the soft limit now in force."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    target = hard if hard != resource.RLIM_INFINITY else max(soft, 1 << 20)
    if soft != resource.RLIM_INFINITY and soft < target:
        try:
            resource.setrlimit(resource.RLIMIT_NOFILE, (target, hard))
            soft = target
        except (ValueError, OSError) as exc:   # a container may forbid it: keep the soft limit
            log.warning(f"could not raise the open-file limit from {soft} to {target}: {exc}")
    return soft if soft != resource.RLIM_INFINITY else 1 << 20


def connection_cap(settings: Settings, open_file_limit: Optional[int] = None) -> int:
    """max_connections, kept RESERVED_FDS under the open-file limit."""
    limit = open_file_limit if open_file_limit is not None else resource.getrlimit(resource.RLIMIT_NOFILE)[0]
    if limit == resource.RLIM_INFINITY:
        return settings.max_connections
    return max(min(settings.max_connections, limit - RESERVED_FDS), 1)


class _Throttled:
    """One log line per LOG_EVERY_S seconds for an event that may happen thousands of times a second."""

    def __init__(self, what: str):
        self.what, self.count, self._last = what, 0, 0.0

    def __call__(self, detail: str) -> None:
        self.count += 1
        now = time.monotonic()
        if now - self._last >= LOG_EVERY_S:
            log.warning(f"{self.what}: {self.count} since the last report ({detail})")
            self._last, self.count = now, 0


class ShadedH11Protocol(H11Protocol):
    """uvicorn's h11 protocol with a connection cap and a request-head timeout."""

    _settings: Optional[Settings] = None
    _cap = 0
    _refusal = b""
    _refused_log = _Throttled("connections refused at the connection cap")
    _accept_log = _Throttled("accept() failed")

    @classmethod
    def _configure(cls) -> None:
        s = cls._settings = get_settings()
        cls._cap = connection_cap(s)
        text = b"the server has as many connections as it may; retry shortly\n"
        cls._refusal = (b"HTTP/1.1 503 Service Unavailable\r\nContent-Type: text/plain; charset=utf-8\r\n"
                        b"Content-Length: %d\r\nRetry-After: %d\r\nConnection: close\r\n\r\n%s"
                        % (len(text), s.retry_after_s, text))

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        if ShadedH11Protocol._settings is None:
            ShadedH11Protocol._configure()
            _quiet_accept_errors(self.loop)
        self._refused = False
        self._head_timer: Optional[asyncio.TimerHandle] = None
        self._awaited_after = None      # the cycle whose successor the head timer waits for

    def connection_made(self, transport) -> None:  # type: ignore[override]
        if len(self.connections) >= self._cap:
            # Before any state is made: the answer is canned and the socket closed at once.
            self._refused = True
            transport.write(self._refusal)
            transport.close()
            metrics.REJECTED.labels("connections").inc()
            self._refused_log(f"cap {self._cap}")
            return
        super().connection_made(transport)
        self._await_head()

    def connection_lost(self, exc) -> None:
        if self._refused:
            return
        self._stop_head_timer()
        super().connection_lost(exc)

    def data_received(self, data: bytes) -> None:
        if self._refused:
            return
        super().data_received(data)
        if self._head_timer is not None and self.cycle is not self._awaited_after:
            self._stop_head_timer()     # a new request head arrived whole

    def on_response_complete(self) -> None:
        before = self.cycle
        super().on_response_complete()
        if not self.transport.is_closing() and self.cycle is before:
            self._await_head()          # no pipelined request is under way: wait for the next head

    def _await_head(self) -> None:
        self._stop_head_timer()
        self._awaited_after = self.cycle
        self._head_timer = self.loop.call_later(self._settings.header_timeout_s, self._head_timed_out)

    def _stop_head_timer(self) -> None:
        if self._head_timer is not None:
            self._head_timer.cancel()
            self._head_timer = None

    def _head_timed_out(self) -> None:
        self._head_timer = None
        if self.transport.is_closing():
            return
        partial, _ = self.conn.trailing_data
        if partial and self.conn.their_state is h11.IDLE:
            self.transport.write(b"HTTP/1.1 408 Request Timeout\r\nContent-Length: 0\r\nConnection: close\r\n\r\n")
        self.transport.close()


def _quiet_accept_errors(loop: asyncio.AbstractEventLoop) -> None:
    """accept() failures (EMFILE and the like) as throttled one-liners; other loop errors as before."""
    previous = loop.get_exception_handler()

    def handler(loop, context):
        if str(context.get("message", "")).startswith("socket.accept() out of system resource"):
            exc = context.get("exception")
            ShadedH11Protocol._accept_log(type(exc).__name__ if exc else "no exception")
            return
        if previous is not None:
            previous(loop, context)
        else:
            loop.default_exception_handler(context)

    loop.set_exception_handler(handler)


# The protocol class `shaded serve` gives uvicorn (`uvicorn.Config(http=PROTOCOL)`), as a string so that
# spawned workers import it themselves.
PROTOCOL = "app.server:ShadedH11Protocol"


def prepare(settings: Settings) -> int:
    """Before the workers start: raise the open-file limit (they inherit it); the connection cap it allows."""
    limit = raise_open_file_limit()
    cap = connection_cap(settings, limit)
    if cap < settings.max_connections:
        log.warning(f"max_connections {settings.max_connections} lowered to {cap}: the open-file limit is {limit}")
    return cap
