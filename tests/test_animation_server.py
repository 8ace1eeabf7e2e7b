"""POST /render/animation against a real server process: a client that disconnects stops the frames.

Against `shaded serve`: a long animation is sent on a raw socket, closed once a few of its frames
have rendered; /metrics then shows the frames stopped well short of the animation's length (the
frame drawing at the close is the last), the rest counted dropped for the gone client, and the
request as a 499.
"""
from __future__ import annotations

import time

import pytest

from support.hostile_server import hostile_server
from support.metrics_text import metric
from support.raw_http import open_post, scrape
from support.serving import wait_for

pytestmark = pytest.mark.gl

FRAMES = 200
# Tens of milliseconds a frame here (multisampled, shadow-mapped): the whole animation takes seconds.
SCENE = {"width": 160, "height": 160, "output": {"samples": 4}, "shadows": {"technique": "map"},
         "lights": [{"type": "point", "position": [3, 4, 3], "cast_shadows": True}],
         "objects": [{"shape": "sphere", "segments": 192, "rings": 96},
                     {"shape": "plane", "transform": {"translate": [0, -1, 0]}}]}
BODY = {"scene": SCENE, "frames": FRAMES, "format": "webp", "turntable": {"degrees": 360}}


def test_an_animation_whose_client_disconnects_stops_rendering_frames():
    # `shaded serve`, its render-cost limit raised for an animation of some seconds.
    with hostile_server(SHADED_MAX_RENDER_COST_S="200") as srv:
        url = srv.url
        text = scrape(url)
        renders0 = metric(text, "shaded_renders_total")
        gone0 = metric(text, "shaded_renders_dropped_total", reason="client_gone")
        t0 = time.monotonic()
        s = open_post(url, "/render/animation", BODY)
        wait_for(lambda: metric(scrape(url), "shaded_renders_total") >= renders0 + 5, "the first frames",
                 limit=60)
        started = time.monotonic()
        at_close = metric(scrape(url), "shaded_renders_total") - renders0
        s.close()
        # The frames stop: the count stays put for a second (several frames' time) and is far short of N.
        def settled():
            a = metric(scrape(url), "shaded_renders_total")
            time.sleep(1.0)
            return a if metric(scrape(url), "shaded_renders_total") == a else None
        rendered = wait_for(settled, "the frames to stop", limit=60) - renders0
        per_frame_s = (started - t0) / 5
        assert rendered <= at_close + 3, (at_close, rendered)
        assert rendered < FRAMES / 4, f"{rendered} of {FRAMES} frames rendered ({per_frame_s * 1e3:.0f} ms a frame)"
        text = wait_for(lambda: (lambda m: m if metric(m, "shaded_http_requests_total", route="/render/animation",
                                                       status="499") >= 1 else None)(scrape(url)),
                        "the 499 to be counted")
        # Every frame not rendered is counted dropped for the gone client.
        assert metric(text, "shaded_renders_dropped_total", reason="client_gone") == gone0 + FRAMES - rendered
