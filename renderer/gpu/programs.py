"""Shader programs, compiled once per feature set and kept in a bounded LRU."""
from __future__ import annotations

import collections
from typing import Callable, Hashable

import moderngl

from .shader_source import compose, explain_compile_error


class ShaderCompileError(RuntimeError):
    """GLSL failed to compile or link: a bug in a chunk, never the user's input."""


def build_program(ctx: moderngl.Context, vertex: str, fragment: str, defines: dict[str, str]) -> moderngl.Program:
    vs, vfiles = compose(vertex, defines, "vertex")
    fs, ffiles = compose(fragment, defines, "fragment")
    try:
        return ctx.program(vertex_shader=vs, fragment_shader=fs)
    except moderngl.Error as exc:
        msg = explain_compile_error(str(exc), vfiles if "vertex_shader" in str(exc) else ffiles)
        raise ShaderCompileError(f"{vertex}/{fragment} with {sorted(defines)}: {msg}") from exc


class LRU:
    """A bounded mapping that releases GL objects it evicts.

    `release(value)` is called for every evicted value and on `clear()`.
    Counts hits, misses and evictions for /metrics.
    """

    def __init__(self, capacity: int, release: Callable[[object], None]):
        self.capacity = capacity
        self._release = release
        self._items: "collections.OrderedDict[Hashable, object]" = collections.OrderedDict()
        self.hits = 0
        self.misses = 0
        self.evictions = 0

    def get(self, key: Hashable, make: Callable[[], object]):
        try:
            value = self._items[key]
        except KeyError:
            self.misses += 1
            value = make()
            self._items[key] = value
            while len(self._items) > self.capacity:
                _, old = self._items.popitem(last=False)
                self.evictions += 1
                self._release(old)
            return value
        self.hits += 1
        self._items.move_to_end(key)
        return value

    def __len__(self) -> int:
        return len(self._items)

    def __contains__(self, key) -> bool:
        return key in self._items

    def clear(self) -> None:
        while self._items:
            _, old = self._items.popitem(last=False)
            self._release(old)

    def stats(self) -> dict[str, int]:
        return {"size": len(self._items), "hits": self.hits, "misses": self.misses, "evictions": self.evictions}
