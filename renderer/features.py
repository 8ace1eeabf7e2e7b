"""What a scene needs, as one frozen, hashable value per object.

`Features` is the single source of both the shader `#define`s and the
program-cache key: both are derived from its fields, so a feature cannot be
added to one and forgotten in the other.  Naming rule of the defines:

* ``bool`` field ``x`` → ``#define USE_X`` when true;
* ``int`` field ``num_x`` → ``#define NUM_X <value>``;
* ``str`` field ``x`` with value ``v`` → ``#define X_V`` (and, for an
  optional field, ``USE_X`` as well); ``None`` defines nothing.
"""
from __future__ import annotations

import dataclasses
from typing import Optional

from .scene import DirectionalLight, PointLight, Scene, SpotLight
from .scene.blending import blend_kind
from .shadows.participants import buffered_objects, shadow_features, shadowed_lights

_LIT_LAYERS = ("combined", "ambient", "diffuse", "specular", "shadow")


@dataclasses.dataclass(frozen=True)
class Features:
    shading: str = "phong"                 # flat | gouraud | phong
    lighting: str = "phong"                # phong | blinn_phong
    projection: str = "perspective"        # perspective | orthographic
    num_dir_lights: int = 0
    num_point_lights: int = 0
    num_spot_lights: int = 0
    diffuse: bool = True                   # any light's direct term is computed
    specular: bool = False                 # k_s > 0 and the layer shows specular
    layer: str = "combined"
    encoding: str = "linear"               # linear | srgb
    texture: Optional[str] = None          # image | checker | stripes | fake_sphere | noise
    texture_mode: Optional[str] = None     # modulate | replace
    uv: bool = False                       # texture coordinates are read (texture, bump or uv layer)
    bump: Optional[str] = None             # normal (a normal map) or the height source: image | checker | …
    emission_map: Optional[str] = None     # image | checker | stripes | fake_sphere | noise
    alpha_cutoff: bool = False             # the texture's alpha cuts holes (every layer, every pass)
    blend: Optional[str] = None            # constant | texture: α of a blended object (scene/blending.py)
    vertex_color: bool = False             # a mesh's per-vertex colour C is read (lit layers it colours)
    # Shadows (see renderer.shadows.participants): shadowed lights per type that this object receives
    # (0 when it does not receive), the technique and the map filter.
    num_dir_light_shadows: int = 0
    num_point_light_shadows: int = 0
    num_spot_light_shadows: int = 0
    shadow_technique: Optional[str] = None  # map | planar
    shadow_filter: Optional[str] = None     # hard | pcf (map only)
    # How a map lookup leaves the surface: normal (the automatic offset, for an object some
    # buffer holds), explicit (shadows.bias) or not at all (an object no buffer holds).
    shadow_offset: Optional[str] = None
    # Per-instance transforms and materials are vertex attributes: one draw call draws many objects.
    instanced: bool = False

    def defines(self) -> dict[str, str]:
        """The `#define` lines (name → value, '' for a bare define) of this feature set."""
        out: dict[str, str] = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            name = f.name.upper()
            if v is None or v is False:
                continue
            if v is True:
                out[f"USE_{name}"] = ""
            elif isinstance(v, int):
                out[name] = str(v)
            else:
                if f.default is None:
                    out[f"USE_{name}"] = ""
                out[f"{name}_{v.upper()}"] = ""
        out["NUM_LIGHTS"] = str(self.num_dir_lights + self.num_point_lights + self.num_spot_lights)
        return out

    def key(self) -> tuple:
        """The program-cache key: the field values in declaration order.

        (Every field is a str, int, bool or None, so no copy is needed:
        `dataclasses.astuple` deep-copies each value, a tenth of a
        millisecond per frame.)
        """
        return tuple(getattr(self, f.name) for f in dataclasses.fields(self))

    def labels(self) -> list[str]:
        """Human-readable names of what is switched on (for X-Render-Features)."""
        return [k.lower() if not v else f"{k.lower()}={v}" for k, v in self.defines().items()
                if not (k.startswith("NUM_") and v == "0")]


def _light_counts(scene: Scene) -> tuple[int, int, int]:
    return (sum(isinstance(l, DirectionalLight) for l in scene.lights),
            sum(isinstance(l, PointLight) for l in scene.lights),
            sum(isinstance(l, SpotLight) for l in scene.lights))


def derive_features(scene: Scene, buffered: Optional[list] = None) -> list[Features]:
    """One `Features` per object of `scene`, in object order.

    buffered: `shadows.participants.buffered_objects(scene)`, when the caller has it already
    (the renderer computes it once per frame for this and the depth pass).
    """
    layer = scene.output.layer
    lit = layer in _LIT_LAYERS
    n_dir, n_point, n_spot = _light_counts(scene) if lit else (0, 0, 0)
    has_lights = n_dir + n_point + n_spot > 0
    out = []
    in_buffer = frozenset().union(*(buffered_objects(scene) if buffered is None else buffered))
    shadowed = shadowed_lights(scene)
    for index, obj in enumerate(scene.drawables):
        tex = obj.texture
        texture = None
        if tex is not None and layer in ("combined", "ambient", "diffuse"):
            texture = "image" if tex.image is not None else tex.procedural.kind
        # A replaced (glowing) object shows no lighting at all, in every layer: T is its
        # ambient layer, its diffuse and specular layers are black.
        replace = tex is not None and tex.mode == "replace"
        if replace and layer == "diffuse":
            texture = None
        direct = has_lights and not replace and layer in ("combined", "diffuse", "specular")
        diffuse = direct and layer in ("combined", "diffuse")
        specular = direct and layer in ("combined", "specular") and obj.material.has_specular()
        bump = None
        if obj.bump is not None and (diffuse or specular or layer == "normal"):
            src = obj.bump.source
            bump = "normal" if obj.bump.normal is not None else "image" if src.image is not None \
                else src.procedural.kind
        # The emission map shows where the emission does: the ambient term, of an object that is lit (a replaced
        # one shows T alone) and that emits at all.
        cutout = tex is not None and tex.cuts
        blend = blend_kind(obj)
        emission_map = None
        src = obj.emission_map
        if src is not None and layer in ("combined", "ambient") and not replace and max(obj.material.emission) > 0:
            emission_map = "image" if src.image is not None else src.procedural.kind
        out.append(Features(
            shading=scene.shading_of(obj),
            lighting=scene.lighting,
            projection=scene.camera.projection,
            num_dir_lights=n_dir if direct else 0,
            num_point_lights=n_point if direct else 0,
            num_spot_lights=n_spot if direct else 0,
            diffuse=diffuse,
            specular=specular,
            layer=layer,
            encoding=scene.output.encoding,
            texture=texture,
            texture_mode=tex.mode if texture is not None else None,
            uv=texture is not None or bump is not None or emission_map is not None or cutout or blend == "texture"
            or layer == "uv",
            emission_map=emission_map,
            alpha_cutoff=cutout,
            blend=blend,
            bump=bump,
            vertex_color=(obj.shape == "mesh" and obj.arrays[4] is not None and not replace
                          and layer in ("combined", "ambient", "diffuse")),
            **shadow_features(scene, obj, direct or layer == "shadow", index in in_buffer, shadowed),
        ))
    return out
