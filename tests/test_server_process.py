"""A real uvicorn process on a loopback port, and the `shaded` command line."""
from __future__ import annotations

import io
import json
import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_ready(url: str, proc, timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.stderr.read().decode()
        try:
            with urllib.request.urlopen(url + "/readyz", timeout=2) as r:
                if r.status == 200:
                    return
        except OSError:
            time.sleep(0.1)
    raise AssertionError("server did not become ready")


def test_uvicorn_serves_renders():
    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "uvicorn", "app.main:app", "--host", "127.0.0.1",
                             "--port", str(port)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        url = f"http://127.0.0.1:{port}"
        _wait_ready(url, proc)
        body = json.dumps({"width": 48, "height": 32, "objects": [{"shape": "torus"}]}).encode()
        req = urllib.request.Request(url + "/render", data=body, headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(req, timeout=30) as r:
            assert r.status == 200
            assert "draw;dur=" in r.headers["Server-Timing"]
            img = Image.open(io.BytesIO(r.read()))
        assert img.size == (48, 32)
        bad = urllib.request.Request(url + "/render", data=b'{"width": -1}', headers={"Content-Type": "application/json"})
        try:
            urllib.request.urlopen(bad, timeout=30)
            raise AssertionError("expected a 422")
        except urllib.error.HTTPError as e:
            assert e.code == 422
    finally:
        proc.terminate()
        proc.wait(10)


def test_cli_render(tmp_path):
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"width": 40, "height": 30, "objects": [{"shape": "cone"}]}))
    out = tmp_path / "out.png"
    r = subprocess.run([sys.executable, "-m", "app.cli", "render", str(scene), "-o", str(out), "-v"],
                       cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "draw=" in r.stderr
    img = np.asarray(Image.open(out))
    assert img.shape == (30, 40, 3) and img.max() > 0
    scene.write_text('{"width": "wide"}')
    r = subprocess.run([sys.executable, "-m", "app.cli", "render", str(scene), "-o", str(out)],
                       cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "width" in r.stderr
