"""The playground's controls for the keyboard and for finding one's way, in Chromium against a real
server, at a desktop's and a phone's size: one tab stop per number, accessible names that say which
object a control belongs to, named groups, undo and redo, a control's reset, the camera's reset,
and the lights marked over the image where the renderer's camera puts them. Screenshots go to
test-artifacts/."""
from __future__ import annotations

import json

import numpy as np
import pytest
from playwright.sync_api import expect

from renderer.camera_setup import setup_camera
from renderer.scene.camera import Camera
from support.playground_page import (ARTIFACTS, browser, image_pixels, open_playground, renders, server,
                                     wait_next_render)  # noqa: F401 (browser, server: fixtures)
from support.serving import wait_for

pytestmark = [pytest.mark.gl, pytest.mark.browser]

SIZES = {"desktop": {"width": 1440, "height": 900}, "phone": {"width": 390, "height": 844}}
KD = "#c-objects-0-material-diffuse"
# Tabs from the top of the page to k_d of the first object when every number was a slider and a
# box, both tab stops, and the Scene and Shadows groups came first (measured on the default scene).
TABS_TO_KD_BEFORE = 44


def shot(page, name: str) -> None:
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / f"{name}.png"))


def scene_json(page) -> dict:
    return json.loads(page.input_value("#json"))


def set_scene(page, scene: dict) -> None:
    """The scene typed into the JSON panel, and its full frame on screen."""
    n = renders(page)
    page.fill("#json", json.dumps(scene))
    page.locator("#json").blur()
    wait_next_render(page, n)


def accessible_names(page, selector: str) -> list[tuple[str, str]]:
    """(element id or tag, accessible name) of each element matching `selector`, from Chromium's
    accessibility tree (CDP), not from attributes."""
    cdp = page.context.new_cdp_session(page)
    cdp.send("Accessibility.enable")
    doc = cdp.send("DOM.getDocument", {"depth": 0})
    ids = cdp.send("DOM.querySelectorAll", {"nodeId": doc["root"]["nodeId"], "selector": selector})["nodeIds"]
    out = []
    for node_id in ids:
        desc = cdp.send("DOM.describeNode", {"nodeId": node_id})["node"]
        attrs = dict(zip(desc.get("attributes", [])[::2], desc.get("attributes", [])[1::2]))
        ax = cdp.send("Accessibility.getPartialAXTree", {"nodeId": node_id, "fetchRelatives": False})["nodes"]
        name = next((n.get("name", {}).get("value", "") for n in ax if not n.get("ignored")), "")
        out.append((attrs.get("id") or desc["localName"], name))
    cdp.detach()
    return out


def python_pixel(scene: dict, point) -> tuple[float, float]:
    """`point`'s position in image pixels (x right, y down, the image's edges at 0 and its size)
    through the renderer's own camera (renderer/camera_setup.py)."""
    w, h = scene["width"], scene["height"]
    cam = setup_camera(Camera(**scene["camera"]), w, h, [])
    clip = cam.view_proj @ np.append(np.asarray(point, float) - cam.eye, 1.0)
    ndc = clip[:3] / clip[3]
    return (ndc[0] + 1) / 2 * w, (1 - ndc[1]) / 2 * h


def marker_pixel(page, light: int) -> dict:
    """The light's marker as drawn: its centre in image pixels from the SVG's own numbers and from
    where it lands on the screen over the image."""
    return page.evaluate("""(i) => {
        const m = document.querySelector(`#overlay g[data-light="${i}"] circle.marker`);
        if (!m) return null;
        const r = m.getBoundingClientRect(), v = document.getElementById('view').getBoundingClientRect();
        const img = document.getElementById('view');
        const k = img.naturalWidth / v.width;
        return { x: Number(m.dataset.x), y: Number(m.dataset.y),
                 sx: (r.left + r.width / 2 - v.left) * k, sy: (r.top + r.height / 2 - v.top) * (img.naturalHeight / v.height) };
    }""", light)


def orbit_drag(page, dx: int = 90, dy: int = 25) -> None:
    box = page.locator("#stage").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for i in range(1, 11):
        page.mouse.move(x + dx * i / 10, y + dy * i / 10)
        page.wait_for_timeout(30)
    page.mouse.up()


@pytest.mark.parametrize("size", SIZES)
def test_one_tab_stop_per_number(server, browser, size):
    page, problems = open_playground(browser, server, **SIZES[size])
    page.evaluate("document.activeElement && document.activeElement.blur()")
    stops = []
    while len(stops) < 120:
        page.keyboard.press("Tab")
        stops.append(page.evaluate("document.activeElement.id"))
        if stops[-1] == KD[1:]:
            break
    assert stops[-1] == KD[1:], stops
    print(f"\n{size}: {len(stops)} Tabs to k_d (before: {TABS_TO_KD_BEFORE})")
    assert len(stops) <= TABS_TO_KD_BEFORE // 2, stops
    # No slider among them (its box is the stop), and no reset button; the slider is still there to drag.
    assert not [s for s in stops if s.endswith("-range")], stops
    assert page.locator("#controls button.reset").count() > 20
    assert page.locator("#controls button.reset:not([tabindex='-1'])").count() == 0
    assert page.get_attribute(KD + "-range", "tabindex") == "-1"
    # The keys change the value in the box, as the slider's would, and the image follows.
    n = renders(page)
    page.keyboard.press("ArrowUp")
    page.keyboard.press("ArrowUp")
    wait_next_render(page, n)
    assert page.input_value(KD) == "0.82" and page.input_value(KD + "-range") == "0.82"
    assert scene_json(page)["objects"][0]["material"]["diffuse"] == 0.82
    page.keyboard.press("PageDown")
    assert page.input_value(KD) == "0.72"
    shot(page, f"playground-controls-tabs-{size}")
    assert problems == [], problems
    page.close()


@pytest.mark.parametrize("size", SIZES)
def test_names_say_which_object(server, browser, size):
    page, problems = open_playground(browser, server, **SIZES[size])
    # Open every group, so that every control is built and shown.
    page.evaluate("document.querySelectorAll('#controls details').forEach((d) => { d.open = true; })")
    inputs = accessible_names(page, "#controls input, #controls select")
    assert len(inputs) > 80
    names = [n for _, n in inputs]
    assert all(names), [i for i in inputs if not i[1]]
    repeated = {n for n in names if names.count(n) > 1}
    assert not repeated, repeated
    got = dict(inputs)
    assert got[KD[1:]] == "Object 1 (sphere) › Material — k_d (diffuse)"
    assert got[KD[1:] + "-range"] == "Object 1 (sphere) › Material — k_d (diffuse) (slider)"
    assert got["c-lights-0-position"] == "Light 1 (point) — Position x"
    assert got["c-objects-1-transform-translate-1"] == "Object 2 (plane) › Transform — Translate y"
    assert got["c-camera-near-auto"] == "Camera — Near plane: automatic"
    # Each control inside an object's or a light's group names that object or light.
    for id_, name in inputs:
        if id_.startswith("c-objects-") and id_[10].isdigit():
            assert name.startswith(f"Object {int(id_.split('-')[2]) + 1} ("), (id_, name)
        if id_.startswith("c-lights-") and id_[9].isdigit():
            assert name.startswith(f"Light {int(id_.split('-')[2]) + 1} ("), (id_, name)
    # Every group has a name, each its own, saying what it holds.
    groups = accessible_names(page, "#controls details")
    gnames = [n for _, n in groups]
    assert all(gnames) and len(set(gnames)) == len(gnames), groups
    assert {"Object 1 (sphere)", "Object 1 (sphere) › Material", "Light 1 (point)", "Shadows"} <= set(gnames)
    assert problems == [], problems
    page.close()


@pytest.mark.parametrize("size", SIZES)
def test_undo_redo_and_reset(server, browser, size):
    page, problems = open_playground(browser, server, **SIZES[size])
    first = image_pixels(page)
    assert page.is_disabled("#undo") and page.is_disabled("#redo")

    # A typed k_d: Ctrl+Z puts back 0.8 and the image it had, Ctrl+Shift+Z the typed value.
    n = renders(page)
    page.fill(KD, "0.2")
    wait_next_render(page, n)
    dim = image_pixels(page)
    assert dim != first
    n = renders(page)
    page.keyboard.press("Control+z")
    wait_next_render(page, n)
    assert page.input_value(KD) == "0.8" and "diffuse" not in scene_json(page)["objects"][0]["material"]  # as it was
    assert image_pixels(page) == first
    assert page.is_enabled("#redo")
    n = renders(page)
    page.keyboard.press("Control+Shift+z")
    wait_next_render(page, n)
    assert page.input_value(KD) == "0.2" and image_pixels(page) == dim

    # A slider drag is one step, however many values it passed through.
    slider = page.locator(KD + "-range")
    slider.scroll_into_view_if_needed()
    box = slider.bounding_box()
    y = box["y"] + box["height"] / 2
    page.mouse.move(box["x"] + 2, y)
    page.mouse.down()
    for i in range(1, 13):
        page.mouse.move(box["x"] + 2 + (box["width"] - 4) * i / 12, y)
        page.wait_for_timeout(40)
    page.mouse.up()
    page.wait_for_function(f"document.querySelector('{KD}').value === '1'")
    n = renders(page)
    page.click("#undo")
    wait_next_render(page, n)
    assert page.input_value(KD) == "0.2"

    # A control's reset: Escape on the box, or its ↺ (no tab stop), back to the preset's value.
    reset = page.locator(f'.row[data-path="objects.0.material.diffuse"] button.reset')
    expect(reset).to_be_visible()
    assert reset.get_attribute("tabindex") == "-1"
    n = renders(page)
    page.focus(KD)
    page.keyboard.press("Escape")
    wait_next_render(page, n)
    assert page.input_value(KD) == "0.8"
    # The drag's and the undo's frames may still be arriving: the stream ends on the preset's image.
    wait_for(lambda: image_pixels(page) == first, "the preset's image after Escape", limit=60)
    expect(reset).to_be_hidden()
    n = renders(page)
    page.fill("#c-objects-0-material-shininess", "4")
    wait_next_render(page, n)
    n = renders(page)
    page.locator('.row[data-path="objects.0.material.shininess"] button.reset').click()
    wait_next_render(page, n)
    assert page.input_value("#c-objects-0-material-shininess") == "32"
    # The reset is itself one step: undo brings the 4 back.
    n = renders(page)
    page.click("#undo")
    wait_next_render(page, n)
    assert page.input_value("#c-objects-0-material-shininess") == "4"
    shot(page, f"playground-controls-undo-{size}")
    assert problems == [], problems
    page.close()


@pytest.mark.parametrize("size", SIZES)
def test_reset_camera_after_an_orbit(server, browser, size):
    page, problems = open_playground(browser, server, **SIZES[size])
    expect(page.locator("#view-hint")).to_contain_text("Drag the image to orbit")
    home = scene_json(page)["camera"]
    n = renders(page)
    orbit_drag(page)
    wait_next_render(page, n)
    moved = scene_json(page)["camera"]
    assert moved["position"] != home["position"]
    shot(page, f"playground-controls-orbited-{size}")
    n = renders(page)
    page.click("#reset-camera")
    wait_next_render(page, n)
    assert scene_json(page)["camera"] == home
    # The orbit was one undo step, as was the reset.
    page.click("#undo")
    assert scene_json(page)["camera"] == moved
    page.click("#undo")
    assert scene_json(page)["camera"] == home
    assert problems == [], problems
    page.close()


LIGHTS_SCENE = {
    "width": 400, "height": 300, "background": [0.05, 0.05, 0.08],
    "camera": {"position": [1.5, 2.5, 6.5], "target": [0, -0.3, 0], "fov": 50},
    "lights": [{"type": "point", "position": [1.3, 1.6, 0.4]},
               {"type": "spot", "position": [-1.8, 2.2, 0.5], "direction": [0.5, -1, -0.2], "cutoff": 25, "exponent": 4},
               {"type": "directional", "direction": [1, -0.6, -0.4], "intensity": 0.3}],
    "objects": [{"shape": "sphere", "radius": 0.8},
                {"shape": "plane", "size": [12, 12], "transform": {"translate": [0, -1, 0]}}],
}


@pytest.mark.parametrize("size", SIZES)
def test_overlay_marks_the_lights_where_the_camera_puts_them(server, browser, size):
    page, problems = open_playground(browser, server, **SIZES[size])
    set_scene(page, LIGHTS_SCENE)
    for light in (0, 1):
        want = python_pixel(LIGHTS_SCENE, LIGHTS_SCENE["lights"][light]["position"])
        got = marker_pixel(page, light)
        assert got is not None, light
        assert abs(got["x"] - want[0]) <= 2 and abs(got["y"] - want[1]) <= 2, (light, got, want)
        # Where it lands on the screen over the image, in the image's pixels.
        assert abs(got["sx"] - want[0]) <= 2 and abs(got["sy"] - want[1]) <= 2, (light, got, want)
    assert page.locator('#overlay g[data-light="1"] polygon.cone').count() == 1
    assert page.locator('#overlay g[data-light="2"] circle.sun').count() == 1
    shot(page, f"playground-controls-overlay-{size}")

    # It follows the camera while the image is dragged, and again where the orbit ends.
    orbit_drag(page, 60, 10)
    cam = scene_json(page)
    assert cam["camera"]["position"] != LIGHTS_SCENE["camera"]["position"]
    want = python_pixel(cam, LIGHTS_SCENE["lights"][0]["position"])
    got = marker_pixel(page, 0)
    assert abs(got["x"] - want[0]) <= 2 and abs(got["y"] - want[1]) <= 2, (got, want)

    # The switch hides the marks and brings them back.
    page.uncheck("#show-lights")
    expect(page.locator("#overlay")).to_be_hidden()
    page.check("#show-lights")
    expect(page.locator("#overlay circle.marker").first).to_be_visible()
    assert problems == [], problems
    page.close()
