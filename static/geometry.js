// Scene geometry the page needs on its own side: vectors, the object transform M = T·R·S, the
// camera's projection onto the image, objects' bounding boxes and the world plane of a plane object.
// The conventions are the scene format's (/work/shared/scene-spec.md, renderer/camera_setup.py):
// rotate about x, then y, then z (R = R_z·R_y·R_x); perspective fov is vertical; aspect = width / height.

export const sub = (a, b) => a.map((x, i) => x - b[i]);
export const add = (a, b) => a.map((x, i) => x + b[i]);
export const mul = (a, k) => a.map((x) => x * k);
export const dot = (a, b) => a.reduce((s, x, i) => s + x * b[i], 0);
export const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const norm = (a) => { const l = Math.hypot(...a) || 1; return a.map((x) => x / l); };

const num3 = (v, def) => (Array.isArray(v) && v.length === 3 && v.every((x) => Number.isFinite(Number(x))) ? v.map(Number) : def);
const scale3 = (s) => (Array.isArray(s) ? num3(s, [1, 1, 1]) : Number.isFinite(Number(s)) && s !== null && s !== "" ? [Number(s), Number(s), Number(s)] : [1, 1, 1]);

// 3×4 row-major [R·S | T] of an object's `transform` (or its `matrix`), acting on column vectors.
export function modelMatrix(transform) {
  const t = transform && typeof transform === "object" ? transform : {};
  if (Array.isArray(t.matrix) && t.matrix.length === 16) {
    const m = t.matrix.map(Number);
    return [m.slice(0, 4), m.slice(4, 8), m.slice(8, 12)];
  }
  const [rx, ry, rz] = num3(t.rotate, [0, 0, 0]).map((a) => (a * Math.PI) / 180);
  const [sx, sy, sz] = scale3(t.scale);
  const [tx, ty, tz] = num3(t.translate, [0, 0, 0]);
  const X = [[1, 0, 0], [0, Math.cos(rx), -Math.sin(rx)], [0, Math.sin(rx), Math.cos(rx)]];
  const Y = [[Math.cos(ry), 0, Math.sin(ry)], [0, 1, 0], [-Math.sin(ry), 0, Math.cos(ry)]];
  const Z = [[Math.cos(rz), -Math.sin(rz), 0], [Math.sin(rz), Math.cos(rz), 0], [0, 0, 1]];
  const mm = (A, B) => A.map((row) => B[0].map((_, j) => row.reduce((s, a, k) => s + a * B[k][j], 0)));
  const R = mm(Z, mm(Y, X));
  return R.map((row, i) => [row[0] * sx, row[1] * sy, row[2] * sz, [tx, ty, tz][i]]);
}
export const apply = (m, p) => m.map((row) => row[0] * p[0] + row[1] * p[1] + row[2] * p[2] + row[3]);
export const applyDir = (m, v) => m.map((row) => row[0] * v[0] + row[1] * v[1] + row[2] * v[2]);

const n = (x, def) => (Number.isFinite(Number(x)) && x !== null && x !== "" ? Number(x) : def);

// Object-space bounding box [[x0, y0, z0], [x1, y1, z1]] of a shape with its parameters and the
// format's defaults; null for a mesh given as a file (its extent is not known here).
export function objectBox(o) {
  const r = n(o.radius, 1), h = n(o.height, 2);
  switch (o.shape) {
    case "sphere": return [[-r, -r, -r], [r, r, r]];
    case "box": { const s = num3(o.size, [1, 1, 1]).map((x) => x / 2); return [mul(s, -1), s]; }
    case "plane": { const s = Array.isArray(o.size) ? o.size.map(Number) : [10, 10]; return [[-s[0] / 2, 0, -s[1] / 2], [s[0] / 2, 0, s[1] / 2]]; }
    case "cylinder": case "cone": return [[-r, -h / 2, -r], [r, h / 2, r]];
    case "torus": { const t = n(o.tube, 0.25); return [[-r - t, -t, -r - t], [r + t, t, r + t]]; }
    case "mesh": {
      if (!Array.isArray(o.vertices) || !o.vertices.length) return null;
      const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
      for (const v of o.vertices) for (let i = 0; i < 3; i++) { lo[i] = Math.min(lo[i], Number(v[i])); hi[i] = Math.max(hi[i], Number(v[i])); }
      return [lo, hi];
    }
    default: return null;
  }
}

// The eight world-space corners of an object's box, or null.
export function worldCorners(o) {
  const box = objectBox(o);
  if (!box) return null;
  const m = modelMatrix(o.transform);
  const out = [];
  for (const x of [box[0][0], box[1][0]]) for (const y of [box[0][1], box[1][1]]) for (const z of [box[0][2], box[1][2]]) out.push(apply(m, [x, y, z]));
  return out;
}

// The world plane {point, normal (unit)} a plane object lies in.
export function planeOf(o) {
  const m = modelMatrix(o.transform);
  const inv = invert3(m.map((row) => row.slice(0, 3)));
  // Normals transform by the inverse transpose.
  const normal = inv ? norm(inv[1]) : [0, 1, 0];
  return { point: apply(m, [0, 0, 0]), normal };
}
function invert3(a) {
  const [[a0, a1, a2], [b0, b1, b2], [c0, c1, c2]] = a;
  const det = a0 * (b1 * c2 - b2 * c1) - a1 * (b0 * c2 - b2 * c0) + a2 * (b0 * c1 - b1 * c0);
  if (!det) return null;
  const k = 1 / det;
  return [[(b1 * c2 - b2 * c1) * k, (a2 * c1 - a1 * c2) * k, (a1 * b2 - a2 * b1) * k],
    [(b2 * c0 - b0 * c2) * k, (a0 * c2 - a2 * c0) * k, (a2 * b0 - a0 * b2) * k],
    [(b0 * c1 - b1 * c0) * k, (a1 * c0 - a0 * c1) * k, (a0 * b1 - a1 * b0) * k]];
}

// The camera with the format's defaults: eye, target, up and the projection's parameters.
export function cameraOf(scene) {
  const c = scene && scene.camera && typeof scene.camera === "object" ? scene.camera : {};
  return { position: num3(c.position, [0, 0, 5]), target: num3(c.target, [0, 0, 0]), up: num3(c.up, [0, 1, 0]),
    ortho: c.projection === "orthographic", fov: n(c.fov, 45), height: n(c.height, 2) };
}

// A projector world point → [column, row] in image pixels of a width × height image (row 0 at the
// top), or null for a point behind a perspective eye.
export function projector(scene) {
  const cam = cameraOf(scene);
  const w = n(scene.width, 512), h = n(scene.height, 512), aspect = w / h;
  const f = norm(sub(cam.target, cam.position));
  let r = [0, 0, 0];
  for (const up of [cam.up, [0, 0, 1], [1, 0, 0]]) { r = cross(f, norm(up)); if (Math.hypot(...r) > 1e-6) break; }
  r = norm(r);
  const u = cross(r, f);
  const t = 1 / Math.tan(((cam.fov * Math.PI) / 180) / 2);
  return (p) => {
    const d = sub(p, cam.position);
    const x = dot(d, r), y = dot(d, u), z = dot(d, f);
    let nx, ny;
    if (cam.ortho) { nx = (2 * x) / (cam.height * aspect); ny = (2 * y) / cam.height; }
    else { if (z <= 1e-6) return null; nx = (t * x) / (aspect * z); ny = (t * y) / z; }
    return [((nx + 1) / 2) * w, ((1 - ny) / 2) * h];
  };
}
