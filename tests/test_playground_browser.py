"""The playground in a real browser: Debian's Chromium driven by Playwright against uvicorn.

`make test` installs Chromium (scripts/ensure-chromium.sh); a missing browser is a failure.
"""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from playwright.sync_api import expect, sync_playwright

from test_server_process import ROOT, _free_port, _wait_ready

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run"]
ARTIFACTS = ROOT / "test-artifacts"


@pytest.fixture(scope="module")
def server():
    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "uvicorn", "app.main:app", "--host", "127.0.0.1",
                             "--port", str(port)], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        url = f"http://127.0.0.1:{port}"
        _wait_ready(url, proc)
        yield url
    finally:
        proc.terminate()
        proc.wait(10)


@pytest.fixture(scope="module")
def browser():
    assert Path(CHROMIUM).exists(), f"{CHROMIUM} is missing: `make test` installs it (apt-get install chromium)"
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        yield b
        b.close()


def image_pixels(page) -> list[int]:
    """The shown image's RGBA bytes, read back through a canvas."""
    return page.evaluate("""() => {
        const img = document.getElementById('view');
        const c = document.createElement('canvas');
        c.width = img.naturalWidth; c.height = img.naturalHeight;
        const g = c.getContext('2d'); g.drawImage(img, 0, 0);
        return Array.from(g.getImageData(0, 0, c.width, c.height).data);
    }""")


def renders(page) -> int:
    return int(page.get_attribute("#view", "data-renders"))


def wait_next_render(page, before: int) -> None:
    page.wait_for_function(
        f"() => Number(document.getElementById('view').dataset.renders) > {before}"
        " && document.getElementById('view').dataset.state === 'ok'", timeout=60000)


def test_playground_in_chromium(server, browser):
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    problems: list[str] = []
    # The browser logs every error status; the 422 this test provokes and the 404 of a server
    # without /render/compare are expected, anything else is a problem.
    expected = {("/render", "422"), ("/render/compare", "404")}

    def on_console(m):
        status = re.search(r"status of (\d+)", m.text)
        path = m.location.get("url", "").removeprefix(server)
        if m.type == "error" and not (status and (path, status.group(1)) in expected):
            problems.append(f"{m.text} ({path})")

    page.on("console", on_console)
    page.on("pageerror", lambda e: problems.append(str(e)))
    page.goto(server + "/")

    # The first image.
    page.wait_for_selector('#view[data-state="ok"]', timeout=60000)
    first = image_pixels(page)
    assert len(first) == 384 * 384 * 4 and max(first) > 0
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
    expect(err).to_contain_text("greater than or equal to 0")
    assert page.get_attribute("#c-objects-1-material-shininess", "aria-invalid") == "true"
    assert page.get_attribute("#view", "data-state") == "error"

    # Fixing it clears the message.
    n = renders(page)
    page.fill("#c-objects-1-material-shininess", "16")
    wait_next_render(page, n)
    expect(err).to_be_hidden()

    # Dragging the image orbits the camera: the JSON and the camera controls follow.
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

    # The strip: the same scene once per value.
    page.select_option("#preset", "flat-gouraud-phong")
    page.fill("#sweep-path", "shading")
    page.fill("#sweep-values", "flat, gouraud, phong")
    page.click("#strip-run")
    expect(page.locator("#strip img")).to_have_count(3, timeout=60000)

    # Compare: shows the result, or says clearly that the endpoint is missing.
    page.click("#compare-run")
    expect(page.locator("#compare-status")).not_to_contain_text("Comparing", timeout=120000)
    status = page.inner_text("#compare-status")
    assert "404" in status or page.locator("#compare img").count() == 3, status

    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "playground.png"), full_page=True)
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
