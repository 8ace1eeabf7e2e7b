"""The renderer: scene → frame plan → shadow passes → main pass → resolve → readback.

One `Renderer` owns one GL context and its caches and must be used from the
thread that created it (see `renderer.worker` for the render thread that
does). `render` reads as the list of its stages; each pass takes the
context, the plan and the caches it draws with.
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np
import moderngl

from .encode import srgb_encode
from .features import Features
from .frame_plan import FramePlan, plan_frame
from .geometry import build_surface, geometry_key
from .gpu.context import create_context, gl_finish, gl_read_pixels
from .gpu.cache import LRU
from .gpu.programs import Programs
from .gpu.resources import Framebuffers, GpuGeometry
from .gpu.targets import ShadowTargets
from .gpu.textures import TextureCache
from .passes import main_pass, shadow_pass
from .limits import get_limits
from .scene import Scene
from .warnings import scene_warnings

LIGHTS_BINDING = 0


@dataclasses.dataclass
class Frame:
    """A rendered image. pixels: uint8 (height, width, 3 or 4), row 0 at the top."""
    pixels: np.ndarray
    timings: dict[str, float]          # stage → milliseconds, only stages that ran
    features: list[str]                # what ran, for X-Render-Features
    warnings: list[str]                # what the scene asks for that the image does not show (renderer.warnings)
    compiles: int                      # shader programs compiled for this frame
    uploads: int                       # geometry buffers and texture images uploaded for this frame


class Renderer:
    """One GL context and its caches, each bounded in entries and in bytes (`gpu.cache.LRU`).

    The byte budgets are the installed limits' (`renderer.limits`) unless given.
    instancing: objects that share a geometry, a program and a texture state draw with one
    instanced draw call (the default); False draws every object with its own call.
    """

    def __init__(self, program_capacity: int = 64, geometry_capacity: int = 64, budgets=None,
                 instancing: bool = True):
        lim = budgets or get_limits()
        self.instancing = instancing               # objects sharing a geometry draw instanced
        self.ctx, self.device = create_context()
        self._finish, self.finish_kind = gl_finish(self.ctx)
        self._read_pixels, self.readback_kind = gl_read_pixels(self.ctx)
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.geometry = LRU(geometry_capacity, lambda g: g.release(), lim.geometry_cache_bytes,
                            size_of=lambda g: g.nbytes)
        self.shaders = Programs(self.ctx, program_capacity, lim.program_cache_bytes,
                                on_release=self._forget_program)
        self.programs = self.shaders.cache
        self.framebuffers = Framebuffers(self.ctx, max_bytes=lim.framebuffer_cache_bytes)
        self.textures = TextureCache(self.ctx, self.device.max_texture_size, max_bytes=lim.texture_cache_bytes)
        self.shadow_targets = ShadowTargets(self.ctx, max_bytes=lim.shadow_cache_bytes)
        self._lights_ubo: moderngl.Buffer | None = None
        self._lights_data: bytes | None = None     # what the block holds now
        self.frames = 0
        self.uploads = 0                           # geometry buffers uploaded, all frames
        self.light_uploads = 0                     # writes of the Lights block, all frames

    @property
    def compiles(self) -> int:
        """Shader programs compiled, all frames."""
        return self.shaders.compiles

    def caches(self) -> dict[str, LRU]:
        """Every cache by its name on /metrics."""
        return {"programs": self.programs, "geometry": self.geometry, "textures": self.textures.cache,
                "framebuffers": self.framebuffers.cache, "shadow_targets": self.shadow_targets.cache}

    def _end_frame(self) -> None:
        """Unpin what the frame used; each cache drops what is too large and evicts to its bounds."""
        self.textures.end_frame()
        self.shadow_targets.cache.end_frame()
        self.framebuffers.cache.end_frame()
        self.geometry.end_frame()
        self.programs.end_frame()

    def _forget_program(self, key: tuple) -> None:
        for geo in self.geometry.values():
            geo.forget_program(key)

    def program_for(self, features: Features) -> tuple[tuple, moderngl.Program]:
        return self.shaders.main(features)

    def geometry_for(self, obj) -> GpuGeometry:
        return self.geometry.get(geometry_key(obj), lambda: GpuGeometry(self.ctx, build_surface(obj)))

    def _upload_lights(self, data: bytes) -> None:
        """Write the Lights block, only when its bytes differ from what it holds."""
        if not data:
            return
        if self._lights_ubo is None or self._lights_ubo.size < len(data):
            if self._lights_ubo is not None:
                self._lights_ubo.release()
            self._lights_ubo = self.ctx.buffer(reserve=max(len(data), 1024))
            self._lights_data = None
        if data != self._lights_data:
            self._lights_ubo.write(data)
            self._lights_data = data
            self.light_uploads += 1
        self._lights_ubo.bind_to_uniform_block(LIGHTS_BINDING)

    def stats(self) -> dict:
        """Plain counters of the caches and the work done, for /metrics.

        Each cache gives size (entries), bytes, budget, hits, misses and
        evictions; the rest are totals since the renderer started.
        """
        return {
            "frames": self.frames,
            "compiles": self.compiles,
            "geometry_uploads": self.uploads,
            "light_block_uploads": self.light_uploads,
            **{name: cache.stats() for name, cache in self.caches().items()},
        }

    # ------------------------------------------------------------------ render
    def render(self, scene: Scene, instancing: bool | None = None) -> Frame:
        """instancing: this frame's choice, the renderer's (`Renderer(instancing=)`) when None."""
        try:
            return self._render(scene, self.instancing if instancing is None else instancing)
        finally:
            self._end_frame()

    def _render(self, scene: Scene, instancing: bool) -> Frame:
        clock = _Clock()
        compiles0 = self.compiles
        plan = plan_frame(scene, self.shaders, self.geometry_for, self.textures, instancing)
        self._upload_lights(plan.lights_data)
        clock.lap("geometry")

        shadow = shadow_pass.render(self.ctx, plan, self.shaders, self.shadow_targets,
                                    self.device.max_texture_size)
        if shadow is not None:
            shadow.bind_textures()
            self._finish()
            clock.lap("shadow")

        fbo, resolve, samples = self._main_target(plan)
        main_pass.draw(self.ctx, plan, LIGHTS_BINDING, shadow)
        # The frame is rasterised here, with the GIL released (`gl_finish`): the resolve
        # below would otherwise run the whole frame inside a moderngl call.
        self._finish()
        if resolve is not None:
            self.ctx.copy_framebuffer(resolve, fbo)
            self._finish()
        clock.lap("draw")

        pixels = self._readback(scene, resolve if resolve is not None else fbo)
        clock.lap("readback")
        self.frames += 1
        self.uploads += plan.uploads
        return Frame(pixels=pixels, timings=clock.timings, features=plan.labels(samples),
                     warnings=scene_warnings(scene), compiles=self.compiles - compiles0, uploads=plan.uploads)

    def _main_target(self, plan: FramePlan):
        """(framebuffer, resolve target or None, samples): bound and cleared to the background."""
        scene = plan.scene
        samples = min(scene.output.samples, max(self.device.max_samples, 1))
        fbo, resolve, *_ = self.framebuffers.get(scene.width, scene.height, samples)
        fbo.use()
        bg = np.asarray(scene.background, dtype=np.float64)
        bg = srgb_encode(bg) if scene.output.encoding == "srgb" else np.clip(bg, 0.0, 1.0)
        fbo.clear(*bg, 0.0 if scene.output.alpha else 1.0, depth=1.0)
        return fbo, resolve, samples

    def _readback(self, scene: Scene, src) -> np.ndarray:
        """uint8 (height, width, 3 or 4), row 0 at the top.

        Read straight into a new array (no intermediate bytes object); it is
        new for every frame because the encoder may still be reading the last
        one on another thread. Rows are flipped by a view, not a copy. (RGBA
        would read faster, but dropping alpha afterwards costs more.)
        """
        components = 4 if scene.output.alpha else 3
        raw = np.empty((scene.height, scene.width, components), dtype=np.uint8)
        self._read_pixels(src, raw)     # with the GIL released (`gl_read_pixels`)
        return raw[::-1]

    def release(self) -> None:
        self.shadow_targets.cache.clear()
        self.geometry.clear()
        self.programs.clear()
        self.textures.clear()
        self.framebuffers.cache.clear()
        if self._lights_ubo is not None:
            self._lights_ubo.release()
        self.ctx.release()


class _Clock:
    """Milliseconds per stage: each lap is the time since the last."""

    def __init__(self):
        self.timings: dict[str, float] = {}
        self._last = time.perf_counter()

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self.timings[stage] = (now - self._last) * 1e3
        self._last = now
