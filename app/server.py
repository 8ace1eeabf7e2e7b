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
  LOG_EVERY_S seconds with their count, never a traceback each;
- the event loop sets up ACCEPT_BATCH new connections per turn and closes
  as many late ones (`ShadedEventLoop`, `_HeadDeadlines`), so that a storm
  of them (5,000 opened at once) does not stop it for hundreds of
  milliseconds.

`uvicorn app.main:app` serves the same application without these guards.
"""
from __future__ import annotations

import asyncio
import collections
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


class _HeadDeadlines:
    """The connections waiting for a request head, in deadline order, and one sweep that closes the late.

    Every connection waits the same header_timeout_s, so the order of arrival is the order of
    the deadlines (an OrderedDict; a connection that waits again moves to the end). One timer
    sweeps them, closing at most SWEEP_MAX per turn of the event loop: a storm of connections
    opened together is closed over several turns, with other work between, where one timer
    each would all fall due in the same turn.
    """

    SWEEP_MAX = 32

    def __init__(self, loop: asyncio.AbstractEventLoop, timeout_s: float):
        self._loop, self._timeout_s = loop, timeout_s
        self._due: "collections.OrderedDict[ShadedH11Protocol, float]" = collections.OrderedDict()
        self._sweep: Optional[asyncio.TimerHandle] = None

    def wait(self, proto: "ShadedH11Protocol") -> None:
        self._due[proto] = self._loop.time() + self._timeout_s
        self._due.move_to_end(proto)
        if self._sweep is None:
            self._sweep = self._loop.call_at(self._due[next(iter(self._due))], self._run)

    def done(self, proto: "ShadedH11Protocol") -> None:
        self._due.pop(proto, None)

    def _run(self) -> None:
        self._sweep = None
        now, closed = self._loop.time(), 0
        while self._due and closed < self.SWEEP_MAX:
            proto, deadline = next(iter(self._due.items()))
            if deadline > now:
                break
            del self._due[proto]
            proto.head_timed_out()
            closed += 1
        if self._due:
            first = self._due[next(iter(self._due))]
            # Still late ones: the next turn of the loop; else the next deadline (a little later,
            # so that one sweep takes the connections that arrived together).
            self._sweep = (self._loop.call_soon(self._run) if closed == self.SWEEP_MAX
                           else self._loop.call_at(first + 0.02, self._run))


class ShadedH11Protocol(H11Protocol):
    """uvicorn's h11 protocol with a connection cap and a request-head timeout."""

    _settings: Optional[Settings] = None
    _deadlines: Optional[_HeadDeadlines] = None
    _cap = 0
    _refusal = b""
    _refused_log = _Throttled("connections refused at the connection cap")
    _accept_log = _Throttled("accept() failed")

    @classmethod
    def _configure(cls, loop: asyncio.AbstractEventLoop) -> None:
        s = cls._settings = get_settings()
        cls._cap = connection_cap(s)
        cls._deadlines = _HeadDeadlines(loop, s.header_timeout_s)
        text = b"the server has as many connections as it may; retry shortly\n"
        cls._refusal = (b"HTTP/1.1 503 Service Unavailable\r\nContent-Type: text/plain; charset=utf-8\r\n"
                        b"Content-Length: %d\r\nRetry-After: %d\r\nConnection: close\r\n\r\n%s"
                        % (len(text), s.retry_after_s, text))
        _quiet_accept_errors(loop)

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        if ShadedH11Protocol._settings is None:
            ShadedH11Protocol._configure(self.loop)
        self._refused = False
        self._awaited_after = None      # the cycle whose successor a head is awaited after; False: none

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
        self._deadlines.done(self)
        super().connection_lost(exc)

    def data_received(self, data: bytes) -> None:
        if self._refused:
            return
        super().data_received(data)
        if self._awaited_after is not False and self.cycle is not self._awaited_after:
            self._awaited_after = False     # a new request head arrived whole
            self._deadlines.done(self)

    def on_response_complete(self) -> None:
        before = self.cycle
        super().on_response_complete()
        if not self.transport.is_closing() and self.cycle is before:
            self._await_head()          # no pipelined request is under way: wait for the next head

    def _await_head(self) -> None:
        self._awaited_after = self.cycle
        self._deadlines.wait(self)

    def head_timed_out(self) -> None:
        """No whole request head within header_timeout_s: a partial head gets a 408, then the connection closes."""
        self._awaited_after = False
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


class ShadedEventLoop(asyncio.SelectorEventLoop):
    """asyncio's selector loop, accepting at most ACCEPT_BATCH connections per turn of the loop.

    asyncio accepts as many connections per readiness of a listening socket as its listen
    backlog (uvicorn's 2048), and sets each one up on the loop (transport, protocol: about
    150 µs here), so a storm of new connections paused everything else for 300-500 ms. Here
    the kernel still queues the whole backlog, and the loop takes them ACCEPT_BATCH at a
    time, other work between. (`_accept_connection` is asyncio's, private but stable from
    3.8 to 3.13: its fifth argument is the batch.)
    """

    def _accept_connection(self, protocol_factory, sock, sslcontext=None, server=None, backlog=100, *rest):
        return super()._accept_connection(protocol_factory, sock, sslcontext, server, min(backlog, ACCEPT_BATCH),
                                          *rest)


# Connections set up per turn of the event loop: 32 × 150 µs keeps a storm's pause near 5 ms.
ACCEPT_BATCH = 32

# What `shaded serve` gives uvicorn (`uvicorn.Config(http=PROTOCOL, loop=LOOP)`), as strings so
# that spawned workers import them themselves.
PROTOCOL = "app.server:ShadedH11Protocol"
LOOP = "app.server:ShadedEventLoop"


def prepare(settings: Settings) -> int:
    """Before the workers start: raise the open-file limit (they inherit it); the connection cap it allows."""
    limit = raise_open_file_limit()
    cap = connection_cap(settings, limit)
    if cap < settings.max_connections:
        log.warning(f"max_connections {settings.max_connections} lowered to {cap}: the open-file limit is {limit}")
    return cap
