"""Writing uniforms: matrices as GLSL reads them, members a program may lack, uniform arrays."""
from __future__ import annotations

import moderngl
import numpy as np


def f32(m: np.ndarray) -> bytes:
    """Column-major float32 bytes of a matrix, as GLSL reads it."""
    return np.ascontiguousarray(m.T, dtype=np.float32).tobytes()


def set_uniform(program: moderngl.Program, name: str, value) -> None:
    """Write `value` (bytes or a plain value) to `name`, if the program has it (the compiler drops unread ones)."""
    member = program.get(name, None)
    if member is None:
        return
    if isinstance(value, bytes):
        member.write(value)
    else:
        member.value = value


def write_array(program: moderngl.Program, name: str, data: np.ndarray, item_bytes: int) -> None:
    """Write the first `array_length` items of `data` to a uniform array, if the program has it."""
    member = program.get(name, None)
    if member is None:
        return
    count = getattr(member, "array_length", 1)
    member.write(np.ascontiguousarray(data).tobytes()[:count * item_bytes])
