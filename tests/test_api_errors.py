"""422s in the client's words, over HTTP: for every field of the served Scene schema (walked from the
OpenAPI document, so a field added later is covered too), a wrong value gets one error whose `loc` is
exactly the path the client wrote and whose `msg` says what the field accepts without a validator's
internals. None of these scenes is valid, so none renders; the application's start makes its GL context."""
from __future__ import annotations

import re

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings

pytestmark = pytest.mark.gl

SETTINGS = Settings()

# Values that make a skeleton valid where the schema requires a field (a light's position, a
# procedural's kind); every other required field gets the first of its enum or a number.
VALID = {"position": [0, 0, 3], "direction": [0, 0, -1], "kind": "checker",
         "height": {"procedural": {"kind": "noise"}}, "pixels": [[0, 0]]}

# What no message may carry: pydantic's validator and schema names, Python's type names, brackets.
INTERNALS = re.compile(r"function-|constrained-|model_type|model_attributes|\[|\]|\b(float|int|str|tuple|dict|bool|"
                       r"NoneType|Input should|Field required|Value error)\b")


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(SETTINGS)) as c:
        yield c


@pytest.fixture(scope="module")
def spec(client):
    return client.get("/openapi.json").json()


class Walk:
    """The served schema's fields: (path, kinds, a body with a wrong value there, the loc it must name)."""

    def __init__(self, components: dict):
        self.c = components
        self.cases: list[tuple[str, str, tuple, dict, tuple]] = []
        self.kinds: set[str] = set()
        self.route = "/render"

    def resolve(self, node: dict) -> dict:
        while "$ref" in node:
            node = {**self.c[node["$ref"].rsplit("/", 1)[-1]], **{k: v for k, v in node.items() if k != "$ref"}}
        return node

    def branches(self, node: dict) -> list[dict]:
        return [self.resolve(b) for b in node.get("anyOf") or node.get("oneOf") or () if b.get("type") != "null"]

    def skeleton(self, node: dict) -> dict:
        """The smallest valid-looking object of `node`: its required fields filled."""
        node = self.resolve(node)
        out = {}
        for name in node.get("required", ()):
            prop = self.resolve(node["properties"][name])
            out[name] = VALID.get(name, prop.get("const", (prop.get("enum") or [1])[0]))
        return out

    def objects(self, node: dict) -> list[dict]:
        """An object node's alternatives with their fields (a mesh: a file or arrays), or itself."""
        node = self.resolve(node)
        alts = self.branches(node)
        return alts if alts and all("properties" in a for a in alts) else [node]

    def add(self, kind: str, path: tuple, build, value, loc: tuple) -> None:
        self.kinds.add(kind)
        self.cases.append((kind, self.route, path, build(value), loc))

    def field(self, node: dict, path: tuple, build) -> None:
        """Cases for the field at `path`; build(value) is the whole body with `value` at `path`."""
        node = self.resolve(node)
        alts = self.branches(node)
        nullable = any(b.get("type") == "null" for b in node.get("anyOf") or ())
        if nullable:
            self.kinds.add("nullable")
        if "discriminator" in node:
            key = node["discriminator"]["propertyName"]
            self.add("tagged union: unknown tag", path, build, {key: "teapot"}, path + (key,))
            self.add("tagged union: not an object", path, build, 5, path)
            for branch in alts:
                alternatives = self.objects(branch)
                tag = alternatives[0]["properties"][key]["const"]
                for alt in alternatives:
                    self.members(alt, path, lambda v, tag=tag: build({key: tag, **v}), skip=(key,))
            return
        if alts and all(b.get("type") in ("object", None) and "properties" in b for b in alts):
            for alt in alts:
                self.members(alt, path, build)
            return
        if len(alts) > 1:                       # a union: one error at the field, whatever the branches say
            self.add("union (number or triple)", path, build, "abc", path)
            return
        if alts:            # nullable: the field as its one other branch
            return self.field(alts[0], path, build)
        if "properties" in node:
            self.add("object", path, build, 5, path)
            self.members(node, path, build)
        elif "enum" in node:
            self.add("enum", path, build, "nope", path)
        elif node.get("type") == "boolean":
            self.add("boolean", path, build, "yes", path)
        elif node.get("type") == "string":
            kind = "base64 payload" if "base64" in node.get("description", "") else "string"
            self.add(kind, path, build, 5, path)
            if kind == "base64 payload":
                self.add("base64 payload: not base64", path, build, "!!!", path)
        elif node.get("type") in ("number", "integer"):
            self.add(node["type"], path, build, "abc", path)
            low = node.get("minimum", node.get("exclusiveMinimum"))
            if low is not None and low > -1e15:
                self.add(f"{node['type']} with bounds", path, build, low - 1, path)
        elif node.get("type") == "array" and "prefixItems" in node:
            self.add("vector", path, build, "abc", path)
            items = [self.resolve(x) for x in node["prefixItems"]]
            if items[0].get("type") == "number":
                self.add("vector element", path, build, ["abc"] + [1] * (len(items) - 1), path + (0,))
        elif node.get("type") == "array":
            kind = "list with a maximum length" if "maxItems" in node else "list"
            self.add(kind, path, build, "x", path)
            item = self.resolve(node.get("items", {}))
            if "discriminator" in item or "properties" in item:
                self.field(item, path + (0,), lambda v: build([v]))

    def members(self, node: dict, path: tuple, build, skip=()) -> None:
        base = self.skeleton(node)
        for name, prop in self.resolve(node).get("properties", {}).items():
            if name not in skip:
                self.field(prop, path + (name,), lambda v, name=name: build({**base, name: v}))


def request_body(spec: dict, path: str) -> dict:
    return spec["paths"][path]["post"]["requestBody"]["content"]["application/json"]["schema"]


@pytest.fixture(scope="module")
def walk(spec):
    """Every field of the Scene (sent to /render), and the other fields of each request that holds a scene."""
    w = Walk(spec["components"]["schemas"])
    w.field({"$ref": "#/components/schemas/Scene"}, (), lambda v: v)
    for route in spec["paths"]:
        body = request_body(spec, route) if "requestBody" in spec["paths"][route].get("post", {}) else {}
        if "scene" in body.get("properties", {}):
            w.route = route
            base = {**w.skeleton(body), "scene": {}}
            for name, prop in body["properties"].items():
                if name != "scene":
                    w.field(prop, (name,), lambda v, name=name, base=base: {**base, name: v})
    return w


def test_the_walk_reaches_every_kind_of_field(walk):
    assert walk.kinds >= {
        "number", "number with bounds", "integer", "integer with bounds", "boolean", "enum", "string",
        "base64 payload", "base64 payload: not base64", "union (number or triple)", "vector", "vector element",
        "object", "list with a maximum length", "tagged union: unknown tag", "tagged union: not an object", "nullable"}
    assert len(walk.cases) > 300
    paths = {".".join(map(str, p)) for _, _, p, _, _ in walk.cases}
    for field in ("objects.0.material.diffuse", "objects.0.texture.procedural.kind", "objects.0.bump.height.image",
                  "objects.0.data", "objects.0.vertices", "lights.0.cutoff", "shadows.plane.normal", "output.layer",
                  "pixels", "tracks.0.path"):
        assert field in paths, field


def test_every_field_names_itself_in_plain_words(client, walk):
    problems = []
    for kind, route, path, body, loc in walk.cases:
        r = client.post(route, json=body)
        if r.status_code != 422:
            problems.append(f"{kind} {path}: {r.status_code}")
            continue
        detail = r.json()["detail"]
        mine = [e for e in detail if tuple(e["loc"]) == ("body", *loc)]
        if len(mine) != 1:
            problems.append(f"{kind} {path}: wanted one error at {loc}, got {[(e['loc'], e['msg']) for e in detail]}")
        for e in detail:
            if not e["msg"] or INTERNALS.search(e["msg"]) or any(re.search(rf"\b{c}\b", e["msg"]) for c in CLASSES):
                problems.append(f"{kind} {path}: {e['msg']!r}")
            if any(isinstance(p, str) and not re.fullmatch(r"[a-z_]+", p) for p in e["loc"]):
                problems.append(f"{kind} {path}: loc {e['loc']}")
    assert not problems, "\n".join(problems[:40])


# The schema's class names: none may appear in a message.
CLASSES = ("Scene", "Camera", "Material", "Transform", "Sphere", "Box", "Plane", "Cylinder", "Cone", "Torus", "Mesh",
           "MeshFile", "MeshArrays", "PointLight", "DirectionalLight", "SpotLight", "Texture", "TextureSource",
           "ImageTexture", "ProceduralTexture", "Procedural", "Bump", "Shadows", "ShadowPlane", "Output")

OBJECT = {"shape": "sphere"}
MAX = SETTINGS.limits()


@pytest.mark.parametrize("body,loc,msg", [
    ({"objects": [{**OBJECT, "material": {"diffuse": "abc"}}]}, ["objects", 0, "material", "diffuse"],
     "expected a number ≥ 0, or three numbers r, g, b; got 'abc'"),
    ({"objects": [{**OBJECT, "material": {"diffuse": [1, 2, -1]}}]}, ["objects", 0, "material", "diffuse"],
     "expected a number ≥ 0, or three numbers r, g, b; got 1, 2, -1"),
    ({"objects": [{"shape": "teapot"}]}, ["objects", 0, "shape"],
     "unknown shape 'teapot': expected one of: sphere, box, plane, cylinder, cone, torus, mesh"),
    ({"lights": [{"type": "lamp"}]}, ["lights", 0, "type"],
     "unknown light type 'lamp': expected one of: point, directional, spot"),
    ({"objects": [5]}, ["objects", 0],
     "expected an object whose shape is one of: sphere, box, plane, cylinder, cone, torus, mesh; got 5"),
    ({"width": "abc"}, ["width"], f"expected an integer from 1 to {MAX.max_width}; got 'abc'"),
    ({"lights": "x"}, ["lights"], f"expected a list of at most {MAX.max_lights} lights; got 'x'"),
    ({"lights": [{"type": "point", "position": [0, 0, 0]}] * (MAX.max_lights + 1)}, ["lights"],
     f"{MAX.max_lights + 1} lights is over the limit of {MAX.max_lights}"),
    ({"lights": [{"type": "point", "position": [0, "a", 1]}]}, ["lights", 0, "position", 1],
     "expected a number; got 'a'"),
    ({"lights": [{"type": "point", "position": [0, 1]}]}, ["lights", 0, "position"],
     "expected three numbers x, y, z; got 0, 1"),
    ({"lights": [{"type": "spot", "position": [0, 0, 1]}]}, ["lights", 0, "direction"],
     "required: three numbers x, y, z"),
    ({"lights": [{"type": "spot", "position": [0, 0, 1], "direction": [0, 0, -1], "cutoff": 100}]},
     ["lights", 0, "cutoff"], "expected a number > 0 and ≤ 90; got 100"),
    ({"lights": [{"type": "point", "position": [0, 0, 1], "attenuation": "abc"}]}, ["lights", 0, "attenuation"],
     "expected three numbers c, l, q, each ≥ 0; got 'abc'"),
    ('{"ambient": 1e400}', ["ambient"], "expected a number ≥ 0, or three numbers r, g, b; got Infinity"),
    ({"output": {"format": "gif"}}, ["output", "format"], "expected one of: png, jpeg, webp; got 'gif'"),
    ({"objects": [{**OBJECT, "cast_shadows": "yes"}]}, ["objects", 0, "cast_shadows"],
     "expected true or false; got 'yes'"),
    ({"shadows": {"map_size": 3}}, ["shadows", "map_size"], "expected an integer from 64 to 8192, or null; got 3"),
    ({"objects": [{**OBJECT, "material": {"difuse": 1}}]}, ["objects", 0, "material", "difuse"],
     "unknown field 'difuse'; this object takes color, ambient, diffuse, specular, shininess, emission"),
    ({"objects": [{**OBJECT, "texture": {"image": "!!!"}}]}, ["objects", 0, "texture", "image"],
     "texture image is not valid base64 (the standard alphabet A–Z a–z 0–9 + /, padded with = to a multiple of "
     "4 characters)"),
    ({"lights": [{"position": [0, 1, 2, 5]}]}, ["lights", 0, "position"],
     "a homogeneous light position x, y, z, w needs w = 1 (point) or w = 0 (directional)"),
    ({"lights": [{"type": "point", "position": [0, 0, 1], "attenuation": [0, 0, 0]}]}, ["lights", 0, "attenuation"],
     "attenuation c, l, q must not all be zero"),
    ({"camera": {"position": [1, 2, 3], "target": [1, 2, 3]}}, ["camera"],
     "camera.target must differ from camera.position"),
])
def test_exact_messages(client, body, loc, msg):
    if isinstance(body, str):     # a number JSON allows and Python's encoder would not write
        r = client.post("/render", content=body, headers={"Content-Type": "application/json"})
    else:
        r = client.post("/render", json=body)
    assert r.status_code == 422, r.text
    (e,) = r.json()["detail"]
    assert e["loc"] == ["body", *loc] and e["msg"] == msg, e


def test_every_route_taking_a_scene_answers_alike(client, spec):
    scene = {"objects": [{**OBJECT, "material": {"diffuse": "abc"}}]}
    routes = 0
    for path, ops in spec["paths"].items():
        body = ops.get("post", {}).get("requestBody", {}).get("content", {}).get("application/json", {}).get("schema")
        if not body:
            continue
        if body.get("$ref") == "#/components/schemas/Scene":
            sent, loc = scene, ["body", "objects", 0, "material", "diffuse"]
        elif "scene" in body.get("properties", {}):
            sent = {**Walk(spec["components"]["schemas"]).skeleton(body), "scene": scene}
            loc = ["body", "scene", "objects", 0, "material", "diffuse"]
        else:
            continue
        routes += 1
        r = client.post(path, json=sent)
        assert r.status_code == 422, (path, r.text)
        assert [e for e in r.json()["detail"] if e["loc"] == loc] == [
            {"type": "float_type", "loc": loc, "msg": "expected a number ≥ 0, or three numbers r, g, b; got 'abc'"}]
    assert routes >= 3     # /render, /render/compare, /render/probe, and any later one


def test_the_probe_names_its_own_fields(client):
    r = client.post("/render/probe", json={"scene": {}, "pixels": [[0, "a"]]})
    assert r.status_code == 422
    assert r.json()["detail"] == [{"type": "int_type", "loc": ["body", "pixels", 0, 1], "msg": "expected an integer; got 'a'"}]
    r = client.post("/render/probe", json={"scene": {}, "pixels": []})
    (e,) = r.json()["detail"]
    assert e["loc"] == ["body", "pixels"] and e["msg"] == (
        "expected a list of 1 to 64 pixels, each two integers column, row; got an empty list")


def test_the_compare_limit_says_which_limit_by_how_much_and_what_fits():
    settings = Settings(reference_max_rays=100_000)
    with TestClient(create_app(settings)) as c:
        r = c.post("/render/compare", json={"width": 640, "height": 420, "output": {"samples": 4},
                                             "objects": [OBJECT]})
    assert r.status_code == 422
    (e,) = r.json()["detail"]
    assert e["type"] == "reference_too_large" and e["loc"] == ["body", "width"]
    assert e["msg"] == ("the reference renderer traces at most 100000 rays; this scene needs 640 × 420 pixels × "
                        "4 rays per pixel = 1075200, 975200 over the limit; 195 × 128 fits")
    ctx = e["ctx"]
    assert ctx["limit"] == "reference_max_rays" and ctx["over"] == 1_075_200 - 100_000
    w, h = ctx["fit_width"], ctx["fit_height"]
    assert w * h * 4 <= 100_000 < (w + 1) * (h + 1) * 4 and abs(w / h - 640 / 420) < 0.02


def test_many_wrong_fields_stay_one_error_each_and_bounded(client):
    body = {"objects": [{**OBJECT, "material": {"diffuse": "abc", "ambient": "abc", "specular": "abc"}}] * 10}
    detail = client.post("/render", json=body).json()["detail"]
    # 30 fields, each a union whose 2 branches failed: 20 fields listed, the other 20 errors counted.
    assert len(detail) == 21 and detail[-1]["type"] == "too_many_errors" and detail[-1]["ctx"] == {"omitted": 20}
    assert len({tuple(e["loc"]) for e in detail}) == 21


def test_a_validation_worker_says_it_in_the_same_words(client):
    """A body past 1 MiB is validated in a worker process (app/validation.py): the same 422 as a thread's."""
    body = ('{"width": "abc", "lights": [{"type": "lamp"}], "objects": [{"shape": "sphere", '
            '"material": {"diffuse": "abc"}}]}')
    small = client.post("/render", content=body, headers={"Content-Type": "application/json"})
    large = client.post("/render", content=body + " " * (2 << 20), headers={"Content-Type": "application/json"})
    assert small.status_code == large.status_code == 422
    assert small.json() == large.json() and len(small.json()["detail"]) == 3
