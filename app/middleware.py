"""Request ids, access logs, request metrics and the HTTP details every response shares, as one pure ASGI middleware.

Besides ids, logs and metrics it:

- answers HEAD for every GET route (FastAPI routes only GET): the request is
  routed as GET and the body dropped, headers (Content-Length included) kept;
- answers a path with a trailing slash that only exists without one with a
  307 whose Location is relative (the router's own redirect builds an absolute
  URL from the Host header, so it is off: app/main.py);
- adds the headers every response carries: X-Content-Type-Options: nosniff,
  X-Frame-Options: DENY and Referrer-Policy: no-referrer (the playground's
  Content-Security-Policy is app/routes/playground.py's).

Metric labels never carry what a client sent: the method is one of METHODS or
"other", the route the matched route's path template or "unmatched".
"""
from __future__ import annotations

import logging
import re
import time
import uuid

from starlette.routing import Match

from .logs import request_id
from .metrics import REQUEST_SECONDS, REQUESTS

log = logging.getLogger("shaded.access")

_VALID_ID = re.compile(r"^[A-Za-z0-9._:-]{1,128}$")
METHODS = frozenset({"GET", "HEAD", "POST", "PUT", "DELETE", "PATCH", "OPTIONS"})
_COMMON_HEADERS = ((b"x-content-type-options", b"nosniff"), (b"x-frame-options", b"DENY"),
                   (b"referrer-policy", b"no-referrer"))


def method_label(method: str) -> str:
    return method if method in METHODS else "other"


def route_label(scope) -> str:
    """The matched route's path template (or a mount's path), never the request's own path."""
    route = scope.get("route")
    if route is not None and getattr(route, "path", None):
        return route.path
    if scope.get("endpoint") is not None and "app_root_path" in scope:
        # A mount (the playground's assets): the router set root_path to the mount's own path.
        return scope["root_path"][len(scope["app_root_path"]):] or "unmatched"
    return "unmatched"


def _slash_twin(scope) -> str | None:
    """The path without its trailing slash, where only that one names a route."""
    path = scope["path"]
    if path == "/" or not path.endswith("/"):
        return None
    app = scope.get("app")
    routes = getattr(getattr(app, "router", None), "routes", ())
    twin = dict(scope, path=path.rstrip("/") or "/")
    if any(r.matches(scope)[0] != Match.NONE for r in routes):
        return None
    return twin["path"] if any(r.matches(twin)[0] != Match.NONE for r in routes) else None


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
        method = scope["method"]
        head = method == "HEAD"
        inner = dict(scope, method="GET") if head else scope   # a copy: the server still sees HEAD

        async def send_with_id(message):
            if message["type"] == "http.response.start":
                status["code"] = message["status"]
                present = {k.lower() for k, _ in message.get("headers", [])}
                message["headers"] = (list(message.get("headers", [])) + [(b"x-request-id", rid.encode())]
                                      + [h for h in _COMMON_HEADERS if h[0] not in present])
            elif head and message["type"] == "http.response.body":
                message = {**message, "body": b""}
            await send(message)

        try:
            twin = _slash_twin(inner)
            if twin is not None:
                query = scope.get("query_string", b"")
                location = scope.get("root_path", "") + twin + (("?" + query.decode("latin-1")) if query else "")
                await send_with_id({"type": "http.response.start", "status": 307,
                                    "headers": [(b"location", location.encode("latin-1")), (b"content-length", b"0")]})
                await send_with_id({"type": "http.response.body", "body": b""})
            else:
                await self.app(inner, receive, send_with_id)
        finally:
            elapsed = time.perf_counter() - t0
            route = route_label(inner)
            code = str(status["code"] or 500)
            REQUESTS.labels(route, method_label(method), code).inc()
            REQUEST_SECONDS.labels(route).observe(elapsed)
            log.info("request", extra={"request_id": rid, "method": method[:32], "path": scope["path"],
                                       "route": route, "status": int(code), "duration_ms": round(elapsed * 1e3, 3)})
            request_id.reset(token)
