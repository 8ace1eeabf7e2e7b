"""One contender of bench/versus: shaded's Renderer from a given source tree, or the floor loop.

    python -m bench.versus.worker SOURCE_TREE VARIANT      (SOURCE_TREE "floor" or "floor-lean": bench/floor/gl_loop.py)

Reads one frame number per line on standard input and answers one JSON line:
the stage timings of the frame (shaded) and `total` = render + readback +
fast PNG encode in milliseconds.
"""
from __future__ import annotations

import json
import os
import sys
import time

from bench.common import DEFAULT_SCENE, load_scene, spun, variant

tree = sys.argv[1]
FLOOR = tree in ("floor", "floor-lean")
if not FLOOR:
    # The tree under measure is the point of this benchmark: its `renderer` is imported before
    # this checkout's (installed editable, found after every sys.path entry).
    sys.path.insert(0, tree)


def main() -> None:
    scene = variant(load_scene(os.environ.get("VERSUS_SCENE", str(DEFAULT_SCENE))), sys.argv[2])
    proto = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)
    if FLOOR:
        from bench.floor.gl_loop import FloorLoop
        loop = FloorLoop(scene, lean=tree == "floor-lean")
    else:
        from renderer.pipeline import Renderer
        from renderer.scene import Scene
        r = Renderer()
    from renderer.encode import encode_png_fast
    for line in sys.stdin:
        s = spun(scene, int(line))
        t0 = time.perf_counter()
        if FLOOR:
            encode_png_fast(loop.render(s)[::-1])
            t = {}
        else:
            frame = r.render(Scene.model_validate(s))
            encode_png_fast(frame.pixels)
            t = {k: round(v, 3) for k, v in frame.timings.items()}
        t["total"] = (time.perf_counter() - t0) * 1e3
        proto.write(json.dumps(t) + "\n")


if __name__ == "__main__":
    main()
