"""Mesh files (OBJ, PLY, STL, GLB) decoded from bytes with trimesh.

Files are loaded from memory with no resolver, so a file can never make the
service read another path (a GLB or OBJ naming `../x` fails to load), and
with no materials (a mesh file gives geometry only). What a file's headers
promise is checked against its length and the limits before trimesh parses
it (renderer/scene/mesh_checks.py), and every number it holds passes the
rules of inline data: finite, of magnitude at most MAX_MAGNITUDE.
"""
from __future__ import annotations

import io
import struct
from typing import Optional

import numpy as np

from ..limits import get_limits
from . import mesh_checks
from .payloads import decode_base64_payload
from .types import check_finite_rows

_MIME_FORMATS = {
    "model/obj": "obj", "text/plain": None, "model/stl": "stl", "application/sla": "stl",
    "model/x.stl-binary": "stl", "model/gltf-binary": "glb", "application/ply": "ply", "model/ply": "ply",
    "text/x-obj": "obj", "application/octet-stream": None,
}
_CHECKS = {"stl": mesh_checks.check_stl, "obj": mesh_checks.check_obj, "ply": mesh_checks.check_ply,
           "glb": mesh_checks.check_glb}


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
    _CHECKS[fmt](raw, limits)
    if fmt == "obj":
        raw = mesh_checks.neutral_obj(raw)
    name = fmt.upper()
    try:
        loaded = trimesh.load(io.BytesIO(raw), file_type=fmt, process=False, maintain_order=True,
                              resolver=None, skip_materials=True)
    except Exception:  # trimesh raises many types on corrupt input; each is a bad upload.
        # Its messages name its internals (and buffers' addresses): ours names the format.
        raise ValueError(f"mesh data could not be read as {name}: the file is damaged or not {name}") from None
    if isinstance(loaded, trimesh.Scene):
        meshes = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh)]
        if not meshes:
            raise ValueError(f"{name} file holds no triangle mesh")
        mesh = trimesh.util.concatenate(meshes) if len(meshes) > 1 else meshes[0]
    elif isinstance(loaded, trimesh.Trimesh):
        mesh = loaded
    else:
        raise ValueError(f"{name} file holds no triangle mesh (it holds points or lines)")
    v = np.asarray(mesh.vertices, dtype=np.float64)
    f = np.asarray(mesh.faces, dtype=np.int64)
    if len(f) == 0 or len(v) == 0:
        raise ValueError(f"{name} file holds no triangles")
    if len(v) > limits.max_vertices_per_mesh:
        raise ValueError(f"{name} file holds {len(v)} vertices, over the limit of {limits.max_vertices_per_mesh}")
    check_finite_rows(v, f"the {name} file's vertices")
    uv = None
    visual = getattr(mesh, "visual", None)
    if visual is not None and getattr(visual, "kind", None) == "texture":
        uv_attr = getattr(visual, "uv", None)
        if uv_attr is not None and len(uv_attr) == len(v):
            uv = np.asarray(uv_attr, dtype=np.float64)
            check_finite_rows(uv, f"the {name} file's texture coordinates")
    normals = None
    if fmt in ("obj", "glb", "ply") and "vertex_normals" in mesh._cache.cache:
        n = np.asarray(mesh.vertex_normals, dtype=np.float64)
        if n.shape == v.shape:
            check_finite_rows(n, f"the {name} file's normals")
            normals = n
    return v, f, normals, uv
