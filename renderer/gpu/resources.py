"""GPU resources reused across renders: geometry buffers and framebuffers.

Geometry is uploaded once per distinct tessellation (`geometry_key`), and
only the attributes some program actually reads are uploaded; vertex arrays
are made per (geometry, program). Framebuffers are kept per (size, samples).
Both live in the renderer's byte-bounded caches (`gpu.cache.LRU`) and say
what they hold (`nbytes`).
"""
from __future__ import annotations

import numpy as np
import moderngl

from ..geometry import FLAT_ATTRIBUTES, Surface, bounds, flat_arrays, surface_bytes
from ..geometry import tangents
from .cache import LRU

# moderngl keeps Python's GIL inside each GL call, and llvmpipe zero-fills a new buffer, copies
# its data and shades and bins a draw's vertices inside the call itself: one 90 MB buffer held the
# GIL 45-60 ms, one draw of 7.4 M vertices 141 ms, while the event loop waited. So de-indexed
# corners and indices are kept in pieces of PIECE_VERTICES (a whole number of triangles), each
# its own buffers and vertex array and one draw call of a few milliseconds, between which other
# threads run; the smooth variant's vertex attributes, indexed across the whole surface, are
# written in UPLOAD_SLICE_BYTES slices. Consecutive pieces rasterise the same triangles in the
# same order as one draw.
PIECE_VERTICES = 3 * (1 << 17)
UPLOAD_SLICE_BYTES = 8 << 20


def upload(ctx: moderngl.Context, data: np.ndarray) -> moderngl.Buffer:
    """A GL buffer holding contiguous `data`, written in slices of UPLOAD_SLICE_BYTES."""
    raw = memoryview(np.ascontiguousarray(data)).cast("B")
    if raw.nbytes <= UPLOAD_SLICE_BYTES:
        return ctx.buffer(raw)
    buf = ctx.buffer(reserve=raw.nbytes)
    for start in range(0, raw.nbytes, UPLOAD_SLICE_BYTES):
        buf.write(raw[start:start + UPLOAD_SLICE_BYTES], offset=start)
    return buf


def _pieces(ctx: moderngl.Context, data: np.ndarray, rows: int) -> list[moderngl.Buffer]:
    """Buffers of consecutive `rows`-row pieces of `data` (n, k)."""
    return [upload(ctx, data[i:i + rows]) for i in range(0, max(len(data), 1), rows)]


class VertexArrays:
    """One geometry's vertex arrays for one program and variant: a piece each, drawn in order."""

    def __init__(self, vaos: list[moderngl.VertexArray]):
        self.vaos = vaos

    def render(self, instances: int = 1) -> None:
        for vao in self.vaos:
            vao.render(moderngl.TRIANGLES, instances=instances)

    def release(self) -> None:
        for vao in self.vaos:
            vao.release()


class InstanceLayout:
    """Per-instance attributes interleaved in one buffer: (name, float32 components) in order.

    `pack` writes rows (n, components) of float32; `content` gives the vertex-array entry
    of one program, skipping (as padding) the attributes its compiler dropped.
    """

    def __init__(self, fields: list[tuple[str, int]]):
        self.fields = fields
        self.width = sum(c for _, c in fields)

    def pack(self, columns: dict[str, np.ndarray]) -> np.ndarray:
        """columns: name → (n, components) float; the (n, width) float32 rows."""
        return np.concatenate([np.asarray(columns[name], dtype=np.float32).reshape(-1, c)
                               for name, c in self.fields], axis=1)

    def content(self, program: moderngl.Program, buffer: moderngl.Buffer) -> tuple:
        read = [n for n, _ in self.fields if isinstance(program.get(n, None), moderngl.Attribute)]
        fmt = " ".join(f"{c}f" if n in read else f"{4 * c}x" for n, c in self.fields) + "/i"
        return (buffer, fmt, *read)

    def upload(self, ctx: moderngl.Context, columns: dict[str, np.ndarray]) -> moderngl.Buffer:
        return upload(ctx, self.pack(columns))


class GpuGeometry:
    """One tessellation on the GPU, in a smooth (indexed) and a flat (de-indexed) variant.

    The CPU side keeps only the indexed surface: de-indexed (flat) corners
    and tangents are made for an upload and dropped once the buffers hold
    them (a flat 4 M-triangle sphere's corners are 0.5 GB in float32), and
    made again only if a later program reads an attribute not uploaded yet.
    Flat attributes and the index buffer are kept in pieces (PIECE_VERTICES).
    """

    def __init__(self, ctx: moderngl.Context, surface: Surface):
        self.ctx = ctx
        self.surface = surface
        self.local_bounds = bounds(surface)               # (2, 3)
        self._buffers: dict[tuple[str, str], list[moderngl.Buffer]] = {}
        self._index: list[moderngl.Buffer] | None = None
        self._vaos: dict[tuple, VertexArrays] = {}
        self._surface_bytes = surface_bytes(surface)
        self.uploads = 0

    @property
    def nbytes(self) -> int:
        """Bytes held: the surface's arrays and every buffer uploaded from it."""
        held = [b for bufs in self._buffers.values() for b in bufs] + (self._index or [])
        return self._surface_bytes + sum(b.size for b in held)

    def _arrays(self, variant: str, names: list[str]) -> dict[str, np.ndarray]:
        """Transient CPU arrays of the attributes `names` of one variant, each (n or 3m, k)."""
        out: dict[str, np.ndarray] = {}
        tangent_names = tangents.SMOOTH_ATTRIBUTES + tangents.FLAT_ATTRIBUTES
        if any(n in tangent_names for n in names):
            build = tangents.flat_arrays if variant == "flat" else tangents.smooth_arrays
            out.update({k: v for k, v in build(self.surface).items() if k in names})
        base = [n for n in names if n not in tangent_names]
        if variant == "flat":
            out.update(flat_arrays(self.surface, [n for n in base if n in FLAT_ATTRIBUTES]))
        else:
            smooth = {"a_position": self.surface.positions, "a_normal": self.surface.normals,
                      "a_uv": self.surface.uvs, "a_color": self.surface.colors}
            out.update({n: smooth[n] for n in base})
        return out

    def _upload(self, variant: str, names: list[str]) -> None:
        missing = [n for n in names if (variant, n) not in self._buffers]
        if not missing:
            return
        arrays = self._arrays(variant, missing)
        for name in missing:
            data = np.ascontiguousarray(arrays.pop(name), dtype=np.float32)
            self._buffers[(variant, name)] = (_pieces(self.ctx, data, PIECE_VERTICES) if variant == "flat"
                                              else [upload(self.ctx, data)])
            self.uploads += 1

    def vertex_array(self, program: moderngl.Program, program_key: tuple, flat: bool) -> VertexArrays:
        key = (program_key, flat)
        vaos = self._vaos.get(key)
        if vaos is None:
            vaos = self._vaos[key] = self._make_arrays(program, flat, [])
        return vaos

    def instanced_arrays(self, program: moderngl.Program, flat: bool, instances: moderngl.Buffer,
                         layout: InstanceLayout) -> VertexArrays:
        """Vertex arrays that also read per-instance attributes (divisor 1) from `instances`.

        Not cached: the instance buffer is the frame's; the caller releases both.
        """
        return self._make_arrays(program, flat, [layout.content(program, instances)])

    def _make_arrays(self, program: moderngl.Program, flat: bool, extra: list) -> VertexArrays:
        variant = "flat" if flat else "smooth"
        names = ["a_position", "a_uv"] + (["a_face_normal", "a_centroid", "a_face_color"] if flat
                                          else ["a_normal", "a_color"])
        names += list(tangents.FLAT_ATTRIBUTES if flat else tangents.SMOOTH_ATTRIBUTES)
        read = [n for n in names if isinstance(program.get(n, None), moderngl.Attribute)]
        self._upload(variant, read)

        def content(piece: int) -> list:
            return [(self._buffers[(variant, n)][0 if not flat else piece],
                     "2f" if n in tangents.TWO_COMPONENT else "3f", n) for n in read] + extra
        if flat:
            count = -(-3 * len(self.surface.faces) // PIECE_VERTICES)
            return VertexArrays([self.ctx.vertex_array(program, content(k)) for k in range(max(count, 1))])
        if self._index is None:
            faces = np.ascontiguousarray(self.surface.faces, dtype=np.uint32)
            self._index = _pieces(self.ctx, faces, PIECE_VERTICES // 3)
            self.uploads += 1
        return VertexArrays([self.ctx.vertex_array(program, content(0), index_buffer=index, index_element_size=4)
                             for index in self._index])

    def forget_program(self, program_key: tuple) -> None:
        for key in [k for k in self._vaos if k[0] == program_key]:
            self._vaos.pop(key).release()

    def release(self) -> None:
        for vaos in self._vaos.values():
            vaos.release()
        for bufs in self._buffers.values():
            for buf in bufs:
                buf.release()
        for buf in self._index or []:
            buf.release()
        self._vaos.clear()
        self._buffers.clear()
        self._index = None


class Framebuffers:
    """Colour + depth targets per (width, height, samples), with a resolve target for MSAA."""

    def __init__(self, ctx: moderngl.Context, capacity: int = 4, max_bytes: int | None = None):
        self.ctx = ctx
        self.cache = LRU(capacity, self._release, max_bytes, size_of=self._entry_bytes)

    @classmethod
    def _entry_bytes(cls, entry) -> int:
        color = entry[2]
        return cls.nbytes(*color.size, max(color.samples, 1))

    @staticmethod
    def _release(entry) -> None:
        for obj in entry:
            if obj is not None:
                obj.release()

    @staticmethod
    def nbytes(width: int, height: int, samples: int) -> int:
        """RGBA8 colour and 32-bit depth per sample, and an RGBA8 resolve target under MSAA."""
        return width * height * (8 * samples + (4 if samples > 1 else 0))

    def get(self, width: int, height: int, samples: int):
        """(draw framebuffer, resolve framebuffer or None, colour, depth, resolve colour or None)."""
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
