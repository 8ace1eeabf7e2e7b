"""The headless OpenGL context: moderngl through EGL.

Mesa's llvmpipe where there is no GPU, the NVIDIA driver where one exists;
the same code either way. A context is current on the thread that made it:
only the render thread calls :func:`create_context`.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import dataclasses
import os
from typing import Callable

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


def gl_finish(ctx: moderngl.Context) -> tuple[Callable[[], None], str]:
    """A glFinish that lets other Python threads run while the driver works, and its name.

    moderngl's calls keep the GIL, and on llvmpipe the rasterisation of a
    whole frame runs inside glFinish (on the calling thread, or waited for
    there): through moderngl a large render would stall the event loop for
    its whole length (a 2048² frame with 4096² PCF shadows kept /healthz
    waiting 1.9 s). ctypes releases the GIL around a foreign call, so the
    same glFinish, taken from EGL's eglGetProcAddress (which resolves core
    functions for the current context, Mesa and NVIDIA alike), does not.
    Where it cannot be resolved (another backend), moderngl's finish is
    used and the name says so.
    """
    if os.environ.get("SHADED_GL_BACKEND", "egl") == "egl":
        name = ctypes.util.find_library("EGL") or "libEGL.so.1"
        try:
            egl = ctypes.CDLL(name)
        except OSError:
            egl = None
        if egl is not None:
            egl.eglGetProcAddress.restype = ctypes.c_void_p
            egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
            address = egl.eglGetProcAddress(b"glFinish")
            if address:
                return ctypes.CFUNCTYPE(None)(address), "glFinish through ctypes (GIL released)"
    return ctx.finish, "moderngl finish (GIL held)"
