// Builds the controls from the field description, binds each to a path in the scene,
// and shows 422 errors at the control their `loc` names.
import * as F from "./fields.js";

// ---- paths: "objects.0.material.shininess" ----
const parts = (path) => path.split(".").map((p) => (/^\d+$/.test(p) ? Number(p) : p));
export function getPath(obj, path) {
  let o = obj;
  for (const p of parts(path)) { if (o == null || typeof o !== "object") return undefined; o = o[p]; }
  return o;
}
export function setPath(obj, path, value) {
  const ps = parts(path);
  let o = obj;
  ps.slice(0, -1).forEach((p, i) => {
    if (o[p] == null || typeof o[p] !== "object") o[p] = typeof ps[i + 1] === "number" ? [] : {};
    o = o[p];
  });
  const last = ps[ps.length - 1];
  if (value === undefined) { if (Array.isArray(o)) o[last] = null; else delete o[last]; } else o[last] = value;
}
const idOf = (path) => "c-" + path.replace(/[^\w]+/g, "-");

// A box's text as the value sent: a number when it reads as one, else the text itself,
// so the server (the only validator) names what is wrong.
function parseNumber(text) {
  const t = text.trim();
  if (t === "") return null;
  const n = Number(t);
  return Number.isFinite(n) ? n : t;
}
const fmt = (x) => (typeof x === "number" ? String(Math.round(x * 1e6) / 1e6) : x == null ? "" : String(x));
function parseList(text) {
  const items = text.split(/[,\s]+/).filter((s) => s !== "").map(parseNumber);
  return items.length === 1 ? items[0] : items;
}
const clamp01 = (x) => Math.min(1, Math.max(0, Number(x) || 0));
const toHex = (c) => "#" + (Array.isArray(c) ? c : [c, c, c]).map((x) => Math.round(clamp01(x) * 255).toString(16).padStart(2, "0")).join("");
const fromHex = (h) => [1, 3, 5].map((i) => Math.round((parseInt(h.slice(i, i + 2), 16) / 255) * 1000) / 1000);

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v; else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else if (v !== undefined && v !== null && v !== false) e.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children) if (c != null) e.append(c);
  return e;
}
export { el };

export class Form {
  constructor(root, { getScene, onChange, onStructure }) {
    this.pendingImage = new Set();
    this.root = root; this.getScene = getScene; this.onChange = onChange; this.onStructure = onStructure;
    this.updaters = [];
  }

  // ---- one control row for one field ----
  field(base, d) {
    const path = base ? `${base}.${d.key}` : d.key;
    const id = idOf(path);
    const current = () => { const v = getPath(this.getScene(), path); return v === undefined ? d.def : v; };
    const set = (v) => { setPath(this.getScene(), path, v); this.onChange(path); };
    const err = el("p", { class: "err", id: id + "-err", "data-err-for": path, hidden: true });
    const row = el("div", { class: `row kind-${d.kind}`, "data-path": path });
    const label = el("label", { for: id }, d.label);
    let update;
    if (d.kind === "num" || d.kind === "int" || d.kind === "coef") {
      const slider = el("input", { type: "range", min: d.min, max: d.max, step: d.step, "aria-label": d.label + " slider", id: id + "-range", tabindex: 0 });
      const box = el("input", { type: d.kind === "coef" ? "text" : "number", id, step: d.step, "data-path": path, "aria-describedby": err.id, inputmode: "decimal" });
      slider.addEventListener("input", () => { const v = Number(slider.value); box.value = fmt(v); set(v); });
      box.addEventListener("input", () => { const v = d.kind === "coef" ? parseList(box.value) : parseNumber(box.value); if (typeof v === "number") slider.value = v; set(v); });
      update = () => { const v = current(); if (document.activeElement !== box) box.value = Array.isArray(v) ? v.map(fmt).join(", ") : fmt(v); slider.value = Array.isArray(v) ? v.reduce((a, b) => a + Number(b), 0) / v.length : Number(v); };
      row.append(label, el("div", { class: "pair" }, slider, box));
    } else if (d.kind === "select") {
      const sel = el("select", { id, "data-path": path, "aria-describedby": err.id },
        ...d.options.map((o) => el("option", { value: o === null ? "" : String(o) }, o === null ? d.none : String(o))));
      sel.addEventListener("change", () => {
        const raw = sel.value; const o = d.options.find((x) => String(x ?? "") === raw);
        set(o === null ? undefined : o);
      });
      update = () => { const v = current(); sel.value = v == null ? "" : String(v); };
      row.append(label, sel);
    } else if (d.kind === "bool") {
      const box = el("input", { type: "checkbox", id, "data-path": path, "aria-describedby": err.id });
      box.addEventListener("change", () => set(box.checked));
      update = () => { box.checked = !!current(); };
      row.append(el("span", { class: "check" }, box, label));
    } else if (d.kind === "color" || d.kind === "optcolor") {
      const pick = el("input", { type: "color", id: id + "-pick", "aria-label": d.label + " picker" });
      const box = el("input", { type: "text", id, "data-path": path, "aria-describedby": err.id, spellcheck: "false" });
      const parts = [pick, box];
      let auto;
      if (d.kind === "optcolor") {
        auto = el("input", { type: "checkbox", id: id + "-auto" });
        parts.push(el("span", { class: "check" }, auto, el("label", { for: id + "-auto" }, d.auto)));
        auto.addEventListener("change", () => set(auto.checked ? undefined : [1, 1, 1]));
      }
      pick.addEventListener("input", () => { const c = fromHex(pick.value); box.value = c.join(", "); set(c); });
      box.addEventListener("input", () => { const v = parseList(box.value); if (Array.isArray(v) || typeof v === "number") pick.value = toHex(v); set(v); });
      update = () => {
        const v = current();
        if (auto) { auto.checked = v == null; pick.disabled = box.disabled = v == null; }
        if (document.activeElement !== box) box.value = v == null ? "" : Array.isArray(v) ? v.map(fmt).join(", ") : fmt(v);
        if (v != null) pick.value = toHex(v);
      };
      row.append(label, el("div", { class: "pair" }, ...parts));
    } else if (d.kind === "vec2" || d.kind === "vec3") {
      const n = d.kind === "vec2" ? 2 : 3;
      const names = d.labels || ["x", "y", "z"].slice(0, n);
      const boxes = names.map((c, i) => el("input", { type: "number", step: "any", id: i === 0 ? id : `${id}-${i}`, "data-path": `${path}.${i}`, "aria-label": `${d.label} ${c}`, "aria-describedby": err.id }));
      boxes.forEach((b, i) => b.addEventListener("input", () => {
        const v = [...(Array.isArray(current()) ? current() : d.def)]; v[i] = parseNumber(b.value); set(v);
      }));
      update = () => { const v = current(); boxes.forEach((b, i) => { if (document.activeElement !== b) b.value = fmt(Array.isArray(v) ? v[i] : v); }); };
      row.append(el("span", { class: "lbl", id: id + "-lbl" }, d.label), el("div", { class: "vec", role: "group", "aria-labelledby": id + "-lbl" }, ...boxes));
    } else if (d.kind === "optnum") {
      const box = el("input", { type: "number", step: "any", id, "data-path": path, "aria-describedby": err.id });
      const auto = el("input", { type: "checkbox", id: id + "-auto" });
      auto.addEventListener("change", () => set(auto.checked ? undefined : 1));
      box.addEventListener("input", () => set(parseNumber(box.value)));
      update = () => { const v = current(); auto.checked = v == null; box.disabled = v == null; if (document.activeElement !== box) box.value = fmt(v); };
      row.append(label, el("div", { class: "pair" }, box, el("span", { class: "check" }, auto, el("label", { for: id + "-auto" }, d.auto))));
    } else if (d.kind === "file") {
      const input = el("input", { type: "file", id, accept: d.accept, "data-path": path, "aria-describedby": err.id });
      input.addEventListener("change", () => readDataUri(input.files[0], (uri) => { set(uri); this.onStructure(); }));
      update = () => {};
      row.append(label, input);
    }
    row.append(err);
    this.updaters.push(update);
    update();
    return row;
  }

  group(title, base, fields, key = base || title, extra = []) {
    const body = fields.map((d) => this.field(base, d));
    return section(title, key, [...body, ...extra]);
  }

  // ---- the whole form ----
  build() {
    const open = new Set([...this.root.querySelectorAll("details[open]")].map((d) => d.dataset.key));
    const first = !this.root.firstChild;
    const focusId = document.activeElement && this.root.contains(document.activeElement) ? document.activeElement.id : null;
    this.updaters = [];
    const s = this.getScene();
    const out = [
      this.group("Scene", "", F.SCENE, "scene"),
      this.group("Camera", "camera", F.CAMERA),
      this.lights(s),
      this.objects(s),
      this.group("Shadows", "shadows", F.SHADOWS),
      this.group("Output", "output", F.OUTPUT),
    ];
    this.root.replaceChildren(...out);
    for (const d of this.root.querySelectorAll("details")) {
      if (first ? ["scene", "lights", "objects", "objects.0", "objects.0.material"].includes(d.dataset.key) : open.has(d.dataset.key)) d.open = true;
    }
    if (focusId) document.getElementById(focusId)?.focus();
  }

  sync() { for (const u of this.updaters) u(); }

  lights(s) {
    const lights = Array.isArray(s.lights) ? s.lights : null;
    const items = (lights || []).map((l, i) => {
      const type = l && l.type in F.LIGHT_TYPES ? l.type : null;
      const typeSel = el("select", { id: idOf(`lights.${i}.type`), "data-path": `lights.${i}.type` },
        ...Object.keys(F.LIGHT_TYPES).map((t) => el("option", { value: t, selected: t === type }, t)));
      typeSel.addEventListener("change", () => { s.lights[i] = convertLight(l, typeSel.value); this.onStructure(); });
      const remove = el("button", { type: "button", class: "small", onclick: () => { s.lights.splice(i, 1); this.onStructure(); } }, `Remove light ${i + 1}`);
      const head = el("div", { class: "row", "data-path": `lights.${i}` }, el("label", { for: typeSel.id }, "Type"), typeSel,
        el("p", { class: "err", "data-err-for": `lights.${i}`, hidden: true }));
      const fields = type ? [...F.LIGHT_TYPES[type], ...F.LIGHT_COMMON].map((d) => this.field(`lights.${i}`, d)) : [el("p", {}, "Homogeneous form: edit it in the JSON panel.")];
      return section(`Light ${i + 1}${type ? ` (${type})` : ""}`, `lights.${i}`, [head, ...fields, remove]);
    });
    const addType = el("select", { id: "add-light-type", "aria-label": "Type of the new light" },
      ...Object.keys(F.LIGHT_TYPES).map((t) => el("option", { value: t }, t)));
    const add = el("button", { type: "button", id: "add-light", onclick: () => {
      if (!Array.isArray(s.lights)) s.lights = [];
      s.lights.push(convertLight({}, addType.value)); this.onStructure();
    } }, "Add light");
    const note = lights ? null : el("p", { class: "note" }, "No `lights` field: the default white directional key light is used. Adding a light replaces it.");
    const err = el("p", { class: "err", "data-err-for": "lights", hidden: true });
    return section(`Lights (${lights ? lights.length : "default"})`, "lights", [note, ...items, el("div", { class: "add", "data-path": "lights" }, addType, add), err]);
  }

  objects(s) {
    const objs = Array.isArray(s.objects) ? s.objects : [];
    const items = objs.map((o, i) => {
      const base = `objects.${i}`;
      const shape = o && o.shape in F.SHAPES ? o.shape : "sphere";
      const shapeSel = el("select", { id: idOf(`${base}.shape`), "data-path": `${base}.shape` },
        ...Object.keys(F.SHAPES).map((t) => el("option", { value: t, selected: t === shape }, t)));
      shapeSel.addEventListener("change", () => { s.objects[i] = convertShape(o, shapeSel.value); this.onStructure(); });
      const head = el("div", { class: "row", "data-path": base }, el("label", { for: shapeSel.id }, "Shape"), shapeSel,
        el("p", { class: "err", "data-err-for": base, hidden: true }));
      const remove = el("button", { type: "button", class: "small", onclick: () => { s.objects.splice(i, 1); this.onStructure(); } }, `Remove object ${i + 1}`);
      return section(`Object ${i + 1} (${shape})`, base, [
        head, ...F.SHAPES[shape].map((d) => this.field(base, d)), ...F.OBJECT_COMMON.map((d) => this.field(base, d)),
        this.group("Transform", `${base}.transform`, F.TRANSFORM),
        this.group("Material", `${base}.material`, F.MATERIAL),
        this.texture(`${base}.texture`, o, "texture", "Texture", F.TEXTURE_MODE),
        this.texture(`${base}.bump.height`, o, "bump", "Bump map", []),
        remove]);
    });
    const addShape = el("select", { id: "add-object-shape", "aria-label": "Shape of the new object" },
      ...Object.keys(F.SHAPES).filter((t) => t !== "mesh").map((t) => el("option", { value: t }, t)));
    const add = el("button", { type: "button", id: "add-object", onclick: () => {
      if (!Array.isArray(s.objects)) s.objects = [];
      s.objects.push({ shape: addShape.value }); this.onStructure();
    } }, "Add object");
    return section(`Objects (${objs.length})`, "objects", [...items, el("div", { class: "add", "data-path": "objects" }, addShape, add),
      el("p", { class: "err", "data-err-for": "objects", hidden: true })]);
  }

  // A texture source (object texture, or a bump map's height) with its on/off switch.
  texture(path, obj, which, title, extra) {
    const s = this.getScene();
    const isBump = which === "bump";
    const holder = isBump ? obj.bump : obj.texture;
    const src = isBump ? holder && holder.height : holder;
    const id = idOf(path);
    const on = el("input", { type: "checkbox", id: id + "-on", checked: !!holder });
    on.addEventListener("change", () => {
      const fresh = { procedural: { kind: isBump ? "noise" : "checker", ...(isBump ? { scale: 24 } : {}) } };
      if (isBump) { if (on.checked) obj.bump = { height: fresh, strength: 0.01 }; else delete obj.bump; }
      else if (on.checked) obj.texture = fresh; else delete obj.texture;
      this.onStructure();
    });
    const rows = [el("div", { class: "row", "data-path": isBump ? path.replace(/\.height$/, "") : path },
      el("span", { class: "check" }, on, el("label", { for: on.id }, `Use a ${title.toLowerCase()}`)),
      el("p", { class: "err", "data-err-for": isBump ? path.replace(/\.height$/, "") : path, hidden: true }))];
    if (holder && src) {
      // Choosing "image" shows the upload first; the scene keeps its procedural texture until a
      // file is read, so no invalid scene (neither image nor procedural) is ever sent.
      const kind = src.image != null || this.pendingImage.has(path) ? "image" : "procedural";
      const kindSel = el("select", { id: id + "-source" }, el("option", { value: "procedural", selected: kind === "procedural" }, "procedural"),
        el("option", { value: "image", selected: kind === "image" }, "image"));
      kindSel.addEventListener("change", () => {
        if (kindSel.value === "procedural") {
          this.pendingImage.delete(path);
          if (src.procedural == null) { delete src.image; src.procedural = { kind: "checker" }; this.onStructure(); } else this.build();
        } else { this.pendingImage.add(path); this.build(); }
      });
      rows.push(el("div", { class: "row" }, el("label", { for: kindSel.id }, "Source"), kindSel));
      if (kind === "procedural") rows.push(...F.PROCEDURAL.map((d) => this.field(`${path}.procedural`, d)));
      else {
        const up = el("input", { type: "file", id: id + "-image", accept: "image/png,image/jpeg,image/webp", "data-path": `${path}.image` });
        up.addEventListener("change", () => readDataUri(up.files[0], (uri) => {
          delete src.procedural; src.image = uri; this.pendingImage.delete(path); this.onStructure();
        }));
        rows.push(el("div", { class: "row", "data-path": `${path}.image` }, el("label", { for: up.id }, "Image (PNG, JPEG, WebP)"), up,
          el("p", { class: "err", "data-err-for": `${path}.image`, hidden: true })));
        if (src.image == null) rows.push(el("p", { class: "note" }, "Choose a file: the procedural texture stays until one is read."));
      }
      rows.push(...F.ADDRESSING.map((d) => this.field(path, d)), ...extra.map((d) => this.field(path, d)));
      if (isBump) rows.push(...F.BUMP.map((d) => this.field(path.replace(/\.height$/, ""), d)));
    }
    return section(title, path, rows);
  }

  // ---- 422 errors at their controls ----
  clearErrors() {
    for (const p of this.root.querySelectorAll(".err")) { p.hidden = true; p.textContent = ""; }
    for (const i of this.root.querySelectorAll("[aria-invalid]")) i.removeAttribute("aria-invalid");
  }

  // Returns the errors no control could take (shown by the caller).
  showErrors(detail) {
    this.clearErrors();
    const unplaced = [];
    const s = this.getScene();
    for (const e of detail) {
      const path = locToPath(e.loc || [], s);
      let target = null;
      for (let p = path; p.length; p = p.slice(0, -1)) {
        const key = p.join(".");
        const row = this.root.querySelector(`[data-path="${CSS.escape(key)}"]`);
        if (row) { target = row.closest(".row, .add") || row; break; }
      }
      const err = target && target.querySelector(".err");
      if (!err) { unplaced.push(e); continue; }
      err.hidden = false;
      err.textContent = (err.textContent ? err.textContent + "; " : "") + `${path.join(".") || "scene"}: ${e.msg}`;
      for (const input of target.querySelectorAll("input, select")) input.setAttribute("aria-invalid", "true");
      for (let d = target.closest("details"); d; d = d.parentElement.closest("details")) d.open = true;
    }
    const first = this.root.querySelector(".err:not([hidden])");
    if (first) first.scrollIntoView({ block: "nearest" });
    return unplaced;
  }
}

// pydantic puts the union tag (a light's type, an object's shape) into `loc`: drop it.
export function locToPath(loc, scene) {
  const out = [];
  const rest = loc[0] === "body" ? loc.slice(1) : loc;
  for (let i = 0; i < rest.length; i++) {
    const p = rest[i];
    out.push(p);
    const parent = getPath(scene, out.join("."));
    if (typeof p === "number" && parent && typeof parent === "object" && (rest[i + 1] === parent.type || rest[i + 1] === parent.shape)) i++;
  }
  return out;
}

function section(title, key, children) {
  return el("details", { "data-key": key, class: "group" }, el("summary", {}, title), ...children.filter(Boolean));
}

function readDataUri(file, done) {
  if (!file) return;
  const r = new FileReader();
  r.onload = () => done(r.result);
  r.readAsDataURL(file);
}

const COMMON_LIGHT = ["color", "intensity", "ambient", "specular", "cast_shadows"];
function convertLight(old, type) {
  const keep = Object.fromEntries(Object.entries(old || {}).filter(([k]) => COMMON_LIGHT.includes(k)));
  const pos = old && Array.isArray(old.position) && old.position.length === 3 ? old.position : [2, 4, 3];
  const dir = old && old.direction ? old.direction : type === "spot" ? [-pos[0], -pos[1], -pos[2]] : [1, -1, -1];
  if (type === "point") return { type, position: pos, ...keep };
  if (type === "directional") return { type, direction: dir, ...keep };
  return { type, position: pos, direction: dir, cutoff: 30, ...keep };
}

const COMMON_OBJECT = ["transform", "material", "shading", "texture", "bump", "cast_shadows", "receive_shadows"];
function convertShape(old, shape) {
  const keep = Object.fromEntries(Object.entries(old || {}).filter(([k]) => COMMON_OBJECT.includes(k)));
  if (shape === "mesh") {
    // A unit tetrahedron with uvs, so that texture and bump still apply.
    return { shape, vertices: [[0, 1, 0], [-1, -0.6, 0.6], [1, -0.6, 0.6], [0, -0.6, -1]],
      faces: [[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]], uvs: [[0.5, 1], [0, 0], [1, 0], [0.5, 0]], ...keep };
  }
  return { shape, ...keep };
}
