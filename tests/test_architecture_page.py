"""docs/architecture.md draws the flow with module paths: every path it names must be a file that
exists (a module renamed or removed fails here), and every module it lists has a docstring."""
from __future__ import annotations

import ast
import re

from support.serving import ROOT

PAGE = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
SOURCES = [p.relative_to(ROOT).as_posix() for pkg in ("app", "renderer") for p in (ROOT / pkg).rglob("*.py")]
# Paths as the pictures write them: from the root (renderer/pipeline.py), inside a package
# (gpu/programs.py, passes/shadow_pass.py) or a bare module of the package the line is about.
NAMED = sorted(set(re.findall(r"(?<![\w./])((?:[a-z_]+/)*[a-z_]+\.(?:py|glsl|vert|frag))\b", PAGE)))


def _resolves(name: str) -> bool:
    if (ROOT / name).is_file() or (ROOT / "shaders" / name).is_file() or (ROOT / "shaders" / "chunks" / name).is_file():
        return True
    return any(src.endswith("/" + name) for src in SOURCES)


def test_the_page_names_paths():
    assert len(NAMED) > 40 and "renderer/pipeline.py" in NAMED and "gpu/programs.py" in NAMED


def test_every_path_the_page_names_exists():
    assert [n for n in NAMED if not _resolves(n)] == []


def test_a_missing_module_is_caught():
    assert not _resolves("renderer/shadows.py") and not _resolves("passes/gone_pass.py")


def test_every_module_has_a_docstring_for_the_module_table():
    assert [s for s in SOURCES if not ast.get_docstring(ast.parse((ROOT / s).read_text(encoding="utf-8")))] == []
