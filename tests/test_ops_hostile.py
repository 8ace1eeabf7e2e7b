"""Hostile inputs: each is a 4xx with a message that says what was wrong, and the server goes on serving."""
from __future__ import annotations

import pytest

from app.settings import Settings
from support.hostile_inputs import corpus

pytestmark = pytest.mark.gl

SMALL = {"width": 8, "height": 8, "objects": [{"shape": "box"}]}
CASES = corpus(Settings().max_body_bytes)


@pytest.mark.parametrize("name,body,ctype,status,message,loc", CASES, ids=[c[0] for c in CASES])
def test_hostile_input_is_refused_clearly(client, name, body, ctype, status, message, loc):
    r = client.post("/render", content=body, headers={"content-type": ctype})
    assert r.status_code == status, r.text[:500]
    detail = r.json()["detail"]
    if status == 422:
        fragments = message if isinstance(message, tuple) else (message,)
        assert any(f in e["msg"] for e in detail for f in fragments), detail
        if loc is not None:
            assert any(tuple(e["loc"])[: len(loc)] == loc for e in detail), detail
    else:
        assert message in detail
    after = client.post("/render", json=SMALL)
    assert after.status_code == 200 and after.headers["content-type"] == "image/png"


def test_body_over_the_limit_while_streaming(client):
    """No Content-Length (chunked): the limit is enforced as the chunks arrive."""
    limit = Settings().max_body_bytes

    def chunks():
        for _ in range(limit // 2**20 + 8):
            yield b" " * 2**20

    r = client.post("/render", content=chunks(), headers={"content-type": "application/json"})
    assert r.status_code == 413 and "over the limit" in r.json()["detail"]
    assert client.post("/render", json=SMALL).status_code == 200
