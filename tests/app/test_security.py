"""The edge of the service (app.api.security): the policy headers on every response, the
trusted-host check, the same-origin check of state-changing requests and the content types a
body may have. In process (TestClient) and over real HTTP against ``python -m app``."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings
from tests.app.conftest import make_client
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)

RUN = {"model": "antagonistic", "params": {"eta_a": 1.0, "eta_j": 1.0}, "stimulus": {"kind": "sine", "f_hat": 1.0},
       "duration": 1.0}


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with make_client(tmp_path_factory.mktemp("security"), workers=1) as c:
        yield c


def directives(policy: str) -> dict[str, list[str]]:
    out = {}
    for part in policy.split(";"):
        name, *values = part.split()
        out[name] = values
    return out


@pytest.mark.parametrize("path", ["/", "/api/health", "/api/models", "/static/app.js", "/vendor/plotly.min.js",
                                  "/api/simulations/nope", "/no/such/page"])
def test_every_response_carries_the_policy(client, path):
    r = client.get(path)
    csp = directives(r.headers["content-security-policy"])
    assert csp["script-src"] == ["'self'"] and csp["default-src"] == ["'self'"]
    assert csp["object-src"] == ["'none'"] and csp["frame-ancestors"] == ["'none'"]
    assert csp["frame-src"] == ["'none'"]  # the viewer is off here
    assert r.headers["x-content-type-options"] == "nosniff"
    assert r.headers["x-frame-options"] == "DENY"


def test_the_api_pages_get_their_own_policy_and_the_page_keeps_its_own(client):
    docs = directives(client.get("/docs").headers["content-security-policy"])
    assert "'unsafe-inline'" in docs["script-src"] and docs["frame-ancestors"] == ["'none'"]
    page = directives(client.get("/").headers["content-security-policy"])
    assert "'unsafe-inline'" not in page["script-src"] and "'unsafe-eval'" not in page["script-src"]


@pytest.mark.parametrize("headers, status", [
    ({"origin": "http://evil.example"}, 403),
    ({"origin": "null"}, 403),
    ({"origin": "http://testserver"}, 202),
    ({}, 202),
])
def test_a_state_changing_request_from_another_origin_is_refused(client, headers, status):
    r = client.post("/api/simulations", json=RUN, headers=headers)
    assert r.status_code == status, r.text
    if status == 202:
        assert client.delete(f"/api/simulations/{r.json()['id']}", headers=headers).status_code == 200
    else:
        assert "cross-origin" in r.json()["detail"]


def test_a_delete_from_another_origin_is_refused(client):
    job = client.post("/api/simulations", json=RUN).json()
    r = client.delete(f"/api/simulations/{job['id']}", headers={"origin": "http://evil.example"})
    assert r.status_code == 403
    assert client.get(f"/api/simulations/{job['id']}", headers={"origin": "http://evil.example"}).status_code == 200


@pytest.mark.parametrize("path, content_type, status", [
    ("/api/traces", "text/plain", 415),
    ("/api/traces", "application/x-www-form-urlencoded", 415),
    ("/api/traces", "multipart/form-data; boundary=x", 415),
    ("/api/traces", "text/csv", 201),
    ("/api/simulations", "text/plain", 415),
    ("/api/simulations", "application/x-www-form-urlencoded", 415),
    ("/api/simulations", "", 415),
    ("/api/sweeps", "text/plain;charset=UTF-8", 415),
    ("/api/scale", "text/plain", 415),
])
def test_a_body_must_be_json_or_a_csv_trace(client, path, content_type, status):
    body = b"t,theta_deg\n0,90\n0.1,91\n0.2,92\n" if path == "/api/traces" else b"{}"
    r = client.post(path, content=body, headers={"content-type": content_type} if content_type else {})
    assert r.status_code == status, r.text
    if status == 415:
        assert "Content-Type" in r.json()["detail"]


def test_the_default_hosts_are_the_bound_address_and_localhost(tmp_path):
    app = create_app(Settings(data_dir=tmp_path, viewer=False, allowed_hosts=None, host="127.0.0.1"))
    for base, status in (("http://127.0.0.1:8000", 200), ("http://localhost:8000", 200), ("http://[::1]:8000", 200),
                         ("http://evil.example", 400), ("http://127.0.0.1.evil.example:8000", 400),
                         ("http://testserver", 400)):
        r = TestClient(app, base_url=base).get("/api/health")
        assert r.status_code == status, (base, r.text)
    opened = create_app(Settings(data_dir=tmp_path, viewer=False, allowed_hosts=["lab.example"]))
    assert TestClient(opened, base_url="http://lab.example").get("/api/health").status_code == 200
    assert TestClient(opened, base_url="http://localhost").get("/api/health").status_code == 400


# ---------- over real HTTP (python -m app, the viewer on) ----------

@pytest.mark.slow
def test_over_http_a_foreign_host_is_refused_and_the_viewer_frame_allowed(live_server):
    port = live_server.url.rsplit(":", 1)[1].strip("/")
    with live_server.api() as c:
        assert c.get("/api/health", headers={"host": "evil.example"}).status_code == 400
        assert c.get("/api/health", headers={"host": f"evil.example:{port}"}).status_code == 400
        assert c.get("/api/health", headers={"host": f"localhost:{port}"}).status_code == 200
        page = c.get("/")
        viewer = c.get("/api/viewer").json()["url"].rstrip("/")
    csp = directives(page.headers["content-security-policy"])
    assert csp["frame-src"] == [viewer] == [f"http://127.0.0.1:{live_server.viewer_port}"]
    assert page.headers["x-content-type-options"] == "nosniff" and page.headers["x-frame-options"] == "DENY"


@pytest.mark.slow
def test_over_http_a_cross_site_upload_is_refused(live_server):
    with live_server.api() as c:
        before = c.get("/api/simulations", params={"limit": 500}).json()["items"]
        r = c.post("/api/traces", content=b"0,90\n0.1,91\n", headers={"content-type": "text/plain",
                                                                      "origin": "http://evil.example"})
        assert r.status_code == 403
        r = c.post("/api/traces", content=b"0,90\n0.1,91\n", headers={"content-type": "text/plain"})
        assert r.status_code == 415
        r = c.post("/api/simulations", json=RUN, headers={"origin": "http://evil.example"})
        assert r.status_code == 403
        assert c.get("/api/simulations", params={"limit": 500}).json()["items"] == before
        ok = c.post("/api/simulations", json=RUN, headers={"origin": live_server.url.rstrip("/")})
        assert ok.status_code == 202, ok.text
