"""Fixtures of the service tests: an app with its own data directory and worker pool."""

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.polling import wait_for
from app.settings import Settings


def make_client(data_dir, **settings) -> TestClient:
    return TestClient(create_app(Settings(data_dir=data_dir, viewer=False, **settings)))


def wait_job(client: TestClient, url: str, timeout: float = 120.0, until=("done", "failed", "cancelled")) -> dict:
    """Poll a job until its status is one of ``until``; returns the last body."""
    return wait_for(lambda: client.get(url).json(), timeout, 0.05, f"{url} to be {' or '.join(until)}",
                    until=lambda body: body["status"] in until)


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with make_client(tmp_path_factory.mktemp("data")) as c:
        yield c
