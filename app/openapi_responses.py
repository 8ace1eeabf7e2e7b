"""OpenAPI response entries that every route taking a JSON body shares (written once)."""
from __future__ import annotations

BODY_RESPONSES = {
    408: {"description": "The client did not send the whole body within the read timeout."},
    413: {"description": "The request body is over the limit."},
    415: {"description": "The body is not JSON (`Content-Type: application/json` is required)."},
}

# The routes that watch their client while its render is queued (app/render_service.py).
CLIENT_GONE_RESPONSE = {
    499: {"description": "The client disconnected before its render started: the render was dropped, never run, "
                         "and counted on `shaded_renders_dropped_total`. The connection is gone, so the answer "
                         "is not read; it is logged and counted as a 499."},
}

# The request body of the routes that take a bare scene (/render, /render/compare).
SCENE_BODY = {
    "requestBody": {
        "required": True,
        "description": "The scene (see the Scene schema; every field has a default).",
        "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Scene"},
                                          "example": {"objects": [{"shape": "sphere"}]}}},
    }
}
