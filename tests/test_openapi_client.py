"""The OpenAPI document works for client generators, and says what the validator says.

`openapi-python-client` generates a client from a real server's
/openapi.json with no warning and no endpoint left out; the generated
models then render a scene through that server: a mesh given inline and
one given as an OBJ file, an image texture and a procedural one, a normal
map and a procedural bump height. The schema's `oneOf` alternatives
(MeshFile | MeshArrays, ImageTexture | ProceduralTexture, ImageSource |
ProceduralSource, HeightBump | NormalMapBump) accept and refuse what the scene model accepts and
refuses.
"""
from __future__ import annotations

import base64
import importlib
import io
import json
import subprocess
import sys
import urllib.request
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from openapi_spec_validator import validate as validate_spec
from PIL import Image
from pydantic import ValidationError

from app.main import create_app
from app.settings import Settings
from renderer.scene import Scene
from support.serving import uvicorn_server

pytestmark = pytest.mark.gl

# The generator knows JSON, text and application/octet-stream bodies; the images /render
# answers are binary strings in the document, read as such through its documented option.
GENERATOR_CONFIG = {"content_type_overrides": {t: "application/octet-stream"
                                               for t in ("image/png", "image/jpeg", "image/webp")}}
PACKAGE = "shaded_client"

RED = (255, 0, 0)
BLUE, YELLOW = (0, 0, 255), (255, 255, 0)


def _png_uri(rgb: tuple[int, int, int], side: int = 2) -> str:
    buf = io.BytesIO()
    Image.new("RGB", (side, side), rgb).save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def _quad(x0: float, x1: float) -> tuple[list, list, list]:
    """A rectangle facing +z across x0..x1, y −0.75..0.75: vertices (4, 3), faces (2, 3), uvs (4, 2)."""
    vertices = [[x0, -0.75, 0.0], [x1, -0.75, 0.0], [x1, 0.75, 0.0], [x0, 0.75, 0.0]]
    return vertices, [[0, 1, 2], [0, 2, 3]], [[0, 0], [1, 0], [1, 1], [0, 1]]


def _obj_uri(x0: float, x1: float) -> str:
    vertices, faces, uvs = _quad(x0, x1)
    lines = [f"v {x} {y} {z}" for x, y, z in vertices] + [f"vt {u} {v}" for u, v in uvs]
    lines += ["f " + " ".join(f"{i + 1}/{i + 1}" for i in face) for face in faces]
    return "data:model/obj;base64," + base64.b64encode("\n".join(lines).encode()).decode()


# ---------------------------------------------------------------------------------------------
# The schema and the validator agree on the alternatives.

SPEC = create_app(Settings()).openapi()
_ARRAYS = dict(zip(("vertices", "faces", "uvs"), _quad(-1, 1)))
_OBJ = _obj_uri(-1, 1)
_IMAGE = _png_uri(RED)
_CHECKER = {"kind": "checker"}


def _schema_accepts(component: str, instance) -> bool:
    validator = jsonschema.Draft202012Validator({"$ref": f"#/components/schemas/{component}", **SPEC})
    return validator.is_valid(instance)


def _model_accepts(obj: dict) -> bool:
    try:
        Scene.model_validate({"objects": [obj]})
    except ValidationError:
        return False
    return True


MESHES = [  # (mesh fields besides "shape", valid)
    ({"data": _OBJ}, True),
    ({"data": _OBJ, "format": "obj"}, True),
    ({"vertices": _ARRAYS["vertices"], "faces": _ARRAYS["faces"]}, True),
    (_ARRAYS, True),
    ({}, False),
    ({"data": _OBJ, "vertices": _ARRAYS["vertices"], "faces": _ARRAYS["faces"]}, False),
    ({"data": _OBJ, "uvs": _ARRAYS["uvs"]}, False),
    ({"vertices": _ARRAYS["vertices"], "faces": _ARRAYS["faces"], "format": "obj"}, False),
    ({"vertices": _ARRAYS["vertices"]}, False),
    ({"faces": _ARRAYS["faces"]}, False),
]


@pytest.mark.parametrize("fields,valid", MESHES)
def test_mesh_schema_agrees_with_the_model(fields, valid):
    mesh = {"shape": "mesh", **fields}
    assert _schema_accepts("Mesh", mesh) is valid
    assert _model_accepts(mesh) is valid
    branches = [_schema_accepts(b, mesh) for b in ("MeshFile", "MeshArrays")]
    assert branches.count(True) == (1 if valid else 0)


SOURCES = [  # (texture source fields, valid)
    ({"image": _IMAGE}, True),
    ({"procedural": _CHECKER, "repeat": [2, 2], "wrap": "clamp"}, True),
    ({}, False),
    ({"image": _IMAGE, "procedural": _CHECKER}, False),
    ({"procedural": {}}, False),
    ({"image": 3}, False),
]


@pytest.mark.parametrize("fields,valid", SOURCES)
def test_texture_schemas_agree_with_the_model(fields, valid):
    texture = {**fields, "mode": "replace"}
    assert _schema_accepts("Texture", texture) is valid
    assert _model_accepts({"shape": "sphere", "texture": texture}) is valid
    bump = {"height": fields}
    assert _schema_accepts("Bump", bump) is valid
    assert _model_accepts({"shape": "sphere", "bump": bump}) is valid


def test_a_bump_height_takes_no_texture_mode():
    bump = {"height": {"image": _IMAGE, "mode": "replace"}}
    assert not _schema_accepts("Bump", bump)
    assert not _model_accepts({"shape": "sphere", "bump": bump})


def test_the_other_branchs_fields_as_null():
    """The model also takes the other branch's fields as an explicit `null`; the schema leaves them out
    (renderer/scene/alternatives.py): such a body is valid but never needed, so the schema is stricter."""
    mesh = {"shape": "mesh", "data": _OBJ, "vertices": None}
    assert _model_accepts(mesh) and not _schema_accepts("Mesh", mesh)


def test_the_document_is_valid_openapi():
    validate_spec(SPEC)
    assert SPEC["openapi"].startswith("3.1")
    ids = [op["operationId"] for path in SPEC["paths"].values() for op in path.values()]
    assert len(ids) == len(set(ids)) and {"render", "render_compare"} <= set(ids)
    for name in ("Mesh", "Texture", "TextureSource"):
        schema = SPEC["components"]["schemas"][name]
        assert set(schema) == {"oneOf", "title", "description"}, name
        for ref in schema["oneOf"]:
            branch = SPEC["components"]["schemas"][ref["$ref"].rsplit("/", 1)[1]]
            assert branch["type"] == "object" and branch["additionalProperties"] is False


# ---------------------------------------------------------------------------------------------
# A generated client renders through a real server.

def _generate(spec_path: Path, out: Path) -> str:
    config = out.parent / "generator.json"
    config.write_text(json.dumps(GENERATOR_CONFIG))
    bindir = Path(sys.executable).parent  # the ruff the generator formats its output with is beside it
    proc = subprocess.run(
        [sys.executable, "-m", "openapi_python_client", "generate", "--path", str(spec_path),
         "--output-path", str(out), "--meta", "none", "--config", str(config)],
        capture_output=True, text=True, timeout=120, env={"PATH": f"{bindir}:/usr/bin:/bin"})
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log
    return log


@pytest.mark.client
def test_a_generated_client_renders(tmp_path, monkeypatch):
    with uvicorn_server() as url:
        with urllib.request.urlopen(url + "/openapi.json", timeout=10) as r:
            spec_path = tmp_path / "openapi.json"
            spec_path.write_bytes(r.read())
        log = _generate(spec_path, tmp_path / PACKAGE)
        for sign in ("warning", "will not be generated", "unable to", "skipping", "error"):
            assert sign not in log.lower(), log

        monkeypatch.syspath_prepend(str(tmp_path))
        try:
            client_pkg = importlib.import_module(PACKAGE)
            render = importlib.import_module(f"{PACKAGE}.api.render.render")
            importlib.import_module(f"{PACKAGE}.api.render.render_compare")
            m = importlib.import_module(f"{PACKAGE}.models")
            types = importlib.import_module(f"{PACKAGE}.types")

            vertices, faces, uvs = _quad(-1.75, -0.25)
            inline = m.MeshArrays(
                shape="mesh", vertices=vertices, faces=faces, uvs=uvs,
                texture=m.ImageTexture(image=_png_uri(RED), mode=m.ImageTextureMode.REPLACE,
                                       filter_=m.ImageTextureFilter.NEAREST),
                bump=m.NormalMapBump(normal=m.ImageSource(image=_png_uri((128, 128, 255)))))
            from_file = m.MeshFile(
                shape="mesh", data=_obj_uri(0.25, 1.75), format_=m.MeshFileFormatType0.OBJ,
                texture=m.ProceduralTexture(
                    procedural=m.Procedural(kind=m.ProceduralKind.CHECKER, scale=2.0,
                                            colors=[[0.0, 0.0, 1.0], [1.0, 1.0, 0.0]]),
                    mode=m.ProceduralTextureMode.REPLACE),
                bump=m.HeightBump(height=m.ProceduralSource(procedural=m.Procedural(kind=m.ProceduralKind.NOISE)),
                            strength=0.5))
            scene = m.Scene(width=64, height=32, lights=[], objects=[inline, from_file],
                            camera=m.Camera(projection=m.CameraProjection.ORTHOGRAPHIC, height=2.0,
                                            position=[0.0, 0.0, 5.0]))
            with client_pkg.Client(base_url=url, timeout=30.0) as client:
                response = render.sync_detailed(client=client, body=scene)
            assert response.status_code == 200, response.content[:500]
            assert response.headers["content-type"] == "image/png"
            assert isinstance(response.parsed, types.File)
            png = response.parsed.payload.read()
        finally:
            for name in [n for n in sys.modules if n == PACKAGE or n.startswith(PACKAGE + ".")]:
                del sys.modules[name]

    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
    assert img.shape == (32, 64, 3)
    left, right = img[:, :32].reshape(-1, 3), img[:, 32:].reshape(-1, 3)

    def share(pixels, rgb):
        return float(np.mean((pixels == rgb).all(axis=1)))

    # A pixel is 1/16 unit: each rectangle covers 24×24 of its half's 32×32 pixels, edges on pixel
    # boundaries, and replace mode paints the texture's own colours, unlit.
    assert share(left, RED) == pytest.approx(24 * 24 / 1024, abs=0.01)
    assert share(left, (0, 0, 0)) == pytest.approx(1 - 24 * 24 / 1024, abs=0.01)
    blue, yellow = share(right, BLUE), share(right, YELLOW)
    assert blue > 0.2 and yellow > 0.2 and blue + yellow == pytest.approx(24 * 24 / 1024, abs=0.01)
