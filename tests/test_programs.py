"""Every feature combination compiles; a minimal scene's source holds nothing it does not use."""
from __future__ import annotations

import dataclasses
import itertools

import pytest

from renderer.features import Features, derive_features
from renderer.gpu.shader_source import ShaderSourceError, compose, resolve
from renderer.scene import Scene

pytestmark = pytest.mark.gl

# The values each feature field can take (light counts: 0, 1 and 2 of each kind).
VALUES = {
    "shading": ["flat", "gouraud", "phong"],
    "lighting": ["phong", "blinn_phong"],
    "projection": ["perspective", "orthographic"],
    "num_dir_lights": [0, 1, 2],
    "num_point_lights": [0, 1],
    "num_spot_lights": [0, 2],
    "diffuse": [False, True],
    "specular": [False, True],
    "layer": ["combined", "ambient", "diffuse", "specular", "shadow", "normal", "depth", "uv"],
    "encoding": ["linear", "srgb"],
    "texture": [None, "image", "checker", "stripes", "fake_sphere", "noise"],
    "texture_mode": [None, "modulate", "replace"],
    "uv": [False, True],
    "bump": [None, "image", "normal", "checker", "stripes", "fake_sphere", "noise"],
    "emission_map": [None, "image", "checker", "stripes", "fake_sphere", "noise"],
    "alpha_cutoff": [False, True],
    "blend": [None, "constant", "texture"],
    "num_dir_light_shadows": [0, 1],
    "num_point_light_shadows": [0, 1],
    "num_spot_light_shadows": [0, 2],
    "shadow_technique": [None, "map", "planar"],
    "shadow_filter": [None, "hard", "pcf"],
    "shadow_offset": [None, "normal", "explicit"],
    "instanced": [False, True],
    "vertex_color": [False, True],
}

# Shadowed lights per type (dir, point, spot) for the shadow combinations.
# (2, 1, 3): more matrix lights than MAX_SHADOW_CLIP_VARYINGS, transformed per pixel.
SHADOW_COUNTS = [(1, 0, 0), (0, 1, 0), (0, 0, 2), (1, 1, 2), (2, 1, 3)]


def test_values_cover_every_field():
    assert set(VALUES) >= {f.name for f in dataclasses.fields(Features)}


def _combinations():
    base = ["shading", "num_dir_lights", "num_point_lights", "num_spot_lights", "specular", "lighting"]
    for combo in itertools.product(*(VALUES[k] for k in base)):
        yield Features(**dict(zip(base, combo)))
    for layer, enc, proj, shading in itertools.product(VALUES["layer"], VALUES["encoding"], VALUES["projection"],
                                                       VALUES["shading"]):
        yield Features(layer=layer, encoding=enc, projection=proj, shading=shading, num_point_lights=1,
                       uv=layer == "uv", diffuse=layer in ("combined", "diffuse"),
                       specular=layer in ("combined", "specular"))
    yield from _texture_combinations()
    yield from _vertex_colour_combinations()
    yield from _shadow_combinations()
    # Per-instance transforms and materials in every shading mode and layer, lit or not.
    for shading, layer, spec in itertools.product(VALUES["shading"], VALUES["layer"], [False, True]):
        yield Features(shading=shading, layer=layer, num_point_lights=1, uv=layer == "uv",
                       diffuse=layer in ("combined", "diffuse"), specular=spec and layer in ("combined", "specular"),
                       instanced=True)


def _texture_combinations():
    # Every texture kind in both modes, every bump kind, in every shading mode and encoding,
    # alone and together, lit and in the layers that read them.
    kinds = VALUES["texture"][1:]
    for shading, enc, kind, mode in itertools.product(VALUES["shading"], VALUES["encoding"], kinds,
                                                      ["modulate", "replace"]):
        lit = mode == "modulate"
        yield Features(shading=shading, encoding=enc, texture=kind, texture_mode=mode, uv=True,
                       num_point_lights=1 if lit else 0, diffuse=lit, specular=lit)
    for shading, bump, texture, spec in itertools.product(VALUES["shading"], VALUES["bump"][1:],
                                                          [None, "image", "noise"], [False, True]):
        yield Features(shading=shading, bump=bump, texture=texture, texture_mode=texture and "modulate", uv=True,
                       num_dir_lights=1, num_spot_lights=2, specular=spec)
    for shading, bump, layer in itertools.product(VALUES["shading"], VALUES["bump"][1:], ["normal", "specular"]):
        yield Features(shading=shading, bump=bump, layer=layer, uv=True, diffuse=False,
                       num_point_lights=1 if layer == "specular" else 0, specular=layer == "specular")
    # Every emission map kind in every shading mode and encoding, with a texture and a bump map, lit and in
    # the ambient layer.
    for shading, enc, kind, layer in itertools.product(VALUES["shading"], VALUES["encoding"],
                                                       VALUES["emission_map"][1:], ["combined", "ambient"]):
        lit = layer == "combined"
        yield Features(shading=shading, encoding=enc, emission_map=kind, layer=layer, uv=True,
                       texture="image", texture_mode="modulate", bump="normal" if lit else None,
                       num_point_lights=int(lit), diffuse=lit, specular=lit)
    # Blending, constant and by the texture's alpha, in every shading mode and layer, with a cut-out too.
    for shading, layer, blend, cutout in itertools.product(VALUES["shading"], VALUES["layer"], VALUES["blend"][1:],
                                                           [False, True]):
        shows = layer in ("combined", "ambient", "diffuse")
        yield Features(shading=shading, layer=layer, blend=blend, alpha_cutoff=cutout,
                       uv=shows or blend == "texture" or cutout or layer == "uv",
                       texture="image" if shows else None, texture_mode="modulate" if shows else None,
                       num_point_lights=1, diffuse=layer in ("combined", "diffuse"),
                       specular=layer in ("combined", "specular"))
    # Cut-outs in every shading mode and layer (those that show the texture and those that do not),
    # instanced or not, with shadows received.
    for shading, layer, instanced, technique in itertools.product(VALUES["shading"], VALUES["layer"],
                                                                  VALUES["instanced"], [None, "map", "planar"]):
        shows = layer in ("combined", "ambient", "diffuse")
        lit = layer in ("combined", "diffuse", "specular")
        yield Features(shading=shading, layer=layer, alpha_cutoff=True, uv=True, instanced=instanced,
                       texture="image" if shows else None, texture_mode="modulate" if shows else None,
                       num_point_lights=int(lit), diffuse=layer in ("combined", "diffuse"),
                       specular=layer in ("combined", "specular"), shadow_technique=technique,
                       num_point_light_shadows=int(technique is not None and lit),
                       shadow_filter="pcf" if technique == "map" else None,
                       shadow_offset="normal" if technique == "map" else None)


def _vertex_colour_combinations():
    # Vertex colours in every shading mode and the layers they colour, with a texture, a bump map
    # (not both with flat instancing: instanceable() says so) and instanced.
    for shading, layer, texture, bump, instanced in itertools.product(
            VALUES["shading"], ["combined", "ambient", "diffuse"], [None, "image"], [None, "noise"], VALUES["instanced"]):
        if instanced and shading == "flat" and bump is not None:
            continue
        yield Features(shading=shading, layer=layer, vertex_color=True, num_point_lights=1, specular=True,
                       diffuse=layer in ("combined", "diffuse"), texture=texture,
                       texture_mode=texture and "modulate", bump=bump, uv=texture is not None or bump is not None,
                       instanced=instanced)


def _shadow_combinations():
    # Every shadow technique and filter with every shading mode, lit and in the shadow layer.
    # Map lookups with each kind of offset (the automatic normal offset, an explicit bias, none).
    for shading, (technique, filt, offset), counts, layer, spec in itertools.product(
            VALUES["shading"], [("map", "hard", "normal"), ("map", "pcf", "normal"), ("map", "hard", None),
                                ("map", "pcf", "explicit"), ("planar", None, None)], SHADOW_COUNTS,
            ["combined", "shadow", "specular"], [False, True]):
        lit = layer != "shadow"
        yield Features(shading=shading, layer=layer, specular=lit and spec, diffuse=layer == "combined",
                       num_dir_lights=(counts[0] + 1) if lit else 0, num_point_lights=counts[1] if lit else 0,
                       num_spot_lights=counts[2] if lit else 0, num_dir_light_shadows=counts[0],
                       num_point_light_shadows=counts[1], num_spot_light_shadows=counts[2],
                       shadow_technique=technique, shadow_filter=filt, shadow_offset=offset)
    # Textures, bump maps and shadows together: their samplers must not share a unit.
    for shading, (technique, filt), texture, bump, instanced in itertools.product(
            VALUES["shading"], [("map", "hard"), ("map", "pcf"), ("planar", None)], [None, "image", "checker"],
            [None, "image", "noise"], VALUES["instanced"]):
        yield Features(shading=shading, specular=True, num_dir_lights=1, num_point_lights=1, num_spot_lights=1,
                       num_dir_light_shadows=1, num_point_light_shadows=1, num_spot_light_shadows=1,
                       shadow_technique=technique, shadow_filter=filt,
                       shadow_offset="normal" if technique == "map" else None, texture=texture,
                       texture_mode=texture and "modulate", bump=bump, uv=True,
                       instanced=instanced and not (shading == "flat" and bump is not None))


def test_every_combination_compiles():
    from renderer.pipeline import Renderer

    r = Renderer(program_capacity=4096)
    n = 0
    try:
        for f in _combinations():
            r.program_for(f)
            n += 1
        for planar, instanced, cutout in itertools.product([False, True], repeat=3):
            r.shaders.caster(planar, instanced, cutout)
    finally:
        r.release()
    assert n > 200


def test_minimal_scene_source_is_minimal():
    (f,) = derive_features(Scene.model_validate({"objects": [{"shape": "sphere"}]}))
    vs, _ = compose("main.vert", f.defines(), "vertex")
    fs, _ = compose("main.frag", f.defines(), "fragment")
    from renderer.gpu.context import create_context
    ctx, _ = create_context()
    try:
        prog = ctx.program(vertex_shader=vs, fragment_shader=fs)
        members = set(prog._members)
    finally:
        ctx.release()
    # No specular uniform, no texture or uv input survives in a diffuse-only sphere's program.
    assert "u_ks" not in members and "u_shininess" not in members
    assert "a_uv" not in members
    assert not [m for m in members if any(w in m.lower() for w in ("shadow", "tex", "bump", "map"))]
    assert f.defines().get("NUM_POINT_LIGHTS") == "0" and "USE_SPECULAR" not in f.defines()


def test_missing_chunk_fails_loudly(tmp_path, monkeypatch):
    import renderer.gpu.shader_source as ss
    (tmp_path / "chunks").mkdir()
    (tmp_path / "entry.vert").write_text("#include <nowhere>\n")
    monkeypatch.setattr(ss, "SHADER_DIR", tmp_path)
    with pytest.raises(ShaderSourceError, match="nowhere"):
        ss.resolve("entry.vert")


def test_line_markers_name_the_chunk():
    src, files = resolve("main.frag")
    assert files[0] == "main.frag" and "chunks/common.glsl" in files
    from renderer.gpu.shader_source import LINE_STRIDE, explain_compile_error
    i = files.index("chunks/common.glsl")
    assert f"#line {i * LINE_STRIDE + 1} {i}" in src
    assert explain_compile_error(f"0:{i * LINE_STRIDE + 7}(3): error: x", dict(enumerate(files))).startswith(
        "chunks/common.glsl:7(")


def test_a_compile_error_names_its_chunk_in_either_stage():
    from renderer.gpu.shader_source import LINE_STRIDE, compose, explain_compile_error
    _, vfiles = compose("main.vert", {}, "vertex")
    _, ffiles = compose("main.frag", {}, "fragment")
    assert not set(vfiles) & set(ffiles)
    files = {**vfiles, **ffiles}
    k = next(k for k, name in ffiles.items() if name == "chunks/common.glsl")
    # Mesa prints 0 for every source-string number: the line number alone carries the file.
    assert explain_compile_error(f"0:{k * LINE_STRIDE + 3}(1): error: y", files).startswith("chunks/common.glsl:3(")
    assert explain_compile_error(f"0:{3}(1): error: z", files).startswith("main.vert:3(")


def test_second_identical_render_compiles_and_uploads_nothing():
    from renderer.pipeline import Renderer
    r = Renderer()
    try:
        s = Scene.model_validate({"width": 16, "height": 16, "objects": [{"shape": "sphere"}, {"shape": "box"}]})
        first = r.render(s)
        second = r.render(s)
        assert first.compiles >= 1 and first.uploads >= 1
        assert second.compiles == 0 and second.uploads == 0
    finally:
        r.release()
