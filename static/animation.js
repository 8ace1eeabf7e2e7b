// "Play" in the side-by-side section: POST /render/animation with everything it takes — the sweep as
// one track (its values spread evenly over the animation's time, first to last; a path may name a
// vector's component, objects.0.transform.rotate.1), a turntable, the frame count, frames a second,
// the longest side, the format and WebP's quality — shown as an animated image with a line that names the frame on
// screen and its value, and a link to download it.
import { el } from "./dom.js";

const $ = (id) => document.getElementById(id);
const FORMATS = { webp: "webp", apng: "png", gif: "gif" };     // format → the downloaded file's extension

// The sweep's values as the animation's keys: [[0, first], …, [1, last]], or null when one is not a number.
export function sweepKeys(values) {
  const nums = values.map((v) => (typeof v === "number" ? v : Number(v)));
  if (!nums.length || nums.some((v) => !Number.isFinite(v))) return null;
  if (nums.length === 1) return [[0, nums[0]]];
  return nums.map((v, i) => [i / (nums.length - 1), v]);
}

// The value of keys at time t, as the service interpolates a track (renderer/animation.py): linear
// between keys, the end keys' values outside them.
export function valueAt(keys, t) {
  if (t <= keys[0][0]) return keys[0][1];
  for (let i = 1; i < keys.length; i++) {
    const [t1, v1] = keys[i];
    if (t <= t1) {
      const [t0, v0] = keys[i - 1];
      return t1 > t0 ? v0 + ((v1 - v0) * (t - t0)) / (t1 - t0) : v1;
    }
  }
  return keys[keys.length - 1][1];
}

const short = (x) => String(Math.round(x * 1000) / 1000).replace("-", "−");

function numberBox(id, label, value, { min, max, step = 1, title = "" } = {}) {
  const input = el("input", { type: "number", id, value: String(value), min, max, step, title });
  return [input, el("label", { for: id, class: "check" }, label, input)];
}

export class AnimationPlayer {
  // getScene: () => the scene as the page holds it; describe: (status, text) => a non-422 answer in words.
  constructor({ getScene, describe }) {
    this.getScene = getScene;
    this.describe = describe;
    this.ctl = null;
    this.url = null;
    this.timer = null;
    const [frames, framesLabel] = numberBox("animation-frames", "Frames", 24, { min: 1, max: 240 });
    const [fps, fpsLabel] = numberBox("animation-fps", "Frames a second", 12, { min: 0.1, max: 100, step: "any" });
    const [side, sideLabel] = numberBox("animation-size", "Longest side (px)", 256, { min: 16, max: 1024,
      title: "The animation's frames are the scene scaled to this longest side" });
    const format = el("select", { id: "animation-format" },
      el("option", { value: "webp" }, "WebP"), el("option", { value: "apng" }, "APNG (lossless)"), el("option", { value: "gif" }, "GIF"));
    const quality = el("input", { type: "number", id: "animation-quality", min: 1, max: 100, step: 1, placeholder: "lossless",
      title: "WebP only: lossy at this quality (1-100); empty, lossless" });
    format.addEventListener("change", () => { quality.disabled = format.value !== "webp"; });
    const turn = el("input", { type: "checkbox", id: "animation-turntable" });
    const [degrees, degreesLabel] = numberBox("animation-degrees", "degrees", 360, { min: -3600, max: 3600, step: "any" });
    Object.assign(this, { frames, fps, side, format, quality, turn, degrees });
    const options = el("fieldset", { id: "animation-options", class: "animation-options" },
      el("legend", {}, "Animation (Play)"), framesLabel, fpsLabel, sideLabel,
      el("label", { for: format.id, class: "check" }, "Format", format),
      el("label", { for: quality.id, class: "check" }, "Quality", quality),
      el("span", { class: "check" }, turn, el("label", { for: turn.id }, "Turntable"), degreesLabel),
      el("p", { class: "hint" }, "Play animates the sweep's numbers (a vector's component too: objects.0.transform.rotate.1) "
        + "from the first value to the last, and with Turntable the camera orbits its target."));
    this.img = el("img", { id: "animation-view", alt: "", "data-state": "empty" });
    this.frameLine = el("p", { id: "animation-frame", class: "frame-line", "aria-live": "off" });
    this.status = el("p", { id: "animation-status", "aria-live": "polite" });
    this.download = el("a", { id: "animation-download", class: "button", href: "#", download: "shaded-animation.webp",
      hidden: true }, "Download animation");
    this.close = el("button", { type: "button", id: "animation-close", onclick: () => this.hide() }, "Close");
    // The strip's figure style; the box around it, not the flex strip, is what `hidden` hides.
    this.box = el("div", { id: "animation", hidden: true }, el("div", { class: "strip" },
      el("figure", { "aria-label": "The animation" }, this.img, this.frameLine, el("figcaption", {}, this.status),
        el("div", { class: "actions" }, this.download, this.close))));
    const play = el("button", { type: "button", id: "sweep-play", onclick: () => this.play() }, "Play");
    $("strip-run").after(play);
    $("strip").after(options, this.box);
  }

  hide() {
    if (this.ctl) this.ctl.abort();
    this.stopLabels();
    this.box.hidden = true;
  }

  stopLabels() {
    if (this.timer) cancelAnimationFrame(this.timer);
    this.timer = null;
  }

  // The line under the image: which frame the image shows and its value, kept in step with the
  // image's own playback from the moment it starts (frame i is at time i / (N − 1)).
  runLabels(n, fps, describeFrame) {
    this.stopLabels();
    const t0 = performance.now();
    const tick = () => {
      const i = Math.floor(((performance.now() - t0) / 1000) * fps) % n;
      const text = describeFrame(i);
      if (this.frameLine.textContent !== text) {
        this.frameLine.textContent = text;
        this.frameLine.dataset.frame = String(i);
      }
      this.timer = requestAnimationFrame(tick);
    };
    tick();
  }

  // What went wrong, with the old animation taken away: a failed Play never leaves the last one shown.
  failed(message) {
    this.stopLabels();
    if (this.url) URL.revokeObjectURL(this.url);
    this.url = null;
    this.img.removeAttribute("src");
    this.img.dataset.state = "error";
    this.download.hidden = true;
    this.download.href = "#";
    this.frameLine.textContent = "";
    this.status.classList.add("err");
    this.status.textContent = message;
  }

  async play() {
    if (this.ctl) this.ctl.abort();
    const ctl = (this.ctl = new AbortController());
    const path = $("sweep-path").value.trim();
    const values = $("sweep-values").value.split(",").map((s) => s.trim()).filter(Boolean);
    this.box.hidden = false;
    this.status.classList.remove("err");
    const keys = path ? sweepKeys(values) : null;
    const turntable = this.turn.checked;
    const degrees = Number(this.degrees.value);
    const frames = Math.round(Number(this.frames.value));
    const fps = Number(this.fps.value);
    const side = Math.round(Number(this.side.value));
    const q = this.quality.value.trim() === "" ? null : Number(this.quality.value);
    const bad = !Number.isInteger(frames) || frames < 1 ? "Frames must be a whole number of at least 1."
      : q !== null && this.format.value === "webp" && !(Number.isInteger(q) && q >= 1 && q <= 100) ? "Quality must be a whole number from 1 to 100, or empty for lossless."
      : !(fps >= 0.1 && fps <= 100) ? "Frames a second must be from 0.1 to 100."
        : !(side >= 16 && side <= 1024) ? "The longest side must be from 16 to 1024 pixels."
          : turntable && !Number.isFinite(degrees) ? "The turntable's degrees must be a number."
            : !keys && !turntable ? "Play animates numbers: enter a parameter path and numeric values (its colour "
              + "channel, shininess, a coefficient, objects.0.transform.rotate.1…) separated by commas, or tick Turntable."
              : null;
    if (bad) { this.failed(bad); return; }
    const scene = structuredClone(this.getScene());
    const w = Number(scene.width) || 512, h = Number(scene.height) || 512;
    const k = side / Math.max(w, h);
    scene.width = Math.max(1, Math.round(w * k)); scene.height = Math.max(1, Math.round(h * k));
    const fmt = this.format.value;
    // A preview: WebP's fast effort (its small one takes some forty times as long over many frames).
    scene.output = { ...(scene.output || {}), compression: "fast" };
    delete scene.output.format;
    const body = { scene, frames, fps, format: fmt, tracks: keys ? [{ path, keys }] : [] };
    if (fmt === "webp" && q !== null) body.quality = q;
    if (turntable) body.turntable = { degrees };
    const what = [keys ? `${path} from ${values[0]} to ${values[values.length - 1]}` : null,
      turntable ? `a ${short(degrees)}° turntable` : null].filter(Boolean).join(" and ");
    const ignored = !keys && path && values.length ? ` (the sweep ${path} = ${values.join(", ")} is not numbers: left out)` : "";
    this.img.dataset.state = "loading";
    this.status.textContent = `Rendering ${frames} frames of ${what}${ignored}…`;
    try {
      const r = await fetch("/render/animation", { method: "POST", headers: { "Content-Type": "application/json" },
        body: JSON.stringify(body), signal: ctl.signal });
      if (!r.ok) {
        const text = await r.text();
        let msg = this.describe(r.status, text);
        if (r.status === 422) {
          try { msg = JSON.parse(text).detail.map((e) => `${e.loc.slice(1).join(".")}: ${e.msg}`).join("; "); } catch { /* not the usual body: as it came */ }
        }
        throw new Error(msg);
      }
      const warnings = readWarnings(r.headers.get("X-Render-Warnings"));
      const blob = await r.blob();
      if (ctl !== this.ctl) return;
      if (this.url) URL.revokeObjectURL(this.url);
      this.url = URL.createObjectURL(blob);
      this.img.src = this.url;
      this.img.alt = `The scene as ${what}`;
      await this.img.decode();
      this.img.dataset.state = "ok";
      this.download.href = this.url;
      this.download.download = `shaded-animation.${FORMATS[fmt]}`;
      this.download.hidden = false;
      this.status.textContent = `${frames} frames of ${what}${ignored} at ${short(fps)} frames a second `
        + `(${scene.width}×${scene.height}, ${fmt}, ${Math.round(blob.size / 1024)} KB).`;
      for (const line of warnings) this.status.append(el("span", { class: "warn-line" }, ` ${line}`));
      this.runLabels(frames, fps, (i) => {
        const t = frames > 1 ? i / (frames - 1) : 0;
        const parts = [`Frame ${i + 1} of ${frames}`];
        if (keys) parts.push(`${path} = ${short(valueAt(keys, t))}`);
        if (turntable) parts.push(`turntable ${short(degrees * t)}°`);
        return parts.join(" · ");
      });
    } catch (e) {
      if (e.name === "AbortError") return;
      this.failed(`The animation could not be made: ${e.message}`);
    }
  }
}

// X-Render-Warnings (a JSON list of lines), or [].
export function readWarnings(header) {
  try { const w = header ? JSON.parse(header) : []; return Array.isArray(w) ? w.map(String) : []; } catch { return []; }
}
