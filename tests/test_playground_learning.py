"""The playground as a place to learn, in Chromium against a real server: frames while a slider or
the image is dragged, shadows that can be found, errors in plain words, presets that show what they
describe, and a layout that keeps the image in view on a desktop and on a phone. Every page runs
under the service's content policy, and a violation fails the test. Screenshots go to test-artifacts/."""
from __future__ import annotations

import json

import pytest
from playwright.sync_api import expect

from support.playground_page import (ARTIFACTS, browser, image_pixels, open_playground, open_section, renders, server,
                             wait_next_render)  # noqa: F401 (browser, server: fixtures)

pytestmark = [pytest.mark.gl, pytest.mark.browser]

DESKTOP = {"width": 1440, "height": 900}
PHONE = {"width": 390, "height": 844}
# The first scene's size (static/main.js), and its previews' while dragging: a quarter of the pixels.
FULL = 640
PREVIEW = FULL // 2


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
    previews = [s for s in during if s["w"] == PREVIEW]
    assert len({s["h"] for s in previews}) >= 5, during
    assert shown[-1]["w"] == FULL and page.get_attribute("#view", "data-state") == "ok"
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
    assert len({s["h"] for s in during if s["w"] == PREVIEW}) >= 4, during
    assert shown[-1]["w"] == FULL
    assert problems == [], problems
    page.close()


def darker(a: list[int], b: list[int], by: int = 40) -> int:
    """Pixels of RGBA bytes `b` darker than in `a` by more than `by` (summed over r, g, b)."""
    return sum(1 for i in range(0, len(a), 4) if (a[i] + a[i + 1] + a[i + 2]) - (b[i] + b[i + 1] + b[i + 2]) > by)


def sent(page) -> dict:
    return json.loads(page.input_value("#json"))


def test_shadows_can_be_found(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    plain = image_pixels(page)
    switch = page.locator("#shadows-on")
    notes = page.locator("#shadow-notes")
    # The default scene: the technique is set, no light casts, and the group near the top says so.
    expect(switch).not_to_be_checked()
    expect(notes).to_contain_text("No light casts shadows")

    # "Shadows on" makes the light cast: a shadow on the default floor.
    n = renders(page)
    switch.check()
    wait_next_render(page, n)
    assert sent(page)["lights"][0]["cast_shadows"] is True
    expect(page.locator("#shadows-cast")).to_have_text("Cast by Light 1 (point).")
    expect(notes).to_be_empty()
    assert darker(plain, image_pixels(page)) > 3000

    # planar: with no plane given, the receiver is the scene's ground (the floor at y = −1), as the
    # service chooses it: a shadow shows at once, and the group says where it falls.
    n = renders(page)
    page.select_option("#c-shadows-technique", "planar")
    wait_next_render(page, n)
    assert "plane" not in sent(page).get("shadows", {})
    expect(notes.locator(".note-info")).to_contain_text("Object 2 (plane) at y = −1")
    expect(notes.locator(".note-warn")).to_have_count(0)
    assert darker(plain, image_pixels(page)) > 3000
    # Under planar the shadow buffer's controls are off, the plane's on.
    for box in ("#c-shadows-map_size", "#c-shadows-filter", "#c-shadows-pcf_radius", "#c-shadows-bias"):
        assert page.is_disabled(box), box
    expect(page.locator('[data-path="shadows.map_size"] .why')).to_have_text("Off: used by technique map (the shadow buffer) only.")
    assert page.is_enabled("#c-shadows-plane-point-1")
    # A plane the request names where no surface lies: the page says so and offers the floor.
    n = renders(page)
    page.fill("#c-shadows-plane-point-1", "0.5")
    page.press("#c-shadows-plane-point-1", "Tab")
    wait_next_render(page, n)
    warn = notes.locator(".note-warn")
    expect(warn).to_contain_text("receiver plane y = 0.5")
    expect(warn).to_contain_text("Object 2 (plane) is at y = −1")
    assert darker(plain, image_pixels(page)) < 50  # indeed no shadow
    shot(page, "shadows-planar-warning")
    n = renders(page)
    warn.get_by_role("button", name="Put the receiver plane on Object 2 (y = −1)").click()
    wait_next_render(page, n)
    assert sent(page)["shadows"]["plane"] == {"point": [0, -1, 0], "normal": [0, 1, 0]}
    expect(warn).to_have_count(0)
    assert darker(plain, image_pixels(page)) > 3000

    # Back to the shadow buffer: the plane's boxes are off again.
    page.select_option("#c-shadows-technique", "map")
    assert page.is_disabled("#c-shadows-plane-point-1") and page.is_enabled("#c-shadows-map_size")
    # Off again: no light casts.
    n = renders(page)
    switch.uncheck()
    wait_next_render(page, n)
    assert "cast_shadows" not in sent(page)["lights"][0]
    assert darker(plain, image_pixels(page)) < 50
    assert problems == [], problems
    page.close()


def test_a_wide_spot_cutoff_changes_the_default_view(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    open_section(page, "lights.0")
    n = renders(page)
    page.select_option("#c-lights-0-type", "spot")
    wait_next_render(page, n)
    light = sent(page)["lights"][0]
    # The spot keeps the light's place and aims at the floor under the camera's target.
    assert light["type"] == "spot" and light["position"] == [3, 4, 3] and light["direction"] == [-3, -5, -3]
    images = {}
    for cutoff in (30, 45, 60):
        n = renders(page)
        page.fill("#c-lights-0-cutoff", str(cutoff))
        wait_next_render(page, n)
        images[cutoff] = image_pixels(page)
        # The cone's outline is drawn at every cutoff (it once vanished from 60° on), and never filled.
        cone = page.locator('#overlay g[data-light="0"] polygon.cone')
        expect(cone).to_have_count(1)
        assert cone.evaluate("(p) => getComputedStyle(p).fill") == "none"
    # Each wider cone lights more of the floor in view.
    assert darker(images[45], images[30]) > 3000 and darker(images[60], images[45]) > 800, \
        (darker(images[45], images[30]), darker(images[60], images[45]))
    expect(page.locator('[data-path="lights.0.cutoff"] .hint')).to_contain_text("half-angle")
    shot(page, "spot-cutoff-60")
    assert problems == [], problems
    page.close()


def in_viewport(page, selector: str) -> bool:
    box = page.locator(selector).bounding_box()
    size = page.viewport_size
    return box is not None and box["y"] >= 0 and box["y"] + box["height"] <= size["height"] and box["x"] >= 0


def test_errors_in_plain_words(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP, expected={("/render", "422"), ("/render/compare", "422")})

    # A word in a number's box: the control says what it takes, in its own name.
    page.fill("#c-objects-0-material-diffuse", "abc")
    err = page.locator('[data-err-for="objects.0.material.diffuse"]')
    expect(err).to_have_text("k_d (diffuse): expected a number ≥ 0, or three numbers r, g, b; got 'abc'", timeout=30000)
    summary = page.locator("#general-error")
    expect(summary).to_have_text("Object 1 (sphere) › Material › k_d (diffuse): expected a number ≥ 0, or three numbers "
                                  "r, g, b; got 'abc'")
    assert in_viewport(page, "#general-error")  # beside the image, where the eye is
    assert page.get_attribute("#c-objects-0-material-diffuse", "aria-invalid") == "true"
    for text in (err.inner_text(), summary.inner_text(), page.inner_text("#status")):
        assert "function-" not in text and "constrained-" not in text and "Input should" not in text, text
    n = renders(page)
    page.fill("#c-objects-0-material-diffuse", "0.5")
    wait_next_render(page, n)
    expect(err).to_be_hidden()
    expect(summary).to_be_hidden()

    # A typo in a sweep path: which name is unknown, and what was probably meant.
    page.fill("#sweep-path", "objects.0.material.difuse")
    page.fill("#sweep-values", "0, 0.5")
    page.click("#strip-run")
    status = page.locator("#strip-status")
    expect(status).to_have_text("The sweep path objects.0.material.difuse names no field: “difuse” is not a field of "
                                "objects.0.material (did you mean “diffuse”?).", timeout=30000)
    expect(page.locator("#strip figure")).to_have_count(0)
    page.fill("#sweep-path", "objects.5.material.diffuse")
    page.click("#strip-run")
    expect(status).to_have_text("objects.5 does not exist: the scene's objects are numbered 0 to 1.")
    # A value the field does not take: said under that image, the others shown.
    page.fill("#sweep-path", "objects.0.material.diffuse")
    page.fill("#sweep-values", "0.2, abc")
    page.click("#strip-run")
    expect(page.locator("#strip img")).to_have_count(1, timeout=30000)
    expect(page.locator("#strip figure").nth(1).locator(".err")).to_have_text(
        "k_d = abc: expected a number ≥ 0, or three numbers r, g, b; got 'abc'")
    assert "{" not in page.inner_text("#strip")  # no raw JSON anywhere

    # Compare on a scene too big for the reference: said in the compare panel, in view, with the
    # size that fits; the main image, which rendered, stays as it is.
    n = renders(page)
    page.select_option("#preset", "still-life")
    wait_next_render(page, n)
    page.click("#compare-run")
    cstatus = page.locator("#compare-status")
    expect(cstatus).to_contain_text("Too big for the exact reference", timeout=30000)
    expect(cstatus).to_contain_text("640 × 420 pixels × 4 rays per pixel = 1075200")
    assert in_viewport(page, "#compare-status")
    assert page.get_attribute("#view", "data-state") == "ok"
    expect(page.locator('[data-err-for="width"]')).to_be_hidden()
    shrink = page.locator("#compare-shrink")
    w, h = (int(x) for x in shrink.inner_text().split("(")[1].rstrip(")").split(" × "))
    assert w * h * 4 <= 1_048_576 and w >= 600 and abs(w / h - 640 / 420) < 0.01
    shot(page, "compare-too-big")
    assert problems == [], problems
    page.close()


# The value labels each preset writes under (and beside) its image, left to right and top to bottom.
LABELLED = {
    "diffuse-coefficients": ([f"k_d = {v}" for v in ("0", "0.2", "0.4", "0.6", "0.8", "1")], []),
    "ambient-coefficients": ([f"k_a = {v}" for v in ("0", "0.1", "0.3", "0.5", "0.7")], []),
    "specular-coefficients": ([f"exponent {v}" for v in (3, 6, 9, 25, 200)], ["k_s = 0.25", "k_s = 0.5", "k_s = 0.75"]),
    "ambient-vs-diffuse": (["k_a = 1, k_d = 0", "k_a = 0, k_d = 1", "k_a = 0.5, k_d = 0.8"], []),
    "flat-gouraud-phong": (["flat", "gouraud", "phong"], []),
    "phong-vs-blinn": (["exponent 10", "exponent 40", "exponent 160"], []),
    "texture-tiling": (["repeat 1", "repeat 0.5", "repeat 2"], []),
    "bump-mapping": (["smooth", "value-noise height", "dimple image, repeated"], []),
}


def label_texts(page, side: str) -> list[tuple[str, float]]:
    """(text, centre as a fraction of the image's width or height) of each label on one side."""
    return page.evaluate("""(side) => {
        const img = document.getElementById('view').getBoundingClientRect();
        return [...document.querySelectorAll(`#labels-${side} span`)].map((s) => {
            const r = s.getBoundingClientRect();
            return [s.textContent, side === 'below' ? (r.left + r.width / 2 - img.left) / img.width
                                                     : (r.top + r.height / 2 - img.top) / img.height];
        });
    }""", side)


def choose_preset(page, name: str) -> None:
    n = renders(page)
    page.select_option("#preset", name)
    wait_next_render(page, n)


def test_presets_show_what_they_describe(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    listed = {p["name"]: p for p in page.evaluate("fetch('/presets').then((r) => r.json())")}
    for name, (below, beside) in LABELLED.items():
        choose_preset(page, name)
        expect(page.locator("#lesson-title")).to_have_text(listed[name]["title"])
        expect(page.locator("#preset-description")).to_have_text(listed[name]["description"])
        got = label_texts(page, "below")
        assert [t for t, _ in got] == below, (name, got)
        assert [t for t, _ in label_texts(page, "beside")] == beside, name
        # Each label sits under its object: the objects of these figures are spaced evenly.
        at = [x for _, x in got]
        gaps = [b - a for a, b in zip(at, at[1:])]
        assert all(abs(g - gaps[0]) < 0.01 for g in gaps) and 0 < at[0] < at[-1] < 1, (name, at)
        shot(page, f"preset-{name}")

    # The labels follow the scene: a new k_d for the third sphere relabels it.
    choose_preset(page, "diffuse-coefficients")
    open_section(page, "objects.2")
    open_section(page, "objects.2.material")
    n = renders(page)
    page.fill("#c-objects-2-material-diffuse", "0.45")
    wait_next_render(page, n)
    assert label_texts(page, "below")[2][0] == "k_d = 0.45"

    # A comparison preset shows both states at once, side by side, each labelled.
    choose_preset(page, "phong-vs-blinn")
    expect(page.locator("#strip img")).to_have_count(2, timeout=60000)
    choose_preset(page, "planar-vs-shadow-map")
    expect(page.locator("#strip img")).to_have_count(2, timeout=60000)
    expect(page.locator("#strip figcaption")).to_have_text(["shadows = planar", "shadows = map"])
    # Beside the image, both in view with it: one above the other in the column next to it.
    view = box_of(page, "#view")
    boxes = [page.locator("#strip img").nth(i).bounding_box() for i in range(2)]
    assert all(b["x"] >= view["x"] + view["width"] and b["x"] + b["width"] <= DESKTOP["width"] for b in boxes), boxes
    assert boxes[1]["y"] >= boxes[0]["y"] + boxes[0]["height"], boxes
    assert page.input_value("#sweep-path") == "shadows.technique" and page.input_value("#sweep-values") == "planar, map"
    page.locator("#strip-panel").screenshot(path=str(ARTIFACTS / "preset-planar-vs-shadow-map-strip.png"))
    # A preset without a sweep puts the sweep fields back and clears the strip.
    choose_preset(page, "spotlight-cone")
    assert page.input_value("#sweep-path") == "shading" and page.input_value("#sweep-values") == "flat, gouraud, phong"
    expect(page.locator("#strip figure")).to_have_count(0)
    expect(page.locator("#labels-below")).to_be_hidden()
    assert problems == [], problems
    page.close()


def box_of(page, selector: str) -> dict:
    return page.locator(selector).bounding_box()


def test_a_phone_keeps_the_image_in_view_while_editing(server, browser):
    page, problems = open_playground(browser, server, **PHONE, expected={("/render", "422")})
    view = box_of(page, "#view")
    assert view["y"] < 120 and view["y"] + view["height"] < 0.6 * PHONE["height"], view  # the image comes first
    shot(page, "phone-start")
    # Scroll down to the material's sliders and drag one: the image stays pinned on screen, and the
    # slider is not hidden under it.
    n = renders(page)
    drag_slider(page, "#c-objects-0-material-diffuse-range", 0.6, steps=12)
    wait_next_render(page, n)
    assert page.evaluate("scrollY") > 500
    view, slider = box_of(page, "#view"), box_of(page, "#c-objects-0-material-diffuse-range")
    assert view["y"] >= 0 and view["y"] + view["height"] <= PHONE["height"], view
    assert slider["y"] > view["y"] + view["height"] and slider["y"] + slider["height"] <= PHONE["height"], (view, slider)
    assert slider["width"] >= 200, slider  # usable on a phone
    shot(page, "phone-editing")
    # Typing a bad value: the message shows under the pinned image too.
    page.fill("#c-objects-0-material-shininess", "-1")
    expect(page.locator("#general-error")).to_contain_text("Shininess k: expected a number ≥ 0; got -1", timeout=30000)
    assert in_viewport(page, "#general-error") and in_viewport(page, "#view")
    page.fill("#c-objects-0-material-shininess", "32")
    # A wide preset fits the phone's width.
    choose_preset(page, "specular-coefficients")
    view = box_of(page, "#view")
    assert view["x"] >= 0 and view["x"] + view["width"] + box_of(page, "#labels-beside")["width"] <= PHONE["width"], view
    assert abs(view["width"] / view["height"] - 800 / 490) < 0.02
    shot(page, "phone-preset", full_page=False)
    assert problems == [], problems
    page.close()


def test_a_desktop_gives_the_image_the_space_and_keeps_the_controls(server, browser):
    page, problems = open_playground(browser, server, **DESKTOP)
    view = box_of(page, "#view")
    # The image at its own size (at least 640 px) at the top of its column, the lesson beside it;
    # diagnostics folded.
    assert view["width"] == FULL and view["height"] == FULL and view["y"] < 80, view
    assert box_of(page, "#lesson")["x"] > view["x"] + view["width"]
    expect(page.locator("#diagnostics")).not_to_have_attribute("open", "")
    shot(page, "desktop-start")
    # The strip and compare below: scrolling down to them keeps the controls in view.
    page.click("#strip-run")
    expect(page.locator("#strip img")).to_have_count(3, timeout=60000)
    page.click("#compare-run")
    expect(page.locator("#compare")).to_have_attribute("data-state", "ok", timeout=120000)
    page.locator("#compare-exact").scroll_into_view_if_needed()
    assert page.evaluate("scrollY") > 300
    controls = box_of(page, "#controls")
    assert controls["y"] <= 1 and controls["y"] + controls["height"] >= DESKTOP["height"] - 2, controls
    assert in_viewport(page, "#view"), box_of(page, "#view")      # the image too, pinned beside them
    # ... and usable there: a change marks the strip and compare as out of date.
    n = renders(page)
    page.fill("#c-objects-0-material-shininess", "8")
    wait_next_render(page, n)
    expect(page.locator("#strip-panel")).to_have_class("stale")
    expect(page.locator("#compare-panel")).to_have_class("stale")
    shot(page, "desktop-compare")
    assert problems == [], problems
    page.close()
