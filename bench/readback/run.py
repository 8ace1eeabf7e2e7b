"""Readback of a rendered frame, measured each way: RGB against RGBA, new bytes against a reused
buffer, a pixel buffer object against a direct read.

    python -m bench.readback.run [SCENE] [--sizes 1024,2048,4096] [--repeats 10] [--out bench/results/readback.md]

The raw floor loop (bench/floor/gl_loop.py) renders the bench scene at each
size once, into an RGBA8 colour renderbuffer like the renderer's; then every
way of reading it back runs `--repeats` times in rotating order, after a
glFinish, so that only the readback is timed. The ways:

* `read` new bytes: `fbo.read(components=c)`, the bytes viewed as an array;
* `read_into` new array: a fresh `np.empty` each frame (the renderer today,
  through moderngl);
* ctypes glReadPixels, new array: the renderer's own readback
  (`renderer.gpu.context.gl_read_pixels`, GIL released), a fresh array;
* `read_into` reused array: one preallocated array for every frame;
* PBO, then `Buffer.read_into`: `fbo.read_into(pbo)` then the buffer's
  bytes into a reused array;
* PBO, then mapped: `fbo.read_into(pbo)`, glMapBufferRange (ctypes) and one
  copy of the mapped bytes into a reused array;
* RGBA, then alpha dropped: an RGBA read and the RGB copy an encoder that
  takes RGB rows would need.

A second table times what an RGBA read would need downstream, against the
RGB read the renderer makes today: the PNG Sub filter of `compression:
fast` (renderer/encode.py `_sub_filtered`) computed straight from the RGBA
array's colour channels (a strided view, no copy first), and Pillow's
`RGBX` raw mode (an RGB image from RGBA bytes, as JPEG and WebP want),
each checked byte for byte against the same step on the RGB read.

Every way's pixels are compared with the RGB `read` (the colour channels,
and alpha 255 throughout): the table says whether they are identical.
"""
from __future__ import annotations

import argparse
import ctypes
import os
import sys
import time

import numpy as np

from bench.common import git_revision, load_scene, machine, markdown_table, median, \
    results_argument, results_to, scene_argument

_GL_PIXEL_PACK_BUFFER, _GL_MAP_READ_BIT = 0x88EB, 0x0001


class Mapper:
    """glMapBufferRange / glUnmapBuffer of a pixel pack buffer through ctypes (moderngl has no map)."""

    def __init__(self):
        from renderer.gpu.context import _egl_proc
        procs = [_egl_proc(n) for n in ("glBindBuffer", "glMapBufferRange", "glUnmapBuffer")]
        if not all(procs):
            raise SystemExit("the PBO map needs the EGL backend (eglGetProcAddress)")
        self.bind = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint)(procs[0])
        self.map = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_uint, ctypes.c_ssize_t, ctypes.c_ssize_t,
                                    ctypes.c_uint)(procs[1])
        self.unmap = ctypes.CFUNCTYPE(ctypes.c_ubyte, ctypes.c_uint)(procs[2])

    def copy(self, pbo, out: np.ndarray) -> None:
        self.bind(_GL_PIXEL_PACK_BUFFER, pbo.glo)
        ptr = self.map(_GL_PIXEL_PACK_BUFFER, 0, out.nbytes, _GL_MAP_READ_BIT)
        if not ptr:
            raise RuntimeError("glMapBufferRange returned NULL")
        src = np.ctypeslib.as_array((ctypes.c_ubyte * out.nbytes).from_address(ptr))
        np.copyto(out.reshape(-1), src)
        self.unmap(_GL_PIXEL_PACK_BUFFER)
        self.bind(_GL_PIXEL_PACK_BUFFER, 0)


def ways(loop, c: int, mapper: Mapper) -> dict:
    """name → a function returning the frame as uint8 (h, w, c), row 0 at the bottom."""
    from renderer.gpu.context import gl_read_pixels
    fbo, ctx, h, w = loop.fbo, loop.ctx, loop.h, loop.w
    shape = (h, w, c)
    reused = np.empty(shape, dtype=np.uint8)
    pbo = ctx.buffer(reserve=h * w * c)
    read_pixels, _ = gl_read_pixels(ctx)

    def new_bytes():
        return np.frombuffer(fbo.read(components=c, alignment=1), dtype=np.uint8).reshape(shape)

    def new_array():
        out = np.empty(shape, dtype=np.uint8)
        fbo.read_into(out, components=c, alignment=1)
        return out

    def ctypes_new():
        out = np.empty(shape, dtype=np.uint8)
        read_pixels(fbo, out)
        return out

    def reused_array():
        fbo.read_into(reused, components=c, alignment=1)
        return reused

    def pbo_read():
        fbo.read_into(pbo, components=c, alignment=1)
        pbo.read_into(reused)
        return reused

    def pbo_map():
        fbo.read_into(pbo, components=c, alignment=1)
        mapper.copy(pbo, reused)
        return reused

    return {"`read`, new bytes": new_bytes, "`read_into`, new array": new_array,
            "ctypes glReadPixels, new array (the renderer)": ctypes_new,
            "`read_into`, reused array": reused_array, "PBO, then `Buffer.read_into`": pbo_read,
            "PBO, then mapped": pbo_map}


def measure(loop, repeats: int, mapper: Mapper) -> list[tuple[str, int, float, bool]]:
    """(way, components, median ms, pixel-identical to the RGB read) for every way."""
    reference = np.frombuffer(loop.fbo.read(components=3, alignment=1), dtype=np.uint8).reshape(loop.h, loop.w, 3)
    reference = reference.copy()
    fns = {}
    for c in (3, 4):
        for name, fn in ways(loop, c, mapper).items():
            fns[(name, c)] = fn

    def drop_alpha():
        rgba = np.empty((loop.h, loop.w, 4), dtype=np.uint8)
        loop.fbo.read_into(rgba, components=4, alignment=1)
        return np.ascontiguousarray(rgba[..., :3])
    fns[("RGBA read, then alpha dropped (a copy)", 4)] = drop_alpha

    times = {k: [] for k in fns}
    same = {}
    for k, fn in fns.items():
        px = fn()
        rgb_same = np.array_equal(px[..., :3], reference)
        alpha_ok = px.shape[2] == 3 or bool((px[..., 3] == 255).all())
        same[k] = rgb_same and alpha_ok
    keys = list(fns)
    for i in range(repeats):
        order = keys[i % len(keys):] + keys[:i % len(keys)]
        for k in order:
            loop.ctx.finish()
            t0 = time.perf_counter()
            fns[k]()
            times[k].append((time.perf_counter() - t0) * 1e3)
    return [(name, c, median(times[(name, c)]), same[(name, c)]) for (name, c) in keys]


def sub_filtered_strided(px: np.ndarray) -> np.ndarray:
    """PNG Sub-filtered rows (h, 1 + 3w) from the colour channels of px (h, w, 3 or 4), any strides."""
    h, w = px.shape[:2]
    rows = np.empty((h, 1 + 3 * w), dtype=np.uint8)
    rows[:, 0] = 1
    body = rows[:, 1:].reshape(h, w, 3)
    rgb = px[..., :3]
    body[:, 0] = rgb[:, 0]
    np.subtract(rgb[:, 1:], rgb[:, :-1], out=body[:, 1:])
    return rows


def downstream(loop, repeats: int) -> list[tuple[str, float, bool]]:
    """(step, median ms, identical to the RGB way) of readback + the encoders' first step."""
    from PIL import Image
    from renderer.encode import _sub_filtered
    h, w = loop.h, loop.w

    def read(c):
        out = np.empty((h, w, c), dtype=np.uint8)
        loop.fbo.read_into(out, components=c, alignment=1)
        return out[::-1]

    steps = {
        "RGB read + Sub filter (today)": lambda: _sub_filtered(read(3).reshape(h, w * 3), 3),
        "RGBA read + Sub filter of its colour channels": lambda: sub_filtered_strided(read(4)),
        "RGB read + Pillow RGB image": lambda: Image.frombuffer(
            "RGB", (w, h), np.ascontiguousarray(read(3)), "raw", "RGB", 0, 1).tobytes(),
        "RGBA read + Pillow RGB image (raw mode RGBX)": lambda: Image.frombytes(
            "RGB", (w, h), np.ascontiguousarray(read(4)), "raw", "RGBX", 0, 1).tobytes(),
    }
    keys = list(steps)
    out = {k: np.asarray(bytearray(steps[k]())) if isinstance(steps[k](), bytes) else steps[k]() for k in keys}
    same = {keys[1]: np.array_equal(out[keys[0]], out[keys[1]]), keys[3]: np.array_equal(out[keys[2]], out[keys[3]]),
            keys[0]: True, keys[2]: True}
    times = {k: [] for k in keys}
    for i in range(repeats):
        for k in keys[i % len(keys):] + keys[:i % len(keys)]:
            loop.ctx.finish()
            t0 = time.perf_counter()
            steps[k]()
            times[k].append((time.perf_counter() - t0) * 1e3)
    return [(k, median(times[k]), same[k]) for k in keys]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    scene_argument(ap)
    ap.add_argument("--sizes", default="1024,2048,4096")
    ap.add_argument("--repeats", type=int, default=10)
    results_argument(ap, "readback")
    args = ap.parse_args()
    from bench.floor.gl_loop import FloorLoop
    sizes = [int(s) for s in args.sizes.split(",")]
    base = load_scene(args.scene)
    with results_to(args.out):
        rows_by_size, downstream_by_size = {}, {}
        renderer_name = "?"
        for size in sizes:
            scene = dict(base, width=size, height=size)
            loop = FloorLoop(scene)
            renderer_name = loop.ctx.info["GL_RENDERER"]
            loop.render(scene)
            rows_by_size[size] = measure(loop, args.repeats, Mapper())
            downstream_by_size[size] = downstream(loop, args.repeats)
            loop.release()
        load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
        print(f"# bench/readback — {machine()}, {renderer_name}, commit {git_revision()}, load average {load}, "
              f"medians of {args.repeats} reads\n")
        print("The bench scene rendered once per size into an RGBA8 renderbuffer, then read back each way "
              "(`python -m bench.readback.run`). ms per read; \"same\": the colour channels equal the "
              "RGB `read`'s, alpha 255.\n")
        ways_seen = list(dict.fromkeys((n, c) for rows in rows_by_size.values() for n, c, _, _ in rows))
        header = ["way", "components"] + [f"{s}² ms" for s in sizes] + ["same pixels"]
        rows = []
        for name, c in ways_seen:
            cells = [name, "RGBA" if c == 4 else "RGB"]
            ok = True
            for s in sizes:
                r = next(r for r in rows_by_size[s] if (r[0], r[1]) == (name, c))
                cells.append(f"{r[2]:.2f}")
                ok = ok and r[3]
            cells.append("yes" if ok else "**no**")
            rows.append(cells)
        print(markdown_table(header, rows))
        print("\nThe readback with the step each encoder makes first (ms; \"same\": byte for byte the "
              "RGB way's output; the rows flipped by a view, as the renderer does):\n")
        steps = [k for k, _, _ in next(iter(downstream_by_size.values()))]
        rows = []
        for k in steps:
            found = [next(r for r in downstream_by_size[s] if r[0] == k) for s in sizes]
            rows.append([k] + [f"{r[1]:.2f}" for r in found] + ["yes" if all(r[2] for r in found) else "**no**"])
        print(markdown_table(["readback and step"] + [f"{s}² ms" for s in sizes] + ["same output"], rows))
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
