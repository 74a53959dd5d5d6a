"""One clock for the 3D walk (issue 28, item 10), in Chromium against a real server at 1280 x
800: after play, pause and seek the cursors of the gait, joint, signal and torque-budget panels
and viser's own time slider agree within one replay frame; viser's own panel, which repeats the
page's controls, starts minimised; the follow and frame labels name what the model's replay
shows ("Frame the joint" for the locust)."""

from __future__ import annotations

import pytest

from app.polling import wait_for
from tests.app.live_server import live_server  # noqa: F401  (pytest fixture)
from tests.app.test_dashboard_browser import browser, tab, viewer_state  # noqa: F401  (fixtures)
from tests.app.test_walk_view_browser import click_plot, load_in_viewer, run

pytestmark = [pytest.mark.browser, pytest.mark.slow]

FPS = 30  # the replays' frames per second (tests/app/test_walk_view_browser.run)
ONE_FRAME = 1.0 / FPS  # [s]
PANELS = ("gait", "joints", "signals", "budget")


def cursors(page) -> dict[str, float]:
    """Each panel's cursor (its first shape's x0 [s]), read in one evaluation."""
    return page.evaluate("""(ids) => Object.fromEntries(ids.map((id) => {
        const gd = document.getElementById(id);
        return [id, gd && gd.layout && gd.layout.shapes && gd.layout.shapes.length ? gd.layout.shapes[0].x0 : null];
    }))""", list(PANELS))


def viser_frame(page):
    return page.query_selector("#viewer-frame").content_frame()


def viser_slider(page, duration: float) -> float | None:
    """The value [s] of viser's own time slider, as its page shows it (the slider whose range
    is the replay's)."""
    return viser_frame(page).evaluate("""(duration) => {
        const s = [...document.querySelectorAll('[role=slider]')]
          .find((e) => Number(e.getAttribute('aria-valuemin')) === 0 &&
                       Math.abs(Number(e.getAttribute('aria-valuemax')) - duration) < 1e-3);
        return s ? Number(s.getAttribute('aria-valuenow')) : null;
    }""", duration)


def agree(page, server, t: float | None = None) -> dict:
    """Wait until every panel's cursor and viser's slider sit within one frame of the viewer's
    time (``t``, else its state's); returns the state."""
    state = viewer_state(server)
    t = state["t"] if t is None else t
    assert state["panel_t"] == pytest.approx(t, abs=ONE_FRAME)
    got = wait_for(lambda: {**cursors(page), "viser": viser_slider(page, state["duration"])}, 60, 0.1,
                   f"the panels and viser's slider at t = {t:.3f} s",
                   until=lambda c: all(v is not None and abs(v - t) <= ONE_FRAME for v in c.values()))
    assert all(abs(v - t) <= ONE_FRAME for v in got.values()), got
    return state


def open_at_1280(tab, server):
    tab.page.set_viewport_size({"width": 1280, "height": 800})
    tab.open(server)
    tab.page.frame_locator("#viewer-frame").locator("canvas").first.wait_for()
    # In view: Chromium defers an off-screen frame's work, viser's panel placement with it.
    tab.page.locator("#viewer-frame").scroll_into_view_if_needed()


def expand_viser_panel(page):
    viser = page.frame_locator("#viewer-frame")
    viser.locator("[aria-label='Expand panel']").first.click()
    viser.locator("[role=slider]").first.wait_for()


def test_every_panels_cursor_and_visers_slider_agree_after_play_pause_and_seek(tab, live_server):
    job = run(live_server, "beetle", {"f_hz": 1.2}, 2.0)
    sim = job["id"]
    open_at_1280(tab, live_server)
    page = tab.page
    viser = page.frame_locator("#viewer-frame")
    # Viser's own panel starts minimised: the page has the controls it would repeat.
    viser.locator("[aria-label='Expand panel']").first.wait_for()
    assert viser.locator("[role=slider]").count() == 0
    load_in_viewer(tab, live_server, sim)
    for id_ in PANELS:
        page.locator(f"#{id_} .nsewdrag").first.wait_for()
    expand_viser_panel(page)  # to read its slider
    agree(page, live_server, 0.0)

    # Playing (looped, so that it still plays whenever a loaded machine gets to the pause), the
    # panels move as one: every cursor at the same time, the one the readout shows.
    page.click("#play-loop")
    wait_for(lambda: viewer_state(live_server), 60, 0.05, "loop on", until=lambda v: v["loop"])
    page.click("#play-toggle")
    wait_for(lambda: viewer_state(live_server), 60, 0.05, "the replay to play on",
             until=lambda v: v["playing"] and v["t"] > 0.3)
    page.wait_for_function("document.getElementById('gait').layout.shapes[0].x0 > 0.3")
    shown = page.evaluate("""(ids) => ({ cursors: ids.map((id) => document.getElementById(id).layout.shapes[0].x0),
                                         readout: document.getElementById('play-readout').value })""", list(PANELS))
    assert max(shown["cursors"]) - min(shown["cursors"]) <= ONE_FRAME, shown
    assert float(shown["readout"].split()[0]) == pytest.approx(shown["cursors"][0], abs=0.006), shown

    # Paused: all of them, and viser's slider, where the viewer stopped.
    page.wait_for_function("document.getElementById('play-toggle').textContent === 'Pause'")
    page.click("#play-toggle")
    paused = wait_for(lambda: viewer_state(live_server), 60, 0.05, "the pause", until=lambda v: not v["playing"])
    assert paused["status"] == "paused", paused
    page.wait_for_function("document.getElementById('viewer-status').dataset.status === 'paused'")
    agree(page, live_server, paused["t"])

    # A click on the gait diagram seeks there: all of them follow.
    click_plot(page, "gait", 0.2 if paused["t"] > paused["duration"] / 2 else 0.8)  # away from the pause
    seeked = wait_for(lambda: viewer_state(live_server), 60, 0.05, "the seek",
                      until=lambda v: abs(v["t"] - paused["t"]) > 0.2)
    agree(page, live_server, seeked["t"])
    # Played again and paused from viser's own button, the page's panels follow too.
    page.click("#play-toggle")
    wait_for(lambda: viewer_state(live_server), 60, 0.05, "playing", until=lambda v: v["playing"])
    viser.get_by_role("button", name="Pause").first.wait_for()
    viser.get_by_role("button", name="Pause").first.click()
    stopped = wait_for(lambda: viewer_state(live_server), 60, 0.05, "the pause from viser's panel",
                       until=lambda v: not v["playing"])
    agree(page, live_server, stopped["t"])
    assert tab.errors == []


def test_the_locust_joint_is_framed_and_followed_as_a_joint(tab, live_server):
    job = run(live_server, "locust_joint", {}, 0.4, stimulus={"kind": "protocol", "name": "spikes_5_at_20hz"})
    open_at_1280(tab, live_server)
    page = tab.page
    load_in_viewer(tab, live_server, job["id"])
    page.wait_for_function("document.getElementById('play-frame').textContent === 'Frame the joint'")
    assert page.text_content("label:has(#play-follow)").strip() == "Follow the joint"
    assert viewer_state(live_server)["body_word"] == "joint"
    expand_viser_panel(page)
    viser = page.frame_locator("#viewer-frame")
    viser.get_by_text("Follow the joint").first.wait_for()
    viser.get_by_text("Frame the joint").first.wait_for()
    assert viser.get_by_text("the beetle").count() == 0
    # A beetle run's say "beetle", from its model's spec too.
    beetle = run(live_server, "beetle", {"f_hz": 1.2}, 0.5)
    load_in_viewer(tab, live_server, beetle["id"])
    page.wait_for_function("document.getElementById('play-frame').textContent === 'Frame the beetle'")
    viser.get_by_text("Follow the beetle").first.wait_for()
    assert tab.errors == []
