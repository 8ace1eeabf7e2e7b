"""Contender: the raw moderngl loop (bench/floor/gl_loop.py) plus a PNG encode.

argv[1] picks the encoder: `pillow1` (Pillow, zlib level 1) or `shaded`
(whatever shaded's `compression: fast` uses), so the floor is compared at
the same compression; argv[2] `lean` runs the loop's lean variant (back
faces culled, no ground in the depth pass).
"""
from __future__ import annotations

import io
import sys


from bench.floor.gl_loop import FloorLoop
from bench.stdio_worker import serve


class Floor:
    def __init__(self, encoder: str, lean: bool):
        self.encoder = encoder
        self.lean = lean
        self.loop = None

    def setup(self, scene):
        self.loop = FloorLoop(scene, lean=self.lean)
        info = self.loop.ctx.info
        return {"renderer": info["GL_RENDERER"], "shadow_pass": self.loop.shadow}

    def render(self, scene):
        return self.loop.render(scene)

    def encode(self, pixels):
        from PIL import Image
        if self.encoder == "shaded":
            from renderer.encode import encode_png_fast
            return encode_png_fast(pixels[::-1])
        h, w, _ = pixels.shape
        # Bottom-up rows straight from the readback buffer: orientation −1.
        img = Image.frombuffer("RGB", (w, h), pixels, "raw", "RGB", 0, -1)
        buf = io.BytesIO()
        img.save(buf, format="PNG", compress_level=1)
        return buf.getvalue()


if __name__ == "__main__":
    serve(Floor(sys.argv[1] if len(sys.argv) > 1 else "pillow1", sys.argv[2:3] == ["lean"]))
