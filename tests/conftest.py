"""Shared fixtures and the markers' rules. GL tests never skip: a missing GL context is a failure.

Markers (pyproject.toml registers them): `gl` says a test renders through the GL path in this
process; a test without it that reaches `Renderer.render` or opens a GL context fails, so the
marker cannot drift from what the test does. `slow` is every test of the families that build,
install, attack or open a browser, plus the modules that mark themselves slow.
"""
from __future__ import annotations

import io

import numpy as np
import pytest
from fastapi.testclient import TestClient
from PIL import Image

import renderer
from renderer.scene import Scene


# The families that take minutes: each of their tests is also `slow`.
SLOW_FAMILIES = ("wheel", "container", "docs", "client", "hostile", "browser")


def pytest_collection_modifyitems(config, items):
    for item in items:
        if any(item.get_closest_marker(m) for m in SLOW_FAMILIES):
            item.add_marker(pytest.mark.slow)


class UnmarkedGL(AssertionError):
    """A test without the `gl` marker reached the GL path."""


@pytest.fixture(autouse=True)
def _gl_only_where_marked(request, monkeypatch):
    if request.node.get_closest_marker("gl") is not None:
        return
    import renderer.pipeline as pipeline

    def refuse(*_args, **_kwargs):
        raise UnmarkedGL(f"{request.node.nodeid} renders through GL: mark it `gl`")

    monkeypatch.setattr(pipeline.Renderer, "render", refuse)
    monkeypatch.setattr(pipeline, "create_context", refuse)


@pytest.fixture(scope="session")
def client():
    from app.main import create_app
    from app.settings import Settings

    with TestClient(create_app(Settings())) as c:
        yield c


def render_array(scene: dict) -> np.ndarray:
    """uint8 (h, w, c) through the library API, row 0 at the top."""
    return renderer.render(Scene.model_validate(scene))


def decode_png(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)))


@pytest.fixture
def render():
    return render_array
