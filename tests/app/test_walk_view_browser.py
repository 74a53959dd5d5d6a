"""The 3D view and its panels as a researcher reads a walk, in Chromium against a real server:
the beetle framed at t = 0 and, followed, at the end of a 10 s replay (its projected height
from the client's own camera, GET /api/viewer/framing); the status says "ended"; the panel is
titled by the run's parameters; the muscle signals of a beetle joint (by name) and of the
locust joint, and a click on them seeks the replay; a map with replicates hovers its median and
range and maps its spread."""

from __future__ import annotations

import pytest

from app.polling import wait_for
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import browser, spec_hash, tab, viewer_state  # noqa: F401  (fixtures)

pytestmark = [pytest.mark.browser, pytest.mark.slow]

A_SIXTH = 1 / 6


def run(server, model: str, params: dict, duration: float, stimulus: dict | None = None,
        replay: bool = True) -> dict:
    """A finished simulation job (POST /api/simulations, then polled)."""
    body = {"model": model, "params": params, "duration": duration}
    if stimulus is not None:
        body["stimulus"] = stimulus
    if replay:
        body["options"] = {"replay_fps": 30}
    with server.api() as c:
        job = c.post("/api/simulations", json=body).json()
        return wait_for(lambda: c.get(job["url"]).json(), 240, 0.2, f"the {model} run",
                        until=lambda b: b["status"] == "done")


def framing(server) -> dict:
    with server.api() as c:
        return c.get("/api/viewer/framing").json()


def load_in_viewer(tab, server, sim: str):
    page = tab.page
    page.click("#runs-refresh")
    page.locator(f"#runs-list li[data-id='{sim}'] .run-replay").click()
    wait_for(lambda: viewer_state(server), 30, 0.1, "the replay to load", until=lambda v: v["loaded"] == sim)
    page.wait_for_function("!document.getElementById('play-toggle').disabled")


def test_a_10_s_walk_stays_framed_and_the_status_says_it_ended(tab, live_server):
    job = run(live_server, "beetle", {"f_hz": 1.5}, 10.0)
    sim = job["id"]
    path = job["result"]["path"]
    tab.open(live_server)
    page = tab.page
    page.frame_locator("#viewer-frame").locator("canvas").first.wait_for()
    load_in_viewer(tab, live_server, sim)
    state = viewer_state(live_server)
    assert state["status"] == "paused" and state["follow"] is True
    assert page.is_checked("#play-follow")
    # Titled by its parameters, not its id: in the page and in viser's panel.
    assert state["title"] == "MuJoCo dung beetle: f = 1.5 Hz"
    status = page.text_content("#viewer-status")
    assert "f = 1.5 Hz" in status and sim[:8] not in status
    # viser's own panel starts minimised (the page has the controls): opened, it is titled too
    page.locator("#viewer-frame").scroll_into_view_if_needed()
    page.frame_locator("#viewer-frame").locator("[aria-label='Expand panel']").first.click()
    page.frame_locator("#viewer-frame").get_by_text("MuJoCo dung beetle: f = 1.5 Hz").first.wait_for()

    # t = 0: the client's camera, as it reports it, sees the beetle over at least a sixth of
    # its view's height.
    start = wait_for(lambda: framing(live_server), 30, 0.2, "the client's camera",
                     until=lambda f: f["clients"] and f["clients"][0]["image_height"] > 100)
    assert start["t"] == 0.0
    assert start["clients"][0]["height_fraction"] >= A_SIXTH, start

    # Play it to the end at 4x with follow on: the beetle walked away from where it started,
    # and it is still framed; the status reads "ended".
    page.select_option("#play-speed", "4")
    page.click("#play-toggle")
    end = wait_for(lambda: viewer_state(live_server), 60, 0.1, "the replay's end",
                   until=lambda v: v["status"] == "ended")
    assert end["t"] == pytest.approx(end["duration"]) and end["duration"] > 9.9
    walked = ((path[-1][0] - path[0][0]) ** 2 + (path[-1][1] - path[0][1]) ** 2) ** 0.5
    assert walked > 2.0  # cm: more than the beetle's own length, so following it matters
    last = wait_for(lambda: framing(live_server), 10, 0.2, "the framing at the end",
                    until=lambda f: f["t"] == end["t"] and f["clients"])
    assert last["clients"][0]["height_fraction"] >= A_SIXTH, last
    page.wait_for_function("document.getElementById('viewer-status').textContent.endsWith('ended.')")
    assert page.get_attribute("#viewer-status", "data-status") == "ended"

    # Without follow, the view stays where the walk started: framing the beetle brings it back.
    page.click("#play-follow")  # off
    wait_for(lambda: viewer_state(live_server), 10, 0.1, "follow off", until=lambda v: not v["follow"])
    page.evaluate("""(() => { const s = document.getElementById('play-time'); s.value = '0';
                     s.dispatchEvent(new Event('change')); })()""")
    wait_for(lambda: viewer_state(live_server), 10, 0.1, "the seek to 0", until=lambda v: v["t"] == 0.0)
    page.evaluate("""(() => { const s = document.getElementById('play-time'); s.value = '10';
                     s.dispatchEvent(new Event('change')); })()""")
    wait_for(lambda: viewer_state(live_server), 10, 0.1, "the seek to the end", until=lambda v: v["t"] > 9.9)
    page.click("#play-frame")
    framed = wait_for(lambda: framing(live_server), 10, 0.2, "the framing after 'frame the beetle'",
                      until=lambda f: f["clients"] and f["clients"][0]["height_fraction"] >= A_SIXTH)
    assert framed["t"] > 9.9
    # Loop: the replay plays again from the start instead of ending.
    page.click("#play-loop")
    wait_for(lambda: viewer_state(live_server), 10, 0.1, "loop on", until=lambda v: v["loop"])
    page.click("#play-toggle")
    wait_for(lambda: viewer_state(live_server), 30, 0.1, "the loop to wrap",
             until=lambda v: v["playing"] and 0.0 < v["t"] < 5.0)
    with live_server.api() as c:
        c.post("/api/viewer/control", json={"action": "pause"})
    assert tab.errors == []


def signal_traces(page) -> list[dict]:
    return page.evaluate("(document.getElementById('signals').data || [])"
                         ".map(t => ({name: t.name, y: t.y, x: t.x, axis: t.yaxis, legend: t.showlegend}))")


def click_plot(page, plot_id: str, fx: float):
    """A click at the share ``fx`` of a plotly plot's width, half-way up its plotting area."""
    page.locator(f"#{plot_id}").scroll_into_view_if_needed()
    box = page.locator(f"#{plot_id} .nsewdrag").first.bounding_box()
    page.mouse.click(box["x"] + fx * box["width"], box["y"] + 0.5 * box["height"])


def click_signals(page, fx: float):
    click_plot(page, "signals", fx)


def test_the_muscle_signals_of_a_beetle_joint_by_name_seek_the_replay(tab, live_server):
    job = run(live_server, "beetle", {"f_hz": 1.2}, 1.5)
    sim, res = job["id"], job["result"]
    tab.open(live_server)
    page = tab.page
    load_in_viewer(tab, live_server, sim)
    page.wait_for_selector("#signals-panel:not([hidden])")
    page.locator("#signals .nsewdrag").first.wait_for()
    # The joints by name: 18 of them, none by its internal name.
    options = page.evaluate("[...document.getElementById('signals-joint').options].map(o => o.text)")
    assert len(options) == 18 and "right hind coxa-femur" in options
    assert not any("_" in o for o in options)
    page.select_option("#signals-joint", label="right hind coxa-femur")
    page.wait_for_function("document.getElementById('signals').layout.title.text.startsWith('right hind coxa-femur')")
    col = res["joint_names"].index("R3_CFe")
    traces = {t["name"]: t for t in signal_traces(page)}
    assert {"angle", "target", "flexor A<sub>fl</sub>", "extensor A<sub>ext</sub>", "MTU torque"} <= set(traces)
    assert traces["angle"]["y"] == [row[col] for row in res["joint_deg"]]
    assert traces["target"]["y"] == [row[col] for row in res["target_deg"]]
    assert traces["flexor A<sub>fl</sub>"]["y"] == [row[col][0] for row in res["activation"]]
    assert traces["extensor A<sub>ext</sub>"]["y"] == [row[col][1] for row in res["activation"]]
    assert traces["MTU torque"]["y"] == [row[col] for row in res["joint_torque"]]
    assert traces["MTU torque"]["axis"] == "y3"
    assert "dyn cm" in page.evaluate("document.getElementById('signals').layout.yaxis3.title.text")

    # A click on the signals seeks the replay there; the cursor follows.
    click_signals(page, 0.8)
    late = wait_for(lambda: viewer_state(live_server), 10, 0.1, "the seek",
                    until=lambda v: v["t"] > 0.6 * v["duration"])
    page.wait_for_function(
        f"Math.abs(document.getElementById('signals').layout.shapes[0].x0 - {late['t']}) < 1e-6")
    assert tab.errors == []  # replicates overlaid: tests/app/test_run_panels_browser.py


def test_the_locust_joints_signals_show_activation_g_a_and_torque(tab, live_server):
    job = run(live_server, "locust_joint", {}, 0.6, stimulus={"kind": "protocol", "name": "spikes_5_at_20hz"})
    sim, res = job["id"], job["result"]
    assert len(res["deactivation_rate"]) == len(res["t"])
    tab.open(live_server)
    page = tab.page
    load_in_viewer(tab, live_server, sim)
    page.wait_for_selector("#signals-panel:not([hidden])")
    page.locator("#signals .nsewdrag").first.wait_for()
    assert page.is_hidden("#signals-joint") and page.is_hidden("#body-panels")
    traces = {t["name"]: t for t in signal_traces(page)}
    assert traces["activation A<sub>m</sub>"]["y"] == res["a_ext"]
    assert traces["g<sub>a</sub>"]["y"] == res["deactivation_rate"]
    assert traces["extensor torque"]["y"] == res["torque"]
    assert traces["angle θ"]["y"] == res["theta_deg"]
    click_signals(page, 0.7)
    wait_for(lambda: viewer_state(live_server), 10, 0.1, "the seek",
             until=lambda v: v["loaded"] == sim and v["t"] > 0.5 * v["duration"])
    assert tab.errors == []


def test_a_map_with_replicates_hovers_median_and_range_and_maps_the_spread(tab, live_server):
    spec = {"model": "beetle", "metric": "forward_distance_cm", "stimulus": {"kind": "none"}, "duration": 1.0,
            "replicates": 2, "fixed": {},
            "axes": [{"name": "f_hz", "start": 1.0, "stop": 2.0, "count": 2, "scale": "linear"},
                     {"name": "S_mass", "start": 1.0, "stop": 2.0, "count": 2, "scale": "linear"}]}
    page = tab.page
    tab.open(live_server, spec_hash(spec))
    tab.wait_map_done()
    with live_server.api() as c:
        result = c.get(f"/api/sweeps/{tab.state()['sweepId']}/result", params={"format": "json"}).json()["result"]
    lo, hi = result["extra"]["forward_distance_cm_min"], result["extra"]["forward_distance_cm_max"]
    assert lo[1][0] < hi[1][0]  # the two replicates walked different distances
    assert page.is_visible("#spread-row")
    # Hover the cell (f = 2 Hz, S_mass = 1): its median and range over the 2 replicates. The map
    # scrolled into the window first: the gallery above it now scrolls with the page.
    page.locator("#map").scroll_into_view_if_needed()
    box = page.locator("#map .nsewdrag").first.bounding_box()
    page.mouse.move(box["x"] + 0.97 * box["width"], box["y"] + 0.97 * box["height"])
    hover = page.locator("#map .hovertext").first
    hover.wait_for()
    fmt = lambda v: f"{v:#.3g}"  # noqa: E731  (the page's toPrecision(3), for these magnitudes)
    assert f"median of 2 replicates, range {fmt(lo[1][0])} – {fmt(hi[1][0])}" in hover.text_content()
    # The spread view maps max - min, titled as the range.
    page.check("#spread-toggle")
    page.wait_for_function("document.getElementById('map').data[0].colorbar.title.text.startsWith('range of')")
    z = page.evaluate("document.getElementById('map').data[0].z")
    assert z[0][1] == pytest.approx(hi[1][0] - lo[1][0])  # z rows are S_mass, columns f
    assert tab.errors == []
