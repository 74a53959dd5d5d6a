"""In Chromium: a click on a computed cell of a costly model's map (here restored from a shared
link's ``pts``) lists its stored metrics at once and runs nothing; its Simulate button runs
that one cell (one simulation job), whose trajectory then shows."""

import pytest
from playwright.sync_api import sync_playwright

from tests.app.browser import launch_browser
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import Tab, simulation_ids

pytestmark = [pytest.mark.browser, pytest.mark.slow]
MAP = {"preset": "fig5_5", "count": 3}  # the MuJoCo locust joint: a costly model whose runs measure every metric


def test_a_click_on_a_computed_cell_shows_its_metrics_without_a_run_until_asked(live_server):  # noqa: F811
    with live_server.api() as c:
        job = c.post("/api/sweeps", json=MAP).json()
        from app.polling import wait_for
        done = wait_for(lambda: c.get(job["url"]).json(), 300, 0.1, "the map",
                        until=lambda b: b["status"] == "done")
        peak = done["result"]["values"][1][1]  # cell 4
    before = simulation_ids(live_server)
    with sync_playwright() as p:
        context = launch_browser(p)
        tab = Tab(context)
        try:
            tab.open(live_server, f"#preset={MAP['preset']}&count={MAP['count']}&pts=4")
            tab.page.wait_for_function("window.dashboardState().sweepStatus === 'done'")
            tab.page.wait_for_selector("#cell-metrics li[data-index='4']")
            assert tab.state()["clicked"] == [{"index": 4, "status": "stored", "simId": None}]
            text = tab.page.text_content("#cell-metrics li[data-index='4']")
            shown = tab.page.evaluate(f"Number({peak!r}).toPrecision(3)")  # as the page writes a number
            assert f"θpeak = {shown}" in text, text
            assert "stored metrics" in tab.page.text_content("#traj-status")
            assert simulation_ids(live_server) == before, "showing the stored metrics ran nothing"

            tab.page.click("#cell-metrics li[data-index='4'] button")
            tab.wait_clicked_done(1)
            new = simulation_ids(live_server) - before
            assert len(new) == 1 and tab.state()["clicked"][0]["simId"] in new
            assert tab.page.text_content("#traj-status") == "1 trajectory."
            assert tab.page.locator("#cell-metrics li[data-index='4'] button").count() == 0
            assert tab.errors == []
        finally:
            tab.close()
            context.close()
