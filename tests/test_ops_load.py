"""Load and soak against a real server with 2 workers on loopback; bounded in count and time.

* Load: 2 workers × (1 rendering + 2 queued) = capacity 6; 12 clients keep
  requests in flight for 30 s. Every response must be a 200 with a PNG of the
  right size or a 503 with Retry-After: none lost, none malformed. The p99
  latency of accepted renders is reported, not asserted.
* Soak: 2,000 renders in a row; the workers' resident memory after them is
  within 5% of what it was after a warm-up that filled the caches.
"""
from __future__ import annotations

import http.client
import io
import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from support.serving import free_port

from support.metrics_text import metric

pytestmark = pytest.mark.gl

ROOT = Path(__file__).resolve().parents[1]
WORKERS, QUEUE = 2, 2
CLIENTS = 2 * WORKERS * (QUEUE + 1)
LOAD_SECONDS = 30.0
SHAPES = ["sphere", "box", "torus", "cone", "cylinder", "plane"]


def _children(pid: int) -> list[int]:
    out = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text().split()
        out += [int(c) for c in text]
    return out + [g for c in out for g in _children(c)]


def _rss_kib(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


@pytest.fixture(scope="module")
def server():
    port = free_port()
    env = {**os.environ, "SHADED_PORT": str(port), "SHADED_WORKERS": str(WORKERS), "SHADED_QUEUE_SIZE": str(QUEUE),
           "SHADED_RETRY_AFTER_S": "1", "SHADED_LOG_LEVEL": "warning"}
    env.pop("PROMETHEUS_MULTIPROC_DIR", None)
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve"], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    ready = 0
    try:
        while ready < 6:  # several 200s in a row: both workers are up
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "server did not become ready"
            try:
                c = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
                c.request("GET", "/readyz")
                ready = ready + 1 if c.getresponse().status == 200 else 0
                c.close()
            except OSError:
                time.sleep(0.2)
        yield port, proc
    finally:
        proc.terminate()
        proc.wait(20)


def _scene(i: int) -> bytes:
    return json.dumps({"width": 48 + 4 * (i % 4), "height": 32,
                       "objects": [{"shape": SHAPES[i % len(SHAPES)]}]}).encode()


def _check(status: int, headers, body: bytes, i: int) -> None:
    if status == 200:
        assert headers.get("content-type") == "image/png", headers
        img = Image.open(io.BytesIO(body))
        img.load()
        assert img.size == (48 + 4 * (i % 4), 32)
    elif status == 503:
        assert int(headers.get("retry-after")) >= 1, headers
        assert json.loads(body)["detail"]
    else:
        raise AssertionError(f"unexpected {status}: {body[:200]!r}")


def test_twice_capacity_for_30_seconds(server, capsys):
    port, _ = server
    stop = time.monotonic() + LOAD_SECONDS
    results: list[tuple[int, float]] = []
    errors: list[str] = []
    sent = [0]
    lock = threading.Lock()

    def client(k: int):
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
        i = k
        while time.monotonic() < stop:
            with lock:
                sent[0] += 1
            t0 = time.perf_counter()
            try:
                conn.request("POST", "/render", body=_scene(i), headers={"Content-Type": "application/json"})
                r = conn.getresponse()
                body = r.read()
                _check(r.status, {k.lower(): v for k, v in r.getheaders()}, body, i)
                with lock:
                    results.append((r.status, time.perf_counter() - t0))
            except Exception as exc:  # every failure is reported with the test's result
                with lock:
                    errors.append(f"{type(exc).__name__}: {exc}")
                conn.close()
                conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
            i += CLIENTS
        conn.close()

    threads = [threading.Thread(target=client, args=(k,)) for k in range(CLIENTS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(LOAD_SECONDS + 90)
    assert not errors, errors[:5]
    assert len(results) == sent[0]
    ok = sorted(s for code, s in results if code == 200)
    busy = sum(1 for code, _ in results if code == 503)
    assert ok and busy, (len(ok), busy)
    p50, p99 = np.percentile(ok, 50) * 1e3, np.percentile(ok, 99) * 1e3
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    conn.request("GET", "/metrics")
    text = conn.getresponse().read().decode()
    conn.close()
    # Both workers' counts, summed through prometheus-client's multiprocess mode.
    assert metric(text, "shaded_http_requests_total", route="/render", status="200") >= len(ok)
    assert metric(text, "shaded_render_queue_rejected_total") >= busy
    with capsys.disabled():
        print(f"\nload: {CLIENTS} clients, {WORKERS} workers × queue {QUEUE}, {LOAD_SECONDS:g} s: "
              f"{len(results)} answered ({len(ok)} × 200, {busy} × 503), {len(ok) / LOAD_SECONDS:.0f} renders/s, "
              f"accepted p50 {p50:.1f} ms, p99 {p99:.1f} ms")


def test_2000_renders_keep_memory_flat(server, capsys):
    port, proc = server
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)

    def render(i: int) -> None:
        conn.request("POST", "/render", body=_scene(i), headers={"Content-Type": "application/json"})
        r = conn.getresponse()
        body = r.read()
        assert r.status == 200, body[:200]

    for i in range(300):  # warm-up: every shape and size once per worker, caches full
        render(i)
    pids = _children(proc.pid)
    before = sum(_rss_kib(p) for p in pids)
    for i in range(2000):
        render(i)
    after = sum(_rss_kib(p) for p in pids)
    conn.close()
    growth = (after - before) / before
    with capsys.disabled():
        print(f"\nsoak: 2000 renders, workers' RSS {before / 1024:.1f} MiB → {after / 1024:.1f} MiB "
              f"({growth * 100:+.2f}%)")
    assert growth < 0.05
