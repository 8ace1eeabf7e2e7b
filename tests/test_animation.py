"""POST /render/animation: frames from tracks and a turntable, one animated image (docs/animation.md)."""
from __future__ import annotations

import base64
import io
import time

import numpy as np
import pytest
from PIL import Image, ImageSequence

from app.animation_models import AnimationRequest
from app.routes.animation import plan_frames
from renderer.admission import validate
from renderer.animation import TrackError, check_keys, frame_scene, frame_times, interpolate, orbit, set_path
from renderer.scene import Scene

pytestmark = pytest.mark.gl

SCENE = {"width": 48, "height": 40, "lights": [{"type": "point", "position": [3, 4, 3]}],
         "objects": [{"shape": "torus", "material": {"color": [0.9, 0.4, 0.2], "specular": 0.5}},
                     {"shape": "box", "transform": {"translate": [1.6, 0, 0], "scale": 0.6}}]}
TURN = {"scene": SCENE, "frames": 5, "fps": 10, "turntable": {"degrees": 180}}
MIMES = {"apng": "image/apng", "webp": "image/webp", "gif": "image/gif"}


def frames_of(data: bytes) -> tuple[Image.Image, list[np.ndarray]]:
    img = Image.open(io.BytesIO(data))
    return img, [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(img)]


def renderer_stats(client) -> dict:
    return client.app.state.render.queue.thread.stats()     # the render thread's snapshot after its last job


def animate(client, body: dict, status: int = 200):
    r = client.post("/render/animation", json=body)
    assert r.status_code == status, r.text[:1000]
    return r


# ---------- the frames' times and values (plain Python) ----------

def test_frame_times():
    assert frame_times(1) == [0.0]
    assert frame_times(2) == [0.0, 1.0]
    assert frame_times(5) == [0.0, 0.25, 0.5, 0.75, 1.0]


def test_interpolation_of_numbers_clamps_outside_the_keys():
    keys = [(0.2, 10), (0.6, 30), (1.0, 0)]
    assert interpolate(keys, 0.0) == 10 and interpolate(keys, 0.2) == 10
    assert interpolate(keys, 0.4) == pytest.approx(20)
    assert interpolate(keys, 0.8) == pytest.approx(15)
    assert interpolate(keys, 1.0) == 0
    assert interpolate(keys, 0.6) == 30 and isinstance(interpolate(keys, 0.6), int)


def test_interpolation_of_a_colour_array_element_wise():
    keys = [(0.0, [1, 0, 0]), (1.0, [0, 0, 1])]
    assert interpolate(keys, 0.25) == pytest.approx([0.75, 0, 0.25])
    assert interpolate(keys, 0.5) == [0.5, 0, 0.5]


@pytest.mark.parametrize("keys", [[(0.5, 1), (0.2, 2)], [(0.0, 1), (0.0, 2)], [(0.0, [1, 2]), (1.0, [1, 2, 3])],
                                  [(0.0, 1), (1.0, [1])], [(1.5, 1)]])
def test_bad_keys(keys):
    with pytest.raises(TrackError):
        check_keys(keys)


def test_set_path_copies_what_it_changes_and_shares_the_rest():
    scene = {"objects": [{"shape": "sphere"}, {"shape": "box", "data": [1, 2, 3]}]}
    out = dict(scene)
    set_path(out, "objects.0.material.shininess", 5)
    assert out["objects"][0] == {"shape": "sphere", "material": {"shininess": 5}}
    assert scene == {"objects": [{"shape": "sphere"}, {"shape": "box", "data": [1, 2, 3]}]}
    assert out["objects"][1] is scene["objects"][1]
    with pytest.raises(TrackError, match="past its end"):
        set_path(dict(scene), "objects.2.material", 1)
    with pytest.raises(TrackError, match="is a value"):
        set_path(dict(scene), "objects.0.shape.x", 1)


def test_orbit_turns_about_the_up_axis_through_the_target():
    camera = {"position": [1, 2, 5], "target": [1, 0, 0]}
    orbit(camera, 90)                      # up +y (the default): +z turns to +x
    assert camera["position"] == pytest.approx([6, 2, 0])
    camera = {"position": [0, 0, 5], "up": [0, 0, 2]}
    orbit(camera, 90)                      # the eye on the axis stays
    assert camera["position"] == pytest.approx([0, 0, 5])


def test_frame_scene_applies_tracks_then_the_turntable():
    s = frame_scene(SCENE, [("objects.0.material.shininess", [(0.0, 2), (1.0, 6)])], 180, 0.5)
    assert s["objects"][0]["material"]["shininess"] == 4
    assert s["camera"]["position"] == pytest.approx([5, 0, 0])
    assert "camera" not in SCENE and "shininess" not in SCENE["objects"][0]["material"]


# ---------- the endpoint ----------

def test_turntable_frames_differ(client):
    r = animate(client, {**TURN, "format": "apng"})
    _, frames = frames_of(r.content)
    assert len(frames) == 5
    for a, b in zip(frames, frames[1:]):
        assert np.abs(a.astype(int) - b).sum() > 0


@pytest.mark.parametrize("fmt", ["apng", "webp"])
def test_first_frame_is_the_render_of_the_scene_at_time_zero(client, fmt):
    track = {"path": "objects.0.material.shininess", "keys": [[0, 3], [1, 90]]}
    r = animate(client, {**TURN, "format": fmt, "tracks": [track]})
    _, frames = frames_of(r.content)
    at_zero = {**SCENE, "objects": [{**SCENE["objects"][0], "material": {**SCENE["objects"][0]["material"],
                                                                          "shininess": 3}}, SCENE["objects"][1]]}
    plain = client.post("/render", json=at_zero)
    assert plain.status_code == 200
    assert np.array_equal(frames[0], np.asarray(Image.open(io.BytesIO(plain.content)).convert("RGB")))


def test_one_frame_is_the_scene_at_time_zero(client):
    off_centre = {**SCENE, "camera": {"position": [0.3, 1.1, 4.7], "target": [0.1, 0.2, 0.3]}}
    r = animate(client, {"scene": off_centre, "frames": 1, "format": "apng", "turntable": {"degrees": 90},
                         "tracks": [{"path": "ambient", "keys": [[0, 0.3], [1, 0.9]]}]})
    _, frames = frames_of(r.content)
    plain = client.post("/render", json={**off_centre, "ambient": 0.3})
    assert len(frames) == 1
    assert np.array_equal(frames[0], np.asarray(Image.open(io.BytesIO(plain.content)).convert("RGB")))


def test_a_colour_track_interpolates_the_array(client):
    track = {"path": "objects.0.material.color", "keys": [[0, [1, 0, 0]], [1, [0, 0, 1]]]}
    r = animate(client, {"scene": SCENE, "frames": 3, "format": "apng", "tracks": [track]})
    _, frames = frames_of(r.content)
    middle = {**SCENE, "objects": [{**SCENE["objects"][0], "material": {**SCENE["objects"][0]["material"],
                                                                         "color": [0.5, 0, 0.5]}},
                                   SCENE["objects"][1]]}
    plain = client.post("/render", json=middle)
    assert np.array_equal(frames[1], np.asarray(Image.open(io.BytesIO(plain.content)).convert("RGB")))
    torus = frames[0][20, 14], frames[2][20, 14]          # a pixel of the torus: red at the start, blue at the end
    assert torus[0][0] > torus[0][2] and torus[1][2] > torus[1][0]


@pytest.mark.parametrize("fmt", ["apng", "webp", "gif"])
def test_each_format_decodes_to_n_frames_of_the_size(client, fmt):
    r = animate(client, {**TURN, "frames": 4, "format": fmt})
    assert r.headers["content-type"] == MIMES[fmt]
    img, frames = frames_of(r.content)
    assert img.format == {"apng": "PNG", "webp": "WEBP", "gif": "GIF"}[fmt]
    assert getattr(img, "n_frames", 1) == 4 and len(frames) == 4
    assert all(f.shape == (40, 48, 3) for f in frames)
    img.seek(1)
    img.load()
    assert img.info["duration"] == 100


def test_lossy_webp_at_a_quality(client):
    r = animate(client, {**TURN, "frames": 2, "format": "webp", "quality": 60})
    img, frames = frames_of(r.content)
    assert len(frames) == 2


def test_the_frames_upload_their_geometry_once(client):
    scene = {"width": 32, "height": 32, "objects": [{"shape": "torus", "rings": 13, "segments": 29}]}
    before = renderer_stats(client)
    animate(client, {"scene": scene, "frames": 6, "format": "apng", "turntable": {"degrees": 300},
                     "tracks": [{"path": "objects.0.material.diffuse", "keys": [[0, 0.2], [1, 0.9]]}]})
    after = renderer_stats(client)
    assert after["frames"] - before["frames"] == 6
    assert after["geometry_uploads"] - before["geometry_uploads"] == 3     # positions, normals, indices: once
    assert after["geometry"]["misses"] - before["geometry"]["misses"] == 1
    assert after["compiles"] - before["compiles"] <= 1


@pytest.mark.parametrize("body,setting", [
    ({**TURN, "frames": 241}, "max_animation_frames"),
    ({**TURN, "frames": 120, "scene": {**SCENE, "width": 512, "height": 512}}, "max_animation_pixels"),
])
def test_over_the_limits_is_422_before_any_render(client, body, setting):
    before = renderer_stats(client)["frames"]
    r = animate(client, body, 422)
    (err,) = r.json()["detail"]
    assert err["loc"] == ["body", "frames"] and setting in err["msg"]
    assert renderer_stats(client)["frames"] == before


def test_a_render_cost_over_the_limit_is_422_before_any_render(client):
    heavy = {**SCENE, "width": 256, "height": 256, "objects": [{"shape": "sphere", "segments": 1024,
                                                                 "rings": 1024}]}
    before = renderer_stats(client)["frames"]
    r = animate(client, {"scene": heavy, "frames": 200, "format": "apng"}, 422)
    (err,) = r.json()["detail"]
    assert err["loc"] == ["body", "frames"] and err["type"] == "render_cost"
    assert renderer_stats(client)["frames"] == before


def test_an_encode_over_the_time_limit_is_422_naming_the_compression(client):
    before = renderer_stats(client)["frames"]
    slow = {**SCENE, "width": 256, "height": 256, "output": {"compression": "small"}}
    r = animate(client, {"scene": slow, "frames": 100, "format": "webp"}, 422)
    (err,) = r.json()["detail"]
    assert err["loc"] == ["body", "scene", "output", "compression"] and err["type"] == "encode_cost"
    assert renderer_stats(client)["frames"] == before


def _grid_mesh(n: int, uvs: bool = False) -> dict:
    """An n×n-vertex inline grid mesh."""
    mesh = {"shape": "mesh", "vertices": [[i / n, j / n, 0.0] for i in range(n) for j in range(n)],
            "faces": [[i * n + j, i * n + j + 1, (i + 1) * n + j] for i in range(n - 1) for j in range(n - 1)]}
    if uvs:
        mesh["uvs"] = [[i / n, j / n] for i in range(n) for j in range(n)]
    return mesh


def test_frames_priced_past_the_validation_limit_are_422_before_their_validation():
    from fastapi.testclient import TestClient

    from app.main import create_app
    from app.settings import Settings

    # A track on a 57,600-vertex inline mesh's vertices: that list validates again every frame (about
    # 40 ms here; 14,400 vertices took 9 ms, at the 8 ms a frame that 240 frames in 2 s allow, and the
    # test's premise came and went with the machine's speed), and the first frame's time prices the
    # other 239.
    track = {"path": "objects.0.vertices.0", "keys": [[0, [0, 0, 0]], [1, [0, 0, 0.1]]]}
    with TestClient(create_app(Settings(validation_timeout_s=2.0))) as c:
        r = animate(c, {"scene": {"width": 16, "height": 16, "objects": [_grid_mesh(240)]}, "frames": 240,
                        "tracks": [track]}, 422)
        (err,) = r.json()["detail"]
        assert err["loc"] == ["body", "frames"] and err["type"] == "validation_cost"
        assert "first frame" in err["msg"]
        assert renderer_stats(c)["frames"] == 0


def _image_texture(side: int) -> dict:
    rng = np.random.default_rng(3)
    buf = io.BytesIO()
    Image.fromarray(rng.integers(0, 256, (side, side, 3), dtype=np.uint8)).save(buf, format="PNG")
    return {"image": "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()}


def _plan(body: dict) -> tuple[list, AnimationRequest]:
    req = validate(body, AnimationRequest)
    return plan_frames(req, 1e9, 1e9), req


def test_untouched_inline_mesh_and_texture_are_parsed_and_decoded_once_over_30_frames(monkeypatch):
    import renderer.scene.images as images
    import renderer.scene.objects as objects

    counts = {"decode": 0, "mesh": 0}
    decode, checked = images.EncodedImage.decode, objects.checked_arrays

    def counting_decode(self):
        counts["decode"] += 1
        return decode(self)

    def counting_arrays(*a):
        counts["mesh"] += 1
        return checked(*a)

    monkeypatch.setattr(images.EncodedImage, "decode", counting_decode)
    monkeypatch.setattr(objects, "checked_arrays", counting_arrays)
    mesh = {**_grid_mesh(100, uvs=True), "texture": _image_texture(256)}
    body = {"scene": {"width": 32, "height": 32, "objects": [mesh, {"shape": "sphere"}]}, "frames": 30,
            "turntable": {"degrees": 90},
            "tracks": [{"path": "objects.1.material.color", "keys": [[0, [1, 0, 0]], [1, [0, 0, 1]]]},
                       {"path": "ambient", "keys": [[0, 0.1], [1, 0.4]]}]}
    scenes, req = _plan(body)
    assert counts == {"decode": 1, "mesh": 1}           # the body's validation; no frame's
    assert len(scenes) == 30
    assert all(s.objects[0] is req.scene.objects[0] for s in scenes)
    assert scenes[-1].objects[1].material.color == (0.0, 0.0, 1.0) and scenes[-1].ambient == (0.4, 0.4, 0.4)


def _per_frame_s(big: dict) -> tuple[float, float]:
    """(a whole validation of a scene holding `big`, the mean time of 30 frames of it over a turntable and
    a track on another object), each the least of three runs (the machine is shared)."""
    scene = {"width": 16, "height": 16, "objects": [big, {"shape": "torus"}]}
    body = {"scene": scene, "frames": 30, "turntable": {"degrees": 90},
            "tracks": [{"path": "objects.1.material.shininess", "keys": [[0, 4], [1, 60]]}]}
    req = validate(body, AnimationRequest)
    whole, frame = [], []
    for _ in range(3):
        t0 = time.perf_counter()
        validate(scene, Scene)
        whole.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        plan_frames(req, 1e9, 1e9)
        frame.append((time.perf_counter() - t0) / 30)
    return min(whole), min(frame)


def test_per_frame_validation_time_does_not_scale_with_an_untouched_inline_texture():
    small_whole, small_frame = _per_frame_s({"shape": "sphere", "texture": _image_texture(8)})
    large_whole, large_frame = _per_frame_s({"shape": "sphere", "texture": _image_texture(1024)})
    assert large_whole > 20 * small_whole
    assert large_frame < large_whole / 10 and large_frame < 3 * small_frame + 1e-3, \
        (small_whole, small_frame, large_whole, large_frame)


def test_per_frame_validation_time_does_not_scale_with_an_untouched_inline_mesh():
    # The frames' price (renderer/cost.py) still takes the mesh's bounds each frame (a numpy pass over
    # its vertices, twice: admission and the frames' sum); the Python parse of its lists is once.
    small_whole, small_frame = _per_frame_s(_grid_mesh(8))
    large_whole, large_frame = _per_frame_s(_grid_mesh(160))       # 25,600 vertices
    assert large_whole > 10 * small_whole
    assert large_frame - small_frame < (large_whole - small_whole) / 3, \
        (small_whole, small_frame, large_whole, large_frame)


@pytest.mark.parametrize("extra", [
    {"turntable": {"degrees": 120}},
    {"tracks": [{"path": "objects.0.material.color.1", "keys": [[0, 0.1], [1, 0.9]]},
                {"path": "objects.2.transform.translate", "keys": [[0, [0, 0, 0]], [1, [1, 1, 0]]]}]},
    {"tracks": [{"path": "lights.0.position", "keys": [[0, [3, 4, 3]], [1, [-3, 4, 3]]]},
                {"path": "camera.fov", "keys": [[0, 30], [1, 60]]}], "turntable": {"degrees": -45}},
    {"tracks": [{"path": "objects.2.texture.repeat", "keys": [[0, [1, 1]], [1, [3, 2]]]},
                {"path": "objects.2.material.diffuse", "keys": [[0, 0.2], [1, 0.9]]}]},
])
def test_frames_built_from_the_validated_scene_equal_frames_validated_whole(extra):
    from app.body import validate_scene

    scene = {**SCENE, "objects": [*SCENE["objects"], {**_grid_mesh(6, uvs=True), "texture": _image_texture(8)}]}
    body = {"scene": scene, "frames": 4, **extra}
    scenes, req = _plan(body)
    tracks = [(tr.path, tr.keys) for tr in req.tracks]
    degrees = req.turntable.degrees if req.turntable else None
    for s, t in zip(scenes, frame_times(4)):
        whole = validate_scene(frame_scene(scene, tracks, degrees, t))
        assert s.model_dump_json() == whole.model_dump_json()
        assert [o.texture.digest for o in s.objects if o.texture] == [o.texture.digest for o in whole.objects
                                                                       if o.texture]
        assert s.objects[2].digest == whole.objects[2].digest


@pytest.mark.parametrize("path,part", [("objects.0.material.shinyness", "path"),
                                       ("objects.7.material.shininess", "path"),
                                       ("width.x", "path")])
def test_a_bad_track_path_is_422_naming_it(client, path, part):
    before = renderer_stats(client)["frames"]
    r = animate(client, {**TURN, "tracks": [{"path": "ambient", "keys": [[0, 0.1]]},
                                            {"path": path, "keys": [[0, 1], [1, 2]]}]}, 422)
    errors = r.json()["detail"]
    assert [e["loc"] for e in errors] == [["body", "tracks", 1, part]], errors
    assert renderer_stats(client)["frames"] == before


def test_a_track_that_makes_a_frame_invalid_names_the_track_and_frame(client):
    before = renderer_stats(client)["frames"]
    r = animate(client, {**TURN, "frames": 5, "tracks": [
        {"path": "ambient", "keys": [[0, 0.1]]},
        {"path": "objects.0.material.shininess", "keys": [[0, 10], [1, -30]]}]}, 422)
    (err,) = r.json()["detail"]
    assert err["loc"] == ["body", "tracks", 1, "keys"]
    assert err["ctx"]["frame"] == 2 and "frame 2" in err["msg"] and "objects.0.material.shininess" in err["msg"]
    assert renderer_stats(client)["frames"] == before


def test_a_track_may_not_change_the_frame_size(client):
    r = animate(client, {**TURN, "tracks": [{"path": "width", "keys": [[0, 48], [0.75, 48], [1, 64]]}]}, 422)
    (err,) = r.json()["detail"]
    assert err["loc"] == ["body", "tracks"] and "size" in err["msg"]


@pytest.mark.parametrize("body,loc", [
    ({**TURN, "format": "gif", "quality": 50}, ["body", "quality"]),
    ({**TURN, "format": "gif", "scene": {**SCENE, "output": {"alpha": True}}}, ["body", "scene", "output", "alpha"]),
    ({**TURN, "fps": 0}, ["body", "fps"]),
    ({**TURN, "fps": 1e-300}, ["body", "fps"]),   # a frame longer than APNG can say (was an OverflowError)
    ({**TURN, "frames": 0}, ["body", "frames"]),
    ({**TURN, "tracks": [{"path": "ambient", "keys": [[0.5, 1], [0.1, 2]]}]}, ["body", "tracks", 0]),
])
def test_invalid_requests(client, body, loc):
    r = animate(client, body, 422)
    assert [e["loc"] for e in r.json()["detail"]] == [loc]


def test_the_openapi_document_describes_the_endpoint(client):
    op = client.get("/openapi.json").json()["paths"]["/render/animation"]["post"]
    assert op["operationId"] == "render_animation"
    schema = op["requestBody"]["content"]["application/json"]["schema"]
    assert schema["properties"]["scene"] == {"$ref": "#/components/schemas/Scene", "description": schema[
        "properties"]["scene"]["description"]} or "$ref" in str(schema["properties"]["scene"])
    assert "path" in schema["properties"]["tracks"]["items"]["properties"]
    assert set(op["responses"]["200"]["content"]) == {"image/webp", "image/apng", "image/gif"}


def test_a_track_into_a_vector_component():
    # A number in the path indexes a vector (a tuple in the validated scene): the component changes, the
    # others keep their values; a vector the scene leaves out starts from its default (rotate (0, 0, 0)).
    for obj in ({"shape": "box", "transform": {"rotate": [10, 0, 5]}}, {"shape": "box"}):
        body = {"scene": {**SCENE, "objects": [obj]}, "frames": 3, "turntable": {"degrees": 90},
                "tracks": [{"path": "objects.0.transform.rotate.1", "keys": [[0, 0], [1, 90]]}]}
        scenes = plan_frames(AnimationRequest.model_validate(body), 1e9, 1e9)
        x, z = obj.get("transform", {}).get("rotate", [0, 0, 0])[::2]
        assert [s.objects[0].transform.rotate for s in scenes] == [(x, 0, z), (x, 45, z), (x, 90, z)]
    # set_path alone: the missing vector from the validated scene, the scene dict itself untouched.
    raw = {"objects": [{"shape": "box"}]}
    frame = frame_scene(raw, [("objects.0.transform.rotate.2", [(0, 30)])], None, 0.0, Scene.model_validate(raw))
    assert frame["objects"][0]["transform"]["rotate"] == [0.0, 0.0, 30] and raw == {"objects": [{"shape": "box"}]}
