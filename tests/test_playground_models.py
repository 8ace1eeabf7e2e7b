"""The playground opens model files, in Chromium against a real server: a multi-file OBJ (OBJ, MTL
and JPEG) dropped onto the image, a GLB chosen through the Open model picker, an OBJ whose MTL was
not dropped (the message names it; dropping the MTL and its image next completes the model), a large
model's upload shown while it goes out, a zip, an object's own Model file control, and the picker
within reach on a phone. Each model becomes
the scene's one mesh object, framed by `camera.fit`, with the file's own materials: the image shows
their texture. Screenshots go to test-artifacts/."""
from __future__ import annotations

import base64
import json
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest

from support.playground_page import (ARTIFACTS, browser, image_pixels, open_playground, renders, server,
                                     wait_next_render)  # noqa: F401 (browser, server: fixtures)

pytestmark = [pytest.mark.gl, pytest.mark.browser]

MODELS = Path(__file__).parent / "data" / "models"
OBJ = MODELS / "obj"
FUZE = [OBJ / "fuze.obj", OBJ / "fuze.obj.mtl", OBJ / "fuze uv.jpg"]
# What Chromium on Linux types these files as: the page must not send it (the service refuses .obj's).
BROWSER_TYPES = {".obj": "application/x-tgif", ".mtl": "", ".jpg": "image/jpeg", ".glb": "model/gltf-binary",
                 ".zip": "application/zip"}
DESKTOP = {"width": 1440, "height": 900}
PHONE = {"width": 390, "height": 844}

DROP = """async ({ selector, files }) => {
    const target = document.querySelector(selector);
    const dt = new DataTransfer();
    for (const f of files) {
        const bytes = Uint8Array.from(atob(f.b64), (c) => c.charCodeAt(0));
        dt.items.add(new File([bytes], f.name, { type: f.type }));
    }
    const fire = (type) => target.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
    // dispatchEvent is false where the page called preventDefault: it takes the drag and the drop.
    return ["dragenter", "dragover", "drop"].map(fire);
}"""


def shot(page, name: str) -> None:
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / f"{name}.png"))


def scene_json(page) -> dict:
    return json.loads(page.input_value("#json"))


def drop(page, paths, selector: str = "#view") -> None:
    files = [{"name": p.name, "type": BROWSER_TYPES.get(p.suffix.lower(), ""),
              "b64": base64.b64encode(p.read_bytes()).decode()} for p in paths]
    handled = page.evaluate(DROP, {"selector": selector, "files": files})
    assert handled == [False, False, False], "the image did not take the drop"


def pixels(page) -> np.ndarray:
    w, h = page.evaluate("[document.getElementById('view').naturalWidth, document.getElementById('view').naturalHeight]")
    return np.array(image_pixels(page), dtype=np.float64).reshape(h, w, 4)[..., :3]


def object_mask(rgb: np.ndarray, background) -> np.ndarray:
    """The pixels that are not the background."""
    return np.abs(rgb - np.asarray(background, float) * 255).max(axis=2) > 24


def colour_stats(rgb: np.ndarray, mask: np.ndarray) -> dict:
    """Of the object's pixels: their share of the image, the bounding box's share of each side, the
    mean saturation (HSV, 0–1) and the spread of their colours."""
    px = rgb[mask]
    hi, lo = px.max(axis=1), px.min(axis=1)
    sat = np.where(hi > 0, (hi - lo) / np.maximum(hi, 1), 0)
    ys, xs = np.nonzero(mask)
    h, w = mask.shape
    return {"share": mask.mean(), "span_x": (xs.max() - xs.min() + 1) / w, "span_y": (ys.max() - ys.min() + 1) / h,
            "saturation": float(sat.mean()), "saturated": float((sat > 0.35).mean()),
            "spread": float(px.std(axis=0).mean()), "mean": px.mean(axis=0).round(1).tolist()}


def background(page):
    return scene_json(page).get("background", [0, 0, 0])


def intercept_file_choosers(page) -> None:
    """Playwright turns on its interception of file choosers when a listener is added, without
    waiting; one added early is on before a key press (quicker than a click) opens the chooser."""
    page.on("filechooser", lambda chooser: None)
    page.wait_for_timeout(200)


def test_dropping_an_obj_with_its_mtl_and_texture(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    first = scene_json(page)
    assert len(first["objects"]) == 2   # the default sphere on its floor
    obj_text = FUZE[0].read_text()
    mtl_text = FUZE[1].read_text()
    assert "mtllib ./fuze.obj.mtl" in obj_text and "map_Kd fuze uv.jpg" in mtl_text

    # Files dragged over the image mark it as the place to drop them.
    page.evaluate("""() => {
        const dt = new DataTransfer(); dt.items.add(new File(['v 0 0 0'], 'a.obj'));
        document.getElementById('view').dispatchEvent(new DragEvent('dragenter', { dataTransfer: dt, bubbles: true, cancelable: true }));
    }""")
    assert "drop" in page.get_attribute("#stage", "class")
    shot(page, "playground-models-drag-over")
    page.evaluate("document.getElementById('view').dispatchEvent(new DragEvent('dragleave', { bubbles: true, dataTransfer: new DataTransfer() }))")
    assert "drop" not in (page.get_attribute("#stage", "class") or "")

    n = renders(page)
    drop(page, FUZE)
    wait_next_render(page, n)
    s = scene_json(page)
    # One mesh object in place of the scene's objects, framed; its geometry is the file, typed as
    # bytes with the format from the name, its companions by the names the files write.
    assert len(s["objects"]) == 1
    mesh = s["objects"][0]
    assert mesh["shape"] == "mesh" and mesh["format"] == "obj"
    assert mesh["data"].startswith("data:application/octet-stream;base64,")
    assert sorted(mesh["files"]) == ["fuze uv.jpg", "fuze.obj.mtl"]
    assert all(v.startswith("data:application/octet-stream;base64,") for v in mesh["files"].values())
    assert not {"vertices", "faces", "material", "texture"} & set(mesh)
    assert s["camera"]["fit"] is True
    assert page.inner_text("#model-note").startswith("Opened fuze.obj (OBJ")
    # The controls show the mesh object, its file, the note on the file's materials, up axis and unit.
    assert page.locator('details[data-key="objects.0"] > summary').inner_text() == "Object 1 (mesh)"
    assert page.is_visible('details[data-key="objects.0"]')
    assert "OBJ file" in page.inner_text("#c-objects-0-data-now")
    assert "file's own materials" in page.inner_text('details[data-key="objects.0"] .file-materials')
    assert page.get_attribute("#c-objects-0-data", "multiple") is not None
    assert ".mtl" in page.get_attribute("#c-objects-0-data", "accept")
    assert page.is_visible("#c-objects-0-up_axis") and page.is_visible("#c-objects-0-unit")

    rgb = pixels(page)
    st = colour_stats(rgb, object_mask(rgb, background(page)))
    print("\nfuze, y up:", st)
    shot(page, "playground-models-obj-dropped")
    assert st["share"] > 0.03, st

    # The fuze model is z-up: the Up axis control stands it upright, framed again.
    set_control(page, "#c-objects-0-up_axis", "z")
    assert scene_json(page)["objects"][0]["up_axis"] == "z"
    rgb = pixels(page)
    st = colour_stats(rgb, object_mask(rgb, background(page)))
    print("fuze, z up:", st)
    assert st["span_y"] > 0.6, st   # upright and framed: tall in the image
    shot(page, "playground-models-obj-z-up")

    # The file's material has k_s 1 with exponent Ns 0, a specular term that whitens every lit pixel;
    # its diffuse term is the JPEG: the bottle's label, not a grey surface.
    set_control(page, "#c-output-layer", "diffuse")
    rgb = pixels(page)
    st = colour_stats(rgb, object_mask(rgb, background(page)))
    print("fuze, diffuse layer:", st)
    assert st["saturated"] > 0.3 and st["spread"] > 15, st
    r, g, b = st["mean"]
    assert r > g + 20 and r > b + 20, st   # the label is red and pink
    shot(page, "playground-models-obj-diffuse-layer")

    # k_s set at the Material control replaces the file's (that field alone is written); the texture stays.
    set_control(page, "#c-output-layer", "combined")
    n = renders(page)
    page.fill("#c-objects-0-material-specular", "0")
    wait_next_render(page, n)
    assert scene_json(page)["objects"][0]["material"] == {"specular": 0}
    rgb = pixels(page)
    st = colour_stats(rgb, object_mask(rgb, background(page)))
    print("fuze, k_s 0:", st)
    assert st["saturated"] > 0.3, st
    shot(page, "playground-models-obj-specular-0")

    # Undo goes back, step by step, to the scene as it was before the model.
    for _ in range(10):
        if len(scene_json(page)["objects"]) == 2 or page.is_disabled("#undo"):
            break
        page.click("#undo")
    assert scene_json(page)["objects"] == first["objects"]
    assert problems == [], problems
    page.close()


def set_control(page, selector: str, value: str) -> None:
    """Choose `value` in a select of the controls, and wait for its full frame."""
    page.evaluate("(sel) => { for (let d = document.querySelector(sel).closest('details'); d; d = d.parentElement.closest('details')) d.open = true; }", selector)
    n = renders(page)
    page.select_option(selector, value)
    wait_next_render(page, n)


def test_opening_a_glb_through_the_picker(server, browser):
    glb = MODELS / "gltf" / "Duck.glb"
    if not glb.exists():
        glb = next((MODELS / "gltf").glob("*.glb"))
    page, problems = open_playground(browser, server, **DESKTOP)
    intercept_file_choosers(page)
    assert page.is_visible("#open-model")
    n = renders(page)
    with page.expect_file_chooser() as chooser:
        page.click("#open-model")
    assert chooser.value.is_multiple()
    chooser.value.set_files(str(glb))
    wait_next_render(page, n)
    mesh = scene_json(page)["objects"][0]
    assert mesh["format"] == "glb" and "files" not in mesh
    rgb = pixels(page)
    st = colour_stats(rgb, object_mask(rgb, background(page)))
    print(f"\n{glb.name}:", st)
    # Framed: the model spans most of the image one way; textured: the duck is yellow, not grey.
    assert max(st["span_x"], st["span_y"]) > 0.6 and st["share"] > 0.15, st
    assert st["saturation"] > 0.3, st
    r, g, b = st["mean"]
    assert r > b + 40 and g > b + 20, st
    camera = json.loads(page.evaluate("fetch('/render', { method: 'POST', headers: { 'Content-Type': 'application/json' }, "
                                      "body: document.getElementById('json').value }).then((r) => r.headers.get('X-Camera'))"))
    assert set(camera) >= {"position", "target"}
    shot(page, "playground-models-glb-picked")

    # Zooming starts from the framed camera: fit is off, the camera the server used is taken over.
    n = renders(page)
    page.locator("#stage").hover()
    page.mouse.wheel(0, -200)
    wait_next_render(page, n)
    cam = scene_json(page)["camera"]
    assert "fit" not in cam
    d_fit = math.dist(camera["position"], camera["target"])
    assert math.dist(cam["position"], cam["target"]) < d_fit * 0.95

    # Add object offers a mesh (the placeholder tetrahedron); its Model file control takes a glTF
    # with its .bin and image, in place of the arrays, the other object and the camera unchanged.
    before = scene_json(page)
    n = renders(page)
    page.select_option("#add-object-shape", "mesh")
    page.click("#add-object")
    wait_next_render(page, n)
    assert "vertices" in scene_json(page)["objects"][1]
    n = renders(page)
    gltf = MODELS / "gltf"
    page.set_input_files("#c-objects-1-data", [str(gltf / "BoxTextured.gltf"), str(gltf / "BoxTextured0.bin"), str(gltf / "CesiumLogoFlat.png")])
    wait_next_render(page, n)
    after = scene_json(page)
    box = after["objects"][1]
    assert box["format"] == "gltf" and sorted(box["files"]) == ["BoxTextured0.bin", "CesiumLogoFlat.png"]
    assert not {"vertices", "faces", "uvs"} & set(box)
    assert after["objects"][0] == before["objects"][0] and after["camera"] == before["camera"]
    assert "GLTF file" in page.inner_text("#c-objects-1-data-now")
    shot(page, "playground-models-glb-and-gltf")
    assert problems == [], problems
    page.close()


def test_dropping_a_zip(server, browser, tmp_path):
    archive = tmp_path / "fuze.zip"
    with zipfile.ZipFile(archive, "w") as z:
        for p in FUZE:
            z.write(p, p.name)
    page, problems = open_playground(browser, server, **DESKTOP)
    n = renders(page)
    drop(page, [archive])
    wait_next_render(page, n)
    mesh = scene_json(page)["objects"][0]
    assert mesh["format"] == "zip" and "files" not in mesh
    assert "its companions inside" in page.inner_text("#c-objects-0-data-now")
    set_control(page, "#c-output-layer", "diffuse")
    rgb = pixels(page)
    st = colour_stats(rgb, object_mask(rgb, background(page)))
    assert st["saturated"] > 0.3, st   # the JPEG in the archive
    assert problems == [], problems
    page.close()


def test_a_missing_companion_is_named_beside_the_image(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP, expected={("/render", "422")})
    n_frames = int(page.get_attribute("#view", "data-frames"))
    drop(page, [FUZE[0]])
    page.wait_for_selector('#view[data-state="error"]', timeout=60000)
    note = page.inner_text("#model-note")
    assert "fuze.obj.mtl" in note and "not among the files opened" in note, note
    # The service's own message, beside the image and at the object's Model file control.
    err = page.inner_text("#general-error")
    assert page.is_visible("#general-error") and "fuze.obj.mtl" in err, err
    assert "fuze.obj.mtl" in page.inner_text('[data-err-for="objects.0.data"]')
    assert page.is_visible("#model-note")
    assert int(page.get_attribute("#view", "data-frames")) == n_frames   # the last valid image stays
    shot(page, "playground-models-missing-mtl")

    # The MTL and its image dropped next join the model: it renders, textured.
    n = renders(page)
    drop(page, FUZE[1:])
    wait_next_render(page, n)
    mesh = scene_json(page)["objects"][0]
    assert sorted(mesh["files"]) == ["fuze uv.jpg", "fuze.obj.mtl"]
    assert page.is_hidden("#general-error")
    set_control(page, "#c-output-layer", "diffuse")
    rgb = pixels(page)
    st = colour_stats(rgb, object_mask(rgb, background(page)))
    assert st["saturated"] > 0.3, st
    shot(page, "playground-models-missing-mtl-joined")

    # Files without a model, and no model to join: said beside the image, the scene left as it is.
    for _ in range(3):
        page.click("#undo")
    page.wait_for_function("() => JSON.parse(document.getElementById('json').value).objects.length === 2")
    drop(page, [OBJ / "cube.mtl"])
    page.wait_for_function("() => document.getElementById('model-note').textContent.includes('No model file')")
    assert len(scene_json(page)["objects"]) == 2
    assert problems == [], problems
    page.close()


def big_obj(path: Path, n: int = 260) -> None:
    """A UV sphere of n × n quads (an OBJ of a few MB), no material library."""
    lines = []
    for i in range(n + 1):
        th = math.pi * i / n
        for j in range(n):
            ph = 2 * math.pi * j / n
            lines.append(f"v {math.sin(th) * math.cos(ph):.6f} {math.cos(th):.6f} {math.sin(th) * math.sin(ph):.6f}")
    for i in range(n):
        for j in range(n):
            a, b = i * n + j + 1, i * n + (j + 1) % n + 1
            c, d = a + n, b + n
            lines.append(f"f {a} {c} {d} {b}")
    path.write_text("\n".join(lines) + "\n")


def test_a_large_model_shows_its_upload(server, browser, tmp_path):
    model = tmp_path / "big sphere.obj"
    big_obj(model)
    assert model.stat().st_size > 2_000_000
    page, problems = open_playground(browser, server, **DESKTOP)
    intercept_file_choosers(page)
    # What the status line and the progress bar show while it goes out, the upload slowed to ~2 MB/s.
    page.evaluate("""() => {
        window.__status = [];
        const bar = document.getElementById('upload');
        new MutationObserver(() => window.__status.push({ text: document.getElementById('status').textContent, bar: !bar.hidden }))
            .observe(document.getElementById('viewer'), { subtree: true, childList: true, characterData: true, attributes: true });
    }""")
    cdp = page.context.new_cdp_session(page)
    cdp.send("Network.enable")
    cdp.send("Network.emulateNetworkConditions", {"offline": False, "latency": 0, "downloadThroughput": -1,
                                                  "uploadThroughput": 2_000_000})
    n = renders(page)
    with page.expect_file_chooser() as chooser:
        page.click("#open-model")
    chooser.value.set_files(str(model))
    page.wait_for_function("() => !document.getElementById('upload').hidden", timeout=30000)
    page.wait_for_timeout(700)
    shot(page, "playground-models-uploading")
    try:
        wait_next_render(page, n)
    except Exception:
        print(page.inner_text("#status"), page.inner_text("#general-error"), page.evaluate("window.__status.slice(-8)"))
        raise
    seen = page.evaluate("window.__status")
    uploading = [s for s in seen if s["text"].startswith("Uploading") and s["bar"]]
    assert uploading, seen[:20]
    texts = list(dict.fromkeys(s["text"] for s in uploading))
    print("\n", texts)
    assert len(texts) >= 3, texts   # it moves while the body goes out
    assert any(s["text"].startswith("Uploaded") for s in seen), seen[-10:]
    assert page.is_hidden("#upload")
    assert page.inner_text("#status").startswith("Rendered")
    cdp.detach()
    assert problems == [], problems
    page.close()


def test_open_model_is_within_reach_on_a_phone(server, browser):
    page, problems = open_playground(browser, server, **PHONE)
    intercept_file_choosers(page)
    button = page.locator("#open-model")
    # At the top of the page, beside the title, within the screen and not covered.
    box = button.bounding_box()
    assert box and box["y"] >= 0 and box["y"] + box["height"] <= PHONE["height"] / 4 and box["x"] + box["width"] <= PHONE["width"], box
    at = page.evaluate("([x, y]) => document.elementFromPoint(x, y)?.id", [box["x"] + box["width"] / 2, box["y"] + box["height"] / 2])
    assert at == "open-model" and box["height"] >= 24, (at, box)
    assert abs(box["y"] - page.locator("header h1").bounding_box()["y"]) < 12
    assert page.is_hidden("#model-hint")   # no room for it; nothing is dropped on a phone
    # With the keyboard, from the top of the page: the third stop, after the skip link and the preset.
    page.evaluate("window.scrollTo(0, 5000)")
    page.evaluate("document.activeElement && document.activeElement.blur(); window.focus()")
    stops = []
    for _ in range(4):
        page.keyboard.press("Tab")
        stops.append(page.evaluate("document.activeElement.id"))
        if stops[-1] == "open-model":
            break
    assert stops[-1] == "open-model", stops
    assert page.evaluate("document.getElementById('open-model').getBoundingClientRect().top") >= 0   # scrolled into view
    n = renders(page)
    with page.expect_file_chooser() as chooser:
        page.keyboard.press("Enter")
    chooser.value.set_files([str(p) for p in FUZE])
    wait_next_render(page, n)
    page.evaluate("window.scrollTo(0, 0)")
    assert scene_json(page)["objects"][0]["files"]
    assert page.is_visible("#model-note")
    rgb = pixels(page)
    st = colour_stats(rgb, object_mask(rgb, background(page)))
    assert st["share"] > 0.03, st
    shot(page, "playground-models-phone")
    assert problems == [], problems
    page.close()
