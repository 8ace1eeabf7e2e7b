"""Parsing and validating scenes off the event loop: a thread for small bodies, worker processes for large ones.

JSON parsing, pydantic, Pillow and trimesh never run on the event loop. A thread
alone does not keep the loop responsive for large bodies: `json.loads` and
numpy's conversion of nested lists hold the GIL for their whole run (a 27 MB
body with a 2 M-face inline mesh: 1.6 s of `json.loads` and as much again in
the model, measured on the 2-core box the README's figures come from), so
bodies over INLINE_BYTES go to a bounded pool of worker processes: raw bytes
in, the validated `Scene` (meshes and textures decoded, private attributes
and all) and its ETag pickled back. Each worker has the service's limits
installed, a time limit (past it the worker is killed and replaced: 504), and
is replaced when a validation left its resident memory more than
RECYCLE_GROWTH above what it started with, so that memory goes back to the
system rather than staying in a worker's heap.

Workers are forked from a forkserver that has imported the scene model, so a
replacement is ready in tens of milliseconds and never inherits the parent's
GL context or threads.
"""
from __future__ import annotations

import asyncio
import concurrent.futures
import ctypes
import ctypes.util
import dataclasses
import gc
import logging
import multiprocessing
import os
import pickle
import signal
import time
import traceback
from typing import Any, Optional

from fastapi.exceptions import RequestValidationError

from renderer.limits import Limits, set_limits
from renderer.scene import Scene

from .body import parse_json, validate_scene
from .result_cache import scene_etag

log = logging.getLogger("shaded.validation")

# Bodies up to this many bytes are validated in a thread: their longest GIL-holding call
# (json.loads, ≈ 30 ms per MiB here) stays well under the 100 ms the event loop may wait.
INLINE_BYTES = 1 << 20
# A worker whose resident memory grew by more than this over a validation is replaced.
RECYCLE_GROWTH = 256 << 20
# ... and every worker after this many validations, whatever its memory.
MAX_TASKS_PER_WORKER = 1000
# A worker's nice value over the server's (os.nice): 5 gives the server about three times its share.
WORKER_NICENESS = 5

_OK, _INVALID, _FAILED = "ok", "invalid", "failed"


@dataclasses.dataclass
class Validated:
    scene: Scene
    etag: Optional[str]      # the scene's ETag under the salt asked for, or None
    ms: float                # wall time of parsing and validation, hops included
    request: Any = None      # the body as the request model asked for (its `scene` is `scene`), or None


class ValidationBusy(RuntimeError):
    """Every worker is busy and the waiting line is full (503)."""


class ValidationTimeout(RuntimeError):
    """A validation passed its time limit; its worker was killed (504)."""


class ValidatorFailed(RuntimeError):
    """A worker died or raised something that is not a validation error (500, logged)."""


def validate_body(raw: bytes | bytearray, etag_salt: Optional[str], model: Optional[type] = None) -> tuple:
    """(ok, Scene, ETag or None) or (invalid, errors) or (failed, traceback text): thread or worker.

    model: a request model with a `scene` field, to validate the body as (its instance in place of
    the Scene; the ETag is its scene's)."""
    try:
        value = validate_scene(parse_json(raw), model or Scene)
    except RequestValidationError as exc:
        return _INVALID, list(exc.errors())
    except Exception:  # a fault of the validator, never the client's: the parent logs it, 500
        return _FAILED, traceback.format_exc()
    scene = value if model is None else value.scene
    return _OK, value, (scene_etag(scene, etag_salt) if etag_salt is not None else None)


def _outcome(result: tuple) -> tuple[Scene, Optional[str]]:
    if result[0] == _OK:
        return result[1], result[2]
    if result[0] == _INVALID:
        raise RequestValidationError(result[1])
    log.error("scene validation failed:\n%s", result[1])
    raise ValidatorFailed("the scene validator failed")


def _rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


_libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")


def _worker_main(conn, limits: Limits) -> None:
    """A worker: (salt, raw bytes) in, pickled (result, retire) out, until the pipe closes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)     # the server's Ctrl-C is the server's to handle
    # Below the server's own priority: when the cores are busy, the event loop and the render
    # thread get them first, and a validation waits (within its time limit).
    os.nice(WORKER_NICENESS)
    set_limits(limits)
    start = _rss_bytes()
    for done in range(1, MAX_TASKS_PER_WORKER + 1):
        try:
            salt, model = conn.recv()
            raw = conn.recv_bytes()
        except EOFError:
            return
        result = validate_body(raw, salt, model)
        del raw
        reply = pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)
        del result
        gc.collect()
        _libc.malloc_trim(0)          # hand freed heap back to the system before measuring
        retire = done == MAX_TASKS_PER_WORKER or _rss_bytes() - start > RECYCLE_GROWTH
        conn.send_bytes(reply + (b"R" if retire else b"-"))
        if retire:
            return


_context = multiprocessing.get_context("forkserver")
_context.set_forkserver_preload(["app.validation", "trimesh"])


class _Worker:
    def __init__(self, limits: Limits):
        self.conn, child = _context.Pipe(duplex=True)
        self.process = _context.Process(target=_worker_main, args=(child, limits), daemon=True,
                                        name="shaded-validate")
        self.process.start()
        child.close()

    def exchange(self, raw: bytes | bytearray, salt: Optional[str], model: Optional[type]) -> tuple[tuple, bool]:
        """Send one body and wait for its result (in an I/O thread): (result, retire)."""
        self.conn.send((salt, model))
        self.conn.send_bytes(raw)
        reply = self.conn.recv_bytes()
        return pickle.loads(memoryview(reply)[:-1]), reply[-1:] == b"R"

    def stop(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(5)
        self.conn.close()


class ValidationPool:
    """`workers` processes, at most `queue_size` validations waiting for one, `timeout_s` each."""

    def __init__(self, workers: int, queue_size: int, timeout_s: float, limits: Limits):
        self.workers, self.queue_size, self.timeout_s, self.limits = workers, queue_size, timeout_s, limits
        self._io = concurrent.futures.ThreadPoolExecutor(workers + 2, thread_name_prefix="shaded-validate-io")
        self._idle: Optional[asyncio.Queue] = None
        self._all: set[_Worker] = set()
        self._waiting = 0
        self._closed = False
        self._spawning: set[asyncio.Task] = set()     # held, so that the tasks are not collected

    def start(self) -> None:
        """Fork the workers in the background (first use, or early to have them warm)."""
        if self._idle is None:
            self._idle = asyncio.Queue()
            for _ in range(self.workers):
                self._replace()

    def _replace(self) -> None:
        async def spawn():
            while not self._closed:
                try:
                    worker = await asyncio.get_running_loop().run_in_executor(self._io, _Worker, self.limits)
                except Exception:   # fork failed (out of memory, process limit): logged, tried again
                    log.exception("could not start a validation worker; trying again in 1 s")
                    await asyncio.sleep(1.0)
                    continue
                if self._closed:
                    worker.stop()
                    return
                self._all.add(worker)
                self._idle.put_nowait(worker)
                return
        self._spawning.add(task := asyncio.get_running_loop().create_task(spawn()))
        task.add_done_callback(self._spawning.discard)

    def _discard(self, worker: _Worker) -> None:
        self._all.discard(worker)
        asyncio.get_running_loop().run_in_executor(self._io, worker.stop)
        if not self._closed:
            self._replace()

    async def run(self, raw: bytes | bytearray, salt: Optional[str], model: Optional[type] = None) -> tuple:
        """validate_body(raw, salt, model) in a worker; one time limit for the wait and the work."""
        self.start()
        if self._waiting >= self.queue_size and self._idle.empty():
            raise ValidationBusy(f"{self.queue_size} large scenes are already waiting to be validated")
        loop = asyncio.get_running_loop()
        deadline = loop.time() + self.timeout_s
        late = ValidationTimeout(f"validating the scene passed its time limit of {self.timeout_s:g} s")
        self._waiting += 1
        try:
            worker = await asyncio.wait_for(self._idle.get(), self.timeout_s)
        except TimeoutError:
            raise late from None
        finally:
            self._waiting -= 1
        fut = loop.run_in_executor(self._io, worker.exchange, raw, salt, model)
        try:
            result, retire = await asyncio.wait_for(fut, max(deadline - loop.time(), 0.0))
        except TimeoutError:
            self._discard(worker)
            raise late from None
        except (EOFError, OSError) as exc:
            log.error("a validation worker stopped: %s (exit code %s)", type(exc).__name__, worker.process.exitcode)
            self._discard(worker)
            raise ValidatorFailed("the scene validator stopped") from None
        except BaseException:     # cancelled mid-exchange: the worker's next reply would be this one's
            self._discard(worker)
            raise
        if retire:
            self._discard(worker)
        else:
            self._idle.put_nowait(worker)
        return result

    def close(self) -> None:
        self._closed = True
        for worker in list(self._all):
            worker.stop()
        self._all.clear()
        self._io.shutdown(wait=False, cancel_futures=True)


class Validator:
    """What the routes call: the body's bytes in, a `Validated` out, off the loop whatever its size."""

    def __init__(self, workers: int, queue_size: int, timeout_s: float, limits: Limits):
        self.timeout_s = timeout_s
        self._threads = concurrent.futures.ThreadPoolExecutor(2, thread_name_prefix="shaded-validate")
        # The body reader's shape scans (app/body.py) run here, beside the small validations.
        self.scan_pool = concurrent.futures.ThreadPoolExecutor(2, thread_name_prefix="shaded-scan")
        self.pool = ValidationPool(workers, queue_size, timeout_s, limits)

    async def validate(self, raw: bytes | bytearray, etag_salt: Optional[str] = None,
                       model: Optional[type] = None) -> Validated:
        """The body's scene; with `model` (a request model with a `scene` field), the body validated as one."""
        t0 = time.perf_counter()
        if len(raw) <= INLINE_BYTES:
            job = asyncio.get_running_loop().run_in_executor(self._threads, validate_body, raw, etag_salt, model)
            try:
                result = await asyncio.wait_for(job, self.timeout_s)
            except TimeoutError:
                # A thread cannot be stopped; it finishes on its own (small bodies are bounded by the
                # shape scan and the model's budgets), the client is not kept waiting for it.
                raise ValidationTimeout(f"validating the scene passed its time limit of {self.timeout_s:g} s") from None
        else:
            result = await self.pool.run(raw, etag_salt, model)
        value, etag = _outcome(result)
        scene = value if model is None else value.scene
        return Validated(scene, etag, (time.perf_counter() - t0) * 1e3, None if model is None else value)

    def close(self) -> None:
        self.pool.close()
        self._threads.shutdown(wait=False, cancel_futures=True)
        self.scan_pool.shutdown(wait=False, cancel_futures=True)
