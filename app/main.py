"""The ASGI application: `uvicorn app.main:app` serves it."""
from __future__ import annotations

import contextlib
import gc

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi

from renderer.limits import set_limits
from renderer.scene import Scene

from . import metrics as metrics_registry
from .body import BodyBudget
from .memory_ledger import Ledger, in_flight_budget
from .middleware import RequestContext
from .priority import prefer_the_loop
from .recycle import supervised
from .render_service import RenderService
from .result_cache import ResultCache
from .schema_limits import apply_limits
from .routes import animation, api_docs, compare, health, metrics, playground, presets, probe, render, scenes
from .settings import Settings, get_settings
from .validation import Validator

# The cyclic collector's thresholds after start-up (gc.set_threshold; Python's are 700, 10, 10).
GC_THRESHOLDS = (10_000, 20, 100)

DESCRIPTION = """\
shaded renders shaded images of 3D scenes: POST a JSON scene (camera, lights,
materials, shading mode, textures, shadows) to `/render` and get a PNG back.
The lighting is the classic local illumination model (ambient, Lambert
diffuse, Phong or Blinn-Phong specular, point, directional and spot lights)
evaluated with flat, Gouraud or Phong shading. Every field of the `Scene`
schema has a default, so `{"objects": [{"shape": "sphere"}]}` is a complete
scene.
"""


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or get_settings()

    @contextlib.asynccontextmanager
    async def lifespan(app: FastAPI):
        set_limits(settings.limits())
        app.state.render = RenderService(settings)     # the render queue, the encoder, the reference pool
        app.state.result_cache = ResultCache(settings.result_cache_bytes)
        app.state.body_budget = BodyBudget(settings.body_buffer_bytes)
        app.state.memory = Ledger(in_flight_budget(settings)[0])   # shared by the pod's workers
        app.state.validator = Validator(settings.validation_workers, settings.validation_queue_size,
                                        settings.validation_timeout_s, settings.limits())
        if supervised():    # `shaded serve`: the first large body finds its worker up
            app.state.validator.pool.start()
        # The objects made at start-up (≈ 80,000: routes, models, schemas, the renderer) live as long
        # as the process; frozen, the cyclic collector no longer walks them, and a full collection
        # stops the event loop for well under a millisecond instead of ≈ 70 ms. (Collected first,
        # so that only live objects are frozen.) Full collections are also made rarer: 5,000 open
        # connections are ≈ 100,000 objects that one walks in 30-90 ms, and requests make little
        # cyclic garbage (their objects go when their last reference does).
        gc.collect()
        gc.freeze()
        gc.set_threshold(*GC_THRESHOLDS)
        prefer_the_loop()       # the GIL's switch interval (app/priority.py)
        try:
            yield
        finally:
            app.state.validator.close()
            app.state.render.close()
            app.state.memory.close()
            metrics_registry.worker_exited()

    # /docs and /redoc from assets served here, never a CDN (app/routes/api_docs.py). Each operationId
    # is its route function's name (`render`, `render_compare`): the names generated clients call.
    # No trailing-slash redirects from the router: it builds Location from the Host header
    # (app/middleware.py answers them with a relative Location).
    app = FastAPI(title="shaded", version="0.1.0", description=DESCRIPTION, lifespan=lifespan,
                  docs_url=None, redoc_url=None, generate_unique_id_function=lambda route: route.name,
                  redirect_slashes=False)
    app.state.settings = settings
    app.include_router(render.router)
    app.include_router(compare.router)
    app.include_router(probe.router)
    app.include_router(animation.router)
    app.include_router(scenes.router)
    app.include_router(health.router)
    app.include_router(presets.router)
    # The playground: GET / and its assets under /static (no catch-all, so API routes keep priority).
    app.include_router(playground.router)
    app.mount("/static", playground.FILES, name="static")
    app.include_router(metrics.router)
    api_docs.mount(app)
    app.add_middleware(RequestContext)

    def openapi() -> dict:
        if app.openapi_schema is None:
            schema = get_openapi(title=app.title, version=app.version, description=app.description,
                                 routes=app.routes)
            scene_schema = Scene.model_json_schema(ref_template="#/components/schemas/{model}")
            components = schema.setdefault("components", {}).setdefault("schemas", {})
            components.update(scene_schema.pop("$defs", {}))
            components["Scene"] = scene_schema
            apply_limits(components, settings)
            app.openapi_schema = schema
        return app.openapi_schema

    app.openapi = openapi
    return app


app = create_app()
