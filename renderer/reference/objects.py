"""Scene objects prepared for ray casting: shape, transforms, textures, shading mode."""
from __future__ import annotations

import dataclasses

import numpy as np

from ..scene.blending import blend_kind
from ..scene import Scene
from . import shapes
from .mesh import TriangleMesh
from .textures import TextureSampler


def make_shape(obj):
    """The exact intersector of a scene object, in its object space."""
    s = obj.shape
    if s == "sphere":
        return shapes.Sphere(obj.radius)
    if s == "box":
        return shapes.Box(obj.size)
    if s == "plane":
        return shapes.Plane(obj.size)
    if s == "cylinder":
        return shapes.Cylinder(obj.radius, obj.height)
    if s == "cone":
        return shapes.Cone(obj.radius, obj.height)
    if s == "torus":
        return shapes.Torus(obj.radius, obj.tube)
    if s == "mesh":
        return TriangleMesh(*obj.arrays)
    raise ValueError(f"unknown shape {s!r}")


def polygon_mesh(obj) -> TriangleMesh:
    """A primitive's polygon mesh: flat and Gouraud shading are defined on the polygons (Hill 8.3), so
    the reference shades the tessellation the object's `segments` and `rings` ask for, with the
    shape's exact normals at its vertices, as the lecture does. (Phong shading is checked against the
    exact surface: its error is the tessellation's.) The vertices are the scene specification's
    tessellation of the shape (renderer.geometry.build_surface), the mesh's input here as a mesh
    file's arrays are; the intersection and the shading are the reference's own."""
    from ..geometry import build_surface

    s = build_surface(obj)
    return TriangleMesh(s.positions, s.faces, s.normals, s.uvs)


@dataclasses.dataclass
class PreparedObject:
    """One object: M (4, 4) object → world, its inverse, the normal matrix (3, 3) = M⁻ᵀ."""
    index: int
    obj: object
    shape: object
    M: np.ndarray
    Minv: np.ndarray
    normal_matrix: np.ndarray
    mode: str                 # "exact" for analytic shapes under Phong shading; flat | gouraud | phong for meshes
    texture: TextureSampler | None
    bump: TextureSampler | None
    emission: TextureSampler | None = None     # the emission map
    blends: str | None = None                   # scene.blending.blend_kind: "constant" | "texture" | None

    @property
    def samplers(self) -> tuple:
        """(colour texture, bump source, emission map), each a TextureSampler or None."""
        return (self.texture, self.bump, self.emission)

    @property
    def is_mesh(self) -> bool:
        return isinstance(self.shape, TriangleMesh)

    def to_object(self, o: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        A = self.Minv[:3, :3]
        return o @ A.T + self.Minv[:3, 3], d @ A.T

    def intersect(self, o, d, t_min, t_max):
        """World rays → (t (n,), part (n,)); t is the world ray's parameter. Hits in a cut-out's holes
        are passed through: the ray goes on to the object's next surface (camera and shadow rays alike,
        as the GL path's passes all discard them)."""
        oo, dd = self.to_object(o, d)
        t, part = self.shape.intersect(oo, dd, t_min, t_max)
        if self.texture is None or self.texture.alpha is None:
            return t, part
        cutoff = self.obj.texture.alpha_cutoff
        todo = np.flatnonzero(np.isfinite(t))
        for _ in range(MAX_CUTOUT_LAYERS):
            if len(todo) == 0:
                return t, part
            uv = self.shape.surface(oo[todo] + t[todo, None] * dd[todo], part[todo]).uv
            todo = todo[self.texture.alpha_value(self.texture.lookup(uv)) < cutoff]
            if len(todo) == 0:
                return t, part
            t[todo], part[todo] = self.shape.intersect(oo[todo], dd[todo], np.nextafter(t[todo], np.inf), t_max[todo])
            todo = todo[np.isfinite(t[todo])]
        t[todo] = np.inf           # past as many layers as any model stacks: seen through
        return t, part

    def world_corners(self) -> np.ndarray:
        b = self.shape.bounds()
        idx = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
        c = np.stack([b[idx[:, 0], 0], b[idx[:, 1], 1], b[idx[:, 2], 2]], -1)
        return c @ self.M[:3, :3].T + self.M[:3, 3]

    def vectors_to_world(self, v: np.ndarray) -> np.ndarray:
        return v @ self.M[:3, :3].T

    def normals_to_world(self, n: np.ndarray) -> np.ndarray:
        return n @ self.normal_matrix.T


# Surfaces a ray passes through in one object's cut-out holes before it counts as seen through.
MAX_CUTOUT_LAYERS = 64

# The primitives whose polygons are not their exact surface (a box's and a plane's are).
CURVED = ("sphere", "cylinder", "cone", "torus")


def tessellation_matters(scene: Scene) -> bool:
    """Whether some primitive's polygons differ from its exact surface (a sphere, cylinder, cone or torus)."""
    return any(o.shape in CURVED for o in scene.drawables)


def prepare(scene: Scene, surface: str = "lecture") -> list[PreparedObject]:
    """The scene's objects, ready to trace. surface: "lecture" shades a flat or Gouraud primitive on
    its polygon mesh (`polygon_mesh`, as the lecture defines those modes) and a Phong one on its exact
    surface; "exact" every primitive on its exact surface, per pixel: the limit of infinite
    tessellation, against which the tessellation's error is measured; "polygons" every curved
    primitive on its polygons, in every mode: what the GPU rasterises, so that the difference is the
    rasterisation's alone."""
    srgb = scene.output.encoding == "srgb"
    out = []
    for i, obj in enumerate(scene.drawables):
        M = obj.transform.to_matrix()
        Minv = np.linalg.inv(M)
        mode = scene.shading_of(obj)
        polygons = obj.shape != "mesh" and (
            (surface == "lecture" and mode in ("flat", "gouraud")) or (surface == "polygons" and obj.shape in CURVED))
        shape = polygon_mesh(obj) if polygons else make_shape(obj)
        mode = mode if isinstance(shape, TriangleMesh) else "exact"
        blends = blend_kind(obj)
        tex = TextureSampler(obj.texture, decode_srgb=srgb, keep_alpha=blends == "texture") \
            if obj.texture is not None else None
        bump = TextureSampler(obj.bump.source) if obj.bump is not None else None
        emission = TextureSampler(obj.emission_map, decode_srgb=srgb) if obj.emission_map is not None else None
        out.append(PreparedObject(i, obj, shape, M, Minv, Minv[:3, :3].T, mode, tex, bump, emission, blends))
    return out


def scene_scale(objs: list[PreparedObject], eye: np.ndarray) -> float:
    """A length for relative tolerances: the extent of all bounds and the eye.

    The distance from the origin enters only at 10⁻⁶ of its size, enough to stay
    above float64 rounding there: a scene far from the origin keeps its own size.
    """
    pts = [eye[None]] + [o.world_corners() for o in objs]
    allp = np.vstack(pts)
    return float(max((allp.max(0) - allp.min(0)).max(), 1e-6 * np.abs(allp).max(), 1e-300))
