"""GET /: the browser playground (plain HTML, CSS and JavaScript in the top-level `static/`).

The page and its assets are served by one StaticFiles app, so both answer
HEAD and conditional requests the same way (ETag, `If-None-Match` with a tag
or `*`: the file exists, so `*` matches and a GET gets 304).

Content policies: the page runs its own module scripts and style sheet only
(no inline script, handler or style attribute: static/*.js set styles through
the CSSOM), shows images from this origin, from `blob:` (rendered images) and
`data:` (the comparison images and the empty favicon), talks to this origin
only, and may not be framed; every asset carries a policy that allows nothing,
should one be opened as a document.
"""
from __future__ import annotations

from fastapi import APIRouter, Request, Response
from fastapi.staticfiles import StaticFiles

from renderer.package_data import package_folder

# Installed as `app/static/`; the top-level `static/` of a source checkout (renderer.package_data).
STATIC_DIR = package_folder("app", "static")

PAGE_POLICY = ("default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; "
               "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'")
ASSET_POLICY = "default-src 'none'; frame-ancestors 'none'"


class PlaygroundFiles(StaticFiles):
    """The playground's files, each with ASSET_POLICY unless its route sets another."""

    def file_response(self, *args, **kwargs) -> Response:
        response = super().file_response(*args, **kwargs)
        if response.status_code == 200:
            response.headers.setdefault("content-security-policy", ASSET_POLICY)
        return response


FILES = PlaygroundFiles(directory=STATIC_DIR)

router = APIRouter(tags=["playground"])


@router.get("/", include_in_schema=False)
async def playground(request: Request) -> Response:
    response = await FILES.get_response("index.html", request.scope)
    if response.status_code == 200:
        response.headers["content-security-policy"] = PAGE_POLICY
    return response
