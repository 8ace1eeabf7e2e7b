"""Bounded pools of worker processes, for the work that would hold the server's GIL too long.

A job is a function `job(header, payload) -> bytes` named by its import path:
the parent sends a small picklable header and a payload of bytes, the worker
answers with bytes. A pool runs at most `workers` jobs at once and lets at most
`queue_size` wait (PoolBusy beyond: 503); each job has one time limit for its
wait and its work, past which its worker is killed and replaced (PoolTimeout:
504); a worker that dies or raises is replaced too (PoolFailed, logged: 500).
A worker whose resident memory grew by more than RECYCLE_GROWTH over a job
(after handing freed heap back with malloc_trim) is replaced after answering,
so that the memory of a large job goes back to the system.

Workers are forked from a forkserver that has imported the jobs' modules, so a
replacement is ready in tens of milliseconds, and none inherits the server's
GL context or threads. They run below the event loop's priority
(app/priority.py) and with the service's limits installed. The parent's side
of each exchange (sending, receiving, decoding the answer) runs in an I/O
thread, never on the event loop.
"""
from __future__ import annotations

import asyncio
import concurrent.futures
import ctypes
import ctypes.util
import gc
import importlib
import logging
import multiprocessing
import os
import signal
import traceback
from typing import Any, Callable, Optional

from renderer.limits import Limits, set_limits

from .priority import BACKGROUND_NICENESS

log = logging.getLogger("shaded.workers")

# A worker whose resident memory grew by more than this over a job is replaced.
RECYCLE_GROWTH = 256 << 20
# ... and every worker after this many jobs, whatever its memory.
MAX_JOBS_PER_WORKER = 1000

_context = multiprocessing.get_context("forkserver")
_context.set_forkserver_preload(["app.validation", "app.encoder", "trimesh"])
_libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")


def trim_heap() -> None:
    """Hand the allocator's freed heap back to the system (glibc's malloc_trim)."""
    _libc.malloc_trim(0)
_OK, _FAILED = b"+", b"!"
_STAY, _RETIRE = b"-", b"R"


class PoolBusy(RuntimeError):
    """Every worker is busy and the waiting line is full."""


class PoolTimeout(RuntimeError):
    """A job passed its time limit; its worker was killed."""


class PoolFailed(RuntimeError):
    """A worker died, or its job raised."""


def _rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def _worker_main(conn, job_path: str, limits: Limits) -> None:
    """A worker: (header, payload) in, the job's bytes and two flag bytes out, until the pipe closes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)     # the server's Ctrl-C is the server's to handle
    os.nice(BACKGROUND_NICENESS)
    set_limits(limits)
    module, _, name = job_path.partition(":")
    job = getattr(importlib.import_module(module), name)
    start = _rss_bytes()
    for done in range(1, MAX_JOBS_PER_WORKER + 1):
        try:
            header = conn.recv()
            payload = conn.recv_bytes()
        except EOFError:
            return
        try:
            reply, status = job(header, payload), _OK
        except Exception:  # the job's fault, never the client's: the parent logs it
            reply, status = traceback.format_exc().encode(), _FAILED
        del payload
        gc.collect()
        trim_heap()                   # hand freed heap back to the system before measuring
        retire = done == MAX_JOBS_PER_WORKER or _rss_bytes() - start > RECYCLE_GROWTH
        conn.send_bytes(reply + status + (_RETIRE if retire else _STAY))
        if retire:
            return


class _Worker:
    def __init__(self, name: str, job_path: str, limits: Limits):
        self.conn, child = _context.Pipe(duplex=True)
        self.process = _context.Process(target=_worker_main, args=(child, job_path, limits), daemon=True,
                                        name=f"shaded-{name}")
        self.process.start()
        child.close()

    def exchange(self, header: Any, payload, decode: Callable[[memoryview], Any]) -> tuple[bool, Any, bool]:
        """One job, in an I/O thread: (ok, the decoded answer or the traceback text, retire)."""
        self.conn.send(header)
        self.conn.send_bytes(payload)
        reply = memoryview(self.conn.recv_bytes())
        ok, retire = reply[-2:-1] == _OK, reply[-1:] == _RETIRE
        body = reply[:-2]
        return ok, (decode(body) if ok else bytes(body).decode(errors="replace")), retire

    def stop(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(5)
        self.conn.close()


class WorkerPool:
    """`workers` processes running `job_path`, at most `queue_size` jobs waiting, `timeout_s` each."""

    def __init__(self, name: str, job_path: str, workers: int, queue_size: int, timeout_s: float, limits: Limits,
                 decode: Callable[[memoryview], Any] = bytes):
        self.name, self.job_path, self.workers, self.queue_size = name, job_path, workers, queue_size
        self.timeout_s, self.limits, self.decode = timeout_s, limits, decode
        self._io = concurrent.futures.ThreadPoolExecutor(workers + 2, thread_name_prefix=f"shaded-{name}-io")
        self._idle: Optional[asyncio.Queue] = None
        self._all: set[_Worker] = set()
        self._waiting = 0
        self._closed = False
        self._forked = 0                              # workers started over the pool's life
        self._spawning: set[asyncio.Task] = set()     # held, so that the tasks are not collected

    def start(self) -> None:
        """Fork the workers in the background (first use, or early to have them warm)."""
        if self._idle is None:
            self._idle = asyncio.Queue()
            for _ in range(self.workers):
                self._replace()

    @property
    def starting(self) -> bool:
        """Started, and no worker has come up yet: a job now would spend its time limit waiting for the
        forkserver's imports (a second or more), so /readyz waits for this to turn False."""
        return self._idle is not None and not self._forked and not self._closed

    def _replace(self) -> None:
        async def spawn():
            while not self._closed:
                try:
                    worker = await asyncio.get_running_loop().run_in_executor(
                        self._io, _Worker, self.name, self.job_path, self.limits)
                except Exception:   # fork failed (out of memory, process limit): logged, tried again
                    log.exception(f"could not start a {self.name} worker; trying again in 1 s")
                    await asyncio.sleep(1.0)
                    continue
                if self._closed:
                    worker.stop()
                    return
                self._all.add(worker)
                self._forked += 1
                self._idle.put_nowait(worker)
                return
        self._spawning.add(task := asyncio.get_running_loop().create_task(spawn()))
        task.add_done_callback(self._spawning.discard)

    def _discard(self, worker: _Worker) -> None:
        self._all.discard(worker)
        asyncio.get_running_loop().run_in_executor(self._io, worker.stop)
        if not self._closed:
            self._replace()

    async def run(self, header: Any, payload) -> Any:
        """The job's decoded answer; one time limit for the wait and the work."""
        self.start()
        if self._waiting >= self.queue_size and self._idle.empty():
            raise PoolBusy(f"{self.queue_size} jobs are already waiting for a {self.name} worker")
        loop = asyncio.get_running_loop()
        deadline = loop.time() + self.timeout_s
        late = PoolTimeout(f"passed its time limit of {self.timeout_s:g} s")
        self._waiting += 1
        try:
            worker = await asyncio.wait_for(self._idle.get(), self.timeout_s)
        except TimeoutError:
            raise late from None
        finally:
            self._waiting -= 1
        fut = loop.run_in_executor(self._io, worker.exchange, header, payload, self.decode)
        try:
            ok, answer, retire = await asyncio.wait_for(fut, max(deadline - loop.time(), 0.0))
        except TimeoutError:
            self._discard(worker)
            raise late from None
        except (EOFError, OSError) as exc:
            log.error(f"a {self.name} worker stopped: {type(exc).__name__} (exit code {worker.process.exitcode})")
            self._discard(worker)
            raise PoolFailed(f"the {self.name} worker stopped") from None
        except BaseException:     # cancelled mid-exchange: the worker's next answer would be this one's
            self._discard(worker)
            raise
        if retire:
            self._discard(worker)
        else:
            self._idle.put_nowait(worker)
        if not ok:
            log.error(f"a {self.name} job failed:\n{answer}")
            raise PoolFailed(f"the {self.name} worker failed")
        return answer

    def close(self) -> None:
        self._closed = True
        for worker in list(self._all):
            worker.stop()
        self._all.clear()
        self._io.shutdown(wait=False, cancel_futures=True)
