"""The cost-curve benchmark's quick sweep: every axis gets its table, its plot and a finite fitted exponent."""
from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from support.serving import ROOT

pytestmark = pytest.mark.gl

AXES = ("objects", "triangles", "pixels", "lights", "shadow-lights")


def test_quick_sweep_writes_every_axis(tmp_path):
    out = tmp_path / "curves"
    r = subprocess.run([sys.executable, "-m", "bench.curves.run", "--quick", "--out", str(out)], cwd=ROOT,
                       capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr[-3000:]
    summary = json.loads((out / "curves.json").read_text(encoding="utf-8"))
    assert set(summary["axes"]) == set(AXES)
    for name in AXES:
        table = (out / f"{name}.md").read_text(encoding="utf-8")
        assert table.count("\n| ") >= 3, f"{name}.md has no table of its points"
        png = (out / f"{name}.png").read_bytes()
        assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 10_000, f"{name}.png is not a plot"
        axis = summary["axes"][name]
        curves = list(axis["series"].values()) + ([axis["floor"]] if axis["floor"] else [])
        for c in curves:
            assert len(c["x"]) == 3 and all(ms > 0 for ms in c["ms"])
            assert math.isfinite(c["fit"]["exponent"]), f"{name}: the fitted exponent is not finite"
            assert f"x<sup>{c['fit']['exponent']:.2f}</sup>" in table
    # The floor loop draws the objects, triangles and pixels scenes; the shadow axis has one curve per type.
    assert all(summary["axes"][a]["floor"] for a in ("objects", "triangles", "pixels"))
    assert set(summary["axes"]["shadow-lights"]["series"]) == {"spot", "point", "directional"}
