"""Liveness, in process and over real HTTP."""

import httpx
import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from tests.app.live_server import running_server


def test_health_in_process():
    client = TestClient(create_app())
    resp = client.get("/api/health")
    assert resp.status_code == 200
    body = resp.json()
    assert body["status"] == "ok"
    assert isinstance(body["version"], str) and body["version"]


def test_unknown_path_is_404():
    client = TestClient(create_app())
    assert client.get("/api/no-such-thing").status_code == 404


@pytest.mark.slow
def test_health_over_http(tmp_path):
    with running_server(tmp_path, env={"IJL_VIEWER": "false"}) as server:
        resp = httpx.get(server.url + "api/health", timeout=5)
    assert resp.status_code == 200
    assert resp.json()["status"] == "ok"
