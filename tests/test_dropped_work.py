"""Queued renders whose clients have gone are dropped, never run (a cancelled request costs nothing).

Against real server processes: the render thread is kept busy with a slow
scene (a million-triangle sphere over a plane at 2048² and 8 samples,
under a PCF point light: seconds of shadow and shading work), small renders are queued behind it on raw sockets
that are then closed, and /metrics shows them dropped while the slow one still
draws, their slots free, and no frame rendered for them.
"""
from __future__ import annotations

import asyncio
import json
import threading
import time

import pytest

from app.render_queue import ClientGone, RenderQueue, RenderTimeout
from renderer.scene import Scene
from support.hostile_server import hostile_server, post
from support.metrics_text import metric
from support.raw_http import open_post as _open_render, scrape as _metrics
from support.serving import uvicorn_server, wait_for

pytestmark = pytest.mark.gl

# Seconds of work whether or not the sphere is cached (3-4 s here, priced 8 s, under the default
# limit): without the light and the plane a warm frame took 0.35 s and a cold one 1.5 s, too close
# to the 1 s limit of the timeout test for a render queued behind it to outwait it.
SLOW = {"width": 2048, "height": 2048, "output": {"samples": 8},
        "lights": [{"type": "point", "position": [2, 3, 4], "cast_shadows": True}],
        "shadows": {"filter": "pcf", "pcf_radius": 2},
        "objects": [{"shape": "sphere", "segments": 1024, "rings": 512},
                    {"shape": "plane", "size": [6, 6], "transform": {"translate": [0, -1.2, 0]}}]}
SMALL = {"width": 16, "height": 16, "objects": [{"shape": "box"}]}
QUEUED = 3


def _busy(url: str) -> tuple[threading.Thread, dict]:
    """POST the slow scene from a thread; return once the render thread has taken it."""
    before = metric(_metrics(url), "shaded_render_stage_seconds_count", stage="validate")
    answer: dict = {}
    t = threading.Thread(target=lambda: answer.update(a=post(url + "/render", json.dumps(SLOW))), daemon=True)
    t.start()
    # Validated, then queued at once and taken by the idle thread: the queue is empty again.
    wait_for(lambda: metric(_metrics(url), "shaded_render_stage_seconds_count", stage="validate") > before,
             "the slow scene's validation")
    wait_for(lambda: metric(_metrics(url), "shaded_render_queue_depth") == 0, "the slow render to start")
    return t, answer


def _drop_while_busy(url: str, path: str, body: dict) -> None:
    t, answer = _busy(url)
    text = _metrics(url)
    renders0 = metric(text, "shaded_renders_total")
    gone0 = metric(text, "shaded_renders_dropped_total", reason="client_gone")
    socks = [_open_render(url, path, body) for _ in range(QUEUED)]
    wait_for(lambda: metric(_metrics(url), "shaded_render_queue_depth") == QUEUED, "the renders to queue")
    for s in socks:
        s.close()
    text = wait_for(lambda: (lambda m: m if metric(m, "shaded_renders_dropped_total", reason="client_gone")
                             == gone0 + QUEUED else None)(_metrics(url)), "the queued renders to be dropped")
    # Dropped while the slow frame still draws, and their slots are free at once.
    assert t.is_alive(), "the slow render ended before the drops were seen: the test proves nothing"
    assert metric(text, "shaded_render_queue_depth") == 0
    t.join(120)
    assert answer["a"].status == 200
    time.sleep(0.5)     # time enough for any render left in the queue to run, were one left
    text = _metrics(url)
    assert metric(text, "shaded_renders_total") == renders0 + 1, "only the slow scene was rendered"
    assert metric(text, "shaded_renders_dropped_total", reason="client_gone") == gone0 + QUEUED
    assert metric(text, "shaded_http_requests_total", route=path, status="499") >= QUEUED


def test_shaded_serve_drops_queued_renders_of_clients_that_disconnect():
    with hostile_server() as srv:
        for path, body in (("/render", SMALL), ("/render/compare", SMALL),
                           ("/render/probe", {"scene": SMALL, "pixels": [[8, 8]]})):
            _drop_while_busy(srv.url, path, body)


def test_uvicorn_drops_queued_renders_of_clients_that_disconnect():
    with uvicorn_server() as url:
        _drop_while_busy(url, "/render", SMALL)


def test_a_render_still_queued_at_its_time_limit_is_dropped_and_says_so():
    with hostile_server(SHADED_RENDER_TIMEOUT_S="1", SHADED_MAX_RENDER_COST_S="15") as srv:
        t, answer = _busy(srv.url)
        renders0 = metric(_metrics(srv.url), "shaded_renders_total")
        late = post(srv.url + "/render", json.dumps(SMALL))
        assert late.status == 504
        timing = late.headers["server-timing"]
        assert 'dropped;desc="timeout"' in timing, timing
        queue_ms = float(timing.split("queue;dur=")[1].split(",")[0])
        assert queue_ms >= 1000.0
        t.join(120)
        assert answer["a"].status == 504        # it ran past the limit too: answered, never dropped
        assert "dropped" not in answer["a"].headers.get("server-timing", "")
        wait_for(lambda: metric(_metrics(srv.url), "shaded_renders_total") > renders0, "the slow render to end",
                 limit=120)
        time.sleep(0.5)     # time enough for the small render to run, were it left in the queue
        text = _metrics(srv.url)
        assert metric(text, "shaded_renders_dropped_total", reason="timeout") == 1
        assert metric(text, "shaded_renders_total") == renders0 + 1


def test_the_queue_drops_a_waiting_job_whose_client_is_gone_and_runs_the_next():
    """In process: a job blocked on an event holds the thread; the one behind it is dropped when `gone`
    returns, leaves the queue at once, and never runs; a later job runs."""
    async def scenario():
        queue = RenderQueue(queue_size=4, timeout_s=30.0)
        try:
            release, ran = threading.Event(), []
            hold = asyncio.ensure_future(queue.call(lambda r: release.wait(30)))
            await asyncio.sleep(0.1)
            left = asyncio.Event()
            waiting = asyncio.ensure_future(queue.call(lambda r: ran.append("dropped"), gone=left.wait))
            await asyncio.sleep(0.1)
            assert queue.depth == 1
            left.set()
            with pytest.raises(ClientGone) as gone:
                await waiting
            assert gone.value.queue_ms >= 100.0
            assert queue.depth == 0
            release.set()
            assert await hold is True
            scene = Scene.model_validate(SMALL)
            frame = await queue.render(scene, gone=asyncio.Event().wait)    # a client that stays
            assert frame.pixels.shape == (16, 16, 3)

            async def unwatchable():
                raise RuntimeError("the connection cannot be read")
            assert (await queue.render(scene, gone=unwatchable)).pixels.shape == (16, 16, 3)    # kept, logged
            assert ran == []
            with pytest.raises(RenderTimeout) as late:                     # running, not dropped
                await queue.call(lambda r: time.sleep(0.5), timeout_s=0.1)
            assert not late.value.dropped
        finally:
            queue.close()

    asyncio.run(scenario())
