"""CPU priorities: the event loop first, the heavy work that does not need the GIL after it.

The worker processes (validation, encoding: app/workers.py) and llvmpipe's
rasteriser threads run BACKGROUND_NICENESS lower than the server. Alone on
the cores they run as fast as ever; when they compete with the event loop
(llvmpipe alone keeps every core busy during a large draw), the loop gets a
core first, so that /healthz and the other cheap answers do not wait behind
them. Python threads of the server keep its priority: one that held the GIL
while the system preferred other work would stall the loop the longer.

Between the server's own Python threads the interpreter decides: a thread
that runs Python code gives the GIL up only when another has waited for it
the switch interval (5 ms by default). The event loop gives it up at every
socket call and waits again each time: beside a render thread planning
10,000 geometries, twenty such hand-offs to a thread on a socket took 83 ms
(median) at 5 ms and 12 ms at 1 ms. The server sets SWITCH_INTERVAL_S
(`prefer_the_loop`).
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

# 5 nice levels: about a third of the CPU share of the loop when both want a core.
BACKGROUND_NICENESS = 5

# The longest a thread running Python code keeps the GIL from one that waits for it. Shorter costs
# the render thread a little (a switch is ≈ 5 µs): 1 ms keeps that under 1 %.
SWITCH_INTERVAL_S = 0.001

# Mesa names the rasteriser threads it starts with a context "llvmpipe-0", "llvmpipe-1", ...
_RASTERISER_PREFIX = "llvmpipe-"


def lower_rasteriser_threads() -> int:
    """Run this process's llvmpipe threads BACKGROUND_NICENESS lower (once each); how many there were.

    Linux keeps a nice value per thread. A GPU driver starts no such threads: nothing to do."""
    lowered = 0
    for task in Path("/proc/self/task").iterdir():
        try:
            if not (task / "comm").read_text().startswith(_RASTERISER_PREFIX):
                continue
            tid = int(task.name)
            if os.getpriority(os.PRIO_PROCESS, tid) == 0:
                os.setpriority(os.PRIO_PROCESS, tid, BACKGROUND_NICENESS)
            lowered += 1
        except (FileNotFoundError, ProcessLookupError):
            continue        # the thread ended between the listing and the reading
    return lowered


def prefer_the_loop() -> None:
    """Set the process's GIL switch interval to SWITCH_INTERVAL_S (module docstring)."""
    sys.setswitchinterval(SWITCH_INTERVAL_S)
