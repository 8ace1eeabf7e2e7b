"""Invalid extremes: a 422 whose detail names the field, never a 500."""
from __future__ import annotations

import pytest

pytestmark = pytest.mark.gl

SPHERE_OBJ = '{"shape": "sphere"}'


def _body(fragment: str) -> bytes:
    """A raw JSON body (NaN, Infinity and 1e400 cannot be written by json.dumps's strict mode)."""
    return ("{" + fragment + "}").encode()


def _loc_names(resp) -> list[str]:
    return [".".join(str(p) for p in d["loc"]) for d in resp.json()["detail"]]


CASES = [
    ('"width": NaN', "width"),
    ('"ambient": Infinity', "ambient"),
    ('"ambient": -Infinity', "ambient"),
    ('"camera": {"fov": 1e400}', "camera.fov"),
    ('"camera": {"position": [0, 0, NaN]}', "camera.position"),
    ('"lights": [{"type": "point", "position": [1e400, 0, 0]}]', "lights.0.position"),
    ('"lights": [{"type": "directional", "direction": [0, 0, 0]}]', "lights.0.direction"),
    ('"lights": [{"type": "spot", "position": [0, 1, 0], "direction": [0, 0, 0]}]', "lights.0.direction"),
    ('"lights": [{"type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0], "cutoff": 0}]', "lights.0.cutoff"),
    ('"lights": [{"type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0], "cutoff": 90.0001}]', "lights.0.cutoff"),
    ('"lights": [{"type": "point", "position": [0, 1, 0], "attenuation": [0, 0, 0]}]', "lights.0.attenuation"),
    ('"objects": [{"shape": "sphere", "material": {"shininess": -1}}]', "objects.0.material.shininess"),
    ('"objects": [{"shape": "sphere", "material": {"shininess": NaN}}]', "objects.0.material.shininess"),
    ('"objects": [{"shape": "sphere", "material": {"color": [1, -0.1, 0]}}]', "objects.0.material.color"),
    ('"objects": [{"shape": "sphere", "transform": {"scale": [1, 0, 1]}}]', "objects.0.transform.scale"),
    ('"objects": [{"shape": "sphere", "radius": 1e16}]', "objects.0.radius"),
    ('"camera": {"position": [1, 2, 3], "target": [1, 2, 3]}', "camera"),
    ('"camera": {"up": [0, 0, 0]}', "camera.up"),
    ('"camera": {"fov": 180}', "camera.fov"),
    ('"camera": {"near": 2, "far": 1}', "camera"),
    ('"camera": {"projection": "orthographic", "height": 0}', "camera.height"),
    ('"width": 4097', "width"),
    ('"height": 4097', "height"),
    ('"width": 0', "width"),
    ('"objects": [{"shape": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, NaN, 0]], "faces": [[0, 1, 2]]}]',
     "objects.0.vertices"),
]


@pytest.mark.parametrize("fragment,field", CASES, ids=[c[1] + ":" + c[0][:40] for c in CASES])
def test_invalid_value_is_a_422_naming_the_field(client, fragment, field):
    r = client.post("/render", content=_body(fragment + ', "width": 8, "height": 8' if '"width"' not in fragment
                                              and '"height"' not in fragment else fragment),
                    headers={"Content-Type": "application/json"})
    assert r.status_code == 422, r.text
    names = _loc_names(r)
    assert any(n == "body." + field or n.startswith("body." + field + ".") for n in names), (names, r.text)
    assert all(d.get("msg") for d in r.json()["detail"])
