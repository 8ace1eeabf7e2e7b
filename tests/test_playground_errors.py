"""The playground shows the service's own 422 words at the control the error's `loc` names, in Chromium
against a real server: a word typed into k_d, a typo in the sweep path, a scene too big for the exact
reference (said in the compare panel, with "Shrink to fit"). The server runs with a small reference ray
limit, so that the shrunk comparison is quick. Screenshots go to test-artifacts/."""
from __future__ import annotations

import os

import pytest
from playwright.sync_api import expect

from support.playground_page import ARTIFACTS, browser, open_playground, playground_server, renders, wait_next_render  # noqa: F401

pytestmark = [pytest.mark.gl, pytest.mark.browser]

MAX_RAYS = 40_000
INTERNALS = ("function-", "constrained-", "Input should", "model_type", "{", "[")


@pytest.fixture(scope="module")
def server():
    before = os.environ.get("SHADED_REFERENCE_MAX_RAYS")
    os.environ["SHADED_REFERENCE_MAX_RAYS"] = str(MAX_RAYS)     # the server process reads its settings at start
    try:
        with playground_server() as url:
            yield url
    finally:
        if before is None:
            del os.environ["SHADED_REFERENCE_MAX_RAYS"]
        else:
            os.environ["SHADED_REFERENCE_MAX_RAYS"] = before


def clean(text: str) -> None:
    assert text.strip(), "an empty message"
    for bad in INTERNALS:
        assert bad not in text, text


def test_a_word_in_k_d_is_said_at_k_d(server, browser):
    page, problems = open_playground(browser, server, expected={("/render", "422")})
    page.fill("#c-objects-0-material-diffuse", "abc")
    err = page.locator('[data-err-for="objects.0.material.diffuse"]')
    expect(err).to_have_text("k_d (diffuse): expected a number ≥ 0, or three numbers r, g, b; got 'abc'", timeout=30000)
    clean(err.inner_text())
    clean(page.inner_text("#general-error"))
    assert page.get_attribute("#c-objects-0-material-diffuse", "aria-invalid") == "true"
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "errors-k_d-abc.png"))
    assert problems == [], problems
    page.close()


def test_a_sweep_value_the_field_does_not_take_reads_as_a_sentence(server, browser):
    # (A sweep path that names no field: tests/test_playground_learning.py.)
    page, problems = open_playground(browser, server, expected={("/render", "422")})
    status = page.locator("#strip-status")
    # A value the field does not take: the service's words under that image.
    page.fill("#sweep-path", "width")
    page.fill("#sweep-values", "64, abc")
    page.click("#strip-run")
    expect(page.locator("#strip img")).to_have_count(1, timeout=30000)
    line = page.locator("#strip figure").nth(1).locator(".err")
    expect(line).to_contain_text("expected an integer from 1 to")
    clean(page.inner_text("#strip"))
    clean(status.inner_text())
    assert problems == [], problems
    page.close()


def test_compare_past_the_reference_limit_says_so_in_its_panel_and_shrinks_to_fit(server, browser):
    page, problems = open_playground(browser, server, expected={("/render/compare", "422")})
    n = renders(page)
    page.select_option("#preset", "still-life")
    wait_next_render(page, n)
    w, h = int(page.input_value("#c-width")), int(page.input_value("#c-height"))
    page.click("#compare-run")
    cstatus = page.locator("#compare-status")
    expect(cstatus).to_contain_text("Too big for the exact reference: the reference renderer traces at most "
                                    f"{MAX_RAYS} rays; this scene needs {w} × {h} pixels", timeout=30000)
    expect(cstatus).to_contain_text("over the limit")
    clean(cstatus.inner_text())
    # In the compare panel, not under Width; the main image, which rendered, is not dimmed.
    assert page.get_attribute("#view", "data-state") == "ok"
    expect(page.locator('[data-err-for="width"]')).to_be_hidden()
    box, view = page.locator("#compare-status").bounding_box(), page.viewport_size
    assert box is not None and 0 <= box["y"] <= view["height"]
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / "compare-too-big.png"))

    shrink = page.locator("#compare-shrink")
    fit_w, fit_h = (int(x) for x in shrink.inner_text().split("(")[1].rstrip(")").split(" × "))
    n = renders(page)
    shrink.click()
    # The scene itself takes the size that fits: its controls, the main image and the comparison.
    expect(cstatus).to_contain_text(f"Compared at {fit_w} × {fit_h}.", timeout=120000)
    assert int(page.input_value("#c-width")) == fit_w and int(page.input_value("#c-height")) == fit_h
    wait_next_render(page, n)
    assert fit_w * fit_h * 4 <= MAX_RAYS and abs(fit_w / fit_h - w / h) < 0.03     # still life: 4 samples, 4 rays
    expect(page.locator("#compare .compare-strip:not(#compare-same) img")).to_have_count(3)
    page.screenshot(path=str(ARTIFACTS / "compare-shrunk.png"))
    assert problems == [], problems
    page.close()
