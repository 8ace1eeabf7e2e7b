"""Where each microsecond of a request goes between the socket and the render thread, in process.

    python -m bench.request_path.run [SCENE] [--rounds 25] [--batch-ms 40] [--frames 15]
                                     [--out bench/results/request-path.md]

For the bench scene's body (the file's bytes as a client sends them) it
times each of these alone, µs per call, in rounds that time one batch of
every row in turn (so that the machine's load reaches every row alike):

* parsing: `json.loads` (what app/body.py uses), `pydantic_core.from_json`,
  and orjson and msgspec where they are installed (a row says when not);
* validation: `renderer.admission.validate` of the parsed value (what
  the routes call), `Scene.model_validate` of it (no price), the admission
  price (`renderer.cost.estimate`) alone, and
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


class Timings:
    """Rows timed in rotation: every round times one batch of each row, so that a change in the machine's
    load reaches every row alike; a row's figure is the median over rounds of µs per call."""

    def __init__(self, rounds: int, batch_s: float):
        self.rounds, self.batch_s = rounds, batch_s
        self.rows: dict[str, tuple[Callable[[], object], bool]] = {}

    def add(self, key: str, fn: Callable[[], object], is_async: bool = False) -> None:
        self.rows[key] = (fn, is_async)

    @staticmethod
    async def _batch(fn, is_async: bool, n: int) -> float:
        t0 = time.perf_counter()
        if is_async:
            for _ in range(n):
                await fn()
        else:
            for _ in range(n):
                fn()
        return (time.perf_counter() - t0) / n * 1e6

    async def run(self) -> dict[str, float]:
        sizes = {}
        for key, (fn, is_async) in self.rows.items():
            await self._batch(fn, is_async, 1)                       # warm
            one = max(await self._batch(fn, is_async, 3), 0.1) / 1e6
            sizes[key] = max(1, int(self.batch_s / one))
        keys = list(self.rows)
        times: dict[str, list[float]] = {k: [] for k in keys}
        for r in range(self.rounds):
            for key in keys[r % len(keys):] + keys[:r % len(keys)]:
                fn, is_async = self.rows[key]
                times[key].append(await self._batch(fn, is_async, sizes[key]))
        return {k: statistics.median(v) for k, v in times.items()}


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


def add_parsers(t: Timings, body: bytes) -> list[tuple[str, str, str]]:
    """(stage, what, key) of the parsing rows, each registered with `t` (or "not installed")."""
    from pydantic_core import from_json
    t.add("json", lambda: json.loads(body))
    t.add("from_json", lambda: from_json(body))
    rows = [("parse", "`json.loads` (app/body.py today)", "json"),
            ("parse", "`pydantic_core.from_json` (installed with pydantic)", "from_json")]
    orjson, msgspec = _optional("orjson"), _optional("msgspec")
    if orjson:
        t.add("orjson", lambda: orjson.loads(body))
    if msgspec:
        t.add("msgspec", lambda: msgspec.json.decode(body))
    rows.append(("parse", f"`orjson.loads`{_version(orjson)}", "orjson" if orjson else ""))
    rows.append(("parse", f"`msgspec.json.decode`{_version(msgspec)}", "msgspec" if msgspec else ""))
    return rows


def add_model(t: Timings, body: bytes) -> list[tuple[str, str, str]]:
    """The validation, scan and ETag rows."""
    from app.json_bounds import ShapeScanner
    from app.result_cache import scene_etag
    from renderer import admission, cost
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

    t.add("admit", lambda: admission.validate(value))
    t.add("validate", lambda: Scene.model_validate(value))
    t.add("cost", lambda: cost.estimate(scene))
    t.add("validate_json", lambda: Scene.model_validate_json(body))
    t.add("scan", lambda: ShapeScanner(limits).feed(body))
    t.add("etag", lambda: scene_etag(scene, salt))
    t.add("dump", lambda: scene.model_dump_json())
    t.add("blake", blake)
    return [("validate", "`renderer.admission.validate` of the parsed value (what the routes call: the model "
                         "and its admission price)", "admit"),
            ("validate", "… `Scene.model_validate` alone (no price)", "validate"),
            ("validate", "`renderer.cost.estimate` of the scene (the admission price)", "cost"),
            ("validate", "`Scene.model_validate_json` of the bytes (parse included, no price)", "validate_json"),
            ("scan", "`ShapeScanner.feed` of the body (app/json_bounds.py)", "scan"),
            ("ETag", "`scene_etag` (app/result_cache.py), all of it", "etag"),
            ("ETag", "… its `model_dump_json` alone", "dump"),
            ("ETag", f"… its BLAKE2b of the {len(dump):,}-byte dump alone", "blake")]


def _quiet_access_log() -> None:
    """The service's logging (app/logs.py: JSON lines) with its stream sent to /dev/null."""
    from app.logs import log_config
    logging.config.dictConfig(log_config("json", "info"))
    sink = open(os.devnull, "w")
    for h in logging.getLogger("shaded").handlers:
        h.setStream(sink)


def add_middleware(t: Timings, body: bytes) -> None:
    """`bare` (an ASGI app that only answers) and `middleware` (it inside RequestContext)."""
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

    t.add("bare", lambda: bare(scope, receive, send), is_async=True)
    t.add("middleware", lambda: wrapped(scope, receive, send), is_async=True)


def add_hops(t: Timings, queue, pool) -> list[tuple[str, str, str]]:
    loop = asyncio.get_running_loop()

    def noop(*_):
        return None

    t.add("pool_hop", lambda: loop.run_in_executor(pool, noop), is_async=True)
    t.add("render_hop", lambda: queue.call(noop), is_async=True)
    return [("hop", "asyncio → thread pool → asyncio (`run_in_executor` of a no-op)", "pool_hop"),
            ("hop", "asyncio → render thread → asyncio (`RenderQueue.call` of a no-op)", "render_hop")]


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


async def measure(body: bytes, scene_dict: dict, rounds: int, batch_s: float, frames: int) -> list[list[str]]:
    """Every row, inside one running app (its render queue is the one the hop rows use)."""
    from app.main import create_app
    from app.settings import Settings
    from renderer.encode import encode_image
    from renderer.scene import Scene
    app = create_app(Settings(result_cache_bytes=0))
    client = _Client(app)
    pool = concurrent.futures.ThreadPoolExecutor(2)
    t = Timings(rounds, batch_s)
    async with app.router.lifespan_context(app):
        _quiet_access_log()
        status, headers, _ = await client.post("/render", body)
        assert status == 200, status
        etag = headers["etag"]

        async def not_modified():
            s, _, _ = await client.post("/render", body, [(b"if-none-match", etag.encode())])
            assert s == 304, s

        spec = add_parsers(t, body) + add_model(t, body)
        add_middleware(t, body)
        spec += add_hops(t, app.state.render.queue, pool)
        t.add("not_modified", not_modified, is_async=True)
        us = await t.run()
        rows = [[stage, what, f"{us[key]:.1f}" if key else "not installed"] for stage, what, key in spec]
        rows.insert(len(spec) - 2, ["middleware", "`RequestContext` (ids, access log, metrics, common headers), "
                                    "less the app inside it", f"{us['middleware'] - us['bare']:.1f}"])
        rows.append(["whole path", "POST /render answered 304 by its ETag (all but the render and the encode)",
                     f"{us['not_modified']:.1f}"])

        # Full renders: each body a new spin of the sphere (no cache can answer), over the app and on the
        # render thread directly, alternating frame by frame.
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
    pool.shutdown()
    return rows


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    scene_argument(ap)
    ap.add_argument("--rounds", type=int, default=25, help="rounds of one batch per row (default 25)")
    ap.add_argument("--batch-ms", type=float, default=40.0, help="a batch's length (default 40 ms)")
    ap.add_argument("--frames", type=int, default=15, help="full renders timed each way (default 15)")
    results_argument(ap, "request-path")
    args = ap.parse_args()
    with open(args.scene, "rb") as f:
        body = f.read()
    scene_dict = load_scene(args.scene)
    with results_to(args.out):
        rows = asyncio.run(measure(body, scene_dict, args.rounds, args.batch_ms / 1e3, args.frames))
        load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
        print(f"# bench/request_path — {machine()}, commit {git_revision()}, load average {load}\n")
        print(f"The bench scene's body ({len(body):,} bytes, `{os.path.relpath(args.scene)}`); µs per call, the median "
              f"over {args.rounds} rounds that each time one batch of every row in turn "
              f"(`python -m bench.request_path.run`).\n")
        print(markdown_table(["stage", "what", "µs"], rows))
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
