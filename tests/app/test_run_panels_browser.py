"""A run's panels in Chromium against a real server: a live beetle run, once it has ended, draws
its muscle signals (and gait and joints) from its own records, sharing the replay's time cursor
and seeking it; "Overlay replicates" runs each replicate once and overlays it in the joint
angles, the body path and the muscle signals, each replicate in the legend with a visible swatch."""

from __future__ import annotations

import json

import pytest

from app.polling import wait_for
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import browser, tab, viewer_state  # noqa: F401  (fixtures)
from tests.app.test_dashboard_reading import SIZES, check_words, internal_names, overlaps, settle
from tests.app.test_walk_view_browser import click_signals, load_in_viewer, run, signal_traces

pytestmark = [pytest.mark.browser, pytest.mark.slow]

LIVE_S = 1.5  # simulated; the page's form asks for 10 s


def traces(page, plot: str) -> list[dict]:
    return page.evaluate(f"(document.getElementById('{plot}').data || [])"
                         ".map(t => ({name: t.name, x: t.x, y: t.y, group: t.legendgroup || null,"
                         " legend: t.showlegend !== false, axis: t.yaxis || 'y'}))")


def legend_swatch(page, plot: str, name: str) -> dict | None:
    """The legend entry `name` of `plot`: its line's stroke colour, width and dash pattern."""
    return page.evaluate("""([plot, name]) => {
        for (const item of document.querySelectorAll(`#${plot} .legend .traces`)) {
          if (item.querySelector('.legendtext').textContent !== name) continue;
          const line = item.querySelector('.legendlines path');
          if (!line) return {stroke: null};
          const s = getComputedStyle(line);
          return {stroke: s.stroke, width: parseFloat(s.strokeWidth), dash: s.strokeDasharray};
        }
        return null; }""", [plot, name])


def test_a_live_runs_muscle_panel_draws_its_records_and_follows_its_time(tab, live_server):
    page = tab.page

    def shorten(route):
        if route.request.method != "POST":
            return route.continue_()
        body = json.loads(route.request.post_data)
        body["duration"] = LIVE_S
        route.continue_(post_data=json.dumps(body))

    page.route("**/api/viewer/live", shorten)
    tab.open(live_server)
    page.click("#live-run")
    wait_for(lambda: viewer_state(live_server), 30, 0.1, "the live run to start",
             until=lambda v: v["loaded"] == "live")
    ended = wait_for(lambda: viewer_state(live_server), 120, 0.1, "the live run to end",
                     until=lambda v: not v["live"] and v["loaded"] == "live")
    assert ended["error"] is None and ended["duration"] == pytest.approx(LIVE_S, abs=1 / 30)  # its last frame
    with live_server.api() as c:
        live = c.get("/api/viewer/live").json()
    res = live["result"]
    assert live["request"]["duration"] == LIVE_S

    # Its muscle signals: the chosen joint's angle, target, activations and MTU torque, equal to
    # the live run's records.
    page.wait_for_selector("#signals-panel:not([hidden])")
    page.locator("#signals .nsewdrag").first.wait_for()
    page.select_option("#signals-joint", label="right hind coxa-femur")
    page.wait_for_function("document.getElementById('signals').layout.title.text.startsWith('right hind coxa-femur')")
    col = res["joint_names"].index("R3_CFe")
    got = {t["name"]: t for t in signal_traces(page)}
    assert got["angle"]["y"] == [row[col] for row in res["joint_deg"]]
    assert got["target"]["y"] == [row[col] for row in res["target_deg"]]
    assert got["flexor A<sub>fl</sub>"]["y"] == [row[col][0] for row in res["activation"]]
    assert got["extensor A<sub>ext</sub>"]["y"] == [row[col][1] for row in res["activation"]]
    assert got["MTU torque"]["y"] == [row[col] for row in res["joint_torque"]]
    # And its gait diagram and joint angles, as a replay's.
    assert page.is_visible("#body-panels")
    bars = page.evaluate("document.getElementById('gait').data[0].y")
    assert set(bars) == set(res["stance"]) and len(bars) >= 6

    # The replay's cursor runs through them; a click on the signals seeks the live run's replay.
    page.wait_for_function("document.getElementById('viewer-status').dataset.status === 'ended'")
    end = viewer_state(live_server)
    page.wait_for_function(f"Math.abs(document.getElementById('signals').layout.shapes[0].x0 - {end['t']}) < 1e-6")
    click_signals(page, 0.3)
    seeked = wait_for(lambda: viewer_state(live_server), 10, 0.1, "the seek",
                      until=lambda v: v["t"] < 0.6 * LIVE_S)
    assert seeked["loaded"] == "live"
    page.wait_for_function(
        f"Math.abs(document.getElementById('signals').layout.shapes[0].x0 - {seeked['t']}) < 1e-6")
    page.wait_for_function(
        f"Math.abs(document.getElementById('joints').layout.shapes[0].x0 - {seeked['t']}) < 1e-6")
    check_words(tab, internal_names(live_server), "a live run's panels")
    assert tab.errors == []


def test_replicates_overlay_in_the_joint_angles_the_body_path_and_the_signals(tab, live_server):
    job = run(live_server, "beetle", {"f_hz": 1.2}, 1.0)
    sim, res = job["id"], job["result"]
    page = tab.page
    posts = []
    page.on("request", lambda r: posts.append(json.loads(r.post_data))
            if r.method == "POST" and r.url.endswith("/api/simulations") else None)
    tab.open(live_server)
    load_in_viewer(tab, live_server, sim)
    page.wait_for_selector("#replicates-tools:not([hidden])")
    page.locator("#run-path .nsewdrag").first.wait_for()
    assert [t["name"] for t in traces(page, "run-path")] == ["this run"]
    page.fill("#replicates-count", "2")
    page.click("#replicates-run")
    page.wait_for_function("(document.getElementById('joints').data || [])"
                           ".some(t => t.legendgroup === 'replicate 2')", timeout=240_000)
    # Each replicate was asked for once, by its replicate number, without a replay.
    assert sorted(p["params"]["replicate"] for p in posts) == [1, 2]
    assert all("options" not in p and p["params"]["f_hz"] == 1.2 for p in posts)
    with live_server.api() as c:  # the same requests: answered from the server's store
        reps = [wait_for(lambda p=p: c.get(c.post("/api/simulations", json=p).json()["url"]).json(), 60, 0.2,
                         "a replicate", until=lambda b: b["status"] == "done")["result"] for p in posts]
    reps.sort(key=lambda r: r["params"]["replicate"])

    cfe = [k for k, n in enumerate(res["joint_names"]) if n.endswith("_CFe")]
    for plot in ("joints", "run-path", "signals"):
        drawn = traces(page, plot)
        for k in (1, 2):
            entries = [t for t in drawn if t["name"] == f"replicate {k}" and t["legend"]]
            assert len(entries) == 1, (plot, k)
            swatch = legend_swatch(page, plot, f"replicate {k}")
            assert swatch and swatch["width"] > 0 and swatch["dash"] not in ("", "none"), (plot, swatch)
            assert swatch["stroke"] not in ("none", "rgb(255, 255, 255)", "rgba(0, 0, 0, 0)"), (plot, swatch)
    # The joint angles: each leg's CFe angle of each replicate, equal to its run's records, and
    # not the run's own (the walk's chaos moves them apart).
    joints = traces(page, "joints")
    for k, rep in enumerate(reps, start=1):
        lines = [t for t in joints if t["group"] == f"replicate {k}" and not t["legend"]]
        assert [t["y"] for t in lines] == [[row[c] for row in rep["joint_deg"]] for c in cfe]
        assert [t["y"] for t in lines] != [[row[c] for row in res["joint_deg"]] for c in cfe]
    # The body path from above: the run and each replicate's thorax path.
    paths = {t["name"]: t for t in traces(page, "run-path")}
    assert set(paths) == {"this run", "replicate 1", "replicate 2"}
    assert paths["replicate 2"]["y"] == [p[1] for p in reps[1]["path"]]
    assert paths["this run"]["x"] == [p[0] for p in res["path"]]
    assert page.evaluate("document.getElementById('run-path').layout.yaxis.scaleanchor") == "x"
    # The signals: each replicate's angle of the chosen joint.
    col = res["joint_names"].index(page.eval_on_selector("#signals-joint", "s => s.value"))
    sig = {t["name"]: t for t in traces(page, "signals")}
    for k, rep in enumerate(reps, start=1):
        assert sig[f"angle, replicate {k}"]["y"] == [row[col] for row in rep["joint_deg"]]
    # The gait diagram keeps the run's own stance, and the page says why.
    assert len(traces(page, "gait")) == 1
    assert "gait diagram keeps the run's own stance" in page.text_content("#replicates-status")

    # Other joints, the same replicates: nothing is asked for again.
    page.select_option("#joint-kind", "FeTi")
    page.wait_for_function("document.getElementById('joints').layout.title.text.startsWith('FeTi')")
    feti = [k for k, n in enumerate(res["joint_names"]) if n.endswith("_FeTi")]
    lines = [t for t in traces(page, "joints") if t["group"] == "replicate 1" and not t["legend"]]
    assert [t["y"] for t in lines] == [[row[c] for row in reps[0]["joint_deg"]] for c in feti]
    page.select_option("#signals-joint", label="right hind coxa-femur")
    page.wait_for_function("document.getElementById('signals').layout.title.text.startsWith('right hind')")
    assert "angle, replicate 2" in {t["name"] for t in traces(page, "signals")}
    page.click("#replicates-run")  # again, the same count: drawn from the replicates it has
    page.wait_for_function("!document.getElementById('replicates-run').disabled")
    assert len(posts) == 2

    # No internal name ("L1_CFe", "f_hz") and no long float on screen with the replicates drawn.
    check_words(tab, internal_names(live_server), "a run with its replicates")
    # The longer legends cover no other text (labels, titles, toolbars) at either window size.
    for width, height in SIZES:
        page.set_viewport_size({"width": width, "height": height})
        for where in ("#body-panels", "#signals-panel"):
            page.locator(where).scroll_into_view_if_needed()
            settle(tab)
            assert overlaps(tab) == [], (where, width, overlaps(tab))
    assert tab.errors == []
