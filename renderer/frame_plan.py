"""The frame plan: everything one frame draws, decided before any pass runs.

`plan_frame` turns a validated scene into a `FramePlan`. Objects that share
a geometry (`geometry_key`), a feature set and a texture state form one
`Batch`, whose per-member numbers are arrays computed for all members at
once: model matrices, normal matrices, materials, world bounds, back-face
culling. The camera is fitted to those bounds; the plan also holds which
lights cast and which objects each one's depth pass draws, and the bytes of
the Lights block. The passes (`renderer.passes`) read the plan and draw it
as `runs`: a batch's members drawn with one instanced draw call each run
(`Batch.instanced`), or one draw call per object.
"""
from __future__ import annotations

import dataclasses
from typing import Callable, Optional

import numpy as np
import moderngl

from . import culling
from .camera_setup import CameraSetup, setup_camera
from .features import Features, derive_features
from .geometry import box_corners, geometry_key
from .gpu.programs import Programs
from .gpu.resources import PIECE_VERTICES, GpuGeometry, VertexArrays
from .gpu.textures import ObjectTextures, TextureCache, object_textures
from .lights_block import ambient_sum, pack_lights
from .scene import Scene
from .scene.texture import texture_state
from .scene.transform import world_matrices
from .shadows.participants import buffered_objects, shadowed_lights

# Material numbers are clamped where float32 would overflow in the shader's products.
AMBIENT_MAX = 1e30
COEFFICIENT_MAX = 1e15


def normal_matrices(models: np.ndarray) -> np.ndarray:
    """(n, 3, 3): inverse transposes of the models' (n, 4, 4) 3×3 parts, each scaled to unit size
    (only directions matter)."""
    n = np.linalg.inv(models[:, :3, :3]).transpose(0, 2, 1)
    return n / np.abs(n).max(axis=(1, 2), keepdims=True)


def instanceable(features: Features) -> bool:
    """Whether objects of `features` can draw instanced: the per-instance attributes (10 locations:
    model, normal matrix, ambient, k_d, k_s with shininess) and the vertex attributes fit in the
    16 vertex inputs GL guarantees. A flat bump-mapped program reads 7 locations of its own. An
    emission-mapped program reads its emission as a uniform (the instanced ambient term holds it); a
    blended object draws alone, in the blending order."""
    return not (features.shading == "flat" and features.bump is not None) and features.emission_map is None \
        and features.blend is None


@dataclasses.dataclass
class Batch:
    """Objects of one geometry, program and texture state, in scene order; arrays run over its n members.

    index (n,): scene indices; models (n, 4, 4): camera-relative, float64; normals (n, 3, 3);
    corners (n, 8, 3): world bounds; ambient, kd, ks (n, 3) and shininess (n,): the material
    terms, float64 (ambient less the emission where an emission map scales it: emission (n, 3)); cull_back (n,): closed and wholly beyond the near plane; mirrored (n,):
    the transform reverses the winding of the outward faces.
    """
    features: Features
    program_key: tuple
    program: moderngl.Program
    vao: VertexArrays
    geometry: GpuGeometry                         # its buffers, for the shadow passes' vertex arrays
    textures: Optional[ObjectTextures]            # texture and bump state, when the program reads any
    closed: bool                                  # its surface bounds a solid (`Surface.closed`)
    objects: list
    index: np.ndarray
    models: np.ndarray
    normals: np.ndarray
    corners: np.ndarray
    ambient: np.ndarray
    kd: np.ndarray
    ks: np.ndarray
    shininess: np.ndarray
    mirrored: np.ndarray
    emission: Optional[np.ndarray] = None
    opacity: Optional[np.ndarray] = None          # (n,) blended members' opacities
    cull_back: Optional[np.ndarray] = None

    @property
    def instanced(self) -> bool:
        """Whether its program reads per-instance attributes (`Features.instanced`)."""
        return self.features.instanced

    def runs(self, members: np.ndarray) -> list[np.ndarray]:
        """`members` (positions in the batch, ascending) split by the GL state of their draw:
        back-face culling and front-face winding. Each run is one instanced draw call.

        A run shades at most PIECE_VERTICES vertices (`gpu.resources`), as one piece of a
        large surface does, so that no draw call holds Python's GIL for long.
        """
        state = self.cull_back[members] * 2 + self.mirrored[members]
        step = max(1, PIECE_VERTICES // max(3 * len(self.geometry.surface.faces), 1))
        out = []
        for s in np.unique(state):
            same = members[state == s]
            out.extend(same[k:k + step] for k in range(0, len(same), step))
        return out


@dataclasses.dataclass
class DrawItem:
    """One object of a batch. model: (4, 4) camera-relative, float64; corners: (8, 3) world bounds."""
    obj: object
    model: np.ndarray
    geometry: GpuGeometry
    corners: np.ndarray


@dataclasses.dataclass
class FramePlan:
    """One frame, planned. Batches run in the scene order of their first members, less objects
    that cover no pixel."""
    scene: Scene
    eye: np.ndarray                    # (3,) world position of the camera
    features: list[Features]           # one per scene object (including those not drawn)
    batches: list[Batch]
    camera: CameraSetup
    shadowed_lights: list              # the lights that cast, in global shadow order k
    buffered: list                     # per shadowed light, the scene indices its depth pass draws
    lights_data: bytes                 # the Lights block
    uploads: int                       # geometry buffers and texture images uploaded while planning

    @property
    def items(self) -> list[DrawItem]:
        """Every drawn object, in scene order."""
        out = [(int(i), DrawItem(b.objects[k], b.models[k], b.geometry, b.corners[k]))
               for b in self.batches for k, i in enumerate(b.index)]
        return [item for _, item in sorted(out, key=lambda t: t[0])]

    @property
    def culled(self) -> int:
        return int(sum(b.cull_back.sum() for b in self.batches))

    def runs(self, select: Callable[[Batch], np.ndarray]) -> list[tuple[Batch, np.ndarray]]:
        """Draw calls in the scene order of their first objects: (batch, member positions).

        select(batch): the positions of the members to draw (ascending). An instanced batch
        gives one call per `Batch.runs`, any other one call per member.
        """
        calls = []
        for b in self.batches:
            members = select(b)
            if len(members) == 0:
                continue
            runs = b.runs(members) if b.instanced else [members[k:k + 1] for k in range(len(members))]
            calls.extend((int(b.index[r[0]]), n, b, r) for n, r in enumerate(runs))
        calls.sort(key=lambda c: c[:2])
        return [(b, r) for *_, b, r in calls]

    def labels(self, samples: int) -> list[str]:
        """What ran, for X-Render-Features; samples: the multisampling the framebuffer got."""
        out = sorted({lab for f in set(self.features) for lab in f.labels()})
        if self.culled:
            out.append(f"back_faces_culled={self.culled}")
        asked = self.scene.output.samples
        if asked > 1:
            out.append(f"samples={samples}" + (f" (asked {asked})" if samples != asked else ""))
        return out


def _group(scene: Scene, features: list[Features]) -> list[list[int]]:
    """Scene indices by (geometry, features, texture state), groups in order of their first members.

    Objects whose programs read textures share a group only when their texture and bump
    specifications are equal (the state the group binds once).
    """
    groups: dict[tuple, list[int]] = {}
    for i, (obj, feat) in enumerate(zip(scene.drawables, features)):
        textured = feat.texture is not None or feat.bump is not None or feat.emission_map is not None \
            or feat.alpha_cutoff or feat.blend == "texture" or feat.layer == "uv"
        state = texture_state(obj) if textured else None
        groups.setdefault((geometry_key(obj), feat, state), []).append(i)
    return list(groups.values())


def plan_frame(scene: Scene, programs: Programs, geometry_for: Callable[[object], GpuGeometry],
               textures: TextureCache, instancing: bool = True) -> FramePlan:
    """Decide the frame, compiling, uploading and binding what it lacks (counted in `uploads`).

    instancing: groups of two or more objects draw instanced; otherwise every object draws alone.
    """
    worlds = world_matrices([obj.transform for obj in scene.drawables])
    buffered = buffered_objects(scene, worlds)
    features = derive_features(scene, buffered)
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    amb_sum = ambient_sum(scene)
    # Every object's camera-relative model, normal matrix and winding at once, in three numpy calls:
    # per batch, 10,000 distinct geometries made 20,000 LAPACK calls, each of which gives the GIL up
    # and takes it back, and a thread waiting for it (the event loop) lost every one of those races:
    # it waited a second at a time.
    models_all = worlds.copy()
    models_all[:, :3, 3] -= eye
    normals_all = normal_matrices(models_all)
    mirrored_all = np.linalg.det(models_all[:, :3, :3]) < 0
    batches: list[Batch] = []
    uploads = 0
    for group in _group(scene, features):
        obj = scene.drawables[group[0]]
        geo = geometry_for(obj)
        if len(geo.surface.faces) == 0:
            continue  # every triangle degenerate (a vanishing size): it covers no pixel
        feat = features[group[0]]
        if instancing and len(group) > 1 and instanceable(feat):
            feat = dataclasses.replace(feat, instanced=True)
        up0 = geo.uploads
        key, program = programs.main(feat)
        vao = geo.vertex_array(program, key, flat=feat.shading == "flat")
        uploads += geo.uploads - up0
        tex0 = textures.uploads
        bound = object_textures(textures, obj, feat)
        uploads += textures.uploads - tex0
        index = np.array(group)
        world = worlds[index]
        models = models_all[index]
        objs = [scene.drawables[i] for i in group]
        mats = [o.material for o in objs]
        emission = np.array([m.emission for m in mats], dtype=np.float64).reshape(-1, 3)
        k_a = np.array([m.k_a() for m in mats], dtype=np.float64).reshape(-1, 3)
        batches.append(Batch(
            # A cut-out's holes open its surface: its back faces show through them and cast.
            feat, key, program, vao, geo, bound, geo.surface.closed and not feat.alpha_cutoff, objs, index, models,
            normals_all[index], box_corners(geo.local_bounds, world),
            ambient=np.minimum((0.0 if feat.emission_map else emission) + k_a * amb_sum, AMBIENT_MAX),
            kd=np.minimum(np.array([m.k_d() for m in mats], dtype=np.float64).reshape(-1, 3), COEFFICIENT_MAX),
            ks=np.minimum(np.array([m.k_s() for m in mats], dtype=np.float64).reshape(-1, 3), COEFFICIENT_MAX),
            shininess=np.array([m.shininess for m in mats], dtype=np.float64),
            mirrored=mirrored_all[index], emission=np.minimum(emission, AMBIENT_MAX),
            opacity=np.array([o.blend.opacity if o.blend is not None else 1.0 for o in objs])))
    drawn = np.concatenate([b.index for b in batches]) if batches else np.zeros(0, dtype=int)
    corners = np.concatenate([b.corners for b in batches]) if batches else np.zeros((0, 8, 3))
    camera = setup_camera(scene.camera, scene.width, scene.height, corners[np.argsort(drawn, kind="stable")])
    for b in batches:
        b.cull_back = np.broadcast_to(culling.cull_back_faces(b.closed, b.corners, camera), b.index.shape)
    lights = [l for group in shadowed_lights(scene) for l in group]
    return FramePlan(scene, eye, features, batches, camera, lights, buffered, pack_lights(scene, eye), uploads)
