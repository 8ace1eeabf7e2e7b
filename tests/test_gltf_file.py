"""renderer/scene/gltf_file.py: glTF 2.0 and GLB read with json and numpy, on files built here and on
public sample files (tests/data/models/gltf/, LICENSES.md names their sources). No GL, no server."""
from __future__ import annotations

import io
import json
import math
import pathlib
import struct

import numpy as np
import pytest
from PIL import Image

from renderer.limits import Limits
from renderer.scene.gltf_file import read_gltf
from renderer.scene.model_file import Companions

DATA = pathlib.Path(__file__).parent / "data" / "models" / "gltf"
FLOAT, UBYTE, BYTE, SHORT, USHORT, UINT = 5126, 5121, 5120, 5122, 5123, 5125
_DTYPES = {FLOAT: "<f4", UBYTE: "u1", BYTE: "i1", SHORT: "<i2", USHORT: "<u2", UINT: "<u4"}
_TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}
TRIANGLE = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
LIMITS = Limits()


def glb_bytes(doc: dict, binary: bytes = b"") -> bytes:
    """A GLB container: header, JSON chunk (space-padded), then a BIN chunk (zero-padded) when given."""
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text
    if binary:
        binary += b"\0" * (-len(binary) % 4)
        body += struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


class Gltf:
    """A glTF document built up in code, its one buffer the GLB's BIN chunk."""

    def __init__(self):
        self.bin = bytearray()
        self.doc = {"asset": {"version": "2.0"}, "buffers": [{}], "bufferViews": [], "accessors": [],
                    "meshes": [], "nodes": []}

    def view(self, data: bytes, **extra) -> int:
        self.bin += b"\0" * (-len(self.bin) % 4)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data), **extra})
        self.bin += data
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, values, ctype: int = FLOAT, **extra) -> int:
        a = np.asarray(values)
        a = a.reshape(len(a), -1)
        self.doc["accessors"].append({"bufferView": self.view(a.astype(_DTYPES[ctype]).tobytes()),
                                      "componentType": ctype, "count": len(a), "type": _TYPES[a.shape[1]], **extra})
        return len(self.doc["accessors"]) - 1

    def mesh(self, positions=TRIANGLE, indices=None, mode=None, material=None, **attributes) -> int:
        prim = {"attributes": {"POSITION": self.accessor(positions) if not isinstance(positions, int) else positions,
                               **attributes}}
        if indices is not None:
            prim["indices"] = self.accessor(indices, USHORT)
        if mode is not None:
            prim["mode"] = mode
        if material is not None:
            prim["material"] = material
        self.doc["meshes"].append({"primitives": [prim]})
        return len(self.doc["meshes"]) - 1

    def node(self, **fields) -> int:
        self.doc["nodes"].append(fields)
        return len(self.doc["nodes"]) - 1

    def glb(self, roots=None) -> bytes:
        self.doc["buffers"][0]["byteLength"] = max(len(self.bin), 1)
        self.doc["scenes"] = [{"nodes": list(range(len(self.doc["nodes"]))) if roots is None else roots}]
        return glb_bytes(self.doc, bytes(self.bin))


def read(raw: bytes, binary: bool = True, files: dict | None = None, limits: Limits = LIMITS):
    return read_gltf(raw, Companions({k: (lambda v=v: v) for k, v in (files or {}).items()}), limits, binary)


def one_part(g: Gltf):
    if not g.doc["nodes"]:
        g.node(mesh=0)
    (part,) = read(g.glb()).parts
    return part


def refused(raw: bytes, binary: bool = True, files: dict | None = None, limits: Limits = LIMITS) -> str:
    with pytest.raises(ValueError) as e:
        read(raw, binary, files, limits)
    return str(e.value)


# --- Accessors ------------------------------------------------------------------------------------


def test_sparse_accessor_replaces_values_over_its_base_view_and_over_zeros():
    g = Gltf()
    base = g.accessor([[0, 0, 0], [9, 9, 9], [0, 1, 0], [9, 9, 9]])
    where, values = np.array([1, 3], "<u2").tobytes(), np.array([[1, 0, 0], [1, 1, 0]], "<f4").tobytes()
    g.doc["accessors"][base]["sparse"] = {"count": 2, "indices": {"bufferView": g.view(where), "componentType": USHORT},
                                          "values": {"bufferView": g.view(values)}}
    colors = {"componentType": FLOAT, "count": 4, "type": "VEC3", "sparse": {   # no bufferView: zeros, then sparse
        "count": 1, "indices": {"bufferView": g.view(bytes([2])), "componentType": UBYTE},
        "values": {"bufferView": g.view(np.array([0.5, 0.25, 1.0], "<f4").tobytes())}}}
    g.doc["accessors"].append(colors)
    g.mesh(base, indices=[0, 1, 2, 1, 3, 2], COLOR_0=len(g.doc["accessors"]) - 1)
    part = one_part(g)
    assert part.vertices.dtype == np.float64
    assert part.vertices.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
    assert part.colors.tolist() == [[0, 0, 0], [0, 0, 0], [0.5, 0.25, 1.0], [0, 0, 0]]


def test_sparse_index_past_the_accessor_is_refused():
    g = Gltf()
    base = g.accessor(TRIANGLE)
    g.doc["accessors"][base]["sparse"] = {"count": 1,
                                          "indices": {"bufferView": g.view(bytes([7])), "componentType": UBYTE},
                                          "values": {"bufferView": g.view(np.zeros(3, "<f4").tobytes())}}
    g.mesh(base)
    g.node(mesh=0)
    assert refused(g.glb()) == ("the GLB file's accessor 0 (mesh 0 primitive 0 POSITION)'s sparse index 7 is past "
                                "its 3 elements")


def test_quantized_attributes_normalized_and_not():
    # KHR_mesh_quantization: normalized short positions, normalized byte normals, plain ubyte texcoords, in
    # strided views (a 6-byte VEC3 of shorts padded to 8).
    g = Gltf()
    shorts = np.array([[0, 0, 0, 0], [32767, 0, 0, 0], [0, -32767, 16384, 0]], "<i2").tobytes()
    g.doc["accessors"].append({"bufferView": g.view(shorts, byteStride=8), "componentType": SHORT, "count": 3,
                               "type": "VEC3", "normalized": True})
    g.doc["accessors"].append({"bufferView": g.view(np.array([[0, 0, 127, 0], [0, -128, 0, 0], [127, 0, 0, 0]], "i1")
                                                    .tobytes(), byteStride=4),
                               "componentType": BYTE, "count": 3, "type": "VEC3", "normalized": True})
    uv = g.accessor([[0, 0], [2, 1], [255, 3]], UBYTE)
    g.mesh(0, NORMAL=1, TEXCOORD_0=uv)
    g.doc["extensionsUsed"] = g.doc["extensionsRequired"] = ["KHR_mesh_quantization"]
    part = one_part(g)
    assert np.allclose(part.vertices, [[0, 0, 0], [1, 0, 0], [0, -1, 16384 / 32767]])
    assert part.normals.tolist() == [[0, 0, 1], [0, -1, 0], [1, 0, 0]]   # −128/127 clamps to −1
    assert part.uvs.tolist() == [[0, 1], [2, 0], [255, -2]]               # (u, 1 − v), not normalized


def test_accessor_without_a_buffer_view_is_zeros():
    g = Gltf()
    g.mesh(TRIANGLE, NORMAL=len(g.doc["accessors"]) + 1)
    g.doc["accessors"].append({"componentType": FLOAT, "count": 3, "type": "VEC3"})
    assert one_part(g).normals.tolist() == [[0, 0, 0]] * 3


def test_strip_and_fan_become_triangles_with_the_specified_winding():
    square = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 2, 0]]
    g = Gltf()
    g.mesh(square, mode=5)
    g.mesh(square, mode=6)
    g.mesh(square, indices=[0, 1, 2, 2, 3], mode=5)   # a repeated index: its zero-area triangles are dropped
    g.mesh(square, mode=0)                            # points: skipped
    for m in range(4):
        g.node(mesh=m)
    strip, fan, restart = read(g.glb()).parts
    assert strip.faces.tolist() == [[0, 1, 2], [1, 3, 2], [2, 3, 4]]
    assert fan.faces.tolist() == [[1, 2, 0], [2, 3, 0], [3, 4, 0]]
    assert restart.faces.tolist() == [[0, 1, 2]]
    assert strip.faces.dtype == np.int64 and strip.faceted and strip.normals is None


# --- The scene graph ------------------------------------------------------------------------------


def test_matrix_and_trs_compose_into_world_matrices():
    g = Gltf()
    g.mesh()
    s = math.sqrt(0.5)   # 90° about +Z: (x, y) → (−y, x)
    child_matrix = [2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 1, 0, 0, 1]   # column-major: scale 2, then translate x by 1
    g.node(translation=[10, 20, 30], rotation=[0, 0, s, s], scale=[1, 1, 1], children=[1])
    g.node(matrix=child_matrix, mesh=0)
    (part,) = read(g.glb(roots=[0])).parts
    world = part.matrix @ np.c_[part.vertices, np.ones(3)].T
    # child: (x, y, z) → (2x + 1, 2y, 2z); parent rotates then translates.
    assert np.allclose(world[:3].T, [[10, 21, 30], [10, 23, 30], [8, 21, 30]])
    assert part.matrix.shape == (4, 4)


def test_a_mesh_on_two_nodes_gives_parts_that_share_arrays_and_key():
    g = Gltf()
    g.mesh(TRIANGLE, indices=[0, 1, 2], NORMAL=0)
    g.node(mesh=0, translation=[5, 0, 0])
    g.node(mesh=0, translation=[0, 5, 0], name="second")
    g.node(mesh=0, scale=[0, 1, 1])   # singular: dropped
    a, b = read(g.glb()).parts
    assert a.vertices is b.vertices and a.faces is b.faces and a.normals is b.normals
    assert a.mesh == b.mesh == "mesh0/prim0"
    assert a.material is b.material
    assert a.matrix[:3, 3].tolist() == [5, 0, 0] and b.matrix[:3, 3].tolist() == [0, 5, 0]
    assert b.name == "second"


def test_primitives_sharing_only_a_position_accessor_get_their_own_arrays():
    g = Gltf()
    g.mesh(TRIANGLE)
    g.mesh(0, indices=[0, 2, 1])
    g.node(mesh=0)
    g.node(mesh=1)
    a, b = read(g.glb()).parts
    assert a.vertices is not b.vertices and a.mesh != b.mesh
    assert a.vertices.tolist() == b.vertices.tolist()


def test_node_cycle_is_refused():
    g = Gltf()
    g.mesh()
    g.node(mesh=0, children=[1])
    g.node(children=[0])
    assert refused(g.glb(roots=[0])) == "the GLB file's node graph has a cycle through node 0"
    g.doc["nodes"] = [{"mesh": 0, "children": [0]}]
    assert refused(g.glb(roots=[0])) == "the GLB file's node graph has a cycle through node 0"


def test_no_scenes_reads_every_root_node():
    g = Gltf()
    g.mesh()
    g.node(mesh=0, children=[1])
    g.node(mesh=0)
    g.node(mesh=0)
    raw = g.glb()
    doc = json.loads(raw[20:20 + struct.unpack_from("<I", raw, 12)[0]])
    del doc["scenes"]
    assert len(read(glb_bytes(doc, bytes(g.bin))).parts) == 3


# --- Texture coordinates and materials -----------------------------------------------------------

PNG = (DATA / "CesiumLogoFlat.png").read_bytes()


def textured(g: Gltf, transform: dict | None = None, tex_coord: int | None = None, sampler: dict | None = None):
    info = {"index": 0}
    if tex_coord is not None:
        info["texCoord"] = tex_coord
    if transform is not None:
        info["extensions"] = {"KHR_texture_transform": transform}
    g.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": info, "metallicFactor": 0.0}}]
    g.doc["textures"] = [{"source": 0, **({"sampler": 0} if sampler is not None else {})}]
    g.doc["samplers"] = [sampler] if sampler is not None else []
    g.doc["images"] = [{"bufferView": g.view(PNG), "mimeType": "image/png"}]


def test_texture_transform_is_baked_into_the_uvs_before_the_flip():
    g = Gltf()
    uv0 = g.accessor([[0, 0], [1, 0], [0, 1]])
    uv1 = g.accessor([[0.25, 0.5], [0.5, 0.25], [0, 0]])
    g.mesh(TRIANGLE, material=0, TEXCOORD_0=uv0, TEXCOORD_1=uv1)
    theta = math.pi / 2   # texCoord of the extension overrides the textureInfo's
    textured(g, {"offset": [0.5, 0.0], "rotation": theta, "scale": [2.0, 1.0], "texCoord": 1}, tex_coord=0)
    part = one_part(g)
    u, v = np.array([0.25, 0.5, 0]), np.array([0.5, 0.25, 0])
    up = 2 * math.cos(theta) * u + math.sin(theta) * v + 0.5
    vp = -2 * math.sin(theta) * u + math.cos(theta) * v
    assert np.allclose(part.uvs, np.c_[up, 1 - vp])
    assert np.allclose(part.uvs, [[1.0, 1.5], [0.75, 2.0], [0.5, 1.0]])


def test_texture_sampler_and_the_material_formula():
    g = Gltf()
    g.mesh(TRIANGLE, material=0, TEXCOORD_0=g.accessor([[0, 0], [1, 0], [0, 1]]))
    textured(g, sampler={"wrapS": 33071, "wrapT": 10497, "magFilter": 9728, "minFilter": 9984})
    pbr = g.doc["materials"][0]["pbrMetallicRoughness"]
    pbr.update(baseColorFactor=[0.5, 1.0, 0.25, 1.0], metallicFactor=0.0, roughnessFactor=0.5)
    g.doc["materials"][0].update(emissiveFactor=[1, 0.5, 0], alphaMode="MASK", alphaCutoff=0.3, doubleSided=True,
                                 normalTexture={"index": 0}, extensions={"KHR_materials_emissive_strength": {
                                     "emissiveStrength": 4}, "KHR_materials_clearcoat": {}})
    part = one_part(g)
    mat = part.material
    n = 2 / 0.25 ** 2 - 2   # α = r² = 0.25: n = 30
    assert mat.shininess == pytest.approx(n)
    assert mat.diffuse == (0.5, 1.0, 0.25) and mat.ambient == (0.5, 1.0, 0.25)
    assert mat.specular == pytest.approx((0.04 * (n + 8) / 8,) * 3)
    assert mat.emission == (4.0, 2.0, 0.0)
    assert (mat.alpha_mode, mat.alpha_cutoff, mat.double_sided) == ("MASK", 0.3, True)
    assert mat.texture.wrap == "clamp" and mat.texture.filter == "nearest"
    assert mat.texture.image.name == "image 0" and mat.texture.image.raw == PNG
    assert mat.normal_map[0] is mat.texture and mat.normal_map[1] == 1.0   # one texture, read once
    assert mat.left_out == ("KHR_materials_clearcoat", "wrapT repeat (texture 0 uses wrapS clamp both ways)")


def test_default_material_is_glTFs_defaults_through_the_formula():
    g = Gltf()
    g.mesh()
    mat = one_part(g).material
    # C = 1, m = 1, r = 1: α = 1, n = clamp(0, 1, 1e4) = 1, k_d = 0, F0 = C, k_s = min(9/8, 1).
    assert (mat.name, mat.diffuse, mat.ambient, mat.specular, mat.shininess) == (
        "default", (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (1.0, 1.0, 1.0), 1.0)
    assert mat.texture is None and mat.left_out == ()


def test_smooth_metal_clamps_the_exponent():
    g = Gltf()
    g.mesh(material=0)
    g.doc["materials"] = [{"pbrMetallicRoughness": {"roughnessFactor": 0.0, "baseColorFactor": [1, 0.5, 0, 1]}}]
    mat = one_part(g).material
    # F0 = C for a metal: (n + 8)/8 = 1251 saturates every channel that is not 0.
    assert mat.shininess == 1e4 and mat.specular == (1.0, 1.0, 0.0) and mat.diffuse == (0.0, 0.0, 0.0)


def test_image_that_is_not_png_jpeg_or_webp_is_refused():
    g = Gltf()
    g.mesh(TRIANGLE, material=0, TEXCOORD_0=g.accessor([[0, 0], [1, 0], [0, 1]]))
    textured(g)
    g.doc["images"] = [{"uri": "data:image/gif;base64,R0lGODlhAQABAAAAACw="}]
    g.node(mesh=0)
    assert refused(g.glb()) == "the GLB file's image 'image 0' is not a PNG, JPEG or WebP image"


def test_missing_texture_coordinates_and_limits_on_images():
    g = Gltf()
    g.mesh(TRIANGLE, material=0)   # no TEXCOORD_0: the texture cannot be drawn, the material still is
    textured(g, sampler={"wrapS": 33648, "wrapT": 33648})
    part = one_part(g)
    assert part.uvs is None and part.material.texture is None
    assert part.material.left_out == ("baseColorTexture (the primitive has no TEXCOORD_0)",)
    g = Gltf()
    g.mesh(TRIANGLE, material=0, TEXCOORD_0=g.accessor([[0, 0], [1, 0], [0, 1]]))
    textured(g, sampler={"wrapS": 33648, "wrapT": 33648})
    g.node(mesh=0)
    assert one_part(g).material.texture.wrap == "mirror"
    assert refused(g.glb(), limits=Limits(max_texture_bytes=1000)) == (
        f"the GLB file's image 0 is {len(PNG)} bytes, over the limit of 1000")


def test_world_matrix_past_the_magnitude_limit_is_refused():
    g = Gltf()
    g.mesh()
    g.node(scale=[1e10] * 3, children=[1])
    g.node(scale=[1e10] * 3, mesh=0)
    assert refused(g.glb(roots=[0])) == "the GLB file's node 1's world matrix holds a number of magnitude over 1e+15"


def test_glb_buffers_beyond_the_bin_chunk_are_companions():
    g = Gltf()
    g.mesh()
    g.node(mesh=0)
    g.doc["buffers"].append({"uri": "extra.bin", "byteLength": 36})
    g.doc["bufferViews"].append({"buffer": 1, "byteLength": 36})
    g.doc["accessors"].append({"bufferView": 1, "componentType": FLOAT, "count": 3, "type": "VEC3"})
    g.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 1
    assert refused(g.glb()).startswith("the GLB file's buffer 1 names the file 'extra.bin', which the mesh's")
    normals = np.array([[0, 0, 1]] * 3, "<f4").tobytes()
    assert read(g.glb(), files={"extra.bin": normals}).parts[0].normals.tolist() == [[0, 0, 1]] * 3
    doc = dict(g.doc, buffers=[{"byteLength": 36}])
    assert refused(glb_bytes(doc)) == "the GLB file's buffer 0 has no uri and the file has no BIN chunk"


# --- Lights and cameras ---------------------------------------------------------------------------


def test_punctual_lights_and_cameras_are_placed_by_their_nodes():
    g = Gltf()
    g.mesh()
    g.node(mesh=0)
    s = math.sqrt(0.5)   # 90° about +X: −Z → +Y, +Y → +Z
    g.node(translation=[1, 2, 3], rotation=[s, 0, 0, s], camera=0,
           extensions={"KHR_lights_punctual": {"light": 0}})
    g.node(camera=1, extensions={"KHR_lights_punctual": {"light": 1}})
    g.doc["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"type": "spot", "color": [1, 0.5, 0.25], "intensity": 20, "range": 9,
         "spot": {"innerConeAngle": math.pi / 8, "outerConeAngle": math.pi / 4}},
        {"type": "directional", "name": "sun"}]}}
    g.doc["cameras"] = [{"type": "perspective", "perspective": {"yfov": math.pi / 3, "znear": 0.5, "zfar": 50}},
                        {"type": "orthographic", "orthographic": {"xmag": 2, "ymag": 3, "znear": 0, "zfar": 10}}]
    model = read(g.glb())
    spot, sun = model.lights
    assert (spot.type, spot.color, spot.intensity, spot.range) == ("spot", (1.0, 0.5, 0.25), 20.0, 9.0)
    assert spot.position == pytest.approx((1, 2, 3)) and spot.direction == pytest.approx((0, 1, 0))
    assert (spot.inner, spot.outer) == pytest.approx((22.5, 45.0))
    assert (sun.name, sun.range, sun.direction) == ("sun", None, (0.0, 0.0, -1.0))
    persp, ortho = model.cameras
    assert persp.projection == "perspective" and persp.fov_y == pytest.approx(60)
    assert persp.position == pytest.approx((1, 2, 3)) and persp.target == pytest.approx((1, 3, 3))
    assert persp.up == pytest.approx((0, 0, 1)) and (persp.near, persp.far) == (0.5, 50.0)
    assert (ortho.projection, ortho.height, ortho.target, ortho.up) == ("orthographic", 6.0, (0, 0, -1), (0, 1, 0))


# --- Structural faults: each named in our own words ---------------------------------------------


def test_missing_companion_is_named():
    doc = {"asset": {"version": "2.0"}, "buffers": [{"uri": "mesh%20data.bin", "byteLength": 36}],
           "bufferViews": [{"buffer": 0, "byteLength": 36}],
           "accessors": [{"bufferView": 0, "componentType": FLOAT, "count": 3, "type": "VEC3"}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}]}
    raw = json.dumps(doc).encode()
    message = refused(raw, binary=False)
    assert message.startswith("the glTF file's buffer 0 names the file 'mesh data.bin', which the mesh's `files` "
                              "does not hold")
    part, = read(raw, False, {"mesh data.bin": np.array(TRIANGLE, "<f4").tobytes()}).parts   # percent-decoded
    assert part.vertices.tolist() == TRIANGLE


def test_urls_are_never_fetched():
    doc = {"asset": {"version": "2.0"}, "buffers": [{"uri": "https://example.com/a.bin", "byteLength": 36}]}
    doc.update(bufferViews=[{"buffer": 0, "byteLength": 36}], nodes=[{"mesh": 0}],
               accessors=[{"bufferView": 0, "componentType": FLOAT, "count": 3, "type": "VEC3"}],
               meshes=[{"primitives": [{"attributes": {"POSITION": 0}}]}])
    assert refused(json.dumps(doc).encode(), binary=False) == (
        "the glTF file's buffer 0 names 'https://example.com/a.bin', which is not a companion file's name "
        "(URLs are never fetched)")


def test_truncated_and_damaged_glb_containers():
    g = Gltf()
    g.mesh()
    g.node(mesh=0)
    raw = g.glb()
    assert refused(raw[:-10]) == (f"the GLB header says the file is {len(raw)} bytes, but it is {len(raw) - 10} "
                                  "(truncated)")
    assert refused(raw[:7]) == "the GLB file is 7 bytes, shorter than its 12-byte header"
    assert refused(b"glTX" + raw[4:]) == "the GLB file does not start with the magic 'glTF'"
    assert refused(raw[:4] + struct.pack("<I", 1) + raw[8:]) == "the GLB file is version 1; only glTF 2.0 is read"
    json_length = struct.unpack_from("<I", raw, 12)[0]
    bin_at = 20 + json_length
    long_bin = raw[:bin_at] + struct.pack("<I", 4000) + raw[bin_at + 4:]
    assert refused(long_bin) == (f"the GLB file's chunk 1 (4000 bytes at byte {bin_at + 8}) runs past the end of "
                                 "the file")
    assert refused(raw[:12] + raw[12:16] + b"BIN\0" + raw[20:]) == "the GLB file's first chunk is not its JSON chunk"
    bad_json = raw[:20] + b"x" + raw[21:]
    assert refused(bad_json).startswith("the GLB file's JSON does not parse (line 1, column")


def test_accessor_past_the_end_of_its_view():
    g = Gltf()
    g.mesh()
    g.doc["accessors"][0]["count"] = 4
    g.node(mesh=0)
    assert refused(g.glb()) == ("the GLB file's accessor 0 (mesh 0 primitive 0 POSITION) reads past the end of "
                                "buffer view 0")
    g.doc["accessors"][0]["count"] = 3
    g.doc["bufferViews"][0]["byteLength"] = 400
    assert refused(g.glb()) == "the GLB file's buffer view 0 reads past the end of buffer 0"


def test_index_out_of_range():
    g = Gltf()
    g.mesh(TRIANGLE, indices=[0, 1, 3])
    g.node(mesh=0)
    assert refused(g.glb()) == ("the GLB file's accessor 1 (mesh 0 primitive 0 indices) holds index 3, past the 3 "
                                "vertices")


def test_non_finite_and_huge_numbers_are_refused_naming_the_accessor():
    for bad in (math.nan, math.inf, 2e15):
        g = Gltf()
        g.mesh([[0, 0, 0], [bad, 0, 0], [0, 1, 0]])
        g.node(mesh=0)
        assert refused(g.glb()) == ("the GLB file's accessor 0 (mesh 0 primitive 0 POSITION) holds a non-finite "
                                    "number or one of magnitude over 1e+15")


def test_a_file_of_points_and_lines_holds_no_triangles():
    doc = {"asset": {"version": "2.0"}, "nodes": [{"mesh": 0}], "meshes": [{"primitives": [
        {"attributes": {"POSITION": 0}, "mode": 0}, {"attributes": {"POSITION": 0}, "mode": 1}]}],
        "accessors": [{"componentType": FLOAT, "count": 2, "type": "VEC3"}]}
    assert refused(json.dumps(doc).encode(), binary=False) == "the glTF file holds no triangles"


def test_declared_sizes_are_bounded_before_anything_is_decoded():
    # An accessor without a buffer view would be zeros of a billion rows: refused on its declared count.
    doc = {"asset": {"version": "2.0"}, "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {
        "POSITION": 0}}]}], "accessors": [{"componentType": FLOAT, "count": 3_000_000_000, "type": "VEC3"}]}
    assert refused(json.dumps(doc).encode(), False) == (
        "the glTF file's mesh 0 primitive 0 has 1000000000 triangles, over the limit of 2000000")
    g = Gltf()
    g.mesh()
    for _ in range(5):
        g.node(mesh=0)
    assert refused(g.glb(), limits=Limits(max_mesh_file_parts=4)) == (
        "the GLB file's scene has 5 parts, over the limit of 4")
    assert refused(g.glb(), limits=Limits(max_triangles_per_scene=4)) == (
        "the GLB file's scene has 5 triangles, over the limit of 4")


@pytest.mark.parametrize("doc, message", [
    ({"accessors": "no"}, "the glTF file's accessors is not a list"),
    ({"accessors": [{"componentType": 5130, "count": 3, "type": "VEC3"}]},
     "the glTF file's accessor 0 (mesh 0 primitive 0 POSITION) has componentType 5130, which glTF does not define"),
    ({"accessors": [{"componentType": FLOAT, "count": 3, "type": "VEC2"}]},
     "the glTF file's accessor 0 (mesh 0 primitive 0 POSITION) is of type 'VEC2' where VEC3 is needed"),
    ({"accessors": [{"componentType": FLOAT, "count": -3, "type": "VEC3"}]},
     "the glTF file's accessor 0 has count -3, which is not an integer of at least 0"),
    ({"nodes": [{"mesh": 7}]}, "the glTF file's node 0 names mesh 7, which does not exist (it has 1)"),
    ({"nodes": [{"mesh": 0, "matrix": [1, 2]}]},
     "the glTF file's node 0 has matrix [1, 2], which is not 16 finite numbers"),
    ({"extensionsRequired": ["KHR_draco_mesh_compression"]},
     "the glTF file's extensionsRequired names KHR_draco_mesh_compression, which this reader does not support"),
    ({"asset": {"version": "1.0"}}, "the glTF file's asset says version '1.0'; only glTF 2.0 is read"),
])
def test_malformed_json_values_are_named(doc, message):
    base = {"asset": {"version": "2.0"}, "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {
        "POSITION": 0}}]}], "accessors": [{"componentType": FLOAT, "count": 3, "type": "VEC3"}]}
    assert refused(json.dumps({**base, **doc}).encode(), binary=False) == message


# --- Public sample files --------------------------------------------------------------------------


def sample(name: str, *companions: str):
    files = {n: (DATA / n).read_bytes() for n in companions}
    return read((DATA / name).read_bytes(), name.endswith(".glb"), files)


def decodes(texture) -> tuple[int, int]:
    with Image.open(io.BytesIO(texture.image.raw)) as im:
        im.load()
        return im.size


def test_sample_files_are_real_bytes():
    for glb in DATA.glob("*.glb"):
        assert glb.read_bytes()[:4] == b"glTF", glb
    for png in DATA.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
    assert sorted(p.name for p in DATA.iterdir() if p.suffix in (".glb", ".gltf", ".zip")) == [
        "AlphaBlendModeTest.glb", "Box.gltf", "BoxTextured.glb", "BoxTextured.gltf", "BoxVertexColors.gltf",
        "CesiumMilkTruck.glb", "Duck.glb", "SimpleSparseAccessor.gltf", "TextureTransformTest.gltf",
        "pbr_cubes_emissive_spec_gloss.zip", "triangle_mesh_quantized.gltf"]
    licences = (DATA / "LICENSES.md").read_text()
    assert all(p.name in licences for p in DATA.iterdir() if p.name != "LICENSES.md")


def test_duck():
    model = sample("Duck.glb")
    (part,) = model.parts
    assert part.vertices.shape == (2399, 3) and part.faces.shape == (4212, 3) and part.normals.shape == (2399, 3)
    assert np.allclose(part.matrix, np.diag([0.01, 0.01, 0.01, 1]))
    mat = part.material
    assert mat.name == "blinn3-fx" and mat.diffuse == (1.0, 1.0, 1.0)
    assert (mat.texture.wrap, mat.texture.filter) == ("repeat", "mipmap") and decodes(mat.texture) == (512, 512)
    assert 0 <= part.uvs.min() and part.uvs.max() <= 1
    (camera,) = model.cameras
    assert camera.fov_y == pytest.approx(math.degrees(0.6605925559997559)) and camera.near == 1 and camera.far == 10000
    assert camera.position == pytest.approx((4.001130, 4.632640, -4.310780), abs=1e-5)   # the root's 0.01 scale


def test_box_textured_glb_and_gltf_agree():
    (glb,) = sample("BoxTextured.glb").parts
    (gltf,) = sample("BoxTextured.gltf", "BoxTextured0.bin", "CesiumLogoFlat.png").parts
    for part in (glb, gltf):
        assert part.faces.shape == (12, 3) and part.vertices.shape == (24, 3)
        assert decodes(part.material.texture) == (211, 211)
    assert glb.material.texture.image.raw == gltf.material.texture.image.raw
    assert gltf.material.texture.image.name == "CesiumLogoFlat.png"
    assert np.array_equal(glb.vertices, gltf.vertices) and np.array_equal(glb.uvs, gltf.uvs)
    assert glb.uvs.max() == 6.0 and glb.uvs.min() == 0.0   # the texture repeats six times along u


def test_box_world_matrix_turns_y_up_into_z_up():
    (part,) = sample("Box.gltf", "Box0.bin").parts
    assert part.faces.shape == (12, 3)
    assert np.allclose(part.matrix[:3, :3], [[1, 0, 0], [0, 0, 1], [0, -1, 0]])   # the file's column-major matrix
    mat = part.material
    assert mat.name == "Red" and mat.diffuse == pytest.approx((0.8, 0, 0))
    assert mat.specular == pytest.approx((0.045,) * 3)   # F0 = 0.04, n = 1: 0.04 · 9/8


def test_box_vertex_colors():
    (part,) = sample("BoxVertexColors.gltf").parts
    assert part.faces.shape == (12, 3)
    assert np.array_equal(part.colors, part.vertices)   # its README: each vertex's colour is its position
    assert part.material.name == "default"


def test_simple_sparse_accessor():
    (part,) = sample("SimpleSparseAccessor.gltf").parts
    assert part.faces.shape == (12, 3) and part.vertices.shape == (14, 3) and part.faceted
    assert part.vertices[[8, 10, 12]].tolist() == [[1, 2, 0], [3, 3, 0], [5, 4, 0]]
    assert part.vertices[[7, 9, 11, 13]].tolist() == [[0, 1, 0], [2, 1, 0], [4, 1, 0], [6, 1, 0]]


def test_mesh_quantization_sample():
    (part,) = sample("triangle_mesh_quantized.gltf").parts
    assert part.vertices.tolist() == [[0, 0, 0], [100, 0, 0], [0, 100, 0]]
    assert part.normals.tolist() == [[0, 0, 1], [0, 1, 0], [1, 0, 0]]   # normalized bytes: 127 → 1


def test_texture_transform_sample():
    names = ("TextureTransformTest.bin", "UV.png", "Arrow.png", "Correct.png", "NotSupported.png", "Error.png")
    parts = sample("TextureTransformTest.gltf", *names).parts
    assert len(parts) == 12 and sum(len(p.faces) for p in parts) == 24 and len({p.mesh for p in parts}) == 9
    doc = json.loads((DATA / "TextureTransformTest.gltf").read_text())
    binary = (DATA / "TextureTransformTest.bin").read_bytes()
    view = doc["bufferViews"][2]   # UV1, the offset quads' TEXCOORD_0
    uv = np.frombuffer(binary, "<f4", 8, view["byteOffset"]).reshape(4, 2)
    by_name = {p.name: p for p in parts}
    for name, offset in (("Offset U", (0.5, 0)), ("Offset V", (0, 0.5)), ("Offset UV", (0.5, 0.5))):
        expected = np.c_[uv[:, 0] + offset[0], 1 - (uv[:, 1] + offset[1])]
        assert np.allclose(by_name[name].uvs, expected), name
        texture = by_name[name].material.texture
        assert (texture.wrap, texture.filter, texture.image.name) == ("clamp", "linear", "UV.png")
        assert decodes(texture) == (256, 256)
    markers = [p for p in parts if p.mesh == "mesh6/prim0"]   # the "Correct" marker, placed by three nodes
    assert len(markers) == 3 and markers[0].vertices is markers[1].vertices is markers[2].vertices


def test_vertex_alpha_under_mask_or_blend_is_named_as_not_drawn():
    g = Gltf()
    g.mesh(TRIANGLE, material=0, COLOR_0=g.accessor([[1, 0, 0, 0.5], [0, 1, 0, 1], [0, 0, 1, 1]]))
    g.node(mesh=0)
    g.doc["materials"] = [{"alphaMode": "BLEND"}]
    model = read(g.glb())
    assert model.parts[0].colors.shape == (3, 3)
    assert model.notes == ["mesh 0 primitive 0: COLOR_0 alpha not drawn (its material's alpha mode is BLEND)"]
    g.doc["materials"] = [{}]                       # OPAQUE ignores alpha, as glTF says: nothing to name
    assert read(g.glb()).notes == []
