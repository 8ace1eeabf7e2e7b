"""A corpus of hostile request bodies, built byte by byte (nothing here is downloaded).

Each case is (name, body bytes, content type, expected status, a fragment of
the message, the `loc` prefix the 422 must name or None).
"""
from __future__ import annotations

import base64
import io
import json
import random
import struct
import zlib

from PIL import Image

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


def _json(obj) -> bytes:
    return json.dumps(obj).encode()


MESH_LOC = ("body", "objects", 0, "mesh")
TEXTURE_LOC = ("body", "objects", 0, "sphere", "texture")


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
         "refers to an external file '../../../../etc/passwd'", MESH_LOC),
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
    ]
