// A 422's `detail` at the page's controls. The service names the field the client wrote in each
// error's `loc` (["body", "objects", 0, "material", "diffuse"]) and says in `msg` what it accepts
// ("expected a number ≥ 0, or three numbers r, g, b; got 'abc'"), once per field (app/error_format.py):
// the page shows those words as they come, at the control whose path the loc names.

// The scene path an error names: its `loc` without the leading "body".
export function locToPath(loc) {
  const path = Array.isArray(loc) ? loc : [];
  return path[0] === "body" ? path.slice(1) : path;
}

// The message of the errors one control got: one a field, and one for each component of a vector.
export function describe(errors) {
  return [...new Set(errors.map((e) => String(e.msg || "is not accepted")))].join("; ");
}

// The errors of a 422, grouped by the path they name: [{path (array), key ("a.0.b"), errors}]. An error
// at a component of a vector (`position.1`) joins the vector's group when the vector has one.
export function groupErrors(detail) {
  const groups = new Map();
  for (const e of Array.isArray(detail) ? detail : []) {
    const path = locToPath(e.loc);
    const key = path.join(".");
    if (!groups.has(key)) groups.set(key, { path, key, errors: [] });
    groups.get(key).errors.push(e);
  }
  for (const g of [...groups.values()]) {
    const last = g.path[g.path.length - 1];
    const parent = groups.get(g.path.slice(0, -1).join("."));
    if (typeof last === "number" && parent && g.path.length > 1) { parent.errors.push(...g.errors.map((e) => ({ ...e, component: last }))); groups.delete(g.key); }
  }
  return [...groups.values()];
}

// A 422's `detail` in one line where no control shows it: "field: message; …" (never the raw JSON).
export function detailLine(detail) {
  const groups = groupErrors(detail);
  return groups.length ? groups.map((g) => `${g.key || "scene"}: ${describe(g.errors)}`).join("; ") : "the scene is not valid";
}

// A short suggestion for a misspelt field name among `names`, or "".
export function didYouMean(word, names) {
  const dist = (a, b) => {
    const d = Array.from({ length: a.length + 1 }, (_, i) => [i, ...Array(b.length).fill(0)]);
    for (let j = 1; j <= b.length; j++) d[0][j] = j;
    for (let i = 1; i <= a.length; i++) for (let j = 1; j <= b.length; j++)
      d[i][j] = Math.min(d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] === b[j - 1] ? 0 : 1));
    return d[a.length][b.length];
  };
  const best = names.map((n) => [dist(String(word).toLowerCase(), n.toLowerCase()), n]).sort((a, b) => a[0] - b[0])[0];
  return best && best[0] <= Math.max(1, Math.floor(String(word).length / 3)) ? best[1] : "";
}
