"""The floor against shaded from one or more source trees, frame by frame, in one run.

    python -m bench.versus.run [SCENE] [--trees DIR,DIR…] [--frames 60] [--variant bench]

Made to measure a change: unpack the commit before it somewhere
(`mkdir /tmp/before && git archive HEAD~1 | tar -x -C /tmp/before`) and
pass `--trees /tmp/before,.`. Each contender (the floor loop first, then
each tree's shaded Renderer in process, validating every frame's scene,
fast PNG) runs in its own process; every contender renders frame i before
any renders frame i + 1, in an order that rotates each frame. Prints the
medians of the totals (render + readback + PNG), their ratio to the floor,
and each tree's median stage timings (`draw` is the main pass); `floor-lean` is
the floor loop leaving out what shaded leaves out on the bench scene
(bench/floor/gl_loop.py). Set
`LP_NUM_THREADS=0` to measure CPU time on the render thread alone.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path


from bench.common import ROOT, frame_arguments, machine, results_argument, results_to, scene_argument


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    scene_argument(ap)
    ap.add_argument("--trees", default=str(ROOT), help="comma-separated source trees of shaded")
    frame_arguments(ap, frames=60, warmup=3)
    ap.add_argument("--variant", default="bench")
    results_argument(ap, "versus")
    args = ap.parse_args()
    with results_to(args.out):
        env = dict(os.environ, VERSUS_SCENE=str(Path(args.scene).resolve()))
        names = ["floor", "floor-lean"] + [str(Path(t).resolve()) for t in args.trees.split(",")]
        procs = {n: subprocess.Popen([sys.executable, "-m", "bench.versus.worker", n, args.variant], cwd=str(ROOT),
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)
                 for n in names}
        results: dict[str, list[dict]] = {n: [] for n in names}
        try:
            for i in range(-args.warmup, args.frames):
                k = i % len(names)
                for n in names[k:] + names[:k]:
                    p = procs[n]
                    p.stdin.write(f"{i + args.warmup}\n")
                    p.stdin.flush()
                    line = p.stdout.readline()
                    if not line:
                        raise SystemExit(f"{n} exited")
                    if i >= 0:
                        results[n].append(json.loads(line))
        finally:
            for p in procs.values():
                p.stdin.close()
                p.wait()
        print(f"# bench/versus — {machine()}, variant {args.variant}, medians of {args.frames} frames, "
              f"LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'unset')}\n")
        floor = statistics.median(t["total"] for t in results["floor"])
        for n in names:
            rows = results[n]
            stages = "  ".join(f"{k} {statistics.median(t[k] for t in rows):.2f}" for k in rows[0] if k != "total")
            total = statistics.median(t["total"] for t in rows)
            print(f"{n}: total {total:.1f} ms ({total / floor:.2f}× floor)" + (f"; stages (ms): {stages}" if stages else ""))
        return 0


if __name__ == "__main__":
    sys.exit(main())
