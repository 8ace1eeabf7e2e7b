"""What a model file holds, read into plain arrays and Hill's terms, before it becomes scene objects.

Every reader (`obj_file`, `gltf_file`, `mesh_files` for PLY and STL) returns
one `ModelFile`: its drawable `FilePart`s, each a triangle mesh in its own
space with the matrix that places it in the file's root space and the
`FileMaterial` it is drawn with; and the file's own lights and cameras where
the format has them. Texture coordinates are already in shaded's convention
(t counts from the bottom row of the image, as the scene specification has
it) with any per-texture transform of the file baked in, so a part's
texture needs neither `repeat` nor `offset`.

Companion files (an OBJ's `.mtl` and images, a glTF's `.bin` and images)
come from a `Companions`: the request's `files` or the entries of an
archive, never the file system; a name the file uses but the request lacks
is a ValueError that names it.
"""
from __future__ import annotations

import dataclasses
import posixpath
from typing import Callable, Optional

import numpy as np


@dataclasses.dataclass(frozen=True)
class FileImage:
    """An image the file names: its encoded bytes (PNG, JPEG or WebP) and how the file names it."""
    raw: bytes
    name: str


@dataclasses.dataclass(frozen=True)
class FileTexture:
    """A texture of a material: its image and how it is sampled.

    wrap: "repeat" | "clamp" | "mirror"; filter: "nearest" | "linear" | "mipmap".
    """
    image: FileImage
    wrap: str = "repeat"
    filter: str = "mipmap"


@dataclasses.dataclass(frozen=True)
class FileMaterial:
    """A file's material in the terms of the lighting equation (renderer/scene/material.py).

    ambient, diffuse, specular, emission: (3,) triples used as given (the scene's Material with
    `color` white); shininess: the Phong exponent; texture: the colour map, applied as `modulate`;
    bump: (height map, strength) for Blinn's perturbation; normal_map: (tangent-space normal map,
    scale), drawn in the bump's place (a material has one perturbation); emission_map: the map that
    scales the emission (glTF's emissiveTexture, MTL's map_Ke); alpha_mode: "OPAQUE" | "MASK" | "BLEND";
    alpha_cutoff: MASK's threshold, against opacity × the texture's alpha; double_sided: whether back faces are lit as front faces.
    """
    name: str
    ambient: tuple[float, float, float] = (0.2, 0.2, 0.2)
    diffuse: tuple[float, float, float] = (0.8, 0.8, 0.8)
    specular: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shininess: float = 32.0
    emission: tuple[float, float, float] = (0.0, 0.0, 0.0)
    texture: Optional[FileTexture] = None
    bump: Optional[tuple[FileTexture, float]] = None
    normal_map: Optional[tuple[FileTexture, float]] = None
    emission_map: Optional[FileTexture] = None
    alpha_mode: str = "OPAQUE"
    alpha_cutoff: float = 0.5
    opacity: float = 1.0          # the base colour's alpha factor (glTF baseColorFactor[3], MTL d)
    texture_alpha: bool = True    # BLEND's α is also the texture's alpha (glTF: yes; MTL's d: no)
    double_sided: bool = False
    # What the file asked for that this material does not draw (a normal map, an emissive texture,
    # map_Ks), named for the import's notes.
    left_out: tuple[str, ...] = ()


@dataclasses.dataclass
class FilePart:
    """One drawable piece: a triangle mesh in its own space, placed in the file's root space by `matrix`.

    vertices (n, 3) float64; faces (m, 3) int64 indices, counter-clockwise seen from outside;
    normals (n, 3) float64 or None (the file gave none); uvs (n, 2) float64 or None; colors (n, 3)
    float64 in [0, 1] (linear) or None; matrix (4, 4) float64, acting on column vectors; mesh: a
    key shared by parts that are the same geometry placed by several nodes (drawn instanced);
    faceted: the format stores face normals (STL), so absent normals mean flat, not creased.
    """
    vertices: np.ndarray
    faces: np.ndarray
    normals: Optional[np.ndarray] = None
    uvs: Optional[np.ndarray] = None
    colors: Optional[np.ndarray] = None
    matrix: np.ndarray = dataclasses.field(default_factory=lambda: np.eye(4))
    material: Optional[FileMaterial] = None
    name: str = ""
    mesh: Optional[str] = None
    faceted: bool = False


@dataclasses.dataclass(frozen=True)
class FileLight:
    """A light the file defines (glTF KHR_lights_punctual), in the file's root space.

    type: "directional" | "point" | "spot"; color (3,) linear; intensity: the file's own units
    (candela for point and spot, lux for directional); position (3,); direction (3,), unit, the
    way the light travels; range: None for unbounded; inner, outer: a spot's cone half-angles
    in degrees.
    """
    type: str
    name: str
    color: tuple[float, float, float]
    intensity: float
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    direction: tuple[float, float, float] = (0.0, 0.0, -1.0)
    range: Optional[float] = None
    inner: float = 0.0
    outer: float = 45.0


@dataclasses.dataclass(frozen=True)
class FileCamera:
    """A camera the file defines, in the file's root space.

    projection: "perspective" | "orthographic"; fov_y: vertical field of view in degrees
    (perspective); height: the view's height (orthographic, world units); position, target,
    up (3,): the view; near, far: clip distances (far None: unbounded).
    """
    name: str
    projection: str
    position: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float]
    fov_y: float = 45.0
    height: float = 2.0
    near: float = 0.01
    far: Optional[float] = None


@dataclasses.dataclass
class ModelFile:
    """What one model file holds: format "obj" | "ply" | "stl" | "glb" | "gltf"; notes: what it holds that
    is not drawn beyond its materials' `left_out` (one phrase each)."""
    format: str
    parts: list[FilePart]
    lights: list[FileLight] = dataclasses.field(default_factory=list)
    cameras: list[FileCamera] = dataclasses.field(default_factory=list)
    notes: list[str] = dataclasses.field(default_factory=list)


class Companions:
    """The files a model file may name, by the names it writes them under; nothing else is ever read.

    files: name → a callable giving the bytes (decoded when first asked for, so that a companion
    the file never names is never decoded). Names are matched as the file writes them; a name
    relative to the main file's folder (`./textures/a.png`, `textures\\a.png`) is normalised first,
    and a name that would leave the request's set (`../a.png`, `/etc/x`) is never found.
    """

    def __init__(self, files: dict[str, Callable[[], bytes]], base: str = ""):
        self._files = {_normal(k): v for k, v in files.items()}
        self._base = base
        self.used: set[str] = set()

    def names(self) -> list[str]:
        return sorted(self._files)

    def get(self, name: str, what: str) -> bytes:
        """The bytes of the companion the file names `name`; what: what names it ("the OBJ file's
        mtllib", "material 'Duck' (baseColorTexture)"), for the message when it is absent."""
        key = _normal(posixpath.join(self._base, name.replace("\\", "/")))
        if key not in self._files:
            have = ", ".join(repr(n) for n in self.names()[:8]) or "none"
            raise ValueError(f"{what} names the file {name!r}, which the mesh's `files` does not hold "
                             f"(it holds {have})")
        self.used.add(key)
        return self._files[key]()


def _normal(name: str) -> str:
    """A companion's name as a key: forward slashes, no `.` segments, `..` resolved within the set."""
    parts: list[str] = []
    for seg in name.replace("\\", "/").split("/"):
        if seg in ("", "."):
            continue
        if seg == "..":
            if parts:
                parts.pop()
            else:
                parts.append("\0outside")    # never a key of the set
            continue
        parts.append(seg)
    return "/".join(parts)
