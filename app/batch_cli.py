"""`shaded batch INPUT -o OUT`: renderer.batch with the service's ETags and error messages.

The library (renderer/batch.py) takes its ETag and its error text as functions, since renderer never
imports app; this module passes the service's own: `result_cache.scene_etag` under the salt POST
/render uses (the app's version and the GL device), so a manifest's ETags are the ETag headers
POST /render sends for the same scenes, and `error_format.readable_errors` for invalid scenes.
Exit status: 0 when every scene of the shard is rendered (or was already), 1 when some failed
(each has its error in the manifest), 2 for usage errors.
"""
from __future__ import annotations

import functools
import os
import signal
import sys
from importlib import metadata

from renderer import batch

from .error_format import readable_errors
from .result_cache import scene_etag


def service_version() -> str:
    """The version POST /render salts its ETags with (the FastAPI app's, which is the package's)."""
    try:
        return metadata.version("shaded")
    except metadata.PackageNotFoundError:   # a checkout on sys.path, never installed: ask the app itself
        from .main import app
        return app.version


def service_etag(scene, device_tag: str, version: str) -> str:
    """POST /render's ETag: app/routes/render.py salts with f"{app.version} | {queue.device_tag}"."""
    return scene_etag(scene, f"{version} | {device_tag}")


def describe(exc, data) -> str:
    """The 422's readable errors as `field: message; …`, the way `shaded render` prints them."""
    return "; ".join(f"{'.'.join(map(str, e['loc'][1:])) or 'the scene'}: {e['msg']}"
                     for e in readable_errors(exc, data))


def parse_shard(text: str) -> tuple[int, int]:
    """`I/N` → (I, N) with 0 ≤ I < N; ValueError in our words otherwise."""
    index, _, count = text.partition("/")
    if not (index.isdigit() and count.isdigit() and 0 <= int(index) < int(count)):
        raise ValueError(f"--shard {text!r} is not I/N with 0 ≤ I < N (for example 0/4)")
    return int(index), int(count)


def _fail(message: str) -> int:
    print(f"shaded batch: {message}", file=sys.stderr)
    return 2


def _stop(signum, frame):
    # SIGTERM (a pod deleted, a Job's deadline) ends the run as Ctrl-C does: the render processes are
    # stopped and the manifest keeps every line written, so the next run resumes.
    raise SystemExit(128 + signum)


def run(args) -> int:
    """args: input, output, processes, shard ("I/N" or None), shards (N or None), format."""
    try:
        shard = parse_shard(args.shard) if args.shard is not None else (0, 1)
    except ValueError as exc:
        return _fail(str(exc))
    if args.shards is not None:
        index = os.environ.get("JOB_COMPLETION_INDEX", "")
        if args.shards < 1:
            return _fail(f"--shards {args.shards}: at least 1")
        if not index.isdigit() or int(index) >= args.shards:
            return _fail(f"--shards {args.shards} needs JOB_COMPLETION_INDEX from 0 to {args.shards - 1} "
                         f"(got {index or 'none'}): Kubernetes sets it in each pod of an Indexed Job")
        shard = (int(index), args.shards)
    processes = len(os.sched_getaffinity(0)) if args.processes is None else args.processes
    if processes < 1:
        return _fail(f"--processes {processes}: at least 1")
    etag = functools.partial(service_etag, version=service_version())
    previous = signal.signal(signal.SIGTERM, _stop)
    try:
        r = batch.run_batch(args.input, args.output, processes=processes, shard=shard, fmt=args.format,
                            etag=etag, describe=describe, progress=sys.stderr)
    except batch.BatchInputError as exc:
        return _fail(str(exc))
    except batch.BatchError as exc:
        print(f"shaded batch: {exc}", file=sys.stderr)
        return 1
    finally:
        signal.signal(signal.SIGTERM, previous)
    rate = f", {r.total / r.seconds:.1f} scenes/s" if r.total and r.seconds else ""
    print(f"shaded batch: {r.rendered} rendered, {r.skipped} already done, {r.failed} failed "
          f"in {r.seconds:.1f} s{rate}; manifest {r.manifest}", file=sys.stderr)
    return 1 if r.failed else 0
