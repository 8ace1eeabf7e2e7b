// The main view's render loop. At most one request is in flight. While the user drags (a slider, a
// colour picker, the image), previews with a quarter of the pixels go out back to back, each
// carrying the newest state, so a drag shows a stream of frames; states that were superseded before
// they could be sent are dropped. The full-size frame follows on release, or once the drag has
// paused for SETTLE_MS. A typed edit waits EDIT_MS, then asks for the full frame at once, aborting a
// full-size request whose state it supersedes. A large body (a model file) reports its upload's
// progress (static/upload.js).
import { postJson } from "./upload.js";

export const PREVIEW_SCALE = 0.5;   // per axis: a quarter of the pixels
const SETTLE_MS = 250;              // a pause this long in a drag brings the full-size frame
const EDIT_MS = 120;                // typing: wait for a short pause before rendering
const MIN_PREVIEW_SIDE = 64;        // smaller scenes go out full size: a preview would gain nothing

// The scene to send for a preview: the same scene with a quarter of the pixels; null where a
// preview would not show the same scene (a size the server would refuse as typed) or gain nothing.
export function previewScene(scene) {
  const side = (v) => (v === undefined ? 512 : Number.isInteger(v) && v > 0 ? v : null);
  const w = side(scene.width), h = side(scene.height);
  if (w === null || h === null || Math.min(w, h) < MIN_PREVIEW_SIDE) return null;
  return { ...scene, width: Math.max(1, Math.round(w * PREVIEW_SCALE)), height: Math.max(1, Math.round(h * PREVIEW_SCALE)) };
}

export class LiveRenderer {
  // getScene(): the current scene; show(result), fail(result): a response reached the page.
  // result: {kind: "preview" | "full", response, blob?, detail?, text?, ms, size: [w, h] (full size)}.
  // progress(sent, total, done, kind): a large body's upload under way (bytes).
  constructor({ getScene, show, fail, busy, progress }) {
    Object.assign(this, { getScene, show, fail, busy: busy || (() => {}), progress: progress || null });
    this.inflight = null;        // {ctl, kind}
    this.wantPreview = false;
    this.wantFull = false;
    this.held = false;           // a pointer is down on something that drags the scene
    this.liveSinceFull = false;  // a preview state has been shown or asked for since the last full frame
    this.editTimer = null;
    this.settleTimer = null;
    this.sent = { preview: 0, full: 0, aborted: 0 };
    this.seq = 0;                // requests in the order they were sent: a result carries its number
  }

  // A change made by dragging: stream previews.
  live() {
    this.liveSinceFull = true;
    this.wantPreview = true;
    clearTimeout(this.editTimer);
    this.#abortStaleFull();
    clearTimeout(this.settleTimer);
    this.settleTimer = setTimeout(() => this.full(), SETTLE_MS);
    this.pump();
  }

  // (The settle timer fires with the pointer still down too: a paused drag shows full detail, and
  // moving again aborts that frame if it is still on its way.)

  // A typed or chosen change: the full frame after a short pause (0: at once).
  edit(delay = EDIT_MS) {
    clearTimeout(this.editTimer);
    this.editTimer = setTimeout(() => this.full(), delay);
  }

  // The full-size frame of the current state, as soon as nothing is in flight.
  full() {
    clearTimeout(this.editTimer); clearTimeout(this.settleTimer);
    this.wantPreview = false;
    this.wantFull = true;
    this.liveSinceFull = false;
    this.#abortStaleFull();
    this.pump();
  }

  hold() { this.held = true; }
  release() {
    if (!this.held) return;
    this.held = false;
    if (this.liveSinceFull) this.full();
  }

  // A full-size request in flight whose state is already out of date is worth nothing: abort it.
  #abortStaleFull() {
    if (this.inflight && this.inflight.kind === "full") {
      this.inflight.ctl.abort();
      this.sent.aborted += 1;
      this.inflight = null;
    }
  }

  pump() {
    if (this.inflight) return;
    let kind = null, body = null;
    const scene = this.getScene();
    if (this.wantPreview) {
      this.wantPreview = false;
      const small = previewScene(scene);
      if (small) { kind = "preview"; body = small; } else this.wantFull = true;
    }
    if (!kind && this.wantFull) { this.wantFull = false; kind = "full"; body = scene; }
    if (!kind) { this.busy(false); return; }
    this.#send(kind, body, [Number(scene.width) || 512, Number(scene.height) || 512]);
  }

  async #send(kind, scene, size) {
    const ctl = new AbortController();
    const mine = { ctl, kind };
    this.inflight = mine;
    this.sent[kind] += 1;
    this.busy(true, kind);
    const t0 = performance.now();
    const result = { kind, size, seq: ++this.seq };
    try {
      const onProgress = this.progress && ((sent, total, done) => { if (this.inflight === mine) this.progress(sent, total, done, kind); });
      const r = await postJson("/render", JSON.stringify(scene), { signal: ctl.signal, onProgress });
      result.response = r;
      if (r.ok) result.blob = await r.blob();
      else if (r.status === 422) result.detail = (await r.json()).detail;
      else result.text = await r.text();
    } catch (e) {
      if (e.name === "AbortError") return;  // superseded: whoever aborted it has sent or queued the newer state
      result.text = `Request failed: ${e.message}`;
    } finally {
      if (this.inflight === mine) this.inflight = null;
    }
    result.ms = performance.now() - t0;
    if (result.blob) await this.show(result);
    else if (kind === "preview") this.wantFull = true;  // the full frame answers with its own errors
    else this.fail(result);
    this.pump();
  }
}
