// Value labels of a multi-part image: a preset's `labels` say what each object shows,
// {"below": spec, "beside": spec}, spec either a template filled from each object
// ("k_d = {material.diffuse}") or a list with one text (or null) per object. "below" labels sit
// under the image at each object's column, "beside" labels right of it at each object's row; the
// columns and rows come from projecting the objects through the scene's camera, and the texts from
// the scene as it stands, so they follow the controls.
import { getPath } from "./paths.js";
import { projector, worldCorners } from "./geometry.js";

const fmtValue = (v) => (Array.isArray(v) ? v.map(fmtValue).join(", ") : typeof v === "number" ? String(Math.round(v * 1000) / 1000) : String(v));

// The text of one object's label, or null where the template names a value the object lacks.
export function fillLabel(spec, obj, i) {
  if (Array.isArray(spec)) return typeof spec[i] === "string" ? spec[i] : null;
  if (typeof spec !== "string") return null;
  let missing = false;
  const text = spec.replace(/\{([\w.]+)\}/g, (_, path) => {
    const v = getPath(obj, path);
    if (v === undefined || v === null) { missing = true; return ""; }
    return fmtValue(v);
  });
  return missing ? null : text;
}

// [{text, at}] per side: `at` is the label's centre as a fraction of the image's width (below)
// or height (beside). Labels with the same text at (nearly) the same place are given once.
export function placeLabels(scene, labels) {
  const out = { below: [], beside: [] };
  if (!labels || !Array.isArray(scene.objects)) return out;
  const project = projector(scene);
  const w = Number(scene.width) || 512, h = Number(scene.height) || 512;
  scene.objects.forEach((o, i) => {
    if (!o || typeof o !== "object") return;
    const corners = worldCorners(o);
    const pts = corners && corners.map(project).filter(Boolean);
    if (!pts || !pts.length) return;
    const cx = (Math.min(...pts.map((p) => p[0])) + Math.max(...pts.map((p) => p[0]))) / 2 / w;
    const cy = (Math.min(...pts.map((p) => p[1])) + Math.max(...pts.map((p) => p[1]))) / 2 / h;
    for (const [side, at] of [["below", cx], ["beside", cy]]) {
      const text = labels[side] != null ? fillLabel(labels[side], o, i) : null;
      if (text == null || at < 0 || at > 1) continue;
      if (!out[side].some((l) => l.text === text && Math.abs(l.at - at) < 0.02)) out[side].push({ text, at });
    }
  });
  return out;
}

// A strip image's caption: the swept field's short name and the value, "k_d = 0.2".
export function sweepCaption(path, value, shortName) {
  return `${shortName || path} = ${fmtValue(value)}`;
}
