"""Downloads carry units and names that say what they are: a run's CSV header gives each
column's unit, its file is named by the model and parameters, and one zip bundles a run's
JSON, CSV and (with a replay) the standalone HTML replay, framed on the beetle and following
it; a map's CSV header has units too."""

import io
import json
import zipfile

import numpy as np
import pytest

from app.viewer_scene import ROOT, body_node
from tests.app.conftest import make_client, wait_job
from tests.app.viser_recording import recorded_messages, scene_at

pytestmark = pytest.mark.slow  # a worker's start-up and a short beetle run

SINE = {"model": "antagonistic", "params": {"eta_a": 100, "eta_j": 1}, "stimulus": {"kind": "sine", "f_hat": 1},
        "duration": 2}
BEETLE = {"model": "beetle", "params": {"f_hz": 1.2, "S_mass": 3}, "stimulus": {"kind": "none"}, "duration": 0.3,
          "options": {"replay_fps": 10}}


def test_a_runs_csv_has_units_and_its_bundle_holds_json_csv_and_the_replay(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        run = wait_job(c, c.post("/api/simulations", json=SINE).json()["url"])
        csv = c.get(f"/api/simulations/{run['id']}", params={"format": "csv"})
        assert csv.text.splitlines()[0] == "t [tau],theta [deg],omega [rad/tau],a_fl [1],a_ext [1],torque [1 (scaled)]"
        assert csv.headers["content-disposition"] == 'attachment; filename="antagonistic_eta_a-100_eta_j-1_sine.csv"'
        z = c.get(f"/api/simulations/{run['id']}/bundle")
        assert z.status_code == 200 and z.headers["content-type"] == "application/zip"
        with zipfile.ZipFile(io.BytesIO(z.content)) as f:
            stem = "antagonistic_eta_a-100_eta_j-1_sine"
            assert sorted(f.namelist()) == [f"{stem}.csv", f"{stem}.json"]  # no replay: a joint of the engine
            assert f.read(f"{stem}.csv").decode() == csv.text
            assert json.loads(f.read(f"{stem}.json"))["result"]["theta_deg"] == run["result"]["theta_deg"]

        beetle = wait_job(c, c.post("/api/simulations", json=BEETLE).json()["url"])
        z = c.get(f"/api/simulations/{beetle['id']}/bundle")
        stem = "beetle_S_mass-3_f_hz-1.2"  # the request as stored: keys sorted
        assert z.headers["content-disposition"] == f'attachment; filename="{stem}.zip"'
        with zipfile.ZipFile(io.BytesIO(z.content)) as f:
            assert sorted(f.namelist()) == [f"{stem}-replay.html", f"{stem}.csv", f"{stem}.json"]
            assert f.read(f"{stem}.csv").decode().splitlines()[0].startswith("t [s],L1_ThC [deg],")
            replay_html = f.read(f"{stem}-replay.html")
            assert replay_html.lstrip().lower().startswith(b"<!doctype html")
        # The bundle's replay is framed on the beetle and follows it, as the live viewer does.
        messages = recorded_messages(replay_html)
        end = scene_at(messages, float("inf"))
        start = scene_at(messages, 0.0)
        thorax = start.pose(body_node("thorax"))[0]
        assert np.linalg.norm(start.camera_look_at - thorax) < 1.0  # cm: looking at the beetle
        assert end.moves.get(ROOT, 0) > 0


def test_a_bundle_of_an_unknown_run_is_404(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        assert c.get("/api/simulations/" + "0" * 32 + "/bundle").status_code == 404
