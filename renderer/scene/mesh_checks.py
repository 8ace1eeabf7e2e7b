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
glTF and GLB files bound their own layout as they are read
(renderer/scene/gltf_file.py). Each check raises ValueError with a message
naming what passes which bound.
"""
from __future__ import annotations

import struct

import numpy as np

from ..limits import Limits
from .base import echo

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
