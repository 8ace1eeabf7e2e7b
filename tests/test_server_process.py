"""A real uvicorn process on a loopback port, and the `shaded` command line."""
from __future__ import annotations

import io
import json
import subprocess
import sys
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from support.serving import ROOT, uvicorn_server

pytestmark = pytest.mark.gl


def test_uvicorn_serves_renders():
    with uvicorn_server() as url:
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
