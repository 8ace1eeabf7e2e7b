"""`shaded report --quick`: the convergence study runs and converges as theory says."""
from __future__ import annotations

import csv
import re

import pytest

from app.cli import main

pytestmark = pytest.mark.gl


def test_report_quick_tessellation_slope(tmp_path, capsys):
    assert main(["report", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    slopes = {m.group(1): float(m.group(2))
              for m in re.finditer(r"(sphere_\w+) / segments: ([-+]\d+\.\d+)", out)}
    assert set(slopes) == {"sphere_directional", "sphere_point", "sphere_spot"}, out
    for name, slope in slopes.items():
        assert -2.5 <= slope <= -1.5, (name, slope)
    for table in ("sphere_directional", "mesh_low_poly", "| setting | median ms | RMSE | PSNR dB | max | > 1/255 |"):
        assert table in out
    rows = list(csv.DictReader(open(tmp_path / "report.csv")))
    assert {r["scene"] for r in rows} >= {"sphere_directional", "sphere_point", "sphere_spot", "mesh_low_poly"}
    # the mesh's shading modes are each exact definitions: the GPU matches them to 8-bit rounding
    mesh = [r for r in rows if r["scene"] == "mesh_low_poly"]
    assert len(mesh) == 3 and all(float(r["max"]) <= 2 / 255 for r in mesh)
    seg = [float(r["rmse"]) for r in rows if r["scene"] == "sphere_directional" and r["knob"] == "segments"]
    assert seg == sorted(seg, reverse=True)
    assert (tmp_path / "report.png").stat().st_size > 10_000


def test_report_quick_shadow_texture_and_bump_scenes_run(tmp_path, capsys):
    assert main(["report", "--quick", "--out", str(tmp_path),
                 "--scenes", "shadows_on_plane", "textured_plane", "bump_mapped_sphere"]) == 0
    out = capsys.readouterr().out
    assert "skipped" not in out, out
    rows = list(csv.DictReader(open(tmp_path / "report.csv")))
    assert {r["scene"] for r in rows} == {"shadows_on_plane", "textured_plane", "bump_mapped_sphere"}

    def series(scene, knob, key):
        return [float(r[key]) for r in rows if r["scene"] == scene and r["knob"] == knob]

    # A finer shadow buffer puts fewer pixels on the wrong side of the shadow's edge; planar is exact.
    for filt in ("hard", "pcf"):
        wrong = series("shadows_on_plane", f"map_size ({filt})", "shadow_state_wrong")
        # Two fixed sizes, then the automatic one (which must do no worse than the coarser fixed size).
        assert len(wrong) == 3 and wrong[1] < wrong[0] / 1.5 and wrong[2] <= wrong[0], wrong
    assert series("shadows_on_plane", "technique", "shadow_state_wrong") == [0.0]
    tex = series("textured_plane", "texture resolution", "rmse")
    assert len(tex) == 2 and tex[1] < tex[0], tex
    bump = series("bump_mapped_sphere", "bump resolution", "rmse")
    assert len(bump) == 2 and bump[1] < bump[0] / 2, bump
    assert re.search(r"shadows_on_plane / map_size \(hard\) \(lit/shadowed state wrong\): [-+]\d", out), out
