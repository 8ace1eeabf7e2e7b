"""Hostile clients against a real `shaded serve` process: connections, bodies, the encoder, HTTP details.

Each attack is measured by tests/support/hostile_server.py (the answer and its time,
the process tree's peak RSS over its baseline, the slowest /healthz while it
ran) and held to the bounds written beside it. The measured table is written
to docs/results/hostile-http.json for the documentation.
"""
from __future__ import annotations

import concurrent.futures
import dataclasses
import http.client
import json
import os
import platform
import random
import resource
import selectors
import socket
import string
import threading
import time
import typing
import urllib.parse

import pytest
from pydantic import BaseModel

from app.body import validate_scene
from app.json_bounds import MAX_ITEMS, MAX_MEMBERS, list_bounds
from app.middleware import METHODS
from app.routes.playground import ASSET_POLICY, PAGE_POLICY
from app.validation import INLINE_BYTES
from fastapi.exceptions import RequestValidationError
from support.hostile_inputs import mesh_body
from support.hostile_server import ROOT, Server, hostile_server, measure, post, request
from renderer.limits import Limits
from renderer.scene import Scene

pytestmark = [pytest.mark.gl, pytest.mark.hostile]

HEADER_TIMEOUT_S = 2.0
TIGHT_HEADER_S = 8.0
RESULTS = ROOT / "docs" / "results" / "hostile-http.json"
_ROWS: list[dict] = []


@dataclasses.dataclass
class Many:
    """The answers of an attack made of many requests; `status` counts them, as the table shows it."""

    statuses: list
    last_s: float = 0.0

    @property
    def status(self) -> str:
        counts: dict = {}
        for s in self.statuses:
            counts[s] = counts.get(s, 0) + 1
        return ", ".join(f"{k} ×{v}" for k, v in sorted(counts.items(), key=lambda kv: str(kv[0])))


def record(name: str, m):
    _ROWS.append(m.row(name))
    return m


@pytest.fixture(scope="module", autouse=True)
def results_table():
    yield
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps({
        "machine": f"{platform.machine()}, {len(__import__('os').sched_getaffinity(0))} cores",
        "bounds": "worst_healthz_ms < healthz_bound_ms (tests/support/hostile_server.py: refusing or working)",
        "rows": _ROWS}, indent=1, ensure_ascii=False) + "\n")


def _warm(srv: Server) -> None:
    """One large body first, so that the validation worker has run before any baseline is taken."""
    r = post(srv.url + "/render", padded_scene())
    assert r.status == 200, r.body[:300]


@pytest.fixture(scope="module")
def srv():
    with hostile_server(SHADED_HEADER_TIMEOUT_S=str(HEADER_TIMEOUT_S)) as s:
        _warm(s)
        yield s


@pytest.fixture(scope="module")
def tight():
    """Small bounds, to reach them cheaply: 300 connections (held for TIGHT_HEADER_S), 1 s to validate,
    1 s to encode, 4 objects."""
    with hostile_server(SHADED_HEADER_TIMEOUT_S=str(TIGHT_HEADER_S), SHADED_MAX_CONNECTIONS="300",
                        SHADED_VALIDATION_TIMEOUT_S="1", SHADED_ENCODE_TIMEOUT_S="1", SHADED_MAX_OBJECTS="4") as s:
        _warm(s)
        yield s


# --- bodies ------------------------------------------------------------------------------

def padded_scene(scene: bytes = b'{"width": 8, "height": 8, "objects": [{"shape": "box"}]}') -> bytes:
    """A small scene padded with whitespace past INLINE_BYTES: a large body that validates at once."""
    return scene + b" " * (INLINE_BYTES + 1000)


def log_growth(srv: Server, since: int) -> str:
    """What the server logged after byte `since`, less the access log (the watcher's /healthz lines)."""
    with open(srv.log_path, "rb") as f:
        f.seek(since)
        return "".join(line for line in f.read().decode(errors="replace").splitlines(keepends=True)
                       if " shaded.access " not in line)


def _below_the_server() -> None:
    tid = threading.get_native_id()
    os.setpriority(os.PRIO_PROCESS, tid, os.getpriority(os.PRIO_PROCESS, tid) + 10)


def attackers(n: int) -> concurrent.futures.ThreadPoolExecutor:
    """Threads for the clients of an attack, below the server's priority: on this one box the
    clients' own work (sending a gigabyte, say) would otherwise compete with the server for the
    cores at its own priority, and its latency would be theirs as much as its own."""
    return concurrent.futures.ThreadPoolExecutor(n, initializer=_below_the_server)


def status_or_reset(url: str) -> object:
    """GET url on a fresh connection: the status, or "reset" where the server closed it first."""
    try:
        return request(url, "GET", timeout=10).status
    except (ConnectionResetError, BrokenPipeError, http.client.RemoteDisconnected):
        return "reset"


# --- the scanner's bounds cover the model ---------------------------------------------------

def _model_shapes():
    """Over every model a Scene holds: the widest model's field count, the longest fixed-length
    tuple, and the fields that take a list of any length (by name)."""
    seen, todo, widest, longest, open_ended = set(), [Scene], 0, 0, set()
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        seen.add(m)
        widest = max(widest, len(m.model_fields))

        def walk(t, name):
            nonlocal longest
            args = typing.get_args(t)
            origin = typing.get_origin(t)
            if origin is tuple and args and args[-1] is not Ellipsis:
                longest = max(longest, len(args))
            elif origin in (list, tuple) or t is typing.Any:
                open_ended.add(name)
            if isinstance(t, type) and issubclass(t, BaseModel):
                todo.append(t)
            for a in args:
                walk(a, name)
        for name, f in m.model_fields.items():
            walk(f.annotation, name)
    return widest, longest, open_ended


def test_scanner_bounds_leave_every_scene_alone():
    """The body scanner's generic bounds (app/json_bounds.py) are over anything the model accepts, and
    every list of open length is one the scanner bounds by name or one the model gives a length."""
    widest, longest, open_ended = _model_shapes()
    assert widest < MAX_MEMBERS and longest < MAX_ITEMS
    keyed = set(list_bounds(Limits()))
    # `matrix` is an open tuple the model requires to hold 16 numbers.
    assert open_ended - keyed == {"matrix"}, open_ended - keyed
    assert 16 < MAX_ITEMS


def test_a_validated_scene_pickles_with_its_decoded_data():
    """What a validation worker sends back: meshes (from a file and inline) and textures, decoded."""
    import base64
    import io
    import pickle

    import numpy as np
    from PIL import Image

    png = io.BytesIO()
    Image.new("RGB", (16, 8), (200, 10, 10)).save(png, "PNG")
    obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"
    scene = Scene.model_validate({"objects": [
        {"shape": "sphere", "texture": {"image": "data:image/png;base64," + base64.b64encode(png.getvalue()).decode()}},
        {"shape": "mesh", "format": "obj", "data": base64.b64encode(obj).decode()},
        {"shape": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "faces": [[0, 1, 2]]}]})
    back = pickle.loads(pickle.dumps(scene, protocol=pickle.HIGHEST_PROTOCOL))
    assert back.model_dump_json() == scene.model_dump_json()
    tex, back_tex = scene.objects[0].texture, back.objects[0].texture
    assert back_tex.digest == tex.digest and np.array_equal(back_tex.pixels, tex.pixels)
    for a, b in zip(scene.objects[1:], back.objects[1:]):
        assert b.digest == a.digest
        assert all((x is None and y is None) or np.array_equal(x, y) for x, y in zip(a.arrays, b.arrays))


def test_the_connection_cap_stays_under_the_open_file_limit():
    from app.server import RESERVED_FDS, connection_cap
    from app.settings import Settings

    assert connection_cap(Settings(max_connections=8192), 1024) == 1024 - RESERVED_FDS
    assert connection_cap(Settings(max_connections=100), 1 << 20) == 100


# --- off the event loop ---------------------------------------------------------------------

def test_2m_face_mesh_validates_off_the_event_loop(srv):
    body = mesh_body(2_000_000)
    assert len(body) > 25e6
    first = record("2 M-face inline mesh (27 MB), validated and rendered",
                   measure(srv, lambda: post(srv.url + "/render", body), healthz="working"))
    assert first.result.status == 200, first.result.body[:300]
    assert first.rss_growth_mb < 1500 and first.seconds < 60
    assert first.healthz_within_bound, first.row("2 M faces")
    etag = first.result.headers["etag"]
    time.sleep(1.0)
    settled = srv.rss_mb()      # what the render keeps (its caches) and the validation worker keeps
    again = record("2 M-face inline mesh (27 MB), validated, If-None-Match its ETag",
                   measure(srv, lambda: post(srv.url + "/render", body, headers={"If-None-Match": etag}),
                           healthz="working"))
    assert again.result.status == 304
    assert again.rss_growth_mb < 1200 and again.seconds < 30
    assert again.healthz_within_bound, again.row("2 M faces, 304")
    time.sleep(1.0)
    # Validations of large bodies do not pile up: the worker hands its heap back (or is replaced),
    # and what the server's heap keeps of one body's buffers the next reuses.
    settled_again = srv.rss_mb()
    third = post(srv.url + "/render", body, headers={"If-None-Match": etag})
    time.sleep(1.0)
    assert third.status == 304 and srv.rss_mb() - settled_again < 40, (settled, settled_again, srv.rss_mb())


def test_a_1_mib_body_validates_in_a_thread_without_blocking(srv):
    body = mesh_body(60_000)
    assert 0.5 * INLINE_BYTES < len(body) <= INLINE_BYTES
    m = record("inline mesh just under 1 MiB (validated in a thread)",
               measure(srv, lambda: post(srv.url + "/render", body), healthz="working"))
    assert m.result.status == 200 and m.seconds < 10 and m.rss_growth_mb < 200
    assert m.healthz_within_bound, m.worst_healthz_ms


@pytest.mark.parametrize("name,body,loc", [
    ("63 MB mesh over the face limit (4.6 M faces)", lambda: mesh_body(4_600_000), ("body", "objects", 0, "faces")),
    ("63 MB list of 31 M numbers", lambda: b'{"objects": [' + b"1," * 31_000_000 + b"1]}", ("body", "objects")),
])
def test_63_mb_over_limit_body_is_answered_within_a_second(srv, name, body, loc):
    data = body()
    assert len(data) > 60e6
    m = record(name, measure(srv, lambda: post(srv.url + "/render", data)))
    assert m.result.status == 422, m.result.body[:300]
    assert tuple(m.result.json()["detail"][0]["loc"]) == loc
    assert m.seconds < 1.0 and m.rss_growth_mb < 150, (m.seconds, m.rss_growth_mb)
    assert m.healthz_within_bound, m.worst_healthz_ms


def test_worker_and_thread_validations_answer_alike(tight):
    """The same invalid scene, small (a thread) and padded past 1 MiB (a worker process): the same 422,
    under this server's limits (4 objects), which the workers were given."""
    scene = json.dumps({"width": -1, "objects": [{"shape": "box"}] * 5,
                        "lights": [{"type": "point", "color": [1, "x", 1]}]}).encode()
    small = post(tight.url + "/render", scene)
    large = post(tight.url + "/render", padded_scene(scene))
    assert small.status == large.status == 422
    assert small.json() == large.json()
    assert any("over the limit of 4" in e["msg"] for e in large.json()["detail"]), large.json()


def test_validation_past_its_time_limit_replaces_the_worker(tight):
    body = mesh_body(2_000_000)
    m = record("validation past its 1 s limit (2 M faces)",
               measure(tight, lambda: post(tight.url + "/render", body), healthz="working"))
    assert m.result.status == 504 and "time limit of 1 s" in m.result.json()["detail"]
    assert m.seconds < 5 and m.rss_growth_mb < 1200
    assert m.healthz_within_bound, m.worst_healthz_ms
    after = post(tight.url + "/render", padded_scene())     # a fresh worker takes it
    assert after.status == 200, after.body[:300]


# --- request bodies ---------------------------------------------------------------------------

def _texture_body(mb: int) -> bytes:
    """A box whose texture is `mb` MB of base64: past the scanner (one string), refused by the model."""
    return (b'{"width":8,"height":8,"objects":[{"shape":"box","texture":{"image":"data:image/png;base64,'
            + b"A" * (mb * 1_000_000) + b'"}}]}')


def test_concurrent_60_mb_bodies_are_refused_beyond_the_body_budget(srv):
    body = _texture_body(60)
    n = 16
    answers = []

    def attack():
        with attackers(n) as pool:
            answers.extend(pool.map(lambda _: post(srv.url + "/render", body, timeout=60), range(n)))
        return Many([a.status for a in answers])

    m = record(f"{n} concurrent 60 MB bodies", measure(srv, attack, healthz="working"))
    statuses = m.result.statuses
    assert set(statuses) <= {422, 503}, statuses
    # The default budget of 256 MiB holds four 60 MB bodies at once.
    assert 1 <= statuses.count(422) <= n - 4 and statuses.count(503) >= 4, statuses
    refused = [a for a in answers if a.status == 503]
    # Refused for the body budget, or because the large bodies admitted before would keep one past the
    # validation time limit (app/validation.py's estimate of their work).
    assert all(a.headers.get("retry-after") == "1" and ("request bodies" in a.json()["detail"]
                                                        or "validation time limit" in a.json()["detail"])
               for a in refused), [a.json()["detail"] for a in refused]
    assert m.rss_growth_mb < 800 and m.seconds < 30, (m.rss_growth_mb, m.seconds)
    assert m.healthz_within_bound, m.worst_healthz_ms


@pytest.mark.parametrize("headers", [{"Content-Type": ""}, {"Content-Type": "text/plain"},
                                     {"Content-Type": "application/x-www-form-urlencoded"}, None])
def test_a_body_without_a_json_content_type_is_415(srv, headers):
    body = b'{"width": 8, "height": 8, "objects": [{"shape": "box"}]}'
    if headers is None:     # no Content-Type header at all
        u = urllib.parse.urlsplit(srv.url)
        conn = http.client.HTTPConnection(u.hostname, u.port, timeout=10)
        conn.putrequest("POST", "/render")
        conn.putheader("Content-Length", str(len(body)))
        conn.endheaders(body)
        r = conn.getresponse()
        status, detail = r.status, json.loads(r.read())["detail"]
        conn.close()
    else:
        a = request(srv.url + "/render", "POST", body, headers=headers)
        status, detail = a.status, a.json()["detail"]
    assert status == 415 and "application/json" in detail


# --- connections ---------------------------------------------------------------------------------

def _raise_own_file_limit(n: int) -> None:
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft < n:
        assert hard >= n, f"this test opens {n} sockets; the hard open-file limit is {hard}"
        resource.setrlimit(resource.RLIMIT_NOFILE, (n, hard))


def _open_idle(srv: Server, n: int) -> list[socket.socket]:
    """n connections that send nothing, opened from 50 threads: the server's accept queue is short,
    and a connect whose SYN it dropped waits a second to retry."""
    u = urllib.parse.urlsplit(srv.url)

    def connect(_):
        s = socket.create_connection((u.hostname, u.port), timeout=30)
        s.setblocking(False)
        return s

    with attackers(50) as pool:
        return list(pool.map(connect, range(n)))


def _until_closed(socks: list[socket.socket], timeout: float) -> tuple[float, list[bytes]]:
    """Seconds until the server closed every socket (EOF or reset), and what each received first."""
    sel = selectors.DefaultSelector()
    for s in socks:
        sel.register(s, selectors.EVENT_READ)
    got, t0 = [], time.monotonic()
    while sel.get_map() and time.monotonic() - t0 < timeout:
        for key, _ in sel.select(0.2):
            try:
                data = key.fileobj.recv(4096)
            except (ConnectionResetError, BlockingIOError):
                data = b""
            if not data:
                sel.unregister(key.fileobj)
            else:
                got.append(data)
    left = len(sel.get_map())
    sel.close()
    assert left == 0, f"{left} connections still open after {timeout} s"
    return time.monotonic() - t0, got


def test_idle_connections_are_closed_within_the_header_timeout(srv):
    n = 5000
    _raise_own_file_limit(n + 256)
    log_before = srv.log_path.stat().st_size

    def attack():
        socks = _open_idle(srv, n)
        try:
            served = request(srv.url + "/healthz", "GET").status      # a new client meanwhile
            closed_s, got = _until_closed(socks, HEADER_TIMEOUT_S + 5)
        finally:
            for s in socks:
                s.close()
        return served, closed_s, got

    m = measure(srv, attack)
    served, closed_s, got = m.result
    m.result = Many([served])
    record(f"{n} idle connections (nothing sent)", m)
    assert served == 200
    assert closed_s < HEADER_TIMEOUT_S + 2.0, closed_s
    assert got == []            # closed without a word: they sent nothing
    logged = log_growth(srv, log_before)
    assert len(logged) < 4_000 and "Traceback" not in logged, logged[-2000:]    # no line, let alone a traceback, each
    assert m.rss_growth_mb < 150 and m.healthz_within_bound, (m.rss_growth_mb, m.worst_healthz_ms)


def test_connections_past_the_cap_get_a_503_and_no_traceback(tight):
    _raise_own_file_limit(1000)
    log_before = tight.log_path.stat().st_size

    def attack():
        held = _open_idle(tight, 300)
        try:
            time.sleep(0.3)
            extra = _open_idle(tight, 200)
            _, got = _until_closed(extra, 5)        # refused at once
            late = status_or_reset(tight.url + "/healthz")
            _until_closed(held, TIGHT_HEADER_S + 5)
        finally:
            for s in held:
                s.close()
        return got, late, status_or_reset(tight.url + "/healthz")

    m = measure(tight, attack, healthz_timeout=30)
    got, late, after = m.result
    m.result = Many([late, after])
    record("500 connections against a cap of 300", m)
    answers = b"".join(got)
    assert answers.count(b"HTTP/1.1 503 Service Unavailable") >= 150, answers[:200]
    assert b"Retry-After: 1" in answers
    assert late in (503, "reset") and after == 200, (late, after)
    assert m.healthz_within_bound, m.worst_healthz_ms
    logged = log_growth(tight, log_before)
    assert len(logged) < 4_000 and "Traceback" not in logged, logged[-2000:]     # throttled lines only
    assert m.rss_growth_mb < 100


def test_a_slow_loris_head_is_cut_at_the_header_timeout(srv):
    u = urllib.parse.urlsplit(srv.url)
    head = b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: " + b"a" * 200 + b"\r\n\r\n"

    def attack():
        s = socket.create_connection((u.hostname, u.port), timeout=10)
        t0 = time.monotonic()
        got = b""
        try:
            for i in range(len(head)):
                s.sendall(head[i:i + 1])
                time.sleep(0.05)
                s.setblocking(False)
                try:
                    chunk = s.recv(4096)
                    if not chunk:
                        break
                    got += chunk
                except BlockingIOError:
                    pass
                finally:
                    s.setblocking(True)
        except (BrokenPipeError, ConnectionResetError):
            pass
        finally:
            s.close()
        return got, time.monotonic() - t0

    m = measure(srv, attack)
    got, cut_s = m.result
    m.result = Many([int(got.split()[1]) if got else "closed"])
    record("slow-loris request head (a byte every 50 ms)", m)
    assert got.startswith(b"HTTP/1.1 408"), got[:100]
    assert HEADER_TIMEOUT_S - 0.5 < cut_s < HEADER_TIMEOUT_S + 1.5, cut_s
    assert m.healthz_within_bound, m.worst_healthz_ms


# --- the encoder ----------------------------------------------------------------------------------

WEBP_4096 = json.dumps({"width": 4096, "height": 4096, "objects": [{"shape": "sphere"}],
                        "output": {"format": "webp", "compression": "small"}})


def test_40_concurrent_4096_webp_small_are_bounded(srv):
    n = 40
    answers = []

    def attack():
        t0 = time.perf_counter()
        with attackers(n) as pool:
            answers.extend(pool.map(lambda _: post(srv.url + "/render", WEBP_4096, timeout=120), range(n)))
        return Many([a.status for a in answers], time.perf_counter() - t0)

    m = record(f"{n} concurrent 4096² WebP `small`", measure(srv, attack, healthz="working"))
    statuses = m.result.statuses
    assert set(statuses) <= {200, 503}, statuses
    assert 1 <= statuses.count(200) <= 12, statuses
    refused = [a for a in answers if a.status == 503]
    assert refused and all(int(a.headers["retry-after"]) >= 1 for a in refused)
    assert m.result.last_s < 30 and m.rss_growth_mb < 1000, (m.result.last_s, m.rss_growth_mb)
    # Four 4096² frames at once: their GL calls (a 4096² draw, its framebuffer) hold the interpreter
    # up to ≈ 85 ms inside moderngl and can line up (60-145 ms measured on a quiet 2-core machine):
    # a limit of the renderer, not of the HTTP side, which the 100 ms cases bound.
    assert m.healthz_within_bound, m.worst_healthz_ms


def test_an_encode_that_cannot_finish_in_time_is_422_before_the_render(tight):
    m = record("4096² WebP `small` under a 1 s encode limit", measure(tight, lambda: post(tight.url + "/render", WEBP_4096)))
    assert m.result.status == 422
    detail = m.result.json()["detail"][0]
    assert detail["loc"] == ["body", "output", "compression"] and "time limit of 1 s" in detail["msg"]
    assert m.seconds < 1.0 and m.rss_growth_mb < 50 and m.healthz_within_bound, m.row("webp 1 s")


# --- metrics, methods, HTTP details -------------------------------------------------------------

def _label_values(text: str, label: str) -> set[str]:
    out = set()
    for line in text.splitlines():
        if line.startswith("shaded_http_requests_total{"):
            for part in line[line.index("{") + 1:line.index("}")].split(","):
                k, _, v = part.partition("=")
                if k == label:
                    out.add(v.strip('"'))
    return out


def test_random_methods_and_paths_make_no_new_metric_series(srv):
    rng = random.Random(14)
    before = request(srv.url + "/metrics", "GET").body

    def attack():
        statuses = []
        for _ in range(300):
            method = "".join(rng.choice(string.ascii_uppercase) for _ in range(rng.randrange(3, 12)))
            path = "/" + "".join(rng.choice(string.ascii_lowercase) for _ in range(8))
            statuses.append(request(srv.url + rng.choice([path, "/render", "/healthz"]), method).status)
        return Many(statuses)

    m = record("300 requests with random methods and paths", measure(srv, attack))
    after = request(srv.url + "/metrics", "GET").body.decode()
    assert set(m.result.statuses) <= {200, 404, 405}, set(m.result.statuses)
    assert _label_values(after, "method") <= METHODS | {"other"}
    from app.main import app
    routes = (set(request(srv.url + "/openapi.json", "GET").json()["paths"]) | {"unmatched"}
              | {r.path for r in app.routes if getattr(r, "path", None)})     # mounts and /openapi.json
    assert _label_values(after, "route") <= routes, _label_values(after, "route") - routes
    assert len(after) - len(before) < 8_000       # a handful of series, not one per request
    assert m.healthz_within_bound, m.worst_healthz_ms


def _get_routes(srv: Server) -> list[str]:
    paths = request(srv.url + "/openapi.json", "GET").json()["paths"]
    name = request(srv.url + "/presets", "GET").json()[0]["name"]
    out = [p.replace("{name}", name) for p, ops in paths.items() if "get" in ops]
    return out + ["/", "/static/main.js", "/static/playground.css", "/docs", "/openapi.json"]


def test_head_answers_every_get_route(srv):
    for path in _get_routes(srv):
        get = request(srv.url + path, "GET")
        head = request(srv.url + path, "HEAD")
        assert head.status == get.status == 200, (path, head.status, get.status)
        assert head.body == b"", path
        assert head.headers.get("content-type") == get.headers.get("content-type"), path
        if path not in ("/metrics", "/readyz", "/healthz"):     # their bodies change between two calls
            assert head.headers.get("content-length") == get.headers.get("content-length"), path


def test_if_none_match_star(srv):
    scene = b'{"width": 8, "height": 8, "objects": [{"shape": "box"}]}'
    r = post(srv.url + "/render", scene, headers={"If-None-Match": "*"})
    assert r.status == 200 and r.body.startswith(b"\x89PNG")      # /render has no current representation
    assert post(srv.url + "/render", scene, headers={"If-None-Match": r.headers["etag"]}).status == 304
    for path in ("/", "/static/main.js"):       # files that exist: `*` matches
        assert request(srv.url + path, "GET", headers={"If-None-Match": "*"}).status == 304, path


def test_slash_redirects_are_relative_whatever_the_host(srv):
    for path, location in (("/presets/", "/presets"), ("/healthz/?x=1", "/healthz?x=1")):
        r = request(srv.url + path, "GET", headers={"Host": "evil.example"})
        assert r.status == 307 and r.headers["location"] == location, (path, r.status, r.headers.get("location"))
    r = request(srv.url + "/static", "GET", headers={"Host": "evil.example"})
    assert r.status == 404 and "location" not in r.headers


def test_security_headers(srv):
    page = request(srv.url + "/", "GET")
    assert page.headers["content-security-policy"] == PAGE_POLICY
    asset = request(srv.url + "/static/main.js", "GET")
    assert asset.headers["content-security-policy"] == ASSET_POLICY
    api = post(srv.url + "/render", b'{"width": 8, "height": 8}')
    for r in (page, asset, api):
        assert r.headers["x-content-type-options"] == "nosniff"
        assert r.headers["x-frame-options"] == "DENY"
        assert r.headers["referrer-policy"] == "no-referrer"


def test_a_422_carries_only_what_the_model_says(srv):
    """A 20 MB unknown `shape`: the answer is the model's error list, with nothing the HTTP layer adds."""
    scene = {"objects": [{"shape": "x" * 20_000_000}]}
    with pytest.raises(RequestValidationError) as exc:
        validate_scene(scene)
    expected = json.loads(json.dumps(list(exc.value.errors()), default=str))
    m = record("20 MB unknown shape tag", measure(srv, lambda: post(srv.url + "/render", json.dumps(scene))))
    assert m.result.status == 422
    assert m.result.json() == {"detail": expected}
    assert m.seconds < 5 and m.healthz_within_bound, m.row("tag")
