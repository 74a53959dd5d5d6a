"""A shared link cannot run script on the dashboard's origin: every field of the URL state
(#preset, #count, #spec, #pts, #run, #levels, #view, #cmp and each field of a comparison) carries
a script payload, the page is opened in Chromium, and nothing runs (window.__pwned stays
undefined, no dialog opens), nothing of the payload becomes an element (the page shows it as
text) and the Content-Security-Policy had nothing to block."""

from __future__ import annotations

import base64
import json

import pytest
from playwright.sync_api import sync_playwright

from app.polling import wait_for
from tests.app.browser import launch_browser
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)

pytestmark = [pytest.mark.browser, pytest.mark.slow]

PAYLOAD = '<img src=x onerror="window.__pwned=1;alert(1)"><script>window.__pwned=2</script>'
SVG = '"><svg onload="window.__pwned=3">'


def b64(value) -> str:
    return base64.urlsafe_b64encode(json.dumps(value).encode()).decode().rstrip("=")


def evil_spec(extra: str = "") -> dict:
    return {"model": PAYLOAD, "metric": PAYLOAD, "title": PAYLOAD,
            "axes": [{"name": PAYLOAD + extra, "start": 1, "stop": 10, "count": 2},
                     {"name": SVG, "start": 1, "stop": 10, "count": 2}],
            "fixed": {PAYLOAD: SVG + extra}, "stimulus": {"kind": PAYLOAD}}


# (hash, the text the comparison's title must show, or None where the page shows only errors)
CASES = {
    "a reading and its two choices": (
        "#" + "&".join([f"preset={PAYLOAD}", f"count={PAYLOAD}", f"pts=1,{PAYLOAD}", f"run={PAYLOAD}",
                        f"levels={PAYLOAD}", f"view={SVG}", f"thesis={PAYLOAD}",
                        "cmp=" + b64({"source": {"preset": "fig6_4B"}, "reading": PAYLOAD, "a": PAYLOAD, "b": SVG})]),
        f"= {PAYLOAD}"),  # the reading's name is shown as a symbol (its "_" a subscript)
    "another figure": ("#cmp=" + b64({"source": {"preset": PAYLOAD}, "other": PAYLOAD}), f"B: {PAYLOAD}"),
    "a known figure and another": ("#cmp=" + b64({"source": {"preset": "fig6_4B"}, "other": SVG}), f"B: {SVG}"),
    "a custom spec and a map drawn before": (
        "#spec=" + b64(evil_spec()) + "&cmp=" + b64({"source": {"spec": evil_spec()},
                                                     "other_source": {"spec": evil_spec("!")}}),
        None),
    "a reading of a custom spec": (
        "#cmp=" + b64({"source": {"spec": evil_spec()}, "reading": "L_min/L_0", "a": PAYLOAD, "b": PAYLOAD}),
        f"= {PAYLOAD}"),
}


@pytest.fixture(scope="module")
def strict_browser():
    """Chromium that keeps the page's Content-Security-Policy (no bypass): the page is polled
    with page.evaluate, since wait_for_function needs eval."""
    with sync_playwright() as p:
        context = launch_browser(p, bypass_csp=False)
        yield context
        context.close()


class StrictTab:
    def __init__(self, context):
        self.page = context.new_page()
        self.page.set_default_timeout(90_000)
        self.console: list[str] = []
        self.dialogs: list[str] = []
        self.page.on("console", lambda m: m.type == "error" and self.console.append(m.text))
        self.page.on("pageerror", lambda e: self.console.append(f"pageerror: {e}"))

        def dialog(d):
            self.dialogs.append(d.message)
            d.dismiss()
        self.page.on("dialog", dialog)

    def until(self, expression: str, what: str, arg=None, timeout: float = 90.0):
        return wait_for(lambda: self.page.evaluate(expression, arg), timeout, 0.1, what)

    def csp_violations(self) -> list[str]:
        return [m for m in self.console if "Content Security Policy" in m]


@pytest.fixture
def strict_tab(strict_browser):
    t = StrictTab(strict_browser)
    yield t
    t.page.close()


def test_the_page_works_under_its_policy(strict_tab, live_server):
    """The dashboard, plotly and the embedded viewer need nothing the policy forbids."""
    tab = strict_tab
    tab.page.goto(live_server.url + "#preset=fig6_4B&count=6")
    tab.until("window.__dashboardReady === true", "the dashboard to be ready")
    tab.until("(() => { const gd = document.getElementById('map'); return !!(gd.data && gd.data.length); })()",
              "the map to be drawn")
    tab.page.frame_locator("#viewer-frame").locator("canvas").first.wait_for()
    assert tab.csp_violations() == []


@pytest.mark.parametrize("case", list(CASES))
def test_a_link_with_script_in_every_field_runs_nothing(strict_tab, live_server, case):
    hash_, title = CASES[case]
    tab = strict_tab
    page = tab.page
    page.goto(live_server.url + hash_)
    tab.until("window.__dashboardReady === true", "the dashboard to be ready")
    if title is not None:
        tab.until("t => document.getElementById('compare-title').textContent.includes(t)",
                  f"the comparison's title to show {title!r} as text", arg=title)
    else:  # the refusal of the custom sweep is shown, as text
        tab.until("[...document.querySelectorAll('ul.errors')].some(u => !u.hidden && u.textContent)",
                  "an error list to show the refusal")
    assert page.evaluate("typeof window.__pwned") == "undefined"
    assert tab.dialogs == []
    assert tab.csp_violations() == [], "the payload reached the DOM as markup (the policy blocked it)"
    injected = page.evaluate("""[...document.querySelectorAll('body img, body script, body [onload], body [onerror]')]
        .map(e => e.outerHTML)""")
    assert injected == []
    if title is not None:
        assert page.evaluate("document.querySelectorAll('#compare-title *:not(sub):not(sup)').length") == 0
