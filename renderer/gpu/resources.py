"""GPU resources reused across renders: geometry buffers and framebuffers.

Geometry is uploaded once per distinct tessellation (`geometry_key`), and
only the attributes some program actually reads are uploaded; vertex arrays
are made per (geometry, program). Framebuffers are kept per (size, samples).
"""
from __future__ import annotations

import numpy as np
import moderngl

from ..geometry import Surface, bounds, flat_arrays
from ..geometry import tangents
from .programs import LRU


class GpuGeometry:
    """One tessellation on the GPU, in a smooth (indexed) and a flat (de-indexed) variant."""

    def __init__(self, ctx: moderngl.Context, surface: Surface):
        self.ctx = ctx
        self.surface = surface
        self.local_bounds = bounds(surface)               # (2, 3)
        self._flat: dict[str, np.ndarray] | None = None
        self._tangents: dict[str, dict[str, np.ndarray]] = {}
        self._buffers: dict[tuple[str, str], moderngl.Buffer] = {}
        self._index: moderngl.Buffer | None = None
        self._vaos: dict[tuple, moderngl.VertexArray] = {}
        self.uploads = 0

    def _array(self, variant: str, name: str) -> np.ndarray:
        if name in tangents.SMOOTH_ATTRIBUTES + tangents.FLAT_ATTRIBUTES:
            if variant not in self._tangents:
                build = tangents.flat_arrays if variant == "flat" else tangents.smooth_arrays
                self._tangents[variant] = build(self.surface)
            return self._tangents[variant][name]
        if variant == "flat":
            if self._flat is None:
                self._flat = flat_arrays(self.surface)
            return self._flat[name]
        return {"a_position": self.surface.positions, "a_normal": self.surface.normals,
                "a_uv": self.surface.uvs}[name]

    def _buffer(self, variant: str, name: str) -> moderngl.Buffer:
        key = (variant, name)
        buf = self._buffers.get(key)
        if buf is None:
            data = np.ascontiguousarray(self._array(variant, name), dtype=np.float32)
            buf = self.ctx.buffer(data.tobytes())
            self._buffers[key] = buf
            self.uploads += 1
        return buf

    def vertex_array(self, program: moderngl.Program, program_key: tuple, flat: bool) -> moderngl.VertexArray:
        key = (program_key, flat)
        vao = self._vaos.get(key)
        if vao is not None:
            return vao
        variant = "flat" if flat else "smooth"
        names = ["a_position", "a_uv"] + (["a_face_normal", "a_centroid"] if flat else ["a_normal"])
        names += list(tangents.FLAT_ATTRIBUTES if flat else tangents.SMOOTH_ATTRIBUTES)
        content = []
        for name in names:
            if isinstance(program.get(name, None), moderngl.Attribute):
                fmt = "2f" if name in tangents.TWO_COMPONENT else "3f"
                content.append((self._buffer(variant, name), fmt, name))
        index = None
        if not flat:
            if self._index is None:
                self._index = self.ctx.buffer(np.ascontiguousarray(self.surface.faces, dtype=np.uint32).tobytes())
                self.uploads += 1
            index = self._index
        vao = self.ctx.vertex_array(program, content, index_buffer=index, index_element_size=4)
        self._vaos[key] = vao
        return vao

    def forget_program(self, program_key: tuple) -> None:
        for key in [k for k in self._vaos if k[0] == program_key]:
            self._vaos.pop(key).release()

    def release(self) -> None:
        for vao in self._vaos.values():
            vao.release()
        for buf in self._buffers.values():
            buf.release()
        if self._index is not None:
            self._index.release()
        self._vaos.clear()
        self._buffers.clear()
        self._index = None


class Framebuffers:
    """Colour + depth targets per (width, height, samples), with a resolve target for MSAA."""

    def __init__(self, ctx: moderngl.Context, capacity: int = 4):
        self.ctx = ctx
        self.cache = LRU(capacity, self._release)

    @staticmethod
    def _release(entry) -> None:
        for obj in entry:
            if obj is not None:
                obj.release()

    def get(self, width: int, height: int, samples: int):
        """(draw framebuffer, resolve framebuffer or None, attachments...)."""
        def make():
            size = (width, height)
            color = self.ctx.renderbuffer(size, 4, samples=samples if samples > 1 else 0)
            depth = self.ctx.depth_renderbuffer(size, samples=samples if samples > 1 else 0)
            fbo = self.ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
            if samples > 1:
                rcolor = self.ctx.renderbuffer(size, 4)
                resolve = self.ctx.framebuffer(color_attachments=[rcolor])
                return (fbo, resolve, color, depth, rcolor)
            return (fbo, None, color, depth, None)
        return self.cache.get((width, height, samples), make)
