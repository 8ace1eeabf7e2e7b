"""Mesh files (OBJ, PLY, STL, GLB) decoded from bytes with trimesh.

Files are loaded from memory with no resolver, so a file can never make the
service read another path (a GLB or OBJ naming `../x` fails to load). The
face count of a binary STL is checked against its byte length before
trimesh allocates anything.
"""
from __future__ import annotations

import io
import json
import struct
from typing import Optional

import numpy as np

from ..limits import get_limits
from .texture import decode_base64_payload

_MIME_FORMATS = {
    "model/obj": "obj", "text/plain": None, "model/stl": "stl", "application/sla": "stl",
    "model/x.stl-binary": "stl", "model/gltf-binary": "glb", "application/ply": "ply", "model/ply": "ply",
    "text/x-obj": "obj", "application/octet-stream": None,
}


def _sniff(raw: bytes) -> Optional[str]:
    if raw[:4] == b"glTF":
        return "glb"
    if raw[:3] == b"ply":
        return "ply"
    if len(raw) >= 84 and 84 + 50 * struct.unpack("<I", raw[80:84])[0] == len(raw):
        return "stl"
    head = raw[:512].lstrip()
    if head[:5].lower() == b"solid":
        return "stl"
    if any(line.strip().startswith((b"v ", b"f ", b"o ", b"vn ", b"vt ")) for line in head.splitlines()):
        return "obj"
    return None


def _check_stl(raw: bytes, max_triangles: int) -> None:
    if raw[:512].lstrip()[:5].lower() == b"solid" and b"facet" in raw[:4096]:
        return  # ASCII STL: trimesh counts what it parses
    if len(raw) < 84:
        raise ValueError("STL data is too short for a binary STL header")
    n = struct.unpack("<I", raw[80:84])[0]
    if n > max_triangles:
        raise ValueError(f"STL header claims {n} triangles, over the limit of {max_triangles}")
    if 84 + 50 * n != len(raw):
        raise ValueError(f"STL header claims {n} triangles ({84 + 50 * n} bytes) but the data has {len(raw)} bytes")


def _check_glb(raw: bytes) -> None:
    """Refuse a GLB whose buffers or images name files: only self-contained files are accepted."""
    if len(raw) < 20 or raw[:4] != b"glTF":
        raise ValueError("GLB data does not start with a glTF binary header")
    length, ctype = struct.unpack("<I4s", raw[12:20])
    if ctype != b"JSON" or 20 + length > len(raw):
        raise ValueError("GLB data has no complete JSON chunk")
    try:
        doc = json.loads(raw[20:20 + length])
    except (ValueError, RecursionError) as exc:
        raise ValueError(f"GLB JSON chunk is not valid JSON: {exc}") from None
    if not isinstance(doc, dict):
        raise ValueError("GLB JSON chunk is not an object")
    for key in ("buffers", "images"):
        items = doc.get(key, [])
        for i, item in enumerate(items if isinstance(items, list) else []):
            uri = item.get("uri") if isinstance(item, dict) else None
            if isinstance(uri, str) and not uri.startswith("data:"):
                raise ValueError(f"GLB {key}[{i}] refers to an external file {uri[:80]!r}: "
                                 "only self-contained GLB files are accepted")


def load_mesh_file(data: str, fmt: Optional[str]):
    """Decode a mesh file: returns (vertices (n,3), faces (m,3), normals or None, uvs (n,2) or None)."""
    import trimesh

    limits = get_limits()
    raw, mime = decode_base64_payload(data, "mesh data", limits.max_mesh_bytes)
    if fmt is None and mime is not None:
        fmt = _MIME_FORMATS.get(mime)
        if mime not in _MIME_FORMATS:
            raise ValueError(f"mesh data type {mime!r} is not supported: use OBJ, PLY, STL or GLB")
    if fmt is None:
        fmt = _sniff(raw)
        if fmt is None:
            raise ValueError("mesh format could not be recognised: set `format` to obj, ply, stl or glb")
    if fmt == "stl":
        _check_stl(raw, limits.max_triangles_per_mesh)
    elif fmt == "glb":
        _check_glb(raw)
    try:
        loaded = trimesh.load(io.BytesIO(raw), file_type=fmt, process=False, maintain_order=True,
                              resolver=None)
    except Exception as exc:  # trimesh raises many types on corrupt input; each is a bad upload.
        raise ValueError(f"mesh data could not be read as {fmt.upper()}: {exc}") from None
    if isinstance(loaded, trimesh.Scene):
        meshes = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh)]
        if not meshes:
            raise ValueError(f"{fmt.upper()} file holds no triangle mesh")
        mesh = trimesh.util.concatenate(meshes) if len(meshes) > 1 else meshes[0]
    elif isinstance(loaded, trimesh.Trimesh):
        mesh = loaded
    else:
        raise ValueError(f"{fmt.upper()} file holds no triangle mesh (got {type(loaded).__name__})")
    v = np.asarray(mesh.vertices, dtype=np.float64)
    f = np.asarray(mesh.faces, dtype=np.int64)
    if len(f) == 0 or len(v) == 0:
        raise ValueError(f"{fmt.upper()} file holds no triangles")
    if not np.isfinite(v).all():
        raise ValueError(f"{fmt.upper()} file holds non-finite vertex coordinates")
    uv = None
    visual = getattr(mesh, "visual", None)
    if visual is not None and getattr(visual, "kind", None) == "texture":
        uv_attr = getattr(visual, "uv", None)
        if uv_attr is not None and len(uv_attr) == len(v):
            uv = np.asarray(uv_attr, dtype=np.float64)
            if not np.isfinite(uv).all():
                raise ValueError(f"{fmt.upper()} file holds non-finite texture coordinates")
    normals = None
    if fmt in ("obj", "glb", "ply") and "vertex_normals" in mesh._cache.cache:
        n = np.asarray(mesh.vertex_normals, dtype=np.float64)
        if n.shape == v.shape and np.isfinite(n).all():
            normals = n
    return v, f, normals, uv
