"""HTTP answers that several routes give alike."""
from __future__ import annotations

import json

from fastapi import HTTPException


def unavailable(exc: Exception, retry_after_s: int) -> HTTPException:
    """The 503 of something full or failed that the client may try again: its message and Retry-After."""
    return HTTPException(503, str(exc), headers={"Retry-After": str(retry_after_s)})


def server_timing(stages: dict[str, float]) -> str:
    """A Server-Timing header value: each stage's milliseconds as `name;dur=ms`."""
    return ", ".join(f"{k};dur={v:.3f}" for k, v in stages.items())


def warnings_header(warnings: list[str]) -> dict[str, str]:
    """X-Render-Warnings: a JSON list of what the scene asks for that the image does not show
    (renderer/warnings.py), ASCII-escaped as a header must be; nothing when there is none."""
    return {"X-Render-Warnings": json.dumps(warnings)} if warnings else {}
