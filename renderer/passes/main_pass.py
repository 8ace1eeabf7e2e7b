"""The main (forward) pass: every planned object with its specialised program, into the frame's target."""
from __future__ import annotations

from typing import Optional

import numpy as np
import moderngl

from ..frame_plan import DrawItem, FramePlan
from ..gpu.uniforms import f32, set_uniform
from ..lights_block import ambient_sum


def normal_matrix(model: np.ndarray) -> np.ndarray:
    """Inverse transpose of the 3×3 part, scaled to unit size (only directions matter)."""
    n = np.linalg.inv(model[:3, :3]).T
    return n / np.abs(n).max()


def object_uniforms(scene, item: DrawItem) -> None:
    """Per-object uniform writes: transforms and material (a handful of writes)."""
    p = item.program
    mat = item.obj.material
    amb = np.asarray(mat.emission) + np.asarray(mat.k_a()) * ambient_sum(scene)
    set_uniform(p, "u_model", f32(item.model))
    set_uniform(p, "u_normal_matrix", f32(normal_matrix(item.model)))
    set_uniform(p, "u_ambient_term", tuple(np.minimum(amb, 1e30)))
    set_uniform(p, "u_kd", tuple(min(c, 1e15) for c in mat.k_d()))
    set_uniform(p, "u_ks", tuple(min(c, 1e15) for c in mat.k_s()))
    set_uniform(p, "u_shininess", float(mat.shininess))


def frame_uniforms(program: moderngl.Program, camera, lights_binding: int) -> None:
    set_uniform(program, "u_view_proj", f32(camera.view_proj))
    set_uniform(program, "u_view_forward", tuple(camera.forward))
    set_uniform(program, "u_depth_range", (camera.near, camera.far))
    block = program.get("Lights", None)
    if block is not None:
        block.binding = lights_binding


def draw(ctx: moderngl.Context, plan: FramePlan, lights_binding: int, shadow: Optional[object] = None) -> None:
    """Draw every item into the bound framebuffer. shadow: the frame's `shadow_pass.ShadowFrame`,
    whose uniforms each program gets with its per-frame ones (its textures are bound already)."""
    seen: set[int] = set()
    culling = False
    for item in plan.items:
        if id(item.program) not in seen:
            frame_uniforms(item.program, plan.camera, lights_binding)
            if shadow is not None:
                shadow.program_uniforms(item.program)
            seen.add(id(item.program))
        object_uniforms(plan.scene, item)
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
