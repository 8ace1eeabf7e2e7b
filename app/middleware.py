"""Request ids, access logs and request metrics, as one pure ASGI middleware."""
from __future__ import annotations

import logging
import re
import time
import uuid

from .logs import request_id
from .metrics import REQUEST_SECONDS, REQUESTS

log = logging.getLogger("shaded.access")

_VALID_ID = re.compile(r"^[A-Za-z0-9._:-]{1,128}$")


class RequestContext:
    """Accepts `X-Request-ID` (or makes one), echoes it, logs and counts every request."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        given = next((v.decode("latin-1") for k, v in scope["headers"] if k == b"x-request-id"), None)
        rid = given if given is not None and _VALID_ID.match(given) else uuid.uuid4().hex
        token = request_id.set(rid)
        status = {"code": 0}
        t0 = time.perf_counter()

        async def send_with_id(message):
            if message["type"] == "http.response.start":
                status["code"] = message["status"]
                message["headers"] = list(message.get("headers", [])) + [(b"x-request-id", rid.encode())]
            await send(message)

        try:
            await self.app(scope, receive, send_with_id)
        finally:
            elapsed = time.perf_counter() - t0
            route = getattr(scope.get("route"), "path", None) or "unmatched"
            code = str(status["code"] or 500)
            REQUESTS.labels(route, scope["method"], code).inc()
            REQUEST_SECONDS.labels(route).observe(elapsed)
            log.info("request", extra={"request_id": rid, "method": scope["method"], "path": scope["path"], "route": route,
                                       "status": int(code), "duration_ms": round(elapsed * 1e3, 3)})
            request_id.reset(token)
