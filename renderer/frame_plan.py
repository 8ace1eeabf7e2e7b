"""The frame plan: everything one frame draws, decided before any pass runs.

`plan_frame` turns a validated scene into a `FramePlan`: per object its
model matrix, features, program, vertex arrays, textures and world bounds;
the camera fitted to those bounds; which objects may cull back faces; which
lights cast and which objects each one's depth pass draws; the bytes of the
Lights block. The passes (`renderer.passes`) read the plan and draw.
"""
from __future__ import annotations

import dataclasses
from typing import Callable, Optional

import numpy as np
import moderngl

from . import culling
from .camera_setup import CameraSetup, setup_camera
from .features import Features, derive_features
from .geometry import box_corners
from .gpu.programs import Programs
from .gpu.resources import GpuGeometry, VertexArrays
from .gpu.textures import ObjectTextures, TextureCache, object_textures
from .lights_block import pack_lights
from .scene import Scene
from .shadows.participants import buffered_objects, shadowed_lights


@dataclasses.dataclass
class DrawItem:
    """One object ready to draw. model: (4, 4) camera-relative, float64; corners: (8, 3) world bounds."""
    obj: object
    features: Features
    program: moderngl.Program
    vao: VertexArrays
    model: np.ndarray
    geometry: GpuGeometry                         # its buffers, for the shadow passes' vertex arrays
    corners: np.ndarray
    textures: Optional[ObjectTextures] = None     # texture and bump state, when the program reads any
    closed: bool = False                          # its surface bounds a solid (`Surface.closed`)
    cull_back: bool = False                       # closed and wholly beyond the near plane

    @property
    def front_face(self) -> str:
        """The winding of its outward faces: a mirroring transform reverses it."""
        return "cw" if np.linalg.det(self.model[:3, :3]) < 0 else "ccw"


@dataclasses.dataclass
class FramePlan:
    """One frame, planned. Lists of objects run in scene order, less objects that cover no pixel."""
    scene: Scene
    eye: np.ndarray                    # (3,) world position of the camera
    features: list[Features]           # one per scene object (including those not drawn)
    items: list[DrawItem]
    camera: CameraSetup
    shadowed_lights: list              # the lights that cast, in global shadow order k
    buffered: list                     # per shadowed light, the scene indices its depth pass draws
    lights_data: bytes                 # the Lights block
    uploads: int                       # geometry buffers and texture images uploaded while planning

    @property
    def culled(self) -> int:
        return sum(item.cull_back for item in self.items)

    def labels(self, samples: int) -> list[str]:
        """What ran, for X-Render-Features; samples: the multisampling the framebuffer got."""
        out = sorted({lab for f in self.features for lab in f.labels()})
        if self.culled:
            out.append(f"back_faces_culled={self.culled}")
        asked = self.scene.output.samples
        if asked > 1:
            out.append(f"samples={samples}" + (f" (asked {asked})" if samples != asked else ""))
        return out


def plan_frame(scene: Scene, programs: Programs, geometry_for: Callable[[object], GpuGeometry],
               textures: TextureCache) -> FramePlan:
    """Decide the frame, compiling, uploading and binding what it lacks (counted in `uploads`)."""
    worlds = [obj.transform.to_matrix() for obj in scene.objects]
    buffered = buffered_objects(scene, worlds)
    features = derive_features(scene, buffered)
    eye = np.asarray(scene.camera.position, dtype=np.float64)
    items: list[DrawItem] = []
    uploads = 0
    for obj, feat, world in zip(scene.objects, features, worlds):
        geo = geometry_for(obj)
        if len(geo.surface.faces) == 0:
            continue  # every triangle degenerate (a vanishing size): it covers no pixel
        up0 = geo.uploads
        key, program = programs.main(feat)
        vao = geo.vertex_array(program, key, flat=feat.shading == "flat")
        uploads += geo.uploads - up0
        tex0 = textures.uploads
        bound = object_textures(textures, obj, feat)
        uploads += textures.uploads - tex0
        model = world.copy()
        model[:3, 3] -= eye
        items.append(DrawItem(obj, feat, program, vao, model, geo, box_corners(geo.local_bounds, world),
                              textures=bound, closed=geo.surface.closed))
    camera = setup_camera(scene.camera, scene.width, scene.height, [it.corners for it in items])
    for item in items:
        item.cull_back = culling.cull_back_faces(item.closed, item.corners, camera)
    lights = [l for group in shadowed_lights(scene) for l in group]
    return FramePlan(scene, eye, features, items, camera, lights, buffered, pack_lights(scene, eye), uploads)
