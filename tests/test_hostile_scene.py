"""The scene model's budgets under attack, against a real `shaded serve` process (one worker).

Each attack of `hostile_inputs.scene_attacks()` is thrown once while the
server's memory and /healthz are watched (tests/support/hostile_server.py): an
over-limit body is answered with its 422 within a second and less than
150 MB of growth; a legal one within the bounds it states. A second test per
attack bounds the worst /healthz answer meanwhile (tests/support/hostile_server.py:
the refusing bound, or the working one for an attack the server renders):
validation runs off the event loop (the HTTP layer's work), so that bound holds
for an attack only once the server validates it there.

The measured table is written to docs/results/hostile-scene.json (the
documentation's operations page shows it).
"""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from support.hostile_inputs import scene_attacks
from support.hostile_server import hostile_server, measure, post

pytestmark = [pytest.mark.gl, pytest.mark.hostile]

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results" / "hostile-scene.json"
ATTACKS = scene_attacks()
# A 422 of bounded size: at most 20 errors of bounded text, never the body echoed back.
MAX_ANSWER_BYTES = 64 * 1024
SMALL = json.dumps({"width": 8, "height": 8, "objects": [{"shape": "box"}]})


@pytest.fixture(scope="module")
def measured():
    env = {k: v for a in ATTACKS if a.env for k, v in a.env.items()}
    out, rows = {}, []
    with hostile_server(**env) as srv:
        for attack in ATTACKS:
            body = attack.body()
            m = measure(srv, lambda: post(srv.url + "/render", body, timeout=300),
                        healthz="working" if attack.status == 200 else "refusing")
            del body
            after = post(srv.url + "/render", SMALL, timeout=60)
            out[attack.name] = (m, after.status)
            rows.append({**m.row(attack.name), "answer_bytes": len(m.result.body),
                         "bound_s": attack.max_seconds, "bound_mb": attack.max_growth_mb})
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps({
        "server": "shaded serve, one worker, default settings" + "".join(f", {k}={v}" for k, v in env.items()),
        "bounds": "status and message as stated; seconds < bound_s; rss_growth_mb < bound_mb; "
                  "worst_healthz_ms < healthz_bound_ms",
        "results": rows}, indent=1) + "\n")
    return out


@pytest.mark.parametrize("attack", ATTACKS, ids=[a.name for a in ATTACKS])
def test_the_attack_is_answered_within_its_bounds(measured, attack):
    m, after = measured[attack.name]
    answer = m.result
    assert answer.status == attack.status, answer.body[:500]
    if attack.status == 422:
        detail = answer.json()["detail"]
        assert any(f in e["msg"] for e in detail for f in attack.message), detail
        assert any(tuple(e["loc"])[:len(attack.loc)] == attack.loc for e in detail), detail
        assert len(answer.body) < MAX_ANSWER_BYTES
    assert m.seconds < attack.max_seconds, m.row(attack.name)
    assert m.rss_growth_mb < attack.max_growth_mb, m.row(attack.name)
    assert after == 200, "the server stopped rendering after the attack"


@pytest.mark.parametrize("attack", ATTACKS, ids=[a.name for a in ATTACKS])
def test_healthz_answers_while_the_attack_is_validated(measured, attack):
    m, _ = measured[attack.name]
    assert not m.healthz_errors and m.healthz_count > 0, m.healthz_errors
    assert m.healthz_within_bound, m.row(attack.name)
