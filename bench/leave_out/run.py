"""What each feature costs: the bench scene with features switched on one at a time.

    python -m bench.leave_out.run [SCENE] [--frames 30]

The base is the bench scene with no light casting shadows and no
specular term; each row adds one feature to that base (shadows, PCF
shadows, a texture, a bump map, 4× MSAA, three more lights, specular).
All rows render in one process on one shaded `Renderer`, frame by frame in
rotating order, each frame turning the sphere further. A row whose feature
is not in this build (it does not appear in what the renderer reports it
ran) says so instead of a cost: the scene model accepts fields that later
stages implement.
"""
from __future__ import annotations

import argparse
import copy
import sys
import time


from bench.common import first, frame_arguments, git_revision, load_scene, machine, markdown_table, median, results_argument, results_to, scene_argument, spun, variant


def base_of(scene: dict) -> dict:
    s = variant(scene, "no-shadow")
    for o in s["objects"]:
        o.setdefault("material", {})["specular"] = 0.0
    return s


def with_(base: dict, change) -> dict:
    s = copy.deepcopy(base)
    change(s)
    return s


def _shadows(s, filt="hard"):
    s["lights"][0]["cast_shadows"] = True
    s.setdefault("shadows", {})["technique"] = "map"
    s["shadows"]["filter"] = filt


def _more_lights(s):
    s["lights"] += [{"type": "directional", "direction": [1, -1, -0.5], "intensity": 0.3},
                    {"type": "point", "position": [-3, 3, 2], "intensity": 0.4},
                    {"type": "spot", "position": [-2, 5, -2], "direction": [2, -5, 2], "cutoff": 30}]


FEATURES = {
    # name: (change to the base, predicate on the reported features that shows it ran)
    "base (1 spot light, diffuse)": (lambda s: None, lambda f: True),
    "+ shadow map (hard)": (lambda s: _shadows(s, "hard"), lambda f: any("shadow" in x for x in f)),
    "+ shadow map (PCF)": (lambda s: _shadows(s, "pcf"), lambda f: any("pcf" in x for x in f)),
    "+ shadow map (hard, automatic size)": (lambda s: (_shadows(s, "hard"), s["shadows"].pop("map_size", None)),
                                            lambda f: any("shadow" in x for x in f)),
    "+ texture (checker on both)": (lambda s: [o.__setitem__("texture", {"procedural": {"kind": "checker"}})
                                              for o in s["objects"]], lambda f: any("texture" in x for x in f)),
    "+ bump (noise on the sphere)": (lambda s: first(s, "sphere").__setitem__(
        "bump", {"height": {"procedural": {"kind": "noise", "scale": 16}}, "strength": 0.02}),
        lambda f: any("bump" in x for x in f)),
    "+ 4× MSAA": (lambda s: s.setdefault("output", {}).__setitem__("samples", 4),
                  lambda f: any(x.startswith("samples=") for x in f)),
    "+ 3 more lights": (_more_lights, lambda f: "num_lights=4" in f),
    "+ specular": (lambda s: first(s, "sphere")["material"].__setitem__("specular", 0.5),
                   lambda f: "use_specular" in f),
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    scene_argument(ap)
    frame_arguments(ap)
    results_argument(ap, "leave_out")
    args = ap.parse_args()
    with results_to(args.out):
        from renderer.encode import encode_image
        from renderer.pipeline import Renderer
        from renderer.scene import Scene

        base = base_of(load_scene(args.scene))
        scenes = {n: with_(base, ch) for n, (ch, _) in FEATURES.items()}
        r = Renderer()
        times = {n: {"render": [], "encode": []} for n in scenes}
        ran = {}
        names = list(scenes)
        for i in range(-args.warmup, args.frames):
            k = i % len(names)
            for n in names[k:] + names[:k]:
                s = Scene.model_validate(spun(scenes[n], i + args.warmup))
                t0 = time.perf_counter()
                frame = r.render(s)
                t1 = time.perf_counter()
                encode_image(frame.pixels, s.output)
                t2 = time.perf_counter()
                ran[n] = FEATURES[n][1](frame.features)
                if i >= 0:
                    times[n]["render"].append((t1 - t0) * 1e3)
                    times[n]["encode"].append((t2 - t1) * 1e3)
        r.release()
        b = median(times[names[0]]["render"]) + median(times[names[0]]["encode"])
        rows = []
        for n in names:
            tot = median(times[n]["render"]) + median(times[n]["encode"])
            if not ran[n]:
                rows.append([n, "–", "–", "–", "not in this build (nothing ran for it)"])
                continue
            rows.append([n, f"{median(times[n]['render']):.1f}", f"{tot:.1f}",
                         "–" if n == names[0] else f"{tot - b:+.1f}", f"{tot / b:.2f}×"])
        print(f"# bench/leave_out — {machine()}, commit {git_revision()}, in process, "
              f"{base['width']}×{base['height']}, medians of {args.frames} frames\n")
        print(markdown_table(["scene", "render (ms)", "render + PNG (ms)", "cost of the feature (ms)", "vs base"], rows))
        return 0


if __name__ == "__main__":
    sys.exit(main())
