"""The torque budget panel in Chromium against a real server: beside the muscle signals, the
chosen joint's budget parts equal the run JSON's ``torque_budget`` columns, the legend gives
each part's share (``metrics.torque_budget_share``), the replay's cursor runs through it and a
click on it seeks the replay; the locust joint's run draws its one joint's budget."""

from __future__ import annotations

import pytest

from app.polling import wait_for
from sim.bodies import torque_budget
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import browser, tab, viewer_state  # noqa: F401  (fixtures)
from tests.app.test_dashboard_reading import SIZES, check_words, internal_names, overlaps, settle
from tests.app.test_walk_view_browser import click_plot, load_in_viewer, run

pytestmark = [pytest.mark.browser, pytest.mark.slow]

PARTS = list(torque_budget.PARTS)


def budget_traces(page) -> dict[str, dict]:
    got = page.evaluate("(document.getElementById('budget').data || [])"
                        ".map(t => ({key: t.meta, name: t.name, y: t.y, x: t.x}))")
    return {t["key"]: t for t in got}


def click_budget(page, fx: float):
    click_plot(page, "budget", fx)


def test_a_beetle_runs_torque_budget_follows_the_chosen_joint_and_the_cursor(tab, live_server):
    job = run(live_server, "beetle", {"f_hz": 1.2}, 1.0)
    sim, res = job["id"], job["result"]
    tab.open(live_server)
    page = tab.page
    load_in_viewer(tab, live_server, sim)
    page.wait_for_selector("#budget-panel:not([hidden])")
    page.locator("#budget .nsewdrag").first.wait_for()
    assert page.text_content("#h-budget") == "Torque budget"
    page.select_option("#signals-joint", label="right hind coxa-femur")
    page.wait_for_function("document.getElementById('budget').layout.title.text.startsWith('right hind coxa-femur')")
    col = res["joint_names"].index("R3_CFe")
    got = budget_traces(page)
    assert list(got) == PARTS
    shares = res["metrics"]["torque_budget_share"]["R3_CFe"]
    for key in PARTS:
        assert got[key]["y"] == [row[col] for row in res["torque_budget"][key]], key
        assert got[key]["x"] == res["t"]
        if key != "inertia":  # its share, in per cent, in the legend
            assert got[key]["name"].endswith(f"({100 * shares[key]:.1f} %)"), got[key]["name"]
    # Another joint: the panel follows the muscle signals' choice.
    page.select_option("#signals-joint", label="left front thorax-coxa")
    page.wait_for_function("document.getElementById('budget').layout.title.text.startsWith('left front thorax-coxa')")
    col = res["joint_names"].index("L1_ThC")
    assert budget_traces(page)["contact"]["y"] == [row[col] for row in res["torque_budget"]["contact"]]

    # A click on the budget seeks the replay; the cursor follows in the budget and the signals.
    click_budget(page, 0.6)
    seeked = wait_for(lambda: viewer_state(live_server), 10, 0.1, "the seek", until=lambda v: v["t"] > 0.2)
    for plot in ("budget", "signals"):
        page.wait_for_function(
            f"Math.abs(document.getElementById('{plot}').layout.shapes[0].x0 - {seeked['t']}) < 1e-6")
    check_words(tab, internal_names(live_server), "a run's torque budget")
    # Its legend of eight parts covers no other text (the time axis's title) at either size.
    for width, height in SIZES:
        page.set_viewport_size({"width": width, "height": height})
        page.locator("#budget-panel").scroll_into_view_if_needed()
        settle(tab)
        assert overlaps(tab) == [], (width, overlaps(tab))
    assert tab.errors == []


def test_the_locust_joints_torque_budget(tab, live_server):
    job = run(live_server, "locust_joint", {}, 0.3)
    sim, res = job["id"], job["result"]
    tab.open(live_server)
    page = tab.page
    load_in_viewer(tab, live_server, sim)
    page.wait_for_selector("#budget-panel:not([hidden])")
    page.wait_for_function("document.getElementById('budget').layout.title.text.startsWith('Femur-tibia joint')")
    got = budget_traces(page)
    assert list(got) == PARTS
    for key in PARTS:
        assert got[key]["y"] == [row[0] for row in res["torque_budget"][key]], key
    assert "whole run" in page.evaluate("document.getElementById('budget').layout.title.text")
    assert tab.errors == []
