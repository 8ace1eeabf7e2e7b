// Explaining a pixel: a click on the image (one that does not move: a drag orbits, main.js) or the
// keyboard's crosshair picks a pixel; POST /render/probe answers the lighting equation's terms
// there from the exact reference (docs/probe.md), and the panel writes the lecture's equation out
// with those numbers, per light with its shadow state, then the sum, the clamped and encoded value
// and the GPU's value. A second pixel (shift+click, or the "compare" switch) gets a second column.
import { el } from "./dom.js";
import { MATERIAL, OUTPUT, SCENE } from "./fields.js";
import {
  attenuationText, fieldDefault, trivialAttenuation, globalAmbient, lightValues, lineOf, num, q, rgb, specDot, sym,
} from "./equation.js";

// A pointer that moves less than this (CSS pixels) between down and up has clicked, not dragged.
export const CLICK_SLOP_PX = 4;
const CROSS_STEP = 1, CROSS_BIG_STEP = 10;   // crosshair moves, in image pixels (shift: the big one)

const sizeOf = (scene) => [Number(scene.width) || fieldDefault(SCENE, "width"), Number(scene.height) || fieldDefault(SCENE, "height")];
const visState = (v) => (v === 1 ? "lit" : v === 0 ? "in shadow" : `partly lit (visibility ${num(v)})`);
// The layers the probe explains, as the service describes its probe (/openapi.json: the request
// schema's x-explained-layers), read once, at the first explanation: the page keeps no copy of the
// list. null when the description cannot be read (the probe is then asked, and answers for itself).
let explainedLayers = null;
function explained() {
  explainedLayers ||= fetch("/openapi.json")
    .then((r) => (r.ok ? r.json() : null))
    .then((doc) => doc?.paths?.["/render/probe"]?.post?.requestBody?.content?.["application/json"]?.schema?.["x-explained-layers"] ?? null)
    .catch(() => null);
  return explainedLayers;
}

const mulT = (tex) => (tex && tex.mode === "modulate" ? [" ⊙ ", sym("T")] : []);

export class Explainer {
  // stage: the element over the image that holds the markers; view: the <img>; root: the panel
  // (#explain-out, #explain-compare, #explain-clear inside); getScene(): the scene as it stands;
  // problem(status, text): a non-422 answer in words; onObject(i): a pixel hit object i.
  constructor({ stage, view, root, getScene, problem, onObject }) {
    Object.assign(this, { stage, view, root, getScene, problem, onObject: onObject || (() => {}) });
    this.out = root.querySelector("#explain-out");
    this.compare = root.querySelector("#explain-compare");
    this.pixels = [];          // at most two [x, y], in image pixels
    this.sent = null;          // JSON of the scene the shown answer is for
    this.ctl = null;
    this.cross = null;         // [x, y] while the keyboard's explain mode is on
    this.crossEl = el("div", { class: "explain-cross", "aria-hidden": "true", hidden: true });
    stage.append(this.crossEl);
    root.querySelector("#explain-clear").addEventListener("click", () => this.clear());
  }

  // A click without movement at client coordinates (e.clientX, e.clientY); shift (or the compare
  // switch) adds the pixel as the second one.
  click(e) {
    const r = this.view.getBoundingClientRect();
    const fx = (e.clientX - r.left) / r.width, fy = (e.clientY - r.top) / r.height;
    if (!(fx >= 0 && fx < 1 && fy >= 0 && fy < 1)) return;   // on the border, not the image
    const [w, h] = sizeOf(this.getScene());
    // The image is shown at any CSS size (scaled to fit, or a half-size preview stretched to the
    // full frame's box): the fraction of its box gives the pixel of the scene's own grid.
    this.explain([Math.min(w - 1, Math.floor(fx * w)), Math.min(h - 1, Math.floor(fy * h))], e.shiftKey || this.compare.checked);
  }

  // The keyboard: E explains the pixel under the crosshair (turning explain mode on); in explain
  // mode the arrows move the crosshair (shift: ten pixels), Enter explains, shift+Enter compares,
  // Escape leaves (the arrows orbit again). Returns whether the key was taken.
  key(e) {
    if (e.ctrlKey || e.metaKey || e.altKey) return false;
    const [w, h] = sizeOf(this.getScene());
    if (e.key === "e" || e.key === "E") {
      if (!this.cross) this.cross = this.pixels[0] ? [...this.pixels[0]] : [Math.floor(w / 2), Math.floor(h / 2)];
      this.#placeCross();
      this.explain([...this.cross], e.shiftKey || this.compare.checked);
      return true;
    }
    if (!this.cross) return false;
    const step = e.shiftKey ? CROSS_BIG_STEP : CROSS_STEP;
    const moves = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, -step], ArrowDown: [0, step] };
    if (moves[e.key]) {
      const [dx, dy] = moves[e.key];
      this.cross = [Math.max(0, Math.min(w - 1, this.cross[0] + dx)), Math.max(0, Math.min(h - 1, this.cross[1] + dy))];
      this.#placeCross();
    } else if (e.key === "Enter") this.explain([...this.cross], e.shiftKey || this.compare.checked);
    else if (e.key === "Escape") { this.cross = null; this.crossEl.hidden = true; }
    else return false;
    return true;
  }

  // Explain pixel `p`: alone, or beside the first one (`second`).
  explain(p, second) {
    this.pixels = second && this.pixels.length ? [this.pixels[0], p] : [p];
    this.#drawMarks();
    this.#probe();
  }

  clear() {
    if (this.ctl) this.ctl.abort();
    this.pixels = []; this.sent = null;
    this.#drawMarks();
    this.out.replaceChildren();
    delete this.out.dataset.state;
  }

  // A new frame is on screen: the marked pixels are explained again if the scene has changed
  // (an orbit, a control), so the numbers follow what the image shows.
  refresh() {
    if (!this.pixels.length || JSON.stringify(this.getScene()) === this.sent) return;
    const [w, h] = sizeOf(this.getScene());
    this.pixels = this.pixels.map(([x, y]) => [Math.min(x, w - 1), Math.min(y, h - 1)]);
    this.#drawMarks();
    this.#probe();
  }

  #place(node, [x, y]) {
    const [w, h] = sizeOf(this.getScene());
    node.style.left = `${((100 * (x + 0.5)) / w).toFixed(3)}%`;
    node.style.top = `${((100 * (y + 0.5)) / h).toFixed(3)}%`;
  }

  #placeCross() { this.#place(this.crossEl, this.cross); this.crossEl.hidden = false; }

  #drawMarks() {
    this.stage.querySelectorAll(".explain-mark").forEach((m) => m.remove());
    this.pixels.forEach((p, i) => {
      const m = el("div", { class: "explain-mark", "data-n": String(i + 1), "aria-hidden": "true" }, el("span", {}, String(i + 1)));
      this.#place(m, p);
      this.stage.append(m);
    });
  }

  async #probe() {
    if (this.ctl) this.ctl.abort();
    const ctl = (this.ctl = new AbortController());
    const scene = structuredClone(this.getScene());
    const pixels = this.pixels.map((p) => [...p]);
    this.sent = JSON.stringify(scene);
    this.out.dataset.state = "loading";
    this.out.setAttribute("aria-busy", "true");
    const done = (state, ...children) => {
      if (this.ctl !== ctl) return;
      this.out.dataset.state = state;
      this.out.removeAttribute("aria-busy");
      this.out.replaceChildren(...children);
    };
    const layer = scene.output?.layer ?? fieldDefault(OUTPUT, "layer");
    const layers = await explained();
    if (this.ctl !== ctl || ctl.signal.aborted) return;
    if (layers && !layers.includes(layer)) {   // the probe would refuse it (422): say so, ask nothing
      done("layer", el("p", { class: "note" }, `The probe explains the lighting layers (${layers.join(", ")}), not ${layer}: `
        + "switch output.layer to explain a pixel."));
      return;
    }
    let r;
    try {
      r = await fetch("/render/probe", { method: "POST", headers: { "Content-Type": "application/json" },
        body: JSON.stringify({ scene, pixels }), signal: ctl.signal });
      if (r.status === 422) {
        const detail = (await r.json()).detail;
        const msgs = Array.isArray(detail) ? detail.map((d) => d.msg) : [String(detail)];
        done("error", el("p", { class: "err" }, `This pixel cannot be explained: ${msgs.join("; ")}.`));
        return;
      }
      if (!r.ok) { done("error", el("p", { class: "err" }, this.problem(r.status, await r.text()))); return; }
      const answer = await r.json();
      if (this.ctl !== ctl) return;
      const hit = answer.pixels[0].hit;
      if (hit) this.onObject(hit.object);
      done("ok", ...answer.pixels.map((p, i) => pixelColumn(p, i + 1, answer, scene)));
    } catch (e) { if (e.name !== "AbortError") done("error", el("p", { class: "err" }, `Request failed: ${e.message}`)); }
  }
}

// One pixel's explanation: where its ray went, the terms, the sum, the value and the GPU's.
export function pixelColumn(p, n, answer, scene) {
  const [x, y] = p.pixel;
  const col = el("section", { class: "explain-col", "data-pixel": `${x},${y}`, "aria-labelledby": `explain-h-${n}` },
    el("h3", { id: `explain-h-${n}` }, `Pixel ${n}: column ${x}, row ${y}`));
  if (!p.hit) {
    col.append(lineOf("The ray meets no object: the background's colour."),
      lineOf(sym("I"), " = ", q("color", rgb(p.color))), ...valueLines(p, answer));
    return col;
  }
  const h = p.hit, t = p.terms, m = t.material, tex = t.texture;
  col.append(
    lineOf(`Object ${h.object + 1} (${h.shape}${h.part == null ? "" : `, part ${h.part + 1}`}${h.triangle == null ? "" : `, triangle ${h.triangle}`}), ${h.front ? "front" : "back"} side, at ${rgb(h.point)}`),
    lineOf("N = ", q("N", rgb(h.normal)), "   V = ", q("V", rgb(p.view))),
    shadingLine(p.shading));
  if (tex) col.append(lineOf(sym("T"), " = ", q("T", rgb(tex.color)), ` at (s, t) = ${rgb(tex.st)}: `,
    tex.mode === "modulate" ? "modulate, it multiplies the emission, ambient and diffuse terms" : "replace, the colour is T alone"));
  if (answer.layer !== "combined") col.append(lineOf(`output.layer = ${answer.layer}: only its own terms are kept, the others are 0.`));
  const step = coefficientLine(scene, h, m);
  if (step) col.append(step);
  col.append(
    lineOf(sym("I", "e"), ...mulT(tex), " = ", ...(t.emission_map ? [rgb(m.emission), " ⊙ E (the emission map: ",
      q("emission_map", rgb(t.emission_map)), ")", ...(tex && tex.mode === "modulate" ? [" ⊙ ", rgb(tex.color)] : []), " = "] : []),
      q("emission", rgb(t.emission))),
    lineOf(sym("k", "a"), " ⊙ ", sym("I", "a"), ...mulT(tex), " = ", rgb(m.ambient), " ⊙ ", rgb(globalAmbient(scene)),
      ...(tex && tex.mode === "modulate" ? [" ⊙ ", rgb(tex.color)] : []), " = ", q("global_ambient", rgb(t.global_ambient))));
  const own = lightValues(scene);
  t.lights.forEach((l, j) => col.append(lightBlock(l, j + 1, own[j], p, answer.lighting, m, tex)));
  col.append(lineOf(sym("I"), " = ", el("strong", {}, q("color", rgb(p.color))), " (the sum, linear, unclamped)"), ...valueLines(p, answer));
  return col;
}

// k_a = ambient ⊙ C and k_d = diffuse ⊙ C, from the controls' numbers to the equation's (a scalar
// coefficient times the colour C is the triple the terms use); for the scene's own primitives, whose
// material is what the sidebar shows (a model file's part, or vertex colours, bring their own).
function coefficientLine(scene, h, m) {
  const obj = Array.isArray(scene.objects) ? scene.objects[h.object] : null;
  if (!obj || obj.shape === "mesh" || h.part != null) return null;
  const mat = obj.material && typeof obj.material === "object" ? obj.material : {};
  const C = mat.color ?? fieldDefault(MATERIAL, "color");
  const a = mat.ambient ?? fieldDefault(MATERIAL, "ambient");
  const d = mat.diffuse ?? fieldDefault(MATERIAL, "diffuse");
  return lineOf(sym("k", "a"), " = ambient ⊙ C = ", rgb(a), " ⊙ ", rgb(C), " = ", q("k_a", rgb(m.ambient)), ";   ",
    sym("k", "d"), " = diffuse ⊙ C = ", rgb(d), " ⊙ ", rgb(C), " = ", q("k_d", rgb(m.diffuse)));
}

function shadingLine(s) {
  if (!s || s.evaluated_at === "pixel") return lineOf(`Shading ${s ? s.mode : "exact"}: the equation is evaluated at this pixel's point.`);
  if (s.evaluated_at === "centroid") {
    const c = s.points[0];
    return lineOf(`Flat shading: the equation is evaluated once for the triangle, at its centroid ${rgb(c.point)} with N = ${rgb(c.normal)}; the light factors below are the centroid's.`);
  }
  return lineOf(`Gouraud shading: the equation is evaluated at the triangle's three corners and interpolated with the weights w = ${s.points.map((c) => num(c.weight)).join(", ")}.`);
}

// A light's entry: its state, factors, and the three terms with the numbers put in.
function lightBlock(l, n, own, p, lighting, m, tex) {
  const specName = lighting === "blinn_phong" ? "n_dot_h" : "r_dot_v";
  const state = visState(l.visibility);
  const block = el("div", { class: `eq-light${l.visibility < 1 ? " shadowed" : ""}`, "data-light": String(n - 1) },
    el("h4", {}, `Light ${n} (${l.type}): `, q("state", state)),
    lineOf(sym("vis", null, n), " = ", q("visibility", num(l.visibility)),
      l.visibility === 0 ? " (the shadow ray meets an object first: no diffuse or specular term)" : ""));
  const ambient = lineOf(sym("k", "a"), " ⊙ ", sym("A", null, n), ...mulT(tex), " = ", rgb(m.ambient), " ⊙ ", rgb(l.intensity.ambient),
    " = ", q("ambient", rgb(l.ambient)), " (not attenuated, not shadowed)");
  const dSym = [" · ", sym("f", "att", n), " · ", sym("f", "spot", n), " · ", sym("k", "d"), " ⊙ ", sym("I", "d", n)];
  const sSym = [" · ", sym("f", "att", n), " · ", sym("f", "spot", n), " · ", sym("k", "s"), " ⊙ ", sym("I", "s", n)];
  const gouraud = p.shading && p.shading.evaluated_at === "vertices";
  if (gouraud) {
    // Per corner: the factors there and D_k = k_d ⊙ f_att f_spot I_d max(N·L, 0), S_k likewise.
    const corners = p.shading.points.map((c, k) => {
      const f = c.lights[n - 1];
      return lineOf(`corner ${k + 1} (w = ${num(c.weight)}): N·L = ${num(f.n_dot_l)}, ${lighting === "blinn_phong" ? "N·H" : "R·V"} = ${num(f[specName])}, `,
        sym("f", "att"), ` = ${num(f.attenuation)}, `, sym("f", "spot"), ` = ${num(f.spot)}, D = ${rgb(f.diffuse)}, S = ${rgb(f.specular)}`);
    });
    block.append(...corners, ambient,
      lineOf("diffuse = ", sym("vis", null, n), " · Σ w", el("sub", {}, "k"), " D", el("sub", {}, "k"), ...mulT(tex), " = ", q("diffuse", rgb(l.diffuse))),
      lineOf("specular = ", sym("vis", null, n), " · Σ w", el("sub", {}, "k"), " S", el("sub", {}, "k"), " = ", q("specular", rgb(l.specular))));
    return block;
  }
  const nl = l.n_dot_l, sd = l[specName];
  block.append(
    lineOf(sym("f", "att", n), " = ", ...(own && own.att && !trivialAttenuation(own.att) ? [attenuationText(own.att, l.distance), " = "] : []),
      q("attenuation", num(l.attenuation)), l.distance == null ? " (directional)" : ` (d = ${num(l.distance)})`),
    lineOf(sym("f", "spot", n), " = ", q("spot", num(l.spot)), l.type === "spot" && l.spot === 0 ? " (outside the cone)" : ""),
    lineOf("N·", sym("L", null, n), " = ", q("n_dot_l", num(nl)), nl <= 0 ? " (the light is behind the surface: no direct term)" : "",
      ", ", ...specDot(lighting, n), " = ", q(specName, num(sd))),
    ambient,
    lineOf("diffuse = ", sym("vis", null, n), ...dSym, " · max(N·L, 0)", ...mulT(tex), " = ", num(l.visibility), " · ", num(l.attenuation), " · ",
      num(l.spot), " · ", rgb(m.diffuse), " ⊙ ", rgb(l.intensity.diffuse), " · ", num(Math.max(nl, 0)),
      ...(tex && tex.mode === "modulate" ? [" ⊙ ", rgb(tex.color)] : []), " = ", q("diffuse", rgb(l.diffuse))),
    lineOf("specular = ", sym("vis", null, n), ...sSym, " · max(", ...specDot(lighting, n), ", 0)", el("sup", {}, sym("k")), " = ",
      num(l.visibility), " · ", num(l.attenuation), " · ", num(l.spot), " · ", rgb(m.specular), " ⊙ ", rgb(l.intensity.specular), " · ",
      ...(nl <= 0 ? ["0"] : powerFactor(Math.max(sd, 0), m.shininess)), " = ", q("specular", rgb(l.specular))));
  return block;
}

// The sum clamped, encoded and rounded, and the GPU image's value beside it.
function valueLines(p, answer) {
  const clamped = p.color.map((c) => Math.min(1, Math.max(0, c)));
  const enc = answer.encoding === "srgb" ? "round(255 · sRGB(clamped))" : "round(255 · clamped)";
  const diff = Math.max(...p.value.map((v, i) => Math.abs(v - p.gpu[i])));
  // Blended objects over the pixel (farthest first): the nearest is explained above, the value is their mix.
  const blend = p.blend ? [lineOf("blended: ", q("blend", p.blend.map((b) => `object ${b.object + 1} at α = ${num(b.alpha)}`)
    .join(", then ")), " (each α·I + (1 − α)·behind)")] : [];
  return [
    lineOf("clamped to [0, 1]: ", q("clamped", rgb(clamped))),
    ...blend,
    lineOf(`value = ${p.blend ? "the mix of " : ""}${enc} = `, el("strong", {}, q("value", p.value.join(", ")))),
    lineOf("GPU image: ", q("gpu", p.gpu.join(", ")), diff === 0 ? " (equal)"
      : ` (differs by ${diff}; within ${answer.tolerance} on interior pixels, more on silhouettes and shadow edges)`),
  ];
}

// x^k printed with the digits x needs for its power to be right to three places (0.999³² reads 0.968
// where 0.99937³² is 0.980), and the power's value beside it.
export function powerFactor(x, k) {
  const digits = Math.min(12, 4 + Math.ceil(Math.log10(Math.max(Math.abs(Number(k)) || 1, 1))));
  const base = x === 0 || x === 1 ? String(x) : String(Number(x.toPrecision(digits)));
  return [base, el("sup", {}, num(k)), ` (= ${num(x ** k)})`];
}
