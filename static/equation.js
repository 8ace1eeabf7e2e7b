// The lighting equation (docs/lighting.md, Hill ch. 8) in the lecture's notation, written out with
// the scene's current values: the material's coefficients and each light's intensities from the
// controls, the dot products left as symbols (a pixel's explanation, static/explain.js, fills them
// in). The formatting helpers here are the explanation's too, so both read alike.
import { el } from "./dom.js";
import { getPath } from "./paths.js";
import { SCENE, MATERIAL, LIGHT_COMMON, LIGHT_TYPES, SHADOWS } from "./fields.js";

// The controls' defaults: what the server assumes for a field the scene leaves out.
export const fieldDefault = (list, key) => list.find((f) => f.key === key).def;
const def = fieldDefault;
const triple = (v, fallback) => {
  const x = v === undefined || v === null ? fallback : v;
  return Array.isArray(x) ? x.map(Number) : [Number(x), Number(x), Number(x)];
};

// ---------- formatting ----------
// A number with three decimals, tiny ones in exponent form ("1.5e-13"), never "-0".
export function num(x) {
  if (x === null || x === undefined || Number.isNaN(Number(x))) return "–";
  const v = Number(x);
  if (v === 0 || Math.abs(v) >= 1e-3) { const s = String(Number(v.toFixed(3))); return s === "-0" ? "0" : s; }
  return v.toExponential(1);
}
// An RGB triple, "(0.68, 0.24, 0.16)", or one number where the three agree (grey).
export function rgb(v) {
  if (!Array.isArray(v)) return num(v);
  const s = v.map(num);
  return s.every((x) => x === s[0]) ? s[0] : `(${s.join(", ")})`;
}
// A symbol in the lecture's notation: sym("k", "d") is k with subscript d, sym("f", "att", 1) f_att,1.
export function sym(base, sub, light) {
  const subs = [sub, light].filter((x) => x !== undefined && x !== null && x !== "").join(",");
  return el("var", {}, base, subs ? el("sub", {}, subs) : null);
}
// The specular dot product of the scene's model, "R·V" or "N·H", with the light's index.
export const specDot = (lighting, i) => (lighting === "blinn_phong"
  ? ["N·", sym("H", null, i)] : [sym("R", null, i), "·V"]);
export const lineOf = (...parts) => el("div", { class: "eq-line" }, ...parts);
// A value the tests and screen readers can find by name: <span data-q="n_dot_l">0.797</span>.
export const q = (name, text) => el("span", { class: "eq-num", "data-q": name }, text);

// ---------- the scene's values ----------
// k_a, k_d, k_s, k, emission and the texture mode of object `i`, as the server derives them
// (renderer/scene/material.py: a single number for k_a or k_d multiplies C; k_s never does).
export function coefficients(scene, i) {
  const o = (Array.isArray(scene.objects) && scene.objects[i]) || {};
  const m = (o && typeof o.material === "object" && o.material) || {};
  const C = triple(m.color, def(MATERIAL, "color"));
  const scaled = (key) => {
    const v = m[key] ?? def(MATERIAL, key);
    return { given: v, value: Array.isArray(v) ? v.map(Number) : C.map((c) => c * Number(v)), byC: !Array.isArray(v) };
  };
  return {
    C, k_a: scaled("ambient"), k_d: scaled("diffuse"), k_s: triple(m.specular, def(MATERIAL, "specular")),
    k: Number(m.shininess ?? def(MATERIAL, "shininess")), emission: triple(m.emission, def(MATERIAL, "emission")),
    texture: o.texture && typeof o.texture === "object" ? o.texture.mode || "modulate" : null,
  };
}

// Per light: its type, I_d = colour × intensity, I_s = specular (or colour) × intensity, A, the
// attenuation [c, l, q], the spot's cutoff and ε, and whether it casts shadows.
export function lightValues(scene) {
  const lights = Array.isArray(scene.lights) ? scene.lights : [];
  return lights.map((l) => {
    l = l && typeof l === "object" ? l : {};
    const type = l.type || "point";
    const own = (key) => (LIGHT_TYPES[type] || []).find((f) => f.key === key);
    const color = triple(l.color, def(LIGHT_COMMON, "color"));
    const k = Number(l.intensity ?? def(LIGHT_COMMON, "intensity"));
    const spec = l.specular == null ? color : triple(l.specular);
    return {
      type, I_d: color.map((c) => c * k), I_s: spec.map((c) => c * k), A: triple(l.ambient, def(LIGHT_COMMON, "ambient")),
      att: type === "directional" ? null : (Array.isArray(l.attenuation) ? l.attenuation : own("attenuation").def).map(Number),
      cutoff: type === "spot" ? Number(l.cutoff ?? own("cutoff").def) : null,
      exponent: type === "spot" ? Number(l.exponent ?? own("exponent").def) : null,
      casts: Boolean(l.cast_shadows ?? def(LIGHT_COMMON, "cast_shadows")),
    };
  });
}
export const globalAmbient = (scene) => triple(scene.ambient, def(SCENE, "ambient"));
export const lightingModel = (scene) => scene.lighting || def(SCENE, "lighting");
const mul = (a, b) => a.map((x, j) => x * b[j]);
// Whether light `l` (of lightValues) can shadow anything: it casts and a technique is on.
const castsShadow = (scene, l) => l.casts && (getPath(scene, "shadows.technique") ?? def(SHADOWS, "technique")) !== "none";

// f_att's formula with the light's c, l, q: "1" when c = 1 and l = q = 0, else 1/(c + l·d + q·d²)
// with d substituted where it is known.
export const trivialAttenuation = ([c, l, qq]) => c === 1 && l === 0 && qq === 0;
export function attenuationText(att, d) {
  if (!att) return "1 (directional)";
  if (trivialAttenuation(att)) return "1 (c = 1, l = q = 0)";
  const [c, l, qq] = att;
  const dd = d == null ? "d" : num(d);
  return `1 / (${num(c)} + ${num(l)}·${dd} + ${num(qq)}·${dd}²)`;
}

// ---------- the panel ----------
// The general equation, one line.
export function generalEquation(lighting) {
  const i = "i";
  return lineOf(sym("I"), " = ", sym("I", "e"), " + ", sym("k", "a"), " ⊙ ", sym("I", "a"), " + Σ", el("sub", {}, "i"), " [ ",
    sym("k", "a"), " ⊙ ", sym("A", null, i), " + ", sym("vis", null, i), " · ", sym("f", "att", i), " · ", sym("f", "spot", i),
    " · ( ", sym("k", "d"), " ⊙ ", sym("I", "d", i), " · max(N·", sym("L", null, i), ", 0) + ", sym("k", "s"), " ⊙ ",
    sym("I", "s", i), " · max(", ...specDot(lighting, i), ", 0)", el("sup", {}, sym("k")), " ) ]");
}

// The panel's content for object `index` of `scene`: the equation, the values, and the equation
// with the values put in and the dot products left as symbols.
export function equationView(scene, index) {
  const lighting = lightingModel(scene);
  const co = coefficients(scene, index);
  const lights = lightValues(scene);
  const Ia = globalAmbient(scene);
  const coef = (name, c) => lineOf(sym("k", name), " = ", c.byC ? `${num(c.given)} · C = ` : "", q(`k_${name}`, rgb(c.value)));
  const values = [
    lineOf(el("span", {}, "C = "), q("C", rgb(co.C)), ", ", sym("I", "e"), " = ", q("I_e", rgb(co.emission)),
      ", ", sym("I", "a"), " = ", q("I_a", rgb(Ia))),
    coef("a", co.k_a), coef("d", co.k_d),
    lineOf(sym("k", "s"), " = ", q("k_s", rgb(co.k_s)), ", ", sym("k"), " = ", q("k", num(co.k)), " (shininess)"),
  ];
  if (co.texture === "modulate") values.push(lineOf("The texture T multiplies I_e, the ambient and the diffuse terms (modulate)."));
  if (co.texture === "replace") values.push(lineOf("I = T, the texture's colour alone (replace): no lighting."));
  const lightBlocks = lights.map((l, j) => {
    const n = j + 1;
    return el("div", { class: "eq-light", "data-light": String(j) },
      el("h4", {}, `Light ${n} (${l.type})`),
      lineOf(sym("I", "d", n), " = colour × intensity = ", q("I_d", rgb(l.I_d)), ", ", sym("I", "s", n), " = ", q("I_s", rgb(l.I_s)),
        ", ", sym("A", null, n), " = ", q("A", rgb(l.A))),
      lineOf(sym("f", "att", n), " = ", attenuationText(l.att, null)),
      lineOf(sym("f", "spot", n), " = ", l.type === "spot"
        ? `(cos β)^${num(l.exponent)} inside the cone (β ≤ ${num(l.cutoff)}°), 0 outside` : "1"),
      lineOf(sym("vis", null, n), " = ", castsShadow(scene, l) ? "1 lit, 0 in its shadow" : "1 (it casts no shadow)"));
  });
  // The sum with the numbers in: products that are known are multiplied out.
  const kaIa = mul(co.k_a.value, Ia);
  const filled = lineOf(sym("I"), " = ", rgb(co.emission), " + ", rgb(kaIa), ...lights.flatMap((l, j) => {
    const n = j + 1;
    return [" + [ ", rgb(mul(co.k_a.value, l.A)), " + ", castsShadow(scene, l) ? sym("vis", null, n) : "1", " · ",
      l.att && !trivialAttenuation(l.att) ? sym("f", "att", n) : "1", " · ",
      l.type === "spot" ? sym("f", "spot", n) : "1", " · ( ", rgb(mul(co.k_d.value, l.I_d)), " · max(N·", sym("L", null, n), ", 0) + ",
      rgb(mul(co.k_s, l.I_s)), " · max(", ...specDot(lighting, n), ", 0)", el("sup", {}, num(co.k)), " ) ]"];
  }));
  return [
    el("p", { class: "note" }, `The ${lighting === "blinn_phong" ? "Blinn–Phong" : "Phong"} model; ⊙ multiplies per channel, clamped to [0, 1] afterwards.`),
    generalEquation(lighting),
    el("h4", {}, "The values"),
    ...values,
    ...lightBlocks,
    el("h4", {}, "With the values put in"),
    filled,
    el("p", { class: "note" }, lights.length
      ? "The dot products depend on the pixel: click the image to see them filled in."
      : "The scene has no lights: only the emission and the global ambient term remain."),
  ];
}

// The "Show the equation" panel: an object picker and the equation, redrawn as the scene changes.
export class EquationPanel {
  constructor(root, getScene) {
    this.root = root;
    this.getScene = getScene;
    this.pick = el("select", { id: "equation-object", "aria-label": "The object whose material the equation shows" });
    this.pick.addEventListener("change", () => this.update());
    this.body = el("div", { id: "equation-body" });
    root.append(el("div", { class: "row" }, el("label", { for: "equation-object" }, "Object"), this.pick), this.body);
  }

  // Show object `i`'s material (the object a pixel explanation hit).
  showObject(i) {
    if (this.pick.querySelector(`option[value="${i}"]`)) { this.pick.value = String(i); this.update(); }
  }

  update() {
    const scene = this.getScene();
    const objects = Array.isArray(scene.objects) ? scene.objects : [];
    const was = this.pick.value;
    this.pick.replaceChildren(...objects.map((o, i) => el("option", { value: String(i) }, `${i}: ${(o && o.shape) || "object"}`)));
    if (was && Number(was) < objects.length) this.pick.value = was;
    if (!objects.length) { this.body.replaceChildren(el("p", { class: "note" }, "The scene has no objects.")); return; }
    this.body.replaceChildren(...equationView(scene, Number(this.pick.value) || 0));
  }
}
