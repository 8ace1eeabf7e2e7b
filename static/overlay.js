// Where the lights are, drawn over the image: an SVG laid on the view whose user units are the
// image's pixels (viewBox 0 0 width height), filled from the scene's camera with the renderer's
// projection (geometry.projector: renderer/camera_setup.py's basis, vertical fov, aspect = width /
// height). A point light is a ringed dot at its projected position; a spot is the same dot with its
// cone (its rim where the cone meets the floor its axis meets, the lit ellipse's edge, or else
// across the axis at the camera target's distance; and the outline from the apex); a directional light is a sun glyph at the edge it shines from with an
// arrow along its projected direction. A light outside the image is a triangle at the edge
// pointing towards it; one behind the eye is left out.
import { add, cross, dot, mul, norm, planeOf, projector, sub } from "./geometry.js";
import { DEFAULT_LIGHT } from "./shadows.js";

const SVG = "http://www.w3.org/2000/svg";
const RIM_POINTS = 48;
const MAX_DRAWN_CUTOFF = 80;   // degrees: a wider cone's rim runs off towards infinity

const num3 = (v) => (Array.isArray(v) && v.length === 3 && v.every((x) => x !== null && x !== "" && Number.isFinite(Number(x))) ? v.map(Number) : null);
const size = (v) => (Number.isInteger(v) && v > 0 ? v : 512);

function node(tag, attrs = {}, ...children) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) if (v != null) e.setAttribute(k, String(v));
  for (const c of children) if (c) e.append(c);
  return e;
}
const pts = (list) => list.map(([x, y]) => `${x.toFixed(2)},${y.toFixed(2)}`).join(" ");

// Convex hull of 2-D points (monotone chain), counter-clockwise.
function hull(points) {
  const p = [...points].sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  if (p.length < 3) return p;
  const turn = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const half = (list) => {
    const out = [];
    for (const q of list) { while (out.length >= 2 && turn(out[out.length - 2], out[out.length - 1], q) <= 0) out.pop(); out.push(q); }
    out.pop();
    return out;
  };
  return [...half(p), ...half(p.reverse())];
}

// The plane a spot's axis meets first in front of the light (a plane object: the floor), or null.
function floorHit(scene, pos, dir) {
  let best = null;
  for (const o of Array.isArray(scene.objects) ? scene.objects : []) {
    if (!o || o.shape !== "plane") continue;
    const plane = planeOf(o);
    const d = dot(dir, plane.normal);
    if (Math.abs(d) < 1e-9) continue;
    const t = dot(sub(plane.point, pos), plane.normal) / d;
    if (t > 1e-6 && (!best || t < best.t)) best = { t, plane };
  }
  return best;
}

// The rim of a spot's cone, RIM_POINTS world points: where its edge rays meet the floor its axis
// meets (the lit ellipse's edge), else a circle across the axis at the camera target's distance.
function coneRim(scene, pos, d, cutoff) {
  let a = cross(d, [0, 1, 0]);
  if (Math.hypot(...a) < 1e-6) a = cross(d, [1, 0, 0]);
  a = norm(a);
  const b = cross(d, a);
  const [c, s] = [Math.cos((cutoff * Math.PI) / 180), Math.sin((cutoff * Math.PI) / 180)];
  const rays = [];
  for (let k = 0; k < RIM_POINTS; k++) {
    const t = (2 * Math.PI * k) / RIM_POINTS;
    rays.push(add(mul(d, c), add(mul(a, s * Math.cos(t)), mul(b, s * Math.sin(t)))));
  }
  const c0 = scene.camera || {};
  const len = Math.max(1, Math.hypot(...sub(num3(c0.target) || [0, 0, 0], pos)));
  const hit = floorHit(scene, pos, d);
  // Each edge ray to the floor its axis meets (the lit ellipse's edge) where it reaches it; a ray that
  // passes the floor's horizon (a wide cone) stops at the camera target's distance, so that the
  // outline stays drawn at every cutoff.
  const ts = rays.map((r) => {
    if (!hit) return len / c;
    const dn = dot(r, hit.plane.normal);
    const t = dn ? dot(sub(hit.plane.point, pos), hit.plane.normal) / dn : -1;
    return t > 1e-6 && t < 4 * len ? t : len;
  });
  return { rim: rays.map((r, k) => add(pos, mul(r, ts[k]))), rays, ts, centre: add(pos, mul(d, hit ? hit.t : len)) };
}

// The rim's points on the image: a point behind the eye is walked back along its ray towards the
// light until it projects (or dropped when even the light is behind the eye).
function projectRim(world, pos, project) {
  return world.rim.map((p, k) => {
    let t = world.ts[k];
    for (let n = 0; n < 24; n++) {
      const at = project(n === 0 ? p : add(pos, mul(world.rays[k], t)));
      if (at) return at;
      t /= 2;
    }
    return null;
  }).filter(Boolean);
}

// One mark per light the scene has (the default key light where `lights` is absent), in image
// pixels: {i, type, name, at: [x, y] | null (behind the eye), inside, cone?} for a point light or
// a spot, {i, type, name, sun: {at, dir, along}} for a directional one.
export function lightMarks(scene) {
  const w = size(scene.width), h = size(scene.height);
  const project = projector(scene);
  const lights = Array.isArray(scene.lights) ? scene.lights : [DEFAULT_LIGHT];
  const out = [];
  lights.forEach((l, i) => {
    if (!l || typeof l !== "object") return;
    const name = `L${i + 1}`;
    if (l.type === "point" || l.type === "spot") {
      const pos = num3(l.position);
      if (!pos) return;
      const at = project(pos);
      const mark = { i, type: l.type, name, at, inside: !!at && at[0] >= 0 && at[0] <= w && at[1] >= 0 && at[1] <= h };
      if (l.type === "spot") {
        const dir = num3(l.direction);
        if (dir && Math.hypot(...dir) > 0) {
          const d = norm(dir);
          const cutoff = Math.min(MAX_DRAWN_CUTOFF, Math.max(0.1, Number.isFinite(Number(l.cutoff)) ? Number(l.cutoff) : 30));
          const world = coneRim(scene, pos, d, cutoff);
          const rim = projectRim(world, pos, project);
          if (rim.length >= 3) mark.cone = { rim, outline: at ? hull([at, ...rim]) : null, axisEnd: project(world.centre) };
        }
      }
      out.push(mark);
    } else if (l.type === "directional") {
      const dir = num3(l.direction);
      if (!dir || Math.hypot(...dir) === 0) return;
      const c = scene.camera || {};
      const target = num3(c.target) || [0, 0, 0];
      const eye = num3(c.position) || [0, 0, 5];
      const reach = 0.25 * Math.max(1e-3, Math.hypot(...sub(target, eye)));
      const p0 = project(target), p1 = project(add(target, mul(norm(dir), reach)));
      out.push({ i, type: "directional", name, sun: sunPlace(w, h, p0, p1) });
    }
  });
  return out;
}

// Where the sun glyph of a directional light sits: at the edge its light comes from, the arrow
// along the projected direction; a light along the view (no direction on the image) at the top.
function sunPlace(w, h, p0, p1) {
  const c = [w / 2, h / 2];
  let v = p0 && p1 ? [p1[0] - p0[0], p1[1] - p0[1]] : [0, 0];
  const len = Math.hypot(...v);
  const along = len > 1e-3 * Math.min(w, h);
  v = along ? [v[0] / len, v[1] / len] : [0, 1];
  const k = 0.4 * Math.min(w, h);
  const at = [c[0] - v[0] * k, c[1] - v[1] * k];
  return { at, dir: v, along };
}

export class Overlay {
  // stage: the element holding the image; toggle: the checkbox that shows or hides the marks.
  constructor(stage, toggle) {
    this.svg = node("svg", { class: "overlay", "aria-hidden": "true", preserveAspectRatio: "none", id: "overlay" });
    stage.append(this.svg);
    this.stage = stage;
    this.toggle = toggle;
    this.scene = null;
    toggle.addEventListener("change", () => this.draw(this.scene));
  }

  draw(scene) {
    this.scene = scene;
    const svg = this.svg;
    svg.replaceChildren();
    const on = this.toggle.checked;
    svg.style.display = on ? "" : "none";
    if (!scene || !on) return;
    const w = size(scene.width), h = size(scene.height);
    svg.setAttribute("viewBox", `0 0 ${w} ${h}`);
    // Glyph sizes in the page's pixels, whatever size the image is shown at: image pixels per CSS pixel.
    // (Marks that grew with the image covered the objects they point at.)
    const shown = this.stage.clientWidth;
    const u = shown > 0 ? w / shown : 1;
    for (const m of lightMarks(scene)) {
      const g = node("g", { class: `light ${m.type}`, "data-light": m.i });
      if (m.cone) {
        if (m.cone.outline) g.append(node("polygon", { class: "cone", points: pts(m.cone.outline) }));
        g.append(node("polygon", { class: "rim", points: pts(m.cone.rim) }));
        if (m.at && m.cone.axisEnd) g.append(node("line", { class: "axis", x1: m.at[0], y1: m.at[1], x2: m.cone.axisEnd[0], y2: m.cone.axisEnd[1] }));
      }
      if (m.sun) {
        const { at, dir, along } = m.sun;
        const r = 9 * u;
        const rays = [];
        for (let k = 0; k < 8; k++) {
          const t = (k * Math.PI) / 4;
          rays.push(node("line", { class: "ray", x1: at[0] + Math.cos(t) * r * 1.35, y1: at[1] + Math.sin(t) * r * 1.35,
            x2: at[0] + Math.cos(t) * r * 1.9, y2: at[1] + Math.sin(t) * r * 1.9 }));
        }
        g.append(node("circle", { class: "sun", cx: at[0], cy: at[1], r }), ...rays);
        if (along) {
          const tip = [at[0] + dir[0] * 60 * u, at[1] + dir[1] * 60 * u];
          const side = [-dir[1], dir[0]];
          const base = [tip[0] - dir[0] * 9 * u, tip[1] - dir[1] * 9 * u];
          g.append(node("line", { class: "arrow", x1: at[0] + dir[0] * r * 2.1, y1: at[1] + dir[1] * r * 2.1, x2: base[0], y2: base[1] }),
            node("polygon", { class: "head", points: pts([tip, [base[0] + side[0] * 5 * u, base[1] + side[1] * 5 * u], [base[0] - side[0] * 5 * u, base[1] - side[1] * 5 * u]]) }));
        }
        g.append(node("text", { x: at[0] + 14 * u, y: at[1] - 12 * u, "font-size": 12 * u }, `${m.name} directional`));
      } else if (m.at && m.inside) {
        g.append(node("circle", { class: "halo", cx: m.at[0], cy: m.at[1], r: 8 * u }),
          node("circle", { class: "marker", cx: m.at[0], cy: m.at[1], r: 3.5 * u, "data-x": m.at[0], "data-y": m.at[1] }),
          node("text", { x: m.at[0] + 11 * u, y: m.at[1] - 8 * u, "font-size": 12 * u }, `${m.name} ${m.type}`));
      } else if (m.at) {
        // Off the image: a triangle at the nearest edge, pointing out towards the light.
        const c = [w / 2, h / 2];
        const v = norm([m.at[0] - c[0], m.at[1] - c[1], 0]);
        const k = Math.min(v[0] ? (w / 2 - 10 * u) / Math.abs(v[0]) : Infinity, v[1] ? (h / 2 - 10 * u) / Math.abs(v[1]) : Infinity);
        const tip = [c[0] + v[0] * k, c[1] + v[1] * k];
        const base = [tip[0] - v[0] * 12 * u, tip[1] - v[1] * 12 * u];
        g.append(node("polygon", { class: "edge", points: pts([tip, [base[0] - v[1] * 6 * u, base[1] + v[0] * 6 * u], [base[0] + v[1] * 6 * u, base[1] - v[0] * 6 * u]]) }),
          node("text", { x: Math.min(w - 70 * u, Math.max(4 * u, base[0] - v[0] * 14 * u - 20 * u)), y: Math.min(h - 4 * u, Math.max(14 * u, base[1] - v[1] * 14 * u + 4 * u)), "font-size": 12 * u }, `${m.name} ${m.type}`));
      }
      svg.append(g);
    }
  }
}
