"""PLY and STL files read into a `ModelFile`, parsed by trimesh after the checks of `mesh_checks`.

trimesh parses the bytes (from memory, with no resolver and no materials, so
it never reads a file); this module takes the PLY's elements as the file
declares them (`metadata["_ply_raw"]`), not trimesh's mesh, because trimesh
computes normals the file does not have and moves vertices for per-face
texture coordinates, and drops colours it cannot align. So, from the header
read here: normals only where it declares `nx`, colours from `red`/`green`/
`blue` (8-bit → /255, floats as they are, alpha dropped), texture
coordinates from s/t, u/v or texture_u/texture_v (or a face's `texcoord`
list, corners then split per coordinate), and a `comment TextureFile name`
as the part's texture, read from the companions.

An STL gives triangles only: vertices as stored (three a facet), no normals
(`faceted`: the renderer draws it flat), no material; an ASCII file of
several `solid`s gives one part each.
"""
from __future__ import annotations

import io
import re

import numpy as np

from ..limits import Limits
from . import mesh_checks
from .base import echo
from .model_file import Companions, FileMaterial, FilePart, FileTexture, ModelFile
from .obj_file import file_image
from .types import check_finite_rows

_HEADER_MAX = 1 << 16
_TEXTURE_FILE = re.compile(rb"texturefile", re.IGNORECASE)
_UV_NAMES = (("s", "t"), ("u", "v"), ("texture_u", "texture_v"), ("texture_s", "texture_t"))
_FACE_LISTS = ("vertex_indices", "vertex_index")


def _damaged(name: str) -> ValueError:
    return ValueError(f"mesh data could not be read as {name}: the file is damaged or not {name}")


def _load(raw: bytes, fmt: str):
    import trimesh

    try:
        return trimesh.load(io.BytesIO(raw), file_type=fmt, process=False, maintain_order=True,
                            resolver=None, skip_materials=True)
    except Exception:  # trimesh raises many types on corrupt input; its messages name its internals
        raise _damaged(fmt.upper()) from None


# ---------------------------------------------------------------- PLY

def _ply_header(raw: bytes) -> tuple[dict[str, tuple[int, list[str]]], list[str]]:
    """(element → (count, its property names), the TextureFile comments' names) of a header check_ply passed."""
    end = raw.find(b"end_header", 0, _HEADER_MAX)
    elements: dict[str, tuple[int, list[str]]] = {}
    textures, current = [], None
    for line in raw[:end].decode("utf-8", "replace").splitlines()[2:]:
        words = line.split()
        if len(words) >= 2 and words[0] == "comment" and words[1].lower() == "texturefile":
            textures.append(line.split(None, 2)[2].strip() if len(words) > 2 else "")
        elif words and words[0] == "element":
            current = elements.setdefault(words[1], (int(words[2]), []))[1]
        elif words and words[0] == "property" and current is not None:
            current.append(words[-1])
    return elements, textures


def _column(data, name: str, scalar: bool = True) -> np.ndarray:
    """A property of an element as trimesh read it: (n,) for a scalar, (n, k) or (n,) of arrays for a list."""
    col = data[name]
    if isinstance(data, np.ndarray) and col.dtype.names:     # a list in a structured array: (count, items)
        col = col["f1"]
    col = np.asarray(col)
    if scalar:
        return col.reshape(len(col))
    return col if col.dtype == object or col.ndim == 2 else col.reshape(len(col), -1)


def _fan(polys: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Polygons (m, k) or (m,) of index arrays fanned into triangles: (T, 3) indices, the polygon (T,) each
    comes from and the corner (T, 3) of that polygon each index is."""
    if polys.dtype == object:
        sizes = np.fromiter((len(p) for p in polys), dtype=np.int64, count=len(polys))
        groups = [(k, np.flatnonzero(sizes == k)) for k in np.unique(sizes).tolist()]
        rows = {k: np.stack([np.asarray(p, dtype=np.int64) for p in polys[at]]) if len(at) else None
                for k, at in groups}
    else:
        groups = [(polys.shape[1], np.arange(len(polys)))]
        rows = {polys.shape[1]: polys.astype(np.int64)}
    tris, owner, corner = [], [], []
    for k, at in groups:
        if k < 3:
            raise ValueError(f"the PLY file's face {int(at[0])} has {k} corner{'s' * (k != 1)}: a face needs at least 3")
        fan = np.stack([np.zeros(k - 2, dtype=np.int64), np.arange(1, k - 1), np.arange(2, k)], axis=1)
        tris.append(rows[k][:, fan].reshape(-1, 3))
        owner.append(np.repeat(at, k - 2))
        corner.append(np.tile(fan, (len(at), 1)))
    order = np.argsort(np.concatenate(owner), kind="stable")   # back to file order
    return np.concatenate(tris)[order], np.concatenate(owner)[order], np.concatenate(corner)[order]


def _colors(data, names: list[str]):
    for r, g, b in (("red", "green", "blue"), ("diffuse_red", "diffuse_green", "diffuse_blue")):
        if all(n in names for n in (r, g, b)):
            cols = [_column(data, n) for n in (r, g, b)]
            out = np.stack(cols, axis=1).astype(np.float64)
            kind = cols[0].dtype
            if np.issubdtype(kind, np.integer):
                out /= float(np.iinfo(kind).max)
            return np.clip(out, 0.0, 1.0)
    return None


def read_ply(raw: bytes, companions: Companions, limits: Limits) -> ModelFile:
    """The PLY file `raw` as one part: vertices (n, 3), faces (m, 3) fanned from its polygons, and its normals,
    colours and texture coordinates where it declares them; its TextureFile image comes from `companions`."""
    try:
        return _read_ply(raw, companions, limits)
    except (IndexError, KeyError, TypeError, AttributeError):
        # Elements trimesh read in a shape this reader does not take (a list where a number should be, …).
        raise _damaged("PLY") from None


def _read_ply(raw: bytes, companions: Companions, limits: Limits) -> ModelFile:
    mesh_checks.check_ply(raw, limits)
    elements, textures = _ply_header(raw)
    material = None
    if textures:      # the image first: a file whose companion is missing is refused before it is parsed
        name = textures[0]
        what = "the PLY file's TextureFile comment"
        image = file_image(companions.get(name, what), name, what)
        left = ("TextureFile images after the first",) if len(set(textures)) > 1 else ()
        material = FileMaterial(name="ply", texture=FileTexture(image), left_out=left)
    count, vnames = elements.get("vertex", (0, []))
    fnames = elements.get("face", (0, []))[1]
    if count > limits.max_vertices_per_mesh:
        raise ValueError(f"the PLY file declares {count} vertices, over the limit of {limits.max_vertices_per_mesh}")
    loaded = _load(raw, "ply")
    raw_elements = getattr(loaded, "metadata", {}).get("_ply_raw")
    if not raw_elements or "vertex" not in raw_elements or not raw_elements["vertex"]["length"]:
        raise ValueError("the PLY file holds no vertices")
    face = raw_elements.get("face")
    lists = [n for n in _FACE_LISTS if n in fnames]
    if face is None or not face["length"] or not lists:
        raise ValueError("the PLY file holds no faces (points alone are not drawn)")
    vdata, fdata = raw_elements["vertex"]["data"], face["data"]

    vertices = np.stack([_column(vdata, n) for n in "xyz"], axis=1).astype(np.float64)
    check_finite_rows(vertices, "the PLY file's vertices")
    tris, owner, corner = _fan(_column(fdata, lists[0], scalar=False))
    bad = (tris < 0) | (tris >= len(vertices))
    if bad.any():
        t = int(np.argmax(bad.any(axis=1)))
        raise ValueError(f"the PLY file's face {int(owner[t])} names vertex {int(tris[t][bad[t]][0])}, "
                         f"but the file has {len(vertices)} vertices (counted from 0)")
    if len(tris) > limits.max_triangles_per_mesh:
        raise ValueError(f"the PLY file's faces make {len(tris)} triangles, over the limit of "
                         f"{limits.max_triangles_per_mesh}")
    normals = None
    if all(n in vnames for n in ("nx", "ny", "nz")):
        normals = np.stack([_column(vdata, n) for n in ("nx", "ny", "nz")], axis=1).astype(np.float64)
        check_finite_rows(normals, "the PLY file's normals")
    colors = _colors(vdata, vnames)
    uvs = next((np.stack([_column(vdata, a), _column(vdata, b)], axis=1).astype(np.float64)
                for a, b in _UV_NAMES if a in vnames and b in vnames), None)
    if "texcoord" in fnames:
        # Coordinates per face corner: a vertex becomes one per distinct (vertex, coordinate) it is drawn with.
        per_face = _column(fdata, "texcoord", scalar=False)
        if per_face.dtype == object or per_face.ndim != 2 or per_face.shape[1] % 2:
            raise ValueError("the PLY file's texcoord lists must hold two numbers for each corner of their face")
        corners_uv = per_face.astype(np.float64).reshape(len(per_face), -1, 2)
        if corners_uv.shape[1] <= int(corner.max()):
            raise ValueError("the PLY file's texcoord lists must hold two numbers for each corner of their face")
        uv = corners_uv[owner[:, None], corner].reshape(-1, 2)
        check_finite_rows(uv, "the PLY file's texture coordinates")
        keys = np.concatenate([tris.reshape(-1, 1).astype(np.float64), uv], axis=1)
        _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        order = np.argsort(first)                       # the new vertices in the order they are first used
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        source = tris.reshape(-1)[first[order]]
        vertices, uvs = vertices[source], uv[first[order]]
        normals = normals[source] if normals is not None else None
        colors = colors[source] if colors is not None else None
        tris = rank[inverse.reshape(-1)].reshape(-1, 3)
    elif uvs is not None:
        check_finite_rows(uvs, "the PLY file's texture coordinates")
    part = FilePart(vertices=vertices, faces=tris, normals=normals, uvs=uvs, colors=colors, material=material)
    return ModelFile(format="ply", parts=[part])


# ---------------------------------------------------------------- STL

def read_stl(raw: bytes, limits: Limits) -> ModelFile:
    """The STL file `raw`: one part a solid, vertices (3m, 3) as stored, faces (m, 3) = arange, faceted."""
    import trimesh

    mesh_checks.check_stl(raw, limits)
    loaded = _load(raw, "stl")
    if isinstance(loaded, trimesh.Scene):
        meshes = [(str(name), g) for name, g in loaded.geometry.items() if isinstance(g, trimesh.Trimesh)]
    elif isinstance(loaded, trimesh.Trimesh):
        meshes = [("", loaded)]
    else:
        meshes = []
    parts = []
    for name, mesh in meshes:
        faces = np.asarray(mesh.faces, dtype=np.int64)
        if not len(faces):
            continue
        # trimesh merges an ASCII file's equal vertices; a facet's three are the file's, in its order.
        vertices = np.asarray(mesh.vertices, dtype=np.float64)[faces].reshape(-1, 3)
        check_finite_rows(vertices, f"the STL file's vertices{f' (solid {echo(name)})' if name else ''}")
        parts.append(FilePart(vertices=vertices, faces=np.arange(len(vertices), dtype=np.int64).reshape(-1, 3),
                              name=name, faceted=True))
    if not parts:
        raise ValueError("the STL file holds no triangles")
    return ModelFile(format="stl", parts=parts)
