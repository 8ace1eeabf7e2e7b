"""OBJ (+MTL), PLY and STL files read into ModelFile: small files written here for each construct, then the
public samples of tests/data/models (their sources in tests/data/models/LICENSES.md). No GL."""
from __future__ import annotations

import io
import pathlib
import struct

import numpy as np
import pytest
from PIL import Image

from renderer.limits import Limits
from renderer.scene.model_file import Companions
from renderer.scene.obj_file import read_obj
from renderer.scene.ply_stl import read_ply, read_stl

DATA = pathlib.Path(__file__).parent / "data" / "models"
LIMITS = Limits()


def png(color=(255, 0, 0)) -> bytes:
    out = io.BytesIO()
    Image.new("RGB", (2, 2), color).save(out, format="PNG")
    return out.getvalue()


def files(**named: bytes) -> Companions:
    return Companions({k.replace("__", "."): (lambda v=v: v) for k, v in named.items()})


def obj(text: str, companions: Companions | None = None, limits: Limits = LIMITS):
    return read_obj(text.encode(), companions or Companions({}), limits)


SQUARE = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"


# ---------------------------------------------------------------- OBJ geometry

def test_a_triangle_gives_one_part_without_material():
    model = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert model.format == "obj" and len(model.parts) == 1
    part = model.parts[0]
    assert part.vertices.dtype == np.float64 and part.faces.dtype == np.int64
    assert part.vertices.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert part.faces.tolist() == [[0, 1, 2]]
    assert part.material is None and part.normals is None and part.uvs is None and part.colors is None


def test_negative_indices_count_back_from_the_line():
    a = obj(SQUARE + "f 1 2 3\nv 5 5 5\nv 6 5 5\nv 5 6 5\nf -3 -2 -1\nf -7 -6 -5\n").parts[0]
    assert a.vertices[a.faces].tolist() == [
        [[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[5, 5, 5], [6, 5, 5], [5, 6, 5]], [[0, 0, 0], [1, 0, 0], [1, 1, 0]]]


def test_polygons_are_fanned_in_order():
    part = obj("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\nf 1 2 3\n").parts[0]
    assert part.faces.tolist() == [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 1, 2]]


def test_quads_and_triangles_keep_file_order():
    part = obj(SQUARE + "f 1 2 3 4\nf 1 2 3\nf 4 3 2 1\n").parts[0]
    assert part.vertices[part.faces].tolist()[2] == [[0, 0, 0], [1, 0, 0], [1, 1, 0]]
    assert len(part.faces) == 5
    assert part.vertices[part.faces[3]].tolist() == [[0, 1, 0], [1, 1, 0], [1, 0, 0]]


def test_corner_formats():
    text = SQUARE + "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nvn 0 0 -1\n"
    vn = obj(text + "f 1//1 2//1 3//2\n").parts[0]
    assert vn.uvs is None and vn.normals.tolist() == [[0, 0, 1], [0, 0, 1], [0, 0, -1]]
    vt = obj(text + "f 1/1 2/2 3/3\n").parts[0]
    assert vt.normals is None and vt.uvs.tolist() == [[0, 0], [1, 0], [1, 1]]
    both = obj(text + "f 1/1/1 2/2/1 3/3/2 4/3/2\n").parts[0]
    assert both.uvs.shape == (4, 2) and both.normals.shape == (4, 3) and len(both.faces) == 2


def test_normals_only_when_every_corner_has_one_uvs_zero_where_missing():
    text = SQUARE + "vt 0.5 0.5\nvn 0 0 1\n"
    part = obj(text + "f 1/1/1 2/1/1 3/1/1\nf 1 3 4\n").parts[0]
    assert part.normals is None
    assert part.uvs.tolist() == [[0.5, 0.5]] * 3 + [[0, 0]] * 3     # 1 and 3 without vt are other vertices


def test_empty_trailing_fields():
    part = obj(SQUARE + "f 1// 2// 3//\nf 1/ 3/ 4/\n").parts[0]
    assert part.faces.tolist() == [[0, 1, 2], [0, 2, 3]] and part.normals is None and part.uvs is None


def test_corners_are_shared_per_triple():
    text = SQUARE + "vt 0 0\nvt 1 1\n"
    part = obj(text + "f 1/1 2/1 3/1\nf 1/1 3/1 4/1\nf 1/2 2/2 3/2\n").parts[0]
    assert len(part.vertices) == 7          # 4 with vt 1, 3 with vt 2
    assert part.faces.tolist()[:2] == [[0, 1, 2], [0, 2, 3]]


def test_texture_coordinates_of_one_and_three_numbers():
    part = obj(SQUARE + "vt 0.25\nvt 0.5 0.75 0.9\nf 1/1 2/2 3/1\n").parts[0]
    assert part.uvs.tolist() == [[0.25, 0], [0.5, 0.75], [0.25, 0]]


def test_w_is_ignored_and_continuations_join_lines():
    part = obj("v 0 0 0 1\nv 1 0 0 0.5\nv 0 1 \\\n 0\nf 1 \\\n 2 3\n").parts[0]
    assert part.vertices.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]] and len(part.faces) == 1


def test_comments_blank_lines_groups_and_smoothing_are_ignored():
    text = ("\ufeff# header\n\n  # indented comment\no thing\ng a b\ns 1\n" + SQUARE.replace("v 1 1 0", "  v 1 1 0")
            + "f 1 2 3 # a comment\ns off\nl 1 2\np 3\nf 1 3 4\n")
    part = obj(text).parts[0]
    assert part.faces.tolist() == [[0, 1, 2], [0, 2, 3]] and part.vertices[2].tolist() == [1, 1, 0]


def test_crlf_line_ends():
    part = obj(SQUARE.replace("\n", "\r\n") + "f 1 2 3 4\r\n").parts[0]
    assert len(part.faces) == 2


def test_vertex_colours_white_where_missing():
    part = obj("v 0 0 0 1 0 0\nv 1 0 0 0 0.5 2\nv 0 1 0\nf 1 2 3\n").parts[0]
    assert part.colors.tolist() == [[1, 0, 0], [0, 0.5, 1], [1, 1, 1]]   # clipped to [0, 1]
    assert obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").parts[0].colors is None


def test_only_faces_are_drawn():
    with pytest.raises(ValueError, match="holds no faces"):
        obj("v 0 0 0\nv 1 0 0\nl 1 2\np 1\n")


# ---------------------------------------------------------------- OBJ errors

def test_index_past_the_vertices_names_line_and_corner():
    text = "".join(f"v {i} 0 0\n" for i in range(8)) + "\n# a face\nf 1 2 3\nf 1 2 3 4 9\n"
    with pytest.raises(ValueError) as err:
        obj(text)
    assert str(err.value) == "the OBJ file's line 12: face corner 5 names vertex 9, but only 8 come before it"


@pytest.mark.parametrize("face, message", [
    ("f 1 0 2", "line 4: face corner 2 names vertex 0, OBJ counts from 1"),
    ("f 1 2 -4", "line 4: face corner 3 names vertex -4, but only 3 come before it"),
    ("f 1/5 2/1 3/1", "line 4: face corner 1 names texture coordinate 5, but no texture coordinates come"),
    ("f 1//1 2//1 3//1", "names normal 1, but no normals come before it"),
    ("f 1 2", "line 4: a face needs at least 3 corners (this one has 2)"),
    ("f 1/1 2 3", "line 4: a face's corners must all be written alike"),
    ("f 1 2 x", "line 4: 'x' is not an index"),
    ("f 1 2 3.0", "line 4: '3.0' is not an index"),
])
def test_bad_faces(face, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        obj("v 0 0 0\nv 1 0 0\nv 0 1 0\n" + face + "\n")


def test_forward_references_are_refused():
    with pytest.raises(ValueError, match="line 1: face corner 1 names vertex 1, but no vertices come before it"):
        obj("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n")


def test_the_earliest_bad_line_is_named():
    with pytest.raises(ValueError, match="line 4: face corner 2"):
        obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 7 3 4\nf 1 2 9\n")


@pytest.mark.parametrize("vertex, message", [
    ("v 1 x 0", "line 2: 'x' is not a number"),
    ("v 1 nan 0", "line 2: the vertex's numbers must be finite"),
    ("v 1 1e16 0", "line 2: the vertex's numbers must be finite and of magnitude at most 1e\\+15"),
    ("v 1 2", "line 2: a vertex is `v x y z`, `v x y z w` or `v x y z r g b` \\(this one has 2 numbers\\)"),
    ("vn 1 2", "line 2: a normal is `x y z` \\(this one has 2 numbers\\)"),
    ("vt inf 0", "line 2: the texture coordinate's numbers must be finite"),
])
def test_bad_numbers_name_their_line(vertex, message):
    with pytest.raises(ValueError, match=message):
        obj("v 0 0 0\n" + vertex + "\nv 0 1 0\nv 1 1 1\nf 1 3 4\n")


def test_line_numbers_count_continued_lines():
    with pytest.raises(ValueError, match="line 6: face corner 3 names vertex 4"):
        obj("v 0 0 0\nv 1 \\\n 0 0\nv 0 1 0\n\nf 1 2 4\n")


def test_triangle_and_vertex_limits():
    with pytest.raises(ValueError, match="over the limit of 2"):
        obj(SQUARE + "f 1 2 3 4\nf 1 2 3\n", limits=Limits(max_triangles_per_mesh=2))
    with pytest.raises(ValueError, match="the OBJ file has 4 vertices, over the limit of 3"):
        obj(SQUARE + "f 1 2 3\n", limits=Limits(max_triangles_per_mesh=1))


def test_parts_limit():
    text = SQUARE + "".join(f"usemtl m{i}\nf 1 2 3\n" for i in range(5))
    with pytest.raises(ValueError, match="use 5 materials, over the limit of 4 parts"):
        obj(text, limits=Limits(max_mesh_file_parts=4))


def test_a_large_file_reads_whole():
    # Its speed is measured where speed is (python -m bench.memory_rates and the request-path bench),
    # not asserted here: this checks that a 20 MB file of n² quads with v/vt/vn corners reads right.
    n = 330
    u = np.linspace(0, 1, n + 1)
    x, y = (a.ravel() for a in np.meshgrid(u, u))
    v = np.stack([x, y, np.sin(x)], axis=1)
    i = np.arange(n * (n + 1)).reshape(n, n + 1)[:, :n].ravel() + 1
    q = np.repeat(np.stack([i, i + 1, i + n + 2, i + n + 1], axis=1), 3, axis=1)
    lines = [b"v %.9f %.9f %.9f" % tuple(r) for r in v.tolist()]
    lines += [b"vt %.9f %.9f" % (r[0], r[1]) for r in v.tolist()]
    lines += [b"vn 0.000000 0.000000 1.000000"] * len(v)
    lines += [b"f %d/%d/%d %d/%d/%d %d/%d/%d %d/%d/%d" % tuple(r) for r in q.tolist()]
    raw = b"\n".join(lines) + b"\n"
    assert len(raw) > 18e6
    part = read_obj(raw, Companions({}), LIMITS).parts[0]
    assert part.faces.shape == (2 * n * n, 3) and part.vertices.shape == ((n + 1) ** 2, 3)
    assert np.allclose(part.vertices[part.faces[0]], v[[0, 1, n + 2]])


# ---------------------------------------------------------------- OBJ materials

MTL = """# two materials
newmtl red
Kd 1 0 0
Ka 0.1 0.1 0.1
Ks 0.5
Ns 10
newmtl blue
Kd 0 0 1
"""


def test_one_part_per_material_in_order_of_first_use():
    text = "mtllib m.mtl\n" + SQUARE + "f 1 2 3\nusemtl blue\nf 1 3 4\nusemtl red\nf 2 3 4\nusemtl blue\nf 1 2 4\n"
    parts = obj(text, files(m__mtl=MTL.encode())).parts
    assert [p.name for p in parts] == ["", "blue", "red"]
    assert parts[0].material is None
    blue, red = parts[1].material, parts[2].material
    assert blue.diffuse == (0, 0, 1) and blue.ambient == (0, 0, 0.2) and blue.specular == (0, 0, 0)
    assert blue.shininess == 32 and blue.emission == (0, 0, 0) and blue.left_out == ()
    assert red.ambient == (0.1, 0.1, 0.1) and red.specular == (0.5, 0.5, 0.5) and red.shininess == 10
    assert parts[1].vertices[parts[1].faces].tolist() == [[[0, 0, 0], [1, 1, 0], [0, 1, 0]],
                                                          [[0, 0, 0], [1, 0, 0], [0, 1, 0]]]
    assert len(parts[1].vertices) == 4 and len(parts[2].vertices) == 3    # compact per part


def test_default_material_terms():
    material = obj("mtllib m.mtl\nusemtl plain\n" + SQUARE + "f 1 2 3\n",
                   files(m__mtl=b"newmtl plain\n")).parts[0].material
    assert material.diffuse == (0.8, 0.8, 0.8) and material.ambient == pytest.approx((0.16, 0.16, 0.16))
    assert material.specular == (0, 0, 0) and material.shininess == 32 and material.texture is None


def test_undefined_materials_are_drawn_with_defaults():
    part = obj("mtllib m.mtl\nusemtl other\n" + SQUARE + "f 1 2 3\n", files(m__mtl=MTL.encode())).parts[0]
    assert part.material.name == "other" and part.material.left_out == ("material not defined in the MTL",)
    alone = obj("usemtl lonely\n" + SQUARE + "f 1 2 3\n").parts[0].material
    assert alone.name == "lonely" and alone.left_out == ("material not defined in the MTL",)


def test_missing_mtl_and_image_are_errors():
    with pytest.raises(ValueError, match="the OBJ file's mtllib \\(line 1\\) names the file 'gone.mtl', which the "
                                         "mesh's `files` does not hold \\(it holds 'other.png'\\)"):
        obj("mtllib gone.mtl\n" + SQUARE + "f 1 2 3\n", files(other__png=png()))
    mtl = b"newmtl t\nmap_Kd tex.png\n"
    with pytest.raises(ValueError, match="material 't' \\(map_Kd\\) names the file 'tex.png'"):
        obj("mtllib m.mtl\nusemtl t\n" + SQUARE + "f 1 2 3\n", files(m__mtl=mtl))
    # The image of a material no face uses may be absent; when present it counts as named.
    assert obj("mtllib m.mtl\n" + SQUARE + "f 1 2 3\n", files(m__mtl=mtl)).parts[0].material is None
    obj("mtllib m.mtl\n" + SQUARE + "f 1 2 3\n", c := files(m__mtl=mtl, tex__png=png()))
    assert c.used == {"m.mtl", "tex.png"}


def test_images_must_be_png_jpeg_or_webp():
    with pytest.raises(ValueError, match="names the file 'tex.tga', which is not a PNG, JPEG or WebP image"):
        obj("mtllib m.mtl\nusemtl t\n" + SQUARE + "f 1 2 3\n",
            files(m__mtl=b"newmtl t\nmap_Kd tex.tga\n", tex__tga=b"\0\0\2\0" + bytes(40)))


def test_mtllib_names_with_spaces_and_several_names():
    one = obj("mtllib my materials.mtl\nusemtl red\n" + SQUARE + "f 1 2 3\n",
              Companions({"my materials.mtl": lambda: MTL.encode()}))
    assert one.parts[0].material.diffuse == (1, 0, 0)
    two = obj("mtllib a.mtl b.mtl\nusemtl x\nf 1 2 3\nusemtl red\nf 1 3 4\n".replace("f 1 2 3", SQUARE + "f 1 2 3"),
              files(a__mtl=b"newmtl x\nKd 0 1 0\n", b__mtl=MTL.encode()))
    assert [p.material.diffuse for p in two.parts] == [(0, 1, 0), (1, 0, 0)]
    with pytest.raises(ValueError, match="names the file 'b.mtl'"):
        obj("mtllib a.mtl b.mtl\n" + SQUARE + "f 1 2 3\n", files(a__mtl=b""))


def test_mtl_maps_options_and_what_is_left_out():
    mtl = b"""newmtl t
Kd 0.5
Ns -3
illum 1
Ks 1 1 1
d 0.5
map_Kd -o 0.5 0.25 -s 2 4 -clamp on my tex.png
map_Bump -bm 0.3 bump.png
map_Ks spec.png
disp height.png
"""
    text = "mtllib m.mtl\nusemtl t\n" + SQUARE + "vt 0 0\nvt 1 1\nf 1/1 2/2 3/1\n"
    part = obj(text, Companions({"m.mtl": lambda: mtl, "my tex.png": lambda: png(),
                                 "bump.png": lambda: png((9, 9, 9))})).parts[0]
    m = part.material
    assert m.diffuse == (0.5, 0.5, 0.5) and m.shininess == 0 and m.specular == (0, 0, 0)
    assert m.texture.image.name == "my tex.png" and m.texture.wrap == "clamp" and m.texture.filter == "mipmap"
    assert m.texture.image.raw == png()
    tex, strength = m.bump
    assert tex.image.name == "bump.png" and tex.wrap == "repeat" and strength == pytest.approx(0.3)
    assert m.left_out == ("map_Ks", "disp")
    assert (m.alpha_mode, m.opacity, m.texture_alpha) == ("BLEND", 0.5, False)     # d 0.5: blended, map_Kd's alpha not
    assert part.uvs.tolist() == [[0.5, 0.25], [2.5, 4.25], [0.5, 0.25]]     # s = o_u + s_u·u, t = o_v + s_v·v


def test_bump_defaults_tr_and_shared_images():
    mtl = b"newmtl a\nbump -imfchan r b.png\nTr 0.25\nnewmtl b\nmap_Kd b.png\nTr 1\n"
    text = "mtllib m.mtl\n" + SQUARE + "usemtl a\nf 1 2 3\nusemtl b\nf 1 3 4\n"
    a, b = (p.material for p in obj(text, files(m__mtl=mtl, b__png=png())).parts)
    assert a.bump[1] == 1.0 and a.left_out == () and (a.alpha_mode, a.opacity) == ("BLEND", 0.75)   # Tr = 1 − d
    assert b.left_out == () and b.alpha_mode == "OPAQUE"     # `Tr 1`: MeshLab's opaque
    assert a.bump[0].image is b.texture.image   # one image read once


def test_images_are_found_beside_the_mtl():
    text = "mtllib mats/m.mtl\nusemtl t\n" + SQUARE + "f 1 2 3\n"
    c = Companions({"mats/m.mtl": lambda: b"newmtl t\nmap_Kd tex/a.png\n", "mats/tex/a.png": lambda: png()})
    assert obj(text, c).parts[0].material.texture.image.name == "tex/a.png"


def test_bad_mtl_statements_name_their_line():
    with pytest.raises(ValueError, match="line 3 of the MTL file 'm.mtl': Kd needs 1 or 3 numbers"):
        obj("mtllib m.mtl\n" + SQUARE + "f 1 2 3\n", files(m__mtl=b"newmtl a\n\nKd 1 2\n"))
    with pytest.raises(ValueError, match="line 2 of the MTL file 'm.mtl': 'x' is not a number"):
        obj("mtllib m.mtl\n" + SQUARE + "f 1 2 3\n", files(m__mtl=b"newmtl a\nNs x\n"))
    with pytest.raises(ValueError, match="line 2 of the MTL file 'm.mtl': the statement names no file"):
        obj("mtllib m.mtl\n" + SQUARE + "f 1 2 3\n", files(m__mtl=b"newmtl a\nmap_Kd -clamp on\n"))


# ---------------------------------------------------------------- PLY

PLY_ASCII = b"""ply
format ascii 1.0
comment made here
element vertex 4
property float x
property float y
property float z
property float nx
property float ny
property float nz
property float s
property float t
property uchar red
property uchar green
property uchar blue
property uchar alpha
element face 1
property list uchar int vertex_indices
end_header
0 0 0 0 0 1 0 0 255 0 0 255
1 0 0 0 0 1 1 0 0 255 0 255
1 1 0 0 0 1 1 1 0 0 255 128
0 1 0 0 0 1 0 1 51 51 51 0
4 0 1 2 3
"""


def test_ply_ascii_normals_colours_uvs_and_quads():
    model = read_ply(PLY_ASCII, Companions({}), LIMITS)
    assert model.format == "ply" and len(model.parts) == 1
    part = model.parts[0]
    assert part.faces.tolist() == [[0, 1, 2], [0, 2, 3]] and part.material is None
    assert part.normals.tolist() == [[0, 0, 1]] * 4 and part.uvs.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]
    assert np.allclose(part.colors, [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.2, 0.2, 0.2]])


def ply_binary(vertices: np.ndarray, faces: list[list[int]], extra_header=b"", float_colors=None) -> bytes:
    props = b"property float x\nproperty float y\nproperty float z\n"
    if float_colors is not None:
        props += b"property float red\nproperty float green\nproperty float blue\n"
    head = (b"ply\nformat binary_little_endian 1.0\n" + extra_header + b"element vertex %d\n" % len(vertices)
            + props + b"element face %d\nproperty list uchar int vertex_indices\nend_header\n" % len(faces))
    rows = vertices if float_colors is None else np.concatenate([vertices, float_colors], axis=1)
    body = rows.astype("<f4").tobytes()
    body += b"".join(struct.pack("<B%di" % len(f), len(f), *f) for f in faces)
    return head + body


def test_ply_binary_float_colours_and_no_computed_normals():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    part = read_ply(ply_binary(v, [[0, 1, 2]], float_colors=np.array([[1, 0.5, 0]] * 3)),
                    Companions({}), LIMITS).parts[0]
    assert part.vertices.tolist() == v.tolist() and part.faces.tolist() == [[0, 1, 2]]
    assert part.colors.tolist() == [[1, 0.5, 0]] * 3
    assert part.normals is None and part.uvs is None     # the header has no nx: trimesh's are not the file's


def test_ply_texture_file_comment():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    raw = ply_binary(v, [[0, 1, 2]], extra_header=b"comment TextureFile my tex.png\n")
    part = read_ply(raw, Companions({"my tex.png": lambda: png()}), LIMITS).parts[0]
    assert part.material.name == "ply" and part.material.texture.image.name == "my tex.png"
    assert part.material.diffuse == (0.8, 0.8, 0.8)
    with pytest.raises(ValueError, match="the PLY file's TextureFile comment names the file 'my tex.png'"):
        read_ply(raw, Companions({}), LIMITS)


def test_ply_face_texcoords_split_vertices():
    raw = (b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
           b"element face 2\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\nend_header\n"
           b"0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 6 0 0 1 0 1 1\n3 0 2 3 6 0.5 0.5 1 1 0 1\n")
    part = read_ply(raw, Companions({}), LIMITS).parts[0]
    assert len(part.vertices) == 5      # vertex 0 with two coordinates; vertex 2 with (1, 1) both times
    assert part.uvs[part.faces].tolist() == [[[0, 0], [1, 0], [1, 1]], [[0.5, 0.5], [1, 1], [0, 1]]]
    assert part.vertices[part.faces].tolist() == [[[0, 0, 0], [1, 0, 0], [1, 1, 0]], [[0, 0, 0], [1, 1, 0], [0, 1, 0]]]


def test_ply_errors_in_our_words():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    with pytest.raises(ValueError, match="the PLY file's face 0 names vertex 7, but the file has 3 vertices"):
        read_ply(ply_binary(v, [[0, 1, 7]]), Companions({}), LIMITS)
    with pytest.raises(ValueError, match="holds no faces"):
        read_ply(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                 b"property float z\nend_header\n0 0 0\n", Companions({}), LIMITS)
    with pytest.raises(ValueError, match="mesh data could not be read as PLY"):
        read_ply(b"not a ply", Companions({}), LIMITS)
    with pytest.raises(ValueError, match="vertices\\[1\\] must hold finite numbers"):
        read_ply(ply_binary(np.array([[0, 0, 0], [np.inf, 0, 0], [0, 1, 0]]), [[0, 1, 2]]), Companions({}), LIMITS)


# ---------------------------------------------------------------- STL

def test_stl_ascii_and_binary():
    ascii_stl = b"""solid two
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 1 0
 endloop
endfacet
facet normal 0 0 1
 outer loop
  vertex 1 0 0
  vertex 1 1 0
  vertex 0 1 0
 endloop
endfacet
endsolid two
"""
    tri = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    binary = b"\0" * 80 + struct.pack("<I", 2) + b"".join(
        struct.pack("<12fH", 0, 0, 1, *np.ravel(tri[3 * i:3 * i + 3]), 0) for i in range(2))
    for raw in (ascii_stl, binary):
        model = read_stl(raw, LIMITS)
        part = model.parts[0]
        assert model.format == "stl" and len(model.parts) == 1
        assert part.vertices.tolist() == tri and part.faces.tolist() == [[0, 1, 2], [3, 4, 5]]
        assert part.normals is None and part.faceted and part.material is None
    with pytest.raises(ValueError, match="STL header claims 2 triangles"):
        read_stl(binary[:-1], LIMITS)


# ---------------------------------------------------------------- the public samples

def folder(name: str) -> Companions:
    return Companions({p.name: (lambda p=p: p.read_bytes()) for p in (DATA / name).iterdir()})


def test_sample_tinyobjloader_cube():
    model = read_obj((DATA / "obj/cube.obj").read_bytes(), c := folder("obj"), LIMITS)
    assert [(p.name, len(p.vertices), len(p.faces)) for p in model.parts] == [
        ("white", 8, 8), ("red", 4, 2), ("green", 4, 2)]
    assert [p.material.diffuse for p in model.parts] == [(1, 1, 1), (1, 0, 0), (0, 1, 0)]
    assert all(p.material.ambient == (0, 0, 0) and p.normals is None for p in model.parts)
    assert c.used == {"cube.mtl"}


def test_sample_tinyobjloader_vertex_colours():
    model = read_obj((DATA / "obj/cube-vertexcol.obj").read_bytes(), folder("obj"), LIMITS)
    white = model.parts[0]
    assert white.colors is not None and len(white.colors) == 8
    by_position = {tuple(v): tuple(c) for v, c in zip(white.vertices.tolist(), white.colors.tolist())}
    assert by_position[(0, 0, 2)] == (0, 0, 1) and by_position[(2, 2, 0)] == (1, 1, 1)


def test_sample_trimesh_negative_indices():
    part, = read_obj((DATA / "obj/negative_indices.obj").read_bytes(), folder("obj"), LIMITS).parts
    assert part.material is None and len(part.faces) == 12 and len(part.vertices) == 24
    assert part.normals.shape == (24, 3) and part.uvs.shape == (24, 2)
    assert np.abs(part.vertices).max() == 1 and np.allclose(np.abs(part.normals).sum(axis=1), 1)


def test_sample_trimesh_fuze_obj_with_texture():
    part, = read_obj((DATA / "obj/fuze.obj").read_bytes(), c := folder("obj"), LIMITS).parts
    assert (len(part.vertices), len(part.faces)) == (664, 1000)
    assert part.uvs.shape == (664, 2) and part.normals.shape == (664, 3)
    m = part.material
    assert m.name == "a-super-duper-material" and m.diffuse == (1, 1, 1) and m.specular == (1, 1, 1)
    assert m.shininess == 0 and m.texture.image.name == "fuze uv.jpg" and m.texture.image.raw[:3] == b"\xff\xd8\xff"
    assert c.used == {"fuze.obj.mtl", "fuze uv.jpg"}


@pytest.mark.parametrize("name", ["fuze.ply", "fuze_ascii.ply"])
def test_sample_trimesh_fuze_ply(name):
    part, = read_ply((DATA / "ply" / name).read_bytes(), folder("ply"), LIMITS).parts
    assert (len(part.vertices), len(part.faces)) == (664, 1000)    # as many corners as the OBJ's
    assert part.uvs.shape == (664, 2) and part.colors.shape == (664, 3) and part.normals is None
    assert part.material.texture.image.name == "fuze uv.jpg"
    obj_part, = read_obj((DATA / "obj/fuze.obj").read_bytes(), folder("obj"), LIMITS).parts
    assert np.allclose(np.sort(part.uvs, axis=0), np.sort(obj_part.uvs, axis=0), atol=1e-6)


def test_sample_trimesh_ply_colours_and_blender_uvs():
    ref, = read_ply((DATA / "ply/reference.ply").read_bytes(), Companions({}), LIMITS).parts
    assert (len(ref.vertices), len(ref.faces)) == (845, 1610) and ref.colors.shape == (845, 3)
    assert ref.material is None and ref.normals is None and ref.uvs is None
    cube, = read_ply((DATA / "ply/cube_blender_uv.ply").read_bytes(), Companions({}), LIMITS).parts
    assert (len(cube.vertices), len(cube.faces)) == (24, 12)     # 6 quads
    assert cube.normals.shape == (24, 3) and cube.uvs.shape == (24, 2) and cube.colors is None
    multi, = read_ply((DATA / "ply/multi.ply").read_bytes(), Companions({}), LIMITS).parts
    assert multi.colors.tolist() == [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]]
    assert multi.uvs.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]] and multi.faces.tolist() == [[0, 1, 2], [0, 2, 3]]


@pytest.mark.parametrize("name, parts", [
    ("unit_cube.STL", [("", 12)]),                  # binary, though its header starts with "solid"
    ("7_8ths_cube.stl", [("", 24)]),
    ("two_objects_mixed_case_names.stl", [("CubeExportedFromCAD", 12), ("TranslatedCubeExportedFromCAD", 12)]),
    ("multibody.stl", [("bodyB", 12), ("bodyA", 20)]),
])
def test_sample_trimesh_stl(name, parts):
    model = read_stl((DATA / "stl" / name).read_bytes(), LIMITS)
    assert [(p.name, len(p.faces)) for p in model.parts] == parts
    for p in model.parts:
        assert p.vertices.shape == (3 * len(p.faces), 3) and p.faceted and p.normals is None
