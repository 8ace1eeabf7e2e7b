"""Render targets of the shadow passes: depth buffers and planar masks, in one byte-bounded cache.

Each target is (texture, framebuffer) keyed by (kind, width, height, slot):
`slot` is the texture's place among those of one size in one frame, so a
frame with several shadowed lights of one size gets distinct targets and
the next frame reuses them.
"""
from __future__ import annotations

import abc

import moderngl

from .cache import LRU


def shadow_target_cache(capacity: int = 32, max_bytes: int | None = None) -> LRU:
    """The one cache of shadow targets. Both kinds hold four bytes per texel (24-bit depth in 32 bits; RGBA8)."""
    return LRU(capacity, lambda entry: [obj.release() for obj in entry], max_bytes,
               size_of=lambda entry: entry[0].width * entry[0].height * 4)


class _Targets(abc.ABC):
    """Targets of one kind, made on first use of a (size, slot)."""
    kind = ""

    def __init__(self, ctx: moderngl.Context, cache: LRU):
        self.ctx = ctx
        self.cache = cache

    def get(self, size: tuple[int, int], slot: int) -> tuple[moderngl.Texture, moderngl.Framebuffer]:
        return self.cache.get((self.kind, size[0], size[1], slot), lambda: self._make(size))

    @abc.abstractmethod
    def _make(self, size: tuple[int, int]) -> tuple[moderngl.Texture, moderngl.Framebuffer]:
        """A new target of `size`."""


class DepthTargets(_Targets):
    """Depth textures, compared `<=` and clamped, each with its framebuffer."""
    kind = "depth"

    def _make(self, size):
        tex = self.ctx.depth_texture(size)
        tex.repeat_x = tex.repeat_y = False
        tex.compare_func = "<="
        return tex, self.ctx.framebuffer(depth_attachment=tex)


class MaskTargets(_Targets):
    """RGBA8 planar-mask textures (nearest filtered), each with its framebuffer."""
    kind = "mask"

    def _make(self, size):
        tex = self.ctx.texture(size, 4)
        tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        return tex, self.ctx.framebuffer(color_attachments=[tex])


class ShadowTargets:
    """The shadow-target cache and its two kinds of target."""

    def __init__(self, ctx: moderngl.Context, max_bytes: int | None = None):
        self.cache = shadow_target_cache(max_bytes=max_bytes)
        self.depth_targets = DepthTargets(ctx, self.cache)
        self.masks = MaskTargets(ctx, self.cache)
