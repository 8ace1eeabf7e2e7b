"""Batch renders: many scenes to image files and a manifest, on N processes, resumable, sharded.

    from renderer.batch import run_batch
    result = run_batch("scenes/", "out/", processes=2)      # BatchResult(total=…, rendered=…, …)

Inputs (`load_inputs`), each scene with a name:

    a folder        every `*.json` file in it (not its subfolders), one scene each; name: the stem
    a .jsonl file   one scene per line; name `line-00001` (the 1-based line number), or a wrapper
                    line {"name": "front", "scene": {...}}; blank lines are skipped
    a .json file    {"scene": {...}, "grid": {"objects.0.material.shininess": [1, 8, 64], ...},
                    "name": optional prefix}: the Cartesian product of the grid's values, each set
                    at its path (keys split at dots, integers index lists), named from the values
                    (`shininess-8_intensity-0.5`); without "grid", the one scene of the file

Outputs in out_dir: `<name>.<ext>` (png, jpg, webp: the scene's output.format) and a manifest,
`manifest.jsonl` (`manifest.shard-I-of-N.jsonl` for shard I of N > 1, so that shards writing to one
shared volume never write one file), one JSON object a line:

    {"name": "a", "status": "ok" | "error", "file": "a.png" | null, "etag": "\"…\"" | null,
     "width": 64 | null, "height": 64 | null, "bytes": 1234 | null,
     "ms": {"validate": …, "geometry": …, "shadow": …, "draw": …, "readback": …, "encode": …, "write": …},
     "error": null | "invalid scene: width: …"}

A line is appended (one write, O_APPEND) once its image is in place (written aside, then renamed), so
a run killed at any moment leaves whole images and whole lines, at worst one torn last line, which
is ignored. A rerun skips a scene whose last line says ok with the ETag the scene has now and whose
image exists with the recorded size; any other scene is rendered again. At the end the manifest is
compacted: one line per name (the last), sorted by name.

A shard (i, n) is the scenes whose index in the sorted list of all names is i mod n. Scenes are
handed to the render processes one at a time as each becomes free. A scene that fails, or whose
render process dies, is an error line; the batch goes on.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import itertools
import json
import math
import multiprocessing
import multiprocessing.connection
import os
import re
import shutil
import signal
import time
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Optional, Sequence, TextIO, Union

EXTENSIONS = {"png": "png", "jpeg": "jpg", "webp": "webp"}
MANIFEST = "manifest.jsonl"
MAX_GRID = 100_000          # scenes one grid may make: a typo in a grid must not fill the disk
_UNSAFE = re.compile(r"[^A-Za-z0-9._,+=-]+")


class BatchInputError(ValueError):
    """The input as a whole cannot be read (no such path, a bad name, a grid that names no field)."""


class BatchError(RuntimeError):
    """The batch could not go on (a render process could not start its GL context)."""


@dataclasses.dataclass(frozen=True)
class Item:
    """One scene of a batch. source: ("file", path) | ("line", path, offset, length) | ("grid", path, {path: value})."""
    name: str
    source: tuple


@dataclasses.dataclass
class BatchResult:
    total: int                   # scenes in this shard
    rendered: int                # rendered now
    skipped: int                 # already done (resume)
    failed: int                  # error lines written now
    seconds: float
    manifest: Path
    records: dict[str, dict]     # name → its manifest record, this shard's scenes


# ---------------------------------------------------------------- inputs

def _check_name(name: Any, where: str) -> str:
    if (not isinstance(name, str) or not 0 < len(name) <= 200 or name.startswith(".")
            or any(c in name for c in "/\\") or any(ord(c) < 32 for c in name)):
        raise BatchInputError(f"{where}: the name {name!r} cannot be a file name (1 to 200 characters, "
                              "no slash, no leading dot)")
    return name


def _unwrap(obj: Any, where: str) -> tuple[Optional[str], Any]:
    """(name or None, scene) of a JSONL line's value: a wrapper {"name", "scene"} or the scene itself."""
    if isinstance(obj, dict) and "scene" in obj:
        extra = sorted(set(obj) - {"name", "scene"})
        if extra:
            raise BatchInputError(f"{where}: a wrapper line takes only name and scene, not {', '.join(extra)}")
        return (_check_name(obj["name"], where) if "name" in obj else None), obj["scene"]
    return None, obj


def _jsonl(path: Path) -> list[Item]:
    items, offset = [], 0
    with path.open("rb") as f:
        for number, line in enumerate(f, 1):
            where = f"{path.name} line {number}"
            if line.strip():
                try:
                    value = json.loads(line)
                except (ValueError, RecursionError):
                    value = None         # the line's own error, which its manifest line reports
                name = _unwrap(value, where)[0]
                items.append(Item(name or f"line-{number:05d}", ("line", str(path), offset, len(line))))
            offset += len(line)
    return items


def _label(value: Any) -> str:
    text = ",".join(map(_label, value)) if isinstance(value, list) else (
        value if isinstance(value, str) else json.dumps(value))
    return _UNSAFE.sub("-", text)


def _key_labels(keys: list[str]) -> list[str]:
    """The shortest dotted tails that tell the keys apart: objects.0.material.shininess → shininess."""
    parts = [k.split(".") for k in keys]
    for n in range(1, max(map(len, parts)) + 1):
        tails = [".".join(p[-n:]) for p in parts]
        if len(set(tails)) == len(tails):
            return tails
    return keys


def set_path(data: Any, path: str, value: Any) -> None:
    """Set `value` at a dotted path in nested dicts and lists (integers index lists); objects on the way
    that are absent are made (a material left to its defaults), lists are not (their length is the
    scene's to say)."""
    keys = path.split(".")
    node = data
    for i, key in enumerate(keys):
        here = ".".join(keys[:i]) or "the scene"
        if isinstance(node, list):
            if not key.lstrip("-").isdigit() or not -len(node) <= int(key) < len(node):
                raise BatchInputError(f"grid path {path!r}: {here} is a list of {len(node)}, "
                                      f"and {key!r} is not an index of it")
            key = int(key)
        elif not isinstance(node, dict):
            raise BatchInputError(f"grid path {path!r}: {here} is neither an object nor a list")
        elif key not in node and i + 1 < len(keys):
            if keys[i + 1].isdigit():
                raise BatchInputError(f"grid path {path!r}: the scene has no {'.'.join(keys[:i + 1])} "
                                      f"list for {keys[i + 1]} to index: write it out in the scene")
            node[key] = {}
        if i + 1 == len(keys):
            node[key] = value
        node = node[key]


def _grid(path: Path, spec: dict) -> list[Item]:
    extra = sorted(set(spec) - {"name", "scene", "grid"})
    if extra or "scene" not in spec or not isinstance(spec.get("grid"), dict) or not spec["grid"]:
        raise BatchInputError(f"{path.name}: a grid file is {{\"scene\": {{...}}, \"grid\": {{\"path\": [values]}}, "
                              f"\"name\": prefix}}" + (f"; unknown keys {', '.join(extra)}" if extra else ""))
    keys = list(spec["grid"])
    values = [spec["grid"][k] for k in keys]
    if not all(isinstance(v, list) and v for v in values):
        raise BatchInputError(f"{path.name}: each grid entry is a non-empty list of values")
    count = functools.reduce(lambda a, v: a * len(v), values, 1)
    if count > MAX_GRID:
        raise BatchInputError(f"{path.name}: the grid makes {count} scenes, over the {MAX_GRID} a grid may make")
    prefix = [_check_name(spec["name"], path.name)] if "name" in spec else []
    labels = _key_labels(keys)
    combos = [dict(zip(keys, combo)) for combo in itertools.product(*values)]
    for key, value in combos[0].items():          # every path once; the structure does not vary
        set_path(json.loads(json.dumps(spec["scene"])), key, value)
    names = ["_".join(prefix + [f"{l}-{_label(c[k])}" for l, k in zip(labels, keys)])[:200] for c in combos]
    if len(set(names)) < len(names):              # values that read alike (1 and "1"): numbered instead
        names = [f"{n}_{i:05d}" for i, n in enumerate(names, 1)]
    return [Item(n, ("grid", str(path), c)) for n, c in zip(names, combos)]


def load_inputs(path: Union[str, Path]) -> list[Item]:
    """The scenes at `path` (see the module docstring), sorted by name; raises BatchInputError."""
    path = Path(path)
    if path.is_dir():
        items = [Item(_check_name(p.stem, p.name), ("file", str(p)))
                 for p in path.glob("*.json") if p.is_file() and not p.name.startswith(".")]
    elif not path.is_file():
        raise BatchInputError(f"no scene folder or file {str(path)!r}")
    elif path.suffix.lower() in (".jsonl", ".ndjson"):
        items = _jsonl(path)
    else:
        try:
            spec = json.loads(path.read_text(encoding="utf-8"))
        except (ValueError, OSError) as exc:
            raise BatchInputError(f"cannot read {str(path)!r}: {exc}") from None
        grid = isinstance(spec, dict) and "grid" in spec
        items = _grid(path, spec) if grid else [Item(_check_name(path.stem, path.name), ("file", str(path)))]
    if not items:
        raise BatchInputError(f"{str(path)!r} holds no scenes")
    items.sort(key=lambda i: i.name)
    twins = [a.name for a, b in zip(items, items[1:]) if a.name == b.name]
    if twins:
        raise BatchInputError(f"{str(path)!r}: the name {twins[0]!r} is given to more than one scene")
    return items


def shard_of(items: Sequence[Item], index: int, count: int) -> list[Item]:
    """The items of shard `index` of `count`: stable as long as the set of names is."""
    if not (isinstance(count, int) and count >= 1 and isinstance(index, int) and 0 <= index < count):
        raise BatchInputError(f"shard {index} of {count}: the index is from 0 to count - 1")
    ordered = sorted(items, key=lambda i: i.name)
    return [item for k, item in enumerate(ordered) if k % count == index]


def _load(source: tuple) -> Any:
    kind, path, *rest = source
    if kind == "file":
        return json.loads(Path(path).read_bytes())
    if kind == "line":
        offset, length = rest
        with open(path, "rb") as f:
            f.seek(offset)
            return _unwrap(json.loads(f.read(length)), "")[1]
    data = json.loads(json.dumps(_grid_scene(path, os.stat(path).st_mtime_ns)))   # a copy to set values in
    for key, value in rest[0].items():
        set_path(data, key, value)
    return data


@functools.lru_cache(maxsize=4)
def _grid_scene(path: str, _mtime: int) -> Any:
    return json.loads(Path(path).read_bytes())["scene"]


# ---------------------------------------------------------------- the manifest

def manifest_name(shard: tuple[int, int] = (0, 1)) -> str:
    index, count = shard
    return MANIFEST if count == 1 else f"manifest.shard-{index}-of-{count}.jsonl"


def read_manifest(path: Union[str, Path]) -> dict[str, dict]:
    """name → record, the last line of each name; lines that are not whole JSON objects are skipped."""
    out: dict[str, dict] = {}
    try:
        lines = Path(path).read_bytes().splitlines()
    except FileNotFoundError:
        return out
    for line in lines:
        try:
            record = json.loads(line)
        except ValueError:
            continue            # a line torn by a kill mid-write
        if isinstance(record, dict) and isinstance(record.get("name"), str):
            out[record["name"]] = record
    return out


def read_manifests(out_dir: Union[str, Path], last: Optional[str] = None) -> dict[str, dict]:
    """The records of every manifest in out_dir (a sharded run's whole result); `last`'s lines win."""
    files = sorted(Path(out_dir).glob("manifest*.jsonl"), key=lambda p: (p.name == last, p.name))
    out: dict[str, dict] = {}
    for f in files:
        out.update(read_manifest(f))
    return out


class _Appender:
    """One line per record, each in one write to an O_APPEND file: a kill leaves whole lines."""

    def __init__(self, path: Path):
        self.fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        size = os.fstat(self.fd).st_size
        if size:
            with open(path, "rb") as f:
                f.seek(size - 1)
                if f.read(1) != b"\n":
                    os.write(self.fd, b"\n")    # a torn last line stays alone on its line

    def write(self, record: dict) -> None:
        data = (json.dumps(record, separators=(",", ":")) + "\n").encode()
        while data:
            data = data[os.write(self.fd, data):]

    def close(self) -> None:
        os.close(self.fd)


def _compact(path: Path, keep: dict[str, dict]) -> None:
    """Rewrite the manifest with one line per name, sorted: its own last lines, then `keep`'s for names
    it lacks (scenes skipped on a record another manifest of the folder held)."""
    records = {**keep, **read_manifest(path)}
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("".join(json.dumps(records[n], separators=(",", ":")) + "\n" for n in sorted(records)),
                   encoding="utf-8")
    os.replace(tmp, path)


# ---------------------------------------------------------------- one scene

def device_tag(device) -> str:
    """The GL renderer and version: what app/render_queue.py salts the service's ETags with."""
    return f"{device.renderer} | {device.version}"


def default_etag(scene, tag: str) -> str:
    """A hash of the validated scene's canonical JSON and the device (the CLI passes the service's ETag)."""
    h = hashlib.blake2b(digest_size=16, person=b"shaded-batch")
    h.update(f"{tag}\0{scene.model_dump_json()}".encode())
    return f'"{h.hexdigest()}"'


def default_describe(exc, data: Any) -> str:
    """A ValidationError as one line: `loc: message; …` (the CLI passes the service's readable errors)."""
    return "; ".join(f"{'.'.join(map(str, e['loc'])) or 'the scene'}: {e['msg']}" for e in exc.errors())


@dataclasses.dataclass(frozen=True)
class _Config:
    out_dir: str
    partial: str                 # where images are written before their rename (this shard's own folder)
    fmt: Optional[str]
    etag: Callable               # (Scene, device tag) → ETag
    describe: Callable           # (ValidationError, data) → message


def _record(name: str, status: str = "ok", **fields) -> dict:
    base = dict.fromkeys(("file", "etag", "width", "height", "bytes", "error"))
    return {"name": name, "status": status, **base, "ms": {}, **fields}


class _Job:
    """Renders one task at a time: (Item, its previous record or None) → ("rendered" | "skipped" |
    "failed", record)."""

    def __init__(self, config: _Config, render: Optional[Callable] = None, tag: Optional[str] = None):
        if render is None:
            from .pipeline import Renderer
            renderer = Renderer()
            render, tag = renderer.render, device_tag(renderer.device)
        self.config, self.render, self.tag = config, render, tag
        self.raised = False          # the last task raised: its GL context is not to be trusted

    def __call__(self, task: tuple) -> tuple[str, dict]:
        try:
            self.raised = False
            return self._run(*task)
        except Exception as exc:  # a fault of the renderer, never of the other scenes: this one's error line
            self.raised = True
            return "failed", _record(task[0].name, "error", error=f"the render failed: {type(exc).__name__}: {exc}")

    def _run(self, item: Item, prior: Optional[dict]) -> tuple[str, dict]:
        from pydantic import ValidationError

        from . import admission
        from .encode import encode_image

        cfg, name = self.config, item.name
        t0 = time.perf_counter()
        try:
            data = _load(item.source)
        except (OSError, ValueError) as exc:
            return "failed", _record(name, "error", error=f"cannot read the scene: {exc}")
        except RecursionError:
            return "failed", _record(name, "error", error="cannot read the scene: nested too deeply")
        if cfg.fmt is not None and isinstance(data, dict):
            out = data.get("output") if data.get("output") is not None else {}
            data = {**data, "output": {**out, "format": cfg.fmt} if isinstance(out, dict) else out}
        try:
            scene = admission.validate(data)
        except ValidationError as exc:
            return "failed", _record(name, "error", error=f"invalid scene: {cfg.describe(exc, data)}")
        except RecursionError:
            return "failed", _record(name, "error", error="invalid scene: nested too deeply")
        ms = {"validate": (time.perf_counter() - t0) * 1e3}
        etag = cfg.etag(scene, self.tag)
        file = f"{name}.{EXTENSIONS[scene.output.format]}"
        target = Path(cfg.out_dir, file)
        if prior and prior.get("status") == "ok" and prior.get("etag") == etag and prior.get("file") == file:
            try:
                if target.stat().st_size == prior.get("bytes"):
                    return "skipped", prior
            except OSError:
                pass            # gone: rendered again
        frame = self.render(scene)
        ms.update(frame.timings)
        t1 = time.perf_counter()
        body = encode_image(frame.pixels, scene.output)
        t2 = time.perf_counter()
        aside = Path(cfg.partial, file)
        try:
            aside.write_bytes(body)
            os.replace(aside, target)
        except OSError as exc:
            return "failed", _record(name, "error", etag=etag, error=f"cannot write {file}: {exc.strerror or exc}")
        ms.update(encode=(t2 - t1) * 1e3, write=(time.perf_counter() - t2) * 1e3)
        return "rendered", _record(name, file=file, etag=etag, width=scene.width, height=scene.height,
                                   bytes=len(body), ms={k: round(v, 3) for k, v in ms.items()})


# ---------------------------------------------------------------- render processes

def _serve(conn, config: _Config) -> None:
    """A render process: its own GL context, then tasks in and results out until told to stop.

    Messages out: ("ready", None) once the context is made, ("failed", why) when it cannot be,
    ("result", (kind, record)) per task, ("last", …) for a task whose render raised: the context may
    be broken, so the process ends and the parent starts a fresh one."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)    # Ctrl-C is the parent's to handle; it stops us
    try:
        job = _Job(config)
    except Exception as exc:  # no GL context here: the parent stops the batch with this message
        conn.send(("failed", f"{type(exc).__name__}: {exc}"))
        return
    try:
        conn.send(("ready", None))
        while (task := conn.recv()) is not None:
            result = job(task)
            conn.send(("last" if job.raised else "result", result))
            if job.raised:
                return
    except (EOFError, BrokenPipeError):
        pass                # the parent is gone: nothing left to do


class _Pool:
    """N spawned render processes, one task each at a time; a process that dies is replaced and its
    scene gets an error line (multiprocessing.Pool would lose the task and wait for ever)."""

    def __init__(self, processes: int, config: _Config):
        self.ctx = multiprocessing.get_context("spawn")    # a fresh interpreter: no GL state forked
        self.config = config
        self.workers = [self._start() for _ in range(processes)]
        self.ready: set = set()      # conns whose process has made its GL context

    def _start(self):
        parent, child = self.ctx.Pipe()
        proc = self.ctx.Process(target=_serve, args=(child, self.config), daemon=True, name="shaded-batch")
        proc.start()
        child.close()
        return proc, parent

    def _replace(self, worker):
        proc, conn = worker
        proc.join(5)
        conn.close()
        self.workers.remove(worker)
        self.workers.append(self._start())
        return self.workers[-1]

    def run(self, tasks: Iterable[tuple]) -> Iterator[tuple[str, dict]]:
        todo = iter(tasks)
        held: dict = {}              # conn → (worker, task)
        idle = list(self.workers)
        while True:
            while idle and (task := next(todo, None)) is not None:
                worker = idle.pop()
                try:
                    worker[1].send(task)
                except OSError:      # it died while idle (killed from outside): a fresh one takes the task
                    worker = self._replace(worker)
                    worker[1].send(task)
                held[worker[1]] = (worker, task)
            if not held:
                return
            for conn in multiprocessing.connection.wait(list(held)):
                worker, task = held[conn]
                try:
                    kind, value = conn.recv()
                except (EOFError, OSError):
                    worker[0].join(5)
                    if conn not in self.ready:    # it never started: nor would its replacement
                        raise BatchError(f"a render process exited as it started (exit code "
                                         f"{worker[0].exitcode})") from None
                    del held[conn]
                    yield "failed", _record(task[0].name, "error", error=(
                        f"the render process died while rendering this scene (exit code {worker[0].exitcode})"))
                    idle.append(self._replace(worker))
                    continue
                if kind == "ready":
                    self.ready.add(conn)
                    continue
                if kind == "failed":
                    raise BatchError(f"a render process could not start its GL context: {value}")
                del held[conn]
                yield value
                idle.append(self._replace(worker) if kind == "last" else worker)

    def close(self, wait_s: float = 5.0) -> None:
        for _, conn in self.workers:
            try:
                conn.send(None)
            except OSError:
                pass
        deadline = time.monotonic() + wait_s
        for proc, conn in self.workers:
            proc.join(max(0.0, deadline - time.monotonic()))
            if proc.is_alive():
                proc.terminate()
                proc.join(1)
            conn.close()


def _in_process(config: _Config) -> _Job:
    """A job on the library's render thread (renderer.render_frame's): no process to start."""
    from .worker import default_thread
    thread = default_thread()
    tag = thread.call(lambda r: device_tag(r.device)).result()
    return _Job(config, render=lambda scene: thread.submit(scene).result(), tag=tag)


# ---------------------------------------------------------------- progress

class Progress:
    """A bar with rate and time left on a terminal; elsewhere a log line per 5 % or per 10 s."""

    def __init__(self, total: int, stream: Optional[TextIO], label: str = "shaded batch"):
        self.total, self.stream, self.label = total, stream, label
        self.tty = bool(stream is not None and getattr(stream, "isatty", lambda: False)())
        self.t0 = self.last = time.monotonic()
        self.step = 0                  # the 5 % steps logged so far

    def update(self, done: int, failed: int, force: bool = False) -> None:
        if self.stream is None or not self.total:
            return
        now = time.monotonic()
        rate = done / (now - self.t0) if now > self.t0 else 0.0
        left = (self.total - done) / rate if rate else float("nan")
        eta = "?" if math.isnan(left) else time.strftime("%H:%M:%S" if left >= 3600 else "%M:%S", time.gmtime(left))
        fail = f", {failed} failed" if failed else ""
        if self.tty:
            if not force and now - self.last < 0.1 and done < self.total:
                return
            filled = int(30 * done / self.total)
            self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (30 - filled)}] {done}/{self.total} "
                              f"{rate:.1f}/s {eta} left{fail}\x1b[K" + ("\n" if done == self.total else ""))
        else:
            step = 20 * done // self.total
            if not force and step == self.step and now - self.last < 10 and done < self.total:
                return
            self.step = step
            self.stream.write(f"{self.label}: {done}/{self.total} scenes ({100 * done // self.total} %), "
                              f"{rate:.1f}/s, {eta} left{fail}\n")
        self.stream.flush()
        self.last = now


# ---------------------------------------------------------------- the batch

def run_batch(inputs: Union[str, Path, Sequence[Item]], out_dir: Union[str, Path], processes: int = 1,
              shard: tuple[int, int] = (0, 1), fmt: Optional[str] = None,
              etag: Callable = default_etag, describe: Callable = default_describe,
              progress: Optional[TextIO] = None) -> BatchResult:
    """Render shard `shard` of `inputs` into `out_dir` (see the module docstring).

    processes: 1 renders on this process's library render thread; more start that many spawned
    processes, each with its own GL context. fmt: "png", "jpeg" or "webp" sets every scene's
    output.format. etag(scene, device_tag) → str and describe(ValidationError, data) → str are
    module-level functions (they travel to the render processes by name). progress: a stream for
    the bar or the log lines (none when None). Raises BatchInputError, BatchError.
    """
    if fmt is not None and fmt not in EXTENSIONS:
        raise BatchInputError(f"format {fmt!r}: one of png, jpeg, webp")
    if not isinstance(processes, int) or processes < 1:
        raise BatchInputError(f"processes {processes!r}: at least 1")
    items = load_inputs(inputs) if isinstance(inputs, (str, Path)) else list(inputs)
    mine = shard_of(items, *shard)
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BatchInputError(f"cannot make the output folder {str(out)!r}: {exc.strerror}") from None
    manifest = out / manifest_name(shard)
    prior = read_manifests(out, last=manifest.name)
    partial = out / ".partial" / f"{shard[0]}-of-{shard[1]}"
    shutil.rmtree(partial, ignore_errors=True)      # leftovers of a killed run of this shard: only ours
    partial.mkdir(parents=True)
    config = _Config(str(out), str(partial), fmt, etag, describe)
    tasks = [(item, prior.get(item.name)) for item in mine]
    counts = {"rendered": 0, "skipped": 0, "failed": 0}
    records: dict[str, dict] = {}
    bar = Progress(len(tasks), progress)
    t0 = time.perf_counter()
    pool = _Pool(min(processes, len(tasks)), config) if processes > 1 and tasks else None
    log = _Appender(manifest)
    try:
        results = pool.run(tasks) if pool else map(_in_process(config), tasks) if tasks else iter(())
        for kind, record in results:
            counts[kind] += 1
            records[record["name"]] = record
            if kind != "skipped":
                log.write(record)
            bar.update(len(records), counts["failed"])
    finally:
        log.close()
        if pool:
            pool.close()
    _compact(manifest, records)
    shutil.rmtree(partial, ignore_errors=True)
    try:
        partial.parent.rmdir()          # the last shard to finish removes .partial
    except OSError:
        pass
    return BatchResult(len(tasks), counts["rendered"], counts["skipped"], counts["failed"],
                       time.perf_counter() - t0, manifest, records)

