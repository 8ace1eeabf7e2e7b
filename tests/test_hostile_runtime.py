"""The renderer at run time under attack, against real `shaded serve` processes (one worker).

* Caches bounded by bytes: six distinct huge tessellations (each ≈ 0.5 GB
  of corners and buffers under flat shading) leave the geometry cache
  within its budget on /metrics and the server's memory bounded.
* Admission by cost: the scene that wedged the worker (16 shadow-casting
  point lights, PCF radius 16, 8 samples, 255 fine spheres) is refused
  within two seconds by a 422 that names its largest term at its field.
* Recovery: a render that hangs past the watchdog's limit is abandoned; its
  thread finishes, releases its context and /healthz stays or turns green;
  two alive at once make the worker recycle itself, and a fresh worker
  answers /healthz 200 again.
* The reference's deadline: /render/compare of 64×64 pixels over a mesh of
  identical triangles is refused in seconds (its hierarchy priced before
  tracing), and one past its time limit stops within a second of it.

The measured table is written to docs/results/hostile-runtime.json (the
documentation's operations page shows it).
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

from support.hostile_inputs import enormous, huge_sphere, identical
from support.hostile_server import _children, hostile_server, measure, post, request
from support.metrics_text import metric
from support.serving import wait_for

pytestmark = [pytest.mark.gl, pytest.mark.hostile]

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results" / "hostile-runtime.json"
MiB = 1 << 20
ROWS: list[dict] = []


@pytest.fixture(scope="module", autouse=True)
def table():
    yield
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps({
        "server": "shaded serve, one worker, default settings unless a row says otherwise",
        "bounds": "as each row's test states (tests/test_hostile_runtime.py)",
        "results": ROWS}, indent=1) + "\n")


def _row(m, name: str, **extra) -> dict:
    row = {**m.row(name), **extra}
    ROWS.append(row)
    return row


def _worker_pid(srv) -> int | None:
    """The uvicorn worker process under `shaded serve`'s supervisor."""
    for pid in _children(srv.pid):
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes()
        except OSError:
            continue
        if b"spawn_main" in cmd:
            return pid
    return None


def _metrics(srv) -> str:
    return request(srv.url + "/metrics", "GET", timeout=30).body.decode()


# ---------------------------------------------------------------------------- caches
def test_six_distinct_huge_tessellations_stay_within_the_geometry_budget():
    with hostile_server() as srv:
        budget = metric(_metrics(srv), "shaded_cache_budget_bytes", cache="geometry")
        assert budget == 256 * MiB
        base = srv.rss_mb()
        peaks = []
        for k in range(6):
            body = huge_sphere(300 + k)
            m = measure(srv, lambda: post(srv.url + "/render", body, timeout=120), healthz="working")
            assert m.result.status == 200, m.result.body[:300]
            # Uploads and draws are sliced (renderer/gpu/resources.py): the loop keeps answering.
            assert m.healthz_within_bound and not m.healthz_errors, m.row("sphere")
            peaks.append(m.rss_peak_mb)
            _row(m, f"flat sphere 4096 × {300 + k} ({2 * 4096 * (300 + k) / 1e6:.2f} M triangles), "
                    f"distinct #{k + 1}")
        held = metric(_metrics(srv), "shaded_cache_bytes", cache="geometry")
        after = srv.rss_mb()
        ROWS.append({"attack": "after the six: geometry cache bytes / budget", "status": None,
                     "seconds": None, "rss_growth_mb": round(after - base, 1), "worst_healthz_ms": None,
                     "cache_mb": round(held / MiB, 1), "budget_mb": budget / MiB})
        assert held <= budget
        # One such tessellation's working set is ≈ 0.9 GB while it is drawn; the driver keeps the
        # last drawn buffers until the next draw. Nothing accumulates: the count-bounded cache
        # held 0.8 GB per sphere (4.3 GB after eight).
        assert after - base < 256 + 900, (base, after)
        assert max(peaks) - base < 2000, peaks
        assert max(peaks[3:]) < max(peaks[:3]) + 300, peaks


# ---------------------------------------------------------------------------- cost admission
def test_the_enormous_scene_is_refused_fast_naming_its_largest_term():
    with hostile_server() as srv:
        body = enormous()
        m = measure(srv, lambda: post(srv.url + "/render", body, timeout=120))
        _row(m, "16 PCF point lights × 255 fine spheres × 8 samples", bound_s=2.0, bound_mb=150.0)
        assert m.result.status == 422, m.result.body[:500]
        (err,) = m.result.json()["detail"]
        assert err["loc"] == ["body", "shadows", "pcf_radius"] and err["type"] == "render_cost"
        assert "shadow lookups" in err["msg"] and "16 shadowed lights × 81 taps" in err["msg"]
        assert err["ctx"]["estimate_s"] > 10 * err["ctx"]["limit_s"]
        assert m.seconds < 2.0 and m.rss_growth_mb < 150, m.row("enormous")
        assert not m.healthz_errors and m.healthz_within_bound, m.row("enormous")
        # The render thread never saw it: the next render is answered at once.
        small = post(srv.url + "/render", json.dumps({"width": 16, "height": 16}), timeout=30)
        assert small.status == 200


# ---------------------------------------------------------------------------- recovery
def slow_scene(lights: int, side: int) -> str:
    """A legal render that takes seconds here: side² pixels under 81-tap PCF point lights."""
    return json.dumps({
        "width": side, "height": side, "camera": {"projection": "orthographic", "height": 2},
        "lights": [{"type": "point", "position": [0.1 * k - 0.5, 0.5, 3], "cast_shadows": True}
                   for k in range(lights)],
        "shadows": {"filter": "pcf", "pcf_radius": 4, "map_size": 512},
        "objects": [{"shape": "plane", "size": [4, 4], "transform": {"rotate": [90, 0, 0]}},
                    {"shape": "box", "size": [0.2, 0.2, 0.2], "transform": {"translate": [0, 0, 1]}}]})


# Admit the slow scenes (priced over the default limit) and call a second of rendering a hang.
HANG_ENV = {"SHADED_HANG_TIMEOUT_S": "1", "SHADED_MAX_RENDER_COST_S": "1000", "SHADED_RENDER_TIMEOUT_S": "60"}
SMALL = json.dumps({"width": 16, "height": 16})


def test_a_hung_render_is_replaced_and_its_context_freed_when_it_ends():
    # About 3 s: past the 1 s hang limit, within the replacement's probe time (renderer/supervisor.py).
    with hostile_server(**HANG_ENV) as srv:
        def attack():
            hung = post(srv.url + "/render", slow_scene(6, 1024), timeout=120)
            t0 = time.monotonic()
            wait_for(lambda: metric(_metrics(srv), "shaded_render_thread_events_total", event="released") >= 1,
                     "the abandoned thread's release", 60, interval=0.05)
            released = time.monotonic() - t0
            return hung, post(srv.url + "/render", SMALL, timeout=30), released
        m = measure(srv, attack, healthz=None)
        hung, after, released_after = m.result
        m.result = hung
        _row(m, "a render past hang_timeout_s (1 s) that ends: replaced in place, its context released",
             released_after_s=round(released_after, 1))
        assert hung.status == 503 and "replaced" in hung.json()["detail"], hung.body[:300]
        assert after.status == 200, "the replacement thread serves"
        assert not m.healthz_errors, m.healthz_errors      # one abandoned thread is below the limit of two
        text = _metrics(srv)
        assert metric(text, "shaded_render_thread_events_total", event="hang") == 1
        assert metric(text, "shaded_render_thread_events_total", event="recovered") == 1
        assert request(srv.url + "/healthz", "GET").status == 200
        assert "recycling this worker" not in srv.log()


def test_a_render_that_stays_hung_recycles_the_worker():
    # About 20 s: the replacement's probe cannot draw beside it (one llvmpipe rasterizer per
    # process) and is abandoned too; at two the worker exits and uvicorn's supervisor starts another.
    with hostile_server(**HANG_ENV) as srv:
        first = _worker_pid(srv)
        assert first is not None

        def attack():
            hung = post(srv.url + "/render", slow_scene(16, 1536), timeout=120)
            t0 = time.monotonic()
            pid = wait_for(lambda: (p := _worker_pid(srv)) not in (None, first) and p, "a new worker", 90, interval=0.05)
            wait_for(lambda: _ok(srv.url + "/healthz"), "/healthz green on the new worker", 90, interval=0.05)
            return hung, pid, time.monotonic() - t0
        m = measure(srv, attack, healthz_timeout=5.0, healthz=None)
        hung, pid, recovered_after = m.result
        m.result = hung
        _row(m, "a render that stays hung: the replacement cannot draw, the worker recycles itself",
             recovered_after_s=round(recovered_after, 1))
        assert hung.status == 503, hung.body[:300]
        assert pid != first and srv.proc.poll() is None
        assert post(srv.url + "/render", SMALL, timeout=60).status == 200
        log = srv.log()
        assert "recycling this worker process" in log and "failed its probe render" in log
        assert recovered_after < 30


def _ok(url: str) -> bool:
    try:
        return request(url, "GET", timeout=5).status == 200
    except OSError:
        return False


# ---------------------------------------------------------------------------- the reference's deadline
def test_compare_refuses_overlapping_triangles_in_seconds():
    with hostile_server() as srv:
        body = identical(300_000)
        m = measure(srv, lambda: post(srv.url + "/render/compare", body, timeout=300), healthz=None)
        _row(m, "/render/compare 64×64 of 300 k identical triangles", bound_s=15.0)
        assert m.result.status == 422, m.result.body[:300]
        (err,) = m.result.json()["detail"]
        assert err["type"] == "reference_too_costly" and err["loc"] == ["body", "objects", 0]
        assert m.seconds < 15.0


def test_compare_stops_within_a_second_of_its_time_limit():
    limit = 2.0
    with hostile_server(SHADED_REFERENCE_TIMEOUT_S=str(limit)) as srv:
        # What comes before the deadline starts: validating a body of the same size, which one
        # triangle over the reference's limit of 500 k answers with a 422 right after.
        t0 = time.perf_counter()
        over_limit = post(srv.url + "/render/compare", identical(500_001), timeout=120)
        validate = time.perf_counter() - t0
        assert over_limit.status == 422 and over_limit.json()["detail"][0]["type"] == "reference_too_large"
        body = identical(500_000)
        m = measure(srv, lambda: post(srv.url + "/render/compare", body, timeout=300), healthz=None)
        over = m.seconds - validate - limit
        _row(m, f"/render/compare 64×64 of 500 k identical triangles, reference_timeout_s {limit:g}",
             validate_s=round(validate, 2), past_limit_s=round(over, 2))
        assert m.result.status == 503 and "time limit of 2 s" in m.result.json()["detail"], m.result.body[:300]
        assert over < 1.0, m.row("deadline")
