"""Server-configurable size limits that the scene model enforces, and the renderer's cache budgets.

The scene model is the only place validation lives, but some of its bounds
(image size, triangle counts, upload sizes) are deployment settings.  The
service installs its settings here once at start-up with :func:`set_limits`;
library users get the defaults of the scene specification.
"""
from __future__ import annotations

import dataclasses
import threading


@dataclasses.dataclass(frozen=True)
class Limits:
    max_width: int = 4096
    max_height: int = 4096
    max_pixels: int = 16_777_216
    max_lights: int = 16
    max_objects: int = 10_000
    max_segments: int = 4096
    max_triangles_per_mesh: int = 2_000_000
    max_triangles_per_scene: int = 4_000_000
    max_mesh_bytes: int = 64 * 1024 * 1024
    max_texture_bytes: int = 32 * 1024 * 1024
    max_texture_pixels: int = 16_777_216
    max_texture_side: int = 16384
    # Shadow-buffer texels of one scene: map_size² per spot or directional casting light, 6·map_size² per point.
    max_shadow_texels: int = 1 << 29
    # Per-scene budgets of decoded resources (renderer/scene/budget.py), each distinct payload counted once:
    # the texels of the texture images decoded to RGBA8 (4 bytes a texel: four 4096² images), and the bytes
    # of the mesh files. A GLB's parts (primitives as its nodes place them) each cost trimesh a mesh object.
    max_scene_texture_bytes: int = 256 << 20
    max_scene_mesh_bytes: int = 64 << 20
    max_mesh_file_parts: int = 4096
    # The renderer's estimate of a scene's render time (renderer.cost), in seconds of Mesa llvmpipe
    # on two cores; over it a scene is refused before it is queued.
    max_render_cost_s: float = 15.0
    # Byte budgets of the renderer's caches (renderer.gpu.cache), per GL context.
    geometry_cache_bytes: int = 256 << 20
    texture_cache_bytes: int = 128 << 20
    program_cache_bytes: int = 128 << 20
    framebuffer_cache_bytes: int = 256 << 20
    shadow_cache_bytes: int = 128 << 20

    @property
    def max_vertices_per_mesh(self) -> int:
        """Most vertex rows (vertices, normals, uvs) of a mesh: the most its triangles can index, three each."""
        return 3 * self.max_triangles_per_mesh


_lock = threading.Lock()
_active = Limits()


def set_limits(limits: Limits) -> None:
    """Install the limits every later validation uses (process-wide)."""
    global _active
    with _lock:
        _active = limits


def get_limits() -> Limits:
    return _active
