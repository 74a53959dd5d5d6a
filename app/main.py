"""Application factory."""

from fastapi import FastAPI

from app.api.routes import health


def create_app() -> FastAPI:
    app = FastAPI(title="Insect joint lab")
    app.include_router(health.router, prefix="/api")
    return app
