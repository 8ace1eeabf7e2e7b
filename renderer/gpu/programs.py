"""Shader programs, compiled once per feature set and kept in a bounded LRU (`gpu.cache`)."""
from __future__ import annotations

from typing import Callable

import moderngl

from .cache import LRU
from .shader_source import compose, explain_compile_error


# What one linked program holds, estimated: GL reports no size. Measured on Mesa llvmpipe
# (LLVM 15, 2 cores): RSS grew 1.8 MB per main program after its first draw without shadows,
# 3.5 MB with shadow maps and 3.9 MB for the largest feature sets (textures, bump, PCF); the
# estimate is the largest, rounded up.
PROGRAM_BYTES = 4 << 20

DEPTH_PROGRAM_KEY = ("shadow_depth",)
PLANAR_PROGRAM_KEY = ("planar_mask",)


class ShaderCompileError(RuntimeError):
    """GLSL failed to compile or link: a bug in a chunk, never the user's input."""


def build_program(ctx: moderngl.Context, vertex: str, fragment: str, defines: dict[str, str]) -> moderngl.Program:
    vs, vfiles = compose(vertex, defines, "vertex")
    fs, ffiles = compose(fragment, defines, "fragment")
    try:
        return ctx.program(vertex_shader=vs, fragment_shader=fs)
    except moderngl.Error as exc:
        msg = explain_compile_error(str(exc), {**vfiles, **ffiles})
        raise ShaderCompileError(f"{vertex}/{fragment} with {sorted(defines)}: {msg}") from exc


class Programs:
    """Every program of one context, by key, in one LRU; counts what it compiles.

    Each entry is (key, program): vertex arrays are made per program key
    (`GpuGeometry.vertex_array`), and `on_release(key)` lets their owner drop
    those of an evicted program.
    """

    def __init__(self, ctx: moderngl.Context, capacity: int, max_bytes: int | None,
                 on_release: Callable[[tuple], None]):
        self.ctx = ctx
        self._on_release = on_release
        self.cache = LRU(capacity, self._release, max_bytes, size_of=lambda entry: PROGRAM_BYTES)
        self.compiles = 0

    def _release(self, entry) -> None:
        key, program = entry
        self._on_release(key)
        program.release()

    def _get(self, key: tuple, vertex: str, fragment: str,
             defines: dict[str, str] | Callable[[], dict[str, str]]) -> tuple[tuple, moderngl.Program]:
        """defines: the `#define`s, or what makes them (only on a miss: a hit needs the key alone)."""
        def make():
            self.compiles += 1
            return key, build_program(self.ctx, vertex, fragment, defines() if callable(defines) else defines)
        return self.cache.get(key, make)

    def main(self, features) -> tuple[tuple, moderngl.Program]:
        """The main pass's program of one `Features`."""
        return self._get(("main",) + features.key(), "main.vert", "main.frag", features.defines)

    def caster(self, planar: bool, instanced: bool = False, cutout: bool = False) -> tuple[tuple, moderngl.Program]:
        """The depth pass's program, or the planar-mask pass's; instanced: the model matrix
        is a per-instance attribute (USE_INSTANCED); cutout: the caster's texture cuts holes
        (USE_ALPHA_CUTOFF), so its uvs and texture are read."""
        key = PLANAR_PROGRAM_KEY if planar else DEPTH_PROGRAM_KEY
        defines = {"USE_PLANAR_PROJECTION": ""} if planar else {}
        if instanced and not planar:
            key, defines = key + ("instanced",), {**defines, "USE_INSTANCED": ""}
        if cutout:
            key, defines = key + ("cutout",), {**defines, "USE_ALPHA_CUTOFF": ""}
        return self._get(key, "shadow_depth.vert", "shadow_depth.frag", defines)
