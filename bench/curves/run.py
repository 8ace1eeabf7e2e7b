"""Cost curves: each axis of a scene's work swept over its range, in process on one Renderer.

    python -m bench.curves.run [--quick] [--frames 5] [--axes objects,pixels] [--out bench/results/curves]

Axes (bench/curves/axes.py): objects (1 → 10,000 small spheres), triangles
(one sphere, 10³ → 10⁶), pixels (the bench scene at 128² → 4096²), lights
(1 → 16 point lights, no shadows) and shadow-casting lights (1 → 4 of each
type: spot, point, directional). Per point it measures, on one `Renderer`,
the median wall time of `render` (geometry, shadow, draw and readback:
`Frame.timings`, also listed) over the timed frames after one warm-up frame
(which compiles and uploads), and `Scene.model_validate` of the scene once.
Where the raw floor loop (bench/floor/gl_loop.py) draws the same scene, it
renders it too, frame for frame alternating with shaded, in a process of its
own (bench/curves/floor_worker.py).

Per axis it writes NAME.md (the table and the fit) and NAME.png (log-log,
the fitted line dotted) to --out, and curves.json with every number. The
fit: least squares of log cost on log x over the upper half of the range
(bench/curves/fit.py); the fixed floor is the cost at the smallest point.
The object limit is raised to the largest count for the run (`set_limits`).
`--quick` sweeps three points per axis with two timed frames (under a
minute; tests/test_bench_curves.py runs it).
"""
from __future__ import annotations

import argparse
import dataclasses
import gc
import json
import os
import sys
import time
from pathlib import Path

from bench.common import RESULTS, ROOT, git_revision, machine, markdown_table, median
from bench.curves.axes import AXES, Axis
from bench.curves.fit import fit
from bench.curves.plot import plot_axis
from bench.worker_client import Worker

STAGES = ("geometry", "shadow", "draw", "readback")


def x_of(axis: Axis, point: int, scene) -> float:
    """The swept quantity: the sphere's actual triangles, side² pixels, or the count itself."""
    if axis.name == "triangles":
        from renderer.geometry import build_surface
        sphere = next(o for o in scene.objects if o.shape == "sphere")
        return float(len(build_surface(sphere).faces))
    if axis.name == "pixels":
        return float(scene.width * scene.height)
    return float(point)


def measure_point(renderer, scene_dict: dict, frames: int, floor: bool) -> dict:
    from renderer.scene import Scene
    gc.collect()
    t0 = time.perf_counter()
    scene = Scene.model_validate(scene_dict)
    validate_ms = (time.perf_counter() - t0) * 1e3
    worker = None
    if floor:
        worker = Worker("floor", [sys.executable, "-m", "bench.curves.floor_worker"], cwd=str(ROOT))
        worker.call({"op": "setup", "scene": scene_dict})
    totals, floors, stages = [], [], {k: [] for k in STAGES}
    try:
        for i in range(frames + 1):              # frame 0: the warm-up (compiles, uploads)
            s0 = time.perf_counter()
            frame = renderer.render(scene)
            total = (time.perf_counter() - s0) * 1e3
            f = worker.call({"op": "frame", "scene": scene_dict})["render_ms"] if worker else None
            if i == 0:
                continue
            totals.append(total)
            for k in STAGES:
                stages[k].append(frame.timings.get(k, 0.0))
            if f is not None:
                floors.append(f)
    finally:
        if worker is not None:
            worker.close()
    return {"scene": scene, "validate_ms": validate_ms, "ms": median(totals),
            "stages": {k: median(v) for k, v in stages.items()}, "floor_ms": median(floors) if floors else None}


def _fit_dict(f) -> dict:
    return dataclasses.asdict(f)


def sweep_axis(axis: Axis, renderer, quick: bool, frames: int) -> dict:
    series = {}
    floor = None
    for s in axis.series:
        with_floor = axis.floor and floor is None
        xs, ms, stages, rows, fl = [], [], {k: [] for k in STAGES}, [], []
        for point in axis.points(quick):
            r = measure_point(renderer, s.scene(point), frames, with_floor)
            x = x_of(axis, point, r["scene"])
            xs.append(x)
            ms.append(r["ms"])
            for k in STAGES:
                stages[k].append(r["stages"][k])
            if with_floor:
                fl.append(r["floor_ms"])
            rows.append({"point": point, "x": x, "ms": r["ms"], "stages": r["stages"], "floor_ms": r["floor_ms"],
                         "validate_ms": r["validate_ms"]})
            print(f"  {axis.name} {s.name} {point}: {r['ms']:.2f} ms"
                  + (f", floor {r['floor_ms']:.2f} ms" if r["floor_ms"] is not None else ""), file=sys.stderr)
        series[s.name] = {"x": xs, "ms": ms, "stages": stages, "rows": rows, "fit": fit(xs, ms)}
        if with_floor:
            floor = {"x": xs, "ms": fl, "fit": fit(xs, fl)}
    return {"series": series, "floor": floor}


def _fit_sentence(name: str, f, unit: str) -> str:
    return (f"**{name}**: cost ∝ x<sup>{f.exponent:.2f}</sup> over x = {f.x_from:,.0f} … {f.x_to:,.0f} "
            f"(least squares on log-log); fixed floor {f.floor_ms:.2f} ms at the smallest point; "
            f"{_duration(f.per_unit_ms)} per {unit} from the bottom to the top")


def _duration(ms: float) -> str:
    return f"{ms:.3g} ms" if abs(ms) >= 1 else f"{ms * 1e3:.3g} µs"


def axis_markdown(axis: Axis, result: dict, header_line: str) -> str:
    multi = len(axis.series) > 1
    floor = result["floor"]
    head = (["lights"] if multi else []) + [axis.unit.split(" (")[0] if not multi else "count"]
    if axis.name == "triangles":
        head.append("segments × rings")
    head += ["shaded ms"] + [f"{k} ms" for k in STAGES]
    if floor is not None:
        head += ["floor ms", "shaded / floor"]
    head.append("validate ms")
    rows = []
    for name, c in result["series"].items():
        for row in c["rows"]:
            cells = ([name] if multi else []) + [f"{row['x']:,.0f}" if axis.name != "pixels" else
                                                 f"{row['point']}² = {row['x']:,.0f}"]
            if axis.label is not None and axis.name == "triangles":
                cells.append(axis.label(row["point"]))
            cells += [f"{row['ms']:.2f}"] + [f"{row['stages'][k]:.2f}" for k in STAGES]
            if floor is not None:
                cells += [f"{row['floor_ms']:.2f}", f"{row['ms'] / row['floor_ms']:.2f}×"]
            cells.append(f"{row['validate_ms']:.1f}")
            rows.append(cells)
    unit = axis.unit.split(" (")[0].rstrip("s") if not multi else "light"
    fits = [_fit_sentence(("shaded, " + n) if multi else n, c["fit"], unit) for n, c in result["series"].items()]
    if floor is not None:
        fits.append(_fit_sentence("raw floor", floor["fit"], unit))
    return "\n".join([header_line, "", f"x: {axis.unit}.", "", markdown_table(head, rows), "",
                      *[f"* {s}." for s in fits], ""])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="three points per axis, two timed frames")
    ap.add_argument("--frames", type=int, default=None, help="timed frames per point (default 5; --quick 2)")
    ap.add_argument("--axes", default=",".join(a.name for a in AXES))
    ap.add_argument("--out", default=str(RESULTS / "curves"))
    args = ap.parse_args()
    frames = args.frames or (2 if args.quick else 5)
    wanted = args.axes.split(",")
    unknown = set(wanted) - {a.name for a in AXES}
    if unknown:
        ap.error(f"unknown axes {sorted(unknown)}; the axes are {[a.name for a in AXES]}")
    axes = [a for a in AXES if a.name in wanted]

    from renderer.limits import get_limits, set_limits
    from renderer.pipeline import Renderer
    most = max(max(a.points(args.quick)) for a in axes if a.name == "objects") if "objects" in wanted else 0
    lim = get_limits()
    set_limits(dataclasses.replace(lim, max_objects=max(lim.max_objects, most + 1)))
    renderer = Renderer()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    mline = f"{machine()}, {renderer.device.renderer}"
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    header_line = (f"# bench/curves — {mline}, commit {git_revision()}, load average {load} at the start, "
                   f"medians of {frames} frames after one warm-up{' (--quick)' if args.quick else ''}")
    summary = {"machine": mline, "commit": git_revision(), "frames": frames, "quick": args.quick, "axes": {}}
    t_start = time.perf_counter()
    try:
        for axis in axes:
            t0 = time.perf_counter()
            result = sweep_axis(axis, renderer, args.quick, frames)
            md = axis_markdown(axis, result, header_line)
            (out / f"{axis.name}.md").write_text(md, encoding="utf-8")
            plot_axis(out / f"{axis.name}.png", f"{axis.title}: cost per frame", axis.unit,
                      result["series"], result["floor"], mline)
            summary["axes"][axis.name] = {
                "title": axis.title, "unit": axis.unit,
                "series": {n: {"x": c["x"], "ms": c["ms"], "stages": c["stages"], "fit": _fit_dict(c["fit"])}
                           for n, c in result["series"].items()},
                "floor": None if result["floor"] is None else {
                    "x": result["floor"]["x"], "ms": result["floor"]["ms"], "fit": _fit_dict(result["floor"]["fit"])},
                "seconds": time.perf_counter() - t0,
            }
            print(md)
    finally:
        renderer.release()
    summary["seconds"] = time.perf_counter() - t_start
    (out / "curves.json").write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {out}/ in {summary['seconds']:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
