"""/docs and /redoc offline: Debian's Chromium, allowed to reach the server and nothing else.

Every request to another origin is aborted and recorded; the pages must list every operation
of the served OpenAPI document all the same, and must not have tried to fetch anything else.
"""
from __future__ import annotations

import json
import re
import subprocess
import urllib.request
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

from support.serving import ROOT, uvicorn_server

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run"]
ARTIFACTS = ROOT / "test-artifacts"
# Named by the issue that made these pages work offline; the rest come from the schema itself.
MUST_LIST = {("POST", "/render"), ("POST", "/render/compare"), ("GET", "/healthz"), ("GET", "/readyz")}

pytestmark = [pytest.mark.gl, pytest.mark.browser]


@pytest.fixture(scope="module")
def server():
    with uvicorn_server(stdout=subprocess.DEVNULL) as url:
        yield url


@pytest.fixture(scope="module")
def operations(server) -> set[tuple[str, str]]:
    with urllib.request.urlopen(server + "/openapi.json", timeout=10) as r:
        paths = json.load(r)["paths"]
    ops = {(method.upper(), path) for path, item in paths.items() for method in item}
    assert MUST_LIST <= ops
    return ops


@pytest.fixture(scope="module")
def browser():
    assert Path(CHROMIUM).exists(), f"{CHROMIUM} is missing: `make test` installs it (apt-get install chromium)"
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        yield b
        b.close()


def offline_page(browser, server):
    """A page whose requests to any origin but the server's are aborted; returns (page, blocked, errors)."""
    page = browser.new_page(viewport={"width": 1280, "height": 1600})
    blocked: list[str] = []
    errors: list[str] = []

    def route(r):
        if r.request.url.startswith(server + "/"):
            r.continue_()
        else:
            blocked.append(r.request.url)
            r.abort()

    page.route("**/*", route)
    page.on("pageerror", lambda e: errors.append(str(e)))
    # The pages' policy refuses what would leave the origin; the one refusal expected is the
    # vendor logo in ReDoc's footer. Any other (a script, a style, a worker) would break the page.
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" and "Content Security Policy" in m.text
            and not re.search(r"Loading the image '[^']*/logo-mini\.svg'", m.text) else None)
    return page, blocked, errors


def test_swagger_ui_lists_every_operation_offline(server, browser, operations):
    page, blocked, errors = offline_page(browser, server)
    page.goto(server + "/docs")
    page.wait_for_selector(".opblock", timeout=30000)
    shown = set()
    for block in page.query_selector_all(".opblock"):
        method = block.query_selector(".opblock-summary-method").inner_text().strip().upper()
        path = block.query_selector(".opblock-summary-path").get_attribute("data-path")
        shown.add((method, path))
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "api-docs-swagger.png"), full_page=True)
    assert shown == operations
    # The Scene schema and its parts are shown too, not only the paths.
    assert page.locator("section.models").count() == 1
    assert "Scene" in page.locator("section.models").inner_text()
    assert blocked == [] and errors == []
    page.close()


def test_redoc_lists_every_operation_offline(server, browser, operations):
    page, blocked, errors = offline_page(browser, server)
    page.goto(server + "/redoc")
    page.wait_for_selector("[data-section-id^='tag/'], [data-section-id^='operation/']", timeout=30000)
    text = page.inner_text("body")
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "api-docs-redoc.png"))
    # ReDoc prints each operation's method and path in its request panel.
    for method, path in operations:
        assert re.search(rf"{method.lower()}\s*{re.escape(path)}(\s|$)", text, re.I | re.M), (method, path)
    assert blocked == [] and errors == []
    page.close()


def test_docs_pages_name_no_other_origin(server):
    for page in ("/docs", "/redoc"):
        with urllib.request.urlopen(server + page, timeout=10) as r:
            html = r.read().decode()
        assert not re.search(r"(src|href)=\"(https?:)?//", html), page
        for asset in re.findall(r"(?:src|href)=\"(/[^\"]+)\"", html):
            with urllib.request.urlopen(server + asset, timeout=10) as a:
                assert a.status == 200 and len(a.read()) > 0, asset
