"""Model files (OBJ with MTL, glTF and GLB, PLY, STL, or a zip of one with its companions) read from bytes.

The format comes from the `format` field, else the data URI's type, else
the bytes themselves (never a browser's guess alone: a type that names no
model format is sniffed). A file's companions — an OBJ's material library and
images, a glTF's buffers and images, a PLY's texture — come from the mesh's
`files` (name → data URI, under the names the file writes) or from the zip
archive that is the `data`; nothing outside the request is ever read.

What a file's headers promise is checked against its length and the limits
before it is parsed (renderer/scene/mesh_checks.py and each reader), and
every number it holds passes the rules of inline data: finite, of magnitude
at most MAX_MAGNITUDE (renderer/scene/types.py).
"""
from __future__ import annotations

import struct
from typing import Callable, Optional

from ..limits import Limits, get_limits
from .model_file import Companions, ModelFile
from .payloads import decode_base64_payload

FORMATS = ("obj", "ply", "stl", "glb", "gltf", "zip")
# Data URI types and what they say; None: a generic type (the bytes decide).
_MIME_FORMATS = {
    "model/obj": "obj", "text/x-obj": "obj", "model/stl": "stl", "application/sla": "stl",
    "model/x.stl-binary": "stl", "model/x.stl-ascii": "stl", "application/vnd.ms-pki.stl": "stl",
    "model/gltf-binary": "glb", "model/gltf+json": "gltf", "application/ply": "ply", "model/ply": "ply",
    "application/zip": "zip", "application/x-zip-compressed": "zip",
}
_EXTENSIONS = {"obj": "obj", "ply": "ply", "stl": "stl", "glb": "glb", "gltf": "gltf", "zip": "zip"}


def _sniff(raw: bytes) -> Optional[str]:
    if raw[:4] == b"glTF":
        return "glb"
    if raw[:4] == b"PK\x03\x04":
        return "zip"
    if raw[:3] == b"ply":
        return "ply"
    if len(raw) >= 84 and 84 + 50 * struct.unpack("<I", raw[80:84])[0] == len(raw):
        return "stl"
    head = raw[:4096].lstrip()
    if head[:1] == b"{" and b'"asset"' in raw[:1 << 20]:
        return "gltf"
    if head[:5].lower() == b"solid":
        return "stl"
    if any(line.strip().startswith((b"v ", b"f ", b"o ", b"vn ", b"vt ", b"mtllib ", b"g ")) for line in head.splitlines()):
        return "obj"
    return None


def format_of_name(name: str) -> Optional[str]:
    """The format a file name's extension says (case-insensitive), or None."""
    dot = name.rfind(".")
    return _EXTENSIONS.get(name[dot + 1:].lower()) if dot >= 0 else None


def _read(fmt: str, raw: bytes, companions: Companions, limits: Limits) -> ModelFile:
    # The readers import on first use: a service that is sent no model file never loads them (nor trimesh).
    from . import mesh_checks
    from .gltf_file import read_gltf
    from .obj_file import read_obj
    from .ply_stl import read_ply, read_stl

    if fmt == "obj":
        mesh_checks.check_obj(raw, limits)
        return read_obj(raw, companions, limits)
    if fmt == "ply":
        return read_ply(raw, companions, limits)
    if fmt == "stl":
        return read_stl(raw, limits)
    return read_gltf(raw, companions, limits, binary=fmt == "glb")


def _companion(data: str, name: str, limits: Limits) -> Callable[[], bytes]:
    """The bytes of `files[name]`, decoded when the file first names it."""
    return lambda: decode_base64_payload(data, f"files[{name!r}]", limits.max_mesh_bytes)[0]


def load_model_file(data: str, fmt: Optional[str], files: Optional[dict[str, str]] = None,
                    entry: Optional[str] = None) -> ModelFile:
    """Read a mesh's `data` (with its `files`) into a `ModelFile`; ValueError names what is wrong."""
    limits = get_limits()
    raw, mime = decode_base64_payload(data, "mesh data", limits.max_mesh_bytes)
    if fmt is None and mime is not None:
        fmt = _MIME_FORMATS.get(mime)
    if fmt is None:
        fmt = _sniff(raw)
        if fmt is None:
            raise ValueError("mesh format could not be recognised from the data's bytes: set `format` to one of "
                             + ", ".join(FORMATS))
    supplied = {name: _companion(text, name, limits) for name, text in (files or {}).items()}
    base = ""
    if fmt == "zip":
        from .archives import read_zip

        if files:
            raise ValueError("a zip archive carries its companions itself: give `files` or a zip, not both")
        main, raw, supplied = read_zip(raw, limits, entry)
        fmt = format_of_name(main)
        if fmt in (None, "zip"):
            raise ValueError(f"the archive's entry {main!r} is not an OBJ, PLY, STL, glTF or GLB file")
        base = main.rsplit("/", 1)[0] if "/" in main else ""
    elif entry is not None:
        raise ValueError("`entry` names the main file of a zip archive; this data is not one")
    companions = Companions(supplied, base)
    model = _read(fmt, raw, companions, limits)
    if not model.parts:
        raise ValueError(f"the {fmt.upper()} file holds no triangles")
    unused = sorted(set(companions.names()) - companions.used) if files else []
    if unused:
        raise ValueError(f"the {fmt.upper()} file never names {', '.join(repr(n) for n in unused[:8])} "
                         "of the mesh's `files`")
    return model
