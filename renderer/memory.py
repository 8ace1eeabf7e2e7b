"""A request's peak memory, estimated before the work it bounds (the pod admits memory as it does time).

Two stages hold a request's memory, each estimated from what is known when
it begins:

- `body_peak(length)`: the body read, parsed and validated — known from the
  declared length alone, before a byte is read. Inline arrays are the worst
  kind of body (a Python number per number), so the rate is theirs.
- `render_peak(scene)`: what the validated scene's render holds — its
  geometry (smooth corners indexed, flat corners de-indexed; the driver's
  copy of each buffer counted, as llvmpipe keeps buffers in system
  memory), its decoded texels, its colour, depth and multisample targets,
  the readback and the encode.

The rates are measured by `python -m bench.memory_rates` (a fresh process's
peak resident set before and after each stage, on llvmpipe) and rounded up;
docs/operations.md gives the arithmetic that sizes a pod with them.
"""
from __future__ import annotations

# Bytes of peak resident memory per unit, from bench/memory_rates.py (the largest of its runs, rounded up).
PARSE_PER_BODY_BYTE = 12.0
SMOOTH_PER_TRIANGLE = 320.0
FLAT_PER_TRIANGLE = 420.0
FRAME_PER_PIXEL = 24.0            # colour + depth targets, the readback, the array handed on
FRAME_PER_SAMPLE = 8.0            # each multisample's colour and depth
ENCODE_PER_PIXEL = 8.0
TEXEL_BYTES = 8.0                 # the decoded RGBA texels and the driver's copy
# What any request holds beyond its terms (its scene objects, buffers of the response).
REQUEST_BASE = 8 << 20


def body_peak(length: int) -> int:
    """Peak bytes of reading, parsing and validating a body of `length` bytes."""
    return int(REQUEST_BASE + length * (1.0 + PARSE_PER_BODY_BYTE))


def render_peak(scene) -> int:
    """Peak bytes of rendering and encoding `scene` (a validated Scene), caches not counted."""
    tris_flat = tris_smooth = 0
    for obj in scene.drawables:
        if scene.shading_of(obj) == "flat":
            tris_flat += obj.triangle_count()
        else:
            tris_smooth += obj.triangle_count()
    texels = 0
    seen = set()
    for obj in scene.drawables:
        for _, src in obj.texture_sources():
            pixels = getattr(src, "pixels", None)
            if pixels is not None and id(pixels) not in seen:
                seen.add(id(pixels))
                texels += pixels.shape[0] * pixels.shape[1]
    pixels = scene.width * scene.height
    samples = scene.output.samples if scene.output.samples > 1 else 0
    shadow = 0
    if scene.shadows.technique == "map" and any(l.cast_shadows for l in scene.lights):
        shadow = 4 * scene._shadow_buffers() * scene.shadow_map_size() ** 2
    return int(REQUEST_BASE + tris_smooth * SMOOTH_PER_TRIANGLE + tris_flat * FLAT_PER_TRIANGLE
               + texels * TEXEL_BYTES + pixels * (FRAME_PER_PIXEL + samples * FRAME_PER_SAMPLE + ENCODE_PER_PIXEL)
               + shadow)
