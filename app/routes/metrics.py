"""GET /metrics: Prometheus text exposition."""
from __future__ import annotations

from fastapi import APIRouter, Response

from .. import metrics
from ..deps import RenderDep

router = APIRouter(tags=["operations"])


@router.get("/metrics", summary="Prometheus metrics", response_class=Response,
            responses={200: {"description": "Prometheus text format.", "content": {"text/plain": {}}}})
async def get_metrics(service: RenderDep) -> Response:
    service.queue.publish_metrics()
    body, ctype = metrics.exposition()
    return Response(content=body, media_type=ctype)
