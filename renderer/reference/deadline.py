"""The reference render's deadline, checked inside its inner loops.

A render's work is not proportional to its rays: a mesh whose triangles
all overlap defeats the bounding-volume hierarchy, and one chunk of 65,536
rays then tests every triangle (300 k identical triangles took minutes per
chunk). So the deadline is checked where the work is: at every node of the
hierarchy's build and traversal, for every shadow caster, for every object
of a chunk. Each check is a clock read, and no loop body between two checks
lasts longer than a few tens of milliseconds, so a render stops well within
a second of its deadline.

Before it traces, a render whose meshes alone price it past the deadline
(`TriangleMesh.trace_seconds`) stops with `ReferenceTooCostly`: the
service answers that as a 422 in seconds rather than a 503 at the limit.

`render_reference` opens a `scope` with its deadline; code below it calls
`check()` without the deadline being passed through every signature. The
scope is a context variable, so concurrent renders (the reference pool's
threads) each see their own.
"""
from __future__ import annotations

import contextlib
import contextvars
import time
from typing import Iterator, Optional


class ReferenceTimeout(RuntimeError):
    """The reference render passed its deadline."""


class ReferenceTooCostly(RuntimeError):
    """Before tracing: the meshes' hierarchies price the render past its deadline.

    index: the scene object whose mesh costs the most; seconds: the estimate;
    left: the seconds the deadline left.
    """

    def __init__(self, message: str, index: int, seconds: float, left: float):
        super().__init__(message)
        self.index, self.seconds, self.left = index, seconds, left


_deadline: "contextvars.ContextVar[Optional[float]]" = contextvars.ContextVar("reference_deadline", default=None)


@contextlib.contextmanager
def scope(deadline: Optional[float]) -> Iterator[None]:
    """Within the block, `check()` raises once time.monotonic() passes `deadline` (None: never)."""
    token = _deadline.set(deadline)
    try:
        yield
    finally:
        _deadline.reset(token)


def left() -> Optional[float]:
    """Seconds until the deadline of the current scope (None: no deadline)."""
    deadline = _deadline.get()
    return None if deadline is None else deadline - time.monotonic()


def check() -> None:
    deadline = _deadline.get()
    if deadline is not None and time.monotonic() > deadline:
        raise ReferenceTimeout("the reference render passed its time limit")
