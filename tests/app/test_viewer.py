"""The viser 3D viewer: replays, playback control, live beetle runs, the offline HTML replay,
its HTTP routes, and a real browser on the viewer page."""

from __future__ import annotations

import io
import re
import time

import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient
from PIL import Image

from app.api.routes import viewer as viewer_routes
from app.polling import wait_for
from app.viewer import Viewer, standalone_html
from tests.app.browser import launch_browser
from sim.bodies import beetle, locust
from sim.params import ParameterError


@pytest.fixture(scope="module")
def locust_replay() -> dict:
    return locust.simulate(replay_fps=30).replay


@pytest.fixture(scope="module")
def beetle_replay() -> dict:
    # the walk the framing was written for: the 5 % band's gains (docs/model.md §10, issue 27)
    return beetle.run_flat({"kp_thc": 2.0, "kp_cfe": 2.0, "kp_feti": 2.0}, 1.0, replay_fps=30).replay


@pytest.fixture()
def viewer():
    v = Viewer(port=0)
    yield v
    v.close()


def non_blank(png: bytes) -> bool:
    """A screenshot with real content: many distinct colours, not one flat fill."""
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
    return len(np.unique(img.reshape(-1, 3), axis=0)) > 50 and float(img.std()) > 5.0


# --- the Viewer ---

def test_viewer_url_is_loopback_on_its_real_port(viewer):
    port = viewer.server.get_port()
    assert port > 0 and viewer.url == f"http://127.0.0.1:{port}/"
    assert viewer.state()["loaded"] is None and viewer.state()["n_frames"] == 0


@pytest.mark.parametrize("which", ["locust_replay", "beetle_replay"])
def test_loads_a_real_replay(viewer, which, request):
    replay = request.getfixturevalue(which)
    s = viewer.show_replay(replay, which)
    assert s["loaded"] == which and s["n_frames"] == len(replay["t"]) and not s["playing"]
    assert s["duration"] == pytest.approx(float(replay["t"][-1] - replay["t"][0]), abs=1e-6)
    assert set(viewer.body_handles) == {str(b) for b in replay["body"]}
    # the scene holds one node per geom under the replay root
    n_nodes = sum(1 for name in viewer.server.scene._handle_from_node_name if name.startswith("/replay/"))
    assert n_nodes >= len(replay["geom_type"]) + len(replay["body"])


def test_a_malformed_replay_is_refused(viewer, beetle_replay):
    broken = {k: v for k, v in beetle_replay.items() if k != "quat"}
    with pytest.raises(ValueError, match="quat"):
        viewer.show_replay(broken, "broken")


def test_play_pause_seek_speed_change_the_state(viewer, beetle_replay):
    viewer.show_replay(beetle_replay, "b")
    assert viewer.play()["playing"] is True
    assert viewer.pause()["playing"] is False
    assert viewer.set_speed(2.5)["speed"] == 2.5
    duration = viewer.state()["duration"]
    assert viewer.seek(0.4)["t"] == pytest.approx(0.4)
    assert viewer.seek(1e9)["t"] == pytest.approx(duration)
    assert viewer.seek(-3.0)["t"] == 0.0
    for bad in (0.0, -1.0, float("nan"), 1e6):
        with pytest.raises(ValueError):
            viewer.set_speed(bad)
    with pytest.raises(ValueError):
        viewer.seek(float("inf"))


def test_seek_poses_the_bodies_at_the_recorded_frame(viewer, beetle_replay):
    viewer.show_replay(beetle_replay, "b")
    t = beetle_replay["t"] - beetle_replay["t"][0]
    poses = []
    for k in (5, len(t) - 3):
        s = viewer.seek(float(t[k]))
        assert s["frame"] == k
        h = viewer.body_handles
        for j, body in enumerate(beetle_replay["body"]):
            np.testing.assert_allclose(h[str(body)].position, beetle_replay["pos"][k, j], atol=1e-6)
            np.testing.assert_allclose(h[str(body)].wxyz, beetle_replay["quat"][k, j], atol=1e-6)
        poses.append(np.array([h[str(b)].position for b in beetle_replay["body"]]))
    assert np.abs(poses[0] - poses[1]).max() > 1e-3  # the beetle moved between the two frames


def test_playback_moves_time_forward_and_pause_holds_it(viewer, beetle_replay):
    viewer.show_replay(beetle_replay, "b")
    viewer.set_speed(0.5)
    before = viewer.perf()["pose_updates"]
    assert viewer.play()["t"] == pytest.approx(0.0, abs=0.05)  # from the start (a play-loop tick may pass)
    seen = []

    def replay_time() -> float:
        seen.append(viewer.state()["t"])
        return seen[-1]

    wait_for(replay_time, 10.0, 0.02, "playback to reach 0.3 s", until=lambda t: t >= 0.3)
    assert all(b >= a for a, b in zip(seen, seen[1:])), seen  # the replay time never runs back
    assert viewer.perf()["pose_updates"] > before  # the bodies were posed as it played
    # Paused, the time and the poses stay where they are; play goes on from there.
    s = viewer.pause()
    updates = viewer.perf()["pose_updates"]
    # Kept sleep: the claim is that time passing while paused moves nothing, so time must pass
    # (several play-loop periods); there is no event to wait for, only nothing to happen.
    time.sleep(0.3)
    assert viewer.state()["t"] == s["t"] and not viewer.state()["playing"]
    assert viewer.perf()["pose_updates"] == updates
    viewer.play()
    wait_for(lambda: viewer.state()["t"], 10.0, 0.02, "playback to resume", until=lambda t: t > s["t"])
    # playback stops at the end
    viewer.set_speed(8.0)
    wait_for(viewer.state, 10.0, 0.05, "playback to end", until=lambda v: not v["playing"])
    assert viewer.state()["t"] == pytest.approx(s["duration"])
    assert viewer.play()["t"] < s["duration"]  # play at the end starts again


def test_live_run_streams_frames(viewer):
    s = viewer.stream_live({"f_hz": 4.0}, 1.5)
    assert s["live"] and s["loaded"] == "live" and s["duration"] == 1.5
    wait_for(viewer.state, 120.0, 0.05, "the live run to finish", until=lambda v: not v["live"])
    s = viewer.state()
    assert s["error"] is None
    assert viewer.perf()["live_frames"] > 40  # 1.5 s at 30 frames/s of simulated time
    assert s["n_frames"] > 40 and s["duration"] == pytest.approx(1.5, abs=0.05)
    assert set(viewer.body_handles) == set(beetle.run_flat({}, 1e-3, replay_fps=30).replay["body"])
    wait_for(viewer.perf, 10.0, 0.05, "poses of the live run", until=lambda p: p["pose_updates"] > 20)


def test_live_run_refuses_bad_parameters(viewer):
    for params, duration, field in (({"no_such": 1.0}, 1.0, "params.no_such"), ({"mode": "flying"}, 1.0, "params.mode"),
                                    ({}, 61.0, "duration"), ({}, float("nan"), "duration")):
        with pytest.raises(ParameterError) as err:
            viewer.stream_live(params, duration)
        assert err.value.field == field
    assert viewer.state()["live"] is False


def test_close_is_idempotent():
    v = Viewer(port=0)
    v.close()
    v.close()


# --- the standalone offline replay ---

def _external_refs(page: str) -> list[str]:
    """http(s) URLs in the page other than XML namespace names (never fetched)."""
    return [u for u in re.findall(r"https?://[^\s\"'<>)]+", page) if not u.startswith("http://www.w3.org/")]


def test_standalone_html_is_self_contained(beetle_replay):
    page = standalone_html(beetle_replay, "Beetle <1 s>").decode()
    assert page.lstrip().lower().startswith("<!doctype html>")
    assert "<title>Beetle &lt;1 s&gt;</title>" in page
    assert "__VISER_EMBED_DATA__" in page
    assert _external_refs(page) == []


@pytest.mark.browser
@pytest.mark.slow
def test_standalone_html_plays_offline_in_a_browser(beetle_replay, tmp_path):
    from playwright.sync_api import sync_playwright
    path = tmp_path / "replay.html"
    path.write_bytes(standalone_html(beetle_replay, "Beetle"))
    requested = []

    def only_the_file(route):
        requested.append(route.request.url)
        route.continue_() if route.request.url.startswith(("file:", "data:", "blob:")) else route.abort()

    with sync_playwright() as p:
        ctx = launch_browser(p)
        try:
            page = ctx.new_page()
            page.route("**/*", only_the_file)
            logs = []
            page.on("console", lambda m: logs.append(m.text))
            page.goto(path.as_uri())
            page.wait_for_selector("canvas", timeout=30_000)
            wait_for(lambda: any("Embedded data loaded" in m for m in logs), 30.0, 0.05, "the embedded recording")
            wait_for(lambda: non_blank(page.screenshot()), 30.0, 0.25, "the replay to be drawn")
        finally:
            ctx.close()
    assert [u for u in requested if u.startswith("http")] == []


# --- the HTTP routes ---

class ReplayJobs:
    """The part of the job manager the viewer routes use: replays by simulation id."""

    def __init__(self, replays: dict):
        self.replays = replays

    def replay(self, simulation_id: str) -> dict:
        return self.replays[simulation_id]  # KeyError for an unknown id, as JobManager


@pytest.fixture()
def viewer_client(viewer, locust_replay, beetle_replay):
    app = FastAPI()
    app.include_router(viewer_routes.router, prefix="/api")
    app.state.viewer = viewer
    app.state.jobs = ReplayJobs({"loc": locust_replay, "bee": beetle_replay})
    return TestClient(app)


def test_routes_info_state_replay_control(viewer_client, viewer, beetle_replay):
    info = viewer_client.get("/api/viewer").json()
    assert info["url"] == viewer.url and info["state"]["loaded"] is None
    s = viewer_client.post("/api/viewer/replay", json={"simulation_id": "bee"})
    assert s.status_code == 200 and s.json()["loaded"] == "bee"
    assert s.json()["n_frames"] == len(beetle_replay["t"])
    assert viewer_client.post("/api/viewer/control", json={"action": "play"}).json()["playing"] is True
    assert viewer_client.post("/api/viewer/control", json={"action": "pause"}).json()["playing"] is False
    s = viewer_client.post("/api/viewer/control", json={"action": "seek", "value": 1e6}).json()
    assert s["t"] == pytest.approx(s["duration"])
    assert viewer_client.post("/api/viewer/control", json={"action": "speed", "value": 3}).json()["speed"] == 3
    assert viewer_client.get("/api/viewer/state").json() == viewer.state()


def test_routes_refuse_bad_requests(viewer_client):
    assert viewer_client.post("/api/viewer/replay", json={"simulation_id": "nope"}).status_code == 404
    for body in ({}, {"simulation_id": ""}, {"simulation_id": "bee", "extra": 1}):
        assert viewer_client.post("/api/viewer/replay", json=body).status_code == 422
    for body in ({"action": "jump"}, {"action": "seek"}, {"action": "speed", "value": 0},
                 {"action": "speed", "value": "fast"}, {"action": "seek", "value": True}):
        r = viewer_client.post("/api/viewer/control", json=body)
        assert r.status_code == 422, body
        assert isinstance(r.json()["detail"], list) and r.json()["detail"][0]["loc"][0] == "body"
    r = viewer_client.post("/api/viewer/control", content=b'{"action": "seek", "value": NaN}',
                    headers={"content-type": "application/json"})
    assert r.status_code == 422
    r = viewer_client.post("/api/viewer/live", json={"params": {"no_such": 1}, "duration": 1})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "params", "no_such"]
    r = viewer_client.post("/api/viewer/live", json={"params": {"terrain": "lava"}, "duration": 1})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "params", "terrain"]
    assert viewer_client.post("/api/viewer/live", json={"duration": 61}).status_code == 422
    assert viewer_client.get("/api/viewer/standalone/nope").status_code == 404


def test_route_live_starts_a_run(viewer_client, viewer):
    r = viewer_client.post("/api/viewer/live", json={"params": {"f_hz": 4}, "duration": 1.0})
    assert r.status_code == 200 and r.json()["live"] is True and r.json()["loaded"] == "live"
    wait_for(viewer.state, 120.0, 0.05, "the live run to finish", until=lambda v: not v["live"])
    assert viewer.state()["n_frames"] > 25 and viewer.state()["error"] is None


def test_route_standalone_download(viewer_client, beetle_replay):
    from app.viewer_scene import ROOT
    from tests.app.viser_recording import recorded_messages, scene_at
    r = viewer_client.get("/api/viewer/standalone/loc")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    assert "attachment" in r.headers["content-disposition"] and "loc" in r.headers["content-disposition"]
    assert "__VISER_EMBED_DATA__" in r.text and _external_refs(r.text) == []
    # The beetle's follows it by default; follow=false keeps the scene still; a bad flag is a 422.
    end = float(beetle_replay["t"][-1] - beetle_replay["t"][0])
    moves = lambda url: scene_at(recorded_messages(viewer_client.get(url).text), end).moves.get(ROOT, 0)  # noqa: E731
    assert moves("/api/viewer/standalone/bee") > 0 and moves("/api/viewer/standalone/bee?follow=false") == 0
    bad = viewer_client.get("/api/viewer/standalone/bee?follow=sideways")
    assert bad.status_code == 422 and bad.json()["detail"][0]["loc"] == ["query", "follow"]


def test_routes_answer_503_when_the_viewer_is_disabled(locust_replay):
    app = FastAPI()
    app.include_router(viewer_routes.router, prefix="/api")
    app.state.viewer = None
    app.state.jobs = ReplayJobs({"loc": locust_replay})
    c = TestClient(app)
    for method, path, body in (("get", "/api/viewer", None), ("get", "/api/viewer/state", None),
                               ("post", "/api/viewer/replay", {"simulation_id": "loc"}),
                               ("post", "/api/viewer/control", {"action": "play"}),
                               ("post", "/api/viewer/live", {"duration": 1})):
        r = c.request(method, path, json=body)
        assert r.status_code == 503 and "disabled" in r.json()["detail"], path


def test_openapi_documents_the_viewer_errors(viewer_client):
    paths = viewer_client.get("/openapi.json").json()["paths"]
    assert {"404", "422", "503"} <= set(paths["/api/viewer/replay"]["post"]["responses"])
    assert "text/html" in paths["/api/viewer/standalone/{simulation_id}"]["get"]["responses"]["200"]["content"]


# --- a real browser on the live viewer ---

@pytest.mark.browser
@pytest.mark.slow
def test_viewer_page_renders_in_a_browser(viewer, beetle_replay):
    from playwright.sync_api import sync_playwright
    viewer.show_replay(beetle_replay, "bee")
    with sync_playwright() as p:
        ctx = launch_browser(p)
        try:
            page = ctx.new_page()
            page.goto(viewer.url)
            wait_for(viewer.server.get_clients, 30.0, 0.05, "the browser's websocket")
            page.wait_for_selector("canvas", timeout=30_000)
            wait_for(lambda: non_blank(page.screenshot()), 30.0, 0.25, "the scene to be drawn")
            # the panel's play button reaches the viewer through viser's callbacks
            page.get_by_role("button", name="Play").click(timeout=30_000)
            wait_for(viewer.state, 30.0, 0.05, "play from the panel", until=lambda v: v["playing"] or v["t"] > 0)
        finally:
            ctx.close()


@pytest.mark.slow  # over 3 s on two cores (--durations)
def test_the_app_starts_and_closes_its_viewer(tmp_path):
    from app.main import create_app
    from app.settings import Settings
    with TestClient(create_app(Settings(data_dir=tmp_path, viewer=True, viewer_port=0))) as c:
        info = c.get("/api/viewer").json()
        assert info["url"].startswith("http://127.0.0.1:") and info["state"]["loaded"] is None
        viewer = c.app.state.viewer
    assert viewer._closed


def test_uneven_ground_shows_every_terrain_box_and_the_grid(viewer):
    """The 15 x 15 boxes of section 7.2.3 and the ground grid reach the real viser scene."""
    from collections import Counter

    from app.viewer_scene import build_scene

    replay = beetle.run_flat({"terrain": "uneven"}, 0.2, replay_fps=30).replay
    calls = Counter()

    class Counting:  # the real scene, with its add_* calls counted
        def __getattr__(self, name):
            real = getattr(viewer.server.scene, name)
            if not name.startswith("add_"):
                return real

            def add(*a, **kw):
                calls[name] += 1
                return real(*a, **kw)
            return add

    handles = build_scene(Counting(), replay, root="/uneven_check")
    assert calls["add_box"] == 15 * 15
    assert calls["add_grid"] == 1
    assert calls["add_icosphere"] >= 2 + 6  # thorax, abdomen, coxae
    assert set(handles) == {str(b) for b in replay["body"]}


def long_walk(replay: dict, dx_cm: float = 10.0, dy_cm: float = 3.0) -> dict:
    """``replay`` with every body carried ``dx_cm``, ``dy_cm`` over its frames: a short run
    that walks as far as a long one (10 cm is about the beetle's 10 s walk)."""
    walk = dict(replay)
    ramp = np.linspace(0.0, 1.0, len(walk["t"]))[:, None, None] * np.array([dx_cm, dy_cm, 0.0])
    walk["pos"] = np.asarray(replay["pos"]) + ramp
    return walk


def recorded_framing(page: bytes, replay: dict, time: float) -> float:
    """The fraction of the view's height the bodies span at ``time`` [s] in an offline replay,
    from what the file records: its initial camera, the scene root's and each body's pose."""
    from app.viewer_scene import ROOT, body_node, body_points, projected_height
    from tests.app.viser_recording import VISER_FOV, look_at_wxyz, recorded_messages, scene_at
    scene = scene_at(recorded_messages(page), time)
    root, root_q = scene.pose(ROOT)
    assert np.allclose(root_q, [1, 0, 0, 0])  # the root only ever moves
    poses = [scene.pose(body_node(str(b))) for b in replay["body"]]
    points = body_points(replay, np.array([p for p, _ in poses]), np.array([q for _, q in poses])) + root
    return projected_height(points, scene.camera_position, look_at_wxyz(scene.camera_position, scene.camera_look_at),
                            VISER_FOV)


def test_the_offline_replay_frames_the_beetle_at_the_start_and_follows_it(beetle_replay):
    """Its initial camera is the live viewer's framing of the first frame (one function,
    frame_camera), and with follow (the default) a walk of 10 cm stays as large in the view
    at its end as at its start: at least a sixth of the view's height, read from the file."""
    from app.viewer_scene import ROOT, body_points, frame_camera
    from tests.app.viser_recording import recorded_messages, scene_at
    walk = long_walk(beetle_replay)
    end = float(walk["t"][-1] - walk["t"][0])
    page = standalone_html(walk, "Beetle walk")
    start = scene_at(recorded_messages(page), 0.0)
    want = frame_camera(body_points(walk, walk["pos"][0], walk["quat"][0]))
    assert start.camera_position == pytest.approx(want[0]) and start.camera_look_at == pytest.approx(want[1])
    first, last = recorded_framing(page, walk, 0.0), recorded_framing(page, walk, end)
    assert first >= 1 / 6 and last >= 1 / 6, (first, last)
    assert last == pytest.approx(first, rel=0.25)
    moved = scene_at(recorded_messages(page), end).position[ROOT]
    assert moved[:2] == pytest.approx(-(walk["pos"][-1, 0, :2] - walk["pos"][0, 0, :2]), abs=1e-4)

    # Without follow the scene stands still and the walk leaves the initial view's middle.
    still = standalone_html(walk, "Beetle walk", follow=False)
    assert scene_at(recorded_messages(still), end).moves.get(ROOT, 0) == 0
    assert recorded_framing(still, walk, 0.0) == pytest.approx(first, rel=1e-6)
    assert recorded_framing(still, walk, end) < 1 / 6
