"""The floor of shaded's GL path: the raw moderngl loop and the raw encoders.

    python -m bench.floor.run [SCENE] [--frames 30]

The loop (bench/floor/gl_loop.py) renders the bench scene, its no-shadow
variant and its 1024² variant, one process each, frame by frame in rotating
order; each frame is encoded by shaded's fast PNG writer and, for
comparison, by Pillow at zlib level 1. The encoder table follows
(bench/floor/encoders.py).
"""
from __future__ import annotations

import argparse
import sys


from bench.common import ROOT, frame_arguments, git_revision, load_scene, machine, markdown_table, median, results_argument, results_to, scene_argument, spun, variant
from bench.worker_client import Worker


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    scene_argument(ap)
    frame_arguments(ap)
    results_argument(ap, "floor")
    args = ap.parse_args()
    with results_to(args.out):
        base = load_scene(args.scene)
        print(f"# bench/floor — {machine()}, commit {git_revision()}, medians of {args.frames} frames\n")
        loops = {}
        for name in ("bench", "no-shadow", "1024"):
            for enc in ("shaded", "pillow1"):
                w = Worker(f"{name}/{enc}", [sys.executable, "-m", "bench.peers.floor_worker", enc],
                           env={"PYTHONPATH": str(ROOT)}, cwd=str(ROOT))
                s = variant(base, name)
                info = w.call({"op": "setup", "scene": s})["info"]
                loops[(name, enc)] = (w, s, info, {"render": [], "encode": []})
        keys = list(loops)
        try:
            for i in range(-args.warmup, args.frames):
                k = i % len(keys)
                for key in keys[k:] + keys[:k]:
                    w, s, _, t = loops[key]
                    r = w.call({"op": "frame", "scene": spun(s, i + args.warmup)})
                    if i >= 0:
                        t["render"].append(r["render_ms"])
                        t["encode"].append(r["encode_ms"])
        finally:
            for w, *_ in loops.values():
                w.close()
        rows = []
        for name in ("bench", "no-shadow", "1024"):
            _, s, info, ts = loops[(name, "shaded")]
            _, _, _, tp = loops[(name, "pillow1")]
            render = median(ts["render"] + tp["render"])
            rows.append([f"{name} ({s['width']}×{s['height']})", "yes" if info["shadow_pass"] else "no",
                         f"{render:.1f}", f"{median(ts['encode']):.2f}", f"{render + median(ts['encode']):.1f}",
                         f"{median(tp['encode']):.2f}", f"{render + median(tp['encode']):.1f}"])
        print(markdown_table(["scene", "shadow pass", "render + readback (ms)", "shaded fast PNG (ms)",
                              "floor total, shaded PNG (ms)", "Pillow level 1 (ms)", "floor total, Pillow 1 (ms)"], rows))
        print()
        sys.stdout.flush()
        from bench.floor import encoders
        sys.argv = [sys.argv[0], args.scene, "--frames", str(args.frames)]
        return encoders.main()


if __name__ == "__main__":
    sys.exit(main())
