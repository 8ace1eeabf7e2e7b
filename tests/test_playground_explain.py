"""Explaining a pixel in the playground, in Chromium against a real server: a click that does not
move shows the lecture's equation with the numbers of POST /render/probe for the same scene and
pixel (mapped from the image's CSS size to its pixels), a drag still orbits, shift+click compares two
pixels, the keyboard's crosshair explains too, and the "Show the equation" panel follows the
controls. Every page runs under the service's content policy; a console error fails the test.
Screenshots go to test-artifacts/."""
from __future__ import annotations

import json
import math

import httpx
import pytest

from support.gpu_reference_suite import _uv_sphere_mesh
from support.playground_page import (ARTIFACTS, browser, image_pixels, open_playground, open_section,  # noqa: F401
                                     renders, server, wait_next_render)

pytestmark = [pytest.mark.gl, pytest.mark.browser]

DESKTOP = {"width": 1440, "height": 900}
PHONE = {"width": 390, "height": 844}   # the image is shown smaller than its pixels there


def shot(page, name: str, **kw) -> None:
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / f"{name}.png"), **kw)


def sent(page) -> dict:
    return json.loads(page.input_value("#json"))


def probe(server: str, scene: dict, pixels: list[list[int]]) -> dict:
    r = httpx.post(server + "/render/probe", json={"scene": scene, "pixels": pixels}, timeout=60)
    assert r.status_code == 200, r.text
    return r.json()


def wait_explained(page, columns: int = 1) -> None:
    page.wait_for_function(
        f"() => document.getElementById('explain-out').dataset.state === 'ok'"
        f" && document.querySelectorAll('#explain-out .explain-col').length === {columns}", timeout=60000)


def column_pixel(page, n: int = 1) -> list[int]:
    return [int(v) for v in page.get_attribute(f"#explain-out .explain-col:nth-child({n})", "data-pixel").split(",")]


def shown(page, name: str, n: int = 1, light: int | None = None) -> str:
    """The text the n-th column shows for the quantity `name` (of light `light`, or the pixel's)."""
    scope = f"#explain-out .explain-col:nth-child({n})"
    if light is not None:
        scope += f' .eq-light[data-light="{light}"]'
    return page.locator(f'{scope} [data-q="{name}"]').first.inner_text()


def ints(text: str) -> list[int]:
    return [int(v) for v in text.split(",")]


def click_image(page, fx: float, fy: float, shift: bool = False) -> tuple[float, float, dict]:
    """Click at the fraction (fx, fy) of the image's box without moving; returns the point and the box."""
    box = page.locator("#view").bounding_box()
    x, y = box["x"] + fx * box["width"], box["y"] + fy * box["height"]
    if shift:
        page.keyboard.down("Shift")
    page.mouse.click(x, y)
    if shift:
        page.keyboard.up("Shift")
    return x, y, box


def expected_pixel(x: float, y: float, box: dict, scene: dict) -> list[int]:
    return [math.floor((x - box["x"]) / box["width"] * scene["width"]),
            math.floor((y - box["y"]) / box["height"] * scene["height"])]


def set_scene(page, scene: dict) -> None:
    n = renders(page)
    page.fill("#json", json.dumps(scene))
    page.locator("#json").blur()
    wait_next_render(page, n)


def shadowed_floor_pixel(server: str, scene: dict) -> list[int]:
    """A floor pixel of `scene` well inside the light's shadow: the middle of the shadowed run the
    probe finds along a row below the sphere (its ends are shadow edges, where the GPU may differ)."""
    w, h = scene["width"], scene["height"]
    candidates = [[x, int(h * 0.52)] for x in range(0, w, 6)][:64]
    run = [p["pixel"] for p in probe(server, scene, candidates)["pixels"]
           if p["hit"] and p["hit"]["object"] == 1 and p["terms"]["lights"][0]["visibility"] == 0]
    assert len(run) >= 5, "no shadow on the floor along the row"
    return run[len(run) // 2]


@pytest.mark.parametrize("viewport", [DESKTOP, PHONE], ids=["desktop", "phone"])
def test_a_click_explains_the_pixel_with_the_probes_numbers(server, browser, viewport):
    page, problems = open_playground(browser, server, **viewport)
    camera = sent(page)["camera"]
    x, y, box = click_image(page, 0.47, 0.43)
    wait_explained(page)
    scene = sent(page)
    assert scene["camera"] == camera, "a click without movement must not orbit"
    pixel = expected_pixel(x, y, box, scene)
    if viewport is PHONE:
        assert box["width"] < scene["width"] - 10, box   # the image really is scaled down there
    assert column_pixel(page) == pixel
    # The explanation's numbers are the probe's for the same scene and pixel.
    answer = probe(server, scene, [pixel])["pixels"][0]
    light = answer["terms"]["lights"][0]
    assert answer["hit"]["object"] == 0
    assert float(shown(page, "n_dot_l", light=0)) == pytest.approx(light["n_dot_l"], abs=6e-4)
    assert float(shown(page, "visibility", light=0)) == light["visibility"] == 1
    assert shown(page, "state", light=0) == "lit"
    assert ints(shown(page, "value")) == answer["value"]
    assert ints(shown(page, "gpu")) == answer["gpu"]
    # The shown GPU value is the image's own pixel there: the CSS box maps onto the image's pixels.
    rgba = image_pixels(page)
    i = 4 * (pixel[1] * scene["width"] + pixel[0])
    assert rgba[i:i + 3] == answer["gpu"][:3]
    # The marker sits over the clicked point, within a pixel of the image as shown.
    mark = page.locator('.explain-mark[data-n="1"]').bounding_box()
    assert abs(mark["x"] + mark["width"] / 2 - x) <= box["width"] / scene["width"] + 1
    assert abs(mark["y"] + mark["height"] / 2 - y) <= box["height"] / scene["height"] + 1
    # The equation panel now shows the hit object's material.
    assert page.input_value("#equation-object") == "0"
    shot(page, f"explain-click-{'desktop' if viewport is DESKTOP else 'phone'}", full_page=viewport is PHONE)
    assert problems == [], problems
    page.close()


def test_a_shadowed_pixel_says_so(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    scene = sent(page)
    scene["lights"][0]["cast_shadows"] = True
    set_scene(page, scene)
    scene = sent(page)
    pixel = shadowed_floor_pixel(server, scene)
    box = page.locator("#view").bounding_box()
    page.mouse.click(box["x"] + (pixel[0] + 0.5) * box["width"] / scene["width"],
                     box["y"] + (pixel[1] + 0.5) * box["height"] / scene["height"])
    wait_explained(page)
    assert column_pixel(page) == pixel
    full = probe(server, scene, [pixel])
    answer = full["pixels"][0]
    assert float(shown(page, "visibility", light=0)) == 0
    assert shown(page, "state", light=0) == "in shadow"
    assert shown(page, "diffuse", light=0) == "0"
    assert ints(shown(page, "value")) == answer["value"]
    assert max(abs(a - b) for a, b in zip(answer["value"], answer["gpu"])) <= full["tolerance"]
    assert ints(shown(page, "gpu")) == answer["gpu"]
    shot(page, "explain-shadowed")
    # Beside it, a lit pixel of the sphere: the picture of docs/explain.md (docs/images/explain.png).
    click_image(page, 0.52, 0.4, shift=True)
    wait_explained(page, 2)
    assert shown(page, "state", 2, light=0) == "lit"
    scroll = page.evaluate("[scrollX, scrollY]")
    boxes = [page.locator(s).bounding_box() for s in ("#stage", "#explain")]
    left, top = min(b["x"] for b in boxes) + scroll[0], min(b["y"] for b in boxes) + scroll[1]
    shot(page, "explain-docs", full_page=True, clip={
        "x": left - 8, "y": top - 8, "width": max(b["x"] + b["width"] for b in boxes) + scroll[0] - left + 16,
        "height": max(b["y"] + b["height"] for b in boxes) + scroll[1] - top + 16})
    assert problems == [], problems
    page.close()


def test_a_drag_orbits_and_explains_nothing(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    camera = sent(page)["camera"]
    box = page.locator("#view").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    n = renders(page)
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 60, y + 10, steps=6)
    page.mouse.up()
    wait_next_render(page, n)
    assert sent(page)["camera"] != camera
    assert page.locator("#explain-out .explain-col").count() == 0
    assert page.locator(".explain-mark").count() == 0
    # A tremble under the threshold is still a click.
    camera = sent(page)["camera"]
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 2, y + 1)
    page.mouse.up()
    wait_explained(page)
    assert sent(page)["camera"] == camera
    assert problems == [], problems
    page.close()


def test_shift_click_compares_two_pixels(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    x1, y1, box = click_image(page, 0.5, 0.4)
    wait_explained(page)
    x2, y2, _ = click_image(page, 0.3, 0.8, shift=True)
    wait_explained(page, 2)
    scene = sent(page)
    first, second = expected_pixel(x1, y1, box, scene), expected_pixel(x2, y2, box, scene)
    assert column_pixel(page, 1) == first and column_pixel(page, 2) == second
    assert page.locator(".explain-mark").count() == 2
    answers = probe(server, scene, [first, second])["pixels"]
    for n, a in enumerate(answers, 1):
        assert ints(shown(page, "value", n)) == a["value"]
        assert float(shown(page, "n_dot_l", n, light=0)) == pytest.approx(a["terms"]["lights"][0]["n_dot_l"], abs=6e-4)
    # The two columns stand side by side.
    b1 = page.locator("#explain-out .explain-col:nth-child(1)").bounding_box()
    b2 = page.locator("#explain-out .explain-col:nth-child(2)").bounding_box()
    assert b2["x"] >= b1["x"] + b1["width"] - 1 and abs(b2["y"] - b1["y"]) < 2
    shot(page, "explain-compare")
    # A plain click starts over with one pixel.
    click_image(page, 0.5, 0.5)
    wait_explained(page)
    assert page.locator(".explain-mark").count() == 1
    assert problems == [], problems
    page.close()


def test_the_keyboard_explains_under_a_crosshair(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    scene = sent(page)
    page.focus("#stage")
    page.keyboard.press("e")
    wait_explained(page)
    centre = [scene["width"] // 2, scene["height"] // 2]
    assert column_pixel(page) == centre
    assert page.get_attribute("#explain-out", "aria-live") == "polite"
    assert page.locator("#explain-title").inner_text() == "Explain a pixel"
    # In explain mode the arrows move the crosshair, not the camera.
    for _ in range(3):
        page.keyboard.press("ArrowRight")
    page.keyboard.press("Shift+ArrowDown")
    assert sent(page)["camera"] == scene["camera"]
    page.keyboard.press("Enter")
    page.wait_for_function(f"() => document.querySelector('#explain-out .explain-col')?.dataset.pixel === "
                           f"'{centre[0] + 3},{centre[1] + 10}' && document.getElementById('explain-out').dataset.state === 'ok'",
                           timeout=60000)
    answer = probe(server, scene, [[centre[0] + 3, centre[1] + 10]])["pixels"][0]
    assert ints(shown(page, "value")) == answer["value"]
    page.keyboard.press("Shift+Enter")
    wait_explained(page, 2)
    shot(page, "explain-keyboard")
    # Escape gives the arrows back to the orbit.
    page.keyboard.press("Escape")
    n = renders(page)
    page.keyboard.press("ArrowLeft")
    wait_next_render(page, n)
    assert sent(page)["camera"] != scene["camera"]
    assert problems == [], problems
    page.close()


def test_the_equation_panel_follows_the_controls(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    click_image(page, 0.47, 0.43)
    wait_explained(page)
    diffuse = shown(page, "diffuse", light=0)
    page.locator("#equation-panel > summary").click()
    scene = sent(page)
    C = scene["objects"][0]["material"]["color"]
    k_d = page.locator('#equation [data-q="k_d"]')
    assert k_d.inner_text() == "(" + ", ".join(f"{round(0.8 * c, 3):g}" for c in C) + ")"
    page.fill("#c-objects-0-material-diffuse", "0.3")
    page.wait_for_function("() => document.querySelector('#equation [data-q=\"k_d\"]').textContent.startsWith('(0.27')",
                           timeout=10000)
    assert k_d.inner_text() == "(" + ", ".join(f"{round(0.3 * c, 3):g}" for c in C) + ")"
    # The marked pixel is explained again for the changed scene, with the new k_d's numbers.
    page.wait_for_function(
        "(before) => { const o = document.getElementById('explain-out'); return o.dataset.state === 'ok'"
        " && o.querySelector('.eq-light [data-q=\"diffuse\"]').textContent !== before; }", arg=diffuse, timeout=60000)
    pixel = column_pixel(page)
    light = probe(server, sent(page), [pixel])["pixels"][0]["terms"]["lights"][0]
    assert shown(page, "diffuse", light=0) == "(" + ", ".join(f"{round(v, 3):g}" for v in light["diffuse"]) + ")"
    # The light's intensities come from its controls; the dot products stay symbols.
    open_section(page, "lights")
    open_section(page, "lights.0")
    page.fill("#c-lights-0-intensity", "2")
    page.wait_for_function("() => document.querySelector('#equation [data-q=\"I_d\"]').textContent === '2'", timeout=10000)
    assert "N·L" in page.locator("#equation").inner_text()
    page.locator("#equation-panel").scroll_into_view_if_needed()
    shot(page, "explain-equation-panel")
    assert problems == [], problems
    page.close()


def test_gouraud_flat_and_a_texture_say_where_the_equation_was_evaluated(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    scene = sent(page)
    # A coarse mesh sphere: the probe explains analytic shapes exactly in every mode, meshes as shaded.
    ball = {**_uv_sphere_mesh(12, 6), "material": scene["objects"][0]["material"], "shading": "gouraud",
            "texture": {"procedural": {"kind": "checker", "scale": 4}}}
    scene["objects"][0] = ball
    scene["lights"][0] = {"type": "spot", "position": [3, 4, 3], "direction": [-3, -4, -3], "cutoff": 40, "exponent": 2,
                          "attenuation": [1, 0.05, 0.01]}
    set_scene(page, scene)
    scene = sent(page)
    click_image(page, 0.5, 0.36)
    wait_explained(page)
    col = page.locator("#explain-out .explain-col").first
    answer = probe(server, scene, [column_pixel(page)])["pixels"][0]
    assert answer["shading"]["evaluated_at"] == "vertices"
    assert "Gouraud shading" in col.inner_text()
    assert col.inner_text().count("corner ") == 3
    assert shown(page, "T") == "(" + ", ".join(f"{round(v, 3):g}" for v in answer["terms"]["texture"]["color"]) + ")" \
        or len(set(answer["terms"]["texture"]["color"])) == 1
    light = answer["terms"]["lights"][0]
    assert shown(page, "diffuse", light=0) == "(" + ", ".join(f"{round(v, 3):g}" for v in light["diffuse"]) + ")"
    assert ints(shown(page, "value")) == answer["value"]
    page.locator("#explain").scroll_into_view_if_needed()
    shot(page, "explain-gouraud-texture")
    # The same pixel under flat shading: the centroid's factors, the attenuation formula with d put in.
    scene["objects"][0]["shading"] = "flat"
    set_scene(page, scene)
    page.wait_for_function("() => document.querySelector('#explain-out .explain-col')?.textContent.includes('Flat shading')"
                           " && document.getElementById('explain-out').dataset.state === 'ok'", timeout=60000)
    answer = probe(server, sent(page), [column_pixel(page)])["pixels"][0]
    light = answer["terms"]["lights"][0]
    assert float(shown(page, "spot", light=0)) == pytest.approx(light["spot"], abs=6e-4)
    assert float(shown(page, "attenuation", light=0)) == pytest.approx(light["attenuation"], abs=6e-4)
    assert "1 / (1 + 0.05·" in page.locator('#explain-out .eq-light[data-light="0"]').first.inner_text()
    page.locator("#explain").scroll_into_view_if_needed()
    shot(page, "explain-flat-texture")
    assert problems == [], problems
    page.close()


def test_a_layer_the_probe_does_not_explain_is_said_without_a_request(server, browser):
    from renderer.reference.probe import EXPLAINED_LAYERS

    page, problems = open_playground(browser, server, **DESKTOP)
    probes = []
    page.on("request", lambda r: probes.append(r.url) if r.url.endswith("/render/probe") else None)
    scene = sent(page)
    scene["output"] = {**scene.get("output", {}), "layer": "normal"}
    set_scene(page, scene)
    click_image(page, 0.47, 0.43)
    page.wait_for_function("() => document.getElementById('explain-out').dataset.state === 'layer'", timeout=30000)
    text = page.locator("#explain-out").inner_text()
    assert f"the lighting layers ({', '.join(EXPLAINED_LAYERS)}), not normal" in text
    assert "switch output.layer to explain a pixel" in text
    assert probes == [], "the probe was asked for a layer it refuses"
    page.locator("#explain").scroll_into_view_if_needed()
    shot(page, "explain-unexplained-layer")
    # Back on a lighting layer, the marked pixel is explained for the new scene.
    scene["output"]["layer"] = "diffuse"
    set_scene(page, scene)
    wait_explained(page)
    assert len(probes) == 1
    assert "output.layer = diffuse" in page.locator("#explain-out").inner_text()
    assert problems == [], problems            # no 422 in the console
    page.close()
