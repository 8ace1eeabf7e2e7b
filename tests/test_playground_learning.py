"""The playground as a place to learn, in Chromium against a real server: frames while a slider or
the image is dragged, shadows that can be found, errors in plain words, presets that show what they
describe, and a layout that keeps the image in view on a desktop and on a phone. Every page runs
under the service's content policy, and a violation fails the test. Screenshots go to test-artifacts/."""
from __future__ import annotations

import json

import pytest
from playwright.sync_api import expect

from playground_page import (ARTIFACTS, chromium, image_pixels, open_playground, open_section, playground_server,
                             renders, wait_next_render)

pytestmark = pytest.mark.browser

DESKTOP = {"width": 1440, "height": 900}
PHONE = {"width": 390, "height": 844}


@pytest.fixture(scope="module")
def server():
    with playground_server() as url:
        yield url


@pytest.fixture(scope="module")
def browser():
    with chromium() as b:
        yield b


def shot(page, name: str, **kw) -> None:
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / f"{name}.png"), **kw)


# Every frame the view shows: when, its own size, and a hash of its pixels; and the most /render
# requests the page ever had open at once.
WATCH = """() => {
    window.__shown = [];
    const v = document.getElementById('view');
    v.addEventListener('load', () => {
        const c = document.createElement('canvas'); c.width = v.naturalWidth; c.height = v.naturalHeight;
        const g = c.getContext('2d'); g.drawImage(v, 0, 0);
        const d = g.getImageData(0, 0, c.width, c.height).data;
        let h = 0; for (let i = 0; i < d.length; i += 3) h = (h * 31 + d[i]) | 0;
        window.__shown.push({ t: performance.now(), w: v.naturalWidth, h });
    });
}"""
COUNT_REQUESTS = """() => {
    window.__renderRequests = { open: 0, most: 0, sent: 0 };
    const plain = window.fetch.bind(window);
    window.fetch = async (url, opts) => {
        const mine = String(url) === '/render';
        const n = window.__renderRequests;
        if (mine) { n.open += 1; n.sent += 1; n.most = Math.max(n.most, n.open); }
        try { return await plain(url, opts); } finally { if (mine) n.open -= 1; }
    };
}"""


def drag_slider(page, selector: str, seconds: float, steps: int = 30) -> tuple[float, float]:
    """Press the slider's thumb at its left end and move it to the right end over `seconds`;
    returns the page's clock (ms) at the press and at the release."""
    slider = page.locator(selector)
    slider.scroll_into_view_if_needed()
    box = slider.bounding_box()
    y = box["y"] + box["height"] / 2
    page.mouse.move(box["x"] + 1, y)
    t_down = page.evaluate("performance.now()")
    page.mouse.down()
    for i in range(1, steps + 1):
        page.mouse.move(box["x"] + 1 + (box["width"] - 2) * i / steps, y)
        page.wait_for_timeout(seconds * 1000 / steps)
    t_up = page.evaluate("performance.now()")
    page.mouse.up()
    return t_down, t_up


def test_a_slider_drag_streams_frames(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    page.evaluate(COUNT_REQUESTS)
    page.evaluate(WATCH)
    n = renders(page)
    t_down, t_up = drag_slider(page, "#c-objects-0-material-diffuse-range", 1.5)
    wait_next_render(page, n)
    shown = page.evaluate("window.__shown")
    during = [s for s in shown if s["t"] <= t_up]
    # A stream of frames while the pointer is down, not one at the end.
    # A stream of frames while the pointer is down, not one at the end: previews with a quarter of
    # the pixels (a full frame may come between them where the drag paused); the last is full size.
    previews = [s for s in during if s["w"] == 192]
    assert len({s["h"] for s in previews}) >= 5, during
    assert shown[-1]["w"] == 384 and page.get_attribute("#view", "data-state") == "ok"
    assert json.loads(page.input_value("#json"))["objects"][0]["material"]["diffuse"] == 1
    # Never more than one render request open at once.
    counts = page.evaluate("window.__renderRequests")
    assert counts["most"] == 1 and counts["sent"] >= len(during), counts
    print(f"\nslider drag {t_up - t_down:.0f} ms: {len(during)} frames during it ({len(previews)} previews), "
          f"the first {during[0]['t'] - t_down:.0f} ms after the press; {counts['sent']} requests")
    assert problems == [], problems
    page.close()


def test_an_orbit_drag_streams_frames_then_the_full_image(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    page.evaluate(WATCH)
    box = page.locator("#stage").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    n = renders(page)
    page.mouse.move(x, y)
    t_down = page.evaluate("performance.now()")
    page.mouse.down()
    for i in range(1, 25):
        page.mouse.move(x + 6 * i, y + i)
        page.wait_for_timeout(50)
    t_up = page.evaluate("performance.now()")
    page.mouse.up()
    wait_next_render(page, n)
    shown = page.evaluate("window.__shown")
    during = [s for s in shown if t_down <= s["t"] <= t_up]
    assert len({s["h"] for s in during if s["w"] == 192}) >= 4, during
    assert shown[-1]["w"] == 384
    assert problems == [], problems
    page.close()
