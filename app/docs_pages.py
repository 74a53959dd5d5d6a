"""The API's documentation pages, /docs (Swagger UI) and /redoc (ReDoc), served from files
installed with the project, so that they work without internet.

FastAPI's own pages load Swagger UI and ReDoc from a CDN. The ``fastapi-offline`` package (a
dependency, MIT; it bundles Swagger UI, Apache-2.0, and ReDoc, MIT) ships those files; we use
only its files, mounted at /vendor/docs, with FastAPI's page builders pointed at them.
"""

from __future__ import annotations

import logging
from pathlib import Path

from fastapi import FastAPI, Request
from fastapi.openapi.docs import get_redoc_html, get_swagger_ui_html, get_swagger_ui_oauth2_redirect_html
from fastapi.responses import HTMLResponse, PlainTextResponse
from fastapi.staticfiles import StaticFiles

log = logging.getLogger(__name__)
ASSETS_URL = "/vendor/docs"
FILES = ("swagger-ui-bundle.js", "swagger-ui.css", "redoc.standalone.js", "favicon.png")


def assets_dir() -> Path | None:
    """The folder of the installed Swagger UI and ReDoc files; None when the package is missing."""
    try:
        import fastapi_offline
    except ImportError:
        return None
    d = Path(fastapi_offline.__file__).parent / "static"
    return d if all((d / f).is_file() for f in FILES) else None


def install_docs(app: FastAPI) -> None:
    """/docs and /redoc from the local files (the app is made with ``docs_url=None, redoc_url=None``)."""
    assets = assets_dir()
    if assets is None:  # an environment made before the dependency: say so rather than load a CDN
        log.warning("the API docs pages need the fastapi-offline package (pip install -e .)")

        @app.get("/docs", include_in_schema=False)
        @app.get("/redoc", include_in_schema=False)
        def no_docs() -> PlainTextResponse:
            return PlainTextResponse("The docs pages need the fastapi-offline package: reinstall the project "
                                     "(pip install -e .). The schema is at /openapi.json.", status_code=503)
        return

    app.mount(ASSETS_URL, StaticFiles(directory=assets), name="docs-assets")

    @app.get("/docs", include_in_schema=False)
    def swagger_ui(request: Request) -> HTMLResponse:
        root = request.scope.get("root_path", "")
        return get_swagger_ui_html(openapi_url=f"{root}{app.openapi_url}", title=f"{app.title} - Swagger UI",
                                   oauth2_redirect_url=f"{root}{app.swagger_ui_oauth2_redirect_url}",
                                   swagger_js_url=f"{root}{ASSETS_URL}/swagger-ui-bundle.js",
                                   swagger_css_url=f"{root}{ASSETS_URL}/swagger-ui.css",
                                   swagger_favicon_url=f"{root}{ASSETS_URL}/favicon.png",
                                   swagger_ui_parameters=app.swagger_ui_parameters)

    @app.get(app.swagger_ui_oauth2_redirect_url, include_in_schema=False)
    def swagger_ui_redirect() -> HTMLResponse:
        return get_swagger_ui_oauth2_redirect_html()

    @app.get("/redoc", include_in_schema=False)
    def redoc(request: Request) -> HTMLResponse:
        root = request.scope.get("root_path", "")
        return get_redoc_html(openapi_url=f"{root}{app.openapi_url}", title=f"{app.title} - ReDoc",
                              redoc_js_url=f"{root}{ASSETS_URL}/redoc.standalone.js",
                              redoc_favicon_url=f"{root}{ASSETS_URL}/favicon.png", with_google_fonts=False)
