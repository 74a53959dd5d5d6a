"""In Chromium: a map still computing is drawn as it fills and marked as partial: a faded
nearest-computed-cell shading under the computed cells (which keep their own values) and a
visible "partial: n of N cells" mark, n counted as the API's grid counts it; both go once the
map is done. The server's workers are stopped (SIGSTOP) while the page is read, so the map
cannot finish meanwhile however fast this machine is."""

import os
import signal

import pytest
from playwright.sync_api import sync_playwright

from app.polling import wait_for
from tests.app.browser import launch_browser
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import Tab

pytestmark = [pytest.mark.browser, pytest.mark.slow]
COUNT = 12  # Fig. 5.5 (the MuJoCo locust joint) at 12 x 12: 9 tasks of 16 cells
UNDEFINED = 3  # GET /api/models flag_codes["undefined"], checked below


def _computed(result) -> int:
    return sum(v is not None or f != UNDEFINED
               for vrow, frow in zip(result["values"], result["flags"]) for v, f in zip(vrow, frow))


def test_a_filling_map_is_drawn_with_nearest_cell_shading_and_a_partial_mark(live_server):  # noqa: F811
    with live_server.api() as c:
        assert c.get("/api/models").json()["flag_codes"]["undefined"] == UNDEFINED
    with sync_playwright() as p:
        context = launch_browser(p)
        tab = Tab(context)
        stopped = []
        try:
            tab.open(live_server, f"#preset=fig5_5&count={COUNT}")
            sweep = wait_for(lambda: tab.state()["sweepId"], 60, 0.05, "the page's sweep", until=bool)
            with live_server.api() as c:
                wait_for(lambda: c.get(f"/api/sweeps/{sweep}").json()["progress"]["done"], 300, 0.02,
                         "two tasks of the map", until=lambda n: n >= 32)
                stopped = live_server.children()
                for pid in stopped:
                    os.kill(pid, signal.SIGSTOP)
                result = c.get(f"/api/sweeps/{sweep}").json()["result"]
            n, total = _computed(result), COUNT * COUNT
            assert 32 <= n < total, "stopped while the map fills"
            mark = f"partial: {n} of {total} cells"
            tab.page.wait_for_function(
                f"((document.getElementById('map').layout || {{}}).annotations || []).some(a => a.text.startsWith({mark!r}))")
            fig = tab.page.evaluate("""(() => {
                const gd = document.getElementById('map');
                return {names: gd.data.map(t => t.name), types: gd.data.map(t => t.type),
                        shade: gd.data[0].z, main: gd.data[1].z, opacity: gd.data[0].opacity};
            })()""")
            assert fig["names"][:2] == ["partial shading", "map"] and fig["types"][:2] == ["heatmap", "heatmap"]
            assert fig["opacity"] < 1
            cells = [(s, m) for srow, mrow in zip(fig["shade"], fig["main"]) for s, m in zip(srow, mrow)]
            assert sum(m is None for _, m in cells) >= total - n, "the computed cells alone are drawn solid"
            assert all(s == m for s, m in cells if m is not None), "computed cells keep their own value"
            assert all(s is not None for s, _ in cells), "every cell is shaded (by a nearest computed one)"
        finally:
            for pid in stopped:
                os.kill(pid, signal.SIGCONT)
        try:
            tab.page.wait_for_function("window.dashboardState().sweepStatus === 'done'", timeout=300_000)
            tab.page.wait_for_function("document.getElementById('map').data[0].type === 'contour'")
            after = tab.page.evaluate("""(() => {
                const gd = document.getElementById('map');
                return {names: gd.data.map(t => t.name), notes: (gd.layout.annotations || []).map(a => a.text)};
            })()""")
            assert "partial shading" not in after["names"]
            assert not any(t.startswith("partial:") for t in after["notes"])
            assert tab.errors == []
        finally:
            tab.close()
            context.close()
