"""A real shaded server (uvicorn) on a loopback port, for the benchmarks.

`ShadedServer(env)` starts `python -m uvicorn app.main:app` on a free
127.0.0.1 port, waits for /readyz and reports how long that took; `stop()`
ends it. Only loopback addresses are ever used.
"""
from __future__ import annotations

import http.client
import json
import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

from bench.common import ROOT


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class ShadedServer:
    def __init__(self, env: dict | None = None, workers: int = 1, python: str = sys.executable, timeout_s: float = 60,
                 root: Path = ROOT):
        self.port = free_port()
        full = dict(os.environ)
        full.update(env or {})
        if Path(root).resolve() != ROOT:     # another source tree: its app, not the installed one
            full["PYTHONPATH"] = str(Path(root).resolve())
        argv = [python, "-m", "uvicorn", "app.main:app", "--host", "127.0.0.1", "--port", str(self.port),
                "--log-level", "warning", "--no-access-log"]
        if workers > 1:
            argv += ["--workers", str(workers)]
        t0 = time.perf_counter()
        self.proc = subprocess.Popen(argv, cwd=root, env=full, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        self.ready_s = self._wait_ready(t0, timeout_s)

    def _wait_ready(self, t0: float, timeout_s: float) -> float:
        deadline = t0 + timeout_s
        while time.perf_counter() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited: {self.proc.stderr.read().decode()[-3000:]}")
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{self.port}/readyz", timeout=5) as r:
                    if r.status == 200:
                        return time.perf_counter() - t0
            except OSError:
                time.sleep(0.02)
        self.stop()
        raise RuntimeError("server did not become ready")

    def connection(self) -> http.client.HTTPConnection:
        return http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)

    def worker_pids(self) -> list[int]:
        """The processes that render: the server itself, or uvicorn's worker processes."""
        kids = subprocess.run(["pgrep", "-P", str(self.proc.pid)], capture_output=True, text=True).stdout.split()
        workers = []
        for k in kids:
            cmd = Path(f"/proc/{k}/cmdline").read_bytes().replace(b"\0", b" ")
            if b"resource_tracker" not in cmd:       # multiprocessing's helper renders nothing
                workers.append(int(k))
        return workers or [self.proc.pid]

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def post_render(conn: http.client.HTTPConnection, body: bytes) -> tuple[float, bytes, dict]:
    """POST /render on a kept-alive connection: (wall ms, body, headers).

    The server closes a connection idle past its keep-alive timeout (5 s), which a rotation of
    4096² frames outlasts: the connection is opened again first, outside the timed request."""
    if conn.sock is not None and _closed_by_peer(conn.sock):
        conn.close()
    if conn.sock is None:
        conn.connect()
    t0 = time.perf_counter()
    conn.request("POST", "/render", body=body, headers={"Content-Type": "application/json"})
    r = conn.getresponse()
    data = r.read()
    wall = (time.perf_counter() - t0) * 1e3
    if r.status != 200:
        raise RuntimeError(f"/render answered {r.status}: {data[:500]!r}")
    return wall, data, {k.lower(): v for k, v in r.getheaders()}


def _closed_by_peer(sock) -> bool:
    """Whether the server has closed the connection (a readable socket with nothing to read)."""
    import select
    import socket

    readable, _, _ = select.select([sock], [], [], 0)
    if not readable:
        return False
    try:
        return sock.recv(1, socket.MSG_PEEK) == b""
    except OSError:
        return True


def server_timing(header: str) -> dict[str, float]:
    out = {}
    for part in header.split(","):
        name, _, dur = part.strip().partition(";dur=")
        if dur:
            out[name] = float(dur)
    return out


def encode_scene(scene: dict) -> bytes:
    return json.dumps(scene, separators=(",", ":")).encode()
