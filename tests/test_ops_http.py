"""Operations over HTTP: ETags and the result cache, metrics, request ids and JSON logs, timeouts."""
from __future__ import annotations

import asyncio
import json
import logging
import re

import httpx
import pytest
from fastapi.testclient import TestClient

from app.logs import JsonFormatter
from app.main import create_app
from app.settings import Settings
from support.metrics_text import metric

pytestmark = pytest.mark.gl

SCENE = {"width": 24, "height": 16, "objects": [{"shape": "torus"}]}
SPELT_OUT = {"width": 24, "height": 16, "background": [0, 0, 0], "ambient": 0.2, "shading": "phong",
             "objects": [{"shape": "torus", "radius": 1, "tube": 0.25, "segments": 64}]}


def test_etag_is_canonical_and_if_none_match_is_304(client):
    a = client.post("/render", json=SCENE)
    b = client.post("/render", json=SPELT_OUT)
    assert a.status_code == b.status_code == 200
    etag = a.headers["etag"]
    assert re.fullmatch(r'"[0-9a-f]{32}"', etag)
    assert b.headers["etag"] == etag and a.content == b.content
    other = client.post("/render", json={**SCENE, "width": 25})
    assert other.headers["etag"] != etag
    r = client.post("/render", json=SCENE, headers={"If-None-Match": f'W/"nope", {etag}'})
    assert r.status_code == 304 and r.content == b"" and r.headers["etag"] == etag
    assert client.post("/render", json=SCENE, headers={"If-None-Match": '"nope"'}).status_code == 200


def test_result_cache_serves_repeats_and_stays_bounded():
    with TestClient(create_app(Settings(result_cache_bytes=4000))) as c:
        first = c.post("/render", json=SCENE)
        again = c.post("/render", json=SCENE)
        assert "x-cache" not in first.headers and again.headers["x-cache"] == "hit"
        assert again.content == first.content and again.headers["etag"] == first.headers["etag"]
        assert again.headers["x-render-features"] == first.headers["x-render-features"]
        cache = c.app.state.result_cache
        for w in range(30, 60):
            assert c.post("/render", json={**SCENE, "width": w}).status_code == 200
            assert cache.bytes <= 4000
        assert 0 < len(cache) < 30


def test_no_result_cache_by_default(client):
    client.post("/render", json=SCENE)
    assert "x-cache" not in client.post("/render", json=SCENE).headers
    assert len(client.app.state.result_cache) == 0


def test_metrics_count_requests_stages_and_caches(client):
    before = client.get("/metrics").text
    assert client.post("/render", json={**SCENE, "shading": "flat"}).status_code == 200
    assert client.post("/render", json={"width": 0}).status_code == 422
    r = client.get("/metrics")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/plain")
    after = r.text

    def grew(name, **labels):
        return metric(after, name, **labels) - metric(before, name, **labels)

    assert grew("shaded_http_requests_total", route="/render", method="POST", status="200") == 1
    assert grew("shaded_http_requests_total", route="/render", method="POST", status="422") == 1
    for stage in ("validate", "queue", "geometry", "draw", "readback", "encode"):
        assert grew("shaded_render_stage_seconds_count", stage=stage) == 1, stage
    assert grew("shaded_http_request_duration_seconds_count", route="/render") == 2
    lookups = sum(grew("shaded_cache_events_total", cache="programs", event=e) for e in ("hits", "misses"))
    assert lookups == 1
    assert grew("shaded_cache_events_total", cache="geometry", event="hits") + \
        grew("shaded_cache_events_total", cache="geometry", event="misses") == 1
    assert "shaded_render_queue_depth" in after and "shaded_shader_compiles_total" in after
    assert "shaded_gl_errors_total" in after


def test_request_id_is_echoed_or_made(client):
    r = client.get("/healthz", headers={"X-Request-ID": "abc-123.x"})
    assert r.headers["x-request-id"] == "abc-123.x"
    made = client.get("/healthz").headers["x-request-id"]
    assert re.fullmatch(r"[0-9a-f]{32}", made)
    hostile = client.get("/healthz", headers={"X-Request-ID": "a b\x7f" + "x" * 300})
    assert re.fullmatch(r"[0-9a-f]{32}", hostile.headers["x-request-id"])


def test_access_log_is_json_with_the_request_id(client, caplog):
    with caplog.at_level(logging.INFO, logger="shaded.access"):
        client.post("/render", json={"width": -3}, headers={"X-Request-ID": "log-me"})
    records = [r for r in caplog.records if r.name == "shaded.access"]
    line = json.loads(JsonFormatter().format(records[-1]))
    assert line["request_id"] == "log-me" and line["msg"] == "request"
    assert line["status"] == 422 and line["route"] == "/render" and line["method"] == "POST"
    assert isinstance(line["duration_ms"], float) and line["level"] == "info"


def test_slow_body_gets_408():
    app = create_app(Settings(body_read_timeout_s=0.3))

    async def run():
        async def trickle():
            yield b'{"width": 8,'
            await asyncio.sleep(2.0)
            yield b' "height": 8}'

        async with app.router.lifespan_context(app):
            transport = httpx.ASGITransport(app=app)
            async with httpx.AsyncClient(transport=transport, base_url="http://t") as c:
                return await c.post("/render", content=trickle(), headers={"content-type": "application/json"})

    r = asyncio.run(run())
    assert r.status_code == 408 and "within 0.3 s" in r.json()["detail"]


def test_every_setting_has_a_description_and_a_row_in_the_docs_table():
    # docs/operations.md's settings table is generated from Settings (docs/hooks/generated.py):
    # a setting without a description fails the docs build, and this test, by name.
    import importlib.util
    from pathlib import Path

    hook = Path(__file__).parents[1] / "docs" / "hooks" / "generated.py"
    spec = importlib.util.spec_from_file_location("docs_generated", hook)
    generated = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(generated)
    for name, field in Settings.model_fields.items():
        assert field.description, f"setting {name} has no description"
    rows = {env: default for env, default, _bounds, _meaning in generated.settings_rows()}
    for name, field in Settings.model_fields.items():
        env = "SHADED_" + name.upper()
        assert rows.get(env) == str(field.default), f"{env}: the docs table says {rows.get(env)}, the default is {field.default}"


@pytest.mark.parametrize("path", ["/healthz", "/readyz", "/metrics"])
def test_operations_endpoints_are_in_the_schema(client, path):
    assert path in client.get("/openapi.json").json()["paths"]


def test_a_failed_worker_is_a_503_never_a_500(monkeypatch):
    """A validation or encoder worker that dies (killed for its memory, say) is the service's fault:
    503 with Retry-After, like a renderer fault, and never a 5xx that says "internal error"."""
    from app.encoder import EncodeFailed
    from app.validation import ValidatorFailed

    with TestClient(create_app(Settings())) as c:
        async def fail_validation(*args, **kwargs):
            raise ValidatorFailed("the scene validator failed")

        monkeypatch.setattr(c.app.state.validator, "validate", fail_validation)
        r = c.post("/render", json={"width": 8, "height": 8})
        assert r.status_code == 503 and r.headers["retry-after"] and "validator failed" in r.json()["detail"]
        monkeypatch.undo()

        async def fail_encode(*args, **kwargs):
            raise EncodeFailed("the encoder failed")

        monkeypatch.setattr(c.app.state.render.encoder, "run", fail_encode)
        r = c.post("/render", json={"width": 8, "height": 8, "output": {"format": "webp"}})
        assert r.status_code == 503 and r.headers["retry-after"] and "encoder failed" in r.json()["detail"]
