"""The common base of every scene-model class: unknown fields are errors, reported in bounded form.

pydantic reports each unknown key of an object as an error of its own, after
validating the known ones: a million keys make a million errors (seconds and
gigabytes). An object with more keys than its model has fields holds at least
that many unknown keys, so it is refused first, in one error that names a few
of them. The same goes for tagged unions (`shape`, `type`): pydantic's own
error echoes the tag, twice; ours names a bounded prefix of it, once.
"""
from __future__ import annotations

import contextlib
import itertools
import reprlib
from typing import Any, Iterable, Iterator

from pydantic import BaseModel, ConfigDict, ValidationError, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

# Unknown keys named in the error, and the characters shown of each key or tag a client sent.
NAMED_KEYS = 5
ECHO_CHARS = 40


_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxlist, _REPR.maxtuple, _REPR.maxdict = 2, 4, 4, 4
_REPR.maxlong = _REPR.maxstring = _REPR.maxother = ECHO_CHARS


def echo(value: Any) -> str:
    """A client's value as a message shows it: a repr cut to about ECHO_CHARS characters."""
    if isinstance(value, str) and len(value) > ECHO_CHARS:
        return repr(value[:ECHO_CHARS]) + f"… ({len(value)} characters)"
    try:
        return _REPR.repr(value)
    except ValueError:  # an int past Python's limit on digits converted to text
        return "an integer of over 4300 digits"


def known_tag(data: Any, key: str, tags: Iterable[str], what: str) -> None:
    """Refuse a mapping whose `key` is present but not one of `tags`, naming a bounded prefix of it."""
    if not isinstance(data, dict) or key not in data:
        return
    tag = data[key]
    if isinstance(tag, str) and tag in tags:
        return
    expected = ", ".join(repr(t) for t in tags)
    raise PydanticCustomError("union_tag_invalid",
                              f"unknown {what} {echo(tag)}: expected one of: {', '.join(tags)}",
                              {"discriminator": repr(key), "expected_tags": expected})


def field_error(field: str, value: Any, message: str) -> ValidationError:
    """An error of `field` raised where the object around it is validated: its 422 names the field."""
    return ValidationError.from_exception_data("field", [InitErrorDetails(
        type=PydanticCustomError("value_error", message), loc=(field,), input=value)])


@contextlib.contextmanager
def errors_of(field: str, value: Any) -> Iterator[None]:
    """A ValueError raised within is the error of `field` (a model validator reading that one field, such as
    a payload it decodes), so that the 422 names the field the client wrote, not the object around it."""
    try:
        yield
    except ValidationError:
        raise
    except ValueError as exc:
        raise field_error(field, value, str(exc)) from None


class StrictModel(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_default=True)

    @model_validator(mode="before")
    @classmethod
    def _bounded_keys(cls, data: Any) -> Any:
        fields = cls.model_fields
        if isinstance(data, dict) and len(data) > len(fields):
            unknown = list(itertools.islice((k for k in data if k not in fields), NAMED_KEYS))
            count = len(data) - sum(1 for k in fields if k in data)
            names = ", ".join(echo(k) for k in unknown) + (", …" if count > len(unknown) else "")
            raise PydanticCustomError(
                "extra_forbidden", f"{count} unknown fields: {names} (this object takes {', '.join(fields)})",
                {"unknown": count})
        return data
