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
    address = _egl_proc("glFinish")
    if address:
        return ctypes.CFUNCTYPE(None)(address), "glFinish through ctypes (GIL released)"
    return ctx.finish, "moderngl finish (GIL held)"


def _egl_proc(name: str) -> int:
    """The address of a GL function for the current context through eglGetProcAddress (0: none)."""
    if os.environ.get("SHADED_GL_BACKEND", "egl") != "egl":
        return 0
    try:
        egl = ctypes.CDLL(ctypes.util.find_library("EGL") or "libEGL.so.1")
    except OSError:
        return 0
    egl.eglGetProcAddress.restype = ctypes.c_void_p
    egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    return egl.eglGetProcAddress(name.encode()) or 0


_GL_PACK_ALIGNMENT, _GL_PIXEL_PACK_BUFFER, _GL_COLOR_ATTACHMENT0 = 0x0D05, 0x88EB, 0x8CE0
_GL_RGB, _GL_RGBA, _GL_UNSIGNED_BYTE = 0x1907, 0x1908, 0x1401


def gl_read_pixels(ctx: moderngl.Context) -> tuple[Callable[[moderngl.Framebuffer, "np.ndarray"], None], str]:
    """A readback of a framebuffer's first colour attachment that lets other Python threads run, and its name.

    The function fills a C-contiguous uint8 array of shape (height, width, 3 or 4), row 0 at
    the bottom. moderngl's read_into keeps the GIL through glReadPixels, which on llvmpipe
    copies and converts the whole frame (a 4096² RGB frame: 40-300 ms on 2 cores, the event
    loop waiting all along); through ctypes, as for glFinish, the GIL is released.
    """
    procs = [_egl_proc(n) for n in ("glReadPixels", "glPixelStorei", "glReadBuffer", "glBindBuffer")]
    if not all(procs):
        return (lambda fbo, out: fbo.read_into(out, components=out.shape[2], alignment=1),
                "moderngl read_into (GIL held)")
    c_int, c_uint = ctypes.c_int, ctypes.c_uint
    read_pixels = ctypes.CFUNCTYPE(None, c_int, c_int, c_int, c_int, c_uint, c_uint, ctypes.c_void_p)(procs[0])
    pixel_store = ctypes.CFUNCTYPE(None, c_uint, c_int)(procs[1])
    read_buffer = ctypes.CFUNCTYPE(None, c_uint)(procs[2])
    bind_buffer = ctypes.CFUNCTYPE(None, c_uint, c_uint)(procs[3])

    def read(fbo: moderngl.Framebuffer, out) -> None:
        h, w, c = out.shape
        assert out.flags.c_contiguous and out.dtype.itemsize == 1, "a C-contiguous uint8 array"
        fbo.use()                                   # moderngl's own binding, so its state stays true
        read_buffer(_GL_COLOR_ATTACHMENT0)
        bind_buffer(_GL_PIXEL_PACK_BUFFER, 0)       # into client memory, not a pixel buffer
        pixel_store(_GL_PACK_ALIGNMENT, 1)
        read_pixels(0, 0, w, h, _GL_RGBA if c == 4 else _GL_RGB, _GL_UNSIGNED_BYTE, out.ctypes.data)

    return read, "glReadPixels through ctypes (GIL released)"
