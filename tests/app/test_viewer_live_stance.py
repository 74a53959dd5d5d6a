"""A live beetle run shows what its replay shows (no browser): while it streams, the stance balls
mark the legs each streamed frame says are in stance (the raw stance of the latest record); once
it ends, its frames carry the run's debounced stance records, as a replay of it does, and its
records are served for the dashboard's panels (GET /api/viewer/live)."""

from __future__ import annotations

import numpy as np
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from app.api.routes import viewer as viewer_routes
from app.polling import wait_for
from app.viewer import LIVE_FPS, Viewer
from sim.bodies import beetle

pytestmark = pytest.mark.slow  # a spawned MuJoCo process and a second, in-process run

PARAMS = {"f_hz": 1.5}
DURATION = 1.5  # s simulated


@pytest.fixture(scope="module")
def same_run():
    """The live run's twin, in this process: its streamed frames (time, stance) and the run."""
    frames = []
    run = beetle.run_flat(PARAMS, DURATION, replay_fps=LIVE_FPS,
                          on_frame=lambda t, pos, quat, stance: frames.append((t, stance.copy())))
    return np.array([f[0] for f in frames]), np.array([f[1] for f in frames]), run


def at_or_before(times: np.ndarray, t: float, slack: float = 0.0) -> int:
    """The index of the last of ``times`` at or before ``t`` [s] (+ ``slack``): the frame the
    viewer poses at ``t`` (app.viewer_scene.pose_at), or with the replay's 1e-4 s slack the
    record a frame's stance is read from (sim.bodies.beetle_engine.stance_of_frames)."""
    return int(np.clip(np.searchsorted(times, t + slack, side="right") - 1, 0, len(times) - 1))


def test_a_live_runs_stance_balls_follow_its_stance_while_streaming_and_after(same_run):
    frame_t, raw, run = same_run
    assert raw.any() and not raw.all()  # some legs stand, some swing
    viewer = Viewer(port=0)
    try:
        # The first scene this process builds imports trimesh and makes the meshes (about 2 s
        # here): the live run's frames would all queue up meanwhile. Built once, the next takes
        # about 0.05 s, so the live run's frames are shown while it streams.
        viewer.show_replay(run.replay, "warm-up")
        viewer.stream_live(PARAMS, DURATION)
        streaming = []  # (shown time [s], balls shown) while the run still simulates

        def sample():
            s = viewer.shown_stance()
            if s["live"] and s["t"] is not None and s["stance"]:
                streaming.append((s["t"], s["stance"]))
            return viewer.live_run()

        done = wait_for(sample, 120, 0.01, "the live run to end", until=lambda r: r is not None)
        assert len(viewer.stance_markers) == 6
        # While it streamed: each shown frame's balls are that frame's stance, as the engine
        # reported it (the same run in this process gives the same frames).
        assert streaming, "no frame was shown while the run streamed"
        for t, shown in streaming:
            assert shown == [bool(x) for x in raw[at_or_before(frame_t, t)]], t
        assert any(any(shown) for _, shown in streaming)

        # Ended: the balls show the run's stance records (debounced), frame by frame.
        res = done["result"]
        assert done["request"] == {"model": "beetle", "params": PARAMS, "duration": DURATION}
        legs = list(res["stance"])
        records = np.array([res["stance"][leg] for leg in legs], dtype=bool).T  # (records, legs)
        t_rec = np.asarray(res["t_joint"], dtype=float)
        assert np.array_equal(records, run.stance)
        viewer.pause()  # it plays on to its end: hold it where each seek puts it
        for k in (0, len(frame_t) // 4, len(frame_t) // 2, len(frame_t) - 1):
            viewer.seek(float(frame_t[k]))
            s = viewer.shown_stance()
            assert s["t"] == pytest.approx(frame_t[k]) and not s["live"]
            assert s["stance"] == [bool(x) for x in records[at_or_before(t_rec, frame_t[k], 1e-4)]]
            assert s["stance"] == [bool(x) for x in run.replay["stance"][k]]  # as its replay shows them
    finally:
        viewer.close()


def test_the_live_runs_records_are_served_once_it_has_ended(same_run):
    _, _, run = same_run
    viewer = Viewer(port=0)
    try:
        app = FastAPI()
        app.include_router(viewer_routes.router, prefix="/api")
        app.state.viewer = viewer
        c = TestClient(app)
        assert c.get("/api/viewer/live").status_code == 404  # nothing shown
        started = c.post("/api/viewer/live", json={"params": PARAMS, "duration": DURATION})
        assert started.status_code == 200 and started.json()["live_records"] is False
        body = wait_for(lambda: c.get("/api/viewer/live"), 120, 0.05, "the live run's records",
                        until=lambda r: r.status_code == 200).json()
        assert c.get("/api/viewer").json()["state"]["live_records"] is True  # the page asks only then
        res = body["result"]
        assert body["request"]["duration"] == DURATION and res["model"] == "beetle"
        # The same records as the run itself: angles, targets, activations, MTU torques.
        n = len(run.t)
        assert np.allclose(res["joint_deg"], run.q_deg.reshape(n, -1))
        assert np.allclose(res["target_deg"], run.target_deg.reshape(n, -1))
        assert np.allclose(res["activation"], run.activation.reshape(n, -1, 2))
        assert np.allclose(res["joint_torque"], run.mtu_torque.reshape(n, -1))
        assert res["joint_names"][0] == "L1_ThC" and res["torque_unit"] == "dyn cm"
        # Another run shown: the live run's records are no longer what the viewer shows.
        viewer.show_replay(run.replay, "other")
        missing = c.get("/api/viewer/live")
        assert missing.status_code == 404 and "no finished live run" in missing.json()["detail"]
        assert c.get("/api/viewer").json()["state"]["live_records"] is False

        # A live run stopped before it ends has no records, and its state says so: the page
        # does not ask for them (a 404 would be a console error).
        assert c.post("/api/viewer/live", json={"params": PARAMS, "duration": 10.0}).status_code == 200
        stopped = c.delete("/api/viewer/live").json()
        assert stopped["loaded"] == "live" and not stopped["live"] and stopped["live_records"] is False
        assert c.get("/api/viewer/live").status_code == 404
    finally:
        viewer.close()
