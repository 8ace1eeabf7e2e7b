"""The shadow stage: depth buffers from each shadowed light (or planar masks), and their uniforms.

`ShadowStage.render` runs before the main pass and returns a `ShadowFrame`
(None when no light casts a shadow: then nothing is drawn, bound or set).
The frame binds its textures to units `SHADOW_UNIT_BASE + k` and writes the
shadow uniforms of each main-pass program that reads them.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import moderngl

from .. import shadows
from ..gpu.cache import LRU
from ..gpu.programs import build_program
from ..scene import DirectionalLight, PointLight, Scene
from . import planar_pass

# Texture units of the shadow buffers (or planar masks): k-th shadowed light at BASE + k.
SHADOW_UNIT_BASE = 2   # after the colour (0) and height (1) texture units
DEPTH_PROGRAM_KEY = ("shadow_depth",)


def f32(m: np.ndarray) -> bytes:
    """Column-major float32 bytes of a matrix, as GLSL reads it."""
    return np.ascontiguousarray(m.T, dtype=np.float32).tobytes()


def shadow_targets(capacity: int = 32, max_bytes: int | None = None) -> LRU:
    """The one cache of shadow targets: depth buffers and planar masks, each (texture, framebuffer).

    Both hold four bytes per texel (24-bit depth stored in 32 bits; RGBA8).
    """
    return LRU(capacity, lambda entry: [obj.release() for obj in entry], max_bytes,
               size_of=lambda entry: entry[0].width * entry[0].height * 4)


class DepthTargets:
    """Depth textures (with their framebuffers) per (width, height, slot), in the shadow-target cache.

    `slot` is the texture's place among those of the same size in one frame,
    so a frame with several shadowed lights of one size gets distinct buffers
    and the next frame reuses them.
    """

    def __init__(self, ctx: moderngl.Context, cache: LRU):
        self.ctx = ctx
        self.cache = cache

    def get(self, size: tuple[int, int], slot: int) -> tuple[moderngl.Texture, moderngl.Framebuffer]:
        def make():
            tex = self.ctx.depth_texture(size)
            tex.repeat_x = tex.repeat_y = False
            tex.compare_func = "<="
            return tex, self.ctx.framebuffer(depth_attachment=tex)
        return self.cache.get(("depth", size[0], size[1], slot), make)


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
        _array(program, "u_shadow_light", self.light_vectors.astype(np.float32), 16)
        _array(program, "u_shadow_light_diffuse",
               np.array([l.diffuse_intensity() for l in self.lights], dtype=np.float32).clip(0, 1e15), 12)
        _array(program, "u_shadow_light_specular",
               np.array([l.specular_intensity() for l in self.lights], dtype=np.float32).clip(0, 1e15), 12)
        if self.technique == "planar":
            _array(program, "u_planar_mask",
                   np.arange(SHADOW_UNIT_BASE, SHADOW_UNIT_BASE + len(self.textures), dtype=np.int32), 4)
            return
        _array(program, "u_shadow_map", np.arange(SHADOW_UNIT_BASE, SHADOW_UNIT_BASE + n, dtype=np.int32), 4)
        _array(program, "u_shadow_matrix",
               np.stack([np.ascontiguousarray(s.matrix.T) for s in self.setups]).astype(np.float32), 64)
        _array(program, "u_shadow_params", np.array(
            [[s.texel_scale, self.normal_offset, self.explicit_bias, 1.0 / s.tile] for s in self.setups],
            dtype=np.float32), 16)
        _array(program, "u_shadow_axis", np.array([s.depth_axis for s in self.setups], dtype=np.float32), 12)
        _array(program, "u_shadow_depth_range", np.array([s.depth_range for s in self.setups], dtype=np.float32), 8)
        member = program.get("u_pcf_radius", None)
        if member is not None:
            member.value = float(self.pcf_radius)


def _array(program: moderngl.Program, name: str, data: np.ndarray, item_bytes: int) -> None:
    """Write the first `array_length` items of `data` to a uniform array, if the program has it."""
    member = program.get(name, None)
    if member is None:
        return
    count = getattr(member, "array_length", 1)
    member.write(np.ascontiguousarray(data).tobytes()[:count * item_bytes])


class ShadowStage:
    """Owns the shadow targets; draws with the renderer's cached programs and geometry."""

    def __init__(self, renderer, max_bytes: int | None = None):
        self.renderer = renderer
        self.ctx: moderngl.Context = renderer.ctx
        self.targets = shadow_targets(max_bytes=max_bytes)
        self.depth_targets = DepthTargets(self.ctx, self.targets)
        self.masks = planar_pass.MaskTargets(self.ctx, self.targets)

    def caster_program(self, planar: bool) -> tuple[tuple, moderngl.Program]:
        key = planar_pass.PROGRAM_KEY if planar else DEPTH_PROGRAM_KEY
        r = self.renderer

        def make():
            r.compiles += 1
            defines = {"USE_PLANAR_PROJECTION": ""} if planar else {}
            return key, build_program(self.ctx, "shadow_depth.vert", "shadow_depth.frag", defines)
        return r.programs.get(key, make)

    def render(self, scene: Scene, items: list, boxes: list, camera, buffered: list) -> ShadowFrame | None:
        """items: the main pass's DrawItems; boxes: world (8, 3) corners per object (same order);
        buffered: `shadows.buffered_objects(scene)`, the objects each shadowed light's pass draws."""
        dirs, points, spots = shadows.shadowed_lights(scene)
        lights = dirs + points + spots
        if not lights:
            return None
        eye = camera.eye
        offset, bias = shadows.bias_params(scene)
        sh = scene.shadows
        vectors = np.array([shadows.light_vector(l, eye) for l in lights])
        if sh.technique == "planar":
            textures = planar_pass.render_masks(self, scene, items, camera, lights)
            return ShadowFrame("planar", lights, textures, [], vectors, offset, bias, sh.pcf_radius)
        casters = [(it, b) for it, b in zip(items, boxes) if it.obj.cast_shadows]
        caster_boxes = [b for _, b in casters]
        receiver_boxes = [b for it, b in zip(items, boxes) if it.obj.receive_shadows]
        max_tex = self.renderer.device.max_texture_size
        map_size = scene.shadow_map_size()
        setups, drawn = [], []
        for l, in_buffer in zip(lights, buffered):
            # The fit sees every caster, so leaving some out of the draw moves no texel.
            ids = {id(scene.objects[i]) for i in in_buffer}
            keep = [j for j, (it, _) in enumerate(casters) if id(it.obj) in ids]
            drawn.append(keep)
            kept_boxes = [casters[i][1] for i in keep]
            if isinstance(l, DirectionalLight):
                setups.append(shadows.fit_directional(l, eye, caster_boxes, receiver_boxes, map_size, kept_boxes))
            elif isinstance(l, PointLight):
                setups.append(shadows.fit_point(l, eye, caster_boxes, receiver_boxes, map_size, max_tex))
            else:
                setups.append(shadows.fit_spot(l, eye, caster_boxes, receiver_boxes, map_size, kept_boxes))
        key, program = self.caster_program(planar=False)
        needed = sorted({i for keep in drawn for i in keep})
        vaos = {i: (casters[i][0].model,
                    self.renderer.geometry_for(casters[i][0].obj).vertex_array(program, key, flat=False),
                    casters[i][0].front_face)
                for i in needed}
        ctx = self.ctx
        ctx.polygon_offset = shadows.POLYGON_OFFSET if bias < 0 else (0.0, 0.0)
        # Seen from a light outside it, a closed caster's nearest surface is a front face, so
        # its back faces cannot lower the buffer's depths and are culled. Not under the
        # automatic bias: the slope-scaled offset pushes a grazing front face back without
        # bound, and the back face behind it is then what keeps light from leaking through.
        exact_depths = bias >= 0
        textures = []
        used: dict[tuple[int, int], int] = {}
        flt = moderngl.LINEAR if sh.filter == "pcf" else moderngl.NEAREST
        try:
            for l, setup, keep in zip(lights, setups, drawn):
                cull = [exact_depths and casters[i][0].closed and shadows.outside_box(l, casters[i][1])
                        for i in keep]
                slot = used.get(setup.size, 0)
                used[setup.size] = slot + 1
                tex, fbo = self.depth_targets.get(setup.size, slot)
                tex.filter = (flt, flt)
                fbo.use()
                fbo.clear(depth=1.0)
                for viewport, vp in setup.faces:
                    ctx.viewport = viewport
                    program["u_caster_view_proj"].write(f32(vp))
                    for i, back in zip(keep, cull):
                        model, vao, front = vaos[i]
                        (ctx.enable if back else ctx.disable)(moderngl.CULL_FACE)
                        ctx.front_face = front
                        program["u_model"].write(f32(model))
                        vao.render()
                textures.append(tex)
        finally:
            ctx.polygon_offset = (0.0, 0.0)
            ctx.disable(moderngl.CULL_FACE)
            ctx.front_face = "ccw"
        return ShadowFrame("map", lights, textures, setups, vectors, offset, bias, sh.pcf_radius)

    def end_frame(self) -> None:
        self.targets.end_frame()

    def release(self) -> None:
        self.targets.clear()
