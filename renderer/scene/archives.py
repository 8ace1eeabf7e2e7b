"""A zip archive of a model file and its companions, bounded before a byte of it is decompressed.

The archive's central directory is counted from the raw bytes before
`zipfile` parses it (zipfile makes an object of every entry it lists), and
each entry's declared sizes are checked before it is read: at most
ARCHIVE_MAX_ENTRIES entries, at most `limits.max_mesh_bytes` uncompressed in
all and per entry, and no entry of over a megabyte that claims to expand more
than ARCHIVE_MAX_RATIO times (a zip bomb). An entry is read only when asked
for, in chunks, and refused if it holds more than it declares. Names that
would leave the archive (absolute, `..`, a drive letter, a NUL) are refused;
folders, `__MACOSX/` and dot-files are passed over.
"""
from __future__ import annotations

import io
import posixpath
import re
import struct
import zipfile
import zlib
from typing import Callable, Optional

from ..limits import Limits
from .base import echo

ARCHIVE_MAX_ENTRIES = 256
ARCHIVE_MAX_RATIO = 200
# Entries this small cannot be bombs whatever they claim (a kilobyte of one byte repeated deflates 1000:1).
_RATIO_FLOOR = 1 << 20
_CHUNK = 1 << 20
MODEL_EXTENSIONS = (".gltf", ".glb", ".obj", ".ply", ".stl")
_METHODS = {zipfile.ZIP_STORED: "stored", zipfile.ZIP_DEFLATED: "deflated"}
_EOCD, _EOCD64_LOCATOR, _CENTRAL = b"PK\x05\x06", b"PK\x06\x07", b"PK\x01\x02"
_NOT_ZIP = "mesh data is not a zip archive"


def read_zip(raw: bytes, limits: Limits, entry: Optional[str]) -> tuple[str, bytes, dict[str, Callable[[], bytes]]]:
    """(the main entry's name, its bytes, companions): the model file of the archive and name → a reader of
    each other file, names as full archive paths. The main entry is `entry`, or else the one file with a
    model extension at the archive's shallowest level that has one."""
    _count_entries(raw)
    try:
        archive = zipfile.ZipFile(io.BytesIO(raw))
        infos = archive.infolist()
    except (zipfile.BadZipFile, zipfile.LargeZipFile, ValueError, EOFError, OSError, struct.error):
        raise ValueError(f"{_NOT_ZIP}: its directory is damaged") from None
    if len(infos) > ARCHIVE_MAX_ENTRIES:
        raise ValueError(f"the archive has {len(infos)} entries, over the limit of {ARCHIVE_MAX_ENTRIES}")
    files: dict[str, zipfile.ZipInfo] = {}
    for info in infos:
        name = _safe_name(info.orig_filename)
        if info.is_dir() or not name or _passed_over(name):
            continue
        files[name] = info
    most = limits.max_mesh_bytes
    total = 0
    for name, info in files.items():
        _check_entry(name, info, most)
        total += info.file_size
    if total > most:
        raise ValueError(f"the archive's files hold {total} bytes uncompressed, over the limit of {most}")
    main = _main_entry(files, entry)
    readers = {name: _reader(archive, name, info) for name, info in files.items() if name != main}
    return main, _reader(archive, main, files[main])(), readers


def _count_entries(raw: bytes) -> None:
    """Refuse what is not a zip, or lists more than ARCHIVE_MAX_ENTRIES entries, from the bytes alone."""
    at = raw.rfind(_EOCD, max(0, len(raw) - 22 - 0xFFFF))
    if at < 0 or len(raw) < at + 22:
        raise ValueError(_NOT_ZIP)
    entries, size, offset = struct.unpack("<HII", raw[at + 10:at + 20])
    if entries == 0xFFFF or size == 0xFFFFFFFF or offset == 0xFFFFFFFF:
        loc = at - 20
        if loc < 0 or raw[loc:loc + 4] != _EOCD64_LOCATOR:
            raise ValueError(f"{_NOT_ZIP}: its zip64 directory is missing")
        (where,) = struct.unpack("<Q", raw[loc + 8:loc + 16])
        if where + 56 > len(raw):
            raise ValueError(f"{_NOT_ZIP}: its zip64 directory lies outside it")
        entries, size = struct.unpack("<QQ", raw[where + 24:where + 40])
    # zipfile reads the directory by its size, not its count: the records it holds bound the entries too.
    records = raw.count(_CENTRAL, max(0, at - size - 76), at)      # (76: zip64's records between)
    count = max(entries, records)
    if count > ARCHIVE_MAX_ENTRIES:
        raise ValueError(f"the archive has {count} entries, over the limit of {ARCHIVE_MAX_ENTRIES}")


_DRIVE = re.compile(r"^[A-Za-z]:")


def _safe_name(name: str) -> str:
    """The entry's name with forward slashes; refused if it would leave the archive."""
    forward = name.replace("\\", "/")
    segments = forward.split("/")
    if "\0" in name or forward.startswith("/") or _DRIVE.match(forward) or ".." in segments:
        raise ValueError(f"the archive's entry {echo(name)} would leave the archive")
    return "/".join(s for s in segments if s not in ("", "."))


def _passed_over(name: str) -> bool:
    """macOS resource forks and hidden files (`.DS_Store`, `._x`): never model files or their companions."""
    segments = name.split("/")
    return segments[0] == "__MACOSX" or any(s.startswith(".") for s in segments)


def _check_entry(name: str, info: zipfile.ZipInfo, most: int) -> None:
    if info.flag_bits & 0x1:
        raise ValueError(f"the archive's entry {echo(name)} is encrypted")
    if info.compress_type not in _METHODS:
        raise ValueError(f"the archive's entry {echo(name)} is compressed with method {info.compress_type}: "
                         "only stored and deflated entries are read")
    if info.file_size > most:
        raise ValueError(f"the archive's entry {echo(name)} holds {info.file_size} bytes uncompressed, "
                         f"over the limit of {most}")
    if info.file_size > _RATIO_FLOOR and info.file_size > ARCHIVE_MAX_RATIO * info.compress_size:
        raise ValueError(f"the archive's entry {echo(name)} would expand {info.compress_size} bytes to "
                         f"{info.file_size}, more than {ARCHIVE_MAX_RATIO} times: it is refused as a zip bomb")


def _main_entry(files: dict[str, zipfile.ZipInfo], entry: Optional[str]) -> str:
    if entry is not None:
        name = posixpath.normpath(entry.replace("\\", "/")).lstrip("/")
        if name not in files:
            have = ", ".join(repr(n) for n in sorted(files)[:8]) or "none"
            raise ValueError(f"the mesh's `entry` {echo(entry)} is not a file of the archive (it holds {have})")
        return name
    models = [n for n in files if n.lower().endswith(MODEL_EXTENSIONS)]
    if not models:
        raise ValueError("the archive holds no model file (.gltf, .glb, .obj, .ply or .stl)")
    depth = min(n.count("/") for n in models)
    top = sorted(n for n in models if n.count("/") == depth)
    if len(top) > 1:
        named = ", ".join(echo(n) for n in top[:8]) + (f" and {len(top) - 8} more" if len(top) > 8 else "")
        raise ValueError(f"the archive holds several model files ({named}): set the mesh's `entry` to the one "
                         "to draw")
    return top[0]


def _reader(archive: zipfile.ZipFile, name: str, info: zipfile.ZipInfo) -> Callable[[], bytes]:
    """A reader of one entry: decompresses it when first called, in chunks, never past its declared size."""
    cache: list[bytes] = []

    def read() -> bytes:
        if cache:
            return cache[0]
        chunks, have = [], 0
        try:
            with archive.open(info) as stream:
                while have <= info.file_size:
                    chunk = stream.read(_CHUNK)
                    if not chunk:
                        break
                    have += len(chunk)
                    chunks.append(chunk)
        except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, struct.error, NotImplementedError,
                RuntimeError) as exc:
            # zipfile's messages: a bad CRC, a local header unlike the directory's, truncated or corrupt data.
            why = "its checksum does not match" if "CRC" in str(exc) else "its data is damaged"
            raise ValueError(f"the archive's entry {echo(name)} could not be read: {why}") from None
        if have > info.file_size:
            raise ValueError(f"the archive's entry {echo(name)} holds more than the {info.file_size} bytes "
                             "it declares")
        if have < info.file_size:
            raise ValueError(f"the archive's entry {echo(name)} holds {have} bytes, not the {info.file_size} "
                             "it declares")
        cache.append(b"".join(chunks))
        return cache[0]

    return read
