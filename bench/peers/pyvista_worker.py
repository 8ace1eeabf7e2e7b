"""Contender: PyVista off screen (its own environment; VTK's PyPI wheel, EGL window).

The bench scene as a retained VTK scene: the same tessellation with its
normals, a positional scene light with the spot cone, VTK's shadow-map pass
when the scene casts shadows (baked at the scene's `map_size`), multisampling off. Each frame turns the
sphere's actor, renders (`render()`: `screenshot` alone would read back
the previous frame), reads back and encodes with Pillow
at zlib level 1.
"""
from __future__ import annotations

import os

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

import numpy as np

from bench.common import casts_shadows
from bench.floor.gl_loop import _primitives, surface_for
from bench.stdio_worker import pillow_png_level1, serve


def _orientation(obj):
    return tuple(obj.get("transform", {}).get("rotate", (0.0, 0.0, 0.0)))


class PyVistaPeer:
    def setup(self, scene):
        import pyvista as pv

        prims = _primitives()
        w, h = scene["width"], scene["height"]
        self.pl = pv.Plotter(off_screen=True, window_size=(w, h), lighting="none")
        self.pl.disable_anti_aliasing()
        self.pl.ren_win.SetMultiSamples(0)
        self.pl.set_background(scene.get("background", (0, 0, 0)))
        self.actors = []
        for obj in scene["objects"]:
            s = surface_for(obj, prims)
            faces = np.hstack([np.full((len(s.faces), 1), 3), s.faces]).ravel()
            mesh = pv.PolyData(s.positions, faces)
            mesh.point_data["Normals"] = s.normals
            mesh.point_data.active_normals_name = "Normals"
            mat = obj.get("material", {})
            actor = self.pl.add_mesh(mesh, color=mat.get("color", (1, 1, 1)), smooth_shading=True,
                                     ambient=mat.get("ambient", 1.0) * scene.get("ambient", 0.2),
                                     diffuse=mat.get("diffuse", 1.0), specular=mat.get("specular", 0.0),
                                     specular_power=mat.get("shininess", 1.0))
            actor.position = obj.get("transform", {}).get("translate", (0, 0, 0))
            actor.orientation = _orientation(obj)
            self.actors.append(actor)
        light = scene["lights"][0]
        lp = np.asarray(light["position"], dtype=np.float64)
        ld = np.asarray(light["direction"], dtype=np.float64)
        spot = pv.Light(position=tuple(lp), focal_point=tuple(lp + ld), color="white", light_type="scene light",
                        positional=True, cone_angle=light.get("cutoff", 45), exponent=light.get("exponent", 1) or 1)
        self.pl.add_light(spot)
        map_size = None
        if casts_shadows(scene):
            self.pl.enable_shadows()
            # VTK bakes 1024² maps unless told; the bench scene names its own size.
            map_size = scene.get("shadows", {}).get("map_size", 2048)
            self.pl.renderer._render_passes._shadow_map_pass.GetShadowMapBakerPass().SetResolution(map_size)
        cam = scene["camera"]
        self.pl.camera.position = tuple(cam["position"])
        self.pl.camera.focal_point = tuple(cam["target"])
        self.pl.camera.up = tuple(cam.get("up", (0, 1, 0)))
        self.pl.camera.view_angle = cam.get("fov", 45)
        self.pl.camera.clipping_range = (cam.get("near", 0.1), cam.get("far", 100))
        self.pl.render()
        return {"renderer": self.pl.ren_win.GetClassName(), "shadow_pass": casts_shadows(scene),
                "multisampling": self.pl.ren_win.GetMultiSamples(), "shadow_map": map_size}

    def render(self, scene):
        for actor, obj in zip(self.actors, scene["objects"]):
            actor.orientation = _orientation(obj)
        # screenshot() alone reads the window back without rendering again.
        self.pl.render()
        return self.pl.screenshot(None, return_img=True)

    def encode(self, pixels):
        return pillow_png_level1(pixels)


if __name__ == "__main__":
    serve(PyVistaPeer())
