"""Liveness endpoint."""

from importlib.metadata import PackageNotFoundError, version

from fastapi import APIRouter, Request
from pydantic import BaseModel

router = APIRouter(tags=["health"])


def package_version() -> str:
    try:
        return version("insect-joint-lab")
    except PackageNotFoundError:
        # Running from a source tree that was never pip-installed.
        return "0.0.0"


class Health(BaseModel):
    status: str
    version: str


@router.get("/health", response_model=Health)
def health(request: Request) -> Health:
    """"ok", or "degraded: disk full (N kB free at PATH)" while writes fail for space (new work
    is refused with 507 then; the server answers and resumes by itself once space is back)."""
    jobs = getattr(request.app.state, "jobs", None)
    full = jobs.store.disk_full() if jobs is not None else None
    return Health(status="ok" if full is None else f"degraded: {full}", version=package_version())
