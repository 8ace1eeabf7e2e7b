"""The playground in a real browser: Debian's Chromium driven by Playwright against uvicorn.

`make test` installs Chromium (scripts/ensure-chromium.sh); a missing browser is a failure.
"""
from __future__ import annotations

import json
import re

import pytest
from playwright.sync_api import expect

from support.playground_page import (ARTIFACTS, browser, image_pixels, open_playground, open_section, renders, server,
                             wait_next_render)  # noqa: F401 (browser, server: fixtures)

pytestmark = [pytest.mark.gl, pytest.mark.browser]


def test_playground_in_chromium(server, browser):
    # The browser logs every error status; the 422 this test provokes is expected, anything else
    # (a content-policy violation included) is a problem.
    page, problems = open_playground(browser, server, width=1400, height=1000, expected={("/render", "422")})

    # The first image; the server's timings and features folded away under Diagnostics.
    first = image_pixels(page)
    assert len(first) == 640 * 640 * 4 and max(first) > 0
    page.click("#diagnostics > summary")
    assert "draw" in page.inner_text("#timing")
    assert "use_specular" in page.inner_text("#features")

    # The shininess slider, moved with the keyboard: the highlight spreads, the pixels change.
    n = renders(page)
    slider = page.locator("#c-objects-0-material-shininess-range")
    slider.focus()
    page.keyboard.press("Home")
    wait_next_render(page, n)
    assert page.input_value("#c-objects-0-material-shininess") == "0"
    assert json.loads(page.input_value("#json"))["objects"][0]["material"]["shininess"] == 0
    changed = image_pixels(page)
    assert sum(a != b for a, b in zip(first, changed)) > 1000

    # A preset: the JSON panel and the image follow.
    n = renders(page)
    page.select_option("#preset", "diffuse-coefficients")
    wait_next_render(page, n)
    preset_scene = json.loads(page.input_value("#json"))
    assert [o["material"]["diffuse"] for o in preset_scene["objects"]] == [0, 0.2, 0.4, 0.6, 0.8, 1]
    assert page.evaluate("document.getElementById('view').naturalWidth") == 864
    assert "k_d" in page.inner_text("#preset-description")

    # Edit the JSON: the controls follow.
    preset_scene["objects"][2]["material"]["diffuse"] = 0.55
    preset_scene["width"] = 432
    n = renders(page)
    page.fill("#json", json.dumps(preset_scene))
    wait_next_render(page, n)
    assert page.input_value("#c-objects-2-material-diffuse") == "0.55"
    assert page.input_value("#c-width") == "432"
    assert page.evaluate("document.getElementById('view').naturalWidth") == 432

    # A 422: the message appears at the control its loc names.
    page.click('details[data-key="objects.1"] > summary')
    page.click('details[data-key="objects.1.material"] > summary')
    page.fill("#c-objects-1-material-shininess", "-5")
    err = page.locator('[data-err-for="objects.1.material.shininess"]')
    expect(err).to_be_visible(timeout=30000)
    expect(err).to_have_text("Shininess k: expected a number ≥ 0; got -5")
    assert page.get_attribute("#c-objects-1-material-shininess", "aria-invalid") == "true"
    assert page.get_attribute("#view", "data-state") == "error"

    # Fixing it clears the message.
    n = renders(page)
    page.fill("#c-objects-1-material-shininess", "16")
    wait_next_render(page, n)
    expect(err).to_be_hidden()

    # Dragging the image orbits the camera: the JSON and the camera controls follow.
    page.locator("#stage").scroll_into_view_if_needed()  # filling the JSON box scrolled the page down to it
    box = page.locator("#stage").bounding_box()
    n = renders(page)
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] / 2 + 60, box["y"] + box["height"] / 2 + 10, steps=5)
    page.mouse.up()
    wait_next_render(page, n)
    cam = json.loads(page.input_value("#json"))["camera"]
    assert cam["position"] != [0, 0, 10] and cam["target"] == [0, 0, 0]
    assert abs(sum(c * c for c in cam["position"]) - 100) < 0.1  # orbit keeps the distance
    assert float(page.input_value("#c-camera-position")) == cam["position"][0]

    # The strip: the same scene once per value, the lecture's three shading modes.
    page.select_option("#preset", "flat-gouraud-phong")
    page.fill("#sweep-path", "shading")
    page.fill("#sweep-values", "flat, gouraud, phong")
    page.click("#strip-run")
    flat, gouraud, phong = strip_images(page, 3)
    assert flat != gouraud and gouraud != phong

    # Compare: the GPU render, the exact reference, the difference heatmap with its key, the
    # error figures and both times.
    page.click("#compare-run")
    expect(page.locator("#compare")).to_have_attribute("data-state", "ok", timeout=120000)
    for role in ("render", "reference", "difference"):
        page.wait_for_function(f"() => document.querySelector('#compare figure[data-role={role}] img')?.naturalWidth > 0")
    sizes = page.evaluate("[...document.querySelectorAll('#compare .compare-strip:not(#compare-same) img')]"
                          ".map((i) => [i.naturalWidth, i.naturalHeight])")
    assert sizes[0] == sizes[1] == [600, 220] and sizes[2][0] >= 600 and sizes[2][1] > 220  # the heatmap's own key
    # The scene has curved primitives: the reference on their own polygons too, with its difference.
    expect(page.locator("#compare-same img")).to_have_count(2)
    expect(page.locator("#compare-polygons tbody tr")).to_have_count(2)
    times = re.findall(r"([\d.]+) ms", page.inner_text("#compare .compare-times"))
    assert len(times) == 2 and all(float(t) > 0 for t in times)
    rows = page.locator("#compare-exact tbody tr")
    expect(rows).to_have_count(2)
    for i, name in enumerate(("all", "interior")):
        cells = rows.nth(i).locator("th, td").all_inner_texts()
        assert cells[0] == name and float(cells[1]) >= 0 and cells[4].endswith("%"), cells
    expect(page.locator("#compare .compare-strip:not(#compare-same) .heat-legend .heat-ticks span")).to_have_count(6)
    assert "use_specular" in page.inner_text("#compare-status")

    ARTIFACTS.mkdir(exist_ok=True)
    page.locator("#compare-panel").screenshot(path=str(ARTIFACTS / "compare.png"))
    page.screenshot(path=str(ARTIFACTS / "playground.png"), full_page=True)
    assert problems == [], problems
    page.close()


def strip_images(page, count: int) -> list[list[int]]:
    """The strip's images, once all `count` have loaded, as RGBA bytes."""
    expect(page.locator("#strip img")).to_have_count(count, timeout=60000)
    page.wait_for_function("() => [...document.querySelectorAll('#strip img')].every((i) => i.complete && i.naturalWidth > 0)")
    return page.evaluate("""() => [...document.querySelectorAll('#strip img')].map((img) => {
        const c = document.createElement('canvas');
        c.width = img.naturalWidth; c.height = img.naturalHeight;
        const g = c.getContext('2d'); g.drawImage(img, 0, 0);
        return Array.from(g.getImageData(0, 0, c.width, c.height).data);
    })""")


def _still_life(browser, server):
    """The playground showing the still-life preset: (page, problems, sent), sent() the scene JSON it sends."""
    page, problems = open_playground(browser, server, width=1400, height=1100)
    n = renders(page)
    page.select_option("#preset", "still-life")
    wait_next_render(page, n)
    return page, problems, lambda: json.loads(page.input_value("#json"))


def test_texture_bump_and_shadow_controls(server, browser, tmp_path):
    page, problems, sent = _still_life(browser, server)

    # The floor's procedural texture and its bump map show the preset's values.
    for key in ("objects.0", "objects.0.texture", "objects.0.bump.height"):
        open_section(page, key)
    assert page.input_value("#c-objects-0-texture-source") == "procedural"
    assert page.input_value("#c-objects-0-texture-procedural-kind") == "checker"
    assert page.input_value("#c-objects-0-texture-procedural-scale") == "7"
    assert page.input_value("#c-objects-0-texture-procedural-colors-0") == "0.85, 0.82, 0.75"
    assert page.input_value("#c-objects-0-bump-height-procedural-kind") == "checker"
    assert page.input_value("#c-objects-0-bump-strength") == "0.04"

    # Procedural parameters, addressing and the bump strength flow into the scene.
    before = image_pixels(page)
    n = renders(page)
    page.select_option("#c-objects-0-texture-procedural-kind", "stripes")
    page.fill("#c-objects-0-texture-procedural-scale", "3")
    page.fill("#c-objects-0-texture-repeat-1", "2")
    page.fill("#c-objects-0-bump-strength", "0.02")
    wait_next_render(page, n)
    floor = sent()["objects"][0]
    assert floor["texture"]["procedural"]["kind"] == "stripes" and floor["texture"]["procedural"]["scale"] == 3
    assert floor["texture"]["repeat"] == [1, 2] and floor["bump"]["strength"] == 0.02
    assert image_pixels(page) != before

    # An uploaded image replaces the procedural texture.
    from PIL import Image
    png = tmp_path / "tiles.png"
    Image.fromarray(((__import__("numpy").indices((16, 16)).sum(axis=0) % 2) * 255).astype("uint8")).save(png)
    page.select_option("#c-objects-0-texture-source", "image")
    n = renders(page)
    page.set_input_files("#c-objects-0-texture-image", str(png))
    wait_next_render(page, n)
    floor = sent()["objects"][0]
    assert floor["texture"]["image"].startswith("data:image/png;base64,") and "procedural" not in floor["texture"]
    n = renders(page)
    page.select_option("#c-objects-0-texture-filter", "nearest")
    page.select_option("#c-objects-0-texture-wrap", "mirror")
    wait_next_render(page, n)
    assert sent()["objects"][0]["texture"]["filter"] == "nearest" and sent()["objects"][0]["texture"]["wrap"] == "mirror"

    # Shadows: technique, map size, filter, radius and the plane of planar shadows.
    open_section(page, "shadows")
    assert page.input_value("#c-shadows-technique") == "map"
    assert page.input_value("#c-shadows-filter") == "pcf"
    assert page.input_value("#c-shadows-pcf_radius") == "1.5"
    n = renders(page)
    page.select_option("#c-shadows-map_size", "512")
    page.fill("#c-shadows-pcf_radius", "3")
    # The plane is planar's alone: its boxes open once the technique is planar.
    assert page.is_disabled("#c-shadows-plane-point-1")
    page.select_option("#c-shadows-technique", "planar")
    page.fill("#c-shadows-plane-point-1", "-1")
    wait_next_render(page, n)
    sh = sent()["shadows"]
    assert sh["map_size"] == 512 and sh["pcf_radius"] == 3 and sh["technique"] == "planar"
    assert sh["plane"]["point"] == [0, -1, 0]
    page.screenshot(path=str(ARTIFACTS / "playground-textures.png"), full_page=True)

    # The strip sweeps a shadow parameter too.
    page.fill("#sweep-path", "shadows.technique")
    page.fill("#sweep-values", "none, planar, map")
    page.click("#strip-run")
    none, planar, smap = strip_images(page, 3)
    assert none != planar and planar != smap and none != smap
    ARTIFACTS.mkdir(exist_ok=True)
    page.locator("#strip").screenshot(path=str(ARTIFACTS / "strip-shadows.png"))
    assert problems == [], problems
    page.close()


def test_scene_in_the_url_fragment(server, browser):
    scene = {"width": 96, "height": 64, "objects": [{"shape": "torus", "material": {"shininess": 7}}]}
    page = browser.new_page()
    page.goto(server + "/#scene=" + json.dumps(scene).replace(" ", "%20"))
    page.wait_for_selector('#view[data-state="ok"]', timeout=60000)
    assert json.loads(page.input_value("#json")) == scene
    assert page.input_value("#c-objects-0-material-shininess") == "7"
    assert page.evaluate("document.getElementById('view').naturalWidth") == 96
    page.close()


def test_emission_map_blending_and_cutoff_controls(server, browser):
    page, problems, sent = _still_life(browser, server)

    for key in ("objects.1", "objects.1.material", "objects.1.emission_map", "objects.1.blend", "objects.0",
                "objects.0.texture"):
        open_section(page, key)
    # The floor's texture is procedural: an alpha cutoff (an image's) does not apply to it.
    assert page.is_disabled("#c-objects-0-texture-alpha_cutoff")

    # An emission map scales the emission: give the object an emission, then the map.
    before = image_pixels(page)
    n = renders(page)
    page.fill("#c-objects-1-material-emission", "0.6, 0.3, 0.1")
    wait_next_render(page, n)
    lit = image_pixels(page)
    n = renders(page)
    page.check("#c-objects-1-emission_map-on")
    wait_next_render(page, n)
    assert sent()["objects"][1]["emission_map"] == {"procedural": {"kind": "checker"}}
    open_section(page, "objects.1.emission_map")
    n = renders(page)
    page.select_option("#c-objects-1-emission_map-procedural-kind", "stripes")
    wait_next_render(page, n)
    assert sent()["objects"][1]["emission_map"]["procedural"]["kind"] == "stripes"
    mapped = image_pixels(page)
    assert len({bytes(before), bytes(lit), bytes(mapped)}) == 3

    # Opacity below 1 blends the object; the texture's alpha is the other factor.
    open_section(page, "objects.1.blend")
    n = renders(page)
    page.fill("#c-objects-1-blend-opacity", "0.4")
    wait_next_render(page, n)
    assert sent()["objects"][1]["blend"] == {"opacity": 0.4}
    assert image_pixels(page) != mapped
    n = renders(page)
    page.uncheck("#c-objects-1-blend-texture_alpha")
    wait_next_render(page, n)
    assert sent()["objects"][1]["blend"] == {"opacity": 0.4, "texture_alpha": False}
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "playground-emission-blend.png"), full_page=True)
    assert problems == [], problems
    page.close()
