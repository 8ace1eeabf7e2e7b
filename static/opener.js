// Opening a model in the playground: the "Open model…" picker, files dropped onto the image, and an
// object's Model file control. Which file is the model and which companions it names is
// static/models.js; what was opened, and what it names that is missing, is said beside the image.
// Companions given alone after a model (the MTL it named, dropped next) join the files it was
// opened with, for the same object.
import { el } from "./dom.js";
import { ACCEPT, MODEL_EXTENSIONS, extOf, modelNotes, readModel } from "./models.js";
import { fileSize } from "./upload.js";

const hasFiles = (e) => [...(e.dataTransfer?.types || [])].includes("Files");
const isModel = (f) => MODEL_EXTENSIONS.includes(extOf(f.name));

export class ModelOpener {
  // place(mesh, index): the mesh's geometry fields into the scene (index null: the scene's only
  // object, framed), rendered; returns the object's index. holds(index, data): whether that object
  // still draws `data`.
  constructor({ stage, button, input, note, place, holds }) {
    Object.assign(this, { stage, note, place, holds });
    this.last = null;     // {files, data, index}: the model opened last
    this.busy = null;     // the open under way (a newer one wins)
    input.accept = ACCEPT;
    button.addEventListener("click", () => input.click());
    input.addEventListener("change", () => {
      const files = [...input.files];
      input.value = "";   // the same files can be chosen again
      if (files.length) this.open(files);
    });
    // The image is the drop target; a file dropped anywhere else on the page is not opened by the
    // browser in place of the playground.
    const over = (e) => {
      if (!hasFiles(e)) return;
      e.preventDefault();
      e.dataTransfer.dropEffect = "copy";
      stage.classList.add("drop");
    };
    stage.addEventListener("dragenter", over);
    stage.addEventListener("dragover", over);
    stage.addEventListener("dragleave", (e) => { if (!stage.contains(e.relatedTarget)) stage.classList.remove("drop"); });
    stage.addEventListener("drop", (e) => {
      if (!hasFiles(e)) return;
      e.preventDefault();
      stage.classList.remove("drop");
      this.open([...e.dataTransfer.files]);
    });
    for (const type of ["dragover", "drop"]) {
      document.addEventListener(type, (e) => {
        if (!hasFiles(e) || stage.contains(e.target)) return;
        e.preventDefault();
        e.dataTransfer.dropEffect = "none";
      });
    }
  }

  // Open `list` (Files): as the scene's only object, or (index) as object `index`'s geometry.
  async open(list, index = null) {
    let files = [...list];
    const last = this.last;
    if (!files.some(isModel) && last && (index == null || index === last.index) && this.holds(last.index, last.data)) {
      const given = new Set(files.map((f) => f.name.toLowerCase()));
      files = [...last.files.filter((f) => !given.has(f.name.toLowerCase())), ...files];
      index = last.index;
    }
    const mine = (this.busy = {});
    this.show([{ text: `Reading ${files.map((f) => f.name).join(", ")}…` }]);
    let model;
    try { model = await readModel(files); } catch (e) {
      if (this.busy === mine) this.show([{ err: true, text: e.message }]);
      return;
    }
    if (this.busy !== mine) return;
    const at = this.place(model.mesh, index);
    this.last = { files, data: model.mesh.data, index: at };
    const companions = Object.keys(model.mesh.files || {});
    this.show([{ text: `Opened ${model.main.name}${index == null ? "" : ` as object ${at + 1}`} (${model.format.toUpperCase()}, ` +
      `${fileSize(model.bytes)}${companions.length ? ` with ${companions.join(", ")}` : ""}).` }, ...modelNotes(model)]);
  }

  show(lines) {
    this.note.replaceChildren(...lines.map((l) => el("p", { class: l.err ? "err" : "note" }, l.text)));
    this.note.hidden = lines.length === 0;
  }
}
