"""The documentation's explained pixels: POST docs/probe-request.json to /render/probe (in process),
write the answer to docs/results/probe-example.json and a figure to docs/images/probe.png.

The figure is the GPU render with each probed pixel ringed and numbered, above the lighting
equation with each pixel's numbers (docs/probe.md). Run: `.venv/bin/python scripts/probe_figure.py`.
"""
from __future__ import annotations

import io
import json
import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fastapi.testclient import TestClient  # noqa: E402

from app.main import create_app  # noqa: E402
from app.settings import Settings  # noqa: E402

REQUEST = ROOT / "docs" / "probe-request.json"
ANSWER = ROOT / "docs" / "results" / "probe-example.json"
FIGURE = ROOT / "docs" / "images" / "probe.png"
ZOOM = 2                       # the render drawn at twice its size
MARK = (255, 214, 0)
FONT = ImageFont.load_default(size=13)     # Pillow's own font: the same figure on every machine
LINE = 17


def _rgb(v) -> str:
    return "(" + ", ".join(f"{c:.3f}" for c in v) + ")"


def _lines(p: dict, n: int, lighting: str) -> list[tuple[str, str]]:
    """The pixel's equation, one term a line: (label, value), the values drawn in a column."""
    x, y = p["pixel"]
    out = [(f"{n}  pixel ({x}, {y})", "")]
    if p["hit"] is None:
        return out + [("   background", ""), ("   value / gpu", f"{p['value']} / {p['gpu']}")]
    hit, t = p["hit"], p["terms"]
    out.append((f"   {hit['shape']} {hit['object']}, {p['shading']['mode']} shading",
                f"N = {_rgb(hit['normal'])}, V = {_rgb(p['view'])}"))
    if t["texture"] is not None:
        out.append((f"   texture ({t['texture']['mode']})", f"T = {_rgb(t['texture']['color'])}"))
    out.append(("   emission", _rgb(t["emission"])))
    out.append(("   global ambient   k_a·I_a", _rgb(t["global_ambient"])))
    spec = "N·H" if lighting == "blinn_phong" else "R·V"
    spec_key = "n_dot_h" if lighting == "blinn_phong" else "r_dot_v"
    for i, light in enumerate(t["lights"]):
        state = {1.0: "lit", 0.0: "shadowed"}.get(light["visibility"], f"visibility {light['visibility']:.2f}")
        out.append((f"   light {i}: {light['type']}, {state}",
                    f"N·L = {light['n_dot_l']:.3f}, {spec} = {light[spec_key]:.3f}, "
                    f"f_att = {light['attenuation']:.3f}, f_spot = {light['spot']:.3f}"))
        out.append(("      ambient   k_a·A", _rgb(light["ambient"])))
        out.append(("      diffuse   vis·k_d·f·I_d·N·L", _rgb(light["diffuse"])))
        out.append((f"      specular  vis·k_s·f·I_s·{spec}^n", _rgb(light["specular"])))
    out.append(("   sum (linear, unclamped)", _rgb(p["color"])))
    out.append(("   value / gpu", f"{p['value']} / {p['gpu']}"))
    return out


def main() -> None:
    body = json.loads(REQUEST.read_text())
    with TestClient(create_app(Settings())) as client:
        r = client.post("/render/probe", json=body)
        r.raise_for_status()
        answer = r.json()
        scene = {**body["scene"], "output": {**body["scene"].get("output", {}), "format": "png"}}
        png = client.post("/render", json=scene)
        png.raise_for_status()
    ANSWER.write_text(json.dumps(answer, indent=1) + "\n")

    image = Image.open(io.BytesIO(png.content)).convert("RGB")
    w, h = image.size
    image = image.resize((w * ZOOM, h * ZOOM), Image.NEAREST)
    text = [line for n, p in enumerate(answer["pixels"], 1) for line in _lines(p, n, answer["lighting"]) + [("", "")]]
    column = max(int(FONT.getlength(label)) for label, value in text if value) + 16
    width = column + max(int(FONT.getlength(value)) for _, value in text) + 24
    top = h * ZOOM + 12      # the text under the image: the figure stays narrow enough to read on a page
    fig = Image.new("RGB", (max(w * ZOOM, width), top + LINE * len(text)), (255, 255, 255))
    fig.paste(image, (0, 0))
    draw = ImageDraw.Draw(fig)
    for n, p in enumerate(answer["pixels"], 1):
        cx, cy = (p["pixel"][0] + 0.5) * ZOOM, (p["pixel"][1] + 0.5) * ZOOM
        draw.ellipse((cx - 9, cy - 9, cx + 9, cy + 9), outline=MARK, width=2)
        draw.text((cx + 11, cy - 20), str(n), fill=MARK, font=FONT)
    for i, (label, value) in enumerate(text):
        draw.text((12, top + i * LINE), label, fill=(20, 20, 20), font=FONT)
        draw.text((12 + column, top + i * LINE), value, fill=(20, 20, 20), font=FONT)
    fig.save(FIGURE, optimize=True)
    print(f"wrote {ANSWER.relative_to(ROOT)} and {FIGURE.relative_to(ROOT)} ({fig.size[0]}×{fig.size[1]})")


if __name__ == "__main__":
    main()
