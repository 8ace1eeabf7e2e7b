"""What a mesh file's headers promise, checked against its length before trimesh parses a byte of it.

trimesh allocates from the counts a file states and, for some layouts, far
more than the file's size: a GLB accessor without a bufferView is `count`
zeros; every GLB primitive a node places becomes a mesh object of its own
(about 10 kB and 0.2 ms each); an OBJ's `usemtl` groups each copy every
vertex of the file; an ASCII PLY's every line becomes a numpy array; the
polygons of OBJ and PLY files are fanned into triangles. So, per format,
before parsing:

- STL: a binary file's triangle count against its byte length; an ASCII
  file's `facet`s against the triangle limit.
- PLY: the header's element counts against the bytes (binary: the exact
  length, as trimesh reads it; ASCII: at least two characters a value, and
  no more lines than the header declares), and the triangles its polygon
  lists fan into against the triangle limit.
- OBJ: the triangles its faces fan into (from a count of the file's tokens)
  against the triangle limit.
- GLB: buffers, bufferViews and accessors within the bytes they describe,
  the triangles its nodes place against the triangle limit, and its parts
  (meshes' primitives, nodes) against `max_mesh_file_parts`.

A mesh file gives geometry only (positions, faces, normals, texture
coordinates): its materials are not used, colours come from the object's
`material` and images from its `texture` and `bump`. Files that carry or
name an image (GLB `images`, a PLY `TextureFile`) are refused, so that a
client never gets an untextured render of a file it sent with its texture;
OBJ material libraries (`mtllib`, `usemtl`) are accepted, as nearly every
exporter writes them and they hold no image (the library file is never
read: nothing outside the request is). Each check raises ValueError with a
message naming what passes which bound.
"""
from __future__ import annotations

import json
import struct

import numpy as np

from ..limits import Limits
from .base import echo

_TEXTURE_HINT = "give the image in the object's `texture` (or `bump`) field instead"


# ---------------------------------------------------------------- tokens

_WHITESPACE = np.zeros(256, dtype=bool)
_WHITESPACE[[9, 10, 11, 12, 13, 32]] = True
_CHUNK = 1 << 22


def count_tokens(raw: bytes, start: int = 0) -> int:
    """Whitespace-separated tokens in raw[start:], counted in numpy chunks of 4 MiB (a few ms per MB)."""
    count, prev_space = 0, True
    for lo in range(start, len(raw), _CHUNK):
        space = _WHITESPACE[np.frombuffer(raw, np.uint8, count=min(_CHUNK, len(raw) - lo), offset=lo)]
        count += int(np.count_nonzero(space[1:] < space[:-1])) + int(prev_space and not space[0])
        prev_space = bool(space[-1])
    return count


def _line_starts(raw: bytes, prefix: bytes) -> int:
    """Lines of raw that start with `prefix`."""
    return raw.count(b"\n" + prefix) + raw.startswith(prefix)


def _check_triangles(triangles: int, limits: Limits, what: str) -> None:
    if triangles > limits.max_triangles_per_mesh:
        raise ValueError(f"{what} make up to {triangles} triangles, over the limit of {limits.max_triangles_per_mesh}")


# ---------------------------------------------------------------- STL

def is_ascii_stl(raw: bytes) -> bool:
    return raw[:512].lstrip()[:5].lower() == b"solid" and b"facet" in raw[:4096]


def check_stl(raw: bytes, limits: Limits) -> None:
    if is_ascii_stl(raw):
        _check_triangles(raw.count(b"endfacet"), limits, "the STL file's facets")
        return
    if len(raw) < 84:
        raise ValueError("STL data is too short for a binary STL header")
    n = struct.unpack("<I", raw[80:84])[0]
    if n > limits.max_triangles_per_mesh:
        raise ValueError(f"STL header claims {n} triangles, over the limit of {limits.max_triangles_per_mesh}")
    if 84 + 50 * n != len(raw):
        raise ValueError(f"STL header claims {n} triangles ({84 + 50 * n} bytes) but the data has {len(raw)} bytes")


# ---------------------------------------------------------------- OBJ

def neutral_obj(raw: bytes) -> bytes:
    """The OBJ without its material switches: trimesh splits a file at each `usemtl` and copies every vertex
    of the file into each part (quadratic), and materials are not used, so the faces stay one part, in order."""
    return raw.replace(b"usemtl", b"#usemt")


def check_obj(raw: bytes, limits: Limits) -> None:
    # A face of k corners is k - 2 triangles; its line holds k + 1 tokens ("f" and the corners). So the
    # file's tokens, less 3 a face and those of its vertex lines (4 for v and vn, 3 for vt, at least),
    # bound the triangles from above (exactly, for a file of only v, vt, vn and f lines).
    faces = _line_starts(raw, b"f ")
    rows = 4 * (_line_starts(raw, b"v ") + _line_starts(raw, b"vn ")) + 3 * _line_starts(raw, b"vt ")
    _check_triangles(count_tokens(raw) - 3 * faces - rows, limits, "the OBJ file's faces")


# ---------------------------------------------------------------- PLY

_PLY_SIZES = {"char": 1, "uchar": 1, "short": 2, "ushort": 2, "int": 4, "uint": 4, "float": 4, "double": 8,
              "int8": 1, "uint8": 1, "int16": 2, "uint16": 2, "int32": 4, "uint32": 4, "float32": 4, "float64": 8}
_PLY_INTS = {1: "u1", 2: "u2", 4: "u4"}
_FACE_LISTS = ("vertex_indices", "vertex_index")
_HEADER_MAX = 1 << 16
_NOT_PLY = "mesh data could not be read as PLY"
_ASCII_SPARE_LINES = 16  # blank lines some writers leave at the end


def check_ply(raw: bytes, limits: Limits) -> None:
    end = raw.find(b"end_header", 0, _HEADER_MAX)
    if end < 0:
        raise ValueError(f"{_NOT_PLY}: its header has no `end_header` within its first {_HEADER_MAX} bytes")
    newline = raw.find(b"\n", end)
    start = len(raw) if newline < 0 else newline + 1
    lines = raw[:end].decode("ascii", errors="replace").splitlines()
    if "texturefile" in raw[:end].decode("ascii", errors="replace").lower():
        raise ValueError(f"PLY file names a texture file: mesh files give geometry only; {_TEXTURE_HINT}")
    fmt = lines[1].split() if len(lines) > 1 else []
    if len(fmt) < 2 or fmt[0] != "format" or fmt[1] not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise ValueError(f"{_NOT_PLY}: its header's second line must be "
                         "`format ascii|binary_little_endian|binary_big_endian 1.0`")
    elements: list[tuple[str, int, list]] = []   # (name, count, [(name, size) or (name, (count size, item size))])
    for line in lines[2:]:
        t = line.split()
        if not t or t[0] in ("comment", "obj_info"):
            continue
        if t[0] == "element" and len(t) == 3 and t[2].isdigit():
            elements.append((t[1], int(t[2]), []))
        elif t[0] == "property" and elements and len(t) == 3 and t[1] in _PLY_SIZES:
            elements[-1][2].append((t[2], _PLY_SIZES[t[1]]))
        elif (t[0] == "property" and elements and len(t) == 5 and t[1] == "list"
              and t[2] in _PLY_SIZES and t[3] in _PLY_SIZES):
            elements[-1][2].append((t[4], (_PLY_SIZES[t[2]], _PLY_SIZES[t[3]])))
        else:
            raise ValueError(f"{_NOT_PLY}: its header line {echo(line)} is not an element "
                             "or property declaration")
    data = len(raw) - start
    if fmt[1] == "ascii":
        _check_ply_ascii(raw, start, data, elements, limits)
    else:
        _check_ply_binary(raw, start, data, elements, "<" if fmt[1] == "binary_little_endian" else ">", limits)


def _declared(elements: list) -> str:
    return ", ".join(f"{count} {name}" for name, count, _ in elements)


def _check_ply_ascii(raw: bytes, start: int, data: int, elements: list, limits: Limits) -> None:
    # Each value takes a character and a separator at least; trimesh makes a numpy array of every line.
    least = sum(2 * count * len(props) for _, count, props in elements)
    if least > data + 1:
        raise ValueError(f"{_NOT_PLY}: its header declares {_declared(elements)} elements, "
                         f"at least {least} bytes of ASCII, but the data has {data} bytes")
    rows = sum(count for _, count, _ in elements)
    lines = raw.count(b"\n", start)
    if lines > rows + _ASCII_SPARE_LINES:
        raise ValueError(f"{_NOT_PLY}: the data has {lines} lines but its header declares "
                         f"{rows} rows ({_declared(elements)})")
    # A polygon row "k i1 … ik" is k - 2 triangles in 1 + k tokens (and one a further property).
    triangles = count_tokens(raw, start)
    for name, count, props in elements:
        triangles -= count * (len(props) + (2 if any(p in _FACE_LISTS for p, _ in props) else 0))
    _check_triangles(triangles, limits, "the PLY file's faces")


def _check_ply_binary(raw: bytes, start: int, data: int, elements: list, endian: str, limits: Limits) -> None:
    # As trimesh reads it: a list's length is the one of the element's first row, for every row.
    pos, triangles = start, 0
    for name, count, props in elements:
        row = 0
        for prop, size in props:
            if isinstance(size, int):
                row += size
                continue
            count_size, item_size = size
            if count == 0:
                continue
            at = pos + row
            if at + count_size > len(raw):
                raise ValueError(f"{_NOT_PLY}: its {name} elements end before the data does")
            k = int(np.frombuffer(raw, np.dtype(endian + _PLY_INTS.get(count_size, "u1")), 1, at)[0])
            row += count_size + k * item_size
            if prop in _FACE_LISTS:
                triangles += count * max(k - 2, 0)
        if count * row > len(raw) - pos:
            raise ValueError(f"{_NOT_PLY}: its header declares {_declared(elements)} "
                             f"elements, {count * row} bytes of {name} alone, but {len(raw) - pos} bytes remain")
        pos += count * row
    if pos != len(raw):
        raise ValueError(f"{_NOT_PLY}: its header declares {pos - start} bytes of "
                         f"elements ({_declared(elements)}) but the data has {data} bytes")
    _check_triangles(triangles, limits, "the PLY file's faces")


# ---------------------------------------------------------------- GLB

_COMPONENT_SIZES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
_TYPE_COUNTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}


def _int(v, what: str, minimum: int = 0) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
        raise ValueError(f"GLB {what} must be an integer of at least {minimum}")
    return v


def _items(doc: dict, key: str) -> list:
    items = doc.get(key, [])
    if not isinstance(items, list) or not all(isinstance(i, dict) for i in items):
        raise ValueError(f"GLB `{key}` must be a list of objects")
    return items


def check_glb(raw: bytes, limits: Limits) -> None:
    """Refuse a GLB that names files, embeds images, or whose layout passes its bytes or the limits."""
    if len(raw) < 20 or raw[:4] != b"glTF":
        raise ValueError("GLB data does not start with a glTF binary header")
    length, ctype = struct.unpack("<I4s", raw[12:20])
    if ctype != b"JSON" or 20 + length > len(raw):
        raise ValueError("GLB data has no complete JSON chunk")
    try:
        doc = json.loads(raw[20:20 + length])
    except RecursionError:
        raise ValueError("GLB JSON chunk is nested too deeply") from None
    except ValueError as exc:
        at = f" (at byte {exc.pos})" if isinstance(exc, json.JSONDecodeError) else ""
        raise ValueError(f"GLB JSON chunk is not valid JSON{at}") from None
    if not isinstance(doc, dict):
        raise ValueError("GLB JSON chunk is not an object")
    for key in ("buffers", "images"):
        for i, item in enumerate(_items(doc, key)):
            uri = item.get("uri")
            if isinstance(uri, str) and not uri.startswith("data:"):
                raise ValueError(f"GLB {key}[{i}] refers to an external file {echo(uri[:80])}: "
                                 "only self-contained GLB files are accepted")
    images = _items(doc, "images")
    if images:
        raise ValueError(f"GLB file embeds {len(images)} image{'s' * (len(images) > 1)}: mesh files give geometry "
                         f"only; {_TEXTURE_HINT}")
    buffers = [_buffer_length(raw, 20 + length, i, b) for i, b in enumerate(_items(doc, "buffers"))]
    views = []
    for i, view in enumerate(_items(doc, "bufferViews")):
        b = _int(view.get("buffer"), f"bufferViews[{i}].buffer")
        offset, size = _int(view.get("byteOffset", 0), f"bufferViews[{i}].byteOffset"), \
            _int(view.get("byteLength"), f"bufferViews[{i}].byteLength")
        if b >= len(buffers) or offset + size > buffers[b]:
            raise ValueError(f"GLB bufferViews[{i}] lies outside its buffer")
        stride = _int(view.get("byteStride", 0), f"bufferViews[{i}].byteStride")
        views.append((size, stride))
    counts = []
    for i, acc in enumerate(_items(doc, "accessors")):
        if "sparse" in acc:
            raise ValueError(f"GLB accessors[{i}] is sparse: sparse accessors are not supported")
        if "bufferView" not in acc:
            raise ValueError(f"GLB accessors[{i}] has no bufferView: accessors of zeros are not accepted")
        v = _int(acc.get("bufferView"), f"accessors[{i}].bufferView")
        count = _int(acc.get("count"), f"accessors[{i}].count", 1)
        element = _COMPONENT_SIZES.get(acc.get("componentType"), 0) * _TYPE_COUNTS.get(acc.get("type"), 0)
        if v >= len(views) or not element:
            raise ValueError(f"GLB accessors[{i}] names no bufferView, component type or type it can be read with")
        size, stride = views[v]
        if stride and stride < element:
            raise ValueError(f"GLB accessors[{i}]: its bufferView's byteStride is shorter than an element")
        need = _int(acc.get("byteOffset", 0), f"accessors[{i}].byteOffset") + (count - 1) * (stride or element) + element
        if need > size:
            raise ValueError(f"GLB accessors[{i}] needs {need} bytes of a bufferView of {size}")
        counts.append(count)
    meshes = []
    for i, mesh in enumerate(_items(doc, "meshes")):
        triangles = 0
        for j, prim in enumerate(_items(mesh, "primitives")):
            attrs = prim.get("attributes")
            index = prim.get("indices", attrs.get("POSITION") if isinstance(attrs, dict) else None)
            n = counts[index] if isinstance(index, int) and 0 <= index < len(counts) else 0
            mode = prim.get("mode", 4)
            triangles += n // 3 if mode == 4 else max(n - 2, 0) if mode in (5, 6) else 0
        meshes.append((len(mesh.get("primitives", [])), triangles))
    nodes = _items(doc, "nodes")
    placed = [meshes[n["mesh"]] for n in nodes if isinstance(n.get("mesh"), int) and 0 <= n["mesh"] < len(meshes)]
    parts = max(len(nodes), sum(p for p, _ in meshes), sum(p for p, _ in placed))
    if parts > limits.max_mesh_file_parts:
        raise ValueError(f"GLB file has {parts} parts (nodes, or primitives of its meshes as they are and as its "
                         f"nodes place them), over the limit of {limits.max_mesh_file_parts}")
    _check_triangles(sum(t for _, t in placed), limits, "the GLB file's nodes")


def _buffer_length(raw: bytes, json_end: int, i: int, buffer: dict) -> int:
    """The bytes buffer i holds: the BIN chunk (buffer 0 without a uri) or its data URI, as trimesh reads it."""
    declared = _int(buffer.get("byteLength"), f"buffers[{i}].byteLength")
    uri = buffer.get("uri")
    if isinstance(uri, str):
        comma = uri.find(",")
        have = (len(uri) - comma - 1) * 3 // 4 if comma >= 0 else 0
    elif i == 0 and len(raw) >= json_end + 8 and raw[json_end + 4:json_end + 8] == b"BIN\0":
        have = min(struct.unpack("<I", raw[json_end:json_end + 4])[0], len(raw) - json_end - 8)
    else:
        have = 0
    if declared > have:
        raise ValueError(f"GLB buffers[{i}] declares {declared} bytes but holds {have}")
    return declared
