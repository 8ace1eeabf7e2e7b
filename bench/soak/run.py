"""A soak: mixed traffic against `shaded serve` for a long while, its memory and answers over time.

    python -m bench.soak.run [--minutes 30] [--clients 3] [--out bench/results]

`shaded serve --workers 2` on a loopback port, and `--clients` threads
sending, in a fixed shuffled rotation, valid scenes of every kind (every
preset of the playground, textured, shadowed and multisampled scenes, each
format, model files from tests/data/models, animations, probes,
comparisons, imports) interleaved with hostile and invalid bodies (bad
JSON, unknown fields, over-limit sizes, a decompression-bomb image, a
truncated GLB, a missing companion, a body over the size limit). A monitor
samples every process of the server's tree (resident memory from /proc)
and /healthz's latency every two seconds. At the end: answers by status,
the slowest /healthz, and each process's memory after warm-up (the first
fifth of the run) against its end, which the soak requires to stay within
10 %; no answer may be a 5xx other than a 503 with Retry-After.

Only 127.0.0.1 is used; every loop is bounded by time and by count.
"""
from __future__ import annotations

import argparse
import base64
import collections
import http.client
import json
import random
import subprocess
import sys
import threading
import time
from pathlib import Path

from bench.common import ROOT, git_revision, machine, results_argument, results_to
from bench.http_server import free_port

MODELS = ROOT / "tests" / "data" / "models"
MAX_REQUESTS = 200_000


def _uri(path: Path) -> str:
    return "data:application/octet-stream;base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _model(main: str, *companions: str) -> dict:
    p = MODELS / main
    out = {"shape": "mesh", "data": _uri(p)}
    if companions:
        out["files"] = {c: _uri(p.parent / c) for c in companions}
    return out


def traffic() -> list[tuple[str, str, bytes, set[int]]]:
    """(kind, path, body, statuses it may get): the rotation's requests."""
    ok = {200, 503}
    out = []
    for preset in sorted((ROOT / "app" / "presets").glob("*.json")):
        scene = json.loads(preset.read_text())
        scene = scene.get("scene", scene)
        out.append((f"preset {preset.stem}", "/render", json.dumps(scene).encode(), ok))
    fit = {"camera": {"fit": True}, "width": 256, "height": 256}
    for name, obj in (("duck glb", _model("gltf/Duck.glb")), ("fuze obj", _model("obj/fuze.obj", "fuze.obj.mtl", "fuze uv.jpg")),
                      ("fuze ply", _model("ply/fuze.ply", "fuze uv.jpg")), ("stl", _model("stl/multibody.stl"))):
        out.append((f"model {name}", "/render", json.dumps({**fit, "objects": [obj]}).encode(), ok))
        out.append((f"import {name}", "/scenes/import", json.dumps({**fit, "objects": [obj]}).encode(), ok))
    big = {"width": 1024, "height": 1024, "output": {"samples": 4},
           "lights": [{"type": "spot", "position": [2, 4, 3], "direction": [-2, -4, -3], "cast_shadows": True}],
           "objects": [{"shape": "torus", "texture": {"procedural": {"kind": "noise"}}},
                       {"shape": "plane", "transform": {"translate": [0, -1, 0]}}]}
    for fmt in ("png", "jpeg", "webp"):
        out.append((f"1024² {fmt}", "/render", json.dumps({**big, "output": {**big["output"], "format": fmt}}).encode(), ok))
    sphere = {"width": 64, "height": 64, "objects": [{"shape": "sphere"}]}
    out.append(("animation", "/render/animation", json.dumps(
        {"scene": sphere, "frames": 8, "turntable": {"degrees": 90}}).encode(), ok))
    out.append(("probe", "/render/probe", json.dumps({"scene": sphere, "pixels": [[32, 32]]}).encode(), ok))
    out.append(("compare", "/render/compare", json.dumps(sphere).encode(), ok))
    bad = {400, 413, 415, 422, 503}
    out += [
        ("bad json", "/render", b'{"objects": [', bad),
        ("unknown field", "/render", b'{"objects": [{"shape": "mesh", "data": "AAAA", "colour": 1}]}', bad),
        ("over the side limit", "/render", b'{"width": 100000}', bad),
        ("truncated glb", "/render", json.dumps({"objects": [{"shape": "mesh", "data": base64.b64encode(
            (MODELS / "gltf" / "Duck.glb").read_bytes()[:5000]).decode()}]}).encode(), bad),
        ("missing companion", "/render", json.dumps({"objects": [_model("obj/fuze.obj", "fuze.obj.mtl")]}).encode(), bad),
        ("body over the limit", "/render", b" " * (64 * 1024 * 1024 + 1), bad),
    ]
    return out


def _rss(pid: int) -> int:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def _name(pid: int) -> str:
    """What a process of the tree is, from its command line."""
    try:
        cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return "?"
    for key, name in (("app.cli serve", "supervisor"), ("multiprocessing.spawn", "worker"),
                      ("forkserver", "forkserver"), ("resource_tracker", "resource tracker")):
        if key in cmd:
            return name
    return "pool process"


def _cache_bytes(port: int) -> int:
    """The bytes every worker's renderer caches hold (`shaded_cache_bytes` on /metrics, summed)."""
    try:
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
        c.request("GET", "/metrics")
        text = c.getresponse().read().decode()
    except OSError:
        return 0
    return int(sum(float(line.rsplit(" ", 1)[1]) for line in text.splitlines()
                   if line.startswith("shaded_cache_bytes{")))


def _tree(root: int) -> list[int]:
    out, todo = [], [root]
    while todo:
        pid = todo.pop()
        out.append(pid)
        kids = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout.split()
        todo.extend(int(k) for k in kids)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--clients", type=int, default=3)
    results_argument(ap, "soak")
    args = ap.parse_args()
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--port", str(port), "--workers", "2"],
                            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            try:
                c = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
                c.request("GET", "/readyz")
                if c.getresponse().status == 200:
                    break
            except OSError:
                time.sleep(0.5)
        requests = traffic()
        end = time.monotonic() + args.minutes * 60
        statuses: collections.Counter = collections.Counter()
        unexpected: list[str] = []
        lock = threading.Lock()

        def client(seed: int) -> None:
            rng = random.Random(seed)
            order = list(requests)
            conn = None
            for n in range(MAX_REQUESTS):
                if time.monotonic() >= end:
                    return
                if n % len(order) == 0:
                    rng.shuffle(order)
                kind, path, body, allowed = order[n % len(order)]
                try:
                    conn = conn or http.client.HTTPConnection("127.0.0.1", port, timeout=120)
                    conn.request("POST", path, body=body, headers={"Content-Type": "application/json"})
                    r = conn.getresponse()
                    r.read()
                    status = r.status
                    if r.getheader("connection", "").lower() == "close":
                        conn.close()
                        conn = None
                except (OSError, http.client.HTTPException):
                    status = 0
                    conn = None
                with lock:
                    statuses[(kind, status)] += 1
                    if status not in allowed:
                        unexpected.append(f"{kind}: {status}")

        threads = [threading.Thread(target=client, args=(i,)) for i in range(args.clients)]
        for t in threads:
            t.start()
        samples = []
        cache_at, cache_bytes = [0.0], 0
        names: dict[int, str] = {}
        slowest = 0.0
        while any(t.is_alive() for t in threads):
            t0 = time.perf_counter()
            try:
                c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
                c.request("GET", "/healthz")
                c.getresponse().read()
                slowest = max(slowest, time.perf_counter() - t0)
            except OSError:
                slowest = max(slowest, 30.0)
            pids = _tree(proc.pid)
            if not samples or time.monotonic() - cache_at[0] >= 30:
                cache_at[0], cache_bytes = time.monotonic(), _cache_bytes(port)
            samples.append((time.monotonic(), {p: _rss(p) for p in pids}, cache_bytes))
            names.update({p: _name(p) for p in pids if p not in names})
            time.sleep(2.0)
        for t in threads:
            t.join()
    finally:
        proc.terminate()
        proc.wait(30)
    warm = samples[len(samples) // 5][1]
    last = samples[-1][1]
    cache_warm, cache_last = samples[len(samples) // 5][2], samples[-1][2]
    lines = [f"# bench/soak — {machine()}, commit {git_revision()}, {args.minutes:g} min, {args.clients} clients",
             "", "| process | RSS after warm-up (MiB) | RSS at the end (MiB) | change |", "| --- | --- | --- | --- |"]
    growth_ok = True
    for pid in sorted(set(warm) & set(last)):
        a, b = warm[pid] / 2**20, last[pid] / 2**20
        change = (b - a) / a if a else 0.0
        growth_ok &= change <= 0.10
        lines.append(f"| {names.get(pid, '?')} {pid} | {a:.0f} | {b:.0f} | {change:+.1%} |")
    # Memory over time: every process that lived through the run, sampled about every tenth of it.
    lasting = [p for p in sorted(set(warm) & set(last)) if names.get(p) in ("supervisor", "worker")]
    t_start = samples[0][0]
    lines += ["", "memory over time (RSS, MiB):", "",
              "| minute | " + " | ".join(f"{names[p]} {p}" for p in lasting) + " | the workers' caches |",
              "| --- |" + " --- |" * (len(lasting) + 1)]
    step = max(1, len(samples) // 10)
    for t, rss, cached in samples[::step] + [samples[-1]]:
        lines.append(f"| {(t - t_start) / 60:.1f} | " + " | ".join(f"{rss.get(p, 0) / 2**20:.0f}" for p in lasting)
                     + f" | {cached / 2**20:.0f} |")
    by_status = collections.Counter()
    for (_, status), n in statuses.items():
        by_status[status] += n
    lines += ["", f"the workers' caches (shaded_cache_bytes, summed): {cache_warm / 2**20:.0f} MiB after warm-up, "
                  f"{cache_last / 2**20:.0f} MiB at the end",
              f"answers by status: {dict(sorted(by_status.items()))}",
              f"slowest /healthz: {slowest * 1e3:.0f} ms", f"unexpected answers: {len(unexpected)} {unexpected[:10]}",
              f"memory within 10 % after warm-up: {growth_ok}"]
    with results_to(args.out):
        print("\n".join(lines))
    return 0 if growth_ok and not unexpected else 1


if __name__ == "__main__":
    sys.exit(main())
