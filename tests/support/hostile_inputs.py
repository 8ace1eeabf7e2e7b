"""A corpus of hostile request bodies, built byte by byte (nothing here is downloaded).

Each case of `corpus` is (name, body bytes, content type, expected status, a
fragment of the message, the `loc` prefix the 422 must name or None).
`scene_attacks` holds the attacks on the scene model's budgets that
tests/test_hostile_scene.py throws at a real server, with the bounds each
must keep; `corpus` holds them too, for the in-process test.
"""
from __future__ import annotations

import base64
import dataclasses
import io
import json
import random
import struct
import zlib
from typing import Callable, Optional

import numpy as np
from PIL import Image

from renderer.limits import Limits

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def png_chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def _png(img: Image.Image) -> bytes:
    buf = io.BytesIO()
    img.save(buf, "PNG")
    return buf.getvalue()


def _textured(png: bytes) -> dict:
    uri = "data:image/png;base64," + base64.b64encode(png).decode()
    return {"width": 8, "height": 8, "objects": [{"shape": "sphere", "texture": {"image": uri}}]}


def _mesh(raw: bytes, fmt: str) -> dict:
    return {"width": 8, "height": 8,
            "objects": [{"shape": "mesh", "format": fmt, "data": base64.b64encode(raw).decode()}]}


def decompression_bomb_png() -> bytes:
    """A valid 1-bit 8192×8192 PNG: 8 kB on the wire, 67 M pixels (256 MB as RGBA) decoded."""
    return _png(Image.new("1", (8192, 8192)))


def truncated_png() -> bytes:
    whole = _png(Image.new("RGB", (64, 64), (200, 10, 10)))
    return whole[: len(whole) // 2]


def huge_header_png() -> bytes:
    """An IHDR claiming 10⁶ × 10⁶ pixels in front of a few bytes of data."""
    ihdr = struct.pack(">IIBBBBB", 1_000_000, 1_000_000, 8, 2, 0, 0, 0)
    return (PNG_MAGIC + png_chunk(b"IHDR", ihdr) + png_chunk(b"IDAT", zlib.compress(b"\0" * 100))
            + png_chunk(b"IEND", b""))


def text_bomb_png() -> bytes:
    """A 4×4 PNG with a zTXt chunk that inflates to 50 MB."""
    ihdr = struct.pack(">IIBBBBB", 4, 4, 8, 2, 0, 0, 0)
    ztxt = b"Comment\0\0" + zlib.compress(b"A" * (50 * 2**20))
    return (PNG_MAGIC + png_chunk(b"IHDR", ihdr) + png_chunk(b"zTXt", ztxt)
            + png_chunk(b"IDAT", zlib.compress(b"\0" * 13 * 4)) + png_chunk(b"IEND", b""))


def stl_claiming_a_billion_faces() -> bytes:
    return b"\0" * 80 + struct.pack("<I", 10**9) + b"\0" * 50


def glb_with_parent_uri() -> bytes:
    doc = {"asset": {"version": "2.0"},
           "buffers": [{"uri": "../../../../etc/passwd", "byteLength": 36}],
           "bufferViews": [{"buffer": 0, "byteLength": 36}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                          "max": [1, 1, 1], "min": [0, 0, 0]}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
           "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    return b"glTF" + struct.pack("<II", 2, 20 + len(js)) + struct.pack("<I", len(js)) + b"JSON" + js


def garbage_ply() -> bytes:
    rng = random.Random(9)
    return b"ply\n" + bytes(rng.randrange(256) for _ in range(4096))


def ply_claiming_a_billion_vertices() -> bytes:
    header = (b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\n"
              b"property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
              b"end_header\n")
    return header + b"\0" * 100


def many_items(key: str, n: int) -> bytes:
    """`{key: [1, 1, …]}` with n items: 2 bytes an item."""
    return b'{"' + key.encode() + b'": [' + b"1," * (n - 1) + b"1]}"


def many_keys(n: int, inside_object: bool = False) -> bytes:
    """n unknown keys at the top level, or in the scene's one object."""
    keys = b",".join(b'"k%d": 1' % i for i in range(n))
    if inside_object:
        return b'{"objects": [{"shape": "box", ' + keys + b"}]}"
    return b"{" + keys + b"}"


def bilevel_png(side: int = 4096, mark: int = -1) -> bytes:
    """A 1-bit side×side PNG of about 2 kB that decodes to side² RGBA texels (64 MiB at 4096);
    `mark` ≥ 0 sets one pixel, so that each mark is a distinct image."""
    img = Image.new("1", (side, side))
    if mark >= 0:
        img.putpixel((mark % side, mark // side), 1)
    return _png(img)


def _png_uri(png: bytes) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode()


def textured_boxes(pngs: list[bytes]) -> bytes:
    return _json({"width": 8, "height": 8, "objects": [{"shape": "box", "texture": {"image": _png_uri(p)}}
                                                       for p in pngs]})


def obj_vertex_at(x: float) -> bytes:
    return f"v {x!r} 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n".encode()


def shadowed_mesh(raw: bytes, fmt: str) -> bytes:
    """The mesh above a plane under a shadow-casting point light."""
    return _json({"width": 16, "height": 16, "lights": [{"type": "point", "position": [0, 5, 0], "cast_shadows": True}],
                  "objects": [{"shape": "mesh", "format": fmt, "data": base64.b64encode(raw).decode()},
                              {"shape": "plane", "transform": {"translate": [0, -1, 0]}}]})


def obj_material_groups(vertices: int = 100_000, groups: int = 300) -> bytes:
    """Many vertices, then one triangle per `usemtl` group: trimesh's grouping copies every vertex per group."""
    lines = [b"v %d 0 %d" % (i % 97, i % 89) for i in range(vertices)]
    for m in range(groups):
        lines += [b"usemtl m%d" % m, b"f 1 2 3"]
    return b"\n".join(lines) + b"\n"


def obj_polygons(megabytes: int = 8) -> bytes:
    """Faces of 198 corners (196 triangles each in 400 bytes) mixed with triangles: millions of triangles."""
    big = b"f " + b" ".join([b"1", b"2", b"3"] * 66) + b"\n"
    unit = big + b"f 1 2 3\n"
    return b"v 0 0 0\nv 1 0 0\nv 0 1 0\n" + unit * (megabytes * 2**20 // len(unit))


def obj_grid(megabytes: float, seed: int) -> bytes:
    """A valid OBJ of about `megabytes`: a strip of triangles, its coordinates set by `seed`."""
    n = int(megabytes * 2**20) // 34
    lines = [b"v %d %d %d" % (i, i % 7 + seed, seed) for i in range(n)]
    lines += [b"f %d %d %d" % (i + 1, i + 2, i + 3) for i in range(n - 2)]
    return b"\n".join(lines) + b"\n"


def ply_ascii_lines(lines: int = 2_000_000) -> bytes:
    """A valid one-triangle ASCII PLY followed by millions of short lines its header never declared."""
    head = (b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            b"element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    return head + b"0\n" * lines


def ply_texture_file() -> bytes:
    return (b"ply\nformat ascii 1.0\ncomment TextureFile texture.png\nelement vertex 3\nproperty float x\n"
            b"property float y\nproperty float z\nproperty float s\nproperty float t\nelement face 1\n"
            b"property list uchar int vertex_indices\nend_header\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n")


def glb(doc: dict, binary: bytes = b"") -> bytes:
    """A GLB container: the JSON chunk, then the BIN chunk when there is one."""
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    binary += b"\0" * (-len(binary) % 4)
    chunks = struct.pack("<I", len(js)) + b"JSON" + js
    if binary:
        chunks += struct.pack("<I", len(binary)) + b"BIN\0" + binary
    return b"glTF" + struct.pack("<II", 2, 12 + len(chunks)) + chunks


def glb_triangle(nodes: int = 1) -> tuple[dict, bytes]:
    """A one-triangle GLB document placed by `nodes` nodes, and its binary chunk."""
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes()
    doc = {"asset": {"version": "2.0"}, "buffers": [{"byteLength": len(pos)}],
           "bufferViews": [{"buffer": 0, "byteLength": len(pos)}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                          "max": [1, 1, 0], "min": [0, 0, 0]}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
           "nodes": [{"mesh": 0} for _ in range(nodes)], "scenes": [{"nodes": list(range(nodes))}], "scene": 0}
    return doc, pos


def glb_accessor_without_view(count: int = 50_000_000) -> bytes:
    """A NORMAL accessor with no bufferView: trimesh fills `count` zeros (600 MB) from a 1 kB file."""
    doc, pos = glb_triangle()
    doc["accessors"].append({"componentType": 5126, "count": count, "type": "VEC3"})
    doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 1
    return glb(doc, pos)


def glb_many_nodes(nodes: int = 100_000) -> bytes:
    """100,000 nodes placing one triangle: 2 MB that trimesh turns into 100,000 meshes."""
    return glb(*glb_triangle(nodes))


def glb_with_image(png: bytes) -> bytes:
    """A textured triangle whose base colour texture is `png`, embedded in the binary chunk."""
    doc, pos = glb_triangle()
    uv = np.zeros((3, 2), np.float32).tobytes()
    pad = b"\0" * (-len(png) % 4)
    doc["bufferViews"] += [{"buffer": 0, "byteOffset": len(pos), "byteLength": len(png)},
                           {"buffer": 0, "byteOffset": len(pos) + len(png) + len(pad), "byteLength": len(uv)}]
    doc["buffers"][0]["byteLength"] = len(pos) + len(png) + len(pad) + len(uv)
    doc["accessors"].append({"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"})
    doc["images"] = [{"bufferView": 1, "mimeType": "image/png"}]
    doc["textures"] = [{"source": 0}]
    doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    prim = doc["meshes"][0]["primitives"][0]
    prim["material"], prim["attributes"]["TEXCOORD_0"] = 0, 1
    return glb(doc, pos + png + pad + uv)


def inline_mesh(vertices) -> bytes:
    return _json({"width": 8, "height": 8, "objects": [{"shape": "mesh", "vertices": vertices, "faces": [[0, 1, 2]]}]})


def _json(obj) -> bytes:
    return json.dumps(obj).encode()


MESH_LOC = ("body", "objects", 0)
TEXTURE_LOC = ("body", "objects", 0, "texture")


def corpus(max_body_bytes: int):
    j = "application/json"
    return [
        ("png decompression bomb", _json(_textured(decompression_bomb_png())), j, 422,
         "8192×8192 pixels, over the limit", TEXTURE_LOC),
        ("truncated png", _json(_textured(truncated_png())), j, 422, "could not be decoded", TEXTURE_LOC),
        ("huge-header png", _json(_textured(huge_header_png())), j, 422, "too large", TEXTURE_LOC),
        ("png text bomb", _json(_textured(text_bomb_png())), j, 422, "could not be decoded", TEXTURE_LOC),
        ("stl claiming 1e9 faces", _json(_mesh(stl_claiming_a_billion_faces(), "stl")), j, 422,
         "STL header claims 1000000000 triangles", MESH_LOC),
        ("glb with ../ uri", _json(_mesh(glb_with_parent_uri(), "glb")), j, 422,
         "names the file '../../../../etc/passwd', which the mesh's `files` does not hold", MESH_LOC),
        ("garbage ply", _json(_mesh(garbage_ply(), "ply")), j, 422, "could not be read as PLY", MESH_LOC),
        ("ply claiming 1e9 vertices", _json(_mesh(ply_claiming_a_billion_vertices(), "ply")), j, 422,
         "could not be read as PLY", MESH_LOC),
        ("body over the limit", b" " * (max_body_bytes + 1), j, 413, "over the limit", None),
        ("deeply nested json", b'{"objects": ' + b"[" * 200_000 + b"]" * 200_000 + b"}", j, 422,
         "nested too deeply", ("body",)),
        ("deeply nested objects", b'{"a": ' * 100_000 + b"1" + b"}" * 100_000, j, 422,
         "nested too deeply", ("body",)),
        ("1e6-element vertex list", _json({"objects": [{"shape": "mesh", "vertices": [0.5] * 10**6,
                                                         "faces": [[0, 1, 2]]}]}), j, 422,
         "vertices must be a list of 3-element lists", MESH_LOC + ("vertices",)),
        ("1e6 vertices, the last one NaN", ("{\"objects\": [{\"shape\": \"mesh\", \"faces\": [[0, 1, 2]], "
                                            "\"vertices\": [" + "[0, 0, 0], " * (10**6 - 1) + "[0, NaN, 0]]}]}"
                                            ).encode(), j, 422, "vertices[999999] must hold finite numbers",
         MESH_LOC + ("vertices",)),
    ] + [a.case() for a in scene_attacks() if a.status == 422 and a.env is None]


@dataclasses.dataclass(frozen=True)
class Attack:
    """One attack on the scene model's budgets and the bounds the server must keep under it."""

    name: str
    body: Callable[[], bytes]     # built when thrown, so that importing the corpus stays cheap
    status: int
    # Fragments, one of which a 422's message holds: the scene model's, and the body scanner's
    # (app/json_bounds.py) where it refuses the same body first, while the bytes arrive.
    message: Optional[tuple[str, ...]]
    loc: Optional[tuple]          # the `loc` prefix the 422 names
    max_seconds: float = 1.0      # the answer's time
    max_growth_mb: float = 150.0  # the server's peak RSS over its baseline
    env: Optional[dict] = None    # settings the server needs for it (the in-process corpus leaves it out)

    def case(self) -> tuple:
        """As a `corpus` case."""
        return (self.name, self.body(), "application/json", self.status, self.message, self.loc)


OBJECTS_LOC = ("body", "objects")
_MAX_OBJECTS = Limits().max_objects
_SCANNED_OBJECTS = f"the limit is {_MAX_OBJECTS} objects"
_SCANNED_MEMBERS = "has more than 64 members"
_SCANNED_LIST = "has more than 64 items"


def box_grid(n: int, distinct: bool = True, side: int = 64) -> dict:
    """A side² scene of n tiny boxes in a grid of 100 a row: each of its own size (n distinct geometries),
    or all of one size (one geometry, drawn instanced)."""
    return {"width": side, "height": side, "objects": [
        {"shape": "box", "size": [0.01 + (i * 1e-6 if distinct else 0.0), 0.01, 0.01],
         "transform": {"translate": [(i % 100) * 0.05 - 2.5, (i // 100) * 0.05 - 2.5, 0]}} for i in range(n)]}


def scene_attacks() -> list[Attack]:
    refused = [
        Attack("400,000-item objects list", lambda: many_items("objects", 400_000), 422,
               (f"400000 objects is over the limit of {_MAX_OBJECTS}", _SCANNED_OBJECTS), OBJECTS_LOC),
        Attack("5,000,000-item objects list", lambda: many_items("objects", 5_000_000), 422,
               (f"5000000 objects is over the limit of {_MAX_OBJECTS}", _SCANNED_OBJECTS), OBJECTS_LOC),
        Attack("400,000-item lights list", lambda: many_items("lights", 400_000), 422,
               ("400000 lights is over the limit of 16", "the limit is 16 lights"), ("body", "lights")),
        Attack("400,000-number transform matrix",
               lambda: b'{"objects": [{"shape": "box", "transform": {"matrix": [' + b'"a",' * 399_999 + b'"a"]}}]}',
               422, ("matrix needs 16 numbers, got 400000", _SCANNED_LIST), ("body", "objects", 0)),
        Attack("1,000,000 unknown top-level keys", lambda: many_keys(1_000_000), 422,
               ("1000000 unknown fields", _SCANNED_MEMBERS), ("body",)),
        Attack("1,000,000 unknown keys in an object", lambda: many_keys(1_000_000, inside_object=True), 422,
               ("1000000 unknown fields", _SCANNED_MEMBERS), ("body", "objects", 0)),
        Attack("20 MB shape tag", lambda: _json({"objects": [{"shape": "x" * 20_000_000}]}), 422,
               ("unknown shape",), ("body", "objects", 0)),
        Attack("16 distinct 4096² bilevel textures", lambda: textured_boxes([bilevel_png(mark=i) for i in range(16)]),
               422, ("bytes per scene",), ("body", "objects", 4, "texture", "image")),
        Attack(f"{_MAX_OBJECTS + 44:,} boxes sharing a 4096² bilevel texture",
               lambda: textured_boxes([bilevel_png()] * (_MAX_OBJECTS + 44)), 422,
               (f"{_MAX_OBJECTS + 44} objects is over the limit of {_MAX_OBJECTS}", _SCANNED_OBJECTS), OBJECTS_LOC,
               max_seconds=3.0),     # a 29 MB body, parsed before the model counts its objects
        Attack("OBJ vertex at 1e308 under a shadow-casting light", lambda: shadowed_mesh(obj_vertex_at(1e308), "obj"),
               422, ("numbers must be finite and of magnitude at most",), MESH_LOC),
        Attack("OBJ of 8 MB polygons (4 M triangles)", lambda: _json(_mesh(obj_polygons(), "obj")), 422,
               ("over the limit of 2000000",), MESH_LOC),
        Attack("ASCII PLY with 2 M undeclared lines", lambda: _json(_mesh(ply_ascii_lines(), "ply")), 422,
               ("its header declares",), MESH_LOC),
        Attack("GLB accessor of 5e7 zeros without a bufferView", lambda: _json(_mesh(glb_accessor_without_view(), "glb")),
               422, ("has 50000000 elements where POSITION has 3",), MESH_LOC),
        Attack("GLB placing one triangle by 100,000 nodes", lambda: _json(_mesh(glb_many_nodes(), "glb")), 422,
               ("over the limit of 4096",), MESH_LOC),
        Attack("GLB embedding an 8192² bilevel PNG", lambda: _json(_mesh(glb_with_image(bilevel_png(8192)), "glb")),
               422, ("texture image is too large: 8192×8192 pixels",), MESH_LOC),
        Attack("PLY naming a texture file it was not sent", lambda: _json(_mesh(ply_texture_file(), "ply")), 422,
               ("names the file 'texture.png', which the mesh's `files` does not hold",), MESH_LOC),
        # The third file passes the scene's budget, and none is parsed.
        Attack("3 distinct 6 MB OBJ files over a 16 MiB scene budget",
               lambda: _json({"width": 8, "height": 8, "objects": [_mesh(obj_grid(6, i), "obj")["objects"][0]
                                                                   for i in range(3)]}),
               422, ("bytes per scene",), ("body", "objects", 2, "data"),
               env={"SHADED_MAX_SCENE_MESH_BYTES": str(16 << 20)}),
        Attack("inline vertices holding true", lambda: inline_mesh([[0, 0, 0], [1, True, 0], [0, 1, 0]]), 422,
               ("vertices[1] must hold numbers",), MESH_LOC + ("vertices",)),
        Attack("inline vertices holding numeric strings", lambda: inline_mesh([[0, 0, 0], [1, 0, 0], ["0", "1", "0"]]),
               422, ("vertices[2] must hold numbers",), MESH_LOC + ("vertices",)),
    ]
    legal = [
        # One decode and one array for the sixteen: sixteen decodes would hold over 1 GB.
        Attack("16 boxes sharing a 4096² bilevel texture", lambda: textured_boxes([bilevel_png()] * 16), 200,
               None, None, max_seconds=10.0, max_growth_mb=450.0),
        Attack("OBJ of 300 material groups over 100,000 vertices", lambda: _json(_mesh(obj_material_groups(), "obj")),
               200, None, None, max_seconds=5.0),
        # The frame plan's work per geometry on the render thread, in the server's process: its
        # numpy calls once lost the event loop the GIL for up to a second at a time (/healthz 0.2-0.7 s).
        Attack(f"{_MAX_OBJECTS:,} boxes of distinct sizes", lambda: _json(box_grid(_MAX_OBJECTS)), 200, None, None,
               max_seconds=20.0, max_growth_mb=400.0),
    ]
    return refused + legal


# --- the heavy bodies of the HTTP and run-time families (tests/test_hostile_http.py, test_hostile_runtime.py)

def _rows(n: int, vertices: int) -> bytes:
    return b",".join(b"[%d,%d,%d]" % (i % vertices, (i + 1) % vertices, (i + 2) % vertices) for i in range(n))


def mesh_body(faces: int, vertices: int = 997, width: int = 16) -> bytes:
    """An inline mesh of `faces` triangles over `vertices` vertices (rows built by repeating one period)."""
    reps, rest = divmod(faces, vertices)
    rows = b",".join([_rows(vertices, vertices)] * reps + ([_rows(rest, vertices)] if rest else []))
    verts = b",".join(b"[%.2f,%.2f,%.2f]" % ((i % 37) * 0.05 - 1, (i % 41) * 0.05 - 1, (i % 7) * 0.1 - 0.3)
                      for i in range(vertices))
    return (b'{"width":%d,"height":%d,"objects":[{"shape":"mesh","vertices":[' % (width, width) + verts
            + b'],"faces":[' + rows + b"]}]}")


def huge_sphere(rings: int) -> str:
    """A 120-byte request for a flat sphere of 2 × 4096 × rings triangles."""
    return json.dumps({"width": 64, "height": 64, "shading": "flat",
                       "objects": [{"shape": "sphere", "segments": 4096, "rings": rings}]})


def enormous() -> str:
    objs = [{"shape": "sphere", "segments": 128, "rings": 61, "radius": 0.3,
             "transform": {"translate": [(i % 16) * 0.5 - 4, ((i // 16) % 16) * 0.5 - 4, -(i % 5) * 0.3]}}
            for i in range(255)]
    return json.dumps({"lights": [{"type": "point", "position": [(k % 4) * 3 - 4.5, 6, (k // 4) * 3 - 4.5],
                                   "cast_shadows": True} for k in range(16)],
                       "objects": objs, "shadows": {"filter": "pcf", "pcf_radius": 16}, "output": {"samples": 8}})


def identical(n: int) -> str:
    return json.dumps({"width": 64, "height": 64, "objects": [
        {"shape": "mesh", "vertices": [[-1, -1, 0], [1, -1, 0], [0, 1, 0]], "faces": [[0, 1, 2]] * n}]})


@dataclasses.dataclass(frozen=True)
class PodAttack:
    """A request-body attack of the hostile tables, as the pod test sends it six at once."""

    name: str                     # the row's name in its family's table
    path: str
    body: Callable[[], bytes]
    status: int                   # what one copy alone is answered


def pod_attacks() -> list[PodAttack]:
    """Every attack of the three hostile tables that is one request body under the default settings
    (the connection attacks, and rows measured under other settings, are not)."""
    http = [
        PodAttack("2 M-face inline mesh (27 MB), validated and rendered", "/render", lambda: mesh_body(2_000_000), 200),
        PodAttack("inline mesh just under 1 MiB (validated in a thread)", "/render", lambda: mesh_body(60_000), 200),
        PodAttack("63 MB mesh over the face limit (4.6 M faces)", "/render", lambda: mesh_body(4_600_000), 422),
        PodAttack("63 MB list of 31 M numbers", "/render", lambda: b'{"objects": [' + b"1," * 31_000_000 + b"1]}", 422),
        PodAttack("20 MB unknown shape tag", "/render", lambda: _json({"objects": [{"shape": "x" * 20_000_000}]}), 422),
    ]
    scene = [PodAttack(a.name, "/render", a.body, a.status) for a in scene_attacks() if a.env is None]
    runtime = [
        PodAttack("flat sphere 4096 × 300 (2.46 M triangles), distinct #1", "/render",
                  lambda: huge_sphere(300).encode(), 200),
        PodAttack("16 PCF point lights × 255 fine spheres × 8 samples", "/render", lambda: enormous().encode(), 422),
        PodAttack("/render/compare 64×64 of 300 k identical triangles", "/render/compare",
                  lambda: identical(300_000).encode(), 422),
    ]
    return http + scene + runtime
