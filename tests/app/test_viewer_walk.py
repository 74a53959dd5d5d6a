"""The 3D view serves a walk (no browser): the stance balls follow the replay's stance marks,
loop plays again from the start, the status says playing, paused or ended, follow moves the
cameras with the body, and the panel is titled by the run's parameters, not its id."""

from __future__ import annotations

import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from app.api.routes import viewer as viewer_routes
from app.polling import wait_for
from app.viewer import Viewer
from app.viewer_scene import body_points, frame_camera, projected_height
from app.viewer_title import run_title
from sim.bodies import beetle


@pytest.fixture(scope="module")
def walk() -> dict:
    return beetle.run_flat({"f_hz": 1.5}, 1.5, replay_fps=30).replay


@pytest.fixture()
def viewer():
    v = Viewer(port=0)
    yield v
    v.close()


def test_the_stance_balls_show_the_legs_in_stance_at_each_frame(viewer, walk):
    viewer.show_replay(walk, "w")
    markers = viewer.stance_markers
    assert len(markers) == 6
    stance = np.asarray(walk["stance"])
    assert stance.any(axis=0).all() and not stance.all()  # every leg stands at some time, not always
    for k in (0, len(walk["t"]) // 3, len(walk["t"]) // 2, len(walk["t"]) - 1):
        viewer.seek(float(walk["t"][k] - walk["t"][0]))
        assert [m.visible for m in markers] == [bool(x) for x in stance[k]]


def test_status_says_playing_paused_and_ended_and_loop_plays_again(viewer, walk):
    assert viewer.state()["status"] == "empty"
    s = viewer.show_replay(walk, "w")
    assert s["status"] == "paused" and s["follow"] is True and s["loop"] is False
    viewer.set_speed(4.0)
    assert viewer.play()["status"] == "playing"
    end = wait_for(viewer.state, 20, 0.05, "the end", until=lambda v: not v["playing"])
    assert end["status"] == "ended" and end["t"] == pytest.approx(end["duration"])
    viewer.seek(0.2)
    assert viewer.state()["status"] == "paused"
    viewer.set_loop(True)
    viewer.play()
    # Looping, the time wraps to the start instead of stopping at the end.
    seen = []
    wait_for(lambda: seen.append(viewer.state()["t"]) or seen, 20, 0.02, "a wrap",
             until=lambda ts: len(ts) > 2 and ts[-1] < ts[-2])
    assert viewer.state()["playing"] and viewer.state()["status"] == "playing"
    viewer.pause()


def test_the_framing_camera_fills_a_third_of_the_view_with_the_beetle(walk):
    """frame_camera of the first frame, seen with viser's default 75 deg field of view."""
    import viser.transforms as tf
    pts = body_points(walk, walk["pos"][0], walk["quat"][0])
    pos, look = frame_camera(pts)
    z = (look - pos) / np.linalg.norm(look - pos)
    y = -(np.array([0, 0, 1.0]) - z[2] * z)
    y /= np.linalg.norm(y)
    wxyz = tf.SO3.from_matrix(np.stack([np.cross(y, z), y, z], axis=1)).wxyz
    frac = projected_height(pts, pos, wxyz, np.radians(75.0))
    assert 0.25 < frac < 0.6


def test_the_title_names_the_runs_parameters_by_symbol_and_unit():
    assert run_title("beetle", {"f_hz": 1.23456, "S_mass": 3.0, "terrain": "uneven"}) == \
        "MuJoCo dung beetle: f = 1.23 Hz, Sₘₐₛₛ = 3, terrain = uneven"
    assert run_title("beetle", {"f_hz": 1.2}).endswith(": defaults")  # f = 1.2 Hz is the default
    # The symbols in plain text (never "τ_s"), a unit after each number, booleans as the page
    # writes them.
    title = run_title("locust_joint", {"g_u": 10.8, "tau_s": 5.09, "adaptive": False})
    assert title.endswith(": gᵤ = 10.8, τₛ = 5.09 ms, adaptive = false") and "_" not in title


def test_the_routes_set_follow_loop_frame_and_title_the_panel(viewer, walk):

    class Jobs:
        def replay(self, sid):
            return walk

        def job(self, sid):
            return {"request": '{"model": "beetle", "params": {"f_hz": 1.5}}'}

    app = FastAPI()
    app.include_router(viewer_routes.router, prefix="/api")
    app.state.viewer, app.state.jobs = viewer, Jobs()
    c = TestClient(app)
    s = c.post("/api/viewer/replay", json={"simulation_id": "0123abcd" * 4}).json()
    assert s["title"] == "MuJoCo dung beetle: f = 1.5 Hz" and "0123abcd" not in s["title"]
    assert viewer._g_status.content.startswith("**MuJoCo dung beetle: f = 1.5 Hz**")
    assert c.post("/api/viewer/control", json={"action": "follow", "on": False}).json()["follow"] is False
    assert c.post("/api/viewer/control", json={"action": "loop", "on": True}).json()["loop"] is True
    assert c.post("/api/viewer/control", json={"action": "frame"}).status_code == 200
    bad = c.post("/api/viewer/control", json={"action": "loop"})
    assert bad.status_code == 422 and bad.json()["detail"][0]["loc"][-1] == "on"
    assert c.get("/api/viewer/framing").json() == {"t": 0.0, "clients": []}  # no browser connected
