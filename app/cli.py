"""The `shaded` command: render a scene file, or serve the HTTP API."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


# The image format an output file's suffix names (`-o picture.jpg`).
_SUFFIX_FORMATS = {".png": "png", ".jpg": "jpeg", ".jpeg": "jpeg", ".webp": "webp"}


def _fail(message: str) -> int:
    print(f"shaded render: {message}", file=sys.stderr)
    return 2


def _output_format(data: dict, output: str) -> str | None:
    """The format to write: the scene's `output.format`, or the one the file's suffix names.

    Returns an error message when the two disagree or the suffix names no format.
    """
    if output == "-":
        return None
    suffix = Path(output).suffix.lower()
    named = _SUFFIX_FORMATS.get(suffix)
    given = (data.get("output") or {}).get("format") if isinstance(data.get("output", {}), dict) else None
    if named is None:
        return f"cannot tell the image format from {output!r}: use a .png, .jpg, .jpeg or .webp name"
    if given is not None and given != named:
        return f"the scene asks for output.format {given!r} but {output!r} names {named!r}"
    out = data.setdefault("output", {})
    if isinstance(out, dict):
        out["format"] = named
    return None


def _render(args) -> int:
    from pydantic import ValidationError

    from renderer import render_frame
    from renderer.encode import encode_image
    from renderer import admission

    try:
        text = sys.stdin.read() if args.scene == "-" else Path(args.scene).read_text(encoding="utf-8")
    except FileNotFoundError:
        return _fail(f"no scene file {args.scene!r}")
    except UnicodeDecodeError:
        return _fail(f"the scene file {args.scene!r} is not UTF-8 text")
    except OSError as exc:
        return _fail(f"cannot read the scene file {args.scene!r}: {exc.strerror}")
    if args.output != "-":
        folder = Path(args.output).resolve().parent
        if not folder.is_dir():
            return _fail(f"the output folder {str(folder)!r} does not exist")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        return _fail(f"invalid JSON in {args.scene!r}: {exc}")
    if isinstance(data, dict):
        problem = _output_format(data, args.output)
        if problem is not None:
            return _fail(problem)
    try:
        scene = admission.validate(data)
    except ValidationError as exc:
        from .error_format import readable_errors
        problems = "; ".join(f"{'.'.join(map(str, e['loc'][1:])) or 'the scene'}: {e['msg']}"
                             for e in readable_errors(exc, data))
        return _fail(f"invalid scene: {problems}")
    frame = render_frame(scene)
    body = encode_image(frame.pixels, scene.output)
    if args.output == "-":
        sys.stdout.buffer.write(body)
    else:
        try:
            Path(args.output).write_bytes(body)
        except OSError as exc:
            return _fail(f"cannot write {args.output!r}: {exc.strerror}")
    if args.verbose:
        print(" ".join(f"{k}={v:.2f}ms" for k, v in frame.timings.items()), file=sys.stderr)
        print("features: " + ", ".join(frame.features), file=sys.stderr)
    return 0


def _serve(args) -> int:
    import os
    import shutil
    import tempfile

    import uvicorn

    from . import server
    from .logs import log_config
    from .settings import get_settings

    s = get_settings()
    workers = args.workers or s.workers
    # Two malloc arenas per process, not eight per core: the render thread, the encoders and the
    # pools' threads each took an arena of their own, and each kept its freed pages (bench/soak).
    os.environ.setdefault("MALLOC_ARENA_MAX", "2")
    made: list[str] = []                  # what this process made for its workers: removed at the end
    if workers > 1 and not os.environ.get("PROMETHEUS_MULTIPROC_DIR"):
        # Before the workers start, so that every one of them writes its metrics where /metrics sums them.
        os.environ["PROMETHEUS_MULTIPROC_DIR"] = tempfile.mkdtemp(prefix="shaded-metrics-")
        made.append(os.environ["PROMETHEUS_MULTIPROC_DIR"])
    from .memory_ledger import ENV, create_ledger
    if not os.environ.get(ENV):
        # One ledger for every worker, so that memory is admitted for the pod, not per worker.
        os.environ[ENV] = create_ledger()
        made.append(os.environ[ENV])
    # The guarded protocol and loop (app/server.py): a connection cap, a request-head timeout, quiet
    # refusals, connections accepted a batch at a time.
    config = uvicorn.Config("app.main:app", host=args.host or s.host, port=args.port or s.port, workers=workers,
                            log_config=log_config(s.log_format, args.log_level or s.log_level), access_log=False,
                            http=server.PROTOCOL, loop=server.LOOP, timeout_keep_alive=s.keep_alive_timeout_s,
                            limit_max_requests=s.max_requests_per_worker or None,
                            limit_max_requests_jitter=s.max_requests_per_worker // 10)
    # uvicorn's process supervisor even for one worker: it restarts a worker that exits, one that
    # recycled itself after hung render threads piled up (app/recycle.py) or served its requests.
    from uvicorn.config import STARTUP_FAILURE
    from uvicorn.supervisors import Multiprocess

    server.prepare(s)       # after Config, which set up logging; before the workers, which inherit the limit
    supervisor = Multiprocess(config, sockets=[config.bind_socket()])
    try:
        supervisor.run()
    finally:
        for path in made:
            if os.path.isdir(path):
                shutil.rmtree(path)
            else:
                os.unlink(path)
    return STARTUP_FAILURE if any(p.exitcode == STARTUP_FAILURE for p in supervisor.processes) else 0


def _import(args) -> int:
    """`shaded import model.glb -o scene.json`: the model (with its companions) as an editable scene."""
    import base64

    from pydantic import ValidationError

    from renderer import admission
    from renderer.scene.importer import export_scene
    from renderer.scene.mesh_files import format_of_name

    def fail(message: str) -> int:
        print(f"shaded import: {message}", file=sys.stderr)
        return 2

    def uri(path: Path) -> str:
        return "data:application/octet-stream;base64," + base64.b64encode(path.read_bytes()).decode("ascii")

    model = Path(args.model)
    if not model.is_file():
        return fail(f"no model file {args.model!r}")
    fmt = format_of_name(model.name)
    if fmt is None:
        return fail(f"cannot tell the format of {args.model!r}: use a .obj, .gltf, .glb, .ply, .stl or .zip file")
    mesh: dict = {"shape": "mesh", "data": uri(model), "format": fmt}
    try:
        companions = {str(Path(c).relative_to(model.parent)) if Path(c).is_relative_to(model.parent)
                      else Path(c).name: uri(Path(c)) for c in args.files}
    except OSError as exc:
        return fail(f"cannot read a companion file: {exc.strerror}")
    if companions:
        mesh["files"] = companions
    if args.up_axis:
        mesh["up_axis"] = args.up_axis
    if args.unit:
        mesh["unit"] = args.unit
    data = {"width": args.width, "height": args.height, "objects": [mesh]}
    try:
        scene = admission.validate(data)
    except ValidationError as exc:
        from .error_format import readable_errors
        return fail("; ".join(f"{'.'.join(map(str, e['loc'][1:])) or 'the scene'}: {e['msg']}"
                              for e in readable_errors(exc, data)))
    body, notes = export_scene(scene, scene.model_fields_set)
    text = json.dumps(body, separators=(",", ":"))
    for note in notes:
        print(f"shaded import: {note}", file=sys.stderr)
    if args.output == "-":
        sys.stdout.write(text)
    else:
        try:
            Path(args.output).write_text(text, encoding="utf-8")
        except OSError as exc:
            return fail(f"cannot write {args.output!r}: {exc.strerror}")
    return 0


def _report(args) -> int:
    from renderer.report.study import report

    report(args.quick, Path(args.out), size=args.size, repeats=args.repeats, only=args.scenes or None)
    return 0


def _batch(args) -> int:
    """`shaded batch INPUT -o OUT`: many scenes to images and a manifest (app/batch_cli.py)."""
    from .batch_cli import run

    return run(args)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="shaded", description="Render shaded images of 3D scenes.")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("render", help="render a scene JSON file to an image")
    r.add_argument("scene", help="scene JSON file, or - for standard input")
    r.add_argument("-o", "--output", default="out.png",
                   help="image file to write (default: out.png in the current folder), or - for standard output; "
                        "its suffix (.png, .jpg, .jpeg, .webp) sets output.format")
    r.add_argument("-v", "--verbose", action="store_true", help="print stage timings and features")
    r.set_defaults(fn=_render)
    s = sub.add_parser("serve", help="serve the HTTP API (the same app as `uvicorn app.main:app`)")
    s.add_argument("--host", default=None)
    s.add_argument("--port", type=int, default=None)
    s.add_argument("--workers", type=int, default=None)
    s.add_argument("--log-level", default=None, help="overrides SHADED_LOG_LEVEL")
    s.set_defaults(fn=_serve)
    im = sub.add_parser("import", help="turn a model file (OBJ with MTL, glTF, GLB, PLY, STL, zip) into scene JSON")
    im.add_argument("model", help="the model file")
    im.add_argument("files", nargs="*", help="its companions (an OBJ's .mtl and images, a glTF's .bin and images), "
                                             "named relative to the model's folder")
    im.add_argument("-o", "--output", default="scene.json", help="scene JSON to write (default scene.json), or -")
    im.add_argument("--width", type=int, default=512)
    im.add_argument("--height", type=int, default=512)
    im.add_argument("--up-axis", choices=("y", "z"), default=None, help="the model's up axis (z: CAD, most STL)")
    im.add_argument("--unit", choices=("m", "cm", "mm", "km", "in", "ft"), default=None, help="the model's unit")
    im.set_defaults(fn=_import)
    rp = sub.add_parser("report", help="measure error against run time for every quality knob")
    rp.add_argument("--quick", action="store_true", help="a small suite that finishes in under a minute")
    rp.add_argument("--out", default="report", help="directory for report.csv, report.md and report.png")
    rp.add_argument("--size", type=int, default=None, help="image side in pixels (96 quick, 256 full)")
    rp.add_argument("--repeats", type=int, default=None, help="timed renders per setting (3 quick, 7 full)")
    rp.add_argument("--scenes", nargs="*", default=None, help="only these scenes of the suite")
    rp.set_defaults(fn=_report)
    b = sub.add_parser("batch", help="render many scenes to images and a manifest, resumable and sharded")
    b.add_argument("input", help="a folder of *.json scenes, a .jsonl file (one scene a line), "
                                 "or a .json grid file ({\"scene\": …, \"grid\": …})")
    b.add_argument("-o", "--output", required=True, help="folder for the images and manifest.jsonl")
    b.add_argument("--processes", type=int, default=None,
                   help="render processes, each with its own GL context (default: the CPUs this process may use)")
    which = b.add_mutually_exclusive_group()
    which.add_argument("--shard", default=None, metavar="I/N",
                       help="render only shard I of N: the scenes whose index among the sorted names is I mod N")
    which.add_argument("--shards", type=int, default=None, metavar="N",
                       help="N shards, this one named by JOB_COMPLETION_INDEX (a Kubernetes Indexed Job)")
    b.add_argument("--format", choices=("png", "jpeg", "webp"), default=None, help="set every scene's output.format")
    b.set_defaults(fn=_batch)
    args = p.parse_args(argv)
    return args.fn(args)


if __name__ == "__main__":
    sys.exit(main())
