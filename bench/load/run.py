"""Sustained throughput and latency of a real shaded server, against the floor's aggregate.

    python -m bench.load.run [SCENE] [--seconds 6] [--clients 1,2,4,8]

For each server set-up (one worker process with llvmpipe's own threads,
or several worker processes each rasterising on its one thread with
LP_NUM_THREADS=0) a uvicorn server is started on a loopback port, and 1, 2,
4 and 8 clients each POST the bench scene (turned a little further each
request) on kept-alive connections for a bounded time. The set-ups' servers
are all up at once and take turns in short slices (rounds), so that a
disturbance of the machine falls on each of them alike. Then the raw floor
loop (render + shaded's fast PNG) runs in the same set-ups, on the bench
scene, on its no-shadow variant and in its lean variant (back faces
culled, no ground in the depth pass, as shaded does), as many loops at
once as the set-up has workers, for its aggregate frames per second.
Every loop is bounded by time and by count, and only 127.0.0.1 is used.

Also measured for each set-up: start to ready (/readyz answers), the first
bench-scene render (with its shader compiles), and the resident memory of
each worker after a 1024² render.
"""
from __future__ import annotations

import argparse
import sys
import threading
import time
from pathlib import Path


from bench.common import ROOT, git_revision, load_scene, machine, markdown_table, median, p99, results_argument, results_to, scene_argument, spun, variant
from bench.http_server import ShadedServer, encode_scene, post_render
from bench.worker_client import Worker

MAX_REQUESTS = 5000     # per client and step, whatever the time says

SETUPS = {
    "1 worker, llvmpipe threads (LP_NUM_THREADS unset)": (1, {}),
    "2 workers, LP_NUM_THREADS=0": (2, {"LP_NUM_THREADS": "0"}),
    "3 workers, LP_NUM_THREADS=0": (3, {"LP_NUM_THREADS": "0"}),
}


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def timed_threads(target, n: int) -> float:
    """Run target(k) for k in range(n), each on its own thread, all at once; the wall seconds taken."""
    t0 = time.perf_counter()
    threads = [threading.Thread(target=target, args=(k,)) for k in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return time.perf_counter() - t0


def drive(server: ShadedServer, bodies: list[bytes], clients: int, seconds: float) -> dict:
    lat: list[list[float]] = [[] for _ in range(clients)]
    errors: list[str] = []
    stop_at = time.perf_counter() + seconds

    def client(k: int) -> None:
        conn = server.connection()
        try:
            i = k
            while time.perf_counter() < stop_at and len(lat[k]) < MAX_REQUESTS:
                wall, _, _ = post_render(conn, bodies[i % len(bodies)])
                lat[k].append(wall)
                i += clients
        except Exception as exc:  # the step is reported as failed with it
            errors.append(f"{type(exc).__name__}: {exc}")
        finally:
            conn.close()

    elapsed = timed_threads(client, clients)
    all_lat = [x for l in lat for x in l]
    return {"n": len(all_lat), "elapsed": elapsed, "lat": all_lat, "errors": errors}


def floor_aggregate(scene: dict, loops: int, env: dict, seconds: float, lean: bool = False) -> float:
    """Frames per second of `loops` floor loops (render + shaded's PNG) running at once.

    lean: the loop's lean variant (back faces culled, no ground in the depth pass).
    """
    argv = [sys.executable, "-m", "bench.peers.floor_worker", "shaded"] + (["lean"] if lean else [])
    workers = [Worker(f"floor{k}", argv,
                      env={"PYTHONPATH": str(ROOT), **env}, cwd=str(ROOT)) for k in range(loops)]
    counts = [0] * loops
    try:
        for w in workers:
            w.call({"op": "setup", "scene": scene})
            for i in range(3):
                w.call({"op": "frame", "scene": spun(scene, i)})
        stop_at = time.perf_counter() + seconds

        def run(k: int) -> None:
            i = 0
            while time.perf_counter() < stop_at and counts[k] < MAX_REQUESTS:
                workers[k].call({"op": "frame", "scene": spun(scene, i)})
                counts[k] += 1
                i += 1
        elapsed = timed_threads(run, loops)
        return sum(counts) / elapsed
    finally:
        for w in workers:
            w.close()


def startup(scene: dict, workers: int, env: dict) -> dict:
    """Start to ready, first bench render (compiles included), RSS per worker after a 1024² render."""
    server = ShadedServer(env=env, workers=workers)
    try:
        conn = server.connection()
        first, _, _ = post_render(conn, encode_scene(spun(scene, 1)))
        second, _, _ = post_render(conn, encode_scene(spun(scene, 2)))
        big = encode_scene(spun(variant(scene, "1024"), 3))
        # Each worker gets 1024² requests (uvicorn spreads connections over workers).
        conns = [server.connection() for _ in range(2 * workers)]
        for c in conns:
            post_render(c, big)
            c.close()
        conn.close()
        worker_pids = server.worker_pids()
        return {"ready_s": server.ready_s, "first_ms": first, "second_ms": second,
                "rss": [rss_mb(p) for p in worker_pids]}
    finally:
        server.stop()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    scene_argument(ap)
    ap.add_argument("--seconds", type=float, default=8.0, help="per clients × set-up, over all rounds")
    ap.add_argument("--rounds", type=int, default=4, help="slices each clients × set-up step is cut into")
    ap.add_argument("--clients", default="1,2,4,8")
    ap.add_argument("--setups", default=",".join(str(i) for i in range(len(SETUPS))),
                    help="indices into the set-ups, comma-separated")
    results_argument(ap, "load")
    args = ap.parse_args()
    with results_to(args.out):
        scene = load_scene(args.scene)
        bodies = [encode_scene(spun(scene, i)) for i in range(360)]
        clients = [int(c) for c in args.clients.split(",")]
        chosen = [list(SETUPS)[int(i)] for i in args.setups.split(",")]
        print(f"# bench/load — {machine()}, commit {git_revision()}, {args.seconds:g} s per step\n")
        rows, start_rows, floors = [], [], {}
        for name in chosen:
            workers, env = SETUPS[name]
            st = startup(scene, workers, env)
            start_rows.append([name, f"{st['ready_s']:.2f}", f"{st['first_ms']:.0f}", f"{st['second_ms']:.0f}",
                               ", ".join(f"{r:.0f}" for r in st["rss"])])
        # All set-ups' servers stay up (an idle one costs nothing) and take turns in
        # short slices, so that a disturbance of the machine falls on each alike.
        servers = {}
        try:
            for name in chosen:
                workers, env = SETUPS[name]
                servers[name] = ShadedServer(env=env, workers=workers)
                warm = [servers[name].connection() for _ in range(2 * workers)]
                for c in warm:
                    post_render(c, bodies[0])
                    c.close()
            pooled = {(n, c): {"count": 0, "time": 0.0, "lat": [], "errors": []} for n in chosen for c in clients}
            for rnd in range(args.rounds):
                for n_clients in clients:
                    order = chosen[rnd % len(chosen):] + chosen[:rnd % len(chosen)]
                    for name in order:
                        r = drive(servers[name], bodies, n_clients, args.seconds / args.rounds)
                        p = pooled[(name, n_clients)]
                        p["count"] += r["n"]
                        p["time"] += r["elapsed"]
                        p["lat"] += r["lat"]
                        p["errors"] += r["errors"]
                print(f"  round {rnd + 1}/{args.rounds} done", file=sys.stderr, flush=True)
        finally:
            for srv in servers.values():
                srv.stop()
        for name in chosen:
            for n_clients in clients:
                p = pooled[(name, n_clients)]
                rows.append([name, str(n_clients), f"{p['count'] / p['time']:.1f}", f"{median(p['lat']):.1f}",
                             f"{p99(p['lat']):.1f}", str(p["count"]), "; ".join(sorted(set(p["errors"]))) or "–"])
        for rnd in range(2):
            for name in (chosen if rnd == 0 else chosen[::-1]):
                workers, env = SETUPS[name]
                a = floor_aggregate(scene, workers, env, args.seconds / 4)
                b = floor_aggregate(variant(scene, "no-shadow"), workers, env, args.seconds / 4)
                c = floor_aggregate(scene, workers, env, args.seconds / 4, lean=True)
                prev = floors.get(name, (0.0, 0.0, 0.0))
                floors[name] = (prev[0] + a / 2, prev[1] + b / 2, prev[2] + c / 2)
        best_floor = max(f[0] for f in floors.values())
        best_floor_ns = max(f[1] for f in floors.values())
        best_lean = max(f[2] for f in floors.values())
        print(markdown_table(["set-up", "clients", "requests/s", "p50 (ms)", "p99 (ms)", "requests", "errors"], rows))
        print()
        print(markdown_table(["set-up", "floor loops at once", "floor frames/s, bench scene", "floor frames/s, no shadow",
                              "lean floor frames/s, bench scene"],
                             [[n, str(SETUPS[n][0]), f"{f[0]:.1f}", f"{f[1]:.1f}", f"{f[2]:.1f}"]
                              for n, f in floors.items()]))
        best = {}
        for r in rows:
            best[r[0]] = max(best.get(r[0], 0.0), float(r[2]))
        print()
        print(markdown_table(["set-up", "best requests/s", "÷ best floor (bench scene)", "÷ best lean floor (bench scene)",
                              "÷ best floor (no shadow)"],
                             [[n, f"{b:.1f}", f"{b / best_floor:.0%}", f"{b / best_lean:.0%}", f"{b / best_floor_ns:.0%}"]
                              for n, b in best.items()]))
        print()
        print(markdown_table(["set-up", "start → ready (s)", "first bench render (ms)", "second (ms)",
                              "RSS per worker after 1024² (MB)"], start_rows))
        return 0


if __name__ == "__main__":
    sys.exit(main())
