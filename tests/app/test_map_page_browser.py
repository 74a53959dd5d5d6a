"""The map page in Chromium where our map and the thesis part: the report's rows beside Fig.
7.6's map, the cell under the pointer in the hover and in a click (inside a regime label's box
too), the thesis's contour legend saying when our map never reaches its level, and replicates
asked for from the preset form (median and range in the hover).

Chapter 7 maps here are the stored whole Fig. 7.6A map (docs/data, computed by ``python -m sim
sweep``) drawn by the page's own modules, or a 2 × 2 beetle map of short walks."""

from __future__ import annotations

import base64
import json
import math

import pytest

from app.local_server import REPO_ROOT
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import Tab, browser, preset, tab  # noqa: F401  (fixtures)

pytestmark = [pytest.mark.browser, pytest.mark.slow]

STORED = REPO_ROOT / "docs" / "data" / "fig7_6_cfe_rmse_deg_printed.json"
FIG7_6A = "fig7_6_cfe_rmse_deg"


def stored_map(f_cells: slice = slice(None)) -> dict:
    """The stored Fig. 7.6A map (values[i][j]: f_hz[i], S_mass[j]), or its f cells ``f_cells``."""
    r = json.loads(STORED.read_text(encoding="utf-8"))
    r["axes"]["f_hz"] = r["axes"]["f_hz"][f_cells]
    r["values"] = r["values"][f_cells]
    r["flags"] = r["flags"][f_cells]
    r["extra"] = {k: v[f_cells] for k, v in r["extra"].items()}
    return r


# Draws `result` with the page's own modules (map.js, the page's labels and flag codes) and the
# thesis's layer of Fig. 7.6A into a fixed 800 x 600 plot at the window's top left.
DRAW = """async ([result, thesis]) => {
  const map = await import('/static/js/map.js');
  const page = await import('/static/js/page.js');
  const spec = result.spec;
  const o = { finished: true, label: (n) => page.labelOf(spec.model, n, spec), metricLabel: page.metricLabel(spec.model, spec.metric),
              isoLabel: (n) => page.metricLabel(spec.model, n), metricUnit: (n) => (page.catalog.models[spec.model].metrics
                .find((m) => m.name === n) || {}).unit, flagCodes: page.catalog.flag_codes, thesis, showThesis: true,
              levels: [], clicked: [], joint: null, view: null, plotWidth: 600, plotHeight: 600 };
  const fig = map.mapFigure(result, o);
  let div = document.getElementById('test-map');
  if (!div) {
    div = document.createElement('div');
    div.id = 'test-map';
    div.style.cssText = 'position: fixed; left: 0; top: 0; width: 800px; height: 600px; z-index: 10000; background: white';
    document.body.append(div);
  }
  await Plotly.newPlot(div, fig.data, fig.layout, {});
  return fig.data.filter((t) => t.legendgroup === 'thesis' && t.showlegend).map((t) => t.name);
}"""


def cell_pixel(page, div: str, x: float, y: float, dx: float = 0.0, dy: float = 0.0) -> tuple[float, float]:
    """The window pixel of data point (x, y) on plot ``div`` (log axes in log10), shifted by (dx, dy) px."""
    g = page.evaluate(f"""(() => {{ const gd = document.getElementById('{div}');
        const b = gd.querySelector('.nsewdrag').getBoundingClientRect();
        return {{b: [b.left, b.top, b.width, b.height], x: [gd._fullLayout.xaxis.range, gd._fullLayout.xaxis.type],
                 y: [gd._fullLayout.yaxis.range, gd._fullLayout.yaxis.type]}}; }})()""")
    left, top, w, h = g["b"]

    def frac(v, axis):
        (lo, hi), kind = axis
        t = math.log10(v) if kind == "log" else v
        return (t - lo) / (hi - lo)
    return left + frac(x, g["x"]) * w + dx, top + (1 - frac(y, g["y"])) * h + dy


def js3(v: float) -> str:
    """``v`` as JavaScript's ``toPrecision(3)`` writes it (0.1 <= |v| < 1000), as the hover does."""
    return f"{v:#.3g}".rstrip(".")


def nearest(values: list[float], v: float, log: bool) -> int:
    f = math.log10 if log else (lambda t: t)
    return min(range(len(values)), key=lambda k: abs(f(values[k]) - f(v)))


def hover_text(page, div: str, px: float, py: float) -> str:
    # The last hover's label first taken down: a label still up would be read as this one's (seen
    # under load, where the new hover came after the read).
    page.evaluate(f"Plotly.Fx.unhover(document.getElementById('{div}'))")
    page.wait_for_function(f"document.querySelectorAll('#{div} .hoverlayer .hovertext').length === 0")
    page.mouse.move(px - 1, py - 1)  # plotly reads a move within the plot (the first may enter it)
    page.mouse.move(px, py, steps=2)
    page.wait_for_function(f"document.querySelectorAll('#{div} .hoverlayer .hovertext').length > 0")
    return page.evaluate(f"[...document.querySelectorAll('#{div} .hoverlayer .hovertext')].map(e => e.textContent).join(' | ')")


def test_a_stored_fig7_6_maps_hover_holds_the_cell_not_the_thesis_quote(tab, live_server):
    tab.open(live_server)
    result = stored_map()
    thesis = {"claims": preset(live_server, FIG7_6A)["claims"], "regimes": None}
    legend = tab.page.evaluate(DRAW, [result, thesis])
    f, s = result["axes"]["f_hz"], result["axes"]["S_mass"]
    quotes = [c["quote"] for c in thesis["claims"]]
    for i, j in ((0, 0), (3, 4), (12, 15), (19, 8)):  # (the top right corner holds plotly's mode bar)
        # Off-centre within the cell, towards the next one (a log axis's cells are not symmetric in f).
        inward = (3 if i < len(f) - 1 else -3, -3 if j < len(s) - 1 else 3)  # the grid's last cells lie on its edge
        px, py = cell_pixel(tab.page, "test-map", f[i], s[j], *inward)
        text = hover_text(tab.page, "test-map", px, py)
        assert f"= {js3(result['values'][i][j])} deg" in text, text
        assert f"= {js3(f[i])}" in text and f"= {js3(s[j])}" in text and "Hz" in text, text
        assert not any(q[:40] in text for q in quotes), text
    # The whole map reaches 3 deg: the contour's legend entry is its plain label.
    eps = [n for n in legend if "3" in n and "ε" in n]
    assert eps and not any("not reached" in n for n in eps), legend
    assert tab.errors == []


def test_the_contour_legend_says_not_reached_when_our_least_is_above_it(tab, live_server):
    tab.open(live_server)
    high = stored_map(slice(18, 20))  # f = 7.8 and 10 Hz: every cell above 3 deg
    least = min(v for row in high["values"] for v in row if v is not None)
    assert least > 3
    thesis = {"claims": preset(live_server, FIG7_6A)["claims"], "regimes": None}
    legend = tab.page.evaluate(DRAW, [high, thesis])
    eps = [n for n in legend if "not reached" in n]
    assert len(eps) == 1 and eps[0].endswith(f"= 3 deg: not reached, our least is {float(f'{least:.3g}'):g} deg"), legend
    assert tab.errors == []


def test_a_click_inside_a_regime_labels_box_picks_the_cell_under_the_pointer(tab, live_server):
    # Fig. 6.4B at 40 cells a side: a cell (about 20 px) is narrower than a label's 30 px square.
    tab.open(live_server, "#preset=fig6_4B&count=40")
    tab.wait_map_done()
    tab.page.wait_for_function("(window.dashboardState().thesis || {regimes: {labels: []}}).regimes.labels.length > 0")
    tab.page.locator("#map").scroll_into_view_if_needed()
    label = tab.page.evaluate("window.dashboardState().thesis.regimes.labels[0]")
    with live_server.api() as c:
        result = c.get(f"/api/sweeps/{tab.state()['sweepId']}").json()["result"]
    xs, ys = result["axes"]["eta_a"], result["axes"]["eta_j"]
    lx, ly = label["at"]["eta_a"], label["at"]["eta_j"]
    px, py = cell_pixel(tab.page, "map", lx, ly, dx=12, dy=-12)  # inside the square, a cell up and right
    px, py = round(px), round(py)  # a mouse event's position is in whole pixels
    # The data point under that pixel, from the axis ranges alone: its nearest cell in log10.
    g = tab.page.evaluate("""(() => { const gd = document.getElementById('map');
        const b = gd.querySelector('.nsewdrag').getBoundingClientRect();
        return [b.left, b.top, b.width, b.height, gd._fullLayout.xaxis.range, gd._fullLayout.yaxis.range]; })()""")
    left, top, w, h, xr, yr = g
    x = 10 ** (xr[0] + (px - left) / w * (xr[1] - xr[0]))
    y = 10 ** (yr[0] + (1 - (py - top) / h) * (yr[1] - yr[0]))
    want = nearest(xs, x, True) * len(ys) + nearest(ys, y, True)
    label_cell = xs.index(lx) * len(ys) + ys.index(ly)
    assert want != label_cell  # the test means something: the pointer is over another cell
    tab.page.mouse.click(px, py)
    tab.page.wait_for_function("window.dashboardState().clicked.length === 1")
    assert tab.state()["clicked"][0]["index"] == want
    assert tab.errors == []


def to_hash(spec: dict) -> str:
    return "#spec=" + base64.urlsafe_b64encode(json.dumps(spec).encode()).decode().rstrip("=")


def test_fig7_6s_page_shows_its_report_rows_and_replicates_in_the_hover(tab, live_server):
    # Fig. 7.6A's preset on a 2 x 2 grid of short walks (6-10 Hz, the 3 strides after the 2 s
    # transient: 2.5 s at 6 Hz), 2 replicates a cell; the spec names the preset, so the page
    # shows the figure's thesis layer and report rows.
    spec = dict(preset(live_server, FIG7_6A)["spec"])
    spec["axes"] = [{**spec["axes"][0], "start": 6.0, "stop": 10.0, "count": 2},
                    {**spec["axes"][1], "start": 1.0, "stop": 2.0, "count": 2}]
    spec["duration"] = 0.5
    spec["replicates"] = 2
    tab.open(live_server, to_hash(spec))
    tab.wait_map_done()
    tab.page.wait_for_function("document.querySelectorAll('#report-rows li.report-check').length > 0", timeout=60_000)
    rows = tab.page.evaluate("[...document.querySelectorAll('#report-rows li.report-check')].map(li => ['quote', 'thesis', 'ours', "
                             "'verdict'].map(k => li.querySelector('.check-' + k).textContent))")
    with live_server.api() as c:
        checks = c.get("/api/report/checks", params={"figure": "Fig. 7.6A"}).json()["checks"]
        result = c.get(f"/api/sweeps/{tab.state()['sweepId']}").json()["result"]
    assert [r[3] for r in rows] == [c["verdict"] for c in checks]
    # The page writes the report's symbol notation as text ("η_a" as "ηₐ"), by the page's own rule.
    plain = tab.page.evaluate("xs => import('/static/js/registry.js').then((m) => xs.map((row) => row.map((s) => m.plainSymbol(s))))",
                              [[c["quote"], c["thesis"], c["ours"]] for c in checks])
    for k, (r, c, (quote, thesis_value, ours)) in enumerate(zip(rows, checks, plain)):
        # a sentence once for a run of checks on it
        assert r[0] == (quote if k == 0 or checks[k - 1]["quote"] != c["quote"] else "(the same sentence)")
        assert r[1] == thesis_value and r[2] == ours
    assert any("3°" in r[0] for r in rows)  # the ε = 3° contour's checks
    # The hover of a cell: its median and its replicates' range.
    f, s = result["axes"]["f_hz"], result["axes"]["S_mass"]
    lo, hi = result["extra"]["cfe_rmse_deg_min"], result["extra"]["cfe_rmse_deg_max"]
    tab.page.locator("#map").scroll_into_view_if_needed()
    for i, j in ((0, 0), (1, 0)):  # the bottom corners (plotly's mode bar sits at the top right)
        v = result["values"][i][j]
        text = hover_text(tab.page, "map", *cell_pixel(tab.page, "map", f[i], s[j], dx=3 - 6 * i, dy=-3))
        if v is None:
            assert "undefined" in text, text
            continue
        assert f"= {js3(v)} deg" in text and "median of 2 replicates" in text, text
        assert f"range {js3(lo[i][j])} – {js3(hi[i][j])}" in text, text
    assert tab.errors == []


def test_the_preset_form_asks_a_chapter_7_map_with_replicates(tab, live_server):
    """The form offers replicates for a model whose runs have them (the beetle) and none for a
    deterministic one; asked for, the request is the preset's spec (naming the preset) with them."""
    tab.open(live_server)
    tab.page.select_option("#preset-select", "fig6_4B")
    assert tab.page.locator("#preset-replicates").is_hidden()
    tab.page.select_option("#preset-select", FIG7_6A)
    assert tab.page.locator("#preset-replicates").is_visible()
    tab.page.fill("#preset-count", "2")
    tab.page.fill("#preset-replicates", "3")
    with tab.page.expect_response(lambda r: r.url.endswith("/api/sweeps") and r.request.method == "POST") as resp:
        tab.page.click("#preset-run")
    body = resp.value.request.post_data_json
    spec = body["spec"]
    want = preset(live_server, FIG7_6A)["spec"]
    assert spec["replicates"] == 3 and spec["preset"] == FIG7_6A and spec["title"] == want["title"]
    assert [a["count"] for a in spec["axes"]] == [2, 2]
    assert [(a["name"], a["start"], a["stop"]) for a in spec["axes"]] == [(a["name"], a["start"], a["stop"]) for a in want["axes"]]
    job_id = resp.value.json()["id"]
    with live_server.api() as c:  # the server took it as a map with replicates; stop its work
        job = c.get(f"/api/sweeps/{job_id}").json()
        c.delete(f"/api/sweeps/{job_id}")
    assert job["result"]["spec"]["replicates"] == 3
    assert tab.errors == []
