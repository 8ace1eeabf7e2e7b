"""The renderer's runtime bounds: caches in bytes, admission by cost, recovery, the reference's deadline.

Faults are injected as in tests/test_ops_faults.py: a function run on the
render thread through `RenderSupervisor.call` that blocks is a hang.
"""
from __future__ import annotations

import dataclasses
import json
import threading
import time
import typing
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient
from pydantic import ValidationError

from app.main import create_app
from app.settings import Settings
from renderer import admission, cost
from renderer.gpu.cache import LRU
from renderer.limits import get_limits, set_limits
from renderer.pipeline import Renderer
from renderer.reference import ReferenceTimeout, ReferenceTooCostly, render_reference
from renderer.reference import deadline as ref_deadline
from renderer.reference.mesh import TriangleMesh
from renderer.scene import Scene
from renderer.supervisor import RenderSupervisor
from support.hostile_inputs import box_grid

from support.metrics_text import metric
from support.serving import wait_for

pytestmark = pytest.mark.gl

ROOT = Path(__file__).resolve().parents[1]
MiB = 1 << 20


def enormous(n: int = 255, lights: int = 16) -> dict:
    """The issue's wedging scene: shadow-casting point lights, PCF radius 16, 8 samples, fine spheres."""
    objs = [{"shape": "sphere", "segments": 128, "rings": 61, "radius": 0.3,
             "transform": {"translate": [(i % 16) * 0.5 - 4, ((i // 16) % 16) * 0.5 - 4, -(i % 5) * 0.3]}}
            for i in range(n)]
    return {"lights": [{"type": "point", "position": [(k % 4) * 3 - 4.5, 6, (k // 4) * 3 - 4.5],
                        "cast_shadows": True} for k in range(lights)],
            "objects": objs, "shadows": {"filter": "pcf", "pcf_radius": 16}, "output": {"samples": 8}}


# ---------------------------------------------------------------------------- the LRU
class Value:
    def __init__(self, nbytes: int):
        self.nbytes = nbytes
        self.released = False

    def release(self):
        self.released = True


def _lru(capacity=8, max_bytes=100) -> LRU:
    return LRU(capacity, lambda v: v.release(), max_bytes, size_of=lambda v: v.nbytes)


def test_lru_evicts_least_recently_used_to_its_byte_budget():
    c = _lru()
    a, b, d = Value(40), Value(40), Value(40)
    c.get("a", lambda: a)
    c.get("b", lambda: b)
    c.end_frame()
    c.get("a", lambda: None)             # a is now the most recent
    c.end_frame()
    c.get("d", lambda: d)                # 120 bytes: b, the least recent, goes at once
    assert b.released and not a.released and not d.released
    assert c.keys() == ["a", "d"] and c.bytes == 80 and c.evictions == 1
    c.end_frame()
    assert c.stats() == {"size": 2, "bytes": 80, "budget": 100, "hits": 1, "misses": 3, "evictions": 1}


def test_values_of_the_frame_are_pinned_until_it_ends():
    c = _lru(max_bytes=100)
    values = [Value(60) for _ in range(3)]
    for i, v in enumerate(values):
        c.get(i, lambda v=v: v)
    # 180 bytes over a budget of 100, but every value is still in use by the frame.
    assert not any(v.released for v in values) and c.bytes == 180
    c.end_frame()
    assert [v.released for v in values] == [True, True, False] and c.bytes == 60


def test_a_value_larger_than_the_budget_serves_its_frame_and_is_not_kept():
    c = _lru(max_bytes=100)
    small, huge = Value(10), Value(500)
    c.get("small", lambda: small)
    c.end_frame()
    got = c.get("huge", lambda: huge)
    assert got is huge and not huge.released
    c.end_frame()
    assert huge.released and not small.released and c.keys() == ["small"] and c.oversized == 1


def test_values_are_measured_again_when_the_frame_ends():
    c = _lru(max_bytes=100)
    v = Value(10)
    c.get("v", lambda: v)
    v.nbytes = 70                        # uploads made while the frame used it
    c.end_frame()
    assert c.bytes == 70


def test_clear_releases_everything():
    c = _lru()
    values = [Value(1) for _ in range(3)]
    for i, v in enumerate(values):
        c.get(i, lambda v=v: v)
    c.clear()
    assert all(v.released for v in values) and c.bytes == 0 and len(c) == 0


# ---------------------------------------------------------------------------- renderer caches
def _sphere(rings: int, shading: str = "flat") -> Scene:
    return Scene.model_validate({"width": 32, "height": 32, "shading": shading,
                                 "objects": [{"shape": "sphere", "segments": 512, "rings": rings}]})


def test_geometry_cache_is_bounded_in_bytes_and_counts_cpu_and_gpu():
    budget = 24 * MiB
    r = Renderer(budgets=dataclasses.replace(get_limits(), geometry_cache_bytes=budget))
    try:
        frame = r.render(_sphere(64))
        geo = next(r.geometry.values())
        s = geo.surface
        cpu = sum(a.nbytes for a in (s.positions, s.normals, s.uvs, s.faces, s.dpdu, s.dpdv))
        corners = 3 * len(s.faces)
        # Flat shading uploads de-indexed attributes of three float32 per corner (position, face
        # normal, and the centroid where a program reads it).
        uploaded = geo.nbytes - cpu
        assert uploaded > 0 and uploaded % (corners * 3 * 4) == 0
        assert r.geometry.bytes == geo.nbytes < budget
        assert frame.pixels[16, 16].any()
        for rings in range(65, 71):          # six more distinct tessellations of ≈ 11 MB each
            assert r.render(_sphere(rings)).pixels[16, 16].any()
            assert r.geometry.bytes <= budget
        st = r.stats()["geometry"]
        assert st["evictions"] >= 4 and st["bytes"] == r.geometry.bytes and st["budget"] == budget
    finally:
        r.release()


def test_a_tessellation_over_the_whole_budget_is_drawn_and_dropped():
    r = Renderer(budgets=dataclasses.replace(get_limits(), geometry_cache_bytes=4 * MiB))
    try:
        small = Scene.model_validate({"width": 32, "height": 32, "objects": [{"shape": "box"}]})
        r.render(small)
        frame = r.render(_sphere(256))        # ≈ 40 MB: over the budget alone
        assert frame.pixels[16, 16].any()
        assert r.geometry.keys() == [("box", (1.0, 1.0, 1.0))] and r.geometry.oversized == 1
        again = r.render(_sphere(256))
        assert again.uploads > 0 and np.array_equal(again.pixels, frame.pixels)
    finally:
        r.release()


def test_flat_corner_arrays_are_not_kept_after_their_upload():
    r = Renderer()
    try:
        r.render(_sphere(32))
        geo = next(r.geometry.values())
        held = [k for k, v in vars(geo).items() if isinstance(v, np.ndarray)]
        assert held == ["local_bounds"]      # the surface's arrays only, no de-indexed corners
    finally:
        r.release()


@pytest.mark.parametrize("shading", ["flat", "phong", "gouraud"])
def test_geometry_in_pieces_draws_the_pixels_of_one_buffer(monkeypatch, shading):
    from renderer.gpu import resources
    scene = Scene.model_validate({
        "width": 96, "height": 96, "shading": shading,
        "lights": [{"type": "point", "position": [2, 3, 4], "cast_shadows": True}],
        "objects": [{"shape": "sphere", "segments": 512, "rings": 300,
                     "bump": {"height": {"procedural": {"kind": "noise"}}}}, {"shape": "plane"}]})
    r = Renderer()
    try:
        pieces = r.render(scene).pixels.copy()
        (draws,) = [v for v in next(r.geometry.values())._vaos.values() if len(v.vaos) > 1][:1]
        assert len(draws.vaos) == -(-3 * 2 * 512 * 300 // resources.PIECE_VERTICES)
    finally:
        r.release()
    monkeypatch.setattr(resources, "PIECE_VERTICES", 1 << 40)
    monkeypatch.setattr(resources, "UPLOAD_SLICE_BYTES", 1 << 40)
    r = Renderer()
    try:
        assert np.array_equal(r.render(scene).pixels, pieces)
    finally:
        r.release()


def test_every_cache_is_bounded_and_on_metrics():
    settings = Settings(geometry_cache_bytes=8 * MiB, framebuffer_cache_bytes=MiB)
    with TestClient(create_app(settings)) as client:
        assert client.post("/render", json={"width": 600, "height": 600, "shading": "flat", "objects": [
            {"shape": "sphere", "segments": 512, "rings": 128}]}).status_code == 200
        text = client.get("/metrics").text
        caches = client.app.state.render.queue.thread.renderer.caches()
        assert set(caches) == {"programs", "geometry", "textures", "framebuffers", "shadow_targets"}
        for name, lru in caches.items():
            held = metric(text, "shaded_cache_bytes", cache=name)
            budget = metric(text, "shaded_cache_budget_bytes", cache=name)
            assert budget == lru.max_bytes and held <= budget, name
        # The sphere (≈ 20 MB) and the 600² framebuffer (≈ 2.9 MB) are each over their budgets.
        assert metric(text, "shaded_cache_bytes", cache="geometry") == 0
        assert metric(text, "shaded_cache_bytes", cache="framebuffers") == 0
        assert metric(text, "shaded_cache_bytes", cache="programs") > 0


# ---------------------------------------------------------------------------- admission by cost
def test_the_enormous_scene_is_refused_naming_its_largest_term():
    t0 = time.perf_counter()
    assert Scene.model_validate(enormous()).shadows.pcf_radius > 0, "the model alone does not price"
    with pytest.raises(ValidationError) as info:
        admission.validate(enormous())
    elapsed = time.perf_counter() - t0
    (err,) = info.value.errors()
    assert err["type"] == "render_cost" and err["loc"] == ("shadows", "pcf_radius")
    assert "shadow lookups" in err["msg"] and "× 16 shadowed lights × 81 taps" in err["msg"]
    assert f"over the limit of {get_limits().max_render_cost_s:g} s" in err["msg"]
    assert err["ctx"]["term"] == "shadow lookups" and err["ctx"]["estimate_s"] > 100
    assert elapsed < 5.0, "pricing a scene is cheap next to rendering it"


def test_the_422_over_http_points_at_the_field():
    with TestClient(create_app(Settings())) as client:
        r = client.post("/render", json=enormous())
        assert r.status_code == 422
        (err,) = r.json()["detail"]
        assert err["loc"] == ["body", "shadows", "pcf_radius"] and err["type"] == "render_cost"
        assert err["ctx"]["limit_s"] == 15.0


@pytest.mark.parametrize("data, loc, term", [
    ({"width": 64, "height": 64, "shading": "flat",
      "lights": [{"type": "directional", "direction": [0, -1, 0], "cast_shadows": True}],
      "objects": [{"shape": "sphere", "segments": 4096, "rings": 488}]},
     ("objects", 0, "sphere", "segments"), "tessellation"),
    ({"lights": [{"type": "point", "position": [0, 5, 0], "cast_shadows": True}] * 16,
      "objects": [{"shape": "sphere", "segments": 2048, "rings": 512}]},
     ("lights", 0, "point", "cast_shadows"), "shadow triangles"),
    ({"width": 4096, "height": 4096, "lights": [{"type": "point", "position": [0, 0, 4]}] * 16,
      "output": {"samples": 8}, "objects": [{"shape": "plane", "size": [9, 9], "transform": {"rotate": [90, 0, 0]}}]
      * 8}, ("lights",), "light fragments"),
])
def test_each_term_names_its_field(data, loc, term):
    with pytest.raises(ValidationError) as info:
        admission.validate(data)
    (err,) = info.value.errors()
    assert err["loc"] == loc and err["ctx"]["term"] == term, err["msg"]


def test_the_limit_derives_from_the_render_time_limit():
    assert Settings().max_render_cost_s == 15.0
    assert Settings(render_timeout_s=8).limits().max_render_cost_s == 4.0
    assert Settings(render_timeout_s=8, max_render_cost_s=100).limits().max_render_cost_s == 100


def test_a_raised_limit_admits_the_scene():
    old = get_limits()
    set_limits(dataclasses.replace(old, max_render_cost_s=1e6))
    try:
        Scene.model_validate(enormous())
    finally:
        set_limits(old)


def _scene_files():
    files = sorted((ROOT / "app" / "presets").glob("*.json")) + [ROOT / "docs" / "hero-scene.json"]
    shared = ROOT.parent / "shared" / "bench-scene.json"
    return files + ([shared] if shared.is_file() else [])


@pytest.mark.parametrize("path", _scene_files(), ids=lambda p: p.name)
def test_presets_and_documented_scenes_are_admitted_with_room(path):
    data = json.loads(path.read_text())
    scene = Scene.model_validate(data.get("scene", data))
    assert cost.estimate(scene).seconds < get_limits().max_render_cost_s / 4


def test_screen_coverage_of_boxes():
    vp = np.eye(4)                                  # clip = input: the viewport is [-1, 1]²
    inside = np.array([[[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (0.1, 0.2)]])
    assert cost.projected_coverage(inside, vp, 100, 100)[0] == pytest.approx(2500)
    # Wholly behind the near plane (z + w < 0 everywhere): nothing.
    assert cost.projected_coverage(inside - [0, 0, 2], vp, 100, 100)[0] == 0
    # Straddling it: only the part in front counts, clipped to the viewport.
    persp = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, -0.2], [0, 0, -1, 0]], dtype=float)
    straddle = np.array([[[x, y, z] for x in (-0.1, 0.1) for y in (-0.1, 0.1) for z in (1.0, -1.0)]])
    got = cost.projected_coverage(straddle, persp, 100, 100)[0]
    assert 0 < got <= 10000


# ---------------------------------------------------------------------------- recovery
def _hang(sup: RenderSupervisor):
    """Block the render thread until the returned event is set."""
    release, started = threading.Event(), threading.Event()

    def job(r):
        started.set()
        release.wait(60)
    sup.call(job)
    assert started.wait(10)
    return release


def test_an_abandoned_thread_that_finishes_is_no_longer_counted():
    events = []
    sup = RenderSupervisor(4, hang_timeout_s=0.3, on_event=lambda kind, detail: events.append(kind))
    try:
        first = sup.thread
        release = _hang(sup)
        wait_for(lambda: sup.abandoned == 1 and sup.healthy, "the hung thread replaced")
        assert sup.thread is not first and sup.abandoned_total == 1
        assert sup.submit(Scene.model_validate({"width": 4, "height": 4})).result(30).pixels.shape == (4, 4, 3)
        release.set()
        wait_for(lambda: sup.abandoned == 0, "the abandoned thread's end")
        wait_for(lambda: "released" in events, "the released event")
        assert first.renderer is None                 # its context was released
        assert sup.abandoned_total == 1 and events.count("hang") == 1
    finally:
        sup.close()


def test_exhaustion_is_reported_once_at_the_limit():
    calls = []
    sup = RenderSupervisor(4, hang_timeout_s=0.3, max_abandoned=2, on_exhausted=calls.append)
    releases = []
    try:
        releases.append(_hang(sup))
        wait_for(lambda: sup.abandoned == 1 and sup.healthy, "one abandoned")
        assert calls == []
        releases.append(_hang(sup))
        wait_for(lambda: calls, "the exhausted call")
        assert len(calls) == 1 and "2 abandoned render threads" in calls[0]
        assert sup.exhausted == calls[0]
    finally:
        for r in releases:
            r.set()
        sup.close()


def test_healthz_turns_green_again_once_the_hung_thread_finishes():
    with TestClient(create_app(Settings(hang_timeout_s=0.3, max_abandoned_threads=1))) as client:
        sup = client.app.state.render.queue.supervisor
        release = _hang(sup)
        wait_for(lambda: client.get("/healthz").status_code == 503, "/healthz red")
        body = client.get("/healthz").json()
        assert body["abandoned"] == 1 and "restart this process" in body["reason"]
        # Not supervised (no parent process restarts a test client): nothing exits.
        assert sup.exhausted is not None
        release.set()
        wait_for(lambda: client.get("/healthz").status_code == 200, "/healthz green again")
        # Liveness is not readiness: the replacement thread may still be probing its new context
        # (llvmpipe's rasteriser finishes the hung frame first), and renders answer 503 until then.
        wait_for(lambda: client.get("/readyz").status_code == 200, "/readyz ready again")
        assert client.post("/render", json={"width": 8, "height": 8}).status_code == 200
        wait_for(lambda: metric(client.get("/metrics").text, "shaded_render_thread_events_total",
                                event="released") >= 1, "the released event counted")


# ---------------------------------------------------------------------------- the reference's deadline
def _identical(n: int) -> dict:
    return {"width": 64, "height": 64, "objects": [
        {"shape": "mesh", "vertices": [[-1, -1, 0], [1, -1, 0], [0, 1, 0]], "faces": [[0, 1, 2]] * n}]}


def test_a_degenerate_hierarchy_stops_at_the_deadline_inside_its_traversal():
    mesh = TriangleMesh(np.array([[-1.0, -1, 0], [1, -1, 0], [0, 1, 0]]), np.zeros((20_000, 3), dtype=int) + [0, 1, 2])
    o = np.tile([0.0, 0.0, 5.0], (4096, 1))
    d = np.column_stack([np.random.default_rng(0).uniform(-0.1, 0.1, (4096, 2)), -np.ones(4096)])
    # 4,096 rays × 20,000 overlapping triangles: about 16 s untimed.
    t0 = time.monotonic()
    with ref_deadline.scope(t0 + 0.5), pytest.raises(ReferenceTimeout):
        mesh.intersect(o, d, np.zeros(4096), np.full(4096, np.inf))
    assert time.monotonic() - t0 < 3.0


def test_the_reference_prices_overlapping_triangles_before_tracing():
    scene = Scene.model_validate(_identical(300_000))
    t0 = time.monotonic()
    with pytest.raises(ReferenceTooCostly) as info:
        render_reference(scene, 1, t0 + 60)
    assert info.value.index == 0 and info.value.seconds > 100 and info.value.left <= 60
    assert "objects[0]" in str(info.value)


def test_a_well_formed_mesh_is_admitted():
    n = 64
    g = np.stack(np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij"), -1).reshape(-1, 2)
    v = np.column_stack([g[:, 0] / n * 2 - 1, g[:, 1] / n * 2 - 1, np.zeros(len(g))])
    i = np.arange(n * n)
    a = (i // n) * (n + 1) + i % n
    f = np.concatenate([np.stack([a, a + 1, a + n + 2], -1), np.stack([a, a + n + 2, a + n + 1], -1)])
    mesh = TriangleMesh(v, f)
    assert mesh.trace_seconds(4096, 1) < 1.0
    identical = TriangleMesh(np.array([[-1.0, -1, 0], [1, -1, 0], [0, 1, 0]]), np.zeros((len(f), 3), dtype=int) + [0, 1, 2])
    assert identical.trace_seconds(4096, 1) > 50 * mesh.trace_seconds(4096, 1)


def test_compare_answers_422_for_a_mesh_the_reference_cannot_trace_in_time():
    with TestClient(create_app(Settings())) as client:
        r = client.post("/render/compare", json=_identical(300_000))
        assert r.status_code == 422, r.text
        (err,) = r.json()["detail"]
        assert err["type"] == "reference_too_costly" and err["loc"] == ["body", "objects", 0]


def test_objects_and_distinct_geometries_are_priced():
    # 10,000 boxes of 12 triangles: their triangles are nothing, their count is what costs.
    shared = cost.estimate(Scene.model_validate(box_grid(10_000, False)))
    distinct = cost.estimate(Scene.model_validate(box_grid(10_000, True)))
    term = {t.name: t for t in distinct.terms}["objects"]
    one = {t.name: t for t in shared.terms}["objects"]
    assert term.detail == "10,000 objects in 10,000 distinct geometries" and term.loc == ("objects",)
    assert one.detail == "10,000 objects in 1 distinct geometry"
    assert term.seconds - one.seconds == pytest.approx(9_999 * cost.GEOMETRY_S["box"])
    assert distinct.largest.name == "objects" and distinct.seconds > 2 * shared.seconds


def test_ten_thousand_distinct_boxes_over_a_lowered_limit_name_the_objects():
    old = get_limits()
    set_limits(dataclasses.replace(old, max_render_cost_s=1.0))
    try:
        with pytest.raises(ValidationError) as info:
            admission.validate(box_grid(10_000, True))
    finally:
        set_limits(old)
    (err,) = info.value.errors()
    assert err["type"] == "render_cost" and err["loc"] == ("objects",) and err["ctx"]["term"] == "objects"
    assert "10,000 objects in 10,000 distinct geometries" in err["msg"]


def test_a_frame_pinning_more_values_than_the_capacity_does_not_walk_them_per_miss():
    released = []
    lru = LRU(4, released.append)
    walked = []
    over = lru._over
    lru._over = lambda: walked.append(1) or over()      # counts the eviction walk's steps
    for k in range(1000):
        lru.get(k, lambda: k)                           # one frame: every value pinned
    assert len(walked) < 50 and not released            # the walk stops at once while all are pinned
    lru.end_frame()
    assert len(lru) == 4 and len(released) == 996


def test_every_shape_has_a_geometry_rate():
    shapes = {m.model_fields["shape"].annotation.__args__[0]
              for m in typing.get_args(typing.get_args(Scene.model_fields["objects"].annotation)[0])[0].__args__}
    assert set(cost.GEOMETRY_S) == shapes


def test_distinct_texture_states_are_priced():
    def scene(distinct: bool) -> Scene:
        data = box_grid(1_000, False)
        for i, obj in enumerate(data["objects"]):
            obj["texture"] = {"procedural": {"kind": "noise", "seed": i if distinct else 0}}
        return Scene.model_validate(data)
    shared, distinct = ({t.name: t for t in cost.estimate(scene(d)).terms}["objects"] for d in (False, True))
    assert shared.detail == "1,000 objects in 1 distinct geometry and 1 distinct texture state"
    assert distinct.detail.endswith("and 1,000 distinct texture states")
    assert distinct.seconds - shared.seconds == pytest.approx(999 * cost.TEXTURE_STATE_S)
