"""Memory admitted like time (app/memory_ledger.py, renderer/memory.py): one budget for the pod's processes."""
from __future__ import annotations

import multiprocessing as mp
import os
import signal
import time

import pytest
from fastapi.testclient import TestClient

from app.memory_ledger import Ledger, create_ledger, in_flight_budget
from app.settings import Settings
from renderer.memory import body_peak, render_peak
from renderer.scene import Scene


def _hold(path: str, n: int, ready) -> None:
    ledger = Ledger(1000, path)
    assert ledger.try_reserve(n)
    ready.set()
    time.sleep(60)          # until it is killed: no wait on a shared lock that its death would leave held


def test_processes_share_one_budget_and_a_dead_ones_reservations_go_with_it(tmp_path):
    path = create_ledger(str(tmp_path))
    ctx = mp.get_context("spawn")
    ready = ctx.Event()
    other = ctx.Process(target=_hold, args=(path, 600, ready))
    other.start()
    try:
        assert ready.wait(30)
        mine = Ledger(1000, path)
        assert mine.held() == 600
        assert not mine.try_reserve(500)          # 600 + 500 > 1000, held by another process
        assert mine.try_reserve(400)
        mine.release(400)
        os.kill(other.pid, signal.SIGKILL)        # killed holding its 600, never released
        other.join(10)
        assert mine.held() == 0 and mine.try_reserve(900)
        mine.close()
    finally:
        if other.is_alive():
            other.kill()
        other.join(10)


def test_a_ledger_of_its_own_is_removed_on_close_and_a_pods_is_kept(tmp_path, monkeypatch):
    monkeypatch.delenv("SHADED_MEMORY_LEDGER", raising=False)
    own = Ledger(1000)
    assert os.path.exists(own.path)
    own.close()
    assert not os.path.exists(own.path)          # no file left in /tmp per server started
    pod = create_ledger(str(tmp_path))
    shared = Ledger(1000, pod)
    shared.close()
    assert os.path.exists(pod)                   # the pod's file is its creator's (`shaded serve`) to remove


def test_the_budget_is_the_limit_less_the_workers_and_their_caches():
    s = Settings(workers=2, memory_limit_bytes=4 << 30)
    budget, terms = in_flight_budget(s)
    fixed = 2 * (terms["worker_baseline"] + terms["caches"]) + terms["validators"] * terms["validator_baseline"] \
        + terms["supervisor"] + terms["headroom"]
    assert budget == (4 << 30) - fixed and terms["caches"] == 896 << 20
    assert in_flight_budget(Settings(workers=8, memory_limit_bytes=1 << 30))[0] == 0


def test_estimates_grow_with_what_a_request_holds():
    small = Scene.model_validate({"width": 64, "height": 64, "objects": [{"shape": "sphere"}]})
    big = Scene.model_validate({"width": 4096, "height": 4096, "output": {"samples": 4},
                                "objects": [{"shape": "sphere", "segments": 2048, "rings": 512}]})
    assert render_peak(small) < 16 << 20 < render_peak(big)
    assert body_peak(16 << 20) > 13 * (16 << 20)


@pytest.mark.gl
def test_a_request_waits_for_memory_then_503_and_one_too_large_for_the_pod_is_422():
    settings = Settings(memory_limit_bytes=4 << 30, memory_wait_s=0.2, memory_headroom=0.0)
    from app.main import create_app

    with TestClient(create_app(settings)) as client:
        ledger = client.app.state.memory
        assert client.post("/render", json={"width": 32, "height": 32}).status_code == 200
        assert ledger.held() == 0                           # given back after the response
        hog = ledger.budget - (4 << 20)
        assert ledger.try_reserve(hog)                      # another worker's requests hold the rest
        try:
            r = client.post("/render", json={"width": 32, "height": 32})
            assert r.status_code == 503 and r.headers["retry-after"] == "1" and "MiB" in r.json()["detail"]
        finally:
            ledger.release(hog)
        assert client.post("/render", json={"width": 32, "height": 32}).status_code == 200
        huge = {"width": 4096, "height": 4096, "output": {"samples": 4}, "shading": "flat",
                "objects": [{"shape": "sphere", "segments": 2048, "rings": 900}]}
        small_pod = Settings(memory_limit_bytes=(2 << 30) + (1 << 29), memory_wait_s=0.2)
    with TestClient(create_app(small_pod)) as client:
        r = client.post("/render", json=huge)
        assert r.status_code == 422, r.text
        err = r.json()["detail"][0]
        assert err["type"] == "memory_too_large" and "this deployment admits at most" in err["msg"]
