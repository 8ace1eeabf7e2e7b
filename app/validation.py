"""Parsing and validating scenes off the event loop: a thread for small bodies, worker processes for large ones.

JSON parsing, pydantic, Pillow and trimesh never run on the event loop. A thread
alone does not keep the loop responsive for large bodies: `json.loads` and
numpy's conversion of nested lists hold the GIL for their whole run (a 27 MB
body with a 2 M-face inline mesh: 1.6 s of `json.loads` and as much again in
the model, measured on the 2-core box the README's figures come from), so
bodies over INLINE_BYTES go to a bounded pool of worker processes
(app/workers.py): raw bytes in, the validated `Scene` (meshes and textures
decoded, private attributes and all) and its ETag pickled back, under one time
limit (past it the worker is killed and replaced: 504).
"""
from __future__ import annotations

import asyncio
import concurrent.futures
import dataclasses
import logging
import pickle
import time
import traceback
from typing import Any, Optional

from fastapi.exceptions import RequestValidationError

from renderer.limits import Limits
from renderer.scene import Scene

from . import error_format
from .body import parse_json, validate_scene
from .result_cache import scene_etag
from .workers import PoolBusy, PoolFailed, PoolTimeout, WorkerPool

log = logging.getLogger("shaded.validation")

# Bodies up to this many bytes are validated in a thread: their longest GIL-holding call
# (json.loads, ≈ 30 ms per MiB here) stays well under the 100 ms the event loop may wait.
INLINE_BYTES = 1 << 20

_OK, _INVALID, _FAILED = "ok", "invalid", "failed"
# Seconds a validation process takes per body byte, its worst kind of body (inline arrays: a 27 MB
# body with a 2 M-face mesh parses and validates in 3.2 s on the quiet 2-core box), times four for a
# box whose cores are busy rendering. A large body is refused with 503 when the estimated work of
# those admitted before it would keep it past the time limit, rather than answered 504 once it has.
SECONDS_PER_BODY_BYTE = 5e-7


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
    """A worker died or raised something that is not a validation error (503, logged)."""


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


def validate_job(header: tuple, raw: bytes) -> bytes:
    """A worker's job (app/workers.py): header (ETag salt, request model), the body in, the pickled result out."""
    salt, model = header
    return pickle.dumps(validate_body(raw, salt, model), protocol=pickle.HIGHEST_PROTOCOL)


class Validator:
    """What the routes call: the body's bytes in, a `Validated` out, off the loop whatever its size."""

    def __init__(self, workers: int, queue_size: int, timeout_s: float, limits: Limits):
        self.timeout_s = timeout_s
        self._threads = concurrent.futures.ThreadPoolExecutor(2, thread_name_prefix="shaded-validate")
        # The body reader's shape scans (app/body.py) run here, beside the small validations.
        self.scan_pool = concurrent.futures.ThreadPoolExecutor(2, thread_name_prefix="shaded-scan")
        self.pool = WorkerPool("validate", "app.validation:validate_job", workers, queue_size, timeout_s, limits,
                               decode=pickle.loads)
        self._backlog_s = 0.0       # estimated seconds of the large bodies admitted and not yet done
        error_format.prepare()      # the first invalid scene's 422 does not wait for the schema it is said in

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
            estimate = len(raw) * SECONDS_PER_BODY_BYTE
            if (self._backlog_s + estimate) / self.pool.workers > self.timeout_s and self._backlog_s > 0:
                raise ValidationBusy(f"the large scenes already admitted would keep this one past the validation "
                                     f"time limit of {self.timeout_s:g} s")
            self._backlog_s += estimate
            try:
                result = await self.pool.run((etag_salt, model), raw)
            except PoolBusy:
                raise ValidationBusy(f"{self.pool.queue_size} large scenes are already waiting to be validated") \
                    from None
            except PoolTimeout:
                raise ValidationTimeout(f"validating the scene passed its time limit of {self.timeout_s:g} s") \
                    from None
            except PoolFailed:
                raise ValidatorFailed("the scene validator failed") from None
            finally:
                self._backlog_s -= estimate
        value, etag = _outcome(result)
        scene = value if model is None else value.scene
        return Validated(scene, etag, (time.perf_counter() - t0) * 1e3, None if model is None else value)

    def close(self) -> None:
        self.pool.close()
        self._threads.shutdown(wait=False, cancel_futures=True)
        self.scan_pool.shutdown(wait=False, cancel_futures=True)
