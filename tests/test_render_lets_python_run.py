"""While the render thread waits for the driver, other Python threads run.

moderngl's calls keep the GIL; the frame's rasterisation is waited for in a
glFinish called through ctypes (`renderer.gpu.context.gl_finish`), which
releases it. Without that, the event loop stood still for a whole large
render (a /healthz probe waited 1.9 s behind a 2 s frame).
"""
from __future__ import annotations

import threading
import time

import pytest

from renderer.pipeline import Renderer
from renderer.scene import Scene

pytestmark = pytest.mark.gl

HEAVY = {"width": 1536, "height": 1536, "output": {"samples": 4},
         "lights": [{"type": "spot", "position": [3, 6, 3], "direction": [-3, -6, -3], "cast_shadows": True}],
         "shadows": {"map_size": 4096, "filter": "pcf", "pcf_radius": 4},
         "objects": [{"shape": "sphere", "segments": 128, "rings": 64}, {"shape": "plane", "size": [10, 10]}]}


@pytest.fixture(scope="module")
def renderer():
    r = Renderer()
    yield r
    r.release()


def test_the_frame_is_waited_for_without_the_gil(renderer):
    assert renderer.finish_kind == "glFinish through ctypes (GIL released)"


def test_another_thread_keeps_running_during_a_large_render(renderer):
    scene = Scene.model_validate(HEAVY)
    renderer.render(scene)                     # compiles and uploads out of the way
    ticks: list[float] = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=ticker)
    t.start()
    try:
        frame = renderer.render(scene)
    finally:
        stop.set()
        t.join()
    work = frame.timings["shadow"] + frame.timings["draw"]
    gaps = [b - a for a, b in zip(ticks, ticks[1:])]
    assert work > 100, "the frame is too light to tell"   # llvmpipe: several hundred ms
    # The ticker only stops while a moderngl call holds the GIL (draw calls, the resolve,
    # the readback): a small part of the frame, never the whole rasterisation.
    assert max(gaps) * 1e3 < 0.4 * work, (max(gaps) * 1e3, work)
