"""A scene's budgets of decoded resources: texture images and mesh files, each decoded once.

While a `Scene` validates, its texture sources only read their images'
headers (renderer/scene/images.py) and keep them in the scene's
`SceneResources`; once every field has validated — the object and light
counts first, as they are cheap — the scene sums the decoded size of its
distinct images against `max_scene_texture_bytes` and only then decodes
each distinct image once, every texture holding that image sharing one
array. Mesh files (`data` strings) that repeat in a scene are parsed once,
and their bytes are summed against `max_scene_mesh_bytes` from the payload
lengths before any is parsed (`check_mesh_files`).

Outside a scene (a `TextureSource` or `Mesh` validated on its own) there is
no budget but the per-image and per-file limits, and images decode at once.
"""
from __future__ import annotations

import contextlib
import contextvars
from typing import Any, Iterator, Optional

from pydantic import ValidationError
from pydantic_core import InitErrorDetails, PydanticCustomError

from ..limits import get_limits
from .images import EncodedImage, read_image
from .payloads import payload_bytes

_current: contextvars.ContextVar[Optional["SceneResources"]] = contextvars.ContextVar("scene_resources",
                                                                                       default=None)


class SceneResources:
    """The images and mesh files of the scene being validated, one entry per distinct payload."""

    def __init__(self):
        self._images_by_text: dict[str, EncodedImage] = {}
        self._images_by_bytes: dict[bytes, EncodedImage] = {}
        self.meshes: dict[tuple[str, Optional[str]], tuple] = {}

    def image(self, data: str) -> EncodedImage:
        """The image of a texture's `image` string: its header read once per distinct string or bytes."""
        img = self._images_by_text.get(data)
        if img is None:
            img = read_image(data)
            # The same bytes written another way (a data URI or plain base64) are the same image.
            img = self._images_by_bytes.setdefault(img.raw, img)
            self._images_by_text[data] = img
        return img


def current() -> Optional[SceneResources]:
    """The resources of the scene validating in this context, or None outside a scene."""
    return _current.get()


@contextlib.contextmanager
def collecting() -> Iterator[SceneResources]:
    token = _current.set(SceneResources())
    try:
        yield _current.get()
    finally:
        _current.reset(token)


def _error(loc: tuple, kind: str, message: str, ctx: Optional[dict] = None) -> InitErrorDetails:
    return InitErrorDetails(type=PydanticCustomError(kind, message, ctx), loc=loc, input=None)


def _raise(errors: list[InitErrorDetails]) -> None:
    if errors:
        raise ValidationError.from_exception_data("Scene", errors)


def check_mesh_files(objects: list) -> None:
    """Sum the bytes of the distinct mesh files and companions among a scene's raw `objects` (before any
    is parsed).

    Raises a ValidationError naming (index, "mesh", "data") or (index, "mesh", "files", name) of the
    payload that passes `max_scene_mesh_bytes`; the caller validates the `objects` field, which
    prefixes the loc.
    """
    limit = get_limits().max_scene_mesh_bytes
    seen, total = set(), 0
    for i, obj in enumerate(objects):
        if not (isinstance(obj, dict) and obj.get("shape") == "mesh"):
            continue
        files = obj.get("files")
        payloads = [((i, "mesh", "data"), obj.get("data"))]
        if isinstance(files, dict):
            payloads += [((i, "mesh", "files", name), text) for name, text in files.items()]
        for loc, data in payloads:
            if not isinstance(data, str) or data in seen:
                continue
            seen.add(data)
            total += payload_bytes(data)
            if total > limit:
                _raise([_error(loc, "value_error",
                               f"the scene's distinct mesh files hold up to {total} bytes with this one, "
                               f"over the limit of {limit} bytes per scene", {"limit": limit})])


def decode_images(sources: list[tuple[tuple, Any]]) -> None:
    """Check the decoded size of the distinct images against the scene's budget, then decode each once.

    `sources` are (loc, texture source) in the scene's order; each source whose
    image waits (`source.pending_image`) gets its texels. Raises a ValidationError
    at the loc of the image that passes `max_scene_texture_bytes` (before decoding
    any), or at each image that fails to decode.
    """
    limit = get_limits().max_scene_texture_bytes
    waiting = [(loc, s, s.pending_image) for loc, s in sources if s.pending_image is not None]
    counted, total = set(), 0
    for loc, _, img in waiting:
        if id(img) in counted:
            continue
        counted.add(id(img))
        total += img.decoded_bytes
        if total > limit:
            _raise([_error(loc, "value_error",
                           f"this image ({img.width}×{img.height}) brings the scene's distinct texture images to "
                           f"{total} bytes decoded (RGBA, 4 bytes a texel), over the limit of {limit} bytes "
                           f"per scene", {"limit": limit})])
    errors, failed = [], set()
    for loc, source, img in waiting:
        if id(img) in failed:
            continue
        try:
            source.take_pixels(*img.decode())
        except ValueError as exc:
            failed.add(id(img))
            errors.append(_error(loc, "value_error", str(exc)))
    _raise(errors)
