"""Shared fixtures. GL tests never skip: a missing GL context is a failure."""
from __future__ import annotations

import io

import numpy as np
import pytest
from fastapi.testclient import TestClient
from PIL import Image

import renderer
from renderer.scene import Scene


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
