"""The playground's view and its smaller promises, in Chromium against a real server: the image resized
by its corner grip, the service's warnings under the image and each strip image, a shared preset's
lesson, the JSON editor that keeps text it cannot read, the hints in a touch screen's words, and the
controls that say which procedural fields a kind reads."""
from __future__ import annotations

import json

import pytest
from playwright.sync_api import expect

from support.playground_page import (ARTIFACTS, browser, open_playground, open_section, renders, server,
                                     wait_next_render)  # noqa: F401 (browser, server: fixtures)

pytestmark = [pytest.mark.gl, pytest.mark.browser]

DESKTOP = {"width": 1440, "height": 900}


def sent(page) -> dict:
    return json.loads(page.input_value("#json"))


def test_the_corner_grip_renders_the_scene_at_the_size_it_is_dragged_to(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    view = page.locator("#view").bounding_box()
    assert view["width"] >= 640 and view["height"] >= 640, view
    grip = page.locator("#view-grip").bounding_box()
    x, y = grip["x"] + grip["width"] / 2, grip["y"] + grip["height"] / 2
    n = renders(page)
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x - 100, y - 200, steps=8)
    page.mouse.up()
    wait_next_render(page, n)
    assert (sent(page)["width"], sent(page)["height"]) == (540, 440)
    assert page.evaluate("document.getElementById('view').naturalWidth") == 540
    assert page.input_value("#c-width") == "540"
    # The grip is no orbit: the camera did not move, and no pixel was explained.
    assert sent(page)["camera"]["position"] == [0, 2.4, 6.4]
    expect(page.locator("#explain-out .explain-col")).to_have_count(0)
    # The keyboard too: focus the grip, arrow keys step the size.
    n = renders(page)
    page.focus("#view-grip")
    page.keyboard.press("ArrowRight")
    wait_next_render(page, n)
    assert sent(page)["width"] == 572
    assert problems == [], problems
    page.close()


def test_warnings_show_under_the_image_and_under_each_strip_image(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    expect(page.locator("#render-warnings")).to_be_hidden()
    # The default scene has no light that casts: a strip of the shadow technique says so per image.
    page.select_option("#sweep-preset", label="Shadow technique")
    page.click("#strip-run")
    expect(page.locator("#strip img")).to_have_count(3, timeout=60000)
    # none asks for no shadow: no warning; planar and map ask for one that no light casts.
    expect(page.locator("#strip figure").nth(0).locator(".strip-warning")).to_have_count(0)
    for k, technique in ((1, "planar"), (2, "map")):
        expect(page.locator("#strip figure").nth(k).locator(".strip-warning")).to_have_text(
            f'shadows.technique: no light has cast_shadows, so "{technique}" draws no shadow')
    # A plane where no surface lies, under the main image.
    page.fill("#json", json.dumps({**sent(page), "lights": [{"type": "point", "position": [3, 4, 3], "cast_shadows": True}],
                                   "shadows": {"technique": "planar", "plane": {"point": [0, 3, 0]}}}))
    expect(page.locator("#render-warnings")).to_contain_text("no object that receives shadows lies in the receiver plane",
                                                             timeout=30000)
    page.screenshot(path=str(ARTIFACTS / "playground-warnings.png"))
    assert problems == [], problems
    page.close()


def test_a_shared_preset_keeps_its_lesson(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    n = renders(page)
    page.select_option("#preset", "diffuse-coefficients")
    wait_next_render(page, n)
    title = page.inner_text("#lesson-title")
    text = page.inner_text("#preset-description")
    page.click("#share")
    link = page.input_value("#copy-out")
    assert "#preset=diffuse-coefficients&scene=" in link
    other, more = open_playground(browser, server, **DESKTOP, url=link)
    expect(other.locator("#lesson-title")).to_have_text(title)
    expect(other.locator("#preset-description")).to_have_text(text)
    expect(other.locator("#labels-below span")).to_have_count(page.locator("#labels-below span").count())
    assert problems == [] and more == [], (problems, more)
    other.close()
    page.close()


def test_the_json_editor_keeps_text_it_cannot_read(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    page.fill("#json", '{"width": 300, "objects": [')
    page.click("#lesson-title")                       # leave the box
    expect(page.locator("#json-error")).to_contain_text("Not valid JSON")
    assert page.input_value("#json") == '{"width": 300, "objects": ['
    assert problems == [], problems
    page.close()


def test_a_touch_screen_hint_names_touches(server, browser):
    page = browser.new_page(viewport={"width": 390, "height": 844}, has_touch=True, is_mobile=True)
    page.goto(server + "/")
    page.wait_for_selector('#view[data-state="ok"]', timeout=60000)
    expect(page.locator("#view-hint .for-touch")).to_be_visible()
    expect(page.locator("#view-hint .for-mouse")).to_be_hidden()
    assert "shift" not in page.locator("#view-hint .for-touch").inner_text()
    page.close()


def test_procedural_fields_a_kind_does_not_read_are_off(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    open_section(page, "objects.0")
    open_section(page, "objects.0.texture")
    page.check("#c-objects-0-texture-on")
    expect(page.locator("#c-objects-0-texture-procedural-seed")).to_be_disabled()
    expect(page.locator('[data-path="objects.0.texture.procedural.seed"] .why')).to_have_text("Off: used by kind noise only.")
    page.select_option("#c-objects-0-texture-procedural-kind", "noise")
    expect(page.locator("#c-objects-0-texture-procedural-seed")).to_be_enabled()
    open_section(page, "objects.0.bump.height")
    page.check("#c-objects-0-bump-height-on")
    expect(page.locator('label[for="c-objects-0-bump-height-procedural-colors-0"]')).to_contain_text("Height 0")
    assert problems == [], problems
    page.close()


def test_the_flat_gouraud_phong_preset_is_compared_with_both_references(server, browser):
    """The exact surface (what the tessellation costs) and the same polygons (what rasterising costs),
    each labelled; against its own polygons the GPU is within the suite's bound."""
    page, problems = open_playground(browser, server, **DESKTOP)
    n = renders(page)
    page.select_option("#preset", "flat-gouraud-phong")
    wait_next_render(page, n)
    page.click("#compare-run")
    expect(page.locator("#compare")).to_have_attribute("data-state", "ok", timeout=120000)
    expect(page.locator("#compare-exact caption")).to_contain_text("the limit of infinite tessellation")
    expect(page.locator("#compare-polygons caption")).to_contain_text("Against the same tessellation")
    interior = lambda t: float(page.locator(f"#{t} tbody tr").nth(1).locator("td").nth(0).inner_text())  # noqa: E731
    assert interior("compare-polygons") <= 2 / 255, interior("compare-polygons")
    assert interior("compare-exact") > 5 * interior("compare-polygons")
    page.locator("#compare-panel").screenshot(path=str(ARTIFACTS / "compare-two-references.png"))
    assert problems == [], problems
    page.close()


@pytest.mark.parametrize("viewport", [DESKTOP, {"width": 390, "height": 844}], ids=["desktop", "phone"])
def test_the_flat_gouraud_phong_preset_explains_what_the_image_shows(server, browser, viewport):
    """A click on each sphere of the lecture's preset: flat and Gouraud are explained on the polygons,
    within one level of the GPU's pixel; Phong, on the exact sphere, within the tolerance the probe
    states."""
    page, problems = open_playground(browser, server, **viewport)
    n = renders(page)
    page.select_option("#preset", "flat-gouraud-phong")
    wait_next_render(page, n)
    scene = sent(page)
    for k, fx in enumerate((0.5 - 2.3 / 7.1, 0.5, 0.5 + 2.3 / 7.1)):     # the spheres at x = -2.3, 0, 2.3
        box = page.locator("#view").bounding_box()
        page.mouse.click(box["x"] + fx * box["width"], box["y"] + 0.4 * box["height"])
        page.wait_for_function("() => document.getElementById('explain-out').dataset.state === 'ok'"
                               f" && document.querySelector('#explain-out .explain-col h3') !== null", timeout=60000)
        col = page.locator("#explain-out .explain-col").first
        expect(col).to_contain_text(f"Object {k + 1} (sphere")
        value = [int(v) for v in col.locator('[data-q="value"]').first.inner_text().split(",")]
        gpu = [int(v) for v in col.locator('[data-q="gpu"]').first.inner_text().split(",")]
        expect(col).to_contain_text("= ambient ⊙ C =")         # the sidebar's scalar k_a to the equation's triple
        mode = scene["objects"][k].get("shading")
        bound = 1 if mode in ("flat", "gouraud") else 8
        assert max(abs(a - b) for a, b in zip(value, gpu)) <= bound, (mode, value, gpu)
    assert problems == [], problems
    page.close()
