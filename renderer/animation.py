"""Animation frames as scene dicts: tracks interpolated along the playground's parameter paths, a turntable.

An animation is a scene and, for each of its N frames, the changes made to it at
that frame's time: frame i is at time i / (N - 1) (a single frame at time 0).
A track names a dotted path into the scene's JSON (`objects.0.material.shininess`,
as static/paths.js writes them: a number indexes a list) and keys (time, value)
with times increasing in [0, 1]; between two keys the value is interpolated
linearly, outside them it is the first or the last key's. Values are numbers or
same-length lists of numbers (interpolated element-wise); between keys they are
fractional, so a track drives fields that take any number (an integer field
such as `segments` refuses the frames between two different keys). A turntable then orbits the camera's position about its target,
about the camera's up axis, by `degrees` × time (right-handed: positive degrees
turn counter-clockwise seen from the up axis' tip).

Everything here is plain Python on JSON values, but for `frame_input`: each
frame is validated as a scene afterwards (the scene-level checks, limits and
price, run for every frame), from `frame_input`'s dict, in which every part of
the scene no track or turntable touches is the base scene's validated model
instance (pydantic does not validate an instance again), so only the touched
objects, lights or camera validate again and an untouched inline mesh or
texture is parsed and decoded once, with the base scene. `encode_animation` writes the
rendered frames as one animated image (Pillow), in the animation encoder's
worker process (app/routes/animation.py).
"""
from __future__ import annotations

import copy
import io
import math
from typing import Any, Optional, Sequence, Union

import numpy as np
from pydantic import BaseModel

from .encode import _PNG_LEVEL, _WEBP_METHOD      # output.compression's efforts, written once there
from .scene import Camera

Number = Union[int, float]
Value = Union[Number, list]


class TrackError(ValueError):
    """A track that cannot be applied to the scene; `part` names what in it is wrong ("path" or "keys")."""

    def __init__(self, msg: str, part: str):
        super().__init__(msg)
        self.part = part


def frame_times(frames: int) -> list[float]:
    """Times of `frames` frames: i / (frames - 1), and [0.0] for one frame."""
    if frames == 1:
        return [0.0]
    return [i / (frames - 1) for i in range(frames)]


def path_parts(path: str) -> list[Union[str, int]]:
    """"objects.0.material" → ["objects", 0, "material"] (static/paths.js `parts`)."""
    return [int(p) if p.isdigit() else p for p in path.split(".")]


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def check_keys(keys: Sequence[tuple[float, Value]]) -> None:
    """TrackError("keys") unless times increase in [0, 1] and the values are all numbers or all lists of
    numbers of one length."""
    times = [t for t, _ in keys]
    if any(not 0.0 <= t <= 1.0 for t in times):
        raise TrackError("key times must lie in [0, 1]", "keys")
    if any(b <= a for a, b in zip(times, times[1:])):
        raise TrackError("key times must increase from one key to the next", "keys")
    values = [v for _, v in keys]
    if all(_is_number(v) for v in values):
        return
    if all(isinstance(v, list) and all(_is_number(x) for x in v) for v in values):
        if len({len(v) for v in values}) != 1:
            raise TrackError("list values must all have the same length", "keys")
        return
    raise TrackError("key values must be all numbers, or all lists of numbers", "keys")


def interpolate(keys: Sequence[tuple[float, Value]], t: float) -> Value:
    """The track's value at time t: linear between the keys around t, the end keys' values outside them."""
    if t <= keys[0][0]:
        return copy.copy(keys[0][1])
    if t >= keys[-1][0]:
        return copy.copy(keys[-1][1])
    for tk, v in keys:
        if tk == t:           # a key's own value, as it was written (an integer stays one)
            return copy.copy(v)
    for (t0, a), (t1, b) in zip(keys, keys[1:]):
        if t0 <= t <= t1:
            if a == b:        # a constant stretch keeps the value as written
                return copy.copy(a)
            u = (t - t0) / (t1 - t0)
            if _is_number(a):
                return a + (b - a) * u
            return [x + (y - x) * u for x, y in zip(a, b)]
    raise AssertionError("unreachable: t lies between the first and the last key")


def validated_vector(base: Any, parts: Sequence[Union[str, int]]) -> Optional[list]:
    """The validated scene's value at `parts` as a list of numbers where it is a vector (a tuple, list or
    array of numbers: a field's default such as transform.rotate's (0, 0, 0)); None otherwise."""
    node = base
    for p in parts:
        if isinstance(p, int) and isinstance(node, (list, tuple)) and p < len(node):
            node = node[p]
        elif isinstance(p, str) and isinstance(node, BaseModel) and p in type(node).model_fields:
            node = getattr(node, p)
        else:
            return None
    if isinstance(node, np.ndarray) and node.ndim == 1 and node.size <= 16:
        node = node.tolist()
    if isinstance(node, (list, tuple)) and node and all(_is_number(x) for x in node):
        return [float(x) if isinstance(x, float) else x for x in node]
    return None


def set_path(scene: dict, path: str, value: Value, base: Any = None) -> None:
    """Set `value` at `path` in the scene dict, making missing objects on the way (as static/paths.js does);
    TrackError("path") where the path runs through a value that is not an object or past a list's end.

    A number in the path indexes a list, a vector's component among them (`objects.0.transform.rotate.1`):
    a vector the scene dict leaves out is first written as `base`'s value there (base: the validated scene,
    whose defaults fill it in), so one component can change while the others keep their values.

    Every object and list on the path is copied before it is changed, the rest is shared: the frames of a
    scene with a large inline mesh share its arrays."""
    parts = path_parts(path)
    node: Any = scene
    for i, p in enumerate(parts):
        last = i == len(parts) - 1
        where = ".".join(str(q) for q in parts[:i]) or "the scene"
        if isinstance(node, list):
            if not isinstance(p, int):
                raise TrackError(f"{where} is a list: follow it with an index, not {p!r}", "path")
            if p >= len(node):
                raise TrackError(f"{where} has {len(node)} item{'s' * (len(node) != 1)}: index {p} is past its end",
                                 "path")
        elif isinstance(node, dict):
            p = str(p)
            if not last and p not in node:
                vector = validated_vector(base, parts[:i + 1]) if isinstance(parts[i + 1], int) else None
                node[p] = vector if vector is not None else {}
        else:
            raise TrackError(f"{where} is a value, not an object or a list: the path cannot go into it", "path")
        if last:
            node[p] = value
        else:
            child = node[p]
            node[p] = child = dict(child) if isinstance(child, dict) else list(child) if isinstance(child, list) \
                else child
            node = child


def _camera_point(camera: dict, name: str) -> list[float]:
    """The camera's `name` vector as given, or the Camera model's default (written once there)."""
    v = camera.get(name, Camera.model_fields[name].default)
    return [float(x) for x in v]


def orbit(camera: dict, degrees: float) -> None:
    """Turn camera["position"] about the line through camera["target"] along camera["up"] by `degrees`
    (Rodrigues' rotation; right-handed about up). A turn of 0 leaves the camera as written (target +
    (position - target) need not round back to position); a camera whose values are not three numbers is
    left for the scene's validation to refuse."""
    if degrees == 0:
        return
    try:
        p, c, k = (_camera_point(camera, n) for n in ("position", "target", "up"))
    except (TypeError, ValueError):
        return
    if len(p) != 3 or len(c) != 3 or len(k) != 3:
        return
    length = math.sqrt(sum(x * x for x in k))
    if length == 0.0 or not math.isfinite(length):
        return
    k = [x / length for x in k]
    v = [a - b for a, b in zip(p, c)]
    th = math.radians(degrees)
    cos, sin = math.cos(th), math.sin(th)
    kxv = [k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]]
    kdv = sum(a * b for a, b in zip(k, v))
    camera["position"] = [c[i] + v[i] * cos + kxv[i] * sin + k[i] * kdv * (1 - cos) for i in range(3)]


def frame_scene(scene: dict, tracks: Sequence[tuple[str, Sequence[tuple[float, Value]]]], turntable_degrees,
                t: float, base: Any = None) -> dict:
    """The scene dict at time t: a copy of `scene` with every track's value set, then the turntable's orbit.

    tracks: (path, keys) pairs, their keys checked (`check_keys`); turntable_degrees: None for no orbit;
    base: the validated scene, whose vectors fill in those a track into a component finds missing
    (`set_path`). Raises TrackError with `.track` the index of the track that failed."""
    out = dict(scene)
    for j, (path, keys) in enumerate(tracks):
        try:
            set_path(out, path, interpolate(keys, t), base)
        except TrackError as exc:
            exc.track = j
            raise
    if turntable_degrees is not None:
        camera = out.get("camera", {})
        if isinstance(camera, dict):
            out["camera"] = camera = dict(camera)
            orbit(camera, turntable_degrees * t)
    return out


def touched_paths(tracks: Sequence[tuple[str, Any]], turntable_degrees) -> list[list[Union[str, int]]]:
    """The scene paths the tracks and the turntable set (the turntable: camera.position)."""
    paths = [path_parts(path) for path, _ in tracks]
    if turntable_degrees is not None:
        paths.append(["camera", "position"])
    return paths


def _trie(paths: Sequence[Sequence[Union[str, int]]]) -> dict:
    """The paths as nested dicts of their parts; None where a path ends (the whole value there is set)."""
    root: dict = {}
    for parts in paths:
        node = root
        for i, p in enumerate(parts):
            if i == len(parts) - 1:
                node[p] = None
            else:
                child = node.get(p, {})
                if child is None:       # an earlier path sets the whole value this one goes into
                    break
                node[p] = node = child
    return root


def _kept(validated: Any, raw: Any) -> Any:
    """What stands for an untouched value: the validated model instance (or list of instances, or mesh
    array), which validation takes as it is; the raw JSON value otherwise (a number, a short list)."""
    if isinstance(validated, (BaseModel, np.ndarray)):
        return validated
    if isinstance(validated, (list, tuple)) and validated and all(isinstance(v, BaseModel) for v in validated):
        return list(validated)
    return raw


def _merge(validated: Any, raw: Any, trie: Optional[dict]) -> Any:
    if trie is None:
        return raw
    if isinstance(validated, BaseModel) and isinstance(raw, dict):
        fields = type(validated).model_fields       # a key that is no field is left for validation to refuse
        return {k: v if k not in fields else _merge(getattr(validated, k), v, trie[k]) if k in trie else
                _kept(getattr(validated, k), v) for k, v in raw.items()}
    if isinstance(validated, (list, tuple)) and isinstance(raw, list) and len(raw) == len(validated):
        return [_merge(validated[i], v, trie[i]) if i in trie else _kept(validated[i], v) for i, v in enumerate(raw)]
    return raw


def frame_input(base: Any, frame: dict, paths: Sequence[Sequence[Union[str, int]]]) -> dict:
    """The dict a frame's scene validates from: `frame` (`frame_scene`'s dict) with every value off the
    touched `paths` replaced by `base`'s validated value (base: the scene validated from the dict the
    frames were made of). Objects and lists on a path are rebuilt, so their own validators run again;
    the rest is reused as validated."""
    return _merge(base, frame, _trie(paths))


# ---------- the animated image ----------

MIME = {"webp": "image/webp", "apng": "image/apng", "gif": "image/gif"}

# Seconds per megapixel of all frames together, by (format, lossless or lossy, compression): one
# measurement of `encode_animation` on the 36 frames of docs/animation-request.json (240×160, 1.4 Mpx)
# on the 2-core box, shared, the README's figures come from, rounded up. WebP at compression small
# (method 6) searches each frame's difference to the last exhaustively: forty times fast's time. GIF has
# no compression knob (its cost is the palette search).
SECONDS_PER_MPIXEL = {
    ("webp", "lossless", "fast"): 0.5, ("webp", "lossless", "small"): 16.0,
    ("webp", "lossy", "fast"): 0.3, ("webp", "lossy", "small"): 14.0,
    ("apng", "lossless", "fast"): 0.3, ("apng", "lossless", "small"): 2.0,
    ("gif", "lossy", "fast"): 1.5, ("gif", "lossy", "small"): 1.5,
}


def encode_cost_s(fmt: str, quality, compression: str, frames: int, width: int, height: int) -> float:
    """Estimated seconds to write `frames` frames of width × height as `encode_animation` does."""
    kind = "lossless" if fmt == "apng" or (fmt == "webp" and quality is None) else "lossy"
    return SECONDS_PER_MPIXEL[fmt, kind, compression] * frames * width * height / 1e6


def encode_animation(frames: "np.ndarray", fmt: str, duration_ms: int, quality, compression: str) -> bytes:
    """One animated image of uint8 frames (n, h, w, 3 or 4), row 0 at the top, each shown duration_ms.

    fmt: webp (lossless when quality is None), apng (lossless), gif (each frame quantised to an adaptive
    palette of 256 colours by median cut, no dither); compression: fast or small, the PNG and WebP effort
    of `output.compression`. The writers may store identical consecutive frames as one frame of their summed
    duration (APNG and GIF do)."""
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    buf = io.BytesIO()
    common = {"save_all": True, "append_images": images[1:], "duration": duration_ms, "loop": 0}
    if fmt == "webp":
        lossy = {"lossless": False, "quality": quality} if quality is not None else {"lossless": True, "exact": True}
        images[0].save(buf, format="WEBP", method=_WEBP_METHOD[compression], **lossy, **common)
    elif fmt == "apng":
        images[0].save(buf, format="PNG", compress_level=_PNG_LEVEL[compression], **common)
    else:
        paletted = [im.convert("P", palette=Image.Palette.ADAPTIVE, colors=256, dither=Image.Dither.NONE)
                    for im in images]
        paletted[0].save(buf, format="GIF", **{**common, "append_images": paletted[1:]}, optimize=False)
    return buf.getvalue()
