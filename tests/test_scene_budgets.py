"""The scene model's budgets before work, in process: counts and keys before items, images decoded once
within the scene's budget, mesh files checked against their length before trimesh parses them, strict
numbers in inline arrays, and 422s of bounded size that carry no library text.

The same attacks against a real server, with their time and memory bounds: tests/test_hostile_scene.py.
"""
from __future__ import annotations

import base64
import dataclasses
import json
import random
import struct

import numpy as np
import pytest
from pydantic import ValidationError

from support import hostile_inputs as H
from app.error_format import MAX_ERRORS, readable_errors
from renderer.limits import get_limits, set_limits
from renderer.scene import Scene, TextureSource
from renderer.scene import budget, images, mesh_checks, mesh_files
from renderer.scene.base import ECHO_CHARS, echo
from renderer.scene.payloads import payload_bytes


def errors(data) -> list[dict]:
    with pytest.raises(ValidationError) as info:
        Scene.model_validate(data)
    return info.value.errors(include_url=False)


def only(data) -> dict:
    errs = errors(data)
    assert len(errs) == 1, errs
    return errs[0]


@pytest.fixture
def limits():
    """Set limits for one test (keyword arguments over the defaults); the previous ones come back after."""
    before = get_limits()
    yield lambda **kw: set_limits(dataclasses.replace(before, **kw))
    set_limits(before)


@pytest.fixture
def calls(monkeypatch):
    """Count the calls of a module's function: calls(module, "name") → a list that grows by one a call."""
    def watch(module, name):
        seen, real = [], getattr(module, name)

        def wrapper(*a, **kw):
            seen.append(a)
            return real(*a, **kw)
        monkeypatch.setattr(module, name, wrapper)
        return seen
    return watch


def uri(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode()


def mesh(raw: bytes, fmt: str, **kw) -> dict:
    return {"shape": "mesh", "format": fmt, "data": base64.b64encode(raw).decode(), **kw}


TRIANGLE_OBJ = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"


# ---------------------------------------------------------------- counts and keys before items

@pytest.mark.parametrize("key,setting", [("objects", "max_objects"), ("lights", "max_lights")])
def test_an_over_long_list_is_one_error_before_its_items(key, setting):
    limit = getattr(get_limits(), setting)
    e = only({key: [1] * 400_000})
    assert e["type"] == "too_long" and e["loc"] == (key,)
    assert e["msg"] == f"400000 {key} is over the limit of {limit}"
    assert e["ctx"] == {"max_length": limit, "actual_length": 400_000}


def test_the_count_limit_is_the_setting(limits):
    limits(max_objects=2)
    assert only({"objects": [{"shape": "box"}] * 3})["msg"] == "3 objects is over the limit of 2"
    Scene.model_validate({"objects": [{"shape": "box"}] * 2})


def test_a_matrix_of_the_wrong_length_is_one_error():
    e = only({"objects": [{"shape": "box", "transform": {"matrix": ["a"] * 400_000}}]})
    assert e["loc"] == ("objects", 0, "box", "transform", "matrix") and "got 400000" in e["msg"]


@pytest.mark.parametrize("where,loc", [("top", ()), ("object", ("objects", 0, "box"))])
def test_more_keys_than_fields_is_one_error_naming_a_few(where, loc):
    keys = {f"k{i}": 1 for i in range(100_000)}
    data = keys if where == "top" else {"objects": [{"shape": "box", **keys}]}
    e = only(data)
    assert e["type"] == "extra_forbidden" and e["loc"] == loc
    assert e["msg"].startswith("100000 unknown fields: 'k0', 'k1', 'k2', 'k3', 'k4', …")
    assert len(e["msg"]) < 400


def test_a_few_unknown_keys_are_still_named_one_by_one():
    errs = errors({"wdith": 5, "hieght": 5})
    assert sorted(e["loc"] for e in errs) == [("hieght",), ("wdith",)]
    assert all(e["type"] == "extra_forbidden" for e in errs)


@pytest.mark.parametrize("data,loc,what", [
    ({"objects": [{"shape": "x" * 2_000_000}]}, ("objects", 0), "shape"),
    ({"lights": [{"type": "x" * 2_000_000}]}, ("lights", 0), "light type"),
])
def test_an_unknown_tag_is_echoed_once_and_short(data, loc, what):
    e = only(data)
    assert e["type"] == "union_tag_invalid" and e["loc"] == loc
    assert e["msg"].startswith(f"unknown {what} '" + "x" * ECHO_CHARS + "'… (2000000 characters)")
    assert len(e["msg"]) < 200 and "tag" not in e["ctx"]


def test_echo_bounds_what_it_shows():
    assert echo("ab") == "'ab'"
    assert len(echo("x" * 10**6)) < ECHO_CHARS + 40
    assert len(echo([1] * 10**6)) < 40 and len(echo({i: i for i in range(1000)})) < 60


# ---------------------------------------------------------------- the 422 list

def _many_errors(n: int) -> ValidationError:
    with pytest.raises(ValidationError) as info:
        Scene.model_validate({"objects": [{"shape": "box", "size": -1}] * n})
    return info.value


def test_readable_errors_lists_the_first_ones_and_counts_the_rest():
    exc = _many_errors(200)
    out = readable_errors(exc)
    assert len(out) == MAX_ERRORS + 1 and exc.error_count() == 200
    assert [tuple(e["loc"]) for e in out[:2]] == [("body", "objects", 0, "size"),
                                                  ("body", "objects", 1, "size")]
    last = out[-1]
    assert last["type"] == "too_many_errors" and last["loc"] == ("body",)
    assert last["ctx"] == {"omitted": 200 - MAX_ERRORS} and "180 more errors not listed" in last["msg"]
    assert set(out[0]) <= {"type", "loc", "msg", "ctx"}
    json.dumps(out)


def test_readable_errors_drops_the_exception_and_cuts_long_keys():
    with pytest.raises(ValidationError) as info:
        Scene.model_validate({"camera": {"position": [0, 0, 0], "target": [0, 0, 0]}, "k" * 10_000: 1})
    out = readable_errors(info.value)
    assert all("error" not in e.get("ctx", {}) for e in out)
    assert max(len(str(p)) for e in out for p in e["loc"]) < 100
    assert len(readable_errors(_many_errors(3))) == 3


# ---------------------------------------------------------------- textures: headers, budget, one decode

def test_distinct_images_over_the_budget_are_refused_from_their_headers(calls):
    decodes = calls(images, "_decode_pixels")
    pngs = [H.bilevel_png(mark=i) for i in range(16)]
    e = only({"objects": [{"shape": "box", "texture": {"image": uri(p)}} for p in pngs]})
    # four 4096² images are 256 MiB decoded: the fifth passes the budget
    assert e["loc"] == ("objects", 4, "box", "texture", "image")
    assert f"over the limit of {256 << 20} bytes per scene" in e["msg"] and "4096×4096" in e["msg"]
    assert decodes == []


def test_the_budget_is_the_setting_and_counts_bump_heights(limits):
    img = uri(H.bilevel_png(64, mark=1))
    limits(max_scene_texture_bytes=2 * 64 * 64 * 4 - 1)
    scene = {"objects": [{"shape": "box", "texture": {"image": img}},
                         {"shape": "sphere", "bump": {"height": {"image": uri(H.bilevel_png(64, mark=2))}}}]}
    assert only(scene)["loc"] == ("objects", 1, "sphere", "bump", "height", "image")
    limits(max_scene_texture_bytes=2 * 64 * 64 * 4)
    Scene.model_validate(scene)


def test_the_same_image_decodes_once_into_one_array(calls):
    decodes = calls(images, "_decode_pixels")
    png = H.bilevel_png(256)
    as_uri, plain = uri(png), base64.b64encode(png).decode()   # the same bytes written two ways
    scene = Scene.model_validate({"objects": [{"shape": "box", "texture": {"image": as_uri}}] * 15 + [
        {"shape": "sphere", "texture": {"image": plain, "wrap": "clamp"}, "bump": {"height": {"image": as_uri}}}]})
    assert len(decodes) == 1
    sources = [o.texture for o in scene.objects] + [scene.objects[-1].bump.height]
    assert all(s.pixels is sources[0].pixels and s.digest == sources[0].digest for s in sources)
    assert sources[0].pixels.shape == (256, 256, 4) and not sources[0].pixels.flags.writeable


def test_identical_images_count_once_against_the_budget(limits):
    limits(max_scene_texture_bytes=256 * 256 * 4)
    img = uri(H.bilevel_png(256))
    Scene.model_validate({"objects": [{"shape": "box", "texture": {"image": img}}] * 16})


def test_counts_come_before_any_image_is_read(calls, limits):
    limits(max_objects=256)
    reads = calls(budget, "read_image")
    e = only({"objects": [{"shape": "box", "texture": {"image": uri(H.bilevel_png(mark=i))}} for i in range(300)]})
    assert e["msg"] == "300 objects is over the limit of 256" and reads == []


def test_the_scene_limits_come_before_any_image_is_decoded(calls, limits):
    decodes = calls(images, "_decode_pixels")
    limits(max_triangles_per_scene=100)
    e = only({"objects": [{"shape": "sphere", "texture": {"image": uri(H.bilevel_png(64))}}]})
    assert "triangles, over the limit of 100" in e["msg"] and decodes == []


def test_an_invalid_field_elsewhere_stops_the_decode(calls):
    decodes = calls(images, "_decode_pixels")
    errs = errors({"width": 0, "objects": [{"shape": "box", "texture": {"image": uri(H.bilevel_png(64))}}]})
    assert [e["loc"] for e in errs] == [("width",)] and decodes == []


def test_a_truncated_image_is_named_at_its_field():
    e = only({"objects": [{"shape": "box"}, {"shape": "box", "texture": {"image": uri(H.truncated_png())}}]})
    assert e["loc"] == ("objects", 1, "box", "texture", "image")
    assert e["msg"] == "texture image could not be decoded as PNG, JPEG or WebP: its pixel data is truncated or damaged"


def test_a_source_validated_alone_decodes_at_once():
    src = TextureSource.model_validate({"image": uri(H.bilevel_png(8, mark=0))})
    assert src.pixels.shape == (8, 8, 4) and src.pending_image is None
    assert src.pixels[7, 0, 0] == 255 and src.pixels[0, 0, 0] == 0   # row 0 is the bottom row


@pytest.mark.parametrize("data,message", [
    (uri(b"\x89PNG\r\n\x1a\n" + b"\0" * 64), "texture image could not be decoded as PNG, JPEG or WebP: its header is damaged"),
    (uri(b"GIF89a" + b"\0" * 64), "its bytes are none of these formats"),
    ("data:image/png;base64,@@", "texture image is not valid base64"),
    (uri(H.huge_header_png()), "texture image is too large: 1000000×1000000 pixels"),
])
def test_image_messages_are_our_own(data, message):
    e = only({"objects": [{"shape": "box", "texture": {"image": data}}]})
    assert message in e["msg"] and "0x" not in e["msg"] and "PIL" not in e["msg"]


def test_a_long_media_type_is_not_echoed():
    e = only({"objects": [{"shape": "box", "texture": {"image": "data:image/" + "x" * 100_000 + ";base64,AAAA"}}]})
    assert len(e["msg"]) < 300


# ---------------------------------------------------------------- mesh files: budget, one parse

def test_distinct_mesh_files_over_the_budget_are_refused_before_parsing(calls, limits):
    loads = calls(mesh_files, "load_model_file")
    one, two = H.obj_vertex_at(0.5), H.obj_vertex_at(0.25)
    size = payload_bytes(mesh(one, "obj")["data"]) + payload_bytes(mesh(two, "obj")["data"])
    assert len(one) + len(two) <= size <= len(one) + len(two) + 4   # from the base64 length: padding counts
    limits(max_scene_mesh_bytes=size - 1)
    e = only({"objects": [mesh(one, "obj"), mesh(one, "obj"), mesh(two, "obj")]})
    assert e["loc"] == ("objects", 2, "mesh", "data") and "bytes per scene" in e["msg"] and loads == []
    limits(max_scene_mesh_bytes=size)
    Scene.model_validate({"objects": [mesh(one, "obj"), mesh(one, "obj"), mesh(two, "obj")]})


def test_the_same_mesh_file_parses_once(calls):
    loads = calls(mesh_files, "load_model_file")
    scene = Scene.model_validate({"objects": [mesh(TRIANGLE_OBJ, "obj")] * 20 + [
        mesh(TRIANGLE_OBJ, "obj", texture={"procedural": {"kind": "checker"}})]})
    assert len(loads) == 1
    assert all(o.arrays is scene.objects[0].arrays and o.digest == scene.objects[0].digest for o in scene.objects)


def test_a_failing_mesh_file_parses_once_and_fails_at_each_use(calls):
    loads = calls(mesh_files, "load_model_file")
    errs = errors({"objects": [mesh(H.obj_vertex_at(1e308), "obj")] * 5})
    assert len(loads) == 1 and [e["loc"] for e in errs] == [("objects", i, "mesh", "data") for i in range(5)]


_OBJ_NUMBERS = "the vertex's numbers must be finite and of magnitude at most 1e+15"


@pytest.mark.parametrize("raw,message", [
    (H.obj_vertex_at(1e308), f"the OBJ file's line 1: {_OBJ_NUMBERS}"),
    (H.obj_vertex_at(-2e15), f"the OBJ file's line 1: {_OBJ_NUMBERS}"),
    (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1e300 0\nvt 0 1\nf 1/1 2/2 3/3\n",
     "the OBJ file's line 5: the texture coordinate's numbers must be finite and of magnitude at most 1e+15"),
    (struct.pack("<80sI", b"", 1) + struct.pack("<12f", 0, 0, 1, 0, 0, 0, 3e38, 0, 0, 0, 1, 0) + b"\0\0",
     "the STL file's vertices[1] must hold finite numbers of magnitude ≤ 1e+15"),
])
def test_numbers_in_mesh_files_follow_the_rules_of_inline_data(raw, message):
    fmt = "stl" if raw[:4] == b"\0\0\0\0" else "obj"
    e = only({"objects": [mesh(raw, fmt)]})
    assert e["msg"] == message


def test_an_obj_with_material_groups_is_a_part_per_material_with_its_own_vertices():
    # A part keeps only the vertices its faces use (no copy of the whole file per `usemtl`), and the
    # parts together draw every face of the file once.
    raw = H.obj_material_groups(vertices=2000, groups=50)
    plain = b"\n".join(l for l in raw.split(b"\n") if not l.startswith(b"usemtl"))
    grouped = Scene.model_validate({"objects": [mesh(raw, "obj")]})
    without = Scene.model_validate({"objects": [mesh(plain, "obj")]}).drawables
    materials = {l for l in raw.split(b"\n") if l.startswith(b"usemtl")}
    assert len(grouped.drawables) == len(materials) and len(without) == 1
    assert sum(len(o.arrays[0]) for o in grouped.drawables) <= 2000 + 3 * len(materials)
    corners = lambda objs: sorted(map(tuple, np.concatenate([o.arrays[0][o.arrays[1]].reshape(-1, 9) for o in objs])))
    assert corners(grouped.drawables) == corners(without)


@pytest.fixture
def trimesh_never_called(monkeypatch):
    import trimesh

    def refuse(*a, **kw):
        raise AssertionError("trimesh parsed a file the checks should have refused")
    monkeypatch.setattr(trimesh, "load", refuse)


REFUSED_FILES = {
    "obj polygons": (H.obj_polygons(1), "obj", "over the limit of 500000"),
    "ascii ply lines": (H.ply_ascii_lines(1000), "ply", "the data has 1004 lines but its header declares 4 rows"),
    "ascii ply counts": (H.ply_ascii_lines(0).replace(b"vertex 3", b"vertex 100000000"), "ply",
                         "at least 600000002 bytes of ASCII"),
    "binary ply counts": (H.ply_claiming_a_billion_vertices(), "ply", "elements, 12000000000 bytes of vertex alone"),
    "ply texture file": (H.ply_texture_file(), "ply", "the PLY file's TextureFile comment names the file 'texture.png', "
                         "which the mesh's `files` does not hold (it holds none)"),
    "ply header line": (b"ply\nformat ascii 1.0\nelement vertex 3\nnonsense\nend_header\n", "ply",
                        "its header line 'nonsense' is not an element or property declaration"),
    "glb without a view": (H.glb_accessor_without_view(), "glb",
                           "the GLB file's accessor 1 (mesh 0 primitive 0 NORMAL) has 50000000 elements where POSITION has 3"),
    "glb nodes": (H.glb_many_nodes(5000), "glb", "the GLB file's scene has 5000 parts, over the limit of 4096"),
    "glb image bomb": (H.glb_with_image(H.bilevel_png(8192)), "glb", "texture image is too large: 8192×8192 pixels"),
    "glb count": (H.glb({**H.glb_triangle()[0], "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 10**8, "type": "VEC3"}]}, H.glb_triangle()[1]), "glb",
        "the GLB file's mesh 0 primitive 0 has 33333333 triangles, over the limit of 500000"),
    "glb sparse": (H.glb({**H.glb_triangle()[0], "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "sparse": {"count": 1}}]},
        H.glb_triangle()[1]), "glb", "sparse indices have componentType None, not an unsigned integer type"),
    "glb buffer": (H.glb({**H.glb_triangle()[0], "buffers": [{"byteLength": 10**9}]}, H.glb_triangle()[1]), "glb",
                   "the GLB file's buffer 0 holds 36 bytes but declares byteLength 1000000000"),
    "glb view": (H.glb({**H.glb_triangle()[0], "bufferViews": [{"buffer": 0, "byteOffset": 30, "byteLength": 36}]},
                       H.glb_triangle()[1]), "glb", "the GLB file's buffer view 0 reads past the end of buffer 0"),
    "glb json": (b"glTF" + struct.pack("<II", 2, 28) + struct.pack("<I", 8) + b"JSON" + b"{nope!!}", "glb",
                 "the GLB file's JSON does not parse (line 1, column 2)"),
    "ascii stl facets": (b"solid x\n" + b"facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                         b"endloop\nendfacet\n" * 500_001 + b"endsolid x\n", "stl",
                         "the STL file's facets make up to 500001 triangles, over the limit of 500000"),
}


@pytest.mark.parametrize("name", list(REFUSED_FILES))
def test_mesh_files_are_checked_before_trimesh_parses_them(name, limits, trimesh_never_called):
    limits(max_triangles_per_mesh=500_000)
    raw, fmt, message = REFUSED_FILES[name]
    e = only({"objects": [mesh(raw, fmt)]})
    assert e["loc"] == ("objects", 0, "mesh", "data") and message in e["msg"], e["msg"]


def test_glb_nodes_placing_a_mesh_count_its_triangles_each_time(limits, trimesh_never_called):
    # Each placement is a part the scene draws: its triangles count against the scene's limit, before
    # any part is built.
    limits(max_triangles_per_scene=99)
    e = only({"objects": [mesh(H.glb_many_nodes(100), "glb")]})
    assert "the GLB file's scene has 100 triangles, over the limit of 99" in e["msg"]


def _ply_binary(faces: int, corners: int) -> bytes:
    head = (b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            b"property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n" % faces)
    row = struct.pack("<B", corners) + struct.pack(f"<{corners}i", *([0, 1, 2] * corners)[:corners])
    return head + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + row * faces


def test_binary_ply_polygons_count_their_fans(limits, trimesh_never_called):
    limits(max_triangles_per_mesh=1000)
    e = only({"objects": [mesh(_ply_binary(faces=10, corners=103), "ply")]})
    assert "the PLY file's faces make up to 1010 triangles, over the limit of 1000" in e["msg"]


def test_valid_mesh_files_still_load():
    ply = Scene.model_validate({"objects": [mesh(_ply_binary(faces=2, corners=3), "ply")]}).objects[0]
    glb = Scene.model_validate({"objects": [mesh(H.glb(*H.glb_triangle(3)), "glb")]}).objects[0]
    obj = Scene.model_validate({"objects": [mesh(b"usemtl a\n" + TRIANGLE_OBJ, "obj")]}).objects[0]
    ascii_ply = Scene.model_validate({"objects": [mesh(H.ply_ascii_lines(0), "ply")]}).objects[0]
    assert (ply.triangle_count(), glb.triangle_count(), obj.triangle_count(), ascii_ply.triangle_count()) == (2, 3, 1, 1)
    assert obj.arrays[3] is not None


@pytest.mark.parametrize("raw,fmt", [(b"v 0 0 0\nf 1 2 x\n" * 4, "obj"), (H.garbage_ply(), "ply"),
                                     (b"glTF" + b"\0" * 100, "glb")])
def test_mesh_file_messages_are_our_own(raw, fmt):
    msg = only({"objects": [mesh(raw, fmt)]})["msg"]
    assert "0x" not in msg and "BytesIO" not in msg and "Traceback" not in msg and len(msg) < 300


def test_count_tokens_counts_across_its_chunks(monkeypatch):
    rng = random.Random(5)
    text = bytes(rng.choice(b"ab \n\t") for _ in range(10_000))
    for chunk in (7, 64, 1 << 22):
        monkeypatch.setattr(mesh_checks, "_CHUNK", chunk)
        assert mesh_checks.count_tokens(text) == len(text.split())
        assert mesh_checks.count_tokens(text, 1234) == len(text[1234:].split())


# ---------------------------------------------------------------- inline arrays: numbers only

def tri(vertices, faces=((0, 1, 2),)):
    return {"objects": [{"shape": "mesh", "vertices": vertices, "faces": [list(f) for f in faces]}]}


V = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]


@pytest.mark.parametrize("data,loc,message", [
    (tri([[0, 0, 0], [1, True, 0], [0, 1, 0]]), "vertices", "vertices[1] must hold numbers, not a boolean"),
    (tri([[0, 0, 0], [1, 0, 0], ["0", "1", "0"]]), "vertices", "vertices[2] must hold numbers, not a string"),
    (tri([[0, 0, 0], [1, 0, 0], [0, None, 0]]), "vertices", "vertices[2] must hold numbers, not a null"),
    (tri([[0, 0, 0], [1, 0, 0], [0, 1]]), "vertices", "vertices[2] must hold 3 numbers, not 2"),
    (tri([0.5] * 9), "vertices", "vertices must be a list of 3-element lists"),
    (tri([[0, 0, 0], [1, 0, 0], [0, 1, 10**400]]), "vertices", "vertices[2] must hold finite numbers"),
    (tri(V, [(0, 1, True)]), "faces", "faces[0] must hold integers, not a boolean"),
    (tri(V, [(0, 1, 2), (0, 1, 2.0)]), "faces", "faces[1] must hold integers, not a float"),
    (tri(V, [(0, 1, 2**64)]), "faces", "faces[0] holds an index out of range"),
    ({"objects": [{"shape": "mesh", "vertices": V, "faces": [[0, 1, 2]], "uvs": [[0, 0], [1, "1"], [0, 1]]}]},
     "uvs", "uvs[1] must hold numbers, not a string"),
    ({"objects": [{"shape": "mesh", "vertices": V, "faces": [[0, 1, 2]], "normals": [[0, 0, 1]] * 2 + [[0, 0, False]]}]},
     "normals", "normals[2] must hold numbers, not a boolean"),
])
def test_inline_arrays_take_numbers_only(data, loc, message):
    e = only(data)
    assert e["loc"] == ("objects", 0, "mesh", loc) and message in e["msg"], e["msg"]


def test_inline_row_counts_are_checked_before_conversion(limits):
    limits(max_triangles_per_mesh=10)
    assert "faces has 11 triangles, over the limit of 10" in only(tri(V, [(0, 1, 2)] * 11))["msg"]
    assert "vertices has 31 rows, over the limit of 30" in only(tri([[0, 0, 0]] * 31))["msg"]
    assert "vertices has 31 rows" in only({"objects": [{"shape": "mesh", "vertices": np.zeros((31, 3)),
                                                        "faces": [[0, 1, 2]]}]})["msg"]


def test_numpy_arrays_of_other_kinds_are_refused():
    e = only({"objects": [{"shape": "mesh", "vertices": np.zeros((3, 3), bool), "faces": [[0, 1, 2]]}]})
    assert "vertices must hold numbers, not bool values" in e["msg"]
    m = Scene.model_validate({"objects": [{"shape": "mesh", "vertices": np.zeros((3, 3), np.float32),
                                           "faces": np.array([[0, 1, 2]], np.int32)}]}).objects[0]
    assert m.arrays[0].dtype == np.float64 and m.arrays[1].dtype == np.int64


def test_valid_inline_arrays_keep_their_values():
    m = Scene.model_validate(tri([[0, 0.5, 1], [1, 0, -2.25], [0, 1e15, 0]])).objects[0]
    assert m.arrays[0].tolist() == [[0, 0.5, 1], [1, 0, -2.25], [0, 1e15, 0]] and m.arrays[1].tolist() == [[0, 1, 2]]
