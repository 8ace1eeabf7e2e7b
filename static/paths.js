// Paths into the scene: "objects.0.material.shininess".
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
