// The playground: live rendering, the JSON panel, camera dragging, presets with their lessons and
// labels, the strip and compare.
import { Form, getPath, setPath, el } from "./form.js";
import { SWEEPS } from "./fields.js";
import { LiveRenderer } from "./live.js";
import { History } from "./history.js";
import { Overlay } from "./overlay.js";
import { add, cross, mul, norm, sub } from "./geometry.js";
import { placeLabels, sweepCaption } from "./labels.js";
import { describe, detailLine, didYouMean, groupErrors } from "./errors.js";
import { AnimationPlayer, readWarnings } from "./animation.js";
import { CLICK_SLOP_PX, Explainer } from "./explain.js";
import { EquationPanel } from "./equation.js";
import { ModelOpener } from "./opener.js";
import { withGeometry } from "./models.js";
import { megabytes } from "./upload.js";
import { ViewResizer } from "./resize.js";

const $ = (id) => document.getElementById(id);
// The scene a first visit shows: the camera above the floor so that the floor, a shadow on it and a
// spotlight's cone (a light turned into a spot aims at the floor) are in view.
const DEFAULT_SCENE = {
  width: 640, height: 640, background: [0.06, 0.06, 0.09], ambient: 0.2,
  camera: { position: [0, 2.4, 6.4], target: [0, -0.4, 0] },
  lights: [{ type: "point", position: [3, 4, 3] }],
  objects: [
    { shape: "sphere", material: { color: [0.9, 0.35, 0.25], specular: 0.6, shininess: 32 } },
    { shape: "plane", size: [20, 20], transform: { translate: [0, -1, 0] }, material: { color: [0.8, 0.8, 0.8] } },
  ],
};
const INTRO = $("preset-description").textContent;
// A shared link: #scene=… (the scene as JSON), after #preset=…& when it came from a preset.
const HASH = /^#(?:preset=([^&]*)&)?scene=(.*)$/s;

let scene = readHash() || structuredClone(DEFAULT_SCENE);
const sharedPreset = readHash() ? hashPreset() : null;   // a shared link's lesson, shown once the list is in
let homeCamera = structuredClone(scene.camera ?? null);  // what "Reset the camera" restores
let labelSpec = null;                                    // the chosen preset's value labels
// Undo and redo over the scene; its `home` is what a control's reset returns to.
const edits = new History({ onUpdate: (h) => { $("undo").disabled = !h.canUndo; $("redo").disabled = !h.canRedo; } });
edits.reset(scene);
const getScene = () => scene;
const form = new Form($("controls"), {
  getScene,
  getHome: () => edits.home,
  head: $("edit-bar"),
  onChange: (path, { live, key } = {}) => { changed(key); if (live) renderer.live(); else renderer.edit(); },
  onStructure: () => { form.build(); changed(); renderer.edit(0); },
  openModel: (files, base) => opener.open(files, Number(base.split(".")[1])),
});
$("controls").addEventListener("submit", (e) => e.preventDefault());

// Every change of the scene: the JSON, the controls that depend on others, stale results, the URL,
// the undo step (`key`: what the edit merges with, static/history.js), the lights' marks.
function changed(key = null) {
  edits.commit(scene, key);
  drawOverlay();
  showJson();
  form.sync();
  form.refresh();
  markStale();
  forgetSharedScene();
  equation.update();
}

// ---------- the main view: previews while dragging, the full frame on release ----------
const view = $("view");
let frames = 0, renders = 0, shownSeq = 0, shownUrl = null, downloadUrl = null, shownSize = [640, 640];
// The camera the server framed (its X-Camera header) while `camera.fit` is on: the lights' marks use
// it, and dragging the image starts from it.
let fitted = null;
const renderer = new LiveRenderer({
  getScene,
  show: showFrame,
  fail: showFailure,
  busy: (on, kind) => { if (on) view.dataset.busy = kind; else { delete view.dataset.busy; $("upload").hidden = true; } },
  progress: showUpload,
});
// A large body (a model) going out: how much of it, in the status line and a bar.
function showUpload(sent, total, done) {
  const bar = $("upload");
  bar.hidden = done;
  bar.max = total; bar.value = sent;
  $("status").textContent = done ? `Uploaded ${megabytes(total)}; rendering…` : `Uploading ${(sent / 1e6).toFixed(1)} of ${megabytes(total)}…`;
}
// A pointer down on a slider or the image is a drag: previews stream until it comes up.
document.addEventListener("pointerdown", (e) => { edits.begin(); if (e.target.matches?.('input[type="range"]')) renderer.hold(); });
window.addEventListener("pointerup", () => { renderer.release(); edits.end(); });
window.addEventListener("pointercancel", () => { renderer.release(); edits.end(); });
const overlay = new Overlay($("stage"), $("show-lights"));
// The corner grip: the scene at the size the image is dragged to.
const sceneSize = () => [Number(scene.width) || 512, Number(scene.height) || 512];
const resizer = new ViewResizer({ stage: $("stage"), view, getSize: sceneSize, onResize: (w, h) => {
  scene.width = w; scene.height = h;
  form.build(); changed("size"); renderer.edit(0);
} });

async function showFrame(res) {
  if (res.seq < shownSeq) return;  // an older answer than the one on screen
  const url = URL.createObjectURL(res.blob);
  view.src = url;
  try { await view.decode(); } catch {
    if (view.src === url) showFailure({ text: "The image could not be decoded." });
    URL.revokeObjectURL(url);
    return;
  }
  if (res.seq < shownSeq) return;
  shownSeq = res.seq;
  const prevShown = shownUrl;
  shownUrl = url;
  if (res.kind === "full") {
    const old = downloadUrl;
    downloadUrl = url;
    if (old && old !== prevShown) URL.revokeObjectURL(old);
  }
  if (prevShown && prevShown !== downloadUrl) URL.revokeObjectURL(prevShown);
  shownSize = res.size;
  readFitted(res.response.headers.get("X-Camera"));
  $("upload").hidden = true;
  frames += 1;
  view.dataset.frames = String(frames);
  form.clearErrors();
  $("general-error").hidden = true;
  const [w, h] = res.size;
  if (res.kind === "full") {
    renders += 1;
    view.dataset.renders = String(renders);
    view.dataset.state = "ok";
    const fmt = getPath(scene, "output.format") || "png";
    $("download").href = url;
    $("download").download = `shaded.${fmt === "jpeg" ? "jpg" : fmt}`;
    $("status").textContent = `Rendered ${w}×${h} in ${res.ms.toFixed(0)} ms (round trip).`;
    showWarnings($("render-warnings"), readWarnings(res.response.headers.get("X-Render-Warnings")));
    showTiming(res.response.headers.get("Server-Timing"), res.response.headers.get("X-Render-Features"));
  } else {
    view.dataset.state = "preview";
    $("status").textContent = `Preview at ${view.naturalWidth}×${view.naturalHeight} (a quarter of the pixels) in ${res.ms.toFixed(0)} ms; the full ${w}×${h} follows when you let go.`;
  }
  fitView();
  drawLabels();
  resizer.label();
  if (res.kind === "full") { equation.update(); explainer.refresh(); }
}

// The service's warnings (X-Render-Warnings): what the scene asks for that the image does not show.
function showWarnings(box, lines) {
  box.replaceChildren(...lines.map((l) => el("p", { class: "note-warn" }, l)));
  box.hidden = lines.length === 0;
}

function showFailure(res) {
  view.dataset.state = "error";
  $("upload").hidden = true;
  const box = $("general-error");
  if (res.detail) {
    const lines = form.showErrors(res.detail);
    $("status").textContent = `The scene is not valid (${lines.length} problem${lines.length === 1 ? "" : "s"}); the image is the last valid one.`;
    box.replaceChildren(...lines.map((l) => el("p", {}, l.text)));
    box.hidden = false;
    return;
  }
  $("status").textContent = "The image is the last one rendered.";
  box.replaceChildren(el("p", {}, res.response ? httpProblem(res.response.status, res.text) : res.text));
  box.hidden = false;
}

// A non-422 answer in a sentence: the service's own `detail` when it sent one.
function httpProblem(status, text) {
  let detail = text;
  try { const j = JSON.parse(text); if (typeof j.detail === "string") detail = j.detail; } catch { /* not JSON: the text itself */ }
  const what = { 413: "The scene is too large to send", 429: "Too many requests", 503: "The server is busy", 504: "The render took too long" }[status];
  return `${what || `The server answered ${status}`}: ${String(detail).slice(0, 300)}`;
}

// The image's size on the page: its own pixels, smaller where the column (or, on a phone, the part
// of the screen it is pinned to) has less room. Previews are drawn at the full frame's size.
const phone = matchMedia("(max-width: 860px)");
const wide = matchMedia("(min-width: 1280px)");     // the image in a column of its own (playground.css)
function fitView() {
  const [w, h] = shownSize;
  const beside = $("labels-beside");
  const besideW = beside.hidden ? 0 : beside.offsetWidth + 8;
  const room = (phone.matches ? $("viewer").clientWidth : wide.matches ? wideRoom() : $("top").clientWidth) - besideW - 2;
  const tall = phone.matches ? 0.4 * innerHeight : Math.max(240, innerHeight - (wide.matches ? 110 : 160));
  const k = Math.min(1, Math.max(16, room) / w, tall / h);
  const [cssW, cssH] = [`${Math.round(w * k)}px`, `${Math.round(h * k)}px`];
  if (view.style.width !== cssW) view.style.width = cssW;
  if (view.style.height !== cssH) view.style.height = cssH;
  $("labels-below").style.width = cssW;
  $("labels-beside").style.height = cssH;
  drawOverlay();          // its glyphs are sized in the page's pixels
}
// The image's column on a wide screen: what the controls and the side column's least width leave.
function wideRoom() {
  const main = document.querySelector("main");
  const cs = getComputedStyle(main);
  const rem = parseFloat(getComputedStyle(document.documentElement).fontSize);
  return main.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight) - $("controls").offsetWidth
    - 19 * rem - 2 * parseFloat(cs.columnGap);
}
window.addEventListener("resize", () => { fitView(); fitLabels(); });

function drawLabels() {
  const { below, beside } = placeLabels(scene, labelSpec);
  const put = (box, items, prop) => {
    box.replaceChildren(...items.map((l) => { const s = el("span", {}, l.text); s.style[prop] = `${(100 * l.at).toFixed(2)}%`; return s; }));
    box.hidden = items.length === 0;
  };
  put($("labels-below"), below, "left");
  put($("labels-beside"), beside, "top");
  fitView();
  fitLabels();
}

// Labels below the image get the room between their neighbours, wrapping (and, for a long word,
// shrinking) where it is narrow (a phone); the row grows to hold them.
function fitLabels() {
  const box = $("labels-below");
  if (box.hidden) return;
  const spans = [...box.children];
  const at = spans.map((s) => parseFloat(s.style.left) / 100).sort((a, b) => a - b);
  const gap = at.length > 1 ? Math.min(...at.slice(1).map((x, i) => x - at[i])) : 1;
  const room = Math.max(40, gap * view.getBoundingClientRect().width - 12);
  box.style.fontSize = "";
  for (const s of spans) s.style.maxWidth = `${Math.round(room)}px`;
  // A word wider than the room: a smaller type, down to two thirds.
  const widest = Math.max(...spans.map((s) => s.scrollWidth));
  if (widest > room) box.style.fontSize = `${Math.max(0.66, room / widest).toFixed(2)}em`;
  box.style.height = `${Math.max(...spans.map((s) => s.offsetHeight)) + 6}px`;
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

// The scene as the image shows it: with the framed camera while `camera.fit` is on.
function viewScene() {
  const c = scene.camera;
  return c && typeof c === "object" && c.fit && fitted ? { ...scene, camera: { ...c, ...fitted } } : scene;
}
function drawOverlay() { overlay.draw(viewScene()); }
function readFitted(header) {
  let used = null;
  try { used = header ? JSON.parse(header) : null; } catch { /* no camera: nothing framed */ }
  fitted = used && Array.isArray(used.position) && Array.isArray(used.target) ? used : null;
  if (fitted) drawOverlay();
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
function readJson() {
  jsonTimer = null;
  let parsed;
  try { parsed = JSON.parse(jsonBox.value); } catch (e) {
    $("json-error").hidden = false; $("json-error").textContent = `Not valid JSON: ${e.message}. The image shows the last valid scene; your text stays here to fix.`; return false;
  }
  if (!parsed || typeof parsed !== "object" || Array.isArray(parsed)) {
    $("json-error").hidden = false; $("json-error").textContent = "The scene must be a JSON object."; return false;
  }
  $("json-error").hidden = true;
  scene = parsed;
  edits.commit(scene, "json");
  drawOverlay();
  form.build();
  form.refresh();
  markStale();
  forgetSharedScene();
  renderer.edit(0);
  return true;
}
jsonBox.addEventListener("input", () => { clearTimeout(jsonTimer); jsonTimer = setTimeout(readJson, 250); });
// Leaving the box takes the edit at once, so a click right after typing does not lose it; text that is
// not a valid scene stays as typed, with its message, until it is fixed (or a control changes the scene).
jsonBox.addEventListener("blur", () => {
  let ok = $("json-error").hidden;
  if (jsonTimer) { clearTimeout(jsonTimer); jsonTimer = null; ok = readJson(); }
  if (ok) showJson();
});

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
  // The preset's name goes with its scene, so that the link opens with its lesson and labels.
  const hash = (lessonPreset ? `#preset=${encodeURIComponent(lessonPreset)}&` : "#") + "scene=" + encodeURIComponent(JSON.stringify(scene));
  history.replaceState(null, "", hash);
  copyText(location.href, hash.length > 64000 ? "The link (long: it holds uploaded images)" : "The link");
});
function readHash() {
  const m = location.hash.match(HASH);
  if (!m) return null;
  try { const s = JSON.parse(decodeURIComponent(m[2])); return s && typeof s === "object" ? s : null; }
  catch { return null; }
}
// The preset a shared link's scene came from (its lesson), or null.
function hashPreset() {
  const m = location.hash.match(HASH);
  return m && m[1] ? decodeURIComponent(m[1]) : null;
}
// A shared link's scene stays in the address only until the scene changes: a reload then shows
// what the user chose, not the old link.
function forgetSharedScene() {
  if (HASH.test(location.hash)) history.replaceState(null, "", location.pathname + location.search);
}
window.addEventListener("hashchange", () => {
  const s = readHash();
  if (s) { scene = s; homeCamera = structuredClone(s.camera ?? null); edits.reset(s); drawOverlay(); form.build(); showJson(); renderer.edit(0); }
});

// ---------- camera: drag to orbit, shift-drag (or right button) to pan, wheel to zoom; keys too ----------
const round = (a) => a.map((x) => Math.round(x * 1000) / 1000);
function cam() {
  scene.camera = scene.camera && typeof scene.camera === "object" ? scene.camera : {};
  const c = scene.camera;
  // A framed camera moves on from where the server put it: its position (and height) are taken
  // over, and fit turned off, so that zooming changes the distance.
  if (c.fit && fitted) {
    c.position = round(fitted.position); c.target = round(fitted.target);
    if (typeof fitted.height === "number") c.height = fitted.height;
    delete c.fit; delete c.margin;
    fitted = null;
  }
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
function cameraMoved() { changed("camera"); renderer.live(); }
$("reset-camera").addEventListener("click", () => {
  if (homeCamera) scene.camera = structuredClone(homeCamera); else delete scene.camera;
  changed(); renderer.edit(0);
});

const stage = $("stage");
// A press that does not move explains the pixel under it; one that moves past CLICK_SLOP_PX orbits.
const equation = new EquationPanel($("equation"), getScene);
const explainer = new Explainer({ stage, view, root: $("explain"), getScene, problem: httpProblem, onObject: (i) => equation.showObject(i) });
let drag = null;
// Touches on the image: one finger orbits (as a mouse drag), two pan by their midpoint and zoom by
// their spread (a pinch).
const touches = new Map();
let pinch = null;
const spread = () => { const [a, b] = [...touches.values()]; return { d: Math.hypot(a.x - b.x, a.y - b.y), x: (a.x + b.x) / 2, y: (a.y + b.y) / 2 }; };
stage.addEventListener("pointerdown", (e) => {
  if (e.pointerType === "touch") {
    touches.set(e.pointerId, { x: e.clientX, y: e.clientY });
    if (touches.size === 2) { pinch = spread(); drag = null; stage.setPointerCapture(e.pointerId); e.preventDefault(); return; }
  }
  drag = { x: e.clientX, y: e.clientY, x0: e.clientX, y0: e.clientY, moved: false, button: e.button, pan: e.shiftKey || e.button === 2 };
  stage.setPointerCapture(e.pointerId);
  renderer.hold();
  e.preventDefault();
});
const untouch = (e) => { touches.delete(e.pointerId); if (touches.size < 2) pinch = null; };
stage.addEventListener("pointercancel", (e) => { untouch(e); drag = null; });
stage.addEventListener("pointermove", (e) => {
  if (touches.has(e.pointerId)) touches.set(e.pointerId, { x: e.clientX, y: e.clientY });
  if (pinch && touches.size === 2) {
    const now = spread();
    if (now.d > 0 && pinch.d > 0) zoom(pinch.d / now.d);
    pan((now.x - pinch.x) / stage.clientWidth, (now.y - pinch.y) / stage.clientHeight);
    pinch = now;
    return;
  }
  if (!drag) return;
  if (!drag.moved && Math.hypot(e.clientX - drag.x0, e.clientY - drag.y0) < CLICK_SLOP_PX) return;
  drag.moved = true;
  const dx = (e.clientX - drag.x) / stage.clientWidth, dy = (e.clientY - drag.y) / stage.clientHeight;
  drag.x = e.clientX; drag.y = e.clientY;
  if (drag.pan) pan(dx, dy); else orbit(dx * Math.PI, dy * Math.PI);
});
stage.addEventListener("pointerup", (e) => {
  const wasPinch = !!pinch;
  untouch(e);
  if (!wasPinch && drag && !drag.moved && drag.button === 0) explainer.click(e);
  drag = null;
});
stage.addEventListener("contextmenu", (e) => e.preventDefault());
stage.addEventListener("wheel", (e) => { e.preventDefault(); zoom(Math.exp(e.deltaY * 0.001)); }, { passive: false });
stage.addEventListener("keydown", (e) => {
  if (explainer.key(e)) { e.preventDefault(); return; }
  const step = 0.05;
  const keys = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, -step], ArrowDown: [0, step] };
  if (keys[e.key]) { const [x, y] = keys[e.key]; if (e.shiftKey) pan(x, y); else orbit(x * Math.PI, y * Math.PI); }
  else if (e.key === "+" || e.key === "=") zoom(0.9);
  else if (e.key === "-") zoom(1 / 0.9);
  else return;
  e.preventDefault();
});

// ---------- undo and redo: buttons, Ctrl+Z and Ctrl+Shift+Z (or Ctrl+Y) ----------
function restore(s) {
  if (!s) return;
  scene = s;
  form.build(); changed(); drawLabels();
  renderer.edit(0);
}
$("undo").addEventListener("click", () => restore(edits.undo()));
$("redo").addEventListener("click", () => restore(edits.redo()));
document.addEventListener("keydown", (e) => {
  // Text boxes outside the controls (the JSON, the sweep) keep their own text undo.
  if (!(e.ctrlKey || e.metaKey) || e.altKey || (e.target.matches?.("input, textarea") && !form.root.contains(e.target))) return;
  const k = e.key.toLowerCase();
  const redo = (k === "z" && e.shiftKey) || (k === "y" && !e.shiftKey);
  if (!redo && !(k === "z" && !e.shiftKey)) return;
  e.preventDefault();
  restore(redo ? edits.redo() : edits.undo());
});

// ---------- presets ----------
let presets = [];
let lessonPreset = null;     // the preset whose lesson the page shows (a shared link carries it)
async function loadPresetList() {
  const r = await fetch("/presets");
  presets = await r.json();
  $("preset").append(...presets.map((p) => el("option", { value: p.name }, p.title)));
  showLesson(presets.find((p) => p.name === sharedPreset) || null);
}
// A preset's title, text and labels beside the scene (the scene itself stays as it is).
function showLesson(info) {
  lessonPreset = info ? info.name : null;
  $("lesson-title").textContent = info ? info.title : "Your scene";
  $("preset-description").textContent = info ? info.description : INTRO;
  labelSpec = info && info.labels ? info.labels : null;
  if (info) $("preset").value = info.name;
  drawLabels();
}
$("preset").addEventListener("change", async () => {
  const name = $("preset").value;
  const info = presets.find((p) => p.name === name);
  lessonPreset = info ? info.name : null;
  $("lesson-title").textContent = info ? info.title : "Your scene";
  $("preset-description").textContent = info ? info.description : INTRO;
  if (!name) return;
  const r = await fetch(`/presets/${encodeURIComponent(name)}`);
  if (!r.ok) { showFailure({ text: `The preset ${name} could not be loaded (HTTP ${r.status}).` }); return; }
  scene = await r.json();
  homeCamera = structuredClone(scene.camera ?? null);
  edits.reset(scene);
  drawOverlay();
  labelSpec = info && info.labels ? info.labels : null;
  form.pendingImage.clear();
  resetSweep(info && info.sweep);
  clearResults();
  forgetSharedScene();
  form.build(); showJson(); renderer.full();
  drawLabels();
  // A preset that compares states shows them at once: the strip renders its sweep.
  if (info && info.sweep) runStrip();
});

// ---------- side by side: one parameter swept over a few values ----------
const DEFAULT_SWEEP = { path: $("sweep-path").value, values: $("sweep-values").value.split(/,\s*/) };
function resetSweep(sweep) {
  const s = sweep || DEFAULT_SWEEP;
  $("sweep-preset").value = "";
  $("sweep-path").value = s.path;
  $("sweep-values").value = s.values.join(", ");
}
function clearResults() {
  if (stripCtl) stripCtl.abort();
  if (compareCtl) compareCtl.abort();
  $("strip").replaceChildren(); $("strip-status").textContent = ""; $("strip-status").classList.remove("err");
  $("compare").replaceChildren(); delete $("compare").dataset.state;
  $("compare-status").textContent = "Renders the scene on the GPU path and with the exact float64 reference, and shows both, their difference and the error figures.";
  for (const id of ["strip-panel", "compare-panel"]) $(id).classList.remove("stale");
}
// Results of an earlier scene say so once the scene changes.
function markStale() {
  if ($("strip").childElementCount) $("strip-panel").classList.add("stale");
  if ($("compare").childElementCount) $("compare-panel").classList.add("stale");
}

$("sweep-preset").append(...SWEEPS.map((s, i) => el("option", { value: String(i) }, s.label)));
$("sweep-preset").addEventListener("change", () => {
  const s = SWEEPS[Number($("sweep-preset").value)];
  if (s) { $("sweep-path").value = s.path; $("sweep-values").value = s.values.join(", "); }
});

// The short name of the field at `path` for captions ("k_d"), from the controls' descriptions.
function shortName(path) {
  const f = form.fields.get(path);
  return f ? f.d.short || f.d.label : path;
}

// Why a sweep path cannot be set in this scene (an index past the end of a list), or null.
function pathProblem(path) {
  let o = scene;
  const ps = path.split(".");
  if (!path || ps.some((p) => p === "")) return "Enter a parameter path such as objects.0.material.diffuse.";
  for (let i = 0; i < ps.length - 1; i++) {
    const p = ps[i];
    if (Array.isArray(o)) {
      if (!/^\d+$/.test(p)) return `${ps.slice(0, i).join(".")} is a list: follow it with a number (0 to ${o.length - 1}).`;
      if (Number(p) >= o.length) return `${ps.slice(0, i + 1).join(".")} does not exist: the scene's ${ps[i - 1] || "list"} are numbered 0 to ${o.length - 1}.`;
    }
    o = o && typeof o === "object" ? o[/^\d+$/.test(p) ? Number(p) : p] : undefined;
    if (o == null) break;
  }
  return null;
}

// A 422 that names a field the sweep path invented: "names no field", with a suggestion.
function unknownFieldMessage(path, groups) {
  const g = groups.find((x) => x.errors.some((e) => e.type === "extra_forbidden"));
  if (!g) return null;
  const bad = g.path[g.path.length - 1];
  const parent = g.path.slice(0, -1).join(".");
  const guess = didYouMean(bad, [...new Set(form.namesUnder(parent))]);
  return `The sweep path ${path} names no field: “${bad}” is not a field of ${parent || "the scene"}${guess ? ` (did you mean “${guess}”?)` : ""}.`;
}

let stripCtl = null;
$("strip-run").addEventListener("click", () => { runStrip(); $("strip-status").scrollIntoView({ block: "nearest", inline: "nearest" }); });
new AnimationPlayer({ getScene, describe: httpProblem });   // "Play": the sweep as an animation
async function runStrip() {
  if (stripCtl) stripCtl.abort();
  const ctl = (stripCtl = new AbortController());
  const path = $("sweep-path").value.trim();
  const values = $("sweep-values").value.split(",").map((s) => s.trim()).filter(Boolean)
    .map((s) => (Number.isFinite(Number(s)) ? Number(s) : s));
  const strip = $("strip");
  const status = $("strip-status");
  strip.replaceChildren();
  $("strip-panel").classList.remove("stale");
  $("strip-panel").open = true;
  status.classList.remove("err");
  const problem = pathProblem(path) || (values.length ? null : "Enter the values to compare, separated by commas.");
  if (problem) { status.classList.add("err"); status.textContent = problem; return; }
  const name = shortName(path);
  status.textContent = `Rendering ${values.length} images…`;
  const base = structuredClone(scene);
  const w = Number(base.width) || 512, h = Number(base.height) || 512;
  const k = Math.min(1, 320 / Math.max(w, h));
  let shown = 0;
  for (const v of values) {
    const s = structuredClone(base);
    s.width = Math.max(1, Math.round(w * k)); s.height = Math.max(1, Math.round(h * k));
    setPath(s, path, v);
    // The shading sweep sets every object's own mode, as the lecture's figure does.
    if (path === "shading" && Array.isArray(s.objects)) s.objects.forEach((o) => { if (o && typeof o === "object") o.shading = v; });
    const caption = sweepCaption(path, v, name);
    const fig = el("figure", { "data-value": JSON.stringify(v) }, el("figcaption", {}, caption));
    strip.append(fig);
    try {
      const r = await fetch("/render", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(s), signal: ctl.signal });
      if (r.status === 422) {
        const detail = (await r.json()).detail;
        const groups = groupErrors(detail);
        const unknown = unknownFieldMessage(path, groups);
        if (unknown) { strip.replaceChildren(); status.classList.add("err"); status.textContent = unknown; return; }
        const mine = groups.find((g) => g.key === path);
        fig.append(el("p", { class: "err" }, mine ? `${caption}: ${describe(mine.errors)}` : `${caption} makes the scene invalid: ${detailLine(detail)}`));
        continue;
      }
      if (!r.ok) { fig.append(el("p", { class: "err" }, httpProblem(r.status, await r.text()))); continue; }
      const warnings = readWarnings(r.headers.get("X-Render-Warnings"));
      const url = URL.createObjectURL(await r.blob());
      fig.prepend(el("img", { src: url, alt: `The scene with ${caption}` }));
      for (const line of warnings) fig.append(el("p", { class: "note-warn strip-warning" }, line));
      shown += 1;
    } catch (e) { if (e.name === "AbortError") return; fig.append(el("p", { class: "err" }, `Request failed: ${e.message}`)); }
  }
  if (stripCtl === ctl) status.textContent = `${shown} of ${values.length} images: ${name} = ${values.join(", ")}.`;
}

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
// "Shrink to fit": the scene at the largest size the reference takes (the server's `ctx.fit_width` and
// `fit_height`), rendered and compared again.
function shrinkToFit(width, height) {
  scene.width = width;
  scene.height = height;
  changed();
  renderer.edit(0);
  runCompare(scene);
}

let compareCtl = null;
// The button is beside the image, the result further down its column: the result is brought into view
// (the image, pinned, stays in view too).
$("compare-run").addEventListener("click", () => { runCompare(scene); $("compare-panel").scrollIntoView({ block: "start", inline: "nearest" }); });
async function runCompare(sc) {
  if (compareCtl) compareCtl.abort();
  const ctl = (compareCtl = new AbortController());
  const out = $("compare");
  const panel = $("compare-panel");
  panel.open = true;
  panel.classList.remove("stale");
  out.replaceChildren();
  out.dataset.state = "loading";
  $("compare-run").setAttribute("aria-busy", "true");
  const status = $("compare-status");
  status.classList.remove("err");
  status.textContent = "Comparing (the float64 reference renderer is slow on large images)…";
  panel.scrollIntoView({ block: "nearest" });
  const done = (state, text, ...extra) => {
    if (compareCtl !== ctl) return;
    out.dataset.state = state; $("compare-run").removeAttribute("aria-busy");
    status.classList.toggle("err", state === "error");
    status.replaceChildren(text, ...extra);
  };
  let r, c;
  try {
    r = await fetch("/render/compare", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(sc), signal: ctl.signal });
    if (r.status === 404) { done("error", "This server has no POST /render/compare (404): the reference renderer is not part of this version of the service."); return; }
    if (r.status === 422) {
      const detail = (await r.json()).detail;
      // The reference's own bounds (rays, mesh triangles, the priced cost of its meshes), not the scene's.
      const big = Array.isArray(detail) && detail.find((e) => e.type === "reference_too_large" || e.type === "reference_too_costly");
      if (big) {
        // The server's words say which limit and by how much; its ctx, the largest size that fits.
        const fit = big.ctx || {};
        const shrink = Number.isInteger(fit.fit_width) && Number.isInteger(fit.fit_height) && el("button",
          { type: "button", id: "compare-shrink", onclick: () => shrinkToFit(fit.fit_width, fit.fit_height) },
          `Shrink to fit (${fit.fit_width} × ${fit.fit_height})`);
        done("error", `Too big for the exact reference: ${big.msg}. The image above is unaffected.`, ...(shrink ? [" ", shrink] : []));
        return;
      }
      done("error", `The scene is not valid, so there is nothing to compare: ${detailLine(detail)}.`);
      return;
    }
    if (!r.ok) { done("error", httpProblem(r.status, await r.text())); return; }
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
  const table = (id, m, what) => el("table", { class: "metrics", id },
    el("caption", {}, `${what} (0–1 scale). Interior leaves out the `,
      `${pct(m.masked_share)} of pixels on silhouettes and part boundaries`,
      m.shadow_state_wrong == null ? "." : `; the shadow state differs on ${pct(m.shadow_state_wrong)} of pixels.`),
    el("thead", {}, el("tr", {}, ...["pixels", "RMSE", "PSNR (dB)", "max", "> 1/255", "> 8/255"].map((h) => el("th", { scope: "col" }, h)))),
    el("tbody", {}, rowOf("all", m.all), rowOf("interior", m.interior)));
  const same = c.same_tessellation;
  out.append(table("compare-exact", c.metrics, same
    ? "Against the exact surface, the limit of infinite tessellation: what the tessellation (segments, rings) costs"
    : "Error of the GPU render against the reference"));
  if (same) {
    // Flat and Gouraud are defined on the polygons: the reference on the object's own polygons is
    // what the GPU should match; the table above is what more segments would win.
    out.append(el("div", { class: "strip compare-strip", id: "compare-same" },
      fig("reference-polygons", same.reference.image, "Reference on the same polygons", `${ms(same.reference.ms)} ms`),
      fig("difference-polygons", same.difference.image, "Difference", `max ${(same.difference.max_error * 255).toFixed(1)}/255`, [heatLegend()])));
    out.append(table("compare-polygons", same.metrics,
      "Against the same tessellation (the polygons the GPU draws): what the GPU's rasterisation costs"));
  }
  done("ok", `Compared at ${sc.width} × ${sc.height}. Features: ${c.features.join(", ")}`);
}

// ---------- a model file: the Open model picker, files dropped onto the image ----------
const opener = new ModelOpener({
  stage, button: $("open-model"), input: $("open-model-files"), note: $("model-note"),
  place: placeModel, holds: (i, data) => Array.isArray(scene.objects) && scene.objects[i]?.data === data,
});
// A model's mesh fields into the scene. As the scene's only object (index null), framed by the
// camera (its direction kept; the near and far planes automatic); else as object `index`'s
// geometry, its other fields kept. No material is written: the file's own are used.
function placeModel(mesh, index) {
  fitted = null;
  if (index == null) {
    const { near, far, margin, fit, ...keep } = scene.camera && typeof scene.camera === "object" ? scene.camera : {};
    scene.camera = { ...keep, fit: true };
    homeCamera = structuredClone(scene.camera);
    scene.objects = [withGeometry({}, mesh)];
    labelSpec = null;
    lessonPreset = null;
    index = 0;
  } else {
    if (!Array.isArray(scene.objects)) scene.objects = [];
    scene.objects[index] = withGeometry(scene.objects[index], mesh);
  }
  form.build();
  form.reveal(`objects.${index}`);
  changed();
  drawLabels();
  renderer.edit(0);
  return index;
}

// ---------- start ----------
drawOverlay();
form.build();
showJson();
equation.update();
renderer.full();
loadPresetList().catch((e) => { $("preset-description").textContent = `Presets unavailable: ${e.message}`; });
