"""The main (forward) pass: every planned object with its specialised program, into the frame's target."""
from __future__ import annotations

from typing import Optional

import numpy as np
import moderngl

from ..frame_plan import Batch, FramePlan
from ..gpu.resources import InstanceLayout
from ..gpu.uniforms import f32, set_uniform


# What an instanced main-pass program reads per instance (material_pars, transform_pars_vertex).
INSTANCE_LAYOUT = InstanceLayout([("i_model", 16), ("i_normal_matrix", 9), ("i_ambient_term", 3),
                                  ("i_kd", 3), ("i_specular", 4)])


def object_uniforms(batch: Batch, k: int) -> None:
    """Per-object uniform writes of member k: transforms and material (a handful of writes)."""
    p = batch.program
    set_uniform(p, "u_model", f32(batch.models[k]))
    set_uniform(p, "u_normal_matrix", f32(batch.normals[k]))
    set_uniform(p, "u_ambient_term", tuple(batch.ambient[k]))
    set_uniform(p, "u_kd", tuple(batch.kd[k]))
    set_uniform(p, "u_ks", tuple(batch.ks[k]))
    set_uniform(p, "u_shininess", float(batch.shininess[k]))
    if batch.features.emission_map is not None:
        set_uniform(p, "u_emission_k", tuple(batch.emission[k]))


def instance_columns(batch: Batch, members: np.ndarray) -> dict[str, np.ndarray]:
    """INSTANCE_LAYOUT's columns of `members`: the matrices column-major, as GLSL reads them."""
    return {"i_model": batch.models[members].transpose(0, 2, 1).reshape(-1, 16),
            "i_normal_matrix": batch.normals[members].transpose(0, 2, 1).reshape(-1, 9),
            "i_ambient_term": batch.ambient[members], "i_kd": batch.kd[members],
            "i_specular": np.column_stack([batch.ks[members], batch.shininess[members]])}


def frame_uniforms(program: moderngl.Program, camera, lights_binding: int) -> None:
    set_uniform(program, "u_view_proj", f32(camera.view_proj))
    set_uniform(program, "u_view_forward", tuple(camera.forward))
    set_uniform(program, "u_depth_range", (camera.near, camera.far))
    block = program.get("Lights", None)
    if block is not None:
        block.binding = lights_binding


def draw(ctx: moderngl.Context, plan: FramePlan, lights_binding: int, shadow: Optional[object] = None) -> None:
    """Draw every batch into the bound framebuffer. shadow: the frame's `shadow_pass.ShadowFrame`,
    whose uniforms each program gets with its per-frame ones (its textures are bound already)."""
    seen: set[int] = set()
    culling = False
    made: list = []                       # the frame's instance buffers and vertex arrays
    try:
        for batch, members in plan.runs(lambda b: np.arange(len(b.index))):
            if id(batch.program) not in seen:
                frame_uniforms(batch.program, plan.camera, lights_binding)
                if shadow is not None:
                    shadow.program_uniforms(batch.program)
                seen.add(id(batch.program))
            if batch.textures is not None:
                batch.textures.apply(batch.program)
            k = members[0]
            ctx.front_face = "cw" if batch.mirrored[k] else "ccw"
            if batch.cull_back[k] != culling:
                culling = bool(batch.cull_back[k])
                (ctx.enable if culling else ctx.disable)(moderngl.CULL_FACE)
            if not batch.instanced:
                object_uniforms(batch, k)
                batch.vao.render()
                continue
            buf = INSTANCE_LAYOUT.upload(ctx, instance_columns(batch, members))
            made.append(buf)
            vaos = batch.geometry.instanced_arrays(batch.program, batch.features.shading == "flat", buf,
                                                   INSTANCE_LAYOUT)
            made.append(vaos)
            vaos.render(len(members))
    finally:
        ctx.front_face = "ccw"
        if culling:
            ctx.disable(moderngl.CULL_FACE)
        for res in made:
            res.release()
