"""A model file's parts as the scene objects that draw them, with the file's materials in Hill's terms.

`read_parts` reads a mesh's file (renderer/scene/mesh_files.py) into
`PartArrays`: each part's checked arrays, with normals made where the file
gives none (the mesh's `crease_angle`, else the format's rule: 60° for OBJ
and PLY, flat for STL, which stores face normals, and for glTF, whose
specification asks for flat normals when a primitive has none). Parts that
are one geometry placed by several nodes share their arrays and digest, so
that the frame plan draws them instanced.

`part_objects` turns the parts into one internal `Mesh` object each: the
object's transform composed with the part's node matrix, and the part's
material, texture, bump or normal map and emission map — unless the object
gives its own. The rule, written once: a field the client wrote on the
object (`material`, `texture`, `bump`, `emission_map`, `blend`) wins over
what the file says, for every part.
"""
from __future__ import annotations

import base64
import dataclasses
from typing import Optional

import numpy as np
from pydantic import ValidationError

from ..geometry.creases import DEFAULT_CREASE_DEG
from ..limits import get_limits
from .blending import Blend
from .material import Material
from .mesh_arrays import checked_arrays, model_matrix, with_normals
from .model_file import FileMaterial, FileTexture
from .texture import Bump, Texture, TextureSource
from .transform import Transform

_IMAGE_TYPES = {b"\x89PNG": "image/png", b"\xff\xd8\xff": "image/jpeg", b"RIFF": "image/webp"}


@dataclasses.dataclass
class PartArrays:
    """One drawable part: arrays as `Mesh.arrays` gives them, their digest, the (4, 4) matrix that places
    the part in the file's root space, its material (None: the object's) and its name for messages."""
    arrays: tuple
    digest: str
    matrix: np.ndarray
    material: Optional[FileMaterial]
    name: str


@dataclasses.dataclass
class FileParts:
    """A model file as the scene keeps it: its parts, lights and cameras (model_file.FileLight, FileCamera),
    its format and what it holds that is not drawn (notes, one phrase each)."""
    parts: list[PartArrays]
    lights: list
    cameras: list
    format: str
    notes: list[str]


def _default_rule(fmt: str, faceted: bool):
    return "flat" if faceted or fmt in ("stl", "glb", "gltf") else DEFAULT_CREASE_DEG


def read_parts(data: str, fmt: Optional[str], files: Optional[dict], entry: Optional[str], angle) -> FileParts:
    """The parts of a mesh's file, checked; angle: the mesh's `crease_angle` or None."""
    from .mesh_files import load_model_file

    model = load_model_file(data, fmt, files, entry)
    limits = get_limits()
    if len(model.parts) > limits.max_mesh_file_parts:
        raise ValueError(f"the {model.format.upper()} file has {len(model.parts)} parts, over the limit of "
                         f"{limits.max_mesh_file_parts}")
    shared: dict[int, tuple] = {}
    out = []
    for part in model.parts:
        key = id(part.vertices)
        if key not in shared:
            rule = angle if angle is not None else "keep" if part.normals is not None else \
                _default_rule(model.format, part.faceted)
            normals = part.normals if rule == "keep" else None
            v, f, n, uv, c = with_normals(part.vertices, part.faces, normals, part.uvs, part.colors,
                                           "smooth" if rule == "keep" else rule)
            shared[key] = checked_arrays(v, f, n, uv, c)
        arrays, digest = shared[key]
        out.append(PartArrays(arrays, digest, np.asarray(part.matrix, dtype=np.float64), part.material,
                              part.name))
    materials = {id(p.material): p.material for p in model.parts if p.material is not None}
    notes = list(model.notes)
    notes += [f"material {m.name!r}: {what} not drawn" for m in materials.values() for what in m.left_out]
    notes += [f"material {m.name!r}: bump map not drawn (its normal map is: a material has one perturbation)"
              for m in materials.values() if m.normal_map is not None and m.bump is not None]
    notes += [f"material {m.name!r}: alpha mode MASK with opacity {m.opacity:g} under the cutoff "
              f"{m.alpha_cutoff:g}: not drawn" for m in materials.values() if mask_cutoff(m) == HIDDEN]
    # Hill's x⁰ = 1: a highlight of exponent 0 lights every lit pixel fully (exporters write Ns 0 for
    # "unset"; the material is drawn as written, and the note says why it looks washed out).
    notes += [f"material {m.name!r}: specular {max(m.specular):g} with exponent 0 adds the full highlight to "
              "every lit pixel (x⁰ = 1); set the object's material to draw it otherwise"
              for m in materials.values() if m.shininess == 0 and max(m.specular) > 0]
    return FileParts(out, list(model.lights), list(model.cameras), model.format, notes)


HIDDEN = -1.0    # mask_cutoff's answer for a material that its alpha mode hides wholly


def mask_cutoff(m: FileMaterial) -> Optional[float]:
    """The colour texture's `alpha_cutoff` that draws glTF's alphaMode MASK, None where nothing is cut, or
    HIDDEN where every fragment is: a fragment is drawn where opacity × T_α ≥ cutoff, that is
    T_α ≥ cutoff / opacity (without a texture, T_α = 1)."""
    if m.alpha_mode != "MASK" or m.alpha_cutoff <= 0:
        return None
    if m.opacity <= 0 or m.alpha_cutoff > m.opacity:
        return HIDDEN
    return m.alpha_cutoff / m.opacity if m.texture is not None else None


def _data_uri(raw: bytes) -> str:
    mime = next((t for magic, t in _IMAGE_TYPES.items() if raw.startswith(magic)), "application/octet-stream")
    return f"data:{mime};base64," + base64.b64encode(raw).decode("ascii")


def _texture(tex: FileTexture, cls, what: str, **extra):
    try:
        return cls.model_validate({"image": _data_uri(tex.image.raw), "wrap": tex.wrap, "filter": tex.filter,
                                   **extra})
    except ValidationError as exc:
        first = exc.errors()[0]
        raise ValueError(f"{what} ({tex.image.name!r}): {first['msg'].removeprefix('Value error, ')}") from None


def material_of(m: FileMaterial) -> Material:
    """A file's material as the scene's: the triples used as given (C white)."""
    return Material.model_validate({"color": (1.0, 1.0, 1.0), "ambient": m.ambient, "diffuse": m.diffuse,
                                    "specular": m.specular, "shininess": m.shininess, "emission": m.emission})


def part_objects(mesh) -> list:
    """The internal `Mesh` objects that draw `mesh`'s file parts, in the file's order (inline arrays with
    a unit or up axis: the one part they are)."""
    given = mesh.model_fields_set
    world = mesh.transform.to_matrix() @ model_matrix(mesh)
    parts = mesh._parts if mesh._parts is not None else [
        PartArrays(mesh._arrays, mesh._digest, np.eye(4), None, "arrays")]
    textures: dict[int, object] = {}
    out = []
    for part in parts:
        mat = part.material
        material = mesh.material if "material" in given or mat is None else material_of(mat)
        texture, bump = mesh.texture, mesh.bump
        cutoff = None if mat is None or "texture" in given else mask_cutoff(mat)
        if cutoff == HIDDEN:
            continue                     # its alpha mode hides every fragment (read_parts notes it)
        if "texture" not in given and mat is not None and mat.texture is not None:
            key = (id(mat.texture), cutoff)
            if key not in textures:
                textures[key] = _texture(mat.texture, Texture, f"the texture of material {mat.name!r}", mode="modulate",
                                         **({} if cutoff is None else {"alpha_cutoff": cutoff}))
            texture = textures[key]
        perturbation = None if mat is None else mat.normal_map or mat.bump
        if "bump" not in given and perturbation is not None:
            key = id(perturbation)
            if key not in textures:
                kind = "normal" if perturbation is mat.normal_map else "height"
                what = "normal map" if kind == "normal" else "bump map"
                source = _texture(perturbation[0], TextureSource, f"the {what} of material {mat.name!r}")
                textures[key] = Bump.model_validate({kind: source, "strength": perturbation[1]})
            bump = textures[key]
        emission_map = mesh.emission_map
        if "emission_map" not in given and mat is not None and mat.emission_map is not None:
            key = id(mat.emission_map)
            if key not in textures:
                textures[key] = _texture(mat.emission_map, TextureSource, f"the emission map of material {mat.name!r}")
            emission_map = textures[key]
        if (texture is not None or bump is not None or emission_map is not None) and part.arrays[3] is None:
            if given & {"texture", "bump", "emission_map"}:
                raise ValueError(f"part {part.name!r} of this file has no texture coordinates, so the object's "
                                 "texture, bump or emission map cannot apply to it")
            texture = bump = emission_map = None
        m = world @ part.matrix
        try:
            transform = Transform.model_validate({"matrix": tuple(float(x) for x in m.ravel())})
        except ValidationError:
            raise ValueError(f"part {part.name!r} of this file is placed by a matrix that, with the object's "
                             "transform, is not invertible or holds numbers past the limit") from None
        blend = mesh.blend
        if "blend" not in given and mat is not None and mat.alpha_mode == "BLEND":
            blend = Blend(opacity=min(max(mat.opacity, 0.0), 1.0), texture_alpha=mat.texture_alpha)
        obj = type(mesh).model_construct(shape="mesh", transform=transform, material=material, shading=mesh.shading,
                                   texture=texture, bump=bump, emission_map=emission_map, blend=blend,
                                   cast_shadows=mesh.cast_shadows,
                                   receive_shadows=mesh.receive_shadows)
        obj._arrays, obj._digest = part.arrays, part.digest
        out.append(obj)
    return out
