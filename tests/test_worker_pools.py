"""The worker pools' start: /readyz waits for their first workers, so no time limit is spent on the forkserver."""
from __future__ import annotations

import asyncio

import pytest

from app.validation import INLINE_BYTES
from app.workers import WorkerPool
from renderer.limits import Limits
from support.hostile_server import hostile_server, post, request


def test_a_pool_is_starting_until_its_first_worker_is_up():
    async def go():
        pool = WorkerPool("encode", "app.encoder:encode_job", 1, 1, 30.0, Limits())
        assert not pool.starting                     # not started: it starts at its first job
        pool.start()
        assert pool.starting
        for _ in range(600):
            if not pool.starting:
                break
            await asyncio.sleep(0.05)
        try:
            assert not pool.starting and len(pool._all) == 1
        finally:
            pool.close()
        assert not pool.starting                     # closed: nothing to wait for
    asyncio.run(go())


@pytest.mark.gl
def test_the_first_large_body_after_ready_is_validated_within_a_tight_limit():
    # 1 s to validate: a job that waited for the forkserver's imports (≈ 1-2 s here) would be a 504.
    with hostile_server(SHADED_VALIDATION_TIMEOUT_S="1") as srv:
        ready = request(srv.url + "/readyz", "GET")
        assert ready.status == 200, ready.body
        body = b'{"width": 8, "height": 8, "objects": [{"shape": "box"}]}' + b" " * (INLINE_BYTES + 1000)
        r = post(srv.url + "/render", body)
        assert r.status == 200, r.body[:300]
