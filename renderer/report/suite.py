"""The scenes of `shaded report` and the quality knobs varied on each.

A scene is an entry of `SCENES`: a base scene dict, what the GPU path must
support to render it (`needs`, probed at run time), and its knobs. A knob
is a list of settings, each a label and a patch (a function of the base
scene returning the scene to render); `reference` says whether one exact
reference serves every setting ("shared": the smooth shape, the continuous
texture) or each setting has its own ("each": e.g. a shading mode on a
mesh, where each mode is its own definition); `region` is which metrics
the knob is judged on ("interior" masks silhouettes, "all" does not, for
multisampling, whose whole effect is on edges); `supersample` is the
reference's k×k rays per pixel; `metric` the error the slope is fitted to
and the plot shows ("rmse", or "shadow_state": the share of covered pixels
whose lit/shadowed state is wrong, what a shadow buffer's resolution
changes); `theory` the expected slope of log error against log of the
knob's value, when there is one; `fits`, where error follows different laws
over parts of the range, (low, high, theory) per part instead.
"""
from __future__ import annotations

import base64
import copy
import dataclasses
import io
from typing import Callable

import numpy as np


@dataclasses.dataclass
class Knob:
    name: str
    settings: list                      # [(label, value (float or None), patch)]
    reference: str = "shared"           # shared | each
    region: str = "interior"            # interior | all
    supersample: int = 1
    theory: float | None = None
    metric: str = "rmse"                # rmse | shadow_state
    fits: tuple = ()                    # ((low, high, theory), …): fit these ranges of values separately


@dataclasses.dataclass
class ReportScene:
    name: str
    scene: dict
    knobs: list
    needs: tuple = ()


def _set(path: str, value) -> Callable[[dict], dict]:
    """A patch setting scene[path] (dotted; integers index lists) to value."""
    def patch(scene: dict) -> dict:
        s = copy.deepcopy(scene)
        keys = path.split(".")
        node = s
        for k in keys[:-1]:
            node = node[int(k)] if k.isdigit() else node.setdefault(k, {})
        node[keys[-1]] = value
        return s
    return patch


def _chain(*patches):
    def patch(scene):
        for p in patches:
            scene = p(scene)
        return scene
    return patch


def _png(arr: np.ndarray) -> str:
    from PIL import Image
    buf = io.BytesIO()
    Image.fromarray(arr).save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def checker_image(n: int, cells: int = 8) -> np.ndarray:
    """The procedural checker (cells per side, white / dark grey) baked at n×n texels (row 0 at the
    top of the image, t = 1)."""
    c = (np.arange(n) + 0.5) / n * cells
    even = (np.floor(c)[None, :] + np.floor(c[::-1])[:, None]) % 2 == 0
    v = np.where(even, 255, 26).astype(np.uint8)
    return np.repeat(v[..., None], 3, axis=2)


def noise_image(n: int, scale: float, seed: int, grey=(1.0, 0.1)) -> np.ndarray:
    """The procedural noise texture (grey colours[0], colours[1]: the default white and 0.1) baked at
    n×n texels (row 0 at the top of the image)."""
    from ..reference.textures import value_noise
    c = (np.arange(n) + 0.5) / n
    s, t = np.meshgrid(c, c[::-1])
    v = value_noise(s.ravel() * scale, t.ravel() * scale, seed).reshape(n, n)
    g = np.round((grey[1] + v * (grey[0] - grey[1])) * 255).astype(np.uint8)
    return np.repeat(g[..., None], 3, axis=2)


def segments_knob(values, obj_index=0, theory=-2.0) -> Knob:
    return Knob("segments", [(f"segments={n}", float(n), _chain(_set(f"objects.{obj_index}.segments", n),
                                                             _set(f"objects.{obj_index}.rings", max(n // 2, 2))))
                             for n in values], theory=theory)


def build_suite(quick: bool, max_samples: int) -> list[ReportScene]:
    seg = [8, 16, 32, 64] if quick else [8, 16, 32, 64, 128, 256, 512, 1024]
    samples = [s for s in (1, 2, 4, 8) if s <= max_samples]
    if quick:
        samples = samples[:3]
    shiny = {"color": [0.8, 0.3, 0.25], "specular": 0.6, "shininess": 40}
    fine = {"segments": 256, "rings": 128}
    lights = {
        "directional": {"type": "directional", "direction": [1, -1, -1]},
        "point": {"type": "point", "position": [1.5, 2, 2.5], "attenuation": [0.5, 0.1, 0.05], "intensity": 1.5},
        "spot": {"type": "spot", "position": [1, 3, 3], "direction": [-1, -3, -3], "cutoff": 25, "exponent": 6,
                 "penumbra": 0.4},
    }
    out = []
    for kind, light in lights.items():
        base = {"objects": [{"shape": "sphere", "material": shiny}], "lights": [light]}
        knobs = [segments_knob(seg)]
        if kind == "directional":
            knobs.append(Knob("shading", [(f"shading={m}", None, _chain(_set("shading", m), _set("objects.0.segments", 32),
                                                                     _set("objects.0.rings", 16)))
                                          for m in ("flat", "gouraud", "phong")]))
            knobs.append(Knob("samples", [(f"samples={n}", float(n), _chain(_set("output.samples", n),
                                                                         _set("objects.0.segments", 256),
                                                                         _set("objects.0.rings", 128)))
                                          for n in samples], region="all", supersample=4))
        out.append(ReportScene(f"sphere_{kind}", base, knobs))
    import trimesh
    ico = trimesh.creation.icosphere(subdivisions=1)
    mesh = {"shape": "mesh", "vertices": ico.vertices.tolist(), "faces": ico.faces.tolist(), "material": shiny}
    out.append(ReportScene("mesh_low_poly", {"objects": [mesh], "lights": [lights["point"]]},
                           [Knob("shading", [(f"shading={m}", None, _set("shading", m))
                                             for m in ("flat", "gouraud", "phong")], reference="each")]))
    shadow_base = {"camera": {"position": [0, 4, 5]},
                   "lights": [{"type": "spot", "position": [2, 5, 2], "direction": [-2, -5, -2], "cutoff": 40,
                               "cast_shadows": True}],
                   "objects": [{"shape": "plane", "size": [6, 6]},
                               {"shape": "sphere", **fine, "transform": {"translate": [0, 1, 0]}, "radius": 0.7,
                                "material": shiny, "receive_shadows": False}]}
    # The sphere does not receive: its own terminator, where a shadow buffer meets a tessellated
    # surface edge-on, errs with the tessellation (1/segments), not with the buffer's texels.
    sizes = [256, 1024] if quick else [256, 512, 1024, 2048, 4096, 8192]
    shadow_knobs = []
    for filt in ("hard", "pcf"):
        shadow_knobs.append(Knob(f"map_size ({filt})", [
            (f"map_size={n} {filt}", float(n), _chain(_set("shadows.map_size", n), _set("shadows.filter", filt)))
            for n in sizes] + [
            # Absent: the automatic size (2× the output's side, 4× with PCF), beside the fixed ones.
            (f"map_size=auto {filt}", None, _chain(_set("shadows.map_size", None), _set("shadows.filter", filt)))],
            region="all", metric="shadow_state", theory=-1.0))
    shadow_knobs.append(Knob("technique", [("technique=planar", None, _set("shadows.technique", "planar"))],
                             reference="each", region="all", metric="shadow_state"))
    out.append(ReportScene("shadows_on_plane", shadow_base, shadow_knobs, needs=("shadows",)))
    res = [16, 64] if quick else [16, 32, 64, 128, 256, 512, 1024]
    bump_res = [16, 32] if quick else [8, 16, 32, 64, 128, 256, 512, 1024]
    tex_base = {"camera": {"position": [0, 2.5, 3]},
                "objects": [{"shape": "plane", "size": [3, 3],
                             "texture": {"procedural": {"kind": "checker", "scale": 8,
                                                        "colors": [[1, 1, 1], [0.1, 0.1, 0.1]]}}}]}
    out.append(ReportScene("textured_plane", tex_base, [Knob("texture resolution", [
        (f"{n}x{n} image", float(n), _set("objects.0.texture", {"image": _png(checker_image(n)), "filter": "linear"}))
        for n in res], region="covered", theory=-0.5)], needs=("texture",)))
    bump_base = {"lights": [lights["point"]],
                 "objects": [{"shape": "sphere", **fine, "material": shiny,
                              "bump": {"height": {"procedural": {"kind": "noise", "scale": 6, "seed": 3}},
                                       "strength": 0.2}}]}
    out.append(ReportScene("bump_mapped_sphere", bump_base, [Knob("bump resolution", [
        (f"{n}x{n} image", float(n), _set("objects.0.bump.height", {"image": _png(noise_image(n, 6, 3)),
                                                                    "filter": "linear"}))
        for n in bump_res], fits=((16, 32, -2.0), (256, 1024, 1.0)))], needs=("texture", "bump")))
    return out


# Small scenes that tell whether the GPU path renders a feature yet: it does where it
# agrees with the reference (see study.probe).
PROBES = {
    "texture": {"width": 32, "height": 32, "camera": {"projection": "orthographic", "height": 2},
                "objects": [{"shape": "plane", "size": [2, 2], "transform": {"rotate": [90, 0, 0]},
                             "texture": {"procedural": {"kind": "checker", "scale": 4,
                                                        "colors": [[1, 0, 0], [0, 0, 1]]}, "mode": "replace"}}]},
    "bump": {"width": 32, "height": 32, "output": {"layer": "normal"},
             "camera": {"projection": "orthographic", "height": 2},
             "objects": [{"shape": "plane", "size": [2, 2], "transform": {"rotate": [90, 0, 0]},
                          "bump": {"height": {"procedural": {"kind": "fake_sphere"}}, "strength": 0.2}}]},
    "shadows": {"width": 32, "height": 32, "camera": {"position": [0, 5, 0.01]},
                "lights": [{"type": "directional", "direction": [1, -1, 0], "cast_shadows": True}],
                "output": {"layer": "shadow"},
                "objects": [{"shape": "plane", "size": [4, 4]},
                            {"shape": "sphere", "radius": 0.6, "transform": {"translate": [0, 1, 0]}}]},
}
