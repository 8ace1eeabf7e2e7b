"""The playground's Play: the sweep as one track of POST /render/animation, an animated image and its download."""
from __future__ import annotations

import io
import json
import re

import numpy as np
import pytest
from PIL import Image, ImageSequence
from playwright.sync_api import expect

from support.playground_page import ARTIFACTS, browser, open_playground, server  # noqa: F401 (fixtures)

pytestmark = [pytest.mark.gl, pytest.mark.browser]


def keep_animation_answers(page) -> tuple[list, list]:
    """(request bodies, (status, bytes) answers) of /render/animation, filled as they pass: each answer
    goes on to the page as it came."""
    bodies, answers = [], []

    def keep(route):
        bodies.append(json.loads(route.request.post_data))
        response = route.fetch(timeout=120000)
        answers.append((response.status, response.body()))
        route.fulfill(response=response)
    page.route("**/render/animation", keep)
    return bodies, answers


def test_play_shows_the_sweep_animated_and_offers_it_for_download(server, browser):
    page, problems = open_playground(browser, server)
    page.fill("#sweep-path", "objects.0.material.color")
    page.fill("#sweep-values", "")           # a colour is three numbers: the comma list cannot say it
    page.click("#sweep-play")
    expect(page.locator("#animation-status")).to_contain_text("Play animates numbers")

    page.fill("#sweep-path", "objects.0.material.shininess")
    page.fill("#sweep-values", "2, 32, 512")
    _, answers = keep_animation_answers(page)
    page.click("#sweep-play")
    expect(page.locator("#animation-view")).to_have_attribute("data-state", "ok", timeout=120000)
    assert page.evaluate("document.getElementById('animation-view').naturalWidth") == 256
    link = page.locator("#animation-download")
    expect(link).to_be_visible()
    # The link holds what is shown: the answer's bytes, as a blob: URL (the page's content policy keeps
    # the test from fetching it back, so the bytes are read from the answer).
    assert link.get_attribute("href").startswith("blob:")
    assert link.get_attribute("href") == page.get_attribute("#animation-view", "src")
    assert link.get_attribute("download") == "shaded-animation.webp"
    expect(page.locator("#animation-status")).to_contain_text("24 frames of objects.0.material.shininess")

    ((status, body),) = answers
    assert status == 200
    img = Image.open(io.BytesIO(body))
    assert img.format == "WEBP" and img.n_frames == 24 and img.size == (256, 256)
    frames = [np.asarray(f.convert("RGB"), dtype=np.int16) for f in ImageSequence.Iterator(img)]
    # Shininess narrows the highlight from 2 to 512: the first and the last frames differ.
    assert np.abs(frames[0] - frames[-1]).max() > 16
    ARTIFACTS.mkdir(exist_ok=True)
    page.locator("#animation").screenshot(path=str(ARTIFACTS / "playground-animation.png"))

    page.click("#animation-close")
    expect(page.locator("#animation")).to_be_hidden()
    assert problems == [], problems
    page.close()


def test_play_takes_every_option_of_the_animation_and_a_failure_takes_the_old_one_away(server, browser):
    """Frames, frames a second, size, format and a turntable, with a track into a vector's component; a
    line names the frame on screen; a Play that fails leaves no old animation or download behind."""
    page, problems = open_playground(browser, server)
    page.fill("#sweep-path", "objects.0.transform.rotate.1")
    page.fill("#sweep-values", "0, 90")
    page.fill("#animation-frames", "6")
    page.fill("#animation-fps", "6")
    page.fill("#animation-size", "128")
    page.select_option("#animation-format", "gif")
    page.check("#animation-turntable")
    page.fill("#animation-degrees", "90")
    bodies, answers = keep_animation_answers(page)
    page.click("#sweep-play")
    expect(page.locator("#animation-view")).to_have_attribute("data-state", "ok", timeout=120000)
    (body,) = bodies
    assert body["frames"] == 6 and body["fps"] == 6 and body["format"] == "gif"
    assert body["turntable"] == {"degrees": 90} and "quality" not in body
    assert page.is_disabled("#animation-quality")                  # WebP's alone
    assert body["tracks"] == [{"path": "objects.0.transform.rotate.1", "keys": [[0, 0], [1, 90]]}]
    assert max(body["scene"]["width"], body["scene"]["height"]) == 128
    assert page.evaluate("document.getElementById('animation-view').naturalWidth") == 128
    expect(page.locator("#animation-download")).to_have_attribute("download", "shaded-animation.gif")
    expect(page.locator("#animation-frame")).to_have_text(
        re.compile(r"^Frame [1-6] of 6 · objects\.0\.transform\.rotate\.1 = [\d.]+ · turntable [\d.]+°$"))
    # The line follows the image: other frames come up while it plays.
    seen = set()
    for _ in range(20):
        seen.add(page.get_attribute("#animation-frame", "data-frame"))
        page.wait_for_timeout(60)
    assert len(seen) >= 3, seen
    ((status, data),) = answers
    img = Image.open(io.BytesIO(data))
    assert status == 200 and img.format == "GIF" and img.n_frames == 6 and img.size == (128, 128)
    first = np.asarray(img.convert("RGB"), dtype=np.int16)
    img.seek(5)
    last = np.asarray(img.convert("RGB"), dtype=np.int16)
    assert np.abs(first - last).max() > 16            # the sphere turned and the camera went round
    page.locator("#animation").screenshot(path=str(ARTIFACTS / "playground-animation-turntable.png"))

    # WebP at a quality: lossy.
    bodies.clear()
    answers.clear()
    page.select_option("#animation-format", "webp")
    page.fill("#animation-quality", "60")
    page.click("#sweep-play")
    expect(page.locator("#animation-download")).to_have_attribute("download", "shaded-animation.webp", timeout=120000)
    expect(page.locator("#animation-view")).to_have_attribute("data-state", "ok", timeout=120000)
    assert bodies[-1]["quality"] == 60 and bodies[-1]["format"] == "webp"

    page.fill("#animation-frames", "0")
    page.click("#sweep-play")
    expect(page.locator("#animation-status")).to_contain_text("Frames must be a whole number")
    assert page.get_attribute("#animation-view", "src") is None
    expect(page.locator("#animation-download")).to_be_hidden()
    assert problems == [], problems
    page.close()
