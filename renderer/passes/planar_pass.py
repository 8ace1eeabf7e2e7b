"""Planar (projected) shadows: per-light screen-space masks of the casters projected onto the plane.

Every casting object is drawn with the camera's view-projection times the
planar projection from light k (`shadows.planar.planar_projection`) into channel
k % 4 of an RGBA8 mask k // 4 of the output's size, cleared to 1: covered
pixels become 0, so overlapping shadows of one light darken once. The
plane's receivers (objects lying in the plane, `shadows.planar.planar_receiver`)
read their pixel of the mask as the light's visibility. Parts of casters
below the plane are discarded per fragment; lights at or below the plane
leave their channel at 1.
"""
from __future__ import annotations

import moderngl

from ..shadows import planar
from ..frame_plan import FramePlan
from ..gpu.programs import Programs
from ..gpu.targets import MaskTargets
from ..gpu.uniforms import f32


def render_masks(ctx: moderngl.Context, plan: FramePlan, programs: Programs,
                 masks: MaskTargets) -> list[moderngl.Texture]:
    """The masks of the plan's shadowed lights (in global shadow order), one texture per four lights."""
    scene, camera, lights = plan.scene, plan.camera, plan.shadowed_lights
    plane = scene.shadows.plane
    pi = planar.plane_vector(plane, camera.eye)
    # (program, model, vertex arrays, the batch's textures where its texture cuts holes) per caster.
    casters = []
    for b in plan.batches:
        cutout = b.textures if b.features.alpha_cutoff else None
        key, program = programs.caster(planar=True, cutout=cutout is not None)
        for k, obj in enumerate(b.objects):
            if obj.cast_shadows and not planar.planar_receiver(obj, plane):
                casters.append((program, b.models[k], b.geometry.vertex_array(program, key, flat=False), cutout))
    for program in {id(c[0]): c[0] for c in casters}.values():
        program["u_plane"].value = tuple(float(x) for x in pi)
    size = (scene.width, scene.height)
    textures = []
    ctx.disable(moderngl.DEPTH_TEST)
    try:
        for slot in range((len(lights) + 3) // 4):
            tex, fbo = masks.get(size, slot)
            fbo.use()
            fbo.color_mask = (True, True, True, True)
            fbo.clear(1.0, 1.0, 1.0, 1.0)
            for k in range(slot * 4, min(len(lights), slot * 4 + 4)):
                proj = planar.planar_projection(pi, planar.light_vector(lights[k], camera.eye))
                if proj is None or not casters:
                    continue
                fbo.color_mask = tuple(c == k % 4 for c in range(4))
                fbo.use()   # the mask takes effect when the framebuffer is bound
                for program in {id(c[0]): c[0] for c in casters}.values():
                    program["u_caster_view_proj"].write(f32(camera.view_proj @ proj))
                for program, model, vao, cutout in casters:
                    program["u_model"].write(f32(model))
                    if cutout is not None:
                        cutout.apply_cutout(program)
                    vao.render()
            fbo.color_mask = (True, True, True, True)
            textures.append(tex)
    finally:
        ctx.enable(moderngl.DEPTH_TEST)
    return textures
