"""Render every preset to docs/gallery/<name>.png.

Presets with a `sweep` are rendered once per value and stacked top to bottom, so
that a scene-wide switch (lighting, shadows.technique) shows both states. The
gallery page (docs/gallery.md) is written from the presets when the site is built.
Run with `make gallery`.
"""
from __future__ import annotations

import copy
import io
import sys
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.routes.presets import load_presets  # noqa: E402
from renderer import render  # noqa: E402

OUT = ROOT / "docs" / "gallery"


def set_path(obj: dict, path: str, value) -> None:
    keys = [int(k) if k.isdigit() else k for k in path.split(".")]
    for k in keys[:-1]:
        obj = obj.setdefault(k, {}) if isinstance(k, str) else obj[k]
    obj[keys[-1]] = value


def preset_image(preset: dict) -> np.ndarray:
    """uint8 (rows, cols, 3): the scene, or its sweep values stacked vertically."""
    sweep = preset.get("sweep")
    if sweep is None:
        return render(preset["scene"])
    frames = []
    for v in sweep["values"]:
        scene = copy.deepcopy(preset["scene"])
        set_path(scene, sweep["path"], v)
        frames.append(render(scene))
    return np.concatenate(frames, axis=0)


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, preset in load_presets().items():
        img = Image.fromarray(preset_image(preset))
        buf = io.BytesIO()
        img.save(buf, format="PNG", optimize=True)
        (OUT / f"{name}.png").write_bytes(buf.getvalue())
        print(f"{name}: {img.width}×{img.height}")


if __name__ == "__main__":
    main()
