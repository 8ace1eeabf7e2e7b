"""Measure the rates renderer/cost.py prices a scene with, on this machine's GL device.

    .venv/bin/python -m bench.cost_rates            # prints the rates and the constants to paste

Each rate is one stage's time over the count cost.py multiplies it by, in a
scene where that stage dominates (the best of `--repeats` renders, after a
first render that compiles the programs). Differences between two scenes
remove what they share: a light's cost per fragment is (L lights − 0
lights) / (L · fragments). The numbers are only as good as the machine is
quiet; cost.py keeps the largest of several runs.
"""
from __future__ import annotations

import argparse
import platform
import time

from renderer.pipeline import Renderer
from renderer.scene import Scene


def best(r: Renderer, data: dict, stage: str, repeats: int) -> float:
    """Seconds of `stage` (a Frame.timings key), the best of `repeats` renders after a warm-up."""
    scene = Scene.model_validate(data)
    r.render(scene)
    return min(r.render(scene).timings.get(stage, 0.0) for _ in range(repeats)) / 1e3


def tessellation(r: Renderer, shading: str) -> float:
    """Seconds per triangle to tessellate and upload one new sphere (a key never seen before)."""
    segments, rings = 2048, 256 + (1 if shading == "flat" else 0)
    scene = Scene.model_validate({"width": 16, "height": 16, "shading": shading, "objects": [
        {"shape": "sphere", "segments": segments, "rings": rings}]})
    t = r.render(scene).timings["geometry"] / 1e3
    return t / (2 * segments * rings)


def mesh_build(r: Renderer) -> float:
    """Seconds per triangle to derive a mesh's vertex normals and upload it (phong)."""
    import numpy as np
    n = 512
    g = np.stack(np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij"), -1).reshape(-1, 2)
    v = np.column_stack([g[:, 0] / n, np.sin(g[:, 1] / 20.0) * 0.1, g[:, 1] / n]).tolist()
    i = np.arange(n * n)
    a = (i // n) * (n + 1) + i % n
    f = np.concatenate([np.stack([a, a + 1, a + n + 2], -1), np.stack([a, a + n + 2, a + n + 1], -1)]).tolist()
    scene = Scene.model_validate({"width": 16, "height": 16, "objects": [
        {"shape": "mesh", "vertices": v, "faces": f}]})
    return r.render(scene).timings["geometry"] / 1e3 / len(f)


def main_triangles(r: Renderer, repeats: int, shading: str) -> float:
    """Seconds per triangle drawn in the main pass, covering almost no pixel."""
    tris = 2 * 2048 * 512
    data = {"width": 64, "height": 64, "shading": shading, "objects": [
        {"shape": "sphere", "radius": 0.01, "segments": 2048, "rings": 512}]}
    return best(r, data, "draw", repeats) / tris


def depth_triangles(r: Renderer, repeats: int) -> float:
    """Seconds per triangle per shadow face: six faces of a point light over a small caster."""
    tris = 2 * 2048 * 512
    data = {"width": 16, "height": 16, "lights": [{"type": "point", "position": [0, 3, 0], "cast_shadows": True}],
            "shadows": {"map_size": 64}, "objects": [
                {"shape": "sphere", "radius": 0.01, "segments": 2048, "rings": 512}]}
    return best(r, data, "shadow", repeats) / (6 * tris)


def _wall(layers: int, lights: list, extra: dict | None = None) -> dict:
    """`layers` screen-filling quads (orthographic, facing the camera), each nearer than the last: drawn back to front, so that early depth tests reject none."""
    objs = [{"shape": "plane", "size": [4, 4], "cast_shadows": False,
             "transform": {"rotate": [90, 0, 0], "translate": [0, 0, k * 0.01]}} for k in range(layers)]
    return {"width": 1024, "height": 1024, "lights": lights, "objects": objs,
            "camera": {"projection": "orthographic", "height": 2}, **(extra or {})}


def fragments(r: Renderer, repeats: int, layers: int = 8) -> tuple[float, float]:
    """(seconds per shaded fragment with no light, extra seconds per fragment per light)."""
    px = 1024 * 1024 * layers
    lights = [{"type": "point", "position": [i * 0.1, 0.5, 3]} for i in range(8)]
    none = best(r, _wall(layers, []), "draw", repeats)
    lit = best(r, _wall(layers, lights), "draw", repeats)
    return none / px, (lit - none) / (px * len(lights))


def shadow_taps(r: Renderer, repeats: int, light: dict, layers: int = 4) -> float:
    """Extra seconds per fragment per PCF tap of one shadowed light (81 taps against 1)."""
    px = 1024 * 1024 * layers
    caster = {"shape": "box", "size": [0.2, 0.2, 0.2], "transform": {"translate": [0, 0, 1]}}

    def scene(filt: str) -> dict:
        d = _wall(layers, [dict(light, cast_shadows=True)],
                  {"shadows": {"filter": filt, "pcf_radius": 4, "map_size": 1024}})
        d["objects"] = d["objects"] + [caster]
        return d
    hard = best(r, scene("hard"), "draw", repeats)
    pcf = best(r, scene("pcf"), "draw", repeats)
    return (pcf - hard) / (px * 80)


def shadow_fill(r: Renderer, repeats: int) -> float:
    """Seconds per shadow texel cleared and covered by a caster (one 8192² directional buffer)."""
    size = 8192
    data = {"width": 16, "height": 16, "shadows": {"map_size": size},
            "lights": [{"type": "directional", "direction": [0, -1, 0], "cast_shadows": True}],
            "objects": [{"shape": "plane", "size": [4, 4]},
                        {"shape": "box", "size": [4, 0.1, 4], "transform": {"translate": [0, 1, 0]}}]}
    return best(r, data, "shadow", repeats) / (size * size)


def samples(r: Renderer, repeats: int, layers: int = 4) -> float:
    """Seconds per extra sample per fragment under MSAA (at the device's most samples)."""
    n = min(r.device.max_samples, 8)
    px = 1024 * 1024 * layers
    one = best(r, _wall(layers, []), "draw", repeats)
    many = best(r, _wall(layers, [], {"output": {"samples": n}}), "draw", repeats)
    return (many - one) / (px * (n - 1))


def compile_program(r: Renderer) -> tuple[float, float]:
    """(seconds per program, seconds per `#define`): a line through plain and full-featured programs.

    Each point is the slowest of three new programs of its kind (one to three lights), each
    timed as the first render of its scene less the second.
    """
    from renderer.features import derive_features
    from renderer.shadows import buffered_objects
    points = []
    for kind in range(2):
        worst, defines = 0.0, 0
        for n in range(1, 4):
            if kind == 0:
                lights, extra = [{"type": "directional", "direction": [1, -1, -1]}] * n, {}
            else:
                lights = [{"type": "point", "position": [0, 3, 3], "cast_shadows": True}] * n
                extra = {"material": {"specular": 0.5}, "texture": {"procedural": {"kind": "checker"}},
                         "bump": {"height": {"procedural": {"kind": "noise"}}}}
            data = {"width": 64, "height": 64, "lights": lights, "shadows": {"filter": "pcf", "map_size": 64},
                    "objects": [{"shape": "torus", "segments": 8 + 4 * kind + n, "rings": 3, **extra}]}
            scene = Scene.model_validate(data)
            (features,) = derive_features(scene, buffered_objects(scene))
            t0 = time.perf_counter()
            r.render(scene)
            first = time.perf_counter() - t0
            t0 = time.perf_counter()
            r.render(scene)
            worst = max(worst, first - (time.perf_counter() - t0))
            defines = len(features.defines())
        points.append((defines, worst))
    (d0, t0), (d1, t1) = points
    per_define = max((t1 - t0) / (d1 - d0), 0.0)
    return max(t0 - per_define * d0, 0.0), per_define


def triangle_fragments(r: Renderer, repeats: int) -> tuple[float, float]:
    """Fragments shaded per front-facing triangle beyond the covered area, without and with MSAA.

    A sphere of 1 M triangles against one of 4 K covering the same pixels, under an 81-tap PCF
    point light whose per-fragment cost the 4 K one gives.
    """
    light = {"type": "point", "position": [0, 4, 4], "cast_shadows": True}
    out = []
    for samples in (1, min(r.device.max_samples, 8)):
        def scene(segments: int, rings: int) -> dict:
            return {"width": 512, "height": 512, "lights": [light], "output": {"samples": samples},
                    "shadows": {"filter": "pcf", "pcf_radius": 4, "map_size": 512},
                    "objects": [{"shape": "sphere", "radius": 1.5, "segments": segments, "rings": rings},
                                {"shape": "box", "size": [0.1, 0.1, 0.1], "transform": {"translate": [0, 3, 3]}}]}
        coarse = best(r, scene(64, 32), "draw", repeats)
        fine = best(r, scene(1024, 512), "draw", repeats)
        covered = 3.14159 * (1.5 / (5 * 0.41421) * 256) ** 2           # the sphere's disc in pixels
        out.append((fine - coarse) / (coarse / covered) / (1024 * 512))
    return out[0], out[1]


# One small instance of each shape, its first size parameter varied per object to make it distinct.
_SMALL_SHAPES = {"box": {"size": [0.01, 0.01, 0.01]}, "sphere": {"radius": 0.01, "segments": 8, "rings": 4},
                 "cylinder": {"radius": 0.01, "height": 0.01, "segments": 8},
                 "cone": {"radius": 0.01, "height": 0.01, "segments": 8},
                 "torus": {"radius": 0.01, "tube": 0.003, "segments": 8, "rings": 4},
                 "plane": {"size": [0.01, 0.01]},
                 "mesh": {"vertices": [[0, 0, 0], [0.01, 0, 0], [0, 0.01, 0]], "faces": [[0, 1, 2]]}}


def _small(shape: str, i: int, distinct: bool) -> dict:
    obj = {"shape": shape, **_SMALL_SHAPES[shape],
           "transform": {"translate": [(i % 100) * 0.05 - 2.5, (i // 100) * 0.05 - 2.5, 0]}}
    d = i * 1e-6 if distinct else 0.0
    if shape in ("box", "plane"):
        obj["size"] = [obj["size"][0] + d] + obj["size"][1:]
    elif shape == "mesh":
        obj["vertices"] = [[0, 0, 0], [0.01 + d, 0, 0], [0, 0.01, 0]]
    else:
        obj["radius"] += d
    return obj


def objects(r: Renderer, repeats: int, n: int = 1000) -> tuple[float, dict[str, float]]:
    """Seconds per object beyond its triangles and pixels, and per distinct geometry on top, by shape.

    n small objects that cover almost no pixel, in a 16² frame: all alike (they share a tessellation
    and draw instanced), and each with its own size (each is built, uploaded and drawn alone: the
    geometry cache holds fewer, so every render misses, as admission assumes), less one object.
    The per-object rate is the largest over the shapes."""
    def total(objs: list) -> float:
        s = Scene.model_validate({"width": 16, "height": 16, "objects": objs})
        r.render(s)
        return min(sum(r.render(s).timings.values()) for _ in range(repeats)) / 1e3

    per_object, per_geometry = 0.0, {}
    for shape in _SMALL_SHAPES:
        one = total([_small(shape, 0, False)])
        shared = (total([_small(shape, i, False) for i in range(n)]) - one) / (n - 1)
        distinct = (total([_small(shape, i, True) for i in range(n)]) - one) / (n - 1)
        per_object = max(per_object, shared)
        per_geometry[shape] = distinct - shared
    return per_object, per_geometry


def texture_states(r: Renderer, repeats: int, n: int = 1000) -> float:
    """Seconds per distinct texture state beyond the objects': n tiny boxes of one size, each with its
    own 2×2 PNG (decoded in validation, not timed here; uploaded, bound and drawn alone), less the
    same boxes sharing one image."""
    import base64
    import io

    from PIL import Image

    def png(i: int) -> str:
        out = io.BytesIO()
        Image.new("RGB", (2, 2), (i % 256, i // 256 % 256, 7)).save(out, "PNG")
        return "data:image/png;base64," + base64.b64encode(out.getvalue()).decode()

    def total(images: list) -> float:
        s = Scene.model_validate({"width": 16, "height": 16, "objects": [
            {**_small("box", i, False), "texture": {"image": im}} for i, im in enumerate(images)]})
        r.render(s)
        return min(sum(r.render(s).timings.values()) for _ in range(repeats)) / 1e3

    one = png(0)
    return (total([png(i) for i in range(n)]) - total([one] * n)) / (n - 1)


def frame_pixels(r: Renderer, repeats: int) -> float:
    """Seconds per output pixel of an empty 4096² frame: clear, draw nothing, read back."""
    scene = Scene.model_validate({"width": 4096, "height": 4096, "objects": []})
    r.render(scene)
    wall = []
    for _ in range(repeats):
        frame = r.render(scene)
        wall.append(sum(frame.timings.values()) / 1e3)
    return min(wall) / (4096 * 4096)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    r = Renderer()
    t0 = time.perf_counter()
    try:
        rates = {
            "TESSELLATE_SMOOTH_S": tessellation(r, "phong"),
            "TESSELLATE_FLAT_S": tessellation(r, "flat"),
            "MESH_BUILD_S": mesh_build(r),
            "MAIN_TRIANGLE_S": max(main_triangles(r, args.repeats, "phong"),
                                   main_triangles(r, args.repeats, "flat")),
            "DEPTH_TRIANGLE_S": depth_triangles(r, args.repeats),
        }
        rates["FRAGMENT_S"], rates["FRAGMENT_LIGHT_S"] = fragments(r, args.repeats)
        rates["MAP_TAP_S"] = shadow_taps(r, args.repeats, {"type": "spot", "position": [0, 0, 3],
                                                            "direction": [0, 0, -1], "cutoff": 60})
        rates["CUBE_TAP_S"] = shadow_taps(r, args.repeats, {"type": "point", "position": [0, 0, 3]})
        rates["SHADOW_TEXEL_S"] = shadow_fill(r, args.repeats)
        rates["SAMPLE_S"] = samples(r, args.repeats)
        rates["PIXEL_S"] = frame_pixels(r, args.repeats)
        rates["OBJECT_S"], rates["GEOMETRY_S"] = objects(r, args.repeats)
        rates["TEXTURE_STATE_S"] = texture_states(r, args.repeats)
        rates["COMPILE_S"], rates["COMPILE_DEFINE_S"] = compile_program(r)
        rates["QUAD_FRAGMENTS"], rates["QUAD_FRAGMENTS_MSAA"] = triangle_fragments(r, args.repeats)
    finally:
        r.release()
    print(f"# {r.device.renderer} | {r.device.version} | {platform.node()} | {platform.processor() or platform.machine()}"
          f" | measured in {time.perf_counter() - t0:.0f} s")
    for name, v in rates.items():
        print(f"{name} = " + ("{" + ", ".join(f'"{k}": {x:.2g}' for k, x in v.items()) + "}" if isinstance(v, dict)
                              else f"{v:.3g}"))


if __name__ == "__main__":
    main()
