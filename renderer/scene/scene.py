"""The top-level scene: what a client POSTs to /render."""
from __future__ import annotations

from typing import Any, Iterator, Literal

from pydantic import Field, ModelWrapValidatorHandler, PrivateAttr, ValidationInfo, field_validator, model_validator
from pydantic_core import PydanticCustomError

from ..limits import get_limits
from . import budget
from .base import StrictModel, errors_of, field_error
from .camera_fit import fit_camera
from .camera import Camera
from .lights import Light, default_lights
from .objects import SceneObject
from .output import Output
from .shadows import Shadows, auto_map_size, ground_plane
from .types import Color

# The validation context's key for the admission check (renderer.admission.price): the scene's price
# depends on the renderer's frame plan, which imports this model.
ADMIT = "admit"


class Scene(StrictModel):
    """A complete scene. Every field has a default: `{"objects": [{"shape": "sphere"}]}` renders."""

    width: int = Field(512, strict=True, ge=1, description="Output width in pixels.")
    height: int = Field(512, strict=True, ge=1, description="Output height in pixels.")
    background: Color = Field((0.0, 0.0, 0.0), description="Colour of pixels no object covers.")
    camera: Camera = Field(default_factory=Camera)
    ambient: Color = Field((0.2, 0.2, 0.2), description="Global ambient intensity I_a.")
    lighting: Literal["phong", "blinn_phong"] = Field(
        "phong", description="Specular model: phong (R·V) or blinn_phong (N·H).")
    shading: Literal["flat", "gouraud", "phong"] = Field(
        "phong", description="Default shading mode of objects.")
    lights: list[Light] = Field(
        default_factory=default_lights,
        description="At most 16 lights. Absent: one white directional light travelling along [1, -1, -1]; "
                    "[] means no lights.")
    objects: list[SceneObject] = Field(default_factory=list, description="At most 256 objects.")
    shadows: Shadows = Field(default_factory=Shadows)
    output: Output = Field(default_factory=Output)

    @field_validator("width", "height")
    @classmethod
    def _side_limit(cls, v: int, info: ValidationInfo) -> int:
        # A field validator, so that the 422's `loc` names the side that is too large.
        lim = get_limits()
        limit = lim.max_width if info.field_name == "width" else lim.max_height
        if v > limit:
            raise ValueError(f"{info.field_name} {v} is over the limit of {limit}")
        return v

    @field_validator("lights", "objects", mode="before")
    @classmethod
    def _count_limit(cls, v: Any, info: ValidationInfo) -> Any:
        # Before the items validate: 400,000 items over a limit of 256 cost one error, not 400,000.
        lim = get_limits()
        limit = lim.max_lights if info.field_name == "lights" else lim.max_objects
        if isinstance(v, (list, tuple)) and len(v) > limit:
            raise PydanticCustomError("too_long", f"{len(v)} {info.field_name} is over the limit of {limit}",
                                      {"max_length": limit, "actual_length": len(v)})
        if info.field_name == "objects" and isinstance(v, (list, tuple)):
            budget.check_mesh_files(v)
        return v

    _drawables: list = PrivateAttr(default_factory=list)
    _sources: list = PrivateAttr(default_factory=list)

    @model_validator(mode="after")
    def _expand(self) -> "Scene":
        # Before the limits and the price, which count what is drawn: a model file's parts (Mesh.drawn).
        drawn, sources = [], []
        for i, obj in enumerate(self.objects):
            parts = obj.drawn if obj.shape == "mesh" else [obj]
            drawn.extend(parts)
            sources.extend([i] * len(parts))
        limit = get_limits().max_objects
        if len(drawn) > limit:
            raise ValueError(f"the scene's objects and the parts of their model files are {len(drawn)} objects "
                             f"to draw, over the limit of {limit}")
        self._drawables, self._sources = drawn, sources
        return self

    @model_validator(mode="after")
    def _ground(self) -> "Scene":
        # `planar` without a plane: the receiver is the ground the scene has (shadows.ground_plane).
        sh = self.shadows
        if sh.technique == "planar" and "plane" not in sh.model_fields_set:
            ground = ground_plane(self._drawables)
            if ground is not None:
                self.shadows = sh.model_copy(update={"plane": ground})
        return self

    @model_validator(mode="after")
    def _fit(self) -> "Scene":
        cam = self.camera
        if not cam.fit:
            return self
        named = None if cam.fit is True else cam.fit
        if named is not None:
            bad = [i for i in named if not 0 <= i < len(self.objects)]
            if bad:
                raise field_error("camera", cam.fit, f"camera.fit names object {bad[0]}, but the scene has "
                                                     f"{len(self.objects)} objects")
        objs = [o for o, i in zip(self._drawables, self._sources) if named is None or i in named]
        with errors_of("camera", cam.fit):
            fields = fit_camera(cam if cam.margin is not None else cam.model_copy(update={"margin": 0.1}),
                                objs, self.width, self.height, cam.model_fields_set)
        self.camera = cam.model_copy(update=fields)
        return self

    @property
    def drawables(self) -> list:
        """What is drawn, in order: each object, or the parts of its model file in the file's order."""
        return self._drawables

    def source_of(self, index: int) -> int:
        """The index in `objects` of drawable `index`: what the client's paths and messages count."""
        return self._sources[index]

    def source_of_first(self, source: int) -> int:
        """The index among `drawables` of the first that object `source` draws."""
        return self._sources.index(source)

    @model_validator(mode="after")
    def _limits(self, info: ValidationInfo) -> "Scene":
        lim = get_limits()
        if self.width * self.height > lim.max_pixels:
            raise ValueError(f"width × height = {self.width * self.height} is over the limit of {lim.max_pixels} pixels")
        tris = sum(o.triangle_count() for o in self.objects)
        if tris > lim.max_triangles_per_scene:
            raise ValueError(f"the scene has {tris} triangles, over the limit of {lim.max_triangles_per_scene}")
        sh = self.shadows
        if sh.technique == "map" and any(o.cast_shadows for o in self.drawables) and sh.map_size is not None:
            texels = self._shadow_buffers() * sh.map_size ** 2
            if texels > lim.max_shadow_texels:
                raise ValueError(f"the shadow buffers of the casting lights need {texels} texels at map_size "
                                 f"{sh.map_size}, over the limit of {lim.max_shadow_texels}")
        # The price comes last, before any image is decoded (renderer/admission.py puts the check in).
        admit = (info.context or {}).get(ADMIT)
        if admit is not None:
            admit(self)
        return self

    @model_validator(mode="wrap")
    @classmethod
    def _decoded_resources(cls, data: Any, handler: ModelWrapValidatorHandler["Scene"]) -> "Scene":
        # Every field and the limits above validate first; the images decode last, within the budget.
        if isinstance(data, Scene):
            return handler(data)
        with budget.collecting():
            scene = handler(data)
        budget.decode_images(list(scene._texture_sources()))
        return scene

    def _texture_sources(self) -> Iterator[tuple[tuple, Any]]:
        """(loc of the `image` field, texture source) of every map of every object, in order."""
        for k, obj in enumerate(self.drawables):
            i = self._sources[k]
            for path, src in obj.texture_sources():
                if self.objects[i] is not obj:      # a model file's part: its images came in `data` or `files`
                    yield ("objects", i, obj.shape, "data"), src
                else:
                    yield ("objects", i, obj.shape, *path, "image"), src

    def _shadow_buffers(self) -> int:
        """Square shadow buffers the casting lights need (a point light: six faces)."""
        return sum(6 if l.type == "point" else 1 for l in self.lights if l.cast_shadows)

    def shadow_map_size(self) -> int:
        """`shadows.map_size` when given, else the automatic size (`shadows.auto_map_size`)."""
        if self.shadows.map_size is not None:
            return self.shadows.map_size
        return auto_map_size(self.width, self.height, self._shadow_buffers(), get_limits().max_shadow_texels,
                             pcf=self.shadows.filter == "pcf")

    def shading_of(self, obj) -> str:
        return obj.shading or self.shading
