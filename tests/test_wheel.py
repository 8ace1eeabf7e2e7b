"""The wheel as a user installs it: built from the tree, installed into a fresh venv, run elsewhere.

Nothing here imports the source tree: the venv has only the wheel and its
dependencies, and every command runs from an empty folder, so a file the
wheel fails to ship is a failing test (the shaders once were).
"""
from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import tomllib
import urllib.request
import zipfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from support.serving import free_port

ROOT = Path(__file__).resolve().parents[1]
pytestmark = [pytest.mark.gl, pytest.mark.wheel]

SCENE = {"width": 48, "height": 32, "objects": [{"shape": "sphere", "material": {"color": [1, 0.5, 0.2]}}]}


def _run(cmd, cwd, env=None, timeout=600):
    r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{cmd} failed ({r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    # `pip wheel` is what the README's install section runs; its build frontend isolates the build.
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(out), str(ROOT)], cwd=out)
    (whl,) = out.glob("shaded-*.whl")
    return whl


@pytest.fixture(scope="module")
def venv(tmp_path_factory, wheel) -> Path:
    """A fresh venv with the wheel installed; returns its bin/ folder."""
    where = tmp_path_factory.mktemp("venv")
    _run([sys.executable, "-m", "venv", str(where)], cwd=where)
    _run([str(where / "bin" / "pip"), "install", "--quiet", "--disable-pip-version-check", str(wheel)], cwd=where)
    return where / "bin"


def _clean_env() -> dict:
    """The environment without the tree on any path: what a user's shell has."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PROMETHEUS_MULTIPROC_DIR")}
    return env


def test_the_packages_listed_are_the_packages_in_the_tree():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(cfg["packages"])
    mapped = cfg["package-dir"]
    found = set()
    for top in ("app", "renderer"):
        for init in (ROOT / top).rglob("*.py"):
            if "__pycache__" not in init.parts:
                found.add(".".join(init.parent.relative_to(ROOT).parts))
    for name, folder in mapped.items():
        for sub in [ROOT / folder, *[p for p in (ROOT / folder).rglob("*") if p.is_dir()]]:
            found.add(".".join([name, *sub.relative_to(ROOT / folder).parts]))
    found.add("app.presets")
    assert listed == found


def test_the_wheel_ships_every_shader_and_playground_file(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for folder, into in (("shaders", "renderer/shaders"), ("static", "app/static")):
        for f in (ROOT / folder).rglob("*"):
            if f.is_file():
                assert f"{into}/{f.relative_to(ROOT / folder)}" in names, f
    for f in (ROOT / "app" / "presets").glob("*.json"):
        assert f"app/presets/{f.name}" in names


def test_cli_and_library_render_from_another_folder(venv, tmp_path):
    (tmp_path / "scene.json").write_text(json.dumps(SCENE))
    env = _clean_env()
    _run([str(venv / "shaded"), "render", "scene.json", "-o", "out.png"], cwd=tmp_path, env=env)
    img = np.asarray(Image.open(tmp_path / "out.png"))
    assert img.shape == (32, 48, 3) and img.max() > 100 and img[0, 0].max() == 0
    _run([str(venv / "shaded"), "render", "scene.json", "-o", "out.jpg"], cwd=tmp_path, env=env)
    assert Image.open(tmp_path / "out.jpg").format == "JPEG"
    code = ("import json, sys, renderer; from renderer import render_png; "
            "sys.stdout.buffer.write(render_png(json.load(open('scene.json'))))")
    r = subprocess.run([str(venv / "python"), "-c", code], cwd=tmp_path, env=env, capture_output=True, timeout=300)
    assert r.returncode == 0, r.stderr.decode()[-2000:]
    assert Image.open(io.BytesIO(r.stdout)).size == (48, 32)
    where = subprocess.run([str(venv / "python"), "-c", "import renderer; print(renderer.__file__)"],
                           cwd=tmp_path, env=env, capture_output=True, text=True).stdout
    assert str(ROOT) not in where and "site-packages" in where


def test_serve_from_another_folder(venv, tmp_path):
    port = free_port()
    env = {**_clean_env(), "SHADED_LOG_FORMAT": "text"}
    proc = subprocess.Popen([str(venv / "shaded"), "serve", "--port", str(port), "--workers", "1"], cwd=tmp_path,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    try:
        from support.serving import wait_ready
        wait_ready(url, proc, timeout=60)
        req = urllib.request.Request(url + "/render", data=json.dumps(SCENE).encode(),
                                     headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(req, timeout=60) as r:
            assert r.status == 200 and r.headers["Content-Type"] == "image/png"
            assert Image.open(io.BytesIO(r.read())).size == (48, 32)
        for path in ("/", "/presets", "/static/main.js", "/openapi.json"):
            with urllib.request.urlopen(url + path, timeout=30) as r:
                assert r.status == 200, path
    finally:
        proc.terminate()
        proc.wait(15)
