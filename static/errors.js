// A 422's `detail` in the words of the page: each error's `loc` becomes the path of the field the
// client wrote (validator internals and union tags dropped), and its type becomes a sentence that
// says what the control accepts, e.g. "k_d (diffuse): enter a number, or three numbers r, g, b".

// pydantic puts the union tag (a light's type, an object's shape) into `loc`; its validator chains
// ("function-after[...]", "constrained-float", "tuple[...]") too. Neither is a field the client wrote.
export function locToPath(loc, scene) {
  const out = [];
  const rest = (loc || [])[0] === "body" ? loc.slice(1) : loc || [];
  const get = (path) => path.reduce((o, p) => (o != null && typeof o === "object" ? o[p] : undefined), scene);
  for (let i = 0; i < rest.length; i++) {
    const p = rest[i];
    if (typeof p === "string" && !/^[A-Za-z_]\w*$/.test(p)) continue;
    out.push(p);
    const here = get(out);
    if (typeof p === "number" && here && typeof here === "object" && (rest[i + 1] === here.type || rest[i + 1] === here.shape)) i++;
  }
  return out;
}

// Errors that say the value has the wrong form (as opposed to a wrong size or a broken rule).
const FORM_TYPES = new Set(["float_type", "float_parsing", "int_type", "int_parsing", "int_from_float", "tuple_type",
  "list_type", "string_type", "bool_type", "bool_parsing", "dict_type", "model_type", "model_attributes_type",
  "finite_number", "too_short", "too_long", "is_instance_of", "union_tag_invalid", "union_tag_not_found", "json_invalid",
  "string_pattern_mismatch", "decimal_type", "number_type"]);

// What a control of each kind accepts, as an instruction.
const ACCEPTS = {
  num: "enter a number",
  int: "enter a whole number",
  coef: "enter a number, or three numbers r, g, b",
  color: "enter a colour as three numbers r, g, b (or one number for grey)",
  optcolor: "enter a colour as three numbers r, g, b, or tick the box to inherit",
  vec3: "enter a number in each box",
  vec2: "enter a number in each box",
  optnum: "enter a number, or tick “automatic”",
  select: "choose one of the listed options",
  bool: "tick or untick the box",
  file: "choose a file",
};
const fmtNum = (x) => (typeof x === "number" ? String(Math.round(x * 1e6) / 1e6) : String(x));

// One error as a sentence without the field's name; `component` names an element of a vector.
function sentence(e, kind) {
  const c = e.ctx || {};
  switch (e.type) {
    case "greater_than_equal": return `must be at least ${fmtNum(c.ge)}`;
    case "greater_than": return `must be more than ${fmtNum(c.gt)}`;
    case "less_than_equal": return `must be at most ${fmtNum(c.le)}`;
    case "less_than": return `must be less than ${fmtNum(c.lt)}`;
    case "missing": return "is required";
    case "extra_forbidden": return "is not a field here";
    case "literal_error": case "enum": return c.expected ? `choose one of ${String(c.expected).replace(/'/g, "")}` : ACCEPTS.select;
    case "too_short": case "too_long": return kind && ACCEPTS[kind] ? ACCEPTS[kind] : "has the wrong number of elements";
    default:
      if (FORM_TYPES.has(e.type)) return kind && ACCEPTS[kind] ? ACCEPTS[kind] : plainMsg(e.msg);
      return plainMsg(e.msg);
  }
}
// The server's own message, without pydantic's prefixes.
function plainMsg(msg) {
  const m = String(msg || "is not accepted").replace(/^Value error, /, "").replace(/^Assertion failed, /, "");
  return m.replace(/^Input should be /, "should be ");
}

// The message of all errors one control got (several when each branch of a union failed):
// a broken rule or bound is more telling than "not a number", so it wins.
export function describe(errors, kind) {
  const specific = errors.filter((e) => !FORM_TYPES.has(e.type));
  const chosen = specific.length ? specific : errors.slice(0, 1);
  return [...new Set(chosen.map((e) => sentence(e, kind)))].join("; ");
}

// The errors of a 422, grouped by the path they name: [{path (array), key ("a.0.b"), errors}].
export function groupErrors(detail, scene) {
  const groups = new Map();
  for (const e of Array.isArray(detail) ? detail : []) {
    const path = locToPath(e.loc, scene);
    const key = path.join(".");
    if (!groups.has(key)) groups.set(key, { path, key, errors: [] });
    groups.get(key).errors.push(e);
  }
  // A union's branches report at different depths (the scalar at `diffuse`, the triple at `diffuse.0`):
  // an error whose path extends another's by a component index belongs to the shorter one.
  for (const g of [...groups.values()]) {
    const last = g.path[g.path.length - 1];
    const parent = groups.get(g.path.slice(0, -1).join("."));
    if (typeof last === "number" && parent && g.path.length > 1) { parent.errors.push(...g.errors.map((e) => ({ ...e, component: last }))); groups.delete(g.key); }
  }
  return [...groups.values()];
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
