// The playground: live rendering, the JSON panel, camera dragging, presets, the strip and compare.
import { Form, getPath, setPath, el } from "./form.js";
import { SWEEPS } from "./fields.js";

const $ = (id) => document.getElementById(id);
const DEFAULT_SCENE = {
  width: 384, height: 384, background: [0.06, 0.06, 0.09], ambient: 0.2,
  lights: [{ type: "point", position: [3, 4, 5] }],
  objects: [
    { shape: "sphere", material: { color: [0.9, 0.35, 0.25], specular: 0.6, shininess: 32 } },
    { shape: "plane", size: [8, 8], transform: { translate: [0, -1, 0] }, material: { color: [0.8, 0.8, 0.8] } },
  ],
};

let scene = readHash() || structuredClone(DEFAULT_SCENE);
const getScene = () => scene;
const form = new Form($("controls"), {
  getScene,
  onChange: () => { showJson(); scheduleRender(); },
  onStructure: () => { form.build(); showJson(); scheduleRender(); },
});

// ---------- live rendering: debounced, the request in flight aborted ----------
let timer = null, inflight = null, imageUrl = null, renders = 0;
function scheduleRender(delay = 120) { clearTimeout(timer); timer = setTimeout(renderNow, delay); }

async function renderNow() {
  if (inflight) inflight.abort();
  const ctl = new AbortController();
  inflight = ctl;
  const body = JSON.stringify(scene);
  const view = $("view");
  view.dataset.state = "loading";
  $("status").textContent = "Rendering…";
  const t0 = performance.now();
  try {
    const r = await fetch("/render", { method: "POST", headers: { "Content-Type": "application/json" }, body, signal: ctl.signal });
    if (r.status === 422) { const j = await r.json(); if (inflight !== ctl) return; showFailure(j.detail); return; }
    if (!r.ok) { const t = await r.text(); if (inflight !== ctl) return; showFailure(null, `HTTP ${r.status}: ${t}`); return; }
    const blob = await r.blob();
    if (inflight !== ctl) return;
    const ms = performance.now() - t0;
    form.clearErrors();
    $("general-error").hidden = true;
    if (imageUrl) URL.revokeObjectURL(imageUrl);
    imageUrl = URL.createObjectURL(blob);
    await new Promise((ok, fail) => { view.onload = ok; view.onerror = fail; view.src = imageUrl; });
    renders += 1;
    view.dataset.renders = String(renders);
    view.dataset.state = "ok";
    const fmt = getPath(scene, "output.format") || "png";
    $("download").href = imageUrl;
    $("download").download = `shaded.${fmt === "jpeg" ? "jpg" : fmt}`;
    $("status").textContent = `Rendered ${view.naturalWidth}×${view.naturalHeight} in ${ms.toFixed(0)} ms (round trip)`;
    showTiming(r.headers.get("Server-Timing"), r.headers.get("X-Render-Features"));
  } catch (e) {
    if (e.name === "AbortError") return;
    if (inflight === ctl) showFailure(null, `Request failed: ${e.message}`);
  } finally {
    if (inflight === ctl) inflight = null;
  }
}

function showFailure(detail, text) {
  $("view").dataset.state = "error";
  let msgs = text ? [text] : [];
  if (detail) {
    const unplaced = form.showErrors(detail);
    msgs = unplaced.map((e) => `${(e.loc || []).join(".")}: ${e.msg}`);
    $("status").textContent = `The scene is invalid (422): ${detail.length} error${detail.length > 1 ? "s" : ""}, shown at the controls.`;
  } else $("status").textContent = text;
  $("general-error").hidden = msgs.length === 0;
  $("general-error").textContent = msgs.join("\n");
}

function parseServerTiming(h) {
  return (h || "").split(",").map((s) => s.trim()).filter(Boolean).map((part) => {
    const [name, ...params] = part.split(";");
    const dur = params.map((p) => p.trim()).find((p) => p.startsWith("dur="));
    return { name: name.trim(), dur: dur ? Number(dur.slice(4)) : null };
  });
}

function showTiming(timing, features) {
  const stages = parseServerTiming(timing);
  const total = stages.reduce((a, s) => a + (s.dur || 0), 0);
  $("timing").replaceChildren(...stages.map((s) => el("tr", {},
    el("th", { scope: "row" }, s.name), el("td", {}, s.dur == null ? "" : s.dur.toFixed(2)),
    el("td", { class: "bar" }, el("span", { style: `width:${total ? (100 * (s.dur || 0)) / total : 0}%` })))),
  el("tr", { class: "total" }, el("th", { scope: "row" }, "server total"), el("td", {}, total.toFixed(2)), el("td")));
  $("features").replaceChildren(...(features || "").split(",").map((s) => s.trim()).filter(Boolean).map((s) => el("li", {}, s)));
}

// ---------- the JSON panel ----------
const jsonBox = $("json");
function showJson() {
  if (document.activeElement !== jsonBox) jsonBox.value = prettyJson(scene);
  $("json-error").hidden = true;
}
// Two-space JSON with short number lists ([x, y, z], colours) kept on one line.
function prettyJson(v) {
  return JSON.stringify(v, null, 2).replace(/\[\s*(-?[\d.eE+-]+(?:,\s*-?[\d.eE+-]+)*)\s*\]/g,
    (m, inner) => (inner.length < 80 ? `[${inner.split(/,\s*/).join(", ")}]` : m));
}
let jsonTimer = null;
jsonBox.addEventListener("input", () => {
  clearTimeout(jsonTimer);
  jsonTimer = setTimeout(() => {
    let parsed;
    try { parsed = JSON.parse(jsonBox.value); } catch (e) {
      $("json-error").hidden = false; $("json-error").textContent = `Not valid JSON: ${e.message}`; return;
    }
    if (!parsed || typeof parsed !== "object" || Array.isArray(parsed)) {
      $("json-error").hidden = false; $("json-error").textContent = "The scene must be a JSON object."; return;
    }
    $("json-error").hidden = true;
    scene = parsed;
    form.build();
    scheduleRender(0);
  }, 250);
});
jsonBox.addEventListener("blur", showJson);

function curlCommand() {
  const body = JSON.stringify(scene).replace(/'/g, "'\\''");
  return `curl -s ${location.origin}/render -H 'Content-Type: application/json' -d '${body}' -o scene.png`;
}
async function copyText(text, what) {
  $("copy-out").value = text;
  try { await navigator.clipboard.writeText(text); $("copy-status").textContent = `${what} copied to the clipboard.`; }
  catch (e) { $("copy-out").select(); $("copy-status").textContent = `${what} is in the box below (the clipboard was not available: ${e.message}).`; }
}
$("copy-curl").addEventListener("click", () => copyText(curlCommand(), "The curl command"));
$("share").addEventListener("click", () => {
  const hash = "#scene=" + encodeURIComponent(JSON.stringify(scene));
  history.replaceState(null, "", hash);
  copyText(location.href, hash.length > 64000 ? "The link (long: it holds uploaded images)" : "The link");
});
function readHash() {
  const m = location.hash.match(/^#scene=(.*)$/s);
  if (!m) return null;
  try { const s = JSON.parse(decodeURIComponent(m[1])); return s && typeof s === "object" ? s : null; }
  catch { return null; }
}
window.addEventListener("hashchange", () => { const s = readHash(); if (s) { scene = s; form.build(); showJson(); scheduleRender(0); } });

// ---------- camera: drag to orbit, shift-drag (or right button) to pan, wheel to zoom; keys too ----------
const sub = (a, b) => a.map((x, i) => x - b[i]);
const add = (a, b) => a.map((x, i) => x + b[i]);
const mul = (a, k) => a.map((x) => x * k);
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => { const l = Math.hypot(...a) || 1; return a.map((x) => x / l); };
const round = (a) => a.map((x) => Math.round(x * 1000) / 1000);
function cam() {
  scene.camera = scene.camera && typeof scene.camera === "object" ? scene.camera : {};
  const c = scene.camera;
  const pos = Array.isArray(c.position) ? c.position.map(Number) : [0, 0, 5];
  const tgt = Array.isArray(c.target) ? c.target.map(Number) : [0, 0, 0];
  return { c, pos, tgt };
}
function orbit(dAz, dEl) {
  const { c, pos, tgt } = cam();
  const v = sub(pos, tgt);
  const r = Math.hypot(...v) || 1;
  let az = Math.atan2(v[0], v[2]), elv = Math.asin(Math.max(-1, Math.min(1, v[1] / r)));
  az -= dAz; elv = Math.max(-1.55, Math.min(1.55, elv + dEl));
  c.position = round(add(tgt, [r * Math.cos(elv) * Math.sin(az), r * Math.sin(elv), r * Math.cos(elv) * Math.cos(az)]));
  c.target = round(tgt);
  cameraMoved();
}
function zoom(factor) {
  const { c, pos, tgt } = cam();
  if ((c.projection || "perspective") === "orthographic") c.height = Math.round((c.height || 2) * factor * 1000) / 1000;
  else { c.position = round(add(tgt, mul(sub(pos, tgt), factor))); c.target = round(tgt); }
  cameraMoved();
}
function pan(dx, dy) {
  const { c, pos, tgt } = cam();
  const f = norm(sub(tgt, pos));
  const right = norm(cross(f, [0, 1, 0]));
  const up = cross(right, f);
  const dist = Math.hypot(...sub(pos, tgt));
  const move = add(mul(right, -dx * dist), mul(up, dy * dist));
  c.position = round(add(pos, move)); c.target = round(add(tgt, move));
  cameraMoved();
}
function cameraMoved() { form.sync(); showJson(); scheduleRender(30); }

const stage = $("stage");
let drag = null;
stage.addEventListener("pointerdown", (e) => {
  drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
  stage.setPointerCapture(e.pointerId);
  e.preventDefault();
});
stage.addEventListener("pointermove", (e) => {
  if (!drag) return;
  const dx = (e.clientX - drag.x) / stage.clientWidth, dy = (e.clientY - drag.y) / stage.clientHeight;
  drag.x = e.clientX; drag.y = e.clientY;
  if (drag.pan) pan(dx, dy); else orbit(dx * Math.PI, dy * Math.PI);
});
stage.addEventListener("pointerup", () => { drag = null; });
stage.addEventListener("contextmenu", (e) => e.preventDefault());
stage.addEventListener("wheel", (e) => { e.preventDefault(); zoom(Math.exp(e.deltaY * 0.001)); }, { passive: false });
stage.addEventListener("keydown", (e) => {
  const step = 0.05;
  const keys = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, -step], ArrowDown: [0, step] };
  if (keys[e.key]) { const [x, y] = keys[e.key]; if (e.shiftKey) pan(x, y); else orbit(x * Math.PI, y * Math.PI); }
  else if (e.key === "+" || e.key === "=") zoom(0.9);
  else if (e.key === "-") zoom(1 / 0.9);
  else return;
  e.preventDefault();
});

// ---------- presets ----------
let presets = [];
async function loadPresetList() {
  const r = await fetch("/presets");
  presets = await r.json();
  $("preset").append(...presets.map((p) => el("option", { value: p.name }, p.title)));
}
$("preset").addEventListener("change", async () => {
  const name = $("preset").value;
  const info = presets.find((p) => p.name === name);
  $("preset-description").textContent = info ? info.description : "";
  if (!name) return;
  const r = await fetch(`/presets/${encodeURIComponent(name)}`);
  if (!r.ok) { showFailure(null, `Preset ${name}: HTTP ${r.status}`); return; }
  scene = await r.json();
  form.pendingImage.clear();
  if (info && info.sweep) { $("sweep-path").value = info.sweep.path; $("sweep-values").value = info.sweep.values.join(", "); }
  form.build(); showJson(); scheduleRender(0);
});

// ---------- side by side: one parameter swept over a few values ----------
$("sweep-preset").append(...SWEEPS.map((s, i) => el("option", { value: String(i) }, s.label)));
$("sweep-preset").addEventListener("change", () => {
  const s = SWEEPS[Number($("sweep-preset").value)];
  if (s) { $("sweep-path").value = s.path; $("sweep-values").value = s.values.join(", "); }
});
let stripCtl = null;
$("strip-run").addEventListener("click", async () => {
  if (stripCtl) stripCtl.abort();
  const ctl = (stripCtl = new AbortController());
  const path = $("sweep-path").value.trim();
  const values = $("sweep-values").value.split(",").map((s) => s.trim()).filter(Boolean)
    .map((s) => (Number.isFinite(Number(s)) ? Number(s) : s));
  const strip = $("strip");
  strip.replaceChildren();
  $("strip-status").textContent = `Rendering ${values.length} images…`;
  const w = Number(scene.width) || 512, h = Number(scene.height) || 512;
  const k = Math.min(1, 320 / Math.max(w, h));
  for (const v of values) {
    const s = structuredClone(scene);
    s.width = Math.max(1, Math.round(w * k)); s.height = Math.max(1, Math.round(h * k));
    setPath(s, path, v);
    // The shading sweep sets every object's own mode, as the lecture's figure does.
    if (path === "shading" && Array.isArray(s.objects)) s.objects.forEach((o) => { if (o && typeof o === "object") o.shading = v; });
    const fig = el("figure", {}, el("figcaption", {}, `${path} = ${JSON.stringify(v)}`));
    strip.append(fig);
    try {
      const r = await fetch("/render", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(s), signal: ctl.signal });
      if (!r.ok) { const t = await r.text(); fig.append(el("p", { class: "err" }, `HTTP ${r.status}: ${t}`)); continue; }
      const url = URL.createObjectURL(await r.blob());
      fig.prepend(el("img", { src: url, alt: `The scene with ${path} = ${JSON.stringify(v)}` }));
    } catch (e) { if (e.name === "AbortError") return; fig.append(el("p", { class: "err" }, e.message)); }
  }
  $("strip-status").textContent = `${values.length} images, ${path} swept.`;
});

// ---------- compare against the reference renderer ----------
// The heatmap's colour ramp (renderer/reference/heatmap.py): the largest channel error in 1/255
// steps on a log scale, stop v at log2(1 + v) / log2(17) of the bar.
const HEAT_STOPS = [[0, "rgb(0,0,0)"], [1, "rgb(40,60,200)"], [2, "rgb(30,190,80)"], [4, "rgb(240,220,40)"],
  [8, "rgb(230,40,30)"], [16, "rgb(255,255,255)"]];
const heatPos = (v) => (100 * Math.log2(1 + v)) / Math.log2(17);
function heatLegend() {
  const grad = HEAT_STOPS.map(([v, c]) => `${c} ${heatPos(v).toFixed(1)}%`).join(", ");
  return el("div", { class: "heat-legend", role: "img",
    "aria-label": "Colour key: black equal, blue 1/255, green 2 to 3, yellow 4 to 7, red 8 to 15, white 16/255 or more" },
  el("div", { class: "heat-bar", style: `background: linear-gradient(to right, ${grad})` }),
  el("div", { class: "heat-ticks" }, ...HEAT_STOPS.map(([v]) => el("span", { style: `left:${heatPos(v).toFixed(1)}%` },
    v === 16 ? "16+" : String(v)))),
  el("p", { class: "note" }, "largest channel error per pixel, in 1/255 steps (log scale)"));
}
let compareCtl = null;
$("compare-run").addEventListener("click", async () => {
  if (compareCtl) compareCtl.abort();
  const ctl = (compareCtl = new AbortController());
  const out = $("compare");
  out.replaceChildren();
  out.dataset.state = "loading";
  $("compare-run").setAttribute("aria-busy", "true");
  $("compare-status").textContent = "Comparing (the float64 reference renderer is slow on large images)…";
  const done = (state, text) => {
    if (compareCtl !== ctl) return;
    out.dataset.state = state; $("compare-run").removeAttribute("aria-busy"); $("compare-status").textContent = text;
  };
  let r, c;
  try {
    r = await fetch("/render/compare", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(scene), signal: ctl.signal });
    if (r.status === 404) { done("error", "This server has no POST /render/compare (404): the reference renderer is not part of this version of the service."); return; }
    if (r.status === 422) { const j = await r.json(); showFailure(j.detail); done("error", "The scene is invalid (422): see the controls."); return; }
    if (!r.ok) { done("error", `HTTP ${r.status}: ${await r.text()}`); return; }
    c = await r.json();
  } catch (e) { if (e.name !== "AbortError") done("error", `Request failed: ${e.message}`); return; }
  if (compareCtl !== ctl) return;
  const ms = (x) => (x < 10 ? x.toFixed(2) : x < 100 ? x.toFixed(1) : x.toFixed(0));
  const fig = (role, src, title, sub, extra) => el("figure", { "data-role": role },
    el("img", { src, alt: `${title}: ${sub}` }), el("figcaption", {}, el("strong", {}, title), el("br"), sub), ...(extra || []));
  const ratio = c.render.ms > 0 ? c.reference.ms / c.render.ms : null;
  out.append(el("p", { class: "compare-times" },
    el("span", { class: "time gpu" }, `GPU render ${ms(c.render.ms)} ms`), " · ",
    el("span", { class: "time ref" }, `float64 reference ${ms(c.reference.ms)} ms`),
    ratio ? ` (${ratio >= 1 ? ratio.toFixed(0) + "× slower" : (1 / ratio).toFixed(1) + "× faster"})` : ""));
  out.append(el("div", { class: "strip compare-strip" },
    fig("render", c.render.image, "GPU render", `${ms(c.render.ms)} ms`),
    fig("reference", c.reference.image, "Exact reference (float64)", `${ms(c.reference.ms)} ms`),
    fig("difference", c.difference.image, "Difference", `max ${(c.difference.max_error * 255).toFixed(1)}/255`, [heatLegend()])));
  const num = (x, d = 4) => (x == null ? "–" : Number(x).toFixed(d));
  const pct = (x) => (x == null ? "–" : `${(100 * x).toFixed(2)} %`);
  const rowOf = (name, m) => el("tr", {}, el("th", { scope: "row" }, name), el("td", {}, num(m.rmse)),
    el("td", {}, m.psnr >= 100 ? "100 (equal)" : num(m.psnr, 1)), el("td", {}, `${num(m.max, 3)} (${(m.max * 255).toFixed(0)}/255)`),
    el("td", {}, pct(m.over_1)), el("td", {}, pct(m.over_8)));
  out.append(el("table", { class: "metrics" },
    el("caption", {}, "Error of the GPU render against the reference (0–1 scale). Interior leaves out the ",
      `${pct(c.metrics.masked_share)} of pixels on silhouettes and part boundaries`,
      c.metrics.shadow_state_wrong == null ? "." : `; the shadow state differs on ${pct(c.metrics.shadow_state_wrong)} of pixels.`),
    el("thead", {}, el("tr", {}, ...["pixels", "RMSE", "PSNR (dB)", "max", "> 1/255", "> 8/255"].map((h) => el("th", { scope: "col" }, h)))),
    el("tbody", {}, rowOf("all", c.metrics.all), rowOf("interior", c.metrics.interior))));
  done("ok", `Compared. Features: ${c.features.join(", ")}`);
});

// ---------- start ----------
form.build();
showJson();
scheduleRender(0);
loadPresetList().catch((e) => { $("preset-description").textContent = `Presets unavailable: ${e.message}`; });
