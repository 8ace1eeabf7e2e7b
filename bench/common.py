"""What every benchmark shares: the bench scene, its variants, and statistics.

Every script runs from the repository root as a module (``python -m
bench.floor.run``) and takes the scene file as its first argument (default
``bench/scenes/bench-scene.json``), so that the same command re-runs after
the renderer changes. This module imports
nothing beyond the standard library and numpy: the peers' environments
(pyrender, PyVista) import it too.
"""
from __future__ import annotations

import argparse
import contextlib
import copy
import json
import math
import os
import platform
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SCENE = ROOT / "bench" / "scenes" / "bench-scene.json"
# What each benchmark printed, kept where the documentation includes it (docs/performance.md).
RESULTS = ROOT / "bench" / "results"

#: variant name → what it changes in the bench scene
VARIANTS = {
    "bench": "the scene as given",
    "no-shadow": "every light's cast_shadows off",
    "1024": "1024×1024 output",
    "4096": "4096×4096 output (the largest the default limits allow)",
}


def scene_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("scene", nargs="?", default=str(DEFAULT_SCENE),
                        help=f"bench scene JSON (default {DEFAULT_SCENE.relative_to(ROOT)})")


def frame_arguments(parser: argparse.ArgumentParser, frames: int = 30, warmup: int = 3) -> None:
    """--frames (timed frames per contender) and --warmup (untimed frames first)."""
    parser.add_argument("--frames", type=int, default=frames)
    parser.add_argument("--warmup", type=int, default=warmup)


def results_argument(parser: argparse.ArgumentParser, name: str) -> None:
    """--out: the file that gets a copy of what the benchmark prints (default bench/results/NAME.md)."""
    default = RESULTS / f"{name}.md"
    parser.add_argument("--out", default=str(default),
                        help=f"also write the results here (default {default.relative_to(ROOT)}; '-' for none)")


class _Tee:
    def __init__(self, stream):
        self.stream, self.parts = stream, []

    def write(self, text: str) -> int:
        self.parts.append(text)
        return self.stream.write(text)

    def flush(self) -> None:
        self.stream.flush()


@contextlib.contextmanager
def results_to(path: str):
    """Standard output goes on to the terminal and, once the block ends without an error, to
    `path` as a whole (a failed run leaves the previous results in place)."""
    if path == "-":
        yield
        return
    tee = _Tee(sys.stdout)
    sys.stdout = tee
    try:
        yield
    finally:
        sys.stdout = tee.stream
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".partial")
    tmp.write_text("".join(tee.parts), encoding="utf-8")
    tmp.replace(out)


def load_scene(path: str) -> dict:
    p = Path(path)
    if not p.is_file():
        raise SystemExit(f"bench scene {p} not found: pass its path as the first argument")
    return json.loads(p.read_text())


def variant(scene: dict, name: str) -> dict:
    """A deep copy of `scene` changed as VARIANTS[name] says."""
    s = copy.deepcopy(scene)
    if name == "no-shadow":
        for light in s.get("lights", []):
            light["cast_shadows"] = False
    elif name in ("1024", "4096"):
        s["width"] = s["height"] = int(name)
    elif name != "bench":
        raise ValueError(f"unknown variant {name!r}")
    return s


def casts_shadows(scene: dict) -> bool:
    return any(l.get("cast_shadows", False) for l in scene.get("lights", [])) and \
        scene.get("shadows", {}).get("technique", "map") != "none"


def spin_degrees(frame: int) -> float:
    """The sphere's rotation about y for frame `frame`: no two frames in a run are equal."""
    return (frame * 7.31) % 360.0


def spun(scene: dict, frame: int) -> dict:
    """`scene` with its first sphere rotated about y by spin_degrees(frame)."""
    s = copy.deepcopy(scene)
    for obj in s["objects"]:
        if obj.get("shape") == "sphere":
            t = obj.setdefault("transform", {})
            rot = list(t.get("rotate", [0.0, 0.0, 0.0]))
            rot[1] = rot[1] + spin_degrees(frame)
            t["rotate"] = rot
            break
    return s


def first(scene: dict, shape: str) -> dict:
    return next(o for o in scene["objects"] if o.get("shape") == shape)


def median(xs) -> float:
    return statistics.median(xs)


def p99(xs) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, math.ceil(0.99 * len(xs)) - 1)]


def machine() -> str:
    """One line naming the CPU, its core count and the GL renderer in use."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def git_revision() -> str:
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)
