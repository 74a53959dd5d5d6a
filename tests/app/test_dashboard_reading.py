"""The dashboard as a researcher reads it, in a real browser (Debian's Chromium) against a real
server: Fig. 7.8 drawn as the thesis draws it with no click (each condition's path and gait from
the cells' own runs), no text box over another at 1280 x 800 and 1920 x 1080 (the first
screen, Fig. 7.8 and a beetle run), no internal parameter or metric name and no float of more
than 4 significant digits on screen, the gallery in the thesis's order, and exports (CSV with
units, figures as SVG with their titles, descriptive file names)."""

from __future__ import annotations

import html
import re

import pytest

from app.polling import wait_for
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import browser, preset, spec_hash, tab  # noqa: F401  (fixtures)

pytestmark = [pytest.mark.browser, pytest.mark.slow]

SIZES = [(1280, 800), (1920, 1080)]
FIRST = "#preset=fig6_4B&count=24&pts=100,300"  # the reference map, two clicked cells
NO_HOVER = "!document.querySelector('.hoverlayer .hovertext')"


def fig7_8_hash(server, duration: float = 1.0) -> str:
    """Fig. 7.8C's map (the beetle on uneven ground at 0.2x, 1x, 5x feedback gain) as a custom
    sweep of `duration` seconds per cell (still naming its preset, so the thesis's figure and
    its summary metrics apply): three short runs, computed once per module."""
    spec = {k: v for k, v in preset(server, "fig7_8_alpha")["spec"].items() if k != "title"}
    return spec_hash({**spec, "duration": duration})


def wait_conditions(tab):
    tab.page.wait_for_function("(document.getElementById('cond-gait').data || []).length === 3 && "
                               "(document.getElementById('cond-xz').data || []).length === 3")


def settle(tab):
    tab.page.mouse.move(0, 0)
    tab.page.wait_for_function(NO_HOVER)
    tab.page.wait_for_timeout(300)  # plotly's transitions


# Every visible text's boxes (HTML text nodes by line, SVG <text> whole) and every plot's
# toolbar, each with the element it belongs to, cut to what its scrolling or clipping
# ancestors show; pairs from different elements that overlap by more than 1.5 px both ways,
# within the window.
OVERLAPS_JS = r"""() => {
  const vw = innerWidth, vh = innerHeight;
  const boxes = [];
  const clipOf = (el) => {
    let c = { left: 0, top: 0, right: vw, bottom: vh };
    for (let e = el; e && e !== document.body; e = e.parentElement) {
      const s = getComputedStyle(e);
      if (s.overflowX === 'visible' && s.overflowY === 'visible') continue;
      const r = e.getBoundingClientRect();
      c = { left: Math.max(c.left, r.left), top: Math.max(c.top, r.top), right: Math.min(c.right, r.right),
            bottom: Math.min(c.bottom, r.bottom) };
    }
    return c;
  };
  const visible = (el) => { const s = getComputedStyle(el);
    return s.visibility !== 'hidden' && s.display !== 'none' && Number(s.opacity) > 0; };
  // Shown: no ancestor hidden, and not inside a closed <details> but for its summary.
  const shown = (el) => {
    for (let e = el, child = null; e && e.nodeType === 1; child = e, e = e.parentElement) {
      if (!visible(e)) return false;
      if (e.tagName === 'DETAILS' && !e.open && child && child.tagName !== 'SUMMARY') return false;
    }
    return true;
  };
  const push = (r, owner, what) => {
    const c = clipOf(owner);
    const box = { l: Math.max(r.left, c.left), t: Math.max(r.top, c.top), rr: Math.min(r.right, c.right),
                  b: Math.min(r.bottom, c.bottom) };
    if (box.rr - box.l < 1 || box.b - box.t < 1) return;
    boxes.push({ r: box, owner, what });
  };
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    const el = n.parentElement;
    if (!n.textContent.trim() || !el || el.closest('svg, script, style, select, option, iframe') || !shown(el)) continue;
    const range = document.createRange(); range.selectNodeContents(n);
    for (const r of range.getClientRects()) push(r, el, n.textContent.trim().slice(0, 40));
  }
  for (const t of document.querySelectorAll('svg text')) {
    if (!t.textContent.trim() || !shown(t) || t.closest('.hoverlayer')) continue;
    push(t.getBoundingClientRect(), t, t.textContent.trim().slice(0, 40));
  }
  for (const m of document.querySelectorAll('.modebar')) if (shown(m.parentElement)) push(m.getBoundingClientRect(), m, 'plot toolbar');
  const out = [];
  for (let i = 0; i < boxes.length; i++) for (let j = i + 1; j < boxes.length; j++) {
    const a = boxes[i], b = boxes[j];
    if (a.owner === b.owner || a.owner.contains(b.owner) || b.owner.contains(a.owner)) continue;
    const w = Math.min(a.r.rr, b.r.rr) - Math.max(a.r.l, b.r.l);
    const h = Math.min(a.r.b, b.r.b) - Math.max(a.r.t, b.r.t);
    if (w > 1.5 && h > 1.5) out.push(`${a.what} | ${b.what}`);
  }
  return out;
}"""


def overlaps(tab) -> list[str]:
    return tab.page.evaluate(OVERLAPS_JS)


# The boxes of the clicked cells' numbers (the map's annotations named "clicked N", or the text
# of the clicked cells' trace) and of our regime labels' squares (the markers of the traces in
# the legend group "regimes"), and the pairs that overlap by more than half a pixel both ways.
PINNED_JS = r"""() => {
  const div = document.getElementById('map');
  const anns = div.layout.annotations || [];
  const box = (r) => ({ l: r.left, t: r.top, r: r.right, b: r.bottom });
  const traces = (test) => [...div.querySelectorAll('.scatterlayer g.trace')]
    .filter((g) => g.__data__ && g.__data__[0] && test(g.__data__[0].trace));
  const pins = [...div.querySelectorAll('g.annotation')]
    .filter((g) => ((anns[Number(g.dataset.index)] || {}).name || '').startsWith('clicked '))
    .map((g) => ({ name: anns[Number(g.dataset.index)].name, box: box(g.querySelector('.annotation-text-g').getBoundingClientRect()) }))
    .concat(traces((t) => t.name === 'Clicked cells (numbered)').flatMap((g) => [...g.querySelectorAll('.textpoint text')]
      .filter((t) => t.textContent.trim()).map((t) => ({ name: `clicked ${t.textContent}`, box: box(t.getBoundingClientRect()) }))));
  const squares = traces((t) => t.legendgroup === 'regimes')
    .flatMap((g) => [...g.querySelectorAll('path.point')].map((p) => ({ name: g.__data__[0].trace.name, box: box(p.getBoundingClientRect()) })));
  const over = [];
  for (const p of pins) for (const q of squares) {
    const w = Math.min(p.box.r, q.box.r) - Math.max(p.box.l, q.box.l);
    const h = Math.min(p.box.b, q.box.b) - Math.max(p.box.t, q.box.t);
    if (w > 0.5 && h > 0.5) over.push(`${p.name} | ${q.name}`);
  }
  return { pins: pins.map((p) => p.name), squares: squares.length, over };
}"""


def regime_label_cells(server, preset_name: str, count: int) -> list[int]:
    """The flat indices of the cells our regime labels sit at on ``preset_name``'s map of
    ``count`` cells per axis (computed here, or found in the server's store)."""
    with server.api() as c:
        url = c.post("/api/sweeps", json={"preset": preset_name, "count": count}).json()["url"]
        sweep = wait_for(lambda: c.get(url).json(), 120, 0.2, "the map", until=lambda b: b["status"] == "done")
        labels = c.get(f"/api/sweeps/{sweep['id']}/thesis").json()["regimes"]["labels"]
    names = [a["name"] for a in sweep["result"]["spec"]["axes"]]
    ax = [sweep["result"]["axes"][n] for n in names]
    return [ax[0].index(lab["at"][names[0]]) * len(ax[1]) + ax[1].index(lab["at"][names[1]]) for lab in labels]


def visible_text(tab) -> str:
    """What the page shows as text: HTML text nodes, the plots' SVG text and the values in the
    form fields, not hidden ones."""
    return tab.page.evaluate(r"""() => {
      const shown = (el) => { for (let e = el, child = null; e && e.nodeType === 1; child = e, e = e.parentElement) {
        const s = getComputedStyle(e); if (s.display === 'none' || s.visibility === 'hidden') return false;
        if (e.tagName === 'DETAILS' && !e.open && child && child.tagName !== 'SUMMARY') return false; } return true; };
      const parts = [];
      const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
      for (let n = walker.nextNode(); n; n = walker.nextNode()) {
        const el = n.parentElement;
        if (!el || el.closest('script, style, iframe') || !shown(el)) continue;
        if (el.closest('select') && !(el.closest('option') && el.closest('option').selected)) continue;
        parts.push(n.textContent);
      }
      // What the form fields show (a live form filled from a clicked cell), not a slider's position.
      for (const i of document.querySelectorAll('input, textarea')) {
        if (['hidden', 'checkbox', 'radio', 'range', 'submit', 'button', 'reset'].includes(i.type)) continue;
        if (i.value && shown(i)) parts.push(i.value);
      }
      return parts.join(' \n ');
    }""")


def internal_names(server) -> set[str]:
    """The parameter and metric names GET /api/models lists that are code, not words: with an
    underscore or a digit ("f_hz", "theta0_deg"), or spelling a symbol that is not Latin
    ("alpha" for α). A word shown as itself ("terrain", "amplitude") is not an internal name."""
    with server.api() as c:
        body = c.get("/api/models").json()
    names = set()
    for m in body["models"]:
        for p in [*m["params"], *m["options"], *m["metrics"], *m["physical_inputs"]]:
            names.add((p["name"], p["symbol"]))
    for s in body["stimuli"]:
        names.update((p["name"], p["symbol"]) for p in s["params"])
    # A name the metrics' descriptions (which the page shows as words) write as a word
    # ("phase" in the tripod index's "mean cos(phase - tripod phase)") is a word there, not code.
    prose = " ".join(p.get("description") or "" for m in body["models"] for p in m["metrics"])
    worded = lambda n: re.search(rf"(?<![\w-]){re.escape(n)}(?![\w-])", prose) is not None  # noqa: E731
    return {n for n, sym in names
            if n != sym and (re.search(r"[_\d]", n) or (not sym.isascii() and not worded(n)))}


FLOAT = re.compile(r"(?<![\w.])[-−]?\d*\.\d+(?![\w.])")


def long_floats(text: str) -> list[str]:
    """Numbers with a decimal point shown with more than 4 significant digits."""
    out = []
    for m in FLOAT.finditer(text):
        digits = re.sub(r"\D", "", m.group()).lstrip("0")
        if len(digits) > 4:
            out.append(m.group())
    return out


def check_words(tab, names: set[str], where: str):
    text = visible_text(tab)
    shown = sorted(n for n in names if re.search(rf"(?<![\w-]){re.escape(n)}(?![\w-])", text))
    assert shown == [], f"{where}: internal names on screen: {shown}"
    assert long_floats(text) == [], f"{where}: floats over 4 significant digits: {long_floats(text)[:10]}"


# ---------- Fig. 7.8 ----------

def test_fig7_8_draws_each_conditions_path_and_gait_with_no_click(tab, live_server):
    page = tab.page
    tab.open(live_server, fig7_8_hash(live_server))
    wait_conditions(tab)
    assert tab.state()["clicked"] == []  # nothing clicked: the map's own runs
    sweep = tab.state()["sweepId"]
    with live_server.api() as c:
        sketches = c.get(f"/api/sweeps/{sweep}/sketches").json()["cells"]
        result = c.get(f"/api/sweeps/{sweep}").json()["result"]
    assert len(sketches) == 3
    # The map: the three conditions on a categorical axis, named by their ratio to the default.
    xaxis = page.evaluate("(() => { const a = document.getElementById('map').layout.xaxis; "
                          "return {type: a.type, ticktext: a.ticktext, range: a.range}; })()")
    assert xaxis["ticktext"] == ["0.2×", "1×", "5×"] and xaxis["range"] == [-0.5, 2.5]
    # Top and side views: each condition's path as the cell's sketch holds it, equal aspect.
    for view, k in (("xy", 1), ("xz", 2)):
        traces = page.evaluate(f"document.getElementById('cond-{view}').data.map(t => ({{x: t.x, y: t.y, name: t.name}}))")
        assert [t["name"] for t in traces] == ["0.2×", "1×", "5×"]
        for t, s in zip(traces, sketches):
            assert t["x"] == [r[0] for r in s["path"]] and t["y"] == [r[k] for r in s["path"]]
        assert page.evaluate(f"document.getElementById('cond-{view}').layout.yaxis.scaleanchor") == "x"
    # The gait diagrams: one per condition, a bar per stance of each leg.
    bars = page.evaluate("document.getElementById('cond-gait').data.map(t => ({y: t.y, base: t.base, x: t.x}))")
    for b, s in zip(bars, sketches):
        want = sorted((leg, a, e) for leg, spans in s["stance"].items() for a, e in spans)
        got = sorted((y, a, a + w) for y, a, w in zip(b["y"], b["base"], b["x"]))
        assert [g[0] for g in got] == [w[0] for w in want]
        assert all(g[1:] == pytest.approx(w[1:], abs=1e-9) for g, w in zip(got, want))
    # The summary table: d_fwd, heading drift, tripod index, tilt per condition, the cells' values.
    head = page.locator("#conditions-table thead th").all_inner_texts()
    assert head[0] == "condition" and len(head) == 5
    rows = page.locator("#conditions-table tbody tr").all_inner_texts()
    assert [r.split("\t")[0] for r in rows] == ["0.2×", "1×", "5×"]
    d_fwd = [float(r.split("\t")[1]) for r in rows]
    assert d_fwd == pytest.approx(result["values"], rel=5e-3)
    # What each symbol means, in the metrics' declared words, on the page: TCI, Δψ, λ.
    words = page.inner_text("#conditions-words")
    with live_server.api() as c:
        beetle = next(m for m in c.get("/api/models").json()["models"] if m["name"] == result["spec"]["model"])
    said = {m["symbol"]: m["description"] for m in beetle["metrics"]}
    for symbol in ("TCI", "Δψ", "λ"):
        assert f"{symbol}: {said[symbol]}" in words, symbol
    # A click on the 0.2x marker registers that cell.
    box = page.locator("#map .nsewdrag").first.bounding_box()
    page.mouse.click(box["x"] + box["width"] / 6, box["y"] + box["height"] / 2)
    page.wait_for_function("window.dashboardState().clicked.length === 1")
    assert tab.state()["clicked"][0]["index"] == 0
    # Another map hides the panel; the trajectories panel forgets the count of this one's runs.
    page.click("#gallery-list li[data-name='fig6_4B'] button")
    page.wait_for_function("window.dashboardState().source.preset === 'fig6_4B'")
    tab.wait_map_done()
    assert page.is_hidden("#conditions-panel")
    assert page.inner_text("#traj-status") == "Click a point on the map."
    assert page.is_hidden("#cell-metrics")  # nor the stored metrics of that map's clicked cell
    assert tab.errors == []


# ---------- layout ----------

@pytest.mark.parametrize("size", SIZES, ids=lambda s: f"{s[0]}x{s[1]}")
def test_no_text_overlaps_another_on_the_first_screen_fig7_8_and_a_beetle_run(tab, live_server, size):
    page = tab.page
    page.set_viewport_size({"width": size[0], "height": size[1]})
    # The first screen with a cell clicked at each of our regime labels (I, II, III) besides two others.
    at_labels = regime_label_cells(live_server, "fig6_4B", 24)
    assert len(at_labels) == 3
    tab.open(live_server, f"{FIRST},{','.join(map(str, at_labels))}")
    tab.wait_map_done()
    tab.wait_clicked_done(2 + len(at_labels))
    page.wait_for_function("window.dashboardState().thesis && window.dashboardState().thesis.regimes")
    settle(tab)
    assert overlaps(tab) == [], "first screen"
    pinned = page.evaluate(PINNED_JS)
    assert len(pinned["pins"]) == 2 + len(at_labels) and pinned["squares"] == len(at_labels)
    assert pinned["over"] == [], "a clicked cell's number on a regime label"

    tab.open(live_server, fig7_8_hash(live_server))
    page.reload()
    page.wait_for_function("window.__dashboardReady === true")
    wait_conditions(tab)
    for where in ("#map", "#conditions-panel"):
        page.locator(where).scroll_into_view_if_needed()
        settle(tab)
        assert overlaps(tab) == [], f"Fig. 7.8, {where}"

    # A beetle run: the 1x cell clicked, its joint, duty factors and body path drawn.
    page.evaluate("document.getElementById('map').scrollIntoView({block: 'center'})")
    box = page.locator("#map .nsewdrag").first.bounding_box()
    page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    tab.simulate_stored(1)  # a computed beetle cell runs only when asked (docs/service.md)
    tab.wait_clicked_done(1)
    page.wait_for_function("(document.getElementById('path-xy').data || []).length === 1")
    page.locator(".traj-card").scroll_into_view_if_needed()
    settle(tab)
    assert overlaps(tab) == [], "a beetle run"
    with live_server.api() as c:
        c.post("/api/viewer/control", json={"action": "pause"})
    assert tab.errors == []


def test_the_gallery_is_a_wrapped_grid_by_chapter_in_the_thesis_order(tab, live_server):
    page = tab.page
    page.set_viewport_size({"width": 1280, "height": 800})
    tab.open(live_server)
    page.wait_for_function("document.querySelectorAll('#gallery-list li[data-name]').length > 0")
    with live_server.api() as c:
        items = c.get("/api/gallery").json()["items"]
    shown = page.evaluate("[...document.querySelectorAll('#gallery-list li[data-name]')].map(li => li.dataset.name)")
    assert shown == [it["name"] for it in items] and "fig7_3A" in shown
    chapters = page.evaluate("[...document.querySelectorAll('#gallery-list li.chapter')]"
                             ".map(g => [g.dataset.chapter, g.querySelectorAll('li[data-name]').length])")
    assert [c for c, _ in chapters] == ["5", "6", "7"]
    for chapter, n in chapters:
        assert n == sum(it["figure"].startswith(f"Fig. {chapter}.") for it in items)
    # Wrapped: no horizontal scrolling, several cards per row and several rows.
    grid = page.evaluate("""(() => { const g = document.getElementById('gallery-list');
        const tops = [...g.querySelectorAll('li[data-name]')].map(li => Math.round(li.offsetTop));
        return {wide: g.scrollWidth - g.clientWidth, rows: new Set(tops).size, cards: tops.length}; })()""")
    assert grid["wide"] <= 1 and 1 < grid["rows"] < grid["cards"]
    page.click("#gallery-list li[data-name='fig7_3A'] button")
    page.wait_for_function("document.getElementById('map-title').textContent.startsWith('Fig. 7.3A:')")
    assert tab.state()["source"] == {"preset": "fig7_3A"}
    assert tab.errors == []


# ---------- words ----------

def test_the_visible_text_has_no_internal_name_and_no_long_float(tab, live_server):
    names = internal_names(live_server)
    assert {"eta_a", "f_hz", "theta_p2p", "forward_distance_cm"} <= names  # the check is not empty
    page = tab.page
    tab.open(live_server, FIRST)
    tab.wait_map_done()
    tab.wait_clicked_done(2)
    page.wait_for_function("window.dashboardState().thesis && window.dashboardState().thesis.regimes")
    page.click("#thesis-details summary")
    check_words(tab, names, "Fig. 6.4B")
    # Our regime labels: in the legend with their rule; the η_p of the thesis's quote explained.
    legend = page.evaluate("document.getElementById('map').data.filter(t => t.showlegend).map(t => t.name)")
    regimes = tab.state()["thesis"]["regimes"]["labels"]
    assert [html.unescape(n) for n in legend if n.startswith("Ours: regime")] == \
        [f"Ours: regime {r['name']}, {r['rule']}" for r in regimes]
    assert "η_j" in page.inner_text("#thesis-claims") and "η_p" in page.inner_text("#thesis-claims")
    # Dashed lines at 1 on the two nondimensional axes.
    assert len(page.evaluate("document.getElementById('map').layout.shapes.filter(s => s.line.dash === 'dash')")) == 2

    tab.open(live_server, fig7_8_hash(live_server))
    page.reload()
    page.wait_for_function("window.__dashboardReady === true")
    wait_conditions(tab)
    check_words(tab, names, "Fig. 7.8")
    box = page.locator("#map .nsewdrag").first.bounding_box()
    page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    tab.simulate_stored(1)  # a computed beetle cell runs only when asked (docs/service.md)
    tab.wait_clicked_done(1)
    page.wait_for_function("(document.getElementById('traj').data || []).length > 0")
    check_words(tab, names, "a beetle run")
    angle = page.evaluate("document.getElementById('traj').layout.annotations.map(a => a.text).join(' ')")
    assert "coxa-femur" in angle and "_" not in angle
    with live_server.api() as c:
        c.post("/api/viewer/control", json={"action": "pause"})
    assert tab.errors == []


def test_a_dimensional_axis_has_no_line_at_1(tab, live_server):
    spec = {k: v for k, v in preset(live_server, "fig7_6_cfe_rmse_deg")["spec"].items() if k not in ("title", "preset")}
    spec = {**spec, "duration": 0.2, "fixed": {**spec["fixed"], "min_steady_strides": 0},  # 0.2 s as asked
            "axes": [{**a, "count": 2} for a in spec["axes"]]}
    tab.open(live_server, spec_hash(spec))
    tab.page.wait_for_function("window.dashboardState().sweepStatus === 'done' && "
                               "((document.getElementById('map').layout || {}).shapes || null)")
    # f [Hz] spans 1 Hz, which is no ratio: no line; S_mass [1] is one, and starts at 1: its line.
    refs = tab.page.evaluate("document.getElementById('map').layout.shapes.filter(s => s.line.dash === 'dash')"
                             ".map(s => s.xref === 'x' ? 'x' : s.yref)")
    assert refs == ["y"]
    assert tab.errors == []


# ---------- exports ----------

def test_exports_carry_units_titles_and_descriptive_names(tab, live_server):
    page = tab.page
    tab.open(live_server, "#preset=fig6_4B&count=8")
    tab.wait_map_done()
    page.wait_for_function("window.dashboardState().thesis")
    csv_link = page.locator("#map-download-csv")
    assert csv_link.get_attribute("download") == "Fig6.4B_theta_p2p_over_eta_a_eta_j.csv"
    head = page.evaluate(f"fetch('{csv_link.get_attribute('href')}').then(r => r.text()).then(t => t.split('\\n')[0])")
    assert head.startswith("cell,eta_a [1],eta_j [1],theta_p2p [deg],flag")
    # The figure as SVG, with its title, by its own toolbar button.
    page.hover("#map .nsewdrag")
    with page.expect_download() as dl:
        page.click("#map .modebar-btn[data-title='Download as SVG (with its title)']")
    d = dl.value
    assert d.suggested_filename == "Fig6.4B_theta_p2p_over_eta_a_eta_j.svg"
    svg = open(d.path(), encoding="utf-8").read()
    assert svg.lstrip().startswith("<svg") and "Fig. 6.4B" in svg and "Symmetric actuation" in svg
    assert page.locator("#map .modebar-btn[data-title='Download as PNG (with its title)']").count() == 1
    assert tab.errors == []
