"""Measure the rates renderer/memory.py estimates a request's peak memory with, on this machine.

    .venv/bin/python -m bench.memory_rates            # prints each rate beside the constant in force

Each measurement runs in a fresh process and reads its peak resident set
(VmHWM) before and after one stage, so that what the interpreter and the GL
driver hold at start is left out: a JSON body's parse and validation per
body byte (inline arrays, the worst kind of body: a Python float or int per
number), a render's geometry per triangle (smooth and flat, whose corners
are de-indexed), its frame per pixel (with and without 4× multisampling),
the decoded texels per texel, and the encode per pixel. The constants are
the largest of the runs, rounded up.
"""
from __future__ import annotations

import json
import multiprocessing as mp
import sys


def _hwm() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("no VmHWM")


def _reset_hwm() -> None:
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")


def _body(triangles: int) -> bytes:
    verts = [[i % 97 * 0.01, i % 89 * 0.01, i % 83 * 0.01] for i in range(triangles // 2 + 2)]
    faces = [[i % len(verts), (i + 1) % len(verts), (i + 2) % len(verts)] for i in range(triangles)]
    return json.dumps({"width": 8, "height": 8, "objects": [{"shape": "mesh", "vertices": verts, "faces": faces}]}
                      ).encode()


def _parse(q, triangles: int) -> None:
    from app.body import parse_json, validate_scene

    raw = _body(triangles)
    import gc
    gc.collect()
    _reset_hwm()
    base = _hwm()
    scene = validate_scene(parse_json(raw))
    q.put(("parse per body byte", (_hwm() - base) / len(raw), len(raw), scene.objects[0].triangle_count()))


def _render(q, what: str, data: dict, per: int) -> None:
    from renderer.pipeline import Renderer
    from renderer.scene import Scene

    r = Renderer()
    scene = Scene.model_validate(data)
    r.render(Scene.model_validate({"width": 8, "height": 8}))        # the context and a first program
    _reset_hwm()
    base = _hwm()
    frame = r.render(scene)
    if what.startswith("encode"):
        from renderer.encode import encode_image
        _reset_hwm()
        base = _hwm()
        encode_image(frame.pixels, scene.output)
    q.put((what, (_hwm() - base) / per, per, None))


def _run(target, *args):
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=target, args=(q, *args))
    p.start()
    out = q.get(timeout=600)
    p.join()
    return out


def main() -> int:
    from renderer import memory

    side = 2048
    rows = [
        _run(_parse, 500_000),
        _run(_render, "smooth geometry per triangle", {"width": 16, "height": 16, "objects": [
            {"shape": "sphere", "segments": 2048, "rings": 512}]}, 2 * 2048 * 512),
        _run(_render, "flat geometry per triangle", {"width": 16, "height": 16, "shading": "flat", "objects": [
            {"shape": "sphere", "segments": 2048, "rings": 512}]}, 2 * 2048 * 512),
        _run(_render, "frame per pixel", {"width": side, "height": side, "objects": [{"shape": "box"}]}, side * side),
        _run(_render, "frame per pixel, 4 samples", {"width": side, "height": side, "output": {"samples": 4},
                                                     "objects": [{"shape": "box"}]}, side * side),
        _run(_render, "encode per pixel (png)", {"width": side, "height": side, "objects": [{"shape": "box"}]},
             side * side),
    ]
    constants = {"parse per body byte": memory.PARSE_PER_BODY_BYTE,
                 "smooth geometry per triangle": memory.SMOOTH_PER_TRIANGLE,
                 "flat geometry per triangle": memory.FLAT_PER_TRIANGLE,
                 "frame per pixel": memory.FRAME_PER_PIXEL,
                 "frame per pixel, 4 samples": memory.FRAME_PER_PIXEL + 4 * memory.FRAME_PER_SAMPLE,
                 "encode per pixel (png)": memory.ENCODE_PER_PIXEL}
    for what, rate, per, _ in rows:
        print(f"{what:32s} measured {rate:8.1f} B  (over {per:,})   in force {constants[what]:8.1f} B")
    return 0


if __name__ == "__main__":
    sys.exit(main())
