"""GET /metrics: Prometheus text exposition."""
from __future__ import annotations

from fastapi import APIRouter, Response

from .. import metrics
from ..deps import QueueDep

router = APIRouter(tags=["operations"])


@router.get("/metrics", summary="Prometheus metrics", response_class=Response,
            responses={200: {"description": "Prometheus text format.", "content": {"text/plain": {}}}})
async def get_metrics(queue: QueueDep) -> Response:
    metrics.QUEUE_DEPTH.set(queue.depth)
    queue.observer.observe(queue.thread)
    body, ctype = metrics.exposition()
    return Response(content=body, media_type=ctype)
