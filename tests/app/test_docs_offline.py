"""The API docs pages work without internet: /docs (Swagger UI) and /redoc (ReDoc) load their
scripts from files the project installs, so a browser that may reach only loopback renders them."""

from __future__ import annotations

from urllib.parse import urlparse

import pytest
from playwright.sync_api import sync_playwright

from tests.app.browser import launch_browser
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)

pytestmark = [pytest.mark.browser, pytest.mark.slow]
PAGE_TIMEOUT_MS = 60_000


def _offline_page(context):
    """A page whose every request off 127.0.0.1 is aborted (and recorded)."""
    page = context.new_page()
    page.set_default_timeout(PAGE_TIMEOUT_MS)
    blocked, errors = [], []

    def route(r):
        if urlparse(r.request.url).hostname == "127.0.0.1":
            r.continue_()
        else:
            blocked.append(r.request.url)
            r.abort()
    page.route("**/*", route)
    page.on("pageerror", lambda e: errors.append(str(e)))
    return page, blocked, errors


def test_docs_and_redoc_render_offline(live_server):  # noqa: F811
    with sync_playwright() as p:
        context = launch_browser(p)
        try:
            page, blocked, errors = _offline_page(context)
            page.goto(live_server.url + "docs")
            # Swagger UI drew the operations of the schema: one block per operation.
            page.wait_for_selector(".opblock-summary-path[data-path='/api/simulations']")
            assert page.locator(".opblock").count() >= 10
            assert page.locator(".opblock-summary-path[data-path='/api/sweeps/{job_id}']").count() >= 1
            assert not errors, errors
            assert not blocked, blocked  # Swagger UI asks nothing of another host

            page, blocked, errors = _offline_page(context)
            page.goto(live_server.url + "redoc")
            # ReDoc drew a section per operation, the simulations' POST among them.
            page.wait_for_selector("[data-section-id*='/operation/']", state="attached")
            assert page.locator("[data-section-id*='/operation/']").count() >= 10
            assert page.locator("[data-section-id^='tag/simulations/operation/']").count() >= 1
            assert not errors, errors
            # ReDoc asks only for its footer's logo, and drops the image when that fails.
            assert all(u.endswith("/logo-mini.svg") for u in blocked), blocked
        finally:
            context.close()


def test_docs_pages_name_local_assets(live_server):  # noqa: F811
    with live_server.api() as api:
        for path, asset in (("docs", "/vendor/docs/swagger-ui-bundle.js"), ("redoc", "/vendor/docs/redoc.standalone.js")):
            page = api.get(path)
            assert page.status_code == 200 and asset in page.text and "cdn" not in page.text.lower()
            assert api.get(asset).status_code == 200
