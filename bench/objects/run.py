"""What many objects cost: scenes of N small spheres (16 × 8 segments), every stage timed.

    python bench/objects/run.py [--counts 1,256,1000,10000] [--frames 5] [--label after]
                                [--one-by-one] [--out bench/results/objects.md]

Each scene is a square grid of N spheres of one tessellation under a spot
light that casts a shadow map onto a plane, each sphere with its own
colour and shininess (every third one Gouraud-shaded, so two programs
draw). Per N it measures, in one process on one `Renderer`:

* parse: `json.loads` of the body;
* validate: `Scene.model_validate` of the parsed value, and the peak
  memory it allocates (tracemalloc, a separate run);
* cost: the admission estimate (`renderer.cost.estimate`) and its price;
* the renderer's own stage timings (`Frame.timings`: geometry, shadow,
  draw, readback), medians over the timed frames after one warm-up frame.

The object limit is raised to the largest N for the run (`set_limits`).
`--one-by-one` draws every object with its own draw call (the renderer's
`instancing=False`), as the renderer did before objects were instanced.
Rows are appended under `--label` to the results file, so that a run
before a change and one after it sit side by side.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
import tracemalloc
from pathlib import Path

from bench.common import RESULTS, git_revision, machine, markdown_table, median

SIZE = 512


def spheres_scene(n: int) -> dict:
    """N spheres of radius 0.4/√(N) … on a grid filling the view, over a plane, under one spot light."""
    side = max(1, math.ceil(math.sqrt(n)))
    pitch = 8.0 / side
    objects = []
    for i in range(n):
        x, z = (i % side - (side - 1) / 2) * pitch, (i // side - (side - 1) / 2) * pitch
        objects.append({
            "shape": "sphere", "radius": 0.4 * pitch, "segments": 16, "rings": 8,
            "transform": {"translate": [x, 0.4 * pitch, z]},
            "shading": "gouraud" if i % 3 == 2 else "phong",
            "material": {"color": [0.3 + 0.7 * (i % 7) / 6, 0.3 + 0.7 * (i % 5) / 4, 0.3 + 0.7 * (i % 3) / 2],
                         "specular": 0.4, "shininess": 8 + (i % 16) * 4},
        })
    objects.append({"shape": "plane", "size": [10, 10], "material": {"color": [0.6, 0.6, 0.6]}})
    return {
        "width": SIZE, "height": SIZE, "ambient": 0.15, "lighting": "blinn_phong",
        "camera": {"position": [0, 7, 7], "target": [0, 0, 0], "fov": 45},
        "lights": [{"type": "spot", "position": [3, 8, 3], "direction": [-3, -8, -3], "cutoff": 45,
                    "cast_shadows": True}],
        "shadows": {"technique": "map", "map_size": 1024},
        "objects": objects,
    }


def measure(n: int, renderer, frames: int, one_by_one: bool) -> dict:
    from renderer import cost
    from renderer.scene import Scene
    body = json.dumps(spheres_scene(n))
    t0 = time.perf_counter()
    raw = json.loads(body)
    t1 = time.perf_counter()
    scene = Scene.model_validate(raw)
    t2 = time.perf_counter()
    price = cost.estimate(scene).seconds
    t3 = time.perf_counter()
    tracemalloc.start()
    Scene.model_validate(json.loads(body))
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    kwargs = {} if not one_by_one else {"instancing": False}
    renderer.render(scene, **kwargs)                       # warm-up: compiles and uploads
    stages: dict[str, list[float]] = {}
    totals = []
    for _ in range(frames):
        s0 = time.perf_counter()
        frame = renderer.render(scene, **kwargs)
        totals.append((time.perf_counter() - s0) * 1e3)
        for k, v in frame.timings.items():
            stages.setdefault(k, []).append(v)
    return {"n": n, "bytes": len(body), "parse": (t1 - t0) * 1e3, "validate": (t2 - t1) * 1e3,
            "validate_peak_mb": peak / 1e6, "cost": (t3 - t2) * 1e3, "price_s": price,
            "stages": {k: median(v) for k, v in stages.items()}, "render": median(totals)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--counts", default="1,256,1000,10000")
    ap.add_argument("--frames", type=int, default=5)
    ap.add_argument("--label", default="after")
    ap.add_argument("--one-by-one", action="store_true")
    ap.add_argument("--out", default=str(RESULTS / "objects.md"))
    args = ap.parse_args()
    counts = [int(c) for c in args.counts.split(",")]

    from renderer.limits import get_limits, set_limits
    from renderer.pipeline import Renderer
    lim = get_limits()
    set_limits(dataclasses.replace(lim, max_objects=max(lim.max_objects, max(counts) + 1)))
    renderer = Renderer()
    rows = []
    for n in counts:
        r = measure(n, renderer, args.frames, args.one_by_one)
        st = r["stages"]
        rows.append([f"{n:,}", f"{r['bytes'] / 1e6:.2f}", f"{r['parse']:.1f}", f"{r['validate']:.1f}",
                     f"{r['validate_peak_mb']:.1f}", f"{r['cost']:.1f}", f"{r['price_s']:.2f}",
                     *(f"{st.get(k, 0.0):.1f}" for k in ("geometry", "shadow", "draw", "readback")),
                     f"{r['render']:.1f}"])
        print(f"{n}: {r}", file=sys.stderr)
    header = ["spheres", "body MB", "parse ms", "validate ms", "validate peak MB", "cost ms", "priced s",
              "geometry ms", "shadow ms", "draw ms", "readback ms", "render ms"]
    mode = "one draw per object" if args.one_by_one else "default"
    section = (f"\n## {args.label} ({mode}; {git_revision()})\n\n{machine()}, {renderer.device.renderer}, "
               f"{SIZE}×{SIZE}, medians of {args.frames} frames after one warm-up\n\n"
               + markdown_table(header, rows) + "\n")
    print(section)
    out = Path(args.out)
    if args.out != "-":
        if not out.exists():
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_text("# Many objects\n\nWritten by `bench/objects/run.py` (see its docstring for the "
                           "scenes and what each column times).\n", encoding="utf-8")
        with out.open("a", encoding="utf-8") as f:
            f.write(section)
    return 0


if __name__ == "__main__":
    sys.exit(main())
