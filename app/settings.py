"""Service settings from environment variables (prefix SHADED_), with defaults.

Every field needs a description: the settings table of the documentation
(docs/operations.md) is generated from these fields, and the docs build fails
on a field without one.
"""
from __future__ import annotations

import functools
from typing import Literal, Optional

from pydantic import Field, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

from renderer.limits import Limits

# The scene limits and cache budgets are renderer/limits.py's: their defaults are written there once.
_DEFAULT = Limits()


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="SHADED_", extra="ignore")

    host: str = Field("127.0.0.1", description="Address `shaded serve` binds.")
    port: int = Field(8000, description="Port `shaded serve` binds.")
    workers: int = Field(1, ge=1, description="Worker processes, each with its own GL context.")
    queue_size: int = Field(8, ge=1, description="Renders waiting per worker before 503.")
    render_timeout_s: float = Field(30.0, gt=0, description="Time limit of one render (504 past it).")
    retry_after_s: int = Field(1, ge=1, description="Retry-After of a 503 when the queue is full.")
    max_body_bytes: int = Field(64 * 1024 * 1024, ge=1, description="Largest request body (413 above).")
    body_read_timeout_s: float = Field(30.0, gt=0, description="Time a client has to send its whole body (408 past it).")
    keep_alive_timeout_s: float = Field(5.0, gt=0, description="Idle keep-alive connections are closed after this.")

    # Hostile clients: connections, request bodies, validation and the encoder (503 with Retry-After
    # beyond a bound, 504 past a time limit).
    max_connections: int = Field(
        8192, ge=1, description="Open connections per worker process; beyond it a new connection gets a 503 and is "
                                "closed. `shaded serve` raises the open-file limit to its hard limit at start and "
                                "keeps this under it.")
    header_timeout_s: float = Field(
        10.0, gt=0, description="Time a connection has to send a whole request head, from its start or from the "
                                "end of the previous response (closed past it).")
    body_buffer_bytes: int = Field(
        256 * 1024 * 1024, ge=1, description="Request-body bytes a worker holds at once, all requests together "
                                             "(a body reserves its Content-Length; 503 beyond).")
    validation_workers: int = Field(
        1, ge=1, description="Processes that parse and validate bodies over 1 MiB (smaller ones: a thread).")
    validation_queue_size: int = Field(4, ge=0, description="Large bodies waiting for a validation process before 503.")
    validation_timeout_s: float = Field(
        30.0, gt=0, description="Time limit of one validation, waiting included (504 past it; the process is replaced).")
    encoder_queue_size: int = Field(
        4, ge=1, description="Encodes admitted at once (running or waiting; 503 beyond). Fast PNG and JPEG "
                             "frames up to a megapixel are encoded on the render thread instead.")
    encode_timeout_s: float = Field(
        30.0, gt=0, description="Time limit of one encode, waiting included: 422 for an encode estimated to pass "
                                "it alone, 503 when the queue's estimated work would, 504 past it.")

    memory_limit_bytes: Optional[int] = Field(
        None, ge=1, description="The pod's memory limit the requests in flight are admitted against "
                                "(app/memory_ledger.py); absent: the container's own (cgroup), else the machine's.")
    memory_headroom: float = Field(
        0.1, ge=0, lt=1, description="Share of the memory limit kept free of every estimate (allocator slack, "
                                     "estimates' error).")
    memory_wait_s: float = Field(
        2.0, ge=0, description="Time a request waits for the memory its peak needs before 503 with Retry-After.")

    reference_max_rays: int = Field(
        1_048_576, ge=1, description="/render/compare: most reference rays (pixels × supersamples); 422 above.")
    reference_max_triangles: int = Field(
        500_000, ge=1, description="/render/compare: most mesh triangles the reference traces; 422 above.")
    reference_timeout_s: float = Field(60.0, gt=0, description="/render/compare: time limit of one reference render (503 past it).")
    reference_workers: int = Field(1, ge=1, description="/render/compare: reference renders running at once.")
    reference_queue_size: int = Field(2, ge=0, description="/render/compare: reference renders waiting before 503.")

    max_animation_frames: int = Field(240, ge=1, description="/render/animation: most frames; 422 above.")
    max_animation_pixels: int = Field(
        16_777_216, ge=1, description="/render/animation: most pixels of all frames together (frames × width × "
                                      "height); 422 above, before any frame is rendered.")

    hang_timeout_s: float = Field(60.0, gt=0, description="A render busy this long is a hang: the watchdog replaces the render thread.")
    max_renders_per_context: int = Field(10_000, ge=0, description="Renders before the render thread and its GL context are recycled (0: never).")
    max_requests_per_worker: int = Field(0, ge=0, description="Requests before uvicorn recycles a worker process (0: never).")
    max_abandoned_threads: int = Field(2, ge=1, description="Hung render threads a worker tolerates before /healthz fails.")

    result_cache_bytes: int = Field(0, ge=0, description="Bytes of recent encoded images kept per worker (0: no cache).")
    log_format: Literal["json", "text"] = Field("json", description="Log lines as JSON objects or plain text.")
    log_level: str = Field("info", description="Log level of the service's loggers.")

    max_width: int = Field(_DEFAULT.max_width, ge=1, description="Largest image width.")
    max_height: int = Field(_DEFAULT.max_height, ge=1, description="Largest image height.")
    max_pixels: int = Field(_DEFAULT.max_pixels, ge=1, description="Largest width × height.")
    max_lights: int = Field(_DEFAULT.max_lights, ge=0, le=16, description="Most lights in a scene.")
    max_objects: int = Field(_DEFAULT.max_objects, ge=0, description="Most objects in a scene.")
    max_segments: int = Field(_DEFAULT.max_segments, ge=3, description="Most segments or rings of a primitive.")
    max_triangles_per_mesh: int = Field(_DEFAULT.max_triangles_per_mesh, ge=1,
                                description="Most triangles in one mesh.")
    max_triangles_per_scene: int = Field(_DEFAULT.max_triangles_per_scene, ge=1,
                                description="Most triangles in a scene.")
    max_mesh_bytes: int = Field(_DEFAULT.max_mesh_bytes, ge=1, description="Largest decoded mesh file.")
    max_texture_bytes: int = Field(_DEFAULT.max_texture_bytes, ge=1, description="Largest decoded texture image file.")
    max_texture_pixels: int = Field(_DEFAULT.max_texture_pixels, ge=1,
                                description="Most pixels in a texture image (read from its header).")
    max_texture_side: int = Field(_DEFAULT.max_texture_side, ge=1,
                                description="Longest side of a texture image (read from its header).")
    max_shadow_texels: int = Field(_DEFAULT.max_shadow_texels, ge=64 * 64,
                                description="Most shadow-buffer texels one scene may need (422 above).")
    max_scene_texture_bytes: int = Field(
        _DEFAULT.max_scene_texture_bytes, ge=1,
        description="Most bytes a scene's distinct texture and bump images take decoded (RGBA, 4 bytes a texel; "
                    "sizes read from their headers before any is decoded).")
    max_scene_mesh_bytes: int = Field(
        _DEFAULT.max_scene_mesh_bytes, ge=1,
        description="Most bytes of a scene's distinct mesh files together (checked before any is parsed).")
    max_mesh_file_parts: int = Field(
        _DEFAULT.max_mesh_file_parts, ge=1,
        description="Most parts of a GLB file: nodes, and primitives of its meshes as they are and as its "
                    "nodes place them.")

    # The renderer's runtime bounds: admission by estimated cost, cache budgets (bytes per worker process).
    # The budgets' sum (896 MiB) leaves room for a frame's own working set beside them on a 24 GB
    # box and in a pod limited to 3 GiB running two workers (a worker starts at about 150 MB, the
    # supervisor at 55 MB).
    max_render_cost_s: Optional[float] = Field(
        None, gt=0, description="Most estimated render seconds (renderer/cost.py: llvmpipe on 2 cores) a scene "
                                "may need; 422 naming the largest term above. Absent: half of render_timeout_s.")
    geometry_cache_bytes: int = Field(_DEFAULT.geometry_cache_bytes, ge=0,
                                description="Bytes of tessellations and their GPU buffers kept per worker.")
    texture_cache_bytes: int = Field(_DEFAULT.texture_cache_bytes, ge=0,
                                description="Bytes of texture images kept on the GPU per worker.")
    program_cache_bytes: int = Field(_DEFAULT.program_cache_bytes, ge=0,
                                description="Bytes of shader programs kept per worker (4 MiB each, estimated).")
    framebuffer_cache_bytes: int = Field(
        _DEFAULT.framebuffer_cache_bytes, ge=0,
        description="Bytes of colour and depth targets kept per worker (a 4096² target is 128 MiB, and making "
                    "one holds the interpreter ≈ 60 ms: the largest image stays kept).")
    shadow_cache_bytes: int = Field(_DEFAULT.shadow_cache_bytes, ge=0,
                                description="Bytes of shadow buffers and planar masks kept per worker.")

    @model_validator(mode="after")
    def _derived(self) -> "Settings":
        if self.max_render_cost_s is None:
            self.max_render_cost_s = self.render_timeout_s / 2
        return self

    def limits(self) -> Limits:
        return Limits(**{f: getattr(self, f) for f in Limits.__dataclass_fields__ if hasattr(self, f)})


@functools.lru_cache
def get_settings() -> Settings:
    return Settings()
