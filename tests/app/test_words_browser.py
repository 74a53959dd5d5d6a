"""The page in words, in a real browser (Debian's Chromium) against a real server: the gallery
is no scrolling box of its own, its cards tell the presets of one figure apart and say what the
chapter 5 maps show instead of the thesis's; no tooltip, drop-down choice or status line holds
an internal name or the notation of a symbol ("S_mass", "tau_s", "L_min/L_0"); our regime
labels have swatches of their own colours; overlaid runs share one time axis, flagged runs are
marked and left out of the ranges, and the ranges come from the steady state."""

from __future__ import annotations

import re

import pytest

from app.polling import wait_for
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import browser, tab  # noqa: F401  (fixtures)

pytestmark = [pytest.mark.browser, pytest.mark.slow]

FIRST = "#preset=fig6_4B&count=24&pts=100,300"  # the reference map, two clicked cells
# Fig. 6.4D at 24 x 24: cell 14 (eta_j = 0.01, f_hat = 1.65) leaves the valid range
# (unbounded), 300 and 560 do not.
OVERLAY = "#preset=fig6_4D&count=24&pts=14,300,560"

# Every element of the gallery card (and the card) that scrolls its own content.
SCROLLERS_JS = r"""() => [document.querySelector('.gallery-card'), ...document.querySelectorAll('.gallery-card *')]
  .filter((e) => { const s = getComputedStyle(e);
    return /(auto|scroll)/.test(s.overflowY + ' ' + s.overflowX)
      && (e.scrollHeight > e.clientHeight + 1 || e.scrollWidth > e.clientWidth + 1); })
  .map((e) => `${e.tagName.toLowerCase()}#${e.id}.${e.className}: ${e.scrollHeight} in ${e.clientHeight}`)"""

# What the page says in tooltips, drop-down choices and status lines.
WORDS_JS = r"""() => {
  const out = [];
  for (const e of document.querySelectorAll('[title]')) if (e.tagName !== 'IFRAME') out.push(['title', e.getAttribute('title')]);
  for (const o of document.querySelectorAll('option')) out.push(['option', o.textContent]);
  for (const g of document.querySelectorAll('optgroup')) out.push(['optgroup', g.label]);
  for (const e of document.querySelectorAll('[role=status], [aria-live], output, .gallery-status'))
    out.push([`status #${e.id}`, e.textContent]);
  return out;
}"""


def internal_names(server) -> tuple[set[str], set[str]]:
    """What is code, not words, by GET /api/models: the names of every parameter, option,
    metric, physical input and stimulus parameter with an underscore or a digit ("tau_s",
    "valid_min_deg", "S_mass"), and the notation of symbols and readings ("τ_s", "L_min/L_0",
    "η_a^eff": a "_" or "^" that the page writes as a sub- or superscript)."""
    with server.api() as c:
        body = c.get("/api/models").json()
    decls = []
    for m in body["models"]:
        decls += [*m["params"], *m["options"], *m["metrics"], *m["physical_inputs"]]
    for s in body["stimuli"]:
        decls += s["params"]
    names = {d["name"] for d in decls if re.search(r"[_\d]", d["name"])}
    notation = {d["symbol"] for d in decls if re.search(r"[_^]", d["symbol"] or "")}
    notation |= {r["name"] for r in body["readings"] if "_" in r["name"]}
    return names, notation


def leaks(tab, names: set[str], notation: set[str]) -> list[str]:
    out = []
    for where, text in tab.page.evaluate(WORDS_JS):
        found = sorted({n for n in names if re.search(rf"(?<![\w-]){re.escape(n)}(?![\w-])", text)}
                       | {s for s in notation if s in text})
        if found:
            out.append(f"{where}: {found} in {text[:120]!r}")
    return out


def test_the_gallery_scrolls_with_the_page_and_its_cards_say_what_they_map(tab, live_server):
    page = tab.page
    with live_server.api() as c:
        items = c.get("/api/gallery").json()["items"]
    for width, height in ((1280, 800), (1600, 1000)):
        page.set_viewport_size({"width": width, "height": height})
        tab.open(live_server)
        page.wait_for_function(f"document.querySelectorAll('#gallery-list li[data-name]').length === {len(items)}")
        assert page.evaluate(SCROLLERS_JS) == [], f"{width} x {height}"
        # Every card is on the page at its full height (none hidden in a box), chapter 7's too.
        boxes = page.evaluate("[...document.querySelectorAll('#gallery-list li[data-name]')]"
                              ".map(li => li.getBoundingClientRect().height)")
        assert min(boxes) > 20
    # The cards of one figure tell themselves apart by what they show, never cut off.
    shown = page.evaluate("""[...document.querySelectorAll('#gallery-list li[data-name]')].map(li => {
        const f = li.querySelector('.gallery-figure');
        return [li.dataset.name, f.textContent, f.scrollWidth <= f.clientWidth + 1 && f.scrollHeight <= f.clientHeight + 1]; })""")
    by_figure: dict[str, list[str]] = {}
    for it, (name, text, whole) in zip(items, shown):
        assert name == it["name"] and whole, text
        by_figure.setdefault(it["figure"], []).append(text)
    for figure, texts in by_figure.items():
        assert len(set(texts)) == len(texts), f"{figure}: {texts}"
    assert "Fig. 5.8 · Ca = 175" in by_figure["Fig. 5.8"] and "Fig. 6.2 · γ = 0.1" in by_figure["Fig. 6.2"]
    # Fig. 7.8 as the thesis letters it: A (η_j), B (η_a), C (α), in order.
    fig78 = [t for name, t, _ in shown if name.startswith("fig7_8_")]
    assert [t.split(" · ")[0] for t in fig78] == ["Fig. 7.8A", "Fig. 7.8B", "Fig. 7.8C"]
    # Chapter 5 says once what its maps show instead of the thesis's RMSE, and why.
    notes = page.inner_text("li.chapter[data-chapter='5'] .gallery-notes")
    assert notes.count("θpeak") == 1 and "not public" in notes and "upload" in notes
    assert all(f in notes for f in ("Fig. 5.5", "Fig. 5.8", "Fig. 5.9"))
    assert page.evaluate("document.querySelectorAll('li.chapter[data-chapter=\"6\"] .gallery-notes').length") == 0
    assert tab.errors == []


def test_no_tooltip_choice_or_status_line_holds_an_internal_name(tab, live_server):
    names, notation = internal_names(live_server)
    assert {"S_mass", "tau_s", "g_u", "valid_min_deg", "eta_a"} <= names  # the check is not empty
    assert {"τ_s", "g_u", "L_min/L_0"} <= notation
    page = tab.page
    tab.open(live_server, FIRST)
    tab.wait_map_done()
    tab.wait_clicked_done(2)
    page.wait_for_function("document.querySelectorAll('#gallery-list li[data-name]').length > 0")
    assert leaks(tab, names, notation) == [], "first screen"
    # The readings and the custom sweep's choices (filled when their cards open), of a MuJoCo
    # model too (its axes tau_s, g_u).
    page.click("#compare-card summary")
    page.wait_for_function("document.querySelectorAll('#compare-reading option').length > 0")
    page.click("#custom-card summary")
    assert leaks(tab, names, notation) == [], "the forms"
    page.select_option("#custom-model", "locust_joint")
    page.wait_for_function("[...document.querySelectorAll('#axis-0-name option')].some(o => o.value === 'tau_s')")
    assert leaks(tab, names, notation) == [], "the custom sweep of the locust joint"

    # The 3D view's status line of a locust-joint run with activation parameters set.
    run = {"model": "locust_joint", "params": {"g_u": 10.8, "tau_s": 5.09, "adaptive": False},
           "stimulus": {"kind": "protocol", "name": "single_spike", "drive": "activation"}, "duration": 0.2,
           "options": {"replay_fps": 20}}
    with live_server.api() as c:
        url = c.post("/api/simulations", json=run).json()["url"]
        job = wait_for(lambda: c.get(url).json(), 120, 0.2, "the locust run", until=lambda b: b["status"] == "done")
    page.click("#runs-refresh")
    page.locator(f"#runs-list li[data-id='{job['id']}'] .run-replay").click()
    page.wait_for_function("document.getElementById('viewer-status').textContent.includes('τ')")
    status = page.inner_text("#viewer-status")
    assert all(part in status for part in ("gᵤ = 10.8", "τₛ = 5.09 ms", "adaptive = false")), status
    pick = page.inner_text(f"#runs-list li[data-id='{job['id']}'] .run-pick")
    assert "adaptive = false" in pick and "ms" in pick, pick  # one way for booleans, a unit for numbers
    assert leaks(tab, names, notation) == [], "a locust run in 3D"
    with live_server.api() as c:
        c.post("/api/viewer/control", json={"action": "pause"})
    assert tab.errors == []


def test_our_regime_labels_have_swatches_of_their_own_colours(tab, live_server):
    page = tab.page
    tab.open(live_server, FIRST)
    tab.wait_map_done()
    page.wait_for_function("document.getElementById('map').data.some(t => t.legendgroup === 'regimes')")
    colours = page.evaluate("document.getElementById('map').data.filter(t => t.legendgroup === 'regimes')"
                            ".map(t => t.marker.color)")
    assert len(colours) == 3 and len(set(colours)) == 3
    # The swatches drawn in the legend: the labels' colours, each its own.
    swatches = page.evaluate("""[...document.querySelectorAll('#map .legend .traces')]
        .filter(g => g.__data__[0].trace.legendgroup === 'regimes')
        .map(g => getComputedStyle(g.querySelector('.legendpoints path')).fill)""")
    assert len(swatches) == 3 and len(set(swatches)) == 3
    assert tab.errors == []


def test_overlaid_runs_share_one_time_axis_with_ranges_from_the_steady_state(tab, live_server):
    page = tab.page
    tab.open(live_server, OVERLAY)
    tab.wait_map_done()
    tab.wait_clicked_done(3)
    page.wait_for_function("(document.getElementById('traj').data || []).length > 0")
    fig = page.evaluate("""(() => { const d = document.getElementById('traj');
        return {layout: {x: d.layout.xaxis.range, y: d.layout.yaxis.range, y3: d.layout.yaxis3.range,
                         torque: d.layout.yaxis3.title.text},
                traces: d.data.map(t => ({name: t.name, mode: t.mode, x: t.x, y: t.y, yaxis: t.yaxis,
                                          legend: !!t.showlegend, opacity: t.opacity, group: t.legendgroup}))}; })()""")
    with live_server.api() as c:
        results = [c.get(f"/api/simulations/{k['simId']}").json()["result"] for k in tab.state()["clicked"]]
    lines = [t for t in fig["traces"] if t["mode"] == "lines"]
    groups = list(dict.fromkeys(t["group"] for t in lines))  # one per run, in the clicked order
    assert len(groups) == len(results) == 3
    state = [(g, r["flag_name"], r["t"]) for g, r in zip(groups, results)]
    flagged = [label for label, flag, _ in state if flag != "ok"]
    assert len(flagged) == 1  # cell 14 leaves the valid range
    # One time axis: from the earliest start to the latest end of the runs, whatever their lengths.
    starts = [t[0] for *_, t in state]
    ends = [t[-1] for *_, t in state]
    assert fig["layout"]["x"] == [min(starts), max(ends)]
    # The flagged run: named with its flag, faint, and its samples left out of every range.
    bad = [t for t in lines if t["group"] == flagged[0]]
    assert any(t["legend"] and "unbounded" in t["name"] for t in bad) and all(t["opacity"] < 1 for t in bad)
    bad_theta = [v for t in bad if t["yaxis"] == "y" for v in t["y"] if v is not None]
    lo, hi = fig["layout"]["y"]
    assert max(bad_theta) > hi or min(bad_theta) < lo  # it is clipped, not in the range
    # The ranges: the steady state (second half) of the good runs, a margin, no more.
    good = [t for t in lines if t["group"] != flagged[0]]

    def steady(axis):
        vals = []
        for t in good:
            if t["yaxis"] != axis:
                continue
            t0, t1 = t["x"][0], t["x"][-1]
            vals += [v for x, v in zip(t["x"], t["y"]) if v is not None and x >= t0 + 0.5 * (t1 - t0)]
        return min(vals), max(vals)

    for axis, key in (("y", "y"), ("y3", "y3")):
        s_lo, s_hi = steady(axis)
        r_lo, r_hi = fig["layout"][key]
        assert r_lo < s_lo and r_hi > s_hi and (r_hi - r_lo) < 1.3 * (s_hi - s_lo), axis
    # The torque's opening spike lies beyond the range: marked by triangles at the panel's edge.
    marks = [t for t in fig["traces"] if t["mode"] == "markers" and str(t["name"]).startswith("clipped ")
             and t["yaxis"] == "y3"]
    assert marks and all(y in fig["layout"]["y3"] for t in marks for y in t["y"])
    notes = page.evaluate("document.getElementById('traj').layout.annotations.map(a => a.text)")
    assert any("clipped beyond the steady-state range" in n for n in notes)
    assert "_" not in fig["layout"]["torque"] and "[1" not in fig["layout"]["torque"]
    assert tab.errors == []
