"""One clock for the 3D walk (issue 28, item 10): the replay time follows a monotonic clock
(t = t_start + speed * (now - wall_start)), so a playback loop that stalls drops frames and
shows the frame at the clock's time; viser's own time slider is set from that same time; the
labels name what the model's replay shows (its ModelSpec.body_word). The clock is injected:
the tests move it by hand and assert no wall-clock time."""

from __future__ import annotations

import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from app.api.routes import viewer as viewer_routes
from app.polling import wait_for
from app.viewer import PlaybackClock, Viewer
from sim import models
from sim.bodies import locust

FPS = 30  # replay frames per second


class FakeClock:
    """A monotonic clock [s] that moves only when a test moves it (a stalled loop: it jumps)."""

    def __init__(self, t: float = 1000.0):
        self.t = t

    def __call__(self) -> float:
        return self.t


@pytest.fixture(scope="module")
def replay() -> dict:
    return locust.simulate(replay_fps=FPS).replay  # 1 s of the locust joint, 31 frames


@pytest.fixture()
def clock():
    return FakeClock()


@pytest.fixture()
def viewer(clock):
    v = Viewer(port=0, clock=clock)
    yield v
    v.close()


def shown_at(viewer, t: float) -> dict:
    """The state once the playback thread has shown the poses at time ``t`` [s]."""
    return wait_for(viewer.state, 10.0, 0.01, f"the poses at t = {t} s",
                    until=lambda s: s["t"] == pytest.approx(t, abs=1e-9) and viewer.shown_stance()["t"] == s["t"])


def poses(viewer, replay) -> np.ndarray:
    h = viewer.body_handles
    return np.array([h[str(b)].position for b in replay["body"]])


def test_the_clock_is_t_start_plus_speed_times_the_wall_time_since_it_started():
    wall = FakeClock(50.0)
    c = PlaybackClock(wall)
    assert not c.running and c.time() == 0.0
    c.start(1.5, 2.0)
    wall.t += 0.25
    assert c.running and c.time() == pytest.approx(2.0)
    assert c.time(now=51.0) == pytest.approx(3.5)
    c.stop(2.0)
    wall.t += 10.0
    assert c.time() == 2.0  # stopped, it holds


def test_a_stalled_loop_drops_frames_and_shows_the_frame_at_the_clocks_time(viewer, clock, replay):
    t = np.asarray(replay["t"], dtype=float) - float(replay["t"][0])  # the recorded frames' times [s]
    pos = np.asarray(replay["pos"], dtype=float)
    viewer.show_replay(replay, "locust", play=True)
    shown_at(viewer, 0.0)
    clock.t += t[3]
    assert shown_at(viewer, t[3])["frame"] == 3
    updates = viewer.perf()["pose_updates"]
    # The loop stalls (the clock jumps by 15 frames): the next pose shown is frame 18's, the
    # 14 frames between are never sent.
    clock.t += t[18] - t[3]
    s = shown_at(viewer, t[18])
    assert s["frame"] == 18
    assert viewer.perf()["pose_updates"] == updates + 1
    np.testing.assert_allclose(poses(viewer, replay), pos[18], atol=1e-6)
    # viser's own slider comes to the same time (it is set at about 10 Hz while playing)
    wait_for(viewer.state, 10.0, 0.01, "viser's slider", until=lambda v: v["panel_t"] == pytest.approx(t[18]))
    # At twice the speed, a clock step is twice as long a replay step.
    viewer.set_speed(2.0)
    clock.t += (t[24] - t[18]) / 2
    assert shown_at(viewer, t[24])["frame"] == 24
    # Pause stops at the clock's time now, posed there, even before a tick saw that time.
    clock.t += (t[27] - t[24]) / 2
    s = viewer.pause()
    assert s["t"] == pytest.approx(t[27]) and s["frame"] == 27 and s["panel_t"] == pytest.approx(t[27])
    np.testing.assert_allclose(poses(viewer, replay), pos[27], atol=1e-6)
    clock.t += 5.0
    assert viewer.state()["t"] == pytest.approx(t[27])  # paused, time passing moves nothing


def test_a_seek_while_playing_plays_on_from_there_and_a_stall_past_the_end_stops_or_loops(viewer, clock, replay):
    viewer.show_replay(replay, "locust", play=True)
    s = viewer.seek(0.2)
    assert s["t"] == pytest.approx(0.2) and s["panel_t"] == pytest.approx(0.2) and s["playing"]
    clock.t += 0.1
    shown_at(viewer, 0.3)
    duration = viewer.state()["duration"]
    clock.t += 5.0  # a stall longer than the replay: it ends, at its end
    s = wait_for(viewer.state, 10.0, 0.01, "the end", until=lambda v: v["status"] == "ended")
    assert s["t"] == pytest.approx(duration) and s["frame"] == len(replay["t"]) - 1
    # Looping, a stall past the end goes round to where the clock is.
    viewer.set_loop(True)
    viewer.seek(0.0)
    viewer.play()
    clock.t += duration + 0.4
    shown_at(viewer, 0.4)
    viewer.pause()


def test_the_labels_name_what_the_models_replay_shows(viewer, replay):
    assert models.get("locust_joint").body_word == "joint"
    assert models.get("beetle").body_word == "beetle"

    class Jobs:
        def replay(self, sid):
            return replay

        def job(self, sid):
            return {"request": '{"model": "locust_joint", "params": {}}'}

    app = FastAPI()
    app.include_router(viewer_routes.router, prefix="/api")
    app.state.viewer, app.state.jobs = viewer, Jobs()
    s = TestClient(app).post("/api/viewer/replay", json={"simulation_id": "ab" * 16}).json()
    assert s["body_word"] == "joint"
    assert viewer._g_follow.label == "Follow the joint" and viewer._g_frame.label == "Frame the joint"
