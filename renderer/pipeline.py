"""The renderer: scene → features → programs → passes → pixels.

One `Renderer` owns one GL context and must be used from the thread that
created it (see `renderer.worker` for the render thread that does).
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np
import moderngl

from .camera_setup import setup_camera
from .encode import srgb_encode
from .features import Features, derive_features
from .geometry import box_corners, build_surface, geometry_key
from .gpu.context import create_context, gl_finish, gl_read_pixels
from .gpu.cache import LRU
from .gpu.programs import PROGRAM_BYTES, build_program
from .gpu.resources import Framebuffers, GpuGeometry
from .gpu.textures import TextureCache, object_textures
from .lights_block import pack_lights
from .passes import main_pass
from .passes.shadow_pass import ShadowStage
from . import shadows
from .limits import get_limits
from .scene import Scene

LIGHTS_BINDING = 0


@dataclasses.dataclass
class Frame:
    """A rendered image. pixels: uint8 (height, width, 3 or 4), row 0 at the top."""
    pixels: np.ndarray
    timings: dict[str, float]          # stage → milliseconds, only stages that ran
    features: list[str]                # what ran, for X-Render-Features
    compiles: int                      # shader programs compiled for this frame
    uploads: int                       # geometry buffers and texture images uploaded for this frame


class Renderer:
    """One GL context and its caches, each bounded in entries and in bytes (`gpu.cache.LRU`).

    The byte budgets are the installed limits' (`renderer.limits`) unless given.
    """

    def __init__(self, program_capacity: int = 64, geometry_capacity: int = 64, budgets=None):
        lim = budgets or get_limits()
        self.ctx, self.device = create_context()
        self._finish, self.finish_kind = gl_finish(self.ctx)
        self._read_pixels, self.readback_kind = gl_read_pixels(self.ctx)
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.programs = LRU(program_capacity, self._release_program, lim.program_cache_bytes,
                            size_of=lambda entry: PROGRAM_BYTES)
        self.geometry = LRU(geometry_capacity, lambda g: g.release(), lim.geometry_cache_bytes,
                            size_of=lambda g: g.nbytes)
        self.framebuffers = Framebuffers(self.ctx, max_bytes=lim.framebuffer_cache_bytes)
        self.textures = TextureCache(self.ctx, self.device.max_texture_size, max_bytes=lim.texture_cache_bytes)
        self._lights_ubo: moderngl.Buffer | None = None
        self.shadow_stage = ShadowStage(self, max_bytes=lim.shadow_cache_bytes)
        self._lights_data: bytes | None = None     # what the block holds now
        self.compiles = 0
        self.frames = 0
        self.uploads = 0                           # geometry buffers uploaded, all frames
        self.light_uploads = 0                     # writes of the Lights block, all frames

    def caches(self) -> dict[str, LRU]:
        """Every cache by its name on /metrics."""
        return {"programs": self.programs, "geometry": self.geometry, "textures": self.textures.cache,
                "framebuffers": self.framebuffers.cache, "shadow_targets": self.shadow_stage.targets}

    def _end_frame(self) -> None:
        """Unpin what the frame used; each cache drops what is too large and evicts to its bounds."""
        self.textures.end_frame()
        self.shadow_stage.end_frame()
        self.framebuffers.cache.end_frame()
        self.geometry.end_frame()
        self.programs.end_frame()

    # ------------------------------------------------------------------ programs
    def _release_program(self, entry) -> None:
        key, program = entry
        for geo in self.geometry.values():
            geo.forget_program(key)
        program.release()

    def program_for(self, features: Features) -> tuple[tuple, moderngl.Program]:
        key = ("main",) + features.key()

        def make():
            self.compiles += 1
            return key, build_program(self.ctx, "main.vert", "main.frag", features.defines())
        return self.programs.get(key, make)

    # ------------------------------------------------------------------ geometry
    def geometry_for(self, obj) -> GpuGeometry:
        return self.geometry.get(geometry_key(obj), lambda: GpuGeometry(self.ctx, build_surface(obj)))

    # ------------------------------------------------------------------ lights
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

    # ------------------------------------------------------------------ stats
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
    def render(self, scene: Scene) -> Frame:
        try:
            return self._render(scene)
        finally:
            self._end_frame()

    def _render(self, scene: Scene) -> Frame:
        t0 = time.perf_counter()
        timings: dict[str, float] = {}
        compiles0 = self.compiles
        worlds = [obj.transform.to_matrix() for obj in scene.objects]
        buffered = shadows.buffered_objects(scene, worlds)
        features = derive_features(scene, buffered)
        items: list[main_pass.DrawItem] = []
        boxes = []
        eye = np.asarray(scene.camera.position, dtype=np.float64)
        uploads = 0
        for obj, feat, world in zip(scene.objects, features, worlds):
            geo = self.geometry_for(obj)
            if len(geo.surface.faces) == 0:
                continue  # every triangle degenerate (a vanishing size): it covers no pixel
            up0 = geo.uploads
            key, program = self.program_for(feat)
            vao = geo.vertex_array(program, key, flat=feat.shading == "flat")
            uploads += geo.uploads - up0
            tex0 = self.textures.uploads
            textures = object_textures(self.textures, obj, feat)
            uploads += self.textures.uploads - tex0
            boxes.append(box_corners(geo.local_bounds, world))
            model = world.copy()
            model[:3, 3] -= eye
            items.append(main_pass.DrawItem(obj, feat, program, vao, model, textures=textures,
                                            closed=geo.surface.closed))
        camera = setup_camera(scene.camera, scene.width, scene.height, boxes)
        culled = 0
        for item, corners in zip(items, boxes):
            item.cull_back = main_pass.cull_back_faces(item.closed, corners, camera)
            culled += item.cull_back
        self._upload_lights(pack_lights(scene, eye))
        t1 = time.perf_counter()
        timings["geometry"] = (t1 - t0) * 1e3

        shadow = self.shadow_stage.render(scene, items, boxes, camera, buffered)
        if shadow is not None:
            shadow.bind_textures()
            self._finish()
            t_shadow = time.perf_counter()
            timings["shadow"] = (t_shadow - t1) * 1e3
            t1 = t_shadow

        samples = min(scene.output.samples, max(self.device.max_samples, 1))
        fbo, resolve, *_ = self.framebuffers.get(scene.width, scene.height, samples)
        fbo.use()
        bg = np.asarray(scene.background, dtype=np.float64)
        bg = srgb_encode(bg) if scene.output.encoding == "srgb" else np.clip(bg, 0.0, 1.0)
        fbo.clear(*bg, 0.0 if scene.output.alpha else 1.0, depth=1.0)
        main_pass.draw(self.ctx, scene, camera, items, LIGHTS_BINDING,
                       program_setup=shadow.program_uniforms if shadow is not None else None)
        # The frame is rasterised here, with the GIL released (`gl_finish`): the resolve
        # below would otherwise run the whole frame inside a moderngl call.
        self._finish()
        if resolve is not None:
            self.ctx.copy_framebuffer(resolve, fbo)
            self._finish()
        t2 = time.perf_counter()
        timings["draw"] = (t2 - t1) * 1e3

        src = resolve if resolve is not None else fbo
        # Read straight into a new array (no intermediate bytes object); it is
        # new for every frame because the encoder may still be reading the
        # last one on another thread. Rows are flipped by a view, not a copy.
        # (RGBA would read faster, but dropping alpha afterwards costs more.)
        components = 4 if scene.output.alpha else 3
        raw = np.empty((scene.height, scene.width, components), dtype=np.uint8)
        self._read_pixels(src, raw)     # with the GIL released (`gl_read_pixels`)
        pixels = raw[::-1]
        timings["readback"] = (time.perf_counter() - t2) * 1e3
        self.frames += 1
        self.uploads += uploads

        labels = sorted({lab for f in features for lab in f.labels()})
        if culled:
            labels.append(f"back_faces_culled={culled}")
        if scene.output.samples > 1:
            labels.append(f"samples={samples}" + (f" (asked {scene.output.samples})" if samples != scene.output.samples else ""))
        return Frame(pixels=pixels, timings=timings, features=labels, compiles=self.compiles - compiles0,
                     uploads=uploads)

    def release(self) -> None:
        self.shadow_stage.release()
        self.geometry.clear()
        self.programs.clear()
        self.textures.clear()
        self.framebuffers.cache.clear()
        if self._lights_ubo is not None:
            self._lights_ubo.release()
        self.ctx.release()
