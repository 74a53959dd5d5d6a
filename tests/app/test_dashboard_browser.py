"""The dashboard in a real browser (Debian's Chromium through Playwright) against a real server:
maps render, clicks simulate, a beetle replay plays and seeks, a shared URL restores the view,
API errors show next to their form, and nothing reaches the console as an error."""

from __future__ import annotations

import base64
import json
import math
import re

import pytest
from playwright.sync_api import sync_playwright

from app.polling import wait_for
from tests.app.browser import launch_browser, stable_screenshot
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)

# Each test drives a real page against a real server: 2-12 s on two cores.
pytestmark = [pytest.mark.browser, pytest.mark.slow]

PAGE_TIMEOUT_MS = 90_000  # two slow cores: the first sweep compiles the engine
PRESET = "fig6_4B"


# ---------- fixtures and helpers ----------

@pytest.fixture(scope="module")
def browser():
    with sync_playwright() as p:
        context = launch_browser(p)
        yield context
        context.close()


class Tab:
    """A page with what it logged: console errors and page errors, and any dialogs."""

    def __init__(self, context):
        self.page = context.new_page()
        self.page.set_viewport_size({"width": 1440, "height": 1000})
        self.page.set_default_timeout(PAGE_TIMEOUT_MS)
        self.errors: list[str] = []
        self.dialogs: list[str] = []
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(f"pageerror: {e}"))

        def dialog(d):
            self.dialogs.append(d.message)
            d.dismiss()
        self.page.on("dialog", dialog)

    def open(self, server, hash_: str = "") -> "Tab":
        self.page.goto(server.url + hash_)
        self.page.wait_for_function("window.__dashboardReady === true")
        return self

    def state(self) -> dict:
        return self.page.evaluate("window.dashboardState()")

    def wait_map_done(self):
        self.page.wait_for_function(
            "window.dashboardState().sweepStatus === 'done' && "
            "document.getElementById('map').data && document.getElementById('map').data[0].type === 'contour'")

    def wait_clicked_done(self, n: int):
        self.page.wait_for_function(
            f"(() => {{ const c = window.dashboardState().clicked; "
            f"return c.length === {n} && c.every(x => x.status === 'done'); }})()")

    def simulate_stored(self, n: int):
        """Press Simulate on the ``n``-th clicked cell (from 1) once its stored metrics show: a
        costly model's computed cell runs only when asked (docs/service.md)."""
        self.page.wait_for_function(f"window.dashboardState().clicked.length >= {n}")
        index = self.page.evaluate(f"window.dashboardState().clicked[{n - 1}].index")
        self.page.locator(f"#cell-metrics li[data-index='{index}'] button").click()

    def click_map(self, fx: float, fy: float):
        """Click the map's plot area at fractions (fx from the left, fy from the top), scrolled
        into the window first, as a reader would (a click on a beetle cell scrolls to the 3D view)."""
        self.page.locator("#map").scroll_into_view_if_needed()
        box = self.page.locator("#map .nsewdrag").first.bounding_box()
        self.page.mouse.click(box["x"] + fx * box["width"], box["y"] + fy * box["height"])

    def close(self):
        self.page.close()


@pytest.fixture
def tab(browser):
    t = Tab(browser)
    yield t
    t.close()


def preset(server, name: str) -> dict:
    with server.api() as c:
        return next(p for p in c.get("/api/presets").json()["presets"] if p["name"] == name)


def simulation_ids(server) -> set[str]:
    with server.api() as c:
        return {it["id"] for it in c.get("/api/simulations", params={"limit": 500}).json()["items"]}


def viewer_state(server) -> dict:
    with server.api() as c:
        return c.get("/api/viewer/state").json()


def scene_shot(page) -> bytes:
    """A screenshot of the 3D scene once it has finished drawing."""
    clip = scene_clip(page)
    return stable_screenshot(lambda: page.screenshot(clip=clip))


def scene_clip(page) -> dict:
    """The middle of the viewer iframe: the 3D scene without viser's panel and notices (the
    viewer scrolled into the window first: the gallery and the maps sit above it)."""
    frame = page.locator("#viewer-frame")
    frame.scroll_into_view_if_needed()
    box = frame.bounding_box()
    return {"x": box["x"] + 0.05 * box["width"], "y": box["y"] + 0.35 * box["height"],
            "width": 0.63 * box["width"], "height": 0.6 * box["height"]}


# ---------- tests ----------

def test_dashboard_loads_without_console_errors(tab, live_server):
    tab.open(live_server)
    with live_server.api() as c:
        presets = c.get("/api/presets").json()["presets"]
        viewer_url = c.get("/api/viewer").json()["url"]
    groups = tab.page.evaluate(
        "[...document.querySelectorAll('#preset-select optgroup')].map(g => [g.label, g.children.length])")
    assert [label.split(":")[0] for label, _ in groups] == ["Chapter 5", "Chapter 6", "Chapter 7"]
    assert sum(n for _, n in groups) == len(presets)
    for chapter, (_, n) in zip("567", groups):
        assert n == sum(p["name"].startswith(f"fig{chapter}_") for p in presets)
    unlabelled = tab.page.evaluate("""[...document.querySelectorAll('input, select, textarea')]
        .filter(e => !e.labels.length && !e.getAttribute('aria-label')).map(e => e.id || e.outerHTML)""")
    assert unlabelled == []
    src = tab.page.get_attribute("#viewer-frame", "src")
    assert src.startswith(viewer_url) and "hideViserLogo" in src
    # Wait for the viewer to connect and draw, so its console output is in too: its panel's
    # play button comes from the server over the websocket, after the page's scripts ran.
    viewer = tab.page.frame_locator("#viewer-frame")
    viewer.locator("canvas").first.wait_for()
    # Chromium does not animate a frame below the fold, and viser's panel mounts its controls
    # through animation frames: the panel shows once the view is on screen, as for a person.
    # It starts minimised (the page has the controls); opened, it has its play button.
    tab.page.locator("#viewer-frame").scroll_into_view_if_needed()
    viewer.locator("[aria-label='Expand panel']").first.click()
    viewer.get_by_role("button", name=re.compile(r"^(Play|Pause)$")).wait_for()
    assert tab.errors == []
    assert tab.dialogs == []


def test_preset_map_renders_as_the_thesis_draws_it(tab, live_server):
    spec = preset(live_server, PRESET)["spec"]
    tab.open(live_server)
    tab.page.select_option("#preset-select", PRESET)
    tab.page.click("#preset-run")
    tab.wait_map_done()
    # Our regime labels follow the finished map (GET /api/sweeps/ID/thesis).
    tab.page.wait_for_function("(window.dashboardState().thesis || {regimes: {labels: []}}).regimes.labels.length > 0")
    fig = tab.page.evaluate("""(() => {
        const gd = document.getElementById('map');
        const main = gd.data[0];
        return {z: main.z, x: main.x, y: main.y, types: [gd._fullLayout.xaxis.type, gd._fullLayout.yaxis.type],
                shapes: gd.layout.shapes.map(s => ({x0: s.x0, y0: s.y0, xref: s.xref, yref: s.yref, dash: s.line.dash})),
                regimes: gd.data.filter(t => t.legendgroup === 'regimes').map(t => t.text[0]),
                colorbar: main.colorbar.title.text, hover: gd.data.find(t => t.name === 'map cells').text[0][0]};
    })()""")
    nx, ny = (a["count"] for a in spec["axes"])
    assert len(fig["z"]) == ny and all(len(row) == nx for row in fig["z"])
    assert len(fig["x"]) == nx and len(fig["y"]) == ny
    with live_server.api() as c:
        result = c.get(f"/api/sweeps/{tab.state()['sweepId']}").json()["result"]
    values = result["values"]  # values[i][j]: axes[0][i], axes[1][j]; plotly's z is [row = y][col = x]
    for i, j in ((0, 0), (nx - 1, 0), (nx // 3, ny - 1), (nx // 2, ny // 2)):
        assert fig["z"][j][i] == pytest.approx(values[i][j])
    assert fig["types"] == ["log" if a["scale"] == "log" else "linear" for a in spec["axes"]]
    dashed = {(s["xref"], s["x0"]) if s["xref"] == "x" else (s["yref"], s["y0"])
              for s in fig["shapes"] if s["dash"] == "dash"}
    assert dashed == {("x", 1), ("y", 1)}  # 1 lies inside both axes
    assert {"<b>I</b>", "<b>II</b>", "<b>III</b>"} <= set(fig["regimes"])
    assert result["unit"] in fig["colorbar"]
    # A cell's hover (the cells' own trace, map.js hoverGrid): both axes, the value and its unit.
    assert fig["hover"].count(" = ") == 3 and fig["hover"].split("<br>")[2].endswith(result["unit"]), fig["hover"]
    assert tab.page.inner_text("#map-backend") == ""  # a model with one engine names none
    assert tab.errors == []


def test_flagged_cells_are_hatched(tab, live_server):
    tab.open(live_server, "#preset=fig6_4D&count=16")  # f_hat up to 10: some cells leave the valid range
    tab.wait_map_done()
    with live_server.api() as c:
        result = c.get(f"/api/sweeps/{tab.state()['sweepId']}").json()["result"]
    ax = [result["axes"][a["name"]] for a in result["spec"]["axes"]]
    expected = {(ax[0][i], ax[1][j]) for i, row in enumerate(result["flags"]) for j, f in enumerate(row) if f != 0}
    assert expected, "the preset should have flagged cells at this size"
    marks = tab.page.evaluate("document.getElementById('map').data.find(t => t.name === 'Flagged cells (hatched)')")
    assert set(zip(marks["x"], marks["y"])) == expected
    assert marks["marker"]["symbol"] == "line-ne"
    assert str(len(expected)) in tab.page.inner_text("#map-flags")
    assert tab.errors == []


def test_clicking_the_map_simulates_the_cell_and_draws_its_trajectory(tab, live_server):
    tab.open(live_server, f"#preset={PRESET}")
    tab.wait_map_done()
    before = simulation_ids(live_server)
    tab.click_map(0.75, 0.7)
    tab.page.wait_for_function("document.getElementById('traj').data && document.getElementById('traj').data.length > 0")
    state = tab.state()
    (clicked,) = state["clicked"]
    assert clicked["simId"] in simulation_ids(live_server) - before
    with live_server.api() as c:
        cell = c.get(f"/api/sweeps/{state['sweepId']}/cells/{clicked['index']}").json()
        job = c.get(f"/api/simulations/{clicked['simId']}").json()
    assert job["request"]["model"] == cell["model"]
    for name, value in cell["params"].items():
        assert job["request"]["params"][name] == pytest.approx(value)
    theta = tab.page.evaluate("document.getElementById('traj').data[0]")
    assert theta["y"][0] == pytest.approx(job["result"]["theta_deg"][0])
    assert theta["x"][-1] == pytest.approx(job["result"]["t"][-1], rel=0.05)

    tab.click_map(0.2, 0.3)
    tab.wait_clicked_done(2)
    traces = tab.page.evaluate(
        "document.getElementById('traj').data.filter(t => t.showlegend !== false).map(t => [t.name, t.line.color])")
    assert len(traces) == 2 and traces[0][1] != traces[1][1]
    marks = tab.page.evaluate("document.getElementById('map').data.find(t => t.name === 'Clicked cells (numbered)')")
    assert len(marks["x"]) == 2
    tab.page.click("#traj-clear")
    assert tab.state()["clicked"] == []
    assert tab.page.evaluate("document.getElementById('map').data.every(t => t.name !== 'Clicked cells (numbered)')")
    assert tab.page.evaluate("!(document.getElementById('traj').data || []).length")
    assert tab.errors == []


def test_a_shared_url_restores_the_view(browser, live_server):
    first = Tab(browser).open(live_server, f"#preset={PRESET}")
    try:
        first.wait_map_done()
        first.click_map(0.7, 0.75)
        first.wait_clicked_done(1)
        first.click_map(0.3, 0.25)
        first.wait_clicked_done(2)
        first.page.fill("#level-input", "30")
        first.page.click("#level-form button")
        shared = first.state()
        names = first.page.evaluate(
            "document.getElementById('traj').data.filter(t => t.showlegend !== false).map(t => t.name)")
        assert f"preset={PRESET}" in shared["url"]
    finally:
        first.close()
    second = Tab(browser)
    try:
        second.page.goto(shared["url"])
        second.page.wait_for_function("window.__dashboardReady === true")
        second.wait_clicked_done(2)
        restored = second.state()
        assert restored["source"] == shared["source"]
        assert [c["index"] for c in restored["clicked"]] == [c["index"] for c in shared["clicked"]]
        assert restored["levels"] == [30]
        assert second.page.input_value("#preset-select") == PRESET
        assert second.page.evaluate(
            "document.getElementById('traj').data.filter(t => t.showlegend !== false).map(t => t.name)") == names
        assert second.errors == []
    finally:
        second.close()


def test_api_errors_show_next_to_the_form(tab, live_server):
    tab.open(live_server)
    page = tab.page
    page.click("#custom-card summary")
    page.select_option("#custom-model", "antagonistic")
    page.fill("#axis-0-start", "0")  # a log axis cannot start at 0
    page.click("#custom-run")
    page.locator("#custom-errors li").first.wait_for()
    spec = page.evaluate("""(() => ({model: 'antagonistic', metric: document.getElementById('custom-metric').value,
        duration: Number(document.getElementById('custom-duration').value)}))()""")
    assert spec["model"] == "antagonistic"
    # The page shows the field and reason the API gives for the same spec.
    shown = page.inner_text("#custom-errors")
    axis = page.input_value("#axis-0-name")
    with live_server.api() as c:
        body = {"spec": {**spec, "axes": [{"name": axis, "start": 0, "stop": float(page.input_value("#axis-0-stop")),
                                          "count": 4, "scale": "log"}],
                         "stimulus": {"kind": "sine"}}}
        resp = c.post("/api/sweeps", json=body)
    assert resp.status_code == 422
    detail = resp.json()["detail"][0]
    assert ".".join(str(p) for p in detail["loc"] if p != "body") in shown
    assert detail["msg"] in shown
    assert tab.dialogs == []
    # The browser logs the refused request itself; nothing else may reach the console.
    assert [e for e in tab.errors if "422" not in e] == []


def test_edit_as_custom_sweep_keeps_a_presets_metric_and_stimulus(tab, live_server):
    """Fig. 7.3B maps a sine metric (theta_p2p) under the beetle's FeTi profile, which has an
    f_hat: the form offers that metric under that stimulus (GET /api/models: the metric's
    `stimuli`), instead of disabling it and quietly picking another."""
    spec = preset(live_server, "fig7_3B")["spec"]
    with live_server.api() as c:
        model = next(m for m in c.get("/api/models").json()["models"] if m["name"] == spec["model"])
    metric = next(m for m in model["metrics"] if m["name"] == spec["metric"])
    assert spec["stimulus"]["kind"] in metric["stimuli"]
    tab.open(live_server, "#preset=fig7_3B")
    page = tab.page
    page.select_option("#preset-select", "fig7_3B")
    page.click("#preset-edit")
    assert page.input_value("#custom-model") == spec["model"]
    assert page.input_value("#custom-stimulus") == spec["stimulus"]["kind"]
    assert page.input_value("#custom-metric") == spec["metric"]
    assert not page.locator(f"#custom-metric option[value='{spec['metric']}']").is_disabled()
    # Every metric offered is one the registry computes under the stimulus shown.
    offered = page.evaluate("[...document.querySelectorAll('#custom-metric option')].filter(o => !o.disabled).map(o => o.value)")
    assert set(offered) == {m["name"] for m in model["metrics"]
                            if spec["stimulus"]["kind"] in m["stimuli"] and not m["needs_trace"]}
    axes = page.evaluate("[...document.querySelectorAll('#axis-0-name option')].map(o => o.value)")
    assert axes == model["sweep_axes"][spec["stimulus"]["kind"]]
    assert tab.errors == []


def test_place_my_joint_is_built_from_the_models_physical_inputs(tab, live_server):
    with live_server.api() as c:
        models = c.get("/api/models").json()["models"]
    scalable = [m for m in models if m["scalable"]]
    assert scalable and all(m["physical_inputs"] for m in scalable)
    tab.open(live_server, "#thesis=1")  # no map: the form shows the first scalable model
    page = tab.page
    page.click("#scale-card summary")
    assert page.evaluate("[...document.getElementById('scale-model').options].map(o => o.value)") == \
        [m["name"] for m in scalable]
    for m in scalable:
        page.select_option("#scale-model", m["name"])
        fields = page.evaluate("""[...document.querySelectorAll('#scale-fields input')]
            .map(i => [i.name, i.value === '' ? null : Number(i.value)])""")
        assert fields == [[p["name"], p["default"]] for p in m["physical_inputs"]]
    assert tab.errors == []


def test_contour_level_and_my_joint_overlay_the_map(tab, live_server):
    tab.open(live_server, f"#preset={PRESET}")
    tab.wait_map_done()
    page = tab.page
    page.fill("#level-input", "30")
    page.click("#level-form button")
    level = page.evaluate("document.getElementById('map').data.find(t => t.name === 'Contour at 30')")
    assert level["type"] == "contour" and level["contours"]["start"] == level["contours"]["end"] == 30
    assert "levels=30" in tab.state()["url"]

    page.click("#scale-card summary")
    page.fill("#scale-kappa_j", "840")
    page.click("#scale-form button")
    page.wait_for_function("document.getElementById('map').data.some(t => t.name === 'My joint')")
    physical = {name: float(page.input_value(f"#scale-{name}"))
                for name in ("kappa_j", "beta_j", "m", "l", "L0", "beta_max", "tau")}
    with live_server.api() as c:
        groups = c.post("/api/scale", json={"model": "antagonistic", "physical": physical}).json()["groups"]
    mark = page.evaluate("document.getElementById('map').data.find(t => t.name === 'My joint')")
    assert mark["x"][0] == pytest.approx(groups["eta_a"]) and mark["y"][0] == pytest.approx(groups["eta_j"])
    assert math.isfinite(groups["eta_j"])
    assert page.locator("#scale-groups tbody tr").count() == len(groups)
    assert tab.errors == []


def thesis_legend(tab) -> list[str]:
    return tab.page.evaluate("document.getElementById('map').data"
                             ".filter(t => t.showlegend && t.legendgroup === 'thesis').map(t => t.name)")


def test_a_first_visit_draws_the_reference_map_without_a_click(tab, live_server):
    with live_server.api() as c:
        reference = c.get("/api/gallery").json()["reference"]
    tab.page.goto(live_server.url)
    tab.wait_map_done()  # no click, no submit
    state = tab.state()
    assert state["source"] == {"preset": reference}
    assert f"preset={reference}" in state["url"]
    assert tab.page.input_value("#preset-select") == reference
    spec = preset(live_server, reference)["spec"]
    z = tab.page.evaluate("document.getElementById('map').data[0].z")
    assert len(z) == spec["axes"][1]["count"] and len(z[0]) == spec["axes"][0]["count"]
    # The gallery lists every figure; the reference map's card is ready with its thumbnail drawn.
    with live_server.api() as c:
        presets = c.get("/api/presets").json()["presets"]
    tab.page.wait_for_function(f"document.querySelector('#gallery-list li[data-name=\"{reference}\"]')"
                               ".dataset.status === 'done'")
    cards = tab.page.evaluate("[...document.querySelectorAll('#gallery-list li[data-name]')].map(l => [l.dataset.name, "
                              "l.querySelector('strong').textContent])")
    assert sorted(n for n, _ in cards) == sorted(p["name"] for p in presets)  # in the thesis's order
    assert dict(cards)[reference] == preset(live_server, reference)["figure"]
    painted = tab.page.evaluate(f"""(() => {{
        const c = document.querySelector('#gallery-list li[data-name="{reference}"] canvas');
        const px = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        const colours = new Set();
        for (let k = 0; k < px.length; k += 4) colours.add(px[k] + ',' + px[k + 1] + ',' + px[k + 2]);
        return colours.size; }})()""")
    assert painted > 5  # a picture, not the blank card
    # No internal metric or model name on screen (as a word of its own).
    text = tab.page.inner_text("#map-title") + " " + tab.page.inner_text("#preset-info")
    for name in (spec["metric"], spec["model"]):
        assert not re.search(rf"(?<![\w-]){re.escape(name)}(?![\w-])", text), name
    assert tab.errors == []


def test_url_state_wins_over_the_first_visit_map(tab, live_server):
    tab.open(live_server, "#preset=fig6_4D&count=8")
    tab.wait_map_done()
    assert tab.state()["source"] == {"preset": "fig6_4D", "count": 8}
    assert tab.errors == []


def test_the_thesis_layer_on_fig6_4B_is_toggleable_and_apart_from_our_labels(tab, live_server):
    tab.open(live_server, f"#preset={PRESET}&count=24")
    tab.wait_map_done()
    tab.page.wait_for_function("window.dashboardState().thesis && window.dashboardState().thesis.regimes.labels.length")
    claims = preset(live_server, PRESET)["claims"]
    legend = thesis_legend(tab)
    assert len(legend) == len(claims) and all(n.startswith("Thesis: ") for n in legend)
    over = tab.state()["thesis"]
    # Our regime labels sit where the server's criterion put them, on our map, not at the
    # thesis's points; their hover says what the regime means.
    ours = tab.page.evaluate("document.getElementById('map').data.filter(t => t.legendgroup === 'regimes')")
    assert [t["text"][0] for t in ours] == [f"<b>{lab['name']}</b>" for lab in over["regimes"]["labels"]]
    meaning = {r["name"]: r["meaning"] for r in over["regimes"]["names"]}
    for t, lab in zip(ours, over["regimes"]["labels"]):
        assert t["x"] == [pytest.approx(lab["at"]["eta_a"])] and t["y"] == [pytest.approx(lab["at"]["eta_j"])]
        assert t["hovertemplate"].startswith(f"<b>Our regime {lab['name']}</b>")
        assert meaning[lab["name"]].split()[0] in t["hovertemplate"]
    tab.page.click("#thesis-details summary")
    assert tab.page.locator("#thesis-claims li").count() == len(claims)
    assert claims[0]["quote"] in tab.page.inner_text("#thesis-claims")
    tab.page.uncheck("#thesis-toggle")
    assert thesis_legend(tab) == []
    assert "thesis=0" in tab.state()["url"]
    tab.page.check("#thesis-toggle")
    assert len(thesis_legend(tab)) == len(claims)
    assert tab.errors == []


def test_two_readings_side_by_side_with_their_difference(tab, live_server):
    tab.open(live_server, f"#preset={PRESET}&count=8")
    tab.wait_map_done()
    page = tab.page
    page.click("#compare-card summary")
    page.select_option("#compare-reading", "L_min/L_0")
    page.select_option("#compare-a", "0.5")
    page.select_option("#compare-b", "0.25")
    page.click("#compare-run")
    page.wait_for_function("window.dashboardState().compare.done && "
                           "['compare-map-a', 'compare-map-b', 'compare-diff'].every(id => document.getElementById(id).data)")
    st = tab.state()["compare"]
    with live_server.api() as c:
        a = c.get(f"/api/sweeps/{st['a']}").json()["result"]
        b = c.get(f"/api/sweeps/{st['b']}").json()["result"]
    assert a["spec"]["fixed"]["lmin_ratio"] == 0.5 and b["spec"]["fixed"]["lmin_ratio"] == 0.25
    z = page.evaluate("['compare-map-a', 'compare-map-b', 'compare-diff'].map(id => document.getElementById(id).data[0].z)")
    for i, j in ((0, 0), (3, 5), (7, 7)):
        assert z[0][j][i] == pytest.approx(a["values"][i][j]) and z[1][j][i] == pytest.approx(b["values"][i][j])
        assert z[2][j][i] == pytest.approx(b["values"][i][j] - a["values"][i][j])
    assert "cmp=" in tab.state()["url"]
    # Hovering map A shows the same cell's label on B and on the difference.
    page.locator("#compare-panel").scroll_into_view_if_needed()
    box = page.locator("#compare-map-a .nsewdrag").first.bounding_box()
    page.mouse.move(box["x"] + 0.4 * box["width"], box["y"] + 0.4 * box["height"])
    page.wait_for_function("['compare-map-b', 'compare-diff'].every(id => "
                           "document.querySelectorAll('#' + id + ' .hoverlayer .hovertext').length === 1)")
    labels = page.evaluate("['compare-map-a', 'compare-map-b'].map(id => "
                           "document.querySelector('#' + id + ' .hoverlayer .hovertext').textContent)")
    xy = [t.split(f"{a['unit']}")[0].rsplit("=", 1)[0] for t in labels]  # the axis part of each label
    assert xy[0] == xy[1]
    # A click on the difference map simulates the cell under both readings.
    page.mouse.move(0, 0)
    box = page.locator("#compare-diff .nsewdrag").first.bounding_box()
    page.mouse.click(box["x"] + 0.6 * box["width"], box["y"] + 0.6 * box["height"])
    page.wait_for_function("document.getElementById('traj').data && "
                           "document.getElementById('traj').data.filter(t => t.showlegend !== false).length === 2")
    # The URL restores both maps.
    second = Tab(tab.page.context)
    try:
        second.page.goto(tab.state()["url"])
        second.page.wait_for_function("window.dashboardState().compare && window.dashboardState().compare.done")
        again = second.state()["compare"]
        assert (again["a"], again["b"]) == (st["a"], st["b"])
        assert second.errors == []
    finally:
        second.close()
    assert tab.errors == []


def spec_hash(spec: dict) -> str:
    """The URL state of a custom sweep (base64url JSON, as static/js/url_state.js writes it)."""
    return "#spec=" + base64.urlsafe_b64encode(json.dumps(spec).encode()).decode().rstrip("=")


def small_custom_spec(server, count: int = 6) -> dict:
    """Fig. 6.4B's sweep (antagonistic model, eta_a x eta_j) as a custom sweep of count x count."""
    spec = {k: v for k, v in preset(server, PRESET)["spec"].items() if k != "title"}
    spec["axes"] = [{**a, "count": count} for a in spec["axes"]]
    return spec


def run_custom_form(tab, fixed: dict | None = None, axis0: dict | None = None):
    """Change the custom-sweep form (loaded with the map shown) and run it; wait for its map."""
    page = tab.page
    before = tab.state()["sweepId"]
    text = page.input_value("#custom-fixed")
    for name, value in (fixed or {}).items():
        text, n = re.subn(rf"^{name}=.*$", f"{name}={value}", text, flags=re.M)
        assert n == 1
    page.fill("#custom-fixed", text)
    for field, value in (axis0 or {}).items():
        page.fill(f"#axis-0-{field}", str(value))
    drawn = len(tab.state()["drawn"])
    page.click("#custom-run")
    page.wait_for_function(f"window.dashboardState().sweepId !== {json.dumps(before)}")
    tab.wait_map_done()
    page.wait_for_function(f"window.dashboardState().drawn.length === {drawn + 1}")  # its whole grid is in


def drawn_options(page) -> list[dict]:
    # The form is filled on the card's "toggle" event, which fires after the click returns.
    page.wait_for_function("document.querySelectorAll('#compare-reading option').length > 0")
    return page.evaluate("[...document.querySelectorAll('#compare-reading optgroup')]"
                         ".filter(g => g.label.startsWith('A map drawn before'))"
                         ".flatMap(g => [...g.querySelectorAll('option')].map(o => ({value: o.value, text: o.textContent})))")


def compared_z(page) -> list:
    page.wait_for_function("window.dashboardState().compare && window.dashboardState().compare.done && "
                           "['compare-map-a', 'compare-map-b', 'compare-diff'].every(id => document.getElementById(id).data)")
    return page.evaluate("['compare-map-a', 'compare-map-b', 'compare-diff'].map(id => document.getElementById(id).data[0].z)")


def test_compare_a_custom_sweep_with_another_drawn_before_over_the_same_grid(tab, live_server):
    spec = small_custom_spec(live_server)
    assert spec["fixed"]["mu_c"] == 1.0
    tab.open(live_server, spec_hash(spec))
    tab.wait_map_done()
    page = tab.page
    page.wait_for_function("window.dashboardState().drawn.length === 1")
    run_custom_form(tab, fixed={"mu_c": 2})  # the map shown (A): mu_c = 2
    assert [d.get("spec", {}).get("fixed", {}).get("mu_c") for d in tab.state()["drawn"]] == [1.0, 2.0]
    page.click("#compare-card summary")
    options = drawn_options(page)
    with live_server.api() as c:
        model = next(m for m in c.get("/api/models").json()["models"] if m["name"] == spec["model"])
        symbol = next(p["symbol"] for p in model["params"] if p["name"] == "mu_c")
    # an <option> holds plain text: the symbol as the page writes it there (μ_c as "μ(c)")
    plain = page.evaluate("s => import('/static/js/registry.js').then((m) => m.plainSymbol(s))", symbol)
    assert len(options) == 1 and f"{plain} = 1 (here 2)" in options[0]["text"]
    assert "mu_c" not in options[0]["text"]  # symbols, not internal names
    page.select_option("#compare-reading", options[0]["value"])
    page.click("#compare-run")
    z = compared_z(page)
    st = tab.state()["compare"]
    assert st["choice"]["other_source"] == {"spec": spec}
    with live_server.api() as c:
        a = c.get(f"/api/sweeps/{st['a']}").json()["result"]
        b = c.get(f"/api/sweeps/{st['b']}").json()["result"]
    assert a["spec"]["fixed"]["mu_c"] == 2.0 and b["spec"]["fixed"]["mu_c"] == 1.0
    assert a["spec"]["axes"] == b["spec"]["axes"]
    n = len(a["values"])
    assert n == 6 and len(z[2]) == 6
    differs = 0
    for i in range(n):
        for j in range(n):
            va, vb = a["values"][i][j], b["values"][i][j]
            assert z[0][j][i] == pytest.approx(va) and z[1][j][i] == pytest.approx(vb)
            if va is None or vb is None:
                assert z[2][j][i] is None
            else:
                assert z[2][j][i] == pytest.approx(vb - va)
                differs += abs(vb - va) > 1e-9
    assert differs > 0  # mu_c changes the map: the difference is not empty
    sub = symbol.replace("_", "")  # the title subscripts the symbol (HTML)
    assert page.inner_text("#compare-title") == f"Two maps: A: {sub} = 2 · B: {sub} = 1"
    # A click on map B simulates the cell in both sweeps.
    page.locator("#compare-panel").scroll_into_view_if_needed()
    box = page.locator("#compare-map-b .nsewdrag").first.bounding_box()
    page.mouse.click(box["x"] + 0.5 * box["width"], box["y"] + 0.5 * box["height"])
    page.wait_for_function("document.getElementById('traj').data && "
                           "document.getElementById('traj').data.filter(t => t.showlegend !== false).length === 2")
    # The URL holds both custom sweeps: a reload restores the comparison.
    url = tab.state()["url"]
    assert "spec=" in url and "cmp=" in url
    second = Tab(tab.page.context)
    try:
        second.page.goto(url)
        second.page.wait_for_function("window.__dashboardReady === true")
        again = compared_z(second.page)
        st2 = second.state()["compare"]
        assert (st2["a"], st2["b"]) == (st["a"], st["b"])
        assert again == z
        assert second.state()["source"] == tab.state()["source"]
        assert second.errors == []
    finally:
        second.close()
    assert tab.errors == []


def test_compare_does_not_offer_a_map_drawn_before_over_another_grid(tab, live_server):
    tab.open(live_server, spec_hash(small_custom_spec(live_server)))
    tab.wait_map_done()
    page = tab.page
    page.wait_for_function("window.dashboardState().drawn.length === 1")
    run_custom_form(tab, axis0={"count": 5})  # the map shown: 5 cells along eta_a, not 6
    page.click("#compare-card summary")
    assert drawn_options(page) == []
    page.wait_for_selector("#compare-unaligned:not([hidden])")
    why = page.inner_text("#compare-unaligned")
    assert "grid differs" in why and "6 cells along" in why and "here 5" in why
    assert "eta_a" not in why
    assert tab.state()["compare"]["choice"] is None
    assert tab.errors == []


BEETLE_MAP = "#preset=fig7_6_mean_speed_cm_s&count=2"


def test_the_thesis_layer_on_a_fig7_6_map(tab, live_server):
    tab.open(live_server, BEETLE_MAP)
    tab.wait_map_done()
    tab.page.wait_for_function("window.dashboardState().thesis !== null")
    legend = thesis_legend(tab)
    labels = [c["label"] for c in preset(live_server, "fig7_6_mean_speed_cm_s")["claims"]]
    assert legend and all(n.startswith("Thesis: ") for n in legend)
    assert any("region of interest" in n for n in legend) and len(legend) == len(labels)
    roi = tab.page.evaluate("document.getElementById('map').data.find(t => (t.name || '').includes('region of interest'))")
    assert (min(roi["x"]), max(roi["x"]), min(roi["y"]), max(roi["y"])) == (0.8, 2.0, 1.0, 10.0)
    title = tab.page.inner_text("#map-title")
    assert "mean_speed_cm_s" not in title and "v̄" in title
    main = tab.page.evaluate("(() => { const d = document.getElementById('map').data; "
                             "return [d[0].colorbar.title.text, d.find(t => t.name === 'map cells').text[0][0]]; })()")
    axes_titles = tab.page.evaluate("[document.getElementById('map').layout.xaxis.title.text, "
                                    "document.getElementById('map').layout.yaxis.title.text]")
    for text in (*main, *axes_titles):
        assert not any(name in text for name in ("mean_speed_cm_s", "f_hz", "S_mass")), text
    assert "cm/s" in main[0] and "Hz" in axes_titles[0]
    # The engine that computed it (the service's default backend for sweeps), named under the map.
    assert tab.page.inner_text("#map-backend").startswith("Computed on the cpu backend (")
    assert tab.errors == []


def test_a_mujoco_map_shows_an_eta_and_a_new_map_cancels_it(tab, live_server):
    # A first small beetle map (computed here, or earlier on this server) times the model's cells.
    with live_server.api() as c:
        first = c.post("/api/sweeps", json={"preset": "fig7_6_mean_speed_cm_s", "count": 2}).json()
        wait_for(lambda: c.get(first["url"]).json(), 300, 0.2, "the first beetle map",
                 until=lambda b: b["status"] == "done")
    # 36 beetles of 10 s (tens of seconds of work): still computing when the new map cancels it.
    tab.open(live_server, "#preset=fig7_6_p2p_ratio&count=6")
    tab.page.wait_for_function("/^ETA: \\d+ (s|min|h)/.test(document.getElementById('sweep-eta').textContent)")
    own = tab.state()["sweepId"]
    assert tab.state()["sweepStatus"] in ("queued", "running")
    tab.page.click(f"#gallery-list li[data-name='{PRESET}'] button")
    tab.wait_map_done()
    with live_server.api() as c:
        assert c.get(f"/api/sweeps/{own}").json()["status"] == "cancelled"
    assert tab.errors == []


def test_a_beetle_map_click_plays_its_replay_once_simulated(tab, live_server):
    tab.open(live_server, BEETLE_MAP)
    tab.wait_map_done()
    tab.click_map(0.25, 0.25)  # a computed cell: its stored metrics; Simulate runs and plays it
    tab.simulate_stored(1)
    tab.wait_clicked_done(1)
    sim = tab.state()["clicked"][0]["simId"]
    wait_for(lambda: viewer_state(live_server), 60, 0.1, "the replay to play",
             until=lambda v: v["loaded"] == sim and v["t"] > 0.3)
    assert tab.state()["run"] == sim
    tab.page.locator("#gait .nsewdrag").first.wait_for()
    # The click brought the 3D view (below the map) into the window, its panels starting on screen.
    tab.page.wait_for_function("(() => { const f = document.getElementById('viewer-frame').getBoundingClientRect(); "
                               "const g = document.getElementById('gait').getBoundingClientRect(); "
                               "return f.top >= 0 && f.bottom <= window.innerHeight + 1 && "
                               "g.top < window.innerHeight; })()", timeout=10_000)
    # The live form takes the clicked cell's parameters.
    with live_server.api() as c:
        params = c.get(f"/api/simulations/{sim}").json()["request"]["params"]
    assert float(tab.page.input_value("#live-f_hz")) == pytest.approx(params["f_hz"])
    assert float(tab.page.input_value("#live-S_mass")) == pytest.approx(params["S_mass"])
    # The trajectory panel: the tracked joint, its target dashed, the duty factors.
    dashed = tab.page.evaluate("document.getElementById('traj').data.filter(t => t.line && t.line.dash === 'dash').length")
    assert dashed >= 1
    assert "duty factor" in tab.page.evaluate(
        "document.getElementById('traj').layout.annotations.map(a => a.text).join(' ')")
    with live_server.api() as c:
        c.post("/api/viewer/control", json={"action": "pause"})
    assert tab.errors == []


def short_fig7_8_spec(server, duration: float = 2.0) -> dict:
    """Fig. 7.8A's sweep (the beetle on uneven ground at 0.2x, 1x, 5x joint stiffness) as a
    custom sweep of `duration` seconds per cell."""
    spec = {k: v for k, v in preset(server, "fig7_8_eta_j_scale")["spec"].items() if k != "title"}
    return {**spec, "duration": duration}


def path_traces(tab, which: str) -> list[dict]:
    return tab.page.evaluate(f"(document.getElementById('path-{which}').data || [])"
                             ".map(t => ({x: t.x, y: t.y, color: t.line.color, name: t.name}))")


def test_a_beetle_run_shows_its_body_path_from_above_and_from_the_side(tab, live_server):
    page = tab.page
    tab.open(live_server, spec_hash(short_fig7_8_spec(live_server)))
    page.wait_for_function("window.dashboardState().sweepStatus === 'done' && "
                           "(document.getElementById('map').data || []).length > 0")
    assert page.is_hidden("#path-panel")
    tab.click_map(0.02, 0.5)  # the compliant joints (0.2x)
    tab.simulate_stored(1)
    tab.wait_clicked_done(1)
    page.wait_for_function("(document.getElementById('path-xy').data || []).length === 1")
    assert page.is_visible("#path-xy") and page.is_visible("#path-xz")
    first = tab.state()["clicked"][0]["simId"]
    with live_server.api() as c:
        path = c.get(f"/api/simulations/{first}").json()["result"]["path"]
    assert len(path) > 10 and all(len(row) == 3 for row in path)
    (xy,), (xz,) = path_traces(tab, "xy"), path_traces(tab, "xz")
    for k in (0, -1):
        assert (xy["x"][k], xy["y"][k]) == (path[k][0], path[k][1])
        assert (xz["x"][k], xz["y"][k]) == (path[k][0], path[k][2])
    assert len(xy["x"]) <= len(path)
    # The same colour as the run's joint angle in the trajectory panel; units on the axes;
    # the top view at equal aspect.
    traj_colour = page.evaluate("document.getElementById('traj').data[0].line.color")
    assert xy["color"] == xz["color"] == traj_colour
    titles = page.evaluate("['path-xy', 'path-xz'].map(id => { const l = document.getElementById(id).layout; "
                           "return [l.xaxis.title.text, l.yaxis.title.text]; })")
    assert titles == [["x [cm]", "y [cm]"], ["x [cm]", "z [cm]"]]
    assert page.evaluate("document.getElementById('path-xy').layout.yaxis.scaleanchor") == "x"

    # A second clicked run (5x) adds its path in its own colour.
    tab.click_map(0.98, 0.5)
    tab.simulate_stored(2)
    tab.wait_clicked_done(2)
    page.wait_for_function("(document.getElementById('path-xz').data || []).length === 2")
    second = tab.state()["clicked"][1]["simId"]
    with live_server.api() as c:
        path2 = c.get(f"/api/simulations/{second}").json()["result"]["path"]
    xy2, xz2 = path_traces(tab, "xy")[1], path_traces(tab, "xz")[1]
    assert (xy2["x"][-1], xy2["y"][-1], xz2["y"][-1]) == (path2[-1][0], path2[-1][1], path2[-1][2])
    assert xy2["color"] == xz2["color"] != xy["color"]
    assert [t["color"] for t in path_traces(tab, "xy")] == \
        page.evaluate("document.getElementById('traj').data.filter(t => t.showlegend !== false).map(t => t.line.color)")
    with live_server.api() as c:
        c.post("/api/viewer/control", json={"action": "pause"})

    # A single joint's map: its clicked run has no body path, and the panel hides.
    page.click(f"#gallery-list li[data-name='{PRESET}'] button")
    tab.wait_map_done()
    assert page.is_hidden("#path-panel")
    tab.click_map(0.5, 0.5)
    tab.wait_clicked_done(1)
    page.wait_for_function("(document.getElementById('traj').data || []).length > 0")
    assert page.is_hidden("#path-panel")
    assert tab.errors == []


# Last: once a beetle replay is loaded, every page renders its scene in software WebGL.
def test_beetle_replay_loads_plays_and_seeks_in_the_3d_view(tab, live_server):
    with live_server.api() as c:
        job = c.post("/api/simulations", json={"model": "beetle", "params": {"f_hz": 1.2},
                                               "stimulus": {"kind": "none"}, "duration": 2.0,
                                               "options": {"replay_fps": 30}}).json()
        wait_for(lambda: c.get(job["url"]).json(), 120, 0.1, "the beetle run", until=lambda b: b["status"] == "done")
    sim = job["id"]
    tab.open(live_server)
    page = tab.page
    page.frame_locator("#viewer-frame").locator("canvas").first.wait_for()
    empty = scene_shot(page)
    page.click("#runs-refresh")
    item = page.locator(f"#runs-list li[data-id='{sim}']")
    item.locator(".run-replay").click()
    wait_for(lambda: viewer_state(live_server), 30, 0.1, "the replay to load", until=lambda v: v["loaded"] == sim)
    page.wait_for_function("!document.getElementById('play-toggle').disabled")
    assert page.get_attribute(f"#runs-list li[data-id='{sim}'] .run-download", "href") == \
        f"/api/viewer/standalone/{sim}"
    assert page.get_attribute(f"#runs-list li[data-id='{sim}'] .run-bundle", "href") == f"/api/simulations/{sim}/bundle"
    page.locator("#gait .nsewdrag").first.wait_for()

    # Scrub to the start with the timeline slider.
    page.evaluate("""(() => { const s = document.getElementById('play-time'); s.value = '0';
                     s.dispatchEvent(new Event('input')); s.dispatchEvent(new Event('change')); })()""")
    wait_for(lambda: viewer_state(live_server), 10, 0.1, "the seek to 0", until=lambda v: v["frame"] == 0)
    at_start = scene_shot(page)
    assert at_start != empty  # the beetle is drawn

    # Play: the replay time advances; pause stops it.
    page.click("#play-toggle")
    wait_for(lambda: viewer_state(live_server), 30, 0.1, "playback to advance", until=lambda v: v["t"] > 0.2)
    page.click("#play-toggle")
    wait_for(lambda: viewer_state(live_server), 10, 0.1, "the pause", until=lambda v: not v["playing"])

    # Seek by clicking the gait diagram near its end; the cursor follows the replay time.
    # Scrolled into the window first: a click outside the viewport reaches nothing (seen in CI,
    # where the panels above the gait diagram drew late and pushed it down).
    page.locator("#gait").scroll_into_view_if_needed()
    box = page.locator("#gait .nsewdrag").first.bounding_box()
    page.mouse.click(box["x"] + 0.9 * box["width"], box["y"] + 0.5 * box["height"])
    late = wait_for(lambda: viewer_state(live_server), 30, 0.1, "the seek",
                    until=lambda v: v["t"] > 0.7 * v["duration"])
    assert late["frame"] > 0 and not late["playing"]
    page.wait_for_function(
        f"Math.abs(document.getElementById('gait').layout.shapes[0].x0 - {late['t']}) < 1e-6")
    seeked = scene_shot(page)
    assert seeked != at_start  # the pose changed
    assert tab.state()["run"] == sim
    assert tab.errors == []
