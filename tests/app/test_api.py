"""The REST API in process: every resource, its results against sim, and its refusals."""

import io
import math

import numpy as np
import pytest

from sim import flags as flag_codes
from sim import models

from sim.analysis import presets

from sim.joints import groups
from sim.requests import RunRequest
from sim.analysis.sweeps import run_sweep
from tests.app.conftest import make_client, wait_job

SINE = {"model": "antagonistic", "params": {"eta_a": 100, "eta_j": 1}, "stimulus": {"kind": "sine", "f_hat": 1},
        "duration": 5}


def test_models_describe_every_parameter(client):
    body = client.get("/api/models").json()
    names = {m["name"] for m in body["models"]}
    assert names == set(models.MODELS)
    antag = next(m for m in body["models"] if m["name"] == "antagonistic")
    eta_j = next(p for p in antag["params"] if p["name"] == "eta_j")
    assert eta_j["min"] == 0 and eta_j["symbol"] and eta_j["description"] and eta_j["type"] == "float"
    for m in body["models"]:  # the registry entry, served as it is
        spec = models.get(m["name"])
        assert m["kind"] == spec.kind and m["has_replay"] == spec.has_replay
        assert m["default_duration"] == spec.default_duration and m["stimuli"] == list(spec.stimuli)
        assert [p["name"] for p in m["params"]] == list(spec.params)
    beetle = {p["name"]: p for p in next(m for m in body["models"] if m["name"] == "beetle")["params"]}
    assert beetle["terrain"]["type"] == "choice" and beetle["terrain"]["choices"] == ["flat", "uneven"]
    assert beetle["terrain_seed"]["type"] == "int" and beetle["feti_eta_a"]["optional"]
    assert {s["kind"] for s in body["stimuli"]} >= {"none", "pulse", "sine", "spikes"}
    assert "spikes_5_at_20hz" in body["protocols"]


def test_presets_list_every_map_with_its_spec(client):
    body = client.get("/api/presets").json()
    assert [p["name"] for p in body["presets"]] == list(presets.PRESETS)
    b = next(p for p in body["presets"] if p["name"] == "fig6_4B")
    assert b["n_cells"] == presets.get("fig6_4B").n_cells and b["spec"]["axes"][0]["name"]
    assert client.get("/api/presets/nope").status_code == 404


@pytest.mark.slow
def test_simulation_result_is_the_models_run(client):
    r = client.post("/api/simulations", json=SINE)
    assert r.status_code in (200, 202) and r.json()["url"].endswith(r.json()["id"])
    body = wait_job(client, r.json()["url"])
    assert body["status"] == "done", body["error"]
    direct = RunRequest.parse(SINE).run()
    res = body["result"]
    assert np.allclose(res["theta_deg"], direct.theta_deg, rtol=0, atol=1e-12)
    assert res["flag_name"] == "ok" and res["time_unit"] == "tau" and len(res["torque"]) == len(res["t"])
    csv = client.get(r.json()["url"] + "?format=csv")
    assert csv.headers["content-type"].startswith("text/csv")
    rows = np.loadtxt(io.StringIO(csv.text), delimiter=",", skiprows=1)
    assert rows.shape == (len(res["t"]), 6) and np.allclose(rows[:, 1], res["theta_deg"], rtol=1e-8)


def test_identical_request_is_answered_from_the_store(client):
    first = wait_job(client, client.post("/api/simulations", json=SINE).json()["url"])
    again = client.post("/api/simulations", json=SINE)
    assert again.status_code == 200 and again.json()["cached"] and again.json()["id"] == first["id"]
    other = client.post("/api/simulations", json={**SINE, "params": {"eta_a": 100, "eta_j": 2}})
    assert other.status_code == 202 and other.json()["id"] != first["id"]


def test_unstable_run_returns_flags_not_an_error(client):
    # Explicit Euler far beyond its stability limit (h lambda << -2): the run blows up.
    req = {"model": "antagonistic", "params": {"eta_a": 1000, "J_hat": 1e-4}, "stimulus": {"kind": "sine", "f_hat": 1},
           "duration": 2, "options": {"scheme": "euler", "h_max": 0.01}}
    body = wait_job(client, client.post("/api/simulations", json=req).json()["url"])
    assert body["status"] == "done"
    assert body["result"]["flag_name"] in ("nonfinite", "unbounded")


@pytest.mark.parametrize("body, field", [
    ({"model": "nope"}, "model"),
    ({"model": "antagonistic", "params": {"kappa": 1}}, "kappa"),
    ({"model": "antagonistic", "params": {"eta_j": -1}}, "eta_j"),
    ({"model": "single_mtu_dimensional", "params": {"kappa_max": -5}}, "kappa_max"),
    ({"model": "antagonistic", "duration": 1e6}, "duration"),
    ({"model": "antagonistic", "stimulus": {"kind": "square"}}, "stimulus"),
    ({"model": "antagonistic", "stimulus": {"kind": "sine", "f_hat": -1}}, "f_hat"),
    ({"model": "locust_joint", "stimulus": {"kind": "protocol", "name": "x"}}, "stimulus"),
    ({"model": "beetle", "params": {"terrain": "moon"}}, "terrain"),
    ({"model": "beetle", "duration": 600}, "duration"),
    ({"model": "antagonistic", "options": {"replay_fps": 30}}, "replay_fps"),
])
def test_bad_simulation_requests_name_the_field(client, body, field):
    r = client.post("/api/simulations", json=body)
    assert r.status_code == 422, r.text
    locs = [".".join(map(str, d["loc"])) for d in r.json()["detail"]]
    assert any(field in loc for loc in locs), locs
    assert all(d["msg"] for d in r.json()["detail"])


@pytest.mark.parametrize("raw", ['{"model": "antagonistic", "params": {"eta_a": NaN}}',
                                 '{"model": "antagonistic", "params": {"eta_a": Infinity}}',
                                 '{"model": "antagonistic", "duration": -Infinity}'])
def test_nan_and_infinity_are_refused(client, raw):
    r = client.post("/api/simulations", content=raw, headers={"content-type": "application/json"})
    assert r.status_code == 422


def test_unknown_job_is_404(client):
    for url in ("/api/simulations/0123", "/api/sweeps/abc", "/api/sweeps/abc/events", "/api/fits/x",
                "/api/simulations/../../etc/passwd/replay", "/api/traces/x"):
        assert client.get(url).status_code == 404, url
    assert client.delete("/api/sweeps/abc").status_code == 404


def test_sweep_grid_equals_the_direct_sweep_and_cells_rerun(client):
    spec = presets.get("fig6_4B").with_count(8)
    r = client.post("/api/sweeps", json={"preset": "fig6_4B", "count": 8})
    assert r.status_code in (200, 202) and r.json()["progress"]["total"] == 64
    body = wait_job(client, r.json()["url"])
    assert body["status"] == "done" and body["progress"] == {"done": 64, "total": 64, "eta_s": None, "position": None, "wait_s": None, "ahead": []}
    got = np.array([[np.nan if v is None else v for v in row] for row in body["result"]["values"]])
    want = run_sweep(spec).values
    assert np.array_equal(np.isnan(got), np.isnan(want)) and np.allclose(got, want, rtol=0, atol=1e-12, equal_nan=True)
    # A click on cell (i, j) re-runs exactly that cell.
    cell = client.get(f"{r.json()['url']}/cells/{3 * 8 + 5}").json()
    assert cell["params"]["eta_a"] == pytest.approx(spec.axes[0].values()[3])
    sim = wait_job(client, client.post("/api/simulations", json=cell).json()["url"])
    from sim.joints import measures as metrics
    th = np.radians(sim["result"]["theta_deg"])
    p2p = metrics.theta_p2p(np.array(sim["result"]["t"]), th[None, :], 1.0)[0][0]
    assert p2p == pytest.approx(want[3, 5], abs=1e-9)
    assert client.get(f"{r.json()['url']}/cells/64").status_code == 422


def test_sweep_exports(client):
    r = client.post("/api/sweeps", json={"preset": "fig6_4B", "count": 4})
    body = wait_job(client, r.json()["url"])
    url = r.json()["url"] + "/result"
    csv = client.get(url + "?format=csv").text.strip().splitlines()
    assert csv[0].startswith("cell,eta_a [1],eta_j [1],theta_p2p [deg],flag") and len(csv) == 17
    from sim.analysis.sweeps import SweepResult
    npz = SweepResult.load(io.BytesIO(client.get(url + "?format=npz").content))
    assert npz.values.shape == (4, 4)
    assert np.allclose(npz.values, [[np.nan if v is None else v for v in row] for row in body["result"]["values"]],
                       equal_nan=True)
    assert client.get(url + "?format=xml").status_code == 422


def test_sweep_progress_stream_ends_done(client):
    r = client.post("/api/sweeps", json={"preset": "fig6_4C", "count": 6})
    with client.stream("GET", r.json()["url"] + "/events") as s:
        events = [line for line in s.iter_lines() if line.startswith("data:")]
    import json
    last = json.loads(events[-1][5:])
    assert last == {"status": "done", "done": 36, "total": 36, "eta_s": None, "wait_s": None, "ahead": [], "error": None}


@pytest.mark.parametrize("body, field", [
    ({}, "preset"), ({"preset": "nope"}, "preset"), ({"preset": "fig6_4B", "count": 100000}, "count"),
    ({"spec": {"model": "antagonistic", "metric": "theta_p2p", "axes": []}}, "axes"),
    ({"spec": {"model": "antagonistic", "metric": "theta_p2p", "stimulus": {"kind": "sine"},
               "axes": [{"name": "eta_a", "start": 1, "stop": 10, "count": 400},
                        {"name": "eta_j", "start": 1, "stop": 10, "count": 400}]}}, "axes"),
    ({"spec": {"model": "antagonistic", "metric": "theta_p2p", "stimulus": {"kind": "sine"},
               "axes": [{"name": "bogus", "start": 1, "stop": 10, "count": 4}]}}, "bogus"),
])
def test_bad_sweeps_name_the_field(client, body, field):
    r = client.post("/api/sweeps", json=body)
    assert r.status_code == 422, r.text
    assert any(field in ".".join(map(str, d["loc"])) for d in r.json()["detail"]), r.json()


def test_scale_round_trip_and_groups(client):
    phys = {"kappa_j": 200, "beta_j": 20, "m": 0.015, "l": 2.28, "L0": 2.052, "beta_max": 20, "tau": 1}
    g = client.post("/api/scale", json={"model": "antagonistic", "physical": phys}).json()["groups"]
    assert g["eta_j"] == pytest.approx(10.0) and g["gamma"] == pytest.approx(0.015 * 981 * 2.28 / 40)
    assert g["mu_c"] == pytest.approx(2.052 ** 2 * 20 / 20)
    back = client.post("/api/scale", json={"model": "antagonistic", "groups": {"eta_a": 50, "eta_j": 3, "gamma": 0.5},
                                           "physical": {"tau": 0.1}}).json()
    assert back["groups"]["eta_a"] == pytest.approx(50) and back["groups"]["eta_j"] == pytest.approx(3)
    assert back["groups"]["gamma"] == pytest.approx(0.5)
    bad = client.post("/api/scale", json={"model": "antagonistic", "physical": {"beta_j": -1}})
    assert bad.status_code == 422 and "beta_j" in str(bad.json())
    assert groups.groups_from_flat("antagonistic", phys)["eta_j"] == pytest.approx(g["eta_j"])


def test_trace_upload_rmse_map_and_fit(client):
    # A trace made by the model itself: the fit must find a near-zero error.
    req = RunRequest.parse({"model": "single_mtu", "params": {}, "stimulus": {"kind": "pulse", "width": 0.003},
                            "duration": 0.5, "options": {"dt_out": 0.005}})
    run = req.run()
    csv = "t,theta_deg\n" + "\n".join(f"{t:.6f},{th:.6f}" for t, th in zip(run.t, run.theta_deg))
    r = client.post("/api/traces", content=csv, headers={"content-type": "text/csv"})
    assert r.status_code == 201, r.text
    tid = r.json()["id"]
    assert r.json()["rows"] == len(run.t) and client.get(f"/api/traces/{tid}").json()["rows"] == len(run.t)
    sw = client.post("/api/sweeps", json={"preset": "fig5_9", "count": 3, "trace_id": tid})
    assert sw.status_code == 202, sw.text
    body = wait_job(client, sw.json()["url"])
    assert body["status"] == "done" and body["result"]["spec"]["metric"] == "rmse"
    assert all(v is None or v >= 0 for row in body["result"]["values"] for v in row)
    bad = client.post("/api/traces", content="t,theta\n1,2\n0,3\n", headers={"content-type": "text/csv"})
    assert bad.status_code == 422
    big = client.post("/api/traces", content="0,1\n" * 300_000, headers={"content-type": "text/csv"})
    assert big.status_code in (413, 422)
    assert client.post("/api/sweeps", json={"preset": "fig5_9", "trace_id": "nope"}).status_code == 422


def test_body_size_limit_and_no_cors(client):
    huge = '{"model": "antagonistic", "params": {' + ",".join(f'"p{i}": 1' for i in range(200_000)) + "}}"
    assert client.post("/api/simulations", content=huge, headers={"content-type": "application/json"}).status_code == 413
    r = client.get("/api/health", headers={"Origin": "http://evil.example"})
    assert "access-control-allow-origin" not in r.headers


def test_cors_only_when_configured(tmp_path):
    with make_client(tmp_path, cors_origins=["http://127.0.0.1:9999"], workers=1) as c:
        r = c.get("/api/health", headers={"Origin": "http://127.0.0.1:9999"})
        assert r.headers["access-control-allow-origin"] == "http://127.0.0.1:9999"


def test_settings_are_validated_at_start():
    from pydantic import ValidationError

    from app.settings import Settings
    with pytest.raises(ValidationError, match="executor"):
        Settings(executor="somewhere")
    with pytest.raises(ValidationError):
        Settings(workers=0)
    assert math.isfinite(Settings().job_timeout_s)


def test_openapi_examples_work_when_tried(client):
    doc = client.get("/openapi.json").json()
    tried = 0
    for path, ops in doc["paths"].items():
        for method, op in ops.items():
            content = op.get("requestBody", {}).get("content", {}).get("application/json")
            if method != "post" or not content:
                continue
            ref = content["schema"].get("$ref", "")
            schema = doc["components"]["schemas"].get(ref.split("/")[-1], content["schema"])
            named = [e["value"] for e in content.get("examples", {}).values()]
            for example in schema.get("examples", []) + named:
                r = client.post(path, json=example)
                assert r.status_code in (200, 201, 202), (path, example, r.text)
                tried += 1
    assert tried >= 6
    assert client.get("/docs").status_code == 200


def test_replay_of_a_physics_joint_run(client):
    req = {"model": "locust_joint", "stimulus": {"kind": "protocol", "name": "single_spike", "drive": "activation"},
           "duration": 0.5, "options": {"replay_fps": 30}}
    body = wait_job(client, client.post("/api/simulations", json=req).json()["url"])
    assert body["status"] == "done" and body["result"]["has_replay"]
    r = client.get(body["url"] + "/replay")
    assert r.status_code == 200 and r.headers["content-type"] == "application/octet-stream"
    with np.load(io.BytesIO(r.content)) as z:
        assert z["pos"].shape == (16, 1, 3) and z["quat"].shape == (16, 1, 4)
        assert np.allclose(np.linalg.norm(z["quat"], axis=-1), 1, atol=1e-5)
        assert np.ptp(z["theta_deg"]) > 1.0  # the spike moved the tibia
    no_replay = wait_job(client, client.post("/api/simulations", json={"model": "single_mtu", "duration": 1}).json()["url"])
    assert client.get(no_replay["url"] + "/replay").status_code == 404


@pytest.mark.slow
def test_fit_recovers_the_groups_of_a_model_made_trace(client):
    truth = {"eta_a": 50.0, "eta_p": 3.0, "mu_j": 4.0, "gamma": 0.5, "J_hat": 1e-3}
    run = RunRequest.parse({"model": "single_mtu", "params": truth, "stimulus": {"kind": "pulse", "width": 0.003},
                            "duration": 0.8, "options": {"dt_out": 0.004}}).run()
    csv = "\n".join(f"{t:.6f},{th:.6f}" for t, th in zip(run.t, run.theta_deg))
    tid = client.post("/api/traces", content=csv, headers={"content-type": "text/csv"}).json()["id"]
    job = client.post("/api/fits", json={"trace_id": tid, "seed": 1, "maxiter": 100})
    assert job.status_code == 202, job.text
    body = wait_job(client, job.json()["url"], timeout=300)
    assert body["status"] == "done", body["error"]
    assert body["result"]["rmse_deg"] < 0.5
    assert client.post("/api/fits", json={"trace_id": "none"}).status_code == 422


def test_run_lists_say_model_params_and_replay(client):
    req = {"model": "locust_joint", "stimulus": {"kind": "protocol", "name": "single_spike"}, "duration": 0.3,
           "options": {"replay_fps": 30}}
    with_replay = wait_job(client, client.post("/api/simulations", json=req).json()["url"])
    plain = wait_job(client, client.post("/api/simulations", json={"model": "single_mtu", "duration": 0.7}).json()["url"])
    items = {i["id"]: i for i in client.get("/api/simulations").json()["items"]}
    assert items[with_replay["id"]]["has_replay"] and items[with_replay["id"]]["model"] == "locust_joint"
    assert not items[plain["id"]]["has_replay"] and items[plain["id"]]["params"] == {}
    only = [i["id"] for i in client.get("/api/simulations?has_replay=true").json()["items"]]
    assert with_replay["id"] in only and plain["id"] not in only
    models_ = {m["name"]: m for m in client.get("/api/models").json()["models"]}
    names = lambda m: [x["name"] for x in models_[m]["metrics"]]  # noqa: E731
    assert "theta_p2p" in names("antagonistic") and "cfe_rmse_deg" in names("beetle")
    assert names("antagonistic_dimensional") == []


def test_mujoco_sweeps_are_bounded_by_their_simulated_time(client):
    r = client.post("/api/sweeps", json={"preset": "fig7_6_mean_speed_cm_s", "count": 100})  # 10^4 x 10 s
    assert r.status_code == 422 and "of simulated time" in r.text
