"""CPU priorities: the event loop first, the heavy work that does not need the GIL after it.

The worker processes (validation, encoding: app/workers.py) and llvmpipe's
rasteriser threads run BACKGROUND_NICENESS lower than the server. Alone on
the cores they run as fast as ever; when they compete with the event loop
(llvmpipe alone keeps every core busy during a large draw), the loop gets a
core first, so that /healthz and the other cheap answers do not wait behind
them. Python threads of the server keep its priority: one that held the GIL
while the system preferred other work would stall the loop the longer.
"""
from __future__ import annotations

import os
from pathlib import Path

# 5 nice levels: about a third of the CPU share of the loop when both want a core.
BACKGROUND_NICENESS = 5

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
