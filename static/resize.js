// The image's corner grip: drag it (or focus it and press the arrow keys) to render the scene at
// another size. While dragging, the image is only stretched; on release the scene's width and height
// become the new size, in the scene's own pixels (a phone shows the image smaller than its pixels), and
// the scene renders again at that size.
import { el } from "./dom.js";

const MIN = 16, MAX = 2048, STEP = 32;

export class ViewResizer {
  // stage: the image's box; view: the <img>; getSize: () => [width, height] of the scene;
  // onResize: (width, height) => the scene takes the new size.
  constructor({ stage, view, getSize, onResize }) {
    this.view = view;
    this.getSize = getSize;
    this.onResize = onResize;
    this.grip = el("div", { class: "grip", id: "view-grip", tabindex: "0", role: "slider",
      "aria-label": "Image size: drag, or arrow keys (shift: larger steps)", "aria-valuetext": "" });
    stage.append(this.grip);
    this.stage = stage;
    this.drag = null;
    const stop = (e) => e.stopPropagation();
    this.grip.addEventListener("pointerdown", (e) => this.start(e));
    this.grip.addEventListener("pointermove", (e) => this.move(e));
    this.grip.addEventListener("pointerup", (e) => { stop(e); this.end(); });
    this.grip.addEventListener("pointercancel", (e) => { stop(e); this.cancel(); });
    this.grip.addEventListener("click", stop);
    this.grip.addEventListener("keydown", (e) => this.key(e));
    this.label();
  }

  label() {
    const [w, h] = this.getSize();
    this.grip.setAttribute("aria-valuetext", `${w} × ${h} pixels`);
    this.grip.title = `${w} × ${h}: drag to resize`;
  }

  start(e) {
    e.stopPropagation();
    e.preventDefault();
    const box = this.view.getBoundingClientRect();
    const [w, h] = this.getSize();
    // Scene pixels per CSS pixel: the image may be shown smaller than its pixels.
    this.drag = { x: e.clientX, y: e.clientY, cssW: box.width, cssH: box.height, kx: w / box.width, ky: h / box.height };
    this.grip.setPointerCapture(e.pointerId);
    this.stage.classList.add("resizing");
  }

  size() {
    const d = this.drag;
    return [d.cssW + d.dx, d.cssH + d.dy].map((v, i) => Math.round(Math.max(MIN, Math.min(MAX, v * (i ? d.ky : d.kx)))));
  }

  move(e) {
    const d = this.drag;
    if (!d) return;
    e.stopPropagation();
    d.dx = e.clientX - d.x; d.dy = e.clientY - d.y;
    const [w, h] = this.size();
    this.view.style.width = `${Math.round(w / d.kx)}px`;
    this.view.style.height = `${Math.round(h / d.ky)}px`;
    this.grip.title = `${w} × ${h}`;
  }

  end() {
    const d = this.drag;
    const size = d && d.dx !== undefined ? this.size() : null;
    this.drag = null;
    this.stage.classList.remove("resizing");
    if (!size) return;
    this.onResize(...size);
    this.label();
  }

  cancel() { this.drag = null; this.stage.classList.remove("resizing"); this.onResize(...this.getSize()); }

  key(e) {
    const steps = { ArrowRight: [1, 0], ArrowLeft: [-1, 0], ArrowDown: [0, 1], ArrowUp: [0, -1] };
    if (!steps[e.key]) return;
    e.preventDefault();
    e.stopPropagation();
    const n = e.shiftKey ? 4 * STEP : STEP;
    const [w, h] = this.getSize();
    const [sx, sy] = steps[e.key];
    this.onResize(Math.max(MIN, Math.min(MAX, w + sx * n)), Math.max(MIN, Math.min(MAX, h + sy * n)));
    this.label();
  }
}
