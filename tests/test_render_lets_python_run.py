"""While the render thread waits for the driver, other Python threads run.

moderngl's calls keep the GIL; the frame's rasterisation is waited for in a
glFinish called through ctypes (`renderer.gpu.context.gl_finish`), which
releases it. Without that, the event loop stood still for a whole large
render (a /healthz probe waited 1.9 s behind a 2 s frame).
"""
from __future__ import annotations

import gc
import threading
import time

import numpy as np
import pytest

from renderer.pipeline import Renderer
from renderer.scene import Scene
from support.hostile_inputs import box_grid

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


def _longest_wait(work):
    """(work()'s result, the longest gap in s between two ticks of a thread that ticks every 1 ms)."""
    ticks: list[float] = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=ticker)
    t.start()
    try:
        result = work()
    finally:
        stop.set()
        t.join()
    return result, max(b - a for a, b in zip(ticks, ticks[1:]))


def test_another_thread_keeps_running_during_a_large_render(renderer):
    scene = Scene.model_validate(HEAVY)
    renderer.render(scene)                     # compiles and uploads out of the way
    frame, gap = _longest_wait(lambda: renderer.render(scene))
    work = frame.timings["shadow"] + frame.timings["draw"]
    assert work > 100, "the frame is too light to tell"   # llvmpipe: several hundred ms
    # The ticker only stops while a moderngl call holds the GIL (draw calls, the resolve,
    # the readback): a small part of the frame, never the whole rasterisation.
    assert gap * 1e3 < 0.4 * work, (gap * 1e3, work)


def test_another_thread_keeps_running_while_many_distinct_geometries_are_planned(renderer):
    # 10,000 boxes of distinct sizes: 10,000 batches of Python and numpy work on the render thread.
    # Numpy's LAPACK calls give the GIL up and take it back at once, and a waiting thread lost
    # every such race: with a call or two per batch, the ticker waited ≈ 1 s at a time. The frame
    # plan now makes those calls once for all objects. (The cyclic collector is held off: its
    # pauses are another matter.)
    scene = Scene.model_validate(box_grid(10_000))
    renderer.render(scene)

    def timed() -> float:
        t0 = time.perf_counter()
        renderer.render(scene)
        return time.perf_counter() - t0

    # The least of three frames, as the animation timing tests take: one frame in three or four sees a
    # stall of 0.2-0.3 s from elsewhere (the machine, the allocator) whatever the plan does; without
    # the fix every frame stalled about a second.
    gc.disable()
    try:
        runs = [_longest_wait(timed) for _ in range(3)]
    finally:
        gc.enable()
    work, gap = min(runs, key=lambda r: r[1] / r[0])
    assert work > 1.0, "the frame is too light to tell"
    assert gap < 0.1 * work, (gap, work, runs)


def test_the_frame_plans_linear_algebra_does_not_grow_with_its_batches(renderer, monkeypatch):
    # What keeps the previous test's ticker running: a fixed number of LAPACK calls per frame.
    calls = []
    for name in ("inv", "det"):
        real = getattr(np.linalg, name)
        monkeypatch.setattr(np.linalg, name, lambda *a, _real=real, **k: calls.append(1) or _real(*a, **k))

    def count(n: int) -> int:
        scene = Scene.model_validate(box_grid(n, side=16))
        renderer.render(scene)
        calls.clear()
        renderer.render(scene)
        return len(calls)

    assert count(2) == count(300)
