"""The pictures of docs/importing.md: public sample models (tests/data/models) as shaded draws them.

`python scripts/model_pictures.py` writes docs/images/models/*.png; each is the file rendered with
`camera.fit` and a key and fill light, beside nothing else of the scene.
"""
from __future__ import annotations

import base64
from pathlib import Path

from PIL import Image

import renderer
from renderer.scene import Scene

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "tests" / "data" / "models"
OUT = ROOT / "docs" / "images" / "models"
LIGHTS = [{"type": "directional", "direction": [-0.5, -0.7, -0.6], "intensity": 0.9},
          {"type": "directional", "direction": [0.8, -0.2, -0.3], "intensity": 0.35},
          {"type": "point", "position": [3, 4, 5], "intensity": 0.0, "ambient": 0.1}]
PICTURES = {
    "duck": ("gltf/Duck.glb", [], {}),
    "box-textured": ("gltf/BoxTextured.gltf", ["BoxTextured0.bin", "CesiumLogoFlat.png"], {}),
    "texture-transform": ("gltf/TextureTransformTest.gltf", ["TextureTransformTest.bin", "UV.png", "Arrow.png",
                                                             "Correct.png", "NotSupported.png", "Error.png"],
                          {"camera": {"fit": True, "position": [0, 0, 5], "target": [0, 0, 0]}}),
    "vertex-colours": ("gltf/BoxVertexColors.gltf", [], {}),
    "obj-materials": ("obj/cube.obj", ["cube.mtl"], {"camera": {"fit": True, "position": [4, 3, -3]}}),
    "ply-texture": ("ply/fuze.ply", ["fuze uv.jpg"], {}),
    "stl-bodies": ("stl/multibody.stl", [], {"objects_extra": {"up_axis": "z"}}),
    "milk-truck": ("gltf/CesiumMilkTruck.glb", [], {}),
    "alpha-modes": ("gltf/AlphaBlendModeTest.glb", [], {"camera": {"fit": True, "position": [0, 1.5, 6]}}),
    "emission-map": ("gltf/pbr_cubes_emissive_spec_gloss.zip", [], {}),
}


def uri(p: Path) -> str:
    return "data:application/octet-stream;base64," + base64.b64encode(p.read_bytes()).decode("ascii")


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, (main_file, companions, extra) in PICTURES.items():
        p = MODELS / main_file
        mesh = {"shape": "mesh", "data": uri(p), **extra.get("objects_extra", {})}
        if companions:
            mesh["files"] = {c: uri(p.parent / c) for c in companions}
        scene = {"width": 320, "height": 240, "background": [0.93, 0.94, 0.96], "lighting": "blinn_phong",
                 "camera": extra.get("camera", {"fit": True}), "lights": LIGHTS, "objects": [mesh],
                 "output": {"samples": 4}}
        img = renderer.render(Scene.model_validate(scene))
        Image.fromarray(img[..., :3]).save(OUT / f"{name}.png", optimize=True)
        print(OUT / f"{name}.png")


if __name__ == "__main__":
    main()
