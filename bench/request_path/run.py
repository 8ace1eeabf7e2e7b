"""Where each microsecond of a request goes between the socket and the render thread, in process.

    python -m bench.request_path.run [SCENE] [--seconds 0.3] [--out bench/results/request-path.md]

For the bench scene's body (the file's bytes as a client sends them) it
times, each alone and as a median over batches of calls (µs per call):

* parsing: `json.loads` (what app/body.py uses), `pydantic_core.from_json`,
  and orjson and msgspec where they are installed (a row says when not);
* validation: `Scene.model_validate` of the parsed value, the admission
  price (`renderer.cost.estimate`) that its limits validator computes, and
  `Scene.model_validate_json` of the bytes (parse and validate in one);
* the body scanner: `ShapeScanner.feed` of the body (app/json_bounds.py);
* the ETag: `scene_etag` (app/result_cache.py): the model's canonical
  JSON dump and its BLAKE2b hash, also each alone;
* the middleware: app/middleware.py's `RequestContext` around an ASGI app
  that only answers, less that app alone, with the service's JSON access
  log written (to /dev/null);
* the thread hops: asyncio → a thread pool → back (`run_in_executor` of a
  no-op, as validation and the shape scan hop), and asyncio → the render
  thread → back (`RenderQueue.call` of a no-op, the renderer's own thread).

Then the whole path in process, through the ASGI app of `create_app`
driven without a socket: POST /render of the body answered 304 by its ETag
(every stage but the render and the encode), and a full POST /render (each
body a new spin of the sphere, so no cache answers) beside the same
scenes rendered and encoded on the render thread directly; their difference
is the request path's cost around the render.
"""
from __future__ import annotations

import argparse
import asyncio
import concurrent.futures
import hashlib
import importlib
import json
import logging
import logging.config
import os
import statistics
import sys
import time
from typing import Awaitable, Callable

from bench.common import git_revision, load_scene, machine, markdown_table, median, results_argument, results_to, \
    scene_argument, spun


def per_call_us(fn: Callable[[], object], seconds: float) -> float:
    """Median µs per call over batches; a batch is sized to take about a tenth of `seconds`."""
    fn()
    t0 = time.perf_counter()
    fn()
    one = max(time.perf_counter() - t0, 1e-7)
    n = max(1, int(seconds / 10 / one))
    batches = []
    deadline = time.perf_counter() + seconds
    while len(batches) < 5 or time.perf_counter() < deadline:
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        batches.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(batches)


async def per_call_us_async(fn: Callable[[], Awaitable[object]], seconds: float) -> float:
    await fn()
    t0 = time.perf_counter()
    await fn()
    one = max(time.perf_counter() - t0, 1e-7)
    n = max(1, int(seconds / 10 / one))
    batches = []
    deadline = time.perf_counter() + seconds
    while len(batches) < 5 or time.perf_counter() < deadline:
        t0 = time.perf_counter()
        for _ in range(n):
            await fn()
        batches.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(batches)


def _optional(module: str):
    try:
        return importlib.import_module(module)
    except ImportError:
        return None


def _version(module) -> str:
    """The name, version and folder of an optional parser that imports, for its row; else nothing."""
    if module is None:
        return ""
    return f" ({module.__name__} {getattr(module, '__version__', '?')}, from {os.path.dirname(os.path.dirname(module.__file__))})"


def parse_rows(body: bytes, seconds: float) -> list[list[str]]:
    from pydantic_core import from_json
    rows = [["parse", "`json.loads` (app/body.py today)", f"{per_call_us(lambda: json.loads(body), seconds):.1f}"],
            ["parse", "`pydantic_core.from_json` (installed with pydantic)",
             f"{per_call_us(lambda: from_json(body), seconds):.1f}"]]
    orjson = _optional("orjson")
    rows.append(["parse", f"`orjson.loads`{_version(orjson)}",
                 f"{per_call_us(lambda: orjson.loads(body), seconds):.1f}" if orjson else "not installed"])
    msgspec = _optional("msgspec")
    rows.append(["parse", f"`msgspec.json.decode`{_version(msgspec)}",
                 f"{per_call_us(lambda: msgspec.json.decode(body), seconds):.1f}" if msgspec else "not installed"])
    return rows


def model_rows(body: bytes, seconds: float) -> tuple[list[list[str]], object]:
    from app.json_bounds import ShapeScanner
    from app.result_cache import scene_etag
    from renderer import cost
    from renderer.limits import get_limits
    from renderer.scene import Scene
    value = json.loads(body)
    scene = Scene.model_validate(value)
    assert Scene.model_validate_json(body) == scene, "model_validate_json gives another scene"
    limits = get_limits()
    dump = scene.model_dump_json().encode()
    salt = "0.1.0 | llvmpipe"

    def blake():
        h = hashlib.blake2b(digest_size=16, person=b"shaded-etag")
        h.update(salt.encode())
        h.update(b"\0")
        h.update(dump)
        return h.hexdigest()

    rows = [
        ["validate", "`Scene.model_validate` of the parsed value", f"{per_call_us(lambda: Scene.model_validate(value), seconds):.1f}"],
        ["validate", "… of which `renderer.cost.estimate` (the admission price its limits validator computes)",
         f"{per_call_us(lambda: cost.estimate(scene), seconds):.1f}"],
        ["validate", "`Scene.model_validate_json` of the bytes (parse included)",
         f"{per_call_us(lambda: Scene.model_validate_json(body), seconds):.1f}"],
        ["scan", "`ShapeScanner.feed` of the body (app/json_bounds.py)",
         f"{per_call_us(lambda: ShapeScanner(limits).feed(body), seconds):.1f}"],
        ["ETag", "`scene_etag` (app/result_cache.py), all of it", f"{per_call_us(lambda: scene_etag(scene, salt), seconds):.1f}"],
        ["ETag", "… its `model_dump_json` alone", f"{per_call_us(lambda: scene.model_dump_json(), seconds):.1f}"],
        ["ETag", f"… its BLAKE2b of the {len(dump):,}-byte dump alone", f"{per_call_us(blake, seconds):.1f}"],
    ]
    return rows, scene


def _quiet_access_log() -> None:
    """The service's logging (app/logs.py: JSON lines) with its stream sent to /dev/null."""
    from app.logs import log_config
    logging.config.dictConfig(log_config("json", "info"))
    sink = open(os.devnull, "w")
    for h in logging.getLogger("shaded").handlers:
        h.setStream(sink)


async def middleware_rows(body: bytes, seconds: float) -> list[list[str]]:
    from app.middleware import RequestContext
    _quiet_access_log()

    async def bare(scope, receive, send):
        await send({"type": "http.response.start", "status": 200, "headers": [(b"content-length", b"2")]})
        await send({"type": "http.response.body", "body": b"ok"})

    wrapped = RequestContext(bare)
    scope = {"type": "http", "method": "POST", "path": "/render", "raw_path": b"/render", "root_path": "",
             "query_string": b"", "headers": [(b"content-type", b"application/json")], "app": None}

    async def receive():
        return {"type": "http.request", "body": body, "more_body": False}

    async def send(message):
        pass

    alone = await per_call_us_async(lambda: bare(scope, receive, send), seconds)
    with_mw = await per_call_us_async(lambda: wrapped(scope, receive, send), seconds)
    return [["middleware", "`RequestContext` (ids, access log, metrics, common headers)", f"{with_mw - alone:.1f}"]]


async def hop_rows(seconds: float) -> tuple[list[list[str]], object]:
    from app.render_queue import RenderQueue
    loop = asyncio.get_running_loop()
    pool = concurrent.futures.ThreadPoolExecutor(2)
    queue = RenderQueue(16, 10.0)

    def noop(*_):
        return None

    rows = [["hop", "asyncio → thread pool → asyncio (`run_in_executor` of a no-op)",
             f"{await per_call_us_async(lambda: loop.run_in_executor(pool, noop), seconds):.1f}"],
            ["hop", "asyncio → render thread → asyncio (`RenderQueue.call` of a no-op)",
             f"{await per_call_us_async(lambda: queue.call(noop), seconds):.1f}"]]
    pool.shutdown()
    return rows, queue


class _Client:
    """Drives an ASGI app with one request at a time, no socket: (status, headers, body)."""

    def __init__(self, app):
        self.app = app

    async def post(self, path: str, body: bytes, headers: list[tuple[bytes, bytes]] = ()) -> tuple[int, dict, bytes]:
        scope = {"type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1", "method": "POST",
                 "scheme": "http", "path": path, "raw_path": path.encode(), "root_path": "", "query_string": b"",
                 "headers": [(b"host", b"bench"), (b"content-type", b"application/json"),
                             (b"content-length", str(len(body)).encode()), *headers],
                 "client": ("127.0.0.1", 1), "server": ("127.0.0.1", 80)}
        sent = False
        out = {"status": 0, "headers": {}, "body": []}

        async def receive():
            nonlocal sent
            if sent:
                await asyncio.sleep(3600)
            sent = True
            return {"type": "http.request", "body": body, "more_body": False}

        async def send(message):
            if message["type"] == "http.response.start":
                out["status"] = message["status"]
                out["headers"] = {k.decode().lower(): v.decode() for k, v in message.get("headers", [])}
            elif message["type"] == "http.response.body":
                out["body"].append(message.get("body", b""))

        await self.app(scope, receive, send)
        return out["status"], out["headers"], b"".join(out["body"])


async def app_rows(scene_dict: dict, seconds: float, frames: int) -> list[list[str]]:
    """The whole request path in process: 304 by ETag, and full renders against the render thread alone."""
    from app.main import create_app
    from app.settings import Settings
    from renderer.encode import encode_image
    from renderer.scene import Scene
    app = create_app(Settings(result_cache_bytes=0))
    client = _Client(app)
    body = json.dumps(scene_dict).encode()
    rows = []
    async with app.router.lifespan_context(app):
        _quiet_access_log()
        status, headers, _ = await client.post("/render", body)
        assert status == 200, status
        etag = headers["etag"]

        async def not_modified():
            s, _, _ = await client.post("/render", body, [(b"if-none-match", etag.encode())])
            assert s == 304, s
        rows.append(["whole path", "POST /render answered 304 by its ETag (all but render and encode)",
                     f"{await per_call_us_async(not_modified, seconds):.1f}"])

        queue = app.state.render.queue
        bodies = [json.dumps(spun(scene_dict, i)).encode() for i in range(frames + 1)]
        scenes = [Scene.model_validate_json(b) for b in bodies]
        http, direct = [], []
        for i in range(frames + 1):
            sc = scenes[i]
            t0 = time.perf_counter()
            await queue.call(lambda r: encode_image(r.render(sc).pixels, sc.output))
            t1 = time.perf_counter()
            s, _, _ = await client.post("/render", bodies[i])
            t2 = time.perf_counter()
            assert s == 200, s
            if i:
                direct.append((t1 - t0) * 1e6)
                http.append((t2 - t1) * 1e6)
        rows.append(["whole path", "POST /render, rendered (each body a new spin of the sphere)", f"{median(http):.0f}"])
        rows.append(["whole path", "… the same scenes rendered and encoded on the render thread directly",
                     f"{median(direct):.0f}"])
        rows.append(["whole path", "… the difference: the request path around the render",
                     f"{median(http) - median(direct):.0f}"])
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    scene_argument(ap)
    ap.add_argument("--seconds", type=float, default=0.3, help="time spent on each row (default 0.3)")
    ap.add_argument("--frames", type=int, default=15, help="full renders timed each way (default 15)")
    results_argument(ap, "request-path")
    args = ap.parse_args()
    with open(args.scene, "rb") as f:
        body = f.read()
    scene_dict = load_scene(args.scene)
    with results_to(args.out):
        rows = parse_rows(body, args.seconds)
        more, _ = model_rows(body, args.seconds)
        rows += more

        async def run_async():
            r = await middleware_rows(body, args.seconds)
            hops, queue = await hop_rows(args.seconds)
            queue.close()
            return r + hops + await app_rows(scene_dict, args.seconds, args.frames)
        rows += asyncio.run(run_async())
        load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
        print(f"# bench/request_path — {machine()}, commit {git_revision()}, load average {load}\n")
        print(f"The bench scene's body ({len(body):,} bytes, `{os.path.relpath(args.scene)}`); µs per call, medians "
              f"of batches (`python -m bench.request_path.run`).\n")
        print(markdown_table(["stage", "what", "µs"], rows))
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
