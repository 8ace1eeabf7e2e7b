"""Reading and parsing request bodies: size limit while streaming, JSON, scene validation."""
from __future__ import annotations

import asyncio
import json
from typing import Any, Optional

from fastapi import HTTPException, Request
from fastapi.exceptions import RequestValidationError
from pydantic import ValidationError

from renderer.scene import Scene


async def read_body(request: Request, max_bytes: int, timeout_s: Optional[float] = None) -> bytes:
    """The body, refusing with 413 as soon as it passes `max_bytes` (uvicorn sets no limit).

    A client that has not sent the whole body within `timeout_s` gets a 408, so
    that slow senders cannot hold a connection and its buffers for ever.
    """
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > max_bytes:
        raise HTTPException(413, f"request body of {declared} bytes is over the limit of {max_bytes} bytes")
    # One deadline for the whole body (asyncio.timeout), not a wait_for per chunk:
    # wait_for wraps every chunk's read in a task of its own.
    chunks, size = [], 0
    try:
        async with asyncio.timeout(timeout_s):
            async for chunk in request.stream():
                size += len(chunk)
                if size > max_bytes:
                    raise HTTPException(413, f"request body is over the limit of {max_bytes} bytes",
                                        headers={"Connection": "close"})
                chunks.append(chunk)
    except TimeoutError:
        raise HTTPException(408, f"the request body did not arrive within {timeout_s:g} s",
                            headers={"Connection": "close"}) from None
    return b"".join(chunks)


def parse_json(request: Request, raw: bytes) -> Any:
    ctype = request.headers.get("content-type", "application/json").split(";")[0].strip().lower()
    if ctype not in ("application/json", "") and not ctype.endswith("+json"):
        raise HTTPException(415, f"the body must be JSON (Content-Type: application/json), not {ctype!r}")
    if not raw.strip():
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


# A 422 lists at most this many errors, then one item that counts the rest; no text in it is longer
# than MAX_ERROR_TEXT characters (a key of the body in `loc`, a message, a value of `ctx`).
MAX_ERRORS = 20
MAX_ERROR_TEXT = 1000
MAX_LOC_KEY = 64


def _cut(text: str, limit: int) -> str:
    return text if len(text) <= limit else text[:limit] + f"… ({len(text)} characters)"


def clean_errors(exc: ValidationError) -> list[dict]:
    """pydantic errors as JSON-safe dicts, `loc` prefixed with "body" as FastAPI does.

    Each item is {type, loc, msg, ctx?}. At most MAX_ERRORS are listed; when there were more, a last
    item of type `too_many_errors` (loc ["body"]) says how many were left out (`ctx.omitted`). `ctx`
    holds JSON scalars; its `error` (the exception a validator raised) is left out, as `msg` says it.
    """
    errors = exc.errors(include_url=False, include_input=False)
    out = []
    for e in errors[:MAX_ERRORS]:
        loc = tuple(_cut(p, MAX_LOC_KEY) if isinstance(p, str) else p for p in e["loc"])
        item = {"type": e["type"], "loc": ("body",) + loc, "msg": _cut(e["msg"], MAX_ERROR_TEXT)}
        ctx = {k: (v if isinstance(v, (int, float, bool)) or v is None else _cut(str(v), MAX_ERROR_TEXT))
               for k, v in e.get("ctx", {}).items() if k != "error"}
        if ctx:
            item["ctx"] = ctx
        out.append(item)
    if len(errors) > MAX_ERRORS:
        omitted = len(errors) - MAX_ERRORS
        out.append({"type": "too_many_errors", "loc": ("body",), "ctx": {"omitted": omitted},
                    "msg": f"{omitted} more error{'s' * (omitted > 1)} not listed (the first {MAX_ERRORS} are above)"})
    return out


def validate_scene(data: Any) -> Scene:
    try:
        return Scene.model_validate(data)
    except ValidationError as exc:
        raise RequestValidationError(clean_errors(exc)) from None
    except RecursionError:
        raise RequestValidationError([{"type": "json_invalid", "loc": ("body",), "input": None,
                                       "msg": "scene nested too deeply"}]) from None
