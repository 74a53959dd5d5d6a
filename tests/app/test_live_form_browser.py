"""The live run's form after a click on a beetle map, in a real browser (Debian's Chromium)
against a real server: it shows the clicked cell's values rounded (at most 4 significant
digits), sends their exact values, and sends what the user typed once a field is edited."""

from __future__ import annotations

import pytest

from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import browser, preset, spec_hash, tab  # noqa: F401  (fixtures)
from tests.app.test_dashboard_reading import long_floats, visible_text

pytestmark = [pytest.mark.browser, pytest.mark.slow]


def messy_beetle_spec(server) -> dict:
    """Fig. 7.6's beetle sweep on a 3 x 3 log grid of 0.5 s runs: the middle cell's f
    (sqrt(0.8 * 2) Hz) and S_mass (sqrt(3)) have 16 significant digits."""
    spec = {k: v for k, v in preset(server, "fig7_6_mean_speed_cm_s")["spec"].items() if k not in ("title", "preset")}
    # 0.5 s as asked: min_steady_strides 0 (the preset's 3 would make these walks 3.02-5.76 s)
    return {**spec, "duration": 0.5, "fixed": {**spec["fixed"], "min_steady_strides": 0},
            "axes": [{"name": "f_hz", "start": 0.8, "stop": 2.0, "count": 3, "scale": "log"},
                     {"name": "S_mass", "start": 1.0, "stop": 3.0, "count": 3, "scale": "log"}]}


def posted_live_params(tab, server) -> dict:
    """Press the live run's button and return the parameters its POST /api/viewer/live sent
    (the run is stopped again at once)."""
    page = tab.page
    with page.expect_response(lambda r: r.url.endswith("/api/viewer/live") and r.request.method == "POST") as resp:
        page.click("#live-run")
    assert resp.value.status == 200, resp.value.text()
    with server.api() as c:
        c.delete("/api/viewer/live")
    return resp.value.request.post_data_json["params"]


def test_the_live_form_shows_a_clicked_cell_rounded_and_sends_it_exactly(tab, live_server):
    page = tab.page
    tab.open(live_server, spec_hash(messy_beetle_spec(live_server)))
    page.wait_for_function("window.dashboardState().sweepStatus === 'done' && "
                           "(document.getElementById('map').data || []).length > 0")
    tab.click_map(0.5, 0.5)  # the middle cell
    tab.simulate_stored(1)  # a computed beetle cell runs only when asked
    tab.wait_clicked_done(1)
    page.wait_for_function("document.getElementById('live-source').textContent === 'From the clicked cell.'")
    sim = tab.state()["clicked"][0]["simId"]
    with live_server.api() as c:
        params = c.get(f"/api/simulations/{sim}").json()["request"]["params"]
    assert params["f_hz"] == pytest.approx((0.8 * 2.0) ** 0.5) and params["S_mass"] == pytest.approx(3 ** 0.5)
    assert len(repr(params["f_hz"])) > 10  # the check below is not empty: the exact value is long

    # What the fields show: at most 4 significant digits, the cell's value to that precision.
    for name in ("f_hz", "S_mass"):
        shown = page.input_value(f"#live-{name}")
        assert long_floats(shown) == [] and float(shown) == pytest.approx(params[name], rel=5e-4), shown
    assert long_floats(visible_text(tab)) == []

    # What the run gets: the cell's exact values.
    sent = posted_live_params(tab, live_server)
    assert sent["f_hz"] == params["f_hz"] and sent["S_mass"] == params["S_mass"]

    # An edited field sends what was typed; the others still their exact values.
    page.fill("#live-f_hz", "1.5")
    sent = posted_live_params(tab, live_server)
    assert sent["f_hz"] == 1.5 and sent["S_mass"] == params["S_mass"]
    assert tab.errors == []
