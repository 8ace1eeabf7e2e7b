"""The request's scene: its body read within the server's bounds and validated off the event loop."""
from __future__ import annotations

from typing import Optional

from fastapi import HTTPException, Request

from renderer.limits import get_limits
from renderer.memory import body_peak

from . import metrics
from .body import read_body, require_json
from .http_errors import unavailable
from .validation import INLINE_BYTES, Validated, ValidationBusy, ValidationTimeout, ValidatorFailed


async def validated_request(request: Request, settings, etag_salt: Optional[str] = None,
                            model: Optional[type] = None) -> Validated:
    """The request's scene (and its ETag under `etag_salt`), read and validated off the event loop;
    with `model`, the body is that request model around a scene (`Validated.request`)."""
    require_json(request)
    state = request.app.state
    validator = state.validator
    declared = request.headers.get("content-length")
    if declared is not None and declared.isdigit() and int(declared) > INLINE_BYTES:
        validator.pool.start()      # the workers fork while the body arrives
    # The body's peak reserved before a byte is read: its declared length, else the largest body.
    length = int(declared) if declared is not None and declared.isdigit() else settings.max_body_bytes
    if length > settings.max_body_bytes:
        return await _validated(request, settings, etag_salt, model)        # its 413 reserves nothing
    async with state.memory.hold(body_peak(length), settings.memory_wait_s, settings.retry_after_s,
                                 "this body", ("body",)):
        return await _validated(request, settings, etag_salt, model)


async def _validated(request: Request, settings, etag_salt: Optional[str], model: Optional[type]) -> Validated:
    state = request.app.state
    validator = state.validator
    body = await read_body(request, settings.max_body_bytes, settings.body_read_timeout_s, state.body_budget,
                           get_limits(), settings.retry_after_s, validator.scan_pool)
    try:
        return await validator.validate(body.data, etag_salt, model)
    except ValidationBusy as exc:
        metrics.REJECTED.labels("validation").inc()
        raise unavailable(exc, settings.retry_after_s) from None
    except ValidationTimeout as exc:
        raise HTTPException(504, str(exc)) from None
    except ValidatorFailed as exc:
        # A worker that died (killed for its memory, say) is the service's fault, not the input's,
        # and passes: 503 as for a renderer fault, never a 500 (the failure is logged in full).
        raise unavailable(exc, settings.retry_after_s) from None
    finally:
        body.release()
