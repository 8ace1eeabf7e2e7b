"""The raw moderngl loop: the physical floor of shaded's GL path.

The bench scene drawn with the least a program can do: the same
tessellation (shaded's own `primitives.py`, loaded by path), one
hand-written Blinn-Phong program per pixel with the same spot-light
terms, a depth-only shadow pass into a `map_size`² depth texture when a
light casts shadows, and a readback into one reused buffer. No
validation, no caches, no feature derivation, no HTTP.

Only the scene kinds the bench scene uses are read: spheres and planes
with translate/rotate transforms, spot lights, one material colour each.

`lean=True` also leaves out the work shaded's renderer avoids on this
scene: the spheres' back faces are culled in the main pass, and the planes
(a ground with everything above it) are not drawn into the depth buffer.
"""
from __future__ import annotations

import importlib.util
import math
import sys

import numpy as np

from bench.common import ROOT

VERTEX = """
#version 410
uniform mat4 u_model;
uniform mat4 u_view_proj;
uniform mat4 u_light_proj;
in vec3 a_position;
in vec3 a_normal;
out vec3 v_position;
out vec3 v_normal;
out vec4 v_light;
void main() {
    vec4 world = u_model * vec4(a_position, 1.0);
    v_position = world.xyz;
    v_normal = mat3(u_model) * a_normal;
    v_light = u_light_proj * world;
    gl_Position = u_view_proj * world;
}
"""

FRAGMENT = """
#version 410
uniform vec3 u_light_pos;
uniform vec3 u_light_dir;
uniform vec3 u_cone;          // cos cutoff, cos inner, exponent
uniform vec3 u_ambient;
uniform vec3 u_kd;
uniform vec3 u_ks;
uniform float u_shininess;
#ifdef SHADOW
uniform sampler2DShadow u_shadow;
#endif
in vec3 v_position;
in vec3 v_normal;
in vec4 v_light;
out vec4 frag_color;
void main() {
    vec3 N = normalize(v_normal) * (gl_FrontFacing ? 1.0 : -1.0);
    vec3 V = normalize(-v_position);
    vec3 to_light = u_light_pos - v_position;
    vec3 L = normalize(to_light);
    float cos_beta = dot(u_light_dir, -L);
    float f_spot = cos_beta >= u_cone.x ? pow(cos_beta, u_cone.z) * smoothstep(u_cone.x, u_cone.y, cos_beta) : 0.0;
    float vis = 1.0;
#ifdef SHADOW
    vec3 sp = v_light.xyz / v_light.w * 0.5 + 0.5;
    vis = texture(u_shadow, vec3(sp.xy, sp.z - 0.0005));
#endif
    float ndl = dot(N, L);
    vec3 color = u_ambient;
    if (ndl > 0.0) {
        vec3 H = normalize(L + V);
        color += vis * f_spot * (u_kd * ndl + u_ks * pow(max(dot(N, H), 0.0), u_shininess));
    }
    frag_color = vec4(clamp(color, 0.0, 1.0), 1.0);
}
"""

DEPTH_VERTEX = """
#version 410
uniform mat4 u_model;
uniform mat4 u_light_proj;
in vec3 a_position;
void main() { gl_Position = u_light_proj * u_model * vec4(a_position, 1.0); }
"""

DEPTH_FRAGMENT = """
#version 410
void main() {}
"""


def _primitives():
    spec = importlib.util.spec_from_file_location("shaded_primitives", ROOT / "renderer/geometry/primitives.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod          # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


def rotation(deg) -> np.ndarray:
    """x, then y, then z rotation (degrees), (3, 3)."""
    ax, ay, az = (math.radians(a) for a in deg)
    rx = np.array([[1, 0, 0], [0, math.cos(ax), -math.sin(ax)], [0, math.sin(ax), math.cos(ax)]])
    ry = np.array([[math.cos(ay), 0, math.sin(ay)], [0, 1, 0], [-math.sin(ay), 0, math.cos(ay)]])
    rz = np.array([[math.cos(az), -math.sin(az), 0], [math.sin(az), math.cos(az), 0], [0, 0, 1]])
    return rz @ ry @ rx


def model_matrix(obj: dict) -> np.ndarray:
    t = obj.get("transform", {})
    m = np.eye(4)
    m[:3, :3] = rotation(t.get("rotate", (0, 0, 0))) * np.asarray(t.get("scale", (1, 1, 1)), dtype=np.float64)
    m[:3, 3] = t.get("translate", (0, 0, 0))
    return m


def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    f = target - eye
    f /= np.linalg.norm(f)
    if abs(np.dot(f, up / np.linalg.norm(up))) > 0.999:
        up = np.array([1.0, 0.0, 0.0])
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fov_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    f = 1.0 / math.tan(math.radians(fov_deg) / 2)
    return np.array([[f / aspect, 0, 0, 0], [0, f, 0, 0],
                     [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)], [0, 0, -1, 0]])


def _f32(m: np.ndarray) -> bytes:
    return np.ascontiguousarray(m.T, dtype=np.float32).tobytes()


def surface_for(obj: dict, prims):
    if obj["shape"] == "sphere":
        return prims.sphere(obj.get("radius", 1.0), obj.get("segments", 32), obj.get("rings", 16))
    if obj["shape"] == "plane":
        return prims.plane(obj.get("size", (2.0, 2.0)), obj.get("subdivisions", 1))
    raise ValueError(f"the floor loop draws spheres and planes, not {obj['shape']!r}")


class FloorLoop:
    """Renders `scene` (a bench-scene dict) again and again; `render(scene)` → uint8 (h, w, 3), bottom row first."""

    def __init__(self, scene: dict, backend: str = "egl", lean: bool = False):
        import moderngl

        self.mgl = moderngl
        self.lean = lean
        self.ctx = moderngl.create_context(standalone=True, backend=backend, require=410)
        self.ctx.enable(moderngl.DEPTH_TEST)
        prims = _primitives()
        self.w, self.h = scene["width"], scene["height"]
        self.shadow = any(l.get("cast_shadows") for l in scene["lights"]) and \
            scene.get("shadows", {}).get("technique", "map") != "none"
        defines = "#define SHADOW\n" if self.shadow else ""
        frag = FRAGMENT.replace("#version 410\n", "#version 410\n" + defines, 1)
        self.prog = self.ctx.program(vertex_shader=VERTEX, fragment_shader=frag)
        self.depth_prog = self.ctx.program(vertex_shader=DEPTH_VERTEX, fragment_shader=DEPTH_FRAGMENT)
        self.objects = []
        for obj in scene["objects"]:
            s = surface_for(obj, prims)
            vbo = self.ctx.buffer(np.ascontiguousarray(s.positions, dtype=np.float32).tobytes())
            nbo = self.ctx.buffer(np.ascontiguousarray(s.normals, dtype=np.float32).tobytes())
            ibo = self.ctx.buffer(np.ascontiguousarray(s.faces, dtype=np.uint32).tobytes())
            vao = self.ctx.vertex_array(self.prog, [(vbo, "3f", "a_position"), (nbo, "3f", "a_normal")],
                                        index_buffer=ibo, index_element_size=4)
            dvao = self.ctx.vertex_array(self.depth_prog, [(vbo, "3f", "a_position")],
                                         index_buffer=ibo, index_element_size=4)
            self.objects.append((vao, dvao, obj["shape"]))
        color = self.ctx.renderbuffer((self.w, self.h), 4)
        depth = self.ctx.depth_renderbuffer((self.w, self.h))
        self.fbo = self.ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
        if self.shadow:
            size = scene.get("shadows", {}).get("map_size", 2048)
            self.shadow_tex = self.ctx.depth_texture((size, size))
            self.shadow_tex.compare_func = "<="
            self.shadow_fbo = self.ctx.framebuffer(depth_attachment=self.shadow_tex)
        self.pixels = np.empty((self.h, self.w, 3), dtype=np.uint8)   # the reused readback buffer

    def render(self, scene: dict) -> np.ndarray:
        ctx, mgl = self.ctx, self.mgl
        cam = scene["camera"]
        eye = np.asarray(cam["position"], dtype=np.float64)
        view = look_at(eye, cam["target"], cam.get("up", (0, 1, 0)))
        proj = perspective(cam.get("fov", 45), self.w / self.h, cam.get("near", 0.1), cam.get("far", 100))
        light = scene["lights"][0]
        lp = np.asarray(light["position"], dtype=np.float64)
        ld = np.asarray(light["direction"], dtype=np.float64)
        ld /= np.linalg.norm(ld)
        cutoff = light.get("cutoff", 45.0)
        light_proj = perspective(2 * cutoff, 1.0, 0.5, 30.0) @ look_at(lp, lp + ld)
        models = [model_matrix(o) for o in scene["objects"]]
        if self.shadow:
            self.shadow_fbo.use()
            self.shadow_fbo.clear(depth=1.0)
            for (vao, dvao, shape), m in zip(self.objects, models):
                if self.lean and shape == "plane":
                    continue
                self.depth_prog["u_model"].write(_f32(m))
                self.depth_prog["u_light_proj"].write(_f32(light_proj))
                dvao.render(mgl.TRIANGLES)
            self.shadow_tex.use(0)
            self.prog["u_shadow"].value = 0
        self.fbo.use()
        bg = scene.get("background", (0, 0, 0))
        self.fbo.clear(*bg, 1.0, depth=1.0)
        p = self.prog
        # The floor works in world space relative to the eye, as shaded does.
        p["u_light_pos"].value = tuple(lp - eye)
        p["u_light_dir"].value = tuple(ld)
        pen = light.get("penumbra", 0.0)
        p["u_cone"].value = (math.cos(math.radians(cutoff)), math.cos(math.radians(cutoff * (1 - pen))),
                             light.get("exponent", 0.0))
        cam_shift = np.eye(4)
        cam_shift[:3, 3] = -eye
        p["u_view_proj"].write(_f32(proj @ view @ np.linalg.inv(cam_shift)))
        if self.shadow:
            p["u_light_proj"].write(_f32(light_proj @ np.linalg.inv(cam_shift)))
        for (vao, _, shape), m, obj in zip(self.objects, models, scene["objects"]):
            if self.lean:
                (ctx.enable if shape == "sphere" else ctx.disable)(mgl.CULL_FACE)
            mat = obj.get("material", {})
            c = np.asarray(mat.get("color", (1, 1, 1)), dtype=np.float64)
            p["u_model"].write(_f32(cam_shift @ m))
            p["u_ambient"].value = tuple(c * mat.get("ambient", 1.0) * scene.get("ambient", 0.2))
            p["u_kd"].value = tuple(c * mat.get("diffuse", 1.0))
            p["u_ks"].value = (mat.get("specular", 0.0),) * 3
            p["u_shininess"].value = mat.get("shininess", 1.0)
            vao.render(mgl.TRIANGLES)
        self.fbo.read_into(self.pixels, components=3, alignment=1)
        return self.pixels

    def release(self) -> None:
        self.ctx.release()
