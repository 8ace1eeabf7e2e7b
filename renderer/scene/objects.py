"""Scene objects: analytic primitives and triangle meshes."""
from __future__ import annotations

import itertools
from typing import Annotated, Any, Callable, Literal, Optional, Union, get_args

import numpy as np
from pydantic import BeforeValidator, Field, PlainSerializer, PlainValidator, PrivateAttr, WithJsonSchema, model_validator

from ..limits import Limits, get_limits
from .alternatives import Alternative, OneOfSchema
from . import budget
from .base import StrictModel, errors_of, known_tag
from .blending import Blend
from .material import Material
from .mesh_arrays import checked_arrays, digest_of, with_normals
from .texture import Bump, Texture, TextureSource
from .transform import Transform
from .types import MAX_MAGNITUDE, Positive, check_finite_rows

Shading = Literal["flat", "gouraud", "phong"]


def _segments(minimum: int, default: int, what: str):
    return Field(default, strict=True, ge=minimum, description=f"{what} (at least {minimum}).")


class ObjectBase(StrictModel):
    transform: Transform = Field(default_factory=Transform, description="Model transform M = T·R·S.")
    material: Material = Field(default_factory=Material, description="Reflection coefficients.")
    shading: Optional[Shading] = Field(None, description="Shading mode; the scene's `shading` when absent.")
    texture: Optional[Texture] = Field(None, description="A bitmap or procedural texture.")
    bump: Optional[Bump] = Field(None, description="Bump mapping: Blinn's normal perturbation or a normal map.")
    emission_map: Optional[TextureSource] = Field(
        None, description="A map of the emission: the emission term is emission ⊙ E(s, t), E an image's colour "
                          "(decoded as a colour texture is) or a procedural's.")
    blend: Optional[Blend] = Field(
        None, description="Translucency: composited over what is behind it, blended objects farthest first.")
    cast_shadows: bool = Field(True, strict=True, description="Whether this object occludes shadow-casting lights.")
    receive_shadows: bool = Field(True, strict=True, description="Whether shadows darken this object.")

    def texture_sources(self) -> list[tuple[tuple, TextureSource]]:
        """(the path of its source within the object, texture source) of each map it reads, in a fixed order:
        the colour texture, the bump's height or normal map, the emission map."""
        out: list[tuple[tuple, TextureSource]] = []
        if self.texture is not None:
            out.append((("texture",), self.texture))
        if self.bump is not None:
            out.append((("bump", self.bump.field), self.bump.source))
        if self.emission_map is not None:
            out.append((("emission_map",), self.emission_map))
        return out

    @model_validator(mode="after")
    def _segment_limit(self):
        limit = get_limits().max_segments
        for name in ("segments", "rings"):
            v = getattr(self, name, None)
            if v is not None and v > limit:
                raise ValueError(f"{name} {v} is over the limit of {limit}")
        return self


class Sphere(ObjectBase):
    shape: Literal["sphere"] = Field(description="A sphere centred on the origin.")
    radius: Positive = Field(1.0, description="Radius.")
    segments: int = _segments(3, 64, "Divisions around the y axis")
    rings: int = _segments(2, 32, "Divisions from pole to pole")

    def triangle_count(self) -> int:
        return 2 * self.segments * self.rings


class Box(ObjectBase):
    shape: Literal["box"] = Field(description="A box centred on the origin.")
    size: tuple[Positive, Positive, Positive] = Field((1.0, 1.0, 1.0), description="Edge lengths along x, y, z.")

    def triangle_count(self) -> int:
        return 12


class Plane(ObjectBase):
    shape: Literal["plane"] = Field(description="A rectangle in the xz plane, normal +y.")
    size: tuple[Positive, Positive] = Field(
        (10.0, 10.0), description="Extent along x and z: a rectangle in the xz plane through the origin, normal +y.")
    subdivisions: int = Field(
        1, strict=True, ge=1, le=1024, description="Grid cells per side (extension): finer grids help gouraud under point lights.")

    def triangle_count(self) -> int:
        return 2 * self.subdivisions ** 2


class Cylinder(ObjectBase):
    shape: Literal["cylinder"] = Field(description="A capped cylinder along y, centred on the origin.")
    radius: Positive = Field(1.0, description="Radius.")
    height: Positive = Field(2.0, description="Height along y.")
    segments: int = _segments(3, 64, "Divisions around the y axis")

    def triangle_count(self) -> int:
        return 4 * self.segments


class Cone(ObjectBase):
    shape: Literal["cone"] = Field(description="A cone along y with its apex at +height/2 and a base cap.")
    radius: Positive = Field(1.0, description="Radius of the base.")
    height: Positive = Field(2.0, description="Height along y.")
    segments: int = _segments(3, 64, "Divisions around the y axis")

    def triangle_count(self) -> int:
        return 2 * self.segments


class Torus(ObjectBase):
    shape: Literal["torus"] = Field(description="A torus in the xz plane, centred on the origin.")
    radius: Positive = Field(1.0, description="Distance from the centre to the tube's centre.")
    tube: Positive = Field(0.25, description="Radius of the tube.")
    segments: int = _segments(3, 64, "Divisions around the y axis")
    rings: int = _segments(3, 32, "Divisions around the tube")

    def triangle_count(self) -> int:
        return 2 * self.segments * self.rings


def _first(rows: Any, bad: Callable[[Any], bool]) -> int:
    """The index of the first row for which `bad` holds (an error path: it loops in Python)."""
    return next(i for i, row in enumerate(rows) if bad(row))


def _array_validator(columns: int, dtype, what: str, max_rows: Callable[[Limits], int], unit: str = "rows"):
    integer = dtype is int
    kinds, allowed = ("iu", {int}) if integer else ("iuf", {int, float})
    noun = "integers" if integer else "numbers"

    def parse(v: Any) -> np.ndarray:
        if not isinstance(v, (list, tuple, np.ndarray)):
            raise ValueError(f"{what} must be a list of {columns}-element lists")
        limit = max_rows(get_limits())
        if len(v) > limit:  # before a row is read: a body cannot buy a conversion past the limit
            raise ValueError(f"{what} has {len(v)} {unit}, over the limit of {limit}")
        if isinstance(v, np.ndarray):
            if v.dtype.kind not in kinds:
                raise ValueError(f"{what} must hold {noun}, not {v.dtype} values")
            arr = v
        else:
            # Type checks of the parsed values in C loops (map, set), not one Python step a number:
            # np.array would take booleans as 1 and 0 and numeric strings as numbers.
            if not set(map(type, v)) <= {list, tuple}:
                raise ValueError(f"{what} must be a list of {columns}-element lists")
            if v and set(map(len, v)) != {columns}:
                i = _first(v, lambda row: len(row) != columns)
                raise ValueError(f"{what}[{i}] must hold {columns} numbers, not {len(v[i])}")
            if not set(map(type, itertools.chain.from_iterable(v))) <= allowed:
                i = _first(v, lambda row: not set(map(type, row)) <= allowed)
                kind = next(type(x).__name__ for x in v[i] if type(x) not in allowed)
                raise ValueError(f"{what}[{i}] must hold {noun}, not a {_JSON_NAMES.get(kind, kind)}")
            try:
                arr = np.array(v, dtype=np.int64 if integer else np.float64)
            except OverflowError:  # an integer past int64 (an index) or past float64 (a coordinate)
                i = _first(v, lambda row: any(abs(x) >= 2**63 if integer else abs(x) > MAX_MAGNITUDE for x in row))
                raise ValueError(f"{what}[{i}] holds an index out of range" if integer else
                                 f"{what}[{i}] must hold finite numbers of magnitude ≤ {MAX_MAGNITUDE:g}") from None
        if arr.ndim != 2 or arr.shape[1] != columns:
            if arr.size == 0:
                return np.zeros((0, columns), dtype=np.int64 if integer else np.float64)
            raise ValueError(f"{what} must be a list of {columns}-element lists, got shape {arr.shape}")
        if integer:
            return np.ascontiguousarray(arr, dtype=np.int64)
        arr = np.ascontiguousarray(arr, dtype=np.float64)
        check_finite_rows(arr, what)
        return arr

    schema = {"type": "array", "items": {"type": "array", "minItems": columns, "maxItems": columns,
                                         "items": {"type": "integer" if dtype is int else "number"}}}
    return Annotated[Any, PlainValidator(parse), WithJsonSchema(schema),
                     PlainSerializer(lambda a: a.tolist(), return_type=list)]


# JSON's names for the Python types a parsed body holds.
_JSON_NAMES = {"bool": "boolean", "str": "string", "NoneType": "null", "dict": "object", "list": "list"}


def _vertex_rows(lim: Limits) -> int:
    return lim.max_vertices_per_mesh


Vertices = _array_validator(3, float, "vertices", _vertex_rows)
Faces = _array_validator(3, int, "faces", lambda lim: lim.max_triangles_per_mesh, "triangles")
Normals = _array_validator(3, float, "normals", _vertex_rows)
UVs = _array_validator(2, float, "uvs", _vertex_rows)


Colors = _array_validator(3, float, "colors", _vertex_rows)
CreaseAngle = Union[Literal["flat", "smooth"], Annotated[float, Field(strict=True, ge=0, le=180)]]


class Mesh(OneOfSchema, ObjectBase):
    """A triangle mesh: a model file (`data`, with its `files`) or inline arrays (`vertices`, `faces`)."""

    # The schema is the oneOf of the two (renderer/scene/alternatives.py says why); validation is below.
    schema_alternatives = (
        Alternative("MeshFile", "A model read from an OBJ (with its MTL), glTF, GLB, PLY or STL file, "
                                "or a zip archive holding one with its companions.",
                    required=("data",), leaves_out=("vertices", "faces", "normals", "uvs", "colors")),
        Alternative("MeshArrays", "A triangle mesh given as inline arrays.",
                    required=("vertices", "faces"), leaves_out=("data", "format", "files", "entry")),
    )
    shape: Literal["mesh"] = Field(description="A triangle mesh: inline arrays or a model file.")
    data: Optional[str] = Field(
        None, description="An OBJ, glTF, GLB, PLY or STL file, or a zip archive of one with its companions, "
                          "as a data URI or base64.")
    format: Optional[Literal["obj", "ply", "stl", "glb", "gltf", "zip"]] = Field(
        None, description="Format of `data`; from the data URI's type or the bytes when absent.")
    files: Optional[dict[str, str]] = Field(
        None, description="The files `data` names (an OBJ's .mtl and images, a glTF's .bin and images, a PLY's "
                          "texture), each a data URI or base64, under the name the file writes (extension).")
    entry: Optional[str] = Field(
        None, description="The main file inside a zip `data`; by default the one model file at the top level.")
    crease_angle: Optional[CreaseAngle] = Field(
        None, description="Normals where the file or arrays give none: split at this angle in degrees, \"flat\" "
                          "(each face its own) or \"smooth\" (averaged over every face at a vertex). Default: "
                          "smooth for arrays, 60 for OBJ and PLY files, flat for STL and glTF (extension). Given "
                          "with a file that has normals, it replaces them.")
    up_axis: Literal["y", "z"] = Field(
        "y", description="The model's up axis: z (most CAD and STL files) is turned to the scene's +y, before "
                         "`transform` (extension).")
    unit: Optional[Literal["m", "cm", "mm", "km", "in", "ft"]] = Field(
        None, description="The model's length unit, scaled to metres before `transform` (scene units are then "
                          "metres; glTF is metres already) (extension).")
    vertices: Optional[Vertices] = Field(None, description="n×3 vertex positions (instead of `data`).")
    faces: Optional[Faces] = Field(None, description="m×3 vertex indices, counter-clockwise seen from outside.")
    normals: Optional[Normals] = Field(
        None, description="n×3 vertex normals; area-weighted face-normal averages when absent.")
    uvs: Optional[UVs] = Field(None, description="n×2 texture coordinates.")
    colors: Optional[Colors] = Field(
        None, description="n×3 vertex colours in [0, 1]: the surface colour C per vertex (extension).")

    _arrays: Optional[tuple] = PrivateAttr(None)
    _digest: Optional[str] = PrivateAttr(None)
    _parts: Optional[list] = PrivateAttr(None)
    _file: Any = PrivateAttr(None)
    _drawn: Optional[list] = PrivateAttr(None)

    @model_validator(mode="after")
    def _build(self):
        # pydantic runs a model's after-validators on an instance passed for a field too (an animation's
        # frames reuse the body's objects): one built already keeps its arrays, not parsed again.
        if self._digest is not None:
            return self
        if self.data is not None:
            if self.vertices is not None or self.faces is not None or self.normals is not None or self.uvs is not None \
                    or self.colors is not None:
                raise ValueError("give either `data` or `vertices`/`faces`, not both")
            with errors_of("data", self.data):
                self._file = _mesh_file(self.data, self.format, self.files, self.entry, self.crease_angle)
            self._parts = self._file.parts
            self._digest = digest_of([p.digest for p in self._parts])
            with errors_of("data", self.data):
                self._drawn = file_objects(self)
            return self
        if self.vertices is None or self.faces is None:
            raise ValueError("a mesh needs `data`, or `vertices` and `faces`")
        for name in ("format", "files", "entry"):
            if getattr(self, name) is not None:
                raise ValueError(f"`{name}` applies to `data` only")
        normals, angle = self.normals, self.crease_angle
        if normals is not None and angle is not None:
            raise ValueError("give `normals` or `crease_angle`, not both")
        self._arrays, self._digest = checked_arrays(*with_normals(
            self.vertices, self.faces, normals, self.uvs, self.colors, angle or "smooth"))
        if self.texture_sources() and self._arrays[3] is None:
            raise ValueError("this mesh has no texture coordinates (uvs), so it cannot take a texture, bump map or "
                             "emission map")
        if self.up_axis != "y" or self.unit is not None:
            self._drawn = file_objects(self)
        return self

    @property
    def arrays(self) -> tuple:
        """(vertices (n,3) f64, faces (m,3) i64, normals (n,3) f64 or None, uvs (n,2) f64 or None,
        colors (n,3) f64 or None). A file's parts are joined in its root space (the parts are what is drawn)."""
        if self._arrays is None:
            self._arrays = _joined(self._parts)
        return self._arrays

    @property
    def digest(self) -> str:
        return self._digest

    @property
    def drawn(self) -> list["Mesh"]:
        """What the scene draws for this object: itself, or one mesh object per part of its file."""
        return [self] if self._drawn is None else self._drawn

    @property
    def file_lights(self) -> list:
        """The lights its model file defines (model_file.FileLight), in the file's root space."""
        return [] if self._file is None else self._file.lights

    @property
    def file_cameras(self) -> list:
        """The cameras its model file defines (model_file.FileCamera)."""
        return [] if self._file is None else self._file.cameras

    @property
    def file_format(self) -> Optional[str]:
        return None if self._file is None else self._file.format

    @property
    def file_notes(self) -> list[str]:
        """What its file holds that is not drawn, one phrase each."""
        return [] if self._file is None else self._file.notes

    def triangle_count(self) -> int:
        if self._parts is not None:
            return sum(len(o.arrays[1]) for o in self.drawn)
        return len(self._arrays[1])


def _joined(parts: list) -> tuple:
    """A file's parts (`PartArrays`) joined into one mesh's arrays in the file's root space."""
    if len(parts) == 1 and np.array_equal(parts[0].matrix, np.eye(4)):
        return parts[0].arrays          # one part in place: its arrays, shared by every use of the file
    vs, fs, ns, uvs, cs, base = [], [], [], [], [], 0
    for p in parts:
        v, f, n, uv, c = p.arrays
        m = p.matrix
        vs.append(v @ m[:3, :3].T + m[:3, 3])
        fs.append(f + base)
        base += len(v)
        ns.append(None if n is None else n @ np.linalg.inv(m[:3, :3]))
        uvs.append(uv)
        cs.append(c)

    def join(rows, width):
        if all(r is None for r in rows):
            return None
        return np.vstack([np.zeros((len(v), width)) if r is None else r for r, v in zip(rows, vs)])
    return (np.vstack(vs), np.vstack(fs), join(ns, 3), join(uvs, 2), join(cs, 3))


def _mesh_file(data: str, fmt: Optional[str], files: Optional[dict], entry: Optional[str], angle):
    """A model file's `FileParts`; within a scene, read once per distinct file (or failure)."""
    from .file_objects import read_parts

    scene = budget.current()
    key = (data, fmt, None if files is None else tuple(sorted(files.items())), entry, angle)
    if scene is not None and key in scene.meshes:
        known = scene.meshes[key]
        if isinstance(known, ValueError):
            raise ValueError(str(known))
        return known
    try:
        result = read_parts(data, fmt, files, entry, angle)
    except ValueError as exc:
        if scene is not None:
            scene.meshes[key] = exc
        raise
    if scene is not None:
        scene.meshes[key] = result
    return result


def file_objects(mesh: "Mesh") -> list:
    from .file_objects import part_objects
    return part_objects(mesh)


_OBJECT_TYPES = (Sphere, Box, Plane, Cylinder, Cone, Torus, Mesh)
SHAPES = tuple(get_args(cls.model_fields["shape"].annotation)[0] for cls in _OBJECT_TYPES)


def _known_shape(v: Any) -> Any:
    known_tag(v, "shape", SHAPES, "shape")
    return v


SceneObject = Annotated[
    Union[_OBJECT_TYPES],
    Field(discriminator="shape"),
    BeforeValidator(_known_shape),
]
