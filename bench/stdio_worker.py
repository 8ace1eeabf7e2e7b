"""A contender in its own process (and virtual environment), driven over a pipe.

The driver writes one JSON object per line to the worker's standard input
and reads one JSON line back from the worker's protocol channel (its
original standard output; anything a library prints goes to standard
error instead, so it cannot garble the protocol):

    {"op": "setup", "scene": {...}}            → {"ok": true, "info": {...}}
    {"op": "frame", "scene": {...}}            → {"ok": true, "render_ms": …, "encode_ms": …, "bytes": n}
    {"op": "save", "scene": {...}, "path": p}  → {"ok": true} (writes the frame's PNG to p)
    {"op": "quit"}                             → exits

A contender is an object with `setup(scene) -> dict`, `render(scene) ->
pixels` (uint8 (h, w, 3), any row order the contender's `encode` expects)
and `encode(pixels) -> bytes`. Only the standard library is imported here.
"""
from __future__ import annotations

import json
import os
import sys
import time
import traceback


def serve(contender) -> None:
    proto = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    for line in sys.stdin:
        msg = json.loads(line)
        op = msg["op"]
        if op == "quit":
            break
        try:
            if op == "setup":
                reply = {"ok": True, "info": contender.setup(msg["scene"])}
            else:
                t0 = time.perf_counter()
                pixels = contender.render(msg["scene"])
                t1 = time.perf_counter()
                data = contender.encode(pixels)
                t2 = time.perf_counter()
                reply = {"ok": True, "render_ms": (t1 - t0) * 1e3, "encode_ms": (t2 - t1) * 1e3, "bytes": len(data)}
                if op == "save":
                    with open(msg["path"], "wb") as f:
                        f.write(data)
        except Exception as exc:  # reported to the driver, which stops the run with it
            reply = {"ok": False, "error": f"{type(exc).__name__}: {exc}", "trace": traceback.format_exc()}
        proto.write(json.dumps(reply) + "\n")


def pillow_png_level1(pixels) -> bytes:
    """The peers' PNG encode: Pillow at zlib level 1 of a (h, w, 3) uint8 top-down image."""
    import io
    from PIL import Image
    buf = io.BytesIO()
    Image.fromarray(pixels).save(buf, format="PNG", compress_level=1)
    return buf.getvalue()
