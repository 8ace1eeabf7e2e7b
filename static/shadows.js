// The Shadows group: one "Shadows on" switch that makes the lights cast, a line saying which lights
// do, and notes for the cases where a technique is set but nothing can show a shadow (no light
// casts, the planar receiver plane meets no surface, a light below that plane).
import { getPath } from "./paths.js";
import { el, section } from "./dom.js";
import { dot, norm, planeOf, sub } from "./geometry.js";

// The light the format uses when `lights` is absent (scene-spec: "one key light").
export const DEFAULT_LIGHT = { type: "directional", direction: [1, -1, -1] };

const lightName = (l, i) => `Light ${i + 1}${l && l.type ? ` (${l.type})` : ""}`;

// Which lights cast, and whether shadows are on (a technique other than none and a casting light).
export function shadowState(scene) {
  const technique = getPath(scene, "shadows.technique") ?? "map";
  const lights = Array.isArray(scene.lights) ? scene.lights : null;
  const casting = (lights || []).map((l, i) => [l, i]).filter(([l]) => l && l.cast_shadows === true);
  const count = lights ? lights.length : 1;
  return { technique, lights, casting, count, on: technique !== "none" && casting.length > 0,
    mixed: casting.length > 0 && casting.length < count };
}

// Shadows on: every light casts (the default key light written out first) and a technique other
// than none; off: no light casts.
export function setShadows(scene, on) {
  if (on) {
    if (!Array.isArray(scene.lights)) scene.lights = [structuredClone(DEFAULT_LIGHT)];
    for (const l of scene.lights) if (l && typeof l === "object") l.cast_shadows = true;
    if (getPath(scene, "shadows.technique") === "none") delete scene.shadows.technique;
  } else if (Array.isArray(scene.lights)) {
    for (const l of scene.lights) if (l && typeof l === "object") delete l.cast_shadows;
  }
}

const fmt = (x) => String(Math.round(x * 1000) / 1000).replace("-", "−");
const vec = (v) => `(${v.map(fmt).join(", ")})`;

// "y = −1" for an axis-aligned plane, else its point and normal.
export function planeWords({ point, normal }) {
  const axis = [0, 1, 2].find((i) => Math.abs(Math.abs(normal[i]) - 1) < 1e-6);
  return axis == null ? `the plane through ${vec(point)} with normal ${vec(normal)}` : `${"xyz"[axis]} = ${fmt(point[axis])}`;
}

const num3 = (v, def) => (Array.isArray(v) && v.length === 3 && v.every((x) => Number.isFinite(Number(x))) ? v.map(Number) : def);

// The receiver plane of technique planar, normal unit length: the scene's own when it names one, else
// the ground the service chooses (renderer/scene/shadows.py, ground_plane): the lowest plane object
// whose normal lies within 60° of +y, else y = 0.
export function receiverPlane(scene) {
  const own = getPath(scene, "shadows.plane");
  if (own && typeof own === "object") {
    return { point: num3(own.point, [0, 0, 0]), normal: norm(num3(own.normal, [0, 1, 0])) };
  }
  return groundPlane(scene) || { point: [0, 0, 0], normal: [0, 1, 0] };
}
export function groundPlane(scene) {
  let best = null;
  for (const o of Array.isArray(scene.objects) ? scene.objects : []) {
    if (!o || o.shape !== "plane") continue;
    const p = planeOf(o);
    if (p.normal[1] >= 0.5 && (!best || p.point[1] < best.point[1])) best = p;
  }
  return best;
}

// The plane objects that receive shadows, with their world planes.
function floors(scene) {
  return (Array.isArray(scene.objects) ? scene.objects : []).map((o, i) => [o, i])
    .filter(([o]) => o && o.shape === "plane" && o.receive_shadows !== false).map(([o, i]) => ({ i, plane: planeOf(o) }));
}
const onPlane = (a, b) => Math.abs(dot(a.normal, b.normal)) > 0.9999 && Math.abs(dot(sub(a.point, b.point), b.normal)) < 1e-4;

// Notes for the scene: [{level: "warn" | "info", text, action?: {label, run(scene)}}].
export function shadowNotes(scene) {
  const st = shadowState(scene);
  const out = [];
  if (st.technique === "none") {
    if (st.casting.length) out.push({ level: "info", text: "Technique none: no shadows are drawn, although a light casts." });
    return out;
  }
  if (!st.casting.length) {
    out.push({ level: "info", text: "No light casts shadows, so the technique has nothing to draw: switch “Shadows on”, or tick a light's “Casts shadows”." });
    return out;
  }
  if (st.technique !== "planar") return out;
  const plane = receiverPlane(scene);
  const fl = floors(scene);
  const own = getPath(scene, "shadows.plane");
  const ground = fl.find((f) => onPlane(f.plane, plane));
  if (!(own && typeof own === "object") && ground) {
    out.push({ level: "info", text: `Planar shadows fall on the scene's ground, Object ${ground.i + 1} (plane) at ${planeWords(plane)}: the receiver plane when shadows.plane is not given.` });
  }
  if (!fl.some((f) => onPlane(f.plane, plane))) {
    if (fl.length) {
      const f = fl[0];
      out.push({ level: "warn",
        text: `Planar shadows are drawn on the receiver plane ${planeWords(plane)} only, and no surface lies there: Object ${f.i + 1} (plane) is at ${planeWords(f.plane)}. No shadow shows.`,
        action: { label: `Put the receiver plane on Object ${f.i + 1} (${planeWords(f.plane)})`,
          run: (s) => { s.shadows = s.shadows && typeof s.shadows === "object" ? s.shadows : {};
            s.shadows.plane = { point: f.plane.point.map((x) => Math.round(x * 1e6) / 1e6), normal: f.plane.normal.map((x) => Math.round(x * 1e6) / 1e6) }; } } });
    } else out.push({ level: "warn", text: `Planar shadows are drawn on the receiver plane ${planeWords(plane)} only, and no plane object lies there: add a floor there, or move the receiver plane.` });
  }
  for (const [l, i] of st.casting) {
    const below = l.type === "directional" ? dot(num3(l.direction, [0, -1, 0]), plane.normal) >= 0
      : Array.isArray(l.position) && dot(sub(num3(l.position, [0, 0, 0]), plane.point), plane.normal) <= 0;
    if (below) out.push({ level: "warn", text: `${lightName(l, i)} is at or below the receiver plane: it casts no planar shadow.` });
  }
  return out;
}

// The group itself: the switch and its notes above the technique's fields.
export function shadowSection(form, fields) {
  const on = el("input", { type: "checkbox", id: "shadows-on" });
  const cast = el("p", { class: "note", id: "shadows-cast", "aria-live": "polite" });
  const notes = el("div", { class: "notes", id: "shadow-notes", "aria-live": "polite" });
  on.addEventListener("change", () => {
    setShadows(form.getScene(), on.checked);
    form.onStructure();
  });
  const head = el("div", { class: "row kind-bool switch", "data-path": "shadows.on" },
    el("span", { class: "check" }, on, el("label", { for: on.id }, "Shadows on")), cast);
  const rows = fields.map((d) => form.field("shadows", d));
  const refresh = () => {
    const s = form.getScene();
    const st = shadowState(s);
    on.checked = st.on;
    on.indeterminate = st.on && st.mixed;
    cast.textContent = st.casting.length
      ? `Cast by ${st.casting.map(([l, i]) => lightName(l, i)).join(", ")}${st.mixed ? "; the other lights cast none" : ""}.`
      : st.lights && st.lights.length === 0 ? "The scene has no lights." : "";
    notes.replaceChildren(...shadowNotes(s).map((n) => el("p", { class: `note-${n.level}` },
      n.text, n.action ? el("button", { type: "button", class: "small", onclick: () => { n.action.run(form.getScene()); form.onStructure(); } }, n.action.label) : null)));
  };
  return { section: section("Shadows", "shadows", [head, notes, ...rows]), refresh };
}
