"""JSON-schema alternatives: one scene model published as a `oneOf` of the shapes it accepts.

A mesh is inline arrays *or* a file; a texture source is an image *or* a
procedural. The model classes validate each of these as one class with
optional fields and a cross-field check, because that check gives the
messages a client needs ("give either `data` or `vertices`/`faces`, not
both") and the library and renderer keep one type (`Mesh`, `Texture`) to
hold. Validating through a pydantic union of two strict models instead
would replace those messages with one "extra inputs are not permitted"
per branch and split the type the renderer reads.

The schema, though, is better written as the alternatives themselves: two
object schemas with the fields each one takes and the ones it needs
required, in a `oneOf`, which client generators turn into two classes
(`MeshFile` | `MeshArrays`). An anyOf of partial fragments whose other
fields are typed `null` beside one object with every field optional is
not something they can model. So `OneOfSchema` below derives, from the
model's own fields (descriptions and constraints are written once, on the
model), a small pydantic model per alternative, used for the JSON schema
only, and the model's `__get_pydantic_json_schema__` publishes
`oneOf: [$ref Alternative1, $ref Alternative2]` in its place.

The alternatives leave out the other branch's fields entirely (extra
fields are refused, as on every scene model), where the validator also
takes them as an explicit `null`: a document that sends them is valid but
never needs to, and a generated class with a field that can only be
`null` would be noise.
"""
from __future__ import annotations

import types
import typing
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel, Field, create_model
from pydantic_core import core_schema

from .base import StrictModel


@dataclass(frozen=True)
class Alternative:
    """One branch: its schema name, what it is, the fields it needs and those it does not take; types: (field,
    schema model) pairs where the branch takes only one alternative of a field's type (a normal map is an
    image source)."""

    name: str
    description: str
    required: tuple[str, ...]
    leaves_out: tuple[str, ...]
    types: tuple[tuple[str, Any], ...] = ()


def _without_none(annotation: Any) -> Any:
    """`Optional[X]` → `X` (the field is required in this alternative)."""
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) == 1:
            return args[0]
        return typing.Union[tuple(args)]
    return annotation


def alternative_model(model: type[BaseModel], alt: Alternative) -> type[BaseModel]:
    """A model with `model`'s fields less `alt.leaves_out`, `alt.required` required; for the schema only."""
    missing = [n for n in (*alt.required, *alt.leaves_out) if n not in model.model_fields]
    if missing:
        raise TypeError(f"{alt.name}: {model.__name__} has no field {missing[0]!r}")
    fields: dict[str, Any] = {}
    narrowed = dict(alt.types)
    for name, info in model.model_fields.items():
        if name in alt.leaves_out:
            continue
        if name in narrowed:
            fields[name] = (narrowed[name], Field(description=info.description))
        elif name in alt.required:
            fields[name] = (_without_none(info.annotation), Field(description=info.description))
        else:
            fields[name] = (info.annotation, info)
    return create_model(alt.name, __base__=StrictModel, __doc__=alt.description, __module__=model.__module__,
                        **fields)


def _as_definition(model: type[BaseModel]) -> core_schema.CoreSchema:
    """`model` as a reference to its definition, so that the schema names it (`$ref`) instead of inlining it."""
    schema = model.__pydantic_core_schema__
    if schema["type"] == "definitions":       # a model that uses a model twice carries its definitions
        inner = schema["schema"]
        return core_schema.definitions_schema(core_schema.definition_reference_schema(inner["ref"]),
                                              [inner, *schema["definitions"]])
    return core_schema.definitions_schema(core_schema.definition_reference_schema(schema["ref"]), [schema])


class OneOfSchema(StrictModel):
    """Base of a scene model whose JSON schema is the `oneOf` of its `schema_alternatives`.

    Validation is untouched: the model validates as before; only
    `model_json_schema()` (and so the OpenAPI document) changes. Every
    subclass declares its own alternatives (a subclass has other fields,
    so its branches are other schemas with other names).
    """

    schema_alternatives: typing.ClassVar[tuple[Alternative, ...]] = ()
    _schema_models: typing.ClassVar[tuple[type[BaseModel], ...]] = ()

    @classmethod
    def __pydantic_init_subclass__(cls, **kwargs: Any) -> None:
        super().__pydantic_init_subclass__(**kwargs)
        if "schema_alternatives" not in cls.__dict__ or len(cls.schema_alternatives) < 2:
            raise TypeError(f"{cls.__name__} must declare its own schema_alternatives (two or more)")
        cls._schema_models = tuple(alternative_model(cls, a) for a in cls.schema_alternatives)

    @classmethod
    def __get_pydantic_json_schema__(cls, _schema, handler):
        schema: dict[str, Any] = {"oneOf": [handler(_as_definition(m)) for m in cls._schema_models],
                                  "title": cls.__name__}
        if cls.__doc__:
            schema["description"] = " ".join(cls.__doc__.split())
        return schema
