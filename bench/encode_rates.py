"""Measure the encoder's seconds per megapixel, the rates app/encode_cost.py prices an encode with.

    .venv/bin/python -m bench.encode_rates            # prints the rates and the constants to paste

Each rate is the slowest of `--repeats` encodes of a frame over its megapixels, for every
format and compression the scene's `output` can ask for. The frame is a rendered scene
(textured, lit, shadowed, so that it has the gradients and edges that real frames have)
tiled to `--side` pixels square: the encoders' cost per pixel grows with the detail they
have to code, and a flat background would underprice them. The numbers are only as good as
the machine is quiet; the constants keep the largest of several runs.
"""
from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from renderer import render
from renderer.encode import encode_image
from renderer.scene import Output, Scene

_FRAME = {"width": 512, "height": 512, "background": [0.2, 0.22, 0.25], "lighting": "blinn_phong",
          "camera": {"position": [0, 4, 5], "target": [0, 0, 0]},
          "lights": [{"type": "spot", "position": [3, 6, 3], "direction": [-3, -6, -3], "cutoff": 40,
                      "penumbra": 0.25, "cast_shadows": True}],
          "objects": [{"shape": "plane", "size": [10, 10],
                       "texture": {"procedural": {"kind": "checker", "scale": 8}}},
                      {"shape": "torus", "transform": {"translate": [0, 0.6, 0]},
                       "texture": {"procedural": {"kind": "noise", "scale": 16}}},
                      {"shape": "sphere", "transform": {"translate": [1.6, 0.5, 0.5]}, "radius": 0.5}]}


def frame(side: int) -> np.ndarray:
    """uint8 (side, side, 3): the rendered scene tiled, mirrored every other tile so seams are edges."""
    tile = render(Scene.model_validate(_FRAME))[:, :, :3]
    n = -(-side // tile.shape[0])
    rows = [np.concatenate([tile if (i + j) % 2 == 0 else tile[:, ::-1] for j in range(n)], axis=1)
            for i in range(n)]
    return np.ascontiguousarray(np.concatenate(rows, axis=0)[:side, :side])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--side", type=int, default=2048, help="frame side in pixels")
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    pixels = frame(args.side)
    mpix = pixels.shape[0] * pixels.shape[1] / 1e6
    print(f"# {platform.node()} {platform.processor() or platform.machine()}: {args.side}² frame, "
          f"slowest of {args.repeats}")
    for fmt in ("png", "jpeg", "webp"):
        for compression in ("fast", "small"):
            out = Output(format=fmt, compression=compression)
            times = []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                encode_image(pixels, out)
                times.append(time.perf_counter() - t0)
            print(f'    ("{fmt}", "{compression}"): {max(times) / mpix:.4f},')


if __name__ == "__main__":
    main()
