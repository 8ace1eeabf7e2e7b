"""Memory admitted like time: one budget for every worker process of the pod, held in a shared ledger.

Each request reserves its estimated peak (renderer/memory.py) before the
work it bounds — the body's stage before a byte is read, the render's
once the scene has validated — and gives it back when that work is done.
What does not fit waits up to `memory_wait_s` for others to finish, then is
answered 503 with Retry-After; what could not fit even alone is a 422. So a
burst of heavy requests queues instead of waking the OOM killer.

The budget is what the pod's limit leaves for requests in flight:

    limit = workers × (WORKER_BASELINE + caches) + VALIDATOR_BASELINE × validation workers
            + in-flight budget + headroom

where the limit is the container's own (the cgroup's memory.max, or v1's
memory.limit_in_bytes), or `memory_limit_bytes`, or the machine's memory;
docs/operations.md works it through for the manifests in deploy/.

The ledger is a small file that `shaded serve` creates before its workers
start (SHADED_MEMORY_LEDGER names it) with one slot per process: a slot
holds its process id and the bytes it has reserved, a reservation takes an
exclusive lock on the file, sums the slots of living processes and adds to
its own. A worker that dies (killed, recycled) leaves a slot whose process
is gone: it counts as empty, so its reservations are never leaked.
"""
from __future__ import annotations

import asyncio
import contextlib
import fcntl
import mmap
import os
import struct
import tempfile
import threading
import time
from pathlib import Path
from typing import AsyncIterator, Optional

from fastapi import HTTPException
from fastapi.exceptions import RequestValidationError

from . import metrics
from .workers import trim_heap

ENV = "SHADED_MEMORY_LEDGER"
SLOTS = 256
_SLOT = struct.Struct("<qq")          # pid, reserved bytes
# Measured resident memory of a process before any request (`shaded serve`, llvmpipe): a render
# worker with its GL context and imports, a validation worker; and the supervisor.
WORKER_BASELINE = 200 << 20
VALIDATOR_BASELINE = 110 << 20
SUPERVISOR_BASELINE = 60 << 20
POLL_S = 0.02


def container_limit() -> Optional[int]:
    """The cgroup's memory limit in bytes (v2, else v1), or None where there is none."""
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(path).read_text().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) < (1 << 60):
            return int(text)
    return None


def machine_memory() -> int:
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def in_flight_budget(settings) -> tuple[int, dict]:
    """(bytes the pod admits for requests in flight, the arithmetic's terms by name)."""
    limit = settings.memory_limit_bytes or container_limit() or machine_memory()
    caches = (settings.geometry_cache_bytes + settings.texture_cache_bytes + settings.program_cache_bytes
              + settings.framebuffer_cache_bytes + settings.shadow_cache_bytes + settings.result_cache_bytes)
    terms = {"limit": limit, "workers": settings.workers, "worker_baseline": WORKER_BASELINE, "caches": caches,
             "validators": settings.workers * settings.validation_workers, "validator_baseline": VALIDATOR_BASELINE,
             "supervisor": SUPERVISOR_BASELINE, "headroom": int(limit * settings.memory_headroom)}
    fixed = (settings.workers * (WORKER_BASELINE + caches) + terms["validators"] * VALIDATOR_BASELINE
             + SUPERVISOR_BASELINE + terms["headroom"])
    terms["in_flight"] = max(limit - fixed, 0)
    return terms["in_flight"], terms


def create_ledger(folder: Optional[str] = None) -> str:
    """A new ledger file of SLOTS empty slots; its path (set it in SHADED_MEMORY_LEDGER for the workers)."""
    fd, path = tempfile.mkstemp(prefix="shaded-memory-", dir=folder)
    os.write(fd, b"\0" * (SLOTS * _SLOT.size))
    os.close(fd)
    return path


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


# A reservation at least this large hands the freed heap back to the system when it ends.
TRIM_AFTER_BYTES = 64 << 20


class MemoryRefused(RuntimeError):
    """The request's peak did not fit the budget in time."""


class Ledger:
    """Reservations of this process in the pod's shared ledger."""

    def __init__(self, budget: int, path: Optional[str] = None):
        self.budget = budget
        # A ledger of its own (no pod's path given): this process made the file, and removes it.
        self._owned = not (path or os.environ.get(ENV))
        self.path = path or os.environ.get(ENV) or create_ledger()
        self._fd = os.open(self.path, os.O_RDWR)
        self._map = mmap.mmap(self._fd, SLOTS * _SLOT.size)
        self._slot: Optional[int] = None
        self._threads = threading.Lock()

    @contextlib.contextmanager
    def _locked(self):
        with self._threads:
            fcntl.flock(self._fd, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(self._fd, fcntl.LOCK_UN)

    def _read(self, i: int) -> tuple[int, int]:
        return _SLOT.unpack_from(self._map, i * _SLOT.size)

    def _mine(self) -> int:
        """This process's slot, claimed on first use: an empty one, or one whose process is gone."""
        pid = os.getpid()
        if self._slot is not None and self._read(self._slot)[0] == pid:
            return self._slot
        for i in range(SLOTS):
            owner, _ = self._read(i)
            if owner == 0 or not _alive(owner):
                _SLOT.pack_into(self._map, i * _SLOT.size, pid, 0)
                self._slot = i
                return i
        raise MemoryRefused("the memory ledger has no free slot")

    def held(self) -> int:
        """Bytes reserved by every living process of the pod."""
        total = 0
        for i in range(SLOTS):
            owner, n = self._read(i)
            if owner and n and _alive(owner):
                total += n
        return total

    def try_reserve(self, n: int) -> bool:
        with self._locked():
            mine = self._mine()
            if self.held() + n > self.budget:
                return False
            pid, have = self._read(mine)
            _SLOT.pack_into(self._map, mine * _SLOT.size, pid, have + n)
            return True

    def release(self, n: int) -> None:
        with self._locked():
            mine = self._mine()
            pid, have = self._read(mine)
            _SLOT.pack_into(self._map, mine * _SLOT.size, pid, max(have - n, 0))

    @contextlib.asynccontextmanager
    async def hold(self, n: int, wait_s: float, retry_after_s: int, what: str, loc: tuple) -> AsyncIterator[None]:
        """Reserve `n` bytes for the block: waits up to `wait_s` for room, then 503; 422 when `n` passes
        the whole budget (loc: the field the error names). The lock is held for microseconds, on a
        thread, so the event loop never waits on another process's reservation."""
        if n > self.budget:
            raise RequestValidationError([{
                "type": "memory_too_large", "loc": loc,
                "msg": f"{what} is estimated to need {n / 2**20:.0f} MiB at its peak; this deployment admits "
                       f"at most {self.budget / 2**20:.0f} MiB of requests in flight (docs/operations.md: memory)"}])
        deadline = time.monotonic() + wait_s
        while not await asyncio.to_thread(self.try_reserve, n):
            if time.monotonic() >= deadline:
                metrics.REJECTED.labels("memory").inc()
                raise HTTPException(503, f"{what} needs {n / 2**20:.0f} MiB at its peak and the requests in "
                                         "flight hold the rest of this deployment's memory: try again",
                                    headers={"Retry-After": str(retry_after_s)})
            await asyncio.sleep(POLL_S)
        try:
            yield
        finally:
            await asyncio.to_thread(self.release, n)
            if n >= TRIM_AFTER_BYTES:
                # A large request's buffers, freed, stay in the allocator's arenas (glibc keeps free
                # pages of a thread's arena and raises its mmap threshold after a large free): hand
                # them back, so that the worker's memory is what it holds (bench/soak measures it).
                await asyncio.to_thread(trim_heap)

    def close(self) -> None:
        with contextlib.suppress(Exception):
            with self._locked():
                if self._slot is not None and self._read(self._slot)[0] == os.getpid():
                    _SLOT.pack_into(self._map, self._slot * _SLOT.size, 0, 0)
        self._map.close()
        os.close(self._fd)
        if self._owned:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self.path)
