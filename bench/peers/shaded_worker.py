"""Contender: shaded's renderer in process, through the library API.

Each frame validates the scene dict, renders it on the library's render
thread and encodes it as the scene's `output` asks (PNG, compression fast).
"""
from __future__ import annotations



from bench.stdio_worker import serve


class ShadedInProcess:
    def setup(self, scene):
        from renderer import render_frame
        from renderer.worker import default_thread
        frame = render_frame(scene)
        self._output = None
        dev = default_thread().renderer.device
        return {"renderer": dev.renderer, "features": frame.features}

    def render(self, scene):
        from renderer import render_frame
        from renderer.scene import Scene
        s = Scene.model_validate(scene)
        self._output = s.output
        return render_frame(s).pixels

    def encode(self, pixels):
        from renderer.encode import encode_image
        return encode_image(pixels, self._output)


if __name__ == "__main__":
    serve(ShadedInProcess())
