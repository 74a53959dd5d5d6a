"""Application factory: the REST API under /api, the dashboard at /, the 3D viewer beside it."""

from __future__ import annotations

import logging
import threading
from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware
from fastapi.responses import FileResponse
from fastapi.staticfiles import StaticFiles

from app.api.errors import install_error_handlers
from app.api.limits import BodySizeLimit
from app.api.security import EdgeGuard, TokenGuard, default_hosts, server_token, viewer_origin
from app.api.routes import fits, gallery, health, models, presets, report, scale, simulations, sweeps, traces, viewer
from app.docs_pages import install_docs
from app.jobs import JobManager
from app.settings import Settings, get_settings
from app.store import check_store

STATIC_DIR = Path(__file__).resolve().parents[1] / "static"


def _plotly_js() -> Path:
    import plotly
    return Path(plotly.__file__).parent / "package_data" / "plotly.min.js"


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or get_settings()
    # A damaged store ends the start here with one line (app.store.StoreDamaged, a SystemExit).
    store_state = check_store(settings.data_dir)

    # Beyond loopback every request gives this token (app.api.security.TokenGuard); on loopback None.
    token = server_token(settings)

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        logging.getLogger("uvicorn.error").info(store_state)
        if token is not None:
            how = "from IJL_TOKEN" if settings.token else "generated for this start"
            print(f"this server listens beyond loopback ({settings.host}): every client gives the token ({how}); "
                  f"open http://HOST:{settings.port}/?token={token}", flush=True)
        app.state.jobs = JobManager(settings)
        app.state.precompute = None
        if settings.precompute:
            from app.precompute import Precompute
            app.state.precompute = Precompute(app.state.jobs)
        app.state.viewer = None
        if settings.viewer:
            from app.viewer import Viewer
            app.state.viewer = Viewer(host=settings.host, port=settings.viewer_port,
                                      allowed_hosts=settings.allowed_hosts, dashboard_port=settings.port,
                                      token=token, panel_collapsed=True)  # the dashboard has the controls
        try:
            yield
        finally:
            app.state.stopping.set()
            if app.state.viewer is not None:
                app.state.viewer.close()
            if app.state.precompute is not None:
                app.state.precompute.close()
            app.state.jobs.close()

    app = FastAPI(title="Insect joint lab", version=health.package_version(), lifespan=lifespan,
                  description="Simulations and regime maps of insect joint neuromechanics "
                              "(muscle-tendon units, antagonistic joints, a MuJoCo locust joint and "
                              "a walking dung beetle). Jobs run in worker processes; results persist.",
                  docs_url=None, redoc_url=None)  # served from installed files: app/docs_pages.py
    app.state.settings = settings
    # Set when the server is told to stop (SIGTERM, SIGINT: app.__main__): every open event
    # stream then sends a last "server stopping" event and ends, so none holds up the exit.
    app.state.stopping = threading.Event()
    install_docs(app)
    install_error_handlers(app)
    app.add_middleware(BodySizeLimit, max_bytes=settings.max_body_bytes)
    app.state.token = token
    app.add_middleware(TokenGuard, token=lambda: app.state.token)
    app.add_middleware(EdgeGuard, allowed_hosts=settings.allowed_hosts or default_hosts(settings.host),
                       cors_origins=settings.cors_origins, frame_origin=lambda: viewer_origin(app))
    if settings.cors_origins:
        app.add_middleware(CORSMiddleware, allow_origins=settings.cors_origins, allow_methods=["*"],
                           allow_headers=["*"])
    for r in (health, models, presets, gallery, report, simulations, sweeps, traces, fits, scale, viewer):
        app.include_router(r.router, prefix="/api")

    @app.get("/", include_in_schema=False)
    def index() -> FileResponse:
        return FileResponse(STATIC_DIR / "index.html")

    @app.get("/vendor/plotly.min.js", include_in_schema=False)
    def plotly_js() -> FileResponse:
        return FileResponse(_plotly_js(), media_type="text/javascript")

    app.mount("/static", StaticFiles(directory=STATIC_DIR), name="static")
    return app
