"""Admission: a scene validated and priced against the render-cost limit in one step.

The scene model (renderer.scene) checks its fields and the limits of
renderer.limits; what a scene would cost to render (renderer.cost) depends on
how the renderer plans its frame, so the model does not import it. Instead the
model's last validator calls the check it finds in the validation context
under `ADMIT` — after the limits, before any texture image is decoded — and
this module is where that check is put in. Every entry that takes a scene from
outside (the HTTP routes through app/body.py, the CLI, the library's
`renderer.render`) validates through `validate`; a request model around a
scene (app/probe_models.py, …) passes the context on to the scene inside it.
"""
from __future__ import annotations

from typing import Any, Optional, TypeVar

from pydantic import BaseModel

from .cost import check_cost, estimate
from .limits import get_limits
from .scene import Scene
from .scene.scene import ADMIT

M = TypeVar("M", bound=BaseModel)


def price(scene: Scene) -> None:
    """Raise a pydantic ValidationError naming the largest term where `scene` costs more than
    renderer.limits' `max_render_cost_s` (renderer.cost.check_cost)."""
    check_cost(scene, get_limits().max_render_cost_s)


def validate(data: Any, model: type[M] = Scene, priced: Optional[list[float]] = None) -> M:
    """`data` validated as `model` (a Scene, or a request model around one), every scene in it priced.

    `priced`, where given, gets each scene's estimated seconds appended, so that a caller who sums
    prices (an animation's frames) does not estimate the scenes again."""
    if priced is None:
        return model.model_validate(data, context={ADMIT: price})

    def price_and_keep(scene: Scene) -> None:
        cost = check_cost(scene, get_limits().max_render_cost_s)
        priced.append((cost if cost is not None else estimate(scene)).seconds)
    return model.model_validate(data, context={ADMIT: price_and_keep})
