"""Service settings from environment variables (prefix SHADED_), with defaults."""
from __future__ import annotations

import functools

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

from renderer.limits import Limits


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="SHADED_", extra="ignore")

    host: str = Field("127.0.0.1", description="Address `shaded serve` binds.")
    port: int = Field(8000, description="Port `shaded serve` binds.")
    workers: int = Field(1, ge=1, description="Worker processes, each with its own GL context.")
    queue_size: int = Field(8, ge=1, description="Renders waiting per worker before 503.")
    render_timeout_s: float = Field(30.0, gt=0, description="Time limit of one render (504 past it).")
    retry_after_s: int = Field(1, ge=1, description="Retry-After of a 503 when the queue is full.")
    max_body_bytes: int = Field(64 * 1024 * 1024, ge=1, description="Largest request body (413 above).")

    reference_max_rays: int = Field(
        1_048_576, ge=1, description="/render/compare: most reference rays (pixels × supersamples); 422 above.")
    reference_max_triangles: int = Field(
        500_000, ge=1, description="/render/compare: most mesh triangles the reference traces; 422 above.")
    reference_timeout_s: float = Field(60.0, gt=0, description="/render/compare: time limit of one reference render (503 past it).")
    reference_workers: int = Field(1, ge=1, description="/render/compare: reference renders running at once.")
    reference_queue_size: int = Field(2, ge=0, description="/render/compare: reference renders waiting before 503.")

    max_width: int = Field(4096, ge=1)
    max_height: int = Field(4096, ge=1)
    max_pixels: int = Field(16_777_216, ge=1)
    max_lights: int = Field(16, ge=0, le=16)
    max_objects: int = Field(256, ge=0)
    max_segments: int = Field(4096, ge=3)
    max_triangles_per_mesh: int = Field(2_000_000, ge=1)
    max_triangles_per_scene: int = Field(4_000_000, ge=1)
    max_mesh_bytes: int = Field(64 * 1024 * 1024, ge=1)
    max_texture_bytes: int = Field(32 * 1024 * 1024, ge=1)
    max_texture_pixels: int = Field(16_777_216, ge=1)

    def limits(self) -> Limits:
        return Limits(**{f: getattr(self, f) for f in Limits.__dataclass_fields__ if hasattr(self, f)})


@functools.lru_cache
def get_settings() -> Settings:
    return Settings()
