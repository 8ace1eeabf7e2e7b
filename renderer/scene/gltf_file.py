"""glTF 2.0 files (a .gltf JSON text or a GLB container) read into a `ModelFile`, with json and numpy alone.

What is read: the file's `scene` (default 0; every root node when it has no scenes), each node's
`matrix` (16 numbers, column-major) or TRS (translation, rotation quaternion [x, y, z, w], scale), and
each mesh primitive of mode 4 (triangles), 5 (strip) or 6 (fan), indexed or not, as one `FilePart`
placed by its node's world matrix. A mesh that several nodes use gives parts that share their arrays
and their `mesh` key ("mesh{m}/prim{p}"), so they are drawn instanced; points and lines are skipped,
and a part whose world matrix is singular (a zero scale) is dropped. Accessors of every component
type, `normalized` or not (KHR_mesh_quantization), strided, sparse, or without a buffer view (zeros)
become float64 arrays. A primitive without NORMAL has flat normals by the specification: its part is
`faceted`. COLOR_0 (linear) loses its alpha. KHR_lights_punctual lights and the nodes' cameras come
out as `FileLight`s and `FileCamera`s (radians turned to degrees, a view along the node's −Z with +Y up).

Texture coordinates: glTF's v points down the image, shaded's t counts from its bottom row, so a
part's uvs are (u, 1 − v). The baseColorTexture's KHR_texture_transform (offset, rotation, scale,
texCoord) is baked in first, on glTF's own (u, v): u' = sx·cos θ·u + sy·sin θ·v + ox,
v' = −sx·sin θ·u + sy·cos θ·v + oy; then v' is flipped.

Materials in Hill's terms (renderer/scene/material.py), by this stated mapping of the metallic-roughness
model of the glTF 2.0 specification (Appendix B: the BRDF, F0 = 0.04 for dielectrics and the base
colour for metals, α = roughness²) onto Blinn-Phong, through the Blinn-Phong/Beckmann/GGX exponent
equivalence n = 2/α² − 2 (Walter, Marschner, Li, Torrance, "Microfacet Models for Refraction through
Rough Surfaces", EGSR 2007):

    C = baseColorFactor.rgb, m = metallicFactor (default 1), r = roughnessFactor (default 1), α = r²
    shininess n = clamp(2/α² − 2, 1, 10⁴)            (a Blinn N·H exponent)
    k_d = (1 − m)·C,   k_a = C
    F0  = 0.04·(1 − m) + m·C
    k_s = min(F0·(n + 8)/8, 1) per channel          (the normalised Blinn-Phong peak, times π as
                                                      Lambert's k_d is)
    emission = emissiveFactor × KHR_materials_emissive_strength.emissiveStrength (default 1)

The baseColorTexture becomes the material's texture (sRGB-encoded, which is decoded downstream);
its sampler's wrapS gives the wrap (10497 repeat, 33071 clamp, 33648 mirror; a different wrapT is
noted), a NEAREST magFilter with a NEAREST-based minFilter gives "nearest", a non-mipmap minFilter
"linear", anything else "mipmap". What a material asks for that is not drawn (normal, occlusion,
emissive and metallic-roughness textures, KHR_materials_* other than emissive_strength) is named in
its `left_out`. A primitive without a material gets glTF's default material through the same formula.

Nothing is read but `raw` and the `companions` (buffers and images by their percent-decoded `uri`),
and what the file declares (triangles, vertices, parts) is checked against the limits before any
accessor is decoded. Every structural fault is a ValueError that names what is wrong.
"""
from __future__ import annotations

import base64
import binascii
import json
import math
import struct
import urllib.parse

import numpy as np

from ..limits import Limits
from .model_file import (
    Companions,
    FileCamera,
    FileImage,
    FileLight,
    FileMaterial,
    FilePart,
    FileTexture,
    ModelFile,
)
from .types import MAX_MAGNITUDE

# componentType → (numpy dtype, the divisor of `normalized` integers: the type's largest value).
_COMPONENTS = {5120: ("i1", 127.0), 5121: ("u1", 255.0), 5122: ("<i2", 32767.0), 5123: ("<u2", 65535.0),
               5125: ("<u4", None), 5126: ("<f4", None)}
_WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
_INDEX_TYPES = (5121, 5123, 5125)
_SINGULAR = {"accessors": "accessor", "bufferViews": "buffer view", "buffers": "buffer", "meshes": "mesh",
             "nodes": "node", "materials": "material", "textures": "texture", "images": "image",
             "samplers": "sampler", "cameras": "camera", "scenes": "scene"}
_WRAPS = {10497: "repeat", 33071: "clamp", 33648: "mirror"}
_SUPPORTED = {"KHR_mesh_quantization", "KHR_texture_transform", "KHR_materials_emissive_strength",
              "KHR_lights_punctual"}
_NUMBER = (int, float)
_PLACING = {"matrix", "translation", "rotation", "scale"}
_IMAGE_MAGIC = (b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff")


def read_gltf(raw: bytes, companions: Companions, limits: Limits, binary: bool) -> ModelFile:
    """Read a GLB container (binary=True) or a .gltf JSON text; ValueError names what is wrong."""
    who = "the GLB file" if binary else "the glTF file"
    try:
        doc, bin_chunk = _glb(raw) if binary else (_json(raw, who), None)
        return _Reader(doc, bin_chunk, who, companions, limits).read("glb" if binary else "gltf")
    except (KeyError, IndexError, TypeError, AttributeError, struct.error, OverflowError, RecursionError,
            ZeroDivisionError, UnicodeError):
        # The checks below name each fault; this is the backstop, so that no Python internal escapes.
        raise ValueError(f"{who} is malformed: a value is missing or of the wrong kind") from None


def _json(text: bytes, who: str) -> dict:
    try:
        doc = json.loads(text.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise ValueError(f"{who}'s JSON is not UTF-8 text") from None
    except json.JSONDecodeError as e:
        raise ValueError(f"{who}'s JSON does not parse (line {e.lineno}, column {e.colno})") from None
    except (ValueError, RecursionError):   # an integer of thousands of digits, nesting past the parser's depth
        raise ValueError(f"{who}'s JSON holds a number or a nesting this reader refuses") from None
    if not isinstance(doc, dict):
        raise ValueError(f"{who}'s JSON is not an object")  # noqa: TRY004 (the readers' one error type)
    return doc


def _glb(raw: bytes) -> tuple[dict, bytes | None]:
    """The JSON chunk (parsed) and the BIN chunk (or None) of a GLB container, every length checked."""
    if len(raw) < 12:
        raise ValueError(f"the GLB file is {len(raw)} bytes, shorter than its 12-byte header")
    magic, version, length = struct.unpack_from("<4sII", raw)
    if magic != b"glTF":
        raise ValueError("the GLB file does not start with the magic 'glTF'")
    if version != 2:
        raise ValueError(f"the GLB file is version {version}; only glTF 2.0 is read")
    if length != len(raw):
        raise ValueError(f"the GLB header says the file is {length} bytes, but it is {len(raw)} "
                         f"({'truncated' if length > len(raw) else 'with bytes past its end'})")
    chunks, at = [], 12
    while at < length and len(chunks) < 2:   # chunks after JSON and BIN are ignored, as specified
        if at + 8 > length:
            raise ValueError(f"the GLB file's chunk {len(chunks)} header at byte {at} runs past the end of the file")
        size, kind = struct.unpack_from("<II", raw, at)
        if at + 8 + size > length:
            raise ValueError(f"the GLB file's chunk {len(chunks)} ({size} bytes at byte {at + 8}) runs past "
                             f"the end of the file")
        chunks.append((kind, raw[at + 8:at + 8 + size]))
        at += 8 + size
    if not chunks or chunks[0][0] != 0x4E4F534A:
        raise ValueError("the GLB file's first chunk is not its JSON chunk")
    binary = chunks[1][1] if len(chunks) > 1 and chunks[1][0] == 0x004E4942 else None
    return _json(chunks[0][1], "the GLB file"), binary


def _plain(transform: dict) -> dict:
    """A KHR_texture_transform less its texCoord: what it does to the coordinates it is given."""
    return {k: v for k, v in transform.items() if k != "texCoord"}


def _show(v) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


class _Reader:
    def __init__(self, doc: dict, bin_chunk: bytes | None, who: str, companions: Companions, limits: Limits):
        self.doc, self.bin, self.who, self.companions, self.limits = doc, bin_chunk, who, companions, limits
        self.binary = who == "the GLB file"
        self.handed: set[int] = set()   # ids of the vertex arrays given to a primitive (see `primitive`)
        self.buffers: dict[int, bytes] = {}
        self.floats: dict[tuple, np.ndarray] = {}
        self.images: dict[int, FileImage] = {}
        self.textures: dict[int, FileTexture] = {}
        self.materials: dict[tuple, FileMaterial] = {}
        self.notes: list[str] = []      # what the file holds that is not drawn, beyond its materials' own

    # --- JSON access that names what is wrong ----------------------------------------------------------
    def fail(self, what: str):
        raise ValueError(f"{self.who}'s {what}")

    def obj(self, d: dict, key: str, what: str) -> dict:
        v = d.get(key, {})
        if not isinstance(v, dict):
            self.fail(f"{what} has {key} {_show(v)}, which is not an object")
        return v

    def integer(self, d: dict, key: str, what: str, default=None, lo: int = 0) -> int:
        v = d.get(key, default)
        if v is None:
            self.fail(f"{what} has no {key}")
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            self.fail(f"{what} has {key} {_show(v)}, which is not an integer of at least {lo}")
        return v

    def nums(self, d: dict, key: str, what: str, default: tuple) -> tuple:
        v = d.get(key, default)
        if type(v) in _NUMBER and len(default) == 1:
            v = (v,)
        # type(), not isinstance: a JSON true is no number; the comparisons refuse NaN, infinities, huge ints.
        if type(v) not in (list, tuple) or len(v) != len(default) or not all(
                type(x) in _NUMBER and -MAX_MAGNITUDE <= x <= MAX_MAGNITUDE for x in v):
            self.fail(f"{what} has {key} {_show(v)}, which is not {len(default)} finite numbers")
        return tuple(map(float, v))

    def num(self, d: dict, key: str, what: str, default: float) -> float:
        return self.nums(d, key, what, (default,))[0]

    def item(self, kind: str, i, what: str) -> dict:
        items = self.doc.get(kind, [])
        if not isinstance(items, list):
            self.fail(f"{kind} is not a list")
        if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < len(items):
            self.fail(f"{what} names {_SINGULAR[kind]} {_show(i)}, which does not exist (it has {len(items)})")
        if not isinstance(items[i], dict):
            self.fail(f"{_SINGULAR[kind]} {i} is not an object")
        return items[i]

    # --- Bytes: buffers, views, URIs --------------------------------------------------------------------
    def uri_bytes(self, uri, what: str, most: int) -> bytes:
        if not isinstance(uri, str):
            self.fail(f"{what} has uri {_show(uri)}, which is not a string")
        if uri.startswith("data:"):
            head, comma, payload = uri.partition(",")
            if not comma:
                self.fail(f"{what} has a data URI without a comma")
            if ";base64" in head:
                if len(payload) * 3 // 4 > most + 3:
                    self.fail(f"{what} is over the limit of {most} bytes")
                try:
                    return base64.b64decode(payload, validate=True)
                except (binascii.Error, ValueError):
                    self.fail(f"{what} has a data URI that is not valid base64")
            return urllib.parse.unquote_to_bytes(payload)
        scheme = urllib.parse.urlsplit(uri).scheme
        if scheme or uri.startswith(("/", "\\")):
            self.fail(f"{what} names {_show(uri)}, which is not a companion file's name (URLs are never fetched)")
        return self.companions.get(urllib.parse.unquote(uri), f"{self.who}'s {what}")

    def buffer(self, i, what: str) -> bytes:
        if i not in self.buffers:
            b = self.item("buffers", i, what)
            length = self.integer(b, "byteLength", f"buffer {i}", lo=1)
            if "uri" in b:
                data = self.uri_bytes(b["uri"], f"buffer {i}", self.limits.max_mesh_bytes)
            elif i == 0 and self.bin is not None:
                data = self.bin
            else:
                self.fail(f"buffer {i} has no uri" + (" and the file has no BIN chunk" if self.binary else ""))
            if len(data) < length:
                self.fail(f"buffer {i} holds {len(data)} bytes but declares byteLength {length}")
            self.buffers[i] = data[:length]
        return self.buffers[i]

    def read(self, fmt: str) -> ModelFile:
        asset = self.obj(self.doc, "asset", "JSON")
        if not str(asset.get("version", "2.0")).startswith("2"):
            self.fail(f"asset says version {_show(asset.get('version'))}; only glTF 2.0 is read")
        required = self.doc.get("extensionsRequired", [])
        missing = sorted({str(x) for x in required} - _SUPPORTED) if isinstance(required, list) else ["(not a list)"]
        if missing:
            self.fail(f"extensionsRequired names {', '.join(missing)}, which this reader does not support")
        # Before the scene graph is walked (a matrix product per node): nodes placing meshes, each at least
        # one part, past the parts' limit are refused by their count alone.
        nodes = self.doc.get("nodes", [])
        placing = sum(1 for node in nodes if isinstance(node, dict) and "mesh" in node) if isinstance(nodes, list) else 0
        if placing > self.limits.max_mesh_file_parts:
            self.fail(f"scene has {placing} parts, over the limit of {self.limits.max_mesh_file_parts}")
        instances = self.instances()
        parts = self.parts(instances)
        return ModelFile(fmt, parts, *self.lights_and_cameras(instances), notes=list(dict.fromkeys(self.notes)))

    def elements(self, view_index, offset: int, count: int, dtype: np.dtype, width: int, what: str) -> np.ndarray:
        """(count, width) elements of `dtype` from a buffer view (its byteStride apart, else packed), bounds
        checked; a view of the buffer's bytes, not a copy."""
        v = self.item("bufferViews", view_index, what)
        data = self.buffer(v.get("buffer"), f"buffer view {view_index}")
        start = self.integer(v, "byteOffset", f"buffer view {view_index}", 0)
        length = self.integer(v, "byteLength", f"buffer view {view_index}", lo=1)
        if start + length > len(data):
            self.fail(f"buffer view {view_index} reads past the end of buffer {v['buffer']}")
        size = dtype.itemsize * width
        stride = v.get("byteStride", size)
        if isinstance(stride, bool) or not isinstance(stride, int) or stride < size:
            self.fail(f"buffer view {view_index} has byteStride {_show(stride)}, less than {what}'s {size}-byte "
                      "elements")
        if not count:
            return np.zeros((0, width), dtype)
        if offset + stride * (count - 1) + size > length:
            self.fail(f"{what} reads past the end of buffer view {view_index}")
        return np.ndarray((count, width), dtype, buffer=data, offset=start + offset,
                          strides=(stride, dtype.itemsize))

    def accessor(self, i: int, types: tuple, what: str) -> tuple[dict, np.ndarray]:
        """The accessor's JSON and its elements, (count, width) of its own dtype, sparse values applied."""
        a = self.item("accessors", i, what)
        name = f"accessor {i} ({what})"
        ct = a.get("componentType")
        if ct not in _COMPONENTS:
            self.fail(f"{name} has componentType {_show(ct)}, which glTF does not define")
        if a.get("type") not in types:
            self.fail(f"{name} is of type {_show(a.get('type'))} where {' or '.join(types)} is needed")
        count, width, dtype = self.integer(a, "count", name), _WIDTHS[a["type"]], np.dtype(_COMPONENTS[ct][0])
        if count > self.limits.max_vertices_per_mesh:   # no accessor a mesh can use holds more (indices: 3 a triangle)
            self.fail(f"{name} declares {count} elements, over the {self.limits.max_vertices_per_mesh} a mesh may use")
        if "bufferView" in a:
            out = self.elements(a["bufferView"], self.integer(a, "byteOffset", name, 0), count, dtype, width, name)
        else:
            out = np.zeros((count, width), dtype)
        sparse = self.obj(a, "sparse", name)
        if sparse:
            n = self.integer(sparse, "count", f"{name}'s sparse", lo=1)
            ind, val = self.obj(sparse, "indices", f"{name}'s sparse"), self.obj(sparse, "values", f"{name}'s sparse")
            ict = ind.get("componentType")
            if ict not in _INDEX_TYPES:
                self.fail(f"{name}'s sparse indices have componentType {_show(ict)}, not an unsigned integer type")
            where = self.elements(ind.get("bufferView"), self.integer(ind, "byteOffset", f"{name}'s sparse indices", 0),
                                  n, np.dtype(_COMPONENTS[ict][0]), 1, f"{name}'s sparse indices")[:, 0]
            values = self.elements(val.get("bufferView"), self.integer(val, "byteOffset", f"{name}'s sparse values", 0),
                                   n, dtype, width, f"{name}'s sparse values")
            if where.size and int(where.max()) >= count:
                self.fail(f"{name}'s sparse index {int(where.max())} is past its {count} elements")
            out = out.copy()
            out[where.astype(np.int64)] = values
        return a, out

    def float_accessor(self, i: int, types: tuple, what: str) -> np.ndarray:
        """(count, width) float64: normalized integers mapped to [0, 1] or [−1, 1], finite and bounded."""
        key = (i, types)
        if key not in self.floats:
            a, raw = self.accessor(i, types, what)
            with np.errstate(invalid="ignore"):   # a signalling NaN warns in the cast; it is refused below
                out = raw.astype(np.float64)
            scale = _COMPONENTS[a["componentType"]][1]
            if a.get("normalized") is True and scale is not None:
                out = np.maximum(out / scale, -1.0)
            if out.size and not np.abs(out).max() <= MAX_MAGNITUDE:   # NaN compares false: refused too
                self.fail(f"accessor {i} ({what}) holds a non-finite number or one of magnitude over {MAX_MAGNITUDE:g}")
            self.floats[key] = out
        return self.floats[key]

    # --- The scene graph --------------------------------------------------------------------------------
    def node_matrix(self, n: int, node: dict) -> np.ndarray:
        what = f"node {n}"
        if "matrix" in node:
            return np.array(self.nums(node, "matrix", what, (0.0,) * 16)).reshape(4, 4).T   # column-major
        m = np.eye(4)
        if "rotation" in node:
            x, y, z, w = self.nums(node, "rotation", what, (0.0, 0.0, 0.0, 1.0))
            norm = math.sqrt(x * x + y * y + z * z + w * w)
            if not norm > 0:
                self.fail(f"{what} has a rotation of length 0, not a unit quaternion")
            x, y, z, w = x / norm, y / norm, z / norm, w / norm
            m[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
        if "scale" in node:
            m[:3, :3] *= self.nums(node, "scale", what, (1.0, 1.0, 1.0))   # R · S: column j scaled by s_j
        if "translation" in node:
            m[:3, 3] = self.nums(node, "translation", what, (0.0, 0.0, 0.0))   # T · R · S
        return m

    def instances(self) -> list[tuple[int, dict, np.ndarray]]:
        """(node index, node, world matrix) of every node the scene reaches, parents before children; the
        matrices are checked where they are used (`world`)."""
        nodes = self.doc.get("nodes", [])
        if not isinstance(nodes, list):
            self.fail("nodes is not a list")
        parent: dict[int, int] = {}
        for n in range(len(nodes)):
            children = self.item("nodes", n, "a scene").get("children", [])
            if not isinstance(children, list):
                self.fail(f"node {n}'s children is not a list")
            for c in children:
                self.item("nodes", c, f"node {n}'s children")
                if c in parent or c == n:
                    # A node reached twice: a cycle, or a DAG whose instances could multiply past any bound.
                    self.fail(f"node graph has a cycle through node {c}" if c == n else
                              f"node {c} is a child of both node {parent[c]} and node {n}")
                parent[c] = n
        roots = [n for n in range(len(nodes)) if n not in parent]
        reached, stack = set(), list(roots)
        while stack:   # from the roots; every node of a one-parent graph that they do not reach is on a cycle
            n = stack.pop()
            reached.add(n)
            stack.extend(nodes[n].get("children", []))
        if len(reached) < len(nodes):
            self.fail(f"node graph has a cycle through node {min(set(range(len(nodes))) - reached)}")
        if not self.doc.get("scenes") and "scene" not in self.doc:
            top = roots
        else:
            s = self.doc.get("scene", 0)
            top = self.item("scenes", s, "scene field").get("nodes", [])
            if not isinstance(top, list):
                self.fail(f"scene {s}'s nodes is not a list")
            for n in top:
                self.item("nodes", n, f"scene {s}")
        out, stack = [], [(n, np.eye(4)) for n in reversed(top)]
        while stack:
            n, above = stack.pop()
            node = nodes[n]
            # Most nodes of a big file only group their children: their world matrix is their parent's.
            world = above @ self.node_matrix(n, node) if node.keys() & _PLACING else above
            out.append((n, node, world))
            stack.extend((c, world) for c in reversed(nodes[n].get("children", [])))
        return out

    def world(self, n: int, world: np.ndarray) -> np.ndarray:
        if not np.abs(world).max() <= MAX_MAGNITUDE:
            self.fail(f"node {n}'s world matrix holds a number of magnitude over {MAX_MAGNITUDE:g}")
        return world

    # --- Meshes ---------------------------------------------------------------------------------------
    def parts(self, instances) -> list[FilePart]:
        limits, drawn, declared = self.limits, [], {}
        for n, node, world in instances:
            if "mesh" not in node:
                continue
            m = node["mesh"]
            mesh = self.item("meshes", m, f"node {n}")
            prims = mesh.get("primitives", [])
            if not isinstance(prims, list):
                self.fail(f"mesh {m}'s primitives is not a list")
            det = np.linalg.det(self.world(n, world)[:3, :3])
            for p, prim in enumerate(prims):
                if (m, p) not in declared:
                    declared[(m, p)] = self.declared(m, p, prim)
                if declared[(m, p)] is not None and np.isfinite(det) and abs(det) > 1e-300:   # singular: dropped
                    drawn.append((n, node, world, m, mesh, p))
        # Bounded before anything is decoded: parts, and what each primitive and the scene declare.
        if len(drawn) > limits.max_mesh_file_parts:
            self.fail(f"scene has {len(drawn)} parts, over the limit of {limits.max_mesh_file_parts}")
        used = {(m, p) for *_, m, _, p in drawn}
        vertices = sum(declared[k][0] for k in used)
        triangles = sum(declared[(m, p)][1] for *_, m, _, p in drawn)
        if triangles > limits.max_triangles_per_scene:
            self.fail(f"scene has {triangles} triangles, over the limit of {limits.max_triangles_per_scene}")
        if vertices > 3 * limits.max_triangles_per_scene:   # three a triangle, as max_vertices_per_mesh is
            self.fail(f"meshes have {vertices} vertices, over the limit of {3 * limits.max_triangles_per_scene}")
        built: dict[tuple, tuple] = {}
        out = []
        for n, node, world, m, mesh, p in drawn:
            if (m, p) not in built:
                built[(m, p)] = self.primitive(m, p, mesh["primitives"][p])
            (v, f, nrm, uv, col), material = built[(m, p)]
            if not len(f):   # a strip of repeated indices only
                continue
            label = str(node.get("name") or mesh.get("name") or f"mesh {m}")
            out.append(FilePart(v, f, nrm, uv, col, world.copy(), material,
                                label if len(mesh["primitives"]) == 1 else f"{label} primitive {p}",
                                f"mesh{m}/prim{p}", faceted=nrm is None))
        if not out:
            raise ValueError(f"{self.who} holds no triangles")
        return out

    def declared(self, m: int, p: int, prim) -> tuple[int, int] | None:
        """(vertices, triangles) a triangle primitive declares, checked against the per-mesh limits;
        None for points, lines and primitives of no triangle."""
        what = f"mesh {m} primitive {p}"
        if not isinstance(prim, dict):
            self.fail(f"{what} is not an object")
        mode = prim.get("mode", 4)
        if mode not in range(7) or isinstance(mode, bool):
            self.fail(f"{what} has mode {_show(mode)}, which glTF does not define")
        if mode < 4:
            return None
        attributes = self.obj(prim, "attributes", what)
        if "POSITION" not in attributes:
            self.fail(f"{what} has no POSITION")
        def count(i) -> int:
            return self.integer(self.item("accessors", i, what), "count", f"accessor {i}")

        vertices = count(attributes["POSITION"])
        corners = count(prim["indices"]) if "indices" in prim else vertices
        triangles = corners // 3 if mode == 4 else max(corners - 2, 0)
        if not triangles:
            return None
        if triangles > self.limits.max_triangles_per_mesh:
            self.fail(f"{what} has {triangles} triangles, over the limit of {self.limits.max_triangles_per_mesh}")
        if vertices > self.limits.max_vertices_per_mesh:
            self.fail(f"{what} has {vertices} vertices, over the limit of {self.limits.max_vertices_per_mesh}")
        return vertices, triangles

    def primitive(self, m: int, p: int, prim: dict) -> tuple[tuple, FileMaterial]:
        """The arrays of one primitive: vertices (n, 3), faces (k, 3) int64, normals (n, 3) or None,
        uvs (n, 2) or None, colors (n, 3) or None; and its material."""
        what = f"mesh {m} primitive {p}"
        attributes = prim["attributes"]
        vertices = self.float_accessor(attributes["POSITION"], ("VEC3",), f"{what} POSITION")
        if id(vertices) in self.handed:
            # Parts that share a vertices array are one geometry drawn instanced; two primitives that share
            # only a POSITION accessor are not, so the second gets its own array.
            vertices = vertices.copy()
        self.handed.add(id(vertices))
        n = len(vertices)

        def attribute(key: str, types: tuple) -> np.ndarray | None:
            if key not in attributes:
                return None
            # The count the JSON declares, checked before the accessor is read: an accessor of zeros (no
            # bufferView) declaring 5·10⁷ elements is refused, not allocated.
            declared = self.integer(self.item("accessors", attributes[key], what), "count", f"accessor {attributes[key]}")
            if declared != n:
                self.fail(f"accessor {attributes[key]} ({what} {key}) has {declared} elements where POSITION has {n}")
            return self.float_accessor(attributes[key], types, f"{what} {key}")

        if "indices" in prim:
            if self.item("accessors", prim["indices"], what).get("componentType") not in _INDEX_TYPES:
                self.fail(f"accessor {prim['indices']} ({what} indices) is not of an unsigned integer type")
            _, raw = self.accessor(prim["indices"], ("SCALAR",), f"{what} indices")
            corners = raw[:, 0].astype(np.int64)
            if corners.size and int(corners.max()) >= n:
                self.fail(f"accessor {prim['indices']} ({what} indices) holds index {int(corners.max())}, "
                          f"past the {n} vertices")
        else:
            corners = np.arange(n, dtype=np.int64)
        faces = _triangles(corners, prim.get("mode", 4))
        normals = attribute("NORMAL", ("VEC3",))
        colors = attribute("COLOR_0", ("VEC3", "VEC4"))
        material, set_index, transform = self.material(prim.get("material"), attributes, what)
        if colors is not None:
            if colors.shape[1] == 4 and material.alpha_mode != "OPAQUE" and colors[:, 3].min(initial=1.0) < 1.0:
                # glTF multiplies COLOR_0's alpha into MASK's and BLEND's; the vertex colour here is C alone.
                self.notes.append(f"{what}: COLOR_0 alpha not drawn (its material's alpha mode is "
                                  f"{material.alpha_mode})")
            colors = np.clip(colors[:, :3], 0.0, 1.0)
        uvs = attribute(f"TEXCOORD_{set_index}", ("VEC2",))
        if uvs is not None:
            uvs = _flip(uvs, transform)
            if not np.abs(uvs).max(initial=0) <= MAX_MAGNITUDE:
                self.fail(f"{what}'s texture transform gives texture coordinates over {MAX_MAGNITUDE:g}")
        return (vertices, faces, normals, uvs, colors), material

    # --- Materials and images ------------------------------------------------------------------------
    def material(self, index, attributes: dict, what: str) -> tuple[FileMaterial, int, tuple | None]:
        """The primitive's material, the TEXCOORD set its texture reads and that texture's transform."""
        mat = {} if index is None else self.item("materials", index, what)
        name = f"material {index}"
        pbr = self.obj(mat, "pbrMetallicRoughness", name)
        info = self.obj(pbr, "baseColorTexture", name)
        transform = self.obj(self.obj(info, "extensions", name), "KHR_texture_transform", name)
        set_index = self.integer(transform, "texCoord", name, self.integer(info, "texCoord", name, 0))
        textured = bool(info) and f"TEXCOORD_{set_index}" in attributes
        sets = tuple(sorted(k for k in attributes if k.startswith("TEXCOORD_")))
        key = (index, textured, sets)
        if key not in self.materials:
            uv_source = (set_index, _plain(transform)) if textured else (0, {})
            self.materials[key] = self.build_material(index, mat, pbr, info, textured, set_index, name, sets,
                                                      uv_source)
        if not textured:
            set_index, transform = 0, {}
        if not transform:
            return self.materials[key], set_index, None
        offset, scale = self.nums(transform, "offset", name, (0.0, 0.0)), self.nums(transform, "scale", name, (1, 1))
        return self.materials[key], set_index, (*offset, self.num(transform, "rotation", name, 0.0), *scale)

    def other_map(self, mat: dict, slot: str, name: str, sets: tuple, uv_source: tuple, left: list):
        """The texture of `slot` ("normalTexture", "emissiveTexture") when it reads the part's one set of
        texture coordinates (the base colour's, with its transform), else None with a note in `left`."""
        info = self.obj(mat, slot, name)
        if not info:
            return None, info
        transform = self.obj(self.obj(info, "extensions", name), "KHR_texture_transform", name)
        set_index = self.integer(transform, "texCoord", name, self.integer(info, "texCoord", name, 0))
        if f"TEXCOORD_{set_index}" not in sets:
            left.append(f"{slot} (the primitive has no TEXCOORD_{set_index})")
            return None, info
        if (set_index, _plain(transform)) != uv_source:
            # A part carries one set of texture coordinates, the base colour's with its transform baked in.
            left.append(f"{slot} (its texture coordinates differ from the base colour texture's)")
            return None, info
        texture, notes = self.texture(info.get("index"), name, slot)
        left += notes
        return texture, info

    def build_material(self, index, mat: dict, pbr: dict, info: dict, textured: bool, set_index: int,
                       name: str, sets: tuple = (), uv_source: tuple = (0, {})) -> FileMaterial:
        c = np.clip(self.nums(pbr, "baseColorFactor", name, (1.0, 1.0, 1.0, 1.0)), 0.0, 1.0)
        metal = min(max(self.num(pbr, "metallicFactor", name, 1.0), 0.0), 1.0)
        rough = min(max(self.num(pbr, "roughnessFactor", name, 1.0), 0.0), 1.0)
        alpha2 = rough ** 4
        shininess = 1e4 if alpha2 * (1e4 + 2) <= 2 else min(max(2 / alpha2 - 2, 1.0), 1e4)
        f0 = 0.04 * (1 - metal) + metal * c[:3]
        extensions = self.obj(mat, "extensions", name)
        strong = self.obj(extensions, "KHR_materials_emissive_strength", name)
        strength = self.num(strong, "emissiveStrength", name, 1.0)
        emission = np.clip(self.nums(mat, "emissiveFactor", name, (0.0, 0.0, 0.0)), 0.0, 1.0) * max(strength, 0.0)
        left = ["occlusionTexture"] * ("occlusionTexture" in mat)
        left += ["metallicRoughnessTexture"] * ("metallicRoughnessTexture" in pbr)
        left += sorted(k for k in extensions if k.startswith("KHR_materials_") and k not in _SUPPORTED)
        mode = mat.get("alphaMode", "OPAQUE")
        texture = None
        if info and not textured:
            left.append(f"baseColorTexture (the primitive has no TEXCOORD_{set_index})")
        elif info:
            texture, notes = self.texture(info.get("index"), name)
            left += notes
        normal_map, normal_info = self.other_map(mat, "normalTexture", name, sets, uv_source, left)
        emission_map, _ = self.other_map(mat, "emissiveTexture", name, sets, uv_source, left)
        if mode not in ("OPAQUE", "MASK", "BLEND"):
            self.fail(f"{name} has alphaMode {_show(mode)}, not OPAQUE, MASK or BLEND")
        def triple(a):
            return tuple(float(x) for x in a)

        return FileMaterial(
            name=str(mat.get("name") or (name if index is not None else "default")), ambient=triple(c[:3]),
            diffuse=triple((1 - metal) * c[:3]), specular=triple(np.minimum(f0 * (shininess + 8) / 8, 1.0)),
            shininess=float(shininess), emission=triple(emission), texture=texture,
            normal_map=None if normal_map is None else (normal_map, self.num(normal_info, "scale", name, 1.0)),
            emission_map=emission_map,
            alpha_mode=mode, opacity=float(c[3]),
            alpha_cutoff=max(self.num(mat, "alphaCutoff", name, 0.5), 0.0), double_sided=mat.get("doubleSided") is True,
            left_out=tuple(dict.fromkeys(left)))

    def texture(self, index, what: str, slot: str = "baseColorTexture") -> tuple[FileTexture | None, list[str]]:
        tex = self.item("textures", index, f"{what}'s {slot}")
        source = tex.get("source", self.obj(self.obj(tex, "extensions", f"texture {index}"),
                                            "EXT_texture_webp", f"texture {index}").get("source"))
        if source is None:
            return None, [f"{slot} (texture {index} has no PNG, JPEG or WebP source)"]
        sampler = self.item("samplers", tex["sampler"], f"texture {index}") if "sampler" in tex else {}
        s, t = sampler.get("wrapS", 10497), sampler.get("wrapT", 10497)
        if s not in _WRAPS or t not in _WRAPS:
            self.fail(f"sampler {tex.get('sampler')} has a wrap mode that glTF does not define")
        notes = [] if s == t else [f"wrapT {_WRAPS[t]} (texture {index} uses wrapS {_WRAPS[s]} both ways)"]
        lo, hi = sampler.get("minFilter"), sampler.get("magFilter")
        filt = "nearest" if hi == 9728 and lo in (9728, 9984, 9986) else "linear" if lo in (9728, 9729) else "mipmap"
        if index not in self.textures:
            self.textures[index] = FileTexture(self.image(source, f"texture {index}"), _WRAPS[s], filt)
        return self.textures[index], notes

    def image(self, i, what: str) -> FileImage:
        if i not in self.images:
            im = self.item("images", i, what)
            most = self.limits.max_texture_bytes
            if "bufferView" in im:
                view = self.item("bufferViews", im["bufferView"], f"image {i}")
                length = self.integer(view, "byteLength", f"buffer view {im['bufferView']}", lo=1)
                if length > most:
                    self.fail(f"image {i} is {length} bytes, over the limit of {most}")
                raw = self.elements(im["bufferView"], 0, length, np.dtype("u1"), 1, f"image {i}").tobytes()
            else:
                raw = self.uri_bytes(im.get("uri"), f"image {i}", most)
            name = im["uri"] if isinstance(im.get("uri"), str) and not im["uri"].startswith("data:") else f"image {i}"
            if len(raw) > most:
                self.fail(f"image {name!r} is {len(raw)} bytes, over the limit of {most}")
            if not (raw.startswith(_IMAGE_MAGIC) or (raw[:4] == b"RIFF" and raw[8:12] == b"WEBP")):
                self.fail(f"image {name!r} is not a PNG, JPEG or WebP image")
            self.images[i] = FileImage(raw, name)
        return self.images[i]

    # --- Lights and cameras -----------------------------------------------------------------------
    def lights_and_cameras(self, instances) -> tuple[list[FileLight], list[FileCamera]]:
        lights_json = self.obj(self.obj(self.doc, "extensions", "JSON"), "KHR_lights_punctual", "JSON")
        lights_json = lights_json.get("lights", [])
        if not isinstance(lights_json, list):
            self.fail("KHR_lights_punctual lights is not a list")
        lights, cameras = [], []
        for n, node, world in instances:
            ext = self.obj(self.obj(node, "extensions", f"node {n}"), "KHR_lights_punctual", f"node {n}")
            if "light" not in ext and "camera" not in node:
                continue
            origin = tuple(float(x) for x in self.world(n, world)[:3, 3])
            forward, up = _unit(world[:3, :3] @ (0.0, 0.0, -1.0)), _unit(world[:3, :3] @ (0.0, 1.0, 0.0))
            if "light" in ext:
                li = ext["light"]
                if isinstance(li, bool) or not isinstance(li, int) or not 0 <= li < len(lights_json) or \
                        not isinstance(lights_json[li], dict):
                    self.fail(f"node {n} names light {_show(li)}, which does not exist")
                light, what = lights_json[li], f"light {li}"
                kind = light.get("type")
                if kind not in ("directional", "point", "spot"):
                    self.fail(f"{what} has type {_show(kind)}, not directional, point or spot")
                spot = self.obj(light, "spot", what)
                rng = self.num(light, "range", what, 0.0)
                lights.append(FileLight(
                    kind, str(light.get("name") or what), tuple(self.nums(light, "color", what, (1.0, 1.0, 1.0))),
                    self.num(light, "intensity", what, 1.0), origin, forward or (0.0, 0.0, -1.0),
                    rng if rng > 0 else None, math.degrees(self.num(spot, "innerConeAngle", what, 0.0)),
                    math.degrees(self.num(spot, "outerConeAngle", what, math.pi / 4))))
            if "camera" in node and forward and up:   # a camera under a singular matrix has no view: dropped
                cam = self.item("cameras", node["camera"], f"node {n}")
                what, kind = f"camera {node['camera']}", cam.get("type")
                if kind not in ("perspective", "orthographic"):
                    self.fail(f"{what} has type {_show(kind)}, not perspective or orthographic")
                spec = self.obj(cam, kind, what)
                near = self.num(spec, "znear", what, 0.01)
                far = self.num(spec, "zfar", what, 0.0)
                target = tuple(o + f for o, f in zip(origin, forward))
                common = {"name": str(cam.get("name") or what), "projection": kind, "position": origin,
                          "target": target, "up": up, "near": near if near > 0 else 0.01,   # ortho znear may be 0
                          "far": far if far > near else None}
                if kind == "perspective":
                    cameras.append(FileCamera(**common, fov_y=math.degrees(self.num(spec, "yfov", what, 0.8))))
                else:
                    cameras.append(FileCamera(**common, height=2 * abs(self.num(spec, "ymag", what, 1.0))))
        return lights, cameras


def _triangles(corners: np.ndarray, mode: int) -> np.ndarray:
    """(k, 3) int64 faces of a triangle list, strip or fan of corner indices (glTF 2.0 §3.7.2.1)."""
    if mode == 4:
        return corners[:len(corners) // 3 * 3].reshape(-1, 3)
    i = np.arange(max(len(corners) - 2, 0))
    if mode == 5:   # p_i = (v_i, v_{i+1+i%2}, v_{i+2-i%2}): every triangle keeps the strip's winding
        faces = np.stack([corners[i], corners[i + 1 + i % 2], corners[i + 2 - i % 2]], axis=1)
    else:           # fan: p_i = (v_{i+1}, v_{i+2}, v_0)
        faces = np.stack([corners[i + 1], corners[i + 2], np.full_like(i, corners[0] if len(corners) else 0)], axis=1)
    # Strips are joined by repeating indices; those zero-area triangles are no part of the surface.
    keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    return faces[keep].astype(np.int64)


def _flip(uv: np.ndarray, transform: tuple | None) -> np.ndarray:
    """(n, 2) glTF (u, v) → shaded (s, t) = (u', 1 − v'), with KHR_texture_transform applied first."""
    u, v = uv[:, 0], uv[:, 1]
    if transform is not None:
        ox, oy, theta, sx, sy = transform
        c, s = math.cos(theta), math.sin(theta)
        u, v = c * sx * u + s * sy * v + ox, -s * sx * u + c * sy * v + oy
    return np.stack([u, 1.0 - v], axis=1)


def _unit(v: np.ndarray) -> tuple[float, float, float] | None:
    length = float(np.linalg.norm(v))
    return tuple(float(x) / length for x in v) if np.isfinite(length) and length > 0 else None
