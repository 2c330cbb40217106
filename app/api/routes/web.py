"""The dashboard: the page at ``/`` and its static files, plotly.js from the plotly package.

The page is plain HTML and JavaScript modules (no build step) that call only the public JSON
API; nothing is fetched from outside the service. None of these routes is in the OpenAPI
schema: they are not part of the JSON contract.
"""

from pathlib import Path

import plotly
from fastapi import APIRouter, HTTPException, status
from fastapi.responses import FileResponse

from app.api.strict_json import StrictJSONRoute

WEB_DIR = Path(__file__).resolve().parents[2] / "web"
"""The dashboard's files: index.html, its JavaScript modules and its style sheet."""

PLOTLY_JS = Path(plotly.__file__).resolve().parent / "package_data" / "plotly.min.js"
"""plotly.js as bundled by the ``plotly`` Python package, served so the page works offline."""

MEDIA_TYPES = {".html": "text/html", ".js": "text/javascript", ".css": "text/css"}

router = APIRouter(route_class=StrictJSONRoute, include_in_schema=False)


@router.get("/")
def index() -> FileResponse:
    """The dashboard page."""
    return FileResponse(WEB_DIR / "index.html", media_type=MEDIA_TYPES[".html"])


@router.get("/web/plotly.min.js")
def plotly_js() -> FileResponse:
    """plotly.js, from the installed plotly package."""
    return FileResponse(PLOTLY_JS, media_type=MEDIA_TYPES[".js"])


@router.get("/web/{name}")
def static_file(name: str) -> FileResponse:
    """One of the dashboard's own files, by name (no sub-folders)."""
    path = WEB_DIR / name
    if path.suffix not in MEDIA_TYPES or path.resolve().parent != WEB_DIR or not path.is_file():
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"no dashboard file {name!r}")
    return FileResponse(path, media_type=MEDIA_TYPES[path.suffix])
