"""The render service of one application: the render queue, the encoder and the reference pool.

`create_app`'s lifespan makes one and keeps it in `app.state.render`; routes
reach it through `deps.RenderDep`. `render` maps the queue's outcomes to HTTP
errors and returns one shape, `RenderOutcome`, whatever it is asked.
"""
from __future__ import annotations

import dataclasses
import time
from typing import Callable, Optional

from fastapi import HTTPException

from renderer.pipeline import Frame
from renderer.scene import Scene

from . import metrics
from .encoder import Encoder
from .http_errors import unavailable
from .recycle import supervised
from .references import References
from .render_queue import QueueFull, RenderFailed, RenderQueue, RenderThreadStopped, RenderTimeout
from .settings import Settings


@dataclasses.dataclass(frozen=True)
class RenderOutcome:
    """A frame rendered through the queue.

    frame.pixels is (height, width, 3 or 4) uint8; queue_ms is the time it
    waited for the render thread; body and encode_ms are the encoded image
    and its encode time when the encode ran on the render thread (None and 0
    otherwise).
    """
    frame: Frame
    queue_ms: float
    body: Optional[bytes] = None
    encode_ms: float = 0.0


class RenderService:
    def __init__(self, settings: Settings):
        self.settings = settings
        self.queue = RenderQueue(settings.queue_size, settings.render_timeout_s, settings.hang_timeout_s,
                                 settings.max_renders_per_context, max_abandoned=settings.max_abandoned_threads)
        self.encoder = Encoder(settings.encoder_queue_size, settings.encode_timeout_s, settings.limits())
        self.references = References(settings)
        if supervised():    # `shaded serve`: the first slow encode finds its worker up
            self.encoder.pool.start()

    async def render(self, scene: Scene, encode: Optional[Callable[[Frame], bytes]] = None) -> RenderOutcome:
        """Render on the render thread (and with `encode`, frame → bytes, encode there after the frame),
        mapping the queue's states to HTTP errors: 503 full or failed, 504 past the time limit."""
        retry_after_s = self.settings.retry_after_s
        t0 = time.perf_counter()
        try:
            if encode is None:
                frame, body, encode_ms = await self.queue.render(scene), None, 0.0
            else:
                frame, body, encode_ms = await self.queue.render_encoded(scene, encode)
        except QueueFull as exc:
            metrics.QUEUE_REJECTED.inc()
            raise unavailable(exc, retry_after_s) from None
        except RenderFailed as exc:
            metrics.RENDER_FAILURES.inc()
            raise unavailable(exc, retry_after_s) from None
        except RenderThreadStopped as exc:
            raise unavailable(exc, retry_after_s) from None
        except RenderTimeout as exc:
            metrics.RENDER_TIMEOUTS.inc()
            raise HTTPException(504, str(exc)) from None
        wall = (time.perf_counter() - t0) * 1e3
        queue_ms = max(wall - sum(frame.timings.values()) - encode_ms, 0.0)
        for stage, ms in (("queue", queue_ms), *frame.timings.items()):
            metrics.STAGE_SECONDS.labels(stage).observe(ms / 1e3)
        return RenderOutcome(frame, queue_ms, body, encode_ms)

    def close(self) -> None:
        self.encoder.close()
        self.queue.close()
        self.references.close()
