"""Typed dependencies shared by the routes.

They are coroutines on purpose: FastAPI runs a plain `def` dependency in
its thread pool, a thread hop on every request for what is an attribute
read.
"""
from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from .render_queue import RenderQueue
from .settings import Settings


async def get_queue(request: Request) -> RenderQueue:
    return request.app.state.queue


async def get_app_settings(request: Request) -> Settings:
    """The settings the app was created with (`create_app(settings)`)."""
    return request.app.state.settings


QueueDep = Annotated[RenderQueue, Depends(get_queue)]
SettingsDep = Annotated[Settings, Depends(get_app_settings)]
