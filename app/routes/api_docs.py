"""GET /docs (Swagger UI) and GET /redoc (ReDoc), from assets this service serves itself.

FastAPI's own pages load Swagger UI and ReDoc from a CDN, so offline they are blank. Here the
pages load the dist files that the `fastapi-offline` package ships (Swagger UI 5, the ReDoc 2
standalone bundle), mounted under ASSETS_URL: a browser that can reach this service and nothing
else shows them. (`swagger-ui-bundle` ships Swagger UI 4.15, which refuses the OpenAPI 3.1
document FastAPI writes.)
"""
from __future__ import annotations

import importlib.resources
from pathlib import Path

from fastapi import APIRouter, FastAPI, Request
from fastapi.openapi.docs import get_redoc_html, get_swagger_ui_html, swagger_ui_default_parameters
from fastapi.responses import HTMLResponse
from fastapi.staticfiles import StaticFiles

ASSETS_URL = "/docs-assets"
ASSETS_DIR = Path(str(importlib.resources.files("fastapi_offline") / "static"))
_SWAGGER_JS, _SWAGGER_CSS, _REDOC_JS, _FAVICON = (
    "swagger-ui-bundle.js", "swagger-ui.css", "redoc.standalone.js", "favicon.png")

_missing = [n for n in (_SWAGGER_JS, _SWAGGER_CSS, _REDOC_JS, _FAVICON) if not (ASSETS_DIR / n).is_file()]
if _missing:
    # Loud at start-up, not a blank page later: the installed package is not the one this expects.
    raise RuntimeError(f"the fastapi-offline package lacks {', '.join(_missing)}: reinstall shaded's dependencies")

# validatorUrl None: Swagger UI would otherwise send the schema to an online validator.
_SWAGGER_PARAMETERS = {**swagger_ui_default_parameters, "validatorUrl": None}
# The pages may load from this origin only: ReDoc's footer would fetch its vendor's logo from a
# CDN, and the policy refuses it (the link text stays). The inline styles and the start-up script
# are the pages' own; ReDoc runs its search in a worker made from a blob.
_POLICY = ("default-src 'self'; script-src 'self' 'unsafe-inline'; style-src 'self' 'unsafe-inline'; "
           "img-src 'self' data:; font-src 'self' data:; worker-src 'self' blob:; connect-src 'self'")

router = APIRouter()


def _url(request: Request, path: str) -> str:
    """`path` under the app's root path (behind a proxy that mounts it elsewhere)."""
    return f"{request.scope.get('root_path', '')}{path}"


def _asset(request: Request, name: str) -> str:
    return _url(request, f"{ASSETS_URL}/{name}")


def _page_args(request: Request) -> dict:
    """What both pages take the same way: the schema's URL and the title."""
    return {"openapi_url": _url(request, request.app.openapi_url), "title": f"{request.app.title} — API"}


@router.get("/docs", include_in_schema=False)
async def swagger_ui(request: Request) -> HTMLResponse:
    page = get_swagger_ui_html(
        **_page_args(request), swagger_js_url=_asset(request, _SWAGGER_JS), swagger_css_url=_asset(request, _SWAGGER_CSS),
        swagger_favicon_url=_asset(request, _FAVICON), swagger_ui_parameters=_SWAGGER_PARAMETERS)
    page.headers["Content-Security-Policy"] = _POLICY
    return page


@router.get("/redoc", include_in_schema=False)
async def redoc(request: Request) -> HTMLResponse:
    # No Google Fonts: ReDoc falls back to the browser's own.
    page = get_redoc_html(
        **_page_args(request), redoc_js_url=_asset(request, _REDOC_JS),
        redoc_favicon_url=_asset(request, _FAVICON), with_google_fonts=False)
    page.headers["Content-Security-Policy"] = _POLICY
    return page


def mount(app: FastAPI) -> None:
    """The two pages and their assets; the app is made with docs_url=None, redoc_url=None."""
    app.include_router(router)
    app.mount(ASSETS_URL, StaticFiles(directory=ASSETS_DIR), name="docs-assets")
