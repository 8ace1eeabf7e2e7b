"""Bounds on a JSON body's shape, checked on the raw bytes as they arrive, before any parse.

`json.loads` costs time and memory in proportion to the values it builds (a
63 MB body of `[1, 2, 3],` rows makes ≈ 800 MB of lists and takes seconds,
holding the GIL throughout), so a count limit checked on the parsed value
comes too late for the longest lists. `ShapeScanner` reads the bytes in
batches, vectorised with numpy, and tracks for every open array and object
how many items it holds so far; it refuses, as soon as the bytes arrive and
for about 10 ms per megabyte:

- a mesh's `faces` with more rows than max_triangles_per_mesh, and its
  `vertices`, `normals`, `uvs` or `colors` with more rows than that many
  faces can index;
- `objects` and `lights` longer than sixteen times the scene's limits
  (shorter ones are the scene model's to count and word: its pre-checks
  count them before validating an item);
- any other list with more than MAX_ITEMS items or any object with more than
  MAX_MEMBERS members (no scene has either), and a nesting deeper than
  MAX_DEPTH.

It does not validate JSON: a body that is not JSON is the parser's to
describe. Its errors are pydantic-style dicts with a `loc` that names the
list (indices of lists, keys of objects).
"""
from __future__ import annotations

import re
from typing import Optional

import numpy as np

from renderer.limits import Limits

# No JSON value of a scene nests deeper than 7 (objects → box → texture → procedural → colors → colour).
MAX_DEPTH = 32
# The scene model's widest object has 14 fields and its longest list other than the keyed
# ones of `list_bounds` is a 16-number matrix (tests/test_hostile_http.py checks both).
MAX_MEMBERS = 64
MAX_ITEMS = 64

_OPEN_ARRAY, _OPEN_OBJECT, _CLOSE_ARRAY, _CLOSE_OBJECT, _COMMA = 1, 2, 3, 4, 5
# bytes.translate maps every byte to its token kind (0: not structural) at memory speed.
_KIND_TABLE = bytes(dict(zip(b"[{]},", (_OPEN_ARRAY, _OPEN_OBJECT, _CLOSE_ARRAY, _CLOSE_OBJECT, _COMMA)))
                    .get(c, 0) for c in range(256))
_DELTA = np.array([0, 1, 1, -1, -1, 0], dtype=np.int8)
_QUOTE, _BACKSLASH = ord('"'), ord("\\")
_KEY_BEFORE = re.compile(rb'[\s{,]"([A-Za-z_][A-Za-z0-9_]{0,63})"\s*:\s*\Z')
_LOOKBACK = 128


def list_bounds(limits: Limits) -> dict[str, tuple[int, str]]:
    """By key, the lists that may be longer than MAX_ITEMS: (most items, what bounds them)."""
    tris = limits.max_triangles_per_mesh
    rows = 3 * tris
    return {"faces": (tris, "rows (max_triangles_per_mesh)"),
            **{k: (rows, f"rows ({tris} triangles, max_triangles_per_mesh, index at most {rows} vertices)")
               for k in ("vertices", "normals", "uvs", "colors")},
            # Sixteen times the scene model's own limit: a list that long is refused here, before it
            # is parsed (5 M items of `1,` made ≈ 200 MB of Python objects); shorter ones reach the
            # model, which counts them before validating an item and words the refusal.
            "objects": (16 * max(limits.max_objects, 1), f"items; the limit is {limits.max_objects} objects"),
            "lights": (16 * max(limits.max_lights, 1), f"items; the limit is {limits.max_lights} lights"),
            # camera.fit's object indices: one per object at most.
            "fit": (max(limits.max_objects, 1), f"items; the scene has at most {limits.max_objects} objects")}


class ShapeRefused(ValueError):
    """The body's shape passes a bound; `error` is one pydantic-style error dict."""

    def __init__(self, error: dict):
        super().__init__(error["msg"])
        self.error = error


class _Open:
    """An array or object still open at the end of a batch."""

    __slots__ = ("kind", "key", "path", "commas")

    def __init__(self, kind: int, key: Optional[str], path: tuple, commas: int):
        self.kind, self.key, self.path, self.commas = kind, key, path, commas


class ShapeScanner:
    """Feed the body's bytes in order (`feed`); raises ShapeRefused when a bound is passed."""

    def __init__(self, limits: Limits):
        self._bounds = list_bounds(limits)
        self._smallest = min(MAX_MEMBERS, MAX_ITEMS, *(b for b, _ in self._bounds.values()))
        self._in_string = False
        self._escape = False        # the last batch ended on an odd run of backslashes
        self._stack: list[_Open] = []
        self._tail = b""            # the last bytes seen, for the key in front of a list
        self._broken = False        # not JSON: the parser will say where

    def feed(self, data: bytes) -> None:
        if not data or self._broken:
            return
        kinds = np.frombuffer(data.translate(_KIND_TABLE), dtype=np.int8)
        pos = np.flatnonzero(kinds)
        if self._in_string or data.find(b'"') >= 0:
            quotes = self._real_quotes(np.frombuffer(data, dtype=np.uint8))
            if pos.size and quotes.size:
                pos = pos[((np.searchsorted(quotes, pos) + self._in_string) & 1) == 0]
            elif self._in_string:
                pos = pos[:0]
            self._in_string ^= bool(quotes.size & 1)
        else:
            self._escape = False    # outside strings a backslash is not JSON: the parser will say so
        if pos.size:
            self._tokens(data, pos, kinds[pos])
        self._tail = (self._tail + data[-_LOOKBACK:])[-_LOOKBACK:]

    def _real_quotes(self, b: np.ndarray) -> np.ndarray:
        """Positions of the quotes that open or close strings (not escaped by an odd run of backslashes)."""
        quotes = np.flatnonzero(b == _QUOTE)
        bs = np.flatnonzero(b == _BACKSLASH)
        escape_in = self._escape
        if bs.size:
            starts = bs[np.r_[True, np.diff(bs) != 1]]
            ends = bs[np.r_[np.diff(bs) != 1, True]]
            lengths = ends - starts + 1
            if escape_in and starts[0] == 0:
                lengths[0] += 1
            last = len(b) - 1
            self._escape = bool(ends[-1] == last and lengths[-1] & 1)
        else:
            self._escape = False
        if not quotes.size or not (bs.size or escape_in):
            return quotes
        escaped = np.zeros(quotes.size, dtype=bool)
        if bs.size:
            i = np.searchsorted(ends, quotes - 1)
            i = np.minimum(i, ends.size - 1)
            escaped = (ends[i] == quotes - 1) & (lengths[i] & 1 == 1)
        if escape_in and quotes[0] == 0:
            escaped[0] = True
        return quotes[~escaped]

    def _tokens(self, data: bytes, pos: np.ndarray, kind: np.ndarray) -> None:
        """Count the items of every array and object the batch's tokens (positions, kinds) touch."""
        closing = (kind == _CLOSE_ARRAY) | (kind == _CLOSE_OBJECT)
        after = len(self._stack) + np.cumsum(_DELTA[kind], dtype=np.int32)   # depth after each token
        level = after + closing                                              # the container it belongs to
        if level.min() <= 0:
            # A comma or a bracket outside every container: not JSON, the parser will say so.
            self._broken = True
            return
        if after.max() > MAX_DEPTH:
            raise ShapeRefused({"type": "json_invalid", "loc": ("body",),
                                "msg": f"invalid JSON: nested too deeply (more than {MAX_DEPTH} levels)"})
        # Grouped by level (a radix sort of small integers), each level's tokens read in order:
        # open, commas, close, open, ... ; a level whose first token is not an opener continues
        # a container opened in an earlier batch.
        order = np.argsort(level.astype(np.int8), kind="stable")
        n = order.size
        kd = kind[order]
        lv = level[order]
        opening = kd <= _OPEN_OBJECT
        start_mask = opening.copy()
        start_mask[0] = True
        start_mask[1:] |= lv[1:] != lv[:-1]
        starts = np.flatnonzero(start_mask)            # each segment's first token (sorted order)
        last = np.r_[starts[1:], n] - 1
        closed = (kd[last] == _CLOSE_ARRAY) | (kd[last] == _CLOSE_OBJECT)
        carried = ~opening[starts]
        commas = (last - starts + 1) - opening[starts] - closed
        seg_level = lv[starts]
        totals = commas.copy()
        for s in np.flatnonzero(carried):
            totals[s] += self._stack[seg_level[s] - 1].commas
        ps = pos[order]
        view = _View(self, data, lv, kd, ps, starts, carried, commas)
        for s in np.flatnonzero(totals >= self._smallest):
            kind_s, key = view.kind_key(int(s))
            bound, what = self._bound(kind_s, key)
            if totals[s] >= bound:
                raise ShapeRefused(self._too_long(view.path(int(s)), kind_s, key, bound, what))
        depth = int(after[-1])
        stack = self._stack[:depth]
        for level_ in range(1, depth + 1):
            g = np.searchsorted(seg_level, level_, side="right") - 1   # the level's last segment
            if g < 0 or seg_level[g] != level_:
                continue                                               # untouched by this batch
            if carried[g]:
                old = stack[level_ - 1]     # a new entry: the batch's paths read the old counts
                stack[level_ - 1] = _Open(old.kind, old.key, old.path, old.commas + int(commas[g]))
            else:
                k, key = view.kind_key(int(g))
                entry = _Open(k, key, view.path(int(g)), int(commas[g]))
                if level_ <= len(stack):
                    stack[level_ - 1] = entry
                else:
                    stack.append(entry)
        self._stack = stack

    def _bound(self, kind: int, key: Optional[str]) -> tuple[int, str]:
        if kind == _OPEN_OBJECT:
            return MAX_MEMBERS, "members (no object of a scene has as many)"
        return self._bounds.get(key, (MAX_ITEMS, "items (no other list of a scene has as many)"))

    @staticmethod
    def _too_long(path: tuple, kind: int, key: Optional[str], bound: int, what: str) -> dict:
        name = key if key is not None else ("an object" if kind == _OPEN_OBJECT else "a list")
        return {"type": "too_long", "loc": ("body", *path), "msg": f"{name} has more than {bound} {what}",
                "ctx": {"max_length": bound}}


class _View:
    """One batch's tokens sorted by level, and the questions the scanner asks of them."""

    def __init__(self, sc: ShapeScanner, data: bytes, lv, kd, ps, starts, carried, commas):
        self.sc, self.data, self.lv, self.kd, self.ps = sc, data, lv, kd, ps
        self.starts, self.carried, self.commas = starts, carried, commas
        self.seg_level = lv[starts]

    def kind_key(self, s: int) -> tuple[int, Optional[str]]:
        if self.carried[s]:
            entry = self.sc._stack[self.seg_level[s] - 1]
            return entry.kind, entry.key
        t = self.starts[s]
        return int(self.kd[t]), self._key_before(int(self.ps[t]))

    def _key_before(self, p: int) -> Optional[str]:
        window = self.data[max(p - _LOOKBACK, 0):p]
        if p < _LOOKBACK:
            window = (self.sc._tail + window)[-_LOOKBACK:]
        m = _KEY_BEFORE.search(window)
        return m.group(1).decode() if m else None

    def path(self, s: int) -> tuple:
        """The keys and indices from the body to segment s's container."""
        level = int(self.seg_level[s])
        if self.carried[s]:
            return self.sc._stack[level - 1].path
        if level == 1:
            return ()
        p = int(self.ps[self.starts[s]])
        # The parent: the last segment one level up that starts before p.
        lo = np.searchsorted(self.seg_level, level - 1, side="left")
        hi = np.searchsorted(self.seg_level, level - 1, side="right")
        if lo == hi:
            parent_path, parent_kind, before = self._carried_parent(level - 1, p)
        else:
            seg_pos = self.ps[self.starts[lo:hi]]
            j = lo + int(np.searchsorted(seg_pos, p, side="right")) - 1
            j = max(j, lo)      # before the level's first token: the carried container holds p
            parent_path = self.path(j)
            parent_kind, _ = self.kind_key(j)
            t0 = self.starts[j]
            t1 = self.starts[j + 1] if j + 1 < len(self.starts) else len(self.lv)
            toks = slice(t0, t1)
            before = int(np.count_nonzero((self.kd[toks] == _COMMA) & (self.ps[toks] < p)))
            if self.carried[j]:
                before += self.sc._stack[level - 2].commas
        if parent_kind == _OPEN_OBJECT:
            key = self._key_before(p)
            return parent_path + ((key,) if key is not None else ())
        return parent_path + (before,)

    def _carried_parent(self, level: int, p: int) -> tuple[tuple, int, int]:
        entry = self.sc._stack[level - 1]
        return entry.path, entry.kind, entry.commas
