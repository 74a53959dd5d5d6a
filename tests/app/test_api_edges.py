"""Malformed requests at the edge of the API: each one is refused with its documented status and
the field it is about, never a 500 or a job that fails later (cases first met by the fuzzer)."""

import pytest

from sim.analysis.sweeps.schema import spec_schema
from sim.analysis.sweeps import SweepSpec
from tests.app.conftest import make_client, wait_job

SPEC = {"model": "antagonistic", "metric": "theta_final", "axes": [{"name": "eta_a", "start": 1, "stop": 10, "count": 2}]}


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    with make_client(tmp_path_factory.mktemp("edges"), workers=1, max_body_bytes=4096) as c:
        yield c


@pytest.mark.parametrize("path", ["/api/simulations", "/api/sweeps", "/api/scale", "/api/fits"])
def test_a_body_that_is_not_utf8_is_invalid_json(client, path):
    r = client.post(path, content=b'{"model": "\xff\xfe"}', headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["type"] == "json_invalid"


@pytest.mark.parametrize("path, content_type", [("/api/simulations", "application/json"), ("/api/traces", "text/csv")])
def test_a_chunked_body_over_the_limit_is_413(client, path, content_type):
    def chunks():  # no Content-Length: the limit is found while reading
        for _ in range(10):
            yield b" " * 1000

    r = client.post(path, content=chunks(), headers={"content-type": content_type})
    assert r.status_code == 413, r.text


def test_a_trace_with_a_bare_carriage_return_is_invalid(client):
    r = client.post("/api/traces", content=b"t,theta_deg\n0,90\r1\n0.1,91\n", headers={"content-type": "text/csv"})
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["body", "trace"]


@pytest.mark.parametrize("extra, loc", [
    ({"stimulus": "sine"}, "spec.stimulus"),
    ({"duration": "long"}, "spec.duration"),
    ({"fixed": [1]}, "spec.fixed"),
    ({"metric_options": 5}, "spec.metric_options"),
    ({"metric_options": {"mode": "sometimes"}}, "spec.metric_options.mode"),
    ({"metric": "rmse", "metric_options": {"trace": {"t": "ab", "theta_deg": "cd"}}}, "spec.metric_options.trace.t"),
    ({"dt_out": -1}, "spec.dt_out"),
    ({"dt_out": 1e-9}, "spec.dt_out"),
    ({"duration": 1e-4}, "spec.dt_out"),
    ({"scheme": "leapfrog"}, "spec.scheme"),
    ({"h_max": 5}, "spec.h_max"),
    ({"title": 5}, "spec.title"),
    ({"axes": [{"name": "eta_a", "start": 1, "stop": 10, "count": 2.5}]}, "spec.axes.0.count"),
])
def test_bad_sweep_specs_name_the_field(client, extra, loc):
    r = client.post("/api/sweeps", json={"spec": {**SPEC, **extra}})
    assert r.status_code == 422, r.text
    locs = [".".join(map(str, d["loc"])) for d in r.json()["detail"]]
    assert any(x.startswith("body." + loc) for x in locs), locs


def test_every_preset_spec_is_a_valid_spec(client):
    for p in client.get("/api/presets").json()["presets"]:
        assert SweepSpec.from_dict(spec_schema(p["spec"]["model"]).model_validate(p["spec"]).model_dump(exclude_unset=True)).to_dict() \
            == p["spec"], p["name"]


@pytest.mark.parametrize("body, field", [
    ({"model": "antagonistic", "duration": 1e-9}, "duration"),
    ({"model": "single_mtu_dimensional", "params": {"length_convention": "sideways"}},
     "params.length_convention"),
    ({"model": "antagonistic_dimensional", "params": {"length_convention": 5}},
     "params.length_convention"),
    ({"model": "single_mtu_dimensional", "params": {"theta_min_deg": 90, "theta_max_deg": 10}},
     "params.theta_min_deg"),
])
def test_runs_that_would_fail_in_the_worker_are_refused_up_front(client, body, field):
    r = client.post("/api/simulations", json=body)
    assert r.status_code == 422, r.text
    assert [".".join(map(str, d["loc"])) for d in r.json()["detail"]] == [f"body.{field}"]


def test_a_short_run_with_its_own_output_interval_runs(client):
    r = client.post("/api/simulations", json={"model": "antagonistic", "duration": 1e-4, "options": {"dt_out": 1e-5}})
    assert r.status_code == 202, r.text
    assert wait_job(client, r.json()["url"])["status"] == "done"


def test_csv_of_a_run_without_result_is_409(client):
    busy = client.post("/api/sweeps", json={"preset": "fig6_4C", "count": 16}).json()  # holds the one worker
    r = client.post("/api/simulations", json={"model": "antagonistic", "duration": 20}).json()
    assert client.delete(r["url"]).json()["status"] == "cancelled"
    client.delete(busy["url"])
    got = client.get(r["url"] + "?format=csv")
    assert got.status_code == 409 and "cancelled" in got.json()["detail"]


def test_a_finished_body_served_from_memory_is_the_final_one(client):
    busy = client.post("/api/sweeps", json={"preset": "fig6_4C", "count": 16}).json()  # holds the one worker
    sim = client.post("/api/simulations", json={"model": "antagonistic", "duration": 3}).json()
    sweep = client.post("/api/sweeps", json={"preset": "fig6_4B", "count": 3}).json()
    assert client.get(sim["url"]).json()["result"] is None
    assert client.get(sweep["url"]).json()["result"]["values"] == [[None] * 3] * 3
    client.delete(busy["url"])
    done = wait_job(client, sim["url"])
    assert done["status"] == "done" and len(done["result"]["t"]) == 3001
    again = client.get(sim["url"])
    assert again.headers["content-type"] == "application/json" and again.json() == done
    grid = wait_job(client, sweep["url"])["result"]["values"]
    assert all(v is not None for row in grid for v in row)
    assert client.get(sweep["url"]).json()["result"]["values"] == grid


@pytest.mark.parametrize("limit", ["54\u00a0", " 5", "+5", "5.0", "0", "501"])
def test_list_limits_are_plain_digits_in_range(client, limit):
    """Found by the fuzzer: int() strips a no-break space; a list's limit is digits, 1 to 500."""
    for path in ("/api/simulations", "/api/sweeps"):
        r = client.get(path, params={"limit": limit})
        assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["query", "limit"], (path, limit, r.text)
    assert client.get("/api/sweeps", params={"limit": "5"}).status_code == 200
