"""Typed dependencies shared by the routes.

They are coroutines on purpose: FastAPI runs a plain `def` dependency in
its thread pool, a thread hop on every request for what is an attribute
read.
"""
from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from .render_service import RenderService
from .settings import Settings


async def get_render_service(request: Request) -> RenderService:
    """The application's render service (the queue, the encoder, the reference pool), made by its lifespan."""
    return request.app.state.render


async def get_app_settings(request: Request) -> Settings:
    """The settings the app was created with (`create_app(settings)`)."""
    return request.app.state.settings


RenderDep = Annotated[RenderService, Depends(get_render_service)]
SettingsDep = Annotated[Settings, Depends(get_app_settings)]
