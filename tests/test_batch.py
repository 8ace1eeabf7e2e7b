"""shaded batch (renderer/batch.py, app/batch_cli.py): 200 varied small scenes rendered on two
processes, killed partway and resumed, give the bytes and ETags POST /render gives and a manifest
with every scene once; shards cover every scene once; grids, JSONL files and the CLI's exit codes."""
from __future__ import annotations

import functools
import io
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

from app import batch_cli
from app.cli import main
from renderer import batch

ROOT = Path(__file__).resolve().parents[1]
N = 200
SHAPES = ("sphere", "box", "torus", "cylinder", "cone")
KINDS = ("checker", "stripes", "noise", "fake_sphere")
# Invalid scenes, one in 20: each error a reader can act on, in the service's words.
INVALID = {
    0: ({"width": 0, "objects": [{"shape": "sphere"}]}, "width: expected an integer from 1 to"),
    1: ({"width": 16, "height": 16, "objects": [{"shape": "pyramid"}]}, "objects.0.shape"),
    2: ({"width": 16, "height": 16, "background": [2, 0]}, "background"),
    3: ("{not json", "cannot read the scene"),
    4: ([1, 2, 3], "the scene"),
}


def _scene(i: int):
    """Scene i of the batch (a dict, or the text of a file that is not JSON)."""
    if i % 20 == 19:
        return INVALID[(i // 20) % len(INVALID)][0]
    rnd = random.Random(i)
    w, h = 16 + (i * 7) % 49, 16 + (i * 13) % 49            # 16 to 64 each way
    obj = {"shape": SHAPES[i % 5], "transform": {"rotate": [rnd.uniform(0, 90), rnd.uniform(0, 90), 0]},
           "material": {"color": [round(rnd.random(), 3) for _ in range(3)], "shininess": rnd.choice([1, 8, 64])}}
    if i % 3 == 0:
        obj["texture"] = {"procedural": {"kind": KINDS[i % 4], "scale": 4, "seed": i}, "mode": "modulate"}
    scene = {"width": w, "height": h, "objects": [obj], "shading": ("flat", "gouraud", "phong")[i % 3],
             "lighting": ("phong", "blinn_phong")[i % 2],
             "output": {"format": ("png", "jpeg", "webp")[(i // 3) % 3], "alpha": i % 11 == 0 and i % 9 != 3}}
    if scene["output"]["format"] == "jpeg":
        scene["output"].pop("alpha")
    if i % 4 == 1:       # a shadow-mapped spot light over a floor
        scene["lights"] = [{"type": "spot", "position": [2, 4, 3], "direction": [-2, -4, -3], "cast_shadows": True}]
        scene["objects"].append({"shape": "plane", "transform": {"translate": [0, -1, 0], "scale": 4}})
    elif i % 4 == 2:     # planar shadows from a point light
        scene["lights"] = [{"type": "point", "position": [1, 3, 2], "cast_shadows": True}]
        scene["shadows"] = {"technique": "planar", "plane": {"point": [0, -1, 0]}}
        scene["objects"].append({"shape": "plane", "transform": {"translate": [0, -1, 0], "scale": 4}})
    return scene


NAMES = [f"s{i:03d}" for i in range(N)]
BAD = {f"s{i:03d}": INVALID[(i // 20) % len(INVALID)][1] for i in range(N) if i % 20 == 19}


def _write(folder: Path, name: str, scene) -> None:
    (folder / f"{name}.json").write_text(scene if isinstance(scene, str) else json.dumps(scene))


def _service():
    """The CLI's ETag and error text: the service's own."""
    return {"etag": functools.partial(batch_cli.service_etag, version=batch_cli.service_version()),
            "describe": batch_cli.describe}


def _images(out: Path) -> list[Path]:
    return [p for p in out.iterdir() if p.is_file() and not p.name.startswith("manifest")]


@pytest.fixture(scope="module")
def scenes(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("scenes")
    for i, name in enumerate(NAMES):
        _write(folder, name, _scene(i))
    return folder


@pytest.fixture(scope="module")
def resumed(scenes, tmp_path_factory):
    """`shaded batch --processes 2` killed once some images exist, then resumed with run_batch."""
    out = tmp_path_factory.mktemp("out")
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "batch", str(scenes), "-o", str(out), "--processes", "2"],
                            cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while proc.poll() is None and len(_images(out)) < 40 and time.monotonic() < deadline:
        time.sleep(0.01)
    try:
        os.killpg(proc.pid, signal.SIGKILL)   # the CLI and its render processes, mid-batch
    except ProcessLookupError:
        pass                                  # it had finished: the test below says so
    proc.wait()
    manifest = out / "manifest.jsonl"
    before = batch.read_manifest(manifest)
    with manifest.open("ab") as f:
        f.write(b'{"name": "s0')              # a line torn by a kill in the middle of its write
    done = sorted(n for n, r in before.items() if r["status"] == "ok")
    changed, damaged = done[0], done[1]
    scene = json.loads((scenes / f"{changed}.json").read_text())
    _write(scenes, changed, {**scene, "width": scene["width"] + 1})
    image = out / before[damaged]["file"]
    image.write_bytes(image.read_bytes()[:10])
    result = batch.run_batch(scenes, out, processes=2, **_service())
    return SimpleNamespace(out=out, killed=proc.returncode, before=before, done=done, changed=changed,
                           damaged=damaged, result=result)


@pytest.mark.gl
def test_the_first_run_was_killed_partway(resumed):
    assert resumed.killed == -signal.SIGKILL
    assert 20 <= len(resumed.done) < N - len(BAD), "the kill came after some scenes and before the end"


@pytest.mark.gl
def test_resume_renders_only_what_is_missing_changed_or_damaged(resumed):
    r, before = resumed.result, resumed.before
    assert r.total == N and r.rendered + r.skipped + r.failed == N
    assert r.skipped == len(resumed.done) - 2 and r.failed == len(BAD)
    assert r.records[resumed.changed]["etag"] != before[resumed.changed]["etag"]
    assert r.records[resumed.changed]["width"] == before[resumed.changed]["width"] + 1
    assert r.records[resumed.damaged]["bytes"] == (resumed.out / r.records[resumed.damaged]["file"]).stat().st_size
    for name in resumed.done[2:]:
        assert r.records[name] == before[name]          # skipped: the line kept as it was


@pytest.mark.gl
def test_manifest_lists_every_scene_once(scenes, resumed):
    lines = (resumed.out / "manifest.jsonl").read_text().splitlines()
    records = [json.loads(line) for line in lines]
    assert [r["name"] for r in records] == NAMES       # compacted: once each, sorted, the torn line gone
    for r in records:
        if r["name"] in BAD:
            assert r["status"] == "error" and r["file"] is None and BAD[r["name"]] in r["error"], r
            continue
        scene = json.loads((scenes / f"{r['name']}.json").read_text())
        assert r["status"] == "ok" and r["error"] is None, r
        assert (r["width"], r["height"]) == (scene["width"], scene["height"])
        assert (resumed.out / r["file"]).stat().st_size == r["bytes"] > 0
        assert {"validate", "geometry", "draw", "readback", "encode"} <= set(r["ms"])
    assert sorted(p.name for p in _images(resumed.out)) == sorted(r["file"] for r in records if r["file"])
    assert not (resumed.out / ".partial").exists()


@pytest.mark.gl
def test_images_and_etags_are_post_renders(client, scenes, resumed):
    assert client.app.version == batch_cli.service_version()
    records = resumed.result.records
    ok = [n for n in NAMES if n not in BAD]
    for name in ok[::9][:20] + [resumed.changed, resumed.damaged]:
        body = (scenes / f"{name}.json").read_bytes()
        r = client.post("/render", content=body, headers={"Content-Type": "application/json"})
        assert r.status_code == 200, r.text
        assert r.content == (resumed.out / records[name]["file"]).read_bytes(), name
        assert r.headers["etag"] == records[name]["etag"], name
        assert records[name]["file"].endswith({"png": ".png", "jpeg": ".jpg", "webp": ".webp"}[
            json.loads(body)["output"]["format"]])
    for name in list(BAD)[:3]:
        if not (scenes / f"{name}.json").read_text().startswith("{"):
            continue
        r = client.post("/render", content=(scenes / f"{name}.json").read_bytes(),
                        headers={"Content-Type": "application/json"})
        assert r.status_code == 422
        assert all(e["msg"] in records[name]["error"] for e in r.json()["detail"]), (r.json(), records[name])


@pytest.mark.gl
def test_three_shards_cover_every_scene_once(scenes, resumed, tmp_path):
    out = tmp_path / "out"
    results = [batch.run_batch(scenes, out, shard=(i, 3), **_service()) for i in range(3)]
    assert not (out / "manifest.jsonl").exists()
    shards = [batch.read_manifest(out / f"manifest.shard-{i}-of-3.jsonl") for i in range(3)]
    assert [sorted(s) for s in shards] == [NAMES[i::3] for i in range(3)]
    assert sum(r.total for r in results) == N and sorted(batch.read_manifests(out)) == NAMES
    # One process here, two there: the same bytes.
    for name, record in batch.read_manifests(out).items():
        assert record == {**resumed.result.records[name], "ms": record["ms"]}
        if record["file"]:
            assert (out / record["file"]).read_bytes() == (resumed.out / record["file"]).read_bytes()


@pytest.mark.gl
def test_a_grid_is_the_product_of_its_values(tmp_path):
    grid = tmp_path / "grid.json"
    grid.write_text(json.dumps({
        "name": "ball",
        "scene": {"width": 24, "height": 24, "objects": [{"shape": "sphere"}],
                  "lights": [{"type": "directional", "direction": [1, -1, -1]}]},
        "grid": {"objects.0.material.shininess": [1, 8, 64], "lights.0.intensity": [0.5, 1]}}))
    r = batch.run_batch(grid, tmp_path / "out")
    assert sorted(r.records) == sorted(f"ball_shininess-{s}_intensity-{i}" for s in (1, 8, 64) for i in (0.5, 1))
    assert r.rendered == 6 and len({rec["etag"] for rec in r.records.values()}) == 6
    assert batch.load_inputs(grid)[0].source[2] == {"objects.0.material.shininess": 1, "lights.0.intensity": 0.5}
    # Again: every scene already done.
    assert batch.run_batch(grid, tmp_path / "out").skipped == 6


def test_grid_paths_and_names():
    scene = {"objects": [{"shape": "sphere"}]}
    batch.set_path(scene, "objects.0.material.shininess", 8)       # the material is made
    assert scene == {"objects": [{"shape": "sphere", "material": {"shininess": 8}}]}
    with pytest.raises(batch.BatchInputError, match="objects is a list of 1"):
        batch.set_path(scene, "objects.3.material.shininess", 8)
    with pytest.raises(batch.BatchInputError, match="neither an object nor a list"):
        batch.set_path({"width": 5}, "width.x", 1)
    with pytest.raises(batch.BatchInputError, match="no lights list for 0 to index"):
        batch.set_path({}, "lights.0.intensity", 1)
    assert batch._key_labels(["objects.0.material.color", "objects.1.material.color", "width"]) == [
        "0.material.color", "1.material.color", "width"]


def test_a_grid_path_that_names_nothing_is_refused(tmp_path):
    grid = tmp_path / "grid.json"
    grid.write_text(json.dumps({"scene": {"objects": []}, "grid": {"objects.0.material.shininess": [1, 2]}}))
    with pytest.raises(batch.BatchInputError, match="not an index"):
        batch.load_inputs(grid)


@pytest.mark.gl
def test_jsonl_names_lines_and_wrappers(tmp_path):
    src = tmp_path / "scenes.jsonl"
    src.write_text("\n".join([
        json.dumps({"name": "front", "scene": {"width": 16, "height": 16, "objects": [{"shape": "box"}]}}),
        json.dumps({"width": 20, "height": 16, "objects": [{"shape": "torus"}]}),
        "",
        "{torn",
        json.dumps({"scene": {"width": 16, "height": 16, "lights": 3}}),
    ]) + "\n")
    r = batch.run_batch(src, tmp_path / "out", **_service())
    assert sorted(r.records) == ["front", "line-00002", "line-00004", "line-00005"]
    assert (r.rendered, r.failed) == (2, 2)
    assert r.records["line-00002"]["width"] == 20 and (tmp_path / "out" / "front.png").is_file()
    assert r.records["line-00004"]["error"].startswith("cannot read the scene")
    assert r.records["line-00005"]["error"].startswith("invalid scene: lights:")


@pytest.mark.parametrize("lines, message", [
    ([{"name": "a", "scene": {}}, {"name": "a", "scene": {}}], "given to more than one scene"),
    ([{"name": "../up", "scene": {}}], "cannot be a file name"),
    ([{"name": "a", "scene": {}, "tags": []}], "only name and scene"),
])
def test_jsonl_names_that_cannot_be_files(tmp_path, lines, message):
    src = tmp_path / "bad.jsonl"
    src.write_text("".join(json.dumps(line) + "\n" for line in lines))
    with pytest.raises(batch.BatchInputError, match=message):
        batch.load_inputs(src)


def test_shards_are_stable_and_checked():
    items = [batch.Item(f"n{i}", ("file", "")) for i in (3, 1, 2, 0)]
    assert [i.name for i in batch.shard_of(items, 1, 2)] == ["n1", "n3"]
    with pytest.raises(batch.BatchInputError):
        batch.shard_of(items, 2, 2)


@pytest.mark.gl
def test_a_render_process_that_dies_or_raises_fails_its_scene_only(tmp_path):
    folder = tmp_path / "in"
    folder.mkdir()
    for w in range(16, 24):
        _write(folder, f"w{w}", {"width": w, "height": 16, "objects": [{"shape": "sphere"}]})
    r = batch.run_batch(folder, tmp_path / "out", processes=2, etag=_faults_at_widths_19_and_21)
    assert r.failed == 2 and r.rendered == 6
    assert r.records["w19"]["error"] == "the render process died while rendering this scene (exit code 3)"
    assert r.records["w21"]["error"] == "the render failed: RuntimeError: a fault at width 21"


def _faults_at_widths_19_and_21(scene, tag: str) -> str:
    """An ETag function (it runs in the render processes, found there by name) that kills its process
    at one scene and raises at another (after which the process is replaced as well)."""
    if scene.width == 19:
        os._exit(3)
    if scene.width == 21:
        raise RuntimeError("a fault at width 21")
    return batch.default_etag(scene, tag)


@pytest.mark.gl
def test_cli_exit_codes(tmp_path, monkeypatch, capsys):
    good, mixed = tmp_path / "good", tmp_path / "mixed"
    for folder in (good, mixed):
        folder.mkdir()
        _write(folder, "a", {"width": 16, "height": 16, "objects": [{"shape": "sphere"}]})
    _write(mixed, "b", {"width": -1})
    run = main
    assert run(["batch", str(good), "-o", str(tmp_path / "o1"), "--processes", "1", "--format", "webp"]) == 0
    assert (tmp_path / "o1" / "a.webp").is_file()
    assert run(["batch", str(mixed), "-o", str(tmp_path / "o2"), "--processes", "1"]) == 1
    assert "invalid scene: width" in (tmp_path / "o2" / "manifest.jsonl").read_text()
    assert run(["batch", str(tmp_path / "absent"), "-o", str(tmp_path / "o3")]) == 2
    assert run(["batch", str(good), "-o", str(tmp_path / "o3"), "--shard", "2/2"]) == 2
    monkeypatch.delenv("JOB_COMPLETION_INDEX", raising=False)
    assert run(["batch", str(good), "-o", str(tmp_path / "o3"), "--shards", "2"]) == 2
    assert "JOB_COMPLETION_INDEX" in capsys.readouterr().err
    monkeypatch.setenv("JOB_COMPLETION_INDEX", "0")
    assert run(["batch", str(good), "-o", str(tmp_path / "o4"), "--shards", "2", "--processes", "1"]) == 0
    assert batch.read_manifest(tmp_path / "o4" / "manifest.shard-0-of-2.jsonl")["a"]["status"] == "ok"
    for argv in (["--format", "gif"], ["--shard", "0/2", "--shards", "2"]):
        with pytest.raises(SystemExit) as exc:
            run(["batch", str(good), "-o", str(tmp_path / "o5"), *argv])
        assert exc.value.code == 2


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_on_a_terminal_and_log_lines_elsewhere(monkeypatch):
    clock = iter(range(0, 10_000))
    monkeypatch.setattr(batch.time, "monotonic", lambda: next(clock) * 0.5)
    tty, log = _Terminal(), io.StringIO()
    for stream in (tty, log):
        p = batch.Progress(200, stream)
        for done in range(1, 201):
            p.update(done, failed=done // 50)
    assert tty.getvalue().startswith("\rshaded batch [") and "/s" in tty.getvalue() and "left" in tty.getvalue()
    lines = log.getvalue().splitlines()
    assert 20 <= len(lines) <= 60 and lines[-1].startswith("shaded batch: 200/200 scenes (100 %)")
    assert "4 failed" in lines[-1]
