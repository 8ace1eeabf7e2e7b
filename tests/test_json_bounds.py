"""app/json_bounds.py against a plain walk of the parsed value: same refusals, whatever the batches."""
from __future__ import annotations

import json
import random

import pytest

import app.json_bounds as jb
from app.json_bounds import ShapeRefused, ShapeScanner, list_bounds
from renderer.limits import Limits

# Small bounds, so that random documents of a few dozen values reach them.
LIMITS = Limits(max_triangles_per_mesh=2)
_KEYS = ["faces", "vertices", "uvs", "objects", "lights", "a", "b"]
_AWKWARD = ['a', '[', ']', '{', '}', ',', '"', '\\', ':', ' ', 'é', '\n']


@pytest.fixture(autouse=True)
def small_bounds(monkeypatch):
    monkeypatch.setattr(jb, "MAX_MEMBERS", 6)
    monkeypatch.setattr(jb, "MAX_ITEMS", 4)


def _text(rng: random.Random) -> str:
    """Strings full of what the scanner must not take for structure: brackets, quotes, backslashes."""
    return "".join(rng.choice(_AWKWARD) for _ in range(rng.randrange(6)))


def _value(rng: random.Random, depth: int = 0):
    t = rng.random()
    if depth > 5 or t < 0.3:
        return rng.choice([1, 2.5, None, True, _text(rng)])
    if t < 0.65:
        return [_value(rng, depth + 1) for _ in range(rng.randrange(9))]
    return {rng.choice(_KEYS + [_text(rng)]) + (str(i) if rng.random() < 0.3 else ""): _value(rng, depth + 1)
            for i in range(rng.randrange(9))}


def _violations(value, path=(), key=None) -> list[tuple]:
    """The locs of every list or object past its bound, by walking the parsed value."""
    bounds = list_bounds(LIMITS)
    out = []
    if isinstance(value, list):
        if len(value) > bounds.get(key, (jb.MAX_ITEMS,))[0]:
            out.append(path)
        for i, x in enumerate(value):
            out += _violations(x, path + (i,))
    elif isinstance(value, dict):
        if len(value) > jb.MAX_MEMBERS:
            out.append(path)
        for k, x in value.items():
            named = k if k.isascii() and k.isidentifier() and len(k) <= 64 else None
            out += _violations(x, path + ((named,) if named else ()), named)
    return out


@pytest.mark.parametrize("seed", range(4))
def test_the_scanner_refuses_what_a_walk_of_the_value_refuses(seed):
    rng = random.Random(seed)
    refused = 0
    for _ in range(500):
        value = {"root": _value(rng)} if rng.random() < 0.5 else _value(rng)
        if not isinstance(value, (list, dict)):
            continue
        text = json.dumps(value, ensure_ascii=rng.random() < 0.5, indent=rng.choice([None, 1])).encode()
        cuts = sorted(rng.sample(range(len(text) + 1), min(len(text) + 1, rng.randrange(1, 6))))
        scanner, got = ShapeScanner(LIMITS), None
        try:
            for a, b in zip([0] + cuts, cuts + [len(text)]):
                scanner.feed(text[a:b])
        except ShapeRefused as exc:
            got = tuple(exc.error["loc"][1:])
        expected = _violations(value)
        assert (got is None) == (not expected), (text[:300], expected, got)
        assert got is None or got in expected, (text[:300], expected, got)
        refused += got is not None
    assert refused > 100        # the documents do reach the bounds


def test_a_refusal_names_the_list_and_its_limit():
    body = b'{"objects": [{"shape": "mesh", "vertices": [[0, 0, 0]], "faces": [' + b"[0, 0, 0], " * 3 + b"[0, 0, 0]]}]}"
    with pytest.raises(ShapeRefused) as exc:
        ShapeScanner(LIMITS).feed(body)
    assert exc.value.error["loc"] == ("body", "objects", 0, "faces")
    assert exc.value.error["msg"] == "faces has more than 2 rows (max_triangles_per_mesh)"


def test_nesting_past_max_depth_is_refused_as_the_parser_would_word_it():
    with pytest.raises(ShapeRefused) as exc:
        ShapeScanner(Limits()).feed(b"[" * (jb.MAX_DEPTH + 1))
    assert "nested too deeply" in exc.value.error["msg"]


def test_what_is_not_json_is_left_to_the_parser():
    scanner = ShapeScanner(LIMITS)
    scanner.feed(b'{"a": 1}], [[[[[[1,1,1,1,1,1,1]')       # a closer outside every container
    scanner.feed(b",1" * 100)                                # nothing counted past that point
