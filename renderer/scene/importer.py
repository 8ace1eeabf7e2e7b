"""Import: a scene whose meshes are model files, as plain scene JSON a user can read, edit and send back.

`export_scene` writes every object as the scene draws it: a model file's
parts become mesh objects with inline arrays (positions, faces, the normals
actually used, uvs, colours), a row-major `matrix` transform, the file's
material in Hill's terms and its images as data URIs, so the result renders
the image the file itself renders. What import decides is stated in the
notes it returns beside the scene: a fitted camera written out (when the
scene asked for `camera.fit` or the file has no camera of its own), the
file's lights (glTF KHR_lights_punctual) or, when neither scene nor file
has any, a key and fill rig (`RIG`), and what the file holds that is not
drawn.

Light units: glTF gives candela (point, spot) and lux (directional); a scene
light's intensity is Hill's I_d. Each file light keeps its colour and its
share of the file's brightest light of its kind; a point or spot light
falls off with the inverse square, scaled so that its intensity is 1 at the
model's centre when it is the brightest of its kind.
"""
from __future__ import annotations

import base64
from typing import Any, Optional

import numpy as np

# The rig for a model that brings no lights: a key from the upper front right, a dimmer fill from the left.
RIG = [{"type": "directional", "direction": [-0.5, -0.7, -0.6], "intensity": 0.9},
       {"type": "directional", "direction": [0.8, -0.2, -0.3], "intensity": 0.35}]


def _rows(a: Optional[np.ndarray]) -> Optional[list]:
    return None if a is None else a.tolist()


def _texture_json(src) -> dict:
    out: dict[str, Any] = {}
    pixels = src.pixels
    if pixels is not None:
        out["image"] = _png_uri(pixels)
    else:
        out["procedural"] = src.procedural.model_dump()
    out.update({"repeat": list(src.repeat), "offset": list(src.offset), "wrap": src.wrap, "filter": src.filter})
    if hasattr(src, "mode"):                # a texture; a bump's height source has none
        out["mode"] = src.mode
    return out


def _png_uri(pixels: np.ndarray) -> str:
    """The texels (rows, cols, 4), row 0 at the bottom, as a PNG data URI (row 0 at the top, as images are)."""
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels[::-1])).save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _object_json(obj) -> dict:
    v, f, n, uv, c = obj.arrays
    out: dict[str, Any] = {"shape": "mesh", "vertices": _rows(v), "faces": _rows(f)}
    if n is not None:
        out["normals"] = _rows(n)
    if uv is not None:
        out["uvs"] = _rows(uv)
    if c is not None:
        out["colors"] = _rows(c)
    m = obj.transform.to_matrix()
    out["transform"] = {"matrix": [float(x) for x in m.ravel()]}
    out["material"] = obj.material.model_dump()
    if obj.shading is not None:
        out["shading"] = obj.shading
    if obj.texture is not None:
        out["texture"] = _texture_json(obj.texture)
    if obj.bump is not None:
        out["bump"] = {obj.bump.field: _texture_json(obj.bump.source), "strength": obj.bump.strength}
    out["cast_shadows"], out["receive_shadows"] = obj.cast_shadows, obj.receive_shadows
    return out


def _placed(scene, attr: str) -> list[tuple]:
    """(item, its object's (4, 4) world matrix) for the file lights or cameras of every mesh object."""
    from .mesh_arrays import model_matrix

    return [(item, obj.transform.to_matrix() @ model_matrix(obj))
            for obj in scene.objects if obj.shape == "mesh" for item in getattr(obj, attr)]


def _point(m: np.ndarray, p) -> list:
    return [float(x) for x in m[:3, :3] @ np.asarray(p, dtype=np.float64) + m[:3, 3]]


def _direction(m: np.ndarray, d) -> list:
    v = m[:3, :3] @ np.asarray(d, dtype=np.float64)
    return [float(x) for x in v / (np.linalg.norm(v) or 1.0)]


def _file_lights(scene, centre: np.ndarray) -> list[dict]:
    placed = _placed(scene, "file_lights")
    lights = [light for light, _ in placed]
    if not lights:
        return []
    peak = {t: max(l.intensity for l in lights if l.type == t) or 1.0 for t in {l.type for l in lights}}
    out = []
    for light, m in placed:
        share = light.intensity / peak[light.type]
        entry: dict[str, Any] = {"type": light.type, "color": list(light.color)}
        if light.type == "directional":
            entry.update(direction=_direction(m, light.direction), intensity=share)
        else:
            position = _point(m, light.position)
            d2 = float(np.sum((np.asarray(position) - centre) ** 2)) or 1.0
            entry.update(position=position, intensity=share * d2, attenuation=[0.0, 0.0, 1.0])
            if light.type == "spot":
                entry.update(direction=_direction(m, light.direction), cutoff=min(max(light.outer, 1e-3), 90.0),
                             penumbra=0.0 if light.outer <= 0 else min(max(1 - light.inner / light.outer, 0.0), 1.0))
        out.append(entry)
    return out


def export_scene(scene, given: set) -> tuple[dict, list[str]]:
    """(scene JSON, notes): `scene` with its model files written out; given: the scene fields the
    client wrote (lights and camera the client wrote are kept as written)."""
    from .camera_fit import fitted_points

    notes: list[str] = []
    body = scene.model_dump(mode="json", exclude={"objects"})
    body["objects"] = []
    for i, obj in enumerate(scene.objects):
        parts = obj.drawn if obj.shape == "mesh" else [obj]
        if obj.shape != "mesh" or parts == [obj]:
            body["objects"].append(obj.model_dump(mode="json", exclude_none=True) if obj.shape != "mesh"
                                   else _object_json(obj))
            continue
        body["objects"].extend(_object_json(p) for p in parts)
        notes.append(f"objects[{i}]: its model file became {len(parts)} mesh object"
                     f"{'s' * (len(parts) != 1)} (objects {len(body['objects']) - len(parts)}.."
                     f"{len(body['objects']) - 1})")
        notes.extend(f"objects[{i}]: {note}" for note in obj.file_notes)
    pts = fitted_points(scene.drawables)
    centre = 0.5 * (pts.min(0) + pts.max(0)) if len(pts) else np.zeros(3)
    if "lights" not in given:
        lights = _file_lights(scene, centre)
        if lights:
            body["lights"] = lights
            notes.append(f"lights: the file's {len(lights)} light{'s' * (len(lights) != 1)} "
                         "(KHR_lights_punctual), intensities relative to the brightest of each kind")
        else:
            body["lights"] = [dict(light) for light in RIG]
            notes.append("lights: the file has none; a key and fill rig of two directional lights")
    cam = body["camera"]
    cameras = _placed(scene, "file_cameras")
    if scene.camera.fit:
        cam.pop("fit", None)
        cam.pop("margin", None)
        notes.append("camera: fitted to the objects (camera.fit), written out")
    elif "camera" not in given and cameras:
        c, m = cameras[0]
        cam.update(projection=c.projection, position=_point(m, c.position), target=_point(m, c.target),
                   up=_direction(m, c.up))
        if c.projection == "perspective":
            cam["fov"] = c.fov_y
        else:
            cam["height"] = c.height
        notes.append(f"camera: the file's camera {c.name!r}")
    elif "camera" not in given and scene.drawables:
        from .camera import Camera
        from .camera_fit import fit_camera

        fitted = fit_camera(Camera.model_validate({"fit": True, "margin": 0.1}), scene.drawables,
                            scene.width, scene.height, set())
        cam.update(position=list(fitted["position"]), target=list(fitted["target"]))
        notes.append("camera: the file has none; fitted to the objects (a three-quarter view, margin 0.1)")
    for key in [k for k, v in cam.items() if v is None]:
        del cam[key]
    if any(obj.shape == "mesh" and obj.file_format in ("glb", "gltf") for obj in scene.objects) \
            and "lighting" not in given:
        body["lighting"] = "blinn_phong"
        notes.append("lighting: blinn_phong, whose N·H exponent the glTF materials' roughness was mapped to")
    return body, notes
