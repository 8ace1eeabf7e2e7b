"""Texture images on the GPU, sampler state, and the per-object texture uniforms.

Images are uploaded once per distinct content: the cache key is the decoded
pixels' digest and whether the texels are sRGB-decoded by the sampler (a
colour texture under ``output.encoding = "srgb"`` uses the GL_SRGB8_ALPHA8
internal format; heights and linear scenes read the stored values / 255).
The cache is bounded by count and by bytes and releases what it evicts (`gpu.cache`).

One sampler object exists per (wrap, filter): ``repeat`` is GL_REPEAT;
``clamp`` and ``mirror`` are GL_CLAMP_TO_EDGE, so s = 1 reads the last texel
(``mirror`` first folds s to 1 − |(s mod 2) − 1| in the shader);
``nearest``/``linear`` are the same filter for minification and
magnification, ``mipmap`` is trilinear (LINEAR_MIPMAP_LINEAR, mipmaps built
on the first use that needs them).
"""
from __future__ import annotations

import dataclasses
from typing import Optional

import moderngl
import numpy as np

from ..features import Features
from ..scene.texture import Procedural, TextureSource
from .cache import LRU

GL_SRGB8_ALPHA8 = 0x8C43

# Texture image units of the colour texture, the bump's height field or normal map, and the emission map
# (the shadow buffers follow, passes/shadow_pass.SHADOW_UNIT_BASE).
COLOR_UNIT = 0
HEIGHT_UNIT = 1
EMISSION_UNIT = 2

_FILTERS = {
    "nearest": (moderngl.NEAREST, moderngl.NEAREST),
    "linear": (moderngl.LINEAR, moderngl.LINEAR),
    "mipmap": (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR),
}


@dataclasses.dataclass
class _Entry:
    texture: moderngl.Texture
    nbytes: int
    mipmapped: bool = False


class TextureCache:
    """GPU textures keyed by (image digest, sRGB), in a `gpu.cache.LRU` bounded by entries and bytes.

    Textures used by the frame being prepared are never evicted before it is
    drawn: a frame may hold more than the bounds until `end_frame()`, and an
    image larger than the whole budget is released after its frame.
    """

    def __init__(self, ctx: moderngl.Context, max_size: int, capacity: int = 32, max_bytes: int = 1 << 30):
        self.ctx = ctx
        self.max_size = max_size
        self.cache = LRU(capacity, lambda entry: entry.texture.release(), max_bytes,
                         size_of=lambda entry: entry.nbytes)
        self._samplers: dict[tuple[str, str], moderngl.Sampler] = {}
        self.uploads = 0

    # The bounds and counters are the LRU's.
    capacity = property(lambda self: self.cache.capacity, lambda self, v: setattr(self.cache, "capacity", v))
    max_bytes = property(lambda self: self.cache.max_bytes, lambda self, v: setattr(self.cache, "max_bytes", v))
    bytes = property(lambda self: self.cache.bytes)
    hits = property(lambda self: self.cache.hits)
    misses = property(lambda self: self.cache.misses)
    evictions = property(lambda self: self.cache.evictions)

    def texture(self, source: TextureSource, srgb: bool, mipmap: bool) -> moderngl.Texture:
        """The GL texture of `source`'s image, uploading it on first use."""
        entry = self.cache.get((source.digest, srgb), lambda: self._upload(source, srgb))
        if mipmap and not entry.mipmapped:
            entry.texture.build_mipmaps()
            entry.mipmapped = True
            entry.nbytes += entry.nbytes // 3      # the chain of halved levels adds a third
        return entry.texture

    def _upload(self, source: TextureSource, srgb: bool) -> _Entry:
        pixels = source.pixels                                  # (rows, columns, 4) uint8, row 0 at the bottom
        rows, cols = pixels.shape[:2]
        if rows > self.max_size or cols > self.max_size:
            raise RuntimeError(f"texture image {cols}×{rows} exceeds this device's maximum texture size "
                               f"{self.max_size}: lower the server's max_texture_side")
        # Row 0 of the array is t = 0, as GL's first row: uploaded as is.
        tex = self.ctx.texture((cols, rows), 4, np.ascontiguousarray(pixels), alignment=1,
                               internal_format=GL_SRGB8_ALPHA8 if srgb else None)
        self.uploads += 1
        return _Entry(tex, rows * cols * 4)

    def end_frame(self) -> None:
        """The frame is drawn: its textures may be evicted again."""
        self.cache.end_frame()

    def sampler(self, wrap: str, filter: str) -> moderngl.Sampler:
        key = (wrap, filter)
        s = self._samplers.get(key)
        if s is None:
            repeat = wrap == "repeat"
            s = self.ctx.sampler(repeat_x=repeat, repeat_y=repeat, filter=_FILTERS[filter])
            self._samplers[key] = s
        return s

    def __len__(self) -> int:
        return len(self.cache)

    def clear(self) -> None:
        self.cache.clear()
        for s in self._samplers.values():
            s.release()
        self._samplers.clear()

    def stats(self) -> dict[str, int]:
        return self.cache.stats()


def _set(program: moderngl.Program, name: str, value) -> None:
    member = program.get(name, None)
    if member is not None:
        member.value = value


def _st(source: Optional[TextureSource]) -> tuple[float, float, float, float]:
    if source is None:
        return (1.0, 1.0, 0.0, 0.0)
    return (float(source.repeat[0]), float(source.repeat[1]), float(source.offset[0]), float(source.offset[1]))


# Central-difference steps of procedural heights, in (s, t) (docs/textures.md, bump mapping).
def procedural_delta(p: Procedural) -> float:
    return 1.0 / 512.0 if p.kind == "fake_sphere" else 1.0 / (64.0 * p.scale)


@dataclasses.dataclass
class SourceBinding:
    """One texture source bound for a draw: its uniforms start with `prefix`."""
    prefix: str                       # "u_texture", "u_bump" or "u_emission"
    unit: int
    source: TextureSource
    texture: Optional[moderngl.Texture]
    sampler: Optional[moderngl.Sampler]

    def apply(self, program: moderngl.Program) -> None:
        p, src = self.prefix, self.source
        _set(program, f"{p}_st", _st(src))
        if self.texture is not None:
            self.texture.use(location=self.unit)
            self.sampler.use(location=self.unit)
            _set(program, f"{p}_map", self.unit)
            mirror = 1.0 if src.wrap == "mirror" else 0.0
            _set(program, f"{p}_mirror", (mirror, mirror))
            rows, cols = src.pixels.shape[:2]
            _set(program, f"{p}_delta", (1.0 / cols, 1.0 / rows))
        else:
            proc = src.procedural
            _set(program, f"{p}_scale", float(proc.scale))
            _set(program, f"{p}_color0", tuple(float(c) for c in proc.colors[0]))
            _set(program, f"{p}_color1", tuple(float(c) for c in proc.colors[1]))
            _set(program, f"{p}_seed", int(proc.seed))
            d = procedural_delta(proc)
            _set(program, f"{p}_delta", (d, d))


@dataclasses.dataclass
class ObjectTextures:
    """What one object's program reads of its texture, bump map and emission map."""
    color: Optional[SourceBinding]
    bump: Optional[SourceBinding]
    bump_strength: float
    uv_st: tuple[float, float, float, float]    # the uv layer's lookup transform
    emission: Optional[SourceBinding] = None
    alpha_cutoff: Optional[float] = None        # the colour texture's cut-out (its binding is `color`)

    def apply_cutout(self, program: moderngl.Program) -> None:
        """What a caster's program reads of the cut-out: the colour texture and the cutoff."""
        self.color.apply(program)
        _set(program, "u_alpha_cutoff", self.alpha_cutoff)

    def apply(self, program: moderngl.Program) -> None:
        _set(program, "u_texture_st", self.uv_st)
        if self.color is not None:
            self.color.apply(program)
        if self.bump is not None:
            self.bump.apply(program)
            _set(program, "u_bump_strength", self.bump_strength)
        if self.emission is not None:
            self.emission.apply(program)
        if self.alpha_cutoff is not None:
            _set(program, "u_alpha_cutoff", self.alpha_cutoff)


def _binding(cache: TextureCache, prefix: str, unit: int, src: TextureSource, srgb: bool) -> SourceBinding:
    if src.image is None:
        return SourceBinding(prefix, unit, src, None, None)
    tex = cache.texture(src, srgb=srgb, mipmap=src.filter == "mipmap")
    return SourceBinding(prefix, unit, src, tex, cache.sampler(src.wrap, src.filter))


def object_textures(cache: TextureCache, obj, features: Features) -> Optional[ObjectTextures]:
    """The texture state `obj`'s program needs (None when it reads none), uploading images on first use."""
    if features.texture is None and features.bump is None and features.emission_map is None \
            and not features.alpha_cutoff and features.blend != "texture" and features.layer != "uv":
        return None
    color = bump = emission = None
    if features.texture is not None or features.alpha_cutoff or features.blend == "texture":
        color = _binding(cache, "u_texture", COLOR_UNIT, obj.texture, srgb=features.encoding == "srgb")
    if features.bump is not None:
        bump = _binding(cache, "u_bump", HEIGHT_UNIT, obj.bump.source, srgb=False)
    if features.emission_map is not None:
        emission = _binding(cache, "u_emission", EMISSION_UNIT, obj.emission_map, srgb=features.encoding == "srgb")
    return ObjectTextures(color, bump, float(obj.bump.strength) if obj.bump is not None else 0.0,
                          _st(obj.texture), emission,
                          float(obj.texture.alpha_cutoff) if features.alpha_cutoff else None)
