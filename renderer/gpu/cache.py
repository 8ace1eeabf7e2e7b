"""The one cache policy of the renderer: least recently used out first, bounded in entries and bytes.

Every renderer cache (programs, geometry, textures, framebuffers, shadow
targets) is an `LRU`. Its values are GL objects (and the CPU arrays they
were made from), released when evicted.

A value used by the frame being prepared is *pinned* from the `get` that
returned it until `end_frame()`: a draw item still holds it, so evicting it
would release a buffer or program the frame is about to draw with. While a
frame is prepared the cache therefore evicts only values of earlier frames,
and may pass its bounds by what the frame itself needs (which the scene's
limits and its cost bound, `renderer.cost`). At `end_frame()` the pinned
values are measured again (geometry uploads attributes as programs ask for
them, textures grow by their mipmaps), a value larger than the whole byte
budget is released at once (it served its frame and is not kept), and the
least recently used values go until both bounds hold.
"""
from __future__ import annotations

import collections
from typing import Callable, Hashable, Iterator, Optional


class LRU:
    """A bounded mapping that releases the values it evicts.

    capacity: most entries; max_bytes: most bytes (None: entries only);
    size_of(value): the bytes a value holds (CPU arrays and GPU memory), or
    an estimate where the driver does not say. `release(value)` is called for
    every evicted value and on `clear()`. Counts hits, misses and evictions
    for /metrics.
    """

    def __init__(self, capacity: int, release: Callable[[object], None], max_bytes: Optional[int] = None,
                 size_of: Callable[[object], int] = lambda value: 0):
        self.capacity = capacity
        self.max_bytes = max_bytes
        self._release = release
        self._size_of = size_of
        self._items: "collections.OrderedDict[Hashable, object]" = collections.OrderedDict()
        self._sizes: dict[Hashable, int] = {}
        self._pinned: set[Hashable] = set()
        self.bytes = 0
        self.hits = 0
        self.misses = 0
        self.evictions = 0
        self.oversized = 0          # values released at the end of their frame for being over max_bytes alone

    def get(self, key: Hashable, make: Callable[[], object]):
        """The value of `key`, made on a miss; pinned until `end_frame()`."""
        try:
            value = self._items[key]
        except KeyError:
            self.misses += 1
            value = make()
            self._items[key] = value
            self._sizes[key] = size = int(self._size_of(value))
            self.bytes += size
            self._pinned.add(key)
            if self.max_bytes is None or size <= self.max_bytes:
                self._evict()       # one that will not be kept pushes nothing out for its frame
            return value
        self.hits += 1
        self._items.move_to_end(key)
        self._pinned.add(key)
        return value

    def end_frame(self) -> None:
        """The frame is drawn: measure what it used, drop what is too large to keep, evict to the bounds."""
        for key in self._pinned:
            if key in self._items:
                size = int(self._size_of(self._items[key]))
                self.bytes += size - self._sizes[key]
                self._sizes[key] = size
        self._pinned.clear()
        if self.max_bytes is not None:
            for key in [k for k, size in self._sizes.items() if size > self.max_bytes]:
                self.oversized += 1
                self._drop(key)
        self._evict()

    def _over(self) -> bool:
        return len(self._items) > self.capacity or (self.max_bytes is not None and self.bytes > self.max_bytes)

    def _evict(self) -> None:
        """Release least recently used values, never pinned ones, while over a bound."""
        # Nothing is evictable while the frame pins every value: without this test, each miss of a
        # frame that needs more values than the capacity would walk all of them (quadratic in the
        # frame's distinct values: 10,000 distinct boxes spent seconds here).
        if len(self._pinned) >= len(self._items) or not self._over():
            return
        for key in list(self._items):
            if not self._over():
                break
            if key not in self._pinned:
                self._drop(key)

    def _drop(self, key: Hashable) -> None:
        value = self._items.pop(key)
        self.bytes -= self._sizes.pop(key)
        self._pinned.discard(key)
        self.evictions += 1
        self._release(value)

    def keys(self) -> list[Hashable]:
        """The keys held, least recently used first."""
        return list(self._items)

    def values(self) -> Iterator[object]:
        return iter(list(self._items.values()))

    def __len__(self) -> int:
        return len(self._items)

    def __contains__(self, key) -> bool:
        return key in self._items

    def clear(self) -> None:
        while self._items:
            key, old = self._items.popitem(last=False)
            self._sizes.pop(key)
            self._release(old)
        self._pinned.clear()
        self.bytes = 0

    def stats(self) -> dict[str, int]:
        """size (entries), bytes, budget (max_bytes, 0 when unbounded), hits, misses, evictions."""
        return {"size": len(self._items), "bytes": self.bytes, "budget": self.max_bytes or 0, "hits": self.hits,
                "misses": self.misses, "evictions": self.evictions}
