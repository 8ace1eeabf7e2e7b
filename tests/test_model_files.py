"""Real model files from public collections (tests/data/models, LICENSES.md there), drawn as authored.

Each sample renders through the GL path and is judged against the float64
reference, which reads the same file with the same materials; a textured
sample shows its texture; a file of several materials draws each part with
its own; the object's own fields win over the file's; `camera.fit` frames
any scale and offset; `shaded import` and POST /scenes/import give a scene
that renders the same image as the file itself.
"""
from __future__ import annotations

import base64
import io
import json
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from pydantic import ValidationError

import renderer
from renderer.reference import render_reference
from renderer.scene import Scene
from support.judge import assert_matches_reference

pytestmark = pytest.mark.gl

MODELS = Path(__file__).parent / "data" / "models"
SIDE = 96


def uri(path: Path, mime: str = "application/octet-stream") -> str:
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def model(main: str, *companions: str, **fields) -> dict:
    p = MODELS / main
    out = {"shape": "mesh", "data": uri(p), **fields}
    if companions:
        out["files"] = {c: uri(p.parent / c) for c in companions}
    return out


def scene_of(*objects: dict, **fields) -> dict:
    return {"width": SIDE, "height": SIDE, "camera": {"fit": True},
            "lights": [{"type": "directional", "direction": [-0.6, -0.8, -0.7]},
                       {"type": "directional", "direction": [0.8, -0.3, 0.4], "intensity": 0.4}],
            "objects": list(objects), **fields}


SAMPLES = {
    "Duck.glb": model("gltf/Duck.glb"),
    "BoxTextured.glb": model("gltf/BoxTextured.glb"),
    "BoxTextured.gltf": model("gltf/BoxTextured.gltf", "BoxTextured0.bin", "CesiumLogoFlat.png"),
    "Box.gltf": model("gltf/Box.gltf", "Box0.bin"),
    "BoxVertexColors.gltf": model("gltf/BoxVertexColors.gltf"),
    "SimpleSparseAccessor.gltf": model("gltf/SimpleSparseAccessor.gltf"),
    "TextureTransformTest.gltf": model("gltf/TextureTransformTest.gltf", "TextureTransformTest.bin", "UV.png",
                                       "Arrow.png", "Correct.png", "NotSupported.png", "Error.png"),
    "triangle_mesh_quantized.gltf": model("gltf/triangle_mesh_quantized.gltf"),
    "CesiumMilkTruck.glb": model("gltf/CesiumMilkTruck.glb"),
    "AlphaBlendModeTest.glb": model("gltf/AlphaBlendModeTest.glb"),
    "pbr_cubes_emissive_spec_gloss.zip": model("gltf/pbr_cubes_emissive_spec_gloss.zip"),
    "fuze.obj": model("obj/fuze.obj", "fuze.obj.mtl", "fuze uv.jpg"),
    "cube.obj": model("obj/cube.obj", "cube.mtl"),
    "cube-vertexcol.obj": model("obj/cube-vertexcol.obj", "cube.mtl"),
    "negative_indices.obj": model("obj/negative_indices.obj"),
    "fuze.ply": model("ply/fuze.ply", "fuze uv.jpg"),
    "fuze_ascii.ply": model("ply/fuze_ascii.ply", "fuze uv.jpg"),
    "reference.ply": model("ply/reference.ply"),
    "cube_blender_uv.ply": model("ply/cube_blender_uv.ply"),
    "unit_cube.STL": model("stl/unit_cube.STL"),
    "7_8ths_cube.stl": model("stl/7_8ths_cube.stl"),
    "multibody.stl": model("stl/multibody.stl"),
}
TEXTURED = ("Duck.glb", "BoxTextured.glb", "BoxTextured.gltf", "TextureTransformTest.gltf", "fuze.obj", "fuze.ply",
            "CesiumMilkTruck.glb")


@pytest.mark.parametrize("name", list(SAMPLES))
def test_each_sample_matches_the_reference(name):
    scene = scene_of(SAMPLES[name])
    if name == "triangle_mesh_quantized.gltf":
        scene["objects"][0]["crease_angle"] = "flat"     # one triangle, seen from whichever side the fit gives
    # Interior pixels (edges, creases and texture jumps left out by the reference's masks).
    assert_matches_reference(scene, rmse=1.0, max_steps=16, masked_share=0.6)


@pytest.mark.parametrize("name", TEXTURED)
def test_a_textured_sample_shows_its_texture(name):
    s = Scene.model_validate(scene_of(SAMPLES[name], output={"layer": "diffuse"}))
    textured = [o for o in s.drawables if o.texture is not None]
    # Every part of these samples is textured, but the truck's glass and window trim, which have a colour alone.
    assert len(textured) == len(s.drawables) - 2 * (name == "CesiumMilkTruck.glb")
    assert all(o.texture.pixels is not None for o in textured)
    img = renderer.render(s)[..., :3].astype(float)
    on = img.max(-1) > 8
    # Hue varies across the object: a grey (untextured) render has r = g = b everywhere.
    chroma = (img.max(-1) - img.min(-1))[on]
    assert on.mean() > 0.1 and np.percentile(chroma, 90) > 25, np.percentile(chroma, 90)


def test_a_file_of_several_materials_draws_each_part_with_its_own():
    s = Scene.model_validate(scene_of(SAMPLES["cube.obj"]))
    kd = sorted(tuple(o.material.k_d()) for o in s.drawables)
    assert len(s.drawables) == 3 and kd == sorted([(1.0, 1.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)])
    ref = render_reference(s)
    assert len(set(np.unique(ref.ids)) - {-1}) >= 2         # the fitted view sees two of the three parts


def test_vertex_colours_colour_every_shading_mode():
    for shading in ("flat", "gouraud", "phong"):
        scene = scene_of(SAMPLES["BoxVertexColors.gltf"], shading=shading)
        gl, ref = assert_matches_reference(scene, rmse=1.0, max_steps=8, masked_share=0.6)
        chroma = gl[..., :3].max(-1).astype(int) - gl[..., :3].min(-1)
        # Flat: one colour a face, the mean of its corners' (greyer than the corners themselves).
        assert chroma[ref.ids >= 0].max() > (25 if shading == "flat" else 40), shading


def test_the_objects_own_fields_win_over_the_files():
    own = {"color": [0.2, 0.4, 1.0], "diffuse": 0.9}
    s = Scene.model_validate(scene_of({**SAMPLES["cube.obj"], "material": own}))
    assert all(np.allclose(o.material.k_d(), (0.18, 0.36, 0.9)) for o in s.drawables)
    s = Scene.model_validate(scene_of({**SAMPLES["Duck.glb"], "texture": {"procedural": {"kind": "checker"}}}))
    assert s.drawables[0].texture.procedural.kind == "checker"


def test_normals_split_at_the_crease_where_a_file_gives_none():
    obj = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n" + \
        b"f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"
    cube = {"shape": "mesh", "data": "data:model/obj;base64," + base64.b64encode(obj).decode()}
    creased = Scene.model_validate({"objects": [cube]}).drawables[0].arrays
    smooth = Scene.model_validate({"objects": [{**cube, "crease_angle": "smooth"}]}).drawables[0].arrays
    assert len(creased[0]) == 24 and len(smooth[0]) == 8 and smooth[2] is None
    # Each face flat: every corner's normal is its face's axis.
    assert np.allclose(np.abs(creased[2]).max(1), 1.0)
    # The STL stays faceted, a glTF without normals is flat (its specification's rule).
    stl = Scene.model_validate({"objects": [SAMPLES["unit_cube.STL"]]}).drawables[0].arrays
    assert len(stl[0]) == 3 * len(stl[1])


def test_companions_are_named_as_the_file_names_them():
    missing = model("obj/fuze.obj", "fuze.obj.mtl")
    with pytest.raises(ValidationError, match="fuze uv.jpg', which the mesh's `files` does not hold"):
        Scene.model_validate({"objects": [missing]})
    extra = model("gltf/Box.gltf", "Box0.bin")
    extra["files"]["stray.png"] = extra["files"]["Box0.bin"]
    with pytest.raises(ValidationError, match="never names 'stray.png'"):
        Scene.model_validate({"objects": [extra]})


def test_a_zip_of_the_model_and_its_companions_renders_as_the_files_do():
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name in ("fuze.obj", "fuze.obj.mtl", "fuze uv.jpg"):
            z.write(MODELS / "obj" / name, f"fuze/{name}")
    zipped = {"shape": "mesh", "data": "data:application/zip;base64," + base64.b64encode(buf.getvalue()).decode()}
    a = renderer.render(Scene.model_validate(scene_of(zipped)))
    b = renderer.render(Scene.model_validate(scene_of(SAMPLES["fuze.obj"])))
    assert a.tobytes() == b.tobytes()


@pytest.mark.parametrize("scale", [1e-6, 1e-3, 1.0, 1e3, 1e6])
@pytest.mark.parametrize("offset", [0.0, 1e6])
@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
def test_fit_frames_any_scale_and_offset_within_the_margin(scale, offset, projection):
    duck = {**SAMPLES["Duck.glb"], "transform": {"scale": scale, "translate": [offset, -offset, 0.5 * offset]}}
    margin = 0.1
    scene = scene_of(duck, camera={"fit": True, "margin": margin, "projection": projection})
    img = renderer.render(Scene.model_validate(scene))
    ys, xs = np.nonzero(img[..., :3].max(-1) > 0)
    # The larger extent touches the margin on both sides (within a pixel); the other stays inside it.
    gap = margin * SIDE / 2
    lo_x, hi_x, lo_y, hi_y = xs.min(), SIDE - 1 - xs.max(), ys.min(), SIDE - 1 - ys.max()
    tight = min(max(lo_x, hi_x), max(lo_y, hi_y))
    assert abs(tight - gap) <= 1.5 and min(lo_x, hi_x, lo_y, hi_y) >= gap - 1.5, (lo_x, hi_x, lo_y, hi_y)
    assert abs(lo_x - hi_x) <= 2 or abs(lo_y - hi_y) <= 2      # centred along the tight axis


def test_fit_keeps_the_direction_and_names_the_objects():
    s = Scene.model_validate({"camera": {"fit": [1], "position": [0, 0, 9], "target": [0, 0, 8]}, "objects": [
        {"shape": "sphere", "transform": {"translate": [50, 0, 0]}}, {"shape": "box"}]})
    assert s.camera.position[:2] == (0.0, 0.0) and s.camera.target == (0.0, 0.0, 0.0)
    with pytest.raises(ValidationError, match="camera.fit names object 5"):
        Scene.model_validate({"camera": {"fit": [5]}, "objects": [{"shape": "box"}]})
    with pytest.raises(ValidationError, match="camera.margin applies with camera.fit only"):
        Scene.model_validate({"camera": {"margin": 0.2}})


def test_a_z_up_model_in_millimetres_stands_upright_in_metres():
    tall = {"shape": "mesh", "vertices": [[0, 0, 0], [10, 0, 0], [0, 10, 0], [0, 0, 1000]],
            "faces": [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], "up_axis": "z", "unit": "mm"}
    s = Scene.model_validate({"objects": [tall]})
    m = s.drawables[0].transform.to_matrix()
    top = m[:3, :3] @ np.array([0, 0, 1000.0]) + m[:3, 3]
    assert np.allclose(top, [0, 1.0, 0])


def test_the_render_says_which_camera_it_fitted(client):
    r = client.post("/render", json=scene_of(SAMPLES["Box.gltf"]))
    assert r.status_code == 200
    cam = json.loads(r.headers["x-camera"])
    again = client.post("/render", json={**scene_of(SAMPLES["Box.gltf"]), "camera": cam})
    assert again.content == r.content
    assert "x-camera" not in client.post("/render", json={"width": 8, "height": 8}).headers


@pytest.mark.parametrize("name", ["Duck.glb", "cube.obj", "fuze.ply", "TextureTransformTest.gltf", "multibody.stl"])
def test_import_renders_the_image_the_file_renders(client, name):
    # glTF's exponents are Blinn's: import says blinn_phong, so the direct render says it too.
    lighting = "blinn_phong" if name.endswith((".glb", ".gltf")) else "phong"
    r = client.post("/scenes/import", json=scene_of(SAMPLES[name], lighting=lighting))
    assert r.status_code == 200, r.text
    body = r.json()
    imported = body["scene"]
    assert all(o["shape"] == "mesh" and "vertices" in o and "data" not in o for o in imported["objects"])
    assert any(note.startswith("camera: fitted") for note in body["notes"])
    direct = client.post("/render", json=scene_of(SAMPLES[name], lighting=lighting)).content
    assert client.post("/render", json=imported).content == direct


def test_import_of_a_file_without_lights_states_its_rig(client):
    r = client.post("/scenes/import", json={"objects": [SAMPLES["Box.gltf"]]}).json()
    assert len(r["scene"]["lights"]) == 2 and any("key and fill rig" in n for n in r["notes"])
    assert r["scene"]["lighting"] == "blinn_phong"


def test_shaded_import_writes_a_scene_that_renders(tmp_path):
    out = tmp_path / "scene.json"
    p = subprocess.run([sys.executable, "-m", "app.cli", "import", str(MODELS / "obj" / "fuze.obj"),
                        str(MODELS / "obj" / "fuze.obj.mtl"), str(MODELS / "obj" / "fuze uv.jpg"), "-o", str(out),
                        "--width", "64", "--height", "64"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "key and fill rig" in p.stderr
    scene = json.loads(out.read_text())
    img = renderer.render(Scene.model_validate(scene))
    assert img.shape[:2] == (64, 64) and (img[..., :3].max(-1) > 0).mean() > 0.05
    Image.fromarray(img[..., :3]).save(tmp_path / "import.png")


def test_the_alpha_mode_sample_cuts_at_each_cutoff_and_maps_its_normals():
    s = Scene.model_validate(scene_of(SAMPLES["AlphaBlendModeTest.glb"]))
    cutoffs = sorted(o.texture.alpha_cutoff for o in s.drawables if o.texture and o.texture.alpha_cutoff is not None)
    assert cutoffs == [0.25, 0.5, 0.75]               # MatCutoff25, MatCutoffDefault (glTF's 0.5), MatCutoff75
    assert all(o.texture.cuts for o in s.drawables if o.texture and o.texture.alpha_cutoff is not None)
    assert [o.bump.field for o in s.drawables if o.bump is not None] == ["normal"]     # MatBed's normalTexture
    # Each panel's texture is opaque at the bottom and clear at the top, with the cutoffs marked beside it:
    # the higher the cutoff, the less of its panel is drawn.
    ref = render_reference(s)
    drawn = {o.texture.alpha_cutoff: int((ref.ids == i).sum()) for i, o in enumerate(s.drawables)
             if o.texture and o.texture.alpha_cutoff is not None}
    assert drawn[0.25] > drawn[0.5] > drawn[0.75] > 0


def test_an_emission_map_from_a_zipped_gltf_shows_its_image():
    s = Scene.model_validate(scene_of(SAMPLES["pbr_cubes_emissive_spec_gloss.zip"], output={"layer": "ambient"}))
    (emissive,) = [i for i, o in enumerate(s.drawables) if o.emission_map is not None]
    assert s.drawables[emissive].material.emission == (1.0, 1.0, 1.0)
    img = renderer.render(s)[..., :3].astype(int)
    ref = render_reference(s)
    cube = img[ref.ids == emissive]
    # green_rectangular_texture.png: dark green rectangles, mean (0, 59.5, 1.5) levels, where a plain emission
    # would be white; the cube is a few pixels wide, so its mipmapped texels average the image.
    assert np.allclose(cube.mean(axis=0), (0.0, 59.5, 1.5), atol=8)
