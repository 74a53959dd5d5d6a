"""Downloads carry units and names that say what they are: a run's CSV header gives each
column's unit, a beetle's CSV every series it recorded (angles, targets, activations, torques,
torque budget, stance, path), its file is named by the model and parameters, and one zip
bundles a run's JSON, CSV and (with a replay) the standalone HTML replay, titled by its run,
framed on the beetle and following it; a map's CSV header has units too, names each cell's
flag, and its file is named by the figure, metric and axes."""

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
            text = f.read(f"{stem}.csv").decode()
            assert text == c.get(f"/api/simulations/{beetle['id']}", params={"format": "csv"}).text
            replay_html = f.read(f"{stem}-replay.html")
            assert replay_html.lstrip().lower().startswith(b"<!doctype html")
        # Every recorded series, each with its unit: the header names them, and each column
        # holds the result's numbers.
        res = beetle["result"]
        header = text.splitlines()[0].split(",")
        assert header[:2] == ["t [s]", "L1_ThC [deg]"]
        unit = res["torque_unit"]
        for n in res["joint_names"]:
            for col in (f"{n} [deg]", f"{n} target [deg]", f"{n} flexor activation [1]",
                        f"{n} extensor activation [1]", f"{n} MTU torque [{unit}]"):
                assert col in header
        for leg in res["stance"]:
            assert f"{leg} stance [1 = stance; 0 = swing]" in header
        assert {"thorax x [cm]", "thorax y [cm]", "thorax z [cm]"} <= set(header)
        assert set(res["torque_budget"]) and all(f"R3_CFe budget {p} [{unit}]" in header for p in res["torque_budget"])
        rows = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)
        assert rows.shape == (len(res["t"]), len(header))
        k = res["joint_names"].index("R3_CFe")
        col = lambda name: rows[:, header.index(name)]  # noqa: E731
        np.testing.assert_allclose(col("R3_CFe target [deg]"), [r[k] for r in res["target_deg"]], rtol=1e-8)
        np.testing.assert_allclose(col("R3_CFe extensor activation [1]"), [r[k][1] for r in res["activation"]], rtol=1e-8)
        np.testing.assert_allclose(col("thorax z [cm]"), [r[2] for r in res["path"]], rtol=1e-8)
        leg = next(iter(res["stance"]))
        assert list(col(f"{leg} stance [1 = stance; 0 = swing]")) == [float(b) for b in res["stance"][leg]]
        # The offline replay is titled by its run (model and parameters), not its id.
        assert b"<title>MuJoCo dung beetle: f = 1.2 Hz" not in replay_html  # 1.2 Hz is the default
        assert "<title>MuJoCo dung beetle: Sₘₐₛₛ = 3</title>".encode() in replay_html
        standalone = c.get(f"/api/viewer/standalone/{beetle['id']}")
        assert "<title>MuJoCo dung beetle: Sₘₐₛₛ = 3</title>".encode() in standalone.content
        assert standalone.headers["content-disposition"] == f'attachment; filename="{stem}-replay.html"'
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


def test_a_maps_csv_is_named_by_figure_metric_and_axes_and_names_its_flags(tmp_path):
    with make_client(tmp_path, workers=1) as c:
        sweep = wait_job(c, c.post("/api/sweeps", json={"preset": "fig6_4B", "count": 4}).json()["url"])
        csv = c.get(f"/api/sweeps/{sweep['id']}/result", params={"format": "csv"})
        assert csv.headers["content-disposition"] == 'attachment; filename="Fig6.4B_theta_p2p_over_eta_a_eta_j.csv"'
        npz = c.get(f"/api/sweeps/{sweep['id']}/result", params={"format": "npz"})
        assert npz.headers["content-disposition"] == 'attachment; filename="Fig6.4B_theta_p2p_over_eta_a_eta_j.npz"'
        lines = csv.text.splitlines()
        head = lines[0].split(",")
        assert head[:6] == ["cell", "eta_a [1]", "eta_j [1]", "theta_p2p [deg]", "flag", "flag name"]
        names = {f["code"]: f["name"] for f in c.get("/api/models").json()["flags"]}
        flags = [f for row in sweep["result"]["flags"] for f in row]
        assert [line.split(",")[4:6] for line in lines[1:]] == [[str(f), names[f]] for f in flags]
        # A custom sweep (no figure) is named by its model.
        spec = {k: v for k, v in sweep["result"]["spec"].items() if k not in ("preset", "title")}
        custom = wait_job(c, c.post("/api/sweeps", json={"spec": spec}).json()["url"])
        disposition = c.get(f"/api/sweeps/{custom['id']}/result", params={"format": "csv"}).headers["content-disposition"]
        assert disposition == 'attachment; filename="antagonistic_theta_p2p_over_eta_a_eta_j.csv"'
