"""Typed dependencies shared by the routes."""
from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from .render_queue import RenderQueue
from .settings import Settings, get_settings


def get_queue(request: Request) -> RenderQueue:
    return request.app.state.queue


QueueDep = Annotated[RenderQueue, Depends(get_queue)]
SettingsDep = Annotated[Settings, Depends(get_settings)]
