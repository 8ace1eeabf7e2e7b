"""GLSL composition: `#include <chunk>` resolution with `#line` markers.

An entry shader (``shaders/<name>``) is a list of includes of small chunks
in ``shaders/chunks/``; each chunk guards itself with ``#ifdef``/``#if``.
The resolver only splices files; it never rewrites shader text.  Each file
gets a source-string number for ``#line``, so a compile error names the
chunk and line it came from (see :func:`explain_compile_error`).
"""
from __future__ import annotations

import functools
import re
from typing import Mapping
from pathlib import Path

from .. import encode
from ..lights_block import LIGHT_TYPES
from ..package_data import package_folder
from ..shadows.buffers import CUBE_FACES

# The installed `renderer/shaders/` or, in a source checkout, the top-level `shaders/` (package_data).
SHADER_DIR = package_folder("renderer", "shaders")
GLSL_VERSION = "#version 410 core"
_INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([\w./-]+)[>"]\s*$')
_MAX_DEPTH = 8


class ShaderSourceError(RuntimeError):
    """A missing chunk, an include cycle or too deep a nesting."""


@functools.lru_cache(maxsize=None)
def _read(path: Path) -> str:
    return path.read_text()


def _chunk_path(name: str) -> Path:
    p = SHADER_DIR / "chunks" / (name if name.endswith(".glsl") else name + ".glsl")
    if not p.is_file():
        raise ShaderSourceError(f"shader chunk {name!r} not found at {p}")
    return p


# Some drivers (Mesa among them) print 0 for every source-string number, so
# the file index is also carried in the line number: line = index·LINE_STRIDE + n.
LINE_STRIDE = 100000


def _line(index: int, lineno: int) -> int:
    return index * LINE_STRIDE + lineno


# The stages' source-string numbers do not overlap, so a compile or link error names its chunk
# whichever stage it came from (the driver's message says which stage only in words).
STAGE_FIRST_INDEX = {"vertex": 0, "fragment": 1000}


def resolve(entry: str, first: int = 0) -> tuple[str, list[str]]:
    """Splice the includes of ``shaders/<entry>``.

    Returns (source without #version, list of file names: file ``files[i]``
    carries the source-string number ``first + i`` in its ``#line`` directives).
    """
    files: list[str] = []

    def expand(path: Path, stack: tuple[str, ...]) -> list[str]:
        rel = str(path.relative_to(SHADER_DIR))
        if rel in stack:
            raise ShaderSourceError(f"include cycle: {' -> '.join(stack + (rel,))}")
        if len(stack) >= _MAX_DEPTH:
            raise ShaderSourceError(f"includes nested deeper than {_MAX_DEPTH}: {' -> '.join(stack + (rel,))}")
        files.append(rel)
        index = first + len(files) - 1
        out = [f"#line {_line(index, 1)} {index}"]
        for lineno, line in enumerate(_read(path).splitlines(), start=1):
            m = _INCLUDE.match(line)
            if m:
                out.extend(expand(_chunk_path(m.group(1)), stack + (rel,)))
                out.append(f"#line {_line(index, lineno + 1)} {index}")
            elif line.lstrip().startswith("#version"):
                raise ShaderSourceError(f"{rel}:{lineno}: #version is added by the composer")
            else:
                out.append(line)
        return out

    entry_path = SHADER_DIR / entry
    if not entry_path.is_file():
        raise ShaderSourceError(f"shader {entry!r} not found at {entry_path}")
    lines = expand(entry_path, ())
    return "\n".join(lines) + "\n", files


def _vec3s(rows) -> str:
    return ", ".join("vec3(" + ", ".join(repr(float(x)) for x in row) + ")" for row in rows)


def _shadow_index_defines() -> dict[str, str]:
    """The global shadow index k of the shadowed lights, in the order of `LIGHT_TYPES`: type T's
    shadowed lights are k = SHADOW_BASE_T + i, i < NUM_T_LIGHT_SHADOWS (chunks/shadow_count.glsl)."""
    counts = [f"NUM_{name}_LIGHT_SHADOWS" for name, _ in LIGHT_TYPES]
    out = {f"SHADOW_BASE_{name}": "(" + (" + ".join(counts[:i]) or "0") + ")"
           for i, (name, _) in enumerate(LIGHT_TYPES)}
    out["NUM_LIGHT_SHADOWS"] = "(" + " + ".join(counts) + ")"
    return out


# The spec's numbers that the shaders read, generated from the Python that decides them: the
# sRGB curve (`encode`), the point-light atlas's faces (`shadows.buffers.CUBE_FACES`) and the
# order of the shadowed lights (`lights_block.LIGHT_TYPES`). The same for every program, so no
# part of the program-cache key.
SPEC_DEFINES = {
    "SRGB_LINEAR_LIMIT": repr(encode.SRGB_LINEAR_LIMIT),
    "SRGB_SLOPE": repr(encode.SRGB_SLOPE),
    "SRGB_GAMMA": repr(encode.SRGB_GAMMA),
    "SRGB_SCALE": repr(encode.SRGB_SCALE),
    "SRGB_OFFSET": repr(encode.SRGB_OFFSET),
    "CUBE_FORWARD_TABLE": _vec3s(forward for forward, _ in CUBE_FACES),
    "CUBE_UP_TABLE": _vec3s(up for _, up in CUBE_FACES),
    **_shadow_index_defines(),
}


def compose(entry: str, defines: dict[str, str], stage: str) -> tuple[str, dict[int, str]]:
    """The full source of one stage (#version, the spec's constants, the feature defines, the
    stage define, the body) and its files by source-string number."""
    first = STAGE_FIRST_INDEX[stage]
    body, files = resolve(entry, first)
    head = [GLSL_VERSION, f"#define SHADER_STAGE_{stage.upper()}"]
    head += [f"#define {k} {v}" for k, v in SPEC_DEFINES.items()]
    head += [f"#define {k} {v}".rstrip() for k, v in sorted(defines.items())]
    return "\n".join(head) + "\n" + body, {first + i: name for i, name in enumerate(files)}


_ERR_LOC = re.compile(r"(?m)^(\d+):(\d+)\(")


def explain_compile_error(message: str, files: Mapping[int, str]) -> str:
    """Replace GLSL ``<string>:<line>(`` locations with chunk file names (`files`: by source-string
    number, both stages' together)."""
    def repl(m: re.Match) -> str:
        i, line = divmod(int(m.group(2)), LINE_STRIDE)
        name = files.get(i, f"<{i}>")
        return f"{name}:{line}("
    return _ERR_LOC.sub(repl, message)
