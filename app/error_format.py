"""422 bodies in the client's words: pydantic's errors as one readable error per field the client wrote.

pydantic reports where its validators failed, not where the client wrote
the value: a union adds a segment per branch (`function-after[…]`,
`tuple[…]`), a tagged union the tag (`objects.0.sphere.material`), and a
union's every branch is an error of its own ("should be a valid number",
"should be a valid tuple"). Here each error's `loc` is walked along the
JSON schema of the model that was validated (the OpenAPI document's, with
this deployment's limits written in by app/schema_limits.py): property
names and list indices are kept, tags and branch labels dropped, and the
path stops at a union, whose branches' errors become one. Where the client
wrote one number for a triple (`"ambient": 1e400`), the path stops at the
number. `msg` says what the field accepts, from the same schema ("expected
a number ≥ 0, or three numbers r, g, b; got 'abc'"); the project's own
rule messages ("camera.target must differ from camera.position") are kept.

Each item is {type, loc, msg, ctx?}, `loc` prefixed with "body" as FastAPI
does. At most MAX_ERRORS fields are listed; when there were more, a last
item of type `too_many_errors` (loc ["body"]) says how many of pydantic's
errors were left out (`ctx.omitted`). `ctx` holds JSON scalars of a
field's single error.
"""
from __future__ import annotations

import copy
import functools
import math
from typing import Any, Optional

from pydantic import BaseModel, ValidationError

from renderer.limits import Limits, get_limits
from renderer.scene import Scene
from renderer.scene.base import echo
from renderer.scene.types import MAX_MAGNITUDE

# A 422 lists at most this many errors, then one item that counts the rest; no text in it is longer
# than MAX_ERROR_TEXT characters (a key of the body in `loc`, a message, a value of `ctx`).
MAX_ERRORS = 20
MAX_ERROR_TEXT = 1000
MAX_LOC_KEY = 64
# Fields named when a message lists an object's fields.
NAMED_FIELDS = 10

# pydantic's types of a value of the wrong kind or outside a bound: said as what the field accepts.
_FORM = frozenset({
    "float_type", "float_parsing", "int_type", "int_parsing", "int_from_float", "bool_type", "bool_parsing",
    "string_type", "bytes_type", "tuple_type", "list_type", "dict_type", "model_type", "model_attributes_type",
    "finite_number", "literal_error", "enum", "greater_than", "greater_than_equal", "less_than",
    "less_than_equal", "multiple_of", "string_too_short", "string_too_long", "string_pattern_mismatch",
    "none_required", "is_instance_of", "union_tag_not_found"})

# What the elements of a fixed-length list are called, by the field's name (and length where it varies).
# Colours (a number or a triple of non-negative numbers) are r, g, b; other triples x, y, z.
_COMPONENTS = {"attenuation": "c, l, q", "repeat": "s, t", "offset": "s, t", "pixels": "column, row",
               ("size", 2): "x, z"}
_COUNTS = {1: "one", 2: "two", 3: "three", 4: "four"}


def _cut(text: str, limit: int) -> str:
    return text if len(text) <= limit else text[:limit] + f"… ({len(text)} characters)"


# ---------------------------------------------------------------- the schema the client wrote to

class _Schema:
    """A model's JSON schema (with the deployment's limits) and its definitions, for walking paths."""

    def __init__(self, model: type[BaseModel], limits: Limits):
        schema = copy.deepcopy(_model_schema(model))
        self.defs = schema.pop("$defs", {})
        self.root = schema
        from .schema_limits import apply_limits   # here: app.settings is no import of a validation worker

        components = {**self.defs, "Scene": self.defs.get("Scene", schema)}
        apply_limits(components, limits)

    def resolve(self, node: Optional[dict]) -> Optional[dict]:
        while node is not None and "$ref" in node:
            local = {k: v for k, v in node.items() if k != "$ref"}
            node = {**self.defs[node["$ref"].rsplit("/", 1)[-1]], **local}
        return node

    def branches(self, node: dict) -> list[dict]:
        """The alternatives of an anyOf / oneOf other than null, resolved."""
        return [self.resolve(b) for b in node.get("anyOf") or node.get("oneOf") or () if b.get("type") != "null"]

    def properties(self, node: dict) -> dict:
        """The fields of an object, or of all its alternatives (a mesh: a file or arrays)."""
        props = dict(node.get("properties", {}))
        for b in self.branches(node):
            for k, v in self.properties(b).items():
                props.setdefault(k, v)
        return props

    def tags(self, node: dict) -> tuple[str, list[str]]:
        """A tagged union's tag field and its values, in the schema's order."""
        key = node["discriminator"]["propertyName"]
        return key, [self.properties(b)[key]["const"] for b in self.branches(node)]

    def locate(self, loc: tuple) -> tuple[list, list[dict], Optional[dict]]:
        """(the path the client wrote, the schema node of each of its prefixes: nodes[k] for path[:k],
        the object whose field the last key is).

        The walk stops at a union whose branch pydantic named (the field is the union) and at a key
        the schema does not have (an unknown field: the path ends with it)."""
        path: list = []
        node = self.root
        nodes = [node]
        owner = None
        i = 0
        while i < len(loc) and node is not None:
            seg = loc[i]
            node = self.resolve(node)
            if "discriminator" in node:
                mapping = node["discriminator"]["mapping"]
                if isinstance(seg, str) and seg in mapping:      # the tag pydantic adds: not the client's
                    node = self.resolve({"$ref": mapping[seg]})
                    i += 1
                    continue
            alternatives = self.branches(node)
            if alternatives:
                fits = [b for b in alternatives
                        if (isinstance(seg, str) and seg in self.properties(b))
                        or (isinstance(seg, int) and b.get("type") == "array")]
                if not fits:
                    if isinstance(seg, str) and all(b.get("type") == "object" for b in alternatives):
                        # A key none of an object's alternatives has (a mesh's file or arrays): unknown.
                        owner = {"type": "object", "properties": self.properties(node)}
                        path.append(seg)
                        nodes.append(None)
                    break               # else a branch label of a union: the union is the field
                node = fits[0]
                continue
            if isinstance(seg, str) and "properties" in node:
                owner, node = node, node["properties"].get(seg)
            elif isinstance(seg, int) and node.get("type") == "array":
                items = node.get("prefixItems")
                node = items[seg] if items and seg < len(items) else node.get("items")
            else:
                break
            path.append(seg)
            nodes.append(node)
            i += 1
        return path, nodes, owner

    # ------------------------------------------------------------ what a node accepts, in words

    def accepts(self, node: Optional[dict], name: Any = None, named: bool = True) -> str:
        """What a value of `node` may be, as a phrase ("a number ≥ 0, or three numbers r, g, b").

        name: the field's name (it names a triple's elements, and a list's items where `named`: the
        value is the field itself, not an element of it)."""
        node = self.resolve(node)
        if node is None:
            return "a known field"
        nullable = any(b.get("type") == "null" for b in node.get("anyOf") or ())
        if "discriminator" in node:
            key, tags = self.tags(node)
            text = f"an object whose {key} is one of: {', '.join(tags)}"
        elif self.branches(node) and "properties" not in node:
            alternatives = self.branches(node)
            if all(b.get("type") == "object" for b in alternatives):   # a mesh: a file or arrays
                text = self._single({"type": "object", "properties": self.properties(node)}, name, named)
            else:
                text = self._union(alternatives, name, named)
        else:
            text = self._single(node, name, named)
        return text + (", or null" if nullable else "")

    def _union(self, alternatives: list[dict], name: Any, named: bool) -> str:
        if len(alternatives) == 1:
            return self.accepts(alternatives[0], name, named)
        if any(b.get("type") == "number" for b in alternatives):     # an integer is a number too
            alternatives = [b for b in alternatives if not (b.get("type") == "integer" and _number(b) == "an integer")]
        scalars = [b for b in alternatives if b.get("type") in ("number", "integer")]
        parts = []
        for b in alternatives:
            items = b.get("prefixItems")
            if items and scalars and all(_same_number(x, scalars[0]) for x in items):
                # The triple of the scalar's numbers: its bound said once, by the scalar.
                colour = scalars[0].get("minimum") == 0
                parts.append(f"{_COUNTS.get(len(items), len(items))} numbers "
                             f"{'r, g, b' if colour and len(items) == 3 else _components(name, len(items))}")
            else:
                parts.append(self.accepts(b, name, named))
        return ", or ".join(dict.fromkeys(parts))

    def _single(self, node: dict, name: Any, named: bool) -> str:
        if "enum" in node:
            return "one of: " + ", ".join(_plain(v) for v in node["enum"])
        if "const" in node:
            return _plain(node["const"])
        kind = node.get("type")
        if kind == "boolean":
            return "true or false"
        if kind in ("number", "integer"):
            return _number(node)
        if kind == "string":
            lo, hi = node.get("minLength"), node.get("maxLength")
            size = f" of {lo} to {hi} characters" if lo and hi else f" of at most {hi} characters" if hi else ""
            about = node.get("description", "").split(". ")[0].rstrip(".")
            return f"a string{size}" + (f" ({about[:1].lower()}{about[1:]})" if about else "")
        if kind == "array":
            return self._array(node, name, named)
        if kind == "object" or "properties" in node:
            fields = list(self.properties(node))
            named = ", ".join(fields[:NAMED_FIELDS]) + (", …" if len(fields) > NAMED_FIELDS else "")
            return f"an object with the fields {named}" if fields else "an object"
        return "a valid value"

    def _array(self, node: dict, name: Any, named: bool) -> str:
        items = node.get("prefixItems")
        if items:
            n = len(items)
            count = _COUNTS.get(n, str(n))
            first = self.resolve(items[0])
            if all(_same_number(self.resolve(x), first) for x in items):
                bound = _number(first).partition(" ")[2].partition(" ")[2]   # "a number ≥ 0" → "≥ 0"
                word = "integers" if first.get("type") == "integer" else "numbers"
                return f"{count} {word} {_components(name, n)}" + (f", each {bound}" if bound else "")
            each = dict.fromkeys(self.accepts(x, named=False) for x in items)
            return f"{count} values, each " + " / ".join(each)
        item = self.resolve(node.get("items")) or {}
        lo, hi = node.get("minItems"), node.get("maxItems")
        if named and isinstance(name, str) and name.endswith("s"):
            noun = name
        else:
            numeric = [x.get("type") in ("number", "integer") for x in (self.branches(item) or [item])]
            noun = "numbers" if all(numeric) else "items"
        if lo and hi:
            size = f"{lo} to {hi} {noun}"
        elif hi is not None:
            size = f"at most {hi} {noun}"
        elif lo:
            size = f"at least {lo} {noun}"
        else:
            size = noun
        text = f"a list of {size}"
        if item.get("prefixItems") and noun == name:
            text += ", each " + self._array(item, name, False)
        return text


def _same_number(a: dict, b: dict) -> bool:
    keys = ("type", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum")
    return a.get("type") in ("number", "integer") and all(a.get(k) == b.get(k) for k in keys)


def _components(name: Any, n: int) -> str:
    names = _COMPONENTS.get((name, n)) or _COMPONENTS.get(name)
    if names and names.count(",") == n - 1:
        return names
    return {2: "x, y", 3: "x, y, z"}.get(n, "").strip() or f"(a list of {n})"


def _num(x: float) -> str:
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return f"{x:g}" if isinstance(x, float) else str(x)


def _number(node: dict) -> str:
    """"an integer from 1 to 4096", "a number ≥ 0", "a number > 0 and ≤ 90" (the magnitude rule, ±10¹⁵,
    is every number's and not said here)."""
    word = "an integer" if node.get("type") == "integer" else "a number"
    lo, lo_op = (node["minimum"], "≥") if "minimum" in node else (node.get("exclusiveMinimum"), ">")
    hi, hi_op = (node["maximum"], "≤") if "maximum" in node else (node.get("exclusiveMaximum"), "<")
    if lo is not None and lo <= -MAX_MAGNITUDE:
        lo = None
    if hi is not None and hi >= MAX_MAGNITUDE:
        hi = None
    if lo is not None and hi is not None:
        if lo_op == "≥" and hi_op == "≤":
            return f"{word} from {_num(lo)} to {_num(hi)}"
        return f"{word} {lo_op} {_num(lo)} and {hi_op} {_num(hi)}"
    if lo is not None:
        return f"{word} {lo_op} {_num(lo)}"
    if hi is not None:
        return f"{word} {hi_op} {_num(hi)}"
    return word


def _plain(v: Any) -> str:
    """A schema value in a list of choices: strings bare, numbers as numbers."""
    if isinstance(v, bool):
        return "true" if v else "false"
    return _num(v) if isinstance(v, (int, float)) else str(v)


@functools.lru_cache(maxsize=8)
def _model_schema(model: type[BaseModel]) -> dict:
    return model.model_json_schema()


@functools.lru_cache(maxsize=8)
def _schema(model: type[BaseModel], limits: Limits) -> _Schema:
    return _Schema(model, limits)


def prepare(model: type[BaseModel] = Scene) -> None:
    """Make `model`'s schema now (≈ 50 ms of held interpreter) rather than at its first invalid body.

    The server calls it at start-up (app/validation.py); a validation worker does not, so that its
    start stays as short as it was, and pays it at its first invalid body."""
    _model_schema(model)


# ---------------------------------------------------------------- the client's value, briefly

def shown(value: Any) -> str:
    """A value the client sent, as a message quotes it: JSON's words, short, no brackets."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, float):
        return "NaN" if math.isnan(value) else ("-" * (value < 0) + "Infinity") if math.isinf(value) else _num(value)
    if isinstance(value, (int, str)):
        return echo(value)
    if isinstance(value, (list, tuple)):
        if 2 <= len(value) <= 4 and all(isinstance(v, (int, float, str, bool)) or v is None for v in value):
            return ", ".join(shown(v) for v in value)
        return "an empty list" if not value else f"a list of {len(value)} item{'s' * (len(value) != 1)}"
    if isinstance(value, dict):
        return "an object" if value else "an empty object"
    return "a value of another kind"


_MISSING = object()


def _at(data: Any, path: list) -> tuple[int, Any]:
    """How much of `path` the client's data holds as containers, and the value at the end of it."""
    for k, seg in enumerate(path):
        if isinstance(data, dict) and isinstance(seg, str):
            if seg not in data:
                return len(path), _MISSING
            data = data[seg]
        elif isinstance(data, (list, tuple)) and isinstance(seg, int) and 0 <= seg < len(data):
            data = data[seg]
        elif isinstance(data, (dict, list, tuple)):
            return len(path), _MISSING
        else:
            return k, data         # a scalar where the validator went deeper (a triple from one number)
    return len(path), data


# ---------------------------------------------------------------- the errors

def _rule(msg: str) -> str:
    """A project validator's message without pydantic's prefix."""
    for prefix in ("Value error, ", "Assertion failed, "):
        if msg.startswith(prefix):
            return msg[len(prefix):]
    return msg


def _is_form(e: dict) -> bool:
    if e["type"] in ("too_short", "too_long"):
        return "field_type" in e.get("ctx", {})        # pydantic's own length errors; ours name the limit
    return e["type"] in _FORM


def _message(schema: _Schema, path: list, node: Optional[dict], owner: Optional[dict], errors: list[dict],
             value: Any) -> tuple[str, list]:
    """The message of one field's errors, and its path (a tag may extend it); owner: the object an
    unknown key was found in."""
    name = next((p for p in reversed(path) if isinstance(p, str)), None)
    first = errors[0]
    got = "" if value is _MISSING else f"; got {shown(value)}"
    if len(errors) == 1 and first["type"] == "union_tag_invalid" and node is not None:
        key, _ = schema.tags(schema.resolve(node))
        return _rule(first["msg"]), [*path, key]      # the tag's own field (renderer/scene/base.known_tag)
    if len(errors) == 1 and first["type"] == "union_tag_not_found" and node is not None:
        key, tags = schema.tags(schema.resolve(node))
        return f"required: one of: {', '.join(tags)}", [*path, key]
    if first["type"] == "extra_forbidden" and "unknown" not in first.get("ctx", {}):
        fields = list(schema.properties(owner)) if owner is not None else []
        takes = f"; this object takes {', '.join(fields[:NAMED_FIELDS])}{', …' * (len(fields) > NAMED_FIELDS)}"
        return f"unknown field {echo(path[-1])}{takes if fields else ''}", path
    named = bool(path) and isinstance(path[-1], str)
    if all(e["type"] == "missing" for e in errors):
        return f"required: {schema.accepts(node, name, named)}", path
    broken = [e for e in errors if not _is_form(e) and e["type"] != "missing"]
    rules = list(dict.fromkeys(_rule(e["msg"]) for e in broken))
    if rules and len(broken) == len(errors):
        return "; ".join(rules), path      # the project's own words: a rule broken, a limit passed
    text = f"expected {schema.accepts(node, name, named)}{got}"
    return text + (": " + "; ".join(rules) if rules else ""), path


def readable_errors(exc: ValidationError, data: Any = _MISSING, model: Optional[type[BaseModel]] = None) -> list[dict]:
    """exc's errors as JSON-safe dicts, one per field the client wrote (see the module's docstring).

    data: the value that was validated (to quote the client's values and find where a number stood for
    a triple); model: the model it was validated as (the Scene when absent)."""
    schema = _schema(model or Scene, get_limits())
    groups: dict[tuple, list] = {}
    raw = exc.errors(include_url=False, include_input=data is _MISSING)
    omitted = 0
    for i, e in enumerate(raw):
        path, nodes, owner = schema.locate(tuple(e["loc"]))
        if e["type"] == "missing" and path and isinstance(path[-1], int):
            # An element missing from a fixed-length list: the list is too short.
            path = path[:-1]
            e = {**e, "type": "too_short", "ctx": {"field_type": "Tuple"}}
        held, value = _at(data, path) if data is not _MISSING else (len(path), _MISSING)
        path = path[:held]
        if tuple(path) not in groups and len(groups) == MAX_ERRORS:
            # The rest are counted, not walked: a body of 10,000 wrong objects makes 50,000 errors, and
            # walking (or even keying) each would hold the interpreter for a second or more. The count
            # is pydantic's: a union's branches count one each.
            omitted = len(raw) - i
            break
        groups.setdefault(tuple(path), [path, nodes[len(path)], owner, value, []])
        groups[tuple(path)][4].append(e)
    out = []
    for path, node, owner, value, errors in groups.values():
        if value is _MISSING and data is _MISSING:
            shortest = min(errors, key=lambda e: len(e["loc"]))
            value = shortest.get("input", _MISSING)
        msg, path = _message(schema, path, node, owner, errors, value)
        loc = tuple(_cut(p, MAX_LOC_KEY) if isinstance(p, str) else p for p in path)
        item = {"type": errors[0]["type"], "loc": ("body",) + loc, "msg": _cut(msg, MAX_ERROR_TEXT)}
        if len(errors) == 1:
            ctx = {k: (v if isinstance(v, (int, float, bool)) or v is None else _cut(str(v), MAX_ERROR_TEXT))
                   for k, v in errors[0].get("ctx", {}).items() if k != "error"}
            if ctx:
                item["ctx"] = ctx
        out.append(item)
    if omitted:
        out.append({"type": "too_many_errors", "loc": ("body",), "ctx": {"omitted": omitted},
                    "msg": f"{omitted} more error{'s' * (omitted > 1)} not listed (the first {MAX_ERRORS} are above)"})
    return out
