// Opening a model file with its companions: which of the files chosen (or dropped) is the model,
// which others it names, and the mesh object that sends them. The model is the one file with a
// model extension; the companions are the files it names (an OBJ's mtllib and, in those MTL files,
// the images of the materials its faces use; a glTF's or GLB's buffers and images; a PLY's
// TextureFile), matched to the files given by name (else by name in any case, else by the base
// name). Only what the service reads is sent (it refuses a companion the file never names), each
// as a data URI typed application/octet-stream, with `format` from the file name's extension:
// a browser's MIME guess (Chromium calls .obj application/x-tgif) is never sent.

export const MODEL_EXTENSIONS = ["obj", "gltf", "glb", "ply", "stl", "zip"];
export const ACCEPT = ".obj,.mtl,.gltf,.glb,.bin,.ply,.stl,.zip,.png,.jpg,.jpeg,.webp";
// What a mesh object's geometry is: a file replaces the arrays, and arrays replace a file.
export const GEOMETRY_FIELDS = ["data", "format", "files", "entry", "vertices", "faces", "normals", "uvs", "colors"];

export const extOf = (name) => { const m = /\.([^./\\]+)$/.exec(name); return m ? m[1].toLowerCase() : ""; };
const baseName = (p) => p.slice(p.lastIndexOf("/") + 1);
const folderOf = (p) => (p.includes("/") ? p.slice(0, p.lastIndexOf("/")) : "");
const joinPath = (folder, name) => (folder && !name.startsWith("/") ? `${folder}/${name}` : name);

// A companion's name as the service keys it: forward slashes, no "." segments, ".." resolved.
export function normalName(name) {
  const out = [];
  for (const seg of name.replace(/\\/g, "/").split("/")) {
    if (seg === "" || seg === ".") continue;
    if (seg === "..") { if (out.length) out.pop(); else out.push("\0outside"); continue; }
    out.push(seg);
  }
  return out.join("/");
}

// The file among `files` a model names `name`.
export function findFile(name, files) {
  const want = baseName(normalName(name));
  const lower = want.toLowerCase();
  return files.find((f) => f.name === want) || files.find((f) => f.name.toLowerCase() === lower) || null;
}

// ---- what each format names ----

// An OBJ's MTL files, as the service reads an mtllib line: several names split at spaces, or one
// name that holds spaces.
function mtllibNames(rest, files) {
  const names = rest.split(/\s+/);
  if (names.length > 1) {
    if (names.every((n) => findFile(n, files))) return names;
    if (findFile(rest, files)) return [rest];
    return names.every((n) => n.toLowerCase().endsWith(".mtl")) ? names : [rest];
  }
  return [rest];
}

// A map statement's file name: what follows its options (`-bm 0.5 -clamp on my file.png`).
const MAP_OPTIONS = { "-blendu": 1, "-blendv": 1, "-boost": 1, "-cc": 1, "-clamp": 1, "-imfchan": 1, "-mm": 2,
  "-texres": 1, "-type": 1, "-bm": 1, "-o": 3, "-s": 3, "-t": 3 };
const NUMERIC_OPTIONS = ["-boost", "-mm", "-bm", "-o", "-s", "-t"];
export function mapFileName(rest) {
  const words = [...rest.matchAll(/\S+/g)];
  let i = 0;
  while (i < words.length && words[i][0].toLowerCase() in MAP_OPTIONS) {
    const key = words[i][0].toLowerCase();
    const most = MAP_OPTIONS[key];
    let n = 0;
    i += 1;
    while (i < words.length && n < most && (!NUMERIC_OPTIONS.includes(key) || Number.isFinite(Number(words[i][0])))) { i += 1; n += 1; }
  }
  return i < words.length ? rest.slice(words[i].index).trim() : null;
}

// The maps the service draws (its other maps — map_Ks, map_d, disp… — are listed as not drawn, never read).
const DRAWN_MAPS = { map_kd: "map_Kd", bump: "bump", map_bump: "map_Bump", norm: "norm", map_ke: "map_Ke" };
const OTHER_MAPS = /^(map_\w+|disp|decal|refl)$/;

// name → {maps: [{key, name}], other: [{key, name}]} of each material of an MTL file.
function parseMtl(text) {
  const specs = new Map();
  let spec = null;
  for (const line of text.replace(/\\\r?\n/g, " ").split(/\r?\n/)) {
    const m = /^\s*(\S+)\s*(.*?)\s*$/.exec(line);
    if (!m || m[1].startsWith("#")) continue;
    const key = m[1].toLowerCase();
    if (key === "newmtl") { spec = { maps: new Map(), other: [] }; specs.set(m[2], spec); continue; }
    if (!spec) continue;
    const name = key in DRAWN_MAPS || OTHER_MAPS.test(key) ? mapFileName(m[2]) : null;
    if (!name) continue;
    if (key in DRAWN_MAPS) spec.maps.set(key === "map_bump" ? "bump" : key, { key: m[1], name });
    else spec.other.push({ key: m[1], name });
  }
  return specs;
}

// The materials an OBJ's faces use: each usemtl followed by a face before the next usemtl.
function usedMaterials(text) {
  const uses = [...text.matchAll(/^[ \t]*usemtl[ \t]+(.*?)[ \t]*$/gm)];
  const used = new Set();
  uses.forEach((u, k) => {
    const part = text.slice(u.index, k + 1 < uses.length ? uses[k + 1].index : text.length);
    if (/\n[ \t]*f[ \t]/.test(part)) used.add(u[1]);
  });
  return used;
}

// needs: [{name (as the service keys it), written, what}], the companions the model names;
// ignored: [{written, what}], names it gives that the service does not read.
async function objNeeds(main, files) {
  const text = (await main.text()).replace(/\\\r?\n/g, " ");
  const needs = [], ignored = [];
  const specs = new Map();
  for (const m of text.matchAll(/^[ \t]*mtllib[ \t]+(.*?)[ \t\r]*$/gm)) {
    if (!m[1]) continue;
    for (const written of mtllibNames(m[1], files)) {
      if (needs.some((n) => n.written === written)) continue;
      needs.push({ name: normalName(written), written, what: "its mtllib" });
      const file = findFile(written, files);
      if (!file) continue;
      const folder = folderOf(written.replace(/\\/g, "/"));
      for (const [mat, spec] of parseMtl(await file.text())) specs.set(mat, { ...spec, folder, mtl: file.name });
    }
  }
  const used = usedMaterials(text);
  for (const [mat, spec] of specs) {
    if (!used.has(mat)) continue;
    for (const { key, name } of spec.maps.values()) {
      const path = normalName(joinPath(spec.folder, name.replace(/\\/g, "/")));
      if (!needs.some((n) => n.name === path)) needs.push({ name: path, written: name, what: `${spec.mtl}'s ${key} of material ${mat}` });
    }
    for (const { key, name } of spec.other) ignored.push({ written: name, what: key });
  }
  return { needs, ignored };
}

// A glTF's companion files (uris that are not data: URIs, percent-decoded): its buffers, and the images
// that the service draws, the baseColorTexture, normalTexture and emissiveTexture of the materials of the
// meshes the scene reaches (on primitives with their TEXCOORD sets); its other images are listed as not drawn.
const fileUri = (item) => (item && typeof item.uri === "string" && !/^data:/i.test(item.uri) ? item.uri : null);
const decoded = (uri) => { try { return decodeURIComponent(uri); } catch { return uri; } };
const list = (x) => (Array.isArray(x) ? x : []);
const obj = (x) => (x && typeof x === "object" && !Array.isArray(x) ? x : {});

function sceneMeshes(json) {
  const nodes = list(json.nodes);
  const children = new Set(nodes.flatMap((n) => list(obj(n).children)));
  const scenes = list(json.scenes);
  const top = scenes.length || "scene" in json ? list(obj(scenes[json.scene ?? 0]).nodes) : nodes.map((_, i) => i).filter((i) => !children.has(i));
  const meshes = new Set(), seen = new Set(), stack = [...top];
  while (stack.length) {
    const i = stack.pop();
    if (seen.has(i) || !nodes[i]) continue;
    seen.add(i);
    const n = obj(nodes[i]);
    if (Number.isInteger(n.mesh)) meshes.add(n.mesh);
    stack.push(...list(n.children));
  }
  return meshes;
}

// The texture slots the service draws besides the base colour, each read only where it uses the part's one set
// of texture coordinates: the base colour's with its transform, or TEXCOORD_0 as it is (renderer/scene/gltf_file.py).
const OTHER_SLOTS = ["normalTexture", "emissiveTexture"];

function uvSource(info) {
  const transform = { ...obj(obj(info.extensions).KHR_texture_transform) };
  const set = transform.texCoord ?? info.texCoord ?? 0;
  delete transform.texCoord;
  return { set, transform: JSON.stringify(Object.keys(transform).sort().map((k) => [k, transform[k]])) };
}

function drawnImages(json) {
  const images = new Set();
  const addTexture = (index) => {
    const tex = obj(list(json.textures)[index]);
    const source = tex.source ?? obj(obj(tex.extensions).EXT_texture_webp).source;
    if (Number.isInteger(source)) images.add(source);
  };
  for (const m of sceneMeshes(json)) {
    for (const prim of list(obj(list(json.meshes)[m]).primitives)) {
      const p = obj(prim);
      if (!Number.isInteger(p.material)) continue;
      const mat = obj(list(json.materials)[p.material]);
      const attributes = obj(p.attributes);
      const info = obj(obj(mat.pbrMetallicRoughness).baseColorTexture);
      let own = { set: 0, transform: "[]" };
      if (Number.isInteger(info.index)) {
        const base = uvSource(info);
        if (`TEXCOORD_${base.set}` in attributes) { own = base; addTexture(info.index); }
      }
      for (const slot of OTHER_SLOTS) {
        const other = obj(mat[slot]);
        if (!Number.isInteger(other.index)) continue;
        const uv = uvSource(other);
        if (`TEXCOORD_${uv.set}` in attributes && uv.set === own.set && uv.transform === own.transform) addTexture(other.index);
      }
    }
  }
  return images;
}

function gltfCompanions(json) {
  const needs = [], ignored = [];
  const add = (to, uri, what) => {
    const written = decoded(uri);
    if (![...needs, ...ignored].some((n) => n.written === written)) to.push({ name: normalName(written), written, what });
  };
  list(json.buffers).forEach((b, i) => { const uri = fileUri(b); if (uri) add(needs, uri, `its buffer ${i}`); });
  const drawn = drawnImages(json);
  list(json.images).forEach((im, i) => {
    const uri = fileUri(im);
    if (uri) add(drawn.has(i) ? needs : ignored, uri, drawn.has(i) ? `its image ${i}` : `image ${i}`);
  });
  return { needs, ignored };
}

// A GLB's JSON chunk (the first chunk after the 12-byte header).
async function glbJson(main) {
  const head = new DataView(await main.slice(0, 20).arrayBuffer());
  if (head.byteLength < 20 || head.getUint32(16, true) !== 0x4e4f534a) return null;  // "JSON"
  const length = head.getUint32(12, true);
  return JSON.parse(await main.slice(20, 20 + length).text());
}

async function gltfNeeds(main, binary) {
  let json = null;
  try { json = binary ? await glbJson(main) : JSON.parse(await main.text()); } catch { /* the service says what is wrong */ }
  return json && typeof json === "object" ? gltfCompanions(json) : { needs: [], ignored: [] };
}

// A PLY's `comment TextureFile name` header line.
async function plyNeeds(main) {
  const head = await main.slice(0, 65536).text();
  const end = head.search(/^end_header/m);
  const m = /^comment[ \t]+TextureFile[ \t]+(.*?)[ \t\r]*$/im.exec(end >= 0 ? head.slice(0, end) : head);
  return { needs: m && m[1] ? [{ name: normalName(m[1]), written: m[1], what: "its TextureFile" }] : [], ignored: [] };
}

async function needsOf(main, format, files) {
  if (format === "obj") return objNeeds(main, files);
  if (format === "gltf" || format === "glb") return gltfNeeds(main, format === "glb");
  if (format === "ply") return plyNeeds(main);
  return { needs: [], ignored: [] };   // STL names nothing; a zip carries its companions itself
}

// ---- the mesh object ----

// A file as a data URI of type application/octet-stream.
export function octetDataUri(file) {
  return new Promise((resolve, reject) => {
    const r = new FileReader();
    r.onload = () => resolve(String(r.result).replace(/^data:[^,]*?(;base64)?,/, "data:application/octet-stream;base64,"));
    r.onerror = () => reject(new Error(`${file.name} could not be read: ${r.error && r.error.message}`));
    r.readAsDataURL(file);
  });
}

// What the files given make: {main (the model's File), format, mesh: {data, format, files?} (the
// geometry fields of a mesh object), missing: [{written, what}], ignored, unused: [names of the
// files given that the model never names]}. Throws an Error whose message says why no model.
export async function readModel(list) {
  const files = [...list];
  const models = files.filter((f) => MODEL_EXTENSIONS.includes(extOf(f.name)));
  if (models.length === 0) {
    throw new Error(`No model file among ${files.map((f) => f.name).join(", ") || "the files"}: open an ` +
      `${MODEL_EXTENSIONS.map((e) => "." + e).join(", ")} file, with the files it names.`);
  }
  if (models.length > 1) {
    throw new Error(`Several model files (${models.map((f) => f.name).join(", ")}): open one model at a time, with the files it names.`);
  }
  const main = models[0];
  const format = extOf(main.name);
  const others = files.filter((f) => f !== main);
  const { needs, ignored } = await needsOf(main, format, others);
  // A name that leaves the model's folder ("../x.png") the service never reads: missing, whatever is given.
  const found = needs.map((n) => ({ ...n, file: n.name.includes("\0") ? null : findFile(n.written, others) }));
  const sent = found.filter((n) => n.file);
  const mesh = { data: await octetDataUri(main), format };
  if (sent.length) {
    mesh.files = {};
    for (const n of sent) mesh.files[n.name] = await octetDataUri(n.file);
  }
  const usedFiles = new Set(sent.map((n) => n.file));
  const notDrawn = new Set(ignored.map((m) => findFile(m.written, others)));
  return {
    main, format, mesh,
    missing: found.filter((n) => !n.file).map(({ written, what }) => ({ written, what })),
    ignored,
    unused: others.filter((f) => !usedFiles.has(f) && !notDrawn.has(f)).map((f) => f.name),
    bytes: [main, ...usedFiles].reduce((a, f) => a + f.size, 0),
  };
}

// A mesh object's geometry replaced by a model's (`mesh`): its other fields (material, transform…) stay.
export function withGeometry(obj, mesh) {
  const out = Object.fromEntries(Object.entries(obj || {}).filter(([k]) => !GEOMETRY_FIELDS.includes(k)));
  return { ...out, shape: "mesh", ...mesh };
}

// The sentence that goes with an opened model: what it names that is missing, what was not sent.
export function modelNotes(model) {
  const notes = [];
  if (model.missing.length) {
    notes.push({ err: true, text: `${model.main.name} names ${model.missing.map((m) => `“${m.written}” (${m.what})`).join(", ")}, ` +
      `not among the files opened: open ${model.missing.length === 1 ? "it" : "them"} together with the model, or drop ` +
      `${model.missing.length === 1 ? "it" : "them"} onto the image (or open a zip of them all).` });
  }
  if (model.ignored.length) {
    notes.push({ err: false, text: `Not sent (the renderer does not draw these): ${model.ignored.map((m) => `${m.written} (${m.what})`).join(", ")}.` });
  }
  if (model.unused.length) notes.push({ err: false, text: `Not used (the model never names ${model.unused.length === 1 ? "it" : "them"}): ${model.unused.join(", ")}.` });
  return notes;
}

// What a mesh object draws, in a line for its Model file control.
export function meshSource(obj) {
  if (!obj || typeof obj !== "object") return "";
  if (typeof obj.data === "string") {
    const fmt = typeof obj.format === "string" ? obj.format.toUpperCase() : "model";
    const names = obj.files && typeof obj.files === "object" ? Object.keys(obj.files) : [];
    const size = Math.round((obj.data.length * 3) / 4 / 1024);
    return `Now: ${fmt} file (${size} KB)` + (names.length ? `, with ${names.join(", ")}.` : fmt === "ZIP" ? ", its companions inside." : ".");
  }
  const n = Array.isArray(obj.vertices) ? obj.vertices.length : 0, m = Array.isArray(obj.faces) ? obj.faces.length : 0;
  return `Now: inline arrays (${n} vertices, ${m} faces). A file chosen here replaces them.`;
}
