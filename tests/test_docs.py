"""The documentation: the site builds strictly, its generated pages say what the code says,
and the README's install and first-render commands are the ones the tests run."""
from __future__ import annotations

import ast
import html
import importlib.util
import json
import os
import re
import shlex
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest

from support.serving import ROOT, uvicorn_server

pytestmark = [pytest.mark.gl, pytest.mark.docs]

README = (ROOT / "README.md").read_text(encoding="utf-8")


def _hook():
    spec = importlib.util.spec_from_file_location("docs_generated", ROOT / "docs" / "hooks" / "generated.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)], cwd=ROOT,
                       env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, f"mkdocs build --strict failed:\n{r.stdout[-3000:]}\n{r.stderr[-5000:]}"
    return out


def _text(page: Path) -> str:
    return html.unescape(re.sub(r"<[^>]+>", " ", page.read_text(encoding="utf-8")))


def _sections(page: Path) -> dict[str, str]:
    """The page's text under each <h2 id=...>, by id."""
    raw = page.read_text(encoding="utf-8")
    parts = re.split(r'<h2 id="([^"]+)"', raw)
    return {parts[i]: html.unescape(re.sub(r"<[^>]+>", " ", parts[i + 1])) for i in range(1, len(parts), 2)}


def test_scene_reference_lists_every_model_and_field(site):
    hook = _hook()
    schemas = hook._served_schemas()
    sections = _sections(site / "reference" / "scene" / "index.html")

    # Every schema the Scene reaches has its section, and each section names each of its fields.
    reached, todo = set(), ["Scene"]
    while todo:
        name = todo.pop()
        if name in reached:
            continue
        reached.add(name)
        todo += [r.rsplit("/", 1)[-1] for r in re.findall(r'"\$ref": "([^"]+)"', json.dumps(schemas[name]))]
    for name in reached:
        assert name.lower() in sections, f"the scene reference has no section for {name}"
        for field in schemas[name].get("properties", {}):
            assert re.search(rf"\b{re.escape(field)}\b", sections[name.lower()]), f"{name}.{field} is not listed"

    from renderer.scene import Scene
    scene = sections["scene"]
    for field, info in Scene.model_fields.items():
        assert re.search(rf"\b{field}\b", scene), f"Scene.{field} is missing"
        if info.description:
            assert info.description in scene


def test_settings_page_lists_every_setting_with_its_default(site):
    from app.settings import Settings

    text = " ".join(_text(site / "operations" / "index.html").split())
    for name, field in Settings.model_fields.items():
        env = "SHADED_" + name.upper()
        default = "absent" if field.default is None else str(field.default)
        assert re.search(rf"{env} {re.escape(default)} ", text), f"{env} = {default} missing"
        # Rendered, `code` loses its backticks and gains spaces where the tags were.
        words = re.findall(r"[^\s`]+", field.description)
        assert re.search(r"\s*".join(map(re.escape, words)), text), f"{env}: its description is missing"


def test_gallery_shows_every_preset(site):
    from app.routes.presets import load_presets

    path = site / "gallery" / "index.html"
    shown = {(path.parent / src).resolve() for src in re.findall(r'<img [^>]*src="([^"]+)"', path.read_text("utf-8"))}
    for name in load_presets():
        image = (site / "gallery" / f"{name}.png").resolve()
        assert image in shown and image.is_file(), f"the gallery does not show {name}"


def test_site_loads_nothing_from_other_origins(site):
    # Offline reading: no web fonts, scripts or styles from a CDN (links to other sites are fine).
    for page in site.rglob("*.html"):
        raw = page.read_text(encoding="utf-8")
        found = re.findall(r'<(?:script|link|img)\b[^>]*(?:src|href)="((?:https?:)?//[^"]+)"', raw)
        assert not found, f"{page.relative_to(site)} loads {found}"


# --- the README -----------------------------------------------------------------------------

def _blocks(section: str, lang: str = "sh") -> list[str]:
    """The fenced `lang` blocks under the README heading `section` (up to the next heading of its level)."""
    level = len(section.split(" ", 1)[0])
    m = re.search(rf"^{re.escape(section)}\n(.*?)(?=^#{{1,{level}}} |\Z)", README, re.M | re.S)
    assert m, f"the README has no section {section!r}"
    return re.findall(rf"^```{lang}\n(.*?)^```", m.group(1), re.M | re.S)


def _commands(block: str) -> list[list[str]]:
    """Each command of a shell block as argv: continuation lines joined, a quoted argument
    may span lines, comments dropped."""
    out, pending = [], ""
    for line in re.sub(r"\\\n\s*", " ", block).splitlines():
        pending += ("\n" if pending else "") + line
        try:
            argv = shlex.split(pending, comments=True)
        except ValueError:                                     # a quote still open
            continue
        if argv:
            out.append(argv)
        pending = ""
    assert not pending, f"unbalanced quotes in {block!r}"
    return out


def _words(argv: list[str]) -> list[str]:
    """The words that make a command what it is: programs by name, subcommands, flags, file names;
    not the folders it is run in or the interpreter that runs it."""
    words = [Path(argv[0]).name, *argv[1:]]
    if re.fullmatch(r"python3?(\.\d+)?", words[0]):
        words = words[1:]
    # `pip wheel -w FOLDER`: where the wheel goes is the reader's choice, not part of the command.
    words = [w for i, w in enumerate(words) if not (i and words[i - 1] == "-w")]
    return [w for w in words if w != "." and "/" not in w and not w.startswith("~")]


def _test_commands(path: Path) -> list[list[str]]:
    """The string constants of each list literal in a test module (its commands)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))

    def strings(node) -> list[ast.Constant]:
        found = [c for c in ast.walk(node) if isinstance(c, ast.Constant) and isinstance(c.value, str)]
        return [c.value for c in sorted(found, key=lambda c: (c.lineno, c.col_offset))]   # in source order

    return [strings(node) for node in ast.walk(tree) if isinstance(node, ast.List)]


def _in_order(needle: list[str], hay: list[str]) -> bool:
    it = iter(hay)
    return all(any(w == h for h in it) for w in needle)


def test_readme_wheel_install_is_what_the_wheel_test_runs():
    commands = [c for b in _blocks("### From the wheel") for c in _commands(b)]
    ran = _test_commands(ROOT / "tests" / "test_wheel.py")
    names = [_words(c)[:2] for c in commands]
    assert ["pip", "wheel"] in names and ["pip", "install"] in names and ["shaded", "render"] in names
    assert ["shaded", "serve"] in names and ["-m", "venv"] in names
    for cmd in commands:
        words = _words(cmd)
        assert any(_in_order(words, r) for r in ran), f"tests/test_wheel.py runs no `{' '.join(cmd)}`"


def test_readme_container_commands_are_kept():
    commands = [" ".join(c) for b in _blocks("### In a container") for c in _commands(b)]
    assert commands == ["docker build -t shaded .", "docker run -p 8000:8000 shaded",
                        "docker run --gpus all -p 8000:8000 shaded"]


def _curl(argv: list[str], base: str, cwd: Path) -> Path:
    """Run a README curl command with urllib against `base`; returns the file it wrote."""
    assert argv[0] == "curl"
    url, headers, data, out = None, {}, None, None
    args = iter(argv[1:])
    for a in args:
        if a == "-s":
            continue
        if a == "-H":
            k, v = next(args).split(":", 1)
            headers[k.strip()] = v.strip()
        elif a == "-d":
            data = next(args).encode()
        elif a == "-o":
            out = cwd / next(args)
        else:
            assert url is None, f"unexpected curl argument {a!r}"
            url = a
    assert url.startswith("localhost:8000/") and data and out
    req = urllib.request.Request(base + url.removeprefix("localhost:8000"), data=data, headers=headers)
    with urllib.request.urlopen(req, timeout=120) as r:
        assert r.status == 200 and r.headers["Content-Type"] == "image/png"
        out.write_bytes(r.read())
    return out


def test_readme_curl_commands_render(tmp_path):
    from PIL import Image

    commands = [c for b in _blocks("## Render something") for c in _commands(b)]
    assert len(commands) >= 2
    with uvicorn_server(stdout=subprocess.DEVNULL) as base:
        for cmd in commands:
            written = _curl(cmd, base, tmp_path)
            scene = json.loads(cmd[cmd.index("-d") + 1])
            img = Image.open(written)
            assert img.size == (scene.get("width", 512), scene.get("height", 512))
            assert max(img.convert("L").getextrema()) > 100


def test_readme_python_example_runs(tmp_path):
    (code,) = _blocks("## The library and the CLI", "python")
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300,
                       env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert r.returncode == 0, r.stderr[-2000:]
    assert (tmp_path / "torus.png").read_bytes().startswith(b"\x89PNG")


def test_readme_is_a_readme():
    words = len(re.findall(r"\S+", README))
    assert words <= 3000, f"the README has {words} words: move the detail to docs/"
    # No lab notebook: no commit hashes or machine paths.
    assert not re.search(r"\b(at|commit) [0-9a-f]{7,40}\b", README)
    assert "/work/" not in README
    for link in re.findall(r"\]\((docs/[^)#]+)", README):
        assert (ROOT / link).is_file(), f"the README links to a missing {link}"
