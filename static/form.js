// Builds the controls from the field description, binds each to a path in the scene,
// disables those that do not apply, and shows 422 errors in plain words at the control their `loc` names.
import * as F from "./fields.js";
import { getPath, setPath } from "./paths.js";
import { el, section } from "./dom.js";
import { describe, groupErrors } from "./errors.js";
import { shadowSection } from "./shadows.js";
import { meshSource } from "./models.js";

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


export { getPath, setPath, el };

export class Form {
  // getHome(): the scene a control's reset returns to (the preset as loaded); head: an element kept
  // above the groups across rebuilds.
  // openModel(files, objectPath): a model's files chosen at an object's file control.
  constructor(root, { getScene, onChange, onStructure, getHome = () => null, head = null, openModel = null }) {
    this.pendingImage = new Set();
    this.root = root; this.getScene = getScene; this.onChange = onChange; this.onStructure = onStructure;
    this.openModel = openModel;
    this.getHome = getHome; this.head = head;
    // Escape on a control: back to the preset's value.
    root.addEventListener("keydown", (e) => {
      if (e.key !== "Escape" || e.defaultPrevented || e.altKey || e.ctrlKey || e.metaKey) return;
      const row = e.target.closest && e.target.closest(".row[data-path]");
      const f = row && this.fields.get(row.dataset.path);
      if (!f || f.row !== row || !f.reset) return;
      e.preventDefault();
      f.reset();
    });
    this.updaters = [];
    this.fields = new Map();  // path → {d, row, update}
  }

  // ---- one control row for one field ----
  field(base, d) {
    const path = base ? `${base}.${d.key}` : d.key;
    const id = idOf(path);
    const current = () => { const v = getPath(this.getScene(), path); return v === undefined ? d.def : v; };
    // live: the value comes from a drag (a slider, a colour picker), so previews stream while it moves.
    // key: what the edit merges with into one undo step (the same control's edits in a row).
    const set = (v, live = false, key = path) => { setPath(this.getScene(), path, v); this.onChange(path, { live, key }); };
    const homeValue = () => { const h = this.getHome(); return h ? getPath(h, path) : undefined; };
    const same = (a, b) => JSON.stringify(a === undefined ? d.def : a) === JSON.stringify(b === undefined ? d.def : b);
    const resetBtn = d.kind === "file" ? null : el("button", { type: "button", class: "reset", tabindex: -1, hidden: true, title: "Back to the preset's value (Escape)" }, "↺");
    const reset = resetBtn && (() => { const v = homeValue(); set(v === undefined ? undefined : structuredClone(v), false, null); show(true); });
    if (resetBtn) resetBtn.addEventListener("click", () => reset());
    const err = el("p", { class: "err", id: id + "-err", "data-err-for": path, hidden: true });
    const row = el("div", { class: `row kind-${d.kind}`, "data-path": path });
    const label = el("label", { for: id }, d.label);
    let update;
    if (d.kind === "num" || d.kind === "int" || d.kind === "coef") {
      // One tab stop: the box. The slider is for the pointer (and keeps its keys once clicked).
      const slider = el("input", { type: "range", min: d.min, max: d.max, step: d.step, id: id + "-range", tabindex: -1, "data-role": "slider" });
      const box = el("input", { type: d.kind === "coef" ? "text" : "number", id, step: d.step, "data-path": path, "aria-describedby": err.id, inputmode: "decimal" });
      slider.addEventListener("input", () => { const v = Number(slider.value); box.value = fmt(v); set(v, true); });
      box.addEventListener("input", () => { const v = d.kind === "coef" ? parseList(box.value) : parseNumber(box.value); if (typeof v === "number") slider.value = v; set(v); });
      // ↑/↓ step the value within the slider's range, as the slider's own keys would.
      box.addEventListener("keydown", (e) => {
        const k = { ArrowUp: 1, ArrowDown: -1, PageUp: 10, PageDown: -10 }[e.key];
        const v = current();
        if (!k || e.altKey || e.ctrlKey || e.metaKey || typeof v !== "number") return;
        e.preventDefault();
        const step = Number(d.step) || 1;
        const next = Math.min(Number(d.max), Math.max(Number(d.min), Math.round((v + k * step) / step) * step));
        const out = Math.round(next * 1e6) / 1e6;
        box.value = fmt(out); slider.value = out; set(out);
      });
      update = (force = false) => { const v = current(); if (force || document.activeElement !== box) box.value = Array.isArray(v) ? v.map(fmt).join(", ") : fmt(v); slider.value = Array.isArray(v) ? v.reduce((a, b) => a + Number(b), 0) / v.length : Number(v); };
      row.append(label, el("div", { class: "pair" }, slider, box, resetBtn));
    } else if (d.kind === "select") {
      const sel = el("select", { id, "data-path": path, "aria-describedby": err.id },
        ...d.options.map((o) => el("option", { value: o === null ? "" : String(o) }, o === null ? d.none : String(o))));
      sel.addEventListener("change", () => {
        const raw = sel.value; const o = d.options.find((x) => String(x ?? "") === raw);
        set(o === null ? undefined : o);
      });
      update = () => { const v = current(); sel.value = v == null ? "" : String(v); };
      row.append(label, el("div", { class: "pair" }, sel, resetBtn));
    } else if (d.kind === "bool") {
      const box = el("input", { type: "checkbox", id, "data-path": path, "aria-describedby": err.id });
      box.addEventListener("change", () => set(box.checked));
      update = () => { box.checked = !!current(); };
      row.append(el("span", { class: "check" }, box, label, resetBtn));
    } else if (d.kind === "color" || d.kind === "optcolor") {
      const pick = el("input", { type: "color", id: id + "-pick", "aria-label": d.label + " picker" });
      const box = el("input", { type: "text", id, "data-path": path, "aria-describedby": err.id, spellcheck: "false" });
      const parts = [pick, box];
      const tail = [resetBtn];
      let auto;
      if (d.kind === "optcolor") {
        auto = el("input", { type: "checkbox", id: id + "-auto" });
        parts.push(el("span", { class: "check" }, auto, el("label", { for: id + "-auto" }, d.auto)));
        auto.addEventListener("change", () => set(auto.checked ? undefined : [1, 1, 1]));
      }
      pick.addEventListener("input", () => { const c = fromHex(pick.value); box.value = c.join(", "); set(c, true); });
      box.addEventListener("input", () => { const v = parseList(box.value); if (Array.isArray(v) || typeof v === "number") pick.value = toHex(v); set(v); });
      update = (force = false) => {
        const v = current();
        if (auto) { auto.checked = v == null; pick.disabled = box.disabled = v == null; }
        if (force || document.activeElement !== box) box.value = v == null ? "" : Array.isArray(v) ? v.map(fmt).join(", ") : fmt(v);
        if (v != null) pick.value = toHex(v);
      };
      row.append(label, el("div", { class: "pair" }, ...parts, ...tail));
    } else if (d.kind === "vec2" || d.kind === "vec3") {
      const n = d.kind === "vec2" ? 2 : 3;
      const names = d.labels || ["x", "y", "z"].slice(0, n);
      const boxes = names.map((c, i) => el("input", { type: "number", step: "any", id: i === 0 ? id : `${id}-${i}`, "data-path": `${path}.${i}`, "data-name": `${d.label} ${c}`, "aria-describedby": err.id }));
      boxes.forEach((b, i) => b.addEventListener("input", () => {
        const v = [...(Array.isArray(current()) ? current() : d.def)]; v[i] = parseNumber(b.value); set(v);
      }));
      update = (force = false) => { const v = current(); boxes.forEach((b, i) => { if (force || document.activeElement !== b) b.value = fmt(Array.isArray(v) ? v[i] : v); }); };
      row.append(el("span", { class: "lbl", id: id + "-lbl" }, d.label), el("div", { class: "vec", role: "group", "aria-labelledby": id + "-lbl" }, ...boxes, resetBtn));
    } else if (d.kind === "optnum") {
      const box = el("input", { type: "number", step: "any", id, "data-path": path, "aria-describedby": err.id });
      const auto = el("input", { type: "checkbox", id: id + "-auto" });
      auto.addEventListener("change", () => set(auto.checked ? undefined : (d.start ?? 1)));
      box.addEventListener("input", () => set(parseNumber(box.value)));
      update = (force = false) => { const v = current(); auto.checked = v == null; box.disabled = v == null; if (force || document.activeElement !== box) box.value = fmt(v); };
      row.append(label, el("div", { class: "pair" }, box, el("span", { class: "check" }, auto, el("label", { for: id + "-auto" }, d.auto)), resetBtn));
    } else if (d.kind === "file") {
      // What the object holds now, then the picker that replaces it (the object's other fields stay).
      const now = el("p", { class: "now", id: id + "-now" });
      const input = el("input", { type: "file", id, accept: d.accept, multiple: d.multiple, "data-path": path, "aria-describedby": `${id}-now ${err.id}` });
      input.addEventListener("change", () => {
        const files = [...input.files];
        input.value = "";
        if (files.length && this.openModel) this.openModel(files, base);
      });
      update = () => { now.textContent = meshSource(getPath(this.getScene(), base)); };
      row.append(label, input, now);
    }
    if (d.hint) row.append(el("p", { class: "hint", id: id + "-hint" }, d.hint));
    if (d.when) row.append(el("p", { class: "why", id: id + "-why", hidden: true }));
    row.append(err);
    // The ↺ shows where the value differs from the preset's.
    const show = (force = false) => { update(force); if (resetBtn) resetBtn.hidden = same(current(), homeValue()); };
    this.updaters.push(show);
    this.fields.set(path, { d, row, update, reset, base });
    show();
    return row;
  }

  // Disable the controls that mean nothing for the scene as it stands, saying why; refresh the notes.
  refresh() {
    const get = (p) => getPath(this.getScene(), p);
    for (const { d, row, update, base } of this.fields.values()) {
      if (!d.when) continue;
      const why = d.when(get, base);
      row.classList.toggle("na", !!why);
      const note = row.querySelector(".why");
      note.hidden = !why; note.textContent = why ? `Off: ${why}.` : "";
      for (const input of row.querySelectorAll("input, select")) input.disabled = !!why;
      if (!why) update();  // restores the disabled state an "automatic" box sets itself
    }
    if (this.shadows) this.shadows.refresh();
  }

  group(title, base, fields, key = base || title, extra = []) {
    const body = fields.map((d) => this.field(base, d));
    return section(title, key, [...body, ...extra]);
  }

  // ---- the whole form ----
  build() {
    const open = new Set([...this.root.querySelectorAll("details[open]")].map((d) => d.dataset.key));
    const first = !this.root.querySelector("details");
    const focusId = document.activeElement && this.root.contains(document.activeElement) ? document.activeElement.id : null;
    this.updaters = [];
    const s = this.getScene();
    this.fields = new Map();
    this.shadows = shadowSection(this, F.SHADOWS);
    // What a lesson changes most comes first in the tab order: the objects' materials, the lights
    // and their shadows, then the scene-wide settings.
    const out = [
      this.objects(s),
      this.lights(s),
      this.shadows.section,
      this.group("Scene", "", F.SCENE, "scene"),
      this.group("Camera", "camera", F.CAMERA),
      this.group("Output", "output", F.OUTPUT),
    ];
    this.root.replaceChildren(...(this.head ? [this.head] : []), ...out);
    this.name();
    for (const d of this.root.querySelectorAll("details")) {
      if (first ? ["scene", "shadows", "lights", "objects", "objects.0", "objects.0.material"].includes(d.dataset.key) : open.has(d.dataset.key)) d.open = true;
    }
    this.refresh();
    if (focusId) document.getElementById(focusId)?.focus();
  }

  sync() { for (const u of this.updaters) u(); }

  // Open the group `key` ("objects.0") and the groups it sits in.
  reveal(key) {
    const d = this.root.querySelector(`details[data-key="${CSS.escape(key)}"]`);
    for (let x = d; x; x = x.parentElement.closest("details")) x.open = true;
  }

  // Accessible names with their context: each group is named by where it sits ("Object 1
  // (sphere) › Material"), each control by its group and its own label ("Object 1 (sphere) ›
  // Material — k_d (diffuse)"), the slider and the colour picker of a field as that field's.
  name() {
    const where = (node) => {
      const names = [];
      for (let d = node.closest("details"); d; d = d.parentElement.closest("details")) {
        const t = d.querySelector(":scope > summary").textContent;
        names.unshift(/^(Lights|Objects) \(/.test(t) && d !== node.closest("details") ? t.replace(/ \(.*$/, "") : t);
      }
      return names.filter((t, i) => !(i < names.length - 1 && /^(Lights|Objects)$/.test(t))).join(" › ");
    };
    for (const d of this.root.querySelectorAll("details")) d.setAttribute("aria-label", where(d.querySelector(":scope > summary")));
    const labelOf = (input) => {
      if (input.dataset.name) return input.dataset.name;
      const own = input.id && this.root.querySelector(`label[for="${CSS.escape(input.id)}"]`);
      if (own) return own.textContent;
      return input.getAttribute("aria-label") || input.id;
    };
    for (const input of this.root.querySelectorAll("input, select")) {
      if (!input.closest("details")) continue;
      let own;
      if (input.dataset.role === "slider") own = `${labelOf(document.getElementById(input.id.replace(/-range$/, "")))} (slider)`;
      else if (input.id.endsWith("-pick")) own = `${labelOf(document.getElementById(input.id.replace(/-pick$/, "")))} (picker)`;
      else if (input.id.endsWith("-auto")) own = `${labelOf(document.getElementById(input.id.replace(/-auto$/, "")))}: ${labelOf(input)}`;
      else own = labelOf(input);
      input.dataset.name = own;
      input.setAttribute("aria-label", `${where(input)} — ${own}`);
    }
    for (const b of this.root.querySelectorAll("button.reset")) {
      const input = b.closest(".row").querySelector("input:not([type=range]):not([type=color]), select");
      if (input) b.setAttribute("aria-label", `Back to the preset's value: ${input.getAttribute("aria-label")}`);
    }
  }

  lights(s) {
    const lights = Array.isArray(s.lights) ? s.lights : null;
    const items = (lights || []).map((l, i) => {
      const type = l && l.type in F.LIGHT_TYPES ? l.type : null;
      const typeSel = el("select", { id: idOf(`lights.${i}.type`), "data-path": `lights.${i}.type` },
        ...Object.keys(F.LIGHT_TYPES).map((t) => el("option", { value: t, selected: t === type }, t)));
      typeSel.addEventListener("change", () => { s.lights[i] = convertLight(l, typeSel.value, s); this.onStructure(); });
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
      s.lights.push(convertLight({}, addType.value, s)); this.onStructure();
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
      // A model file's own materials and textures apply where the object sets none of its own.
      const fromFile = shape === "mesh" && o.data != null;
      const fileNote = fromFile && el("p", { class: "note file-materials" }, "Material, Texture and Bump map: left untouched, the file's own " +
        "materials and textures are used; a value set here replaces the file's, for every part of the model.");
      return section(`Object ${i + 1} (${shape})`, base, [
        head, ...F.SHAPES[shape].map((d) => this.field(base, d)), ...F.OBJECT_COMMON.map((d) => this.field(base, d)),
        this.group("Transform", `${base}.transform`, F.TRANSFORM),
        fileNote,
        this.group(fromFile ? "Material (the file's unless set)" : "Material", `${base}.material`, F.MATERIAL),
        this.texture(`${base}.texture`, o, "texture", "Texture", F.TEXTURE_MODE),
        this.texture(`${base}.emission_map`, o, "emission", "Emission map", []),
        this.group("Blending", `${base}.blend`, F.BLEND_OBJECT),
        this.texture(`${base}.bump.${o.bump && o.bump.normal ? "normal" : "height"}`, o, "bump", "Bump map", []),
        remove]);
    });
    const addShape = el("select", { id: "add-object-shape", "aria-label": "Shape of the new object" },
      ...Object.keys(F.SHAPES).map((t) => el("option", { value: t }, t)));
    // A new mesh is the placeholder tetrahedron until a file is chosen at its Model file control.
    const add = el("button", { type: "button", id: "add-object", onclick: () => {
      if (!Array.isArray(s.objects)) s.objects = [];
      s.objects.push(addShape.value === "mesh" ? convertShape({}, "mesh") : { shape: addShape.value }); this.onStructure();
    } }, "Add object");
    return section(`Objects (${objs.length})`, "objects", [...items, el("div", { class: "add", "data-path": "objects" }, addShape, add),
      el("p", { class: "err", "data-err-for": "objects", hidden: true })]);
  }

  // A texture source (object texture, or a bump map's height field or normal map) with its on/off switch.
  texture(path, obj, which, title, extra) {
    const s = this.getScene();
    const isBump = which === "bump";
    const key = which === "emission" ? "emission_map" : "texture";
    const holder = isBump ? obj.bump : obj[key];
    const normalMap = isBump && !!(holder && holder.normal);
    const src = isBump ? holder && (holder.normal || holder.height) : holder;
    const bumpPath = path.replace(/\.(height|normal)$/, "");
    const id = idOf(path);
    const on = el("input", { type: "checkbox", id: id + "-on", checked: !!holder });
    on.addEventListener("change", () => {
      const fresh = { procedural: { kind: isBump ? "noise" : "checker", ...(isBump ? { scale: 24 } : {}) } };
      if (isBump) { if (on.checked) obj.bump = { height: fresh, strength: 0.01 }; else delete obj.bump; }
      else if (on.checked) obj[key] = fresh; else delete obj[key];
      this.onStructure();
    });
    const rows = [el("div", { class: "row", "data-path": isBump ? bumpPath : path },
      el("span", { class: "check" }, on, el("label", { for: on.id }, `Use a ${title.toLowerCase()}`)),
      el("p", { class: "err", "data-err-for": isBump ? bumpPath : path, hidden: true }))];
    if (isBump && holder) {
      // Blinn's height field or a tangent-space normal map. A normal map is an image: the height
      // field stays until one is read, so no invalid scene is sent.
      const pendingNormal = `${bumpPath}.normal`;
      const kindSel = el("select", { id: idOf(bumpPath) + "-kind" },
        el("option", { value: "height", selected: !normalMap && !this.pendingImage.has(pendingNormal) }, "height field (Blinn)"),
        el("option", { value: "normal", selected: normalMap || this.pendingImage.has(pendingNormal) }, "normal map (tangent space)"));
      kindSel.addEventListener("change", () => {
        if (kindSel.value === "height") {
          this.pendingImage.delete(pendingNormal);
          if (normalMap) { obj.bump = { height: { procedural: { kind: "noise", scale: 24 } }, strength: 0.01 }; this.onStructure(); } else this.build();
        } else { this.pendingImage.add(pendingNormal); this.build(); }
      });
      rows.push(el("div", { class: "row" }, el("label", { for: kindSel.id }, "Perturbation"), kindSel));
      if (!normalMap && this.pendingImage.has(pendingNormal)) {
        const up = el("input", { type: "file", id: idOf(pendingNormal) + "-image", accept: "image/png,image/jpeg,image/webp", "data-path": `${pendingNormal}.image` });
        up.addEventListener("change", () => readDataUri(up.files[0], (uri) => {
          obj.bump = { normal: { image: uri }, strength: 1 }; this.pendingImage.delete(pendingNormal); this.onStructure();
        }));
        rows.push(el("div", { class: "row", "data-path": `${pendingNormal}.image` }, el("label", { for: up.id }, "Normal map (PNG, JPEG, WebP)"), up),
          el("p", { class: "note" }, "Choose a file: the height field stays until one is read."));
        return section(title, path, rows);
      }
    }
    if (holder && src) {
      // Choosing "image" shows the upload first; the scene keeps its procedural texture until a
      // file is read, so no invalid scene (neither image nor procedural) is ever sent.
      const kind = normalMap || src.image != null || this.pendingImage.has(path) ? "image" : "procedural";
      const kindSel = el("select", { id: id + "-source", disabled: normalMap },
        el("option", { value: "procedural", selected: kind === "procedural" }, "procedural"),
        el("option", { value: "image", selected: kind === "image" }, "image"));
      kindSel.addEventListener("change", () => {
        if (kindSel.value === "procedural") {
          this.pendingImage.delete(path);
          if (src.procedural == null) { delete src.image; src.procedural = { kind: "checker" }; this.onStructure(); } else this.build();
        } else { this.pendingImage.add(path); this.build(); }
      });
      rows.push(el("div", { class: "row" }, el("label", { for: kindSel.id }, "Source"), kindSel));
      if (kind === "procedural") rows.push(...(isBump ? F.PROCEDURAL_HEIGHT : F.PROCEDURAL).map((d) => this.field(`${path}.procedural`, d)));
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
      if (isBump) rows.push(...(normalMap ? F.NORMAL_MAP : F.BUMP).map((d) => this.field(bumpPath, d)));
    }
    return section(title, path, rows);
  }

  // ---- 422 errors at their controls ----
  clearErrors() {
    for (const p of this.root.querySelectorAll(".err")) { p.hidden = true; p.textContent = ""; }
    for (const i of this.root.querySelectorAll("[aria-invalid]")) i.removeAttribute("aria-invalid");
  }

  // The field whose row shows errors for `path` (an array): the longest prefix with a control.
  fieldFor(path) {
    for (let p = path; p.length; p = p.slice(0, -1)) {
      const key = p.join(".");
      const f = this.fields.get(key);
      if (f) return { ...f, key, rest: path.slice(p.length) };
      const row = this.root.querySelector(`[data-path="${CSS.escape(key)}"]`);
      if (row) return { d: null, row: row.closest(".row, .add") || row, key, rest: path.slice(p.length) };
    }
    return null;
  }

  // Where a control sits, for a message read away from it: "Object 1 (sphere) › Material".
  context(row) {
    const names = [];
    for (let d = row.closest("details"); d; d = d.parentElement.closest("details")) {
      const t = d.querySelector(":scope > summary").textContent;
      if (!/^(Lights|Objects) \(/.test(t)) names.unshift(t);
    }
    return names.join(" › ");
  }

  // Show a 422's errors at their controls, in plain words. Returns one line per error group,
  // {text, placed}: text names the control with its context, for the summary near the image.
  showErrors(detail) {
    this.clearErrors();
    const out = [];
    for (const g of groupErrors(detail)) {
      const f = this.fieldFor(g.path);
      const err = f && f.row.querySelector(".err");
      const what = describe(g.errors);
      const comp = componentName(f && f.d, [...g.errors.map((e) => e.component), ...(f ? f.rest : [])].find((c) => typeof c === "number"));
      if (!err) { out.push({ text: `${g.key || "scene"}: ${what}`, placed: false }); continue; }
      const label = (f.d ? f.d.label : f.row.querySelector("label, .lbl")?.textContent || g.key) + (comp ? ` ${comp}` : "");
      const line = `${label}: ${what}`;
      err.hidden = false;
      err.textContent = err.textContent ? `${err.textContent}\n${line}` : line;
      for (const input of f.row.querySelectorAll("input, select")) input.setAttribute("aria-invalid", "true");
      for (let d = f.row.closest("details"); d; d = d.parentElement.closest("details")) d.open = true;
      const where = this.context(f.row);
      out.push({ text: where ? `${where} › ${line}` : line, placed: true });
    }
    const first = this.root.querySelector(".err:not([hidden])");
    if (first) revealIn(this.root, first);
    return out;
  }

  // The names of the fields below `parent` ("objects.0.material"): for "did you mean".
  namesUnder(parent) {
    const pre = parent ? parent + "." : "";
    return [...this.fields.keys()].filter((k) => k.startsWith(pre)).map((k) => k.slice(pre.length).split(".")[0]);
  }
}

// Scroll `target` into view inside the controls alone where they scroll on their own (a desktop),
// so that the page, and the image on it, stay where they are; else the page, to the middle.
function revealIn(root, target) {
  if (root.scrollHeight > root.clientHeight && getComputedStyle(root).overflowY !== "visible") {
    const r = target.getBoundingClientRect(), box = root.getBoundingClientRect();
    if (r.top < box.top || r.bottom > box.bottom) root.scrollTop += r.top - box.top - box.height / 3;
  } else {
    const r = target.getBoundingClientRect();
    if (r.top < 0 || r.bottom > innerHeight) target.scrollIntoView({ block: "center" });
  }
}

// The name of a vector's element: r, g, b for colours; x, y, z (or the field's own) for vectors.
function componentName(d, i) {
  if (d == null || typeof i !== "number") return "";
  if (d.labels) return d.labels[i] || "";
  if (["color", "optcolor", "coef"].includes(d.kind)) return ["(r)", "(g)", "(b)"][i] || "";
  if (d.kind === "vec3" || d.kind === "vec2") return ["x", "y", "z"][i] || "";
  return "";
}


function readDataUri(file, done) {
  if (!file) return;
  const r = new FileReader();
  r.onload = () => done(r.result);
  r.readAsDataURL(file);
}

const COMMON_LIGHT = ["color", "intensity", "ambient", "specular", "cast_shadows"];
// A light of another type keeping what the types share. A new spot aims at the floor under the
// camera's target, so that its cone, and how the cutoff widens it, lands in view.
function convertLight(old, type, scene) {
  const keep = Object.fromEntries(Object.entries(old || {}).filter(([k]) => COMMON_LIGHT.includes(k)));
  const pos = old && Array.isArray(old.position) && old.position.length === 3 ? old.position : [2, 4, 3];
  const aim = aimPoint(scene);
  const dir = old && old.direction ? old.direction : type === "spot" ? aim.map((a, i) => Math.round((a - pos[i]) * 1000) / 1000) : [1, -1, -1];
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

// The camera's target, lowered onto the top of the lowest plane object beneath it (the floor).
function aimPoint(scene) {
  const t = getPath(scene, "camera.target");
  const target = Array.isArray(t) && t.length === 3 ? t.map(Number) : [0, 0, 0];
  const floors = (Array.isArray(scene.objects) ? scene.objects : []).filter((o) => o && o.shape === "plane")
    .map((o) => Number(getPath(o, "transform.translate.1"))).filter((y) => Number.isFinite(y) && y <= target[1]);
  return floors.length ? [target[0], Math.min(...floors), target[2]] : target;
}
