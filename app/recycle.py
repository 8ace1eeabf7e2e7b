"""Recycling this worker process when its renderer cannot recover in place.

A render thread that hangs inside the GL driver cannot be killed: the
watchdog gives up on it and starts another, but the abandoned one keeps its
context (and its memory) until it returns, which may be never. Once
`max_abandoned_threads` of them are alive at once, the worker exits so that
its supervisor starts a fresh one: `shaded serve` always runs uvicorn's
process supervisor (`uvicorn.supervisors.Multiprocess`, one worker too),
which restarts a worker that ends. The listening socket belongs to the
supervisor, so connections made meanwhile wait in its backlog.

A process that nothing would restart (the test client, plain `uvicorn
app.main:app`) is not exited: its /healthz answers 503 until the hung
threads finish, for an orchestrator's liveness probe to act on.
"""
from __future__ import annotations

import logging
import multiprocessing
import os
import signal
import threading

log = logging.getLogger("shaded.render")

_started = threading.Event()


def supervised() -> bool:
    """Whether a parent process restarts this one when it ends (uvicorn starts workers with multiprocessing)."""
    return multiprocessing.parent_process() is not None


def recycle_worker(reason: str, grace_s: float) -> None:
    """End this worker for its supervisor to replace: a graceful shutdown, then a hard exit after `grace_s`.

    SIGTERM makes uvicorn stop accepting, finish the answers in flight and run
    the lifespan's shutdown; a wedged thread that keeps the interpreter from
    exiting is cut short by `os._exit` once `grace_s` has passed. Called once
    per process; later calls do nothing.
    """
    if _started.is_set():
        return
    _started.set()
    log.error(f"recycling this worker process: {reason}", extra={"event": "worker_recycle"})
    threading.Thread(target=_hard_exit, args=(grace_s,), name="shaded-recycle", daemon=True).start()
    os.kill(os.getpid(), signal.SIGTERM)


def _hard_exit(grace_s: float) -> None:
    threading.Event().wait(grace_s)
    log.error(f"the graceful shutdown did not end within {grace_s:g} s: exiting now",
              extra={"event": "worker_recycle"})
    logging.shutdown()
    os._exit(1)
