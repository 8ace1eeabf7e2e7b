"""Schema fuzzing: schemathesis drives the app in process from its own OpenAPI schema.

Every default check runs: no server error, status codes, content types,
headers and bodies conform to the schema, schema-invalid scenes are refused
and schema-valid ones accepted. Images are kept small through the settings
(a scene over them is a 422 that names the limit), so that 1,000 examples
stay quick on a small machine.
"""
from __future__ import annotations

import collections
import json

import pytest
import schemathesis
from hypothesis import HealthCheck, settings

from app.main import create_app
from app.settings import Settings
from renderer.limits import get_limits, set_limits

pytestmark = pytest.mark.gl

SMALL = Settings(max_width=32, max_height=32, max_pixels=32 * 32, max_segments=64, max_objects=4,
                 max_triangles_per_mesh=4096, max_triangles_per_scene=8192, max_mesh_bytes=256 * 1024,
                 max_texture_bytes=256 * 1024, max_texture_pixels=64 * 64, max_texture_side=64,
                 max_body_bytes=2 * 1024 * 1024, render_timeout_s=30,
                 # An animation of at most 4 frames: the coverage phase's boundary cases of its frames
                 # (up to the default 240, each rendered) took two and a half minutes.
                 max_animation_frames=4)

app = create_app(SMALL)
_limits_at_import = get_limits()
schema = schemathesis.openapi.from_asgi("/openapi.json", app, config=schemathesis.config.SchemathesisConfig.from_str(
    """
[checks]
# A scene's semantic constraints (a camera looking at its own position, a face
# indexing a vertex that does not exist, JPEG with alpha, sizes over this
# deployment's limits) cannot be written in JSON Schema: those are 422s that
# name the field, and acceptable for schema-valid data.
positive_data_acceptance.expected-statuses = ["2xx", "3xx", "422"]
"""))
# Loading the schema runs the app's start-up, which installs its (small, process-wide)
# limits: put the suite's back until this module's tests run.
set_limits(_limits_at_import)

_FUZZ = settings(max_examples=1000, deadline=None, derandomize=True, database=None,
                 suppress_health_check=list(HealthCheck))




@pytest.fixture(autouse=True, scope="module")
def small_limits():
    """The limits are process-wide: these tests use the small ones, and put the others back after."""
    before = get_limits()
    set_limits(SMALL.limits())
    yield
    set_limits(before)


SEEN: collections.Counter = collections.Counter()
WHY: collections.Counter = collections.Counter()


@schema.include(path="/render", method="POST").parametrize()
@_FUZZ
def test_render_conforms(case):
    if case.meta.generation.mode.value == "positive" and isinstance(case.body, dict):
        # Small images keep 1,000 renders quick; the schema's own default (512) is over this deployment's 32.
        case.body.setdefault("width", 16)
        case.body.setdefault("height", 12)
    response = case.call_and_validate()
    SEEN[(case.meta.generation.mode.value, response.status_code)] += 1
    if case.meta.generation.mode.value == "positive" and response.status_code == 422:
        for e in json.loads(response.content)["detail"]:
            WHY[(tuple(x for x in e["loc"] if not isinstance(x, int))[:4], e["msg"][:60])] += 1


def test_the_fuzzing_reached_the_renderer(capsys):
    """Run after test_render_conforms: at least 1,000 examples, and real renders among them."""
    with capsys.disabled():
        print(f"\n/render fuzzing: {sum(SEEN.values())} examples, (mode, status) → {dict(sorted(SEEN.items()))}")
        print("most common reasons schema-valid scenes were refused:")
        for (loc, msg), n in WHY.most_common(5):
            print(f"  {n:5d}  {'.'.join(map(str, loc))}: {msg}")
    assert sum(SEEN.values()) >= 1000
    assert SEEN[("positive", 200)] >= 50
    assert sum(n for (mode, status), n in SEEN.items() if mode == "negative") >= 100


@schema.exclude(path="/render", method="POST").parametrize()
@settings(max_examples=30, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
def test_other_operations_conform(case):
    case.call_and_validate()
