"""The headless OpenGL context: moderngl through EGL.

Mesa's llvmpipe where there is no GPU, the NVIDIA driver where one exists;
the same code either way. A context is current on the thread that made it:
only the render thread calls :func:`create_context`.
"""
from __future__ import annotations

import dataclasses
import os

import moderngl


class ContextError(RuntimeError):
    """No OpenGL 4.1 context could be created."""


@dataclasses.dataclass(frozen=True)
class DeviceInfo:
    renderer: str
    vendor: str
    version: str
    max_samples: int
    max_texture_size: int


def create_context() -> tuple[moderngl.Context, DeviceInfo]:
    backend = os.environ.get("SHADED_GL_BACKEND", "egl")
    try:
        ctx = moderngl.create_context(standalone=True, backend=backend, require=410)
    except Exception as exc:  # glcontext raises bare Exceptions for every EGL failure
        raise ContextError(
            f"could not create a headless OpenGL 4.1 context through {backend.upper()}: {exc}. "
            "Install the EGL libraries (libegl1 libegl-mesa0 libgl1-mesa-dri), e.g. with `make egl`.") from exc
    info = ctx.info
    dev = DeviceInfo(
        renderer=str(info.get("GL_RENDERER")), vendor=str(info.get("GL_VENDOR")),
        version=str(info.get("GL_VERSION")), max_samples=int(ctx.max_samples),
        max_texture_size=int(info.get("GL_MAX_TEXTURE_SIZE", 4096)))
    return ctx, dev
