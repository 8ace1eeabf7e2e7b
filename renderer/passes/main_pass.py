"""The main (forward) pass: every planned object with its specialised program, into the frame's target."""
from __future__ import annotations

from typing import Optional

import numpy as np
import moderngl

from ..frame_plan import Batch, FramePlan
from ..scene.blending import blend_order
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
    if batch.features.blend is not None:
        set_uniform(p, "u_opacity", float(batch.opacity[k]))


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
    """Draw every batch into the bound framebuffer: the opaque objects in scene order, then the blended
    ones farthest first (`scene.blending`). shadow: the frame's `shadow_pass.ShadowFrame`, whose uniforms
    each program gets with its per-frame ones (its textures are bound already)."""
    state = _DrawState(ctx, plan, lights_binding, shadow)
    try:
        for batch, members in plan.runs(lambda b: np.arange(len(b.index)) if b.features.blend is None
                                        else np.zeros(0, dtype=np.int64)):
            state.draw(batch, members)
        order = blend_order(plan.scene)
        if order:
            _draw_blended(ctx, plan, order, state)
    finally:
        state.close()


def _draw_blended(ctx: moderngl.Context, plan: FramePlan, order: list[int], state: "_DrawState") -> None:
    """Each blended object (scene indices `order`, farthest first) over what is drawn: its depth first, so
    that its colour pass composites its nearest surface alone (depth test ≤), then its colour."""
    where = {int(i): (b, k) for b in plan.batches if b.features.blend is not None for k, i in enumerate(b.index)}
    fbo = ctx.fbo
    ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
    try:
        for i in order:
            if i not in where:
                continue                          # it covers no pixel (not planned)
            batch, k = where[i]
            members = np.array([k])
            fbo.color_mask = (False, False, False, False)
            fbo.use()
            ctx.disable(moderngl.BLEND)
            state.draw(batch, members)
            fbo.color_mask = (True, True, True, True)
            fbo.use()
            ctx.enable(moderngl.BLEND)
            ctx.depth_func = "<="
            state.draw(batch, members)
            ctx.depth_func = "<"
    finally:
        ctx.disable(moderngl.BLEND)
        ctx.depth_func = "<"
        fbo.color_mask = (True, True, True, True)
        fbo.use()


class _DrawState:
    """The GL state of one main pass as it draws: programs given their frame uniforms, culling, winding,
    and the frame's instance buffers and vertex arrays (released by `close`)."""

    def __init__(self, ctx: moderngl.Context, plan: FramePlan, lights_binding: int, shadow: Optional[object]):
        self.ctx, self.plan, self.lights_binding, self.shadow = ctx, plan, lights_binding, shadow
        self.seen: set[int] = set()
        self.culling = False
        self.made: list = []

    def draw(self, batch: Batch, members: np.ndarray) -> None:
        """Draw `members` of `batch`: one call, instanced or for its one member."""
        ctx = self.ctx
        if id(batch.program) not in self.seen:
            frame_uniforms(batch.program, self.plan.camera, self.lights_binding)
            if self.shadow is not None:
                self.shadow.program_uniforms(batch.program)
            self.seen.add(id(batch.program))
        if batch.textures is not None:
            batch.textures.apply(batch.program)
        k = members[0]
        ctx.front_face = "cw" if batch.mirrored[k] else "ccw"
        if batch.cull_back[k] != self.culling:
            self.culling = bool(batch.cull_back[k])
            (ctx.enable if self.culling else ctx.disable)(moderngl.CULL_FACE)
        if not batch.instanced:
            object_uniforms(batch, k)
            batch.vao.render()
            return
        buf = INSTANCE_LAYOUT.upload(ctx, instance_columns(batch, members))
        self.made.append(buf)
        vaos = batch.geometry.instanced_arrays(batch.program, batch.features.shading == "flat", buf, INSTANCE_LAYOUT)
        self.made.append(vaos)
        vaos.render(len(members))

    def close(self) -> None:
        self.ctx.front_face = "ccw"
        if self.culling:
            self.ctx.disable(moderngl.CULL_FACE)
        for res in self.made:
            res.release()
