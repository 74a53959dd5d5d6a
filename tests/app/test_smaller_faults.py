"""The smaller faults of issue 20, each over HTTP (TestClient): a trace quota (settings
``max_traces``) and DELETE /api/traces/{id}; a custom rmse spec with a ``trace_id``; strict
numbers in /api/scale and a fit's ``fixed``; a sweep's ``fixed`` value for one of its axes refused by name."""

from __future__ import annotations

import pytest

from tests.app.conftest import make_client, wait_job

CSV = "t,theta_deg\n0,90\n0.01,95\n0.02,99\n0.03,101\n"


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with make_client(tmp_path_factory.mktemp("smaller"), workers=1, max_traces=2) as c:
        yield c


def upload(client, csv=CSV):
    return client.post("/api/traces", content=csv, headers={"content-type": "text/csv"})


def test_the_trace_quota_and_delete(client):
    ids = [upload(client).json()["id"] for _ in range(2)]
    full = upload(client)
    assert full.status_code == 409 and "max_traces" in full.json()["detail"]
    assert client.delete(f"/api/traces/{ids[0]}").status_code == 204
    assert client.get(f"/api/traces/{ids[0]}").status_code == 404
    assert client.delete(f"/api/traces/{ids[0]}").status_code == 404
    assert client.delete("/api/traces/" + "x" * 100).status_code == 404
    again = upload(client)
    assert again.status_code == 201
    for tid in (ids[1], again.json()["id"]):
        assert client.delete(f"/api/traces/{tid}").status_code == 204


@pytest.mark.slow  # a sweep in a worker
def test_a_custom_rmse_spec_takes_a_trace_id(client):
    tid = upload(client).json()["id"]
    spec = {"model": "single_mtu", "metric": "rmse", "stimulus": {"kind": "pulse", "width": 0.003}, "duration": 0.05,
            "axes": [{"name": "eta_a", "start": 10, "stop": 100, "count": 2}]}
    r = client.post("/api/sweeps", json={"spec": spec, "trace_id": tid})
    assert r.status_code in (200, 202), r.text
    body = wait_job(client, f"/api/sweeps/{r.json()['id']}")
    assert body["status"] == "done" and body["result"]["spec"]["metric"] == "rmse"
    without = client.post("/api/sweeps", json={"spec": spec})
    assert without.status_code == 422 and "trace" in without.text
    assert client.delete(f"/api/traces/{tid}").status_code == 204


@pytest.mark.parametrize("body, loc", [
    ({"model": "antagonistic", "groups": {"eta_a": "1", "eta_j": 1}}, ["body", "groups", "eta_a"]),
    ({"model": "antagonistic", "physical": {"kappa_j": "200"}}, ["body", "physical", "kappa_j"]),
    ({"model": "antagonistic", "physical": {"kappa_j": True}}, ["body", "physical", "kappa_j"]),
])
def test_scale_takes_numbers_only(client, body, loc):
    r = client.post("/api/scale", json=body)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == loc


def test_scale_still_takes_integers_and_floats(client):
    r = client.post("/api/scale", json={"model": "antagonistic", "groups": {"eta_a": 100, "eta_j": 10.0}})
    assert r.status_code == 200, r.text


def test_a_fits_fixed_takes_numbers_only(client):
    tid = upload(client).json()["id"]
    r = client.post("/api/fits", json={"trace_id": tid, "fixed": {"theta0_deg": "90"}})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "fixed", "theta0_deg"]
    assert client.delete(f"/api/traces/{tid}").status_code == 204


def test_a_bad_cell_index_is_located_in_the_path(client):
    spec = {"model": "antagonistic", "metric": "theta_final", "duration": 0.05,
            "axes": [{"name": "eta_a", "start": 1, "stop": 10, "count": 2}]}
    sweep = client.post("/api/sweeps", json={"spec": spec}).json()
    r = client.get(f"/api/sweeps/{sweep['id']}/cells/2")
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["path", "index"]
    assert client.get(f"/api/sweeps/{sweep['id']}/cells/-1").json()["detail"][0]["loc"] == ["path", "index"]
    assert client.get(f"/api/sweeps/{sweep['id']}/cells/1").status_code == 200


@pytest.mark.parametrize("preset, name", [("fig6_2_gamma1", "J_hat"), ("fig6_6A_gamma1", "mu_m")])
def test_a_fixed_value_for_an_axis_is_refused_by_name(client, preset, name):
    from sim.analysis import presets
    spec = presets.get(preset).with_count(2).to_dict()
    assert name not in spec["fixed"], "no preset fixes one of its axes"
    spec["fixed"][name] = 0.1
    r = client.post("/api/sweeps", json={"spec": spec})
    assert r.status_code == 422, r.text
    (err,) = r.json()["detail"]
    assert err["loc"] == ["body", "spec", "fixed", name] and "axis" in err["msg"]


def test_no_preset_fixes_one_of_its_axes(client):
    for p in client.get("/api/presets").json()["presets"]:
        axes = {a["name"] for a in p["spec"]["axes"]}
        assert not axes & set(p["spec"]["fixed"]), p["name"]
