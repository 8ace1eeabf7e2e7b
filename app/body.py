"""Reading and parsing request bodies: the content type, a budget of body bytes, the size limit
and shape bounds while streaming, JSON, scene validation.

The event loop only moves bytes here: the shape scan (app/json_bounds.py) of each batch runs in
a thread while the next batch arrives, and parsing and validation run off the loop
(app/validation.py).
"""
from __future__ import annotations

import asyncio
import json
import threading
from typing import Any, Optional

from fastapi import HTTPException, Request
from fastapi.exceptions import RequestValidationError
from pydantic import ValidationError

from renderer import admission
from renderer.limits import Limits
from renderer.scene import Scene

from . import metrics
from .error_format import readable_errors
from .json_bounds import ShapeRefused, ShapeScanner

# Bytes scanned per hop to the scan thread: large enough that a hop's cost (≈ 0.1 ms) is small
# beside the scan's (≈ 10 ms per MiB), small enough that a refusal comes soon after its bytes.
SCAN_BATCH = 1 << 20


class BodyBudget:
    """Request-body bytes held in memory at once, all requests of this process together.

    A body reserves its declared length before its first byte is read (a chunked body, its
    bytes as they arrive) and gives it back once it has been validated; a body that does not
    fit is answered 503 with Retry-After. The budget is what bounds concurrent large bodies.
    """

    def __init__(self, max_bytes: int):
        self.max_bytes = max_bytes
        self.held = 0
        self._lock = threading.Lock()

    def reserve(self, n: int) -> bool:
        with self._lock:
            if self.held + n > self.max_bytes:
                return False
            self.held += n
            return True

    def release(self, n: int) -> None:
        with self._lock:
            self.held -= n


def require_json(request: Request) -> None:
    """415 unless the request says its body is JSON (before a byte of the body is read).

    A missing Content-Type is refused too: a browser's cross-site `no-cors` form or fetch can
    only send text/plain, form or multipart bodies, so requiring JSON keeps other sites from
    making a visitor's browser trigger renders.
    """
    raw = request.headers.get("content-type")
    if raw is None:
        raise HTTPException(415, "the body must be JSON: send Content-Type: application/json")
    ctype = raw.split(";")[0].strip().lower()
    if ctype != "application/json" and not (ctype.startswith("application/") and ctype.endswith("+json")):
        raise HTTPException(415, f"the body must be JSON (Content-Type: application/json), not {ctype[:64]!r}")


class Body:
    """A request body read whole, with its reservation of the body budget (release it once used)."""

    def __init__(self, data: bytearray, budget: BodyBudget, reserved: int):
        self.data = data
        self._budget, self._reserved = budget, reserved

    def grow(self, chunk: bytes) -> bool:
        """Append a chunk of a body of unknown length, if the budget holds it too."""
        if not self._budget.reserve(len(chunk)):
            return False
        self._reserved += len(chunk)
        self.data += chunk
        return True

    def release(self) -> None:
        if self._reserved:
            self._budget.release(self._reserved)
            self._reserved = 0
        self.data = bytearray()


async def read_body(request: Request, max_bytes: int, timeout_s: Optional[float], budget: BodyBudget,
                    limits: Limits, retry_after_s: int, scan_pool) -> Body:
    """The body, refusing as early as its bytes allow.

    413 as soon as it passes `max_bytes` (uvicorn sets no limit); 503 with Retry-After when the
    body budget cannot hold it; 422 as soon as its shape passes a bound of the scene model
    (app/json_bounds.py); 408 when the client has not sent it all within `timeout_s`, so that
    slow senders cannot hold a connection and its buffers for ever. The early answers do not
    read the rest: the server discards it as it arrives, until the header timeout.
    """
    declared = request.headers.get("content-length")
    length = int(declared) if declared is not None and declared.isdigit() else None
    if length is not None and length > max_bytes:
        raise HTTPException(413, f"request body of {declared} bytes is over the limit of {max_bytes} bytes")

    def busy() -> HTTPException:
        metrics.REJECTED.labels("bodies").inc()
        return HTTPException(503, "the server holds as many request bodies as it may; retry shortly",
                             headers={"Retry-After": str(retry_after_s)})

    reserved = 0
    if length:
        if not budget.reserve(length):
            raise busy()
        reserved = length
    # Grown as the chunks arrive, never allocated whole: bytearray(n) zero-fills n bytes in one call
    # on the event loop (four 60 MB bodies arriving together: 170 ms), while growing by realloc
    # moves no bytes once the block is large (glibc remaps it).
    body = Body(bytearray(), budget, reserved)
    scanner = ShapeScanner(limits)
    loop = asyncio.get_running_loop()
    pending: Optional[asyncio.Future] = None
    batch: list[bytes] = []
    batched = size = 0

    async def scan(data: bytes) -> None:
        nonlocal pending
        if pending is not None:
            await pending
        pending = loop.run_in_executor(scan_pool, scanner.feed, data)

    try:
        # One deadline for the whole body (asyncio.timeout), not a wait_for per chunk:
        # wait_for wraps every chunk's read in a task of its own.
        async with asyncio.timeout(timeout_s):
            async for chunk in request.stream():
                if not chunk:
                    continue
                if size + len(chunk) > max_bytes:
                    raise HTTPException(413, f"request body is over the limit of {max_bytes} bytes",
                                        headers={"Connection": "close"})
                if length is None:
                    if not body.grow(chunk):
                        raise busy()
                else:           # reserved whole already; the server keeps a body to its Content-Length
                    body.data += chunk
                size += len(chunk)
                batch.append(chunk)
                batched += len(chunk)
                if batched >= SCAN_BATCH:
                    await scan(b"".join(batch))
                    batch, batched = [], 0
            await scan(b"".join(batch))
            await pending
    except TimeoutError:
        body.release()
        raise HTTPException(408, f"the request body did not arrive within {timeout_s:g} s",
                            headers={"Connection": "close"}) from None
    except ShapeRefused as exc:
        body.release()
        raise RequestValidationError([exc.error]) from None
    except BaseException:
        body.release()
        raise
    finally:
        if pending is not None and not pending.done():
            pending.cancel()    # an early answer: the batch in the scan thread no longer matters
    return body


def parse_json(raw: bytes | bytearray) -> Any:
    """The JSON value of a body whose shape passed the scan (off the event loop)."""
    if not raw or raw.isspace():      # isspace stops at the first other byte; strip would copy the body
        raise RequestValidationError([{"type": "missing", "loc": ("body",), "msg": "a JSON scene is required",
                                       "input": None}])
    try:
        return json.loads(raw)
    except RecursionError:
        raise RequestValidationError([{"type": "json_invalid", "loc": ("body",), "input": None,
                                       "msg": "invalid JSON: nested too deeply"}]) from None
    except ValueError as exc:
        raise RequestValidationError([{"type": "json_invalid", "loc": ("body",), "input": None,
                                       "msg": f"invalid JSON: {exc}"}]) from None


def validate_scene(data: Any, model: type = Scene, priced: Optional[list[float]] = None):
    """data validated as a Scene, or as `model` (a request model around one, app/probe_models.py);
    `priced` as renderer.admission.validate's."""
    try:
        return admission.validate(data, model, priced)
    except ValidationError as exc:
        raise RequestValidationError(readable_errors(exc, data, model)) from None
    except RecursionError:
        raise RequestValidationError([{"type": "json_invalid", "loc": ("body",), "input": None,
                                       "msg": "scene nested too deeply"}]) from None
