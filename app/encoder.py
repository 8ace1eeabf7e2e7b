"""The encode stage: a bounded queue, a time limit, and admission by estimated cost.

Frames that encode fast (PNG `fast` and JPEG up to a megapixel) are encoded on
the render thread right after their readback (app/routes/render.py); every
other frame goes to the encoder, a worker process (app/workers.py): Pillow
keeps the GIL through parts of its work (about 60 ms of a 4096² WebP, the
event loop waiting all along), and a process can be stopped where a thread
cannot. An encode is admitted before its scene is rendered, so that no frame
is drawn that cannot be encoded in time:

- one that alone would pass the time limit is refused with 422 naming
  `output.compression` (or `output.format`);
- one that would wait behind more estimated work than the time limit leaves,
  or find `queue_size` encodes already admitted, gets 503 with a Retry-After
  of the backlog's estimated seconds.

Past its time limit (waiting included) an encode is answered 504 and the
encoder process is killed and replaced.
"""
from __future__ import annotations

import asyncio
import math
import threading
import time

import numpy as np

from renderer.encode import encode_image
from renderer.limits import Limits
from renderer.scene import Output

from .workers import PoolBusy, PoolFailed, PoolTimeout, WorkerPool

# Seconds per megapixel of each encoder (format, compression), from bench/encode_rates.py on a
# detailed 4096² frame (a checkered, noise-textured, shadowed scene) on the 2-core box the README's
# figures come from, the slowest of its runs rounded up: a 4096² WebP `small` prices at 1.7 s.
# JPEG has no compression knob. Four channels (output.alpha) cost a third more than three.
SECONDS_PER_MPIXEL = {
    ("png", "fast"): 0.005, ("png", "small"): 0.13,
    ("jpeg", "fast"): 0.006, ("jpeg", "small"): 0.006,
    ("webp", "fast"): 0.033, ("webp", "small"): 0.10,
}


def encode_cost_s(output: Output, width: int, height: int) -> float:
    """Estimated seconds to encode a width × height frame as `output` asks."""
    channels = 4 if output.alpha else 3
    return SECONDS_PER_MPIXEL[output.format, output.compression] * width * height / 1e6 * channels / 3


class EncodeTooSlow(ValueError):
    """The encode alone would pass the time limit (422); `loc` names the knob to turn."""

    def __init__(self, msg: str, loc: tuple):
        super().__init__(msg)
        self.loc = loc


class EncoderBusy(RuntimeError):
    """The encoder queue cannot take this encode in time (503); `retry_after_s` says when it may."""

    def __init__(self, msg: str, retry_after_s: int):
        super().__init__(msg)
        self.retry_after_s = retry_after_s


class EncodeTimeout(RuntimeError):
    """An encode passed its time limit (504)."""


class EncodeFailed(RuntimeError):
    """The encoder process died or raised (503, logged)."""


def encode_job(header: tuple, payload: bytes) -> bytes:
    """The encoder's job (app/workers.py): header (shape, rows reversed, output), the frame's bytes in,
    the image out. The frame travels as the readback's bytes, bottom row first (no copy to flip it)."""
    shape, reversed_rows, output = header
    pixels = np.frombuffer(payload, dtype=np.uint8).reshape(shape)
    return encode_image(pixels[::-1] if reversed_rows else pixels, output)


class Ticket:
    """An admitted encode's place in the queue: given to `Encoder.run` once, or dropped unused."""

    def __init__(self, encoder: "Encoder", cost_s: float):
        self._encoder, self.cost_s = encoder, cost_s
        self._held = True
        self.submitted = False

    def _release(self) -> None:
        if self._held:
            self._held = False
            self._encoder._leave(self.cost_s)

    def drop(self) -> None:
        """Give the place back if the encode never reached the encoder (a render failed first)."""
        if not self.submitted:
            self._release()


class Encoder:
    def __init__(self, queue_size: int, timeout_s: float, limits: Limits):
        self.queue_size, self.timeout_s = queue_size, timeout_s
        self.pool = WorkerPool("encode", "app.encoder:encode_job", 1, queue_size, timeout_s, limits)
        self._lock = threading.Lock()
        self.admitted = 0
        self.backlog_s = 0.0      # estimated seconds of the admitted encodes

    def admit(self, output: Output, width: int, height: int) -> Ticket:
        cost = encode_cost_s(output, width, height)
        if cost > self.timeout_s:
            knob = ("compression", "compression fast") if output.format != "jpeg" else ("format", "another format")
            raise EncodeTooSlow(
                f"encoding a {width}×{height} {output.format.upper()} at compression {output.compression} takes about "
                f"{cost:.0f} s here, over the encoder's time limit of {self.timeout_s:g} s; ask for {knob[1]} "
                "or a smaller image", ("body", "output", knob[0]))
        with self._lock:
            if self.admitted >= self.queue_size or self.backlog_s + cost > self.timeout_s:
                wait = max(math.ceil(self.backlog_s), 1)
                raise EncoderBusy(f"the encoder queue is full ({self.admitted} encodes, about {self.backlog_s:.0f} s "
                                  "of work); retry shortly", wait)
            self.admitted += 1
            self.backlog_s += cost
        return Ticket(self, cost)

    def _leave(self, cost: float) -> None:
        with self._lock:
            self.admitted -= 1
            self.backlog_s = max(self.backlog_s - cost, 0.0)

    async def run(self, ticket: Ticket, pixels: np.ndarray, output: Output) -> tuple[bytes, float]:
        """Encode uint8 pixels (h, w, 3 or 4), row 0 at the top, in the encoder process: (bytes, ms).

        The time limit covers the wait and the work; the ticket's place is given back when the
        encode ends, answered or stopped."""
        t0 = time.perf_counter()
        ticket.submitted = True
        rows = pixels[::-1]         # a readback is bottom row first: the flipped view is contiguous
        reversed_rows = rows.flags.c_contiguous
        frame = rows if reversed_rows else await asyncio.to_thread(np.ascontiguousarray, pixels)
        try:
            body = await self.pool.run((pixels.shape, reversed_rows, output), frame.reshape(-1))
        except PoolTimeout:
            raise EncodeTimeout(f"the encode passed its time limit of {self.timeout_s:g} s") from None
        except PoolBusy:
            raise EncoderBusy("the encoder queue is full; retry shortly", max(math.ceil(self.backlog_s), 1)) from None
        except PoolFailed:
            raise EncodeFailed("the encoder failed") from None
        finally:
            ticket._release()
        return body, (time.perf_counter() - t0) * 1e3

    def close(self) -> None:
        self.pool.close()
