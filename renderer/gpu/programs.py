"""Shader programs, compiled once per feature set and kept in the renderer's bounded LRU (`gpu.cache`)."""
from __future__ import annotations

import moderngl

from .shader_source import compose, explain_compile_error


# What one linked program holds, estimated: GL reports no size. Measured on Mesa llvmpipe
# (LLVM 15, 2 cores): RSS grew 1.8 MB per main program after its first draw without shadows,
# 3.5 MB with shadow maps and 3.9 MB for the largest feature sets (textures, bump, PCF); the
# estimate is the largest, rounded up.
PROGRAM_BYTES = 4 << 20


class ShaderCompileError(RuntimeError):
    """GLSL failed to compile or link: a bug in a chunk, never the user's input."""


def build_program(ctx: moderngl.Context, vertex: str, fragment: str, defines: dict[str, str]) -> moderngl.Program:
    vs, vfiles = compose(vertex, defines, "vertex")
    fs, ffiles = compose(fragment, defines, "fragment")
    try:
        return ctx.program(vertex_shader=vs, fragment_shader=fs)
    except moderngl.Error as exc:
        msg = explain_compile_error(str(exc), vfiles if "vertex_shader" in str(exc) else ffiles)
        raise ShaderCompileError(f"{vertex}/{fragment} with {sorted(defines)}: {msg}") from exc
