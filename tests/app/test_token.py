"""A token beyond loopback (issue 29). A server that binds a non-loopback address (here
0.0.0.0, reached through 127.0.0.1, so the traffic stays on this machine) requires a token:
IJL_TOKEN, or one generated and printed at start. Without it every API route, page and file
answers 401 (403 for a wrong one), and so do the viewer's page and its WebSocket; with it they
work, and the dashboard, opened once at /?token=, keeps it in a cookie and works in Chromium
(its 3D view included). A loopback server asks for nothing (every other test)."""

from __future__ import annotations

import re

import httpx
import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from app.main import create_app
from app.settings import Settings
from tests.app.live_server import running_server

pytestmark = pytest.mark.slow
TOKEN = "t0ken-for-the-tests-" + "x" * 12


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    env = {"IJL_TOKEN": TOKEN, "IJL_WORKERS": "1"}
    with running_server(tmp_path_factory.mktemp("token"), env=env, host="0.0.0.0", token=TOKEN) as s:
        yield s


def every_route(tmp_path) -> list[tuple[str, str]]:
    """(method, path) of every route of the app's OpenAPI document, path parameters filled in,
    and the pages and files outside it."""
    app = create_app(Settings(data_dir=tmp_path, viewer=False))
    routes = []
    for path, ops in app.openapi()["paths"].items():
        for method in ops:
            routes.append((method.upper(), re.sub(r"\{[^}]+\}", "0" * 32, path)))
    return routes + [("GET", p) for p in ("/", "/static/index.html", "/vendor/plotly.min.js", "/docs", "/redoc",
                                            "/openapi.json", "/no/such/page")]


def test_without_the_token_every_route_is_refused(server, tmp_path):
    routes = every_route(tmp_path)
    assert len(routes) > 30
    with httpx.Client(base_url=server.url, timeout=30) as c:
        for method, path in routes:
            body = {"json": {}} if method in ("POST", "PUT", "PATCH") else {}
            assert c.request(method, path, **body).status_code == 401, (method, path)
            wrong = c.request(method, path, headers={"authorization": "Bearer wrong-token"}, **body)
            assert wrong.status_code == 403, (method, path)
            assert c.request(method, path, cookies={"ijl_token": "wrong"}, **body).status_code == 403
        assert c.get("/api/health", params={"token": "wrong"}).status_code == 403
    assert "Traceback" not in server.log()


def test_with_the_token_the_api_works(server):
    with httpx.Client(base_url=server.url, timeout=30, headers={"authorization": f"Bearer {TOKEN}"}) as c:
        assert c.get("/api/health").json()["status"] == "ok"
        r = c.post("/api/simulations", json={"model": "antagonistic", "duration": 1.0})
        assert r.status_code == 202, r.text
    with httpx.Client(base_url=server.url, timeout=30) as c:  # the dashboard's way: once in the URL, then a cookie
        first = c.get("/", params={"token": TOKEN})
        assert first.status_code == 303 and first.headers["location"] == "/"
        cookie = first.headers["set-cookie"]
        assert f"ijl_token={TOKEN}" in cookie and "HttpOnly" in cookie and "SameSite=Strict" in cookie
        assert c.get("/api/models").status_code == 200  # the client keeps the cookie
    assert httpx.get(server.url, params={"token": "wrong"}, timeout=30).status_code == 403


def ws(port: int, **kw):
    return connect(f"ws://127.0.0.1:{port}/", open_timeout=20, **kw)


def test_the_viewer_page_and_socket_need_the_token(server):
    viewer = f"http://127.0.0.1:{server.viewer_port}/"
    assert httpx.get(viewer, timeout=20).status_code == 401
    assert httpx.get(viewer, timeout=20, cookies={"ijl_token": "wrong"}).status_code == 403
    assert httpx.get(viewer, timeout=20, cookies={"ijl_token": TOKEN}).status_code == 200
    with pytest.raises(InvalidStatus) as refused:
        ws(server.viewer_port).close()
    assert refused.value.response.status_code == 401
    with pytest.raises(InvalidStatus) as wrong:
        ws(server.viewer_port, additional_headers={"Cookie": "ijl_token=wrong"}).close()
    assert wrong.value.response.status_code == 403
    ws(server.viewer_port, additional_headers={"Cookie": f"ijl_token={TOKEN}"}).close()


def test_a_generated_token_is_printed_at_start_and_works(tmp_path):
    with running_server(tmp_path, env={"IJL_VIEWER": "false", "IJL_WORKERS": "1"}, host="0.0.0.0") as s:
        from app.polling import wait_for
        line = wait_for(lambda: re.search(r"/\?token=([\w-]+)", s.log()), 30, 0.1, "the token in the log")
        token = line.group(1)
        assert httpx.get(s.url + "api/health", timeout=20).status_code == 401
        ok = httpx.get(s.url + "api/health", headers={"authorization": f"Bearer {token}"}, timeout=20)
        assert ok.status_code == 200


@pytest.mark.browser
def test_the_dashboard_works_in_chromium_with_the_token_from_the_url(server):
    from playwright.sync_api import sync_playwright

    from tests.app.browser import launch_browser
    with sync_playwright() as p:
        context = launch_browser(p)
        try:
            page = context.new_page()
            page.set_default_timeout(90_000)
            errors: list[str] = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            refused = page.goto(server.url)
            assert refused.status == 401
            page.goto(server.url + f"?token={TOKEN}#preset=fig6_4B&count=6")
            assert "token=" not in page.url and page.url.endswith("#preset=fig6_4B&count=6")
            page.wait_for_function("window.__dashboardReady === true")
            page.wait_for_function("(() => { const gd = document.getElementById('map'); "
                                   "return !!(gd && gd.data && gd.data.length); })()")
            page.frame_locator("#viewer-frame").locator("canvas").first.wait_for()
            assert errors == []
        finally:
            context.close()
