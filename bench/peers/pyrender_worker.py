"""Contender: pyrender (its own environment: numpy < 2, PyOpenGL through EGL).

The bench scene as a retained pyrender scene: the same tessellation (shaded's
`primitives.py`), a SpotLight with its shadow map (pyrender's is fixed at
2048²) when the scene casts shadows; each frame moves the sphere's node,
renders, reads back and encodes with Pillow at zlib level 1. pyrender's
offscreen framebuffer is always 4× multisampled (it cannot be turned off),
and its material model is metallic-roughness PBR.
"""
from __future__ import annotations

import math
import os

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import numpy as np

from bench.common import casts_shadows
from bench.floor.gl_loop import _primitives, look_at, model_matrix, surface_for
from bench.stdio_worker import pillow_png_level1, serve


class PyrenderPeer:
    def setup(self, scene):
        import pyrender
        import trimesh

        self.pr = pyrender
        prims = _primitives()
        # pyrender's ambient term is not Hill's: a third of the scene's I_a looks alike.
        self.scene = pyrender.Scene(ambient_light=[scene.get("ambient", 0.2) / 3] * 3,
                                    bg_color=list(scene.get("background", (0, 0, 0))) + [1.0])
        self.nodes = []
        for obj in scene["objects"]:
            s = surface_for(obj, prims)
            tm = trimesh.Trimesh(vertices=s.positions, faces=s.faces, vertex_normals=s.normals, process=False)
            mat = obj.get("material", {})
            spec = mat.get("specular", 0.0)
            material = pyrender.MetallicRoughnessMaterial(
                baseColorFactor=list(mat.get("color", (1, 1, 1))) + [1.0], metallicFactor=0.0,
                roughnessFactor=1.0 - 0.5 * spec if spec else 1.0)
            node = self.scene.add(pyrender.Mesh.from_trimesh(tm, material=material, smooth=True),
                                  pose=model_matrix(obj))
            self.nodes.append(node)
        cam = scene["camera"]
        w, h = scene["width"], scene["height"]
        camera = pyrender.PerspectiveCamera(yfov=math.radians(cam.get("fov", 45)), znear=cam.get("near", 0.1),
                                            zfar=cam.get("far", 100), aspectRatio=w / h)
        self.scene.add(camera, pose=np.linalg.inv(look_at(cam["position"], cam["target"])))
        light = scene["lights"][0]
        lp = np.asarray(light["position"], dtype=np.float64)
        ld = np.asarray(light["direction"], dtype=np.float64)
        cutoff = math.radians(light.get("cutoff", 45))
        spot = pyrender.SpotLight(color=[1.0, 1.0, 1.0], intensity=40.0,
                                  innerConeAngle=cutoff * (1 - light.get("penumbra", 0.0)), outerConeAngle=cutoff)
        self.scene.add(spot, pose=np.linalg.inv(look_at(lp, lp + ld)))
        self.flags = pyrender.RenderFlags.SHADOWS_SPOT if casts_shadows(scene) else pyrender.RenderFlags.NONE
        self.renderer = pyrender.OffscreenRenderer(w, h)
        from OpenGL import GL
        return {"renderer": GL.glGetString(GL.GL_RENDERER).decode(), "shadow_pass": bool(self.flags),
                "multisampling": "4 (fixed by pyrender)"}

    def render(self, scene):
        for node, obj in zip(self.nodes, scene["objects"]):
            self.scene.set_pose(node, model_matrix(obj))
        color, _ = self.renderer.render(self.scene, flags=self.flags)
        return color

    def encode(self, pixels):
        return pillow_png_level1(pixels)


if __name__ == "__main__":
    serve(PyrenderPeer())
