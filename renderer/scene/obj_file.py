"""Wavefront OBJ files, with their MTL material libraries, read into a `ModelFile`.

The file is parsed here, not by trimesh: trimesh copies every vertex of the
file into each `usemtl` group and reads no vertex colours. Its lines are
classified with numpy on the raw bytes (a line's first bytes give its
keyword), the numbers of each kind of line are read in one `np.loadtxt` per
shape (the `v` lines of 3 numbers, the faces of 4 corners written `v/vt`, …),
and only the names of `usemtl` and `mtllib` lines are taken one by one in
Python: a 20 MB file reads in about half a second. Every per-line array is
bounded by check_obj's count of words (and at most _MAX_BLANK_LINES more).

What is read: `v x y z [w]` and `v x y z r g b` (vertex colours; the vertices
without one are white), `vt u [v [w]]`, `vn`, `f` with `v`, `v/vt`, `v//vn`
and `v/vt/vn` corners, negative (relative) indices, polygons of any corner
count (fanned into triangles), trailing-backslash continuations, comments,
`mtllib` and `usemtl`. `o`, `g` and `s` are ignored; `l` and `p` (lines and
points) are not drawn. The faces become one `FilePart` per material, in the
order the file first uses each, their corners de-duplicated per (v, vt, vn).

MTL: `newmtl`, `Ka`, `Kd`, `Ks`, `Ke`, `Ns`, `d`/`Tr`, `illum`, `map_Kd` (with
`-o`/`-s`, applied to the part's texture coordinates, and `-clamp`),
`bump`/`map_Bump` (a height map, with `-bm`), `norm` (a tangent-space normal
map, with `-bm` as its scale) and `map_Ke` (the emission map). What a material asks for that is not drawn
(`map_Ks`, transparency, …) is named in its `left_out`.
"""
from __future__ import annotations

import io
import posixpath
import re
from typing import Optional

import numpy as np

from ..limits import Limits
from . import mesh_checks
from .base import echo
from .model_file import Companions, FileImage, FileMaterial, FilePart, FileTexture, ModelFile
from .types import MAX_MAGNITUDE

_WS = np.zeros(256, dtype=bool)
_WS[[9, 10, 11, 12, 13, 32]] = True
_OTHER, _V, _VT, _VN, _F, _USEMTL, _MTLLIB = range(7)
_SPACE, _SLASH, _HASH = 32, 47, 35
_CHUNK = 1 << 22
# Blank lines cost a byte each but an entry in every per-line array: past this many the file is refused.
_MAX_BLANK_LINES = 1 << 20
# Face corner formats: (numbers a corner, which of v, vt, vn they are).
_FORMATS = {0: (1, "v"), 1: (2, "vt"), 2: (2, "vn"), 3: (3, "vtn")}
_UNDEFINED = "material not defined in the MTL"
# What np.loadtxt reads, to name the word it could not.
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(inf|infinity|nan)", re.IGNORECASE)
_INDEX = re.compile(r"[+-]?\d{1,18}")


def read_obj(raw: bytes, companions: Companions, limits: Limits) -> ModelFile:
    """The OBJ file `raw` as one part per material it uses (its MTL files and images from `companions`): each
    vertices (n, 3) float64, faces (m, 3) int64, normals (n, 3) or None, uvs (n, 2) or None, colors (n, 3) in
    [0, 1] or None, n the part's distinct (v, vt, vn) corners."""
    mesh_checks.check_obj(raw, limits)
    count, words = raw.count(b"\n") + 1, mesh_checks.count_tokens(raw)
    if count > words + _MAX_BLANK_LINES:
        raise ValueError(f"the OBJ file has {count} lines for {words} words: files of over "
                         f"{_MAX_BLANK_LINES} blank lines are refused")
    for key, what in ((b"v ", "vertices"), (b"vt ", "texture coordinates"), (b"vn ", "normals")):
        _check_rows(raw.count(b"\n" + key) + raw.startswith(key), what, limits)    # before the per-line arrays
    text, starts, ends, numbers = _logical_lines(raw)
    kind, kw_at = _classify(text, starts, ends)

    # The statements, in Python (check_obj's bound on words bounds them): mtllib, and usemtl's names.
    libraries = [(int(numbers[i]), text[s + 6:e].decode("utf-8", "replace").strip())
                 for i, s, e in _where(kind == _MTLLIB, kw_at, ends)]
    libraries = [(n, name) for n, name in libraries if name]
    use = np.flatnonzero(kind == _USEMTL)
    ids: dict[bytes, int] = {}
    use_ids = np.array([ids.setdefault(text[s + 6:e].strip(), len(ids))
                        for s, e in zip(kw_at[use].tolist(), ends[use].tolist())], dtype=np.int64)
    names = [n.decode("utf-8", "replace") for n in ids]
    if b"" in ids:                                        # a bare `usemtl`: no material
        use_ids[use_ids == ids[b""]] = -1

    lines = {k: np.flatnonzero(kind == k) for k in (_V, _VT, _VN, _F)}
    for k, what in ((_V, "vertices"), (_VT, "texture coordinates"), (_VN, "normals")):
        _check_rows(len(lines[k]), what, limits)
    if not len(lines[_F]):
        raise ValueError("the OBJ file holds no faces (`f` lines; its points and lines are not drawn)")

    t, slash = _blanked(text, starts, ends, kind, kw_at, words)
    src = _Source(text, t, starts, ends, numbers)
    positions, colors = _vertices(src, lines[_V])
    texcoords = _rows(src, lines[_VT], {1: 1, 2: 2, 3: 2}, "texture coordinate", "u [v [w]]")
    normals = _rows(src, lines[_VN], {3: 3}, "normal", "x y z")
    sizes = (len(positions), len(texcoords), len(normals))
    triples, tri_line, tri_j = _faces(src, lines, slash, limits)

    materials = _Materials(libraries, companions)
    at = np.searchsorted(use, tri_line, side="right") - 1    # the usemtl before each triangle's face
    tri_mat = np.where(at >= 0, use_ids[np.maximum(at, 0)], -1) if len(use) else np.full(len(tri_line), -1)

    order = np.lexsort((tri_j, tri_line))                 # triangles in file order
    mats = tri_mat[order]
    used, first = np.unique(mats, return_index=True)
    used = used[np.argsort(first)]                        # materials in the order the file first uses them
    if len(used) > limits.max_mesh_file_parts:
        raise ValueError(f"the OBJ file's faces use {len(used)} materials, over the limit of "
                         f"{limits.max_mesh_file_parts} parts")
    rank = np.empty(len(names) + 1, dtype=np.int64)
    rank[used] = np.arange(len(used))                     # material -1 (none) is rank[-1]
    order = order[np.argsort(rank[mats], kind="stable")]
    counts = np.bincount(rank[mats], minlength=len(used))
    parts, lo = [], 0
    for m, count in zip(used.tolist(), counts.tolist()):
        corners = triples[order[lo:lo + count]].reshape(-1, 3)
        lo += count
        name = names[m] if m >= 0 else None
        material, transform = materials.get(name) if name is not None else (None, None)
        parts.append(_part(corners, sizes, positions, colors, texcoords, normals, material, transform))
    materials.note_unused()
    return ModelFile(format="obj", parts=parts)


def _check_rows(count: int, what: str, limits: Limits) -> None:
    if count > limits.max_vertices_per_mesh:
        raise ValueError(f"the OBJ file has {count} {what}, over the limit of {limits.max_vertices_per_mesh}")


# ---------------------------------------------------------------- lines

def _logical_lines(raw: bytes):
    """(text, starts (L,), ends (L,), numbers (L,)): the file's lines with continuations joined, where each
    starts and ends (exclusive, before its newline) in `text`, and the line of the file each begins on."""
    # A BOM and the backslash-newline of a continuation become spaces, so that offsets stay those of the file.
    text = b"   " + raw[3:] if raw.startswith(b"\xef\xbb\xbf") else raw
    if b"\\\n" in text or b"\\\r\n" in text:
        text = text.replace(b"\\\r\n", b"   ").replace(b"\\\n", b"  ")
    newlines = np.flatnonzero(np.frombuffer(text, np.uint8) == 10)
    starts = np.concatenate(([0], newlines + 1))
    ends = np.concatenate((newlines, [len(text)]))
    ours = newlines if text is raw else np.flatnonzero(np.frombuffer(raw, np.uint8) == 10)
    return text, starts, ends, np.searchsorted(ours, starts) + 1


def _classify(text: bytes, starts: np.ndarray, ends: np.ndarray):
    """Each line's kind (_V, _VT, _VN, _F, _USEMTL, _MTLLIB or _OTHER: comments, blank lines, statements not
    read) from the first bytes of its first word, and where that word starts (L,)."""
    buf = np.frombuffer(text, np.uint8)
    word = _word_starts(buf)
    at = np.searchsorted(word, starts)
    kw_at = word[np.minimum(at, len(word) - 1)] if len(word) else starts.copy()
    has = (at < len(word)) & (kw_at < ends)
    kw_at = np.where(has, kw_at, starts)
    c = [_byte(buf, kw_at + k, 10) for k in range(7)]    # past the end reads as a newline
    kind = np.zeros(len(starts), dtype=np.int8)
    v = has & (c[0] == ord("v"))
    kind[v & _WS[c[1]]] = _V
    kind[v & (c[1] == ord("t")) & _WS[c[2]]] = _VT
    kind[v & (c[1] == ord("n")) & _WS[c[2]]] = _VN
    kind[has & (c[0] == ord("f")) & _WS[c[1]]] = _F
    for name, code in ((b"usemtl", _USEMTL), (b"mtllib", _MTLLIB)):
        match = has & _WS[c[6]]
        for k, ch in enumerate(name):
            match &= c[k] == ch
        kind[match] = code
    return kind, kw_at


def _word_starts(buf: np.ndarray) -> np.ndarray:
    """Where each whitespace-separated word of buf starts (sorted)."""
    ws = _WS[buf]
    word = np.flatnonzero(ws[:-1] > ws[1:]) + 1
    return np.concatenate(([0], word)) if len(ws) and not ws[0] else word


def _where(mask: np.ndarray, at: np.ndarray, ends: np.ndarray):
    rows = np.flatnonzero(mask)
    return zip(rows.tolist(), at[rows].tolist(), ends[rows].tolist())


def _find(t: np.ndarray, value: int, starts: np.ndarray, keep: np.ndarray, first: bool = False,
          most: Optional[int] = None) -> np.ndarray:
    """The sorted positions of `value` in t on the lines where keep (L,) holds, or only the first on each
    line, looked for 4 MiB at a time and refused past `most`: a line of one byte repeated must not make an
    array of every position."""
    found, last, count = [], -1, 0
    for lo in range(0, len(t), _CHUNK):
        at = np.flatnonzero(t[lo:lo + _CHUNK] == value) + lo
        if not len(at):
            continue
        line = np.searchsorted(starts, at, side="right") - 1
        at, line = at[keep[line]], line[keep[line]]
        if first and len(at):
            new = np.concatenate(([line[0] != last], line[1:] != line[:-1]))
            at, last = at[new], line[-1]
        count += len(at)
        if most is not None and count > most:
            raise ValueError(f"the OBJ file's faces hold over {most} slashes, more than two a corner")
        found.append(at)
    return np.concatenate(found) if found else np.zeros(0, dtype=np.int64)


def _byte(buf: np.ndarray, at: np.ndarray, past: int) -> np.ndarray:
    """buf[at], and `past` where at is past the end."""
    if not len(buf):
        return np.full(len(at), past, dtype=np.uint8)
    return np.where(at < len(buf), buf[np.minimum(at, len(buf) - 1)], past).astype(np.uint8)


def _per_line(positions: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """How many of the sorted byte positions fall in each line (L,)."""
    return np.diff(np.searchsorted(positions, starts), append=len(positions))


def _blanked(text: bytes, starts, ends, kind, kw_at, words: int):
    """The bytes with, on the numeric lines, the keyword and any trailing `# comment` made spaces, and on the
    face lines the empty trailing fields of a corner (`1//`, `1/`) too, so that what is left of those lines
    is numbers and slashes; and the sorted positions of the slashes left."""
    t = np.frombuffer(text, np.uint8).copy()
    numeric = (kind >= _V) & (kind <= _F)
    t[kw_at[numeric]] = _SPACE
    two = (kind == _VT) | (kind == _VN)
    t[kw_at[two] + 1] = _SPACE
    hashes = _find(t, _HASH, starts, numeric, first=True)
    if len(hashes):
        line = np.unique(np.searchsorted(starts, hashes, side="right") - 1)
        for p, e in zip(hashes.tolist(), ends[line].tolist()):
            t[p:e] = _SPACE
    # A corner holds two slashes at most, and the faces' corners are fewer than the file's words.
    slash = _find(t, _SLASH, starts, kind == _F, most=2 * words)
    after, after2 = _byte(t, slash + 1, _SPACE), _byte(t, slash + 2, _SPACE)
    empty = _WS[after] | ((after == _SLASH) & _WS[after2])     # both slashes of `1//`, the one of `1/`
    if empty.any():
        t[slash[empty]] = _SPACE
        slash = slash[~empty]
    return t, slash


class _Source:
    """The file's lines, as written and with only their numbers left, for reading and for messages."""

    def __init__(self, text: bytes, blank: np.ndarray, starts, ends, numbers):
        self.text, self.blank, self.starts, self.ends, self.numbers = text, blank, starts, ends, numbers
        self.values = blank.tobytes()
        # Numbers (and slash-joined corners) each line holds.
        self.tokens = _per_line(_word_starts(blank), starts)

    def line(self, i: int) -> str:
        return self.text[self.starts[i]:self.ends[i]].decode("utf-8", "replace").strip()

    def where(self, i: int) -> str:
        return f"the OBJ file's line {int(self.numbers[i])}"

    def read(self, rows: np.ndarray, dtype, columns: int, values: Optional[bytes] = None) -> np.ndarray:
        """(len(rows), columns) numbers of those lines (in `values`, by default the blanked text); a line that
        does not parse raises naming it."""
        blank = self.values if values is None else values
        # One slice per run of consecutive lines (a file's v lines mostly come in one run).
        cut = np.flatnonzero(np.diff(rows) != 1)
        first, last = rows[np.concatenate(([0], cut + 1))], rows[np.append(cut, len(rows) - 1)]
        joined = b"\n".join([blank[s:e] for s, e in zip(self.starts[first].tolist(), self.ends[last].tolist())])
        try:
            out = np.loadtxt(io.BytesIO(joined), dtype=dtype, comments=None, ndmin=2)
        except ValueError:
            out = None
        if out is None or out.shape != (len(rows), columns):
            self._first_bad(rows, dtype, columns)
        return out

    def _first_bad(self, rows, dtype, columns):
        """Raise naming the first of those lines with a word that is not a number (an index, for faces)."""
        index = dtype != np.float64
        form, what = (_INDEX, "an index") if index else (_NUMBER, "a number")
        for i in rows.tolist():
            for w in self.line(i).split("#")[0].split()[1:]:
                if not all(form.fullmatch(p) for p in (w.split("/") if index else [w]) if p):
                    raise ValueError(f"{self.where(i)}: {echo(w)} is not {what}")
        i = int(rows[0])
        raise ValueError(f"{self.where(i)} and the lines like it could not be read as {columns} numbers each")

    def check_finite(self, values: np.ndarray, rows: np.ndarray, what: str) -> None:
        if values.size and not np.abs(values).max() <= MAX_MAGNITUDE:   # NaN compares false: refused too
            bad = ~(np.abs(values) <= MAX_MAGNITUDE).all(axis=1)
            raise ValueError(f"{self.where(int(rows[np.argmax(bad)]))}: the {what}'s numbers must be finite and "
                             f"of magnitude at most {MAX_MAGNITUDE:g}")


# ---------------------------------------------------------------- vertices and faces

def _groups(values: np.ndarray):
    """(value, indices where it occurs) for each distinct value, indices in order."""
    uniq, inverse = np.unique(values, return_inverse=True)
    order = np.argsort(inverse, kind="stable")
    bounds = np.cumsum(np.bincount(inverse, minlength=len(uniq)))[:-1]
    return zip(uniq.tolist(), np.split(order, bounds))


def _vertices(src: _Source, rows: np.ndarray):
    """positions (n, 3) float64 and colours (n, 3) in [0, 1] or None (white where a vertex has none)."""
    positions = np.zeros((len(rows), 3))
    colors = None
    for count, at in _groups(src.tokens[rows]) if len(rows) else ():
        if count not in (3, 4, 6):
            raise ValueError(f"{src.where(int(rows[at[0]]))}: a vertex is `v x y z`, `v x y z w` or "
                             f"`v x y z r g b` (this one has {count} numbers)")
        data = src.read(rows[at], np.float64, count)
        src.check_finite(data, rows[at], "vertex")
        positions[at] = data[:, :3]     # w, the weight of rational curves, does not move a polygon's vertex
        if count == 6:
            if colors is None:
                colors = np.ones((len(rows), 3))
            colors[at] = np.clip(data[:, 3:], 0.0, 1.0)
    return positions, colors


def _rows(src: _Source, rows: np.ndarray, shapes: dict[int, int], what: str, form: str) -> np.ndarray:
    """The (n, 2 or 3) numbers of the vt or vn lines; shapes: numbers a line may hold → of them kept."""
    width = max(shapes.values())
    out = np.zeros((len(rows), width))
    for count, at in _groups(src.tokens[rows]) if len(rows) else ():
        if count not in shapes:
            raise ValueError(f"{src.where(int(rows[at[0]]))}: a {what} is `{form}` (this one has {count} numbers)")
        data = src.read(rows[at], np.float64, count)
        src.check_finite(data, rows[at], what)
        out[at, :shapes[count]] = data[:, :shapes[count]]
    return out


def _faces(src: _Source, lines: dict, slash: np.ndarray, limits: Limits):
    """Every face fanned into triangles: triples (T, 3, 3) int64 (corner → 0-based v, vt, vn, -1 where absent),
    the line index (T,) of the face each comes from and its place (T,) in that face's fan."""
    rows = lines[_F]
    t, starts = src.blank, src.starts
    corners = src.tokens[rows]
    # Slashes per face line (and doubled ones) tell its corners' format, checked to be the same for all.
    double = slash[:-1][np.diff(slash) == 1]           # a slash that another follows
    nslash = _per_line(slash, starts)[rows]
    ndouble = _per_line(double, starts)[rows]
    fmt = np.full(len(rows), -1)
    fmt[nslash == 0] = 0
    fmt[(nslash == corners) & (ndouble == 0)] = 1
    fmt[(nslash == 2 * corners) & (ndouble == corners)] = 2
    fmt[(nslash == 2 * corners) & (ndouble == 0)] = 3
    bad = (fmt < 0) | (corners < 3)
    if bad.any():
        i = int(rows[np.argmax(bad)])
        k = int(corners[np.argmax(bad)])
        why = f"a face needs at least 3 corners (this one has {k})" if k < 3 else \
            "a face's corners must all be written alike: v, v/vt, v//vn or v/vt/vn"
        raise ValueError(f"{src.where(i)}: {why}")
    triangles = int((corners - 2).sum())
    if triangles > limits.max_triangles_per_mesh:
        raise ValueError(f"the OBJ file's faces make {triangles} triangles, over the limit of "
                         f"{limits.max_triangles_per_mesh}")
    numbers = t.copy()
    numbers[slash] = _SPACE
    numbers = numbers.tobytes()
    before = {key: np.searchsorted(lines[k], rows) for key, k in (("v", _V), ("vt", _VT), ("vn", _VN))}
    out_triples, out_line, out_j, errors = [], [], [], []
    for key, at in _groups(corners * 4 + fmt):
        k, f = divmod(key, 4)
        per, parts = _FORMATS[f]
        face_rows = rows[at]
        data = src.read(face_rows, np.int64, k * per, numbers).reshape(len(at), k, per)
        comps = {"v": data[:, :, 0], "vt": None, "vn": None}
        if parts == "vt":
            comps["vt"] = data[:, :, 1]
        elif parts == "vn":
            comps["vn"] = data[:, :, 1]
        elif parts == "vtn":
            comps["vt"], comps["vn"] = data[:, :, 1], data[:, :, 2]
        triple = np.full((len(at), k, 3), -1, dtype=np.int64)
        for c, name in enumerate(("v", "vt", "vn")):
            if comps[name] is not None:
                resolved, error = _resolve(comps[name], before[name][at], face_rows, name, src)
                triple[:, :, c] = resolved
                if error:
                    errors.append(error)
        fan = np.stack([np.zeros(k - 2, dtype=np.int64), np.arange(1, k - 1), np.arange(2, k)], axis=1)
        out_triples.append(triple[:, fan].reshape(-1, 3, 3))
        out_line.append(np.repeat(face_rows, k - 2))
        out_j.append(np.tile(np.arange(k - 2), len(at)))
    if errors:
        raise ValueError(min(errors)[1])
    return np.concatenate(out_triples), np.concatenate(out_line), np.concatenate(out_j)


_INDEXED = {"v": "vertex", "vt": "texture coordinate", "vn": "normal"}
_PLURAL = {"v": "vertices", "vt": "texture coordinates", "vn": "normals"}


def _resolve(idx: np.ndarray, before: np.ndarray, face_rows: np.ndarray, name: str, src: _Source):
    """0-based indices (n, k) of OBJ's 1-based or negative (relative) ones, and the first bad one's message."""
    have = before[:, None]
    out = np.where(idx < 0, idx + have, idx - 1)
    bad = (out < 0) | (out >= have) | (idx == 0)
    if not bad.any():
        return out, None
    row = int(np.argmax(bad.any(axis=1)))
    corner = int(np.argmax(bad[row]))
    i, n, count = int(face_rows[row]), int(idx[row, corner]), int(before[row])
    what = _INDEXED[name]
    why = "OBJ counts from 1" if n == 0 else \
        f"but only {count} come before it" if count != 1 else "but only 1 comes before it"
    if count == 0 and n != 0:
        why = f"but no {_PLURAL[name]} come before it"
    return out, ((i, corner), f"{src.where(i)}: face corner {corner + 1} names {what} {n}, {why}")


def _compact(corners: np.ndarray, sizes: tuple[int, int, int]):
    """The distinct (v, vt, vn) rows of corners (c, 3), in the order they first occur, and each corner's row."""
    nv, nvt, nvn = sizes
    if (nv + 1) * (nvt + 1) * (nvn + 1) < 1 << 62:        # one int64 key a triple
        key = (corners[:, 0] * (nvt + 1) + corners[:, 1] + 1) * (nvn + 1) + corners[:, 2] + 1
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    else:
        _, first, inverse = np.unique(corners, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return corners[first[order]], rank[inverse.reshape(-1)]


def _part(corners, sizes, positions, colors, texcoords, normals, material, transform) -> FilePart:
    rows, inverse = _compact(corners, sizes)
    v, vt, vn = rows[:, 0], rows[:, 1], rows[:, 2]
    uvs = None
    if (vt >= 0).any():                                  # corners without one get (0, 0), as three.js does
        uvs = texcoords[vt] if (vt >= 0).all() else np.where((vt >= 0)[:, None], texcoords[np.maximum(vt, 0)], 0.0)
        if transform is not None:
            uvs = transform[:2] + transform[2:] * uvs
    part_colors = None
    if colors is not None:
        part_colors = colors[v]
        if (part_colors == 1.0).all():                   # all white: as good as none
            part_colors = None
    return FilePart(vertices=positions[v], faces=inverse.reshape(-1, 3),
                    normals=normals[vn] if (vn >= 0).all() else None, uvs=uvs, colors=part_colors,
                    material=material, name=material.name if material is not None else "")


# ---------------------------------------------------------------- MTL

_MAP_OPTIONS = {"-blendu": 1, "-blendv": 1, "-boost": 1, "-cc": 1, "-clamp": 1, "-imfchan": 1, "-mm": 2,
                "-texres": 1, "-type": 1, "-bm": 1, "-o": 3, "-s": 3, "-t": 3}
_NUMERIC_OPTIONS = ("-boost", "-mm", "-bm", "-o", "-s", "-t")
_BUMPS = ("bump", "map_bump")
_NOT_DRAWN_MAPS = ("disp", "decal", "refl")


def file_image(raw: bytes, name: str, what: str) -> FileImage:
    """A companion image, checked by its first bytes to be PNG, JPEG or WebP."""
    if raw[:8] == b"\x89PNG\r\n\x1a\n" or raw[:3] == b"\xff\xd8\xff" or (raw[:4] == b"RIFF" and raw[8:12] == b"WEBP"):
        return FileImage(raw, name)
    raise ValueError(f"{what} names the file {echo(name)}, which is not a PNG, JPEG or WebP image")


class _Materials:
    """The materials of the OBJ's MTL files, made into FileMaterials (and their images read) when first used."""

    def __init__(self, libraries: list[tuple[int, str]], companions: Companions):
        self.companions = companions
        self.specs: dict[str, dict] = {}
        self.made: dict[str, tuple[FileMaterial, Optional[np.ndarray]]] = {}
        self.images: dict[str, FileImage] = {}
        read: set[str] = set()
        for number, rest in libraries:
            for name, raw in _libraries(rest, number, companions):
                if name not in read:
                    read.add(name)
                    self.specs.update(_parse_mtl(raw, name))

    def get(self, name: str) -> tuple[FileMaterial, Optional[np.ndarray]]:
        """(material, uv transform (o_u, o_v, s_u, s_v) or None) of a usemtl name."""
        if name not in self.made:
            spec = self.specs.get(name)
            self.made[name] = (FileMaterial(name, left_out=(_UNDEFINED,)), None) if spec is None else \
                self._make(name, spec)
        return self.made[name]

    def note_unused(self) -> None:
        """Mark as used the images that the materials no face uses name, where the request holds them: the
        file names them (the caller refuses companions a file never names), but an absent one is no error."""
        for name, spec in self.specs.items():
            if name not in self.made:
                for key in ("map_kd", "bump", "norm", "map_ke"):
                    if key in spec:
                        _, written, folder = spec[key]
                        try:
                            self.companions.get(posixpath.join(folder, written.replace("\\", "/")), "")
                        except ValueError:
                            pass

    def _image(self, folder: str, written: str, what: str) -> FileImage:
        path = posixpath.join(folder, written.replace("\\", "/"))
        if path not in self.images:
            self.images[path] = file_image(self.companions.get(path, what), written, what)
        return self.images[path]

    def _make(self, name: str, spec: dict):
        kd = spec.get("kd", (0.8, 0.8, 0.8))
        ks = (0.0, 0.0, 0.0) if spec.get("illum") in (0, 1) else spec.get("ks", (0.0, 0.0, 0.0))
        left = list(spec["left_out"])
        d = spec.get("d")
        if d is None and "tr" in spec:
            # Tr is 1 - d; but MeshLab and others write `Tr 1` for opaque, and an invisible material is no
            # one's intent, so a Tr of 1 reads as opaque.
            d = 1.0 - spec["tr"] if spec["tr"] < 1.0 else 1.0
        # d below 1 is a blended material of that opacity (map_Kd's own alpha is no part of MTL's d).
        blended = d is not None and d < 1.0
        texture, bump, transform = None, None, None
        if "map_kd" in spec:
            opts, written, folder = spec["map_kd"]
            texture = FileTexture(self._image(folder, written, f"material {echo(name)} (map_Kd)"),
                                  wrap="clamp" if opts.get("-clamp") == ["on"] else "repeat")
            transform = _transform(opts)
        maps = {}
        for key, label in (("bump", "bump"), ("norm", "norm"), ("map_ke", "map_Ke")):
            if key not in spec:
                continue
            opts, written, folder = spec[key]
            tex = FileTexture(self._image(folder, written, f"material {echo(name)} ({label})"),
                              wrap="clamp" if opts.get("-clamp") == ["on"] else "repeat")
            maps[key] = tex if key == "map_ke" else (tex, opts["-bm"][0] if "-bm" in opts else 1.0)
            own = _transform(opts)
            if transform is None:
                transform = own
            elif own is not None and not np.array_equal(own, transform):
                left.append(f"{label} -o/-s (unlike map_Kd's)")   # one set of texture coordinates serves all
        return FileMaterial(
            name, ambient=spec.get("ka", tuple(0.2 * c for c in kd)), diffuse=kd, specular=ks,
            shininess=max(spec.get("ns", 32.0), 0.0), emission=spec.get("ke", (0.0, 0.0, 0.0)),
            texture=texture, bump=maps.get("bump"), normal_map=maps.get("norm"), emission_map=maps.get("map_ke"),
            alpha_mode="BLEND" if blended else "OPAQUE", opacity=max(float(d), 0.0) if blended else 1.0,
            texture_alpha=False,
            left_out=tuple(dict.fromkeys(left))), transform


def _transform(opts: dict) -> Optional[np.ndarray]:
    """A map's -o and -s as (o_u, o_v, s_u, s_v): its texture is sampled at (o_u + s_u·u, o_v + s_v·v)."""
    if "-o" not in opts and "-s" not in opts:
        return None
    o = (opts.get("-o", []) + [0.0, 0.0])[:2]
    s = (opts.get("-s", []) + [1.0, 1.0])[:2]
    return np.array(o + s, dtype=np.float64)


def _libraries(rest: str, number: int, companions: Companions) -> list[tuple[str, bytes]]:
    """The MTL files an mtllib line names: several names split at spaces, or one name that holds spaces."""
    what = f"the OBJ file's mtllib (line {number})"
    names = rest.split()
    if len(names) > 1:
        try:
            return [(n, companions.get(n, what)) for n in names]
        except ValueError as split_error:
            try:
                return [(rest, companions.get(rest, what))]
            except ValueError:
                if all(n.lower().endswith(".mtl") for n in names):
                    raise split_error from None
                raise
    return [(rest, companions.get(rest, what))]


def _parse_mtl(raw: bytes, file: str) -> dict[str, dict]:
    """name → spec: the MTL statements of each material that this reader uses, numbers checked."""
    folder = posixpath.dirname(file.replace("\\", "/"))
    specs: dict[str, dict] = {}
    spec: Optional[dict] = None
    text = raw.decode("utf-8", "replace").replace("\\\r\n", " ").replace("\\\n", " ")
    for number, line in enumerate(text.splitlines(), 1):
        words = line.split(None, 1)
        if not words or words[0].startswith("#"):
            continue
        key, rest = words[0].lower(), (words[1].strip() if len(words) > 1 else "")
        where = f"line {number} of the MTL file {echo(file)}"
        if key == "newmtl":
            spec = specs[rest] = {"left_out": []}
            continue
        if spec is None:
            continue
        if key in ("ka", "kd", "ks", "ke"):
            values = rest.split()
            if values and values[0].lower() in ("spectral", "xyz"):
                spec["left_out"].append(f"{words[0]} {values[0].lower()}")
                continue
            if len(values) not in (1, 3):
                raise ValueError(f"{where}: {words[0]} needs 1 or 3 numbers")
            rgb = [_number(v, where) for v in values]
            spec[key] = tuple(rgb * 3 if len(rgb) == 1 else rgb)
        elif key in ("ns", "d", "tr", "illum"):
            values = [v for v in rest.split() if v.lower() != "-halo"]
            if not values:
                raise ValueError(f"{where}: {words[0]} needs a number")
            spec[key] = _number(values[0], where)
        elif key in ("map_kd", "norm", "map_ke") or key in _BUMPS:
            opts, written = _map_statement(rest, where)
            spec["bump" if key in _BUMPS else key] = (opts, written, folder)
        elif key.startswith("map_") or key in _NOT_DRAWN_MAPS:
            spec["left_out"].append(words[0])
    return specs


def _number(word: str, where: str) -> float:
    try:
        x = float(word)
    except ValueError:
        raise ValueError(f"{where}: {echo(word)} is not a number") from None
    if not abs(x) <= MAX_MAGNITUDE:
        raise ValueError(f"{where}: numbers must be finite and of magnitude at most {MAX_MAGNITUDE:g}")
    return x


def _map_statement(rest: str, where: str) -> tuple[dict, str]:
    """A map statement's options and file name: `-o 0.5 0.5 -clamp on my file.png` →
    ({'-o': [0.5, 0.5], '-clamp': ['on']}, 'my file.png'). Options come first; the name is the rest."""
    words = list(re.finditer(r"\S+", rest))
    opts: dict[str, list] = {}
    i = 0
    while i < len(words) and words[i].group().lower() in _MAP_OPTIONS:
        key = words[i].group().lower()
        most, args = _MAP_OPTIONS[key], []
        i += 1
        while i < len(words) and len(args) < most:
            word = words[i].group()
            if key in _NUMERIC_OPTIONS:
                try:
                    float(word)
                except ValueError:
                    break                       # -o, -s and -t take 1 to 3 numbers
                args.append(_number(word, where))
            else:
                args.append(word.lower())
            i += 1
        if not args or (key not in ("-o", "-s", "-t") and len(args) < most):
            raise ValueError(f"{where}: the option {key} needs {most} value{'s' * (most > 1)}")
        opts[key] = args
    if i >= len(words):
        raise ValueError(f"{where}: the statement names no file")
    return opts, rest[words[i].start():].strip()
