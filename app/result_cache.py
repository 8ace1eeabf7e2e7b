"""ETags from the canonical scene, and a bounded in-memory cache of recent images.

Renders are deterministic: the same validated scene on the same renderer
gives the same bytes. The ETag hashes the validated model's canonical JSON
dump (defaults filled in, numbers normalised), salted with the service
version and the GL renderer, so `{"objects": [{"shape": "sphere"}]}` and the
same scene with every default spelt out share one ETag.
"""
from __future__ import annotations

import collections
import hashlib
from dataclasses import dataclass
from typing import Optional

from renderer.scene import Scene


def scene_etag(scene: Scene, salt: str) -> str:
    h = hashlib.blake2b(digest_size=16, person=b"shaded-etag")
    h.update(salt.encode())
    h.update(b"\0")
    h.update(scene.model_dump_json().encode())
    return f'"{h.hexdigest()}"'


def etag_matches(if_none_match: Optional[str], etag: str) -> bool:
    """RFC 9110 weak comparison of the entity tags listed in If-None-Match against our ETag.

    `*` names no tag: whether it matches depends on the resource having a current
    representation, which the caller knows (app/routes/render.py says why /render has none).
    """
    if not if_none_match:
        return False
    return any(tag.strip().removeprefix("W/") == etag for tag in if_none_match.split(","))


@dataclass(frozen=True)
class CachedImage:
    body: bytes
    media_type: str
    features: str
    warnings: str = ""                 # X-Render-Warnings, when the render had any


class ResultCache:
    """Least-recently-used images up to `max_bytes` in total (0 keeps nothing)."""

    def __init__(self, max_bytes: int):
        self.max_bytes = max_bytes
        self._items: "collections.OrderedDict[str, CachedImage]" = collections.OrderedDict()
        self.bytes = 0

    def get(self, etag: str) -> Optional[CachedImage]:
        item = self._items.get(etag)
        if item is not None:
            self._items.move_to_end(etag)
        return item

    def put(self, etag: str, item: CachedImage) -> None:
        if len(item.body) > self.max_bytes or etag in self._items:
            return
        self._items[etag] = item
        self.bytes += len(item.body)
        while self.bytes > self.max_bytes:
            _, old = self._items.popitem(last=False)
            self.bytes -= len(old.body)

    def __len__(self) -> int:
        return len(self._items)
