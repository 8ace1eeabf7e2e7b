"""Scene objects: analytic primitives and triangle meshes."""
from __future__ import annotations

import hashlib
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np
from pydantic import Field, PlainSerializer, PlainValidator, PrivateAttr, WithJsonSchema, model_validator

from ..limits import get_limits
from .alternatives import Alternative, OneOfSchema
from .base import StrictModel
from .material import Material
from .texture import Bump, Texture
from .transform import Transform
from .types import MAX_MAGNITUDE, Positive, Vec2

Shading = Literal["flat", "gouraud", "phong"]


def _segments(minimum: int, default: int, what: str):
    return Field(default, strict=True, ge=minimum, description=f"{what} (at least {minimum}).")


class ObjectBase(StrictModel):
    transform: Transform = Field(default_factory=Transform, description="Model transform M = T·R·S.")
    material: Material = Field(default_factory=Material, description="Reflection coefficients.")
    shading: Optional[Shading] = Field(None, description="Shading mode; the scene's `shading` when absent.")
    texture: Optional[Texture] = Field(None, description="A bitmap or procedural texture.")
    bump: Optional[Bump] = Field(None, description="Bump mapping by Blinn's normal perturbation.")
    cast_shadows: bool = Field(True, strict=True, description="Whether this object occludes shadow-casting lights.")
    receive_shadows: bool = Field(True, strict=True, description="Whether shadows darken this object.")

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


def _array_validator(columns: int, dtype, what: str):
    def parse(v: Any) -> np.ndarray:
        if isinstance(v, np.ndarray):
            arr = v
        else:
            if not isinstance(v, (list, tuple)):
                raise ValueError(f"{what} must be a list of {columns}-element lists")
            try:
                arr = np.array(v, dtype=object if dtype is int else np.float64)
            except (ValueError, TypeError):
                raise ValueError(f"{what} must be a list of {columns}-element lists of numbers") from None
        if arr.ndim != 2 or arr.shape[1] != columns:
            if arr.size == 0:
                return np.zeros((0, columns), dtype=np.int64 if dtype is int else np.float64)
            raise ValueError(f"{what} must be a list of {columns}-element lists, got shape {arr.shape}")
        if dtype is int:
            flat = arr.ravel()
            bad = [i for i, x in enumerate(flat) if isinstance(x, bool) or not isinstance(x, (int, np.integer))]
            if bad:
                raise ValueError(f"{what}[{bad[0] // columns}] must hold integers")
            big = [i for i, x in enumerate(flat) if not -2**63 <= x < 2**63]
            if big:  # no mesh has that many vertices; int64 cannot even hold the index
                raise ValueError(f"{what}[{big[0] // columns}] holds an index out of range")
            return arr.astype(np.int64)
        if arr.dtype == object:
            raise ValueError(f"{what} must hold numbers")
        bad = ~np.isfinite(arr).all(axis=1) | (np.abs(arr) > MAX_MAGNITUDE).any(axis=1)
        if bad.any():
            raise ValueError(f"{what}[{int(np.argmax(bad))}] must hold finite numbers of magnitude ≤ {MAX_MAGNITUDE:g}")
        return np.ascontiguousarray(arr)

    schema = {"type": "array", "items": {"type": "array", "minItems": columns, "maxItems": columns,
                                         "items": {"type": "integer" if dtype is int else "number"}}}
    return Annotated[Any, PlainValidator(parse), WithJsonSchema(schema),
                     PlainSerializer(lambda a: a.tolist(), return_type=list)]


Vertices = _array_validator(3, float, "vertices")
Faces = _array_validator(3, int, "faces")
Normals = _array_validator(3, float, "normals")
UVs = _array_validator(2, float, "uvs")


class Mesh(OneOfSchema, ObjectBase):
    """A triangle mesh: a mesh file (`data`) or inline arrays (`vertices`, `faces`)."""

    # The schema is the oneOf of the two (renderer/scene/alternatives.py says why); validation is below.
    schema_alternatives = (
        Alternative("MeshFile", "A triangle mesh read from an OBJ, PLY, STL or GLB file.",
                    required=("data",), leaves_out=("vertices", "faces", "normals", "uvs")),
        Alternative("MeshArrays", "A triangle mesh given as inline arrays.",
                    required=("vertices", "faces"), leaves_out=("data", "format")),
    )
    shape: Literal["mesh"] = Field(description="A triangle mesh: inline arrays or a mesh file.")
    data: Optional[str] = Field(None, description="An OBJ, PLY, STL or GLB file as a data URI or base64.")
    format: Optional[Literal["obj", "ply", "stl", "glb"]] = Field(
        None, description="Format of `data`; guessed from the data URI's type or the bytes when absent.")
    vertices: Optional[Vertices] = Field(None, description="n×3 vertex positions (instead of `data`).")
    faces: Optional[Faces] = Field(None, description="m×3 vertex indices, counter-clockwise seen from outside.")
    normals: Optional[Normals] = Field(
        None, description="n×3 vertex normals; area-weighted face-normal averages when absent.")
    uvs: Optional[UVs] = Field(None, description="n×2 texture coordinates.")

    _arrays: Optional[tuple] = PrivateAttr(None)
    _digest: Optional[str] = PrivateAttr(None)

    @model_validator(mode="after")
    def _build(self):
        from .mesh_files import load_mesh_file

        if self.data is not None:
            if self.vertices is not None or self.faces is not None or self.normals is not None or self.uvs is not None:
                raise ValueError("give either `data` or `vertices`/`faces`, not both")
            v, f, n, uv = load_mesh_file(self.data, self.format)
        else:
            if self.vertices is None or self.faces is None:
                raise ValueError("a mesh needs `data`, or `vertices` and `faces`")
            if self.format is not None:
                raise ValueError("`format` applies to `data` only")
            v, f, n, uv = self.vertices, self.faces, self.normals, self.uvs
        nv = len(v)
        if len(f) == 0:
            raise ValueError("a mesh needs at least one face")
        if f.min() < 0 or f.max() >= nv:
            bad = int(np.argmax((f < 0).any(axis=1) | (f >= nv).any(axis=1)))
            raise ValueError(f"faces[{bad}] indexes a vertex outside 0..{nv - 1}")
        if n is not None and len(n) != nv:
            raise ValueError(f"normals has {len(n)} rows but there are {nv} vertices")
        if uv is not None and len(uv) != nv:
            raise ValueError(f"uvs has {len(uv)} rows but there are {nv} vertices")
        limit = get_limits().max_triangles_per_mesh
        if len(f) > limit:
            raise ValueError(f"mesh has {len(f)} triangles, over the limit of {limit}")
        if (self.texture is not None or self.bump is not None) and uv is None:
            raise ValueError("this mesh has no texture coordinates (uvs), so it cannot take a texture or bump map")
        v = np.ascontiguousarray(v, dtype=np.float64)
        f = np.ascontiguousarray(f, dtype=np.int64)
        n = None if n is None else np.ascontiguousarray(n, dtype=np.float64)
        uv = None if uv is None else np.ascontiguousarray(uv, dtype=np.float64)
        self._arrays = (v, f, n, uv)
        h = hashlib.blake2b(digest_size=16)
        for a in (v, f, n, uv):
            h.update(b"-" if a is None else repr(a.shape).encode() + a.tobytes())
        self._digest = h.hexdigest()
        return self

    @property
    def arrays(self) -> tuple:
        """(vertices (n,3) f64, faces (m,3) i64, normals (n,3) f64 or None, uvs (n,2) f64 or None)."""
        return self._arrays

    @property
    def digest(self) -> str:
        return self._digest

    def triangle_count(self) -> int:
        return len(self._arrays[1])


SceneObject = Annotated[
    Union[Sphere, Box, Plane, Cylinder, Cone, Torus, Mesh],
    Field(discriminator="shape"),
]
