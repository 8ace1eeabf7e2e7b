"""A real `shaded serve` process, and a meter for what one attack costs it.

    with hostile_server(SHADED_WORKERS="1") as srv:
        m = measure(srv, lambda: post(srv.url + "/render", body))
        assert m.result.status == 422 and m.seconds < 1.0
        assert m.rss_growth_mb < 150 and m.worst_healthz_ms < m.healthz_bound_ms

`measure` runs the attack while a watcher watches the server: one thread
samples the resident memory of the whole process tree (the server and every
child it starts) every 10 ms, another asks `/healthz` over and over on a kept
connection and records the slowest answer. Growth is the peak over the
baseline taken just before the attack, once the tree has settled (a worker
that a previous job retired is replaced in the background: its successor's
start is not this attack's growth). The watcher is a process of its own
(this module run as a script), so that an attack that keeps this process busy
(building bodies, opening thousands of sockets, many sending threads) cannot
slow the watching and be taken for the server's latency.
"""
from __future__ import annotations

import contextlib
import dataclasses
import http.client
import os
import subprocess
import sys
import threading
import time
import urllib.parse
from pathlib import Path
from typing import Any, Callable, Iterator, Optional

from support.serving import free_port, wait_ready

ROOT = Path(__file__).resolve().parents[2]

# The slowest /healthz answer an attack may cause: two limits of the design, one per kind of attack.
# While the server refuses (a shape over a bound, a body past the budget, a connection past the cap,
# a head too slow), the event loop answers within a few milliseconds: REFUSING_HEALTHZ_MS.
# While it does heavy work it accepted (validating tens of MB in a worker, tessellating and drawing
# millions of triangles, reading a gigabyte of bodies, encoding 4096² frames), the loop still never
# parses, decodes or renders, but its own render thread, I/O threads and workers fill both cores and
# page hundreds of MB in and out, and each answer waits for a core and the interpreter: 50-140 ms on
# 2 cores here, up to ≈ 120 ms more on slower CI machines: WORKING_HEALTHZ_MS.
REFUSING_HEALTHZ_MS = 100.0
WORKING_HEALTHZ_MS = 250.0


@dataclasses.dataclass
class Server:
    url: str
    proc: subprocess.Popen
    log_path: Path

    @property
    def pid(self) -> int:
        return self.proc.pid

    def rss_mb(self) -> float:
        """Resident memory of the server and all its descendants, in MiB."""
        return _tree_rss_mb(self.pid)

    def log(self) -> str:
        return self.log_path.read_text(errors="replace")


def _children(pid: int) -> list[int]:
    out = []
    task_dir = Path(f"/proc/{pid}/task")
    try:
        tasks = list(task_dir.iterdir())
    except OSError:
        return out
    for t in tasks:
        try:
            out += [int(c) for c in (t / "children").read_text().split()]
        except OSError:
            continue
    return out


def _tree(pid: int) -> list[int]:
    seen, todo = [], [pid]
    while todo:
        p = todo.pop()
        seen.append(p)
        todo += _children(p)
    return seen


def _rss_kb(pid: int) -> int:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        pass  # the process ended between listing and reading: it holds no memory now
    return 0


@contextlib.contextmanager
def hostile_server(*args: str, ready_timeout: float = 60.0, **env: str) -> Iterator[Server]:
    """`shaded serve` on a free loopback port (one worker unless SHADED_WORKERS says otherwise).

    Keyword arguments become environment variables (SHADED_* settings);
    positional ones are extra `shaded serve` arguments.
    """
    port = free_port()
    environ = {**os.environ, "SHADED_WORKERS": "1", "SHADED_LOG_FORMAT": "text", **env}
    environ.pop("PROMETHEUS_MULTIPROC_DIR", None)
    log_path = Path(os.environ.get("TMPDIR", "/tmp")) / f"shaded-hostile-{port}.log"
    with open(log_path, "wb") as log:
        proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--host", "127.0.0.1",
                                 "--port", str(port), *args], cwd=ROOT, env=environ,
                                stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + ready_timeout
        while True:
            try:
                wait_ready(url, proc, timeout=max(deadline - time.monotonic(), 0.1))
                break
            except AssertionError:
                if proc.poll() is not None or time.monotonic() >= deadline:
                    raise AssertionError(f"server did not become ready:\n{log_path.read_text()[-3000:]}")
        yield Server(url, proc, log_path)
    finally:
        proc.terminate()
        try:
            proc.wait(15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)


@dataclasses.dataclass
class Answer:
    status: int
    headers: dict
    body: bytes

    def json(self) -> Any:
        import json
        return json.loads(self.body)


def request(url: str, method: str = "POST", body: bytes = b"", headers: Optional[dict] = None,
            timeout: float = 120.0) -> Answer:
    """One request on a fresh connection; any status is returned, never raised."""
    u = urllib.parse.urlsplit(url)
    conn = http.client.HTTPConnection(u.hostname, u.port, timeout=timeout)
    try:
        hdrs = {"Content-Type": "application/json", **(headers or {})}
        conn.request(method, u.path + (f"?{u.query}" if u.query else ""), body=body, headers=hdrs)
        r = conn.getresponse()
        return Answer(r.status, {k.lower(): v for k, v in r.getheaders()}, r.read())
    finally:
        conn.close()


def post(url: str, body: bytes | str, **kw) -> Answer:
    return request(url, "POST", body.encode() if isinstance(body, str) else body, **kw)


@dataclasses.dataclass
class Measure:
    result: Any                 # what the attack returned
    seconds: float              # the attack's wall time
    rss_baseline_mb: float
    rss_peak_mb: float
    worst_healthz_ms: float     # slowest /healthz answer while the attack ran
    healthz_count: int          # /healthz answers seen while the attack ran
    healthz_errors: list        # non-200 answers or failures of /healthz
    healthz_bound_ms: Optional[float]   # what worst_healthz_ms is held to (HEALTHZ_BOUNDS), None: not bounded

    @property
    def healthz_within_bound(self) -> bool:
        assert self.healthz_bound_ms is not None, "this attack's /healthz is not bounded"
        return self.worst_healthz_ms < self.healthz_bound_ms

    @property
    def rss_growth_mb(self) -> float:
        return max(self.rss_peak_mb - self.rss_baseline_mb, 0.0)

    def row(self, name: str) -> dict:
        """One row of the hostile-input table the docs show."""
        status = getattr(self.result, "status", None)
        return {"attack": name, "status": status, "seconds": round(self.seconds, 3),
                "rss_growth_mb": round(self.rss_growth_mb, 1), "worst_healthz_ms": round(self.worst_healthz_ms, 1),
                "healthz_bound_ms": self.healthz_bound_ms}


def _watch(pid: int, host: str, port: int, healthz_timeout: float, stop: threading.Event) -> dict:
    """Sample the tree's RSS and /healthz's latency until `stop`: {baseline, peak, lat, errors}."""
    peak = [_tree_rss_mb(pid)]
    baseline = peak[0]
    lat: list[float] = []
    errors: list = []

    def sample_rss():
        # The tree is walked every 100 ms (every thread's children file of every process), the
        # resident sizes of its processes read every 10 ms: the watcher's own load stays small.
        tree, walked = _tree(pid), time.monotonic()
        while not stop.is_set():
            if time.monotonic() - walked > 0.1:
                tree, walked = _tree(pid), time.monotonic()
            peak[0] = max(peak[0], sum(_rss_kb(p) for p in tree) / 1024.0)
            stop.wait(0.01)

    def poll_healthz():
        conn = None
        while not stop.is_set():
            t0 = time.perf_counter()
            try:
                if conn is None:
                    conn = http.client.HTTPConnection(host, port, timeout=healthz_timeout)
                conn.request("GET", "/healthz")
                r = conn.getresponse()
                r.read()
                if r.status != 200:
                    errors.append(r.status)
            except (OSError, http.client.HTTPException) as exc:
                errors.append(type(exc).__name__)
                if conn is not None:
                    conn.close()
                conn = None
            lat.append((time.perf_counter() - t0) * 1e3)
            stop.wait(0.005)
        if conn is not None:
            conn.close()

    threads = [threading.Thread(target=sample_rss, daemon=True), threading.Thread(target=poll_healthz, daemon=True)]
    for t in threads:
        t.start()
    stop.wait()
    for t in threads:
        t.join(healthz_timeout + 5)
    return {"baseline": baseline, "peak": peak[0], "lat": lat, "errors": errors}


def _tree_rss_mb(pid: int) -> float:
    return sum(_rss_kb(p) for p in _tree(pid)) / 1024.0


def _settle(pid: int, timeout: float = 10.0) -> None:
    """Wait until the tree's processes have stayed the same and its RSS within 2 MiB for 0.3 s."""
    deadline = time.monotonic() + timeout
    tree, rss, since = set(_tree(pid)), _tree_rss_mb(pid), time.monotonic()
    while time.monotonic() < deadline:
        time.sleep(0.05)
        now_tree, now_rss = set(_tree(pid)), _tree_rss_mb(pid)
        if now_tree != tree or abs(now_rss - rss) > 2.0:
            tree, rss, since = now_tree, now_rss, time.monotonic()
        elif time.monotonic() - since >= 0.3:
            return
    raise AssertionError(f"the server's process tree did not settle within {timeout:g} s")


HEALTHZ_BOUNDS = {"refusing": REFUSING_HEALTHZ_MS, "working": WORKING_HEALTHZ_MS, None: None}


def measure(srv: Server, attack: Callable[[], Any], healthz_timeout: float = 30.0,
            healthz: Optional[str] = "refusing") -> Measure:
    """Run `attack()` while a watcher process samples the server's memory and its /healthz latency.

    `healthz` names the bound the attack's slowest /healthz is held to: "refusing", "working" (the
    server does heavy work it accepted), or None where the attack is about another bound (a
    recycled worker answers no /healthz for a while)."""
    _settle(srv.pid)
    u = urllib.parse.urlsplit(srv.url)
    # Run as a module from tests/, so that its own `support.` imports resolve.
    watcher = subprocess.Popen([sys.executable, "-m", "support.hostile_server", str(srv.pid), u.hostname, str(u.port),
                                str(healthz_timeout)], cwd=Path(__file__).resolve().parents[1],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert watcher.stdout.readline().strip() == "watching", "the watcher did not start"
        time.sleep(0.05)
        t0 = time.perf_counter()
        try:
            result = attack()
        finally:
            seconds = time.perf_counter() - t0
            watcher.stdin.close()           # the watcher's signal to stop and report
        import json
        seen = json.loads(watcher.stdout.read())
    finally:
        watcher.wait(healthz_timeout + 10)
    lat = seen["lat"]
    return Measure(result, seconds, seen["baseline"], seen["peak"], max(lat, default=0.0), len(lat), seen["errors"],
                   HEALTHZ_BOUNDS[healthz])


if __name__ == "__main__":
    # The watcher: `python -m support.hostile_server PID HOST PORT HEALTHZ_TIMEOUT` from tests/; it reports when stdin closes.
    import json
    stop = threading.Event()
    threading.Thread(target=lambda: (sys.stdin.read(), stop.set()), daemon=True).start()
    pid_, host_, port_, timeout_ = int(sys.argv[1]), sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
    print("watching", flush=True)
    print(json.dumps(_watch(pid_, host_, port_, timeout_, stop)), flush=True)
