// The compact description the controls are generated from: one entry per scene field.
// kind: num (slider + box), int, select, color (picker + "r, g, b"), coef (number or triple),
// vec2/vec3 (one box per component), bool, optnum / optcolor (null = automatic / inherit).
// min/max bound the slider only; any value typed in a box goes to the server unchanged.
// short: the name a strip's caption uses ("k_d = 0.2"); hint: a line of help under the control;
// file: a model file with its companions (static/models.js; `multiple`: several files at once).
// when(get): why the field does not apply to the scene as it stands (the control is disabled), or null.

import { ACCEPT } from "./models.js";

const f = (key, kind, label, opts = {}) => ({ key, kind, label, ...opts });

export const SCENE = [
  f("width", "int", "Width (px)", { def: 512, min: 16, max: 1024, step: 16 }),
  f("height", "int", "Height (px)", { def: 512, min: 16, max: 1024, step: 16 }),
  f("background", "color", "Background", { def: [0, 0, 0] }),
  f("ambient", "color", "Global ambient I_a", { def: [0.2, 0.2, 0.2] }),
  f("lighting", "select", "Specular model", { def: "phong", options: ["phong", "blinn_phong"], short: "specular model" }),
  f("shading", "select", "Shading mode", { def: "phong", options: ["flat", "gouraud", "phong"], short: "shading" }),
];

export const CAMERA = [
  f("projection", "select", "Projection", { def: "perspective", options: ["perspective", "orthographic"] }),
  f("position", "vec3", "Eye position", { def: [0, 0, 5] }),
  f("target", "vec3", "Target", { def: [0, 0, 0] }),
  f("up", "vec3", "Up", { def: [0, 1, 0] }),
  f("fov", "num", "Field of view (°)", { def: 45, min: 1, max: 170, step: 1 }),
  f("height", "num", "Ortho view height", { def: 2, min: 0.1, max: 40, step: 0.1 }),
  f("near", "optnum", "Near plane", { def: null, auto: "automatic" }),
  f("far", "optnum", "Far plane", { def: null, auto: "automatic" }),
  f("fit", "bool", "Frame the objects (fit)", { def: false,
    hint: "The distance (or ortho height) that frames every object, looking from Eye position towards Target; dragging the image takes over the framed camera." }),
];

const POS = f("position", "vec3", "Position", { def: [2, 4, 3] });
const DIR = f("direction", "vec3", "Direction (travels)", { def: [1, -1, -1] });
const ATT = f("attenuation", "vec3", "Attenuation c, l, q", { def: [1, 0, 0], labels: ["c", "l", "q"] });

export const LIGHT_TYPES = {
  point: [POS, ATT],
  directional: [DIR],
  spot: [POS, { ...DIR, def: [0, -1, 0] }, ATT,
    f("cutoff", "num", "Cutoff (°)", { def: 30, min: 1, max: 90, step: 1, short: "cutoff",
      hint: "The cone's half-angle: lit where β ≤ cutoff. At 90° the spot lights the whole half-space it faces, so a wide cone's edge may lie outside the floor." }),
    f("exponent", "num", "Exponent ε", { def: 0, min: 0, max: 128, step: 1, short: "ε",
      hint: "f_spot = (cos β)^ε: 0 lights the cone evenly, larger values fade it towards the edge." }),
    f("penumbra", "num", "Penumbra", { def: 0, min: 0, max: 1, step: 0.01, short: "penumbra" })],
};

export const LIGHT_COMMON = [
  f("color", "color", "Colour", { def: [1, 1, 1] }),
  f("intensity", "num", "Intensity", { def: 1, min: 0, max: 5, step: 0.05 }),
  f("ambient", "color", "Local ambient A", { def: [0, 0, 0] }),
  f("specular", "optcolor", "Specular colour", { def: null, auto: "same as colour" }),
  f("cast_shadows", "bool", "Casts shadows", { def: false, hint: "Needs a shadow technique other than none (Shadows, above)." }),
];

const RADIUS = f("radius", "num", "Radius", { def: 1, min: 0.05, max: 5, step: 0.05 });
const SEGMENTS = f("segments", "int", "Segments", { def: 64, min: 3, max: 256, step: 1 });
export const SHAPES = {
  sphere: [RADIUS, SEGMENTS, f("rings", "int", "Rings", { def: 32, min: 2, max: 128, step: 1 })],
  box: [f("size", "vec3", "Size", { def: [1, 1, 1] })],
  plane: [f("size", "vec2", "Size x, z", { def: [10, 10] }),
    f("subdivisions", "int", "Subdivisions", { def: 1, min: 1, max: 64, step: 1 })],
  cylinder: [RADIUS, f("height", "num", "Height", { def: 2, min: 0.05, max: 10, step: 0.05 }), SEGMENTS],
  cone: [RADIUS, f("height", "num", "Height", { def: 2, min: 0.05, max: 10, step: 0.05 }), SEGMENTS],
  torus: [RADIUS, f("tube", "num", "Tube radius", { def: 0.25, min: 0.01, max: 2, step: 0.01 }), SEGMENTS,
    f("rings", "int", "Rings", { def: 32, min: 3, max: 128, step: 1 })],
  mesh: [
    f("data", "file", "Model file", { accept: ACCEPT, multiple: true,
      hint: "OBJ with its MTL and images, glTF with its .bin and images, GLB, PLY, STL, or a zip of them: choose the model and the files it names together." }),
    f("up_axis", "select", "Up axis", { def: "y", options: ["y", "z"], hint: "z for most CAD and STL files: their +z is turned to the scene's +y." }),
    f("unit", "select", "Unit", { def: null, options: [null, "m", "cm", "mm", "km", "in", "ft"], none: "metres (as written)" }),
    f("crease_angle", "select", "Crease angle (°)", { def: null, options: [null, "flat", "smooth", 30, 45, 60, 90], none: "the format's",
      hint: "Normals where the file has none (or instead of its own): split where faces meet at more than this angle." }),
  ],
};

export const OBJECT_COMMON = [
  f("shading", "select", "Shading (object)", { def: null, options: [null, "flat", "gouraud", "phong"], none: "scene's" }),
  f("cast_shadows", "bool", "Casts a shadow (when a light casts)", { def: true }),
  f("receive_shadows", "bool", "Receives shadows", { def: true }),
];

export const TRANSFORM = [
  f("translate", "vec3", "Translate", { def: [0, 0, 0] }),
  f("rotate", "vec3", "Rotate x, y, z (°)", { def: [0, 0, 0] }),
  f("scale", "coef", "Scale", { def: 1, min: 0.1, max: 4, step: 0.05 }),
];

export const MATERIAL = [
  f("color", "color", "Colour C", { def: [1, 1, 1] }),
  f("ambient", "coef", "k_a (ambient)", { def: 0.2, min: 0, max: 1, step: 0.01, short: "k_a" }),
  f("diffuse", "coef", "k_d (diffuse)", { def: 0.8, min: 0, max: 1, step: 0.01, short: "k_d" }),
  f("specular", "coef", "k_s (specular)", { def: 0, min: 0, max: 1, step: 0.01, short: "k_s" }),
  f("shininess", "num", "Shininess k", { def: 32, min: 0, max: 256, step: 1, short: "k" }),
  f("emission", "color", "Emission", { def: [0, 0, 0] }),
];

// Which of a procedural source's fields its kind reads (renderer/scene/texture.py): `base` is the
// source's path, e.g. objects.0.texture.procedural.
const kindOf = (get, base) => get(`${base}.kind`) ?? "checker";
const notFakeSphere = (get, base) => (kindOf(get, base) === "fake_sphere" ? "fake_sphere is the lecture's fixed grey disc" : null);
const noiseOnly = (get, base) => (kindOf(get, base) === "noise" ? null : "used by kind noise only");
const procedural = (c0, c1) => [
  f("kind", "select", "Procedural kind", { def: "checker", options: ["checker", "stripes", "fake_sphere", "noise"] }),
  f("scale", "num", "Scale", { def: 8, min: 0.5, max: 64, step: 0.5, when: notFakeSphere }),
  f("colors.0", "color", c0, { def: [1, 1, 1], when: notFakeSphere }),
  f("colors.1", "color", c1, { def: [0.1, 0.1, 0.1], when: notFakeSphere }),
  f("seed", "int", "Noise seed", { def: 0, min: 0, max: 100, step: 1, when: noiseOnly }),
];
export const PROCEDURAL = procedural("Colour 0", "Colour 1");
// A bump map's height is the source's luminance: its two colours are two heights.
export const PROCEDURAL_HEIGHT = procedural("Height 0 (a luminance)", "Height 1 (a luminance)");

export const ADDRESSING = [
  f("repeat", "vec2", "Repeat s, t", { def: [1, 1] }),
  f("offset", "vec2", "Offset s, t", { def: [0, 0] }),
  f("wrap", "select", "Wrap (images)", { def: "repeat", options: ["repeat", "clamp", "mirror"] }),
  f("filter", "select", "Filter (images)", { def: "linear", options: ["nearest", "linear", "mipmap"] }),
];

// A cut-out reads an image's alpha (renderer/scene/texture.py): a procedural texture is opaque.
const imageOnly = (get, base) => (get(`${base}.image`) == null ? "an image texture's alpha cuts holes; a procedural one is opaque" : null);

export const TEXTURE_MODE = [
  f("mode", "select", "Mode", { def: "modulate", options: ["modulate", "replace"] }),
  f("alpha_cutoff", "optnum", "Alpha cutoff (holes where alpha is below)", { def: null, auto: "none", start: 0.5, when: imageOnly }),
];

// An object's translucency (renderer/scene/blending.py).
export const BLEND_OBJECT = [
  f("opacity", "num", "Opacity α", { def: 1, min: 0, max: 1, step: 0.01,
    hint: "Below 1 the object is composited over what is behind it (blended objects draw farthest first)." }),
  f("texture_alpha", "bool", "Times the image texture's alpha", { def: true }),
];

export const BUMP = [
  f("strength", "num", "Strength", { def: 1, min: -0.1, max: 0.1, step: 0.001 }),
];
// A normal map's strength scales its s and t components (glTF's normalTexture.scale).
export const NORMAL_MAP = [
  f("strength", "num", "Strength (s, t scale)", { def: 1, min: 0, max: 4, step: 0.05 }),
];

// The technique decides which of the other shadow fields mean anything.
const technique = (get) => get("shadows.technique") ?? "map";
const mapOnly = (get) => (technique(get) === "map" ? null : "used by technique map (the shadow buffer) only");
const planarOnly = (get) => (technique(get) === "planar" ? null : "used by technique planar only");
export const SHADOWS = [
  f("technique", "select", "Technique", { def: "map", options: ["map", "planar", "none"], short: "shadows" }),
  f("map_size", "select", "Map size", { def: 2048, options: [64, 128, 256, 512, 1024, 2048, 4096, 8192], when: mapOnly }),
  f("filter", "select", "Filter", { def: "hard", options: ["hard", "pcf"], when: mapOnly }),
  f("pcf_radius", "num", "PCF radius (texels)", { def: 1, min: 0.25, max: 16, step: 0.25,
    when: (get) => mapOnly(get) || ((get("shadows.filter") ?? "hard") === "pcf" ? null : "used by filter pcf only") }),
  f("bias", "optnum", "Depth bias", { def: null, auto: "automatic", when: mapOnly }),
  f("plane.point", "vec3", "Planar: plane point", { def: [0, 0, 0], when: planarOnly }),
  f("plane.normal", "vec3", "Planar: plane normal", { def: [0, 1, 0], when: planarOnly }),
];

export const OUTPUT = [
  f("format", "select", "Format", { def: "png", options: ["png", "jpeg", "webp"] }),
  f("quality", "int", "Quality (jpeg, webp)", { def: 90, min: 1, max: 100, step: 1 }),
  f("samples", "select", "Samples (MSAA)", { def: 1, options: [1, 2, 4, 8] }),
  f("encoding", "select", "Encoding", { def: "linear", options: ["linear", "srgb"] }),
  f("alpha", "bool", "Transparent background", { def: false }),
  f("layer", "select", "Layer", { def: "combined", short: "layer",
    options: ["combined", "ambient", "diffuse", "specular", "shadow", "normal", "depth", "uv"] }),
  f("compression", "select", "Compression", { def: "fast", options: ["fast", "small"] }),
];

// Parameters offered for the side-by-side sweep (any path can be typed too).
export const SWEEPS = [
  { path: "shading", label: "Shading mode (all objects)", values: ["flat", "gouraud", "phong"] },
  { path: "lighting", label: "Specular model", values: ["phong", "blinn_phong"] },
  { path: "objects.0.material.shininess", label: "Shininess of object 1", values: [2, 8, 32, 128, 512] },
  { path: "objects.0.material.diffuse", label: "k_d of object 1", values: [0, 0.2, 0.4, 0.6, 0.8, 1] },
  { path: "objects.0.material.ambient", label: "k_a of object 1", values: [0, 0.1, 0.3, 0.5, 0.7] },
  { path: "objects.0.material.specular", label: "k_s of object 1", values: [0, 0.25, 0.5, 0.75, 1] },
  { path: "output.layer", label: "Layer", values: ["ambient", "diffuse", "specular", "combined", "normal"] },
  { path: "shadows.technique", label: "Shadow technique", values: ["none", "planar", "map"] },
  { path: "objects.0.texture.mode", label: "Texture mode of object 1 (it needs a texture)", values: ["modulate", "replace"] },
];
