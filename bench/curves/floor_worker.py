"""The raw floor loop (bench/floor/gl_loop.py) as a stdio worker that only renders: no encode.

Its own process, so that its GL context never meets the renderer's; one
worker per scene (the loop uploads its scene's geometry when it is made).
"""
from __future__ import annotations

from bench.floor.gl_loop import FloorLoop
from bench.stdio_worker import serve


class RenderOnly:
    def __init__(self):
        self.loop = None

    def setup(self, scene):
        self.loop = FloorLoop(scene)
        return {"renderer": self.loop.ctx.info["GL_RENDERER"], "shadow_pass": self.loop.shadow}

    def render(self, scene):
        return self.loop.render(scene)

    def encode(self, pixels) -> bytes:
        return b""          # the curves time render + readback, as Frame.timings do


if __name__ == "__main__":
    serve(RenderOnly())
