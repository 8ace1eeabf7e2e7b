// Undo and redo over the scene: each step is the whole scene as JSON text, so a step restores
// exactly what was sent. Edits of one control coalesce into one step: all of a drag (between a
// pointer's down and up), and typing or arrow keys in one box while each edit follows the last
// within MERGE_MS. The steps kept are bounded by their total length (uploaded images make a scene
// large), the oldest dropped first; the current state is always kept.

const MERGE_MS = 1000;
export const HISTORY_CHARS = 16 * 1024 * 1024;   // total length of the kept undo and redo steps
export const HISTORY_STEPS = 200;

export class History {
  // onUpdate(history): after every change of what can be undone or redone (to enable buttons).
  constructor({ onUpdate = () => {}, maxChars = HISTORY_CHARS, maxSteps = HISTORY_STEPS } = {}) {
    Object.assign(this, { onUpdate, maxChars, maxSteps });
    this.reset(null);
  }

  // A fresh start (a preset, a shared link): `scene` is also `home`, the values that a control's
  // reset returns to.
  reset(scene) {
    this.current = scene == null ? null : JSON.stringify(scene);
    this.home = scene == null ? null : JSON.parse(this.current);
    this.past = []; this.future = [];
    this.lastKey = null; this.lastTime = -Infinity; this.gesture = false;
    this.onUpdate(this);
  }

  // A pointer is down (a slider or the image being dragged): its edits are one step until end().
  begin() { this.gesture = true; this.lastKey = null; }
  end() { if (this.gesture) { this.gesture = false; this.lastKey = null; } }

  // The scene as it now is, after an edit; `key` names what was edited (a control's path,
  // "camera"), null for an edit that never merges with another (a structural change, a reset).
  commit(scene, key = null, now = performance.now()) {
    const state = JSON.stringify(scene);
    if (state === this.current) return;
    const merge = key != null && key === this.lastKey && (this.gesture || now - this.lastTime < MERGE_MS) && this.past.length > 0;
    if (!merge && this.current != null) this.past.push(this.current);
    this.current = state;
    this.future = [];
    this.lastKey = key; this.lastTime = now;
    this.#bound();
    this.onUpdate(this);
  }

  get canUndo() { return this.past.length > 0; }
  get canRedo() { return this.future.length > 0; }

  // The scene of the step before (after), as a fresh object, or null when there is none.
  undo() { return this.#move(this.past, this.future); }
  redo() { return this.#move(this.future, this.past); }

  #move(from, to) {
    if (!from.length) return null;
    to.push(this.current);
    this.current = from.pop();
    this.lastKey = null;
    this.onUpdate(this);
    return JSON.parse(this.current);
  }

  // Drop the oldest undo steps (then the farthest redo steps) past the bounds.
  #bound() {
    let chars = this.past.reduce((a, s) => a + s.length, 0) + this.future.reduce((a, s) => a + s.length, 0);
    while ((chars > this.maxChars || this.past.length + this.future.length > this.maxSteps) && (this.past.length || this.future.length)) {
      chars -= (this.past.length ? this.past.shift() : this.future.shift()).length;
    }
  }
}
