"""The swept axes: for each, the points (full sweep and `--quick`) and the scene of each point.

Every scene is a plain dict in the scene format. The objects, triangles and
pixels axes draw only what the raw floor loop (bench/floor/gl_loop.py) also
draws (spheres and a plane under one shadow-casting spot light), so the
floor runs the same scene beside shaded; the lights axes have no floor (the
loop draws one spot light).
"""
from __future__ import annotations

import dataclasses
import math
from typing import Callable, Optional

from bench.common import DEFAULT_SCENE, load_scene

LIGHTS_MAP_SIZE = 1024          # shadow buffers of the shadow-casting axis (points: six faces each)


def bench_scene() -> dict:
    return load_scene(str(DEFAULT_SCENE))


def spheres(n: int) -> dict:
    """N small spheres on a grid over a plane under one shadow-casting spot light: bench/objects' scene."""
    from bench.objects.run import spheres_scene
    return spheres_scene(n)


def sphere_segments(triangles: int) -> int:
    """Segments of the sphere (rings = segments / 2) with about `triangles` triangles: 2·s·(s/2 − 1) ≈ s²."""
    return max(8, round(math.sqrt(triangles)))


def one_sphere(triangles: int) -> dict:
    """The bench scene with its sphere tessellated into about `triangles` triangles."""
    s = bench_scene()
    seg = sphere_segments(triangles)
    sphere = next(o for o in s["objects"] if o["shape"] == "sphere")
    sphere["segments"], sphere["rings"] = seg, seg // 2
    return s


def pixels(side: int) -> dict:
    """The bench scene at side × side pixels."""
    s = bench_scene()
    s["width"] = s["height"] = side
    return s


def _ring(n: int, radius: float, height: float) -> list[tuple[float, float, float]]:
    return [(radius * math.cos(2 * math.pi * (i + 0.5) / n), height, radius * math.sin(2 * math.pi * (i + 0.5) / n))
            for i in range(n)]


def lights(n: int) -> dict:
    """The bench scene lit by n point lights on a ring above it, none casting shadows."""
    s = bench_scene()
    s["lights"] = [{"type": "point", "position": list(p), "intensity": 1.0 / n} for p in _ring(n, 4.0, 5.0)]
    return s


def shadow_lights(kind: str) -> Callable[[int], dict]:
    """The bench scene lit by n shadow-casting lights of one type (spot, point or directional) on a ring."""
    def scene(n: int) -> dict:
        s = bench_scene()
        out = []
        for p in _ring(n, 4.0, 6.0):
            light = {"type": kind, "intensity": 1.0 / n, "cast_shadows": True}
            if kind in ("spot", "point"):
                light["position"] = list(p)
            if kind in ("spot", "directional"):
                light["direction"] = [-p[0], -p[1] + 0.5, -p[2]]
            if kind == "spot":
                light["cutoff"] = 40
            out.append(light)
        s["lights"] = out
        s["shadows"] = {"technique": "map", "map_size": LIGHTS_MAP_SIZE}
        return s
    return scene


@dataclasses.dataclass(frozen=True)
class Series:
    """One curve: a name and the scene of each point."""
    name: str
    scene: Callable[[int], dict]


@dataclasses.dataclass(frozen=True)
class Axis:
    name: str                 # file names: bench/results/curves/NAME.md and NAME.png
    title: str
    unit: str                 # what x counts
    full: tuple[int, ...]
    quick: tuple[int, ...]
    series: tuple[Series, ...]
    floor: bool               # the raw floor loop draws these scenes too
    label: Optional[Callable[[int], str]] = None    # x as the table writes it

    def points(self, quick: bool) -> tuple[int, ...]:
        return self.quick if quick else self.full


def _triangles_label(t: int) -> str:
    seg = sphere_segments(t)
    return f"{seg}×{seg // 2}"


AXES = (
    Axis("objects", "Objects", "objects (spheres of 16 × 8 segments)",
         (1, 3, 10, 30, 100, 300, 1000, 3000, 10000), (1, 10, 100),
         (Series("shaded", spheres),), floor=True),
    Axis("triangles", "Triangles", "triangles (one sphere)",
         (1000, 3000, 10000, 30000, 100000, 300000, 1000000), (1000, 10000, 100000),
         (Series("shaded", one_sphere),), floor=True, label=_triangles_label),
    Axis("pixels", "Pixels", "pixels (side²)",
         (128, 256, 512, 1024, 2048, 4096), (128, 256, 512),
         (Series("shaded", pixels),), floor=True, label=lambda side: f"{side}²"),
    Axis("lights", "Lights", "lights (point, no shadows)",
         (1, 2, 4, 8, 16), (1, 4, 16),
         (Series("shaded", lights),), floor=False),
    Axis("shadow-lights", "Shadow-casting lights", "shadow-casting lights",
         (1, 2, 3, 4), (1, 2, 4),
         tuple(Series(kind, shadow_lights(kind)) for kind in ("spot", "point", "directional")), floor=False),
)

