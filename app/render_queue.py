"""The asyncio side of the render thread: await a frame without blocking the loop."""
from __future__ import annotations

import asyncio
import concurrent.futures
from typing import Optional

from renderer.worker import QueueFull, RenderThread, RenderThreadStopped
from renderer.scene import Scene

__all__ = ["RenderQueue", "QueueFull", "RenderTimeout", "RenderThreadStopped"]


class RenderTimeout(RuntimeError):
    """A render passed its time limit."""


class RenderQueue:
    def __init__(self, queue_size: int, timeout_s: float):
        self.thread = RenderThread(queue_size=queue_size)
        self.timeout_s = timeout_s
        self._encoder = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="shaded-encode")

    async def render(self, scene: Scene, timeout_s: Optional[float] = None):
        fut = self.thread.submit(scene)
        try:
            return await asyncio.wait_for(asyncio.wrap_future(fut), timeout_s or self.timeout_s)
        except asyncio.TimeoutError:
            fut.cancel()
            raise RenderTimeout(f"the render passed its time limit of {timeout_s or self.timeout_s:g} s") from None

    async def run_encoder(self, fn, *args):
        """Encode off the event loop (Pillow releases the GIL while compressing)."""
        return await asyncio.get_running_loop().run_in_executor(self._encoder, fn, *args)

    @property
    def depth(self) -> int:
        return self.thread.depth

    def close(self) -> None:
        self.thread.stop()
        self._encoder.shutdown(wait=True)
