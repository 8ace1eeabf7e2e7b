"""Faults of the render thread: hangs, lost contexts, time limits, recycling.

Faults are injected through `RenderSupervisor.call`, which runs a function
on the render thread: one that blocks is a hang, one that raises
`ContextLost` is a lost context. The replacement context is held back by a
gate so that /readyz can be seen red before it turns green again.
"""
from __future__ import annotations

import concurrent.futures
import threading
import time

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings
from renderer.pipeline import Renderer
from renderer.worker import ContextLost

from support.metrics_text import metric
from support.serving import wait_for

pytestmark = pytest.mark.gl

SCENE = {"width": 16, "height": 16, "objects": [{"shape": "sphere", "segments": 8, "rings": 4}]}


def _app(**kw):
    return TestClient(create_app(Settings(**kw)))


def _gate_next_renderer(supervisor) -> threading.Event:
    """Make the next replacement context wait for the returned event."""
    gate = threading.Event()
    original = supervisor.renderer_factory

    def gated():
        gate.wait(30)
        supervisor.renderer_factory = original
        return original()

    supervisor.renderer_factory = gated
    return gate


def _in_flight(client, n):
    pool = concurrent.futures.ThreadPoolExecutor(n)
    return pool, [pool.submit(client.post, "/render", json=SCENE) for _ in range(n)]


@pytest.mark.parametrize("fault", ["hang", "context_lost"])
def test_watchdog_replaces_the_render_thread(fault):
    with _app(hang_timeout_s=0.5, queue_size=4) as client:
        sup = client.app.state.render.queue.supervisor
        assert client.get("/readyz").status_code == 200
        before = client.get("/metrics").text
        first = sup.thread
        gate = _gate_next_renderer(sup)
        release = threading.Event()
        blocker = threading.Event()

        def hang(r):
            blocker.set()
            release.wait(30)

        def lose_context(r):
            blocker.set()
            release.wait(30)  # hold the queue so that requests are in flight when the context goes
            raise ContextLost("injected: the context is gone")

        sup.call(hang if fault == "hang" else lose_context)
        blocker.wait(5)
        pool, futures = _in_flight(client, 3)
        wait_for(lambda: first.depth == 3, "three renders queued behind the fault", 20.0)
        if fault == "context_lost":
            release.set()
        replies = [f.result(timeout=30) for f in futures]
        pool.shutdown()
        for r in replies:
            assert r.status_code == 503, r.text
            assert r.headers["retry-after"] == "1"
            assert "replaced" in r.json()["detail"] or "GL context failed" in r.json()["detail"]
        red = client.get("/readyz")
        assert red.status_code == 503 and red.json()["status"] == "not ready"
        assert ("hung" if fault == "hang" else "context lost") in red.json()["reason"]
        assert client.post("/render", json=SCENE).status_code == 503
        gate.set()
        wait_for(lambda: client.get("/readyz").status_code == 200, "/readyz green again", 20.0)
        assert sup.thread is not first
        r = client.post("/render", json=SCENE)
        assert r.status_code == 200 and r.headers["content-type"] == "image/png"
        assert sup.replacements[fault] == 1
        after = client.get("/metrics").text
        for event in (fault, "recovered"):
            name = "shaded_render_thread_events_total"
            assert metric(after, name, event=event) - metric(before, name, event=event) == 1
        release.set()


def test_render_time_limit_is_504_and_the_thread_carries_on():
    with _app(render_timeout_s=0.3, hang_timeout_s=30) as client:
        sup = client.app.state.render.queue.supervisor
        release = threading.Event()
        sup.call(lambda r: release.wait(30))
        r = client.post("/render", json=SCENE)
        assert r.status_code == 504 and "time limit of 0.3 s" in r.json()["detail"]
        release.set()
        assert client.post("/render", json=SCENE).status_code == 200
        assert sup.replacements == {}


def test_hung_threads_fail_liveness():
    with _app(hang_timeout_s=0.3, max_abandoned_threads=1) as client:
        sup = client.app.state.render.queue.supervisor
        assert client.get("/healthz").status_code == 200
        release = threading.Event()
        sup.call(lambda r: release.wait(30))
        wait_for(lambda: sup.abandoned == 1, "the hung thread abandoned", 20.0)
        r = client.get("/healthz")
        assert r.status_code == 503 and "hung" in r.json()["reason"]
        wait_for(lambda: client.get("/readyz").status_code == 200, "a new render thread", 20.0)
        release.set()


def test_recycling_after_n_renders_drops_nothing():
    with _app(max_renders_per_context=5, queue_size=16) as client:
        sup = client.app.state.render.queue.supervisor
        threads = set()
        with concurrent.futures.ThreadPoolExecutor(4) as pool:
            for _ in range(5):
                replies = list(pool.map(lambda _: client.post("/render", json=SCENE), range(8)))
                assert [r.status_code for r in replies] == [200] * 8
                threads.add(id(sup.thread))
                time.sleep(0.2)
        assert sup.replacements["recycled"] >= 3
        assert len(threads) >= 3


def test_a_context_that_cannot_be_made_keeps_readiness_red():
    with _app(hang_timeout_s=0.3) as client:
        sup = client.app.state.render.queue.supervisor
        sup.restart_backoff_s = 0.05
        calls = {"n": 0}

        def failing():
            calls["n"] += 1
            if calls["n"] < 3:
                raise RuntimeError("injected: no EGL display")
            sup.renderer_factory = Renderer
            return Renderer()

        sup.renderer_factory = failing
        sup.call(lambda r: (_ for _ in ()).throw(ContextLost("injected")))
        wait_for(lambda: client.get("/readyz").status_code == 503, "/readyz red", 20.0)
        wait_for(lambda: client.get("/readyz").status_code == 200, "/readyz green", 20.0)
        assert calls["n"] == 3
        assert client.post("/render", json=SCENE).status_code == 200
