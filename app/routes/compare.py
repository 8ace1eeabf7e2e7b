"""POST /render/compare: the GPU render against the exact float64 reference.

The GPU render goes through the render queue like /render; the reference
runs in the render service's bounded reference pool (app/references.py), so
the event loop never waits on either. Scenes over the reference's bounds get
a 422 naming the field, as do scenes whose meshes the reference prices past
its time limit once their hierarchies are built (overlapping triangles defeat
them); a full reference pool, or a reference render past its time limit, a
503 that says which.
"""
from __future__ import annotations

import asyncio
import base64
import time

from fastapi import APIRouter, Request

from renderer.encode import encode_image
from renderer.reference import reference_pair
from renderer.reference.heatmap import difference_image
from renderer.reference.metrics import compare
from renderer.reference.shadows import casting_lights
from renderer.scene import Output, Scene

from ..deps import RenderDep, SettingsDep
from ..openapi_responses import BODY_RESPONSES, CLIENT_GONE_RESPONSE, SCENE_BODY
from ..scene_request import validated_request

router = APIRouter(tags=["render"])

# Reference rays per pixel (a k×k grid) for the GPU's multisample counts.
SUPERSAMPLE = {1: 1, 2: 2, 4: 2, 8: 3}


def _data_uri(pixels) -> str:
    png = encode_image(pixels, Output())
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def _shadow_layer_scene(scene: Scene) -> Scene:
    out = scene.output.model_copy(update={"layer": "shadow", "samples": 1, "alpha": False})
    return scene.model_copy(update={"output": out})


@router.post("/render/compare", openapi_extra=SCENE_BODY, summary="Compare the GPU render with the exact reference",
             responses={**BODY_RESPONSES, **CLIENT_GONE_RESPONSE,
                        422: {"description": "Invalid scene, too big for the reference renderer, or priced past "
                                             "its time limit once its meshes' hierarchies are built."},
                        503: {"description": "A queue is full, or the reference passed its time limit."},
                        504: {"description": "The GPU render passed its time limit."}})
async def render_compare(request: Request, service: RenderDep, settings: SettingsDep) -> dict:
    """Render the scene on the GPU path and with the float64 reference; return both, the difference and metrics.

    Metrics are on the 0–1 scale (PSNR in dB): on all pixels and on the
    interior (silhouette, boundary and shadow-edge pixels masked). The reference is the exact surface
    (the limit of infinite tessellation); where a primitive is curved (sphere, cylinder, cone, torus),
    `same_tessellation` adds the reference, difference and metrics on the primitives' own polygons.
    """
    scene = (await validated_request(request, settings)).scene
    k = SUPERSAMPLE[scene.output.samples]
    refs = service.references
    refs.check_rays(scene, k)
    refs.check_triangles(scene)
    deadline = time.monotonic() + settings.reference_timeout_s

    async def reference():
        return await refs.run("compare a smaller scene", ("body",), reference_pair, scene, k, deadline,
                              refs.traces_polygons(scene))

    async def gpu():
        frame = (await service.render(scene, request=request)).frame
        shadow = None
        if casting_lights(scene) and scene.objects:
            shadow = (await service.render(_shadow_layer_scene(scene), request=request)).frame.pixels
        return frame, shadow

    (frame, shadow), (ref, same) = await asyncio.gather(gpu(), reference())
    result = compare(frame.pixels, ref, shadow)
    diff = difference_image(frame.pixels, ref.pixels)
    out = {
        "render": {"ms": float(sum(frame.timings.values())), "image": _data_uri(frame.pixels)},
        "reference": {"ms": float(ref.ms), "image": _data_uri(ref.pixels)},
        "difference": {"image": _data_uri(diff), "max_error": result.max_error},
        "metrics": result.as_dict(),
        "features": frame.features,
    }
    if same is not None:
        # Curved primitives: the reference above is their exact surface (what the tessellation costs);
        # this one their own polygons, in every shading mode (what rasterising them costs).
        tess = compare(frame.pixels, same, shadow)
        out["same_tessellation"] = {
            "reference": {"ms": float(same.ms), "image": _data_uri(same.pixels)},
            "difference": {"image": _data_uri(difference_image(frame.pixels, same.pixels)), "max_error": tess.max_error},
            "metrics": tess.as_dict()}
    return out
