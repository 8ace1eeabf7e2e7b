"""The shadow passes: a depth buffer from each shadowed light (or planar masks), and their uniforms.

`render` runs before the main pass and returns a `ShadowFrame` (None when
no light casts a shadow: then nothing is drawn, bound or set). The frame
binds its textures to units `SHADOW_UNIT_BASE + k` and writes the shadow
uniforms of each main-pass program that reads them.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import moderngl

from .. import culling
from ..shadows import buffers
from ..shadows.planar import light_vector
from ..frame_plan import FramePlan
from ..gpu.programs import Programs
from ..gpu.resources import InstanceLayout
from ..gpu.targets import ShadowTargets
from ..gpu.uniforms import f32, write_array
from ..scene import DirectionalLight, PointLight
from . import planar_pass

# Texture units of the shadow buffers (or planar masks): k-th shadowed light at BASE + k.
SHADOW_UNIT_BASE = 3   # after the colour (0), bump (1) and emission (2) texture units


@dataclasses.dataclass
class ShadowFrame:
    """What the main pass needs of this frame's shadows. Lists run over the global shadow index k."""
    technique: str                       # map | planar
    lights: list                         # the shadowed lights
    textures: list                       # map: one depth texture per light; planar: one mask per 4 lights
    setups: list                         # map: MapSetup per light; planar: []
    light_vectors: np.ndarray            # (S, 4) camera-relative
    normal_offset: float
    explicit_bias: float
    pcf_radius: float

    def bind_textures(self) -> None:
        for i, tex in enumerate(self.textures):
            tex.use(location=SHADOW_UNIT_BASE + i)

    def program_uniforms(self, program: moderngl.Program) -> None:
        """Write the shadow uniforms `program` reads (programs of non-receivers read none)."""
        n = len(self.lights)
        write_array(program, "u_shadow_light", self.light_vectors.astype(np.float32), 16)
        if self.technique == "planar":
            write_array(program, "u_planar_mask",
                        np.arange(SHADOW_UNIT_BASE, SHADOW_UNIT_BASE + len(self.textures), dtype=np.int32), 4)
            return
        write_array(program, "u_shadow_map", np.arange(SHADOW_UNIT_BASE, SHADOW_UNIT_BASE + n, dtype=np.int32), 4)
        write_array(program, "u_shadow_matrix",
                    np.stack([np.ascontiguousarray(s.matrix.T) for s in self.setups]).astype(np.float32), 64)
        write_array(program, "u_shadow_params", np.array(
            [[s.texel_scale, self.normal_offset, self.explicit_bias, 1.0 / s.tile] for s in self.setups],
            dtype=np.float32), 16)
        write_array(program, "u_shadow_axis", np.array([s.depth_axis for s in self.setups], dtype=np.float32), 12)
        write_array(program, "u_shadow_depth_range",
                    np.array([s.depth_range for s in self.setups], dtype=np.float32), 8)
        member = program.get("u_pcf_radius", None)
        if member is not None:
            member.value = float(self.pcf_radius)


def render(ctx: moderngl.Context, plan: FramePlan, programs: Programs, targets: ShadowTargets,
           max_texture_size: int) -> ShadowFrame | None:
    """Draw the plan's shadow buffers (or masks); None when no light casts or nothing is drawn."""
    lights = plan.shadowed_lights
    if not lights or not plan.batches:
        return None                      # no light casts, or nothing covers a pixel
    scene, eye = plan.scene, plan.camera.eye
    offset, bias = buffers.bias_params(scene)
    sh = scene.shadows
    vectors = np.array([light_vector(l, eye) for l in lights])
    if sh.technique == "planar":
        textures = planar_pass.render_masks(ctx, plan, programs, targets.masks)
        return ShadowFrame("planar", lights, textures, [], vectors, offset, bias, sh.pcf_radius)
    # Per batch, the positions of the members that cast; the boxes, in scene order, for the fits.
    cast = {id(b): np.flatnonzero([o.cast_shadows for o in b.objects]) for b in plan.batches}
    index = np.concatenate([b.index for b in plan.batches])
    order = np.argsort(index, kind="stable")
    index, corners = index[order], np.concatenate([b.corners for b in plan.batches])[order]
    objs = [o for b in plan.batches for o in b.objects]
    objs = [objs[i] for i in order]
    casts = np.array([o.cast_shadows for o in objs], dtype=bool)
    caster_boxes = list(corners[casts])
    receiver_boxes = list(corners[[o.receive_shadows for o in objs]])
    map_size = scene.shadow_map_size()
    setups, drawn = [], []
    for l, in_buffer in zip(lights, plan.buffered):
        # The fit sees every caster, so leaving some out of the draw moves no texel.
        ids = np.array(sorted(in_buffer), dtype=int)
        keep = {id(b): cast[id(b)][np.isin(b.index[cast[id(b)]], ids)] for b in plan.batches}
        drawn.append(keep)
        kept_boxes = list(corners[casts & np.isin(index, ids)])
        if isinstance(l, DirectionalLight):
            setups.append(buffers.fit_directional(l, eye, caster_boxes, receiver_boxes, map_size, kept_boxes))
        elif isinstance(l, PointLight):
            setups.append(buffers.fit_point(l, eye, caster_boxes, receiver_boxes, map_size, max_texture_size))
        else:
            setups.append(buffers.fit_spot(l, eye, caster_boxes, receiver_boxes, map_size, kept_boxes))
    ctx.polygon_offset = buffers.POLYGON_OFFSET if bias < 0 else (0.0, 0.0)
    # Seen from a light outside it, a closed caster's nearest surface is a front face, so
    # its back faces cannot lower the buffer's depths and are culled. Not under the
    # automatic bias: the slope-scaled offset pushes a grazing front face back without
    # bound, and the back face behind it is then what keeps light from leaking through.
    exact_depths = bias >= 0
    textures = []
    used: dict[tuple[int, int], int] = {}
    flt = moderngl.LINEAR if sh.filter == "pcf" else moderngl.NEAREST
    made: list = []                       # the frame's instance buffers and vertex arrays
    try:
        for l, setup, keep in zip(lights, setups, drawn):
            calls = _depth_calls(ctx, plan, programs, keep, l, exact_depths, made)
            slot = used.get(setup.size, 0)
            used[setup.size] = slot + 1
            tex, fbo = targets.depth_targets.get(setup.size, slot)
            tex.filter = (flt, flt)
            fbo.use()
            fbo.clear(depth=1.0)
            for viewport, vp in setup.faces:
                ctx.viewport = viewport
                for program in {id(c[0]): c[0] for c in calls}.values():
                    program["u_caster_view_proj"].write(f32(vp))
                for program, model, vaos, count, back, front, cutout in calls:
                    (ctx.enable if back else ctx.disable)(moderngl.CULL_FACE)
                    ctx.front_face = front
                    if model is not None:
                        program["u_model"].write(model)
                    if cutout is not None:
                        cutout.apply_cutout(program)
                    vaos.render(count)
            textures.append(tex)
    finally:
        ctx.polygon_offset = (0.0, 0.0)
        ctx.disable(moderngl.CULL_FACE)
        ctx.front_face = "ccw"
        for res in made:
            res.release()
    return ShadowFrame("map", lights, textures, setups, vectors, offset, bias, sh.pcf_radius)


# What the instanced depth program reads per instance (shadow_caster_pars_vertex).
CASTER_LAYOUT = InstanceLayout([("i_model", 16)])


def _depth_calls(ctx: moderngl.Context, plan: FramePlan, programs: Programs, keep: dict, light,
                 exact_depths: bool, made: list) -> list[tuple]:
    """One light's depth draws in the plan's order: (program, model bytes or None, vertex arrays,
    instances, cull back faces, front face, the batch's textures where its texture cuts holes, else
    None). keep: per batch (by id) the member positions drawn.

    An instanced batch's run draws its members with one call, their model matrices in an
    instance buffer (appended, with its vertex arrays, to `made` for the caller to release).
    """
    calls = []
    for batch, members in plan.runs(lambda b: keep[id(b)]):
        cull = exact_depths and batch.closed and culling.outside_box(light, batch.corners[members])
        cull = np.broadcast_to(cull, members.shape)
        front = "cw" if batch.mirrored[members[0]] else "ccw"
        cutout = batch.textures if batch.features.alpha_cutoff else None
        if not batch.instanced:
            key, program = programs.caster(planar=False, cutout=cutout is not None)
            calls.append((program, f32(batch.models[members[0]]),
                          batch.geometry.vertex_array(program, key, flat=False), 1, bool(cull[0]), front, cutout))
            continue
        key, program = programs.caster(planar=False, instanced=True, cutout=cutout is not None)
        # Culling is decided per caster: a run splits where it changes.
        for back in (False, True):
            sel = members[cull == back]
            if len(sel) == 0:
                continue
            buf = CASTER_LAYOUT.upload(ctx, {"i_model": batch.models[sel].transpose(0, 2, 1).reshape(-1, 16)})
            vaos = batch.geometry.instanced_arrays(program, False, buf, CASTER_LAYOUT)
            made.extend([buf, vaos])
            calls.append((program, None, vaos, len(sel), back, front, cutout))
    return calls
