"""GET /: the browser playground (plain HTML, CSS and JavaScript in the top-level `static/`)."""
from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import FileResponse

from renderer.package_data import package_folder

# Installed as `app/static/`; the top-level `static/` of a source checkout (renderer.package_data).
STATIC_DIR = package_folder("app", "static")

router = APIRouter(tags=["playground"])


@router.get("/", include_in_schema=False)
async def playground() -> FileResponse:
    return FileResponse(STATIC_DIR / "index.html", media_type="text/html")
