"""Screenshots of the dashboard for the README: ``python -m tests.app.screenshots [--out docs/img]``.

Starts a real server on free ports with a temporary data directory (the cheap maps computed
at start-up, as a first visit finds them) and drives Debian's Chromium (the browser tests'
tooling). Writes ``dashboard.png`` (the first screen: the gallery and Fig. 6.4B with the
thesis's layer and one clicked cell at each of our regime labels), ``compare.png`` (Fig. 6.4B
under L_min/L_0 = 0.5 and 0.25 with their difference), ``fig7_8.png`` (Fig. 7.8C: the three
conditions of the feedback gain, each one's gait diagram and body path, and their numbers)
and ``beetle.png`` (a beetle replay halfway, with its gait diagram and joint angles). Each
PNG is reduced to a 256-colour palette (Pillow) to keep the repository small.
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

from playwright.sync_api import sync_playwright

from app.polling import wait_for
from tests.app.browser import launch_browser, stable_screenshot
from tests.app.live_server import REPO_ROOT, running_server
from tests.app.test_viewer import non_blank

PRESET = "fig6_4B"
TIMEOUT_MS = 120_000


def _wait_job(client, url: str, timeout: float = 300.0) -> dict:
    body = wait_for(lambda: client.get(url).json(), timeout, 0.2, f"{url} to finish",
                    until=lambda b: b["status"] in ("done", "failed", "cancelled"))
    if body["status"] != "done":
        raise RuntimeError(f"{url}: {body['status']} ({body.get('error')})")
    return body


NO_HOVER_LABEL = "!document.querySelector('.hoverlayer .hovertext')"  # plotly's, once the mouse left
FIG7_8 = "fig7_8_alpha"  # Fig. 7.8C: three 10 s walks on uneven ground (about a minute on two cores)


def small_png(path: Path) -> None:
    """``path`` rewritten with a 256-colour palette: a third of the size, the same picture to the eye."""
    from PIL import Image
    with Image.open(path) as im:
        im.convert("RGB").quantize(256, method=Image.Quantize.MEDIANCUT).save(path, optimize=True)


def take(out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="ijl-shots-") as data, \
            running_server(Path(data), env={"IJL_PRECOMPUTE": "true"}) as server, \
            server.api() as api, sync_playwright() as p:
        cheap = lambda: [i for i in api.get("/api/gallery").json()["items"]  # noqa: E731
                         if not i["costly"]]
        wait_for(cheap, 600, 1.0, "the cheap maps", until=lambda items: all(i["status"] == "done" for i in items))
        sweep = _wait_job(api, api.post("/api/sweeps", json={"preset": PRESET}).json()["url"])
        result = sweep["result"]
        ax = [result["axes"][a["name"]] for a in result["spec"]["axes"]]
        labels = api.get(f"/api/sweeps/{sweep['id']}/thesis").json()["regimes"]["labels"]
        names = [a["name"] for a in result["spec"]["axes"]]
        cells = [ax[0].index(lab["at"][names[0]]) * len(ax[1]) + ax[1].index(lab["at"][names[1]]) for lab in labels]
        beetle = api.post("/api/simulations", json={"model": "beetle", "params": {"f_hz": 1.2},
                                                     "stimulus": {"kind": "none"}, "duration": 4.0,
                                                     "options": {"replay_fps": 30}}).json()
        beetle = _wait_job(api, beetle["url"])
        _wait_job(api, api.post("/api/sweeps", json={"preset": FIG7_8}).json()["url"], timeout=900.0)

        context = launch_browser(p)
        try:
            page = context.new_page()
            page.set_viewport_size({"width": 1440, "height": 1000})
            page.set_default_timeout(TIMEOUT_MS)
            page.goto(f"{server.url}#preset={PRESET}&pts={','.join(map(str, cells))}&run={beetle['id']}")
            page.wait_for_function("window.__dashboardReady === true")
            page.wait_for_function(f"window.dashboardState().clicked.length === {len(cells)} && "
                                   "window.dashboardState().clicked.every(c => c.status === 'done')")
            page.mouse.move(0, 0)  # no hover label in the picture
            page.wait_for_function(NO_HOVER_LABEL)
            shots = [out / "dashboard.png"]
            page.screenshot(path=shots[0], clip={"x": 0, "y": 0, "width": 1440, "height": 960})

            page.click("#compare-card summary")
            page.select_option("#compare-reading", "L_min/L_0")
            page.select_option("#compare-a", "0.5")
            page.select_option("#compare-b", "0.25")
            page.click("#compare-run")
            page.wait_for_function("window.dashboardState().compare.done")
            page.locator("#compare-panel").scroll_into_view_if_needed()
            page.mouse.move(0, 0)
            page.wait_for_function(NO_HOVER_LABEL)
            shots.append(out / "compare.png")
            page.locator("#compare-panel").screenshot(path=shots[-1])

            page.click("#compare-close")
            page.set_viewport_size({"width": 1440, "height": 1500})  # the map and its conditions in one window
            page.click(f"#gallery-list li[data-name='{FIG7_8}'] button")
            page.wait_for_function("(document.getElementById('cond-gait').data || []).length === 3")
            page.evaluate("document.querySelector('.map-card').scrollIntoView({block: 'start'})")
            page.mouse.move(0, 0)
            page.wait_for_function(NO_HOVER_LABEL)
            page.wait_for_timeout(500)
            shots.append(out / "fig7_8.png")
            top = page.locator(".map-card").bounding_box()
            bottom = page.locator("#conditions-panel").bounding_box()
            page.screenshot(path=shots[-1], clip={"x": top["x"], "y": top["y"], "width": bottom["x"] + bottom["width"] - top["x"],
                                                  "height": bottom["y"] + bottom["height"] - top["y"]})

            # The 3D view afresh: after the tall window of Fig. 7.8 its canvas can stay blank.
            page.set_viewport_size({"width": 1440, "height": 1000})
            page.goto(f"{server.url}#preset={PRESET}&run={beetle['id']}")
            page.reload()
            page.wait_for_function("window.__dashboardReady === true")
            frame = page.frame_locator("#viewer-frame")
            frame.locator("canvas").first.wait_for()
            close = frame.locator(".mantine-Notification-closeButton")
            if close.count():  # viser's "software WebGL" notice
                close.first.click()
            api.post("/api/viewer/control", json={"action": "seek", "value": 2.0})
            page.wait_for_function("Math.abs(document.getElementById('gait').layout.shapes[0].x0 - 2) < 0.05")
            card = page.locator(".viewer-card")
            card.scroll_into_view_if_needed()
            page.mouse.move(0, 0)
            frame_box = page.locator("#viewer-frame")
            wait_for(lambda: non_blank(frame_box.screenshot()), 60.0, 0.5, "the 3D scene to be drawn")
            stable_screenshot(lambda: frame_box.screenshot(), timeout=12.0)
            shots.append(out / "beetle.png")
            card.screenshot(path=shots[-1])
            for shot in shots:
                small_png(shot)
            return shots
        finally:
            context.close()


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m tests.app.screenshots", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO_ROOT / "docs" / "img")
    args = parser.parse_args(argv)
    for path in take(args.out):
        print(path)


if __name__ == "__main__":
    main()
