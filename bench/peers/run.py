"""shaded against the raw floor, pyrender and PyVista on the bench scene.

    python -m bench.peers.run [SCENE] [--frames 30] [--variants bench,no-shadow,1024] [--http-trees DIR,…]

Every contender runs in its own process (pyrender and PyVista in their own
environments under bench/.venvs/, made by `make bench-peers`); shaded over
HTTP is a real uvicorn server on a loopback port. Each frame turns the
sphere a little further (no cache can answer), every contender renders
that frame before the next frame starts, and the order of the contenders
rotates from frame to frame, so a disturbance of the machine falls on all
of them alike. The table gives medians over the frames and the ratios of
the medians. `--http-trees /tmp/before` adds a server from another source
tree (say, the commit before a change, unpacked with `git archive`) as one
more contender in the same rotation: a before/after over HTTP in one run.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


from bench.common import ROOT, casts_shadows, frame_arguments, git_revision, load_scene, machine, markdown_table, median, results_argument, results_to, scene_argument, spun, variant
from bench.http_server import ShadedServer, encode_scene, post_render, server_timing
from bench.worker_client import Worker, WorkerError

VENVS = ROOT / "bench" / ".venvs"
# The floor loop leaving out what shaded's renderer leaves out on the bench scene.
LEAN_FLOOR = "lean floor (back faces culled, no ground in the depth pass)"


def contenders(python: str) -> dict[str, list[str] | str]:
    """name → argv of its worker, or the reason it cannot run here."""
    out: dict[str, list[str] | str] = {
        "floor (raw moderngl + shaded's PNG)": [python, "-m", "bench.peers.floor_worker", "shaded"],
        LEAN_FLOOR: [python, "-m", "bench.peers.floor_worker", "shaded", "lean"],
        "shaded in process": [python, "-m", "bench.peers.shaded_worker"],
    }
    for name, module in (("pyrender", "bench.peers.pyrender_worker"), ("PyVista", "bench.peers.pyvista_worker")):
        py = VENVS / name.lower() / "bin" / "python"
        out[name] = [str(py), "-m", module] if py.exists() else f"{py} is missing: run `make bench-peers`"
    return out


def run_variant(name: str, scene: dict, frames: int, warmup: int, python: str, out_dir: Path,
                http_trees: tuple[str, ...] = ()) -> tuple[str, dict]:
    workers: dict[str, Worker] = {}
    notes: list[str] = []
    info: dict[str, dict] = {}
    for cname, argv in contenders(python).items():
        if isinstance(argv, str):
            notes.append(f"{cname}: not run ({argv})")
            continue
        w = Worker(cname, argv, env={"PYTHONPATH": str(ROOT)}, cwd=str(ROOT))
        try:
            info[cname] = w.call({"op": "setup", "scene": spun(scene, 0)})["info"]
            workers[cname] = w
        except WorkerError as exc:
            notes.append(f"{cname}: could not run here: {str(exc).splitlines()[0]}")
            w.close()
    http_name = "shaded over HTTP"
    servers = {http_name: ShadedServer()}
    for tree in http_trees:
        servers[f"{http_name} ({tree})"] = ShadedServer(root=Path(tree))
    conns = {c: s.connection() for c, s in servers.items()}
    samples: dict[str, dict[str, list[float]]] = {c: {"render": [], "encode": [], "total": []}
                                                  for c in [*servers, *workers]}
    features = ""
    try:
        order = [*servers, *workers]
        for i in range(-warmup, frames):
            s = spun(scene, i + warmup + 1)
            body = encode_scene(s)
            k = i % len(order)
            for cname in order[k:] + order[:k]:
                if cname in servers:
                    wall, data, headers = post_render(conns[cname], body)
                    st = server_timing(headers["server-timing"])
                    if cname == http_name:
                        features = headers["x-render-features"]
                    rec = {"render": sum(st.get(x, 0.0) for x in ("shadow", "geometry", "draw", "readback")),
                           "encode": st.get("encode", 0.0), "total": wall}
                    if i == frames - 1 and cname == http_name:
                        (out_dir / f"{name}-shaded-http.png").write_bytes(data)
                else:
                    slug = "-".join(cname.lower().replace("'", "").split()[:2]).strip("(,")
                    op = {"op": "save", "path": str(out_dir / f"{name}-{slug}.png")} \
                        if i == frames - 1 else {"op": "frame"}
                    r = workers[cname].call({**op, "scene": s})
                    rec = {"render": r["render_ms"], "encode": r["encode_ms"], "total": r["render_ms"] + r["encode_ms"]}
                if i >= 0:
                    for key, v in rec.items():
                        samples[cname][key].append(v)
    finally:
        for c in conns.values():
            c.close()
        for srv in servers.values():
            srv.stop()
        for w in workers.values():
            w.close()

    med = {c: {k: median(v) for k, v in d.items()} for c, d in samples.items() if d["total"]}
    floor = next((c for c in med if c.startswith("floor")), None)
    lean = LEAN_FLOOR if LEAN_FLOOR in med else None
    rows = []
    for c, m in med.items():
        rows.append([c, f"{m['render']:.1f}", f"{m['encode']:.1f}", f"{m['total']:.1f}",
                     f"{m['total'] / med[floor]['total']:.2f}×" if floor else "–",
                     f"{m['total'] / med[lean]['total']:.2f}×" if lean else "–",
                     f"{m['total'] / med[http_name]['total']:.2f}×"])
    shadow_note = "with its shadow-casting spot light" if casts_shadows(scene) else "no light casts shadows"
    text = [f"**{name}** ({scene['width']}×{scene['height']}, {shadow_note}; shaded ran: {features})", "",
            markdown_table(["contender", "render + readback (ms)", "PNG encode (ms)", "total (ms)",
                            "total / floor", "total / lean floor", "total / shaded HTTP"], rows)]
    for c, i_ in info.items():
        extra = {k: v for k, v in i_.items() if k != "features"}
        text.append(f"- {c}: {extra}")
    text += [f"- {n}" for n in notes]
    return "\n".join(text), med


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    scene_argument(ap)
    frame_arguments(ap, frames=30, warmup=5)
    ap.add_argument("--variants", default="bench,no-shadow,1024")
    ap.add_argument("--http-trees", default="", help="other source trees served over HTTP in the same rotation")
    ap.add_argument("--frames-dir", default=str(ROOT / "bench" / "out"), help="where the last frame of each contender goes")
    results_argument(ap, "peers")
    args = ap.parse_args()
    with results_to(args.out):
        base = load_scene(args.scene)
        out_dir = Path(args.frames_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        print(f"# bench/peers — {machine()}, commit {git_revision()}, medians of {args.frames} frames, "
              f"LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'unset')}\n")
        for name in args.variants.split(","):
            table, _ = run_variant(name, variant(base, name), args.frames, args.warmup, sys.executable, out_dir,
                                   tuple(t for t in args.http_trees.split(",") if t))
            print(table + "\n", flush=True)
        return 0


if __name__ == "__main__":
    sys.exit(main())
