"""The comparison form lists, of the readings no map can switch, only those that concern the
shown map's model (GET /api/models ``readings[].models``), in a real browser (Debian's
Chromium) against a real server: σ in eq. 4.13 on the antagonistic joint's and the beetle's
maps, nothing on the single-MTU joint's."""

from __future__ import annotations

import pytest

from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import browser, spec_hash, tab  # noqa: F401  (fixtures)

pytestmark = [pytest.mark.browser, pytest.mark.slow]


def catalog(server) -> dict:
    with server.api() as c:
        return c.get("/api/models").json()


def small_example(cat: dict, model: str, duration: float) -> dict:
    """The model's own sweep example (GET /api/models) on a 2 x 2 grid of ``duration`` runs."""
    m = next(m for m in cat["models"] if m["name"] == model)
    ex = m["sweep_example"]
    return {**ex, "model": model, "duration": duration, "axes": [{**a, "count": 2} for a in ex["axes"]]}


def unswitchable_shown(tab, hash_: str) -> tuple[bool, str]:
    """Open the map of ``hash_``, open the comparison form; (hidden, text) of its list of the
    readings that cannot be switched."""
    tab.open(tab.server, hash_)
    tab.page.reload()  # a new hash on the same page: load it afresh
    tab.page.wait_for_function("window.__dashboardReady === true")
    tab.page.click("#compare-card summary")
    tab.page.wait_for_function("document.getElementById('compare-reading').options.length > 0 || "
                               "document.getElementById('compare-unswitchable').textContent !== ''")
    return tab.page.is_hidden("#compare-unswitchable"), tab.page.inner_text("#compare-unswitchable")


def test_the_form_lists_only_the_unswitchable_readings_of_the_maps_model(tab, live_server):
    tab.server = live_server
    cat = catalog(live_server)
    fixed = [r for r in cat["readings"] if not r["switchable"]]
    assert fixed and all(r["models"] for r in cat["readings"])
    concerning = lambda model: [r["name"] for r in fixed if model in r["models"]]  # noqa: E731
    assert concerning("antagonistic") and concerning("beetle") and not concerning("single_mtu")

    # A joint map whose model has such a reading (Fig. 6.4B, the antagonistic joint): listed.
    hidden, text = unswitchable_shown(tab, "#preset=fig6_4B&count=4")
    assert not hidden and text.startswith("Not switchable: ")
    assert [r["name"] for r in fixed if f"{r['name']} (" in text] == concerning("antagonistic")

    # A beetle map (0.2 s runs): the beetle's own, no other model's.
    hidden, text = unswitchable_shown(tab, spec_hash(small_example(cat, "beetle", 0.2)))
    assert not hidden and [r["name"] for r in fixed if f"{r['name']} (" in text] == concerning("beetle")

    # A joint map whose model has none (the single-MTU joint): nothing listed.
    hidden, text = unswitchable_shown(tab, spec_hash(small_example(cat, "single_mtu", 1.0)))
    assert hidden and text == ""
    assert tab.page.locator("#compare-reading option").count() > 0  # its switchable readings are still offered
    assert tab.errors == []
