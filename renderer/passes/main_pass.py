"""The main (forward) pass: every object with its specialised program."""
from __future__ import annotations

import dataclasses
from typing import Optional

import numpy as np
import moderngl

from ..features import Features
from ..gpu.resources import VertexArrays
from ..gpu.textures import ObjectTextures
from ..lights_block import ambient_sum


def _f32(m: np.ndarray) -> bytes:
    """Column-major float32 bytes of a matrix, as GLSL reads it."""
    return np.ascontiguousarray(m.T, dtype=np.float32).tobytes()


@dataclasses.dataclass
class DrawItem:
    """One object ready to draw. model: (4, 4) camera-relative, float64."""
    obj: object
    features: Features
    program: moderngl.Program
    vao: VertexArrays
    model: np.ndarray
    textures: Optional[ObjectTextures] = None     # texture and bump state, when the program reads any
    closed: bool = False                          # its surface bounds a solid (`Surface.closed`)
    cull_back: bool = False                       # closed and wholly beyond the near plane

    @property
    def front_face(self) -> str:
        """The winding of its outward faces: a mirroring transform reverses it."""
        return "cw" if np.linalg.det(self.model[:3, :3]) < 0 else "ccw"


def normal_matrix(model: np.ndarray) -> np.ndarray:
    """Inverse transpose of the 3×3 part, scaled to unit size (only directions matter)."""
    n = np.linalg.inv(model[:3, :3]).T
    return n / np.abs(n).max()


def _set(program: moderngl.Program, name: str, value) -> None:
    member = program.get(name, None)
    if member is None:
        return
    if isinstance(value, bytes):
        member.write(value)
    else:
        member.value = value


def object_uniforms(scene, item: DrawItem) -> None:
    """Per-object uniform writes: transforms and material (a handful of writes)."""
    p = item.program
    mat = item.obj.material
    amb = np.asarray(mat.emission) + np.asarray(mat.k_a()) * ambient_sum(scene)
    _set(p, "u_model", _f32(item.model))
    _set(p, "u_normal_matrix", _f32(normal_matrix(item.model)))
    _set(p, "u_ambient_term", tuple(np.minimum(amb, 1e30)))
    _set(p, "u_kd", tuple(min(c, 1e15) for c in mat.k_d()))
    _set(p, "u_ks", tuple(min(c, 1e15) for c in mat.k_s()))
    _set(p, "u_shininess", float(mat.shininess))


def frame_uniforms(program: moderngl.Program, camera, lights_binding: int) -> None:
    _set(program, "u_view_proj", _f32(camera.view_proj))
    _set(program, "u_view_forward", tuple(camera.forward))
    _set(program, "u_depth_range", (camera.near, camera.far))
    block = program.get("Lights", None)
    if block is not None:
        block.binding = lights_binding


def draw(ctx: moderngl.Context, scene, camera, items: list[DrawItem], lights_binding: int,
         program_setup=None) -> None:
    """`program_setup(program)`, when given, writes further per-frame uniforms (shadows)."""
    seen: set[int] = set()
    culling = False
    for item in items:
        if id(item.program) not in seen:
            frame_uniforms(item.program, camera, lights_binding)
            if program_setup is not None:
                program_setup(item.program)
            seen.add(id(item.program))
        object_uniforms(scene, item)
        if item.textures is not None:
            item.textures.apply(item.program)
        ctx.front_face = item.front_face
        if item.cull_back != culling:
            (ctx.enable if item.cull_back else ctx.disable)(moderngl.CULL_FACE)
            culling = item.cull_back
        item.vao.render()
    ctx.front_face = "ccw"
    if culling:
        ctx.disable(moderngl.CULL_FACE)


def cull_back_faces(closed: bool, corners: np.ndarray, camera) -> bool:
    """Whether an object's back faces can be culled: it is `closed` (`Surface.closed`) and
    all world corners (8, 3) of its bounds lie beyond the projection's near plane, so that
    no clipped front face can open a view of its inside (the far plane never can: a back
    face lies behind the front face a ray enters through)."""
    if not closed:
        return False
    depth = (corners - camera.eye) @ camera.forward
    near = camera.buffer_near
    return bool(depth.min() > near + 1e-3 * abs(near))
