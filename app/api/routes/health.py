"""Liveness endpoint."""

from importlib.metadata import PackageNotFoundError, version

from fastapi import APIRouter

router = APIRouter(tags=["health"])


def _package_version() -> str:
    try:
        return version("insect-joint-lab")
    except PackageNotFoundError:
        # Running from a source tree that was never pip-installed.
        return "0.0.0"


@router.get("/health")
def health() -> dict[str, str]:
    return {"status": "ok", "version": _package_version()}
