"""The playground's browser tests share these: Debian's Chromium through Playwright, a page whose
console errors and content-policy violations are collected, and readers of what the page shows."""
from __future__ import annotations

import contextlib
import re
import subprocess
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

from support.serving import ROOT, uvicorn_server

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run"]
ARTIFACTS = ROOT / "test-artifacts"


@contextlib.contextmanager
def playground_server():
    with uvicorn_server(stdout=subprocess.DEVNULL) as url:
        yield url


@contextlib.contextmanager
def chromium():
    assert Path(CHROMIUM).exists(), f"{CHROMIUM} is missing: `make test` installs it (apt-get install chromium)"
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        try:
            yield b
        finally:
            b.close()



# The fixtures both playground test files use (imported there by name): one server and one
# browser per test module.
@pytest.fixture(scope="module")
def server():
    with playground_server() as url:
        yield url


@pytest.fixture(scope="module")
def browser():
    with chromium() as b:
        yield b

class Problems(list):
    """Console errors, page errors and content-policy violations of one page. A 422 the test
    provokes on purpose is expected: name its path in `expected`."""

    def __init__(self, page, server: str, expected: set[tuple[str, str]] = frozenset()):
        super().__init__()
        self.expected = set(expected)

        def on_console(m):
            status = re.search(r"status of (\d+)", m.text)
            path = m.location.get("url", "").removeprefix(server)
            if m.type == "error" and not (status and (path, status.group(1)) in self.expected):
                self.append(f"{m.text} ({path})")
        page.on("console", on_console)
        page.on("pageerror", lambda e: self.append(str(e)))


def open_playground(browser, server: str, *, width=1440, height=900, expected=frozenset(), url=None):
    """A page at `/` with its first image shown; returns (page, problems). The page runs under the
    content policy the service sends with it (app/routes/playground.py: no inline script, handler
    or style attribute); a violation is a problem."""
    page = browser.new_page(viewport={"width": width, "height": height})
    problems = Problems(page, server, expected)
    page.add_init_script("""document.addEventListener('securitypolicyviolation', (e) =>
        console.error('content policy violation: ' + e.violatedDirective + ' ' + e.blockedURI));""")
    page.goto(url or server + "/")
    page.wait_for_selector('#view[data-state="ok"]', timeout=60000)
    return page, problems


def image_pixels(page, selector: str = "#view") -> list[int]:
    """The shown image's RGBA bytes at its own size, read back through a canvas."""
    return page.evaluate("""(sel) => {
        const img = document.querySelector(sel);
        const c = document.createElement('canvas');
        c.width = img.naturalWidth; c.height = img.naturalHeight;
        const g = c.getContext('2d'); g.drawImage(img, 0, 0);
        return Array.from(g.getImageData(0, 0, c.width, c.height).data);
    }""", selector)


def renders(page) -> int:
    """Full-size frames shown so far (previews are not counted)."""
    return int(page.get_attribute("#view", "data-renders"))


def wait_next_render(page, before: int) -> None:
    """Until a full-size frame after the `before`-th is on screen."""
    page.wait_for_function(
        f"() => Number(document.getElementById('view').dataset.renders) > {before}"
        " && document.getElementById('view').dataset.state === 'ok'", timeout=60000)


def open_section(page, key: str) -> None:
    d = page.locator(f'details[data-key="{key}"]')
    if d.get_attribute("open") is None:
        d.locator(":scope > summary").click()
