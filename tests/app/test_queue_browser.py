"""The page shows a queued click's place in the queue and its ETA (the API's progress.position
and eta_s) while both workers are busy, then its trajectory once it has run."""

import pytest
from playwright.sync_api import sync_playwright

from tests.app.browser import launch_browser
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import PRESET, Tab

pytestmark = [pytest.mark.browser, pytest.mark.slow]
BUSY = {"model": "antagonistic", "duration": 100, "options": {"scheme": "euler", "h_max": 1e-6}}  # ~25 s each


def test_a_queued_click_shows_its_position_and_eta(live_server):  # noqa: F811
    with sync_playwright() as p:
        context = launch_browser(p)
        tab = Tab(context)
        busy = []
        try:
            tab.open(live_server, f"#preset={PRESET}")
            tab.wait_map_done()
            with live_server.api() as c:  # both workers take an interactive run: a click queues
                for k in range(2):
                    busy.append(c.post("/api/simulations", json={**BUSY, "params": {"eta_a": 10.0 + k}}).json())
                for job in busy:
                    c.get(job["url"])
            tab.click_map(0.75, 0.7)
            tab.page.wait_for_function(
                "document.getElementById('traj-status').textContent.includes('queued, next')")
            text = tab.page.text_content("#traj-status")
            assert "Simulating 1 of 1 clicked cell" in text and "left" in text, text
            with live_server.api() as c:
                for job in busy:
                    c.delete(job["url"])
            tab.wait_clicked_done(1)
            assert tab.page.text_content("#traj-status") == "1 trajectory."
            assert tab.errors == []
        finally:
            with live_server.api() as c:
                for job in busy:
                    c.delete(job["url"])
            tab.close()
            context.close()
