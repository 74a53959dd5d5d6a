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


# ---------- issue 29: the viewer port's framing policy, a strict Host parser, finite angle limits ----------

@pytest.mark.slow
def test_over_http_the_viewer_port_may_be_framed_by_the_dashboard_only(live_server):
    port = live_server.url.rsplit(":", 1)[1].strip("/")
    viewer = f"http://127.0.0.1:{live_server.viewer_port}/"
    import httpx
    for answer in (httpx.get(viewer, timeout=20), httpx.get(viewer + "no-such-file", timeout=20),
                   httpx.get(viewer, headers={"host": "evil.example"}, timeout=20)):
        csp = directives(answer.headers["content-security-policy"])
        # The dashboard's origins under the allowed hosts (the tests' settings add "testserver").
        assert {f"http://127.0.0.1:{port}", f"http://localhost:{port}", f"http://[::1]:{port}"} <= set(
            csp["frame-ancestors"])
        assert all(a.endswith(f":{port}") and "*" not in a for a in csp["frame-ancestors"])
        assert csp["object-src"] == ["'none'"] and csp["base-uri"] == ["'none'"]
        assert answer.headers["x-frame-options"] == "SAMEORIGIN"
        assert answer.headers["x-content-type-options"] == "nosniff"


BAD_HOSTS = ["[::1]evil.com", "localhost:evil", "localhost:80:80", "[::1]:80evil", "127.0.0.1 evil", "[evil]",
             "localhost.", "localhost@evil.example", "evil.example#localhost", "", "[::1", "::1]"]


@pytest.mark.slow
def test_over_http_a_host_header_that_is_not_strictly_an_allowed_name_is_refused(live_server):
    import httpx
    port = live_server.url.rsplit(":", 1)[1].strip("/")
    with live_server.api() as c:
        for host in BAD_HOSTS:
            assert c.get("/api/health", headers={"host": host}).status_code == 400, host
        for host in (f"[::1]:{port}", "[::1]", "LOCALHOST", f"127.0.0.1:{port}", f"[0:0::1]:{port}"):
            assert c.get("/api/health", headers={"host": host}).status_code == 200, host
    for host in BAD_HOSTS[:6]:
        r = httpx.get(f"http://127.0.0.1:{live_server.viewer_port}/", headers={"host": host}, timeout=20)
        assert r.status_code in (400, 403), host


@pytest.mark.slow
@pytest.mark.parametrize("name", ["theta_min_deg", "theta_max_deg", "valid_min_deg", "valid_max_deg"])
@pytest.mark.parametrize("value", ["Infinity", "-Infinity", "1e308", "-1e308", "361", "-361"])
def test_over_http_the_angle_limits_have_finite_ranges(live_server, name, value):
    body = ('{"model": "single_mtu_dimensional", "params": {"%s": %s}, "duration": 0.01}' % (name, value)).encode()
    with live_server.api() as c:
        r = c.post("/api/simulations", content=body, headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["body", "params", name]


@pytest.mark.slow
def test_over_http_no_stop_is_null_and_the_valid_range_cannot_be_opened(live_server):
    from tests.app.conftest import wait_job
    with live_server.api() as c:
        r = c.post("/api/simulations", json={"model": "single_mtu_dimensional", "duration": 0.01,
                                             "params": {"theta_min_deg": None, "theta_max_deg": None}})
        assert r.status_code in (200, 202), r.text
        assert wait_job(c, f"/api/simulations/{r.json()['id']}")["status"] == "done"
        r = c.post("/api/simulations", json={"model": "antagonistic", "duration": 1.0,
                                             "params": {"valid_min_deg": 100.0, "valid_max_deg": 100.0}})
        assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "params", "valid_min_deg"]
        models = {m["name"]: m for m in c.get("/api/models").json()["models"]} if isinstance(
            c.get("/api/models").json(), dict) else {m["name"]: m for m in c.get("/api/models").json()}
    params = {p["name"]: p for p in models["antagonistic"]["params"]}
    for name in ("theta_min_deg", "theta_max_deg", "valid_min_deg", "valid_max_deg"):
        assert params[name]["min"] == -360 and params[name]["max"] == 360, params[name]
    assert params["theta_min_deg"]["default"] is None
