"""What a scene will cost to render, estimated from the scene alone, before it is queued.

A legal scene can still be enormous (16 shadow-casting point lights with
81 PCF taps over 255 finely tessellated spheres needs minutes): admission
refuses what cannot finish within the render time limit instead of letting
it hold the render thread until the watchdog gives up on it.

The estimate is a sum of terms, each a count times a rate:

* ``tessellation``: triangles of every distinct tessellation, built and
  uploaded (a cache hit is free, but admission assumes a miss);
* ``triangles``: triangles the main pass draws;
* ``shadow triangles``: casters' triangles times the shadow faces that draw
  them (one per directional or spot light, six per point light, one per
  light of a planar mask);
* ``shadow texels``: texels of every shadow buffer cleared, plus those each
  caster's box covers in it;
* ``fragments``: pixels each object's box covers on screen (every object
  is shaded where its box projects: an upper bound, overdraw included);
* ``light fragments``: those fragments times the scene's lights;
* ``shadow lookups``: those fragments times each shadowed light's taps
  ((2n + 1)² with n = ⌈pcf_radius⌉ ≤ 4 under PCF, as the shader loops);
* ``samples``: fragments times the extra samples of MSAA;
* ``pixels``: the frame's clear and readback;
* ``objects``: the fixed cost of every object (its transform, materials,
  culling and instance data), of every distinct geometry (built,
  uploaded, bound and drawn with a call of its own, whatever its
  triangles: 10,000 boxes of distinct sizes cost seconds, 10,000 of one
  size draw instanced in a fraction of that) and of every distinct
  texture and bump state (`scene.texture.binding_state`: its own
  textures and draw);
* ``programs``: shader programs of the scene's distinct feature sets, each
  compiled on its first use (admission assumes none is cached).

The rates are seconds per unit on Mesa 22.3.6 llvmpipe (LLVM 15.0.6, 256
bits) with two cores (a Debian 12 VM, x86_64, 24 GB), measured by
`bench/cost_rates.py`: the largest of five runs while the machine served
other work too (loads of 1.8 to 7.5 on its two cores), so they err on the
slow side (a quiet run measures a half to a third of them); a GPU is far
faster. `max_render_cost_s` (renderer.limits) defaults to half the render
time limit: a scene priced at the limit finishes in time with the CPUs
shared by two renders.

Every count is bounded by the scene limits (objects, lights, triangles,
shadow texels), and the estimate itself costs a few milliseconds: box
corners are projected with numpy, the shadow buffers fitted exactly as the
shadow pass fits them (`renderer.shadows.buffers`).
"""
from __future__ import annotations

import dataclasses
import math
from typing import Optional

import numpy as np

from .shadows import buffers, participants
from .camera_setup import setup_camera
from .features import derive_features
from .geometry import box_corners, geometry_key, shape_bounds
from .scene import DirectionalLight, PointLight, Scene
from .scene.blending import blend_kind
from .scene.texture import texture_state
from .scene.transform import world_matrices

# Seconds per unit (see the module docstring for the machine and bench/cost_rates.py for how).
TESSELLATE_SMOOTH_S = 3.1e-6      # per triangle: surface, normals, indexed upload
TESSELLATE_FLAT_S = 3.3e-6        # per triangle: surface and de-indexed corners, uploaded
MESH_BUILD_S = 2.0e-6             # per triangle of a mesh: vertex normals, upload
MAIN_TRIANGLE_S = 8.5e-8          # per triangle of the main pass (vertex shading, setup)
DEPTH_TRIANGLE_S = 4.5e-8         # per triangle per shadow face
FRAGMENT_S = 5.0e-9               # per shaded fragment, no light
FRAGMENT_LIGHT_S = 1.25e-8        # per fragment per light
MAP_TAP_S = 7.2e-9                # per fragment per tap of a directional or spot buffer (and per texture read)
CUBE_TAP_S = 1.8e-8               # per fragment per tap of a point light's six-face atlas
SHADOW_TEXEL_S = 6.3e-9           # per shadow texel cleared or covered
SAMPLE_S = 8.0e-9                 # per fragment per extra MSAA sample
# Per shader program: compile, link and the first draw's code generation, which grow with the
# features compiled in (`Features.defines()`): 0.02-0.07 s for a plain program, 0.1-0.15 s with a
# texture and bump map or shadow maps, 0.2 s with all of them, when Mesa's on-disk shader cache
# does not have it yet (bench/cost_rates.py `compile_program` is noisy for that reason: a program
# compiled by an earlier process costs a few milliseconds).
COMPILE_S = 0.02
COMPILE_DEFINE_S = 0.006
PIXEL_S = 1.2e-8                  # per output pixel: clear, resolve and readback
OBJECT_S = 3.5e-5                 # per object: its matrices, materials, culling, instance data
# Per distinct geometry, by shape, beyond its triangles: surface, buffers, vertex array, its own draw.
GEOMETRY_S = {"box": 3.2e-4, "sphere": 6.0e-4, "cylinder": 7.8e-4, "cone": 1.1e-3, "torus": 1.25e-3,
              "plane": 1.0e-3, "mesh": 4.5e-4}
TEXTURE_STATE_S = 3.8e-4          # per distinct texture and bump state: textures uploaded and bound, its own draw

# The device's largest texture, which bounds a point light's face (`shadows.buffers.fit_point`):
# llvmpipe's; a smaller one only makes the buffers smaller than priced.
MAX_TEXTURE_SIZE = 16384


@dataclasses.dataclass(frozen=True)
class Term:
    """One term of the estimate: what is counted, how many, and the field that drives it."""
    name: str
    seconds: float
    loc: tuple                 # path in the scene, as a 422's `loc` (without "body")
    detail: str                # the numbers, for the message
    advice: str                # what lowers it


@dataclasses.dataclass(frozen=True)
class Cost:
    terms: tuple[Term, ...]

    @property
    def seconds(self) -> float:
        return sum(t.seconds for t in self.terms)

    @property
    def largest(self) -> Term:
        return max(self.terms, key=lambda t: t.seconds)

    def message(self, limit_s: float) -> str:
        big = self.largest
        return (f"this scene would take about {self.seconds:.3g} s to render, over the limit of {limit_s:g} s; "
                f"its largest cost is {big.name}: {big.detail} ≈ {big.seconds:.3g} s ({big.advice})")


def _n(x: float) -> str:
    return f"{x:,.0f}" if x < 1e9 else f"{x:.3g}"


# The parameter of each shape that sets its triangle count, for a term's `loc`.
_TESSELLATION_FIELD = {"sphere": "segments", "torus": "segments", "cylinder": "segments", "cone": "segments",
                       "plane": "subdivisions", "box": "size"}


def _object_loc(scene: Scene, i: int) -> tuple:
    """The loc of the field that sets objects[i]'s triangle count (with the union's tag, as pydantic's are)."""
    obj = scene.drawables[i]
    field = _TESSELLATION_FIELD.get(obj.shape) or ("data" if getattr(obj, "data", None) is not None else "faces")
    return ("objects", i, obj.shape, field)


# The 12 edges of a box, as pairs of `box_corners` indices (corner c has bit 2: x, bit 1: y, bit 0: z).
_EDGES = np.array([(a, a | bit) for a in range(8) for bit in (1, 2, 4) if not a & bit])
_EDGE_FROM, _EDGE_TO = _EDGES[:, 0].copy(), _EDGES[:, 1].copy()


def projected_coverage(corners: np.ndarray, view_proj: np.ndarray, width: float, height: float) -> np.ndarray:
    """Texels (N,) of a width × height viewport that the bounding rectangles of projected boxes cover.

    corners: (N, 8, 3) box corners in the matrix's input space; view_proj: (4, 4) to clip space.
    Each box is clipped by the near plane (z + w ≥ 0) as the rasteriser clips it: the rectangle
    bounds its corners in front and the points where its edges cross the plane. A box wholly
    behind it covers nothing.
    """
    if len(corners) == 0:
        return np.zeros(0)
    clip = corners @ view_proj[:, :3].T + view_proj[:, 3]          # (N, 8, 4)
    d = clip[..., 2] + clip[..., 3]                                 # (N, 8) signed distance to the near plane
    a, b = clip[:, _EDGE_FROM], clip[:, _EDGE_TO]                   # (N, 12, 4)
    da, db = d[:, _EDGE_FROM], d[:, _EDGE_TO]
    crosses = (da >= 0) != (db >= 0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        t = np.where(crosses, da / np.where(crosses, da - db, 1.0), 0.0)
        cut = a + (b - a) * t[..., None]
        points = np.concatenate([clip, cut], axis=1)                # (N, 20, 4)
        keep = np.concatenate([d >= 0, crosses], axis=1)
        w = points[..., 3]
        keep &= w > 0
        ndc = points[..., :2] / np.where(keep, w, 1.0)[..., None]
    # NaN counts as 0; an infinity needs no replacing, since the bounds are clipped to ±1 below.
    ndc = np.where(np.isnan(ndc), 0.0, ndc)
    kept = keep[..., None]
    lo = np.clip(np.where(kept, ndc, np.inf).min(axis=1), -1.0, 1.0)
    hi = np.clip(np.where(kept, ndc, -np.inf).max(axis=1), -1.0, 1.0)
    side = np.maximum(hi - lo, 0.0) / 2.0                           # (N, 2)
    frac = side[:, 0] * side[:, 1]
    return np.where(keep.any(axis=1), frac, 0.0) * (width * height)


# Fragments each front-facing triangle adds beyond its object's covered area: the rasteriser
# shades whole 2 × 2 quads, so a triangle of a pixel or less still costs up to a quad, and under
# MSAA every sample it covers can start one. Measured on llvmpipe with a 81-tap PCF point light,
# 512² (bench/cost_rates.py `triangle_fragments`): 1.5 extra fragments per front-facing triangle
# of a sphere of 1 M triangles, 7 with 4 samples. Half of a closed surface's faces are culled.
QUAD_FRAGMENTS = 4
QUAD_FRAGMENTS_MSAA = 8
# The shapes whose tessellations are closed (`Surface.closed`); a mesh is priced as open.
CLOSED_SHAPES = frozenset({"sphere", "box", "cylinder", "cone", "torus"})


def _taps(scene: Scene) -> int:
    sh = scene.shadows
    if sh.technique != "map" or sh.filter != "pcf":
        return 1
    n = min(max(math.ceil(sh.pcf_radius), 1), 4)
    return (2 * n + 1) ** 2


def estimate(scene: Scene) -> Cost:
    """The terms of `scene`'s render cost (see the module docstring)."""
    objs = scene.drawables
    w, h = scene.width, scene.height
    pixels = w * h
    terms = [Term("pixels", pixels * PIXEL_S, ("width",), f"{w}×{h} pixels", "a smaller image")]
    if not objs:
        return Cost(tuple(terms))
    worlds = world_matrices([o.transform for o in objs])
    depth_pass = any(participants.shadowed_lights(scene))          # a depth or planar-mask pass runs
    boxes = box_corners(np.stack([shape_bounds(o) for o in objs]), worlds)          # (N, 8, 3)
    # Distinct by value: a frozen dataclass hashes and compares the tuple `key()` gives, and a dict keeps
    # the first-seen order, so the sum below adds the same numbers in the same order.
    feature_sets = dict.fromkeys(derive_features(scene, participants.buffered_objects(scene, boxes=boxes)))
    compile_s = sum(COMPILE_S + COMPILE_DEFINE_S * len(f.defines()) for f in feature_sets)
    compile_s += COMPILE_S if depth_pass else 0.0                      # the depth or planar-mask program
    terms.append(Term("programs", compile_s, ("objects",),
                      f"{len(feature_sets) + depth_pass} shader program(s) of distinct feature sets",
                      "fewer distinct materials, shading modes and textures"))
    tris = np.array([o.triangle_count() for o in objs], dtype=np.float64)

    # Tessellation: once per distinct key, smooth and/or flat as the objects using it are shaded.
    # The depth pass draws the smooth (indexed) variant of every caster.
    variants: dict[tuple, list] = {}
    for i, o in enumerate(objs):
        entry = variants.setdefault(geometry_key(o), [i, False, False])
        flat = scene.shading_of(o) == "flat"
        entry[1] |= flat
        entry[2] |= not flat or (depth_pass and o.cast_shadows)
    build = np.zeros(len(objs))
    for i, flat, smooth in variants.values():
        o = objs[i]
        rate_smooth = MESH_BUILD_S if o.shape == "mesh" else TESSELLATE_SMOOTH_S
        build[i] = tris[i] * ((TESSELLATE_FLAT_S if flat else 0.0) + (rate_smooth if smooth else 0.0))
    i = int(np.argmax(build))
    terms.append(Term("tessellation", float(build.sum()), _object_loc(scene, i),
                      f"{_n(sum(tris[v[0]] for v in variants.values()))} triangles in {len(variants)} distinct "
                      f"tessellations (objects[{i}]: {_n(tris[i])})", "fewer segments, rings or faces"))
    geometry_s = sum(GEOMETRY_S[objs[v[0]].shape] for v in variants.values())
    states = len({texture_state(o) for o in objs if o.texture_sources()})
    terms.append(Term("objects", len(objs) * OBJECT_S + geometry_s + states * TEXTURE_STATE_S, ("objects",),
                      f"{len(objs):,} object{'s' * (len(objs) > 1)} in {len(variants):,} distinct "
                      f"geometr{'ies' if len(variants) > 1 else 'y'}"
                      + (f" and {states:,} distinct texture state{'s' * (states > 1)}" if states else ""),
                      "fewer objects, or objects that share a shape and its tessellation (they draw instanced)"))
    terms.append(Term("triangles", float(tris.sum()) * MAIN_TRIANGLE_S, _object_loc(scene, int(np.argmax(tris))),
                      f"{_n(tris.sum())} triangles drawn", "fewer segments, rings or faces"))

    eye = np.asarray(scene.camera.position, dtype=np.float64)
    camera = setup_camera(scene.camera, w, h, list(boxes))
    covered = projected_coverage(boxes - eye, camera.view_proj, w, h)              # (N,) pixels
    # Shaded fragments: each object's covered pixels, and a quad per triangle of an object in view.
    # A cut-out's holes open its surface (no culling); a blended object draws twice (its depth, its colour).
    front = np.array([(0.5 if o.shape in CLOSED_SHAPES and not (o.texture is not None and o.texture.cuts) else 1.0)
                      * (2.0 if blend_kind(o) else 1.0) for o in objs])
    quads = QUAD_FRAGMENTS_MSAA if scene.output.samples > 1 else QUAD_FRAGMENTS
    shaded = covered + np.where(covered > 0, quads * front * tris, 0.0)
    fragments = float(shaded.sum())
    terms.append(Term("fragments", fragments * FRAGMENT_S, ("width",),
                      f"{_n(fragments)} fragments ({len(objs)} objects' boxes over {w}×{h} pixels and a quad "
                      f"per triangle in view)",
                      "a smaller image, or fewer overlapping objects"))
    n_lights = len(scene.lights)
    if n_lights:
        terms.append(Term("light fragments", fragments * n_lights * FRAGMENT_LIGHT_S, ("lights",),
                          f"{_n(fragments)} fragments × {n_lights} lights", "fewer lights or a smaller image"))
    samples = scene.output.samples
    if samples > 1:
        terms.append(Term("samples", fragments * (samples - 1) * SAMPLE_S, ("output", "samples"),
                          f"{_n(fragments)} fragments × {samples - 1} extra samples", "fewer samples"))
    # A height field reads four taps (its central differences), a colour texture, normal map or emission map one.
    taps = [[4 if path == ("bump", "height") else 1 for path, _ in o.texture_sources()] for o in objs]
    reads = np.array([sum(t) for t in taps]) * shaded
    if reads.sum():
        j = int(np.argmax(reads))
        terms.append(Term("texture reads", float(reads.sum()) * MAP_TAP_S,
                          ("objects", j, objs[j].shape, objs[j].texture_sources()[0][0][0]),
                          f"{_n(reads.sum())} texel reads (a bump height field reads four)", "fewer textured pixels"))
    terms += _shadow_terms(scene, boxes, tris, covered, shaded, eye)
    return Cost(tuple(terms))


def _shadow_terms(scene: Scene, boxes: np.ndarray, tris: np.ndarray, covered: np.ndarray, shaded: np.ndarray,
                  eye: np.ndarray) -> list[Term]:
    """boxes (N, 8, 3) world corners; tris (N,); covered, shaded (N,): each object's screen pixels
    and shaded fragments."""
    dirs, points, spots = participants.shadowed_lights(scene)
    lights = dirs + points + spots
    if not lights:
        return []
    objs = scene.drawables
    cast = [i for i, o in enumerate(objs) if o.cast_shadows]
    receive = np.array([o.receive_shadows for o in objs])
    index = {id(l): k for k, l in enumerate(scene.lights)}
    sh = scene.shadows
    faces, texels, per_light = 0.0, 0.0, []
    if sh.technique == "planar":
        masks = (len(lights) + 3) // 4
        texels = masks * float(scene.width * scene.height) + len(lights) * float(covered[cast].sum())
        per_light = [(l, 1) for l in lights]
        taps, tap_s = 1, MAP_TAP_S
        lookups = float(shaded[receive].sum()) * len(lights)
        lookup_s = lookups * tap_s
        faces = float(len(lights))
        size_detail = f"{masks} masks of {scene.width}×{scene.height}"
    else:
        caster_boxes = [boxes[i] for i in cast]
        receiver_boxes = [boxes[i] for i in range(len(objs)) if receive[i]]
        map_size = scene.shadow_map_size()
        taps = _taps(scene)
        lookups, lookup_s, sizes = 0.0, 0.0, []
        recv_fragments = float(shaded[receive].sum())
        rel = np.stack(caster_boxes) - eye
        for l in lights:
            if isinstance(l, DirectionalLight):
                setup = buffers.fit_directional(l, eye, caster_boxes, receiver_boxes, map_size, caster_boxes)
            elif isinstance(l, PointLight):
                setup = buffers.fit_point(l, eye, caster_boxes, receiver_boxes, map_size, MAX_TEXTURE_SIZE)
            else:
                setup = buffers.fit_spot(l, eye, caster_boxes, receiver_boxes, map_size, caster_boxes)
            texels += float(setup.size[0] * setup.size[1])
            for (_, _, vw, vh), vp in setup.faces:
                texels += float(projected_coverage(rel, vp, vw, vh).sum())
            per_light.append((l, len(setup.faces)))
            faces += len(setup.faces)
            sizes.append(setup.size)
            lookups += recv_fragments * taps
            lookup_s += recv_fragments * taps * (CUBE_TAP_S if isinstance(l, PointLight) else MAP_TAP_S)
        size_detail = f"{len(lights)} buffers, map_size {map_size}"
    caster_tris = float(tris[cast].sum())
    # The light whose buffer draws the most: the field a client changes to lower the term.
    top, top_faces = max(per_light, key=lambda p: p[1])
    light_loc = ("lights", index[id(top)], top.type, "cast_shadows")
    out = [Term("shadow triangles", caster_tris * faces * DEPTH_TRIANGLE_S, light_loc,
                f"{_n(caster_tris)} caster triangles × {faces:g} shadow faces ({len(lights)} shadow-casting lights)",
                "fewer shadow-casting lights or caster triangles"),
           Term("shadow texels", texels * SHADOW_TEXEL_S,
                ("shadows", "map_size") if sh.technique == "map" else ("shadows", "technique"),
                f"{_n(texels)} texels ({size_detail})", "a smaller shadows.map_size or fewer shadow-casting lights")]
    if lookups:
        pcf = sh.technique == "map" and sh.filter == "pcf"
        out.append(Term("shadow lookups", lookup_s, ("shadows", "pcf_radius") if pcf else light_loc,
                        f"{_n(lookups / (taps * len(lights)))} receiving fragments × {len(lights)} shadowed lights × "
                        f"{taps} taps = {_n(lookups)} lookups",
                        "PCF taps are 9 up to pcf_radius 1, 25 up to 2, 49 up to 3 and 81 beyond; filter \"hard\" "
                        "takes 1" if pcf else "fewer shadow-casting lights"))
    return out


def check_cost(scene: Scene, limit_s: Optional[float]) -> Optional[Cost]:
    """The scene's estimate (None when there is no limit and so no price); a pydantic ValidationError
    naming the largest term when `scene` is priced over `limit_s`.

    Called through renderer.admission, from the scene model's last validator: the error's `loc` points at the
    field that drives the largest term, its message gives the numbers, its
    `ctx` the estimate, the limit and the term. None: no limit.
    """
    if limit_s is None:
        return None
    cost = estimate(scene)
    if cost.seconds <= limit_s:
        return cost
    from pydantic import ValidationError
    from pydantic_core import InitErrorDetails, PydanticCustomError

    big = cost.largest
    value = scene
    for part in big.loc:
        value = value[part] if isinstance(part, int) else getattr(value, part, value)
    if not isinstance(value, (int, float, bool, str)):
        value = None
    ctx = {"estimate_s": round(cost.seconds, 3), "limit_s": limit_s, "term": big.name,
           "term_s": round(big.seconds, 3)}
    # The message is the template: braces would be read as fields of ctx.
    err = PydanticCustomError("render_cost", cost.message(limit_s).replace("{", "(").replace("}", ")"), ctx)
    raise ValidationError.from_exception_data("Scene", [InitErrorDetails(type=err, loc=big.loc, input=value)])
