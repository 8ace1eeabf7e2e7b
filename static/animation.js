// "Play" in the side-by-side section: the current sweep as one track of POST /render/animation (its
// values spread evenly over the animation's time, first to last), shown as an animated image beside
// the live one, with a link to download it.
import { el } from "./dom.js";

const FRAMES = 24;          // 2 s at 12 fps
const FPS = 12;
const SIDE = 256;           // the animation's longest side, in pixels (the strip's images are 320 at most)
const $ = (id) => document.getElementById(id);

// The sweep's values as the animation's keys: [[0, first], …, [1, last]], or null when one is not a number.
export function sweepKeys(values) {
  const nums = values.map((v) => (typeof v === "number" ? v : Number(v)));
  if (!nums.length || nums.some((v) => !Number.isFinite(v))) return null;
  if (nums.length === 1) return [[0, nums[0]]];
  return nums.map((v, i) => [i / (nums.length - 1), v]);
}

export class AnimationPlayer {
  // getScene: () => the scene as the page holds it; describe: (status, text) => a non-422 answer in words.
  constructor({ getScene, describe }) {
    this.getScene = getScene;
    this.describe = describe;
    this.ctl = null;
    this.url = null;
    this.img = el("img", { id: "animation-view", alt: "", "data-state": "empty" });
    this.status = el("p", { id: "animation-status", "aria-live": "polite" });
    this.download = el("a", { id: "animation-download", class: "button", href: "#", download: "shaded-animation.webp",
      hidden: true }, "Download animation");
    this.close = el("button", { type: "button", id: "animation-close", onclick: () => this.hide() }, "Close");
    // The strip's figure style; the box around it, not the flex strip, is what `hidden` hides.
    this.box = el("div", { id: "animation", hidden: true }, el("div", { class: "strip" },
      el("figure", { "aria-label": "The sweep, animated" }, this.img, el("figcaption", {}, this.status),
        el("div", { class: "actions" }, this.download, this.close))));
    $("viewer").append(this.box);
    const play = el("button", { type: "button", id: "sweep-play", onclick: () => this.play() }, "Play");
    $("strip-run").after(play);
  }

  hide() {
    if (this.ctl) this.ctl.abort();
    this.box.hidden = true;
  }

  async play() {
    if (this.ctl) this.ctl.abort();
    const ctl = (this.ctl = new AbortController());
    const path = $("sweep-path").value.trim();
    const values = $("sweep-values").value.split(",").map((s) => s.trim()).filter(Boolean);
    this.box.hidden = false;
    this.status.classList.remove("err");
    const keys = sweepKeys(values);
    if (!path || !keys) {
      this.status.classList.add("err");
      this.status.textContent = "Play animates numbers: enter a parameter path and numeric values (its colour, "
        + "shininess, a coefficient…) separated by commas.";
      return;
    }
    const scene = structuredClone(this.getScene());
    const w = Number(scene.width) || 512, h = Number(scene.height) || 512;
    const k = Math.min(1, SIDE / Math.max(w, h));
    scene.width = Math.max(1, Math.round(w * k)); scene.height = Math.max(1, Math.round(h * k));
    // A preview: WebP's fast effort (its small one takes some forty times as long over many frames).
    scene.output = { ...(scene.output || {}), compression: "fast" };
    const body = { scene, frames: FRAMES, fps: FPS, format: "webp", tracks: [{ path, keys }] };
    this.img.dataset.state = "loading";
    this.status.textContent = `Rendering ${FRAMES} frames of ${path} from ${values[0]} to ${values[values.length - 1]}…`;
    try {
      const r = await fetch("/render/animation", { method: "POST", headers: { "Content-Type": "application/json" },
        body: JSON.stringify(body), signal: ctl.signal });
      if (!r.ok) {
        const text = await r.text();
        let msg = this.describe(r.status, text);
        if (r.status === 422) {
          try { msg = JSON.parse(text).detail.map((e) => e.msg).join("; "); } catch { /* not the usual body: as it came */ }
        }
        throw new Error(msg);
      }
      const blob = await r.blob();
      if (ctl !== this.ctl) return;
      if (this.url) URL.revokeObjectURL(this.url);
      this.url = URL.createObjectURL(blob);
      this.img.src = this.url;
      this.img.alt = `The scene as ${path} goes from ${values[0]} to ${values[values.length - 1]}`;
      await this.img.decode();
      this.img.dataset.state = "ok";
      this.download.href = this.url;
      this.download.hidden = false;
      this.status.textContent = `${FRAMES} frames of ${path}: ${values.join(", ")} at ${FPS} frames a second `
        + `(${scene.width}×${scene.height}, ${Math.round(blob.size / 1024)} KB).`;
    } catch (e) {
      if (e.name === "AbortError") return;
      this.img.dataset.state = "error";
      this.status.classList.add("err");
      this.status.textContent = `The animation could not be made: ${e.message}`;
    }
  }
}
